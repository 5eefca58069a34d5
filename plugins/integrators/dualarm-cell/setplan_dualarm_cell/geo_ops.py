"""The dual-arm cell's geometric operators: how each skill is done with the geometry engine.

The engine (setplan_geometry) brings the collision world, IK, motion planning and generic
skills; each arm's supplier its ArmSpec and grasps; the screwdriver supplier its bit. What is
this cell's: two arms facing the table (any installed models: the cell's `arms` parameter),
where things stand (layout.py), which contacts the fixtures allow, where the box is put down,
handed over and presented for screwing (tilted towards the driver), and assemble (the box
held from below turned onto the lid).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
from setplan_geometry.arms import ArmSpec, arm_from
from setplan_geometry.engine import APPROACH, GeoEngine
from setplan_geometry.layouts import covers, refuse_sizes
from setplan_geometry.se3 import T_from_pose, make_T, rot_x, rot_z
from setplan_geometry.shapes import declared_grasps
from setplan_geometry.state import GeoState, SkillResult
from setplan_geometry.world import ObjectSpec
from setplan_screwdriver.geometry import drive_screw, pick_screw

from . import layout as L

ARMS_NEEDED_BY = "L2 of the dual-arm cell"
FIXTURES = ("table", "magazine")
SCREW_TILTS_DEG = (35.0, 20.0, 50.0)   # box tilt towards the driver while screwing
HANDOVER_YAWS = (0.0, np.pi / 2, -np.pi / 2, np.pi)


@dataclass(frozen=True)
class Handover:
    """Object pose in the world and the two tcp grasps (giver's, taker's) at a handover."""

    T_world_obj: np.ndarray
    giver: object
    taker: object


def geo_name(ident: str) -> str:
    """The geometric model's name of a planning instance (screws are numbered from 0 there)."""
    if ident.startswith("screw_"):
        return f"screw_{int(ident.split('_')[1]) - 1}"
    return ident


def _held_id(arm) -> str:
    return arm["holds"][0].id if arm.get("holds") else arm["tool"][0].id


def _arm(inst) -> str:
    """The arm an arm-role binding stands for (harmonized domains bind the held object, whose
    holder.id names the arm)."""
    return inst.get("holder.id") or inst.id


