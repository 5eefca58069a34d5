"""Conditions lifted from instances: what a learned rule says about an operator's inputs.

A failed step binds particular instances (a holder called 'right', holding the item 'c1'
with its parts 'p_01'); a rule must speak about concepts. `lift` keeps of an instance its
base and its discrete role values (symbols, booleans, integers, tuples of them, nested
instances and arrays of instances), never its identity and never a continuous value (a
pose, a size): the same condition then holds at every part count and in every sampled world.
`generalize` is the least general condition two conditions share (anti-unification: the
role values both have alike), so evidence from several situations widens a rule only as far
as the evidence does. `concept` writes a condition as the kernel's concepts (a Composite of
FiniteSets and ArrayOfs), so a rule is a concept restriction on an operator input and its
membership test is the kernel's own.

A condition is JSON-able (and so YAML-able): an instance's is {"base": B, "roles": {...}}
(plus "empty": true for a ∅ element), a value's {"is": v}, an array of instances'
{"length": n, "each": <instance condition>}.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..concepts import ArrayOf, Composite, Concept, FiniteSet, Instance
from ..concepts.instances import freeze

Condition = dict[str, Any]


def _discrete(value: Any) -> bool:
    """A value a concept-level condition may name: no floats (poses, sizes, positions)."""
    if value is None or isinstance(value, (str, bool, int)):
        return True
    if isinstance(value, tuple):
        return all(_discrete(v) for v in value)
    return False


def lift(value: Any) -> Condition | None:
    """The condition that `value` meets, without identities or continuous values (None: none)."""
    if isinstance(value, Instance):
        roles = {}
        for name, v in value.role_items():
            cond = lift(v)
            if cond is not None:
                roles[name] = cond
        out: Condition = {"base": value.base, "roles": roles}
        if value.empty:
            out["empty"] = True
        return out
    if isinstance(value, tuple) and value and all(isinstance(v, Instance) for v in value):
        each = lift(value[0])
        for v in value[1:]:
            each = generalize(each, lift(v))
        return {"length": len(value), **({"each": each} if each is not None else {})}
    if _discrete(value):
        return {"is": _plain(value)}
    return None


def lift_binding(binding: Mapping[str, Instance]) -> dict[str, Condition]:
    """One condition per input role of a step."""
    return {role: cond for role, inst in sorted(binding.items()) if (cond := lift(inst)) is not None}


def generalize(a: Condition | None, b: Condition | None) -> Condition | None:
    """The least general condition met by everything that meets `a` or `b` (None: any value)."""
    if a is None or b is None:
        return None
    if "base" in a and "base" in b:
        if a["base"] != b["base"] or bool(a.get("empty")) != bool(b.get("empty")):
            return None
        roles = {}
        for name in sorted(set(a["roles"]) & set(b["roles"])):
            g = generalize(a["roles"][name], b["roles"][name])
            if g is not None:
                roles[name] = g
        return {"base": a["base"], "roles": roles, **({"empty": True} if a.get("empty") else {})}
    if "is" in a and "is" in b:
        return a if _same(a["is"], b["is"]) else None
    if ("length" in a or "each" in a) and ("length" in b or "each" in b):
        out: Condition = {}
        if "length" in a and a.get("length") == b.get("length"):
            out["length"] = a["length"]
        each = generalize(a.get("each"), b.get("each"))
        if each is not None:
            out["each"] = each
        return out or None
    return None


def generalize_binding(a: Mapping[str, Condition], b: Mapping[str, Condition]) -> dict[str, Condition]:
    """Role by role; a role whose conditions share nothing is left unconstrained."""
    out = {}
    for role in sorted(set(a) & set(b)):
        g = generalize(a[role], b[role])
        if g is not None:
            out[role] = g
    return out


def matches(cond: Condition, value: Any) -> bool:
    """Does `value` meet `cond`?"""
    if "base" in cond:
        if not isinstance(value, Instance) or value.base != cond["base"] or value.empty != bool(cond.get("empty")):
            return False
        roles = value.roles
        return all(name in roles and matches(c, roles[name]) for name, c in cond["roles"].items())
    if "is" in cond:
        return _same(freeze(value), freeze(_frozen(cond["is"])))
    if not isinstance(value, tuple):
        return False
    if "length" in cond and len(value) != cond["length"]:
        return False
    each = cond.get("each")
    return each is None or all(matches(each, v) for v in value)


def matches_binding(condition: Mapping[str, Condition], binding: Mapping[str, Instance]) -> bool:
    return bool(condition) and all(role in binding and matches(c, binding[role]) for role, c in condition.items())


def covers(general: Mapping[str, Condition], specific: Mapping[str, Condition]) -> bool:
    """Is every binding that meets `specific` one that meets `general`? (`general` is then
    what generalizing both gives back.)"""
    return generalize_binding(general, specific) == _normal(general)


def size(condition: Mapping[str, Condition]) -> int:
    """How much a condition says (role values named): 0 is a condition on nothing."""
    def count(c: Condition) -> int:
        if "base" in c:
            return 1 + sum(count(v) for v in c["roles"].values())
        if "is" in c:
            return 1
        return int("length" in c) + (count(c["each"]) if "each" in c else 0)
    return sum(count(c) for c in condition.values())


def concept(cond: Condition) -> Concept | None:
    """The condition as the kernel's concept (None: an array condition without elements)."""
    if "base" in cond:
        roles = {name: c for name, sub in cond["roles"].items() if (c := concept(sub)) is not None}
        return Composite(cond["base"], roles, empty=bool(cond.get("empty")))
    if "is" in cond:
        v = freeze(_frozen(cond["is"]))
        return FiniteSet(_value_base(v), [v])
    each = concept(cond["each"]) if "each" in cond else None
    if each is None:
        return None
    n = cond.get("length")
    return ArrayOf(each, n if n is not None else 0, n)


def describe(condition: Mapping[str, Condition]) -> str:
    """`role ∈ Concept, ...`: how `setplan rules`, explain and the viewer write a condition."""
    parts = []
    for role, cond in sorted(condition.items()):
        c = concept(cond)
        parts.append(f"{role} ∈ {c!r}" if c is not None else f"{role}: {cond}")
    return ", ".join(parts)


def _value_base(v: Any) -> str:
    if isinstance(v, bool):
        return "Bool"
    if isinstance(v, int):
        return "Integer"
    if isinstance(v, tuple):
        inner = {_value_base(x) for x in v}
        return f"Array[{inner.pop() if len(inner) == 1 else 'Symbol'}]"
    return "Symbol"


def _same(a: Any, b: Any) -> bool:
    """Equal and of the same kind (True is not 1)."""
    if isinstance(a, tuple) or isinstance(b, tuple):
        return (isinstance(a, tuple) and isinstance(b, tuple) and len(a) == len(b)
                and all(_same(x, y) for x, y in zip(a, b)))
    return type(a) is type(b) and a == b


def _plain(v: Any) -> Any:
    """JSON/YAML-able: tuples become lists."""
    return [_plain(x) for x in v] if isinstance(v, tuple) else v


def _frozen(v: Any) -> Any:
    return tuple(_frozen(x) for x in v) if isinstance(v, list) else v


def _normal(condition: Mapping[str, Condition]) -> dict[str, Condition]:
    """A condition as generalizing it with itself writes it (roles sorted, empty parts gone)."""
    return generalize_binding(condition, condition)
