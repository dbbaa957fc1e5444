"""Lateral-directional handling qualities: MIL-F-8785C levels by class and category.

Requirements applied (MIL-F-8785C, 5 November 1980, paragraph 3.3.1; the limits as
reproduced by Nelson, *Flight Stability and Automatic Control*, 2nd ed., Tables 5.5-5.7,
and cross-checked against an independent implementation, see ``docs/lateral.md``):

* **3.3.1.1 Lateral-directional oscillations (Dutch roll)**, Table VI, minimum values:

  =====  ========  ==============  ======  =============  ======
  Level  Category  Class           zeta    zeta wn (1/s)  wn (1/s)
  =====  ========  ==============  ======  =============  ======
  1      A         I, IV           0.19    0.35           1.0
  1      A         II, III         0.19    0.35           0.4
  1      B         all             0.08    0.15           0.4
  1      C         I, II-C, IV     0.08    0.15           1.0
  1      C         II-L, III       0.08    0.10           0.4
  2      all       all             0.02    0.05           0.4
  3      all       all             0       --             0.4
  =====  ========  ==============  ======  =============  ======

  When ``wn^2 |phi/beta|_d > 20 (rad/s)^2`` the minimum ``zeta wn`` rises by
  ``0.014, 0.009, 0.005`` times ``(wn^2 |phi/beta|_d - 20)`` for Levels 1, 2, 3; for
  Class III a ``zeta`` of 0.7 need not be exceeded. Class II is taken as land-based
  (II-L) in Category C.
* **3.3.1.2 Roll mode**, Table VII, maximum roll-mode time constant (s):
  Class I, IV in Categories A and C: 1.0, 1.4, 10; Classes II, III in A and C and every
  class in B: 1.4, 3.0, 10 (Levels 1, 2, 3).
* **3.3.1.3 Spiral stability**, Table VIII, minimum time to double amplitude (s):
  Class I, IV in Category A: 12, 8, 4; Class I, IV in B and C, and Classes II, III: 20, 8,
  4. A convergent spiral meets every level.
* **3.3.1.4 Coupled roll-spiral oscillation**: not permitted in Category A; in B and C
  permitted when ``zeta_RS wn_RS`` is at least 0.5, 0.3, 0.15 (1/s) for Levels 1, 2, 3.

A level is 1, 2, 3, or 4 for "worse than Level 3"; the overall level is the worst.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from trimopt.linear.handling import Requirement, _check_category, _check_class
from trimopt.results import Result

__all__ = ["LATERAL_LIMITS", "LateralHandlingQualities", "dutch_roll_level",
           "lateral_handling_qualities", "roll_mode_level", "roll_spiral_level",
           "spiral_level"]

INF = math.inf

LATERAL_LIMITS = {
    # (zeta, zeta wn, wn) minima per level, keyed by (category, class group)
    "dutch_roll": {
        ("A", "I"): [(0.19, 0.35, 1.0), (0.02, 0.05, 0.4), (0.0, -INF, 0.4)],
        ("A", "II"): [(0.19, 0.35, 0.4), (0.02, 0.05, 0.4), (0.0, -INF, 0.4)],
        ("B", "I"): [(0.08, 0.15, 0.4), (0.02, 0.05, 0.4), (0.0, -INF, 0.4)],
        ("B", "II"): [(0.08, 0.15, 0.4), (0.02, 0.05, 0.4), (0.0, -INF, 0.4)],
        ("C", "I"): [(0.08, 0.15, 1.0), (0.02, 0.05, 0.4), (0.0, -INF, 0.4)],
        ("C", "II"): [(0.08, 0.10, 0.4), (0.02, 0.05, 0.4), (0.0, -INF, 0.4)],
    },
    "dutch_roll_phi_beta_factor": (0.014, 0.009, 0.005),
    # maximum roll time constant per level
    "roll": {("A", "I"): (1.0, 1.4, 10.0), ("A", "II"): (1.4, 3.0, 10.0),
             ("B", "I"): (1.4, 3.0, 10.0), ("B", "II"): (1.4, 3.0, 10.0),
             ("C", "I"): (1.0, 1.4, 10.0), ("C", "II"): (1.4, 3.0, 10.0)},
    # minimum time to double per level
    "spiral": {("A", "I"): (12.0, 8.0, 4.0), ("A", "II"): (20.0, 8.0, 4.0),
               ("B", "I"): (20.0, 8.0, 4.0), ("B", "II"): (20.0, 8.0, 4.0),
               ("C", "I"): (20.0, 8.0, 4.0), ("C", "II"): (20.0, 8.0, 4.0)},
    "roll_spiral": (0.5, 0.3, 0.15),
}
"""MIL-F-8785C 3.3.1 limits (module docstring). Class group "I" is Classes I and IV,
"II" Classes II and III."""


def _group(aircraft_class: str) -> str:
    """The class group of the lateral limits: "I" for Classes I and IV, else "II"."""
    return "I" if _check_class(aircraft_class) in ("I", "IV") else "II"


def dutch_roll_level(wn: float, zeta: float, phi_beta: float | None = None,
                     category: str = "B", aircraft_class: str = "I") -> int:
    """MIL-F-8785C 3.3.1.1 level of the Dutch roll.

    Parameters
    ----------
    wn, zeta : float
        Natural frequency (rad/s) and damping ratio.
    phi_beta : float, optional
        ``|phi/beta|`` of the mode (raises the ``zeta wn`` minimum above 20 (rad/s)^2).
    category : {"A", "B", "C"}
        Flight-phase category.
    aircraft_class : {"I", "II", "III", "IV"}
        Aircraft class.

    Returns
    -------
    int
        1, 2, 3 or 4 (worse than Level 3).
    """
    cat, grp = _check_category(category), _group(aircraft_class)
    if not (math.isfinite(wn) and math.isfinite(zeta)):
        return 4
    excess = wn**2 * phi_beta - 20.0 if phi_beta is not None else 0.0
    for level, (z_min, zw_min, wn_min) in enumerate(LATERAL_LIMITS["dutch_roll"][(cat, grp)],
                                                    start=1):
        if excess > 0 and math.isfinite(zw_min):
            zw_min += LATERAL_LIMITS["dutch_roll_phi_beta_factor"][level - 1] * excess
        if str(aircraft_class).upper() == "III":
            z_min = min(z_min, 0.7)
        if zeta >= z_min and zeta * wn >= zw_min and wn >= wn_min:
            return level
    return 4


def roll_mode_level(tau: float, category: str = "B", aircraft_class: str = "I") -> int:
    """MIL-F-8785C 3.3.1.2 level of the roll-mode time constant.

    Parameters
    ----------
    tau : float
        Roll-mode time constant, s (``-1/lambda``; not positive for an unstable roll).
    category : {"A", "B", "C"}
        Flight-phase category.
    aircraft_class : {"I", "II", "III", "IV"}
        Aircraft class.

    Returns
    -------
    int
        1, 2, 3 or 4.
    """
    lims = LATERAL_LIMITS["roll"][(_check_category(category), _group(aircraft_class))]
    if not (math.isfinite(tau) and tau > 0):
        return 4
    for level, t_max in enumerate(lims, start=1):
        if tau <= t_max:
            return level
    return 4


def spiral_level(eigenvalue: float, category: str = "B", aircraft_class: str = "I") -> int:
    """MIL-F-8785C 3.3.1.3 level of the spiral mode (time to double amplitude).

    Parameters
    ----------
    eigenvalue : float
        The spiral root, 1/s (a convergent spiral, ``<= 0``, meets every level).
    category : {"A", "B", "C"}
        Flight-phase category.
    aircraft_class : {"I", "II", "III", "IV"}
        Aircraft class.

    Returns
    -------
    int
        1, 2, 3 or 4.
    """
    lims = LATERAL_LIMITS["spiral"][(_check_category(category), _group(aircraft_class))]
    if eigenvalue <= 0:
        return 1
    t2 = math.log(2.0) / eigenvalue
    for level, t_min in enumerate(lims, start=1):
        if t2 >= t_min:
            return level
    return 4


def roll_spiral_level(zeta_wn: float, category: str = "B") -> int:
    """MIL-F-8785C 3.3.1.4 level of a coupled roll-spiral oscillation.

    Parameters
    ----------
    zeta_wn : float
        ``zeta wn`` of the roll-spiral pair, 1/s.
    category : {"A", "B", "C"}
        Flight-phase category (not permitted in A: Level 4).

    Returns
    -------
    int
        1, 2, 3 or 4.
    """
    if _check_category(category) == "A":
        return 4
    for level, lim in enumerate(LATERAL_LIMITS["roll_spiral"], start=1):
        if zeta_wn >= lim:
            return level
    return 4


@dataclass
class LateralHandlingQualities(Result):
    """MIL-F-8785C lateral-directional levels at one flight condition.

    Attributes
    ----------
    category : str
        Flight-phase category.
    aircraft_class : str
        Aircraft class.
    requirements : list of Requirement
        One verdict per requirement (``dutch_roll_frequency_damping``,
        ``roll_time_constant``, ``spiral_time_to_double`` or ``roll_spiral_coupling``).
    level : int
        Overall (worst) level.
    """

    category: str
    aircraft_class: str = "I"
    requirements: list = field(default_factory=list)
    level: int = 1

    @property
    def message(self) -> str:
        """Requirements that could not be judged ('' when all were)."""
        return "; ".join(r.limits for r in self.requirements if math.isnan(r.value))

    def _payload(self) -> dict:
        return {"class": self.aircraft_class, "category": self.category, "level": self.level,
                "requirements": [r.to_dict() for r in self.requirements],
                "levels": {r.name: r.level for r in self.requirements}}


def _fmt(lims) -> str:
    return ", ".join(f"L{i} {v:g}" for i, v in enumerate(lims, start=1))


def lateral_handling_qualities(modes: Any, category: str = "B",
                               aircraft_class: str = "I") -> LateralHandlingQualities:
    """MIL-F-8785C 3.3.1 levels of a set of lateral modes.

    Parameters
    ----------
    modes : LateralModes
        From :func:`~trimopt.linear.lateral_modes.lateral_modes`.
    category : {"A", "B", "C"}
        Flight-phase category.
    aircraft_class : {"I", "II", "III", "IV"}
        Aircraft class (the model's ``aircraft_class``).

    Returns
    -------
    LateralHandlingQualities
        The verdicts and the overall level.
    """
    cat, grp = _check_category(category), _group(aircraft_class)
    names = modes.names()
    reqs = []
    if "dutch_roll" in names:
        m = modes["dutch_roll"]
        lv = dutch_roll_level(m.wn, m.zeta, m.phi_beta, cat, aircraft_class)
        lims = LATERAL_LIMITS["dutch_roll"][(cat, grp)]
        reqs.append(Requirement("dutch_roll_frequency_damping", "3.3.1.1 (Table VI)",
                                m.zeta, lv, "minimum (zeta, zeta wn, wn): " + "; ".join(
                                    f"L{i} {z:g}, {zw:g}, {w:g}" for i, (z, zw, w) in
                                    enumerate(lims, start=1)).replace("-inf", "-")))
    else:
        reqs.append(Requirement("dutch_roll_frequency_damping", "3.3.1.1 (Table VI)",
                                float("nan"), 4, "Dutch roll not identified"))
    if modes.roll_spiral_coupled:
        m = modes["roll_spiral"]
        reqs.append(Requirement("roll_spiral_coupling", "3.3.1.4", m.zeta * m.wn,
                                roll_spiral_level(m.zeta * m.wn, cat),
                                "minimum zeta wn (1/s): " + _fmt(LATERAL_LIMITS["roll_spiral"])
                                + ("; not permitted in Category A" if cat == "A" else "")))
    else:
        for name, req, clause, fn, key in (
                ("roll", "roll_time_constant", "3.3.1.2 (Table VII)", roll_mode_level, "roll"),
                ("spiral", "spiral_time_to_double", "3.3.1.3 (Table VIII)", spiral_level,
                 "spiral")):
            if name not in names:
                reqs.append(Requirement(req, clause, float("nan"), 4, f"{name} not identified"))
                continue
            m = modes[name]
            if name == "roll":
                val = m.tau_s if m.tau_s is not None else float("nan")
                lv = fn(val, cat, aircraft_class)
                lim = "maximum tau (s): " + _fmt(LATERAL_LIMITS[key][(cat, grp)])
            else:
                val = math.log(2.0) / m.eigenvalue if m.eigenvalue > 0 else INF
                lv = fn(m.eigenvalue, cat, aircraft_class)
                lim = "minimum time to double (s): " + _fmt(LATERAL_LIMITS[key][(cat, grp)])
            reqs.append(Requirement(req, clause, val, lv, lim))
    level = max(r.level for r in reqs)
    return LateralHandlingQualities(category=cat, aircraft_class=str(aircraft_class).upper(),
                                    requirements=reqs, level=level)
