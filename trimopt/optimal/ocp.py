"""Optimal flap, elevator and throttle histories: a speed change at constant altitude.

The *problem* (:class:`SpeedChange`, :class:`OCP`) is kept apart from its
*transcriptions* (:class:`Collocation`, :class:`MultipleShooting`), which turn it into one
Ipopt NLP each (rockit's split of problem, transcription and solver).

Problem (continuous time, horizon ``T``)::

    states    X = (model states: V, alpha, q, theta, h [, omega, m_fuel]),  flap,  cost
              (the distance x enters nothing and is a quadrature, not a variable)
    controls  U = (elevator, flap_rate, throttle | thrust)     piecewise constant
    dynamics  dX/dt = (f(x, (elevator, flap, throttle), p),  flap_rate,  L(x, u))
    minimise  cost(T) + w_reg sum_k |(U_(k+1) - U_k)/U_scale|^2 / dt
    s.t.      X(0) = the mode's trim at the start speed (cost 0)
              V(T) = end speed, and trimmed at T: dV/dt = dalpha/dt = dq/dt (= domega/dt)
              = 0, q = 0, theta - alpha = 0, flap_rate = 0
              min(V0, V1) - margin <= V <= max(V0, V1) + margin at the nodes
              |h - h0| <= band;  alpha, omega bounds
              elevator, throttle|thrust, flap bounds;  |flap_rate| <= flap_rate_max
              flap = (CL - CL_ideal0)/(2 sin theta_f) at every node     (mode "law", Eq. 4.1)
              flap = 0                                                   (mode "zero")

with running cost ``L`` the fuel flow (``objective="fuel"``, engine model: ``cost(T)`` is
the fuel burned, equal to ``m_fuel(0) - m_fuel(T)``) or the drag (``objective="drag"``:
integrated drag, N s).

Transcriptions (both with the controls constant over each of ``N`` equal intervals):

- :class:`Collocation`: Radau IIA collocation of degree ``d`` (default 3) in every
  interval, one CasADi Function for the interval's defects ``map``-ped over all intervals;
- :class:`MultipleShooting`: an explicit Runge-Kutta 4 integrator with ``M`` sub-steps per
  interval (``M`` chosen so the sub-step stays below ``max_substep``, inside RK4's
  stability region for the short-period mode), also mapped.

All variables are scaled by the model's nominal values; the NLP is an MX graph of the
mapped SX interval Functions (``expand=True`` is an option: faster evaluations, but a
much slower build). A result carries the histories, Ipopt statistics, timings and
the constraint violation per named constraint group; a solve that fails says which group
is violated, by name.
"""

from __future__ import annotations

import csv
import io
import math
import time
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from trimopt.physics.thin_airfoil import cruise_flap_law
from trimopt.errors import InputError, ProblemFileError
from trimopt.model import Model

__all__ = [
    "FLAP_MODES",
    "OCP",
    "TRANSCRIPTIONS",
    "Collocation",
    "MultipleShooting",
    "OCPResult",
    "SpeedChange",
    "compare_flap_modes",
    "read_ocp_problem",
    "solve_ocp",
]

DEG = 180 / math.pi
# How the interval Functions are mapped: 2 threads (the machine has 2 cores).
_MAP_MODE, _MAP_THREADS = "thread", 2
FLAP_MODES = ("free", "zero", "law")


