"""trimopt: trim, linearisation and optimal control of aircraft and airfoils with
trailing-edge (cruise) flaps, built on CasADi symbolic models."""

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

__version__ = "0.1.0"

__all__ = [
    "Model", "load_model", "load_model_data", "list_models",
    "TrimoptError", "ModelFileError", "ProblemFileError", "InputError", "TrimError",
    "SolverError",
]
