"""Role-specific registrars: each role's `register` offers what that role brings.

A supplier registers no level or cell, an integrator no product; a call outside the role is
a PluginError naming the plugin, its role and the roles (hooks) that may, and rejects that
plugin only. Engines and exporters have hooks of their own; every earlier hook still works."""
from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

import setplan
from setplan import hookspecs
from setplan.kernel import ENTRY_POINT_GROUP, Kernel, entry_points
from setplan.registry import Origin, PluginError, Registrar

ROOT = Path(__file__).resolve().parents[2]
ORIGIN = Origin("x", "dist-x", "1")

# one call per kind, with valid arguments: what each role's registrar is tried with
CALLS = {
    "base": lambda r: r.base("Thing"),
    "concept": lambda r: r.concept("thing", setplan.Composite("Thing")),
    "operator": lambda r: r.operator(setplan.Operator("touch", "L0", (), (), lambda b, ctx: {})),
    "rule": lambda r: r.rule("touch", precondition=lambda b, s: True),
    "level": lambda r: r.level("L0", 0),
    "product": lambda r: r.product("widget", lambda: None),
    "component": lambda r: r.component("arm", list),
    "cell": lambda r: r.cell("my-cell", lambda product: None),
    "service": lambda r: r.service("ik", dict),
    "optimizer": lambda r: r.optimizer("noop", lambda d: d),
    "executor": lambda r: r.executor("dry", dict),
    "sensor": lambda r: r.sensor("cam", dict),
    "exporter": lambda r: r.exporter("fmt", print),
    "heuristic": lambda r: r.heuristic("h", lambda goal, holds: (lambda s: 0.0)),
    "command": lambda r: r.command("my-command", lambda args, kernel: 0),
}


def test_every_register_method_is_in_the_table():
    methods = {n for n in vars(Registrar) if not n.startswith("_") and callable(getattr(Registrar, n))}
    assert methods == set(CALLS)
    assert set(hookspecs.ROLE_KINDS) == set(hookspecs.ROLE_HOOKS)
    assert all(kinds <= methods for kinds in hookspecs.ROLE_KINDS.values())
    assert all(hookspecs.roles_for(kind) for kind in methods), "every kind has a role that may"


@pytest.mark.parametrize("role", list(hookspecs.ROLE_HOOKS))
@pytest.mark.parametrize("kind", list(CALLS))
def test_a_role_may_call_exactly_its_methods(role, kind):
    register = Registrar(ORIGIN, role)
    if kind == "command" or kind in hookspecs.ROLE_KINDS[role]:
        CALLS[kind](register)
        assert [i.kind for i in register.items] == [kind]
        return
    with pytest.raises(PluginError) as caught:
        CALLS[kind](register)
    message = str(caught.value)
    may = hookspecs.roles_for(kind)
    assert message.startswith("plugin 'x' (distribution dist-x 1): ")
    assert re.search(rf"an? {role} cannot register an? {kind}\b", message)
    assert all(f"{r}s" in message.split("come from", 1)[1] for r in may)
    assert all(hookspecs.ROLE_HOOKS[r] in message for r in may) and register.items == []


def test_the_issue_table():
    """What the issue names: a supplier registers no level or cell, an integrator no
    product, a designer its products and their operators and bases; the engines' levels."""
    kinds = hookspecs.ROLE_KINDS
    assert {"level", "cell"}.isdisjoint(kinds["supplier"]) and "product" not in kinds["integrator"]
    assert {"product", "operator", "base"} <= kinds["designer"]
    assert {"level", "executor"} <= kinds["engine"] and kinds["exporter"] == {"exporter"}
    assert hookspecs.roles_for("level") == ["integrator", "engine"]
    assert hookspecs.roles_for("product") == ["designer"] and hookspecs.roles_for("cell") == ["integrator"]


def test_a_registrar_of_no_role_takes_everything():
    register = Registrar(ORIGIN)                  # a tool's or a test's, bound to no hook
    for call in CALLS.values():
        call(register)
    assert len(register.items) == len(CALLS)
    with pytest.raises(ValueError, match="unknown role 'painter'"):
        Registrar(ORIGIN, "painter")


class LevelSupplier:
    @setplan.hookimpl
    def setplan_supplier_register(register):
        register.base("Thing")
        register.level("L2", 2, "mine")


class Cell:
    @setplan.hookimpl
    def setplan_integrator_register(register):
        register.level("L0", 0)
        register.base("Thing")


