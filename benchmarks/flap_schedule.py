"""Benchmark: the static flap schedule over 21 speeds with one NLP built once.

Measures (medians of repeated runs in the same process):
- build time of the one parametric NLP (ScheduleNLP);
- the 21-point NLP sweep (both elevator branches, warm-started), i.e. the Ipopt part;
- the whole flap_schedule call (zero-flap and Eq. 4.1 references, dense scan, modes);
- ratios against rebuilding the NLP for every point and against cold starts;
- the same build, sweep and whole call with the flap's profile increment from the section
  polar (``aerosonde-adaptive-section``, docs/section_polar.md), as ratios to the parabola
  model's in the same run.

- ``--compiled``: the references' trims on the batch engine's compiled Function (the
  default) against the CasADi virtual machine, warm, interleaved in the same run: the
  public ``trimopt.flap_schedule`` (``compile=False`` is the virtual machine) and the
  command ``trimopt schedule schedule_aerosonde_drag --json`` (new processes, the second
  with ``TRIMOPT_NO_COMPILE=1``), medians and ratios.

Run: .venv/bin/python benchmarks/flap_schedule.py [--no-section | --section-only |
--compiled]
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from trimopt import load_model
from trimopt.optimal.schedule import ScheduleNLP, flap_schedule

SPEEDS = np.arange(20.0, 41.0, 1.0)  # 21 speeds
REPEATS = 7


def _median(fn, n=REPEATS):
    ts = []
    out = None
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), out


def section_ratios() -> None:
    """The schedule with the section-polar model against the parabola model, interleaved.

    Each repeat times the parabola model and then the section model back to back (build,
    warm-started sweep, whole call), so a change of the machine's load between the two
    affects both; the ratios are of the medians and the median of the per-repeat ratios.
    """
    models = {"parabola": load_model("aerosonde-adaptive"),
              "section": load_model("aerosonde-adaptive-section")}
    nlps = {k: ScheduleNLP(m, "drag") for k, m in models.items()}
    t = {k: {"build": [], "sweep": [], "whole": []} for k in models}
    ok = {}
    for _ in range(REPEATS):
        for k, m in models.items():
            t0 = time.perf_counter()
            ScheduleNLP(m, "drag")
            t[k]["build"].append(time.perf_counter() - t0)
            s = flap_schedule(m, SPEEDS, 200.0, mass=11.0, scan=0, nlp=nlps[k])
            t[k]["sweep"].append(s.solve_seconds)
            ok[k] = (int(np.sum(s.point_ok)), int(np.sum(s.iterations)))
            t0 = time.perf_counter()
            flap_schedule(m, SPEEDS, 200.0, mass=11.0, scan=81)
            t[k]["whole"].append(time.perf_counter() - t0)
    print(f"aerosonde-adaptive-section (flap increment from the SD7062 section polar) against "
          f"aerosonde-adaptive, interleaved, medians of {REPEATS}:")
    for key, label in (("build", "NLP build (once)"), ("sweep", "21-point Ipopt sweep (warm)"),
                       ("whole", "whole flap_schedule (refs + scan)")):
        a, b = (statistics.median(t[k][key]) for k in ("parabola", "section"))
        pair = statistics.median(y / x for x, y in zip(t["parabola"][key], t["section"][key]))
        print(f"  {label:<34} {a * 1e3:8.1f} ms -> {b * 1e3:8.1f} ms   (x{b / a:.2f}; "
              f"median of pair ratios x{pair:.2f})")
    for k in models:
        print(f"  {k}: {ok[k][0]}/21 converged, {ok[k][1]} iterations")


def _scan_newton_loop(m, z0, V, M, n=81):
    """The dense scan as it was trimmed before the engine (the baseline): Newton in the
    virtual machine (``solve_newton_batch``), one batched solve per flap angle, continued
    outward from zero flap, the objective evaluated at each answer."""
    from trimopt.optimal.schedule_references import _within_bounds
    from trimopt.steady.newton import solve_newton_batch
    from trimopt.steady.problem import TrimProblem

    tp0 = TrimProblem(m, fixed=("V", "flap"))
    lo, hi = m.bounds["flap"]
    grid = np.linspace(lo, hi, n)
    start = int(np.argmin(np.abs(grid)))
    N = V.size
    xup, g = tp0.xup_fn.map(N), m.g.map(N)
    best = np.full(N, np.inf)
    for direction in (range(start, n), range(start, -1, -1)):
        z = z0.copy()
        for k in direction:
            C = tp0.conditions(200.0, 0.0, 1.0, M, {"V": V, "flap": np.full(N, grid[k])})
            z_new, F, _ = solve_newton_batch(tp0, C, z)
            ok = np.all(np.abs(F) < 1e-8, axis=0)
            z = np.where(ok[None, :], z_new, z)
            y = np.array(g(*xup(z_new, C)))[m.outputs.index("drag")]
            inb = ok & _within_bounds(m, tp0, z_new)
            best = np.minimum(best, np.where(inb, y, np.inf))
    best[~np.isfinite(best)] = np.nan
    return best


def compiled_ratios(repeats: int = REPEATS, cli_repeats: int = 5) -> None:
    """Compiled references against the virtual machine, API and CLI, warm, interleaved."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    from trimopt.optimal import schedule_references as refs

    m = load_model("aerosonde-adaptive")
    nlp = ScheduleNLP(m, "drag")
    M = np.full(SPEEDS.size, 11.0)
    runs = {"compiled": None, "vm": False}
    # the references alone: zero-flap trims and the 81-angle dense scan
    tr = {k: [] for k in (*runs, "newton loop")}
    for i in range(repeats + 1):
        for k, c in runs.items():
            t0 = time.perf_counter()
            zero = refs._zero_flap_trims(m, 200.0, 0.0, M, SPEEDS, "drag", c)
            scan_v = refs._dense_scan(m, zero["plan"], zero["z"], 200.0, 0.0, M, SPEEDS,
                                      "drag", m.bounds["flap"], 81)[1]
            tr[k].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        base = _scan_newton_loop(m, zero["z"], SPEEDS, M)
        tr["newton loop"].append(time.perf_counter() - t0)
        if i == 0:  # the first round warms the plans and libraries
            tr = {k: [] for k in tr}
    a, b, c = (statistics.median(tr[k]) for k in ("compiled", "vm", "newton loop"))
    print(f"references (zero-flap trims + 81-angle scan, 21 speeds), medians of {repeats}: "
          f"compiled engine {a * 1e3:.1f} ms, engine in the VM {b * 1e3:.1f} ms (x{b / a:.2f}), "
          f"the VM Newton loop of before {c * 1e3:.1f} ms (x{c / a:.2f}); scan optimum "
          f"differs from the loop's by {np.nanmax(np.abs(scan_v - base)):.1e} N")
    for c in runs.values():  # warm: compile (or load) the libraries, build the plans
        flap_schedule(m, SPEEDS, 200.0, mass=11.0, scan=81, nlp=nlp, compile=c)
    t = {k: {"whole": [], "noscan": []} for k in runs}
    for _ in range(repeats):
        for k, c in runs.items():
            t0 = time.perf_counter()
            flap_schedule(m, SPEEDS, 200.0, mass=11.0, scan=81, nlp=nlp, compile=c)
            t[k]["whole"].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            flap_schedule(m, SPEEDS, 200.0, mass=11.0, scan=0, nlp=nlp, compile=c)
            t[k]["noscan"].append(time.perf_counter() - t0)
    print(f"flap_schedule references: compiled engine vs virtual machine, warm, one NLP, "
          f"21 speeds, interleaved, medians of {repeats}:")
    for key, label in (("whole", "flap_schedule, scan 81"), ("noscan", "flap_schedule, no scan")):
        a, b = (statistics.median(t[k][key]) for k in ("compiled", "vm"))
        print(f"  {label:<30} compiled {a * 1e3:7.1f} ms   VM {b * 1e3:7.1f} ms   "
              f"(VM / compiled x{b / a:.2f})")
    exe = Path(sys.executable).with_name("trimopt")
    cmd = [str(exe), "schedule", "schedule_aerosonde_drag", "--json"]
    base = {k: v for k, v in os.environ.items() if k != "TRIMOPT_NO_COMPILE"}
    envs = {"compiled": base, "vm": {**base, "TRIMOPT_NO_COMPILE": "1"}}
    outs = {}
    for env in envs.values():  # warm the cache and the OS file cache
        subprocess.run(cmd, env=env, capture_output=True, check=False)
    tc = {k: [] for k in envs}
    for _ in range(cli_repeats):
        for k, env in envs.items():
            t0 = time.perf_counter()
            r = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
            tc[k].append(time.perf_counter() - t0)
            outs[k] = r.returncode
    a, b = (statistics.median(tc[k]) for k in ("compiled", "vm"))
    print(f"  {' '.join(cmd[1:]):<30} compiled {a:7.2f} s    VM {b:7.2f} s    "
          f"(VM / compiled x{b / a:.2f}; exits {outs['compiled']}, {outs['vm']}; "
          f"medians of {cli_repeats})")


