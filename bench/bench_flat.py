"""Benchmark: setplan against Fast Downward on the same model, level L1 (L0-L1 for setplan).

For each number of screws, in one process: setplan plans the optimized (harmonized) and the
original domain (time: the planner's in-process planning time, composition excluded), and
Fast Downward, through unified-planning and up-fast-downward, solves `setplan export-pddl` with
lama-first and with seq-opt-lmcut (optimal, with a timeout), on the export of the original
domain and on that of the harmonized one (the same problem in two encodings). flat.csv's
fd-* rows are the original export's, on which lama-first finds the shorter plans (the
stronger baseline); flat_detail.csv has both. Fast Downward's time is what it reports itself:
the translator's wall-clock time ("Done! [...]") plus the search component's "Total time";
the wall time of the whole solve call (process start-up, unified-planning's PDDL round trip)
is in flat_detail.csv. Every plan is checked by unified-planning's validator on the export of
its domain and by setplan's validator.

CPU time, paired in the same run (what load on a shared machine does not distort): `cpu_s` is
the whole process - setplan: a `setplan plan --levels L0,L1 --json` subprocess (start-up,
composition, planning, validation, the JSON); Fast Downward: the solve's driver, translator
and search processes, as the OS counts its children - and `search_cpu_s` the search alone -
setplan: the plan JSON's planning_cpu_s; Fast Downward: its search component's "Total time"
(its set-up and search; the search proper, "Search time", is fd_search_time_s in
flat_detail.csv). A Fast Downward configuration that finds no plan within its timeout at one
point is not run at larger ones; a solve that took more than 30 s of CPU is not repeated.
By default Fast Downward solves the original export only (`--exports original,harmonized`
adds the other encoding to flat_detail.csv).

Run:  .venv/bin/python bench/bench_flat.py --screws 1,2,4,8,16,32,60,120,250,500,1000 --out docs/results/flat
Writes DIR/flat.csv (screws, planner, plan_length, time_s, valid, cpu_s, search_cpu_s),
DIR/flat_detail.csv (after every point) and DIR/flat.png. Not a test.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from setplan_pddl import (
    build,
    export_pddl,
    pddl_from_steps,
    steps_from_pddl,
)
from unified_planning.io import PDDLReader
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import OneshotPlanner, PlanValidator, get_environment

from setplan import Kernel
from setplan.planning import StepRef, plan, validate_plan, validate_tree

PLANNERS = ("setplan-opt", "setplan-orig", "fd-lama", "fd-lmcut")
FD_ALIASES = {"fd-lama": "lama-first", "fd-lmcut": "seq-opt-lmcut"}
COLUMNS = ["screws", "planner", "plan_length", "time_s", "valid", "cpu_s", "search_cpu_s"]
DETAIL = COLUMNS + ["export", "status", "wall_s", "translate_s", "search_s", "fd_search_time_s", "expansions",
                    "runs"]
FLAT_EXPORT = "original"        # the export whose Fast Downward rows go into flat.csv
LONG_SOLVE_S = 30.0             # a solve that took this much CPU is not repeated (its spread is small beside it)


def fd_times(log: str) -> tuple[float | None, float | None]:
    """(translate wall-clock, search total) as Fast Downward prints them."""
    done = re.findall(r"Done! \[[\d.]+s CPU, ([\d.]+)s wall-clock\]", log)
    total = re.findall(r"\] Total time: ([\d.]+)s", log)
    return (float(done[-1]) if done else None, float(total[-1]) if total else None)


def fd_search_time(log: str) -> float | None:
    """The search component's own "Search time" (the search proper, without its set-up)."""
    found = re.findall(r"\] Search time: ([\d.]+)s", log)
    return float(found[-1]) if found else None


