"""What plugins registered, with provenance, staged per plugin and validated together.

A plugin's hook writes into a `Registrar` bound to it and to the hook's role, which offers
only what that role brings (`hookspecs.ROLE_KINDS`). Nothing it registered reaches the
registry unless the whole hook call succeeded and every item validated; a failing plugin
is reported by name and distribution and the other plugins are unaffected.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from .concepts import ArrayOf, Composite, Concept, ConceptBase, PoseRegion, Union
from .hookspecs import EVERY_ROLE, ROLE_HOOKS, ROLE_KINDS, roles_for
from .operators import Operator


@dataclass(frozen=True)
class Origin:
    plugin: str
    distribution: str
    version: str

    def __str__(self) -> str:
        return f"plugin {self.plugin!r} (distribution {self.distribution} {self.version})"


@dataclass
class Item:
    kind: str
    name: str
    value: Any
    origin: Origin
    extra: dict = field(default_factory=dict)


class PluginError(Exception):
    """A plugin failed to register; names the plugin, its distribution and the item."""

    def __init__(self, origin: Origin, message: str, item: str = "") -> None:
        self.origin, self.item = origin, item
        where = f" ({item})" if item else ""
        super().__init__(f"{origin}{where}: {message}")


def _article(word: str) -> str:
    return ("an " if word[:1] in "aeiou" else "a ") + word


def _joined(words: list[str]) -> str:
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


class Registrar:
    """The `register` object a plugin's hook receives: bound to the plugin and the hook's
    role, whose methods only it may call (`hookspecs.ROLE_KINDS`); a registrar of no role
    (`role=""`, a tool's or a test's) may call them all."""

    def __init__(self, origin: Origin, role: str = "") -> None:
        if role and role not in ROLE_HOOKS:
            raise ValueError(f"unknown role {role!r}; roles: {', '.join(ROLE_HOOKS)}")
        self.origin = origin
        self.role = role              # the hook's role: a designer's operators belong to its products
        self.items: list[Item] = []

    def _may(self, kind: str, name: object = "") -> None:
        """Refuse a registration this registrar's role does not bring, naming who does: the
        plugin learns which hook to move it to instead of a generic failure."""
        if not self.role or kind in EVERY_ROLE or kind in ROLE_KINDS[self.role]:
            return
        roles = roles_for(kind)
        what = f"{_article(kind)} ({name!r})" if isinstance(name, str) and name else _article(kind)
        hooks = ", ".join(ROLE_HOOKS[r] for r in roles)
        raise PluginError(self.origin, f"{_article(self.role)} cannot register {what}; {kind}s come from "
                                       f"{_joined([r + 's' for r in roles])} ({hooks})")

    def _add(self, kind: str, name: str, value: Any, **extra: Any) -> None:
        if not isinstance(name, str) or not name:
            raise PluginError(self.origin, f"{kind} needs a non-empty string name, got {name!r}")
        self.items.append(Item(kind, name, value, self.origin, dict(extra, role=self.role)))

    def base(self, base: ConceptBase | str, description: str = "") -> None:
        self._may("base", base if isinstance(base, str) else getattr(base, "name", ""))
        if isinstance(base, str):
            base = ConceptBase(base, description)
        if not isinstance(base, ConceptBase):
            raise PluginError(self.origin, f"base must be a ConceptBase, got {type(base).__name__}")
        self._add("base", base.name, base)

    def concept(self, name: str, concept: Concept) -> None:
        self._may("concept", name)
        self._add("concept", name, concept)

    def operator(self, operator: Operator, product: str | None = None, cell: str | None = None) -> None:
        """An operator for every composed domain - or, registered by a designer (or with
        `product=`), only for that plugin's products (or the named one); with `cell=`, only
        for domains composed in that cell (a cell's own skills)."""
        self._may("operator", getattr(operator, "name", ""))
        if not isinstance(operator, Operator):
            raise PluginError(self.origin, f"operator must be an Operator, got {type(operator).__name__}")
        self._add("operator", operator.name, operator, product=product, cell=cell)

    def rule(self, operator: str, precondition=None, effect=None, description: str = "",
             level: str | None = None, cell: str | None = None) -> None:
        """An integrator's rule on another party's operator: an extra precondition
        `(binding, state) -> bool` and/or an effect `(binding, outcome) -> outcome`, on the
        operators of that name on `level` (all levels when None); with `cell=`, only in
        domains composed in that cell."""
        self._may("rule", operator)
        if precondition is None and effect is None:
            raise PluginError(self.origin, "a rule needs a precondition or an effect", operator)
        same = sum(1 for i in self.items if i.kind == "rule" and i.extra.get("operator") == operator
                   and i.extra.get("description") == description)
        name = f"{operator}:{description or 'rule'}" + (f" ({same + 1})" if same else "")
        self._add("rule", name, (operator, precondition, effect), description=description, level=level,
                  operator=operator, cell=cell)

    def level(self, name: str, order: int, description: str = "", **limits: float) -> None:
        """A planning level; `limits` (max_expansions, max_time_s, max_depth) bound every
        search on it: an expensive geometric level refines one step with a short search."""
        self._may("level", name)
        unknown = set(limits) - {"max_expansions", "max_time_s", "max_depth"}
        if unknown:
            raise PluginError(self.origin, f"unknown level limits {sorted(unknown)}", name)
        self._add("level", name, int(order), description=description, limits=dict(limits))

    def product(self, name: str, factory: Callable[..., Any], description: str = "",
                params: Mapping[str, Any] | None = None, cell: str | None = None) -> None:
        """A product: `factory(**params) -> ProductModel`. Its parameters are the factory's
        keyword parameters (type hints, defaults, docstring help) and `params`, explicit
        declarations (`Param(type, default, help, min=, max=, choices=)` or a dict of those
        fields) that win; the command line offers each as `--param NAME=VALUE` and `--NAME`.
        `cell` names the cell the product is planned in when several are installed and none
        is chosen (its showcase); any installed cell can still be chosen."""
        self._may("product", name)
        self._add("product", name, factory, description=description, cell=cell,
                  params=self._params(factory, params, f"product {name!r}", name))

    def component(self, name: str, factory: Callable[..., Any], description: str = "") -> None:
        self._may("component", name)
        self._add("component", name, factory, description=description)

    def cell(self, name: str, factory: Callable[..., Any], description: str = "",
             params: Mapping[str, Any] | None = None, default: bool = False) -> None:
        """A cell: `factory(product_model, components=..., services=..., levels=..., **params) -> CellModel`
        (the kernel passes only the keywords the factory accepts); parameters as for products,
        without the first positional one and the keywords the kernel passes. `default=True`:
        the cell used when several are installed and neither the run nor the product names one."""
        self._may("cell", name)
        self._add("cell", name, factory, description=description, default=bool(default),
                  params=self._params(factory, params, f"cell {name!r}", name, cell=True))

    def _params(self, factory, explicit, owner: str, name: str, cell: bool = False):
        from .params import declared
        if not callable(factory):
            return None                       # reported by validate_items
        skip: list[str] = ["components", "services", "levels"] if cell else []
        if cell:
            import inspect
            try:
                first = next(iter(inspect.signature(factory).parameters.values()), None)
            except (TypeError, ValueError):
                first = None
            if first is not None and first.kind in (first.POSITIONAL_ONLY, first.POSITIONAL_OR_KEYWORD):
                skip.append(first.name)
        try:
            return declared(factory, explicit, owner, skip)
        except (TypeError, ValueError) as exc:
            raise PluginError(self.origin, f"bad parameter declaration: {exc}", name) from exc

    def service(self, name: str, factory: Callable[..., Any]) -> None:
        self._may("service", name)
        self._add("service", name, factory)

    def optimizer(self, name: str, transform: Callable[..., Any], order: int = 0) -> None:
        self._may("optimizer", name)
        self._add("optimizer", name, transform, order=order)

    def executor(self, name: str, factory: Callable[..., Any], check: Callable[..., Any] | None = None,
                 levels: tuple[str, ...] | None = None) -> None:
        """An executor: `factory(domain, **options)`. `check(**options)` raises ValueError for
        options it cannot take (an unknown fault kind, a recording type it cannot write), so
        that a command refuses them before any work; `levels`: the levels an executed run
        plans on when none are given."""
        self._may("executor", name)
        if check is not None and not callable(check):
            raise PluginError(self.origin, "an executor's check must be callable", name)
        self._add("executor", name, factory, check=check, levels=tuple(levels) if levels else None)

    def sensor(self, name: str, factory: Callable[..., Any]) -> None:
        self._may("sensor", name)
        self._add("sensor", name, factory)

    def exporter(self, name: str, function: Callable[..., Any]) -> None:
        self._may("exporter", name)
        self._add("exporter", name, function)

    def heuristic(self, name: str, function: Callable[..., Any]) -> None:
        self._may("heuristic", name)
        self._add("heuristic", name, function)

    def command(self, name: str, run: Callable[..., int], arguments: Callable[..., None] | None = None,
                help: str = "", composes: bool = False) -> None:
        """A subcommand `setplan NAME`: `arguments(parser)` adds its options to its argparse
        parser, `run(args, kernel)` runs it and returns the exit status. Any role may add one;
        the built-in commands' names are taken. `composes=True`: it composes a domain and gets
        the product's arguments (--product, --cell, --param, the declared parameters' flags)."""
        from .commands import BUILTIN_COMMANDS, Command
        if name in BUILTIN_COMMANDS:
            raise PluginError(self.origin, f"command {name!r} is a built-in setplan command", name)
        if not callable(run) or (arguments is not None and not callable(arguments)):
            raise PluginError(self.origin, "a command needs a callable run (and arguments, if given)", name)
        self._add("command", name, Command(name, run, arguments, help, bool(composes)))


def concept_bases(concept: Concept) -> set[str]:
    """Every concept base a concept refers to (itself and nested role/element concepts)."""
    found = set()
    stack = [concept]
    while stack:
        c = stack.pop()
        if isinstance(c, ArrayOf):
            stack.append(c.element)
            continue
        found.add(c.base)
        if isinstance(c, Composite):
            stack.extend(c.roles.values())
        elif isinstance(c, Union):
            stack.extend(c.members)
        elif isinstance(c, PoseRegion):
            stack.append(c.position)
    return found


def validate_items(items: list[Item], known_bases: set[str], known_levels: set[str]) -> list[str]:
    """Problems of one plugin's items against the bases and levels all plugins registered."""
    problems = []
    for item in items:
        if item.kind == "concept":
            if not isinstance(item.value, Concept):
                problems.append(f"concept {item.name!r} is a {type(item.value).__name__}, not a Concept")
                continue
            unknown = concept_bases(item.value) - known_bases
            if unknown:
                problems.append(f"concept {item.name!r} uses unknown concept bases {sorted(unknown)}")
        elif item.kind == "operator":
            op: Operator = item.value
            for role in list(op.inputs) + list(op.outputs):
                unknown = concept_bases(role.concept) - known_bases
                if unknown:
                    problems.append(f"operator {op.name!r} role {role.name!r} uses unknown concept "
                                    f"bases {sorted(unknown)}")
            if known_levels and op.level not in known_levels:
                problems.append(f"operator {op.name!r} is on unknown level {op.level!r} "
                                f"(levels: {sorted(known_levels)})")
        elif item.kind in ("product", "component", "cell", "service", "optimizer", "executor",
                           "sensor", "exporter", "heuristic") and not callable(item.value):
            problems.append(f"{item.kind} {item.name!r} is not callable")
    return problems
