"""The flat arrays of the compiled ticks are records declared once (``ticks.TickReference``,
``ticks.ArmTickOutput``): each field read by name holds what the kernel it comes from
returns, so no reader depends on an offset (the arm node read ``ref[18]`` before issue 22)."""

from __future__ import annotations

import math

import numpy as np

from uvms.control import ticks
from uvms.kernels import records
from uvms.kernels.arm import arm_step_full, init_arm_state
from uvms.kernels.kinematics import Kinematics, mat9, vec3
from uvms.kernels.tasks import force_reference, task_reference


def test_the_reference_by_name_is_the_task_and_force_references(setup_1s):
    p = records.one(setup_1s.params.p)
    d = p[0]["d"]
    t = 3.21  # in the line's ramp: every field moves
    ref = np.zeros(ticks.REF_SIZE)
    ticks.reference_at(p, t, ref)
    r = ticks.named(ref, ticks.REF)
    x, x_dot, R, omega = task_reference(
        p[0]["task"], vec3(d["x0"]), mat9(d["R0"]), vec3(d["circle_point"]),
        vec3(d["circle_axis"]), d["circle_angle"], t,
    )  # fmt: skip
    f_d, f_d_dot = force_reference(p[0]["task"]["force_n"], p[0]["task"]["force_ramp_s"], t)
    assert tuple(r["x_w"]) == x and tuple(r["x_dot_w"]) == x_dot and tuple(r["R_we"]) == R
    assert tuple(r["omega_w"]) == omega and (r["f_d"], r["f_d_dot"]) == (f_d, f_d_dot)
    assert f_d == 10.0 and np.linalg.norm(x_dot) > 0.0
    assert ticks.REF_SIZE == ticks.REF.itemsize // 8 == 20


def test_the_arm_ticks_output_by_name_is_arm_step_fulls(setup_1s):
    s = setup_1s
    p = records.one(s.params.p)
    q = np.ascontiguousarray(s.q0, dtype=float)
    kin = records.one(records.record(Kinematics()))
    ticks.kinematics(kin, p, q, np.ascontiguousarray(s.eta0, dtype=float))
    ref = np.zeros(ticks.REF_SIZE)
    ticks.reference_at(p, 0.5, ref)
    w = np.array([0.3, -0.2, -4.0, 0.01, 0.0, -0.02])
    a, b = records.one(init_arm_state(s.arm.n)), records.one(init_arm_state(s.arm.n))
    out, R = np.zeros(ticks.ARM_OUT_SIZE), np.zeros(9)
    ticks.arm_tick(a, p, kin, q, np.zeros(3), w, ref, np.zeros(3), False, out, R)
    r = ticks.named(ref, ticks.REF)
    z3 = (0.0, 0.0, 0.0)
    got = arm_step_full(b[0], p[0], kin[0], q, z3, z3, tuple(w.tolist()), tuple(r["x_w"]),
                        tuple(r["x_dot_w"]), tuple(r["R_we"]), tuple(r["omega_w"]), r["f_d"],
                        r["f_d_dot"], z3, False)  # fmt: skip
    e_x_r, e_f_z, ori, dls, limited, cond, scale, R_wr = got
    o = ticks.named(out, ticks.ARM_OUT)
    assert tuple(o["e_x_r"]) == e_x_r and o["e_f_z"] == e_f_z and o["ori_err"] == ori
    assert (o["dls"], o["limited"]) == (float(dls), float(limited))
    assert o["cond"] == cond and o["speed_scale"] == scale and tuple(R) == R_wr
    assert np.array_equal(a[0]["u"], b[0]["u"]) and math.isfinite(cond)
    assert abs(e_f_z) > 1.0  # 10 N wanted, 4 N read: a field that means something
