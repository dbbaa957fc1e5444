"""trimopt: trim, linearisation and optimal control of aircraft and airfoils with
trailing-edge (cruise) flaps, built on CasADi symbolic models.

The analyses live in their modules: ``trimopt.trim.trim``, ``trimopt.sweep.trim_table``,
``trimopt.linearize.linearize``, ``trimopt.modes``, ``trimopt.schedule.flap_schedule``,
``trimopt.ocp``, ``trimopt.aero.unsteady``.
"""

from .catalog import list_models, load_model, load_model_data
from .errors import (
    InputError,
    ModelFileError,
    ProblemFileError,
    SolverError,
    TrimError,
    TrimoptError,
)
from .model import Model
from .schedule import flap_schedule
from .sweep import trim_table

__version__ = "0.1.0"

__all__ = [
    "Model", "load_model", "load_model_data", "list_models", "trim_table", "flap_schedule",
    "TrimoptError", "ModelFileError", "ProblemFileError", "InputError", "TrimError",
    "SolverError",
]
