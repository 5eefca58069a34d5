"""README's two commands are the ones the repository runs: CI's `.ci/run` calls README's test
command as written, and both commands name scripts that exist."""
from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _block_after(text: str, paragraph: str) -> list[str]:
    """The lines of the first fenced code block after the paragraph starting with `paragraph`."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(paragraph))
    fence = next(i for i in range(start, len(lines)) if lines[i].startswith("```"))
    end = next(i for i in range(fence + 1, len(lines)) if lines[i].startswith("```"))
    return [line for line in lines[fence + 1:end] if line.strip()]


def test_ci_runs_exactly_the_test_command_readme_gives():
    readme = (ROOT / "README.md").read_text()
    command = _block_after(readme, "The tests")
    ci = [line for line in (ROOT / ".ci/run").read_text().splitlines()
          if line.strip() and not line.startswith("#")]
    assert command and ci == command                 # the very lines README gives, nothing else


def test_readme_commands_name_scripts_that_exist():
    readme = (ROOT / "README.md").read_text()
    for paragraph in ("The main job", "The tests"):
        (command,) = _block_after(readme, paragraph)
        script = ROOT / command.split()[0]
        assert script.is_file() and script.stat().st_mode & 0o111, command
