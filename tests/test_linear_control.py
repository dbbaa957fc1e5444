"""A linearisation is a python-control system: python-control's own functions take it.

Each test calls a python-control function on what :func:`trimopt.linearize` returns and
checks the numbers against an independent computation from the matrices (closed forms of
linear-systems theory, or python-control on a plain ``StateSpace`` built from the same
matrices), and the result protocol of the linear-analysis results.
"""

from __future__ import annotations

import json

import control
import numpy as np
import pytest
from scipy.linalg import expm

from trimopt import analyse, linearize, linearize_table
from trimopt.linear.linearization import Linearization
from trimopt.linear.modal import track_modes
from trimopt.plots.common import pyplot
from trimopt.steady.tables import trim_table


@pytest.fixture(scope="module")
def lin(aerosonde, thesis_point):
    return linearize(aerosonde, thesis_point)


def test_is_a_statespace_with_names_and_the_point(lin, thesis_point):
    assert isinstance(lin, control.StateSpace) and isinstance(lin, Linearization)
    assert lin.state_labels == ["V", "alpha", "q", "theta"] and lin.states == tuple(
        lin.state_labels)
    assert lin.input_labels == ["elevator", "flap", "thrust"]
    assert lin.output_labels == lin.state_labels  # default outputs: the states
    assert lin.isctime() and lin.nstates == 4
    assert lin.point["V"] == pytest.approx(30.0) and lin.trimmed and lin.ok
    assert lin.units["V"] == "m/s" and lin.axes == "wind"
    np.testing.assert_array_equal(lin.x0, thesis_point.x)


def test_to_statespace_is_a_plain_copy(lin):
    ss = lin.to_statespace()
    assert type(ss) is control.StateSpace
    for M in "ABCD":
        np.testing.assert_array_equal(getattr(ss, M), getattr(lin, M))
    assert ss.state_labels == lin.state_labels and ss.input_labels == lin.input_labels


def test_step_response_final_value_and_closed_form(lin):
    """``control.step_response`` on the linearisation: at every time the response equals
    ``C A^-1 (e^{At} - I) B + D`` (exact for a step from zero), and after 600 s (the
    phugoid, the slowest mode, has decayed by e^-30) it equals the DC gain
    ``-C A^-1 B + D``. Tolerances: python-control discretises with the matrix
    exponential too, so agreement is to round-off (1e-8 relative to the largest
    response)."""
    T = np.linspace(0.0, 600.0, 3001)
    resp = control.step_response(lin, T=T)
    Y = resp.outputs  # (outputs, inputs, times)
    assert Y.shape == (4, 3, T.size)
    Ainv_B = np.linalg.solve(lin.A, lin.B)
    dc = -lin.C @ Ainv_B + lin.D
    scale = np.abs(dc).max(axis=0)
    np.testing.assert_allclose(Y[:, :, -1], dc, rtol=0, atol=1e-8 * scale.max())
    for k in (50, 400, 1500):
        yk = lin.C @ np.linalg.solve(lin.A, (expm(lin.A * T[k]) - np.eye(4)) @ lin.B) + lin.D
        np.testing.assert_allclose(Y[:, :, k], yk, rtol=0, atol=1e-8 * scale.max())


