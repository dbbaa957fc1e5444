"""Trim residuals are judged against the size of each equation's terms
(trimopt.steady.evidence.residual_scales): tol absolute for unit-size terms, tol relative
above. Checked against central differences and on the point that exposed it."""

from __future__ import annotations

import numpy as np
import pytest

from trimopt import load_model, trim
from trimopt.steady.evidence import residual_scales, trim_status
from trimopt.steady.problem import TrimProblem
from trimopt.steady.tables import trim_table


@pytest.fixture(scope="module")
def eng():
    return load_model("aerosonde", propulsion="engine")


def test_scales_equal_central_differences(eng):
    r = trim(eng, 31.0, 0.0, flap=np.radians(-5.0))
    pr = TrimProblem(eng, fixed=("V", "flap"))
    c = pr.conditions(0.0, 0.0, 1.0, r.conditions["mass"],
                      {"V": 31.0, "flap": np.radians(-5.0)})[:, 0]
    z = np.array([r.states[n] if n in r.states else r.inputs[n] for n in pr.unknowns])
    s = residual_scales(pr, z, c)[:, 0]
    w = np.r_[z, c]
    nz = z.size
    ref = np.zeros(len(pr.equations))
    for k in range(w.size):
        h = 1e-6 * max(abs(w[k]), 1e-3)
        wp, wm = w.copy(), w.copy()
        wp[k] += h
        wm[k] -= h
        d = (np.array(pr.residual_fn(wp[:nz], wp[nz:])).ravel()
             - np.array(pr.residual_fn(wm[:nz], wm[nz:])).ravel()) / (2 * h)
        ref += np.abs(d) * abs(w[k])
    np.testing.assert_allclose(s, ref, rtol=1e-5)
    # the engine's power balance has terms of hundreds of rad/s^2: tol must be relative
    assert s[pr.equations.index("omega_dot")] > 100
    assert s[pr.equations.index("V_dot")] < 100


def test_status_accepts_relative_residual_only_within_tol(eng):
    pr = TrimProblem(eng, fixed=("V", "flap"))
    r = trim(eng, 31.0, 0.0, flap=np.radians(-5.0))
    S = np.array([r.scales[e] for e in pr.equations])[:, None]
    vals = {**r.states, **r.inputs, "mass": r.conditions["mass"]}
    k = pr.equations.index("omega_dot")
    for factor, want in ((0.5, "converged"), (2.0, "not converged")):
        F = np.zeros((len(pr.equations), 1))
        F[k] = factor * 1e-10 * S[k]
        st, why = trim_status(pr, np.abs(F).max(axis=0), F, vals, 1e-10, scales=S)
        assert st[0] == want, why
        # without scales the absolute tolerance refuses both
        st0, _ = trim_status(pr, np.abs(F).max(axis=0), F, vals, 1e-10)
        assert st0[0] == "not converged"


def test_table_and_single_trim_agree_at_the_round_off_floor(eng):
    # 31 m/s, sea level, -5 deg flap: the omega_dot residual stalls near 1e-10 rad/s^2
    # (1e-13 of its terms) on some machines; both paths must call it converged
    t = trim_table(eng, speed=[31.0], altitude=[0.0], flap=[np.radians(-5.0)])
    r = trim(eng, 31.0, 0.0, flap=np.radians(-5.0))
    assert t.status[0] == "converged" and r.status == "converged"
    np.testing.assert_allclose(t.x[0], r.x, rtol=1e-10, atol=1e-10)
