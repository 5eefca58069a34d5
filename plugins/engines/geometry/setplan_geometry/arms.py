"""Arms are declared, not coded: what a supplier states about its arm, and where cells find it.

An arm supplier fills one `ArmSpec` from its URDF and SRDF: the files (and the directory their
package:// URIs resolve against), the base and tool frames, the arm joints, the gripper (its
joints with their open and closed values, hand frame and links), the home posture, the
acceleration limits (URDFs carry none; positions and velocities are read from the URDF), the
self-collision pairs to ignore (the SRDF's disable_collisions) and, optionally, how its links
group for collision checking, its simulator drive gains and its grasp knowledge. Everything
else comes from that one declaration, in the engines, with no arm model named there:
kinematics (pinocchio, kinematics.py), IK (placo, ik.py), the collision world (python-fcl,
world.py), motion planning (OMPL, motion.py), the SAPIEN articulation (setplan_sim.arm) and the
viewer's meshes (describe()).

A supplier registers the spec's factory through the kernel as the service `arm_service(model)`
(`register.service(arm_service("franka-panda"), arm_model)`), so that the kernel's allow-list,
`-p no:NAME` and provenance hold for arms as for every other part; a cell takes it with
`arm_from(services, "<model>")` and mounts it with `ArmMount`.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any

from .arm_model import ArmDeclarationError, JointLimit, disabled_pairs, joint_limits, prefixed_xml, urdf_facts

if TYPE_CHECKING:   # type hints only: a supplier's plugin imports this module at registration,
    import numpy as np  # where the discrete levels load no numpy

ARM_SERVICE = "arm-model/{model}"     # the service an arm supplier registers its ArmSpec factory under
GRIP_GROUP = "grip"                   # the link group of the hand and its fingers


@dataclass(frozen=True)
class Gripper:
    """A parallel gripper: its finger joints, each at `open` when open and `closed` when shut.

    Convention the engines rely on: a finger joint's value is its pad's distance from the
    gripper's centre, so that the opening is the sum of the joints' values and a part
    `w` wide is held at w/2 per finger. `links`: the hand and finger links a held part may
    touch; `finger_links`: those that squeeze it (their contacts classify a grasp)."""

    joints: tuple[str, ...]
    open: float
    closed: float
    hand_frame: str
    links: tuple[str, ...]
    finger_links: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class ArmSpec:
    """One arm model with its gripper, as its supplier declares it (see the module's text).

    `link_groups` sorts the moving links into groups whose inner pairs need no check; where a
    declaration gives none they are derived from the URDF tree and the SRDF's pairs
    (`derived_link_groups`). `grasps`: the supplier's grasp knowledge (an object with
    `grasps_for`, `ungraspable`, ...: the cells that use it say what they call);
    `retreat(T_obj_tcp)`: in which direction (object frame) the open hand backs off a grasp
    (default: back along the tool). A spec compares and hashes by identity (cells cache
    their geometric models by it), so a supplier's factory returns the one spec it made."""

    model: str
    urdf: str
    package_dir: str
    srdf: str
    base_frame: str
    tcp_frame: str
    arm_joints: tuple[str, ...]
    gripper: Gripper
    home: tuple[float, ...]
    accelerations: Mapping[str, float]
    link_groups: Mapping[str, tuple[str, ...]] | None = None
    sim: Mapping[str, Any] = field(default_factory=dict)
    grasps: Any = None
    retreat: Callable[[np.ndarray], np.ndarray] | None = None
    description: str = ""

    def __post_init__(self) -> None:
        facts = urdf_facts(self.urdf)
        where = f"arm {self.model!r} ({self.urdf})"
        for frame in (self.base_frame, self.tcp_frame, self.gripper.hand_frame,
                      *self.gripper.links, *self.gripper.finger_links):
            if frame not in facts.links:
                raise ArmDeclarationError(f"{where}: no link {frame!r} in the URDF")
        for j in (*self.arm_joints, *self.gripper.joints):
            if j not in facts.joints:
                raise ArmDeclarationError(f"{where}: no joint {j!r} in the URDF")
        if len(self.home) != len(self.arm_joints):
            raise ArmDeclarationError(f"{where}: home has {len(self.home)} values for {len(self.arm_joints)} joints")
        for j, v in zip(self.arm_joints, self.home):
            lim = self.joint_limits[j]
            if not lim.lower - 1e-9 <= v <= lim.upper + 1e-9:
                raise ArmDeclarationError(f"{where}: home {j}={v} outside {lim.lower}..{lim.upper}")
        if self.link_groups is None:
            object.__setattr__(self, "link_groups", derived_link_groups(self))

    # ------------------------------------------------------------ what the declaration implies
    @cached_property
    def joint_limits(self) -> dict[str, JointLimit]:
        """joint -> JointLimit(lower, upper, velocity, acceleration) of the arm joints: the
        first three from the URDF, the acceleration declared."""
        return joint_limits(self.urdf, self.arm_joints, dict(self.accelerations), self.model)

    @property
    def dof(self) -> int:
        return len(self.arm_joints)

    @property
    def finger_joints(self) -> tuple[str, ...]:
        return self.gripper.joints

    @property
    def finger_open(self) -> float:
        return self.gripper.open

    @property
    def finger_closed(self) -> float:
        return self.gripper.closed

    @property
    def finger_links(self) -> tuple[str, ...]:
        return self.gripper.finger_links

    @property
    def hand_frame(self) -> str:
        return self.gripper.hand_frame

    @property
    def q_ready(self) -> tuple[float, ...]:
        return tuple(self.home)

    @property
    def gripper_links(self) -> tuple[str, ...]:
        return tuple(self.link_groups.get(GRIP_GROUP, ()))

    def group_of(self, link: str) -> str:
        return next((g for g, links in self.link_groups.items() if link in links), "base")

    def ignored_pairs(self) -> frozenset[frozenset[str]]:
        """The self-collision pairs the SRDF exempts."""
        return disabled_pairs(self.srdf)

    # ------------------------------------------------------------ the engines' models of it
    def prefixed(self, prefix: str) -> tuple[str, str]:
        """(urdf_xml, srdf_xml) with every link and joint name prefixed by `prefix`."""
        return prefixed_xml(self.urdf, self.srdf, prefix)

    def kinematics(self, name: str, T_base: np.ndarray):
        """The arm's pinocchio FK mounted at T_base, names prefixed `<name>_`."""
        from .kinematics import ArmKinematics
        return ArmKinematics(self, name, T_base)

    def ik(self, kin, restarts: int = 6, seed: int = 0):
        """placo IK for the mounted arm `kin` (random restarts from `seed`)."""
        from .ik import PlacoIK
        return PlacoIK(kin, restarts=restarts, seed=seed)

    def ik_seeds(self, kin, extra=()) -> list:
        from .ik import ik_seeds
        return ik_seeds(kin, extra)


