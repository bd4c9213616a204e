"""The JR3 6-axis force/torque sensor at the wrist (thesis section 6.2) and its model.

The sensor reports the wrench exerted on the tool by the environment, written in the wrist
frame p and taken about the wrist centre (the origin of p). With the tool axis p_z pointing into
the surface (Eq. D.8: the tip is at ``p_x_e = (0, 0, L3)``), pressing gives ``f_p,z < 0``: the
thesis's sign, compression negative and traction positive (chapter 7, table 7.1), which is why
its force gains are negative.

Sensor model, one sample: true wrench + bias + Gaussian white noise -> first-order low-pass
(exact discretisation, factor ``exp(-dt/T)``) -> symmetric saturation. A new sample is taken
only at the instants ``k / sample_rate_hz`` (k integer, no float drift); between them the last
output is held (sample and hold). Parameters and state are apart: :func:`sensor_step` returns
a new state and never changes the one it is given.

The parameters are the scenario's own :class:`uvms.scenarios.schema.SensorSpec` (``[sensor]``,
declared once there): saturation 0 means no limit on that axis, as in the file.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from uvms import _validate
from uvms.kernels import contact as contact_kernels
from uvms.kernels import records
from uvms.kernels import sensor as sensor_kernels
from uvms.kernels.records import floats
from uvms.scenarios.schema import SensorSpec

__all__ = [
    "contact_wrench_in_wrist",
    "filter_factor",
    "ForceSensorState",
    "ForceReading",
    "sensor_init",
    "sensor_step",
]


def contact_wrench_in_wrist(
    R_wp: np.ndarray, x_p_w: np.ndarray, force_w: np.ndarray, x_c_w: np.ndarray
) -> np.ndarray:
    """Wrench on the tool from a contact force, in the wrist frame about the wrist (Eq. 4.51).

    R_wp: (3, 3) rotation of the wrist frame p into the world w. x_p_w: (3,) wrist centre in w
    (m). force_w: (3,) force the surface exerts on the tool, in w (N). x_c_w: (3,) contact point
    (the tool tip: the deformed tip ``Contact.x_tip_w``, or the rigid ``T_wp p_x_e`` with
    ``p_x_e = (0, 0, L3)`` of Eq. (D.8); they differ by the tip's deflection) in w (m).
    Returns (6,) ``[f_p; m_p]`` (N, N m) with ``f_p = R_pw f_w`` and
    ``m_p = p_x_c x f_p``: the force taken about c, carried to the origin of p, by the kernel
    :func:`uvms.kernels.contact.wrench_wrist`.
    """
    R = floats(R_wp, 9)
    return np.array(contact_kernels.wrench_wrist(R, floats(x_p_w), floats(x_c_w), floats(force_w)))


def filter_factor(spec: SensorSpec) -> float:
    """The filter's factor per sample, ``a = exp(-1 / (rate T))`` of the first-order low-pass
    1 / (T s + 1) of (6.2) discretised exactly at ``spec.sample_rate_hz`` (T =
    ``spec.time_constant_s``, s); 0 without filter (T = 0: ``y = u``)."""
    T = spec.time_constant_s
    return math.exp(-1.0 / (spec.sample_rate_hz * T)) if T > 0.0 else 0.0


@functools.lru_cache(maxsize=64)
def _kernel_args(spec: SensorSpec) -> tuple[np.record, np.ndarray, float]:
    """The kernels' numbers of ``spec`` (hashable, frozen): its record, the (6,) limits
    (:attr:`SensorSpec.limit`, inf: none) and the filter factor; made once per spec (the
    kernels only read them)."""
    return records.record(spec), np.array(spec.limit, dtype=float), filter_factor(spec)


def _checked(params: object) -> SensorSpec:
    if not isinstance(params, SensorSpec):
        raise TypeError(f"params: expected a SensorSpec, got {type(params).__name__}")
    return params


@dataclass(frozen=True, eq=False)
class ForceSensorState:
    """State of the sensor model; create it with :func:`sensor_init`.

    y: (6,) low-pass output before saturation. output: (6,) last reported wrench (held between
    samples). saturated: (6,) bool, axes clipped in ``output``. t_filter: time of the filter
    state ``y`` (s). k_last: index of the last sample (instant ``k_last / sample_rate_hz``),
    None before the first. rng_state: the PCG64 bit-generator state (a dict, never mutated).
    """

    y: np.ndarray
    output: np.ndarray
    saturated: np.ndarray
    t_filter: float
    k_last: int | None
    rng_state: dict[str, Any]


class ForceReading(NamedTuple):
    """One reading: wrench (6,) ``[f_p; m_p]`` (N, N m), wrist frame p, about the wrist centre.

    saturated: (6,) bool, axes at their limit. new_sample: True when a sample was taken at this
    call, False when the previous one is held. rejected: True when the input was not finite and
    was ignored (the previous output is held).
    """

    wrench: np.ndarray
    saturated: np.ndarray
    new_sample: bool
    rejected: bool


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.setflags(write=False)
    return a


def _record_of(state: ForceSensorState) -> np.record:
    """The kernel's state record of ``state`` (its cached powers recomputed)."""
    ss = sensor_kernels.init_sensor_state()
    ss.y[:] = state.y
    ss.out[:] = state.output
    ss.saturated[:] = state.saturated
    ss.t_filter = state.t_filter
    ss.k_last = -1.0 if state.k_last is None else float(state.k_last)
    return ss


def _state_of(ss: np.record, rng_state: dict[str, Any]) -> ForceSensorState:
    k = None if ss.k_last < 0.0 else int(ss.k_last)
    return ForceSensorState(_frozen(ss.y), _frozen(ss.out), _frozen(ss.saturated != 0.0),
                            float(ss.t_filter), k, rng_state)  # fmt: skip


def sensor_init(
    params: SensorSpec, t0: float = 0.0, wrench_p0: np.ndarray | None = None
) -> ForceSensorState:
    """Sensor at rest at time ``t0`` (s) under the true wrench ``wrench_p0`` (6,), default zero.

    params: the sensor (:class:`uvms.scenarios.schema.SensorSpec`). The filter starts in
    steady state, ``y = wrench_p0 + bias`` (noise-free); the noise generator is seeded with
    ``params.seed``.
    """
    record, limit, _ = _kernel_args(_checked(params))
    t0 = _validate.finite_scalar("t0", t0)
    w0 = np.zeros(6) if wrench_p0 is None else _validate.vector("wrench_p0", wrench_p0, 6)
    ss = sensor_kernels.init_sensor_state()
    sensor_kernels.sensor_init(ss, record, limit, floats(w0), t0)
    return _state_of(ss, np.random.PCG64(params.seed).state)


def sensor_step(
    params: SensorSpec, state: ForceSensorState, wrench_true_p: np.ndarray, t: float
) -> tuple[ForceReading, ForceSensorState]:
    """Advance the sensor ``params`` (:class:`uvms.scenarios.schema.SensorSpec`) to time ``t``
    (s) and read it.

    wrench_true_p: (6,) true wrench on the tool, wrist frame p, about the wrist centre (N, N m),
    as from :func:`contact_wrench_in_wrist`. A sample is due when ``k = floor(t * rate)``
    (with a tolerance of 1e-6 sample) exceeds the last sample's index; it is taken as the
    input at this call, so the filter sees the caller's input held since the last sample:
    every sample does ``y <- a y + (1 - a) (w + bias + noise)``, ``a = exp(-1 / (rate T))``,
    with independent noise per sample. When the caller steps slower than the sample rate, the
    m samples since the last call are applied at once, exactly (the step response is exactly
    ``1 - exp(-t / T)`` at the samples, and the noise level of the reading does not depend on
    how often it is read). Between samples the last reading is returned unchanged.

    A non-finite input is never let into the filter: the call returns the held reading with
    ``rejected=True`` and the state unchanged (so the next call retries the sample). The same
    holds when a finite input would overflow the filter to a non-finite value (an absurd
    magnitude, near 1e308): the filter state is always finite. A wrong
    shape, a non-finite ``t`` or a ``t`` before the last sample raise ``ValueError``.
    Returns ``(reading, new_state)``.
    """
    record, limit, a = _kernel_args(_checked(params))
    t = _validate.finite_scalar("t", t)
    w = np.array(wrench_true_p, dtype=float)
    if w.shape != (6,):
        raise ValueError(f"wrench_true_p: expected shape (6,), got {w.shape}")
    if not np.all(np.isfinite(w)):
        return ForceReading(state.output, state.saturated, False, True), state
    k = sensor_kernels.sample_index(params.sample_rate_hz, t)  # the sample due now
    if state.k_last is not None:
        if k < state.k_last:
            raise ValueError(f"t: {t!r} is before the last sample (index {state.k_last})")
        if k == state.k_last:
            return ForceReading(state.output, state.saturated, False, False), state
    bit_gen = np.random.PCG64(0)
    bit_gen.state = state.rng_state
    noise = np.random.Generator(bit_gen).standard_normal((1, 6))  # this sample's draw
    ss = _record_of(state)
    sensor_kernels.sensor_step(ss, record, limit, a, floats(w), t, noise)
    if ss.noise_i == 0.0:  # not taken: the filter would overflow (state and noise kept)
        return ForceReading(state.output, state.saturated, False, True), state
    new_state = _state_of(ss, bit_gen.state)
    return ForceReading(new_state.output, new_state.saturated, True, False), new_state
