"""The product-centric model (level L0): parts as instances, coarse steps, the goal.

The designer thinks in parts: the lid gets attached to the box, screw i goes into hole i.
Where the parts are, who holds them, what is localized: not the designer's concern.
"""
from __future__ import annotations

from bisect import bisect_left

from setplan import (
    Composite,
    Everything,
    FiniteSet,
    InputRole,
    Instance,
    Operator,
    OutputRole,
    ProductModel,
)

OBJECT = "Object"
LEVEL = "L0"


def screw_id(i: int, n_screws: int = 0) -> str:
    """`screw_07`, or `screw_007` among 100 or more: zero-padded to the count's width, so the
    text order of the ids (how states list instances) is their numeric order for any count."""
    return f"screw_{i:0{max(2, len(str(n_screws)))}d}"


def part_instances(n_screws: int, sizes: dict[str, tuple[float, float, float]] | None = None) -> list[Instance]:
    """The parts; each carries its `size` (x, y, z in metres) from the product file, which is
    where the geometric level and the simulation read object sizes from."""
    sizes = sizes or {}

    def sized(kind: str, roles: dict) -> dict:
        return {**roles, "size": tuple(sizes[kind])} if kind in sizes else roles
    box = Instance(OBJECT, "box", sized("box", {"kind": "box", "lid": None, "filled": ()}))
    lid = Instance(OBJECT, "lid", sized("lid", {"kind": "lid"}))
    screws = [Instance(OBJECT, screw_id(i, n_screws), sized("screw", {"kind": "screw", "hole": i, "location": "magazine"}))
              for i in range(1, n_screws + 1)]
    return [box, lid, *screws]


BOX = Composite(OBJECT, {"kind": FiniteSet("Symbol", ["box"]), "lid": Everything("Symbol"),
                         "filled": Everything("Vector")}, name="Box")
LID = Composite(OBJECT, {"kind": FiniteSet("Symbol", ["lid"])}, name="Lid")
SCREW = Composite(OBJECT, {"kind": FiniteSet("Symbol", ["screw"]), "location": Everything("Symbol")},
                  name="Screw")


def _assemble(inputs, ctx):
    return {"box": inputs["box"].with_roles(lid=inputs["lid"].id)}


def with_hole(filled: tuple, hole) -> tuple:
    """The sorted `filled` with `hole` in its place: one copy per step (a set and a sort of
    every filled hole made each insertion cost O(N log N) in Python, 1000 screws quadratic)."""
    filled = tuple(filled)
    i = bisect_left(filled, hole)
    return filled if i < len(filled) and filled[i] == hole else filled[:i] + (hole,) + filled[i:]


def _insert(inputs, ctx):
    box, screw = inputs["box"], inputs["screw"]
    filled = with_hole(box["filled"], screw["hole"])
    return {"box": box.with_roles(filled=filled), "screw": screw.with_roles(location="hole")}


# what insert_screw takes: a screw still in the magazine. Said by the role's concept, not only
# by the precondition, so that grounding (which indexes states by concept membership) offers
# the screws left, not every screw - with the precondition alone, the k-th insertion of N
# tested the k screws already in their holes again (N^2/2 tests at N screws)
SCREW_IN_MAGAZINE = Composite(OBJECT, {"kind": FiniteSet("Symbol", ["screw"]),
                                       "location": FiniteSet("Symbol", ["magazine"])}, name="Screw")


def l0_operators() -> list[Operator]:
    assemble = Operator(
        "assemble_lid", LEVEL,
        [InputRole("box", BOX), InputRole("lid", LID)],
        [OutputRole("box", Composite(OBJECT, {"lid": Everything("Symbol"), "filled": Everything("Vector")}))],
        _assemble, precondition=lambda b, s: b["box"]["lid"] is None,
        description="attach the lid to the box")
    insert = Operator(
        "insert_screw", LEVEL,
        [InputRole("box", BOX), InputRole("screw", SCREW_IN_MAGAZINE)],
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
    screws = [Composite(OBJECT, {"location": FiniteSet("Symbol", ["hole"])}, ids=[screw_id(i, n_screws)],
                        name=f"Inserted{screw_id(i, n_screws)}") for i in range(1, n_screws + 1)]
    return [box, *screws]


def product_model(n_screws: int, spec) -> ProductModel:
    """The product model of `spec` (a validated ProductSpec) with `n_screws` screws."""
    if isinstance(n_screws, bool) or not isinstance(n_screws, int) or not spec.min_screws <= n_screws <= spec.max_screws:
        raise ValueError(f"{spec.source}: screws must be {spec.min_screws}..{spec.max_screws} "
                         f"(screws.min..screws.max of the product file), got {n_screws!r}")
    return ProductModel(spec.name, tuple(part_instances(n_screws, spec.part_sizes)), tuple(goal(n_screws)),
                        tuple(l0_operators()), {"screws": n_screws, "part_sizes": spec.part_sizes},
                        bodies=dict(spec.bodies))