def derived_link_groups(spec: ArmSpec) -> dict[str, tuple[str, ...]]:
    """Link groups from the URDF tree and the SRDF: the gripper's links are "grip"; every
    other link moved by an arm joint joins its parent's group where the SRDF exempts its pairs
    with all of that group's links, else starts a group of its own. Links fixed to the base
    are in no group ("base": they never move)."""
    facts = urdf_facts(spec.urdf)
    ignored = spec.ignored_pairs()
    children: dict[str, list[str]] = {}
    for child, parent in facts.parent_of.items():
        children.setdefault(parent, []).append(child)
    joint_into = {link: j for j, link in facts.link_of_joint.items()}
    grip = set(spec.gripper.links)
    groups: dict[str, list[str]] = {GRIP_GROUP: list(spec.gripper.links)}
    group_of: dict[str, str | None] = {facts.root: None}
    order = [facts.root]
    for link in order:                                  # breadth first from the root
        for child in sorted(children.get(link, ())):
            order.append(child)
            if child in grip:
                group_of[child] = GRIP_GROUP
                continue
            moved = group_of[link] is not None or joint_into[child] in spec.arm_joints
            if not moved:
                group_of[child] = None
                continue
            g = group_of[link]
            if g is not None and g != GRIP_GROUP and all(frozenset((child, m)) in ignored for m in groups[g]):
                groups[g].append(child)
                group_of[child] = g
            else:
                g = f"g{len(groups)}"
                groups[g] = [child]
                group_of[child] = g
    return {g: tuple(links) for g, links in groups.items()}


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


def resolve_model(services: Mapping[str, Any], name: str) -> str | None:
    """The installed arm model `name` stands for: the model itself, else the one model whose
    name has `name` as a dash-separated part ("panda" -> "franka-panda"); None if none or several."""
    models = arm_models(services)
    if name in models:
        return name
    hits = [m for m in models if name in m.split("-")]
    return hits[0] if len(hits) == 1 else None


def arm_from(services: Mapping[str, Any], model: str, needed_by: str = "the geometric level") -> ArmSpec:
    """The ArmSpec a supplier registered as `model` (or a short name of it, resolve_model),
    from the services the kernel composed (a domain's, or those the kernel passes a cell
    factory; a value is the factory itself or a lazy service with `get()`). A missing model is
    a LookupError naming the installed ones."""
    resolved = resolve_model(services, model)
    service = services.get(arm_service(resolved)) if resolved else None
    if service is None:
        installed = arm_models(services)
        raise LookupError(f"{needed_by} needs the arm model {model!r} (the service {arm_service(model)!r}), "
                          f"which no loaded supplier registers; installed arm models: "
                          f"{', '.join(installed) if installed else 'none'}")
    spec = service.get() if hasattr(service, "get") else service()
    if not isinstance(spec, ArmSpec):
        raise TypeError(f"the service {arm_service(resolved)!r} gave a {type(spec).__name__}, not ArmSpec")
    return spec
