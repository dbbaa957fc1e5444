"""The references a flap schedule is compared with: the trims at zero flap, the trims
that follow the Eq. 4.1 law (:mod:`trimopt.steady.flap_law`), and a dense scan of trims
over the flap angle.

Every one of them is trimmed on the batch engine (:meth:`trimopt.steady.engine.TrimPlan.
solve`, the fused Newton steps compiled through the cache, then continued Newton), with
a plan of :data:`REFERENCE_CHUNK` points per call: one library serves every schedule of
a model, and a call of a few tens of speeds is not padded to a table's chunk. Without a
compiler, with ``TRIMOPT_NO_COMPILE=1`` or ``compile=False`` the same Function runs in the
CasADi virtual machine (the same numbers, tested to 1e-12).
"""

from __future__ import annotations

import numpy as np

from trimopt.physics.drag import DRAG_TERMS
from trimopt.steady.engine import TrimPlan, cached_plan
from trimopt.steady.flap_law import law_constants, law_trim

__all__: list[str] = []

REFERENCE_CHUNK = 64
"""Points per call of the references' compiled Function."""


def _plan(model, compile=None) -> TrimPlan:
    """The batch engine's straight-flight plan of the references (speed and flap fixed)."""
    return cached_plan(TrimPlan, model, chunk_size=REFERENCE_CHUNK, compile=compile)


def _objective_values(model, problem, z, c, output):
    N = c.shape[1]
    fn = problem.xup_fn.map(N) if N > 1 else problem.xup_fn
    x, u, p = fn(z, c)
    g = model.g.map(N) if N > 1 else model.g
    y = np.array(g(x, u, p))
    return y, np.array(u)


def _drag_parts(model, y):
    """The drag's parts in N (``qbar S CD_k``), shape (N, 4); NaN without parts."""
    N = y.shape[1]
    if not all(k in model.outputs for k in DRAG_TERMS):
        return np.full((N, len(DRAG_TERMS)), np.nan)
    S = model.data.sections["geometry"]["S"]
    qS = y[model.outputs.index("qbar")] * S
    return np.stack([qS * y[model.outputs.index(k)] for k in DRAG_TERMS], axis=1)


def _bounds_hit(model, problem, z, tol=1e-6):
    """Per point, the unknowns on a bound (``"elevator:lower"``), as the NLP names them."""
    out = [[] for _ in range(z.shape[1])]
    for i, n in enumerate(problem.unknowns):
        if n in model.bounds:
            lo, hi = model.bounds[n]
            t = tol * max(1.0, hi - lo)
            for j in range(z.shape[1]):
                if abs(z[i, j] - lo) <= t:
                    out[j].append(f"{n}:lower")
                elif abs(z[i, j] - hi) <= t:
                    out[j].append(f"{n}:upper")
    return out


def _within_bounds(model, problem, z, tol=1e-9):
    ok = np.ones(z.shape[1], bool)
    for i, n in enumerate(problem.unknowns):
        if n in model.bounds:
            lo, hi = model.bounds[n]
            ok &= (z[i] >= lo - tol) & (z[i] <= hi + tol)
    return ok


def _zero_flap_trims(model, altitude, gamma, M, V, output, compile=None) -> dict:
    """Zero-flap trims: the reference objective and the cold start of the NLP sweep."""
    plan = _plan(model, compile)
    tp0 = plan.problem
    C0 = tp0.conditions(altitude, gamma, 1.0, M, {"V": V, "flap": np.zeros(V.size)})
    sol = plan.solve(tp0.guess(C0), C0)
    z0, F0, y0 = sol["z"], sol["F"], sol["y"]
    ok0 = np.all(np.abs(F0) < 1e-8, axis=0) & _within_bounds(model, tp0, z0)
    value = np.where(ok0, y0[model.outputs.index(output)], np.nan)
    parts = np.where(ok0[:, None], _drag_parts(model, y0), np.nan)
    converged = np.all(np.abs(F0) < 1e-8, axis=0)
    active = [a if ok else (["untrimmable within the bounds"] if conv else ["no trim"])
              for a, ok, conv in zip(_bounds_hit(model, tp0, z0), ok0, converged)]
    return {"problem": tp0, "z": z0, "ok": ok0, "value": value, "parts": parts,
            "active": active, "plan": plan}


