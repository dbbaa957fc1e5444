"""Print the differences between trimopt and JSBSim at the validation cases of
tests/test_jsbsim_import.py (the numbers of docs/jsbsim.md). Run from the project root:
``.venv/bin/python tests/jsbsim_measure.py``."""
import math
import sys

sys.path.insert(0, __import__("os").path.dirname(__file__))
import numpy as np
from test_jsbsim_import import CASES, _model_and_ref
from jsbsim_reference import jsbsim_trim, jsbsim_jacobian
from trimopt import trim, linearize
from trimopt.linear.modal import modal_analysis
DEG = math.pi/180
wa=we=wt=wm=0
for name, V, h, fd, gear in CASES:
    m, r = _model_and_ref(name, gear)
    res = trim(m, V, h, flap=fd*DEG)
    a, de, T, resid = jsbsim_trim(r, V, h, flap=fd*DEG)
    da=abs(res.states["alpha"]-a)/DEG; dde=abs(res.inputs["elevator"]-de); dT=abs(res.inputs["thrust"]-T)/T
    lin = linearize(m, res, states=["V","alpha","q","theta"]); ours = modal_analysis(lin)
    A = jsbsim_jacobian(r, res.x[:5], res.u)[:4,:4]; th = modal_analysis(A, ["V","alpha","q","theta"], V0=V)
    dm = max(abs(ours[k].wn/th[k].wn-1) for k in ("short_period","phugoid"))
    dz = max(abs(ours[k].zeta/th[k].zeta-1) for k in ("short_period","phugoid"))
    print(f"{name:6s} V={V:5.0f} h={h:6.0f} flap={fd:4.0f} gear={gear:.0f}: dalpha={da:.1e} deg, delev={dde:.1e} rad, dT/T={dT:.1e}, JSBSim resid {resid:.0e}; modes dwn {dm:.1e} dzeta {dz:.1e}  (sp wn {ours['short_period'].wn:.4f}, ph wn {ours['phugoid'].wn:.4f})")
    wa=max(wa,da); we=max(we,dde); wt=max(wt,dT); wm=max(wm,dm,dz)
print("worst", wa, we, wt, wm)
