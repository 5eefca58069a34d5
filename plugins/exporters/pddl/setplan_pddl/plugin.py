"""Entry point: the exporter "pddl" and the command `setplan export-pddl`.

It registers through the exporter role's hook, which offers exporters (and commands) only: no
level, cell or operator. Which cells it can export is what they register (`CellSchemas`)."""
from __future__ import annotations

import setplan

from . import command
from .export import export_pddl


@setplan.hookimpl
def setplan_exporter_register(register) -> None:
    register.exporter("pddl", export_pddl)
    register.command("export-pddl", command.run, command.arguments, composes=True,
                     help="export a discrete level as PDDL domain and problem")
