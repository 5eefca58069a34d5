"""`setplan new-plugin --role supplier --arm URDF`: an arm supplier package from a URDF.

What a URDF says is read here (plain XML: joints with their limits, the link tree); what it
cannot say is guessed and marked for the author to check: which joints are the arm's (the
revolute chain from the root) and which the gripper's (prismatic joints after it), the tool
frame (a link named like "tcp", else the gripper's parent), a home posture (mid-range), the
acceleration limits (a placeholder), and which self-collision pairs to ignore (every link
with its parent, written as an SRDF when none is given). The package declares the arm once
(`model.py`, the geometry engine's `ArmSpec`) and registers it as the service
`arm-model/NAME`, so that the engines build kinematics, IK, collision, motion planning and the
simulated articulation from it. Nothing here knows an arm model.
"""
from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from string import Template

ARM_SERVICE = "arm-model/{model}"      # the geometry engine's service name (setplan_geometry.arms)
MOVING = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class ArmGuess:
    """What the scaffold reads from a URDF and guesses for the declaration."""

    base: str
    tcp: str
    hand: str
    arm_joints: tuple[str, ...]
    finger_joints: tuple[str, ...]
    finger_links: tuple[str, ...]
    finger_open: float
    home: tuple[float, ...]
    adjacent: tuple[tuple[str, str], ...]


def guess(urdf: Path) -> ArmGuess:
    """The declaration's values for the URDF at `urdf` (ValueError naming the file when it has
    no revolute chain or no gripper joints)."""
    try:
        root = ET.parse(urdf).getroot()
    except (OSError, ET.ParseError) as exc:
        raise ValueError(f"{urdf}: not a readable URDF ({exc})") from None
    joints = {j.get("name"): j for j in root.findall("joint")}
    child_of = {j.find("parent").get("link"): [] for j in joints.values()}
    parent = {}
    for j in joints.values():
        child_of.setdefault(j.find("parent").get("link"), []).append(j)
        parent[j.find("child").get("link")] = j.find("parent").get("link")
    links = [e.get("name") for e in root.findall("link")]
    roots = [n for n in links if n not in parent]
    if len(roots) != 1:
        raise ValueError(f"{urdf}: a URDF with one root link is needed, it has {roots}")
    def below(link: str, want) -> list:
        """The joints `want` accepts nearest below `link`, through fixed joints (breadth first)."""
        frontier = [link]
        while frontier:
            found = [j for n in frontier for j in child_of.get(n, ()) if want(j)]
            if found:
                return found
            frontier = [j.find("child").get("link") for n in frontier for j in child_of.get(n, ())
                        if j.get("type") == "fixed"]
        return []

    arm, link = [], roots[0]
    while True:                                        # the chain of revolute joints from the root
        nxt = below(link, lambda j: j.get("type") in ("revolute", "continuous"))
        if not nxt:
            break
        arm.append(nxt[0])
        link = nxt[0].find("child").get("link")
    fingers = below(link, lambda j: j.get("type") == "prismatic")
    if not arm:
        raise ValueError(f"{urdf}: no chain of revolute joints from the root link {roots[0]!r}")
    if not fingers:
        raise ValueError(f"{urdf}: no gripper (two prismatic finger joints after the arm's joints); add one "
                         f"to the URDF: a hand link with two prismatic fingers (see docs/roles/supplier.md)")
    hand = fingers[0].find("parent").get("link")
    tcp = next((n for n in links if "tcp" in n.lower()), hand)
    base = roots[0]                                   # the mount pose places the URDF's root

    def mid(j) -> float:
        lim = j.find("limit")
        lo, hi = (float(lim.get("lower", 0.0)), float(lim.get("upper", 0.0))) if lim is not None else (0.0, 0.0)
        return round((lo + hi) / 2, 4)

    lim = fingers[0].find("limit")
    return ArmGuess(base, tcp, hand, tuple(j.get("name") for j in arm), tuple(j.get("name") for j in fingers),
                    tuple(j.find("child").get("link") for j in fingers),
                    float(lim.get("upper")) if lim is not None else 0.04, tuple(mid(j) for j in arm),
                    tuple((parent[c], c) for c in links if c in parent))


def _literal(values: tuple) -> str:
    """A tuple as Python source, one item a line where it would be long."""
    text = repr(tuple(values))
    return text if len(text) <= 80 else "(\n    " + ",\n    ".join(map(repr, values)) + ",\n)"


def srdf_text(name: str, pairs) -> str:
    """An SRDF that exempts each link and its parent from self-collision checks."""
    lines = [f'  <disable_collisions link1="{a}" link2="{b}" reason="Adjacent"/>' for a, b in pairs]
    return f'<?xml version="1.0"?>\n<robot name="{name}">\n' + "\n".join(lines) + "\n</robot>\n"


