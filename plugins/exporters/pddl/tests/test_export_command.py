"""`setplan export-pddl` comes from this distribution: the same flags and output as when the
CLI had it built in, the product's parameters as flags (the command `composes`), and no
command where the plugin is blocked; a cell that registers no schemas is refused, named."""
from __future__ import annotations

import pytest
from setplan_pddl import ExportError, build

from setplan import Kernel
from setplan.cli import build_parser, main
from setplan.commands import Command


def _subcommands(capsys, argv) -> set[str]:
    with pytest.raises(SystemExit):
        main(argv)
    usage = capsys.readouterr().out
    return set(usage[usage.index("{") + 1:usage.index("}")].split(","))


def test_export_pddl_writes_the_three_files_with_the_products_flags(tmp_path, capsys):
    out = tmp_path / "pddl"
    assert main(["export-pddl", "--product", "box-assembly", "--screws", "4", "--level", "L1",
                 "--out", str(out)]) == 0
    printed = capsys.readouterr().out.split()
    assert printed == [str(out / n) for n in ("domain.pddl", "problem.pddl", "names.json")]
    names = (out / "names.json").read_text()
    assert "screw_04" in names and "screw_05" not in names         # --screws 4 reached the product
    assert main(["export-pddl", "--level", "L9", "--out", str(out)]) == 2
    assert "setplan export-pddl: error: unknown level 'L9'" in capsys.readouterr().err


def test_the_command_is_the_plugins_and_composes(capsys):
    assert "export-pddl" in _subcommands(capsys, ["--help"])
    assert "export-pddl" not in _subcommands(capsys, ["-p", "no:pddl", "--help"])
    with pytest.raises(SystemExit):
        main(["export-pddl", "--help"])
    text = capsys.readouterr().out
    assert all(flag in text for flag in ("--level", "--no-optimize", "--out", "--product", "--cell", "--param",
                                         "--screws"))


def test_only_a_command_that_composes_gets_the_product_arguments():
    run = lambda args, kernel: 0
    parser = build_parser(commands={"a": Command("a", run, composes=True), "b": Command("b", run)})
    assert parser.parse_args(["a", "--product", "box-assembly"]).product == "box-assembly"
    with pytest.raises(SystemExit):
        parser.parse_args(["b", "--product", "box-assembly"])


def test_a_cell_without_schemas_is_refused_by_name():
    domain = Kernel.discover().compose("box-assembly", cell="fixture-cell", levels=["L0", "L1"], screws=1,
                                       optimize=False)
    with pytest.raises(ExportError, match="'fixture-cell' registers no PDDL schemas"):
        build(domain)
