"""Parts by shape in collision checking: a cylinder and a designer's mesh (tests/data/wedge.obj)
collide as themselves, not as their bounding boxes, in the planner's python-fcl world and in the
independent coal re-checker; a mesh part is picked at a grasp frame it declares, re-checked."""
from __future__ import annotations

from pathlib import Path

import coal
import fcl
import numpy as np
import pytest
from setplan_geometry.arms import ArmMount, arm_from, arm_models
from setplan_geometry.checker import TrajectoryChecker
from setplan_geometry.engine import GeoEngine
from setplan_geometry.se3 import make_T
from setplan_geometry.shapes import coal_geometry, declared_grasps, fcl_geometry, shape_json
from setplan_geometry.world import ObjectSpec

from setplan.kernel import Kernel
from setplan.shapes import CylinderShape, MeshShape, Solid

WEDGE = MeshShape(str(Path(__file__).parent / "data" / "wedge.obj"))
PIN = CylinderShape(0.004, 0.02)
TABLE_TOP = 0.20
# a top-down grasp of the wedge's tall end (tool z down, fingers across its 5 cm): its frame
GRASP = ((1.0, 0.0, 0.0, -0.035), (0.0, -1.0, 0.0, 0.0), (0.0, 0.0, -1.0, 0.0), (0.0, 0.0, 0.0, 1.0))
WEDGE_PART = Solid(WEDGE, mass=0.1, grasps=(GRASP,))


def _fcl_hits(shape, probe_at) -> bool:
    a = fcl.CollisionObject(fcl_geometry(shape), fcl.Transform(np.eye(3), np.zeros(3)))
    b = fcl.CollisionObject(fcl.Box(0.004, 0.004, 0.004), fcl.Transform(np.eye(3), np.asarray(probe_at, float)))
    return bool(fcl.collide(a, b, fcl.CollisionRequest(), fcl.CollisionResult()))


def _coal_hits(shape, probe_at) -> bool:
    req, res = coal.CollisionRequest(), coal.CollisionResult()
    T = coal.Transform3s()
    T.setTranslation(np.asarray(probe_at, float))
    return bool(coal.collide(coal_geometry(shape), coal.Transform3s(), coal.Box(0.004, 0.004, 0.004), T, req, res))


@pytest.mark.parametrize("hits", [_fcl_hits, _coal_hits])
def test_a_mesh_and_a_cylinder_collide_as_themselves(hits):
    assert WEDGE.extent == pytest.approx((0.1, 0.05, 0.04))
    # the wedge, centred on its bounding box: its sloped face passes through the centre
    assert hits(WEDGE, (0.0, 0.0, 0.0)) and hits(WEDGE, (-0.05, 0.0, -0.01))      # the slope, the tall end
    assert not hits(WEDGE, (0.04, 0.0, 0.015))          # above the slope: inside the bounding box only
    assert hits(PIN, (0.004, 0.0, 0.0)) and hits(PIN, (0.0, 0.0, 0.011))
    assert not hits(PIN, (0.0055, 0.0055, 0.0))         # the bounding box's corner, outside the circle


def test_padding_grows_every_shape():
    assert _fcl_hits(PIN, (0.0055, 0.0055, 0.0)) is False
    a = fcl.CollisionObject(fcl_geometry(PIN, pad=0.005), fcl.Transform(np.eye(3), np.zeros(3)))
    b = fcl.CollisionObject(fcl.Box(0.004, 0.004, 0.004), fcl.Transform(np.eye(3), np.array([0.0055, 0.0055, 0.0])))
    assert fcl.collide(a, b, fcl.CollisionRequest(), fcl.CollisionResult())


def test_a_scene_records_what_a_viewer_draws():
    assert shape_json(PIN) == {"shape": "cylinder", "size": [0.008, 0.008, 0.02], "radius": 0.004, "length": 0.02}
    mesh = shape_json(WEDGE)
    assert mesh["shape"] == "mesh" and len(mesh["mesh"]["vertices"]) == 18 and len(mesh["mesh"]["faces"]) == 3 * 8


@pytest.fixture(scope="module")
def world():
    services = {n: i.value for n, i in Kernel.discover().registered("service").items()}
    if not arm_models(services):
        pytest.skip("no arm model installed")
    spec = arm_from(services, arm_models(services)[0])
    mounts = [ArmMount("a", spec, make_T(None, (0.0, 0.0, 0.0)))]
    objects = {"table": ObjectSpec("table", (0.5, 0.9, 0.2)), "wedge": ObjectSpec.of("wedge", WEDGE_PART),
               "pin": ObjectSpec.of("pin", PIN)}
    eng = GeoEngine(mounts, objects, supports=("table",))
    s0 = eng.ready_state({"table": make_T(None, (0.55, 0.0, 0.10)),
                          "wedge": make_T(None, (0.45, 0.0, TABLE_TOP + WEDGE.extent[2] / 2)),
                          "pin": make_T(None, (0.45, 0.12, TABLE_TOP + 0.01))})
    return eng, s0, TrajectoryChecker(mounts, objects)


def test_a_mesh_part_is_picked_at_its_declared_grasp_and_rechecked(world):
    eng, s0, checker = world
    assert isinstance(eng.world.objects["wedge"].body, MeshShape)
    grasps = declared_grasps(WEDGE_PART, "top")
    assert len(grasps) == 1 and grasps[0].finger == pytest.approx(0.025) and not declared_grasps(WEDGE_PART, "bottom")
    r = eng.pick(s0, "a", "wedge", "top", grasps)
    assert r.ok, r.reason
    for t in r.trajectories:
        rep = checker.check(t.snapshot, t.moving, t.q, t.allowed, step=0.01)
        assert rep.ok, f"{t.phase}: {rep.reason}"
    # the lifted wedge, carried in the hand, is in the world as its mesh: the placement onto
    # the standing pin collides
    on_pin = make_T(None, (0.45, 0.12, TABLE_TOP + 0.02 + WEDGE.extent[2] / 2 - 0.005))
    p = eng.place(r.state, "a", "wedge", [on_pin])
    assert not p.ok and "('wedge', 'pin')" in p.reason
    assert eng.place(r.state, "a", "wedge", [make_T(None, (0.45, -0.12, TABLE_TOP + WEDGE.extent[2] / 2))]).ok
