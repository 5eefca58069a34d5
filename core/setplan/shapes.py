"""What a part is made of, as plain data: its shape (a box, a cylinder or a mesh file), its
mass and the frames it may be grasped at.

Why here: a designer declares a part's body and every engine reads it (collision checking,
simulation, localization, the viewer), so the type must be importable by both without pulling
in a geometry library. These are frozen dataclasses of floats, tuples and a file path; only
a mesh's vertices are read (from an OBJ or STL file, in pure Python) when an engine asks.

Frames: a shape is centred on its part's frame. A box's sides lie along the frame's axes, a
cylinder's axis is the frame's z axis, and a mesh keeps its file's axes with the centre of its
bounding box moved to the origin (`MeshShape.triangles` returns it so), so that every engine
can treat a part's extent as a box about its frame.
"""
from __future__ import annotations

import functools
import struct
from dataclasses import dataclass, field
from pathlib import Path

Vec3 = tuple[float, float, float]
Frame = tuple[tuple[float, ...], ...]       # a 4x4 homogeneous transform, row by row

MAX_MESH_BYTES = 16 * 1024 * 1024           # a part's mesh larger than this is refused


class ShapeError(ValueError):
    """A shape that cannot be used (a missing or unreadable mesh file, a bad size), naming it."""


@dataclass(frozen=True)
class BoxShape:
    """A box: full side lengths along the part frame's x, y and z [m]."""

    size: Vec3

    def __post_init__(self) -> None:
        _positive("box size", self.size, 3)

    @property
    def extent(self) -> Vec3:
        """Full side lengths of the bounding box about the part frame [m]."""
        return tuple(float(v) for v in self.size)


@dataclass(frozen=True)
class CylinderShape:
    """A cylinder along the part frame's z axis: its radius and full length [m]."""

    radius: float
    length: float

    def __post_init__(self) -> None:
        _positive("cylinder radius and length", (self.radius, self.length), 2)

    @property
    def extent(self) -> Vec3:
        d = 2.0 * float(self.radius)
        return (d, d, float(self.length))


@dataclass(frozen=True)
class MeshShape:
    """A triangle mesh from a file the designer ships (Wavefront OBJ or STL), in metres after
    `scale`; the part frame is the centre of its bounding box (see the module docstring)."""

    path: str
    scale: float = 1.0

    def __post_init__(self) -> None:
        _positive("mesh scale", (self.scale,), 1)

    @property
    def extent(self) -> Vec3:
        lo, hi = _bounds(self.path, float(self.scale))
        return tuple(h - lo_ for lo_, h in zip(lo, hi))

    @property
    def centre(self) -> Vec3:
        """Where the part frame's origin lies in the file's frame (scaled): the centre of the
        mesh's bounding box. A library that loads the file itself places it at -centre."""
        lo, hi = _bounds(self.path, float(self.scale))
        return tuple((a + b) / 2 for a, b in zip(lo, hi))

    def triangles(self) -> tuple[tuple[Vec3, ...], tuple[tuple[int, int, int], ...]]:
        """(vertices, faces) scaled and centred on the part frame; faces index the vertices."""
        return _centred(self.path, float(self.scale))


Shape = BoxShape | CylinderShape | MeshShape


@dataclass(frozen=True)
class Solid:
    """A part's body: its shape, its mass [kg] (None: the engine's default) and the frames a
    gripper's tool centre may take to grasp it (4x4, in the part frame; empty: the arm
    supplier's own grasps for the shape's extent)."""

    shape: Shape
    mass: float | None = None
    grasps: tuple[Frame, ...] = field(default=())

    def __post_init__(self) -> None:
        if self.mass is not None:
            _positive("mass", (self.mass,), 1)
        for g in self.grasps:
            if len(g) != 4 or any(len(row) != 4 for row in g):
                raise ShapeError(f"a grasp frame is a 4x4 transform, got {g!r}")

    @property
    def extent(self) -> Vec3:
        return self.shape.extent


def box(size) -> Solid:
    """The body of a plain box part of `size` (x, y, z) [m]."""
    return Solid(BoxShape(tuple(float(v) for v in size)))


