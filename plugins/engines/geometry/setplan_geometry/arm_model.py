"""What an arm's URDF and SRDF say, read once: joint limits, names, and name-prefixed copies.

Why prefixed copies: several arms share one pinocchio model (collision world, checker), and
pinocchio refuses to append two models with the same frame names, so every link and joint of
an arm is renamed `<arm>_<name>` in the text the planner loads (mesh URIs untouched). The
simulator loads the original files. Plain XML only (no numpy, no pinocchio): a declaration is
checked against its files where the discrete levels run too.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache


class ArmDeclarationError(ValueError):
    """An arm declaration that its URDF or SRDF contradicts (names the file and the entry)."""


@dataclass(frozen=True)
class JointLimit:
    """One joint's limits: position [rad or m], velocity and acceleration (per second)."""

    lower: float
    upper: float
    velocity: float
    acceleration: float

    def to_json(self) -> dict:
        return {"lower": self.lower, "upper": self.upper, "velocity": self.velocity,
                "acceleration": self.acceleration}


@dataclass(frozen=True)
class UrdfFacts:
    """The names and limits an arm declaration is checked against."""

    root: str
    links: frozenset[str]
    joints: dict[str, str]                                   # joint -> type
    limits: dict[str, tuple[float | None, float | None, float | None]]   # joint -> lower, upper, velocity
    parent_of: dict[str, str]                                # child link -> parent link
    link_of_joint: dict[str, str]                            # joint -> child link


def _parse(path: str, what: str) -> ET.Element:
    try:
        return ET.parse(path).getroot()
    except FileNotFoundError:
        raise ArmDeclarationError(f"{what} {path!r} does not exist") from None
    except ET.ParseError as exc:
        raise ArmDeclarationError(f"{what} {path!r} is not valid XML: {exc}") from None


def _num(v: str | None) -> float | None:
    return None if v is None else float(v)


@lru_cache(maxsize=32)
def urdf_facts(urdf: str) -> UrdfFacts:
    """Links, joints, limits and the tree of the URDF file `urdf`."""
    root = _parse(urdf, "URDF")
    links = frozenset(e.get("name") for e in root.findall("link"))
    joints, limits, parent_of, link_of = {}, {}, {}, {}
    for j in root.findall("joint"):
        name = j.get("name")
        joints[name] = j.get("type")
        lim = j.find("limit")
        if lim is not None:
            limits[name] = (_num(lim.get("lower")), _num(lim.get("upper")), _num(lim.get("velocity")))
        parent, child = j.find("parent").get("link"), j.find("child").get("link")
        parent_of[child] = parent
        link_of[name] = child
    roots = sorted(links - set(parent_of))
    if len(roots) != 1:
        raise ArmDeclarationError(f"URDF {urdf!r} must have one root link, has {roots}")
    return UrdfFacts(roots[0], links, joints, limits, parent_of, link_of)


@lru_cache(maxsize=32)
def disabled_pairs(srdf: str) -> frozenset[frozenset[str]]:
    """The link pairs the SRDF file `srdf` exempts from self-collision checks."""
    return frozenset(frozenset((e.get("link1"), e.get("link2")))
                     for e in _parse(srdf, "SRDF").iter("disable_collisions"))


def joint_limits(urdf: str, joints: tuple[str, ...], accelerations: dict[str, float],
                 model: str = "") -> dict[str, JointLimit]:
    """joint -> JointLimit: lower, upper and velocity from the URDF, acceleration declared
    (a URDF has none). A joint without all three in the URDF is an error naming it."""
    facts = urdf_facts(urdf)
    out = {}
    for name in joints:
        lo, hi, vel = facts.limits.get(name, (None, None, None))
        if lo is None or hi is None or vel is None:
            raise ArmDeclarationError(f"arm {model!r}: joint {name!r} in {urdf!r} lacks lower, upper or "
                                      f"velocity in its <limit>")
        if name not in accelerations:
            raise ArmDeclarationError(f"arm {model!r}: no acceleration limit declared for joint {name!r} "
                                      f"(URDFs carry none; declare accelerations={{joint: rad/s^2}})")
        out[name] = JointLimit(lo, hi, vel, float(accelerations[name]))
    return out


def _prefix_tree(root: ET.Element, prefix: str, attrs: dict[str, tuple[str, ...]]) -> str:
    for tag, keys in attrs.items():
        for e in root.iter(tag):
            for k in keys:
                if e.get(k) is not None:
                    e.set(k, prefix + e.get(k))
    return ET.tostring(root, encoding="unicode")


@lru_cache(maxsize=32)
def prefixed_xml(urdf: str, srdf: str, prefix: str) -> tuple[str, str]:
    """URDF and SRDF text with every link and joint name prefixed by `prefix`."""
    u = _parse(urdf, "URDF")
    u.set("name", prefix + (u.get("name") or "robot"))
    for e in u.findall("link") + u.findall("joint"):
        e.set("name", prefix + e.get("name"))
    for j in u.findall("joint"):
        for tag in ("parent", "child"):
            j.find(tag).set("link", prefix + j.find(tag).get("link"))
        mimic = j.find("mimic")
        if mimic is not None:
            mimic.set("joint", prefix + mimic.get("joint"))
    u_text = ET.tostring(u, encoding="unicode")
    s = _parse(srdf, "SRDF")
    # group members (<link name=>, <joint name=>), group states' joints, pairs, end effectors
    s_text = _prefix_tree(s, prefix, {"link": ("name",), "joint": ("name",), "disable_collisions": ("link1", "link2"),
                                      "end_effector": ("parent_link",), "chain": ("base_link", "tip_link"),
                                      "passive_joint": ("name",)})
    return u_text, s_text


def chain_links(facts: UrdfFacts, tip: str) -> list[str]:
    """The links from the root to `tip`, root first."""
    out = [tip]
    while out[-1] in facts.parent_of:
        out.append(facts.parent_of[out[-1]])
    return out[::-1]
