"""The same controllers on an independent physics engine: a MuJoCo plant for cross-checking.

- :mod:`uvms.mujoco.model`: the MJCF model generated from a scenario (vehicle, arm from its
  URDF, compliant tip, surface, wrist F/T site);
- :mod:`uvms.mujoco.plant`: :class:`MujocoPlant`, one plant step and its measurement.

The closed loop on it, a :class:`uvms.sim.Result` with the columns of ``signals.csv``, is
:func:`uvms.sim.mujoco_run.simulate_mujoco` (``uvms.sim.simulate(..., plant="mujoco")``):
a loop that runs a scenario belongs to :mod:`uvms.sim`, above the plants.

MuJoCo is an optional dependency: ``pip install -e '.[mujoco]'``.
"""

from __future__ import annotations

__all__ = ["available"]


def available() -> bool:
    """Whether the ``mujoco`` package is installed."""
    import importlib.util

    return importlib.util.find_spec("mujoco") is not None

