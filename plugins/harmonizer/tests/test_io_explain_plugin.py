"""Offline description (JSON), explain text, and registration through the optimizer hook."""
from __future__ import annotations

import json

from setplan_harmonizer import harmonize, io
from setplan_harmonizer.explain import explain_domain
from setplan_harmonizer.harmonize import translator_of
from setplan_harmonizer.io import explain_file

from setplan import Kernel

from .domains import courier, fleet


def test_save_and_load_round_trip(tmp_path):
    h = harmonize(courier.domain(2))
    path = io.save(h, tmp_path / "opt.json")
    json.loads(path.read_text(encoding="utf-8"))             # plain JSON
    desc = io.load(path)
    assert desc.changed and desc.initial == h.initial
    assert desc.original_initial == courier.domain(2).initial
    assert translator_of(h).back_state(desc.initial) == desc.original_initial
    assert "Vehicle.cargo" in desc.explain()


def test_explain_names_everything(tmp_path):
    h = harmonize(courier.domain(1))
    text = explain_domain(h)
    for needle in ("reformulated: Vehicle.cargo", "before [Vehicle]", "after  [Parcel]",
                   "at -> holder.at", "∅ extension: base Parcel", "wrapped operator: load"):
        assert needle in text, needle
    assert explain_file(io.save(h, tmp_path / "x.json")) == text
    assert "nothing changed" in explain_domain(harmonize(fleet.domain()))


def test_what_is_not_a_description_is_one_error_naming_the_file(tmp_path):
    """A device, a FIFO, a plan file or broken JSON: setplan explain --domain answers at once."""
    import os

    import pytest

    from setplan.files import ReadError
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)
    (tmp_path / "plan.json").write_text('{"success": true}')
    (tmp_path / "cut.json").write_text('{"format": ')
    for path, words in (("/dev/zero", "character device"), (fifo, "FIFO"), (tmp_path / "plan.json", "format None"),
                        (tmp_path / "cut.json", "is not JSON")):
        with pytest.raises(ReadError, match=words) as err:
            explain_file(path)
        assert str(path) in str(err.value)
        with pytest.raises(ReadError):
            io.load(path)


def test_registered_as_optimizer():
    from setplan_harmonizer import plugin
    kernel = Kernel.discover(allow=[], extra=[("harmonizer-test", plugin)])
    item = kernel.registered("optimizer")["harmonize"]
    assert item.value is harmonize and item.extra.get("order") == 0


def test_entry_point_declared():
    from importlib import metadata
    eps = [e for e in metadata.entry_points(group="setplan") if e.name == "harmonizer"]
    assert eps and eps[0].value == "setplan_harmonizer.plugin"


def test_code_names_no_domain():
    from pathlib import Path

    import setplan_harmonizer
    words = ("parcel", "vehicle", "box", "robot", "gripper", "screw", "crane", "beam", "cargo")
    for f in Path(setplan_harmonizer.__file__).parent.glob("*.py"):
        text = f.read_text(encoding="utf-8").lower()
        assert not [w for w in words if w in text], f.name
