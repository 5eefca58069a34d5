"""The cell's composition: which components stand where, and the parts' initial situation.

Discrete: it imports no geometry, so that L0-L1 plan with the discrete distributions alone;
the L2 world instance is built only where L2 is asked for, which the kernel allows only
where the geometry engine registered that level (the `[geometry]` extra).
"""
from __future__ import annotations

from setplan import CellModel, Instance, ProductModel
from setplan.params import ParamError

from . import ARM_NAMES, CELL, DEFAULT_ARMS

FIXTURE = "Fixture"


def magazine_instance(n_screws: int) -> Instance:
    return Instance(FIXTURE, "magazine", {"kind": "screw-feeder", "location": "table", "localized": False,
                                          "next_slot": 1, "capacity": max(60, n_screws)})


def arm_components(components, arms: str) -> list[str]:
    """The component names of the arms `arms` names ("ur5,panda": left, right), each a
    component's full name or a dash-separated part of exactly one ("panda" -> "franka-panda")."""
    names = [a.strip() for a in str(arms).split(",")]
    if len(names) != len(ARM_NAMES) or not all(names):
        raise ParamError(f"cell {CELL!r} parameter 'arms': {arms!r} must name {len(ARM_NAMES)} arm models "
                         f"({', '.join(ARM_NAMES)}), e.g. ur5,panda")
    out = []
    for n in names:
        hits = [c for c in components if c == n] or [c for c in components if n in str(c).split("-")]
        if len(hits) != 1:
            raise KeyError(n if not hits else f"{n} (ambiguous: {', '.join(sorted(hits))})")
        out.append(hits[0])
    return out


def build_cell(product: ProductModel, components, services=None, levels=(), noise: float = 0.0, seed: int = 0,
               l1_shortcuts: bool = False, arms: str = DEFAULT_ARMS) -> CellModel:
    """Two arms with wrist cameras, a screwdriver in its place, a screw feeder loaded in the
    product's screw order, and the product's parts set out on the table.

    Args:
        noise: initial object position noise [m] of the geometric world L2 plans in (sampled
            with `seed`; the planner knows the nominal layout, localize steps reveal the rest).
        seed: the run's seed (the noise sample).
        l1_shortcuts: state at L1 what L2 finds out ("a box held from below cannot be set
            down upright by that arm"); off is the paper's setting.
        arms: the arm models of the left and the right station, comma-separated (any installed
            arm supplier's model or a dash-separated part of its name, e.g. ur5,panda).
        services: what the kernel composed; L2 takes its arm models from there (geo_ops.arm_spec).
    """
    if "L2" in levels:
        # imported here, not above: these need setplan-geometry, which the discrete levels lack;
        # first, so that a missing arm model is what L2's error names
        from .geo_ops import arm_spec
        arm_model = arm_spec(services or {}, arms)
    models = arm_components(components, arms)
    camera, driver = components["wrist-camera"], components["screwdriver"]
    n = sum(1 for part in product.instances if part.get("kind") == "screw")    # the product's screws
    instances = [components[m](name) for name, m in zip(ARM_NAMES, models)]
    if l1_shortcuts:
        instances = [a.with_roles(l1_shortcuts=True) for a in instances]
    instances += [camera(f"{name}_wrist_camera", "wrist-rgb", name) for name in ARM_NAMES]
    instances.append(driver("screwdriver").with_roles(localized=False))
    instances.append(magazine_instance(n))
    for part in product.instances:
        kind = part.get("kind")
        if kind in ("box", "lid"):
            instances.append(part.with_roles(location="table", localized=False))
        elif kind == "screw":
            instances.append(part.with_roles(location="magazine", slot=part["hole"]))
    if "L2" in levels:
        from .layout import part_sizes
        from .operators_l2 import world_instance
        instances.append(world_instance(n, part_sizes(product), noise, seed, arm=arm_model,
                                        bodies=tuple(sorted(product.bodies.items()))))
    return CellModel(CELL, tuple(instances), (*dict.fromkeys(models), "wrist-camera", "screwdriver"),
                     {"screws": n})
