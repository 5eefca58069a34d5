"""Test domain (d): items nested two levels deep (item in crate on truck), goal on items only.

L0 is item-centric (the designer's view): move an item to a place, process it at the
station of its next stage. L1 is truck-centric (the suppliers' view): drive a truck along its
route, pack an item into a crate, load the crate onto a truck, unload, unpack, and treat (the
station treats the items in the crate aboard). Where an item is, while packed, only its
holders say: the models declare it with `inherits=("at",)` (on the crate's array for items,
on the Crate base for crates on a truck), so the harmonized domain reads a packed item's
`at` through its crate and truck.

Layouts: "routes" (default) gives item k its own start A<k>, crate and truck (waiting
there), and a truck reaches only its own start, so items are independent (trucks meet only
at the stations and at D, where moving an item to another crate costs what it saves); "shared" puts every item at A1 with
crates of two and one truck that takes all crates: then one truck carries several crates
and several items, which binds a holder through an element that is not the abstract
step's.
"""
from __future__ import annotations

from setplan import (
    ArrayOf,
    Composite,
    ConceptBase,
    Domain,
    Everything,
    FiniteSet,
    InputRole,
    Instance,
    Operator,
    OutputRole,
    State,
)

LAST = 2                                   # stages 0 -> 1 at S1 -> 2 at S2
STATIONS = {"S1": 1, "S2": 2}
COMMON = ("S1", "S2", "D")
CRATE_CAPACITY = 2

ITEM = Composite("Item", {"at": Everything("Symbol"), "stage": Everything("Integer")}, name="Item")
CRATE = Composite("Crate", {"at": Everything("Symbol"),
                            "items": ArrayOf(ITEM, 0, CRATE_CAPACITY, inherits=("at",))}, name="Crate")
FULL_CRATE = Composite("Crate", {"at": Everything("Symbol"),
                                 "items": ArrayOf(ITEM, 1, CRATE_CAPACITY, inherits=("at",))},
                       name="FilledCrate")
TRUCK = Composite("Truck", {"at": Everything("Symbol"), "route": Everything("Symbol"),
                            "capacity": Everything("Integer"), "load": ArrayOf(CRATE, 0, None)},
                  name="Truck")
LOADED = Composite("Truck", {"at": Everything("Symbol"), "route": Everything("Symbol"),
                             "capacity": Everything("Integer"), "load": ArrayOf(CRATE, 1, None)},
                   name="LoadedTruck")


def delivered(iid: str) -> Composite:
    return Composite("Item", {"stage": FiniteSet("Integer", [LAST]), "at": FiniteSet("Symbol", ["D"])},
                     ids={iid}, name="delivered")


# ---------------------------------------------------------------- L0: item-centric
def _move(b, ctx):
    return {"i": b["i"].with_roles(at=ctx.params["to"])}


def _move_params(b, state):
    return [{"to": to} for to in COMMON if to != b["i"]["at"]]


def _process_ok(b, state):
    return STATIONS.get(b["i"]["at"]) == b["i"]["stage"] + 1


def _process(b, ctx):
    return {"i": b["i"].with_roles(stage=b["i"]["stage"] + 1)}


def l0_operators() -> list[Operator]:
    return [
        Operator("move", "L0", (InputRole("i", ITEM),), (OutputRole("i", ITEM),), _move,
                 parameters=_move_params),
        Operator("process", "L0",
                 (InputRole("i", Composite("Item", {"stage": FiniteSet("Integer", range(LAST)),
                                                    "at": Everything("Symbol")})),),
                 (OutputRole("i", Composite("Item", {"stage": FiniteSet("Integer", range(1, LAST + 1))})),),
                 _process, precondition=_process_ok),
    ]


# ---------------------------------------------------------------- L1: truck-centric
def _drive(b, ctx):
    return {"t": b["t"].with_roles(at=ctx.params["to"])}


def _drive_params(b, state):
    t = b["t"]
    return [{"to": to} for to in (t["route"],) + COMMON if to != t["at"]]


def _pack_ok(b, state):
    return b["c"]["at"] == b["i"]["at"] and len(b["c"]["items"]) < CRATE_CAPACITY


def _pack(b, ctx):
    c = b["c"]
    return {"c": c.with_roles(items=c["items"] + (b["i"].with_roles(at="in-crate"),))}


def _unpack_params(b, state):
    return [{"item": i.id} for i in b["c"]["items"]]


