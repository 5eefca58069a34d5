"""The product-centric model (level L0): parts as instances, coarse steps, the goal.

The designer thinks in parts: the lid gets attached to the box, screw i goes into hole i.
Where the parts are, who holds them, what is localized: not the designer's concern.
"""
from __future__ import annotations

from setplan import (Composite, Everything, FiniteSet, InputRole, Instance, Operator, OutputRole,
                     ProductModel)

OBJECT = "Object"
LEVEL = "L0"


def screw_id(i: int) -> str:
    return f"screw_{i:02d}"


def part_instances(n_screws: int) -> list[Instance]:
    box = Instance(OBJECT, "box", {"kind": "box", "lid": None, "filled": ()})
    lid = Instance(OBJECT, "lid", {"kind": "lid"})
    screws = [Instance(OBJECT, screw_id(i), {"kind": "screw", "hole": i, "location": "magazine"})
              for i in range(1, n_screws + 1)]
    return [box, lid, *screws]


BOX = Composite(OBJECT, {"kind": FiniteSet("Symbol", ["box"]), "lid": Everything("Symbol"),
                         "filled": Everything("Vector")}, name="Box")
LID = Composite(OBJECT, {"kind": FiniteSet("Symbol", ["lid"])}, name="Lid")
SCREW = Composite(OBJECT, {"kind": FiniteSet("Symbol", ["screw"]), "location": Everything("Symbol")},
                  name="Screw")


def _assemble(inputs, ctx):
    return {"box": inputs["box"].with_roles(lid=inputs["lid"].id)}


def _insert(inputs, ctx):
    box, screw = inputs["box"], inputs["screw"]
    filled = tuple(sorted(set(box["filled"]) | {screw["hole"]}))
    return {"box": box.with_roles(filled=filled), "screw": screw.with_roles(location="hole")}


def l0_operators() -> list[Operator]:
    assemble = Operator(
        "assemble_lid", LEVEL,
        [InputRole("box", BOX), InputRole("lid", LID)],
        [OutputRole("box", Composite(OBJECT, {"lid": Everything("Symbol"), "filled": Everything("Vector")}))],
        _assemble, precondition=lambda b, s: b["box"]["lid"] is None,
        description="attach the lid to the box")
    insert = Operator(
        "insert_screw", LEVEL,
        [InputRole("box", BOX), InputRole("screw", SCREW)],
        [OutputRole("box", Composite(OBJECT, {"lid": Everything("Symbol"), "filled": Everything("Vector")})),
         OutputRole("screw", Composite(OBJECT, {"location": Everything("Symbol")}))],
        _insert,
        precondition=lambda b, s: b["box"]["lid"] is not None and b["screw"]["location"] == "magazine"
        and b["screw"]["hole"] not in b["box"]["filled"],
        description="insert screw i into hole i of the lidded box")
    return [assemble, insert]


def goal(n_screws: int) -> list:
    holes = tuple(range(1, n_screws + 1))
    box = Composite(OBJECT, {"lid": FiniteSet("Symbol", ["lid"]), "filled": FiniteSet("Vector", [holes])},
                    ids=["box"], name="AssembledBox")
    screws = [Composite(OBJECT, {"location": FiniteSet("Symbol", ["hole"])}, ids=[screw_id(i)],
                        name=f"Inserted{screw_id(i)}") for i in range(1, n_screws + 1)]
    return [box, *screws]


def product_model(n_screws: int, spec) -> ProductModel:
    if not spec.min_screws <= n_screws <= spec.max_screws:
        raise ValueError(f"{spec.source}: screws must be {spec.min_screws}..{spec.max_screws}, got {n_screws}")
    return ProductModel(spec.name, tuple(part_instances(n_screws)), tuple(goal(n_screws)),
                        tuple(l0_operators()), {"screws": n_screws, "part_sizes": spec.part_sizes})
