"""Atomic file writers and output-path checks: a file is either whole or absent.

Every file trimopt writes goes through :func:`atomic_path` (a temporary name in the same
folder, renamed into place when complete), so an error, Ctrl-C or SIGTERM never leaves a
partial or temporary file behind. Files get the permissions a plain ``open()`` would give
them under the user's umask (typically 0644), not the 0600 of :func:`tempfile.mkstemp`.

Output paths are checked *before* any work starts (:func:`check_output_dir`,
:func:`check_output_file`): an existing file where a folder is needed, an unwritable
place or an unsupported file format is an :class:`~trimopt.errors.InputError` naming the
option, the path and what is allowed.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path

from trimopt.errors import InputError

__all__ = ["write_atomic", "atomic_path", "check_output_dir", "check_output_file",
           "written_files", "FIGURE_SUFFIXES"]

FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
"""File formats the figure functions write (by suffix)."""

_WRITTEN: list[Path] = []


def written_files() -> list[Path]:
    """The files written by this process so far, in order (for interrupt messages).

    Returns
    -------
    list of Path
        Every path :func:`atomic_path` completed.
    """
    return list(_WRITTEN)


def _umask_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` that becomes ``path`` when the block succeeds.

    Parameters
    ----------
    path : str or Path
        The destination. Its folder is created when missing.

    Yields
    ------
    Path
        Where to write. On success it is given the umask's permissions and renamed to
        ``path``; on any exception (``KeyboardInterrupt`` included) it is removed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.",
                               suffix=f".tmp{path.suffix}")
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, path)
        _WRITTEN.append(path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_atomic(path: str | Path, text: str | bytes) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename.

    The file is either whole or absent: a failure or an interrupt leaves no partial
    file and no temporary file behind. Parent folders are created as needed.

    Parameters
    ----------
    path : str or Path
        Destination file.
    text : str or bytes
        The content.
    """
    with atomic_path(path) as tmp:
        if isinstance(text, bytes):
            tmp.write_bytes(text)
        else:
            tmp.write_text(text)


def _first_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_output_dir(path: str | Path, option: str = "--out") -> Path:
    """Check that ``path`` is (or can become) a writable folder.

    Parameters
    ----------
    path : str or Path
        The folder an option names.
    option : str
        The option, for the message.

    Returns
    -------
    Path
        The folder (not created yet).

    Raises
    ------
    InputError
        If ``path`` is an existing file, lies under a file, or is not writable.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{option} {str(path)!r} is an existing file; a folder is needed")
    base = _first_existing(p.absolute())
    if not base.is_dir():
        raise InputError(f"{option} {str(path)!r}: {str(base)!r} is a file, not a folder")
    if not os.access(base, os.W_OK | os.X_OK) or str(base).startswith(("/proc", "/sys")):
        raise InputError(f"{option} {str(path)!r}: {str(base)!r} is not writable")
    return p


def check_output_file(path: str | Path, option: str,
                      suffixes: Sequence[str] | None = None) -> Path:
    """Check that ``path`` can be written as a file of an allowed format.

    Parameters
    ----------
    path : str or Path
        The file an option names.
    option : str
        The option, for the message.
    suffixes : sequence of str, optional
        Allowed suffixes (``(".csv",)``); any when omitted.

    Returns
    -------
    Path
        The file (not written yet).

    Raises
    ------
    InputError
        If ``path`` is a folder, its folder cannot be written, or its suffix is not allowed.
    """
    p = Path(path)
    if str(path) == os.devnull:
        return p
    if p.is_dir() or str(path).endswith(os.sep):
        raise InputError(f"{option} {str(path)!r} is a folder; a file name is needed")
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise InputError(f"{option} {str(path)!r}: unsupported format {p.suffix or '(none)'!r}; "
                         f"use {', '.join(suffixes)}")
    check_output_dir(p.parent if str(p.parent) else ".", option=f"{option} folder")
    return p
