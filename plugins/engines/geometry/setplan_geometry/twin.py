"""The geometric level's operators: every discrete skill again, refined by a cell's geometry.

The geometric world is one top-level instance ("world", base Geometry) whose `geo` role holds
the immutable GeoState together with the cell's geometric model (any object with an `engine`
(GeoEngine) and `run(skill, binding, outcome, state) -> SkillResult`). `geometric_twin(op)`
turns a discrete operator into its geometric twin: same roles plus the world, same discrete
effect (so its outputs meet the discrete step's pinned outputs), and the cell's model finds
the IK solutions and collision-free motions. No solution raises OperatorFailure: a failed
refinement the planner backtracks on. Suppliers register twins of their skills, cells of
theirs; which cell refines them is decided by the world instance the cell put in the state.
"""
from __future__ import annotations

from dataclasses import replace

from setplan import (
    BLACK_BOX,
    InputRole,
    Instance,
    Operator,
    OperatorFailure,
    Outcome,
    OutputRole,
)

from .level import GEOMETRY, LEVEL, WORLD
from .network import NetworkMemory, network

__all__ = ["GEOMETRY", "LEVEL", "WORLD", "GeoHandle", "describe", "geometric_twin", "register_twins",
           "skill_result", "world_instance"]


class GeoHandle:
    """A hashable wrapper so the geometric state (and its cell's model) can live in a role.

    It also carries what one run's geometric search knows beyond the state: the run's
    `memory` (network.NetworkMemory, shared by every handle derived from the run's world) and,
    on a reach step's output, the `rest` of the skill that reach computed (the SkillResult of
    its contact phases, which the skill's contact step takes instead of computing it again)."""

    __slots__ = ("_key", "memory", "model", "rest", "state")

    def __init__(self, state, model, salt: int = 0, memory: NetworkMemory | None = None, rest=None) -> None:
        self.state, self.model = state, model
        self.memory = memory if memory is not None else NetworkMemory()
        self.rest = rest
        # the geometric level's steps salt their handles: each step's record (engine.results)
        # is its own, also where two steps end in the same geometric state
        self._key = state.key() if not salt else (state.key(), salt)

    def with_state(self, state, salt: int = 0, rest=None) -> GeoHandle:
        """The handle of a later state of the same run (its memory; `rest`: see the class)."""
        return GeoHandle(state, self.model, salt, self.memory, rest)

    def deferral(self, pool):
        """Searched motions planned by `pool`'s processes while the planner goes on
        (deferral.py), for setplan.planning.parallel."""
        from .deferral import Deferral
        return Deferral(self.model.engine, pool, self.memory)

    def __hash__(self) -> int:
        return hash(self._key)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, GeoHandle) and self._key == other._key

    def __repr__(self) -> str:
        return "GeoState(...)"


def world_instance(model, state, **roles) -> Instance:
    """The world instance a cell puts into its initial state (roles: e.g. the cell's name)."""
    return Instance(GEOMETRY, "world", {"geo": GeoHandle(state, model), **roles})


def skill_result(world: Instance):
    """The SkillResult (trajectories with the worlds they run in) that produced this world
    instance's geometric state, or None (e.g. the initial world). Tests re-check them."""
    h = world["geo"]
    return h.model.engine.results.get(h._key)


def describe(world: Instance) -> dict:
    """The world instance's scene as JSON (see GeoEngine.describe): arms, objects, what is held.
    Objects of a noise-sampled initial world (nothing localized yet) stand at their sampled
    (true) poses, not at the planner's priors."""
    h = world["geo"]
    state = h.state
    truth = world.get("truth")
    if truth is not None and truth.poses and not world.get("looks"):
        from dataclasses import replace as _replace
        state = _replace(state, object_pose={**state.object_pose, **dict(truth.poses)})
    fn = getattr(h.model, "describe", None)
    return fn(state) if fn is not None else h.model.engine.describe(state)


def geometric_twin(l1: Operator, level: str = LEVEL) -> Operator:
    """The geometric black box of a discrete skill: same roles plus the geometric world."""
    def implementation(binding, ctx, _l1=l1):
        from .state import trajectory_json  # geometry loads only when L2 runs
        world = binding["world"]
        discrete = {k: v for k, v in binding.items() if k != "world"}
        result = _l1.implementation(discrete, ctx)
        outcome = result if isinstance(result, Outcome) else Outcome(dict(result))
        handle = world["geo"]
        eng = handle.model.engine
        eng.refuted = None
        try:
            geo = handle.model.run(_l1.name, discrete, outcome, handle.state)
            detail = geo.detail if geo.detail is not None else eng.refuted
        finally:
            eng.refuted = None
        if not geo.ok:
            raise OperatorFailure(f"{_l1.name} ({level}): {geo.reason}", detail=detail)
        outputs = dict(outcome.outputs)
        new = handle.with_state(geo.state)
        handle.model.engine.results[new._key] = geo     # for re-checks: skill_result()
        outputs["world"] = world.with_roles(geo=new)
        return Outcome(outputs, outcome.removed, {"trajectories": [trajectory_json(t) for t in geo.trajectories],
                                                  "geometry": geo.reason})
    return replace(l1, level=level, kind=BLACK_BOX, implementation=implementation,
                   inputs=tuple(l1.inputs) + (InputRole("world", WORLD),),
                   outputs=tuple(l1.outputs) + (OutputRole("world", WORLD),),
                   description=f"{l1.description} (collision-free motions)", origin="")


def register_twins(register, operators, **scope) -> None:
    """Register the geometric operators of each discrete operator, its network (network.py:
    `X.reach`, the free-space motion for a choice of candidate, and `X`, the contact phases),
    and the Geometry base they use; `scope` (e.g. cell=NAME) is passed on to register.operator."""
    register.base(GEOMETRY, "a cell's geometric world state (joint configurations, poses)")
    for op in operators:
        for geo in network(op):
            register.operator(geo, **scope)