class DualArmGeometry:
    """The cell's geometric model: its engine, initial state and one method per skill."""

    def __init__(self, n_screws: int, sizes: tuple, arm: ArmSpec, bodies: tuple = ()) -> None:
        self.sizes = L.cell_sizes(n_screws, dict(sizes) or L.part_sizes())
        self.bodies = dict(bodies)          # the designer's part bodies by kind (setplan.shapes.Solid)
        self.station = L.station_arms(arm)          # station -> ArmSpec (left, right)
        refuse_sizes("dualarm-cell", self.sizes, [s.grasps.ungraspable for s in dict.fromkeys(self.station.values())])
        refuse_sizes("dualarm-cell", {"lid": self.sizes["lid"]}, [lambda k, s: covers(self.sizes["box"], s, "lid", "box")])
        if not 1 <= max(1, n_screws) <= 60:
            raise ValueError(f"dualarm-cell lays out at most 60 holes on the lid at L2, got {n_screws} screws")
        self.n_screws, self.arm = n_screws, arm
        mounts = L.mounts(arm)
        objects = {n: self.object_spec(n, n) for n in ("box", "lid", "screwdriver", "magazine")}
        objects["table"] = ObjectSpec("table", L.TABLE_SIZE)
        self.stands = L.stands(arm)                 # under the arms mounted higher (layout.MOUNT_RAISE)
        objects.update({n: ObjectSpec(n, size) for n, (size, _) in self.stands.items()})
        objects.update({f"screw_{i}": self.object_spec(f"screw_{i}", "screw") for i in range(n_screws)})
        self.engine = GeoEngine(mounts, objects, supports=FIXTURES)
        self.holes = L.HoleLayout.grid(max(1, n_screws), self.sizes["box"], self.sizes["lid"])
        self.nominal = L.nominal(self.sizes, n_screws)

    def object_spec(self, name: str, kind: str) -> ObjectSpec:
        """A body of the cell: of the shape the designer declares for its kind, else a box of
        the cell's size for it (tools and fixtures are the cell's)."""
        body = self.bodies.get(kind)
        return ObjectSpec(name, self.sizes[kind]) if body is None else ObjectSpec.of(name, body)

    def initial_state(self) -> GeoState:
        """Arms at ready, objects at their nominal poses, screws standing in the magazine."""
        poses = {n: make_T(rot_z(p.yaw), p.xyz) for n, p in self.nominal.items()}
        poses["table"] = make_T(None, L.TABLE_CENTER)
        poses.update({n: T for n, (_, T) in self.stands.items()})
        for i, p in enumerate(L.screw_slots(self.n_screws, self.sizes)):
            poses[f"screw_{i}"] = poses["magazine"] @ make_T(None, p)
        return self.engine.ready_state(poses)

    def describe(self, s: GeoState) -> dict:
        return self.engine.describe(s, fixed=(*FIXTURES, *self.stands))

    def simulation(self):
        """How the simulation engine runs this cell (setplan_sim.executor.SimSetup)."""
        from .sim import simulation_setup
        return simulation_setup(self.n_screws, self.sizes, self.arm, tuple(sorted(self.bodies.items())))

    def run(self, skill: str, b, outcome, s: GeoState) -> SkillResult:
        fn = getattr(self, "localize" if skill.startswith("localize") else skill, None)
        if fn is None:
            raise KeyError(f"the dual-arm cell has no geometric operator for skill {skill!r}")
        return fn(b, outcome, s)

    # ------------------------------------------------------------ operators
    def pick(self, b, outcome, s: GeoState) -> SkillResult:
        arm, obj, mode = _arm(b["arm"]), geo_name(b["object"].id), outcome.outputs["arm"]["grasp"]
        screws = [o for o in s.object_pose if o.startswith("screw_")]
        return self.engine.pick(s, arm, obj, mode, self.grasps(arm, obj, mode), support=screws)

    def pick_tool(self, b, outcome, s: GeoState) -> SkillResult:
        tool, arm = b["tool"].id, _arm(b["arm"])
        return self.engine.pick(s, arm, tool, "top", self.grasps(arm, tool, "top"))

    def grasps(self, arm: str, obj: str, mode: str):
        """`arm`'s grasps of `obj`: the frames its designer declares for its kind where it does
        (setplan.shapes.Solid.grasps), else its supplier's grasp knowledge (ArmSpec.grasps)."""
        body = self.bodies.get("screw" if obj.startswith("screw_") else obj)
        if body is not None and body.grasps:
            return declared_grasps(body, mode)
        dxs = {"box": (0.025, -0.025, 0.0)}.get(obj)
        return self.station[arm].grasps.grasps_for(obj, self.engine.world.objects[obj].size, mode, dxs=dxs)

    def handover_pairs(self, giver: str, taker: str, obj: str, giver_mode: str) -> list[Handover]:
        """Complementary grasps ("top" <-> "bottom") of the giver's and the taker's grippers,
        each arm's own, with the object upright in the air at HANDOVER_XYZ turned by four
        yaws; the hands take opposite ends (offsets of opposite sign), so that the fingers of
        one never overlap the other's."""
        size = self.engine.world.objects[obj].size
        taker_mode = "bottom" if giver_mode == "top" else "top"
        ends = (0.025, -0.025)
        gs = self.station[giver].grasps.grasps_for("box", size, giver_mode, obj, dxs=ends)
        ts = self.station[taker].grasps.grasps_for("box", size, taker_mode, obj, dxs=ends)
        return [Handover(make_T(rot_z(yaw), L.HANDOVER_XYZ), g, t) for yaw in HANDOVER_YAWS for g in gs for t in ts
                if np.sign(g.T_obj_tcp[0, 3]) != np.sign(t.T_obj_tcp[0, 3])]

    def place(self, b, outcome, s: GeoState) -> SkillResult:
        x, y = L.PLACE_XY
        obj = _held_id(b["arm"])
        z = L.TABLE_TOP + self.engine.world.objects[obj].size[2] / 2
        # the box is symmetric under a half turn
        return self.engine.place(s, _arm(b["arm"]), obj, [make_T(rot_z(yaw), (x, y, z)) for yaw in (0.0, np.pi)])

    def place_tool(self, b, outcome, s: GeoState) -> SkillResult:
        p = self.nominal["screwdriver"]
        targets = [make_T(rot_z(yaw), p.xyz) for yaw in (p.yaw, p.yaw + np.pi)]
        return self.engine.place(s, _arm(b["arm"]), _held_id(b["arm"]), targets, skill="place_tool")

    def handover(self, b, outcome, s: GeoState) -> SkillResult:
        giver, taker, obj = _arm(b["giver"]), _arm(b["taker"]), _held_id(b["giver"])
        mode = s.held[giver][1] if s.held.get(giver) else "top"
        pairs = self.handover_pairs(giver, taker, obj, mode)
        return self.engine.handover(s, giver, taker, obj, pairs, "bottom" if mode == "top" else "top")

    def localize(self, b, outcome, s: GeoState) -> SkillResult:
        return self.engine.view(s, b["camera"].get("mounted_on"), geo_name(b["target"].id))

    def pick_screw(self, b, outcome, s: GeoState) -> SkillResult:
        return pick_screw(self.engine, s, _arm(b["arm"]), geo_name(b["screw"].id))

    def assemble(self, b, outcome, s: GeoState) -> SkillResult:
        """Put the held box, opening down, onto the lid lying on the table; lift both.

        The box's +z face (the lid side) meets the lid, so the box is turned over: a box held
        "bottom" (hand on its bottom face) has the hand above it and can do this; "top" cannot.
        """
        eng, arm, box, lid = self.engine, _arm(b["arm"]), _held_id(b["arm"]), b["lid"].id
        h = s.held.get(arm)
        if not h or h[0] != box:
            return eng.fail("assemble", "precondition", arm, f"does not hold {box}", s)
        T_lid = T_from_pose(s.object_pose[lid])
        d = eng.world.objects[box].size[2] / 2 + eng.world.objects[lid].size[2] / 2
        T_tcp_box = T_from_pose(s.grasp[arm])
        why: Counter[str] = Counter()
        for yaw in (0.0, np.pi):
            T_box = T_lid @ make_T(rot_z(yaw)) @ make_T(rot_x(np.pi), (0, 0, 0)) @ make_T(None, (0, 0, -d))
            T_tcp = T_box @ np.linalg.inv(T_tcp_box)
            pairs = [(box, lid)] + [(lid, f) for f in FIXTURES]
            sc, _, al = eng.scene(s, [arm], pairs)
            q_t = eng.solve_ik(s, arm, T_tcp, sc, al)
            if q_t is None:
                why["no collision-free IK at the join pose"] += 1
                continue
            T_box_lid = np.linalg.inv(T_box) @ T_lid
            seat = {"kind": "seat", "when": "after", "child": lid, "parent": box, "T_parent_child": T_box_lid}
            lowered = eng.lower_onto(s, arm, q_t, T_tcp, "join", pairs, box, why, events=[seat])
            if lowered is None:
                continue
            s_t, t_tr, t_join = lowered
            s_j = eng.with_attached(s_t, lid, box, T_box_lid)
            r_l, t_l = eng._line(s_j, arm, make_T(None, (0, 0, APPROACH)) @ T_tcp, "lift", pairs)
            if not r_l.ok:
                why[f"lift: {r_l.reason}"] += 1
                continue
            return SkillResult(True, f"assembled {lid} onto {box}", [t_tr, t_join, t_l],
                               eng.with_arm(s_j, arm, r_l.path[-1]))
        return eng.fail("assemble", "join", arm, f"{box} held {h[1]!r}: {dict(why)}", s)

    def screw_poses(self, s: GeoState, driver: str, box: str) -> list[np.ndarray]:
        """Candidate box poses for screwing: upright-ish at SCREWING_XYZ, tilted towards the
        driver (the driver's tool reach ends about 0.7 m up), the current pose first."""
        side = np.sign(L.ARM_BASE_XYZ[driver][1]) or 1.0
        out = []
        T_now = T_from_pose(s.object_pose[box])
        if np.linalg.norm(T_now[:3, 3] - L.SCREWING_XYZ) < 0.01 and T_now[2, 2] > np.cos(np.radians(55)):
            out.append(T_now)
        for th in SCREW_TILTS_DEG:
            for yaw in (0.0, np.pi / 2, np.pi, -np.pi / 2):
                out.append(make_T(rot_x(-side * np.radians(th)) @ rot_z(yaw), L.SCREWING_XYZ))
        return out

    def screw(self, b, outcome, s: GeoState) -> SkillResult:
        """present (the holder brings the box "bottom" to SCREWING_XYZ), then the screwdriver
        supplier's drive (transfer, insert, retreat) into the hole. Where the driver's arm
        stands in the way of every screwing pose, it first steps aside to its ready posture
        (with the tool; "aside") and the box is presented from there."""
        eng, driver, holder = self.engine, _arm(b["driver"]), _arm(b["holder"])
        screw, hole = geo_name(b["screw"].id), b["screw"]["hole"] - 1
        hh = s.held.get(holder)
        if not hh or hh[1] != "bottom":
            return eng.fail("screw", "precondition", holder, "must hold the box 'bottom'", s)
        if not 0 <= hole < len(self.holes.positions):
            return eng.fail("screw", "precondition", driver, f"hole {hole} not in the layout", s)
        why: Counter[str] = Counter()
        in_the_way: set[str] = set()
        r = self._present_and_drive(s, driver, holder, screw, hh[0], hole, (), why, in_the_way)
        if r is None and driver in in_the_way:
            q_ready = eng.kin[driver].q_ready
            r = self._present_and_drive(eng.with_arm(s, driver, q_ready), driver, holder, screw, hh[0], hole,
                                        ((s, driver, q_ready, "aside"),), why, set())
            if r is not None:
                r = replace(r, reason=f"{r.reason} ({driver} stepped aside)")
        if r is not None:
            return r
        return eng.fail("screw", "insert", f"{driver}/{holder}", f"{screw} hole {hole}: {dict(why)}", s)

    def _present_and_drive(self, s: GeoState, driver: str, holder: str, screw: str, box: str, hole: int,
                           first: tuple, why: Counter, in_the_way: set[str]) -> SkillResult | None:
        """One pass over the screwing poses from `s` (reached by the motions `first`, which
        run before the present); None with the reasons in `why` and the arms blocking a pose
        in `in_the_way`."""
        eng = self.engine
        T_tcp_box = T_from_pose(s.grasp[holder])
        for T_box in self.screw_poses(s, driver, box):
            before, s1 = first, s
            if not np.allclose(T_box, T_from_pose(s.object_pose[box]), atol=1e-6):
                T_tcp = T_box @ np.linalg.inv(T_tcp_box)
                sc_h, _, al_h = eng.scene(s, [holder])
                q_h = eng.solve_ik(s, holder, T_tcp, sc_h, al_h)
                if q_h is None:
                    why["holder: no collision-free IK at the screwing pose"] += 1
                    in_the_way.update(eng.in_the_way(s, holder, T_tcp, sc_h)[1])
                    continue
                s1 = eng.with_arm(s, holder, q_h)
                before = (*first, (s, holder, q_h, "present"))
            r = drive_screw(eng, s1, driver, screw, box, self.holes.positions[hole], before, why)
            if r is not None:
                return r
        return None


def arm_spec(services, arms: str = L.DEFAULT_ARMS) -> tuple[ArmSpec, ...]:
    """The arm models this cell mounts, (left, right), from the services the kernel composed:
    `arms` names them ("ur5,panda"; a model's full name or a dash-separated part of it). A
    model no loaded supplier registers is a LookupError naming the installed ones."""
    names = [a.strip() for a in str(arms).split(",")]
    if len(names) != len(L.ARM_NAMES) or not all(names):
        raise ValueError(f"cell 'dualarm-cell' parameter 'arms': {arms!r} must name {len(L.ARM_NAMES)} arm models "
                         f"({', '.join(L.ARM_NAMES)}), e.g. ur5,panda")
    return tuple(arm_from(services, n, needed_by=ARMS_NEEDED_BY) for n in names)


@lru_cache(maxsize=4)
def geometry(n_screws: int, sizes: tuple, arm: ArmSpec, bodies: tuple = ()) -> DualArmGeometry:
    """One geometric model per screw count, part sizes, arm model and part bodies per process
    (IK, world, cache)."""
    return DualArmGeometry(n_screws, sizes, arm, bodies)
