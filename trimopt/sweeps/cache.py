"""Compiled CasADi Functions, cached on disk per user.

A Function is code-generated to C, compiled once with the system C compiler into a
shared library and kept in the user cache folder (``platformdirs.user_cache_dir`` or
``$XDG_CACHE_HOME``, overridable with ``TRIMOPT_CACHE_DIR``), so a second process loads
it in milliseconds instead of compiling again.

Security (a shared library is code that runs when it is loaded):

- the folder is created with mode 0700 and refused if another user owns it or if group
  or others may write to it (then nothing is cached: the Function runs in the CasADi
  virtual machine);
- the key is the SHA-256 of the serialised Function (its equations and every number in
  them), the options, the compiler flags and the CasADi version; a library is loaded only
  when its sidecar file ``<key>.json`` records that key *and* the SHA-256 of the library
  file matches the one recorded at compile time; otherwise it is compiled again;
- no name from a model file reaches the generated C code: the Function is re-built under
  a name made from the key and with input/output names checked against
  ``[A-Za-z_][A-Za-z0-9_]*`` (others are replaced by ``i0, o1`` ...), and an SX Function is
  inlined, so no inner name survives; the generated source is checked before compiling.

Without a compiler (or with ``TRIMOPT_NO_COMPILE=1``) the Function itself is returned and
runs in the CasADi virtual machine: the same operations in the same order, so the same
answers (tested to 1e-12).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import re
import shutil
import stat
import subprocess
import tempfile
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import casadi as ca

__all__ = ["CompiledFunction", "cache_dir", "compile_cached", "function_key", "compiler",
           "private_dir", "CFLAGS", "FAST_CFLAGS"]

log = logging.getLogger("trimopt.sweeps.cache")

CFLAGS = ("-O1", "-fPIC", "-shared")
FAST_CFLAGS = ("-O3", "-fPIC", "-shared")
_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,63}$")
_LOADED: dict = {}  # key -> CompiledFunction, per process


@dataclass
class CompiledFunction:
    """A Function ready to call, and how it was obtained.

    Attributes
    ----------
    function : casadi.Function
        The compiled library (``casadi.external``) or, without a compiler, the original.
    key : str
        SHA-256 key of equations, options, flags and CasADi version.
    compiled : bool
        Whether ``function`` is native code (False: CasADi virtual machine).
    hit : bool
        Whether the library came from the disk cache (no compilation in this call).
    path : str
        The shared library ('' without one).
    seconds : float
        Time to obtain it (compile or load).
    reason : str
        Why it runs in the virtual machine, when it does.
    """

    function: ca.Function
    key: str
    compiled: bool
    hit: bool
    path: str = ""
    seconds: float = 0.0
    reason: str = ""


def cache_dir() -> Path:
    """The per-user cache folder for compiled Functions (created with mode 0700).

    Returns
    -------
    pathlib.Path
        ``$TRIMOPT_CACHE_DIR``, else ``platformdirs.user_cache_dir("trimopt")/compiled``
        (``$XDG_CACHE_HOME/trimopt/compiled`` or ``~/.cache/trimopt/compiled`` without
        platformdirs).
    """
    env = os.environ.get("TRIMOPT_CACHE_DIR")
    if env:
        return Path(env)
    try:
        import platformdirs

        base = Path(platformdirs.user_cache_dir("trimopt", appauthor=False))
    except ImportError:
        xdg = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        base = Path(xdg) / "trimopt"
    return base / "compiled"


def _private_dir(path: Path) -> str:
    """Create ``path`` (mode 0700) and return '' if it is private to us, else the reason."""
    try:
        path.mkdir(parents=True, exist_ok=True, mode=0o700)
        st = path.stat()
    except OSError as exc:
        return f"cannot create the cache folder {path}: {exc}"
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return f"cache folder {path} belongs to another user (uid {st.st_uid})"
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"cache folder {path} is writable by group or others (mode {st.st_mode & 0o777:o})"
    if st.st_mode & 0o077:
        try:
            os.chmod(path, 0o700)
        except OSError as exc:
            return f"cannot make the cache folder {path} private: {exc}"
    return ""


def private_dir(path: str | os.PathLike) -> str:
    """Create a cache folder (mode 0700) and check that only this user can write to it.

    Parameters
    ----------
    path : path
        The folder (created with its parents when missing).

    Returns
    -------
    str
        ``""`` when the folder is ours and private; otherwise why it must not be used
        (another user owns it, group or others may write to it, it cannot be created).
    """
    return _private_dir(Path(path))


def compiler() -> str | None:
    """The system C compiler (``$CC``, ``cc`` or ``gcc`` on PATH), or None.

    Returns
    -------
    str or None
        Absolute path of the compiler; None when there is none or ``TRIMOPT_NO_COMPILE``
        is set.
    """
    if os.environ.get("TRIMOPT_NO_COMPILE"):
        return None
    return _find_compiler(os.environ.get("CC"), os.environ.get("PATH"))


@lru_cache(maxsize=16)
def _find_compiler(cc: str | None, path: str | None) -> str | None:
    """The compiler on ``path`` (memoised per ``$CC`` and ``$PATH``: a PATH search costs
    ~0.1 ms, and the engine asks before every chunk it evaluates)."""
    for name in (cc, "cc", "gcc"):
        if name:
            found = shutil.which(name, path=path)
            if found:
                return found
    return None


def function_key(fn: ca.Function, options: dict | None = None,
                 cflags: tuple[str, ...] = CFLAGS) -> str:
    """SHA-256 of a Function's serialisation, the options, flags and CasADi version.

    Parameters
    ----------
    fn : casadi.Function
        The Function (its serialisation holds the whole expression graph and constants).
    options : dict, optional
        Anything else the result depends on (JSON-serialisable).
    cflags : tuple of str
        Compiler flags the library is built with.

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    h = hashlib.sha256()
    h.update(fn.serialize().encode())
    h.update(json.dumps(options or {}, sort_keys=True, default=str).encode())
    h.update(json.dumps({"casadi": ca.__version__, "cflags": list(cflags)}).encode())
    return h.hexdigest()


