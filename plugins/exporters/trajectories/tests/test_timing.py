"""Time scaling of a joint path: within the limits, at rest at every waypoint, synchronized."""
from itertools import pairwise

import numpy as np
import pytest
from setplan_trajectories.timing import Trapezoid, time_path

WAY = [[0.0, 0.0, 0.0], [1.0, -0.5, 0.2], [1.0, -0.5, 0.2], [1.02, -0.49, 0.2], [0.2, 0.3, -1.0]]
V, A = [2.0, 1.0, 1.5], [3.0, 4.0, 2.0]


def arrays(samples):
    return (np.array([s.t for s in samples]), np.array([s.q for s in samples]),
            np.array([s.dq for s in samples]), np.array([s.ddq for s in samples]))


def test_every_sample_is_within_the_velocity_and_acceleration_limits():
    t, q, dq, ddq = arrays(time_path(WAY, V, A, 0.01))
    assert np.all(np.diff(t) > 0)
    assert np.all(np.abs(dq) <= np.array(V)) and np.all(np.abs(ddq) <= np.array(A))
    lo, hi = np.min(WAY, axis=0), np.max(WAY, axis=0)
    assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)


def test_the_waypoints_are_reached_at_rest_and_the_path_is_the_planned_polyline():
    samples = time_path(WAY, V, A, 0.01)
    still = [s.q for s in samples if not np.any(s.dq)]
    distinct = [w for k, w in enumerate(WAY) if k == 0 or w != WAY[k - 1]]
    assert np.allclose(still, distinct)
    for s in samples:                              # every sample lies on one of the straight pieces
        assert min(_distance_to_piece(s.q, np.array(a), np.array(b)) for a, b in pairwise(WAY)) < 1e-9


def _distance_to_piece(q, a, b):
    d = b - a
    s = 0.0 if not d.any() else float(np.clip(np.dot(q - a, d) / np.dot(d, d), 0, 1))
    return float(np.linalg.norm(a + s * d - q))


def test_velocities_and_accelerations_are_the_derivatives_of_the_positions():
    t, q, dq, ddq = arrays(time_path(WAY, V, A, 0.005))
    h = np.diff(t)[:, None]
    # piecewise-constant acceleration between points: the trapezoid rule is exact
    assert np.allclose(np.diff(q, axis=0), h * (dq[1:] + dq[:-1]) / 2, atol=1e-12)
    assert np.allclose(np.diff(dq, axis=0), h * ddq[:-1], atol=1e-9)


def test_the_joints_move_together_and_the_tightest_joint_reaches_its_limit():
    samples = time_path([[0.0, 0.0], [2.0, 0.5]], [1.0, 1.0], [1.0, 1.0], 0.01)
    _, q, dq, _ = arrays(samples)
    assert np.allclose(q[:, 1], q[:, 0] / 4)                   # synchronized: one path parameter
    assert np.abs(dq[:, 0]).max() == pytest.approx(1.0, rel=1e-5)


def test_a_short_piece_is_a_triangle_and_a_long_one_cruises():
    short, long_ = Trapezoid.fit(10.0, 1.0), Trapezoid.fit(0.5, 1.0)
    assert short.tc == 0 and short.at(short.ta)[1] == pytest.approx(1.0)
    assert long_.tc > 0 and long_.at(long_.ta + long_.tc / 2)[1] == 0.5
    assert long_.at(long_.duration) == (1.0, 0.0, 0.0)


def test_a_path_without_motion_is_one_sample():
    assert len(time_path([[0.1, 0.2], [0.1, 0.2]], [1, 1], [1, 1], 0.01)) == 1
