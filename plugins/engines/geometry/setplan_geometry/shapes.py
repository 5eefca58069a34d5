"""A part's shape (setplan.shapes: box, cylinder or mesh) as the collision libraries take it.

The planner's python-fcl world pads every body by `pad` (a box and a cylinder exactly, a
mesh's vertices pushed out from its centre, as the arms' hulls are); the independent
re-checker's coal shapes are unpadded. `shape_json` is what a plan file's scene records of a
shape, enough for a viewer to draw it without the designer's files. `declared_grasps` are the
grasp frames a designer declares for a part (a mesh's, where no arm supplier can compute one).
"""
from __future__ import annotations

from dataclasses import dataclass

import coal
import fcl
import numpy as np

from setplan.shapes import BoxShape, CylinderShape, MeshShape, Shape, Solid


def mesh_arrays(shape: MeshShape) -> tuple[np.ndarray, np.ndarray]:
    """(vertices N x 3 float, triangles M x 3 int) of a mesh, centred on its part frame."""
    v, f = shape.triangles()
    return np.asarray(v, float).reshape(-1, 3), np.asarray(f, np.int64).reshape(-1, 3)


def fcl_geometry(shape: Shape, pad: float = 0.0) -> fcl.CollisionGeometry:
    """The python-fcl geometry of `shape`, grown by `pad` on every side."""
    if isinstance(shape, BoxShape):
        return fcl.Box(*(np.asarray(shape.size, float) + 2 * pad))
    if isinstance(shape, CylinderShape):
        return fcl.Cylinder(float(shape.radius) + pad, float(shape.length) + 2 * pad)
    if isinstance(shape, MeshShape):
        v, f = mesh_arrays(shape)
        if pad:
            n = np.linalg.norm(v, axis=1, keepdims=True)
            v = v + pad * v / np.maximum(n, 1e-9)
        m = fcl.BVHModel()
        m.beginModel(len(v), len(f))
        m.addSubModel(v, f)
        m.endModel()
        return m
    raise TypeError(f"unknown shape {type(shape).__name__}")


def coal_geometry(shape: Shape) -> coal.CollisionGeometry:
    """The coal geometry of `shape` (the re-checker's: no padding)."""
    if isinstance(shape, BoxShape):
        return coal.Box(*shape.size)
    if isinstance(shape, CylinderShape):
        return coal.Cylinder(float(shape.radius), float(shape.length))
    if isinstance(shape, MeshShape):
        v, f = mesh_arrays(shape)
        m = coal.BVHModelOBBRSS()
        m.beginModel(len(f), len(v))
        m.addVertices(v)
        m.addTriangles(f)
        m.endModel()
        return m
    raise TypeError(f"unknown shape {type(shape).__name__}")


def shape_json(shape: Shape) -> dict:
    """A shape as a scene records it: its kind, its extent ("size"), and what drawing it needs
    (a cylinder's radius and length; a mesh's vertices and triangles, embedded)."""
    out: dict = {"shape": "box", "size": [float(v) for v in shape.extent]}
    if isinstance(shape, CylinderShape):
        out.update(shape="cylinder", radius=float(shape.radius), length=float(shape.length))
    elif isinstance(shape, MeshShape):
        v, f = mesh_arrays(shape)
        out.update(shape="mesh", mesh={"vertices": np.round(v, 6).ravel().tolist(), "faces": f.ravel().tolist()})
    return out


@dataclass(frozen=True)
class DeclaredGrasp:
    """A grasp frame its part's designer declares (setplan.shapes.Solid.grasps), as the
    engine's pick takes a grasp: the tcp in the part frame, the finger opening (half the
    part's extent across the fingers, the tcp's y axis), a label."""

    T_obj_tcp: np.ndarray
    finger: float
    label: str


def declared_grasps(solid: Solid, mode: str | None = None) -> list[DeclaredGrasp]:
    """The part's declared grasps; `mode` "top" keeps those from above (the tool axis, tcp z,
    pointing down in the part frame), "bottom" those from below, None all of them."""
    extent = np.asarray(solid.extent, float)
    out = []
    for k, frame in enumerate(solid.grasps):
        T = np.asarray(frame, float)
        down = T[2, 2] < 0
        if mode is not None and (mode == "top") != down:
            continue
        finger = float(np.abs(T[:3, 1]) @ extent) / 2
        out.append(DeclaredGrasp(T, finger, f"declared {k}"))
    return out
