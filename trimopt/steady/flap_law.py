"""Trims that follow the automated cruise-flap law (thesis Eq. 4.1): the law's constants
of a model and the law solved as one more trim equation.

``flap = (CL - CL_ideal0)/(2 sin theta_f)``: CL depends on the flap, so the law is a fixed
point of the trim, solved by Newton's method on the exact Jacobian together with the trim
equations. The flap schedules (:mod:`trimopt.optimal.schedule`) compare their optima with
these trims; the closed loop (:mod:`trimopt.closed_loop`) settles to them.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import casadi as ca
import numpy as np

from trimopt.errors import InputError
from trimopt.model import Model
from trimopt.physics.thin_airfoil import cruise_flap_law, hinge_angle
from trimopt.steady.engine import NEWTON_STEPS
from trimopt.steady.newton import newton_functions, newton_unrolled, solve_newton
from trimopt.steady.problem import TrimProblem
from trimopt.sweeps.batch import evaluate, ready_function
from trimopt.sweeps.cache import compiler, function_key

__all__ = ["law_constants", "law_trim"]


def law_constants(model: Model) -> tuple[float, float] | None:
    """The constants of the cruise-flap law (thesis Eq. 4.1).

    Parameters
    ----------
    model : Model
        Aircraft model.

    Returns
    -------
    tuple of float or None
        ``(CL_ideal0, theta_f)``; ``None`` if the model has no ``[flap_polar]`` data
        (then no law is defined).
    """
    s = model.data.sections
    if "flap_polar" in s:
        fp = s["flap_polar"]
        return float(fp["CL_ideal0"]), float(hinge_angle(fp["hinge_x_c"]))
    return None


LAW_CHUNK = 64
"""Points per call of the compiled law Function (a schedule has tens of speeds; one
library serves every call, padded to this size)."""


class _LawSystem(NamedTuple):
    problem: TrimProblem
    step: ca.Function
    residual: ca.Function
    point: ca.Function
    key: str


@lru_cache(maxsize=16)
def _law_system(model: Model) -> _LawSystem:
    """The law's square system of a model, its Newton Functions and the fused Function
    (:data:`NEWTON_STEPS` steps from a start, as the batch engine's)."""
    lc = law_constants(model)
    tp = TrimProblem(model, fixed=("V",))
    z, cs = tp.z_sym, tp.c_sym
    x, u, p = tp.xup_fn(z, cs)
    CL = model.g(x, u, p)[model.outputs.index("CL")]
    flap = u[model.inputs.index("flap")]
    F = ca.vertcat(tp.F_sym, flap - cruise_flap_law(CL, lc[0], lc[1]))
    step_fn, res_fn = newton_functions(F, z, cs, name="law")
    z0 = ca.SX.sym("z0", z.numel())
    c0 = ca.SX.sym("c", cs.numel())
    zk, Fk, norms = newton_unrolled(F, z, cs, z0, c0, NEWTON_STEPS)
    point = ca.Function("trimopt_law_point", [z0, c0], [zk, Fk, norms], ["z0", "c"],
                        ["z", "F", "norms"])
    key = function_key(point, _law_options())
    return _LawSystem(tp, step_fn, res_fn, point, key)


def _law_options() -> dict:
    return {"purpose": "cruise-flap law trim", "newton_steps": NEWTON_STEPS,
            "chunk_size": LAW_CHUNK}


def _law_function(law: _LawSystem, points: int, compile: bool | None) -> ca.Function:
    """The fused law Function for a chunk of ``points``: compiled through the cache and
    mapped over :data:`LAW_CHUNK` when allowed, else mapped over exactly ``points`` in the
    virtual machine."""
    if compile is False or compiler() is None:
        return law.point.map(points) if points > 1 else law.point
    return ready_function(law.point, law.key, _law_options(), compile, LAW_CHUNK)


def law_trim(model: Model, c: np.ndarray, z0: np.ndarray | None = None,
             tol: float = 1e-10, compile: bool | None = None
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, TrimProblem]:
    """Trims that follow the cruise-flap law (thesis Eq. 4.1) at conditions ``c``.

    The law ``flap = (CL - CL_ideal0)/(2 sin theta_f)`` is appended to the trim equations
    of ``TrimProblem(model, fixed=("V",))`` as one more equation (CL depends on the flap,
    so the law is a fixed point), and the square system is solved by Newton's method on
    its exact Jacobian, vectorised over the columns of ``c``: the batch engine's fused
    Newton steps (compiled through the cache by default), then continued Newton where
    the residual is still above ``tol``.

    Parameters
    ----------
    model : Model
        Aircraft model with ``[flap_polar]`` data.
    c : ndarray (n_c, N)
        Condition vectors of ``TrimProblem(model, fixed=("V",))``.
    z0 : ndarray (n_unknowns, N), optional
        Starting points (default the problem's guess).
    tol : float
        Largest accepted absolute residual.
    compile : bool or None
        Native code through the compiled-Function cache (None: when a compiler exists;
        False or ``TRIMOPT_NO_COMPILE=1``: the CasADi virtual machine, the same numbers).

    Returns
    -------
    z : ndarray (n_unknowns, N)
        The trims.
    F : ndarray (n_eq + 1, N)
        Residuals (the last row is the law's).
    iterations : ndarray (N,)
        Newton iterations per point.
    problem : TrimProblem
        The trim problem whose unknowns ``z`` are.

    Raises
    ------
    InputError
        If the model has no ``[flap_polar]`` data.
    """
    if law_constants(model) is None:
        raise InputError(f"model {model.name!r} has no [flap_polar] data, so the cruise-flap "
                         "law (Eq. 4.1) is not defined for it")
    law = _law_system(model)
    tp = law.problem
    c = np.asarray(c, float)
    if c.ndim == 1:
        c = c[:, None]
    z0 = tp.guess(c) if z0 is None else np.asarray(z0, float).reshape(-1, c.shape[1])
    N = c.shape[1]
    parts = {k: [] for k in ("z", "F", "norms")}
    for a in range(0, N, LAW_CHUNK):
        b = min(a + LAW_CHUNK, N)
        ev = evaluate(_law_function(law, b - a, compile), z0[:, a:b], c[:, a:b])
        for k in parts:
            parts[k].append(np.array(ev[k], float))
    z, F, norms = (np.hstack(parts[k]) for k in ("z", "F", "norms"))
    with np.errstate(invalid="ignore"):
        conv = np.isfinite(norms[-1]) & (norms[-1] < tol)
    iters = np.where(conv, np.argmax(norms < tol, axis=0), NEWTON_STEPS + 1)
    failed = np.flatnonzero(~conv)
    if failed.size:  # continued Newton where the fused steps did not converge
        sol = solve_newton(law.step, law.residual, z[:, failed], c[:, failed], tol=tol,
                           max_iter=40)
        z[:, failed] = sol.z.reshape(-1, failed.size)
        F[:, failed] = sol.F.reshape(-1, failed.size)
        iters[failed] = NEWTON_STEPS + np.asarray(sol.iterations)
    return z, F, iters, tp
