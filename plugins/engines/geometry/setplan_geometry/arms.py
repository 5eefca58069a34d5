"""What the engines need to know of an arm, and where a cell finds the arms suppliers registered.

An arm supplier describes its arm once, as an `ArmSpec`: the URDF/SRDF (files for the
simulator, name-prefixed text for the planner's shared models), its joint and frame names,
how its links group for collision checking, and factories for its kinematics and IK. It
registers the spec's factory through the kernel as the service `ARM_SERVICE` of its model
(`register.service(arm_service("franka-panda"), arm_model)`), so that the kernel's allow-list,
`-p no:NAME` and provenance hold for arms as for every other part. The engines never name an
arm model: a cell takes the spec from the services the kernel passes its factory
(`arm_from(services, "<model>")`) and mounts it with `ArmMount`.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:   # type hints only: a supplier's plugin imports this module at registration,
    import numpy as np  # where the discrete levels load no numpy

ARM_SERVICE = "arm-model/{model}"     # the service an arm supplier registers its ArmSpec factory under


@dataclass(frozen=True, eq=False)
class ArmSpec:
    """One arm model with its gripper, as a supplier describes it.

    `prefixed(prefix)` returns (urdf_xml, srdf_xml) with every link and joint name prefixed, so
    that several arms fit one pinocchio model. `kinematics(name, T_base)` returns an object with
    `fk(q) -> 4x4 tcp pose`, `q_ready`, `lower`, `upper`; `ik(kin, restarts, seed)` one with
    `solve(T, seeds=, accept=, restarts=) -> q | None`; `ik_seeds(kin, extra)` a seed list.
    `link_groups` sorts the (unprefixed) links into groups whose inner pairs need no check
    (adjacent or SRDF-disabled); the group named "grip" is the hand with its fingers. `sim`
    holds the simulator's drive gains (see setplan_sim.arm); `retreat(T_obj_tcp)` says in which
    direction (object frame) the open hand backs off a grasp (default: back along the tool).
    A spec compares and hashes by identity (cells cache their geometric models by it), so a
    supplier's factory returns the one spec it made."""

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


def arm_service(model: str) -> str:
    """The service name under which a supplier registers the arm model `model`."""
    return ARM_SERVICE.format(model=model)


def arm_models(services: Mapping[str, Any]) -> list[str]:
    """Names of the arm models among the services the kernel composed."""
    head = ARM_SERVICE.split("{", 1)[0]
    return sorted(name[len(head):] for name in services if name.startswith(head))


def arm_from(services: Mapping[str, Any], model: str, needed_by: str = "the geometric level") -> ArmSpec:
    """The ArmSpec a supplier registered as `model`, from the services the kernel composed (a
    domain's, or those the kernel passes a cell factory; a value is the factory itself or a
    lazy service with `get()`). A missing model is a LookupError naming the installed ones."""
    service = services.get(arm_service(model))
    if service is None:
        installed = arm_models(services)
        raise LookupError(f"{needed_by} needs the arm model {model!r} (the service {arm_service(model)!r}), "
                          f"which no loaded supplier registers; installed arm models: "
                          f"{', '.join(installed) if installed else 'none'}")
    spec = service.get() if hasattr(service, "get") else service()
    if not isinstance(spec, ArmSpec):
        raise TypeError(f"the service {arm_service(model)!r} gave a {type(spec).__name__}, not ArmSpec")
    return spec
