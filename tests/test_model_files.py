"""Model-file validation: each kind of bad input is rejected with a message that names the
file, the key, the value and what is allowed."""

import re
from pathlib import Path

import pytest

from trimopt import ModelFileError, load_model
from trimopt.io.schema import embedded_path

SRC = embedded_path("models", "aerosonde").read_text()


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


CASES = [
    ("unknown key", lambda s: s.replace("CLq = {", "CLqq = { value = 1.0 }\nCLq = {"),
     [r"unknown key aero\.CLqq", "allowed keys"]),
    ("wrong unit", lambda s: s.replace('S = { value = 0.55, unit = "m^2"',
                                       'S = { value = 0.55, unit = "ft^2"'),
     [r"geometry\.S", "'ft\\^2'", "must be 'm\\^2'"]),
    ("missing key",
     lambda s: s.replace('CLa = { value = 5.6106, unit = "1/rad", source = "S1" }\n', ""),
     [r"missing key aero\.CLa"]),
    ("not a number", lambda s: s.replace("value = 5.6106", 'value = "five"'),
     [r"aero\.CLa", "finite number"]),
    ("bad option", lambda s: s.replace('drag = "aerosim"', 'drag = "xfoil"'),
     [r"options\.drag", "'xfoil'", "aerosim", "flap_polar"]),
    ("negative area", lambda s: s.replace("value = 0.55,", "value = -0.55,"),
     [r"geometry\.S", "-0.55", "> 0"]),
    ("default mass outside",
     lambda s: s.replace("value = 11.0, unit = \"kg\"", "value = 15.0, unit = \"kg\""),
     [r"mass_default = 15", r"\[8.5, 13.5\]"]),
    ("bounds reversed", lambda s: s.replace("[-25.0, 25.0]", "[25.0, -25.0]"),
     [r"bounds\.elevator_deg", "lower < upper"]),
    ("no unit given",
     lambda s: s.replace('c = { value = 0.189941, unit = "m", source = "S1 MAC" }',
                         "c = 0.189941"),
     [r"geometry\.c", "gives no unit"]),
    ("table shape", lambda s: s.replace("[31, 32, 46, 53, 55, 57, 65, 73, 82],\n", ""),
     [r"engine\.fuel_flow is 8x9", "9x9"]),
    ("bad toml", lambda s: s + "\n[[[", [r"not valid TOML"]),
    ("vector length",
     lambda s: s.replace("r_ac = { value = [0.1425, 0.0, 0.0]", "r_ac = { value = [0.1425, 0.0]"),
     [r"geometry\.r_ac", "3 components"]),
]


@pytest.mark.parametrize("name,edit,patterns", CASES, ids=[c[0] for c in CASES])
def test_bad_model_file_is_rejected_with_a_clear_message(tmp_path, name, edit, patterns):
    bad = edit(SRC)
    assert bad != SRC, "the edit must change the file"
    path = write(tmp_path, bad)
    with pytest.raises(ModelFileError) as exc:
        load_model(path)
    msg = str(exc.value)
    assert str(path) in msg or "not valid TOML" in msg
    for pat in patterns:
        assert re.search(pat, msg), f"{pat!r} not in {msg!r}"


def test_unknown_model_name_lists_the_embedded_ones():
    with pytest.raises(ModelFileError, match="aerosonde-adaptive"):
        load_model("no-such-aircraft")


def test_missing_section_for_selected_option(tmp_path):
    text = SRC.replace('flap_aero = "aerosim"', 'flap_aero = "thin_airfoil"')
    with pytest.raises(ModelFileError, match=r"missing section \[thin_airfoil_flap\]"):
        load_model(write(tmp_path, text))


def test_embedded_models_load_and_have_the_documented_variables(aerosonde, aerosonde_engine):
    assert aerosonde.states == ("V", "alpha", "q", "theta", "h", "x")
    assert aerosonde.inputs == ("elevator", "flap", "thrust")
    assert aerosonde_engine.states[-2:] == ("omega", "m_fuel")
    assert aerosonde_engine.inputs[-1] == "throttle"
    lo, hi = aerosonde.bounds["elevator"]
    assert (lo, hi) == pytest.approx((-0.4363323129985824, 0.4363323129985824))