def test_a_supplier_registering_a_level_is_rejected_alone():
    kernel = Kernel.discover(allow=[], extra=[("cell", Cell), ("level-supplier", LevelSupplier)])
    infos = {p.name: p for p in kernel.plugins()}
    assert not infos["cell"].error and kernel.levels() == ["L0"]
    assert infos["level-supplier"].error == (
        "plugin 'level-supplier' (distribution <direct> 0): a supplier cannot register a level ('L2'); "
        "levels come from integrators and engines (setplan_integrator_register, setplan_engine_register)")
    assert [str(e) for e in kernel.errors] == [infos["level-supplier"].error]


class Engine:
    @setplan.hookimpl
    def setplan_engine_register(register):
        register.level("L2", 2, "geometry", max_expansions=40)
        register.base("Geometry")
        register.executor("toy", dict)
        register.exporter("scene", dict)


class Exporter:
    @setplan.hookimpl
    def setplan_exporter_register(register):
        register.exporter("fmt", print)
        register.command("fmt", lambda args, kernel: 0)


class OldStyle:
    """Registrations as plugins of 0.1 made them, each through its role's hook then."""

    @setplan.hookimpl
    def setplan_integrator_register(register):
        register.level("L1", 1)
        register.exporter("old-fmt", print)

    @setplan.hookimpl
    def setplan_executor_register(register):
        register.executor("old", dict)


def test_engine_and_exporter_hooks_and_the_earlier_ones():
    kernel = Kernel.discover(allow=[], extra=[("engine", Engine), ("exporter", Exporter), ("old", OldStyle)])
    assert kernel.errors == []
    roles = {p.name: p.roles for p in kernel.plugins()}
    assert roles == {"engine": ["engine"], "exporter": ["exporter"], "old": ["integrator", "executor"]}
    assert kernel.levels() == ["L1", "L2"] and sorted(kernel.registered("executor")) == ["old", "toy"]
    assert sorted(kernel.registered("exporter")) == ["fmt", "old-fmt", "scene"]
    assert [p.name for p in kernel.plugins(role="engine")] == ["engine"]


IN_REPO = {"geometry": ["engine"], "sim": ["engine"], "viewer": ["exporter"], "pddl": ["exporter"],
           "trajectories": ["exporter"], "box-assembly": ["designer"], "panda-arm": ["supplier"],
           "ur5-arm": ["supplier"], "screwdriver": ["supplier"],
           "vision": ["supplier"], "dualarm-cell": ["integrator"], "fixture-cell": ["integrator"],
           "harmonizer": ["optimizer"]}


def test_the_in_repo_plugins_register_through_their_real_role(monkeypatch):
    monkeypatch.delenv("SETPLAN_PLUGINS", raising=False)
    installed = {ep.name for ep in entry_points(ENTRY_POINT_GROUP)} & set(IN_REPO)
    if not installed:
        pytest.skip("no in-repo plugin installed")
    kernel = Kernel.discover(allow=sorted(installed))
    infos = {p.name: p for p in kernel.plugins()}
    assert {n: i.error for n, i in infos.items() if i.error} == {}
    assert {n: infos[n].roles for n in installed} == {n: IN_REPO[n] for n in installed}
    if "geometry" in installed:
        assert infos["geometry"].registered["level"] == ["L2"]
    if "sim" in installed:
        assert infos["sim"].registered == {"level": ["L3"], "executor": ["sim"], "command": ["replay"]}


@pytest.mark.skipif(importlib.util.find_spec("setplan_geometry") is None, reason="no geometry engine")
def test_the_geometry_engine_through_another_role_is_refused():
    from setplan_geometry import plugin
    with pytest.raises(PluginError, match="a supplier cannot register a level \\('L2'\\)"):
        plugin.setplan_engine_register(Registrar(ORIGIN, "supplier"))


def test_docs_api_names_the_roles_of_every_register_call():
    """docs/api.md's `register.*` table: its last column is hookspecs.ROLE_KINDS."""
    text = (ROOT / "docs" / "api.md").read_text()
    for kind in CALLS:
        row = next(line for line in text.splitlines() if line.startswith(f"| `{kind}("))
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", row)[1:-1]]
        want = "every role" if kind == "command" else ", ".join(hookspecs.roles_for(kind))
        assert cells[-1] == want, f"docs/api.md: register.{kind} roles {cells[-1]!r}, the kernel's {want!r}"
    for role, hook in hookspecs.ROLE_HOOKS.items():
        assert f"| `{hook}(register)` | {role} |" in text
        assert (ROOT / "docs" / "roles" / f"{role}.md").exists()
