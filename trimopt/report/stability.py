"""Report section and figures: dynamic stability (thesis Ch. 4).

Linearisation at the thesis condition, modes and MIL-F-8785C levels, roots and
frequency/damping against airspeed (tracked along a trim table), controllability and
observability, and the flap-step comparison of thesis Fig. 4.3. The plotting functions
here (matplotlib, Agg backend) are also used by ``trimopt step``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from trimopt.plots.common import pyplot, save_figure
from trimopt.report import Section

__all__ = ["section", "plot_step", "plot_roots", "plot_modes_vs_speed", "speed_study"]

DEG = 180 / math.pi


def _plt():
    return pyplot()


def _save(fig, path) -> Path:
    return save_figure(fig, path, dpi=110)


def plot_step(resp, path) -> Path:
    """Input, V and alpha against time: nonlinear, linear and static (thesis Fig. 4.3)."""
    plt = _plt()
    fig, ax = plt.subplots(3, 1, figsize=(7.0, 7.5), sharex=True)
    unit = resp.units.get(resp.input, "-")
    k = DEG if unit == "rad" else 1.0
    u0 = resp.initial.get(resp.input, 0.0)
    t = resp.t
    ax[0].step([t[0], t[0], t[-1]], [0.0, resp.amplitude * k, resp.amplitude * k],
               where="post", color="k")
    ax[0].set_ylabel(f"{resp.input} step [{'deg' if unit == 'rad' else unit}]")
    del u0
    for a, name, scale, lab in ((ax[1], "V", 1.0, "V [m/s]"),
                                (ax[2], "alpha", DEG, "alpha [deg]")):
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
    return _save(fig, path)


def speed_study(model, speeds, altitude=200.0, mass=11.0, flap=0.0):
    """Trim table over speed, batch linearisation and tracked modes."""
    from trimopt.linear.linearization import linearize_table
    from trimopt.linear.modal import track_modes
    from trimopt.steady.tables import trim_table

    tab = trim_table(model, speed=np.asarray(speeds, float), altitude=altitude, mass=mass,
                     flap=flap)
    batch = linearize_table(model, tab)
    V = np.asarray(speeds, float)
    track = track_modes(batch.A, batch.states, V, V0=V)
    return tab, batch, track


def plot_roots(track, path, title="") -> Path:
    """Eigenvalues against airspeed in the complex plane (short period and phugoid)."""
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(10.5, 4.2), constrained_layout=True)
    V = track.parameter
    for b, name in enumerate(track.branch_mode):
        ev = track.eigenvalues[:, b]
        ok = np.isfinite(ev)
        if not ok.any():
            continue
        a = ax[0] if name == "short_period" else ax[1]
        sc = a.scatter(ev[ok].real, ev[ok].imag, c=V[ok], cmap="viridis", s=14)
    for a, t in zip(ax, ("short period", "phugoid")):
        a.axvline(0, color="k", lw=0.8)
        a.set_xlabel("real part [1/s]")
        a.set_ylabel("imaginary part [rad/s]")
        a.set_title(t)
        a.grid(True, alpha=0.3)
    fig.colorbar(sc, ax=ax, label="airspeed [m/s]")
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def plot_modes_vs_speed(track, path, title="") -> Path:
    """Natural frequency and damping ratio of the tracked modes against airspeed."""
    plt = _plt()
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
    return _save(fig, path)


def section(outdir: Path) -> Section:
    """The stability section of ``trimopt demo``."""
    from trimopt.io.catalog import load_model
    from trimopt.io.writers import write_atomic
    from trimopt.linear.analysis import analyse
    from trimopt.linear.derivatives import compare_with_exact
    from trimopt.linear.responses import step_response
    from trimopt.steady.trimming import trim

    outdir = Path(outdir)
    figs = []
    md = ["### Linearisation at the thesis condition", "",
          "30 m/s, ISA 200 m, 11 kg, zero flap; exact Jacobians of the model's equations, "
          "states (V, alpha, q, theta), inputs (elevator, flap, thrust).", ""]
    m = load_model("aerosonde")
    r = trim(m, 30.0, 200.0, mass=11.0)
    d = analyse(m, r)
    A = np.array(d["A"])
    md += ["| A | " + " | ".join(d["states"]) + " |", "|---" * (len(d["states"]) + 1) + "|"]
    for name, row in zip(d["states"], A):
        md.append(f"| {name} | " + " | ".join(f"{v:.4g}" for v in row) + " |")
    md += ["", "| mode | wn [rad/s] | zeta | period [s] | t_half [s] |", "|---|---|---|---|---|"]
    for mo in d["modes"]:
        md.append(f"| {mo['name']} | {mo['wn_rad_s']:.4g} | {mo['zeta']:.4g} | "
                  f"{mo['period_s']:.4g} | {mo['t_half_s']:.4g} |")
    hq = d["handling_qualities"]
    md += ["", f"Stable: **{d['stable']}**; controllable: "
           f"**{d['controllability']['controllable']}**; observable from "
           f"{d['observability']['sensor_set']}: **{d['observability']['observable']}** "
           "(thesis Sec. 4.1: stable, controllable, observable).", "",
           f"MIL-F-8785C Class I, Category {hq['category']}: "
           + ", ".join(f"{k} Level {v}" for k, v in hq["levels"].items())
           + f"; overall Level {hq['level']} (CAP = {hq['cap']:.3g}, n/alpha = "
           f"{hq['n_alpha_g_rad']:.3g} g/rad).", ""]
    cmp = compare_with_exact(m, r)
    md += ["### Classical stability derivatives (thesis App. B) against the exact model", "",
           "| mode | exact wn | App. B as printed | App. B completed | exact zeta | "
           "as printed | completed |", "|---|---|---|---|---|---|---|"]
    for mo in ("short_period", "phugoid"):
        e, p, c = (cmp["modes"][k][mo] for k in ("exact", "as_printed", "completed"))
        md.append(f"| {mo} | {e['wn']:.4g} | {p['wn']:.4g} | {c['wn']:.4g} | "
                  f"{e['zeta']:.4g} | {p['zeta']:.4g} | {c['zeta']:.4g} |")
    md += ["", "The differences are explained term by term in `docs/linearization.md`.", ""]
    for name in ("aerosonde", "aerosonde-adaptive"):
        mod = load_model(name)
        tab, _, track = speed_study(mod, np.arange(18.0, 48.5, 1.0))
        f1 = plot_roots(track, outdir / "figures" / f"stability_roots_{name}.png",
                        f"{name}: roots against airspeed (200 m, 11 kg, zero flap)")
        f2 = plot_modes_vs_speed(track, outdir / "figures" / f"stability_modes_{name}.png",
                                 f"{name}: modes against airspeed (200 m, 11 kg, zero flap)")
        figs += [str(f1), str(f2)]
        md += [f"### {name}: modes against airspeed", "",
               f"{int(tab.ok.sum())} of {tab.n} speeds trimmed, linearised in one batch, "
               "modes tracked so that branches do not swap.", "",
               f"![roots](figures/{f1.name})", "", f"![modes](figures/{f2.name})", ""]
    s = step_response(m, r, input="flap", amplitude=5.0 / DEG, duration=300.0, samples=601)
    f3 = plot_step(s, outdir / "figures" / "stability_step_flap.png")
    write_atomic(outdir / "stability_step_flap.csv", s.to_csv())
    figs.append(str(f3))
    md += ["### Flap step (thesis Fig. 4.3)", "",
           "A 5 deg flap step at 30 m/s with elevator and thrust held: nonlinear (CVODES "
           "on the full model), linear (python-control on the exact linearisation) and "
           "static (the new steady state). Final speed: nonlinear "
           f"{s.nonlinear['V'][-1]:.3f} m/s, linear {s.linear['V'][-1]:.3f} m/s, static "
           f"{s.static['V']:.3f} m/s; largest linear/nonlinear difference in V "
           f"{s.difference('V'):.3f} m/s (second order in the step).", "",
           f"![step](figures/{f3.name})", ""]
    return Section(title="Dynamic stability", markdown="\n".join(md), figures=figs)
