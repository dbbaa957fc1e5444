"""The batch trim engine: one fused, compiled Function per model, chunks, one set of
retries, one status logic, for every trim table.

One Function does, for every point, :data:`NEWTON_STEPS` Newton steps on the trim
equations from the lift-balance start and evaluates the states, inputs, outputs and
dynamics at the answer (and, when a linear part is given, the Jacobians A, B, C, D there
in the same pass). It is mapped over ``chunk_size`` points, compiled once per model and
chunk size through the compiled-Function cache (keyed by the Function's serialisation,
so an imported JSBSim aircraft is keyed by its file's content) and run by the generic
loop of :mod:`trimopt.sweeps.runner` in memory, into a store or on an executor.

Retries, the same for every point whichever chunk it is in:

1. a point whose residual is not below ``tol`` after the fused steps continues Newton
   from where they stopped (``max_iter`` iterations, :func:`solve_newton_batch`);
2. once every chunk is done, points still unsolved are warm-started from converged grid
   neighbours (in grid order, as often as that makes progress), then
3. handed to the single-point solver :func:`trimopt.trim`.

A point solved by a retry is re-evaluated by the fused Function (in the CasADi virtual
machine) from its answer, so every output of a table comes from the same equations. Each
step depends only on the point, its conditions and (step 2) its neighbours' answers,
never on the chunk boundaries, the store or the executor: the same grid gives the same
table bit for bit whichever way it runs.

Status (:data:`trimopt.sweeps.batch.STATUS_CODES`) from THE status logic of trim and
tables, :func:`trimopt.steady.evidence.trim_status`. A point that does not converge
carries NaN in its solution columns (states, inputs, outputs, matrices); its last
iterate is kept only in ``x_last`` / ``u_last`` (the ``last_iterate_*`` columns).
"""

from __future__ import annotations

import hashlib
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np

from trimopt.errors import InputError
from trimopt.model import Model
from trimopt.steady.evidence import outside_bounds, recheck_residual, scales_at, trim_status
from trimopt.steady.newton import solve_newton_batch
from trimopt.steady.problem import TrimProblem
from trimopt.steady.table_result import AXIS_UNITS, TrimTable
from trimopt.sweeps.batch import STATUS_CODES, ChunkResult, ChunkTask, evaluate, ready_function
from trimopt.sweeps.cache import compiler, function_key
from trimopt.sweeps.grid import Grid
from trimopt.sweeps.runner import CHUNK_SIZE, Sweep, run_chunks

__all__ = ["TrimPlan", "cached_plan", "sweep_table", "table_from_arrays", "trim_problem",
           "NEWTON_STEPS", "CHUNK_SIZE", "STATUS_CODES"]

NEWTON_STEPS = 4  # from the lift-balance start the residual is ~1e-16 after 4 (measured)
_TRIM_NAMES = ("z", "F", "x", "u", "p", "xdot", "y", "norms")
_CONDITIONS = ("speed", "altitude", "gamma", "flap", "mass", "load_factor")
_NOT_SOLVED = (STATUS_CODES.index("not converged"), STATUS_CODES.index("failed"))


@lru_cache(maxsize=32)
def trim_problem(model: Model, pullup: bool) -> TrimProblem:
    """The trim problem of a table: speed and flap fixed, one per model and manoeuvre.

    Parameters
    ----------
    model : Model
    pullup : bool
        Steady pull-up (a load factor given).

    Returns
    -------
    TrimProblem
    """
    return TrimProblem(model, fixed=("V", "flap"), pullup=pullup)


