"""Supplier plugin: a packing arm that packs parcels into crates and unpacks them.

Robot-centric: a packed parcel is part of its crate (`contents`). The arm only reads its
own position (an input role with `consumed=False`): packing does not change the arm.
"""
from __future__ import annotations

import setplan
from setplan import (
    ArrayOf,
    Composite,
    Everything,
    InputRole,
    Instance,
    Operator,
    OutputRole,
)

CAPACITY = 1
ANYWHERE = Everything("Symbol")
ARM = Composite("Arm", {"at": ANYWHERE}, name="packing arm")
PARCEL = Composite("Parcel", {"at": ANYWHERE}, name="parcel")
CRATE = Composite("Crate", {"at": ANYWHERE, "contents": ArrayOf(PARCEL, 0, CAPACITY)},
                  name="crate")
FULL = Composite("Crate", {"at": ANYWHERE, "contents": ArrayOf(PARCEL, 1, CAPACITY)},
                 name="crate with parcels")


def _can_pack(binding, state):
    arm, crate, parcel = binding["arm"], binding["crate"], binding["parcel"]
    return (arm["at"] == crate["at"] == parcel["at"]
            and len(crate["contents"]) < CAPACITY)


def _pack(binding, ctx):
    crate, parcel = binding["crate"], binding["parcel"]
    return {"crate": crate.with_roles(contents=crate["contents"] + (parcel.with_roles(at="packed"),))}


def _can_unpack(binding, state):
    return binding["arm"]["at"] == binding["crate"]["at"]


def _parcels_inside(binding, state):
    return [{"parcel": parcel.id} for parcel in binding["crate"]["contents"]]


def _unpack(binding, ctx):
    crate = binding["crate"]
    parcel = next(p for p in crate["contents"] if p.id == ctx.params["parcel"])
    rest = tuple(p for p in crate["contents"] if p.id != parcel.id)
    return {"crate": crate.with_roles(contents=rest), "parcel": parcel.with_roles(at=crate["at"])}


OPERATORS = (
    Operator("pack", "L1",
             (InputRole("arm", ARM, consumed=False), InputRole("crate", CRATE), InputRole("parcel", PARCEL)),
             (OutputRole("crate", FULL),), _pack, precondition=_can_pack,
             description="put a parcel into a crate next to the arm"),
    Operator("unpack", "L1", (InputRole("arm", ARM, consumed=False), InputRole("crate", FULL)),
             (OutputRole("crate", CRATE), OutputRole("parcel", PARCEL)), _unpack,
             precondition=_can_unpack, parameters=_parcels_inside,
             description="take a parcel out of a crate next to the arm"),
)


def packing_arm(id: str = "arm1", at: str = "dock") -> list[Instance]:
    """Component factory: one packing arm standing at a place."""
    return [Instance("Arm", id, {"at": at})]


def crates(count: int = 1, at: str = "dock") -> list[Instance]:
    """Component factory: empty crates c1..cN."""
    return [Instance("Crate", f"c{k}", {"at": at, "contents": ()}) for k in range(1, count + 1)]


@setplan.hookimpl
def setplan_supplier_register(register):
    register.base("Arm", "packing arms")
    register.base("Crate", "crates")
    register.base("Parcel", "parcels")
    for operator in OPERATORS:
        register.operator(operator)
    register.component("packing-arm", packing_arm, description="a packing arm at a place")
    register.component("crate", crates, description="empty crates")
