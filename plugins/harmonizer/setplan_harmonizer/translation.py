"""The isomorphism between holder-centric and element-centric instances and states.

A holder H whose reformulated role j holds element E becomes E (same id) with E's roles plus
`holder.<r>` for H's roles that are not reformulated and `holder.id/base/role/index`; an
empty array becomes the ∅ element `∅.<H.id>.<j>`. Chains translate outermost first: a
holder nested in another already carries `holder.*` roles, which its own elements receive
as `holder.holder.*`, so an element's roles name its whole chain of holders.

Inherited roles (`inherits` of the reformulation): E's role r reads H's r (H as already
translated, so the value comes down the whole chain); E's own value is kept in
`holder.own` and restored on the way back. Back-translation collapses the deepest groups
first (grouped by `holder.id`, ordered by role and `holder.index`) and is exact.
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence

from setplan.concepts import Instance
from setplan.state import State

from .reformulation import HOLDER_PREFIX, Reformulation

HOLDER = HOLDER_PREFIX
H_ID, H_BASE, H_ROLE, H_INDEX, H_OWN = (HOLDER + k for k in ("id", "base", "role", "index", "own"))
_META = {H_ID, H_BASE, H_ROLE, H_INDEX, H_OWN}


class NotTranslatable(ValueError):
    """A holder-base instance that the chosen reformulations cannot re-express."""


_CHAINS: dict[Instance, tuple] = {}


def chain(inst: Instance) -> tuple[tuple[str, str, str, int], ...]:
    """(holder id, base, role, index) from the innermost holder outwards (memoized: search
    asks for the same instances' chains over and over)."""
    hit = _CHAINS.get(inst)
    if hit is not None:
        return hit
    roles = inst.roles
    out, prefix = [], HOLDER
    while prefix + "id" in roles:
        out.append((roles[prefix + "id"], roles[prefix + "base"], roles[prefix + "role"],
                    roles[prefix + "index"]))
        prefix = HOLDER + prefix
    if len(_CHAINS) > 200_000:
        _CHAINS.clear()
    result = _CHAINS[inst] = tuple(out)
    return result


def _outermost(inst: Instance) -> str:
    """The id of the original top-level instance a harmonized one is part of."""
    return chain(inst)[-1][0] if H_ID in inst.roles else inst.id


def depth(inst: Instance) -> int:
    """How many holders an element of the harmonized domain is nested in."""
    return len(chain(inst)) if H_ID in inst.roles else 0


class Translator:
    def __init__(self, reformulations: Sequence[Reformulation]) -> None:
        self.reformulations = list(reformulations)
        self.roles_of: dict[str, list[Reformulation]] = {}
        for r in sorted(self.reformulations, key=lambda r: (r.holder_base, r.role)):
            self.roles_of.setdefault(r.holder_base, []).append(r)
        # the first reformulation of each holder base: kept for callers that expect one
        self.by_holder = {hb: refs[0] for hb, refs in self.roles_of.items()}
        self.by_key = {(r.holder_base, r.role): r for r in self.reformulations}
        self.holder_bases = set(self.roles_of)
        self.element_bases = {r.target for r in self.reformulations}
        self._fwd: dict[Instance, tuple[Instance, ...]] = {}      # holder -> its images
        self._back: dict[tuple[Instance, ...], Instance] = {}     # a group -> its holder
        self._stands: dict[tuple[Instance, str], str | None] = {}  # (instance, holder base) -> holder id

    def first_role(self, holder_base: str) -> str:
        return self.roles_of[holder_base][0].role

    # ------------------------------------------------------------------ forward
    def forward_instance(self, inst: Instance) -> tuple[Instance, ...]:
        """One original top-level instance as its harmonized instances."""
        if inst.base not in self.holder_bases:
            return (inst,)
        hit = self._fwd.get(inst)
        if hit is None:
            self._check_original(inst)
            hit = self._fwd[inst] = self._forward(inst)
            if len(self._fwd) > 50_000:
                self._fwd.clear()
        return hit

    def _check_original(self, inst: Instance) -> None:
        if any(r.startswith(HOLDER) for r in inst.roles):
            raise NotTranslatable(f"{inst!r} already has {HOLDER}* roles")
        for ref in self.roles_of.get(inst.base, ()):
            if inst.empty or not inst.has(ref.role):
                raise NotTranslatable(f"{inst.base}:{inst.id} has no role {ref.role!r}")
            value = inst[ref.role]
            elems = value if ref.array else (value,)
            if not isinstance(elems, tuple) or (not elems and not ref.may_be_empty):
                raise NotTranslatable(f"{inst.base}:{inst.id}.{ref.role} = {value!r} cannot be "
                                      f"re-expressed over {ref.target!r}")
            for e in elems:
                if not isinstance(e, Instance) or e.base != ref.element_base or e.empty:
                    raise NotTranslatable(f"{inst.base}:{inst.id}.{ref.role} holds {e!r}, not an "
                                          f"instance of {ref.element_base!r}")
                if e.base in self.holder_bases:
                    self._check_original(e)
                elif any(r.startswith(HOLDER) for r in e.roles):
                    raise NotTranslatable(f"{e!r} already has {HOLDER}* roles")

    def _forward(self, inst: Instance) -> tuple[Instance, ...]:
        refs = self.roles_of.get(inst.base)
        if not refs:
            return (inst,)
        taken = {r.role for r in refs}
        common = {HOLDER + r: v for r, v in inst.role_items() if r not in taken}
        common.update({H_ID: inst.id, H_BASE: inst.base})
        out: list[Instance] = []
        for ref in refs:
            value = inst[ref.role]
            elems = value if ref.array else (value,)
            meta = dict(common, **{H_ROLE: ref.role})
            if not elems:
                out.append(Instance(ref.target, ref.empty_id(inst.id), dict(meta, **{H_INDEX: 0}), empty=True))
                continue
            for k, e in enumerate(elems):
                roles = dict(e.role_items())
                own = tuple((r, roles[r]) for r in ref.inherits if inst.has(r) and r in roles)
                for r in ref.inherits:
                    if inst.has(r):
                        roles[r] = inst[r]
                roles.update(meta)
                roles[H_INDEX] = k
                if own:
                    roles[H_OWN] = own
                out.extend(self._forward(Instance(e.base, e.id, roles, e.empty)))
        return tuple(out)

    def forward_state(self, state: State) -> State:
        return State([t for inst in state for t in self.forward_instance(inst)])

    # ------------------------------------------------------------------ views
    @staticmethod
    def holder_id(inst: Instance) -> str | None:
        return inst.get(H_ID) if inst.has(H_ID) else None

    def is_held(self, inst: Instance) -> bool:
        return inst.has(H_ID)

    def stands_for(self, inst: Instance, holder_base: str) -> str | None:
        """The id of the holder of `holder_base` that `inst` represents in a binding: `inst`
        must be its canonical instance (first role, index 0, at every level up to it)."""
        key = (inst, holder_base)
        try:
            return self._stands[key]
        except KeyError:
            pass
        found = None
        for hid, base, role, index in chain(inst):
            if index != 0 or role != self.first_role(base):
                break
            if base == holder_base:
                found = hid
                break
        if len(self._stands) > 50_000:
            self._stands.clear()
        self._stands[key] = found
        return found

    def as_element(self, inst: Instance) -> Instance:
        """A held element as a level that does not model holders sees it: its own roles,
        with inherited roles read from its holder."""
        return Instance(inst.base, inst.id, {k: v for k, v in inst.role_items()
                                             if not k.startswith(HOLDER)}, inst.empty)

    def strip(self, inst: Instance) -> Instance:
        """A held element as nested in its holder: no holder roles, own values restored."""
        roles = {k: v for k, v in inst.role_items() if not k.startswith(HOLDER)}
        ref = self.by_key.get((inst.get(H_BASE), inst.get(H_ROLE)))
        if ref is not None:
            for r in ref.inherits:
                if inst.has(HOLDER + r):
                    roles.pop(r, None)
            roles.update(dict(inst.get(H_OWN, ())))
        return Instance(inst.base, inst.id, roles, inst.empty)

    # ------------------------------------------------------------------ back
    def back_group(self, group: Iterable[Instance]) -> Instance:
        """The holder that a group of harmonized instances (one holder.id) stands for."""
        members = tuple(group)
        hit = self._back.get(members)
        if hit is None:
            hit = self._back_group(members)
            if len(self._back) > 50_000:
                self._back.clear()
            self._back[members] = hit
        return hit

    def _back_group(self, members: tuple[Instance, ...]) -> Instance:
        first = members[0]
        hid, hbase = first[H_ID], first[H_BASE]
        common = {k: v for k, v in first.role_items() if k.startswith(HOLDER) and k not in _META}
        for m in members[1:]:
            mine = {k: v for k, v in m.role_items() if k.startswith(HOLDER) and k not in _META}
            if mine != common or m[H_ID] != hid or m[H_BASE] != hbase:
                raise ValueError(f"inconsistent holder roles in group of {hid!r}")
        roles = {k[len(HOLDER):]: v for k, v in common.items()}
        refs = self.roles_of.get(hbase)
        if refs is None:
            raise ValueError(f"group of {hid!r}: {hbase!r} is not a reformulated holder base")
        for ref in refs:
            part = sorted((m for m in members if m[H_ROLE] == ref.role), key=lambda m: m[H_INDEX])
            if not part:
                raise ValueError(f"group of {hid!r} has no instance for role {ref.role!r}")
            if part[0].empty:
                if len(part) != 1:
                    raise ValueError(f"∅ element of {hid!r}.{ref.role} has siblings")
                roles[ref.role] = ()
                continue
            elems = tuple(self.strip(m) for m in part)
            if not ref.array and len(elems) != 1:
                raise ValueError(f"direct role {hid!r}.{ref.role} holds {len(elems)} elements")
            roles[ref.role] = elems if ref.array else elems[0]
        return Instance(hbase, hid, roles)

    def back_instances(self, instances: Iterable[Instance]) -> list[Instance]:
        """Harmonized instances as original ones (groups collapse into their holders,
        deepest first, so a holder nested in another collapses before its own holder)."""
        items: list = list(instances)
        while True:
            top = max((depth(i) for i in items), default=0)
            if top == 0:
                return items
            groups: dict[str, list[Instance]] = {}
            out: list = []
            for inst in items:
                if depth(inst) == top:
                    hid = inst[H_ID]
                    if hid not in groups:
                        groups[hid] = []
                        out.append(hid)           # placeholder keeps the order
                    groups[hid].append(inst)
                else:
                    out.append(inst)
            items = [self.back_group(groups[x]) if isinstance(x, str) else x for x in out]

    def back_state(self, state: State) -> State:
        """`state` in the original domain, memoized on the state (`State.cache()`).

        A state made from its parent by a step is translated from the parent's translation:
        only the top-level groups (a holder and everything nested in it, or a free instance)
        that the step touched are collapsed again, so the cost follows the change, not the
        state's size; the result is itself a `replaced` child of the parent's translation,
        so what is derived from original states can be derived incrementally too."""
        cache = state.cache()
        hit = cache.get(self)
        if hit is not None:
            return hit[0]
        entry = None
        parent, changed = state.delta()
        if parent is not None:
            before = parent.cache().get(self)
            if before is not None:
                entry = self._derived(state, parent, changed, before)
        if entry is None:
            entry = self._whole(state)
        cache[self] = entry
        return entry[0]

    def _whole(self, state: State) -> tuple[State, dict[str, tuple[str, ...]]]:
        """The translation of a whole state, and its held groups: the id of each original
        top-level instance that holds something -> the ids of the harmonized instances it
        collapses from (a free instance is its own group and is not listed: the map stays
        as small as what is held, so a child copies it cheaply)."""
        groups: dict[str, list[str]] = {}
        for inst in state:
            if H_ID in inst.roles:
                groups.setdefault(_outermost(inst), []).append(inst.id)
        return State(self.back_instances(state)), {k: tuple(v) for k, v in groups.items()}

    def _derived(self, state: State, parent: State, changed, before) -> tuple | None:
        """The translation of `state` from its parent's (`before`), or None where the change
        does not collapse group by group (the whole translation then decides, or raises)."""
        parent_back, parent_groups = before
        local: dict[str, tuple[str, ...]] = {}

        def members(key: str) -> tuple[str, ...]:
            if key in local:
                return local[key]
            held = parent_groups.get(key)
            if held is not None:
                return held
            free = parent.get(key)
            return (key,) if free is not None and H_ID not in free.roles else ()

        for ident, new in changed.items():
            old = parent.get(ident)
            if old is not None:
                key = _outermost(old)
                local[key] = tuple(i for i in members(key) if i != ident)
            if new is not None:
                key = _outermost(new)
                local[key] = members(key) + (ident,)
        removed: list[str] = []
        added: list[Instance] = []
        groups = None
        for key in sorted(local):
            ids = tuple(sorted(local[key]))                 # the whole translation's order
            members_now = [state[i] for i in ids]
            free = len(members_now) == 1 and H_ID not in members_now[0].roles
            if groups is None and (key in parent_groups or (ids and not free)):
                groups = dict(parent_groups)                # copied only where a held group changed
            if groups is not None:
                if ids and not free:
                    groups[key] = ids
                else:
                    groups.pop(key, None)
            if not ids:
                removed.append(key)
                continue
            back = members_now if free else self.back_instances(members_now)
            if len(back) != 1 or back[0].id != key:
                return None
            added.append(back[0])
        return parent_back.replaced(removed, added), parent_groups if groups is None else groups

    def group(self, state: State, holder_id: str) -> list[Instance]:
        """Every harmonized instance in `state` nested (at any depth) in `holder_id`."""
        return list(self._group_index(state).get(holder_id, ()))

    def _group_index(self, state: State, depth: int = 0) -> dict[str, tuple[Instance, ...]]:
        """holder id -> its nested instances (ordered by base, then id), remembered on the
        state and derived from the parent's by what the step changed: the index is as large
        as what is held, and building it anew walks every instance of the element bases."""
        cache = state.cache()
        key = (self, "group")
        index = cache.get(key)
        if index is not None:
            return index
        parent, changed = state.delta()
        if parent is not None and depth < 16:
            before = self._group_index(parent, depth + 1)
            touched: dict[str, list[Instance]] = {}
            for ident, new in changed.items():
                for inst in (parent.get(ident), new):
                    if inst is not None and inst.base in self.element_bases and H_ID in inst.roles:
                        for link in chain(inst):
                            touched.setdefault(link[0], [])
            if touched:
                index = dict(before)
                for hid in touched:
                    kept = [i for i in index.get(hid, ()) if i.id not in changed]
                    index[hid] = kept
                for new in changed.values():
                    if new is not None and new.base in self.element_bases and H_ID in new.roles:
                        for link in chain(new):
                            index[link[0]].append(new)
                order = {b: k for k, b in enumerate(sorted(self.element_bases))}
                for hid in touched:
                    members = sorted(index[hid], key=lambda i: (order[i.base], i.id))
                    if members:
                        index[hid] = tuple(members)
                    else:
                        del index[hid]
            else:
                index = before
        else:
            built: dict[str, list[Instance]] = {}
            for base in sorted(self.element_bases):
                for inst in state.of_base(base):
                    if H_ID in inst.roles:
                        for link in chain(inst):
                            built.setdefault(link[0], []).append(inst)
            index = {k: tuple(v) for k, v in built.items()}
        cache[key] = index
        return index
