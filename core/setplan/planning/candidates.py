"""The instances of a planner's first state that may be interchangeable (`symmetry.py`): each
has a twin (equal up to its names: id and identity roles) and its names occur nowhere else in
that state. Found once per planner; a search then judges an instance by its names' counts.
"""
from __future__ import annotations

from numbers import Number

from ..concepts import Instance
from ..concepts.instances import Pose
from ..state import State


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


class Candidates:
    """The instances of a planner's first state that may be interchangeable: each has a twin
    (equal up to its names) and its names occur nowhere else in that state."""

    def __init__(self, owner: dict[str, str], ids: frozenset[str], identity_roles: frozenset[str]) -> None:
        self.owner = owner                  # name -> id of the instance it names
        self.atoms = frozenset(owner)
        self.ids = ids
        self.identity_roles = identity_roles

    @classmethod
    def build(cls, state: State, identity_roles: frozenset[str]) -> Candidates | None:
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
        """`inst`'s names (id, identity roles' values) where all are tracked names, else None
        (an untracked name's occurrences are not counted)."""
        atoms, ident = self.atoms, inst.id
        if ident not in atoms:
            return None
        names = [ident]
        for role, value in inst.role_items():
            if role in self.identity_roles:
                if type(value) is not str or value not in atoms:
                    return None
                names.append(value)
        return names

    def occurrences(self, inst: Instance) -> tuple[str, ...] | None:
        """The tracked names `inst` holds anywhere (its id, its roles, nested instances),
        once per occurrence; None where it holds a value the reduction cannot see into."""
        found = [inst.id]
        for _, value in inst.role_items():
            if not _atoms(value, found):
                return None
        atoms = self.atoms
        return tuple(a for a in found if a in atoms)


def signature(inst: Instance, identity_roles: frozenset[str]) -> tuple:
    """What two interchangeable instances share: base, emptiness, every role but the
    identity roles, and which identity roles they have."""
    return (inst.base, inst.empty,
            tuple(kv for kv in inst.role_items() if kv[0] not in identity_roles),
            tuple(k for k, _ in inst.role_items() if k in identity_roles))
