"""Subcommands that plugins add to `setplan` (as llm's `register_commands` and pytest's
`addoption` let plugins own their command line): the kernel's CLI names no plugin's command,
and a command appears in `setplan --help` only when its plugin is installed."""
from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

BUILTIN_COMMANDS = frozenset({"plugins", "products", "plan", "demo", "explain", "optimize", "bench",
                              "new-plugin", "rules"})


@dataclass(frozen=True)
class Command:
    """A plugin's subcommand: `arguments(parser)` declares its options; `run(args, kernel)`
    does the work and returns the exit status (0 ok, 1 a failed result, 2 bad input).
    `composes`: it composes a domain, so the CLI gives it the product's arguments as it gives
    `plan` (--product, --cell, --param and one flag per declared product or cell parameter;
    `setplan.arguments.product_params(args)` reads them back)."""

    name: str
    run: Callable[[argparse.Namespace, Any], int]
    arguments: Callable[[argparse.ArgumentParser], None] | None = None
    help: str = ""
    composes: bool = False
