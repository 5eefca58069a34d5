"""Regenerate the committed plan fixtures (run from the repository root, ~1 min):

    .venv/bin/python plugins/viewer/tests/make_fixtures.py

A planned and an executed one-screw L0-L2 plan: small (about 100 kB), with failed
refinements on L1, trajectories on L2 and (executed) localization errors."""
import os
import subprocess
import sys
from pathlib import Path

DATA = Path(__file__).with_name("data")
# the executed fixture is older: its trajectories have no "held" (the viewer then guesses)
RUNS = {"plan_1screw.json": [], "plan_1screw_executed.json": ["--execute", "sim"]}

if __name__ == "__main__":
    env = dict(os.environ, VK_ICD_FILENAMES="/usr/share/vulkan/icd.d/lvp_icd.json")
    setplan = Path(sys.executable).with_name("setplan")
    for name, extra in RUNS.items():
        subprocess.run([str(setplan), "plan", "--screws", "1", "--levels", "L0,L1,L2",
                        "--json", str(DATA / name), *extra], check=True, env=env)
        print(DATA / name)
