"""Test domain (b): a crane's hook holds a beam (hook: ArrayOf(Beam, 0, 1)).

L0 is beam-centric (blast, prime, paint, store); L1 is crane-centric (swing, hoist, lower,
work: the zone's treatment applies to the hanging beam). The original must lower the beam
after every treatment so that the beam is a top-level Beam again.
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

FINISHES = ("raw", "blasted", "primed", "painted")
ZONE_RESULT = {"blast": "blasted", "prime": "primed", "paint": "painted"}
ZONES = ("yard", "blast", "prime", "paint", "store")

BEAM = Composite("Beam", {"at": Everything("Symbol"), "finish": Everything("Symbol")}, name="Beam")
CRANE = Composite("Crane", {"zone": Everything("Symbol"), "hook": ArrayOf(BEAM, 0, 1)}, name="Crane")
HANGING = Composite("Crane", {"zone": Everything("Symbol"), "hook": ArrayOf(BEAM, 1, 1)}, name="CraneWithBeam")
FREE = Composite("Crane", {"zone": Everything("Symbol"), "hook": ArrayOf(BEAM, 0, 0)}, name="FreeCrane")


def _finish(*names):
    return FiniteSet("Symbol", names)


def _step_op(name: str, before: str, after: str) -> Operator:
    def impl(b, ctx):
        return {"b": b["b"].with_roles(finish=after)}
    return Operator(name, "L0", (InputRole("b", Composite("Beam", {"finish": _finish(before)})),),
                    (OutputRole("b", Composite("Beam", {"finish": _finish(after)})),), impl)


def _store(b, ctx):
    return {"b": b["b"].with_roles(at="store")}


def l0_operators() -> list[Operator]:
    return [_step_op("blast", "raw", "blasted"), _step_op("prime", "blasted", "primed"),
            _step_op("paint", "primed", "painted"),
            Operator("store", "L0", (InputRole("b", Composite("Beam", {"finish": _finish("painted")})),),
                     (OutputRole("b", Composite("Beam", {"finish": _finish("painted"),
                                                         "at": FiniteSet("Symbol", ["store"])})),),
                     _store)]


def _swing(b, ctx):
    return {"c": b["c"].with_roles(zone=ctx.params["to"])}


def _hoist(b, ctx):
    return {"c": b["c"].with_roles(hook=(b["b"].with_roles(at="hook"),))}


def _lower(b, ctx):
    c = b["c"]
    return {"c": c.with_roles(hook=()), "b": c["hook"][0].with_roles(at=c["zone"])}


def _work_ok(b, state):
    c = b["c"]
    after = ZONE_RESULT.get(c["zone"])
    return after is not None and FINISHES.index(c["hook"][0]["finish"]) == FINISHES.index(after) - 1


def _work(b, ctx):
    c = b["c"]
    return {"c": c.with_roles(hook=(c["hook"][0].with_roles(finish=ZONE_RESULT[c["zone"]]),))}


def l1_operators() -> list[Operator]:
    return [
        Operator("swing", "L1", (InputRole("c", CRANE),), (OutputRole("c", CRANE),), _swing,
                 parameters=lambda b, s: [{"to": z} for z in ZONES if z != b["c"]["zone"]]),
        Operator("hoist", "L1", (InputRole("c", FREE), InputRole("b", BEAM)), (OutputRole("c", HANGING),),
                 _hoist, precondition=lambda b, s: b["b"]["at"] == b["c"]["zone"]),
        Operator("lower", "L1", (InputRole("c", HANGING),), (OutputRole("c", FREE), OutputRole("b", BEAM)),
                 _lower),
        Operator("work", "L1", (InputRole("c", HANGING),), (OutputRole("c", HANGING),), _work,
                 precondition=_work_ok, cost=2.0),
    ]


def domain(beams: int = 1) -> Domain:
    items = [Instance("Beam", f"b{i + 1}", {"at": "yard", "finish": "raw"}) for i in range(beams)]
    items.append(Instance("Crane", "c", {"zone": "store", "hook": ()}))
    goal = [Composite("Beam", {"finish": _finish("painted"), "at": FiniteSet("Symbol", ["store"])},
                      ids={f"b{i + 1}"}) for i in range(beams)]
    return Domain(name=f"crane-{beams}",
                  bases={"Beam": ConceptBase("Beam"), "Crane": ConceptBase("Crane")},
                  levels=["L0", "L1"], operators=l0_operators() + l1_operators(),
                  initial=State(items), goal=goal)
