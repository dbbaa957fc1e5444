"""Built JSBSim Models, cached on disk by the content of every file the import read.

Importing an aircraft builds its CasADi equations from the XML (the c172x: about 0.05 s
for the longitudinal model and 0.1 s for the 6-DOF one, which the import builds as well
to check that all six axes translate). A warm process loads the built Model from the
user cache folder instead, in a few milliseconds.

Never stale. The entry's key is the SHA-256 of

- the aircraft file's bytes, its path (resolved and as given) and the model name;
- the dynamics and every option (``bind``, ``gear``, ``flap_full_deg``, ...);
- the source of every trimopt module the import runs (:data:`CODE`: ``io/jsbsim``,
  ``physics``, ``model.py``, ``results.py``, ``errors.py``, ``atomic.py``;
  ``tests/test_jsbsim_cache.py`` checks that the importer imports nothing else of
  trimopt);
- the CasADi, NumPy and Python versions.

Its sidecar ``<key>.json`` lists every file the build read or looked for (the aircraft
file, the engine files) with the SHA-256 of its bytes, or as absent; all are checked again
before the entry is used, so an edited engine file rebuilds too. An entry is written only
after the whole import succeeded (for a longitudinal model: the 6-DOF one as well), so
a file that does not import is refused every time.

Security: an entry is a pickle, code that runs when it is loaded. It lives in the same
private folder as the compiled libraries (:func:`trimopt.sweeps.cache.cache_dir`, mode
0700, refused if another user owns it or others may write to it: then nothing is
cached) and is loaded only when its SHA-256 matches the one its sidecar recorded.
``TRIMOPT_NO_MODEL_CACHE=1`` turns the cache off.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import pickle
import sys
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["CODE", "code_hash", "model_key", "load_entry", "store_entry", "files_unchanged",
           "models_dir"]

log = logging.getLogger("trimopt.io.jsbsim.model_cache")

_ROOT = Path(__file__).resolve().parents[2]  # the trimopt package
CODE = ("io/jsbsim", "physics", "__init__.py", "io/__init__.py", "model.py", "results.py",
        "errors.py", "atomic.py")
"""The trimopt sources (folders and files, relative to the package) an import runs."""
MAX_ENTRIES = 128
"""Entries kept; storing one more removes the least recently used. An entry is 0.1-1.3 MB
(the c172x: 0.4 MB longitudinal, 1.3 MB 6-DOF; about 0.35 MB on average), so the folder
stays below about 50 MB; importing the whole JSBSim fleet (``trimopt models --jsbsim``,
29 aircraft, both dynamics) stores 58."""
_FORMAT = 1
_CODE_HASH: list[str] = []
_WARNED: set[str] = set()


def code_hash() -> str:
    """SHA-256 of the sources in :data:`CODE` (computed once per process).

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    if not _CODE_HASH:
        h = hashlib.sha256()
        for part in CODE:
            p = _ROOT / part
            files = sorted(p.glob("*.py")) if p.is_dir() else [p]
            for f in files:
                h.update(str(f.relative_to(_ROOT)).encode() + b"\0" + f.read_bytes() + b"\0")
        _CODE_HASH.append(h.hexdigest())
    return _CODE_HASH[0]


