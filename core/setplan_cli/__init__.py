"""The `setplan` console script's entry point: Ctrl-C is one line from its first instruction.

Importing `setplan.cli` imports the kernel, a few hundred milliseconds on a busy machine; an
interrupt then would end in an import traceback. This module imports nothing of setplan
until it can catch the interrupt (`setplan.cli.main` catches it from there on).
"""
from __future__ import annotations

import sys


def main() -> int:
    try:
        from setplan.cli import main as cli_main
    except KeyboardInterrupt:
        import signal
        signal.signal(signal.SIGINT, signal.SIG_DFL)    # a second Ctrl-C while exiting just ends it
        print("setplan: interrupted", file=sys.stderr)
        return 130
    return cli_main()
