"""Figures of the unsteady airfoil and flap: dual loops, phase scans, Theodorsen's function.

Each function takes results of :mod:`trimopt.airfoil` and a path, draws with the Agg
backend and saves the PNG atomically (:func:`trimopt.plots.common.save_figure`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from trimopt.plots.common import pyplot, save_figure
from trimopt.results import RAD_TO_DEG

__all__ = ["plot_dual_loops", "plot_phase_scan", "plot_study_loops", "plot_theodorsen"]

_DPI = 90


def _extremes(d: np.ndarray) -> list[int]:
    """Indices of the extremes of delta(t) (the numbered points of paper Figs. 12-14)."""
    return [j for j in range(1, len(d) - 1) if (d[j] - d[j - 1]) * (d[j + 1] - d[j]) < 0]


def _number_extremes(axc: Any, axt: Any, res: Any, a_deg: np.ndarray) -> None:
    for n, j in enumerate(_extremes(res.delta), 1):
        axc.annotate(str(n), (a_deg[j], res["CL"][j]), fontsize=7, color="k",
                     xytext=(2, 2), textcoords="offset points")
        axc.plot(a_deg[j], res["CL"][j], "k.", ms=4)
        axt.annotate(str(n), (res.t[j], res.delta[j] * RAD_TO_DEG), fontsize=7,
                     xytext=(2, 2), textcoords="offset points")


def _loop_axes(axc: Any, axm: Any, axt: Any, res: Any, ref: Any = None, label: str = "") -> None:
    a = res.alpha * RAD_TO_DEG
    if ref is not None:
        axc.plot(ref.alpha * RAD_TO_DEG, ref["CL"], color="0.6", ls="--", lw=1,
                 label="pitch only (flap fixed)")
        axm.plot(ref.alpha * RAD_TO_DEG, ref["CM_c4"], color="0.6", ls="--", lw=1)
    axc.plot(a, res["CL"], color="C0", lw=1.5, label=label or "pitch and flap")
    axm.plot(a, res["CM_c4"], color="C3", lw=1.5)
    _number_extremes(axc, axt, res, a)
    axt.plot(res.t, a, color="C0", label="alpha")
    axt.plot(res.t, res.delta * RAD_TO_DEG, color="C2", label="delta")
    for ax in (axc, axm, axt):
        ax.grid(True, alpha=0.3)
    axc.set_ylabel("CL")
    axm.set_ylabel("CM about c/4")
    axm.set_xlabel("alpha [deg]")
    axt.set_xlabel("t [s]")
    axt.set_ylabel("angle [deg]")


def plot_dual_loops(results: Sequence[Any], path: str | Path,
                    labels: Sequence[str] | None = None, title: str = "",
                    refs: Sequence[Any] | None = None) -> Path:
    """CL and CM (quarter chord) against alpha, and alpha, delta against t.

    One column per result (paper Figs. 12-18 layout, the extremes of delta numbered).

    Parameters
    ----------
    results : sequence of LoadsResult
        One loop each.
    path : str or Path
        PNG to write.
    labels : sequence of str, optional
        Column titles.
    title : str
        Figure title.
    refs : sequence of LoadsResult, optional
        A reference loop per column (drawn grey dashed), e.g. the pitch-only loop.

    Returns
    -------
    Path
        The file written.
    """
    plt = pyplot()
    n = len(results)
    labels = list(labels) if labels else [""] * n
    fig, ax = plt.subplots(3, n, figsize=(3.6 * n + 0.6, 7.4), squeeze=False,
                           gridspec_kw={"height_ratios": [3, 3, 1.6]}, constrained_layout=True)
    for j, res in enumerate(results):
        ref = refs[j] if refs else None
        _loop_axes(ax[0, j], ax[1, j], ax[2, j], res, ref, labels[j])
        ax[0, j].set_title(labels[j], fontsize=9)
    ax[0, 0].legend(fontsize=7, loc="upper left")
    ax[2, 0].legend(fontsize=7, loc="lower left", ncol=2)
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure(fig, path, dpi=_DPI)


def plot_study_loops(study: Any, path: str | Path) -> Path:
    """The dual loops of a problem file, titled with the paper's figure numbers.

    Parameters
    ----------
    study : LoadsStudy
        The result of :func:`trimopt.airfoil.study.run_problem` (loops, pitch-only
        reference, the problem).
    path : str or Path
        PNG to write.

    Returns
    -------
    Path
        The file written.
    """
    p = study.problem
    title = (f"{p.model}, M = {p.mach:g}, alpha = {p.alpha0_deg:g} "
             f"+ {p.dalpha_deg:g} sin(2 pi {p.f_alpha:g} t) deg, delta = "
             f"{p.delta0_deg:g} + {p.ddelta_deg:g} sin(2 pi {p.f_delta:g} t "
             f"+ phi) deg ({p.approximation} C(k))")
    refs = [study.pitch_only] * len(study.loops)
    return plot_dual_loops(study.loops, path, labels=study.labels(), title=title, refs=refs)


def plot_theodorsen(path: str | Path, errors: Sequence[Any]) -> Path:
    """C(k) exact and approximated (F and -G), and the relative error against k.

    Parameters
    ----------
    path : str or Path
        PNG to write.
    errors : sequence of ApproximationError
        The approximations to draw (:func:`trimopt.airfoil.theodorsen.approximation_error`).

    Returns
    -------
    Path
        The file written.
    """
    from trimopt.airfoil.theodorsen import get_approximation, theodorsen_exact

    plt = pyplot()
    k = np.logspace(-3, 1, 400)
    ex = theodorsen_exact(k)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    ax[0].semilogx(k, ex.real, "k", lw=2, label="F exact")
    ax[0].semilogx(k, -ex.imag, "k", lw=2, ls="--", label="-G exact")
    for i, e in enumerate(errors):
        ap = get_approximation(e.name)(k)
        ax[0].semilogx(k, ap.real, color=f"C{i}", lw=1, label=f"F {e.name}")
        ax[0].semilogx(k, -ap.imag, color=f"C{i}", lw=1, ls="--")
        ax[1].loglog(e.k, e.relative, color=f"C{i}",
                     label=f"{e.name}: worst {e.worst:.2%} at k = {e.k_worst:.3g}")
    ax[0].set_xlabel("k = omega b / U")
    ax[0].set_title("Theodorsen's function C(k) = F + iG", fontsize=10)
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("k")
    ax[1].set_ylabel("|C_approx - C| / |C|")
    ax[1].set_title("relative error over 0.01 <= k <= 1", fontsize=10)
    ax[1].legend(fontsize=7)
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    return save_figure(fig, path, dpi=_DPI)


def plot_phase_scan(scans: Sequence[Any], path: str | Path,
                    labels: Sequence[str] | None = None) -> Path:
    """CL max and min over the pitch period against the phase shift phi.

    Parameters
    ----------
    scans : sequence of PhaseScan
        One curve pair each.
    path : str or Path
        PNG to write.
    labels : sequence of str, optional
        Legend labels, one per scan.

    Returns
    -------
    Path
        The file written.
    """
    plt = pyplot()
    labels = list(labels) if labels else [""] * len(scans)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    for i, s in enumerate(scans):
        lab = labels[i]
        ax[0].plot(s.phase_deg, s.CL_max, color=f"C{i}", label=f"CL max {lab}")
        ax[0].plot(s.phase_deg, s.CL_min, color=f"C{i}", ls="--", label=f"CL min {lab}")
        ax[1].plot(s.phase_deg, s.CM_max, color=f"C{i}", label=f"CM max {lab}")
        ax[1].plot(s.phase_deg, s.CM_min, color=f"C{i}", ls="--", label=f"CM min {lab}")
    for a, yl in ((ax[0], "CL"), (ax[1], "CM about c/4")):
        a.set_xlabel("phase shift phi [deg]")
        a.set_ylabel(yl)
        a.set_xticks(range(0, 361, 60))
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    ax[0].set_title("extremes over one pitch period", fontsize=10)
    return save_figure(fig, path, dpi=_DPI)