def children_cpu() -> float:
    """CPU seconds (user + system) of this process's finished children: what a solve's or a
    `setplan plan` subprocess's whole process cost, whatever the machine's load."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def fd_expansions(log: str) -> int | None:
    found = re.findall(r"Expanded (\d+) state\(s\)", log)
    return int(found[-1]) if found else None


class Bench:
    def __init__(self, runs: int, lmcut_runs: int, timeout: float, workdir: Path,
                 lmcut_timeout: float | None = None) -> None:
        self.lmcut_timeout = timeout if lmcut_timeout is None else lmcut_timeout
        self.kernel = Kernel.discover()
        self.runs, self.lmcut_runs, self.timeout, self.workdir = runs, lmcut_runs, timeout, workdir
        get_environment().credits_stream = None
        self.validators: dict = {}

    def compose(self, n: int, optimize: bool):
        return self.kernel.compose("box-assembly", levels=["L0", "L1"], screws=n, optimize=optimize)

    def problem(self, domain, tag: str):
        out = self.workdir / tag
        export_pddl(domain, "L1", out)
        return PDDLReader().parse_problem(str(out / "domain.pddl"), str(out / "problem.pddl"))

    def up_valid(self, problem, actions) -> bool:
        kind = problem.kind
        if kind not in self.validators:
            self.validators[kind] = PlanValidator(problem_kind=kind)
        ups = SequentialPlan([ActionInstance(problem.action(a), [problem.object(x) for x in args])
                              for a, args in actions])
        return self.validators[kind].validate(problem, ups).status.name == "VALID"

    def setplan(self, n: int, optimize: bool) -> dict:
        times, walls, result, domain = [], [], None, None
        for _ in range(self.runs):
            domain = self.compose(n, optimize)      # a fresh domain: no cache carried over
            t0 = time.perf_counter()
            result = plan(domain)
            walls.append(time.perf_counter() - t0)
            times.append(result.planning_time_s)
        cpu, search_cpu = self.setplan_process(n, optimize)
        row = {"status": result.status, "runs": self.runs, "wall_s": statistics.median(walls),
               "time_s": statistics.median(times), "cpu_s": cpu, "search_cpu_s": search_cpu,
               "expansions": sum(s.expansions for s in result.levels.values())}
        if not result.success:
            return dict(row, plan_length="", valid=False)
        original = domain.original or domain
        translate = (domain.translation.plan if domain.translation else None)
        ours = (validate_plan(original, translate(result.plan) if translate else result.plan).valid
                and validate_tree(result).valid)      # and every refinement, as `setplan plan` checks
        refs = [StepRef.of(s) for s in result.plan]
        theirs = self.up_valid(self.problem(domain, f"{n}-{optimize}"), pddl_from_steps(build(domain), refs))
        return dict(row, plan_length=len(result.plan), valid=ours and theirs,
                    export="optimized" if optimize else "original")

    def setplan_process(self, n: int, optimize: bool) -> tuple[float | str, float | str]:
        """(CPU of the whole `setplan plan` process, its planning_cpu_s): median of the runs.
        The whole process is what a user runs - start-up, composition, planning, validation
        and the plan JSON - as Fast Downward's is its translator and search processes."""
        exe = Path(sys.executable).with_name("setplan")
        out = self.workdir / f"setplan-{n}-{optimize}.json"
        cpus, planning = [], []
        for _ in range(self.runs):
            c0 = children_cpu()
            done = subprocess.run([str(exe), "plan", "--screws", str(n), "--levels", "L0,L1", "--json", str(out)]
                                  + ([] if optimize else ["--no-optimize"]), capture_output=True, text=True)
            cpus.append(children_cpu() - c0)
            if done.returncode != 0 or not out.exists():
                return "", ""
            planning.append(json.loads(out.read_text()).get("planning_cpu_s", float("nan")))
        return statistics.median(cpus), statistics.median(planning)

    def fast_downward(self, n: int, alias: str, optimize: bool) -> dict:
        domain = self.compose(n, optimize)
        problem = self.problem(domain, f"{n}-{optimize}")
        rows = []
        for _ in range(self.lmcut_runs if alias == FD_ALIASES["fd-lmcut"] else self.runs):
            t0, c0 = time.perf_counter(), children_cpu()
            with OneshotPlanner(name="fast-downward", params={"fast_downward_alias": alias}) as planner:
                res = planner.solve(problem, timeout=self.lmcut_timeout if alias == FD_ALIASES["fd-lmcut"]
                                    else self.timeout)
            wall, cpu = time.perf_counter() - t0, children_cpu() - c0
            log = "\n".join(m.message for m in res.log_messages or ())
            translate, search = fd_times(log)
            rows.append((res, wall, translate, search, fd_expansions(log), cpu, fd_search_time(log)))
            if res.plan is None or cpu > LONG_SOLVE_S:
                break                               # a timeout (or a solve of minutes) is not worth repeating
        res, wall, translate, search, expansions, _cpu, _search_time = rows[-1]
        row = {"status": res.status.name.lower(), "runs": len(rows),
               "export": "harmonized" if optimize else "original",
               "wall_s": statistics.median(r[1] for r in rows), "expansions": expansions}
        if res.plan is None:
            return dict(row, plan_length="", time_s="", valid="", translate_s=translate, search_s=search)
        totals = [r[2] + r[3] for r in rows if r[2] is not None and r[3] is not None]
        actions = [(a.action.name, tuple(str(p) for p in a.actual_parameters)) for a in res.plan.actions]
        ours = validate_plan(domain, steps_from_pddl(actions, build(domain).names()), level="L1").valid
        theirs = self.up_valid(problem, actions)
        searched = [r[3] for r in rows if r[3] is not None]
        proper = [r[6] for r in rows if r[6] is not None]
        return dict(row, plan_length=len(actions), valid=ours and theirs,
                    time_s=statistics.median(totals) if totals else "",
                    translate_s=statistics.median(r[2] for r in rows if r[2] is not None),
                    search_s=statistics.median(searched) if searched else "",
                    # the whole process (driver, translator, search) as the OS counted it,
                    # and the search component's own CPU ("Total time": its set-up and search)
                    cpu_s=statistics.median(r[5] for r in rows),
                    search_cpu_s=statistics.median(searched) if searched else "",
                    fd_search_time_s=statistics.median(proper) if proper else "")

    def run(self, n: int, planner: str, exports: list[str]) -> list[dict]:
        if planner == "setplan-opt":
            rows = [self.setplan(n, True)]
        elif planner == "setplan-orig":
            rows = [self.setplan(n, False)]
        else:
            rows = [self.fast_downward(n, FD_ALIASES[planner], e == "harmonized") for e in exports]
        return [dict(row, screws=n, planner=planner) for row in rows]


