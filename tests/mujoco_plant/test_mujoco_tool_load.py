"""The MuJoCo plant feels the ``[tool]``: its weight less its buoyancy, at its centre of mass,
loads the F/T site as it loads the internal plant's sensor. At rest in free water (the
vehicle held still, the arm settled under its servos) the environment's wrench on the tool
that the site reads is the tool's static wrench (:func:`uvms.kernels.tool.tool_wrench`) at
the site's orientation; without a tool it reads (about) nothing. An independent reference
too: the force is (rho V - m) g along w_z, and its moment about the wrist centre is that of
the force at com_m carried into w by MuJoCo's own site frame."""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("mujoco")

from uvms.arms.select import arm_of_scenario  # noqa: E402
from uvms.frames import R_wv, zenom_mounting  # noqa: E402
from uvms.kernels import records  # noqa: E402
from uvms.kernels.records import one  # noqa: E402
from uvms.kernels.tool import tool_wrench  # noqa: E402
from uvms.mujoco.plant import MujocoPlant  # noqa: E402
from uvms.scenarios import load_scenario  # noqa: E402
from uvms.scenarios.schema import ToolSpec  # noqa: E402
from uvms.sim.params import build_params  # noqa: E402

TOOL = ToolSpec(mass_kg=2.0, com_m=(0.01, 0.0, 0.05), volume_m3=0.0005)


def _at_rest(tool):
    """line-approach (free water at the start), no pushes, the vehicle held still, stepped
    with zero commands until the arm is at rest; the plant and the site's wrench (6, p)."""
    s = dataclasses.replace(load_scenario("line-approach"), pushes=(), tool=tool)
    mt = zenom_mounting()
    k = build_params(s, arm_of_scenario(s), mt)
    plant = MujocoPlant(s, k.p.d, mt)
    plant.reset(np.asarray(k.p.d.q0), np.asarray(k.p.d.eta0), one(k.p))
    plant.model.dof_damping[plant._dv] = 1e7
    n = plant.n
    for _ in range(1000):
        plant.step(np.zeros(n), np.zeros(3), np.asarray(k.pushes), 0.0)
    assert np.max(np.abs(plant.data.qvel)) < 1e-5
    return plant, plant.meas[2 * n + 16 : 2 * n + 22].copy()


def test_the_mujoco_sensor_at_rest_reads_the_tools_weight_less_buoyancy():
    plant, w = _at_rest(TOOL)
    dd = plant.data
    R_wp = dd.site_xmat[plant._site["ft"]].reshape(3, 3)
    expected = np.array(tool_wrench(records.record(TOOL), tuple(R_wp.ravel())))
    net = (1025.0 * 0.0005 - 2.0) * 9.81  # -14.59 N: up is +w_z
    f_w = np.array([0.0, 0.0, net])
    np.testing.assert_allclose(expected[:3], R_wp.T @ f_w, atol=1e-12)  # the reference
    np.testing.assert_allclose(expected[3:], np.cross(TOOL.com_m, R_wp.T @ f_w), atol=1e-12)
    np.testing.assert_allclose(w[:3], expected[:3], atol=1e-9)  # at rest: 3e-14 measured
    np.testing.assert_allclose(w[3:], expected[3:], atol=1e-9)


def test_the_laws_see_no_load_at_rest_on_mujoco():
    """The laws' compensation at the measured pose (the project's kinematics, not MuJoCo's
    site) leaves nothing of the tool's load (the servos give under it: the wrist tilts, and
    the compensation follows)."""
    plant, w = _at_rest(TOOL)
    s = load_scenario("line-approach")
    n = plant.n
    q, eta = plant.meas[:n], plant.meas[2 * n : 2 * n + 3]
    R_wp = R_wv(eta[2]) @ zenom_mounting().R_vb @ arm_of_scenario(s).fk_wrist(q)[:3, :3]
    seen = w - np.array(tool_wrench(records.record(TOOL), tuple(R_wp.ravel())))
    assert np.linalg.norm(seen[:3]) < 1e-6
    assert np.linalg.norm(seen[3:]) < 1e-6


def test_without_a_tool_the_mujoco_sensor_reads_no_load():
    _, w = _at_rest(ToolSpec())
    assert np.linalg.norm(w[:3]) < 1e-9
    assert np.linalg.norm(w[3:]) < 1e-9
