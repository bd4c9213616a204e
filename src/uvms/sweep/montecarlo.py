"""The Monte-Carlo perturbation model of ``uvms sweep --monte-carlo N``.

Draw i of a sweep with seed S uses its own generator ``numpy.random.default_rng([S, i])``, so a
draw does not depend on how many draws there are, and always consumes the same numbers in the
same order, so that setting one spread to 0 leaves the other quantities' draws unchanged. Each
quantity is perturbed around the value of the scenario it is applied to (the base scenario with
the grid point's overrides):

========================  ===========================================  ===============
quantity                  perturbation (u ~ U(-1, 1), independent)      default spread
========================  ===========================================  ===============
``rov.m`` (3)             m_j (1 + s u_j), each axis its own u          s = 0.10
``rov.d_lin`` (3)         d_j (1 + s u_j)                               s = 0.20
``rov.d_quad`` (3)        d_j (1 + s u_j)                               s = 0.20
``tip_stiffness``         K (1 + s u)                                   s = 0.20
``sensor.noise_std`` (6)  sigma_j (1 + s u_j)                           s = 0.50
``surface.point`` (3)     p_j + s u_j (m, absolute, each axis)          s = 0.002 m
``surface.tilt_deg``      normal (plane) or axis (cylinder) tilted by   s = 2 deg
                          an angle U(0, s) about a uniformly random
                          direction perpendicular to it
``sensor.seed``           a fresh noise seed for each draw              (always)
========================  ===========================================  ===============

Relative spreads must be in [0, 1) (every value keeps its sign), absolute ones >= 0, the tilt
below 90 deg. A scenario without a surface has no surface perturbation. The results table holds
the perturbed values (``rov.m.0``, ..., ``surface.tilt_deg``, ``sensor.seed``).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from uvms.scenarios.schema import Scenario

__all__ = ["Spreads", "SPREAD_NAMES", "parse_spread", "draw", "perturbation_columns"]

# --spread name -> (field of Spreads, "rel" or "abs")
SPREAD_NAMES: dict[str, tuple[str, str]] = {
    "rov.m": ("rov_m", "rel"),
    "rov.d_lin": ("rov_d_lin", "rel"),
    "rov.d_quad": ("rov_d_quad", "rel"),
    "tip_stiffness": ("tip_stiffness", "rel"),
    "sensor.noise_std": ("sensor_noise_std", "rel"),
    "surface.point": ("surface_point_m", "abs"),
    "surface.tilt_deg": ("surface_tilt_deg", "deg"),
}


@dataclass(frozen=True)
class Spreads:
    """Sizes of the perturbations (see the module's table); 0 turns one off."""

    rov_m: float = 0.10
    rov_d_lin: float = 0.20
    rov_d_quad: float = 0.20
    tip_stiffness: float = 0.20
    sensor_noise_std: float = 0.50
    surface_point_m: float = 0.002
    surface_tilt_deg: float = 2.0

    def __post_init__(self) -> None:
        for name, (attr, kind) in SPREAD_NAMES.items():
            v = getattr(self, attr)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"--spread {name}: expected a number, got {v!r}")
            if v < 0 or (kind == "rel" and v >= 1) or (kind == "deg" and v >= 90):
                bound = {"rel": "[0, 1)", "abs": ">= 0", "deg": "[0, 90) deg"}[kind]
                raise ValueError(f"--spread {name}: must be in {bound}, got {v!r}")
            object.__setattr__(self, attr, float(v))

    def to_json(self) -> dict[str, float]:
        return {name: getattr(self, attr) for name, (attr, _) in SPREAD_NAMES.items()}

    def replace(self, assignments: Mapping[str, float]) -> Spreads:
        """A copy with the spreads named as ``--spread`` takes them (``{"rov.m": 0.3}``)."""
        changes = {}
        for name, value in assignments.items():
            if name not in SPREAD_NAMES:
                raise ValueError(
                    f"--spread {name}: unknown quantity (known: {', '.join(SPREAD_NAMES)})"
                )
            changes[SPREAD_NAMES[name][0]] = value
        return dataclasses.replace(self, **changes)


