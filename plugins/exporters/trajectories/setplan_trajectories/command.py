"""`setplan export-trajectories PLAN.json --out DIR`: the exporter's own subcommand (it exists
only where setplan-trajectories is installed)."""
from __future__ import annotations

import argparse
import sys

from setplan import inputs
from setplan.files import FileProblem
from setplan.plan_file import PlanFileError, load_plan_json

from .defaults import DT, SPEED
from .limits import LimitsError


def _in_unit_interval(what: str):
    """An argparse type: a number in (0, 1], `what` naming it in the error."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not 0.0 < value <= 1.0:
            raise argparse.ArgumentTypeError(f"{text}: {what} in (0, 1]")
        return value
    return parse


_fraction = _in_unit_interval("a fraction")
_period = _in_unit_interval("a sample period")


def arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="a plan JSON written by `setplan plan --levels ...,L2 --json`")
    p.add_argument("--out", required=True, type=inputs.output_dir,
                   help="folder for manifest.json and each arm's ARM.json and ARM.yaml")
    p.add_argument("--dt", type=_period, default=DT, help=f"sample period [s] (default {DT})")
    p.add_argument("--speed", type=_fraction, default=SPEED,
                   help=f"fraction of the velocity and acceleration limits to use (default {SPEED})")


def run(args: argparse.Namespace, kernel) -> int:
    """Export the plan's geometric motions; print the files written."""
    try:
        plan = load_plan_json(args.file)
    except PlanFileError as exc:
        print(f"setplan export-trajectories: error: {exc}", file=sys.stderr)
        return 2
    from .export import export_trajectories  # numpy: only when a plan is exported

    services = {n: i.value for n, i in kernel.registered("service").items()}
    try:
        paths = export_trajectories(plan, args.out, services, dt=args.dt, speed=args.speed, source=args.file)
    except FileProblem as exc:
        print(f"setplan export-trajectories: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except (ValueError, LimitsError) as exc:
        print(f"setplan export-trajectories: error: {args.file}: {exc}", file=sys.stderr)
        return 2
    for p in paths:
        print(p)
    return 0
