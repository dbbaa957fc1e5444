"""``trimopt models``: list the embedded model files."""

from __future__ import annotations

from trimopt.io.catalog import list_models


def register(sub) -> None:
    p = sub.add_parser("models", help="list the embedded models")
    p.set_defaults(func=run)


def run(args) -> int:
    rows = list_models()
    width = max(len(r[0]) for r in rows)
    for name, kind, desc in rows:
        print(f"{name:<{width}}  {kind:<22}  {desc}")
    return 0
