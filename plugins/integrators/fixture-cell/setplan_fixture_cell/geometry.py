"""The fixture cell's geometric operators, composed from the geometry engine's skills.

One arm does everything; the fixture is a static pedestal whose top is the box's seat, so
"the fixture holds the box" is, geometrically, the box resting on it. Each operator names the
engine skill and says where: pick and place at the parts' start spots, clamp = place on the
seat, unclamp = pick from it, mount_lid = place the lid on the clamped box and attach it,
pick_screw and screw = the screwdriver supplier's skills at the magazine and in the fixture.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import replace
from functools import lru_cache

import numpy as np
from setplan_geometry.arms import ArmMount, ArmSpec, arm_from
from setplan_geometry.engine import GeoEngine
from setplan_geometry.layouts import covers, refuse_sizes
from setplan_geometry.layouts import part_sizes as sizes_from
from setplan_geometry.se3 import T_from_pose, make_T, rot_z
from setplan_geometry.world import ObjectSpec
from setplan_screwdriver.geometry import drive_screw, pick_screw

from . import layout as L

SUPPORTS = ("table", "magazine", "fixture")
DEFAULT_SIZES = {"box": (0.10, 0.06, 0.05), "lid": (0.10, 0.06, 0.012), "screw": (0.008, 0.008, 0.02), **L.TOOLS}
HALF_TURNS = (0.0, np.pi)            # box and lid look the same turned by 180 deg


def part_sizes(product=None) -> dict:
    return sizes_from(product, DEFAULT_SIZES)


def _geo(ident: str) -> str:
    """Planning ids -> the geometric model's (screws are numbered from 0 there)."""
    return f"screw_{int(ident[6:]) - 1}" if ident.startswith("screw_") else ident


def _held(inst) -> str:
    return (inst.get("holds") or inst.get("tool"))[0].id


