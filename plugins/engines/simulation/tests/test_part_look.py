"""The look after an insertion (checks.beyond): a part whose points lie beyond its body's came
out; one among them, or one too little of which is seen, is not judged out."""
import numpy as np
from setplan_sim.checks import beyond

BOX = np.random.default_rng(0).uniform([0.40, -0.05, 0.50], [0.56, 0.05, 0.56], (500, 3))


def test_a_part_in_its_body_is_not_out():
    assert beyond(np.full((9, 3), [0.45, 0.01, 0.555]), BOX) is None


def test_a_part_on_the_table_beside_it_is_out():
    gap = beyond(np.full((18, 3), [0.45, 0.01, 0.206]), BOX)
    assert gap is not None and abs(gap - (0.50 - 0.03 - 0.206)) < 0.005


def test_too_few_points_say_nothing():
    assert beyond(np.full((2, 3), [0.45, 0.01, 0.206]), BOX) is None
