"""The localizers as one registered service, "perception", for executors (the simulation
engine's): an engine reaches a supplier's sensing through the kernel's registry, never by
importing the supplier, and another supplier may register its own under the same name.

The service is registered only where the `perception` extra (open3d, pycolmap, OpenCV) is
installed, and built on first use: planning never loads those libraries.
"""
from __future__ import annotations

import importlib.util
from types import SimpleNamespace

PERCEPTION = "perception"
NEEDS = ("numpy", "open3d", "pycolmap", "cv2")     # what the localizers import


def installed() -> bool:
    """Whether the perception extra's packages are importable (without importing them)."""
    return all(importlib.util.find_spec(m) is not None for m in NEEDS)


def perception() -> SimpleNamespace:
    """localize (depth-camera point cloud), refine_with_wrist (wrist camera), Estimate,
    ObjectSpec and symmetric_pose_error: what an executor's perception step calls."""
    from . import localizer
    from . import pointcloud_localization as pc
    return SimpleNamespace(localize=localizer.localize, refine_with_wrist=localizer.refine_with_wrist,
                           Estimate=pc.Estimate, ObjectSpec=pc.ObjectSpec,
                           symmetric_pose_error=pc.symmetric_pose_error)
