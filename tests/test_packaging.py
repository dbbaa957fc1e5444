"""The installed package must contain every sub-package and the embedded files."""

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_subpackage_is_listed_in_pyproject():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(cfg["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts)
             for p in (ROOT / "trimopt").rglob("__init__.py")}
    assert found <= listed, f"not listed in pyproject.toml: {sorted(found - listed)}"
    assert {"trimopt.models", "trimopt.problems"} <= listed


def test_embedded_models_and_problems_are_package_data():
    from trimopt.io.schema import embedded_names

    assert {"aerosonde", "aerosonde-adaptive"} <= set(embedded_names("models"))
    assert set(embedded_names("problems")) == {p.stem for p in (ROOT / "problems").glob("*.toml")}
