"""The critical path of an L0-L2 plan from measure.py's per-sub-problem times and dependencies.

    python docs/results/parallel/critical_path.py OUT.json... > docs/results/parallel/critical_path.csv

A bottom-level sub-problem (an L1 step refined on L2) can start once the state it starts from
exists - it depends on the latest earlier sub-problem that ended in exactly that geometric
state (their hashes equal) - and once the planner knows it is to be tried: a sub-problem
right after a failed one belongs to the plan that failure made the level re-plan, so it also
depends on that failure. Everything else the planner does (L0 and L1 searches, bookkeeping)
is counted as serial. `speedup_unlimited` is planning CPU over the longest chain plus the
serial rest: what any number of workers could give, refining whole sub-problems from exact
starts. `speedup_exact_starts` drops the second dependency (as if the re-planned steps had
been known before the failure): an upper bound. `speedup_siblings` bounds what evaluating
a sub-problem's failed skill runs alongside its successful ones would add (each sub-problem
then costs its successful runs plus its longest failed one), were skill runs independent of
each other (they are not today: recent IK solutions and motions are reused within a run).
"""
from __future__ import annotations

import csv
import json
import sys
from itertools import pairwise

COLUMNS = ["screws", "domain", "seed", "plan_length", "backtracks", "valid", "planning_cpu_s", "planning_wall_s",
           "validation_cpu_s", "process_cpu_s", "process_wall_s", "process_over_planning_cpu", "max_rss_mb",
           "l2_subproblems", "l2_cpu_s", "start_is_previous_end", "failed_subproblems", "critical_path_cpu_s", "speedup_unlimited", "speedup_exact_starts",
           "failed_skill_run_cpu_s", "speedup_siblings"]


def chain_length(subs: list[dict], cost: list[float], after_failures: bool = True) -> float:
    """The longest path through the sub-problems, each after the producer of its start (and,
    with `after_failures`, after a failed sub-problem just before it)."""
    finish: list[float] = []
    last_end: dict[int, int] = {}
    for j, s in enumerate(subs):
        producer = last_end.get(s["start"])
        ready = finish[producer] if producer is not None else 0.0
        if after_failures and j and not subs[j - 1]["ok"]:
            ready = max(ready, finish[j - 1])
        finish.append(ready + cost[j])
        last_end[s["end"]] = j
    return max(finish, default=0.0)


def row_of(path: str) -> dict:
    with open(path) as fh:
        data = json.load(fh)
    summary, subs, runs = data["summary"], data["subs"], data["runs"]
    planning = summary["planning_cpu_s"]
    cpu = [s["cpu"] for s in subs]
    serial = max(planning - sum(cpu), 0.0)
    critical = chain_length(subs, cpu) + serial
    exact = chain_length(subs, cpu, after_failures=False) + serial
    failed = [0.0] * len(subs)
    longest = [0.0] * len(subs)
    for r in runs:
        if r["sub"] is not None and not r["ok"] and not r["replay"]:
            failed[r["sub"]] += r["cpu"]
            longest[r["sub"]] = max(longest[r["sub"]], r["cpu"])
    siblings = chain_length(subs, [c - f + m for c, f, m in zip(cpu, failed, longest)]) + serial
    return {**{k: summary.get(k) for k in COLUMNS[:13] if k in summary},
            "process_over_planning_cpu": round(summary["process_cpu_s"] / planning, 2),
            "l2_subproblems": len(subs), "l2_cpu_s": round(sum(cpu), 2),
            "start_is_previous_end": sum(1 for a, b in pairwise(subs) if b["start"] == a["end"]),
            "failed_subproblems": sum(1 for sub in subs if not sub["ok"]),
            "critical_path_cpu_s": round(critical, 2), "speedup_unlimited": round(planning / critical, 3),
            "speedup_exact_starts": round(planning / exact, 3),
            "failed_skill_run_cpu_s": round(sum(failed), 2), "speedup_siblings": round(planning / siblings, 3)}


def main(paths: list[str]) -> None:
    out = csv.DictWriter(sys.stdout, COLUMNS, lineterminator="\n")
    out.writeheader()
    for path in paths:
        out.writerow(row_of(path))


if __name__ == "__main__":
    main(sys.argv[1:])
