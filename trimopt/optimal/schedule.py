"""Minimum-drag (or thrust, or fuel-flow) flap schedules: one Ipopt NLP per flight condition.

At each condition (speed, altitude, mass, flight-path angle) the NLP is::

    minimise    J(x, u)                       drag, thrust or fuel_flow (a model output)
    over        alpha, q, theta, elevator, flap, thrust | throttle (+ omega with the engine)
    subject to  the trim equations of TrimProblem(model, fixed=("V",))   (= 0)
                bounds of alpha, every control (and omega)

The condition enters as the NLP parameter vector ``p`` (the ``TrimProblem`` condition
vector ``altitude, gamma, load_factor, mass, V``), so one ``nlpsol`` is built once and
called per point, warm-started from the previous optimum (primal and both multipliers).

The drag build-ups contain ``CDde |elevator|``, which has a kink at zero elevator; for the
Aerosonde the minimum often sits exactly there (the flap that trims the aircraft with the
elevator unloaded). The NLP is therefore solved on the two branches ``elevator >= 0`` and
``elevator <= 0`` (same compiled NLP, different ``lbx``/``ubx``), where everything is
smooth, and the better branch is kept: an exact treatment, not a smoothing. An optimum at
the branch bound is reported as the active bound ``elevator=0``. AeroSim's build-up
(Eq. 2.7) also has ``CDdf |flap|``; its flap sign is branched the same way.

Each optimum is compared with the trim at zero flap and with the trim that follows the
automated cruise-flap law (thesis Eq. 4.1) -- solved as one extra equation
``flap - (CL - CL_ideal0)/(2 sin theta_f) = 0`` in the trim, because CL depends on the flap
-- and cross-checked against a dense scan of trims over the flap angle.

With ``stability=`` the NLP also carries the handling-quality constraints of
:mod:`trimopt.optimal.hq_constraints` (exact quadratic factorisation of the 4-state
characteristic polynomial, damping ratios at or above the Level 1 limits).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

import trimopt.interrupts as interrupts
from trimopt.errors import InputError
from trimopt.model import Model
from trimopt.optimal import hq_constraints as sc
from trimopt.physics.atmosphere import ALTITUDE_RANGE
from trimopt.physics.thin_airfoil import cruise_flap_law, hinge_angle
from trimopt.results import RAD_TO_DEG, TabularResult, ipopt_status
from trimopt.steady.newton import newton_functions, solve_newton, solve_newton_batch
from trimopt.steady.optimum import OBJECTIVES
from trimopt.steady.problem import TrimProblem

__all__ = [
    "OBJECTIVES",
    "FlapSchedule",
    "ScheduleNLP",
    "flap_schedule",
    "law_constants",
    "law_trim",
    "mode_scales",
]

# OBJECTIVES (objective name -> model output it minimises) is trim's, so that trim and
# flap_schedule name their objectives the same way.
def objective_scale(model: Model, objective: str) -> float:
    """Typical size of an objective, so the NLP minimises a number of order one.

    Drag and thrust scale with the weight over a lift-to-drag ratio of 10 (10.8 N for the
    11 kg Aerosonde, about 1 kN for a Cessna 172); fuel flow with that thrust at 30 m/s
    and a specific fuel consumption of 3e-7 kg/J (1.0e-4 kg/s for the Aerosonde). Only
    the conditioning of Ipopt's problem depends on it, not the optimum.

    Parameters
    ----------
    model : Model
        The aircraft (its nominal mass).
    objective : {"drag", "thrust", "fuel"}
        The objective.

    Returns
    -------
    float
        The scale in the objective's unit.
    """
    weight = float(model.nominal.get("mass", 11.0)) * 9.80665
    thrust = weight / 10.0
    return thrust * 30.0 * 3e-7 if objective == "fuel" else thrust


def mode_scales(model: Model) -> np.ndarray:
    """Scales of the factors ``a1, a0`` (short period) and ``b1, b0`` (phugoid).

    The factors of ``det(sI - A)`` (:func:`trimopt.optimal.hq_constraints.factor_guess`)
    at the model's level trim at its nominal speed, altitude and mass with zero flap,
    each rounded to the nearest power of ten (in log): ``2 zeta w`` and ``w^2`` of both
    modes grow and shrink with the aircraft (Aerosonde 10, 100, 0.1, 0.1; c172x 10,
    100, 0.01, 0.1; 737 1, 1, 0.01, 0.01). Only Ipopt's conditioning depends on them.
    If that trim fails the matrix at the nominal states and inputs is used.

    Parameters
    ----------
    model : Model
        Longitudinal aircraft model.

    Returns
    -------
    ndarray
        ``[a1, a0, b1, b0]`` scales, each a power of ten, at least 1e-6.
    """
    from trimopt.steady.trimming import trim

    nom = model.nominal
    ps = [nom.get(n, 0.0) for n in model.params]
    r = trim(model, nom.get("V", 30.0), nom.get("h", 0.0), flap=0.0, raise_on_failure=False)
    x, u = r.x, r.u
    if r.status not in ("converged", "acceptable") or not np.all(np.isfinite(np.r_[x, u])):
        # no trim at the nominal point: the nominal values themselves
        x = [nom.get(n, 0.0) for n in model.states]
        u = [nom.get(n, 0.0) if n != "flap" else 0.0 for n in model.inputs]
    A = np.array(sc.longitudinal_A(model, x, u, ps), float)
    f = sc.factor_guess(A) if np.all(np.isfinite(A)) else np.full(4, np.nan)
    f = np.where(np.isfinite(f), np.abs(f), 1.0)
    return 10.0 ** np.round(np.log10(np.maximum(f, 1e-6)))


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


def _check_objective(model: Model, objective: str) -> str:
    if objective not in OBJECTIVES:
        raise InputError(f"objective {objective!r} is not allowed; choose one of "
                         + ", ".join(OBJECTIVES))
    out = OBJECTIVES[objective]
    if objective == "fuel" and "omega" not in model.states:
        raise InputError("objective 'fuel' needs the engine model: load the model with "
                         "propulsion='engine' (CLI: --propulsion engine)")
    if out not in model.outputs:
        raise InputError(f"objective {objective!r} needs output {out!r}, which model "
                         f"{model.name!r} does not have")
    return out


# ---------------------------------------------------------------------------------------
# The NLP, built once
# ---------------------------------------------------------------------------------------
class ScheduleNLP:
    """The minimum-objective trim NLP of a model, compiled once, parametric in the condition.

    Parameters
    ----------
    model : Model
        Longitudinal aircraft model.
    objective : {"drag", "thrust", "fuel"}
        Output minimised (``fuel`` needs the engine model).
    stability : dict, optional
        ``{"zeta_sp": 0.3, "zeta_ph": 0.04}``: add the exact quadratic-factor
        constraints of :mod:`trimopt.optimal.hq_constraints` with these damping minima.
    flap_bounds : (float, float), optional
        Flap range in rad (default the model's bounds).
    tol : float
        Ipopt ``tol`` (scaled KKT error accepted).

    Attributes
    ----------
    problem : TrimProblem
        The trim equations (``fixed=("V",)``); the NLP constraints are its ``F_sym``.
    names : list of str
        NLP variable names (trim unknowns, then ``a1, a0, b1, b0`` with stability).
    """

    def __init__(self, model: Model, objective: str = "drag", *, stability: dict | None = None,
                 flap_bounds: tuple[float, float] | None = None, tol: float = 1e-10):
        t0 = time.perf_counter()
        self.model = model
        self.objective = objective
        self.output = _check_objective(model, objective)
        self.problem = tp = TrimProblem(model, fixed=("V",))
        self.stability = dict(stability) if stability else None
        z, c, F = tp.z_sym, tp.c_sym, tp.F_sym
        x, u, p = tp.xup_fn(z, c)
        y = model.g(x, u, p)
        self.objective_scale = objective_scale(model, objective)
        J = y[model.outputs.index(self.output)] / self.objective_scale
        nz = len(tp.unknowns)
        self.scale = np.array([max(abs(model.nominal.get(n, 1.0)), 1e-3) for n in tp.unknowns])
        lb, ub = [], []
        for n in tp.unknowns:
            lo, hi = model.bounds.get(n, (-np.inf, np.inf))
            if n == "flap" and flap_bounds is not None:
                lo, hi = flap_bounds
            lb.append(lo)
            ub.append(hi)
        self.names = list(tp.unknowns)
        g_list, self.g_names = [F], list(tp.equations)
        lbg, ubg = [0.0] * tp.n_eq, [0.0] * tp.n_eq
        w = ca.SX.sym("w", 0)
        if self.stability:
            w = self._stability_constraints(x, u, p, z, c, g_list, lbg, ubg, lb, ub)
        wz = ca.vertcat(z, w)
        ws = ca.SX.sym("ws", wz.numel())
        wsub = ws * ca.DM(self.scale)
        G = ca.substitute(ca.vertcat(*g_list), wz, wsub)
        Js = ca.substitute(J, wz, wsub)
        self.lbx = np.array(lb) / self.scale
        self.ubx = np.array(ub) / self.scale
        self.lbg, self.ubg = np.array(lbg), np.array(ubg)
        self.nz = nz
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                "ipopt.tol": tol, "ipopt.constr_viol_tol": 1e-10,
                "ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-9,
                "ipopt.warm_start_mult_bound_push": 1e-9, "ipopt.mu_init": 1e-4,
                "ipopt.max_iter": 200, "error_on_fail": False,
                # no bound relaxation: tables kink exactly at bounds (the JSBSim flap
                # tables at 0 deg, |elevator| at 0), and iterates 1e-8 beyond a bound see
                # the other slope (c172x: 400+ -> ~40 iterations, the same optimum)
                "ipopt.bound_relax_factor": 0.0}
        self.solver = ca.nlpsol("flap_schedule", "ipopt",
                                {"x": ws, "p": c, "f": Js, "g": G}, opts)
        self.out_fn = ca.Function("outputs", [ws, c], [ca.substitute(y, wz, wsub)])
        # variables behind an |.| in the drag: the elevator always (CDde |elevator|), the
        # flap with AeroSim's build-up Eq. 2.7 (CDdf |flap|)
        self.kinks = ["elevator"]
        a = model.data.sections["aero"]
        if model.options.get("drag") == "aerosim" and a.get("CDdf", 0.0) != 0.0:
            self.kinks.append("flap")
        self.build_seconds = time.perf_counter() - t0

    def _stability_constraints(self, x, u, p, z, c, g_list, lbg, ubg, lb, ub):
        """Append the handling-quality constraints (exact quadratic factorisation of
        det(sI - A), damping margins) to the NLP lists; returns the factor unknowns."""
        model = self.model
        # Exact factorisation of det(sI - A) (hq_constraints module docstring).
        A = sc.longitudinal_A(model, x, u, p)
        coeffs = sc.char_poly(A)
        w = ca.SX.sym("w", 4)  # a1, a0 (short period), b1, b0 (phugoid)
        a1, a0, b1, b0 = w[0], w[1], w[2], w[3]
        res = sc.quadratic_factor_residual(coeffs, a1, a0, b1, b0)
        # scales of the factors from the model's own modes (mode_scales); each residual
        # (the coefficients of s^3, s^2, s, 1) by the scale of its largest term: a1,
        # a0, a0 b1, a0 b0 (for the Aerosonde 10, 100, 10, 10 as they had been fixed)
        fs = self.factor_scales = mode_scales(model)
        res_scale = [fs[0], fs[1], fs[1] * fs[2], fs[1] * fs[3]]
        g_list += [r / s for r, s in zip(res, res_scale)]
        self.g_names += ["factor_s3", "factor_s2", "factor_s1", "factor_s0"]
        lbg += [0.0] * 4
        ubg += [0.0] * 4
        g_list += [a0 - b0,
                   sc.damping_margin(a1, a0, self.stability["zeta_sp"]),
                   sc.damping_margin(b1, b0, self.stability["zeta_ph"])]
        self.g_names += ["mode_order", "short_period_damping", "phugoid_damping"]
        lbg += [0.0, 0.0, 0.0]
        ubg += [np.inf] * 3
        self.names += ["a1", "a0", "b1", "b0"]
        self.scale = np.r_[self.scale, fs]
        lb += [-np.inf, 1e-6, -np.inf, 1e-8]
        ub += [np.inf] * 4
        self.coeff_fn = ca.Function("char_poly", [z, c], [ca.vertcat(*coeffs)])
        self.A_fn = ca.Function("A", [z, c], [A])
        return w

    def branches(self) -> list[tuple[int, ...]]:
        """Sign patterns of :attr:`kinks` (one smooth NLP each); empty ones left out.

        Returns
        -------
        list of tuple of int
            ``+1``/``-1`` per entry of :attr:`kinks`.
        """
        out = []
        for signs in itertools.product((+1, -1), repeat=len(self.kinks)):
            lbx, ubx = self._branch_bounds(signs)
            if np.all(lbx <= ubx):
                out.append(signs)
        return out

    def _branch_bounds(self, signs):
        lbx, ubx = self.lbx.copy(), self.ubx.copy()
        for name, sign in zip(self.kinks, signs):
            i = self.names.index(name)
            if sign > 0:
                lbx[i] = max(lbx[i], 0.0)
            elif sign < 0:
                ubx[i] = min(ubx[i], 0.0)
        return lbx, ubx

    def solve(self, c: np.ndarray, w0: np.ndarray, lam_x0: np.ndarray | None = None,
              lam_g0: np.ndarray | None = None, signs: tuple[int, ...] = ()) -> dict:
        """One solve at a condition from a starting point.

        Parameters
        ----------
        c : ndarray
            Condition vector (``TrimProblem.conditions``).
        w0 : ndarray
            Starting point (unscaled NLP variables).
        lam_x0, lam_g0 : ndarray, optional
            Multipliers of a previous solve (warm start).
        signs : tuple of int
            ``+1``/``-1`` per entry of :attr:`kinks`: restricts those variables to one
            branch (module docstring).

        Returns
        -------
        dict
            ``w``, ``f`` (objective), ``lam_x``, ``lam_g``, ``g``, ``status`` (Ipopt's),
            ``success``, ``iterations``, ``inf_pr``, ``inf_du``, ``lbx``, ``ubx``.
        """
        lbx, ubx = self._branch_bounds(signs)
        ws0 = np.clip(np.asarray(w0, float) / self.scale, lbx, ubx)
        args = dict(x0=ws0, p=c, lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg)
        if lam_x0 is not None:
            args["lam_x0"] = lam_x0
            args["lam_g0"] = lam_g0
        sol = self.solver(**args)
        st = self.solver.stats()
        interrupts.check(st.get("return_status"))  # Ctrl-C inside Ipopt stops the sweep
        it = st.get("iterations", {})
        ws = np.array(sol["x"]).ravel()
        return {"w": ws * self.scale, "f": float(sol["f"]) * self.objective_scale,
                "lam_x": np.array(sol["lam_x"]).ravel(), "lam_g": np.array(sol["lam_g"]).ravel(),
                "g": np.array(sol["g"]).ravel(), "status": st["return_status"],
                "success": bool(st["success"]), "iterations": int(st["iter_count"]),
                "inf_pr": float(it["inf_pr"][-1]) if it.get("inf_pr") else float("nan"),
                "inf_du": float(it["inf_du"][-1]) if it.get("inf_du") else float("nan"),
                "lbx": lbx, "ubx": ubx}

    def outputs(self, w: np.ndarray, c: np.ndarray) -> dict:
        """Model outputs at NLP variables ``w`` and condition ``c``.

        Parameters
        ----------
        w : ndarray
            Unscaled NLP variables.
        c : ndarray
            Condition vector.

        Returns
        -------
        dict
            Output name -> value.
        """
        y = np.array(self.out_fn(np.asarray(w) / self.scale, c)).ravel()
        return dict(zip(self.model.outputs, y.tolist()))

    def active_bounds(self, r: dict, tol: float = 1e-7) -> list[str]:
        """Names of the bounds and inequality constraints active at a solution.

        Parameters
        ----------
        r : dict
            A result of :meth:`solve`.
        tol : float
            Relative distance to a bound that counts as on it.

        Returns
        -------
        list of str
            ``"flap:upper"``, ``"elevator=0"`` (at a branch bound), ``"phugoid_damping"``...
        """
        out = []
        ws = r["w"] / self.scale
        for i, n in enumerate(self.names):
            lo, hi = r["lbx"][i], r["ubx"][i]
            mult = r["lam_x"][i]
            kink = n in self.kinks
            if np.isfinite(lo) and (ws[i] - lo) <= tol * max(1, abs(lo)) and mult < -1e-9:
                out.append(f"{n}=0" if lo == 0 and kink else f"{n}:lower")
            elif np.isfinite(hi) and (hi - ws[i]) <= tol * max(1, abs(hi)) and mult > 1e-9:
                out.append(f"{n}=0" if hi == 0 and kink else f"{n}:upper")
        for j, n in enumerate(self.g_names):
            if np.isfinite(self.ubg[j]) or not np.isfinite(self.lbg[j]):
                continue  # equalities
            if r["g"][j] - self.lbg[j] <= 1e-7 and r["lam_g"][j] < -1e-9:
                out.append(n)
        return out


# ---------------------------------------------------------------------------------------
# Reference trims: zero flap, the Eq. 4.1 law, the dense scan
# ---------------------------------------------------------------------------------------
def law_trim(model: Model, c: np.ndarray, z0: np.ndarray | None = None,
             tol: float = 1e-10) -> tuple[np.ndarray, np.ndarray, np.ndarray, TrimProblem]:
    """Trims that follow the cruise-flap law (thesis Eq. 4.1) at conditions ``c``.

    The law ``flap = (CL - CL_ideal0)/(2 sin theta_f)`` is appended to the trim equations
    of ``TrimProblem(model, fixed=("V",))`` as one more equation (CL depends on the flap,
    so the law is a fixed point), and the square system is solved by Newton's method on
    its exact Jacobian, vectorised over the columns of ``c``.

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
    """
    lc = law_constants(model)
    if lc is None:
        raise InputError(f"model {model.name!r} has no [flap_polar] data, so the cruise-flap "
                         "law (Eq. 4.1) is not defined for it")
    tp = TrimProblem(model, fixed=("V",))
    z, cs = tp.z_sym, tp.c_sym
    x, u, p = tp.xup_fn(z, cs)
    CL = model.g(x, u, p)[model.outputs.index("CL")]
    flap = u[model.inputs.index("flap")]
    F = ca.vertcat(tp.F_sym, flap - cruise_flap_law(CL, lc[0], lc[1]))
    step_fn, res_fn = newton_functions(F, z, cs, name="law")
    if z0 is None:
        z0 = tp.guess(c)
    sol = solve_newton(step_fn, res_fn, z0, c, tol=tol, max_iter=40)
    return sol.z, sol.F, sol.iterations, tp


def _objective_values(model, problem, z, c, output):
    N = c.shape[1]
    fn = problem.xup_fn.map(N) if N > 1 else problem.xup_fn
    x, u, p = fn(z, c)
    g = model.g.map(N) if N > 1 else model.g
    y = np.array(g(x, u, p))
    return y, np.array(u)


def _within_bounds(model, problem, z, tol=1e-9):
    ok = np.ones(z.shape[1], bool)
    for i, n in enumerate(problem.unknowns):
        if n in model.bounds:
            lo, hi = model.bounds[n]
            ok &= (z[i] >= lo - tol) & (z[i] <= hi + tol)
    return ok


# ---------------------------------------------------------------------------------------
# The result
# ---------------------------------------------------------------------------------------
@dataclass
class FlapSchedule(TabularResult):
    """Optimal flap per flight condition, with its evidence and references.

    All arrays have one entry per condition (SI units, radians). ``value*`` are objective
    values (N for drag/thrust, kg/s for fuel); ``saving_*`` are reference minus optimum
    (positive = the optimum is better), ``saving_*_pct`` the same in percent of the
    reference. A table of the result protocol: one row per condition
    (:meth:`table_columns`, ``to_csv``, ``to_dataframe``); ``to_dict`` holds the
    settings and ``points``.

    Attributes
    ----------
    model, objective, output : str
        Model name, objective name and the output it minimises.
    speed, altitude, mass, gamma : ndarray
        Conditions.
    flap, alpha, elevator, thrust, throttle, CL, CD, drag, fuel_flow, value : ndarray
        The optimum.
    status : list of str
        Per point, a word of :data:`trimopt.results.STATUSES`: ``converged`` (Ipopt
        solved and the trim re-check passed), ``acceptable`` (Ipopt's
        Solved_To_Acceptable_Level), ``local optimum`` (a KKT point worse than the
        zero-flap trim), ``not converged`` (also: the trim re-check failed), ...
    solver_status : list of str
        Ipopt's own return status per point.
    details : list of str
        Per point, why the status is not ``converged`` (``''`` when it is).
    iterations : ndarray of int
        Ipopt iterations (every branch).
    inf_pr, inf_du : ndarray
        Ipopt's final primal and dual infeasibility (scaled) of the kept branch.
    residual : ndarray
        Trim residual re-evaluated from ``f`` at the optimum.
    active : list of list of str
        Active bounds/inequalities (``"flap:upper"``, ``"elevator=0"``, ``"phugoid_damping"``).
    value_zero, flap_law, value_law : ndarray
        References: objective at zero flap; flap and objective of the Eq. 4.1 law trim,
        with the flap saturated at its travel where the law asks for more (as the
        thesis's controller does); NaN where no such trim exists within the bounds.
    scan_flap, scan_value : ndarray
        Best point of the dense scan of trims over the flap angle.
    zeta_sp, wn_sp, zeta_ph, wn_ph : ndarray
        Short-period and phugoid modes of the 4-state linearisation at the optimum.
    stability : dict or None
        The damping minima that were imposed, if any.
    build_seconds, solve_seconds : float
        Time to build the NLP once and to solve all points.
    units : dict
        The model's units.
    """

    model: str
    objective: str
    output: str
    speed: np.ndarray
    altitude: np.ndarray
    mass: np.ndarray
    gamma: np.ndarray
    flap: np.ndarray
    alpha: np.ndarray
    elevator: np.ndarray
    thrust: np.ndarray
    throttle: np.ndarray
    CL: np.ndarray
    CD: np.ndarray
    drag: np.ndarray
    fuel_flow: np.ndarray
    value: np.ndarray
    status: list = field(default_factory=list)
    solver_status: list = field(default_factory=list)
    details: list = field(default_factory=list)
    iterations: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    inf_pr: np.ndarray = field(default_factory=lambda: np.zeros(0))
    inf_du: np.ndarray = field(default_factory=lambda: np.zeros(0))
    residual: np.ndarray = field(default_factory=lambda: np.zeros(0))
    active: list = field(default_factory=list)
    value_zero: np.ndarray = field(default_factory=lambda: np.zeros(0))
    flap_law: np.ndarray = field(default_factory=lambda: np.zeros(0))
    value_law: np.ndarray = field(default_factory=lambda: np.zeros(0))
    scan_flap: np.ndarray = field(default_factory=lambda: np.zeros(0))
    scan_value: np.ndarray = field(default_factory=lambda: np.zeros(0))
    zeta_sp: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wn_sp: np.ndarray = field(default_factory=lambda: np.zeros(0))
    zeta_ph: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wn_ph: np.ndarray = field(default_factory=lambda: np.zeros(0))
    stability: dict | None = None
    build_seconds: float = 0.0
    solve_seconds: float = 0.0
    units: dict = field(default_factory=dict)

    @property
    def point_ok(self) -> np.ndarray:
        """Per point, whether it converged (``status == "converged"``)."""
        return np.array([s == "converged" for s in self.status], bool)

    @property
    def message(self) -> str:  # type: ignore[override]
        """The points that did not converge and why (``''`` when all did)."""
        bad = [f"{v:g} m/s: {s}" + (f" ({d})" if d else "")
               for v, s, d in zip(self.speed, self.status, self.details) if s != "converged"]
        return "; ".join(bad)

    @property
    def saving_zero(self) -> np.ndarray:
        """Objective at zero flap minus the optimum."""
        return self.value_zero - self.value

    @property
    def saving_zero_pct(self) -> np.ndarray:
        """:attr:`saving_zero` in percent of the zero-flap objective."""
        return 100 * self.saving_zero / self.value_zero

    @property
    def saving_law(self) -> np.ndarray:
        """Objective on the Eq. 4.1 law minus the optimum."""
        return self.value_law - self.value

    @property
    def saving_law_pct(self) -> np.ndarray:
        """:attr:`saving_law` in percent of the law's objective."""
        return 100 * self.saving_law / self.value_law

    def __len__(self) -> int:
        return len(self.speed)

    def _objective_unit(self) -> str:
        return {"drag": "N", "thrust": "N", "fuel": "kg_s"}[self.objective]

    def table_columns(self) -> dict[str, np.ndarray]:
        """One column per quantity, one row per condition (degrees in ``_deg`` keys).

        Returns
        -------
        dict
            Key -> (N,) array: conditions, the optimum, the references, the modes and the
            evidence (``status``, ``solver_status``, ``iterations``, ``inf_pr``, ``inf_du``,
            ``residual``, ``active_bounds`` joined with ``;``).
        """
        vu = self._objective_unit()
        d = RAD_TO_DEG
        return {
            "speed_m_s": self.speed, "altitude_m": self.altitude, "mass_kg": self.mass,
            "gamma_deg": self.gamma * d, "flap_rad": self.flap, "flap_deg": self.flap * d,
            "alpha_deg": self.alpha * d,
            # radians shown in degrees; a normalised elevator input (JSBSim T38) as it is
            **({"elevator_deg": self.elevator * d}
               if self.units.get("elevator", "rad") == "rad" else {"elevator": self.elevator}),
            "thrust_N": self.thrust, "throttle": self.throttle, "CL": self.CL, "CD": self.CD,
            "drag_N": self.drag, "fuel_flow_kg_s": self.fuel_flow,
            f"objective_{vu}": self.value, f"objective_zero_flap_{vu}": self.value_zero,
            "saving_vs_zero_flap_pct": self.saving_zero_pct,
            "flap_law_deg": self.flap_law * d, f"objective_law_{vu}": self.value_law,
            "saving_vs_law_pct": self.saving_law_pct, "scan_flap_deg": self.scan_flap * d,
            f"scan_objective_{vu}": self.scan_value,
            "zeta_short_period": self.zeta_sp, "wn_short_period_rad_s": self.wn_sp,
            "zeta_phugoid": self.zeta_ph, "wn_phugoid_rad_s": self.wn_ph,
            "status": np.array(self.status, dtype=object),
            "solver_status": np.array(self.solver_status, dtype=object),
            "iterations": np.asarray(self.iterations, int), "inf_pr": self.inf_pr,
            "inf_du": self.inf_du, "residual": self.residual,
            "active_bounds": np.array([";".join(a) for a in self.active], dtype=object),
        }

    def points(self) -> list[dict]:
        """One JSON-ready dict per condition (the columns; ``active_bounds`` as a list).

        Returns
        -------
        list of dict
            Keys of :meth:`table_columns`; NaN as ``None``.
        """
        pts = self.records()
        for p, a, det in zip(pts, self.active, self.details):
            p["active_bounds"] = list(a)
            p["message"] = det
        return pts

    def _payload(self) -> dict:
        return {"model": self.model, "objective": self.objective, "output": self.output,
                "stability": self.stability, "build_seconds": self.build_seconds,
                "solve_seconds": self.solve_seconds, "points": self.points()}

    def interpolant(self) -> ca.Function:
        """A smooth schedule ``flap(V)`` for a controller.

        Returns
        -------
        casadi.Function
            A cubic B-spline through the converged optima (call it on floats or symbols).
        """
        ok = self.point_ok & np.isfinite(self.flap)
        if ok.sum() < 2:
            raise InputError("need at least two converged points for a schedule interpolant")
        V = self.speed[ok]
        order = np.argsort(V)
        return ca.interpolant("flap_schedule", "bspline", [V[order]], self.flap[ok][order])


# ---------------------------------------------------------------------------------------
# The sweep, in named steps
# ---------------------------------------------------------------------------------------
def flap_schedule(model: Model, speed: Sequence[float] | float, altitude: float = 0.0, *,
                  mass: float | Sequence[float] | None = None, gamma: float = 0.0,
                  objective: str = "drag", stability: dict | str | None = None,
                  flap_bounds: tuple[float, float] | None = None, scan: int = 81,
                  tol: float = 1e-10, nlp: ScheduleNLP | None = None,
                  progress: Callable[[int], object] | None = None,
                  executor: object | None = None,
                  chunk_size: int | None = None) -> FlapSchedule:
    """Optimal flap schedule over a range of conditions, one NLP built once.

    Parameters
    ----------
    model : Model
        Longitudinal aircraft model (``aerosonde-adaptive`` is the thesis configuration).
    speed : float or sequence of float
        Airspeeds in m/s (solved in this order, each warm-started from the previous).
    altitude : float
        Altitude in m (ISA); one value for all points.
    mass : float or sequence, optional
        Mass in kg per point (default the model's); broadcast against ``speed``.
    gamma : float
        Flight-path angle in rad.
    objective : {"drag", "thrust", "fuel"}
        What the flap minimises (``fuel`` = fuel flow, needs ``propulsion="engine"``); the
        names of :func:`trimopt.trim`'s ``objective``.
    stability : dict or str, optional
        Handling-quality constraints: a flight-phase category ``"A"``, ``"B"``, ``"C"``
        (MIL-F-8785C Level 1 limits) or ``{"zeta_sp": ..., "zeta_ph": ...}``.
    flap_bounds : (float, float), optional
        Flap range in rad (default the model's bounds).
    scan : int
        Number of flap angles of the dense cross-check scan (0 to skip it).
    tol : float
        Ipopt tolerance.
    nlp : ScheduleNLP, optional
        A compiled NLP to reuse (must match model, objective, stability and flap bounds).
    progress : callable, optional
        Called with 1 after each speed is solved (the command line's progress bar).
    executor : concurrent.futures.Executor, optional
        Solve chunks of ``chunk_size`` speeds on this executor's workers (a process pool:
        Ipopt is not thread-safe; a Dask client's executor); each chunk builds its NLP
        and warm-starts along its own speeds (:func:`trimopt.sweeps.chunked.schedule_chunks`).
    chunk_size : int, optional
        Speeds per chunk (default: the speeds split evenly over four chunks).

    Returns
    -------
    FlapSchedule
        One row per speed, with statuses, references and modes.

    Examples
    --------
    >>> from trimopt import load_model
    >>> s = flap_schedule(load_model("aerosonde-adaptive"), [25.0, 30.0], 200.0, mass=11.0)
    >>> s.status
    ['converged', 'converged']
    """
    if executor is not None or chunk_size is not None:
        from trimopt.sweeps.chunked import schedule_chunks

        if nlp is not None:
            raise InputError("nlp: a compiled NLP cannot be shipped to workers; leave it out")
        return schedule_chunks(flap_schedule, model, speed, altitude, executor=executor,
                               chunk_size=chunk_size, mass=mass, gamma=gamma,
                               objective=objective, stability=stability,
                               flap_bounds=flap_bounds, scan=scan, tol=tol)
    V, M, stability = _checked_conditions(model, speed, altitude, mass, gamma, stability,
                                          flap_bounds)
    if nlp is None:
        nlp = ScheduleNLP(model, objective, stability=stability, flap_bounds=flap_bounds,
                          tol=tol)
    output, tp = nlp.output, nlp.problem
    C = tp.conditions(altitude, gamma, 1.0, M, {"V": V})
    frange = flap_bounds or model.bounds["flap"]
    zero = _zero_flap_trims(model, altitude, gamma, M, V, output)
    flap_law, value_law = _law_references(model, tp, C, zero, altitude, gamma, M, V, output,
                                          frange)
    t0 = time.perf_counter()
    sweep = _solve_sweep(nlp, C, zero, progress)
    solve_seconds = time.perf_counter() - t0
    Z = sweep["W"][:nlp.nz]
    residual = _recheck(nlp, tp, Z, C, sweep, zero["value"], frange)
    scan_flap, scan_value = (_dense_scan(model, zero["problem"], zero["z"], altitude, gamma, M,
                                         V, output, frange, scan)
                             if scan else (np.full(V.size, np.nan), np.full(V.size, np.nan)))
    return _assemble(model, nlp, V, M, altitude, gamma, Z, C, sweep, residual, zero["value"],
                     flap_law, value_law, scan_flap, scan_value, stability, solve_seconds)


def _checked_conditions(model, speed, altitude, mass, gamma, stability, flap_bounds):
    """Validate the conditions; returns ``(V, M, stability dict or None)``."""
    from trimopt.steady.problem import check_number

    if isinstance(speed, (str, bytes)) or (isinstance(speed, (list, tuple)) and any(
            isinstance(v, (str, bytes, bool)) for v in speed)):
        raise InputError(f"speed = {speed!r}: give airspeeds in m/s as numbers")
    for name, v, unit in (("altitude", altitude, "m"), ("gamma", gamma, "rad")):
        check_number(name, v, unit)
    try:
        V = np.atleast_1d(np.asarray(speed, float))
    except (TypeError, ValueError):
        raise InputError(f"speed = {speed!r}: give airspeeds in m/s as numbers") from None
    if V.ndim != 1:
        raise InputError(f"speed: give a number or a 1-D list of airspeeds, not shape {V.shape}")
    if V.size == 0:
        raise InputError("speed: give at least one airspeed")
    vlo, vhi = model.bounds.get("V", (0.0, np.inf))
    bad = [v for v in V if not (np.isfinite(v) and vlo <= v <= vhi)]
    if bad:
        raise InputError(f"speed = {bad[0]:g} m/s is outside the model's range "
                         f"[{vlo:g}, {vhi:g}] m/s")
    if not (ALTITUDE_RANGE[0] <= altitude <= ALTITUDE_RANGE[1]):
        raise InputError(f"altitude = {altitude:g} m is outside [{ALTITUDE_RANGE[0]:g}, "
                         f"{ALTITUDE_RANGE[1]:g}] m")
    if not (-math.pi / 2 < gamma < math.pi / 2):
        raise InputError(f"gamma = {gamma * RAD_TO_DEG:g} deg must lie in (-90, 90) deg")
    mass = model.nominal["mass"] if mass is None else mass
    M = np.broadcast_to(np.asarray(mass, float), V.shape).copy()
    mlo, mhi = model.bounds["mass"]
    if np.any((M < mlo) | (M > mhi)):
        raise InputError(f"mass = {M[(M < mlo) | (M > mhi)][0]:g} kg is outside the model's "
                         f"range [{mlo:g}, {mhi:g}] kg (empty to gross)")
    if isinstance(stability, str):
        zs, zp = sc.level1_limits(stability)
        stability = {"zeta_sp": zs, "zeta_ph": zp, "category": stability.upper()}
    if stability is not None:
        unknown = set(stability) - {"zeta_sp", "zeta_ph", "category"}
        if unknown or not {"zeta_sp", "zeta_ph"} <= set(stability):
            raise InputError(f"stability = {stability!r}: give a category A/B/C or a dict "
                             "with keys zeta_sp and zeta_ph")
    if flap_bounds is not None:
        flo, fhi = model.bounds["flap"]
        if not (flo <= flap_bounds[0] < flap_bounds[1] <= fhi):
            raise InputError(f"flap_bounds = {flap_bounds} rad must be increasing and within "
                             f"the model's flap bounds [{flo:g}, {fhi:g}] rad")
    return V, M, stability


def _zero_flap_trims(model, altitude, gamma, M, V, output) -> dict:
    """Zero-flap trims: the reference objective and the cold start of the NLP sweep."""
    tp0 = TrimProblem(model, fixed=("V", "flap"))
    C0 = tp0.conditions(altitude, gamma, 1.0, M, {"V": V, "flap": np.zeros(V.size)})
    z0, F0, _ = solve_newton_batch(tp0, C0, tp0.guess(C0))
    ok0 = np.all(np.abs(F0) < 1e-8, axis=0) & _within_bounds(model, tp0, z0)
    y0, _ = _objective_values(model, tp0, z0, C0, output)
    value = np.where(ok0, y0[model.outputs.index(output)], np.nan)
    return {"problem": tp0, "z": z0, "ok": ok0, "value": value}


def _law_references(model, tp, C, zero, altitude, gamma, M, V, output, frange):
    """Flap and objective of the Eq. 4.1 law trims (saturated at the flap's travel)."""
    N = V.size
    flap_law, value_law = np.full(N, np.nan), np.full(N, np.nan)
    if law_constants(model) is None:
        return flap_law, value_law
    tp0, z0 = zero["problem"], zero["z"]
    zl_guess = np.vstack([z0[tp0.unknowns.index(n)] if n in tp0.unknowns else np.zeros(N)
                          for n in tp.unknowns])
    zl, Fl, _, _ = law_trim(model, C, zl_guess)
    okl = np.all(np.abs(Fl) < 1e-8, axis=0) & _within_bounds(model, tp, zl)
    yl, ul = _objective_values(model, tp, zl, C, output)
    flap_law = np.where(okl, ul[model.inputs.index("flap")], np.nan)
    value_law = np.where(okl, yl[model.outputs.index(output)], np.nan)
    # Where the law asks for more than the flap's travel, the thesis's flap controller
    # saturates at the deflection limit (Sec. 4.3.2): trim there.
    flo, fhi = frange
    fi = tp.unknowns.index("flap")
    sat = ~okl & np.all(np.abs(Fl) < 1e-8, axis=0) & ((zl[fi] > fhi) | (zl[fi] < flo))
    if sat.any():
        fs = np.clip(zl[fi, sat], flo, fhi)
        Cs = tp0.conditions(altitude, gamma, 1.0, M[sat], {"V": V[sat], "flap": fs})
        zs, Fs, _ = solve_newton_batch(tp0, Cs, z0[:, sat])
        oks = np.all(np.abs(Fs) < 1e-8, axis=0) & _within_bounds(model, tp0, zs)
        ys, _ = _objective_values(model, tp0, zs, Cs, output)
        flap_law[sat] = np.where(oks, fs, np.nan)
        value_law[sat] = np.where(oks, ys[model.outputs.index(output)], np.nan)
    return flap_law, value_law


def _cold_start(nlp, C, zero, warm, branches, i):
    """Starting point of point ``i``: its zero-flap trim, else a previous optimum."""
    tp, tp0, z0 = nlp.problem, zero["problem"], zero["z"]
    cold = np.array([z0[tp0.unknowns.index(n)][i] if n in tp0.unknowns else 0.0
                     for n in tp.unknowns])
    if not zero["ok"][i]:  # no zero-flap trim here: start from the previous optimum or a guess
        prev = next((warm[b] for b in branches if warm[b] and warm[b]["success"]), None)
        cold = prev["w"][:nlp.nz].copy() if prev else tp.guess(C[:, i:i + 1])[:, 0]
    if nlp.stability:
        A0 = np.array(nlp.A_fn(cold, C[:, i]))
        cold = np.r_[cold, sc.factor_guess(A0) if np.all(np.isfinite(A0))
                     else [10.0, 100.0, 0.1, 0.2]]
    return cold


def _solve_sweep(nlp, C, zero, progress=None) -> dict:
    """The NLP at every condition, warm-started branch by branch; keeps the best branch."""
    N = C.shape[1]
    W = np.full((len(nlp.names), N), np.nan)
    out = {k: np.full(N, np.nan) for k in ("value", "inf_pr", "inf_du")}
    raw, active, iters = [], [], np.zeros(N, int)
    branches = nlp.branches()
    warm = {b: None for b in branches}
    for i in range(N):
        cold = _cold_start(nlp, C, zero, warm, branches, i)
        best = None
        for sign in branches:
            prev = warm[sign]
            if prev is not None and prev["success"]:
                r = nlp.solve(C[:, i], prev["w"], prev["lam_x"], prev["lam_g"], sign)
            else:
                r = nlp.solve(C[:, i], cold, None, None, sign)
            if not r["success"]:  # retry from the zero-flap trim without multipliers
                r2 = nlp.solve(C[:, i], cold, None, None, sign)
                r2["iterations"] += r["iterations"]
                r = r2
            warm[sign] = r
            iters[i] += r["iterations"]
            if best is None or (r["success"] and (not best["success"] or r["f"] < best["f"])):
                best = r
        W[:, i] = best["w"]
        for k, key in (("value", "f"), ("inf_pr", "inf_pr"), ("inf_du", "inf_du")):
            out[k][i] = best[key]
        raw.append(best["status"])
        active.append(nlp.active_bounds(best))
        if progress is not None:
            progress(1)
    return {"W": W, **out, "solver_status": raw, "active": active, "iterations": iters}


def _recheck(nlp, tp, Z, C, sweep, value_zero, frange) -> np.ndarray:
    """Statuses from the trim re-check of every optimum (sets ``sweep["status"]``,
    ``sweep["details"]``); returns the residuals."""
    N = C.shape[1]
    resid = np.array((tp.residual_fn.map(N) if N > 1 else tp.residual_fn)(Z, C))
    residual = np.max(np.abs(resid), axis=0)
    zero_feasible = nlp.stability is None and frange[0] <= 0.0 <= frange[1]
    status, details = [], []
    for i, raw in enumerate(sweep["solver_status"]):
        st, det = ipopt_status(raw), "" if raw == "Solve_Succeeded" else f"Ipopt: {raw}"
        if st == "converged" and not residual[i] < 1e-8:
            st, det = "not converged", f"not trimmed (residual {residual[i]:.1e})"
        elif st == "converged" and zero_feasible and \
                sweep["value"][i] > value_zero[i] + 1e-9 * max(1.0, abs(value_zero[i])):
            # a KKT point of its branch, but the zero-flap trim (a feasible point of this
            # NLP) is better: a local optimum, never passed off as the schedule
            st, det = "local optimum", "worse than zero flap"
        status.append(st)
        details.append(det)
    sweep["status"], sweep["details"] = status, details
    return residual


def _modes_at(model, tp, Z, C, U) -> np.ndarray:
    """Short-period and phugoid (zeta, wn) of the 4-state linearisation at each optimum."""
    N = C.shape[1]
    modes = np.full((4, N), np.nan)
    xup = tp.xup_fn.map(N) if N > 1 else tp.xup_fn
    X, _, P = (np.array(v) for v in xup(Z, C))
    for i in range(N):
        A = np.array(sc.longitudinal_A(model, X[:, i], U[:, i], P[:, i] if P.size else []))
        if not np.all(np.isfinite(A)):
            continue
        md = sc.factor_modes(*sc.factor_guess(A))
        modes[:, i] = [md["short_period"]["zeta"], md["short_period"]["wn_rad_s"],
                       md["phugoid"]["zeta"], md["phugoid"]["wn_rad_s"]]
    return modes


def _assemble(model, nlp, V, M, altitude, gamma, Z, C, sweep, residual, value_zero,
              flap_law, value_law, scan_flap, scan_value, stability, solve_seconds):
    """The :class:`FlapSchedule` of a finished sweep."""
    N = V.size
    tp = nlp.problem
    Y, U = _objective_values(model, tp, Z, C, nlp.output)
    oi = model.outputs.index

    def out(name):
        return Y[oi(name)] if name in model.outputs else np.full(N, np.nan)

    modes = _modes_at(model, tp, Z, C, U)
    zi = {n: i for i, n in enumerate(tp.unknowns)}
    thrust = U[model.inputs.index("thrust")] if "thrust" in model.inputs else out("thrust")
    throttle = U[model.inputs.index("throttle")] if "throttle" in model.inputs \
        else np.full(N, np.nan)
    return FlapSchedule(
        model=model.name, objective=nlp.objective, output=nlp.output, speed=V,
        altitude=np.full(N, float(altitude)), mass=M, gamma=np.full(N, float(gamma)),
        flap=Z[zi["flap"]], alpha=Z[zi["alpha"]], elevator=Z[zi["elevator"]],
        thrust=thrust, throttle=throttle, CL=out("CL"), CD=out("CD"), drag=out("drag"),
        fuel_flow=out("fuel_flow"), value=sweep["value"], status=sweep["status"],
        solver_status=sweep["solver_status"], details=sweep["details"],
        iterations=sweep["iterations"], inf_pr=sweep["inf_pr"], inf_du=sweep["inf_du"],
        residual=residual, active=sweep["active"], value_zero=value_zero,
        flap_law=flap_law, value_law=value_law, scan_flap=scan_flap, scan_value=scan_value,
        zeta_sp=modes[0], wn_sp=modes[1], zeta_ph=modes[2], wn_ph=modes[3],
        stability=stability, build_seconds=nlp.build_seconds, solve_seconds=solve_seconds,
        units=dict(model.units))


def _dense_scan(model, tp0, z0, altitude, gamma, M, V, output, flap_range, n):
    """Best trim over ``n`` flap angles per speed (Newton, continued outward from zero).

    Returns ``(flap, value)`` of the best converged in-bounds scan point per speed.
    """
    N = V.size
    lo, hi = flap_range
    grid = np.linspace(lo, hi, n)
    best_v = np.full(N, np.inf)
    best_f = np.full(N, np.nan)
    start = int(np.argmin(np.abs(grid)))
    oi = model.outputs.index(output)
    for direction in (range(start, n), range(start, -1, -1)):
        z = z0.copy()
        for k in direction:
            C = tp0.conditions(altitude, gamma, 1.0, M, {"V": V, "flap": np.full(N, grid[k])})
            z_new, F, _ = solve_newton_batch(tp0, C, z)
            ok = np.all(np.abs(F) < 1e-8, axis=0)
            inb = ok & _within_bounds(model, tp0, z_new)
            z = np.where(ok[None, :], z_new, z)
            y, _ = _objective_values(model, tp0, z_new, C, output)
            v = np.where(inb, y[oi], np.inf)
            better = v < best_v
            best_v[better] = v[better]
            best_f[better] = grid[k]
    best_v[~np.isfinite(best_v)] = np.nan
    return best_f, best_v
