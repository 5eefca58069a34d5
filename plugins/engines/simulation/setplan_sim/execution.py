"""Execution of joint trajectories and of gripper commands on the simulated arms.

Trajectories (K x dof, the arm's joints in its spec's order) are time-parametrised here: either one minimum-jerk
profile along the joint-space path (rest to rest, like recipe 09) or, when the planner gives
a sample period dt, linear interpolation of its samples. Drives get position and velocity
targets every physics step. Grasp outcomes are classified from the finger joints alone.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .arm import SimArm
from .se3 import from_pose, to_pose

V_MAX = 1.0              # [rad/s] peak joint speed used when no duration is given
EMPTY_BELOW = 0.005      # [m] finger opening under which the gripper closed on nothing
WIDTH_TOL = 0.004        # [m] opening within this of the expected width: holding
TOUCH_FORCE = 0.5        # [N] a finger touches an object above this normal force
GRIP_S, OPEN_S = 0.5, 0.4


@dataclass
class ExecOutcome:
    """What happened when a trajectory was executed."""

    ok: bool                      # final joint error within tolerance
    joint_error: float            # [rad] max |q_measured - q_goal| after settling
    tracking_error: float         # [rad] max |q_measured - q_desired| while moving
    duration: float               # [s] simulated time, settling included
    n_steps: int
    wall_time: float              # [s]
    errors: dict[str, float] = field(default_factory=dict)   # per arm final error


def min_jerk(s: np.ndarray | float):
    """Minimum-jerk time scaling: position fraction and its derivative d/ds."""
    return 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5, 30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4


class _Profile:
    """q(t), dq(t) for one arm: arc-length parametrised polyline under a min-jerk scaling, or
    linear interpolation of samples dt apart."""

    def __init__(self, way: np.ndarray, duration: float | None, dt: float | None):
        self.way = way
        seg = np.abs(np.diff(way, axis=0)).max(axis=1) if len(way) > 1 else np.zeros(0)
        if dt is not None:
            self.times = np.concatenate([[0.0], np.cumsum(np.maximum(dt, seg / V_MAX))])
            self.T, self.mode = float(self.times[-1]), "sampled"
        else:
            self.arc = np.concatenate([[0.0], np.cumsum(seg)])
            length = float(self.arc[-1])
            self.T = float(duration) if duration is not None else max(0.3, 1.875 * length / V_MAX)
            self.mode = "minjerk"

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        w = self.way
        if len(w) == 1 or self.T <= 0:
            return w[-1], np.zeros(w.shape[1])
        t = min(max(t, 0.0), self.T)
        if self.mode == "sampled":
            i = int(np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(w) - 2))
            h = self.times[i + 1] - self.times[i]
            v = (w[i + 1] - w[i]) / h
            return w[i] + v * (t - self.times[i]), (v if t < self.T else np.zeros(w.shape[1]))
        s, ds = min_jerk(t / self.T)
        L = self.arc[-1]
        if L <= 0:
            return w[-1], np.zeros(w.shape[1])
        x = s * L
        i = int(np.clip(np.searchsorted(self.arc, x, side="right") - 1, 0, len(w) - 2))
        h = max(self.arc[i + 1] - self.arc[i], 1e-12)
        d = (w[i + 1] - w[i]) / h
        return w[i] + d * (x - self.arc[i]), d * L * ds / self.T


class ExecutionMixin:
    """Trajectory execution, grippers and firm grasps of a SimScene."""

    arms: dict[str, SimArm]

    def _init_execution(self) -> None:
        self.n_steps, self.physics_time = 0, 0.0
        self.held: dict[str, str | None] = {a: None for a in self.arms}
        self._grasp_drive: dict[str, object] = {}
        self._step_hooks: list = []

    def _after_step(self) -> None:
        for hook in self._step_hooks:
            hook()

    # ------------------------------------------------------------------ trajectories
    def execute(self, arm: str, q_traj, duration: float | None = None, dt: float | None = None,
                settle: float = 0.2, tol: float = 0.01) -> ExecOutcome:
        """Drive `arm` along q_traj (K x dof). Give `duration` [s] (one min-jerk
        profile along the whole path) or the planner's sample period `dt`; neither: timed from
        the path length at V_MAX. The other arm holds its pose."""
        return self.execute_many({arm: q_traj}, duration=duration, dt=dt, settle=settle, tol=tol)

    def execute_many(self, trajs: dict[str, np.ndarray], duration: float | None = None,
                     dt: float | None = None, settle: float = 0.2, tol: float = 0.01) -> ExecOutcome:
        """Several arms at once (e.g. a handover), all started together."""
        t_wall = time.perf_counter()
        profiles = {}
        for a, q in trajs.items():
            q = np.atleast_2d(np.asarray(q, float))
            if q.shape[1] != self.arms[a].dof:
                raise ValueError(f"trajectory for {a} must be K x {self.arms[a].dof}, got {q.shape}")
            start = self.arms[a].q_cmd
            if np.abs(q[0] - start).max() > 1e-4:       # start from where the arm is commanded
                q = np.vstack([start, q])
            profiles[a] = _Profile(q, duration, dt)
        T = max(p.T for p in profiles.values())
        n = max(1, int(np.ceil(T / self.timestep)))
        track = 0.0
        for k in range(1, n + 1):
            t = k * self.timestep
            for a, p in profiles.items():
                qd, dqd = p(t)
                self.arms[a].set_targets(qd, dqd)
            self.step()
            if k % 5 == 0:
                for a, p in profiles.items():
                    track = max(track, float(np.abs(self.arms[a].q() - p(t)[0]).max()))
        for a, p in profiles.items():
            self.arms[a].q_cmd = p.way[-1].copy()
            self.arms[a].set_targets(self.arms[a].q_cmd, np.zeros(self.arms[a].dof))
        n_settle = int(round(settle / self.timestep))
        self.step(n_settle)
        self.check_seats()
        errs = {a: float(np.abs(self.arms[a].q() - p.way[-1]).max()) for a, p in profiles.items()}
        err = max(errs.values())
        return ExecOutcome(err < tol, err, track, (n + n_settle) * self.timestep, n + n_settle,
                           time.perf_counter() - t_wall, errs)

    # ------------------------------------------------------------------ grippers
    def _set_fingers(self, arm: str, f: float, seconds: float) -> None:
        a = self.arms[arm]
        a.f_cmd = f
        a.set_targets(a.q_cmd, np.zeros(a.dof))
        self.step(int(round(seconds / self.timestep)))

    def finger_contacts(self, arm: str) -> dict[str, set[int]]:
        """{object name: set of finger entity ids touching it with > TOUCH_FORCE}."""
        a = self.arms[arm]
        ids = {e.per_scene_id: n for n, e in self.objects.items()}
        out: dict[str, set[int]] = {}
        for c in self.scene.get_contacts():
            pair = [b.entity.per_scene_id for b in c.bodies]
            for i, j in (pair, pair[::-1]):
                if i in a.finger_ids and j in ids:
                    f = sum(abs(float(np.dot(p.impulse, p.normal))) for p in c.points) / self.timestep
                    if f > TOUCH_FORCE:
                        out.setdefault(ids[j], set()).add(i)
        return out

    def close_gripper(self, arm: str, expected_width: float, firm: bool = True) -> str:
        """Close the fingers; classify from the finger joints: "empty" (closed on nothing),
        "holding" (stopped at expected_width [m] and both pads on one object), "mismatch"
        (stopped elsewhere: a finger on top of the part, an edge, the wrong object). On
        "holding" with firm=True a drive locks the object to the hand so it cannot slip."""
        self._set_fingers(arm, 0.0, GRIP_S)
        opening = float(self.arms[arm].finger_q().sum())
        if opening < EMPTY_BELOW:
            return "empty"
        if abs(opening - expected_width) > WIDTH_TOL:
            return "mismatch"
        both = [n for n, f in self.finger_contacts(arm).items() if len(f) == 2]
        if len(both) != 1:
            return "mismatch"
        self.held[arm] = both[0]
        if firm:
            self._attach_firm(arm, both[0])
        return "holding"

    def open_gripper(self, arm: str) -> None:
        """Release any firm grasp and open the fingers fully."""
        self._detach_firm(arm)
        self.held[arm] = None
        self._set_fingers(arm, self.arms[arm].finger_max, OPEN_S)
        self.check_seats()

    def gripper_opening(self, arm: str) -> float:
        return float(self.arms[arm].finger_q().sum())

    # ------------------------------------------------------------------ firm attachments
    def _fixed_drive(self, parent, T_parent_child: np.ndarray, child_entity):
        """A "fixed joint": D6 drive, linear axes locked, stiff slerp drive for rotation
        (set_limit_twist/cone do not lock in SAPIEN 3.0.3, recipe 09)."""
        import sapien
        d = self.scene.create_drive(parent, to_pose(T_parent_child), child_entity, sapien.Pose())
        d.set_limit_x(0, 0)
        d.set_limit_y(0, 0)
        d.set_limit_z(0, 0)
        d.set_drive_property_slerp(1e3, 10.0)
        d.set_drive_target(sapien.Pose())
        return d

    def _attach_firm(self, arm: str, name: str) -> None:
        hand = self.arms[arm].hand
        T_rel = np.linalg.inv(from_pose(hand.entity_pose)) @ self._object_T(name)
        self._grasp_drive[arm] = (name, self._fixed_drive(hand, T_rel, self.objects[name]))

    def shift_in_hand(self, arm: str, T_shift: np.ndarray) -> None:
        """Fault injection: the object `arm` holds slides in its hand by T_shift (hand frame) and
        is held there; the bodies seated on it move along (their seats' drives are relative)."""
        name = self.held[arm]
        T_hand = from_pose(self.arms[arm].hand.entity_pose)
        T_obj = self._object_T(name)
        T_new = T_hand @ T_shift @ np.linalg.inv(T_hand) @ T_obj
        kids = {c: np.linalg.inv(T_obj) @ self._object_T(c) for (c, p) in self.seats if p == name
                and self.seated(c, p)}
        self._detach_firm(arm)
        self._teleport(name, T_new)
        for c, T_rel in kids.items():
            self._teleport(c, T_new @ T_rel)
        self._attach_firm(arm, name)
        self.step(5)

    def _detach_firm(self, arm: str) -> None:
        if arm in self._grasp_drive:
            name, d = self._grasp_drive.pop(arm)
            self.objects[name].remove_component(d)

    def _release_all(self) -> None:
        for a in list(self._grasp_drive):
            self._detach_firm(a)
        for a in self.held:
            self.held[a] = None
        self._detach_seats()
