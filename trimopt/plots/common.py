"""What every figure module shares: matplotlib with the Agg backend, atomic PNG saving,
the slice of a grid a speed plot draws."""

from __future__ import annotations

import re
from pathlib import Path
from dataclasses import dataclass
from typing import Any

import numpy as np

from trimopt.results import RAD_TO_DEG

__all__ = ["GridSlice", "grid_slice", "label_style_problems", "pyplot", "save_figure"]


def pyplot() -> Any:
    """``matplotlib.pyplot`` with the non-interactive Agg backend.

    Returns
    -------
    module
        ``matplotlib.pyplot``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str | Path, dpi: int = 110) -> Path:
    """Save ``fig`` through a temporary file and a rename, then close it.

    The format follows the suffix (``.png``, ``.pdf`` or ``.svg``); the file gets the
    user's umask permissions and is whole or absent (an error or Ctrl-C leaves nothing).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to save.
    path : str or Path
        Destination; its folder is created when missing.
    dpi : int
        Resolution in dots per inch.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    InputError
        If the suffix is not a supported figure format.
    """
    from trimopt.errors import InputError
    from trimopt.io.writers import FIGURE_SUFFIXES, atomic_path

    path = Path(path)
    fmt = path.suffix.lower()
    try:
        if fmt not in FIGURE_SUFFIXES:
            raise InputError(f"figure {str(path)!r}: unsupported format {fmt or '(none)'!r}; "
                             f"use {', '.join(FIGURE_SUFFIXES)}")
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format=fmt[1:])
    finally:
        pyplot().close(fig)
    return path


_PAREN_UNIT = re.compile(r"\((m/s|deg|deg/s|s|h|m|N|kg|g|g/h|kg/h|kg/s|%|-|1/s|rad|rad/s|Hz|km)\)")
_CAPITAL_WORD = re.compile(r"^[A-Z][a-z]{2,}\b")


def label_style_problems(fig: Any) -> list[str]:
    """Axis labels of a figure that break the one label style, ``quantity [unit]``.

    The style: a lower-case quantity (symbols such as ``CL`` or ``V`` as they are), then
    its unit in square brackets (``airspeed [m/s]``, ``alpha [deg]``, ``throttle [-]``);
    a dimensionless quantity may go without one. Units in parentheses (``time (s)``) and
    capitalised words (``Time``) are the problems reported.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to check.

    Returns
    -------
    list of str
        ``"panel 2 ylabel 'Time (s)': ..."`` per problem; empty when every label follows
        the style.
    """
    out = []
    for i, ax in enumerate(fig.get_axes()):
        for which, text in (("xlabel", ax.get_xlabel()), ("ylabel", ax.get_ylabel())):
            if _PAREN_UNIT.search(text):
                out.append(f"panel {i} {which} {text!r}: the unit goes in [brackets]")
            elif _CAPITAL_WORD.match(text):
                out.append(f"panel {i} {which} {text!r}: quantities are lower case")
    return out


@dataclass
class GridSlice:
    """The part of a grid a figure against speed draws: one line per value of ``curves``,
    every other axis held at its first value.

    Attributes
    ----------
    curves : str or None
        The axis drawn as one line per value (None: one line).
    values : list
        The values of ``curves`` (``[None]`` without it).
    select : ndarray of bool
        The rows of the held slice (all values of speed and ``curves``).
    held : list of str
        The held axes of more than one value, as ``"flap = -5 deg (1 of 3)"``.
    units : dict
        The table's units by axis name.
    curve_column : ndarray or None
        The per-row values of ``curves``.
    """

    curves: str | None
    values: list
    select: np.ndarray
    held: list
    units: dict
    curve_column: np.ndarray | None = None

    def label(self, name: str, value: float) -> str:
        """An axis value for a legend or title, radians shown in degrees.

        Parameters
        ----------
        name : str
            The axis.
        value : float
            Its value in SI units (radians for angles).

        Returns
        -------
        str
            For example ``"altitude = 1500 m"`` or ``"flap = -5 deg"``.
        """
        unit = self.units.get(name, "")
        shown = value * RAD_TO_DEG if unit == "rad" else value
        return f"{name} = {shown:g} {'deg' if unit == 'rad' else unit}".rstrip()

    def rows(self, value: Any) -> np.ndarray:
        """The rows of one line (``value`` of ``curves``, or None for the only line).

        Parameters
        ----------
        value : float or None
            A value of :attr:`values`.

        Returns
        -------
        ndarray of bool
        """
        return self.select if value is None else self.select & (self.curve_column == value)


def grid_slice(axes: dict, columns: dict, units: dict, n: int,
               curves: str | None = None) -> GridSlice:
    """Choose the lines and the held slice of a grid for a figure against speed.

    Parameters
    ----------
    axes : dict
        Axis name -> its values (``speed`` among them).
    columns : dict
        Column name -> per-row values (the axes among them).
    units : dict
        Column name -> unit (``"rad"`` is shown in degrees).
    n : int
        Number of rows.
    curves : str, optional
        The axis drawn as one line per value (default the first axis other than speed).

    Returns
    -------
    GridSlice
    """
    other = [k for k in axes if k != "speed"]
    curves = curves or (other[0] if other else None)
    sel = np.ones(n, bool)
    out = GridSlice(curves, list(axes[curves]) if curves else [None], sel, [], units,
                    columns[curves] if curves else None)
    for k in other:
        if k != curves:
            v0 = axes[k][0]
            sel &= columns[k] == v0
            if len(axes[k]) > 1:
                out.held.append(out.label(k, v0) + f" (1 of {len(axes[k])})")
    return out
