"""The thesis's classical stability-derivative model (App. B) against the exact Jacobian."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from trimopt import load_model
from trimopt.linear.derivatives import compare_with_exact, completed_model, thesis_model
from trimopt.linear.modal import modal_analysis
from trimopt.steady.trimming import trim

STATES = ("u", "w", "q", "theta")


@pytest.mark.parametrize("V, flap_deg", [(30.0, 0.0), (22.0, 5.0), (40.0, -5.0)])
def test_completed_classical_model_equals_exact_jacobian(aerosonde, V, flap_deg):
    """With the omitted terms added (derivatives.py items 1-6) the hand-derived textbook
    derivatives reproduce every entry of the exact stability-axis A and B to round-off
    (1e-7 relative): two independent derivations of the same linear model."""
    r = trim(aerosonde, V, 200.0, mass=11.0, flap=math.radians(flap_deg))
    c = compare_with_exact(aerosonde, r)
    for t in c["terms"]:
        assert t["completed"] == pytest.approx(t["exact"], rel=1e-7, abs=1e-9), t["term"]


def test_as_printed_modes_and_the_terms_that_explain_them(aerosonde):
    """App. B as printed is 7 % low on both frequencies at the thesis condition. Two
    documented omissions explain it: the CG transfer of lift in Mw (Cma is about the
    reference point, the CG is 0.079 c ahead) for the short period, and the Mu of the
    thrust line above the CG for the phugoid. Putting just those two entries back brings
    both frequencies within 2 % of the exact model; the rest (1/(1 - Zwdot), Zq, the
    CLmind polar) is the remainder."""
    r = trim(aerosonde, 30.0, 200.0, mass=11.0)
    c = compare_with_exact(aerosonde, r)
    ex, pr = c["modes"]["exact"], c["modes"]["as_printed"]
    for mode in ("short_period", "phugoid"):
        rel = pr[mode]["wn"] / ex[mode]["wn"] - 1
        assert -0.10 < rel < -0.04, (mode, rel)
    A = thesis_model(aerosonde, r).A.copy()
    Aco = completed_model(aerosonde, r).A
    A[2, 0], A[2, 1] = Aco[2, 0], Aco[2, 1]  # Mu + Mwdot Zu, Mw + Mwdot Zw
    ms = modal_analysis(A, STATES, 30.0)
    for mode in ("short_period", "phugoid"):
        assert ms[mode].wn == pytest.approx(ex[mode]["wn"], rel=0.02), mode
    # and the thesis's own trim values enter: alpha = 1.31 deg vs ours 1.2914 deg
    assert math.degrees(r.states["alpha"]) == pytest.approx(1.31, abs=0.02)


def test_as_printed_formulas_by_hand(aerosonde):
    """Spot checks of App. B's formulas evaluated by hand at the trim point."""
    r = trim(aerosonde, 30.0, 200.0, mass=11.0)
    d = thesis_model(aerosonde, r).derivatives
    a = aerosonde.data.sections["aero"]
    Q, S, c, m, U0 = r.outputs["qbar"], 0.55, 0.189941, 11.0, 30.0
    Iy = 1.122 + 0.5 * (1.135 - 1.122)
    assert d["Mq"] == pytest.approx(a["Cmq"] * c * Q * S * c / (2 * U0 * Iy), rel=1e-12)
    assert d["Zq"] == pytest.approx(-a["CLq"] * c * Q * S / (2 * U0 * m), rel=1e-12)
    assert d["Z_elevator"] == pytest.approx(-a["CLde"] * Q * S / m, rel=1e-12)
    assert d["X_thrust"] == 0.0
    # the flap columns: the flap's lift and moment derivatives (thesis Eqs. 2.1-2.6,
    # tests/test_flap_models.py) times the same dynamic-pressure factors
    from trimopt.physics.coefficients import flap_derivatives

    fd = flap_derivatives(aerosonde.data)
    assert abs(fd["CLdf"]) > 0.1
    assert d["Z_flap"] == pytest.approx(-fd["CLdf"] * Q * S / m, rel=1e-12)
    assert d["M_flap"] == pytest.approx(fd["Cmdf"] * Q * S * c / Iy, rel=1e-12)
    assert d["X_flap"] == pytest.approx(-a["CDdf"] * Q * S / m, rel=1e-12)


def test_engine_model_is_refused():
    from trimopt.errors import InputError

    m = load_model("aerosonde", propulsion="engine")
    r = trim(m, 30.0, 200.0, mass=11.0)
    with pytest.raises(InputError, match="propulsion = 'thrust'"):
        thesis_model(m, r)


def test_completed_model_with_the_thrust_line_off_the_cg_equals_exact_jacobian(tmp_path):
    """The shipped Aerosonde has its propeller hub at the origin (r_hub = 0, so the
    thrust line's height above the CG is the CG's own); with the hub moved to
    (0.05, 0, 0.04) m the thrust moment arm is 0.04 - z_cg = -0.0445 m at 11 kg, and the
    completed textbook derivatives (Mu, M_thrust) still equal the exact Jacobian."""
    src = (Path(__file__).parents[1] / "models" / "aerosonde.toml").read_text()
    old = 'r_hub = { value = [0.0, 0.0, 0.0]'
    assert old in src
    path = tmp_path / "aerosonde_hub.toml"
    path.write_text(src.replace(old, 'r_hub = { value = [0.05, 0.0, 0.04]'))
    model = load_model(str(path))
    r = trim(model, 30.0, 200.0, mass=11.0)
    terms = {t["term"]: t for t in compare_with_exact(model, r)["terms"]}
    for name in ("Mu", "M_thrust", "X_thrust", "Z_thrust"):
        t = terms[name]
        assert t["completed"] == pytest.approx(t["exact"], rel=1e-7, abs=1e-9), name
    assert abs(terms["M_thrust"]["exact"]) > 0.01
