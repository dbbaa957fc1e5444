"""``trimopt demo --out DIR``: run the embedded default problems and write the report."""

from __future__ import annotations

from trimopt.report import build_report


def register(sub) -> None:
    p = sub.add_parser("demo", help="run the embedded default problems and write a report")
    p.add_argument("--out", default="report", help="output folder (default ./report)")
    p.set_defaults(func=run)


def run(args) -> int:
    print(f"trimopt demo: writing the report to {args.out}/")
    path = build_report(args.out)
    print(f"trimopt demo: wrote {path}")
    return 0
