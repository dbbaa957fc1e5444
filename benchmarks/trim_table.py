"""Benchmark: a 10,000-point trim table against scipy.optimize.root point by point.

Grid: speed 18-40 m/s (25) x altitude 0-3000 m (20) x flap -10..10 deg (20), Aerosonde
(AeroSim set, thrust input, 11 kg). trimopt solves the table in batches (one mapped CasADi
Newton step per iteration over all points); the baseline solves each point with
``scipy.optimize.root`` (MINPACK hybrd, finite-difference Jacobian) on a plain numpy
version of the same equations (benchmarks/aerosonde_numpy.py), from the same starting
guess. Both are timed in the same run; medians of repeats are reported, plus the largest
difference between the two answers.

Run:  .venv/bin/python benchmarks/trim_table.py [--repeats 5] [--baseline-points 1000]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import root

sys.path.insert(0, str(Path(__file__).parent))
import aerosonde_numpy as ref  # noqa: E402

from trimopt import load_model  # noqa: E402
from trimopt.steady.tables import trim_table  # noqa: E402
from trimopt.steady.problem import TrimProblem  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--baseline-points", type=int, default=1000,
                    help="points of the table the scipy baseline solves (timed per point)")
    args = ap.parse_args()

    model = load_model("aerosonde")
    speed = np.linspace(18, 40, 25)
    alt = np.linspace(0, 3000, 20)
    flap = np.radians(np.linspace(-10, 10, 20))
    mass = 11.0
    t0 = time.perf_counter()
    trim_table(model, speed=speed, altitude=alt, flap=flap, mass=mass)  # builds and compiles
    t_cold = time.perf_counter() - t0
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        table = trim_table(model, speed=speed, altitude=alt, flap=flap, mass=mass)
        times.append(time.perf_counter() - t0)
    t_tab = statistics.median(times)
    N = table.n

    # Baseline on an evenly spread subset, from the same lift-balance guess.
    P = ref.params_from_data(model.data)
    problem = TrimProblem(model, fixed=("V", "flap"))
    cols = table.conditions
    pick = np.linspace(0, N - 1, min(args.baseline_points, N)).astype(int)
    c = problem.conditions(cols["altitude"][pick], cols["gamma"][pick],
                           np.ones(pick.size), cols["mass"][pick],
                           {"V": cols["speed"][pick], "flap": cols["flap"][pick]})
    z0 = problem.guess(c)
    order = [problem.unknowns.index(n) for n in ("alpha", "elevator", "thrust")]
    base_times, diffs, fails = [], [], 0
    for _ in range(max(1, args.repeats // 2)):
        t0 = time.perf_counter()
        sols = []
        for k, i in enumerate(pick):
            s = root(ref.trim_residual, z0[order, k],
                     args=(P, cols["speed"][i], cols["altitude"][i], cols["flap"][i], mass),
                     method="hybr", tol=1e-12)
            sols.append(s)
        base_times.append((time.perf_counter() - t0) / pick.size)
    for k, i in enumerate(pick):
        s = sols[k]
        if not s.success:
            fails += 1
            continue
        ours = np.r_[table.x[i, 1], table.u[i, 0], table.u[i, 2]]
        diffs.append(np.max(np.abs(ours - s.x) / np.maximum(1e-3, np.abs(s.x))))
    t_base_pt = statistics.median(base_times)
    t_tab_pt = t_tab / N
    print(f"trim table: {N} points ({int(table.converged.sum())} trimmed, "
          f"{int((table.status == 'bound').sum())} outside a bound)")
    print(f"trimopt batch  : median {t_tab:.3f} s for the table = {t_tab_pt * 1e6:.1f} us/point"
          f" (repeats: {', '.join(f'{t:.3f}' for t in times)})")
    print(f"first table    : {t_cold:.2f} s (builds the equations, JIT-compiles the batch "
          "Newton Function and maps it; later tables of the model reuse it)")
    print(f"scipy root     : median {t_base_pt * 1e6:.1f} us/point over {pick.size} points "
          f"({fails} failed), i.e. {t_base_pt * N:.2f} s for the table")
    print(f"speed-up       : {t_base_pt / t_tab_pt:.1f}x (target >= 30x)")
    print(f"agreement      : largest relative difference of the solutions {max(diffs):.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
