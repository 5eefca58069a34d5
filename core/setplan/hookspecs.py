"""The hook contract, one registration hook per user role (prefix = role).

Every registration hook receives a `register` object bound to the calling plugin and to the
hook's role: what a plugin registers is recorded with its plugin name and distribution,
de-duplicated and validated by the kernel, and a role may call only the `register.*`
methods `ROLE_KINDS` gives it (a supplier registers no level, an integrator no product);
any other call raises a `PluginError` naming the plugin, its role and the roles that may.
No name belongs to the plugin that loads first: a name another plugin registers
differently is settled by `setplan.conflicts` (a shared word keeps the declaration most
plugins agree on; anything else is contested and used from neither). Hooks must return
None; they communicate only through `register`. Every role may add commands
(`register.command`). Implementations may accept fewer arguments than the spec (pluggy), so
new parameters added in later versions break no plugin; new roles come as new hooks, and
every earlier hook keeps working.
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
    concepts (`register.concept`) and coarse operators (`register.operator`, which enter only
    this plugin's products' domains) it uses. May call: base, concept, operator, product.
    """


@hookspec
def setplan_supplier_register(register) -> None:
    """Role: component supplier (a manipulator, a tool, a sensor). Since 0.1.

    Register component models and their skills, in the supplier's own style: concept bases, named concepts,
    operators per level (`register.operator`), component factories
    (`register.component(name, factory)`, factory(**params) -> list of Instances),
    services that operators call (`register.service(name, factory)`, e.g. an IK solver) and
    the sensors of its components (`register.sensor`). May call: base, concept, operator,
    component, service, sensor.
    """


@hookspec
def setplan_integrator_register(register) -> None:
    """Role: integrator (the cell). Since 0.1.

    Register the planning levels the cell plans on (`register.level(name, order,
    description)`), cells (`register.cell(name, factory)`, factory(product_model, **params)
    -> `CellModel` with the cell's instances and the components it uses), the cell's own
    skills (`register.operator(op, cell=NAME)`) and its rules on other parties' operators
    (`register.rule`), services (collision world, motion planner, simulation), heuristics
    and exporters (`register.exporter`). May call: base, concept, operator, rule, level,
    cell, service, heuristic, exporter.
    """


@hookspec
def setplan_optimizer_register(register) -> None:
    """Role: optimizer. Since 0.1.

    Register domain transformations run before planning: `register.optimizer(name,
    transform, order=0)`, where `transform(domain) -> Domain` returns a new domain and
    leaves the given one untouched; heuristics for the domains it makes
    (`register.heuristic`) and exporters of them (`register.exporter`, e.g. a file format of
    the optimized domain). May call: optimizer, heuristic, exporter.
    """


@hookspec
def setplan_executor_register(register) -> None:
    """Role: executor (a simulation or real hardware). Since 0.1.

    Register executors: `register.executor(name, factory)`; `factory(domain, **options)`
    returns a `setplan.Executor` whose `execute(step, state, predicted) -> State` returns the
    observed state and raises `OperatorFailure` with the observed state when the step
    failed. May call: executor.
    """


@hookspec
def setplan_sensor_register(register) -> None:
    """Role: sensor supplier. Since 0.1.

    Register sensors: `register.sensor(name, factory)`; a sensor estimates instances (poses
    of objects) from measurements, for executors and localization operators; plus the bases,
    concepts and services its estimates use. May call: base, concept, service, sensor.
    """


@hookspec
def setplan_engine_register(register) -> None:
    """Role: engine (geometry, simulation: what refines the discrete levels). Since 0.2.

    Register the level an engine refines or executes on (`register.level(name, order,
    description, **limits)`), the bases and operators of that level, the services its
    operators call, the executors and sensors it runs (`register.executor`, e.g. a simulated
    cell) and heuristics and exporters that read its world (`register.exporter`, e.g. the
    scene a viewer shows). An engine names no product part and no cell: cells hand it their
    world. May call: base, concept, operator, level, service, executor, sensor, heuristic,
    exporter.
    """


@hookspec
def setplan_exporter_register(register) -> None:
    """Role: exporter (writes a domain or a plan in another form: PDDL, a browser page). Since 0.2.

    Register exporters: `register.exporter(name, function)`, found with
    `kernel.exporter(name)`, usually with the command that runs them (`register.command`).
    What an exporter needs from a cell, the cell registers (a service). May call: exporter.
    """


ROLE_HOOKS = {
    "designer": "setplan_designer_register",
    "supplier": "setplan_supplier_register",
    "integrator": "setplan_integrator_register",
    "optimizer": "setplan_optimizer_register",
    "executor": "setplan_executor_register",
    "sensor": "setplan_sensor_register",
    "engine": "setplan_engine_register",
    "exporter": "setplan_exporter_register",
}

# what each role's `register` may register (the methods of that name); `command` is every
# role's. Drawn from what each party brings: a product is the designer's alone, cells and
# rules the integrator's, levels the integrators' (the discrete ones their cells plan on) and
# the engines' (the levels they refine), components the suppliers'.
ROLE_KINDS: dict[str, frozenset[str]] = {
    "designer": frozenset({"base", "concept", "operator", "product"}),
    "supplier": frozenset({"base", "concept", "operator", "component", "service", "sensor"}),
    "integrator": frozenset({"base", "concept", "operator", "rule", "level", "cell", "service",
                             "heuristic", "exporter"}),
    "optimizer": frozenset({"optimizer", "heuristic", "exporter"}),
    "executor": frozenset({"executor"}),
    "sensor": frozenset({"base", "concept", "service", "sensor"}),
    "engine": frozenset({"base", "concept", "operator", "level", "service", "executor", "sensor",
                         "heuristic", "exporter"}),
    "exporter": frozenset({"exporter"}),
}
EVERY_ROLE = frozenset({"command"})


def roles_for(kind: str) -> list[str]:
    """The roles whose `register` may register `kind`, in ROLE_HOOKS order."""
    return [role for role in ROLE_HOOKS if kind in EVERY_ROLE or kind in ROLE_KINDS[role]]
