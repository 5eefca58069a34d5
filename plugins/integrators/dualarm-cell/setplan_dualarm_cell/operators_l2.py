"""The dual-arm cell's part of the geometric level L2: its world instance and its own twins.

The suppliers register the geometric twins of their skills (setplan_geometry.twin); this cell
registers the twin of its own skill (assemble) and puts the world instance, whose model is
the cell's DualArmGeometry, into the initial state. Which skill is refined how: geo_ops.py.
"""
from __future__ import annotations

from setplan_geometry.twin import LEVEL, GeoHandle, geometric_twin, skill_result  # noqa: F401

from setplan import Instance

from . import CELL


def world_instance(n_screws: int, sizes: dict | None = None, noise: float = 0.0, seed: int = 0, *,
                   arm, bodies: tuple = ()) -> Instance:
    """The L2 world: the nominal layout as the planner's belief, and the world sampled with
    `noise` and `seed` that localize steps reveal (setplan_geometry.sampling). `arm`: the
    ArmSpec both stations mount (geo_ops.arm_spec of the services the kernel composed);
    `bodies`: the product's part bodies by kind (setplan_geometry.layouts.part_bodies)."""
    from setplan_geometry.sampling import world_roles
    from setplan_geometry.twin import world_instance as make

    from . import layout as L
    from .geo_ops import geometry
    model = geometry(n_screws, tuple(sorted((sizes or {}).items())), arm, tuple(bodies))
    prior = model.initial_state()
    # the screws stand in the magazine's tray (wider than its body for more than 10 screws)
    screws = [n for n in prior.object_pose if n.startswith("screw_")]
    roles = world_roles(model.engine, prior, L.loose(n_screws), "table", noise, seed,
                        carried={"magazine": screws}, fixed=("magazine",))
    return make(model, prior, screws=n_screws, cell=CELL, **roles)


def engine(n_screws: int, sizes: dict | None = None, *, arm, bodies: tuple = ()):
    """The geometric model of this cell for n screws, the ArmSpec `arm` and the part bodies
    (its `.engine` is the GeoEngine)."""
    from .geo_ops import geometry
    return geometry(n_screws, tuple(sorted((sizes or {}).items())), arm, tuple(bodies))


def l2_operators():
    """Geometric twins of this cell's own L1 skills (the suppliers register theirs)."""
    from .rules_l1 import l1_operators
    return [geometric_twin(op) for op in l1_operators()]
