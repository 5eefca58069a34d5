"""Test-only IK and motion helpers (the real planner is L2's): damped least squares on SE(3)
with pinocchio, fingers locked, targets in the world frame of an arm at T_base."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
from setplan_panda.kinematics import ARM_JOINTS, FINGER_JOINTS, Q_READY, find_panda
from setplan_panda.kinematics import TCP_FRAME as TCP_LINK

find_panda_asset = find_panda

R_DOWN = np.diag([1.0, -1.0, -1.0])     # tool z down


class PandaIK:
    def __init__(self, T_base: np.ndarray):
        full = pin.buildModelFromUrdf(find_panda_asset().urdf)
        lock = [full.getJointId(n) for n in FINGER_JOINTS]
        self.model = pin.buildReducedModel(full, lock, pin.neutral(full))
        self.data = self.model.createData()
        # q order of the reduced model, mapped by name to panda_joint1..7
        self.idx = [self.model.joints[self.model.getJointId(n)].idx_q for n in ARM_JOINTS]
        self.fid = self.model.getFrameId(TCP_LINK)
        self.lo, self.hi = self.model.lowerPositionLimit, self.model.upperPositionLimit
        self.T_base = np.asarray(T_base, float)

    def _to_pin(self, q):
        out = np.zeros(self.model.nq)
        out[self.idx] = q
        return out

    def fk(self, q) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, self._to_pin(q))
        return self.T_base @ self.data.oMf[self.fid].homogeneous

    def solve(self, T_world, q0, iters=300, tol=1e-7):
        T = np.linalg.inv(self.T_base) @ np.asarray(T_world, float)
        target = pin.SE3(T[:3, :3], T[:3, 3])
        q = np.clip(self._to_pin(q0), self.lo, self.hi)
        for _ in range(iters):
            pin.framesForwardKinematics(self.model, self.data, q)
            dM = self.data.oMf[self.fid].actInv(target)
            err = pin.log6(dM).vector
            if np.linalg.norm(err) < tol:
                break
            J = -pin.Jlog6(dM) @ pin.computeFrameJacobian(self.model, self.data, q, self.fid, pin.LOCAL)
            q = np.clip(pin.integrate(self.model, q, -J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), err)),
                        self.lo, self.hi)
        q7 = q[self.idx]
        Tq = self.fk(q7)
        return q7, float(np.linalg.norm(Tq[:3, 3] - T_world[:3, 3])), float(np.linalg.norm(pin.log3(Tq[:3, :3].T @ T_world[:3, :3])))

    def best(self, T_world, q_ref, seeds=()):
        """Converged solution nearest q_ref over several seeds."""
        sols = []
        for s in [q_ref, *seeds]:
            q, ep, er = self.solve(T_world, s)
            if ep < 1e-5 and er < 1e-4:
                sols.append(q)
        assert sols, "IK failed"
        return min(sols, key=lambda q: np.abs(q - q_ref).sum())

    def line(self, T0, T1, q0, n=10):
        """IK waypoints (warm-started) along a straight tcp line with fixed orientation."""
        way, q = [], np.asarray(q0, float)
        for s in np.linspace(0, 1, n + 1)[1:]:
            T = T1.copy()
            T[:3, 3] = (1 - s) * T0[:3, 3] + s * T1[:3, 3]
            q, ep, er = self.solve(T, q)
            assert ep < 1e-5 and er < 1e-4, (ep, er)
            way.append(q)
        return np.array(way)


def seeds():
    return [Q_READY + [0, 0, 0, 0, 0, 0, d] for d in (-np.pi / 2, np.pi / 2, -np.pi, np.pi / 4)]


def top_grasp_R(yaw: float) -> np.ndarray:
    """Tool z down, fingers (hand y) closing along the object's y axis at this yaw."""
    c, s = np.cos(yaw), np.sin(yaw)
    y = np.array([-s, c, 0.0])
    z = np.array([0.0, 0.0, -1.0])
    return np.stack([np.cross(y, z), y, z], axis=1)


def grasp_pose(T_obj: np.ndarray, z_offset: float, q_ref, ik: PandaIK):
    """Top-grasp tcp pose on an object, choosing the yaw (mod pi) that keeps the wrist nearest."""
    yaw = np.arctan2(T_obj[1, 0], T_obj[0, 0])
    best = None
    for y in (yaw, yaw + np.pi):
        T = np.eye(4)
        T[:3, :3] = top_grasp_R(y)
        T[:3, 3] = T_obj[:3, 3] + [0, 0, z_offset]
        try:
            q = ik.best(T, q_ref, seeds())
        except AssertionError:
            continue
        if best is None or np.abs(q - q_ref).sum() < best[1]:
            best = (T, np.abs(q - q_ref).sum())
    assert best is not None, "no grasp IK"
    return best[0]


def move_to(cell, arm: str, ik: PandaIK, T_goal: np.ndarray, duration: float = 1.2):
    """Joint-space move (one IK solution, min-jerk)."""
    q = ik.best(T_goal, cell.arms[arm].q_cmd, seeds())
    return cell.execute(arm, q[None], duration=duration)


def move_line(cell, arm: str, ik: PandaIK, T_goal: np.ndarray, duration: float = 1.0, n: int = 10):
    """Straight tcp line from the commanded pose."""
    q0 = cell.arms[arm].q_cmd
    return cell.execute(arm, ik.line(ik.fk(q0), T_goal, q0, n), duration=duration)
