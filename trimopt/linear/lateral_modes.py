"""Lateral-directional modes: Dutch roll, roll, spiral, and the coupled roll-spiral mode.

The lateral model ``[beta, p, r, phi]`` (``psi`` on request) of a conventional aircraft has
one oscillatory mode and two real ones (Etkin & Reid, *Dynamics of Flight*, 3rd ed.,
Sec. 6.8):

- ``dutch_roll``: the complex pair whose scaled eigenvector is most *directional*
  (sideslip and yaw rate); ``wn_rad_s``, ``zeta``, ``zeta_wn_rad_s``, the period and the
  ratio ``phi_beta`` = ``|phi/beta|`` of its eigenvector (MIL-F-8785C 3.3.1.1 uses it);
- ``roll``: the fastest real root dominated by roll (``p``, ``phi``):
  ``eigenvalue``, ``tau_s = -1/eigenvalue``;
- ``spiral``: the slowest real root: ``eigenvalue``, ``tau_s``, and
  ``time_to_double_s = ln 2/eigenvalue`` when it diverges or ``time_to_half_s`` when it
  converges;
- ``roll_spiral``: when the roll and spiral roots merge into a complex pair (a "lateral
  phugoid", MIL-F-8785C 3.3.1.4) the second complex pair is named so, with ``wn_rad_s``,
  ``zeta`` and ``zeta_wn_rad_s``; ``roll`` and ``spiral`` are then absent;
- ``heading``: the zero root of ``psi`` (and of ``y``), when those states are kept.

Components are scaled before they are compared (as for the longitudinal modes): angles
in rad, rates divided by ``|lambda|`` (a rate of a mode with root ``lambda`` corresponds
to an angle ``rate/|lambda|``), positions by ``V0/|lambda|``. In a model with
longitudinal states as well (the full 12-state model), only the eigenvectors whose scaled
lateral part dominates are considered.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from trimopt.errors import InputError
from trimopt.linear.modal import Mode, NamedModes
from trimopt.results import Result, Summary, format_number, json_ready

__all__ = ["LATERAL_STATES", "LateralMode", "LateralModes", "lateral_modes"]

LATERAL_STATES = ("beta", "p", "r", "phi", "psi", "y", "v")
_DIRECTIONAL = ("beta", "v", "r")
_ROLL = ("p", "phi")
_RATES = ("p", "q", "r")
_LENGTHS = ("h", "x", "y")
LN2 = math.log(2.0)


@dataclass
class LateralMode(Mode):
    """A lateral mode: :class:`~trimopt.linear.modal.Mode` plus the lateral quantities.

    Attributes
    ----------
    eigenvalue : float or None
        The real root of ``roll`` and ``spiral`` (1/s).
    tau_s : float or None
        Time constant ``-1/eigenvalue`` (s; negative for a divergence).
    phi_beta : float or None
        ``|phi/beta|`` of the Dutch roll eigenvector.
    """

    eigenvalue: float | None = None
    tau_s: float | None = None
    phi_beta: float | None = None

    def to_dict(self) -> dict:
        """JSON-ready dict: :meth:`Mode.to_dict` plus the lateral keys of the mode.

        Returns
        -------
        dict
            ``name``, ``wn_rad_s``, ``zeta`` (oscillatory modes: also ``zeta_wn_rad_s``,
            ``phi_beta``), ``eigenvalue``, ``tau_s`` and ``time_to_double_s`` or
            ``time_to_half_s`` (real modes), roots, shape.
        """
        d = super().to_dict()
        if self.eigenvalue is not None:
            d["eigenvalue"] = self.eigenvalue
            d["tau_s"] = self.tau_s
            if self.eigenvalue > 0:
                d["time_to_double_s"] = LN2 / self.eigenvalue
            elif self.eigenvalue < 0:
                d["time_to_half_s"] = LN2 / -self.eigenvalue
        else:
            d["zeta_wn_rad_s"] = self.zeta * self.wn
            if self.phi_beta is not None:
                d["phi_beta"] = self.phi_beta
        return json_ready(d)

    def summary_row(self) -> str:
        """The mode in one line of a summary.

        Returns
        -------
        str
            ``wn`` and ``zeta`` of an oscillation; the root and the time to double (or the
            time constant) of a real mode.
        """
        if self.eigenvalue is None:
            return f"wn {format_number(self.wn)} rad/s, zeta {format_number(self.zeta)}"
        t = (f", t_double {format_number(LN2 / self.eigenvalue)} s" if self.eigenvalue > 0
             else f", tau {format_number(self.tau_s)} s" if self.eigenvalue < 0 else "")
        return f"root {format_number(self.eigenvalue)} 1/s{t}"


@dataclass
class LateralModes(NamedModes, Result):
    """The lateral modes of one linear model.

    Status ``"converged"``; the message names a mode that was not identified.

    Attributes
    ----------
    states : tuple of str
        State names (rows of the eigenvectors).
    eigenvalues : ndarray
        All roots of the model (rad/s).
    modes : list of LateralMode
        The identified lateral modes.
    roll_spiral_coupled : bool
        Whether roll and spiral merged into the ``roll_spiral`` oscillation.
    """

    states: tuple
    eigenvalues: np.ndarray
    modes: list = field(default_factory=list)
    roll_spiral_coupled: bool = False

    _kind = "lateral mode"

    @property
    def stable(self) -> bool:
        """Whether every lateral mode's roots have negative real parts."""
        return all(m.stable for m in self.modes)

    def _expected(self) -> tuple[str, ...]:
        return ("dutch_roll", "roll_spiral") if self.roll_spiral_coupled else \
            ("dutch_roll", "roll", "spiral")

    def summary_table(self) -> Summary:
        """The lateral modes.

        Returns
        -------
        Summary
            What ``print(modes)`` shows.
        """
        s = Summary(f"LateralModes: {len(self.modes)} modes of {len(self.states)} states")
        s.add("status", self.status)
        return self.add_to(s).note(self.message)

    def _payload(self) -> dict:
        return {"states": list(self.states), "eigenvalues": [complex(e) for e in
                                                             self.eigenvalues],
                "roll_spiral_coupled": self.roll_spiral_coupled, "modes": self.to_list()}


