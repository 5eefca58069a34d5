"""Faults as data: what a fault file (`--fault-file FAULTS.yaml`) says, validated.

A fault is *when* (after or before the k-th executed step, a skill's step, a step's event, or
the n-th depth picture), *what* (move, rotate, remove, detach, tip over, teleport, spoil a
camera's pictures, shift a held object in the hand), *to which object* (by name, or by a kind the cell declares) and *how
much*. The named kinds of `--fault` are presets written in this format (faults.PRESETS).
Nothing here names a product's part: the objects and kinds are the cell's words.

Every error names the file and the entry (`faults.yaml: fault 2 (part-off): ...`), so a bad
file is refused before the cell is built. Loaded with yaml.safe_load only.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ACTIONS = ("move", "rotate", "remove", "detach", "tip", "teleport", "spoil-camera", "shift-in-hand")
DETACH_FROM = ("gripper", "tool", "seat")
CAMERAS = ("depth", "wrist")
MODES = ("empty", "noise", "offset")
# step events a fault may wait for (the geometric skills' trajectory events)
EVENTS = {"close": "a gripper closes on the target resting on the table (a pick from the table)",
          "attach": "the target part is taken onto a tool (or taken from the target fixture)",
          "localize": "the target was localized (after its localization, not the motion to its view)"}
MOMENTS = ("after", "before")
KEYS = {"name", "when", "do", "target", "from", "distance_m", "angle_deg", "to", "camera", "mode", "pictures",
        "offset_m", "shift_m"}
SHIFT_MAX_M = 0.10        # a held object slides at most this far in the hand (per axis)
WHEN_KEYS = {"after", "before", "after_step", "before_step", "after_event", "before_event", "picture",
             "occurrence"}


class FaultFileError(ValueError):
    """A fault file or entry that cannot be used; the message names the file and entry."""


@dataclass(frozen=True)
class When:
    """When a fault acts. moment: "after" / "before" a step ("picture": at a depth picture);
    step: the k-th executed bottom-level step (1-based), or skill: the operator's name, or
    event: a step event (EVENTS). occurrence: the n-th opportunity (1-based), or among: drawn
    from the run's seed among the first `among` opportunities."""

    moment: str
    step: int | None = None
    skill: str | None = None
    event: str | None = None
    occurrence: int = 1
    among: int | None = None


@dataclass(frozen=True)
class FaultSpec:
    """One fault of a fault file (or a preset): `source` names where it came from."""

    name: str
    action: str
    when: When
    target: str | None = None           # an object's name
    kind: str | None = None             # or a kind of object the cell declares (faults.FaultTargets)
    detach_from: str | None = None
    distance_m: tuple[float, float] | None = None
    angle_deg: tuple[float, float] | None = None
    to: tuple[float, ...] | None = None
    camera: str = "depth"
    mode: str = "noise"
    pictures: int = 1
    offset_m: tuple[float, float] = (0.10, 0.40)
    shift_m: tuple[float, float, float] | None = None     # shift-in-hand: in the gripper's frame
    source: str = ""
    extra: Mapping[str, Any] = field(default_factory=dict)


def load_fault_file(path: str | Path) -> list[FaultSpec]:
    """The faults of the YAML file `path` (a list under `faults:`, or a bare list)."""
    import yaml
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise FaultFileError(f"{path}: cannot read the fault file ({exc.strerror or exc})") from None
    except yaml.YAMLError as exc:
        raise FaultFileError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    return parse_faults(data, str(path))


