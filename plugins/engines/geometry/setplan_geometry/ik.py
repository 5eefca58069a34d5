"""Inverse kinematics of one declared arm's tcp with placo, verified by an independent pinocchio FK.

Why placo: its QP handles joint limits as hard constraints. placo's solve() is ONE linearised
step, so it is looped until the pose tolerance is met, restarting from other seeds when it
stalls (joint limits, local minima). A result is returned only after pinocchio FK confirms it.
The arm's fingers are held open and masked, its floating base is masked at the arm's base.
"""
from __future__ import annotations

import os
import zlib
from collections.abc import Callable, Iterable, Sequence

import numpy as np
import placo

from .kinematics import ArmKinematics
from .se3 import pose_error

POS_TOL = 1e-4      # 0.1 mm
ROT_TOL = 1e-3      # 0.057 deg


def _ensure_package_path(share: str) -> None:
    """placo resolves package:// meshes only through ROS_PACKAGE_PATH."""
    cur = os.environ.get("ROS_PACKAGE_PATH", "")
    if share not in cur.split(os.pathsep):
        os.environ["ROS_PACKAGE_PATH"] = share + (os.pathsep + cur if cur else "")


class PlacoIK:
    """placo IK for one mounted arm: `solve(T, seeds=, accept=, restarts=) -> q | None`."""

    def __init__(self, kin: ArmKinematics, max_steps: int = 60, restarts: int = 6, seed: int = 0) -> None:
        spec = kin.spec
        _ensure_package_path(spec.package_dir)
        self.kin = kin
        urdf, _ = spec.prefixed(kin.prefix)
        self.robot = placo.RobotWrapper("", placo.Flags.ignore_collisions, urdf)
        self.robot.set_T_world_fbase(kin.T_base)
        self.solver = placo.KinematicsSolver(self.robot)
        self.solver.mask_fbase(True)
        self.solver.enable_joint_limits(True)
        self.solver.enable_velocity_limits(False)
        self.names = [kin.prefix + n for n in spec.arm_joints]
        for n in spec.finger_joints:
            self.robot.set_joint(kin.prefix + n, spec.finger_open)
            self.solver.mask_dof(kin.prefix + n)
        self.tcp = kin.prefix + spec.tcp_frame
        self.task = self.solver.add_frame_task(self.tcp, np.eye(4))
        self.task.configure(self.tcp, "soft", 1.0, 1.0)
        self.solver.add_regularization_task(1e-6)
        self.max_steps = max_steps
        self.restarts = restarts
        self.seed = seed
        self.n_steps = 0

    def set_q(self, q) -> None:
        for n, v in zip(self.names, q):
            self.robot.set_joint(n, float(v))
        self.robot.update_kinematics()

    def get_q(self) -> np.ndarray:
        return np.array([self.robot.get_joint(n) for n in self.names])

    def placo_fk(self, q) -> np.ndarray:
        """placo's own tcp pose (tests cross-check it against pinocchio)."""
        self.set_q(q)
        return np.asarray(self.robot.get_T_world_frame(self.tcp)).copy()

    def _descend(self, T: np.ndarray, seed) -> np.ndarray | None:
        self.robot.set_T_world_fbase(self.kin.T_base)
        self.set_q(np.clip(seed, self.kin.lower, self.kin.upper))
        self.task.T_world_frame = T
        for _ in range(self.max_steps):
            self.solver.solve(True)
            self.robot.update_kinematics()
            self.n_steps += 1
            ep, er = pose_error(np.asarray(self.robot.get_T_world_frame(self.tcp)), T)
            if ep < POS_TOL and er < ROT_TOL:
                return self.get_q()
        return None

    def solve(self, T_world: np.ndarray, seeds: Sequence | None = None,
              accept: Callable[[np.ndarray], bool] | None = None, restarts: int | None = None) -> np.ndarray | None:
        """A joint vector that puts the tcp at T_world (pinocchio-verified), or None.

        Seeds are tried first, then random restarts. `accept` filters solutions (e.g.
        collision-free); a rejected solution counts as a failed attempt. The restarts are
        drawn from a stream seeded by the solver's seed and the query (target and seeds,
        `query_rng`), never by how many queries came before: the same question gets the same
        answer in any process, after any other questions (a worker's, the planner's).
        """
        T = np.asarray(T_world, float)
        tried: list[np.ndarray] = [np.asarray(s, float) for s in (seeds or [self.kin.q_ready])]
        n = self.restarts if restarts is None else restarts
        if n:
            rng = query_rng(self.seed, T, *tried)
            tried += [rng.uniform(self.kin.lower, self.kin.upper) for _ in range(n)]
        for seed in tried:
            q = self._descend(T, seed)
            if q is None or not self.verify(q, T):
                continue
            if accept is None or accept(q):
                return q
        return None

    def verify(self, q: np.ndarray, T: np.ndarray) -> bool:
        """Independent pinocchio FK check of pose and joint limits."""
        ep, er = pose_error(self.kin.fk(q), T)
        return ep < POS_TOL * 1.01 and er < ROT_TOL * 1.01 and self.kin.within_limits(q)


def query_rng(seed: int, *parts: np.ndarray) -> np.random.Generator:
    """A random stream that is a function of `seed` and the query's numbers (rounded to 1e-9)."""
    digest = 0
    for part in parts:
        digest = zlib.crc32(np.round(np.asarray(part, float), 9).tobytes(), digest)
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, digest])


def ik_seeds(kin: ArmKinematics, extra: Iterable = ()) -> list[np.ndarray]:
    """Useful IK seeds: the given ones, then the home posture and home with the last joint
    (the wrist's roll) turned by +-pi/2."""
    r = kin.q_ready
    turn = np.zeros(len(r))
    turn[-1] = np.pi / 2
    return [np.asarray(e, float) for e in extra] + [r, r + turn, r - turn]
