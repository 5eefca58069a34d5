"""Rules learned from failed refinements (DESIGN.md, section 10: failures teach).

When a step of a level refines to nothing on the black-box level below it (every pose,
grasp and motion the geometric network tried failed), the learner lifts the step's binding
to a concept-level condition (`lifting`) and records it, with the geometric reason and the
refuted pose, as evidence for a rule "this operator is not refined where its inputs are in
these concepts". The same condition failing again (in a situation not seen before: another
binding, world or refuted pose) generalizes the rule as far as the evidence goes; once it has
failed in `adopt_after` distinct situations the rule is adopted. An adopted rule is an extra
precondition of the operator, folded into the operator before any optimizer wraps it
(`fold`, called by `Kernel.compose`), so the harmonizer, the validator and `explain` see it
like an integrator's rule, and its condition is always read on the binding as the
operator's own party sees it.

A rule is never trusted blindly. A candidate that a refined step meets is dropped; an
adopted rule that a refined step meets (while rules are off) is retracted, and so is one that
blocked every plan (`plan_with_rules`: with the rules no plan, without them one): the
planner then plans without the rules, so learning never makes a solvable problem
unsolvable, and says so. The learner names no domain concept.
"""
from __future__ import annotations

import hashlib
import json
import re
import time
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from ..concepts import Instance
from ..operators import FORMULA, Operator, Step
from ..state import State
from .lifting import covers, generalize_binding, lift_binding, matches_binding, size
from .rules_file import Rule, load_rules, save_rules

DEFAULT_ADOPT_AFTER = 3         # distinct failed situations before a rule is used
KEEP_POSITIVES = 500            # refined bindings remembered per operator (distinct conditions)


