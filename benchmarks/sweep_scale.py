"""Benchmark: compiled, cached trim + linearisation sweeps against their baselines.

Parts, each in its own Python process (so "cold" really starts from nothing and peak
memory is the part's own, ``resource.getrusage(RUSAGE_SELF).ru_maxrss``):

1. **cold**: a fresh, empty compiled-Function cache; one 100,000-point trim +
   linearisation sweep of the Aerosonde (speed 18-40 m/s x altitude 0-3000 m x flap
   -10..10 deg, 50 x 40 x 50, 11 kg), code generation and C compilation included.
2. **warm**: a new process with that cache (the library is loaded, not compiled: the
   cache's hit flag is printed); the first sweep, then the median of repeats, per point;
   trim alone the same way; and the baselines measured in the same process:
   - ``scipy.optimize.root`` (hybr) on the plain-numpy equations
     (benchmarks/aerosonde_numpy.py) + ``control.linearize`` of a ``NonlinearIOSystem``
     of the same ``f``, point by point, on an evenly spread subset;
   - a vectorised numpy Newton on the same plain-numpy equations (all points at once,
     complex-step Jacobian), for trim alone;
   - agreement with the single-point solver (``trimopt.trim`` + ``trimopt.linearize``)
     on the subset.
3. **million**: a 1,000,000-point trim + linearisation sweep (100 x 100 x 100) into a
   SQLite store, ``collect=False``: wall time and peak memory.

Run:  .venv/bin/python benchmarks/sweep_scale.py [--baseline-points 400] [--repeats 3]
      [--skip-million] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent


def _grid(model, n=(50, 40, 50)):
    from trimopt.sweeps.grid import make_grid

    return make_grid(np.linspace(18, 40, n[0]), np.linspace(0, 3000, n[1]),
                     flap=np.radians(np.linspace(-10, 10, n[2])), mass=11.0, model=model)


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def part_cold(args) -> dict:
    from trimopt import load_model
    from trimopt.sweeps.batch import BatchPlan
    from trimopt.sweeps.cache import compile_cached
    from trimopt.sweeps.runner import run_sweep

    t0 = time.perf_counter()
    model = load_model("aerosonde")
    grid = _grid(model)
    plan = BatchPlan(model, chunk_size=args.chunk_size)
    r = compile_cached(plan.point_fn, plan.options(), map_size=plan.chunk_size)
    t_compile = r.seconds
    sw = run_sweep(model, grid, chunk_size=args.chunk_size)
    total = time.perf_counter() - t0
    return {"points": grid.size, "cold_total_s": total, "compile_s": t_compile,
            "cache_hit": r.hit, "compiled": r.compiled,
            "converged": int((sw.table.status == "converged").sum()), "peak_mb": _peak_mb()}


def _numpy_newton(P, V, h, df, mass, z0, tol=1e-10, max_iter=30):
    """Vectorised Newton on the plain-numpy equations, complex-step Jacobian."""
    import aerosonde_numpy_vec as vec

    z = np.array(z0, float)  # (3, N): alpha, elevator, thrust
    N = z.shape[1]
    done = np.zeros(N, bool)
    for _ in range(max_iter):
        F = np.array(vec.trim_residual(z, P, V, h, df, mass))
        done = np.all(np.abs(F) < tol, axis=0)
        if done.all():
            break
        J = np.empty((N, 3, 3))
        for j in range(3):
            zc = z.astype(complex)
            zc[j] += 1e-30j
            J[:, :, j] = (np.array(vec.trim_residual(zc, P, V, h, df, mass)).imag / 1e-30).T
        step = np.linalg.solve(J, F.T[:, :, None])[:, :, 0].T
        z = np.where(done[None, :], z, z - step)
    return z, done


def part_warm(args) -> dict:
    import control
    from scipy.optimize import root

    sys.path.insert(0, str(HERE))
    import aerosonde_numpy as ref

    from trimopt import linearize, load_model, trim
    from trimopt.sweeps.batch import BatchPlan
    from trimopt.sweeps.cache import compile_cached
    from trimopt.sweeps.runner import run_sweep

    t0 = time.perf_counter()
    model = load_model("aerosonde")
    grid = _grid(model)
    plan = BatchPlan(model, chunk_size=args.chunk_size)
    hit = compile_cached(plan.point_fn, plan.options(), map_size=plan.chunk_size)
    sw = run_sweep(model, grid, chunk_size=args.chunk_size)
    first = time.perf_counter() - t0
    N = grid.size
    times = []
    for _ in range(args.repeats):
        t1 = time.perf_counter()
        sw = run_sweep(model, grid, chunk_size=args.chunk_size)
        times.append(time.perf_counter() - t1)
    t_lin = statistics.median(times)
    run_sweep(model, grid, chunk_size=args.chunk_size, linearize=False)  # load its library
    trim_times = []
    for _ in range(args.repeats):
        t1 = time.perf_counter()
        run_sweep(model, grid, chunk_size=args.chunk_size, linearize=False)
        trim_times.append(time.perf_counter() - t1)
    t_trim = statistics.median(trim_times)
    table, lin = sw.table, sw.linear

    # vectorised numpy Newton, trim alone, all points at once, same start
    P = ref.params_from_data(model.data)
    pr = plan.problem
    cols = table.conditions
    z0, c = plan.inputs({k: cols[k] for k in ("speed", "altitude", "gamma", "flap", "mass")})
    order = [pr.unknowns.index(n) for n in ("alpha", "elevator", "thrust")]
    np_times = []
    for _ in range(args.repeats):
        t1 = time.perf_counter()
        zn, conv_np = _numpy_newton(P, cols["speed"], cols["altitude"], cols["flap"],
                                    cols["mass"], z0[order])
        np_times.append(time.perf_counter() - t1)
    t_np = statistics.median(np_times)
    ours = np.vstack([table.x[:, 1], table.u[:, 0], table.u[:, 2]])
    both = conv_np & (table.status != "not converged")
    np_diff = float(np.max(np.abs(zn[:, both] - ours[:, both])))

    # baselines point by point on an evenly spread subset
    pick = np.linspace(0, N - 1, args.baseline_points).astype(int)
    f = model.f

    def updfcn(t, x, u, params):
        return np.array(f(x, u, params["p"])).ravel()

    iosys = control.NonlinearIOSystem(updfcn, None, inputs=model.nu, outputs=model.nx,
                                      states=model.nx, params={"p": table.p[0]}, name="ac")
    ik = [model.states.index(s) for s in ("V", "alpha", "q", "theta")]
    t1 = time.perf_counter()
    sols = []
    for i in pick:
        s = root(ref.trim_residual, z0[order, i],
                 args=(P, cols["speed"][i], cols["altitude"][i], cols["flap"][i],
                       cols["mass"][i]), method="hybr", tol=1e-12)
        alpha, de, T = s.x
        x = np.array([cols["speed"][i], alpha, 0.0, alpha, cols["altitude"][i], 0.0])
        u = np.array([de, cols["flap"][i], T])
        L = control.linearize(iosys, x, u, params={"p": table.p[i]})
        sols.append((s, np.asarray(L.A)[np.ix_(ik, ik)]))
    t_base = (time.perf_counter() - t1) / pick.size

    # agreement with the single-point solver on the subset
    worst_x, worst_AB, worst_fd = 0.0, 0.0, 0.0
    for k, i in enumerate(pick):
        r = trim(model, float(cols["speed"][i]), float(cols["altitude"][i]),
                 flap=float(cols["flap"][i]), mass=float(cols["mass"][i]),
                 raise_on_failure=False)
        worst_x = max(worst_x, float(np.max(np.abs(np.r_[table.x[i] - r.x, table.u[i] - r.u]))))
        if r.ok:
            L = linearize(model, r)
            for M, R in ((lin.A[i], L.A), (lin.B[i], L.B)):
                worst_AB = max(worst_AB, float(np.max(np.abs(M - R)) / np.max(np.abs(R))))
            worst_fd = max(worst_fd, float(np.max(np.abs(sols[k][1] - lin.A[i]))
                                           / np.max(np.abs(lin.A[i]))))
    return {
        "points": N, "cache_hit": hit.hit, "compiled": hit.compiled,
        "load_s": hit.seconds, "first_sweep_new_process_s": first,
        "trim_lin_warm_s": t_lin, "trim_lin_us_per_point": t_lin / N * 1e6,
        "trim_warm_s": t_trim, "trim_us_per_point": t_trim / N * 1e6,
        "numpy_newton_s": t_np, "numpy_newton_us_per_point": t_np / N * 1e6,
        "ratio_trim_vs_numpy_newton": t_np / t_trim,
        "scipy_root_control_linearize_us_per_point": t_base * 1e6,
        "ratio_trim_lin_vs_scipy_control": t_base / (t_lin / N),
        "baseline_points": int(pick.size), "converged": int((table.status == "converged").sum()),
        "fallback_points": sw.fallback,
        "max_abs_diff_x_u_vs_single_point": worst_x,
        "max_rel_diff_A_B_vs_single_point": worst_AB,
        "max_abs_diff_vs_numpy_newton": np_diff,
        "max_rel_diff_A_vs_control_linearize": worst_fd,
        "peak_mb": _peak_mb(), "repeats": args.repeats,
    }


def part_million(args) -> dict:
    from trimopt import load_model
    from trimopt.sweeps.runner import run_sweep

    model = load_model("aerosonde")
    grid = _grid(model, (100, 100, 100))
    with tempfile.TemporaryDirectory() as tmp:
        db = Path(tmp) / "million.sqlite"
        t0 = time.perf_counter()
        sw = run_sweep(model, grid, chunk_size=args.chunk_size, store=db, collect=False)
        dt = time.perf_counter() - t0
        size = db.stat().st_size
    return {"points": grid.size, "seconds": dt, "us_per_point": dt / grid.size * 1e6,
            "chunks": sw.chunks, "fallback_points": sw.fallback,
            "store_mb": size / 2**20, "peak_mb": _peak_mb()}


def _run_part(name, args, env) -> dict:
    cmd = [sys.executable, __file__, "--part", name, "--chunk-size", str(args.chunk_size),
           "--repeats", str(args.repeats), "--baseline-points", str(args.baseline_points)]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"part {name} failed:\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("cold", "warm", "million"))
    ap.add_argument("--chunk-size", type=int, default=4096)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--baseline-points", type=int, default=400)
    ap.add_argument("--skip-million", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.part:
        sys.path.insert(0, str(HERE))
        res = {"cold": part_cold, "warm": part_warm, "million": part_million}[args.part](args)
        print(json.dumps(res))
        return 0
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, TRIMOPT_CACHE_DIR=cache)
        res = {"cold": _run_part("cold", args, env), "warm": _run_part("warm", args, env)}
        if not args.skip_million:
            res["million"] = _run_part("million", args, env)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    c, w = res["cold"], res["warm"]
    print(f"grid: {w['points']} points ({w['converged']} converged, "
          f"{w['fallback_points']} via the single-point fallback), chunk {args.chunk_size}")
    print(f"cold (new process, empty cache): {c['cold_total_s']:.2f} s in all, of which "
          f"compiling {c['compile_s']:.2f} s; peak memory {c['peak_mb']:.0f} MB")
    print(f"warm (new process, cache hit = {w['cache_hit']}): library loaded in "
          f"{w['load_s'] * 1e3:.1f} ms; first sweep {w['first_sweep_new_process_s']:.2f} s "
          "including imports and model")
    print(f"trim + linearisation, warm: {w['trim_lin_us_per_point']:.2f} us/point "
          f"(median {w['trim_lin_warm_s']:.3f} s; target <= 2 us)")
    print(f"scipy.optimize.root + control.linearize: "
          f"{w['scipy_root_control_linearize_us_per_point']:.0f} us/point over "
          f"{w['baseline_points']} points: ratio {w['ratio_trim_lin_vs_scipy_control']:.0f}x "
          "(target >= 200x)")
    print(f"trim alone: {w['trim_us_per_point']:.2f} us/point; vectorised numpy Newton "
          f"{w['numpy_newton_us_per_point']:.2f} us/point: ratio "
          f"{w['ratio_trim_vs_numpy_newton']:.1f}x (target >= 2x)")
    print(f"agreement: x, u vs single-point trim {w['max_abs_diff_x_u_vs_single_point']:.1e}; "
          f"A, B vs linearize {w['max_rel_diff_A_B_vs_single_point']:.1e} (relative); "
          f"numpy Newton {w['max_abs_diff_vs_numpy_newton']:.1e}; control.linearize "
          f"{w['max_rel_diff_A_vs_control_linearize']:.1e} (its differences)")
    print(f"peak memory of the warm process (100,000 points collected): {w['peak_mb']:.0f} MB")
    if "million" in res:
        m = res["million"]
        print(f"1,000,000-point trim + linearisation into a store: {m['seconds']:.1f} s "
              f"({m['us_per_point']:.2f} us/point), store {m['store_mb']:.0f} MB, peak memory "
              f"{m['peak_mb']:.0f} MB (target < 2048 MB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
