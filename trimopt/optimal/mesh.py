"""Radau collocation meshes on ``[0, 1]``: points, interpolation, error estimate, refinement.

A mesh is an increasing array of breakpoints ``0 = s_0 < s_1 < ... < s_N = 1``; interval
``k`` has width ``h_k`` and, for degree ``d``, the Radau IIA points
``s_k + tau_j h_k`` (``tau_1 < ... < tau_d = 1``). The state polynomial of an interval
interpolates the node value (``tau_0 = 0``) and the ``d`` collocation values; an algebraic
variable (a control) is the degree ``d - 1`` polynomial through its ``d`` collocation values.

Error estimate (per interval, between the collocation points): with ``X(tau)`` the state
polynomial and ``Z(tau)`` the algebraic polynomial, the residual
``r(tau) = (dX/dtau - h_k F(X, Z)) / x_scale`` vanishes at the collocation points; its
largest value at the midpoints between them (and between ``tau_0`` and ``tau_1``) estimates the
scaled local state error of the interval (``r`` is ``h_k`` times the residual of the ODE, so
its magnitude is that of the error it makes over the interval). Path constraints
(quasi-steady equations) are evaluated at the same points, scaled, and weighted by
``h_k`` (their effect on the states; a jump of the algebraic variables is then resolved
by refining around it). The interval's error is the larger of the two (Betts, *Practical
Methods for Optimal Control*, 2nd ed., Sec. 4.7, in its simplest form).

Refinement: an interval whose error exceeds the tolerance is split into
``n = ceil((err / tol)^(1 / (d + 1)))`` equal parts (at least 2, at most ``max_split``), the
order at which a degree-``d`` collocation's local error falls with ``h``.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

__all__ = [
    "collocation_times",
    "error_points",
    "interpolate",
    "lagrange_basis",
    "radau",
    "refine_mesh",
]


def radau(d: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Radau IIA points and the matrices of the interval polynomial.

    Parameters
    ----------
    d : int
        Collocation degree (number of collocation points).

    Returns
    -------
    tau : ndarray (d + 1,)
        ``0`` then the Radau points (the last is 1).
    C : ndarray (d + 1, d + 1)
        ``C[r, j]``: derivative of the Lagrange basis ``r`` (over ``tau``) at ``tau_j``.
    D : ndarray (d + 1,)
        Basis values at ``tau = 1``.
    B : ndarray (d,)
        Quadrature weights over ``[0, 1]`` of the collocation points.
    """
    tau = np.r_[0.0, ca.collocation_points(d, "radau")]
    C = np.zeros((d + 1, d + 1))
    D = np.zeros(d + 1)
    for r in range(d + 1):
        p = np.poly1d([1.0])
        for s in range(d + 1):
            if s != r:
                p *= np.poly1d([1.0, -tau[s]]) / (tau[r] - tau[s])
        D[r] = p(1.0)
        dp = np.polyder(p)
        for j in range(d + 1):
            C[r, j] = dp(tau[j])
    B = np.zeros(d)
    for j in range(1, d + 1):
        p = np.poly1d([1.0])
        for s in range(1, d + 1):
            if s != j:
                p *= np.poly1d([1.0, -tau[s]]) / (tau[j] - tau[s])
        ip = np.polyint(p)
        B[j - 1] = ip(1.0) - ip(0.0)
    return tau, C, D, B


def lagrange_basis(points: np.ndarray, t: np.ndarray, derivative: bool = False) -> np.ndarray:
    """Values (or derivatives) of the Lagrange basis of ``points`` at ``t``.

    Parameters
    ----------
    points : ndarray (n,)
        Distinct interpolation points.
    t : ndarray (m,)
        Evaluation points.
    derivative : bool
        Return the derivatives of the basis instead of its values.

    Returns
    -------
    ndarray (m, n)
        ``L[i, r]`` = basis ``r`` (or its derivative) at ``t_i``.
    """
    points = np.asarray(points, float)
    t = np.atleast_1d(np.asarray(t, float))
    n = len(points)
    L = np.zeros((len(t), n))
    for r in range(n):
        p = np.poly1d([1.0])
        for s in range(n):
            if s != r:
                p *= np.poly1d([1.0, -points[s]]) / (points[r] - points[s])
        L[:, r] = (np.polyder(p) if derivative else p)(t)
    return L


