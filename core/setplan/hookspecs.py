"""The hook contract, one registration hook per user role (prefix = role).

Every registration hook receives a `register` object bound to the calling plugin: what a
plugin registers is recorded with its plugin name and distribution, de-duplicated and
validated by the kernel. No name belongs to the plugin that loads first: a name another
plugin registers differently is settled by `setplan.conflicts` (a shared word keeps the
declaration most plugins agree on; anything else is contested and used from neither). Hooks must return None; they communicate only through `register`.
Implementations may accept fewer arguments than the spec (pluggy), so new parameters added
in later versions break no plugin.
"""
from __future__ import annotations

import pluggy

hookspec = pluggy.HookspecMarker("setplan")
hookimpl = pluggy.HookimplMarker("setplan")


@hookspec
def setplan_designer_register(register) -> None:
    """Role: product designer. Since 0.1.

    Register products: `register.product(name, factory)` where `factory(**params)` returns a
    `ProductModel` (instances of the product's parts, the assembly goal as concepts, and
    optionally product-centric operators); plus any concept bases (`register.base`), named
    concepts (`register.concept`) and coarse operators (`register.operator`) it uses.
    """


@hookspec
def setplan_supplier_register(register) -> None:
    """Role: component supplier (a manipulator, a tool, a sensor). Since 0.1.

    Register component models and their skills, in the supplier's own style: concept bases, named concepts,
    operators per level (`register.operator`), component factories
    (`register.component(name, factory)`, factory(**params) -> list of Instances) and
    services that operators call (`register.service(name, factory)`, e.g. an IK solver).
    """


@hookspec
def setplan_integrator_register(register) -> None:
    """Role: integrator (the cell). Since 0.1.

    Register the planning levels (`register.level(name, order, description)`), cells
    (`register.cell(name, factory)`, factory(product_model, **params) -> `CellModel` with the
    cell's instances and the components it uses), the cell's rules as operators, services
    (collision world, motion planner, simulation) and exporters (`register.exporter`).
    """


@hookspec
def setplan_optimizer_register(register) -> None:
    """Role: optimizer. Since 0.1.

    Register domain transformations run before planning: `register.optimizer(name,
    transform, order=0)`, where `transform(domain) -> Domain` returns a new domain and
    leaves the given one untouched.
    """


@hookspec
def setplan_executor_register(register) -> None:
    """Role: executor (a simulation or real hardware). Since 0.1.

    Register executors: `register.executor(name, factory)`; `factory(domain, **options)`
    returns an object with `execute(step, state) -> State` (the observed state) that raises
    `OperatorFailure` with the observed state when the step failed.
    """


@hookspec
def setplan_sensor_register(register) -> None:
    """Role: sensor supplier. Since 0.1.

    Register sensors: `register.sensor(name, factory)`; a sensor estimates instances (poses
    of objects) from measurements, for executors and localization operators.
    """


ROLE_HOOKS = {
    "designer": "setplan_designer_register",
    "supplier": "setplan_supplier_register",
    "integrator": "setplan_integrator_register",
    "optimizer": "setplan_optimizer_register",
    "executor": "setplan_executor_register",
    "sensor": "setplan_sensor_register",
}
