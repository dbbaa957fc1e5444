"""Figures of trim tables and static stability (matplotlib, Agg backend).

Each function takes a result object and a path, draws one figure and saves it as PNG.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from trimopt.errors import InputError
from trimopt.plots.common import grid_slice, pyplot, save_figure
from trimopt.results import RAD_TO_DEG
from trimopt.steady.statics import StaticStability
from trimopt.steady.tables import TrimTable

__all__ = ["plot_static_stability", "plot_trim_table"]


def _deg(v):
    return np.asarray(v) * RAD_TO_DEG


def plot_trim_table(table: TrimTable, path: str | Path, *, curves: str | None = None) -> Path:
    """alpha, elevator, thrust/throttle and CD against speed, one line per value of a
    second axis.

    Points that are not valid trims are left out of the lines and marked with an x; axes
    other than speed and ``curves`` are held at their first value.

    Parameters
    ----------
    table : TrimTable
        A trim table with speed as an axis.
    path : str or Path
        PNG to write (atomically).
    curves : str, optional
        The axis drawn as separate lines (default the first varying axis but speed).

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    InputError
        If speed is not an axis of the table.
    """
    plt = pyplot()
    if "speed" not in table.axes:
        raise InputError("plot_trim_table needs speed as an axis of the table")
    cols = table.columns
    power = "thrust" if "thrust" in table.inputs else "throttle"
    panels = [("alpha", "alpha [deg]", _deg), ("elevator", "elevator [deg]", _deg),
              (power, "thrust [N]" if power == "thrust" else "throttle [-]", lambda v: v),
              ("CD", "CD [-]", lambda v: v)]
    fig, axs = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    # other axes than speed and `curves` are held at their first value: the title names
    # that slice (the other values are in the CSV, or plot with curves=...)
    gs = grid_slice(table.axes, cols, table.units, table.n, curves)
    values, held = gs.values, gs.held
    cmap = plt.get_cmap("viridis")
    for j, val in enumerate(values):
        m = gs.rows(val)
        V = cols["speed"][m]
        ok = table.converged[m]
        label = gs.label(gs.curves, val) if gs.curves else None
        color = cmap(j / max(1, len(values) - 1))
        for ax, (name, ylabel, tf) in zip(axs.flat, panels):
            y = tf(cols[name][m])
            ax.plot(V[ok], y[ok], "-", color=color, label=label)
            if (~ok).any():
                ax.plot(V[~ok], y[~ok], "x", color=color, alpha=0.5)
            ax.set_ylabel(ylabel)
            ax.grid(True, alpha=0.3)
    for ax in axs[1]:
        ax.set_xlabel("airspeed [m/s]")
    if gs.curves:
        axs[0, 0].legend(fontsize=7)
    title = f"Trim table, {table.model} (x: outside a bound or not converged)"
    if held:
        title += "\nslice: " + ", ".join(held)
    fig.suptitle(title)
    return save_figure(fig, path)


def plot_static_stability(st: StaticStability, path: str | Path) -> Path:
    """Cm_cg against alpha at fixed elevator, one line per flap, trim alphas marked
    (thesis Fig. 3.1).

    Parameters
    ----------
    st : StaticStability
        The curves (:func:`trimopt.steady.statics.static_stability`).
    path : str or Path
        PNG to write (atomically).

    Returns
    -------
    Path
        The path written.
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 5))
    for i, fl in enumerate(st.flaps):
        line, = ax.plot(_deg(st.alpha), st.Cm_cg[i],
                        label=f"flap {_deg(fl):g} deg")
        if np.isfinite(st.alpha_trim[i]):
            ax.plot(_deg(st.alpha_trim[i]), 0, "o", color=line.get_color())
            ax.annotate(f"{_deg(st.alpha_trim[i]):.2f} deg",
                        (_deg(st.alpha_trim[i]), 0), textcoords="offset points",
                        xytext=(5, 8 + 12 * i), color=line.get_color())
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("alpha [deg]")
    ax.set_ylabel("Cm about the CG [-]")
    r = st.reference
    ax.set_title(f"Static stability at fixed elevator {_deg(st.elevator):.2f} deg "
                 f"(trim at {r['speed_m_s']:g} m/s, {r['altitude_m']:g} m)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return save_figure(fig, path)
