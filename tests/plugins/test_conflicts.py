"""Conflicting registrations: no plugin displaces another by its name's place in the load order.

A shared word (a concept base, a level) keeps the declaration most plugins agree on and a
dissenter is rejected alone; any other name registered by two plugins (a product, an operator
on one level) is contested: used from neither, named under both, the error of whatever needs
it. A plugin that exits or raises at import or in its hook is isolated and named."""
from __future__ import annotations

import sys

import pytest

import setplan
from setplan import Composite, ConceptBase, InputRole, Instance, Kernel, Operator, OutputRole, ProductModel
from setplan.conflicts import PluginConflict

THING = Composite("Thing", name="thing")


def _op(name: str, level: str = "L0") -> Operator:
    return Operator(name, level, (InputRole("x", THING),), (OutputRole("x", THING),), lambda b, ctx: {"x": b["x"]})


def _product(name: str):
    def factory():
        return ProductModel(name, (Instance("Thing", "t1", {}),), (THING,), (), {})
    return factory


def _plugin(*, base=None, product=None, operator=None, level=None, service=None):
    """A plugin object registering what it is given, each through the hook of a role that may:
    a product as a designer, a level as an integrator, the rest as a supplier (whose
    operators, unlike a designer's, serve every product)."""
    def supplier(self, register):
        if base is not None:
            register.base(base)
        if operator is not None:
            register.operator(operator)
        if service is not None:
            register.service(service, dict)

    def designer(self, register):
        register.product(product, _product(product))

    def integrator(self, register):
        register.level(*level)

    hooks = {"setplan_supplier_register": supplier}
    if product is not None:
        hooks["setplan_designer_register"] = designer
    if level is not None:
        hooks["setplan_integrator_register"] = integrator
    return type("P", (), {name: setplan.hookimpl(hook) for name, hook in hooks.items()})()


REAL = [("designer", _plugin(base="Thing", product="widget")),
        ("cell", _plugin(base="Thing", operator=_op("move"), level=("L0", 0))),
        ("supplier", _plugin(base="Thing", service="ik"))]


def _discover(*plugins) -> Kernel:
    return Kernel.discover(allow=[], extra=list(plugins))


def test_the_real_plugins_alone_compose():
    kernel = _discover(*REAL)
    assert kernel.errors == [] and kernel.conflicts == []
    assert kernel.compose("widget", optimize=False).levels == ["L0"]


@pytest.mark.parametrize("newcomer", ["aaa", "zzz"])
def test_a_base_redeclared_by_one_plugin_rejects_that_plugin_only(newcomer):
    """Before: the plugin first in name order kept the base and every other declarer (six real
    plugins) was rejected. Now the declaration the others agree on stands, whatever the names."""
    kernel = _discover(*REAL, (newcomer, _plugin(base=ConceptBase("Thing", "mine", with_empty=True))))
    infos = {p.name: p for p in kernel.plugins()}
    assert [p for p in infos if infos[p].error] == [newcomer]
    message = infos[newcomer].error
    assert f"plugin {newcomer!r} (distribution <direct> 0)" in message
    assert "base 'Thing' is declared here as with_empty=True, but by 3 other plugins as a plain base" in message
    assert all(f"plugin {p!r}" in message for p in ("designer", "cell", "supplier"))
    assert kernel.registered("base")["Thing"].value.with_empty is False
    assert kernel.compose("widget", optimize=False) is not None


@pytest.mark.parametrize("newcomer", ["aaa", "zzz"])
def test_a_product_name_taken_twice_is_used_from_neither(newcomer):
    """Before: the first in name order replaced the real designer's product. Now it is
    contested: both plugins are named, neither product is used, the rest of both stays."""
    impostor = _plugin(product="widget", operator=_op("impostor-op"))
    kernel = _discover(*REAL, (newcomer, impostor))
    assert not any(p.error for p in kernel.plugins())              # nobody is taken down
    assert kernel.products() == [] and "impostor-op" in kernel.registered("operator")
    [conflict] = kernel.conflicts
    assert isinstance(conflict, PluginConflict) and conflict in kernel.errors
    text = str(conflict)
    assert text.startswith("product 'widget' is registered by plugin ")
    assert "plugin 'designer' (distribution <direct> 0)" in text and f"plugin {newcomer!r}" in text
    assert "neither is used" in text and "-p no:NAME" in text
    infos = {p.name: p for p in kernel.plugins()}
    assert infos["designer"].conflicts == [text] == infos[newcomer].conflicts
    assert infos["designer"].to_json()["conflicts"] == [text]
    for call in (lambda: kernel.compose("widget"), lambda: kernel.product_params("widget")):
        with pytest.raises(PluginConflict, match="product 'widget' is registered by"):
            call()
    with pytest.raises(KeyError):                                     # still a missing item to callers
        kernel.compose("widget")
    assert "contested by several plugins, so not used: product 'widget'" in kernel.not_allowed_hint()
    # the user keeps one by blocking the other
    kept = Kernel.discover(allow=[], extra=[*REAL, (newcomer, impostor)], block=[newcomer])
    assert kept.products() == ["widget"] and kept.conflicts == []


def test_an_operator_registered_twice_on_a_level_is_contested_and_needed():
    kernel = _discover(*REAL, ("other", _plugin(operator=_op("move"))))
    assert [c.name for c in kernel.conflicts] == ["move"] and "operator 'move@L0'" in str(kernel.conflicts[0])
    with pytest.raises(PluginConflict, match="operator 'move@L0' is registered by plugin 'cell'"):
        kernel.compose("widget", optimize=False)


