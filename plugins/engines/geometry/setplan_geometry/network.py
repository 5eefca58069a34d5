"""The geometric level's own operators: each discrete skill refines into a small network.

For a discrete skill X the geometric level has two operators (paper, section 3.3: an abstract
step becomes a sub-problem of more detailed operators):
- `X.reach` (parameters `choice`, `via`): the free-space motion (transit with an empty hand,
  transfer with a load, the give of a handover, the present of a workpiece, the move to a view
  pose) to where the skill's contact phases start, for the choice-th candidate of the skill's
  first candidate set (grasp, placement pose, handover pose, view pose), as one straight joint
  line; or, with `via`, the first straight segment of a planned motion there (to a via point,
  from where the search tries again). The cell's geometric model orders the candidates; the
  engine's skills honour the choice (`GeoEngine.choose`, `GeoEngine.direct_first`).
- `X`: the contact phases from there (approach, grasp and lift; lower, release and retreat;
  take; insert ...) with the same choice, and the skill's discrete effect. Without a reach it
  applies only where no free-space motion is needed: a camera that already sees its target.
The planner searches these networks (another choice when one fails: backtracking inside L2)
before a failure goes up to the discrete level. Localize steps reveal the sampled world's
poses through the localizer's error model (sampling.py).
"""
from __future__ import annotations

import math
from dataclasses import replace

from setplan import BLACK_BOX, InputRole, Operator, OperatorFailure, Outcome, OutputRole

from .level import LEVEL, WORLD

try:                                  # the planner's serial of the sub-problem a step serves
    from setplan.planning.parallel import SUBPROBLEM
except ImportError:                   # an older kernel: no sub-problem boundaries
    SUBPROBLEM = "setplan.subproblem"

REACH = "reach"
MAX_CHOICES = 8                  # candidates tried per skill (the cell orders them)
FREE_PHASES = frozenset({"approach", "transfer", "give", "present", "view", "take_approach", "via", "aside"})
VIEW_HALF_ANGLE = math.radians(35.0)   # a wrist camera sees its target within this cone
VIEW_RANGE = (0.10, 0.60)            # [m] and at this distance
STILL = 1e-3                         # [rad] a motion shorter than this is no motion


class NetworkMemory:
    """What one run's geometric search learned about its skills from running them: which
    candidate set a skill's choice selects (None: the skill has no choice), whether it
    localizes, and which (state, skill, binding, choice) fail before any motion (no via point
    helps them) in which sub-problem (GeoEngine.subproblem: what a run finds depends on the
    sub-problem's history). The world instance a cell makes for a run owns one (its GeoHandle passes it
    on to every handle derived from it), so two domains or runs in one process never share it.
    A reach's rest of the skill travels with the reach's own output handle (`GeoHandle.rest`)."""

    __slots__ = ("hopeless", "kind", "views")

    def __init__(self) -> None:
        self.kind: dict[str, str | None] = {}
        self.views: dict[str, bool] = {}
        self.hopeless: set = set()


def _ids(discrete) -> tuple:
    return tuple(sorted((r, i.id) for r, i in discrete.items()))


def _discrete_outcome(l1: Operator, discrete, ctx) -> Outcome:
    result = l1.implementation(discrete, ctx)
    if result is None:
        raise OperatorFailure(f"{l1.name}: implementation returned no outputs")
    return result if isinstance(result, Outcome) else Outcome(dict(result))


def _enter(handle, ctx) -> None:
    """The engine's history (recent IK solutions, via points) belongs to one sub-problem of
    the planner: dropped where the step serves another one than the last (GeoEngine.
    begin_subproblem), so that a sub-problem's answer does not depend on what came before."""
    key = ctx.services.get(SUBPROBLEM) if ctx.services else None
    eng = handle.model.engine
    if key is not None and key != getattr(eng, "subproblem", None):
        eng.begin_subproblem(key)


