"""Product and cell parameters: declared by signatures or at registration, checked by the
kernel, offered by the command line as --param NAME=VALUE and as flags; cells chosen by name;
a designer's operators belong to its own products."""
from __future__ import annotations

import json

import pytest

import setplan
from setplan import (
    CellModel,
    Composite,
    Everything,
    FiniteSet,
    InputRole,
    Instance,
    Kernel,
    Operator,
    OutputRole,
    ProductModel,
)
from setplan.params import Param, ParamError, accepted, declared

THING = Composite("Thing", {"done": Everything("Bool")})


def _op(name: str) -> Operator:
    return Operator(name, "L0", (InputRole("thing", THING),),
                    (OutputRole("thing", Composite("Thing", {"done": FiniteSet("Bool", [True])})),),
                    lambda b, ctx: {"thing": b["thing"].with_roles(done=True)},
                    precondition=lambda b, s: not b["thing"]["done"])


def _model(name: str, count: int) -> ProductModel:
    things = tuple(Instance("Thing", f"{name}{k}", {"done": False}) for k in range(count))
    goal = tuple(Composite("Thing", {"done": FiniteSet("Bool", [True])}, ids=[t.id]) for t in things)
    return ProductModel(name, things, goal)


def widgets(count: int = 2, colour: str = "red", fast: bool = False):
    """Widgets to finish.

    Args:
        count: how many widgets
        colour (str): their colour
    """
    return _model("w", count)


def gadgets(size: int | None = None, *, label=""):
    """Gadgets.

    :param size: how many gadgets
    """
    return _model("g", 1 if size is None else size)


class Designers:
    @setplan.hookimpl
    def setplan_integrator_register(self, register):
        register.level("L0", 0)               # a level is an integrator's (or an engine's)

    @setplan.hookimpl
    def setplan_designer_register(self, register):
        register.base("Thing")
        register.product("widgets", widgets, params={"count": Param(int, 2, min=1, max=9)})
        register.product("gadgets", gadgets, params={"label": {"type": "str", "choices": ["a", "b"]}})
        register.operator(_op("finish"))


class OtherDesigner:
    @setplan.hookimpl
    def setplan_designer_register(self, register):
        register.product("gizmos", lambda: _model("z", 1))
        register.operator(_op("polish"))


def old_cell(product):                       # an older factory: no components, no levels
    return CellModel("old", ())


def new_cell(product, components, levels=(), speed: float = 1.0):
    assert speed > 0
    return CellModel("new", ())


class Integrator:
    @setplan.hookimpl
    def setplan_integrator_register(self, register):
        register.cell("old", old_cell)
        register.cell("new", new_cell)


def kernel(*extra) -> Kernel:
    return Kernel.discover(allow=[], extra=[("designers", Designers()), *extra])


def test_signature_types_defaults_and_docstring_help():
    ps = declared(widgets, owner="product 'widgets'")
    assert ps.names() == ["count", "colour", "fast"] and not ps.open
    count, colour, fast = ps.params.values()
    assert (count.type, count.default, count.help) == (int, 2, "how many widgets")
    assert (colour.type, colour.help) == (str, "their colour")
    assert fast.type is bool and fast.parse("yes") is True and fast.parse("0") is False
    g = declared(gadgets).params
    assert g["size"].type is int and g["size"].help == "how many gadgets" and g["label"].type is str


def test_explicit_declarations_win_and_values_are_checked():
    k = kernel()
    count = k.product_params("widgets").params["count"]
    assert (count.min, count.max, count.help) == (1, 9, "how many widgets")
    assert k.check_params("widgets", None, {"count": "3", "colour": "blue"}) == {"count": 3, "colour": "blue"}
    with pytest.raises(ParamError, match="'count': 12 is outside 1..9"):
        k.check_params("widgets", None, {"count": 12})
    with pytest.raises(ParamError, match="'count': invalid literal"):
        k.check_params("widgets", None, {"count": "many"})
    with pytest.raises(ParamError, match="'label': 'c' is not one of"):
        k.check_params("gadgets", None, {"label": "c"})