def test_lqr_solves_the_riccati_equation(lin):
    """``control.lqr(lin, Q, R)``: S solves A'S + SA - S B R^-1 B' S + Q = 0 (residual
    below 1e-9 of |Q|), K = R^-1 B' S, E = eig(A - B K) (stable), and the same gain as
    ``control.lqr`` on the plain StateSpace."""
    Q = np.diag([1.0, 10.0, 1.0, 10.0])
    R = np.diag([100.0, 100.0, 0.01])
    K, S, E = control.lqr(lin, Q, R)
    res = lin.A.T @ S + S @ lin.A - S @ lin.B @ np.linalg.solve(R, lin.B.T) @ S + Q
    assert np.abs(res).max() < 1e-9 * np.abs(Q).max()
    np.testing.assert_allclose(K, np.linalg.solve(R, lin.B.T @ S), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(np.sort_complex(E),
                               np.sort_complex(np.linalg.eigvals(lin.A - lin.B @ K)),
                               rtol=1e-9)
    assert np.all(E.real < 0)
    K2, _, _ = control.lqr(lin.to_statespace(), Q, R)
    np.testing.assert_allclose(K, K2, rtol=1e-12, atol=1e-14)


def test_feedback_poles(lin):
    """``control.feedback(lin, K)`` (negative feedback u = -K y): poles eig(A - B K C)."""
    K = np.zeros((3, 4))
    K[0, 2] = -0.05  # pitch-rate damper on the elevator (elevator down-positive)
    K[0, 3] = -0.2   # attitude hold
    cl = control.feedback(lin, K)
    want = np.linalg.eigvals(lin.A - lin.B @ K @ lin.C)
    np.testing.assert_allclose(np.sort_complex(cl.poles()), np.sort_complex(want), rtol=1e-9)
    # and it is really different from the open loop
    assert np.abs(np.sort_complex(cl.poles()) - np.sort_complex(lin.poles())).max() > 1e-3


def test_interconnect_by_signal_name(lin):
    """A pitch-rate damper ``elevator = -k q`` joined by signal names: the closed-loop A
    is ``A - k B_elevator C_q`` and the flap column of B is unchanged."""
    k = 0.05
    damper = control.ss([], [], [], [[-k]], inputs=["q"], outputs=["elevator"],
                        name="damper")
    cl = control.interconnect([lin, damper], inplist=["flap", "thrust"],
                              outlist=["V", "alpha", "q", "theta"])
    ie, iq = lin.inputs.index("elevator"), lin.outputs.index("q")
    A_cl = lin.A - k * np.outer(lin.B[:, ie], lin.C[iq])
    np.testing.assert_allclose(cl.A, A_cl, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(cl.B, lin.B[:, [1, 2]], rtol=1e-12, atol=1e-14)


def test_bode_magnitude_and_phase(lin):
    """``control.bode`` of elevator -> theta: the plotted magnitude and phase are those
    of G(jw) = C (jw I - A)^-1 B + D at every frequency."""
    plt = pyplot()  # the Agg backend
    sis = lin.select(inputs="elevator", outputs="theta")
    w = np.logspace(-2, 2, 40)
    cp = control.bode(sis, w)
    mag = cp.lines[0, 0][0].get_ydata()
    phase = cp.lines[1, 0][0].get_ydata()
    G = np.array([(sis.C @ np.linalg.solve(1j * x * np.eye(sis.nstates) - sis.A, sis.B)
                   + sis.D)[0, 0] for x in w])
    np.testing.assert_allclose(mag, np.abs(G), rtol=1e-10)
    dphi = np.mod(phase - np.degrees(np.angle(G)) + 180.0, 360.0) - 180.0
    assert np.abs(dphi).max() < 1e-8
    plt.close("all")


def test_results_protocol_of_the_linearisation(lin):
    d = lin.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["status"] == "converged" and d["ok"] is True and d["trimmed"] is True
    np.testing.assert_array_equal(np.array(d["A"]), lin.A)
    assert {"re", "im"} <= set(d["eigenvalues"][0])


def test_analyse_result_gives_the_cli_json(aerosonde, thesis_point):
    res = analyse(aerosonde, thesis_point)
    assert res.ok and res.status == "converged"
    assert isinstance(res.linearization, control.StateSpace)
    assert res.modes.names()[:2] == ["short_period", "phugoid"]
    assert res.controllability.controllable and res.observability.observable
    d = res.to_dict()
    json.dumps(d, allow_nan=False)
    for key in ("A", "B", "C", "D", "states", "inputs", "outputs", "eigenvalues", "modes",
                "stable", "handling_qualities", "controllability", "observability",
                "operating_point", "status", "ok", "message"):
        assert key in d, key
    m0 = d["modes"][0]
    assert m0["name"] == "short_period" and {"wn_rad_s", "zeta", "period_s"} <= set(m0)
    assert m0["wn_rad_s"] == pytest.approx(res.modes["short_period"].wn, rel=1e-15)
    assert d["handling_qualities"]["level"] == res.handling_qualities.level


def test_batch_and_mode_track_tables(aerosonde):
    V = np.array([22.0, 30.0, 38.0])
    tab = trim_table(aerosonde, speed=V, altitude=200.0, mass=11.0)
    batch = linearize_table(aerosonde, tab)
    cols = batch.table_columns()
    assert "A[V,alpha]" in cols and "status" in cols
    np.testing.assert_array_equal(cols["A[q,alpha]"], batch.A[:, 2, 1])
    text = batch.to_csv()
    assert len(text.splitlines()) == 4 and "speed_m_s" in text.splitlines()[0]
    ds = batch.to_xarray()
    assert "speed_m_s" in ds.coords and ds["A[q,alpha]"].shape == (3,)
    assert batch.ok and batch.to_dict()["ok"] is True
    tr = track_modes(batch.A, batch.states, V, V0=V, parameter_name="speed",
                     parameter_unit="m/s")
    df = tr.to_dataframe()
    np.testing.assert_array_equal(df["speed_m_s"], V)
    np.testing.assert_allclose(df["short_period_wn_rad_s"], tr.wn["short_period"])
    assert tr.ok
