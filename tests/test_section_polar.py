"""Section polars: NeuralFoil against published data, the table, its spline, the increment.

NeuralFoil runs here (``make test`` installs the extra ``trimopt[airfoil]``); the module is
skipped only where the extra is not installed.
"""

from __future__ import annotations

import math
import tomllib

import casadi as ca
import numpy as np
import pytest

from trimopt.cli import main
from trimopt.errors import ModelFileError
from trimopt.io.section_polar_file import (
    format_section_polar,
    load_section_polar,
    read_section_polar,
)
from trimopt.physics import thin_airfoil as ta
from trimopt.physics.atmosphere import dynamic_viscosity, isa
from trimopt.physics.interpolation import Spline2D, SplineND
from trimopt.physics.section_polar import bucket_fit, point_notes, reynolds_number

nf = pytest.importorskip("neuralfoil")
asb = pytest.importorskip("aerosandbox")

from trimopt.airfoil.section_analysis import analyse_section  # noqa: E402

FLAPS = [-5.0, 0.0, 5.0, 10.0]
RES = [2e5, 3e5, 4.5e5]
CL = [round(0.1 * i, 10) for i in range(16)]


@pytest.fixture(scope="module")
def table():
    """NACA 4415, hinge at 80 % chord: four flaps x three Reynolds numbers."""
    return analyse_section("naca4415", hinge_x_c=0.8, reynolds=RES, flap_deg=FLAPS, cl=CL)


# --- physics pieces against closed forms -----------------------------------------------

def test_sutherland_viscosity_matches_the_standard_atmosphere_table():
    # U.S. Standard Atmosphere 1976, Table I: 1.7894e-5 Pa s at 0 m (288.15 K) and
    # 1.4216e-5 at 11 km (216.65 K), printed to 5 digits: 5e-5 relative
    assert dynamic_viscosity(288.15) == pytest.approx(1.7894e-5, rel=5e-5)
    assert dynamic_viscosity(216.65) == pytest.approx(1.4216e-5, rel=5e-5)
    T = ca.SX.sym("T")
    assert float(ca.Function("m", [T], [dynamic_viscosity(T)])(250.0)) == pytest.approx(
        dynamic_viscosity(250.0), rel=1e-15)


def test_reynolds_number_of_the_aerosonde_chord():
    T, _, rho, _ = isa(200.0)
    re = reynolds_number(rho, 30.0, 0.189941, T)
    # rho V c / mu by hand: 1.2017 * 30 * 0.189941 / 1.7828e-5 (Sutherland at 286.85 K)
    assert re == pytest.approx(1.2017 * 30 * 0.189941 / 1.78282e-5, rel=2e-4)


def test_spline_nd_reproduces_the_grid_and_tricubic_polynomials():
    axes = [np.linspace(0, 1.5, 7), np.radians([-10, -5, 0, 5, 10, 20.0]),
            np.log([1.5e5, 2.5e5, 4e5, 6.5e5])]

    def g(x, y, z):  # in the tensor space of three not-a-knot cubic splines
        return x**3 - 2 * x * y**2 + y**3 * z - 0.1 * z**3

    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    s = SplineND(axes, g(X, Y, Z))
    v = ca.SX.sym("v", 3)
    f = ca.Function("f", [v], [s(v[0], v[1], v[2])])
    for p in [(0.33, 0.05, 12.3), (1.2, -0.1, 12.9), (0.0, 0.3, 13.3)]:
        assert float(f(p)) == pytest.approx(g(*p), abs=1e-9)
        assert s(*p) == pytest.approx(float(f(p)), abs=1e-12)
    # two dimensions: the same spline as Spline2D (the engine tables)
    A = np.random.default_rng(1).normal(size=(7, 6))
    s2, sn = Spline2D(axes[0], axes[1], A), SplineND(axes[:2], A)
    for p in [(0.2, 0.1), (1.37, -0.15)]:
        assert sn(*p) == pytest.approx(s2(*p), abs=1e-12)
    # an axis of 3 knots is the parabola through them
    sp = SplineND([[0.0, 1.0, 3.0]], [1.0, 2.0, 10.0])
    assert sp(2.0) == pytest.approx(5.0, abs=1e-12)  # y = 1 + x^2


