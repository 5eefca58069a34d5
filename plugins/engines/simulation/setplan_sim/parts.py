"""Small parts and seats: attachments that succeed only within tolerance.

Parts (e.g. fasteners) are visual-only entities (no collision: dozens of tiny bodies would cost
contact solving and add nothing to the planning problem). Each one has a parent (a body, or
a tool's tip) and a fixed pose in the parent's frame; its world pose follows the parent. A
part's frame is its centre, +z from its tip (-z end) to its head (+z end).

A seat is a relation "child rests on parent at T_parent_child" (a cover on a housing): once the
child rests there (position, rotation up to the seat's symmetries, relative speed within
tolerance) the two become one rigid body (a locked drive). Seats are checked after every
command.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from setplan_geometry.se3 import rot_x

from setplan.shapes import BoxShape, Shape

from .se3 import make_T, rot_angle, to_pose

ATTACH_TOL = 0.005      # [m] tool tip to part head
INSERT_TOL = 0.003      # [m] part tip to target
PROUD = 0.002           # [m] head above the target surface once inserted (visual only)


@dataclass(frozen=True)
class PartSpec:
    """A visual-only part: its extent (full side lengths), colour, where it starts (parent
    body, pose there) and its shape (setplan.shapes; None: a box of that size)."""

    name: str
    size: tuple[float, float, float]
    color: tuple[float, float, float]
    parent: str
    T_parent: np.ndarray
    shape: Shape | None = None

    @property
    def body(self) -> Shape:
        return self.shape if self.shape is not None else BoxShape(tuple(self.size))


@dataclass(frozen=True)
class Seat:
    """child rests on parent at T_parent_child (rotations: any of `symmetries` applied)."""

    child: str
    parent: str
    T_parent_child: np.ndarray
    symmetries: tuple = (np.eye(3),)
    tol: float = 0.004
    rot_tol: float = np.radians(4.0)
    vel_tol: float = 0.02


@dataclass
class PartOutcome:
    ok: bool
    error: float          # [m] the distance that was checked (nan if a precondition failed)
    reason: str = ""


@dataclass
class _Seated:
    seat: Seat
    drive: object = field(default=None)


class PartsMixin:
    """Parts on bodies and tool tips, insertion into targets, and seats of a SimScene."""

    def _init_parts(self, parts: list[PartSpec], seats: list[Seat]) -> None:
        import sapien

        from .bodies import render_shape
        self.part_specs = {p.name: p for p in parts}
        self.part_names = list(self.part_specs)
        self._part_entities = {}
        for p in parts:
            e = sapien.Entity()
            e.name = p.name
            rb = sapien.render.RenderBodyComponent()
            rb.attach(render_shape(p.body, sapien.render.RenderMaterial(base_color=[*p.color, 1.0])))
            e.add_component(rb)
            self.scene.add_entity(e)
            self._part_entities[p.name] = e
        self.seats = {(s.child, s.parent): _Seated(s) for s in seats}
        self._reset_parts()

    def _reset_parts(self) -> None:
        # parent: a body name, or ("tip", tool, T_tool_tip) for a part on a tool's tip
        self.part_parent = {n: (p.parent, np.array(p.T_parent, float)) for n, p in self.part_specs.items()}
        self.inserted: dict[str, tuple[str, np.ndarray]] = {}

    # ------------------------------------------------------------------ poses
    def _parent_T(self, parent) -> np.ndarray:
        if isinstance(parent, tuple):
            _, tool, T_tip = parent
            return self._object_T(tool) @ T_tip
        return self._object_T(parent)

    def part_T(self, name: str) -> np.ndarray:
        """World pose of a part."""
        parent, T_rel = self.part_parent[name]
        return self._parent_T(parent) @ T_rel

    def part_end(self, name: str, sign: float) -> np.ndarray:
        """World point of the part's head (+1) or tip (-1)."""
        half = self.part_specs[name].size[2] / 2
        return (self.part_T(name) @ [0, 0, sign * half, 1])[:3]

    def part_on(self, name: str) -> str:
        """What a part is on: a body's name, or the tool whose tip carries it."""
        parent = self.part_parent[name][0]
        return parent[1] if isinstance(parent, tuple) else parent

    def _sync_parts(self) -> None:
        for n, e in self._part_entities.items():
            e.set_pose(to_pose(self.part_T(n)))

    # ------------------------------------------------------------------ attach and insert
    def attach_part(self, part: str, tool: str, T_tool_tip: np.ndarray, tol: float = ATTACH_TOL) -> PartOutcome:
        """Pick a part onto a tool's tip: needs the tool in a hand and its tip within `tol` of
        the part's head. The part then hangs from the tip along the tool's axis."""
        if not any(h == tool for h in self.held.values()):
            return PartOutcome(False, float("nan"), f"{tool} not held")
        if isinstance(self.part_parent[part][0], tuple) or part in self.inserted:
            return PartOutcome(False, float("nan"), f"{part} is on the {self.part_on(part)}")
        T_tip = self._object_T(tool) @ T_tool_tip
        err = float(np.linalg.norm(self.part_end(part, +1) - T_tip[:3, 3]))
        if err > tol:
            return PartOutcome(False, err, f"{tool} tip too far from the {part} head")
        half = self.part_specs[part].size[2] / 2
        self.part_parent[part] = (("tip", tool, np.asarray(T_tool_tip, float)), make_T(None, (0, 0, -half)))
        return PartOutcome(True, err)

    def target_error(self, part: str, into: str, T_into_target: np.ndarray) -> float:
        """Distance of the part's tip from the target's origin (both in the world)."""
        return float(np.linalg.norm(self.part_end(part, -1) - (self._object_T(into) @ T_into_target)[:3, 3]))

    def insert_part(self, part: str, into: str, T_into_target: np.ndarray, tol: float = INSERT_TOL,
                    needs_seated: tuple = ()) -> PartOutcome:
        """Insert: needs the part on a tool tip, the seats in `needs_seated` made, a free target
        and the part's tip within `tol` of it. The part is then fixed to `into`."""
        if not isinstance(self.part_parent[part][0], tuple):
            return PartOutcome(False, float("nan"), f"{part} not on a tool")
        for key in needs_seated:
            if not self.seated(*key):
                return PartOutcome(False, float("nan"), f"{key[0]} not seated on the {key[1]}")
        T = np.asarray(T_into_target, float)
        if any(o == into and np.allclose(t, T, atol=1e-6) for o, t in self.inserted.values()):
            return PartOutcome(False, float("nan"), "target already filled")
        err = self.target_error(part, into, T)
        if err > tol:
            return PartOutcome(False, err, f"{part} tip too far from the target")
        half = self.part_specs[part].size[2] / 2
        self.part_parent[part] = (into, T @ make_T(None, (0, 0, PROUD - half)))
        self.inserted[part] = (into, T)
        return PartOutcome(True, err)

    # ------------------------------------------------------------------ lost and replaced parts
    def part_on_tool(self, part: str) -> bool:
        """The tool's part sensor (a magnetic or vacuum bit): is `part` on a tool's tip?"""
        return isinstance(self.part_parent[part][0], tuple)

    def drop_part(self, part: str) -> str:
        """Fault injection: the part falls off the tool's tip and lies on the table below it.
        Returns what it lies on."""
        table = self.world.table
        T_tab = self._object_T(table)
        top = T_tab[2, 3] + self.specs[table].size[2] / 2
        p = self.part_T(part)[:3, 3]
        T = make_T(rot_x(np.pi / 2), (p[0], p[1], top + self.part_specs[part].size[0] / 2))
        self.part_parent[part] = (table, np.linalg.inv(T_tab) @ T)
        return table

    def refeed_part(self, part: str) -> str:
        """A feeder presents a new part where `part` started (the lost one is not simulated
        further); returns the body it stands in."""
        spec = self.part_specs[part]
        self.part_parent[part] = (spec.parent, np.array(spec.T_parent, float))
        return spec.parent

    # ------------------------------------------------------------------ seats
    def seated(self, child: str, parent: str) -> bool:
        s = self.seats.get((child, parent))
        return s is not None and s.drive is not None

    def seat_offset(self, child: str, parent: str) -> tuple[np.ndarray, float, float]:
        """(position offset [m], rotation offset [rad], relative speed [m/s]) of child from its seat."""
        seat = self.seats[(child, parent)].seat
        T_rel = np.linalg.inv(self._object_T(parent)) @ self._object_T(child)
        d = T_rel[:3, 3] - seat.T_parent_child[:3, 3]
        ang = min(rot_angle(T_rel[:3, :3], seat.T_parent_child[:3, :3] @ S) for S in seat.symmetries)
        v = np.linalg.norm(np.asarray(self._bodies[child].linear_velocity)
                           - np.asarray(self._bodies[parent].linear_velocity))
        return d, ang, float(v)

    def check_seats(self) -> bool:
        """Lock every child that rests in its seat; returns whether all seats are made."""
        for (child, parent), s in self.seats.items():
            if s.drive is not None:
                continue
            d, ang, v = self.seat_offset(child, parent)
            if np.linalg.norm(d) > s.seat.tol or ang > s.seat.rot_tol or v > s.seat.vel_tol:
                continue
            T_rel = np.linalg.inv(self._object_T(parent)) @ self._object_T(child)
            s.drive = self._fixed_drive(self.objects[parent], T_rel, self.objects[child])
        return all(s.drive is not None for s in self.seats.values())

    def _detach_seats(self) -> None:
        for (child, _), s in getattr(self, "seats", {}).items():
            if s.drive is not None:
                self.objects[child].remove_component(s.drive)
                s.drive = None
