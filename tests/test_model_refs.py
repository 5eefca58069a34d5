"""Model files in plan files: written by package and relative path, resolved where read."""
from __future__ import annotations

from pathlib import Path

import pytest

import setplan
from setplan.model_refs import ModelFileError, package_dirs_for, portable_path, resolve_model_path
from setplan.plan_file import plan_document


@pytest.fixture
def share(tmp_path) -> Path:
    """A package directory holding one robot description, as a supplier's package dir does."""
    urdf = tmp_path / "share" / "robot-data" / "robots" / "arm" / "arm.urdf"
    urdf.parent.mkdir(parents=True)
    urdf.write_text("<robot name='arm'/>")
    return tmp_path / "share"


def test_a_file_under_a_package_dir_is_written_as_a_package_reference(share):
    ref = portable_path(str(share / "robot-data/robots/arm/arm.urdf"), [str(share)])
    assert ref == "package://robot-data/robots/arm/arm.urdf"
    assert resolve_model_path(ref, [str(share)]) == (share / "robot-data/robots/arm/arm.urdf", share)


def test_a_file_inside_a_python_package_is_written_by_that_package_and_found_through_it():
    inside = Path(setplan.__file__).with_name("hookspecs.py")
    ref = portable_path(str(inside))
    assert ref == "package://setplan/hookspecs.py"
    assert resolve_model_path(ref)[0].samefile(inside)


def test_setplan_model_path_tells_where_packages_are(share, monkeypatch):
    with pytest.raises(ModelFileError, match="package 'robot-data' not found here.*SETPLAN_MODEL_PATH"):
        resolve_model_path("package://robot-data/robots/arm/arm.urdf")
    monkeypatch.setenv("SETPLAN_MODEL_PATH", str(share))
    assert resolve_model_path("package://robot-data/robots/arm/arm.urdf")[1] == share


def test_an_absolute_path_written_on_another_machine_is_rerooted_under_a_known_package_dir(share):
    elsewhere = "/home/someone/venv/lib/python3.11/site-packages/share/robot-data/robots/arm/arm.urdf"
    assert resolve_model_path(elsewhere, [str(share)]) == (share / "robot-data/robots/arm/arm.urdf", share)
    with pytest.raises(ModelFileError, match="does not exist here"):
        resolve_model_path("/home/someone/nothing/like/it.urdf", [str(share)])


def test_a_reference_cannot_climb_out_of_its_package(share):
    with pytest.raises(ModelFileError, match="not a package path"):
        resolve_model_path("package://robot-data/../../etc/passwd", [str(share)])


def test_the_plan_file_refers_to_the_scene_arms_models_by_package(share):
    urdf = str(share / "robot-data/robots/arm/arm.urdf")
    scene = {"arms": [{"name": "left", "urdf": urdf, "package_dirs": [str(share)], "joints": [], "tcp": "t"},
                      {"name": "right", "urdf": "/opt/own/arm.urdf", "package_dirs": ["/opt/own"],
                       "joints": [], "tcp": "t"}],
             "objects": [{"name": "part", "shape": "box"}]}
    doc = plan_document({"extras": {"scene": scene}})
    left, right = doc["extras"]["scene"]["arms"]
    assert left["urdf"] == "package://robot-data/robots/arm/arm.urdf" and "package_dirs" not in left
    assert right["urdf"] == "package://arm.urdf" and "package_dirs" not in right
    assert doc["extras"]["scene"]["objects"] == scene["objects"]
    assert scene["arms"][0]["urdf"] == urdf                      # the caller's data is not changed


def test_a_urdf_in_a_python_packages_data_folder_finds_the_meshes_another_package_holds(share, tmp_path,
                                                                                          monkeypatch):
    pkg = tmp_path / "site" / "arm_supplier"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    urdf = pkg / "urdf" / "arm_with_gripper.urdf"
    urdf.write_text('<robot name="a"><link name="l"><visual><geometry>'
                    '<mesh filename="package://robot-data/robots/arm/base.stl"/></geometry></visual></link></robot>')
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    ref = portable_path(str(urdf), [str(share)])
    assert ref == "package://arm_supplier/urdf/arm_with_gripper.urdf"
    found, root = resolve_model_path(ref)
    assert found == urdf and root == tmp_path / "site"
    assert package_dirs_for(found, [str(root)]) == ([], ["robot-data"])
    assert package_dirs_for(found, [str(root), str(share)]) == ([share], [])


def test_a_folder_with_an_init_file_that_is_not_importable_keeps_its_path(tmp_path):
    (tmp_path / "loose").mkdir()
    (tmp_path / "loose" / "__init__.py").write_text("")
    (tmp_path / "loose" / "arm.urdf").write_text("<robot/>")
    assert portable_path(str(tmp_path / "loose" / "arm.urdf")) == str(tmp_path / "loose" / "arm.urdf")
