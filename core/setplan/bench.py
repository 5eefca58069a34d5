"""`setplan bench`: the paper's experiment (DESIGN.md section 7) as a resumable sweep.

Each run is one (value, domain, seed) triple -> one row of ``runs.csv``, where the value is
that of the swept integer parameter (``--sweep NAME=1,2,4``, or a declared parameter's own
flag with a comma list); the column is named after the parameter (``point`` when nothing is
swept) and ``parts`` is what the product model counts. Seeds are
``base seed + run index``, so the original and optimized domains of one size see the same
seeds.  Runs go to a local process pool by default or,
with ``--scheduler ADDRESS``, to an existing Dask distributed cluster; in both cases the worker
function :func:`run_one` gets plain parameters only and builds its own Kernel (cached per
process).  Each finished row is appended to ``runs.csv`` and flushed at once, and a re-run with
the same ``--out`` skips the triples already there, so an interrupted sweep loses nothing but
the runs in flight.  At the end the sweep writes ``summary.csv`` and the two plots in the
manner of the paper's figures 6 and 7, and prints the summary table.
"""
from __future__ import annotations

import csv
import io
import os
import statistics
import sys
import threading
from collections.abc import Iterable, Sequence
from pathlib import Path

from .files import read_checked, write_atomic

DOMAINS = ("original", "optimized")
POINT = "point"            # the key column when no parameter is swept
SUMMARY_STATS = ("plan_length", "backtracks", "planning_time_s")


# --------------------------------------------------------------------------- columns

def run_columns(levels: Sequence[str], swept: str = POINT, execute: bool = False) -> list[str]:
    """The runs.csv header for these levels and the swept parameter; executed sweeps add
    what the executor judged in the world (injected fault, recovery, goal, retries)."""
    cols = ["parts", swept, "domain", "seed", "success", "plan_length"]
    cols += [f"steps_{lv}" for lv in levels]
    cols += ["backtracks"] + [f"backtracks_{lv}" for lv in levels]
    cols += ["planning_time_s"] + [f"time_{lv}_s" for lv in levels]
    if execute:
        cols += list(EXECUTION_COLUMNS)
    cols += ["execution_time_s", "valid", "status"]
    return cols


EXECUTION_COLUMNS = ("fault", "injected_at", "recovered", "goal_in_sim", "max_step_retries")


def _execution_fields(result) -> dict:
    """The executed run's columns from the executor's report (empty where it says nothing)."""
    ex = (result.extras or {}).get("execution") or {}
    faults = ex.get("faults") or []
    f = faults[0] if faults else {}
    return {"fault": f.get("kind", ""), "injected_at": f.get("step") or "",
            "recovered": "" if not f else bool(f.get("recovered")),
            "goal_in_sim": "" if ex.get("goal_in_sim") is None else bool(ex["goal_in_sim"]),
            "max_step_retries": ex.get("max_step_retries",
                                       ((result.extras or {}).get("retries") or {}).get("max_step_retries", ""))}


def summary_columns(swept: str = POINT) -> list[str]:
    """summary.csv's header: counts first (a failed run is counted as a failure, here only),
    then the statistics over the successful runs."""
    cols = ["parts", swept, "domain", "runs", "successes", "failures", "success_rate", "valid_rate"]
    for stat in SUMMARY_STATS:
        cols += [f"{stat}_{agg}" for agg in ("mean", "std", "min", "max")]
    return cols


# --------------------------------------------------------------------------- the worker

_KERNELS: dict[tuple, object] = {}
_KERNEL_LOCK = threading.Lock()


def _worker_kernel(block: tuple[str, ...]):
    """One Kernel per worker process (and plugin block list); Kernel.discover costs ~1 s."""
    with _KERNEL_LOCK:
        kernel = _KERNELS.get(block)
        if kernel is None:
            from .kernel import Kernel
            kernel = _KERNELS[block] = Kernel.discover(block=list(block))
        return kernel


def fault_options(fault: str) -> dict:
    """The executor options of a sweep's fault entry: a fault file (a .yaml or .yml path, from
    --fault-file) or a kind's name (--faults)."""
    if not fault:
        return {}
    return {"fault_file": fault} if fault.endswith((".yaml", ".yml")) else {"fault": fault}


