"""``trimopt table PROBLEM.toml --out DIR``: a trim table to CSV, JSON and a plot.

The grid is estimated before any work (``--max-points``) and trimmed in chunks along its
slowest axis: the CSV is streamed chunk by chunk to one atomic file, so memory stays
bounded whatever the table's size, and a progress bar (rate, ETA) runs on a terminal.
Tables of up to ``JSON_MAX_ROWS`` points also get the whole table as JSON; larger ones a
JSON summary (counts, axes, files) with the rows in the CSV.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

import trimopt.interrupts as interrupts
from trimopt.cli.common import (
    JSON_MAX_ROWS,
    add_limit_options,
    check_dir_files,
    check_points,
    finish,
    load_model_for,
    prepare_outputs,
    progress_for,
)
from trimopt.io.table_problem import read_table_problem
from trimopt.io.writers import atomic_path, write_atomic
from trimopt.steady.tables import AXES, trim_table

__all__ = ["register", "run", "CHUNK_POINTS"]

CHUNK_POINTS = 20_000
"""Points trimmed (and held) at once; the CSV is written after each chunk."""

EPILOG = """\
example:
  trimopt table aerosonde_table --out tables/
  trimopt table my_grid.toml --out tables/ --no-plot --max-points 5000000

The problem file (kind trim_table) gives the grid: speed_m_s, altitude_m, gamma_deg,
flap_deg, mass_kg as a number, a list or { start, stop, step } (stop included). Writes
NAME.csv (one row per point), NAME.json (the whole table up to 20,000 points, else a
summary) and NAME.png. Exit 0 when every point trimmed, 1 when some did not (count on
stderr), 2 for bad input."""


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``table`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-parsers of the ``trimopt`` parser.
    """
    p = sub.add_parser("table", help="trim table from a problem file (CSV, JSON, plot)",
                       description="Trim every point of a problem file's grid.",
                       epilog=EPILOG)
    p.add_argument("problem", help="problem file (kind trim_table) or embedded problem name")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder (created when missing)")
    p.add_argument("--no-plot", action="store_true", help="skip the figure")
    add_limit_options(p)
    p.set_defaults(func=run)


def _chunks(grid: dict, n: int):
    """Sub-grids of at most about CHUNK_POINTS points, in the C order of the whole grid."""
    axes = [k for k in AXES if np.ndim(grid.get(k, 0.0)) > 0]
    if n <= CHUNK_POINTS or not axes:
        yield grid
        return
    first = axes[0]  # the slowest axis of the C order
    values = np.asarray(grid[first])
    per = max(1, CHUNK_POINTS // max(1, n // len(values)))
    for i in range(0, len(values), per):
        yield {**grid, first: values[i:i + per]}


def run(args: argparse.Namespace) -> int:
    """Trim the problem's grid and write CSV, JSON and (unless ``--no-plot``) a PNG.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options (``problem``, ``--out``, ``--no-plot``, ``--max-points``).

    Returns
    -------
    int
        0 when every point trimmed, 1 when some did not.
    """
    out = prepare_outputs(args, dirs=("out",))["out"]
    prob = read_table_problem(args.problem)
    names = [f"{prob.name}.csv", f"{prob.name}.json", f"{prob.name}.png"]
    check_dir_files(out, names)
    sizes = [len(v) for v in prob.grid.values() if np.ndim(v) > 0]
    n = math.prod(sizes)
    check_points(args, n, "table points", bytes_each=400.0 if n <= CHUNK_POINTS else 0.0)
    model = load_model_for(prob.model, "table", propulsion=prob.propulsion)
    t0 = time.perf_counter()
    csv_path, json_path = out / names[0], out / names[1]
    counts: dict[str, int] = {}
    whole, done = None, 0
    with progress_for(args, n, prob.name) as update, atomic_path(csv_path) as tmp, \
            open(tmp, "w", newline="") as fh:
        for k, grid in enumerate(_chunks(prob.grid, n)):
            table = trim_table(model, load_factor=prob.load_factor, **grid)
            table.write_csv(fh, header=(k == 0))
            for st, c in zip(*np.unique(np.asarray(table.status, str), return_counts=True)):
                counts[str(st)] = counts.get(str(st), 0) + int(c)
            whole = table if n <= CHUNK_POINTS else None
            update(table.n)
            done += table.n
            interrupts.note(f"{done:,} of {n:,} points trimmed")
    dt = time.perf_counter() - t0
    converged = counts.get("converged", 0)
    if whole is not None and n <= JSON_MAX_ROWS:
        write_atomic(json_path, whole.to_json())
    else:
        write_atomic(json_path, json.dumps({
            "problem": prob.name, "model": model.name, "points": n,
            "axes": {k: list(map(float, v)) for k, v in prob.grid.items() if np.ndim(v) > 0},
            "status_counts": counts, "csv": str(csv_path), "seconds": dt,
            "note": f"more than {JSON_MAX_ROWS:,} points: the rows are in the CSV only"},
            indent=2, allow_nan=False))
    msg = [f"{prob.name}: {n} points in {dt:.2f} s: {converged} trimmed, "
           f"{counts.get('bound', 0)} outside a bound, "
           f"{counts.get('not converged', 0)} not converged"]
    msg.append(f"  wrote {csv_path} and {json_path}")
    if not args.no_plot and whole is not None and "speed" in whole.axes:
        from trimopt.plots.steady import plot_trim_table

        fig = plot_trim_table(whole, out / names[2])
        msg.append(f"  wrote {fig}")
    elif not args.no_plot and whole is None:
        msg.append(f"  (no plot above {CHUNK_POINTS:,} points)")
    print("\n".join(msg))
    detail = ", ".join(f"{c} {st}" for st, c in counts.items() if st != "converged")
    return finish("trimopt table", n - converged, n, "points", detail)
