"""An independent plan validator.

It shares no bookkeeping with the planner: it replays a bottom-level plan from the initial
state, binding instances by identity and checking every input concept, precondition and
the goal itself; and it checks each abstract step of a plan tree against its refinement
with the paper's refinement predicate, on the instances actually bound and produced.
A black box replayed here is told so (ApplyContext.replay): it may check its own record of
the step (the geometric level checks its stored trajectories: continuous, collision-free,
consistent with the state they lead to) instead of computing it again.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..concepts import FiniteSet
from ..domain import Domain
from ..operators import OperatorFailure, Step
from ..refinement import Signature, check_refinement
from ..state import State


@dataclass(frozen=True)
class StepRef:
    """A plan step by name: operator, role -> instance id, parameters."""

    operator: str
    bindings: Mapping[str, str]
    params: Mapping[str, Any] = field(default_factory=dict)

    @staticmethod
    def of(step: Step) -> StepRef:
        return StepRef(step.operator.name, {r: i.id for r, i in step.binding.items()}, dict(step.params))

    @staticmethod
    def from_json(data: Mapping[str, Any]) -> StepRef:
        return StepRef(data["operator"], dict(data["bindings"]), dict(data.get("params", {})))


@dataclass
class ValidationReport:
    valid: bool
    problem: str = ""
    step_index: int | None = None
    final_state: State | None = None
    undecidable: bool = False       # a concept kind could not decide an inclusion: not proven
    # executed runs: steps whose refinement holds a recovery from a deviation of the world
    # (a step planned from an observed state): the relation is not checked there
    unchecked: tuple[str, ...] = ()

    def __bool__(self) -> bool:
        return self.valid


def validate_plan(domain: Domain, steps: Iterable[StepRef | Step], level: str | None = None,
                  check_goal: bool = True, resume: Mapping[int, State] | None = None) -> ValidationReport:
    """Replay `steps` from the domain's initial state on `level` (default: the bottom level).
    `resume` (an executed run): step index -> the observed state the step was planned from,
    where the world had deviated just before it; the replay goes on from there, since what an
    executor's world did between two steps is no step of the plan."""
    level = level or domain.levels[-1]
    ops = {op.name: op for op in domain.operators_at(level)}
    state = domain.initial
    resume = resume or {}
    for k, raw in enumerate(steps):
        state = resume.get(k, state)
        ref = StepRef.of(raw) if isinstance(raw, Step) else raw
        op = ops.get(ref.operator)
        if op is None:
            return ValidationReport(False, f"step {k}: no operator {ref.operator!r} on level {level}", k, state)
        binding = {}
        for role in op.inputs:
            ident = ref.bindings.get(role.name)
            if ident is None:
                return ValidationReport(False, f"step {k} {ref.operator}: role {role.name!r} is unbound", k, state)
            inst = state.get(ident)
            if inst is None:
                return ValidationReport(False, f"step {k} {ref.operator}: {ident!r} is not a top-level "
                                               f"instance of the state", k, state)
            if not role.concept.contains(inst):
                return ValidationReport(False, f"step {k} {ref.operator}: {ident!r} is not in the concept of "
                                               f"role {role.name!r}", k, state)
            binding[role.name] = inst
        if len({i.id for i in binding.values()}) != len(binding):
            return ValidationReport(False, f"step {k} {ref.operator}: one instance bound to two roles", k, state)
        if op.precondition is not None and not op.precondition(binding, state):
            return ValidationReport(False, f"step {k} {ref.operator}: precondition does not hold", k, state)
        if op.parameters is not None and dict(ref.params) not in [dict(c) for c in op.parameters(binding, state)]:
            return ValidationReport(False, f"step {k} {ref.operator}: parameters {dict(ref.params)} are not "
                                           f"among the operator's choices in this state", k, state)
        try:
            # a black box checks what it planned for this input where it can (replay)
            after, outcome = op.apply(Step(op, binding, dict(ref.params)), state, domain.services, replay=True)
        except OperatorFailure as exc:
            return ValidationReport(False, f"step {k} {ref.operator}: operator failed: {exc.reason}", k, state)
        bad = output_problem(op, outcome)
        if bad:
            return ValidationReport(False, f"step {k} {bad}", k, state)
        state = after
    if check_goal and not domain.goal_holds(state):
        return ValidationReport(False, "the final state does not meet the goal", None, state)
    return ValidationReport(True, "", None, state)


def output_problem(op, outcome) -> str:
    """Why an operator's outcome is outside its declared output concepts ("" if it is not).
    Names the operator and the plugin that registered it: a model that promises one thing
    and produces another is that plugin's error, not the planner's."""
    where = f"operator {op.name!r}" + (f" from {op.origin}" if op.origin else "")
    for role in op.outputs:
        value = outcome.outputs.get(role.name)
        for inst in value if isinstance(value, tuple) else (value,):
            if not role.concept.contains(inst):
                return (f"{where}: output {role.name!r} produced {inst!r}, which is not in its "
                        f"declared concept {role.concept.describe()}")
    return ""