def run_one(product: str, params: dict, domain: str, seed: int, levels: Sequence[str],
            noise: float = 0.05, block: Sequence[str] = (), execute: str | None = None,
            cell: str | None = None, swept: str = POINT, value: int = 0, fault: str = "",
            reuse: bool = False, learn: str | None = None) -> dict:
    """Plan once with plain parameters and return the runs.csv row (a dict of plain values).
    `reuse`: the planner replays an operator's last refinement before searching (off: every
    refinement is searched and its failures counted, as in the paper's experiment).

    `params` are the product's and cell's parameters with the swept one (`swept` = `value`)
    set. Never raises for a planning or composition error: the row then has success False and
    the error in ``status``, so one bad run does not end the sweep.
    """
    from .run import plan_once
    levels = list(levels)
    row: dict = {"parts": 0, swept: value, "domain": domain, "seed": seed}   # parts: from the model
    if execute:
        row.update(fault=fault, injected_at="", recovered="", goal_in_sim="", max_step_retries="")
    try:
        kernel = _worker_kernel(tuple(block))
        composed, result, report = plan_once(kernel, product, dict(params), domain == "optimized", levels,
                                             seed, execute=execute, noise=noise, cell=cell, reuse=reuse,
                                             learn=learn, **fault_options(fault))
        row["parts"] = composed.notes.get("parts", 0)     # as the product counts them
    except Exception as exc:                       # noqa: BLE001 - recorded in the row
        row.update(success=False, plan_length=0, backtracks=0, planning_time_s=0.0,
                   execution_time_s=0.0, valid="",
                   status=f"error: {type(exc).__name__}: {exc}".replace("\n", " ")[:300])
        for lv in levels:
            row.update({f"steps_{lv}": 0, f"backtracks_{lv}": 0, f"time_{lv}_s": 0.0})
        return row
    row.update(success=bool(result.success), plan_length=result.plan_length,
               backtracks=result.backtracks,
               planning_time_s=round(result.planning_time_s, 6),
               execution_time_s=round(result.execution_time_s, 6),
               valid="" if report is None else bool(report.valid),
               status=result.status + (f": {result.reason}" if result.reason else ""))
    if execute:
        row.update(_execution_fields(result), fault=fault)
    for lv in levels:
        st = result.levels.get(lv)
        row[f"steps_{lv}"] = st.steps if st else 0
        row[f"backtracks_{lv}"] = st.backtracks if st else 0
        row[f"time_{lv}_s"] = round(st.time_s, 6) if st else 0.0
    row["status"] = str(row["status"]).replace("\n", " ")[:300]
    return row


# --------------------------------------------------------------------------- runs.csv

def _swept(row: dict) -> str:
    """The key column of a runs.csv or summary.csv row: the second one (after ``parts``)."""
    return list(row)[1]


def _key(row: dict) -> tuple[int, str, int, str]:
    return int(row[_swept(row)]), str(row["domain"]), int(row["seed"]), str(row.get("fault") or "")


def _parse(row: dict) -> dict:
    out = dict(row)
    for k, v in row.items():
        if k in ("domain", "status", "fault", "injected_at"):
            continue
        if k in ("success", "valid", "recovered", "goal_in_sim"):
            out[k] = None if v in ("", None) else v == "True"
        elif k == "max_step_retries":
            out[k] = None if v in ("", None) else int(v)
        elif k in ("parts", _swept(row), "seed", "plan_length", "backtracks") or \
                k.startswith(("steps_", "backtracks_")):
            out[k] = int(v)
        else:
            out[k] = float(v)
    return out


def load_runs(path: Path, columns: Sequence[str] | None = None) -> list[dict]:
    """The complete rows of runs.csv (parsed), dropping a torn last line left by a kill.

    With ``columns``, a file written with another header (other levels) is an error: a sweep
    cannot be continued with different columns.
    """
    if not path.exists() or path.stat().st_size == 0:
        return []
    text = path.read_text()
    if not text.endswith("\n"):                   # a row cut off mid-write: drop it on disk too
        text = text[: text.rfind("\n") + 1]
        write_atomic(path, text)
    lines = text.splitlines()
    if not lines:
        return []
    reader = csv.DictReader(lines)
    if columns is not None and list(reader.fieldnames or []) != list(columns):
        raise ValueError(f"{path} has columns {reader.fieldnames}, this sweep writes {list(columns)}; "
                         "use another --out (or the same --levels) to continue it")
    rows, seen = [], set()
    for raw in reader:
        if None in raw or any(v is None for v in raw.values()):
            continue
        try:
            row = _parse(raw)
        except (TypeError, ValueError):
            continue
        if _key(row) in seen:
            continue
        seen.add(_key(row))
        rows.append(row)
    return rows


