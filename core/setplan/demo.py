"""`setplan demo`: the embedded default scenario, original versus optimized domain."""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from .files import write_atomic
from .plan_file import load_plan_json, write_plan_json


def _scenario(kernel, product: str, params: dict, cell: str | None = None) -> tuple[list[str], int]:
    """The levels the composed domain has operators on (the demo grows with the cell;
    execution, if an executor is registered, is the last refinement below them) and the
    number of parts the product model counts."""
    domain = kernel.compose(product, cell=cell, optimize=False, **params)
    return [level for level in domain.levels if domain.operators_at(level)], domain.notes["parts"]


def _frame_strip(video_path: Path, frames: int = 6, height: int = 240, total: int | None = None) -> Path | None:
    """Six evenly spaced frames of the execution side by side (each about `height` pixels
    high), for a quick look; from the MP4 (read frame by frame: a video need not fit in
    memory). `total`: its frame count where known (else ffmpeg counts them)."""
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg
        import numpy as np
    except ImportError:
        return None
    if not total:
        total, _ = imageio_ffmpeg.count_frames_and_secs(str(video_path))
    if total < 1:
        return None
    picks = set(np.linspace(0, total - 1, frames).astype(int).tolist())
    reader = imageio_ffmpeg.read_frames(str(video_path))
    w, h = next(reader)["size"]
    step = max(1, h // height)                       # 640x480 -> 320x240 per frame, 320x240 as it is
    shots = [np.frombuffer(raw, np.uint8).reshape(h, w, 3)[::step, ::step]
             for k, raw in enumerate(reader) if k in picks]
    if not shots:
        return None
    path = video_path.with_name(video_path.stem + "_strip.png")
    imageio.imwrite(path, np.concatenate(shots, axis=1))
    return path


def _view_page(kernel, plan_path: Path, folder: Path) -> Path | None:
    """The plan inspector page (`setplan view`) of a plan file, where a viewer is installed."""
    if "plan-view" not in kernel.registered("exporter"):
        return None
    return kernel.exporter("plan-view")(load_plan_json(plan_path), folder, kernel=kernel)


def run_demo(kernel, args) -> int:
    """Both domains planned (and executed, where an executor is installed) one after the
    other, a progress line for every level's plan and every executed step, then the table;
    the last lines say where the videos and the plan inspector pages are."""
    from .progress import Progress, reporting
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    from .arguments import parse_levels as _levels
    from .arguments import product_params
    from .run import default_product, plan_once
    for err in kernel.errors:
        print(f"setplan: warning: {err}")
    try:
        product = default_product(kernel, args.product)
        params = product_params(args)
        deepest, parts = _scenario(kernel, product, params, args.cell)
    except Exception as exc:  # noqa: BLE001 - an unknown parameter or cell, a broken plugin: say so
        print(f"setplan demo: error: {exc}", file=sys.stderr)
        return 2
    levels = _levels(args.levels) or deepest
    executors = sorted(kernel.registered("executor"))
    execute = None if args.no_execute or not executors else executors[0]
    shown = ", ".join([f"{k}={v}" for k, v in params.items()] + [f"{parts} parts"])
    print(f"setplan demo: {product} ({shown}), levels {','.join(levels)}"
          f"{f' + execution by {execute!r}' if execute else ''}", flush=True)
    quiet = bool(getattr(args, "quiet", False))
    start = time.perf_counter()
    rows = []
    for optimize in (True, False):
        label = "optimized" if optimize else "original"
        t0 = time.perf_counter()
        record = str(out / f"execution_{label}.mp4") if execute else None     # the executor's video
        # the demo tells its story line by line, on a terminal too (stdout, with the table)
        progress = Progress(levels=levels, stream=sys.stdout, mode="quiet" if quiet else "lines",
                            min_interval_s=0.0, prefix=f"{label:<9} ", t0=start)
        progress.note(f"planning the {label} domain" + (f" and executing it ({execute})" if execute else ""))
        with reporting(progress):
            domain, result, report = plan_once(kernel, product, params, optimize, levels, args.seed,
                                               execute=execute, record=record, cell=args.cell, progress=progress)
        progress.note(f"{result.status}: {result.plan_length} bottom-level steps, {result.backtracks} backtracks"
                      + ("; writing the plan inspector page" if "plan-view" in kernel.registered("exporter") else ""))
        write_plan_json(out / f"plan_{label}.json",            # versioned, written atomically
                        result.to_json(valid=None if report is None else report.valid,
                                       validation="" if report is None else report.problem))
        rows.append({"domain": label, "status": result.status, "plan_length": result.plan_length,
                     "backtracks": result.backtracks, "planning_time_s": round(result.planning_time_s, 3),
                     "execution_time_s": round(result.execution_time_s, 2),
                     "valid": None if report is None else report.valid,
                     "steps_per_level": {k: v.steps for k, v in result.levels.items()},
                     "wall_s": round(time.perf_counter() - t0, 2),
                     "execution": result.extras.get("execution"),
                     "video": record if record and Path(record).exists() else None,
                     "view": _view_page(kernel, out / f"plan_{label}.json", out / f"view_{label}"),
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
        print(f"{name:<22}" + "".join(f"{r[key]!s:>14}" for r in rows))
    for lvl in levels:
        print(f"{lvl + ' steps':<22}" + "".join(f"{r['steps_per_level'].get(lvl, 0):>14}" for r in rows))
    for r in rows:
        lines = (r.get("execution") or {}).get("summary") or []
        if lines:
            print(f"\n{r['domain']} run, " + "\n".join(lines))
    write_atomic(out / "summary.json", json.dumps(rows, indent=1, default=str))
    print(f"\nwrote {out}/summary.json and {out}/plan_<domain>.json; `setplan explain "
          f"{out}/plan_optimized.json` prints the plan tree")
    for r in rows:                                   # the last lines: where to look
        if r.get("video"):
            frames = ((r.get("execution") or {}).get("render") or {}).get("frames")
            strip = _frame_strip(Path(r["video"]), total=frames)
            print(f"video of the {r['domain']} run: {r['video']}" + (f" (frame strip: {strip})" if strip else ""))
    for r in rows:
        if r["view"]:
            print(f"plan inspector of the {r['domain']} plan (open in a browser): {r['view']}")
    return 0 if all(r["status"] == "success" for r in rows) else 1
