"""trimopt: trim, linearisation and optimal control of aircraft and airfoils with
trailing-edge (cruise) flaps, built on CasADi symbolic models.

The user's verbs are re-exported here::

    from trimopt import load_model, trim, trim_table, linearize, analyse, flap_schedule

The packages, in data-flow order: ``io`` (files, catalog), ``physics`` (pure CasADi
expressions), ``airfoil`` (unsteady 2-D loads), ``steady`` (trim, tables, static
stability), ``linear`` (linearisation, modes, handling qualities, controllability),
``optimal`` (flap schedules, OCP), ``plots``, ``report``, ``cli``. See
``docs/architecture.md``.
"""

from trimopt.airfoil.study import unsteady_loads
from trimopt.closed_loop.simulation import simulate
from trimopt.errors import (
    InputError,
    ModelFileError,
    ProblemFileError,
    SolverError,
    TrimError,
    TrimoptError,
)
from trimopt.io.catalog import list_models, load_model, load_model_data
from trimopt.linear.analysis import analyse
from trimopt.linear.linearization import linearize, linearize_table
from trimopt.model import Model
from trimopt.optimal.ocp_solver import solve_ocp
from trimopt.optimal.schedule import flap_schedule
from trimopt.steady.statics import static_stability
from trimopt.steady.tables import trim_table
from trimopt.steady.trimming import trim
from trimopt.version import __version__

__all__ = [
    "Model", "load_model", "load_model_data", "list_models",
    "trim", "trim_table", "static_stability",
    "linearize", "linearize_table", "analyse",
    "flap_schedule", "solve_ocp", "unsteady_loads", "simulate",
    "TrimoptError", "ModelFileError", "ProblemFileError", "InputError", "TrimError",
    "SolverError", "__version__",
]
