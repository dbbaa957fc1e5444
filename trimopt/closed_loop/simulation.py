"""Closed-loop simulation: plant and controllers as one CasADi Function for the whole run.

The loop (thesis Figs. 4.4-4.7), at every tick of the base clock ``dt`` (the controller
rate, 100 Hz by default)::

    CL_meas  = CL of the previous tick (a one-tick sensor delay)
    CL_avg   = moving_average(CL_meas)              window 30 s, sampled every cl_ts
    target   = Eq. 4.1 law(CL_avg) | schedule(CL_avg or V) | flap0
    held     = sample_hold(target)                  every flap_period from flap_on_at
    flap     = saturation(rate_limiter(enable_switch(flap0, held, t)))
    elevator = pid_V(V_cmd, V, ff = elevator0 + k_c (flap - flap0))    (k_c = 0 decoupled)
    throttle = pid_h(h_cmd, h, ff = throttle0)      (ki = kd = 0: the thesis's P hold)

then the plant (:func:`trimopt.physics.longitudinal.longitudinal_model` with the engine:
throttle in, fuel flow out, the mass falling with the fuel burned) is integrated over
``dt`` by ``substeps`` fixed steps of RK4 with the inputs held (zero-order hold). With
turbulence the Dryden gusts (:mod:`trimopt.closed_loop.turbulence`) are held over a tick:
the wind is piecewise constant, so at each tick the air-relative velocity jumps by the
change of wind (the inertial velocity is continuous) and altitude and distance move with
the wind; between ticks the still-air equations are exact.

The tick is one SX Function; ``mapaccum`` unrolls it over the run (``record_every``
ticks per recorded row, the inner steps folded), so a whole run is *one* Function call
(optionally JIT-compiled), and batches map that Function over columns of seeds or gains.

Validity: the run stops (the state freezes) the first tick the speed, angle of attack
or shaft speed leaves the model's bounds, the altitude leaves the atmosphere, or a value
is not finite; the result's status is then ``"diverged"`` with the reason and time.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from trimopt.results import DEG_TO_RAD
from trimopt.closed_loop import blocks as bk
from trimopt.errors import InputError
from trimopt.results import TabularResult, unit_keys

__all__ = [
    "DEFAULT_GAINS",
    "FLAP_LAWS",
    "JIT_FLAGS",
    "THRUST_LIMIT_FACTOR",
    "BatchSummary",
    "ClosedLoop",
    "LoopSettings",
    "Simulation",
    "call_numpy",
    "fixed_step",
    "optimal_schedule",
    "simulate",
    "simulate_batch",
]

FLAP_LAWS = ("eq41", "schedule", "off")
#: airspeed PID on the elevator (rad per m/s, rad per m s, rad s per m) and altitude PI on
#: the throttle (per m, per m s); see trimopt.closed_loop.gains and docs/closed_loop.md
DEFAULT_GAINS = {"speed": (0.01, 0.002, 0.05), "altitude": (0.005, 0.0002, 0.0)}
#: thrust-input models without a finite thrust bound: the altitude loop's upper thrust
#: limit (and thrust scale) in multiples of the initial trim thrust
THRUST_LIMIT_FACTOR = 2.0
_REASONS = {1: "the airspeed left the model's range", 2: "the angle of attack left the "
            "model's range", 3: "the altitude left the atmosphere model's range",
            4: "the engine speed left the engine tables", 5: "a value became NaN or inf"}


@dataclass
class LoopSettings:
    """Structure and settings of the closed loop.

    Attributes
    ----------
    dt : float
        Base (controller) sample time (s).
    substeps : int
        RK4 steps of the plant per controller tick.
    method : {"rk4", "rk2", "euler", "cvodes"}
        Fixed-step scheme of the plant (``cvodes``: the reference, BDF with relative and
        absolute tolerance 1e-10 over each tick, same controllers).
    flap_law : {"eq41", "schedule", "off"}
        Flap controller.
    flap_on_at : float
        Switch-on time of the flap controller (s).
    flap_period : float
        Flap actuation period (s).
    coupling : bool
        Flap-to-elevator coupling on.
    coupling_gain : float or None
        Elevator per flap (rad/rad); None derives it from trim
        (:func:`trimopt.closed_loop.blocks.coupling_gain`).
    cl_window, cl_ts : float
        Window (s) and sample time (s) of the CL moving average.
    flap_rate : float
        Flap rate limit (rad/s).
    speed_gains : (kp, ki, kd) or None
        Airspeed PID on the elevator. None: :data:`DEFAULT_GAINS` for the engine model,
        :func:`trimopt.closed_loop.gains.default_gains` (designed on the linear model of
        the aircraft at the initial trim) for a thrust-input model.
    altitude_gains : (kp, ki, kd) or None
        Altitude loop on the throttle (per unit throttle) or on the thrust (per newton)
        (``ki = kd = 0``: proportional hold). None: as ``speed_gains``.
    thrust_limit_factor : float
        Thrust-input models whose thrust bound is infinite: the altitude loop's thrust
        limit is this factor times the initial trim thrust (and the thrust scale of the
        ``throttle`` column).
    speed_loop, altitude_loop : bool
        Off holds the elevator (throttle) at its trim value (the flap-only case).
    schedule : (xs, ys) or None
        Flap schedule knots (CL or speed) and flap values (rad) for ``flap_law="schedule"``.
    schedule_variable : {"CL", "V"}
        What the schedule is interpolated in (averaged CL, or the measured airspeed).
    turbulence : str or None
        ``light``, ``moderate``, ``severe`` or None.
    record_every : int
        Ticks per recorded row.
    jit : bool
        JIT-compile the run Function with the system C compiler.
    multirate : bool
        Update the CL-average buffer only at its sample instants (the same answers; off:
        every tick evaluates the whole loop, for comparison).
    """

    dt: float = 0.01
    substeps: int = 1
    method: str = "rk4"
    flap_law: str = "eq41"
    flap_on_at: float = 0.0
    flap_period: float = 1.0
    coupling: bool = True
    coupling_gain: float | None = None
    cl_window: float = 30.0
    cl_ts: float = 0.5
    flap_rate: float = 5 * DEG_TO_RAD
    speed_gains: tuple | None = None
    altitude_gains: tuple | None = None
    thrust_limit_factor: float = THRUST_LIMIT_FACTOR
    speed_loop: bool = True
    altitude_loop: bool = True
    schedule: tuple | None = None
    schedule_variable: str = "CL"
    turbulence: str | None = None
    record_every: int = 10
    jit: bool = False
    multirate: bool = True


def _check_settings(s: LoopSettings) -> None:
    if s.flap_law not in FLAP_LAWS:
        raise InputError(f"flap law {s.flap_law!r} is not allowed; choose one of "
                         + ", ".join(FLAP_LAWS))
    if not (s.dt > 0 and math.isfinite(s.dt)):
        raise InputError(f"dt = {s.dt} s must be > 0")
    if not (isinstance(s.substeps, int) and s.substeps >= 1):
        raise InputError(f"substeps = {s.substeps!r} must be an integer >= 1")
    if s.method not in ("rk4", "rk2", "euler", "cvodes"):
        raise InputError(f"method {s.method!r}: use rk4, rk2, euler or cvodes")
    if not s.flap_period > 0:
        raise InputError(f"flap period = {s.flap_period} s must be > 0")
    if s.flap_period < s.dt * (1 - 1e-9):
        raise InputError(f"flap period = {s.flap_period} s is shorter than the controller "
                         f"step {s.dt} s")
    if s.flap_on_at < 0:
        raise InputError(f"flap-on time = {s.flap_on_at} s must be >= 0")
    if s.flap_law == "schedule" and s.schedule is None:
        raise InputError("flap law 'schedule' needs a schedule (knots and flap values)")
    if s.schedule_variable not in ("CL", "V"):
        raise InputError(f"schedule variable {s.schedule_variable!r}: use CL or V")
    if not (isinstance(s.record_every, int) and s.record_every >= 1):
        raise InputError(f"record_every = {s.record_every!r} must be an integer >= 1")
    if not (s.thrust_limit_factor > 1 and math.isfinite(s.thrust_limit_factor)):
        raise InputError(f"thrust_limit_factor = {s.thrust_limit_factor} must be > 1")
    for name in ("speed_gains", "altitude_gains"):
        g = getattr(s, name)
        if g is not None and not (len(g) == 3 and all(math.isfinite(v) for v in g)):
            raise InputError(f"{name} = {g!r} must be three finite numbers (kp, ki, kd)")


# Rows recorded per tick (units for the result's columns).
ROWS = (("t", "s"), ("V", "m/s"), ("alpha", "rad"), ("q", "rad/s"), ("theta", "rad"),
        ("h", "m"), ("omega", "rad/s"), ("mass", "kg"), ("elevator", "rad"), ("flap", "rad"),
        ("throttle", "-"), ("CL", "-"), ("CL_avg", "-"), ("CD", "-"), ("drag", "N"),
        ("thrust", "N"), ("fuel_flow", "kg/s"), ("flap_target", "rad"), ("V_cmd", "m/s"),
        ("h_cmd", "m"), ("u_gust", "m/s"), ("w_gust", "m/s"), ("diverged", "-"))
EXO = ("t", "V_cmd", "h_cmd", "hit_cl", "hit_flap", "noise_u", "noise_w1", "noise_w2")


#: C compiler flags of the JIT-compiled run: -O3 (not the -O1 of the trim batches: the
#: tick is ~3.9k lines of straight scalar code called 30k times per run, -O3 runs it
#: 1.2-1.8x faster); -march=native (the code is compiled on the machine that runs it) with
#: -ffp-contract=off (no fused multiply-adds, which would round differently) and
#: -fno-math-errno (sqrt as one instruction; errno is never read): 1.13x more, the same
#: IEEE arithmetic. No -ffast-math. The compiled run gives bit-identical states to the
#: uncompiled Function (tests/test_closed_loop_multirate.py, benchmarks/closed_loop.py).
JIT_FLAGS = ("-O3", "-march=native", "-ffp-contract=off", "-fno-math-errno")


def call_numpy(fn: ca.Function, *args: Any) -> list[np.ndarray]:
    """Evaluate a Function of dense arguments on numpy arrays without converting them.

    A call ``fn(a, b, ...)`` with numpy arrays converts each into a CasADi ``DM`` element
    by element, ~90 ns per entry: for the exogenous rows of a 300 s run (8 x 30,000) that
    is ~20 ms, a third of the compiled run itself. CasADi's ``FunctionBuffer`` evaluates
    on the arrays' memory directly; this passes column-major copies (one ``memcpy``-speed
    transpose each) and returns column-major outputs, with the same numbers as ``fn``.

    Parameters
    ----------
    fn : casadi.Function
        A Function whose inputs and outputs are dense.
    *args : array_like
        One array per input, of the input's shape (vectors may be 1-D); an input of
        ``k`` columns given with ``k/j`` columns is repeated ``j`` times, as CasADi does
        for mapped Functions.

    Returns
    -------
    list of ndarray
        The outputs, each of the output's shape.

    Raises
    ------
    InputError
        If the number of arguments or a shape does not match.
    RuntimeError
        If the evaluation fails.
    """
    if len(args) != fn.n_in():
        raise InputError(f"{fn.name()} takes {fn.n_in()} inputs, not {len(args)}")
    buf, evaluate = fn.buffer()
    keep = []
    for i, a in enumerate(args):
        sp = fn.sparsity_in(i)
        r, c = sp.size1(), sp.size2()
        arr = np.asarray(a, float)
        if arr.ndim == 1:
            arr = arr.reshape(1, -1) if (r == 1 and arr.size == c and c > 1) else \
                arr.reshape(-1, 1)
        if arr.ndim == 2 and arr.shape[0] == r and arr.shape[1] and c % arr.shape[1] == 0:
            arr = np.tile(arr, (1, c // arr.shape[1]))  # CasADi's repmat of mapped inputs
        if arr.shape != (r, c) or not sp.is_dense():
            raise InputError(f"{fn.name()} input {fn.name_in(i)}: {np.shape(a)} does not "
                             f"match {r}x{c}")
        col = np.asfortranarray(arr)
        keep.append(col)
        if col.size:  # an empty input stays a null pointer
            buf.set_arg(i, memoryview(col.ravel(order="K")))
    outs = []
    for i in range(fn.n_out()):
        sp = fn.sparsity_out(i)
        out = np.zeros((sp.size1(), sp.size2()), order="F")
        outs.append(out)
        if out.size:
            buf.set_res(i, memoryview(out.ravel(order="K")))
    evaluate()
    if buf.ret() != 0:
        raise RuntimeError(f"{fn.name()}: evaluation failed (return code {buf.ret()})")
    return outs


def fixed_step(f: ca.Function, x: Any, u: Any, p: Any, dt: float, method: str = "rk4",
               substeps: int = 1) -> Any:
    """The plant's state after ``dt`` with the inputs held, by ``substeps`` fixed steps.

    Parameters
    ----------
    f : casadi.Function
        The model's ``f(x, u, p) -> xdot``.
    x, u, p : casadi.SX or casadi.MX
        State, held inputs and parameters.
    dt : float
        Step of the loop (s).
    method : {"rk4", "rk2", "euler"}
        Classical fourth-order Runge-Kutta, explicit midpoint or forward Euler.
    substeps : int
        Steps of ``dt / substeps`` each.

    Returns
    -------
    casadi.SX or casadi.MX
        The state after ``dt``.
    """
    h = dt / substeps
    xn = x
    for _ in range(substeps):
        if method == "rk4":
            k1 = f(xn, u, p)
            k2 = f(xn + h / 2 * k1, u, p)
            k3 = f(xn + h / 2 * k2, u, p)
            k4 = f(xn + h * k3, u, p)
            xn = xn + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        elif method == "rk2":  # explicit midpoint
            xn = xn + h * f(xn + h / 2 * f(xn, u, p), u, p)
        else:
            xn = xn + h * f(xn, u, p)
    return xn


class ClosedLoop:
    """The closed loop of a model for one :class:`LoopSettings` structure, built once.

    ``run_fn(S0, exo, P)`` is one CasADi Function for a run of ``n_ticks`` ticks: the
    initial loop state ``S0``, the exogenous sequences ``exo`` (``len(EXO)`` rows:
    time, commands, sample-instant flags, white noise; one column per tick) and the
    parameter vector ``P`` (gains, trim feed-forward, limits, schedule) ->
    ``S_final`` and the recorded rows.

    The altitude loop drives the engine's ``throttle`` (0..1) or, on a thrust-input
    model (input ``thrust`` in N, no fuel state: the mass is the constant parameter), the
    thrust itself; see docs/closed_loop.md, "Thrust-input and imported aircraft".

    Parameters
    ----------
    model : Model
        Aircraft model with the engine (states ``... omega, m_fuel``, input ``throttle``)
        or with a ``thrust`` input.
    settings : LoopSettings
        Loop structure.
    speed, altitude : float
        Design airspeed (m/s; the turbulence filters' speed) and altitude (m).
    mass : float, optional
        Design mass (kg) of the thrust-model gain design (default the model's nominal).
    flap0 : float
        Design flap (rad) of the thrust-model gain design.
    """

    def __init__(self, model, settings: LoopSettings, speed: float, altitude: float,
                 mass: float | None = None, flap0: float = 0.0):
        from trimopt.closed_loop.gains import default_gains, power_input

        _check_settings(settings)
        power = power_input(model)
        if power == "throttle" and "m_fuel" not in model.states:
            raise InputError(f"model {model.name!r} has a throttle input but no fuel state "
                             "m_fuel: load it with propulsion='engine'")
        self.power = power
        self.engine = power == "throttle"
        self.model = model
        self.speed, self.altitude = float(speed), float(altitude)
        s = settings
        gains_report = None
        if self.engine:
            gV = DEFAULT_GAINS["speed"] if s.speed_gains is None else s.speed_gains
            gh = DEFAULT_GAINS["altitude"] if s.altitude_gains is None else s.altitude_gains
        else:
            if s.speed_gains is None or s.altitude_gains is None:
                m0 = float(model.nominal["mass"] if mass is None else mass)
                gains_report = default_gains(model, speed, altitude, m0, flap0)
            gV = gains_report.speed_gains if s.speed_gains is None else s.speed_gains
            gh = gains_report.altitude_gains if s.altitude_gains is None else s.altitude_gains
        #: the gain design behind the defaults of a thrust model (None: gains given)
        self.gains_report = gains_report
        s = replace(s, speed_gains=tuple(map(float, gV)), altitude_gains=tuple(map(float, gh)))
        self.s = s
        # the altitude loop's output limits: 0..1 throttle; thrust models: the model's
        # thrust bounds, an infinite upper bound replaced at parameters() time by
        # thrust_limit_factor x the trim thrust
        lo_T, hi_T = (0.0, 1.0) if self.engine else model.bounds.get(power, (0.0, math.inf))
        self.power_bounds = (float(lo_T) if math.isfinite(lo_T) else 0.0, float(hi_T))
        self.blocks = {
            "cl_avg": bk.moving_average(s.cl_window, s.cl_ts, name="cl_average"),
            "law": bk.flap_law(0.0, 1.0),
            "hold": bk.sample_hold(s.flap_period, s.flap_on_at, name="flap_hold"),
            "enable": bk.enable_switch(s.flap_on_at),
            "rate": bk.rate_limiter(s.flap_rate, s.dt, name="flap_rate"),
            "flap_sat": bk.saturation(*model.bounds["flap"], name="flap_limits"),
            "couple": bk.coupling(0.0),
            "pid_V": bk.pid(*s.speed_gains, s.dt, u_min=model.bounds["elevator"][0],
                            u_max=model.bounds["elevator"][1], name="airspeed_pid"),
            "pid_h": bk.pid(*s.altitude_gains, s.dt, u_min=self.power_bounds[0],
                            u_max=self.power_bounds[1],
                            name="altitude_pid"),
        }
        if s.schedule is not None:
            self.blocks["sched"] = bk.schedule_law(*s.schedule)
        self.gust = None
        if s.turbulence:
            from trimopt.closed_loop.turbulence import discrete_gust

            self.gust = discrete_gust(s.turbulence, altitude, speed, s.dt)
        self._layout()
        self.tick = self._tick_function()
        self.tick_hold: ca.Function | None = None  # built by run_fn when it is used
        self._cache: dict = {}

    # -- layout of the loop state S and the parameters P --------------------------------
    def _layout(self):
        m = self.model
        parts = [("plant", m.nx)] + [(k, b.nx) for k, b in self.blocks.items()
                                     if b.nx] + [("gust", 3), ("wind", 2), ("CL_meas", 1),
                                                 ("flags", 3), ("peak", 1)]
        self.slices, i = {}, 0
        for name, n in parts:
            self.slices[name] = slice(i, i + n)
            i += n
        self.nS = i
        pnames = ["pid_V:" + n for n in self.blocks["pid_V"].params]
        pnames += ["pid_h:" + n for n in self.blocks["pid_h"].params]
        pnames += ["elevator0", "throttle0", "flap0", "k_couple", "CL_ideal0", "theta_f",
                   "flap_rate", "law_sel", "speed_loop", "altitude_loop", "t_on"]
        if not self.engine:  # "throttle0" holds the trim thrust (N)
            pnames += ["thrust_scale"] + ["model:" + n for n in m.params]
        if "sched" in self.blocks:
            pnames += ["sched:" + n for n in self.blocks["sched"].params]
        self.param_names = pnames

    def _p(self, P, name):
        return P[self.param_names.index(name)]

    def _tick_function(self, cl_sample: bool = True) -> ca.Function:
        # cl_sample=False: the tick between two CL-average sample instants (hit_cl = 0),
        # which leaves the CL buffer and the held average as they are; the same arithmetic
        # as the full tick with hit_cl = 0 (if_else(0, a, b) = b exactly), without the
        # buffer's ~0.5k operations (see run_fn)
        m, s, B = self.model, self.s, self.blocks
        sym = ca.MX if s.method == "cvodes" else ca.SX  # CVODES is an MX-only Function
        S = sym.sym("S", self.nS)
        e = sym.sym("exo", len(EXO))
        P = sym.sym("P", len(self.param_names))
        sl = self.slices
        t, V_cmd, h_cmd, hit_cl, hit_flap, n_u, n_w1, n_w2 = (e[i] for i in range(len(EXO)))
        x = S[sl["plant"]]
        ix = {n: i for i, n in enumerate(m.states)}
        V, h = x[ix["V"]], x[ix["h"]]
        new = {}

        def run(key, u, p, hit):
            xn, y = B[key].fn(S[sl[key]] if B[key].nx else ca.DM(0, 1), ca.vertcat(*u),
                              ca.vertcat(*p) if p else ca.DM(0, 1), hit)
            if B[key].nx:
                new[key] = xn
            return y[0]

        def pv(k):
            return self._p(P, k)

        if cl_sample:
            CL_avg = run("cl_avg", [S[sl["CL_meas"]][0]], [], hit_cl)
        else:
            CL_avg = S[sl["cl_avg"]][B["cl_avg"].nx - 1]  # the held average
        eq41 = run("law", [CL_avg], [pv("CL_ideal0"), pv("theta_f")], 1)
        target = ca.if_else(pv("law_sel") > 0.5, eq41, pv("flap0"))
        if "sched" in B:
            sv = CL_avg if s.schedule_variable == "CL" else V
            sch = run("sched", [sv], [pv("sched:" + n) for n in B["sched"].params], 1)
            target = ca.if_else(pv("law_sel") > 1.5, sch, target)
        held = run("hold", [target], [], hit_flap)
        on = run("enable", [pv("flap0"), held, t], [pv("t_on")], 1)
        rl = run("rate", [on], [pv("flap_rate")], 1)
        flap = run("flap_sat", [rl], list(m.bounds["flap"]), 1)
        dcouple = run("couple", [flap, pv("flap0")], [pv("k_couple")], 1)
        ff_e = pv("elevator0") + dcouple
        elev_pid = run("pid_V", [V_cmd, V, ff_e],
                       [pv("pid_V:" + n) for n in B["pid_V"].params], 1)
        thr_pid = run("pid_h", [h_cmd, h, pv("throttle0")],
                      [pv("pid_h:" + n) for n in B["pid_h"].params], 1)
        lo_e, hi_e = m.bounds["elevator"]
        elev = ca.if_else(pv("speed_loop") > 0.5, elev_pid,
                          ca.fmin(ca.fmax(ff_e, lo_e), hi_e))
        thr = ca.if_else(pv("altitude_loop") > 0.5, thr_pid, pv("throttle0"))
        by_name = {"elevator": elev, "flap": flap, self.power: thr}
        u = ca.vertcat(*[by_name[n] for n in m.inputs])
        if m.np == 0:
            p = ca.DM(0, 1)
        elif self.engine:
            p = ca.DM(m.nominal.get("mass", 0.0))
        else:  # the mass (and any other model parameter) from P
            p = ca.vertcat(*[pv("model:" + n) for n in m.params])
        y = m.g(x, u, p)
        yi = {n: i for i, n in enumerate(m.outputs)}

        # turbulence: held wind over the tick; air-relative velocity jumps by -delta wind
        g = S[sl["gust"]]
        w_prev = S[sl["wind"]]
        if self.gust is not None:
            g_next = ca.DM(self.gust.A) @ g + ca.DM(self.gust.B) @ ca.vertcat(n_u, n_w1, n_w2)
            gw = ca.DM(self.gust.C) @ g  # u_g (forward), w_g (down)
            wind = ca.vertcat(gw[0], -gw[1])  # horizontal along track, vertical up
            gam = x[ix["theta"]] - x[ix["alpha"]]
            vx = V * ca.cos(gam) + w_prev[0] - wind[0]
            vh = V * ca.sin(gam) + w_prev[1] - wind[1]
            gam_new = ca.atan2(vh, vx)
            xj = ca.vertcat(*[ca.sqrt(vx**2 + vh**2) if n == "V" else
                              x[ix["theta"]] - gam_new if n == "alpha" else x[i]
                              for i, n in enumerate(m.states)])
        else:
            g_next, wind, xj, gw = g, w_prev, x, ca.DM.zeros(2)
        if s.method == "cvodes":
            X, U = ca.MX.sym("X", m.nx), ca.MX.sym("U", m.nu)
            integ = ca.integrator("plant", "cvodes", {"x": X, "p": U, "ode": m.f(X, U, p)},
                                  0.0, s.dt, {"abstol": 1e-10, "reltol": 1e-10})
            xn = integ(x0=xj, p=u)["xf"]
        else:
            xn = fixed_step(m.f, xj, u, p, s.dt, s.method, s.substeps)
        if self.gust is not None:
            shift = ca.DM.zeros(m.nx)
            xn = xn + ca.vertcat(*[s.dt * wind[1] if n == "h" else s.dt * wind[0]
                                   if n == "x" else 0 for n in m.states]) + shift

        # validity
        from trimopt.physics.atmosphere import ALTITUDE_RANGE

        flags = S[sl["flags"]]  # diverged, time, reason
        checks = [(1, xn[ix["V"]], m.bounds["V"]), (2, xn[ix["alpha"]], m.bounds["alpha"]),
                  (3, xn[ix["h"]], ALTITUDE_RANGE)]
        if "omega" in ix:
            checks.append((4, xn[ix["omega"]], m.bounds["omega"]))
        reason = 0 * t
        for code, v, (lo, hi) in reversed(checks):
            reason = ca.if_else((v < lo) + (v > hi), code, reason)
        finite = 0 * t + 1
        for i in range(m.nx):
            finite = finite * (ca.fabs(xn[i]) < 1e12)  # NaN compares false
        reason = ca.if_else(finite, reason, 5)
        already = flags[0] > 0.5
        bad = reason > 0
        stop = already + bad > 0
        flags_next = ca.vertcat(ca.if_else(stop, 1, 0),
                                ca.if_else(already, flags[1], ca.if_else(bad, t + s.dt, 0)),
                                ca.if_else(already, flags[2], reason))
        dev = ca.fabs(V - V_cmd)
        peak = S[sl["peak"]][0]
        peak_next = ca.if_else(t >= pv("t_on"), ca.fmax(peak, dev), peak)

        def keep(key, val):  # a diverged run freezes everything
            return ca.if_else(stop, S[sl[key]], val)

        parts = []
        for key in self.slices:
            if key == "plant":
                parts.append(keep(key, xn))
            elif key in new:
                parts.append(keep(key, new[key]))
            elif key == "gust":
                parts.append(keep(key, g_next))
            elif key == "wind":
                parts.append(keep(key, wind))
            elif key == "CL_meas":
                parts.append(keep(key, y[yi["CL"]]))
            elif key == "flags":
                parts.append(flags_next)
            elif key == "peak":
                parts.append(keep(key, peak_next))
            elif key == "cl_avg":  # not a sample instant: buffer and average unchanged
                parts.append(S[sl[key]])
        S_next = ca.vertcat(*parts)
        row = {"t": t, "V": V, "alpha": x[ix["alpha"]], "q": x[ix["q"]],
               "theta": x[ix["theta"]], "h": h,
               "omega": x[ix["omega"]] if "omega" in ix else ca.DM(np.nan),
               "mass": y[yi["mass"]], "elevator": elev, "flap": flap,
               "throttle": thr if self.engine else thr / pv("thrust_scale"),
               "CL": y[yi["CL"]], "CL_avg": CL_avg, "CD": y[yi["CD"]],
               "drag": y[yi["drag"]], "thrust": y[yi["thrust"]],
               "fuel_flow": y[yi["fuel_flow"]] if "fuel_flow" in yi else 0 * t,
               "flap_target": target, "V_cmd": V_cmd,
               "h_cmd": h_cmd, "u_gust": gw[0], "w_gust": gw[1], "diverged": flags[0]}
        R = ca.vertcat(*[row[n] for n, _ in ROWS])
        # common-subexpression elimination merges the model evaluations that share
        # arguments (the outputs and the first RK4 stage): 4.8k -> 3.7k operations
        opts = {"cse": True} if sym is ca.SX else {}
        return ca.Function("closed_loop_tick" if cl_sample else "closed_loop_tick_hold",
                           [S, e, P], [S_next, R],
                           ["S", "exo", "P"], ["S_next", "row"], opts)

    # -- the run Function -----------------------------------------------------------------
    def run_fn(self, n_ticks: int) -> ca.Function:
        """One Function for a run of ``n_ticks`` ticks (a multiple of ``record_every``):
        ``(S0, exo, P) -> (S_final, rows, S_recorded)``, cached per length.

        Parameters
        ----------
        n_ticks : int
            Number of controller ticks.

        Returns
        -------
        casadi.Function
        """
        if n_ticks in self._cache:
            return self._cache[n_ticks]
        d = self.s.record_every
        if n_ticks % d:
            raise InputError(f"{n_ticks} ticks is not a multiple of record_every = {d}")
        S0 = ca.MX.sym("S0", self.nS)
        E = ca.MX.sym("exo", len(EXO), d)
        P = ca.MX.sym("P", len(self.param_names))
        K = self._cl_ticks()
        if d > 1 and K > 1 and d % K == 0 and self.s.method != "cvodes" and self.s.multirate:
            # multi-rate: the CL average samples at ticks 0, K, 2K, ... of the run
            # (blocks.sample_hits, as exogenous() builds them), so a record of d ticks is
            # d/K times [one full tick, K - 1 ticks with the CL buffer held]
            if self.tick_hold is None:
                self.tick_hold = self._tick_function(cl_sample=False)
            Eh = ca.MX.sym("exo_h", len(EXO), K)
            S1, R1 = self.tick(S0, Eh[:, 0], P)
            Sh, _ = self.tick_hold.mapaccum("hold_acc", K - 1)(S1, Eh[:, 1:], P)
            sub = ca.Function("cl_period", [S0, Eh, P], [Sh[:, -1], R1])
            Sh, R = sub.mapaccum("chunk_acc", d // K)(S0, E, P)
            inner = ca.Function("chunk", [S0, E, P], [Sh[:, -1], R[:, 0]])
        elif d > 1:
            inner_acc = self.tick.mapaccum("chunk_acc", d)
            Sh, R = inner_acc(S0, E, P)
            inner = ca.Function("chunk", [S0, E, P], [Sh[:, -1], R[:, 0]])
        else:
            inner = ca.Function("chunk", [S0, E, P], list(self.tick(S0, E, P)))
        outer = inner.mapaccum("run_acc", n_ticks // d)
        E_all = ca.MX.sym("exo_all", len(EXO), n_ticks)
        Sh, R = outer(S0, E_all, P)
        opts = {}
        if self.s.jit:
            from trimopt.steady.problem import jit_options

            opts = jit_options("trimopt_closed_loop")
            opts["jit_options"] = {**opts["jit_options"], "flags": list(JIT_FLAGS)}
        try:
            fn = ca.Function("closed_loop_run", [S0, E_all, P], [Sh[:, -1], R],
                             ["S0", "exo", "P"], ["S_final", "rows"], opts)
        except RuntimeError:
            if not self.s.jit:
                raise
            # a compiler without one of the tuning flags: plain -O3
            opts["jit_options"] = {**opts["jit_options"], "flags": ["-O3"]}
            fn = ca.Function("closed_loop_run", [S0, E_all, P], [Sh[:, -1], R],
                             ["S0", "exo", "P"], ["S_final", "rows"], opts)
        self._cache[n_ticks] = fn
        return fn

    def _cl_ticks(self) -> int:
        """Base ticks between two CL-average samples (as :func:`blocks.sample_hits`)."""
        ts = self.s.cl_ts
        return max(int(round(ts / self.s.dt)), 1) if ts > 0 else 1

    # -- initial state, parameters and exogenous inputs ----------------------------------
    def initial_state(self, trim_point: Any) -> np.ndarray:
        """The loop state at a trim point: plant at the trim, the CL buffer prefilled with
        the trim CL, held outputs at the trim inputs, integrators at zero.

        Parameters
        ----------
        trim_point : TrimResult
            Converged trim (engine model).

        Returns
        -------
        ndarray
        """
        S = np.zeros(self.nS)
        sl, B = self.slices, self.blocks
        S[sl["plant"]] = trim_point.x
        CL = trim_point.outputs["CL"]
        flap0 = trim_point.inputs["flap"]
        n = B["cl_avg"].nx - 1
        S[sl["cl_avg"]] = B["cl_avg"].initial(CL, [CL] * n)
        S[sl["hold"]] = B["hold"].initial(flap0)
        S[sl["rate"]] = B["rate"].initial(flap0, [flap0])
        S[sl["pid_V"]] = B["pid_V"].initial(trim_point.inputs["elevator"],
                                            [0.0, trim_point.states["V"], 0.0])
        S[sl["pid_h"]] = B["pid_h"].initial(trim_point.inputs[self.power],
                                            [0.0, trim_point.states["h"], 0.0])
        S[sl["CL_meas"]] = CL
        return S

    def parameters(self, trim_point: Any, *, coupling_gain: float,
                   law_constants: tuple[float, float]) -> np.ndarray:
        """The parameter vector ``P`` for a run from ``trim_point``.

        Thrust-input models: the feed-forward ``throttle0`` is the trim thrust (N), the
        altitude loop's limits are :meth:`thrust_limits`, ``thrust_scale`` their upper
        end and the model parameters (mass) those of the trim.

        Parameters
        ----------
        trim_point : TrimResult
            Initial trim (its elevator and throttle or thrust are the feed-forward).
        coupling_gain : float
            Elevator per flap (rad/rad); used only when coupling is on.
        law_constants : (float, float)
            ``CL_ideal0, theta_f`` of Eq. 4.1.

        Returns
        -------
        ndarray
        """
        s, B = self.s, self.blocks
        vals = dict(zip(("pid_V:" + n for n in B["pid_V"].params), B["pid_V"].p0))
        vals.update(zip(("pid_h:" + n for n in B["pid_h"].params), B["pid_h"].p0))
        if not self.engine:
            lo, hi = self.thrust_limits(trim_point)
            vals.update({"pid_h:u_min": lo, "pid_h:u_max": hi, "thrust_scale": hi})
            vals.update({"model:" + n: float(v)
                         for n, v in zip(self.model.params, np.atleast_1d(trim_point.p))})
        vals.update({"elevator0": trim_point.inputs["elevator"],
                     "throttle0": trim_point.inputs[self.power],
                     "flap0": trim_point.inputs["flap"],
                     "k_couple": coupling_gain if s.coupling else 0.0,
                     "CL_ideal0": law_constants[0], "theta_f": law_constants[1],
                     "flap_rate": s.flap_rate,
                     "law_sel": {"off": 0.0, "eq41": 1.0, "schedule": 2.0}[s.flap_law],
                     "speed_loop": float(s.speed_loop),
                     "altitude_loop": float(s.altitude_loop), "t_on": s.flap_on_at})
        if "sched" in B:
            vals.update(zip(("sched:" + n for n in B["sched"].params), B["sched"].p0))
        return np.array([vals[n] for n in self.param_names], float)

    def thrust_limits(self, trim_point: Any) -> tuple[float, float]:
        """Output limits (N) of the altitude loop of a thrust-input model: the model's
        thrust bounds; an infinite upper bound (imported JSBSim aircraft) is replaced by
        ``thrust_limit_factor`` x the trim thrust.

        Parameters
        ----------
        trim_point : TrimResult
            Initial trim.

        Returns
        -------
        (float, float)
        """
        lo, hi = self.power_bounds
        if not math.isfinite(hi):
            hi = self.s.thrust_limit_factor * float(trim_point.inputs[self.power])
        if not hi > lo:
            raise InputError(f"thrust limits {lo:g} .. {hi:g} N: the trim thrust "
                             f"{trim_point.inputs[self.power]:g} N leaves no range")
        return float(lo), float(hi)

    def exogenous(self, duration: float, speed: float, altitude: float,
                  speed_commands: Sequence = (), altitude_commands: Sequence = (),
                  seed: int | None = None) -> np.ndarray:
        """The exogenous rows (:data:`EXO`) for a run: time, piecewise-constant commands
        (``(t, value)`` pairs, applied from ``t`` on), the CL-average and flap sample
        instants and the white noise of the turbulence (zero without).

        Parameters
        ----------
        duration : float
            Run length (s).
        speed, altitude : float
            Initial commands (the trim).
        speed_commands, altitude_commands : sequence of (float, float)
            ``(time s, value)`` steps.
        seed : int, optional
            Turbulence seed (default 0).

        Returns
        -------
        ndarray (len(EXO), n_ticks)
        """
        s = self.s
        n = self.n_ticks(duration)
        t = np.arange(n) * s.dt
        E = np.zeros((len(EXO), n))
        E[0] = t
        for row, init, cmds in ((1, speed, speed_commands), (2, altitude, altitude_commands)):
            E[row] = init
            for tc, v in sorted(cmds):
                E[row, t >= tc - 1e-9] = v
        E[3] = bk.sample_hits(t, s.cl_ts, 0.0)
        E[4] = bk.sample_hits(t, s.flap_period, s.flap_on_at)
        if self.gust is not None:
            from trimopt.closed_loop.turbulence import white_noise

            E[5:8] = white_noise(0 if seed is None else seed, n)
        return E

    def n_ticks(self, duration: float) -> int:
        """Controller ticks of a run of ``duration`` s, rounded up to whole records.

        Parameters
        ----------
        duration : float
            Run length (s).

        Returns
        -------
        int
        """
        d = self.s.record_every
        n = int(math.ceil(duration / self.s.dt - 1e-9))
        return int(math.ceil(n / d) * d)


@dataclass
class Simulation(TabularResult):
    """Time histories of a closed-loop run (one row per recorded tick) and its summary.

    Attributes
    ----------
    model : str
        Model name.
    columns : dict
        ``name -> (N,)`` arrays in SI units (names of :data:`ROWS`).
    final : dict
        The state at the end of the run (SI; see :meth:`final_dict`).
    status : str
        ``"converged"`` (the run ended inside the model's range) or ``"diverged"``.
    message : str
        Why it diverged, and when.
    peak_speed_deviation : float
        Largest ``|V - V_cmd|`` (m/s) from the flap switch-on on.
    fuel_burned : float
        Fuel burned over the run (kg).
    wall_seconds : float
        Time of the run Function call (s).
    duration : float
        Simulated time (s).
    settings : LoopSettings
        The loop.
    coupling_gain : float
        Elevator per flap used (rad/rad; 0 when decoupled).
    build_seconds : float
        Time to build (and compile) the run Function.
    flap_limit_time : float or None
        First recorded time the flap sat at one of its limits (None: never).
    propulsion : {"engine", "thrust"}
        What the altitude loop drives: the engine's throttle, or the thrust (N) of a
        thrust-input model (then ``throttle`` is thrust / ``thrust_scale``).
    thrust_limits : (float, float) or None
        Thrust-input models: the altitude loop's thrust limits (N).
    gains : dict
        ``{"speed": (kp, ki, kd), "altitude": (kp, ki, kd)}`` flown.
    notes : list of str
        Remarks on the run (e.g. no fuel model: mass constant, fuel burned 0).
    """

    model: str
    columns: dict
    final: dict
    peak_speed_deviation: float
    fuel_burned: float
    wall_seconds: float
    duration: float
    settings: LoopSettings
    coupling_gain: float
    build_seconds: float = 0.0
    flap_limit_time: float | None = None
    status: str = "converged"
    message: str = ""
    units: dict = field(default_factory=lambda: dict(ROWS))
    propulsion: str = "engine"
    thrust_limits: tuple | None = None
    gains: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def thrust_scale(self) -> float | None:
        """Thrust (N) that the ``throttle`` column of a thrust-input model is relative
        to (the upper thrust limit); None for the engine model.

        Returns
        -------
        float or None
        """
        return None if self.thrust_limits is None else float(self.thrust_limits[1])

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second of the run call."""
        return self.duration / max(self.wall_seconds, 1e-12)

    def table_columns(self) -> dict:
        """Columns with units in the keys (angles in rad and deg).

        Returns
        -------
        dict
        """
        out = {}
        for n, unit in ROWS:
            if n == "t":
                out["t_s"] = self.columns[n]
                continue
            if n == "omega":  # a shaft speed, not an angular rate of the airframe
                if self.propulsion == "engine":
                    out["omega_rad_s"] = self.columns[n]
                continue
            out.update(unit_keys(n, self.columns[n], self.units.get(n, unit)))
        return out

    def final_dict(self) -> dict:
        """The final state with units in the keys.

        Returns
        -------
        dict
        """
        f = self.final
        # the elevator in radians, or as the normalised position where that is the model's
        # input (a JSBSim file whose FCS writes only fcs/elevator-pos-norm: key "elevator")
        return {"speed_m_s": f["V"], "altitude_m": f["h"], "alpha_deg": f["alpha"] / DEG_TO_RAD,
                **unit_keys("elevator", f["elevator"], self.units.get("elevator", "rad")),
                "flap_rad": f["flap"], "flap_deg": f["flap"] / DEG_TO_RAD,
                "throttle": f["throttle"], "mass_kg": f["mass"], "CL": f["CL"],
                "CD": f["CD"], "drag_N": f["drag"], "thrust_N": f["thrust"],
                "fuel_flow_kg_s": f["fuel_flow"], "time_s": f["t"]}

    def _payload(self) -> dict:
        return {"model": self.model, "status": self.status, "message": self.message,
                "final": self.final_dict(),
                "peak_speed_deviation_m_s": self.peak_speed_deviation,
                "fuel_burned_kg": self.fuel_burned, "realtime_factor": self.realtime_factor,
                "duration_s": self.duration, "flap_law": self.settings.flap_law,
                "coupling_gain": self.coupling_gain,
                "flap_limit_time_s": self.flap_limit_time,
                "dt_s": self.settings.dt, "substeps": self.settings.substeps,
                "propulsion": self.propulsion,
                "thrust_limits_N": None if self.thrust_limits is None
                else list(self.thrust_limits),
                "thrust_scale_N": self.thrust_scale,
                "speed_gains": list(self.gains.get("speed", ())),
                "altitude_gains": list(self.gains.get("altitude", ())),
                "notes": list(self.notes)}

    def at(self, t: float) -> dict:
        """The recorded row nearest to time ``t``.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        dict
        """
        i = int(np.argmin(np.abs(self.columns["t"] - t)))
        return {k: float(v[i]) for k, v in self.columns.items()}


def simulate(model: Any, speed: float, altitude: float, *, mass: float | None = None,
             duration: float = 300.0, flap0: float = 0.0, settings: LoopSettings | None = None,
             speed_commands: Sequence = (), altitude_commands: Sequence = (),
             seed: int | None = None, loop: ClosedLoop | None = None,
             **overrides: Any) -> Simulation:
    """Fly the closed loop from a trim point.

    Parameters
    ----------
    model : Model
        Aircraft model with the engine (``load_model(name, propulsion="engine")``) or a
        thrust-input model (``propulsion="thrust"``, imported JSBSim aircraft).
    speed, altitude : float
        Initial trim and commands (m/s, m).
    mass : float, optional
        Initial mass (kg), default the model's (constant for a thrust-input model).
    duration : float
        Simulated time (s).
    flap0 : float
        Initial (trim) flap (rad).
    settings : LoopSettings, optional
        Loop structure (defaults of :class:`LoopSettings`).
    speed_commands, altitude_commands : sequence of (float, float)
        ``(time s, value)`` command steps.
    seed : int, optional
        Turbulence seed.
    loop : ClosedLoop, optional
        A loop already built for these settings (reuses its compiled run Function).
    **overrides
        Fields of :class:`LoopSettings` to override.

    Returns
    -------
    Simulation
    """
    from trimopt.steady.trimming import trim

    s = replace(settings or LoopSettings(), **overrides)
    if not (duration > 0 and math.isfinite(duration)):
        raise InputError(f"duration = {duration} s must be > 0")
    _check_commands(model, speed_commands, altitude_commands)
    lc = _law_constants(model, s)
    t0 = time.perf_counter()
    if loop is None:
        loop = ClosedLoop(model, s, speed, altitude, mass=mass, flap0=flap0)
    tp = trim(model, speed, altitude, mass=mass, flap=flap0)
    if not loop.engine:
        _check_trimmable(model, speed, altitude, tp, speed_commands, altitude_commands,
                         loop.thrust_limits(tp))
    k = s.coupling_gain
    if k is None:
        k = bk.coupling_gain(model, speed, altitude, tp.conditions["mass"], flap0) \
            if s.coupling else 0.0
    S0 = loop.initial_state(tp)
    P = loop.parameters(tp, coupling_gain=k, law_constants=lc)
    E = loop.exogenous(duration, speed, altitude, speed_commands, altitude_commands, seed)
    fn = loop.run_fn(E.shape[1])
    build = time.perf_counter() - t0
    t1 = time.perf_counter()
    S_end, R = call_numpy(fn, S0, E, P)
    wall = time.perf_counter() - t1
    return _result(model, loop, np.array(S_end).ravel(), np.array(R), E, wall,
                   build, k if s.coupling else 0.0, tp)


def _law_constants(model: Any, s: LoopSettings) -> tuple[float, float]:
    """Eq. 4.1's ``CL_ideal0, theta_f`` of the model; a model without ``[flap_polar]``
    data (imported aircraft) cannot fly that law (placeholders for the other laws)."""
    from trimopt.optimal.schedule import law_constants

    lc = law_constants(model)
    if lc is not None:
        return lc
    if s.flap_law == "eq41":
        raise InputError(f"model {model.name!r} has no [flap_polar] data: the Eq. 4.1 "
                         "law is not defined for it (use flap law off or schedule)")
    return (0.0, 1.0)


def _check_commands(model: Any, speed_commands: Sequence, altitude_commands: Sequence) -> None:
    """Command values inside the model's speed bounds and the atmosphere."""
    from trimopt.physics.atmosphere import ALTITUDE_RANGE

    alt = (0.0, 11000.0) if "m_fuel" in model.states else ALTITUDE_RANGE
    for name, cmds, (lo, hi) in (("speed", speed_commands, model.bounds["V"]),
                                 ("altitude", altitude_commands, alt)):
        for tc, v in cmds:
            if not (math.isfinite(tc) and math.isfinite(v) and lo <= v <= hi):
                raise InputError(f"{name} command {v:g}@{tc:g}: the value must lie in "
                                 f"[{lo:g}, {hi:g}] and the time be finite")


def _check_trimmable(model: Any, speed: float, altitude: float, tp: Any,
                     speed_commands: Sequence, altitude_commands: Sequence,
                     limits: tuple[float, float]) -> None:
    """Thrust-input models (whose speed bounds are wide, e.g. 1-1500 m/s for JSBSim
    imports): every commanded speed (at the initial altitude) and altitude (at the
    initial speed) must have a level trim at the initial mass and flap, with its thrust
    inside the altitude loop's limits and its elevator inside the elevator bounds."""
    from trimopt.steady.trimming import trim

    mass, flap = tp.conditions["mass"], tp.inputs["flap"]
    for name, cmds in (("speed", speed_commands), ("altitude", altitude_commands)):
        for tc, v in cmds:
            V, h = (v, altitude) if name == "speed" else (speed, v)
            r = trim(model, V, h, mass=mass, flap=flap, raise_on_failure=False)
            if not r.ok:
                raise InputError(f"{name} command {v:g}@{tc:g}: model {model.name!r} has no "
                                 f"level trim at {V:g} m/s, {h:g} m ({r.message or r.status})")
            T = float(r.inputs["thrust"])
            if not limits[0] <= T <= limits[1]:
                raise InputError(f"{name} command {v:g}@{tc:g}: the level trim at {V:g} m/s, "
                                 f"{h:g} m needs thrust {T:.6g} N, outside the altitude "
                                 f"loop's limits {limits[0]:g} .. {limits[1]:.6g} N")
            lo, hi = model.bounds["elevator"]
            if not lo <= r.inputs["elevator"] <= hi:
                raise InputError(f"{name} command {v:g}@{tc:g}: the level trim at {V:g} m/s, "
                                 f"{h:g} m needs elevator {r.inputs['elevator']:.4g} rad, "
                                 f"outside [{lo:g}, {hi:g}] rad")


def _result(model, loop: ClosedLoop, S_end, R, E, wall, build, k, tp) -> Simulation:
    s = loop.s
    cols = {n: R[i] for i, (n, _) in enumerate(ROWS)}
    flags = S_end[loop.slices["flags"]]
    m_fuel0 = None
    x_end = S_end[loop.slices["plant"]]
    ix = {n: i for i, n in enumerate(model.states)}
    # final row: the state at the end with the inputs of the last recorded tick
    final = {n: float(v[-1]) for n, v in cols.items()}
    final.update({"t": float(E[0, -1] + s.dt), "V": float(x_end[ix["V"]]),
                  "alpha": float(x_end[ix["alpha"]]), "h": float(x_end[ix["h"]])})
    notes = []
    if loop.engine:
        final["mass"] = float(model.data.sections["mass"]["mass_empty"] + x_end[ix["m_fuel"]])
        m_fuel0 = cols["mass"][0]
        fuel = float(m_fuel0 - final["mass"])
        limits = None
    else:
        final["mass"] = float(tp.conditions["mass"])
        fuel = 0.0
        limits = loop.thrust_limits(tp)
        notes.append(f"model {model.name!r} has no fuel model: the mass is held at "
                     f"{final['mass']:g} kg and fuel_burned is 0")
        notes.append(f"the altitude loop commands thrust within {limits[0]:g} .. "
                     f"{limits[1]:g} N; throttle = thrust / {limits[1]:g} N")
    if flags[0] > 0.5:
        status = "diverged"
        message = f"{_REASONS.get(int(round(flags[2])), 'diverged')} at t = {flags[1]:.2f} s"
        keep = cols["diverged"] < 0.5
        cols = {n: v[keep] for n, v in cols.items()}
    else:
        status, message = "converged", ""
    peak = float(S_end[loop.slices["peak"]][0])
    lo, hi = model.bounds["flap"]
    f0 = float(tp.inputs["flap"])  # a limit the run starts on is not "reached"
    at_lim = np.flatnonzero(((cols["flap"] <= lo + 1e-9) & (f0 > lo + 1e-9))
                            | ((cols["flap"] >= hi - 1e-9) & (f0 < hi - 1e-9)))
    if at_lim.size and status == "converged":
        message = (f"the flap reached its limit at t = {cols['t'][at_lim[0]]:.1f} s "
                   "(the run stayed inside the model's range)")
    if notes and status == "converged":
        message = "; ".join(([message] if message else []) + notes[:1])
    return Simulation(flap_limit_time=float(cols["t"][at_lim[0]]) if at_lim.size else None,
                      model=model.name, columns=cols, final=final, status=status,
                      message=message, peak_speed_deviation=peak, fuel_burned=fuel,
                      wall_seconds=wall, duration=float(E.shape[1] * s.dt), settings=s,
                      coupling_gain=k, build_seconds=build,
                      propulsion="engine" if loop.engine else "thrust", thrust_limits=limits,
                      gains={"speed": s.speed_gains, "altitude": s.altitude_gains},
                      notes=notes,
                      units={**dict(ROWS), "elevator": model.units.get("elevator", "rad"),
                             "flap": model.units.get("flap", "rad")})


#: the engine Aerosonde's schedule speeds (where it trims level at 200 m, thesis Ch. 4)
ENGINE_SCHEDULE_SPEEDS = tuple(np.arange(22.0, 36.1, 1.0))


def optimal_schedule(model: Any, altitude: float, mass: float, *, objective: str = "fuel",
                     variable: str = "CL", speeds: Sequence[float] | None = None,
                     speed: float | None = None) -> tuple:
    """Knots of the minimum-``objective`` flap schedule (:func:`trimopt.flap_schedule`)
    for the ``schedule`` flap law: flap against the trim CL (or speed), converged points
    only, sorted increasing.

    Parameters
    ----------
    model : Model
        Engine model.
    altitude, mass : float
        Condition of the schedule (m, kg).
    objective : {"fuel", "drag", "thrust"}
        What the schedule minimises.
    variable : {"CL", "V"}
        Interpolation variable.
    speeds : sequence of float, optional
        Speeds (m/s) at which the schedule is solved. Default: 9 speeds over 0.75-1.25 x
        ``speed`` when it is given, else :data:`ENGINE_SCHEDULE_SPEEDS` (22-36 m/s, the
        engine Aerosonde's).
    speed : float, optional
        The speed the schedule is flown around (m/s).

    Returns
    -------
    (ndarray, ndarray)
        Knots and flap values (rad).
    """
    from trimopt.optimal.schedule import flap_schedule

    if speeds is None:
        speeds = ENGINE_SCHEDULE_SPEEDS if speed is None else \
            tuple(float(speed) * np.linspace(0.75, 1.25, 9))
    if objective == "fuel" and "m_fuel" not in model.states:
        raise InputError(f"schedule objective 'fuel': model {model.name!r} has no fuel "
                         "model; use 'drag' or 'thrust'")

    sch = flap_schedule(model, np.asarray(speeds, float), altitude, mass=mass,
                        objective=objective)
    ok = np.asarray(sch.point_ok, bool) & np.isfinite(sch.flap)
    if ok.sum() < 2:
        raise InputError("the flap schedule converged at fewer than two speeds: "
                         "no schedule to fly")
    xs = (sch.CL if variable == "CL" else sch.speed)[ok]
    ys = sch.flap[ok]
    order = np.argsort(xs)
    return np.asarray(xs)[order], np.asarray(ys)[order]


@dataclass
class BatchSummary(TabularResult):
    """One row per run of a batch (Monte Carlo over turbulence seeds or gains).

    Attributes
    ----------
    seeds : ndarray
        Seed of each run.
    peak_speed_deviation : ndarray
        Largest ``|V - V_cmd|`` after the flap switch-on (m/s).
    fuel_burned : ndarray
        Fuel burned (kg).
    speed_std, altitude_std : ndarray
        Standard deviation of the recorded airspeed (m/s) and altitude (m).
    final_speed, final_altitude : ndarray
        End state (m/s, m).
    status : ndarray
        ``converged`` or ``diverged`` per run.
    speed_gains, altitude_gains : ndarray (N, 3)
        ``kp, ki, kd`` of each run's airspeed and altitude loops.
    wall_seconds : float
        Time of the one mapped call (s).
    duration : float
        Simulated time of each run (s).
    message : str
        Summary.
    """

    seeds: np.ndarray
    peak_speed_deviation: np.ndarray
    fuel_burned: np.ndarray
    speed_std: np.ndarray
    altitude_std: np.ndarray
    final_speed: np.ndarray
    final_altitude: np.ndarray
    wall_seconds: float
    duration: float
    status: np.ndarray = field(default_factory=lambda: np.array([], dtype=object))
    message: str = ""
    speed_gains: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    altitude_gains: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def table_columns(self) -> dict:
        """Columns with units in the keys.

        Returns
        -------
        dict
        """
        return {"seed": self.seeds, "peak_speed_deviation_m_s": self.peak_speed_deviation,
                "fuel_burned_kg": self.fuel_burned, "speed_std_m_s": self.speed_std,
                "altitude_std_m": self.altitude_std, "final_speed_m_s": self.final_speed,
                "final_altitude_m": self.final_altitude, "status": self.status,
                **{f"{loop}_{k}": g[:, i] for loop, g in (("speed", self.speed_gains),
                                                          ("altitude", self.altitude_gains))
                   if len(g) for i, k in enumerate(("kp", "ki", "kd"))}}

    def _payload(self) -> dict:
        return {"runs": len(self.seeds), "wall_seconds": self.wall_seconds,
                "median_peak_speed_deviation_m_s": float(np.median(self.peak_speed_deviation)),
                "median_fuel_burned_kg": float(np.median(self.fuel_burned)),
                "median_speed_std_m_s": float(np.median(self.speed_std)),
                "diverged": int(np.sum(self.status == "diverged"))}


def simulate_batch(model: Any, speed: float, altitude: float, seeds: Sequence[int], *,
                   mass: float | None = None, duration: float = 300.0,
                   settings: LoopSettings | None = None, speed_commands: Sequence = (),
                   altitude_commands: Sequence = (), parallel: str = "serial",
                   workers: int = 1, loop: ClosedLoop | None = None,
                   gains: Sequence | None = None, **overrides: Any) -> BatchSummary:
    """Many runs of the same loop (one per turbulence seed, or per set of gains) through
    *one* mapped Function.

    The gains are parameters of the run Function, so a Monte Carlo over gains maps the
    same compiled Function over columns of parameters as one over seeds maps it over
    columns of exogenous noise; each run is the run :func:`simulate` makes with those
    gains in :class:`LoopSettings` (the PID's anti-windup and filter defaults worked out
    from them, :func:`trimopt.closed_loop.blocks.pid_params`).

    Parameters
    ----------
    model : Model
        Engine or thrust-input model (fuel burned 0 without a fuel model).
    speed, altitude : float
        Trim and commands (m/s, m).
    seeds : sequence of int
        One run per seed (a single seed is shared by every set of ``gains``).
    mass : float, optional
        Initial mass (kg).
    duration : float
        Simulated time per run (s).
    settings : LoopSettings, optional
        Loop structure (``turbulence`` should be set).
    speed_commands, altitude_commands : sequence of (float, float)
        Command steps.
    parallel : {"serial", "thread", "openmp"}
        CasADi map parallelisation.
    workers : int
        Threads for ``parallel="thread"``.
    loop : ClosedLoop, optional
        A loop already built for these settings (reuses its compiled run Function).
    gains : sequence of ((kp, ki, kd), (kp, ki, kd)), optional
        Airspeed and altitude gains of each run (one set shared by every seed, or one
        per seed); default the loop's.
    **overrides
        Fields of :class:`LoopSettings`.

    Returns
    -------
    BatchSummary
    """
    from trimopt.steady.trimming import trim

    s = replace(settings or LoopSettings(), **overrides)
    _check_commands(model, speed_commands, altitude_commands)
    lc = _law_constants(model, s)
    loop = loop or ClosedLoop(model, s, speed, altitude, mass=mass)
    tp = trim(model, speed, altitude, mass=mass)
    k = bk.coupling_gain(model, speed, altitude, tp.conditions["mass"]) if s.coupling else 0.0
    if s.coupling_gain is not None:
        k = s.coupling_gain
    S0 = loop.initial_state(tp)
    P = loop.parameters(tp, coupling_gain=k, law_constants=lc)
    seeds = list(seeds)
    G = _gain_columns(loop, P, gains, len(seeds))
    N = G.shape[1]
    if len(seeds) == 1 and N > 1:
        seeds = seeds * N
    Es = [loop.exogenous(duration, speed, altitude, speed_commands, altitude_commands, sd)
          for sd in seeds]
    n = Es[0].shape[1]
    fn = loop.run_fn(n)
    mapped = fn.map(N, parallel, workers) if parallel == "thread" else fn.map(N, parallel)
    t1 = time.perf_counter()
    S_end, R = call_numpy(mapped, S0, np.hstack(Es), G)
    wall = time.perf_counter() - t1
    S_end, R = np.array(S_end), np.array(R)
    nrec = R.shape[1] // N
    Rr = np.stack([R[:, j * nrec:(j + 1) * nrec] for j in range(N)], axis=1)
    ri = {n_: i for i, (n_, _) in enumerate(ROWS)}
    ix = {n_: i for i, n_ in enumerate(model.states)}
    pl = S_end[loop.slices["plant"], :]
    flags = S_end[loop.slices["flags"], :]
    if loop.engine:
        me = model.data.sections["mass"]["mass_empty"]
        fuel = Rr[ri["mass"], :, 0] - (me + pl[ix["m_fuel"]])
    else:  # no fuel model: the mass is constant
        fuel = np.zeros(N)
    return BatchSummary(
        seeds=np.asarray(seeds), peak_speed_deviation=S_end[loop.slices["peak"], :][0],
        fuel_burned=fuel,
        speed_std=Rr[ri["V"]].std(axis=1), altitude_std=Rr[ri["h"]].std(axis=1),
        final_speed=pl[ix["V"]], final_altitude=pl[ix["h"]], wall_seconds=wall,
        duration=n * s.dt,
        status=np.where(flags[0] > 0.5, "diverged", "converged").astype(object),
        speed_gains=_gains_of(loop, G, "pid_V"), altitude_gains=_gains_of(loop, G, "pid_h"))


def _gain_columns(loop: ClosedLoop, P: np.ndarray, gains: Sequence | None,
                  n_seeds: int) -> np.ndarray:
    """The parameter vector ``P`` as one column per run, with each run's gains."""
    if gains is None:
        return np.tile(np.asarray(P, float)[:, None], (1, n_seeds))
    gains = list(gains)
    if not gains or (n_seeds != 1 and len(gains) not in (1, n_seeds)):
        raise InputError(f"gains: {len(gains)} sets for {n_seeds} seeds; give one set, one "
                         "per seed, or a single seed")
    N = max(n_seeds, len(gains))
    if len(gains) == 1:
        gains = gains * N
    names = loop.param_names
    cols = np.tile(np.asarray(P, float)[:, None], (1, N))
    for j, g in enumerate(gains):
        try:
            gV, gh = (tuple(float(v) for v in part) for part in g)
        except (TypeError, ValueError):
            raise InputError(f"gains[{j}] = {g!r}: give ((kp, ki, kd), (kp, ki, kd)) "
                             "for the airspeed and altitude loops") from None
        for key, three in (("pid_V", gV), ("pid_h", gh)):
            if len(three) != 3 or not all(math.isfinite(v) for v in three):
                raise InputError(f"gains[{j}] {key}: {three!r} must be three finite "
                                 "numbers (kp, ki, kd)")
            lo = cols[names.index(key + ":u_min"), j]
            hi = cols[names.index(key + ":u_max"), j]
            vals = bk.pid_params(*three, loop.s.dt, u_min=lo, u_max=hi)
            for pn, v in zip(loop.blocks[key].params, vals):
                cols[names.index(f"{key}:{pn}"), j] = v
    return cols


def _gains_of(loop: ClosedLoop, G: np.ndarray, key: str) -> np.ndarray:
    """``(N, 3)`` gains ``kp, ki, kd`` of block ``key`` in the parameter columns."""
    names = loop.param_names
    return np.array([G[names.index(f"{key}:{n}")] for n in ("kp", "ki", "kd")]).T
