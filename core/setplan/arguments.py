"""Command-line values shared by the commands that plan (plan, bench, demo): level lists and
the product's and cell's parameters as given. Kept apart from `cli` so that bench and demo,
which the CLI calls, need not import the CLI back."""
from __future__ import annotations

from typing import Any

PARAM_DEST = "param__"          # argparse dest prefix of a declared parameter's own flag


def parse_levels(text: str | None) -> list[str] | None:
    """`L0,L1` -> ["L0", "L1"]; nothing given -> None (the command's default)."""
    return None if not text else [s.strip() for s in text.split(",") if s.strip()]


def product_params(args: Any) -> dict[str, str]:
    """The product's and cell's parameters from the command line, as given (strings; the
    kernel parses and checks them against the declarations): each declared parameter's own
    flag (`--NAME VALUE`), then every `--param NAME=VALUE`."""
    values = {dest[len(PARAM_DEST):]: v for dest, v in vars(args).items()
              if dest.startswith(PARAM_DEST) and v is not None}
    for text in getattr(args, "param", None) or []:
        name, sep, value = text.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--param expects NAME=VALUE, got {text!r}")
        values[name.strip().replace("-", "_")] = value
    return values
