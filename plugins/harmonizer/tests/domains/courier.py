"""Test domain (a): a vehicle carries parcels (cargo: ArrayOf(Parcel, 0, 2)).

L0 is parcel-centric (process a parcel to its next stage, deliver it); L1 is vehicle-centric
(drive, load, unload, and treat: a station processes the parcels aboard). In the original
domain every L0 goal needs the parcel top-level, so L1 unloads and reloads between steps.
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

STATIONS = {"S1": 1, "S2": 2, "S3": 3}
LOCATIONS = ("A", "S1", "S2", "S3", "D")
LAST = 3

PARCEL = Composite("Parcel", {"at": Everything("Symbol"), "stage": Everything("Integer")}, name="Parcel")
VEHICLE = Composite("Vehicle", {"at": Everything("Symbol"),
                                "cargo": ArrayOf(PARCEL, 0, 2)}, name="Vehicle")
LOADED = Composite("Vehicle", {"at": Everything("Symbol"),
                               "cargo": ArrayOf(PARCEL, 1, 2)}, name="LoadedVehicle")


def done(pid: str) -> Composite:
    return Composite("Parcel", {"stage": FiniteSet("Integer", [LAST]), "at": FiniteSet("Symbol", ["D"])},
                     ids={pid}, name="delivered")


# ---------------------------------------------------------------- L0: parcel-centric
def _process(b, ctx):
    p = b["p"]
    return {"p": p.with_roles(stage=p["stage"] + 1)}


def _deliver(b, ctx):
    return {"p": b["p"].with_roles(at="D")}


def l0_operators() -> list[Operator]:
    return [
        Operator("process", "L0",
                 (InputRole("p", Composite("Parcel", {"stage": FiniteSet("Integer", range(LAST))})),),
                 (OutputRole("p", Composite("Parcel", {"stage": FiniteSet("Integer", range(1, LAST + 1))})),),
                 _process),
        Operator("deliver", "L0",
                 (InputRole("p", Composite("Parcel", {"stage": FiniteSet("Integer", [LAST])})),),
                 (OutputRole("p", Composite("Parcel", {"stage": FiniteSet("Integer", [LAST]),
                                                       "at": FiniteSet("Symbol", ["D"])})),),
                 _deliver),
    ]


# ---------------------------------------------------------------- L1: vehicle-centric
def _drive(b, ctx):
    return {"v": b["v"].with_roles(at=ctx.params["to"])}


def _drive_params(b, state):
    return [{"to": loc} for loc in LOCATIONS if loc != b["v"]["at"]]


def _load_ok(b, state):
    return b["p"]["at"] == b["v"]["at"] and len(b["v"]["cargo"]) < 2


def _load(b, ctx):
    v, p = b["v"], b["p"]
    return {"v": v.with_roles(cargo=v["cargo"] + (p.with_roles(at="aboard"),))}


def _unload_params(b, state):
    return [{"parcel": p.id} for p in b["v"]["cargo"]]


def _unload(b, ctx):
    v = b["v"]
    chosen = next(p for p in v["cargo"] if p.id == ctx.params["parcel"])
    rest = tuple(p for p in v["cargo"] if p.id != chosen.id)
    return {"v": v.with_roles(cargo=rest), "p": chosen.with_roles(at=v["at"])}


def _treat_ok(b, state):
    k = STATIONS.get(b["v"]["at"])
    return k is not None and any(p["stage"] == k - 1 for p in b["v"]["cargo"])


def _treat(b, ctx):
    v = b["v"]
    k = STATIONS[v["at"]]
    cargo = tuple(p.with_roles(stage=k) if p["stage"] == k - 1 else p for p in v["cargo"])
    return {"v": v.with_roles(cargo=cargo)}


def l1_operators() -> list[Operator]:
    return [
        Operator("drive", "L1", (InputRole("v", VEHICLE),), (OutputRole("v", VEHICLE),), _drive,
                 parameters=_drive_params),
        Operator("load", "L1", (InputRole("v", VEHICLE), InputRole("p", PARCEL)),
                 (OutputRole("v", LOADED),), _load, precondition=_load_ok),
        Operator("unload", "L1", (InputRole("v", LOADED),),
                 (OutputRole("v", VEHICLE), OutputRole("p", PARCEL)), _unload, parameters=_unload_params),
        Operator("treat", "L1", (InputRole("v", LOADED),), (OutputRole("v", LOADED),), _treat,
                 precondition=_treat_ok),
    ]


def initial(parcels: int = 2) -> State:
    items = [Instance("Parcel", f"p{i + 1}", {"at": "A", "stage": 0}) for i in range(parcels)]
    items.append(Instance("Vehicle", "v", {"at": "D", "cargo": ()}))
    return State(items)


def domain(parcels: int = 2) -> Domain:
    return Domain(
        name=f"courier-{parcels}",
        bases={"Parcel": ConceptBase("Parcel", "parcels to process and deliver"),
               "Vehicle": ConceptBase("Vehicle", "vehicles with cargo")},
        levels=["L0", "L1"], operators=l0_operators() + l1_operators(),
        initial=initial(parcels), goal=[done(f"p{i + 1}") for i in range(parcels)])
