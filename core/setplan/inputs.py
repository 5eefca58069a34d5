"""Command-line values checked when they are parsed, before any work is done.

Used as argparse `type=` functions: a bad value ends the command at once with exit code 2 and
a message that names the option, instead of a plan that crashes at the end (an output path
that cannot be written) or runs with a value that is quietly ignored (a noise of 10 m).
"""
from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

MAX_NOISE_M = 0.2     # initial position noise beyond 20 cm puts parts off any work table


def noise_m(text: str) -> float:
    """A position noise in metres: finite and within 0..MAX_NOISE_M."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"noise must be a number of metres, got {text!r}") from None
    if not math.isfinite(value) or not 0.0 <= value <= MAX_NOISE_M:
        raise argparse.ArgumentTypeError(
            f"noise must be finite and within 0..{MAX_NOISE_M} m (an initial position noise, the "
            f"most a part may be off its nominal place), got {text}")
    return value


def _int_at_least(low: int, what: str):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be an integer, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{what} must be >= {low}, got {value}")
        return value
    parse.__name__ = what         # argparse names the type in its messages
    return parse


seed = _int_at_least(0, "seed")
count = _int_at_least(1, "count")


def _unwritable(path: Path) -> str | None:
    """Why a file cannot be created at `path`, or None when it can."""
    if path.is_dir():
        return f"{path} is a directory"
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists():
        return f"directory {parent} does not exist"
    if not parent.is_dir():
        return f"{parent} is not a directory"
    if not os.access(parent, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        return f"{path} is not writable"
    return None


def output_file(text: str) -> str:
    """A file the command will write: its directory must exist and be writable now."""
    problem = _unwritable(Path(text))
    if problem:
        raise argparse.ArgumentTypeError(f"cannot write {text}: {problem}")
    return text


def output_dir(text: str) -> str:
    """A directory the command will create or fill: the nearest existing ancestor must be a
    writable directory (it is created with its parents)."""
    path = Path(text)
    if path.exists():
        if not path.is_dir():
            raise argparse.ArgumentTypeError(f"cannot write into {text}: it is a file, not a directory")
        if not os.access(path, os.W_OK | os.X_OK):
            raise argparse.ArgumentTypeError(f"cannot write into {text}: not writable")
        return text
    ancestor = path.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir() or not os.access(ancestor, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(f"cannot create {text}: {ancestor} is not a writable directory")
    return text
