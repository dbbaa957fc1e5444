import numpy as np
import pytest

from trimopt.physics.atmosphere import isa

# U.S. Standard Atmosphere 1976 tables (geopotential altitude), 5 significant digits.
TABLE = [  # h [m], T [K], p [Pa], rho [kg/m^3]
    (0.0, 288.15, 101325.0, 1.2250),
    (200.0, 286.85, 98945.0, 1.2017),
    (1000.0, 281.65, 89875.0, 1.1117),
    (3000.0, 268.65, 70109.0, 0.90912),
    (11000.0, 216.65, 22632.0, 0.36392),
    (15000.0, 216.65, 12045.0, 0.19367),
]


@pytest.mark.parametrize("h,T,p,rho", TABLE, ids=[f"{r[0]:g}m" for r in TABLE])
def test_isa_against_standard_table(h, T, p, rho):
    Tc, pc, rhoc, a = (float(v) for v in isa(h))
    # the table has 5 significant digits: relative tolerance 1e-4
    assert Tc == pytest.approx(T, rel=1e-5)
    assert pc == pytest.approx(p, rel=1e-4)
    assert rhoc == pytest.approx(rho, rel=1e-4)
    assert a == pytest.approx(np.sqrt(1.4 * 287.05287 * T), rel=1e-12)


def test_isa_numpy_casadi_and_float_agree():
    import casadi as ca

    hs = np.array([0.0, 500.0, 10999.0, 12000.0])
    vec = isa(hs)[2]
    hsym = ca.SX.sym("h")
    f = ca.Function("rho", [hsym], [isa(hsym)[2]])
    for h, r in zip(hs, vec):
        assert float(f(h)) == pytest.approx(r, rel=1e-14)
        assert float(isa(float(h))[2]) == pytest.approx(r, rel=1e-14)
