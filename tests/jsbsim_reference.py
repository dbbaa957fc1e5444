"""JSBSim itself as the reference for the imported models (used by tests/test_jsbsim_*.py).

A copy of the aircraft file is flown by JSBSim with what trimopt's model takes as inputs:
the flight-control system removed (the surface positions ``fcs/elevator-pos-rad``,
``fcs/flap-pos-deg`` / ``-norm`` and ``gear/gear-pos-norm`` are set directly), each engine
replaced by an external force of thrust/n along its thruster's axis at its location, the
point masses moved onto the centre line (same weight, x and z: same mass, CG x/z and Iyy,
no products of inertia), on the flat, non-rotating, constant-g planet of
``tests/data/jsbsim_flat_planet.xml`` with the standard (GM/r^2) gravity model.

The accelerations are JSBSim's own: ``accelerations/{u,w}dot-ft_sec2`` and
``qdot-rad_sec2``. JSBSim takes alpha-dot and cl-squared from the previous frame, so each
evaluation runs frames with the integration suspended until both are consistent (a fixed
point of JSBSim's own update, converged to 1e-13).
"""

from __future__ import annotations

import math
import shutil
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

FT, LBF, DEG = 0.3048, 4.4482216152605, math.pi / 180
PLANET = Path(__file__).parent / "data" / "jsbsim_flat_planet.xml"


def _strip(src: Path, dst: Path):
    tree = ET.parse(src)
    root = tree.getroot()
    for tag in ("flight_control", "autopilot", "system", "output", "input"):
        for el in root.findall(tag):
            root.remove(el)
    mb = root.find("mass_balance")
    for k in ("ixy", "iyz"):
        for el in mb.findall(k):
            el.text = "0"
    for pm in mb.findall("pointmass"):
        y = pm.find("location/y")
        if y is not None:
            y.text = "0"
    prop = root.find("propulsion")
    ext = root.find("external_reactions")  # JSBSim reads only the first such section
    if ext is None:
        ext = ET.SubElement(root, "external_reactions")
    n = 0
    if prop is not None:
        for eng in prop.findall("engine"):
            th = eng.find("thruster")
            loc = th.find("location")
            o = th.find("orient")
            unit = (o.get("unit") if o is not None else "RAD") or "RAD"
            k = DEG if unit.upper() == "DEG" else 1.0

            def ang(name, o=o, k=k):
                e = o.find(name) if o is not None else None
                return float(e.text) * k if e is not None else 0.0

            p, yw = ang("pitch"), ang("yaw")
            f = ET.SubElement(ext, "force", name=f"thrust{n}", frame="BODY", unit="LBS")
            f.append(loc)
            d = ET.SubElement(f, "direction")
            for axis, v in zip("xyz", (math.cos(p) * math.cos(yw), math.cos(p) * math.sin(yw),
                                       -math.sin(p))):
                ET.SubElement(d, axis).text = repr(v)
            prop.remove(eng)
            n += 1
    dst.parent.mkdir(parents=True, exist_ok=True)
    tree.write(dst)
    return n


