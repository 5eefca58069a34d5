"""The "sim" executor closes the loop: L2 plans run in the SAPIEN cell from estimated poses,
and a world that changed after it was localized is detected and recovered by re-planning.

Both runs share the session's SimCell (reset by the executor). Ground truth is read only to
set up the fault and to check the end result."""
import numpy as np
import pytest
from setplan_dualarm_cell import layout as L
from setplan_sim.executor import SimExecutor

from setplan import Kernel
from setplan.planning import plan

LID_IN_BOX = np.array([0.0, 0.0, L.BOX_SIZE[2] / 2 + L.LID_SIZE[2] / 2])
OBJECT_SIZES = {n: L.DEFAULT_SIZES[n] for n in ("box", "lid", "screwdriver", "magazine")}


@pytest.fixture(scope="session")
def kernel():
    return Kernel.discover()


def _domain(kernel):
    return kernel.compose("box-assembly", cell="dualarm-cell", levels=["L0", "L1", "L2"], screws=1, noise=0.05, seed=0)


def _assert_goal_in_sim(cell):
    T_box, T_lid = cell.ground_truth_pose("box"), cell.ground_truth_pose("lid")
    T_rel = np.linalg.inv(T_box) @ T_lid
    assert cell.assembled and np.linalg.norm(T_rel[:3, 3] - LID_IN_BOX) < 0.004
    assert cell.screw_parent["screw_0"][0] == "box" and cell.filled == {0: "screw_0"}
    tip = (cell.screw_T("screw_0") @ [0, 0, -L.SCREW_SIZE[2] / 2, 1])[:3]
    hole = cell.hole_T(0)[:3, 3]
    assert np.linalg.norm(tip - (hole - cell.hole_T(0)[:3, 2] * (L.SCREW_SIZE[2] - 0.002))) < 1e-3


def test_full_run_reaches_the_goal_in_the_cell(kernel, cell):
    domain = _domain(kernel)
    ex = SimExecutor(domain, seed=0, cell=cell)
    result = plan(domain, executor=ex)
    assert result.success, result.reason
    rep = ex.report()
    assert all(s["ok"] for s in rep["steps"]), rep["steps"]
    assert len(rep["steps"]) == result.plan_length
    assert rep["goal_in_sim"] is True and ex.goal_holds()
    assert rep["goal_check"]["lid_on_box"] and rep["goal_check"]["screws_in_box"] == 1
    _assert_goal_in_sim(cell)
    # the planner saw estimates only: every one logged, all within 1 cm / 3 deg of the truth
    obs = [r for r in rep["localization"] if r["phase"] == "observe"]
    assert {r["object"] for r in obs} == {"box", "lid", "screwdriver", "magazine"}
    assert all(r["error_mm"] < 10 and r["error_deg"] < 3 for r in rep["localization"])


def _shift_away(cell, name="box", d=0.09):
    """A shift of `d` that keeps the object on the table and clear of the others (test setup)."""
    T = cell.ground_truth_pose(name)
    half = np.linalg.norm(OBJECT_SIZES[name][:2]) / 2
    lo = np.array(L.TABLE_CENTER[:2]) - np.array(L.TABLE_SIZE[:2]) / 2 + half + 0.01
    hi = np.array(L.TABLE_CENTER[:2]) + np.array(L.TABLE_SIZE[:2]) / 2 - half - 0.01
    for v in ((-d, 0), (d, 0), (0, -d), (0, d)):
        p = T[:2, 3] + v
        if np.any(p < lo) or np.any(p > hi):
            continue
        clear = all(np.linalg.norm(p - cell.ground_truth_pose(o)[:2, 3])
                    > half + np.linalg.norm(OBJECT_SIZES[o][:2]) / 2 + 0.02 for o in OBJECT_SIZES if o != name)
        if clear:
            return (v[0], v[1], 0.0)
    raise AssertionError("no free spot to move the box to")


class FaultyWorld(SimExecutor):
    """Moves the box once, after it was localized and before the first grasp on it."""

    moved = None

    def execute(self, step, state, predicted):
        if self.moved is None and step.operator.name == "pick" and step.binding["object"].id == "box":
            self.moved = _shift_away(self.cell)
            self.cell.move_object("box", self.moved)
        return super().execute(step, state, predicted)


