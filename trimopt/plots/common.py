"""What every figure module shares: matplotlib with the Agg backend, atomic PNG saving."""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["pyplot", "save_figure"]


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
