"""Small multi-level domains with known answers, written for the planner tests.

courier: parcels between rooms. L0 `deliver(parcel)`; L1 `move(robot; to)`, `pick`, `drop`.
routes:  a robot crossing a map. L0 `go-north`/`go-south` to T; on L1 the northern corridor
         ends before T, so the first abstract plan (north) cannot be refined.
"""
from __future__ import annotations

from setplan import Composite, Domain, Everything, FiniteSet, InputRole, Instance, Operator, OutputRole, State
from setplan.concepts import ConceptBase

SYM = Everything("Symbol")
PARCEL = Composite("Parcel", name="Parcel")
PLACED = Composite("Parcel", {"at": SYM}, name="placed parcel")
ROBOT = Composite("Robot", name="Robot")
LOCATED = Composite("Robot", {"at": SYM}, name="located robot")
HANDS = Composite("Robot", {"at": SYM, "holding": Everything("Array[Symbol]")}, name="robot with hands")


def _bases(*names: str) -> dict:
    return {n: ConceptBase(n) for n in names}


# ------------------------------------------------------------------ courier
def courier(parcels=(("p1", "A", "B"), ("p2", "A", "C")), robots=(("r1", "A"),),
            rooms=("A", "B", "C")) -> Domain:
    """Robots carry one parcel at a time; moves are direct between any two rooms."""
    def deliver(b, ctx):
        p = b["parcel"]
        return {"parcel": p.with_roles(at=p["dest"])}

    def move(b, ctx):
        return {"robot": b["robot"].with_roles(at=ctx.params["to"])}

    def pick(b, ctx):
        r, p = b["robot"], b["parcel"]
        return {"robot": r.with_roles(holding=(p.id,)), "parcel": p.with_roles(at=r.id)}

    def drop(b, ctx):
        r, p = b["robot"], b["parcel"]
        return {"robot": r.with_roles(holding=()), "parcel": p.with_roles(at=r["at"])}

    ops = [
        Operator("deliver", "L0", (InputRole("parcel", PARCEL),), (OutputRole("parcel", PLACED),),
                 deliver, precondition=lambda b, s: b["parcel"]["at"] != b["parcel"]["dest"]),
        Operator("move", "L1", (InputRole("robot", LOCATED),), (OutputRole("robot", LOCATED),), move,
                 parameters=lambda b, s: [{"to": r} for r in rooms if r != b["robot"]["at"]]),
        Operator("pick", "L1", (InputRole("robot", HANDS), InputRole("parcel", PLACED)),
                 (OutputRole("robot", HANDS), OutputRole("parcel", PLACED)), pick,
                 precondition=lambda b, s: b["robot"]["holding"] == () and b["parcel"]["at"] == b["robot"]["at"]),
        Operator("drop", "L1", (InputRole("robot", HANDS), InputRole("parcel", PLACED)),
                 (OutputRole("robot", HANDS), OutputRole("parcel", PLACED)), drop,
                 precondition=lambda b, s: b["parcel"]["at"] == b["robot"].id),
    ]
    initial = State([Instance("Parcel", pid, {"at": at, "dest": dest}) for pid, at, dest in parcels]
                    + [Instance("Robot", rid, {"at": at, "holding": ()}) for rid, at in robots])
    goal = [Composite("Parcel", {"at": FiniteSet("Symbol", [dest])}, ids=[pid], name=f"{pid} at {dest}")
            for pid, _, dest in parcels]
    return Domain("courier", _bases("Parcel", "Robot"), ["L0", "L1"], ops, initial, goal)


# ------------------------------------------------------------------ routes
ROUTED = Composite("Robot", {"at": SYM, "via": SYM}, name="routed robot")
CORRIDORS = {"S": ("N", "Q"), "N": ("S",), "Q": ("S", "T"), "T": ("Q",)}   # N-T is blocked on L1
SIDE = {"S": "none", "N": "north", "Q": "south"}


def routes() -> Domain:
    def go(side):
        return lambda b, ctx: {"robot": b["robot"].with_roles(at="T", via=side)}

    def walk(b, ctx):
        r, to = b["robot"], ctx.params["to"]
        return {"robot": r.with_roles(at=to, via=SIDE.get(to, r["via"]))}

    ops = [
        Operator("go-north", "L0", (InputRole("robot", ROUTED),), (OutputRole("robot", ROUTED),), go("north")),
        Operator("go-south", "L0", (InputRole("robot", ROUTED),), (OutputRole("robot", ROUTED),), go("south")),
        Operator("walk", "L1", (InputRole("robot", ROUTED),), (OutputRole("robot", ROUTED),), walk,
                 parameters=lambda b, s: [{"to": n} for n in CORRIDORS[b["robot"]["at"]]]),
    ]
    initial = State([Instance("Robot", "r1", {"at": "S", "via": "none"})])
    goal = [Composite("Robot", {"at": FiniteSet("Symbol", ["T"])}, ids=["r1"], name="r1 at T")]
    return Domain("routes", _bases("Robot"), ["L0", "L1"], ops, initial, goal)


