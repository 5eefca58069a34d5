"""STRIPS action schemas: a small typed form, grounding against a set of facts, and PDDL text.

A schema's first parameters are the operator's input roles in the operator's order; further
parameters are fixed by the roles' facts (the object a holder holds, the integer after a
counter), so a plan step maps to exactly one ground action and back. Grounding here only fills
those further parameters when a plan of the model is written as PDDL actions; planners and
validators read the PDDL text.
"""
from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass

from .encoding import ExportError, Fact

Atom = tuple[str, ...]


def _atoms(text: str) -> tuple[Atom, ...]:
    return tuple(tuple(part.split()) for part in text.split(",") if part.strip())


@dataclass(frozen=True)
class Schema:
    name: str                                  # the PDDL action
    operator: str                              # the model operator it translates
    roles: tuple[tuple[str, str, str], ...]    # (role, ?var, base)
    extra: tuple[tuple[str, str], ...]         # (?var, base): fixed by the roles' facts
    pre: tuple[Atom, ...]
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]
    covers: tuple[str, ...] = ()               # the rules folded into the operator it encodes

    @property
    def params(self) -> list[tuple[str, str]]:
        return [(v, b) for _, v, b in self.roles] + list(self.extra)

    def predicates(self) -> dict[str, int]:
        return {a[0]: len(a) - 1 for a in self.pre + self.add + self.delete}


def schema(name: str, operator: str, roles: str, pre: str, add: str = "", delete: str = "",
           extra: str = "", covers: tuple[str, ...] = ()) -> Schema:
    """`roles`: "arm ?a Manipulator, object ?o Object"; `extra`: "?b Object"; atoms
    comma-separated, "pred ?x ?y"."""
    role_list = tuple(tuple(r.split()) for r in roles.split(",") if r.strip())
    extra_list = tuple(tuple(e.split()) for e in extra.split(",") if e.strip())
    s = Schema(name, operator, role_list, extra_list, _atoms(pre), _atoms(add), _atoms(delete), covers)
    used = {t for a in s.pre for t in a[1:]}
    for var, _ in s.params:
        if var not in used:
            raise ValueError(f"schema {name}: parameter {var} appears in no precondition")
    for a in s.add + s.delete:
        if not set(a[1:]) <= {v for v, _ in s.params}:
            raise ValueError(f"schema {name}: effect {a} uses an unknown variable")
    return s


def substitute(atom: Atom, binding: Mapping[str, str]) -> Fact:
    return (atom[0],) + tuple(binding.get(t, t) for t in atom[1:])


def ground(s: Schema, facts: set[Fact], binding: Mapping[str, str],
           base_of: Mapping[str, str]) -> Iterator[dict[str, str]]:
    """Every completion of `binding` under which all preconditions of `s` are facts and
    every parameter is an object of its base (`base_of`: object -> concept base)."""
    by_pred: dict[str, list[Fact]] = {}
    for f in facts:
        by_pred.setdefault(f[0], []).append(f)

    def extend(pending: list[Atom], b: dict[str, str]) -> Iterator[dict[str, str]]:
        if not pending:
            if all(base_of.get(b[v]) == base for v, base in s.params):
                yield dict(b)
            return
        # the atom with the fewest unbound variables first
        k = min(range(len(pending)), key=lambda i: sum(t.startswith("?") and t not in b for t in pending[i]))
        atom, rest = pending[k], pending[:k] + pending[k + 1:]
        for fact in by_pred.get(atom[0], ()):
            if len(fact) != len(atom):
                continue
            new = dict(b)
            for t, v in zip(atom[1:], fact[1:]):
                if t.startswith("?"):
                    if new.setdefault(t, v) != v:
                        break
                elif t != v:
                    break
            else:
                yield from extend(rest, new)

    yield from extend(list(s.pre), dict(binding))


def apply(s: Schema, facts: set[Fact], binding: Mapping[str, str]) -> set[Fact]:
    return (facts - {substitute(a, binding) for a in s.delete}) | {substitute(a, binding) for a in s.add}


# ---------------------------------------------------------------------- PDDL text
def _fmt(atom: Atom, rename: Mapping[str, str]) -> str:
    return "(" + " ".join((rename.get(atom[0], atom[0]),) + atom[1:]) + ")"


def action_text(s: Schema, types: Mapping[str, str], rename: Mapping[str, str]) -> str:
    params = " ".join(f"{v} - {types[b]}" for v, b in s.params)
    pre = " ".join(_fmt(a, rename) for a in s.pre)
    eff = " ".join([f"(not {_fmt(a, rename)})" for a in s.delete] + [_fmt(a, rename) for a in s.add])
    return (f"  (:action {s.name}\n    :parameters ({params})\n    :precondition (and {pre})\n"
            f"    :effect (and {eff}))")


def domain_text(name: str, schemas: list[Schema], types: list[str],
                signatures: Mapping[str, tuple[str, ...]], type_of: Mapping[str, str],
                rename: Mapping[str, str]) -> str:
    preds = " ".join("(" + " ".join([rename.get(p, p)] + [f"?x{i}" + ("" if t == "object" else f" - {t}") for i, t in enumerate(args)]) + ")"
                     for p, args in sorted(signatures.items()))
    lines = [f"(define (domain {name})", "  (:requirements :strips :typing)",
             f"  (:types {' '.join(types)} - object)", f"  (:predicates {preds})"]
    lines += [action_text(s, type_of, rename) for s in schemas]
    lines.append(")")
    return "\n".join(lines) + "\n"


def problem_text(name: str, domain: str, objects: Mapping[str, str], init: set[Fact],
                 goal: list[Fact], rename: Mapping[str, str]) -> str:
    objs = "\n    ".join(f"{o} - {t}" for o, t in objects.items())
    init_s = "\n    ".join(_fmt(f, rename) for f in sorted(init))
    goal_s = "\n    ".join(_fmt(f, rename) for f in dict.fromkeys(goal))
    return (f"(define (problem {name}) (:domain {domain})\n  (:objects\n    {objs})\n"
            f"  (:init\n    {init_s})\n  (:goal (and\n    {goal_s})))\n")


def check_arity(predicates: dict[str, int], where: str, atoms) -> None:
    for a in atoms:
        n = predicates.setdefault(a[0], len(a) - 1)
        if n != len(a) - 1:
            raise ExportError(f"{where}: predicate {a[0]!r} used with {len(a) - 1} and {n} arguments")
