"""Hypothesis strategies for concepts of every kind, over a small value space.

Parameters are small integers so that generated pairs are often related (inclusion is then
tested both ways), and `narrower(c)` builds a concept that is a subset of `c` by
construction, so completeness is tested as well as soundness.
"""
from __future__ import annotations

import math

from hypothesis import strategies as st

from setplan.concepts import (
    ArrayOf,
    Ball,
    Box,
    Composite,
    Concept,
    EmptyElement,
    Everything,
    FiniteSet,
    Instance,
    Interval,
    Pose,
    PoseRegion,
    Union,
)

SYMBOLS = ("r", "g", "b")
REALS = (0, 0.5, 1, 2, 3, 4)
IDS = ("a", "b", "c")
FRAMES = ("world", "table")
AXES = ((0, 0, 1), (0, 0, -1), (1, 0, 0), (0, 1, 0), (-1, 0, 0), (1, 1, 0))
ANGLES = (0.0, math.pi / 6, math.pi / 4, math.pi / 2, 3 * math.pi / 4, math.pi)
ROLE_BASES = {"color": "Symbol", "size": "Real", "pos": "Vector", "grip": "Array[Object]",
              "held": "Object"}
BASES = ("Symbol", "Real", "Vector", "Pose", "Object", "Array[Symbol]", "Array[Object]")

small = st.integers(0, 4)


def _instances() -> tuple[Instance, ...]:
    out = []
    for ident in IDS:
        out.append(Instance("Object", ident, {"color": "r", "size": 1}))
        out.append(Instance("Object", ident, {"color": "g", "size": 2, "pos": (1, 1)}))
    out.append(Instance("Object", "a", {"color": "b"}, empty=True))
    return tuple(out)


INSTANCES = _instances()
POSES = (Pose("world", (1.0, 1.0, 1.0)), Pose("world", (0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0)),
         Pose("table", (2.0, 2.0, 2.0)))


# ------------------------------------------------------------------ leaves
def intervals(base: str = "Real") -> st.SearchStrategy[Interval]:
    return st.tuples(small, small).map(lambda t: Interval(base, min(t), max(t)))


def boxes(dim: int = 2, base: str = "Vector") -> st.SearchStrategy[Box]:
    return st.lists(st.tuples(small, small), min_size=dim, max_size=dim).map(
        lambda ps: Box(base, [min(p) for p in ps], [max(p) for p in ps]))


def balls(dim: int = 2, base: str = "Vector") -> st.SearchStrategy[Ball]:
    return st.tuples(st.lists(small, min_size=dim, max_size=dim), st.integers(0, 3)).map(
        lambda t: Ball(base, t[0], t[1]))


def pose_regions() -> st.SearchStrategy[PoseRegion]:
    return st.builds(lambda frame, pos, axis, direction, angle: PoseRegion(
        "Pose", frame, pos, axis, direction, angle),
        st.sampled_from(FRAMES[:1] * 3 + FRAMES[1:]),
        st.one_of(boxes(3), balls(3)), st.sampled_from(AXES), st.sampled_from(AXES),
        st.sampled_from(ANGLES))


def finite_sets(base: str) -> st.SearchStrategy[FiniteSet]:
    pool = {"Symbol": SYMBOLS, "Real": REALS, "Vector": ((0, 0), (1, 1), (2, 3), (4, 4)),
            "Pose": POSES, "Object": INSTANCES,
            "Array[Symbol]": ((), ("r",), ("r", "g"), ("b", "b", "b")),
            "Array[Object]": ((), INSTANCES[:1], INSTANCES[1:3])}[base]
    return st.lists(st.sampled_from(pool), max_size=4).map(lambda vs: FiniteSet(base, vs))


def everything(base: str) -> st.SearchStrategy[Everything]:
    return st.builds(Everything, st.just(base), st.booleans() if base == "Object" else st.just(False))


# ------------------------------------------------------------------ structured kinds
def composites(depth: int = 1, empty: bool | None = None) -> st.SearchStrategy[Composite]:
    roles = sorted(ROLE_BASES) if depth > 0 else ["color", "size", "pos"]

    @st.composite
    def build(draw):
        names = draw(st.lists(st.sampled_from(roles), unique=True, max_size=3))
        role_concepts = {r: draw(concepts(ROLE_BASES[r], depth - 1)) for r in names}
        ids = draw(st.none() | st.lists(st.sampled_from(IDS), min_size=1, unique=True))
        is_empty = draw(st.booleans()) if empty is None else empty
        if is_empty and draw(st.booleans()):
            return EmptyElement("Object", role_concepts)
        return Composite("Object", role_concepts, ids, is_empty and ids is None)
    return build()


def arrays(base: str, depth: int = 1) -> st.SearchStrategy[ArrayOf]:
    element_base = base[len("Array["):-1]

    @st.composite
    def build(draw):
        element = draw(concepts(element_base, depth - 1, unions=False))
        lo = draw(st.integers(0, 2))
        hi = draw(st.none() | st.integers(lo, 3))
        return ArrayOf(element, lo, hi)
    return build()


def unions(base: str, depth: int) -> st.SearchStrategy[Union]:
    return st.lists(concepts(base, depth, unions=False), min_size=1, max_size=3).map(Union)


def concepts(base: str, depth: int = 1, unions: bool = True) -> st.SearchStrategy[Concept]:
    """Any concept over `base`, of every kind that base allows."""
    depth = max(depth, 0)
    kinds = [finite_sets(base), everything(base)]
    if base == "Real":
        kinds += [intervals(), intervals()]
    elif base == "Vector":
        kinds += [boxes(2), balls(2), boxes(2), balls(2)]
    elif base == "Pose":
        kinds += [pose_regions(), pose_regions(), pose_regions()]
    elif base == "Object":
        kinds += [composites(depth), composites(depth), composites(depth, empty=True)]
    elif base.startswith("Array["):
        kinds += [arrays(base, depth), arrays(base, depth)]
    strategy = st.one_of(*kinds)
    if unions:
        strategy = st.one_of(strategy, _unions(base, depth))
    return strategy


