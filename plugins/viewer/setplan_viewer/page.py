"""`setplan view`: writes DIR/index.html and DIR/assets/ (three.js, the viewer's script, one
model file per robot URDF; shared by every page written into DIR). Works from file://: no
server, no network, no ES modules (Chromium refuses module scripts from file://)."""
from __future__ import annotations

import json
import webbrowser
from importlib import resources
from pathlib import Path

import numpy as np

from setplan.files import WriteError, write_atomic

from .learned import learned_rules
from .robot import asset_script
from .scene import local_models, resolve_scene
from .timeline import build_timeline
from .tree import annotate_execution, annotate_original_ids, failure_count, page_tree

STATIC = ("three.min.js", "OrbitControls.js", "learned.js", "viewer.js", "viewer.css", "LICENSE-three.txt")


def harmonizer_report(plan: dict, kernel=None) -> tuple[dict | None, str]:
    """The harmonizer's report: from the plan JSON if it carries one, else recomposed from the
    registered plugins with the product's default parameters (the report lists operator and
    concept changes, which do not depend on part counts)."""
    extras = plan.get("extras") or {}
    for key in ("optimization", "harmonizer", "harmonizer_report"):
        if isinstance(extras.get(key), dict):
            return extras[key], "plan JSON"
    if not plan.get("optimized"):
        return None, "the plan used the original domain: nothing was harmonized"
    if kernel is None:
        return None, "not in the plan JSON"
    product, _, cell = str(plan.get("domain", "")).partition("@")
    try:
        domain = kernel.compose(product, cell=cell or None, levels=list(plan.get("levels") or []) or None,
                                optimize=True)
    except Exception as exc:  # noqa: BLE001 - a plugin missing or changed since the plan: say so
        return None, f"not in the plan JSON; recomposing {product!r} failed: {exc}"
    report = domain.notes.get("harmonizer")
    return (report, "recomposed with the product's default parameters") if report else (None, "no report")


def _execution(plan: dict) -> dict | None:
    ex = (plan.get("extras") or {}).get("execution")
    if not isinstance(ex, dict):
        return None
    keep = ("localization", "summary", "goal_in_sim", "events", "steps", "execution_wall_s", "noise_m",
            "localization_max_error_mm", "localization_max_error_deg", "wrist_checks")
    return {k: ex[k] for k in keep if k in ex}


def _script_json(data) -> str:
    """JSON that is safe inside <script>: no '<' at all, so no '</script>' or '<!--' in plan
    strings can end the data block (JSON.parse reads the escape back)."""
    return json.dumps(data, separators=(",", ":"), default=str).replace("<", "\\u003c")


def _view3d(scene: dict, replay, assets_dir: Path, scripts: list[str]) -> dict:
    """The replay's data; writes each arm's model file (once per content hash) into assets/."""
    timeline = build_timeline(replay, scene)
    arms = []
    for a in scene["arms"]:
        key, text = asset_script(a["urdf"], tuple(a.get("package_dirs", ())))
        path = assets_dir / f"{key}.js"
        if not path.exists():
            write_atomic(path, text)
        scripts.append(f"assets/{key}.js")
        arms.append({"name": a["name"], "asset": key, "base": a.get("base"), "joints": a["joints"],
                     "tcp": a["tcp"], "fixed": a.get("fixed") or {}})
    return {"arms": arms, "objects": _colored(scene.get("objects", [])), "timeline": timeline.to_json()}


PALETTE = ("#1a73d9", "#e6731a", "#cc1a1a", "#8e44ad", "#16a085", "#d4ac0d")


def _colored(objects: list[dict]) -> list[dict]:
    """Objects without a colour get one: the largest fixed body wood, other fixtures green,
    small parts (under 3 cm) steel, the rest from a palette in scene order."""
    out, k = [], 0
    largest = max((o for o in objects if o.get("fixed")), default=None,
                  key=lambda o: float(np.prod(o.get("size") or [0])))
    for o in objects:
        if not o.get("color"):
            size = max(o.get("size") or [0.0])
            if o is largest:
                color = "#8c7359"
            elif o.get("fixed"):
                color = "#33a640"
            elif size < 0.03:
                color = "#b8bcc4"
            else:
                color, k = PALETTE[k % len(PALETTE)], k + 1
            o = dict(o, color=color)
        out.append(o)
    return out


def build_page(plan: dict, out: Path, kernel=None) -> tuple[str, list[str]]:
    """(index.html text, asset files it needs); writes the model assets into out/assets."""
    tree, replay = page_tree(plan)
    annotate_execution(tree, ((plan.get("extras") or {}).get("execution") or {}).get("steps") or [])
    annotate_original_ids(tree, plan)
    scene, scene_source = resolve_scene(plan) if replay else (None, "the plan has no trajectories")
    assets_dir = out / "assets"
    assets_dir.mkdir(parents=True, exist_ok=True)
    scripts, view3d = [], None
    if scene and replay:
        try:
            view3d = _view3d(local_models(scene, kernel), replay, assets_dir, scripts)
            view3d["scene_source"] = scene_source
        except WriteError:                     # an asset not written is the command's error, not the plan's
            raise
        except (OSError, KeyError, ValueError, TypeError, IndexError) as exc:   # a URDF gone, a joint
            # renamed, values of the wrong shape in a plan file the schema lets through: page without 3D
            scripts.clear()
            scene_source = f"3D replay unavailable ({type(exc).__name__}: {exc}); scene from {scene_source}"
    report, report_source = harmonizer_report(plan, kernel)
    data = {
        "summary": {k: plan.get(k) for k in ("domain", "status", "reason", "success", "valid", "validation",
                                              "optimized", "plan_length", "backtracks", "planning_time_s",
                                              "execution_time_s", "bottom_level")},
        "levels": plan.get("levels") or {}, "tree": tree, "failures": failure_count(tree),
        "plan_steps": [s.get("operator", "") for s in plan.get("plan", []) if isinstance(s, dict)],
        "view3d": view3d, "scene_source": scene_source,
        "harmonizer": report, "harmonizer_source": report_source,
        "execution": _execution(plan),
        "learned": learned_rules(plan),
    }
    title = f"setplan: {plan.get('domain', 'plan')} ({plan.get('status', '?')})"
    tags = "\n".join(f'<script src="{s}"></script>' for s in
                     ["assets/three.min.js", "assets/OrbitControls.js", *scripts, "assets/learned.js",
                      "assets/viewer.js"])
    html = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>{_esc(title)}</title>
<link rel="stylesheet" href="assets/viewer.css">
</head><body>
<div id="app"><aside id="side"></aside><main id="main"><div id="stage"></div><div id="controls"></div></main></div>
<script id="plan-data" type="application/json">{_script_json(data)}</script>
{tags}
</body></html>
"""
    return html, scripts


def _esc(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def write_view(plan: dict, out, kernel=None, open_browser: bool = False) -> Path:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    html, _ = build_page(plan, out, kernel)
    static = resources.files("setplan_viewer") / "static"
    for name in STATIC:                        # each written whole (files.write_atomic) or not at all
        write_atomic(out / "assets" / name, (static / name).read_bytes())
    page = out / "index.html"
    write_atomic(page, html)
    if open_browser:
        webbrowser.open(page.resolve().as_uri())
    return page
