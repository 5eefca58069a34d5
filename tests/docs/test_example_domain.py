"""The tutorial's warehouse example, pip-installed from docs/examples/ as five distributions.

The distributions are built and installed with `pip install --no-deps --target` into a
temporary folder put on sys.path, so the main environment stays untouched; the kernel finds
them through their entry points, like any user's plugins.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from setplan import Kernel
from setplan.planning import Limits, plan, search, validate_plan, validate_tree
from setplan.planning.heuristics import blind
from setplan.testing import check_plan_file, pip_install_target

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "docs" / "examples" / "warehouse"
DISTRIBUTIONS = {"parcels": "warehouse-parcels", "truck": "warehouse-truck",
                 "packer": "warehouse-packer", "scanner": "warehouse-scanner",
                 "site": "warehouse-site"}
PLUGINS = [*DISTRIBUTIONS, "harmonizer"]
SHORTEST = {1: 7, 2: 15}          # uniform-cost search on the flat L1 domain (tutorial, step 6)


@pytest.fixture(scope="module")
def site_dir(tmp_path_factory):
    """The example installed into a temporary target folder that is on sys.path."""
    src = tmp_path_factory.mktemp("warehouse-src")
    copies = [Path(shutil.copytree(EXAMPLE / d, src / d)) for d in DISTRIBUTIONS]  # build outside docs/
    target = tmp_path_factory.mktemp("warehouse-site")
    t0 = time.perf_counter()
    pip_install_target(copies, target)
    print(f"pip install of the 5 example distributions: {time.perf_counter() - t0:.1f} s")
    with pytest.MonkeyPatch.context() as mp:
        mp.syspath_prepend(str(target))
        mp.delenv("SETPLAN_PLUGINS", raising=False)
        yield target
    for module in [m for m in sys.modules if m.startswith("warehouse_")]:
        del sys.modules[module]


def kernel() -> Kernel:
    return Kernel.discover(allow=PLUGINS)


def run(domain):
    """Plan; return the result, the plan in the original domain's ids and both verdicts."""
    result = plan(domain)
    assert result.success, result.reason
    translate = (domain.translation.plan if domain.translation else None)
    steps = translate(result.plan) if translate else result.plan
    return result, validate_plan(domain.original or domain, steps), validate_tree(result)


def test_the_five_distributions_are_discovered_by_role(site_dir):
    k = kernel()
    assert k.errors == []
    infos = {i.name: i for i in k.plugins()}
    assert set(infos) == set(PLUGINS)
    for name, dist in DISTRIBUTIONS.items():
        assert infos[name].distribution == dist and infos[name].version == "0.1.0"
        assert str(site_dir) in str(sys.modules[f"warehouse_{name}"].__file__)
    roles = {name: infos[name].roles for name in DISTRIBUTIONS}
    assert roles == {"parcels": ["designer"], "truck": ["supplier"], "packer": ["supplier"],
                     "scanner": ["supplier"], "site": ["integrator"]}
    assert infos["truck"].registered["operator"] == ["drive@L1", "load-crate@L1", "unload-crate@L1"]
    assert k.products() == ["shipment"] and k.cells() == ["warehouse"] and k.levels() == ["L0", "L1"]


@pytest.mark.parametrize("parcels", [1, 2])
def test_plans_validate_and_harmonizing_shortens_them(site_dir, parcels):
    k = kernel()
    original = k.compose("shipment", optimize=False, parcels=parcels)
    optimized = k.compose("shipment", optimize=True, parcels=parcels)
    assert optimized.notes["optimizers"] == ["harmonize"]
    lengths = {}
    for name, domain in (("original", original), ("optimized", optimized)):
        result, replay, tree = run(domain)
        assert replay.valid, f"{name}: {replay.problem}"
        assert tree.valid, f"{name}: {tree.problem}"
        lengths[name] = result.plan_length
    assert lengths["optimized"] < lengths["original"], lengths


@pytest.mark.parametrize("parcels", [1, 2])
def test_the_shortest_flat_plan_is_known(site_dir, parcels):
    """Uniform-cost search over L1 alone, from the original domain's initial state."""
    domain = kernel().compose("shipment", optimize=False, parcels=parcels, levels=["L1"])
    found = search(domain.initial, domain.operators_at("L1"), domain.goal_holds,
                   blind(None, None), "ucs", Limits(max_expansions=20_000))
    assert found.found and len(found.steps) == SHORTEST[parcels]
    assert validate_plan(domain, [s.step for s in found.steps]).valid


@pytest.mark.parametrize("parcels", [1, 2])
def test_harmonized_plan_is_as_short_as_the_shortest_flat_plan(site_dir, parcels):
    """Parcels in crates on a truck are two levels deep: the harmonizer re-expresses the
    whole chain, so no crate is set down and picked up again between the L0 steps."""
    result, replay, tree = run(kernel().compose("shipment", optimize=True, parcels=parcels))
    assert replay.valid and tree.valid
    assert result.plan_length == SHORTEST[parcels]


def test_tutorial_excerpts_are_the_example_code():
    """Every python excerpt in docs/tutorial.md is verbatim in the example (or this test)."""
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "tutorial.md").read_text(), flags=re.DOTALL)
    sources = [p.read_text() for p in EXAMPLE.rglob("*.py")] + [Path(__file__).read_text()]
    assert len(blocks) >= 10
    for block in blocks:
        assert any(_contains_lines(src, block) for src in sources), \
            f"tutorial excerpt not found in docs/examples/warehouse:\n{block}"


