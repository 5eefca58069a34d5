"""Test domain (c): the goal is vehicle-centric, so its base (Vehicle) is never nested.

Vehicles hold parcels, but no concept over another base holds a Vehicle: harmonizing must
change nothing.
"""
from __future__ import annotations

from setplan import (
    ArrayOf,
    Composite,
    ConceptBase,
    Domain,
    FiniteSet,
    InputRole,
    Operator,
    OutputRole,
)

from . import courier


def _collect_ok(b, state):
    return len(b["v"]["cargo"]) < 2


def _collect(b, ctx):
    v = b["v"]
    return {"v": v.with_roles(cargo=v["cargo"] + (b["p"].with_roles(at="aboard"),))}


def _home(b, ctx):
    return {"v": b["v"].with_roles(at="D")}


def l0_operators() -> list[Operator]:
    return [
        Operator("collect", "L0", (InputRole("v", courier.VEHICLE), InputRole("p", courier.PARCEL)),
                 (OutputRole("v", courier.LOADED),), _collect, precondition=_collect_ok),
        Operator("return_home", "L0", (InputRole("v", courier.LOADED),),
                 (OutputRole("v", Composite("Vehicle", {"at": FiniteSet("Symbol", ["D"]),
                                                        "cargo": ArrayOf(courier.PARCEL, 1, 2)})),),
                 _home),
    ]


def domain() -> Domain:
    goal = [Composite("Vehicle", {"at": FiniteSet("Symbol", ["D"]),
                                  "cargo": ArrayOf(Composite("Parcel", ids={"p1", "p2"}), 2, 2)},
                      ids={"v"})]
    return Domain(name="fleet",
                  bases={"Parcel": ConceptBase("Parcel"), "Vehicle": ConceptBase("Vehicle")},
                  levels=["L0", "L1"], operators=l0_operators() + courier.l1_operators(),
                  initial=courier.initial(2), goal=goal)
