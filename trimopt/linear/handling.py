"""Longitudinal handling qualities: MIL-F-8785C levels for Class I (small, light) aircraft.

Requirements applied (MIL-F-8785C, 5 November 1980; limits as quoted in
``docs/linearization.md``):

* **3.2.1.2 Phugoid stability.** Level 1: ``zeta_p >= 0.04``; Level 2: ``zeta_p >= 0``;
  Level 3: ``T2 >= 55 s`` (time to double amplitude, when the phugoid is unstable).
* **3.2.2.1.2 Short-period damping** (Table IV), ``zeta_sp`` within:

  ========  ===============  ===============  ========
  Category  Level 1          Level 2          Level 3
  ========  ===============  ===============  ========
  A, C      0.35 .. 1.30     0.25 .. 2.00     >= 0.15
  B         0.30 .. 2.00     0.20 .. 2.00     >= 0.15
  ========  ===============  ===============  ========

* **3.2.2.1.1 Short-period frequency and acceleration sensitivity** (Figs. 1-3) as the
  control anticipation parameter ``CAP = wn_sp^2 / (n/alpha)``, with the minimum
  frequencies of Figs. 1 and 3 for Class I:

  ========  ===================================  ===================================  ==========
  Category  Level 1                              Level 2                              Level 3
  ========  ===================================  ===================================  ==========
  A         0.28 .. 3.6, wn_sp >= 1.0 rad/s      0.16 .. 10, wn_sp >= 0.6 rad/s       >= 0.16
  B         0.085 .. 3.6                         0.038 .. 10                          >= 0.038
  C         0.16 .. 3.6, wn_sp >= 0.87 rad/s     0.096 .. 10, wn_sp >= 0.6 rad/s      >= 0.096
  ========  ===================================  ===================================  ==========

  For Classes II and III (land-based) the Category C minimum frequencies are 0.7 rad/s
  (Level 1) and 0.4 rad/s (Level 2) instead of 0.87 and 0.6 (Fig. 3); every other limit
  here is the same for all classes. The class is the model's ``aircraft_class`` (JSBSim
  imports: from mass and afterburner, see ``docs/jsbsim.md``; the Aerosonde is Class I).

  The lower ``n/alpha`` boundaries of Figs. 1 and 3 are not applied (they bind only for
  ``n/alpha`` below about 3.5 g/rad; the Aerosonde has about 30).

Flight-phase categories: **A** non-terminal phases with rapid manoeuvring or precise
tracking; **B** non-terminal phases with gradual manoeuvres (climb, cruise, loiter, descent;
the default here); **C** terminal phases (take-off, approach, landing).

``n/alpha`` is the steady load factor per radian of angle of attack at constant speed,
taken from the linearisation's ``load_factor`` output row (``d n / d alpha``), which is
``qbar S CL_alpha / W`` plus the thrust and alpha-dot terms of the model.

A level is 1, 2 or 3, or 4 for "worse than Level 3"; the overall level is the worst.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from trimopt.errors import InputError
from trimopt.results import Result, json_ready

__all__ = ["CATEGORIES", "CLASSES", "Requirement", "HandlingQualities", "handling_qualities",
           "short_period_damping_level", "cap_level", "phugoid_level", "LIMITS",
           "n_alpha_from"]

CATEGORIES = ("A", "B", "C")
CLASSES = ("I", "II", "III", "IV")
#: Category C minimum wn_sp (rad/s) for Levels 1, 2 by class (MIL-F-8785C Fig. 3)
_WN_MIN_C = {"I": (0.87, 0.6), "IV": (0.87, 0.6), "II": (0.7, 0.4), "III": (0.7, 0.4)}
INF = math.inf

# (lo, hi) per level 1..3; MIL-F-8785C Table IV (short-period damping)
LIMITS = {
    "short_period_damping": {
        "A": [(0.35, 1.30), (0.25, 2.00), (0.15, INF)],
        "B": [(0.30, 2.00), (0.20, 2.00), (0.15, INF)],
        "C": [(0.35, 1.30), (0.25, 2.00), (0.15, INF)],
    },
    # CAP (1/s^2 per g/rad) and the minimum wn_sp (rad/s), Figs. 1-3, Class I
    "cap": {
        "A": [(0.28, 3.6, 1.0), (0.16, 10.0, 0.6), (0.16, INF, 0.0)],
        "B": [(0.085, 3.6, 0.0), (0.038, 10.0, 0.0), (0.038, INF, 0.0)],
        "C": [(0.16, 3.6, 0.87), (0.096, 10.0, 0.6), (0.096, INF, 0.0)],
    },
    # phugoid: Level 1 zeta >= 0.04, Level 2 zeta >= 0, Level 3 T2 >= 55 s (3.2.1.2)
    "phugoid": {"zeta_1": 0.04, "zeta_2": 0.0, "T2_3": 55.0},
}


@dataclass
class Requirement:
    """One requirement's verdict: the value, the level reached and the limits used.

    Attributes
    ----------
    name : str
        ``short_period_damping``, ``cap`` or ``phugoid_damping``.
    clause : str
        MIL-F-8785C paragraph.
    value : float
        The quantity judged (NaN when the mode was not identified).
    level : int
        1, 2, 3 or 4 (worse than Level 3).
    limits : str
        The limits applied, as text.
    """

    name: str
    clause: str
    value: float
    level: int
    limits: str

    def to_dict(self) -> dict:
        """JSON-ready dict (NaN as ``None``).

        Returns
        -------
        dict
            ``name, clause, value, level, limits``.
        """
        return json_ready({"name": self.name, "clause": self.clause, "value": self.value,
                           "level": self.level, "limits": self.limits})


@dataclass
class HandlingQualities(Result):
    """MIL-F-8785C longitudinal levels at one flight condition.

    Status ``"converged"`` (the levels are evaluated, whatever they are); the message
    names requirements that could not be judged (a mode not identified).

    Attributes
    ----------
    category : str
        Flight-phase category A, B or C.
    requirements : list of Requirement
    level : int
        Overall level (the worst requirement); 4 means worse than Level 3.
    n_alpha : float
        Load factor per rad of alpha (g/rad).
    cap : float
        Control anticipation parameter (1/(s^2 g/rad)).
    """

    category: str
    requirements: list = field(default_factory=list)
    level: int = 1
    n_alpha: float = float("nan")
    cap: float = float("nan")
    aircraft_class: str = "I"

    @property
    def message(self) -> str:
        """Requirements that could not be judged ('' when all were)."""
        bad = [r.limits for r in self.requirements if not math.isfinite(r.value)]
        return "; ".join(bad)

    def __getitem__(self, name: str) -> Requirement:
        for r in self.requirements:
            if r.name == name:
                return r
        raise KeyError(name)

    def _payload(self) -> dict:
        return {"class": self.aircraft_class, "category": self.category, "level": self.level,
                "n_alpha_g_rad": self.n_alpha, "cap": self.cap,
                "requirements": [r.to_dict() for r in self.requirements],
                "levels": {r.name: r.level for r in self.requirements}}


def _check_category(category: str) -> str:
    c = str(category).upper()
    if c not in CATEGORIES:
        raise InputError(f"flight-phase category {category!r} is not known; choose A "
                         "(rapid manoeuvring), B (cruise, climb; default) or C (terminal)")
    return c


def short_period_damping_level(zeta: float, category: str = "B") -> int:
    """Level of the short-period damping ratio (MIL-F-8785C 3.2.2.1.2, Table IV).

    Parameters
    ----------
    zeta : float
        Short-period damping ratio.
    category : {"A", "B", "C"}
        Flight-phase category.

    Returns
    -------
    int
        1, 2, 3, or 4 for worse than Level 3 (also for NaN).
    """
    c = _check_category(category)
    if not math.isfinite(zeta):
        return 4
    for lvl, (lo, hi) in enumerate(LIMITS["short_period_damping"][c], start=1):
        if lo <= zeta <= hi:
            return lvl
    return 4


def _check_class(aircraft_class: str) -> str:
    k = str(aircraft_class).upper()
    if k not in CLASSES:
        raise InputError(f"aircraft class {aircraft_class!r} is not known; choose I, II, III "
                         "or IV (MIL-F-8785C)")
    return k


def cap_level(cap: float, wn_sp: float, category: str = "B",
              aircraft_class: str = "I") -> int:
    """Level of the control anticipation parameter (MIL-F-8785C 3.2.2.1.1, Figs. 1-3).

    Parameters
    ----------
    cap : float
        ``wn_sp^2 / (n/alpha)`` (1/(s^2 g/rad)).
    wn_sp : float
        Short-period natural frequency (rad/s), for the minimum frequencies.
    category : {"A", "B", "C"}
        Flight-phase category.
    aircraft_class : {"I", "II", "III", "IV"}
        Aircraft class (changes the Category C minimum frequencies, Fig. 3).

    Returns
    -------
    int
        1, 2, 3, or 4 for worse than Level 3.
    """
    c = _check_category(category)
    k = _check_class(aircraft_class)
    if not (math.isfinite(cap) and math.isfinite(wn_sp)):
        return 4
    for lvl, (lo, hi, wmin) in enumerate(LIMITS["cap"][c], start=1):
        if c == "C" and lvl <= 2:
            wmin = _WN_MIN_C[k][lvl - 1]
        if lo <= cap <= hi and wn_sp >= wmin:
            return lvl
    return 4


def phugoid_level(zeta: float, t_double: float | None = None) -> int:
    """Level of the phugoid (MIL-F-8785C 3.2.1.2).

    Parameters
    ----------
    zeta : float
        Phugoid damping ratio.
    t_double : float, optional
        Time to double amplitude (s) when the phugoid is unstable.

    Returns
    -------
    int
        1, 2, 3, or 4 for worse than Level 3.
    """
    L = LIMITS["phugoid"]
    if math.isfinite(zeta) and zeta >= L["zeta_1"]:
        return 1
    if math.isfinite(zeta) and zeta >= L["zeta_2"]:
        return 2
    if t_double is not None and t_double >= L["T2_3"]:
        return 3
    return 4


def _fmt(lims) -> str:
    out = []
    for lvl, lim in enumerate(lims, start=1):
        lo, hi = lim[0], lim[1]
        s = f"L{lvl}: {lo:g}..{hi:g}" if math.isfinite(hi) else f"L{lvl}: >= {lo:g}"
        if len(lim) > 2 and lim[2] > 0:
            s += f", wn_sp >= {lim[2]:g} rad/s"
        out.append(s)
    return "; ".join(out)


def handling_qualities(modes: Any, n_alpha: float, category: str = "B",
                       aircraft_class: str = "I") -> HandlingQualities:
    """MIL-F-8785C Class I longitudinal levels from identified modes.

    Parameters
    ----------
    modes : ModeSet
        From :func:`trimopt.linear.modal.modal_analysis` (needs ``short_period`` and ``phugoid``).
    n_alpha : float
        Load factor per rad of angle of attack (g/rad).
    category : {"A", "B", "C"}
        Flight-phase category.
    aircraft_class : {"I", "II", "III", "IV"}
        MIL-F-8785C class (``model.aircraft_class``).

    Returns
    -------
    HandlingQualities
        The level of every requirement and the overall level.

    Raises
    ------
    InputError
        An unknown category.

    Examples
    --------
    >>> short_period_damping_level(0.5, "A"), short_period_damping_level(0.2, "B")
    (1, 2)
    """
    c = _check_category(category)
    k = _check_class(aircraft_class)
    names = [m.name for m in modes.modes]
    reqs = []
    cap = float("nan")
    if "short_period" in names:
        sp = modes["short_period"]
        reqs.append(Requirement("short_period_damping", "3.2.2.1.2", sp.zeta,
                                short_period_damping_level(sp.zeta, c),
                                _fmt(LIMITS["short_period_damping"][c])))
        cap = sp.wn**2 / n_alpha if n_alpha > 0 else float("nan")
        lims = [(lo, hi, _WN_MIN_C[k][i] if c == "C" and i < 2 else w)
                for i, (lo, hi, w) in enumerate(LIMITS["cap"][c])]
        reqs.append(Requirement("cap", "3.2.2.1.1", cap, cap_level(cap, sp.wn, c, k),
                                _fmt(lims)))
    else:
        reqs.append(Requirement("short_period_damping", "3.2.2.1.2", float("nan"), 4,
                                "no short-period mode identified"))
    if "phugoid" in names:
        ph = modes["phugoid"]
        L = LIMITS["phugoid"]
        reqs.append(Requirement("phugoid_damping", "3.2.1.2", ph.zeta,
                                phugoid_level(ph.zeta, ph.t_double),
                                f"L1: zeta >= {L['zeta_1']:g}; L2: zeta >= {L['zeta_2']:g}; "
                                f"L3: T2 >= {L['T2_3']:g} s"))
    else:
        reqs.append(Requirement("phugoid_damping", "3.2.1.2", float("nan"), 4,
                                "no phugoid identified"))
    level = max(r.level for r in reqs)
    return HandlingQualities(category=c, requirements=reqs, level=level,
                             n_alpha=float(n_alpha), cap=float(cap), aircraft_class=k)


def n_alpha_from(lin: Any) -> float:
    """``d(load_factor)/d(alpha)`` (g/rad) from a linearisation.

    Parameters
    ----------
    lin : Linearization
        With a ``load_factor`` output and an ``alpha`` (or ``w``, divided by V) state.

    Returns
    -------
    float
        Load factor per radian of angle of attack.

    Raises
    ------
    InputError
        No ``load_factor`` output, or neither ``alpha`` nor ``w`` among the states.
    """
    if "load_factor" not in lin.outputs:
        raise InputError("n/alpha needs the output 'load_factor' in the linearisation; "
                         "outputs are " + ", ".join(lin.outputs))
    row = lin.C[lin.outputs.index("load_factor")]
    if "alpha" in lin.states:
        return float(row[lin.states.index("alpha")])
    if "w" in lin.states:  # d alpha = d w / V (at w ~ 0, stability axes)
        return float(row[lin.states.index("w")] * lin.point.get("V", 1.0))
    raise InputError("n/alpha needs alpha (or w) among the states")

