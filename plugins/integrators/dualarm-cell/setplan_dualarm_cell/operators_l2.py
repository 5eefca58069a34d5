"""The dual-arm cell's part of the geometric level L2: its world instance and its own twins.

The suppliers register the geometric twins of their skills (setplan_geometry.twin); this cell
registers the twin of its own skill (assemble) and puts the world instance, whose model is
the cell's DualArmGeometry, into the initial state. Which skill is refined how: geo_ops.py.
"""
from __future__ import annotations

from setplan import Instance
from setplan_geometry.twin import LEVEL, GeoHandle, geometric_twin, skill_result  # noqa: F401

CELL = "dualarm-cell"


def world_instance(n_screws: int, sizes: dict | None = None) -> Instance:
    from setplan_geometry.twin import world_instance as make

    from .geo_ops import geometry
    model = geometry(n_screws, tuple(sorted((sizes or {}).items())))
    return make(model, model.initial_state(), screws=n_screws, cell=CELL)


def engine(n_screws: int, sizes: dict | None = None):
    """The geometric model of this cell for n screws (its `.engine` is the GeoEngine)."""
    from .geo_ops import geometry
    return geometry(n_screws, tuple(sorted((sizes or {}).items())))


def l2_operators():
    """Geometric twins of this cell's own L1 skills (the suppliers register theirs)."""
    from .rules_l1 import l1_operators
    return [geometric_twin(op) for op in l1_operators()]