def _unpack(b, ctx):
    c = b["c"]
    chosen = next(i for i in c["items"] if i.id == ctx.params["item"])
    rest = tuple(i for i in c["items"] if i.id != chosen.id)
    return {"c": c.with_roles(items=rest), "i": chosen.with_roles(at=c["at"])}


def _load_ok(b, state):
    t, c = b["t"], b["c"]
    return c["at"] == t["at"] and len(t["load"]) < t["capacity"]


def _load(b, ctx):
    t = b["t"]
    return {"t": t.with_roles(load=t["load"] + (b["c"].with_roles(at="on-truck"),))}


def _unload_params(b, state):
    return [{"crate": c.id} for c in b["t"]["load"]]


def _unload(b, ctx):
    t = b["t"]
    chosen = next(c for c in t["load"] if c.id == ctx.params["crate"])
    rest = tuple(c for c in t["load"] if c.id != chosen.id)
    return {"t": t.with_roles(load=rest), "c": chosen.with_roles(at=t["at"])}


def _treat_ok(b, state):
    k = STATIONS.get(b["t"]["at"])
    return k is not None and any(i["stage"] == k - 1 for c in b["t"]["load"] for i in c["items"])


def _treat(b, ctx):
    t = b["t"]
    k = STATIONS[t["at"]]
    load = tuple(c.with_roles(items=tuple(i.with_roles(stage=k) if i["stage"] == k - 1 else i
                                          for i in c["items"])) for c in t["load"])
    return {"t": t.with_roles(load=load)}


def l1_operators() -> list[Operator]:
    return [
        Operator("drive", "L1", (InputRole("t", TRUCK),), (OutputRole("t", TRUCK),), _drive,
                 parameters=_drive_params),
        Operator("pack", "L1", (InputRole("c", CRATE), InputRole("i", ITEM)),
                 (OutputRole("c", FULL_CRATE),), _pack, precondition=_pack_ok),
        Operator("unpack", "L1", (InputRole("c", FULL_CRATE),),
                 (OutputRole("c", CRATE), OutputRole("i", ITEM)), _unpack, parameters=_unpack_params),
        Operator("load", "L1", (InputRole("t", TRUCK), InputRole("c", CRATE)),
                 (OutputRole("t", LOADED),), _load, precondition=_load_ok),
        Operator("unload", "L1", (InputRole("t", LOADED),),
                 (OutputRole("t", TRUCK), OutputRole("c", CRATE)), _unload, parameters=_unload_params),
        Operator("treat", "L1", (InputRole("t", LOADED),), (OutputRole("t", LOADED),), _treat,
                 precondition=_treat_ok),
    ]


def initial(items: int = 1, layout: str = "routes") -> State:
    if layout not in ("routes", "shared"):
        raise ValueError(f"depot: unknown layout {layout!r} (routes or shared)")
    out = []
    if layout == "routes":
        for k in range(1, items + 1):
            out.append(Instance("Item", f"i{k}", {"at": f"A{k}", "stage": 0}))
            out.append(Instance("Crate", f"c{k}", {"at": f"A{k}", "items": ()}))
            out.append(Instance("Truck", f"t{k}", {"at": f"A{k}", "route": f"A{k}", "capacity": 1, "load": ()}))
    else:
        crates = (items + CRATE_CAPACITY - 1) // CRATE_CAPACITY
        out += [Instance("Item", f"i{k}", {"at": "A1", "stage": 0}) for k in range(1, items + 1)]
        out += [Instance("Crate", f"c{k}", {"at": "A1", "items": ()}) for k in range(1, crates + 1)]
        out.append(Instance("Truck", "t1", {"at": "D", "route": "A1", "capacity": crates, "load": ()}))
    return State(out)


def bases() -> dict[str, ConceptBase]:
    return {"Item": ConceptBase("Item", "things the product is made of"),
            # a crate on a truck is where the truck is (declared on the base this time)
            "Crate": ConceptBase("Crate", "crates that hold items", inherits=("at",)),
            "Truck": ConceptBase("Truck", "trucks that carry crates")}


def domain(items: int = 1, layout: str = "routes") -> Domain:
    return Domain(name=f"depot-{layout}-{items}", bases=bases(), levels=["L0", "L1"],
                  operators=l0_operators() + l1_operators(), initial=initial(items, layout),
                  goal=[delivered(f"i{k}") for k in range(1, items + 1)])
