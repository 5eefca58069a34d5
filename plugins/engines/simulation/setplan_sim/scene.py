"""SimScene: a SAPIEN 3 scene built from a world description (arms, bodies of any shape, parts, seats).

A cell describes its world once (`SimWorld`: the same arms (ArmMount) and object sizes its
geometric level plans with, where the loose objects start, the cameras) so that what L2
plans against is what SAPIEN simulates. The loose objects start at the nominal poses plus
seeded noise: a planner must localize them and never read `ground_truth_pose`, which exists
for tests and evaluation.
"""
# ruff: noqa: E402 - the Vulkan driver and the warning filter must be set before sapien loads
from __future__ import annotations

import os
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

os.environ.setdefault("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.json")   # lavapipe, before sapien
warnings.filterwarnings("ignore", message="Deprecated member", category=UserWarning)

import numpy as np
import sapien
from setplan_geometry.arms import ArmMount

from setplan.shapes import BoxShape, Shape

from .arm import SimArm
from .bodies import add_body, set_mass
from .camera import CameraSetup, RenderMixin
from .execution import ExecutionMixin
from .parts import PartsMixin, PartSpec, Seat
from .placement import sample_placements
from .se3 import from_pose, make_T, rot_z, to_pose

SETTLE_S = 0.3


@dataclass(frozen=True)
class BodySpec:
    """A rigid body: its extent (full side lengths about its frame), colour, mass (None:
    static, fixed at `pose`) and shape (setplan.shapes; None: a box of that size); loose
    bodies start at nominal ((x, y, z), yaw) plus the scene's noise."""

    name: str
    size: tuple[float, float, float]
    color: tuple[float, float, float]
    mass: float | None = None
    pose: np.ndarray | None = None
    nominal: tuple | None = None
    shape: Shape | None = None

    @property
    def body(self) -> Shape:
        return self.shape if self.shape is not None else BoxShape(tuple(self.size))


@dataclass(frozen=True)
class SimWorld:
    """What a cell's simulated world contains. `table` names the static body the loose ones
    are sampled on (and that bounds the depth camera's workspace)."""

    arms: Sequence[ArmMount]
    bodies: Sequence[BodySpec]
    cameras: CameraSetup
    table: str = "table"
    parts: Sequence[PartSpec] = ()
    seats: Sequence[Seat] = ()
    friction: float = 1.0
    workspace_height: float = 0.25
    extra: dict = field(default_factory=dict)


