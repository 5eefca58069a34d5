"""Each role page in docs/roles/ carries a minimal plugin example; run it.

The code executed is our own documentation's text (never user input)."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

ROLES = Path(__file__).resolve().parents[2] / "docs" / "roles"
PAGES = ["designer", "supplier", "integrator", "optimizer", "executor", "sensor", "engine", "exporter"]


def python_blocks(text: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


@pytest.mark.parametrize("role", PAGES)
def test_role_page_example_runs(role, monkeypatch):
    monkeypatch.delenv("SETPLAN_PLUGINS", raising=False)
    text = (ROLES / f"{role}.md").read_text()
    blocks = python_blocks(text)
    assert len(blocks) == 1, f"{role}.md should have exactly one python example"
    assert f"setplan_{role}_register" in text and "Kernel.discover(allow=[], extra=" in blocks[0]
    namespace: dict = {"__name__": f"docs_roles_{role}"}
    exec(compile(blocks[0], str(ROLES / f"{role}.md"), "exec"), namespace)   # asserts inside
    kernel = namespace["kernel"]
    assert kernel.errors == [] and len(kernel.plugins()) == 1
    assert kernel.plugins()[0].roles == [role]
