"""PDDL export of the cell's discrete level L1, so any classical planner can run the model.

One PDDL action per L1 operator of the composed domain and one PDDL object per top-level
instance of the (original) initial state. The translation is the integrator's: it knows what
its operators and their rules mean. Standard STRIPS with typing, no negative preconditions.
"""
from __future__ import annotations

from pathlib import Path

ACTIONS = {
    "localize": ("(?c - camera ?o - part)", "(and (wrist ?c) (on-table ?o))", "(localized ?o)"),
    "localize_tool": ("(?c - camera ?t - tool)", "(and (wrist ?c) (tool-on-table ?t))", "(tool-localized ?t)"),
    "localize_fixture": ("(?c - camera ?f - fixture)", "(wrist ?c)", "(feeder-localized ?f)"),
    "pick": ("(?a - arm ?o - part)", "(and (free ?a) (on-table ?o) (localized ?o) (graspable ?o))",
             "(and (holds ?a ?o) (grasp-top ?a) (not (free ?a)) (not (on-table ?o)) (not (localized ?o)))"),
    "place": ("(?a - arm ?o - part)", "(and (holds ?a ?o) (grasp-top ?a))",
              "(and (free ?a) (on-table ?o) (not (holds ?a ?o)) (not (grasp-top ?a)))"),
    "handover": ("(?g - arm ?t - arm ?o - part)", "(and (holds ?g ?o) (free ?t))",
                 "(and (holds ?t ?o) (free ?g) (not (holds ?g ?o)) (not (free ?t)) "
                 "(when (grasp-top ?g) (and (grasp-bottom ?t) (not (grasp-top ?g)))) "
                 "(when (grasp-bottom ?g) (and (grasp-top ?t) (not (grasp-bottom ?g)))))"),
    "pick_tool": ("(?a - arm ?t - tool)", "(and (free ?a) (tool-on-table ?t) (tool-localized ?t))",
                  "(and (wields ?a ?t) (not (free ?a)) (not (tool-on-table ?t)) (not (tool-localized ?t)))"),
    "place_tool": ("(?a - arm ?t - tool)", "(wields ?a ?t)",
                   "(and (free ?a) (tool-on-table ?t) (not (wields ?a ?t)))"),
    "pick_screw": ("(?a - arm ?t - tool ?s - part ?n - part ?f - fixture)",
                   "(and (wields ?a ?t) (bit-empty ?t) (presented ?f ?s) (in-feeder ?s) (succ ?s ?n) (feeder-localized ?f))",
                   "(and (on-bit ?t ?s) (not (bit-empty ?t)) (not (in-feeder ?s)) (not (presented ?f ?s)) (presented ?f ?n) "
                   "(not (feeder-localized ?f)))"),
    "screw": ("(?d - arm ?t - tool ?h - arm ?b - part ?s - part)",
              "(and (wields ?d ?t) (on-bit ?t ?s) (holds ?h ?b) (grasp-bottom ?h) (lid-attached ?b))",
              "(and (inserted ?s) (bit-empty ?t) (not (on-bit ?t ?s)))"),
    "assemble": ("(?a - arm ?b - part ?l - part)",
                 "(and (holds ?a ?b) (grasp-bottom ?a) (is-box ?b) (is-lid ?l) (on-table ?l) (localized ?l))",
                 "(and (lid-attached ?b) (not (on-table ?l)) (not (localized ?l)))"),
}
PREDICATES = ("(wrist ?c - camera) (free ?a - arm) (holds ?a - arm ?o - part) (grasp-top ?a - arm) "
              "(grasp-bottom ?a - arm) (wields ?a - arm ?t - tool) (on-table ?o - part) (localized ?o - part) "
              "(graspable ?o - part) (tool-on-table ?t - tool) (tool-localized ?t - tool) "
              "(feeder-localized ?f - fixture) (presented ?f - fixture ?s - part) (succ ?s - part ?n - part) (in-feeder ?s - part) "
              "(bit-empty ?t - tool) (on-bit ?t - tool ?s - part) (inserted ?s - part) "
              "(lid-attached ?b - part) (is-box ?o - part) (is-lid ?o - part)")
TYPES = {"Manipulator": "arm", "Sensor": "camera", "Tool": "tool", "Fixture": "fixture", "Object": "part"}


def _name(ident: str) -> str:
    return ident.replace("_", "-").lower()


def domain_text(operator_names: list[str], name: str) -> str:
    unknown = [n for n in operator_names if n not in ACTIONS]
    if unknown:
        raise ValueError(f"no PDDL translation for L1 operators {unknown}")
    parts = [f"(define (domain {name})", "  (:requirements :strips :typing :conditional-effects)",
             "  (:types arm camera tool fixture part)", f"  (:predicates {PREDICATES})"]
    for op in operator_names:
        params, pre, eff = ACTIONS[op]
        parts.append(f"  (:action {_name(op)}\n    :parameters {params}\n    :precondition {pre}\n    :effect {eff})")
    parts.append(")")
    return "\n".join(parts)


def problem_text(domain, name: str, domain_name: str) -> tuple[str, int]:
    original = domain.original or domain
    state = original.initial
    objects, init = [], []
    screws = sorted((i for i in state.of_base("Object") if i.get("kind") == "screw"), key=lambda i: i["slot"])
    for inst in state:
        objects.append(f"{_name(inst.id)} - {TYPES[inst.base]}")
        k = inst.get("kind")
        if inst.base == "Manipulator" and not inst["holds"] and not inst["tool"]:
            init.append(f"(free {_name(inst.id)})")
        if inst.base == "Sensor" and k == "wrist-rgb":
            init.append(f"(wrist {_name(inst.id)})")
        if inst.base == "Tool":
            init += [f"(tool-on-table {_name(inst.id)})", f"(bit-empty {_name(inst.id)})"]
        if k in ("box", "lid"):
            init += [f"(on-table {_name(inst.id)})", f"(graspable {_name(inst.id)})", f"(is-{k} {_name(inst.id)})"]
    if screws:
        init.append(f"(presented magazine {_name(screws[0].id)})")
        # the feeder presents the screws in slot order; the last one is its own successor
        for a, b in zip(screws, screws[1:] + [screws[-1]]):
            init += [f"(succ {_name(a.id)} {_name(b.id)})", f"(in-feeder {_name(a.id)})"]
    goal = ["(lid-attached box)", "(on-table box)"] + [f"(inserted {_name(s.id)})" for s in screws]
    text = (f"(define (problem {name}) (:domain {domain_name})\n  (:objects {' '.join(objects)})\n"
            f"  (:init {' '.join(init)})\n  (:goal (and {' '.join(goal)})))\n")
    return text, len(state)


def export_pddl(domain, level: str, out: Path) -> list[Path]:
    if level != "L1":
        raise ValueError(f"PDDL export covers the discrete level L1 of this cell, not {level!r}")
    out.mkdir(parents=True, exist_ok=True)
    names = sorted({op.name for op in domain.operators_at(level)})
    dname = "dualarm-screw-assembly"
    n = domain.notes.get("params", {}).get("screws", 0)
    (out / "domain.pddl").write_text(domain_text(names, dname))
    problem, _ = problem_text(domain, f"box-assembly-{n}", dname)
    (out / "problem.pddl").write_text(problem)
    return [out / "domain.pddl", out / "problem.pddl"]
