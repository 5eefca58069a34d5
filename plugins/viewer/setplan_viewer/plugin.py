"""Entry point: registers the page generator as the exporter "plan-view" and the command
`setplan view`, through the exporter role's hook: the viewer writes a plan in another form
(a static browser page), which is what an exporter does."""
from __future__ import annotations

import setplan


def _plan_view(plan: dict, out, kernel=None, open_browser: bool = False):
    from .page import write_view
    return write_view(plan, out, kernel=kernel, open_browser=open_browser)


@setplan.hookimpl
def setplan_exporter_register(register) -> None:
    from . import command
    register.exporter("plan-view", _plan_view)
    register.command("view", command.run, command.arguments,
                     help="write an offline browser page: plan tree, failures, figures, 3D replay")
