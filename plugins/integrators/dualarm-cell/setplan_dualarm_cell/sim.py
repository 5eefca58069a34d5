"""The dual-arm cell in SAPIEN (L3): its world description for the simulation engine.

Built from layout.py and the part sizes and bodies the geometric level uses, so that the
simulated cell is the one L2 plans against: the two arms, the table, box, lid, screwdriver and
magazine as rigid bodies of their shapes (the designer's for its parts, boxes for the cell's
own), the screws as parts (cylinders) standing in the magazine (the one slot layout of
layout.screw_slots), the lid's seat on the box, the cameras. SimCell adds the cell's words
(screws, holes, the bit) to the engine's generic scene.
"""
from __future__ import annotations

import numpy as np
from setplan_geometry.arms import ArmSpec
from setplan_sim.camera import CameraSetup
from setplan_sim.executor import SimSetup
from setplan_sim.faults import FaultTargets
from setplan_sim.parts import PartSpec, Seat
from setplan_sim.scene import BodySpec, SimScene, SimWorld
from setplan_sim.se3 import make_T, rot_z

from . import layout as L

OBJECT_MASS = {"box": 0.20, "lid": 0.05, "screwdriver": 0.10, "magazine": 0.30}
OBJECT_COLOR = {"box": (0.10, 0.45, 0.85), "lid": (0.90, 0.45, 0.10), "screwdriver": (0.80, 0.10, 0.10),
                "magazine": (0.20, 0.65, 0.25)}
TABLE_COLOR = (0.55, 0.45, 0.35)
STAND_COLOR = (0.35, 0.35, 0.38)
SCREW_COLOR = (0.75, 0.75, 0.78)
LOOSE = ("box", "lid", "screwdriver", "magazine")
# the lid is a plain slab: any of its half turns about its axes seats it
LID_SYMMETRIES = (np.eye(3), rot_z(np.pi), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]))
CAMERAS = CameraSetup(static_eye=(0.90, 0.0, 1.05), static_target=(0.53, 0.0, L.TABLE_TOP))


def lid_in_box(sizes) -> np.ndarray:
    """The lid's seat in the box frame: on the box's +z face."""
    return make_T(None, (0.0, 0.0, sizes["box"][2] / 2 + sizes["lid"][2] / 2))


def sim_world(n_screws: int, sizes, arm: ArmSpec, bodies: tuple = ()) -> SimWorld:
    """The simulated cell for n screws with both stations' arm `arm` (the geometric level's)
    and the designer's part bodies by kind (`bodies`: setplan.shapes.Solid; a kind without one
    is a box of its size)."""
    sizes = L.cell_sizes(n_screws, sizes or L.part_sizes())
    solids = dict(bodies)
    nominal = L.nominal(sizes, n_screws)

    def shape(kind: str):
        return solids[kind].shape if kind in solids else None

    def mass(kind: str) -> float:
        declared = solids[kind].mass if kind in solids else None
        return OBJECT_MASS[kind] if declared is None else declared

    specs = [BodySpec("table", L.TABLE_SIZE, TABLE_COLOR, None, make_T(None, L.TABLE_CENTER))]
    specs += [BodySpec(n, size, STAND_COLOR, None, T) for n, (size, T) in L.stands(arm).items()]
    specs += [BodySpec(n, sizes[n], OBJECT_COLOR[n], mass(n), nominal=(nominal[n].xyz, nominal[n].yaw), shape=shape(n))
              for n in LOOSE]
    parts = [PartSpec(f"screw_{i}", sizes["screw"], SCREW_COLOR, "magazine", make_T(None, p), shape("screw"))
             for i, p in enumerate(L.screw_slots(n_screws, sizes))]
    return SimWorld(L.mounts(arm), specs, CAMERAS,
                    parts=parts, seats=[Seat("lid", "box", lid_in_box(sizes), LID_SYMMETRIES)])


