"""``trimopt models``: list the embedded model files."""

from __future__ import annotations

import argparse

from trimopt.io.catalog import list_models

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``models`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-parsers of the ``trimopt`` parser.
    """
    p = sub.add_parser("models", help="list the embedded models")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print one line per embedded model: name, kind, description.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options (none used).

    Returns
    -------
    int
        Exit status 0.
    """
    rows = list_models()
    width = max(len(r[0]) for r in rows)
    for name, kind, desc in rows:
        print(f"{name:<{width}}  {kind:<22}  {desc}")
    return 0
