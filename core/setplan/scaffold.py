"""`setplan new-plugin`: write a pip-installable plugin package for one role.

The package has a pyproject with the `setplan` entry point, a module with the role's
hookimpl and a test that discovers the installed plugin through that entry point, so a new
author starts from something that installs, is found and passes its own test. Templates are
strings here (string.Template, `$name` placeholders) so the kernel ships no data files.
"""
from __future__ import annotations

import argparse
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from string import Template

from .hookspecs import ROLE_HOOKS

ROLES = tuple(ROLE_HOOKS)            # every role the kernel has a hook for
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9]*(?:[-_][A-Za-z0-9]+)*$")


@dataclass(frozen=True)
class Names:
    """The spellings of one plugin name: distribution, entry point, module, base."""

    name: str          # distribution and entry-point name, e.g. "my-component"
    module: str        # "my_component"
    camel: str         # "MyGripper": the concept base the template registers

    @staticmethod
    def of(name: str) -> Names:
        if not _NAME.match(name):
            raise ValueError(f"plugin name {name!r}: use letters and digits, words joined by '-' or '_' "
                             f"(it becomes the distribution, entry-point and module name)")
        words = re.split(r"[-_]", name)
        return Names(name, "_".join(w.lower() for w in words), "".join(w[:1].upper() + w[1:] for w in words))


PYPROJECT = """\
[build-system]
requires = ["setuptools>=64"]
build-backend = "setuptools.build_meta"

[project]
name = "$name"
version = "0.1.0"
description = "A setplan $role plugin."
requires-python = ">=3.11"
dependencies = ["setplan"]

[project.optional-dependencies]
test = ["pytest"]

[project.entry-points.setplan]
$name = "$module"
"""

README = """\
# $name

A setplan $role plugin (written by `setplan new-plugin --role $role $name`).

    pip install -e '.[test]'  # registers the entry point `$name` in the group `setplan`
    setplan plugins           # lists it with what it registered
    python -m pytest tests    # its own test

Guide for this role: docs/roles/$role.md in the setplan repository; every `register.*`
call is described in docs/api.md.
"""

