"""Scaled controllability/observability ranks, PBH measures and sensor sets."""

from __future__ import annotations

import numpy as np
import pytest

from trimopt.linear.ctrb_obsv import controllability, observability, resolve_sensors
from trimopt.errors import InputError
from trimopt.linear.linearization import linearize


def test_thesis_condition_controllable_and_observable(aerosonde, thesis_point):
    """The thesis (Sec. 4.1) states the aircraft is controllable and observable."""
    lin = linearize(aerosonde, thesis_point)
    c = controllability(lin)
    assert c.controllable and c.rank == 4
    assert c.per_input_rank == {"elevator": 4, "flap": 4, "thrust": 4}
    # PBH: every mode reachable from every input (gains well above round-off)
    for mode, d in c.pbh.items():
        assert min(d.values()) > 1e-4, mode
    o = observability(lin, "all_states")
    assert o.observable and o.singular_values[-1] > 0.5  # C = I: well conditioned
    for s in ("airspeed_pitch_rate", "pitch_rate", "airspeed"):
        assert observability(lin, s).observable, s


def test_modal_gains_rank_the_inputs(aerosonde, thesis_point):
    """Per 0.05 rad of deflection the elevator (a pitch-moment control) drives both modes
    hardest; the flap drives the short period at 1/6 and the phugoid at about half of the
    elevator's rate (its direct lift is largely absorbed by alpha through the short
    period); 1.5 N of thrust is the weakest."""
    c = controllability(linearize(aerosonde, thesis_point))
    sp, ph = c.pbh["short_period"], c.pbh["phugoid"]
    assert sp["elevator"] == max(sp.values()) and ph["elevator"] == max(ph.values())
    assert 0.1 < sp["flap"] / sp["elevator"] < 0.3
    assert 0.3 < ph["flap"] / ph["elevator"] < 0.7
    assert c.weakest == {"short_period": "thrust", "phugoid": "thrust"}
    # the modal gain is |W B| with W = V^-1, V unit columns: check against that directly
    lin = linearize(aerosonde, thesis_point)
    from trimopt.linear.ctrb_obsv import _scaled_system
    As, Bs, _, _ = _scaled_system(lin)
    ev, V = np.linalg.eig(As)
    V = V / np.linalg.norm(V, axis=0)
    k = int(np.argmax(np.abs(ev)))
    assert sp["elevator"] == pytest.approx(abs(np.linalg.inv(V)[k] @ Bs[:, 0]), rel=1e-10)


def test_pbh_against_a_constructed_uncontrollable_system(aerosonde, thesis_point):
    """Remove the input path to one mode: rank drops by its order and its cosine is 0."""
    lin = linearize(aerosonde, thesis_point, inputs="elevator")
    # make B lie in the span of the short-period right eigenvectors only
    ev, V = np.linalg.eig(lin.A)
    k = int(np.argmax(np.abs(ev)))
    lin.B = np.real(V[:, [k]] + np.conj(V[:, [k]]))
    c = controllability(lin)
    assert c.rank == 2
    assert c.pbh["phugoid"]["elevator"] < 1e-12
    assert c.pbh_min_sv["phugoid"] < 1e-12


def test_distance_is_not_observable_from_airspeed_and_pitch_rate(aerosonde, thesis_point):
    lin = linearize(aerosonde, thesis_point, states="V,alpha,q,theta,h,x",
                    outputs="V,alpha,q,theta,h,x")
    o = observability(lin, "airspeed_pitch_rate")
    assert not o.observable and o.rank < 6
    assert any(n.startswith("distance") for n in o.unobservable_modes)
    assert observability(lin, "V,alpha,q,theta,h,x").observable


def test_rank_is_independent_of_units(aerosonde, thesis_point):
    """Expressing alpha and theta in degrees changes the raw matrices but not the scaled
    singular values' rank."""
    lin = linearize(aerosonde, thesis_point)
    c1 = controllability(lin)
    T = np.diag([1.0, 180 / np.pi, 180 / np.pi, 180 / np.pi])
    lin.A, lin.B = T @ lin.A @ np.linalg.inv(T), T @ lin.B
    assert controllability(lin).rank == c1.rank == 4


@pytest.mark.parametrize("sensors, words", [
    ("foo,bar", ["names nothing that exists", "V, alpha, q, theta"]),
    ("V,foo", ["unknown sensor 'foo'"]),
    ("imu", ["needs", "load_factor"]),
])
def test_sensor_set_errors(aerosonde, thesis_point, sensors, words):
    lin = linearize(aerosonde, thesis_point)
    with pytest.raises(InputError) as exc:
        observability(lin, sensors)
    for w in words:
        assert w in str(exc.value)


def test_sensor_presets_resolve():
    assert resolve_sensors("airspeed_pitch_rate", ("V", "alpha", "q", "theta")) == \
        ("airspeed_pitch_rate", ("V", "q"))
    assert resolve_sensors(["q"], ("q",)) == ("q", ("q",))


def test_condition_number_is_that_of_the_scaled_kalman_matrix(aerosonde, thesis_point):
    """The documented scaled system (As = Dx^-1 A Dx / w0, Bs = Dx^-1 B Du / w0, w0 the
    spectral radius of A) and python-control's Kalman matrix [Bs, As Bs, ...]: the report's
    condition number is numpy's 2-norm condition number of it, and far from 1 (the
    phugoid is slow next to the short period)."""
    import control

    from trimopt.linear.ctrb_obsv import scaling

    lin = linearize(aerosonde, thesis_point)
    Dx, Du = scaling(lin, "states"), scaling(lin, "inputs")
    w0 = np.max(np.abs(np.linalg.eigvals(lin.A)))
    As = np.diag(1 / Dx) @ lin.A @ np.diag(Dx) / w0
    Bs = np.diag(1 / Dx) @ lin.B @ np.diag(Du) / w0
    K = control.ctrb(As, Bs)
    c = controllability(lin)
    assert c.singular_values == pytest.approx(np.linalg.svd(K, compute_uv=False), rel=1e-9)
    assert c.condition == pytest.approx(np.linalg.cond(K), rel=1e-9)
    assert c.condition > 10.0