class TrimPlan:
    """The fused Function of one model and options, and everything to finish its chunks.

    Parameters
    ----------
    model : Model
        The aircraft model.
    load_factor : float, optional
        Steady pull-up load factor (None: straight flight).
    linear : object, optional
        A linear part (:class:`trimopt.linear.sweep.LinearPart`): its Jacobians are
        evaluated in the same pass and carried by the table.
    tol : float
        Largest accepted trim residual.
    max_iter : int
        Newton iterations of each retry.
    chunk_size : int
        Points per evaluation of the mapped Function.
    compile : bool or None
        Compile to native code through the cache (None: when a compiler is found).
    """

    direct = ("x", "u", "p", "y")
    condition_names = _CONDITIONS
    """The condition columns of the plan's tables, in order."""
    condition_units: dict = {}
    """Units of the conditions besides the grid axes' (:data:`AXIS_UNITS`)."""

    def __init__(self, model: Model, *, load_factor: float | None = None,
                 linear: Any = None, tol: float = 1e-10, max_iter: int = 30,
                 chunk_size: int = CHUNK_SIZE, compile: bool | None = None):
        if int(chunk_size) < 1:
            raise InputError(f"chunk_size = {chunk_size}: must be a positive integer")
        self.model = model
        self.load_factor = load_factor
        self.n = 1.0 if load_factor is None else float(load_factor)
        self.linear = linear
        self.tol = float(tol)
        self.max_iter = int(max_iter)
        self.chunk_size = int(chunk_size)
        self.compile = compile
        self.problem = self._make_problem()
        self._compile_scales()
        self.point_fn = self._point_function()
        self.model_hash = hashlib.sha256(self.point_fn.serialize().encode()).hexdigest()
        self.key = function_key(self.point_fn, self.options())
        self._vm: dict = {}

    def _make_problem(self) -> Any:
        """The trim problem whose equations the plan solves (speed and flap fixed)."""
        return trim_problem(self.model, self.load_factor is not None)

    def _compile_scales(self) -> None:
        """The residual scales of the status logic (:func:`residual_scales`) as native
        code: they are evaluated at every point outside a bound or above ``tol``."""
        pr = self.problem
        if self.compile is False or getattr(pr, "_scale_fn_compiled", False) \
                or compiler() is None:
            return
        from trimopt.sweeps.cache import compile_cached

        w = ca.vertcat(pr.z_sym, pr.c_sym)
        S = ca.mtimes(ca.fabs(ca.jacobian(pr.F_sym, w)), ca.fabs(w))
        fn = ca.Function("trim_residual_scales", [pr.z_sym, pr.c_sym], [S])
        cf = compile_cached(fn, {"purpose": "trim residual scales"})
        if cf.compiled:
            pr._scale_fn = cf.function
            pr._scale_fn_compiled = True

    @property
    def linearize(self) -> bool:
        """Whether the plan evaluates A, B, C, D."""
        return self.linear is not None

    def options(self) -> dict:
        """Everything besides the equations that the results depend on (JSON-ready).

        Returns
        -------
        dict
        """
        out = {"load_factor": self.load_factor, "linearize": self.linearize, "tol": self.tol,
               "max_iter": self.max_iter, "newton_steps": NEWTON_STEPS,
               "chunk_size": self.chunk_size}
        if self.linear is not None:
            out.update(self.linear.options())
        return out

    def names(self) -> dict:
        """Names and units of the arrays (what a store records as ``meta["names"]``).

        Returns
        -------
        dict
        """
        m = self.model
        out = {"model": m.name, "states": list(m.states), "inputs": list(m.inputs),
               "params": list(m.params), "outputs": list(m.outputs),
               "units": {**m.units, **AXIS_UNITS, **self.condition_units}}
        if self.linear is not None:
            out.update(self.linear.names())
        if self.condition_names != _CONDITIONS:
            out["conditions"] = list(self.condition_names)
        return out

    def _point_function(self) -> ca.Function:
        pr = self.problem
        trim_fn = pr.batch_fn(NEWTON_STEPS, jit=False)
        z0 = ca.SX.sym("z0", len(pr.unknowns))
        c = ca.SX.sym("c", len(pr.cond_names))
        outs = list(trim_fn(z0, c))  # inlined: one SX graph
        names = list(_TRIM_NAMES)
        if self.linear is not None:
            lo, ln = self.linear.outputs(outs[2], outs[3], outs[4])
            outs += lo
            names += ln
        if hasattr(ca, "cse"):  # common subexpressions of Newton steps and Jacobians: once
            outs = ca.cse(outs)
        return ca.Function("trimopt_sweep_point", [z0, c], outs, ["z0", "c"], names)

    # -- evaluation ---------------------------------------------------------------------
    def function(self, points: int | None = None) -> ca.Function:
        """The mapped Function, compiled through the cache when allowed.

        Parameters
        ----------
        points : int, optional
            Points of the chunk about to be evaluated: in the virtual machine (no compiler,
            ``TRIMOPT_NO_COMPILE=1`` or ``compile=False``) the Function is mapped over
            exactly that many (no padding; a compiled Function keeps one size, so one
            library serves every table).

        Returns
        -------
        casadi.Function
        """
        if points is not None and points < self.chunk_size and (
                self.compile is False or compiler() is None):
            fn = self._vm.get(("map", points))
            if fn is None:
                fn = self._vm[("map", points)] = (self.point_fn.map(points) if points > 1
                                                  else self.point_fn)
            return fn
        return ready_function(self.point_fn, self.key, self.options(), self.compile,
                              self.chunk_size)

    def task(self) -> ChunkTask:
        """A picklable callable evaluating chunks anywhere (process pool, Dask worker).

        Returns
        -------
        ChunkTask
        """
        return ChunkTask(self.point_fn.serialize(), self.key, ca.__version__, self.options(),
                         self.chunk_size, self.compile)

    def inputs(self, cols: dict) -> tuple[np.ndarray, np.ndarray]:
        """Newton starts and condition vectors for a chunk's conditions.

        Parameters
        ----------
        cols : dict
            ``speed, altitude, gamma, flap, mass`` arrays (one chunk), and the plan's
            other conditions (a turn's bank, turn rate, sideslip).

        Returns
        -------
        z0, c : ndarray
            ``(n_unknowns, M)`` starts and ``(n_conditions, M)`` conditions.
        """
        M = len(cols["speed"])
        c = self.problem.conditions(cols["altitude"], cols["gamma"], np.full(M, self.n),
                                    cols["mass"], self._fixed(cols))
        return self.problem.guess(c), c

    def _fixed(self, cols: dict) -> dict:
        """The values of the problem's fixed variables for a chunk's conditions."""
        return {"V": cols["speed"], "flap": cols["flap"]}

    def _reevaluate(self, z: np.ndarray, c: np.ndarray) -> dict:
        """The fused Function from answers ``z`` (virtual machine; point-major rows)."""
        M = c.shape[1]
        fn = self._vm.get(M)
        if fn is None:
            if len(self._vm) > 16:
                self._vm.clear()
            fn = self._vm[M] = self.point_fn.map(M) if M > 1 else self.point_fn
        res = fn(z, c)
        res = res if isinstance(res, (list, tuple)) else [res]
        return {fn.name_out(i): np.array(r, float).reshape(-1, M).T
                for i, r in enumerate(res)}

    def z_of(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The unknowns ``(n_z, M)`` of points given by their states and inputs.

        Parameters
        ----------
        x, u : ndarray
            ``(M, nx)``, ``(M, nu)``.

        Returns
        -------
        ndarray
        """
        m = self.model
        rows = []
        for name in self.problem.unknowns:
            if name in m.states:
                rows.append(x[:, m.states.index(name)])
            else:
                rows.append(u[:, m.inputs.index(name)])
        return np.array(rows, float).reshape(len(rows), len(x))

    def solve(self, z0: np.ndarray, c: np.ndarray) -> dict:
        """Trim points from given starts on the fused Function, without the status logic.

        The first step of the engine's retries only: the fused Newton steps from ``z0``,
        continued Newton (:func:`solve_newton_batch`) where the residual is still above
        ``tol``. Callers that continue along a path of conditions (the dense flap scan of
        a schedule) pass the previous answers as starts.

        Parameters
        ----------
        z0 : ndarray (n_unknowns, M)
            Starting points (:meth:`inputs` gives the lift-balance start).
        c : ndarray (n_conditions, M)
            Condition vectors.

        Returns
        -------
        dict
            ``z, F, x, u, p, y`` as ``(rows, M)`` arrays, one column per point, all at the
            final iterate (the last one for a point that did not converge), and
            ``converged`` ``(M,)``: the largest residual is below ``tol``.
        """
        z0 = np.asarray(z0, float)
        c = np.asarray(c, float)
        M = c.shape[1]
        names = ("z", "F", "x", "u", "p", "y")
        out = {k: [] for k in (*names, "norms")}
        for a in range(0, M, self.chunk_size):
            b = min(a + self.chunk_size, M)
            ev = evaluate(self.function(b - a), z0[:, a:b], c[:, a:b])
            for k in out:
                out[k].append(np.array(ev[k], float))
        res = {k: np.hstack(v) for k, v in out.items()}
        norms = res.pop("norms")
        with np.errstate(invalid="ignore"):
            conv = np.isfinite(norms[-1]) & (norms[-1] < self.tol)
        failed = np.flatnonzero(~conv)
        if failed.size:
            pr = self.problem
            zr, Fr, _ = solve_newton_batch(pr, c[:, failed], res["z"][:, failed],
                                           tol=self.tol, max_iter=self.max_iter)
            n = failed.size
            x, u, p = (np.array(v, float).reshape(-1, n) for v in
                       (pr.xup_fn.map(n) if n > 1 else pr.xup_fn)(zr, c[:, failed]))
            y = np.array((self.model.g.map(n) if n > 1 else self.model.g)(x, u, p),
                         float).reshape(-1, n)
            for k, v in zip(names, (zr, Fr, x, u, p, y)):
                res[k][:, failed] = np.asarray(v, float).reshape(-1, n)
            with np.errstate(invalid="ignore"):
                conv[failed] = np.all(np.abs(Fr) < self.tol, axis=0)
        res["converged"] = conv
        return res

    # -- judging ------------------------------------------------------------------------
    def finish(self, index: int, start: int, cols: dict, c: np.ndarray,
               ev: dict) -> ChunkResult:
        """Check a chunk's points, retry the failures with Newton, assemble.

        Parameters
        ----------
        index, start : int
            Chunk number and its first flat point index.
        cols : dict
            The chunk's conditions (``speed, altitude, gamma, flap, mass``).
        c : ndarray
            Condition vectors ``(n_c, M)``.
        ev : dict
            The fused Function's outputs for the chunk (``(rows, M)`` arrays).

        Returns
        -------
        ChunkResult
            ``.arrays``: point-major arrays (conditions, ``x, u, p, y, x_last, u_last,
            residual, iterations, status`` codes, ``reason_index``/``reason_text``,
            ``pending``, and ``A, B, C, D, xdot0, y0`` with a linear part);
            ``.pending``: flat indices left for :meth:`settle`.
        """
        P = {k: v.T for k, v in ev.items()}  # point-major (M, rows) views, no copies
        M = c.shape[1]
        norms = ev["norms"]
        with np.errstate(invalid="ignore"):
            conv = np.isfinite(norms[-1]) & (norms[-1] < self.tol)
        iters = np.where(conv, np.argmax(norms < self.tol, axis=0), NEWTON_STEPS + 1)
        failed = np.flatnonzero(~conv)
        pending = np.zeros(M, bool)
        if failed.size:
            zr, Fr, itr = solve_newton_batch(self.problem, c[:, failed], P["z"][failed].T,
                                             tol=self.tol, max_iter=self.max_iter)
            with np.errstate(invalid="ignore"):
                ok = np.all(np.abs(Fr) < self.tol, axis=0)
            redo = failed[ok]
            if redo.size:
                for k, v in self._reevaluate(zr[:, ok], c[:, redo]).items():
                    P[k][redo] = v
                iters[redo] = NEWTON_STEPS + 1 + itr[ok]
            pending[failed[~ok]] = True
        arrays = self._assemble(P, cols, c, iters, pending)
        return ChunkResult(index=index, start=start, stop=start + M, arrays=arrays,
                           fallback=int(failed.size),
                           pending=np.flatnonzero(pending).astype(np.int64) + start)

    def _assemble(self, P: dict, cols: dict, c: np.ndarray, iters: np.ndarray,
                  pending: np.ndarray) -> dict:
        model, pr, tol = self.model, self.problem, self.tol
        M = c.shape[1]
        x, u, F, xdot = P["x"], P["u"], P["F"], P["xdot"]
        residual = recheck_residual(model, F.T, xdot.T)
        values = {n_: x[:, j] for j, n_ in enumerate(model.states)}
        values.update({n_: u[:, j] for j, n_ in enumerate(model.inputs)})
        values["mass"] = cols["mass"]
        for j, n_ in enumerate(pr.unknowns):  # unknowns that are neither (a turn rate)
            values.setdefault(n_, P["z"][:, j])
        # the status logic of trim and tables, run only on the points that are not
        # plainly converged (a residual above tol or outside a bound): the others are
        # "converged" by it without computing their residual scales
        unsolved = ~(residual <= tol) | pending
        suspect = unsolved.copy()
        for mask in outside_bounds(model, values).values():
            suspect |= np.broadcast_to(mask, (M,))
        status = np.zeros(M, np.int8)
        ridx = np.zeros(0, np.int64)
        rtext = np.zeros(0, "<U1")
        idx = np.flatnonzero(suspect)
        if idx.size:
            vals = {k: np.broadcast_to(v, (M,))[idx] for k, v in values.items()}
            # the residual scales only matter where the residual is above tol (a point at
            # or below it passes whatever its scales, which are >= 1)
            scales = np.ones((len(pr.equations), idx.size))
            far = np.flatnonzero(unsolved[idx])
            if far.size:
                scales[:, far] = scales_at(pr, {k: v[far] for k, v in vals.items()},
                                           c[:, idx[far]])
            st, why = trim_status(pr, residual[idx], F[idx].T, vals, tol, context=(
                " (fused Newton steps, continued Newton, warm starts from converged "
                "neighbours, then the single-point solver)"), scales=scales)
            for code, name in enumerate(STATUS_CODES):
                status[idx[st == name]] = code
            given = why != ""
            ridx, rtext = idx[given].astype(np.int64), why[given]
        p = P["p"] if model.np else np.zeros((M, 0))
        y = P["y"]
        bad = np.flatnonzero(np.isin(status, _NOT_SOLVED))
        # no number of an unconverged iterate in a solution column: the last iterate is
        # kept only for those points, under its own name
        x_last, u_last = x[bad], u[bad]
        if bad.size:
            x[bad], u[bad], y[bad] = np.nan, np.nan, np.nan
        arrays = self._condition_arrays(cols, x, y)
        arrays["last_index"] = bad.astype(np.int64)
        arrays["x_last"], arrays["u_last"] = x_last, u_last
        arrays.update(x=x, u=u, p=p, y=y, residual=residual,
                      iterations=np.asarray(iters).astype(np.int64), status=status,
                      pending=np.asarray(pending, bool))
        arrays["reason_index"], arrays["reason_text"] = ridx, rtext
        if self.linear is not None:
            arrays.update(self.linear.finish(P, status == 0))
        return arrays

    def _condition_arrays(self, cols: dict, x: np.ndarray, y: np.ndarray) -> dict:
        """The condition columns of a chunk (:attr:`condition_names`).

        Parameters
        ----------
        cols : dict
            The chunk's grid conditions.
        x, y : ndarray
            Point-major states and outputs (NaN where a point is not solved).

        Returns
        -------
        dict
            ``name -> (M,)`` array.
        """
        arrays = {k: np.asarray(cols[k], float) for k in _CONDITIONS[:-1]}
        arrays["load_factor"] = np.full(len(x), self.n)
        return arrays

    def _single_trim(self, cols: dict, j: int) -> Any:
        """The single-point solver at point ``j`` of ``cols`` (the last retry).

        Parameters
        ----------
        cols : dict
            Conditions of the pending points.
        j : int
            Which of them.

        Returns
        -------
        TrimResult
        """
        from trimopt.steady.trimming import trim

        return trim(self.model, float(cols["speed"][j]), float(cols["altitude"][j]),
                    gamma=float(cols["gamma"][j]), load_factor=self.load_factor,
                    flap=float(cols["flap"][j]), mass=float(cols["mass"][j]), tol=self.tol,
                    max_iter=self.max_iter, raise_on_failure=False)

    # -- grid-wide retries --------------------------------------------------------------
    def settle(self, grid: Grid, pending: np.ndarray, access: Any) -> int:
        """Warm starts from converged neighbours, then the single-point solver, for the
        points no chunk could solve alone; solved ones are re-evaluated and rewritten.

        Parameters
        ----------
        grid : Grid
            The whole grid (neighbours, conditions).
        pending : ndarray of int
            Flat indices of the unsolved points, sorted.
        access : object
            The sweep's rows: ``solved(idx)``, ``get(idx, names)``, ``put(idx, rows)``.

        Returns
        -------
        int
            Points solved here.
        """
        pending = np.asarray(pending, np.int64)
        if pending.size == 0:
            return 0
        pr, tol = self.problem, self.tol
        pend = set(pending.tolist())
        cols = grid.columns_at(pending)
        _, c_all = self.inputs(cols)
        col_of = {int(i): j for j, i in enumerate(pending.tolist())}
        iters = access.get(pending, ["iterations"])["iterations"].astype(np.int64)
        z_new: dict[int, np.ndarray] = {}

        def usable(j: int) -> bool:
            return j in z_new or (j not in pend and bool(access.solved([j])[0]))

        # warm starts from converged neighbours (the first in grid order), sweep after
        # sweep while one makes progress; a sweep sees the answers of the ones before
        while True:
            remaining = [i for i in pending.tolist() if i not in z_new]
            starts, targets = [], []
            for i in remaining:
                best = next((j for j in grid.neighbours(i) if usable(j)), None)
                if best is not None:
                    starts.append(best)
                    targets.append(i)
            if not targets:
                break
            known = [j for j in starts if j not in z_new]
            if known:
                rows = access.get(np.array(known, np.int64), ["x", "u"])
                zk = self.z_of(rows["x"], rows["u"])
                zs = {j: zk[:, a] for a, j in enumerate(known)}
            else:
                zs = {}
            z0 = np.column_stack([z_new[j] if j in z_new else zs[j] for j in starts])
            tc = [col_of[i] for i in targets]
            zt, Ft, it = solve_newton_batch(pr, c_all[:, tc], z0, tol=tol,
                                            max_iter=self.max_iter)
            with np.errstate(invalid="ignore"):
                ok = np.all(np.abs(Ft) < tol, axis=0)
            if not ok.any():
                break
            for a in np.flatnonzero(ok):
                z_new[targets[a]] = zt[:, a]
                iters[tc[a]] += it[a]
        # the single-point solver for the rest
        for i in pending.tolist():
            if i in z_new:
                continue
            j = col_of[i]
            try:
                r = self._single_trim(cols, j)
            except InputError:  # a condition the single-point trim refuses (outside the
                continue        # model's declared range): the point stays as the engine left it
            if r.status in ("converged", "bound"):
                z_new[i] = self.z_of(np.asarray(r.x, float)[None, :],
                                     np.asarray(r.u, float)[None, :])[:, 0]
                iters[j] += r.iterations
        if not z_new:
            return 0
        done = np.array(sorted(z_new), np.int64)
        dc = [col_of[i] for i in done.tolist()]
        P = self._reevaluate(np.column_stack([z_new[i] for i in done.tolist()]),
                             c_all[:, dc])
        sub = {k: v[dc] for k, v in cols.items()}
        arr = self._assemble(P, sub, c_all[:, dc], iters[dc], np.zeros(len(done), bool))
        # the grid's conditions stay; conditions that are results (the load factor of a
        # turn) are rewritten with the rest
        held = set(_CONDITIONS) if self.condition_names == _CONDITIONS else set(grid.names)
        access.put(done, {k: v for k, v in arr.items() if k not in held})
        return len(done)


def table_from_arrays(info: dict, arr: dict, grid: Grid | None = None) -> Any:
    """A ``TrimTable`` from a sweep's arrays (one chunk, or a whole sweep with ``grid``).

    Parameters
    ----------
    info : dict
        ``model, states, inputs, params, outputs, units`` (a store's ``meta["names"]``).
    arr : dict
        Arrays as :meth:`TrimPlan.finish` makes them.
    grid : Grid, optional
        Gives the table its axes and shape (else one-dimensional).

    Returns
    -------
    trimopt.steady.tables.TrimTable
    """
    status = np.array(STATUS_CODES)[arr["status"].astype(np.intp)]
    text = arr["reason_text"]
    reason = np.full(len(status), "", dtype=object)  # mostly empty: no wide string array
    reason[arr["reason_index"]] = text
    n = len(status)
    x_last = u_last = None
    if arr.get("last_index") is not None and len(arr["last_index"]):
        x_last = np.full(arr["x"].shape, np.nan)
        u_last = np.full(arr["u"].shape, np.nan)
        x_last[arr["last_index"]] = arr["x_last"]
        u_last[arr["last_index"]] = arr["u_last"]
    lin = None
    if "A" in arr:
        lin = {k: arr[k] for k in ("A", "B", "C", "D", "xdot0", "y0")}
    return TrimTable(model=info["model"], axes={k: grid.values[k] for k in grid.axes}
                     if grid is not None else {}, fixed=grid.fixed if grid is not None else {},
                     shape=grid.shape if grid is not None else (n,),
                     states=tuple(info["states"]), inputs=tuple(info["inputs"]),
                     params=tuple(info["params"]), outputs=tuple(info["outputs"]),
                     x=arr["x"], u=arr["u"], p=arr["p"], y=arr["y"],
                     conditions={k: arr[k] for k in info.get("conditions", _CONDITIONS)},
                     residual=arr["residual"],
                     iterations=arr["iterations"], status=status, reason=reason,
                     units=dict(info["units"]), x_last=x_last, u_last=u_last, linear=lin,
                     linear_names=({k: info[k] for k in info if k.startswith("lin_")
                                    or k == "residualized"} if lin is not None else None))


def csv_rows(info: dict, arr: dict, header: bool) -> str:
    """The CSV text of one chunk, with the columns of ``TrimTable.to_csv``.

    Parameters
    ----------
    info : dict
    arr : dict
    header : bool
        Include the header line.

    Returns
    -------
    str
    """
    text = table_from_arrays(info, arr).to_csv()
    return text if header else text.split("\n", 1)[1]


def sweep_table(model: Model, grid: Grid, *, linear: Any = None,
                chunk_size: int = CHUNK_SIZE, executor: Any = None, store: Any = None,
                resume: bool = False, collect: bool = True, progress: Any = None,
                compile: bool | None = None, tol: float = 1e-10, max_iter: int = 30,
                max_pending: int | None = None, plan: TrimPlan | None = None) -> Sweep:
    """Trim every point of ``grid`` on the batch engine: THE path of every trim table.

    Parameters
    ----------
    model : Model
        The aircraft model.
    grid : Grid
        From :func:`trimopt.sweeps.grid.make_grid`.
    linear : LinearPart, optional
        Also A, B, C, D at every converged point, in the same pass.
    chunk_size : int
        Points per chunk (memory is bounded by a few chunks with a store).
    executor : concurrent.futures.Executor, optional
        Process pool, Dask client executor, ... (None: this process).
    store : path, optional
        SQLite file committing each chunk (see :mod:`trimopt.sweeps.store`).
    resume : bool
        Continue the chunks missing from ``store``.
    collect : bool
        Return the whole table (False keeps memory bounded; read the store instead).
    progress : callable, optional
        ``progress(chunks_done, chunks_total)``.
    compile : bool or None
        Native code through the compiled-Function cache (None: when a compiler exists).
    tol : float
        Largest accepted trim residual.
    max_iter : int
        Newton iterations of each retry.
    max_pending : int, optional
        Chunks in flight on the executor.
    plan : TrimPlan, optional
        The plan to run (a 6-DOF turn plan, :mod:`trimopt.steady.turn_tables`); by
        default the longitudinal plan of ``model`` and the options above.

    Returns
    -------
    Sweep
        ``.table`` (a TrimTable carrying A, B, C, D with ``linear``), counts and timing.
    """
    if plan is None:
        plan = cached_plan(TrimPlan, model, load_factor=grid.load_factor, linear=linear,
                           tol=tol, max_iter=max_iter, chunk_size=chunk_size,
                           compile=compile)
    whole, sw = run_chunks(plan, grid, executor=executor, store=store, resume=resume,
                           collect=collect, progress=progress, max_pending=max_pending)
    if whole is not None:
        sw.table = table_from_arrays(plan.names(), whole, grid)
    sw.extra["plan"] = plan
    return sw


_PLANS: dict = {}


def cached_plan(plan_type: type, model: Model, **kw: Any) -> TrimPlan:
    """One plan per plan class, model and options, reused by later sweeps (building the
    fused Function and its key costs ~10 ms).

    Parameters
    ----------
    plan_type : type
        :class:`TrimPlan` or a subclass.
    model : Model
        The aircraft model.
    **kw
        The plan's options.

    Returns
    -------
    TrimPlan
    """
    lin = kw.get("linear")
    key = (plan_type, id(model), repr(sorted((k, v) for k, v in kw.items() if k != "linear")),
           None if lin is None else repr(sorted(lin.options().items())), compiler(),
           NEWTON_STEPS)
    hit = _PLANS.get(key)
    if hit is None or hit[0] is not model:
        if len(_PLANS) > 16:
            _PLANS.clear()
        hit = (model, plan_type(model, **kw))
        _PLANS[key] = hit
    return hit[1]
