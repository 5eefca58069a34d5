"""How a state of the model reads as PDDL facts: one rule per kind of role value.

The integrator declares, per role it reasons about, what its values are (a symbol, another
instance's identity, an integer, a set of integers, nested instances); everything else follows
from the instances themselves: a top-level instance is `(top-level x)`, a ∅ element
`(empty x)`, a symbol value a unary predicate `(<role>-<value> x)`, an identity, an integer or
a nested instance a binary one `(<role> x y)`, a set of integers its members and, so that a
STRIPS precondition can ask for absence, the integers it lacks `(<role>-lacks x n)`. An empty
array, or None, reads `(<role>-none x)`. Nested instances are described like top-level ones,
without `top-level`.
"""
from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from setplan.concepts import Composite, Everything, FiniteSet, Instance

SYMBOL, IDENTITY, INTEGER, INTEGERS, INSTANCES = "symbol", "identity", "integer", "integers", "instances"
TOP, EMPTY, SUCC = "top-level", "empty", "succ"
INTEGER_TYPE = "Integer"          # the kernel's built-in base of integers

Fact = tuple[str, ...]


def pddl_name(text: Any) -> str:
    """A legal PDDL name for a model name (lower case; ∅ spelled out; other characters '-')."""
    s = str(text).lower().replace("∅", "empty")
    s = re.sub(r"[^a-z0-9_-]", "-", s)
    return s if s[:1].isalpha() else "x" + s


def _atom(value: Any) -> str:
    return {True: "true", False: "false", None: "none"}.get(value, str(value)) \
        if isinstance(value, (bool, type(None))) else str(value)


def none_predicate(role: str) -> str:
    return pddl_name(f"{role}-none")


def symbol_predicate(role: str, value: Any) -> str:
    return pddl_name(f"{role}-{_atom(value)}")


def integer_name(k: int) -> str:
    return f"n{k}"


class ExportError(ValueError):
    """The model holds something this PDDL translation cannot express faithfully."""


@dataclass(frozen=True)
class Encoding:
    """The declared kinds of roles; `absent_as_none`: (role, base) pairs (base None: every
    base) where an absent role reads as None, as `Instance.get` reads it, so that "not held"
    or "no shortcut" is a positive fact."""

    roles: Mapping[str, str]
    absent_as_none: tuple[tuple[str, str | None], ...] = ()
    universe: tuple[int, ...] = field(default=())

    def reads_absent_as_none(self, role: str, base: str) -> bool:
        return any(r == role and b in (None, base) for r, b in self.absent_as_none)

    def with_universe(self, state: Iterable[Instance]) -> Encoding:
        """The integers the problem needs: from the least to one past the largest in the
        state (a counter such as the feeder's next slot moves one past its last value)."""
        found = [k for inst in state for k in self._integers(inst)]
        if not found:
            return Encoding(self.roles, self.absent_as_none, ())
        return Encoding(self.roles, self.absent_as_none, tuple(range(min(found), max(found) + 2)))

    def _integers(self, inst: Instance) -> Iterator[int]:
        for role, kind in self.roles.items():
            value = inst.get(role)
            if kind == INTEGER and isinstance(value, int):
                yield value
            elif kind == INTEGERS and value:
                yield from value
            elif kind == INSTANCES and value:
                for e in value:
                    yield from self._integers(e)

    # ------------------------------------------------------------------ facts
    def state_facts(self, state: Iterable[Instance]) -> set[Fact]:
        facts: set[Fact] = set()
        for inst in state:
            facts.update(self.instance_facts(inst, top=True))
        return facts

    def instance_facts(self, inst: Instance, top: bool) -> Iterator[Fact]:
        x = pddl_name(inst.id)
        if top:
            yield (TOP, x)
        if inst.empty:
            yield (EMPTY, x)
        for role, kind in self.roles.items():
            if not inst.has(role):
                if self.reads_absent_as_none(role, inst.base):
                    yield (none_predicate(role), x)
                continue
            value = inst[role]
            yield from self.role_facts(x, role, value)
            if kind == INSTANCES:
                for element in value:
                    yield from self.instance_facts(element, top=False)

    def role_facts(self, x: str, role: str, value: Any) -> Iterator[Fact]:
        kind, p = self.roles[role], pddl_name(role)
        if value is None or (kind == INSTANCES and value == ()):
            yield (none_predicate(role), x)
        elif kind == SYMBOL:
            yield (symbol_predicate(role, value), x)
        elif kind == IDENTITY:
            yield (p, x, pddl_name(value))
        elif kind == INTEGER:
            yield (p, x, integer_name(value))
        elif kind == INTEGERS:
            members = set(value)
            for k in self.universe:
                yield (p, x, integer_name(k)) if k in members else (p + "-lacks", x, integer_name(k))
        elif kind == INSTANCES:
            for element in value:
                yield (p, x, pddl_name(element.id))
        else:
            raise ExportError(f"role {role!r}: unknown kind {kind!r}")

    def static_facts(self) -> set[Fact]:
        return {(SUCC, integer_name(a), integer_name(b)) for a, b in zip(self.universe, self.universe[1:])}

    # ------------------------------------------------------------------ goals
    def goal_facts(self, goal: Iterable[Any]) -> list[Fact]:
        """A goal concept names one instance and single values of its roles: each becomes
        the facts of that value, plus `top-level` (goals are met by top-level instances)."""
        out: list[Fact] = []
        for k, concept in enumerate(goal):
            ids = getattr(concept, "ids", None)
            if not isinstance(concept, Composite) or not ids or len(ids) != 1:
                raise ExportError(f"goal concept {k} ({concept!r}): STRIPS needs a goal that names "
                                  f"one instance by identity")
            x = pddl_name(next(iter(ids)))
            out.append((TOP, x))
            for role, sub in concept.roles.items():
                if isinstance(sub, Everything):
                    continue
                if role not in self.roles:
                    raise ExportError(f"goal concept {k}: role {role!r} has no declared PDDL encoding")
                if not isinstance(sub, FiniteSet) or len(sub.values) != 1:
                    raise ExportError(f"goal concept {k}: role {role!r} asks for {sub!r}; STRIPS "
                                      f"goals take one value per role")
                out.extend(self.role_facts(x, role, next(iter(sub.values))))
        return out
