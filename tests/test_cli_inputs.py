"""Command-line inputs checked before any work: output paths, numeric ranges, plan files for
`explain`, levels without operators, allow-listed plugins, bench settings, a closed pipe."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import setplan
from setplan import (
    Composite,
    FiniteSet,
    InputRole,
    Instance,
    Kernel,
    Operator,
    OutputRole,
    ProductModel,
)
from setplan.bench import check_settings
from setplan.cli import main, plan_once
from setplan.testing import check_plan_file

LAMP = Composite("Lamp", name="Lamp")
LIT = Composite("Lamp", {"on": FiniteSet("Bool", [True])}, name="lit lamp")


class LampPlugins:
    """A product planned on L0 and a level L1 that nobody gives operators."""

    @setplan.hookimpl
    def setplan_designer_register(self, register):
        register.base("Lamp", "lamps")
        switch = Operator("switch_on", "L0", (InputRole("lamp", LAMP),), (OutputRole("lamp", LIT),),
                          lambda b, ctx: {"lamp": b["lamp"].with_roles(on=True)})
        register.product("lamp", lambda **_: ProductModel(
            "lamp", (Instance("Lamp", "lamp_1", {"on": False}),), (LIT,), (switch,), {}))

    @setplan.hookimpl
    def setplan_integrator_register(self, register):
        register.level("L0", 0, "lamp steps")
        register.level("L1", 1, "a level without operators")


def _exits_2(argv, capsys) -> str:
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err


@pytest.mark.parametrize("argv,words", [
    (["plan", "--screws", "1", "--json", "{tmp}/nonexistent/x.json"], ["--json", "nonexistent", "does not exist"]),
    (["plan", "--screws", "1", "--execute", "sim", "--record", "{tmp}/nonexistent/x.gif"], ["--record", "nonexistent"]),
    (["plan", "--screws", "1", "--json", "{tmp}"], ["is a directory"]),
    (["plan", "--screws", "1", "--execute", "sim", "--noise", "10"], ["--noise", "0..0.2 m", "got 10"]),
    (["plan", "--screws", "1", "--noise", "nan"], ["--noise", "finite"]),
    (["plan", "--screws", "1", "--noise", "-0.01"], ["--noise"]),
    (["plan", "--screws", "1", "--noise", "lots"], ["--noise", "number"]),
    (["plan", "--seed", "-1"], ["--seed", ">= 0"]),
    (["bench", "--runs", "0", "--out", "{tmp}/b"], ["--runs", ">= 1"]),
    (["bench", "--workers", "0", "--out", "{tmp}/b"], ["--workers"]),
    (["bench", "--noise", "inf", "--out", "{tmp}/b"], ["--noise"]),
    (["bench", "--out", "{tmp}/file.txt/b"], ["--out", "not a writable directory"]),
    (["optimize", "--out", "{tmp}/nonexistent/domain.json"], ["--out", "nonexistent"]),
    (["export-pddl", "--out", "{tmp}/file.txt"], ["it is a file"]),
])
def test_bad_options_end_at_once_naming_the_option(tmp_path, capsys, argv, words):
    (tmp_path / "file.txt").write_text("x")
    err = _exits_2([a.replace("{tmp}", str(tmp_path)) for a in argv], capsys)
    for word in words:
        assert word in err, err


@pytest.fixture(scope="module")
def good_plan(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("plan") / "good.json"
    assert main(["plan", "--screws", "1", "--json", str(path)]) == 0
    check_plan_file(path)
    return path


def _one_line_error(capsys, *words) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    for word in words:
        assert word in lines[0], err
    return lines[0]


@pytest.mark.parametrize("make,words", [
    (lambda d: Path("/dev/zero"), ["/dev/zero", "character device, not a plan file"]),
    (lambda d: d, ["is a directory, not a plan file"]),
    (lambda d: os.mkfifo(d / "plan.json") or d / "plan.json", ["plan.json", "is a FIFO"]),
])
def test_explain_refuses_a_special_file_at_once(tmp_path, capsys, make, words):
    """/dev/zero was read until memory ran out (34 s), a FIFO waited for a writer forever."""
    assert main(["explain", str(make(tmp_path))]) == 2
    _one_line_error(capsys, "setplan explain: error:", *words)


def test_explain_names_the_first_bad_field(tmp_path, capsys, good_plan):
    data = json.loads(good_plan.read_text())
    data["tree"][0]["children"][1]["failed"] = [{"step": "x", "level": "L1"}]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    assert main(["explain", str(path)]) == 2
    _one_line_error(capsys, str(path), "field 'tree[0].children[1].failed[0]' missing reason, partial")


def test_a_plan_file_that_cannot_be_written_is_one_line_and_exit_1(capsys):
    """/dev/full (a full disk) passes the checks before planning; the write itself fails."""
    assert main(["plan", "--screws", "1", "--json", "/dev/full"]) == 1
    _one_line_error(capsys, "setplan plan: error: /dev/full: cannot be written: No space left on device")


def _setplan() -> list[str]:
    return [sys.executable, "-c", "import sys; from setplan_cli import main; sys.exit(main())"]


def test_a_file_size_limit_leaves_no_partial_plan_file(tmp_path):
    """`ulimit -f`: the write fails with 'File too large'; no plan.json, no temporary file."""
    import resource
    out = tmp_path / "plan.json"
    done = subprocess.run([*_setplan(), "plan", "--screws", "1", "--json", str(out)], capture_output=True,
                          text=True, timeout=120,
                          preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (2048, 2048)))
    assert done.returncode == 1 and "Traceback" not in done.stderr, done.stderr
    assert f"{out}: cannot be written: File too large (no file was written)" in done.stderr.splitlines()[-1]
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_while_plugins_load_is_one_line_and_exit_130(monkeypatch, capsys):
    def interrupted(*_a, **_k):
        raise KeyboardInterrupt
    monkeypatch.setattr(Kernel, "discover", interrupted)
    assert main(["plugins"]) == 130
    assert capsys.readouterr().err.strip() == "setplan: interrupted"


def test_ctrl_c_while_planning_exits_130_with_one_line_and_writes_nothing(tmp_path):
    import signal
    out = tmp_path / "plan.json"
    proc = subprocess.Popen([*_setplan(), "plan", "--screws", "8", "--levels", "L0,L1,L2", "-v",
                             "--json", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    first = proc.stderr.readline()                 # planning has begun
    proc.send_signal(signal.SIGINT)
    _, rest = proc.communicate(timeout=120)
    assert first.startswith("[") and proc.returncode == 130, (first, rest)
    assert "Traceback" not in rest and rest.strip().splitlines()[-1] == "setplan plan: interrupted"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("content,words", [
    (None, "no such file"), ("", "is empty"), ("TRUNC", "looks truncated"), ("[1, 2]", "is not a plan"),
    ('{"status": "success"}', "missing success"),
])
def test_explain_refuses_what_is_not_a_plan_naming_the_file(tmp_path, capsys, good_plan, content, words):
    path = tmp_path / "case.json"
    if content is not None:
        path.write_text(good_plan.read_text()[:200] if content == "TRUNC" else content)
    assert main(["explain", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and words in err and "Traceback" not in err


def test_explain_reads_a_good_plan_and_refuses_another_products(capsys, good_plan):
    assert main(["explain", str(good_plan)]) == 0
    assert "success" in capsys.readouterr().out
    assert main(["explain", str(good_plan), "--product", "other"]) == 2
    assert "is a plan of product" in capsys.readouterr().err


def test_a_level_without_operators_is_named_as_such():
    kernel = Kernel.discover(allow=[], extra=[("lamps", LampPlugins())])
    _, result, _ = plan_once(kernel, "lamp", {}, False, ["L0"], 0)
    assert result.success
    with pytest.raises(ValueError, match="level L1 has no operators"):
        plan_once(kernel, "lamp", {}, False, ["L0", "L1"], 0)


def test_plugins_left_out_by_the_allow_list_are_named_when_needed(monkeypatch):
    monkeypatch.setenv("SETPLAN_PLUGINS", "box-assembly,dualarm-cell,box-asembly")
    kernel = Kernel.discover()
    assert any("'box-asembly'" in w and "did you mean 'box-assembly'" in w for w in kernel.warnings)
    assert "panda-arm" in kernel.not_allowed
    with pytest.raises(Exception, match="installed but not allowed by SETPLAN_PLUGINS: .*panda-arm"):
        kernel.compose("box-assembly", levels=["L0", "L1"], screws=1)


def test_a_missing_optimizer_is_a_warning_and_the_json_says_not_optimized(tmp_path, monkeypatch, capsys):
    allowed = [n for n in Kernel.discover().infos if n != "harmonizer"]
    monkeypatch.setenv("SETPLAN_PLUGINS", ",".join(allowed))
    out = tmp_path / "plan.json"
    assert main(["plan", "--screws", "1", "--json", str(out)]) == 0
    err = capsys.readouterr().err
    assert "no optimizer plugin is loaded" in err and "harmonizer" in err
    assert check_plan_file(out)["optimized"] is False


def test_a_bench_out_with_other_settings_is_refused_with_the_difference(tmp_path):
    settings = {"product": "p", "levels": ["L0"], "execute": None, "noise": None, "blocked": []}
    check_settings(tmp_path / "settings.json", settings, has_rows=False)
    check_settings(tmp_path / "settings.json", dict(settings), has_rows=True)       # same: continue
    with pytest.raises(ValueError, match=r"execute: None there, 'sim' here; noise: None there, 0.1 here"):
        check_settings(tmp_path / "settings.json", dict(settings, execute="sim", noise=0.1), has_rows=True)


def test_a_closed_pipe_ends_quietly():
    exe = Path(sys.executable).with_name("setplan")
    proc = subprocess.Popen([str(exe), "plugins", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()                       # the reader is gone before anything is written
    err = proc.stderr.read().decode()
    proc.wait(timeout=60)
    assert "Traceback" not in err and "BrokenPipeError" not in err


def test_allow_list_warnings_show_for_every_command(monkeypatch, capsys):
    monkeypatch.setenv("SETPLAN_PLUGINS", "box-assembly,box-asembly")
    assert main(["plugins"]) == 0
    assert "did you mean 'box-assembly'" in capsys.readouterr().err


def test_bench_refuses_an_optimized_sweep_without_an_optimizer(tmp_path, monkeypatch, capsys):
    allowed = [n for n in Kernel.discover().infos if n != "harmonizer"]
    monkeypatch.setenv("SETPLAN_PLUGINS", ",".join(allowed))
    assert main(["bench", "--runs", "1", "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err
    assert "needs an optimizer plugin" in err and "harmonizer" in err and not (tmp_path / "b" / "runs.csv").exists()
