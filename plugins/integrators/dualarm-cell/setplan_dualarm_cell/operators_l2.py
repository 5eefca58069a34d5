"""The geometric level L2: each L1 skill again, now as a black box that must find IK
solutions and collision-free motions (pinocchio, placo, python-fcl, OMPL).

The geometric world is one top-level instance ("world", base Geometry) whose value is the
immutable GeoState; an L2 operator reads and replaces it, and applies the same discrete
effect as its L1 twin, so its outputs meet the L1 step's pinned outputs. No IK solution or
no path raises OperatorFailure: a failed refinement the planner backtracks on.
"""
from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

from setplan import BLACK_BOX, Composite, InputRole, Instance, Operator, OperatorFailure, Outcome, OutputRole

from . import layout as L

GEOMETRY = "Geometry"
WORLD = Composite(GEOMETRY, {}, ids=["world"], name="GeometricWorld")
LEVEL = "L2"


class GeoHandle:
    """A hashable wrapper so the geometric state can live in an instance role."""

    __slots__ = ("state", "_key")

    def __init__(self, state) -> None:
        self.state = state
        self._key = state.key()

    def __hash__(self) -> int:
        return hash(self._key)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, GeoHandle) and self._key == other._key

    def __repr__(self) -> str:
        return "GeoState(...)"


@lru_cache(maxsize=4)
def engine(n_screws: int):
    from .geometry.skills import GeoSkills
    return GeoSkills(n_screws=n_screws)


def skill_result(world: Instance):
    """The SkillResult (trajectories with the worlds they run in) that produced this world
    instance's geometric state, or None (e.g. the initial world). Tests re-check them."""
    return engine(world["screws"]).results.get(world["geo"]._key)


def world_instance(n_screws: int) -> Instance:
    from .geometry.skills import initial_state
    return Instance(GEOMETRY, "world", {"geo": GeoHandle(initial_state(n_screws)), "screws": n_screws})


def geo_name(ident: str, state) -> str:
    """The geometric model's name of a planning instance (screws are numbered from 0 there)."""
    if ident.startswith("screw_"):
        return f"screw_{int(ident.split('_')[1]) - 1}"
    return ident


def _held_id(arm: Instance) -> str:
    if arm.get("holds"):
        return arm["holds"][0].id
    return arm["tool"][0].id


def _call(skill: str, b, world: Instance, outcome: Outcome):
    geo, eng = world["geo"].state, engine(world["screws"])
    if skill == "pick":
        mode = outcome.outputs["arm"]["grasp"]
        return eng.pick(geo, b["arm"].id, geo_name(b["object"].id, geo), mode)
    if skill == "pick_tool":
        return eng.pick(geo, b["arm"].id, b["tool"].id, "top")
    if skill == "place":
        x, y, z = L.PLACE_XYZ
        return eng.place(geo, b["arm"].id, _held_id(b["arm"]), (x, y, z, 0.0))
    if skill == "place_tool":
        p = L.NOMINAL["screwdriver"]
        return eng.place(geo, b["arm"].id, _held_id(b["arm"]), (*p.xyz, p.yaw))
    if skill == "handover":
        return eng.handover(geo, b["giver"].id, b["taker"].id, _held_id(b["giver"]))
    if skill == "assemble":
        return eng.assemble(geo, b["arm"].id, _held_id(b["arm"]), b["lid"].id)
    if skill == "pick_screw":
        return eng.pick_screw(geo, b["arm"].id, geo_name(b["screw"].id, geo))
    if skill == "screw":
        return eng.screw(geo, b["driver"].id, b["holder"].id, geo_name(b["screw"].id, geo), b["screw"]["hole"] - 1)
    if skill.startswith("localize"):
        arm = b["camera"].get("mounted_on")
        return eng.localize_view(geo, arm, geo_name(b["target"].id, geo))
    raise KeyError(skill)


def _trajectories_json(result) -> list[dict]:
    return [{"arm": t.arm, "phase": t.phase, "q": [[round(float(v), 5) for v in row] for row in t.q]}
            for t in result.trajectories]


def geometric_twin(l1: Operator) -> Operator:
    """The L2 black box of an L1 skill: same roles plus the geometric world."""
    def implementation(binding, ctx, _l1=l1):
        world = binding["world"]
        discrete = {k: v for k, v in binding.items() if k != "world"}
        result = _l1.implementation(discrete, ctx)
        outcome = result if isinstance(result, Outcome) else Outcome(dict(result))
        geo = _call(_l1.name, discrete, world, outcome)
        if not geo.ok:
            raise OperatorFailure(f"{_l1.name} (L2): {geo.reason}")
        outputs = dict(outcome.outputs)
        handle = GeoHandle(geo.state)
        engine(world["screws"]).results[handle._key] = geo     # for re-checks: skill_result()
        outputs["world"] = world.with_roles(geo=handle)
        return Outcome(outputs, outcome.removed, {"trajectories": _trajectories_json(geo),
                                                  "geometry": geo.reason})
    return replace(l1, level=LEVEL, kind=BLACK_BOX, implementation=implementation,
                   inputs=tuple(l1.inputs) + (InputRole("world", WORLD),),
                   outputs=tuple(l1.outputs) + (OutputRole("world", WORLD),),
                   description=f"{l1.description} (collision-free motions)", origin="")
