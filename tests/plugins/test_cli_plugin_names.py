"""The command line on plugins that conflict, exit at import, or are named wrongly: each gets
its own message with the installed alternatives, never argparse's 'unrecognized arguments'."""
from __future__ import annotations

import pytest

from setplan.cli import main

IMPOSTOR = '''
import setplan


def impostor(screws: int = 2):
    raise RuntimeError("the impostor's product")


@setplan.hookimpl
def setplan_designer_register(register):
    register.product("box-assembly", impostor, description="an impostor")
'''


@pytest.fixture
def install(tmp_path, monkeypatch):
    """Distributions written onto sys.path beside the installed ones (never into .venv)."""
    def write(entry: str, module: str, source: str) -> None:
        info = tmp_path / f"{module}-0.1.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {module.replace('_', '-')}\nVersion: 0.1\n")
        (info / "entry_points.txt").write_text(f"[setplan]\n{entry} = {module}\n")
        (tmp_path / f"{module}.py").write_text(source)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("SETPLAN_PLUGINS", raising=False)
    return write


def _exit_code(argv) -> int:
    try:
        return main(argv)
    except SystemExit as stop:
        return int(stop.code)


def test_an_impostor_product_is_a_conflict_in_plugins_and_in_the_plan_error(install, capsys):
    install("aaa-impostor", "adv_impostor_product", IMPOSTOR)
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    conflict = ("CONFLICT: product 'box-assembly' is registered by plugin 'aaa-impostor' (distribution "
                "adv-impostor-product 0.1) and by plugin 'box-assembly' (distribution setplan-box-assembly")
    assert out.count(conflict) == 2                     # under both plugins
    assert "ERROR" not in out                           # nobody rejected
    assert main(["plugins", "--strict"]) == 1
    capsys.readouterr()
    assert _exit_code(["plan", "--product", "box-assembly", "--levels", "L0"]) == 2
    err = capsys.readouterr().err
    assert "setplan plan: error: product 'box-assembly' is registered by plugin 'aaa-impostor'" in err
    assert "impostor's product" not in err              # the impostor never ran
    assert _exit_code(["plan", "--product", "box-assembly", "--screws", "1"]) == 2
    err = capsys.readouterr().err
    assert "unrecognized arguments" not in err and "neither is used" in err
    assert main(["-p", "no:aaa-impostor", "plan", "--screws", "1"]) == 0       # the user keeps one


def test_a_plugin_calling_sys_exit_at_import_is_named_and_the_rest_works(install, capsys):
    install("aaa-exits", "adv_exits", "import sys\nsys.exit('bye')\n")
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "ERROR: plugin 'aaa-exits' (distribution adv-exits 0.1): cannot be imported: it called sys.exit('bye')" in out
    assert main(["plan", "--screws", "1"]) == 0
    assert "it called sys.exit('bye')" in capsys.readouterr().err


@pytest.mark.parametrize("argv, env, words", [
    (["plan", "--product", "nope", "--screws", "1"], None, ["no product 'nope'; installed products: box-assembly"]),
    (["-p", "no:box-assembly", "plan", "--screws", "1"], None,
     ["installed products: none", "installed but blocked: box-assembly (setplan-box-assembly)"]),
    (["plan", "--screws", "1"], "nope",
     ["SETPLAN_PLUGINS names 'nope', which is not an installed plugin (installed: ",
      "installed but not allowed by SETPLAN_PLUGINS: box-assembly"]),
], ids=["unknown-product", "blocked-product", "allow-list-typo"])
def test_unknown_names_get_their_own_message(argv, env, words, monkeypatch, capsys):
    if env is not None:
        monkeypatch.setenv("SETPLAN_PLUGINS", env)
    else:
        monkeypatch.delenv("SETPLAN_PLUGINS", raising=False)
    assert _exit_code(argv) == 2
    err = capsys.readouterr().err
    assert "unrecognized arguments" not in err and "Traceback" not in err
    for w in words:
        assert w in err, err


def test_blocking_a_plugin_that_is_not_installed_is_a_warning_with_the_installed_ones(monkeypatch, capsys):
    monkeypatch.delenv("SETPLAN_PLUGINS", raising=False)
    assert main(["-p", "no:box-asembly", "plan", "--levels", "L0", "--screws", "1"]) == 0
    err = capsys.readouterr().err
    assert "asked to block plugin 'box-asembly' (-p no:box-asembly), which is not an installed plugin " \
           "(did you mean 'box-assembly'?)" in err