class SimCell(SimScene):
    """The simulated dual-arm cell; holes are HoleLayout.grid(n_screws); `arm`: the ArmSpec
    both stations mount. See SimScene for the other arguments (noise, seed, image sizes,
    timestep, noise on yaw and depth)."""

    def __init__(self, n_screws: int, noise: float = L.DEFAULT_NOISE_M, seed: int = 0, sizes=None, *,
                 arm: ArmSpec, bodies: tuple = (), **kw) -> None:
        self.sizes = L.cell_sizes(n_screws, sizes or L.part_sizes())
        self.n_screws = n_screws
        self.holes = L.HoleLayout.grid(n_screws, self.sizes["box"], self.sizes["lid"])
        super().__init__(sim_world(n_screws, self.sizes, arm, bodies), noise, seed, **kw)

    @property
    def screw_names(self) -> list[str]:
        return self.part_names

    @property
    def screw_parent(self) -> dict:
        """screw -> ("magazine" | "bit" | "box", pose in that frame)."""
        return {n: ("bit" if isinstance(p, tuple) else p, T) for n, (p, T) in self.part_parent.items()}

    @property
    def filled(self) -> dict[int, str]:
        holes = [np.asarray(p) for p in self.holes.positions]
        return {next(i for i, h in enumerate(holes) if np.allclose(T[:3, 3], h, atol=1e-4)): s
                for s, (_, T) in self.inserted.items()}

    @property
    def assembled(self) -> bool:
        return self.seated("lid", "box")

    def check_assembly(self) -> bool:
        self.check_seats()
        return self.assembled

    def screw_T(self, name: str) -> np.ndarray:
        return self.part_T(name)

    def bit_T(self) -> np.ndarray:
        """The bit tip in the screwdriver's frame (its bottom end)."""
        return make_T(None, (0.0, 0.0, -self.sizes["screwdriver"][2] / 2))

    def bit_tip_T(self) -> np.ndarray:
        return self._object_T("screwdriver") @ self.bit_T()

    def hole_T(self, hole: int) -> np.ndarray:
        """World pose of a hole on the lid top (box frame + HoleLayout position)."""
        return self._object_T("box") @ make_T(None, self.holes.positions[hole])

    def attach_screw_to_bit(self, screw: str):
        return self.attach_part(screw, "screwdriver", self.bit_T())

    def insert_screw(self, screw: str, hole: int):
        if not 0 <= hole < len(self.holes.positions):
            return self.insert_part(screw, "box", make_T(None, (np.nan,) * 3), needs_seated=(("lid", "box"),))
        return self.insert_part(screw, "box", make_T(None, self.holes.positions[hole]), needs_seated=(("lid", "box"),))


def simulation_setup(n_screws: int, sizes, arm: ArmSpec, bodies: tuple = ()) -> SimSetup:
    """How the engine's executor runs this cell (with the geometric level's arm model and
    part bodies)."""
    sizes = sizes or L.part_sizes()

    def goal(c: SimCell) -> dict:
        d, _, _ = c.seat_offset("lid", "box")
        in_box = sum(c.part_on(s) == "box" for s in c.part_names[:n_screws])
        filled = sorted(c.filled)
        return {"lid_on_box": c.assembled, "lid_offset_mm": round(1000 * float(np.linalg.norm(d)), 2),
                "screws_in_box": in_box, "holes_filled": filled,
                "holds": bool(c.assembled and in_box == n_screws and len(filled) == n_screws)}

    # faults (setplan_sim.faults): the lid is not moved, as the box hangs over it (held at its
    # view pose) when the lid is next touched and the depth camera sees it only in part
    targets = FaultTargets(movable=("box", "screwdriver"), graspable=("box", "lid"), fixtures=("magazine",),
                           kinds={"object": ("box", "lid"), "tool": ("screwdriver",)})
    return SimSetup(lambda noise, seed, initial=None: SimCell(max(1, n_screws), noise, seed, sizes, arm=arm,
                                                              bodies=bodies, initial=initial),
                    {n: (sizes[n], OBJECT_COLOR[n]) for n in LOOSE}, goal=goal, fault_targets=targets,
                    recheck=("box", "screwdriver"))
