"""State updates: a GeoState with new arm joints, a new grasp or a new attachment.

A mixin of GeoEngine (moving an arm needs its kinematics: what it holds follows the tcp).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from .se3 import T_from_pose, pose_from_T
from .state import GeoState


class StateUpdates:
    """The GeoEngine's immutable state updates (each returns a new GeoState)."""

    def with_arm(self, s: GeoState, arm: str, q) -> GeoState:
        """New arm joints; the held object (and its children) follow the tcp."""
        arm_q = dict(s.arm_q)
        arm_q[arm] = tuple(float(v) for v in q)
        poses = dict(s.object_pose)
        h = s.held.get(arm)
        if h:
            T_obj = self.kin[arm].fk(q) @ T_from_pose(s.grasp[arm])
            poses[h[0]] = pose_from_T(T_obj)
            for c in s.children(h[0]):
                poses[c] = pose_from_T(T_obj @ self._rel(s, h[0], c))
        return replace(s, arm_q=arm_q, object_pose=poses)

    @staticmethod
    def with_held(s: GeoState, arm: str, obj: str | None, mode: str = "", T_tcp_obj: np.ndarray | None = None) \
            -> GeoState:
        held, grasp = dict(s.held), dict(s.grasp)
        held[arm] = (obj, mode) if obj else None
        grasp[arm] = pose_from_T(T_tcp_obj) if obj else None
        return replace(s, held=held, grasp=grasp)

    @staticmethod
    def with_attached(s: GeoState, child: str, parent: str | None, T_parent_child: np.ndarray | None = None) \
            -> GeoState:
        att = dict(s.attached)
        if parent is None:
            att.pop(child, None)
        else:
            att[child] = (parent, pose_from_T(T_parent_child))
        return replace(s, attached=att)
