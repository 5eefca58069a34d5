"""Entry point of the vision supplier plugin."""
from __future__ import annotations

import setplan

from . import perception
from .skills_l1 import SENSOR, TARGET_BASES, camera_instance, l1_operators


@setplan.hookimpl
def setplan_supplier_register(register) -> None:
    register.base(SENSOR, "cameras")
    for base in TARGET_BASES.values():
        register.base(base)
    register.component("wrist-camera", camera_instance, description="RGB camera on an arm's hand")
    for op in l1_operators():
        register.operator(op)
    if perception.installed():          # the [perception] extra: the localizers, for executors
        register.service(perception.PERCEPTION, perception.perception)
    try:
        from setplan_geometry.twin import register_twins
    except ImportError:         # no geometry engine installed: the discrete levels only
        return
    register_twins(register, l1_operators())
