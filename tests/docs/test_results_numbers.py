"""The numbers README.md, docs/results.md and docs/architecture.md state are those of the
committed results in docs/results/ (bench/results_tables.py renders them; `--write` updates
the documents after a new sweep)."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
import results_tables as tables  # bench/ is no package: imported from its path


def test_every_generated_table_of_results_md_is_what_the_committed_sweeps_give():
    found = tables.blocks(tables.DOC.read_text())
    assert set(found) == set(tables.TABLES), "a generated table lost its markers, or one is new"
    for name, body in found.items():
        assert body == tables.TABLES[name](), f"docs/results.md table {name!r} is stale: " \
                                              "run .venv/bin/python bench/results_tables.py --write"


def test_the_committed_summaries_are_those_of_their_runs():
    """summary.csv of each sweep is what `setplan bench` computes from its runs.csv now (failed
    runs counted as failures only): the figures drawn from them show the same numbers."""
    import csv
    for folder in tables.SWEEPS:
        path = tables.RESULTS / folder / "summary.csv"
        if not path.exists():
            continue
        with open(path, newline="") as fh:
            committed = list(csv.DictReader(fh))
        fresh = tables.summary(folder)
        assert len(committed) == len(fresh), folder
        for c, f in zip(committed, fresh):
            for key in ("runs", "successes", "failures", "plan_length_mean", "backtracks_mean", "backtracks_max"):
                assert key in c, f"docs/results/{folder}/summary.csv lacks {key}: run bench/results_tables.py --resummarize"
                want = f[key]
                assert (c[key] == "" and want == "") or float(c[key]) == pytest.approx(float(want)), (folder, key)


def test_readme_states_the_l1_sweeps_numbers():
    readme = " ".join((ROOT / "README.md").read_text().split())          # prose wraps anywhere
    steps = tables.per_screw()
    lengths = tables.l1_lengths()
    m = re.search(r"every further screw costs (\d+) robot steps", readme)
    assert m and int(m[1]) == steps["original"], (m and m[1], steps)
    m = re.search(r'\("optimized"\), it costs (\d+) \(', readme)
    assert m and int(m[1]) == steps["optimized"]
    m = re.search(r"62 parts: (\d+) versus (\d+) L1 steps", readme)
    assert m and (int(m[1]), int(m[2])) == (lengths[(60, "original")], lengths[(60, "optimized")])


def test_architecture_md_counts_the_l1_steps_per_screw_as_the_sweep_does():
    text = " ".join((ROOT / "docs" / "architecture.md").read_text().split())
    steps = tables.per_screw()
    counts = [int(n) for n in re.findall(r"(\d+) L1 steps per screw", text)]
    assert counts == [steps["original"], steps["optimized"]], counts


def test_results_md_states_the_l1_lines_and_the_62_part_lengths():
    text = " ".join(tables.DOC.read_text().split())
    lengths = tables.l1_lengths()
    steps = tables.per_screw()
    for domain in ("original", "optimized"):
        base = lengths[(1, domain)] - steps[domain]
        assert f"{base} + {steps[domain]}N ({domain})" in text, (domain, base, steps[domain])
    assert f"L0-L1: {lengths[(60, 'original')]} (original) / {lengths[(60, 'optimized')]} (optimized)" in text


def test_results_md_states_the_demos_measured_run():
    import json
    demo = json.loads((tables.RESULTS / "demo" / "summary.json").read_text())
    text = " ".join(tables.DOC.read_text().split())
    t = demo["timing"]
    runs = {r["domain"]: r for r in demo["runs"]}
    assert f"**{round(t['user_s'] + t['sys_s'])} s of CPU** ({t['user_s']:.1f} s user, {t['sys_s']:.1f} s sys" in text
    assert f"peak RSS {t['max_rss_kb'] / 1024 ** 2:.2f} GiB" in text
    o, g = runs["optimized"], runs["original"]
    assert (f"optimized {o['plan_length']} L2 steps ({o['backtracks']} backtracks), original {g['plan_length']} "
            f"({g['backtracks']})") in text
    assert f"{o['video_frames'] + g['video_frames']} video frames" in text
    assert f"({t['lines_before_table']} lines before its table)" in text
    assert all(r["status"] == "success" and r["valid"] and r["goal_in_sim"] for r in runs.values())


def test_results_md_quotes_the_paper_sweeps_backtracks_as_its_table_has_them():
    rows = {(int(s["screws"]), s["domain"]): s for s in tables.summary("l2/paper")}
    text = " ".join(tables.DOC.read_text().split())
    lo, hi = rows[(1, "original")], rows[(6, "original")]
    assert (f"({lo['backtracks_mean']:.1f} ± {lo['backtracks_std']:.1f} at N = 1 to {hi['backtracks_mean']:.1f} ± "
            f"{hi['backtracks_std']:.1f} at N = 6 over 100 runs each") in text
