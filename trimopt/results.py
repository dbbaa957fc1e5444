"""One result protocol for every analysis: status vocabulary, JSON-ready dicts, tables.

Every result type of trimopt (trim, table, linearisation, analysis, schedule, OCP, step,
loads, ...) derives from :class:`Result` (or :class:`TabularResult` for results with rows)
and so speaks the same dialect:

- ``.status``: one word from :data:`STATUSES` (per point for tables);
- ``.ok``: ``True`` when everything converged (``status == "converged"``; for tables,
  every point);
- ``.message``: a sentence a person can act on ('' when there is nothing to say);
- ``.to_dict()``: JSON-ready (NaN and inf as ``None``, numpy scalars and arrays as
  Python numbers and lists, complex numbers as ``{"re", "im"}``), with units in the key
  names by :func:`unit_keys`;
- tables: ``.to_dataframe()``, ``.to_csv(path=None)``, ``.to_xarray()`` for N-D grids.

Unit suffixes are the same everywhere: ``speed_m_s``, ``altitude_m``, ``thrust_N``,
``mass_kg``, ``fuel_flow_kg_s``; an angle in radians appears twice, as ``alpha_rad`` and
``alpha_deg``, a rate in rad/s as ``q_rad_s`` and ``q_deg_s``; dimensionless quantities
keep their bare name (``CL``, ``throttle``).
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from trimopt.errors import InputError

__all__ = [
    "STATUSES", "Result", "TabularResult", "ipopt_status", "json_ready", "unit_keys",
    "unit_suffix", "RAD_TO_DEG", "DEG_TO_RAD", "combine_status",
]

RAD_TO_DEG = 180.0 / math.pi
"""Multiply radians by this to get degrees."""
DEG_TO_RAD = math.pi / 180.0
"""Multiply degrees by this to get radians."""

STATUSES = {
    "converged": "solved to the solver's full tolerance; the evidence (residuals) attached",
    "acceptable": "Ipopt stopped at its acceptable (looser) tolerance: Solved_To_Acceptable_Level",
    "bound": "the solution needs a variable outside its bounds (the message names it)",
    "infeasible": "the solver proved the constraints cannot be met",
    "not converged": "the iteration limit was reached or the iteration stalled",
    "local optimum": "a KKT point that is not the best one found (worse than a reference)",
    "diverged": "a simulation left the model's range of validity",
    "invalid": "the inputs at this point are outside what the model accepts",
    "failed": "the solver or evaluation raised an error (the message says which)",
}
"""The status vocabulary shared by every result, with what each word means."""

_IPOPT = {
    "Solve_Succeeded": "converged",
    "Solved_To_Acceptable_Level": "acceptable",
    "Infeasible_Problem_Detected": "infeasible",
    "Maximum_Iterations_Exceeded": "not converged",
    "Maximum_CpuTime_Exceeded": "not converged",
    "Maximum_WallTime_Exceeded": "not converged",
    "Search_Direction_Becomes_Too_Small": "not converged",
    "Restoration_Failed": "not converged",
    "Diverging_Iterates": "not converged",
    "Error_In_Step_Computation": "failed",
    "Not_Enough_Degrees_Of_Freedom": "failed",
    "Invalid_Problem_Definition": "failed",
    "Invalid_Option": "failed",
    "Invalid_Number_Detected": "failed",
    "User_Requested_Stop": "failed",
    "Feasible_Point_Found": "not converged",
}


def ipopt_status(return_status: str) -> str:
    """Map Ipopt's ``return_status`` onto the shared vocabulary.

    Parameters
    ----------
    return_status : str
        ``solver.stats()["return_status"]``.

    Returns
    -------
    str
        A word of :data:`STATUSES`; unknown statuses are ``"failed"``.
    """
    return _IPOPT.get(str(return_status), "failed")


def combine_status(statuses: object) -> str:
    """The status of a collection: ``converged`` only if every member is.

    Parameters
    ----------
    statuses : iterable of str
        Member statuses.

    Returns
    -------
    str
        ``"converged"`` when all converged, else the first other status found.
    """
    others = [s for s in np.asarray(statuses, dtype=object).ravel() if s != "converged"]
    return str(others[0]) if others else "converged"


_SUFFIX = {"m/s": "m_s", "m": "m", "rad/s": "rad_s", "N": "N", "kg": "kg", "kg/s": "kg_s",
           "Pa": "Pa", "kg/m^3": "kg_m3", "W": "W", "rpm": "rpm", "kPa": "kPa", "s": "s",
           "N m": "N_m", "N*m": "N_m", "m/s^2": "m_s2", "Hz": "Hz", "rad/s^2": "rad_s2",
           "kg m^2": "kg_m2", "J": "J", "1/s": "1_s", "rad": "rad", "deg": "deg"}


def unit_suffix(unit: str) -> str:
    """The key suffix of a unit (``"m/s" -> "m_s"``, ``"kg/m^3" -> "kg_m3"``).

    Parameters
    ----------
    unit : str
        Unit as written in the model files.

    Returns
    -------
    str
        A suffix made of letters, digits and underscores.
    """
    if unit in _SUFFIX:
        return _SUFFIX[unit]
    return unit.replace(" ", "_").replace("/", "_").replace("^", "").replace("*", "_")


def unit_keys(name: str, value: object, unit: str) -> dict:
    """``{key: value}`` entries of one quantity, with its unit in the key name.

    Parameters
    ----------
    name : str
        Quantity name (``"alpha"``, ``"speed"``).
    value : float or array_like
        Value in SI units (radians for angles).
    unit : str
        SI unit; ``"-"`` or ``""`` for dimensionless.

    Returns
    -------
    dict
        ``{"alpha_rad": v, "alpha_deg": v * 180/pi}`` for ``rad``; the same for
        ``rad/s`` (``_rad_s``, ``_deg_s``); ``{name: v}`` for dimensionless;
        ``{f"{name}_{suffix}": v}`` otherwise.
    """
    if unit == "rad":
        return {f"{name}_rad": value, f"{name}_deg": _scale(value, RAD_TO_DEG)}
    if unit == "rad/s":
        return {f"{name}_rad_s": value, f"{name}_deg_s": _scale(value, RAD_TO_DEG)}
    if unit in ("-", "", None):
        return {name: value}
    return {f"{name}_{unit_suffix(unit)}": value}


def _scale(value, k):
    if isinstance(value, (list, tuple)):
        return [None if v is None else v * k for v in value]
    return value * k


def json_ready(obj: object) -> object:
    """A copy of ``obj`` that :func:`json.dumps` accepts with ``allow_nan=False``.

    Parameters
    ----------
    obj : object
        Nested dicts, lists, tuples, numpy arrays and scalars, complex numbers, paths.

    Returns
    -------
    object
        Plain Python containers and numbers; NaN and inf as ``None``; complex numbers
        as ``{"re": ..., "im": ...}``; paths as strings.
    """
    if isinstance(obj, Mapping):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return [json_ready(v) for v in obj.tolist()] if obj.ndim else json_ready(obj.item())
    if isinstance(obj, (list, tuple, set, frozenset)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, (complex, np.complexfloating)):
        return {"re": json_ready(obj.real), "im": json_ready(obj.imag)}
    if isinstance(obj, Path):
        return str(obj)
    if obj is None or isinstance(obj, str):
        return obj
    if hasattr(obj, "to_dict"):
        return json_ready(obj.to_dict())
    return str(obj)


class Result:
    """Base of every result: ``ok``, ``status``, ``message``, ``to_dict``, ``to_json``.

    A subclass has ``status`` and ``message`` attributes (or properties) and implements
    :meth:`_payload`, returning the quantities in the order a person reads them (units in
    the keys, see :func:`unit_keys`). ``to_dict`` adds ``status``, ``ok`` and ``message``
    and makes everything JSON-ready.
    """

    status: str = "converged"
    message: str = ""

    @property
    def ok(self) -> bool:
        """Whether everything in this result converged."""
        st = self.status
        if isinstance(st, str):
            return st == "converged"
        return bool(np.all(np.asarray(st, dtype=object) == "converged"))

    def _payload(self) -> dict:  # pragma: no cover - every subclass overrides it
        raise NotImplementedError

    def to_dict(self) -> dict:
        """JSON-ready dict of the result (NaN as ``None``, units in the key names).

        Returns
        -------
        dict
            The payload with ``status``, ``ok`` and ``message``.
        """
        d = dict(self._payload())
        d.setdefault("status", self.status if isinstance(self.status, str)
                     else combine_status(self.status))
        d.setdefault("ok", self.ok)
        d.setdefault("message", self.message)
        return json_ready(d)

    def to_json(self, indent: int | None = 2) -> str:
        """:meth:`to_dict` as JSON text (strict: no NaN).

        Parameters
        ----------
        indent : int or None
            Indentation passed to :func:`json.dumps`.

        Returns
        -------
        str
            JSON text.
        """
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)


class TabularResult(Result):
    """A result with rows: one implementation of ``to_dataframe``, ``to_csv``, ``to_xarray``.

    A subclass implements :meth:`table_columns` (``key -> (N,) array`` with units in the
    keys, in the column order of the CSV) and, for N-D grids, :meth:`grid_axes`
    (``dim -> coordinate array``, C-order over the rows). ``status`` is then an (N,)
    array of words of :data:`STATUSES`.
    """

    def table_columns(self) -> dict[str, np.ndarray]:  # pragma: no cover - overridden
        """Columns of the table, ``key -> (N,)`` array, units in the keys.

        Returns
        -------
        dict
            Column key -> array.
        """
        raise NotImplementedError

    def grid_axes(self) -> dict[str, np.ndarray] | None:
        """Grid coordinates, ``dim -> 1-D array`` (C order over the rows), or ``None``.

        Returns
        -------
        dict or None
            ``None`` for results that are not an N-D grid.
        """
        return None

    def records(self) -> list[dict]:
        """One JSON-ready dict per row.

        Returns
        -------
        list of dict
            Rows with the keys of :meth:`table_columns`.
        """
        cols = self.table_columns()
        keys = list(cols)
        arrs = [np.asarray(cols[k]) for k in keys]
        n = len(arrs[0]) if arrs else 0
        return [json_ready({k: a[i] for k, a in zip(keys, arrs)}) for i in range(n)]

    def to_csv(self, path: str | Path | None = None) -> str:
        """The table as CSV (12 significant digits; empty cells for NaN).

        Parameters
        ----------
        path : str or Path, optional
            Where to write it (atomically). Without it the text is only returned.

        Returns
        -------
        str
            The CSV text.
        """
        cols = self.table_columns()
        keys = list(cols)
        arrs = [np.asarray(cols[k]) for k in keys]
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(keys)
        n = len(arrs[0]) if arrs else 0
        for i in range(n):
            w.writerow([_cell(a[i]) for a in arrs])
        text = buf.getvalue()
        if path is not None:
            from trimopt.io.writers import write_atomic

            write_atomic(path, text)
        return text

    def to_dataframe(self) -> "pandas.DataFrame":  # noqa: F821
        """A ``pandas.DataFrame`` with one row per point (needs pandas).

        Returns
        -------
        pandas.DataFrame
            The columns of :meth:`table_columns`, NaN where a value is missing.
        """
        try:
            import pandas as pd
        except ImportError:  # pragma: no cover - optional
            raise InputError("to_dataframe needs pandas: pip install 'trimopt[tables]'") from None
        return pd.DataFrame({k: np.asarray(v) for k, v in self.table_columns().items()})

    def to_xarray(self) -> "xarray.Dataset":  # noqa: F821
        """An ``xarray.Dataset`` on the grid's dimensions (needs xarray).

        Returns
        -------
        xarray.Dataset
            Every column that is not a grid coordinate, shaped to the grid; a 1-D
            ``row`` dimension when the result is not a grid.
        """
        try:
            import xarray as xr
        except ImportError:  # pragma: no cover - optional
            raise InputError("to_xarray needs xarray: pip install 'trimopt[tables]'") from None
        cols = self.table_columns()
        axes = self.grid_axes()
        if not axes:
            n = len(next(iter(cols.values())))
            return xr.Dataset({k: ("row", np.asarray(v)) for k, v in cols.items()},
                              coords={"row": np.arange(n)})
        dims = list(axes)
        shape = tuple(len(np.asarray(v)) for v in axes.values())
        skip = set(dims)
        data = {k: (dims, np.asarray(v).reshape(shape)) for k, v in cols.items()
                if k not in skip}
        return xr.Dataset(data, coords={k: np.asarray(v) for k, v in axes.items()})


def _cell(v):
    if isinstance(v, (float, np.floating)):
        f = float(v)
        return f"{f:.12g}" if math.isfinite(f) else ""
    if isinstance(v, (np.bool_, bool)):
        return str(bool(v))
    if isinstance(v, np.integer):
        return int(v)
    return v
