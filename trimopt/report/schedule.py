"""Report section and plots of the flap schedule (and the speed-change OCP, if it runs).

``section(outdir)`` solves the embedded problems ``schedule_aerosonde_drag`` and
``schedule_aerosonde_stability``, plots the schedules against the Eq. 4.1 law and the dense
scan, and tabulates the savings. Plotting uses the Agg backend, set here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from trimopt.io.catalog import load_model
from trimopt.io.problems.ocp import problem_with_model, read_ocp_problem
from trimopt.io.problems.schedule import read_schedule_problem
from trimopt.optimal.ocp_solver import compare_flap_modes
from trimopt.optimal.schedule import flap_schedule
from trimopt.optimal.schedule_result import FlapSchedule
from trimopt.plots.optimal import plot_ocp, plot_schedule
from trimopt.report.common import Section, active_bounds_cell, bound_caption
from trimopt.results import RAD_TO_DEG, format_number, format_signed

__all__ = ["breakdown_table", "savings_table", "section"]

def savings_table(sched: FlapSchedule, every: int = 2) -> str:
    """Markdown table of the schedule.

    Parameters
    ----------
    sched : FlapSchedule
        The schedule.
    every : int
        Take every ``every``-th point.

    Returns
    -------
    str
        The Markdown table.
    """
    unit, k = ("g/h", 3.6e6) if sched.objective == "fuel" else ("N", 1.0)
    lines = [f"| V [m/s] | flap opt [deg] | flap Eq. 4.1 [deg] | elevator [deg] | "
             f"{sched.objective} [{unit}] | saving vs 0 flap [%] | saving vs Eq. 4.1 [%] | "
             "active | Ipopt |",
             "|---|---|---|---|---|---|---|---|---|"]

    def f(v):
        return format_number(v) if np.isfinite(v) else "-"

    for i in range(0, len(sched), every):
        lines.append(
            f"| {f(sched.speed[i])} | {f(sched.flap[i] * RAD_TO_DEG)} | "
            f"{f(sched.flap_law[i] * RAD_TO_DEG)} | "
            f"{f(sched.elevator[i] * RAD_TO_DEG)} | "
            f"{f(sched.value[i] * k)} | {f(sched.saving_zero_pct[i])} | "
            f"{f(sched.saving_law_pct[i])} | {' '.join(sched.active[i]) or '-'} | "
            f"{sched.status[i]} ({sched.iterations[i]} it) |")
    return "\n".join(lines)


def breakdown_table(sched: FlapSchedule, every: int = 2) -> str:
    """Markdown table of where the saving against zero flap comes from.

    Parameters
    ----------
    sched : FlapSchedule
        The schedule (with ``band=True`` for the band column).
    every : int
        Take every ``every``-th point.

    Returns
    -------
    str
        Per speed: the drag saving split by part (N), the saving's band (%) and the bound
        relief.
    """
    sb = sched.saving_breakdown("zero")
    relief = sched.bound_relief()
    has_band = sched.band_saving_zero_pct.shape == (len(sched), 2)
    lines = ["| V [m/s] | saving [%] | band [%] | profile [N] | induced [N] | trim [N] | "
             "other [N] | bound relief |", "|---|---|---|---|---|---|---|---|"]

    def f(v, signed=False):
        if not np.isfinite(v):
            return "-"
        return format_signed(v) if signed else format_number(v)

    for i in range(0, len(sched), every):
        band = (f"{f(sched.band_saving_zero_pct[i, 0])} .. "
                f"{f(sched.band_saving_zero_pct[i, 1])}") if has_band else "-"
        lines.append(f"| {f(sched.speed[i])} | {f(sched.saving_zero_pct[i])} | {band} | "
                     + " | ".join(f(sb[k][i], True) for k in ("profile", "induced", "trim",
                                                             "other"))
                     + f" | {'; '.join(relief[i]) or '-'} |")
    return "\n".join(lines)


def section(outdir: str | Path) -> Section:
    """The flap-schedule section of ``trimopt demo``.

    Parameters
    ----------
    outdir : str or Path
        The report folder (figures go to its ``figures/``).

    Returns
    -------
    trimopt.report.common.Section
        Title, Markdown and figures.
    """
    outdir = Path(outdir)
    figs = []
    prob = read_schedule_problem("schedule_aerosonde_drag")
    model = load_model(prob.model, propulsion=prob.propulsion)
    sched = flap_schedule(model, **prob.arguments(), band=True)
    stab = flap_schedule(model, **read_schedule_problem("schedule_aerosonde_stability")
                         .arguments())
    p = plot_schedule(sched, outdir / "figures" / "schedule_flap.png", constrained=stab)
    figs.append(str(p.relative_to(outdir)))
    act = [f"{v:g}" for v, a in zip(stab.speed, stab.active)
           if any(x.endswith("damping") for x in a)]
    md = [
        "Minimum-drag flap at each speed (one Ipopt NLP built once, warm-started along the "
        "speed range), for the thesis configuration `aerosonde-adaptive` at 200 m and "
        f"11 kg. NLP build {sched.build_seconds * 1e3:.0f} ms, {len(sched)} points solved in "
        f"{sched.solve_seconds * 1e3:.0f} ms.",
        "",
        f"![flap schedule]({figs[0]})",
        "",
        bound_caption({f"{v:g} m/s": a for v, a in zip(sched.speed, sched.active)}),
        "",
        savings_table(sched),
        "",
        "`elevator=0` marks optima at the kink of the elevator drag `CDde |elevator|`: the "
        "flap that trims the aircraft with the elevator unloaded. The Eq. 4.1 law ignores "
        "the elevator's trim drag and loses to the optimum (and often to zero flap).",
        "",
        "Where the saving comes from (drag parts of the physical polar, docs/model.md; "
        f"band: {sched.band_source}):",
        "",
        breakdown_table(sched),
        "",
        "The induced part hardly changes (a full-span flap does not change the span "
        "loading); the saving is the elevator's trim drag and, at high speed, the reflexed "
        "flap's profile saving; at low speed the flap even raises the profile drag to "
        "unload the elevator.",
        "",
        "With MIL-F-8785C Level 1 damping (Category B: short period >= 0.3, phugoid >= "
        "0.04) imposed on the linearised dynamics, the phugoid constraint is active at "
        + (", ".join(act) + " m/s." if act else "no speed of the range."),
    ]
    ocp_md = _ocp_part(outdir, figs)
    if ocp_md:
        md += ["", ocp_md]
    return Section(title="Flap schedule", markdown="\n".join(md), figures=figs)


def _ocp_part(outdir: Path, figs: list) -> str:
    """The speed-change OCP comparison (the flap modes of ``ocp_speed_change``)."""
    pf = read_ocp_problem("ocp_speed_change")
    prob = pf.problem
    runs = compare_flap_modes(problem_with_model(prob), modes=pf.flap_modes)
    p = plot_ocp(runs.runs, outdir / "figures" / "ocp_speed_change.png")
    figs.append(str(p.relative_to(outdir)))
    free = runs["free"].objective_value
    lines = ["### Optimal speed change", "",
             f"{prob.describe()}", "", f"![speed change]({figs[-1]})", "",
             bound_caption({f"flap {m}": a for b in runs.saving_breakdown().values()
                            for m, a in b["active_bounds"].items()}), "",
             "| flap | objective | vs free | Ipopt | iterations |", "|---|---|---|---|---|"]
    for lab, r in runs.items():
        lines.append(f"| {lab} | {r.objective_text()} | "
                     f"{format_signed(100 * (r.objective_value - free) / free)} % | {r.status} | "
                     f"{r.iterations} |")
    sb = runs.saving_breakdown()
    if sb:
        lines += ["", "The free flap's saving of time-mean drag, split by part (N; positive: "
                  "saved), and the bounds each mode rides:", "",
                  "| against | profile [N] | induced [N] | trim [N] | other [N] | total [N] | "
                  "active bounds |",
                  "|---|---|---|---|---|---|---|"]
        for lab, b in sb.items():
            act = active_bounds_cell(b)
            lines.append(f"| {lab} | " + " | ".join(
                format_signed(b['N'][k]) for k in ("profile", "induced", "trim", "other"))
                + f" | {format_signed(b['N']['total'])} ({format_signed(b['pct']['total'])} %)"
                f" | {act} |")
    return "\n".join(lines)
