"""Supplier plugin: a gate that scans every parcel in every crate of a truck driving through.

Robot-centric: the gate sees a truck, its crates and their parcels, and never a loose
parcel. It reads its own position and changes only the truck's cargo.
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

ANYWHERE = Everything("Symbol")
GATE = Composite("Gate", {"at": ANYWHERE}, name="scanner gate")
PARCEL = Composite("Parcel", {"status": ANYWHERE}, name="parcel")
CRATE = Composite("Crate", {"contents": ArrayOf(PARCEL)}, name="crate")
TRUCK = Composite("Truck", {"at": ANYWHERE, "cargo": ArrayOf(CRATE, 1)}, name="loaded truck")


def _unscanned(truck) -> bool:
    return any(p["status"] != "scanned" for crate in truck["cargo"] for p in crate["contents"])


def _can_scan(binding, state):
    return binding["gate"]["at"] == binding["truck"]["at"] and _unscanned(binding["truck"])


def _scan(binding, ctx):
    truck = binding["truck"]
    cargo = tuple(crate.with_roles(contents=tuple(p.with_roles(status="scanned") for p in crate["contents"]))
                  for crate in truck["cargo"])
    return {"truck": truck.with_roles(cargo=cargo)}


SCAN_TRUCK = Operator("scan-truck", "L1", (InputRole("gate", GATE, consumed=False), InputRole("truck", TRUCK)),
                      (OutputRole("truck", TRUCK),), _scan, precondition=_can_scan,
                      description="scan every parcel aboard a truck standing in the gate")


def gate(id: str = "gate1", at: str = "gate") -> list[Instance]:
    """Component factory: one scanner gate."""
    return [Instance("Gate", id, {"at": at})]


@setplan.hookimpl
def setplan_supplier_register(register):
    register.base("Gate", "scanner gates")
    for base in ("Truck", "Crate", "Parcel"):
        register.base(base)
    register.operator(SCAN_TRUCK)
    register.component("scanner-gate", gate, description="a scanner gate at a place")
