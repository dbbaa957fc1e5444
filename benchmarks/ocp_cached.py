"""Benchmark: the engine-model OCP (problem ocp_speed_change, N = 300) from nothing to
solution, with the interval Function in the CasADi virtual machine (as before), compiled
with its derivatives into an empty cache (cold), and loaded from the cache (warm).

Every run is a new Python process (imports, model, trims, NLP build and Ipopt included),
so "warm" is what a user sees the second time. Medians over repeats in the same run.
The children may write bytecode (into a temporary ``PYTHONPYCACHEPREFIX``) even where
``PYTHONDONTWRITEBYTECODE`` is set, as an installed package has its ``.pyc`` files: the
first (virtual machine) run primes them, and recompiling trimopt's sources in every
process would otherwise add ~0.25 s that no user sees.
Ipopt's own time (linear algebra, without function evaluations) is reported too: the
cache speeds up only the function evaluations.

The command line as a user types it is timed too: ``trimopt ocp ocp_speed_change --json``
(N = 100, the three flap modes) compiled (the default, warm: the cache filled by one cold
run first) against ``TRIMOPT_NO_COMPILE=1``, alternating, medians (issue 18: compiled at
most half the time of the virtual machine).

``--baseline DIR`` also times another version (a folder holding its ``trimopt`` package)
warm, in alternation with this one, and reports the median ratio of the pairs: a
before/after that does not depend on the machine's load.

Run:  .venv/bin/python benchmarks/ocp_cached.py [--intervals 300] [--repeats 3]
      [--cli-repeats 3] [--baseline DIR] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

CHILD = """
import json, sys, time
t0 = time.perf_counter()
from dataclasses import replace
from trimopt.io.catalog import load_model
from trimopt.io.problems.ocp import read_ocp_problem
from trimopt.optimal.ocp_problem import OCP
from trimopt.optimal.transcription import TRANSCRIPTIONS
t1 = time.perf_counter()
prob = replace(read_ocp_problem("ocp_speed_change").problem, intervals=int(sys.argv[1]),
               compiled=sys.argv[2] == "1")
model = load_model(prob.model, propulsion=prob.propulsion)
t2 = time.perf_counter()
ocp = OCP(prob, model)
t3 = time.perf_counter()
tr = TRANSCRIPTIONS[prob.transcription](ocp)
r = tr.solve()
total = time.perf_counter() - t0
st = tr.solver.stats()
ev = sum(v for k, v in st.items() if k.startswith("t_wall_nlp_"))
print(json.dumps({"total_s": total, "solve_s": r.solve_seconds, "build_s": r.build_seconds,
                  "imports_s": t1 - t0, "model_s": t2 - t1, "trims_s": t3 - t2,
                  "evaluations_s": ev, "iterations": r.iterations,
                  "objective": r.objective_value, "success": bool(r.ok)}))