def _contains_lines(source: str, excerpt: str) -> bool:
    """The excerpt's non-blank lines appear consecutively in `source` (indentation aside)."""
    src = [line.strip() for line in source.splitlines() if line.strip()]
    want = [line.strip() for line in excerpt.splitlines() if line.strip()]
    return any(src[i:i + len(want)] == want for i in range(len(src)))


def test_api_reference_lists_every_register_call_with_its_parameters():
    """docs/api.md has a row per public `Registrar` method naming each of its parameters."""
    import inspect

    from setplan.registry import Registrar
    text = (ROOT / "docs" / "api.md").read_text()
    for name, method in inspect.getmembers(Registrar, inspect.isfunction):
        if name.startswith("_"):
            continue
        row = next((line for line in text.splitlines() if line.startswith(f"| `{name}(")), None)
        assert row is not None, f"docs/api.md has no row for register.{name}"
        params = [p for p in inspect.signature(method).parameters if p != "self"]
        missing = [p for p in params if p not in re.split(r"(?<!\\)\|", row)[1]]
        assert not missing, f"docs/api.md: register.{name} lacks parameters {missing}"


def test_api_reference_signatures_match_the_kernel():
    """The fields of Operator, its roles and the models, and the parameters of the kernel's
    and planner's main calls, as docs/api.md spells them."""
    import dataclasses
    import inspect

    from setplan import CellModel, InputRole, Kernel, Operator, OutputRole, ProductModel
    from setplan.planning import validate_plan
    text = (ROOT / "docs" / "api.md").read_text()

    for cls in (Operator, InputRole, OutputRole, ProductModel, CellModel):
        doc = text[text.index(f"{cls.__name__}("):]
        doc = doc[:doc.index("\n```") if "```" in doc else len(doc)]
        missing = [f.name for f in dataclasses.fields(cls) if f"{f.name}" not in doc]
        assert not missing, f"docs/api.md: {cls.__name__} lacks {missing}"
    for name, fn in (("Kernel.discover", Kernel.discover), ("kernel.compose", Kernel.compose),
                     ("plan", plan), ("validate_plan", validate_plan)):
        row = next(line for line in text.splitlines() if line.startswith(f"| `{name}("))
        params = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls", "options", "params")]
        missing = [p for p in params if p not in row]
        assert not missing, f"docs/api.md: {name} lacks parameters {missing}"


def test_the_tutorial_commands(site_dir, tmp_path):
    """`setplan plugins`, `setplan plan --product shipment --json`, `setplan explain`."""
    env = dict(os.environ, SETPLAN_PLUGINS=",".join(PLUGINS),
               PYTHONPATH=os.pathsep.join([str(site_dir), os.environ.get("PYTHONPATH", "")]))
    cli = [sys.executable, "-m", "setplan.cli"]

    def setplan(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([*cli, *args], check=False, capture_output=True, text=True, env=env,
                              timeout=120)

    listed = setplan("plugins", "--json")
    assert listed.returncode == 0, listed.stderr
    assert {p["name"] for p in json.loads(listed.stdout)} == set(PLUGINS)
    out = tmp_path / "plan.json"
    planned = setplan("plan", "--product", "shipment", "--json", str(out))
    assert planned.returncode == 0, planned.stdout + planned.stderr
    data = check_plan_file(out)
    assert data["success"] and data["valid"] and data["domain"] == "shipment@warehouse"
    explained = setplan("explain", str(out))
    assert explained.returncode == 0 and "scan-truck" in explained.stdout


def _transcripts(text: str) -> list[list[tuple[str, list[str]]]]:
    """The tutorial's shell blocks of `setplan plan` and `setplan explain`: per block, each
    `$ setplan ...` line with the output lines after it (a block cut with '...' is left out)."""
    out = []
    for block in re.findall(r"```\n(\$ setplan .*?)```", text, flags=re.DOTALL):
        lines = block.rstrip("\n").splitlines()
        if any(line.strip() == "..." for line in lines) or not lines[0].startswith(("$ setplan plan", "$ setplan explain")):
            continue
        runs: list[tuple[str, list[str]]] = []
        for line in lines:
            if line.startswith("$ "):
                runs.append((line[2:], []))
            else:
                runs[-1][1].append(line)
        out.append(runs)
    return out


def _timeless(lines: list[str]) -> list[str]:
    """Output with its times masked: timestamps and seconds vary, counts do not."""
    return [re.sub(r"\d+\.\d+ s\b", "T s", line).rstrip() for line in lines]


def test_the_tutorials_transcripts_are_what_the_commands_print(site_dir, tmp_path):
    """Every count in the tutorial's `setplan plan` and `setplan explain` transcripts (steps,
    searches, expansions, backtracks, the plans) is what the command prints today."""
    env = dict(os.environ, SETPLAN_PLUGINS=",".join(PLUGINS),
               PYTHONPATH=os.pathsep.join([str(site_dir), os.environ.get("PYTHONPATH", "")]))
    blocks = _transcripts((ROOT / "docs" / "tutorial.md").read_text())
    assert len(blocks) >= 4
    for runs in blocks:
        for command, expected in runs:
            argv = command.split()[1:]
            done = subprocess.run([sys.executable, "-m", "setplan.cli", *argv], check=False, capture_output=True,
                                  text=True, env=env, timeout=120, cwd=tmp_path)
            printed = done.stderr.splitlines() + done.stdout.splitlines()
            assert _timeless(printed) == _timeless(expected), f"docs/tutorial.md: `{command}` now prints:\n" \
                                                               + "\n".join(printed)
