"""``trimopt table PROBLEM.toml --out DIR``: a trim table to CSV, JSON and a plot.

Sweeping options (docs/scaling.md): ``--workers N`` (local processes), ``--scheduler
ADDRESS`` (a Dask scheduler), ``--store FILE.sqlite`` (commit each finished chunk) and
``--resume`` (continue an interrupted sweep in that store), ``--chunk-size``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from trimopt.errors import InputError
from trimopt.io.catalog import load_model
from trimopt.io.table_problem import read_table_problem
from trimopt.io.writers import write_atomic
from trimopt.plots.steady import plot_trim_table
from trimopt.steady.tables import trim_table

__all__ = ["register", "run", "add_sweep_options", "JSON_LIMIT"]

JSON_LIMIT = 200_000  # points; larger tables get CSV only (JSON only for small results)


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
    add_sweep_options(p)
    p.set_defaults(func=run)


def add_sweep_options(p: argparse.ArgumentParser) -> None:
    """Add ``--workers``, ``--scheduler``, ``--store``, ``--resume``, ``--chunk-size``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    g = p.add_argument_group("sweeping (docs/scaling.md)")
    g.add_argument("--workers", type=int, metavar="N", help="local worker processes")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask scheduler address, e.g. tcp://host:8786 (needs trimopt[dask])")
    g.add_argument("--store", metavar="FILE.sqlite",
                   help="commit each finished chunk to this SQLite store")
    g.add_argument("--resume", action="store_true",
                   help="continue the interrupted sweep in --store")
    g.add_argument("--chunk-size", type=int, metavar="N", help="points per chunk (4096)")


def run(args: argparse.Namespace) -> int:
    """Trim the problem's grid and write CSV, JSON and (unless ``--no-plot``) a PNG.

    With ``--workers``/``--scheduler``/``--store``/``--chunk-size`` the grid is swept in
    chunks (:func:`trimopt.sweeps.runner.run_sweep`); with ``--store`` the CSV is
    written from the store chunk by chunk, JSON and the plot only up to
    :data:`JSON_LIMIT` points.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options.

    Returns
    -------
    int
        Exit status 0.
    """
    prob = read_table_problem(args.problem)
    model = load_model(prob.model, propulsion=prob.propulsion)
    if args.resume and not args.store:
        raise InputError("--resume needs --store FILE.sqlite")
    if args.chunk_size is not None and args.chunk_size < 1:
        raise InputError(f"--chunk-size {args.chunk_size}: give a positive number of points")
    out = Path(args.out)
    sweeping = args.workers is not None or args.scheduler is not None or args.store \
        or args.chunk_size is not None
    t0 = time.perf_counter()
    extra = []
    if sweeping:
        table, n, extra = _sweep(args, prob, model, out)
    else:
        table = trim_table(model, load_factor=prob.load_factor, **prob.grid)
        write_atomic(out / f"{prob.name}.csv", table.to_csv())
        n = table.n
    dt = time.perf_counter() - t0
    if table is not None:
        write_atomic(out / f"{prob.name}.json", table.to_json())
        msg = [f"{prob.name}: {table.n} points {table.shape} in {dt:.2f} s: "
               f"{int(table.converged.sum())} trimmed, "
               f"{int((table.status == 'bound').sum())} outside a bound, "
               f"{int((table.status == 'not converged').sum())} not converged"]
        msg.append(f"  wrote {out / (prob.name + '.csv')} and {out / (prob.name + '.json')}")
    else:
        msg = [f"{prob.name}: {n} points in {dt:.2f} s",
               f"  wrote {out / (prob.name + '.csv')} (more than {JSON_LIMIT} points: no JSON)"]
    msg += extra
    if table is not None and not args.no_plot and "speed" in table.axes:
        fig = plot_trim_table(table, out / f"{prob.name}.png")
        msg.append(f"  wrote {fig}")
    print("\n".join(msg))
    return 0


def _sweep(args, prob, model, out: Path):
    from trimopt.sweeps.executors import open_executor
    from trimopt.sweeps.grid import make_grid
    from trimopt.sweeps.runner import CHUNK_SIZE, csv_rows, run_sweep
    from trimopt.sweeps.store import SweepStore

    from trimopt.cli.progress import progress_bar

    grid = make_grid(**prob.grid, load_factor=prob.load_factor, model=model)
    small = grid.size <= JSON_LIMIT
    cs = args.chunk_size or CHUNK_SIZE
    with open_executor(args.workers, args.scheduler) as ex, \
            progress_bar(-(-grid.size // cs), prob.name, unit="chunk") as update:
        sw = run_sweep(model, grid, linearize=False, chunk_size=cs, executor=ex,
                       store=args.store, resume=args.resume, collect=small or not args.store,
                       progress=lambda done, total: update(1))
    extra = []
    if args.store:
        extra.append(f"  store {args.store}: {sw.chunks} chunks, {sw.computed} computed now, "
                     f"{sw.skipped} already there")
        with SweepStore(args.store) as st:
            info = st.meta["names"]
            st.write_csv(out / f"{prob.name}.csv", lambda arr, head: csv_rows(info, arr, head))
    else:
        write_atomic(out / f"{prob.name}.csv", sw.table.to_csv())
    return (sw.table if small else None), grid.size, extra