class RunsWriter:
    """Appends rows to runs.csv, flushing (and fsyncing) each one as it arrives."""

    def __init__(self, path: Path, columns: Sequence[str]):
        new = not path.exists() or path.stat().st_size == 0
        self._fh = open(path, "a", newline="")
        self._w = csv.DictWriter(self._fh, fieldnames=list(columns), extrasaction="ignore")
        if new:
            self._w.writeheader()
            self._flush()

    def _flush(self) -> None:
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def write(self, row: dict) -> None:
        self._w.writerow({k: ("" if v is None else v) for k, v in row.items()})
        self._flush()

    def close(self) -> None:
        self._fh.close()


def check_settings(path: Path, settings: dict, has_rows: bool) -> None:
    """Refuse to continue a sweep written with other settings (its rows would be mixed with
    this sweep's under the same keys); record the settings of a new sweep in ``path``."""
    import json
    if path.exists():
        try:
            before = json.loads(read_checked(path, "settings file", 2**20))
        except (OSError, ValueError) as exc:          # ReadError (a FIFO, too large) included
            raise ValueError(f"{path}: unreadable settings of an earlier sweep ({exc}); use another --out") from None
        differ = [f"{k}: {before.get(k)!r} there, {v!r} here" for k, v in settings.items() if before.get(k) != v]
        if differ:
            raise ValueError(f"{path.parent} holds a sweep with other settings ({'; '.join(differ)}); "
                             "use another --out, or the same settings to continue it")
        return
    if has_rows:
        print(f"setplan bench: note: {path.parent} has runs but no settings.json (an older sweep); "
              "continuing it with these settings", file=sys.stderr)
    write_atomic(path, json.dumps(settings, indent=1, sort_keys=True) + "\n")


def _rewrite_sorted(path: Path, columns: Sequence[str], rows: list[dict], order) -> None:
    """Rewrite runs.csv sorted by (swept value, domain, seed), atomically."""
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        for row in sorted(rows, key=order):
            w.writerow({k: ("" if v is None else v) for k, v in row.items()})
    os.replace(tmp, path)


# --------------------------------------------------------------------------- summary

def domains_of(rows: Iterable[dict], first: Sequence[str]) -> list[str]:
    """The domains in `rows`: those of `first` in its order, then any others (a folder may
    hold runs of domains this sweep did not ask for)."""
    return list(first) + sorted({r["domain"] for r in rows} - set(first))


def summarize(rows: Iterable[dict], domains: Sequence[str], swept: str = POINT) -> list[dict]:
    """Per swept value x domain: runs, successes, failures, success rate, and the mean, std,
    min and max of plan length, backtracks and planning time over the successful runs only
    (a failed run's backtracks - a search that gave up after hundreds - and its time are
    not a plan's: mixed in, they made "3.2 +- 2.0, max 25" of a point whose every plan had 3)."""
    groups: dict[tuple[int, str], list[dict]] = {}
    for r in rows:
        groups.setdefault((int(r[swept]), r["domain"]), []).append(r)
    rank = {d: i for i, d in enumerate(domains)}
    out = []
    for (value, domain), rs in sorted(groups.items(), key=lambda kv: (kv[0][0], rank.get(kv[0][1], 99))):
        ok = [r for r in rs if r["success"]]
        checked = [r for r in rs if r["valid"] is not None]
        s = {"parts": int(rs[0]["parts"]), swept: value, "domain": domain, "runs": len(rs),
             "successes": len(ok), "failures": len(rs) - len(ok), "success_rate": round(len(ok) / len(rs), 4),
             "valid_rate": round(sum(bool(r["valid"]) for r in checked) / len(checked), 4) if checked else ""}
        for stat in SUMMARY_STATS:
            vals = [float(r[stat]) for r in ok]
            if vals:
                s[f"{stat}_mean"] = round(statistics.fmean(vals), 6)
                s[f"{stat}_std"] = round(statistics.stdev(vals), 6) if len(vals) > 1 else 0.0
                s[f"{stat}_min"] = round(min(vals), 6)
                s[f"{stat}_max"] = round(max(vals), 6)
            else:
                for agg in ("mean", "std", "min", "max"):
                    s[f"{stat}_{agg}"] = ""
        out.append(s)
    return out