# ---------------------------------------------------------------------------------------
# Problem description
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SpeedChange:
    """A speed change at constant altitude (all SI, rad).

    Attributes
    ----------
    model : str
        Embedded model name or path (``aerosonde-adaptive``).
    propulsion : str
        ``"engine"`` (needed for ``objective="fuel"``) or ``"thrust"``.
    speed_start, speed_end : float
        m/s; the speed is kept between them.
    altitude : float
        m, start altitude; kept within ``altitude_band``.
    mass : float
        kg at the start.
    horizon : float
        s.
    intervals : int
        Number of control intervals N.
    objective : {"fuel", "drag"}
        Fuel burned (kg) or integrated drag (N s).
    flap : {"free", "zero", "law"}
        Flap free, held at zero, or following Eq. 4.1 at every node.
    flap_rate_max : float
        rad/s.
    altitude_band : float
        m, half-width of the altitude band.
    regularisation : float
        Weight of the control-rate penalty (relative to the scaled objective).
    transcription : {"collocation", "multiple_shooting"}
    degree : int
        Collocation degree.
    max_substep : float
        s, largest RK4 sub-step of multiple shooting.
    tol : float
        Ipopt tolerance.
    elevator_sign : {"auto", "positive", "negative", "free"}
        Branch of the elevator's sign. The drag build-ups contain ``CDde |elevator|``,
        whose kink at zero elevator stalls Ipopt when the optimum rides on it (it does for
        the free flap, see :mod:`trimopt.optimal.schedule`). On one branch every function is
        smooth. ``"auto"`` takes the sign the start and end trims share (positive for
        the Aerosonde from 25 m/s up), or ``"free"`` if they differ.
    speed_margin : float
        m/s by which the speed band is widened on both sides. At t = 0 the start trim has
        dV/dt = 0 and the throttle acts on V only through the shaft dynamics, so a band
        edge exactly at the start speed is degenerate (Ipopt reports a false local
        infeasibility); 0.05 m/s removes that and changes the fuel by < 0.1 %.
    expand : bool
        Expand the NLP's MX graph into SX (faster evaluations, much slower build).
    compiled : bool
        Compile the interval Function and the derivatives the NLP needs to C once and
        reuse them from the user cache (:mod:`trimopt.sweeps.cache`, docs/scaling.md):
        the first solve per model, grid and N pays the compilation, later ones (in any
        process) load the library; without a C compiler the Function runs as before.
    ipopt_options : tuple of (key, value)
        Extra Ipopt options, e.g. ``(("print_level", 5),)``.
    """

    model: str = "aerosonde-adaptive"
    propulsion: str = "engine"
    speed_start: float = 30.0
    speed_end: float = 33.0
    altitude: float = 200.0
    mass: float = 11.0
    horizon: float = 100.0
    intervals: int = 100
    objective: str = "fuel"
    flap: str = "free"
    flap_rate_max: float = math.radians(10.0)
    altitude_band: float = 5.0
    regularisation: float = 1e-3
    transcription: str = "collocation"
    degree: int = 3
    max_substep: float = 0.125
    tol: float = 1e-8
    elevator_sign: str = "auto"
    speed_margin: float = 0.05
    expand: bool = False
    ipopt_options: tuple = ()
    compiled: bool = False

    def validate(self) -> SpeedChange:
        """Raise :class:`InputError` naming the first field outside what is allowed."""
        def bad(name, value, allowed):
            raise InputError(f"{name} = {value!r} is not allowed: {allowed}")

        if self.objective not in ("fuel", "drag"):
            bad("objective", self.objective, "use 'fuel' or 'drag'")
        if self.objective == "fuel" and self.propulsion != "engine":
            bad("propulsion", self.propulsion, "objective 'fuel' needs propulsion 'engine'")
        if self.propulsion not in ("engine", "thrust"):
            bad("propulsion", self.propulsion, "use 'engine' or 'thrust'")
        if self.flap not in FLAP_MODES:
            bad("flap", self.flap, "use " + ", ".join(FLAP_MODES))
        if self.transcription not in TRANSCRIPTIONS:
            bad("transcription", self.transcription, "use " + ", ".join(TRANSCRIPTIONS))
        for name in ("speed_start", "speed_end", "horizon", "flap_rate_max", "altitude_band",
                     "max_substep", "tol", "mass"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                bad(name, v, "must be a positive finite number")
        if self.speed_start == self.speed_end:
            bad("speed_end", self.speed_end, "must differ from speed_start")
        if not (isinstance(self.intervals, int) and 2 <= self.intervals <= 100000):
            bad("intervals", self.intervals, "must be an integer in [2, 100000]")
        if not (isinstance(self.degree, int) and 1 <= self.degree <= 9):
            bad("degree", self.degree, "must be an integer in [1, 9]")
        if not (math.isfinite(self.speed_margin) and 0 <= self.speed_margin < 1):
            bad("speed_margin", self.speed_margin, "must lie in [0, 1) m/s")
        if self.elevator_sign not in ("auto", "positive", "negative", "free"):
            bad("elevator_sign", self.elevator_sign, "use auto, positive, negative or free")
        if not (self.regularisation >= 0 and math.isfinite(self.regularisation)):
            bad("regularisation", self.regularisation, "must be >= 0")
        return self

    def describe(self) -> str:
        return (f"{self.speed_start:g} to {self.speed_end:g} m/s at {self.altitude:g} m "
                f"(band +-{self.altitude_band:g} m) in {self.horizon:g} s, {self.mass:g} kg, "
                f"objective {self.objective}, flap rate <= {self.flap_rate_max * DEG:g} deg/s,"
                f" N = {self.intervals}, {self.transcription}")


class OCP:
    """The continuous-time problem of a :class:`SpeedChange` on a loaded model.

    Attributes
    ----------
    model : Model
    states, controls : list of str
        OCP state names (model states, ``flap``, ``cost``) and control names.
    F : casadi.Function
        ``F(X, U) -> dX/dt`` (unscaled).
    x0 : ndarray
        Initial state (the mode's trim at the start speed).
    u_trim0, u_trim1 : ndarray
        Trim controls at the start and end speeds (for the initial guess).
    """

    def __init__(self, prob: SpeedChange, model: Model | None = None):
        from trimopt.io.catalog import load_model

        self.prob = prob.validate()
        m = self.model = model or load_model(prob.model, propulsion=prob.propulsion)
        if "flap" not in m.inputs:
            raise InputError(f"model {m.name!r} has no flap input")
        self.engine = "omega" in m.states
        if prob.objective == "fuel" and not self.engine:
            raise InputError("objective 'fuel' needs the engine model (propulsion 'engine')")
        self.thrust_name = m.inputs[2]
        # NLP states: the model's without the distance x (nothing depends on it, so it is
        # a quadrature), the flap actuator and the running cost's integral (a state, so
        # the objective is linear in the variables)
        self.ix = m.states.index("x")
        self.states = [n for n in m.states if n != "x"] + ["flap", "cost"]
        self.quads = ["x"]
        self.controls = ["elevator", "flap_rate", self.thrust_name]
        nx = m.nx
        X = ca.SX.sym("X", nx + 1)
        U = ca.SX.sym("U", 3)
        ix = self.ix
        x = ca.vertcat(X[:ix], 0, X[ix:nx - 1])
        flap = X[nx - 1]
        u = ca.vertcat(U[0], flap, U[2])
        # thrust model: the mass is a constant parameter; the engine model burns fuel
        p = ca.DM([prob.mass]) if m.np else ca.DM(0, 1)
        xdot = m.f(x, u, p)
        y = m.g(x, u, p)
        L = y[m.outputs.index("fuel_flow" if prob.objective == "fuel" else "drag")]
        keep = [i for i in range(nx) if i != ix]
        self.F = ca.Function("ocp_rhs", [X, U], [ca.vertcat(xdot[keep], U[1], L)],
                             ["X", "U"], ["Xdot"])
        self.Q = ca.Function("ocp_quad", [X, U], [xdot[ix]], ["X", "U"], ["Qdot"])
        self.Y = ca.Function("ocp_outputs", [X, U], [y], ["X", "U"], ["y"])
        self.p = p
        self.cost_scale = 1e-3 if prob.objective == "fuel" else 100.0
        # terminal trim residuals: rates that vanish in steady level flight
        si = {n: i for i, n in enumerate(m.states)}
        rate_names = ["V", "alpha", "q"] + (["omega"] if self.engine else [])
        self.trim_names = [f"d{n}/dt" for n in rate_names] + ["q", "theta - alpha"]
        trim_res = [xdot[si[n]] for n in rate_names] + [x[si["q"]], x[si["theta"]]
                                                         - x[si["alpha"]]]
        if prob.flap == "free":  # otherwise the flap's own constraints fix its rate
            self.trim_names.append("flap_rate")
            trim_res.append(U[1])
        self.trim_fn = ca.Function("end_trim", [X, U], [ca.vertcat(*trim_res)])
        lc = None
        if prob.flap == "law":
            from trimopt.optimal.schedule import law_constants

            lc = law_constants(m)
            if lc is None:
                raise InputError(f"flap = 'law' needs a model with [flap_polar] data; "
                                 f"{m.name!r} has none")
            CL = y[m.outputs.index("CL")]
            self.law_fn = ca.Function("flap_law", [X, U],
                                      [flap - cruise_flap_law(CL, lc[0], lc[1])])
        else:
            self.law_fn = None
        self.scale_x = np.array([max(abs(m.nominal.get(n, 1.0)), 1e-3)
                                 for n in self.states[:-2]] + [0.1, self.cost_scale])
        self.scale_u = np.array([0.05, 0.02, m.nominal[self.thrust_name]])
        self._bounds()
        self._trims()

    # -- bounds -------------------------------------------------------------------------
    def _bounds(self):
        m, prob = self.model, self.prob
        nX = len(self.states)
        lo, hi = np.full(nX, -np.inf), np.full(nX, np.inf)
        si = {n: i for i, n in enumerate(self.states)}
        lo[si["V"]] = min(prob.speed_start, prob.speed_end) - prob.speed_margin
        hi[si["V"]] = max(prob.speed_start, prob.speed_end) + prob.speed_margin
        lo[si["h"]], hi[si["h"]] = prob.altitude - prob.altitude_band, \
            prob.altitude + prob.altitude_band
        lo[si["alpha"]], hi[si["alpha"]] = m.bounds["alpha"]
        if self.engine:
            lo[si["omega"]], hi[si["omega"]] = m.bounds["omega"]
            lo[si["m_fuel"]], hi[si["m_fuel"]] = m.bounds["m_fuel"]
        flo, fhi = m.bounds["flap"]
        lo[si["flap"]], hi[si["flap"]] = flo, fhi
        # bounds at collocation points: the speed band is imposed at the nodes only
        # (inside an interval V is a polynomial between them; bounding every point of it
        # made the band nearly degenerate next to the fixed start trim)
        self.xc_lb, self.xc_ub = lo.copy(), hi.copy()
        self.xc_lb[si["V"]], self.xc_ub[si["V"]] = -np.inf, np.inf
        if prob.flap == "zero":
            # fixed at the nodes; the flap rate then follows from the flap's dynamics
            # (bounding both would leave redundant equations)
            lo[si["flap"]] = hi[si["flap"]] = 0.0
        self.x_lb, self.x_ub = lo, hi
        r = prob.flap_rate_max
        elo, ehi = m.bounds["elevator"]
        tlo, thi = m.bounds[self.thrust_name]
        self.u_lb = np.array([elo, -r, tlo])
        self.u_ub = np.array([ehi, r, thi])
        # the names of the bounded groups, for reports of violations
        self.x_groups = {"V": "speed band", "h": "altitude band", "alpha": "alpha bounds",
                         "omega": "engine speed bounds", "m_fuel": "fuel bounds",
                         "flap": "flap bounds"}
        self.u_groups = {"elevator": "elevator bounds", "flap_rate": "flap rate limit",
                         self.thrust_name: f"{self.thrust_name} bounds"}

    # -- trims for the initial state and the initial guess ------------------------------
    def _trim_point(self, V):
        from trimopt.optimal.schedule import flap_schedule, law_trim
        from trimopt.steady.trimming import trim

        m, prob = self.model, self.prob
        if prob.flap == "zero":
            r = trim(m, V, prob.altitude, flap=0.0, mass=prob.mass)
            return r.x, r.u
        if prob.flap == "free":
            s = flap_schedule(m, [V], prob.altitude, mass=prob.mass,
                              objective="fuel" if prob.objective == "fuel" else "drag",
                              scan=0)
            if not s.ok[0]:
                raise InputError(f"no optimal trim at speed {V:g} m/s ({s.status[0]})")
            r = trim(m, V, prob.altitude, flap=float(s.flap[0]), mass=prob.mass)
            return r.x, r.u
        from trimopt.steady.trimming import TrimProblem

        tp = TrimProblem(m, fixed=("V",))
        c = tp.conditions(prob.altitude, 0.0, 1.0, prob.mass, {"V": V})
        r0 = trim(m, V, prob.altitude, flap=0.0, mass=prob.mass)
        z0 = np.array([[{**r0.states, **r0.inputs}[n]] for n in tp.unknowns])
        z, F, _, _ = law_trim(m, c, z0)
        if not np.all(np.abs(F) < 1e-8):
            raise InputError(f"the Eq. 4.1 law cannot be trimmed at speed {V:g} m/s")
        x, u, _ = (np.array(v).ravel() for v in tp.xup_fn(z[:, 0], c[:, 0]))
        return x, u

    def _trims(self):
        prob = self.prob
        x0, u0 = self._trim_point(prob.speed_start)
        x1, u1 = self._trim_point(prob.speed_end)
        fi = self.model.inputs.index("flap")
        self.x0 = np.r_[np.delete(x0, self.ix), u0[fi], 0.0]
        self.x1 = np.r_[np.delete(x1, self.ix), u1[fi], 0.0]
        self.u_trim0 = np.array([u0[0], 0.0, u0[2]])
        self.u_trim1 = np.array([u1[0], 0.0, u1[2]])
        sign = {"positive": 1, "negative": -1, "free": 0}.get(prob.elevator_sign)
        if sign is None:  # auto
            e = (u0[0], u1[0])
            sign = 1 if min(e) >= -1e-6 else (-1 if max(e) <= 1e-6 else 0)
        self.elevator_sign = sign

    def guess(self, t_nodes: np.ndarray):
        """Initial guess from the two trims: the speed ramps linearly over the horizon,
        the other states and controls blend between the start and end trims; distance,
        the fuel integrates along the ramp."""
        s = t_nodes / self.prob.horizon
        X = self.x0[:, None] * (1 - s) + self.x1[:, None] * s
        si = {n: i for i, n in enumerate(self.states)}
        X[si["h"]] = self.prob.altitude
        rates = np.array([np.array(self.F(X[:, k], self.u_trim0 * (1 - s[k]) + self.u_trim1
                                          * s[k])).ravel() for k in range(len(s))]).T
        for name in ("cost",) + (("m_fuel",) if self.engine else ()):
            i = si[name]
            X[i] = self.x0[i] + np.r_[0, np.cumsum(0.5 * (rates[i, 1:] + rates[i, :-1])
                                                   * np.diff(t_nodes))]
        U = (self.u_trim0[:, None] * (1 - s[:-1]) + self.u_trim1[:, None] * s[:-1])
        return X, U


# ---------------------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------------------
@dataclass
class OCPResult:
    """Histories and evidence of one OCP solve.

    Attributes
    ----------
    model, objective, flap_mode, transcription : str
    intervals : int
    t : ndarray (N + 1,)
        Node times, s.
    states : dict
        Name -> (N + 1,) history (model states, ``flap``, ``cost``).
    controls : dict
        Name -> (N,) piecewise-constant controls.
    outputs : dict
        Model outputs at the nodes (controls of the interval that starts there; the last
        node uses the last interval's).
    objective_value : float
        ``cost(T)``: fuel burned (kg) or integrated drag (N s), without regularisation.
    nlp_objective : float
        The scaled NLP objective (with the regularisation).
    status : str
        Ipopt's return status.
    success : bool
    iterations : int
    build_seconds, solve_seconds : float
    constraint_violation : float
        Largest violation of any constraint or bound (unscaled units of each).
    violations : dict
        Constraint group -> largest violation.
    message : str
        Summary; on failure names the violated groups.
    """

    model: str
    objective: str
    flap_mode: str
    transcription: str
    intervals: int
    t: np.ndarray
    states: dict
    controls: dict
    outputs: dict
    objective_value: float
    nlp_objective: float
    status: str
    success: bool
    iterations: int
    build_seconds: float
    solve_seconds: float
    constraint_violation: float
    violations: dict
    message: str = ""
    problem: dict = field(default_factory=dict)

    @property
    def time_per_iteration(self) -> float:
        return self.solve_seconds / max(self.iterations, 1)

    def objective_text(self) -> str:
        if self.objective == "fuel":
            return f"{self.objective_value * 1e3:.4f} g fuel"
        return f"{self.objective_value:.2f} N s"

    def summary(self) -> dict:
        """JSON-ready summary (no histories)."""
        def fin(v):
            v = float(v)
            return v if math.isfinite(v) else None

        unit = "kg" if self.objective == "fuel" else "N_s"
        return {"model": self.model, "objective": self.objective, "flap": self.flap_mode,
                "transcription": self.transcription, "intervals": self.intervals,
                f"objective_{unit}": fin(self.objective_value),
                "nlp_objective": fin(self.nlp_objective), "status": self.status,
                "success": self.success, "iterations": self.iterations,
                "build_seconds": self.build_seconds, "solve_seconds": self.solve_seconds,
                "time_per_iteration_s": self.time_per_iteration,
                "constraint_violation": fin(self.constraint_violation),
                "violations": {k: fin(v) for k, v in self.violations.items()},
                "message": self.message, "problem": self.problem}

    def to_csv(self) -> str:
        """Histories at the nodes: ``t_s``, states, controls (the last row repeats the last
        interval's controls), outputs; angles in rad and deg."""
        cols = {"t_s": self.t}
        n = len(self.t)
        for k, v in self.states.items():
            cols[k] = v
        for k, v in self.controls.items():
            cols[k] = np.r_[v, v[-1:]] if len(v) == n - 1 else v
        for k, v in self.outputs.items():
            cols[k] = v
        for k in ("alpha", "theta", "flap", "elevator", "gamma"):
            src = cols.get(k)
            if src is not None:
                cols[f"{k}_deg"] = np.asarray(src) * DEG
        buf = io.StringIO()
        wr = csv.writer(buf)
        wr.writerow(list(cols))
        for i in range(n):
            wr.writerow([f"{float(cols[c][i]):.10g}" for c in cols])
        return buf.getvalue()


# ---------------------------------------------------------------------------------------
# Transcriptions
# ---------------------------------------------------------------------------------------
class _Transcription:
    """Shared NLP assembly: variables, bounds, boundary conditions, objective, groups."""

    name = ""

    def __init__(self, ocp: OCP):
        t0 = time.perf_counter()
        self.ocp = ocp
        prob = ocp.prob
        self.N = N = prob.intervals
        self.h = prob.horizon / N
        self.t = np.linspace(0.0, prob.horizon, N + 1)
        self.nX, self.nU = len(ocp.states), len(ocp.controls)
        sx, su = ca.DM(ocp.scale_x), ca.DM(ocp.scale_u)
        self.sx, self.su = sx, su
        Xs = ca.MX.sym("X", self.nX, N + 1)  # scaled node states
        Us = ca.MX.sym("U", self.nU, N)  # scaled controls
        extra, g_dyn, dyn_names, qinc = self._dynamics(Xs, Us)
        g, lbg, ubg, groups = [], [], [], []

        def add(expr, lo, hi, group):
            n = expr.numel()
            g.append(ca.vec(expr))
            lbg.append(np.broadcast_to(lo, n).astype(float))
            ubg.append(np.broadcast_to(hi, n).astype(float))
            groups.append((group, n))

        for expr, name in zip(g_dyn, dyn_names):
            add(expr, 0.0, 0.0, name)
        # the initial state (the mode's trim) is fixed through the bounds of node 0, so
        # Ipopt removes those variables instead of carrying redundant equalities
        # terminal speed and trim (with the last interval's control)
        iV = ocp.states.index("V")
        add(Xs[iV, N] - prob.speed_end / ocp.scale_x[iV], 0.0, 0.0, "terminal speed")
        XN = Xs[:, N] * sx
        UN = Us[:, N - 1] * su
        add(ocp.trim_fn(XN, UN), 0.0, 0.0, "terminal trim")
        if ocp.law_fn is not None:
            lawmap = ocp.law_fn.map(N, _MAP_MODE, _MAP_THREADS)
            add(lawmap(Xs[:, :N] * ca.repmat(sx, 1, N), Us * ca.repmat(su, 1, N)) * 10,
                0.0, 0.0, "flap law (Eq. 4.1)")
        # objective: the running cost's quadrature (scaled), plus the control-rate
        # regularisation
        dU = Us[:, 1:] - Us[:, :-1]
        reg = prob.regularisation * ca.sumsqr(dU) / self.h / prob.horizon
        J = Xs[ocp.states.index("cost"), N] + reg
        w = ca.vertcat(ca.vec(Xs), *[ca.vec(e) for e in extra], ca.vec(Us))
        self.qinc_fn = ca.Function("quadratures", [w], [qinc])
        nlp = {"x": w, "f": J, "g": ca.vertcat(*g)}
        opts = {"expand": bool(prob.expand), "print_time": False, "error_on_fail": False,
                "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": prob.tol,
                "ipopt.constr_viol_tol": 1e-8, "ipopt.max_iter": 1000,
                "ipopt.linear_solver": "mumps", "ipopt.mu_strategy": "adaptive",
                # METIS ordering: less fill on the banded KKT of long horizons (measured
                # 10.4 -> 6.1 s at N = 300 with the engine, 2.3 -> 1.8 s with thrust)
                "ipopt.mumps_pivot_order": 5}
        opts.update({f"ipopt.{k}": v for k, v in prob.ipopt_options})
        self.solver = ca.nlpsol(f"ocp_{self.name}", "ipopt", nlp, opts)
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)
        self.groups = groups
        self.n_extra = [e.shape for e in extra]
        self.build_seconds = time.perf_counter() - t0

    # variable bounds and guess, in the order of w
    def _var_bounds(self):
        ocp = self.ocp
        xl, xu = ocp.x_lb / ocp.scale_x, ocp.x_ub / ocp.scale_x
        ul, uu = ocp.u_lb / ocp.scale_u, ocp.u_ub / ocp.scale_u
        N = self.N
        x0 = ocp.x0 / ocp.scale_x
        # collocation points: the flap of mode "zero" is left free there (the defects fix it)
        cl, cu = ocp.xc_lb / ocp.scale_x, ocp.xc_ub / ocp.scale_x
        lb = [x0, np.tile(xl, N)] + [np.tile(cl, s[1]) for s in self.n_extra] \
            + [np.tile(ul, N)]
        ub = [x0, np.tile(xu, N)] + [np.tile(cu, s[1]) for s in self.n_extra] \
            + [np.tile(uu, N)]
        lb, ub = np.concatenate(lb), np.concatenate(ub)
        # V(T) is fixed by the terminal-speed equality; bounding it too (it sits on the
        # band's edge) would make the bound and the equality multipliers non-unique
        # (LICQ fails and Ipopt's duals diverge), so the last node is left unbounded in V,
        # and so is the last collocation point, which equals it.
        iV = ocp.states.index("V")
        for k in self._end_indices(iV):
            lb[k], ub[k] = -np.inf, np.inf
        ie = self.nX * (N + 1) + sum(s[0] * s[1] for s in self.n_extra)
        if ocp.elevator_sign > 0:
            lb[ie::self.nU] = 0.0
        elif ocp.elevator_sign < 0:
            ub[ie::self.nU] = 0.0
        return lb, ub

    def _end_indices(self, i):
        """Positions in w of state ``i`` at the final node (and equal points)."""
        return [self.nX * self.N + i]

    def _guess(self):
        ocp = self.ocp
        X, U = ocp.guess(self.t)
        Xs = X / ocp.scale_x[:, None]
        Us = U / ocp.scale_u[:, None]
        extra = self._extra_guess(X, U)
        parts = [Xs.ravel(order="F")] + [(e / ocp.scale_x[:, None]).ravel(order="F")
                                         for e in extra] + [Us.ravel(order="F")]
        return np.concatenate(parts)

    def _extra_guess(self, X, U):
        return []

    def solve(self, w0: np.ndarray | None = None) -> OCPResult:
        """Solve the NLP (from the trims' guess unless ``w0`` is given)."""
        ocp, prob = self.ocp, self.ocp.prob
        lbx, ubx = self._var_bounds()
        x0 = self._guess() if w0 is None else w0
        x0 = np.clip(x0, lbx, ubx)
        t0 = time.perf_counter()
        sol = self.solver(x0=x0, lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg)
        solve_s = time.perf_counter() - t0
        st = self.solver.stats()
        w = np.array(sol["x"]).ravel()
        gval = np.array(sol["g"]).ravel()
        self.w_opt = w
        N = self.N
        Xs = w[:self.nX * (N + 1)].reshape((self.nX, N + 1), order="F") * ocp.scale_x[:, None]
        Us = w[-self.nU * N:].reshape((self.nU, N), order="F") * ocp.scale_u[:, None]
        # violations by named group (constraints, then bounds)
        viol = {}
        k = 0
        for name, n in self.groups:
            gv, lo, hi = gval[k:k + n], self.lbg[k:k + n], self.ubg[k:k + n]
            viol[name] = max(viol.get(name, 0.0),
                             float(np.max(np.maximum(lo - gv, gv - hi), initial=0.0)))
            k += n
        for i, nm in enumerate(ocp.states):
            grp = ocp.x_groups.get(nm)
            if grp:
                v = np.maximum(ocp.x_lb[i] - Xs[i], Xs[i] - ocp.x_ub[i])
                viol[grp] = max(viol.get(grp, 0.0), float(np.max(v, initial=0.0)))
        for i, nm in enumerate(ocp.controls):
            v = np.maximum(ocp.u_lb[i] - Us[i], Us[i] - ocp.u_ub[i])
            grp = ocp.u_groups[nm]
            viol[grp] = max(viol.get(grp, 0.0), float(np.max(v, initial=0.0)))
        cv = max(viol.values())
        Yf = ocp.Y.map(N + 1)
        Uext = np.c_[Us, Us[:, -1:]]
        Y = np.array(Yf(Xs, Uext))
        outputs = {n: Y[i] for i, n in enumerate(ocp.model.outputs)}
        qinc = np.array(self.qinc_fn(w))
        quad = np.c_[np.zeros((1, 1)), np.cumsum(qinc, axis=1)]
        states = {n: Xs[i] for i, n in enumerate(ocp.states)}
        states["x"] = quad[0]
        order = list(ocp.model.states) + ["flap", "cost"]
        states = {n: states[n] for n in order}
        success = bool(st["success"])
        status = st["return_status"]
        if success:
            msg = f"Ipopt: {status} in {st['iter_count']} iterations"
        else:
            worst = sorted(((v, n) for n, v in viol.items() if v > 1e-6), reverse=True)
            msg = (f"Ipopt: {status} after {st['iter_count']} iterations; violated: "
                   + (", ".join(f"{n} ({v:.2g})" for v, n in worst[:4]) if worst else
                      "no constraint group above 1e-6 (not converged in optimality)"))
        return OCPResult(
            model=ocp.model.name, objective=prob.objective, flap_mode=prob.flap,
            transcription=self.name, intervals=N, t=self.t.copy(),
            states=states,
            controls={n: Us[i] for i, n in enumerate(ocp.controls)}, outputs=outputs,
            objective_value=float(Xs[ocp.states.index("cost"), N]),
            nlp_objective=float(sol["f"]), status=status, success=success,
            iterations=int(st["iter_count"]), build_seconds=self.build_seconds,
            solve_seconds=solve_s, constraint_violation=cv, violations=viol, message=msg,
            problem={k: v for k, v in prob.__dict__.items() if not k.startswith("_")})


