"""The JSBSim importer against JSBSim itself (tests/jsbsim_reference.py) and against
independent references for its pieces (numpy/scipy interpolation, hostile XML)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jsbsim")
pytest.importorskip("defusedxml")

sys.path.insert(0, str(Path(__file__).parent))
from jsbsim_reference import (  # noqa: E402
    JSBSimReference,
    jsbsim_jacobian,
    jsbsim_trim,
)

from trimopt import linearize, load_model, trim  # noqa: E402
from trimopt.errors import ModelFileError  # noqa: E402
from trimopt.io.jsbsim.functions import interp1_clamped, parse_table, table_expr  # noqa: E402
from trimopt.io.jsbsim.safe_xml import parse_xml  # noqa: E402
from trimopt.linear.modal import modal_analysis  # noqa: E402

DEG = math.pi / 180
_REFS: dict = {}


def ref(name: str, gear: float, **kw) -> JSBSimReference:
    key = (name, gear, tuple(sorted(kw)))
    if key not in _REFS:
        _REFS[key] = JSBSimReference(name, gear=gear, **kw)
    return _REFS[key]


# ---------------------------------------------------------------- pieces -----------------
def test_interpolation_clamps_like_fgtable():
    """1-D: numpy.interp (clamps at the ends); 2-D: scipy on clamped keys."""
    from scipy.interpolate import RegularGridInterpolator

    xs, ys = [-0.1, 0.0, 0.1, 0.3], [-0.2, 0.25, 0.8, 1.1]
    for x in (-1.0, -0.1, -0.05, 0.0, 0.07, 0.3, 2.0):
        assert float(interp1_clamped(x, xs, ys)) == pytest.approx(np.interp(x, xs, ys),
                                                                   abs=1e-15)
    import xml.etree.ElementTree as ET

    el = ET.fromstring("""<table><independentVar lookup="row">a</independentVar>
        <independentVar lookup="column">b</independentVar><tableData>
              0.0  10.0  20.0
        -1.0  1.0  2.0   4.0
         0.0  0.5  1.5   3.0
         2.0  0.0  1.0   5.0
        </tableData></table>""")
    keys, data = parse_table(el, "t")
    rows, cols = np.array([-1.0, 0.0, 2.0]), np.array([0.0, 10.0, 20.0])
    vals = np.array([[1.0, 2.0, 4.0], [0.5, 1.5, 3.0], [0.0, 1.0, 5.0]])
    rgi = RegularGridInterpolator((rows, cols), vals)
    for r, c in [(-3, 5), (0.3, 12.0), (1.9, 25.0), (2.5, -4.0), (-0.5, 19.0)]:
        expect = rgi([[np.clip(r, -1, 2), np.clip(c, 0, 20)]])[0]
        assert float(table_expr(data, [r, c])) == pytest.approx(expect, abs=1e-14)


@pytest.mark.parametrize("payload, word", [
    ('<?xml version="1.0"?><!DOCTYPE l [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;">]>'
     '<fdm_config>&b;</fdm_config>', "unsafe"),
    ('<?xml version="1.0"?><!DOCTYPE l [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
     '<fdm_config>&x;</fdm_config>', "unsafe"),
    ("<fdm_config><metrics>", "not well-formed"),
])
def test_hostile_xml_is_refused_in_one_line(tmp_path, payload, word):
    f = tmp_path / "evil.xml"
    f.write_text(payload)
    with pytest.raises(ModelFileError) as e:
        load_model(str(f))
    msg = str(e.value)
    assert word in msg and str(f) in msg and "\n" not in msg


def test_oversized_and_deep_files_are_refused(tmp_path, monkeypatch):
    import trimopt.io.jsbsim.safe_xml as sx

    big = tmp_path / "big.xml"
    big.write_bytes(b"<fdm_config>" + b" " * (sx.MAX_BYTES + 1) + b"</fdm_config>")
    with pytest.raises(ModelFileError, match="larger than the limit"):
        parse_xml(big)
    deep = tmp_path / "deep.xml"
    deep.write_text("<a>" * (sx.MAX_DEPTH + 2) + "</a>" * (sx.MAX_DEPTH + 2))
    with pytest.raises(ModelFileError, match="nested deeper"):
        parse_xml(deep)


def _synthetic(tmp_path, extra_prop="velocities/vc-kts"):
    import jsbsim

    src = Path(jsbsim.get_default_root_dir()) / "aircraft" / "c172x" / "c172x.xml"
    text = src.read_text()
    hook = '<function name="aero/coefficient/CDo">'
    new = ('<function name="aero/coefficient/CDextra"><product><property>aero/qbar-area'
           f'</property><property>{extra_prop}</property><value>1e-6</value></product>'
           '</function>\n' + hook)
    f = tmp_path / "c172x_extra.xml"
    f.write_text(text.replace(hook, new, 1))
    return f


def test_unsupported_property_is_named_then_bindable(tmp_path):
    f = _synthetic(tmp_path)
    with pytest.raises(ModelFileError) as e:
        load_model(str(f))
    msg = str(e.value)
    assert str(f) in msg and "aero/coefficient/CDextra" in msg and "velocities/vc-kts" in msg
    m = load_model(str(f), bind={"velocities/vc-kts": 100.0})
    base = load_model("jsbsim:c172x")
    x, u = [50.0, 0.05, 0.0, 0.05, 1500.0, 0.0], [0.0, 0.0, 1000.0]
    p = [base.nominal["mass"], 1.0]
    # the extra drag is qbar S 1e-4 exactly
    qS = base.y(x, u, p)[base.outputs.index("qbar")] * 174.0 * 0.3048**2
    dD = m.y(x, u, p)[m.outputs.index("drag")] - base.y(x, u, p)[base.outputs.index("drag")]
    assert dD == pytest.approx(qS * 1e-4, rel=1e-9)


def test_mass_balance_matches_jsbsim():
    r = ref("c172x", 1.0)
    r.accelerations([50, 0.05, 0, 0.05, 1500], [0, 0, 1000])
    m = load_model("jsbsim:c172x")
    assert m.nominal["mass"] == pytest.approx(r.mass_kg, rel=1e-12)
    iyy = r.fdm["inertia/iyy-slugs_ft2"] * 1.3558179483314004
    assert m.constants["Iyy"] == pytest.approx(iyy, rel=1e-10)
    assert m.options["aircraft_class"] == "I"
    assert load_model("jsbsim:737").options["aircraft_class"] == "III"


def test_atmosphere_matches_jsbsim():
    from trimopt.physics.us1976 import us1976_english

    r = ref("c172x", 1.0)
    for h in (0.0, 1500.0, 10668.0, 11500.0, 15000.0):
        r.accelerations([50, 0.05, 0, 0.05, h], [0, 0, 1000])
        T, p, rho, a, nu = us1976_english(r.fdm["position/h-sl-ft"])
        assert rho == pytest.approx(r.fdm["atmosphere/rho-slugs_ft3"], rel=1e-12)
        assert a == pytest.approx(r.fdm["atmosphere/a-fps"], rel=1e-12)


# ---------------------------------------------------------------- trim vs JSBSim ---------
C172 = [  # (V m/s, h m, flap deg, gear)
    (50.0, 1500.0, 0.0, 1.0), (40.0, 500.0, 10.0, 1.0), (60.0, 3000.0, 0.0, 1.0),
    (35.0, 5.0, 20.0, 1.0)]  # 5 m: in ground effect (h/b = 0.45), gear clear
B737 = [(230.0, 10668.0, 0.0, 0.0), (150.0, 3000.0, 0.0, 0.0), (100.0, 1000.0, 15.0, 1.0),
        (200.0, 7000.0, 0.0, 0.0)]
CASES = [("c172x", *c) for c in C172] + [("737", *c) for c in B737]


# Tolerances: 10x the worst difference measured over each aircraft's cases
# (`tests/jsbsim_measure.py`, the table in docs/jsbsim.md; docs/testing.md lists them):
# c172x alpha 4.9e-7 deg, elevator 1.0e-8 rad, thrust 3.7e-8, modes 1.7e-7;
# 737 alpha 4.2e-6 deg, elevator 9.7e-8 rad, thrust 6.0e-7, modes 6.3e-7.
TOL = {"c172x": {"alpha_deg": 5e-6, "elevator": 1e-7, "thrust": 4e-7, "modes": 2e-6},
       "737": {"alpha_deg": 5e-5, "elevator": 1e-6, "thrust": 6e-6, "modes": 7e-6}}


def _assert_trim_equal(name, res, a, de, T):
    tol = TOL[name]
    assert abs(res.states["alpha"] - a) / DEG < tol["alpha_deg"]
    assert abs(res.inputs["elevator"] - de) < tol["elevator"]
    assert abs(res.inputs["thrust"] - T) / T < tol["thrust"]


def _model_and_ref(name, gear):
    m = load_model(f"jsbsim:{name}", gear=gear)
    kw = {"flap_norm_per_deg": 1 / 40.0} if name == "737" else {}
    return m, ref(name, gear, **kw)


@pytest.mark.parametrize("name, V, h, flap_deg, gear", CASES)
def test_trim_matches_jsbsim(name, V, h, flap_deg, gear):
    m, r = _model_and_ref(name, gear)
    res = trim(m, V, h, flap=flap_deg * DEG)
    a, de, T, resid = jsbsim_trim(r, V, h, flap=flap_deg * DEG)
    assert resid < 1e-9  # JSBSim's own accelerations vanish at the reference trim
    _assert_trim_equal(name, res, a, de, T)
    # and trimopt's trim is a trim for JSBSim too
    acc = r.accelerations(res.x[:5], res.u)
    assert np.max(np.abs(acc)) < 1e-6


@pytest.mark.parametrize("name, V, h, flap_deg, gear",
                         [CASES[0], CASES[1], CASES[4], CASES[6]])
def test_modes_match_jsbsim_jacobians(name, V, h, flap_deg, gear):
    m, r = _model_and_ref(name, gear)
    res = trim(m, V, h, flap=flap_deg * DEG)
    lin = linearize(m, res, states=["V", "alpha", "q", "theta"])
    ours = modal_analysis(lin)
    A = jsbsim_jacobian(r, res.x[:5], res.u)[:4, :4]
    theirs = modal_analysis(A, ["V", "alpha", "q", "theta"], V0=V)
    for mode in ("short_period", "phugoid"):
        assert ours[mode].wn == pytest.approx(theirs[mode].wn, rel=TOL[name]["modes"])
        assert ours[mode].zeta == pytest.approx(theirs[mode].zeta, rel=TOL[name]["modes"])


def test_handling_qualities_use_the_model_class():
    """MIL-F-8785C Fig. 3: Category C Level 1 needs wn_sp >= 0.87 rad/s for Class I but
    0.7 rad/s for Class III; the 737 is analysed as Class III, the c172x as Class I."""
    from trimopt import analyse
    from trimopt.linear.handling import cap_level

    assert cap_level(0.5, 0.8, "C", "I") == 2
    assert cap_level(0.5, 0.8, "C", "III") == 1
    assert cap_level(0.5, 0.8, "B", "I") == cap_level(0.5, 0.8, "B", "III") == 1
    for name, V, h, cls in (("737", 230.0, 10668.0, "III"), ("c172x", 50.0, 1500.0, "I")):
        m = load_model(f"jsbsim:{name}")
        assert m.aircraft_class == cls
        d = analyse(m, trim(m, V, h), states=["V", "alpha", "q", "theta"],
                    category="C").to_dict()
        assert d["handling_qualities"]["class"] == cls


@pytest.mark.parametrize("name, V, h, dm", [("c172x", 50.0, 1500.0, 150.0),
                                            ("737", 200.0, 7000.0, 8000.0)])
def test_mass_override_holds_cg_and_matches_jsbsim(name, V, h, dm):
    """``mass=`` holds CG and Iyy: JSBSim with a point mass added exactly at its CG."""
    m = load_model(f"jsbsim:{name}", gear=0.0 if name == "737" else 1.0)
    mass = m.nominal["mass"] + dm
    kw = {"flap_norm_per_deg": 1 / 40.0} if name == "737" else {}
    r = JSBSimReference(name, gear=m.nominal["gear"], extra_mass_kg=dm, **kw)
    try:
        res = trim(m, V, h, mass=mass)
        a, de, T, resid = jsbsim_trim(r, V, h)
        r.accelerations(res.x[:5], res.u)
        assert r.mass_kg == pytest.approx(mass, rel=1e-12)
    finally:
        r.close()
    assert resid < 1e-9
    _assert_trim_equal(name, res, a, de, T)


def test_unit_conversions_are_jsbsims():
    """FGXMLElement's conversions to JSBSim's internal units (1 ft = 0.3048 m exactly,
    1 lb = 0.45359237 kg exactly; JSBSim rounds the metre to 3.2808399 ft), and a unit
    with no conversion to the target is refused."""
    from trimopt.io.jsbsim.safe_xml import convert

    assert convert(0.7, "RAD", "RAD", "x") == 0.7
    assert convert(180.0, "DEG", "RAD", "x") == pytest.approx(math.pi, rel=1e-15)
    assert convert(2.0, "M", "FT", "x") == pytest.approx(2.0 / 0.3048, rel=1e-8)
    assert convert(2.0, "KG", "LBS", "x") == pytest.approx(2.0 / 0.45359237, rel=1e-15)
    assert convert(288.0, "IN2", "FT2", "x") == pytest.approx(2.0, rel=1e-15)
    assert convert(1.0, "M2", "FT2", "x") == pytest.approx(1.0 / 0.3048**2, rel=2e-8)
    assert convert(3.0, "FT", "IN", "x") == pytest.approx(36.0, rel=1e-15)
    # a slug is the mass that 1 lbf accelerates at 1 ft/s^2: g0 / (1 ft/s^2) pounds-mass,
    # g0 = 9.80665 m/s^2 exactly (JSBSim's 14.59390 kg is rounded: rel 2e-7)
    assert convert(2.0, "SLUG", "LBS", "x") == pytest.approx(2.0 * 9.80665 / 0.3048,
                                                             rel=1e-6)
    # kg m^2 in a slug ft^2: 1.355818; JSBSim's FGXMLElement divides by 1.35594 (rel 9e-5)
    slug_ft2 = 9.80665 / 0.3048 * 0.45359237 * 0.3048**2
    assert convert(3.0, "KG*M2", "SLUG*FT2", "x") == pytest.approx(3.0 / slug_ft2, rel=2e-4)
    assert convert(5.0, None, "RAD", "x") == 5.0
    with pytest.raises(ModelFileError, match="cannot be converted"):
        convert(1.0, "DEG", "FT", "where")


def test_aerosurface_scale_maps_both_signs_like_jsbsim():
    """JSBSim's aerosurface_scale, zero-centred: x > 0 scales by out_max / in_max, x < 0
    by out_min / in_min (here a position in rad, unequal up and down, to its -1..1
    normalised property, -0.8 .. 1)."""
    import types
    import xml.etree.ElementTree as ET

    import casadi as ca

    from trimopt.io.jsbsim.builder import _norm_map

    el = ET.fromstring("<aerosurface_scale name='fcs/elevator-pos-norm'>"
                       "<input>fcs/elevator-pos-rad</input>"
                       "<domain><min>-0.35</min><max>0.28</max></domain>"
                       "<range><min>-0.8</min><max>1</max></range></aerosurface_scale>")
    ac = types.SimpleNamespace(fcs={"fcs/elevator-pos-norm": el})
    x = ca.SX.sym("x")
    expr = _norm_map(ac, "fcs/elevator-pos-norm", ("fcs/elevator-pos-rad",),
                     {"fcs/elevator-pos-rad": x}, "test")
    f = ca.Function("f", [x], [expr])
    assert float(f(0.14)) == pytest.approx(0.14 / 0.28 * 1.0, rel=1e-15)
    assert float(f(-0.175)) == pytest.approx(-0.175 / -0.35 * -0.8, rel=1e-15)
    assert float(f(0.0)) == 0.0


@pytest.mark.parametrize("name", ["c172x", "737"])
def test_roll_and_yaw_inertia_of_the_twin_are_jsbsims_plus_the_lateral_cg_shift(
        name, tmp_path, monkeypatch):
    """JSBSim's own mass balance of the unmodified file (FGMassBalance: the CG and the
    inertia about it, tanks' own 0.4 m r^2 included) against the mirror-symmetric twin:
    its masses keep their distance from the centre line, so by the parallel-axis theorem
    Ixx and Izz are JSBSim's plus m y_cg^2, and the dropped lateral CG offset is noted
    with JSBSim's value (the c172x: 190 lb pilot at -14 in, 140 lb co-pilot at +14 in,
    y_cg = 4.227 in; the 737 is symmetric: no note)."""
    import jsbsim

    from trimopt.io.jsbsim.aircraft import read_jsbsim_aircraft
    from trimopt.io.jsbsim.catalog import jsbsim_aircraft_path

    monkeypatch.chdir(tmp_path)  # the c172x file writes a CSV log to the working folder
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.load_model(name)
    fdm.run_ic()
    y_cg = fdm["inertia/cg-y-in"]
    m_slug = fdm["inertia/weight-lbs"] / 32.174049  # JSBSim's lbtoslug
    shift = m_slug * (y_cg / 12.0) ** 2
    ac = read_jsbsim_aircraft(jsbsim_aircraft_path(name))
    assert ac.ixx_slugft2 == pytest.approx(fdm["inertia/ixx-slugs_ft2"] + shift, rel=1e-12)
    assert ac.izz_slugft2 == pytest.approx(fdm["inertia/izz-slugs_ft2"] + shift, rel=1e-12)
    assert ac.cg_in[1] == pytest.approx(y_cg, rel=1e-12, abs=1e-12)
    lateral = [n for n in ac.inertia_notes if n.startswith("lateral CG offset")]
    if name == "c172x":
        assert abs(y_cg) > 4.0 and lateral == [f"lateral CG offset y = {y_cg:g} in dropped"]
    else:
        assert y_cg == 0.0 and lateral == []


def test_alpha_dot_fixed_point_is_solved_in_closed_form_or_by_newton():
    """alpha_dot = G(alpha_dot): an affine G in closed form, a quadratic one
    (0.1 + 0.3 x + 0.2 x^2, the root (0.7 - sqrt(0.41)) / 0.4 of 0.2 x^2 - 0.7 x + 0.1)
    by Newton steps to round-off, and a G without alpha_dot returned as it is."""
    import casadi as ca

    from trimopt.io.jsbsim.builder import _solve_alphadot

    ad, q = ca.SX.sym("ad"), ca.SX.sym("q")
    cases = [(0.2 * q + 0.25 * ad, "closed form", 0.2 * 0.7 / 0.75),
             (0.1 + 0.3 * ad + 0.2 * ad**2, "newton", (0.7 - math.sqrt(0.41)) / 0.4),
             (0.2 * q, "none", 0.2 * 0.7)]
    for G, method, exact in cases:
        sol, how = _solve_alphadot(G, ad)
        assert how == method
        assert float(ca.Function("f", [q], [sol])(0.7)) == pytest.approx(exact, rel=1e-15)


def test_tank_inertia_factor_scales_its_own_pitch_inertia(tmp_path):
    """FGTank's own moment of inertia, 0.4 m r^2 times <inertia_factor>: a c172x tank
    (130 lb, radius 29.4 in) with factor 3 instead of the default 1 adds twice its own
    term to Iyy, the rest unchanged."""
    from trimopt.io.jsbsim.aircraft import LB_TO_SLUG, read_jsbsim_aircraft
    from trimopt.io.jsbsim.catalog import jsbsim_aircraft_path

    src = Path(jsbsim_aircraft_path("c172x"))
    text = src.read_text()
    old = '<radius unit="IN">29.4</radius>'
    assert old in text
    path = tmp_path / "c172x" / "c172x.xml"
    path.parent.mkdir()
    path.write_text(text.replace(old, old + "\n<inertia_factor>3.0</inertia_factor>", 1))
    own = 130.0 * LB_TO_SLUG * 0.4 * 29.4**2 / 144.0
    d = read_jsbsim_aircraft(path).iyy_slugft2 - read_jsbsim_aircraft(src).iyy_slugft2
    assert d == pytest.approx(2.0 * own, rel=1e-12)


def test_axis_function_is_referable_by_its_property_name(tmp_path):
    """JSBSim binds every ``<function name=...>`` of an axis to its property, so another
    function may read it: a drag term 0.5 * aero/coefficient/CDo (the c172x's
    qbar S 0.032, defined inside the DRAG axis) adds qbar S 0.016 to the drag."""
    import jsbsim

    src = Path(jsbsim.get_default_root_dir()) / "aircraft" / "c172x" / "c172x.xml"
    text = src.read_text()
    hook = '<function name="aero/coefficient/CDo">'
    new = ('<function name="aero/coefficient/CDhalf"><product><property>'
           'aero/coefficient/CDo</property><value>0.5</value></product></function>\n' + hook)
    f = tmp_path / "c172x_half.xml"
    f.write_text(text.replace(hook, new, 1))
    m, base = load_model(str(f)), load_model("jsbsim:c172x")
    x, u = [50.0, 0.05, 0.0, 0.05, 1500.0, 0.0], [0.0, 0.0, 1000.0]
    p = [base.nominal["mass"], 1.0]
    qS = base.y(x, u, p)[base.outputs.index("qbar")] * 174.0 * 0.3048**2
    dD = m.y(x, u, p)[m.outputs.index("drag")] - base.y(x, u, p)[base.outputs.index("drag")]
    assert dD == pytest.approx(qS * 0.016, rel=1e-9)


def _polar_model(CL0, CLa, CD_of, AR=7.5):
    """A stand-in model whose outputs are a closed-form polar CL(alpha), CD(alpha)."""
    import types

    def y(x, u, p):
        a = x[1]
        return np.array([CL0 + CLa * a, CD_of(CL0 + CLa * a, a)])

    return types.SimpleNamespace(
        states=("V", "alpha", "q", "theta", "h", "x"), inputs=("elevator", "flap", "thrust"),
        params=("mass", "gear"), nominal={"mass": 1000.0, "gear": 1.0}, outputs=("CL", "CD"),
        y=y, data=types.SimpleNamespace(AR=AR), constants={"mass_empty": 700.0})


def test_start_value_polar_fit_recovers_a_parabolic_polar():
    """The solvers' start values fit CD = CDmin + k CL^2 from three samples: for an exact
    parabola (CL = 0.3 + 5 alpha, CD = 0.025 + 0.045 CL^2) the fit is exact, so
    CDmin = 0.025 and the Oswald factor is 1 / (pi AR k)."""
    from trimopt.io.jsbsim.builder import _guess_sections

    K, AR = 0.045, 7.5
    s = _guess_sections(_polar_model(0.3, 5.0, lambda CL, a: 0.025 + K * CL**2, AR),
                        1000.0, 16.0, 50.0)["aero"]
    assert s["CL0"] == pytest.approx(0.3, rel=1e-12)
    assert s["CLa"] == pytest.approx(5.0, rel=1e-10)
    assert s["CDmin"] == pytest.approx(0.025, rel=1e-10)
    assert s["osw"] == pytest.approx(1.0 / (math.pi * AR * K), rel=1e-10)


def test_start_value_polar_fit_falls_back_on_a_non_physical_curvature():
    """A drag that falls with lift (k < 0, no parabolic polar) gives the fallback
    k = 0.05, never a negative or infinite Oswald factor."""
    from trimopt.io.jsbsim.builder import _guess_sections

    AR = 7.5
    for CD_of in (lambda CL, a: 0.03 - 0.01 * CL**2, lambda CL, a: 0.03 + 0.0 * a):
        s = _guess_sections(_polar_model(0.3, 5.0, CD_of, AR), 1000.0, 16.0, 50.0)["aero"]
        assert s["osw"] == pytest.approx(1.0 / (math.pi * AR * 0.05), rel=1e-12)


def test_table_smoothing_leaves_a_constant_key_on_the_exact_table():
    """``smoothing`` rounds the kinks only for a symbolic key (the unknowns the solvers
    differentiate); a constant key (a number or a bound property) reads FGTable's exact
    value, numpy's ``interp`` here, also at an interior breakpoint where the rounded
    ramp adds (slope jump) w / 4 (negative at this concave kink)."""
    import casadi as ca

    xs, ys = [0.0, 0.1, 0.3, 0.4], [0.0, 0.2, 0.1, 0.5]
    for x in (0.1, 0.3, 0.12, -1.0, 0.9):
        exact = float(np.interp(x, xs, ys))
        for key in (x, ca.SX(x)):
            got = interp1_clamped(key, xs, ys, smoothing=0.4)
            assert float(got) == pytest.approx(exact, abs=1e-15)
    xsym = ca.SX.sym("x")
    f = ca.Function("f", [xsym], [interp1_clamped(xsym, xs, ys, smoothing=0.4)])
    w = 0.4 * 0.1  # the rounding half-width at x = 0.1: 0.4 times the shorter segment
    assert float(f(0.1)) == pytest.approx(0.2 + (-0.5 - 2.0) * w / 4, rel=1e-12)


@pytest.mark.parametrize("tag, value", [("capacity", "-0.5"), ("contents", "-2")])
def test_tank_capacity_is_the_sum_and_a_negative_mass_is_refused(tmp_path, tag, value):
    """The fuel capacity is the sum of the FUEL tanks' <capacity> (the c172x's two
    130 lb tanks, the second enlarged to 200 lb: 330 lb, the fuel still 260 lb); a
    negative capacity or contents is refused naming the tank, the field and the value."""
    from trimopt.io.jsbsim.aircraft import read_jsbsim_aircraft
    from trimopt.io.jsbsim.catalog import jsbsim_aircraft_path

    src = Path(jsbsim_aircraft_path("c172x"))
    text = src.read_text()
    old = '<capacity unit="LBS">130</capacity>'
    assert text.count(old) == 2
    i = text.rindex(old)
    (tmp_path / "big").mkdir()
    big = tmp_path / "big" / "c172x.xml"
    big.write_text(text[:i] + old.replace("130", "200") + text[i + len(old):])
    ac = read_jsbsim_aircraft(big)
    assert ac.fuel_capacity_lb == 330.0 and ac.fuel_lb == 260.0
    assert read_jsbsim_aircraft(src).fuel_capacity_lb == 260.0
    el = f'<{tag} unit="LBS">130</{tag}>'
    i = text.rindex(el)
    (tmp_path / "neg").mkdir()
    neg = tmp_path / "neg" / "c172x.xml"
    neg.write_text(text[:i] + el.replace("130", value) + text[i + len(el):])
    with pytest.raises(ModelFileError, match=rf"tank 1/{tag} = {value}\.?0* lb: must be"):
        read_jsbsim_aircraft(neg)
