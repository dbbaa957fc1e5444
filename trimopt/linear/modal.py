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
from dataclasses import dataclass, field

import numpy as np

from trimopt.errors import InputError

__all__ = ["Mode", "ModeSet", "ModeTrack", "modal_analysis", "track_modes", "root_properties"]

LN2 = math.log(2.0)
_ALPHA = ("alpha", "w")
_SPEED = ("V", "u")
_RATES = ("q",)
_LENGTHS = ("h", "x")
_REAL_NAMES = {"V": "speed_subsidence", "u": "speed_subsidence", "alpha": "incidence",
               "w": "incidence", "q": "pitch_rate", "theta": "attitude", "h": "height",
               "x": "distance", "omega": "shaft_speed", "m_fuel": "fuel"}


def root_properties(roots) -> dict:
    """``wn, zeta, period, t_half, t_double, sigma, omega_d`` of one root or a root pair."""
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

    @property
    def stable(self) -> bool:
        return bool(np.all(self.roots.real < 0))

    def to_dict(self) -> dict:
        def num(v):
            return None if v is None or not math.isfinite(v) else float(v)

        return {"name": self.name, "wn_rad_s": num(self.wn), "zeta": num(self.zeta),
                "period_s": num(self.period), "t_half_s": num(self.t_half),
                "t_double_s": num(self.t_double), "stable": self.stable,
                "roots": [{"re": float(r.real), "im": float(r.imag)} for r in self.roots],
                "shape": {k: float(v) for k, v in self.shape.items()},
                "phase_deg": {k: float(v) for k, v in self.phase_deg.items()}}


@dataclass
class ModeSet:
    """All modes of one linear model.

    Attributes
    ----------
    states : tuple of str
    eigenvalues : ndarray
    eigenvectors : ndarray
        Columns are the (unscaled) right eigenvectors.
    modes : list of Mode
    """

    states: tuple
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    modes: list

    @property
    def stable(self) -> bool:
        return bool(np.all(self.eigenvalues.real < 0))

    def __getitem__(self, name: str) -> Mode:
        for m in self.modes:
            if m.name == name:
                return m
        raise InputError(f"no mode {name!r}; modes are "
                         + ", ".join(m.name for m in self.modes))

    def names(self) -> list[str]:
        return [m.name for m in self.modes]

    def to_list(self) -> list[dict]:
        return [m.to_dict() for m in self.modes]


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