class SimScene(ExecutionMixin, PartsMixin, RenderMixin):
    """The simulated world: ground, static and loose bodies, arms, parts, cameras.

    Args:
        world: the description (see SimWorld).
        noise: radius [m] of the uniform xy noise on the loose bodies' initial positions.
        seed: seeds the placement noise and the depth noise.
        image_size: (w, h) of the GIF frames (overview camera).
        static_size: (w, h) of the stationary depth camera.
        wrist_size: (w, h) of the wrist RGB cameras (corner detection wants ~2 mm per pixel).
        timestep: physics step [s]; 250 Hz is what the grasp recipe verified.
        yaw_noise: half-range [rad] of the uniform initial yaw noise.
        depth_noise: std [m] of Gaussian depth noise along each camera ray.
        initial: {name: 4x4 pose} where loose bodies start instead of a draw of their own (the
            world a planner sampled and planned in: setplan_geometry.sampling.true_poses).
    """

    def __init__(self, world: SimWorld, noise: float = 0.05, seed: int = 0,
                 image_size: tuple[int, int] = (160, 120), timestep: float = 1 / 250,
                 static_size: tuple[int, int] = (320, 240), wrist_size: tuple[int, int] = (320, 240),
                 yaw_noise: float = np.radians(5.0), depth_noise: float = 0.0005,
                 initial: Mapping[str, np.ndarray] | None = None):
        t0 = time.perf_counter()
        self.world = world
        self.noise, self.yaw_noise = noise, yaw_noise
        self.timestep = timestep
        self.scene = sapien.Scene()
        self.scene.set_timestep(timestep)
        self.scene.add_ground(0.0)
        self.scene.set_ambient_light([0.45, 0.45, 0.45])
        self.scene.add_directional_light([0.3, 0.2, -1.0], [0.8, 0.8, 0.8])
        self._material = sapien.physx.PhysxMaterial(world.friction, world.friction, 0.0)
        self.specs = {b.name: b for b in world.bodies}
        self.statics: dict[str, sapien.Entity] = {}
        self.objects: dict[str, sapien.Entity] = {}
        for b in world.bodies:
            e = self._actor(b)
            if b.mass is None:
                e.set_pose(to_pose(np.asarray(b.pose, float)))
                self.statics[b.name] = e
            else:
                self.objects[b.name] = e
        self.arms: dict[str, SimArm] = {a.name: SimArm(self.scene, a) for a in world.arms}
        self._bodies = {n: e.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
                        for n, e in self.objects.items()}
        self._init_parts(list(world.parts), list(world.seats))
        self._init_execution()
        self._init_render(world.cameras, image_size, static_size, wrist_size, depth_noise)
        self.reset(seed, initial)
        self.build_time = time.perf_counter() - t0

    # ------------------------------------------------------------------ building
    def _actor(self, spec: BodySpec) -> sapien.Entity:
        """The SAPIEN entity of a body: static where it has no mass, else of its mass (a box's
        through its density, which is what add_box_collision takes; other shapes' set after)."""
        b = self.scene.create_actor_builder()
        mat = sapien.render.RenderMaterial(base_color=[*spec.color, 1.0])
        shape, dynamic = spec.body, spec.mass is not None
        box = isinstance(shape, BoxShape)
        density = spec.mass / np.prod(np.asarray(shape.size, float)) if dynamic and box else 1000.0
        add_body(b, shape, self._material, mat, dynamic, density)
        if not dynamic:
            return b.build_static(name=spec.name)
        e = b.build(name=spec.name)
        if not box:
            set_mass(e, spec.mass)
        return e

    # ------------------------------------------------------------------ state
    def reset(self, seed: int | None = None, initial: Mapping[str, np.ndarray] | None = None) -> None:
        """Arms to ready, fingers open, attachments cleared, loose bodies re-placed: at the
        `initial` poses ({name: 4x4}) where given, else with new noise."""
        if seed is not None:
            self.seed = seed
            self.rng = np.random.default_rng(seed)
        initial = {n: np.asarray(T, float) for n, T in (initial or {}).items()}
        self._release_all()
        for arm in self.arms.values():
            arm.reset()
        table = self.specs[self.world.table]
        loose = {n: self.specs[n] for n in self.objects if self.specs[n].nominal is not None}
        given = {n: initial[n] for n in loose if n in initial}
        drawn = {n: b for n, b in loose.items() if n not in given}
        placed = sample_placements(self.rng, {n: b.nominal for n, b in drawn.items()},
                                   {n: b.size for n, b in drawn.items()}, table.pose[:3, 3], table.size,
                                   self.noise, self.yaw_noise) if drawn else {}
        for n, (x, y, z, yaw) in placed.items():
            self._teleport(n, make_T(rot_z(yaw), (x, y, z)))
        for n, T in given.items():
            self._teleport(n, T)
        self._reset_parts()
        self.step(int(round(SETTLE_S / self.timestep)))

    def _teleport(self, name: str, T: np.ndarray) -> None:
        self.objects[name].set_pose(to_pose(T))
        self._bodies[name].set_linear_velocity([0.0, 0.0, 0.0])
        self._bodies[name].set_angular_velocity([0.0, 0.0, 0.0])

    def move_object(self, name: str, dxyz) -> None:
        """Fault injection: shift an object (e.g. after it was localized) and let it settle."""
        T = self._object_T(name)
        T[:3, 3] += np.asarray(dxyz, float)
        self._teleport(name, T)
        self.step(int(round(0.1 / self.timestep)))

    def place_object(self, name: str, T: np.ndarray, settle: float = 0.2) -> None:
        """Test setup / fault injection: teleport an object to pose T and let it settle."""
        self._teleport(name, np.asarray(T, float))
        self.step(int(round(settle / self.timestep)))
        self.check_seats()

    def _object_T(self, name: str) -> np.ndarray:
        e = self.objects.get(name) or self.statics[name]
        return from_pose(e.get_pose())

    def ground_truth_pose(self, name: str) -> np.ndarray:
        """EVALUATION ONLY (tests, benchmarks): the simulator's true 4x4 pose of a body or part.
        A planner must use estimated poses instead."""
        if name in self.objects or name in self.statics:
            return self._object_T(name)
        return self.part_T(name)

    def step(self, n: int = 1) -> None:
        """Advance physics n steps (the arms hold their last commanded targets)."""
        for _ in range(n):
            t0 = time.perf_counter()
            self.scene.step()
            self.physics_time += time.perf_counter() - t0
            self.n_steps += 1
            self._after_step()

    @property
    def workspace_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned crop of the cloud to the table region (for a localizer)."""
        t = self.specs[self.world.table]
        c, (sx, sy, sz) = t.pose[:3, 3], t.size
        top = c[2] + sz / 2
        return (np.array([c[0] - sx / 2, c[1] - sy / 2, top - 0.01]),
                np.array([c[0] + sx / 2, c[1] + sy / 2, top + self.world.workspace_height]))
