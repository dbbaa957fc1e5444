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

The pieces: :mod:`~trimopt.optimal.schedule_nlp` (the NLP and its scales),
:mod:`~trimopt.optimal.schedule_references` (zero-flap and Eq. 4.1 trims, the dense scan;
the law's trims themselves are steady trims, :mod:`trimopt.steady.flap_law`) and
:mod:`~trimopt.optimal.schedule_result` (:class:`FlapSchedule`); this module runs the sweep
and re-exports the public names.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from trimopt.errors import InputError
from trimopt.model import Model
from trimopt.optimal import hq_constraints as sc
from trimopt.physics.atmosphere import ALTITUDE_RANGE
from trimopt.results import RAD_TO_DEG, ipopt_status
from trimopt.steady.optimum import OBJECTIVES
from trimopt.optimal.schedule_nlp import ScheduleNLP, mode_scales, objective_scale  # noqa: F401
from trimopt.optimal.schedule_references import (_dense_scan, _drag_parts, _law_references,
                                                 _objective_values, _zero_flap_trims)
from trimopt.optimal.schedule_result import FlapSchedule
from trimopt.steady.flap_law import law_constants, law_trim

__all__ = [
    "OBJECTIVES",
    "FlapSchedule",
    "ScheduleNLP",
    "flap_schedule",
    "law_constants",
    "optimal_flap",
    "law_trim",
    "mode_scales",
]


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
                  chunk_size: int | None = None, band: bool = False,
                  compile: bool | None = None) -> FlapSchedule:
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
    band : bool
        Also solve the sweep at the low and high ends of the polar's declared uncertainty
        (:func:`trimopt.physics.longitudinal.polar_band_models`) and report the savings'
        band (``band_saving_zero_pct``, ``band_saving_law_pct``); triples the work.
    compile : bool or None
        Trim the references (zero flap, Eq. 4.1 law, dense scan) with the batch engine's
        native code, compiled once through the cache (None: when a C compiler exists;
        False or ``TRIMOPT_NO_COMPILE=1``: the CasADi virtual machine, the same numbers).

    Returns
    -------
    FlapSchedule
        One row per speed, with statuses, references and modes.

    Examples
    --------
    >>> from trimopt import load_model
    >>> import numpy as np
    >>> from trimopt.results import format_number
    >>> s = flap_schedule(load_model("aerosonde-adaptive"), [25.0, 30.0], 200.0, mass=11.0)
    >>> s.status
    ['converged', 'converged']
    >>> [format_number(f) for f in np.degrees(s.flap)]  # optimal flap, deg
    ['2.651', '-1.737']
    >>> [format_number(p) for p in s.saving_zero_pct]  # drag saved against zero flap, %
    ['0.461', '2.304']
    """
    if executor is not None or chunk_size is not None:
        from trimopt.sweeps.chunked import schedule_chunks

        if nlp is not None:
            raise InputError("nlp: a compiled NLP cannot be shipped to workers; leave it out")
        return schedule_chunks(flap_schedule, model, speed, altitude, executor=executor,
                               chunk_size=chunk_size, mass=mass, gamma=gamma,
                               objective=objective, stability=stability,
                               flap_bounds=flap_bounds, scan=scan, tol=tol, band=band,
                               compile=compile)
    V, M, stability = _checked_conditions(model, speed, altitude, mass, gamma, stability,
                                          flap_bounds)
    if nlp is None:
        nlp = ScheduleNLP(model, objective, stability=stability, flap_bounds=flap_bounds,
                          tol=tol)
    output, tp = nlp.output, nlp.problem
    C = tp.conditions(altitude, gamma, 1.0, M, {"V": V})
    frange = flap_bounds or model.bounds["flap"]
    zero = _zero_flap_trims(model, altitude, gamma, M, V, output, compile)
    flap_law, value_law, parts_law = _law_references(model, tp, C, zero, altitude, gamma, M,
                                                     V, output, frange, compile)
    t0 = time.perf_counter()
    sweep = _solve_sweep(nlp, C, zero, progress)
    solve_seconds = time.perf_counter() - t0
    Z = sweep["W"][:nlp.nz]
    residual = _recheck(nlp, tp, Z, C, sweep, zero["value"], frange)
    scan_flap, scan_value = (_dense_scan(model, zero["plan"], zero["z"], altitude, gamma, M,
                                         V, output, frange, scan)
                             if scan else (np.full(V.size, np.nan), np.full(V.size, np.nan)))
    sched = _assemble(model, nlp, V, M, altitude, gamma, Z, C, sweep, residual, zero["value"],
                      flap_law, value_law, scan_flap, scan_value, stability, solve_seconds)
    sched.drag_parts_zero, sched.drag_parts_law = zero["parts"], parts_law
    sched.active_zero = zero["active"]
    if band:
        _add_band(sched, model, V, altitude, M, gamma, objective, stability, flap_bounds,
                  tol, compile)
    return sched


def optimal_flap(model: Model, speed: Sequence[float] | float, altitude: float = 0.0, *,
                 mass: float | Sequence[float] | None = None, objective: str = "drag",
                 tol: float = 1e-10, nlp: ScheduleNLP | None = None,
                 compile: bool | None = None) -> tuple[np.ndarray, list[str]]:
    """The optimal flap at each speed, without the references a schedule reports.

    The same sweep as :func:`flap_schedule` (straight level flight, no handling-quality
    constraints, the model's flap bounds): cold starts from the zero-flap trims, warm
    starts along the speeds, both elevator branches, the trim re-check; so the same flap
    and status, bit for bit. The Eq. 4.1 references, the scan and the result's modes and
    drag parts are left out: what an OCP needs for its initial and final trims.

    Parameters
    ----------
    model : Model
        Longitudinal aircraft model.
    speed : float or sequence of float
        Airspeeds in m/s (solved in this order).
    altitude : float
        Altitude in m (ISA).
    mass : float or sequence, optional
        Mass in kg per point (default the model's).
    objective : {"drag", "thrust", "fuel"}
        What the flap minimises.
    tol : float
        Ipopt tolerance.
    nlp : ScheduleNLP, optional
        The NLP to reuse (built for this model and objective, default flap bounds).
    compile : bool, optional
        Zero-flap trims on the compiled batch engine (default: when a compiler exists).

    Returns
    -------
    flap : ndarray
        Optimal flap in rad per speed.
    status : list of str
        ``converged``, ``local optimum`` or ``not converged`` per speed, as
        :attr:`FlapSchedule.status`.
    """
    V, M, _ = _checked_conditions(model, speed, altitude, mass, 0.0, None, None)
    if nlp is None:
        nlp = ScheduleNLP(model, objective, tol=tol)
    tp = nlp.problem
    C = tp.conditions(altitude, 0.0, 1.0, M, {"V": V})
    zero = _zero_flap_trims(model, altitude, 0.0, M, V, nlp.output, compile)
    sweep = _solve_sweep(nlp, C, zero)
    Z = sweep["W"][:nlp.nz]
    _recheck(nlp, tp, Z, C, sweep, zero["value"], model.bounds["flap"])
    return Z[tp.unknowns.index("flap")].copy(), list(sweep["status"])


def _add_band(sched, model, V, altitude, M, gamma, objective, stability, flap_bounds, tol,
              compile=None):
    """The savings at the ends of the polar's declared uncertainty (``polar_band_models``):
    the same sweep with the low and high model, without its scan."""
    from trimopt.physics.longitudinal import polar_band_models

    band = polar_band_models(model)
    if not band:
        sched.band_source = ("point value: the polar's total does not depend on an "
                             "uncertain split")
        sched.band_saving_zero_pct = np.c_[sched.saving_zero_pct, sched.saving_zero_pct]
        sched.band_saving_law_pct = np.c_[sched.saving_law_pct, sched.saving_law_pct]
        return
    ends = {k: flap_schedule(m, V, altitude, mass=M, gamma=gamma, objective=objective,
                             stability=stability, flap_bounds=flap_bounds, scan=0, tol=tol,
                             compile=compile)
            for k, m in band.items()}
    lo, hi = model.data.sections["span_loading"]["e_span_band"]
    sched.band_source = f"span efficiency e_span {lo:g} (low) / {hi:g} (high) of [span_loading]"
    for attr, key in (("band_saving_zero_pct", "saving_zero_pct"),
                      ("band_saving_law_pct", "saving_law_pct")):
        both = np.c_[getattr(ends["low"], key), getattr(ends["high"], key)]
        setattr(sched, attr, np.c_[np.min(both, axis=1), np.max(both, axis=1)])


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
        drag_parts=_drag_parts(model, Y),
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
        units=dict(model.units), notes=_section_notes(model, out("CL"), Z[zi["flap"]], V,
                                                      altitude))


def _section_notes(model: Model, CL: np.ndarray, flap: np.ndarray, V: np.ndarray,
                   altitude: float) -> list:
    """Per point, the notes of a section-polar increment that is not to be trusted."""
    from trimopt.physics.section_polar import model_point_notes

    data = getattr(model, "data", None)
    return [model_point_notes(data, c, f, v, altitude)
            if np.all(np.isfinite([c, f, v])) else []
            for c, f, v in zip(CL, flap, V)]
