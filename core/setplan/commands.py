"""Subcommands that plugins add to `setplan` (as llm's `register_commands` and pytest's
`addoption` let plugins own their command line): the kernel's CLI names no plugin's command,
and a command appears in `setplan --help` only when its plugin is installed."""
from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

BUILTIN_COMMANDS = frozenset({"plugins", "products", "plan", "demo", "explain", "optimize", "bench",
                              "new-plugin"})


@dataclass(frozen=True)
class Command:
    """A plugin's subcommand: `arguments(parser)` declares its options; `run(args, kernel)`
    does the work and returns the exit status (0 ok, 1 a failed result, 2 bad input)."""

    name: str
    run: Callable[[argparse.Namespace, Any], int]
    arguments: Callable[[argparse.ArgumentParser], None] | None = None
    help: str = ""
