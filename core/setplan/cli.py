"""The `setplan` command line: plugins, plan, demo, explain, bench and the installed plugins' commands."""
from __future__ import annotations

import argparse
import gc
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from . import __version__, inputs
from .arguments import PARAM_DEST, parse_levels, product_params
from .files import FileProblem
from .hookspecs import ROLE_HOOKS
from .run import default_product, plan_once, resolve_levels, validation_text

_KERNELS: dict[tuple, object] = {}


def _discover(block: tuple[str, ...]):
    """One discovery per command (the declared flags need it before parsing, the command
    after); `main` starts every command with a fresh one."""
    import os

    from .kernel import ALLOW_ENV, Kernel
    key = (block, os.environ.get(ALLOW_ENV))
    if key not in _KERNELS:
        _KERNELS.clear()
        _KERNELS[key] = Kernel.discover(block=list(block))
    return _KERNELS[key]


def _kernel(args):
    block = tuple(p[3:] for p in (args.plugin_opts or []) if p.startswith("no:"))
    kernel = _discover(block)
    _report_plugin_errors(kernel, errors=False)      # the allow-list's warnings, for every command
    return kernel


def _report_plugin_errors(kernel, errors: bool = True) -> None:
    """Plugin errors and kernel warnings on stderr, each once (call again after composing);
    conflicts between plugins always (every command may be missing what they withhold)."""
    shown = kernel.__dict__.setdefault("_shown", set())
    conflicts = [str(c) for c in getattr(kernel, "conflicts", [])]
    for message in ([str(e) for e in kernel.errors] if errors else conflicts) + list(getattr(kernel, "warnings", [])):
        if message not in shown:
            shown.add(message)
            print(f"setplan: warning: {message}", file=sys.stderr)


def cmd_plugins(args) -> int:
    kernel = _kernel(args)
    infos = kernel.plugins(args.role)
    if args.json:
        print(json.dumps([i.to_json() for i in infos], indent=2))
        return 0
    if not infos:
        print("no plugins found (entry-point group 'setplan')")
    for info in infos:
        roles = ",".join(info.roles) or "-"
        print(f"{info.name:<14} {info.distribution} {info.version:<8} roles: {roles}")
        for kind, names in sorted(info.registered.items()):
            shown = ", ".join(names[:8]) + (f", ... ({len(names)})" if len(names) > 8 else "")
            print(f"    {kind:<10} {shown}")
        if info.error:
            print(f"    ERROR: {info.error}")
        for conflict in getattr(info, "conflicts", []):
            print(f"    CONFLICT: {conflict}")
    return 1 if kernel.errors and args.strict else 0



def _message(exc: Exception) -> str:
    """An exception's text for a user (a KeyError's str() adds quotes)."""
    return str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)


def cmd_products(args) -> int:
    """Products and cells with the parameters each declares (`--param NAME=VALUE`, `--NAME`)."""
    kernel = _kernel(args)
    _report_plugin_errors(kernel)

    def entry(kind: str, name: str) -> dict:
        item = kernel.registered(kind)[name]
        pset = kernel.product_params(name) if kind == "product" else kernel.cell_params(name)
        from .kernel import RUN_PARAMS
        params = [p.to_json() for p in pset.params.values()]
        for p in params:               # seed and noise come from the run: its defaults are the true ones
            run = RUN_PARAMS.get(p["name"])
            if run is not None:
                p.update(default=run.default, help=(p["help"] or run.help) + f" (set by the run: --{p['name']})")
        out = {"name": name, "description": item.extra.get("description", ""),
               "plugin": item.origin.plugin, "distribution": item.origin.distribution,
               "params": params}
        if kind == "product":
            out["cell"] = item.extra.get("cell")          # its cell where several are installed
        else:
            out["default"] = bool(item.extra.get("default"))
        return out
    data = {"products": [entry("product", n) for n in kernel.products()],
            "cells": [entry("cell", n) for n in kernel.cells()]}
    if args.json:
        print(json.dumps(data, indent=2, default=str))
        return 0
    for kind in ("products", "cells"):
        print(f"{kind}:" if data[kind] else f"{kind}: none installed")
        for e in data[kind]:
            mark = f" (default cell: {e['cell']})" if e.get("cell") else " (default)" if e.get("default") else ""
            print(f"  {e['name']:<20} {e['description']}{mark}  [{e['plugin']} ({e['distribution']})]")
            for p in e["params"]:
                rng = "" if p["min"] is None and p["max"] is None else \
                    f", {'' if p['min'] is None else p['min']}..{'' if p['max'] is None else p['max']}"
                flag = "--" + p["name"].replace("_", "-")
                print(f"      {flag:<18} {p['type']}{rng}, default {p['default']!r}: {p['help'] or '-'}")
    return 0


