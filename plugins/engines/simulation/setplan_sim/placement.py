"""Seeded initial placement of loose objects: nominal pose + xy/yaw noise, kept on the table
and apart from each other (so that the scene stays physically valid and the depth
segmentation sees separate clusters)."""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np

# one footprint model for the world the planner samples and the one SAPIEN simulates
from setplan_geometry.sampling import MIN_GAP, TABLE_MARGIN, footprint_corners, footprints_apart


def sample_placements(rng: np.random.Generator, nominal: Mapping[str, tuple], sizes: Mapping[str, tuple],
                      table_center, table_size, noise: float, yaw_noise: float,
                      max_tries: int = 2000) -> dict[str, tuple[float, float, float, float]]:
    """{name: (x, y, z, yaw)}: nominal ((x, y, z), yaw) + uniform noise in a disk of radius
    `noise` and uniform yaw in +-yaw_noise; resampled until every footprint is inside the
    table (centre and full size) and MIN_GAP from the others."""
    tx, ty = table_center[0], table_center[1]
    thx, thy = table_size[0] / 2 - TABLE_MARGIN, table_size[1] / 2 - TABLE_MARGIN
    names = list(nominal)
    for _ in range(max_tries):
        out, quads = {}, []
        for n in names:
            xyz, yaw0 = nominal[n]
            r, a = noise * np.sqrt(rng.uniform()), rng.uniform(0, 2 * np.pi)
            xy = np.array(xyz[:2]) + [r * np.cos(a), r * np.sin(a)]
            yaw = yaw0 + rng.uniform(-yaw_noise, yaw_noise)
            out[n] = (float(xy[0]), float(xy[1]), float(xyz[2]), float(yaw))
            quads.append(footprint_corners(xy, yaw, np.array(sizes[n][:2]) / 2))
        inside = all(np.all(np.abs(q[:, 0] - tx) <= thx) and np.all(np.abs(q[:, 1] - ty) <= thy) for q in quads)
        apart = all(footprints_apart(quads[i], quads[j], MIN_GAP) for i in range(len(quads)) for j in range(i))
        if inside and apart:
            return out
    return {n: (*nominal[n][0], nominal[n][1]) for n in names}