def _law_references(model, tp, C, zero, altitude, gamma, M, V, output, frange,
                    compile=None):
    """Flap, objective and drag parts (N, shape (N, 4)) of the Eq. 4.1 law trims
    (saturated at the flap's travel)."""
    N = V.size
    flap_law, value_law = np.full(N, np.nan), np.full(N, np.nan)
    parts = np.full((N, len(DRAG_TERMS)), np.nan)
    if law_constants(model) is None:
        return flap_law, value_law, parts
    tp0, z0 = zero["problem"], zero["z"]
    zl_guess = np.vstack([z0[tp0.unknowns.index(n)] if n in tp0.unknowns else np.zeros(N)
                          for n in tp.unknowns])
    zl, Fl, _, _ = law_trim(model, C, zl_guess, compile=compile)
    okl = np.all(np.abs(Fl) < 1e-8, axis=0) & _within_bounds(model, tp, zl)
    yl, ul = _objective_values(model, tp, zl, C, output)
    flap_law = np.where(okl, ul[model.inputs.index("flap")], np.nan)
    value_law = np.where(okl, yl[model.outputs.index(output)], np.nan)
    parts = np.where(okl[:, None], _drag_parts(model, yl), np.nan)
    # Where the law asks for more than the flap's travel, the thesis's flap controller
    # saturates at the deflection limit (Sec. 4.3.2): trim there.
    flo, fhi = frange
    fi = tp.unknowns.index("flap")
    sat = ~okl & np.all(np.abs(Fl) < 1e-8, axis=0) & ((zl[fi] > fhi) | (zl[fi] < flo))
    if sat.any():
        fs = np.clip(zl[fi, sat], flo, fhi)
        Cs = tp0.conditions(altitude, gamma, 1.0, M[sat], {"V": V[sat], "flap": fs})
        ss = zero["plan"].solve(z0[:, sat], Cs)
        zs, Fs, ys = ss["z"], ss["F"], ss["y"]
        oks = np.all(np.abs(Fs) < 1e-8, axis=0) & _within_bounds(model, tp0, zs)
        flap_law[sat] = np.where(oks, fs, np.nan)
        value_law[sat] = np.where(oks, ys[model.outputs.index(output)], np.nan)
        parts[sat] = np.where(oks[:, None], _drag_parts(model, ys), np.nan)
    return flap_law, value_law, parts


def _dense_scan(model, plan, z0, altitude, gamma, M, V, output, flap_range, n):
    """Best trim over ``n`` flap angles per speed (Newton on the batch engine's ``plan``,
    continued outward from zero).

    Returns ``(flap, value)`` of the best converged in-bounds scan point per speed.
    """
    N = V.size
    lo, hi = flap_range
    grid = np.linspace(lo, hi, n)
    best_v = np.full(N, np.inf)
    best_f = np.full(N, np.nan)
    start = int(np.argmin(np.abs(grid)))
    oi = model.outputs.index(output)
    tp0 = plan.problem
    for direction in (range(start, n), range(start, -1, -1)):
        z = z0.copy()
        for k in direction:
            C = tp0.conditions(altitude, gamma, 1.0, M, {"V": V, "flap": np.full(N, grid[k])})
            sol = plan.solve(z, C)
            z_new, F = sol["z"], sol["F"]
            ok = np.all(np.abs(F) < 1e-8, axis=0)
            inb = ok & _within_bounds(model, tp0, z_new)
            z = np.where(ok[None, :], z_new, z)
            v = np.where(inb, sol["y"][oi], np.inf)
            better = v < best_v
            best_v[better] = v[better]
            best_f[better] = grid[k]
    best_v[~np.isfinite(best_v)] = np.nan
    return best_f, best_v
