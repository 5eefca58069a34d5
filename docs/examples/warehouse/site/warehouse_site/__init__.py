"""Integrator plugin: the warehouse site - its planning levels, layout and house rules.

The site decides where everything stands: three places (dock, gate, shop), a packing arm
at each, one scanner gate, one truck and one crate per parcel at the dock. It builds them
from the suppliers' component factories, by name, and never imports a supplier.
"""
from __future__ import annotations

import setplan
from setplan import CellModel, Instance

PLACES = ("dock", "gate", "shop")


def warehouse(product, components, levels=()) -> CellModel:
    """Cell factory: the site's instances for `product` (a ProductModel)."""
    parcels = sum(1 for i in product.instances if i.base == "Parcel")
    instances = [Instance("Place", name) for name in PLACES]
    for place in PLACES:
        instances += components["packing-arm"](id=f"arm-{place}", at=place)
    instances += components["scanner-gate"](id="gate1", at="gate")
    instances += components["truck"](id="truck1", at="dock")
    instances += components["crate"](count=max(1, parcels), at="dock")
    return CellModel("warehouse", tuple(instances),
                     components=("packing-arm", "scanner-gate", "truck", "crate"))


def _crate_not_empty(binding, state):
    return len(binding["crate"]["contents"]) > 0


@setplan.hookimpl
def setplan_integrator_register(register):
    register.level("L0", 0, "product-centric: what happens to each parcel")
    register.level("L1", 1, "robot-centric: truck, packing arms, scanner gate",
                   max_expansions=50_000)
    register.base("Place", "places of the site")
    register.cell("warehouse", warehouse, description="dock, scanner gate and shop")
    register.rule("load-crate", precondition=_crate_not_empty, level="L1",
                  description="no empty crates on the road")
