"""SimCell: the SAPIEN 3 model of the dual-arm screw-assembly cell (L3).

Built from `layout.py` so that the simulated cell is the one L2 plans against. The object
poses it starts from are the nominal ones plus seeded noise: a planner must localize them
(setplan_vision) and never read `ground_truth_pose`, which exists for tests and evaluation.
"""
from __future__ import annotations

import os
import time
import warnings

os.environ.setdefault("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.json")   # lavapipe, before sapien
warnings.filterwarnings("ignore", message="Deprecated member", category=UserWarning)

import numpy as np  # noqa: E402
import sapien  # noqa: E402

from .. import layout as L  # noqa: E402
from .camera import RenderMixin  # noqa: E402
from .execution import ExecutionMixin  # noqa: E402
from .panda import FRICTION, PandaArm, find_panda_asset  # noqa: E402
from .placement import OBJECT_SIZES, magazine_slots, sample_placements  # noqa: E402
from .assembly import AssemblyMixin  # noqa: E402
from .se3 import from_pose, make_T, rot_z, to_pose  # noqa: E402

OBJECT_MASS = {"box": 0.20, "lid": 0.05, "screwdriver": 0.10, "magazine": 0.30}
OBJECT_COLOR = {"box": (0.10, 0.45, 0.85), "lid": (0.90, 0.45, 0.10), "screwdriver": (0.80, 0.10, 0.10),
                "magazine": (0.20, 0.65, 0.25)}
TABLE_COLOR = (0.55, 0.45, 0.35)
SCREW_COLOR = (0.75, 0.75, 0.78)
SETTLE_S = 0.3


class SimCell(ExecutionMixin, AssemblyMixin, RenderMixin):
    """The simulated cell: ground, table, two Pandas, box, lid, screwdriver, magazine, screws.

    Args:
        n_screws: screws standing in the magazine (1..60); holes are HoleLayout.grid(n_screws).
        noise: radius [m] of the uniform xy noise on the initial object positions.
        seed: seeds the placement noise and the depth noise.
        image_size: (w, h) of the GIF frames (overview camera).
        static_size: (w, h) of the stationary depth camera.
        wrist_size: (w, h) of the wrist RGB cameras (corner detection wants ~2 mm per pixel).
        timestep: physics step [s]; 250 Hz is what the grasp recipe verified.
        yaw_noise: half-range [rad] of the uniform initial yaw noise.
        depth_noise: std [m] of Gaussian depth noise along each camera ray.
    """

    def __init__(self, n_screws: int, noise: float = L.DEFAULT_NOISE_M, seed: int = 0,
                 image_size: tuple[int, int] = (160, 120), timestep: float = 1 / 250,
                 static_size: tuple[int, int] = (320, 240), wrist_size: tuple[int, int] = (320, 240),
                 yaw_noise: float = np.radians(5.0),
                 depth_noise: float = 0.0005):
        t0 = time.perf_counter()
        self.n_screws = n_screws
        self.holes = L.HoleLayout.grid(n_screws)
        self.noise, self.yaw_noise = noise, yaw_noise
        self.timestep = timestep
        self.scene = sapien.Scene()
        self.scene.set_timestep(timestep)
        self.scene.add_ground(0.0)
        self.scene.set_ambient_light([0.45, 0.45, 0.45])
        self.scene.add_directional_light([0.3, 0.2, -1.0], [0.8, 0.8, 0.8])
        self._material = sapien.physx.PhysxMaterial(FRICTION, FRICTION, 0.0)
        self.table = self._box_actor("table", np.array(L.TABLE_SIZE) / 2, TABLE_COLOR, mass=None)
        self.table.set_pose(sapien.Pose(list(L.TABLE_CENTER)))
        asset = find_panda_asset()
        self.arms: dict[str, PandaArm] = {
            a: PandaArm(self.scene, asset, make_T(None, L.ARM_BASE_XYZ[a]), a) for a in L.ARM_NAMES}
        self.objects: dict[str, sapien.Entity] = {
            n: self._box_actor(n, np.array(OBJECT_SIZES[n]) / 2, OBJECT_COLOR[n], OBJECT_MASS[n])
            for n in OBJECT_SIZES}
        self._bodies = {n: e.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
                        for n, e in self.objects.items()}
        self._init_screws(magazine_slots(n_screws), SCREW_COLOR)
        self._init_execution()
        self._init_render(image_size, static_size, wrist_size, depth_noise)
        self.reset(seed)
        self.build_time = time.perf_counter() - t0

    # ------------------------------------------------------------------ building
    def _box_actor(self, name: str, half: np.ndarray, color, mass: float | None) -> sapien.Entity:
        b = self.scene.create_actor_builder()
        mat = sapien.render.RenderMaterial(base_color=[*color, 1.0])
        if mass is None:
            b.add_box_collision(half_size=list(half), material=self._material)
            b.add_box_visual(half_size=list(half), material=mat)
            return b.build_static(name=name)
        # add_box_collision has no mass argument: density = m / volume
        b.add_box_collision(half_size=list(half), material=self._material, density=mass / np.prod(2 * half))
        b.add_box_visual(half_size=list(half), material=mat)
        return b.build(name=name)

    # ------------------------------------------------------------------ state
    def reset(self, seed: int | None = None) -> None:
        """Arms to ready, fingers open, attachments cleared, objects re-placed with new noise."""
        if seed is not None:
            self.seed = seed
            self.rng = np.random.default_rng(seed)
        self._release_all()
        for arm in self.arms.values():
            arm.reset()
        for n, (x, y, z, yaw) in sample_placements(self.rng, self.noise, self.yaw_noise).items():
            self._teleport(n, make_T(rot_z(yaw), (x, y, z)))
        self._reset_screws()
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
        self.check_assembly()

    def _object_T(self, name: str) -> np.ndarray:
        return from_pose(self.objects[name].get_pose())

    def ground_truth_pose(self, name: str) -> np.ndarray:
        """EVALUATION ONLY (tests, benchmarks): the simulator's true 4x4 pose of an object or
        screw. The planner must use estimated poses (setplan_vision.localizer) instead."""
        if name in self.objects:
            return self._object_T(name)
        return self.screw_T(name)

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
        """Axis-aligned crop of the cloud to the table region (for the localizer)."""
        cx, cy, _ = L.TABLE_CENTER
        sx, sy, _ = L.TABLE_SIZE
        return (np.array([cx - sx / 2, cy - sy / 2, L.TABLE_TOP - 0.01]),
                np.array([cx + sx / 2, cy + sy / 2, L.TABLE_TOP + 0.25]))
