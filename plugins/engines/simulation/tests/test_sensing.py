"""Sensing that fails is sensed, not raised: a blank or failed depth picture finds nothing; the
report counts retries as the planner's budget does; a recording's file type is checked first.

No simulator here: the executor's perception runs against a stand-in cell."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from setplan_geometry.se3 import pose_from_T
from setplan_sim.belief import Belief
from setplan_sim.executor import SimExecutor
from setplan_sim.faults import CellFaults
from setplan_sim.perception import Perception
from setplan_sim.report import RunLog, max_step_retries
from setplan_vision import localizer
from setplan_vision import pointcloud_localization as pc


class _Camera:
    """A cell whose depth pictures are blank (no points) or fail (the renderer raises)."""

    workspace_bounds = (np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 1.0]))

    def __init__(self, fails: bool) -> None:
        self.fails, self.pictures = fails, 0

    def render_static(self):
        self.pictures += 1
        if self.fails:
            raise RuntimeError("\x1b[1;31m[Open3D Error] (open3d::geometry::PointCloud::SegmentPlane) "
                               "PointCloudSegmentation.cpp:175: There must be at least 'ransac_n' points.\x1b[0;m")
        return SimpleNamespace(points=np.zeros((0, 3)), camera_position=np.array([0.0, 0.0, 1.0]))


def _perception(cell) -> Perception:
    vision = SimpleNamespace(localize=localizer.localize, Estimate=pc.Estimate, ObjectSpec=pc.ObjectSpec,
                             symmetric_pose_error=pc.symmetric_pose_error)
    belief = Belief(("box",), {})
    return Perception(cell, vision, {"box": pc.ObjectSpec("box", (0.1, 0.06, 0.05))}, belief, 0.05,
                      CellFaults([], cell, belief), RunLog())


@pytest.mark.parametrize("fails", [False, True], ids=["blank-picture", "failed-picture"])
def test_a_blank_or_failed_depth_picture_is_an_observation_that_found_nothing(fails):
    cell = _Camera(fails)
    look = _perception(cell)
    geo = SimpleNamespace(object_pose={"box": pose_from_T(np.eye(4))})
    assert look.localize_static(geo, ["box"], "observe") == {}       # the prior stands; nothing raised
    assert cell.pictures == 3                                          # looked again, from every picture
    assert [r["reason"] for r in look.log.rejected] == ["not found in the depth picture"] * 3
    assert look.log.events[-1] == "observe: no estimate of box passed the checks; kept its prior"
    if fails:
        failed = [e for e in look.log.events if "the depth picture failed" in e]
        assert len(failed) == 3 and "There must be at least 'ransac_n' points." in failed[0]
        assert "\x1b" not in failed[0] and "Open3D" not in failed[0]


def test_max_step_retries_counts_attempts_at_a_step_whatever_its_choice():
    steps = [{"step": f"pick.reach(arm=left, object=box; q={n})", "ok": False} for n in range(3)]
    steps += [{"step": "pick.reach(arm=left, object=box; q=9)", "ok": True},
              {"step": "pick.reach(arm=left, object=box; q=7)", "ok": True}]
    assert max_step_retries(steps) == 3


def test_a_recording_of_an_unknown_type_is_refused_before_the_cell_is_built():
    with pytest.raises(ValueError, match=r"cannot record to run\.txt: a recording is a \.gif or \.mp4 file"):
        SimExecutor(None, record="run.txt")