def _fmt(v):
    return f"{v:.4f}" if isinstance(v, float) else v


def figure(rows: list[dict], out: Path) -> None:
    """Time (log scale), plan length, and setplan-opt's time over lama-first's."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax_t, ax_l, ax_r) = plt.subplots(1, 3, figsize=(15, 4.2))
    styles = {"setplan-opt": "o-", "setplan-orig": "s--", "fd-lama": "^-", "fd-lmcut": "v:"}
    for planner in PLANNERS:
        mine = [r for r in rows if r["planner"] == planner and r["time_s"] not in ("", None)]
        if not mine:
            continue
        ax_t.plot([r["screws"] for r in mine], [r["time_s"] for r in mine], styles[planner], label=planner)
        ax_l.plot([r["screws"] for r in mine], [r["plan_length"] for r in mine], styles[planner], label=planner)
    by = {(r["screws"], r["planner"]): r["time_s"] for r in rows if r["time_s"] not in ("", None)}
    ns = sorted({n for n, p in by if p == "setplan-opt" and (n, "fd-lama") in by})
    ax_r.plot(ns, [by[(n, "setplan-opt")] / max(by[(n, "fd-lama")], 1e-6) for n in ns], "o-",
              label="setplan-opt / fd-lama")
    ax_r.axhline(1.0, color="gray", lw=0.8)
    ax_t.set(xlabel="screws", ylabel="planning time [s] (FD: translate + search)", yscale="log",
             title="time, level L1 (setplan: L0-L1)")
    ax_l.set(xlabel="screws", ylabel="plan length [steps]", title="plan length")
    ax_r.set(xlabel="screws", ylabel="time ratio", title="setplan-opt time / fd-lama time")
    for ax in (ax_t, ax_l, ax_r):
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def redraw(out: Path) -> None:
    """The figure again from DIR/flat.csv (no planning)."""
    with open(out / "flat.csv") as fh:
        rows = [{**r, "screws": int(r["screws"]),
                 "time_s": float(r["time_s"]) if r["time_s"] else "",
                 "plan_length": int(r["plan_length"]) if r["plan_length"] else ""} for r in csv.DictReader(fh)]
    figure(rows, out / "flat.png")


def write(detail: list[dict], out: Path) -> list[dict]:
    """flat.csv (both setplan domains, Fast Downward on the original export) and
    flat_detail.csv; returns flat.csv's rows."""
    rows = [r for r in detail if not r["planner"].startswith("fd") or r["export"] == FLAT_EXPORT]
    with open(out / "flat.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows({k: _fmt(r.get(k, "")) for k in COLUMNS} for r in rows)
    with open(out / "flat_detail.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, DETAIL, extrasaction="ignore")
        w.writeheader()
        w.writerows({k: _fmt(r.get(k, "")) for k in DETAIL} for r in detail)
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--screws", default="1,2,4,8,16,32,60,120,250,500,1000")
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--runs", type=int, default=3, help="runs per point; the median time is reported")
    ap.add_argument("--lmcut-runs", type=int, default=1, help="runs per point of seq-opt-lmcut")
    ap.add_argument("--timeout", type=float, default=600.0,
                    help="lama-first's time limit per solve [s] (250 screws take minutes of wall time)")
    ap.add_argument("--lmcut-timeout", type=float, default=120.0, help="seq-opt-lmcut's time limit per solve [s]")
    ap.add_argument("--exports", default="original",
                    help="the exports Fast Downward solves (flat.csv takes the original's)")
    ap.add_argument("--planners", default=",".join(PLANNERS))
    ap.add_argument("--redraw", action="store_true", help="only redraw DIR/flat.png from DIR/flat.csv")
    args = ap.parse_args()
    if args.redraw:
        redraw(args.out)
        return 0
    screws = [int(x) for x in args.screws.split(",") if x.strip()]
    planners = [p for p in args.planners.split(",") if p]
    exports = [e for e in args.exports.split(",") if e]
    if not set(exports) <= {"original", "harmonized"} or FLAT_EXPORT not in exports:
        ap.error("--exports: original (required for flat.csv) and optionally harmonized")
    unknown = sorted(set(planners) - set(PLANNERS))
    if unknown:
        ap.error(f"unknown planners {unknown}; known: {list(PLANNERS)}")
    print("command:", " ".join([Path(sys.executable).name] + sys.argv))
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cpus, "
          f"{platform.system()} {platform.release()}, Python {platform.python_version()}")
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="bench-flat-") as tmp:
        bench = Bench(args.runs, args.lmcut_runs, args.timeout, Path(tmp), args.lmcut_timeout)
        for planner in planners:                    # warm-up, untimed: imports, first process
            bench.run(1, planner, [FLAT_EXPORT])
        detail = []
        gave_up: set[tuple[str, str]] = set()      # (planner, export) that ran out of time at a smaller N
        for n in screws:
            for planner in planners:
                todo = [e for e in exports if (planner, e) not in gave_up]
                if planner.startswith("fd") and not todo:
                    continue
                for row in bench.run(n, planner, todo if planner.startswith("fd") else exports):
                    detail.append(row)
                    if row["planner"].startswith("fd") and row["plan_length"] == "":
                        gave_up.add((planner, row["export"]))
                    print(" ".join(f"{k}={_fmt(row.get(k, ''))}" for k in DETAIL), flush=True)
            write(detail, args.out)                 # after every point: a cut-short run keeps its rows
    rows = write(detail, args.out)
    figure(rows, args.out / "flat.png")
    print(f"wrote {args.out / 'flat.csv'}, {args.out / 'flat_detail.csv'}, {args.out / 'flat.png'}")
    by = {(r["screws"], r["planner"]): r for r in rows}
    for n in screws:
        opt, lama = by.get((n, "setplan-opt")), by.get((n, "fd-lama"))
        if opt and lama and opt["time_s"] not in ("", None) and lama["time_s"] not in ("", None):
            print(f"{n} screws: setplan-opt / fd-lama time = {opt['time_s'] / max(lama['time_s'], 1e-6):.2f}, "
                  f"lengths {opt['plan_length']} / {lama['plan_length']}")
        if opt and lama and "" not in (opt.get("cpu_s", ""), lama.get("cpu_s", ""), opt.get("search_cpu_s", ""),
                                       lama.get("search_cpu_s", "")):
            print(f"{n} screws: CPU, whole process setplan-opt / fd-lama = "
                  f"{opt['cpu_s'] / max(lama['cpu_s'], 1e-6):.2f}, search (planning / FD's search component) = "
                  f"{opt['search_cpu_s'] / max(lama['search_cpu_s'], 1e-6):.2f}")
    return 0 if all(r["valid"] in (True, "") for r in detail) else 1


if __name__ == "__main__":
    sys.exit(main())
