"""Designer plugin: a shipment of parcels that must be scanned and delivered to the shop.

The designer speaks of parcels only (product-centric). How parcels travel - in crates, on
trucks - is the suppliers' business: the L0 steps say what must happen to each parcel, and
the planner finds the robot steps on L1 that make it happen.
"""
from __future__ import annotations

import setplan
from setplan import (
    Composite,
    FiniteSet,
    InputRole,
    Instance,
    Operator,
    OutputRole,
    ProductModel,
)

DESTINATION = "shop"


def _is(**roles: str) -> dict:
    """Role concepts that pin each named role to one symbol."""
    return {role: FiniteSet("Symbol", [value]) for role, value in roles.items()}


NEW = Composite("Parcel", _is(status="new"), name="new parcel")
SCANNED = Composite("Parcel", _is(status="scanned"), name="scanned parcel")
DELIVERED = Composite("Parcel", _is(status="scanned", at=DESTINATION), name="delivered parcel")


def _scan(binding, ctx):
    return {"parcel": binding["parcel"].with_roles(status="scanned")}


def _deliver(binding, ctx):
    return {"parcel": binding["parcel"].with_roles(at=DESTINATION)}


# L0 operators: one per thing that must happen to a parcel, whoever does it
SCAN = Operator("scan", "L0", (InputRole("parcel", NEW),), (OutputRole("parcel", SCANNED),),
                _scan, description="the parcel gets scanned")
DELIVER = Operator("deliver", "L0", (InputRole("parcel", SCANNED),),
                   (OutputRole("parcel", DELIVERED),), _deliver,
                   description="the scanned parcel arrives at the shop")


def shipment(parcels: int = 1) -> ProductModel:
    """A shipment of parcels waiting at the dock, to be scanned and delivered.

    Args:
        parcels: how many parcels the shipment holds
    """
    items = tuple(Instance("Parcel", f"p{k}", {"at": "dock", "status": "new"})
                  for k in range(1, parcels + 1))
    goal = tuple(DELIVERED.narrowed(ids={p.id}) for p in items)
    return ProductModel("shipment", items, goal, operators=(SCAN, DELIVER),
                        params={"parcels": parcels})


@setplan.hookimpl
def setplan_designer_register(register):
    register.base("Parcel", "parcels of a shipment")
    register.concept("delivered-parcel", DELIVERED)
    # the factory's signature declares `parcels` (type, default, help); `params` adds a range
    register.product("shipment", shipment, description="parcels scanned and delivered to the shop",
                     params={"parcels": {"min": 1}})