def test_bucket_fit_recovers_a_parabola():
    cl = np.linspace(0, 1.5, 16)
    cd = 0.009 + 0.012 * (cl - 0.55) ** 2
    clb, cdb, k = bucket_fit(cl, cd, np.ones(16, bool))
    assert (clb, cdb, k) == pytest.approx((0.55, 0.009, 0.012), abs=1e-12)


def test_bucket_fit_takes_at_least_the_three_points_around_the_minimum():
    """A coarse polar whose 1.5 x min(Cd) band holds only the two points either side of
    the vertex (Cd = 0.01 + 0.5 (Cl - 0.45)^2 at Cl = 0, 0.3, ..., 1.2): the fit takes the
    three around the minimum, which an exact parabola passes through, so the bucket is
    recovered exactly (two points do not determine a parabola)."""
    cl = np.linspace(0.0, 1.2, 5)
    cd = 0.01 + 0.5 * (cl - 0.45) ** 2
    assert np.sum(cd <= 1.5 * cd.min()) == 2
    assert bucket_fit(cl, cd, np.ones(5, bool)) == pytest.approx((0.45, 0.01, 0.5),
                                                                 abs=1e-12)


# --- NeuralFoil against published data and against thin-airfoil theory ----------------

def test_neuralfoil_e387_matches_the_langley_ltpt_polar_at_re_3e5():
    """E387 at Re = 3e5 (McGhee, Walker & Millard 1988, NASA TM-4062, Langley LTPT; the
    same polar is UIUC LSATs' validation case, Selig et al., Summary of Low-Speed Airfoil
    Data Vol. 1, 1995): lift about 0.4 at zero incidence with a slope near 0.1 per deg,
    and a laminar bucket with cd about 0.008-0.010 for cl 0.4-1.0. The bands (cl +-0.1,
    cd 0.0065-0.0120) cover the reading of the published figures and the difference between
    XFoil (NeuralFoil's training data, a few per cent from NeuralFoil) and the tunnel at
    this Reynolds number (about 10 % in cd)."""
    t = analyse_section("e387", hinge_x_c=0.8, reynolds=[3e5], flap_deg=[0.0],
                        cl=[0.4, 0.6, 0.8, 1.0])
    assert t.valid.all()
    cd = t.cd[0, 0]
    assert np.all((cd > 0.0065) & (cd < 0.0120)), cd
    assert cd.min() == pytest.approx(0.0085, abs=0.0015)
    alpha = np.degrees(t.alpha[0, 0])
    slope = np.polyfit(alpha, t.cl, 1)[0]
    assert slope == pytest.approx(0.105, abs=0.015)  # per deg
    cl_at_0 = np.polyval(np.polyfit(alpha, t.cl, 1), 0.0)
    assert cl_at_0 == pytest.approx(0.40, abs=0.10)


def test_flap_lift_is_thin_airfoil_theory_times_a_viscous_effectiveness(table):
    """At fixed angle of attack a small flap adds Cl = K_f Cl_df delta with Cl_df of thin-
    airfoil theory (thesis Eq. 2.2: 3.45 /rad at x_f/c = 0.8) and the viscous effectiveness
    K_f of a 20 % plain flap 0.75-0.9 (the thesis's Eq. 2.4 uses 0.9; Abbott & von Doenhoff
    Fig. 94 gives about 0.8 at 5 deg)."""
    af = asb.Airfoil("naca4415")
    r0 = nf.get_aero_from_airfoil(af, alpha=2.0, Re=3e5)
    fl = af.add_control_surface(deflection=5.0, hinge_point_x=0.8)
    scale = fl.normalize(return_dict=True)["scale_factor"]
    r5 = nf.get_aero_from_airfoil(fl, alpha=2.0, Re=3e5)
    dcl = float(r5["CL"][0]) / scale - float(r0["CL"][0])
    K_f = dcl / (ta.cl_delta(ta.hinge_angle(0.8)) * math.radians(5.0))
    assert 0.65 < K_f < 0.95


