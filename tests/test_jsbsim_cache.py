"""The disk cache of imported JSBSim Models (trimopt/io/jsbsim/model_cache.py).

A cached Model must be the built one (the same equations bit for bit), and never stale:
an edited aircraft file, an engine file that appears, or a change of the importer's code
builds again; a file that does not import is refused every time. These tests are about
the cache itself, so they give it their own folder (no C compilation happens here).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from trimopt.errors import ModelFileError  # noqa: E402
from trimopt.io.jsbsim import catalog, model_cache  # noqa: E402
from trimopt.io.jsbsim.builder import jsbsim_model  # noqa: E402
from trimopt.io.jsbsim.catalog import jsbsim_aircraft_path, load_jsbsim  # noqa: E402
from trimopt.io.jsbsim.six_dof import jsbsim_six_dof_model  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty model cache and an empty in-process cache."""
    folder = tmp_path / "cache"
    monkeypatch.setenv("TRIMOPT_CACHE_DIR", str(folder))
    monkeypatch.delenv("TRIMOPT_NO_MODEL_CACHE", raising=False)
    monkeypatch.setattr(catalog, "_CACHE", {})
    return folder / "models"


def _builds(monkeypatch):
    """Count the builds of the longitudinal and the 6-DOF model."""
    from trimopt.io.jsbsim import builder, six_dof

    n = {"longitudinal": 0, "six_dof": 0}

    def counted(fn, what):
        def run(*a, **k):
            n[what] += 1
            return fn(*a, **k)
        return run

    monkeypatch.setattr(builder, "jsbsim_model", counted(builder.jsbsim_model, "longitudinal"))
    monkeypatch.setattr(six_dof, "jsbsim_six_dof_model",
                        counted(six_dof.jsbsim_six_dof_model, "six_dof"))
    return n


def _copy(tmp_path, edit=None):
    src = jsbsim_aircraft_path("jsbsim:c172x").read_text()
    d = tmp_path / "aircraft" / "c172x"
    d.mkdir(parents=True, exist_ok=True)
    f = d / "c172x.xml"
    f.write_text(edit(src) if edit else src)
    return f


def _points(model, n=20, seed=3):
    rng = np.random.default_rng(seed)
    lo = np.array([30.0, -0.1, -0.2, -0.1, 0.0, 0.0])
    hi = np.array([70.0, 0.25, 0.2, 0.2, 3000.0, 100.0])
    X = lo[:, None] + (hi - lo)[:, None] * rng.random((6, n))
    U = np.vstack([rng.uniform(-0.3, 0.3, n), rng.uniform(0.0, 0.5, n),
                   rng.uniform(0.0, 3000.0, n)])
    P = np.vstack([np.full(n, model.nominal["mass"]), np.ones(n)])
    return X, U, P


def test_the_cached_model_is_the_built_one_bit_for_bit(cache, monkeypatch):
    n = _builds(monkeypatch)
    first = load_jsbsim("jsbsim:c172x")
    assert n == {"longitudinal": 1, "six_dof": 1}  # the 6-DOF: the six-axis check
    assert len(list(cache.glob("*.pickle"))) == 2  # both dynamics cached
    monkeypatch.setattr(catalog, "_CACHE", {})  # a new process
    again = load_jsbsim("jsbsim:c172x")
    six = load_jsbsim("jsbsim:c172x", dynamics="six_dof")
    assert n == {"longitudinal": 1, "six_dof": 1}  # both from the disk
    built = jsbsim_model(jsbsim_aircraft_path("jsbsim:c172x"), name="jsbsim:c172x")
    X, U, P = _points(built)
    for fn in ("f", "g"):
        ref = np.array(getattr(built, fn).map(X.shape[1])(X, U, P))
        got = np.array(getattr(again, fn).map(X.shape[1])(X, U, P))
        assert np.isfinite(ref).all()
        assert np.array_equal(ref, got)  # the same equations, exactly
    assert again.bounds == built.bounds and again.nominal == built.nominal
    assert again.constants == built.constants and again.options == built.options
    assert again.data.sections == built.data.sections == first.data.sections
    built6 = jsbsim_six_dof_model(jsbsim_aircraft_path("jsbsim:c172x"), name="jsbsim:c172x")
    assert six.states == built6.states and six.inputs == built6.inputs
    rng = np.random.default_rng(5)
    x6 = [rng.uniform(0.0, 0.1, (len(built6.states), 4)), rng.uniform(0.0, 0.1, (5, 4))]
    x6[0][built6.states.index("V")] = 50.0
    p6 = np.vstack([np.full(4, built6.nominal["mass"]), np.ones(4)])
    for fn in ("f", "g"):
        ref = np.array(getattr(built6, fn).map(4)(*x6, p6))
        assert np.isfinite(ref).all()
        assert np.array_equal(ref, np.array(getattr(six, fn).map(4)(*x6, p6)))


def test_an_edited_aircraft_file_builds_again(cache, tmp_path, monkeypatch):
    n = _builds(monkeypatch)
    f = _copy(tmp_path)
    m1 = load_jsbsim(str(f))
    # 10 % more zero-lift drag (CDo)
    f.write_text(f.read_text().replace("<value>0.032</value>", "<value>0.0352</value>", 1))
    m2 = load_jsbsim(str(f))
    assert n["longitudinal"] == 2
    x, u, p = [50.0, 0.05, 0.0, 0.05, 1500.0, 0.0], [0.0, 0.0, 1000.0], [1100.0, 1.0]
    assert m2.y(x, u, p)[m2.outputs.index("CD")] > m1.y(x, u, p)[m1.outputs.index("CD")]


