"""The designer's product file: the embedded default loads; bad, hostile or mistaken files are
one ProductFileError naming file, line and field; what the file says is what is built."""
import os
from pathlib import Path

import pytest
from setplan_box_assembly.model import product_model, screw_id
from setplan_box_assembly.product_file import (
    DEFAULT_FILE,
    MAX_FILE_BYTES,
    MAX_SCREWS,
    ProductFileError,
    load_product_file,
)

from setplan import Kernel

GOOD = DEFAULT_FILE.read_text()


@pytest.fixture(scope="module")
def kernel():
    return Kernel.discover()


def _file(tmp_path, text: str | bytes, name: str = "bad.yaml"):
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def _error(path) -> ProductFileError:
    with pytest.raises(ProductFileError) as err:
        load_product_file(path, expected_name="box-assembly")
    assert str(path) in str(err.value)
    return err.value


def test_default_file_loads():
    spec = load_product_file()
    assert spec.name == "box-assembly" and spec.max_screws == 1000 and spec.part_sizes["box"][2] == 0.05


@pytest.mark.parametrize("old,new,field,line", [
    ("size: [0.10, 0.06, 0.05]", "size: [0.10, -1, 0.05]", "parts.box.size", 7),
    ("max: 1000", "max: sixty", "screws.max", 16),
    ("  lid:\n    size: [0.10, 0.06, 0.012]\n", "", "parts.lid", 5),
    ("lid_attached: true", "lid_attached: 3", "goal.lid_attached", 18),
])
def test_malformed_file_names_file_line_and_field(tmp_path, old, new, field, line):
    assert old in GOOD
    err = _error(_file(tmp_path, GOOD.replace(old, new)))
    assert err.field.startswith(field)
    assert err.line is not None and abs(err.line - line) <= 2


@pytest.mark.parametrize("text,field,words", [
    (GOOD.replace("lid_attached", "lid_atached"), "goal.lid_atached", ["lid_atached", "did you mean 'lid_attached'"]),
    (GOOD + "colour: red\n", "colour", ["unknown field 'colour'", "allowed here"]),
    (GOOD + "product: again\n", "product", ["duplicate key 'product'", "line 2"]),
    (GOOD.replace("[0.10, 0.06, 0.05]", "[.inf, 0.06, 0.05]"), "parts.box.size[0]", ["finite"]),
    (GOOD.replace("[0.10, 0.06, 0.05]", "[1.0e300, 0.06, 0.05]"), "parts.box.size[0]", ["less than or equal"]),
    (GOOD.replace("[0.10, 0.06, 0.05]", "[1e300, 0.06, 0.05]"), "parts.box.size[0]", ["less than or equal"]),
    (GOOD.replace("[0.10, 0.06, 0.05]", "[1e-9, 0.06, 0.05]"), "parts.box.size[0]", ["greater than or equal"]),
    (GOOD.replace("[0.10, 0.06, 0.05]", "[0.0, 0.06, 0.05]"), "parts.box.size[0]", ["greater than or equal"]),
    (GOOD.replace("[0.10, 0.06, 0.05]", "[.nan, 0.06, 0.05]"), "parts.box.size[0]", ["finite"]),
    (GOOD.replace("[0.10, 0.06, 0.05]", "[0.1, 0.06]"), "parts.box.size", ["at least 3"]),
    (GOOD.replace("[0.10, 0.06, 0.05]", "[true, 0.06, 0.05]"), "parts.box.size[0]", ["number"]),
    (GOOD.replace("default: 4", "default: 1000000").replace("max: 1000", "max: 1000000"), "screws.",
     [f"less than or equal to {MAX_SCREWS}"]),
    (GOOD.replace("default: 4", "default: 1001"), "screws", ["min <= default <= max"]),
    (GOOD.replace("lid_attached: true", "lid_attached: false"), "goal.lid_attached", ["cannot be built"]),
    (GOOD.replace("screws_inserted: all", "screws_inserted: some"), "goal.screws_inserted", ["'all'"]),
    (GOOD.replace("product: box-assembly", "product: something-else"), "product", ["something-else", "box-assembly"]),
    (GOOD.replace("product: box-assembly", "product: [a]"), "product", ["string"]),
    (GOOD.replace("min: 1", "min: 1.0"), "screws.min", ["integer"]),
    ("", "<root>", ["empty"]),
    ("[1, 2]\n", "<root>", ["mapping"]),
    ("product: [unclosed\n", "<syntax>", []),
    ("--- {}\n--- {}\n", "<syntax>", ["single document"]),
    ("[" * 5000, "<syntax>", ["nested deeper"]),
    ("? [a, b]\n: 1\n", "<root>", ["plain names"]),
    ("x: 1" + "0" * 20000 + "\n", "<syntax>", ["unreadable value"]),
    ("x: !!python/object/apply:os.system [echo hi]\n", "x", ["not allowed"]),
    (GOOD.replace("description: Mount", "description: 2001-12-14 #"), "description", ["timestamp", "quote"]),
    ("a: !!binary aGVsbG8=\n", "a", ["binary value is not allowed"]),
    ("a: \x10\n", "<syntax>", ["not allowed"]),
])
def test_mistaken_and_hostile_files_are_one_error_with_file_line_field(tmp_path, text, field, words):
    err = _error(_file(tmp_path, text))
    assert err.field.startswith(field), (err.field, str(err))
    for word in words:
        assert word in str(err)


