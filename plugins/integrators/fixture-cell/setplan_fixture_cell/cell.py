"""The fixture cell's composition: one arm with its wrist camera, the fixture, the
screwdriver, a screw feeder loaded in the product's screw order, the product's parts."""
from __future__ import annotations

from setplan import CellModel, Instance, ProductModel

from .layout import ARM, ARM_MODEL

NAME = "fixture-cell"


def arm_component(components, arm: str) -> str:
    """The component `arm` names: its full name or a dash-separated part of exactly one."""
    hits = [c for c in components if c == arm] or [c for c in components if arm in str(c).split("-")]
    if len(hits) != 1:
        raise KeyError(arm if not hits else f"{arm} (ambiguous: {', '.join(sorted(hits))})")
    return hits[0]


def build_cell(product: ProductModel, components, services=None, levels=(), noise: float = 0.0,
               seed: int = 0, arm: str = ARM_MODEL) -> CellModel:
    """`noise` [m] and `seed`: the sampled world L2 plans in (the planner's belief is the
    layout; localize steps reveal the sampled poses, setplan_geometry.sampling); `services`:
    what the kernel composed, where L2 takes its arm model from (geometry.arm_spec).

    Args:
        arm: the arm model the cell mounts (any installed arm supplier's model or a
            dash-separated part of its name, e.g. panda or ur5).
    """
    if "L2" in levels:          # first, so that a missing arm model is what L2's error names
        from .geometry import arm_spec
        arm_model = arm_spec(services or {}, arm)
    model = arm_component(components, arm)
    camera, driver = components["wrist-camera"], components["screwdriver"]
    arm_of = components[model]
    n = sum(1 for part in product.instances if part.get("kind") == "screw")    # the product's screws
    instances = [arm_of(ARM), camera(f"{ARM}_wrist_camera", "wrist-rgb", ARM), driver("screwdriver").with_roles(localized=False),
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
    return CellModel(NAME, tuple(instances), (model, "wrist-camera", "screwdriver"), {"screws": n})
