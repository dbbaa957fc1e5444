"""Report section and figures: unsteady loads on the airfoil with its flap (paper Secs. III-VI).

Theodorsen's function and the error of its approximations, the dual loops of CL and CM
against alpha for the phase shifts of the paper's Figs. 12-27 and the scan of CL max/min
over the phase shift. The plotting functions (matplotlib, Agg backend) are also used by
``trimopt loads --plot``.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from trimopt.plots.common import pyplot, save_figure
from trimopt.report import Section

__all__ = [
    "plot_dual_loops",
    "plot_phase_scan",
    "plot_problem_loops",
    "plot_theodorsen",
    "section",
    "write_figures",
]

DEG = 180 / math.pi


def _plt():
    return pyplot()


def _save(fig, path) -> Path:
    return save_figure(fig, path, dpi=90)


def _extremes(t, d):
    """Indices of the extremes of delta(t) (the numbered points of paper Figs. 12-14)."""
    i = [j for j in range(1, len(d) - 1) if (d[j] - d[j - 1]) * (d[j + 1] - d[j]) < 0]
    return i


def _loop_axes(axc, axm, axt, res, ref=None, label=""):
    a = res.alpha * DEG
    if ref is not None:
        axc.plot(ref.alpha * DEG, ref["CL"], color="0.6", ls="--", lw=1,
                 label="pitch only (flap fixed)")
        axm.plot(ref.alpha * DEG, ref["CM_c4"], color="0.6", ls="--", lw=1)
    axc.plot(a, res["CL"], color="C0", lw=1.5, label=label or "pitch and flap")
    axm.plot(a, res["CM_c4"], color="C3", lw=1.5)
    ext = _extremes(res.t, res.delta)
    for n, j in enumerate(ext, 1):
        axc.annotate(str(n), (a[j], res["CL"][j]), fontsize=7, color="k",
                     xytext=(2, 2), textcoords="offset points")
        axc.plot(a[j], res["CL"][j], "k.", ms=4)
        axt.annotate(str(n), (res.t[j], res.delta[j] * DEG), fontsize=7,
                     xytext=(2, 2), textcoords="offset points")
    axt.plot(res.t, a, color="C0", label="alpha")
    axt.plot(res.t, res.delta * DEG, color="C2", label="delta")
    for ax in (axc, axm, axt):
        ax.grid(True, alpha=0.3)
    axc.set_ylabel("CL")
    axm.set_ylabel("CM about c/4")
    axm.set_xlabel("alpha [deg]")
    axt.set_xlabel("t [s]")
    axt.set_ylabel("angle [deg]")


def plot_dual_loops(results, path, labels=None, title="", refs=None) -> Path:
    """CL and CM (quarter chord) against alpha, and alpha, delta against t: one column per
    result (paper Figs. 12-18 layout, the extremes of delta numbered)."""
    plt = _plt()
    n = len(results)
    fig, ax = plt.subplots(3, n, figsize=(3.6 * n + 0.6, 7.4), squeeze=False,
                           gridspec_kw={"height_ratios": [3, 3, 1.6]}, constrained_layout=True)
    for j, res in enumerate(results):
        ref = refs[j] if refs else None
        _loop_axes(ax[0, j], ax[1, j], ax[2, j], res, ref, (labels or [""] * n)[j])
        lab = (labels or [""] * n)[j]
        ax[0, j].set_title(lab, fontsize=9)
    ax[0, 0].legend(fontsize=7, loc="upper left")
    ax[2, 0].legend(fontsize=7, loc="lower left", ncol=2)
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def plot_problem_loops(problem, loops, path, pitch_only=None) -> Path:
    """The dual loops of a problem file, titled with the paper's figure numbers."""
    labels = []
    for i, ph in enumerate(problem.phases_deg):
        fig = problem.figures[i] if problem.figures else ""
        labels.append(f"{fig}: phi = {ph:g} deg" if fig else f"phi = {ph:g} deg")
    title = (f"{problem.model}, M = {problem.mach:g}, alpha = {problem.alpha0_deg:g} "
             f"+ {problem.dalpha_deg:g} sin(2 pi {problem.f_alpha:g} t) deg, delta = "
             f"{problem.delta0_deg:g} + {problem.ddelta_deg:g} sin(2 pi {problem.f_delta:g} t "
             f"+ phi) deg ({problem.approximation} C(k))")
    refs = [pitch_only] * len(loops) if pitch_only is not None else None
    return plot_dual_loops(loops, path, labels=labels, title=title, refs=refs)


