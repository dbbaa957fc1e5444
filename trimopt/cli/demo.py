"""``trimopt demo --out DIR``: run the embedded default problems and write the report."""

from __future__ import annotations

import argparse

from trimopt.report import build_report

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``demo`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-parsers of ``trimopt``.
    """
    p = sub.add_parser("demo", help="run the embedded default problems and write a report")
    p.add_argument("--out", default="report", help="output folder (default ./report)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the report.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options (``out``).

    Returns
    -------
    int
        Exit status.
    """
    print(f"trimopt demo: writing the report to {args.out}/")
    path = build_report(args.out)
    print(f"trimopt demo: wrote {path}")
    return 0
