"""Refine an object's pose from the wrist RGB camera before a grasp (pycolmap PnP).

The object is found by its colour, its silhouette polygon gives corner pixels (refined by
line fits, recipe 07), and the corners are associated with the box model's corners through
the polygon order of the prior's projection (the prior is the point-cloud estimate: a few mm
off, well under the corner spacing). `estimate_and_refine_absolute_pose` then gives the
camera-from-object pose; the camera pose comes from the arm's forward kinematics.
No simulator here: inputs are an image, intrinsics and poses.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import cv2
import numpy as np
import pycolmap


@dataclass
class WristRefinement:
    pose: np.ndarray | None       # 4x4 world <- object, None if it failed
    n_corners: int
    reprojection_px: float        # mean reprojection error of the inliers
    reason: str = ""


def box_corners(size) -> np.ndarray:
    h = np.asarray(size, float) / 2
    return np.array([[sx * h[0], sy * h[1], sz * h[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])


def _hsv(rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hue [deg], saturation, value of float RGB in 0..1 (any shape (..., 3))."""
    mx, mn = rgb.max(-1), rgb.min(-1)
    d = np.maximum(mx - mn, 1e-9)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    h = np.where(mx == r, (g - b) / d % 6, np.where(mx == g, (b - r) / d + 2, (r - g) / d + 4)) * 60.0
    return h, (mx - mn) / np.maximum(mx, 1e-9), mx


def color_mask(rgb: np.ndarray, color, hue_tol: float = 15.0, min_value: float = 0.12) -> np.ndarray:
    """Pixels of the object's colour: hue within hue_tol degrees and clearly saturated. Hue
    survives shading and the renderer's tone mapping; saturation (kept above half the
    colour's own) separates a saturated part from a dull surface of similar hue."""
    h, s, v = _hsv(rgb[..., :3].astype(float) / 255.0)
    h0, s0, _ = _hsv(np.asarray(color, float))
    dh = np.abs((h - h0 + 180.0) % 360.0 - 180.0)
    return (dh < hue_tol) & (s > max(0.35, 0.5 * float(s0))) & (v > min_value)


def project(T_cam_world: np.ndarray, K: np.ndarray, Xw: np.ndarray) -> np.ndarray:
    Xc = Xw @ T_cam_world[:3, :3].T + T_cam_world[:3, 3]
    return Xc[:, :2] / Xc[:, 2:3] * [K[0, 0], K[1, 1]] + [K[0, 2], K[1, 2]]


