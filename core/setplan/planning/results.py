"""Plan results: status, the plan tree (with failed refinements and why), the flat bottom
plan and per-level figures. A failed plan is a result, not an exception."""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Any

from ..operators import Step


class PlanStatus(StrEnum):
    """How a planning run ended. A `str` whose value is the name JSON and the command line
    use, so `status == "success"`, f-strings and plan files read as before."""

    SUCCESS = "success"            # a plan that meets the goal (in the world, where an executor judged it)
    NO_PLAN = "no-plan"            # every refinement was tried and failed
    UNREACHABLE = "unreachable"    # a goal part no operator produces (found before any search)
    LIMIT = "limit"                # a search limit, the backtrack limit or a spent budget of failures
    TIMEOUT = "timeout"            # the caller's wall-clock timeout
    FAILED = "failed"              # planned, but the goal does not hold (the end state, or the executor's check)


@dataclass
class LevelStats:
    steps: int = 0
    searches: int = 0
    expansions: int = 0
    generated: int = 0
    backtracks: int = 0
    time_s: float = 0.0
    reused: int = 0              # sub-problems solved by replaying an earlier refinement

    def to_json(self) -> dict:
        return {"steps": self.steps, "searches": self.searches, "expansions": self.expansions,
                "generated": self.generated, "backtracks": self.backtracks,
                "time_s": round(self.time_s, 6), "reused": self.reused}


@dataclass
class FailedRefinement:
    step: str
    level: str
    reason: str
    partial: list[PlanNode] = field(default_factory=list)
    situation: int = 0           # the level's state (as its search saw it) the step failed in
    # what the black box said about the failure that explains this one (JSON-able, opaque to
    # the planner; a geometric level: the refuted configuration), see search.SearchResult
    detail: dict | None = None

    def to_json(self) -> dict:
        out = {"step": self.step, "level": self.level, "reason": self.reason,
               "partial": [n.to_json() for n in self.partial]}
        if self.detail is not None:
            out["detail"] = self.detail
        return out


@dataclass
class PlanNode:
    """One step of some level, with the detailed steps that refined it."""

    level: str
    step: Step | None            # None for a closing node ("meet the goal on this level")
    label: str
    inputs: dict[str, Any] = field(default_factory=dict)        # role -> bound Instance
    outputs: list[Any] = field(default_factory=list)             # produced Instances
    goal: list[Any] = field(default_factory=list)                # concepts handed down
    children: list[PlanNode] = field(default_factory=list)
    failed: list[FailedRefinement] = field(default_factory=list)
    executed: bool = False
    info: dict[str, Any] = field(default_factory=dict)
    # an executed run: the observed state this step was planned from where the world had
    # deviated from the plan just before it (a failed execution); validation resumes there
    resumed_from: Any = None

    def dismissed(self) -> PlanNode:
        """This node as part of a thrown-away plan (a failed refinement's partial plan): the
        same tree without its trajectories, which a long search would otherwise keep once per
        failure - gigabytes at 60 parts. What names each trajectory stays: its scalar fields
        joined by ':' (whatever the level's operators put there)."""
        info = {k: v for k, v in self.info.items() if k != "trajectories"}
        if "trajectories" in self.info:
            info["phases"] = [":".join(str(v) for v in t.values() if isinstance(v, (str, int, float, bool)))
                              for t in self.info["trajectories"] if isinstance(t, dict)]
        return replace(self, info=info, children=[c.dismissed() for c in self.children],
                       failed=[replace(f, partial=[p.dismissed() for p in f.partial]) for f in self.failed])

    def to_json(self, at: Mapping[int, int] | None = None) -> dict:
        """The node as the plan file has it; `at` maps a bottom-level node (by id()) to its
        index in the flat plan, which then holds its trajectories (they appear once in the
        file: the node refers to them as `trajectories_at`)."""
        data = {"level": self.level, "step": self.label,
                "bindings": {r: i.id for r, i in self.inputs.items()},
                "children": [c.to_json(at) for c in self.children],
                "failed": [f.to_json() for f in self.failed]}
        if self.step is not None:
            data["operator"] = self.step.operator.name
            data["params"] = self.step.to_json()["params"]
        if self.executed:
            data["executed"] = True
        if "trajectories" in self.info and at is not None and id(self) in at:
            data["trajectories_at"] = at[id(self)]
        elif "trajectories" in self.info:
            data["trajectories"] = self.info["trajectories"]
        elif "phases" in self.info:
            data["phases"] = self.info["phases"]
        return data


