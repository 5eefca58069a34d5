"""A pool's classes of interchangeable instances derived from another pool's analysis equal
the classes computed whole, where every instance whose verdict may differ is judged again."""
from __future__ import annotations

import random

from setplan import Instance
from setplan.planning.pool_classes import derived, whole


def _eligible(inst: Instance, counts: dict[str, int]) -> int | None:
    """A stand-in verdict: the instance's class where its name occurs once."""
    return inst["kind"] if counts.get(inst.id) == 1 else None


def _pool(rng: random.Random, ids: list[str]) -> list[Instance]:
    return [Instance("Box", i, {"kind": rng.randint(0, 2)}) for i in sorted(ids)]


def _same(a: tuple, b: tuple) -> bool:
    """Equal analyses (a derived one may keep a class's emptied id list)."""
    classes = ({k: v for k, v in x[3].items() if v} for x in (a, b))
    return a[0] is b[0] and a[2] == b[2] and next(classes) == next(classes) and a[4] == b[4] and a[5] == b[5]


def test_a_derived_analysis_equals_the_whole_one():
    rng = random.Random(11)
    for _ in range(300):
        names = [f"b{k:02d}" for k in range(rng.randint(0, 14))]
        pool = _pool(rng, rng.sample(names, rng.randint(0, len(names))))
        counts = {n: rng.choice([1, 1, 1, 2]) for n in names}
        before = whole(pool, counts, _eligible)
        # another state: some instances changed, left or came; some names' counts changed
        changed = set(rng.sample(names, min(len(names), rng.randint(0, 3))))
        kept = [i for i in pool if i.id not in changed]
        came = _pool(rng, [n for n in changed if rng.random() < 0.6])
        after = sorted(kept + came, key=lambda i: i.id)
        recount = set(rng.sample(names, min(len(names), rng.randint(0, 3))))
        counts2 = {n: (rng.choice([1, 2]) if n in recount else c) for n, c in counts.items()}
        out = derived(before, after, counts2, changed | recount, _eligible)
        assert _same(out, whole(after, counts2, _eligible))


def test_a_subset_of_the_pool_is_derived_by_the_instances_it_leaves_out():
    rng = random.Random(12)
    for _ in range(200):
        pool = _pool(rng, [f"b{k:02d}" for k in range(rng.randint(1, 14))])
        counts = {i.id: 1 for i in pool}
        base = whole(pool, counts, _eligible)
        subset = [i for i in pool if rng.random() < 0.7]
        left_out = {i.id for i in pool} - {i.id for i in subset}
        assert _same(derived(base, subset, counts, left_out, _eligible), whole(subset, counts, _eligible))
