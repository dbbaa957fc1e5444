"""Discrete-time control blocks, each a small CasADi Function with its own sample time.

Every block is a :class:`Block`: a Function ``(x, u, p, hit) -> (x_next, y)`` where ``x``
holds the block's internal state *and its last output*, ``u`` its inputs, ``p`` its
parameters (gains, limits: symbolic or numeric, so a whole closed loop can be mapped over
gains) and ``hit`` is 1 at the block's sample instants ``offset + k ts`` and 0 in between
(the block then holds its state and output: a zero-order hold). The simulation
(:mod:`trimopt.closed_loop.simulation`) runs all blocks on one base clock and computes
``hit`` from each block's own ``ts`` and ``offset``.

Blocks (thesis Figs. 4.4-4.7 and what they need):

- :func:`pid`: PID ``u = sat(ff + kp e + I + D)``, ``e = r - y``; the integral by forward
  Euler, the derivative on the *measurement* (no kick on a command step) through a
  first-order filter ``kd s/(tf s + 1)`` discretised by backward Euler. Anti-windup by
  **back-calculation**: ``I_{k+1} = I_k + ts (ki e_k + kb (u_sat - u_unsat))`` (Astrom &
  Hagglund, *Advanced PID Control*, Sec. 3.5), so the integrator stops growing while
  the output is saturated; ``kb = 0`` switches it off.
- :func:`proportional`: ``u = sat(ff + kp (r - y))`` (the thesis's altitude hold).
- :func:`rate_limiter`: ``y_k = y_{k-1} + clip(u_k - y_{k-1}, -R ts, R ts)``.
- :func:`saturation`: ``clip(u, lo, hi)``.
- :func:`sample_hold`: ``y = u`` at its instants (the flap actuation period), held between.
- :func:`moving_average`: mean of the last ``n = window/ts`` samples (the thesis's 30 s
  window of the aircraft CL), a shift register prefilled with the initial value.
- :func:`enable_switch`: ``u_off`` before ``t_on``, ``u_on`` from then on.
- :func:`flap_law`: the automated cruise-flap law, thesis Eq. 4.1,
  ``flap = (CL - CL_ideal0)/(2 sin theta_f)``.
- :func:`schedule_law`: a flap schedule (flap against averaged CL or speed), piecewise
  linear, clamped at its ends: the optimum of :func:`trimopt.flap_schedule` in the loop.
- :func:`coupling`: the flap-to-elevator coupling ``k (flap - flap0)`` (thesis Fig. 4.7),
  with :func:`coupling_gain` deriving ``k`` from trim.

The lateral-directional controller (the thesis's third controller, keeping symmetric
flight while the flap moves), for a 6-DOF plant:

- :func:`heading_hold`: the bank command ``phi_cmd = clip(k_psi wrap(psi_cmd - psi),
  -phi_max, phi_max)`` with the heading error wrapped to (-pi, pi];
- the bank hold is a :func:`pid` on ``phi`` driving the aileron (negative gains:
  AeroSim's positive aileron rolls left wing down);
- :func:`yaw_damper`: ``rudder = sat(ff + k_r r_w)`` with ``r_w`` the yaw rate through
  the washout ``tau s/(tau s + 1)`` (backward Euler, so a steady turn rate is not
  opposed); positive ``k_r`` adds yaw damping (positive rudder yaws the nose left);
- the sideslip hold is a :func:`pid` on ``beta`` (reference 0) driving the rudder;
- :func:`washout`: the high-pass filter alone.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from trimopt.errors import InputError
from trimopt.physics.thin_airfoil import cruise_flap_law

__all__ = [
    "Block",
    "coupling",
    "coupling_gain",
    "enable_switch",
    "flap_law",
    "heading_hold",
    "moving_average",
    "pid",
    "pid_params",
    "piecewise_linear",
    "proportional",
    "rate_limiter",
    "sample_hits",
    "sample_hold",
    "saturation",
    "schedule_law",
    "washout",
    "wrap_angle",
    "yaw_damper",
]


def _clip(v, lo, hi):
    return ca.fmin(ca.fmax(v, lo), hi)


def sample_hits(t: np.ndarray, ts: float, offset: float = 0.0) -> np.ndarray:
    """1.0 at the base-clock instants ``t`` that are sample instants ``offset + k ts``
    (``k >= 0``) of a block, 0.0 elsewhere.

    Parameters
    ----------
    t : ndarray
        Base-clock times (s), equally spaced.
    ts : float
        The block's sample time (s); 0 means every base tick.
    offset : float
        First sample instant (s).

    Returns
    -------
    ndarray
        Hit flags, one per entry of ``t``.
    """
    t = np.asarray(t, float)
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    k = np.rint((t - offset) / dt).astype(np.int64)  # base ticks since the first instant
    n = max(int(round(ts / dt)), 1) if ts > 0 else 1
    return ((k >= 0) & (k % n == 0)).astype(float)


@dataclass
class Block:
    """A discrete-time block ``(x, u, p, hit) -> (x_next, y)`` with its own sample time.

    Attributes
    ----------
    name : str
        Block name.
    ts : float
        Sample time (s); 0 runs it at every base tick.
    offset : float
        First sample instant (s).
    inputs, params : tuple of str
        Names of the entries of ``u`` and ``p``.
    p0 : ndarray
        Default parameter values.
    x0 : ndarray
        Initial state (internal state, then the held output).
    ny : int
        Number of outputs.
    fn : casadi.Function
        ``(x, u, p, hit) -> (x_next, y)``.
    """

    name: str
    ts: float
    offset: float
    inputs: tuple
    params: tuple
    p0: np.ndarray
    x0: np.ndarray
    ny: int
    fn: ca.Function = field(repr=False)

    @property
    def nx(self) -> int:
        """Length of the state (internal state plus held output)."""
        return int(self.x0.size)

    def initial(self, output: float | Sequence[float],
                internal: Sequence[float] | None = None) -> np.ndarray:
        """An initial state whose held output is ``output``.

        Parameters
        ----------
        output : float or sequence of float
            The held output at the start.
        internal : array_like, optional
            Internal state (default the block's ``x0``).

        Returns
        -------
        ndarray
            The state vector.
        """
        x = self.x0.copy()
        if internal is not None:
            x[: x.size - self.ny] = np.asarray(internal, float).ravel()
        x[x.size - self.ny:] = np.asarray(output, float).ravel()
        return x

    def run(self, u: np.ndarray, t: np.ndarray, p: Sequence[float] | None = None,
            x0: np.ndarray | None = None) -> np.ndarray:
        """Run the block alone over base-clock times ``t`` with inputs ``u`` (one column
        per time), numerically; for tests and plots.

        Parameters
        ----------
        u : ndarray (n_inputs, N)
            Inputs.
        t : ndarray (N,)
            Base-clock times.
        p : sequence of float, optional
            Parameters (default :attr:`p0`).
        x0 : ndarray, optional
            Initial state (default :attr:`x0`).

        Returns
        -------
        ndarray (ny, N)
            Outputs.
        """
        u = np.atleast_2d(np.asarray(u, float))
        hits = sample_hits(t, self.ts, self.offset)
        p = self.p0 if p is None else np.asarray(p, float)
        acc = self.fn.mapaccum(u.shape[1])
        _, y = acc(self.x0 if x0 is None else x0, u, np.tile(p[:, None], u.shape[1]),
                   hits[None, :])
        return np.array(y)


def _block(name: str, ts: float, offset: float, inputs, params, p0, x_int0, ny: int,
           law: Callable) -> Block:
    """Wrap ``law(x_int, u, p) -> (x_int_next, y)`` into the hit-aware block Function."""
    nxi = len(x_int0)
    x = ca.SX.sym("x", nxi + ny)
    u = ca.SX.sym("u", len(inputs))
    p = ca.SX.sym("p", len(params))
    hit = ca.SX.sym("hit")
    xi_next, y = law(x[:nxi], u, p)
    xi_next = ca.vertcat(*xi_next) if isinstance(xi_next, (list, tuple)) else xi_next
    y = ca.vertcat(*y) if isinstance(y, (list, tuple)) else y
    y_out = ca.if_else(hit > 0.5, y, x[nxi:])
    x_next = ca.vertcat(ca.if_else(hit > 0.5, xi_next, x[:nxi]) if nxi else ca.SX(0, 1),
                        y_out)
    fn = ca.Function(name, [x, u, p, hit], [x_next, y_out], ["x", "u", "p", "hit"],
                     ["x_next", "y"])
    x0 = np.r_[np.asarray(x_int0, float), np.zeros(ny)]
    if ts < 0 or not np.isfinite(ts):
        raise InputError(f"{name}: sample time ts = {ts} s must be finite and >= 0")
    return Block(name, float(ts), float(offset), tuple(inputs), tuple(params),
                 np.asarray(p0, float), x0, ny, fn)


def pid(kp: float, ki: float, kd: float, ts: float, *, u_min: float = -np.inf,
        u_max: float = np.inf, kb: float | None = None, tf: float | None = None,
        name: str = "pid") -> Block:
    """PID with output limits and back-calculation anti-windup (module docstring).

    Inputs ``r`` (reference), ``y`` (measurement), ``ff`` (feed-forward added to the
    output, e.g. the trim value); state ``I, y_prev, D`` and the held output.

    Parameters
    ----------
    kp, ki, kd : float
        Proportional, integral (1/s) and derivative (s) gains.
    ts : float
        Sample time (s).
    u_min, u_max : float
        Output limits.
    kb : float, optional
        Back-calculation gain (1/s); default ``1/Tt`` with the tracking time
        ``Tt = sqrt(Ti Td)`` (``Ti = kp/ki``, ``Td = kd/kp``) when all three gains are set,
        else ``ki/kp`` (``Tt = Ti``), and 0 for an integral-only controller (``kp = 0``,
        where ``Ti = 0``); 0 disables anti-windup.
    tf : float, optional
        Derivative filter time constant (s); default ``max(Td/10, 2 ts)``.
    name : str
        Block name.

    Returns
    -------
    Block
    """
    params = pid_params(kp, ki, kd, ts, u_min=u_min, u_max=u_max, kb=kb, tf=tf)

    def law(x, u, p):
        r, y, ff = u[0], u[1], u[2]
        kp_, ki_, kd_, kb_, tf_, lo, hi = (p[i] for i in range(7))
        integ, y_prev, D = x[0], x[1], x[2]
        e = r - y
        D_new = (tf_ * D - kd_ * (y - y_prev)) / (tf_ + ts)
        v = ff + kp_ * e + integ + D_new
        u_sat = _clip(v, lo, hi)
        I_new = integ + ts * (ki_ * e + kb_ * (u_sat - v))
        return [I_new, y, D_new], [u_sat]

    return _block(name, ts, 0.0, ("r", "y", "ff"),
                  ("kp", "ki", "kd", "kb", "tf", "u_min", "u_max"),
                  params, [0.0, 0.0, 0.0], 1, law)


def pid_params(kp: float, ki: float, kd: float, ts: float, *, u_min: float = -np.inf,
               u_max: float = np.inf, kb: float | None = None,
               tf: float | None = None) -> list[float]:
    """The parameter vector ``kp, ki, kd, kb, tf, u_min, u_max`` of a :func:`pid` block,
    with the defaults of ``kb`` and ``tf`` worked out from the gains (so a loop can be
    mapped over gains with the same parameters a block built with them has).

    Parameters
    ----------
    kp, ki, kd : float
        Gains.
    ts : float
        Sample time (s).
    u_min, u_max : float
        Output limits.
    kb, tf : float, optional
        Back-calculation gain and derivative filter time (defaults as :func:`pid`).

    Returns
    -------
    list of float
    """
    if kb is None:
        if kp and ki and kd:
            kb = 1.0 / np.sqrt((kp / ki) * (kd / kp))
        else:
            kb = ki / kp if kp else 0.0
    if tf is None:
        tf = max((kd / kp) / 10 if kp else 0.0, 2 * ts)
    return [float(v) for v in (kp, ki, kd, kb, tf, u_min, u_max)]


def proportional(kp: float, ts: float, *, u_min: float = -np.inf, u_max: float = np.inf,
                 name: str = "proportional") -> Block:
    """Proportional controller ``u = sat(ff + kp (r - y))`` (the thesis's altitude hold).

    Parameters
    ----------
    kp : float
        Gain.
    ts : float
        Sample time (s).
    u_min, u_max : float
        Output limits.
    name : str
        Block name.

    Returns
    -------
    Block
    """
    def law(x, u, p):
        return [], [_clip(u[2] + p[0] * (u[0] - u[1]), p[1], p[2])]

    return _block(name, ts, 0.0, ("r", "y", "ff"), ("kp", "u_min", "u_max"),
                  [kp, u_min, u_max], [], 1, law)


def rate_limiter(rate: float, ts: float, name: str = "rate_limiter") -> Block:
    """Rate limiter: the output moves towards the input by at most ``rate ts`` per sample.

    Parameters
    ----------
    rate : float
        Largest rate of change (units of the signal per s), > 0.
    ts : float
        Sample time (s).
    name : str
        Block name.

    Returns
    -------
    Block
        State ``y_prev`` and the held output: start it with ``initial(v, [v])``.
    """
    if not rate > 0:
        raise InputError(f"{name}: rate = {rate} must be > 0")

    def law(x, u, p):
        step = p[0] * ts
        y = x[0] + _clip(u[0] - x[0], -step, step)
        return [y], [y]

    return _block(name, ts, 0.0, ("u",), ("rate",), [rate], [0.0], 1, law)


def saturation(lo: float, hi: float, ts: float = 0.0, name: str = "saturation") -> Block:
    """Saturation ``clip(u, lo, hi)``.

    Parameters
    ----------
    lo, hi : float
        Limits, ``lo <= hi``.
    ts : float
        Sample time (s; 0 = every base tick).
    name : str
        Block name.

    Returns
    -------
    Block
    """
    if not lo <= hi:
        raise InputError(f"{name}: lower limit {lo} is above the upper limit {hi}")
    return _block(name, ts, 0.0, ("u",), ("lo", "hi"), [lo, hi], [], 1,
                  lambda x, u, p: ([], [_clip(u[0], p[0], p[1])]))


def sample_hold(period: float, offset: float = 0.0, name: str = "sample_hold") -> Block:
    """Sample-and-hold: ``y = u`` at ``offset + k period``, held in between (the flap
    actuation period of the thesis, Fig. 4.6 "trigger").

    Parameters
    ----------
    period : float
        Sample period (s), > 0.
    offset : float
        First sample instant (s), e.g. the flap switch-on time.
    name : str
        Block name.

    Returns
    -------
    Block
    """
    if not period > 0:
        raise InputError(f"{name}: period = {period} s must be > 0")
    return _block(name, period, offset, ("u",), (), [], [], 1, lambda x, u, p: ([], [u[0]]))


def moving_average(window: float, ts: float, name: str = "moving_average") -> Block:
    """Mean of the last ``n = round(window/ts)`` samples (thesis: 30 s of aircraft CL).

    Parameters
    ----------
    window : float
        Window length (s), at least one sample.
    ts : float
        Sample time of the buffer (s), > 0.
    name : str
        Block name.

    Returns
    -------
    Block
        State: the ``n`` samples (oldest first) and the held mean; start it with
        ``initial(v, [v] * n)`` (a buffer prefilled with the initial value).
    """
    if not ts > 0:
        raise InputError(f"{name}: sample time ts = {ts} s must be > 0")
    n = int(round(window / ts))
    if n < 1:
        raise InputError(f"{name}: window = {window} s is shorter than one sample ({ts} s)")

    def law(x, u, p):
        buf = ca.vertcat(x[1:], u[0]) if n > 1 else u[0]
        return [buf], [ca.sum1(buf) / n]

    return _block(name, ts, 0.0, ("u",), (), [], [0.0] * n, 1, law)


def enable_switch(t_on: float, name: str = "enable") -> Block:
    """``u_off`` before ``t_on``, ``u_on`` from ``t_on`` on (inputs ``u_off, u_on, t``).

    Parameters
    ----------
    t_on : float
        Switch-on time (s).
    name : str
        Block name.

    Returns
    -------
    Block
    """
    return _block(name, 0.0, 0.0, ("u_off", "u_on", "t"), ("t_on",), [t_on], [], 1,
                  lambda x, u, p: ([], [ca.if_else(u[2] >= p[0], u[1], u[0])]))


def flap_law(CL_ideal0: float, theta_f: float, name: str = "flap_law") -> Block:
    """The automated cruise-flap law, thesis Eq. 4.1: ``(CL - CL_ideal0)/(2 sin theta_f)``.

    Parameters
    ----------
    CL_ideal0 : float
        Ideal lift coefficient at zero flap.
    theta_f : float
        Hinge angle (rad) of the thin-airfoil flap, ``cos theta_f = 1 - 2 x_hinge/c``.
    name : str
        Block name.

    Returns
    -------
    Block
    """
    return _block(name, 0.0, 0.0, ("CL",), ("CL_ideal0", "theta_f"), [CL_ideal0, theta_f],
                  [], 1, lambda x, u, p: ([], [cruise_flap_law(u[0], p[0], p[1])]))


def piecewise_linear(s: Any, xs: Sequence[Any], ys: Sequence[Any]) -> Any:
    """Piecewise-linear interpolation through ``(xs, ys)``, clamped at both ends; works on
    floats and CasADi expressions alike (``xs`` and ``ys`` may be symbolic).

    Parameters
    ----------
    s : float or casadi expression
        Where to interpolate.
    xs, ys : sequence
        Knots (increasing) and values, same length >= 2.

    Returns
    -------
    float or casadi expression
        The interpolated value.
    """
    out = ys[0]
    for i in range(len(xs) - 1):
        slope = (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i])
        out = out + slope * (_clip(s, xs[i], xs[i + 1]) - xs[i])
    return out


def schedule_law(xs: Sequence[float], ys: Sequence[float], name: str = "schedule_law") -> Block:
    """A flap schedule ``flap(s)`` (``s`` = averaged CL or speed), piecewise linear and
    clamped: the optimal flap of :func:`trimopt.flap_schedule` as a controller.

    Parameters
    ----------
    xs : sequence of float
        Increasing knots (CL, or speed in m/s).
    ys : sequence of float
        Flap (rad) at the knots.
    name : str
        Block name.

    Returns
    -------
    Block
        Parameters ``x0..x{n-1}, y0..y{n-1}`` (so a batch may map over schedules).
    """
    xs = np.asarray(xs, float)
    ys = np.asarray(ys, float)
    if xs.size < 2 or xs.size != ys.size or np.any(np.diff(xs) <= 0):
        raise InputError(f"{name}: need >= 2 increasing knots and as many values "
                         f"(got {xs.size} knots, {ys.size} values)")
    n = xs.size
    names = tuple(f"x{i}" for i in range(n)) + tuple(f"y{i}" for i in range(n))

    def law(x, u, p):
        return [], [piecewise_linear(u[0], [p[i] for i in range(n)],
                                     [p[n + i] for i in range(n)])]

    return _block(name, 0.0, 0.0, ("s",), names, np.r_[xs, ys], [], 1, law)


def coupling(k: float, name: str = "coupling") -> Block:
    """Flap-to-elevator coupling ``k (flap - flap0)`` (thesis Fig. 4.7), inputs
    ``flap, flap0``.

    Parameters
    ----------
    k : float
        Elevator change per unit flap (rad/rad), see :func:`coupling_gain`.
    name : str
        Block name.

    Returns
    -------
    Block
    """
    return _block(name, 0.0, 0.0, ("flap", "flap0"), ("k",), [k], [], 1,
                  lambda x, u, p: ([], [p[0] * (u[0] - u[1])]))


def coupling_gain(model: Any, speed: float, altitude: float, mass: float,
                  flap: float = 0.0) -> float:
    """The elevator change per unit flap that keeps the aircraft trimmed at fixed speed,
    altitude and mass: ``d elevator / d flap`` of the trim, by the implicit-function
    theorem on the exact trim Jacobian (``dz/dflap = -F_z^-1 F_flap``).

    Parameters
    ----------
    model : Model
        Aircraft model.
    speed, altitude, mass : float
        Design point (m/s, m, kg).
    flap : float
        Flap at the design point (rad).

    Returns
    -------
    float
        Gain in rad of elevator per rad of flap.
    """
    from trimopt.steady.problem import TrimProblem
    from trimopt.steady.six_dof_problem import SixDofTrimProblem, is_six_dof
    from trimopt.steady.trimming import trim

    r = trim(model, speed, altitude, mass=mass, flap=flap)
    fixed = {"V": speed, "flap": flap}
    if is_six_dof(model):  # straight symmetric flight: no turn, no sideslip
        fixed = {"turn_rate": 0.0, "beta": 0.0, **fixed}
        tp = SixDofTrimProblem(model, fixed=tuple(fixed))
    else:
        tp = TrimProblem(model, fixed=("V", "flap"))
    z, c, F = tp.z_sym, tp.c_sym, tp.F_sym
    Fz = ca.Function("Fz", [z, c], [ca.jacobian(F, z), ca.jacobian(F, c)])
    zv = np.array([r.states[n] if n in r.states else r.inputs[n] for n in tp.unknowns])
    cv = tp.conditions(altitude, 0.0, 1.0, mass, fixed)[:, 0]
    Jz, Jc = (np.array(v) for v in Fz(zv, cv))
    dz = -np.linalg.solve(Jz, Jc[:, tp.cond_names.index("fixed:flap")])
    return float(dz[tp.unknowns.index("elevator")])


def wrap_angle(a: Any) -> Any:
    """An angle wrapped to (-pi, pi]: ``atan2(sin a, cos a)`` (floats or CasADi).

    Parameters
    ----------
    a : float or casadi expression
        Angle (rad).

    Returns
    -------
    float or casadi expression
        The same direction in (-pi, pi].
    """
    return ca.atan2(ca.sin(a), ca.cos(a))


def heading_hold(k_psi: float, phi_max: float, ts: float = 0.0,
                 name: str = "heading_hold") -> Block:
    """Heading hold: the bank command ``clip(k_psi wrap(psi_cmd - psi), -phi_max,
    phi_max)`` (inputs ``psi_cmd, psi``), the outer loop of the bank hold.

    A coordinated turn at bank ``phi`` turns at ``g tan(phi)/V``, so the heading error
    decays at about ``k_psi g/V`` (1/s) while the bank is not limited.

    Parameters
    ----------
    k_psi : float
        Bank per heading error (rad/rad), >= 0.
    phi_max : float
        Largest commanded bank (rad), in (0, pi/2).
    ts : float
        Sample time (s; 0 = every base tick).
    name : str
        Block name.

    Returns
    -------
    Block
    """
    if not (k_psi >= 0 and np.isfinite(k_psi)):
        raise InputError(f"{name}: k_psi = {k_psi} must be a finite number >= 0")
    if not 0 < phi_max < np.pi / 2:
        raise InputError(f"{name}: phi_max = {phi_max} rad must lie in (0, pi/2)")

    def law(x, u, p):
        return [], [_clip(p[0] * wrap_angle(u[0] - u[1]), -p[1], p[1])]

    return _block(name, ts, 0.0, ("psi_cmd", "psi"), ("k_psi", "phi_max"), [k_psi, phi_max],
                  [], 1, law)


def _washout_step(x_prev_u, x_prev_y, u, tau, ts):
    """Backward-Euler washout ``tau s/(tau s + 1)``: ``y_k = tau/(tau + ts) (y_{k-1} +
    u_k - u_{k-1})``."""
    return tau / (tau + ts) * (x_prev_y + u - x_prev_u)


def washout(tau: float, ts: float, name: str = "washout") -> Block:
    """Washout (high-pass) filter ``tau s/(tau s + 1)`` discretised by backward Euler:
    ``y_k = tau/(tau + ts) (y_{k-1} + u_k - u_{k-1})``.

    A constant input is washed out with the time constant ``tau``: after a step of
    size 1 the output is ``(tau/(tau + ts))^(k+1)`` at sample ``k``.

    Parameters
    ----------
    tau : float
        Time constant (s), > 0.
    ts : float
        Sample time (s), > 0.
    name : str
        Block name.

    Returns
    -------
    Block
        State ``u_prev, y_prev`` and the held output: start it with
        ``initial(0.0, [u0, 0.0])`` (no transient from the initial input ``u0``).
    """
    if not (tau > 0 and np.isfinite(tau)):
        raise InputError(f"{name}: tau = {tau} s must be > 0")
    if not ts > 0:
        raise InputError(f"{name}: sample time ts = {ts} s must be > 0")

    def law(x, u, p):
        y = _washout_step(x[0], x[1], u[0], p[0], ts)
        return [u[0], y], [y]

    return _block(name, ts, 0.0, ("u",), ("tau",), [tau], [0.0, 0.0], 1, law)


def yaw_damper(k_r: float, tau: float, ts: float, *, u_min: float = -np.inf,
               u_max: float = np.inf, name: str = "yaw_damper") -> Block:
    """Yaw damper: ``rudder = sat(ff + k_r r_w)``, ``r_w`` the yaw rate through the
    washout of :func:`washout` (inputs ``r, ff``).

    Parameters
    ----------
    k_r : float
        Rudder per washed-out yaw rate (rad per rad/s); positive damps the yaw of an
        AeroSim-convention aircraft (positive rudder yaws the nose left).
    tau : float
        Washout time constant (s), > 0.
    ts : float
        Sample time (s), > 0.
    u_min, u_max : float
        Rudder limits (rad).
    name : str
        Block name.

    Returns
    -------
    Block
        State ``r_prev, r_w`` and the held rudder: start it with
        ``initial(ff, [r0, 0.0])``.
    """
    if not (tau > 0 and np.isfinite(tau)):
        raise InputError(f"{name}: tau = {tau} s must be > 0")
    if not ts > 0:
        raise InputError(f"{name}: sample time ts = {ts} s must be > 0")

    def law(x, u, p):
        rw = _washout_step(x[0], x[1], u[0], p[1], ts)
        return [u[0], rw], [_clip(u[1] + p[0] * rw, p[2], p[3])]

    return _block(name, ts, 0.0, ("r", "ff"), ("k_r", "tau", "u_min", "u_max"),
                  [k_r, tau, u_min, u_max], [0.0, 0.0], 1, law)
