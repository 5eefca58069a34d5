"""L2 as a planning level (issue 15): networks of geometric steps, a sampled world, discovery.

One planned run (1 screw, original domain, L1 as the suppliers ship it, 5 cm noise) is shared:
every L1 step refines into `X.reach` steps and `X`; the one-arm upright placement of a box held
from below is refuted at L2 (IK and collisions) and the planner backtracks on L1; the world L2
plans in is the sampled one, and localize steps reveal it.
"""
from __future__ import annotations

import numpy as np
import pytest
from setplan_geometry.sampling import LOCALIZER_SIGMA_M, true_poses
from setplan_geometry.se3 import T_from_pose
from setplan_panda.model import arm_model

from setplan.cli import plan_once
from setplan.kernel import Kernel
from setplan.planning import validate_tree


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


@pytest.fixture(scope="module")
def run(kernel):
    return plan_once(kernel, "box-assembly", {"screws": 1}, False, ["L0", "L1", "L2"], 3, noise=0.05,
                     cell="dualarm-cell")


def _l1_nodes(nodes):
    for n in nodes:
        if n.level == "L1" and n.step is not None:
            yield n
        yield from _l1_nodes(n.children)


def _failures(nodes):
    for n in nodes:
        yield from n.failed
        yield from _failures(n.children)


def test_plan_is_valid_and_every_refinement_holds(run):
    _, result, report = run
    assert result.success, result.reason
    assert report is not None and report.valid, report.problem
    assert validate_tree(result).valid


def test_each_l1_step_refines_into_its_network(run):
    _, result, _ = run
    for node in _l1_nodes(result.tree):
        name = node.step.operator.name
        kids = [c.step.operator.name for c in node.children if c.step is not None]
        assert kids and kids[-1] == name, (node.label, kids)
        assert all(k == f"{name}.reach" for k in kids[:-1]), (node.label, kids)
    reaches = [s for s in result.plan if s.operator.name.endswith(".reach")]
    assert reaches and all("choice" in s.params and "via" in s.params for s in reaches)


def test_l2_refutes_the_one_arm_upright_placement(run):
    """Without the L1 shortcut L1 proposes setting the box down from below; L2 finds no
    collision-free way and the planner backtracks on L1 (the paper's discovery)."""
    _, result, _ = run
    assert result.levels["L1"].backtracks > 0
    places = [f for f in _failures(result.tree) if f.level == "L1" and f.step.startswith("place(")]
    assert places and all("L2" in f.reason for f in places)


def test_a_refuted_refinement_carries_the_refuted_pose(run, tmp_path):
    """The L2 failure that explains a failed L1 refinement hands its refuted configuration on
    (OperatorFailure.detail -> FailedRefinement.detail -> the plan file's failed[].detail): the
    arm, its joints at the pose that failed (one value per arm joint) and the colliding pair."""
    from setplan.plan_file import write_plan_json
    from setplan.testing import check_plan_file
    domain, result, report = run
    engine = domain.initial["world"]["geo"].model.engine
    places = [f for f in _failures(result.tree) if f.level == "L1" and f.step.startswith("place(")]
    posed = [f for f in places if f.detail is not None and "q" in f.detail]
    assert posed, [f.reason[:120] for f in places]
    for f in posed:
        d = f.detail
        assert d["arm"] in engine.spec and len(d["q"]) == len(engine.spec[d["arm"]].arm_joints)
        assert all(isinstance(v, float) for v in d["q"])
    # a release pose in collision names the pair, the same the reason names
    release = [f for f in posed if f.detail["what"] == "release pose in collision"]
    assert release and all(f.detail["pairs"] and str(tuple(f.detail["pairs"][0])) in f.reason for f in release)
    path = write_plan_json(tmp_path / "plan.json", result.to_json(valid=report.valid, validation=report.problem))
    data = check_plan_file(path)
    written = [f for n in _json_nodes(data["tree"]) for f in n["failed"] if "detail" in f]
    assert written and all(len(f["detail"].get("q", ())) in (0, 7) for f in written)


