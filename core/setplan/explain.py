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
    lines += _flat_plans(data)
    return "\n".join(lines)


def _step_label(step: dict) -> str:
    args = ", ".join(f"{r}={i}" for r, i in (step.get("bindings") or {}).items())
    extra = ", ".join(f"{k}={v}" for k, v in (step.get("params") or {}).items())
    return f"{step.get('operator')}({args}{'; ' + extra if extra else ''})"


def _flat_plans(data: dict) -> list[str]:
    """The bottom-level plan in the original domain's ids (`plan`, what the validator
    replays) and, for a harmonized run, the harmonized ids (`plan_optimized`) beside it."""
    plan, optimized = data.get("plan") or [], data.get("plan_optimized") or []
    if not plan:
        return []
    both = len(optimized) == len(plan)
    head = "plan (original domain's ids" + ("; harmonized ids after '<-' where they differ)" if both else ")")
    lines = [head + ":"]
    for k, step in enumerate(plan):
        label = _step_label(step)
        other = _step_label(optimized[k]) if both else label
        lines.append(f"  {k + 1:4d}. {label}" + (f"  <- {other}" if other != label else ""))
    return lines
