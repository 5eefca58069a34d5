"""Entry point: the exporter "trajectories" and the command `setplan export-trajectories`,
through the exporter role's hook (it writes a plan in another form: what a controller runs)."""
from __future__ import annotations

import setplan


def _export(plan: dict, out, services=None, **options):
    from .export import export_trajectories
    return export_trajectories(plan, out, services, **options)


@setplan.hookimpl
def setplan_exporter_register(register) -> None:
    from . import command
    register.exporter("trajectories", _export)
    register.command("export-trajectories", command.run, command.arguments,
                     help="write a plan's L2 motions as timed joint trajectories (JSON, ROS 2 YAML)")
