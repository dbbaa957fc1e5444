"""Figures of the linear analysis: step responses, roots and modes against airspeed.

Matplotlib with the Agg backend (:func:`trimopt.plots.common.pyplot`), saved atomically;
used by ``trimopt step`` and the demo report's stability section.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from trimopt.plots.common import grid_slice, pyplot, save_figure
from trimopt.results import RAD_TO_DEG

__all__ = ["plot_step", "plot_roots", "plot_modes_vs_speed", "tracked_branches", "scatter_roots",
           "complex_plane", "plot_linear_table"]


def plot_step(resp: Any, path: str | Path) -> Path:
    """Input, V and alpha against time: nonlinear, linear and static (thesis Fig. 4.3).

    Parameters
    ----------
    resp : StepResponse
        From :func:`trimopt.linear.responses.step_response`.
    path : str or Path
        PNG file to write (atomically).

    Returns
    -------
    Path
        The file written.
    """
    plt = pyplot()
    fig, ax = plt.subplots(3, 1, figsize=(7.0, 7.5), sharex=True)
    unit = resp.units.get(resp.input, "-")
    k = RAD_TO_DEG if unit == "rad" else 1.0
    t = resp.t
    ax[0].step([t[0], t[0], t[-1]], [0.0, resp.amplitude * k, resp.amplitude * k],
               where="post", color="k")
    ax[0].set_ylabel(f"{resp.input} step [{'deg' if unit == 'rad' else unit}]")
    for a, name, scale, lab in ((ax[1], "V", 1.0, "V [m/s]"),
                                (ax[2], "alpha", RAD_TO_DEG, "alpha [deg]")):
        a.plot(t, resp.nonlinear[name] * scale, label="nonlinear (CVODES, full model)")
        a.plot(t, resp.linear[name] * scale, "--", label="linear (python-control)")
        a.axhline(resp.static[name] * scale, color="k", ls=":", label="static (new trim)")
        a.set_ylabel(lab)
        a.grid(True, alpha=0.3)
    ax[1].legend(loc="best", fontsize=8)
    ax[2].set_xlabel("time [s]")
    ax[0].set_title(f"{resp.model}: open-loop response to a {resp.amplitude * k:g}"
                    f"{' deg' if unit == 'rad' else ' ' + unit} {resp.input} step "
                    "(other inputs held)", fontsize=10)
    ax[0].grid(True, alpha=0.3)
    return save_figure(fig, path, dpi=110)


def tracked_branches(track: Any) -> Iterator[tuple[str, np.ndarray, np.ndarray]]:
    """The branches of a mode track that have a finite point, with those points.

    Parameters
    ----------
    track : ModeTrack
        From :func:`trimopt.linear.modal.track_modes`.

    Yields
    ------
    name : str
        The branch's mode.
    parameter : ndarray
        The track's parameter (airspeed) where the branch is finite.
    eigenvalues : ndarray of complex
        The branch's roots there.
    """
    V = track.parameter
    for b, name in enumerate(track.branch_mode):
        ev = track.eigenvalues[:, b]
        ok = np.isfinite(ev)
        if ok.any():
            yield name, V[ok], ev[ok]


def scatter_roots(ax: Any, V: np.ndarray, ev: np.ndarray) -> Any:
    """Roots in the complex plane, coloured by airspeed.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The panel.
    V : ndarray
        Airspeed of each root (m/s).
    ev : ndarray of complex
        The roots.

    Returns
    -------
    matplotlib.collections.PathCollection
        For the colour bar.
    """
    return ax.scatter(ev.real, ev.imag, c=V, cmap="viridis", s=14)


def complex_plane(ax: Any, title: str) -> None:
    """Axes of a root-locus panel: the imaginary axis drawn, both axes labelled, a title.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The panel.
    title : str
        Its title (the mode).
    """
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.set_title(title)


def plot_roots(track: Any, path: str | Path, title: str = "") -> Path:
    """Eigenvalues against airspeed in the complex plane (short period and phugoid).

    Parameters
    ----------
    track : ModeTrack
        From :func:`trimopt.linear.modal.track_modes` with airspeed as the parameter.
    path : str or Path
        PNG file to write (atomically).
    title : str
        Figure title ('' for none).

    Returns
    -------
    Path
        The file written.
    """
    plt = pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(10.5, 4.2), constrained_layout=True)
    for name, V, ev in tracked_branches(track):
        sc = scatter_roots(ax[0] if name == "short_period" else ax[1], V, ev)
    for a, t in zip(ax, ("short period", "phugoid")):
        complex_plane(a, t)
        a.grid(True, alpha=0.3)
    fig.colorbar(sc, ax=ax, label="airspeed [m/s]")
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure(fig, path, dpi=110)


def plot_modes_vs_speed(track: Any, path: str | Path, title: str = "") -> Path:
    """Natural frequency and damping ratio of the tracked modes against airspeed.

    With the MIL-F-8785C Level 1 damping limits (Category B short period, phugoid) and
    Lanchester's phugoid frequency ``sqrt(2) g / V`` for comparison.

    Parameters
    ----------
    track : ModeTrack
        From :func:`trimopt.linear.modal.track_modes` with airspeed as the parameter.
    path : str or Path
        PNG file to write (atomically).
    title : str
        Figure title ('' for none).

    Returns
    -------
    Path
        The file written.
    """
    plt = pyplot()
    fig, ax = plt.subplots(2, 2, figsize=(10.0, 6.0), sharex=True)
    V = track.parameter
    for col, name in enumerate(("short_period", "phugoid")):
        if name not in track.wn:
            continue
        ax[0, col].plot(V, track.wn[name], "o-", ms=3)
        ax[0, col].set_ylabel("wn [rad/s]")
        ax[0, col].set_title(name.replace("_", " "))
        ax[1, col].plot(V, track.zeta[name], "o-", ms=3)
        ax[1, col].set_ylabel("damping ratio")
        ax[1, col].set_xlabel("airspeed [m/s]")
        for a in ax[:, col]:
            a.grid(True, alpha=0.3)
    # MIL-F-8785C Level 1 limits, Category B (3.2.2.1.2) and the phugoid (3.2.1.2)
    ax[1, 0].axhspan(0.30, 2.0, color="g", alpha=0.08, label="Level 1 (Cat. B)")
    ax[1, 0].set_ylim(0, 1.0)
    ax[1, 1].axhline(0.04, color="g", ls="--", label="Level 1 minimum 0.04")
    ax[1, 0].legend(fontsize=8)
    ax[1, 1].legend(fontsize=8)
    if "phugoid" in track.wn:
        ax[0, 1].plot(V, math.sqrt(2) * 9.81 / V, "k:", label="Lanchester sqrt(2) g/V")
        ax[0, 1].legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure(fig, path, dpi=110)


def plot_linear_table(lt: Any, path: str | Path) -> Path:
    """Short-period and phugoid frequency and damping against airspeed over a grid, one
    line per value of a second axis (``trimopt linearize --problem FILE --out DIR``).

    Axes other than speed and the line axis are held at their first value (the title
    names that slice); points without a linearisation are left out of the lines.

    Parameters
    ----------
    lt : LinearTable
        From :func:`trimopt.linear.linear_table.linear_table`, with speed as an axis.
    path : str or Path
        PNG file to write (atomically).

    Returns
    -------
    Path
        The file written.
    """
    from trimopt.errors import InputError

    table = lt.table
    if "speed" not in table.axes:
        raise InputError("plot_linear_table needs speed as an axis of the grid")
    plt = pyplot()
    cols = table.columns
    gs = grid_slice(table.axes, cols, table.units, table.n)
    curves, values, held = gs.curves, gs.values, gs.held
    cmap = plt.get_cmap("viridis")
    fig, ax = plt.subplots(2, 2, figsize=(10.0, 6.5), sharex=True)
    for j, val in enumerate(values):
        m = gs.rows(val)
        V = cols["speed"][m]
        color = cmap(j / max(1, len(values) - 1))
        for c, name in enumerate(("short_period", "phugoid")):
            for r, (key, label) in enumerate(((f"{name}_wn_rad_s", "wn [rad/s]"),
                                              (f"{name}_zeta", "damping ratio [-]"))):
                ax[r, c].plot(V, lt.modes[key][m], "o-", ms=3, color=color,
                              label=gs.label(curves, val) if curves and r == 0 else None)
                ax[r, c].set_ylabel(label)
                ax[r, c].grid(True, alpha=0.3)
        ax[0, 0].set_title("short period")
        ax[0, 1].set_title("phugoid")
    for a in ax[1]:
        a.set_xlabel("airspeed [m/s]")
    if curves:
        ax[0, 0].legend(fontsize=7)
    title = f"Modes over the grid, {table.model} (wind axes)"
    if held:
        title += "\nslice: " + ", ".join(held)
    fig.suptitle(title)
    return save_figure(fig, path)
