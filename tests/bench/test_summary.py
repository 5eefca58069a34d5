"""summary.csv, the table and the figures count a failed run as a failure only: its
backtracks, length and time are not mixed into the successful runs' statistics, and every
point of a figure says how many runs it has."""
from __future__ import annotations

from setplan.bench import format_table, plot, summarize, summary_columns


def _row(seed: int, success: bool, length: int, backtracks: int, t: float) -> dict:
    return {"parts": 3, "screws": 1, "domain": "optimized", "seed": seed, "success": success,
            "plan_length": length, "backtracks": backtracks, "planning_time_s": t, "valid": True if success else None}


ROWS = [_row(0, True, 24, 3, 2.0), _row(1, True, 26, 3, 4.0), _row(2, False, 0, 25, 90.0)]


def test_failed_runs_are_counted_as_failures_not_in_the_statistics():
    (s,) = summarize(ROWS, ["optimized"], "screws")
    assert (s["runs"], s["successes"], s["failures"], s["success_rate"]) == (3, 2, 1, round(2 / 3, 4))
    assert (s["backtracks_mean"], s["backtracks_std"], s["backtracks_max"]) == (3.0, 0.0, 3.0)
    assert (s["plan_length_mean"], s["plan_length_min"], s["plan_length_max"]) == (25.0, 24.0, 26.0)
    assert s["planning_time_s_max"] == 4.0
    assert list(s) == summary_columns("screws")


def test_a_point_without_a_successful_run_has_no_statistics():
    (s,) = summarize([_row(0, False, 0, 7, 1.0)], ["optimized"], "screws")
    assert s["failures"] == 1 and s["backtracks_mean"] == "" and s["plan_length_mean"] == ""


def test_the_table_has_a_failed_column_and_says_what_the_statistics_are_over():
    table = format_table(summarize(ROWS, ["optimized"], "screws"))
    head, _, line, note = table.splitlines()
    assert "failed" in head and line.split()[:4] == ["3", "optimized", "3", "1"]
    assert "successful runs" in note


def test_figures_label_each_point_with_its_run_counts(tmp_path, monkeypatch):
    import matplotlib.axes
    texts: list[str] = []
    original = matplotlib.axes.Axes.annotate

    def annotate(self, text, *args, **kwargs):
        texts.append(text)
        return original(self, text, *args, **kwargs)
    monkeypatch.setattr(matplotlib.axes.Axes, "annotate", annotate)
    summary = summarize(ROWS + [dict(_row(0, True, 30, 4, 3.0), parts=4, screws=2)], ["optimized"], "screws")
    paths = plot(summary, ["optimized"], tmp_path)
    assert all(p.read_bytes()[:4] == b"\x89PNG" for p in paths)
    assert texts.count("2/3") == 3 and texts.count("1/1") == 3     # three panels, one label per point
