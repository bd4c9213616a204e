"""The MuJoCo plant alone against analytic cases: the tip's spring at rest, the vehicle's
steady velocity under a constant force (3.8), (3.14), its added-mass acceleration (3.12)."""

import dataclasses
import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from scipy.integrate import solve_ivp  # noqa: E402

from uvms.arms.select import arm_of_scenario  # noqa: E402
from uvms.frames import zenom_mounting  # noqa: E402
from uvms.kernels.records import one  # noqa: E402
from uvms.mujoco.model import build_model, read_chain, rigid_split  # noqa: E402
from uvms.mujoco.plant import MujocoPlant  # noqa: E402
from uvms.scenarios import load_scenario  # noqa: E402
from uvms.sim.params import build_params  # noqa: E402


def _plant(s):
    mt = zenom_mounting()
    k = build_params(s, arm_of_scenario(s), mt)
    p_a = one(k.p)
    plant = MujocoPlant(s, k.p.d, mt)
    plant.reset(np.asarray(k.p.d.q0), np.asarray(k.p.d.eta0), p_a)
    return plant, k, p_a


def _free(name="regulation"):
    """A built-in without pushes or surface: the vehicle and arm alone."""
    s = load_scenario(name)
    return dataclasses.replace(s, pushes=())


def _wrench(plant):
    n = plant.n
    return plant.meas[2 * n + 16 : 2 * n + 22]


def _delta(plant):
    return plant.meas[2 * plant.n + 15]


def test_model_has_the_urdf_masses_and_the_thesis_rigid_mass():
    s = load_scenario("line-contact")
    k = build_params(s, arm_of_scenario(s), zenom_mounting())
    xml, info = build_model(s, k.p.d, zenom_mounting())
    m = mujoco.MjModel.from_xml_string(xml)
    chain = read_chain(info.chain.path, "base_link", "tool_link", "wrist_link")
    # the system's rigid mass: the vehicle's body plus the arm's links and the tip = 185 kg
    assert math.isclose(float(m.body_mass.sum()) - 0.05, 185.0, rel_tol=1e-12)
    assert math.isclose(chain.mass, 7.5, rel_tol=1e-12)  # the URDF's links, base included
    rigid, added = rigid_split(s.rov.m)
    np.testing.assert_allclose(rigid + added, s.rov.m)
    np.testing.assert_allclose(added[:2], [30.0, 80.0])
    # the arm's joint limits are the URDF's, table D.1
    lo = [math.radians(v) for v in (-180, -45, -220, 0, -100, -180)]
    hi = [math.radians(v) for v in (180, 135, -90, 360, 100, 180)]
    np.testing.assert_allclose(m.jnt_range[3:9, 0], lo, atol=1e-12)
    np.testing.assert_allclose(m.jnt_range[3:9, 1], hi, atol=1e-12)
    assert m.opt.density == 0.0 and m.opt.viscosity == 0.0  # MuJoCo's fluid model off


def test_tip_spring_force_is_K_delta_at_rest():
    s = load_scenario("line-contact")  # starts pressed 10 mm into the plane x = 0.6755 m
    plant, k, _ = _plant(s)
    m, dd = plant.model, plant.data
    m.dof_damping[plant._dv] = 1e7  # the vehicle held still: the arm and the tip come to rest
    n = plant.n
    for _ in range(1500):
        plant.step(np.zeros(n), np.zeros(3), np.asarray(k.pushes), 0.0)
    assert np.max(np.abs(dd.qvel)) < 1e-5
    delta = _delta(plant)
    w = _wrench(plant)
    K = s.tip_stiffness
    assert 0.008 < delta < 0.0105  # about the 10 mm the start's pose presses, less the contact's
    # the environment's force on the tool, along the tool axis p_z, is K delta (D.3)
    assert w[2] == pytest.approx(-K * delta, rel=1e-4)
    # the whole force is MuJoCo's own contact force (an independent reading of the same
    # equilibrium) carried into p: its part across the tool axis (the tool is tilted by the
    # servos' give under the load) is held by the tip's slide joint
    f = np.zeros(6)
    mujoco.mj_contactForce(m, dd, 0, f)
    frame = dd.contact[0].frame.reshape(3, 3)  # row 0: the contact normal, w
    f_w = f[0] * frame[0]
    if np.dot(f_w, k.p.d.surface_normal) < 0:  # the force on the tip, along the outward normal
        f_w = -f_w
    R_wp = dd.site_xmat[plant._site["ft"]].reshape(3, 3)
    np.testing.assert_allclose(w[:3], R_wp.T @ f_w, atol=1e-4 * K * delta)
    # its moment about the wrist centre p is that of the force at the tip's point
    r_p = R_wp.T @ (dd.site_xpos[plant._site["tip"]] - dd.site_xpos[plant._site["ft"]])
    np.testing.assert_allclose(w[3:], np.cross(r_p, w[:3]), atol=1e-4 * K * delta * 0.18)


def _analytic_u(m1, dl, dq, X, t):
    sol = solve_ivp(lambda _, u: [(X - (dl + dq * abs(u[0])) * u[0]) / m1], (0, t), [0.0],
                    rtol=1e-10, atol=1e-12)  # fmt: skip
    return sol.y[0, -1]


@pytest.mark.parametrize("axis", [0, 1])
def test_free_vehicle_reaches_the_fossen_steady_velocity(axis):
    s = _free()
    plant, k, _ = _plant(s)
    n = plant.n
    X = 50.0
    tau = np.zeros(3)
    tau[axis] = X
    for _ in range(15000):  # 15 s, about ten time constants
        plant.step(np.zeros(n), tau, np.asarray(k.pushes), 0.0)
    eta_dot = plant.data.qvel[plant._dv]
    phi = plant.data.qpos[plant._qv[2]]
    R = np.array([[math.sin(phi), math.cos(phi)], [-math.cos(phi), math.sin(phi)]])  # (D.1)
    nu = R.T @ eta_dot[:2]
    dl, dq = s.rov.d_lin[axis], s.rov.d_quad[axis]
    u_ss = (-dl + math.sqrt(dl * dl + 4 * dq * X)) / (2 * dq)  # X = (d + d_q |u|) u (3.14)
    assert nu[axis] == pytest.approx(u_ss, rel=2e-3)
    assert abs(nu[1 - axis]) < 0.01 * u_ss


@pytest.mark.parametrize("axis", [0, 1])
def test_added_mass_sets_the_acceleration(axis):
    s = _free()
    plant, k, _ = _plant(s)
    n = plant.n
    X = 100.0
    tau = np.zeros(3)
    tau[axis] = X
    T = 0.5
    for _ in range(round(T / plant.dt)):
        plant.step(np.zeros(n), tau, np.asarray(k.pushes), 0.0)
    eta_dot = plant.data.qvel[plant._dv]
    phi = plant.data.qpos[plant._qv[2]]
    R = np.array([[math.sin(phi), math.cos(phi)], [-math.cos(phi), math.sin(phi)]])
    v = (R.T @ eta_dot[:2])[axis]
    m_total = s.rov.m[axis]  # rigid + added (3.12): 215 kg in surge, 265 kg in sway
    ref = _analytic_u(m_total, s.rov.d_lin[axis], s.rov.d_quad[axis], X, T)
    assert v == pytest.approx(ref, rel=5e-3)
    # without the added mass the same force would be 16 % (surge) or 43 % (sway) quicker
    rigid_only = _analytic_u(rigid_split(s.rov.m)[0][axis], s.rov.d_lin[axis],
                             s.rov.d_quad[axis], X, T)  # fmt: skip
    assert abs(v - rigid_only) > 0.1 * ref
