"""Modes of a linear longitudinal model: eigen-analysis, identification and tracking.

Each eigenvalue ``lambda = sigma + i omega_d`` gives (Etkin & Reid Sec. 8.1)::

    wn = |lambda|,  zeta = -sigma / wn,  period = 2 pi / omega_d,
    t_half = ln 2 / (-sigma)  (sigma < 0),   t_double = ln 2 / sigma  (sigma > 0)

A pair of *real* roots that belongs to one second-order mode (an overdamped short
period) has ``wn = sqrt(l1 l2)`` and ``zeta = -(l1 + l2) / (2 wn)`` (>= 1); the period is
then undefined (``None`` in JSON).

Identification uses *scaled* eigenvectors, not the ordering of frequencies, so it also
holds when the two modes lie close together or the short period is overdamped. Each
component is made comparable: speeds are divided by the trim speed (``dV/V0``), angles
are kept in rad, rates are divided by ``|lambda|`` (a rate ``q`` of a mode with root
``lambda`` corresponds to an attitude ``q/|lambda|``), heights and distances by
``V0/|lambda|`` (``|lambda|`` floored at 1 % of the fastest root, for neutral roots),
the engine's shaft speed by its trim value. The short period is the mode (complex pair,
or two real roots) whose scaled eigenvector is most angle-of-attack (``alpha`` or ``w``)
dominated; the phugoid is the remaining mode most dominated by speed and attitude
together (both roots, with speed taking part). Other real roots get descriptive names
from their dominant component (``height``, ``shaft_speed``, ``speed_subsidence`` ...).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from trimopt.errors import InputError
from trimopt.results import (
    RAD_TO_DEG,
    Result,
    Summary,
    TabularResult,
    format_number,
    json_ready,
    unit_keys,
)

__all__ = ["Mode", "ModeSet", "ModeTrack", "NamedModes", "modal_analysis", "track_modes",
           "root_properties"]

LN2 = math.log(2.0)
_ALPHA = ("alpha", "w")
_SPEED = ("V", "u")
_RATES = ("q",)
_LENGTHS = ("h", "x")
_REAL_NAMES = {"V": "speed_subsidence", "u": "speed_subsidence", "alpha": "incidence",
               "w": "incidence", "q": "pitch_rate", "theta": "attitude", "h": "height",
               "x": "distance", "omega": "shaft_speed", "m_fuel": "fuel"}


def root_properties(roots: Any) -> dict:
    """Characteristics of one root or a root pair (module docstring).

    Parameters
    ----------
    roots : complex or sequence of complex
        One root, a conjugate pair, or two real roots of one second-order mode.

    Returns
    -------
    dict
        ``wn, zeta, period, t_half, t_double, sigma, omega_d`` (``None`` where undefined,
        NaN for the damping ratio of a first-order mode).
    """
    r = np.atleast_1d(np.asarray(roots, complex))
    if r.size == 1 or abs(r[0].imag) > 0 and np.isclose(r[0], np.conj(r[-1])):
        lam = r[0]
        wn = abs(lam)
        sigma, wd = lam.real, abs(lam.imag)
        if r.size == 1 and wd == 0:
            zeta = float("nan")  # a first-order mode has no damping ratio
        else:
            zeta = -sigma / wn if wn > 0 else float("nan")
    else:  # two real roots of one second-order mode
        l1, l2 = float(r[0].real), float(r[1].real)
        prod = l1 * l2
        wn = math.sqrt(prod) if prod > 0 else math.sqrt(abs(prod))
        zeta = -(l1 + l2) / (2 * wn) if prod > 0 else float("nan")
        sigma, wd = max(l1, l2), 0.0  # the slowest-decaying (or diverging) root governs
    period = 2 * math.pi / wd if wd > 0 else None
    t_half = LN2 / -sigma if sigma < 0 else None
    t_double = LN2 / sigma if sigma > 0 else None
    return {"wn": float(wn), "zeta": float(zeta), "period": period, "t_half": t_half,
            "t_double": t_double, "sigma": float(sigma), "omega_d": float(wd)}


@dataclass
class Mode:
    """One mode: its root(s), characteristics and scaled eigenvector.

    Attributes
    ----------
    name : str
        ``"short_period"``, ``"phugoid"`` or a descriptive name of a real mode.
    roots : ndarray of complex
        One real root, a conjugate pair, or two real roots.
    wn, zeta : float
        Natural frequency (rad/s) and damping ratio.
    period, t_half, t_double : float or None
        Damped period (s); time to half or double amplitude (s).
    shape : dict
        Magnitudes of the scaled eigenvector components (unit norm), per state.
    phase_deg : dict
        Phase of each component relative to the largest, in degrees.
    """

    name: str
    roots: np.ndarray
    wn: float
    zeta: float
    period: float | None
    t_half: float | None
    t_double: float | None
    shape: dict = field(default_factory=dict)
    phase_deg: dict = field(default_factory=dict)

    @classmethod
    def from_roots(cls, name: str, roots: Any, states: Sequence[str], vector: Any, *,
                   norm: float = 1.0, **extra: Any) -> Mode:
        """A mode from its root(s) and its scaled eigenvector.

        Parameters
        ----------
        name : str
            The mode's name.
        roots : complex or sequence of complex
            One root, a conjugate pair, or two real roots of one second-order mode
            (:func:`root_properties`).
        states : sequence of str
            State names (rows of ``vector``).
        vector : ndarray of complex
            The scaled eigenvector.
        norm : float
            Its norm (the magnitudes are divided by it; 1 for a unit vector).
        **extra
            Further fields of ``cls`` (the lateral modes' ``eigenvalue``, ``tau_s``,
            ``phi_beta``).

        Returns
        -------
        Mode
            An instance of ``cls``: characteristics from :func:`root_properties`,
            ``shape`` the magnitudes and ``phase_deg`` the phases relative to the
            largest component.
        """
        roots = np.asarray(roots, complex)
        props = root_properties(roots)
        k = int(np.argmax(np.abs(vector)))
        ref = vector[k] / abs(vector[k]) if abs(vector[k]) > 0 else 1.0
        phase = np.angle(vector / ref) * RAD_TO_DEG
        mags = np.abs(vector) / norm
        return cls(name=name, roots=roots, wn=props["wn"], zeta=props["zeta"],
                   period=props["period"], t_half=props["t_half"],
                   t_double=props["t_double"], shape=dict(zip(states, mags.tolist())),
                   phase_deg=dict(zip(states, phase.tolist())), **extra)

    @property
    def stable(self) -> bool:
        """Whether every root has a negative real part."""
        return bool(np.all(self.roots.real < 0))

    def summary_row(self) -> str:
        """The mode in one line of a summary.

        Returns
        -------
        str
            ``wn``, ``zeta`` and period of an oscillation; the real root(s) and the time
            to half or double amplitude otherwise.
        """
        if len(self.roots) > 1 and np.iscomplexobj(self.roots) and abs(self.roots[0].imag) > 0:
            per = f", period {format_number(self.period)} s" if self.period else ""
            return f"wn {format_number(self.wn)} rad/s, zeta {format_number(self.zeta)}{per}"
        t = (f", t_half {format_number(self.t_half)} s" if self.t_half else
             f", t_double {format_number(self.t_double)} s" if self.t_double else "")
        return ("root" + ("s " if len(self.roots) > 1 else " ")
                + ", ".join(format_number(r.real) for r in self.roots) + f" 1/s{t}")

    def to_dict(self) -> dict:
        """JSON-ready dict (``wn_rad_s``, ``zeta``, ``period_s`` ...; NaN as ``None``).

        Returns
        -------
        dict
            Name, characteristics with units in the keys, roots, shape and phases.
        """
        return json_ready({
            "name": self.name, "wn_rad_s": self.wn, "zeta": self.zeta,
            "period_s": self.period, "t_half_s": self.t_half, "t_double_s": self.t_double,
            "stable": self.stable, "roots": [complex(r) for r in self.roots],
            "shape": dict(self.shape), "phase_deg": dict(self.phase_deg)})


class NamedModes:
    """What a set of identified modes (its ``modes`` list) answers: a mode by name, the
    names, the JSON list (the longitudinal :class:`ModeSet` and the lateral
    :class:`~trimopt.linear.lateral_modes.LateralModes`)."""

    _kind = "mode"  # what a missing name is said to be

    def _expected(self) -> tuple[str, ...]:
        """The names a complete identification has."""
        return ()

    @property
    def message(self) -> str:
        """Which of the expected modes were not identified ('' if all were): the short
        period and phugoid; Dutch roll, roll and spiral (or roll_spiral)."""
        missing = [n for n in self._expected() if n not in self.names()]
        return f"not identified: {', '.join(missing)}" if missing else ""

    def _add_head(self, s: Summary) -> None:
        """Rows before the modes' (the longitudinal set's stability)."""

    def add_to(self, s: Summary) -> Summary:
        """Add one row per mode (:meth:`Mode.summary_row`) to a summary.

        Parameters
        ----------
        s : Summary
            The summary to extend.

        Returns
        -------
        Summary
            ``s``, with the longitudinal set's stability first.
        """
        self._add_head(s)
        for m in self.modes:
            s.add(m.name, m.summary_row())
        return s

    def __getitem__(self, name: str) -> Mode:
        for m in self.modes:
            if m.name == name:
                return m
        raise InputError(f"no {self._kind} {name!r}; modes are " + ", ".join(self.names()))

    def names(self) -> list[str]:
        """Names of the modes.

        Returns
        -------
        list of str
            In identification order (longitudinal: short period, phugoid, then the
            others; lateral: Dutch roll, then roll and spiral or roll_spiral, heading).
        """
        return [m.name for m in self.modes]

    def to_list(self) -> list[dict]:
        """The modes as JSON-ready dicts (the ``modes`` list of ``trimopt linearize``
        and of ``--lateral --json``).

        Returns
        -------
        list of dict
            ``to_dict()`` of every mode.
        """
        return [m.to_dict() for m in self.modes]


@dataclass
class ModeSet(NamedModes, Result):
    """All modes of one linear model (the modal analysis of one point).

    Status ``"converged"`` (an eigen-decomposition always completes); the message says
    when no short period or phugoid was identified.

    Attributes
    ----------
    states : tuple of str
        State names (rows of the eigenvectors).
    eigenvalues : ndarray
        Roots (rad/s).
    eigenvectors : ndarray
        Columns are the (unscaled) right eigenvectors.
    modes : list of Mode
        The identified modes.
    """

    states: tuple
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    modes: list

    @property
    def stable(self) -> bool:
        """Whether every eigenvalue has a negative real part."""
        return bool(np.all(self.eigenvalues.real < 0))

    def _expected(self) -> tuple[str, ...]:
        return ("short_period", "phugoid")

    def _add_head(self, s: Summary) -> None:
        s.add("stable", self.stable)

    def summary_table(self) -> Summary:
        """The modes with their frequencies and damping, then the eigenvalues.

        Returns
        -------
        Summary
            What ``print(modes)`` shows.
        """
        s = Summary(f"ModeSet: {len(self.modes)} modes of {len(self.states)} states "
                    f"({', '.join(self.states)})")
        s.add("status", self.status)
        self.add_to(s)
        ev = [complex(e) for e in self.eigenvalues[:12]]
        s.add("eigenvalues", ", ".join(format_number(e if e.imag else e.real) for e in ev)
              + " rad/s")
        return s.note(self.message)

    def _payload(self) -> dict:
        return {"states": list(self.states), "stable": self.stable,
                "eigenvalues": [complex(e) for e in self.eigenvalues],
                "modes": self.to_list()}


def _scale_vector(states, V0: float, lam: complex, refs=None) -> np.ndarray:
    """Divisors that make eigenvector components comparable (module docstring)."""
    refs = refs or {}
    mag = max(abs(lam), refs.get("_floor", 1e-6))
    s = []
    for n in states:
        if n in _SPEED or n in _ALPHA and n == "w":
            s.append(V0)  # dV/V0; w/V0 ~ alpha
        elif n == "omega":
            s.append(abs(refs.get("omega", 600.0)))  # domega/omega0, like dV/V0
        elif n in _RATES:
            s.append(mag)
        elif n in _LENGTHS:
            s.append(V0 / mag)
        else:
            s.append(1.0)
    return np.array(s)


def _scaled(states, V0, lam, vec, refs=None) -> np.ndarray:
    v = np.asarray(vec, complex) / _scale_vector(states, V0, lam, refs)
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def _fraction(states, v, names) -> float:
    idx = [i for i, s in enumerate(states) if s in names]
    return float(np.sum(np.abs(v[idx]) ** 2)) if idx else 0.0


def _as_matrix(A, states, V0, refs):
    """``(A, states, V0, refs)`` from a matrix or a linearisation, checked."""
    if hasattr(A, "A") and hasattr(A, "states"):
        lin = A
        A, states = lin.A, lin.states
        if V0 is None:
            V0 = float(lin.point.get("V", 30.0))
        if refs is None and "omega" in lin.point:
            refs = {"omega": float(lin.point["omega"])}
    A = np.asarray(A, float)
    states = tuple(states)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] != len(states):
        raise InputError(f"A must be square with one row per state; got shape {A.shape} "
                         f"for states {', '.join(states)}")
    if not np.all(np.isfinite(A)):
        raise InputError("A contains NaN or inf (a point that did not trim?)")
    return A, states, 30.0 if V0 is None else float(V0), refs


def _candidates(ev, tol):
    """Real-root flags, conjugate pairs ``(i, j)`` (positive imaginary part first) and
    real-root indices of the eigenvalues ``ev`` (tiny imaginary parts made real)."""
    scale = max(np.max(np.abs(ev)), 1e-12)
    is_real = np.abs(ev.imag) <= tol * scale
    ev = np.where(is_real, ev.real + 0j, ev)
    pairs, reals = [], []
    for i, lam in enumerate(ev):
        if is_real[i]:
            reals.append(i)
        elif lam.imag > 0:
            j = int(np.argmin(np.abs(ev - np.conj(lam)) + (np.arange(len(ev)) == i) * 1e300))
            pairs.append((i, j))
    return ev, scale, pairs, reals


def _score(c, frac) -> float:
    return min(frac[i] for i in c)


def _identify_short_period_phugoid(ev, states, sv, candidates):
    """The short period (most alpha-dominated candidate) and the phugoid (the rest's most
    speed-and-attitude dominated one, with speed taking part); module docstring."""
    alpha_f = {i: _fraction(states, sv[i], _ALPHA) for i in sv}
    speed_f = {i: _fraction(states, sv[i], _SPEED) for i in sv}
    modes, used = [], set()
    if any(s in states for s in _ALPHA) and candidates:
        sp = max(candidates, key=lambda c: (_score(c, alpha_f), -_score(c, speed_f)))
        if _score(sp, alpha_f) > 0:
            modes.append(_make_mode("short_period", ev, sp, sv, states))
            used |= set(sp)
    rest = [c for c in candidates if not set(c) & used]
    # phugoid: the exchange of speed and attitude, so score the (V, theta) fraction of
    # both roots, and ask that speed take part (> 5 % of the scaled vector)
    # (q/|lambda| and the height h/(V0/|lambda|) move with the attitude, so they count too)
    slow_f = {i: speed_f[i] + _fraction(states, sv[i], ("theta", "q", "h")) for i in sv}
    if any(s in states for s in _SPEED) and rest:
        ph = max(rest, key=lambda c: (_score(c, slow_f), -_score(c, alpha_f)))
        if _score(ph, slow_f) > 0.5 and max(speed_f[i] for i in ph) > 0.05:
            modes.append(_make_mode("phugoid", ev, ph, sv, states))
            used |= set(ph)
    return modes, used


def _name_other_modes(ev, states, sv, pairs, reals, used, scale, modes) -> None:
    """Append the remaining oscillatory pairs and real roots to ``modes``, named by their
    dominant component (repeated names numbered)."""
    for i, j in pairs:
        if i not in used:
            dom = states[int(np.argmax(np.abs(sv[i])))]
            modes.append(_make_mode(f"oscillatory_{dom}", ev, (i, j), sv, states))
            used |= {i, j}
    counts: dict[str, int] = {}
    for i in reals:
        if i in used:
            continue
        mags = np.abs(sv[i])
        if "x" in states and mags[states.index("x")] < 0.99:
            # distance integrates speed: it dominates every slow root; name by the rest
            mags = mags.copy()
            mags[states.index("x")] = 0.0
        dom = states[int(np.argmax(mags))]
        name = _REAL_NAMES.get(dom, f"real_{dom}")
        if abs(ev[i]) <= 1e-9 * scale:
            name = f"{name}_neutral"
        counts[name] = counts.get(name, 0) + 1
        modes.append(_make_mode(name, ev, (i,), sv, states))
    for m in modes:  # number repeated descriptive names
        if counts.get(m.name, 0) > 1:
            k = sum(1 for x in modes[:modes.index(m)] if x.name.startswith(m.name))
            m.name = f"{m.name}_{k + 1}"


def modal_analysis(A: Any, states: Sequence[str] | None = None, V0: float | None = None, *,
                   tol: float = 1e-9, refs: dict | None = None) -> ModeSet:
    """Eigenvalues, eigenvectors and named modes of ``A`` (or of a Linearization).

    Parameters
    ----------
    A : ndarray or Linearization
        State matrix, or a linearisation (its ``A``, ``states`` and trim speed are used).
    states : sequence of str
        State names (ignored when ``A`` is a Linearization; pass ``None``).
    V0 : float, optional
        Trim speed for scaling (default: 30 m/s, or the linearisation's).
    tol : float
        Relative size of an imaginary part below which a root counts as real.
    refs : dict, optional
        Trim values of other scaled states (``omega``: components become
        ``domega/omega0``); taken from the linearisation when given one.

    Returns
    -------
    ModeSet
        The eigen-decomposition and the identified modes.

    Raises
    ------
    InputError
        A matrix that is not square with one row per state, or not finite.

    Examples
    --------
    >>> import numpy as np
    >>> ms = modal_analysis(np.array([[0.0, 1.0], [-4.0, -0.4]]), ["alpha", "q"])
    >>> round(ms.modes[0].wn, 6), round(ms.modes[0].zeta, 6)
    (2.0, 0.1)
    """
    A, states, V0, refs = _as_matrix(A, states, V0, refs)
    ev, vecs = np.linalg.eig(A)
    ev, scale, pairs, reals = _candidates(ev, tol)
    # a neutral root would make V0/|lambda| infinite: floor |lambda| at 1 % of the fastest
    refs = {**(refs or {}), "_floor": 0.01 * scale}
    sv = {i: _scaled(states, V0, ev[i], vecs[:, i], refs) for i in range(len(ev))}
    candidates = [tuple(p) for p in pairs] + list(itertools.combinations(reals, 2))
    modes, used = _identify_short_period_phugoid(ev, states, sv, candidates)
    _name_other_modes(ev, states, sv, pairs, reals, used, scale, modes)
    return ModeSet(states=states, eigenvalues=ev, eigenvectors=vecs, modes=modes)


def _make_mode(name, ev, idx, sv, states) -> Mode:
    roots = ev[list(idx)]
    if len(idx) == 2 and abs(roots[0].imag) > 0:
        roots = np.array([roots[0], np.conj(roots[0])])
    return Mode.from_roots(name, roots, states, sv[idx[0]])


# ---------------------------------------------------------------------------------------
# tracking along a table
# ---------------------------------------------------------------------------------------
@dataclass
class ModeTrack(TabularResult):
    """Eigenvalues followed continuously along a sequence of linear models.

    A table with one row per point (:meth:`table_columns`): the parameter, the status
    (``"invalid"`` where A was not finite), ``wn``, ``zeta`` and period of every
    tracked mode and the eigenvalues of every branch.

    Attributes
    ----------
    parameter : ndarray (N,)
        The sequence's parameter (for example airspeed).
    eigenvalues : ndarray (N, n) complex
        Column k is branch k at every point (no swaps).
    branch_mode : list of str
        Mode name of each branch (from the identification at ``reference`` point).
    wn, zeta : dict
        ``mode name -> (N,)`` arrays.
    period : dict
        ``mode name -> (N,)`` damped period (NaN where not oscillatory).
    reference : int
        Index of the point whose identification names the branches.
    parameter_name : str
        Name of the parameter (``"speed"`` ...), for the table's column key.
    parameter_unit : str
        Its unit (``"m/s"``; ``"-"`` when unknown).
    eigenvalue : dict
        ``mode name -> (N,)`` root of every mode with one real root (the lateral
        ``roll`` and ``spiral``; NaN where the root is complex).
    """

    parameter: np.ndarray
    eigenvalues: np.ndarray
    branch_mode: list
    wn: dict
    zeta: dict
    period: dict
    reference: int
    parameter_name: str = "parameter"
    parameter_unit: str = "-"
    eigenvalue: dict = field(default_factory=dict)

    @property
    def status(self) -> np.ndarray:
        """Per point: ``"converged"``, or ``"invalid"`` where A was not finite."""
        ok = np.all(np.isfinite(self.eigenvalues), axis=1)
        return np.where(ok, "converged", "invalid").astype(object)

    @property
    def message(self) -> str:
        """How many points were skipped ('' when none)."""
        bad = int(np.sum(self.status != "converged"))
        return "" if bad == 0 else f"{bad} points without a finite A matrix were skipped"

    def table_columns(self) -> dict[str, np.ndarray]:
        """Columns: the parameter, status, ``<mode>_wn_rad_s``, ``<mode>_zeta``,
        ``<mode>_period_s`` (``<mode>_eigenvalue_rad_s`` of a one-root mode) and
        ``branch_<k>_<mode>_re`` / ``_im``.

        Returns
        -------
        dict
            Column key -> (N,) array.
        """
        cols = dict(unit_keys(self.parameter_name, self.parameter, self.parameter_unit))
        cols["status"] = self.status
        for name in self.wn:
            cols[f"{name}_wn_rad_s"] = self.wn[name]
            cols[f"{name}_zeta"] = self.zeta[name]
            cols[f"{name}_period_s"] = self.period[name]
            if name in self.eigenvalue:
                cols[f"{name}_eigenvalue_rad_s"] = self.eigenvalue[name]
        for b, name in enumerate(self.branch_mode):
            cols[f"branch_{b}_{name}_re"] = self.eigenvalues[:, b].real
            cols[f"branch_{b}_{name}_im"] = self.eigenvalues[:, b].imag
        return cols

    def _payload(self) -> dict:
        return {"parameter_name": self.parameter_name, "branch_mode": list(self.branch_mode),
                "reference": self.reference, "points": self.records()}


def _match(prev_ev, prev_vec, ev, vec):
    """Permutation of (ev, vec) that best continues (prev_ev, prev_vec)."""
    n = len(ev)
    scale = max(np.max(np.abs(prev_ev)), 1e-12)
    dist = np.abs(prev_ev[:, None] - ev[None, :]) / scale
    pv = prev_vec / np.maximum(np.linalg.norm(prev_vec, axis=0), 1e-300)
    cv = vec / np.maximum(np.linalg.norm(vec, axis=0), 1e-300)
    sim = np.abs(pv.conj().T @ cv)
    cost = dist + 0.1 * (1 - sim)
    if n <= 7:
        best = min(itertools.permutations(range(n)),
                   key=lambda p: sum(cost[i, p[i]] for i in range(n)))
        return list(best)
    perm, free = [-1] * n, set(range(n))  # greedy for large systems
    for i in np.argsort(np.min(cost, axis=1)):
        j = min(free, key=lambda j: cost[i, j])
        perm[i] = j
        free.remove(j)
    return perm


def track_modes(As: np.ndarray, states: Sequence[str], parameter: np.ndarray,
                V0: np.ndarray | float | None = None, reference: int | None = None, *,
                parameter_name: str = "parameter", parameter_unit: str = "-",
                identify: Any = None) -> ModeTrack:
    """Follow the eigenvalues along a sequence of A matrices so that branches do not swap.

    Parameters
    ----------
    As : ndarray (N, n, n)
        State matrices in sequence order (for example increasing airspeed); NaN matrices
        (points that did not trim) are skipped.
    states : sequence of str
        State names.
    parameter : array_like (N,)
        The sequence's parameter.
    V0 : array_like (N,), optional
        Trim speed at each point for the eigenvector scaling (default 30 m/s).
    reference : int, optional
        Point whose mode identification names the branches (default the middle valid
        point).
    parameter_name, parameter_unit : str
        Name and unit of the parameter for the table (``"speed"``, ``"m/s"``).
    identify : callable, optional
        ``identify(A, states, V0)`` returning an object with ``.modes`` (each with
        ``name`` and ``roots``) that names the branches at the reference point: default
        :func:`modal_analysis` (longitudinal modes); the lateral modes (``dutch_roll``,
        ``roll``, ``spiral``) with :func:`trimopt.linear.lateral_modes.lateral_modes`.

    Returns
    -------
    ModeTrack
        Branch eigenvalues and the per-mode frequency, damping and period.

    Raises
    ------
    InputError
        No point has a finite A matrix.
    """
    As = np.asarray(As, float)
    N, n = As.shape[0], As.shape[1]
    par = np.asarray(parameter, float).ravel()
    V0s = np.full(N, 30.0) if V0 is None else np.broadcast_to(np.asarray(V0, float), (N,))
    valid = np.array([np.all(np.isfinite(a)) for a in As])
    if not valid.any():
        raise InputError("track_modes: no point has a finite A matrix")
    ev = np.full((N, n), np.nan + 0j)
    vecs = np.full((N, n, n), np.nan + 0j)
    prev = None
    for k in range(N):
        if not valid[k]:
            continue
        e, v = np.linalg.eig(As[k])
        if prev is not None:
            p = _match(prev[0], prev[1], e, v)
            e, v = e[p], v[:, p]
        ev[k], vecs[k] = e, v
        prev = (e, v)
    vidx = np.flatnonzero(valid)
    ref = int(vidx[len(vidx) // 2]) if reference is None else int(reference)
    ms = (modal_analysis if identify is None else identify)(As[ref], states, V0s[ref])
    branch_mode = ["?"] * n
    for m in ms.modes:
        for r in m.roots:
            cand = [b for b in range(n) if branch_mode[b] == "?"]
            b = min(cand, key=lambda b: abs(ev[ref, b] - r))
            branch_mode[b] = m.name
    wn, zeta, period, real = {}, {}, {}, {}
    for m in ms.modes:
        bs = [b for b in range(n) if branch_mode[b] == m.name]
        w, z, T = (np.full(N, np.nan) for _ in range(3))
        for k in vidx:
            pr = root_properties(ev[k, bs])
            w[k], z[k] = pr["wn"], pr["zeta"]
            T[k] = pr["period"] if pr["period"] is not None else np.nan
        wn[m.name], zeta[m.name], period[m.name] = w, z, T
        if len(bs) == 1:
            e = ev[:, bs[0]]
            with np.errstate(invalid="ignore"):
                real[m.name] = np.where(np.abs(e.imag) <= 1e-9 * np.abs(e), e.real, np.nan)
    return ModeTrack(parameter=par, eigenvalues=ev, branch_mode=branch_mode, wn=wn,
                     zeta=zeta, period=period, reference=ref, parameter_name=parameter_name,
                     parameter_unit=parameter_unit, eigenvalue=real)
