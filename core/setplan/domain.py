"""A composed planning domain: bases, levels, operators, the initial state and the goal.

`Domain.validate()` checks the whole composition at once and reports every problem, each
naming where it came from (MoveIt Task Constructor style: all init errors together).
"""
from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from .concepts import Concept, ConceptBase, Instance
from .operators import Operator
from .registry import concept_bases
from .shapes import Solid
from .state import State, match_goal

BUILTIN_BASES = {
    "Bool": "truth values", "Integer": "integers", "Real": "real numbers",
    "Symbol": "names and labels", "Vector": "tuples of reals (R^n)", "Pose": "rigid poses in a frame",
}


@dataclass(frozen=True)
class ProductModel:
    """What a product designer hands over: parts as instances, the goal, coarse operators."""

    name: str
    instances: tuple[Instance, ...]
    goal: tuple[Concept, ...]
    operators: tuple[Operator, ...] = ()
    params: Mapping[str, Any] = field(default_factory=dict)
    # the body (shape, mass, grasp frames: setplan.shapes.Solid) of each kind of part, by the
    # parts' "kind" role: what the geometric and execution levels build the parts from
    bodies: Mapping[str, Solid] = field(default_factory=dict)


@dataclass(frozen=True)
class CellModel:
    """What an integrator hands over: the cell's instances and the components it uses."""

    name: str
    instances: tuple[Instance, ...]
    components: tuple[str, ...] = ()
    params: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class DomainProblem:
    severity: str       # "error" or "warning"
    where: str
    message: str

    def __str__(self) -> str:
        return f"{self.severity}: {self.where}: {self.message}"


class DomainError(Exception):
    def __init__(self, problems: Sequence[DomainProblem]) -> None:
        self.problems = list(problems)
        super().__init__("domain is invalid:\n  " + "\n  ".join(str(p) for p in self.problems))


@dataclass(frozen=True)
class Translation:
    """How a re-expressed domain reads back in its original one: an optimizer that changes
    the representation (the harmonizer) hands this over, so that plans are reported, validated
    and executed in the original parties' ids. `state(s)` is a state of the original domain;
    `plan(steps)` the steps as `StepRef`s of the original domain (`setplan.planning.StepRef`)."""

    state: Callable[[State], State]
    plan: Callable[[Sequence[Any]], list[Any]]
    # what the optimizer changed and why, JSON-able: the plan file carries it
    # (`extras.optimization`), so a reader of the plan never recomposes the domain to show it
    report: Mapping[str, Any] | None = None


