"""Parallel refinement: a black box's expensive answers computed by other processes (issue 25).

The bottom level's sub-problems form a chain (each starts where its predecessor's refinement
ends), so they are not refined side by side. What runs in parallel is what the planner need
not wait for: a black box may answer a query at once with an assumption ("a motion exists")
and hand the query itself to a pool of processes, whose answers arrive while the planner goes
on (the geometric engine's searched motions: setplan_geometry/deferral.py). When the plan is
made, every answer is awaited; where each came back as assumed, the plan is the plan of one
process, answer for answer. Where one did not, the planning that built on it is discarded and
the plan made again in this process alone: the same plan either way, only slower then.

Pools: `ForkPool(k)` forks k processes of this one (Linux, macOS); `DaskPool(address)` sends
the jobs to a Dask distributed cluster (`dask scheduler` / `dask worker`, docs/parallel.md).
A job is a function of its arguments (and of the answers of the jobs it depends on, passed
after them); jobs with the same `route` go to the same local process in order, so that one
that depends on another finds its answer there.

A black box takes part through a value in the state (an instance's role) that offers
`deferral(pool)`: an object with `begin()`, `settle() -> bool` (every answer as assumed),
`discard()` (forget what the discarded planning taught beyond pure answers), `end()` and
`counts`. Nothing here knows what the black box is.
"""
from __future__ import annotations

import os
import queue
import signal
import threading
import time
from collections.abc import Callable, Hashable, Iterable
from typing import Any

SUBPROBLEM = "setplan.subproblem"     # services key: the serial of the sub-problem being solved
LOST = object()                       # a job whose process died before answering
ATTEMPTS = 6                          # plannings with a pool before one without


class NotAsAssumed(BaseException):
    """A black box's answer came back otherwise than it assumed: the planning that built on it
    stops at once (not an Exception, so that no handler on the way takes it for a failure of
    the step it interrupts) and starts again, the answers known so far kept."""


def deferrals(state, pool) -> list:
    """The deferrals offered by the black boxes whose values are in `state`."""
    out, seen = [], set()
    for inst in state:
        for _, v in inst.role_items():
            make = getattr(v, "deferral", None)
            if make is not None and id(getattr(v, "model", v)) not in seen:
                seen.add(id(getattr(v, "model", v)))
                out.append(make(pool))
    return out


def open_pool(workers: int, scheduler: str | None):
    """The pool `setplan plan --workers K` / `--scheduler ADDRESS` asks for (None: plan in one
    process). K processes in all: the planner and K - 1 forked helpers."""
    if scheduler:
        return DaskPool(scheduler)
    if workers > 1:
        import multiprocessing as mp
        if "fork" in mp.get_all_start_methods():
            return ForkPool(workers - 1)
    return None


class ForkPool:
    """k forked processes answering jobs in the order sent (per route), off the planner's thread:
    a sender and a receiver thread per process keep the planner from ever blocking on a pipe."""

    def __init__(self, processes: int) -> None:
        self.processes = processes
        self.children: list[dict] = []
        self._ids = 0
        self._where: dict[int, int] = {}          # job -> process index
        self._routes: dict[Hashable, int] = {}
        self._inbox: queue.SimpleQueue = queue.SimpleQueue()
        self.counts = {"processes": processes, "lost": 0}

    def share(self, obj: Any) -> None:
        """What every job needs (a forked process has it already)."""
        return None

    def submit(self, fn: Callable, args: tuple, deps: Iterable[int] = (), route: Hashable = None) -> int:
        if not self.children:
            self._start()
        deps = list(deps)
        if deps and deps[0] in self._where:
            c = self._where[deps[0]]                  # where the answer it depends on is
        else:
            c = self._routes.setdefault(route, len(self._routes) % self.processes)
        self._ids += 1
        self._where[self._ids] = c
        self.children[c]["open"].add(self._ids)
        self.children[c]["out"].put((self._ids, fn, args, deps))
        return self._ids

    def poll(self) -> list[tuple[int, Any]]:
        out = []
        while True:
            try:
                item = self._inbox.get_nowait()
            except queue.Empty:
                return out
            out += self._taken(item)

    def wait(self) -> list[tuple[int, Any]]:
        """Every job's answer (jobs of a lost process are left out: the caller computes them)."""
        out = self.poll()
        while any(ch["open"] and ch["alive"] for ch in self.children):
            out += self._taken(self._inbox.get())
        return out

    def cancel(self) -> None:
        """Jobs not sent yet are dropped (another attempt starts)."""
        for ch in self.children:
            while True:
                try:
                    item = ch["out"].get_nowait()
                except queue.Empty:
                    break
                if item is not None:
                    ch["open"].discard(item[0])

    def close(self) -> None:
        for ch in self.children:
            ch["out"].put(None)
        for ch in self.children:
            if ch["proc"].is_alive():
                ch["proc"].join(1)
            if ch["proc"].is_alive():
                os.kill(ch["proc"].pid, signal.SIGKILL)
                ch["proc"].join(2)
        self.children = []

    # ------------------------------------------------------------------ internals
    def _taken(self, item) -> list[tuple[int, Any]]:
        c, job, value = item
        ch = self.children[c]
        if job is None:                               # the process ended
            ch["alive"] = False
            self.counts["lost"] += bool(ch["open"])
            return []
        ch["open"].discard(job)
        return [] if value is LOST else [(job, value)]

    def _start(self) -> None:
        import multiprocessing as mp
        ctx = mp.get_context("fork")
        ends = []
        for _ in range(self.processes):          # every process forked before any thread starts
            recv_job, send_job = ctx.Pipe(duplex=False)
            recv_ans, send_ans = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_serve, args=(recv_job, send_ans), daemon=True)
            proc.start()
            recv_job.close()
            send_ans.close()
            ends.append((send_job, recv_ans))
            self.children.append({"proc": proc, "out": queue.SimpleQueue(), "open": set(), "alive": True})
        for c, (send_job, recv_ans) in enumerate(ends):
            threading.Thread(target=_send, args=(c, self.children[c]["out"], send_job, self._inbox),
                             daemon=True).start()
            threading.Thread(target=_receive, args=(c, recv_ans, self._inbox), daemon=True).start()


