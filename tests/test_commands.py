"""Plugins own their subcommands: a command appears where its plugin is installed, and a
plugin command's failure is reported with the command's name, not a traceback."""
from __future__ import annotations

import pytest

from setplan.cli import _plugin_command, build_parser, main
from setplan.commands import Command
from setplan.registry import Origin, PluginError, Registrar


def _subcommands(capsys, argv) -> set[str]:
    """The subcommands `setplan ... --help` lists in its usage line ({plugins,products,...})."""
    with pytest.raises(SystemExit):
        main(argv)
    usage = capsys.readouterr().out
    return set(usage[usage.index("{") + 1:usage.index("}")].split(","))


def test_view_comes_from_the_viewer_plugin(capsys):
    assert "view" in _subcommands(capsys, ["--help"])
    blocked = _subcommands(capsys, ["-p", "no:viewer", "--help"])
    assert "view" not in blocked and "plan" in blocked


def test_a_registered_command_gets_its_arguments_and_the_kernel(capsys, monkeypatch):
    seen = {}

    def run(args, kernel) -> int:
        seen.update(name=args.name, kernel=kernel)
        return 0

    command = Command("hello", run, lambda p: p.add_argument("name"), help="say hello")
    parser = build_parser(commands={"hello": command})
    assert "say hello" in parser.format_help()
    args = parser.parse_args(["hello", "world"])
    monkeypatch.setattr("setplan.cli._kernel", lambda args: "the kernel")
    assert args.func(args) == 0
    assert seen == {"name": "world", "kernel": "the kernel"}


def test_a_failing_command_names_itself(capsys, monkeypatch):
    def run(args, kernel) -> int:
        raise RuntimeError("no such folder")

    monkeypatch.setattr("setplan.cli._kernel", lambda args: None)
    assert _plugin_command(Command("broken", run))(None) == 2
    assert "setplan broken: error: RuntimeError: no such folder" in capsys.readouterr().err


def test_registrar_refuses_builtin_names_and_non_callables():
    register = Registrar(Origin("p", "dist-p", "1"))
    with pytest.raises(PluginError, match="built-in"):
        register.command("plan", lambda args, kernel: 0)
    with pytest.raises(PluginError, match="callable"):
        register.command("x", "not a function")
    register.command("ok", lambda args, kernel: 0, help="fine")
    assert [(i.kind, i.name) for i in register.items] == [("command", "ok")]