def test_object_moved_after_localization_is_detected_and_recovered(kernel, cell):
    domain = _domain(kernel)
    ex = FaultyWorld(domain, seed=0, cell=cell)
    result = plan(domain, executor=ex)
    assert ex.moved is not None
    picks = [s for s in ex.report()["steps"] if s["skill"] == "pick" and "object=box" in s["step"]]
    assert not picks[0]["ok"] and "grasp" in picks[0]["failure"], picks[0]
    assert picks[1]["ok"]
    assert result.success, result.reason
    assert result.levels["L2"].backtracks >= 1 and result.backtracks >= 1
    recover = [r for r in ex.report()["localization"] if r["phase"] == "recover" and r["object"] == "box"]
    assert recover and recover[0]["error_mm"] < 10          # re-localized where it really is
    _assert_goal_in_sim(cell)


def test_the_original_domain_runs_and_relocalizes_the_box_with_its_lid(kernel, cell):
    """The robot-centric domain puts the lidded box down and picks it again: the depth camera
    localizes box and lid as one body (its pose, not the planner's belief, is picked from)."""
    domain = kernel.compose("box-assembly", cell="dualarm-cell", levels=["L0", "L1", "L2"], screws=1, noise=0.05,
                            seed=0, optimize=False)
    ex = SimExecutor(domain, seed=0, cell=cell)
    result = plan(domain, executor=ex)
    assert result.success, result.reason
    joint = [r for r in ex.report()["localization"] if "with what sits on it" in r["source"]]
    assert joint and all(r["object"] == "box" and r["error_mm"] < 5 for r in joint)
    _assert_goal_in_sim(cell)



class DoubtedLiddedBox(SimExecutor):
    """The first joint registration of the lidded box (box and lid as one body) answers 5 cm
    above the table, and the first pick of the lidded box is stopped before it moves (as a
    failed grasp would be): what the recovery then looks at is what this test is about."""

    wrong_left = 1
    stopped = False

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        real = self.vision.localize

        def localize(points, specs, priors, *rest, **kw):
            out = dict(real(points, specs, priors, *rest, **kw))
            joint = [s.name for s in specs if s.name == "box" and s.size[2] > L.BOX_SIZE[2] + 1e-6]
            if joint and joint[0] in out and self.wrong_left > 0:
                self.wrong_left -= 1
                e = out[joint[0]]
                T = e.pose.copy()
                T[2, 3] += 0.05
                out[joint[0]] = type(e)(T, e.fitness, e.rmse, e.n_points, e.source)
            return out

        self.vision = type(self.vision)(**{**vars(self.vision), "localize": localize})

    def execute(self, step, state, predicted):
        if (not self.stopped and step.operator.name == "pick" and step.binding["object"].id == "box"
                and self._geo(state).children("box")):
            self.stopped = True
            self._fail(state, [], "pick box: stopped by the test")
        return super().execute(step, state, predicted)


def test_a_lidded_box_is_localized_again_after_a_bad_registration_and_after_a_failed_pick(kernel, cell):
    """A joint registration that cannot be right (off the table) is followed by another picture,
    not by the prior; and recovery looks again at what rests on the table, a body with a part
    seated on it included, so the re-plan picks the box where it really is."""
    domain = kernel.compose("box-assembly", cell="dualarm-cell", levels=["L0", "L1", "L2"], screws=1, noise=0.05,
                            seed=0, optimize=False)
    ex = DoubtedLiddedBox(domain, seed=0, cell=cell)
    result = plan(domain, executor=ex)
    rep = ex.report()
    assert ex.wrong_left == 0 and ex.stopped
    assert any(r["object"] == "box" and "upright" in r["reason"] for r in rep["rejected_estimates"])
    joint = [r for r in rep["localization"] if "with what sits on it" in r["source"]]
    assert {r["phase"] for r in joint} >= {"localize box", "recover"}, joint
    assert all(r["error_mm"] < 5 for r in joint), joint
    assert result.success, result.reason
    _assert_goal_in_sim(cell)
