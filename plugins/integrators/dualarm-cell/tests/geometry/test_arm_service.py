"""The cell's arms come from what the kernel composed: the arm supplier's registered service,
so blocking that supplier makes L2 unavailable with an error that names the arm model; the
`arms` parameter mounts any installed models, one per station."""
from __future__ import annotations

import pytest
from setplan_geometry.arms import arm_service

from setplan.kernel import Kernel


def test_the_world_mounts_the_registered_arm_model_and_each_run_has_its_own_memory():
    kernel = Kernel.discover()
    d1 = kernel.compose("box-assembly", levels=["L0", "L1", "L2"], optimize=False, screws=1)
    d2 = kernel.compose("box-assembly", levels=["L0", "L1", "L2"], optimize=False, screws=1)
    spec = d1.services[arm_service("franka-panda")].get()
    h1, h2 = d1.initial.get("world")["geo"], d2.initial.get("world")["geo"]
    assert all(m.spec is spec for m in h1.model.engine.mounts.values())
    assert h1.memory is not h2.memory


@pytest.mark.parametrize("cell", ["dualarm-cell", "fixture-cell"])
def test_without_the_arm_supplier_l2_names_the_missing_arm_model(cell):
    kernel = Kernel.discover(block=["panda-arm", "ur5-arm"])
    with pytest.raises(LookupError, match=r"arm model 'panda'.*installed arm models: none"):
        kernel.compose("box-assembly", cell=cell, levels=["L0", "L1", "L2"], screws=1)


def test_the_arms_parameter_mounts_one_model_per_station():
    kernel = Kernel.discover()
    d = kernel.compose("box-assembly", levels=["L0", "L1", "L2"], optimize=False, screws=1, arms="ur5,panda")
    mounts = d.initial.get("world")["geo"].model.engine.mounts
    assert (mounts["left"].spec.model, mounts["right"].spec.model) == ("ur5", "franka-panda")
    assert mounts["left"].spec.dof == 6 and mounts["right"].spec.dof == 7
    engine = d.initial.get("world")["geo"].model.engine    # the UR5 stands on a stand, the Panda on the floor
    assert {n for n in engine.world.objects if n.startswith("stand_")} == {"stand_left"}
    assert engine.world.objects["stand_left"].size[2] == pytest.approx(mounts["left"].T_base[2, 3])
    arms = {a.id: a["model"] for a in d.initial if a.base == "Manipulator" and a.id in ("left", "right")}
    assert arms == {"left": "ur5", "right": "franka-panda"}


@pytest.mark.parametrize("arms, message", [("ur5", r"must name 2 arm models"),
                                           ("ur5,kuka", r"arm model 'kuka'.*installed arm models: franka-panda, ur5")])
def test_a_bad_arms_parameter_names_what_is_wrong(arms, message):
    with pytest.raises((ValueError, LookupError), match=message):
        Kernel.discover().compose("box-assembly", levels=["L0", "L1", "L2"], screws=1, arms=arms)
