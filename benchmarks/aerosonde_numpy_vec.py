"""The plain-numpy Aerosonde trim equations of aerosonde_numpy.py, vectorised over points
and safe for complex-step differentiation (``abs`` as ``x sign(Re x)``).

The baseline "vectorised numpy Newton" of benchmarks/sweep_scale.py evaluates these on
all points at once.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import aerosonde_numpy as _ref  # noqa: E402 - the one copy of the equations
from aerosonde_numpy import isa_rho  # noqa: E402

__all__ = ["rates", "trim_residual", "isa_rho"]


def _abs(x):
    return np.where(np.real(x) >= 0, x, -x)


def rates(P, V, alpha, q, theta, h, de, df, T, mass):
    """dV/dt, dalpha/dt, dq/dt of aerosonde_numpy.rates on arrays (numpy, safe abs)."""
    return _ref.rates(P, V, alpha, q, theta, h, de, df, T, mass, xp=np, fabs=_abs)


def trim_residual(z, P, V, h, df, mass, gamma=0.0):
    """Straight-flight trim residual for z = (alpha, elevator, thrust), each (N,)."""
    alpha, de, T = z
    return rates(P, V, alpha, 0.0, alpha + gamma, h, de, df, T, mass)