MODULES = {
    "designer": '''\
"""Designer plugin $name: a product, its parts, its goal and its product-centric L0 steps."""
from __future__ import annotations

import setplan
from setplan import (
    Composite,
    FiniteSet,
    InputRole,
    Instance,
    Operator,
    OutputRole,
    ProductModel,
)

PART = Composite("$camel", name="part")
FINISHED = Composite("$camel", {"state": FiniteSet("Symbol", ["finished"])}, name="finished part")


def _finish(binding, ctx):
    return {"part": binding["part"].with_roles(state="finished")}


FINISH = Operator("finish", "L0", (InputRole("part", PART),), (OutputRole("part", FINISHED),),
                  _finish, description="a part gets finished, whoever does it")


def product(parts: int = 1) -> ProductModel:
    """Raw parts to finish; the signature declares the product's parameters.

    Args:
        parts: how many parts to finish
    """
    items = tuple(Instance("$camel", f"part{k}", {"state": "raw"}) for k in range(1, parts + 1))
    goal = tuple(FINISHED.narrowed(ids={i.id}) for i in items)
    return ProductModel("$name", items, goal, operators=(FINISH,), params={"parts": parts})


@setplan.hookimpl
def setplan_designer_register(register):
    register.base("$camel", "the parts of $name")
    register.concept("finished-part", FINISHED)
    register.product("$name", product, description="$camel parts to finish",
                     params={"parts": {"min": 1}})
''',
    "supplier": '''\
"""Supplier plugin $name: a component, its concept base and its skills (in the supplier's own modeling style)."""
from __future__ import annotations

import setplan
from setplan import Composite, FiniteSet, InputRole, Instance, Operator, OutputRole

IDLE = Composite("$camel", {"mode": FiniteSet("Symbol", ["idle"])}, name="idle $name")
BUSY = Composite("$camel", {"mode": FiniteSet("Symbol", ["busy"])}, name="busy $name")


def _start(binding, ctx):
    return {"unit": binding["unit"].with_roles(mode="busy")}


START = Operator("$name-start", "L1", (InputRole("unit", IDLE),), (OutputRole("unit", BUSY),),
                 _start, cost=1.0, description="switch the component on")


def component(id: str = "${module}1") -> list[Instance]:
    """Component factory: the instances an integrator's cell places."""
    return [Instance("$camel", id, {"mode": "idle"})]


@setplan.hookimpl
def setplan_supplier_register(register):
    register.base("$camel", "components of $name")
    register.operator(START)
    register.component("$name", component, description="one idle $name")
''',
    "integrator": '''\
"""Integrator plugin $name: the planning levels, a cell and a house rule."""
from __future__ import annotations

import setplan
from setplan import CellModel, Instance


def cell(product, components, levels=()) -> CellModel:
    """Cell factory: the cell's own instances (and, by the same id, where product parts stand)."""
    return CellModel("$name", (Instance("$camel", "station1", {"open": True}),))


def _station_open(binding, state):
    return all(station["open"] for station in state.of_base("$camel"))


@setplan.hookimpl
def setplan_integrator_register(register):
    register.level("L0", 0, "product-centric")
    register.level("L1", 1, "component-centric", max_expansions=100_000)
    register.base("$camel", "stations of $name")
    register.cell("$name", cell, description="one open station")
    register.rule("finish", precondition=_station_open, description="only while the station is open")
''',
    "optimizer": '''\
"""Optimizer plugin $name: a domain transformation run before planning."""
from __future__ import annotations

import dataclasses

import setplan


def transform(domain):
    """Return a new domain (never change the given one): here, operators sorted by cost."""
    operators = sorted(domain.operators, key=lambda op: op.cost)
    notes = dict(domain.notes, **{"$name": {"operators": len(operators)}})
    return dataclasses.replace(domain, operators=operators, notes=notes)


@setplan.hookimpl
def setplan_optimizer_register(register):
    register.optimizer("$name", transform, order=10)
''',
    "executor": '''\
"""Executor plugin $name: runs bottom-level steps and reports what it observed."""
from __future__ import annotations

import setplan


class Executor(setplan.Executor):
    """Executes a step by its model (a dry run); a real one drives hardware or a simulation,
    returns the observed state and raises setplan.OperatorFailure(reason, observed=state)."""

    def __init__(self, domain, **options):
        self.domain, self.options, self.steps = domain, options, 0

    def execute(self, step, state, predicted):
        after, _ = step.operator.apply(step, state, getattr(self.domain, "services", {}))
        self.steps += 1
        return after

    def finish(self) -> dict:
        return {"steps": self.steps}


@setplan.hookimpl
def setplan_executor_register(register):
    register.executor("$name", Executor)
''',
    "sensor": '''\
"""Sensor plugin $name: estimates where objects are, for executors and localization operators."""
from __future__ import annotations

import random

import setplan
from setplan import Instance


class Sensor:
    """Reads a position with seeded noise; a real one measures (a camera, a laser) and
    estimates the instances it sees."""

    def __init__(self, noise: float = 0.01, seed: int = 0):
        self.noise, self.rng = noise, random.Random(seed)

    def estimate(self, instance: Instance) -> Instance:
        x, y, z = instance["position"]
        return instance.with_roles(position=tuple(v + self.rng.gauss(0.0, self.noise) for v in (x, y, z)))


@setplan.hookimpl
def setplan_sensor_register(register):
    register.base("$camel", "what $name measures")
    register.sensor("$name", Sensor)
''',
    "engine": '''\
"""Engine plugin $name: the level it refines the discrete plan on, the service its operators
call and an executor that runs that level (an engine names no product part and no cell)."""
from __future__ import annotations

import setplan

LEVEL = "L2"


class Solver:
    """What the level's operators call (a motion planner, a simulator); here it counts."""

    def __init__(self):
        self.calls = 0

    def solve(self, request):
        self.calls += 1
        return {"request": request, "call": self.calls}


class Executor(setplan.Executor):
    """Runs a step of the engine's level by its model; a real one drives the simulation."""

    def __init__(self, domain, **options):
        self.domain, self.steps = domain, 0

    def execute(self, step, state, predicted):
        after, _ = step.operator.apply(step, state, getattr(self.domain, "services", {}))
        self.steps += 1
        return after

    def finish(self) -> dict:
        return {"steps": self.steps}


@setplan.hookimpl
def setplan_engine_register(register):
    register.level(LEVEL, 2, "$name: one short search per refined step", max_expansions=40, max_depth=6)
    register.base("${camel}World", "the world state $name refines on")
    register.service("$name-solver", Solver)
    register.executor("$name", Executor)
''',
    "exporter": '''\
"""Exporter plugin $name: writes a plan file's steps as text, with the command that does it."""
from __future__ import annotations

import json
from pathlib import Path

import setplan


def export(plan: dict, out) -> Path:
    """One `operator(role=id, ...)` line per bottom-level step of a plan file."""
    lines = [f"{s['operator']}({', '.join(f'{r}={i}' for r, i in s['bindings'].items())})"
             for s in plan["plan"]]
    Path(out).write_text("\\n".join(lines) + "\\n")
    return Path(out)


def arguments(parser):
    parser.add_argument("file", help="a plan file (setplan plan --json FILE)")
    parser.add_argument("--out", default="steps.txt", help="the text file to write")


def run(args, kernel) -> int:
    kernel.exporter("$name")(json.loads(Path(args.file).read_text()), args.out)
    print(f"wrote {args.out}")
    return 0


@setplan.hookimpl
def setplan_exporter_register(register):
    register.exporter("$name", export)
    register.command("export-$name", run, arguments, help="write a plan file's steps, one per line")
''',
}

