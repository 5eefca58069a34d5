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
