"""The MuJoCo model (MJCF) of a scenario: the reduced vehicle, the arm from its URDF, the
compliant tip and the surface. :func:`build_model` returns the MJCF text and the numbers the
plant needs to drive it (:class:`ModelInfo`).

What is modelled, and how (every number in SI units, frames as in ``docs/architecture.md``):

- **Vehicle** (the thesis's reduced model, 3.8): a body ``vehicle`` on three joints, slide x
  and slide y along the world axes, then a hinge about z. The hinge angle is the heading phi
  of eta: the vehicle frame v is a child frame turned by -pi/2 about z, so that
  R_wv = Rz(phi - pi/2) is (D.1) (the vehicle's front is its +y axis). MuJoCo holds the
  rigid-body inertia: the vehicle body carries ``m_rb`` minus the arm's links, the arm its
  own links, so the system's rigid mass is ``m_rb`` (:func:`rigid_split`). The added mass,
  the Coriolis of the added mass and the damping of (3.12)-(3.14) are not MuJoCo's: the
  plant applies them each step through ``qfrc_applied`` from
  :func:`uvms.kernels.rov6.coriolis_times` and :func:`~uvms.kernels.rov6.damping_times`
  (:mod:`uvms.mujoco.plant`). MuJoCo's fluid model is off (``density = viscosity = 0``): it
  has no added-mass inertia, and its drag is not (3.14).
- **Weight and buoyancy**: gravity acts on every body. The arm's links are neutrally
  buoyant with their centre of buoyancy at their centre of mass (each link's weight upwards,
  at its centre of mass, through ``xfrc_applied``, so that the wrist sensor reads it as the
  environment's force and a tared sensor reads no weight); the vehicle's buoyancy, its
  weight upwards, is applied at its centre of buoyancy, the site
  ``cb`` ``CB_HEIGHT_M`` above its centre of mass (the plant, ``xfrc_applied``). In the
  planar model the restoring moment this makes goes to the planar joints' constraint (g = 0
  in the plane, 3.8).
- **Arm**: the chain ``base_link`` -> ``tip_link`` of the scenario's URDF (the package's
  Zebra-Zero, ``uvms/data/zebra_zero.urdf``, when the scenario names none), with its
  masses, inertias and joint limits (table D.1 for the Zebra-Zero), mounted by (D.2). Each
  joint is driven by a velocity servo that holds its position (MuJoCo's ``<intvelocity>``:
  the command u, limited to ``arm.qd_max_deg_s``, integrated into a reference position,
  tracked with the torque ``kp (q_ref - q) - kv q_dot``, limited to the URDF's effort). The
  plant sets kp, kv from the joint-space inertia M_jj at q0 for a critically damped
  (``SERVO_DAMPING_RATIO``) loop of bandwidth 1 / ``arm.joint_time_constant_s`` (the time
  constant the internal plant's first-order joints use, fig. 4.2): a ramp in u is then
  followed one time constant late, as by the first-order model.
- **Compliant tip** (D.3): the body ``tip`` on a slide joint along the tool axis (p_z) at
  the tool point e, stiffness ``tip_stiffness`` (800 N/m in the thesis), damped at
  ``TIP_DAMPING_RATIO`` of critical for the tip's mass ``TIP_MASS_KG``, behind a frictionless
  (``condim = 1``), stiff contact of a sphere of radius ``TIP_RADIUS_M`` with the surface: a
  plane geom, or a capsule as long as ``CYLINDER_HALF_LENGTH_M`` for the cylinder. The
  surface geom is moved by the sphere's radius into the material so that the contact starts
  when the sphere's centre (the tip point) reaches the surface. No other geom collides.
- **Wrist force/torque**: a ``force`` and a ``torque`` sensor at the site ``ft``, the wrist
  frame p (its origin and axes) fixed on the tool's body, which read the wrench the wrist
  link (the sensor's body, on the arm's side) applies to the tool's subtree (the tool and the
  tip: the load on the sensor's tool flange), in p. The plant turns it into the
  wrench the environment applies to the tool and passes it through the project's sensor
  model (6.2, :func:`uvms.kernels.sensor.sensor_step`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from uvms.arms.urdf import zebra_zero_urdf_path
from uvms.frames import Mounting
from uvms.scenarios.schema import Scenario
from uvms.spatial import rot_to_quat, rpy_to_rot

__all__ = [
    "RIGID_MASS_KG",
    "SERVO_DAMPING_RATIO",
    "TIP_MASS_KG",
    "TIP_RADIUS_M",
    "ModelInfo",
    "UrdfChain",
    "build_model",
    "read_chain",
    "rigid_split",
]

RIGID_MASS_KG = 185.0  # the ROV's rigid-body mass (table 6.1: "a 185 kg ROV")
SERVO_DAMPING_RATIO = 1.0  # the joints' velocity servos (assumed; the thesis's are ideal)
TIP_MASS_KG = 0.05  # the compliant tip's moving mass (assumed)
TIP_DAMPING_RATIO = 1.0  # of critical, sqrt(K m) * 2 (assumed)
TIP_RADIUS_M = 0.005
CB_HEIGHT_M = 0.1  # centre of buoyancy above the vehicle's centre of mass (assumed)
CYLINDER_HALF_LENGTH_M = 5.0
CONTACT_SOLREF = (0.002, 1.0)  # the contact's time constant (s) and damping ratio
CONTACT_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
GRAVITY = 9.81


@dataclass(frozen=True)
class Link:
    """One URDF link's inertia: mass (kg), centre of mass (3,) and inertia (3, 3) about it,
    both in the link's frame (kg m^2)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class Joint:
    """One URDF joint on the chain: its origin in the parent link (position (3,) m, rotation
    (3, 3)), axis (3,) in the child, type, limits (rad), effort (N m); child link name."""

    name: str
    kind: str
    pos: np.ndarray
    R: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    effort: float
    child: str