def test_an_alias_bomb_is_refused_at_the_first_anchor_before_any_expansion(tmp_path):
    lines = ['a: &a ["x","x","x","x","x","x","x","x","x"]']
    for prev, name in zip("abcdefghij", "bcdefghijk"):
        lines.append(f"{name}: &{name} [" + ",".join([f"*{prev}"] * 9) + "]")
    err = _error(_file(tmp_path, "\n".join(lines) + "\n" + GOOD, "bomb.yaml"))
    assert err.line == 1 and "anchors and aliases" in str(err)


def test_a_bomb_of_any_size_costs_no_memory(tmp_path):
    import tracemalloc
    lines = ["a: &a [" + ",".join(['"x"'] * 50) + "]"]
    lines += [f"b{k}: &b{k} [" + ",".join(["*a"] * 50) + "]" for k in range(200)]
    path = _file(tmp_path, "\n".join(lines) + "\n")
    tracemalloc.start()
    _error(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 5 * 2**20


def test_errors_survive_pickling_for_process_pools(tmp_path):
    import pickle
    err = _error(_file(tmp_path, GOOD.replace("max: 1000", "max: sixty")))
    back = pickle.loads(pickle.dumps(err))
    assert (back.path, back.line, back.field, str(back)) == (err.path, err.line, err.field, str(err))


def test_an_alias_without_anchor_syntax_is_refused_too(tmp_path):
    err = _error(_file(tmp_path, GOOD.replace("size: [0.10, 0.06, 0.012]", "size: *box_size")))
    assert "anchors and aliases" in str(err) and err.line == 8


def test_invalid_utf8_names_the_file_and_line(tmp_path):
    err = _error(_file(tmp_path, GOOD.encode() + b"description: \xff\xfe\n", "bytes.yaml"))
    assert err.field == "<encoding>" and "UTF-8" in str(err) and err.line == GOOD.count("\n") + 1


def test_a_file_over_the_size_limit_is_not_parsed(tmp_path):
    err = _error(_file(tmp_path, GOOD + "#" * MAX_FILE_BYTES))
    assert err.field == "<file>" and "KiB" in str(err)


def test_a_missing_file_is_a_product_file_error(tmp_path):
    err = _error(tmp_path / "nothere.yaml")
    assert "no such file" in str(err)


def test_a_fifo_a_device_or_a_directory_is_refused_before_it_is_opened(tmp_path):
    """A FIFO would block the reader until someone writes into it; /dev/zero never ends."""
    fifo = tmp_path / "product.yaml"
    os.mkfifo(fifo)
    for path, words in ((fifo, "FIFO"), (Path("/dev/zero"), "character device"), (tmp_path, "directory")):
        err = _error(path)
        assert err.field == "<file>" and words in str(err) and str(path) in str(err)


def test_the_error_is_a_value_error_with_its_parts(tmp_path):
    err = _error(_file(tmp_path, GOOD.replace("max: 1000", "max: sixty")))
    assert isinstance(err, ValueError) and err.path.endswith("bad.yaml") and err.problem in str(err)


def test_a_bad_product_file_registers_nothing_and_plans_nothing(tmp_path, kernel):
    path = _file(tmp_path, GOOD.replace("max: 1000", "max: 0"))
    with pytest.raises(ProductFileError):
        kernel.compose("box-assembly", levels=["L0", "L1"], screws=2, product_file=str(path))


def test_a_file_of_another_product_is_refused_by_the_factory(tmp_path, kernel):
    path = _file(tmp_path, GOOD.replace("product: box-assembly", "product: other"))
    with pytest.raises(ProductFileError, match="describes product 'other'"):
        kernel.compose("box-assembly", levels=["L0"], screws=2, product_file=str(path))


def test_screw_count_out_of_range_is_rejected(kernel):
    with pytest.raises(ValueError, match="1..1000"):
        kernel.compose("box-assembly", levels=["L0", "L1"], screws=1001)


def test_the_embedded_file_asks_for_1000_screws_at_l0_l1(kernel):
    from setplan.planning import plan
    domain = kernel.compose("box-assembly", levels=["L0", "L1"], screws=1000)
    result = plan(domain)
    assert result.success and result.plan_length == 8 + 3 * 1000 and result.backtracks == 0


def test_the_file_sizes_are_carried_by_the_part_instances(tmp_path):
    path = _file(tmp_path, GOOD.replace("[0.10, 0.06, 0.05]", "[0.12, 0.07, 0.04]"))
    model = product_model(3, load_product_file(path))
    sizes = {i.id: i["size"] for i in model.instances}
    assert sizes["box"] == (0.12, 0.07, 0.04) and sizes["lid"] == (0.10, 0.06, 0.012)
    assert sizes[screw_id(1, 3)] == (0.008, 0.008, 0.02)
    assert model.params["part_sizes"]["box"] == (0.12, 0.07, 0.04)


@pytest.mark.parametrize("n", [9, 99, 100, 120, MAX_SCREWS])
def test_screw_ids_sort_as_their_numbers(n):
    ids = [screw_id(i, n) for i in range(1, n + 1)]
    assert sorted(ids) == ids and len(set(ids)) == n


def test_100_screws_plan_where_the_file_allows_them(tmp_path, kernel):
    from setplan.planning import plan
    path = _file(tmp_path, GOOD.replace("max: 1000", "max: 120"), "big.yaml")
    domain = kernel.compose("box-assembly", levels=["L0", "L1"], screws=100, product_file=str(path))
    result = plan(domain)
    assert result.success and result.backtracks == 0
    inserted = [n.step.binding["screw"].id for n in result.steps_at("L0") if "screw" in n.step.binding]
    assert inserted == [screw_id(i, 100) for i in range(1, 101)]


def test_cli_reports_a_bad_product_file_with_its_line(tmp_path, capsys):
    from setplan.cli import main
    path = _file(tmp_path, GOOD.replace("max: 1000", "max: sixty"))
    assert main(["plan", "--product-file", str(path), "--screws", "2"]) == 2
    err = capsys.readouterr().err
    assert f"{path}:" in err and "screws.max" in err and "Traceback" not in err


def test_the_embedded_file_is_the_one_the_schema_accepted():
    # the embedded bytes skip the schema at start-up (SHIPPED_SHA256): after an edit of the
    # embedded file, validate it and record its new digest there
    import hashlib

    from setplan_box_assembly.product_file import SHIPPED_SHA256, _parse, _shipped, _validated
    raw = DEFAULT_FILE.read_bytes()
    assert hashlib.sha256(raw).hexdigest() == SHIPPED_SHA256, "update SHIPPED_SHA256 to the embedded file"
    data, lines = _parse(DEFAULT_FILE, raw.decode())
    validated = _validated(data, lines, DEFAULT_FILE)
    assert _shipped(data, DEFAULT_FILE) == validated == load_product_file()
    assert list(validated.part_sizes) == list(load_product_file().part_sizes)


def test_a_copy_of_the_embedded_file_with_one_change_is_validated(tmp_path):
    err = _error(_file(tmp_path, GOOD.replace("default: 4", "default: 4.0")))
    assert err.field == "screws.default"


def test_reading_the_embedded_file_imports_no_pydantic():
    import subprocess
    import sys
    code = ("import sys; from setplan_box_assembly.plugin import load_product_file; "
            "load_product_file(); print('pydantic' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_screws_are_cylinders_and_the_box_and_lid_boxes():
    from setplan.shapes import BoxShape, CylinderShape
    model = product_model(2, load_product_file())
    assert model.bodies["screw"].shape == CylinderShape(0.004, 0.02)
    assert model.bodies["box"].shape == BoxShape((0.10, 0.06, 0.05)) and model.bodies["lid"].extent == (0.10, 0.06, 0.012)


def test_a_mesh_part_is_read_relative_to_the_product_file_with_mass_and_grasps(tmp_path):
    from setplan.shapes import MeshShape
    (tmp_path / "box.obj").write_text("v 0 0 0\nv 0.1 0 0\nv 0 0.06 0\nv 0 0 0.05\nv 0.1 0.06 0.05\nf 1 2 3\nf 1 2 4\nf 2 3 5\n")
    grasp = "[[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0.025], [0, 0, 0, 1]]"
    text = GOOD.replace("    size: [0.10, 0.06, 0.05]", f"    shape: mesh\n    mesh: box.obj\n    mass: 0.2\n    grasps: [{grasp}]")
    spec = load_product_file(_file(tmp_path, text, "mesh.yaml"))
    body = spec.bodies["box"]
    assert isinstance(body.shape, MeshShape) and body.mass == 0.2 and body.grasps[0][2] == (0.0, 0.0, -1.0, 0.025)
    assert spec.part_sizes["box"] == pytest.approx((0.1, 0.06, 0.05))


@pytest.mark.parametrize("part,words", [
    ("    shape: mesh\n    mesh: missing.obj", ["parts.box.mesh", "cannot read the mesh file"]),
    ("    shape: mesh\n    size: [0.1, 0.1, 0.1]", ["parts.box", "names its file"]),
    ("    shape: cylinder\n    size: [0.01, 0.02, 0.03]", ["parts.box", "diameter, diameter, length"]),
])
def test_a_bad_shape_names_the_part(tmp_path, part, words):
    err = _error(_file(tmp_path, GOOD.replace("    size: [0.10, 0.06, 0.05]", part)))
    for word in words:
        assert word in str(err)