class FixtureGeometry:
    """Engine, initial state and the per-skill table of the fixture cell."""

    def __init__(self, n_screws: int, sizes: dict, arm: ArmSpec) -> None:
        self.n, self.sizes, self.arm = n_screws, sizes, arm
        refuse_sizes("fixture-cell", sizes, [arm.grasps.ungraspable, lambda k, s: covers(sizes["box"], s, "lid", "box") if k == "lid" else None])
        if n_screws > 60:
            raise ValueError(f"fixture-cell lays out at most 60 holes on the lid at L2, got {n_screws} screws")
        objects = {k: ObjectSpec(k, sizes[k]) for k in ("box", "lid", "screwdriver", "magazine")}
        objects |= {"table": ObjectSpec("table", L.TABLE_SIZE), "fixture": ObjectSpec("fixture", L.FIXTURE_SIZE)}
        objects |= {f"screw_{i}": ObjectSpec(f"screw_{i}", sizes["screw"]) for i in range(n_screws)}
        self.engine = GeoEngine([ArmMount(L.ARM, arm, np.eye(4))], objects, SUPPORTS)
        self.holes = L.holes(max(1, n_screws), sizes)
        e = self.engine
        self.ops = {
            "pick": lambda b, o, s: e.pick(s, L.ARM, _geo(b["object"].id), o.outputs["arm"]["grasp"],
                                           self.grasps(_geo(b["object"].id), o.outputs["arm"]["grasp"]),
                                           allow=self.tips_near("table")),
            "pick_tool": lambda b, o, s: e.pick(s, L.ARM, b["tool"].id, "top", self.grasps(b["tool"].id, "top")),
            "place": lambda b, o, s: e.place(s, L.ARM, _held(b["arm"]), self.spots(_held(b["arm"]))),
            "place_tool": lambda b, o, s: e.place(s, L.ARM, _held(b["arm"]), self.spots(_held(b["arm"])),
                                                  skill="place_tool"),
            "localize": lambda b, o, s: e.view(s, L.ARM, _geo(b["target"].id)),
            "clamp": lambda b, o, s: e.place(s, L.ARM, "box", self.on("fixture", "box", s), ("fixture",), "clamp"),
            "unclamp": lambda b, o, s: e.pick(s, L.ARM, "box", "top", self.grasps("box", "top"), ("fixture",)),
            "mount_lid": self.mount_lid,
            "pick_screw": lambda b, o, s: pick_screw(e, s, L.ARM, _geo(b["screw"].id)),
            "screw": self.screw,
        }

    def tips_near(self, body: str) -> list[tuple[str, str]]:
        """The fingers may come within the padding of `body` while they hold a thin part
        (the lid is 12 mm thick: the tips end 1.5 mm above what it lies on)."""
        return [(k, body) for k in self.engine.gripper(L.ARM)]

    def grasps(self, obj: str, mode: str):
        """The arm's grasps of `obj` (its supplier's grasp knowledge, ArmSpec.grasps)."""
        return self.arm.grasps.grasps_for(obj, self.sizes.get(obj), mode)

    def rest(self, obj: str, x: float, y: float, z0: float, yaw: float = 0.0) -> list[np.ndarray]:
        """Poses of obj resting with its bottom at height z0, both half turns."""
        return [make_T(rot_z(yaw + t), (x, y, z0 + self.sizes[obj][2] / 2)) for t in HALF_TURNS]

    def spots(self, obj: str) -> list[np.ndarray]:
        x, y, yaw = L.START[obj]
        return self.rest(obj, x, y, L.TABLE_TOP, yaw)

    def on(self, base: str, obj: str, s) -> list[np.ndarray]:
        """Poses of obj set onto the top face of `base` (its current pose), both half turns."""
        top = T_from_pose(s.object_pose[base]) @ make_T(None, (0, 0, self.engine.world.objects[base].size[2] / 2))
        return [top @ make_T(rot_z(t), (0, 0, self.sizes[obj][2] / 2)) for t in HALF_TURNS]

    def initial_state(self):
        poses = {o: self.spots(o)[0] for o in L.START}
        poses["table"] = make_T(None, L.TABLE_CENTER)
        poses["fixture"] = make_T(None, (*L.FIXTURE_XY, L.TABLE_TOP + L.FIXTURE_SIZE[2] / 2))
        poses |= {f"screw_{i}": poses["magazine"] @ make_T(None, p) for i, p in enumerate(L.screw_slots(self.n, self.sizes))}
        return self.engine.ready_state(poses)

    def run(self, skill: str, b, outcome, s):
        op = self.ops.get("localize" if skill.startswith("localize") else skill)
        if op is None:
            return self.engine.fail(skill, "precondition", L.ARM, "not a skill of the fixture cell", s)
        return op(b, outcome, s)

    def mount_lid(self, b, outcome, s):
        """The held lid set onto the clamped box, then attached to it (the simulator seats it)."""
        e = self.engine
        r = e.place(s, L.ARM, "lid", self.on("box", "lid", s), ("box",), "mount_lid", self.tips_near("box"))
        if not r.ok:
            return r
        T_box_lid = np.linalg.inv(T_from_pose(r.state.object_pose["box"])) @ T_from_pose(r.state.object_pose["lid"])
        seat = {"kind": "seat", "when": "after", "child": "lid", "parent": "box", "T_parent_child": T_box_lid}
        trajs = [replace(t, events=(*t.events, seat)) if t.phase == "release" else t for t in r.trajectories]
        return replace(r, trajectories=trajs, state=e.with_attached(r.state, "lid", "box", T_box_lid))

    def screw(self, b, outcome, s):
        hole = b["screw"]["hole"] - 1
        if not 0 <= hole < len(self.holes):
            return self.engine.fail("screw", "precondition", L.ARM, f"hole {hole} not in the layout", s)
        why: Counter[str] = Counter()
        r = drive_screw(self.engine, s, L.ARM, _geo(b["screw"].id), "box", self.holes[hole], why=why)
        return r or self.engine.fail("screw", "insert", L.ARM, f"{b['screw'].id} into hole {hole}: {dict(why)}", s)

    def describe(self, s) -> dict:
        return self.engine.describe(s, fixed=SUPPORTS)

    def simulation(self):
        from .sim import simulation_setup
        return simulation_setup(self)


def arm_spec(services, arm: str = L.ARM_MODEL) -> ArmSpec:
    """The arm model `arm` this cell mounts (a model's name or a dash-separated part of it),
    from the services the kernel composed (LookupError, naming the installed arm models,
    where no loaded supplier registers it)."""
    return arm_from(services, arm, needed_by="L2 of the fixture cell")


@lru_cache(maxsize=4)
def geometry(n_screws: int, sizes: tuple, arm: ArmSpec) -> FixtureGeometry:
    """One geometric model per screw count, part sizes and arm model per process (IK, world,
    cache)."""
    return FixtureGeometry(n_screws, dict(sizes), arm)
