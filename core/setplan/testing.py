"""Test tools: a discrete executor that injects seeded failures, and installing plugin
distributions into a throw-away folder.

This is a test tool, not the product's execution: it runs a bottom-level step with the
operator's own implementation and, with probability `failure_rates[operator name]`, reports
an observation in which the step's outputs did not happen (the state before the step).
"""
from __future__ import annotations

import random
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

from .domain import Domain
from .operators import Outcome, Step
from .planning.executor import Executor
from .state import State


class DiscreteTestExecutor(Executor):
    """An `Executor` for formula domains that fails steps at seeded rates."""

    def __init__(self, domain: Domain, failure_rates: Mapping[str, float] | None = None,
                 seed: int = 0) -> None:
        self.domain = domain
        self.failure_rates = dict(failure_rates or {})
        for name, p in self.failure_rates.items():
            if not 0.0 <= p <= 1.0:
                raise ValueError(f"failure rate of {name!r} must be within [0, 1], got {p}")
        self._rng = random.Random(seed)
        self.log: list[tuple[str, bool]] = []       # (step label, succeeded)

    @property
    def failures(self) -> int:
        return sum(1 for _, ok in self.log if not ok)

    def execute(self, step: Step, state: State, predicted: Outcome) -> State:
        after, _ = step.operator.apply(step, state, self.domain.services)
        p = self.failure_rates.get(step.operator.name, 0.0)
        failed = p > 0.0 and self._rng.random() < p
        self.log.append((step.label(), not failed))
        return state if failed else after


def pip_install_target(sources: Sequence[Path], target: Path, timeout_s: float = 300.0) -> None:
    """`pip install --no-deps --target TARGET SOURCES...` into a folder a test puts on sys.path
    (the installing environment stays untouched); without build isolation where this
    environment can build wheels itself (no network needed), else with it."""
    try:
        import wheel  # noqa: F401
        isolation = ["--no-build-isolation"]
    except ImportError:
        isolation = []
    cmd = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", *isolation,
           "--target", str(target), *map(str, sources)]
    done = subprocess.run(cmd, check=False, capture_output=True, text=True, timeout=timeout_s)
    if done.returncode != 0:
        raise RuntimeError(f"pip install into {target} failed:\n{done.stdout}{done.stderr}")


def check_plan_file(path: str | Path) -> dict:
    """The plan file at `path`, asserted to be what the format promises: `schema_version`, valid
    against the published schema (docs/schema/plan.schema.json) by the reference validator
    (`jsonschema`, a dev dependency) and readable by the kernel's own reader. For every test
    that writes a plan file."""
    import json

    import jsonschema

    from .plan_file import SCHEMA_FILE, SCHEMA_VERSION, load_plan_json
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    assert data.get("schema_version") == SCHEMA_VERSION, f"{path}: schema_version {data.get('schema_version')!r}"
    schema = json.loads(SCHEMA_FILE.read_text(encoding="utf-8"))
    error = jsonschema.exceptions.best_match(jsonschema.Draft7Validator(schema).iter_errors(data))
    assert error is None, f"{path}: {error.json_path}: {error.message[:300]}"
    return load_plan_json(path)
