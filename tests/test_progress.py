"""Progress of long runs: lines in a log, a status line on a terminal, nothing when quiet;
"how far" read from the order of generic events (plans per level, executed steps)."""
from __future__ import annotations

import io

from setplan.progress import Progress, current, for_command, reporting


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def lines_of(p: Progress) -> list[str]:
    return p.stream.getvalue().splitlines()


def test_a_log_gets_one_line_per_event_with_how_far_and_the_time():
    p = Progress(levels=["L0", "L1", "L2"], stream=io.StringIO(), min_interval_s=0.0)
    assert p.mode == "lines"
    p("L0: plan of 2 steps")
    p("L1: plan of 3 steps")
    p("L2: plan of 2 steps")
    p.step("pick(arm=left, object=box)")
    p.step("place(arm=left, object=box)", ok=False, detail="grasp empty")
    out = lines_of(p)
    assert len(out) == 5 and all(line.startswith("[") and " s] " in line for line in out)
    assert "L0 1/2, L1 1/3, L2 1/2 | step 1 done: pick(arm=left, object=box)" in out[3]
    assert "step 2 FAILED: place(arm=left, object=box) (grasp empty)" in out[4]


def test_how_far_follows_sub_problems_and_re_plans():
    p = Progress(levels=["L0", "L1", "L2"], stream=io.StringIO(), min_interval_s=0.0)
    p.plan("L0", 2)
    p.plan("L1", 2)                      # refines L0 step 1
    for _ in range(2):                   # L1 steps 1 and 2, one executed L2 step each
        p.plan("L2", 1)
        p.step("s")
    assert p.where() == "L0 1/2, L1 2/2, L2 1/1"
    p.plan("L1", 3)                      # the next L0 step's sub-problem
    assert p.where() == "L0 2/2, L1 0/3"
    p.plan("L2", 2)
    p.step("a", ok=False)
    p.plan("L2", 2)                      # after a failed step: a re-plan of the same L1 step
    assert p.where() == "L0 2/2, L1 1/3, L2 0/2" and "re-planned" in lines_of(p)[-1]


def test_planning_without_execution_counts_bottom_plans_as_sub_problems():
    p = Progress(levels=["L0", "L1"], stream=io.StringIO(), min_interval_s=0.0)
    p.plan("L0", 3)
    p.plan("L1", 4)
    p.plan("L1", 5)
    assert p.where() == "L0 2/3, L1 0/5"


def test_a_terminal_gets_one_status_line_rewritten_in_place_and_cleared_at_the_end():
    stream = _Tty()
    p = for_command(levels=["L0"], delay_s=0.0, stream=stream)
    assert p.mode == "tty"
    p("L0: plan of 2 steps")
    p.note("something else")
    text = stream.getvalue()
    assert "\n" not in text and text.count("\r\x1b[K") == 2
    p.close()
    assert stream.getvalue().endswith("\r\x1b[K")


def test_quiet_and_short_runs_print_nothing():
    quiet = for_command(quiet=True, stream=io.StringIO())
    quiet("L0: plan of 2 steps")
    quiet.step("x")
    assert quiet.stream.getvalue() == ""
    early = for_command(delay_s=3600.0, stream=io.StringIO())
    early("L0: plan of 2 steps")
    assert early.stream.getvalue() == ""


def test_minor_events_are_thinned_in_a_log():
    p = Progress(levels=["L0", "L1"], stream=io.StringIO(), min_interval_s=3600.0)
    p.plan("L0", 1)
    for _ in range(5):
        p.plan("L1", 2)                  # bottom-level plans: minor
    assert len(lines_of(p)) == 1          # the L0 line; the L1 plans right after it are dropped


def test_plugins_report_through_the_current_reporter_and_are_silent_outside_a_run():
    current().step("nobody listens")     # no error, no output
    p = Progress(levels=["L0"], stream=io.StringIO())
    with reporting(p):
        current().step("pick")
        current().note("sensed the cell")
    current().step("after the run")
    assert [line.split("] ", 1)[1] for line in lines_of(p)] == ["step 1 done: pick", "sensed the cell"]
