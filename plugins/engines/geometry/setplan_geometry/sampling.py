"""The world the geometric level plans in, sampled with the experiment's noise.

The planner knows the priors (the cell's nominal layout); the world itself (`Truth`) has each
loose object displaced on the table: uniform in a disk of radius `noise` and a small yaw,
resampled until every footprint lies on the table and clear of the others (the rule the
simulation's initial placement follows). Objects that stand on a loose one (parts in their
tray) move with it. A geometric state starts with the priors as its belief; a localize
step reveals a sampled pose, seen through the localizer's error model (`reveal`). Execution
uses the same sampled poses (`true_poses`), so what was planned meets what is simulated.
"""
from __future__ import annotations

import zlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

import numpy as np

from .se3 import T_from_pose, make_T, pose_from_T, rot_z
from .state import GeoState

YAW_NOISE = np.radians(5.0)          # half range of the uniform initial yaw noise
MIN_GAP = 0.02                       # [m] clearance kept between footprints
TABLE_MARGIN = 0.01                  # [m] footprints this far inside the table edge
# the localizer's error model (depth registration refined by the wrist camera): Gaussian, per
# axis on the table plane and about the vertical; a conservative bound of the errors measured
# in the simulated cell (docs/results.md, Execution: at most 0.9 mm and 0.3 degrees)
LOCALIZER_SIGMA_M = 0.002
LOCALIZER_SIGMA_YAW = np.radians(0.5)


@dataclass(frozen=True)
class Truth:
    """The sampled world: each loose object's true pose, and how it was drawn. Hashable, so
    it can stand in the world instance (two runs with the same seed share it)."""

    poses: tuple[tuple[str, tuple], ...]          # (name, Pose), every object that was moved
    noise: float = 0.0
    seed: int = 0

    def T(self, name: str) -> np.ndarray | None:
        for n, p in self.poses:
            if n == name:
                return T_from_pose(p)
        return None

    def names(self) -> list[str]:
        return [n for n, _ in self.poses]


def footprint_corners(xy: np.ndarray, yaw: float, half: np.ndarray) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s], [s, c]])
    return xy + (np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half) @ R.T


def footprints_apart(a: np.ndarray, b: np.ndarray, gap: float) -> bool:
    """Separating-axis test of two convex quads: at least `gap` apart along some axis."""
    for poly in (a, b):
        for k in range(4):
            e = poly[(k + 1) % 4] - poly[k]
            n = np.array([-e[1], e[0]]) / np.linalg.norm(e)
            pa, pb = a @ n, b @ n
            if pa.max() + gap <= pb.min() or pb.max() + gap <= pa.min():
                return True
    return False


def sample_truth(prior: GeoState, loose: Mapping[str, tuple], table_center, table_size, noise: float,
                 seed: int, carried: Mapping[str, Iterable[str]] | None = None, max_tries: int = 2000,
                 fixed: Mapping[str, tuple] | None = None) -> Truth:
    """Sample the true poses of the `loose` objects ({name: full size}) around their prior
    poses in `prior`; `carried[name]`: objects resting on it that move with it; `fixed`
    ({name: full size}): objects on the table that stay at their prior poses, which the loose
    ones keep clear of as they keep clear of each other."""
    if noise <= 0.0:
        return Truth((), 0.0, seed)
    rng = np.random.default_rng(seed)
    tx, ty = table_center[0], table_center[1]
    hx, hy = table_size[0] / 2 - TABLE_MARGIN, table_size[1] / 2 - TABLE_MARGIN
    names = list(loose)
    T0 = {n: T_from_pose(prior.object_pose[n]) for n in names}
    drawn: dict[str, np.ndarray] = dict(T0)
    obstacles = []
    for n, size in (fixed or {}).items():
        Tf = T_from_pose(prior.object_pose[n])
        obstacles.append(footprint_corners(Tf[:2, 3], float(np.arctan2(Tf[1, 0], Tf[0, 0])),
                                           np.asarray(size[:2], float) / 2))
    for _ in range(max_tries):
        out, quads = {}, []
        for n in names:
            r, a = noise * np.sqrt(rng.uniform()), rng.uniform(0, 2 * np.pi)
            dyaw = rng.uniform(-YAW_NOISE, YAW_NOISE)
            T = T0[n].copy()
            T[:3, :3] = rot_z(dyaw) @ T[:3, :3]
            T[:2, 3] += (r * np.cos(a), r * np.sin(a))
            out[n] = T
            yaw = float(np.arctan2(T[1, 0], T[0, 0]))
            quads.append(footprint_corners(T[:2, 3], yaw, np.asarray(loose[n][:2], float) / 2))
        inside = all(np.all(np.abs(q[:, 0] - tx) <= hx) and np.all(np.abs(q[:, 1] - ty) <= hy) for q in quads)
        apart = all(footprints_apart(quads[i], quads[j], MIN_GAP) for i in range(len(quads)) for j in range(i))
        clear = all(footprints_apart(q, o, MIN_GAP) for q in quads for o in obstacles)
        if inside and apart and clear:
            drawn = out
            break
    poses = []
    for n in names:
        poses.append((n, pose_from_T(drawn[n])))
        for c in (carried or {}).get(n, ()):
            rel = np.linalg.inv(T0[n]) @ T_from_pose(prior.object_pose[c])
            poses.append((c, pose_from_T(drawn[n] @ rel)))
    return Truth(tuple(poses), float(noise), int(seed))


