"""The trim problem: a model's trim equations for one choice of fixed and free variables.

The trim equations are the model's own dynamics ``f(x, u, p)`` with the rates that must
vanish set to zero, plus the kinematic conditions of the manoeuvre::

    dV/dt = 0,  dalpha/dt = 0,  dq/dt = 0,  (domega/dt = 0 with the engine)
    theta - alpha - gamma = 0
    q - q_c = 0,   q_c = 0 (straight flight) or g (n - cos(gamma))/V (pull-up at load factor n)

:class:`TrimProblem` builds them once as CasADi Functions of the unknowns ``z`` and the
conditions ``c`` (one column per point), with the Newton step on their exact Jacobian
(:mod:`trimopt.steady.newton`) and a starting guess from a steady lift balance.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from trimopt.errors import InputError
from trimopt.model import Model
from trimopt.results import RAD_TO_DEG
from trimopt.steady.newton import newton_functions, newton_unrolled

__all__ = ["CONDITIONS", "TrimProblem", "check_aircraft", "check_number", "engine_guess",
           "jit_compile",
           "jit_options",
           "validate_conditions"]

CONDITIONS = ("altitude", "gamma", "load_factor", "mass")
"""Per-point conditions of every trim problem, in the order of the condition vector."""


def check_aircraft(model: Any) -> None:
    """Refuse anything but a longitudinal aircraft :class:`~trimopt.model.Model`.

    Parameters
    ----------
    model : object
        What the caller passed as the model.

    Raises
    ------
    InputError
        Naming the model and what trim needs (for example the NACA 0012 airfoil model of
        the unsteady-loads analysis cannot be trimmed).
    """
    ok = isinstance(model, Model) and {"V", "alpha", "q", "theta"} <= set(model.states) \
        and "mass" in model.bounds
    if not ok:
        name = getattr(model, "name", type(model).__name__)
        raise InputError(f"model {name!r} is not a longitudinal aircraft model "
                         f"({type(model).__name__}): trim needs one with states V, alpha, q, "
                         "theta, e.g. aerosonde or aerosonde-adaptive")


class TrimEquations:
    """What the longitudinal and the 6-DOF trim problems share.

    The subclasses (:class:`TrimProblem`,
    :class:`~trimopt.steady.six_dof_problem.SixDofTrimProblem`) set ``model``,
    ``variables``, ``fixed``, ``unknowns`` and ``params`` and write their own equations
    and kinematics; this class adds ``cond_names``, ``g0`` and ``m_empty`` and turns those
    into the CasADi Functions, the condition vectors, the model vectors and the lift
    balance of the starting guess, so both are solved by the one Newton and judged by the
    one status logic.
    """

    model: Model
    variables: list
    fixed: list
    unknowns: list
    params: dict
    g0: float
    m_empty: float

    def _symbols(self) -> tuple:
        """The condition names, ``g`` and the empty mass; the symbols ``z`` (unknowns)
        and ``c`` (conditions) and the trim variables ``w`` in them."""
        self.cond_names = list(CONDITIONS) + [f"fixed:{n}" for n in self.fixed]
        self.g0 = self.model.data.sections["environment"]["g"]
        self.m_empty = self.model.data.sections["mass"]["mass_empty"]
        z = ca.SX.sym("z", len(self.unknowns))
        c = ca.SX.sym("c", len(self.cond_names))
        return z, c, self._assemble(z, c)

    def _functions(self, z, c, eqs, xup, name: str) -> None:
        """Residual, model-vector and Newton-step Functions of the equations ``eqs``."""
        F = ca.vertcat(*eqs)
        self.n_eq = F.numel()
        self.residual_fn = ca.Function(f"{name}_residual", [z, c], [F], ["z", "c"], ["F"])
        self.z_sym, self.c_sym, self.F_sym = z, c, F
        self.xup_fn = ca.Function(f"{name}_xup", [z, c], list(xup), ["z", "c"],
                                  ["x", "u", "p"])
        if len(self.unknowns) == self.n_eq:
            self.step_fn, _ = newton_functions(F, z, c, name=name)
        else:
            self.step_fn = None

    def batch_fn(self, iterations: int = 6, jit: bool | None = None) -> ca.Function:
        """One Function doing ``iterations`` Newton steps and evaluating the answer.

        Parameters
        ----------
        iterations : int
            Newton steps unrolled into the Function.
        jit : bool, optional
            JIT-compile it (default: when a C compiler is found); compiled once per
            problem and cached, so tables then cost the compiled arithmetic only.

        Returns
        -------
        casadi.Function
            ``(z0, c) -> (z, F, x, u, p, xdot, y, norms)`` where ``norms[k]`` is the
            largest residual after ``k`` steps (to count iterations).

        Raises
        ------
        InputError
            If the problem is not square.
        """
        key = (iterations, jit)
        cache = self.__dict__.setdefault("_batch_cache", {})
        if key in cache:
            return cache[key]
        if self.step_fn is None:
            raise InputError("a batch Newton solve needs as many unknowns as equations")
        z0, c = self.z_sym, self.c_sym
        z, F, norms = newton_unrolled(self.F_sym, self.z_sym, self.c_sym, z0, c, iterations)
        x, u, p = self.xup_fn(z, c)
        m = self.model
        outs = [z, F, x, u, p, m.f(x, u, p), m.g(x, u, p), norms]
        names = ["z", "F", "x", "u", "p", "xdot", "y", "norms"]
        if jit is None:
            jit = _compiler_available()
        fn = ca.Function("trim_batch", [z0, c], outs, ["z0", "c"], names)
        if jit:
            fn = jit_compile(fn)
        cache[key] = fn
        return fn

    # -- assembling model vectors from trim variables ---------------------------------
    def _assemble(self, z, c) -> dict:
        w = {name: z[i] for i, name in enumerate(self.unknowns)}
        for j, name in enumerate(self.fixed):
            w[name] = c[len(CONDITIONS) + j]
        return w

    def _vectors(self, w, c, kinematic: Mapping[str, Any]):
        """``x, u, p`` from the trim variables ``w``, the conditions ``c`` and the states
        the manoeuvre's kinematics give (``kinematic``); other parameters at ``params``
        or their nominal values."""
        m = self.model
        h, mass = c[0], c[3]
        xs = []
        for s in m.states:
            if s in w:
                xs.append(w[s])
            elif s in kinematic:
                xs.append(kinematic[s])
            elif s == "h":
                xs.append(h)
            elif s == "m_fuel":
                xs.append(mass - self.m_empty)
            else:
                raise AssertionError(s)
        us = [w[i] for i in m.inputs]
        ps = [mass if pn == "mass" else self.params.get(pn, m.nominal.get(pn, 0.0))
              for pn in m.params]
        return ca.vertcat(*xs), ca.vertcat(*us), ca.vertcat(*ps) if ps else ca.DM(0, 1)

    # -- conditions and guesses ---------------------------------------------------------
    def conditions(self, altitude: ArrayLike, gamma: ArrayLike, load_factor: ArrayLike,
                   mass: ArrayLike, fixed: Mapping[str, ArrayLike]) -> np.ndarray:
        """Condition vectors ``c``, one column per point; scalars and equal-length arrays
        broadcast.

        Parameters
        ----------
        altitude, gamma, load_factor, mass : float or array_like
            Altitude (m), flight-path angle (rad), load factor (-: of the pull-up, or of
            a turn given its load factor), mass (kg).
        fixed : dict
            Value(s) of every fixed trim variable (:attr:`fixed`), SI and rad.

        Returns
        -------
        ndarray (n_c, N)
            Rows in the order of :attr:`cond_names`.

        Raises
        ------
        InputError
            If a fixed variable has no value.
        """
        missing = [n for n in self.fixed if n not in fixed]
        if missing:
            raise InputError(f"fixed variable {missing[0]!r} needs a value")
        cols = [altitude, gamma, load_factor, mass] + [fixed[n] for n in self.fixed]
        arrs = np.broadcast_arrays(*[np.asarray(v, float) for v in cols])
        return np.vstack([a.ravel() for a in arrs])

    def _fixed_values(self, c: np.ndarray) -> tuple[dict, np.ndarray]:
        """Every trim variable (zero unless fixed) and the speed of each column of ``c``."""
        N = c.shape[1]
        w = {n: np.zeros(N) for n in self.variables}
        for j, name in enumerate(self.fixed):
            w[name] = np.asarray(c[len(CONDITIONS) + j], float)
        V = w["V"] if "V" in self.fixed else np.full(N, self.model.nominal["V"])
        return w, V

    def _lift_balance(self, c: np.ndarray, w: dict, V: np.ndarray, n: ArrayLike) -> tuple:
        """``qS, W, flap, CL, alpha, CD`` of a steady lift balance at load factor ``n``."""
        from trimopt.physics.atmosphere import isa

        m = self.model
        a = m.data.sections["aero"]
        geo = m.data.sections["geometry"]
        rho = isa(np.asarray(c[0], float))[2]
        qS = 0.5 * rho * V**2 * geo["S"]
        W = c[3] * self.g0
        flap = w["flap"] if "flap" in self.fixed else 0.0
        CL = W * n / qS
        alpha = (CL - a["CL0"] - m.constants["CLdf"] * flap) / a["CLa"]
        CD = a["CDmin"] + (CL - a["CLmind"]) ** 2 / (math.pi * a["osw"] * m.data.AR)
        return qS, W, flap, CL, alpha, CD


class TrimProblem(TrimEquations):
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
                 pullup: bool = False, free_gamma: bool = False) -> None:
        check_aircraft(model)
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
        self.params = {}
        z, c, w = self._symbols()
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
        self._functions(z, c, eqs, self._xup(w, c), "trim")

    def _xup(self, w, c):
        return self._vectors(w, c, {"x": 0})

    def guess(self, c: np.ndarray) -> np.ndarray:
        """A starting point for each column of ``c`` from a steady lift balance.

        Parameters
        ----------
        c : ndarray (n_c, N)
            Condition vectors (:meth:`conditions`).

        Returns
        -------
        ndarray (n_unknowns, N)
            Starting values of the unknowns, in the order of :attr:`unknowns`.
        """
        N = c.shape[1]
        w, V = self._fixed_values(c)
        qS, W, flap, CL, alpha, CD = self._lift_balance(c, w, V, c[2])
        guess = {"V": V, "alpha": alpha, "theta": alpha + c[1], "q": np.zeros(N),
                 "gamma": -CD / np.maximum(CL, 0.05),
                 "elevator": np.zeros(N), "flap": np.zeros(N) if "flap" not in self.fixed
                 else flap, "thrust": qS * CD + W * np.sin(c[1]),
                 "throttle": np.full(N, 0.6), "omega": np.full(N, 5000 * 2 * math.pi / 60)}
        if self.pullup:
            guess["q"] = self.g0 * (c[2] - np.cos(c[1])) / V
        if "omega" in self.unknowns:
            guess["omega"], guess["throttle"] = engine_guess(self.model, V, c[0],
                                                             guess["thrust"])
        return np.vstack([guess[n] for n in self.unknowns])


_ENGINE_GUESS: dict = {}  # id(model) -> (model, grids and Functions of engine_guess)


def _engine_guess_functions(model: Model) -> tuple:
    """The grids and the propeller and engine Functions of :func:`engine_guess`, built
    once per model (the tables' splines and two Functions cost ~15 ms; an OCP guesses
    four trims, the command line's three flap modes a dozen)."""
    hit = _ENGINE_GUESS.get(id(model))
    if hit is not None and hit[0] is model:
        return hit[1]
    from trimopt.physics.propulsion import piston_engine, propeller, propulsion_tables

    s = model.data.sections
    tab = propulsion_tables(s["propeller"], s["engine"])
    lo, hi = model.bounds["omega"]
    om_grid = np.linspace(lo, hi, 23)
    th_grid = np.linspace(0.0, 1.0, 21)
    Vs, om, th, rho_s, p_s, T_s = (ca.SX.sym(n) for n in ("V", "om", "th", "rho", "p", "T"))
    T_fn = ca.Function("prop", [Vs, om, rho_s], list(propeller(tab, Vs, om, rho_s)))
    P_fn = ca.Function("eng", [om, th, p_s, T_s], [piston_engine(tab, om, th, p_s, T_s)[0]])
    if len(_ENGINE_GUESS) > 16:
        _ENGINE_GUESS.clear()
    out = (om_grid, th_grid, T_fn, P_fn)
    _ENGINE_GUESS[id(model)] = (model, out)
    return out


def engine_guess(model: Model, V: ArrayLike, h: ArrayLike,
                 T_req: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Shaft speed giving the required thrust, then the throttle balancing the power.

    Each is picked on a grid for all points at once (Newton from a lift-balance guess
    alone can leave the engine tables).

    Parameters
    ----------
    model : Model
        An aircraft model with the AeroSim engine (``omega`` bounds, engine data).
    V, h, T_req : array_like
        Airspeed (m/s), altitude (m) and the thrust needed (N) of each point.

    Returns
    -------
    omega : ndarray
        Shaft speed of each point, rad/s.
    throttle : ndarray
        Throttle of each point.
    """
    from trimopt.physics.atmosphere import isa

    om_grid, th_grid, T_fn, P_fn = _engine_guess_functions(model)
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
    """CasADi Function options that JIT-compile with the system C compiler.

    The code goes into a private temporary folder (removed when the process exits),
    never into the working directory.

    Parameters
    ----------
    name : str
        ``jit_name`` of the generated code.

    Returns
    -------
    dict
        Options for :class:`casadi.Function`.
    """
    d = _jit_dir()
    return {"jit": True, "compiler": "shell", "jit_name": name, "jit_temp_suffix": True,
            "jit_cleanup": False,
            "jit_options": {"flags": ["-O1"], "verbose": False, "directory": d,
                            "cleanup": False}}


def _jit_dir() -> str:
    if not _JIT_DIR:
        import atexit
        import shutil
        import tempfile

        d = tempfile.mkdtemp(prefix="trimopt-jit-")
        atexit.register(shutil.rmtree, d, ignore_errors=True)
        _JIT_DIR.append(d)
    return _JIT_DIR[0]


def _compiler() -> str | None:
    import shutil

    return shutil.which("gcc") or shutil.which("cc")


def jit_compile(fn: ca.Function) -> ca.Function:
    """``fn`` compiled to native code with the system C compiler (as CasADi's JIT does).

    The C source is generated by CasADi and compiled in a child process that Python waits
    for, so Ctrl-C or SIGTERM reach Python (CasADi's own JIT runs the compiler through
    ``system()``, which ignores SIGINT in the caller and turns an interrupted compile into
    a compile error). A compiler killed by a signal is an interrupt, never a failed compile.

    Parameters
    ----------
    fn : casadi.Function
        The function to compile.

    Returns
    -------
    casadi.Function
        The compiled function (same inputs and outputs).

    Raises
    ------
    trimopt.interrupts.Interrupted
        If a signal arrived or killed the compiler.
    InputError
        If the compiler failed for another reason.
    """
    import os
    import signal
    import subprocess
    import uuid

    import trimopt.interrupts as interrupts

    cc = _compiler()
    if cc is None:
        raise InputError("no C compiler (gcc or cc) on PATH for the JIT")
    d = _jit_dir()
    base = f"{fn.name()}_{uuid.uuid4().hex[:8]}"
    cg = ca.CodeGenerator(f"{base}.c")
    cg.add(fn)
    cg.generate(d + os.sep)
    so = os.path.join(d, f"{base}.so")
    proc = subprocess.run([cc, "-O1", "-shared", "-fPIC", os.path.join(d, f"{base}.c"), "-o",
                           so], capture_output=True, text=True, check=False)
    interrupts.check()
    if proc.returncode < 0:
        sig = -proc.returncode
        raise interrupts.Interrupted(sig if sig in (signal.SIGINT, signal.SIGTERM)
                                     else signal.SIGINT)
    if proc.returncode != 0:
        raise InputError(f"the C compiler {cc} failed on the JIT code: "
                         + " ".join(proc.stderr.split())[:200])
    return ca.external(fn.name(), so)


def _compiler_available() -> bool:
    """Whether the JIT can compile here (a C compiler on PATH, tried once).

    Only a failing compiler means "no JIT": an interrupt (``KeyboardInterrupt``, a
    compiler killed by SIGINT or SIGTERM) propagates.
    """
    if not _COMPILER:
        ok = _compiler() is not None
        if ok:
            try:
                xs = ca.SX.sym("x")
                f = jit_compile(ca.Function("jit_probe", [xs], [2 * xs]))
                ok = float(f(1.5)) == 3.0
            except (InputError, RuntimeError, OSError):  # compiler broken: do not JIT
                ok = False
        _COMPILER.append(ok)
    return _COMPILER[0]


def check_number(name: str, value: object, unit: str = "-") -> None:
    """Refuse an argument that is not one real number (``None`` passes: not given).

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        What was given.
    unit : str
        Its unit, for the message.

    Raises
    ------
    InputError
        For a string, a bool, a list or array of more than one value, a complex number.
    """
    if value is None:
        return
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_))
    if not ok and isinstance(value, np.ndarray) and value.shape == () and \
            np.issubdtype(value.dtype, np.number) and not np.iscomplexobj(value):
        ok = True
    if not ok:
        what = (f"a string ({value!r})" if isinstance(value, str)
                else f"a sequence of {len(value)} values" if hasattr(value, "__len__")
                else f"{type(value).__name__} {value!r}")
        raise InputError(f"{name} must be one real number in {unit}, not {what}")


def validate_conditions(model: Model, speed: float | None, altitude: float, gamma: float,
                        load_factor: float | None, mass: float) -> None:
    """Refuse a flight condition outside what the model accepts.

    Parameters
    ----------
    model : Model
        The aircraft model (its mass bounds).
    speed : float or None
        Airspeed, m/s (``None``: free, not checked).
    altitude : float
        Altitude, m (within the atmosphere model's range).
    gamma : float
        Flight-path angle, rad, in (-pi/2, pi/2).
    load_factor : float or None
        Load factor in (0, 10] (``None``: straight flight).
    mass : float
        Mass, kg, between empty and gross.

    Raises
    ------
    InputError
        Naming the condition, its value and the allowed range (or the model, when it is
        not an aircraft model).
    """
    check_aircraft(model)
    from trimopt.physics.atmosphere import ALTITUDE_RANGE

    for name, v, unit in (("speed", speed, "m/s"), ("altitude", altitude, "m"),
                          ("gamma", gamma, "rad"), ("load_factor", load_factor, "-"),
                          ("mass", mass, "kg")):
        check_number(name, v, unit)
    if speed is not None and not (np.isfinite(speed) and speed > 0):
        raise InputError(f"speed = {speed} m/s: the airspeed must be a positive number")
    if not (ALTITUDE_RANGE[0] <= altitude <= ALTITUDE_RANGE[1]):
        raise InputError(f"altitude = {altitude} m is outside the atmosphere model's range "
                         f"[{ALTITUDE_RANGE[0]:g}, {ALTITUDE_RANGE[1]:g}] m")
    if not (-math.pi / 2 < gamma < math.pi / 2):
        raise InputError(f"gamma = {gamma * RAD_TO_DEG:g} deg: the flight-path angle must lie in "
                         "(-90, 90) deg")
    if load_factor is not None and not (0 < load_factor <= 10):
        raise InputError(f"load_factor = {load_factor}: allowed range is (0, 10]")
    lo, hi = model.bounds["mass"]
    if not (lo <= mass <= hi):
        raise InputError(f"mass = {mass} kg is outside the model's range [{lo:g}, {hi:g}] kg "
                         "(empty to gross)")
