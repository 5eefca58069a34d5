"""The vision supplier's skill on L1: localize a thing with a wrist camera.

One operator per class of thing (objects, tools, fixtures), since a concept lives in one
base. The camera is only read, not consumed.
"""
from __future__ import annotations

from setplan import Composite, FiniteSet, InputRole, Instance, Operator, OutputRole

SENSOR = "Sensor"
LEVEL = "L1"
WRIST_CAMERA = Composite(SENSOR, {"kind": FiniteSet("Symbol", ["wrist-rgb"])}, name="WristCamera")
TARGET_BASES = {"localize": "Object", "localize_tool": "Tool", "localize_fixture": "Fixture"}


def camera_instance(name: str, kind: str = "wrist-rgb", mounted_on: str | None = None) -> Instance:
    return Instance(SENSOR, name, {"kind": kind, "mounted_on": mounted_on})


def _localize(b, ctx):
    return {"target": b["target"].with_roles(localized=True)}


def l1_operators() -> list[Operator]:
    ops = []
    for name, base in TARGET_BASES.items():
        target = Composite(base, {"location": FiniteSet("Symbol", ["table"]),
                                  "localized": FiniteSet("Bool", [False])}, name=f"Unlocalized{base}")
        ops.append(Operator(
            name, LEVEL, [InputRole("camera", WRIST_CAMERA, consumed=False), InputRole("target", target)],
            [OutputRole("target", Composite(base, {"localized": FiniteSet("Bool", [True])}))],
            _localize, description=f"estimate the pose of a {base.lower()} with a wrist camera"))
    return ops
