"""Screws and the box-lid assembly: attachments that succeed only within tolerance.

Screws are visual-only entities (no collision: 60 tiny bodies would cost contact solving and
add nothing to the planning problem). Each one has a parent ("magazine", "bit" = the
screwdriver, or "box") and a fixed pose in the parent's frame; its world pose follows the
parent. The box and lid become one rigid body (a locked drive) once the lid rests on the box
where the layout says it belongs: on the box's +z face, holes in the box frame.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import layout as L
from .se3 import make_T, rot_angle, rot_z, to_pose

SCREW_HALF_LEN = L.SCREW_SIZE[2] / 2
BIT_TIP = np.array([0.0, 0.0, -L.SCREWDRIVER_SIZE[2] / 2])     # bit tip = bottom end, screwdriver frame
LID_IN_BOX = np.array([0.0, 0.0, L.BOX_SIZE[2] / 2 + L.LID_SIZE[2] / 2])
SCREW_PROUD = 0.002     # [m] head above the lid once screwed in (visual only)
ATTACH_TOL = 0.005      # [m] bit tip to screw head
INSERT_TOL = 0.003      # [m] screw tip to hole
ASSEMBLY_TOL = 0.004    # [m] lid centre to its place on the box
ASSEMBLY_ROT_TOL = np.radians(4.0)
LID_SYMMETRIES = (np.eye(3), rot_z(np.pi), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]))
ASSEMBLY_VEL_TOL = 0.02  # [m/s] relative speed: "resting"


@dataclass
class ScrewOutcome:
    ok: bool
    error: float          # [m] the distance that was checked (nan if a precondition failed)
    reason: str = ""


class AssemblyMixin:
    """Screw attach/insert and box-lid assembly of SimCell."""

    def _init_screws(self, slots: list, color) -> None:
        import sapien
        self.screw_names = [f"screw_{k:02d}" for k in range(len(slots))]
        self._screw_slots = {n: make_T(None, p) for n, p in zip(self.screw_names, slots)}
        self._screw_entities = {}
        half = np.array(L.SCREW_SIZE) / 2
        for n in self.screw_names:
            e = sapien.Entity()
            e.name = n
            rb = sapien.render.RenderBodyComponent()
            rb.attach(sapien.render.RenderShapeBox(half, sapien.render.RenderMaterial(base_color=[*color, 1.0])))
            e.add_component(rb)
            self.scene.add_entity(e)
            self._screw_entities[n] = e
        self._assembly_drive = None
        self._reset_screws()

    def _reset_screws(self) -> None:
        self.screw_parent = {n: ("magazine", T.copy()) for n, T in self._screw_slots.items()}
        self.filled: dict[int, str] = {}

    # ------------------------------------------------------------------ poses
    def screw_T(self, name: str) -> np.ndarray:
        """World pose of a screw (its frame: centre, +z from tip to head)."""
        parent, T_rel = self.screw_parent[name]
        return self._object_T("screwdriver" if parent == "bit" else parent) @ T_rel

    def bit_tip_T(self) -> np.ndarray:
        return self._object_T("screwdriver") @ make_T(None, BIT_TIP)

    def hole_T(self, hole: int) -> np.ndarray:
        """World pose of a hole on the lid top (box frame + HoleLayout position)."""
        return self._object_T("box") @ make_T(None, self.holes.positions[hole])

    def _sync_screws(self) -> None:
        for n, e in self._screw_entities.items():
            e.set_pose(to_pose(self.screw_T(n)))

    # ------------------------------------------------------------------ screws
    def attach_screw_to_bit(self, screw: str, tol: float = ATTACH_TOL) -> ScrewOutcome:
        """Pick a screw onto the bit: needs the screwdriver in a hand and its bit tip within
        `tol` of the screw head. The screw then hangs from the tip along the screwdriver axis."""
        if not any(h == "screwdriver" for h in self.held.values()):
            return ScrewOutcome(False, float("nan"), "screwdriver not held")
        if self.screw_parent[screw][0] != "magazine":
            return ScrewOutcome(False, float("nan"), f"screw is on the {self.screw_parent[screw][0]}")
        head = (self.screw_T(screw) @ [0, 0, SCREW_HALF_LEN, 1])[:3]
        err = float(np.linalg.norm(head - self.bit_tip_T()[:3, 3]))
        if err > tol:
            return ScrewOutcome(False, err, "bit tip too far from the screw head")
        self.screw_parent[screw] = ("bit", make_T(None, BIT_TIP - [0, 0, SCREW_HALF_LEN]))
        return ScrewOutcome(True, err)

    def insert_screw(self, screw: str, hole: int, tol: float = INSERT_TOL) -> ScrewOutcome:
        """Screw in: needs the screw on the bit, the lid assembled on the box, a free hole and the
        screw tip within `tol` of it. The screw is then fixed to the box."""
        if self.screw_parent[screw][0] != "bit":
            return ScrewOutcome(False, float("nan"), "screw not on the bit")
        if self._assembly_drive is None:
            return ScrewOutcome(False, float("nan"), "lid not assembled on the box")
        if not 0 <= hole < len(self.holes.positions) or hole in self.filled:
            return ScrewOutcome(False, float("nan"), "no such free hole")
        tip = (self.screw_T(screw) @ [0, 0, -SCREW_HALF_LEN, 1])[:3]
        err = float(np.linalg.norm(tip - self.hole_T(hole)[:3, 3]))
        if err > tol:
            return ScrewOutcome(False, err, "screw tip too far from the hole")
        p = np.asarray(self.holes.positions[hole]) + [0, 0, SCREW_PROUD - SCREW_HALF_LEN]
        self.screw_parent[screw] = ("box", make_T(None, p))
        self.filled[hole] = screw
        return ScrewOutcome(True, err)

    # ------------------------------------------------------------------ box + lid
    @property
    def assembled(self) -> bool:
        return self._assembly_drive is not None

    def check_assembly(self) -> bool:
        """Fix the lid to the box once it rests in place (position, yaw mod 180 deg, relative
        speed within tolerance). Called after every command; returns `assembled`."""
        if self._assembly_drive is not None:
            return True
        T_box, T_lid = self._object_T("box"), self._object_T("lid")
        T_rel = np.linalg.inv(T_box) @ T_lid
        if np.linalg.norm(T_rel[:3, 3] - LID_IN_BOX) > ASSEMBLY_TOL:
            return False
        # the lid is a plain slab: any of its box symmetries (half turns about its axes) seats it
        if min(rot_angle(T_rel[:3, :3], S) for S in LID_SYMMETRIES) > ASSEMBLY_ROT_TOL:
            return False
        v = np.asarray(self._bodies["lid"].linear_velocity) - np.asarray(self._bodies["box"].linear_velocity)
        if np.linalg.norm(v) > ASSEMBLY_VEL_TOL:
            return False
        self._assembly_drive = self._fixed_drive(self.objects["box"], T_rel, self.objects["lid"])
        return True

    def _detach_assembly(self) -> None:
        if getattr(self, "_assembly_drive", None) is not None:
            self.objects["lid"].remove_component(self._assembly_drive)
            self._assembly_drive = None