def _send(c: int, out: queue.SimpleQueue, conn, inbox: queue.SimpleQueue) -> None:
    """Send the jobs to process c; one that cannot be sent (its process gone, or a job that
    does not pickle) comes back unanswered, for the caller to compute."""
    while True:
        item = out.get()
        if item is None:
            conn.close()
            return
        try:
            conn.send(item)
        except Exception:  # noqa: BLE001 - whatever it was, the job is answered elsewhere
            inbox.put((c, item[0], LOST))


def _receive(c: int, conn, inbox: queue.SimpleQueue) -> None:
    while True:
        try:
            job, value = conn.recv()
        except (EOFError, OSError):
            inbox.put((c, None, None))
            return
        inbox.put((c, job, value))


def _serve(jobs, answers) -> None:
    """A forked process: answer each job in order; the answers of earlier ones stay here for
    the jobs that depend on them."""
    import gc
    gc.freeze()                 # the planner's objects, inherited: never walked (or copied) here
    known: dict[int, Any] = {}
    while True:
        try:
            item = jobs.recv()
        except (EOFError, OSError):
            break
        job, fn, args, deps = item
        value = fn(*args, *[known.get(d, (None, {}))[0] for d in deps])
        known[job] = value
        answers.send((job, value))
        if _after_answer is not None:
            _after_answer(job)
    answers.close()
    os._exit(0)                 # at once: the planner waits for its helpers to end

_after_answer: Callable[[int], None] | None = None     # tests: called in a process after each answer


class DaskPool:
    """Jobs as tasks of a Dask distributed cluster; one that depends on others gets their
    answers from the cluster (a lost worker's tasks are computed again elsewhere by Dask)."""

    def __init__(self, address: str) -> None:
        try:
            from distributed import Client
        except ImportError as exc:          # the [dask] extra
            raise RuntimeError("--scheduler needs Dask distributed: pip install 'setplan[dask]'") from exc
        self.client = Client(address, timeout=30)
        self.futures: dict[int, Any] = {}
        self._open: set[int] = set()
        self._ids = 0
        self.counts = {"scheduler": address, "workers": len(self.client.scheduler_info().get("workers", {}))}

    def share(self, obj: Any):
        return self.client.scatter(obj, broadcast=True, hash=False)

    def submit(self, fn: Callable, args: tuple, deps: Iterable[int] = (), route: Hashable = None) -> int:
        self._ids += 1
        deps_f = [self.futures[d] for d in deps]
        self.futures[self._ids] = self.client.submit(_first_of, fn, args, *deps_f, pure=False)
        self._open.add(self._ids)
        return self._ids

    def poll(self) -> list[tuple[int, Any]]:
        done = [j for j in self._open if self.futures[j].done()]
        return self._collect(done)

    def wait(self) -> list[tuple[int, Any]]:
        from distributed import wait
        wait([self.futures[j] for j in self._open])
        return self._collect(list(self._open))

    def cancel(self) -> None:
        self.client.cancel([self.futures[j] for j in self._open])
        self._open.clear()

    def close(self) -> None:
        self.client.close()

    def _collect(self, jobs: list[int]) -> list[tuple[int, Any]]:
        out = []
        for j in sorted(jobs):
            self._open.discard(j)
            out.append((j, self.futures[j].result()))
        return out


def _first_of(fn: Callable, args: tuple, *deps):
    """A Dask task: fn with the first part of each dependency's answer (as a forked process does)."""
    return fn(*args, *[d[0] if d is not None else None for d in deps])


class Refinement:
    """Plannings with a pool: the black boxes deferring, every answer settled at the end; an
    attempt whose assumption failed is discarded and the next starts with what is known."""

    def __init__(self, pool, parts: list) -> None:
        self.pool, self.parts = pool, parts
        self.report: dict[str, Any] = {"attempts": 0}

    def __enter__(self) -> Refinement:
        return self

    def begin(self) -> None:
        self.report["attempts"] += 1
        for d in self.parts:
            d.begin()

    def settle(self) -> bool:
        """Every answer in; True where all came back as assumed."""
        t0 = time.perf_counter()
        settled = [d.settle() for d in self.parts]      # every part settled, also after one that failed
        self.report["waited_s"] = round(self.report.get("waited_s", 0.0) + time.perf_counter() - t0, 3)
        return all(settled)

    def discard(self) -> None:
        for d in self.parts:
            d.discard()

    def __exit__(self, *exc) -> None:
        for d in self.parts:
            d.end()
        for d in self.parts:
            for k, v in d.counts.items():
                self.report[k] = self.report.get(k, 0) + v if isinstance(v, (int, float)) else v
        self.report.update(self.pool.counts)
        self.pool.close()
