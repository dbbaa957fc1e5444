"""Shared fixtures: models are built once per session (building compiles nothing, but the
trim batch Function is JIT-compiled on first use and cached on the model's problem)."""

import importlib.util
from pathlib import Path

import pytest

from trimopt import load_model

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def aerosonde():
    return load_model("aerosonde")


@pytest.fixture(scope="session")
def aerosonde_engine():
    return load_model("aerosonde", propulsion="engine")


@pytest.fixture(scope="session")
def adaptive():
    return load_model("aerosonde-adaptive")


@pytest.fixture(scope="session")
def thesis_point(aerosonde):
    """The thesis's trim: 30 m/s, ISA 200 m, 11 kg, zero flap, level (thrust input)."""
    from trimopt.steady.trimming import trim

    return trim(aerosonde, 30.0, 200.0, mass=11.0)


@pytest.fixture(scope="session")
def numpy_reference():
    """The independent plain-numpy implementation of the equations (benchmarks/)."""
    spec = importlib.util.spec_from_file_location("aerosonde_numpy",
                                                  ROOT / "benchmarks" / "aerosonde_numpy.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