def parse_spread(text: str) -> tuple[str, float]:
    """``"NAME=VALUE"`` of ``--spread`` as (name, value); ``ValueError`` naming it."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or name not in SPREAD_NAMES:
        raise ValueError(
            f"--spread {text!r}: expected NAME=VALUE with NAME one of {', '.join(SPREAD_NAMES)}"
        )
    try:
        return name, float(value)
    except ValueError:
        raise ValueError(f"--spread {name}: expected a number, got {value!r}") from None


def _surface_vector_key(kind: str) -> str | None:
    return {"plane": "normal", "cylinder": "axis"}.get(kind)


def perturbation_columns(base: Mapping) -> tuple[str, ...]:
    """The results-table columns of the perturbed quantities of a base scenario table."""
    cols = [f"rov.{name}.{j}" for name in ("m", "d_lin", "d_quad") for j in range(3)]
    cols += ["tip_stiffness"] + [f"sensor.noise_std.{j}" for j in range(6)]
    vec = _surface_vector_key(base.get("surface", {}).get("kind", "none"))
    if vec is not None:
        cols += [f"surface.point.{j}" for j in range(3)]
        cols += [f"surface.{vec}.{j}" for j in range(3)] + ["surface.tilt_deg"]
    return (*cols, "sensor.seed")


def _tilt(n: np.ndarray, angle: float, azimuth: float) -> np.ndarray:
    """Unit vector ``n`` (3,) turned by ``angle`` (rad) towards the azimuth ``azimuth`` (rad)
    measured in a basis (e1, e2) perpendicular to n."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(n, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    out = math.cos(angle) * n + math.sin(angle) * (math.cos(azimuth) * e1 + math.sin(azimuth) * e2)
    return out / np.linalg.norm(out)


def _list(v: np.ndarray) -> str:
    return json.dumps([float(x) for x in v])


def draw(
    scenario: Scenario, spreads: Spreads, seed: int, i: int
) -> tuple[dict[str, float | int], tuple[str, ...]]:
    """Draw ``i`` of the sweep seeded ``seed``, around ``scenario``'s values.

    Returns (column -> perturbed value, the ``KEY=VALUE`` overrides that apply it).
    """
    rng = np.random.default_rng([seed, i])
    u = {  # always drawn in this order, whatever the spreads
        "m": rng.uniform(-1, 1, 3),
        "d_lin": rng.uniform(-1, 1, 3),
        "d_quad": rng.uniform(-1, 1, 3),
        "k": rng.uniform(-1, 1),
        "noise": rng.uniform(-1, 1, 6),
        "point": rng.uniform(-1, 1, 3),
        "tilt": rng.uniform(0, 1),
        "azimuth": rng.uniform(0, 2 * math.pi),
    }
    noise_seed = int(rng.integers(0, 2**31 - 1))
    s = spreads
    values: dict[str, float | int] = {}
    overrides: list[str] = []
    for name, spread in (("m", s.rov_m), ("d_lin", s.rov_d_lin), ("d_quad", s.rov_d_quad)):
        v = np.array(getattr(scenario.rov, name)) * (1 + spread * u[name])
        values.update({f"rov.{name}.{j}": float(v[j]) for j in range(3)})
        overrides.append(f"rov.{name}={_list(v)}")
    k = scenario.tip_stiffness * (1 + s.tip_stiffness * u["k"])
    values["tip_stiffness"] = float(k)
    overrides.append(f"tip_stiffness={float(k)!r}")
    noise = np.array(scenario.sensor.noise_std) * (1 + s.sensor_noise_std * u["noise"])
    values.update({f"sensor.noise_std.{j}": float(noise[j]) for j in range(6)})
    overrides.append(f"sensor.noise_std={_list(noise)}")
    vec = _surface_vector_key(scenario.surface.kind)
    if vec is not None:
        point = np.array(scenario.surface.point) + s.surface_point_m * u["point"]
        angle = math.radians(s.surface_tilt_deg) * u["tilt"]
        direction = _tilt(np.array(getattr(scenario.surface, vec)), angle, u["azimuth"])
        values.update({f"surface.point.{j}": float(point[j]) for j in range(3)})
        values.update({f"surface.{vec}.{j}": float(direction[j]) for j in range(3)})
        values["surface.tilt_deg"] = math.degrees(angle)
        overrides += [f"surface.point={_list(point)}", f"surface.{vec}={_list(direction)}"]
    values["sensor.seed"] = noise_seed
    overrides.append(f"sensor.seed={noise_seed}")
    return values, tuple(overrides)