class Learner:
    """The rules of one rules file while a run plans: used, extended, contradicted."""

    def __init__(self, rules: list[Rule] | None = None, adopt_after: int = DEFAULT_ADOPT_AFTER,
                 context: str = "", say: Callable[[str], None] | None = None) -> None:
        if adopt_after < 1:
            raise ValueError(f"adopt_after must be at least 1, got {adopt_after}")
        self.rules = list(rules or [])
        self.adopt_after = adopt_after
        self.context = context
        self.say = say
        self.active = True              # adopted rules prune; False: observed only
        self.events: list[str] = []     # adopted, dropped, retracted: what the run says
        self.evidence_of: list[dict] = []      # failed refinements of this run that were evidence
        self.pruned_now: dict[str, dict[str, dict[str, int]]] = {}   # rule -> where -> step -> count
        self.where = ""                 # the abstract step whose refinement is being searched
        self._capture: list | None = None
        self._positives: dict[tuple[str, str], dict[str, dict]] = {}
        self._pending: list[tuple[Rule, str, dict]] = []
        self._failed_label = ""
        self._index()

    # ------------------------------------------------------------------ the file
    @classmethod
    def from_file(cls, path: str | Path, context: str = "", say: Callable[[str], None] | None = None) -> Learner:
        rules, settings = load_rules(path)
        return cls(rules, int(settings.get("adopt_after", DEFAULT_ADOPT_AFTER)), context, say)

    def save(self, path: str | Path) -> None:
        save_rules(path, self.rules, {"adopt_after": self.adopt_after})

    # ------------------------------------------------------------------ composition
    def fold(self, operators: list[Operator]) -> list[Operator]:
        """The operators with the learned rules as a precondition (formula operators: a black
        box is the level rules are learned from, not one they apply to)."""
        out = []
        for op in operators:
            if op.kind != FORMULA:
                out.append(op)
                continue
            ruled = replace(op, precondition=self._guard(op))
            ruled.rules = list(getattr(op, "rules", None) or []) + ["rules learned from failed refinements"]
            out.append(ruled)
        return out

    def _guard(self, op: Operator):
        base, key = op.precondition, (op.name, op.level)

        def precondition(binding: Mapping[str, Instance], state: State) -> bool:
            if base is not None and not base(binding, state):
                return False
            if self._capture is not None:
                self._capture.append(binding)
                return True
            if self.active:
                for rule in self._adopted.get(key, ()):
                    if matches_binding(rule.condition, binding):
                        self._count_pruned(rule, key[0], binding)
                        return False
            return True
        return precondition

    # ------------------------------------------------------------------ what planning reports
    def failed(self, step: Step, state: State, reason: str, detail: dict | None) -> None:
        """`step` could not be refined from `state` on the black-box level below: evidence."""
        binding = self._binding(step, state)
        cond = lift_binding(binding)
        if not cond:
            return
        key = (step.operator.name, step.operator.level)
        why = reason_class(reason, detail)
        fingerprint = hashlib.sha1(json.dumps(
            [self.context, key, repr(sorted(binding.items())), detail], sort_keys=True, default=repr,
        ).encode()).hexdigest()[:12]
        blocked = list(self._positives.get(key, {}).values()) + [
            r.witness for r in self.rules if r.status == "retracted" and (r.operator, r.level) == key and r.witness]
        label, self._failed_label = _label(key[0], binding), step.label()
        for rule in self.rules:
            if (rule.operator, rule.level) != key or rule.reason != why or rule.status == "retracted":
                continue
            wider = generalize_binding(rule.condition, cond)
            if size(wider) == 0 or any(covers(wider, pos) for pos in blocked):
                continue
            rule.condition = wider
            self._evidence(rule, fingerprint, label, detail)
            return
        if any(covers(cond, pos) for pos in blocked):
            return                      # a step with this very condition was refined: not a rule
        rule = Rule(self._next_id(), key[0], key[1], cond, why, first_seen=self._now())
        self.rules.append(rule)
        self._evidence(rule, fingerprint, label, detail)

    def refined(self, step: Step, state: State, bottom: bool) -> None:
        """`step` was refined from `state` (at the bottom level: taken into a plan). A rule it
        meets is contradicted: a candidate is dropped, an adopted rule retracted (at the
        bottom level once the plan it is in succeeds: `finish`)."""
        key = (step.operator.name, step.operator.level)
        mine = [r for r in self.rules if (r.operator, r.level) == key and r.status != "retracted"]
        if bottom and not mine:
            return
        binding = self._binding(step, state)
        cond = lift_binding(binding)
        if not bottom:
            seen = self._positives.setdefault(key, {})
            if len(seen) < KEEP_POSITIVES:
                seen.setdefault(json.dumps(cond, sort_keys=True, default=repr), cond)
        for rule in mine:
            if matches_binding(rule.condition, binding):
                if bottom:      # the plan tree names the planner's binding
                    self._pending.append((rule, _label(key[0], step.binding), cond))
                else:
                    self._contradict(rule, _label(key[0], binding), cond)

    def finish(self, success: bool, labels: set[str]) -> None:
        """After a plan: bottom-level steps a rule forbids that are in a successful plan."""
        for rule, label, cond in self._pending:
            if success and label in labels and rule.status != "retracted" and rule in self.rules:
                self._contradict(rule, label, cond)
        self._pending.clear()

    def blocked(self, reason: str) -> None:
        """The adopted rules that pruned in a run that found no plan, where one without
        the rules found one: retracted."""
        for rule in self.rules:
            if rule.id in self.pruned_now and rule.status == "adopted":
                rule.status, rule.note = "retracted", f"retracted {self._now()}: {reason}"
                self._index()
                self._tell(f"retracted rule {rule.id} ({rule.operator}: {rule.describe()}): {reason}")

    # ------------------------------------------------------------------ reports
    def report(self) -> dict:
        """What the plan file carries (extras.learning): the rules, what they pruned where,
        the failed refinements that were evidence, and what was adopted or retracted."""
        return {"adopt_after": self.adopt_after,
                "rules": [r.to_yaml() | {"describe": r.describe()} for r in self.rules],
                "pruned": {rid: {w: dict(sorted(c.items())) for w, c in sorted(where.items())}
                           for rid, where in sorted(self.pruned_now.items())},
                "evidence": list(self.evidence_of), "events": list(self.events)}

    # ------------------------------------------------------------------ inside
    def _binding(self, step: Step, state: State) -> Mapping[str, Instance]:
        """The step's binding as the operator's own party sees it: an optimizer's wrapper
        hands the original binding to the original precondition, where the guard reads it."""
        self._capture = []
        try:
            pre = step.operator.precondition
            if pre is not None:
                pre(step.binding, state)
            seen = self._capture
        finally:
            self._capture = None
        return seen[-1] if seen else step.binding

    def _evidence(self, rule: Rule, fingerprint: str, label: str, detail: dict | None) -> None:
        self.evidence_of.append({"step": label, "planned": self._failed_label, "rule": rule.id})
        rule.last_seen = self._now()
        if rule.example is None:
            rule.example = {"step": label, "detail": detail}
        if fingerprint in rule.situations:
            return
        rule.situations.append(fingerprint)
        rule.evidence += 1
        if rule.status == "candidate" and rule.evidence >= self.adopt_after:
            rule.status = "adopted"
            self._index()
            self._tell(f"adopted rule {rule.id}: {rule.operator} is not refined where {rule.describe()} "
                       f"({rule.reason}; {rule.evidence} failed situations)")

    def _contradict(self, rule: Rule, label: str, cond: dict) -> None:
        if rule.status == "candidate":
            self.rules.remove(rule)
            self._tell(f"dropped candidate rule {rule.id} ({rule.operator}: {rule.describe()}): {label} was refined")
            return
        rule.status, rule.witness = "retracted", cond
        rule.note = f"retracted {self._now()}: a plan refined {label}, which it forbids"
        self._index()
        self._tell(f"retracted rule {rule.id} ({rule.operator}: {rule.describe()}): a plan refined {label}, "
                   f"which it forbids")

    def _count_pruned(self, rule: Rule, op: str, binding: Mapping[str, Instance]) -> None:
        rule.pruned += 1
        where = self.pruned_now.setdefault(rule.id, {}).setdefault(self.where, {})
        label = _label(op, binding)
        where[label] = where.get(label, 0) + 1

    def _index(self) -> None:
        self._adopted: dict[tuple[str, str], list[Rule]] = {}
        for r in self.rules:
            if r.status == "adopted":
                self._adopted.setdefault((r.operator, r.level), []).append(r)

    def _next_id(self) -> str:
        used = {r.id for r in self.rules}
        k = len(self.rules) + 1
        while f"r{k}" in used:
            k += 1
        return f"r{k}"

    def _now(self) -> str:
        stamp = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
        return f"{stamp} ({self.context})" if self.context else stamp

    def _tell(self, message: str) -> None:
        self.events.append(message)
        if self.say is not None:
            self.say(message)