def _scales(states: Sequence[str], V0: float, lam: complex, floor: float) -> np.ndarray:
    mag = max(abs(lam), floor)
    out = []
    for n in states:
        if n in _RATES:
            out.append(mag)
        elif n in _LENGTHS:
            out.append(V0 / mag)
        elif n in ("V", "u", "v", "w"):
            out.append(V0)
        else:
            out.append(1.0)
    return np.array(out)


def _fraction(states, v, names) -> float:
    idx = [i for i, s in enumerate(states) if s in names]
    tot = float(np.sum(np.abs(v) ** 2))
    return float(np.sum(np.abs(v[idx]) ** 2)) / tot if tot > 0 else 0.0


def _make(name, roots, sv, states, **extra) -> LateralMode:
    return LateralMode.from_roots(name, roots, states, sv,
                                  norm=max(np.linalg.norm(sv), 1e-300), **extra)


def lateral_modes(A: Any, states: Sequence[str], V0: float) -> LateralModes:
    """Identify the lateral modes of a linear model (module docstring).

    Parameters
    ----------
    A : array_like (n, n)
        State matrix.
    states : sequence of str
        Its state names (``beta, p, r, phi``, optionally ``psi``, ``y`` and longitudinal
        states).
    V0 : float
        Trim airspeed, m/s (scales positions).

    Returns
    -------
    LateralModes
        Dutch roll, roll and spiral (or the coupled roll-spiral mode), heading.

    Raises
    ------
    InputError
        If the states do not include ``beta`` (or ``v``), ``p``, ``r`` and ``phi``.
    """
    states = tuple(states)
    need = ({"p", "r", "phi"} <= set(states)) and ("beta" in states or "v" in states)
    if not need:
        raise InputError("lateral modes need the states beta (or v), p, r and phi; got "
                         + ", ".join(states))
    A = np.asarray(A, float)
    ev, vec = np.linalg.eig(A)
    floor = 1e-2 * max(float(np.max(np.abs(ev))), 1e-12)
    sv = np.array([vec[:, k] / _scales(states, V0, ev[k], floor) for k in range(len(ev))]).T
    lat_idx = [k for k in range(len(ev))
               if _fraction(states, sv[:, k], LATERAL_STATES) > 0.5]
    zero_tol = 1e-9 * max(float(np.max(np.abs(ev))), 1.0)
    heading = [k for k in lat_idx if abs(ev[k]) < zero_tol
               and _fraction(states, sv[:, k], ("psi", "y")) > 0.5]
    rest = [k for k in lat_idx if k not in heading]
    pairs = [k for k in rest if ev[k].imag > 0]
    reals = [k for k in rest if ev[k].imag == 0]
    modes: list[LateralMode] = []
    coupled = False
    if pairs:
        dr = max(pairs, key=lambda k: _fraction(states, sv[:, k], _DIRECTIONAL))
        ib = states.index("beta") if "beta" in states else states.index("v")
        iphi = states.index("phi")
        beta_mag = abs(vec[ib, dr]) / (V0 if states[ib] == "v" else 1.0)
        ratio = abs(vec[iphi, dr]) / beta_mag if beta_mag > 0 else None
        modes.append(_make("dutch_roll", [ev[dr], np.conj(ev[dr])], sv[:, dr], states,
                           phi_beta=ratio))
        others = [k for k in pairs if k != dr]
        if others:
            rs = max(others, key=lambda k: _fraction(states, sv[:, k], _ROLL))
            modes.append(_make("roll_spiral", [ev[rs], np.conj(ev[rs])], sv[:, rs], states))
            coupled = True
    if not coupled and reals:
        roll_like = [k for k in reals if _fraction(states, sv[:, k], _ROLL) > 0.3] or reals
        roll = max(roll_like, key=lambda k: abs(ev[k]))
        lam = float(ev[roll].real)
        modes.append(_make("roll", [lam], sv[:, roll], states, eigenvalue=lam,
                           tau_s=-1.0 / lam if lam != 0 else None))
        slow = [k for k in reals if k != roll]
        if slow:
            sp = min(slow, key=lambda k: abs(ev[k]))
            lam = float(ev[sp].real)
            modes.append(_make("spiral", [lam], sv[:, sp], states, eigenvalue=lam,
                               tau_s=-1.0 / lam if lam != 0 else None))
    for k in heading[:1]:
        lam = float(ev[k].real)
        modes.append(_make("heading", [lam], sv[:, k], states, eigenvalue=lam,
                           tau_s=None))
    return LateralModes(states=states, eigenvalues=ev, modes=modes,
                        roll_spiral_coupled=coupled)
