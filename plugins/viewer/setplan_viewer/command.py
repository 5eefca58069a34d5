"""`setplan view FILE`: the viewer's own subcommand (it exists only where the viewer is
installed)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from setplan import inputs
from setplan.files import FileProblem
from setplan.plan_file import PlanFileError, load_plan_json


def arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="a plan JSON written by `setplan plan --json`")
    p.add_argument("--out", default="out/view", type=inputs.output_dir,
                   help="folder for index.html and assets/ (default out/view)")
    p.add_argument("--open", action="store_true", help="open the page in the default browser")


def run(args: argparse.Namespace, kernel) -> int:
    """Write the plan inspector page for one plan file; print where it is."""
    from .page import write_view
    try:
        data = load_plan_json(args.file)
    except PlanFileError as exc:
        print(f"setplan view: error: {exc}", file=sys.stderr)
        return 2
    try:
        page = write_view(data, Path(args.out), kernel=kernel, open_browser=args.open)
    except FileProblem as exc:               # a page or asset not written (1), a URDF unreadable (2)
        print(f"setplan view: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except Exception as exc:  # noqa: BLE001 - a scene the viewer cannot draw: say which file and why
        print(f"setplan view: error: {args.file}: {exc}", file=sys.stderr)
        return 2
    print(page)
    return 0
