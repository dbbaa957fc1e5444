"""Elementary functions that work on floats, numpy arrays and CasADi expressions alike.

The physics modules are written once for both worlds: a float in gives a float out
(through :mod:`math`, so results are bit-identical to plain Python), a numpy array gives
an array (:mod:`numpy`), and a CasADi ``SX``/``MX``/``DM`` gives a CasADi expression.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np

__all__ = ["Scalar", "acos", "cos", "fabs", "is_symbolic", "sin", "sqrt"]

Scalar = Any
"""A float, a numpy array or a CasADi SX/MX/DM expression."""

_CASADI = (ca.SX, ca.MX, ca.DM)


def is_symbolic(x: Scalar) -> bool:
    """Whether ``x`` is a CasADi object (SX, MX or DM).

    Parameters
    ----------
    x : float, ndarray or casadi.SX/MX/DM
        The value to test.

    Returns
    -------
    bool
        ``True`` for CasADi types.
    """
    return isinstance(x, _CASADI)


def _apply(x: Scalar, scalar, array, symbolic) -> Scalar:
    if isinstance(x, (int, float)):
        return scalar(x)
    if isinstance(x, _CASADI):
        return symbolic(x)
    return array(x)


def sin(x: Scalar) -> Scalar:
    """Sine of ``x`` (rad).

    Parameters
    ----------
    x : float, ndarray or casadi.SX/MX/DM
        Angle in radians.

    Returns
    -------
    float, ndarray or casadi.SX/MX/DM
        ``sin(x)`` of the same kind as ``x``.
    """
    return _apply(x, math.sin, np.sin, ca.sin)


def cos(x: Scalar) -> Scalar:
    """Cosine of ``x`` (rad).

    Parameters
    ----------
    x : float, ndarray or casadi.SX/MX/DM
        Angle in radians.

    Returns
    -------
    float, ndarray or casadi.SX/MX/DM
        ``cos(x)`` of the same kind as ``x``.
    """
    return _apply(x, math.cos, np.cos, ca.cos)


def acos(x: Scalar) -> Scalar:
    """Arc cosine of ``x`` (rad, in [0, pi]).

    Parameters
    ----------
    x : float, ndarray or casadi.SX/MX/DM
        Value in [-1, 1].

    Returns
    -------
    float, ndarray or casadi.SX/MX/DM
        ``acos(x)`` of the same kind as ``x``.
    """
    return _apply(x, math.acos, np.arccos, ca.acos)


def fabs(x: Scalar) -> Scalar:
    """Absolute value of ``x``.

    Parameters
    ----------
    x : float, ndarray or casadi.SX/MX/DM
        Value.

    Returns
    -------
    float, ndarray or casadi.SX/MX/DM
        ``|x|`` of the same kind as ``x``.
    """
    return _apply(x, abs, np.abs, ca.fabs)


def sqrt(x: Scalar) -> Scalar:
    """Square root of ``x``.

    Parameters
    ----------
    x : float, ndarray or casadi.SX/MX/DM
        Non-negative value.

    Returns
    -------
    float, ndarray or casadi.SX/MX/DM
        ``sqrt(x)`` of the same kind as ``x``.
    """
    return _apply(x, math.sqrt, np.sqrt, ca.sqrt)