def plot_theodorsen(path, errors) -> Path:
    """C(k) exact and approximated (F and -G), and the relative error against k."""
    plt = _plt()
    from trimopt.airfoil.theodorsen import theodorsen_exact

    k = np.logspace(-3, 1, 400)
    ex = theodorsen_exact(k)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    ax[0].semilogx(k, ex.real, "k", lw=2, label="F exact")
    ax[0].semilogx(k, -ex.imag, "k", lw=2, ls="--", label="-G exact")
    for i, e in enumerate(errors):
        from trimopt.airfoil.theodorsen import get_approximation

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
    return _save(fig, path)


def plot_phase_scan(scans, path, labels=None) -> Path:
    """CL max and min over the pitch period against the phase shift phi."""
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    for i, s in enumerate(scans):
        lab = (labels or [""] * len(scans))[i]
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
    return _save(fig, path)


def write_figures(figdir) -> dict:
    """Run the embedded unsteady-load problems and write their figures into ``figdir``.

    Returns a dict of what was computed (figure paths, errors, scans, loops) for the
    Markdown of the report and for ``docs/``.
    """
    from trimopt.io.airfoil_file import load_loads_problem
    from trimopt.airfoil.theodorsen import approximation_error
    from trimopt.airfoil.unsteady import loads_case, run_problem

    figdir = Path(figdir)
    out = {"figures": [], "problems": {}}
    errs = [approximation_error("table1"), approximation_error("jones")]
    out["errors"] = errs
    out["figures"].append(plot_theodorsen(figdir / "theodorsen_error.png", errs))
    names = ["loads_fig12_14", "loads_fig15_18", "loads_fig19_21", "loads_fig22_24",
             "loads_fig25_27", "loads_phase_scan_m06"]
    scans, scan_labels = [], []
    for name in names:
        prob = load_loads_problem(name)
        loops, scan = run_problem(prob)
        pitch_only = loads_case(prob.model, mach=prob.mach, alpha0_deg=prob.alpha0_deg,
                                dalpha_deg=prob.dalpha_deg, f_alpha=prob.f_alpha,
                                delta0_deg=prob.delta0_deg, ddelta_deg=0.0,
                                f_delta=prob.f_delta, phase_deg=0.0, periods=prob.periods,
                                samples_per_period=prob.samples_per_period,
                                approximation=prob.approximation,
                                prandtl_glauert=prob.prandtl_glauert)
        if prob.figures:
            out["figures"].append(plot_problem_loops(prob, loops, figdir / f"{name}.png",
                                                     pitch_only))
        if scan is not None:
            scans.append(scan)
            scan_labels.append(f"M = {prob.mach:g}" + (" (P-G)" if prob.prandtl_glauert else ""))
        out["problems"][name] = (prob, loops, scan, pitch_only)
    if scans:
        out["figures"].append(plot_phase_scan(scans, figdir / "loads_phase_scan.png",
                                              scan_labels))
    out["scans"] = list(zip(scan_labels, scans))
    return out


