"""The cell builds the designer's parts from the bodies the product declares: the box
assembly's screws are cylinders at L2 (collision) and in the simulated cell; a product whose
box is a mesh (its file, mass and grasp frames) gets that mesh, its mass and its grasps."""
from pathlib import Path

import pytest
from setplan_dualarm_cell.sim import sim_world
from setplan_panda.model import arm_model

from setplan import Kernel
from setplan.shapes import BoxShape, CylinderShape, MeshShape, Solid

BOX_OBJ = "".join(f"v {x} {y} {z}\n" for x in (0, 0.1) for y in (0, 0.06) for z in (0, 0.05)) + \
    "f 1 2 4 3\nf 5 7 8 6\nf 1 5 6 2\nf 3 4 8 7\nf 1 3 7 5\nf 2 6 8 4\n"
GRASP = ((-1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, -1.0, 0.01), (0.0, 0.0, 0.0, 1.0))


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


def test_the_screws_are_cylinders_at_l2(kernel):
    domain = kernel.compose("box-assembly", levels=["L0", "L1", "L2"], screws=2)
    model = domain.initial.get("world")["geo"].model
    objects = model.engine.world.objects
    assert objects["screw_1"].body == CylinderShape(0.004, 0.02) and objects["screw_1"].size == (0.008, 0.008, 0.02)
    assert objects["box"].body == BoxShape((0.10, 0.06, 0.05)) and objects["magazine"].shape is None   # the cell's own


def test_the_simulated_cell_builds_the_declared_bodies(tmp_path):
    (tmp_path / "box.obj").write_text(BOX_OBJ)
    mesh = MeshShape(str(tmp_path / "box.obj"))
    bodies = (("box", Solid(mesh, mass=0.3, grasps=(GRASP,))), ("screw", Solid(CylinderShape(0.004, 0.02))))
    world = sim_world(2, None, (arm_model(), arm_model()), bodies)
    specs = {b.name: b for b in world.bodies}
    assert specs["box"].shape == mesh and specs["box"].mass == 0.3
    assert specs["lid"].shape is None and all(p.shape == CylinderShape(0.004, 0.02) for p in world.parts)


def test_declared_grasps_are_the_ones_the_cell_picks_with(tmp_path):
    from setplan_dualarm_cell.geo_ops import DualArmGeometry
    (tmp_path / "box.obj").write_text(BOX_OBJ)
    body = Solid(MeshShape(str(tmp_path / "box.obj")), mass=0.3, grasps=(GRASP,))
    model = DualArmGeometry(1, (), (arm_model(), arm_model()), (("box", body),))
    assert isinstance(model.engine.world.objects["box"].body, MeshShape)
    grasps = model.grasps("left", "box", "top")
    assert len(grasps) == 1 and grasps[0].T_obj_tcp[2, 3] == 0.01 and grasps[0].finger == pytest.approx(0.03)
    assert model.grasps("left", "box", "bottom") == [] and Path(body.shape.path).exists()
