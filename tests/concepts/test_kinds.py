"""Exact examples per concept kind."""
from __future__ import annotations

import json
import math

import pytest

from setplan.concepts import (
    ArrayOf,
    Ball,
    Box,
    Composite,
    EmptyElement,
    Everything,
    FiniteSet,
    Instance,
    Interval,
    Pose,
    PoseRegion,
    Union,
    more_detailed,
    same_set,
)

POS = Ball("Vector", (0, 0, 0), 1)
Z, NZ, X = (0, 0, 1), (0, 0, -1), (1, 0, 0)


def cone(axis, direction, angle, position=POS, frame="world"):
    return PoseRegion("Pose", frame, position, axis, direction, angle)


# ------------------------------------------------------------------ pose regions
def test_pose_cone_same_axis():
    assert more_detailed(cone(Z, Z, 0.1), cone(Z, Z, 0.3))
    assert not more_detailed(cone(Z, Z, 0.3), cone(Z, Z, 0.1))
    tilted = (math.sin(0.1), 0, math.cos(0.1))
    assert more_detailed(cone(Z, tilted, 0.1), cone(Z, Z, 0.2 + 1e-12))
    assert not more_detailed(cone(Z, tilted, 0.1), cone(Z, Z, 0.19))


def test_pose_cone_across_body_axes():
    # "tool z points down exactly" leaves the tool's x axis anywhere on the horizontal
    # circle: inside "x within 90° of world z", not within 60° of it, nor near world x
    down = cone(Z, NZ, 0.0)
    assert more_detailed(down, cone(X, Z, math.pi / 2))
    assert not more_detailed(down, cone(X, Z, math.pi / 3))
    assert not more_detailed(down, cone(X, X, math.pi / 2))
    # the same set written with the opposite body axis and direction
    assert same_set(cone(Z, Z, 0.2), cone(NZ, NZ, 0.2))
    # z within 0.1 of z: -z is within 0.1 of -z, not within 0.05
    assert more_detailed(cone(Z, Z, 0.1), cone(NZ, NZ, 0.1))
    assert not more_detailed(cone(Z, Z, 0.1), cone(NZ, NZ, 0.05))
    # x axis at 90° of z: a cone of 0.1 around z for z puts x at 90° ± 0.1 of z
    assert more_detailed(cone(Z, Z, 0.1), cone(X, Z, math.pi / 2 + 0.1 + 1e-12))
    assert not more_detailed(cone(Z, Z, 0.1), cone(X, Z, math.pi / 2))


def test_pose_region_frames_positions_and_membership():
    box = Box("Vector", (-0.5, -0.5, -0.5), (0.5, 0.5, 0.5))
    assert more_detailed(cone(Z, Z, 0.1, box), cone(Z, Z, 0.1, POS))   # box corners at √0.75 < 1
    assert not more_detailed(cone(Z, Z, 0.1, POS), cone(Z, Z, 0.1, box))
    assert not more_detailed(cone(Z, Z, 0.1), cone(Z, Z, 0.1, frame="table"))
    up = Pose("world", (0.1, 0, 0), (1, 0, 0, 0))
    flipped = Pose("world", (0.1, 0, 0), (0, 1, 0, 0))          # 180° about x: z points down
    assert cone(Z, Z, 0.1).contains(up) and not cone(Z, Z, 0.1).contains(flipped)
    assert cone(Z, NZ, 0.0).contains(flipped)
    assert not cone(Z, Z, 0.1, frame="table").contains(up)
    assert not cone(Z, Z, math.pi).contains(Pose("world", (2, 0, 0)))


# ------------------------------------------------------------------ numeric
def test_ball_in_box_and_box_in_ball():
    box = Box("Vector", (0, 0), (4, 4))
    assert more_detailed(Ball("Vector", (2, 2), 2), box)
    assert not more_detailed(Ball("Vector", (2, 2), 2.01), box)
    assert more_detailed(Box("Vector", (1, 1), (3, 3)), Ball("Vector", (2, 2), math.sqrt(2)))
    assert not more_detailed(Box("Vector", (1, 1), (3, 3)), Ball("Vector", (2, 2), 1.4))
    assert not more_detailed(Ball("Vector", (2, 2), 1), Box("Vector", (0, 0, 0), (4, 4, 4)))
    assert not more_detailed(Interval("Real", 0, 1), Box("Real", (0,), (1,)))   # 1-tuples ≠ reals


def test_interval_and_finite_sets():
    assert more_detailed(FiniteSet("Real", [1, 2]), Interval("Real", 0, 2))
    assert not more_detailed(Interval("Real", 0, 2), FiniteSet("Real", [0, 1, 2]))
    assert same_set(Interval("Real", 1, 1), FiniteSet("Real", [1]))
    assert more_detailed(Interval("Real", 3, 2), FiniteSet("Real", []))      # both empty
    assert not Interval("Real", 0, 1).contains(True)


