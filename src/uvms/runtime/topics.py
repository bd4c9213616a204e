"""The runtime's topics and who subscribes to each (:data:`SUBSCRIPTIONS`).

- ``state``: plant -> arm, vehicle (every arm period): the tick's wrench, odometry and joint
  state as one datagram (:data:`uvms.runtime.messages.MAX_FRAMES`)
- ``joint_state``, ``wrench``, ``odom``: the same messages one by one (a tool's, a test's)
- ``arm_cmd``: arm -> plant; ``vehicle_cmd``: vehicle -> plant
- ``contact``: arm -> vehicle (every arm period under the contact coordination): the
  coordination's reference for the vehicle (:class:`uvms.runtime.messages.ContactReference`)
- ``heartbeat``, ``fault``, ``reset``: everyone -> everyone

Beneath the transports that route them (:mod:`uvms.runtime.transport`) and Zenoh's access
control that allows them (:mod:`uvms.runtime.zenoh_tls`).
"""

from __future__ import annotations

__all__ = ["TOPICS", "SUBSCRIPTIONS"]

TOPICS = ("state", "joint_state", "wrench", "odom", "arm_cmd", "vehicle_cmd", "contact",
          "heartbeat", "fault", "reset")  # fmt: skip
_ALL = ("heartbeat", "fault", "reset")
SUBSCRIPTIONS: dict[str, tuple[str, ...]] = {
    "plant": ("arm_cmd", "vehicle_cmd") + _ALL,
    "arm": ("state", "joint_state", "wrench", "odom") + _ALL,
    "vehicle": ("state", "joint_state", "wrench", "odom", "contact") + _ALL,
    "tool": TOPICS,
}
