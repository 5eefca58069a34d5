"""Procedural knowledge: operators π : ∏ C_in → ∏ C_out (paper, section 3.2).

An operator names its input roles (with concepts, and whether each is consumed or only read),
its output roles, a level, a cost, and an implementation: a formula (a pure function) or a
black box (a solver, a simulation, an execution) that may fail or be non-deterministic.
Grounding binds top-level state instances to input roles by membership.
"""
from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from .concepts import Concept, Instance
from .state import State

FORMULA = "formula"
BLACK_BOX = "blackbox"


class OperatorFailure(Exception):
    """A black box could not produce outputs (no solution, no path, a failed execution).

    `detail`, where given, is a JSON-able dict the black box knows about the failure (a
    geometric level: the mechanism and joint values of the refuted pose, the colliding pair); the
    planner never interprets it, it carries it into the failed refinement it explains."""

    def __init__(self, reason: str, observed: State | None = None, detail: dict | None = None) -> None:
        super().__init__(reason)
        self.reason = reason
        self.observed = observed      # what the world looks like now, for executed steps
        self.detail = detail          # JSON-able, opaque to the planner


@dataclass(frozen=True)
class InputRole:
    name: str
    concept: Concept
    consumed: bool = True         # False: only read (a localization reads a camera)


@dataclass(frozen=True)
class OutputRole:
    name: str
    concept: Concept


@dataclass(frozen=True)
class Outcome:
    """What an implementation produced: instances per output role (one or several), plus
    identities of further top-level instances it consumed (wrappers use this)."""

    outputs: Mapping[str, Instance | tuple[Instance, ...]]
    removed: tuple[str, ...] = ()
    info: Mapping[str, Any] = field(default_factory=dict)

    def instances(self) -> list[Instance]:
        out: list[Instance] = []
        for value in self.outputs.values():
            out.extend(value if isinstance(value, tuple) else (value,))
        return out


@dataclass
class ApplyContext:
    """What an implementation may look at besides its inputs."""

    state: State
    params: Mapping[str, Any]
    level: str
    services: Mapping[str, Any] = field(default_factory=dict)
    # the validator's replay of a planned step: a black box may check its own record of what
    # it produced for this very input (e.g. stored trajectories) instead of computing it again
    replay: bool = False


Implementation = Callable[[Mapping[str, Instance], ApplyContext], "Outcome | Mapping[str, Any] | None"]
Precondition = Callable[[Mapping[str, Instance], State], bool]
ParameterChoices = Callable[[Mapping[str, Instance], State], Iterable[Mapping[str, Any]]]
GoalFn = Callable[["Step", Outcome], list[Concept]]
# how a wrapper's binding reads in the wrapped operator: (role, instance) -> (base, id, links)
BindingView = Callable[[str, Instance], tuple[str, str, tuple]]


