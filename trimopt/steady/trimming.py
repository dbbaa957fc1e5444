"""Trim: steady wings-level flight, climbs, descents and steady symmetric pull-ups.

The trim equations are the model's own dynamics ``f(x, u, p)`` with the rates that must
vanish set to zero, plus the kinematic conditions of the manoeuvre::

    dV/dt = 0,  dalpha/dt = 0,  dq/dt = 0,  (domega/dt = 0 with the engine)
    theta - alpha - gamma = 0
    q - q_c = 0,   q_c = 0 (straight flight) or g (n - cos(gamma))/V (pull-up at load factor n)

Unknowns by default: ``alpha, q, theta, elevator`` and ``thrust``/``throttle`` (and ``omega``
with the engine); speed and flap are fixed. Any variable can be fixed instead (``fix``) or
freed (``free``). A square system is solved by Newton's method on exact CasADi Jacobians,
vectorised over any number of points (:func:`solve_newton_batch`); a system with more
unknowns than equations needs an objective and goes to Ipopt with the model's bounds.

Every answer is re-checked by evaluating ``f`` at it (``TrimResult.residual``); a point
outside a bound raises :class:`~trimopt.errors.TrimError` naming the bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import product
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from trimopt.errors import InputError, TrimError
from trimopt.model import Model

__all__ = ["TrimProblem", "TrimResult", "trim", "solve_newton_batch", "CONDITIONS"]

CONDITIONS = ("altitude", "gamma", "load_factor", "mass")
DEG = 180 / math.pi


@dataclass
class TrimResult:
    """A trimmed flight condition and its evidence.

    Attributes
    ----------
    model : str
        Model name.
    conditions : dict
        ``speed``, ``altitude``, ``gamma``, ``load_factor``, ``mass`` (SI, rad).
    states, inputs, params, outputs : dict
        Name -> value at the trim point (SI, rad).
    x, u, p : numpy.ndarray
        The same as vectors in model order (ready for ``linearize``).
    residual : float
        Largest absolute residual of the trim equations, re-evaluated from ``f``.
    residuals : dict
        Residual of each equation.
    status : str
        ``"converged"``, or why not (``"bound"``, ``"not converged"``, Ipopt's status).
    iterations : int
        Newton (or Ipopt) iterations.
    solver : str
        ``"newton"`` or ``"ipopt"``.
    free : tuple of str
        The unknowns that were solved for.
    message : str
        Human-readable summary (the reason when not converged).
    """

    model: str
    conditions: dict
    states: dict
    inputs: dict
    params: dict
    outputs: dict
    x: np.ndarray
    u: np.ndarray
    p: np.ndarray
    residual: float
    residuals: dict
    status: str
    iterations: int
    solver: str
    free: tuple
    message: str = ""
    units: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "converged"

    def to_dict(self) -> dict:
        """Flat JSON-ready dict; angles given in ``_rad`` and ``_deg``, units in the names."""
        d: dict = {"model": self.model}
        for k, v in self.conditions.items():
            d.update(_with_units(k, v, _COND_UNITS[k]))
        for k, v in {**self.states, **self.inputs, **self.params, **self.outputs}.items():
            if k == "mass":
                continue
            d.update(_with_units(k, v, self.units.get(k, "-")))
        d.update({"residual": self.residual, "status": self.status,
                  "iterations": self.iterations, "solver": self.solver,
                  "free": list(self.free), "message": self.message})
        return d


_COND_UNITS = {"speed": "m/s", "altitude": "m", "gamma": "rad", "load_factor": "-",
               "mass": "kg"}
_SUFFIX = {"m/s": "m_s", "m": "m", "rad/s": "rad_s", "N": "N", "kg": "kg", "kg/s": "kg_s",
           "Pa": "Pa", "kg/m^3": "kg_m3", "W": "W", "rpm": "rpm", "kPa": "kPa"}


def _with_units(name: str, value: float, unit: str) -> dict:
    value = float(value)
    if unit == "rad":
        return {f"{name}_rad": value, f"{name}_deg": value * DEG}
    if unit == "rad/s" and name != "omega":
        return {f"{name}_rad_s": value, f"{name}_deg_s": value * DEG}
    if unit in ("-", ""):
        return {name: value}
    return {f"{name}_{_SUFFIX.get(unit, unit)}": value}


class TrimProblem:
    """The trim equations of a model for one choice of fixed and free variables.

    Parameters
    ----------
    model : Model
        A longitudinal aircraft model (states ``V, alpha, q, theta, h, x`` ...).
    fixed : sequence of str
        Trim variables held at given values (default ``("V", "flap")``).
    pullup : bool
        Steady symmetric pull-up (``q = g (n - cos gamma)/V``) instead of straight flight.
    free_gamma : bool
        Solve for the flight-path angle (for example a glide with the thrust fixed at 0);
        the condition ``gamma`` is then ignored.

    Notes
    -----
    Trim variables are the states ``V, alpha, q, theta`` (``omega`` with the engine) and
    every input. Conditions per point are ``altitude, gamma, load_factor, mass`` and the
    values of the fixed variables, in that order (:attr:`cond_names`).
    """

    def __init__(self, model: Model, fixed: Sequence[str] = ("V", "flap"),
                 pullup: bool = False, free_gamma: bool = False):
        self.model = model
        self.pullup = bool(pullup)
        self.free_gamma = bool(free_gamma)
        engine = "omega" in model.states
        self.variables = ["V", "alpha", "q", "theta"] + (["omega"] if engine else []) \
            + list(model.inputs) + (["gamma"] if free_gamma else [])
        for name in fixed:
            if name not in self.variables:
                raise InputError(f"cannot fix {name!r}: trim variables of model "
                                 f"{model.name!r} are " + ", ".join(self.variables))
        self.fixed = list(fixed)
        # theta = alpha + gamma and q = q_c are kinematics: substituted, not solved for,
        # unless the caller fixes one of them (then they are unknowns with an equation).
        self.kinematic = "theta" not in self.fixed and "q" not in self.fixed
        self.unknowns = [v for v in self.variables if v not in self.fixed
                         and not (self.kinematic and v in ("theta", "q"))]
        self.equations = ["V_dot", "alpha_dot", "q_dot"] + (["omega_dot"] if engine else []) \
            + ([] if self.kinematic else ["gamma", "q"])
        self.cond_names = list(CONDITIONS) + [f"fixed:{n}" for n in self.fixed]
        self.g0 = model.data.sections["environment"]["g"]
        self.m_empty = model.data.sections["mass"]["mass_empty"]

        z = ca.SX.sym("z", len(self.unknowns))
        c = ca.SX.sym("c", len(self.cond_names))
        w = self._assemble(z, c)
        gamma = w["gamma"] if self.free_gamma else c[1]
        n = c[2]
        q_c = self.g0 * (n - ca.cos(gamma)) / w["V"] if self.pullup else ca.SX(0)
        if self.kinematic:
            w["theta"] = w["alpha"] + gamma
            w["q"] = q_c
        x, u, p = self._xup(w, c)
        xdot = model.f(x, u, p)
        si = {n: i for i, n in enumerate(model.states)}
        eqs = [xdot[si["V"]], xdot[si["alpha"]], xdot[si["q"]]]
        if engine:
            eqs.append(xdot[si["omega"]])
        if not self.kinematic:
            eqs += [w["theta"] - w["alpha"] - gamma, w["q"] - q_c]
        F = ca.vertcat(*eqs)
        self.n_eq = F.numel()
        self.residual_fn = ca.Function("trim_residual", [z, c], [F], ["z", "c"], ["F"])
        self.z_sym, self.c_sym, self.F_sym = z, c, F
        self.xup_fn = ca.Function("trim_xup", [z, c], list(self._xup(w, c)),
                                  ["z", "c"], ["x", "u", "p"])
        if len(self.unknowns) == self.n_eq:
            J = ca.jacobian(F, z)
            dz = -ca.solve(J, F)
            self.step_fn = ca.Function("newton_step", [z, c], [z + dz, F],
                                       ["z", "c"], ["z_next", "F"])
        else:
            self.step_fn = None

    def batch_fn(self, iterations: int = 6, jit: bool | None = None) -> ca.Function:
        """One Function doing ``iterations`` Newton steps and evaluating the answer.

        ``(z0, c) -> (z, F, x, u, p, xdot, y, norms)`` where ``norms[k]`` is the largest
        residual after ``k`` steps (to count iterations). With ``jit`` (default: when a C
        compiler is found) it is compiled once per problem and cached; tables then cost
        the compiled arithmetic only.
        """
        key = (iterations, jit)
        cache = self.__dict__.setdefault("_batch_cache", {})
        if key in cache:
            return cache[key]
        if self.step_fn is None:
            raise InputError("a batch Newton solve needs as many unknowns as equations")
        z0, c = self.z_sym, self.c_sym
        F_of = ca.Function("F", [self.z_sym, self.c_sym], [self.F_sym])
        J_of = ca.Function("J", [self.z_sym, self.c_sym],
                           [ca.jacobian(self.F_sym, self.z_sym)])
        z = z0
        norms = []
        for _ in range(iterations):
            F = F_of(z, c)
            norms.append(ca.mmax(ca.fabs(F)))
            z = z - ca.solve(J_of(z, c), F)
        F = F_of(z, c)
        norms.append(ca.mmax(ca.fabs(F)))
        x, u, p = self.xup_fn(z, c)
        m = self.model
        outs = [z, F, x, u, p, m.f(x, u, p), m.g(x, u, p), ca.vertcat(*norms)]
        names = ["z", "F", "x", "u", "p", "xdot", "y", "norms"]
        opts = {}
        if jit is None:
            jit = _compiler_available()
        if jit:
            opts = jit_options("trimopt_trim_batch")
        fn = ca.Function("trim_batch", [z0, c], outs, ["z0", "c"], names, opts)
        cache[key] = fn
        return fn

    # -- assembling model vectors from trim variables ---------------------------------
    def _assemble(self, z, c) -> dict:
        w = {}
        for i, name in enumerate(self.unknowns):
            w[name] = z[i]
        for j, name in enumerate(self.fixed):
            w[name] = c[len(CONDITIONS) + j]
        return w

    def _xup(self, w, c):
        m = self.model
        h, mass = c[0], c[3]
        xs = []
        for s in m.states:
            if s in w:
                xs.append(w[s])
            elif s == "h":
                xs.append(h)
            elif s == "x":
                xs.append(0)
            elif s == "m_fuel":
                xs.append(mass - self.m_empty)
            else:
                raise AssertionError(s)
        us = [w[i] for i in m.inputs]
        ps = [mass if pn == "mass" else m.nominal.get(pn, 0.0) for pn in m.params]
        return ca.vertcat(*xs), ca.vertcat(*us), ca.vertcat(*ps) if ps else ca.DM(0, 1)

    # -- conditions and guesses ---------------------------------------------------------
    def conditions(self, altitude, gamma, load_factor, mass, fixed: Mapping[str, float]):
        """Condition vector(s) ``c``; scalars or equal-length arrays broadcast."""
        missing = [n for n in self.fixed if n not in fixed]
        if missing:
            raise InputError(f"fixed variable {missing[0]!r} needs a value")
        cols = [altitude, gamma, load_factor, mass] + [fixed[n] for n in self.fixed]
        arrs = np.broadcast_arrays(*[np.asarray(v, float) for v in cols])
        return np.vstack([a.ravel() for a in arrs])

    def guess(self, c: np.ndarray) -> np.ndarray:
        """A starting point for each column of ``c`` from a steady lift balance."""
        m = self.model
        a = m.data.sections["aero"]
        geo = m.data.sections["geometry"]
        from trimopt.physics.atmosphere import isa

        N = c.shape[1]
        w = {n: np.zeros(N) for n in self.variables}
        for j, name in enumerate(self.fixed):
            w[name] = c[len(CONDITIONS) + j]
        V = w["V"] if "V" in self.fixed else np.full(N, m.nominal["V"])
        rho = isa(np.asarray(c[0], float))[2]
        qS = 0.5 * rho * V**2 * geo["S"]
        W = c[3] * self.g0
        CLdf = m.constants["CLdf"]
        flap = w["flap"] if "flap" in self.fixed else 0.0
        CL = W * c[2] / qS
        alpha = (CL - a["CL0"] - CLdf * flap) / a["CLa"]
        CD = a["CDmin"] + (CL - a["CLmind"]) ** 2 / (math.pi * a["osw"] * m.data.AR)
        guess = {"V": V, "alpha": alpha, "theta": alpha + c[1], "q": np.zeros(N),
                 "gamma": -CD / np.maximum(CL, 0.05),
                 "elevator": np.zeros(N), "flap": np.zeros(N) if "flap" not in self.fixed
                 else flap, "thrust": qS * CD + W * np.sin(c[1]),
                 "throttle": np.full(N, 0.6), "omega": np.full(N, 5000 * 2 * math.pi / 60)}
        if self.pullup:
            guess["q"] = self.g0 * (c[2] - np.cos(c[1])) / V
        if "omega" in self.unknowns:
            guess["omega"], guess["throttle"] = self._engine_guess(V, c[0], guess["thrust"])
        return np.vstack([guess[n] for n in self.unknowns])

    def _engine_guess(self, V, h, T_req):
        """Shaft speed giving the required thrust, then the throttle balancing the power,
        each picked on a grid for all points at once (Newton from a lift-balance guess
        alone can leave the engine tables)."""
        from trimopt.physics.atmosphere import isa
        from trimopt.physics.propulsion import piston_engine, propeller, propulsion_tables

        s = self.model.data.sections
        tab = propulsion_tables(s["propeller"], s["engine"])
        lo, hi = self.model.bounds["omega"]
        om_grid = np.linspace(lo, hi, 23)
        th_grid = np.linspace(0.0, 1.0, 21)
        Vs, om, th, rho_s, p_s, T_s = (ca.SX.sym(n) for n in ("V", "om", "th", "rho", "p", "T"))
        T_fn = ca.Function("prop", [Vs, om, rho_s], list(propeller(tab, Vs, om, rho_s)))
        P_fn = ca.Function("eng", [om, th, p_s, T_s], [piston_engine(tab, om, th, p_s, T_s)[0]])
        N = len(h)
        Tst, pst, rho, _ = isa(np.asarray(h, float))
        Vb = np.broadcast_to(np.asarray(V, float), (N,))
        # thrust on the rpm grid for every point: (N, 23)
        Vg, Og = np.meshgrid(Vb, om_grid, indexing="ij")
        Rg = np.broadcast_to(rho[:, None], Vg.shape)
        T, Pp = (np.array(v).reshape(Vg.shape, order="F") for v in
                 T_fn.map(Vg.size)(Vg.ravel(order="F"), Og.ravel(order="F"),
                                   Rg.ravel(order="F")))
        k = np.argmin(np.abs(np.nan_to_num(T, nan=np.inf) - np.asarray(T_req)[:, None]), axis=1)
        omega = om_grid[k]
        P_need = Pp[np.arange(N), k]
        Og2, Th2 = np.meshgrid(omega, th_grid, indexing="ij")
        pg = np.broadcast_to(pst[:, None], Og2.shape)
        tg = np.broadcast_to(Tst[:, None], Og2.shape)
        P = np.array(P_fn.map(Og2.size)(Og2.ravel(order="F"), Th2.ravel(order="F"),
                                        pg.ravel(order="F"), tg.ravel(order="F")))
        P = P.reshape(Og2.shape, order="F")
        j = np.argmin(np.abs(np.nan_to_num(P, nan=np.inf) - P_need[:, None]), axis=1)
        return omega, th_grid[j]



_COMPILER: list = []
_JIT_DIR: list = []


def jit_options(name: str = "trimopt_jit") -> dict:
    """CasADi Function options that JIT-compile with the system C compiler into a private
    temporary folder (removed when the process exits), never into the working directory."""
    if not _JIT_DIR:
        import atexit
        import shutil
        import tempfile

        d = tempfile.mkdtemp(prefix="trimopt-jit-")
        atexit.register(shutil.rmtree, d, ignore_errors=True)
        _JIT_DIR.append(d)
    return {"jit": True, "compiler": "shell", "jit_name": name, "jit_temp_suffix": True,
            "jit_cleanup": False,
            "jit_options": {"flags": ["-O1"], "verbose": False, "directory": _JIT_DIR[0],
                            "cleanup": False}}


def _compiler_available() -> bool:
    """Whether CasADi's JIT can compile here (a C compiler on PATH, tried once)."""
    if not _COMPILER:
        import shutil

        ok = shutil.which("gcc") is not None or shutil.which("cc") is not None
        if ok:
            try:
                xs = ca.SX.sym("x")
                f = ca.Function("jit_probe", [xs], [2 * xs], jit_options("jit_probe"))
                ok = float(f(1.5)) == 3.0
            except Exception:  # noqa: BLE001 - any failure means: do not JIT
                ok = False
        _COMPILER.append(ok)
    return _COMPILER[0]


def solve_newton_batch(problem: TrimProblem, c: np.ndarray, z0: np.ndarray,
                       *, tol: float = 1e-10, max_iter: int = 30):
    """Newton's method on many trim points at once.

    Every iteration evaluates one mapped CasADi Function (Newton step with the exact
    Jacobian) over all columns of ``c``; converged points stay put because their step is
    zero to round-off.

    Returns
    -------
    z : ndarray (n_unknowns, N)
    F : ndarray (n_eq, N)
        Residuals at ``z``.
    iterations : ndarray of int (N,)
        Iterations each point needed (``max_iter + 1`` where it did not converge).
    """
    if problem.step_fn is None:
        raise InputError(f"{len(problem.unknowns)} unknowns but {problem.n_eq} equations: "
                         "Newton needs a square system (fix more variables or give an "
                         "objective)")
    N = c.shape[1]
    step = problem.step_fn.map(N) if N > 1 else problem.step_fn
    z = np.array(z0, float)
    iters = np.full(N, max_iter + 1)
    done = np.zeros(N, bool)
    for k in range(max_iter + 1):
        z_next, F = step(z, c)
        F = np.array(F)
        ok = np.all(np.abs(F) < tol, axis=0) & np.all(np.isfinite(F), axis=0)
        newly = ok & ~done
        iters[newly] = k
        done |= ok
        if done.all():
            break
        z_next = np.array(z_next)
        z = np.where(done[None, :], z, z_next)
    F = np.array(problem.residual_fn.map(N)(z, c)) if N > 1 else \
        np.array(problem.residual_fn(z, c))
    return z, F, iters


def bound_message(name: str, value: float, lo: float, hi: float, unit: str) -> str:
    """``"elevator = -31.2 deg is outside its bound [-25, 25] deg"`` (angles in degrees)."""
    if unit == "rad":
        return (f"{name} = {value * DEG:.3f} deg is outside its bound "
                f"[{lo * DEG:g}, {hi * DEG:g}] deg")
    u_ = "" if unit in ("-", "") else f" {unit}"
    return f"{name} = {value:.4g}{u_} is outside its bound [{lo:g}, {hi:g}]{u_}"


def outside_bounds(model: Model, values: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``name -> boolean mask`` of values outside the model's bounds (relative slack 1e-9)."""
    out = {}
    for name, (lo, hi) in model.bounds.items():
        if name in values:
            v = np.asarray(values[name], float)
            t = 1e-9 * max(1.0, abs(lo), abs(hi))
            out[name] = (v < lo - t) | (v > hi + t)
    return out


def _bound_violations(problem: TrimProblem, result_values: Mapping[str, float]) -> list[str]:
    m = problem.model
    return [bound_message(name, result_values[name], *m.bounds[name], m.units.get(name, "-"))
            for name, mask in outside_bounds(m, result_values).items() if mask]


def _result(problem: TrimProblem, z, c, iters, solver="newton", status=None, message=""):
    m = problem.model
    x, u, p = (np.array(v).ravel() for v in problem.xup_fn(z, c))
    xdot = m.xdot(x, u, p)
    y = m.y(x, u, p)
    F = np.array(problem.residual_fn(z, c)).ravel()
    residuals = dict(zip(problem.equations, F.tolist()))
    residual = float(np.max(np.abs(F))) if np.all(np.isfinite(F)) else float("inf")
    # Independent re-check from f itself: the rates that must vanish.
    si = {n: i for i, n in enumerate(m.states)}
    recheck = [xdot[si[s]] for s in ("V", "alpha", "q", "omega") if s in si]
    residual = max(residual, float(np.max(np.abs(recheck))))
    gamma = float(x[si["theta"]] - x[si["alpha"]])
    cond = {"speed": float(x[si["V"]]), "altitude": float(c[0]), "gamma": gamma,
            "load_factor": float(c[2]), "mass": float(c[3])}
    res = TrimResult(model=m.name, conditions=cond, states=m.as_dict("states", x),
                     inputs=m.as_dict("inputs", u), params=m.as_dict("params", p),
                     outputs=m.as_dict("outputs", y), x=x, u=u, p=p, residual=residual,
                     residuals=residuals, status=status or "converged",
                     iterations=int(iters), solver=solver, free=tuple(problem.unknowns),
                     message=message, units=dict(m.units))
    return res


def _nan_hint(problem: TrimProblem, F) -> str:
    if np.all(np.isfinite(F)) or "omega" not in problem.unknowns:
        return ""
    return (" (the iteration left the propeller/engine tables: the condition probably "
            "needs more power than the engine gives)")


def check_point(problem: TrimProblem, res: TrimResult, tol: float) -> TrimResult:
    """Mark ``res`` with the first reason it is not a valid trim (residual, bounds)."""
    if not np.isfinite(res.residual) or res.residual > tol:
        worst = max(res.residuals, key=lambda k: abs(res.residuals[k]))
        res.status = "not converged"
        res.message = (f"Newton did not converge in {res.iterations} iterations: residual "
                       f"of equation {worst} is {res.residuals[worst]:.3g}"
                       f"{_nan_hint(problem, np.array(list(res.residuals.values())))}")
        return res
    values = {**res.states, **res.inputs, "mass": res.conditions["mass"]}
    bad = _bound_violations(problem, values)
    if bad:
        res.status = "bound"
        res.message = "; ".join(bad)
    return res


def _validate_conditions(model: Model, speed, altitude, gamma, load_factor, mass):
    from trimopt.physics.atmosphere import ALTITUDE_RANGE

    if speed is not None and not (np.isfinite(speed) and speed > 0):
        raise InputError(f"speed = {speed} m/s: the airspeed must be a positive number")
    if not (ALTITUDE_RANGE[0] <= altitude <= ALTITUDE_RANGE[1]):
        raise InputError(f"altitude = {altitude} m is outside the atmosphere model's range "
                         f"[{ALTITUDE_RANGE[0]:g}, {ALTITUDE_RANGE[1]:g}] m")
    if not (-math.pi / 2 < gamma < math.pi / 2):
        raise InputError(f"gamma = {gamma * DEG:g} deg: the flight-path angle must lie in "
                         "(-90, 90) deg")
    if load_factor is not None and not (0 < load_factor <= 10):
        raise InputError(f"load_factor = {load_factor}: allowed range is (0, 10]")
    lo, hi = model.bounds["mass"]
    if not (lo <= mass <= hi):
        raise InputError(f"mass = {mass} kg is outside the model's range [{lo:g}, {hi:g}] kg "
                         "(empty to gross)")


def trim(model: Model, speed: float | None, altitude: float = 0.0, *,
         gamma: float | None = 0.0,
         load_factor: float | None = None, flap: float | None = 0.0, mass: float | None = None,
         fix: Mapping[str, float] | None = None, objective: str | None = None,
         guess: Mapping[str, float] | None = None, tol: float = 1e-10,
         max_iter: int = 30, raise_on_failure: bool = True) -> TrimResult:
    """Trim the model at one flight condition.

    Parameters
    ----------
    model : Model
        A longitudinal aircraft model.
    speed : float or None
        Airspeed in m/s; ``None`` leaves it free (then fix another variable).
    altitude : float
        Altitude in m (ISA).
    gamma : float or None
        Flight-path angle in rad (climb positive); ``None`` solves for it (then fix
        another variable, e.g. ``fix={"thrust": 0.0}`` for a glide).
    load_factor : float, optional
        Load factor of a steady symmetric pull-up; ``None`` for straight flight.
    flap : float or None
        Flap angle in rad (trailing edge down positive); ``None`` leaves it free (needs
        ``objective``).
    mass : float, optional
        Mass in kg, default the model's ``mass_default``.
    fix : dict, optional
        Further trim variables held fixed, e.g. ``{"elevator": 0.05}`` (with ``speed=None``
        the speed is then solved for).
    objective : str, optional
        Output to minimise when there are more unknowns than equations (e.g. ``"drag"``,
        ``"fuel_flow"``); solved with Ipopt within the model's bounds.
    guess : dict, optional
        Starting values of unknowns.
    tol : float
        Largest residual accepted in any trim equation.
    raise_on_failure : bool
        Raise :class:`TrimError` (default) or return the result marked with its status.

    Returns
    -------
    TrimResult

    Raises
    ------
    TrimError
        If the point does not converge or lies outside a bound; the message names the
        equation or bound.

    Examples
    --------
    >>> from trimopt import load_model
    >>> r = trim(load_model("aerosonde"), 30.0, 200.0, mass=11.0)
    >>> round(r.states["alpha"] * 180 / 3.141592653589793, 2)  # thesis: 1.31
    1.29
    """
    mass = model.nominal["mass"] if mass is None else float(mass)
    free_gamma = gamma is None
    gamma = 0.0 if gamma is None else float(gamma)
    _validate_conditions(model, speed, altitude, gamma, load_factor, mass)
    fixed = dict(fix or {})
    if speed is not None:
        fixed["V"] = float(speed)
    if flap is not None:
        fixed["flap"] = float(flap)
    problem = TrimProblem(model, fixed=tuple(fixed), pullup=load_factor is not None,
                          free_gamma=free_gamma)
    n = 1.0 if load_factor is None else float(load_factor)
    c = problem.conditions(altitude, gamma, n, mass, fixed)
    z0 = problem.guess(c)
    for k, v in (guess or {}).items():
        if k in problem.unknowns:
            z0[problem.unknowns.index(k), 0] = v
    if len(problem.unknowns) == problem.n_eq:
        z, F, iters = solve_newton_batch(problem, c, z0, tol=tol, max_iter=max_iter)
        res = check_point(problem, _result(problem, z[:, 0], c[:, 0], iters[0]), tol)
    elif len(problem.unknowns) > problem.n_eq:
        if objective is None:
            raise InputError(f"{len(problem.unknowns)} unknowns ({', '.join(problem.unknowns)})"
                             f" but {problem.n_eq} equations: fix "
                             f"{len(problem.unknowns) - problem.n_eq} more or give an objective")
        res = _trim_ipopt(problem, c[:, 0], z0[:, 0], objective, tol)
    else:
        raise InputError(f"{len(problem.unknowns)} unknowns but {problem.n_eq} equations: "
                         "too many variables are fixed")
    if raise_on_failure and not res.ok:
        where = (f"at V = {res.conditions['speed']:g} m/s, h = {altitude:g} m, "
                 f"gamma = {gamma * DEG:g} deg, mass = {mass:g} kg")
        raise TrimError(f"cannot trim {model.name} {where}: {res.message}",
                        reason=res.message, result=res)
    return res


def _trim_ipopt(problem: TrimProblem, c, z0, objective: str, tol: float) -> TrimResult:
    """Trim with free variables and an objective: Ipopt within the model's bounds."""
    m = problem.model
    if objective not in m.outputs:
        raise InputError(f"objective {objective!r} is not an output of {m.name}; outputs are "
                         + ", ".join(m.outputs))
    z, cs = problem.z_sym, problem.c_sym
    x, u, p = problem.xup_fn(z, cs)
    J = m.g(x, u, p)[m.outputs.index(objective)]
    scale = np.array([max(abs(m.nominal.get(n, 1.0)), 1e-3) for n in problem.unknowns])
    zs = ca.SX.sym("zs", len(problem.unknowns))
    sub = lambda e: ca.substitute(e, z, zs * scale)  # noqa: E731
    nlp = {"x": zs, "p": cs, "f": sub(J), "g": sub(problem.F_sym)}
    solver = ca.nlpsol("trim_nlp", "ipopt", nlp, {
        "ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-10,
        "ipopt.constr_viol_tol": tol * 0.1, "ipopt.sb": "yes"})
    lb, ub = [], []
    for n in problem.unknowns:
        lo, hi = m.bounds.get(n, (-np.inf, np.inf))
        lb.append(lo)
        ub.append(hi)
    lb, ub = np.array(lb, float), np.array(ub, float)
    # |elevator| and |flap| make the equations non-smooth at zero, where a minimum-drag
    # optimum often lies; solve each sign branch (smooth inside) and keep the best.
    kinks = [problem.unknowns.index(k) for k in m.kinks if k in problem.unknowns]
    candidates = []
    for signs in product((1, -1), repeat=len(kinks)):
        lo, hi = lb.copy(), ub.copy()
        for i, sgn in zip(kinks, signs):
            lo[i], hi[i] = (max(lo[i], 0.0), hi[i]) if sgn > 0 else (lo[i], min(hi[i], 0.0))
        if np.any(lo > hi):
            continue  # this sign is outside the variable's bounds
        x0 = np.clip(z0, lo, hi)
        for i, sgn in zip(kinks, signs):  # start inside the branch, not on the kink
            if x0[i] == 0.0:
                x0[i] = sgn * min(1e-3, 0.5 * (hi[i] - lo[i]))
        sol = solver(x0=x0 / scale, p=c, lbx=lo / scale, ubx=hi / scale, lbg=0, ubg=0)
        candidates.append((float(sol["f"]), np.array(sol["x"]).ravel() * scale,
                           solver.stats()))
    solved = [cand for cand in candidates if cand[2].get("success", False)]
    _, zopt, stats = min(solved or candidates, key=lambda cand: cand[0])
    res = _result(problem, zopt, c, stats.get("iter_count", 0), solver="ipopt")
    if not stats.get("success", False):
        res.status = stats.get("return_status", "failed")
        res.message = f"Ipopt: {res.status}"
        return res
    return check_point(problem, res, tol)