"""


def run(N, compiled, env, cwd=None):
    out = subprocess.run([sys.executable, "-c", CHILD, str(N), "1" if compiled else "0"],
                         env=env, capture_output=True, text=True, cwd=cwd)
    if out.returncode:
        raise SystemExit(out.stderr)
    return json.loads(out.stdout.strip().splitlines()[-1])


def run_cli(env, compiled):
    """Wall time of ``trimopt ocp ocp_speed_change --json`` in a new process."""
    import time

    exe = os.path.join(os.path.dirname(sys.executable), "trimopt")
    e = dict(env)
    if not compiled:
        e["TRIMOPT_NO_COMPILE"] = "1"
    t0 = time.perf_counter()
    out = subprocess.run([exe, "ocp", "ocp_speed_change", "--json"], env=e,
                         capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if out.returncode:
        raise SystemExit(out.stderr)
    d = json.loads(out.stdout)
    return dt, {k: r["objective_kg"] for k, r in d["runs"].items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--intervals", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cli-repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--baseline", metavar="DIR",
                    help="a folder holding another version's trimopt package (e.g. "
                         "`git archive COMMIT trimopt | tar -x -C DIR`): its warm run is "
                         "timed in alternation with this one's, same cache, same load")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, TRIMOPT_CACHE_DIR=cache,
                   PYTHONPYCACHEPREFIX=os.path.join(cache, "pycache"))
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        vm = [run(args.intervals, False, env) for _ in range(args.repeats)]
        cold = run(args.intervals, True, env)
        warm = [run(args.intervals, True, env) for _ in range(args.repeats)]
        base = []
        if args.baseline:  # alternating pairs: the ratio cancels most of the load
            benv = dict(env, PYTHONPATH=os.path.abspath(args.baseline))
            here = dict(env)
            run(args.intervals, True, benv, cwd=cache)  # its bytecode, its trims' cache
            for _ in range(args.repeats):
                base.append((run(args.intervals, True, benv, cwd=cache),
                             run(args.intervals, True, here, cwd=cache)))
        cli_cold = run_cli(env, True)[0]
        cli_vm, cli_warm = [], []
        for _ in range(args.cli_repeats):
            cli_vm.append(run_cli(env, False))
            cli_warm.append(run_cli(env, True))

    def med(rows, k):
        return statistics.median(r[k] for r in rows)

    res = {"N": args.intervals,
           "vm_total_s": med(vm, "total_s"), "vm_evaluations_s": med(vm, "evaluations_s"),
           "cold_total_s": cold["total_s"],
           "warm_total_s": med(warm, "total_s"),
           "warm_evaluations_s": med(warm, "evaluations_s"),
           "warm_ipopt_without_evaluations_s": med(warm, "solve_s") - med(warm,
                                                                          "evaluations_s"),
           "warm_imports_s": med(warm, "imports_s"), "warm_model_s": med(warm, "model_s"),
           "warm_trims_s": med(warm, "trims_s"), "warm_build_s": med(warm, "build_s"),
           "warm_solve_s": med(warm, "solve_s"),
           # load-independent: the share of the warm run outside Ipopt's solve (imports,
           # model, trims, NLP build, results), per run, median
           "warm_outside_solve_share": statistics.median(1 - r["solve_s"] / r["total_s"]
                                                         for r in warm),
           "iterations": warm[0]["iterations"],
           "objective_difference": abs(warm[0]["objective"] - vm[0]["objective"]),
           "objective": vm[0]["objective"], "success": all(r["success"] for r in vm + warm),
           "cli_cold_s": cli_cold,
           "cli_vm_s": statistics.median(t for t, _ in cli_vm),
           "cli_warm_s": statistics.median(t for t, _ in cli_warm),
           "cli_objective_rel_difference": max(
               abs(cli_warm[0][1][k] - cli_vm[0][1][k]) / abs(cli_vm[0][1][k])
               for k in cli_vm[0][1])}
    res["cli_ratio"] = res["cli_warm_s"] / res["cli_vm_s"]
    if base:
        res["baseline"] = {
            "warm_total_s": statistics.median(b["total_s"] for b, _ in base),
            "this_warm_total_s": statistics.median(a["total_s"] for _, a in base),
            "ratio_of_pairs": statistics.median(a["total_s"] / b["total_s"] for b, a in base),
            "outside_solve_share": statistics.median(1 - b["solve_s"] / b["total_s"]
                                                     for b, _ in base),
            "iterations": base[0][0]["iterations"], "objective": base[0][0]["objective"]}
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(f"OCP ocp_speed_change (engine, fuel), N = {res['N']}, {res['iterations']} "
          f"iterations, success {res['success']}")
    print(f"virtual machine (before):  {res['vm_total_s']:.2f} s from nothing "
          f"(function evaluations {res['vm_evaluations_s']:.2f} s)")
    print(f"compiled, cold (compile):  {res['cold_total_s']:.2f} s")
    print(f"compiled, warm (cache hit): {res['warm_total_s']:.2f} s (evaluations "
          f"{res['warm_evaluations_s']:.2f} s, Ipopt without evaluations "
          f"{res['warm_ipopt_without_evaluations_s']:.2f} s); target <= 2 s")
    print(f"  warm breakdown: imports {res['warm_imports_s']:.2f} s, model "
          f"{res['warm_model_s']:.2f} s, trims {res['warm_trims_s']:.2f} s, NLP build "
          f"{res['warm_build_s']:.2f} s, solve {res['warm_solve_s']:.2f} s; outside the "
          f"solve {100 * res['warm_outside_solve_share']:.0f} % of the total")
    print(f"objective {res['objective'] * 1e3:.4f} g, difference compiled vs VM "
          f"{res['objective_difference']:.1e} kg")
    print(f"trimopt ocp ocp_speed_change --json (N = 100, 3 flap modes): compiled warm "
          f"{res['cli_warm_s']:.2f} s, TRIMOPT_NO_COMPILE=1 {res['cli_vm_s']:.2f} s "
          f"(ratio {res['cli_ratio']:.2f}, target <= 0.5; cold compile "
          f"{res['cli_cold_s']:.2f} s); objectives agree to "
          f"{res['cli_objective_rel_difference']:.1e} relative")
    if base:
        b = res["baseline"]
        print(f"baseline {args.baseline}: warm {b['warm_total_s']:.2f} s against "
              f"{b['this_warm_total_s']:.2f} s in alternation (this / baseline, median of "
              f"pairs {b['ratio_of_pairs']:.2f}; baseline {b['iterations']} iterations, "
              f"outside its solve {100 * b['outside_solve_share']:.0f} %)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
