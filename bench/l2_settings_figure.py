"""Figures 6 and 7 of the L0-L2 sweeps with both L1 settings side by side (not a test).

Reads the `summary.csv` of two `setplan bench` sweeps - L1 as the suppliers ship it (the
paper's setting) and with the cell's L1 shortcut (`--param l1_shortcuts=true`) - and draws
plan length, backtracking steps and planning time against parts, mean with std bars and the
min-max band, one line per domain and setting.

Run: .venv/bin/python bench/l2_settings_figure.py docs/results/l2/paper docs/results/l2/shortcuts
     [--big docs/results/l2/big] [--out docs/results/l2]
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

STYLE = {"original": "tab:red", "optimized": "tab:blue"}
SETTING = {"paper": ("-", "o", "L1 as shipped"), "shortcuts": ("--", "s", "L1 shortcut")}


def rows(path: Path) -> list[dict]:
    with open(path / "summary.csv", newline="") as f:
        return [r for r in csv.DictReader(f) if r.get("plan_length_mean") not in ("", None)]


def series(summary, domain: str, stat: str):
    pts = sorted((r for r in summary if r["domain"] == domain), key=lambda r: int(r["parts"]))
    get = lambda k: [float(r[f"{stat}_{k}"]) for r in pts]
    return [int(r["parts"]) for r in pts], get("mean"), get("std"), get("min"), get("max")


def panel(ax, sweeps: dict[str, list[dict]], stat: str, ylabel: str, title: str) -> None:
    for setting, summary in sweeps.items():
        line, marker, label = SETTING[setting]
        for domain, color in STYLE.items():
            xs, mean, std, lo, hi = series(summary, domain, stat)
            if not xs:
                continue
            ax.fill_between(xs, lo, hi, alpha=0.10, color=color, linewidth=0)
            ax.errorbar(xs, mean, yerr=std, capsize=3, color=color, linestyle=line, marker=marker,
                        label=f"{domain}, {label}")
    ax.set_xlabel("number of parts")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paper", type=Path, help="sweep folder, L1 as shipped")
    ap.add_argument("shortcuts", type=Path, help="sweep folder, --param l1_shortcuts=true")
    ap.add_argument("--out", type=Path, default=Path("docs/results/l2"))
    args = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sweeps = {"paper": rows(args.paper), "shortcuts": rows(args.shortcuts)}
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    panel(a, sweeps, "plan_length", "bottom-level (L2) plan length [steps]", "Plan length (figure 6, left)")
    panel(b, sweeps, "backtracks", "backtracking steps", "Backtracking (figure 6, right)")
    fig.tight_layout()
    fig.savefig(args.out / "fig6_both_settings.png", dpi=120)
    fig, ax = plt.subplots(figsize=(5.8, 4.2))
    panel(ax, sweeps, "planning_time_s", "planning time [s]", "Planning time (figure 7)")
    fig.tight_layout()
    fig.savefig(args.out / "fig7_both_settings.png", dpi=120)
    print(args.out / "fig6_both_settings.png", args.out / "fig7_both_settings.png")


if __name__ == "__main__":
    main()