def test_an_engine_file_that_appears_builds_again(cache, tmp_path, monkeypatch):
    n = _builds(monkeypatch)
    f = _copy(tmp_path)
    assert load_jsbsim(str(f)).options["aircraft_class"] == "I"
    side = json.loads(next(cache.glob("*.json")).read_text())
    looked_for = [p for p, sha in side["files"] if sha is None]
    assert any(p.endswith("eng_io320.xml") for p in looked_for)  # absent, recorded
    engines = f.parent / "Engines"
    engines.mkdir()
    (engines / "eng_io320.xml").write_text("<piston_engine><augmented>1</augmented>"
                                           "</piston_engine>")
    monkeypatch.setattr(catalog, "_CACHE", {})
    assert load_jsbsim(str(f)).options["aircraft_class"] == "IV"  # afterburner: class IV
    assert n["longitudinal"] == 2
    # and in the same process: the in-memory entry checks the files too
    (engines / "eng_io320.xml").unlink()
    assert load_jsbsim(str(f)).options["aircraft_class"] == "I"


def test_options_and_names_are_part_of_the_key(cache, monkeypatch):
    n = _builds(monkeypatch)
    a = load_jsbsim("jsbsim:c172x")
    b = load_jsbsim("jsbsim:c172x", gear=0.0)
    assert b is not a and b.nominal["gear"] == 0.0 and a.nominal["gear"] == 1.0
    path = jsbsim_aircraft_path("jsbsim:c172x")
    assert load_jsbsim(str(path)) is a  # the same file, name and options: one entry
    assert n["longitudinal"] == 2
    k = [model_cache.model_key(path, path.read_bytes(), "jsbsim:c172x", "longitudinal", o)
         for o in ({}, {"gear": 0.0}, {"bind": {"a": 1.0}}, {"bind": {"a": 2.0}})]
    assert len(set(k)) == 4
    # the same file spelt another way: its own entry (the Model's source is that spelling)
    other = path.parent / ".." / path.parent.name / path.name
    m = load_jsbsim(str(other))
    assert m.source == str(other) and a.source == str(path) and n["longitudinal"] == 3


def test_a_file_that_does_not_import_is_refused_every_time(cache, tmp_path):
    # a roll function the importer cannot read: the longitudinal import refuses it too
    hook = '<function name="aero/coefficient/Clb">'

    def edit(text):
        new = ('<function name="aero/coefficient/Clextra"><product><property>'
               'aero/qbar-area</property><property>velocities/vc-kts</property>'
               '<value>1e-9</value></product></function>\n')
        return text.replace(hook, new + hook, 1)

    f = _copy(tmp_path, edit)
    assert hook in f.read_text()
    for _ in range(2):
        with pytest.raises(ModelFileError, match="velocities/vc-kts"):
            load_jsbsim(str(f))
    assert not list(cache.glob("*.pickle"))


def test_a_damaged_entry_is_rebuilt_and_the_cache_can_be_turned_off(cache, monkeypatch):
    n = _builds(monkeypatch)
    load_jsbsim("jsbsim:c172x")
    for pickle_file in cache.glob("*.pickle"):
        pickle_file.write_bytes(pickle_file.read_bytes()[:-10])  # hash no longer matches
    monkeypatch.setattr(catalog, "_CACHE", {})
    load_jsbsim("jsbsim:c172x")
    assert n["longitudinal"] == 2
    monkeypatch.setenv("TRIMOPT_NO_MODEL_CACHE", "1")
    monkeypatch.setattr(catalog, "_CACHE", {})
    assert model_cache.models_dir() is None
    load_jsbsim("jsbsim:c172x")
    assert n["longitudinal"] == 3


def test_only_the_most_recent_entries_are_kept(cache, monkeypatch):
    monkeypatch.setattr(model_cache, "MAX_ENTRIES", 3)
    for i in range(5):
        assert model_cache.store_entry(f"{i:064x}", {"i": i}, [("/nowhere", None)])
    kept = sorted(p.stem for p in cache.glob("*.pickle"))
    assert len(kept) == 3 and len(list(cache.glob("*.json"))) == 3


def test_the_key_covers_every_trimopt_module_the_importer_runs():
    sys.path.insert(0, str(ROOT / "docs"))
    import package_graph

    pkg = ROOT / "trimopt"
    mods = {package_graph.module_name(p): p for p in pkg.rglob("*.py")}
    seen, todo = set(), ["trimopt.io.jsbsim.builder", "trimopt.io.jsbsim.six_dof"]
    while todo:
        m = todo.pop()
        if m not in seen:
            seen.add(m)
            todo += [i for i in package_graph.module_imports(mods[m]) if i in mods]
    hashed = set()
    for part in model_cache.CODE:
        p = pkg / part
        hashed |= set(p.glob("*.py")) if p.is_dir() else {p}
    missing = sorted(m for m in seen if mods[m] not in hashed)
    assert not missing, f"add to model_cache.CODE: {missing}"
