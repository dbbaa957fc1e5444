"""``trimopt ocp PROBLEM.toml --out DIR``: optimal flap, elevator and throttle histories.

Reads a problem file of kind ``ocp`` (embedded name or path). With ``flap = "compare"``
it solves the manoeuvre with the flap free, fixed at zero and on the Eq. 4.1 law. Writes
``ocp_<mode>.csv`` (histories), ``ocp_summary.json`` and ``ocp_histories.png`` to DIR.
"""

from __future__ import annotations

from pathlib import Path

from trimopt.errors import InputError
from trimopt.cli.common import dump_json
from trimopt.io.writers import write_atomic


def register(sub) -> None:
    p = sub.add_parser("ocp", help="optimal trajectories: speed changes (collocation or "
                                   "multiple shooting) and range/endurance missions (Ipopt)")
    p.add_argument("problem", help="problem file of kind 'ocp' (embedded name or path)")
    p.add_argument("--out", default=None, help="folder for CSV histories, JSON summary, plot")
    p.add_argument("--intervals", type=int, default=None, help="override the intervals N")
    p.add_argument("--transcription", choices=["collocation", "multiple_shooting"],
                   default=None, help="override the transcription")
    p.add_argument("--flap", choices=["free", "zero", "law", "schedule", "compare"],
                   default=None,
                   help="override the flap mode")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from dataclasses import replace

    from trimopt.cli.mission import is_mission_problem, run_mission

    if is_mission_problem(args.problem):  # range / endurance / fuel missions (issue 13)
        return run_mission(args)

    from trimopt.optimal.ocp import FLAP_MODES, read_ocp_problem, solve_ocp

    prob = read_ocp_problem(args.problem)
    compare = getattr(prob, "_compare", False)
    over = {}
    if args.intervals is not None:
        if args.intervals < 2:
            raise InputError(f"--intervals {args.intervals}: must be >= 2")
        over["intervals"] = args.intervals
    if args.transcription:
        over["transcription"] = args.transcription
    if args.flap:
        compare = args.flap == "compare"
        if not compare:
            over["flap"] = args.flap
    prob = replace(prob, **over).validate()
    modes = FLAP_MODES if compare else (prob.flap,)
    from trimopt.io.catalog import load_model

    model = load_model(prob.model, propulsion=prob.propulsion)
    runs = {}
    for mode in modes:
        runs[mode] = solve_ocp(replace(prob, flap=mode), model)
    summary = {"problem": prob.describe(), "runs": {k: r.summary() for k, r in runs.items()}}
    if "free" in runs:
        ref = runs["free"].objective_value
        summary["saving_of_free_flap_pct"] = {
            k: 100 * (r.objective_value - ref) / r.objective_value
            for k, r in runs.items() if k != "free"}
    if args.out:
        from trimopt.report.schedule import plot_ocp

        out = Path(args.out)
        for k, r in runs.items():
            write_atomic(out / f"ocp_{k}.csv", r.to_csv())
        write_atomic(out / "ocp_summary.json", dump_json(summary))
        plot_ocp(runs, out / "ocp_histories.png")
    if args.json:
        print(dump_json(summary))
    else:
        print(f"{model.name}: {prob.describe()}")
        for k, r in runs.items():
            print(f"  flap {k:<5} {r.objective_text():>16}  {r.status} ({r.iterations} it, "
                  f"build {r.build_seconds:.2f} s, solve {r.solve_seconds:.2f} s, "
                  f"violation {r.constraint_violation:.1e})")
            if not r.success:
                print(f"    {r.message}")
        for k, v in summary.get("saving_of_free_flap_pct", {}).items():
            print(f"  free flap saves {v:.2f} % against flap {k}")
        if args.out:
            print(f"wrote {args.out}/ocp_*.csv, ocp_summary.json, ocp_histories.png")
    failed = [k for k, r in runs.items() if not r.success]
    return 1 if failed else 0
