"""Where the 3D scene comes from: the plan JSON's `extras.scene` (written by the cell), else a
registered exporter "scene" (`fn(plan_json) -> dict`), else the interim reading of the
dual-arm cell's public layout. Format: docs/viewer.md."""
from __future__ import annotations

from typing import Any


def resolve_scene(plan: dict, kernel=None) -> tuple[dict | None, str]:
    """(scene description or None, where it came from: shown on the page)."""
    scene = (plan.get("extras") or {}).get("scene")
    if scene:
        return scene, "plan JSON (extras.scene)"
    if kernel is not None:
        try:
            provider = kernel.exporter("scene")
        except KeyError:
            provider = None
        if provider is not None:
            scene = provider(plan)
            if scene:
                return scene, "the cell's registered 'scene' exporter"
    try:
        from .interim_dualarm import dualarm_scene
    except ImportError:
        return None, "no scene: the plan JSON has no extras.scene and no cell registers a 'scene' exporter"
    scene = dualarm_scene(plan)
    return scene, ("interim: the dual-arm cell's layout module (nominal poses; attachments "
                   "guessed from phase names)") if scene else "no scene for this cell"


def objects_by_name(scene: dict[str, Any]) -> dict[str, dict]:
    return {o["name"]: o for o in scene.get("objects", [])}