@dataclass(eq=False)
class Operator:
    name: str
    level: str
    inputs: tuple[InputRole, ...]
    outputs: tuple[OutputRole, ...]
    implementation: Implementation
    cost: float = 1.0
    kind: str = FORMULA
    precondition: Precondition | None = None
    parameters: ParameterChoices | None = None
    goal: GoalFn | None = None
    description: str = ""
    origin: str = ""               # "plugin (distribution)" that registered it
    # Declared for optimizers that wrap another party's operator (the harmonizer): the
    # operator wrapped, how this one's bindings read in it (the planner's frame and the
    # validator look through it), and the optimizer's own record of the wrapping, opaque to
    # the kernel (what the optimizer needs to translate plans back).
    wraps: Operator | None = None
    binding_view: BindingView | None = None
    wrapping: Any = None

    def __post_init__(self) -> None:
        self.inputs = tuple(self.inputs)
        self.outputs = tuple(self.outputs)
        names = [r.name for r in self.inputs]
        if len(set(names)) != len(names):
            raise ValueError(f"operator {self.name!r}: duplicate input role names")
        if self.kind not in (FORMULA, BLACK_BOX):
            raise ValueError(f"operator {self.name!r}: kind must be 'formula' or 'blackbox'")

    def input(self, name: str) -> InputRole:
        return next(r for r in self.inputs if r.name == name)

    def output(self, name: str) -> OutputRole:
        return next(r for r in self.outputs if r.name == name)

    def ground(self, state: State) -> Iterator[Step]:
        """Every binding of distinct top-level instances to the input roles by membership,
        filtered by the precondition, times the parameter choices."""
        pools = []
        for role in self.inputs:
            pool = [i for i in state.of_base(role.concept.base) if role.concept.contains(i)]
            if not pool:
                return
            pools.append(pool)
        for combo in itertools.product(*pools):
            if len({i.id for i in combo}) != len(combo):
                continue
            binding = {r.name: inst for r, inst in zip(self.inputs, combo)}
            if self.precondition is not None and not self.precondition(binding, state):
                continue
            choices = self.parameters(binding, state) if self.parameters else ({},)
            for params in choices:
                yield Step(self, binding, dict(params))

    def apply(self, step: Step, state: State, services: Mapping[str, Any] | None = None,
              replay: bool = False) -> tuple[State, Outcome]:
        """Run the implementation; raise OperatorFailure when it fails, OperatorError (naming
        this operator and the plugin that registered it) when it breaks its contract or raises
        anything else: a plugin's bug is reported where it is, not as a bare AttributeError.
        `replay`: a validator replays a planned step (ApplyContext.replay)."""
        ctx = ApplyContext(state, step.params, self.level, services or {}, replay)
        try:
            result = self.implementation(step.binding, ctx)
        except (OperatorFailure, OperatorError):
            raise
        except Exception as exc:
            raise OperatorError(self, f"{type(exc).__name__}: {exc}") from exc
        if result is None:
            raise OperatorFailure(f"{self.name}: implementation returned no outputs")
        if not isinstance(result, (Outcome, Mapping)):
            raise OperatorError(self, f"implementation returned {type(result).__name__}, not an Outcome or a "
                                      f"mapping of output role -> Instance")
        outcome = result if isinstance(result, Outcome) else Outcome(dict(result))
        wrong = {r: type(v).__name__ for r, v in outcome.outputs.items()
                 if not all(isinstance(i, Instance) for i in (v if isinstance(v, tuple) else (v,)))}
        if wrong:
            raise OperatorError(self, "output roles must hold Instances (or tuples of them); got "
                                + ", ".join(f"{r}: {t}" for r, t in sorted(wrong.items())))
        missing = [r.name for r in self.outputs if r.name not in outcome.outputs]
        if missing:
            raise OperatorFailure(f"{self.name}: no value for output roles {missing}")
        consumed = [step.binding[r.name].id for r in self.inputs if r.consumed]
        return state.replaced(list(consumed) + list(outcome.removed), outcome.instances()), outcome


class OperatorError(RuntimeError):
    """An operator's implementation broke its contract or raised: names the operator, its
    level and the plugin that registered it (`origin`)."""

    def __init__(self, op: Operator, message: str) -> None:
        self.operator = op.name
        where = f" from {op.origin}" if op.origin else ""
        super().__init__(f"operator {op.name!r} (level {op.level}){where}: {message}")


@dataclass(frozen=True, eq=False)
class Step:
    """A grounded operator: the operator, its input binding and its parameter choices."""

    operator: Operator
    binding: Mapping[str, Instance]
    params: Mapping[str, Any] = field(default_factory=dict)

    def key(self) -> tuple:
        """Identity of the choice, independent of instance details: op, bound ids, params."""
        return (self.operator.name,
                tuple(sorted((r, i.id) for r, i in self.binding.items())),
                tuple(sorted((k, _hashable(v)) for k, v in self.params.items())))

    def label(self) -> str:
        args = ", ".join(f"{r}={i.id}" for r, i in self.binding.items())
        extra = ", ".join(f"{k}={v}" for k, v in self.params.items())
        return f"{self.operator.name}({args}{'; ' + extra if extra else ''})"

    def to_json(self) -> dict:
        return {"operator": self.operator.name, "level": self.operator.level,
                "bindings": {r: i.id for r, i in self.binding.items()},
                "params": {k: _jsonable(v) for k, v in self.params.items()}}


def _hashable(v: Any) -> Any:
    try:
        hash(v)
        return v
    except TypeError:
        return repr(v)


def _jsonable(v: Any) -> Any:
    if isinstance(v, (str, int, float, bool)) or v is None:
        return v
    if isinstance(v, (tuple, list)):
        return [_jsonable(x) for x in v]
    return repr(v)
