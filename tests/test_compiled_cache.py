"""The compiled-Function cache: a second process reuses the library (hit flag, not
timing), a tampered sidecar or library is not loaded but recompiled, the folder is
private, names never reach the C code, and the virtual-machine fallback gives the same
answers."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import textwrap

import casadi as ca
import numpy as np
import pytest

from trimopt.sweeps import cache
from trimopt.sweeps.cache import compile_cached

pytestmark = pytest.mark.skipif(cache.compiler() is None, reason="needs a C compiler")

PROBE = textwrap.dedent("""
    import json, sys
    from trimopt import load_model
    from trimopt.steady.engine import TrimPlan
    plan = TrimPlan(load_model("aerosonde"), chunk_size=16)
    from trimopt.sweeps.cache import compile_cached
    r = compile_cached(plan.point_fn, plan.options(), map_size=plan.chunk_size)
    print(json.dumps({"hit": r.hit, "compiled": r.compiled, "key": r.key, "path": r.path}))
""")


def _probe(folder):
    env = dict(os.environ, TRIMOPT_CACHE_DIR=str(folder))
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True,
                         text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_second_process_hits_and_tampering_recompiles(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    first = _probe(folder)
    assert first["compiled"] and not first["hit"]
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700
    second = _probe(folder)
    assert second["compiled"] and second["hit"] and second["key"] == first["key"]
    # the checks below read the disk exactly as a new process does: forget what this
    # process loaded before each one (no further subprocesses: each costs an import)
    from trimopt import load_model
    from trimopt.steady.engine import TrimPlan

    plan = TrimPlan(load_model("aerosonde"), chunk_size=16)

    def again():
        monkeypatch.setattr(cache, "_LOADED", {})
        r = compile_cached(plan.point_fn, plan.options(), map_size=plan.chunk_size,
                           directory=folder)
        assert r.key == first["key"] and r.compiled
        return r.hit

    assert again()
    side = folder / f"{first['key']}.json"
    meta = json.loads(side.read_text())
    good_sha = meta["library_sha256"]
    # a sidecar whose recorded hash does not match the library: not loaded, recompiled
    side.write_text(json.dumps({**meta, "library_sha256": "0" * 64}))
    assert not again()
    assert json.loads(side.read_text())["library_sha256"] == good_sha  # rewritten
    assert again()
    # a library changed after compilation: its hash no longer matches: recompiled
    with open(folder / f"{first['key']}.so", "ab") as f:
        f.write(b"\0tampered")
    assert not again()
    assert again()


def test_open_folder_is_refused(tmp_path, monkeypatch):
    folder = tmp_path / "shared"
    folder.mkdir()
    os.chmod(folder, 0o777)
    x = ca.SX.sym("x")
    r = compile_cached(ca.Function("f_open", [x], [3 * x]), directory=folder)
    assert not r.compiled and "writable by group or others" in r.reason
    assert float(r.function(2.0)) == 6.0  # still answers, in the virtual machine
    assert list(folder.iterdir()) == []


def test_names_are_escaped(tmp_path):
    evil = 'x"); system("touch /tmp/pwned'
    x = ca.SX.sym(evil, 2)
    fn = ca.Function("f_names", [x], [ca.sin(x)], [evil], ["y\n#include <evil>"])
    r = compile_cached(fn, directory=tmp_path)
    assert r.compiled
    assert r.function.name_in() == ["i0"] and r.function.name_out() == ["o0"]
    blob = open(r.path, "rb").read()
    assert b"system" not in blob and b"evil" not in blob and b"f_names" not in blob
    np.testing.assert_array_equal(np.array(r.function([0.5, 1.0])).ravel(),
                                  np.sin([0.5, 1.0]))


def test_virtual_machine_fallback_gives_the_same_table(tmp_path, monkeypatch):
    from trimopt import load_model
    from trimopt.sweeps.grid import make_grid
    from trimopt.linear.sweep import run_sweep

    monkeypatch.setenv("TRIMOPT_CACHE_DIR", str(tmp_path / "c"))
    model = load_model("aerosonde")
    grid = make_grid(np.linspace(18, 40, 10), [0.0, 3000.0], flap=np.radians([-10.0, 10.0]),
                     model=model)
    native = run_sweep(model, grid, chunk_size=16)
    monkeypatch.setenv("TRIMOPT_NO_COMPILE", "1")
    assert cache.compiler() is None
    plan_vm = run_sweep(model, grid, chunk_size=16, compile=None)
    vm = run_sweep(model, grid, chunk_size=16, compile=False)
    for other in (plan_vm, vm):
        assert list(other.table.status) == list(native.table.status)
        np.testing.assert_allclose(other.table.x, native.table.x, rtol=0, atol=1e-12)
        np.testing.assert_allclose(other.table.y, native.table.y, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(other.linear.A, native.linear.A, rtol=1e-12, atol=1e-12,
                                   equal_nan=True)


def test_no_compiler_means_virtual_machine(monkeypatch, tmp_path):
    x = ca.SX.sym("x")
    fn = ca.Function("f_vm", [x], [x * x])
    assert compile_cached(fn, directory=tmp_path).compiled
    monkeypatch.setenv("TRIMOPT_NO_COMPILE", "1")
    r = compile_cached(fn, directory=tmp_path)
    assert not r.compiled and r.reason == "no C compiler found"
    assert float(r.function(3.0)) == 9.0


LOCK_PROBE = textwrap.dedent("""
    import json
    import casadi as ca
    from trimopt.sweeps.cache import compile_cached
    x = ca.SX.sym("x", 3)
    r = compile_cached(ca.Function("locked", [x], [ca.sin(x) * x[0] + 7.25]))
    print(json.dumps({"hit": r.hit, "compiled": r.compiled, "key": r.key}))
""")


def test_concurrent_processes_compile_a_key_once(tmp_path):
    # Two processes ask for the same new library at once (pool workers, a parallel test
    # run): the second waits on the key's lock and loads the first one's library.
    import shutil

    log = tmp_path / "cc.log"
    cc = tmp_path / "slowcc"
    real = shutil.which("cc") or shutil.which("gcc")
    cc.write_text(f"#!/bin/sh\necho $$ >> {log}\nsleep 1\nexec {real} \"$@\"\n")
    os.chmod(cc, 0o755)
    env = dict(os.environ, TRIMOPT_CACHE_DIR=str(tmp_path / "c"), CC=str(cc))
    env.pop("TRIMOPT_NO_COMPILE", None)
    procs = [subprocess.Popen([sys.executable, "-c", LOCK_PROBE], env=env, text=True,
                              stdout=subprocess.PIPE) for _ in range(2)]
    outs = [json.loads(p.communicate(timeout=120)[0].strip().splitlines()[-1]) for p in procs]
    assert all(p.returncode == 0 for p in procs)
    assert len(log.read_text().split()) == 1  # one compiler run for the two processes
    assert all(o["compiled"] for o in outs) and outs[0]["key"] == outs[1]["key"]
    assert sorted(o["hit"] for o in outs) == [False, True]