def _radau(d: int):
    """Radau IIA collocation points and the matrices of the interval polynomial."""
    tau = np.r_[0.0, ca.collocation_points(d, "radau")]
    C = np.zeros((d + 1, d + 1))  # C[r, j]: derivative of basis r at tau_j
    D = np.zeros(d + 1)  # basis values at tau = 1
    for r in range(d + 1):
        coef = np.poly1d([1.0])
        for s in range(d + 1):
            if s != r:
                coef *= np.poly1d([1.0, -tau[s]]) / (tau[r] - tau[s])
        D[r] = coef(1.0)
        dcoef = np.polyder(coef)
        for j in range(d + 1):
            C[r, j] = dcoef(tau[j])
    # Radau IIA weights: integrals over [0, 1] of the Lagrange basis on tau_1..tau_d
    B = np.zeros(d)
    for j in range(1, d + 1):
        coef = np.poly1d([1.0])
        for s in range(1, d + 1):
            if s != j:
                coef *= np.poly1d([1.0, -tau[s]]) / (tau[j] - tau[s])
        integ = np.polyint(coef)
        B[j - 1] = integ(1.0) - integ(0.0)
    return tau, C, D, B


class Collocation(_Transcription):
    """Radau IIA collocation of degree ``prob.degree``, one interval Function mapped."""

    name = "collocation"

    def _dynamics(self, Xs, Us):
        ocp = self.ocp
        d = ocp.prob.degree
        N, nX = self.N, self.nX
        tau, C, D, B = _radau(d)
        self.tau = tau
        sx, su = self.sx, self.su
        xk = ca.SX.sym("xk", nX)
        xc = ca.SX.sym("xc", nX, d)
        uk = ca.SX.sym("uk", self.nU)
        pts = [xk] + [xc[:, j] for j in range(d)]
        defects = []
        for j in range(1, d + 1):
            xp = sum(C[r, j] * pts[r] for r in range(d + 1))  # scaled derivative * h
            fj = ocp.F(pts[j] * sx, uk * su)
            defects.append((xp * sx - self.h * fj) / sx)
        xend = sum(D[r] * pts[r] for r in range(d + 1))
        # quadratures (distance, running cost): the collocation polynomial's exact
        # integral, i.e. the Radau weights B_j applied to the rates at the points
        qinc = self.h * sum(B[j - 1] * ocp.Q(pts[j] * sx, uk * su) for j in range(1, d + 1))
        interval = _compiled(ca.Function("radau_interval", [xk, xc, uk],
                                         [ca.horzcat(*defects), xend, qinc]), ocp.prob)
        Xc = ca.MX.sym("Xc", nX, d * N)
        fmap = interval.map(N, _MAP_MODE, _MAP_THREADS)
        defs, xends, qincs = fmap(Xs[:, :N], Xc, Us)
        return [Xc], [defs, Xs[:, 1:] - xends], ["dynamics (collocation)", "continuity"], \
            qincs

    def _end_indices(self, i):
        # the final node and the last Radau point of the last interval (tau = 1)
        d = self.ocp.prob.degree
        last = self.nX * (self.N + 1) + self.nX * (d * self.N - 1) + i
        return [self.nX * self.N + i, last]

    def _extra_guess(self, X, U):
        tau = self.tau[1:]
        cols = []
        for k in range(self.N):
            for tj in tau:
                cols.append(X[:, k] * (1 - tj) + X[:, k + 1] * tj)
        return [np.array(cols).T]


