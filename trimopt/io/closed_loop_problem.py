"""Problem files of kind ``closed_loop``: a closed-loop scenario and its cases.

Layout (every key optional except ``[problem]``; explicit CLI options win)::

    [problem]   kind = "closed_loop", name, description
    [model]     name = "aerosonde-adaptive"
    [condition] speed_m_s, altitude_m, mass_kg, flap_deg
    [simulate]  duration_s, flap_law, flap_on_at_s, flap_period_s, coupling,
                speed_commands = [[t_s, V_m_s], ...], altitude_commands = [[t_s, h_m], ...],
                turbulence, seed, speed_loop, altitude_loop, schedule_objective,
                schedule_variable, dt_s, substeps, method
    [[case]]    label = "...", and any [simulate] key: one run per case, the case's keys
                over [simulate]'s (no [[case]]: one run)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from trimopt.errors import ProblemFileError
from trimopt.io.problem_grammar import read_problem_table
from trimopt.io.schema import check_keys

__all__ = ["SIMULATE_KEYS", "ClosedLoopProblem", "read_closed_loop_problem"]

SIMULATE_KEYS = ("duration_s", "flap_law", "flap_on_at_s", "flap_period_s", "coupling",
                 "speed_commands", "altitude_commands", "turbulence", "seed", "speed_loop",
                 "altitude_loop", "schedule_objective", "schedule_variable", "dt_s",
                 "substeps", "method", "thrust_limit_factor")
_TYPES = {"duration_s": (int, float), "flap_law": str, "flap_on_at_s": (int, float),
          "flap_period_s": (int, float), "coupling": bool, "speed_commands": list,
          "altitude_commands": list, "turbulence": str, "seed": int, "speed_loop": bool,
          "altitude_loop": bool, "schedule_objective": str, "schedule_variable": str,
          "dt_s": (int, float), "substeps": int, "method": str,
          "thrust_limit_factor": (int, float)}


@dataclass
class ClosedLoopProblem:
    """A closed-loop scenario read from a problem file.

    Attributes
    ----------
    path : Path
        The file.
    name, description : str
        From ``[problem]``.
    model : dict
        ``[model]`` (``name``, optional ``propulsion``: ``engine`` or ``thrust``).
    condition : dict
        ``[condition]`` (``speed_m_s``, ``altitude_m``, ``mass_kg``, ``flap_deg``).
    cases : list of dict
        One per run: ``label`` and the ``[simulate]`` keys merged with the case's.
    """

    path: Path
    name: str
    description: str
    model: dict = field(default_factory=dict)
    condition: dict = field(default_factory=dict)
    cases: list = field(default_factory=list)


def _check(sec: dict, path: Path, where: str) -> dict:
    for k, v in sec.items():
        t = _TYPES.get(k)
        if t is None:
            continue
        if isinstance(v, bool) and t is not bool or not isinstance(v, t):
            raise ProblemFileError(f"{path}: {where}.{k} = {v!r} has the wrong type")
        if k.endswith("_commands"):
            for pair in v:
                if not (isinstance(pair, list) and len(pair) == 2
                        and all(isinstance(a, (int, float)) and not isinstance(a, bool)
                                for a in pair)):
                    raise ProblemFileError(f"{path}: {where}.{k} entry {pair!r} must be "
                                           "[time_s, value]")
    return sec


def read_closed_loop_problem(name_or_path: str | Path) -> ClosedLoopProblem:
    """Read and check a ``closed_loop`` problem file.

    Parameters
    ----------
    name_or_path : str or Path
        Embedded problem name or path.

    Returns
    -------
    ClosedLoopProblem

    Raises
    ------
    ProblemFileError
        Unknown sections or keys, wrong types (naming file and key).
    """
    path, table, _ = read_problem_table(name_or_path, "closed_loop")
    check_keys(table, ("problem", "model", "condition", "simulate", "case"), file=path,
               where="", error=ProblemFileError)
    model = table.get("model", {})
    check_keys(model, ("name", "propulsion"), file=path, where="model",
               error=ProblemFileError)
    if model.get("propulsion", "engine") not in ("engine", "thrust"):
        raise ProblemFileError(f"{path}: model.propulsion = {model['propulsion']!r} must be "
                               "'engine' or 'thrust'")
    cond = table.get("condition", {})
    check_keys(cond, ("speed_m_s", "altitude_m", "mass_kg", "flap_deg"), file=path,
               where="condition", error=ProblemFileError)
    for k, v in cond.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ProblemFileError(f"{path}: condition.{k} = {v!r} must be a number")
    base = table.get("simulate", {})
    check_keys(base, SIMULATE_KEYS, file=path, where="simulate", error=ProblemFileError)
    _check(base, path, "simulate")
    cases = table.get("case", [{}])
    if not isinstance(cases, list) or not cases:
        raise ProblemFileError(f"{path}: [[case]] must be a list of tables")
    out = []
    for i, c in enumerate(cases):
        check_keys(c, ("label",) + SIMULATE_KEYS, file=path, where=f"case[{i}]",
                   error=ProblemFileError)
        _check(c, path, f"case[{i}]")
        merged = {**base, **c}
        merged.setdefault("label", f"case {i + 1}")
        out.append(merged)
    return ClosedLoopProblem(path=path, name=table["problem"]["name"],
                             description=table["problem"].get("description", ""),
                             model=dict(model), condition=dict(cond), cases=out)