def courier_heuristic(goal, goal_holds):
    """Goal count, plus one per goal parcel not yet in a robot's hands (GBFS then heads
    straight for each parcel instead of wandering over goal-count plateaus)."""
    from setplan.state import unmatched_count

    def h(state):
        n = unmatched_count(state, goal)
        loose = sum(1 for c in goal if c.base == "Parcel" for p in state.of_base("Parcel")
                    if c.ids and p.id in c.ids and not c.contains(p) and not p["at"].startswith("r"))
        return float(n + loose)
    return h


# ------------------------------------------------------------------ workshop
STAGES = ("raw", "cut", "painted", "packed")


def workshop(items: int = 2) -> Domain:
    """Independent items, each taken through three stages (raw -> cut -> painted -> packed).

    L0 has one operator per stage, each binding only its item, so the items never interact:
    a search that multiplies the items' interleavings explodes (4^n states), one that does
    not needs a few expansions per item. On L1 every stage is a `prepare` then the stage's
    operator of the same name."""
    item = Composite("Item", {"stage": SYM, "prepared": Everything("Bool")}, name="Item")

    def at(stage: str) -> Composite:
        return Composite("Item", {"stage": FiniteSet("Symbol", [stage])}, name=f"{stage} item")

    def advance(stage: str, prepared: bool):
        def impl(b, ctx):
            return {"item": b["item"].with_roles(stage=stage, prepared=False)}

        def pre(b, s):
            return b["item"]["stage"] == STAGES[STAGES.index(stage) - 1] and (b["item"]["prepared"] or not prepared)
        return impl, pre

    ops = []
    for stage, name in zip(STAGES[1:], ("cut", "paint", "pack")):
        for level, prepared in (("L0", False), ("L1", True)):
            impl, pre = advance(stage, prepared)
            ops.append(Operator(name, level, (InputRole("item", item),), (OutputRole("item", at(stage)),),
                                impl, precondition=pre, description=f"take an item to stage {stage!r}"))
    ops.append(Operator(
        "prepare", "L1", (InputRole("item", item),),
        (OutputRole("item", Composite("Item", {"prepared": FiniteSet("Bool", [True])})),),
        lambda b, ctx: {"item": b["item"].with_roles(prepared=True)},
        precondition=lambda b, s: not b["item"]["prepared"] and b["item"]["stage"] != "packed"))
    names = [f"item{k:02d}" for k in range(1, items + 1)]
    initial = State([Instance("Item", n, {"stage": "raw", "prepared": False}) for n in names])
    goal = [Composite("Item", {"stage": FiniteSet("Symbol", ["packed"])}, ids=[n], name=f"{n} packed")
            for n in names]
    return Domain("workshop", _bases("Item"), ["L0", "L1"], ops, initial, goal)


# ------------------------------------------------------------------ painter
def painter() -> Domain:
    """A widget to finish red. L0 `finish_a` and `finish_b` both finish it (and, as L0 sees
    it, paint it red); on L1, `finish_a` paints it blue and nothing repaints a finished
    widget. The first abstract plan (finish_a) refines, but the goal cannot be closed after
    it: only backtracking that last, goal-closing step to finish_b finds the plan."""
    widget = Composite("Widget", name="widget")
    done = Composite("Widget", {"done": FiniteSet("Bool", [True])}, name="finished widget")

    def finisher(colour: str):
        return lambda b, ctx: {"widget": b["widget"].with_roles(done=True, paint=colour)}

    unfinished = lambda b, s: not b["widget"]["done"]
    ops = [Operator(name, level, (InputRole("widget", widget),), (OutputRole("widget", done),),
                    finisher(colour), precondition=unfinished)
           for name, level, colour in (("finish_a", "L0", "red"), ("finish_b", "L0", "red"),
                                       ("finish_a", "L1", "blue"), ("finish_b", "L1", "red"))]
    initial = State([Instance("Widget", "w", {"done": False, "paint": "none"})])
    goal = [Composite("Widget", {"done": FiniteSet("Bool", [True]), "paint": FiniteSet("Symbol", ["red"])},
                      ids=["w"], name="red widget")]
    return Domain("painter", _bases("Widget"), ["L0", "L1"], ops, initial, goal)
