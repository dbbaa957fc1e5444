"""Problem files: what to solve (``problems/*.toml``), read by kind.

Every problem file has a ``[problem]`` section with ``kind`` (which analysis reads it),
``name`` and ``description``; the rest belongs to that kind's reader, which validates it
with :mod:`trimopt.io.schema` and raises :class:`~trimopt.errors.ProblemFileError` naming the
file and key. Embedded problems are found by name (``trimopt table aerosonde_table``) or
any file by path.
"""

from __future__ import annotations

from pathlib import Path

from trimopt.errors import ProblemFileError
from trimopt.io.schema import check_keys, embedded_names, read_toml, resolve_file, take_value

__all__ = ["read_problem", "read_problem_section", "list_problems"]


def read_problem(name_or_path: str | Path, kind: str | None = None) -> tuple[Path, dict]:
    """Read a problem file and check its ``[problem]`` section.

    Parameters
    ----------
    name_or_path : str or Path
        Embedded problem name or a path.
    kind : str, optional
        The kind the caller reads; another kind is an error naming both.

    Returns
    -------
    path, table
        The file's path and its parsed TOML (``table["problem"]`` validated).
    """
    path = resolve_file("problems", name_or_path, error=ProblemFileError)
    table = read_toml(path, error=ProblemFileError)
    meta = table.get("problem")
    if not isinstance(meta, dict):
        raise ProblemFileError(f"{path}: missing section [problem] (kind, name, description)")
    check_keys(meta, ("kind", "name", "description"), file=path, where="problem",
               error=ProblemFileError)
    found = take_value(meta, "kind", file=path, where="problem", error=ProblemFileError)
    take_value(meta, "name", file=path, where="problem", error=ProblemFileError)
    if kind is not None and found != kind:
        raise ProblemFileError(f"{path}: problem.kind = {found!r}, but this command reads "
                               f"kind {kind!r}")
    return path, table


def read_problem_section(name_or_path: str | Path, kind: str,
                         keys: tuple[str, ...] | list[str]) -> tuple[Path, dict]:
    """Read a problem file whose settings sit in one section named like its kind
    (``[schedule]``, ``[ocp]``, ...), rejecting other sections and unknown keys.

    Returns
    -------
    path, section
    """
    path, table = read_problem(name_or_path, kind)
    check_keys(table, ("problem", kind), file=path, where="", error=ProblemFileError)
    sec = table.get(kind)
    if not isinstance(sec, dict):
        raise ProblemFileError(f"{path}: missing section [{kind}] (keys: "
                               + ", ".join(keys) + ")")
    check_keys(sec, tuple(keys), file=path, where=kind, error=ProblemFileError)
    return path, sec


def list_problems() -> list[tuple[str, str, str]]:
    """``(name, kind, description)`` of every embedded problem file."""
    out = []
    for stem in embedded_names("problems"):
        path, table = read_problem(stem)
        meta = table["problem"]
        out.append((stem, meta["kind"], meta.get("description", "")))
    return out
