"""Cameras of a scene: a stationary depth camera, an RGB camera on each arm's hand, and an
overview camera whose frames make a GIF or an MP4 of the execution. Where they stand is the
cell's (`CameraSetup`).

Images stay small (lavapipe renders on the CPU). Poses returned to callers use the OpenCV /
COLMAP convention (x right, y down, z forward) so that vision code needs no SAPIEN.
"""
from __future__ import annotations

import os
import time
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
    overview_eye: tuple = (1.5, -0.68, 1.2)         # both arms whole, the table in front
    overview_target: tuple = (0.36, 0.0, 0.42)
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
        self.n_frames = 0
        self._record_every = 0
        self.render_time, self.n_renders = 0.0, 0
        self._step_hooks.append(self._record_hook)

    def _update_render(self) -> None:
        self._sync_parts()
        self.scene.update_render()

    # ------------------------------------------------------------------ static depth
    def render_static(self) -> StaticCloud:
        """Depth picture -> world points (with Gaussian noise along the rays)."""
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

    # ------------------------------------------------------------------ recordings
    def render_overview(self) -> np.ndarray:
        """One overview frame. The arms are drawn with coarse copies of their meshes: the full
        ones cost most of a frame on a CPU renderer, and no sensor sees these pictures."""
        full, coarse = self._video_arms()
        for body in full:
            body.visibility = 0.0
        for body in coarse:
            body.visibility = 1.0
        try:
            self._update_render()
            self.overview_cam.take_picture()
            rgb = self.overview_cam.get_picture("Color")
        finally:
            for body in coarse:
                body.visibility = 0.0
            for body in full:
                body.visibility = 1.0
        return (np.clip(rgb[..., :3], 0, 1) * 255).astype(np.uint8)

    def _video_arms(self) -> tuple[list, list]:
        """(the arms' render bodies, their coarse copies), made on first use: each link gets a
        hidden copy of its meshes with the vertices merged on a VIDEO_CELL_M grid."""
        made = self.__dict__.get("_coarse_arms")
        if made is not None:
            return made
        import sapien
        full, coarse = [], []
        for arm in self.arms.values():
            for link in arm.robot.get_links():
                for body in [c for c in link.entity.components if isinstance(c, sapien.render.RenderBodyComponent)]:
                    copy = sapien.render.RenderBodyComponent()
                    for shape in body.render_shapes:
                        for part in getattr(shape, "parts", ()):
                            mesh = _coarse_mesh(part.get_vertices(), part.get_triangles())
                            if mesh is None:
                                continue
                            v, f, n = mesh
                            new = sapien.render.RenderShapeTriangleMesh(v, f, n, np.zeros((len(v), 2), np.float32),
                                                                        part.material)
                            new.local_pose = shape.local_pose
                            new.scale = shape.scale
                            copy.attach(new)
                    if not copy.render_shapes:
                        continue
                    link.entity.add_component(copy)
                    copy.visibility = 0.0
                    full.append(body)
                    coarse.append(copy)
        self._coarse_arms = (full, coarse)
        return self._coarse_arms

    def start_recording(self, fps: float = 10.0, size: tuple[int, int] | None = None, speed: float = 1.0,
                        path: str | None = None) -> None:
        """Capture an overview frame every speed/fps simulated seconds while stepping; the
        recording plays at `fps`, `speed` times faster than simulated time. `size` (w, h)
        records through an overview camera of that resolution (the default small camera
        keeps GIFs cheap). With an .mp4 `path` each frame goes to the encoder as it is taken
        and none is kept (a long run's memory does not grow); else they are kept for
        save_gif()."""
        if size is not None:
            self.overview_cam = self._overview_of_size(int(size[0]), int(size[1]))
        self._close_writer(None)
        self.frames = []
        self.n_frames = 0
        self._record_every = max(1, int(round(speed / (fps * self.timestep))))
        self.record_fps = fps
        if path is not None and str(path).lower().endswith(".mp4"):
            self._writer = _VideoWriter(str(path), fps)

    def _overview_of_size(self, w: int, h: int):
        """The overview camera at (w, h), added once per size (a reused scene keeps it)."""
        cams = self.__dict__.setdefault("_overview_by_size", {})
        if (w, h) not in cams:
            cam = self.scene.add_camera(f"overview_{w}x{h}", w, h, np.radians(50.0), 0.05, 4.0)
            cam.entity.set_pose(_cam_pose(self.cameras.overview_eye, self.cameras.overview_target))
            cams[(w, h)] = cam
        return cams[(w, h)]

    def save_recording(self, path: str) -> str:
        """The recording as an H.264 MP4 when `path` ends in .mp4 (the streamed one is
        finished there; kept frames are encoded), else as a GIF."""
        if str(path).lower().endswith(".mp4"):
            writer = self.__dict__.get("_writer")
            if writer is not None and writer.path == str(path):
                self._close_writer(path)
                return path
            writer = _VideoWriter(str(path), getattr(self, "record_fps", 10.0))
            for frame in self.frames:
                writer.write(frame)
            writer.close()
            return path
        return self.save_gif(path)

    def _close_writer(self, path: str | None) -> None:
        """Finish the streamed video (into `path`), or drop it (None: a new recording starts)."""
        writer = self.__dict__.pop("_writer", None)
        if writer is not None:
            writer.close(keep=path is not None)

    def stop_recording(self) -> list[np.ndarray]:
        self._record_every = 0
        return self.frames

    def _record_hook(self) -> None:
        if self._record_every and self.n_steps % self._record_every == 0:
            frame = self.render_overview()
            self.n_frames += 1
            writer = self.__dict__.get("_writer")
            if writer is not None:
                writer.write(frame)
            else:
                self.frames.append(frame)

    def save_gif(self, path: str) -> str:
        import imageio.v2 as imageio
        imageio.mimsave(path, self.frames, duration=1.0 / getattr(self, "record_fps", 10.0), loop=0)
        return path


