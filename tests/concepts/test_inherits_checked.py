"""An `inherits` naming no role of the holder is a composition error (a typo would otherwise
leave an optimizer reading nothing and the plan silently long)."""
from __future__ import annotations

from setplan import ArrayOf, Composite, ConceptBase, Domain, Everything, State


def _domain(array_inherits=("at",), base_inherits=()) -> Domain:
    crate = Composite("Crate")
    truck = Composite("Truck", {"at": Everything("Place"), "cargo": ArrayOf(crate, 0, 2, inherits=array_inherits)})
    bases = {"Crate": ConceptBase("Crate", inherits=tuple(base_inherits)), "Truck": ConceptBase("Truck"),
             "Place": ConceptBase("Place")}
    return Domain("d", bases, ["L0"], [], State([]), [], concepts={"truck": truck})


def messages(d: Domain) -> list[str]:
    return [p.message for p in d.validate() if p.severity == "error"]


def test_declared_inheritance_of_real_roles_is_fine():
    assert messages(_domain()) == []
    assert messages(_domain(base_inherits=("at",))) == []


def test_an_array_inheriting_a_role_its_holder_lacks_is_an_error():
    (msg,) = messages(_domain(array_inherits=("att",)))
    assert "Truck.cargo inherits 'att'" in msg and "its roles: at, cargo" in msg


def test_a_base_inheriting_a_role_no_holder_has_is_an_error():
    (msg,) = messages(_domain(base_inherits=("where",)))
    assert "inherits 'where'" in msg and "Truck: at, cargo" in msg
