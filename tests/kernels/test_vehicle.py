"""uvms.kernels.vehicle: the heading reference (4.49) recovers the heading that produced the
tool's rotation, and unwraps next to the previous one."""

import math

import numpy as np
from scipy.spatial.transform import Rotation

from uvms.frames import zenom_mounting
from uvms.kernels.rotation import R_wv
from uvms.kernels.vehicle import heading_reference


def test_heading_reference_inverts_the_chain_of_rotations():
    R_vb = zenom_mounting().R_vb
    R_be = Rotation.from_euler("xyz", [0.2, 2.5, -0.4]).as_matrix()  # any tool rotation in b
    for phi in (-2.0, 0.3, 1.4, 3.0):
        R_we = np.reshape(R_wv(phi), (3, 3)) @ R_vb @ R_be
        got = heading_reference(tuple(R_we.ravel()), tuple(R_be.ravel()),
                                tuple(R_vb.ravel()), 0.0, 0.0)  # fmt: skip
        assert abs(math.remainder(got - phi, 2 * math.pi)) < 1e-12
        # unwrapped next to a previous heading two turns away
        near = heading_reference(tuple(R_we.ravel()), tuple(R_be.ravel()),
                                 tuple(R_vb.ravel()), phi + 4 * math.pi + 0.1, 1.0)  # fmt: skip
        assert abs(near - (phi + 4 * math.pi)) < 1e-9