def _run(handle, skill: str, discrete, outcome, state, choice, direct: bool = False, replay: bool = False,
         path_first: bool = False):
    """The cell's geometric model runs `skill` with the engine restricted to `choice`
    ((kind or None, index) or None) and, where `direct`, its first motion to a straight joint
    line (or, where `path_first`, a motion whose path the caller takes now: never deferred,
    deferral.py); returns (SkillResult, the resolved choice). Every successful run is recorded
    (GeoEngine.skill_runs); a validator's `replay` of the same run checks that record's
    trajectories (recheck.py) instead of planning them again."""
    eng = handle.model.engine
    run_key = (state.key(), skill, _ids(discrete), choice, direct)
    if replay:
        done = eng.skill_runs.get(run_key)
        if done is not None:
            from .recheck import recheck
            problem = recheck(eng, state, done[0])
            if problem:
                raise OperatorFailure(f"{skill} ({LEVEL}): the planned trajectories do not hold: {problem}")
            return done
    before = getattr(eng, "choice", None)
    eng.choice, eng.direct_first, eng.path_first = choice, direct, path_first
    eng.refuted = None
    try:
        geo = handle.model.run(skill, discrete, outcome, state)
        resolved = eng.choice
        untouched = eng.direct_first       # the run ended before its first motion
        if not geo.ok and geo.detail is None and eng.refuted is not None:
            geo = replace(geo, detail=eng.refuted)
    finally:
        eng.choice, eng.direct_first, eng.path_first, eng.refuted = before, False, False, None
    memory = handle.memory
    if direct and untouched and not geo.ok and choice is not None:
        # within the sub-problem only: the run's answer depends on the sub-problem's history
        memory.hopeless.add((eng.subproblem, state.key(), skill, _ids(discrete), choice[1]))
    if choice is not None:
        memory.kind.setdefault(skill, resolved[0] if resolved else None)
    memory.views[skill] = any(e.get("kind") == "localize" for t in geo.trajectories for e in t.events) \
        or memory.views.get(skill, False)
    if geo.ok:
        eng.skill_runs[run_key] = (geo, resolved)
    return geo, resolved


def _moves(t) -> bool:
    import numpy as np
    return t.phase in FREE_PHASES and len(t.q) > 1 and float(np.abs(t.q[-1] - t.q[0]).max()) > STILL


def sees(engine, s, arm: str, obj: str) -> bool:
    """Whether the camera on `arm`'s tool axis sees `obj` (its believed pose) from where the
    arm is: within VIEW_HALF_ANGLE of the optical axis and VIEW_RANGE away."""
    import numpy as np
    T = engine.tcp(s, arm)
    d = np.asarray(s.object_pose[obj][0], float) - T[:3, 3]
    dist = float(np.linalg.norm(d))
    if not VIEW_RANGE[0] <= dist <= VIEW_RANGE[1]:
        return False
    return float(np.dot(d / dist, T[:3, 2])) >= np.cos(VIEW_HALF_ANGLE)


def _looker(handle, discrete, state) -> tuple[str, str] | None:
    """(arm, object) of a localizing skill's binding: the arm a bound camera is mounted on,
    and the bound instance that is an object of the geometric state."""
    arm = next((v.get("mounted_on") for v in discrete.values() if v.get("mounted_on") in state.arm_q), None)
    obj = next((v.id for v in discrete.values() if v.id in state.object_pose), None)
    return (arm, obj) if arm and obj else None


def _still_view(handle, state, arm: str, obj: str):
    """A localize with no motion: the camera already sees the object."""
    import numpy as np

    from .state import SkillResult, Trajectory
    eng = handle.model.engine
    q = np.asarray(state.arm_q[arm], float)
    ev = ({"kind": "localize", "when": "before", "object": obj, "arm": arm},)
    t = Trajectory(arm, "view", np.stack([q, q]), None, eng.snapshot(state), (arm,), frozenset(), ev)
    return SkillResult(True, f"{obj} in view", [t], state)


def _in_view(handle, geo, state):
    """The skill's result reduced to no motion when every object it localizes is already in
    view of the arm that would move; else None."""
    import numpy as np

    from .state import SkillResult
    eng = handle.model.engine
    looks = [(e.get("arm"), e.get("object")) for t in geo.trajectories for e in t.events if e.get("kind") == "localize"]
    if not looks or not all(a in state.arm_q and o in state.object_pose and sees(eng, state, a, o) for a, o in looks):
        return None
    t0 = geo.trajectories[0]
    q = np.asarray(state.arm_q[t0.arm], float)
    still = replace(t0, q=np.stack([q, q]), phase="view", snapshot=eng.snapshot(state))
    return SkillResult(True, f"{', '.join(o for _, o in looks)} in view", [still], state)


