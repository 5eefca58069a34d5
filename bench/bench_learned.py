"""Learned rules on the paper's experiment (issue 26, item 5): backtracks, success, plan
length and planning time (wall and CPU) per screw count, domain and mode:

  off       no rules
  within    rules learned within each run only (an empty rules file per run)
  carried   rules carried over from a sweep at 1-2 screws (a copy of that file per run, so the
            runs do not learn from each other and can run in parallel)

Each run in a process of its own (as `setplan bench` runs black-box levels), so a row is what
`setplan plan --seed K [--learn FILE]` gives.

  .venv/bin/python bench/bench_learned.py --rules SWEEP.yaml --screws 1,2,3,4,5,6,16 --runs 3 \
      --seed 300 --out docs/results/learned [--reuse]

Without --reuse every refinement is searched (as `setplan bench` runs the paper's sweep);
--reuse plans as `setplan plan` does by default.
"""
from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
import shutil
import statistics
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

MODES = ("off", "within", "carried")
COLUMNS = ["screws", "domain", "mode", "seed", "success", "valid", "plan_length", "backtracks",
           "backtracks_L1", "planning_time_s", "planning_cpu_s", "rules_adopted", "fallback", "status"]


def one(screws: int, domain: str, mode: str, seed: int, rules: str | None, noise: float, reuse: bool) -> dict:
    from setplan.kernel import Kernel
    from setplan.run import plan_once
    learn = None
    with tempfile.TemporaryDirectory() as tmp:
        if mode != "off":
            learn = str(Path(tmp) / "rules.yaml")
            if mode == "carried":
                shutil.copy(rules, learn)
        run = plan_once(Kernel.discover(), "box-assembly", {"screws": screws}, domain == "optimized",
                        ["L0", "L1", "L2"], seed, noise=noise, learn=learn, reuse=reuse)
    r = run.result
    learning = r.extras.get("learning") or {}
    return {"screws": screws, "domain": domain, "mode": mode, "seed": seed, "success": bool(r.success),
            "valid": run.valid, "plan_length": r.plan_length, "backtracks": r.backtracks,
            "backtracks_L1": r.levels["L1"].backtracks, "planning_time_s": round(r.planning_time_s, 3),
            "planning_cpu_s": round(r.planning_cpu_s, 3),
            "rules_adopted": sum(x["status"] == "adopted" for x in learning.get("rules", [])),
            "fallback": "learning_fallback" in r.extras, "status": str(r.status)}


def summarize(rows: list[dict]) -> list[dict]:
    out = []
    keys = sorted({(int(r["screws"]), r["domain"], r["mode"]) for r in rows},
                  key=lambda k: (k[1] != "original", k[0], MODES.index(k[2])))
    for s, d, m in keys:
        mine = [r for r in rows if (int(r["screws"]), r["domain"], r["mode"]) == (s, d, m)]
        ok = [r for r in mine if str(r["success"]) == "True"]

        def mean(col, ok=ok):
            return round(statistics.mean(float(r[col]) for r in ok), 2) if ok else float("nan")
        out.append({"screws": s, "domain": d, "mode": m, "runs": len(mine), "successes": len(ok),
                    "valid": sum(str(r["valid"]) == "True" for r in ok), "backtracks": mean("backtracks"),
                    "plan_length": mean("plan_length"), "planning_time_s": mean("planning_time_s"),
                    "planning_cpu_s": mean("planning_cpu_s"),
                    "fallbacks": sum(str(r["fallback"]) == "True" for r in mine)})
    return out


def write_outputs(rows: list[dict], out: Path, runs: int, seed: int) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS)
        w.writeheader()
        w.writerows(sorted(rows, key=lambda r: (r["domain"], int(r["screws"]), MODES.index(r["mode"]), int(r["seed"]))))
    summary = summarize(rows)
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, list(summary[0]))
        w.writeheader()
        w.writerows(summary)
    lines = ["| screws | domain | mode | success | backtracks | plan length | planning wall s | planning CPU s |",
             "|---|---|---|---|---|---|---|---|"]
    for s in summary:
        lines.append(f"| {s['screws']} | {s['domain']} | {s['mode']} | {s['successes']}/{s['runs']} | "
                     f"{s['backtracks']} | {s['plan_length']} | {s['planning_time_s']} | {s['planning_cpu_s']} |")
    (out / "table.md").write_text("\n".join(lines) + "\n")
    seeds = sorted({int(r["seed"]) for r in rows})
    counts = sorted({s["runs"] for s in summary})
    per = f"{counts[0]}" if len(counts) == 1 else f"{counts[0]}-{counts[-1]}"
    _figure(summary, out, f"L0-L2, 5 cm noise, {per} run(s) per point (seeds {seeds[0]}..{seeds[-1]})")


def _figure(summary: list[dict], out: Path, caption: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, stat, label in ((axes[0], "plan_length", "plan length (L2 steps)"), (axes[1], "backtracks", "backtracks")):
        for d, style in (("original", "-"), ("optimized", "--")):
            for m, color in zip(MODES, ("#cc1a1a", "#1a73d9", "#16a085")):
                pts = sorted((s["screws"] + 2, s[stat]) for s in summary if s["domain"] == d and s["mode"] == m)
                if pts:
                    ax.plot(*zip(*pts), style, marker="o", color=color, label=f"{d}, rules {m}")
        ax.set_xlabel("parts (box + lid + screws)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle(f"Figure 6 with learned rules: {caption}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "fig6_learned.png", dpi=110)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rules", required=True, help="the rules file of a --learn sweep at 1-2 screws")
    ap.add_argument("--screws", default="1,2,3,4,5,6,16")
    ap.add_argument("--domains", default="original,optimized")
    ap.add_argument("--modes", default=",".join(MODES))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--seed", type=int, default=300)
    ap.add_argument("--noise", type=float, default=0.05)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--reuse", action="store_true",
                    help="replay an operator's last refinement first (setplan plan's default; off, as in "
                         "setplan bench, every refinement is searched and its failures counted)")
    ap.add_argument("--out", default="docs/results/learned")
    a = ap.parse_args()
    out = Path(a.out)
    rules = str(out / "sweep_rules.yaml")
    out.mkdir(parents=True, exist_ok=True)
    if Path(a.rules).resolve() != Path(rules).resolve():
        shutil.copy(a.rules, rules)
    done = []
    if (out / "runs.csv").exists():            # continue a measurement
        done = list(csv.DictReader(open(out / "runs.csv")))
    have = {(int(r["screws"]), r["domain"], r["mode"], int(r["seed"])) for r in done}
    tasks = [(s, d, m, a.seed + k) for s in map(int, a.screws.split(",")) for d in a.domains.split(",")
             for m in a.modes.split(",") for k in range(a.runs)]
    # seed by seed (a measurement cut short has whole seeds), the biggest point first within one
    tasks = sorted((t for t in tasks if t not in have), key=lambda t: (t[3], -t[0], t[1], t[2]))
    rows = list(done)
    pool = ProcessPoolExecutor(a.workers, mp_context=mp.get_context("spawn"), max_tasks_per_child=1)
    futures = {pool.submit(one, *t, rules, a.noise, a.reuse): t for t in tasks}
    for k, fut in enumerate(as_completed(futures)):
        row = fut.result()
        rows.append(row)
        print(f"{k + 1}/{len(tasks)} {row}", file=sys.stderr, flush=True)
        write_outputs(rows, out, a.runs, a.seed)
    pool.shutdown()
    if rows:
        write_outputs(rows, out, a.runs, a.seed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
