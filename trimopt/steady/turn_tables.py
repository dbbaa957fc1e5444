"""Trim tables of a 6-DOF model over bank (or turn rate) and sideslip, on the batch engine.

A turn table is a grid ``speed x altitude x gamma x flap x mass x (bank | turn_rate) x
sideslip`` (:func:`trimopt.sweeps.grid.make_grid`) trimmed by the one batch engine
(:mod:`trimopt.steady.engine`): :class:`TurnPlan` is its :class:`TrimPlan` with the
equations of :class:`~trimopt.steady.six_dof_problem.SixDofTrimProblem` (steady level,
climbing or descending turns and steady straight sideslips), so the fused compiled
Newton steps, the chunks, the store and executors, the retry ladder (continued Newton,
warm starts from converged grid neighbours, the single-point 6-DOF trim) and the one
status logic (:func:`trimopt.steady.evidence.trim_status`, naming the bound or equation
that stops a point) are the longitudinal tables' own. The result is a
:class:`~trimopt.steady.tables.TrimTable` with the conditions ``bank``, ``sideslip``,
``turn_rate`` and ``load_factor`` per point, so
:func:`trimopt.linear.linearization_batch.linearize_table` linearises it (lateral,
longitudinal or all 12 states) and :func:`trimopt.linear.modal.track_modes` (with
``identify=lateral_modes``) follows Dutch roll, roll and spiral along it as it follows
the longitudinal modes along a longitudinal table.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from trimopt.errors import InputError
from trimopt.model import Model
from trimopt.steady.engine import CHUNK_SIZE, TrimPlan, cached_plan, sweep_table
from trimopt.steady.six_dof_problem import SixDofTrimProblem, is_six_dof
from trimopt.steady.six_dof_trim import manoeuvre, trim_six_dof
from trimopt.steady.table_result import LATERAL_UNITS, TrimTable
from trimopt.steady.tables import MAX_TABLE_POINTS, _as_axis, _grid, _thread_executor
from trimopt.sweeps.grid import make_grid

__all__ = ["TurnPlan", "turn_sweep", "turn_trim_table", "TURN_CONDITIONS"]

TURN_CONDITIONS = ("speed", "altitude", "gamma", "flap", "mass", "load_factor", "bank",
                   "sideslip", "turn_rate")
"""The condition columns of a turn table (``load_factor``, and ``bank``, ``sideslip``,
``turn_rate`` where the grid does not give them, are results of the trim)."""

_SOURCE = {"phi": "bank", "turn_rate": "turn_rate", "beta": "sideslip"}


class TurnPlan(TrimPlan):
    """The batch engine's plan for 6-DOF turns and sideslips.

    Parameters
    ----------
    model : Model
        A 6-DOF aircraft model.
    lateral : tuple of str
        The lateral conditions the grid gives, from ``("bank", "turn_rate",
        "sideslip")`` (at most one of bank and turn rate; none: straight flight).
    coordination : {"sideslip", "ball"}
        Zero sideslip (default) or zero lateral specific force in a turn.
    linear, tol, max_iter, chunk_size, compile : optional
        As for :class:`~trimopt.steady.engine.TrimPlan`: a linear part
        (:class:`trimopt.linear.sweep.LinearPart`), the largest accepted residual, the
        Newton iterations of each retry, points per chunk, native code.
    """

    condition_names = TURN_CONDITIONS
    condition_units = LATERAL_UNITS

    def __init__(self, model: Model, *, lateral: tuple = (), coordination: str = "sideslip",
                 linear: Any = None, tol: float = 1e-10, max_iter: int = 30,
                 chunk_size: int = CHUNK_SIZE, compile: bool | None = None):
        if not is_six_dof(model):
            raise InputError(f"a turn table needs a 6-DOF model; load "
                             f"{getattr(model, 'name', model)!r} with dynamics=\"six_dof\"")
        self.lateral = tuple(lateral)
        self.coordination = coordination
        # the manoeuvre's shape (fixed variables, equations); its values come per point
        fixed, self.ball, _ = manoeuvre(0.0 if "bank" in self.lateral else None,
                                        0.0 if "sideslip" in self.lateral else None,
                                        0.0 if "turn_rate" in self.lateral else None, None,
                                        coordination)
        self.lat_fixed = tuple(fixed)
        super().__init__(model, load_factor=None, linear=linear, tol=tol, max_iter=max_iter,
                         chunk_size=chunk_size, compile=compile)

    def _make_problem(self) -> SixDofTrimProblem:
        return SixDofTrimProblem(self.model, fixed=self.lat_fixed + ("V", "flap"),
                                 ball=self.ball)

    def options(self) -> dict:
        """The longitudinal plan's options and the manoeuvre (JSON-ready).

        Returns
        -------
        dict
        """
        out = super().options()
        out.update(lateral=list(self.lateral), coordination=self.coordination)
        return out

    def _fixed(self, cols: dict) -> dict:
        fixed = super()._fixed(cols)
        for name in self.lat_fixed:
            fixed[name] = cols.get(_SOURCE[name], np.zeros(len(cols["speed"])))
        return fixed

    def _condition_arrays(self, cols: dict, x: np.ndarray, y: np.ndarray) -> dict:
        m = self.model
        out = {k: np.asarray(cols[k], float) for k in ("speed", "altitude", "gamma", "flap",
                                                       "mass")}
        out["load_factor"] = y[:, m.outputs.index("load_factor")]
        trimmed = {"bank": x[:, m.states.index("phi")], "sideslip": x[:, m.states.index("beta")],
                   "turn_rate": y[:, m.outputs.index("turn_rate")]}
        for k, v in trimmed.items():
            out[k] = np.asarray(cols[k], float) if k in cols else v
        return out

    def _single_trim(self, cols: dict, j: int) -> Any:
        lat = {k: float(cols[k][j]) for k in self.lateral}
        return trim_six_dof(self.model, float(cols["speed"][j]), float(cols["altitude"][j]),
                            gamma=float(cols["gamma"][j]), flap=float(cols["flap"][j]),
                            mass=float(cols["mass"][j]), tol=self.tol, max_iter=self.max_iter,
                            raise_on_failure=False, coordination=self.coordination, **lat)


def turn_trim_table(model: Model, *, speed: ArrayLike, altitude: ArrayLike = 0.0,
                    gamma: ArrayLike = 0.0, flap: ArrayLike = 0.0,
                    mass: ArrayLike | None = None, bank: ArrayLike | None = None,
                    turn_rate: ArrayLike | None = None, sideslip: ArrayLike | None = None,
                    coordination: str = "sideslip", tol: float = 1e-10, max_iter: int = 30,
                    linear: Any = None, parallel: int = 1, executor: object | None = None,
                    chunk_size: int | None = None, store: object | None = None,
                    resume: bool = False) -> TrimTable:
    """Trim a 6-DOF model over a grid of turns or sideslips, on the batch engine.

    Parameters
    ----------
    model : Model
        A 6-DOF aircraft model (``load_model(name, dynamics="six_dof")``).
    speed, altitude, gamma, flap, mass : float or array_like
        As for :func:`trimopt.trim_table`: a number holds the condition, a 1-D array is
        an axis (SI, rad; ``gamma`` gives climbing or descending turns).
    bank, turn_rate : float or array_like, optional
        Bank angles (rad) or turn rates (rad/s) of steady turns (at most one of them).
    sideslip : float or array_like, optional
        Sideslip angles (rad); without a bank or turn rate, steady straight sideslips
        (bank, aileron and rudder solved).
    coordination : {"sideslip", "ball"}
        As for :func:`trimopt.trim`: hold the sideslip (zero unless given) or centre the
        ball (the sideslip solved; then no ``sideslip``).
    tol : float
        Largest accepted residual in any trim equation.
    max_iter : int
        Newton iterations of each retry.
    linear : LinearPart, optional
        Also A, B, C, D at every converged point in the same pass
        (:class:`trimopt.linear.sweep.LinearPart`).
    parallel : int
        Threads evaluating chunks at once; ignored with ``executor``.
    executor : concurrent.futures.Executor, optional
        Evaluate the chunks there (process pool, Dask); the table is the same.
    chunk_size : int, optional
        Points per chunk; the table does not depend on it.
    store : path, optional
        SQLite file committing each finished chunk.
    resume : bool
        Continue an interrupted sweep in ``store``.

    Returns
    -------
    TrimTable
        One row per grid point (C order over ``speed, altitude, gamma, flap, mass``, then
        ``bank`` or ``turn_rate``, then ``sideslip``; the shape has the varying axes),
        with the conditions ``bank``, ``sideslip``, ``turn_rate`` and ``load_factor``.

    Raises
    ------
    InputError
        A longitudinal model, both bank and turn rate, sideslip with ball coordination,
        or an axis value out of range (naming it).

    Examples
    --------
    >>> import numpy as np
    >>> from trimopt import load_model
    >>> m = load_model("aerosonde", dynamics="six_dof")
    >>> t = turn_trim_table(m, speed=[20.0, 30.0], altitude=200.0, bank=np.radians([0, 30]))
    >>> t.shape, bool(t.ok)
    ((2, 2), True)
    """
    if int(parallel) < 1:
        raise InputError(f"parallel = {parallel}: give a positive number of threads")
    grid, plan = turn_sweep(model, speed=speed, altitude=altitude, gamma=gamma, flap=flap,
                            mass=mass, bank=bank, turn_rate=turn_rate, sideslip=sideslip,
                            coordination=coordination, tol=tol, max_iter=max_iter,
                            linear=linear, chunk_size=chunk_size)
    if store is None and grid.size > MAX_TABLE_POINTS:
        raise InputError(f"grid of {grid.size:,} points: more than {MAX_TABLE_POINTS:,} held "
                         "in memory at once; trim it in parts along one axis or give a store")
    executor, own = _thread_executor(executor, int(parallel))
    try:
        return sweep_table(model, grid, executor=executor, store=store, resume=resume,
                           plan=plan).table
    finally:
        if own:
            executor.shutdown()



def turn_sweep(model: Model, *, speed: ArrayLike, altitude: ArrayLike = 0.0,
               gamma: ArrayLike = 0.0, flap: ArrayLike = 0.0, mass: ArrayLike | None = None,
               bank: ArrayLike | None = None, turn_rate: ArrayLike | None = None,
               sideslip: ArrayLike | None = None, coordination: str = "sideslip",
               tol: float = 1e-10, max_iter: int = 30, linear: Any = None,
               chunk_size: int | None = None) -> tuple[Any, TurnPlan]:
    """The checked grid and the engine plan of a turn table (what
    :func:`turn_trim_table` and ``trimopt table`` run with
    :func:`trimopt.steady.engine.sweep_table`).

    Parameters
    ----------
    model : Model
        A 6-DOF aircraft model.
    speed, altitude, gamma, flap, mass : float or array_like
        As for :func:`turn_trim_table`.
    bank, turn_rate, sideslip : float or array_like, optional
        As for :func:`turn_trim_table`.
    coordination : {"sideslip", "ball"}
        As for :func:`turn_trim_table`.
    tol : float
        Largest accepted residual.
    max_iter : int
        Newton iterations of each retry.
    linear : LinearPart, optional
        Jacobians in the same pass.
    chunk_size : int, optional
        Points per chunk.

    Returns
    -------
    grid : trimopt.sweeps.grid.Grid
        With the lateral conditions given.
    plan : TurnPlan
        The engine's plan (one per model and options, reused).

    Raises
    ------
    InputError
        A longitudinal model, both bank and turn rate, sideslip with ball coordination,
        or a value out of range (naming it).
    """
    if not is_six_dof(model):
        raise InputError(f"a turn table needs a 6-DOF model; load "
                         f"{getattr(model, 'name', model)!r} with dynamics=\"six_dof\"")
    if bank is not None and turn_rate is not None:
        raise InputError("give bank or turn_rate, not both")
    if chunk_size is not None and int(chunk_size) < 1:
        raise InputError(f"chunk_size = {chunk_size}: must be a positive integer")
    mass = model.nominal["mass"] if mass is None else mass
    given = {"speed": speed, "altitude": altitude, "gamma": gamma, "flap": flap, "mass": mass}
    _grid(model, given, None)  # every longitudinal condition checked against the model
    lateral = {k: v for k, v in (("bank", bank), ("turn_rate", turn_rate),
                                 ("sideslip", sideslip)) if v is not None}
    for k, v in lateral.items():
        for value in _as_axis(k, v):
            manoeuvre(*(float(value) if k == name else None
                        for name in ("bank", "sideslip", "turn_rate")), None, coordination)
    manoeuvre(0.0 if bank is not None else None, 0.0 if sideslip is not None else None,
              0.0 if turn_rate is not None else None, None, coordination)
    grid = make_grid(**given, **lateral)
    plan = cached_plan(TurnPlan, model, lateral=tuple(lateral), coordination=coordination,
                       linear=linear, tol=tol, max_iter=max_iter,
                       chunk_size=int(chunk_size or CHUNK_SIZE), compile=None)
    return grid, plan
