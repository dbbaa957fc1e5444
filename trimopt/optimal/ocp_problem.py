"""The speed-change optimal-control problem, continuous in time, apart from any transcription.

:class:`SpeedChange` is the problem as data (what a problem file holds); :class:`OCP` is
that problem on a loaded model: states, controls, dynamics ``F(X, U)``, the running cost,
bounds, the terminal trim and the start and end trims. It knows nothing of how it is
transcribed into an NLP (:mod:`trimopt.optimal.transcription`) or of the result
(:mod:`trimopt.optimal.ocp_result`); :func:`trimopt.optimal.ocp_solver.solve_ocp` joins them
(rockit's split of problem, transcription and solver).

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

Variables are scaled by the model's nominal values (:attr:`OCP.scale_x`,
:attr:`OCP.scale_u`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from trimopt.errors import InputError
from trimopt.model import Model, problem_model
from trimopt.physics.thin_airfoil import cruise_flap_law
from trimopt.results import RAD_TO_DEG

__all__ = ["FLAP_MODES", "OCP", "OCP_TABLE_SMOOTHING", "SPEED_MARGIN_FRACTION",
           "TRANSCRIPTION_NAMES", "SpeedChange", "cost_unit"]

FLAP_MODES = ("free", "zero", "law")
"""How the flap moves: optimised, held at zero, or on the Eq. 4.1 law at every node."""
TRANSCRIPTION_NAMES = ("collocation", "multiple_shooting")
"""The transcriptions of :mod:`trimopt.optimal.transcription`, by name."""

OCP_TABLE_SMOOTHING = 0.1
"""``table_smoothing`` a JSBSim model is loaded with for the OCP (by
:func:`trimopt.io.problems.ocp.ocp_model_options`; docs/jsbsim.md, "OCP"):
the kinks of its alpha tables rounded over a tenth of their segments. The trims of the
c172x at 50 and 55 m/s lie outside those bands, so they equal the exact tables' (tested);
trim, linearize and the other analyses keep loading the exact tables."""

SPEED_MARGIN_FRACTION = 1.0 / 60.0
"""Default widening of the speed band on each side, as a fraction of the speed change."""


def cost_unit(rate: float, horizon: float, fallback: float | None = None) -> float:
    """The unit in which the OCP measures its objective: a power of ten.

    The power of ten nearest (in log) to a tenth of ``rate * horizon``, the objective of
    holding the trim over the horizon, so that the scaled objective is of order 10 for
    any aircraft (the integrated drag of the 11 kg Aerosonde over 100 s: 100 N s; of the
    1.1 t Cessna 172 over 60 s: 1e4 N s). A power of ten rather than the value itself:
    the unit also weighs the control-rate regularisation, which should not move with
    every digit of the trim (and for the Aerosonde the unit is what it always was,
    100 N s and 1e-3 kg, so its optima are unchanged).

    Parameters
    ----------
    rate : float
        Running cost at the trim (N or kg/s).
    horizon : float
        s.
    fallback : float, optional
        A typical running cost used when ``rate`` is not a positive finite number
        (:func:`trimopt.optimal.schedule_nlp.objective_scale`).

    Returns
    -------
    float
        The unit, N s or kg.
    """
    if not (math.isfinite(rate) and rate > 0):
        if fallback is None:
            raise InputError(f"running cost at the trim = {rate!r}: must be a positive "
                             "finite number to set the objective's unit")
        rate = fallback
    return 10.0 ** round(math.log10(rate * horizon / 10.0))


# ---------------------------------------------------------------------------------------
# Problem description
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SpeedChange:
    """A speed change at constant altitude (all SI, rad).

    Attributes
    ----------
    model : Model or str
        The aircraft: its :class:`~trimopt.model.Model`, or the name of one
        (``aerosonde-adaptive``, a path) that the caller loads: the analyses take Models,
        names are resolved in :mod:`trimopt.io`
        (:func:`trimopt.io.problems.ocp.problem_with_model`).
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
    speed_margin : float, optional
        m/s by which the speed band is widened on both sides; default (``None``)
        ``|speed_end - speed_start| / 60`` (:data:`SPEED_MARGIN_FRACTION`: 0.05 m/s for
        30 -> 33 m/s). At t = 0 the start trim has dV/dt = 0 and the throttle acts on V
        only through the shaft dynamics, so a band edge exactly at the start speed is
        degenerate (Ipopt reports a false local infeasibility); the margin removes that
        and changes the fuel by < 0.1 % (a fixed fraction of the speed change, so of the
        kinetic energy the manoeuvre adds, for any aircraft).
    table_smoothing : float, optional
        For a JSBSim model (piecewise-linear tables) loaded for the OCP
        (:func:`trimopt.io.problems.ocp.problem_with_model`): the
        ``table_smoothing`` it is loaded with (:func:`trimopt.load_model`); default
        (``None``) :data:`OCP_TABLE_SMOOTHING`, 0 for the exact tables. Ipopt stalls on
        the kinks of the exact tables (docs/jsbsim.md, "OCP"); the result notes the
        smoothing. Ignored for other models and for a model passed in.
    thrust_max : float, optional
        N, upper bound of the total thrust (``propulsion="thrust"``), tighter than the
        model's. Required when the model gives no finite bound (JSBSim models: the
        thrust input is unbounded): with unbounded thrust a minimum-drag speed change
        degenerates into an impulse at the end.
    expand : bool
        Expand the NLP's MX graph into SX (faster evaluations, much slower build).
    compiled : bool or None
        Compile the interval Function and the derivatives the NLP needs to C once and
        reuse them from the user cache (:mod:`trimopt.sweeps.cache`, docs/scaling.md):
        the first solve per model, grid and N pays the compilation, later ones (in any
        process) load the library. Default (``None``): compiled when a C compiler is
        found and ``TRIMOPT_NO_COMPILE`` is not set, else the CasADi virtual machine (the
        same numbers); ``False``: always the virtual machine; ``True``: as ``None``.
    ipopt_options : tuple of (key, value)
        Extra Ipopt options, e.g. ``(("print_level", 5),)``.
    """

    model: Model | str = "aerosonde-adaptive"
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
    speed_margin: float | None = None
    expand: bool = False
    ipopt_options: tuple = ()
    compiled: bool | None = None
    thrust_max: float | None = None
    table_smoothing: float | None = None

    def validate(self) -> SpeedChange:
        """Check every field; raise :class:`InputError` naming the first one not allowed.

        Returns
        -------
        SpeedChange
            ``self``, so that ``SpeedChange(...).validate()`` chains.
        """
        def bad(name, value, allowed):
            raise InputError(f"{name} = {value!r} is not allowed: {allowed}")

        if not (isinstance(self.model, Model) or (isinstance(self.model, str) and self.model)):
            bad("model", self.model, "give a Model or a model name")
        if self.objective not in ("fuel", "drag"):
            bad("objective", self.objective, "use 'fuel' or 'drag'")
        if self.objective == "fuel" and self.propulsion != "engine":
            bad("propulsion", self.propulsion, "objective 'fuel' needs propulsion 'engine'")
        if self.propulsion not in ("engine", "thrust"):
            bad("propulsion", self.propulsion, "use 'engine' or 'thrust'")
        if self.flap not in FLAP_MODES:
            bad("flap", self.flap, "use " + ", ".join(FLAP_MODES))
        if self.transcription not in TRANSCRIPTION_NAMES:
            bad("transcription", self.transcription, "use " + ", ".join(TRANSCRIPTION_NAMES))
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
        dV = abs(self.speed_end - self.speed_start)
        if self.speed_margin is not None and not (
                isinstance(self.speed_margin, (int, float))
                and math.isfinite(self.speed_margin) and 0 <= self.speed_margin < dV):
            bad("speed_margin", self.speed_margin,
                f"must lie in [0, {dV:g}) m/s (below the speed change), or be None for "
                "the default |speed_end - speed_start| / 60")
        if self.elevator_sign not in ("auto", "positive", "negative", "free"):
            bad("elevator_sign", self.elevator_sign, "use auto, positive, negative or free")
        if not (self.regularisation >= 0 and math.isfinite(self.regularisation)):
            bad("regularisation", self.regularisation, "must be >= 0")
        if self.table_smoothing is not None and not (
                isinstance(self.table_smoothing, (int, float))
                and 0.0 <= self.table_smoothing <= 0.5):
            bad("table_smoothing", self.table_smoothing,
                "must lie in [0, 0.5] (0: exact tables), or be None for the default "
                f"{OCP_TABLE_SMOOTHING:g}")
        if self.compiled not in (None, True, False):
            bad("compiled", self.compiled, "use True, False or None (compiled when a C "
                "compiler is found)")
        if self.thrust_max is not None:
            if self.propulsion != "thrust":
                bad("thrust_max", self.thrust_max, "only with propulsion 'thrust'")
            if not (isinstance(self.thrust_max, (int, float))
                    and math.isfinite(self.thrust_max) and self.thrust_max > 0):
                bad("thrust_max", self.thrust_max, "must be a positive finite number (N)")
        return self

    def describe(self) -> str:
        """One line describing the manoeuvre.

        Returns
        -------
        str
            Speeds, altitude, horizon, mass, objective, flap-rate limit, N, transcription.
        """
        return (f"{self.speed_start:g} to {self.speed_end:g} m/s at {self.altitude:g} m "
                f"(band +-{self.altitude_band:g} m) in {self.horizon:g} s, {self.mass:g} kg, "
                f"objective {self.objective}, flap rate <= "
                f"{self.flap_rate_max * RAD_TO_DEG:g} deg/s, N = {self.intervals}, "
                f"{self.transcription}")


class OCP:
    """The continuous-time problem of a :class:`SpeedChange` on a loaded model.

    Parameters
    ----------
    prob : SpeedChange
        The problem (validated here).
    model : Model, optional
        The model; default ``prob.model`` (which must then be a Model,
        :func:`trimopt.model.problem_model`).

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
        self.prob = prob.validate()
        m = self.model = problem_model(prob, model)
        self.notes = _table_notes(m)
        if "flap" not in m.inputs:
            raise InputError(f"model {m.name!r} has no flap input")
        mlo, mhi = m.bounds.get("mass", (0.0, math.inf))
        if not mlo <= prob.mass <= mhi:
            raise InputError(f"mass = {prob.mass!r} kg is not allowed for model {m.name!r}: "
                             f"must lie in [{mlo:g}, {mhi:g}] kg")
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
        # mode "zero": the model sees the constant 0, not the flap variable. The flap
        # nodes are fixed at 0 but the collocation points only through the (linear) flap
        # defects, so iterates carry flap values of +-1e-40; where a table has a
        # breakpoint at 0 (JSBSim's flap tables start there and clamp) its one-sided
        # slopes then alternate between iterations and Ipopt's dual infeasibility never
        # settles (c172x: Error_In_Step_Computation, docs/jsbsim.md)
        u = ca.vertcat(U[0], 0.0 if prob.flap == "zero" else flap, U[2])
        # thrust model: the mass is a constant parameter (the engine model burns fuel);
        # every other parameter (JSBSim's gear position ...) at the model's nominal value
        ps = [prob.mass if n == "mass" else m.nominal.get(n, 0.0) for n in m.params]
        p = ca.DM(ps) if ps else ca.DM(0, 1)
        xdot = m.f(x, u, p)
        y = m.g(x, u, p)
        L = y[m.outputs.index("fuel_flow" if prob.objective == "fuel" else "drag")]
        keep = [i for i in range(nx) if i != ix]
        self.F = ca.Function("ocp_rhs", [X, U], [ca.vertcat(xdot[keep], U[1], L)],
                             ["X", "U"], ["Xdot"])
        self.Q = ca.Function("ocp_quad", [X, U], [xdot[ix]], ["X", "U"], ["Qdot"])
        self.Y = ca.Function("ocp_outputs", [X, U], [y], ["X", "U"], ["y"])
        self.p = p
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
            from trimopt.steady.flap_law import law_constants

            lc = law_constants(m)
            if lc is None:
                raise InputError(f"flap = 'law' needs a model with [flap_polar] data; "
                                 f"{m.name!r} has none")
            CL = y[m.outputs.index("CL")]
            self.law_fn = ca.Function("flap_law", [X, U],
                                      [flap - cruise_flap_law(CL, lc[0], lc[1])])
        else:
            self.law_fn = None
        self._bounds()
        self._trims()
        self._scales()

    # -- scales -------------------------------------------------------------------------
    def _scales(self):
        """Scales of the NLP variables and the objective, from the model and the trims.

        - ``cost``: :func:`cost_unit` of the running cost (drag or fuel flow) averaged
          over the start and end trims, times the horizon;
        - states and the thrust (or throttle): the model's nominal value (the importer
          derives it from the aircraft: speed, thrust from the weight ...), or where the
          model has none the larger magnitude at the two trims;
        - angles and angular rates (alpha, theta, q, elevator, flap, flap rate): the
          nominal value (0.05 rad, 0.1 rad/s, ...) or 0.05 rad, 0.02 rad/s: angles do not
          grow with the aircraft;
        - the floor 1e-3 of the unit keeps a state nominally zero from a zero scale.

        The control-rate regularisation is measured in these units (scaled controls,
        scaled objective), so they are part of the problem's definition, not only of
        Ipopt's conditioning: for the Aerosonde they equal the former fixed values.
        """
        from trimopt.optimal.schedule_nlp import objective_scale

        m, prob = self.model, self.prob
        ic = self.states.index("cost")
        rates = [float(self.F(x, u)[ic]) for x, u in ((self.x0, self.u_trim0),
                                                        (self.x1, self.u_trim1))]
        typical = objective_scale(m, "fuel" if prob.objective == "fuel" else "drag")
        self.cost_scale = cost_unit(0.5 * sum(rates), prob.horizon, typical)
        angle = {"alpha": 0.05, "theta": 0.05, "q": 0.1, "flap": 0.1, "elevator": 0.05}

        def unit(name, trims=()):
            v = m.nominal.get(name)
            if not v:  # no nominal value: the angle's default, or the trims' magnitude
                v = angle.get(name) or max([abs(float(t)) for t in trims] + [0.0]) or 1.0
            return max(abs(float(v)), 1e-3)

        self.scale_x = np.array([unit(n, (self.x0[i], self.x1[i]))
                                 for i, n in enumerate(self.states[:-2])]
                                + [unit("flap"), self.cost_scale])
        it = self.controls.index(self.thrust_name)
        self.scale_u = np.array([unit("elevator"), 0.02,
                                 unit(self.thrust_name, (self.u_trim0[it], self.u_trim1[it]))])

    # -- bounds -------------------------------------------------------------------------
    def _bounds(self):
        m, prob = self.model, self.prob
        nX = len(self.states)
        lo, hi = np.full(nX, -np.inf), np.full(nX, np.inf)
        si = {n: i for i, n in enumerate(self.states)}
        self.speed_margin = (abs(prob.speed_end - prob.speed_start) * SPEED_MARGIN_FRACTION
                             if prob.speed_margin is None else float(prob.speed_margin))
        lo[si["V"]] = min(prob.speed_start, prob.speed_end) - self.speed_margin
        hi[si["V"]] = max(prob.speed_start, prob.speed_end) + self.speed_margin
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
            # (bounding both would leave redundant equations). The collocation points
            # are not bounded either: the defects fix them at 0, and where 0 is the
            # flap's lower bound (JSBSim aircraft) a bound there is active together with
            # the equalities that fix the point (LICQ fails; the 737 stopped at
            # Solved_To_Acceptable_Level with a flap defect of 3e-7)
            lo[si["flap"]] = hi[si["flap"]] = 0.0
            self.xc_lb[si["flap"]], self.xc_ub[si["flap"]] = -np.inf, np.inf
        self.x_lb, self.x_ub = lo, hi
        r = prob.flap_rate_max
        elo, ehi = m.bounds["elevator"]
        tlo, thi = m.bounds[self.thrust_name]
        if prob.thrust_max is not None:
            if prob.thrust_max <= tlo:
                raise InputError(f"thrust_max = {prob.thrust_max!r} N is not allowed: must "
                                 f"exceed the model's lower thrust bound {tlo:g} N")
            thi = min(thi, prob.thrust_max)
        if not math.isfinite(thi):
            raise InputError(f"thrust_max = None is not allowed for model {m.name!r}: its "
                             f"{self.thrust_name} has no finite upper bound; give the "
                             "largest total thrust in N (thrust_max, problem key "
                             "thrust_max_N)")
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
        from trimopt.optimal.schedule import ScheduleNLP, optimal_flap
        from trimopt.steady.flap_law import law_trim
        from trimopt.steady.trimming import trim

        m, prob = self.model, self.prob
        if prob.flap == "zero":
            r = trim(m, V, prob.altitude, flap=0.0, mass=prob.mass)
            return r.x, r.u
        if prob.flap == "free":
            # the optimum of flap_schedule's NLP (the same sweep, bit for bit) without the
            # references a schedule reports; one NLP for both speeds
            objective = "fuel" if prob.objective == "fuel" else "drag"
            if getattr(self, "_schedule_nlp", None) is None:
                self._schedule_nlp = ScheduleNLP(m, objective)
            flap, status = optimal_flap(m, [V], prob.altitude, mass=prob.mass,
                                        objective=objective, nlp=self._schedule_nlp)
            if status[0] != "converged":
                raise InputError(f"no optimal trim at speed {V:g} m/s ({status[0]})")
            r = trim(m, V, prob.altitude, flap=float(flap[0]), mass=prob.mass)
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

    def guess(self, t_nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Initial guess from the two trims.

        The speed ramps linearly over the horizon, the other states and controls blend
        between the start and end trims; the cost and the fuel integrate along the ramp.

        Parameters
        ----------
        t_nodes : ndarray
            Node times, s (N + 1).

        Returns
        -------
        X : ndarray
            States at the nodes, (n_states, N + 1), unscaled.
        U : ndarray
            Controls per interval, (n_controls, N), unscaled.
        """
        s = t_nodes / self.prob.horizon
        X = self.x0[:, None] * (1 - s) + self.x1[:, None] * s
        si = {n: i for i, n in enumerate(self.states)}
        X[si["h"]] = self.prob.altitude
        # the rates at every node in one mapped call (the same operations per node)
        Un = self.u_trim0[:, None] * (1 - s) + self.u_trim1[:, None] * s
        rates = np.array(self.F.map(len(s))(X, Un))
        for name in ("cost",) + (("m_fuel",) if self.engine else ()):
            i = si[name]
            X[i] = self.x0[i] + np.r_[0, np.cumsum(0.5 * (rates[i, 1:] + rates[i, :-1])
                                                   * np.diff(t_nodes))]
        U = (self.u_trim0[:, None] * (1 - s[:-1]) + self.u_trim1[:, None] * s[:-1])
        return X, U


def _table_notes(m: Model) -> list[str]:
    """What the result should say about a JSBSim model's tables (nothing for others)."""
    if m.options.get("format") != "jsbsim":
        return []
    s = float(m.options.get("table_smoothing", 0.0))
    if s > 0:
        return [f"JSBSim alpha tables smoothed (table_smoothing = {s:g}): their kinks are "
                f"rounded over {s:g} of the adjacent segments, the model equals JSBSim's "
                "away from the breakpoints (docs/jsbsim.md, OCP)"]
    return ["JSBSim tables exact (piecewise linear): Ipopt may stall on their kinks; "
            "load the model with table_smoothing (docs/jsbsim.md, OCP)"]
