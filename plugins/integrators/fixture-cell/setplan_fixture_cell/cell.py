"""The fixture cell's composition: one arm with its wrist camera, the fixture, the
screwdriver, a screw feeder loaded in the product's screw order, the product's parts."""
from __future__ import annotations

from setplan import CellModel, Instance, ProductModel

from .layout import ARM, ARM_MODEL

NAME = "fixture-cell"


def build_cell(product: ProductModel, components, services=None, levels=(), noise: float = 0.0,
               seed: int = 0) -> CellModel:
    """`noise` [m] and `seed`: the sampled world L2 plans in (the planner's belief is the
    layout; localize steps reveal the sampled poses, setplan_geometry.sampling); `services`:
    what the kernel composed, where L2 takes its arm model from (geometry.arm_spec)."""
    if "L2" in levels:          # first, so that a missing arm model is what L2's error names
        from .geometry import arm_spec
        arm_model = arm_spec(services or {})
    arm, camera, driver = components[ARM_MODEL], components["wrist-camera"], components["screwdriver"]
    n = int(product.params.get("screws", 0))
    instances = [arm(ARM), camera(f"{ARM}_wrist_camera", "wrist-rgb", ARM), driver("screwdriver").with_roles(localized=False),
                 Instance("Manipulator", "fixture", {"model": "box-fixture", "holds": (), "grasp": None, "fixed": True}),
                 Instance("Fixture", "magazine", {"kind": "screw-feeder", "location": "table", "localized": False,
                                                  "next_slot": 1, "capacity": max(60, n)})]
    for part in product.instances:
        if part.get("kind") == "screw":
            instances.append(part.with_roles(location="magazine", slot=part["hole"]))
        else:
            instances.append(part.with_roles(location="table", localized=False))
    if "L2" in levels:
        from setplan_geometry.sampling import world_roles
        from setplan_geometry.twin import world_instance

        from .geometry import geometry, part_sizes
        from .layout import START
        model = geometry(n, tuple(sorted(part_sizes(product).items())), arm_model)
        prior = model.initial_state()
        roles = world_roles(model.engine, prior, tuple(START), "table", noise, seed)
        instances.append(world_instance(model, prior, screws=n, cell=NAME, **roles))
    return CellModel(NAME, tuple(instances), (ARM_MODEL, "wrist-camera", "screwdriver"), {"screws": n})