TESTS = {
    "designer": '''\
"""Installed, discovered by its entry point, and its product planned on L0."""
import setplan
from setplan import Kernel
from setplan.planning import plan, validate_plan


class Levels:
    """Stands in for an integrator: this test plans the product-centric level only."""

    @setplan.hookimpl
    def setplan_integrator_register(register):
        register.level("L0", 0, "product-centric")


def test_discovered_and_planned():
    kernel = Kernel.discover(allow=["$name"], extra=[("levels", Levels)])
    assert kernel.errors == [] and kernel.products() == ["$name"]
    domain = kernel.compose("$name", optimize=False, parts=2)
    result = plan(domain)
    assert result.success and result.plan_length == 2
    assert validate_plan(domain, result.plan).valid
''',
    "supplier": '''\
"""Installed, discovered by its entry point, and its skill applied to its component."""
from setplan import Kernel, State


def test_discovered_and_skill_applies():
    kernel = Kernel.discover(allow=["$name"], extra=[])
    assert kernel.errors == []
    info = kernel.plugins()[0]
    assert info.roles == ["supplier"] and info.registered["operator"] == ["$name-start@L1"]
    state = State(kernel.registered("component")["$name"].value())
    operator = kernel.registered("operator")["$name-start"].value
    (step,) = operator.ground(state)
    after, _ = operator.apply(step, state)
    assert after["${module}1"]["mode"] == "busy"
''',
    "integrator": '''\
"""Installed, discovered by its entry point; levels, cell and rule registered."""
from setplan import Kernel, ProductModel


def test_discovered_with_levels_cell_and_rule():
    kernel = Kernel.discover(allow=["$name"], extra=[])
    assert kernel.errors == [] and kernel.levels() == ["L0", "L1"] and kernel.cells() == ["$name"]
    assert kernel.plugins()[0].registered["rule"] == ["finish:only while the station is open"]
    cell = kernel.registered("cell")["$name"].value(ProductModel("none", (), ()), components={})
    assert [i.id for i in cell.instances] == ["station1"]
''',
    "optimizer": '''\
"""Installed, discovered by its entry point; the transform returns a new domain."""
from setplan import Domain, Kernel, State


def test_discovered_and_transform_leaves_the_input_alone():
    kernel = Kernel.discover(allow=["$name"], extra=[])
    assert kernel.errors == []
    item = kernel.registered("optimizer")["$name"]
    domain = Domain("d", {}, ["L0"], [], State([]), [])
    new = item.value(domain)
    assert new is not domain and "$name" in new.notes and "$name" not in domain.notes
''',
    "executor": '''\
"""Installed, discovered by its entry point; executes a step and reports."""
from setplan import Composite, InputRole, Instance, Kernel, Operator, OutputRole, State

THING = Composite("Thing")
TOUCH = Operator("touch", "L1", (InputRole("x", THING),), (OutputRole("x", THING),),
                 lambda binding, ctx: {"x": binding["x"].with_roles(touched=True)})


def test_discovered_and_executes():
    kernel = Kernel.discover(allow=["$name"], extra=[])
    assert kernel.errors == [] and list(kernel.registered("executor")) == ["$name"]
    executor = kernel.executor("$name", domain=None)
    state = State([Instance("Thing", "t1")])
    (step,) = TOUCH.ground(state)
    observed = executor.execute(step, state, None)
    assert observed["t1"]["touched"] is True and executor.finish() == {"steps": 1}
''',
    "sensor": '''\
"""Installed, discovered by its entry point; its estimate lies near the truth."""
from setplan import Instance, Kernel


def test_discovered_and_estimates():
    kernel = Kernel.discover(allow=["$name"], extra=[])
    assert kernel.errors == [] and kernel.plugins()[0].roles == ["sensor"]
    sensor = kernel.registered("sensor")["$name"].value(noise=0.01, seed=1)
    seen = sensor.estimate(Instance("$camel", "part1", {"position": (0.5, 0.0, 0.1)}))
    assert seen.id == "part1" and abs(seen["position"][0] - 0.5) < 0.1
''',
    "engine": '''\
"""Installed, discovered by its entry point; its level, service and executor registered."""
from setplan import Composite, InputRole, Instance, Kernel, Operator, OutputRole, State

THING = Composite("Thing")
MOVE = Operator("move", "L2", (InputRole("x", THING),), (OutputRole("x", THING),),
                lambda binding, ctx: {"x": binding["x"].with_roles(moved=True)})


def test_discovered_with_level_service_and_executor():
    kernel = Kernel.discover(allow=["$name"], extra=[])
    assert kernel.errors == [] and kernel.plugins()[0].roles == ["engine"]
    assert kernel.levels() == ["L2"] and kernel.registered("level")["L2"].extra["limits"]["max_expansions"] == 40
    solver = kernel.registered("service")["$name-solver"].value()
    assert solver.solve("reach")["call"] == 1
    executor = kernel.executor("$name", domain=None)
    state = State([Instance("Thing", "t1")])
    (step,) = MOVE.ground(state)
    assert executor.execute(step, state, None)["t1"]["moved"] is True and executor.finish() == {"steps": 1}
''',
    "exporter": '''\
"""Installed, discovered by its entry point; its command writes a plan file's steps."""
import argparse
import json

from setplan import Kernel

PLAN = {"plan": [{"operator": "fetch", "level": "L1", "bindings": {"agent": "a1", "item": "i1"}, "params": {}}]}


def test_discovered_and_its_command_exports(tmp_path):
    kernel = Kernel.discover(allow=["$name"], extra=[])
    assert kernel.errors == [] and kernel.plugins()[0].roles == ["exporter"]
    command = kernel.registered("command")["export-$name"].value
    parser = argparse.ArgumentParser()
    command.arguments(parser)
    (tmp_path / "plan.json").write_text(json.dumps(PLAN))
    args = parser.parse_args([str(tmp_path / "plan.json"), "--out", str(tmp_path / "steps.txt")])
    assert command.run(args, kernel) == 0
    assert (tmp_path / "steps.txt").read_text() == "fetch(agent=a1, item=i1)\\n"
''',
}