class MultipleShooting(_Transcription):
    """RK4 multiple shooting with ``M`` sub-steps per interval, one step Function mapped."""

    name = "multiple_shooting"

    def _dynamics(self, Xs, Us):
        ocp = self.ocp
        M = max(1, int(math.ceil(self.h / ocp.prob.max_substep - 1e-9)))
        self.substeps = M
        dt = self.h / M
        sx, su = self.sx, self.su
        xk = ca.SX.sym("xk", self.nX)
        uk = ca.SX.sym("uk", self.nU)
        x = xk * sx
        u = uk * su
        q = ca.DM.zeros(1)
        for _ in range(M):  # RK4 on the states and, with the same stages, the quadratures
            k1, l1 = ocp.F(x, u), ocp.Q(x, u)
            x2 = x + dt / 2 * k1
            k2, l2 = ocp.F(x2, u), ocp.Q(x2, u)
            x3 = x + dt / 2 * k2
            k3, l3 = ocp.F(x3, u), ocp.Q(x3, u)
            x4 = x + dt * k3
            k4, l4 = ocp.F(x4, u), ocp.Q(x4, u)
            x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            q = q + dt / 6 * (l1 + 2 * l2 + 2 * l3 + l4)
        step = _compiled(ca.Function("rk4_interval", [xk, uk], [x / sx, q]), ocp.prob)
        xends, qincs = step.map(self.N, _MAP_MODE, _MAP_THREADS)(Xs[:, :self.N], Us)
        return [], [Xs[:, 1:] - xends], ["continuity (RK4 shooting)"], qincs


