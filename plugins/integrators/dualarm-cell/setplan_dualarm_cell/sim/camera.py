"""Cameras of the cell: a stationary depth camera over the table, an RGB camera on each
Panda hand, and a small overview camera whose frames make a GIF of the execution.

Images stay small (lavapipe renders on the CPU). Poses returned to callers use the OpenCV /
COLMAP convention (x right, y down, z forward) so that vision code needs no SAPIEN.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import layout as L
from .se3 import look_at_R, make_T, quat_wxyz

STATIC_EYE = (0.90, 0.0, 1.05)
STATIC_TARGET = (0.53, 0.0, L.TABLE_TOP)
STATIC_FOVY = np.radians(45.0)
OVERVIEW_EYE, OVERVIEW_TARGET = (1.35, -0.55, 0.95), (0.40, 0.0, 0.30)
# wrist camera on panda_hand: 6 cm off the palm along hand x, looking along the tool axis (+z).
# SAPIEN camera axes (forward, left, up) as columns in the hand frame.
WRIST_IN_HAND = make_T(np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]), (0.06, 0.0, 0.02))
WRIST_FOVY = np.radians(60.0)


@dataclass
class StaticCloud:
    """A depth picture of the table as world points. `entity_ids` and `label_names` come from
    the renderer's segmentation: for evaluation, not for the localizer."""

    points: np.ndarray            # (N, 3) world
    entity_ids: np.ndarray        # (N,) per-point SAPIEN entity id
    camera_position: np.ndarray   # (3,) world, for normal orientation
    label_names: dict[int, str]


@dataclass
class WristImage:
    rgb: np.ndarray               # (H, W, 3) uint8
    K: np.ndarray                 # 3x3 pinhole intrinsics (pixel centres at +0.5)
    T_world_cam: np.ndarray       # 4x4, OpenCV camera frame in the world
    width: int
    height: int


def _cam_pose(eye, target, up=(0.0, 0.0, 1.0)):
    import sapien
    return sapien.Pose(np.asarray(eye, float), quat_wxyz(look_at_R(eye, target, up)))


class RenderMixin:
    """Rendering of SimCell."""

    def _init_render(self, image_size: tuple[int, int], static_size: tuple[int, int],
                     wrist_size: tuple[int, int], depth_noise: float) -> None:
        import sapien
        w, h = image_size
        ww, wh = wrist_size
        sw, sh = static_size
        self.depth_noise = depth_noise
        self.static_cam = self.scene.add_camera("static_depth", sw, sh, STATIC_FOVY, 0.05, 3.0)
        self.static_cam.entity.set_pose(_cam_pose(STATIC_EYE, STATIC_TARGET))
        self.wrist_cams = {}
        for a, arm in self.arms.items():
            R = WRIST_IN_HAND[:3, :3]
            pose = sapien.Pose(WRIST_IN_HAND[:3, 3], quat_wxyz(R))
            self.wrist_cams[a] = self.scene.add_mounted_camera(f"wrist_{a}", arm.hand.entity, pose, ww, wh,
                                                               WRIST_FOVY, 0.01, 2.0)
        self.overview_cam = self.scene.add_camera("overview", w, h, np.radians(50.0), 0.05, 4.0)
        self.overview_cam.entity.set_pose(_cam_pose(OVERVIEW_EYE, OVERVIEW_TARGET))
        self.frames: list[np.ndarray] = []
        self._record_every = 0
        self.render_time, self.n_renders = 0.0, 0
        self._step_hooks.append(self._record_hook)

    def _update_render(self) -> None:
        self._sync_screws()
        self.scene.update_render()

    # ------------------------------------------------------------------ static depth
    def render_static(self) -> StaticCloud:
        """Depth picture -> world points (with Gaussian noise along the rays)."""
        import time
        t0 = time.perf_counter()
        self._update_render()
        cam = self.static_cam
        cam.take_picture()
        pos = cam.get_picture("Position")                  # OpenGL camera frame xyz + depth flag
        seg = cam.get_picture("Segmentation")[..., 1]
        M = cam.get_model_matrix()
        valid = pos[..., 3] < 1.0
        pc = pos[valid][:, :3].astype(float)
        if self.depth_noise > 0:
            r = np.linalg.norm(pc, axis=1, keepdims=True)
            pc = pc + pc / r * self.rng.normal(0.0, self.depth_noise, (len(pc), 1))
        pts = pc @ M[:3, :3].T + M[:3, 3]
        self.render_time += time.perf_counter() - t0
        self.n_renders += 1
        names = {e.per_scene_id: n for n, e in self.objects.items()}
        names[self.table.per_scene_id] = "table"
        names.update({e.per_scene_id: n for n, e in self._screw_entities.items()})
        for a, arm in self.arms.items():
            names.update({i: f"{a}_arm" for i in arm.link_ids})
        return StaticCloud(pts, seg[valid].astype(np.int64), np.asarray(M[:3, 3], float), names)

    # ------------------------------------------------------------------ wrist RGB
    def render_wrist(self, arm: str) -> WristImage:
        """RGB from the camera on `arm`'s hand, its intrinsics and its (OpenCV) pose."""
        self._update_render()
        cam = self.wrist_cams[arm]
        cam.take_picture()
        rgb = (np.clip(cam.get_picture("Color")[..., :3], 0, 1) * 255).astype(np.uint8)
        E = np.eye(4)
        E[:3, :] = np.asarray(cam.get_extrinsic_matrix(), float)     # world -> camera (OpenCV axes)
        T = np.linalg.inv(E)        # (cam.entity is the hand for a mounted camera: not its pose)
        return WristImage(rgb, np.asarray(cam.get_intrinsic_matrix(), float), T, cam.width, cam.height)

    def wrist_segmentation(self, arm: str) -> np.ndarray:
        """EVALUATION ONLY: per-pixel entity ids of the last wrist picture."""
        return self.wrist_cams[arm].get_picture("Segmentation")[..., 1]

    # ------------------------------------------------------------------ GIF frames
    def render_overview(self) -> np.ndarray:
        self._update_render()
        self.overview_cam.take_picture()
        return (np.clip(self.overview_cam.get_picture("Color")[..., :3], 0, 1) * 255).astype(np.uint8)

    def start_recording(self, fps: float = 10.0) -> None:
        """Capture an overview frame every 1/fps simulated seconds while stepping."""
        self.frames = []
        self._record_every = max(1, int(round(1.0 / (fps * self.timestep))))
        self.record_fps = fps

    def stop_recording(self) -> list[np.ndarray]:
        self._record_every = 0
        return self.frames

    def _record_hook(self) -> None:
        if self._record_every and self.n_steps % self._record_every == 0:
            self.frames.append(self.render_overview())

    def save_gif(self, path: str) -> str:
        import imageio.v2 as imageio
        imageio.mimsave(path, self.frames, duration=1.0 / getattr(self, "record_fps", 10.0), loop=0)
        return path