def _json_nodes(nodes):
    for n in nodes:
        yield n
        for f in n.get("failed", []):
            yield from _json_nodes(f.get("partial", []))
        yield from _json_nodes(n.get("children", []))


def test_the_planner_plans_in_the_sampled_world(run):
    domain, result, _ = run
    world = domain.initial["world"]
    truth = world["truth"]
    assert truth.noise == 0.05 and truth.seed == 3
    prior = world["geo"].state
    moved = [n for n in truth.names() if np.linalg.norm(truth.T(n)[:3, 3] - T_from_pose(prior.object_pose[n])[:3, 3]) > 1e-4]
    assert "box" in moved
    # the first localize of the box reveals its sampled pose, seen with the localizer's error
    node = next(n for n in result.steps_at("L2") if n.step.operator.name == "localize"
                and n.step.binding["target"].id == "box")
    after = next(o for o in node.outputs if o.id == "world")["geo"].state
    err = np.linalg.norm(T_from_pose(after.object_pose["box"])[:2, 3] - truth.T("box")[:2, 3])
    assert err < 6 * LOCALIZER_SIGMA_M
    assert np.allclose(true_poses(world)["box"], truth.T("box"))


def test_noise_zero_is_the_nominal_world(kernel):
    domain = kernel.compose("box-assembly", cell="dualarm-cell", levels=["L0", "L1", "L2"], optimize=False,
                            screws=1, noise=0.0, seed=5)
    world = domain.initial["world"]
    assert world["truth"].poses == ()
    prior = world["geo"].state
    assert all(np.allclose(T, T_from_pose(prior.object_pose[n])) for n, T in true_poses(world).items())


def test_seeds_sample_different_worlds(kernel):
    def box(seed):
        d = kernel.compose("box-assembly", cell="dualarm-cell", levels=["L0", "L1", "L2"], optimize=False,
                           screws=1, noise=0.05, seed=seed)
        return d.initial["world"]["truth"].T("box")[:3, 3]
    a, b = box(1), box(2)
    assert not np.allclose(a, b) and np.linalg.norm(a[:2] - b[:2]) <= 0.1 + 1e-9


def test_failure_memory_tells_geometric_worlds_apart(kernel):
    """Two states that look the same at L1 but hold different geometric worlds are different
    situations: a step refuted in one is not banned in the other."""
    from setplan.planning.hierarchical import HierarchicalPlanner
    a = kernel.compose("box-assembly", cell="dualarm-cell", levels=["L0", "L1", "L2"], optimize=False,
                       screws=1, noise=0.05, seed=1)
    b = kernel.compose("box-assembly", cell="dualarm-cell", levels=["L0", "L1", "L2"], optimize=False,
                       screws=1, noise=0.05, seed=2)
    planner = HierarchicalPlanner(a)
    same_l1 = {i for i in a.initial if i.base != "Geometry"} == {i for i in b.initial if i.base != "Geometry"}
    assert same_l1
    assert planner._situation("L1", a.initial) != planner._situation("L1", b.initial)


def test_the_engine_restricts_only_the_chosen_candidate_set():
    from setplan_dualarm_cell import operators_l2
    eng = operators_l2.engine(1, arm=arm_model()).engine
    try:
        eng.choice = (None, 1)
        assert eng.choose("grasp", ["g0", "g1", "g2"]) == ["g1"]
        assert eng.choice == ("grasp", 1)          # the first candidate set names the kind
        assert eng.choose("view", ["v0", "v1"]) == ["v0", "v1"]
        assert eng.choose("grasp", ["g0"]) == []    # no such candidate: the skill fails fast
    finally:
        eng.choice = None
    assert eng.choose("grasp", ["g0", "g1"]) == ["g0", "g1"]
