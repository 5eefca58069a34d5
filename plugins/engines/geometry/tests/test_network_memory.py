"""What the geometric level remembers lives with the run, not the process: each world a cell
makes has its own network memory, which every later handle of that run shares, and a reach's
rest of the skill travels on its own output handle. Arms come from the kernel's services."""
from __future__ import annotations

import pytest
from setplan_geometry import network
from setplan_geometry.arms import arm_from, arm_models, arm_service
from setplan_geometry.state import GeoState
from setplan_geometry.twin import world_instance


class _Model:
    """A stand-in geometric model: the handles only keep it."""

    engine = None


def _state(x: float) -> GeoState:
    return GeoState({"a": (x,)}, {}, {"a": None}, {"a": None})


def test_each_world_has_its_own_memory_shared_along_its_run():
    w1, w2 = world_instance(_Model(), _state(0.0)), world_instance(_Model(), _state(0.0))
    h1, h2 = w1["geo"], w2["geo"]
    assert h1.memory is not h2.memory
    later = h1.with_state(_state(1.0), 7, rest="the rest")
    assert later.memory is h1.memory and later.rest == "the rest"
    assert h1.rest is None and later.with_state(_state(2.0)).rest is None   # a rest is one step's
    h1.memory.kind["pick"] = "grasp"
    assert "pick" not in h2.memory.kind
    assert not any(isinstance(v, network.NetworkMemory) for v in vars(network).values())   # no module global


def test_arm_models_come_from_the_services_with_a_clear_miss():
    made = []

    def factory():
        made.append(1)
        return "not a spec"

    services = {arm_service("m1"): factory, "pddl-schemas/x": object()}
    assert arm_models(services) == ["m1"]
    with pytest.raises(LookupError, match=r"arm model 'm2'.*installed arm models: m1"):
        arm_from(services, "m2")
    with pytest.raises(TypeError, match="not ArmSpec"):
        arm_from(services, "m1")
    assert made == [1]
