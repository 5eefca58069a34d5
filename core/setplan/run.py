"""One run of the use case, for Python users and the commands alike: compose the product's
domain, plan, read the plan back in the original domain's ids, validate plan and refinement
tree, execute with a named executor. `Kernel.run` returns a `RunResult`; `setplan plan`,
`bench` and `demo` are shells over the same function, so their JSON is the same."""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from .domain import Domain
from .operators import FORMULA
from .plan_file import plan_document
from .planning import PlanResult, plan, validate_plan, validate_tree
from .planning.hierarchical import plans_collector
from .planning.validator import ValidationReport

if TYPE_CHECKING:
    from .kernel import Kernel

DEFAULT_LEVELS = ["L0", "L1"]


@dataclass
class RunResult:
    """What one run gives: the composed domain, the planner's result, the validation report
    (None where there is no plan to validate)."""

    domain: Domain
    result: PlanResult
    report: ValidationReport | None

    @property
    def success(self) -> bool:
        return self.result.success and self.valid is not False

    @property
    def valid(self) -> bool | None:
        return None if self.report is None else self.report.valid

    def to_json(self) -> dict:
        """The plan file: what `setplan plan --json` writes."""
        return plan_document(                         # versioned: docs/schema/plan.schema.json
            self.result.to_json(valid=self.valid, validation=validation_text(self.report)))

    def __iter__(self):             # `domain, result, report = plan_once(...)` keeps working
        return iter((self.domain, self.result, self.report))


def validation_text(report: ValidationReport | None) -> str:
    """The plan file's `validation`: the problem of an invalid plan; for a valid executed run,
    the steps whose refinement held a recovery and so were not checked against the relation."""
    if report is None:
        return ""
    if report.valid and report.unchecked:
        return "refinement relation not checked where the world deviated: " + "; ".join(report.unchecked)
    return report.problem


def default_product(kernel: Kernel, name: str | None) -> str:
    """The product asked for, or the only one installed."""
    if name:
        return name
    products = kernel.products()
    if len(products) != 1:
        raise ValueError(f"give --product; installed products: {products or 'none'}"
                         + kernel.not_allowed_hint())
    return products[0]


def executor_levels(kernel: Kernel, product: str, params: dict, execute: str,
                    cell: str | None = None) -> list[str]:
    """The levels an executed run plans on when none are given: those the executor declares
    (`levels=` at registration), else every level the composed domain has operators on (an
    executor runs the bottom-level plan, so it needs the deepest refinement there is)."""
    item = kernel.registered("executor").get(execute)
    declared = item.extra.get("levels") if item is not None else None
    if declared:
        return list(declared)
    domain = kernel.compose(product, cell=cell, optimize=False, **params)
    return [level for level in domain.levels if domain.operators_at(level)]


def resolve_levels(kernel: Kernel, product: str, params: dict, levels: Sequence[str] | None,
                   execute: str | None = None, cell: str | None = None) -> list[str]:
    """The levels a run plans on: those given, else L0,L1, or with an executor every level
    it needs (what `setplan plan` and `Kernel.run` do alike)."""
    if levels:
        return list(levels)
    return executor_levels(kernel, product, params, execute, cell) if execute else list(DEFAULT_LEVELS)


def check_levels_have_operators(domain: Domain) -> None:
    """A chosen level without operators cannot refine anything: say so, instead of letting
    the search fail there with a reason that blames something else."""
    empty = [level for level in domain.levels if not domain.operators_at(level)]
    if empty:
        have = [level for level in domain.levels if domain.operators_at(level)]
        raise ValueError(f"level {empty[0]} has no operators (levels with operators here: "
                         f"{', '.join(have) or 'none'}); leave {empty[0]} out of --levels")


def formula_skeleton_level(domain: Domain) -> str:
    """The deepest level whose operators are all formulas: what an executed run is
    checked on (black boxes below it ran against observations, not the model)."""
    formula = [lv for lv in domain.levels if all(op.kind == FORMULA for op in domain.operators_at(lv))]
    return formula[-1] if formula else domain.levels[-1]


