"""The isomorphism between holder-centric and element-centric instances and states.

A holder H whose role j holds element E becomes E (same id) with E's roles plus
`holder.<r>` for H's other roles and `holder.id/base/role/index`; an empty array becomes the
∅ element `∅.<H.id>.<j>`. Back-translation groups by `holder.id`, ordered by `holder.index`,
and is exact, so plans and goals can always be judged in the original representation.
"""
from __future__ import annotations

from collections import OrderedDict
from typing import Iterable, Sequence

from setplan.concepts import Instance
from setplan.state import State

from .analysis import HOLDER_PREFIX, Reformulation, translatable

HOLDER = HOLDER_PREFIX
H_ID, H_BASE, H_ROLE, H_INDEX = (HOLDER + k for k in ("id", "base", "role", "index"))
_META = {H_ID, H_BASE, H_ROLE, H_INDEX}


class NotTranslatable(ValueError):
    """A holder-base instance that the chosen reformulation cannot re-express."""


class Translator:
    def __init__(self, reformulations: Sequence[Reformulation], cache_size: int = 4096) -> None:
        self.reformulations = list(reformulations)
        self.by_holder = {r.holder_base: r for r in self.reformulations}
        self.by_key = {(r.holder_base, r.role): r for r in self.reformulations}
        self.holder_bases = set(self.by_holder)
        self.element_bases = {r.element_base for r in self.reformulations}
        self._cache: OrderedDict[int, tuple[State, State]] = OrderedDict()
        self._cache_size = cache_size

    # ------------------------------------------------------------------ instances
    def forward_instance(self, inst: Instance) -> tuple[Instance, ...]:
        """One original top-level instance as its harmonized instances."""
        ref = self.by_holder.get(inst.base)
        if ref is None:
            return (inst,)
        if not translatable(inst, ref):
            raise NotTranslatable(f"{inst!r} cannot be re-expressed over {ref.element_base!r}")
        common = {HOLDER + r: v for r, v in inst.role_items() if r != ref.role}
        common.update({H_ID: inst.id, H_BASE: inst.base, H_ROLE: ref.role})
        value = inst[ref.role]
        elems = value if ref.array else (value,)
        if not elems:
            return (Instance(ref.element_base, ref.empty_id(inst.id), {**common, H_INDEX: 0}, empty=True),)
        return tuple(Instance(e.base, e.id, {**e.roles, **common, H_INDEX: k}, e.empty)
                     for k, e in enumerate(elems))

    @staticmethod
    def holder_id(inst: Instance) -> str | None:
        return inst.get(H_ID) if inst.has(H_ID) else None

    def is_held(self, inst: Instance) -> bool:
        return inst.has(H_ID)

    def is_canonical(self, inst: Instance, holder_base: str | None = None) -> bool:
        """The one instance per holder that stands for it in a binding (∅ or index 0)."""
        if not inst.has(H_ID) or (holder_base is not None and inst.get(H_BASE) != holder_base):
            return False
        return inst.empty or inst.get(H_INDEX) == 0

    def back_group(self, group: Iterable[Instance]) -> Instance:
        """The holder that a group of harmonized instances (one holder.id) stands for."""
        members = sorted(group, key=lambda i: i[H_INDEX])
        first = members[0]
        ref = self.by_key[(first[H_BASE], first[H_ROLE])]
        common = {k: v for k, v in first.role_items() if k.startswith(HOLDER) and k not in _META}
        for m in members[1:]:
            mine = {k: v for k, v in m.role_items() if k.startswith(HOLDER) and k not in _META}
            if mine != common or m[H_ID] != first[H_ID]:
                raise ValueError(f"inconsistent holder roles in group of {first[H_ID]!r}")
        roles = {k[len(HOLDER):]: v for k, v in common.items()}
        if first.empty:
            if len(members) != 1:
                raise ValueError(f"∅ element of {first[H_ID]!r} has siblings")
            roles[ref.role] = ()
        else:
            elems = tuple(self.strip(m) for m in members)
            roles[ref.role] = elems if ref.array else elems[0]
            if not ref.array and len(elems) != 1:
                raise ValueError(f"direct role of {first[H_ID]!r} holds {len(elems)} elements")
        return Instance(ref.holder_base, first[H_ID], roles)

    @staticmethod
    def strip(inst: Instance) -> Instance:
        """A held element without its holder roles: the element as nested in its holder."""
        return Instance(inst.base, inst.id, {k: v for k, v in inst.role_items()
                                             if not k.startswith(HOLDER)}, inst.empty)

    def back_instances(self, instances: Iterable[Instance]) -> list[Instance]:
        """Harmonized instances as original ones (groups collapse into their holders)."""
        out: list[Instance] = []
        groups: dict[str, list[Instance]] = {}
        for inst in instances:
            if inst.has(H_ID):
                if inst[H_ID] not in groups:
                    groups[inst[H_ID]] = []
                    out.append(inst[H_ID])          # placeholder keeps the order
                groups[inst[H_ID]].append(inst)
            else:
                out.append(inst)
        return [self.back_group(groups[x]) if isinstance(x, str) else x for x in out]

    # ------------------------------------------------------------------ states
    def forward_state(self, state: State) -> State:
        return State([t for inst in state for t in self.forward_instance(inst)])

    def back_state(self, state: State) -> State:
        # keyed by object identity (the entry keeps the state alive, so ids are not reused):
        # comparing whole states on every lookup cost more than translating them
        hit = self._cache.get(id(state))
        if hit is not None and hit[0] is state:
            self._cache.move_to_end(id(state))
            return hit[1]
        result = State(self.back_instances(state))
        self._cache[id(state)] = (state, result)
        if len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return result

    def group(self, state: State, holder_id: str) -> list[Instance]:
        """Every harmonized instance in `state` that belongs to the holder `holder_id`."""
        out = []
        for base in self.element_bases:
            out.extend(i for i in state.of_base(base) if i.get(H_ID) == holder_id and i.has(H_ID))
        return out
