#!/usr/bin/env bash
# One command on a fresh machine: set everything up, then run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
export VK_ICD_FILENAMES="${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.json}"
.venv/bin/ruff check .          # lint first (rules in pyproject.toml): seconds, and it names every file
exec .venv/bin/python -m pytest "$@"