@dataclass
class PlanResult:
    status: PlanStatus                       # a str given here becomes its PlanStatus (ValueError if none)
    reason: str = ""
    tree: list[PlanNode] = field(default_factory=list)
    plan: list[Step] = field(default_factory=list)     # the flat bottom-level plan
    bottom_level: str = ""
    levels: dict[str, LevelStats] = field(default_factory=dict)
    planning_time_s: float = 0.0
    execution_time_s: float = 0.0
    final_state: Any = None
    domain_name: str = ""
    optimized: bool = False
    extras: dict[str, Any] = field(default_factory=dict)
    # the flat plan read in the original domain (StepRefs), where the domain was harmonized:
    # what the validator replays; set by whoever knows the translation (the CLI's plan_once)
    original_plan: list[Any] | None = None
    # CPU seconds of the planning (execution excluded): what load on a shared machine does
    # not distort, unlike planning_time_s
    planning_cpu_s: float = 0.0

    def __post_init__(self) -> None:
        # every producer's status, literal or member, is one of the statuses readers handle
        self.status = PlanStatus(self.status)

    @property
    def success(self) -> bool:
        return self.status == PlanStatus.SUCCESS

    @property
    def plan_length(self) -> int:
        return len(self.plan)

    @property
    def backtracks(self) -> int:
        return sum(s.backtracks for s in self.levels.values())

    def steps_at(self, level: str) -> list[PlanNode]:
        out: list[PlanNode] = []

        def walk(nodes: list[PlanNode]) -> None:
            for n in nodes:
                if n.level == level and n.step is not None:
                    out.append(n)
                walk(n.children)
        walk(self.tree)
        return out

    def _flat_json(self, trajectories: bool = True) -> list[dict]:
        nodes = self.steps_at(self.bottom_level)
        if len(nodes) != len(self.plan):
            return [s.to_json() for s in self.plan]
        out = []
        for node in nodes:
            data = node.step.to_json()
            if trajectories and "trajectories" in node.info:
                data["trajectories"] = node.info["trajectories"]
            out.append(data)
        return out

    def _trajectory_index(self) -> dict[int, int] | None:
        """Bottom-level node (by id()) -> its index in the flat plan, where the plan file keeps
        its trajectories; None where tree and plan do not line up (then the tree keeps them)."""
        nodes = self.steps_at(self.bottom_level)
        return {id(n): k for k, n in enumerate(nodes)} if len(nodes) == len(self.plan) else None

    def _original_json(self) -> list[dict]:
        """The flat plan in the original domain's ids (levels, params and trajectories as
        the harmonized steps have them; only bindings differ)."""
        harmonized = self._flat_json()
        out = []
        for ref, step in zip(self.original_plan or [], harmonized):
            out.append(dict(step, operator=ref.operator, bindings=dict(ref.bindings)))
        return out

    def to_json(self, valid: bool | None = None, validation: str = "") -> dict:
        translated = self.optimized and self.original_plan is not None \
            and len(self.original_plan) == len(self.plan)
        index = self._trajectory_index()
        return {
            "success": self.success, "status": str(self.status), "reason": self.reason,
            "valid": valid, "validation": validation,
            "domain": self.domain_name, "optimized": self.optimized,
            "plan_length": self.plan_length, "backtracks": self.backtracks,
            "planning_time_s": round(self.planning_time_s, 6),
            "planning_cpu_s": round(self.planning_cpu_s, 6),
            "execution_time_s": round(self.execution_time_s, 6),
            "bottom_level": self.bottom_level,
            "levels": {k: v.to_json() for k, v in self.levels.items()},
            # `plan`: the original domain's ids (what the validator replays); `plan_optimized`:
            # the same steps in the harmonized domain's ids (None for an original run)
            # every trajectory once: in `plan`; the tree's bottom-level nodes refer to it
            "plan": self._original_json() if translated else self._flat_json(),
            "plan_optimized": self._flat_json(trajectories=False) if self.optimized else None,
            "tree": [n.to_json(index) for n in self.tree],
            **({"extras": self.extras} if self.extras else {}),
        }
