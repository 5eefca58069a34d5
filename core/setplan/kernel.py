"""The kernel: discovers plugins, collects what they register, composes domains.

Users call typed kernel methods (`plugins()`, `products()`, `compose()`), never pluggy's hook
relay. The kernel calls every hook implementation itself so that each registered item and
each error carries the plugin's name and distribution.
"""
from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from importlib import metadata
from types import ModuleType
from typing import Any

import pluggy

from . import hookspecs
from .conflicts import PluginConflict, contested, dissenters, key_of, own_problems
from .domain import BUILTIN_BASES, CellModel, Domain, DomainError, ProductModel
from .operators import Operator
from .params import Param, ParamError, ParamSet, accepted
from .planning.executor import Executor
from .registry import Item, Origin, PluginError, Registrar, concept_bases, validate_items
from .state import State

ENTRY_POINT_GROUP = "setplan"
ALLOW_ENV = "SETPLAN_PLUGINS"        # comma-separated allow-list; an empty value loads none
# what every run has and any product or cell factory may accept by name
RUN_PARAMS = {"seed": Param(int, 0, "the run's random seed", min=0, name="seed", owner="the run"),
              "noise": Param(float, 0.05, "initial object position noise [m]", min=0.0, name="noise",
                             owner="the run")}


# ------------------------------------------------------------------ entry points
def entry_points(group: str) -> list[metadata.EntryPoint]:
    """The entry points of `group` in the installed distributions: the one discovery channel
    for every part (plugins; arms and other parts register through their plugin's hooks)."""
    return list(metadata.entry_points(group=group))


@dataclass
class PluginInfo:
    name: str
    distribution: str
    version: str
    roles: list[str] = field(default_factory=list)
    registered: dict[str, list[str]] = field(default_factory=dict)
    error: str = ""                    # why the plugin was rejected (nothing it registered is used)
    conflicts: list[str] = field(default_factory=list)   # its items another plugin contests (not used)

    def to_json(self) -> dict:
        return {"name": self.name, "distribution": self.distribution, "version": self.version,
                "roles": self.roles, "registered": self.registered, "error": self.error or None,
                "conflicts": list(self.conflicts)}