PARAM_COMMANDS = ("plan", "bench", "demo", "optimize")   # and every plugin command that `composes`


def cmd_plan(args) -> int:
    """`setplan plan`. Without --execute, the cyclic collector is off for the command (and
    back as it was after it): the plan's objects live until it ends, and every collection
    after planning walked all of them again while validating and writing the plan file (1000
    parts: 0.5 s of CPU). Planning formulas makes no cyclic garbage of size; planning with
    black boxes turns the collector on while it runs (`plans_collector`)."""
    if args.execute:
        return _cmd_plan(args)
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        return _cmd_plan(args)
    finally:
        if was_enabled:
            gc.enable()


def _cmd_plan(args) -> int:
    kernel = _kernel(args)
    _report_plugin_errors(kernel)
    try:
        t0 = time.perf_counter()

        def progress(message: str) -> None:
            print(f"[{time.perf_counter() - t0:7.2f} s] {message}", file=sys.stderr, flush=True)
        product = default_product(kernel, args.product)
        levels = resolve_levels(kernel, product, product_params(args), parse_levels(args.levels),
                                args.execute, args.cell)
        from .progress import for_command, reporting  # a status line, or lines in a log
        reporter = for_command(quiet=args.quiet, levels=levels, delay_s=0.0 if args.verbose else 2.0)
        with reporting(reporter):
            run = plan_once(kernel, product,
                                               product_params(args), args.optimize,
                                               levels, args.seed, args.algorithm,
                                               args.execute, args.noise, args.record,
                                               progress=progress if args.verbose else reporter,
                                               heuristic=args.heuristic, reduction=args.reduction,
                                               reuse=args.reuse, cell=args.cell, fault=args.fault,
                                               fault_file=args.fault_file,
                                               learn=args.learn, workers=args.workers,
                                               scheduler=args.scheduler)
    except Exception as exc:  # noqa: BLE001 - a bad product file, a broken plugin: say where
        _report_plugin_errors(kernel)
        print(f"setplan plan: error: {_message(exc)}", file=sys.stderr)
        return 2
    _report_plugin_errors(kernel)
    domain, result, report, valid = run.domain, run.result, run.report, run.valid
    for event in (result.extras.get("learning") or {}).get("events", []):    # adopted, retracted
        print(f"setplan plan: learning: {event}", file=sys.stderr)
    data = run.to_json()
    if args.json:
        from .plan_file import write_plan_json
        write_plan_json(args.json, data)           # atomic; a failed write ends the command in main()
    print(f"{domain.name} ({'optimized' if result.optimized else 'original'}), levels {','.join(domain.levels)}: "
          f"{result.status}" + (f" - {result.reason}" if result.reason else ""))
    if not result.success and result.final_state is not None:     # which goal part, and what blocked it
        from .diagnose import why_no_plan
        for line in why_no_plan(domain, result.final_state):
            print(f"  {line}")
    print(f"  plan length {result.plan_length}, backtracks {result.backtracks}, "
          f"planning {result.planning_time_s:.3f} s" +
          (f", execution {result.execution_time_s:.1f} s" if args.execute else "") +
          ("" if valid is None else f", valid: {valid}" +
           (f" ({validation_text(report)})" if validation_text(report) else "")))
    ex = result.extras.get("execution") or {}
    if args.execute and "goal_in_sim" in ex:          # what the executor judged in the world
        faults = "; ".join(f"{f['kind']} at {f.get('step') or '(not injected)'}: detected {f.get('detected')}, "
                           f"recovered {f.get('recovered')}" for f in ex.get("faults") or [])
        print(f"  goal in the executed world: {ex['goal_in_sim']}, most retries of one step: "
              f"{ex.get('max_step_retries')}" + (f", fault: {faults}" if faults else ""))
    for what, path in (ex.get("files") or {}).items():        # what the executor wrote, by name
        print(f"  wrote {what}: {path}")
    for name, st in result.levels.items():
        print(f"  {name}: {st.steps} steps, {st.searches} searches, {st.expansions} expansions, "
              f"{st.backtracks} backtracks, {st.time_s:.3f} s")
    if args.verbose:
        shown = result.original_plan if result.original_plan is not None else result.plan
        if result.original_plan is not None:
            print("  plan in the original domain's ids (harmonized ids after '<-' where they differ):")
        for k, step in enumerate(shown):
            label = _ref_label(step) if result.original_plan is not None else step.label()
            harmonized = result.plan[k].label() if result.original_plan is not None else ""
            print(f"  {k + 1:4d}. {label}" + (f"  <- {harmonized}" if harmonized and harmonized != label else ""))
    return 0 if result.success and valid is not False else 1


