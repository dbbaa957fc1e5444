"""The multi-rate run (CL-average buffer updated only at its sample instants) against the
single-rate run: the same arithmetic, so the same answers to round-off."""

import numpy as np
import pytest

from trimopt import load_model
from trimopt.closed_loop.simulation import ClosedLoop, LoopSettings, simulate


@pytest.fixture(scope="module")
def eng():
    return load_model("aerosonde-adaptive", propulsion="engine")


@pytest.mark.parametrize("turbulence", [None, "light"])
def test_multirate_run_equals_single_rate(eng, turbulence):
    kw = dict(flap_on_at=5.0, turbulence=turbulence)
    fast = LoopSettings(record_every=100, **kw)  # 50 ticks per CL sample: multi-rate
    slow = LoopSettings(record_every=10, **kw)  # 10 does not divide 50: single-rate
    loop_f = ClosedLoop(eng, fast, 30.0, 200.0)
    loop_s = ClosedLoop(eng, slow, 30.0, 200.0)
    a = simulate(eng, 30.0, 200.0, mass=11.0, duration=40.0, settings=fast, loop=loop_f,
                 speed_commands=[(20.0, 31.0)], seed=3)
    assert loop_f.tick_hold is not None and loop_s.tick_hold is None
    b = simulate(eng, 30.0, 200.0, mass=11.0, duration=40.0, settings=slow, loop=loop_s,
                 speed_commands=[(20.0, 31.0)], seed=3)
    # the flap moved and the CL average changed: the held-buffer ticks were exercised
    assert np.ptp(a.columns["flap"]) > 1e-3 and np.ptp(a.columns["CL_avg"]) > 1e-4
    assert np.array_equal(a.columns["t"], b.columns["t"][::10])
    for name in ("V", "h", "alpha", "flap", "elevator", "throttle", "CL_avg", "mass"):
        np.testing.assert_allclose(a.columns[name], b.columns[name][::10], rtol=1e-12,
                                   atol=1e-12, err_msg=name)
    for k in ("V", "h", "alpha", "mass"):  # the end state (the inputs are the last row's)
        assert a.final[k] == pytest.approx(b.final[k], rel=1e-12, abs=1e-12)
    assert a.peak_speed_deviation == pytest.approx(b.peak_speed_deviation, rel=1e-12)


def test_multirate_switch_same_rows(eng):
    kw = dict(flap_on_at=2.0, record_every=100, flap_period=0.5)
    a = simulate(eng, 30.0, 200.0, mass=11.0, duration=20.0, multirate=True, **kw)
    b = simulate(eng, 30.0, 200.0, mass=11.0, duration=20.0, multirate=False, **kw)
    assert np.ptp(a.columns["CL_avg"]) > 1e-4
    for name in a.columns:
        np.testing.assert_allclose(a.columns[name], b.columns[name], rtol=1e-12, atol=1e-13,
                                   err_msg=name)


def test_jit_compiled_run_is_bit_identical_to_the_virtual_machine():
    # the JIT flags (JIT_FLAGS: -O3 -march=native -ffp-contract=off -fno-math-errno) keep
    # IEEE arithmetic: no contraction into fused multiply-adds, no -ffast-math
    import shutil

    from trimopt.closed_loop.simulation import LoopSettings, simulate

    if not (shutil.which("gcc") or shutil.which("cc")):
        pytest.skip("no C compiler")
    m = load_model("aerosonde-adaptive", propulsion="engine")
    runs = [simulate(m, 30.0, 200.0, mass=11.0, duration=20.0,
                     settings=LoopSettings(flap_on_at=5.0, record_every=50, jit=jit),
                     speed_commands=[(10.0, 31.0)]) for jit in (False, True)]
    for k in ("V", "h", "elevator", "flap", "throttle", "mass", "CL_avg"):
        assert np.array_equal(runs[0].columns[k], runs[1].columns[k]), k


@pytest.mark.parametrize("field, value, allowed", [
    ("flap_law", "eq4.1", "flap law 'eq4.1' is not allowed; choose one of eq41, schedule, off"),
    ("lateral", "roll", "lateral loop 'roll' is not allowed; choose one of heading, bank, off"),
    ("rudder", "beta", "rudder loop 'beta' is not allowed; choose one of yaw_damper, "
                       "sideslip, off")])
def test_a_mode_outside_its_choices_is_refused_with_the_choices(field, value, allowed):
    from trimopt.closed_loop.settings import check_settings
    from trimopt.errors import InputError

    with pytest.raises(InputError) as e:
        check_settings(LoopSettings(**{field: value}))
    assert str(e.value) == allowed


@pytest.mark.parametrize("bad", [0, -3, 2.5, "10"])
def test_record_every_must_be_a_positive_integer(bad):
    from trimopt.closed_loop.settings import check_settings
    from trimopt.errors import InputError

    with pytest.raises(InputError, match="record_every"):
        check_settings(LoopSettings(record_every=bad))
    check_settings(LoopSettings(record_every=1))  # the smallest allowed


def test_fixed_step_defaults_to_one_classical_rk4_step():
    """fixed_step(f, x, u, p, dt) is one RK4 step of dt (its documented defaults), here on
    x' = -x^2 + u written out by hand: k1 = f(x), k2 = f(x + dt k1/2), ..."""
    import casadi as ca

    from trimopt.closed_loop.tick import fixed_step

    xs, us, ps = ca.SX.sym("x"), ca.SX.sym("u"), ca.SX.sym("p", 0)
    f = ca.Function("f", [xs, us, ps], [-xs**2 + us])
    x, u, dt = 0.7, 0.2, 0.3

    def g(v):
        return -v * v + u

    k1 = g(x)
    k2 = g(x + dt / 2 * k1)
    k3 = g(x + dt / 2 * k2)
    k4 = g(x + dt * k3)
    ref = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    got = float(ca.Function("s", [xs, us], [fixed_step(f, xs, us, ca.DM(0, 1), dt)])(x, u))
    assert got == pytest.approx(ref, rel=1e-15)
