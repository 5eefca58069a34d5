"""One L0-L2 run as `setplan plan --json` makes it (Kernel.run, the plan file written), timed.

    python docs/results/parallel/measure.py SCREWS original|optimized SEED OUT [profile]

Writes OUT.json: the run's summary (process CPU and wall from interpreter start, planning
CPU and wall, validation CPU and wall, plan length, backtracks, peak RSS), every bottom-level
sub-problem (an L1 step's refinement on L2: label, CPU, wall, hashes of its start and end
geometric states, in the order solved) and every skill run of the geometric level (CPU, ok,
which sub-problem, whether the validator's replay made it). With `profile`, OUT.profile.txt
holds cProfile's top entries by own time. The hooks wrap the planner's and the geometric
level's functions from outside; nothing in the package changes.
"""
from __future__ import annotations

import time

WALL0 = time.perf_counter()

import cProfile  # noqa: E402
import json  # noqa: E402
import pstats  # noqa: E402
import resource  # noqa: E402
import sys  # noqa: E402

import setplan.planning.hierarchical as hierarchical  # noqa: E402
import setplan.run as run_module  # noqa: E402
from setplan.kernel import Kernel  # noqa: E402

subs: list[dict] = []
runs: list[dict] = []
current: list[int | None] = [None]
timing: dict[str, float] = {}


def _geo(state):
    world = state.get("world")
    return None if world is None else world["geo"].state


def _hooks() -> None:
    solve = hierarchical.HierarchicalPlanner._solve

    def timed_solve(self, k, state, goal, parent):
        if k != len(self.domain.levels) - 1:
            return solve(self, k, state, goal, parent)
        g0, c0, w0 = _geo(state), time.process_time(), time.perf_counter()
        index, outer = len(subs), current[0]
        subs.append({})
        current[0] = index
        try:
            res = solve(self, k, state, goal, parent)
        finally:
            current[0] = outer
        subs[index] = {"label": parent.label() if parent else "close", "ok": res.ok,
                       "cpu": time.process_time() - c0, "wall": time.perf_counter() - w0,
                       "start": hash(g0.key()), "end": hash(_geo(res.state).key()), "steps": len(res.nodes)}
        return res
    hierarchical.HierarchicalPlanner._solve = timed_solve

    try:
        import setplan_geometry.network as network
    except ImportError:
        network = None
    if network is not None:
        skill_run = network._run

        def timed_run(*args, **kw):
            c0 = time.process_time()
            geo, resolved = skill_run(*args, **kw)
            runs.append({"sub": current[0], "cpu": time.process_time() - c0, "ok": bool(geo.ok),
                         "replay": bool(kw.get("replay"))})
            return geo, resolved
        network._run = timed_run

    validate = run_module._validate

    def timed_validate(*args, **kw):
        c0, w0 = time.process_time(), time.perf_counter()
        report = validate(*args, **kw)
        timing.update(validation_cpu_s=time.process_time() - c0, validation_wall_s=time.perf_counter() - w0)
        return report
    run_module._validate = timed_validate


def main(argv: list[str]) -> None:
    screws, domain, seed, out = int(argv[0]), argv[1], int(argv[2]), argv[3]
    _hooks()
    kernel = Kernel.discover()
    prof = cProfile.Profile() if argv[4:5] == ["profile"] else None
    if prof:
        prof.enable()
    run = kernel.run("box-assembly", levels=["L0", "L1", "L2"], optimize=domain == "optimized", seed=seed,
                     screws=screws)
    with open(out + ".plan.json", "w") as fh:
        json.dump(run.to_json(), fh)
    if prof:
        prof.disable()
        with open(out + ".profile.txt", "w") as fh:
            pstats.Stats(prof, stream=fh).sort_stats("tottime").print_stats(30)
    usage = resource.getrusage(resource.RUSAGE_SELF)
    res = run.result
    summary = {"screws": screws, "domain": domain, "seed": seed, "success": run.success, "valid": run.valid,
               "plan_length": res.plan_length, "backtracks": res.backtracks,
               "planning_cpu_s": round(res.planning_cpu_s, 3), "planning_wall_s": round(res.planning_time_s, 3),
               "process_cpu_s": round(usage.ru_utime + usage.ru_stime, 3),
               "process_wall_s": round(time.perf_counter() - WALL0, 3), "max_rss_mb": round(usage.ru_maxrss / 1024),
               **{k: round(v, 3) for k, v in timing.items()}}
    with open(out + ".json", "w") as fh:
        json.dump({"summary": summary, "subs": subs, "runs": runs}, fh)
    print(json.dumps(summary))


if __name__ == "__main__":
    main(sys.argv[1:])
