"""Newton's method on exact CasADi Jacobians: the one implementation of trimopt.

A square system ``F(z, c) = 0`` (unknowns ``z``, conditions ``c``) is turned into a step
Function ``(z, c) -> (z - J^-1 F, F)`` by :func:`newton_functions`; :func:`solve_newton`
iterates it over any number of points at once (one mapped CasADi call per iteration, the
columns of ``z`` and ``c`` are the points). Points that converge stay where they are;
the others keep stepping until ``max_iter``. Two options cover what the callers need:

- ``max_step``: ``{index: limit}``; a step whose component ``index`` is larger than
  ``limit`` in magnitude is scaled down as a whole (damped Newton, used where a full step
  can leave the model's range, e.g. alpha beyond the stall);
- ``stop_nonfinite``: a point whose next iterate is not finite stops at its last finite
  iterate (instead of carrying NaN on).

:func:`newton_unrolled` writes a fixed number of the same steps into one symbolic
expression, which trim tables compile (JIT) and map over all points in one call.

Used by trim (:func:`solve_newton_batch`), trim tables, the cruise-flap-law trims of
``trimopt.optimal.schedule`` and the steady-state prediction of
``trimopt.linear.responses``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, NamedTuple

import casadi as ca
import numpy as np

from trimopt.errors import InputError

__all__ = ["NewtonSolution", "newton_functions", "newton_unrolled", "solve_newton",
           "solve_newton_batch"]


class NewtonSolution(NamedTuple):
    """What :func:`solve_newton` returns (unpacks as ``z, F, iterations``).

    Attributes
    ----------
    z : ndarray (n, N) or (n,)
        The last iterate of each point.
    F : ndarray (m, N) or (m,)
        Residuals at ``z``.
    iterations : ndarray of int (N,) or int
        Iterations each point needed; ``max_iter + 1`` where it did not converge.
    """

    z: np.ndarray
    F: np.ndarray
    iterations: Any


def newton_functions(F: ca.SX | ca.MX, z: ca.SX | ca.MX, c: ca.SX | ca.MX | None = None,
                     name: str = "newton") -> tuple[ca.Function, ca.Function]:
    """The Newton step and residual Functions of the square system ``F(z, c) = 0``.

    Parameters
    ----------
    F : casadi.SX or casadi.MX
        Residual expression (column, as many rows as ``z``).
    z : casadi.SX or casadi.MX
        Unknowns (symbolic column).
    c : casadi.SX or casadi.MX, optional
        Conditions (symbolic column); ``None`` for a system without conditions (the
        Functions then take an empty second argument).
    name : str
        Prefix of the Function names.

    Returns
    -------
    step : casadi.Function
        ``(z, c) -> (z - J(z, c)^-1 F(z, c), F(z, c))`` with the exact Jacobian ``J``.
    residual : casadi.Function
        ``(z, c) -> F(z, c)``.

    Raises
    ------
    InputError
        If the system is not square.
    """
    if F.numel() != z.numel():
        raise InputError(f"{z.numel()} unknowns but {F.numel()} equations: Newton needs a "
                         "square system")
    if c is None:
        c = type(z).sym("c", 0)
    J = ca.jacobian(F, z)
    step = ca.Function(f"{name}_step", [z, c], [z - ca.solve(J, F), F], ["z", "c"],
                       ["z_next", "F"])
    residual = ca.Function(f"{name}_residual", [z, c], [F], ["z", "c"], ["F"])
    return step, residual


def newton_unrolled(F: ca.SX, z: ca.SX, c: ca.SX, z0: ca.SX, c0: ca.SX,
                    iterations: int) -> tuple[ca.SX, ca.SX, ca.SX]:
    """``iterations`` Newton steps from ``z0`` written out as one symbolic expression.

    Parameters
    ----------
    F : casadi.SX
        Residual expression of ``z`` and ``c`` (square in ``z``).
    z, c : casadi.SX
        The symbols ``F`` is written in.
    z0, c0 : casadi.SX
        Start and conditions of the unrolled iteration (symbols or expressions).
    iterations : int
        Number of steps.

    Returns
    -------
    z : casadi.SX
        The iterate after ``iterations`` steps.
    F : casadi.SX
        The residual there.
    norms : casadi.SX
        ``(iterations + 1,)`` largest absolute residual before each step and at the end
        (the caller counts iterations from it).
    """
    F_of = ca.Function("F", [z, c], [F])
    J_of = ca.Function("J", [z, c], [ca.jacobian(F, z)])
    zk, norms = z0, []
    for _ in range(iterations):
        Fk = F_of(zk, c0)
        norms.append(ca.mmax(ca.fabs(Fk)))
        zk = zk - ca.solve(J_of(zk, c0), Fk)
    Fk = F_of(zk, c0)
    norms.append(ca.mmax(ca.fabs(Fk)))
    return zk, Fk, ca.vertcat(*norms)


def _damping(z: np.ndarray, z_next: np.ndarray, max_step: Mapping[int, float]) -> np.ndarray:
    dz = z_next - z
    scale = np.ones(z.shape[1])
    for i, limit in max_step.items():
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.minimum(scale, limit / np.maximum(np.abs(dz[i]), 1e-300))
    return z + dz * scale[None, :]


def solve_newton(step: ca.Function, residual: ca.Function, z0: Any, c: Any = None, *,
                 tol: float = 1e-10, max_iter: int = 30,
                 max_step: Mapping[int, float] | None = None,
                 stop_nonfinite: bool = False) -> NewtonSolution:
    """Newton's method on one or many points at once.

    Every iteration evaluates ``step`` mapped over the points; a point has converged
    when every residual is finite and below ``tol`` in magnitude, and then stays put.

    Parameters
    ----------
    step : casadi.Function
        ``(z, c) -> (z_next, F)`` as made by :func:`newton_functions`.
    residual : casadi.Function
        ``(z, c) -> F``, evaluated once more at the answer.
    z0 : array_like (n, N) or (n,)
        Starting points, one column per point (a 1-D array for one point).
    c : array_like (n_c, N) or (n_c,), optional
        Conditions, one column per point; ``None`` when the system has none.
    tol : float
        Largest accepted absolute residual of any equation.
    max_iter : int
        Iterations after the first evaluation (``max_iter + 1`` evaluations at most).
    max_step : dict, optional
        ``{index of z: largest |step| of that component}``; longer steps are scaled down
        as a whole (damped Newton). ``None``: full steps.
    stop_nonfinite : bool
        Stop a point at its last finite iterate when the next one is not finite.

    Returns
    -------
    NewtonSolution
        ``z, F, iterations`` (1-D arrays and an int for a 1-D ``z0``).
    """
    z = np.array(z0, float)
    single = z.ndim == 1
    if single:
        z = z[:, None]
    N = z.shape[1]
    cc = np.zeros((0, N)) if c is None else np.array(c, float)
    if cc.ndim == 1:
        cc = cc[:, None]
    stepN = step.map(N) if N > 1 else step
    iters = np.full(N, max_iter + 1)
    done = np.zeros(N, bool)
    for k in range(max_iter + 1):
        z_next, F = stepN(z, cc)
        F = np.array(F)
        ok = np.all(np.abs(F) < tol, axis=0) & np.all(np.isfinite(F), axis=0)
        iters[ok & ~done] = k
        done |= ok
        if done.all():
            break
        z_next = np.array(z_next)
        if max_step:
            z_next = _damping(z, z_next, max_step)
        if stop_nonfinite:
            finite = np.all(np.isfinite(z_next), axis=0)
            done |= ~finite
            z_next = np.where(finite[None, :], z_next, z)
        z = np.where(done[None, :], z, z_next)
    F = np.array((residual.map(N) if N > 1 else residual)(z, cc))
    if single:
        return NewtonSolution(z[:, 0], F[:, 0], int(iters[0]))
    return NewtonSolution(z, F, iters)


def solve_newton_batch(problem: Any, c: np.ndarray, z0: np.ndarray, *, tol: float = 1e-10,
                       max_iter: int = 30) -> NewtonSolution:
    """Newton's method on many points of a trim problem at once.

    Parameters
    ----------
    problem : TrimProblem
        A square trim problem (``problem.step_fn`` and ``problem.residual_fn``).
    c : ndarray (n_c, N)
        Condition vectors (:meth:`TrimProblem.conditions`).
    z0 : ndarray (n_unknowns, N)
        Starting points (:meth:`TrimProblem.guess`).
    tol : float
        Largest accepted absolute residual.
    max_iter : int
        Iteration limit.

    Returns
    -------
    NewtonSolution
        ``z`` (n_unknowns, N), ``F`` (n_eq, N) residuals at ``z``, ``iterations`` (N,):
        ``max_iter + 1`` where a point did not converge.

    Raises
    ------
    InputError
        If the problem is not square.
    """
    if problem.step_fn is None:
        raise InputError(f"{len(problem.unknowns)} unknowns but {problem.n_eq} equations: "
                         "Newton needs a square system (fix more variables or give an "
                         "objective)")
    return solve_newton(problem.step_fn, problem.residual_fn, np.asarray(z0, float),
                        np.asarray(c, float), tol=tol, max_iter=max_iter)