# ------------------------------------------------------------------ composites, arrays, ∅
BOX = Composite("Object", {"kind": FiniteSet("Symbol", ["box"])}, name="Box")
ROBOT = Composite("Manipulator", {"gripper": ArrayOf(BOX, 0, 1)}, name="Robot")


def test_composites_more_roles_and_ids():
    on_table = BOX.narrowed(place=FiniteSet("Symbol", ["table"]))
    assert more_detailed(on_table, BOX) and not more_detailed(BOX, on_table)
    assert more_detailed(BOX.narrowed(ids=["b1"]), BOX)
    assert not more_detailed(BOX, BOX.narrowed(ids=["b1"]))
    assert not more_detailed(BOX, ROBOT)


def test_arrays_with_empty_element():
    empty_hand = ArrayOf(BOX, 0, 0)
    holding = ArrayOf(BOX, 1, 1)
    assert more_detailed(empty_hand, ROBOT.roles["gripper"])
    assert more_detailed(holding, ROBOT.roles["gripper"])
    assert not more_detailed(ROBOT.roles["gripper"], holding)
    assert more_detailed(ArrayOf(FiniteSet("Object", []), 0, 5), empty_hand)   # only ()
    assert ROBOT.contains(Instance("Manipulator", "r1", {"gripper": ()}))
    box = Instance("Object", "b1", {"kind": "box"})
    robot = Instance("Manipulator", "r1", {"gripper": (box,)})
    assert ROBOT.contains(robot)
    assert not ROBOT.narrowed(gripper=empty_hand).contains(robot)
    nothing = EmptyElement("Object", {"holder": FiniteSet("Symbol", ["r1"])})
    no_obj = Instance("Object", "none@r1", {"holder": "r1"}, empty=True)
    assert nothing.contains(no_obj) and not BOX.contains(no_obj)
    assert not Everything("Object").contains(no_obj) and Everything("Object", True).contains(no_obj)
    assert more_detailed(nothing, Everything("Object", with_empty=True))
    assert not more_detailed(nothing, Everything("Object"))
    assert more_detailed(Union([BOX, nothing]), Everything("Object", with_empty=True))


# ------------------------------------------------------------------ instances
def test_instances_hash_equal_and_immutable():
    box = Instance("Object", "b1", {"kind": "box", "size": [1, 2]})
    same = Instance("Object", "b1", {"size": (1, 2), "kind": "box"})
    assert box == same and hash(box) == hash(same) and len({box, same}) == 1
    assert box["size"] == (1, 2)
    with pytest.raises(AttributeError):
        box.id = "b2"
    with pytest.raises(TypeError):
        Instance("Object", "x", {"bad": {"a": 1}})
    moved = box.with_roles(size=(2, 2))
    assert moved != box and box["size"] == (1, 2)
    assert Instance("Object", "b1", {}, empty=True) != Instance("Object", "b1", {})


def test_instance_json_round_trip_with_nesting():
    box = Instance("Object", "b1", {"kind": "box", "pose": Pose("world", (1.0, 2.0, 3.0))})
    robot = Instance("Manipulator", "r1", {"gripper": (box,), "q": (0.0, 0.5), "ok": True,
                                             "tool": None})
    none = Instance("Object", "none@r1", {"holder": "r1"}, empty=True)
    for inst in (box, robot, none):
        text = json.dumps(inst.to_json())
        back = Instance.from_json(json.loads(text))
        assert back == inst and hash(back) == hash(inst)
    assert Instance.from_json(json.loads(json.dumps(robot.to_json())))["gripper"][0]["pose"].position == (1.0, 2.0, 3.0)


def test_value_bases_tell_bools_from_numbers_with_and_without_numpy():
    """The fast paths (element types at C speed, numpy looked up only when loaded) keep the
    meaning: a Vector holds reals, True is no Integer, numpy scalars count."""
    import numpy as np

    from setplan.concepts.base import VALUE_BASES
    vector, integer, boolean = VALUE_BASES["Vector"], VALUE_BASES["Integer"], VALUE_BASES["Bool"]
    assert vector((1, 2.5)) and vector([]) and vector((np.int64(3), np.float32(0.5)))
    assert not vector((1, "a")) and not vector("12") and not vector((1, None))
    assert integer(3) and integer(np.int16(3)) and not integer(True) and not integer(2.0)
    assert boolean(True) and boolean(np.bool_(False)) and not boolean(1)


def test_pinned_values_keep_true_and_one_apart():
    from setplan import FiniteSet
    from setplan.goals import pin
    a, b = pin(True, FiniteSet("Bool", [True, False])), pin(1, FiniteSet("Integer", [1, 2]))
    assert a.contains(True) and not a.contains(False)
    assert b.contains(1) and not b.contains(2) and a is not b
