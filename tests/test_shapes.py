"""setplan.shapes: a part's body as plain data; a mesh file's vertices are read (OBJ, STL) and
centred on the part frame; bad input is a ShapeError naming the file or the field."""
import struct

import pytest

from setplan.shapes import BoxShape, CylinderShape, MeshShape, ShapeError, Solid, box

WEDGE_OBJ = "v 0 0 0\nv 0.1 0 0\nv 0 0.04 0\nv 0.1 0.04 0\nv 0 0 0.02\nv 0 0.04 0.02\n" \
            "f 1 2 4 3\nf 1 5 6 3\nf 1 2 5\nf 3 4 6\nf 2 4 6 5\n"


def test_box_and_cylinder_extents():
    assert BoxShape((0.1, 0.06, 0.05)).extent == (0.1, 0.06, 0.05)
    assert CylinderShape(0.004, 0.02).extent == (0.008, 0.008, 0.02)
    assert box((0.1, 0.2, 0.3)).extent == (0.1, 0.2, 0.3)


def test_an_obj_mesh_is_centred_on_its_bounding_box(tmp_path):
    path = tmp_path / "wedge.obj"
    path.write_text(WEDGE_OBJ)
    m = MeshShape(str(path), scale=2.0)
    assert m.extent == pytest.approx((0.2, 0.08, 0.04))
    v, f = m.triangles()
    assert len(v) == 6 and len(f) == 8                      # two quads fanned into two triangles each
    assert min(p[2] for p in v) == pytest.approx(-0.02) and max(p[0] for p in v) == pytest.approx(0.1)


def test_binary_and_ascii_stl_give_the_same_mesh(tmp_path):
    tris = [((0, 0, 0), (0.1, 0, 0), (0, 0.1, 0)), ((0, 0, 0), (0, 0.1, 0), (0, 0, 0.1)),
            ((0, 0, 0), (0.1, 0, 0), (0, 0, 0.1)), ((0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.1))]
    raw = b"\0" * 80 + struct.pack("<I", len(tris)) + b"".join(
        struct.pack("<12fH", 0, 0, 0, *[c for p in t for c in p], 0) for t in tris)
    (tmp_path / "b.stl").write_bytes(raw)
    text = "solid t\n" + "".join("facet normal 0 0 0\nouter loop\n" + "".join(f"vertex {x} {y} {z}\n" for x, y, z in t)
                                 + "endloop\nendfacet\n" for t in tris) + "endsolid t\n"
    (tmp_path / "a.stl").write_text(text)
    b, a = MeshShape(str(tmp_path / "b.stl")), MeshShape(str(tmp_path / "a.stl"))
    assert b.extent == pytest.approx((0.1, 0.1, 0.1)) and a.extent == pytest.approx(b.extent)
    assert len(b.triangles()[0]) == len(a.triangles()[0]) == 4


@pytest.mark.parametrize("make,words", [
    (lambda p: MeshShape(str(p / "none.obj")).extent, ["none.obj", "cannot read"]),
    (lambda p: (p / "x.ply").write_text("ply") and MeshShape(str(p / "x.ply")).extent, [".obj or .stl"]),
    (lambda p: (p / "few.obj").write_text("v 0 0 0\nf 1 1 1\n") and MeshShape(str(p / "few.obj")).extent,
     ["at least 4 vertices"]),
    (lambda p: (p / "bad.obj").write_text(WEDGE_OBJ + "f 1 2 99\n") and MeshShape(str(p / "bad.obj")).extent,
     ["vertex the file does not have"]),
    (lambda p: BoxShape((0.1, -1.0, 0.1)), ["box size"]),
    (lambda p: CylinderShape(0.01, float("nan")), ["cylinder"]),
    (lambda p: Solid(BoxShape((0.1, 0.1, 0.1)), mass=0.0), ["mass"]),
    (lambda p: Solid(BoxShape((0.1, 0.1, 0.1)), grasps=(((1, 0, 0),),)), ["4x4"]),
])
def test_bad_shapes_are_a_shape_error_naming_what(tmp_path, make, words):
    with pytest.raises(ShapeError) as err:
        make(tmp_path)
    for word in words:
        assert word in str(err.value)
