"""``trimopt table PROBLEM.toml --out DIR``: a trim table to CSV, JSON and a plot."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from trimopt.io.catalog import load_model
from trimopt.plots.steady import plot_trim_table
from trimopt.steady.tables import trim_table
from trimopt.io.table_problem import read_table_problem
from trimopt.io.writers import write_atomic


__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``table`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-parsers of the ``trimopt`` parser.
    """
    p = sub.add_parser("table", help="trim table from a problem file (CSV, JSON, plot)")
    p.add_argument("problem", help="problem file (kind trim_table) or embedded problem name")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--no-plot", action="store_true", help="skip the figure")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Trim the problem's grid and write CSV, JSON and (unless ``--no-plot``) a PNG.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options (``problem``, ``--out``, ``--no-plot``).

    Returns
    -------
    int
        Exit status 0.
    """
    prob = read_table_problem(args.problem)
    model = load_model(prob.model, propulsion=prob.propulsion)
    t0 = time.perf_counter()
    table = trim_table(model, load_factor=prob.load_factor, **prob.grid)
    dt = time.perf_counter() - t0
    out = Path(args.out)
    write_atomic(out / f"{prob.name}.csv", table.to_csv())
    write_atomic(out / f"{prob.name}.json", table.to_json())
    msg = [f"{prob.name}: {table.n} points {table.shape} in {dt:.2f} s: "
           f"{int(table.converged.sum())} trimmed, "
           f"{int((table.status == 'bound').sum())} outside a bound, "
           f"{int((table.status == 'not converged').sum())} not converged"]
    msg.append(f"  wrote {out / (prob.name + '.csv')} and {out / (prob.name + '.json')}")
    if not args.no_plot and "speed" in table.axes:
        fig = plot_trim_table(table, out / f"{prob.name}.png")
        msg.append(f"  wrote {fig}")
    print("\n".join(msg))
    return 0
