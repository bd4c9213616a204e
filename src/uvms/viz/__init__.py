"""3-D views of runs in the browser: :func:`write_replay` writes a self-contained replay.html."""

from uvms.viz.replay import FORCE_SCALE_M_PER_N, replay_html, write_replay
from uvms.viz.scene import BODIES, ReplayFrames, arm_frames, replay_frames, surface_view

__all__ = [
    "write_replay",
    "replay_html",
    "FORCE_SCALE_M_PER_N",
    "BODIES",
    "ReplayFrames",
    "arm_frames",
    "replay_frames",
    "surface_view",
]
