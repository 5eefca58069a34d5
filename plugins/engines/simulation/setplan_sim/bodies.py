"""A part's shape (setplan.shapes: box, cylinder or mesh) as SAPIEN bodies take it.

SAPIEN's cylinders lie along their x axis and ours along z, so they are turned; a mesh file is
loaded by SAPIEN itself and placed at minus its centre (the part frame is its bounding box's
centre); a dynamic mesh body collides as the file's convex hull (PhysX simulates no concave
dynamic body), a static one as the mesh itself. Masses are the declared ones whatever the
shape's volume: a body is built at a reference density and its mass and inertia scaled.
"""
from __future__ import annotations

import numpy as np
import sapien

from setplan.shapes import BoxShape, CylinderShape, MeshShape, Shape

X_TO_Z = sapien.Pose([0.0, 0.0, 0.0], [np.sqrt(0.5), 0.0, -np.sqrt(0.5), 0.0])    # turns +x onto +z
REFERENCE_DENSITY = 1000.0


def _mesh_pose(shape: MeshShape) -> sapien.Pose:
    return sapien.Pose(-np.asarray(shape.centre, float))


def add_body(builder, shape: Shape, material, render_material, dynamic: bool,
             density: float = REFERENCE_DENSITY) -> None:
    """The collision and visual shapes of one body on an ActorBuilder (`density`: of a box;
    other shapes are built at REFERENCE_DENSITY and given their mass with `set_mass`)."""
    if isinstance(shape, BoxShape):
        half = list(np.asarray(shape.size, float) / 2)
        builder.add_box_collision(half_size=half, material=material, density=density)
        builder.add_box_visual(half_size=half, material=render_material)
    elif isinstance(shape, CylinderShape):
        r, h = float(shape.radius), float(shape.length) / 2
        builder.add_cylinder_collision(X_TO_Z, radius=r, half_length=h, material=material, density=REFERENCE_DENSITY)
        builder.add_cylinder_visual(X_TO_Z, radius=r, half_length=h, material=render_material)
    elif isinstance(shape, MeshShape):
        pose, scale = _mesh_pose(shape), (float(shape.scale),) * 3
        add = builder.add_convex_collision_from_file if dynamic else builder.add_nonconvex_collision_from_file
        add(shape.path, pose, scale, material=material, density=REFERENCE_DENSITY)
        builder.add_visual_from_file(shape.path, pose, scale, material=render_material)
    else:
        raise TypeError(f"unknown shape {type(shape).__name__}")


def set_mass(entity, mass: float) -> None:
    """Give a built dynamic body `mass` [kg], its inertia scaled with it."""
    body = entity.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
    m0 = float(body.mass)
    body.set_mass(float(mass))
    body.set_inertia(np.asarray(body.inertia, float) * (float(mass) / m0))


def render_shape(shape: Shape, material):
    """A visual-only render shape of `shape` (parts that do not collide)."""
    if isinstance(shape, BoxShape):
        return sapien.render.RenderShapeBox(np.asarray(shape.size, float) / 2, material)
    if isinstance(shape, CylinderShape):
        s = sapien.render.RenderShapeCylinder(float(shape.radius), float(shape.length) / 2, material)
        s.local_pose = X_TO_Z
        return s
    if isinstance(shape, MeshShape):
        s = sapien.render.RenderShapeTriangleMesh(shape.path, np.full(3, float(shape.scale), np.float32), material)
        s.local_pose = _mesh_pose(shape)
        return s
    raise TypeError(f"unknown shape {type(shape).__name__}")