def _revealed(world, geo, state):
    """The state after the skill's localize events: the sampled poses, seen with the
    localizer's error (sampling.reveal); the world's count of estimates goes up."""
    from .sampling import reveal
    truth, looks = world.get("truth"), int(world.get("looks") or 0)
    carried = dict(world.get("carried") or ())
    for t in geo.trajectories:
        for e in t.events:
            if e.get("kind") == "localize" and truth is not None:
                state = reveal(state, truth, e["object"], carried, looks)
                looks += 1
    return state, looks


def reach_operator(l1: Operator, level: str = LEVEL) -> Operator:
    """`X.reach`: the free-space motion that starts skill X for one choice of candidate."""
    name = f"{l1.name}.{REACH}"

    def precondition(b, s, _l1=l1):
        if b["world"].get("stage") is not None:
            return False
        discrete = {k: v for k, v in b.items() if k != "world"}
        return _l1.precondition is None or _l1.precondition(discrete, s)

    def parameters(b, s, _l1=l1):
        kind = b["world"]["geo"].memory.kind.get(_l1.name, "?")
        n = 1 if kind is None else MAX_CHOICES
        # per candidate: straight there, else to the first via point of a planned motion
        return ({"choice": k, "via": via} for k in range(n) for via in (False, True))

    def implementation(binding, ctx, _l1=l1):
        import numpy as np

        from .state import SkillResult, trajectory_json
        world = binding["world"]
        discrete = {k: v for k, v in binding.items() if k != "world"}
        k, via = int(ctx.params.get("choice", 0)), bool(ctx.params.get("via", False))
        h = world["geo"]
        _enter(h, ctx)
        if k > 0 and h.memory.kind.get(_l1.name, "?") is None:
            raise OperatorFailure(f"{name} ({level}): the skill has no other candidate")
        if via and (h.model.engine.subproblem, h.state.key(), _l1.name, _ids(discrete), k) in h.memory.hopeless:
            raise OperatorFailure(f"{name} ({level}) choice {k}: fails before any motion (no via helps)")
        geo, resolved = _run(h, _l1.name, discrete, _discrete_outcome(_l1, discrete, ctx), h.state, (None, k),
                             direct=not via, replay=ctx.replay, path_first=via)
        if not geo.ok:
            raise OperatorFailure(f"{name} ({level}) choice {k}{' via' if via else ''}: {geo.reason}",
                                  detail=geo.detail)
        t = geo.trajectories[0]
        if via and not _moves(t):
            raise OperatorFailure(f"{name} ({level}): the skill starts where the arm is (no via needed)")
        eng = h.model.engine
        if via:                 # only the first straight segment of the planned motion
            if len(t.q) <= 2:
                raise OperatorFailure(f"{name} ({level}) choice {k}: a straight joint line reaches it (no via)")
            t = replace(t, q=np.asarray(t.q[:2]), phase="via")
        s1 = eng.with_arm(h.state, t.arm, t.q[-1])
        rest = None             # the skill's contact phases: the contact step's, carried by this step's world
        if not via:
            after = list(geo.trajectories[1:])
            if t.events:    # what happens around the motion (a localize) belongs to the skill's step
                q = np.asarray(t.q[-1], float)
                after.insert(0, replace(t, q=np.stack([q, q]), events=tuple(dict(e, when="before") for e in t.events)))
                t = replace(t, events=())
            rest = replace(geo, trajectories=after)
        new = h.with_state(s1, eng.next_step(), rest=rest)   # its own record: another step may end in this state
        eng.results[new._key] = SkillResult(True, f"{t.phase} for {geo.reason}", [t], s1)
        stage = None if via else (_l1.name, _ids(discrete), resolved[0] if resolved else None, k)
        out = world.with_roles(geo=new, stage=stage)
        return Outcome({"world": out}, (), {"trajectories": [trajectory_json(t)],
                                            "geometry": f"{t.phase} ({t.arm}) for: {geo.reason}"})

    inputs = tuple(replace(r, consumed=False) for r in l1.inputs) + (InputRole("world", WORLD),)
    return Operator(name, level, inputs, (OutputRole("world", WORLD),), implementation, cost=1.0,
                    kind=BLACK_BOX, precondition=precondition, parameters=parameters,
                    description=f"free-space motion that starts {l1.name} (a choice of candidate)")


