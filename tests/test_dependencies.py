"""Lean, honest dependencies, read from the pyprojects (no install): the discrete showcase
declares no geometry, simulation or vision library without an extra, pins carry their reason,
and scripts/setup.sh installs every distribution folder with every extra it declares."""
from __future__ import annotations

import re
import subprocess
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DISCRETE = ["plugins/harmonizer", "plugins/designers/box-assembly", "plugins/suppliers/panda-arm",
            "plugins/suppliers/screwdriver", "plugins/suppliers/vision", "plugins/integrators/dualarm-cell"]
HEAVY = {"sapien", "open3d", "ompl", "pin", "placo", "python-fcl", "pycolmap", "coal", "opencv-python",
         "opencv-python-headless", "setplan-geometry", "setplan-sim"}


def _project(folder: str) -> dict:
    return tomllib.loads((ROOT / folder / "pyproject.toml").read_text())["project"]


def _name(requirement: str) -> str:
    return re.split(r"[\s\[<>=!~;]", requirement, maxsplit=1)[0].lower()


def _folders() -> list[str]:
    return sorted(str(p.parent.relative_to(ROOT)) for p in (ROOT / "plugins").rglob("pyproject.toml")
                  if "node_modules" not in p.parts)


def test_the_discrete_showcase_declares_no_heavy_dependency():
    for folder in DISCRETE:
        assert not {_name(r) for r in _project(folder).get("dependencies", [])} & HEAVY, folder


def test_exact_pins_say_why():
    """An exact pin (==) is a known incompatibility and says so on the line above."""
    for folder in _folders():
        lines = (ROOT / folder / "pyproject.toml").read_text().splitlines()
        for i, line in enumerate(lines):
            if re.match(r'\s*"[^"]+==', line):
                assert lines[i - 1].strip().startswith("#"), f"{folder}: {line.strip()} without its reason"


def test_setup_installs_every_folder_with_all_its_extras():
    script = (ROOT / "scripts/setup.sh").read_text()
    body = re.search(r"^with_extras\(\) \{\n.*?^\}\n", script, re.S | re.M).group(0)
    out = subprocess.run(["bash", "-c", body.replace(".venv/bin/python", "python3") + 'with_extras "$@"', "-",
                          *_folders()], capture_output=True, text=True, cwd=ROOT, check=True).stdout.split()
    want = []
    for folder in _folders():
        extras = sorted(_project(folder).get("optional-dependencies", {}))
        want.append(folder + (f"[{','.join(extras)}]" if extras else ""))
    assert out == want
    assert "plugins/integrators/dualarm-cell[geometry,pddl,sim]" in out
