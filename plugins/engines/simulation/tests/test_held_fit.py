"""The held-body fit (held.py) and the prior of a body that came off its seat (recovery.py),
on synthetic points: a box seen from above and one side is found where it slid to, and a body
that fell from a tilted seat is believed upright where its points are."""
import numpy as np
from setplan_sim.held import fit_box, surface_points
from setplan_sim.recovery import fallen_prior
from setplan_sim.se3 import make_T, rot_z

SIZE = np.array([0.16, 0.10, 0.06])


def _seen_faces(T, n=40):
    """Points on the top and the -y side of a box of SIZE at pose T (what a camera above it sees)."""
    hx, hy, hz = SIZE / 2
    u, v = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n))
    top = np.c_[hx * u.ravel(), hy * v.ravel(), np.full(u.size, hz)]
    side = np.c_[hx * u.ravel(), np.full(u.size, -hy), hz * v.ravel()]
    local = np.vstack([top, side])
    return local @ T[:3, :3].T + T[:3, 3]


def test_points_project_onto_the_box_surface():
    half = SIZE / 2
    q = surface_points(np.array([[0.0, 0.0, 0.01], [0.2, 0.0, 0.0]]), half)
    assert np.allclose(q, [[0.0, 0.0, half[2]], [half[0], 0.0, 0.0]])


def test_a_box_that_slid_15_mm_is_fitted_where_it_is():
    believed = make_T(rot_z(0.3), (0.45, 0.0, 0.52))
    truth = believed @ make_T(None, (0.015, 0.0, 0.0))
    T, rms = fit_box(_seen_faces(truth), SIZE, believed)
    assert rms < 0.001 and np.linalg.norm(T[:3, 3] - truth[:3, 3]) < 0.002


def test_a_body_off_a_tilted_seat_is_believed_upright_at_its_points():
    tilted = make_T(np.array([[0.82, 0, 0.57], [0, 1, 0], [-0.57, 0, 0.82]]), (0.45, 0.0, 0.52))
    pts = np.array([[0.40, -0.10, 0.21], [0.42, -0.08, 0.21], [0.41, -0.09, 0.20]])
    T = fallen_prior(tilted, pts, 0.01)
    assert np.allclose(T[:3, 2], [0, 0, 1]) and np.allclose(T[:2, 3], [0.41, -0.09])
    assert abs(T[2, 3] - 0.205) < 1e-9
