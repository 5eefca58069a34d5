"""Parts by shape in the simulated cell: a designer's mesh (tests/data/wedge.obj) and a cylinder
stand on the table as themselves, with their declared masses, and the depth camera's point
cloud localizes each against a model sampled from its shape (the registered "perception"
service, the vision supplier's where installed)."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.json")

from setplan_sim.camera import CameraSetup
from setplan_sim.parts import PartSpec
from setplan_sim.scene import BodySpec, SimScene, SimWorld
from setplan_sim.se3 import make_T, rot_z

from setplan.kernel import Kernel
from setplan.shapes import CylinderShape, MeshShape

TOP = 0.20
WEDGE = MeshShape(str(Path(__file__).parent / "data" / "wedge.obj"))
POST = CylinderShape(0.02, 0.06)
PIN = CylinderShape(0.004, 0.02)


@pytest.fixture(scope="module")
def scene():
    bodies = [BodySpec("table", (0.5, 0.9, 0.2), (0.5, 0.4, 0.3), None, make_T(None, (0.55, 0.0, 0.10))),
              # the wedge's tall end towards the depth camera: seen from its slope alone (its low
              # end lost in the table plane) it could slide along the slope
              BodySpec("wedge", WEDGE.extent, (0.1, 0.4, 0.8), 0.1, nominal=((0.50, 0.10, TOP + 0.02), np.pi + 0.3),
                       shape=WEDGE),
              BodySpec("post", POST.extent, (0.9, 0.4, 0.1), 0.05, nominal=((0.50, -0.15, TOP + 0.03), 0.0),
                       shape=POST)]
    parts = [PartSpec("pin", PIN.extent, (0.7, 0.7, 0.7), "table", make_T(None, (0.1, 0.3, 0.11)), PIN)]
    world = SimWorld([], bodies, CameraSetup((0.9, 0.0, 1.0), (0.5, 0.0, TOP)), parts=parts)
    return SimScene(world, noise=0.0, seed=0)


@pytest.fixture(scope="module")
def vision():
    service = Kernel.discover().registered("service").get("perception")
    if service is None:
        pytest.skip("no perception service installed (setplan-vision[perception])")
    return service.value()


def test_bodies_rest_on_the_table_as_their_shapes_with_their_masses(scene):
    for name, shape in (("wedge", WEDGE), ("post", POST)):
        T = scene.ground_truth_pose(name)
        assert T[2, 3] == pytest.approx(TOP + shape.extent[2] / 2, abs=2e-3), name     # on its face, not sunk
        assert T[2, 2] > np.cos(np.radians(2.0)), name                                    # upright
    assert scene._bodies["wedge"].mass == pytest.approx(0.1) and scene._bodies["post"].mass == pytest.approx(0.05)
    assert np.allclose(scene.part_T("pin")[:3, 3], scene.ground_truth_pose("table")[:3, 3] + (0.1, 0.3, 0.11))


def test_the_depth_picture_sees_the_mesh_and_the_cylinder_and_localizes_them(scene, vision):
    cloud = scene.render_static()
    ids = {v: k for k, v in cloud.label_names.items()}
    assert (cloud.entity_ids == ids["wedge"]).sum() > 100 and (cloud.entity_ids == ids["post"]).sum() > 100
    truth = {n: scene.ground_truth_pose(n) for n in ("wedge", "post")}
    # priors 1.5 cm and 3 degrees off, as a localize step starts from the belief
    priors = {n: make_T(rot_z(0.05) @ T[:3, :3], T[:3, 3] + (0.015, -0.01, 0.0)) for n, T in truth.items()}
    specs = [vision.ObjectSpec("wedge", WEDGE.extent, shape=WEDGE), vision.ObjectSpec("post", POST.extent, shape=POST)]
    est = vision.localize(cloud.points, specs, priors, scene.workspace_bounds, cloud.camera_position)
    for spec in specs:
        et, er = vision.symmetric_pose_error(est[spec.name].pose, truth[spec.name], spec.shape)
        assert et < 0.004 and er < np.radians(3.0), (spec.name, et, np.degrees(er))
    # the wedge has no symmetry: its estimate is the one turn of it that fits
    assert vision.symmetric_pose_error(est["wedge"].pose, truth["wedge"] @ make_T(rot_z(np.pi)), WEDGE)[1] > 3.0