@dataclass(frozen=True)
class UrdfChain:
    """The serial chain base -> tip of a URDF file: the base link's inertia and the joints in
    order (fixed joints included), each with its child's inertia in ``links``."""

    path: str
    base: str
    tip: str
    wrist: str
    joints: tuple[Joint, ...]
    links: dict

    @property
    def moving(self) -> tuple[Joint, ...]:
        return tuple(j for j in self.joints if j.kind != "fixed")

    @property
    def mass(self) -> float:
        """The chain's mass, base link included (kg)."""
        return float(sum(self.links[n].mass for n in [self.base] + [j.child for j in self.joints]))


def _vec(el: ET.Element | None, key: str, default: str = "0 0 0") -> np.ndarray:
    text = default if el is None else el.get(key, default)
    return np.array([float(v) for v in text.split()])


def read_chain(path: str | Path, base: str, tip: str, wrist: str) -> UrdfChain:
    """The chain base -> tip of the URDF file ``path`` (ValueError naming the file or link)."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise ValueError(f"arm.urdf: cannot read {path}: {exc}") from None
    links = {}
    for el in root.findall("link"):
        inertial = el.find("inertial")
        if inertial is None:
            links[el.get("name")] = Link(0.0, np.zeros(3), np.zeros((3, 3)))
            continue
        o = inertial.find("origin")
        R = rpy_to_rot(_vec(o, "rpy"))  # URDF rpy: Rz(y) Ry(p) Rx(r), (B.1)
        i = inertial.find("inertia")
        g = {k: float(i.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        I_l = np.array([
            [g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
            [g["ixz"], g["iyz"], g["izz"]],
        ])  # fmt: skip
        mass = float(inertial.find("mass").get("value"))
        links[el.get("name")] = Link(mass, _vec(o, "xyz"), R @ I_l @ R.T)
    by_child = {}
    for el in root.findall("joint"):
        o, lim = el.find("origin"), el.find("limit")
        by_child[el.find("child").get("link")] = (el, o, lim)
    for name, key in ((base, "arm.base_link"), (tip, "arm.tip_link"), (wrist, "arm.wrist_link")):
        if name not in links:
            raise ValueError(f"{key}: no link {name!r} in {path}")
    chain = []
    link = tip
    while link != base:
        if link not in by_child:
            raise ValueError(f"arm.tip_link: {tip!r} does not descend from {base!r} in {path}")
        el, o, lim = by_child[link]
        chain.append(Joint(
            name=el.get("name"), kind=el.get("type"), pos=_vec(o, "xyz"),
            R=rpy_to_rot(_vec(o, "rpy")), axis=_vec(el.find("axis"), "xyz", "1 0 0"),
            lower=float(lim.get("lower", "-inf")) if lim is not None else -math.inf,
            upper=float(lim.get("upper", "inf")) if lim is not None else math.inf,
            effort=float(lim.get("effort", "0")) if lim is not None else 0.0, child=link,
        ))  # fmt: skip
        link = el.find("parent").get("link")
    joints = tuple(reversed(chain))
    if wrist != base and wrist not in [j.child for j in joints]:
        raise ValueError(f"arm.wrist_link: {wrist!r} is not on the chain {base} -> {tip}")
    for j in joints:
        if j.kind not in ("revolute", "continuous", "fixed"):
            raise ValueError(f"arm.urdf: joint {j.name} is {j.kind} (the plant has revolute)")
    return UrdfChain(str(path), base, tip, wrist, joints, links)


def rigid_split(m: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """(rigid, added) of the reduced model's inertia ``m`` = (m1, m2, m6) (kg, kg, kg m^2) of
    (3.12), table 6.1: the rigid mass the thesis's 185 kg (at most 90 % of the smaller of m1
    and m2, so that some added mass remains in every axis), the rigid yaw inertia m6 times the
    surge's rigid share (an assumption: the thesis gives only the sums)."""
    m = np.asarray(m, dtype=float)
    m_rb = min(RIGID_MASS_KG, 0.9 * min(m[0], m[1]))
    rigid = np.array([m_rb, m_rb, m[2] * m_rb / m[0]])
    return rigid, m - rigid


