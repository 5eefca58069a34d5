"""Discovery through entry points, allow/block lists, and one test per broken-plugin kind."""
from __future__ import annotations

from pathlib import Path

import pytest

import setplan
from setplan import Composite, InputRole, Kernel, Operator, OutputRole

EXAMPLE = Path(__file__).parent / "example_plugin"


@pytest.fixture
def installed(tmp_path, monkeypatch):
    """The example distribution made discoverable without network: a .dist-info with
    entry_points.txt in a temporary directory on sys.path (importlib.metadata finds it)."""
    info = tmp_path / "setplan_example_plugin-0.3.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: setplan-example-plugin\nVersion: 0.3.0\n")
    (info / "entry_points.txt").write_text("[setplan]\nexample = setplan_example_plugin\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.syspath_prepend(str(EXAMPLE))
    monkeypatch.delenv("SETPLAN_PLUGINS", raising=False)
    return tmp_path


def test_discover_finds_the_example_through_its_entry_point(installed):
    kernel = Kernel.discover(allow=["example"])
    assert [p.name for p in kernel.plugins()] == ["example"]
    info = kernel.plugins()[0]
    assert (info.distribution, info.version) == ("setplan-example-plugin", "0.3.0")
    assert sorted(info.roles) == ["integrator", "supplier"] and not info.error
    assert info.registered == {"base": ["Lamp"], "concept": ["lit-lamp"], "operator": ["switch-on@L1"],
                               "level": ["L1"]}
    op = kernel.registered("operator")["switch-on"].value
    assert "setplan-example-plugin" in op.origin and kernel.levels() == ["L1"]
    assert [p.name for p in kernel.plugins(role="supplier")] == ["example"]
    assert kernel.plugins(role="designer") == []
    assert info.to_json()["error"] is None


def test_env_allow_list_and_block(installed, monkeypatch):
    monkeypatch.setenv("SETPLAN_PLUGINS", "")
    assert Kernel.discover().plugins() == []                    # empty value: none
    monkeypatch.setenv("SETPLAN_PLUGINS", "example")
    assert [p.name for p in Kernel.discover().plugins()] == ["example"]
    assert Kernel.discover(block=["example"]).plugins() == []
    monkeypatch.delenv("SETPLAN_PLUGINS")
    names = [p.name for p in Kernel.discover(block=["example"]).plugins()]
    assert "example" not in names
    assert "example" in [p.name for p in Kernel.discover().plugins()]


def test_block_applies_to_direct_plugins():
    assert Kernel.discover(allow=[], extra=[("good", Good)], block=["good"]).plugins() == []


# ------------------------------------------------------------------ broken plugins
THING = Composite("Thing")


def _op(name, concept=THING):
    return Operator(name, "L0", (InputRole("x", concept),), (OutputRole("x", concept),),
                    lambda b, ctx: {"x": b["x"]})


class Good:
    @setplan.hookimpl
    def setplan_supplier_register(register):
        register.base("Thing")
        register.operator(_op("good-op"))

    @setplan.hookimpl
    def setplan_integrator_register(register):
        register.level("L0", 0)


class Raises:
    @setplan.hookimpl
    def setplan_supplier_register(register):
        register.concept("half", THING)
        raise RuntimeError("boom")


class WrongReturn:
    @setplan.hookimpl
    def setplan_supplier_register(register):
        register.concept("half", THING)
        return ["not", "none"]


class UnknownBaseConcept:
    @setplan.hookimpl
    def setplan_designer_register(register):
        register.base("Widget")
        register.concept("ghost", Composite("Ghost"))


class UnknownBaseOperator:
    @setplan.hookimpl
    def setplan_supplier_register(register):
        register.base("Gadget")
        register.operator(_op("haunt", Composite("Gadget", {"owner": Composite("Phantom")})))


@pytest.mark.parametrize("plugin, words", [
    (Raises, ["hook setplan_supplier_register raised RuntimeError: boom"]),
    (WrongReturn, ["returned a list", "must return None"]),
    (UnknownBaseConcept, ["concept 'ghost'", "unknown concept bases ['Ghost']"]),
    (UnknownBaseOperator, ["operator 'haunt'", "role 'x'", "unknown concept bases ['Phantom']"]),
], ids=["raises", "wrong-return", "concept-unknown-base", "operator-unknown-base"])
def test_broken_plugin_is_named_isolated_and_rolled_back(plugin, words):
    kernel = Kernel.discover(allow=[], extra=[("good", Good), ("bad", plugin)])
    assert len(kernel.errors) == 1
    message = str(kernel.errors[0])
    assert "plugin 'bad'" in message and "distribution <direct>" in message
    for w in words:
        assert w in message, message
    infos = {p.name: p for p in kernel.plugins()}
    assert infos["bad"].error == message and infos["bad"].registered == {}
    assert not infos["good"].error
    assert infos["good"].registered == {"base": ["Thing"], "operator": ["good-op@L0"], "level": ["L0"]}
    # nothing half-registered stays
    assert all(i.origin.plugin == "good" for i in kernel.items)
    assert "half" not in kernel.registered("concept")
    assert set(kernel.registered("base")) == {"Thing"}


def test_broken_entry_point_names_its_distribution(installed):
    info = next(installed.glob("*.dist-info"))
    (info / "entry_points.txt").write_text("[setplan]\nexample = setplan_example_plugin\n"
                                           "missing = setplan_no_such_module\n")
    kernel = Kernel.discover(allow=["example", "missing"])
    assert [p.name for p in kernel.plugins() if not p.error] == ["example"]
    assert len(kernel.errors) == 1
    err = str(kernel.errors[0])
    assert "plugin 'missing'" in err and "setplan-example-plugin 0.3.0" in err and "cannot be imported" in err


def test_plugin_depending_on_a_rejected_plugins_base_is_rejected_too():
    class UsesWidget:
        @setplan.hookimpl
        def setplan_supplier_register(register):
            register.concept("w", Composite("Widget"))
    kernel = Kernel.discover(allow=[], extra=[("a-bad", UnknownBaseConcept), ("b-user", UsesWidget)])
    assert {e.origin.plugin for e in kernel.errors} == {"a-bad", "b-user"}
    assert kernel.items == []


def test_duplicates_are_contested_but_identical_bases_deduplicated():
    """An operator both register is used from neither (tests/plugins/test_conflicts.py); the
    base they both declare alike is one item, and neither plugin is rejected."""
    class Twin:
        @setplan.hookimpl
        def setplan_supplier_register(register):
            register.base("Thing")
            register.operator(_op("good-op"))
    kernel = Kernel.discover(allow=[], extra=[("good", Good), ("twin", Twin)])
    assert len(kernel.errors) == 1 and not any(p.error for p in kernel.plugins())
    assert "operator 'good-op@L0' is registered by plugin 'good'" in str(kernel.errors[0])
    assert "and by plugin 'twin'" in str(kernel.errors[0])
    assert "base 'Thing'" not in str(kernel.errors[0]) and "Thing" in kernel.registered("base")