class Kernel:
    def __init__(self) -> None:
        self.pm = pluggy.PluginManager("setplan")
        self.pm.add_hookspecs(hookspecs)
        self._origins: dict[str, Origin] = {}
        self.infos: dict[str, PluginInfo] = {}
        self.items: list[Item] = []
        self.errors: list[PluginError] = []
        self.warnings: list[str] = []            # not errors, but what a user must see
        self.not_allowed: dict[str, str] = {}    # installed plugin -> distribution, left out by the allow-list
        self.blocked: dict[str, str] = {}        # installed plugin -> distribution, blocked by name
        self.conflicts: list[PluginConflict] = []   # names several plugins registered differently

    # ------------------------------------------------------------------ discovery
    @classmethod
    def discover(cls, allow: Iterable[str] | None = None, block: Iterable[str] = (),
                 extra: Sequence[tuple[str, ModuleType | object]] = ()) -> Kernel:
        """Load plugins from the `setplan` entry-point group, then collect registrations.

        `allow` (or the SETPLAN_PLUGINS environment variable) limits loading to the named
        plugins; `block` skips plugins by name (the CLI's `-p no:NAME`). `extra` adds
        (name, module-or-object) plugins directly, which tests use.
        """
        kernel = cls()
        if allow is None and ALLOW_ENV in os.environ:
            allow = [p.strip() for p in os.environ[ALLOW_ENV].split(",") if p.strip()]
        allowed = None if allow is None else set(allow)
        blocked = set(block)
        installed = sorted(entry_points(ENTRY_POINT_GROUP), key=lambda e: e.name)
        names = {ep.name for ep in installed} | {name for name, _ in extra}
        for name in sorted((allowed or set()) - names):
            kernel.warnings.append(f"{ALLOW_ENV} names {name!r}, which is not an installed plugin"
                                   + _alternatives(name, names))
        for name in sorted(blocked - names):
            kernel.warnings.append(f"asked to block plugin {name!r} (-p no:{name}), which is not an installed "
                                   f"plugin" + _alternatives(name, names))
        for ep in installed:
            if allowed is not None and ep.name not in allowed and ep.name not in blocked:
                kernel.not_allowed[ep.name] = ep.dist.name if ep.dist else "unknown"
            if ep.name in blocked:
                kernel.blocked[ep.name] = ep.dist.name if ep.dist else "unknown"
            if ep.name in blocked or (allowed is not None and ep.name not in allowed):
                continue
            dist = ep.dist.name if ep.dist else "unknown"
            version = ep.dist.version if ep.dist else "0"
            origin = Origin(ep.name, dist, version)
            try:
                plugin = ep.load()
            except KeyboardInterrupt:
                raise
            except BaseException as exc:  # noqa: BLE001 - a plugin that exits or breaks at import is isolated
                kernel._fail(origin, f"cannot be imported: {_raised(exc)}")
                continue
            kernel.add_plugin(ep.name, plugin, origin)
        for name, plugin in extra:
            if name not in blocked:
                kernel.add_plugin(name, plugin, Origin(name, "<direct>", "0"))
        kernel.collect()
        return kernel

    def add_plugin(self, name: str, plugin: Any, origin: Origin) -> None:
        try:
            self.pm.register(plugin, name=name)
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001 - pluggy's refusal, attributed to the plugin
            self._fail(origin, f"cannot be registered with pluggy: {_raised(exc)}")
            return
        self._origins[name] = origin
        self.infos[name] = PluginInfo(name, origin.distribution, origin.version)

    def _fail(self, origin: Origin, message: str, item: str = "") -> None:
        err = PluginError(origin, message, item)
        self.errors.append(err)
        info = self.infos.setdefault(origin.plugin, PluginInfo(origin.plugin, origin.distribution, origin.version))
        info.error = str(err)

    def collect(self) -> None:
        """Call every registration hook of every plugin; keep only fully valid plugins, and
        settle every name several plugins register (setplan.conflicts): alike, one item; a
        shared word declared otherwise, the dissenter rejected; anything else, contested."""
        staged: dict[str, list[Item]] = {}
        for role, hook_name in hookspecs.ROLE_HOOKS.items():
            for impl in getattr(self.pm.hook, hook_name).get_hookimpls():
                name = impl.plugin_name
                origin = self._origins[name]
                if name in staged and staged[name] is None:
                    continue
                registrar = Registrar(origin, role)
                try:
                    returned = impl.function(register=registrar)
                except PluginError as exc:
                    self._reject(staged, name, exc)
                    continue
                except KeyboardInterrupt:
                    raise
                except BaseException as exc:  # noqa: BLE001 - any error of a plugin's hook rejects that plugin only
                    self._reject(staged, name, PluginError(origin, f"hook {hook_name} raised {_raised(exc)}"))
                    continue
                if returned is not None:
                    self._reject(staged, name, PluginError(
                        origin, f"hook {hook_name} returned a {type(returned).__name__}; "
                                f"registration hooks must return None and use `register`"))
                    continue
                staged.setdefault(name, []).extend(registrar.items)
                self.infos[name].roles.append(role)
        # validate against everything the surviving plugins registered, to a fixed point: a
        # plugin whose own items are broken, or that declares a shared word (a base, a level)
        # otherwise than the others agree on, is rejected; what depended on it goes next
        while True:
            live = {n: items for n, items in staged.items() if items is not None}
            dissent = dissenters(live)
            for name, why in sorted(dissent.items()):
                self._reject(staged, name, PluginError(self._origins[name], why))
            if dissent:
                continue
            bases = set(BUILTIN_BASES) | {i.name for items in live.values() for i in items if i.kind == "base"}
            levels = {i.name for items in live.values() for i in items if i.kind == "level"}
            bad = None
            for name, items in live.items():
                problems = validate_items(items, bases, levels) + own_problems(items)
                if problems:
                    bad = (name, problems)
                    break
            if bad is None:
                break
            name, problems = bad
            self._reject(staged, name, PluginError(self._origins[name], "; ".join(problems)))
        # names several plugins registered differently: used from none, named under each
        live = {n: items for n, items in staged.items() if items is not None}
        self.conflicts = contested(live)
        withheld = {c.key for c in self.conflicts}
        for conflict in self.conflicts:
            self.errors.append(conflict)
            for origin in dict.fromkeys(conflict.origins):
                self.infos[origin.plugin].conflicts.append(str(conflict))
        for name, items in live.items():
            info = self.infos[name]
            for item in items:
                if key_of(item) in withheld:
                    continue
                self.items.append(item)
                label = f"{item.name}@{item.value.level}" if item.kind == "operator" else item.name
                info.registered.setdefault(item.kind, []).append(label)
                if item.kind == "operator" and not item.value.origin:
                    item.value.origin = str(item.origin)

    def _reject(self, staged: dict, name: str, error: PluginError) -> None:
        staged[name] = None
        self.errors.append(error)
        self.infos[name].error = str(error)

    def conflict(self, kind: str, name: str) -> PluginConflict | None:
        """The conflict that withholds the item `name` of `kind` (None when there is none)."""
        return next((c for c in self.conflicts if (c.kind, c.name) == (kind, name)), None)

    def _missing(self, kind: str, name: str, plural: str = "") -> KeyError:
        """The error for an item that is not there: its conflict where plugins contest it, else
        what is installed instead (and which installed plugins were left out)."""
        conflict = self.conflict(kind, name)
        if conflict is not None:
            return conflict
        have = sorted(self.registered(kind))
        return KeyError(f"no {kind} {name!r}; installed {plural or kind + 's'}: {', '.join(have) or 'none'}"
                        + self.not_allowed_hint())

    def not_allowed_hint(self) -> str:
        """What an error about something missing should add: installed plugins the allow-list
        or the block list left out, and items several plugins contest (none of them is used):
        they may be what is missing."""
        hint = ""
        if self.not_allowed:
            shown = ", ".join(f"{n} ({d})" for n, d in sorted(self.not_allowed.items()))
            hint += f"; installed but not allowed by {ALLOW_ENV}: {shown}"
        if self.blocked:
            shown = ", ".join(f"{n} ({d})" for n, d in sorted(self.blocked.items()))
            hint += f"; installed but blocked: {shown}"
        if self.conflicts:
            shown = ", ".join(f"{c.kind} {c.name!r} ({' vs '.join(dict.fromkeys(o.plugin for o in c.origins))})"
                              for c in self.conflicts)
            hint += f"; contested by several plugins, so not used: {shown}"
        return hint

    # ------------------------------------------------------------------ listings
    def plugins(self, role: str | None = None) -> list[PluginInfo]:
        infos = sorted(self.infos.values(), key=lambda i: i.name)
        return [i for i in infos if role is None or role in i.roles]

    def registered(self, kind: str) -> dict[str, Item]:
        out: dict[str, Item] = {}
        for item in self.items:
            if item.kind == kind:
                out.setdefault(item.name, item)
        return out

    def products(self) -> list[str]:
        return sorted(self.registered("product"))

    def cells(self) -> list[str]:
        return sorted(self.registered("cell"))

    def product_params(self, product: str) -> ParamSet:
        """The parameters a product declares (its factory's signature and explicit ones)."""
        item = self.registered("product").get(product)
        if item is None:
            raise self._missing("product", product)
        return item.extra.get("params") or ParamSet()

    def cell_params(self, cell: str | None) -> ParamSet:
        item = self.registered("cell").get(cell) if cell else None
        return ParamSet() if item is None else (item.extra.get("params") or ParamSet())

    def default_cell(self, cell: str | None = None, product: str | None = None) -> str | None:
        """The cell asked for; else the only one installed (None when none is); with several,
        the one the product names (`register.product(..., cell=)`) if installed, else the one
        an integrator registered with `default=True`; else an error that lists them."""
        cells = self.cells()
        if cell:
            if cell not in cells:
                raise self._missing("cell", cell)
            return cell
        if len(cells) <= 1:
            return cells[0] if cells else None
        item = self.registered("product").get(product) if product else None
        preferred = item.extra.get("cell") if item is not None else None
        if preferred in cells:
            return preferred
        defaults = [n for n, i in self.registered("cell").items() if i.extra.get("default")]
        if len(defaults) == 1:
            return defaults[0]
        raise ValueError(f"several cells are installed, choose one with --cell: {', '.join(cells)}")

    def parameters(self, product: str, cell: str | None = None) -> dict[str, Param]:
        """Every parameter a run of `product` in `cell` takes (product's first), plus the
        run's own (seed, noise) that any factory may accept."""
        out = dict(self.product_params(product).params)
        for name, p in self.cell_params(cell).params.items():
            out.setdefault(name, p)
        for name, p in RUN_PARAMS.items():
            out.setdefault(name, p)
        return out

    def check_params(self, product: str, cell: str | None, values: dict[str, Any]) -> dict[str, Any]:
        """`values` parsed and checked against what the product and cell declare; an unknown
        name is an error that lists the parameters there are."""
        known = self.parameters(product, cell)
        unknown = sorted(set(values) - set(known))
        if unknown:
            listing = ", ".join(f"{n} ({p.describe()})" for n, p in known.items() if n not in RUN_PARAMS)
            where = f"product {product!r}" + (f" in cell {cell!r}" if cell else "")
            raise ParamError(f"unknown parameter{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} for "
                             f"{where}; its parameters: {listing or 'none'}")
        return {k: known[k].parse(v) for k, v in values.items()}

    def levels(self) -> list[str]:
        levels = self.registered("level")
        return [n for n, _ in sorted(((n, i.value) for n, i in levels.items()), key=lambda t: (t[1], t[0]))]

    def exporter(self, name: str):
        item = self.registered("exporter").get(name)
        if item is None:
            raise self._missing("exporter", name)
        return item.value

    def check_executor(self, name: str, **options: Any) -> None:
        """Refuse, before any work, options the executor `name` declares it cannot take
        (its registered `check`): ValueError with its reason; KeyError for no such executor."""
        item = self.registered("executor").get(name)
        if item is None:
            raise self._missing("executor", name)
        check = item.extra.get("check")
        if check is not None:
            _guarded(item, "executor check", check, **options)

    def executor(self, name: str, domain: Domain, **options: Any) -> Executor:
        """A new executor of the registered factory `name` for `domain`."""
        item = self.registered("executor").get(name)
        if item is None:
            raise self._missing("executor", name)
        executor = _guarded(item, "executor factory", item.value, domain, **options)
        if not isinstance(executor, Executor):
            raise PluginError(item.origin, f"executor {name!r} made a {type(executor).__name__}, which is "
                                           f"not a setplan.Executor (subclass it)", name)
        return executor

    def run(self, product: str, levels: Sequence[str] | None = None, optimize: bool = True,
            seed: int = 0, execute: str | None = None, **params: Any):
        """What `setplan plan` does, for a Python user: compose, plan, read the plan back in the
        original ids, validate plan and refinement tree, execute with the executor named by
        `execute`. Returns a `setplan.run.RunResult`; its `to_json()` is the plan file.
        Keyword options of `setplan.run.run` (noise, record, cell, fault, algorithm, ...) and the
        product's and cell's parameters (e.g. parts=4) go in `params`."""
        from .run import run  # run builds on the kernel: imported when used
        return run(self, product, levels=levels, optimize=optimize, seed=seed, execute=execute, **params)

    # ------------------------------------------------------------------ composition
    def compose(self, product: str, cell: str | None = None, levels: Sequence[str] | None = None,
                optimize: bool = True, validate: bool = True, learned: Any = None, **params: Any) -> Domain:
        """Build a Domain from a registered product (and cell), the registered operators of
        the chosen levels, and (when `optimize`) every registered optimizer in order.
        `learned` (a setplan.planning.learning.Learner) folds its rules in with the
        integrators' rules, before any optimizer wraps the operators."""
        products = self.registered("product")
        if product not in products:
            raise self._missing("product", product)
        cell = self.default_cell(cell, product)
        params = self.check_params(product, cell, dict(params))
        factory = products[product].value
        model: ProductModel = _guarded(products[product], "product factory", factory, **accepted(factory, params))
        if not isinstance(model, ProductModel):
            raise PluginError(products[product].origin,
                              f"product factory returned {type(model).__name__}, not ProductModel", product)
        bases = {n: i.value for n, i in self.registered("base").items()}
        all_levels = self.levels()
        for c in self.conflicts:              # a contested level asked for (or all of them)
            if c.kind == "level" and (levels is None or c.name in levels):
                raise c
        chosen = list(all_levels) if levels is None else [l for l in all_levels if l in levels]
        if levels is not None and set(levels) - set(all_levels):
            raise ValueError(f"unknown levels {sorted(set(levels) - set(all_levels))}; "
                             f"registered levels: {all_levels}" + self.not_allowed_hint())
        instances = list(model.instances)
        # the services exist before the cell: a cell factory takes what the suppliers registered
        # (a kinematic model) from them, so blocking a plugin blocks its parts; the domain gets the same
        services = {n: _LazyService(i.value) for n, i in self.registered("service").items()}
        cell_model = None
        if cell is not None:
            cells = self.registered("cell")
            components = {n: i.value for n, i in self.registered("component").items()}
            build = cells[cell].value
            try:
                cell_model = _guarded(cells[cell], "cell factory", build, model,
                                      **accepted(build, dict(params, components=components, services=services,
                                                                levels=tuple(chosen))))
            except KeyError as exc:
                raise PluginError(cells[cell].origin, f"cell needs component {exc}, which no loaded "
                                  f"supplier registered (have: {sorted(components)})"
                                  + self.not_allowed_hint(), cell) from exc
            if not isinstance(cell_model, CellModel):
                raise PluginError(cells[cell].origin,
                                  f"cell factory returned {type(cell_model).__name__}, not CellModel", cell)
            # the cell may amend the product's parts (where they stand): same id replaces
            by_id = {i.id: i for i in instances}
            by_id.update({i.id: i for i in cell_model.instances})
            instances = list(by_id.values())
        operators: list[Operator] = [i.value for i in self.items
                                     if i.kind == "operator" and self._serves(i, products[product], product)
                                     and i.extra.get("cell") in (None, cell)]
        operators += list(model.operators)
        # an operator or rule registered with `cell=` belongs to that cell's domains only
        operators = apply_rules(operators, [i for i in self.items if i.kind == "rule"
                                            and i.extra.get("cell") in (None, cell)])
        operators = [op for op in operators if op.level in chosen]
        if learned is not None:
            operators = learned.fold(operators)
        domain = Domain(
            name=f"{product}" + (f"@{cell}" if cell else ""),
            bases=dict(bases), levels=chosen, operators=operators, initial=State(instances),
            goal=list(model.goal),
            concepts={n: i.value for n, i in self.registered("concept").items()},
            services=services,
            heuristics={n: i.value for n, i in self.registered("heuristic").items()},
            notes={"product": product, "cell": cell, "params": dict(params), "optimized": False,
                   "parts": len(model.instances),
                   "optimizers": [],
                   "level_limits": {n: dict(i.extra.get("limits") or {})
                                    for n, i in self.registered("level").items() if n in chosen}})
        self._check_uncontested(domain, optimize)
        if validate:
            domain.check()
            for problem in domain.validate():     # warnings a user must see: a level without operators
                note = f"{domain.name}: {problem.where} {problem.message}"
                if problem.severity == "warning" and note not in self.warnings:
                    self.warnings.append(note)
        if optimize and not self.registered("optimizer"):
            note = ("an optimized domain was asked for, but no optimizer plugin is loaded: planning "
                    "the original domain (optimized: false)" + self.not_allowed_hint())
            if note not in self.warnings:
                self.warnings.append(note)
        if optimize:
            for name, item in sorted(self.registered("optimizer").items(),
                                     key=lambda kv: (kv[1].extra.get("order", 0), kv[0])):
                try:
                    domain = item.value(domain)
                except DomainError:
                    raise
                except Exception as exc:
                    raise PluginError(item.origin, f"optimizer failed: {type(exc).__name__}: {exc}",
                                      name) from exc
                domain.notes = dict(domain.notes, optimized=True,
                                    optimizers=list(domain.notes.get("optimizers", [])) + [name])
        return domain


    def _check_uncontested(self, domain: Domain, optimize: bool) -> None:
        """A domain that needs an item several plugins contest is not composed without it:
        the conflict (naming them all) is the error. Needed: a base the domain's operators,
        goal or instances use, an operator on one of its levels, any service or component
        (operators and cells call them by name), an optimizer where optimizing."""
        if not self.conflicts:
            return
        used = {i.base for i in domain.initial}
        for concept in list(domain.goal) + [r.concept for op in domain.operators
                                            for r in list(op.inputs) + list(op.outputs)]:
            used |= concept_bases(concept)
        for c in self.conflicts:
            if ((c.kind == "base" and c.name in used) or (c.kind == "operator" and c.key[2] in domain.levels)
                    or c.kind in ("service", "component") or (c.kind == "optimizer" and optimize)):
                raise c

    def _serves(self, op_item: Item, product_item: Item, product: str) -> bool:
        """A registered operator belongs to every domain, except one registered with
        `product=` or by a designer that registers products: that one belongs to those
        products only (another designer's steps do not enter this product's domain)."""
        named = op_item.extra.get("product")
        if named is not None:
            return named == product
        if op_item.extra.get("role") == "designer" and op_item.origin.plugin != product_item.origin.plugin:
            designers = {i.origin.plugin for i in self.items if i.kind == "product"}
            return op_item.origin.plugin not in designers
        return True


