"""Seeded initial placement of the loose objects: nominal pose + xy/yaw noise, kept on the
table and apart from each other (so that the scene stays physically valid and the depth
segmentation sees separate clusters)."""
from __future__ import annotations

import numpy as np

from .. import layout as L

OBJECT_SIZES: dict[str, tuple[float, float, float]] = {
    "box": L.BOX_SIZE, "lid": L.LID_SIZE, "screwdriver": L.SCREWDRIVER_SIZE, "magazine": L.MAGAZINE_SIZE,
}
MIN_GAP = 0.02          # [m] clearance between footprints
TABLE_MARGIN = 0.01     # [m] footprint kept this far inside the table edge


def _corners(xy: np.ndarray, yaw: float, half: np.ndarray) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s], [s, c]])
    return xy + (np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half) @ R.T


def _separated(a: np.ndarray, b: np.ndarray, gap: float) -> bool:
    """Separating-axis test of two convex quads, true if at least `gap` apart along some axis."""
    for poly in (a, b):
        for k in range(4):
            e = poly[(k + 1) % 4] - poly[k]
            n = np.array([-e[1], e[0]]) / np.linalg.norm(e)
            pa, pb = a @ n, b @ n
            if pa.max() + gap <= pb.min() or pb.max() + gap <= pa.min():
                return True
    return False


def sample_placements(rng: np.random.Generator, noise: float, yaw_noise: float,
                      max_tries: int = 2000) -> dict[str, tuple[float, float, float, float]]:
    """{name: (x, y, z, yaw)}: nominal + uniform noise in a disk of radius `noise` and uniform
    yaw in +-yaw_noise; resampled until all footprints are inside the table and MIN_GAP apart."""
    tx, ty = L.TABLE_CENTER[0], L.TABLE_CENTER[1]
    thx, thy = L.TABLE_SIZE[0] / 2 - TABLE_MARGIN, L.TABLE_SIZE[1] / 2 - TABLE_MARGIN
    names = list(OBJECT_SIZES)
    for _ in range(max_tries):
        out, quads = {}, []
        for n in names:
            nom = L.NOMINAL[n]
            r, a = noise * np.sqrt(rng.uniform()), rng.uniform(0, 2 * np.pi)
            xy = np.array(nom.xyz[:2]) + [r * np.cos(a), r * np.sin(a)]
            yaw = nom.yaw + rng.uniform(-yaw_noise, yaw_noise)
            out[n] = (float(xy[0]), float(xy[1]), float(nom.xyz[2]), float(yaw))
            quads.append(_corners(xy, yaw, np.array(OBJECT_SIZES[n][:2]) / 2))
        inside = all(np.all(np.abs(q[:, 0] - tx) <= thx) and np.all(np.abs(q[:, 1] - ty) <= thy) for q in quads)
        apart = all(_separated(quads[i], quads[j], MIN_GAP) for i in range(len(quads)) for j in range(i))
        if inside and apart:
            return out
    return {n: (*L.NOMINAL[n].xyz, L.NOMINAL[n].yaw) for n in names}


SLOT_PITCH = 0.03       # [m] the geometric level's magazine layout: 2 columns along the long side


def magazine_slots(n: int) -> list[tuple[float, float, float]]:
    """Screw centres in the magazine frame, screws stuck 1 cm deep (half out). Up to 10 screws
    the layout L2 plans with (geometry.skills.screw_slots: 2 columns, 3 cm pitch, centred
    rows); more than that do not fit it, and stand in a 6 x 10 grid."""
    if not 0 <= n <= 60:
        raise ValueError(f"screw count must be 0..60, got {n}")
    sx, sy, sz = L.MAGAZINE_SIZE
    if n <= 10:
        rows = max(1, (n + 1) // 2)
        return [((k % 2 - 0.5) * SLOT_PITCH, (k // 2 - (rows - 1) / 2) * SLOT_PITCH, sz / 2) for k in range(n)]
    cols, rows = 6, 10
    dx, dy = sx / (cols + 1), sy / (rows + 1)
    return [(-sx / 2 + dx * (k % cols + 1), -sy / 2 + dy * (k // cols + 1), sz / 2) for k in range(n)]