def _ref_label(ref) -> str:
    """A StepRef as Step.label() writes a step: op(role=id, ...; param=value)."""
    args = ", ".join(f"{r}={i}" for r, i in ref.bindings.items())
    extra = ", ".join(f"{k}={v}" for k, v in ref.params.items())
    return f"{ref.operator}({args}{'; ' + extra if extra else ''})"


def cmd_demo(args) -> int:
    from .demo import run_demo
    return run_demo(_kernel(args), args)


def cmd_explain(args) -> int:
    if args.domain:
        try:
            explain_file = _kernel(args).exporter("optimized-domain-explainer")
        except KeyError:
            print("setplan explain --domain needs an optimizer plugin that registers an "
                  "'optimized-domain-explainer' (setplan-harmonizer does)", file=sys.stderr)
            return 2
        print(explain_file(args.domain))
        return 0
    if not args.file:
        print("setplan explain: give a plan JSON file or --domain FILE", file=sys.stderr)
        return 2
    from .explain import explain_plan_json
    from .plan_file import PlanFileError, load_plan_json
    try:
        data = load_plan_json(args.file, product=getattr(args, "product", None))
    except PlanFileError as exc:
        print(f"setplan explain: error: {exc}", file=sys.stderr)
        return 2
    print(explain_plan_json(data))
    return 0