def _positive(what: str, values, n: int) -> None:
    vals = tuple(values)
    if len(vals) != n or not all(isinstance(v, (int, float)) and v > 0 and v == v and v != float("inf")
                                 for v in vals):
        raise ShapeError(f"{what} must be {n} positive finite number{'s' * (n > 1)}, got {values!r}")


# ---------------------------------------------------------------------- mesh files
@functools.lru_cache(maxsize=64)
def _read(path: str) -> tuple[tuple[Vec3, ...], tuple[tuple[int, int, int], ...]]:
    """Vertices and triangles of an OBJ or STL file (ShapeError naming the file if unreadable)."""
    p = Path(path)
    try:
        if p.stat().st_size > MAX_MESH_BYTES:
            raise ShapeError(f"{path}: mesh file larger than {MAX_MESH_BYTES // (1024 * 1024)} MB")
        raw = p.read_bytes()
    except OSError as exc:
        raise ShapeError(f"{path}: cannot read the mesh file ({exc.strerror or exc})") from None
    suffix = p.suffix.lower()
    try:
        if suffix == ".obj":
            v, f = _obj(raw.decode("utf-8", errors="replace"))
        elif suffix == ".stl":
            v, f = _stl(raw)
        else:
            raise ShapeError(f"{path}: mesh files are .obj or .stl, got {suffix or 'no suffix'!r}")
    except (ValueError, IndexError, struct.error) as exc:
        if isinstance(exc, ShapeError):
            raise
        raise ShapeError(f"{path}: not a readable {suffix[1:].upper()} mesh ({exc})") from None
    if len(v) < 4 or not f:
        raise ShapeError(f"{path}: a mesh needs at least 4 vertices and a triangle, got {len(v)} and {len(f)}")
    if any(not 0 <= i < len(v) for tri in f for i in tri):
        raise ShapeError(f"{path}: a face refers to a vertex the file does not have")
    return tuple(v), tuple(f)


def _obj(text: str) -> tuple[list[Vec3], list[tuple[int, int, int]]]:
    verts: list[Vec3] = []
    faces: list[tuple[int, int, int]] = []
    for line in text.splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            verts.append((float(parts[1]), float(parts[2]), float(parts[3])))
        elif parts[0] == "f":
            idx = [int(tok.split("/")[0]) for tok in parts[1:]]
            idx = [i - 1 if i > 0 else len(verts) + i for i in idx]       # 1-based, negative: relative
            faces += [(idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1)]   # fan of a polygon
    return verts, faces


def _stl(raw: bytes) -> tuple[list[Vec3], list[tuple[int, int, int]]]:
    tris: list[tuple[Vec3, Vec3, Vec3]] = []
    n = struct.unpack_from("<I", raw, 80)[0] if len(raw) >= 84 else -1
    if n >= 0 and len(raw) == 84 + 50 * n:                      # binary
        for k in range(n):
            vals = struct.unpack_from("<12f", raw, 84 + 50 * k)
            tris.append((vals[3:6], vals[6:9], vals[9:12]))
    else:                                                       # ASCII: 'vertex x y z' lines
        pts = [tuple(float(t) for t in line.split()[1:4]) for line in raw.decode("ascii", errors="replace").splitlines()
               if line.strip().startswith("vertex")]
        tris = [tuple(pts[i:i + 3]) for i in range(0, len(pts) - len(pts) % 3, 3)]
    index: dict[Vec3, int] = {}
    faces = []
    for tri in tris:
        faces.append(tuple(index.setdefault(tuple(float(c) for c in p), len(index)) for p in tri))
    return list(index), faces


def _bounds(path: str, scale: float) -> tuple[Vec3, Vec3]:
    v, _ = _read(path)
    lo = tuple(scale * min(p[k] for p in v) for k in range(3))
    hi = tuple(scale * max(p[k] for p in v) for k in range(3))
    return lo, hi


@functools.lru_cache(maxsize=64)
def _centred(path: str, scale: float):
    v, f = _read(path)
    lo, hi = _bounds(path, scale)
    c = tuple((a + b) / 2 for a, b in zip(lo, hi))
    return tuple(tuple(scale * p[k] - c[k] for k in range(3)) for p in v), f
