"""A pool's classes of interchangeable instances (`symmetry.py`): computed whole, or derived
from another pool's analysis by the instances whose verdict may differ.

An analysis is the tuple (pool, counts, klass, classes, multi, loose): klass id -> class of
the pool's instances that may be interchangeable in a state of `counts`, classes class ->
their ids in id order, multi the classes with two members or more, loose the pool's
instances in none of those (in pool order: what every canonical binding may use). A verdict
(`eligible`) depends on the instance and the counts of its names only, so an analysis of
another pool, or of other counts, or with other names excluded, is this one where only the
instances that differ between the pools, or hold a name whose count or exclusion differs,
are judged again: what a derivation costs follows those, not the pool (the rest are C-speed
copies).
"""
from __future__ import annotations

from bisect import bisect_left, insort
from collections.abc import Callable
from operator import attrgetter

from ..concepts import Instance

_by_id = attrgetter("id")      # a bisect key in C: pools are ordered by id

Analysis = tuple               # (pool, counts, klass, classes, multi, loose)
Eligible = Callable[[Instance, dict], "int | None"]     # (instance, counts) -> class


def whole(pool: list, counts: dict[str, int], eligible: Eligible) -> Analysis:
    """The analysis of `pool` by judging each of its instances."""
    klass: dict[str, int] = {}
    classes: dict[int, list[str]] = {}
    for inst in pool:
        k = eligible(inst, counts)
        if k is not None:
            klass[inst.id] = k
            classes.setdefault(k, []).append(inst.id)       # pools are ordered by id
    multi = {k for k, ids in classes.items() if len(ids) > 1}
    loose = [i for i in pool if klass.get(i.id) not in multi]
    return (pool, counts, klass, classes, frozenset(multi), loose)


def derived(before: Analysis, pool: list, counts: dict[str, int], affected: set[str],
            eligible: Eligible) -> Analysis:
    """The analysis of `pool` from `before`, judging again only the ids in `affected` (a set
    this extends): it must hold every id whose verdict may differ (in one pool and not the
    other, changed, or holding a name whose count or exclusion differs); the others keep
    theirs."""
    klass, classes, multi = dict(before[2]), dict(before[3]), set(before[4])
    own: set = set()                          # the class lists copied for this pool
    for ident in affected:
        k = klass.pop(ident, None)
        if k is not None:
            ids = classes[k] if k in own else list(classes[k])
            classes[k] = ids
            own.add(k)
            del ids[bisect_left(ids, ident)]
            if len(ids) < 2:
                multi.discard(k)
        pos = bisect_left(pool, ident, key=_by_id)
        if pos < len(pool) and pool[pos].id == ident:
            k = eligible(pool[pos], counts)
            if k is not None:
                klass[ident] = k
                ids = classes.get(k, [])
                ids = ids if k in own else list(ids)
                classes[k] = ids
                own.add(k)
                insort(ids, ident)
                if len(ids) > 1:
                    multi.add(k)
    # loose: the judged instances, and the members of a class that became or ceased to be
    # one of several, where they stand now
    loose = list(before[5])
    for k in multi.symmetric_difference(before[4]):
        affected.update(classes.get(k, ()))
    for ident in affected:
        at = bisect_left(loose, ident, key=_by_id)
        if at < len(loose) and loose[at].id == ident:
            del loose[at]
        pos = bisect_left(pool, ident, key=_by_id)
        if pos < len(pool) and pool[pos].id == ident and klass.get(ident) not in multi:
            loose.insert(at, pool[pos])
    return (pool, counts, klass, classes, frozenset(multi), loose)
