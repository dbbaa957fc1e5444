"""Gains of the airspeed PID (elevator) and the altitude loop (throttle), designed on the
linear model at the design point and checked across the speed range.

The plant is :func:`trimopt.linearize` of the engine model at the trim, states
``V, alpha, q, theta, h, omega``, inputs ``elevator, throttle``, outputs ``V, h``. The
controllers are the continuous equivalents of the discrete blocks (the 100 Hz loop is
~100x faster than the fastest closed-loop pole, so the continuous design carries over;
the simulation checks it)::

    C_V(s) = kp + ki/s + kd s/(tf s + 1)          e = V_cmd - V  -> elevator
    C_h(s) = kp + ki/s (+ kd s/(tf s + 1))        e = h_cmd - h  -> throttle

Margins are loop-at-a-time (python-control ``stability_margins``): the loop broken at
the elevator with the altitude loop closed, and at the throttle with the airspeed loop
closed. :func:`design_gains` searches a grid for the gains with the fastest slowest
closed-loop pole among those with both gain margins >= 6 dB, both phase margins >= 45 deg
and closed-loop damping >= 0.3 (every pole), and :func:`check_gains` re-evaluates a set of
gains at each speed of a range (22-38 m/s by default).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from trimopt.errors import InputError
from trimopt.results import Result, TabularResult

__all__ = [
    "REQUIREMENTS",
    "GainCheck",
    "GainReport",
    "check_gains",
    "design_gains",
    "loop_analysis",
    "loop_plant",
    "pid_tf",
]

#: design requirements (gain margin dB, phase margin deg, closed-loop damping)
REQUIREMENTS = {"gm_dB": 6.0, "pm_deg": 45.0, "zeta": 0.3}


def loop_plant(model: Any, speed: float, altitude: float, mass: float) -> Any:
    """Linear plant ``(elevator, throttle) -> (V, h)`` at a trim point.

    Parameters
    ----------
    model : Model
        Engine model.
    speed, altitude, mass : float
        Design point (m/s, m, kg).

    Returns
    -------
    control.StateSpace
    """
    from trimopt.linear.linearization import linearize
    from trimopt.steady.trimming import trim

    r = trim(model, speed, altitude, mass=mass)
    lin = linearize(model, r, states="V,alpha,q,theta,h,omega", inputs="elevator,throttle",
                    outputs="V,h")
    return lin.to_statespace()


def pid_tf(kp: float, ki: float, kd: float, tf: float | None = None) -> Any:
    """``kp + ki/s + kd s/(tf s + 1)`` as a python-control transfer function.

    Parameters
    ----------
    kp, ki, kd : float
        Gains.
    tf : float, optional
        Derivative filter time constant (s); default ``max(kd/kp/10, 0.02)`` as the
        discrete block.

    Returns
    -------
    control.TransferFunction
    """
    import control as ct

    if tf is None:
        tf = max((kd / kp) / 10 if kp else 0.0, 0.02)
    s = ct.tf("s")
    C = kp + ki / s if ki else ct.tf([kp], [1])
    if kd:
        C = C + kd * s / (tf * s + 1)
    return C


@dataclass
class GainReport(Result):
    """Margins and closed-loop poles of one set of gains at one design point.

    Attributes
    ----------
    speed : float
        Design airspeed (m/s).
    speed_gains, altitude_gains : tuple
        ``(kp, ki, kd)`` of each loop.
    gm_speed_dB, pm_speed_deg, wc_speed : float
        Gain margin, phase margin and crossover (rad/s) of the airspeed loop.
    gm_alt_dB, pm_alt_deg, wc_alt : float
        The same for the altitude loop.
    poles : ndarray
        Closed-loop poles.
    status : str
        ``"converged"`` when every requirement of :data:`REQUIREMENTS` is met and the
        loop is stable, else ``"invalid"``.
    message : str
        Which requirement fails.
    """

    speed: float
    speed_gains: tuple
    altitude_gains: tuple
    gm_speed_dB: float
    pm_speed_deg: float
    wc_speed: float
    gm_alt_dB: float
    pm_alt_deg: float
    wc_alt: float
    poles: np.ndarray
    status: str = "converged"
    message: str = ""

    @property
    def min_damping(self) -> float:
        """Smallest damping ratio of the closed-loop poles (1 for real poles).

        Returns
        -------
        float
        """
        p = self.poles[np.abs(self.poles) > 1e-9]
        return float(np.min(-p.real / np.abs(p))) if p.size else float("nan")

    @property
    def slowest(self) -> float:
        """Real part of the slowest closed-loop pole (1/s, negative when stable).

        Returns
        -------
        float
        """
        p = self.poles[np.abs(self.poles) > 1e-9]
        return float(np.max(p.real)) if p.size else float("nan")

    def _payload(self) -> dict:
        return {"speed_m_s": self.speed, "speed_gains": list(self.speed_gains),
                "altitude_gains": list(self.altitude_gains),
                "gain_margin_speed_dB": self.gm_speed_dB,
                "phase_margin_speed_deg": self.pm_speed_deg,
                "crossover_speed_rad_s": self.wc_speed,
                "gain_margin_altitude_dB": self.gm_alt_dB,
                "phase_margin_altitude_deg": self.pm_alt_deg,
                "crossover_altitude_rad_s": self.wc_alt,
                "min_damping": self.min_damping, "slowest_pole_1_s": self.slowest,
                "poles": self.poles.tolist()}


def _margins(L):
    import control as ct

    gm, pm, _, _, wcp, _ = ct.stability_margins(L)
    gm_db = 20 * math.log10(gm) if np.isfinite(gm) and gm > 0 else math.inf
    return gm_db, float(pm), float(wcp)


def loop_analysis(plant: Any, speed_gains: Sequence[float], altitude_gains: Sequence[float],
                  speed: float = float("nan")) -> GainReport:
    """Margins (loop at a time) and closed-loop poles of the two loops on ``plant``.

    Parameters
    ----------
    plant : control.StateSpace
        ``(elevator, throttle) -> (V, h)`` (:func:`loop_plant`).
    speed_gains, altitude_gains : sequence of float
        ``(kp, ki, kd)`` of the airspeed PID and the altitude loop.
    speed : float
        Design speed, for the report.

    Returns
    -------
    GainReport
    """
    import control as ct

    CV = pid_tf(*speed_gains)
    Ch = pid_tf(*altitude_gains)
    Pss = ct.ss(plant.A, plant.B, plant.C, plant.D)
    K = ct.append(ct.ss(CV), ct.ss(Ch))
    closed = ct.feedback(Pss * K, np.eye(2))
    poles = np.asarray(closed.poles())
    # loop at a time: break one loop, keep the other closed
    GV = _with_other_closed(Pss, ct.ss(Ch), keep=0)
    Gh = _with_other_closed(Pss, ct.ss(CV), keep=1)
    gmV, pmV, wcV = _margins(ct.ss(CV) * GV)
    gmh, pmh, wch = _margins(ct.ss(Ch) * Gh)
    rep = GainReport(speed, tuple(map(float, speed_gains)), tuple(map(float, altitude_gains)),
                     gmV, pmV, wcV, gmh, pmh, wch, poles)
    bad = []
    if rep.slowest >= 0:
        bad.append("closed loop unstable")
    for name, gm, pm in (("airspeed", gmV, pmV), ("altitude", gmh, pmh)):
        if gm < REQUIREMENTS["gm_dB"]:
            bad.append(f"{name} gain margin {gm:.1f} dB < {REQUIREMENTS['gm_dB']:g} dB")
        if pm < REQUIREMENTS["pm_deg"]:
            bad.append(f"{name} phase margin {pm:.1f} deg < {REQUIREMENTS['pm_deg']:g} deg")
    if rep.min_damping < REQUIREMENTS["zeta"]:
        bad.append(f"closed-loop damping {rep.min_damping:.2f} < {REQUIREMENTS['zeta']:g}")
    if bad:
        rep.status, rep.message = "invalid", "; ".join(bad)
    return rep


def _with_other_closed(P, C_other, keep: int):
    """SISO transfer from input ``keep`` to output ``keep`` with the other loop closed
    through ``C_other`` (negative feedback, e = r - y)."""
    import control as ct

    zero = ct.ss(ct.tf([0.0], [1.0]))
    # u = u_ext - K y with K = diag(0, C_other) (or diag(C_other, 0)): the other loop closed
    K = ct.append(zero, C_other) if keep == 0 else ct.append(C_other, zero)
    closed = ct.feedback(P, K)
    return closed[keep, keep]


def design_gains(model: Any, speed: float = 30.0, altitude: float = 200.0, mass: float = 11.0,
                 grid: dict | None = None) -> GainReport:
    """Grid search for the fastest gains meeting :data:`REQUIREMENTS` at a design point.

    Parameters
    ----------
    model : Model
        Engine model.
    speed, altitude, mass : float
        Design point.
    grid : dict, optional
        ``{"kp_V": [...], "ki_V": [...], "kd_V": [...], "kp_h": [...], "ki_h": [...]}``.

    Returns
    -------
    GainReport
        The best report (status ``"invalid"`` if nothing on the grid meets them).
    """
    g = {"kp_V": [0.005, 0.01, 0.02, 0.04], "ki_V": [0.0005, 0.001, 0.002, 0.005],
         "kd_V": [0.0, 0.01, 0.02, 0.05, 0.1], "kp_h": [0.002, 0.005, 0.01, 0.02],
         "ki_h": [0.0001, 0.0002, 0.0005, 0.001]}
    g.update(grid or {})
    P = loop_plant(model, speed, altitude, mass)
    best = None
    for kpV, kiV, kdV, kph, kih in itertools.product(g["kp_V"], g["ki_V"], g["kd_V"],
                                                     g["kp_h"], g["ki_h"]):
        try:
            rep = loop_analysis(P, (kpV, kiV, kdV), (kph, kih, 0.0), speed)
        except Exception:  # noqa: BLE001 - a degenerate grid point is skipped
            continue
        key = (not rep.ok, rep.slowest)  # meeting the requirements first, then fastest
        if best is None or key < (not best.ok, best.slowest):
            best = rep
    if best is None:
        raise InputError("no point of the gain grid could be analysed")
    return best


@dataclass
class GainCheck(TabularResult):
    """One :class:`GainReport` per speed of a range, as a table.

    Attributes
    ----------
    reports : list of GainReport
        One per speed.
    status : numpy.ndarray
        Per speed.
    message : str
        Summary.
    """

    reports: list = field(default_factory=list)
    status: np.ndarray = field(default_factory=lambda: np.array([], dtype=object))
    message: str = ""

    def table_columns(self) -> dict:
        """Speed, margins, damping and slowest pole per speed.

        Returns
        -------
        dict
        """
        r = self.reports
        return {"speed_m_s": np.array([x.speed for x in r]),
                "gain_margin_speed_dB": np.array([x.gm_speed_dB for x in r]),
                "phase_margin_speed_deg": np.array([x.pm_speed_deg for x in r]),
                "gain_margin_altitude_dB": np.array([x.gm_alt_dB for x in r]),
                "phase_margin_altitude_deg": np.array([x.pm_alt_deg for x in r]),
                "min_damping": np.array([x.min_damping for x in r]),
                "slowest_pole_1_s": np.array([x.slowest for x in r]),
                "status": np.array([x.status for x in r], dtype=object)}

    def _payload(self) -> dict:
        return {"points": self.records()}


def check_gains(model: Any, speed_gains: Sequence[float], altitude_gains: Sequence[float], *,
                speeds: Sequence[float] = tuple(range(22, 39, 2)), altitude: float = 200.0,
                mass: float = 11.0) -> GainCheck:
    """Analyse fixed gains at every speed of a range.

    Parameters
    ----------
    model : Model
        Engine model.
    speed_gains, altitude_gains : sequence of float
        ``(kp, ki, kd)`` of each loop.
    speeds : sequence of float
        Speeds (m/s), default 22, 24, ..., 38.
    altitude, mass : float
        Altitude (m) and mass (kg).

    Returns
    -------
    GainCheck
    """
    from trimopt.errors import TrimError

    reps = []
    for V in speeds:
        try:
            plant = loop_plant(model, float(V), altitude, mass)
        except TrimError as exc:  # no level trim there (e.g. beyond the engine's power)
            nan = float("nan")
            reps.append(GainReport(float(V), tuple(speed_gains), tuple(altitude_gains), nan,
                                   nan, nan, nan, nan, nan, np.array([]), status="bound",
                                   message=exc.reason if hasattr(exc, "reason") else str(exc)))
            continue
        reps.append(loop_analysis(plant, speed_gains, altitude_gains, float(V)))
    st = np.array([r.status for r in reps], dtype=object)
    bad = [f"{r.speed:g} m/s: {r.message}" for r in reps if not r.ok]
    return GainCheck(reports=reps, status=st, message="; ".join(bad))