def test_unknown_parameter_lists_the_products_parameters():
    with pytest.raises(ParamError, match=r"unknown parameter cuont for product 'widgets'; "
                                         r"its parameters: count \(int, 1..9, default 2\), colour"):
        kernel().compose("widgets", cuont=3)


def test_compose_passes_parameters_and_run_values_the_factory_accepts():
    d = kernel().compose("widgets", count="3", seed=7)     # seed: the run's, widgets() does not take it
    assert len(d.initial) == 3 and d.notes["params"] == {"count": 3, "seed": 7}


def test_cells_by_name_with_only_the_keywords_their_factories_accept():
    k = kernel(("integrator", Integrator()))
    with pytest.raises(ValueError, match="several cells are installed, choose one with --cell: new, old"):
        k.compose("widgets")
    assert k.compose("widgets", cell="old").notes["cell"] == "old"
    d = k.compose("widgets", cell="new", speed="2.5")
    assert d.notes["params"]["speed"] == 2.5
    assert k.cell_params("new").names() == ["speed"]        # product, components, levels: the kernel's
    with pytest.raises(KeyError, match="no cell 'nope'"):
        k.compose("widgets", cell="nope")
    with pytest.raises(ParamError, match="unknown parameter speed"):
        k.compose("widgets", cell="old", speed=1)


class Preferences:
    @setplan.hookimpl
    def setplan_integrator_register(self, register):
        register.cell("third", old_cell, default=True)


class Showcase:
    @setplan.hookimpl
    def setplan_designer_register(self, register):
        register.product("shown", lambda: _model("s", 1), cell="old")


def test_with_several_cells_the_products_cell_then_the_integrators_default():
    k = kernel(("integrator", Integrator()), ("preferences", Preferences()), ("showcase", Showcase()))
    assert k.default_cell(None, "shown") == "old"             # the product's own showcase cell
    assert k.default_cell(None, "widgets") == "third"         # the one cell registered default=True
    assert k.default_cell("new", "shown") == "new"            # a chosen cell always wins
    assert k.compose("widgets").notes["cell"] == "third"


def test_a_designers_operators_belong_to_its_own_products():
    k = kernel(("other", OtherDesigner()))
    assert [op.name for op in k.compose("widgets").operators] == ["finish"]
    assert [op.name for op in k.compose("gizmos").operators] == ["polish"]


def test_accepted_keeps_what_a_signature_takes():
    assert accepted(old_cell, {"components": 1, "levels": 2}) == {}
    assert accepted(lambda **kw: kw, {"a": 1}) == {"a": 1}


# ------------------------------------------------------------------ the command line
def test_products_lists_products_cells_and_parameters(capsys):
    from setplan.cli import main
    assert main(["products", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    product = next(p for p in data["products"] if p["name"] == "box-assembly")
    screws = next(p for p in product["params"] if p["name"] == "screws")
    assert screws["type"] == "int" and screws["min"] == 1 and screws["help"]
    assert data["cells"] and all("params" in c for c in data["cells"])
    assert main(["products"]) == 0 and "--screws" in capsys.readouterr().out


@pytest.mark.parametrize("flags", [["--screws", "2"], ["--param", "screws=2"]])
def test_declared_parameters_are_flags_and_params(flags, capsys):
    from setplan.cli import main
    assert main(["plan", "--levels", "L0", *flags]) == 0
    assert "plan length 3" in capsys.readouterr().out           # the lid and two screws on L0


@pytest.mark.parametrize("flags, message", [
    (["--param", "scerws=2"], "unknown parameter scerws for product 'box-assembly'"),
    (["--screws", "0"], "'screws': 0 is outside 1.."),
    (["--param", "screws"], "--param expects NAME=VALUE"),
    (["--cell", "nope"], "no cell 'nope'"),
])
def test_bad_parameters_and_cells_are_errors(flags, message, capsys):
    from setplan.cli import main
    assert main(["plan", "--levels", "L0", *flags]) == 2
    err = capsys.readouterr().err
    assert message in err
    if "scerws" in message:
        assert "screws (int" in err