def cmd_rules(args) -> int:
    """`setplan rules FILE`: the rules a --learn file holds, with their evidence."""
    from .planning.rules_file import RulesFileError, format_rules, load_rules
    if not Path(args.file).exists():
        print(f"setplan rules: error: {args.file}: no such file", file=sys.stderr)
        return 2
    try:
        rules, _settings = load_rules(args.file)
    except RulesFileError as exc:
        print(f"setplan rules: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps([r.to_yaml() | {"describe": r.describe()} for r in rules], indent=1, ensure_ascii=False))
    else:
        print("\n".join(format_rules(rules)))
    return 0


def cmd_optimize(args) -> int:
    kernel = _kernel(args)
    try:
        domain = kernel.compose(default_product(kernel, args.product), cell=args.cell,
                                levels=parse_levels(args.levels), optimize=True, **product_params(args))
    except Exception as exc:  # noqa: BLE001 - an unknown parameter or cell, a broken plugin: say so
        print(f"setplan optimize: error: {exc}", file=sys.stderr)
        return 2
    try:
        save = kernel.exporter("optimized-domain")
    except KeyError:
        print("setplan optimize needs an optimizer plugin that registers an 'optimized-domain' "
              "writer (setplan-harmonizer does)", file=sys.stderr)
        return 2
    save(domain, Path(args.out))
    print(args.out)
    return 0


def cmd_bench(args) -> int:
    from .bench import run_bench
    return run_bench(_kernel(args), args)


def _product_args(p, declared) -> None:
    """--product, --cell, --param NAME=VALUE and one flag per declared parameter."""
    p.add_argument("--product", default=None, help="default: the only installed product")
    p.add_argument("--cell", default=None,
                   help="default: the product's own cell where several are installed (`setplan products` "
                        "names it), else the only installed one")
    p.add_argument("--param", action="append", metavar="NAME=VALUE", default=[],
                   help="a product or cell parameter (repeatable; `setplan products` lists them)")
    group = p.add_argument_group("parameters of the product and cell") if declared else None
    for name, spec in (declared or {}).items():
        flag = "--" + name.replace("_", "-")
        try:
            group.add_argument(flag, dest=PARAM_DEST + name, default=None, metavar=spec.type.__name__.upper(),
                               help=f"{spec.help or name} [{spec.describe()}; {spec.owner}]"
                               + (" (bench: a comma list sweeps it)" if p.prog.endswith("bench")
                                  and spec.type is int else ""))
        except argparse.ArgumentError:
            pass                       # the flag is the command's own: --param NAME=VALUE still works


def build_parser(declared: dict | None = None, commands: dict | None = None) -> argparse.ArgumentParser:
    """The parser; `declared` (name -> Param) adds the chosen product's and cell's
    parameters as flags of the commands that compose a domain; `commands` (name -> Command)
    are the installed plugins' own subcommands."""
    parser = argparse.ArgumentParser(prog="setplan", description=__doc__)
    parser.add_argument("--version", action="version", version=f"setplan {__version__}")
    parser.add_argument("-p", dest="plugin_opts", action="append", metavar="no:NAME",
                        help="block a plugin by name (repeatable), like pytest's -p no:NAME")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("plugins", help="list discovered plugins by role")
    p.add_argument("--json", action="store_true", help="print the list as JSON")
    p.add_argument("--role", choices=list(ROLE_HOOKS), help="only the plugins of this role")
    p.add_argument("--strict", action="store_true", help="exit 1 when a plugin failed to load")
    p.set_defaults(func=cmd_plugins)

    p = sub.add_parser("products", help="list products and cells with their parameters")
    p.add_argument("--json", action="store_true", help="print the list as JSON")
    p.set_defaults(func=cmd_products)

    def planning_args(p):
        p.add_argument("--optimize", dest="optimize", action="store_true", default=True,
                       help="harmonize the domain before planning (default)")
        p.add_argument("--no-optimize", dest="optimize", action="store_false",
                       help="plan in the suppliers' domain as it is (the 'original' domain)")
        p.add_argument("--levels", default=None, help="comma-separated levels (default L0,L1; with "
                       "--execute, the levels the executor needs)")
        p.add_argument("--seed", type=inputs.seed, default=0,
                       help="the run's seed: the sampled world of a noisy cell, the executor's noise (default 0)")
        p.add_argument("--algorithm", choices=["astar", "gbfs", "ucs"], default="astar",
                       help="astar (default), gbfs (greedy), ucs (uniform cost: shortest plans)")
        p.add_argument("--heuristic", default="goal-count",
                       help="goal-count (default; not admissible), zero, or a registered heuristic")
        p.add_argument("--no-reduction", dest="reduction", action="store_false", default=True,
                       help="search without the partial-order reduction of independent items")
        p.add_argument("--no-reuse", dest="reuse", action="store_false", default=True,
                       help="search every sub-problem (do not replay an operator's last refinement first)")

    p = sub.add_parser("plan", help="plan (and optionally execute) a product in the cell")
    planning_args(p)
    p.add_argument("--json", metavar="FILE", type=inputs.output_file,
                   help="write the plan file (plan tree, levels, failures; docs/schema/plan.schema.json) to FILE")
    p.add_argument("--execute", metavar="EXECUTOR", default=None,
                   help="run the plan with this registered executor (`setplan plugins` lists them; "
                        "sim: the simulated cell)")
    p.add_argument("--noise", type=inputs.noise_m, default=0.05,
                   help=f"initial object position noise [m], 0..{inputs.MAX_NOISE_M} (default 0.05)")
    p.add_argument("--record", metavar="FILE", type=inputs.output_file,
                   help="with --execute sim: record the execution to FILE, an .mp4 (H.264, 320x240, a 4x "
                        "time-lapse) or a .gif (160x120); the execution report goes beside it as "
                        "<stem>.execution.json (both printed)")
    p.add_argument("--learn", metavar="FILE", default=None,
                   help="rules learned from failed refinements: read from FILE where it exists, used, "
                        "extended by this run and written back (YAML; `setplan rules FILE` lists them)")
    p.add_argument("--workers", type=inputs.count, default=1,
                   help="K local processes in all: the planner and K-1 that plan its searched motions "
                        "while it goes on (default 1: one process; the same plan either way: docs/parallel.md)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="a Dask distributed scheduler (tcp://HOST:PORT) whose workers plan the searched "
                        "motions instead of local processes (docs/parallel.md)")
    p.add_argument("--fault", metavar="KIND", default=None,
                   help="with --execute: inject one fault of this kind at a step drawn from --seed "
                        "(the executor names its kinds; docs/execution.md)")
    p.add_argument("--fault-file", metavar="FAULTS.yaml", default=None,
                   help="with --execute: inject the faults this file describes (when, what, to which object, "
                        "how much; docs/execution.md)")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="print every plan found while planning (timestamped, on stderr) and the bottom-level plan")
    p.add_argument("-q", "--quiet", action="store_true",
                   help="no progress (by default a run longer than 2 s shows it on stderr: a status line "
                        "on a terminal, lines in a log)")
    _product_args(p, declared)
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser("demo", help="the dual-arm demo on the embedded default scenario")
    _product_args(p, declared)
    p.add_argument("--levels", default=None, help="default: every level the product's cell has operators on")
    p.add_argument("--out", default="out/demo", type=inputs.output_dir,
                   help="folder for the plan files, videos, plan inspector pages and summary.json (default out/demo)")
    p.add_argument("--seed", type=inputs.seed, default=0, help="the run's seed (default 0)")
    p.add_argument("--no-execute", action="store_true", help="plan only, do not run the simulation")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines, only the summary")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("explain", help="print a plan tree (or an optimized domain) readably")
    p.add_argument("file", nargs="?", help="a plan file written by `setplan plan --json` (or the demo's plan_*.json)")
    p.add_argument("--domain", metavar="FILE", help="an optimized domain written by `setplan optimize`")
    p.add_argument("--product", default=None, help="refuse a plan file of another product")
    p.set_defaults(func=cmd_explain)

    p = sub.add_parser("rules", help="list the rules a `--learn FILE` holds, with their evidence")
    p.add_argument("file", help="a rules file written by `setplan plan --learn` or `setplan bench --learn`")
    p.add_argument("--json", action="store_true", help="print the rules as JSON")
    p.set_defaults(func=cmd_rules)

    p = sub.add_parser("optimize", help="harmonize offline and write the optimized domain to a file")
    p.add_argument("--levels", default="L0,L1", help="comma-separated levels to compose (default L0,L1)")
    p.add_argument("--out", required=True, type=inputs.output_file, help="the file the optimized domain goes to")
    _product_args(p, declared)
    p.set_defaults(func=cmd_optimize)

    p = sub.add_parser("bench", help="sweep parts x domains, write runs.csv, summary.csv and plots")
    p.add_argument("--sweep", metavar="NAME=V1,V2,...", default=None,
                   help="the integer parameter to sweep and its values (a declared parameter's own "
                        "flag with a comma list does the same)")
    p.add_argument("--runs", type=inputs.count, default=3, help="runs per point and domain, seeds --seed.. (default 3)")
    p.add_argument("--noise", type=inputs.noise_m, default=0.05,
                   help=f"initial object position noise [m], 0..{inputs.MAX_NOISE_M} (default 0.05)")
    p.add_argument("--domains", default="original,optimized",
                   help="comma-separated: original, optimized (default both)")
    p.add_argument("--levels", default="L0,L1", help="comma-separated levels (default L0,L1)")
    p.add_argument("--out", default="out/bench", type=inputs.output_dir,
                   help="folder for runs.csv, summary.csv, settings.json and the figures; a folder with "
                        "runs of the same settings is continued (default out/bench)")
    p.add_argument("--workers", type=inputs.count, default=2, help="local worker processes (default 2)")
    p.add_argument("--scheduler", default=None, help="a Dask distributed scheduler address (instead of local workers)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--seed", type=inputs.seed, default=0, help="base seed: run k uses seed + k")
    p.add_argument("--execute", metavar="EXECUTOR", default=None,
                   help="also execute every plan with this registered executor (sim: the simulated "
                        "cell; noise then matters)")
    p.add_argument("--reuse", action="store_true",
                   help="replay an operator's last refinement before searching (default off in sweeps: every "
                        "refinement is searched and its failures counted, as in the paper's experiment)")
    p.add_argument("--faults", metavar="K1,K2,...", default=None,
                   help="with --execute: every run once per fault kind, injected at a step drawn from "
                        "its seed (docs/execution.md)")
    p.add_argument("--fault-file", metavar="F1.yaml,F2.yaml", default=None,
                   help="with --execute: every run once per fault file (its faults injected together; "
                        "docs/execution.md)")
    p.add_argument("--learn", metavar="FILE", default=None,
                   help="rules learned from failed refinements, carried from run to run (one run after the "
                        "other, in seed order; FILE read, extended and written back as `setplan plan --learn`)")
    p.add_argument("--shared-workers", action="store_true",
                   help="let a worker process do several runs (faster start-up; by default a sweep with "
                        "black-box operators or --execute runs each in a process of its own, so that a row "
                        "is what `setplan plan` with its seed gives)")
    _product_args(p, declared)
    p.set_defaults(func=cmd_bench)

    from .scaffold import add_subcommand as add_new_plugin  # setplan new-plugin
    add_new_plugin(sub)
    for name, command in sorted((commands or {}).items()):
        p = sub.add_parser(name, help=command.help or f"(from a plugin: {name})")
        if command.arguments is not None:
            command.arguments(p)
        if command.composes:
            _product_args(p, declared)
        p.set_defaults(func=_plugin_command(command))
    return parser


def _plugin_command(command):
    """A plugin's command as the CLI calls it: with the command's kernel; a plugin's error
    reported with the command's name instead of a traceback."""
    def run(args) -> int:
        kernel = _kernel(args)
        try:
            return int(command.run(args, kernel) or 0)
        except (KeyboardInterrupt, BrokenPipeError, FileProblem):
            raise                     # main() answers these the same for every command
        except Exception as exc:  # noqa: BLE001 - a plugin's command failed: say which and why
            print(f"setplan {command.name}: error: {type(exc).__name__}: {exc}", file=sys.stderr)
            return 2
    return run


def _plugin_commands(argv: Sequence[str]) -> dict:
    """The subcommands the installed (not blocked) plugins register."""
    block = tuple(argv[i + 1][3:] for i, tok in enumerate(argv[:-1])
                  if tok == "-p" and argv[i + 1].startswith("no:"))
    try:
        return {name: item.value for name, item in _discover(block).registered("command").items()}
    except Exception:  # noqa: BLE001 - no plugin commands then; `setplan plugins` shows the error
        return {}


def _declared_for(argv: Sequence[str]) -> dict:
    """The parameters of the product (and cell) a command line names - or of the only ones
    installed - so that each becomes a flag of its own before the line is parsed."""
    command, product, cell, block = None, None, None, []
    it = iter(range(len(argv)))
    for i in it:
        tok = argv[i]
        nxt = argv[i + 1] if i + 1 < len(argv) else None
        for flag in ("--product", "--cell", "-p"):
            if tok == flag and nxt is not None:
                next(it, None)
                value = nxt
            elif tok.startswith(flag + "=") and flag != "-p":
                value = tok.split("=", 1)[1]
            else:
                continue
            if flag == "--product":
                product = value
            elif flag == "--cell":
                cell = value
            elif value.startswith("no:"):
                block.append(value[3:])
            break
        else:
            if command is None and not tok.startswith("-"):
                command = tok
    if command not in PARAM_COMMANDS and not getattr(_plugin_commands(argv).get(command), "composes", False):
        return {}
    try:
        kernel = _discover(tuple(block))
        product = default_product(kernel, product)
        try:
            cell = kernel.default_cell(cell, product)
        except (KeyError, ValueError):
            cell = None                # reported when the domain is composed
        from .kernel import RUN_PARAMS
        return {n: p for n, p in kernel.parameters(product, cell).items() if n not in RUN_PARAMS}
    except Exception as exc:  # noqa: BLE001 - no flags then; the command reports the problem itself
        _UNDECLARED.append(_message(exc))
        return {}


_UNDECLARED: list[str] = []     # why the product's parameters could not be offered as flags


def _parse(argv: Sequence[str]):
    """The command line, parsed with the product's declared parameters as flags. Where they
    could not be declared (an unknown or contested product, none installed or allowed), an
    argument only a product would take is reported with that reason, not as argparse's
    bare 'unrecognized arguments: --NAME VALUE'."""
    _UNDECLARED.clear()
    parser = build_parser(_declared_for(argv), _plugin_commands(argv))
    args, rest = parser.parse_known_args(argv)
    if rest and _UNDECLARED:
        for kernel in list(_KERNELS.values()):
            _report_plugin_errors(kernel, errors=False)     # e.g. an allow-list naming no plugin
        print(f"{_who(args)}: error: {_UNDECLARED[0]} (so {rest[0]} is not known: a product's parameters "
              f"are offered as flags only for an installed product)", file=sys.stderr)
        raise SystemExit(2)
    return parser.parse_args(argv) if rest else args     # argparse's own message for the rest


def _who(args) -> str:
    """`setplan COMMAND` for messages (just `setplan` before the line is parsed)."""
    return f"setplan {args.command}" if getattr(args, "command", None) else "setplan"


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    _KERNELS.clear()
    args = None
    try:                                            # plugin loading included: Ctrl-C is one line
        args = _parse(argv)
        code = int(args.func(args) or 0)
        sys.stdout.flush()                          # a closed pipe shows here, not at exit
        return code
    except FileProblem as exc:     # an input that cannot be read (2), an output not written (1)
        print(f"{_who(args)}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:      # Ctrl-C: no traceback; writes are atomic, so nothing is half-written
        import signal
        signal.signal(signal.SIGINT, signal.SIG_DFL)    # a second Ctrl-C while exiting just ends it
        print(f"{_who(args)}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:        # `setplan plugins --json | head -1`: the reader left, end quietly
        import os
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())       # no second error when Python flushes stdout
        return 141                                  # what a shell reports for SIGPIPE


if __name__ == "__main__":
    sys.exit(main())