TRANSCRIPTIONS = {"collocation": Collocation, "multiple_shooting": MultipleShooting}


def _compiled(fn: ca.Function, prob: SpeedChange) -> ca.Function:
    """The interval Function, compiled with its derivatives through the cache if asked."""
    if not prob.compiled:
        return fn
    from trimopt.sweeps.cache import compile_cached

    return compile_cached(fn, {"interval": fn.name()}, derivatives=True).function


def solve_ocp(prob: SpeedChange, model: Model | None = None) -> OCPResult:
    """Build and solve ``prob`` with its transcription; returns the result (marked, never
    raised, when Ipopt fails: see ``OCPResult.success`` and ``.message``)."""
    ocp = OCP(prob, model)
    tr = TRANSCRIPTIONS[prob.transcription](ocp)
    return tr.solve()


def compare_flap_modes(prob: SpeedChange, model: Model | None = None) -> dict:
    """Solve ``prob`` with the flap free, fixed at zero and following Eq. 4.1.

    Returns
    -------
    dict
        ``{"free": OCPResult, "zero": ..., "law": ...}``.
    """
    from trimopt.io.catalog import load_model

    prob = prob.validate()
    model = model or load_model(prob.model, propulsion=prob.propulsion)
    return {mode: solve_ocp(replace(prob, flap=mode), model) for mode in FLAP_MODES}