def silhouette_corners(mask: np.ndarray, merge_px: float = 4.0, min_edge_px: int = 6) -> np.ndarray:
    """Corner pixels (pixel-centre convention: centre of pixel (j, i) is (j+.5, i+.5)) of the
    largest blob's outline: a polygon fit, each vertex refined as the intersection of the
    lines fitted to its two edges."""
    m8 = mask.astype(np.uint8) * 255
    contours, _ = cv2.findContours(m8, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return np.zeros((0, 2))
    cnt = max(contours, key=cv2.contourArea)
    poly = list(cv2.approxPolyDP(cnt, 1.5, True)[:, 0, :].astype(float))
    merged = True
    while merged and len(poly) > 3:
        merged = False
        for k in range(len(poly)):
            if np.linalg.norm(poly[k] - poly[k - 1]) < merge_px:
                poly[k - 1] = 0.5 * (poly[k] + poly[k - 1])
                del poly[k]
                merged = True
                break
    vid = sorted(int(np.argmin(np.linalg.norm(cnt[:, 0, :] - v, axis=1))) for v in poly)
    pts = cnt[:, 0, :].astype(float) + 0.5
    centroid = pts.mean(0)

    def fit_line(p):
        c = p.mean(0)
        d = np.linalg.svd(p - c)[2][0]
        n = np.array([-d[1], d[0]])
        n = n if n @ (c - centroid) > 0 else -n
        return c + 0.5 * n, d              # boundary pixel centres lie 0.5 px inside the edge

    def arc(a, b):
        return pts[np.r_[a:b] if a < b else np.r_[a:len(pts), 0:b]]

    out = []
    for k in range(len(vid)):
        s1, s2 = arc(vid[k - 1], vid[k]), arc(vid[k], vid[(k + 1) % len(vid)])
        if min(len(s1), len(s2)) < min_edge_px:
            continue
        trim = lambda s: s[len(s) // 5: len(s) - len(s) // 5] if len(s) >= 10 else s
        (c1, d1), (c2, d2) = fit_line(trim(s1)), fit_line(trim(s2))
        if np.degrees(np.arccos(min(1.0, abs(d1 @ d2)))) < 20:
            continue
        t = np.linalg.solve(np.c_[d1, -d2], c2 - c1)
        out.append(c1 + t[0] * d1)
    return np.array(out).reshape(-1, 2)


def associate(detected: np.ndarray, uv_prior: np.ndarray) -> np.ndarray:
    """Model-corner index for each detected corner: the detected polygon is matched, in order,
    to a subsequence of the prior projection's convex hull (translation-invariant cost)."""
    hull = cv2.convexHull(uv_prior.astype(np.float32), returnPoints=False)[:, 0]
    best = None
    n = len(detected)
    if n > len(hull):
        return np.zeros(0, int)
    for order in (hull, hull[::-1]):
        for shift in range(len(order)):
            rolled = np.roll(order, shift)
            for keep in itertools.combinations(range(len(rolled)), n):
                idx = rolled[list(keep)]
                cost = np.linalg.norm((detected - detected.mean(0)) - (uv_prior[idx] - uv_prior[idx].mean(0)),
                                      axis=1).sum() + 0.5 * np.linalg.norm(detected - uv_prior[idx], axis=1).sum()
                if best is None or cost < best[0]:
                    best = (cost, idx)
    return best[1]


def pnp_object_pose(p2d: np.ndarray, p3d_obj: np.ndarray, K: np.ndarray, width: int, height: int,
                    T_world_cam: np.ndarray, max_error_px: float = 3.0):
    """world <- object from 2D-3D pairs (object frame points) and the known camera pose."""
    camera = pycolmap.Camera(model="PINHOLE", width=width, height=height,
                             params=[K[0, 0], K[1, 1], K[0, 2], K[1, 2]])
    opts = pycolmap.AbsolutePoseEstimationOptions()
    opts.ransac.max_error = max_error_px
    ret = pycolmap.estimate_and_refine_absolute_pose(np.asarray(p2d, float), np.asarray(p3d_obj, float),
                                                     camera, opts, pycolmap.AbsolutePoseRefinementOptions())
    if ret is None:
        return None, np.zeros(0, bool)
    T_cam_obj = np.eye(4)
    T_cam_obj[:3, :] = ret["cam_from_world"].matrix()      # "world" of the solver = the object frame
    return T_world_cam @ T_cam_obj, np.asarray(ret["inlier_mask"], bool)


def refine_box_pose(rgb: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray, size, color,
                    T_prior: np.ndarray, max_shift: float = 0.02) -> WristRefinement:
    """Refined world pose of a box seen in a wrist image, or the reason it could not be.
    Rejects results more than max_shift [m] from the prior (a wrong association)."""
    h, w = rgb.shape[:2]
    mask = color_mask(rgb, color)
    if mask.sum() < 50:
        return WristRefinement(None, 0, np.nan, "object not seen")
    ys, xs = np.nonzero(mask)
    if xs.min() == 0 or ys.min() == 0 or xs.max() == w - 1 or ys.max() == h - 1:
        return WristRefinement(None, 0, np.nan, "object cut by the image border")
    det = silhouette_corners(mask)
    if len(det) < 4:
        return WristRefinement(None, len(det), np.nan, "too few corners")
    corners = box_corners(size)
    T_cam_world = np.linalg.inv(T_world_cam)
    uv_prior = project(T_cam_world, K, corners @ T_prior[:3, :3].T + T_prior[:3, 3])
    idx = associate(det, uv_prior)
    if len(idx) != len(det):
        return WristRefinement(None, len(det), np.nan, "association failed")
    T, inl = pnp_object_pose(det, corners[idx], K, w, h, T_world_cam)
    if T is None or inl.sum() < 4:
        return WristRefinement(None, len(det), np.nan, "PnP failed")
    err = np.linalg.norm(project(T_cam_world, K,
                                 corners[idx] @ T[:3, :3].T + T[:3, 3]) - det, axis=1)[inl].mean()
    if np.linalg.norm(T[:3, 3] - T_prior[:3, 3]) > max_shift:
        return WristRefinement(None, len(det), float(err), "result too far from the prior")
    return WristRefinement(T, len(det), float(err))