def collocation_times(mesh: np.ndarray, d: int) -> np.ndarray:
    """The collocation points of every interval, in order (``d N`` values).

    Parameters
    ----------
    mesh : ndarray (N + 1,)
        Breakpoints.
    d : int
        Collocation degree.

    Returns
    -------
    ndarray (d N,)
        ``s_k + tau_j h_k`` for ``k = 0..N-1``, ``j = 1..d``.
    """
    tau = radau(d)[0][1:]
    h = np.diff(mesh)
    return (mesh[:-1, None] + h[:, None] * tau[None, :]).ravel()


def error_points(d: int) -> np.ndarray:
    """Points of an interval (``tau`` in ``(0, 1)``) where the error is estimated.

    Parameters
    ----------
    d : int
        Collocation degree.

    Returns
    -------
    ndarray (d,)
        Midpoints between ``0, tau_1, ..., tau_d``.
    """
    tau = radau(d)[0]
    return 0.5 * (tau[:-1] + tau[1:])


def interpolate(mesh: np.ndarray, d: int, Xn: np.ndarray, Xc: np.ndarray, Zc: np.ndarray,
                s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate a collocation solution's polynomials at arbitrary points.

    Parameters
    ----------
    mesh : ndarray (N + 1,)
        Breakpoints of the solution.
    d : int
        Collocation degree.
    Xn : ndarray (nx, N + 1)
        States at the breakpoints.
    Xc : ndarray (nx, d N)
        States at the collocation points.
    Zc : ndarray (nz, d N)
        Algebraic variables at the collocation points.
    s : ndarray (m,)
        Where to evaluate, in ``[0, 1]``.

    Returns
    -------
    X : ndarray (nx, m)
        The state polynomials at ``s``.
    Z : ndarray (nz, m)
        The algebraic polynomials (degree ``d - 1``, extrapolated below ``tau_1``).
    """
    tau = radau(d)[0]
    s = np.atleast_1d(np.asarray(s, float))
    N = len(mesh) - 1
    k = np.clip(np.searchsorted(mesh, s, side="right") - 1, 0, N - 1)
    h = np.diff(mesh)
    X = np.zeros((Xn.shape[0], len(s)))
    Z = np.zeros((Zc.shape[0], len(s)))
    for kk in np.unique(k):
        sel = np.flatnonzero(k == kk)
        tt = (s[sel] - mesh[kk]) / h[kk]
        pts = np.c_[Xn[:, kk], Xc[:, d * kk:d * (kk + 1)]]
        X[:, sel] = pts @ lagrange_basis(tau, tt).T
        if d == 1:
            Z[:, sel] = Zc[:, [kk]]
        else:
            Z[:, sel] = Zc[:, d * kk:d * (kk + 1)] @ lagrange_basis(tau[1:], tt).T
    return X, Z


def refine_mesh(mesh: np.ndarray, errors: np.ndarray, tol: float, d: int,
                max_split: int = 4, max_intervals: int = 2000) -> np.ndarray:
    """Split every interval whose error estimate exceeds ``tol``.

    Parameters
    ----------
    mesh : ndarray (N + 1,)
        Breakpoints.
    errors : ndarray (N,)
        Error estimate per interval.
    tol : float
        Tolerance.
    d : int
        Collocation degree (sets how many parts an interval needs).
    max_split : int
        Largest number of parts one interval is split into per refinement.
    max_intervals : int
        Cap on the refined mesh's size (the worst intervals are split first).

    Returns
    -------
    ndarray
        The new breakpoints (the old ones are kept).
    """
    errors = np.asarray(errors, float)
    parts = np.ones(len(errors), dtype=int)
    bad = errors > tol
    with np.errstate(divide="ignore", invalid="ignore"):
        want = np.ceil((errors[bad] / tol) ** (1.0 / (d + 1)))
    parts[bad] = np.clip(np.nan_to_num(want, nan=max_split, posinf=max_split), 2, max_split)
    room = max_intervals - len(errors)
    if parts.sum() - len(errors) > room:
        order = np.argsort(-errors)
        parts[:] = 1
        for k in order:
            if not bad[k] or room <= 0:
                break
            extra = min(int(np.clip(math.ceil((errors[k] / tol) ** (1.0 / (d + 1))), 2,
                                    max_split)) - 1, room)
            parts[k] += extra
            room -= extra
    out = [mesh[0]]
    for k, n in enumerate(parts):
        out.extend(np.linspace(mesh[k], mesh[k + 1], n + 1)[1:])
    return np.array(out)
