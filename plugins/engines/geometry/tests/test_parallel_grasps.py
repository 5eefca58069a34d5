"""The parallel-gripper grasp families: fingers across the body's y side, pads where the mode
says, tips clear of the table for a flat body, and the gripper's opening judged."""
import numpy as np
import pytest
from setplan_geometry.parallel_grasps import ParallelGripper, retreat_dir

HAND = ParallelGripper("test gripper", tip_beyond_tcp=0.01, finger_open=0.04)
BODY = (0.12, 0.06, 0.05)


def test_side_grasps_close_across_y_from_the_side_the_mode_names():
    top, bottom = HAND.side(BODY, "top", "b"), HAND.side(BODY, "bottom", "b")
    assert len(top) == len(bottom) == 6                          # 3 offsets x 2 yaws
    for g in top:
        assert g.T_obj_tcp[2, 2] == pytest.approx(-1.0) and g.T_obj_tcp[2, 3] > 0      # tool z down, above centre
        assert abs(g.T_obj_tcp[:3, 1] @ np.array([0, 1.0, 0])) == pytest.approx(1.0)   # fingers along y
        assert g.finger == pytest.approx(0.03)
    assert all(g.T_obj_tcp[2, 2] == pytest.approx(1.0) and g.T_obj_tcp[2, 3] < 0 for g in bottom)
    with pytest.raises(ValueError, match="'top' or 'bottom'"):
        HAND.side(BODY, "sideways", "b")


def test_a_flat_body_is_taken_with_the_tips_above_the_table():
    thin = (0.12, 0.06, 0.004)
    for g in HAND.flat(thin, "f", label="plate"):
        tips_z = g.T_obj_tcp[2, 3] - HAND.tip_beyond_tcp             # tool z points down
        assert tips_z > -thin[2] / 2 and g.label.startswith("plate/")


def test_an_upright_bar_is_taken_near_its_top_in_four_yaws():
    bar = (0.02, 0.02, 0.15)
    gs = HAND.upright(bar, "bar", below_top=0.015)
    assert len({round(float(np.arctan2(g.T_obj_tcp[1, 0], g.T_obj_tcp[0, 0])), 3) for g in gs}) == 4
    assert all(g.T_obj_tcp[2, 3] == pytest.approx(0.06) for g in gs)


def test_the_opening_decides_what_fits_and_the_reason_names_the_gripper():
    assert HAND.too_wide("plate", (0.1, 0.07, 0.01)) is None
    why = HAND.too_wide("crate", (0.1, 0.076, 0.1))
    assert why == "crate is 76 mm across its grasped (y) side; the test gripper opens 80 mm (at most 75 mm fit)"


def test_a_grasp_from_below_backs_off_sideways_else_along_the_tool():
    below = HAND.side(BODY, "bottom", "b", dxs=(0.02,))[0]
    assert retreat_dir(below.T_obj_tcp).tolist() == [1.0, 0.0, 0.0]
    above = HAND.side(BODY, "top", "b", dxs=(0.02,))[0]
    assert retreat_dir(above.T_obj_tcp) == pytest.approx(np.array([0.0, 0.0, 1.0]))
