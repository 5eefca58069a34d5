"""Readable plan trees, failed refinements included (`setplan explain FILE`)."""
from __future__ import annotations


def explain_plan_json(data: dict) -> str:
    lines = [f"{data.get('domain', '?')}: {data.get('status')} "
             f"({'optimized' if data.get('optimized') else 'original'} domain), "
             f"{data.get('plan_length')} bottom-level steps, {data.get('backtracks')} backtracks, "
             f"planning {data.get('planning_time_s', 0):.3f} s"]
    if data.get("reason"):
        lines.append(f"reason: {data['reason']}")
    for name, st in (data.get("levels") or {}).items():
        lines.append(f"  {name}: {st['steps']} steps, {st['backtracks']} backtracks, {st['time_s']:.3f} s")

    def walk(nodes, depth):
        for node in nodes:
            mark = " [executed]" if node.get("executed") else ""
            lines.append(f"{'  ' * depth}- {node['level']} {node['step']}{mark}")
            for fail in node.get("failed", []):
                lines.append(f"{'  ' * depth}  x failed refinement of {fail['step']} ({fail['level']}): {fail['reason']}")
                walk(fail.get("partial", []), depth + 2)
            walk(node.get("children", []), depth + 1)
    walk(data.get("tree", []), 0)
    return "\n".join(lines)