def plan_once(kernel: Kernel, product: str, params: dict | None, optimize: bool,
              levels: Sequence[str] | None, seed: int, algorithm: str = "astar",
              execute: str | None = None, noise: float = 0.05, record: str | None = None,
              progress: Callable[[str], None] | None = None, heuristic: str = "goal-count",
              reduction: bool = True, cell: str | None = None, fault: str | None = None,
              fault_file: str | None = None,
              reuse: bool = True, learn: str | None = None, workers: int = 1,
              scheduler: str | None = None) -> RunResult:
    """Compose, plan (and execute) once.

    `fault` and `fault_file` go to the executor as options (the executor knows its fault kinds
    and reads the file).
    `params` are the product's and cell's parameters (checked by the kernel against what
    they declare); the run's seed and noise go along (a cell that samples its geometric world
    with them plans in the world its executor then runs in). `learn`: a rules file read (where
    it exists), used, extended and written back (planning/learning.py). `workers` > 1 (K local
    processes) or `scheduler` (a Dask cluster's address): a black box's deferred answers are
    computed by them while the planner goes on (planning/parallel.py; the same plan)."""
    learner = None
    if learn:
        from .planning.learning import Learner
        given = ", ".join(f"{k}={v}" for k, v in sorted((params or {}).items()))
        learner = Learner.from_file(learn, context=f"{product}{' ' + given if given else ''}, seed {seed}")
    params = dict(params or {}, seed=seed, noise=noise)
    faults = {k: v for k, v in (("fault", fault), ("fault_file", fault_file)) if v}
    if execute:                  # the executor's own check of its options, before any work
        kernel.check_executor(execute, record=record, **faults)
    domain = kernel.compose(product, cell=cell, levels=levels, optimize=optimize, learned=learner, **params)
    check_levels_have_operators(domain)
    executor = None
    if execute:
        executor = kernel.executor(execute, domain, seed=seed, noise=noise, record=record,
                                   **faults)
        executor.start()
    elif faults:
        flag = f"--fault {fault}" if fault else f"--fault-file {fault_file}"
        raise ValueError(f"{flag}: faults are injected into an executed run (give --execute)")
    def planned():
        return plan(domain, algorithm=algorithm, heuristic=heuristic, executor=executor, progress=progress,
                    reduction=reduction, reuse=reuse, learner=learner, workers=workers,
                    scheduler=scheduler)
    if learner is None:
        result = planned()
    elif executor is None:          # no plan with the rules: again without them (learning.py)
        from .planning.learning import plan_with_rules
        result = plan_with_rules(planned, learner)
    else:
        result = planned()
    if learner is not None:
        result.extras["learning"] = dict(learner.report(), file=str(learn))
        learner.save(learn)
    describe = kernel.registered("exporter").get("scene")      # the 3D scene `setplan view` draws
    if describe is not None and "scene" not in result.extras:
        result.extras["scene"] = describe.value(domain)
    result.extras.setdefault("run", composed_with(domain))     # what rebuilds this world (`setplan replay`)
    if domain.translation is not None and domain.translation.report is not None:
        result.extras["optimization"] = dict(domain.translation.report)   # what was re-expressed, why
    if executor is not None:
        result.extras["execution"] = executor.finish()     # timings, localization errors, recordings
    # the plan's objects live on while it is validated: as while planning, a domain of
    # formulas only is checked without cyclic collections walking them
    with plans_collector(all(op.kind == FORMULA for op in domain.operators)):
        report = _validate(domain, result, executed=executor is not None)
    return RunResult(domain, result, report)


def composed_with(domain: Domain) -> dict:
    """The product, cell and parameters the domain was composed with (the run's seed and
    noise apart), JSON-able: a reader of the plan file rebuilds the same world from them."""
    params = dict(domain.notes.get("params") or {})
    seed, noise = params.pop("seed", None), params.pop("noise", None)
    return {"product": domain.notes.get("product"), "cell": domain.notes.get("cell"),
            "params": {k: v if isinstance(v, (str, int, float, bool, type(None))) else str(v)
                       for k, v in sorted(params.items())},
            "seed": seed, "noise": noise}


def _validate(domain: Domain, result: PlanResult, executed: bool) -> ValidationReport | None:
    """Read the plan back in the original domain's ids and replay it there; then check that
    every refinement meets the paper's relation."""
    translate = domain.translation.plan if domain.translation is not None else None
    if translate is not None and result.plan:
        result.original_plan = translate(result.plan)     # the plan JSON's `plan`
    if not result.success:
        return None
    original = domain.original or domain
    if not executed:
        report = validate_plan(original, result.original_plan if translate else result.plan)
    else:
        # what ran was re-planned from observations: check its skeleton on the deepest
        # formula level against the original domain, from the initial state and, after each
        # deviation of the world (a failed execution), from the observed state it resumed in
        level = formula_skeleton_level(domain)
        nodes = result.steps_at(level)
        refs = [n.step for n in nodes]
        read = domain.translation.state if domain.translation is not None else (lambda s: s)
        resume = {k: read(n.resumed_from) for k, n in enumerate(nodes) if n.resumed_from is not None}
        report = validate_plan(original, translate(refs) if translate else refs, level=level, resume=resume)
    if report.valid:
        tree = validate_tree(result)
        report = replace(report, unchecked=tree.unchecked) if tree.valid else tree
    return report


def run(kernel: Kernel, product: str, levels: Sequence[str] | None = None, optimize: bool = True,
        seed: int = 0, execute: str | None = None, noise: float = 0.05, record: str | None = None,
        cell: str | None = None, fault: str | None = None, algorithm: str = "astar",
        heuristic: str = "goal-count", reduction: bool = True, reuse: bool = True,
        progress: Callable[[str], None] | None = None, learn: str | None = None, **params: Any) -> RunResult:
    """`Kernel.run`: what `setplan plan` does, with the CLI's defaults (levels L0,L1, or every
    level an executor needs when `execute` names one)."""
    levels = resolve_levels(kernel, product, params, levels, execute, cell)
    return plan_once(kernel, product, params, optimize, levels, seed, algorithm=algorithm,
                     execute=execute, noise=noise, record=record, progress=progress,
                     heuristic=heuristic, reduction=reduction, cell=cell, fault=fault, reuse=reuse,
                     learn=learn)
