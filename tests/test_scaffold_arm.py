"""`setplan new-plugin --role supplier --arm URDF`: an arm from its URDF to a planned motion.

The steps of docs/roles/supplier.md, "Bring your own arm": a URDF (here a 4-joint arm of
primitive shapes with a two-finger gripper, written by the test) becomes a package with the
command, the package installs and is discovered, and the geometry engine plans a
collision-free motion around an obstacle with the arm it declares.
"""
from __future__ import annotations

import subprocess
import sys

import pytest

from setplan import Kernel
from setplan.cli import main
from setplan.testing import pip_install_target

pytest.importorskip("setplan_geometry")

LINK = '<link name="{n}"><collision><origin xyz="{o}"/><geometry><box size="{s}"/></geometry></collision>' \
       '<inertial><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>'
JOINT = '<joint name="{n}" type="{t}"><parent link="{p}"/><child link="{c}"/><origin xyz="{o}"/><axis xyz="{a}"/>' \
        '<limit lower="{lo}" upper="{hi}" velocity="{v}" effort="50"/></joint>'


def four_joint_arm() -> str:
    links = [LINK.format(n="base", o="0 0 0.05", s="0.12 0.12 0.1"),
             LINK.format(n="link1", o="0 0 0.1", s="0.08 0.08 0.2"),
             LINK.format(n="link2", o="0 0 0.15", s="0.06 0.06 0.3"),
             LINK.format(n="link3", o="0 0 0.12", s="0.05 0.05 0.24"),
             LINK.format(n="link4", o="0 0 0.02", s="0.05 0.05 0.04"),
             LINK.format(n="hand", o="0 0 0.02", s="0.04 0.12 0.04"),
             LINK.format(n="finger_a", o="0 0.005 0.025", s="0.02 0.01 0.05"),
             LINK.format(n="finger_b", o="0 -0.005 0.025", s="0.02 0.01 0.05"), '<link name="tool_tcp"/>']
    joints = [JOINT.format(n="j1", t="revolute", p="base", c="link1", o="0 0 0.1", a="0 0 1", lo=-3, hi=3, v=2),
              JOINT.format(n="j2", t="revolute", p="link1", c="link2", o="0 0 0.2", a="0 1 0", lo=-2, hi=2, v=2),
              JOINT.format(n="j3", t="revolute", p="link2", c="link3", o="0 0 0.3", a="0 1 0", lo=-2.5, hi=2.5, v=2),
              JOINT.format(n="j4", t="revolute", p="link3", c="link4", o="0 0 0.24", a="0 1 0", lo=-2, hi=2, v=2),
              '<joint name="hand_mount" type="fixed"><parent link="link4"/><child link="hand"/>'
              '<origin xyz="0 0 0.04"/></joint>',
              JOINT.format(n="finger_a_joint", t="prismatic", p="hand", c="finger_a", o="0 0 0.04", a="0 1 0",
                           lo=0, hi=0.04, v=0.1),
              JOINT.format(n="finger_b_joint", t="prismatic", p="hand", c="finger_b", o="0 0 0.04", a="0 -1 0",
                           lo=0, hi=0.04, v=0.1),
              '<joint name="tcp_mount" type="fixed"><parent link="hand"/><child link="tool_tcp"/>'
              '<origin xyz="0 0 0.08"/></joint>']
    return '<?xml version="1.0"?>\n<robot name="four">' + "".join(links + joints) + "</robot>\n"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    src = tmp_path_factory.mktemp("urdf") / "four.urdf"
    src.write_text(four_joint_arm())
    out = tmp_path_factory.mktemp("arm-plugin")
    assert main(["new-plugin", "--role", "supplier", "--arm", str(src), "four-arm", "--out", str(out)]) == 0
    target = tmp_path_factory.mktemp("arm-plugin-site")
    pip_install_target([out / "four-arm"], target)
    with pytest.MonkeyPatch.context() as mp:
        mp.syspath_prepend(str(target))
        mp.delenv("SETPLAN_PLUGINS", raising=False)
        yield out / "four-arm", target
    for module in [m for m in sys.modules if m.startswith("four_arm")]:
        del sys.modules[module]


def test_the_declaration_reads_the_urdf(installed):
    from four_arm.model import arm_model
    spec = arm_model()
    assert spec.arm_joints == ("j1", "j2", "j3", "j4") and spec.finger_joints == ("finger_a_joint", "finger_b_joint")
    assert (spec.tcp_frame, spec.hand_frame, spec.base_frame) == ("tool_tcp", "hand", "base")
    assert spec.joint_limits["j3"].lower == -2.5 and spec.joint_limits["j3"].velocity == 2.0
    assert spec.gripper_links == ("hand", "finger_a", "finger_b")


def test_discovered_as_an_arm_model_and_its_own_test_passes(installed):
    root, target = installed
    kernel = Kernel.discover(allow=["four-arm"])
    assert kernel.errors == [] and "arm-model/four-arm" in kernel.registered("service")
    env_path = f"{target}"
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(root / "tests")],
                       capture_output=True, text=True, env={**__import__("os").environ, "PYTHONPATH": env_path})
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]


def test_the_engine_plans_a_collision_free_motion_with_it(installed):
    import numpy as np
    from four_arm.model import arm_model
    from setplan_geometry.arms import ArmMount
    from setplan_geometry.checker import TrajectoryChecker
    from setplan_geometry.engine import GeoEngine
    from setplan_geometry.se3 import make_T
    from setplan_geometry.world import ObjectSpec

    spec = arm_model()
    objects = {"post": ObjectSpec("post", (0.06, 0.06, 0.9))}
    mount = ArmMount("a", spec, np.eye(4))
    engine = GeoEngine([mount], objects)
    s = engine.ready_state({"post": make_T(None, (0.35, 0.0, 0.45))})
    q_start, q_goal = np.array([-1.2, 0.8, 0.8, 0.0]), np.array([1.2, 0.8, 0.8, 0.0])   # the post between
    s = engine.with_arm(s, "a", q_start)
    sc, snap, allowed = engine.scene(s, ["a"])
    assert sc.valid(q_start) and sc.valid(q_goal) and not sc.valid(np.array([0.0, 0.8, 0.8, 0.0]))
    r = engine.move(s, sc, allowed, q_start, q_goal)
    assert r.ok and not r.straight, r.reason          # around the post, not through it
    report = TrajectoryChecker([mount], objects).check(snap, ("a",), r.path)
    assert report.ok, report.reason
