"""Whether what the cell shows can still reach the goal: a body the plan needs that is gone,
out of every arm's reach, off the table, or tipped where no skill rights it ends the run at once
(`GoalUnreachable`, status "failed") with a reason naming it, instead of spending the retries.

Asked after a failed step, for the bodies the re-localization did not find: the depth picture's
instance labels say where the body's points are (the renderer's segmentation stands in for an
instance-segmentation network; it gives points, never a pose), and the arms' reach is the
farthest their tool frame gets from the base (sampled once over the joint limits of the
geometric level's kinematics). Only a certain verdict ends the run: a body that is merely
not confirmed keeps the ordinary retries.
"""
from __future__ import annotations

import numpy as np

from setplan.planning.retries import GoalUnreachable

MIN_POINTS = 10            # fewer labelled points than this: the body is not in the picture
UPRIGHT_TOL_M = 0.006      # a resting body's top this far from its upright height (and this near
                           # another face's): lying on that face
OFF_TABLE_M = 0.03         # a body's lowest point this far under the table top: off the table
REACH_SAMPLES = 4000


def arm_reach(engine, samples: int = REACH_SAMPLES) -> dict[str, tuple[np.ndarray, float]]:
    """{arm: (base position, farthest distance of its tool frame from it)} over joint samples."""
    out = {}
    rng = np.random.default_rng(0)
    for name, kin in engine.kin.items():
        base = np.asarray(engine.mounts[name].T_base, float)[:3, 3]
        lo, hi = np.asarray(kin.lower, float), np.asarray(kin.upper, float)
        far = max(float(np.linalg.norm(kin.fk(lo + (hi - lo) * rng.random(len(lo)))[:3, 3] - base))
                  for _ in range(samples))
        out[name] = (base, far)
    return out


class Reachability:
    """Judges the bodies a failed step could not find again (`check`), on the cell's sensors."""

    def __init__(self, cell, engine, sizes: dict[str, tuple]) -> None:
        self.cell, self.engine, self.sizes = cell, engine, sizes
        self._reach: dict | None = None
        self.verdicts: list[dict] = []

    @property
    def reach(self) -> dict:
        if self._reach is None:
            self._reach = arm_reach(self.engine) if self.engine is not None else {}
        return self._reach

    def seen(self, name: str) -> np.ndarray | None:
        """The body's points in a fresh depth picture (None: not in it)."""
        cloud = self.cell.render_static()
        ids = [i for i, n in cloud.label_names.items() if n == name]
        mask = np.isin(cloud.entity_ids, ids)
        return cloud.points[mask] if int(mask.sum()) >= MIN_POINTS else None

    def why_unreachable(self, name: str) -> str:
        """Why no plan can use `name` as the cell shows it ('' if it may be usable)."""
        pts = self.seen(name)
        if pts is None:
            return f"{name} is gone: the depth camera sees it nowhere in the cell"
        c = self.cell
        table = c.specs[c.world.table]
        top = float(table.pose[2, 3] + table.size[2] / 2)
        centre = pts.mean(axis=0)
        size = np.asarray(self.sizes[name], float)
        if self.reach:
            gaps = {a: float(np.linalg.norm(centre - base)) - r - np.linalg.norm(size) / 2
                    for a, (base, r) in self.reach.items()}
            if min(gaps.values()) > 0:
                arm = min(gaps, key=gaps.get)
                return f"{name} is out of every arm's reach: {1000 * min(gaps.values()):.0f} mm beyond the " \
                       f"nearest arm's ({arm})"
        if float(pts[:, 2].min()) < top - OFF_TABLE_M:
            return f"{name} is off the table ({1000 * (top - float(pts[:, 2].min())):.0f} mm below its top): " \
                   f"no skill takes it from there"
        height = float(pts[:, 2].max()) - top
        if abs(height - size[2]) > UPRIGHT_TOL_M and min(abs(height - size[0]), abs(height - size[1])) \
                < UPRIGHT_TOL_M:
            return f"{name} lies tipped over ({1000 * height:.0f} mm high, {1000 * size[2]:.0f} mm upright): " \
                   f"no skill of the cell rights it"
        return ""

    def check(self, names) -> None:
        """Raise GoalUnreachable for the first of `names` no plan can use (its reason)."""
        for n in names:
            if n not in self.sizes:
                continue
            why = self.why_unreachable(n)
            if why:
                self.verdicts.append({"object": n, "reason": why})
                raise GoalUnreachable(f"the goal cannot be reached: {why}")
