"""The serial-chain kernels (uvms.kernels.chain) against the Zebra-Zero's closed form and Pinocchio.

.venv/bin/python benchmarks/chain_kinematics.py [--quick]

Per call, in one process, interleaved repeats (the minimum of each, in CPU time so that other
processes' load counts less): the poses alone (the plant step), the wrist kinematics of one arm
tick (pose and the blocks J11, J21, J22), then with the tool Jacobian (2.18), the wrist inverse
kinematics of 6.4.1 for a small step, all inside compiled loops; and one Pinocchio
forwardKinematics + computeFrameJacobian called from Python. Ratios are against the closed
form measured in the same run. Nothing here is asserted.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import pinocchio as pin
from numba import njit

from uvms.arms import from_urdf, zebra_zero_urdf_path
from uvms.arms.chain_params import chain_params
from uvms.kernels import chain, zebra
from uvms.kernels.linalg import cross, mv, sub

L1, L2, L3 = 0.2794, 0.2286, 0.1763


@njit(cache=False)
def zebra_wrist(qs, L1, L2):
    acc = 0.0
    for k in range(qs.shape[0]):
        R_bp, x_p = zebra.fk_wrist(qs[k], L1, L2)
        J11, J21, J22 = zebra.jacobian_wrist(qs[k], L1, L2)
        acc += R_bp[0] + x_p[1] + J11[4] + J21[2] + J22[8]
    return acc


@njit(cache=False)
def zebra_tool(qs, L1, L2, L3, J_e):
    acc = 0.0
    for k in range(qs.shape[0]):
        R_bp, x_p = zebra.fk_wrist(qs[k], L1, L2)
        J11, J21, J22 = zebra.jacobian_wrist(qs[k], L1, L2)
        r = mv(R_bp, (0.0, 0.0, L3))
        for j in range(3):  # the tool's columns, (2.18): v_e = v_p + omega x r
            w1 = (J21[j], J21[3 + j], J21[6 + j])
            w2 = (J22[j], J22[3 + j], J22[6 + j])
            v1 = sub((J11[j], J11[3 + j], J11[6 + j]), cross(r, w1))
            v2 = cross(w2, r)
            for i in range(3):
                J_e[i, j] = v1[i]
                J_e[i, 3 + j] = v2[i]
                J_e[3 + i, j] = w1[i]
                J_e[3 + i, 3 + j] = w2[i]
        acc += R_bp[0] + x_p[1] + r[2] + J_e[0, 0]
    return acc


@njit(cache=False)
def chain_wrist(qs, Lk, O, E, K, W, J_p, J_e):
    acc = 0.0
    for k in range(qs.shape[0]):
        R_bp, x_p, R_be, x_e = chain.chain_jacobian(qs[k], Lk, O, E, K, W, J_p, J_e)
        J11, J21, J22 = chain.wrist_blocks(J_p)
        acc += R_bp[0] + x_p[1] + J11[4] + J21[2] + J22[8] + x_e[0] + J_e[0, 0]
    return acc


@njit(cache=False)
def zebra_fk_only(qs, L1, L2, L3):
    acc = 0.0
    for k in range(qs.shape[0]):
        R_bp, x_p = zebra.fk_wrist(qs[k], L1, L2)
        acc += R_bp[0] + x_p[1] + x_p[2] + L3 * R_bp[8]
    return acc


@njit(cache=False)
def chain_fk_only(qs, Lk, O, E, K, W):
    acc = 0.0
    for k in range(qs.shape[0]):
        R_bp, x_p, R_be, x_e = chain.chain_fk(qs[k], Lk, O, E, K, W)
        acc += R_bp[0] + x_p[1] + x_e[2]
    return acc


@njit(cache=False)
def zebra_ik(R_ds, qs, lo, hi):
    acc = 0.0
    for k in range(qs.shape[0]):
        q = qs[k]
        R_d = (R_ds[k, 0], R_ds[k, 1], R_ds[k, 2], R_ds[k, 3], R_ds[k, 4], R_ds[k, 5],
               R_ds[k, 6], R_ds[k, 7], R_ds[k, 8])  # fmt: skip
        ok, a, b, c = zebra.wrist_ik(
            R_d, q[0], q[1], q[2], q[3], q[4], q[5], lo[3], lo[4], lo[5], hi[3], hi[4], hi[5]
        )
        acc += a + b + c
    return acc


@njit(cache=False)
def chain_ik(R_ds, qs, lo, hi, Lk, O, E, K, W):
    acc = 0.0
    for k in range(qs.shape[0]):
        q = qs[k]
        R_d = (R_ds[k, 0], R_ds[k, 1], R_ds[k, 2], R_ds[k, 3], R_ds[k, 4], R_ds[k, 5],
               R_ds[k, 6], R_ds[k, 7], R_ds[k, 8])  # fmt: skip
        ok, a, b, c = chain.chain_wrist_ik(R_d, q, q[3:], lo, hi, Lk, O, E, K, W)
        acc += a + b + c
    return acc


def measure(quick: bool = False) -> dict[str, float]:
    """Seconds per call of each figure (minimum over interleaved repeats) and the ratios."""
    arm = from_urdf(zebra_zero_urdf_path(), "base_link", "tool_link", "wrist_link")
    p = chain_params(arm)
    args = p.kernel_args()
    rng = np.random.default_rng(0)
    n = 20_000 if quick else 200_000
    qs = rng.uniform(p.q_min + 0.2, p.q_max - 0.2, (n, 6))
    step = qs.copy()
    step[:, 3:] += 1e-3  # a small wrist step, as between two arm ticks
    R_ds = np.array([zebra.fk_wrist(q, L1, L2)[0] for q in step])
    J_p, J_e = np.zeros((6, 6)), np.zeros((6, 6))
    lo, hi = p.q_min, p.q_max
    loops = {
        "zebra_wrist": lambda: zebra_wrist(qs, L1, L2),
        "chain_wrist": lambda: chain_wrist(qs, *args, J_p, J_e),
        "zebra_tool": lambda: zebra_tool(qs, L1, L2, L3, J_e),
        "zebra_fk": lambda: zebra_fk_only(qs, L1, L2, L3),
        "chain_fk": lambda: chain_fk_only(qs, *args),
        "zebra_wrist_ik": lambda: zebra_ik(R_ds, qs, lo, hi),
        "chain_wrist_ik": lambda: chain_ik(R_ds, qs, lo, hi, *args),
    }
    best = dict.fromkeys(loops, np.inf)
    for _ in range(2 if quick else 9):
        for name, fn in loops.items():
            t0 = time.process_time()
            fn()
            best[name] = min(best[name], (time.process_time() - t0) / n)
    model, data = arm.model, arm.model.createData()
    m = 2_000 if quick else 20_000
    pin_best = np.inf
    for _ in range(3):
        t0 = time.process_time()
        for k in range(m):
            pin.forwardKinematics(model, data, qs[k])
            pin.computeFrameJacobian(model, data, qs[k], arm.tip_frame, pin.LOCAL_WORLD_ALIGNED)
        pin_best = min(pin_best, (time.process_time() - t0) / m)
    best["pinocchio_fk_jacobian_from_python"] = pin_best
    best["ratio_chain_wrist_over_zebra_wrist"] = best["chain_wrist"] / best["zebra_wrist"]
    best["ratio_chain_wrist_over_zebra_tool"] = best["chain_wrist"] / best["zebra_tool"]
    best["ratio_chain_fk_over_zebra_fk"] = best["chain_fk"] / best["zebra_fk"]
    best["ratio_chain_ik_over_zebra_ik"] = best["chain_wrist_ik"] / best["zebra_wrist_ik"]
    best["ratio_chain_wrist_over_pinocchio"] = best["chain_wrist"] / pin_best
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer calls and repeats")
    r = measure(parser.parse_args().quick)
    width = max(map(len, r))
    for name, value in r.items():
        shown = f"{value:.3f}" if name.startswith("ratio") else f"{value * 1e9:.0f} ns"
        print(f"{name:<{width}}  {shown}")
    print(json.dumps(r))


if __name__ == "__main__":
    main()
