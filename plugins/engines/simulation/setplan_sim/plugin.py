"""Entry point of the simulation engine: the execution level L3 and the "sim" executor.

The executor runs any cell whose geometric model offers `simulation()`; the kernel takes the
level and the executor name from one plugin only, so no cell registers them itself. Both are
an engine's to register, through the engine role's hook.
"""
from __future__ import annotations

import setplan


def _executor(domain, **options):
    from .executor import SimExecutor
    return SimExecutor(domain, **options)


def _check(fault: str | None = None, record: str | None = None, fault_file: str | None = None,
           **_options) -> None:
    """What SimExecutor refuses, told before any work: an unknown fault kind, a fault file
    that does not parse, a recording that is neither .gif nor .mp4 (setplan bench and callers
    ask before their first run)."""
    from pathlib import Path

    from .fault_file import load_fault_file
    from .fault_kinds import check_kind
    if fault:
        check_kind(fault)
    if fault_file:
        load_fault_file(fault_file)
    if record and Path(record).suffix.lower() not in (".gif", ".mp4"):
        raise ValueError(f"sim executor: cannot record to {record}: a recording is a .gif or .mp4 file")


def _replay(args, kernel) -> int:
    from .replay import command
    return command(args, kernel)


def _replay_arguments(p) -> None:
    """`setplan replay`'s options (declared here: the command line is built without loading the simulator)."""
    p.add_argument("folder", help="a folder written by `setplan export-trajectories PLAN.json --out DIR`")
    p.add_argument("--json", metavar="REPORT", help="write the replay report (goal_in_sim, misses, figures) here")


@setplan.hookimpl
def setplan_engine_register(register) -> None:
    register.level("L3", 3, "execution in the simulated cell")
    register.executor("sim", _executor, check=_check)
    register.command("replay", _replay, _replay_arguments,
                     help="play exported trajectories open loop in the simulated cell and judge the goal there")