def write_summary(path: Path, summary: list[dict], swept: str = POINT) -> None:
    text = io.StringIO(newline="")
    w = csv.DictWriter(text, fieldnames=summary_columns(swept))
    w.writeheader()
    w.writerows(summary)
    write_atomic(path, text.getvalue())           # whole or not at all


def format_table(summary: list[dict]) -> str:
    """The summary for a terminal: the statistics are those of the successful runs; the
    failed ones are counted in their own column."""
    head = f"{'parts':>5} {'domain':<10} {'runs':>4} {'failed':>6} {'success':>7} {'valid':>5} " \
           f"{'plan length':>17} {'backtracks':>14} {'planning [s]':>17}"
    lines = [head, "-" * len(head)]

    def ms(s, stat, fmt):
        m, sd = s[f"{stat}_mean"], s[f"{stat}_std"]
        return "-" if m == "" else f"{m:{fmt}} ± {sd:{fmt}}"
    for s in summary:
        valid = "-" if s["valid_rate"] == "" else f"{s['valid_rate']:.0%}"
        failed = s.get("failures", s["runs"] - s["successes"])
        lines.append(f"{s['parts']:>5} {s['domain']:<10} {s['runs']:>4} {failed:>6} {s['success_rate']:>7.0%} {valid:>5} "
                     f"{ms(s, 'plan_length', '7.1f'):>17} {ms(s, 'backtracks', '5.1f'):>14} "
                     f"{ms(s, 'planning_time_s', '7.3f'):>17}")
    lines.append("(mean ± std over the successful runs; a failed run counts under 'failed' only)")
    return "\n".join(lines)


# --------------------------------------------------------------------------- plots

_STYLE = {"original": dict(color="tab:red", marker="s"), "optimized": dict(color="tab:blue", marker="o")}


def _series(summary, domain, stat):
    pts = [s for s in summary if s["domain"] == domain and s[f"{stat}_mean"] != ""]
    xs = [s["parts"] for s in pts]
    return (xs, [s[f"{stat}_mean"] for s in pts], [s[f"{stat}_std"] for s in pts],
            [s[f"{stat}_min"] for s in pts], [s[f"{stat}_max"] for s in pts],
            [(int(s["successes"]), int(s["runs"])) for s in pts])


def _panel(ax, summary, domains, stat, ylabel, title):
    """One statistic against parts per domain: mean ± std and the min-max band over the
    successful runs, each point labelled with its count of successful / all runs (red where
    runs failed); a point without one successful run is left out and said so."""
    for d in domains:
        xs, mean, std, lo, hi, counts = _series(summary, d, stat)
        none = [s["parts"] for s in summary if s["domain"] == d and s[f"{stat}_mean"] == ""]
        if not xs and not none:
            continue
        style = _STYLE.get(d, {})
        if xs:
            ax.fill_between(xs, lo, hi, alpha=0.15, color=style.get("color"), linewidth=0)
            ax.errorbar(xs, mean, yerr=std, capsize=3, label=f"{d} (mean ± std, band: min-max)", **style)
        for x, y, (ok, n) in zip(xs, hi, counts):
            ax.annotate(f"{ok}/{n}", (x, y), textcoords="offset points", xytext=(0, 4), ha="center",
                        fontsize=6, color="tab:red" if ok < n else style.get("color", "black"))
        if none:
            ax.plot([], [], " ", label=f"{d}: no successful run at {', '.join(map(str, none))} parts")
    ax.set_xlabel("number of parts")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.set_ylim(bottom=0)
    if ax.get_ylim()[1] <= 0:                      # all zero (no backtracking): keep a readable axis
        ax.set_ylim(0, 1)
    ax.legend(fontsize=8, title="over successful runs; labels: successful/all runs", title_fontsize=7)


