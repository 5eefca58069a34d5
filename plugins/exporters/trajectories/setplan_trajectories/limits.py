"""Each arm's joint limits for the export: positions and velocities from its URDF, read here
from the file itself, accelerations from the arm's declaration.

URDFs carry no acceleration limits; an arm supplier declares them (setplan_geometry.arms.ArmSpec
`accelerations`/`joint_limits`, looked up through the kernel's service `arm-model/<model>`).
Where no installed supplier declares them, DEFAULT_ACCELERATION stands for every joint and the
manifest says so (`acceleration_source`).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

DEFAULT_ACCELERATION = 1.0        # [rad/s^2] conservative: a fraction of what industrial arms allow
ARM_SERVICE = "arm-model/{model}"  # where an arm supplier registers its declaration (setplan_geometry.arms)


class LimitsError(ValueError):
    """A URDF that does not give the limits of a joint the plan moves (names file and joint)."""


@dataclass(frozen=True)
class Limits:
    """One arm's limits, in its joint order, with where the accelerations came from."""

    joints: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    velocity: tuple[float, ...]
    acceleration: tuple[float, ...]
    acceleration_source: str

    def to_json(self) -> dict:
        return {j: {"lower": lo, "upper": up, "velocity": v, "acceleration": a}
                for j, lo, up, v, a in zip(self.joints, self.lower, self.upper, self.velocity, self.acceleration)}


def urdf_limits(urdf: str | Path, joints: Sequence[str]) -> dict[str, tuple[float, float, float]]:
    """joint -> (lower, upper, velocity) as the URDF's <limit> elements give them."""
    try:
        root = ET.parse(urdf).getroot()
    except (OSError, ET.ParseError) as exc:
        raise LimitsError(f"URDF {urdf}: cannot be read ({exc})") from None
    found = {}
    for j in root.iter("joint"):
        lim = j.find("limit")
        if j.get("name") in joints and lim is not None:
            found[j.get("name")] = lim
    out = {}
    for name in joints:
        lim = found.get(name)
        if lim is None or any(lim.get(k) is None for k in ("lower", "upper", "velocity")):
            raise LimitsError(f"URDF {urdf}: joint {name!r} has no <limit> with lower, upper and velocity")
        out[name] = (float(lim.get("lower")), float(lim.get("upper")), float(lim.get("velocity")))
    return out


def declared_accelerations(services: Mapping[str, Any], model: str | None) -> dict[str, float] | None:
    """The arm declaration's acceleration limits of `model` (joint -> rad/s^2), or None where
    no installed supplier declares that model or its declaration has none."""
    service = services.get(ARM_SERVICE.format(model=model)) if model else None
    if service is None:
        return None
    spec = service.get() if hasattr(service, "get") else service()
    limits = getattr(spec, "joint_limits", None)
    if isinstance(limits, Mapping) and limits:
        return {j: float(l.acceleration) for j, l in limits.items()
                if getattr(l, "acceleration", None) is not None}
    accelerations = getattr(spec, "accelerations", None)
    return {j: float(a) for j, a in accelerations.items()} if isinstance(accelerations, Mapping) else None


def arm_limits(urdf: str | Path, joints: Sequence[str], accelerations: Mapping[str, float] | None,
               model: str | None) -> Limits:
    """The limits of `joints`: the URDF's, and the declared accelerations where every joint
    has one (else DEFAULT_ACCELERATION for all, said in `acceleration_source`)."""
    table = urdf_limits(urdf, joints)
    if accelerations and all(accelerations.get(j, 0) > 0 for j in joints):
        acc, source = tuple(float(accelerations[j]) for j in joints), f"the arm declaration of {model!r}"
    else:
        acc = (DEFAULT_ACCELERATION,) * len(joints)
        source = (f"default {DEFAULT_ACCELERATION} rad/s^2 (no installed supplier declares accelerations "
                  f"for {model!r})")
    return Limits(tuple(joints), tuple(table[j][0] for j in joints), tuple(table[j][1] for j in joints),
                  tuple(table[j][2] for j in joints), acc, source)
