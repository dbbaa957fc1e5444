"""The ``trimopt`` command line: trim, linearise and optimise aircraft with cruise flaps.

Each sub-command lives in its own module of this package and provides
``register(subparsers)`` (adds its parser and sets ``func``). Errors that trimopt raises on
purpose become a one-line message on stderr; nothing half-written is left behind (files are
written to a temporary name, then renamed).

Exit status, the same for every command:

- 0: it ran and every result converged;
- 1: it ran, but some results did not converge (their count is printed on stderr);
- 2: it could not run (bad input, unreadable file; a one-line message);
- 130: interrupted by SIGINT (Ctrl-C); 143: terminated by SIGTERM (one line naming the
  files that were completed; no partial or temporary file is left).
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
import warnings

from trimopt.errors import TrimoptError

__all__ = ["main", "build_parser", "COMMANDS"]

# Sub-command modules, in the order ``trimopt --help`` lists them.
COMMANDS = ["models", "trim", "table", "linearize", "step", "loads", "schedule", "ocp", "simulate",
            "demo"]


EXIT_OK, EXIT_NOT_CONVERGED, EXIT_BAD_INPUT = 0, 1, 2


def _plain(text: str) -> str:
    """Help text without reStructuredText markup (``x``, :func:`x`, *x*)."""
    text = re.sub(r":\w+:`~?([^`]+)`", r"\1", text)
    text = re.sub(r"``([^`]+)``", r"'\1'", text)
    return re.sub(r"(?<![\w*])\*([^*\s][^*]*)\*(?![\w*])", r"\1", text)


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Plain text; each option's default shown unless its help already says it."""

    def _get_help_string(self, action):
        text = action.help or ""
        d = action.default
        if ("default" not in text and d is not None and d is not False
                and d is not argparse.SUPPRESS and action.option_strings and action.nargs != 0):
            text += " (default: %(default)s)"
        return _plain(text)

    def _format_text(self, text):
        return super()._format_text(_plain(text))


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, no usage dump
        self.exit(2, f"{self.prog}: error: {message}\n")


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    print(f"trimopt: warning: {' '.join(str(message).split())}", file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    """The ``trimopt`` parser with every sub-command registered.

    Returns
    -------
    argparse.ArgumentParser
        The parser.
    """
    from trimopt.version import __version__

    parser = _Parser(prog="trimopt", description=__doc__.split("\n\n")[0],
                     epilog="\n".join(__doc__.split("\n\n")[2:]))
    parser.add_argument("--version", action="version", version=f"trimopt {__version__}")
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
    """Run the ``trimopt`` command line.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 success, 2 bad input or a typed trimopt error, 130 interrupted.
    """
    import trimopt.interrupts as interrupts
    from trimopt.io.writers import written_files

    interrupts.install()
    warnings.showwarning = _one_line_warning
    command = "trimopt"
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        command = f"trimopt {args.command}"
        return int(args.func(args) or 0)
    except TrimoptError as exc:
        msg = " ".join(str(exc).split())
        print(f"{command}: error: {msg}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # output piped into head & co.
        return EXIT_OK
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", None) or interrupts.interrupted() or 2
        name = "terminated (SIGTERM)" if signum == 15 else "interrupted (SIGINT)"
        files = written_files()
        done = (f"files completed: {', '.join(map(str, files))}" if files
                else "no file was written")
        print(f"{command}: {name}; {done}", file=sys.stderr)
        return 128 + int(signum)


if __name__ == "__main__":
    sys.exit(main())
