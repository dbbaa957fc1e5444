"""Every aircraft of the jsbsim package: the fixed-wing airplanes import and trim at a cruise
point of their own envelope (gliders in a steady glide); the others are refused with the
first unsupported feature named; docs/jsbsim.md's table says the same."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

pytest.importorskip("jsbsim")
pytest.importorskip("defusedxml")

import sys  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from jsbsim_reference import JSBSimReference  # noqa: E402

from trimopt import trim  # noqa: E402
from trimopt.io.jsbsim import load_jsbsim, survey_jsbsim  # noqa: E402
from trimopt.physics.us1976 import us1976_english  # noqa: E402

DOC = Path(__file__).parent.parent / "docs" / "jsbsim.md"
#: not fixed-wing airplanes with pitch control: they must be refused
NOT_AIRPLANES = {"ball", "ballx", "mk82", "weather-balloon", "Submarine_Scout", "ZLT-NT",
                 "F450", "blank", "ah1s", "paraglider", "J246"}


def cruise_speed(m, CL, h=1000.0):
    """Speed (m/s) of lift coefficient ``CL`` at ``h`` with the aircraft's weight and wing."""
    rho = us1976_english(h / 0.3048)[2] * 515.3788183931961
    S = m.data.sections["geometry"]["S"]
    return math.sqrt(2 * m.nominal["mass"] * 9.80665 / (rho * S * CL))


SURVEY = survey_jsbsim()


def test_survey_covers_the_package_and_refusals_name_a_feature():
    assert len(SURVEY) > 50
    for name, ok, note in SURVEY:
        if not ok:
            assert name in note or ".xml" in note, note
            assert any(w in note for w in ("not supported", "no ", "missing", "cannot",
                                           "root element")), note
    importing = {n for n, ok, _ in SURVEY if ok}
    assert not (importing & NOT_AIRPLANES)
    assert {"737", "c172x", "c182", "c310", "pa28", "T37", "f15", "global5000", "MD11",
            "B747", "A320"} <= importing


@pytest.mark.parametrize("name", [n for n, ok, _ in SURVEY if ok])
def test_every_importing_airplane_trims_at_cruise(name):
    """Cruise at 1000 m and CL 0.4 (0.3 for the few whose elevator cannot hold 0.4 within
    its limits, e.g. the x24b lifting body; 0.6 for the SGS sailplane, whose lift table
    starts at CL 0.43)."""
    m = load_jsbsim(name)
    h = 1000.0
    for CL in (0.4, 0.3, 0.6):
        V = cruise_speed(m, CL, h)
        if m.constants["n_engines"] == 0:  # glider: steady glide, gamma solved for
            r = trim(m, V, h, gamma=None, fix={"thrust": 0.0}, raise_on_failure=False)
        else:
            r = trim(m, V, h, raise_on_failure=False)
        if r.ok:
            break
    assert r.ok and r.residual < 1e-9, r.message
    if m.constants["n_engines"] == 0:
        assert r.conditions["gamma"] < 0
    else:
        assert r.inputs["thrust"] > 0 and r.conditions["gamma"] == 0
    lo, hi = m.bounds["elevator"]
    assert lo <= r.inputs["elevator"] <= hi
    # JSBSim itself, fed the same state and surface positions, is in equilibrium there
    maps = m.data.surface_maps
    en = fn = None
    if "fcs/elevator-pos-norm" in maps:
        f = maps["fcs/elevator-pos-norm"]
        en = lambda de: float(f([de, 0.0, 0.0]))  # noqa: E731
    if "fcs/flap-pos-norm" in maps:
        fn = float(maps["fcs/flap-pos-norm"]([0.0, math.radians(1.0), 0.0]))
    ref = JSBSimReference(name, gear=m.nominal["gear"], flap_norm_per_deg=fn,
                          elevator_norm=en, elevator_rad=m.units["elevator"] == "rad")
    try:
        acc = ref.accelerations(r.x[:5], r.u)
    finally:
        ref.close()
    assert max(abs(acc)) < 1e-6, acc


def test_docs_table_matches_the_survey():
    text = DOC.read_text()
    rows = dict(re.findall(r"^\| `([^`]+)` \| (imports|refused) \|", text, re.M))
    for name, ok, _ in SURVEY:
        assert name in rows, f"docs/jsbsim.md has no row for {name}"
        assert rows[name] == ("imports" if ok else "refused"), name


def test_unwritten_elevator_forms_are_jsbsim_zeros():
    # JSBSim sets only the elevator forms the FCS writes (the other stays 0): T38 writes
    # only the norm, so its input is the norm; SGS never writes the norm, so it is 0
    t38 = load_jsbsim("T38")
    assert t38.units["elevator"] == "-" and t38.bounds["elevator"] == (-1.0, 0.583)
    assert any("only as fcs/elevator-pos-norm" in n for n in t38.data.notes)
    sgs = load_jsbsim("SGS")
    assert sgs.units["elevator"] == "rad"
    assert any("fcs/elevator-pos-norm = 0" in n for n in sgs.data.notes)
    assert float(sgs.data.surface_maps["fcs/elevator-pos-norm"]([0.2, 0.0, 0.0])) == 0.0
