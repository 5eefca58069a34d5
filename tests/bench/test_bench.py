"""`setplan bench`: a tiny sweep, locally and on a Dask LocalCluster, checked row by row
against direct `plan_once` calls with the same seeds; and an interrupted sweep resumed."""
from __future__ import annotations

import csv
from pathlib import Path

import pytest

from setplan.bench import run_columns
from setplan.cli import main, plan_once

PRODUCT = "box-assembly"
SCREWS = (1, 2)
RUNS = 2
LEVELS = ["L0", "L1"]
DOMAINS = ("original", "optimized")
ARGS = ["bench", "--product", PRODUCT, "--screws", ",".join(map(str, SCREWS)), "--runs", str(RUNS),
        "--levels", ",".join(LEVELS), "--domains", ",".join(DOMAINS)]


def read_rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        assert reader.fieldnames == run_columns(LEVELS, "screws")
        return list(reader)


def key(row: dict) -> tuple[int, str, int]:
    return int(row["screws"]), row["domain"], int(row["seed"])


@pytest.fixture(scope="module")
def expected():
    """(screws, domain, seed) -> what a direct plan call with that seed gives."""
    from setplan.kernel import Kernel
    kernel = Kernel.discover()
    out = {}
    for s in SCREWS:
        for d in DOMAINS:
            for seed in range(RUNS):
                _, result, report = plan_once(kernel, PRODUCT, {"screws": s}, d == "optimized", LEVELS, seed)
                out[(s, d, seed)] = {
                    "success": str(result.success), "plan_length": str(result.plan_length),
                    "backtracks": str(result.backtracks),
                    **{f"steps_{lv}": str(st.steps) for lv, st in result.levels.items()},
                    "valid": "" if report is None else str(report.valid)}
    return out


