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

    learning = (data.get("extras") or {}).get("learning") or {}
    pruned = _pruned_where(learning)
    evidence = {e.get("planned"): e.get("rule") for e in learning.get("evidence") or []}
    lines += [f"  ~ pruned by learned rule {line}" for line in pruned.get("", [])]

    def walk(nodes, depth):
        for node in nodes:
            mark = " [executed]" if node.get("executed") else ""
            lines.append(f"{'  ' * depth}- {node['level']} {node['step']}{mark}")
            lines.extend(f"{'  ' * depth}  ~ pruned by learned rule {line}" for line in pruned.get(node["step"], []))
            for fail in node.get("failed", []):
                lesson = f" [evidence for learned rule {evidence[fail['step']]}]" if fail["step"] in evidence else ""
                lines.append(f"{'  ' * depth}  x failed refinement of {fail['step']} ({fail['level']}): "
                             f"{fail['reason']}{lesson}")
                walk(fail.get("partial", []), depth + 2)
            walk(node.get("children", []), depth + 1)
    walk(data.get("tree", []), 0)
    lines += _learned_rules(learning)
    lines += _flat_plans(data)
    return "\n".join(lines)


def _pruned_where(learning: dict) -> dict[str, list[str]]:
    """Per abstract step (its label; "" the top level): `rule: step xN, ...` for the steps a
    learned rule kept out of the search that refined it."""
    out: dict[str, list[str]] = {}
    for rule, where in sorted((learning.get("pruned") or {}).items()):
        for parent, steps in where.items():
            shown = ", ".join(f"{label} x{n}" for label, n in list(steps.items())[:6])
            more = f", ... ({len(steps)} steps)" if len(steps) > 6 else ""
            out.setdefault(parent, []).append(f"{rule}: {shown}{more}")
    return out


def _learned_rules(learning: dict) -> list[str]:
    """The rules file as the run left it, and what the run adopted or retracted."""
    if not learning:
        return []
    lines = [f"learned rules ({learning.get('file', 'rules file')}; adopted after "
             f"{learning.get('adopt_after')} distinct failed situations):"]
    for rule in learning.get("rules") or []:
        lines.append(f"  {rule['id']} [{rule['status']}] {rule['level']} {rule['operator']}: not refined where "
                     f"{rule.get('describe', rule.get('condition'))}; {rule['reason']}; evidence {rule['evidence']}, "
                     f"pruned {rule.get('pruned', 0)}")
        if rule.get("note"):
            lines.append(f"    {rule['note']}")
    lines += [f"  this run: {event}" for event in learning.get("events") or []]
    return lines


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
