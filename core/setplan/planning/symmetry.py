"""Symmetry reduction over interchangeable instances.

Two top-level instances a and b are interchangeable in a state s when they have the same
base and the same roles except their identities (the id, and the roles a domain declares to
hold identities: a harmonized domain's `holder.id`), and none of those names occurs anywhere
else in s, in the goal, in the operators (role concepts, and the literals of preconditions,
parameter choices, implementations and rules) or in the planner's own restrictions (the
frame, the banned steps, the preferred twin). Swapping a's names with b's then maps s onto
itself, and, operators treating identities as labels (they compare, copy and look up ids;
they never test for one spelled in their code - that is the assumption, and the literals
are checked), it maps every step, successor and plan from s onto one of equal cost: the
successors via a step on a and via the same step on b reach states from which the same
plans exist, up to the renaming. So of the bindings of a state that differ only by a
permutation of interchangeable instances, one is enough: the canonical one, which binds the
members of each class of interchangeable instances in role order as the class's first ones
by id (`SearchSymmetry.canonical`). The reduced search keeps, from every state, successors
with the same optimal cost to a goal as the full one (by induction on the plan's length),
so it finds a plan iff the full search does, of the same length and cost
(tests/planning/test_search_symmetry.py checks it against the unreduced search,
exhaustively on small domains). N interchangeable crates: one `pack` successor per
refinement instead of N.

What it costs: the candidates (instances that have a twin and names nothing else mentions)
are found once, in the first state a planner searches from. Along a search, the names a
step's changed instances mention (`refs`) are added to those taken out - derived from the
parent state by what the step changed, never by walking the state. A domain where no
instance has a twin, or with a role value the reduction cannot see into (an opaque object
may name anything), pays one walk of its first state and nothing after it. Black-box
operators (solvers, simulations) are not assumed to treat names as labels: a search with one
is not reduced.
"""
from __future__ import annotations

import functools
import types
from collections.abc import Iterable, Sequence
from numbers import Number

from ..concepts import Concept, Instance
from ..concepts.instances import Pose
from ..operators import FORMULA, InputRole, Operator, OutputRole
from ..state import State

_WALK_BUDGET = 20_000        # objects a literal walk visits before it gives up (names everything)
_CACHE_SIZE = 1_000          # a mutable container larger than this is a cache, not a literal
_REFS_KEY = "setplan.symmetry-refs"


def _atoms(value, out: list) -> bool:
    """Collect the names (str atoms, nested instances' ids) a role value holds; False where
    it holds something the reduction cannot see into."""
    if type(value) is str:
        out.append(value)
        return True
    if value is None or isinstance(value, (bool, Number)):
        return True
    if type(value) is tuple:
        for v in value:
            if not _atoms(v, out):
                return False
        return True
    if isinstance(value, Instance):
        out.append(value.id)
        for _, v in value.role_items():
            if not _atoms(v, out):
                return False
        return True
    if isinstance(value, Pose):
        out.append(value.frame)
        return True
    return False


class _Candidates:
    """The instances of a planner's first state that may be interchangeable: each has a twin
    (equal up to its names) and its names occur nowhere else in that state."""

    def __init__(self, owner: dict[str, str], ids: frozenset[str], identity_roles: frozenset[str]) -> None:
        self.owner = owner                  # name -> id of the instance it names
        self.atoms = frozenset(owner)
        self.ids = ids
        self.identity_roles = identity_roles

    @classmethod
    def build(cls, state: State, identity_roles: frozenset[str]) -> _Candidates | None:
        count: dict[str, int] = {}
        names_of: dict[str, list[str]] = {}
        for inst in state:
            names = [inst.id]
            rest: list[str] = []
            for role, value in inst.role_items():
                if role in identity_roles and type(value) is str:
                    names.append(value)
                elif not _atoms(value, rest):
                    return None             # an opaque value may name any instance
            for a in names:
                count[a] = count.get(a, 0) + 1
            for a in rest:
                count[a] = count.get(a, 0) + 1
            names_of[inst.id] = names
        classes: dict[tuple, list[str]] = {}
        for inst in state:
            names = names_of[inst.id]
            if len(set(names)) == len(names) and all(count[a] == 1 for a in names):
                classes.setdefault(signature(inst, identity_roles), []).append(inst.id)
        owner: dict[str, str] = {}
        for members in classes.values():
            if len(members) > 1:
                for ident in members:
                    for a in names_of[ident]:
                        owner[a] = ident
        if not owner:
            return None
        return cls(owner, frozenset(owner[a] for a in owner), identity_roles)

    def names(self, inst: Instance) -> list[str] | None:
        """`inst`'s names where they are all its own candidate names, else None."""
        owner, ident = self.owner, inst.id
        if owner.get(ident) != ident:
            return None
        names = [ident]
        for role, value in inst.role_items():
            if role in self.identity_roles:
                if type(value) is not str or owner.get(value) != ident:
                    return None
                names.append(value)
        return names

    def mentioned(self, inst: Instance, out: set[str]) -> bool:
        """Add the candidate names `inst` mentions other than its own; False where it holds
        a value the reduction cannot see into."""
        atoms, owner, ident = self.atoms, self.owner, inst.id
        if ident in atoms and owner[ident] != ident:
            out.add(ident)
        found: list[str] = []
        for role, value in inst.role_items():
            if role in self.identity_roles and type(value) is str:
                if value in atoms and owner[value] != ident:
                    out.add(value)
            elif not _atoms(value, found):
                return False
        out.update(a for a in found if a in atoms)
        return True