def check_sweep(out: Path, expected: dict) -> list[dict]:
    rows = read_rows(out / "runs.csv")
    keys = [key(r) for r in rows]
    assert len(keys) == len(set(keys)), "duplicated runs"
    assert set(keys) == set(expected)
    for r in rows:
        want = expected[key(r)]
        assert int(r["parts"]) == int(r["screws"]) + 2
        for col, value in want.items():
            assert r[col] == value, (key(r), col, r[col], value)
        assert r["success"] == "True"
        assert float(r["planning_time_s"]) > 0
    with open(out / "summary.csv", newline="") as fh:
        summary = list(csv.DictReader(fh))
    assert {(int(s["screws"]), s["domain"]) for s in summary} == {(s, d) for s in SCREWS for d in DOMAINS}
    for s in summary:
        assert int(s["runs"]) == RUNS and float(s["success_rate"]) == 1.0
        lengths = [int(expected[(int(s["screws"]), s["domain"], i)]["plan_length"]) for i in range(RUNS)]
        assert float(s["plan_length_mean"]) == pytest.approx(sum(lengths) / RUNS)
    for png in ("fig6_plan_length_backtracks.png", "fig7_planning_time.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return rows


def test_local_sweep_matches_direct_calls_and_resumes(tmp_path, expected, capsys):
    out = tmp_path / "local"
    assert main(ARGS + ["--out", str(out), "--workers", "2"]) == 0
    printed = capsys.readouterr().out
    assert "parts" in printed and str(out / "runs.csv") in printed
    first = check_sweep(out, expected)

    # interrupt: lose three rows and leave a torn last line, as a kill mid-write would
    path = out / "runs.csv"
    lines = path.read_text().splitlines(keepends=True)
    kept, dropped = lines[:1] + lines[1:-3], lines[-3:]
    path.write_text("".join(kept) + dropped[0][: len(dropped[0]) // 2])
    assert main(ARGS + ["--out", str(out), "--workers", "1"]) == 0
    second = check_sweep(out, expected)
    # the rows that were kept were not re-run (their timings are untouched)
    before = {key(r): r for r in first}
    after = {key(r): r for r in second}
    for line in kept[1:]:
        k = key(dict(zip(run_columns(LEVELS, "screws"), next(csv.reader([line])))))
        assert after[k] == before[k]

    # a complete sweep run again does no work and changes nothing
    assert main(ARGS + ["--out", str(out)]) == 0
    assert {key(r): r for r in read_rows(path)} == after


def test_a_sweep_of_one_point_keeps_the_folders_other_points_in_its_summary(tmp_path, expected):
    """Adding runs for one point to a folder rewrites summary.csv over all of runs.csv."""
    out = tmp_path / "folder"
    assert main(ARGS + ["--out", str(out), "--workers", "1"]) == 0
    path = out / "runs.csv"
    lines = path.read_text().splitlines(keepends=True)
    gone = [ln for ln in lines[1:] if ln.startswith("3,1,original,1,")]
    assert len(gone) == 1
    path.write_text("".join(ln for ln in lines if ln not in gone))
    one_point = ["bench", "--product", PRODUCT, "--screws", "1", "--runs", str(RUNS), "--levels",
                 ",".join(LEVELS), "--domains", "original", "--out", str(out), "--workers", "1"]
    assert main(one_point) == 0
    check_sweep(out, expected)


def test_dask_sweep_matches_direct_calls(tmp_path, expected):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        out = tmp_path / "dask"
        assert main(ARGS + ["--out", str(out), "--scheduler", cluster.scheduler_address]) == 0
        check_sweep(out, expected)
        # resume on the cluster as well
        path = out / "runs.csv"
        lines = path.read_text().splitlines(keepends=True)
        path.write_text("".join(lines[:-2]))
        assert main(ARGS + ["--out", str(out), "--scheduler", cluster.scheduler_address]) == 0
        check_sweep(out, expected)


def test_columns_follow_levels():
    cols = run_columns(["L0", "L1", "L2"], "screws")
    for lv in ("L0", "L1", "L2"):
        assert {f"steps_{lv}", f"backtracks_{lv}", f"time_{lv}_s"} <= set(cols)
    assert cols[:6] == ["parts", "screws", "domain", "seed", "success", "plan_length"]


def test_other_levels_in_the_same_out_is_an_error(tmp_path):
    out = tmp_path / "x"
    out.mkdir()
    (out / "runs.csv").write_text(",".join(run_columns(["L0"], "screws")) + "\n")
    assert main(ARGS + ["--out", str(out)]) == 2


def test_sweep_any_integer_parameter_by_name(tmp_path):
    out = tmp_path / "sweep"
    args = ["bench", "--sweep", "screws=1", "--runs", "1", "--domains", "optimized", "--levels", "L0,L1",
            "--workers", "1", "--out", str(out)]
    assert main(args) == 0
    with open(out / "runs.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["screws"], r["domain"], r["success"]) for r in rows] == [("1", "optimized", "True")]


@pytest.mark.parametrize("bad, message", [
    (["--sweep", "nope=1,2"], "not an integer parameter"),
    (["--sweep", "screws=a,b"], "values must be integers"),
    (["--param", "nope=3"], "unknown parameter nope"),
    (["--sweep", "screws"], "--sweep expects NAME="),
])
def test_bad_sweeps_are_errors_that_name_the_parameters(tmp_path, capsys, bad, message):
    assert main(["bench", "--out", str(tmp_path / "x"), "--runs", "1"] + bad) == 2
    err = capsys.readouterr().err
    assert message in err and "screws" in err


@pytest.mark.parametrize("extra, fresh", [
    (["--levels", "L0,L1"], False),                           # formula levels: workers may be shared
    (["--levels", "L0,L1,L2"], True),                         # black-box operators learn: one process per run
    (["--levels", "L0,L1,L2", "--shared-workers"], False),
])
def test_runs_with_black_box_levels_get_a_process_each(tmp_path, monkeypatch, extra, fresh):
    import setplan.bench as bench

    class Seen(Exception):
        pass

    def sweep(*_a, **kw):
        raise Seen(kw["fresh"])
    monkeypatch.setattr(bench, "sweep", sweep)
    with pytest.raises(Seen) as seen:
        main(["bench", "--screws", "1", "--runs", "1", "--out", str(tmp_path / "o"), *extra])
    assert seen.value.args[0] is fresh
