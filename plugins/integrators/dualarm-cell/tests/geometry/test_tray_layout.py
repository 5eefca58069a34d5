"""More than ten screws stand in a tray: one layout for the geometric level and the simulation,
a body as large as the screw grid, bolted at its nominal pose, with the loose objects sampled
clear of it (so no screw floats outside its body and no box lands on a screw)."""
import numpy as np
import pytest
from setplan_dualarm_cell import layout as L
from setplan_dualarm_cell.operators_l2 import world_instance
from setplan_geometry.sampling import footprint_corners, footprints_apart
from setplan_geometry.se3 import T_from_pose
from setplan_panda.model import arm_model


@pytest.mark.parametrize("n", [1, 10, 11, 16, 32, 60])
def test_every_slot_lies_inside_the_body_it_stands_in(n):
    half = np.asarray(L.magazine_size(n)[:2]) / 2
    slots = np.asarray(L.screw_slots(n))[:, :2]
    assert np.all(np.abs(slots) + L.SCREW_SIZE[0] / 2 <= half + 1e-9)
    assert (L.magazine_size(n) == L.MAGAZINE_SIZE) == (n <= L.MAGAZINE_SLOTS)


def test_the_tray_is_a_fixture_and_the_small_magazine_is_loose():
    assert "magazine" in L.loose(10) and "magazine" not in L.loose(11)
    assert L.nominal(n_screws=60)["lid"].xyz[1] == L.TRAY_LID_Y
    assert L.nominal(n_screws=10)["lid"] == L.NOMINAL["lid"]


def _quad(T, size):
    return footprint_corners(T[:2, 3], float(np.arctan2(T[1, 0], T[0, 0])), np.asarray(size[:2]) / 2)


@pytest.mark.parametrize("seed", range(4))
def test_sampled_objects_keep_clear_of_the_bolted_tray(seed):
    w = world_instance(60, noise=0.05, seed=seed, arm=arm_model())
    truth, prior = w["truth"], w["geo"].state
    assert set(truth.names()) == {"box", "lid", "screwdriver"}          # tray and screws stay put
    tray = _quad(T_from_pose(prior.object_pose["magazine"]), L.magazine_size(60))
    for name in truth.names():
        T = truth.T(name)
        assert footprints_apart(_quad(T, L.DEFAULT_SIZES[name]), tray, 0.02 - 1e-9), name
        assert np.linalg.norm(T[:2, 3] - T_from_pose(prior.object_pose[name])[:2, 3]) <= 0.05 + 1e-9
