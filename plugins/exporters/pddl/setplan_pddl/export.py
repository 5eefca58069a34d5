"""The PDDL export of a discrete level: domain, problem and the name map, from the composed domain.

Objects are the model's identities (nested ones included), typed by their concept base;
init and goal are the initial state and the goal concepts read through the encoding; the
actions are the cell's schemas (`CellSchemas`, which the cell registers as the service
`pddl-schemas/<cell>`), for the representation the domain is in: the harmonized one when
the domain was optimized (`--optimize`), else the original. `names.json` maps every PDDL
object back to its model identity and every action to its operator and roles, so plans
translate both ways without guessing. Nothing here names a cell, an operator or a role:
what a cell's operators mean in STRIPS is the cell's to say.
"""
from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

from setplan.concepts import Instance

from .encoding import (
    INSTANCES,
    INTEGER_TYPE,
    Encoding,
    ExportError,
    Fact,
    integer_name,
    pddl_name,
)
from .strips import Schema, check_arity, domain_text, problem_text

LEVEL = "L1"
EMPTY_OF = "empty-of"
SERVICE = "pddl-schemas/{cell}"      # the service a cell registers its CellSchemas under


@dataclass(frozen=True)
class CellSchemas:
    """A cell's STRIPS translation of its level's operators, handed to the exporter through
    a registration (`register.service(SERVICE.format(cell=NAME), factory)`), so that the
    exporter never imports a cell and a cell without this distribution still plans.

    `harmonized_as` is the one reformulation the harmonized schemas are written for (the
    harmonizer's report must name exactly it); `holder_static` are roles of a holder no
    operator changes (in the harmonized domain: facts of the holder's identity)."""

    original: Encoding
    original_schemas: list[Schema]
    harmonized: Encoding
    harmonized_schemas: list[Schema]
    harmonized_as: dict[str, str]
    holder_static: tuple[str, ...] = ()
    level: str = LEVEL


def cell_schemas(domain) -> CellSchemas:
    """The schemas the domain's cell registered, or an ExportError that says how to add them."""
    cell = domain.notes.get("cell")
    service = domain.services.get(SERVICE.format(cell=cell)) if cell else None
    if service is None:
        raise ExportError(f"the cell {cell!r} registers no PDDL schemas (a service "
                          f"{SERVICE.format(cell=cell)!r} returning setplan_pddl.CellSchemas)")
    found = service.get() if hasattr(service, "get") else service
    if not isinstance(found, CellSchemas):
        raise ExportError(f"the service {SERVICE.format(cell=cell)!r} gave a {type(found).__name__}, "
                          f"not setplan_pddl.CellSchemas")
    return found


@dataclass
class Export:
    representation: str            # "original" or "harmonized"
    name: str
    encoding: Encoding
    schemas: list[Schema]
    objects: dict[str, str]        # PDDL object -> PDDL type
    model_ids: dict[str, str]      # PDDL object -> model identity
    types: dict[str, str]          # concept base -> PDDL type
    init: set[Fact]
    goal: list[Fact]
    predicates: dict[str, int]
    signatures: dict[str, tuple[str, ...]]     # predicate -> PDDL type of each argument
    rename: dict[str, str]         # predicate -> written name, where a role name is an object's
    static: set[Fact]              # facts no action changes that the state does not carry

    @cached_property
    def base_of(self) -> dict[str, str]:
        """PDDL object -> concept base."""
        by_type = {t: b for b, t in self.types.items()}
        return {o: by_type[t] for o, t in self.objects.items()}

    def facts(self, state) -> set[Fact]:
        """What a model state of this domain reads as (projected on the declared predicates)."""
        return {f for f in self.encoding.state_facts(state) if f[0] in self.predicates} | self.static

    def domain_text(self) -> str:
        return domain_text(self.name, self.schemas, sorted(set(self.types.values())),
                           self.signatures, self.types, self.rename)

    def problem_text(self) -> str:
        return problem_text(f"{self.name}-problem", self.name, self.objects, self.init, self.goal,
                            self.rename)

    def names(self) -> dict:
        return {"representation": self.representation, "domain": self.name,
                "objects": self.model_ids,
                "actions": {s.name: {"operator": s.operator, "roles": [r for r, _, _ in s.roles]}
                            for s in self.schemas}}


def _walk(inst: Instance, encoding: Encoding) -> Iterator[Instance]:
    yield inst
    for role, kind in encoding.roles.items():
        if kind == INSTANCES and inst.has(role):
            for e in inst[role]:
                yield from _walk(e, encoding)


def _reformulation(domain, harmonized_as: dict[str, str]) -> dict | None:
    """The harmonizer's reformulation if the domain is harmonized; refuse one the schemas
    were not written for, saying what it is."""
    report = domain.notes.get("harmonizer") or {}
    if domain.original is None:
        return None
    if not report.get("changed"):
        raise ExportError("the domain is optimized but the harmonizer reports no change: "
                          "export it with --no-optimize")
    refs = report.get("reformulations") or []
    found = [{"holder_base": r.get("holder_base"), "role": r.get("role"),
              "element": r.get("element_base") or r.get("target"),
              "inherits": tuple(r.get("inherits") or ())} for r in refs]
    if len(found) != 1 or {k: found[0][k] for k in harmonized_as} != harmonized_as or found[0]["inherits"]:
        raise ExportError(f"the harmonized domain re-expresses {found}; this cell's PDDL schemas are "
                          f"written for {harmonized_as} only: export with --no-optimize")
    return refs[0]