# --- the table, its mask, its spline ---------------------------------------------------

def test_the_table_round_trips_through_its_toml_text(table, tmp_path):
    p = tmp_path / "t.toml"
    p.write_text(format_section_polar(table, "a test table"))
    back = load_section_polar(p)
    for k in ("cl", "flap", "reynolds", "cd", "confidence", "reached", "valid",
              "bucket_cl", "bucket_cd", "bucket_curvature"):
        assert np.array_equal(getattr(back, k), getattr(table, k)), k
    assert np.allclose(back.alpha, table.alpha, rtol=0, atol=1e-15)


def test_flap_angles_are_written_as_their_shortest_decimal():
    from trimopt.io.section_polar_file import _flap_degrees

    # degrees(radians(15.0)) is 14.999999999999998; 15.0 reads back to the same radians
    r = np.radians([-10.0, 0.0, 15.0, 17.5])
    assert _flap_degrees(r) == [-10.0, 0.0, 15.0, 17.5]
    # an angle with no short decimal keeps its full digits, so the round trip stays exact
    odd = np.array([0.1234567890123457])
    assert np.radians(_flap_degrees(odd)[0]) == odd[0]


def test_the_spline_reproduces_every_tabulated_increment(table):
    s = table.spline
    inc = table.increment
    err = max(abs(s(table.cl[k], table.flap[i], table.reynolds[j]) - inc[i, j, k])
              for i in range(len(FLAPS)) for j in range(len(RES)) for k in range(len(CL)))
    # the truncated-power basis's round-off (test_interpolation): 1e-12 on Cd ~ 1e-2
    assert err < 1e-12


def test_zero_flap_gives_exactly_zero_increment(table):
    s = table.spline
    v = ca.SX.sym("v", 3)
    f = ca.Function("f", [v], [s(v[0], v[1], v[2])])
    for cl, re in [(0.0, 2e5), (0.73, 3.3e5), (1.5, 4.5e5), (2.0, 1e6), (-0.3, 1e5)]:
        assert s(cl, 0.0, re) == 0.0
        assert float(f([cl, 0.0, re])) == 0.0


def test_the_increment_changes_with_reynolds_number_at_fixed_flap(table):
    s = table.spline
    i5 = FLAPS.index(5.0)
    for cl in (0.5, 0.9, 1.1):
        k = CL.index(cl)
        tab = table.increment[i5, :, k]
        assert np.ptp(tab) > 2e-5  # the tabulated increments differ between the Re
        vals = [s(cl, math.radians(5.0), re) for re in (2e5, 2.5e5, 3.5e5, 4.5e5)]
        assert np.ptp(vals) > 1e-5
    # smooth between the Reynolds numbers: the spline stays within the tabulated spread
    # plus a quarter of it
    k = CL.index(0.9)
    tab = table.increment[i5, :, k]
    mid = s(0.9, math.radians(5.0), 3.7e5)
    assert tab.min() - 0.25 * np.ptp(tab) <= mid <= tab.max() + 0.25 * np.ptp(tab)


