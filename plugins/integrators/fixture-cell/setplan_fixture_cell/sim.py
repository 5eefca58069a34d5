"""The fixture cell in SAPIEN: its world for the simulation engine, from the same layout,
sizes and arm as its geometric level (the pedestal a static body, the lid's seat on the box,
the screws as parts standing in the magazine)."""
from __future__ import annotations

import numpy as np
from setplan_geometry.se3 import T_from_pose, make_T
from setplan_sim.camera import CameraSetup
from setplan_sim.executor import SimSetup
from setplan_sim.parts import PartSpec, Seat
from setplan_sim.scene import BodySpec, SimScene, SimWorld

from . import layout as L

LOOSE = {"box": ((0.10, 0.45, 0.85), 0.20), "lid": ((0.90, 0.45, 0.10), 0.05),
         "screwdriver": ((0.80, 0.10, 0.10), 0.10), "magazine": ((0.20, 0.65, 0.25), 0.30)}
GREY, WOOD = (0.75, 0.75, 0.78), (0.55, 0.45, 0.35)
SLAB_TURNS = (np.eye(3), np.diag([-1.0, -1.0, 1.0]), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]))
VIEW = CameraSetup(static_eye=(0.95, -0.05, 1.05), static_target=(0.50, 0.0, L.TABLE_TOP),
                   overview_eye=(1.30, -0.70, 0.90))


def simulation_setup(geo) -> SimSetup:
    """How the engine's executor builds and runs this cell (geo: its FixtureGeometry)."""
    s0, eng = geo.initial_state(), geo.engine
    poses = {n: T_from_pose(p) for n, p in s0.object_pose.items()}
    statics = [BodySpec(n, eng.world.objects[n].size, WOOD if n == "table" else GREY, None, poses[n])
               for n in ("table", "fixture")]
    loose = [BodySpec(n, geo.sizes[n], c, m, nominal=(tuple(poses[n][:3, 3]), L.START[n][2]))
             for n, (c, m) in LOOSE.items()]
    slots = {f"screw_{i}": make_T(None, p) for i, p in enumerate(L.screw_slots(geo.n, geo.sizes))}
    parts = [PartSpec(n, geo.sizes["screw"], GREY, "magazine", T) for n, T in slots.items()]
    seat = Seat("lid", "box", make_T(None, (0, 0, (geo.sizes["box"][2] + geo.sizes["lid"][2]) / 2)), SLAB_TURNS)
    world = SimWorld(list(eng.mounts.values()), statics + loose, VIEW, parts=parts, seats=[seat])

    def goal(c: SimScene) -> dict:
        return {"lid_on_box": c.seated("lid", "box"),
                "screws_in_box": sum(c.part_on(p) == "box" for p in c.part_names)}

    return SimSetup(lambda noise, seed, initial=None: SimScene(world, noise, seed, initial=initial),
                    {n: (geo.sizes[n], c) for n, (c, _) in LOOSE.items()}, goal=goal)
