"""Trim-table problem files (``kind = "trim_table"``).

::

    [problem]  kind = "trim_table", name, description
    [model]    name = "aerosonde" (or a path), propulsion = "thrust" | "engine" (optional)
    [grid]     speed_m_s, altitude_m, gamma_deg, flap_deg, mass_kg, load_factor:
               a number (held), a list, or { start, stop, step } (stop included)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from trimopt.errors import ProblemFileError
from trimopt.io.schema import check_keys, take_value
from trimopt.io.problem_file import read_problem

__all__ = ["TableProblem", "read_table_problem"]

_GRID = {"speed_m_s": ("speed", 1.0), "altitude_m": ("altitude", 1.0),
         "gamma_deg": ("gamma", math.pi / 180), "flap_deg": ("flap", math.pi / 180),
         "mass_kg": ("mass", 1.0)}


@dataclass
class TableProblem:
    """A parsed trim-table problem: model choice and grid in SI/radians."""

    name: str
    description: str
    model: str
    propulsion: str | None
    grid: dict = field(default_factory=dict)
    load_factor: float | None = None
    path: str = ""


def _values(raw, file, key):
    if isinstance(raw, bool):
        raise ProblemFileError(f"{file}: grid.{key} = {raw!r} must be a number, a list or "
                               "{ start, stop, step }")
    if isinstance(raw, (int, float)):
        return float(raw)
    if isinstance(raw, list):
        if not raw or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                              for v in raw):
            raise ProblemFileError(f"{file}: grid.{key} = {raw!r} must be a non-empty list "
                                   "of numbers")
        return np.array(raw, float)
    if isinstance(raw, dict):
        check_keys(raw, ("start", "stop", "step"), file=file, where=f"grid.{key}",
                   error=ProblemFileError)
        try:
            a, b, s = (float(raw[k]) for k in ("start", "stop", "step"))
        except KeyError as exc:
            raise ProblemFileError(f"{file}: grid.{key} needs {exc.args[0]!r}") from None
        if s <= 0 or b < a:
            raise ProblemFileError(f"{file}: grid.{key} = {raw!r}: need start <= stop and "
                                   "step > 0")
        n = int(math.floor((b - a) / s + 1e-9)) + 1
        return a + s * np.arange(n)
    raise ProblemFileError(f"{file}: grid.{key} = {raw!r} must be a number, a list or "
                           "{ start, stop, step }")


def read_table_problem(name_or_path: str | Path) -> TableProblem:
    """Read and validate a trim-table problem file."""
    path, t = read_problem(name_or_path, "trim_table")
    check_keys(t, ("problem", "model", "grid"), file=path, where="", error=ProblemFileError)
    mod = t.get("model", {})
    check_keys(mod, ("name", "propulsion"), file=path, where="model", error=ProblemFileError)
    mname = take_value(mod, "name", file=path, where="model", error=ProblemFileError)
    prop = take_value(mod, "propulsion", file=path, where="model", choices=("thrust", "engine"),
                      required=False, error=ProblemFileError)
    grid_raw = t.get("grid", {})
    check_keys(grid_raw, (*_GRID, "load_factor"), file=path, where="grid",
               error=ProblemFileError)
    if "speed_m_s" not in grid_raw:
        raise ProblemFileError(f"{path}: missing key grid.speed_m_s")
    grid = {}
    for key, (name, scale) in _GRID.items():
        if key in grid_raw:
            grid[name] = _values(grid_raw[key], path, key) * scale
    lf = grid_raw.get("load_factor")
    if lf is not None and (not isinstance(lf, (int, float)) or isinstance(lf, bool) or lf <= 0):
        raise ProblemFileError(f"{path}: grid.load_factor = {lf!r} must be a positive number")
    meta = t["problem"]
    return TableProblem(name=meta["name"], description=meta.get("description", ""),
                        model=mname, propulsion=prop, grid=grid,
                        load_factor=None if lf is None else float(lf), path=str(path))