@dataclass(frozen=True)
class ModelInfo:
    """What the plant needs beside the MJCF: the chain, the arm's joint names in order, the
    rigid and added inertia of the vehicle (3,) each, the vehicle body's own mass (kg)."""

    chain: UrdfChain
    arm_joints: tuple[str, ...]
    rigid: np.ndarray
    added: np.ndarray
    vehicle_mass: float
    tip_damping: float


def _f(v) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.ravel(v))


def _quat(R: np.ndarray) -> str:
    """MuJoCo quaternion (w, x, y, z) of the rotation R (3, 3): (delta, eps) of (C.5) by
    Shepperd's method (:func:`uvms.spatial.rot_to_quat`), right also at the rotations by pi
    where the printed (C.5) loses the signs of eps (docs/errata.md item 1)."""
    return _f(rot_to_quat(R))


def _inertial(link: Link) -> str:
    mass = max(link.mass, 1e-6)
    I_l = link.inertia if link.mass > 0.0 else np.eye(3) * 1e-9
    full = (I_l[0, 0], I_l[1, 1], I_l[2, 2], I_l[0, 1], I_l[0, 2], I_l[1, 2])
    return f'<inertial pos="{_f(link.com)}" mass="{mass:.17g}" fullinertia="{_f(full)}"/>'


def _wrist_to_tip(chain: UrdfChain) -> tuple[np.ndarray, np.ndarray]:
    """(R, x): the tip link's frame in the wrist link's (the fixed joints between them)."""
    R, x = np.eye(3), np.zeros(3)
    after = chain.wrist == chain.base
    for j in chain.joints:
        if after:
            if j.kind != "fixed":
                raise ValueError("arm.wrist_link: a joint moves between the wrist and the tip")
            x, R = x + R @ j.pos, R @ j.R
        after = after or j.child == chain.wrist
    return R, x


def _surface_geom(s: Scenario, d) -> str:  # noqa: ANN001
    kind = s.surface.kind
    attrs = 'contype="0" conaffinity="1" condim="1" rgba="0.6 0.6 0.6 0.4"'
    ref = f'solref="{_f(CONTACT_SOLREF)}" solimp="{_f(CONTACT_SOLIMP)}"'
    point, n = np.array(d.surface_point), np.array(d.surface_normal)
    if kind == "plane":
        pos = point - TIP_RADIUS_M * n  # into the material by the sphere's radius
        return (f'<geom name="surface" type="plane" size="10 10 0.01" pos="{_f(pos)}" '
                f'zaxis="{_f(n)}" {attrs} {ref}/>')  # fmt: skip
    if kind == "cylinder":
        r = float(d.surface_radius) - TIP_RADIUS_M
        return (f'<geom name="surface" type="capsule" size="{r:.17g} '
                f'{CYLINDER_HALF_LENGTH_M}" pos="{_f(point)}" zaxis="{_f(n)}" {attrs} {ref}/>')
    return ""


