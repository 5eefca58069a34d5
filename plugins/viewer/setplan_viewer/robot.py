"""An arm's URDF as the page needs it: a kinematic tree for forward kinematics in the browser
and decimated visual meshes, plus the same FK in Python (pinocchio) for the timeline.

Why FK in the browser: a 60-screw plan has thousands of frames; shipping 7 joint values per
frame instead of 10+ link poses keeps the page small. The Python model is the reference the
browser's FK is tested against.
"""
from __future__ import annotations

import base64
import hashlib
import json
import os
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pinocchio as pin

from setplan.files import check_readable

MAX_TRIANGLES = 2500        # per visual mesh: enough to recognise the arm, small to ship
MAX_URDF_BYTES = 16 * 2**20  # the Panda's URDF is 12 KB


@dataclass(frozen=True)
class ArmSpec:
    """One arm of the scene description (see docs/viewer.md)."""

    name: str
    urdf: str
    package_dirs: tuple[str, ...]
    base: tuple[float, ...]                 # 16 floats, row-major world <- base
    joints: tuple[str, ...]                 # the order of a trajectory's q columns
    tcp: str
    fixed: tuple[tuple[str, float], ...] = ()

    @staticmethod
    def from_json(d: dict) -> ArmSpec:
        base = np.asarray(d.get("base", np.eye(4)), float).reshape(4, 4)
        return ArmSpec(d["name"], d["urdf"], tuple(d.get("package_dirs", ())), tuple(base.ravel()),
                       tuple(d["joints"]), d["tcp"], tuple(sorted((d.get("fixed") or {}).items())))


@lru_cache(maxsize=8)
def _models(urdf: str, package_dirs: tuple[str, ...]):
    if not os.path.exists(urdf):
        raise FileNotFoundError(f"setplan view: the scene's URDF {urdf!r} does not exist")
    check_readable(urdf, "URDF", MAX_URDF_BYTES)   # a FIFO or device named by a plan file: refused
    model = pin.buildModelFromUrdf(urdf)
    geom = pin.buildGeomFromUrdf(model, urdf, pin.GeometryType.VISUAL, package_dirs=list(package_dirs))
    return model, geom


class ArmFK:
    """Pinocchio FK of one arm mounted at its base: tcp pose for a row of joint values."""

    def __init__(self, spec: ArmSpec) -> None:
        self.spec = spec
        self.model, _ = _models(spec.urdf, spec.package_dirs)
        self.data = self.model.createData()
        self.base = np.asarray(spec.base, float).reshape(4, 4)
        self.idx = [self._idx_q(n) for n in spec.joints]
        self.q0 = pin.neutral(self.model)
        for name, value in spec.fixed:
            if self.model.existJointName(name):
                self.q0[self._idx_q(name)] = value
        self.tcp_id = self.model.getFrameId(spec.tcp)
        if self.tcp_id >= self.model.nframes:
            raise KeyError(f"setplan view: arm {spec.name!r} has no frame {spec.tcp!r} in {spec.urdf}")

    def _idx_q(self, name: str) -> int:
        if not self.model.existJointName(name):
            raise KeyError(f"setplan view: arm {self.spec.name!r}: joint {name!r} not in {self.spec.urdf}")
        return self.model.joints[self.model.getJointId(name)].idx_q

    def tcp(self, row) -> np.ndarray:
        q = self.q0.copy()
        q[self.idx] = np.asarray(row, float)
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.base @ self.data.oMf[self.tcp_id].homogeneous


def _joint_json(model, j: int) -> dict:
    jm = model.joints[j]
    short = jm.shortname()
    kind, axis = "F", [0.0, 0.0, 1.0]
    for letter, k in (("X", 0), ("Y", 1), ("Z", 2)):
        if short.endswith(("R" + letter, "P" + letter)):
            kind, axis = short[-2], [1.0 if i == k else 0.0 for i in range(3)]
    if "RevoluteUnaligned" in short or "PrismaticUnaligned" in short:
        kind = "R" if "Revolute" in short else "P"
        axis = [float(v) for v in jm.extract().axis]
    if jm.nq != 1 and kind == "F":
        raise ValueError(f"setplan view: joint {model.names[j]!r} ({short}) is not supported")
    return {"name": model.names[j], "parent": int(model.parents[j]), "type": kind, "axis": axis,
            "origin": _flat(model.jointPlacements[j].homogeneous), "iq": int(jm.idx_q)}


def _flat(T) -> list[float]:
    return [round(float(v), 6) for v in np.asarray(T).ravel()]


def _mesh_arrays(geometry, scale) -> tuple[np.ndarray, np.ndarray]:
    verts = np.asarray(geometry.vertices(), float) * np.asarray(scale, float)
    tris = np.array([[t[0], t[1], t[2]] for t in (geometry.tri_indices(i) for i in range(geometry.num_tris))],
                    dtype=np.int64).reshape(-1, 3)
    if len(tris) > MAX_TRIANGLES:
        import open3d as o3d
        mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(verts), o3d.utility.Vector3iVector(tris))
        mesh = mesh.remove_duplicated_vertices().simplify_quadric_decimation(MAX_TRIANGLES)
        mesh = mesh.remove_unreferenced_vertices()
        verts, tris = np.asarray(mesh.vertices), np.asarray(mesh.triangles)
    return verts.astype(np.float32), tris.astype(np.uint16 if len(verts) < 65536 else np.uint32)


def _b64(a: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(a).tobytes()).decode("ascii")


@lru_cache(maxsize=8)
def robot_asset(urdf: str, package_dirs: tuple[str, ...]) -> dict:
    """The browser's model of a URDF: joints (parent, origin, type, axis, q index) and
    visuals (joint, placement, decimated mesh as base64 float32/uint16 arrays)."""
    model, geom = _models(urdf, package_dirs)
    joints = [_joint_json(model, j) for j in range(model.njoints)]
    joints[0].update(type="F", parent=-1)
    visuals, meshes = [], {}
    for go in geom.geometryObjects:
        g = go.geometry
        if not hasattr(g, "num_tris"):
            continue                              # primitives in visuals: none in the arms used so far
        key = f"{go.meshPath}|{tuple(np.round(go.meshScale, 6))}"
        if key not in meshes:
            v, t = _mesh_arrays(g, go.meshScale)
            meshes[key] = {"id": len(meshes), "v": _b64(v), "i": _b64(t), "i32": t.dtype == np.uint32,
                           "tris": len(t)}
        visuals.append({"name": go.name, "joint": int(go.parentJoint), "mesh": meshes[key]["id"],
                        "origin": _flat(go.placement.homogeneous),
                        "color": [round(float(c), 3) for c in go.meshColor[:3]]})
    frames = {model.frames[f].name: {"joint": int(model.frames[f].parentJoint),
                                     "origin": _flat(model.frames[f].placement.homogeneous)}
              for f in range(model.nframes)}
    return {"nq": int(model.nq), "joints": joints, "visuals": visuals, "frames": frames,
            "meshes": sorted(meshes.values(), key=lambda m: m["id"])}


def asset_script(urdf: str, package_dirs: tuple[str, ...]) -> tuple[str, str]:
    """(asset id, JavaScript text) of a URDF's model: a classic script (file:// pages may not
    fetch), named by a content hash so that pages of many plans share one file."""
    asset = robot_asset(urdf, package_dirs)
    text = json.dumps(asset, separators=(",", ":"))
    key = "robot-" + hashlib.sha256(text.encode()).hexdigest()[:12]
    return key, f"(window.SETPLAN_ASSETS=window.SETPLAN_ASSETS||{{}})[{json.dumps(key)}]={text};\n"
