
import numpy as np
import pytest

from trimopt import InputError
from trimopt.results import DEG_TO_RAD, RAD_TO_DEG
from trimopt.steady.statics import static_stability
from trimopt.steady.trimming import trim


def test_static_curve_crosses_zero_at_the_trim_alpha(aerosonde):
    """At the reference flap the held elevator and thrust are the trim's, and at trim
    q = alpha_dot = 0, so Cm_cg = 0 exactly at the trimmed alpha."""
    st = static_stability(aerosonde, 30.0, 200.0, mass=11.0, flaps=[0.0, 5 * DEG_TO_RAD])
    r = trim(aerosonde, 30.0, 200.0, mass=11.0)
    assert st.alpha_trim[0] == pytest.approx(r.states["alpha"], abs=1e-12)
    assert np.all(st.Cm_alpha < 0)  # statically stable, as the thesis finds (Sec. 3.1)
    # AeroSim's Cmdf > 0: a trailing-edge-down flap trims at a larger alpha
    assert st.alpha_trim[1] > st.alpha_trim[0]


def test_slope_against_finite_differences_of_the_curve(aerosonde):
    """dCm/dalpha at the trim alpha (exact, from the CasADi Jacobian) against a central
    difference of the curve itself at that alpha. With h = 1e-4 rad the truncation error is
    h^2 |d3Cm/dalpha3|/6 < 1e-7 (|d3Cm/dalpha3| < 50 here) and round-off eps/h ~ 1e-12."""
    st = static_stability(aerosonde, 25.0, 0.0, flaps=[0.0])
    a, h = st.alpha_trim[0], 1e-4
    fd_curve = static_stability(aerosonde, 25.0, 0.0, flaps=[0.0], alpha=[a - h, a, a + h])
    cm = fd_curve.Cm_cg[0]
    assert abs(cm[1]) < 1e-12  # the curve crosses zero at the reported trim alpha
    assert st.Cm_alpha[0] == pytest.approx((cm[2] - cm[0]) / (2 * h), abs=1e-7)
    assert st.static_margin[0] > 0


def test_needs_thrust_input(aerosonde_engine):
    with pytest.raises(InputError, match="propulsion='thrust'"):
        static_stability(aerosonde_engine, 30.0)


def test_result_protocol(aerosonde):
    """StaticStability speaks the shared protocol: status, ok, JSON-ready dict with the
    angles in rad and deg; a curve without a zero crossing is named in the message."""
    import json

    st = static_stability(aerosonde, 30.0, 200.0, mass=11.0, flaps=[0.0])
    d = json.loads(st.to_json())
    assert st.ok and d["status"] == "converged" and st.message == ""
    assert d["alpha_trim_deg"][0] == pytest.approx(st.alpha_trim[0] * RAD_TO_DEG, rel=1e-12)
    assert d["alpha_trim_rad"][0] == pytest.approx(st.alpha_trim[0], rel=1e-12)
    # alpha between 10 and 15 deg only: the zero-flap curve has no crossing there
    hi = static_stability(aerosonde, 30.0, 200.0, mass=11.0, flaps=[0.0],
                          alpha=np.radians(np.linspace(10, 15, 5)))
    assert np.isnan(hi.alpha_trim[0]) and "flap 0 deg" in hi.message
    assert json.loads(hi.to_json())["alpha_trim_deg"] == [None]