def build_model(s: Scenario, d, mounting: Mounting) -> tuple[str, ModelInfo]:  # noqa: ANN001
    """The MJCF text of scenario ``s`` and its :class:`ModelInfo`.

    d: the run's derived numbers (``build_params(...).p.d``: dt, the surface, tip
    stiffness). Raises ValueError naming ``arm.urdf`` / ``arm.*_link`` for a chain it cannot
    build, ``rov.m`` when the arm outweighs the vehicle's rigid mass.
    """
    a = s.arm
    if a.urdf is None:
        chain = read_chain(zebra_zero_urdf_path(), "base_link", "tool_link", "wrist_link")
    else:
        if a.wrist_link is None:
            raise ValueError("arm.wrist_link: the MuJoCo plant needs the wrist link (its F/T site)")
        chain = read_chain(a.urdf, a.base_link, a.tip_link, a.wrist_link)
    rigid, added = rigid_split(s.rov.m)
    m_v = rigid[0] - chain.mass
    if m_v <= 0.0:
        raise ValueError(
            f"rov.m: the arm ({chain.mass:.3g} kg) outweighs the rigid mass {rigid[0]:.3g} kg"
        )
    K = float(d.tip_stiffness)
    c_tip = TIP_DAMPING_RATIO * 2.0 * math.sqrt(K * TIP_MASS_KG)
    qd_max = np.radians(np.resize(np.array(a.qd_max_deg_s, dtype=float), len(chain.moving)))

    body = [
        f'<body name="arm_base" pos="{_f(mounting.x_b_v)}" quat="{_quat(mounting.R_vb)}">',
        _inertial(chain.links[chain.base]),
    ]
    closes = 1
    names = []
    for j in chain.joints:
        body.append(f'<body name="{j.child}" pos="{_f(j.pos)}" quat="{_quat(j.R)}">')
        closes += 1
        if j.kind != "fixed":
            rng = f'range="{j.lower:.17g} {j.upper:.17g}"' if j.kind == "revolute" else ""
            body.append(f'<joint name="{j.name}" type="hinge" axis="{_f(j.axis)}" {rng}/>')
            names.append(j.name)
        if j.child == chain.tip:
            body.append(_inertial(chain.links[j.child]))
            body.append('<site name="rigid"/>')
            R_pt, x_pt = _wrist_to_tip(chain)  # the F/T site: frame p, on the tool's body
            body.append(f'<site name="ft" pos="{_f(-R_pt.T @ x_pt)}" quat="{_quat(R_pt.T)}"/>')
            body.append(
                f'<body name="tip"><joint name="tip" type="slide" axis="0 0 1" '
                f'stiffness="{K:.17g}" damping="{c_tip:.17g}"/>'
                f'<inertial pos="0 0 0" mass="{TIP_MASS_KG}" diaginertia="1e-7 1e-7 1e-7"/>'
                f'<geom name="tip" type="sphere" size="{TIP_RADIUS_M}" contype="1" '
                f'conaffinity="0" condim="1" mass="0" solref="{_f(CONTACT_SOLREF)}" '
                f'solimp="{_f(CONTACT_SOLIMP)}"/><site name="tip"/></body>'
            )
        else:
            body.append(_inertial(chain.links[j.child]))
    body.append("</body>" * closes)
    acts = []
    for name, j, qd in zip(names, chain.moving, qd_max, strict=True):
        force = f'forcerange="{-j.effort:.17g} {j.effort:.17g}"' if j.effort > 0 else ""
        lo, hi = (j.lower, j.upper) if j.kind == "revolute" else (-1e3, 1e3)
        acts.append(
            f'<intvelocity name="{name}" joint="{name}" kp="1" kv="1" '
            f'ctrlrange="{-qd:.17g} {qd:.17g}" actrange="{lo:.17g} {hi:.17g}" {force}/>'
        )
    xml = f"""<mujoco model="uvms {s.name}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{float(d.dt):.17g}" integrator="implicitfast" gravity="0 0 {-GRAVITY}"
          density="0" viscosity="0"/>
  <worldbody>
    {_surface_geom(s, d)}
    <body name="vehicle">
      <joint name="veh_x" type="slide" axis="1 0 0"/>
      <joint name="veh_y" type="slide" axis="0 1 0"/>
      <joint name="veh_yaw" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{m_v:.17g}" diaginertia="{_f((rigid[2], rigid[2], rigid[2]))}"/>
      <site name="cb" pos="0 0 {CB_HEIGHT_M}"/>
      <body name="v" quat="{_quat(np.array([[0.0, 1, 0], [-1, 0, 0], [0, 0, 1]]))}">
        {"".join(body)}
      </body>
    </body>
  </worldbody>
  <actuator>{"".join(acts)}</actuator>
  <sensor><force name="ft_force" site="ft"/><torque name="ft_torque" site="ft"/></sensor>
</mujoco>
"""
    info = ModelInfo(chain, tuple(names), rigid, added, m_v, c_tip)
    return xml, info
