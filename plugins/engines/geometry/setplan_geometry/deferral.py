"""Motions planned in other processes while the planner goes on (core: setplan.planning.parallel).

Why: a searched motion (via points, then RRTConnect) is a third of the geometric level's time,
and what the planner does next depends only on whether it is found - not on its path, since a
skill's end state is where its motion ends, not how it gets there. So while deferring, the
engine answers such a query at once as found and hands it to a pool of processes as a job; the
path arrives later and is put into the trajectories that wait for it. What the engine answers
itself (a start or goal in collision, a straight joint line, anything cached) stays as it is.
At the end `settle()` waits for every job: where all were found, the plan is the plan of one
process, query for query; where one was not, the assumption was wrong and the planner plans
again in one process (`discard()` first), so the answer is the same either way.

A job is a function of its query alone (the world around the moving arms, the two joint
vectors, the via points, the run's seed): `solve_job` builds its scene from the query's
snapshot in whichever process runs it. Via points learned from an earlier searched motion of
the same phase (GeoEngine.experience) are that motion's path: a `Ref` to its job until it is
known; jobs of one phase go to one process in order, or wait for each other on Dask.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np

from .cache import make_key
from .motion import NO_STRAIGHT, MotionResult, plan, segment_states
from .world import ArmsModel, CollisionWorld, WorldSnapshot, surroundings

_WORLDS: dict[str, CollisionWorld] = {}     # world key -> the world jobs run in (this process's)
LINE_SHARE = 3          # a straight line's states checked at once: one in this many (the coarsest)


@dataclass(frozen=True)
class Ref:
    """An experience entry whose path is a job's answer, not known yet."""

    job: int


@dataclass
class MotionJob:
    """One searched motion query: everything its answer depends on."""

    snapshot: WorldSnapshot
    moving: tuple[str, ...]
    allowed: frozenset
    q0: np.ndarray
    q1: np.ndarray
    vias: list                  # candidate via lists: [arrays...] or [Ref]
    seed: int
    plan_time: float
    try_time: float
    max_checks: int | None
    try_checks: int | None


def solve_job(world_key: str, recipe, job: MotionJob, *known: MotionResult | None):
    """The answer to a job (a MotionResult) with the verdicts of the states its path runs
    through (so that the validator's re-check in the planner's process finds them); `known`:
    the answers of the jobs its Refs name, in the order they appear."""
    world = _world(world_key, recipe)
    vias = resolve_vias(job.vias, dict(zip(refs(job.vias), known)).get)
    scene = world.scene(job.snapshot, job.moving, job.allowed)
    r = plan(scene, job.q0, job.q1, job.plan_time, job.seed, vias=vias, try_time=job.try_time,
             max_checks=job.max_checks, try_checks=job.try_checks, searched=True)   # the engine tried `direct`
    verdicts: dict[bytes, bool] = {}
    if r.ok:
        memo = scene._memo
        for a, b in zip(r.path[:-1], r.path[1:]):
            for q in segment_states(a, b):
                k = q.tobytes()
                if k in memo:
                    verdicts[k] = memo[k]
    return r, verdicts


@dataclass
class LineJob:
    """The rest of a straight joint line's check: its states after the first `done` (in the
    coarse-to-fine order `segment_valid` checks them), which the engine checked itself."""

    snapshot: WorldSnapshot
    moving: tuple[str, ...]
    allowed: frozenset
    q0: np.ndarray
    q1: np.ndarray
    done: int


def check_line(world_key: str, recipe, job: LineJob):
    """Whether the rest of a straight joint line is free (a MotionResult), with the verdicts."""
    world = _world(world_key, recipe)
    scene = world.scene(job.snapshot, job.moving, job.allowed)
    verdicts: dict[bytes, bool] = {}
    ok = True
    for q in list(segment_states(job.q0, job.q1))[job.done:]:
        v = verdicts[q.tobytes()] = scene.valid(q)
        if not v:
            ok = False
            break
    r = MotionResult(ok, np.stack([job.q0, job.q1]) if ok else None,
                     "straight line" if ok else "the straight joint line collides between the states checked first",
                     straight=ok)
    return r, verdicts


def _world(world_key: str, recipe) -> CollisionWorld:
    world = _WORLDS.get(world_key)
    if world is None:               # a Dask worker: the world is built once, from its recipe
        arms, objects, margin = recipe
        world = _WORLDS[world_key] = CollisionWorld(ArmsModel(arms), objects, margin)
    return world