MODEL = '''\
"""The arm $name as the engines see it: one declaration from its URDF (written by
`setplan new-plugin --role supplier --arm $urdf_name`; CHECK every value marked so)."""
from __future__ import annotations

from functools import cache
from pathlib import Path

from setplan_geometry.arms import ArmSpec, Gripper

HERE = Path(__file__).parent / "urdf"
MODEL = "$name"
ARM_JOINTS = $arm_joints
# CHECK: the home posture (mid-range guessed): the arm rests there, IK starts there
HOME = $home
# CHECK: acceleration limits [rad/s^2] from the datasheet (a URDF carries none)
ACCELERATIONS = {j: 5.0 for j in ARM_JOINTS}
GRIPPER = Gripper(
    $finger_joints, open=$finger_open, closed=0.0, hand_frame="$hand",
    links=$grip_links,
    finger_links=$finger_links)
# the folder package:// URIs in the URDF resolve against
PACKAGE_DIR = $package_dir


class Grasps:
    """CHECK: the gripper's grasps of the parts a cell hands it (here: none; see setplan_panda.grasps)."""

    @staticmethod
    def grasps_for(kind, size, mode, obj=None, dxs=None) -> list:
        return []

    @staticmethod
    def ungraspable(kind, size):
        return None


@cache
def arm_model() -> ArmSpec:
    """The declaration, made once (a spec is compared by identity)."""
    return ArmSpec(MODEL, str(HERE / "$urdf_name"), PACKAGE_DIR, str(HERE / "$srdf_name"),
                   "$base", "$tcp", ARM_JOINTS, GRIPPER, HOME, ACCELERATIONS, grasps=Grasps())
'''

PLUGIN = '''\
"""Supplier plugin $name: an arm declared from its URDF (model.py), registered for the engines."""
from __future__ import annotations

import setplan
from setplan import Instance

MODEL = "$name"


def arm_instance(name: str) -> Instance:
    """The arm at L1: a manipulator of model $name, holding nothing."""
    return Instance("Manipulator", name, {"model": MODEL, "holds": (), "grasp": None, "tool": ()})


def arm_model():
    from .model import arm_model as spec
    return spec()


@setplan.hookimpl
def setplan_supplier_register(register):
    register.base("Manipulator", "robot arms with their grippers")
    register.component(MODEL, arm_instance, description="arm $name (from $urdf_name)")
    register.service("$service", arm_model)
'''

TEST = '''\
"""The installed plugin registers its arm, and the engine builds FK and IK from the declaration."""
import numpy as np

from setplan import Kernel


def test_registered_and_reaches_its_home_pose():
    kernel = Kernel.discover(allow=["$name"])
    assert kernel.errors == []
    spec = kernel.registered("service")["$service"].value()
    kin = spec.kinematics("a", np.eye(4))
    q = spec.ik(kin).solve(kin.fk(spec.home))
    assert q is not None and np.allclose(kin.fk(q), kin.fk(spec.home), atol=1e-3)
'''

PYPROJECT = '''\
[build-system]
requires = ["setuptools>=64"]
build-backend = "setuptools.build_meta"

[project]
name = "$name"
version = "0.1.0"
description = "A setplan arm supplier: $name, declared from its URDF."
requires-python = ">=3.11"
dependencies = ["setplan", "setplan-geometry", "numpy"]

[project.optional-dependencies]
test = ["pytest"]

[project.entry-points.setplan]
$name = "$module.plugin"

[tool.setuptools.package-data]
"*" = ["urdf/*"]
'''


def write_arm_plugin(names, urdf: Path | str, out: Path | str = ".", srdf: Path | str | None = None,
                     package_dir: str | None = None) -> Path:
    """Write the arm supplier package `names` (scaffold.Names) for the URDF `urdf` into
    `out/NAME`: the URDF (and SRDF, written from the link tree when none is given) copied
    into the package, the declaration, the plugin and its test. `package_dir`: the folder
    package:// mesh URIs resolve against (default: the URDF's own folder)."""
    urdf = Path(urdf)
    g = guess(urdf)
    root = Path(out) / names.name
    if root.exists():
        raise FileExistsError(f"{root} already exists; choose another name or --out")
    (root / names.module / "urdf").mkdir(parents=True)
    (root / "tests").mkdir()
    urdf_name, srdf_name = f"{names.module}.urdf", f"{names.module}.srdf"
    shutil.copyfile(urdf, root / names.module / "urdf" / urdf_name)
    if srdf is not None:
        shutil.copyfile(srdf, root / names.module / "urdf" / srdf_name)
    else:
        (root / names.module / "urdf" / srdf_name).write_text(srdf_text(names.name, g.adjacent))
    values = {"name": names.name, "module": names.module, "urdf_name": urdf_name, "srdf_name": srdf_name,
              "arm_joints": _literal(g.arm_joints), "home": _literal(g.home), "finger_joints": repr(g.finger_joints),
              "finger_links": repr(g.finger_links), "grip_links": repr((g.hand, *g.finger_links)), "finger_open": repr(g.finger_open), "hand": g.hand,
              "base": g.base, "tcp": g.tcp, "service": ARM_SERVICE.format(model=names.name),
              "package_dir": repr(str(Path(package_dir or urdf.parent).resolve()))}
    files = {"pyproject.toml": PYPROJECT, f"{names.module}/__init__.py": '"""Arm supplier $name."""\n',
             f"{names.module}/model.py": MODEL, f"{names.module}/plugin.py": PLUGIN,
             f"tests/test_{names.module}.py": TEST}
    for relative, template in files.items():
        (root / relative).write_text(Template(template).substitute(values))
    return root
