"""Progress of long runs (L2 planning, execution, sweeps): one status line rewritten in place
on a terminal, plain timestamped lines where the output is a log (CI), nothing when quiet.

The kernel knows no skill, part or cell: producers report generic events - a level's plan
found (`plan`), a bottom-level step run (`step`), anything else (`note`) - and the reporter
keeps "how far" itself: for each level the plan at hand and which of its steps is being
refined, read from the order of the events. The planner's existing callback (a string,
`"L1: plan of 15 steps"`) is accepted as it is; a plugin reports through `current()`, which
is a no-op outside a run that shows progress::

    with reporting(Progress(levels=["L0", "L1", "L2"])) as p:
        plan(domain, progress=p, executor=...)      # the executor calls current().step(...)
"""
from __future__ import annotations

import contextlib
import contextvars
import re
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import TextIO

_PLAN_MESSAGE = re.compile(r"^(?P<level>[^:\s]+): plan of (?P<n>\d+) steps?$")


@dataclass
class _Level:
    """One level's plan at hand: its length and how many of its steps were started."""

    steps: int = 0
    started: int = 0
    plans: int = 0


@dataclass
class Progress:
    """Reports events to `stream`. mode: "auto" (a status line on a terminal, else lines),
    "tty", "lines" or "quiet". `delay_s`: nothing is shown before the run is that old (a run
    that ends sooner stays silent); `min_interval_s`: in lines mode, minor events (plans of
    the bottom level, where steps are reported anyway) at most this often; `t0`: when the
    run started (several reporters of one command share it); `prefix` starts every line."""

    levels: Sequence[str] = ()
    stream: TextIO | None = None
    mode: str = "auto"
    delay_s: float = 0.0
    min_interval_s: float = 2.0
    prefix: str = ""
    t0: float = field(default_factory=time.perf_counter)
    _last_line: float = field(default=-1e9, init=False)
    _state: dict = field(default_factory=dict, init=False)
    _status_shown: bool = field(default=False, init=False)
    _failed_since_plan: bool = field(default=False, init=False)
    steps_done: int = field(default=0, init=False)
    lines: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if self.stream is None:
            self.stream = sys.stderr
        if self.mode == "auto":
            isatty = getattr(self.stream, "isatty", None)
            self.mode = "tty" if isatty is not None and isatty() else "lines"
        if self.mode not in ("tty", "lines", "quiet"):
            raise ValueError(f"progress mode {self.mode!r}: auto, tty, lines or quiet")
        self.levels = list(self.levels)

    # ------------------------------------------------------------------ events
    def __call__(self, message: str) -> None:
        """The planner's callback: "LEVEL: plan of N steps" is a plan event, anything else a note."""
        m = _PLAN_MESSAGE.match(message.strip())
        if m:
            self.plan(m["level"], int(m["n"]))
        else:
            self.note(message)

    def plan(self, level: str, steps: int) -> None:
        """A plan of `steps` steps was found on `level`."""
        if level not in self.levels:
            self.levels.append(level)
        k = self.levels.index(level)
        here = self._state.setdefault(level, _Level())
        bottom = k == len(self.levels) - 1
        # a plan while this level's last one still had steps to go (or one of them failed) is
        # a re-plan of the same sub-problem; the bottom level's steps count only where they
        # are reported (an executor runs them)
        unfinished = here.started < here.steps and (not bottom or self.steps_done > 0)
        replan = here.plans > 0 and (unfinished or self._failed_since_plan)
        if not replan and k > 0:                      # a new sub-problem: the parent's next step
            parent = self._state.setdefault(self.levels[k - 1], _Level())
            parent.started = min(parent.started + 1, parent.steps) if parent.steps else parent.started + 1
        here.steps, here.started, here.plans = steps, 0, here.plans + 1
        for deeper in self.levels[k + 1:]:
            self._state.pop(deeper, None)
        self._failed_since_plan = False
        what = "re-planned" if replan else "planned"
        self._emit(f"{level}: {what}, {steps} step{'' if steps == 1 else 's'}", minor=bottom)

    def step(self, what: str, ok: bool = True, detail: str = "") -> None:
        """A bottom-level step ran (`ok`: it did what it should); `what` names it."""
        self.steps_done += 1
        bottom = self.levels[-1] if self.levels else ""
        here = self._state.get(bottom)
        if here is not None:
            here.started = min(here.started + 1, here.steps)
        if not ok:
            self._failed_since_plan = True
        state = "done" if ok else "FAILED"
        self._emit(f"step {self.steps_done} {state}: {what}" + (f" ({detail})" if detail else ""))

    def note(self, message: str, minor: bool = False) -> None:
        """Anything else worth a line (a phase starting, a file written)."""
        self._emit(message, minor=minor)

    # ------------------------------------------------------------------ output
    def where(self) -> str:
        """How far the run is, top level first: "L0 2/6, L1 5/15"."""
        parts = []
        for level in self.levels:
            s = self._state.get(level)
            if s is None or not s.steps:
                continue
            parts.append(f"{level} {s.started}/{s.steps}")
        return ", ".join(parts)

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def _emit(self, message: str, minor: bool = False) -> None:
        if self.mode == "quiet":
            return
        t = self.elapsed()
        if t < self.delay_s:
            return
        where = self.where()
        text = f"{self.prefix}[{t:7.1f} s] " + (f"{where} | " if where else "") + message
        if self.mode == "tty":
            width = 200
            self.stream.write("\r\x1b[K" + text[:width])
            self._status_shown = True
        else:
            if minor and t - self._last_line < self.min_interval_s:
                return
            self.stream.write(text + "\n")
            self._last_line = t
            self.lines += 1
        self.stream.flush()

    def close(self) -> None:
        """End the status line (a terminal's next output starts on a line of its own)."""
        if self.mode == "tty" and self._status_shown:
            self.stream.write("\r\x1b[K")
            self.stream.flush()
            self._status_shown = False


class _Silent:
    """What `current()` gives outside a reported run: every event is dropped."""

    def __call__(self, message: str) -> None:
        pass

    def plan(self, level: str, steps: int) -> None:
        pass

    def step(self, what: str, ok: bool = True, detail: str = "") -> None:
        pass

    def note(self, message: str, minor: bool = False) -> None:
        pass


_SILENT = _Silent()
_CURRENT: contextvars.ContextVar = contextvars.ContextVar("setplan_progress", default=_SILENT)


def current() -> Progress | _Silent:
    """The reporter of the run in progress (a silent one where none is set)."""
    return _CURRENT.get()


@contextlib.contextmanager
def reporting(progress: Progress | None) -> Iterator[Progress | _Silent]:
    """Make `progress` the current reporter for the block (None: silent); closes it after."""
    token = _CURRENT.set(progress if progress is not None else _SILENT)
    try:
        yield current()
    finally:
        _CURRENT.reset(token)
        if progress is not None:
            progress.close()


def for_command(quiet: bool = False, levels: Sequence[str] = (), delay_s: float = 2.0,
                stream: TextIO | None = None, prefix: str = "") -> Progress:
    """The reporter a command uses: quiet with --quiet, else a status line or lines (stderr)."""
    return Progress(levels=levels, stream=stream, mode="quiet" if quiet else "auto", delay_s=delay_s,
                    prefix=prefix)
