"""The loop of the controller nodes (arm, vehicle): driven by the plant's state messages.

Each state the plant publishes (tick k, every arm period) is due at ``epoch + k dt`` on this
node's clock, the epoch taken from the earliest arrival seen (the least latency). The node
computes once per new JointState, on the newest state only (after a delay it skips the
missed ones: no burst; each skipped period counts as an overrun, as does a computation that
ends after the next state is due). Late by more than a period three times running, it
re-phases its epoch. Between states it waits on the transport, heartbeats on absolute
deadlines and watches its peers.
"""

from __future__ import annotations

import time

from uvms.runtime.messages import Heartbeat, MsgType
from uvms.runtime.node import Node

__all__ = ["ControllerNode"]


class ControllerNode(Node):
    """Subclasses define ``compute(k, js, odom, wrench)`` (messages with their ticks)."""

    orphan_periods = 300  # the plant lost this long (2.1 s at 7 ms): the node ends

    def __init__(self, cfg, setup, transport, clock=None, out_dir=None) -> None:
        super().__init__(cfg, setup, transport, clock, out_dir)
        self.js = self.odom = self.wrench = None  # (tick, message)
        self.done_tick = -1
        self.epoch_ns: int | None = None
        self.late_streak = 0
        self.finished = False

    def on_message(self, h, msg) -> None:
        if h.type == MsgType.JOINT_STATE:
            if len(msg.position) == self.setup.arm.n:
                self.js = (h.tick, msg)
            else:
                self.dec.drops["malformed"] += 1
        elif h.type == MsgType.ODOMETRY:
            self.odom = (h.tick, msg)
        elif h.type == MsgType.WRENCH:
            self.wrench = (h.tick, msg)

    def start(self) -> None:
        self.wait_for_peers()
        self.watch_from_ns = self.clock.now_ns()
        self.hb_state = Heartbeat.RUNNING
        self.send(Heartbeat(self.hb_state))  # now: the plant starts on it (its barrier)

    def iterate(self, timeout_s: float | None = None) -> None:
        """Wait for messages (at most until the next heartbeat), compute on a new state."""
        now = self.clock.now_ns()
        if timeout_s is None:
            hb = now if self.hb_next_ns is None else self.hb_next_ns
            timeout_s = min(max(hb - now, 0) * 1e-9, 0.01)
            spin = self._spin_window(now)
            if spin is not None:
                timeout_s = min(timeout_s, spin)
                if timeout_s <= 0.0:
                    self._spin(now)
                    timeout_s = 0.0
        self.poll(timeout_s)
        now = self.clock.now_ns()
        if self.js is not None and self.js[0] > self.done_tick and self.odom is not None \
                and self.wrench is not None:  # fmt: skip
            self._compute_due(now)
        self.check_peers(now)
        self.heartbeat(self.clock.now_ns())
        plant = self.peer_state.get("plant")
        if plant in (Heartbeat.FINISHED, Heartbeat.STOPPING) and self.js is not None:
            self.finished = plant == Heartbeat.FINISHED
            self.stop = True
        last = self.last_heard.get("plant")
        if last is not None and now - last > self.orphan_periods * self.T_ns:
            self.faults.note("STOPPED", f"{self.name}: plant gone, node ends", self.t_s, now)
            self.stop = True

    def _spin_window(self, now: int) -> float | None:
        """Seconds until the busy-wait before the next state's due time begins (<= 0: now),
        or None (no busy-wait: the clock is not a :class:`~uvms.runtime.realtime.SpinClock`;
        or no epoch yet)."""
        spin_ns = getattr(self.clock, "spin_ns", 0)
        if spin_ns <= 0 or self.epoch_ns is None or self.done_tick < 0:
            return None
        due = self.epoch_ns + (self.done_tick + self.setup.n_arm) * self.dt_ns
        if now > due + spin_ns:
            return None  # late already: wait normally
        return (due - spin_ns - now) * 1e-9

    def _spin(self, now: int) -> None:
        """Poll the transport without sleeping until a new state came or the window closed
        (``time.sleep(0)`` between polls lets the transport's threads take the GIL)."""
        spin_ns = self.clock.spin_ns
        due = self.epoch_ns + (self.done_tick + self.setup.n_arm) * self.dt_ns
        self.prewarm()
        while self.clock.now_ns() < due + spin_ns and not self.stop:
            self.poll(0.0)
            if self.js is not None and self.js[0] > self.done_tick:
                return
            time.sleep(0)

    def prewarm(self) -> None:
        """Before the next state is due (at the start of the busy-wait): run the tick's code on
        scratch data, so that the real tick finds it in the caches (subclasses)."""

    def _compute_due(self, now: int) -> None:
        k = self.js[0]
        n = self.setup.n_arm
        if self.epoch_ns is None or now - (self.epoch_ns + k * self.dt_ns) < 0:
            self.epoch_ns = now - k * self.dt_ns
        deadline = self.epoch_ns + k * self.dt_ns
        if now - deadline > self.T_ns:
            self.late_streak += 1
            if self.late_streak >= 3:
                self.epoch_ns, self.late_streak = now - k * self.dt_ns, 0
                self.stats.rephases += 1
                deadline = now
        else:
            self.late_streak = 0
        if self.done_tick >= 0 and k - self.done_tick > n:
            self.stats.overruns += (k - self.done_tick) // n - 1
        self.stats.record(deadline, now)
        self.tick = k
        self.compute(k, self.js[1], self.odom, self.wrench)
        self.done_tick = k
        self.stats.overruns += self.clock.now_ns() > deadline + self.T_ns

    def compute(self, k: int, js, odom, wrench) -> None:
        raise NotImplementedError

    def run(self) -> None:
        try:
            self.start()
            while not self.stop:
                self.iterate()
        finally:
            self.end()

    def end(self) -> None:
        if not self.finished:
            self.faults.note("STOPPED", f"{self.name} stopped before the plant finished",
                             self.t_s, self.clock.now_ns())  # fmt: skip
        self.announce(Heartbeat.FINISHED if self.finished else Heartbeat.STOPPING)
        self.close_rows()
        self.close()

    def close_rows(self) -> None:
        """Subclasses close their row writers."""

    def timing(self) -> dict:
        d = super().timing()
        d["finished"] = self.finished
        return d