VIDEO_CELL_M = 0.015        # [m] the video's arms: vertices merged on this grid (a 320x240 frame
                            # shows about 5 mm per pixel; 135k triangles per Panda become ~8k)
_COARSE: dict[tuple, tuple | None] = {}     # one coarse copy per mesh, shared by arms and scenes


def _coarse_mesh(vertices: np.ndarray, triangles: np.ndarray, cell: float = VIDEO_CELL_M):
    """The mesh with its vertices clustered on a `cell` grid (mean position per cell),
    degenerate triangles dropped, smooth normals: (vertices, triangles, normals) as SAPIEN
    takes them, or None where nothing is left."""
    v = np.asarray(vertices, np.float64).reshape(-1, 3)
    f = np.asarray(triangles, np.int64).reshape(-1, 3)
    key = (v.shape[0], f.shape[0], float(v.sum()), float(np.abs(v).sum()), cell)
    if key in _COARSE:
        return _COARSE[key]
    out = None
    if len(v) and len(f):
        _, inverse = np.unique(np.floor(v / cell).astype(np.int64), axis=0, return_inverse=True)
        inverse = inverse.ravel()
        count = np.bincount(inverse).astype(float)
        nv = np.zeros((len(count), 3))
        np.add.at(nv, inverse, v)
        nv /= count[:, None]
        nf = inverse[f]
        nf = nf[(nf[:, 0] != nf[:, 1]) & (nf[:, 1] != nf[:, 2]) & (nf[:, 0] != nf[:, 2])]
        if len(nf):
            face_n = np.cross(nv[nf[:, 1]] - nv[nf[:, 0]], nv[nf[:, 2]] - nv[nf[:, 0]])
            normals = np.zeros_like(nv)
            for k in range(3):
                np.add.at(normals, nf[:, k], face_n)
            normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
            out = (nv.astype(np.float32), nf.astype(np.uint32), normals.astype(np.float32))
    _COARSE[key] = out
    return out


class _VideoWriter:
    """H.264 frames into an MP4 as they come (imageio-ffmpeg, one ffmpeg process); written
    to `<path>.part` and renamed on close, so an existing file is replaced only by a whole
    video and a killed run leaves no half file under the name asked for."""

    def __init__(self, path: str, fps: float):
        self.path, self.fps = path, fps
        self._gen = None

    def write(self, frame: np.ndarray) -> None:
        if self._gen is None:
            import imageio_ffmpeg
            h, w = frame.shape[:2]
            self._gen = imageio_ffmpeg.write_frames(self.path + ".part", (w, h), fps=self.fps, codec="libx264",
                                                    quality=7, macro_block_size=16, pix_fmt_out="yuv420p",
                                                    output_params=["-f", "mp4", "-preset", "veryfast"],
                                                    ffmpeg_log_level="error")
            self._gen.send(None)
        self._gen.send(np.ascontiguousarray(frame))

    def close(self, keep: bool = True) -> None:
        if self._gen is None:
            return
        self._gen.close()
        self._gen = None
        if keep:
            os.replace(self.path + ".part", self.path)
        else:
            os.remove(self.path + ".part")
