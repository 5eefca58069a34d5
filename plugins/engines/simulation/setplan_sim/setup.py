"""What a cell tells the simulation engine (`SimSetup`) and the world a run starts in.

A cell's geometric model offers `simulation() -> SimSetup`; the executor builds the scene from
it, localizes the bodies it names, and judges the goal with its check. The engine names no
object: everything cell-specific comes through here.
"""
from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from setplan_geometry.sampling import true_poses

from .faults import FaultTargets

PERCEPTION = "perception"   # the service the parts are localized with (a sensor supplier registers it)


def planned_world(world) -> dict[str, np.ndarray] | None:
    """{name: 4x4 pose} of the world instance's sampled initial world (None where its model
    samples none): where the simulated bodies start."""
    if world.get("truth") is None:
        return None
    return true_poses(world)


@dataclass
class SimSetup:
    """What a cell tells the executor. build(noise, seed) -> SimScene; localizable: the loose
    bodies the depth camera finds (name -> (size, colour)); followers: parts that stand in a
    body at fixed poses and follow its estimate (body -> {part: T_body_part}); goal(scene) ->
    dict, the cell's own check of the goal in the simulator ("holds": its verdict);
    fault_targets: what each fault kind may touch (faults.py); recheck: the bodies looked at
    again before an arm reaches for them."""

    build: Callable
    localizable: Mapping[str, tuple]
    followers: Mapping[str, Mapping[str, np.ndarray]] = field(default_factory=dict)
    goal: Callable | None = None
    perception: object = None
    fault_targets: FaultTargets = field(default_factory=FaultTargets)
    recheck: tuple[str, ...] = ()

    def make(self, noise: float, seed: int, initial: Mapping[str, np.ndarray] | None = None):
        """build(noise, seed, initial=...) where the cell's build takes the planned world's
        poses, else build(noise, seed) (the scene then draws its own)."""
        try:
            takes = "initial" in inspect.signature(self.build).parameters
        except (TypeError, ValueError):
            takes = False
        return self.build(noise, seed, initial=initial) if takes else self.build(noise, seed)

    def vision(self, services: Mapping | None = None):
        """The perception functions (localize, refine_with_wrist, Estimate, ObjectSpec,
        symmetric_pose_error): the cell's own, else the domain's registered service
        "perception" (the vision supplier's, with setplan-vision[perception]). The engine
        reaches a sensor through the registry and imports no supplier."""
        if self.perception is None:
            service = (services or {}).get(PERCEPTION)
            if service is None:
                raise RuntimeError(f"sim executor: no {PERCEPTION!r} service is registered to localize the "
                                   f"parts with (install setplan-vision[perception])")
            self.perception = service.get()
        return self.perception
