"""`setplan new-plugin`: each role's package installs, is discovered and passes its own test.

All eight packages (one per role) are written by the command line, installed with one
`pip install --no-deps --target` into a temporary folder (the main environment stays
untouched) and found by the kernel through their entry points.
"""
from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from setplan import Kernel
from setplan.cli import main
from setplan.planning import plan
from setplan.scaffold import ROLES, Names, write_plugin
from setplan.testing import pip_install_target


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """One package per role, written by `setplan new-plugin` and installed into a target."""
    out = tmp_path_factory.mktemp("new-plugins")
    for role in ROLES:
        assert main(["new-plugin", "--role", role, f"scaffold-{role}", "--out", str(out)]) == 0
    target = tmp_path_factory.mktemp("new-plugins-site")
    t0 = time.perf_counter()
    pip_install_target(sorted(out.iterdir()), target)
    print(f"pip install of {len(ROLES)} generated packages: {time.perf_counter() - t0:.1f} s")
    with pytest.MonkeyPatch.context() as mp:
        mp.syspath_prepend(str(target))
        mp.delenv("SETPLAN_PLUGINS", raising=False)
        yield out, target
    for module in [m for m in sys.modules if m.startswith("scaffold_")]:
        del sys.modules[module]


def test_package_layout(tmp_path):
    root = write_plugin("supplier", "scaffold-supplier", tmp_path)
    assert root == tmp_path / "scaffold-supplier"
    assert sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()) == [
        "README.md", "pyproject.toml", "scaffold_supplier/__init__.py", "tests/test_scaffold_supplier.py"]
    pyproject = (root / "pyproject.toml").read_text()
    assert '[project.entry-points.setplan]\nscaffold-supplier = "scaffold_supplier"' in pyproject


@pytest.mark.parametrize("role", ROLES)
def test_each_role_is_discovered_with_that_role(generated, role):
    _, target = generated
    kernel = Kernel.discover(allow=[f"scaffold-{role}"])
    assert kernel.errors == []
    (info,) = kernel.plugins()
    assert (info.name, info.distribution, info.version) == (f"scaffold-{role}", f"scaffold-{role}", "0.1.0")
    assert info.roles == [role] and info.registered
    assert str(target) in sys.modules[f"scaffold_{role}"].__file__


def test_generated_tests_pass_against_the_installed_packages(generated):
    out, target = generated
    env = dict(os.environ, PYTHONPATH=str(target))
    env.pop("SETPLAN_PLUGINS", None)
    tests = [str(out / f"scaffold-{role}" / "tests") for role in ROLES]
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *tests],
                          check=False, capture_output=True, text=True, env=env, cwd=out, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"{len(ROLES)} passed" in done.stdout


def test_all_generated_plugins_load_together(generated):
    kernel = Kernel.discover(allow=[f"scaffold-{role}" for role in ROLES])
    assert kernel.errors == [] and len(kernel.plugins()) == len(ROLES)
    assert kernel.products() == ["scaffold-designer"] and kernel.cells() == ["scaffold-integrator"]
    domain = kernel.compose("scaffold-designer", levels=["L0"], optimize=True, parts=2)
    assert domain.notes["optimizers"] == ["scaffold-optimizer"]
    assert domain.operator("finish").rules == ["only while the station is open"]
    result = plan(domain)
    assert result.success and result.plan_length == 2


def test_names_and_refusals(tmp_path, capsys):
    assert Names.of("my-gripper") == Names("my-gripper", "my_gripper", "MyGripper")
    for bad in ("", "1abc", "my gripper", "a--b", "-x"):
        with pytest.raises(ValueError):
            Names.of(bad)
    write_plugin("executor", "twice", tmp_path)
    assert main(["new-plugin", "--role", "executor", "twice", "--out", str(tmp_path)]) == 2
    assert "already exists" in capsys.readouterr().err
    with pytest.raises(ValueError, match="unknown role"):
        write_plugin("painter", "x", tmp_path)