# ---------------------------------------------------------------------------------------
# Problem files (kind "ocp")
# ---------------------------------------------------------------------------------------
_OCP_KEYS = {
    # key: (unit or None for plain values, SpeedChange field, converter)
    "model": (None, "model"), "propulsion": (None, "propulsion"),
    "objective": (None, "objective"), "flap": (None, "flap"),
    "transcription": (None, "transcription"),
    "speed_start_m_s": ("m/s", "speed_start"), "speed_end_m_s": ("m/s", "speed_end"),
    "altitude_m": ("m", "altitude"), "mass_kg": ("kg", "mass"), "horizon_s": ("s", "horizon"),
    "intervals": (int, "intervals"), "degree": (int, "degree"),
    "flap_rate_max_deg_s": ("deg/s", "flap_rate_max"),
    "altitude_band_m": ("m", "altitude_band"), "regularisation": ("-", "regularisation"),
    "max_substep_s": ("s", "max_substep"), "tol": ("-", "tol"),
    "speed_margin_m_s": ("m/s", "speed_margin"),
}
_CHOICES = {"propulsion": ("engine", "thrust"), "objective": ("fuel", "drag"),
            "flap": FLAP_MODES + ("compare",), "transcription": ("collocation",
                                                                  "multiple_shooting")}


