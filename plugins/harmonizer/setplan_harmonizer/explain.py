"""Readable rendering of the harmonizer's report (for `setplan explain --domain FILE`)."""
from __future__ import annotations

from .harmonize import REPORT_KEY


def explain_report(report: dict, title: str = "") -> str:
    lines = [f"harmonizer report{' for ' + title if title else ''}"]
    lines.append(f"  goal concept bases: {', '.join(report.get('goal_bases', [])) or '-'}")
    if not report.get("changed"):
        lines.append(f"  nothing changed: {report.get('reason', 'no reformulation applies')}")
    for r in report.get("reformulations", []):
        kind = "array" if r["array"] else "direct role"
        target = r.get("target_base") or r["element_base"]
        via = "" if target == r["element_base"] else f" (itself reformulated into {target})"
        lines.append(f"  reformulated: {r['holder_base']}.{r['role']} ({kind}) -> "
                     f"instances of {r['element_base']}{via}"
                     + (f"; {target} extended with ∅" if r["may_be_empty"] else "")
                     + (f"; elements inherit {', '.join(r['inherits'])} from the holder"
                        if r.get("inherits") else ""))
    for c in report.get("chains", []):
        lines.append(f"  holder chain: {c}")
    if report.get("concepts"):
        lines.append("  concepts (before -> after):")
        for c in report["concepts"]:
            lines.append(f"    at {c['where']}:")
            lines.append(f"      before [{c['before_base']}]: {c['before']}")
            lines.append(f"      after  [{c['after_base']}]: {c['after']}")
            moved = ", ".join(f"{k} -> {v}" for k, v in sorted(c["moved_roles"].items()))
            lines.append(f"      roles moved: {moved or '-'}; element roles promoted from "
                         f"{c['promoted_from']!r}" + ("; includes the ∅ element" if c["with_empty"] else ""))
    for e in report.get("empty_extensions", []):
        lines.append(f"  ∅ extension: base {e['base']} ∪ {{∅}} for empty {e['holder_base']}.{e['role']}; "
                     f"no-object element {e['empty_concept']}, id {e['empty_id']}")
    for w in report.get("wrapped_operators", []):
        roles = ", ".join(f"{k}={v}" for k, v in w["roles"].items())
        lines.append(f"  wrapped operator: {w['name']} (level {w['level']}, cost {w['cost']}, "
                     f"{w['kind']}) roles: {roles}")
    views = report.get("state_view_operators", [])
    if views:
        lines.append(f"  operators seeing the back-translated state only: "
                     f"{', '.join(v['name'] for v in views)}")
    for s in report.get("skipped", []):
        lines.append(f"  not reformulated: {s['holder_base']}.{s['role']} (holds {s['element_base']}): "
                     f"{s['reason']}")
    for hint in report.get("inheritance_hints", []):
        lines.append(f"  warning: likely missing role inheritance: {hint}")
    return "\n".join(lines)


def explain_domain(domain) -> str:
    return explain_report(domain.notes.get(REPORT_KEY, {"changed": False, "reason": "not harmonized"}),
                          title=domain.name)
