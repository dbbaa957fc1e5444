"""Trim-table problem files (``kind = "trim_table"``), in the one problem-file grammar.

::

    [problem]  kind = "trim_table", name, description
    [model]    name = "aerosonde" (or a path), propulsion = "thrust" | "engine" (optional)
    [grid]     speed_m_s, altitude_m, gamma_deg, flap_deg, mass_kg: a number (held), a list,
               or { start, stop, step } (stop included); load_factor: a number;
               a turn table of the 6-DOF model: bank_deg or turn_rate_deg_s, sideslip_deg
               (the same forms) and coordination = "sideslip" | "ball"
    [linearize] (optional; read by ``trimopt linearize --problem FILE --out DIR``, which
               linearises every grid point) states, inputs, outputs: a list of names or a
               comma string; axes = "wind" (a grid is linearised in wind axes)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from trimopt.errors import ProblemFileError
from trimopt.io.problems.grammar import ProblemSource, read_problem_table
from trimopt.results import DEG_TO_RAD

__all__ = ["TableProblem", "read_table_problem", "LINEARIZE_GRID_KEYS"]

LINEARIZE_GRID_KEYS = ("states", "inputs", "outputs", "axes")
"""Keys of a trim table's optional ``[linearize]`` section (the grid mode of
``trimopt linearize``); sensors and category belong to the one-point analysis."""

_GRID = {"speed_m_s": ("speed", 1.0), "altitude_m": ("altitude", 1.0),
         "gamma_deg": ("gamma", DEG_TO_RAD), "flap_deg": ("flap", DEG_TO_RAD),
         "mass_kg": ("mass", 1.0)}
#: the lateral conditions of a turn table (the model is then loaded in 6-DOF)
_LATERAL = {"bank_deg": ("bank", DEG_TO_RAD), "turn_rate_deg_s": ("turn_rate", DEG_TO_RAD),
            "sideslip_deg": ("sideslip", DEG_TO_RAD)}


@dataclass
class TableProblem:
    """A parsed trim-table problem: model choice and grid in SI/radians.

    Attributes
    ----------
    name, description : str
        From ``[problem]``.
    model : str
        Model name or path.
    propulsion : str or None
        ``"thrust"``, ``"engine"`` or ``None`` (the model's default).
    grid : dict
        ``speed``, ``altitude``, ``gamma``, ``flap``, ``mass`` -> float or array (SI, rad).
    load_factor : float or None
        Held load factor.
    path : str
        The file read.
    lateral : dict
        ``bank``, ``turn_rate``, ``sideslip`` -> float or array (rad, rad/s) of a turn
        table (empty for a longitudinal table).
    coordination : str
        ``"sideslip"`` or ``"ball"`` (turn tables).
    linearize : dict
        The optional ``[linearize]`` section: ``states``, ``inputs``, ``outputs`` as comma
        strings (absent keys: the defaults), ``axes`` (``"wind"``).
    """

    name: str
    description: str
    model: str
    propulsion: str | None
    grid: dict = field(default_factory=dict)
    load_factor: float | None = None
    path: str = ""
    lateral: dict = field(default_factory=dict)
    coordination: str = "sideslip"
    linearize: dict = field(default_factory=dict)


def read_table_problem(name_or_path: str | Path) -> TableProblem:
    """Read and validate a trim-table problem file.

    Parameters
    ----------
    name_or_path : str or Path
        Embedded problem name (``aerosonde_table``) or a path.

    Returns
    -------
    TableProblem
        Grid in SI units and radians.
    """
    path, t, _ = read_problem_table(name_or_path, "trim_table")
    src = ProblemSource(path, t)
    src.sections(("problem", "model", "grid", "linearize"))
    mname, prop = src.model()
    grid_raw = src.section("grid", (*_GRID, "load_factor", *_LATERAL, "coordination"),
                           required=True)
    grid = {}
    for key, (name, scale) in _GRID.items():
        v = src.values(grid_raw, key, where="grid", default=None, scalar=True)
        if key == "speed_m_s" and v is None:
            raise src.fail("grid.speed_m_s", None, "missing key (airspeeds in m/s)")
        if v is not None:
            grid[name] = v * scale
    lf = src.number(grid_raw, "load_factor", where="grid", default=None, positive=True)
    lateral = {}
    for key, (name, scale) in _LATERAL.items():
        v = src.values(grid_raw, key, where="grid", default=None, scalar=True)
        if v is not None:
            lateral[name] = v * scale
    if "bank" in lateral and "turn_rate" in lateral:
        raise src.fail("grid.turn_rate_deg_s", grid_raw["turn_rate_deg_s"],
                       "give bank_deg or turn_rate_deg_s, not both")
    coordination = src.choice(grid_raw, "coordination", ("sideslip", "ball"), where="grid",
                              default="sideslip")
    if lateral and lf is not None:
        raise src.fail("grid.load_factor", lf, "a pull-up is not a turn table; give "
                       "bank_deg or turn_rate_deg_s for turns")
    lin = _linearize_section(src)
    if lin and lateral:
        raise ProblemFileError(f"{path}: [linearize] with a turn table (grid."
                               + ", grid.".join(k for k in _LATERAL if k in grid_raw)
                               + "): the grid linearisation is longitudinal only; trim "
                               "the turn table with trimopt table")
    meta = t["problem"]
    return TableProblem(name=meta["name"], description=meta.get("description", ""),
                        model=mname, propulsion=prop, grid=grid, load_factor=lf,
                        path=str(path), lateral=lateral, coordination=coordination,
                        linearize=lin)


def _linearize_section(src: ProblemSource) -> dict:
    """The optional ``[linearize]`` section, checked (names as comma strings)."""
    if "linearize" not in src.table:
        return {}
    sec = src.section("linearize", LINEARIZE_GRID_KEYS)
    out: dict = {}
    for key in ("states", "inputs", "outputs"):
        if key not in sec:
            continue
        v = sec[key]
        if isinstance(v, list) and v and all(isinstance(n, str) and n.strip() for n in v):
            out[key] = ",".join(n.strip() for n in v)
        elif isinstance(v, str) and v.strip():
            out[key] = v
        else:
            raise src.fail(f"linearize.{key}", v, "a non-empty list of names or a comma "
                           "string, e.g. [\"V\", \"alpha\", \"q\", \"theta\"]")
    axes = sec.get("axes", "wind")
    if axes != "wind":
        raise src.fail("linearize.axes", axes, "allowed: 'wind' (a grid is linearised in "
                       "wind axes, V, alpha, q, theta; body or stability axes at one "
                       "condition: a problem of kind linearize)")
    out["axes"] = axes
    return out