try:                                  # the kernel's: the planner catches it (setplan.planning.parallel)
    from setplan.planning.parallel import NotAsAssumed
except ImportError:                   # an older kernel
    class NotAsAssumed(BaseException):  # type: ignore[no-redef]
        """An answer came back otherwise than assumed."""


def resolve_vias(vias: list, answer_of) -> list:
    """The via lists with every `Ref` replaced by its job's interior waypoints (`answer_of(job)`,
    a MotionResult or None), as the engine would have remembered them; a job that found no
    searched path names nothing."""
    out = []
    for via in vias:
        if via and isinstance(via[0], Ref):
            r = answer_of(via[0].job)
            if r is not None and r.ok and r.path is not None and len(r.path) >= 3:
                out.append(list(np.array(r.path[1:-1])))
        else:
            out.append(via)
    return out


def refs(vias: list) -> list[int]:
    """The jobs a via list names, in order."""
    return [v[0].job for v in vias if v and isinstance(v[0], Ref)]


class Deferral:
    """The engine's side of deferred motions while a pool of processes plans them (the pool:
    setplan.planning.parallel's `submit(fn, args, deps, route)`, `poll()`, `wait()`,
    `share(obj)`; its ids are the pool's, the jobs here are numbered 1, 2, ... in order)."""

    _keys = itertools.count(1)

    def __init__(self, engine, pool, memory=None) -> None:
        self.engine, self.pool, self.memory = engine, pool, memory
        self.world_key = f"{id(engine.world)}-{next(self._keys)}"
        self.lines: dict[Any, MotionResult] = {}        # a straight line's answer, kept across attempts
        self.split_lines = True         # until a line passes its first quarter and collides after it
        self.counts = {"deferred": 0, "answered_here": 0, "not_as_assumed": 0}
        self._recipe = None
        self._salt_at_start: int | None = None
        self._attempt()

    def _attempt(self) -> None:
        """What one planning attempt sends and gets (a later one starts anew, the answers kept
        where they are pure: the engine's cache, `lines`, the world's verdicts)."""
        self.specs: dict[int, tuple[Any, Any, list[int], Any]] = {}    # job -> (fn, query, jobs it names, key)
        self.by_pid: dict[Any, int] = {}
        self.by_key: dict[Any, int] = {}                # a query's key -> its job (asked twice, sent once)
        self.waiting: dict[int, list] = {}              # job -> trajectories whose path it is
        self.answers: dict[int, MotionResult] = {}
        self._pid: dict[int, Any] = {}

    # ------------------------------------------------------------------ the planner's side
    def begin(self) -> None:
        """Defer from now on; the world is where the pool's processes find it (forked after
        this, or sent once to a cluster). Again after `discard`: another attempt."""
        eng = self.engine
        if self._salt_at_start is None:
            _WORLDS[self.world_key] = eng.world
            self._recipe = self.pool.share(eng.world.recipe)
            self._salt_at_start = next(eng._steps)
            eng._steps = itertools.count(self._salt_at_start)
        else:
            self.pool.cancel()
            self._attempt()
        eng.deferral = self

    def end(self) -> None:
        self.engine.deferral = None
        _WORLDS.pop(self.world_key, None)

    def settle(self) -> bool:
        """Every job answered (here, where its process was lost); the trajectories that
        waited get their paths. True where every job found its motion, as assumed."""
        try:
            for pid, value in self.pool.wait():
                self._arrived(pid, value)
            for job in sorted(set(self.specs) - set(self.answers)):      # lost with its process
                self._answer(job)
        except NotAsAssumed:
            return False
        for job, trajs in self.waiting.items():
            r = self.answers[job]
            for t in trajs:                 # from exactly where it starts to where it ends
                path = np.array(r.path, float)
                path[0], path[-1] = t.q[0], t.q[-1]
                object.__setattr__(t, "q", path)     # the trajectory that waited, in place
        return True

    def discard(self) -> None:
        """Forget what planning on wrong assumptions taught beyond pure answers (the run's
        skill runs, its network memory, the step salts it took), so that the planning in one
        process that follows starts where this one started."""
        eng = self.engine
        eng.deferral = None
        eng.skill_runs.clear()
        eng.begin_subproblem(None)
        eng._steps = itertools.count(self._salt_at_start)
        if self.memory is not None:
            self.memory.kind.clear()
            self.memory.views.clear()
            self.memory.hopeless.clear()

    # ------------------------------------------------------------------ the engine's side
    def move(self, scene, allowed: frozenset, q0, q1, vias: list, key, tag) -> MotionResult:
        """A searched motion: assumed found; its job sent (the same query's job reused)."""
        q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
        rounded = make_key(key, self.engine.cache.decimals)
        job = self.by_key.get(rounded)
        if job is None:
            eng = self.engine
            spec = MotionJob(scene.snap, tuple(scene.moving), frozenset(allowed), q0, q1, vias,
                             eng.seed + 1, eng.plan_time, eng.try_time, eng.plan_checks, eng.try_checks)
            job = self._submit(solve_job, spec, refs(vias), key, tag)
            self.by_key[rounded] = job
        return MotionResult(True, np.stack([q0, q1]), "deferred", pending=job)

    def straight(self, scene, allowed: frozenset, q0, q1) -> MotionResult:
        """A straight joint line (a direct reach): its first states checked here, in the
        order that finds a collision soonest (one in LINE_SHARE); the rest as a job, assumed free
        - until one such line collides after all: then every line is checked here whole."""
        q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
        states = list(segment_states(q0, q1))
        first = max(2, -(-len(states) // LINE_SHARE)) if self.split_lines else len(states)
        if not all(scene.valid(q) for q in states[:first]):
            return MotionResult(False, None, NO_STRAIGHT)
        if first < len(states):
            sig = surroundings(scene.snap, tuple(scene.moving), {frozenset(p) for p in allowed})
            key = ("line", sig, q0.tobytes(), q1.tobytes())
            known = self.lines.get(key)
            if known is not None and not known.ok:      # learned in an earlier attempt
                return MotionResult(False, None, NO_STRAIGHT)
            if known is None and key not in self.by_key:
                spec = LineJob(scene.snap, tuple(scene.moving), frozenset(allowed), q0, q1, first)
                self.by_key[key] = self._submit(check_line, spec, [], key, ("line", tuple(scene.moving)))
        return MotionResult(True, np.stack([q0, q1]), "straight line", 0.0, True)

    def _submit(self, fn, spec, deps: list[int], key, route) -> int:
        job = len(self.specs) + 1
        self.specs[job] = (fn, spec, deps, key)
        self.counts["deferred"] += 1
        pid = self.pool.submit(fn, (self.world_key, self._recipe, spec), deps=[self._pid[d] for d in deps], route=route)
        self.by_pid[pid] = job
        self._pid[job] = pid
        for p, value in self.pool.poll():
            self._arrived(p, value)
        return job

    def resolved(self, vias: list) -> list:
        """The via lists as the engine would have them without deferring (jobs they name
        answered now: arrived, else computed here)."""
        return resolve_vias(vias, self._answer)

    def _answer(self, job: int) -> MotionResult:
        """A job's answer now: arrived, else computed here (a helper may be busy with others
        before it; the same answer either way, the helper's later one is not used)."""
        for p, value in self.pool.poll():
            self._arrived(p, value)
        if job not in self.answers:
            fn, spec, deps, _ = self.specs[job]
            self.counts["answered_here"] += 1
            self._store(job, fn(self.world_key, None, spec, *[self._answer(d) for d in deps]))
        return self.answers[job]

    def awaiting(self, job: int, traj) -> None:
        """`traj` takes the job's path when it comes."""
        self.waiting.setdefault(job, []).append(traj)

    def _arrived(self, pid, value) -> None:
        job = self.by_pid.get(pid)
        if job is not None and value is not None and job not in self.answers:
            self._store(job, value)

    def _store(self, job: int, value) -> None:
        """An answer in: kept where it is pure (a motion under its concrete key, a line's),
        with its verdicts; one not as assumed stops the attempt (NotAsAssumed)."""
        r, verdicts = value
        self.answers[job] = r
        fn, spec, deps, key = self.specs[job]
        if verdicts:
            self.engine.world.learn(spec.snapshot, spec.moving, spec.allowed, verdicts)
        if fn is check_line:
            self.lines[key] = r
            self.split_lines = self.split_lines and r.ok       # in this world lines collide between: check them whole
        elif all(d in self.answers for d in deps):       # the via points it named are known
            *head, vias = key
            self.engine.cache.put("motion", (*head, self.resolved(vias)), r)
        if not r.ok:
            self.counts["not_as_assumed"] += 1
            self.counts.setdefault("first_not_as_assumed", r.reason)
            raise NotAsAssumed(r.reason)
