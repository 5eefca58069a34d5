"""Cameras of a scene: a stationary depth camera, an RGB camera on each arm's hand, and a
small overview camera whose frames make a GIF of the execution. Where they stand is the
cell's (`CameraSetup`).

Images stay small (lavapipe renders on the CPU). Poses returned to callers use the OpenCV /
COLMAP convention (x right, y down, z forward) so that vision code needs no SAPIEN.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .se3 import look_at_R, make_T, quat_wxyz


@dataclass(frozen=True)
class CameraSetup:
    """Where a cell's cameras stand. wrist_in_hand: SAPIEN camera axes (forward, left, up) as
    columns, and its position, in the hand frame (default: 6 cm off the palm along hand x,
    looking along the tool axis +z)."""

    static_eye: tuple
    static_target: tuple
    overview_eye: tuple = (1.35, -0.55, 0.95)
    overview_target: tuple = (0.40, 0.0, 0.30)
    static_fovy: float = np.radians(45.0)
    wrist_fovy: float = np.radians(60.0)
    wrist_in_hand: np.ndarray = field(default_factory=lambda: make_T(
        np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]), (0.06, 0.0, 0.02)))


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
    """Rendering of a SimScene."""

    def _init_render(self, cams: CameraSetup, image_size: tuple[int, int], static_size: tuple[int, int],
                     wrist_size: tuple[int, int], depth_noise: float) -> None:
        import sapien
        self.cameras = cams
        w, h = image_size
        ww, wh = wrist_size
        sw, sh = static_size
        self.depth_noise = depth_noise
        self.static_cam = self.scene.add_camera("static_depth", sw, sh, cams.static_fovy, 0.05, 3.0)
        self.static_cam.entity.set_pose(_cam_pose(cams.static_eye, cams.static_target))
        self.wrist_cams = {}
        for a, arm in self.arms.items():
            W = cams.wrist_in_hand
            pose = sapien.Pose(W[:3, 3], quat_wxyz(W[:3, :3]))
            self.wrist_cams[a] = self.scene.add_mounted_camera(f"wrist_{a}", arm.hand.entity, pose, ww, wh,
                                                               cams.wrist_fovy, 0.01, 2.0)
        self.overview_cam = self.scene.add_camera("overview", w, h, np.radians(50.0), 0.05, 4.0)
        self.overview_cam.entity.set_pose(_cam_pose(cams.overview_eye, cams.overview_target))
        self.frames: list[np.ndarray] = []
        self._record_every = 0
        self.render_time, self.n_renders = 0.0, 0
        self._step_hooks.append(self._record_hook)

    def _update_render(self) -> None:
        self._sync_parts()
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
        names.update({e.per_scene_id: n for n, e in self.statics.items()})
        names.update({e.per_scene_id: n for n, e in self._part_entities.items()})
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

    def start_recording(self, fps: float = 10.0, size: tuple[int, int] | None = None) -> None:
        """Capture an overview frame every 1/fps simulated seconds while stepping. `size`
        (w, h) records through an overview camera of that resolution (a video wants 640x480;
        the default small camera keeps GIFs cheap on a CPU renderer)."""
        if size is not None:
            self.overview_cam = self._overview_of_size(int(size[0]), int(size[1]))
        self.frames = []
        self._record_every = max(1, int(round(1.0 / (fps * self.timestep))))
        self.record_fps = fps

    def _overview_of_size(self, w: int, h: int):
        """The overview camera at (w, h), added once per size (a reused scene keeps it)."""
        cams = self.__dict__.setdefault("_overview_by_size", {})
        if (w, h) not in cams:
            cam = self.scene.add_camera(f"overview_{w}x{h}", w, h, np.radians(50.0), 0.05, 4.0)
            cam.entity.set_pose(_cam_pose(self.cameras.overview_eye, self.cameras.overview_target))
            cams[(w, h)] = cam
        return cams[(w, h)]

    def save_recording(self, path: str) -> str:
        """The recorded frames as an H.264 MP4 (imageio-ffmpeg) when `path` ends in .mp4,
        else as a GIF."""
        if str(path).lower().endswith(".mp4"):
            import imageio.v2 as imageio
            imageio.mimsave(path, self.frames, fps=getattr(self, "record_fps", 10.0), codec="libx264",
                            quality=7, macro_block_size=16)
            return path
        return self.save_gif(path)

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
