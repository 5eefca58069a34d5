"""How often the arm that handed the box back blocks the other arm's placement, and whether
stepping aside clears it (the dual-arm cell, nominal world, one screw's flow).

The box (with its lid) is handed from the right arm back to the left for each of the cell's
handover choices; the right arm's posture at the end of its retreat is then varied over
other IK solutions of the same tcp pose (a 7-DoF arm's elbow can stand anywhere on a circle;
the planner's IK seeds drift over a long plan). For each posture: does the left arm's
placement at the cell's place pose succeed without moving the right arm, and with the
engine's `place` (which lets an idle arm in the way step aside)?

    .venv/bin/python bench/handover_blocking.py [--postures 30] [--seed 0]
"""
from __future__ import annotations

import argparse
from collections import Counter

import numpy as np
from setplan_dualarm_cell import layout as L
from setplan_dualarm_cell.geo_ops import DualArmGeometry
from setplan_geometry.se3 import make_T, rot_z
from setplan_panda.model import arm_model


class _Inst(dict):
    def __init__(self, ident: str, roles: dict | None = None) -> None:
        super().__init__(roles or {})
        self.id = ident


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--postures", type=int, default=30, help="right-arm postures per handover choice")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    model = DualArmGeometry(1, (), arm_model())
    eng = model.engine
    s0 = model.initial_state()
    box = {"holds": [_Inst("box")]}
    picked = eng.pick(s0, "left", "box", "top", model.grasps("box", "top"))
    handed = model.run("handover", {"giver": _Inst("left", box), "taker": _Inst("right")}, None, picked.state)
    joined = model.run("assemble", {"arm": _Inst("right", box), "lid": _Inst("lid")}, None, handed.state)
    x, y = L.PLACE_XY
    z = L.TABLE_TOP + eng.world.objects["box"].size[2] / 2
    targets = [make_T(rot_z(a), (x, y, z)) for a in (0.0, np.pi)]
    rng = np.random.default_rng(args.seed)
    counts: Counter[str] = Counter()
    for k in range(8):
        eng.choice = ("handover", k)
        try:
            back = model.run("handover", {"giver": _Inst("right", box), "taker": _Inst("left")}, None, joined.state)
        finally:
            eng.choice = None
        if not back.ok:
            counts["handover choice infeasible"] += 1
            continue
        T_r = eng.tcp(back.state, "right")
        for _ in range(args.postures):
            q = eng.ik["right"].solve(T_r, seeds=[np.asarray(back.state.arm_q["right"]) + rng.normal(0, 0.8, 7)],
                                      restarts=0)
            if q is None:
                counts["no IK from that seed"] += 1
                continue
            s = eng.with_arm(back.state, "right", q)
            if not eng.scene(s, ["right"])[0].valid(q):
                counts["posture in collision"] += 1
                continue
            in_the_way: set[str] = set()
            if eng._place_once(s, "left", "box", targets, (), (), Counter(), in_the_way) is not None:
                counts["placed, right arm where it is"] += 1
                continue
            placed = eng.place(s, "left", "box", targets)
            counts[f"blocked by {'+'.join(sorted(in_the_way)) or 'nothing else'}; with aside: "
                   f"{'placed' if placed.ok else 'fails'}"] += 1
    for what, n in sorted(counts.items()):
        print(f"{n:5d}  {what}")


if __name__ == "__main__":
    main()