def main() -> None:
    import sys

    if "--compiled" in sys.argv[1:]:
        compiled_ratios()
        return
    if "--section-only" in sys.argv[1:]:
        section_ratios()
        return
    m = load_model("aerosonde-adaptive")
    t_build, nlp = _median(lambda: ScheduleNLP(m, "drag"))
    # NLP sweep only: flap_schedule with the prebuilt NLP and no scan; solve_seconds is the
    # Ipopt loop alone
    sweeps = [flap_schedule(m, SPEEDS, 200.0, mass=11.0, scan=0, nlp=nlp)
              for _ in range(REPEATS)]
    t_sweep = statistics.median(s.solve_seconds for s in sweeps)
    iters = int(np.sum(sweeps[0].iterations))
    ok = int(np.sum(sweeps[0].point_ok))
    t_total, _ = _median(lambda: flap_schedule(m, SPEEDS, 200.0, mass=11.0, scan=81), 3)
    t_noscan, _ = _median(lambda: flap_schedule(m, SPEEDS, 200.0, mass=11.0, scan=0), 3)

    # the alternative: build a new NLP for every point
    def rebuild():
        for V in SPEEDS:
            flap_schedule(m, [V], 200.0, mass=11.0, scan=0)
    t_rebuild, _ = _median(rebuild, 3)

    # cold starts: every point solved from the zero-flap trim without multipliers
    def cold():
        tot = 0.0
        for V in SPEEDS:
            tot += flap_schedule(m, [V], 200.0, mass=11.0, scan=0, nlp=nlp).solve_seconds
        return tot
    cold_runs = [cold() for _ in range(3)]
    t_cold = statistics.median(cold_runs)

    print("flap schedule, aerosonde-adaptive, 21 speeds 20..40 m/s, 200 m, 11 kg, drag")
    print(f"  NLP build (once)                     {t_build * 1e3:8.1f} ms")
    print(f"  21-point Ipopt sweep (warm started)  {t_sweep * 1e3:8.1f} ms   "
          f"({iters} iterations over both elevator branches, {ok}/21 converged)")
    print(f"  build + sweep                        {(t_build + t_sweep) * 1e3:8.1f} ms   "
          f"(target < 300 ms)")
    print(f"  whole flap_schedule (refs + scan)    {t_total * 1e3:8.1f} ms")
    print(f"  whole call without the scan          {t_noscan * 1e3:8.1f} ms")
    print(f"  same, rebuilding the NLP per point   {t_rebuild * 1e3:8.1f} ms   "
          f"(x{t_rebuild / t_noscan:.1f})")
    print(f"  cold starts, one NLP                 {t_cold * 1e3:8.1f} ms   "
          f"(x{t_cold / t_sweep:.2f} the warm-started sweep)")
    if "--no-section" not in sys.argv[1:]:
        section_ratios()


if __name__ == "__main__":
    main()
