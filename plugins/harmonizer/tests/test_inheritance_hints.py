"""`setplan explain --domain` warns where role inheritance is likely missing: the goal asks a
role of an element whose holder has that role and nobody declared that a held element takes
it (a forgotten `inherits` otherwise only shows as a long plan)."""
from __future__ import annotations

from setplan_harmonizer import harmonize
from setplan_harmonizer.explain import explain_report
from setplan_harmonizer.harmonize import REPORT_KEY, inheritance_hints
from setplan_harmonizer.reformulation import Reformulation

from .domains import depot


def test_declared_inheritance_gives_no_hint():
    d = harmonize(depot.domain(1))
    assert d.notes[REPORT_KEY]["inheritance_hints"] == []


def test_a_missing_declaration_is_named_with_what_to_write():
    forgot = Reformulation("Crate", "items", "Item", True, True, (), ())        # no inherits
    (hint,) = inheritance_hints(depot.domain(1), [forgot])
    assert "the goal asks Item.at" in hint and "Crate.items" in hint
    assert "ArrayOf(..., inherits=('at',))" in hint
    text = explain_report({"changed": True, "goal_bases": ["Item"], "inheritance_hints": [hint]})
    assert "warning: likely missing role inheritance: the goal asks Item.at" in text
