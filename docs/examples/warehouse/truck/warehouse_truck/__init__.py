"""Supplier plugin: a truck that drives between the site's places and carries crates.

Robot-centric: a loaded crate is part of the truck (`cargo`), not a free object. The
truck does not know the site; it drives to any `Place` instance the cell puts in the state.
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
CRATE = Composite("Crate", {"at": ANYWHERE}, name="crate")
TRUCK = Composite("Truck", {"at": ANYWHERE, "cargo": ArrayOf(CRATE, 0, CAPACITY)},
                  name="truck")
LOADED = Composite("Truck", {"at": ANYWHERE, "cargo": ArrayOf(CRATE, 1, CAPACITY)},
                   name="loaded truck")


def _drive(binding, ctx):
    return {"truck": binding["truck"].with_roles(at=ctx.params["to"])}


def _destinations(binding, state):
    """Parameter choices: every other place of the site."""
    here = binding["truck"]["at"]
    return [{"to": place.id} for place in state.of_base("Place") if place.id != here]


def _can_load(binding, state):
    truck, crate = binding["truck"], binding["crate"]
    return crate["at"] == truck["at"] and len(truck["cargo"]) < CAPACITY


def _load(binding, ctx):
    truck, crate = binding["truck"], binding["crate"]
    return {"truck": truck.with_roles(cargo=truck["cargo"] + (crate.with_roles(at="aboard"),))}


def _crates_aboard(binding, state):
    return [{"crate": crate.id} for crate in binding["truck"]["cargo"]]


def _unload(binding, ctx):
    truck = binding["truck"]
    crate = next(c for c in truck["cargo"] if c.id == ctx.params["crate"])
    rest = tuple(c for c in truck["cargo"] if c.id != crate.id)
    return {"truck": truck.with_roles(cargo=rest), "crate": crate.with_roles(at=truck["at"])}


OPERATORS = (
    Operator("drive", "L1", (InputRole("truck", TRUCK),), (OutputRole("truck", TRUCK),), _drive,
             parameters=_destinations, cost=1.0, description="drive to another place"),
    Operator("load-crate", "L1", (InputRole("truck", TRUCK), InputRole("crate", CRATE)),
             (OutputRole("truck", LOADED),), _load, precondition=_can_load,
             description="lift a crate standing next to the truck aboard"),
    Operator("unload-crate", "L1", (InputRole("truck", LOADED),),
             (OutputRole("truck", TRUCK), OutputRole("crate", CRATE)), _unload,
             parameters=_crates_aboard, description="set a crate down where the truck is"),
)


def truck(id: str = "truck1", at: str = "dock") -> list[Instance]:
    """Component factory: one empty truck."""
    return [Instance("Truck", id, {"at": at, "cargo": ()})]


@setplan.hookimpl
def setplan_supplier_register(register):
    register.base("Truck", "trucks")
    register.base("Crate", "crates")
    register.base("Place", "places a truck can drive to")
    for operator in OPERATORS:
        register.operator(operator)
    register.component("truck", truck, description="an empty truck")
