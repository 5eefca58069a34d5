"""Registrations of one name by several plugins: no name belongs to whoever loads first.

The kernel loads plugins in the order of their entry-point names, and that order must decide
nothing (a plugin named "aaa" would otherwise displace any other). When plugins register
the same name:

- alike, they are one item (a concept base declared the same way by every party that uses
  it; a level with the same order and limits): de-duplicated;
- differently, where the name is shared vocabulary (a concept base, a level, a named
  concept) and one declaration has more plugins behind it than any other: it stands, and a
  plugin that declares the name otherwise is rejected, named beside the plugins it disagrees
  with. One dissenter can neither change the word for the others nor take them down with it;
- differently otherwise (two products, cells, operators on one level, exporters ... of one
  name; vocabulary split evenly): the item is contested and neither registration is used.
  Both plugins keep everything else they registered; the conflict names both plugins and
  their distributions in `setplan plugins` and in the error of any command that needs the
  item, and the user keeps one by blocking the other (`-p no:NAME`, SETPLAN_PLUGINS).

Rules are the exception: several integrators' rules on one operator stack (they only
narrow it).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from .registry import Item, Origin, PluginError

VOCABULARY = ("base", "level", "concept")      # shared words: the agreed declaration stands
STACKING = ("rule",)                           # several plugins' items on one name add up


class PluginConflict(PluginError, KeyError):
    """Several plugins registered one name differently, so none of them is used. A KeyError
    too: where an item is looked up, a contested one is missing, with its reason."""

    def __init__(self, key: tuple, holders: Sequence[tuple[Origin, str]]) -> None:
        self.key, self.kind, self.name = key, key[0], key[1]
        kind, name = self.kind, self.name + "".join(f"@{k}" for k in key[2:])
        self.origins = [o for o, _ in holders]
        self.origin, self.item = self.origins[0], self.name
        by = " and by ".join(f"{o}" + (f" (as {what})" if what else "") for o, what in holders)
        advice = ("declare it alike (a plugin that only uses a base or level need not declare it), or "
                  if kind in VOCABULARY else "")
        Exception.__init__(self, f"{kind} {name!r} is registered by {by}: neither is used (no plugin takes a "
                                 f"name by load order); {advice}keep one plugin's: block the other with "
                                 f"-p no:NAME, or list the plugins to load in SETPLAN_PLUGINS")

    def __str__(self) -> str:            # KeyError's str() would quote the message
        return str(self.args[0])


def key_of(item: Item) -> tuple:
    """What one name is, per kind: an operator's name exists once per level (its twins)."""
    if item.kind == "operator":
        return (item.kind, item.name, item.value.level)
    return (item.kind, item.name)


def meaning(item: Item) -> Any:
    """What two declarations of one name must share to be one item: a base's membership and
    inheritance, a level's order and limits, a concept's set; anything else (a product's
    factory, an operator) is the same item only as the same object."""
    if item.kind == "base":
        return ("with_empty", bool(item.value.with_empty), "inherits", tuple(item.value.inherits))
    if item.kind == "level":
        return ("order", item.value, "limits", tuple(sorted((item.extra.get("limits") or {}).items())))
    if item.kind == "concept":
        return item.value
    return _Same(item.value)


class _Same:
    """Equality by identity (a callable registered twice is one item only if it is one object)."""

    __slots__ = ("value",)

    def __init__(self, value: Any) -> None:
        self.value = value

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Same) and other.value is self.value

    __hash__ = None  # type: ignore[assignment]


def describe(item: Item) -> str:
    """A declaration in a few words, for the messages ('' where its name says it all)."""
    if item.kind == "base":
        said = [f"with_empty={item.value.with_empty}"] if item.value.with_empty else []
        said += [f"inherits={tuple(item.value.inherits)}"] if item.value.inherits else []
        return ", ".join(said) or "a plain base"
    if item.kind == "level":
        limits = item.extra.get("limits") or {}
        return f"order {item.value}" + (f", limits {limits}" if limits else "")
    return ""


