"""Learned rules on disk: a readable YAML file (`setplan plan --learn FILE`, `setplan rules FILE`).

Each rule keeps its operator and level, its condition (as data and as the concept it is),
the reason the geometric level gave, its evidence (how many distinct failed situations,
their fingerprints, one failed pose), when it was first and last seen, and its status:
`candidate` (proposed, not used yet), `adopted` (used as a precondition) or `retracted`
(contradicted: a plan refined a step it forbids, or it blocked every plan; kept with the
message that says so, never used again). Read with yaml.safe_load only; a file that is not
such a document is an error naming the file, and nothing is overwritten.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .lifting import Condition, describe

VERSION = 1
STATUSES = ("candidate", "adopted", "retracted")
KEEP_SITUATIONS = 50            # fingerprints kept per rule (the count goes on)


class RulesFileError(ValueError):
    """A rules file that cannot be read as one: names the file and what is wrong."""


@dataclass
class Rule:
    id: str
    operator: str
    level: str
    condition: dict[str, Condition]
    reason: str
    status: str = "candidate"
    evidence: int = 0
    situations: list[str] = field(default_factory=list)
    first_seen: str = ""
    last_seen: str = ""
    example: dict | None = None         # one failed step: its label and the refuted pose (detail)
    pruned: int = 0                     # steps it kept out of searches, all runs together
    note: str = ""                      # why it was retracted
    witness: dict[str, Condition] | None = None    # the refined binding that contradicted it

    def describe(self) -> str:
        return describe(self.condition)

    def to_yaml(self) -> dict:
        out: dict[str, Any] = {"id": self.id, "operator": self.operator, "level": self.level,
                               "status": self.status, "condition": self.condition,
                               "concept": f"{self.operator} is not refined where {self.describe()}",
                               "reason": self.reason, "evidence": self.evidence,
                               "evidence_situations": list(self.situations[-KEEP_SITUATIONS:]),
                               "first_seen": self.first_seen, "last_seen": self.last_seen,
                               "pruned": self.pruned}
        if self.example is not None:
            out["evidence_example"] = self.example
        if self.note:
            out["note"] = self.note
        if self.witness is not None:
            out["contradicted_by"] = self.witness
        return out

    @staticmethod
    def from_yaml(data: Any, where: str) -> Rule:
        if not isinstance(data, dict):
            raise RulesFileError(f"{where}: a rule must be a mapping, got {type(data).__name__}")
        missing = [k for k in ("id", "operator", "level", "condition", "reason") if k not in data]
        if missing:
            raise RulesFileError(f"{where}: rule {data.get('id', '?')!r} lacks {', '.join(missing)}")
        status = data.get("status", "adopted")
        if status not in STATUSES:
            raise RulesFileError(f"{where}: rule {data['id']!r}: status {status!r} is not one of {', '.join(STATUSES)}")
        cond = data["condition"]
        if not isinstance(cond, dict) or not cond or not all(isinstance(c, dict) for c in cond.values()):
            raise RulesFileError(f"{where}: rule {data['id']!r}: condition must map input roles to conditions")
        try:
            evidence = int(data.get("evidence", 0))
            pruned = int(data.get("pruned", 0))
        except (TypeError, ValueError) as exc:
            raise RulesFileError(f"{where}: rule {data['id']!r}: evidence and pruned are counts") from exc
        return Rule(str(data["id"]), str(data["operator"]), str(data["level"]), cond, str(data["reason"]),
                    status, evidence, [str(s) for s in data.get("evidence_situations") or []],
                    str(data.get("first_seen", "")), str(data.get("last_seen", "")),
                    data.get("evidence_example"), pruned, str(data.get("note", "")),
                    data.get("contradicted_by"))


def load_rules(path: str | Path) -> tuple[list[Rule], dict]:
    """(rules, settings) from `path`; an absent file is no rules yet."""
    import yaml
    p = Path(path)
    if not p.exists():
        return [], {}
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise RulesFileError(f"{p}: not a readable YAML rules file ({type(exc).__name__}: {exc})") from exc
    if data is None:
        return [], {}
    if not isinstance(data, dict) or not isinstance(data.get("rules", []), list):
        raise RulesFileError(f"{p}: expected a mapping with a 'rules' list (as `setplan plan --learn` writes)")
    rules = [Rule.from_yaml(r, f"{p}: rules[{k}]") for k, r in enumerate(data.get("rules") or [])]
    ids = [r.id for r in rules]
    if len(set(ids)) != len(ids):
        raise RulesFileError(f"{p}: rule ids must be unique (have {ids})")
    settings = {k: v for k, v in data.items() if k not in ("rules", "version")}
    return rules, settings


def save_rules(path: str | Path, rules: list[Rule], settings: dict) -> None:
    """Write atomically (a temporary file renamed over the old one)."""
    import yaml
    p = Path(path)
    doc = {"version": VERSION, **settings, "rules": [r.to_yaml() for r in rules]}
    text = ("# setplan learned rules: `setplan rules FILE` lists them; `setplan plan --learn FILE` uses\n"
            "# and extends them (docs/learning.md)\n" + yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(p.name + f".tmp{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, p)


def format_rules(rules: list[Rule]) -> list[str]:
    """What `setplan rules FILE` prints: one paragraph per rule."""
    if not rules:
        return ["no rules"]
    lines = []
    for r in rules:
        lines.append(f"{r.id} [{r.status}] {r.level} {r.operator}: not refined where {r.describe()}")
        lines.append(f"    reason: {r.reason}; evidence {r.evidence} situation(s), first seen {r.first_seen}, "
                     f"last seen {r.last_seen}; pruned {r.pruned} step(s)")
        if r.example:
            lines.append(f"    e.g. {r.example.get('step')}: {_pose(r.example.get('detail'))}")
        if r.note:
            lines.append(f"    {r.note}")
    return lines


def _pose(detail: Any) -> str:
    if not isinstance(detail, dict):
        return "no pose recorded"
    # the black box's detail is opaque here: its words (strings) as given, and any list of
    # name tuples (what collided with what) by its key, its first three shown
    bits = [v for v in detail.values() if isinstance(v, str) and v]
    for key, value in detail.items():
        if isinstance(value, list) and value and all(isinstance(p, (list, tuple)) for p in value):
            bits.append(f"{key} " + ", ".join("-".join(map(str, p)) for p in value[:3]))
    return "; ".join(bits) or "no pose recorded"
