"""The numbers of docs/results.md and README.md, generated from the committed results.

Every table of docs/results.md that a `setplan bench` sweep produced sits between
`<!-- generated: NAME ... -->` and `<!-- /generated -->` and is rendered here from the sweep's
committed files (summary.csv, recomputed from runs.csv with `setplan.bench.summarize`: the
statistics are over the successful runs, a failed run counts as a failure only). README's
headline numbers come from the L1 sweep. tests/docs/test_results_numbers.py checks that the
documents say what these functions give; `--write` rewrites the generated blocks, `--resummarize`
first recomputes every sweep folder's summary.csv and figures from its runs.csv.

Run: .venv/bin/python bench/results_tables.py [--resummarize] [--write]
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"
DOC = ROOT / "docs" / "results.md"
SWEEPS = ("l1", "l2/paper", "l2/shortcuts", "l2/mid", "l2/mid16", "l2/mid10", "l2/mid10-aside", "l2/large",
          "l2/large-reuse", "l2/large-reuse-aside", "l2/paper-seeds40-41", "l3")


def summary(folder: str) -> list[dict]:
    """The summary of every run in docs/results/FOLDER/runs.csv, as `setplan bench` writes it."""
    from setplan.bench import domains_of, load_runs, summarize
    rows = load_runs(RESULTS / folder / "runs.csv")
    swept = list(rows[0])[1] if rows else "point"
    return summarize(rows, domains_of(rows, ("original", "optimized")), swept)


def resummarize(folder: str) -> None:
    """summary.csv and the two figures of a sweep folder, again from its runs.csv."""
    from setplan.bench import domains_of, load_runs, plot, summarize, write_summary
    path = RESULTS / folder
    rows = load_runs(path / "runs.csv")
    if not rows:
        return
    swept = list(rows[0])[1]
    domains = domains_of(rows, ("original", "optimized"))
    folded = summarize(rows, domains, swept)
    write_summary(path / "summary.csv", folded, swept)
    settings = json.loads((path / "settings.json").read_text()) if (path / "settings.json").exists() else {}
    levels = ",".join(settings.get("levels") or sorted({k[6:] for k in rows[0] if k.startswith("steps_")}))
    seeds = sorted({int(r["seed"]) for r in rows})
    plot(folded, domains, path, f"{settings.get('product', 'box-assembly')}, levels {levels}, every run in "
                                f"docs/results/{folder}/runs.csv (seeds {seeds[0]}..{seeds[-1]})")


# --------------------------------------------------------------------------- formatting

def _pct(x) -> str:
    return "-" if x in ("", None) else f"{100 * float(x):.0f}%"


def _ms(s: dict, stat: str, digits: int, exact_int: bool = False) -> str:
    """mean ± std, or the value alone where every successful run had the same integer."""
    m, sd = s[f"{stat}_mean"], s[f"{stat}_std"]
    if m == "":
        return "-"
    if exact_int and float(sd) == 0 and float(m).is_integer():
        return str(int(m))
    return f"{float(m):.{digits}f} ± {float(sd):.{digits}f}"


def _order(rows: list[dict], setting_rank: dict[str, int] | None = None) -> list[dict]:
    rank = {"original": 0, "optimized": 1}
    return sorted(rows, key=lambda r: (int(r["parts"]), rank.get(r["domain"], 9),
                                       (setting_rank or {}).get(r.get("setting", ""), 0)))


def l1_table() -> str:
    head = ("| parts | screws | domain | runs | success | valid | plan length | backtracks | "
            "planning time [s] (mean ± std) |\n|---:|---:|---|---:|---:|---:|---:|---:|---:|")
    lines = [head]
    for s in _order(summary("l1")):
        lines.append(f"| {s['parts']} | {s['screws']} | {s['domain']} | {s['runs']} | {_pct(s['success_rate'])} | "
                     f"{_pct(s['valid_rate'])} | {_ms(s, 'plan_length', 1, True)} | {_ms(s, 'backtracks', 1, True)} | "
                     f"{_ms(s, 'planning_time_s', 3)} |")
    return "\n".join(lines)


def _l2_table(parts: list[tuple[str, str, set | None]]) -> str:
    """Rows from several sweep folders: (folder, its L1 setting's label, the (screws, domain)
    pairs to take, None: all)."""
    head = ("| parts | screws | domain | L1 | runs | success | valid | plan length | backtracks | "
            "planning time [s] |\n|---:|---:|---|---|---:|---:|---:|---:|---:|---:|")
    rows = []
    for folder, label, only in parts:
        for s in summary(folder):
            if only is None or (int(s["screws"]), s["domain"]) in only:
                rows.append(dict(s, setting=label))
    settings = {label: k for k, (_, label, _) in enumerate(parts)}
    lines = [head]
    for s in _order(rows, settings):
        lines.append(f"| {s['parts']} | {s['screws']} | {s['domain']} | {s['setting']} | {s['runs']} | "
                     f"{_pct(s['success_rate'])} | {_pct(s['valid_rate'])} | {_ms(s, 'plan_length', 1)} | "
                     f"{_ms(s, 'backtracks', 1)} | {_ms(s, 'planning_time_s', 1)} |")
    return "\n".join(lines)


def l3_table() -> str:
    """The executed sweep: per point and domain, from runs.csv (goal judged in the cell, retries)."""
    from setplan.bench import load_runs
    rows = load_runs(RESULTS / "l3" / "runs.csv")
    head = ("| parts | domain | runs | success | goal_in_sim | valid | plan length | backtracks | planning [s] (mean) | "
            "execution [s] (mean) | max retries |\n|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    lines = [head]
    for s in sorted(summary("l3"), key=lambda s: (int(s["parts"]), 0 if s["domain"] == "optimized" else 1)):
        rs = [r for r in rows if int(r["parts"]) == int(s["parts"]) and r["domain"] == s["domain"]]
        ok = [r for r in rs if r["success"]]
        goal = sum(bool(r["goal_in_sim"]) for r in rs) / len(rs)
        ex = sum(float(r["execution_time_s"]) for r in ok) / len(ok) if ok else float("nan")
        retries = max(int(r["max_step_retries"] or 0) for r in rs)
        lines.append(f"| {s['parts']} | {s['domain']} | {s['runs']} | {_pct(s['success_rate'])} | {_pct(goal)} | "
                     f"{_pct(s['valid_rate'])} | {_ms(s, 'plan_length', 1)} | {_ms(s, 'backtracks', 1)} | "
                     f"{float(s['planning_time_s_mean']):.1f} | {ex:.1f} | {retries} |")
    return "\n".join(lines)


TABLES = {
    "l3": l3_table,
    "l1": l1_table,
    "l2-paper": lambda: _l2_table([("l2/paper", "as shipped", None), ("l2/shortcuts", "shortcut", None)]),
    "l2-larger": lambda: _l2_table([("l2/mid10", "as shipped", None),
                                    ("l2/large", "as shipped", {(60, "optimized")})]),
    "l2-large-reuse": lambda: _l2_table([("l2/large-reuse", "as shipped, reuse", None)]),
    "l2-aside": lambda: _l2_table([("l2/large-reuse-aside", "as shipped, reuse", None),
                                   ("l2/mid10-aside", "as shipped", None)]),
}

_BLOCK = re.compile(r"(<!-- generated: (?P<name>[\w-]+)[^>]*-->\n)(?P<body>.*?)(\n<!-- /generated -->)", re.DOTALL)


def blocks(text: str) -> dict[str, str]:
    """{name: the table between its markers} of a document."""
    return {m["name"]: m["body"] for m in _BLOCK.finditer(text)}


def rewrite(text: str) -> str:
    return _BLOCK.sub(lambda m: m.group(1) + TABLES[m["name"]]() + m.group(4), text)


# --------------------------------------------------------------------------- README's numbers

def l1_lengths() -> dict[tuple[int, str], int]:
    """{(screws, domain): plan length} of the L1 sweep (every run of a point has the same)."""
    out = {}
    for s in summary("l1"):
        assert float(s["plan_length_std"]) == 0, s
        out[(int(s["screws"]), s["domain"])] = int(float(s["plan_length_mean"]))
    return out


def per_screw() -> dict[str, int]:
    """What every further screw costs in L1 steps, per domain (from the two largest points)."""
    lengths = l1_lengths()
    out = {}
    for domain in ("original", "optimized"):
        ns = sorted(n for n, d in lengths if d == domain)
        a, b = ns[-2], ns[-1]
        out[domain] = (lengths[(b, domain)] - lengths[(a, domain)]) // (b - a)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resummarize", action="store_true", help="recompute every sweep's summary.csv and figures")
    ap.add_argument("--write", action="store_true", help="rewrite the generated tables of docs/results.md")
    args = ap.parse_args()
    if args.resummarize:
        for folder in SWEEPS:
            if (RESULTS / folder / "runs.csv").exists():
                resummarize(folder)
                print(f"docs/results/{folder}: summary.csv and figures redrawn")
    text = DOC.read_text()
    new = rewrite(text)
    if args.write and new != text:
        DOC.write_text(new)
        print(f"{DOC.relative_to(ROOT)}: generated tables rewritten")
    elif new != text:
        print(f"{DOC.relative_to(ROOT)}: generated tables differ from the committed results (run with --write)")
        return 1
    print("per screw:", per_screw(), "at 60 screws:", {d: n for (s, d), n in l1_lengths().items() if s == 60})
    return 0


if __name__ == "__main__":
    sys.exit(main())