def plot(summary: list[dict], domains: Sequence[str], out: Path, caption: str = "") -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    def save(fig, name: str) -> Path:
        if caption:
            fig.suptitle(caption, fontsize=9)
        fig.tight_layout()
        fig.savefig(out / name, dpi=120)
        plt.close(fig)
        return out / name

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    _panel(a, summary, domains, "plan_length", "bottom-level plan length [steps]", "Plan length")
    _panel(b, summary, domains, "backtracks", "backtracking steps", "Backtracking")
    fig6 = save(fig, "fig6_plan_length_backtracks.png")
    fig, ax = plt.subplots(figsize=(5.8, 4.2))
    _panel(ax, summary, domains, "planning_time_s", "planning time [s]", "Planning time")
    return [fig6, save(fig, "fig7_planning_time.png")]


# --------------------------------------------------------------------------- the sweep

def _ints(text) -> list[int]:
    if isinstance(text, (list, tuple)):
        return [int(x) for x in text]
    return [int(s) for s in str(text).split(",") if s.strip()]


def _names(text) -> list[str]:
    if isinstance(text, (list, tuple)):
        return list(text)
    return [s.strip() for s in str(text).split(",") if s.strip()]


def _ignore_sigint() -> None:
    """Pool initializer: Ctrl-C is the parent's to handle (it stops the workers itself)."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _iter_local(tasks, workers, submit_args, fresh: bool = False):
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed
    if not tasks:
        return
    # spawn: safe in processes that already run threads (a Dask client, a test's LocalCluster)
    pool = ProcessPoolExecutor(max_workers=max(1, workers), mp_context=mp.get_context("spawn"),
                               initializer=_ignore_sigint, max_tasks_per_child=1 if fresh else None)
    finished = False
    try:
        futures = [pool.submit(run_one, *submit_args(t)) for t in tasks]
        for fut in as_completed(futures):
            yield fut.result()
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:                      # interrupted: drop the queue, stop the runs in flight now
            procs = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for proc in procs:
                proc.terminate()
            for proc in procs:
                proc.join(5)


_CHILD = """
import json, os, sys
try:                                  # the run ends with the worker process that started it
    import ctypes, signal
    ctypes.CDLL(None).prctl(1, signal.SIGKILL)      # PR_SET_PDEATHSIG (Linux)
    if os.getppid() != int(sys.argv[3]):
        sys.exit(1)
except (OSError, AttributeError):
    pass
from setplan.bench import run_one
with open(sys.argv[1]) as fh:
    args = json.load(fh)
row = run_one(*args)
with open(sys.argv[2], "w") as fh:
    json.dump(row, fh)
