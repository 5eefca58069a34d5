"""Where the 3D scene comes from: the plan JSON's `extras.scene` (`setplan plan` writes it
when a plugin registers an exporter "scene", `fn(domain) -> dict`: the geometry engine's,
for any cell with a geometric level). The viewer knows no cell: a plan without a scene is
shown without the 3D replay. Format: docs/viewer.md."""
from __future__ import annotations

import os


def resolve_scene(plan: dict) -> tuple[dict | None, str]:
    """(scene description or None, where it came from: shown on the page)."""
    scene = (plan.get("extras") or {}).get("scene")
    if scene:
        return scene, "plan JSON (extras.scene)"
    return None, "no scene: the plan JSON has no extras.scene (no plugin registers a 'scene' exporter)"


def local_models(scene: dict, kernel=None) -> dict:
    """The scene with each arm's model files as files of this machine: a plan file refers to
    them by package and relative path (setplan.model_refs), or by an absolute path written on
    another machine; they resolve under the arm's package_dirs where they exist here, the
    environment's model paths, and the package directories of the installed arm suppliers
    (asked only when needed). `package_dirs` become the directories holding the packages the
    URDF's meshes name. ModelFileError (an OSError) where the URDF is nowhere here."""
    from setplan.model_refs import ModelFileError, package_dirs_for, resolve_model_path

    found: dict[str, list[str]] = {}

    def installed() -> list[str]:
        if "roots" not in found:
            found["roots"] = _installed_roots(kernel)
        return found["roots"]

    arms = []
    for arm in scene.get("arms") or []:
        own = [d for d in arm.get("package_dirs") or () if isinstance(d, str) and os.path.isdir(d)]
        try:
            urdf, root = resolve_model_path(arm["urdf"], own)
        except ModelFileError:
            urdf, root = resolve_model_path(arm["urdf"], [*own, *installed()])
        near = [*([str(root)] if root is not None else []), *own]
        dirs, missing = package_dirs_for(urdf, near)
        if missing:                          # meshes of a package elsewhere: where the suppliers keep it
            dirs, missing = package_dirs_for(urdf, [*near, *installed()])
        arms.append(dict(arm, urdf=str(urdf), package_dirs=list(dict.fromkeys([*map(str, dirs), *near]))))
    return dict(scene, arms=arms)


def _installed_roots(kernel) -> list[str]:
    """Package directories of the arm models the installed suppliers declare (their URDFs'
    package:// URIs resolve there)."""
    try:
        if kernel is None:
            from setplan import Kernel
            kernel = Kernel.discover()
        services = kernel.registered("service")
    except Exception:  # noqa: BLE001 - no kernel, no installed roots: the references name what is missing
        return []
    roots = []
    for name, item in services.items():
        if name.startswith("arm-model/"):
            try:
                spec = item.value()
            except Exception:  # noqa: BLE001 - a supplier that cannot build its arm gives no root
                continue
            if isinstance(getattr(spec, "package_dir", None), str):
                roots.append(spec.package_dir)
    return roots
