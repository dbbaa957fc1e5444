"""Report section and figures of the closed loop (thesis Ch. 3.2 and Figs. 4.8-4.10).

``section(outdir)`` runs the embedded scenarios ``closed_loop_flap_only``,
``closed_loop_coupling``, ``closed_loop_speed_command`` and ``closed_loop_drag_benefit``
and lays the figures out like the thesis's; ``plot_runs`` is the generic figure of
``trimopt simulate --plot``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from trimopt.results import RAD_TO_DEG, format_number, format_signed

__all__ = [
    "plot_fig48",
    "plot_fig49",
    "plot_fig410",
    "plot_flap_only",
    "plot_runs",
    "section",
]



def _plt():
    from trimopt.plots.common import pyplot

    return pyplot()


def _save(fig, path: str | Path) -> Path:
    from trimopt.plots.common import save_figure

    return save_figure(fig, path, dpi=110)


def _panels(runs, path, panels, shape, title, xlim=None) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(*shape, figsize=(5.2 * shape[1], 3.3 * shape[0]))
    axes = np.atleast_1d(axes).ravel()
    for ax, (key, scale, label, letter, lim) in zip(axes, panels):
        for lab, r in runs:
            c = r.columns
            ax.plot(c["t"], c[key] * scale, label=lab, lw=1.2)
        ax.set(xlabel="time [s]", ylabel=label, title=f"({letter})")
        if lim or xlim:
            ax.set_xlim(*(lim or xlim))
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def plot_runs(runs: list, path: str | Path) -> Path:
    """Speed, altitude, flap, elevator, throttle and CD of one or more runs (and, on a
    6-DOF plant, heading, bank and sideslip).

    Parameters
    ----------
    runs : list of (str, Simulation)
        Labelled runs.
    path : str or Path
        PNG file.

    Returns
    -------
    Path
    """
    panels = [("V", 1.0, "airspeed [m/s]", "a", None), ("h", 1.0, "altitude [m]", "b", None),
              ("flap", RAD_TO_DEG, "flap angle [deg]", "c", None),
              ("elevator", RAD_TO_DEG, "elevator angle [deg]", "d", None),
              ("throttle", 1.0, "throttle [-]", "e", None), ("CD", 1.0, "CD [-]", "f", None)]
    if runs and all("phi" in r.columns for _, r in runs):  # the lateral-directional loops
        panels += [("psi", RAD_TO_DEG, "heading [deg]", "g", None),
                   ("phi", RAD_TO_DEG, "bank angle [deg]", "h", None),
                   ("beta", RAD_TO_DEG, "sideslip [deg]", "i", None)]
        return _panels(runs, path, panels, (3, 3), "closed-loop simulation (6-DOF)")
    return _panels(runs, path, panels, (2, 3), "closed-loop simulation")


def plot_fig48(runs: list, path: str | Path) -> Path:
    """Thesis Fig. 4.8: (a) velocity, (b) flap angle, (c) elevator angle.

    Parameters
    ----------
    runs : list of (str, Simulation)
        Decoupled and coupled runs.
    path : str or Path
        PNG file.

    Returns
    -------
    Path
    """
    panels = [("V", 1.0, "airspeed [m/s]", "a", None),
              ("flap", RAD_TO_DEG, "flap angle [deg]", "b", None),
              ("elevator", RAD_TO_DEG, "elevator angle [deg]", "c", None)]
    return _panels(runs, path, panels, (1, 3), "Fig. 4.8: flap on at 120 s, with and "
                   "without flap-elevator coupling")


def plot_fig49(runs: list, path: str | Path) -> Path:
    """Thesis Fig. 4.9: (a) velocity, (b) flap, (c) altitude, (d) throttle, (e), (f)
    zoomed velocity and throttle after the speed command.

    Parameters
    ----------
    runs : list of (str, Simulation)
        One run per flap-actuation period.
    path : str or Path
        PNG file.

    Returns
    -------
    Path
    """
    panels = [("V", 1.0, "airspeed [m/s]", "a", (100, None)),
              ("flap", RAD_TO_DEG, "flap angle [deg]", "b", (100, None)),
              ("h", 1.0, "altitude [m]", "c", (100, None)),
              ("throttle", 1.0, "throttle [-]", "d", (100, None)),
              ("V", 1.0, "airspeed [m/s]", "e", (200, 260)),
              ("throttle", 1.0, "throttle [-]", "f", (200, 260))]
    return _panels(runs, path, panels, (3, 2), "Fig. 4.9: speed command 30 -> 33 m/s at "
                   "200 s, flap switched on at 120 s")


def plot_fig410(runs: list, path: str | Path) -> Path:
    """Thesis Fig. 4.10: (a) flap, (b) CD, (c) throttle, (d) fuel flow (kg/h),
    (e) velocity, (f) altitude.

    Parameters
    ----------
    runs : list of (str, Simulation)
        Zero flap, Eq. 4.1 and the optimal schedule.
    path : str or Path
        PNG file.

    Returns
    -------
    Path
    """
    panels = [("flap", RAD_TO_DEG, "flap angle [deg]", "a", (100, None)),
              ("CD", 1.0, "CD [-]", "b", (100, None)),
              ("throttle", 1.0, "throttle [-]", "c", (100, None)),
              ("fuel_flow", 3600.0, "fuel flow [kg/h]", "d", (100, None)),
              ("V", 1.0, "airspeed [m/s]", "e", (100, None)),
              ("h", 1.0, "altitude [m]", "f", (100, None))]
    return _panels(runs, path, panels, (3, 2), "Fig. 4.10: drag and fuel before and after "
                   "switch-on at 120 s")


def plot_flap_only(runs: list, path: str | Path) -> Path:
    """Thesis Ch. 3.2: the flap law alone runs to the flap limit.

    Parameters
    ----------
    runs : list of (str, Simulation)
        Flap law alone, and the full loop.
    path : str or Path
        PNG file.

    Returns
    -------
    Path
    """
    panels = [("flap", RAD_TO_DEG, "flap angle [deg]", "a", None),
              ("V", 1.0, "airspeed [m/s]", "b", None), ("h", 1.0, "altitude [m]", "c", None)]
    return _panels(runs, path, panels, (1, 3), "Ch. 3.2: the Eq. 4.1 law alone (elevator "
                   "and throttle held) vs the full loop")


def section(outdir: Path) -> Any:
    """Run the four scenarios, draw their figures and tabulate them.

    Parameters
    ----------
    outdir : Path
        Report folder (figures go to ``outdir/figures``).

    Returns
    -------
    Section
    """
    from trimopt.closed_loop.scenarios import run_scenario
    from trimopt.io.problems.closed_loop import read_scenario
    from trimopt.report.common import Section, active_bounds_cell

    fig = Path(outdir) / "figures"
    figs, lines = [], []
    flap = run_scenario(read_scenario("closed_loop_flap_only"))
    figs.append(plot_flap_only(flap, fig / "closed_loop_flap_only.png"))
    cpl = run_scenario(read_scenario("closed_loop_coupling"))
    figs.append(plot_fig48(cpl, fig / "closed_loop_fig4_8.png"))
    spd = run_scenario(read_scenario("closed_loop_speed_command"))
    figs.append(plot_fig49(spd, fig / "closed_loop_fig4_9.png"))
    drag_scenario = read_scenario("closed_loop_drag_benefit")
    drag = run_scenario(drag_scenario)
    figs.append(plot_fig410(drag, fig / "closed_loop_fig4_10.png"))
    lines += ["Closed loop (thesis Ch. 3.2, Figs. 4.8-4.10): airspeed PID on the elevator, "
              "altitude PI on the throttle, Eq. 4.1 flap law on the 30 s average of CL; "
              "engine model, mass falling with the fuel burned; RK4 at 100 Hz.", "",
              "| scenario | case | status | final flap [deg] | final V [m/s] | "
              "peak abs(V - V_cmd) [m/s] | fuel [g] | flap limit at [s] |",
              "|---|---|---|---|---|---|---|---|"]
    for name, runs in (("flap only", flap), ("Fig. 4.8", cpl), ("Fig. 4.9", spd),
                       ("Fig. 4.10", drag)):
        for lab, r in runs:
            f = r.final_dict()
            lim = "-" if r.flap_limit_time is None else format_number(r.flap_limit_time)
            lines.append(f"| {name} | {lab} | {r.status} | {format_number(f['flap_deg'])} | "
                         f"{format_number(f['speed_m_s'])} | "
                         f"{format_number(r.peak_speed_deviation)} | "
                         f"{format_number(r.fuel_burned * 1000)} | {lim} |")
    from trimopt.optimal.flap_benefit import case_savings

    sav = case_savings(drag, drag_scenario.model.bounds)
    if sav:
        lines += ["", "Fig. 4.10 cases against zero flap, mean drag over the second half after "
                  "switch-on, split by part (physical polar, docs/model.md):", "",
                  "| case | profile [N] | induced [N] | trim [N] | other [N] | total [%] | "
                  "fuel saved [g] | active bounds |", "|---|---|---|---|---|---|---|---|"]
        for lab, sb in sav.items():
            act = active_bounds_cell(sb)
            lines.append(f"| {lab} | " + " | ".join(format_signed(sb['N'][k]) for k in
                                                   ("profile", "induced", "trim", "other"))
                         + f" | {format_signed(sb['pct']['total'])} | "
                         f"{format_signed(sb['fuel_saving_g'])} | "
                         + f"{act} |")
    lines.append("")
    for p in figs:
        lines.append(f"![{p.stem}](figures/{p.name})")
        lines.append("")
    return Section("Closed loop and automated cruise flap", "\n".join(lines),
                   [str(p) for p in figs])