def apply_rules(operators: list[Operator], rules: list[Item]) -> list[Operator]:
    """Operators with the integrators' rules folded in (the originals stay untouched)."""
    by_op: dict[str, list[Item]] = {}
    for rule in rules:
        by_op.setdefault(rule.value[0], []).append(rule)
    out = []
    for op in operators:
        mine = [r for r in by_op.get(op.name, []) if r.extra.get("level") in (None, op.level)]
        if not mine:
            out.append(op)
            continue
        pres = [r.value[1] for r in mine if r.value[1] is not None]
        effects = [r.value[2] for r in mine if r.value[2] is not None]
        base_pre, base_impl = op.precondition, op.implementation

        def precondition(binding, state, _pres=pres, _base=base_pre):
            return (_base is None or _base(binding, state)) and all(p(binding, state) for p in _pres)

        def implementation(binding, ctx, _effects=effects, _impl=base_impl):
            from .operators import Outcome
            result = _impl(binding, ctx)
            if result is None:
                return None
            outcome = result if isinstance(result, Outcome) else Outcome(dict(result))
            for effect in _effects:
                outcome = effect(binding, outcome)
            return outcome

        ruled = replace(op, precondition=precondition, implementation=implementation)
        ruled.rules = [r.extra.get("description") or r.name for r in mine]
        out.append(ruled)
    return out


