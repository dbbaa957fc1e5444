"""Print the differences between trimopt and JSBSim at the validation cases of
tests/test_jsbsim_import.py (the numbers of docs/jsbsim.md). Run from the project root:
``.venv/bin/python tests/jsbsim_measure.py``."""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))

from jsbsim_reference import jsbsim_jacobian, jsbsim_trim  # noqa: E402
from test_jsbsim_import import CASES, _model_and_ref  # noqa: E402

from trimopt import linearize, trim  # noqa: E402
from trimopt.linear.modal import modal_analysis  # noqa: E402

DEG = math.pi / 180
STATES = ["V", "alpha", "q", "theta"]
worst = [0.0, 0.0, 0.0, 0.0]
for name, V, h, fd, gear in CASES:
    m, r = _model_and_ref(name, gear)
    res = trim(m, V, h, flap=fd * DEG)
    a, de, T, resid = jsbsim_trim(r, V, h, flap=fd * DEG)
    da = abs(res.states["alpha"] - a) / DEG
    dde = abs(res.inputs["elevator"] - de)
    dT = abs(res.inputs["thrust"] - T) / T
    ours = modal_analysis(linearize(m, res, states=STATES))
    A = jsbsim_jacobian(r, res.x[:5], res.u)[:4, :4]
    theirs = modal_analysis(A, STATES, V0=V)
    dmode = max(max(abs(ours[k].wn / theirs[k].wn - 1), abs(ours[k].zeta / theirs[k].zeta - 1))
                for k in ("short_period", "phugoid"))
    print(f"{name:6s} V={V:5.0f} h={h:6.0f} flap={fd:4.0f} gear={gear:.0f}: "
          f"dalpha={da:.1e} deg, delev={dde:.1e} rad, dT/T={dT:.1e}, JSBSim resid "
          f"{resid:.0e}; modes (wn, zeta) {dmode:.1e}")
    worst = [max(w, v) for w, v in zip(worst, (da, dde, dT, dmode))]
print("worst: alpha %.1e deg, elevator %.1e rad, thrust %.1e rel, modes %.1e rel" % tuple(worst))