def own_problems(items: Sequence[Item]) -> list[str]:
    """A plugin's own double registrations: an item twice, or a vocabulary word declared
    twice differently (declaring a base twice alike is harmless)."""
    problems, seen = [], {}
    for item in items:
        key = key_of(item)
        if item.kind in STACKING:
            continue
        if key in seen and not (item.kind in VOCABULARY and _equal(meaning(seen[key]), meaning(item))):
            problems.append(f"{item.kind} {item.name!r} registered twice"
                            + (" differently" if item.kind in VOCABULARY else ""))
        seen.setdefault(key, item)
    return problems


def _equal(a: Any, b: Any) -> bool:
    try:
        return bool(a == b)
    except Exception:  # noqa: BLE001 - a concept that cannot compare itself is not the same
        return False


def _groups(regs: Sequence[Item]) -> list[list[Item]]:
    """Registrations of one name grouped by meaning (in plugin-name order, for stable messages)."""
    groups: list[list[Item]] = []
    for item in sorted(regs, key=lambda i: i.origin.plugin):
        for g in groups:
            if _equal(meaning(g[0]), meaning(item)):
                g.append(item)
                break
        else:
            groups.append([item])
    return groups


def _scopes_meet(a: Item, b: Item, products_of: Mapping[str, set[str]]) -> bool:
    """Whether two operators of one name and level can enter the same domain: each is
    scoped to a cell and to products (its `product=`, a designer's own products) or to all."""
    def products(i: Item) -> set[str] | None:
        if i.extra.get("product") is not None:
            return {i.extra["product"]}
        if i.extra.get("role") == "designer" and products_of.get(i.origin.plugin):
            return products_of[i.origin.plugin]
        return None
    ca, cb = a.extra.get("cell"), b.extra.get("cell")
    if ca is not None and cb is not None and ca != cb:
        return False
    pa, pb = products(a), products(b)
    return pa is None or pb is None or bool(pa & pb)


def _registrations(live: Mapping[str, Sequence[Item]]) -> dict[tuple, list[Item]]:
    """Each name registered by more than one plugin (a plugin's alike repeats count once)."""
    by_key: dict[tuple, dict[str, Item]] = {}
    for plugin, items in live.items():
        for item in items:
            if item.kind not in STACKING:
                by_key.setdefault(key_of(item), {}).setdefault(plugin, item)
    return {k: list(regs.values()) for k, regs in by_key.items() if len(regs) > 1}


def dissenters(live: Mapping[str, Sequence[Item]]) -> dict[str, str]:
    """{plugin: why} for every plugin that declares a vocabulary word otherwise than the one
    declaration with the most plugins behind it (none where the top is split evenly)."""
    out: dict[str, str] = {}
    for (kind, name, *_), regs in sorted(_registrations(live).items()):
        if kind not in VOCABULARY:
            continue
        groups = sorted(_groups(regs), key=len, reverse=True)
        if len(groups) < 2 or len(groups[0]) == len(groups[1]):
            continue
        agreed = groups[0]
        holders = ", ".join(f"{i.origin}" for i in agreed)
        for g in groups[1:]:
            for item in g:
                mine, theirs = describe(item), describe(agreed[0])
                out.setdefault(item.origin.plugin,
                               f"{kind} {name!r} is declared here " + (f"as {mine}" if mine else "differently")
                               + f", but by {len(agreed)} other plugin{'s' if len(agreed) > 1 else ''} "
                               + (f"as {theirs}" if theirs else "alike") + f" ({holders}): a shared word keeps "
                               f"the declaration most plugins agree on; declare it as they do, or leave its "
                               f"declaration to them")
    return out


def contested(live: Mapping[str, Sequence[Item]]) -> list[PluginConflict]:
    """The names registered differently by several live plugins that no rule settles."""
    products_of: dict[str, set[str]] = {}
    for plugin, items in live.items():
        products_of[plugin] = {i.name for i in items if i.kind == "product"}
    out = []
    for key, regs in sorted(_registrations(live).items()):
        groups = _groups(regs)
        if len(groups) < 2:
            continue                    # declared alike: one item
        if key[0] == "operator" and not any(_scopes_meet(a, b, products_of)
                                          for i, a in enumerate(regs) for b in regs[i + 1:]):
            continue                    # twins of different cells or products never meet
        out.append(PluginConflict(key, [(i.origin, describe(i)) for g in groups for i in g]))
    return out
