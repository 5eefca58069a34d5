"""Model files a plan file refers to (robot descriptions, meshes), by package and relative path.

A plan file travels: written on one machine, viewed or exported on another, where the same
packages live elsewhere. So a model file is written as `package://PACKAGE/RELATIVE/PATH`, the
URI convention URDFs already use for their meshes, and resolved where it is read:

- `portable_path(path, roots)`: a file under one of `roots` (a directory that holds packages,
  such as a URDF's package directory) is `package://` + its path from that root; a file inside
  an importable Python package is `package://<top package>/<path in it>`; any other path stays
  as it is.
- `package_dirs_for(file, roots)`: the directories holding the packages a model file's own
  package:// URIs name (a URDF's meshes), for the library that loads it.
- `resolve_model_path(ref, roots)`: the local file of a reference. `package://P/R` is looked for
  as ROOT/P/R under the reader's `roots`, then the directories of SETPLAN_MODEL_PATH,
  ROS_PACKAGE_PATH and AMENT_PREFIX_PATH (its share/), then inside the importable Python
  package P. An absolute path that exists is itself; one that does not (a file written on
  another machine before references were portable) is re-rooted: its longest tail that exists
  under one of the roots.

The kernel interprets no model: callers say which roots they know (the viewer and the
trajectory exporter ask the installed suppliers where their packages are).
"""
from __future__ import annotations

import importlib.util
import os
import re
from collections.abc import Iterable, Sequence
from pathlib import Path, PurePosixPath

from .files import ReadError, read_checked

SCHEME = "package://"
PATH_ENV = ("SETPLAN_MODEL_PATH", "ROS_PACKAGE_PATH")
MAX_SCAN = 16 * 1024 * 1024     # the largest model file searched for the packages it names


class ModelFileError(FileNotFoundError):
    """A model reference that resolves to no file here (names it and where it was looked for)."""


def is_reference(text: str) -> bool:
    return isinstance(text, str) and text.startswith(SCHEME)


def _python_package_of(path: Path) -> tuple[str, Path] | None:
    """(top-level package name, its parent directory) of a file inside an importable package,
    also in a data folder of one (`pkg/models/m.urdf`: no __init__.py in models/)."""
    d = path.parent
    while not (d / "__init__.py").is_file():
        if d == d.parent:
            return None
        d = d.parent
    while (d.parent / "__init__.py").is_file():
        d = d.parent
    return d.name, d.parent


def portable_path(path: str, roots: Iterable[str] = ()) -> str:
    """`path` as a `package://` reference where it lies under one of `roots` or in an
    importable Python package; else unchanged (also a reference or a relative path)."""
    if not isinstance(path, str) or is_reference(path) or not os.path.isabs(path):
        return path
    p = Path(path)
    for root in roots:
        try:
            rel = p.relative_to(Path(root))
        except ValueError:
            continue
        if rel.parts:
            return SCHEME + PurePosixPath(*rel.parts).as_posix()
    package = _python_package_of(p)
    if package is not None and _python_package_root(package[0]) == package[1]:   # importable as itself
        return SCHEME + PurePosixPath(*p.relative_to(package[1]).parts).as_posix()
    return path


def search_roots(roots: Iterable[str] = ()) -> list[Path]:
    """The directories a reference is looked for under: `roots`, then the environment's model
    paths, each once, existing directories only."""
    out: list[Path] = []
    extra = [r for name in PATH_ENV for r in os.environ.get(name, "").split(os.pathsep)]
    extra += [os.path.join(r, "share") for r in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if r]
    for r in [*roots, *extra]:
        if r and Path(r).is_dir() and Path(r) not in out:
            out.append(Path(r))
    return out


def resolve_model_path(ref: str, roots: Iterable[str] = ()) -> tuple[Path, Path | None]:
    """(the local file `ref` names, the root it was found under or None); ModelFileError if
    there is none here. The root is what a URDF's own package:// mesh URIs resolve against."""
    where = search_roots(roots)
    if is_reference(ref):
        rel = PurePosixPath(ref[len(SCHEME):])
        if ".." in rel.parts or not rel.parts:
            raise ModelFileError(f"model reference {ref!r} is not a package path")
        for root in where:
            if (root / rel).is_file():
                return root / rel, root
        try:
            spec = importlib.util.find_spec(rel.parts[0])
        except (ImportError, ValueError):
            spec = None
        for loc in (spec.submodule_search_locations or ()) if spec is not None else ():
            if (Path(loc).joinpath(*rel.parts[1:])).is_file():
                return Path(loc).joinpath(*rel.parts[1:]), Path(loc).parent
        raise ModelFileError(f"model file {ref!r}: package {rel.parts[0]!r} not found here (looked under "
                             f"{', '.join(map(str, where)) or 'no package directory'} and the installed "
                             f"Python packages; set SETPLAN_MODEL_PATH to the directory that holds it)")
    p = Path(ref)
    if p.exists():                      # whatever it is: its reader checks it (a FIFO is refused there)
        return p, None
    if p.is_absolute():
        moved = _rerooted(p, where)
        if moved is not None:
            return moved
    raise ModelFileError(f"model file {ref!r} does not exist here (looked under "
                         f"{', '.join(map(str, where)) or 'no package directory'})")


def package_dirs_for(model_file: str | Path, roots: Iterable[str] = ()) -> tuple[list[Path], list[str]]:
    """(the directories that hold the packages `model_file`'s own package:// URIs name, such as a
    URDF's meshes; the packages found nowhere here), looked for as `resolve_model_path` does."""
    try:        # a regular file only, read without blocking: a FIFO or a device names no package
        text = read_checked(model_file, "model file", MAX_SCAN).decode("utf-8", errors="replace")
    except (ReadError, OSError):
        return [], []
    dirs: list[Path] = []
    missing = []
    for package in sorted(set(re.findall(r"package://([^/\"'<>\s]+)/", text))):
        root = next((r for r in search_roots(roots) if (r / package).is_dir()), None)
        if root is None:
            root = _python_package_root(package)
        if root is None:
            missing.append(package)
        elif root not in dirs:
            dirs.append(root)
    return dirs, missing


def _python_package_root(name: str) -> Path | None:
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    locations = list(spec.submodule_search_locations or ()) if spec is not None else []
    return Path(locations[0]).parent if locations else None


def _rerooted(p: Path, roots: Sequence[Path]) -> tuple[Path, Path] | None:
    """The longest tail of the absolute path `p` that exists under one of `roots`."""
    parts = p.parts[1:]
    for k in range(len(parts) - 1):
        tail = Path(*parts[k:])
        for root in roots:
            if (root / tail).is_file():
                return root / tail, root
    return None