"""


def run_one_fresh(*args) -> dict:
    """`run_one` in a Python process of its own, started by this one and waited for: a Dask
    worker's task, so that a row is what `setplan plan --seed K` gives whatever the worker
    ran before (black-box operators learn: caches, recent IK solutions, random streams). A
    plain subprocess, since a Dask worker may be a daemon process, which multiprocessing does
    not let have children; plain values in and out (JSON files), nothing unpickled. A run
    whose process dies (not its planning: run_one records that in the row) raises, so Dask
    runs it again, on this worker or another."""
    import json
    import subprocess
    import tempfile
    with tempfile.TemporaryDirectory(prefix="setplan-run-") as tmp:
        src, dst = Path(tmp) / "args.json", Path(tmp) / "row.json"
        src.write_text(json.dumps(list(args)))
        proc = subprocess.run([sys.executable, "-c", _CHILD, str(src), str(dst), str(os.getpid())],
                              stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if proc.returncode != 0 or not dst.exists():
            tail = proc.stderr.decode(errors="replace").strip().splitlines()[-1:] or [""]
            raise RuntimeError(f"setplan bench: the run's process ended with status {proc.returncode}: {tail[0]}")
        return json.loads(dst.read_text())


def _iter_dask(tasks, address, submit_args, fresh: bool = False):
    """Rows from a Dask cluster as they finish; with `fresh`, each run in a process of its own
    (run_one_fresh). A worker lost mid-run loses nothing: the scheduler runs its tasks again
    on another worker (they are pure=False but deterministic: the same seed, the same row)."""
    from dask.distributed import Client, as_completed
    client = Client(address)
    try:
        if not tasks:
            return
        cols = list(zip(*[submit_args(t) for t in tasks]))
        futures = client.map(run_one_fresh if fresh else run_one, *cols, pure=False)
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            client.cancel(futures)
    finally:
        client.close()


def sweep(kernel, *, product: str, values: Sequence[int], runs: int, domains: Sequence[str],
          levels: Sequence[str], out: Path, noise: float = 0.05, workers: int = 2,
          scheduler: str | None = None, seed: int = 0, block: Sequence[str] = (),
          progress: bool = True, execute: str | None = None, swept: str = POINT,
          params: dict | None = None, cell: str | None = None,
          faults: Sequence[str] = (), reuse: bool = False, fresh: bool = False,
          learn: str | None = None) \
        -> tuple[list[dict], list[dict], list[dict]]:
    """Run (or continue) the sweep of parameter `swept` over `values` (with the fixed
    `params`) into ``out``; return (rows of this sweep, its summary rows, the summary of every
    row in ``out``, which is what summary.csv holds: a sweep that adds one point to a folder
    leaves the others' figures in place). `fresh`: each run (local or on Dask)
    in a process of its own, so that a row is what `setplan plan` with its seed gives (black-box
    operators learn: caches, recent IK solutions, the motion planner's random stream)."""
    from tqdm import tqdm
    out.mkdir(parents=True, exist_ok=True)
    columns = run_columns(levels, swept, execute=bool(execute))
    runs_path = out / "runs.csv"
    done = {_key(r) for r in load_runs(runs_path, columns)}
    # noise samples the world the geometric level plans in, so it matters without execution too
    settings = {"product": product, "levels": list(levels), "execute": execute,
                "noise": noise, "blocked": sorted(block)}
    if reuse:
        settings["reuse"] = True
    if learn:                    # rules carried run to run: one run after the other, in seed order
        settings["learn"] = True
        workers, scheduler = 1, None
        learn = str(Path(learn).resolve())
    if cell is not None or params:            # recorded only where given: older sweeps continue
        settings.update(cell=cell, params={k: str(v) for k, v in sorted((params or {}).items())})
    if faults:
        settings["faults"] = list(faults)
    check_settings(out / "settings.json", settings, has_rows=bool(done))
    wanted = [(s, d, seed + i, f) for s in values for d in domains for i in range(runs) for f in (faults or ("",))]
    todo = [t for t in wanted if t not in done]
    # big part counts first: the slowest runs do not end the sweep alone
    todo.sort(key=lambda t: (-t[0], t[1], t[2], t[3]))
    if learn:
        todo.sort(key=lambda t: (t[0], t[1], t[2], t[3]))

    def submit_args(t):
        s, d, sd, f = t
        point = dict(params or {}) if swept == POINT else dict(params or {}, **{swept: s})
        return (product, point, d, sd, list(levels), noise, tuple(block), execute, cell, swept, s, f, reuse,
                learn)

    where = f"Dask scheduler {scheduler}" if scheduler else f"{workers} local worker process(es)"
    print(f"setplan bench: {len(wanted)} runs ({len(wanted) - len(todo)} already in {runs_path}), "
          f"{len(todo)} to go on {where}", file=sys.stderr)
    writer = RunsWriter(runs_path, columns)
    it = _iter_dask(todo, scheduler, submit_args, fresh) if scheduler else _iter_local(todo, workers, submit_args, fresh)
    # a bar on a terminal; in a log (CI) one plain line per finished run instead
    from .progress import for_command
    tty = sys.stderr.isatty()
    bar = tqdm(total=len(wanted), initial=len(wanted) - len(todo), unit="run", desc="bench",
               disable=not progress or not tty, file=sys.stderr)
    lines = for_command(quiet=not progress or tty, delay_s=0.0)
    finished = len(wanted) - len(todo)
    try:
        for row in it:
            writer.write(row)
            finished += 1
            bar.set_postfix_str(f"{swept} {row[swept]} {row['domain']}", refresh=False)
            bar.update(1)
            lines.note(f"run {finished} of {len(wanted)}: {swept} {row[swept]}, {row['domain']}, seed {row['seed']}: "
                       f"{str(row.get('status', ''))[:80]}, plan length {row.get('plan_length')}")
    finally:
        bar.close()
        writer.close()
        if hasattr(it, "close"):
            it.close()
    rank = {d: i for i, d in enumerate(domains)}
    all_rows = load_runs(runs_path, columns)
    _rewrite_sorted(runs_path, columns, all_rows,
                    order=lambda r: (int(r[swept]), rank.get(r["domain"], 99), r["domain"], int(r["seed"]),
                                     r.get("fault") or ""))
    wanted_set = set(wanted)
    rows = [r for r in all_rows if _key(r) in wanted_set]
    summary = summarize(rows, domains, swept)
    folder = summarize(all_rows, domains_of(all_rows, domains), swept)
    write_summary(out / "summary.csv", folder, swept)
    return rows, summary, folder


def sweep_of(kernel, product: str, cell: str | None, args) -> tuple[str, list[int], dict]:
    """(swept parameter, its values, the fixed parameters) from the command line: `--sweep
    NAME=V1,V2`, else the one integer parameter given by its own flag (`--NAME 1,2,4`); every
    other parameter (`--param NAME=VALUE`, other flags) is fixed. Nothing swept: one point."""
    from .arguments import PARAM_DEST, product_params
    params = product_params(args)
    own = {d[len(PARAM_DEST):]: v for d, v in vars(args).items() if d.startswith(PARAM_DEST) and v is not None}
    known = kernel.parameters(product, cell)
    ints = [n for n, p in known.items() if p.type is int and n not in ("seed",)]
    chosen: tuple[str, str] | None = None
    if getattr(args, "sweep", None):
        name, sep, text = args.sweep.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--sweep expects NAME=V1,V2,..., got {args.sweep!r}")
        chosen = (name.strip().replace("-", "_"), text)
    else:
        flagged = [(n, v) for n, v in own.items() if n in ints]
        listed = [(n, v) for n, v in flagged if "," in v]
        if len(listed) > 1:
            raise ValueError(f"one parameter is swept at a time; comma lists given for "
                             f"{', '.join(n for n, _ in listed)} (use --sweep NAME=... and --param for the rest)")
        chosen = listed[0] if listed else (flagged[0] if len(flagged) == 1 else None)
    if chosen is None:
        return POINT, [0], params
    name, text = chosen
    if name not in ints:
        raise ValueError(f"--sweep {name}: not an integer parameter of {product!r}; integer parameters: "
                         f"{', '.join(ints) or 'none'}")
    try:
        values = _ints(text)
    except ValueError:
        raise ValueError(f"--sweep {name}: values must be integers, got {text!r}") from None
    if not values:
        raise ValueError(f"--sweep {name}: no values given")
    params.pop(name, None)
    return name, values, params


def run_bench(kernel, args) -> int:
    """The `setplan bench` command (see cli.py for the arguments)."""
    try:
        domains = _names(args.domains)
        levels = _names(args.levels)
    except ValueError as exc:
        print(f"setplan bench: error: {exc}", file=sys.stderr)
        return 2
    bad = [d for d in domains if d not in DOMAINS]
    if bad or not domains or not levels or args.runs < 1:
        print(f"setplan bench: error: need --runs >= 1, --levels and --domains from "
              f"{','.join(DOMAINS)} (got domains {domains})", file=sys.stderr)
        return 2
    for err in getattr(kernel, "errors", []) or []:
        print(f"setplan: warning: {err}", file=sys.stderr)
    executors = sorted(kernel.registered("executor"))
    if getattr(args, "execute", None) and args.execute not in executors:
        print(f"setplan bench: error: no executor {args.execute!r}; registered: {', '.join(executors) or 'none'}",
              file=sys.stderr)
        return 2
    from .operators import FORMULA
    from .run import default_product
    try:
        args.product = default_product(kernel, args.product)
        cell = kernel.default_cell(getattr(args, "cell", None), args.product)
        swept, values, params = sweep_of(kernel, args.product, cell, args)
    except (KeyError, ValueError) as exc:
        print(f"setplan bench: error: {str(exc).strip(chr(34))}", file=sys.stderr)
        return 2
    # fail fast, here and readably, on a product, parameter or level the kernel cannot compose
    try:
        first = params if swept == POINT else dict(params, **{swept: min(values)})
        stateful = False
        for d in domains:
            composed = kernel.compose(args.product, cell=cell, levels=levels, optimize=d == "optimized", seed=0,
                                      **first)
            stateful |= any(op.kind != FORMULA for op in composed.operators)
    except Exception as exc:                        # noqa: BLE001
        print(f"setplan bench: error: cannot compose {args.product} with levels {','.join(levels)}: {exc}",
              file=sys.stderr)
        return 2
    if "optimized" in domains and not kernel.registered("optimizer"):
        print("setplan bench: error: --domains optimized needs an optimizer plugin, and none is loaded"
              + kernel.not_allowed_hint() + "; sweep --domains original only", file=sys.stderr)
        return 2
    for warning in getattr(kernel, "warnings", []):
        print(f"setplan: warning: {warning}", file=sys.stderr)
    block = [p[3:] for p in (getattr(args, "plugin_opts", None) or []) if p.startswith("no:")]
    faults = _names(getattr(args, "faults", None) or "") if getattr(args, "faults", None) else []
    files = [str(Path(f).resolve()) for f in _names(getattr(args, "fault_file", None) or "")]
    if (faults or files) and not getattr(args, "execute", None):
        print(f"setplan bench: error: {'--faults' if faults else '--fault-file'} needs --execute", file=sys.stderr)
        return 2
    try:                          # what the executor cannot take is refused before the first run
        for fault in faults:
            kernel.check_executor(args.execute, fault=fault)
    except (KeyError, ValueError) as exc:
        print(f"setplan bench: error: --faults: {str(exc).strip(chr(34))}", file=sys.stderr)
        return 2
    try:
        for path in files:
            kernel.check_executor(args.execute, fault_file=path)
    except (KeyError, ValueError) as exc:
        print(f"setplan bench: error: --fault-file: {str(exc).strip(chr(34))}", file=sys.stderr)
        return 2
    faults += files
    out = Path(args.out)
    try:
        rows, summary, folder = sweep(kernel, product=args.product, values=values, runs=args.runs,
                              domains=domains, levels=levels, out=out, noise=args.noise,
                              workers=args.workers, scheduler=args.scheduler,
                              seed=getattr(args, "seed", 0) or 0, block=block,
                              progress=not getattr(args, "quiet", False),
                              execute=getattr(args, "execute", None), swept=swept, params=params,
                              cell=cell, faults=faults, reuse=bool(getattr(args, "reuse", False)),
                              fresh=(stateful or bool(getattr(args, "execute", None)))
                              and not getattr(args, "shared_workers", False),
                              learn=getattr(args, "learn", None))
    except KeyboardInterrupt:
        print(f"\nsetplan bench: interrupted; the finished runs are in {out / 'runs.csv'}, "
              f"run the same command again to continue", file=sys.stderr)
        return 130
    except ValueError as exc:
        print(f"setplan bench: error: {exc}", file=sys.stderr)
        return 2
    caption = (f"{args.product}, levels {','.join(levels)}, {args.runs} runs per point, "
               f"seeds {getattr(args, 'seed', 0) or 0}..{(getattr(args, 'seed', 0) or 0) + args.runs - 1}")
    paths = plot(folder, domains_of(folder, domains), out, caption if folder == summary else
                 f"{args.product}, levels {','.join(levels)}, every run in {out / 'runs.csv'}")
    print(format_table(summary))
    failed = sum(not r["success"] for r in rows)
    invalid = sum(r["valid"] is False for r in rows)
    if failed or invalid:
        print(f"{failed} of {len(rows)} runs failed, {invalid} successful plans did not validate "
              f"against the original domain", file=sys.stderr)
    for p in [out / "runs.csv", out / "summary.csv", *paths]:
        print(p)
    return _exit_status(rows)


def _exit_status(rows: Sequence[dict]) -> int:
    """1 when a run errored (an exception instead of a result: an unknown fault kind, a broken
    plugin) or a successful plan did not validate; a plan that was not found is a result."""
    errored = [r for r in rows if str(r.get("status", "")).startswith("error")]
    invalid = [r for r in rows if r.get("valid") is False]
    if errored:
        print(f"setplan bench: {len(errored)} of {len(rows)} runs errored; the first: {errored[0]['status']}",
              file=sys.stderr)
    return 1 if errored or invalid else 0