def signature(inst: Instance, identity_roles: frozenset[str]) -> tuple:
    """What two interchangeable instances share: base, emptiness, every role but the
    identity roles, and which identity roles they have."""
    return (inst.base, inst.empty,
            tuple(kv for kv in inst.role_items() if kv[0] not in identity_roles),
            tuple(k for k, _ in inst.role_items() if k in identity_roles))


class Symmetry:
    """A planner's symmetry knowledge: the candidates of its first state, the literals of its
    operators (remembered per operator) and the signature of each instance seen."""

    def __init__(self, identity_roles: Iterable[str] = ()) -> None:
        self.identity_roles = frozenset(identity_roles)
        self._candidates: _Candidates | bool | None = False     # False: not looked at yet
        self._literals: dict[int, tuple[object, frozenset[str] | None]] = {}
        self._members: dict[Instance, tuple | None] = {}

    def for_search(self, start: State, operators: Sequence[Operator], goal: Sequence[Concept],
                   restrictions: Iterable[object] = (), group_of: dict | None = None) -> SearchSymmetry | None:
        """The reduction of one search, or None where it has nothing to reduce or cannot
        tell what names are used (a black box, a literal walk out of budget)."""
        if self._candidates is False:
            root = start
            while root.delta()[0] is not None:
                root = root.delta()[0]
            self._candidates = _Candidates.build(root, self.identity_roles)
        cand = self._candidates
        if cand is None or any(op.kind != FORMULA for op in operators):
            return None
        named: set[str] = set()
        for op in operators:
            lit = self._operator_literals(op)
            if lit is None:
                return None
            named |= lit
        extra = literals((tuple(goal), *restrictions))
        if extra is None:
            return None
        named |= extra
        if cand.atoms <= named:
            return None
        return SearchSymmetry(self, cand, frozenset(named & cand.atoms), group_of)

    def _operator_literals(self, op: Operator) -> frozenset[str] | None:
        hit = self._literals.get(id(op))
        if hit is None or hit[0] is not op:
            hit = self._literals[id(op)] = (op, literals(op))
        return hit[1]

    def member(self, inst: Instance, cand: _Candidates) -> tuple | None:
        """(its names, its signature) where `inst` holds only its own candidate names, else
        None; remembered per instance (instances are immutable, the candidates fixed)."""
        try:
            return self._members[inst]
        except KeyError:
            pass
        names = cand.names(inst)
        out = None if names is None else (frozenset(names), signature(inst, self.identity_roles))
        if len(self._members) > 100_000:
            self._members.clear()
        self._members[inst] = out
        return out


