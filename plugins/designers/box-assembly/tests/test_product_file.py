"""The designer's product file: the embedded default loads, bad files name file, line, field."""
import pytest
from setplan import Kernel
from setplan_box_assembly.product_file import (
    DEFAULT_FILE,
    ProductFileError,
    load_product_file,
)

GOOD = DEFAULT_FILE.read_text()


def test_default_file_loads():
    spec = load_product_file()
    assert spec.name == "box-assembly" and spec.max_screws == 60 and spec.part_sizes["box"][2] == 0.05


@pytest.mark.parametrize("old,new,field,line", [
    ("size: [0.10, 0.06, 0.05]", "size: [0.10, -1, 0.05]", "parts.box.size", 7),
    ("max: 60", "max: sixty", "screws.max", 16),
    ("  lid:\n    size: [0.10, 0.06, 0.012]\n", "", "parts.lid", 5),
    ("lid_attached: true", "lid_attached: 3", "goal.lid_attached", 18),
])
def test_malformed_file_names_file_line_and_field(tmp_path, old, new, field, line):
    path = tmp_path / "bad.yaml"
    assert old in GOOD
    path.write_text(GOOD.replace(old, new))
    with pytest.raises(ProductFileError) as err:
        load_product_file(path)
    assert err.value.field.startswith(field) and str(path) in str(err.value)
    assert err.value.line is not None and abs(err.value.line - line) <= 2


def test_yaml_syntax_error_has_a_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("product: [unclosed\n")
    with pytest.raises(ProductFileError) as err:
        load_product_file(path)
    assert err.value.line is not None


def test_a_bad_product_file_registers_nothing_and_plans_nothing(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(GOOD.replace("max: 60", "max: 0"))
    kernel = Kernel.discover()
    with pytest.raises(ProductFileError):
        kernel.compose("box-assembly", levels=["L0", "L1"], screws=2, product_file=str(path))


def test_screw_count_out_of_range_is_rejected():
    kernel = Kernel.discover()
    with pytest.raises(ValueError, match="1..60"):
        kernel.compose("box-assembly", levels=["L0", "L1"], screws=61)


def test_cli_reports_a_bad_product_file_with_its_line(tmp_path, capsys):
    from setplan.cli import main
    path = tmp_path / "bad.yaml"
    path.write_text(GOOD.replace("max: 60", "max: sixty"))
    assert main(["plan", "--product-file", str(path), "--screws", "2"]) == 2
    err = capsys.readouterr().err
    assert f"{path}:" in err and "screws.max" in err