def model_key(path: Path, content: bytes, name: str, dynamics: str,
              options: dict[str, Any]) -> str:
    """The cache key of one import.

    Parameters
    ----------
    path : Path
        The aircraft file.
    content : bytes
        Its bytes.
    name : str
        The model name.
    dynamics : str
        ``"longitudinal"`` or ``"six_dof"``.
    options : dict
        The builder's options (``bind``, ``gear``, ...).

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    import casadi
    import numpy

    h = hashlib.sha256()
    h.update(hashlib.sha256(content).digest())
    # the path as given too: the Model's ``source`` (messages) is that spelling
    meta = {"format": _FORMAT, "path": str(path.resolve()), "given": str(path), "name": name,
            "dynamics": dynamics, "options": options, "code": code_hash(),
            "casadi": casadi.__version__, "numpy": numpy.__version__,
            "python": sys.version, "pickle": pickle.HIGHEST_PROTOCOL}
    h.update(json.dumps(meta, sort_keys=True, default=repr).encode())
    return h.hexdigest()


def models_dir() -> Path | None:
    """The private folder of the cached models, or None when there is none to use.

    Returns
    -------
    Path or None
        ``<cache_dir>/models`` (:func:`trimopt.sweeps.cache.cache_dir`); None with
        ``TRIMOPT_NO_MODEL_CACHE`` set or when the folder is not private.
    """
    if os.environ.get("TRIMOPT_NO_MODEL_CACHE"):
        return None
    from trimopt.sweeps.cache import cache_dir, private_dir

    base = cache_dir()
    folder = base / "models"
    why = private_dir(base) or private_dir(folder)
    if why:
        if why not in _WARNED:  # once per process, not at every load
            _WARNED.add(why)
            log.warning("not caching imported models: %s", why)
        return None
    return folder


def files_unchanged(files: list) -> bool:
    """Whether every file of a manifest still has the content it was read with.

    Parameters
    ----------
    files : list of (str, str or None)
        ``(path, SHA-256)``, ``None`` for a file that was looked for and absent
        (:func:`trimopt.io.jsbsim.safe_xml.recording_reads`).

    Returns
    -------
    bool
    """
    for path, sha in files:
        p = Path(path)
        if sha is None:
            if p.is_file():
                return False
            continue
        try:
            if hashlib.sha256(p.read_bytes()).hexdigest() != sha:
                return False
        except OSError:
            return False
    return True


def load_entry(key: str) -> tuple[Any, list] | None:
    """The cached object of ``key`` and its manifest, when both check out.

    Parameters
    ----------
    key : str
        :func:`model_key`.

    Returns
    -------
    (object, list) or None
        The Model and the files it was built from; None on a miss, a sidecar that does
        not match, a changed file or an entry that does not load.
    """
    folder = models_dir()
    if folder is None:
        return None
    data_file, side = folder / f"{key}.pickle", folder / f"{key}.json"
    try:
        meta = json.loads(side.read_text())
        blob = data_file.read_bytes()
    except (OSError, ValueError):
        return None
    if meta.get("key") != key or meta.get("sha256") != hashlib.sha256(blob).hexdigest():
        log.warning("model cache entry %s does not match its sidecar: rebuilding", key[:12])
        return None
    files = [tuple(f) for f in meta.get("files", [])]
    if not files or not files_unchanged(files):
        return None
    try:
        obj = pickle.loads(blob)  # noqa: S301 - our private folder, hash checked above
    except Exception as exc:  # noqa: BLE001 - any failure: build again
        log.warning("model cache entry %s does not load (%s): rebuilding", key[:12], exc)
        return None
    try:
        os.utime(data_file)  # recently used (MAX_ENTRIES keeps the most recent)
    except OSError:
        pass
    log.info("loaded cached model %s", key[:12])
    return obj, files


def store_entry(key: str, obj: Any, files: list) -> bool:
    """Write an entry atomically (the pickle, then its sidecar).

    Parameters
    ----------
    key : str
        :func:`model_key`.
    obj : object
        The Model.
    files : list of (str, str or None)
        Every file the build read or looked for.

    Returns
    -------
    bool
        Whether it was written (False without a private folder, or when the object does
        not pickle).
    """
    folder = models_dir()
    if folder is None or not files:
        return False
    try:
        blob = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as exc:  # noqa: BLE001 - an unpicklable option: just not cached
        log.warning("model %s not cached (%s)", key[:12], exc)
        return False
    meta = {"key": key, "sha256": hashlib.sha256(blob).hexdigest(),
            "files": [list(f) for f in files]}
    try:
        with tempfile.TemporaryDirectory(prefix="model-", dir=folder) as tmp:
            t_data, t_side = Path(tmp) / "m.pickle", Path(tmp) / "m.json"
            t_data.write_bytes(blob)
            t_side.write_text(json.dumps(meta, indent=1))
            os.chmod(t_data, 0o600)
            os.chmod(t_side, 0o600)
            # atomic: a concurrent reader sees the old pair, the new one, or a pickle
            # whose hash its sidecar does not record (and rebuilds)
            os.replace(t_data, folder / f"{key}.pickle")
            os.replace(t_side, folder / f"{key}.json")
    except OSError as exc:
        log.warning("model %s not cached (%s)", key[:12], exc)
        return False
    _evict(folder)
    return True


def _evict(folder: Path) -> None:
    """Remove the least recently used entries beyond :data:`MAX_ENTRIES`."""
    entries = []
    for f in folder.glob("*.pickle"):
        try:
            entries.append((f.stat().st_mtime, f))
        except OSError:
            continue
    entries.sort(reverse=True)
    for _, f in entries[MAX_ENTRIES:]:
        for old in (f.with_suffix(".json"), f):
            try:
                old.unlink()
            except OSError:
                pass