def section(outdir: Path) -> Section:
    """The unsteady-loads section of ``trimopt demo``."""
    from trimopt.airfoil.unsteady import HarmonicMotion, periodic_response, simulate
    from trimopt.io.catalog import load_model
    from trimopt.io.writers import write_atomic

    outdir = Path(outdir)
    t0 = time.perf_counter()
    res = write_figures(outdir / "figures")
    md = [("Airfoil and flap loads from the state-space model of Krzysiak & Narkiewicz "
          "Sec. III (corrected, see `docs/unsteady.md`): NACA 0012 wind-tunnel model, "
          "chord 0.18 m, pitch axis 35 %, hinge 80 %, attached incompressible flow."), "",
          "### Theodorsen's function and its approximations", "",
          "| approximation | states | worst relative error, 0.01 <= k <= 1 | at k |",
          "|---|---|---|---|"]
    for e in res["errors"]:
        n = 3 if e.name == "table1" else 2
        md.append(f"| {e.name} | {n} | {e.worst:.3%} | {e.k_worst:.4g} |")
    md += ["", "| k | " + " | ".join(f"{e.name} rel. error | {e.name} phase error [deg]"
                                   for e in res["errors"]) + " |",
           "|---|" + "---|---|" * len(res["errors"])]
    for k in (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0):
        cells = []
        for e in res["errors"]:
            i = int(np.argmin(np.abs(e.k - k)))
            cells += [f"{e.relative[i]:.2%}", f"{e.phase_error_deg()[i]:+.3f}"]
        md.append(f"| {k:g} | " + " | ".join(cells) + " |")
    for e in res["errors"]:
        write_atomic(outdir / f"theodorsen_{e.name}_error.csv", e.to_csv())
    md += ["", ("(relative error `|C_approx - C|/|C|`; full tables in "
           "`theodorsen_table1_error.csv`, `theodorsen_jones_error.csv`)"), "",
           "![Theodorsen](figures/theodorsen_error.png)", ""]
    # time domain against frequency domain for the Fig. 12 case
    m = load_model("naca0012_flap")
    prob, _loops, _scan, _pitch_only = res["problems"]["loads_fig12_14"]
    mo = HarmonicMotion(U=prob.mach * m.data.speed_of_sound, alpha0=math.radians(4),
                        dalpha=math.radians(6), f_alpha=5, ddelta=math.radians(5.4),
                        f_delta=10, phase_delta=math.radians(148))
    t = np.linspace(0, 6 * mo.period, 6 * 144 + 1)
    td = simulate(m, mo, t)
    fd = periodic_response(m, mo, t)
    last = t >= 5 * mo.period - 1e-12
    err = max(np.max(np.abs(td[n][last] - fd[n][last])) / np.max(np.abs(fd[n][last]))
              for n in ("CL", "CM_c4", "CM_axis", "CH"))
    md += ["### Dual loops (paper Figs. 12-27)", "",
           (f"Time-domain simulation (CVODES, Table 1 states) against the frequency-domain "
           f"periodic response in the 6th period of the Fig. 12 case: largest difference "
           f"{err:.1e} of the largest |load|."), ""]
    for name, (p, lp, sc, po) in res["problems"].items():
        if not p.figures:
            continue
        md += [f"**{p.description}** (`problems/{name}.toml`)", "",
               "| figure | phi [deg] | CL min | CL max | CM_c4 min | CM_c4 max |",
               "|---|---|---|---|---|---|"]
        for fig, ph, r in zip(p.figures, p.phases_deg, lp):
            md.append(f"| {fig} | {ph:g} | {r['CL'].min():.3f} | {r['CL'].max():.3f} | "
                      f"{r['CM_c4'].min():.4f} | {r['CM_c4'].max():.4f} |")
        md += [(f"| pitch only | - | {po['CL'].min():.3f} | {po['CL'].max():.3f} | "
               f"{po['CM_c4'].min():.4f} | {po['CM_c4'].max():.4f} |"), "",
               f"![{name}](figures/{name}.png)", ""]
        write_atomic(outdir / f"{name}.csv", lp[0].to_csv())
    md += ["### CL max and min over the phase shift", ""]
    for lab, sc in res["scans"]:
        i, j = int(np.argmax(sc.CL_max)), int(np.argmin(sc.CL_max))
        md.append(f"- {lab}: CL max is largest ({sc.CL_max[i]:.3f}) at phi = "
                  f"{sc.phase_deg[i]:g} deg and smallest ({sc.CL_max[j]:.3f}) at phi = "
                  f"{sc.phase_deg[j]:g} deg.")
        write_atomic(outdir / f"loads_phase_scan_{lab.split()[2]}.csv", sc.to_csv())
    md += ["", ("With the phase of Eq. 32 the theory puts the largest CL max at phi = 270 deg, "
           "where the flap's maximum coincides with the pitch maximum, and the smallest at "
           "90 deg. The paper measured the largest CL max for phi of about 0-50 and 270-360 "
           "deg and the smallest for about 100-220 deg (Sec. V.C): the same alternation, "
           "shifted by some 50 deg, with stall the theory does not model."),
           "", "![phase scan](figures/loads_phase_scan.png)", ""]
    md.append(f"_Computed in {time.perf_counter() - t0:.1f} s._")
    return Section("Unsteady airfoil and flap loads", "\n".join(md),
                   [str(f) for f in res["figures"]])