def modal_analysis(A, states=None, V0: float | None = None, *, tol: float = 1e-9,
                   refs: dict | None = None) -> ModeSet:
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

    Examples
    --------
    >>> import numpy as np
    >>> ms = modal_analysis(np.array([[0.0, 1.0], [-4.0, -0.4]]), ["alpha", "q"])
    >>> round(ms.modes[0].wn, 6), round(ms.modes[0].zeta, 6)
    (2.0, 0.1)
    """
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
    V0 = 30.0 if V0 is None else float(V0)
    ev, vecs = np.linalg.eig(A)
    scale = max(np.max(np.abs(ev)), 1e-12)
    is_real = np.abs(ev.imag) <= tol * scale
    ev = np.where(is_real, ev.real + 0j, ev)
    # candidate modes: conjugate pairs (positive imaginary part) and single real roots
    pairs, reals = [], []
    for i, lam in enumerate(ev):
        if is_real[i]:
            reals.append(i)
        elif lam.imag > 0:
            j = int(np.argmin(np.abs(ev - np.conj(lam)) + (np.arange(len(ev)) == i) * 1e300))
            pairs.append((i, j))
    # a neutral root would make V0/|lambda| infinite: floor |lambda| at 1 % of the fastest
    refs = {**(refs or {}), "_floor": 0.01 * scale}
    sv = {i: _scaled(states, V0, ev[i], vecs[:, i], refs) for i in range(len(ev))}
    alpha_f = {i: _fraction(states, sv[i], _ALPHA) for i in sv}
    speed_f = {i: _fraction(states, sv[i], _SPEED) for i in sv}
    candidates = [tuple(p) for p in pairs] + list(itertools.combinations(reals, 2))

    def score(c, frac):
        return min(frac[i] for i in c)

    modes, used = [], set()
    if any(s in states for s in _ALPHA) and candidates:
        sp = max(candidates, key=lambda c: (score(c, alpha_f), -score(c, speed_f)))
        if score(sp, alpha_f) > 0:
            modes.append(_make_mode("short_period", ev, sp, sv, states))
            used |= set(sp)
    rest = [c for c in candidates if not set(c) & used]
    # phugoid: the exchange of speed and attitude, so score the (V, theta) fraction of
    # both roots, and ask that speed take part (> 5 % of the scaled vector)
    # (q/|lambda| and the height h/(V0/|lambda|) move with the attitude, so they count too)
    slow_f = {i: speed_f[i] + _fraction(states, sv[i], ("theta", "q", "h")) for i in sv}
    if any(s in states for s in _SPEED) and rest:
        ph = max(rest, key=lambda c: (score(c, slow_f), -score(c, alpha_f)))
        if score(ph, slow_f) > 0.5 and max(speed_f[i] for i in ph) > 0.05:
            modes.append(_make_mode("phugoid", ev, ph, sv, states))
            used |= set(ph)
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
    return ModeSet(states=states, eigenvalues=ev, eigenvectors=vecs, modes=modes)


def _make_mode(name, ev, idx, sv, states) -> Mode:
    roots = ev[list(idx)]
    if len(idx) == 2 and abs(roots[0].imag) > 0:
        roots = np.array([roots[0], np.conj(roots[0])])
    props = root_properties(roots)
    v = sv[idx[0]]
    k = int(np.argmax(np.abs(v)))
    ref = v[k] / abs(v[k]) if abs(v[k]) > 0 else 1.0
    phase = np.degrees(np.angle(v / ref))
    return Mode(name=name, roots=roots, wn=props["wn"], zeta=props["zeta"],
                period=props["period"], t_half=props["t_half"], t_double=props["t_double"],
                shape=dict(zip(states, np.abs(v).tolist())),
                phase_deg=dict(zip(states, phase.tolist())))


# ---------------------------------------------------------------------------------------
# tracking along a table
# ---------------------------------------------------------------------------------------
@dataclass
class ModeTrack:
    """Eigenvalues followed continuously along a sequence of linear models.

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
    """

    parameter: np.ndarray
    eigenvalues: np.ndarray
    branch_mode: list
    wn: dict
    zeta: dict
    period: dict
    reference: int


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


def track_modes(As, states, parameter, V0=None, reference: int | None = None) -> ModeTrack:
    """Follow the eigenvalues along a sequence of A matrices so that branches do not swap.

    Parameters
    ----------
    As : ndarray (N, n, n)
        State matrices in sequence order (for example increasing airspeed); NaN matrices
        (points that did not trim) are skipped.
    states : sequence of str
    parameter : array_like (N,)
    V0 : array_like (N,), optional
        Trim speed at each point for the eigenvector scaling (default ``parameter`` if it
        looks like a speed, else 30 m/s).
    reference : int, optional
        Point whose mode identification names the branches (default the middle valid
        point).

    Returns
    -------
    ModeTrack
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
    ms = modal_analysis(As[ref], states, V0s[ref])
    branch_mode = ["?"] * n
    for m in ms.modes:
        for r in m.roots:
            cand = [b for b in range(n) if branch_mode[b] == "?"]
            b = min(cand, key=lambda b: abs(ev[ref, b] - r))
            branch_mode[b] = m.name
    wn, zeta, period = {}, {}, {}
    for m in ms.modes:
        bs = [b for b in range(n) if branch_mode[b] == m.name]
        w, z, T = (np.full(N, np.nan) for _ in range(3))
        for k in vidx:
            pr = root_properties(ev[k, bs])
            w[k], z[k] = pr["wn"], pr["zeta"]
            T[k] = pr["period"] if pr["period"] is not None else np.nan
        wn[m.name], zeta[m.name], period[m.name] = w, z, T
    return ModeTrack(parameter=par, eigenvalues=ev, branch_mode=branch_mode, wn=wn,
                     zeta=zeta, period=period, reference=ref)