def _check_operators(domain, schemas: list[Schema], level: str = LEVEL) -> None:
    """Every operator of the level has schemas, and every rule folded into it is one they encode."""
    by_op: dict[str, set[str]] = {}
    for s in schemas:
        by_op.setdefault(s.operator, set()).update(s.covers)
    for op in domain.operators_at(level):
        where = f"{level} operator {op.name!r}" + (f" from {op.origin}" if op.origin else "")
        if op.name not in by_op:
            raise ExportError(f"{where} has no PDDL translation in this cell's exporter")
        ruled = op.wraps or op
        missing = [r for r in getattr(ruled, "rules", []) if r not in by_op[op.name]]
        if missing:
            raise ExportError(f"{where} carries rules {missing} that the PDDL translation does not encode")
    present = {op.name for op in domain.operators_at(level)}
    for s in schemas:
        if s.operator not in present:
            raise ExportError(f"the PDDL translation has action {s.name!r} for operator {s.operator!r}, "
                              f"which the composed domain lacks at {level}")


def build(domain, level: str = LEVEL) -> Export:
    """The export of `level` of `domain` with its cell's schemas (see CellSchemas)."""
    cell = cell_schemas(domain)
    if level != cell.level:
        raise ExportError(f"PDDL export covers the discrete level {cell.level} of this cell, not {level!r}")
    if cell.level not in domain.levels:
        raise ExportError(f"the domain has no level {cell.level} (levels: {domain.levels})")
    ref = _reformulation(domain, cell.harmonized_as)
    representation = "original" if ref is None else "harmonized"
    base_encoding, schemas = ((cell.original, list(cell.original_schemas)) if ref is None
                              else (cell.harmonized, list(cell.harmonized_schemas)))
    _check_operators(domain, schemas, cell.level)
    instances = [i for top in domain.initial for i in _walk(top, base_encoding)]
    encoding = base_encoding.with_universe(domain.initial)

    typed: dict[str, str] = {}                  # model identity -> base
    for inst in instances:
        typed.setdefault(inst.id, inst.base)
    static: set[Fact] = encoding.static_facts()
    if ref is not None:
        # arms live on as the holders' identities; each has a ∅ element for "free"
        for inst in instances:
            if inst.has("holder.id"):
                typed.setdefault(inst["holder.id"], inst["holder.base"])
        for holder in domain.original.initial.of_base(ref["holder_base"]):
            empty = f"∅.{holder.id}.{ref['role']}"
            typed.setdefault(empty, ref.get("element_base") or ref.get("target"))
            typed.setdefault(holder.id, holder.base)
            static.add((EMPTY_OF, pddl_name(empty), pddl_name(holder.id)))
            for role in cell.holder_static:
                static.update(cell.original.role_facts(pddl_name(holder.id), role, holder.get(role)))
    for k in encoding.universe:
        typed[integer_name(k)] = INTEGER_TYPE
    types = {base: pddl_name(base) + "-base" for base in sorted(set(typed.values()) |
                                                                 {b for s in schemas for _, b in s.params})}
    model_ids: dict[str, str] = {}
    for ident in typed:
        name = pddl_name(ident)
        if model_ids.setdefault(name, ident) != ident:
            raise ExportError(f"identities {model_ids[name]!r} and {ident!r} share the PDDL name {name!r}")
    objects = {pddl_name(i): types[b] for i, b in typed.items()}

    predicates: dict[str, int] = {}
    for s in schemas:
        check_arity(predicates, f"action {s.name}", s.pre + s.add + s.delete)
    goal = encoding.goal_facts(domain.goal)
    if ref is not None:
        # met in the original domain means top-level there: not held by any holder
        goal += [("holder-id-none", f[1]) for f in goal if f[0] == "top-level"]
    check_arity(predicates, "goal", goal)
    missing = [f for f in goal if f[0] not in predicates]
    if missing:
        raise ExportError(f"goal facts {missing} use predicates no action reads or writes")
    static = {f for f in static if f[0] in predicates}
    init = {f for f in encoding.state_facts(domain.initial) if f[0] in predicates} | static
    taken = set(objects) | set(types.values()) | {s.name for s in schemas}
    rename = {p: p + "-role" for p in predicates if p in taken}
    name = pddl_name(domain.name.replace("@", "-at-")) + ("-harmonized" if ref is not None else "")
    return Export(representation, name, encoding, schemas, objects, model_ids, types, init, goal,
                  predicates, _signatures(predicates, schemas, types, objects, init | set(goal)), rename,
                  static)


def _signatures(predicates, schemas, types, objects, facts) -> dict[str, tuple[str, ...]]:
    """Each argument typed by the one type every use gives it (else `object`): the facts an
    action can make have its parameters' types, so this is exact, and it keeps tools that
    enumerate ground atoms (unified-planning's writer) from enumerating impossible ones."""
    seen: dict[str, list[set[str]]] = {p: [set() for _ in range(n)] for p, n in predicates.items()}
    for s in schemas:
        var_type = {v: types[b] for v, b in s.params}
        for atom in s.pre + s.add + s.delete:
            for i, t in enumerate(atom[1:]):
                seen[atom[0]][i].add(var_type[t])
    for f in facts:
        for i, o in enumerate(f[1:]):
            seen[f[0]][i].add(objects[o])
    return {p: tuple(next(iter(ts)) if len(ts) == 1 else "object" for ts in args) for p, args in seen.items()}


def export_pddl(domain, level: str, out: Path) -> list[Path]:
    """Write domain.pddl, problem.pddl and names.json for `level` of `domain` into `out`."""
    export = build(domain, level)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "domain.pddl", out / "problem.pddl", out / "names.json"]
    paths[0].write_text(export.domain_text())
    paths[1].write_text(export.problem_text())
    paths[2].write_text(json.dumps(export.names(), indent=1, ensure_ascii=False) + "\n")
    return paths