def _file_sha(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _safe_names(names: list[str], prefix: str) -> list[str]:
    out = []
    for k, n in enumerate(names):
        out.append(n if _IDENT.match(n) and n not in out else f"{prefix}{k}")
    return out


def _clean_function(fn: ca.Function, cname: str, expand: bool = True) -> ca.Function:
    """The same Function under a C-safe name, with C-safe I/O names and no inner names."""
    ins = _safe_names(list(fn.name_in()), "i")
    outs = _safe_names(list(fn.name_out()), "o")
    if fn.is_a("SXFunction"):
        args = fn.sx_in()
    elif not expand:
        args = fn.mx_in()
    else:
        try:
            fn = fn.expand()  # an MX graph of SX pieces becomes one SX graph
            args = fn.sx_in()
        except Exception:  # noqa: BLE001 - keep MX (names of inner Functions checked below)
            args = fn.mx_in()
    return ca.Function(cname, args, fn.call(args), ins, outs)


def _check_source(src: str, fn: ca.Function, names: list[str] | None = None) -> None:
    """Refuse generated C with a string literal that is not one of our safe names."""
    allowed = set(fn.name_in()) | set(fn.name_out()) | {fn.name()} | set(names or [])
    for lit in re.findall(r'"((?:[^"\\\n]|\\.)*)"', src):
        if lit and not _IDENT.match(lit) and lit not in allowed and not lit.startswith("#"):
            # CasADi's own literals (e.g. printf formats) are fixed strings of its runtime
            if not re.fullmatch(r"[%a-zA-Z0-9 .,:_\-\[\]()=+<>\\']*", lit):
                raise ValueError(f"unexpected string literal in generated C: {lit[:40]!r}")


def compile_cached(fn: ca.Function, options: dict | None = None, *,
                   map_size: int | None = None, derivatives: bool = False,
                   directory: str | os.PathLike | None = None,
                   cflags: tuple[str, ...] | None = None,
                   expand: bool = True) -> CompiledFunction:
    """Compile ``fn`` to native code once and reuse the library from the disk cache.

    Parameters
    ----------
    fn : casadi.Function
        Any CasADi Function (SX, or MX of SX pieces, which is expanded).
    options : dict, optional
        Extra key material (JSON-serialisable), e.g. the solver options baked into ``fn``.
    map_size : int, optional
        Compile ``fn`` mapped (serially) over this many points: the generated code is a
        loop around one copy of ``fn``, so its size does not depend on ``map_size``.
    derivatives : bool
        Also compile the Jacobian, the reverse derivative and the Jacobian of that
        (``jac_f``, ``adj1_f``, ``jac_adj1_f``): what an NLP needs for its constraint
        Jacobian and Lagrangian Hessian when ``fn`` is called (or mapped) inside it.
    directory : path, optional
        Cache folder (default :func:`cache_dir`).
    cflags : tuple of str, optional
        Compiler flags (default :data:`CFLAGS`). :data:`FAST_CFLAGS` (``-O3``) suits a
        small Function evaluated millions of times (the sweep engine); large Functions
        (OCP intervals) compile much longer at ``-O3`` for little gain. Neither enables
        ``-ffast-math``: IEEE arithmetic in the same order, so the answers are the same.
    expand : bool
        Expand an MX Function into one SX graph before generating code (default). False
        keeps the MX graph: its inner Functions become C functions and ``mapaccum``
        loops stay loops (the closed loop's chunk of ticks, which expanded would be
        unrolled tick by tick).

    Returns
    -------
    CompiledFunction
        The Function to call; ``.hit`` tells whether the library came from the cache and
        ``.compiled`` whether it is native code at all.
    """
    t0 = time.perf_counter()
    flags = tuple(cflags) if cflags is not None else CFLAGS
    key = function_key(fn, {"options": options or {}, "map_size": map_size,
                            "derivatives": bool(derivatives),
                            **({} if expand else {"expand": False})}, flags)
    cc = compiler()
    vm = fn.map(int(map_size)) if map_size and map_size > 1 else fn
    if cc is None:
        return CompiledFunction(vm, key, False, False, reason="no C compiler found")
    if key in _LOADED:
        return _LOADED[key]
    folder = Path(directory) if directory is not None else cache_dir()
    why = _private_dir(folder)
    if why:
        log.warning("not caching compiled code: %s", why)
        return CompiledFunction(vm, key, False, False, reason=why)
    cname = "trimopt_" + key[:24]
    lib = folder / f"{key}.so"
    side = folder / f"{key}.json"
    hit = _valid_entry(lib, side, key, cname)
    if not hit:
        # one compiler per key at a time: a second process (a worker, a parallel test
        # run, a second command) waits for the first one's library instead of building
        # the same one again
        with _key_lock(folder, key):
            hit = _valid_entry(lib, side, key, cname, quiet=True)
            if not hit:
                try:
                    _compile(fn, map_size, cname, cc, folder, lib, side, key, derivatives,
                             flags, expand)
                except (OSError, ValueError, subprocess.SubprocessError, RuntimeError) as exc:
                    log.warning("compilation failed (%s): using the CasADi virtual machine",
                                exc)
                    return CompiledFunction(vm, key, False, False,
                                            reason=f"compilation failed: {exc}")
    ext = ca.external(cname, str(lib))
    out = CompiledFunction(ext, key, True, hit, str(lib), time.perf_counter() - t0)
    log.info("%s compiled function %s (%.3f s)", "loaded cached" if hit else "compiled",
             key[:12], out.seconds)
    _LOADED[key] = out
    return out


def _valid_entry(lib: Path, side: Path, key: str, cname: str, quiet: bool = False) -> bool:
    """Whether ``lib`` is a cache entry for ``key``: its sidecar records the key, the name
    and the SHA-256 of the library file."""
    if not (lib.exists() and side.exists()):
        return False
    try:
        meta = json.loads(side.read_text())
        good = (meta.get("key") == key and meta.get("library_sha256") == _file_sha(lib)
                and meta.get("name") == cname)
    except (OSError, ValueError):
        good = False
    if not good and not quiet:
        log.warning("cache entry %s does not match its recorded hash: recompiling", key[:12])
    return good


@contextlib.contextmanager
def _key_lock(folder: Path, key: str):
    """An exclusive advisory lock on ``<key>.lock`` in the cache folder (POSIX ``flock``;
    without it, or when the lock file cannot be opened, no lock: at worst two processes
    compile the same library and the second rename wins, both files being equal)."""
    try:
        import fcntl
    except ImportError:  # not POSIX
        yield
        return
    try:
        fd = os.open(folder / f"{key}.lock", os.O_RDWR | os.O_CREAT, 0o600)
    except OSError:
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # closing releases the lock


def _interrupted(returncode: int) -> None:
    """Raise the interrupt that reached us or killed the compiler (Ctrl-C, SIGTERM): an
    interrupted compilation stops the command, it never falls back to the VM."""
    import signal

    import trimopt.interrupts as interrupts

    interrupts.check()
    if returncode < 0 and -returncode in (signal.SIGINT, signal.SIGTERM):
        raise interrupts.Interrupted(-returncode)


def _compile(fn, map_size, cname, cc, folder: Path, lib: Path, side: Path, key: str,
             derivatives: bool = False, flags: tuple[str, ...] = CFLAGS,
             expand: bool = True) -> None:
    if map_size and map_size > 1:
        inner = _clean_function(fn, cname + "_point", expand)
        clean = inner.map(cname, "serial", int(map_size), [], [])
    else:
        clean = _clean_function(fn, cname, expand)
    parts = [clean]
    if derivatives:  # named by CasADi's convention, found by casadi.external
        adj = clean.reverse(1)
        parts += [clean.jacobian(), adj, adj.jacobian()]
    with tempfile.TemporaryDirectory(prefix="build-", dir=folder) as tmp:
        src = Path(tmp) / f"{cname}.c"
        cg = ca.CodeGenerator(src.name, {"with_header": False, "with_mem": False})
        for part in parts:
            cg.add(part)
        cg.generate(tmp + os.sep)
        _check_source(src.read_text(), clean, [p.name() for p in parts])
        so = Path(tmp) / f"{cname}.so"
        proc = subprocess.run([cc, *flags, str(src), "-o", str(so), "-lm"],
                              capture_output=True, text=True, timeout=900)
        _interrupted(proc.returncode)
        if proc.returncode != 0:
            raise RuntimeError(proc.stderr.strip().splitlines()[-1] if proc.stderr else
                               f"{cc} exited with {proc.returncode}")
        os.chmod(so, 0o700)
        meta = {"key": key, "name": cname, "library_sha256": _file_sha(so),
                "casadi": ca.__version__, "cflags": list(flags), "compiler": cc,
                "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        sidetmp = Path(tmp) / "side.json"
        sidetmp.write_text(json.dumps(meta, indent=1))
        os.replace(so, lib)  # atomic: a concurrent loader sees the old file or the new one
        os.replace(sidetmp, side)
