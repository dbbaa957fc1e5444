"""Mission OCP on an imported JSBSim aircraft (c172x): the quasi-steady optimum it must
reproduce, and the mass and fuel it starts from."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from scipy.integrate import simpson  # noqa: E402
from scipy.optimize import minimize_scalar  # noqa: E402

from trimopt import load_model, trim  # noqa: E402
from trimopt.optimal.mission import Mission, MissionOCP, solve_mission  # noqa: E402

SFC, H, RESERVE = 7.6e-6, 1500.0, 5.0  # kg/(N s): ~30 kg/h at 1.1 kN of cruise thrust


@pytest.fixture(scope="module")
def c172x():
    return load_model("jsbsim:c172x", table_smoothing=0.1)


def _mission(**kw):
    return Mission(model="jsbsim:c172x", fuel_model="sfc_thrust", sfc=SFC, flap="zero",
                   altitude=H, reserve=RESERVE, elevator_sign="positive", **kw)


def test_starts_from_the_file_mass_and_its_tank_contents(c172x):
    ocp = MissionOCP(_mission(objective="max_range"), c172x)
    # JSBSim's default mass holds the tanks' default contents (2 x 130 lb of the c172x)
    assert ocp.mass0 == pytest.approx(c172x.nominal["mass"], rel=1e-12)
    assert ocp.fuel0 == pytest.approx(c172x.data.fuel_contents, rel=1e-12)
    assert ocp.fuel0 == pytest.approx(2 * 130 * 0.45359237, rel=1e-9)


def test_max_range_is_the_integral_of_the_best_steady_speed(c172x):
    # constant altitude, zero flap, fuel flow c T: the quasi-steady optimum flies at every
    # mass the trim that maximises V/(c T), so R = int max_V V/(c T(V, m)) dm. Reference:
    # trims of the same model maximised by a scalar search at 5 masses, Simpson's rule
    # (9 masses agree to 2e-8 relative)
    m0 = c172x.nominal["mass"]
    m1 = m0 - (c172x.data.fuel_contents - RESERVE)

    def cost(V, mass):
        t = trim(c172x, V, H, mass=mass, flap=0.0, raise_on_failure=False)
        return -V / (SFC * t.inputs["thrust"]) if t.ok else 1e3

    masses = np.linspace(m1, m0, 5)
    best = [minimize_scalar(cost, bounds=(35.0, 75.0), args=(mm,), method="bounded",
                            options={"xatol": 1e-6}).fun for mm in masses]
    ref = simpson(-np.array(best), x=masses)
    r = solve_mission(_mission(objective="max_range"), c172x)
    assert r.status == "converged", r.message
    assert r.range_m == pytest.approx(ref, rel=1e-6)
