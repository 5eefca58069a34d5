"""The plan tree as the page shows it: every node with an id, failed refinements (with their
reasons and the partial plans that were thrown away) kept in place, and the bottom-level
nodes that carry trajectories, in plan order, for the replay."""
from __future__ import annotations


def _with_trajectories(n: dict, flat: list | tuple) -> dict:
    """The node with its trajectories: a tree node refers to its step in the flat plan
    (`trajectories_at`), where the plan file keeps every trajectory once."""
    k = n.get("trajectories_at")
    if n.get("trajectories") or not isinstance(k, int) or isinstance(k, bool) or not 0 <= k < len(flat):
        return n
    step = flat[k]
    return dict(n, trajectories=step.get("trajectories")) if isinstance(step, dict) else n


def _node(n: dict, ids: list[int], replay: list | None, flat: list | tuple = ()) -> dict:
    ids[0] += 1
    nid = f"n{ids[0]}"
    n = _with_trajectories(n, flat)
    out = {"id": nid, "level": n.get("level", ""), "step": n.get("step", ""),
           "operator": n.get("operator"), "executed": bool(n.get("executed")),
           "has_traj": bool(n.get("trajectories")),
           "phases": [f"{t.get('arm', '?')}:{t.get('phase', '')}" for t in n.get("trajectories") or []]
           or list(n.get("phases") or [])}     # a thrown-away plan keeps only its phases' names
    if replay is not None and n.get("trajectories"):
        replay.append((nid, n))
    out["failed"] = [{"step": f.get("step", ""), "level": f.get("level", ""), "reason": f.get("reason", ""),
                      "partial": [_node(p, ids, None) for p in f.get("partial", [])], **_ghost(f)}
                     for f in n.get("failed", [])]
    out["children"] = [_node(c, ids, replay, flat) for c in n.get("children", [])]
    return out


def _ghost(f: dict) -> dict:
    """{"ghost": ...} where a failed refinement's detail names an arm with its refuted joints
    `q` (or a tcp target where none exists): the page draws that arm there (viewer.js
    showGhost); {} without one."""
    d = f.get("detail")
    if not isinstance(d, dict) or not isinstance(d.get("arm"), str):
        return {}
    g = {"arm": d["arm"], "what": str(d.get("what", ""))}
    q, tcp = d.get("q"), d.get("tcp")
    if isinstance(q, list) and q and all(isinstance(v, (int, float)) for v in q):
        g["q"] = [float(v) for v in q]
    elif isinstance(tcp, list) and len(tcp) == 4:
        g["tcp"] = tcp
    else:
        return {}
    pairs = d.get("pairs")
    if isinstance(pairs, list):
        g["pairs"] = [[str(x) for x in p] for p in pairs if isinstance(p, list)]
    return {"ghost": g}


def page_tree(plan: dict) -> tuple[list[dict], list[tuple[str, dict]]]:
    """(tree for the page, [(node id, node with trajectories)] of the plan in order).

    A plan JSON without a tree (or whose tree carries no trajectories) is replayed from its
    flat `plan` list, each step then a root of its own."""
    ids, replay = [0], []
    flat = plan.get("plan") if isinstance(plan.get("plan"), list) else []
    tree = [_node(n, ids, replay, flat) for n in plan.get("tree", [])]
    if not replay:
        flat = [{"level": s.get("level", plan.get("bottom_level", "")), "step": _label(s),
                 "operator": s.get("operator"), "trajectories": s.get("trajectories"), "children": [],
                 "failed": []} for s in plan.get("plan", []) if isinstance(s, dict)]
        if any(s["trajectories"] for s in flat):
            replay = []
            tree += [_node(s, ids, replay) for s in flat]
    return tree, replay


def _label(step: dict, params: bool = False) -> str:
    args = ", ".join(f"{k}={v}" for k, v in (step.get("bindings") or {}).items())
    extra = ", ".join(f"{k}={v}" for k, v in (step.get("params") or {}).items()) if params else ""
    return f"{step.get('operator', '?')}({args}{'; ' + extra if extra else ''})"


def annotate_original_ids(tree: list[dict], plan: dict) -> int:
    """Give each bottom-level node of the plan the step in the original domain's ids
    (`original`) where the harmonizer renamed it: the plan file's `plan` (original ids) and
    `plan_optimized` (harmonized) list the bottom level in plan order, as the tree does.
    Returns how many nodes got one."""
    original, harmonized = plan.get("plan") or [], plan.get("plan_optimized") or []
    if not original or len(original) != len(harmonized):
        return 0
    bottom = plan.get("bottom_level")
    nodes: list[dict] = []

    def walk(ns):
        for n in ns:
            if n["level"] == bottom and n.get("operator"):
                nodes.append(n)
            walk(n["children"])
    walk(tree)
    if len(nodes) != len(original):
        return 0
    named = 0
    for n, o, h in zip(nodes, original, harmonized):
        if isinstance(o, dict) and isinstance(h, dict) and o.get("bindings") != h.get("bindings"):
            n["original"] = _label(o, params=True)
            named += 1
    return named


def failure_count(tree: list[dict]) -> int:
    def walk(ns):
        return sum(len(n["failed"]) + walk(n["children"]) + sum(walk(f["partial"]) for f in n["failed"])
                   for n in ns)
    return walk(tree)


def annotate_execution(tree: list[dict], steps: list[dict]) -> None:
    """Give each executed node the executor's record of it (ok, simulated and wall seconds),
    matched by label in execution order: a step that failed in the cell is shown as such."""
    queues: dict[str, list[dict]] = {}
    for s in steps or []:
        if isinstance(s, dict):
            queues.setdefault(str(s.get("step", "")), []).append(s)

    def walk(nodes):
        for n in nodes:
            for f in n["failed"]:
                walk(f["partial"])
            if n["executed"] and queues.get(n["step"]):
                rec = queues[n["step"]].pop(0)
                n["exec"] = {k: rec.get(k) for k in ("ok", "sim_s", "wall_s", "reason", "error") if k in rec}
            walk(n["children"])
    walk(tree)
