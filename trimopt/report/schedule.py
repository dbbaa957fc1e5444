"""Report section and plots of the flap schedule (and the speed-change OCP, if it runs).

``section(outdir)`` solves the embedded problems ``schedule_aerosonde_drag`` and
``schedule_aerosonde_stability``, plots the schedules against the Eq. 4.1 law and the dense
scan, and tabulates the savings. Plotting uses the Agg backend, set here.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["plot_ocp", "plot_schedule", "savings_table", "section"]

DEG = 180 / math.pi


def _plt():
    from trimopt.plots.common import pyplot  # matplotlib with the Agg backend

    return pyplot()


def _save(fig, path) -> Path:
    from trimopt.plots.common import save_figure  # temporary file and rename, then close

    return save_figure(fig, path, dpi=110)


def plot_schedule(sched, path, constrained=None) -> Path:
    """Flap, elevator and objective saving against speed; ``constrained`` (another
    :class:`~trimopt.optimal.schedule.FlapSchedule`) is drawn dashed for comparison."""
    plt = _plt()
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    V = sched.speed
    ax[0].plot(V, sched.flap * DEG, "o-", label="optimum (Ipopt)")
    ax[0].plot(V, sched.flap_law * DEG, "s--", label="Eq. 4.1 law", ms=4)
    ax[0].plot(V, sched.scan_flap * DEG, "x", color="k", label="best of dense scan")
    if constrained is not None:
        ax[0].plot(constrained.speed, constrained.flap * DEG, "^-", ms=4,
                   label="with Level 1 damping")
    ax[0].set(xlabel="airspeed (m/s)", ylabel="flap (deg)", title="flap schedule")
    ax[0].legend(fontsize=8)
    ax[1].plot(V, sched.elevator * DEG, "o-", label="optimum")
    if constrained is not None:
        ax[1].plot(constrained.speed, constrained.elevator * DEG, "^-", ms=4,
                   label="with Level 1 damping")
    ax[1].axhline(0, color="k", lw=0.5)
    ax[1].set(xlabel="airspeed (m/s)", ylabel="elevator (deg)", title="trim elevator")
    ax[1].legend(fontsize=8)
    ax[2].plot(V, sched.saving_zero_pct, "o-", label="vs zero flap")
    ax[2].plot(V, sched.saving_law_pct, "s--", ms=4, label="vs Eq. 4.1 law")
    ax[2].axhline(0, color="k", lw=0.5)
    ax[2].set(xlabel="airspeed (m/s)", ylabel=f"{sched.objective} saving (%)",
              title=f"saving of the optimal flap ({sched.objective})")
    ax[2].legend(fontsize=8)
    for a in ax:
        a.grid(alpha=0.3)
    fig.suptitle(f"{sched.model}: minimum-{sched.objective} flap schedule, "
                 f"h = {sched.altitude[0]:g} m, m = {sched.mass[0]:g} kg", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_ocp(results: dict, path) -> Path:
    """Time histories of several OCP results (``label -> OCPResult``) on shared axes."""
    plt = _plt()
    rows = [("V", "states", 1.0, "V (m/s)"), ("h", "states", 1.0, "h (m)"),
            ("flap", "states", DEG, "flap (deg)"), ("elevator", "controls", DEG,
                                                     "elevator (deg)"),
            ("throttle", "controls", 1.0, "throttle (-)"), ("drag", "outputs", 1.0,
                                                            "drag (N)")]
    fig, ax = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    for (name, kind, k, label), a in zip(rows, ax.ravel()):
        for lab, r in results.items():
            d = getattr(r, kind)
            if name not in d:
                continue
            t = r.t if kind != "controls" else r.t[:-1]
            v = np.asarray(d[name])
            if kind == "controls":
                a.step(t, v * k, where="post", label=lab)
            else:
                a.plot(t, v * k, label=lab)
        a.set(ylabel=label)
        a.grid(alpha=0.3)
    for a in ax[1]:
        a.set(xlabel="time (s)")
    ax[0, 0].legend(fontsize=8)
    first = next(iter(results.values()))
    fig.suptitle(f"{first.model}: optimal speed change, objective {first.objective}",
                 fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def savings_table(sched, every: int = 2) -> str:
    """Markdown table of the schedule (every ``every``-th point)."""
    unit, k = ("g/h", 3.6e6) if sched.objective == "fuel" else ("N", 1.0)
    lines = [f"| V (m/s) | flap opt (deg) | flap Eq. 4.1 (deg) | elevator (deg) | "
             f"{sched.objective} ({unit}) | saving vs 0 flap (%) | saving vs Eq. 4.1 (%) | "
             "active | Ipopt |",
             "|---|---|---|---|---|---|---|---|---|"]

    def f(v, fmt):
        return format(v, fmt) if np.isfinite(v) else "-"

    for i in range(0, len(sched), every):
        lines.append(
            f"| {sched.speed[i]:g} | {f(sched.flap[i] * DEG, '.2f')} | "
            f"{f(sched.flap_law[i] * DEG, '.2f')} | {f(sched.elevator[i] * DEG, '.2f')} | "
            f"{f(sched.value[i] * k, '.3f')} | {f(sched.saving_zero_pct[i], '.2f')} | "
            f"{f(sched.saving_law_pct[i], '.2f')} | {' '.join(sched.active[i]) or '-'} | "
            f"{sched.status[i]} ({sched.iterations[i]} it) |")
    return "\n".join(lines)


def section(outdir):
    """The flap-schedule section of ``trimopt demo``."""
    from trimopt.io.catalog import load_model
    from trimopt.optimal.schedule import flap_schedule, read_schedule_problem
    from trimopt.report import Section

    outdir = Path(outdir)
    figs = []
    kw = read_schedule_problem("schedule_aerosonde_drag")
    model = load_model(kw.pop("model"), propulsion=kw.pop("propulsion"))
    sched = flap_schedule(model, kw.pop("speed"), kw.pop("altitude"), **kw)
    kw2 = read_schedule_problem("schedule_aerosonde_stability")
    kw2.pop("model"), kw2.pop("propulsion")
    stab = flap_schedule(model, kw2.pop("speed"), kw2.pop("altitude"), **kw2)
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
        savings_table(sched),
        "",
        "`elevator=0` marks optima at the kink of the elevator drag `CDde |elevator|`: the "
        "flap that trims the aircraft with the elevator unloaded. The Eq. 4.1 law ignores "
        "the elevator's trim drag and loses to the optimum (and often to zero flap).",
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
    """The speed-change OCP comparison, when the OCP module is available."""
    try:
        from trimopt.optimal.ocp import compare_flap_modes, read_ocp_problem
    except ImportError:
        return ""
    prob = read_ocp_problem("ocp_speed_change")
    runs = compare_flap_modes(prob)
    p = plot_ocp(runs, outdir / "figures" / "ocp_speed_change.png")
    figs.append(str(p.relative_to(outdir)))
    free = runs["free"].objective_value
    lines = ["### Optimal speed change", "",
             f"{prob.describe()}", "", f"![speed change]({figs[-1]})", "",
             "| flap | objective | vs free | Ipopt | iterations |", "|---|---|---|---|---|"]
    for lab, r in runs.items():
        lines.append(f"| {lab} | {r.objective_text()} | "
                     f"{100 * (r.objective_value - free) / free:+.2f} % | {r.status} | "
                     f"{r.iterations} |")
    return "\n".join(lines)