class JSBSimReference:
    """JSBSim's accelerations of one aircraft as a function of trimopt's (x, u).

    Parameters
    ----------
    aircraft : str
        Name in the jsbsim package (``c172x``, ``737``).
    gear : float
        ``gear/gear-pos-norm``.
    flap_norm_per_deg : float or None
        ``fcs/flap-pos-norm`` per degree of flap when the file uses the normalised flap
        (trimopt's convention for such files); ``None`` to set ``fcs/flap-pos-deg`` only.
    elevator_norm : callable or None
        ``fcs/elevator-pos-norm`` as a function of the elevator (rad), when the file uses it.
    elevator_rad : bool
        False when the model's elevator input is the normalised position itself (a file
        whose FCS writes no ``fcs/elevator-pos-rad``): JSBSim's radian position then stays
        0, as in the file's own FCS.
    """

    def __init__(self, aircraft: str, gear: float = 1.0, flap_norm_per_deg=None,
                 elevator_norm=None, extra_mass_kg: float = 0.0, elevator_rad=True):
        self.tmp = tempfile.mkdtemp(prefix="trimopt-jsbsim-")
        pkg = self._pkg()
        src = pkg / "aircraft" / aircraft / f"{aircraft}.xml"
        dst = Path(self.tmp) / "aircraft" / aircraft / f"{aircraft}.xml"
        self.n_engines = _strip(src, dst)
        for d in ("engine", "systems"):
            if (pkg / d).is_dir():
                shutil.copytree(pkg / d, Path(self.tmp) / d)
        if extra_mass_kg:
            # a point mass exactly at JSBSim's CG: the mass changes, CG and Iyy do not
            probe = self._load(aircraft, src)
            probe.run_ic()
            cg = [probe[f"inertia/cg-{a}-in"] for a in "xyz"]
            tree = ET.parse(dst)
            pm = ET.SubElement(tree.getroot().find("mass_balance"), "pointmass",
                               name="EXTRA")
            ET.SubElement(pm, "weight", unit="LBS").text = repr(extra_mass_kg / 0.45359237)
            loc = ET.SubElement(pm, "location", unit="IN")
            for a, v in zip("xyz", cg):
                ET.SubElement(loc, a).text = repr(v)
            tree.write(dst)
        fdm = self._load(aircraft, src)
        self.fdm = fdm
        self.gear = gear
        self.flap_norm_per_deg = flap_norm_per_deg
        self.elevator_norm = elevator_norm
        self.elevator_rad = elevator_rad
        self.frames = 0

    @staticmethod
    def _pkg() -> Path:
        import jsbsim

        return Path(jsbsim.get_default_root_dir())

    def _load(self, aircraft, src):
        import jsbsim

        fdm = jsbsim.FGFDMExec(self.tmp)
        fdm.set_debug_level(0)
        if not fdm.load_model(aircraft):
            raise RuntimeError(f"JSBSim cannot load the stripped {aircraft}")
        fdm.load_planet(str(PLANET), False)
        fdm["simulation/gravity-model"] = 0
        # FCS outputs the aerodynamics read do not exist without the FCS: create them at
        # zero (the lateral surfaces, as in trimopt; the set positions are set per call)
        root = ET.parse(src).getroot()
        self.zeroed = sorted({(e.text or "").strip().lstrip("-") for e in
                              root.find("aerodynamics").iter()
                              if e.tag in ("property", "independentVar", "p")})
        pm = fdm.get_property_manager()
        self.zeroed = [p for p in self.zeroed if p.startswith("fcs/") or not pm.hasNode(p)]
        for prop in self.zeroed:
            fdm[prop] = 0.0
        return fdm

    def close(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    @property
    def mass_kg(self) -> float:
        return self.fdm["inertia/weight-lbs"] * 0.45359237

    def accelerations(self, x, u, iterations: int = 60, tol: float = 1e-13):
        """``(dV/dt, dalpha/dt, dq/dt)`` in SI from JSBSim at ``x = (V, alpha, q, theta, h)``
        and ``u = (elevator, flap, thrust)`` (SI, rad)."""
        V, alpha, q, theta, h = (float(v) for v in x[:5])
        de, df, T = (float(v) for v in u)
        fdm = self.fdm
        Vf = V / FT
        fdm["ic/h-sl-ft"] = h / FT
        fdm["ic/theta-rad"] = theta
        fdm["ic/phi-rad"] = 0.0
        fdm["ic/psi-true-rad"] = 0.0
        fdm["ic/u-fps"] = Vf * math.cos(alpha)
        fdm["ic/v-fps"] = 0.0
        fdm["ic/w-fps"] = Vf * math.sin(alpha)
        fdm["ic/p-rad_sec"] = 0.0
        fdm["ic/q-rad_sec"] = q
        fdm["ic/r-rad_sec"] = 0.0
        self._surfaces(de, df, T)
        fdm.run_ic()
        fdm.suspend_integration()
        prev = None
        for _ in range(iterations):
            self._surfaces(de, df, T)
            fdm.run()
            self.frames += 1
            cur = np.array([fdm["accelerations/udot-ft_sec2"], fdm["accelerations/wdot-ft_sec2"],
                            fdm["accelerations/qdot-rad_sec2"], fdm["aero/alphadot-rad_sec"],
                            fdm["aero/cl-squared"]])
            if prev is not None and np.all(np.abs(cur - prev) <= tol * (1 + np.abs(cur))):
                break
            prev = cur
        fdm.resume_integration()
        ud, wd, qd = cur[:3]
        uu, ww = Vf * math.cos(alpha), Vf * math.sin(alpha)
        Vdot = (uu * ud + ww * wd) / Vf * FT
        adot = (uu * wd - ww * ud) / Vf**2
        return np.array([Vdot, adot, qd])

    def state_check(self):
        """JSBSim's own V (m/s), alpha, theta, h (m) after the last evaluation."""
        f = self.fdm
        return (f["velocities/vt-fps"] * FT, f["aero/alpha-rad"], f["attitude/theta-rad"],
                f["position/h-sl-ft"] * FT)

    def _surfaces(self, de, df, T):
        fdm = self.fdm
        fdm["fcs/elevator-pos-rad"] = de if self.elevator_rad else 0.0
        if self.elevator_norm is not None:
            fdm["fcs/elevator-pos-norm"] = self.elevator_norm(de)
        fdm["fcs/flap-pos-deg"] = df / DEG
        if self.flap_norm_per_deg is not None:
            fdm["fcs/flap-pos-norm"] = df / DEG * self.flap_norm_per_deg
        fdm["gear/gear-pos-norm"] = self.gear
        for i in range(self.n_engines):
            fdm[f"external_reactions/thrust{i}/magnitude"] = T / LBF / self.n_engines


def jsbsim_trim(ref: JSBSimReference, V: float, h: float, flap: float = 0.0,
                gamma: float = 0.0, z0=(0.05, 0.0, None), tol: float = 1e-11,
                max_iter: int = 30):
    """Trim with Newton's method on JSBSim's own accelerations (central-difference
    Jacobian), from a neutral start independent of trimopt: unknowns alpha, elevator,
    thrust; theta = alpha + gamma, q = 0. Returns ``(alpha, elevator, thrust, residual)``."""
    W = ref.mass_kg * 9.80665
    z = np.array([z0[0], z0[1], z0[2] if z0[2] is not None else 0.1 * W], float)
    scale = np.array([1.0, 1.0, W])

    def F(zz):
        a, de, T = zz
        return ref.accelerations([V, a, 0.0, a + gamma, h], [de, flap, T])

    r = F(z)
    for _ in range(max_iter):
        if np.max(np.abs(r)) < tol:
            break
        J = np.empty((3, 3))
        for j in range(3):
            dz = np.zeros(3)
            dz[j] = 1e-6 * scale[j]
            J[:, j] = (F(z + dz) - F(z - dz)) / (2 * dz[j])
        z = z - np.linalg.solve(J, r)
        r = F(z)
    return z[0], z[1], z[2], float(np.max(np.abs(r)))


def jsbsim_jacobian(ref: JSBSimReference, x, u, steps=(1e-5, 1e-6, 1e-5, 1e-6, 0.01)):
    """Central-difference Jacobian A (5 x 5) of JSBSim's (dV, dalpha, dq, dtheta, dh)/dt
    over the states (V, alpha, q, theta, h) at (x, u); alpha-dot consistent at every
    evaluation."""
    x = np.asarray(x, float)[:5]

    def f(xx):
        a = ref.accelerations(xx, u)
        V, al, q, th = xx[0], xx[1], xx[2], xx[3]
        return np.array([a[0], a[1], a[2], q, V * math.sin(th - al)])

    A = np.empty((5, 5))
    for j in range(5):
        d = np.zeros(5)
        d[j] = steps[j] * (1.0 if j != 0 else max(1.0, x[0]))
        A[:, j] = (f(x + d) - f(x - d)) / (2 * d[j])
    return A