class _LazyService:
    """Creates a registered service on first use (geometry and simulation are expensive)."""

    def __init__(self, factory) -> None:
        self._factory, self._value = factory, None

    def get(self):
        if self._value is None:
            self._value = self._factory()
        return self._value


def _alternatives(name: str, names: set[str]) -> str:
    """' (did you mean X?)' or ' (installed: ...)': what a mistyped plugin name could be."""
    import difflib  # only for this message
    close = difflib.get_close_matches(name, sorted(names), n=1)
    return f" (did you mean {close[0]!r}?)" if close else f" (installed: {', '.join(sorted(names)) or 'none'})"


def _raised(exc: BaseException) -> str:
    """What a plugin raised, for its error: sys.exit() and other BaseExceptions by name too."""
    if isinstance(exc, SystemExit):
        return f"it called sys.exit({exc.code!r})"
    return f"{type(exc).__name__}: {exc}"


def _guarded(item: Item, what: str, call, *args: Any, **kwargs: Any) -> Any:
    """`call(*args, **kwargs)` for a plugin's factory: its own exceptions pass unchanged (they
    say what is wrong with the input), but a sys.exit() or another BaseException becomes a
    PluginError that names the plugin, instead of ending the command without a word."""
    try:
        return call(*args, **kwargs)
    except (Exception, KeyboardInterrupt):
        raise
    except BaseException as exc:  # noqa: BLE001 - SystemExit and the like, attributed
        raise PluginError(item.origin, f"{what} {item.name!r}: {_raised(exc)}", item.name) from None