def read_ocp_problem(name_or_path) -> SpeedChange:
    """Read a ``kind = "ocp"`` problem file (section ``[ocp]``) into a :class:`SpeedChange`.

    ``flap = "compare"`` (the default of the embedded speed-change problem) is returned as
    ``flap = "free"``; :func:`compare_flap_modes` runs all three modes. Unknown keys, wrong
    units and values outside what is allowed raise :class:`ProblemFileError` naming them.
    """
    from trimopt.io.schema import Param, take_param, take_value
    from trimopt.io.problem_file import read_problem_section

    path, sec = read_problem_section(name_or_path, "ocp", tuple(_OCP_KEYS))
    E = dict(file=path, where="ocp", error=ProblemFileError)
    kw = {}
    for key, (unit, fld) in _OCP_KEYS.items():
        if key not in sec:
            continue
        if unit is None:
            kw[fld] = take_value(sec, key, choices=_CHOICES.get(key), **E)
        elif unit is int:
            kw[fld] = take_value(sec, key, kind=int, **E)
        else:
            v = take_param(sec, key, Param(unit), **E)
            kw[fld] = v / DEG if unit == "deg/s" else v
    compare = kw.get("flap") == "compare"
    if compare:
        kw["flap"] = "free"
    try:
        prob = SpeedChange(**kw).validate()
    except InputError as exc:
        raise ProblemFileError(f"{path}: [ocp] {exc}") from None
    object.__setattr__(prob, "_compare", compare)  # remembered for the CLI
    return prob