def test_twins_of_different_cells_do_not_conflict():
    class TwoCells:
        def __init__(self, cell):
            self.cell = cell

        @setplan.hookimpl
        def setplan_integrator_register(self, register):
            register.operator(_op("clamp"), cell=self.cell)
    kernel = _discover(*REAL, ("a", TwoCells("cell-a")), ("b", TwoCells("cell-b")))
    assert kernel.conflicts == [] and not any(p.error for p in kernel.plugins())


def test_a_base_split_evenly_is_contested_and_blocks_what_uses_it():
    """Two plugins, two declarations: no majority. Neither is used; what uses the base says why."""
    kernel = _discover(("designer", _plugin(base=ConceptBase("Thing", inherits=("at",)), product="widget")),
                       ("cell", _plugin(base="Thing", operator=_op("move"), level=("L0", 0))))
    assert not any(p.error for p in kernel.plugins())
    [conflict] = kernel.conflicts
    assert "base 'Thing' is registered by plugin 'cell' (distribution <direct> 0) (as a plain base) and by " \
           "plugin 'designer' (distribution <direct> 0) (as inherits=('at',))" in str(conflict)
    assert "declare it alike" in str(conflict)
    with pytest.raises(PluginConflict, match="base 'Thing'"):
        kernel.compose("widget", optimize=False)


def test_shared_words_declared_alike_are_one_item():
    kernel = _discover(*REAL, ("again", _plugin(base="Thing", level=("L0", 0))))
    assert kernel.errors == [] and kernel.levels() == ["L0"]
    differently = _discover(*REAL, ("again", _plugin(level=("L0", 5))))
    assert [c.name for c in differently.conflicts] == ["L0"]
    assert "(as order 0)" in str(differently.conflicts[0]) and "(as order 5)" in str(differently.conflicts[0])


def test_a_plugin_declaring_its_own_base_twice_differently_is_rejected():
    class Twice:
        @setplan.hookimpl
        def setplan_supplier_register(self, register):
            register.base("Gizmo")
            register.base("Gizmo")                     # alike: harmless
            register.base(ConceptBase("Gizmo", with_empty=True))
    kernel = _discover(*REAL, ("twice", Twice()))
    assert "base 'Gizmo' registered twice differently" in {p.name: p for p in kernel.plugins()}["twice"].error


# ------------------------------------------------------------------ exits and raises
class _Exits:
    @setplan.hookimpl
    def setplan_supplier_register(self, register):
        sys.exit(3)


class _Custom(BaseException):
    pass


class _RaisesBase:
    @setplan.hookimpl
    def setplan_supplier_register(self, register):
        raise _Custom("not an Exception")


@pytest.mark.parametrize("plugin, words", [(_Exits(), "raised it called sys.exit(3)"),
                                           (_RaisesBase(), "raised _Custom: not an Exception")])
def test_a_hook_that_exits_or_raises_a_base_exception_is_isolated(plugin, words):
    kernel = _discover(*REAL, ("bad", plugin))
    infos = {p.name: p for p in kernel.plugins()}
    assert "plugin 'bad'" in infos["bad"].error and words in infos["bad"].error
    assert kernel.products() == ["widget"]


def test_ctrl_c_in_a_hook_is_not_swallowed():
    class Interrupted:
        @setplan.hookimpl
        def setplan_supplier_register(self, register):
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        _discover(*REAL, ("ctrl-c", Interrupted()))


@pytest.fixture
def installed(tmp_path, monkeypatch):
    """Write distributions (a .dist-info with entry_points.txt, a module) onto sys.path."""
    def install(entry: str, module: str, source: str) -> None:
        dist = f"adv_{module}"
        info = tmp_path / f"{dist}-0.1.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist.replace('_', '-')}\nVersion: 0.1\n")
        (info / "entry_points.txt").write_text(f"[setplan]\n{entry} = {module}\n")
        (tmp_path / f"{module}.py").write_text(source)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("SETPLAN_PLUGINS", raising=False)
    return install


@pytest.mark.parametrize("source, words", [
    ("import sys\nsys.exit('bye')\n", "cannot be imported: it called sys.exit('bye')"),
    ("raise SystemExit\n", "cannot be imported: it called sys.exit(None)"),
    ("class Stop(BaseException):\n    pass\nraise Stop('at import')\n", "cannot be imported: Stop: at import"),
    ("raise RuntimeError('boom')\n", "cannot be imported: RuntimeError: boom"),
], ids=["sys.exit", "raise-SystemExit", "BaseException", "Exception"])
def test_a_plugin_that_exits_or_raises_at_import_is_isolated_and_named(installed, source, words):
    installed("aaa-exits", "exits_at_import", source)
    kernel = Kernel.discover(allow=["aaa-exits", "box-assembly"])
    infos = {p.name: p for p in kernel.plugins()}
    assert words in infos["aaa-exits"].error
    assert "plugin 'aaa-exits' (distribution adv-exits-at-import 0.1)" in infos["aaa-exits"].error
    assert not infos["box-assembly"].error and kernel.products() == ["box-assembly"]


def test_a_factory_that_exits_is_a_named_error():
    class ExitingProduct:
        @setplan.hookimpl
        def setplan_designer_register(self, register):
            register.product("gadget", lambda: sys.exit("no gadget today"))
    kernel = _discover(*REAL, ("gadgets", ExitingProduct()))
    with pytest.raises(setplan.PluginError, match=r"plugin 'gadgets'.*product factory 'gadget': it called sys.exit"):
        kernel.compose("gadget")


def test_unknown_names_to_block_are_reported_with_the_installed_ones():
    kernel = Kernel.discover(allow=[], extra=list(REAL), block=["desginer", "nope"])
    assert any("asked to block plugin 'desginer'" in w and "did you mean 'designer'?" in w for w in kernel.warnings)
    assert any("'nope'" in w and "installed:" in w and "supplier" in w for w in kernel.warnings)
