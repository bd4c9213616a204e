"""The arm a scenario names: the closed-form Zebra-Zero, or a serial arm from a URDF file.

``[arm] urdf = "path"`` with ``base_link``, ``tip_link`` and optionally ``wrist_link`` selects a
URDF arm (thesis chapter 2 kinematics through :mod:`uvms.kernels.chain`); without ``urdf`` the
arm is the Zebra-Zero in closed form (appendix D).
"""

from __future__ import annotations

import os
from pathlib import Path

from uvms.arms.base import Arm
from uvms.arms.chain_params import ChainParams, chain_params
from uvms.arms.urdf import UrdfArm, from_urdf
from uvms.arms.zebra_zero import zebra_zero

__all__ = ["arm_of_scenario", "check_fits"]

# from_urdf's argument names -> the scenario keys they come from
_KEYS = {
    "path": "arm.urdf",
    "base_link": "arm.base_link",
    "tip_link": "arm.tip_link",
    "wrist_link": "arm.wrist_link",
}


def _urdf_path(urdf: str, scenario_dir: str | os.PathLike[str] | None) -> Path:
    """``urdf`` made absolute: relative paths are taken from ``scenario_dir`` (else the cwd)."""
    path = Path(urdf).expanduser()
    if not path.is_absolute():
        path = (Path.cwd() if scenario_dir is None else Path(scenario_dir)) / path
    return path


def arm_of_scenario(spec: object, scenario_dir: str | os.PathLike[str] | None = None) -> Arm:
    """The :class:`~uvms.arms.Arm` of a scenario (or of its ``[arm]`` table).

    spec: a :class:`uvms.scenarios.schema.Scenario` or its ``ArmSpec`` (``urdf``,
    ``base_link``, ``tip_link``, ``wrist_link``). scenario_dir: the folder a relative ``urdf``
    is taken from (the scenario file's; the loader already makes file paths absolute), default
    the working directory. No ``urdf``: :func:`uvms.arms.zebra_zero`; else
    :func:`uvms.arms.from_urdf`. Raises ``ValueError`` naming ``arm.urdf``,
    ``arm.base_link``, ``arm.tip_link`` or ``arm.wrist_link`` for the file and its links, and
    ``q0_deg``, ``arm.qd_max_deg_s`` (one value per joint), ``arm.law`` / ``arm.orientation``
    ("decoupled" and "open_loop" need a spherical wrist) when the chain does not fit them.
    """
    arm_spec = getattr(spec, "arm", spec)
    urdf = getattr(arm_spec, "urdf", None)
    if urdf is None:
        return zebra_zero()
    if not isinstance(urdf, str | os.PathLike) or not os.fspath(urdf):
        raise ValueError(f"arm.urdf: expected a path to a URDF file, got {urdf!r}")
    path = _urdf_path(os.fspath(urdf), scenario_dir)
    links = {name: getattr(arm_spec, name, None) for name in ("base_link", "tip_link")}
    for name, link in links.items():
        if not isinstance(link, str) or not link:
            raise ValueError(f"{_KEYS[name]}: required with arm.urdf (a link name of {path})")
    try:
        arm = from_urdf(path, wrist_link=getattr(arm_spec, "wrist_link", None), **links)
        params = chain_params(arm)
    except ValueError as exc:
        field, sep, rest = str(exc).partition(":")
        if sep and field in _KEYS:
            raise ValueError(f"{_KEYS[field]}:{rest}") from None
        raise ValueError(f"arm.urdf: {exc}") from None
    _check_fits(spec, arm_spec, params, path)
    return arm


def check_fits(scenario: object, arm: UrdfArm) -> ChainParams:
    """The :class:`ChainParams` of ``arm``, checked to fit ``scenario`` (a Scenario).

    For an arm given to the simulator directly (``simulate(s, arm=...)``): the same checks as
    :func:`arm_of_scenario` (ValueError naming ``q0_deg``, ``arm.qd_max_deg_s``, ``arm.law``
    or ``arm.orientation``; ``arm.urdf`` when the model is not a plain serial chain).
    """
    try:
        params = chain_params(arm)
    except ValueError as exc:
        raise ValueError(f"arm.urdf: {exc}") from None
    _check_fits(scenario, getattr(scenario, "arm", scenario), params, Path(arm.path))
    return params


def _check_fits(spec: object, arm_spec: object, params: ChainParams, path: Path) -> None:
    """The scenario's joint vectors and arm law fit the URDF chain (else a named ValueError)."""
    n = params.n
    q0_deg = getattr(spec, "q0_deg", None) if spec is not arm_spec else None
    for name, value in (
        ("q0_deg", q0_deg),
        ("arm.qd_max_deg_s", getattr(arm_spec, "qd_max_deg_s", None)),
    ):
        if value is not None and len(value) != n:
            raise ValueError(
                f"{name}: expected {n} values, one per joint of the chain in {path}, "
                f"got {len(value)}"
            )
    if params.spherical_wrist or n < 6:  # fewer than six: the tool point's law, no wrist
        return
    why = (
        "no arm.wrist_link was given"
        if not params.has_wrist
        else f"the chain in {path} has no spherical wrist (6 joints, the last three revolute "
        "with axes through the wrist link's origin)"
    )
    if getattr(arm_spec, "law", None) == "decoupled":
        raise ValueError(f'arm.law: "decoupled" (4.32, 4.43) needs a spherical wrist: {why}')
    if getattr(arm_spec, "orientation", None) == "open_loop":
        raise ValueError(f'arm.orientation: "open_loop" (6.4.1) needs a spherical wrist: {why}')