def final_operator(l1: Operator, level: str = LEVEL) -> Operator:
    """`X` at the geometric level: the skill's contact phases after its reach (same choice)."""
    def precondition(b, s, _l1=l1):
        stage = b["world"].get("stage")
        if stage is None:       # without a reach: only a skill that may need no motion (a view)
            return b["world"]["geo"].memory.views.get(_l1.name, True)
        discrete = {k: v for k, v in b.items() if k != "world"}
        return stage[0] == _l1.name and stage[1] == _ids(discrete)

    def implementation(binding, ctx, _l1=l1):
        from .state import trajectory_json
        world = binding["world"]
        discrete = {k: v for k, v in binding.items() if k != "world"}
        outcome = _discrete_outcome(_l1, discrete, ctx)
        h = world["geo"]
        _enter(h, ctx)
        stage = world.get("stage")
        if stage is not None:
            geo = h.rest     # the reach's run of the whole skill; recomputed where a step came between
            if geo is None:
                geo, _ = _run(h, _l1.name, discrete, outcome, h.state, (stage[2], stage[3]) if stage[2] else None,
                              replay=ctx.replay)
        else:
            looker = _looker(h, discrete, h.state) if h.memory.views.get(_l1.name) else None
            if looker is not None:
                if not sees(h.model.engine, h.state, *looker):
                    raise OperatorFailure(f"{_l1.name} ({level}): {looker[1]} not in view, needs its reach first")
                geo = _still_view(h, h.state, *looker)
            else:
                # a probe where the run has not yet seen whether the skill views (memory.views):
                # what it teaches the engine is undone, so that a process that probed earlier
                # (another sub-problem) and one that probes now go on alike
                eng = h.model.engine
                probe = _l1.name not in h.memory.views and not ctx.replay
                taught = eng.history() if probe else None
                geo, _ = _run(h, _l1.name, discrete, outcome, h.state, None, replay=ctx.replay)
                if geo.ok and geo.trajectories and _moves(geo.trajectories[0]):
                    geo = _in_view(h, geo, h.state)
                if taught is not None:
                    eng.restore(taught)
                if geo is None:
                    raise OperatorFailure(f"{_l1.name} ({level}): needs its reach first")
        if not geo.ok:
            raise OperatorFailure(f"{_l1.name} ({level}): {geo.reason}", detail=geo.detail)
        state, looks = _revealed(world, geo, geo.state)
        new = h.with_state(state, h.model.engine.next_step())
        h.model.engine.results[new._key] = replace(geo, state=state) if state is not geo.state else geo
        outputs = dict(outcome.outputs)
        outputs["world"] = world.with_roles(geo=new, stage=None, looks=looks)
        return Outcome(outputs, outcome.removed, {"trajectories": [trajectory_json(t) for t in geo.trajectories],
                                                  "geometry": geo.reason})

    return replace(l1, level=level, kind=BLACK_BOX, implementation=implementation,
                   precondition=_and(l1.precondition, precondition), parameters=l1.parameters,
                   inputs=tuple(l1.inputs) + (InputRole("world", WORLD),),
                   outputs=tuple(l1.outputs) + (OutputRole("world", WORLD),),
                   description=f"{l1.description} (contact phases after its reach)", origin="")


def _and(base, extra):
    if base is None:
        return extra

    def both(b, s):
        discrete = {k: v for k, v in b.items() if k != "world"}
        return base(discrete, s) and extra(b, s)
    return both


def network(l1: Operator, level: str = LEVEL) -> list[Operator]:
    """The geometric operators that refine the discrete skill `l1`: its reach and itself."""
    return [reach_operator(l1, level), final_operator(l1, level)]