_unions = unions


def any_concept() -> st.SearchStrategy[Concept]:
    return st.sampled_from(BASES).flatmap(lambda b: concepts(b, 1))


def pair_same_base() -> st.SearchStrategy[tuple[Concept, Concept]]:
    return st.sampled_from(BASES).flatmap(lambda b: st.tuples(concepts(b, 1), concepts(b, 1)))


def triple_same_base() -> st.SearchStrategy[tuple[Concept, Concept, Concept]]:
    return st.sampled_from(BASES).flatmap(
        lambda b: st.tuples(concepts(b, 1), concepts(b, 1), concepts(b, 1)))


# ------------------------------------------------------------------ subsets by construction
def narrower(concept: Concept) -> st.SearchStrategy[Concept]:
    """A concept that is a subset of `concept` by construction (never a Union superset case)."""
    c = concept
    if isinstance(c, FiniteSet):
        vals = sorted(c.values, key=repr)
        return st.lists(st.sampled_from(vals), unique=True).map(lambda vs: FiniteSet(c.base, vs)) \
            if vals else st.just(c)
    if isinstance(c, Interval):
        span = c.hi - c.lo
        return st.tuples(st.floats(0, 1), st.floats(0, 1)).map(
            lambda t: Interval(c.base, c.lo + span * min(t), c.lo + span * max(t)))
    if isinstance(c, Box):
        shrunk = st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=c.dim, max_size=c.dim).map(
            lambda fs: Box(c.base, [l + (h - l) * min(f) for (l, h), f in zip(zip(c.lo, c.hi), fs)],
                           [l + (h - l) * max(f) for (l, h), f in zip(zip(c.lo, c.hi), fs)]))
        centre = [(l + h) / 2 for l, h in zip(c.lo, c.hi)]
        inscribed = st.floats(0, 1).map(
            lambda f: Ball(c.base, centre, f * min((h - l) / 2 for l, h in zip(c.lo, c.hi))))
        return shrunk | inscribed
    if isinstance(c, Ball):
        smaller = st.floats(0, 1).map(lambda f: Ball(c.base, c.center, c.radius * f))
        half = c.radius / math.sqrt(c.dim) * 0.999
        inscribed = st.just(Box(c.base, [x - half for x in c.center], [x + half for x in c.center]))
        return smaller | inscribed
    if isinstance(c, PoseRegion):
        cross = st.sampled_from(AXES).flatmap(lambda axis: _cross_axis(c, axis))
        return cross | st.builds(lambda pos, f, flip: PoseRegion(
            c.base, c.frame, pos, tuple(-v for v in c.axis) if flip else c.axis,
            tuple(-v for v in c.direction) if flip else c.direction, c.half_angle * f),
            narrower(c.position).filter(lambda p: p.dim == 3), st.floats(0, 1), st.booleans())
    if isinstance(c, Everything):
        return concepts(c.base, 1).filter(lambda x: c.with_empty or not _may_hold_empty(x))
    if isinstance(c, Composite):
        @st.composite
        def build(draw):
            roles = {r: draw(narrower(rc)) for r, rc in c.roles.items()}
            extra = draw(st.lists(st.sampled_from(sorted(ROLE_BASES)), unique=True, max_size=2))
            for r in extra:
                if r not in roles:
                    roles[r] = draw(concepts(ROLE_BASES[r], 0, unions=False))
            pool = sorted(c.ids) if c.ids is not None else list(IDS)
            ids = draw(st.lists(st.sampled_from(pool), unique=True, min_size=1)) if pool and (
                c.ids is not None or draw(st.booleans())) else c.ids
            return Composite(c.base, roles, ids, c.empty, c.name)
        return build()
    if isinstance(c, ArrayOf):
        @st.composite
        def build(draw):
            lo = draw(st.integers(c.min_len, c.min_len + 1))
            hi = c.max_len if c.max_len is not None else draw(st.none() | st.integers(lo, lo + 2))
            if hi is not None and draw(st.booleans()):
                hi = draw(st.integers(min(lo, hi), hi))
            return ArrayOf(draw(narrower(c.element)), lo, hi)
        return build()
    if isinstance(c, Union):
        return st.sampled_from(c.members).flatmap(narrower)
    return st.just(c)


def _cross_axis(c: PoseRegion, axis) -> st.SearchStrategy[PoseRegion]:
    """A cone on another body axis inside `c`: same direction, half angle <= β - θ."""
    from setplan.concepts.numeric import angle_between
    theta = angle_between(axis, c.axis)
    if c.half_angle >= math.pi:
        return st.sampled_from(ANGLES).map(
            lambda a: PoseRegion(c.base, c.frame, c.position, axis, c.direction, a))
    if theta > c.half_angle:
        return st.just(c)
    return st.floats(0, 1).map(lambda f: PoseRegion(
        c.base, c.frame, c.position, axis, c.direction, (c.half_angle - theta) * f))


def _may_hold_empty(c: Concept) -> bool:
    if isinstance(c, Composite):
        return c.empty
    if isinstance(c, Everything):
        return c.with_empty
    if isinstance(c, FiniteSet):
        return any(isinstance(v, Instance) and v.empty for v in c.values)
    if isinstance(c, Union):
        return any(_may_hold_empty(m) for m in c.members)
    return False
