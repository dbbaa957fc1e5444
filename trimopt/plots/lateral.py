"""Figures of the lateral-directional analysis: the lateral roots against airspeed.

Matplotlib with the Agg backend (:func:`trimopt.plots.common.pyplot`), saved atomically;
used by the demo report's lateral section.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from trimopt.plots.common import pyplot, save_figure
from trimopt.plots.linear import complex_plane, scatter_roots, tracked_branches

__all__ = ["plot_lateral_roots"]

# MIL-F-8785C 3.3.1.3 (Table VIII), Class I Category B: minimum spiral time to double
_SPIRAL_T2 = ((20.0, "Level 1"), (8.0, "Level 2"), (4.0, "Level 3"))


def plot_lateral_roots(track: Any, path: str | Path, title: str = "") -> Path:
    """Root locus of the lateral modes against airspeed.

    Three panels: the Dutch roll pair in the complex plane (coloured by airspeed, with
    the MIL-F-8785C Level 1 Category B minimum damping ``zeta = 0.08`` as a line); the
    roll root and the spiral root against airspeed, the latter with the spiral time to
    double limits of 3.3.1.3 (``lambda = ln 2 / T2``; above a line the level is worse).

    Parameters
    ----------
    track : ModeTrack
        From :func:`trimopt.linear.modal.track_modes` with airspeed as the parameter and
        the lateral identification (``identify=lateral_modes``).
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
    fig, ax = plt.subplots(1, 3, figsize=(13.0, 4.2), constrained_layout=True)
    sc = None
    for name, V, ev in tracked_branches(track):
        if name == "dutch_roll":
            sc = scatter_roots(ax[0], V, ev)
        elif name == "roll":
            ax[1].plot(V, ev.real, "o-", ms=3, color="C0")
        elif name == "spiral":
            ax[2].plot(V, ev.real, "o-", ms=3, color="C1")
    if sc is not None:
        fig.colorbar(sc, ax=ax[0], label="airspeed [m/s]")
    lim = ax[0].get_ylim()
    w = np.linspace(0.0, max(abs(lim[0]), abs(lim[1])), 2)
    z = 0.08
    for sign in (1, -1):
        ax[0].plot(-z * w / math.sqrt(1 - z * z), sign * w, "g--", lw=0.8,
                   label="zeta = 0.08 (Level 1, Cat. B)" if sign > 0 else None)
    complex_plane(ax[0], "Dutch roll")
    ax[0].legend(fontsize=8)
    ax[1].set_title("roll mode")
    ax[1].set_ylabel("eigenvalue [1/s]")
    ax[2].set_title("spiral mode")
    ax[2].set_ylabel("eigenvalue [1/s] (> 0 divergent)")
    ax[2].axhline(0, color="k", lw=0.8)
    for (t2, lab), ls in zip(_SPIRAL_T2, ("--", "-.", ":")):
        ax[2].axhline(math.log(2.0) / t2, color="g", ls=ls, lw=0.8,
                      label=f"time to double {t2:g} s ({lab})")
    ax[2].legend(fontsize=7)
    for a in ax[1:]:
        a.set_xlabel("airspeed [m/s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure(fig, path, dpi=110)
