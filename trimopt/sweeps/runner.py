"""Run a sweep: a grid's chunks through a plan's mapped Function, here or on an executor,
kept in memory or committed to a store, then the grid-wide retries.

:func:`run_chunks` is the loop of the one batch engine; what is evaluated and how a
chunk's answers are judged comes from the *plan* it is given (the trim engine's
:class:`trimopt.steady.engine.TrimPlan`), so this module imports nothing of the analyses
and every one of them can stand on it. The loop builds each chunk's inputs from the
chunk's index range (never the whole grid), ships them to the executor (or evaluates them
here), has the plan finish each chunk as it arrives, and commits it to the store or keeps
it. Points a chunk could not settle alone (warm starts from converged neighbours, which
may lie in other chunks) are retried once every chunk is done, over the whole grid, by
the plan's ``settle``; with a store the changed chunks are rewritten in one transaction.
Chunk boundaries depend only on ``chunk_size``, and no answer depends on them, so the
table is the same, bit for bit, whichever chunking, store or executor ran it.

A plan provides ``chunk_size``, ``model_hash``, ``direct`` (names of Function outputs the
loop may let the Function write straight into whole-grid arrays), ``options()``,
``names()``, ``inputs(cols)``, ``function()``, ``task()``, ``finish(index, start, cols,
c, ev)`` (a :class:`~trimopt.sweeps.batch.ChunkResult`) and ``settle(grid, pending,
access)``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from trimopt.sweeps.batch import evaluate
from trimopt.sweeps.executors import map_chunks
from trimopt.sweeps.grid import AXES, Grid

if TYPE_CHECKING:
    from trimopt.sweeps.store import SweepStore  # imported when a store is used (sqlite3)

__all__ = ["Sweep", "run_chunks", "concat_chunks", "grid_from_meta", "grid_meta",
           "CHUNK_SIZE", "SPARSE"]

CHUNK_SIZE = 8192

SPARSE = (("reason_index", ("reason_text",)), ("last_index", ("x_last", "u_last")))
"""Arrays held only for some points: an index array (into the chunk, or the grid once
joined) and the value arrays that go with it."""
_SPARSE_KEYS = {k for ik, vks in SPARSE for k in (ik, *vks)}
_INDEX_KEYS = {ik for ik, _ in SPARSE}


@dataclass
class Sweep:
    """What a sweep did, and its results when they were kept in memory.

    Attributes
    ----------
    table : TrimTable or None
        The whole table (None with ``collect=False``).
    linear : LinearizationBatch or None
        A, B, C, D at every point when the sweep linearised (and collected).
    store : str
        The store file ('' without one).
    chunks, computed, skipped : int
        Chunks of the grid, chunks computed now, chunks already in the store.
    fallback : int
        Points computed now that needed a retry beyond the fused pass.
    seconds : float
        Wall time.
    model_hash : str
        SHA-256 of the fused Function (the model's equations and data).
    extra : dict
        Anything else the caller records.
    """

    table: object = None
    linear: object = None
    store: str = ""
    chunks: int = 0
    computed: int = 0
    skipped: int = 0
    fallback: int = 0
    seconds: float = 0.0
    model_hash: str = ""
    extra: dict = field(default_factory=dict)


def grid_meta(grid: Grid) -> dict:
    """The JSON-ready description of a grid that a store records.

    Parameters
    ----------
    grid : Grid
        The sweep's grid.

    Returns
    -------
    dict
    """
    out = {"values": {k: np.asarray(v).tolist() for k, v in grid.values.items()},
           "axes": list(grid.axes), "load_factor": grid.load_factor}
    if grid.names != AXES:
        out["names"] = list(grid.names)
    return out


def grid_from_meta(meta: dict) -> Grid:
    """The :class:`Grid` recorded in a store's metadata.

    Parameters
    ----------
    meta : dict
        ``SweepStore.meta``.

    Returns
    -------
    Grid
    """
    g = meta["grid"]
    return Grid(values={k: np.asarray(v, float) for k, v in g["values"].items()},
                axes=tuple(g["axes"]), load_factor=g["load_factor"],
                names=tuple(g.get("names", AXES)))


def run_chunks(plan: Any, grid: Grid, *, executor: Any = None, store: Any = None,
               resume: bool = False, collect: bool = True,
               progress: Callable[[int, int], None] | None = None,
               max_pending: int | None = None) -> tuple[dict | None, Sweep]:
    """Evaluate and finish every chunk of ``grid``, then settle the points left over.

    Parameters
    ----------
    plan : TrimPlan
        What to evaluate and how to judge it (see the module docstring).
    grid : Grid
        From :func:`trimopt.sweeps.grid.make_grid`.
    executor : concurrent.futures.Executor, optional
        Process pool, Dask client executor, ... (None: this process).
    store : path, optional
        SQLite file committing each chunk (see :mod:`trimopt.sweeps.store`).
    resume : bool
        Continue the chunks missing from ``store`` (refused if it holds another sweep).
    collect : bool
        Return the whole sweep's arrays (from memory, or read back from the store).
    progress : callable, optional
        ``progress(chunks_done, chunks_total)`` after each committed chunk.
    max_pending : int, optional
        Chunks in flight on the executor.

    Returns
    -------
    arrays : dict or None
        Point-major arrays of the whole grid (None with ``collect=False``).
    sweep : Sweep
        Counts and timing (``table`` and ``linear`` left for the caller).
    """
    t0 = time.perf_counter()
    cs = plan.chunk_size
    N = grid.size
    n_chunks = -(-N // cs)
    db = None
    done: set = set()
    if store is not None:
        meta = {"model": plan.model.name, "model_hash": plan.model_hash,
                "grid_digest": grid.digest(), "grid": grid_meta(grid),
                "options": plan.options(), "n_points": N, "chunk_size": cs,
                "n_chunks": n_chunks, "names": plan.names()}
        from trimopt.sweeps.store import SweepStore

        db = SweepStore(store, meta, resume=resume)
        done = db.done()
    todo = [k for k in range(n_chunks) if k not in done]
    conds: dict[int, tuple] = {}
    codes = np.full(N, -1, np.int8)  # status code of every point, for the retries
    pending: list[np.ndarray] = []
    fallback = 0

    def items():
        for k in todo:
            start, stop = k * cs, min((k + 1) * cs, N)
            cols = grid.columns(start, stop)
            z0, c = plan.inputs(cols)
            conds[k] = (start, cols, c)
            yield k, ((z0, c) if executor is not None else (z0, c, start))

    direct = {} if executor is None and db is None and collect else None
    task = plan.task() if executor is not None else _LocalTask(plan, direct, N)
    kept: dict[str, Any] = {}
    n_done = len(done)
    whole = None
    try:
        for k, ev in map_chunks(task, items(), executor, max_pending=max_pending):
            start, cols, c = conds.pop(k)
            res = plan.finish(k, start, cols, c, ev)
            fallback += res.fallback
            arr = res.arrays
            codes[res.start:res.stop] = arr["status"]
            pending.append(res.pending)
            if db is not None:
                db.put(k, res.start, res.stop, arr)
            elif collect:
                if direct is not None and not kept:
                    kept.update(direct.get("views", {}))
                _fill(kept, arr, start, N)
            n_done += 1
            if progress is not None:
                progress(n_done, n_chunks)
        if db is not None:
            db.require_complete()
            if not db.meta.get("settled"):
                for k in sorted(done):  # chunks of an earlier run: their statuses
                    s0, s1, arr = db.chunk(k)
                    codes[s0:s1] = arr["status"]
                    pending.append(np.flatnonzero(arr["pending"]) + s0)
                access = _StoreAccess(db, cs, codes)
                plan.settle(grid, _joined(pending), access)
                access.commit()
            if collect:
                whole = concat_chunks(db.chunks())
        elif collect:
            whole = _filled(kept)
            access = _MemoryAccess(whole, codes)
            plan.settle(grid, _joined(pending), access)
            access.commit()
    finally:
        if db is not None:
            db.close()
    sweep = Sweep(store=str(store or ""), chunks=n_chunks, computed=len(todo),
                  skipped=len(done), fallback=fallback, seconds=time.perf_counter() - t0,
                  model_hash=plan.model_hash)
    return whole, sweep


def _joined(parts: list) -> np.ndarray:
    parts = [np.asarray(p, np.int64) for p in parts if len(p)]
    return np.sort(np.concatenate(parts)) if parts else np.zeros(0, np.int64)


class _Access:
    """Rows of a sweep's points by flat index, for the grid-wide retries."""

    def __init__(self, codes: np.ndarray):
        self.codes = codes

    def solved(self, index: np.ndarray) -> np.ndarray:
        """Whether each point is a numerical solution (converged or outside a bound)."""
        c = self.codes[np.asarray(index, np.int64)]
        return (c == 0) | (c == 1)

    @staticmethod
    def _put_rows(arr: dict, local: np.ndarray, rows: dict) -> None:
        for ik, vks in SPARSE:
            if ik not in rows:
                continue
            old = np.asarray(arr[ik], np.int64)
            keep = ~np.isin(old, local)
            idx = np.concatenate([old[keep], local[np.asarray(rows[ik], np.int64)]])
            order = np.argsort(idx, kind="stable")
            arr[ik] = idx[order]
            for vk in vks:
                arr[vk] = np.concatenate([np.asarray(arr[vk])[keep],
                                          np.asarray(rows[vk])])[order]
        for name, v in rows.items():
            if name not in _SPARSE_KEYS:
                arr[name][local] = v


def _subset(rows: dict, sel: np.ndarray) -> dict:
    """The rows selected by the mask ``sel``, sparse groups re-indexed."""
    pos = np.cumsum(sel) - 1
    out = {k: np.asarray(v)[sel] for k, v in rows.items() if k not in _SPARSE_KEYS}
    for ik, vks in SPARSE:
        if ik in rows:
            idx = np.asarray(rows[ik], np.int64)
            take = sel[idx] if idx.size else np.zeros(0, bool)
            out[ik] = pos[idx[take]]
            for vk in vks:
                out[vk] = np.asarray(rows[vk])[take]
    return out


class _MemoryAccess(_Access):
    def __init__(self, whole: dict, codes: np.ndarray):
        super().__init__(codes)
        self.whole = whole

    def get(self, index: np.ndarray, names) -> dict:
        return {n: self.whole[n][index] for n in names}

    def put(self, index: np.ndarray, rows: dict) -> None:
        self._put_rows(self.whole, np.asarray(index, np.int64), rows)
        if "status" in rows:
            self.codes[index] = rows["status"]

    def commit(self) -> None:
        pass


class _StoreAccess(_Access):
    def __init__(self, db: SweepStore, chunk_size: int, codes: np.ndarray):
        super().__init__(codes)
        self.db, self.cs = db, chunk_size
        self.loaded: dict[int, tuple] = {}
        self.dirty: set = set()

    def _chunk(self, k: int) -> tuple:
        if k not in self.loaded:
            self.loaded[k] = self.db.chunk(k)
        return self.loaded[k]

    def get(self, index: np.ndarray, names) -> dict:
        index = np.asarray(index, np.int64)
        out = {}
        for k in np.unique(index // self.cs):
            s0, _, arr = self._chunk(int(k))
            sel = index // self.cs == k
            for n in names:
                if n not in out:
                    out[n] = np.empty((len(index), *arr[n].shape[1:]), arr[n].dtype)
                out[n][sel] = arr[n][index[sel] - s0]
        return out

    def put(self, index: np.ndarray, rows: dict) -> None:
        index = np.asarray(index, np.int64)
        for k in np.unique(index // self.cs):
            s0, _, arr = self._chunk(int(k))
            sel = index // self.cs == k
            self._put_rows(arr, index[sel] - s0, _subset(rows, sel))
            self.dirty.add(int(k))
        if "status" in rows:
            self.codes[index] = rows["status"]

    def commit(self) -> None:
        # the changed chunks and the "settled" mark in one transaction: a resumed sweep
        # either sees the retries' answers or retries again from the same start
        self.db.rewrite({k: self.loaded[k][2] for k in sorted(self.dirty)},
                        {"settled": True})


def _fill(kept: dict, arr: dict, start: int, N: int) -> None:
    """Write a chunk's arrays into preallocated whole-grid arrays (no concatenation)."""
    n = len(arr["status"])
    for k, v in arr.items():
        if k in _SPARSE_KEYS:
            kept.setdefault(k, []).append(v + start if k in _INDEX_KEYS else v)
            continue
        if k not in kept:
            kept[k] = np.empty((N, *v.shape[1:]), v.dtype)
        dest = kept[k][start:start + n]
        if not np.may_share_memory(dest, v):  # else: evaluated in place already
            dest[...] = v


def _filled(kept: dict) -> dict:
    out = {k: v for k, v in kept.items() if k not in _SPARSE_KEYS}
    for k in _SPARSE_KEYS:
        if k in kept:
            out[k] = np.concatenate(kept[k])
    return out


def concat_chunks(chunks: Any) -> dict[str, np.ndarray]:
    """Concatenate chunks' arrays (``reason_index`` made global).

    Parameters
    ----------
    chunks : iterable of (start, stop, arrays)
        In grid order (as ``SweepStore.chunks()`` yields them).

    Returns
    -------
    dict
    """
    parts: dict[str, list] = {}
    for start, _, arr in chunks:
        for k, v in arr.items():
            parts.setdefault(k, []).append(v + start if k in _INDEX_KEYS else v)
    return {k: np.concatenate(v) for k, v in parts.items()}


class _LocalTask:
    """Evaluates chunks in this process with the plan's (compiled) Function.

    With ``direct`` (a dict, when the whole sweep is collected in memory) the outputs
    named in ``plan.direct`` are written by the Function straight into whole-grid arrays
    (no copy); ``direct["views"]`` then holds those arrays.
    """

    def __init__(self, plan: Any, direct: dict | None = None, N: int = 0):
        self.plan = plan
        self.direct = direct
        self.N = N
        self.fns: dict = {}  # points -> Function, looked up once per sweep

    def _buffers(self, fn) -> dict:
        if "full" not in self.direct:
            K = fn.size2_in(1)
            full = {}
            for i in range(fn.n_out()):
                name = fn.name_out(i)
                if name in self.plan.direct:
                    full[name] = np.empty((self.N, fn.size1_out(i) * fn.size2_out(i) // K))
            self.direct["full"] = full
            self.direct["views"] = dict(full)
        return self.direct["full"]

    def __call__(self, z0, c, start=None):
        M = c.shape[1]
        fn = self.fns.get(M)
        if fn is None:
            fn = self.fns[M] = self.plan.function(M)
        out = None
        if self.direct is not None and start is not None:
            out = {k: v[start:start + M] for k, v in self._buffers(fn).items()}
        return evaluate(fn, z0, c, out)
