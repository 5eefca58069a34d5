"""Point-cloud localization in the simulated cell: under 1 cm / 3 deg for every object from
5 cm initial noise, over several seeds (ground truth used for evaluation only)."""
import numpy as np
import pytest
from setplan_sim.se3 import pose_error


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_localization_error_within_tolerance(cell, localize_cell, seed):
    cell.reset(seed)
    est = localize_cell(cell)
    assert set(est) == {"box", "lid", "screwdriver", "magazine"}
    for name, e in est.items():
        et, er = pose_error(e.pose, cell.ground_truth_pose(name))
        assert et < 0.01 and er < np.radians(3.0), (seed, name, et, np.degrees(er))
        assert e.fitness > 0.8


def test_initial_noise_is_real(cell):
    """The objects really start away from nominal (else the test above proves nothing)."""
    from sim_helpers import nominal_priors
    offs = []
    for seed in range(4):
        cell.reset(seed)
        for n, T in nominal_priors().items():
            d = np.linalg.norm(cell.ground_truth_pose(n)[:2, 3] - T[:2, 3])
            assert d <= 0.05 + 1e-3
            offs.append(d)
    assert np.mean(offs) > 0.015
