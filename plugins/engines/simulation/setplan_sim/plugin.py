"""Entry point of the simulation engine: the execution level L3 and the "sim" executor.

The executor runs any cell whose geometric model offers `simulation()`; the kernel takes the
level and the executor name from one plugin only, so no cell registers them itself.
"""
from __future__ import annotations

import setplan


def _executor(domain, **options):
    from .executor import SimExecutor
    return SimExecutor(domain, **options)


@setplan.hookimpl
def setplan_integrator_register(register) -> None:
    register.level("L3", 3, "execution in the simulated cell")


@setplan.hookimpl
def setplan_executor_register(register) -> None:
    register.executor("sim", _executor)
