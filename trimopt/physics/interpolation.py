"""Cubic-spline interpolation of tables as plain expressions (floats, SX or MX).

CasADi's ``interpolant`` objects appear in SX graphs as opaque call nodes, which cannot be
expanded, JIT-inlined or code-generated together with the rest of a model. Here the
interpolating cubic spline with not-a-knot end conditions (as MATLAB's ``spline`` and
``scipy.interpolate.CubicSpline``; CasADi's ``bspline`` interpolant gives the same values)
is written in the truncated-power basis of its space,

    phi(t) = [1, t, t^2, t^3, (t - t_2)_+^3, ..., (t - t_(n-3))_+^3],   t = (x - x_0)/(x_n - x_0),

so a table costs a few multiply-adds and ``fmax`` operations, with continuous first and
second derivatives, and the whole model stays one SX graph. The not-a-knot spline has no
knot at the second and the second-to-last grid point, so these ``n`` functions span exactly
its space; the coefficients solve ``phi(t_i) . c = y_i``. Two-dimensional tables use the
tensor product: ``z(x, y) = phi(x)^T C psi(y)``, which interpolates every grid value.
Outside the grid the end polynomials are continued (callers keep arguments in range).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["Spline1D", "Spline2D"]


def _positive_part(d):
    """``max(d, 0)`` as ``(d + |d|) / 2``: exactly ``fmax(d, 0)`` for every finite ``d``
    (``2 d`` and the halving are exact in floating point; a NaN stays NaN), but compiled
    to an add, an ``andpd`` and a multiply instead of a call of the C library's ``fmax``
    (which gcc does not inline without ``-ffast-math``) or a branch on the knot
    comparison."""
    return 0.5 * (d + ca.fabs(d))


class _Basis:
    """Truncated-power basis of the not-a-knot cubic spline on ``knots``."""

    def __init__(self, knots):
        k = np.asarray(knots, float)
        if k.ndim != 1 or k.size < 4:
            raise ValueError("a cubic spline needs at least 4 knots")
        if np.any(np.diff(k) <= 0):
            raise ValueError("spline knots must be strictly increasing")
        self.x0, self.span = float(k[0]), float(k[-1] - k[0])
        self.t = (k - self.x0) / self.span
        self.inner = self.t[2:-2]
        B = np.array([self._numeric(ti) for ti in self.t])
        self.inv = np.linalg.inv(B)

    def _numeric(self, t):
        return np.r_[1.0, t, t * t, t**3, np.maximum(t - self.inner, 0.0) ** 3]

    def __call__(self, x):
        t = (x - self.x0) / self.span
        if isinstance(t, (ca.SX, ca.MX)):
            return ca.vertcat(1, t, t * t, t**3,
                              *[_positive_part(t - ti) ** 3 for ti in self.inner])
        return self._numeric(float(t))


class Spline1D:
    """Interpolating cubic spline ``y(x)`` through ``(knots, values)``.

    Examples
    --------
    >>> s = Spline1D([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 8.0, 27.0])
    >>> round(float(s(1.5)), 12)   # a cubic is reproduced exactly
    3.375
    """

    def __init__(self, knots, values):
        self.basis = _Basis(knots)
        values = np.asarray(values, float)
        if values.shape != self.basis.t.shape:
            raise ValueError("Spline1D needs one value per knot")
        self.c = self.basis.inv @ values

    def __call__(self, x):
        phi = self.basis(x)
        if isinstance(phi, (ca.SX, ca.MX)):
            return ca.dot(ca.DM(self.c), phi)
        return float(self.c @ phi)


class Spline2D:
    """Tensor-product interpolating cubic spline ``z(x, y)`` on the grid ``xk x yk`` with
    ``values[i][j] = z(xk[i], yk[j])``."""

    def __init__(self, xk, yk, values):
        self.bx, self.by = _Basis(xk), _Basis(yk)
        Z = np.asarray(values, float)
        if Z.shape != (self.bx.t.size, self.by.t.size):
            raise ValueError(f"Spline2D values must be {self.bx.t.size}x{self.by.t.size}")
        self.C = self.bx.inv @ Z @ self.by.inv.T

    def __call__(self, x, y):
        px, py = self.bx(x), self.by(y)
        if isinstance(px, (ca.SX, ca.MX)) or isinstance(py, (ca.SX, ca.MX)):
            return ca.dot(px, ca.mtimes(ca.DM(self.C), py))
        return float(px @ self.C @ py)