def test_the_mask_is_reached_and_confident_and_low_confidence_is_flagged(table):
    V = table.valid
    assert np.array_equal(V, table.reached & (table.confidence >= 0.9))
    # a masked grid point with a flap: flagged, with the reason
    i, j, k = np.argwhere(~V & (table.flap[:, None, None] != 0))[0]
    notes = point_notes(table, float(table.cl[k]), float(table.flap[i]),
                        float(table.reynolds[j]))
    assert len(notes) == 1 and "low confidence" in notes[0]
    # the middle of a cell whose eight corners are trusted: no note
    cells = [(i, j, k) for i in range(V.shape[0] - 1) for j in range(V.shape[1] - 1)
             for k in range(V.shape[2] - 1) if V[i:i + 2, j:j + 2, k:k + 2].all()]
    assert cells
    i, j, k = cells[len(cells) // 2]
    mid = [0.5 * (a[n] + a[n + 1]) for a, n in ((table.cl, k), (table.flap, i),
                                                (table.reynolds, j))]
    assert point_notes(table, *mid) == []
    # outside the grid: flagged; at zero flap the increment is 0 and nothing is flagged
    assert any("Reynolds number" in n for n in point_notes(table, mid[0], mid[1], 1e6))
    assert any("section Cl" in n for n in point_notes(table, 1.8, mid[1], mid[2]))
    assert point_notes(table, 0.6, 0.0, 1e7) == []


def test_the_reader_refuses_bad_tables(table, tmp_path):
    doc = tomllib.loads(format_section_polar(table))["section_polar"]
    cases = {
        "flap_deg": ([-5.0, 2.0, 5.0, 10.0], "must contain 0"),
        "cl": (CL[::-1], "strictly increasing"),
        "valid": (np.logical_not(table.valid).tolist(), "the mask must be"),
        "cd": ([[[0.01] * 3] * 3] * 4, "nested list"),
        "reynolds": ([-1.0, 3e5, 4.5e5], "positive"),
    }
    for key, (value, msg) in cases.items():
        bad = dict(doc, **{key: value})
        with pytest.raises(ModelFileError, match=msg):
            read_section_polar(bad, "bad.toml")
    with pytest.raises(ModelFileError, match="unknown key"):
        read_section_polar(dict(doc, cd_typo=1.0), "bad.toml")


# --- the command line --------------------------------------------------------------------

def test_polar_bad_input_exits_2_with_one_line(tmp_path, capsys):
    out = tmp_path / "p.toml"
    for argv, msg in [
        (["--airfoil", "nosuch"], "--airfoil"),
        (["--airfoil", "naca4415", "--reynolds", "-3e5"], "--reynolds"),
        (["--airfoil", "naca4415", "--hinge-x-c", "1.2"], "--hinge-x-c"),
        (["--airfoil", "naca4415", "--flap-deg", "-40:0:5"], "--flap-deg"),
        (["--airfoil", "naca4415", "--cl", "0:0.2:0.1"], "--cl"),
        (["--airfoil", str(tmp_path / "none.dat")], "no such coordinate file"),
    ]:
        assert main(["polar", *argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and msg in err and "Traceback" not in err
        assert not out.exists()
    assert main(["polar", "--airfoil", "naca4415", "--out", str(tmp_path / "p.csv")]) == 2
    assert "unsupported format" in capsys.readouterr().err


def test_polar_reads_a_dat_file(tmp_path, capsys):
    af = asb.Airfoil("naca4415")
    dat = tmp_path / "mine.dat"
    dat.write_text("mine\n" + "\n".join(f"{x:.6f} {y:.6f}" for x, y in af.coordinates))
    out = tmp_path / "p.toml"
    assert main(["polar", "--airfoil", str(dat), "--reynolds", "3e5", "--flap-deg", "0,5",
                 "--cl", "0.3:0.9:0.2", "--out", str(out)]) == 0
    t = load_section_polar(out)
    ref = analyse_section("naca4415", hinge_x_c=0.8, reynolds=[3e5], flap_deg=[0, 5],
                          cl=[0.3, 0.5, 0.7, 0.9])
    # the same section from its coordinates: the same polar to NeuralFoil's fit of the
    # shape (both go through the same 8-weight Kulfan fit)
    assert np.allclose(t.cd, ref.cd, rtol=2e-3)


# --- the table in a model file -----------------------------------------------------------

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def _model_with(tmp_path, table_file, bounds=(-10.0, 20.0), name="with-section"):
    """aerosonde-adaptive with its flap increment from ``table_file`` (included by path)."""
    text = (ROOT / "models" / "aerosonde-adaptive.toml").read_text()
    text = text.replace('name = "aerosonde-adaptive"', f'name = "{name}"', 1)
    text = text.replace('flap_profile = "parabola"', 'flap_profile = "section_polar"', 1)
    old = 'flap_deg = { value = [-20.0, 20.0], unit = "deg", source = "trimopt default" }'
    assert old in text
    text = text.replace(old, f'flap_deg = {{ value = [{bounds[0]}, {bounds[1]}], unit = "deg" }}')
    text += f'\n[section_polar]\nfile = "{table_file.name}"\n'
    p = table_file.parent / f"{name}.toml"
    p.write_text(text)
    return p


def _bucket(model, CL):
    """The zero-flap profile bucket K2D (CL - CL_b)^2 of the split polar."""
    from trimopt.physics.drag import e_span_of, profile_split

    a = model.data.sections["aero"]
    sp = profile_split(CLmind=a["CLmind"], osw=a["osw"], AR=model.data.AR,
                       e_span=e_span_of(model.data))
    return sp["K2D"] * (CL - sp["CL_bucket0"]) ** 2


def _increment_at(model, res):
    from trimopt.physics.section_polar import wing_increment

    T, _, rho, _ = isa(res.conditions["altitude"])
    return wing_increment(model.data, res.outputs["CL"], res.inputs["flap"],
                          res.states["V"], rho, T)


def test_acceptance_table_in_a_model_trims_and_its_increment_follows_the_flight(tmp_path):
    from trimopt import load_model, trim

    out = tmp_path / "p.toml"
    assert main(["polar", "--airfoil", "naca4415", "--hinge-x-c", "0.8", "--reynolds", "3e5",
                 "--flap-deg", "-10:20:5", "--out", str(out)]) == 0
    m = load_model(_model_with(tmp_path, out))
    ref = load_model("aerosonde-adaptive")
    # zero flap is Eq. 2.7 exactly: the same drag as the parabola model, 13.22 N
    r0, p0 = trim(m, 30.0, 200.0, mass=11.0), trim(ref, 30.0, 200.0, mass=11.0)
    assert r0.outputs["drag"] == p0.outputs["drag"]
    assert r0.outputs["drag"] == pytest.approx(13.22, abs=0.01)
    # a fixed flap: every trim converges, the profile part carries the increment, and the
    # increment changes with speed and altitude
    flap = math.radians(5.0)
    incs = []
    for V, h in ((22.0, 200.0), (30.0, 200.0), (30.0, 2500.0)):
        r = trim(m, V, h, mass=11.0, flap=flap)
        assert r.status == "converged"
        inc = _increment_at(m, r)
        assert r.outputs["CD_profile"] - _bucket(m, r.outputs["CL"]) == pytest.approx(
            inc, abs=1e-14)
        incs.append(inc)
    assert min(abs(a - b) for a, b in zip(incs, incs[1:])) > 1e-5, incs


def test_the_increment_follows_the_reynolds_number_at_equal_lift(table, tmp_path):
    from trimopt import load_model, trim

    p = tmp_path / "t.toml"
    p.write_text(format_section_polar(table))
    m = load_model(_model_with(tmp_path, p, bounds=(-5.0, 10.0)))
    flap = math.radians(5.0)
    # equal dynamic pressure at two altitudes: the same CL, another Reynolds number
    _, _, rho1, _ = isa(200.0)
    _, _, rho2, _ = isa(3000.0)
    r1 = trim(m, 25.0, 200.0, mass=11.0, flap=flap)
    r2 = trim(m, 25.0 * math.sqrt(rho1 / rho2), 3000.0, mass=11.0, flap=flap)
    assert r1.status == r2.status == "converged"
    assert r2.outputs["CL"] == pytest.approx(r1.outputs["CL"], abs=2e-3)
    i1, i2 = _increment_at(m, r1), _increment_at(m, r2)
    assert abs(i1 - i2) > 1e-5
    for r, i in ((r1, i1), (r2, i2)):  # the profile part carries exactly that increment
        assert r.outputs["CD_profile"] - _bucket(m, r.outputs["CL"]) == pytest.approx(
            i, abs=1e-14)


def test_low_confidence_trims_are_flagged_in_the_result(table, tmp_path):
    from trimopt import load_model, trim

    p = tmp_path / "t.toml"
    p.write_text(format_section_polar(table))
    m = load_model(_model_with(tmp_path, p, bounds=(-5.0, 10.0)))
    # a large flap at low CL: NeuralFoil's confidence is low there (lower-surface flow)
    r = trim(m, 40.0, 200.0, mass=11.0, flap=math.radians(10.0))
    assert r.status == "converged"
    assert r.notes and "low confidence" in " ".join(r.notes)
    assert r.to_dict()["notes"] == r.notes
    assert trim(m, 40.0, 200.0, mass=11.0, flap=0.0).notes == []


def test_a_model_refuses_a_table_that_does_not_fit_it(table, tmp_path):
    from trimopt import load_model

    p = tmp_path / "t.toml"
    p.write_text(format_section_polar(table))
    with pytest.raises(ModelFileError, match="extends beyond the section polar's flap range"):
        load_model(_model_with(tmp_path, p, bounds=(-20.0, 20.0)))
    other = analyse_section("naca4415", hinge_x_c=0.75, reynolds=[3e5], flap_deg=[0, 5],
                            cl=CL)
    q = tmp_path / "h.toml"
    q.write_text(format_section_polar(other))
    with pytest.raises(ModelFileError, match="hinge_x_c"):
        load_model(_model_with(tmp_path, q, bounds=(0.0, 5.0), name="hinge"))
    with pytest.raises(ModelFileError, match="no such file"):
        load_model(_model_with(tmp_path, tmp_path / "absent.toml", name="model-absent"))


def test_the_shipped_section_model_keeps_eq_2_7_at_zero_flap():
    from trimopt import load_model, trim

    m, ref = load_model("aerosonde-adaptive-section"), load_model("aerosonde-adaptive")
    assert m.data.options["flap_profile"] == "section_polar"
    assert m.data.sections["section_polar"]["table"].airfoil == "sd7062"
    for V in (18.0, 25.0, 40.0):
        assert (trim(m, V, 200.0, mass=11.0).outputs["CD"]
                == trim(ref, V, 200.0, mass=11.0).outputs["CD"])
    r = trim(m, 20.0, 200.0, mass=11.0, flap=None, objective="drag")
    assert r.ok and r.outputs["drag"] < trim(m, 20.0, 200.0, mass=11.0).outputs["drag"]


def test_the_increment_figure_draws_both_models(tmp_path):
    from trimopt import load_model
    from trimopt.plots.section_polar import plot_flap_increment

    out = plot_flap_increment(load_model("aerosonde-adaptive-section"),
                              load_model("aerosonde-adaptive"), tmp_path / "inc.png",
                              flaps_deg=(5.0,), cl=np.linspace(0.3, 1.0, 8))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_simulation_through_a_masked_cell_says_so():
    from trimopt import load_model
    from trimopt.closed_loop.simulation import simulate

    m = load_model("aerosonde-adaptive-section")
    r = simulate(m, speed=20.0, altitude=200.0, mass=11.0, duration=20.0, flap_law="eq41")
    assert r.status == "converged"
    (line,) = [n for n in r.notes if "section-polar" in n]
    assert "samples use a flagged section-polar increment" in line
    # zero flap throughout: nothing to flag
    r0 = simulate(m, speed=20.0, altitude=200.0, mass=11.0, duration=5.0, flap_law="off")
    assert not [n for n in r0.notes if "section-polar" in n]


def test_a_trim_table_notes_its_flagged_points():
    from trimopt import load_model, trim_table
    from trimopt.physics.section_polar import model_point_notes

    m = load_model("aerosonde-adaptive-section")
    t = trim_table(m, speed=np.array([20.0, 30.0, 40.0]), altitude=200.0,
                   flap=np.radians([0.0, 10.0]), mass=11.0)
    assert t.converged.all()
    c = t.columns
    flagged = sum(bool(model_point_notes(m.data, c["CL"][i], c["flap"][i], c["speed"][i],
                                         200.0)) for i in range(t.n))
    assert flagged >= 1  # +10 deg at the low CL of 30-40 m/s: the masked corner
    (line,) = t.notes
    assert line.startswith(f"{flagged} of 6 trimmed points use a flagged section-polar")
    assert t.to_dict()["notes"] == t.notes and line in str(t)
    assert trim_table(load_model("aerosonde-adaptive"), speed=np.array([30.0, 40.0]),
                      altitude=200.0, flap=np.radians([0.0, 10.0]), mass=11.0).notes == []