@dataclass
class Domain:
    name: str
    bases: dict[str, ConceptBase]
    levels: list[str]
    operators: list[Operator]
    initial: State
    goal: list[Concept]
    concepts: dict[str, Concept] = field(default_factory=dict)
    services: dict[str, Any] = field(default_factory=dict)
    heuristics: dict[str, Callable] = field(default_factory=dict)
    # The firm overall goal test. An optimizer that re-expresses states installs one that
    # judges the state in the original representation, so the overall goal stays as it was.
    goal_test: Callable[[State], bool] | None = None
    # How to read a state and a plan of this domain in the original domain (identity if None).
    translation: Translation | None = None
    original: Domain | None = None
    notes: dict[str, Any] = field(default_factory=dict)

    def operators_at(self, level: str) -> list[Operator]:
        return [op for op in self.operators if op.level == level]

    def operator(self, name: str) -> Operator:
        for op in self.operators:
            if op.name == name:
                return op
        raise KeyError(f"no operator named {name!r} in domain {self.name!r}")

    def goal_holds(self, state: State) -> bool:
        if self.goal_test is not None:
            return self.goal_test(state)
        return match_goal(state, self.goal) is not None

    def with_levels(self, levels: Sequence[str]) -> Domain:
        """The same domain restricted to some of its levels (in the domain's order)."""
        unknown = [l for l in levels if l not in self.levels]
        if unknown:
            raise ValueError(f"unknown levels {unknown}; domain {self.name!r} has {self.levels}")
        keep = [l for l in self.levels if l in levels]
        return replace(self, levels=keep, operators=[op for op in self.operators if op.level in keep])

    def validate(self) -> list[DomainProblem]:
        """Every problem of the composition at once."""
        problems: list[DomainProblem] = []
        known = set(self.bases) | set(BUILTIN_BASES)

        def where(op: Operator) -> str:
            return f"operator {op.name!r}" + (f" from {op.origin}" if op.origin else "")

        for name, concept in self.concepts.items():
            for b in sorted(concept_bases(concept) - known):
                problems.append(DomainProblem("error", f"concept {name!r}", f"unknown concept base {b!r}"))
        for op in self.operators:
            if op.level not in self.levels:
                problems.append(DomainProblem("error", where(op), f"unknown level {op.level!r}"))
            for role in list(op.inputs) + list(op.outputs):
                for b in sorted(concept_bases(role.concept) - known):
                    problems.append(DomainProblem("error", where(op),
                                                  f"role {role.name!r}: concept over unknown base {b!r}"))
        for k, concept in enumerate(self.goal):
            for b in sorted(concept_bases(concept) - known):
                problems.append(DomainProblem("error", f"goal concept {k}", f"unknown concept base {b!r}"))
        for inst in self.initial:
            if inst.base not in known:
                problems.append(DomainProblem("error", f"initial instance {inst.id!r}",
                                              f"unknown concept base {inst.base!r}"))
        # every abstract operator must be refinable: each of its output classes is produced
        # by some operator of the next level
        for i, level in enumerate(self.levels[:-1]):
            below = self.operators_at(self.levels[i + 1])
            if not below:
                continue            # reported below as a level without operators
            produced = {r.concept.base for op in below for r in op.outputs}
            for op in self.operators_at(level):
                missing = sorted({r.concept.base for r in op.outputs} - produced)
                if missing:
                    problems.append(DomainProblem(
                        "error", where(op),
                        f"cannot be refined: no operator of level {self.levels[i + 1]!r} produces "
                        f"instances of {missing}"))
        for level in self.levels:
            if not self.operators_at(level):
                problems.append(DomainProblem("warning", f"level {level!r}", "has no operators"))
        problems += self._inherit_problems()
        return problems

    def _inherit_problems(self) -> list[DomainProblem]:
        """An `inherits` that names no role of the holder is a typo, not a declaration: an
        optimizer would silently read nothing from it (ArrayOf(inherits=...) names roles of
        the composite holding the array; ConceptBase(inherits=...) roles of some holder of
        the base's instances)."""
        from .concepts.array import ArrayOf
        from .concepts.composite import Composite
        from .concepts.union import Union
        problems: list[DomainProblem] = []
        holders: dict[str, dict[str, set[str]]] = {}       # element base -> {holder base: its roles}
        seen: set[int] = set()

        def walk(c, where: str) -> None:
            if id(c) in seen:
                return
            seen.add(id(c))
            if isinstance(c, Composite):
                for role, sub in c.roles.items():
                    inner = sub.element if isinstance(sub, ArrayOf) else sub
                    holders.setdefault(inner.base, {}).setdefault(c.base, set()).update(c.roles)
                    if isinstance(sub, ArrayOf):
                        bad = [r for r in sub.inherits if r not in c.roles]
                        if bad:
                            problems.append(DomainProblem(
                                "error", where, f"{c.base}.{role} inherits {', '.join(map(repr, bad))}: "
                                f"not a role of {c.base} (its roles: {', '.join(sorted(c.roles))})"))
                    walk(sub, where)
            elif isinstance(c, ArrayOf):
                walk(c.element, where)
            elif isinstance(c, Union):
                for m in c.members:
                    walk(m, where)

        for name, concept in self.concepts.items():
            walk(concept, f"concept {name!r}")
        for op in self.operators:
            for role in list(op.inputs) + list(op.outputs):
                walk(role.concept, f"operator {op.name!r}" + (f" from {op.origin}" if op.origin else ""))
        for k, concept in enumerate(self.goal):
            walk(concept, f"goal concept {k}")
        for name, base in self.bases.items():
            wanted = tuple(getattr(base, "inherits", ()) or ())
            held_by = holders.get(name)
            if not wanted or not held_by:
                continue
            roles = set().union(*held_by.values())
            bad = [r for r in wanted if r not in roles]
            if bad:
                problems.append(DomainProblem(
                    "error", f"concept base {name!r}", f"inherits {', '.join(map(repr, bad))}: no holder of "
                    f"{name} has such a role (holders: " + "; ".join(
                        f"{h}: {', '.join(sorted(r))}" for h, r in sorted(held_by.items())) + ")"))
        return problems

    def check(self) -> Domain:
        errors = [p for p in self.validate() if p.severity == "error"]
        if errors:
            raise DomainError(errors)
        return self
