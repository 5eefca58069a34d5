"""Concept bases, the Concept interface and the more-detailed-than relation.

A concept is a subset of a concept base; "more detailed than" is set inclusion, and it is
false across different bases (paper, section 3.1). Every kind decides inclusion exactly;
where a kind cannot decide (an unusual pairing of custom kinds) it raises
`UndecidableInclusion` instead of guessing, and the refinement check reports such a pair as
"undecidable", never as a violated condition. A False is always a proof: a sampled
counterexample counts only once it is verified to be a member.

Membership respects the base (`admits`): the value bases Bool, Integer, Real, Symbol, Vector,
Pose and Array[X] hold values of their type (True is no Integer, 1.5 no Integer, "hello" no
Real) plus None, a value base's "no value yet"; every other base holds the instances whose
base it is.
"""
from __future__ import annotations

import sys
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np


class UndecidableInclusion(Exception):
    """Raised when a kind cannot decide whether one concept is included in another."""


# Value bases: what their members are. Every other base holds instances of that base.
# None is every value base's "no value yet" (a role not filled yet, e.g. a part not yet joined).
# numpy's scalars count as numbers and booleans too. Only a loaded numpy can have made one, so
# the checks look numpy up in sys.modules instead of importing it: a discrete model's start-up
# does not pay for numpy.
def _numpy_is(v: Any, kind: str) -> bool:
    """Is `v` an instance of numpy's scalar type `kind` (False while numpy is not loaded)?"""
    np_ = sys.modules.get("numpy")
    return np_ is not None and isinstance(v, getattr(np_, kind, ()))


def _is_int(v: Any) -> bool:
    if isinstance(v, int):
        return not isinstance(v, bool)
    return _numpy_is(v, "integer")


def _is_real(v: Any) -> bool:
    return _is_int(v) or isinstance(v, float) or _numpy_is(v, "floating")


_PLAIN_REALS = frozenset({int, float})


def _all_real(values: tuple | list) -> bool:
    """Are all elements reals? Plain ints and floats (the usual case) are told by their types
    at C speed: a state's vectors (an instance's filled slots) grow with the plan."""
    return {*map(type, values)} <= _PLAIN_REALS or all(_is_real(x) for x in values)


def _is_bool(v: Any) -> bool:
    return isinstance(v, bool) or _numpy_is(v, "bool_")


def _is_pose(v: Any) -> bool:
    from .instances import Pose
    return isinstance(v, Pose)


VALUE_BASES: dict[str, Any] = {
    "Bool": _is_bool,
    "Integer": _is_int,
    "Real": _is_real,
    "Symbol": lambda v: isinstance(v, str),
    "Vector": lambda v: isinstance(v, (tuple, list)) and _all_real(v),
    "Pose": _is_pose,
}
ARRAY_PREFIX = "Array["


def is_value_base(base: str) -> bool:
    return base in VALUE_BASES or base.startswith(ARRAY_PREFIX)


def admits(base: str, value: Any) -> bool:
    """Is `value` an element of the base `base` at all (before any concept narrows it)?
    Value bases check the value's type; an array base checks each element; any other base
    holds the instances whose base it is."""
    if base.startswith(ARRAY_PREFIX) and base.endswith("]"):
        inner = base[len(ARRAY_PREFIX):-1]
        return value is None or (isinstance(value, tuple) and all(admits(inner, v) for v in value))
    check = VALUE_BASES.get(base)
    if check is not None:
        return value is None or bool(check(value))
    from .instances import Instance
    return isinstance(value, Instance) and value.base == base


@dataclass(frozen=True)
class ConceptBase:
    """A named universe of instances (Object, Manipulator, Pose, ...).

    `with_empty` is the extension B* = B ∪ {∅}: the base then also holds "no object"
    elements. All concepts over one base form one concept class. `inherits` names roles an
    element of this base takes from whatever holds it while it is held (("at",): a held
    element is where its holder is); optimizers read it, membership does not.
    """

    name: str
    description: str = ""
    with_empty: bool = False
    inherits: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if isinstance(self.inherits, str):
            raise TypeError(f"ConceptBase {self.name!r}: inherits takes a tuple of role names")
        object.__setattr__(self, "inherits", tuple(self.inherits))

    def extended(self) -> ConceptBase:
        return ConceptBase(self.name, self.description, True, self.inherits)


class Concept(ABC):
    """A subset of the concept base named `base`.

    Subclasses decide membership (`contains`) and inclusion (`_included_in`). They may also
    offer `sample(rng)` so that property tests can check inclusion against membership.
    """

    base: str

    @abstractmethod
    def contains(self, value: Any) -> bool:
        """Is `value` an element of this set?"""

    def is_empty_set(self) -> bool:
        """Is this the empty subset? (Then it is included in every concept of its base.)"""
        return False

    def _included_in(self, other: Concept) -> bool | None:
        """Decide self ⊆ other, or return None when this kind does not know `other`'s kind."""
        return None

    def _includes(self, other: Concept) -> bool | None:
        """Decide other ⊆ self from the superset's side, or None when unknown."""
        return None

    def sample(self, rng: np.random.Generator) -> Any:
        raise NotImplementedError(f"{type(self).__name__} cannot sample")

    def describe(self) -> str:
        return repr(self)

    def more_detailed(self, other: Concept) -> bool:
        return more_detailed(self, other)


def more_detailed(a: Concept, b: Concept) -> bool:
    """The partial order M_Γ: True iff a ⊆ b and both have the same concept base."""
    if a is b:
        return True
    if a.base != b.base:
        return False
    if a.is_empty_set():
        return True
    verdict = a._included_in(b)
    if verdict is None:
        verdict = b._includes(a)
    if verdict is None:
        raise UndecidableInclusion(
            f"cannot decide whether {type(a).__name__} {a.describe()} ⊆ "
            f"{type(b).__name__} {b.describe()}")
    return verdict


def same_set(a: Concept, b: Concept) -> bool:
    """Set equality: inclusion both ways."""
    return more_detailed(a, b) and more_detailed(b, a)
