"""The names `--fault` takes: the preset fault kinds and the older names a cell keeps for them.

Stdlib only, apart from faults.py's numpy and geometry: a cell plugin aliases its names at
registration, where discrete planning must not load the simulation's dependencies.
"""
from __future__ import annotations

# the named kinds (--fault, bench's --faults): what each does, and its entry in the format
KINDS = {
    "move-object": "a free object is moved 2-9 cm after its localization",
    "drop-grasp": "a held object slips out of the gripper after its pick",
    "lose-part": "the part taken onto a tool's tip falls off before insertion",
    "move-fixture": "the fixture the parts stand in moves 2 cm",
    "bad-localization": "one depth picture's estimates are off by 10-40 cm",
}
_ALIASES: dict[str, str] = {}       # a cell's older names of the kinds (alias())


def alias(name: str, kind: str) -> None:
    """Let `name` stand for the preset `kind` (a cell keeps the names its users know)."""
    if kind not in KINDS:
        raise ValueError(f"sim executor: no fault kind {kind!r} to alias as {name!r}")
    _ALIASES[name] = kind


def kinds() -> list[str]:
    """Every name `--fault` takes: the presets, then the cells' aliases."""
    return list(KINDS) + [a for a in _ALIASES if a not in KINDS]


def check_kind(kind: str) -> str:
    """The preset `kind` names (an alias resolved), else ValueError listing the names."""
    if kind in KINDS:
        return kind
    if kind in _ALIASES:
        return _ALIASES[kind]
    raise ValueError(f"sim executor: unknown fault {kind!r}; its fault kinds: {', '.join(kinds())}")
