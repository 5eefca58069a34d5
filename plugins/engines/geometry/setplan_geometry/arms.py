"""What the engines need to know of an arm, and where they find the arms suppliers registered.

An arm supplier describes its arm once, as an `ArmSpec`: the URDF/SRDF (files for the
simulator, name-prefixed text for the planner's shared models), its joint and frame names,
how its links group for collision checking, and factories for its kinematics and IK. The
engines never name an arm model: a cell asks `arm_model("<model>")`, which loads the spec a
supplier declared under the entry-point group `setplan.arms`, and mounts it with `ArmMount`.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache
from importlib import metadata
from typing import Any

import numpy as np

ENTRY_POINT_GROUP = "setplan.arms"


@dataclass(frozen=True)
class ArmSpec:
    """One arm model with its gripper, as a supplier describes it.

    `prefixed(prefix)` returns (urdf_xml, srdf_xml) with every link and joint name prefixed, so
    that several arms fit one pinocchio model. `kinematics(name, T_base)` returns an object with
    `fk(q) -> 4x4 tcp pose`, `q_ready`, `lower`, `upper`; `ik(kin, restarts, seed)` one with
    `solve(T, seeds=, accept=, restarts=) -> q | None`; `ik_seeds(kin, extra)` a seed list.
    `link_groups` sorts the (unprefixed) links into groups whose inner pairs need no check
    (adjacent or SRDF-disabled); the group named "grip" is the hand with its fingers. `sim`
    holds the simulator's drive gains (see setplan_sim.arm); `retreat(T_obj_tcp)` says in which
    direction (object frame) the open hand backs off a grasp (default: back along the tool)."""

    model: str
    urdf: str
    srdf: str
    package_dir: str
    prefixed: Callable[[str], tuple[str, str]]
    arm_joints: tuple[str, ...]
    finger_joints: tuple[str, ...]
    finger_open: float
    tcp_frame: str
    hand_frame: str
    finger_links: tuple[str, ...]
    q_ready: tuple[float, ...]
    link_groups: Mapping[str, tuple[str, ...]]
    kinematics: Callable[[str, np.ndarray], Any]
    ik: Callable[..., Any]
    ik_seeds: Callable[..., list]
    sim: Mapping[str, Any] = field(default_factory=dict)
    retreat: Callable[[np.ndarray], np.ndarray] | None = None

    @property
    def dof(self) -> int:
        return len(self.arm_joints)

    @property
    def gripper_links(self) -> tuple[str, ...]:
        return tuple(self.link_groups.get("grip", ()))

    def group_of(self, link: str) -> str:
        return next((g for g, links in self.link_groups.items() if link in links), "base")


@dataclass(frozen=True)
class ArmMount:
    """An arm of a cell: its name (the prefix of its links, no underscore), model and base pose."""

    name: str
    spec: ArmSpec
    T_base: np.ndarray

    def __post_init__(self) -> None:
        if "_" in self.name:
            raise ValueError(f"arm name {self.name!r} must not contain '_' (it prefixes link names)")

    @property
    def prefix(self) -> str:
        return f"{self.name}_"


@cache
def arm_model(model: str) -> ArmSpec:
    """The ArmSpec a supplier registered as `model` under the `setplan.arms` entry points."""
    eps = {ep.name: ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}
    if model not in eps:
        raise KeyError(f"no arm model {model!r} registered under entry points {ENTRY_POINT_GROUP!r}; "
                       f"installed: {sorted(eps)}")
    spec = eps[model].load()()
    if not isinstance(spec, ArmSpec):
        raise TypeError(f"{eps[model].value} returned {type(spec).__name__}, not ArmSpec")
    return spec


def arm_models() -> list[str]:
    """Names of every arm model the installed suppliers registered."""
    return sorted(ep.name for ep in metadata.entry_points(group=ENTRY_POINT_GROUP))
