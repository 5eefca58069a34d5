"""The learned rules a plan file carries (extras.learning, `setplan plan --learn`): each rule
with its status, condition, reason and evidence, and the refuted pose of one failure from its
evidence, in the form the page draws as a red ghost (tree._ghost)."""
from __future__ import annotations

from .tree import _ghost


def learned_rules(plan: dict) -> list[dict]:
    """The page's "Learned rules" section: [] where the run learned and used none."""
    learning = (plan.get("extras") or {}).get("learning")
    if not isinstance(learning, dict):
        return []
    out = []
    for r in learning.get("rules") or []:
        if not isinstance(r, dict):
            continue
        example = r.get("evidence_example") if isinstance(r.get("evidence_example"), dict) else {}
        out.append({"id": str(r.get("id", "?")), "status": str(r.get("status", "")),
                    "operator": str(r.get("operator", "")), "level": str(r.get("level", "")),
                    "describe": str(r.get("describe") or r.get("concept") or r.get("condition")),
                    "reason": str(r.get("reason", "")), "evidence": r.get("evidence", 0),
                    "pruned": r.get("pruned", 0), "first_seen": str(r.get("first_seen", "")),
                    "last_seen": str(r.get("last_seen", "")), "note": str(r.get("note", "")),
                    "example_step": str(example.get("step", "")), **_ghost({"detail": example.get("detail")})})
    return out
