"""Where the 3D scene comes from: the plan JSON's `extras.scene` (`setplan plan` writes it
when a plugin registers an exporter "scene", `fn(domain) -> dict`), else the interim reading
of the dual-arm cell's public layout. Format: docs/viewer.md."""
from __future__ import annotations

from .interim_dualarm import dualarm_scene


def resolve_scene(plan: dict) -> tuple[dict | None, str]:
    """(scene description or None, where it came from: shown on the page)."""
    scene = (plan.get("extras") or {}).get("scene")
    if scene:
        return scene, "plan JSON (extras.scene)"
    scene = dualarm_scene(plan)
    if scene:
        return scene, "interim: the dual-arm cell's layout module (nominal poses)"
    return None, "no scene: the plan JSON has no extras.scene (no plugin registers a 'scene' exporter)"
