"""L2 code is never called from L0 or L1: planning the discrete levels loads no geometry (nor
numpy, nor the product-file schema: start-up stays small, issue 12)."""
import subprocess
import sys

SCRIPT = """
import sys
from setplan import Kernel
from setplan.planning import plan
result = plan(Kernel.discover().compose("box-assembly", cell="dualarm-cell", levels=["L0", "L1"], screws=2))
assert result.success
loaded = [m for m in ("numpy", "pinocchio", "placo", "fcl", "ompl", "sapien", "pydantic",
                      "setplan_geometry.engine", "setplan_dualarm_cell.geo_ops") if m in sys.modules]
print(",".join(loaded))
"""


def test_discrete_planning_loads_no_geometry_or_simulation():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == ""


def test_geometry_runs_only_in_level_l2_searches(monkeypatch):
    from setplan_dualarm_cell.geo_ops import DualArmGeometry

    from setplan import Kernel
    from setplan.planning import hierarchical, plan

    levels_searching: list[str] = []
    original_search = hierarchical.search

    def tracking_search(state, operators, *args, **kwargs):
        levels_searching.append(operators[0].level if operators else "?")
        try:
            return original_search(state, operators, *args, **kwargs)
        finally:
            levels_searching.pop()

    calls: list[str] = []
    original_run = DualArmGeometry.run

    def tracking_run(self, skill, *args, **kwargs):
        calls.append(levels_searching[-1] if levels_searching else "outside any search")
        return original_run(self, skill, *args, **kwargs)

    monkeypatch.setattr(hierarchical, "search", tracking_search)
    monkeypatch.setattr(DualArmGeometry, "run", tracking_run)
    result = plan(Kernel.discover().compose("box-assembly", cell="dualarm-cell", levels=["L0", "L1", "L2"], screws=1))
    assert result.success
    assert calls and set(calls) == {"L2"}


# the discrete distributions alone: the geometry, simulation, exporter and viewer packages
# (and the libraries behind them) cannot be imported, as in a venv without the extras
WITHOUT_EXTRAS = """
import sys
for name in ("setplan_geometry", "setplan_sim", "setplan_pddl", "setplan_viewer", "setplan_fixture_cell",
             "numpy", "pinocchio", "placo", "fcl", "ompl", "coal", "sapien", "open3d", "pycolmap", "cv2"):
    sys.modules[name] = None
from setplan import Kernel
from setplan.planning import plan
kernel = Kernel.discover(block=["geometry", "sim", "pddl", "viewer", "fixture-cell"])
assert not kernel.errors, kernel.errors
assert kernel.levels() == ["L0", "L1"], kernel.levels()
assert "pddl-schemas/dualarm-cell" not in kernel.registered("service")
result = plan(kernel.compose("box-assembly", levels=["L0", "L1"], screws=4))
print(result.success, result.plan_length, result.backtracks)
"""


def test_without_the_extras_the_cell_still_gives_l0_l1_and_plans_the_same():
    """L0 and L1 are the cell's (the geometry engine adds only L2): without any extra they are
    there, with the same plan as in the full install."""
    out = subprocess.run([sys.executable, "-c", WITHOUT_EXTRAS], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr

    from setplan import Kernel
    from setplan.planning import plan
    full = plan(Kernel.discover().compose("box-assembly", levels=["L0", "L1"], screws=4))
    assert out.stdout.split() == ["True", str(full.plan_length), str(full.backtracks)]


def test_who_registers_which_level():
    from setplan import Kernel
    kernel = Kernel.discover()
    owners = {n: {p.name for p in kernel.plugins() if n in p.registered.get("level", [])} for n in kernel.levels()}
    # both cells declare L0-L1 alike (a shared word, kept once): neither needs the other installed
    assert owners["L0"] == owners["L1"] == {"dualarm-cell", "fixture-cell"}
    assert owners["L2"] == {"geometry"} and owners["L3"] == {"sim"}