def reason_class(reason: str, detail: dict | None) -> str:
    """What failed, without the particulars: the black box's own word for it where it gave
    one (detail 'what'), else the reason with numbers and quoted names taken out."""
    if isinstance(detail, dict) and isinstance(detail.get("what"), str):
        return detail["what"]
    text = reason.rsplit("first: ", 1)[-1]
    return re.sub(r"\d+(\.\d+)?", "#", re.sub(r"'[^']*'|\"[^\"]*\"|\([^()]*\)", "…", text))[:160]


def _label(op: str, binding: Mapping[str, Instance]) -> str:
    return f"{op}({', '.join(f'{r}={i.id}' for r, i in binding.items())})"


def plan_with_rules(plan: Callable[[], Any], learner: Learner) -> Any:
    """Plan with the learned rules; where that finds no plan after a rule pruned something,
    plan again without them (the rules that pruned are then retracted if that finds one).
    The figures of both attempts are added up: the rules' cost is not hidden."""
    learner.pruned_now.clear()
    first = plan()
    learner.finish(first.success, _labels(first))
    if first.success or not learner.pruned_now:
        return first
    learner._tell(f"no plan with the learned rules ({first.status}): planning again without them")
    learner.active = False
    fired = dict(learner.pruned_now)
    try:
        second = plan()
    finally:
        learner.active = True
    learner.finish(second.success, _labels(second))
    if second.success:
        learner.pruned_now = fired
        learner.blocked("it blocked every plan (no plan with it, one without it)")
    for level, st in first.levels.items():
        mine = second.levels.get(level)
        if mine is not None:
            mine.backtracks += st.backtracks
            mine.searches += st.searches
            mine.expansions += st.expansions
            mine.generated += st.generated
            mine.time_s += st.time_s
    second.planning_time_s += first.planning_time_s
    second.planning_cpu_s = (second.planning_cpu_s or 0.0) + (first.planning_cpu_s or 0.0)
    second.extras["learning_fallback"] = {"status": first.status, "reason": first.reason,
                                          "backtracks": first.backtracks}
    return second


def _labels(result: Any) -> set[str]:
    """Every step of the plan tree, as `_label` writes it (the ids the planner bound)."""
    out: set[str] = set()

    def walk(nodes) -> None:
        for n in nodes:
            if n.step is not None:
                out.add(_label(n.step.operator.name, n.step.binding))
            walk(n.children)
    walk(result.tree)
    return out
