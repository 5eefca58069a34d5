"""`setplan export-pddl`: the exporter's own subcommand (it exists only where setplan-pddl is
installed). It composes a domain, so it asks for the product's arguments (`composes=True`:
--product, --cell, --param and each declared parameter as a flag, as `setplan plan` has)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from setplan import inputs
from setplan.arguments import product_params
from setplan.run import default_product


def arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--level", default="L1")
    p.add_argument("--optimize", dest="optimize", action="store_true", default=True)
    p.add_argument("--no-optimize", dest="optimize", action="store_false")
    p.add_argument("--out", required=True, type=inputs.output_dir)


def run(args: argparse.Namespace, kernel) -> int:
    """Compose the product down to --level, write its PDDL files into --out, print their paths."""
    try:
        exporter = kernel.exporter("pddl")
        known = kernel.levels()
        if args.level not in known:
            raise ValueError(f"unknown level {args.level!r}; levels: {known}")
        domain = kernel.compose(default_product(kernel, args.product), cell=args.cell, optimize=args.optimize,
                                levels=known[:known.index(args.level) + 1], **product_params(args))
        paths = exporter(domain, args.level, Path(args.out))
    except Exception as exc:  # noqa: BLE001 - an exporter's or a cell's error, reported with its text
        print(f"setplan export-pddl: error: {exc}", file=sys.stderr)
        return 2
    for p in paths:
        print(p)
    return 0
