"""``trimopt ocp PROBLEM.toml --out DIR``: optimal flap, elevator and throttle histories.

Reads a problem file of kind ``ocp`` (embedded name or path). With ``flap = "compare"``
it solves the manoeuvre with the flap free, fixed at zero and on the Eq. 4.1 law. Writes
``ocp_<mode>.csv`` (histories), ``ocp_summary.json`` and ``ocp_histories.png`` to DIR.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from trimopt.cli.common import dump_json
from trimopt.errors import InputError
from trimopt.io.catalog import load_model
from trimopt.io.ocp_problem_file import read_ocp_problem
from trimopt.io.writers import write_atomic
from trimopt.optimal.ocp_problem import FLAP_MODES
from trimopt.optimal.ocp_result import FlapModeComparison
from trimopt.optimal.ocp_solver import compare_flap_modes

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``ocp`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-parsers of the ``trimopt`` parser.
    """
    p = sub.add_parser("ocp", help="optimal speed-change trajectories (direct collocation or "
                                   "multiple shooting, Ipopt)")
    p.add_argument("problem", help="problem file of kind 'ocp' (embedded name or path)")
    p.add_argument("--out", default=None, help="folder for CSV histories, JSON summary, plot")
    p.add_argument("--intervals", type=int, default=None, help="override the intervals N")
    p.add_argument("--transcription", choices=["collocation", "multiple_shooting"],
                   default=None, help="override the transcription")
    p.add_argument("--flap", choices=["free", "zero", "law", "compare"], default=None,
                   help="override the flap mode")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def _solve(args: argparse.Namespace) -> FlapModeComparison:
    """The problem file with the command line's overrides, solved in every mode asked."""
    pf = read_ocp_problem(args.problem)
    modes = pf.flap_modes
    over: dict = {}
    if args.intervals is not None:
        if args.intervals < 2:
            raise InputError(f"--intervals {args.intervals}: must be >= 2")
        over["intervals"] = args.intervals
    if args.transcription:
        over["transcription"] = args.transcription
    if args.flap:
        modes = FLAP_MODES if args.flap == "compare" else (args.flap,)
    prob = replace(pf.problem, flap=modes[0], **over).validate()
    model = load_model(prob.model, propulsion=prob.propulsion)
    return compare_flap_modes(prob, model, modes)


def run(args: argparse.Namespace) -> int:
    """Solve the OCP problem file and write or print the results.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options (``problem``, ``--out``, ``--intervals``, ``--transcription``,
        ``--flap``, ``--json``).

    Returns
    -------
    int
        0 when every run converged, 1 otherwise.
    """
    runs = _solve(args)
    summary = runs.to_dict()
    if args.out:
        from trimopt.plots.optimal import plot_ocp

        out = Path(args.out)
        for k, r in runs.items():
            write_atomic(out / f"ocp_{k}.csv", r.to_csv())
        write_atomic(out / "ocp_summary.json", dump_json(summary))
        plot_ocp(runs.runs, out / "ocp_histories.png")
    if args.json:
        print(dump_json(summary))
    else:
        first = next(iter(runs.values()))
        print(f"{first.model}: {runs.description}")
        for k, r in runs.items():
            print(f"  flap {k:<5} {r.objective_text():>16}  {r.status} ({r.iterations} it, "
                  f"build {r.build_seconds:.2f} s, solve {r.solve_seconds:.2f} s, "
                  f"violation {r.constraint_violation:.1e})")
            if not r.ok:
                print(f"    {r.message}")
        for k, v in runs.saving_pct().items():
            print(f"  free flap saves {v:.2f} % against flap {k}")
        if args.out:
            print(f"wrote {args.out}/ocp_*.csv, ocp_summary.json, ocp_histories.png")
    return 0 if runs.ok else 1