class SearchSymmetry:
    """One search's symmetry reduction: which members of a pool are interchangeable in a
    state, and the canonical bindings (`canonical`)."""

    def __init__(self, owner: Symmetry, cand: _Candidates, named: frozenset[str], group_of: dict | None) -> None:
        self.owner, self.cand, self.named, self.group_of = owner, cand, named, group_of
        self._classes: dict[tuple, tuple] = {}

    def refs(self, state: State) -> frozenset[str]:
        """The candidate names `state` may mention besides their own instances' identities:
        those mentioned in the first state of its chain, plus whatever a changed instance on
        the way mentioned (an over-approximation: a name once mentioned stays out)."""
        key = (_REFS_KEY, id(self.cand))
        chain = []
        t = state
        while True:
            cache = t._cache
            hit = cache.get(key) if cache is not None else None
            if hit is not None:
                refs = hit
                break
            parent, _ = t.delta()
            if parent is None:
                refs = self._whole(t)
                t.cache()[key] = refs
                break
            chain.append(t)
            t = parent
        for t in reversed(chain):
            new: set[str] = set()
            for inst in t.delta()[1].values():
                if inst is not None and not self.cand.mentioned(inst, new):
                    new = set(self.cand.atoms)
                    break
            if new - refs:
                refs = refs | new
            t.cache()[key] = refs
        return refs

    def _whole(self, state: State) -> frozenset[str]:
        out: set[str] = set()
        for inst in state:
            if not self.cand.mentioned(inst, out):
                return self.cand.atoms
        return frozenset(out)

    def _members(self, pool: list, refs: frozenset[str]) -> dict[str, tuple[tuple, int]]:
        """id -> (class, rank by id) of the pool's instances that have an interchangeable
        twin in the pool (remembered per pool and refs)."""
        key = (id(pool), id(refs))
        hit = self._classes.get(key)
        if hit is not None and hit[0] is pool and hit[1] is refs:
            return hit[2]
        cand, taken, group_of, member = self.cand, self.named, self.group_of, self.owner.member
        ids = cand.ids
        classes: dict[tuple, list[str]] = {}
        for inst in pool:
            if inst.id not in ids:
                continue
            m = member(inst, cand)
            if m is None or not (m[0].isdisjoint(refs) and m[0].isdisjoint(taken)):
                continue
            k = m[1]
            if group_of is not None:
                k = (k, group_of.get(inst.id))
            classes.setdefault(k, []).append(inst.id)
        members = {}
        for k, idents in classes.items():
            if len(idents) > 1:
                for rank, ident in enumerate(sorted(idents)):
                    members[ident] = (k, rank)
        if len(self._classes) > 4096:
            self._classes.clear()
        self._classes[key] = (pool, refs, members)
        return members

    def canonical(self, names: list[str], pools: list[list], state: State):
        """(pools, check): the pools without members no canonical binding uses, and a test
        of whole bindings where one class reaches several roles (else None); None where
        nothing in these pools is interchangeable."""
        refs = self.refs(state)
        found = [self._members(pool, refs) for pool in pools]
        if not any(found):
            return None
        reach: dict[tuple, int] = {}
        for members in found:
            for k in {k for k, _ in members.values()}:
                reach[k] = reach.get(k, 0) + 1
        shared = any(n > 1 for n in reach.values())
        out, seen = [], {}
        for pool, members in zip(pools, found):
            if members:
                # a member of rank r needs r earlier roles holding its class's first members
                pool = [i for i in pool if (m := members.get(i.id)) is None or m[1] <= seen.get(m[0], 0)]
                for k in {k for k, _ in members.values()}:
                    seen[k] = seen.get(k, 0) + 1
            out.append(pool)
        if not shared:
            return out, None
        index = {}
        for members in found:
            index.update(members)

        def check(binding) -> bool:
            used: dict[tuple, int] = {}
            for name in names:
                m = index.get(binding[name].id)
                if m is not None:
                    k, rank = m
                    if rank != used.get(k, 0):
                        return False
                    used[k] = rank + 1
            return True
        return out, check


# ---------------------------------------------------------------------- literals
def literals(obj) -> frozenset[str] | None:
    """The strings `obj` spells: concepts' values and ids, operators' role concepts and the
    constants of their functions (and of what those reach: closures, defaults, the module
    globals they name, the operator they wrap). None where the walk runs out of budget."""
    out: set[str] = set()
    seen: set[int] = set()
    todo = [obj]
    steps = 0
    while todo:
        x = todo.pop()
        steps += 1
        if steps > _WALK_BUDGET:
            return None
        if type(x) is str:
            out.add(x)
            continue
        if x is None or isinstance(x, (bool, Number, bytes, type, types.ModuleType, State)):
            continue
        if id(x) in seen:
            continue
        seen.add(id(x))
        todo.extend(_parts(x))
    return frozenset(out)


def _parts(x) -> list:
    """What a literal walk looks into from `x`. A mutable container that holds instances or
    is large is a cache of what was computed (a memo of chains), not a literal: skipped."""
    if isinstance(x, (tuple, frozenset)):
        return list(x)
    if isinstance(x, (list, set, dict)):
        items = [*x.keys(), *x.values()] if isinstance(x, dict) else list(x)
        if len(items) > _CACHE_SIZE or any(isinstance(i, Instance) for i in items):
            return []
        return items
    if isinstance(x, Instance):
        return [x.id, *(v for _, v in x.role_items())]
    if isinstance(x, Pose):
        return [x.frame]
    if isinstance(x, Operator):
        return [x.inputs, x.outputs, x.implementation, x.precondition, x.parameters, x.goal,
                x.binding_view, x.wraps]
    if isinstance(x, (InputRole, OutputRole)):
        return [x.concept]
    if isinstance(x, Concept):
        return list(vars(x).values()) if hasattr(x, "__dict__") else \
            [getattr(x, s, None) for s in getattr(type(x), "__slots__", ())]
    if isinstance(x, types.MethodType):
        return [x.__func__]
    if isinstance(x, functools.partial):
        return [x.func, x.args, x.keywords]
    if isinstance(x, types.FunctionType):
        code = x.__code__
        glob = x.__globals__
        out = [code, x.__defaults__, x.__kwdefaults__]
        out += [c.cell_contents for c in (x.__closure__ or ()) if _filled(c)]
        out += [glob[n] for n in _names(code) if n in glob]
        return out
    if isinstance(x, types.CodeType):
        return list(x.co_consts)
    return []                                # other objects: not looked into


def _names(code: types.CodeType) -> list[str]:
    out = list(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            out += _names(c)
    return out


def _filled(cell) -> bool:
    try:
        _ = cell.cell_contents
    except ValueError:
        return False
    return True
