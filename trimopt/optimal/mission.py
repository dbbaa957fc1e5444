"""Mission optimal control: maximum range, maximum endurance, minimum fuel over hours.

Problem (:class:`Mission`). Over hours the short-period, the phugoid's pitch part and the
shaft dynamics settle in seconds; they are treated as quasi-steady (singular
perturbation): at every instant the aircraft is in moment and normal-force balance and its
engine in power balance, while speed, altitude, distance, time and the fuel burned evolve::

    differential   t, x, h, m_burn      (one of t, x, m_burn is the independent variable)
    algebraic      V, alpha, gamma, omega (engine), elevator, flap, throttle | thrust
    dt/dt = 1,  dx/dt = V cos(gamma),  dh/dt = V sin(gamma),  dm_burn/dt = fuel flow
    0 = dV/dt / g = (T cos(alpha) - D - m g sin(gamma)) / (m g)   (quasi-steady speed)
    0 = alpha_dot(q = 0) V / g      (lift + thrust normal to the path = m g cos(gamma))
    0 = Cm_cg                       (pitching moment about the CG)
    0 = omega_dot / s_omega         (engine power = propeller power; engine model)
    0 = flap - (CL - CL_ideal0)/(2 sin theta_f)    (flap mode "law", Eq. 4.1)

with the model's own ``f`` and ``g`` (:mod:`trimopt.physics.longitudinal`) evaluated at
``q = 0`` and ``theta = alpha + gamma``, so the forces, moments, engine and fuel flow are
exactly those the trim and the speed-change OCP use. The mass is the empty mass plus the
fuel left (engine model) or the start mass less the fuel burned (thrust model with a
constant specific fuel consumption, :mod:`trimopt.physics.fuel`).

Independent variable: ``sigma`` in ``[0, 1]`` maps onto a *clock* ``c = sigma C`` that is
one of the time (``C`` = the free final time), the fuel burned (``C`` = the fuel load:
maximum range or endurance for a given fuel) or the distance (``C`` = the distance:
minimum fuel). Every other differential state obeys ``dX/dsigma = C (dX/dt) / (dc/dt)``.
With the fuel or the distance as the clock the horizon is fixed and no free-time variable
is needed.

Objectives: ``max_range`` (maximise ``x(1)``), ``max_endurance`` (maximise ``t(1)``),
``min_fuel`` (minimise ``m_burn(1)`` for a distance). Altitude: constant (``gamma = 0``,
``h`` not a state) or free within ``[altitude_min, altitude_max]`` with
``|gamma| <= gamma_max``. Flap modes: ``free``, ``zero``, ``law`` (Eq. 4.1) and
``schedule`` (a fixed flap(V) table).

Transcription: Radau IIA collocation of degree ``d`` on a non-uniform mesh
(:mod:`trimopt.optimal.mesh`), states and algebraic variables at every collocation point,
one SX interval Function mapped over the intervals; every variable scaled by its expected
magnitude (the distance and time by the initial guess's), every path equation by its
Jacobian row at the initial guess. Initial guess: a trim table (speed x mass at the start
altitude, flap zero), flying at each mass the table's best speed for the objective.
Mesh refinement: error estimate per interval, split, re-solve warm-started from the
previous solution's polynomials, until the estimate meets ``mesh_tol`` and the objective
changed by less than ``objective_tol`` on the last refinement (if the first mesh already
meets ``mesh_tol``, a mesh with every interval halved is the check).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from trimopt.results import RAD_TO_DEG
from trimopt.errors import InputError
from trimopt.model import Model
from trimopt.optimal import mesh as meshmod
from trimopt.physics.fuel import FUEL_MODELS, fuel_flow_sfc
from trimopt.physics.thin_airfoil import cruise_flap_law
from trimopt.results import TabularResult, ipopt_status

__all__ = [
    "MISSION_FLAP_MODES",
    "MISSION_OBJECTIVES",
    "Mission",
    "MissionOCP",
    "MissionResult",
    "compare_mission_flap_modes",
    "solve_mission",
]

MISSION_OBJECTIVES = ("max_range", "max_endurance", "min_fuel")
MISSION_FLAP_MODES = ("free", "zero", "law", "schedule")
_CLOCKS = {"time": "t", "fuel": "m_burn", "distance": "x"}
_MAP_MODE, _MAP_THREADS = "thread", 2


# ---------------------------------------------------------------------------------------
# Problem
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Mission:
    """A mission optimal-control problem (SI units, rad).

    Attributes
    ----------
    model : str
        Embedded model name or path.
    fuel_model : {"engine", "sfc_power", "sfc_thrust"}
        AeroSim engine tables (model option ``propulsion = "engine"``) or a constant
        specific fuel consumption with thrust as the input (``propulsion = "thrust"``).
    sfc : float
        kg/J (``sfc_power``) or kg/(N s) (``sfc_thrust``).
    objective : {"max_range", "max_endurance", "min_fuel"}
    flap : {"free", "zero", "law", "schedule"}
    altitude : float
        m, start altitude (the altitude when ``altitude_min``/``altitude_max`` are None).
    altitude_min, altitude_max : float or None
        m, band of a free altitude; both None for constant altitude.
    gamma_max : float
        rad, largest flight-path angle (free altitude).
    mass : float or None
        kg, start mass (thrust model; default the model's gross mass). Ignored by the
        engine model, whose mass is the empty mass plus the fuel.
    fuel : float or None
        kg of fuel on board at the start (default: full tanks, gross less empty mass).
    reserve : float
        kg of fuel left at the end (``max_range``, ``max_endurance``).
    distance : float or None
        m, the distance of ``min_fuel``.
    independent : {"auto", "time", "fuel", "distance"}
        The clock; ``auto``: the fuel burned for ``max_range``/``max_endurance``, the
        distance for ``min_fuel``.
    elevator_sign : {"free", "positive", "negative", "best"}
        Branch of the elevator's sign. The drag build-ups contain ``CDde |elevator|``;
        when the optimum rides on that kink Ipopt stalls, while on one branch every
        function is smooth (the optimum may then sit on ``elevator = 0``). ``"best"``
        solves both branches and keeps the better of those Ipopt solved (with that
        branch's status).
    intervals : int
        Intervals of the first mesh (uniform).
    degree : int
        Collocation degree.
    mesh_tol : float
        Tolerance of the scaled error estimate per interval.
    objective_tol : float
        Largest relative change of the objective on the last refinement. When the error
        estimate meets ``mesh_tol`` but the objective has not yet been compared with a
        finer mesh, every interval is halved once more as the check.
    max_refinements : int
        Largest number of refinements.
    tol : float
        Ipopt tolerance.
    schedule_speeds, schedule_flap : tuple of float
        The fixed schedule of flap mode ``schedule`` (m/s, rad), a cubic spline in V.
    guess_speeds : tuple of float
        m/s, speed axis of the trim table of the initial guess (default: from half to
        2.5 times the model's nominal speed within its speed bounds, in steps of a
        thirtieth of the nominal speed; the Aerosonde: 15..50 m/s by 1 m/s).
    ipopt_options : tuple of (key, value)
        Extra Ipopt options.
    """

    model: str = "aerosonde-adaptive"
    fuel_model: str = "engine"
    sfc: float = 2.5e-7
    objective: str = "max_range"
    flap: str = "free"
    altitude: float = 200.0
    altitude_min: float | None = None
    altitude_max: float | None = None
    gamma_max: float = math.radians(5.0)
    mass: float | None = None
    fuel: float | None = None
    reserve: float = 0.0
    distance: float | None = None
    independent: str = "auto"
    elevator_sign: str = "free"
    intervals: int = 8
    degree: int = 3
    mesh_tol: float = 1e-6
    objective_tol: float = 1e-6
    max_refinements: int = 8
    tol: float = 1e-8
    schedule_speeds: tuple = ()
    schedule_flap: tuple = ()
    guess_speeds: tuple = ()
    ipopt_options: tuple = ()

    @property
    def propulsion(self) -> str:
        """The model option the fuel model needs (``engine`` or ``thrust``)."""
        return "engine" if self.fuel_model == "engine" else "thrust"

    @property
    def clock(self) -> str:
        """The independent variable (``time``, ``fuel`` or ``distance``)."""
        if self.independent != "auto":
            return self.independent
        return "distance" if self.objective == "min_fuel" else "fuel"

    @property
    def constant_altitude(self) -> bool:
        """Whether the altitude is held (no band given)."""
        return self.altitude_min is None and self.altitude_max is None

    def validate(self) -> Mission:
        """Raise :class:`InputError` naming the first field outside what is allowed.

        Returns
        -------
        Mission
            ``self``.
        """
        def bad(name, value, allowed):
            raise InputError(f"{name} = {value!r} is not allowed: {allowed}")

        if self.fuel_model not in FUEL_MODELS:
            bad("fuel_model", self.fuel_model, "use " + ", ".join(FUEL_MODELS))
        if self.objective not in MISSION_OBJECTIVES:
            bad("objective", self.objective, "use " + ", ".join(MISSION_OBJECTIVES))
        if self.flap not in MISSION_FLAP_MODES:
            bad("flap", self.flap, "use " + ", ".join(MISSION_FLAP_MODES))
        if self.elevator_sign not in ("free", "positive", "negative", "best"):
            bad("elevator_sign", self.elevator_sign, "use free, positive, negative or best")
        if self.independent not in ("auto",) + tuple(_CLOCKS):
            bad("independent", self.independent, "use auto, time, fuel or distance")
        if self.objective == "min_fuel":
            if self.distance is None or not (math.isfinite(self.distance)
                                             and self.distance > 0):
                bad("distance", self.distance, "min_fuel needs a positive distance in m")
            if self.clock == "fuel":
                bad("independent", self.independent, "min_fuel cannot use the fuel as clock")
        elif self.clock == "distance":
            bad("independent", self.independent,
                f"{self.objective} cannot use the distance as clock (it is not given)")
        for name in ("sfc", "gamma_max", "mesh_tol", "objective_tol", "tol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                bad(name, v, "must be a positive finite number")
        for name in ("mass", "fuel"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                bad(name, v, "must be a positive finite number (or left out)")
        if not (math.isfinite(self.reserve) and self.reserve >= 0):
            bad("reserve", self.reserve, "must be >= 0 kg")
        if (self.altitude_min is None) != (self.altitude_max is None):
            bad("altitude_min", self.altitude_min, "give both altitude_min and altitude_max")
        if not self.constant_altitude and not (self.altitude_min <= self.altitude
                                               <= self.altitude_max):
            bad("altitude", self.altitude, f"must lie in [{self.altitude_min}, "
                f"{self.altitude_max}] m")
        if not (isinstance(self.intervals, int) and 1 <= self.intervals <= 5000):
            bad("intervals", self.intervals, "must be an integer in [1, 5000]")
        if not (isinstance(self.degree, int) and 1 <= self.degree <= 9):
            bad("degree", self.degree, "must be an integer in [1, 9]")
        if not (isinstance(self.max_refinements, int) and 0 <= self.max_refinements <= 20):
            bad("max_refinements", self.max_refinements, "must be an integer in [0, 20]")
        if self.flap == "schedule":
            if len(self.schedule_speeds) < 4 or len(self.schedule_speeds) != len(
                    self.schedule_flap):
                bad("schedule_speeds", self.schedule_speeds,
                    "flap mode 'schedule' needs >= 4 speeds and one flap angle per speed")
            if np.any(np.diff(self.schedule_speeds) <= 0):
                bad("schedule_speeds", self.schedule_speeds, "must increase")
        return self

    def describe(self) -> str:
        """One line describing the mission.

        Returns
        -------
        str
            Objective, fuel, altitude, fuel model and clock.
        """
        alt = (f"at {self.altitude:g} m" if self.constant_altitude else
               f"from {self.altitude:g} m in [{self.altitude_min:g}, {self.altitude_max:g}] m")
        what = (f"{self.distance / 1000:g} km" if self.objective == "min_fuel" else
                "fuel " + ("full tanks" if self.fuel is None else f"{self.fuel:g} kg")
                + (f", reserve {self.reserve:g} kg" if self.reserve else ""))
        return (f"{self.objective} ({what}) {alt}, flap {self.flap}, fuel model "
                f"{self.fuel_model}, clock {self.clock}, degree {self.degree}")


# ---------------------------------------------------------------------------------------
# Result
# ---------------------------------------------------------------------------------------
@dataclass
class MissionResult(TabularResult):
    """The optimal mission and its evidence (a table of histories at the mesh breakpoints:
    ``to_csv``, ``to_dataframe``, ``to_xarray``; ``to_dict`` the summary without them).

    Attributes
    ----------
    objective, flap_mode, fuel_model, clock : str
    range_m, endurance_s, fuel_kg : float
        Distance flown, time aloft, fuel burned.
    sigma : ndarray
        Breakpoints of the final mesh (``[0, 1]``).
    histories : dict
        Name -> values at the breakpoints (``t, x, h, V, m_burn, mass`` and the algebraic
        variables and outputs, controls of the interval that starts there, last node of
        the last interval).
    status : str
        A word of :data:`trimopt.results.STATUSES`: ``converged`` only when Ipopt solved the
        last mesh to its tolerance, the error estimate meets ``mesh_tol`` *and* the
        objective changed by at most ``objective_tol`` on the last refinement.
    ipopt_status : str
    iterations : int
        Ipopt iterations of all solves.
    refinements : list of dict
        Per mesh: ``intervals``, ``objective``, ``max_error``, ``iterations``,
        ``status``, ``solve_s``.
    build_seconds, solve_seconds : float
        Totals over all meshes.
    max_error : float
        Error estimate of the final mesh.
    message : str
    problem : dict
    """

    objective: str
    flap_mode: str
    fuel_model: str
    clock: str
    range_m: float
    endurance_s: float
    fuel_kg: float
    sigma: np.ndarray
    histories: dict
    ipopt_status: str
    iterations: int
    refinements: list
    build_seconds: float
    solve_seconds: float
    max_error: float
    status: str = "failed"
    message: str = ""
    problem: dict = field(default_factory=dict)
    # solution at the collocation points, for warm starts and interpolation
    colloc: dict = field(default_factory=dict, repr=False)

    @property
    def intervals(self) -> int:
        """Intervals of the final mesh."""
        return len(self.sigma) - 1

    @property
    def objective_value(self) -> float:
        """The objective in its natural unit (m, s or kg)."""
        return {"max_range": self.range_m, "max_endurance": self.endurance_s,
                "min_fuel": self.fuel_kg}[self.objective]

    def _payload(self) -> dict:
        last = self.refinements[-1] if self.refinements else {}
        prev = self.refinements[-2] if len(self.refinements) > 1 else None
        change = (abs(last["objective"] - prev["objective"]) / abs(last["objective"])
                  if prev else None)
        return {"objective": self.objective, "flap": self.flap_mode,
                "fuel_model": self.fuel_model, "clock": self.clock,
                "range_km": self.range_m / 1000, "endurance_h": self.endurance_s / 3600,
                "fuel_kg": self.fuel_kg, "status": self.status,
                "ipopt_status": self.ipopt_status, "iterations": self.iterations,
                "intervals": self.intervals, "degree": self.problem.get("degree"),
                "max_error": self.max_error, "mesh_tol": self.problem.get("mesh_tol"),
                "last_refinement_relative_change": change,
                "refinements": self.refinements, "build_s": self.build_seconds,
                "solve_s": self.solve_seconds, "problem": self.problem}

    def table_columns(self) -> dict[str, np.ndarray]:
        """Histories at the mesh breakpoints, units in the keys.

        Returns
        -------
        dict
            ``sigma``, ``t_s``, ``t_h``, ``x_m``, ``x_km``, ``h_m``, ``V_m_s``, ``mass_kg``,
            ``m_burn_kg``, angles in rad and deg, the rest of the outputs.
        """
        H = self.histories
        cols = {"sigma": self.sigma, "t_s": H["t"], "t_h": H["t"] / 3600, "x_m": H["x"],
                "x_km": H["x"] / 1000, "h_m": H["h"], "V_m_s": H["V"], "mass_kg": H["mass"],
                "m_burn_kg": H["m_burn"]}
        for k in ("alpha", "gamma", "elevator", "flap"):
            cols[f"{k}_rad"], cols[f"{k}_deg"] = H[k], H[k] * RAD_TO_DEG
        for k, unit in (("omega", "rad_s"), ("throttle", ""), ("thrust", "N"),
                        ("drag", "N"), ("fuel_flow", "kg_s"), ("CL", ""), ("CD", ""),
                        ("L_D", "")):
            if k in H:
                cols[f"{k}_{unit}" if unit else k] = H[k]
        if "fuel_flow" in H:
            cols["fuel_flow_g_h"] = H["fuel_flow"] * 3.6e6
        return cols


# ---------------------------------------------------------------------------------------
# The quasi-steady DAE and its NLP
# ---------------------------------------------------------------------------------------
class MissionOCP:
    """A :class:`Mission` on a loaded model: the DAE, scaling, guess and NLP builder.

    Parameters
    ----------
    prob : Mission
        The problem.
    model : Model, optional
        A model built with the propulsion option ``prob.propulsion`` (loaded if omitted).
    """

    def __init__(self, prob: Mission, model: Model | None = None):
        from trimopt.io.catalog import load_model

        self.prob = prob = prob.validate()
        if model is None:
            from trimopt.optimal.ocp_problem import ocp_model_options

            # an imported aircraft's piecewise-linear tables stall Ipopt at their kinks:
            # loaded as the speed-change OCP loads it (docs/jsbsim.md, OCP)
            model = load_model(prob.model, **ocp_model_options(prob.model, prob.propulsion))
        m = self.model = model
        self.engine = "omega" in m.states
        if self.engine != (prob.fuel_model == "engine"):
            raise InputError(f"fuel_model {prob.fuel_model!r} needs a model with propulsion "
                             f"{prob.propulsion!r}; {m.name!r} has "
                             f"{'engine' if self.engine else 'thrust'}")
        if "flap" not in m.inputs:
            raise InputError(f"model {m.name!r} has no flap input")
        msec = m.data.sections["mass"]
        self.g0 = m.data.sections["environment"]["g"]
        self.mass_empty = msec["mass_empty"]
        if self.engine:
            cap = m.data.fuel_capacity
            fuel = cap if prob.fuel is None else prob.fuel
            if fuel > cap + 1e-12:
                raise InputError(f"fuel = {fuel:g} kg is not allowed: the tanks hold "
                                 f"{cap:g} kg")
            self.fuel0 = fuel
            self.mass0 = self.mass_empty + fuel
        else:
            # default: the file's gross mass (AeroSim: empty + full tanks) or, for an
            # imported aircraft, its default mass with the fuel its tanks hold by default
            gross = msec.get("mass_gross", float(m.nominal["mass"]))
            self.mass0 = gross if prob.mass is None else prob.mass
            contents = getattr(m.data, "fuel_contents", None)
            self.fuel0 = (prob.fuel if prob.fuel is not None else contents
                          if contents is not None else self.mass0 - self.mass_empty)
            if self.mass0 - self.fuel0 < self.mass_empty - 1e-12:
                raise InputError(f"fuel = {self.fuel0:g} kg is not allowed: more than the "
                                 f"mass {self.mass0:g} kg less the empty mass")
        self.burn = self.fuel0 - prob.reserve  # fuel load (max range / endurance)
        if prob.objective != "min_fuel" and self.burn <= 0:
            raise InputError(f"reserve = {prob.reserve:g} kg is not allowed: it must be "
                             f"below the fuel on board ({self.fuel0:g} kg)")
        self.thrust_name = m.inputs[2]
        clock = _CLOCKS[prob.clock]
        self.clock = clock
        full = ["t", "x"] + ([] if prob.constant_altitude else ["h"]) + ["m_burn"]
        self.states = [s for s in full if s != clock]
        self.alg = (["V", "alpha"] + ([] if prob.constant_altitude else ["gamma"])
                    + (["omega"] if self.engine else []) + ["elevator"]
                    + (["flap"] if prob.flap in ("free", "law") else [])
                    + [self.thrust_name])
        self._functions()

    # -- the DAE ------------------------------------------------------------------------
    def _functions(self):
        m, prob = self.model, self.prob
        nX, nZ = len(self.states), len(self.alg)
        X = ca.SX.sym("X", nX)
        Z = ca.SX.sym("Z", nZ)
        cval = ca.SX.sym("c")
        v = {n: X[i] for i, n in enumerate(self.states)}
        v.update({n: Z[i] for i, n in enumerate(self.alg)})
        v[self.clock] = cval
        if prob.constant_altitude:
            v["h"], v["gamma"] = ca.SX(prob.altitude), ca.SX(0.0)
        if prob.flap == "zero":
            v["flap"] = ca.SX(0.0)
        elif prob.flap == "schedule":
            from trimopt.physics.interpolation import Spline1D

            sp = Spline1D(np.asarray(prob.schedule_speeds, float),
                          np.asarray(prob.schedule_flap, float))
            Vc = ca.fmin(ca.fmax(v["V"], prob.schedule_speeds[0]), prob.schedule_speeds[-1])
            v["flap"] = sp(Vc)
        V, alpha, gamma, h = v["V"], v["alpha"], v["gamma"], v["h"]
        if self.engine:
            xm = ca.vertcat(V, alpha, 0, alpha + gamma, h, 0, v["omega"],
                            self.fuel0 - v["m_burn"])
            p = ca.SX(0, 1)
        else:
            xm = ca.vertcat(V, alpha, 0, alpha + gamma, h, 0)
            p = self.mass0 - v["m_burn"]
        u = ca.vertcat(v["elevator"], v["flap"], v[self.thrust_name])
        xdot = m.f(xm, u, p)
        y = m.g(xm, u, p)
        yo = {n: y[i] for i, n in enumerate(m.outputs)}
        if self.engine:
            ff = yo["fuel_flow"]
        else:
            ff = fuel_flow_sfc(prob.fuel_model, prob.sfc, yo["thrust"], V)
        si = {n: i for i, n in enumerate(m.states)}
        rates = {"t": ca.SX(1.0), "x": V * ca.cos(gamma), "h": V * ca.sin(gamma),
                 "m_burn": ff}
        dXds = ca.vertcat(*[rates[s] / rates[self.clock] for s in self.states])
        path = [xdot[si["V"]] / self.g0, xdot[si["alpha"]] * V / self.g0, yo["Cm_cg"]]
        self.path_names = ["force balance along the path", "normal force balance",
                           "pitching moment balance"]
        if self.engine:
            path.append(xdot[si["omega"]])
            self.path_names.append("shaft power balance")
        if prob.flap == "law":
            from trimopt.optimal.schedule import law_constants

            lc = law_constants(m)
            if lc is None:
                raise InputError(f"flap = 'law' needs a model with [flap_polar] data; "
                                 f"{m.name!r} has none")
            path.append(v["flap"] - cruise_flap_law(yo["CL"], lc[0], lc[1]))
            self.path_names.append("flap law (Eq. 4.1)")
        self.nP = len(path)
        self.F = ca.Function("mission_rhs", [X, Z, cval], [dXds, ca.vertcat(*path)],
                             ["X", "Z", "c"], ["dXds", "path"])
        outs = {"mass": (self.mass_empty + xm[7]) if self.engine else p, "fuel_flow": ff,
                "flap": v["flap"], "gamma": gamma, "h": h}
        for k in ("CL", "CD", "L_D", "drag", "thrust", "rpm"):
            if k in yo:
                outs[k] = yo[k]
        if self.engine:
            outs["throttle"] = v["throttle"]
        self.out_names = list(outs)
        self.Y = ca.Function("mission_outputs", [X, Z, cval], [ca.vertcat(*outs.values())])
        self.rate_clock = ca.Function("clock_rate", [X, Z, cval], [rates[self.clock]])

    # -- bounds -------------------------------------------------------------------------
    def bounds(self) -> dict:
        """Bounds of the states and algebraic variables and the fixed start values.

        Returns
        -------
        dict
            ``x_lb, x_ub, z_lb, z_ub`` (arrays), ``x0`` (name -> fixed start value).
        """
        m, prob = self.model, self.prob
        inf = np.inf
        b = {"t": (0.0, inf), "x": (0.0, inf),
             "m_burn": (0.0, self.fuel0 if prob.objective == "min_fuel" else self.burn)}
        if not prob.constant_altitude:
            b["h"] = (prob.altitude_min, prob.altitude_max)
        elo, ehi = m.bounds["elevator"]
        if prob.elevator_sign == "positive":
            elo = max(elo, 0.0)
        elif prob.elevator_sign == "negative":
            ehi = min(ehi, 0.0)
        zb = {"V": m.bounds["V"], "alpha": m.bounds["alpha"],
              "gamma": (-prob.gamma_max, prob.gamma_max),
              "elevator": (elo, ehi), "flap": m.bounds["flap"]}
        if self.engine:
            zb["omega"] = m.bounds["omega"]
            zb["throttle"] = m.bounds["throttle"]
        else:
            lo, hi = m.bounds["thrust"]
            # with the fuel as the clock the fuel flow divides: keep it positive
            zb["thrust"] = (max(lo, 0.5) if self.clock == "m_burn" else lo, hi)
        x0 = {"t": 0.0, "x": 0.0, "m_burn": 0.0, "h": prob.altitude}
        return {"x_lb": np.array([b[s][0] for s in self.states], float),
                "x_ub": np.array([b[s][1] for s in self.states], float),
                "z_lb": np.array([zb[s][0] for s in self.alg], float),
                "z_ub": np.array([zb[s][1] for s in self.alg], float),
                "x0": {k: x0[k] for k in self.states if k in x0}}

    # -- initial guess from a trim table ------------------------------------------------
    def steady_table(self) -> dict:
        """The trim table of the initial guess: the best steady speed at three masses.

        Returns
        -------
        dict
            ``mass`` (3,) and, per mass, the values of ``V`` and the algebraic variables
            and the fuel flow at the table's best speed for the objective.
        """
        from trimopt.steady.tables import trim_table

        m, prob = self.model, self.prob
        m_end = self.mass0 - (self.burn if prob.objective != "min_fuel" else
                              0.5 * self.fuel0)
        masses = np.array([self.mass0, 0.5 * (self.mass0 + m_end), m_end])
        Vlo, Vhi = m.bounds["V"]
        Vn = float(m.nominal["V"])
        speeds = np.asarray(prob.guess_speeds or np.arange(
            max(0.5 * Vn, Vlo), min(2.5 * Vn, Vhi) + 1e-9 * Vn, Vn / 30.0))
        tab = trim_table(m, speed=speeds, altitude=prob.altitude, flap=0.0, mass=masses)
        ok = (tab.status == "converged").reshape(len(speeds), 3)
        y = tab.y.reshape(len(speeds), 3, -1)
        xs = tab.x.reshape(len(speeds), 3, -1)
        us = tab.u.reshape(len(speeds), 3, -1)
        yi = {n: i for i, n in enumerate(tab.outputs)}
        if self.engine:
            ff = y[:, :, yi["fuel_flow"]]
        else:
            ff = fuel_flow_sfc(prob.fuel_model, prob.sfc, y[:, :, yi["thrust"]],
                               speeds[:, None])
        score = (speeds[:, None] / ff if prob.objective != "max_endurance" else -ff)
        score = np.where(ok & (ff > 0), score, -np.inf)
        if not np.all(np.isfinite(score.max(axis=0))):
            raise InputError(f"no steady flight at {prob.altitude:g} m for the initial guess "
                             f"(speeds {speeds[0]:g}-{speeds[-1]:g} m/s); check the altitude "
                             "and mass")
        best = np.argmax(score, axis=0)
        cols = np.arange(3)
        xi = {n: i for i, n in enumerate(tab.states)}
        ui = {n: i for i, n in enumerate(tab.inputs)}
        out = {"mass": masses, "V": speeds[best], "fuel_flow": ff[best, cols],
               "alpha": xs[best, cols, xi["alpha"]], "gamma": np.zeros(3),
               "elevator": us[best, cols, ui["elevator"]], "flap": np.zeros(3),
               self.thrust_name: us[best, cols, ui[self.thrust_name]]}
        if self.engine:
            out["omega"] = xs[best, cols, xi["omega"]]
        if prob.flap == "schedule":
            out["flap"] = np.interp(out["V"], prob.schedule_speeds, prob.schedule_flap)
        return out

    def guess(self, sigma_x: np.ndarray, sigma_z: np.ndarray) -> tuple:
        """Initial guess: steady flight at the table's best speed as the mass falls.

        Parameters
        ----------
        sigma_x : ndarray
            Where the states are wanted (breakpoints and collocation points).
        sigma_z : ndarray
            Where the algebraic variables are wanted (collocation points).

        Returns
        -------
        X : ndarray (nx, len(sigma_x))
        Z : ndarray (nz, len(sigma_z))
        C : float
            The clock's span (the guessed final time for the time clock).
        """
        tab = self.steady_table()
        self._table = tab
        order = np.argsort(tab["mass"])

        def at(name, mass):
            return np.interp(mass, tab["mass"][order], np.asarray(tab[name])[order])

        prob = self.prob
        if self.clock == "m_burn":
            C = self.burn
        elif self.clock == "x":
            C = prob.distance
        else:
            C = (self.burn / np.mean(tab["fuel_flow"]) if prob.objective != "min_fuel"
                 else prob.distance / np.mean(tab["V"]))
        # integrate t, x, m_burn along sigma on a fine grid (trapezoidal predictor-corrector)
        s = np.linspace(0.0, 1.0, 2001)
        vals = {"t": np.zeros_like(s), "x": np.zeros_like(s), "m_burn": np.zeros_like(s)}

        def rates(mb):
            mass = self.mass0 - mb
            V, ff = at("V", mass), at("fuel_flow", mass)
            return {"t": 1.0, "x": V, "m_burn": ff}

        for i in range(1, len(s)):
            ds = s[i] - s[i - 1]
            r0 = rates(vals["m_burn"][i - 1])
            k0 = {n: C * r0[n] / r0[self.clock] for n in vals}
            pred = {n: vals[n][i - 1] + ds * k0[n] for n in vals}
            r1 = rates(pred["m_burn"])
            for n, arr in vals.items():
                arr[i] = arr[i - 1] + ds * 0.5 * (k0[n] + C * r1[n] / r1[self.clock])
        mass_z = self.mass0 - np.interp(sigma_z, s, vals["m_burn"])
        X = []
        for n in self.states:
            if n in vals:
                X.append(np.interp(sigma_x, s, vals[n]))
            else:  # h
                X.append(np.full(len(sigma_x), prob.altitude))
        Z = np.array([at(n, mass_z) for n in self.alg])
        return np.array(X), Z, float(C)

    # -- scaling ------------------------------------------------------------------------
    def scales(self, X: np.ndarray, Z: np.ndarray, C: float) -> tuple:
        """Scales of the states, algebraic variables and the time span.

        Parameters
        ----------
        X, Z : ndarray
            The initial guess.
        C : float
            The clock's span.

        Returns
        -------
        sx, sz : ndarray
        sC : float
        """
        # states and forces scaled by the model's own nominal values (the Aerosonde:
        # 30 m/s, 15 N, 600 rad/s), angles and throttle by fixed angle-sized values
        mn = self.model.nominal
        nom = {"V": float(mn["V"]), "h": max(abs(self.prob.altitude), 100.0),
               "alpha": 0.1, "gamma": 0.05, "omega": float(mn.get("omega", 600.0)),
               "elevator": 0.05, "flap": 0.1, "throttle": 0.5,
               "thrust": float(mn.get("thrust", 0.1 * mn["mass"] * self.g0)),
               "m_burn": max(self.burn, 1e-3 * float(mn["mass"]))}
        sx = np.array([max(np.max(np.abs(X[i])), 1.0) if n in ("t", "x") else nom[n]
                       for i, n in enumerate(self.states)])
        sz = np.array([nom[n] for n in self.alg])
        return sx, sz, max(abs(C), 1.0)


# ---------------------------------------------------------------------------------------
# Transcription: Radau collocation on a mesh
# ---------------------------------------------------------------------------------------
class _RadauNLP:
    """The NLP of one mesh (rebuilt for every refinement; the SX interval Function is
    built once per problem)."""

    def __init__(self, ocp: MissionOCP, mesh: np.ndarray, scales: tuple, path_scale,
                 fixed_C: float):
        t0 = time.perf_counter()
        self.fixed_C = fixed_C
        self.ocp, self.mesh = ocp, np.asarray(mesh, float)
        prob = ocp.prob
        d = self.d = prob.degree
        N = self.N = len(mesh) - 1
        nX, nZ, _nP = len(ocp.states), len(ocp.alg), ocp.nP
        self.nX, self.nZ = nX, nZ
        sx, sz, sC = scales
        self.sx, self.sz, self.sC = sx, sz, sC
        self.free_C = ocp.clock == "t"
        tau, Cm, _, _ = meshmod.radau(d)
        # interval Function (scaled variables)
        xk = ca.SX.sym("xk", nX)
        xc = ca.SX.sym("xc", nX, d)
        zc = ca.SX.sym("zc", nZ, d)
        hk = ca.SX.sym("hk")
        s0 = ca.SX.sym("s0")
        Cs = ca.SX.sym("C")
        pts = [xk] + [xc[:, j] for j in range(d)]
        Csp = Cs * sC
        defects, paths = [], []
        for j in range(1, d + 1):
            xp = sum(Cm[r, j] * pts[r] for r in range(d + 1))
            sj = s0 + tau[j] * hk
            fj, pj = ocp.F(pts[j] * sx, zc[:, j - 1] * sz, _clock_value(ocp, sj, Csp))
            defects.append(xp - hk * Csp * fj / sx)
            paths.append(pj * path_scale)
        interval = ca.Function("mission_interval", [xk, xc, zc, hk, s0, Cs],
                               [ca.horzcat(*defects), ca.horzcat(*paths)])
        Xn = ca.MX.sym("Xn", nX, N + 1)
        Xc = ca.MX.sym("Xc", nX, d * N)
        Zc = ca.MX.sym("Zc", nZ, d * N)
        Cv = ca.MX.sym("Cv", 1 if self.free_C else 0)
        # the clock's span, scaled: a variable (time clock) or the fixed fuel load/distance
        Cexpr = Cv[0] if self.free_C else ca.MX(fixed_C / sC)
        h = ca.DM(np.diff(mesh)).T
        s0v = ca.DM(mesh[:-1]).T
        fmap = interval.map(N, _MAP_MODE, _MAP_THREADS)
        defs, pth = fmap(Xn[:, :N], Xc, Zc,
                         h, s0v, ca.repmat(Cexpr, 1, N))
        cont = Xn[:, 1:] - Xc[:, d - 1::d]
        g = [ca.vec(defs), ca.vec(cont), ca.vec(pth)]
        self.groups = [("dynamics (collocation)", defs.numel()), ("continuity", cont.numel()),
                       ("quasi-steady equations", pth.numel())]
        si = {n: i for i, n in enumerate(ocp.states)}
        g = ca.vertcat(*g)
        if prob.objective == "max_range":
            J = -(Xn[si["x"], N])
        elif prob.objective == "max_endurance":
            J = -(Cv[0] if ocp.clock == "t" else Xn[si["t"], N])
        else:
            J = Xn[si["m_burn"], N]
        self.w = ca.vertcat(ca.vec(Xn), ca.vec(Xc), ca.vec(Zc), Cv)
        nlp = {"x": self.w, "f": J, "g": g}
        opts = {"print_time": False, "error_on_fail": False, "ipopt.print_level": 0,
                "ipopt.sb": "yes", "ipopt.tol": prob.tol, "ipopt.constr_viol_tol": 1e-9,
                "ipopt.max_iter": 500, "ipopt.linear_solver": "mumps",
                "ipopt.mu_strategy": "adaptive", "ipopt.mumps_pivot_order": 5}
        opts.update({f"ipopt.{k}": v for k, v in prob.ipopt_options})
        self.solver = ca.nlpsol("mission", "ipopt", nlp, opts)
        self.ng = g.numel()
        self.interval = interval
        self.build_seconds = time.perf_counter() - t0

    def pack(self, Xn, Xc, Zc, C):
        """Unscaled arrays -> the scaled NLP vector."""
        parts = [(Xn / self.sx[:, None]).ravel(order="F"),
                 (Xc / self.sx[:, None]).ravel(order="F"),
                 (Zc / self.sz[:, None]).ravel(order="F")]
        if self.free_C:
            parts.append(np.array([C / self.sC]))
        return np.concatenate(parts)

    def unpack(self, w):
        """The scaled NLP vector -> unscaled ``Xn, Xc, Zc, C``."""
        N, d, nX, nZ = self.N, self.d, self.nX, self.nZ
        a = nX * (N + 1)
        b = a + nX * d * N
        c = b + nZ * d * N
        Xn = w[:a].reshape((nX, N + 1), order="F") * self.sx[:, None]
        Xc = w[a:b].reshape((nX, d * N), order="F") * self.sx[:, None]
        Zc = w[b:c].reshape((nZ, d * N), order="F") * self.sz[:, None]
        C = w[c] * self.sC if self.free_C else self.fixed_C
        return Xn, Xc, Zc, C

    def var_bounds(self, bnd, signs=None):
        N, d = self.N, self.d
        xl, xu = bnd["x_lb"] / self.sx, bnd["x_ub"] / self.sx
        zl, zu = bnd["z_lb"] / self.sz, bnd["z_ub"] / self.sz
        nl, nu = np.tile(xl, N + 1), np.tile(xu, N + 1)
        for name, val in bnd["x0"].items():
            i = self.ocp.states.index(name)
            nl[i] = nu[i] = val / self.sx[i]
        # terminal conditions of the time clock: the fuel load or the distance
        if self.free_C:
            si = {n: i for i, n in enumerate(self.ocp.states)}
            ocp = self.ocp
            if ocp.prob.objective == "min_fuel":
                k = N * self.nX + si["x"]
                nl[k] = nu[k] = ocp.prob.distance / self.sx[si["x"]]
            else:
                k = N * self.nX + si["m_burn"]
                nl[k] = nu[k] = ocp.burn / self.sx[si["m_burn"]]
        zlb, zub = np.tile(zl, d * N), np.tile(zu, d * N)
        if signs is not None:  # the elevator's sign per collocation point (the kink branch)
            ie = self.ocp.alg.index("elevator")
            zlb[ie::self.nZ] = np.where(signs > 0, np.maximum(zlb[ie::self.nZ], 0.0),
                                        zlb[ie::self.nZ])
            zub[ie::self.nZ] = np.where(signs < 0, np.minimum(zub[ie::self.nZ], 0.0),
                                        zub[ie::self.nZ])
        lb = [nl, np.tile(xl, d * N), zlb]
        ub = [nu, np.tile(xu, d * N), zub]
        if self.free_C:
            lb.append(np.array([1e-3]))
            ub.append(np.array([1e3]))
        return np.concatenate(lb), np.concatenate(ub)

    def solve(self, w0, bnd, signs=None):
        lbx, ubx = self.var_bounds(bnd, signs)
        w0 = np.clip(w0, lbx, ubx)
        t0 = time.perf_counter()
        sol = self.solver(x0=w0, lbx=lbx, ubx=ubx, lbg=np.zeros(self.ng),
                          ubg=np.zeros(self.ng))
        st = self.solver.stats()
        return np.array(sol["x"]).ravel(), st, time.perf_counter() - t0

    def errors(self, Xn, Xc, Zc, C, path_scale):
        """Error estimate per interval (scaled): ODE residual and quasi-steady residuals
        at the midpoints between the collocation points."""
        ocp, d, N = self.ocp, self.d, self.N
        tau = meshmod.radau(d)[0]
        tp = meshmod.error_points(d)
        Lx = meshmod.lagrange_basis(tau, tp)
        dLx = meshmod.lagrange_basis(tau, tp, derivative=True)
        Lz = (np.ones((len(tp), 1)) if d == 1 else meshmod.lagrange_basis(tau[1:], tp))
        h = np.diff(self.mesh)
        s_pts, Xp, dXp, Zp = [], [], [], []
        for k in range(N):
            pts = np.c_[Xn[:, k], Xc[:, d * k:d * (k + 1)]]
            Xp.append(pts @ Lx.T)
            dXp.append(pts @ dLx.T)
            Zp.append(Zc[:, d * k:d * (k + 1)] @ Lz.T)
            s_pts.append(self.mesh[k] + h[k] * tp)
        s_pts = np.concatenate(s_pts)
        Xp, dXp, Zp = np.hstack(Xp), np.hstack(dXp), np.hstack(Zp)
        n = len(s_pts)
        cv = np.array([_clock_value(ocp, s, C) for s in s_pts])
        Fm = ocp.F.map(n)
        f, p = Fm(Xp, Zp, cv[None, :])
        f, p = np.array(f), np.array(p)
        hk = np.repeat(h, len(tp))
        r_ode = np.abs(dXp - hk * C * f) / self.sx[:, None]
        # path residuals weighted by the interval's width: their effect on the states (a
        # residual e held over a width h moves the scaled states by about e h). Unweighted,
        # a jump of the algebraic variables (a switch between two steady optima, the start
        # of a final glide) would never meet the tolerance however small its interval.
        r_path = np.abs(p * np.asarray(path_scale)[:, None]) * hk[None, :]
        self.err_parts = (r_ode.max(axis=0).reshape(N, -1).max(axis=1),
                          r_path.max(axis=0).reshape(N, -1).max(axis=1))
        err = np.maximum(r_ode.max(axis=0), r_path.max(axis=0))
        return err.reshape(N, len(tp)).max(axis=1)


def _clock_value(ocp: MissionOCP, s, C):
    """The clock's value at ``sigma = s``: ``s C`` (every clock starts at zero)."""
    return s * C


def _path_scale(ocp: MissionOCP, X, Z, C, sx, sz):
    """1 / (largest entry of each path equation's Jacobian row w.r.t. the scaled algebraic
    variables) at the initial guess: the quasi-steady equations become O(1) per unit of
    scaled variable."""
    Xs = ca.SX.sym("X", len(ocp.states))
    Zs = ca.SX.sym("Z", len(ocp.alg))
    cs = ca.SX.sym("c")
    _, p = ocp.F(Xs, Zs * ca.DM(sz), cs)
    J = ca.Function("J", [Xs, Zs, cs], [ca.jacobian(p, Zs)])
    k = Z.shape[1] // 2
    cval = 0.5 * C
    jac = np.abs(np.array(J(X[:, min(k, X.shape[1] - 1)], Z[:, k] / sz, cval)))
    row = jac.max(axis=1)
    return 1.0 / np.where(row > 1e-12, row, 1.0)


def solve_mission(prob: Mission, model: Model | None = None, *,
                  log: Callable[[str], None] | None = None) -> MissionResult:
    """Solve a mission with mesh refinement.

    Parameters
    ----------
    prob : Mission
        The problem.
    model : Model, optional
        A model with the propulsion option ``prob.propulsion``.
    log : callable, optional
        Called with one line of text per mesh (progress for the CLI).

    Returns
    -------
    MissionResult
        Marked with its status (never raised when Ipopt fails).
    """
    if prob.elevator_sign == "best":
        from trimopt.io.catalog import load_model

        model = model or load_model(prob.model, propulsion=prob.propulsion)
        runs = []
        for sign in ("negative", "positive"):
            if log:
                log(f"  elevator {sign}:")
            try:
                runs.append(solve_mission(replace(prob, elevator_sign=sign), model, log=log))
            except InputError:
                continue
        if not runs:
            raise InputError("no elevator branch gives a steady flight for the guess")
        # the best objective among the branches Ipopt solved (on their last mesh); a
        # better branch whose mesh did not converge is not hidden behind a worse converged
        # one: its status says so
        def solved(r):
            return ipopt_status(r.ipopt_status) in ("converged", "acceptable")

        good = [r for r in runs if solved(r)] or runs
        maximise = prob.objective != "min_fuel"
        best = (max if maximise else min)(good, key=lambda r: r.objective_value)
        done = list(runs)
        # where the optimal elevator changes sign along the mission, neither one-sign
        # branch is optimal everywhere: combine them point by point and re-solve
        if prob.clock != "time" and len(good) == 2:
            comb = _combine_branches(prob, model, good, log)
            if comb is not None:
                done.append(comb)
                gain = (comb.objective_value - best.objective_value) * (1 if maximise else -1)
                if solved(comb) and gain >= -1e-9 * abs(best.objective_value):
                    best = comb
        best.iterations = sum(r.iterations for r in done)
        best.build_seconds = sum(r.build_seconds for r in done)
        best.solve_seconds = sum(r.solve_seconds for r in done)
        names = ["negative", "positive", "combined"]
        best.message += "; elevator branches (totals over all): " + ", ".join(
            f"{n} {r.status} {r.objective_value:.6g}" for n, r in zip(names, done))
        best.problem["elevator_sign"] = "best"
        return best
    ocp = MissionOCP(prob, model)
    prob = ocp.prob
    d = prob.degree
    mesh = np.linspace(0.0, 1.0, prob.intervals + 1)
    t_build = time.perf_counter()
    sc = meshmod.collocation_times(mesh, d)
    Xg, Zg, C = ocp.guess(np.r_[mesh, sc], sc)
    sx, sz, sC = ocp.scales(Xg, Zg, C)
    pscale = _path_scale(ocp, Xg[:, len(mesh):], Zg, C, sx, sz)
    start = (mesh, Xg[:, :len(mesh)], Xg[:, len(mesh):], Zg, C)
    return _refine(ocp, start, (sx, sz, sC), pscale, time.perf_counter() - t_build, log)


def _refine(ocp, start, scales, pscale, build_total, log, signs=None):
    """Solve on a mesh, estimate, refine, re-solve warm-started; ``signs`` (points,
    values): the elevator's sign per collocation point, carried to refined meshes by the
    nearest point and updated from each solution."""
    prob = ocp.prob
    d = prob.degree
    bnd = ocp.bounds()
    mesh, Xn, Xc, Zc, C = start
    solve_total, iters, refinements = 0.0, 0, []
    st = nlp = err = None
    ie = ocp.alg.index("elevator")
    for it in range(prob.max_refinements + 1):
        nlp = _RadauNLP(ocp, mesh, scales, pscale, C)
        build_total += nlp.build_seconds
        sc = meshmod.collocation_times(mesh, d)
        sg = None
        if signs is not None:
            pts, vals = signs
            sg = vals[np.clip(np.searchsorted(pts, sc), 0, len(pts) - 1)]
        w, st, dt = nlp.solve(nlp.pack(Xn, Xc, Zc, C), bnd, sg)
        solve_total += dt
        iters += int(st["iter_count"])
        Xn, Xc, Zc, C = nlp.unpack(w)
        if sg is not None:
            de = Zc[ie]
            signs = (sc, np.where(np.abs(de) > 1e-6, np.sign(de), sg))
        err = nlp.errors(Xn, Xc, Zc, C, pscale)
        objval = _objective_value(ocp, Xn, C)
        status = ipopt_status(st["return_status"])
        refinements.append({"intervals": nlp.N, "objective": objval,
                            "max_error": float(err.max()), "iterations": int(st["iter_count"]),
                            "status": status, "ipopt_status": st["return_status"],
                            "build_s": nlp.build_seconds, "solve_s": dt})
        if log and getattr(prob, "_debug", False):
            log(f"    ode {nlp.err_parts[0].round(8)}\n    path {nlp.err_parts[1].round(8)}")
        if log:
            log(f"  mesh {it}: N = {nlp.N:4d}, objective {objval:.9g}, max error "
                f"{err.max():.2e}, {st['return_status']} in {st['iter_count']} it, "
                f"{dt:.2f} s")
        if len(refinements) > 1:
            prev = refinements[-2]["objective"]
            refinements[-1]["relative_change"] = abs(objval - prev) / max(abs(objval), 1e-300)
        change = refinements[-1].get("relative_change")
        if status not in ("converged", "acceptable"):
            break
        if err.max() <= prob.mesh_tol and change is not None and change <= prob.objective_tol:
            break
        if it == prob.max_refinements:
            break
        if err.max() > prob.mesh_tol:
            new_mesh = meshmod.refine_mesh(mesh, err, prob.mesh_tol, d)
        else:  # the error meets the tolerance: check the objective on a halved mesh
            new_mesh = np.sort(np.r_[mesh, 0.5 * (mesh[1:] + mesh[:-1])])
        sc_new = meshmod.collocation_times(new_mesh, d)
        Xa, _ = meshmod.interpolate(mesh, d, Xn, Xc, Zc, new_mesh)
        Xb, Zb = meshmod.interpolate(mesh, d, Xn, Xc, Zc, sc_new)
        mesh, Xn, Xc, Zc = new_mesh, Xa, Xb, Zb
    res = _result(ocp, nlp, Xn, Xc, Zc, C, err, st, iters, refinements, build_total,
                  solve_total)
    if signs is not None:
        res.colloc["elevator_signs"] = signs
    return res


def _combine_branches(prob: Mission, model: Model, runs: list, log=None):
    """Per collocation point, the elevator branch with the better integrand (the fuel or
    distance clock makes the points of both branches comparable: the same fuel burned or
    distance flown), then one refinement loop with that sign pattern."""
    ocp = MissionOCP(replace(prob, elevator_sign="free"), model)
    d = prob.degree
    A = max(runs, key=lambda r: r.intervals)  # the finer mesh carries the combination
    mesh = A.colloc["mesh"]
    sc = meshmod.collocation_times(mesh, d)
    key = {"max_range": "x", "max_endurance": "t", "min_fuel": "m_burn"}[prob.objective]
    k = ocp.states.index(key)
    vals, Zs, signs = [], [], []
    for r in runs:
        c = r.colloc
        _, Z = meshmod.interpolate(c["mesh"], d, c["Xn"], c["Xc"], c["Zc"], sc)
        X, _ = meshmod.interpolate(c["mesh"], d, c["Xn"], c["Xc"], c["Zc"], sc)
        f, _ = ocp.F.map(len(sc))(X, Z, (sc * c["C"])[None, :])
        vals.append(np.array(f)[k])
        Zs.append(Z)
        signs.append(1.0 if r.problem["elevator_sign"] == "positive" else -1.0)
    better = (np.argmax if prob.objective != "min_fuel" else np.argmin)(np.array(vals), axis=0)
    if np.all(better == better[0]):
        return None  # one branch is better everywhere: nothing to combine
    best = runs[int(np.bincount(better).argmax())]
    c = best.colloc
    Xn, _ = meshmod.interpolate(c["mesh"], d, c["Xn"], c["Xc"], c["Zc"], mesh)
    Xc, _ = meshmod.interpolate(c["mesh"], d, c["Xn"], c["Xc"], c["Zc"], sc)
    Zc = np.where(better[None, :] == 0, Zs[0], Zs[1])
    C = c["C"]
    sx, sz, sC = ocp.scales(np.c_[Xn, Xc], Zc, C)
    pscale = _path_scale(ocp, Xc, Zc, C, sx, sz)
    pattern = np.array(signs)[better]
    if log:
        log(f"  elevator combined ({int(np.sum(pattern > 0))} of {len(pattern)} points "
            "positive):")
    return _refine(ocp, (mesh, Xn, Xc, Zc, C), (sx, sz, sC), pscale, 0.0, log,
                   signs=(sc, pattern))


def _objective_value(ocp: MissionOCP, Xn, C) -> float:
    si = {n: i for i, n in enumerate(ocp.states)}
    key = {"max_range": "x", "max_endurance": "t", "min_fuel": "m_burn"}[ocp.prob.objective]
    return float(C if key == ocp.clock else Xn[si[key], -1])


def _result(ocp, nlp, Xn, Xc, Zc, C, err, st, iters, refinements, build_s, solve_s):
    prob = ocp.prob
    mesh = nlp.mesh
    # values at the breakpoints: node states, algebraic variables of the interval that
    # starts there (its polynomial at tau = 0), the last node from the last interval
    # algebraic variables at the breakpoints: s_(k+1) is the last Radau point of interval k
    # (exact); at s_0 the first interval's polynomial, clipped to the bounds
    bnd = ocp.bounds()
    _, Zb = meshmod.interpolate(mesh, nlp.d, Xn, Xc, Zc, mesh[:1])
    Zn = np.c_[np.clip(Zb, bnd["z_lb"][:, None], bnd["z_ub"][:, None]),
               Zc[:, nlp.d - 1::nlp.d]]
    cv = mesh * C
    H = {n: Xn[i] for i, n in enumerate(ocp.states)}
    H[ocp.clock] = cv
    H.update({n: Zn[i] for i, n in enumerate(ocp.alg)})
    Y = np.array(ocp.Y.map(len(mesh))(Xn, Zn, cv[None, :]))
    for i, n in enumerate(ocp.out_names):
        H.setdefault(n, Y[i]) if n not in ("flap", "gamma", "h") else H.__setitem__(n, Y[i])
    status = ipopt_status(st["return_status"])
    max_err = float(err.max())
    msg = f"Ipopt: {st['return_status']} in {iters} iterations on {len(refinements)} meshes"
    change = refinements[-1].get("relative_change")
    if status == "converged" and max_err > prob.mesh_tol:
        status = "not converged"
        msg += (f"; the mesh error estimate {max_err:.2g} is above mesh_tol "
                f"{prob.mesh_tol:.2g} after {prob.max_refinements} refinements")
    elif status == "converged" and (change is None or change > prob.objective_tol):
        status = "not converged"
        msg += (f"; the objective changed by {change if change is not None else float('nan'):.2g}"
                f" (relative) on the last refinement, above objective_tol "
                f"{prob.objective_tol:.2g}")
    elif status != "converged":
        msg += f"; last mesh {status}"
    return MissionResult(
        objective=prob.objective, flap_mode=prob.flap, fuel_model=prob.fuel_model,
        clock=prob.clock, range_m=float(H["x"][-1]), endurance_s=float(H["t"][-1]),
        fuel_kg=float(H["m_burn"][-1]), sigma=mesh.copy(), histories=H, status=status,
        ipopt_status=str(st["return_status"]), iterations=iters, refinements=refinements,
        build_seconds=build_s, solve_seconds=solve_s, max_error=max_err, message=msg,
        problem={k: v for k, v in prob.__dict__.items()},
        colloc={"mesh": mesh, "Xn": Xn, "Xc": Xc, "Zc": Zc, "C": C,
                "states": list(ocp.states), "alg": list(ocp.alg)})


def compare_mission_flap_modes(prob: Mission, model: Model | None = None,
                               modes: Sequence[str] = ("free", "zero", "law"),
                               log: Callable[[str], None] | None = None) -> dict:
    """Solve one mission with several flap modes.

    Parameters
    ----------
    prob : Mission
        The problem (its ``flap`` is replaced by each mode).
    model : Model, optional
        The model (loaded once if omitted).
    modes : sequence of str
        Flap modes to solve.
    log : callable, optional
        Progress lines.

    Returns
    -------
    dict
        Mode -> :class:`MissionResult`.
    """
    from trimopt.io.catalog import load_model

    prob = prob.validate()
    model = model or load_model(prob.model, propulsion=prob.propulsion)
    out = {}
    for mode in modes:
        if log:
            log(f"flap {mode}:")
        out[mode] = solve_mission(replace(prob, flap=mode), model, log=log)
    return out
