"""`setplan demo`: the embedded default scenario, original versus optimized domain."""
from __future__ import annotations

import json
import time
from pathlib import Path


def _deepest_levels(kernel) -> list[str]:
    """L0..Lk up to the deepest level that has operators (so the demo grows with the cell)."""
    levels = kernel.levels()
    with_ops = {i.value.level for i in kernel.items if i.kind == "operator"}
    with_ops.add("L0")
    keep = [l for l in levels if l in with_ops]
    return keep


def _localization_table(rows) -> None:
    """Per object: the largest localization error over the run (estimate vs. simulator truth)."""
    for r in rows:
        execution = r.get("execution") or {}
        entries = execution.get("localization") or []
        if not entries:
            continue
        worst: dict[str, tuple[float, float, int, float]] = {}
        for e in entries:
            mm, deg, n, t = worst.get(e["object"], (0.0, 0.0, 0, 0.0))
            worst[e["object"]] = (max(mm, e["error_mm"]), max(deg, e["error_deg"]), n + 1,
                                  t + (e.get("time_s") or 0.0))
        print(f"\nlocalization, {r['domain']} run (estimates the planner saw vs. simulator truth):")
        print(f"  {'object':<14}{'estimates':>10}{'max error [mm]':>16}{'max error [deg]':>17}{'mean time [s]':>15}")
        for name, (mm, deg, n, t) in sorted(worst.items()):
            print(f"  {name:<14}{n:>10}{mm:>16.2f}{deg:>17.2f}{t / n:>15.2f}")
        checks = execution.get("wrist_checks") or []
        if checks:
            seen = [c for c in checks if c.get("ok")]
            worst_gap = max((c["gap_to_depth_mm"] for c in seen), default=0.0)
            print(f"  wrist-camera checks (pycolmap absolute pose): {len(seen)} of {len(checks)} found the "
                  f"object, largest gap to the depth estimate {worst_gap:.1f} mm")


def _frame_strip(gif: Path, frames: int = 6) -> Path | None:
    """Six evenly spaced frames of the execution side by side, for a quick look."""
    try:
        import imageio.v3 as iio
        import numpy as np
    except ImportError:
        return None
    video = iio.imread(gif, index=None)
    picks = np.linspace(0, len(video) - 1, frames).astype(int)
    path = gif.with_name(gif.stem + "_strip.png")
    iio.imwrite(path, np.concatenate([video[i][..., :3] for i in picks], axis=1))
    return path


def run_demo(kernel, args) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    from .cli import plan_once
    for err in kernel.errors:
        print(f"setplan: warning: {err}")
    levels = [l.strip() for l in args.levels.split(",")] if args.levels else _deepest_levels(kernel)
    levels = [l for l in levels if l != "L3"]          # execution is the last refinement
    execute = None
    if not args.no_execute and "sim" in kernel.registered("executor"):
        execute = "sim"
    print(f"setplan demo: box with lid and {args.screws} screws ({args.screws + 2} parts), levels "
          f"{','.join(levels)}{' + execution in the simulated cell' if execute else ''}")
    rows = []
    for optimize in (True, False):
        label = "optimized" if optimize else "original"
        t0 = time.perf_counter()
        record = str(out / f"execution_{label}.gif") if execute else None
        domain, result, report = plan_once(kernel, "box-assembly", args.screws, optimize, levels, args.seed,
                                           execute=execute, record=record,
                                           progress=None)
        (out / f"plan_{label}.json").write_text(json.dumps(
            result.to_json(valid=None if report is None else report.valid,
                           validation="" if report is None else report.problem), indent=1, default=str))
        rows.append({"domain": label, "status": result.status, "plan_length": result.plan_length,
                     "backtracks": result.backtracks, "planning_time_s": round(result.planning_time_s, 3),
                     "execution_time_s": round(result.execution_time_s, 2),
                     "valid": None if report is None else report.valid,
                     "steps_per_level": {k: v.steps for k, v in result.levels.items()},
                     "wall_s": round(time.perf_counter() - t0, 2),
                     "execution": result.extras.get("execution"),
                     "gif": record if record and Path(record).exists() else None,
                     })
    print()
    header = f"{'':<22}" + "".join(f"{r['domain']:>14}" for r in rows)
    print(header)
    print("-" * len(header))
    fields = [("status", "status"), ("plan_length", "plan length"), ("backtracks", "backtracks"),
              ("planning_time_s", "planning time [s]"), ("valid", "valid (validator)")]
    if execute:
        fields.append(("execution_time_s", "execution time [s]"))
    for key, name in fields:
        print(f"{name:<22}" + "".join(f"{str(r[key]):>14}" for r in rows))
    for lvl in levels:
        print(f"{lvl + ' steps':<22}" + "".join(f"{r['steps_per_level'].get(lvl, 0):>14}" for r in rows))
    _localization_table(rows)
    for r in rows:
        if r.get("gif"):
            strip = _frame_strip(Path(r["gif"]))
            print(f"execution of the {r['domain']} plan: {r['gif']}" + (f" (frame strip: {strip})" if strip else ""))
    (out / "summary.json").write_text(json.dumps(rows, indent=1, default=str))
    print(f"\nwrote {out}/summary.json and plan_*.json; `setplan explain {out}/plan_optimized.json` shows the tree")
    return 0 if all(r["status"] == "success" for r in rows) else 1
