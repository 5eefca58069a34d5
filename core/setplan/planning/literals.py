"""The string literals an operator, a goal or a restriction spells (`literals`).

The symmetry reduction (`symmetry.py`) must not swap an identity that the goal, an operator
or the search's own restrictions name: this walk collects the strings they spell - concepts'
values and ids, operators' role concepts, the constants of their functions and of what those
reach (closures, defaults, the module globals they name, the operator they wrap). It looks
into data, never runs code; a mutable container holding instances, or a large one, is a
cache, not a literal, and is skipped.
"""
from __future__ import annotations

import functools
import types
from numbers import Number

from ..concepts import Concept, Instance
from ..concepts.instances import Pose
from ..operators import InputRole, Operator, OutputRole
from ..state import State

_WALK_BUDGET = 20_000        # objects a literal walk visits before it gives up (names everything)
_CACHE_SIZE = 1_000          # a mutable container larger than this is a cache, not a literal


def literals(obj) -> frozenset[str] | None:
    """The strings `obj` spells: concepts' values and ids, operators' role concepts and the
    constants of their functions (and of what those reach: closures, defaults, the module
    globals they name, the operator they wrap). None where the walk runs out of budget."""
    out: set[str] = set()
    seen: set[int] = set()
    todo = [obj]
    steps = 0
    while todo:
        x = todo.pop()
        steps += 1
        if steps > _WALK_BUDGET:
            return None
        if type(x) is str:
            out.add(x)
            continue
        if x is None or isinstance(x, (bool, Number, bytes, type, types.ModuleType, State)):
            continue
        if id(x) in seen:
            continue
        seen.add(id(x))
        todo.extend(_parts(x))
    return frozenset(out)


def _parts(x) -> list:
    """What a literal walk looks into from `x`. A mutable container that holds instances or
    is large is a cache of what was computed (a memo of chains), not a literal: skipped."""
    if isinstance(x, (tuple, frozenset)):
        return list(x)
    if isinstance(x, (list, set, dict)):
        items = [*x.keys(), *x.values()] if isinstance(x, dict) else list(x)
        if len(items) > _CACHE_SIZE or any(isinstance(i, Instance) for i in items):
            return []
        return items
    if isinstance(x, Instance):
        return [x.id, *(v for _, v in x.role_items())]
    if isinstance(x, Pose):
        return [x.frame]
    if isinstance(x, Operator):
        return [x.inputs, x.outputs, x.implementation, x.precondition, x.parameters, x.goal,
                x.binding_view, x.wraps]
    if isinstance(x, (InputRole, OutputRole)):
        return [x.concept]
    if isinstance(x, Concept):
        return list(vars(x).values()) if hasattr(x, "__dict__") else \
            [getattr(x, s, None) for s in getattr(type(x), "__slots__", ())]
    if isinstance(x, types.MethodType):
        return [x.__func__]
    if isinstance(x, functools.partial):
        return [x.func, x.args, x.keywords]
    if isinstance(x, types.FunctionType):
        code = x.__code__
        glob = x.__globals__
        out = [code, x.__defaults__, x.__kwdefaults__]
        out += [c.cell_contents for c in (x.__closure__ or ()) if _filled(c)]
        out += [glob[n] for n in _names(code) if n in glob]
        return out
    if isinstance(x, types.CodeType):
        return list(x.co_consts)
    return []                                # other objects: not looked into


def _names(code: types.CodeType) -> list[str]:
    out = list(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            out += _names(c)
    return out


def _filled(cell) -> bool:
    try:
        _ = cell.cell_contents
    except ValueError:
        return False
    return True
