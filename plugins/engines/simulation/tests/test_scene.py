"""The simulation engine on a world of its own: one arm of the first installed arm model, a
table, a box with a seat for a plate, and a pin standing on the table. Seats lock only within
tolerance, parts attach only to a held tool, a gripper closing on nothing says so."""
from __future__ import annotations

import os

import numpy as np
import pytest

os.environ.setdefault("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.json")

from setplan_geometry.arms import ArmMount, arm_from, arm_models
from setplan_sim.camera import CameraSetup
from setplan_sim.parts import PartSpec, Seat
from setplan_sim.scene import BodySpec, SimScene, SimWorld
from setplan_sim.se3 import make_T

from setplan.kernel import Kernel

TOP = 0.20
BOX, PLATE = (0.10, 0.06, 0.05), (0.10, 0.06, 0.01)
SEAT = make_T(None, (0, 0, (BOX[2] + PLATE[2]) / 2))


@pytest.fixture(scope="module")
def scene():
    services = {n: i.value for n, i in Kernel.discover().registered("service").items()}
    if not arm_models(services):          # the arms the suppliers registered through the kernel
        pytest.skip("no arm model installed")
    bodies = [BodySpec("table", (0.5, 0.9, 0.2), (0.5, 0.4, 0.3), None, make_T(None, (0.55, 0.0, 0.10))),
              BodySpec("box", BOX, (0.1, 0.4, 0.8), 0.2, nominal=((0.45, 0.20, TOP + BOX[2] / 2), 0.0)),
              BodySpec("plate", PLATE, (0.9, 0.4, 0.1), 0.05, nominal=((0.50, -0.10, TOP + PLATE[2] / 2), 0.0))]
    parts = [PartSpec("pin", (0.008, 0.008, 0.02), (0.7, 0.7, 0.7), "table", make_T(None, (0.1, 0.3, 0.11)))]
    world = SimWorld([ArmMount("a", arm_from(services, arm_models(services)[0]), np.eye(4))], bodies,
                     CameraSetup((0.9, 0.0, 1.0), (0.5, 0.0, TOP)), parts=parts, seats=[Seat("plate", "box", SEAT)])
    return SimScene(world, noise=0.02, seed=0)


def test_loose_bodies_start_near_their_nominal_pose_on_the_table(scene):
    T = scene.ground_truth_pose("box")
    assert np.linalg.norm(T[:2, 3] - (0.45, 0.20)) <= 0.02 + 1e-6
    assert T[2, 3] == pytest.approx(TOP + BOX[2] / 2, abs=2e-3)


def test_a_seat_locks_only_within_tolerance(scene):
    T_box = scene.ground_truth_pose("box")
    scene.place_object("plate", T_box @ SEAT @ make_T(None, (0.01, 0.0, 0.001)))
    assert not scene.seated("plate", "box")
    scene.place_object("plate", T_box @ SEAT @ make_T(None, (0.0, 0.0, 0.001)))
    assert scene.seated("plate", "box")
    d, ang, _ = scene.seat_offset("plate", "box")
    assert np.linalg.norm(d) < 0.004 and ang < np.radians(4)


def test_parts_need_a_held_tool_and_grippers_report_empty(scene):
    r = scene.attach_part("pin", "box", make_T(None, (0, 0, -BOX[2] / 2)))
    assert not r.ok and "not held" in r.reason
    r = scene.insert_part("pin", "box", make_T(None, (0, 0, 0.03)))
    assert not r.ok and "not on a tool" in r.reason
    assert scene.close_gripper("a", 0.06) == "empty"
    scene.open_gripper("a")
    assert scene.part_on("pin") == "table"
