"""The optimized domain's description on disk: the report and the translated initial state.

JSON only (no code, no pickle): operators are code and are rebuilt by composing the domain
again; the file is for inspection, for `setplan explain`, and for checking the translation.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from setplan.concepts import Instance
from setplan.domain import Domain
from setplan.files import ReadError, read_checked, write_atomic
from setplan.state import State

from .explain import explain_report
from .harmonize import REPORT_KEY

FORMAT = "setplan-harmonized-domain/1"


def describe(domain: Domain) -> dict:
    """A JSON-able description of a (harmonized or unchanged) domain."""
    report = domain.notes.get(REPORT_KEY, {"changed": False, "reason": "not harmonized"})
    original = domain.original
    return {
        "format": FORMAT,
        "name": domain.name,
        "levels": list(domain.levels),
        "bases": {n: {"description": b.description, "with_empty": b.with_empty}
                  for n, b in sorted(domain.bases.items())},
        "goal": [repr(c) for c in domain.goal],
        "operators": [{"name": op.name, "level": op.level, "cost": op.cost, "kind": op.kind,
                       "wrapped": op.wraps is not None,
                       "inputs": {r.name: repr(r.concept) for r in op.inputs},
                       "outputs": {r.name: repr(r.concept) for r in op.outputs}}
                      for op in domain.operators],
        "report": report,
        "initial": domain.initial.to_json(),
        "original_initial": original.initial.to_json() if original is not None else None,
    }


MAX_FILE_BYTES = 256 * 2**20       # a 60-part domain's description is a few MB


def save(domain: Domain, path: str | Path) -> Path:
    """Write the description whole or not at all (setplan.files.write_atomic)."""
    return write_atomic(path, json.dumps(describe(domain), indent=2, ensure_ascii=False))


def read_description(path: str | Path) -> dict:
    """The JSON object of a file `save` wrote; ReadError naming the file on anything else (a FIFO,
    a device, a file too large, not JSON, not a harmonized domain description)."""
    raw = read_checked(path, "harmonized domain file", MAX_FILE_BYTES)
    try:
        data = json.loads(raw.decode("utf-8"))
    except (ValueError, RecursionError) as exc:
        raise ReadError(path, f"is not JSON: {str(exc)[:120]}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise ReadError(path, f"is not a harmonized domain description (format {found!r}; "
                              f"`setplan optimize --out FILE` writes one)")
    return data


@dataclass
class HarmonizedDescription:
    """What `load` gives back: inspectable, not plannable."""

    name: str
    levels: list[str]
    bases: dict[str, dict]
    goal: list[str]
    operators: list[dict]
    report: dict
    initial: State
    original_initial: State | None
    raw: dict = field(default_factory=dict, repr=False)

    @property
    def changed(self) -> bool:
        return bool(self.report.get("changed"))

    def explain(self) -> str:
        return explain_report(self.report, title=self.name)


def load(path: str | Path) -> HarmonizedDescription:
    data: dict[str, Any] = read_description(path)

    def state(items):
        return None if items is None else State([Instance.from_json(i) for i in items])

    return HarmonizedDescription(data["name"], data["levels"], data["bases"], data["goal"],
                                 data["operators"], data["report"], state(data["initial"]),
                                 state(data.get("original_initial")), data)


def explain_file(path: str | Path) -> str:
    """Render a file written by `save` (JSON only). Here, not in explain.py: reading files is
    this module's, and explain.py renders reports without importing it (no import cycle)."""
    data = read_description(path)             # checked: a FIFO, /dev/zero or a plan file is one error
    report = data.get("report")
    return explain_report(report if isinstance(report, dict) else {}, title=str(data.get("name", "")))