def validate_tree(result) -> ValidationReport:
    """Check every abstract step of `result.tree` against its refinement (section 3.2). Where
    the world deviated inside a refinement (an executed run re-planned from what it observed:
    a child with `resumed_from`), the network also undoes what the world did to instances the
    abstract step never named, so the relation is not asked of it (`unchecked` names it)."""
    unchecked: list[str] = []

    def visit(nodes) -> ValidationReport | None:
        for node in nodes:
            if node.step is not None and any(c.resumed_from is not None for c in node.children):
                unchecked.append(f"{node.level} step {node.label}")
            elif node.step is not None and node.children:
                verdict = check_refinement(_abstract_signature(node), _network_signature(node))
                if not verdict:
                    return ValidationReport(False, f"{node.level} step {node.label}: {verdict.explain()}",
                                            undecidable=verdict.status == "undecidable")
            bad = visit(node.children)
            if bad is not None:
                return bad
        return None
    bad = visit(result.tree)         # a failing report is falsy: test for None, not truth
    return bad if bad is not None else ValidationReport(True, unchecked=tuple(unchecked))


def _singleton(inst) -> FiniteSet:
    return FiniteSet(inst.base, [inst])


def _view(step, role: str | None, inst) -> tuple[str, str, tuple]:
    """What a bound or produced instance stands for: (class, identity, holders it is in).

    An optimized domain's operator may define `binding_view(role, instance)`: a harmonized
    domain binds a holder through one of its elements, and that binding reads the holder
    (its own class), not the element. Without it an instance stands for itself."""
    view = step.operator.binding_view if step is not None else None
    return view(role, inst) if view is not None else (inst.base, inst.id, ())


def _as_input(inst, base: str, ident: str) -> FiniteSet:
    """An input as a concept of its class: the instance itself, or the holder it stands for."""
    if base == inst.base and ident == inst.id:
        return _singleton(inst)
    return FiniteSet(base, [f"{base}:{ident}"])


def _abstract_inputs(node) -> tuple[dict, dict]:
    inputs: dict[tuple[str, str], Any] = {}
    within: dict[tuple[str, str], tuple] = {}
    for role, inst in node.inputs.items():
        base, ident, links = _view(node.step, role, inst)
        if inst.empty and (base, ident) == (inst.base, inst.id):
            continue                              # a "no object" element: the ∅ extension
        inputs.setdefault((base, ident), _as_input(inst, base, ident))
        within[(base, ident)] = tuple(links)
    return inputs, within


def _abstract_signature(node) -> Signature:
    inputs, _ = _abstract_inputs(node)
    outputs = tuple((f"goal{k}", c) for k, c in enumerate(node.goal))
    return Signature(tuple((f"{b}:{i}", c) for (b, i), c in inputs.items()), outputs, node.label)


def _network_signature(node) -> Signature:
    """External inputs and final outputs of the children, as the instances bound and made.
    "No object" elements are the ∅ extension, not inputs of their class. A child that binds
    a holder reads the holder; the abstract step's own inputs nested in that holder are read
    through it (so they count once, as themselves)."""
    abstract, within = _abstract_inputs(node)
    produced: set[tuple[str, str]] = set()
    inputs: dict[tuple[str, str], Any] = {}
    finals: dict[str, Any] = {}
    for child in _leaves_of_level(node):
        for role, inst in child.inputs.items():
            base, ident, _links = _view(child.step, role, inst)
            key = (base, ident)
            if key in produced or key in inputs:
                continue
            if inst.empty and key == (inst.base, inst.id):
                continue
            inputs[key] = _as_input(inst, key[0], key[1])
            if key != (inst.base, inst.id):       # a holder: abstract inputs read through it
                for akey, links in within.items():
                    if key in links and akey not in inputs and akey not in produced:
                        inputs[akey] = abstract[akey]
            finals.setdefault(inst.id, inst)
        for inst in child.outputs:
            base, ident, links = _view(child.step, None, inst)
            produced.add((base, ident))
            produced.update(tuple(link) for link in links)
            finals[inst.id] = inst
    for inst in node.inputs.values():
        finals.setdefault(inst.id, inst)
    return Signature(tuple((f"{b}:{i}", c) for (b, i), c in inputs.items()),
                     tuple((i, _singleton(x)) for i, x in finals.items()), "network")


def _leaves_of_level(node):
    """The direct refinement: children steps, including those of closing nodes."""
    out = []
    for child in node.children:
        if child.step is not None:
            out.append(child)
        else:
            out.extend(_leaves_of_level(child))
    return out
