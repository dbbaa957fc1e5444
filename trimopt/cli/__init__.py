"""The ``trimopt`` command line.

Each sub-command lives in its own module of this package and provides
``register(subparsers)`` (adds its parser and sets ``func``). Errors that trimopt raises on
purpose become a one-line message on stderr and exit status 2; nothing half-written is left
behind (files are written to a temporary name, then renamed).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from trimopt.errors import TrimoptError

__all__ = ["main", "COMMANDS"]

# Sub-command modules, in the order ``trimopt --help`` lists them.
COMMANDS = ["models", "trim", "table", "linearize", "step", "loads", "schedule", "ocp", "simulate",
            "demo"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="trimopt", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:
            if exc.name == f"{__name__}.{name}":
                continue  # command not built yet
            raise
        mod.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except TrimoptError as exc:
        msg = " ".join(str(exc).split())
        print(f"trimopt {args.command}: error: {msg}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into head & co.
        return 0
    except KeyboardInterrupt:
        print("trimopt: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
