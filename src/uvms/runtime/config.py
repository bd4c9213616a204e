"""The runtime's configuration: a TOML file that every node of a run reads.

::

    [runtime]
    scenario = "scenario.toml"     # the resolved scenario, relative to this file
    out = "nodes"                  # each node writes out/NAME/
    transport = "zenoh"            # or "udp"
    command_delay_ticks = 4        # plant ticks from a state to the use of its command
    session = "1f2e3d4c5b6a7988"   # the run's id (uvms up: random per run)
    key_file = "run.key"           # the run's HMAC key (uvms up writes one; chmod 600)
    [runtime.endpoints]            # host:port each node listens on
    plant = "127.0.0.1:7447"
    arm = "127.0.0.1:7448"
    vehicle = "127.0.0.1:7449"
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path

__all__ = ["RuntimeConfig", "load_config", "config_to_toml", "NODES"]

NODES = ("plant", "arm", "vehicle")


def _endpoint(name: str, value: object) -> tuple[str, int]:
    if isinstance(value, str) and value.count(":") == 1:
        host, port = value.split(":")
        if port.isdigit() and 0 < int(port) < 65536 and host:
            return host, int(port)
    raise ValueError(f"runtime.endpoints.{name}: expected 'host:port', got {value!r}")


@dataclass(frozen=True)
class RuntimeConfig:
    """What the nodes share (times in s, counts in periods of the arm unless named).

    scenario, out: paths. transport: "zenoh" or "udp". endpoints: node -> (host, port).
    command_delay_ticks: a command computed from the state of tick k is used from tick
    k + this (the latency budget; later commands are used on arrival).
    hold_periods, latch_periods: arm-command watchdog (hold up to 3, ramp from the 4th,
    latch from the 20th). ramp_periods: length of the ramp to zero (and of the ramp-in
    after a reset). peer_periods: silence
    after which a peer is lost (the force samples' health is the scenario's, ``arm.sensor_*``,
    judged by the health kernel). wait_peers_s: how long a node waits for the others at
    start. max_lag_s: the
    plant re-phases when it falls further behind than this. wake_s: the plant's sleep.
    nice: the scheduling priority each node asks for (-20 .. 19; lower runs first, as a
    real-time node should on a shared machine); where the system refuses it, the node runs
    at its inherited priority and timing.json says so.
    session: the run's id, 16 hex digits (a message of another session is refused).
    key_file: the file holding the run's HMAC-SHA256 key (:mod:`uvms.runtime.auth`).
    tls_dir: Zenoh only: the folder of the run's TLS material (:mod:`uvms.runtime.zenoh_tls`;
    "": plain TCP links, no access control).
    reset_hold_rad_s: after a reset, the first arm command is accepted only if no joint
    rate exceeds this (near the hold state), and is ramped in over ``ramp_periods``.
    max_overrun_fraction: a node whose overruns exceed this fraction of its iterations makes
    the run incomplete (``uvms up`` exits 1). max_missing_fraction: likewise for arm rows
    missing from signals.csv.
    sched_fifo: the SCHED_FIFO priority each node's loop asks for (1..99; 0: none).
    cpus: node -> CPU list ("1", "0,1") each node pins itself to ({}: none). mlock: lock the
    process's memory (mlockall). busy_wait_s: the loops spin instead of sleeping for the last
    this long before a deadline (0: none). Each is tried, and what the node got is in
    timing.json (``realtime``); where the system refuses, the node runs without it.
    """

    scenario: str
    out: str = "nodes"
    transport: str = "zenoh"
    endpoints: dict = field(default_factory=dict)
    command_delay_ticks: int = 4
    hold_periods: int = 3
    latch_periods: int = 20
    ramp_periods: int = 1
    peer_periods: int = 3
    wait_peers_s: float = 60.0
    max_lag_s: float = 0.05
    wake_s: float = 0.001
    nice: int = -10
    session: str = ""
    key_file: str = ""
    tls_dir: str = ""
    reset_hold_rad_s: float = 0.02
    max_overrun_fraction: float = 0.01
    max_missing_fraction: float = 0.01
    sched_fifo: int = 10
    cpus: dict = field(default_factory=dict)
    mlock: bool = True
    busy_wait_s: float = 0.0001

    def __post_init__(self) -> None:
        if self.transport not in ("zenoh", "udp"):
            raise ValueError(f"runtime.transport: expected 'zenoh' or 'udp', got "
                             f"{self.transport!r}")  # fmt: skip
        eps = {k: _endpoint(k, v) if isinstance(v, str) else _endpoint(k, f"{v[0]}:{v[1]}")
               for k, v in self.endpoints.items()}  # fmt: skip
        for n in NODES:
            if n not in eps:
                raise ValueError(f"runtime.endpoints.{n}: missing")
        object.__setattr__(self, "endpoints", eps)
        if self.session and not (len(self.session) == 16 and _is_hex(self.session)):
            raise ValueError(f"runtime.session: expected 16 hex digits, got {self.session!r}")
        for n, v in self.cpus.items():
            if n not in NODES or not isinstance(v, str) or not _cpu_list(v):
                raise ValueError(f"runtime.cpus.{n}: expected a node's CPU list like '0,1', "
                                 f"got {v!r}")  # fmt: skip
        if not isinstance(self.mlock, bool):
            raise ValueError(f"runtime.mlock: expected true or false, got {self.mlock!r}")
        if not isinstance(self.sched_fifo, int) or not 0 <= self.sched_fifo <= 99:
            raise ValueError(f"runtime.sched_fifo: expected an integer in 0..99, got "
                             f"{self.sched_fifo!r}")  # fmt: skip
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in ("mlock", "busy_wait_s", "sched_fifo"):
                continue
            if f.name == "nice":
                if not isinstance(v, int) or not -20 <= v <= 19:
                    raise ValueError(f"runtime.nice: expected an integer in -20..19, got {v!r}")
            elif f.type == "int" and (not isinstance(v, int) or v < 0):
                raise ValueError(f"runtime.{f.name}: expected an integer >= 0, got {v!r}")
            if f.type == "float" and (not isinstance(v, int | float) or not v > 0):
                raise ValueError(f"runtime.{f.name}: expected a number > 0, got {v!r}")
        if not isinstance(self.busy_wait_s, int | float) or not 0 <= self.busy_wait_s < 0.01:
            raise ValueError(f"runtime.busy_wait_s: expected a number in [0, 0.01), got "
                             f"{self.busy_wait_s!r}")  # fmt: skip
        if self.latch_periods <= self.hold_periods:
            raise ValueError("runtime.latch_periods: must exceed hold_periods")


    @property
    def session_id(self) -> int:
        """The session as an integer (0 when not set)."""
        return int(self.session, 16) if self.session else 0

    def cpu_set(self, node: str) -> set[int] | None:
        """The CPUs ``node`` pins itself to, or None."""
        v = self.cpus.get(node)
        return None if not v else _cpu_list(v)


def _is_hex(s: str) -> bool:
    return all(c in "0123456789abcdefABCDEF" for c in s)


def _cpu_list(v: str) -> set[int] | None:
    try:
        out = {int(c) for c in v.split(",")}
    except ValueError:
        return None
    return out if out and min(out) >= 0 else None


def load_config(path: str | Path) -> RuntimeConfig:
    """Read a runtime TOML file; relative paths in it are taken from its directory."""
    path = Path(path)
    try:
        d = tomllib.loads(path.read_text(encoding="utf-8-sig"))  # "-sig": a BOM is not TOML
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ValueError(f"{path}: {exc}") from None
    rt = d.get("runtime")
    if not isinstance(rt, dict):
        raise ValueError(f"{path}: no [runtime] table")
    known = {f.name for f in fields(RuntimeConfig)}
    for k in rt:
        if k not in known:
            raise ValueError(f"{path}: runtime.{k}: unknown key")
    if "scenario" not in rt:
        raise ValueError(f"{path}: runtime.scenario: missing")
    rt = dict(rt)
    rt.setdefault("out", "nodes")  # beside the config, never the working directory
    for k in ("scenario", "out", "key_file", "tls_dir"):
        if rt.get(k):
            p = Path(rt[k])
            rt[k] = str(p if p.is_absolute() else path.parent / p)
    try:
        return RuntimeConfig(**rt)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{path}: {exc}") from None


def config_to_toml(c: RuntimeConfig) -> str:
    """The TOML text of ``c`` (paths as given)."""
    lines = ["[runtime]"]
    for f in fields(c):
        v = getattr(c, f.name)
        if f.name in ("endpoints", "cpus"):
            continue
        if isinstance(v, bool):
            lines.append(f"{f.name} = {'true' if v else 'false'}")
        else:
            lines.append(f"{f.name} = {v!r}" if not isinstance(v, str) else f'{f.name} = "{v}"')
    lines.append("\n[runtime.endpoints]")
    lines += [f'{n} = "{h}:{p}"' for n, (h, p) in c.endpoints.items()]
    if c.cpus:
        lines.append("\n[runtime.cpus]")
        lines += [f'{n} = "{v}"' for n, v in c.cpus.items()]
    return "\n".join(lines) + "\n"