def write_plugin(role: str, name: str, out: Path | str = ".") -> Path:
    """Write the package for `role` into `out/name`; return its folder.

    Refuses to overwrite an existing folder, so a second run never clobbers work."""
    if role not in ROLES:
        raise ValueError(f"unknown role {role!r}; roles: {', '.join(ROLES)}")
    names = Names.of(name)
    root = Path(out) / names.name
    if root.exists():
        raise FileExistsError(f"{root} already exists; choose another name or --out")
    values = {"name": names.name, "module": names.module, "camel": names.camel, "role": role}
    files = {
        "pyproject.toml": PYPROJECT,
        "README.md": README,
        f"{names.module}/__init__.py": MODULES[role],
        f"tests/test_{names.module}.py": TESTS[role],
    }
    for relative, template in files.items():
        path = root / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(Template(template).substitute(values))
    return root


def cmd_new_plugin(args: argparse.Namespace) -> int:
    try:
        if getattr(args, "arm", None):
            if args.role != "supplier":
                raise ValueError("--arm writes an arm supplier: use it with --role supplier")
            from .scaffold_arm import write_arm_plugin
            root = write_arm_plugin(Names.of(args.name), args.arm, args.out, args.srdf, args.package_dir)
        else:
            root = write_plugin(args.role, args.name, args.out)
    except (ValueError, FileExistsError, OSError) as exc:
        print(f"setplan new-plugin: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {root}/ ({args.role} plugin {args.name!r})")
    print(f"next: pip install -e '{root}[test]' && setplan plugins && python -m pytest {root}/tests")
    return 0


def add_subcommand(sub) -> None:
    """Add `new-plugin` to the `setplan` command's subparsers."""
    p = sub.add_parser("new-plugin", help="write a pip-installable plugin package for one role")
    p.add_argument("--role", required=True, choices=ROLES)
    p.add_argument("name", help="distribution, entry-point and module name (my-component -> my_component)")
    p.add_argument("--out", default=".", metavar="DIR", help="folder to write the package into")
    p.add_argument("--arm", metavar="URDF", help="(supplier) an arm supplier declared from this URDF")
    p.add_argument("--srdf", metavar="SRDF", help="(with --arm) its self-collision pairs to ignore "
                   "(default: each link with its parent)")
    p.add_argument("--package-dir", metavar="DIR", help="(with --arm) the folder package:// URIs resolve "
                   "against (default: the URDF's folder)")
    p.set_defaults(func=cmd_new_plugin)