def parse_faults(data: Any, source: str) -> list[FaultSpec]:
    """Validated FaultSpecs from the loaded data of `source` (a file name, or a preset's)."""
    if isinstance(data, Mapping):
        unknown = set(data) - {"faults"}
        if unknown:
            raise FaultFileError(f"{source}: unknown top-level key(s) {sorted(unknown)}; a fault file holds "
                                 f"'faults:', a list of faults")
        data = data.get("faults")
    if not isinstance(data, list) or not data:
        raise FaultFileError(f"{source}: expected a non-empty list of faults under 'faults:'")
    out = [parse_fault(entry, f"{source}: fault {i}", i) for i, entry in enumerate(data, 1)]
    names = [f.name for f in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise FaultFileError(f"{source}: fault names must differ; repeated: {', '.join(dup)}")
    return out


def parse_fault(entry: Any, where: str, index: int = 1) -> FaultSpec:
    """One entry (a mapping) as a FaultSpec; `where` prefixes every error."""
    if not isinstance(entry, Mapping):
        raise FaultFileError(f"{where}: expected a mapping (when, do, target, ...), got {type(entry).__name__}")
    name = str(entry.get("name") or f"fault-{index}")
    where = f"{where} ({name})" if entry.get("name") else where
    unknown = set(entry) - KEYS
    if unknown:
        raise FaultFileError(f"{where}: unknown key(s) {sorted(unknown)}; allowed: {', '.join(sorted(KEYS))}")
    action = entry.get("do")
    if action not in ACTIONS:
        raise FaultFileError(f"{where}: 'do' must be one of {', '.join(ACTIONS)}, got {action!r}")
    when = _when(entry.get("when"), where, action)
    target, kind = _target(entry.get("target"), where, action)
    spec = dict(name=name, action=action, when=when, target=target, kind=kind, source=where)
    if action == "detach":
        frm = entry.get("from")
        if frm not in DETACH_FROM:
            raise FaultFileError(f"{where}: detach needs 'from': one of {', '.join(DETACH_FROM)}, got {frm!r}")
        spec["detach_from"] = frm
    if action == "move":
        spec["distance_m"] = _range(entry.get("distance_m"), where, "distance_m", 0.0, 2.0, required=True)
    if action in ("move", "rotate", "shift-in-hand") and "angle_deg" in entry:
        spec["angle_deg"] = _range(entry["angle_deg"], where, "angle_deg", -360.0, 360.0)
    if action == "rotate":
        spec["angle_deg"] = _range(entry.get("angle_deg"), where, "angle_deg", -360.0, 360.0, required=True)
    if action == "teleport":
        to = entry.get("to")
        if not (isinstance(to, list) and len(to) in (2, 3) and all(_number(v) for v in to)):
            raise FaultFileError(f"{where}: teleport needs 'to': [x, y] on the table or [x, y, z] in metres, "
                                 f"got {to!r}")
        spec["to"] = tuple(float(v) for v in to)
    if action == "spoil-camera":
        spec.update(_camera(entry, where))
    if action == "shift-in-hand":
        spec["shift_m"] = _shift(entry.get("shift_m"), where)
    extra = set(entry) - {"name", "when", "do", "target"} - set(_USED[action])
    if extra:
        raise FaultFileError(f"{where}: {', '.join(sorted(extra))} has no meaning for 'do: {action}'")
    return FaultSpec(**spec)


_USED = {"move": ("distance_m", "angle_deg"), "rotate": ("angle_deg",), "remove": (), "detach": ("from",),
         "tip": (), "teleport": ("to",), "spoil-camera": ("camera", "mode", "pictures", "offset_m"),
         "shift-in-hand": ("shift_m", "angle_deg")}


def _shift(v: Any, where: str) -> tuple[float, float, float]:
    """A held object's slide in the hand: [dx, dy, dz] in the gripper's frame [m]."""
    if not (isinstance(v, list) and len(v) == 3 and all(_number(x) and abs(x) <= SHIFT_MAX_M for x in v)):
        raise FaultFileError(f"{where}: shift-in-hand needs 'shift_m': [dx, dy, dz] in the gripper's frame, "
                             f"each within +-{SHIFT_MAX_M:g} m, got {v!r}")
    return float(v[0]), float(v[1]), float(v[2])


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and v == v


def _count(v: Any, where: str, what: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        raise FaultFileError(f"{where}: {what} must be a whole number >= 1, got {v!r}")
    return v


def _range(v: Any, where: str, what: str, lo: float, hi: float, required: bool = False):
    """A number or [low, high] within [lo, hi], as (low, high)."""
    if v is None and not required:
        return None
    pair = (v, v) if _number(v) else tuple(v) if isinstance(v, list) and len(v) == 2 and all(map(_number, v)) \
        else None
    if pair is None or not (lo <= pair[0] <= pair[1] <= hi):
        raise FaultFileError(f"{where}: {what} must be a number or [low, high] with {lo:g} <= low <= high <= "
                             f"{hi:g}, got {v!r}")
    return float(pair[0]), float(pair[1])


def _when(v: Any, where: str, action: str) -> When:
    if not isinstance(v, Mapping):
        raise FaultFileError(f"{where}: 'when' must be a mapping, e.g. {{after: pick}}, {{before_step: 3}}, "
                             f"{{after_event: close}} or {{picture: 2}}, got {v!r}")
    unknown = set(v) - WHEN_KEYS
    if unknown:
        raise FaultFileError(f"{where}: unknown key(s) in 'when' {sorted(unknown)}; allowed: "
                             f"{', '.join(sorted(WHEN_KEYS))}")
    said = [k for k in v if k != "occurrence"]
    if len(said) != 1:
        raise FaultFileError(f"{where}: 'when' needs exactly one of after, before, after_step, before_step, "
                             f"after_event, before_event, picture (got {said or 'none'})")
    key = said[0]
    occurrence, among = 1, None
    occ = v.get("occurrence", 1)
    if isinstance(occ, Mapping) and set(occ) == {"among"}:
        among = _count(occ["among"], where, "occurrence: {among: N}")
    else:
        occurrence = _count(occ, where, "occurrence")
    if key == "picture":
        if action != "spoil-camera":
            raise FaultFileError(f"{where}: 'when: {{picture: n}}' is for spoil-camera faults only")
        pic = v["picture"]
        if isinstance(pic, Mapping) and set(pic) == {"among"}:
            return When("picture", among=_count(pic["among"], where, "picture: {among: N}"))
        return When("picture", occurrence=_count(pic, where, "picture"))
    moment = key.split("_")[0]
    if key.endswith("_step"):
        return When(moment, step=_count(v[key], where, key), occurrence=occurrence, among=among)
    if key.endswith("_event"):
        if v[key] not in EVENTS:
            raise FaultFileError(f"{where}: {key} must be one of {', '.join(EVENTS)}, got {v[key]!r}")
        return When(moment, event=v[key], occurrence=occurrence, among=among)
    if not isinstance(v[key], str) or not v[key]:
        raise FaultFileError(f"{where}: '{key}' names a skill (an operator, e.g. pick), got {v[key]!r}")
    return When(moment, skill=v[key], occurrence=occurrence, among=among)


def _target(v: Any, where: str, action: str) -> tuple[str | None, str | None]:
    if action == "spoil-camera":
        if v is not None:
            raise FaultFileError(f"{where}: spoil-camera acts on a camera ('camera:'), not on a target")
        return None, None
    if isinstance(v, str) and v:
        return v, None
    if isinstance(v, Mapping) and set(v) == {"kind"} and isinstance(v["kind"], str):
        return None, v["kind"]
    raise FaultFileError(f"{where}: 'target' must be an object's name or {{kind: KIND}} (the cell's kinds), "
                         f"got {v!r}")


def _camera(entry: Mapping, where: str) -> dict:
    camera, mode = entry.get("camera", "depth"), entry.get("mode", "noise")
    if camera not in CAMERAS:
        raise FaultFileError(f"{where}: camera must be one of {', '.join(CAMERAS)}, got {camera!r}")
    if mode not in MODES:
        raise FaultFileError(f"{where}: mode must be one of {', '.join(MODES)}, got {mode!r}")
    out = {"camera": camera, "mode": mode, "pictures": _count(entry.get("pictures", 1), where, "pictures")}
    if "offset_m" in entry:
        if mode != "offset":
            raise FaultFileError(f"{where}: offset_m has no meaning for mode {mode!r}")
        out["offset_m"] = _range(entry["offset_m"], where, "offset_m", 0.0, 2.0)
    return out