def _error(seed: int, name: str, count: int) -> np.ndarray:
    """The localizer's error for the count-th estimate of `name` in run `seed` (seeded, so a
    plan is reproducible): a small planar offset and yaw, as a transform applied in the world."""
    rng = np.random.default_rng([seed, zlib.crc32(name.encode()), count])
    dx, dy = rng.normal(0.0, LOCALIZER_SIGMA_M, 2)
    return make_T(rot_z(rng.normal(0.0, LOCALIZER_SIGMA_YAW)), (dx, dy, 0.0))


def reveal(s: GeoState, truth: Truth, obj: str, carried: Mapping[str, Iterable[str]] | None = None,
           count: int = 0) -> GeoState:
    """The state after localizing `obj`: where the world has a sampled pose for it (and it
    rests where it started), the belief becomes that pose seen with the localizer's error;
    objects resting on it follow. Objects the planner has moved keep the poses it gave them."""
    T_true = truth.T(obj)
    if T_true is None or s.holder_of(obj) or obj in s.attached:
        return s
    E = _error(truth.seed, obj, count)
    T_est = E @ T_true
    T_old = T_from_pose(s.object_pose[obj])
    poses = dict(s.object_pose)
    poses[obj] = pose_from_T(T_est)
    for c in (carried or {}).get(obj, ()):
        if c in poses and not s.holder_of(c) and c not in s.attached:
            poses[c] = pose_from_T(T_est @ np.linalg.inv(T_old) @ T_from_pose(s.object_pose[c]))
    return replace(s, object_pose=poses)


def true_poses(world) -> dict[str, np.ndarray]:
    """{name: 4x4 world pose} of the sampled initial world in a world instance (the L2 world
    the planner plans in): every object, the sampled ones at their true poses. An executor
    builds its scene from these so that execution runs in the world that was planned for."""
    h = world["geo"]
    out = {n: T_from_pose(p) for n, p in h.state.object_pose.items()}
    truth = world.get("truth")
    if truth is not None:
        out.update({n: truth.T(n) for n in truth.names()})
    return out


def resting_on(prior: GeoState, sizes: Mapping[str, tuple], loose: Iterable[str], exclude: Iterable[str] = ()) \
        -> dict[str, tuple[str, ...]]:
    """{loose object: the other objects standing on it} (their centres over its footprint and
    above its centre, e.g. parts standing in a tray): they move with it when it is displaced."""
    loose, skip = list(loose), set(exclude)
    out: dict[str, tuple[str, ...]] = {}
    for n in loose:
        T = T_from_pose(prior.object_pose[n])
        half = np.asarray(sizes[n][:2], float) / 2
        on = []
        for c, p in prior.object_pose.items():
            if c == n or c in loose or c in skip:
                continue
            local = np.linalg.inv(T) @ np.append(np.asarray(p[0], float), 1.0)
            if np.all(np.abs(local[:2]) <= half) and local[2] > 0.0:
                on.append(c)
        if on:
            out[n] = tuple(sorted(on))
    return out


def world_roles(engine, prior: GeoState, loose: Iterable[str], table: str, noise: float, seed: int,
                carried: Mapping[str, Iterable[str]] | None = None, fixed: Iterable[str] = ()) -> dict:
    """The roles a cell's world instance gets for a run with `noise` and `seed`: the sampled
    `truth` and what rests on what (`carried`: the cell's word, else `resting_on`); the
    planner's belief stays `prior`. `fixed`: objects on the table that the noise does not
    move (those of them that are loose are sampled); the loose ones keep clear of them.

    A run starts here, so the (cached, shared) engine starts it afresh (`GeoEngine.start_run`):
    a domain plans as it would in a fresh process, whatever ran before it."""
    engine.start_run()
    loose = [n for n in loose if n in prior.object_pose]
    sizes = {n: o.size for n, o in engine.world.objects.items()}
    if carried is None:
        carried = resting_on(prior, sizes, loose, exclude=(table,))
    else:
        carried = {k: tuple(sorted(v)) for k, v in carried.items() if v}
    T_table = T_from_pose(prior.object_pose[table])
    still = {n: sizes[n] for n in fixed if n not in loose and n in prior.object_pose}
    truth = sample_truth(prior, {n: sizes[n] for n in loose}, T_table[:3, 3], sizes[table], noise, seed, carried,
                         fixed=still)
    return {"truth": truth, "carried": tuple(sorted(carried.items())), "looks": 0}
