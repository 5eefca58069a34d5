#!/usr/bin/env bash
# Sets up a fresh machine for setplan, idempotently: apt packages (libusb for open3d,
# Mesa lavapipe >= 24.3 for SAPIEN on the CPU), a virtual environment .venv in the
# repository root, the kernel and every in-repo plugin installed into it.
# A second run only checks and returns (a stamp records what was installed).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
PY="${PYTHON:-python3}"

log() { printf '[setup] %s\n' "$*" >&2; }

as_root() { if [ "$(id -u)" = 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else
  log "need root for: $*"; return 1; fi; }

mesa_ok() {
  local v
  v="$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || true)"
  [ -n "$v" ] && dpkg --compare-versions "$v" ge 24.3
}

install_apt() {
  if dpkg -s libusb-1.0-0 >/dev/null 2>&1 && mesa_ok; then
    log "apt packages present"; return 0
  fi
  if ! command -v apt-get >/dev/null; then
    log "no apt-get: install libusb-1.0 and Mesa lavapipe >= 24.3 yourself"; return 0
  fi
  . /etc/os-release
  local mesa_suite=""
  if [ "${VERSION_CODENAME:-}" = bookworm ]; then
    if ! grep -rqs bookworm-backports /etc/apt/sources.list /etc/apt/sources.list.d/; then
      log "adding bookworm-backports"
      echo "deb http://deb.debian.org/debian bookworm-backports main" |
        as_root tee /etc/apt/sources.list.d/setplan-backports.list >/dev/null
    fi
    mesa_suite="-t bookworm-backports"
  fi
  log "installing libusb-1.0-0 and mesa-vulkan-drivers ${mesa_suite}"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    libusb-1.0-0 libgl1 libegl1 libglib2.0-0 libgomp1 >/dev/null
  # shellcheck disable=SC2086
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    $mesa_suite mesa-vulkan-drivers libvulkan1 >/dev/null
  mesa_ok || { log "mesa-vulkan-drivers is older than 24.3: SAPIEN cannot render on the CPU"; return 1; }
}

plugin_dirs() { find plugins -name pyproject.toml -not -path '*/node_modules/*' -printf '%h\n' | sort; }

# Each distribution folder as pip names it with every extra its pyproject.toml declares
# ("plugins/x[geometry,sim]"): the discrete distributions leave geometry, simulation and
# perception to extras, and everything is installed here, so a new plugin or extra needs no
# edit of this script.
with_extras() {
  .venv/bin/python - "$@" <<'PY'
import sys
import tomllib
from pathlib import Path

for d in sys.argv[1:]:
    extras = sorted(tomllib.loads((Path(d) / "pyproject.toml").read_text())["project"].get("optional-dependencies", {}))
    print(d + (f"[{','.join(extras)}]" if extras else ""))
PY
}

install_python() {
  local stamp=.venv/.setplan-stamp want
  want="$( (cat pyproject.toml; for d in $(plugin_dirs); do cat "$d/pyproject.toml"; done) | sha256sum | cut -c1-16)"
  if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && .venv/bin/python -c 'import setplan' 2>/dev/null; then
    log "virtual environment up to date"; return 0
  fi
  [ -x .venv/bin/python ] || { log "creating .venv"; "$PY" -m venv .venv; }
  log "installing the kernel and plugins into .venv (first run downloads ~1.5 GB)"
  local args=() line
  while IFS= read -r line; do args+=(-e "$line"); done < <(with_extras . $(plugin_dirs))
  .venv/bin/python -m pip install -q --upgrade pip >/dev/null
  local pip_log; pip_log="$(mktemp)"
  if ! .venv/bin/python -m pip install -q "${args[@]}" >"$pip_log" 2>&1; then
    grep -v "is ignored: it is neither" "$pip_log" >&2; log "pip install failed"; exit 1
  fi
  rm -f "$pip_log"
  echo "$want" > "$stamp"
}

# The viewer's browser tests: Debian's chromium (never a browser download) and playwright,
# which drives it through executable_path=/usr/bin/chromium.
install_browser() {
  if ! dpkg -s chromium >/dev/null 2>&1; then
    if command -v apt-get >/dev/null; then
      log "installing chromium (browser tests of the plan viewer)"
      as_root apt-get update -qq
      as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium >/dev/null
    else
      log "no apt-get: install chromium yourself for the viewer's browser tests"
    fi
  fi
  if [ -d plugins/viewer ] && ! .venv/bin/python -c 'import playwright' 2>/dev/null; then
    .venv/bin/python -m pip install -q -e "plugins/viewer[test]" 2>&1 | grep -v "is ignored: it is neither" >&2 || true
  fi
}

# Bytecode for the editable sources: a shell with PYTHONDONTWRITEBYTECODE=1 never writes it, and
# compiling ~70 modules on every `setplan` run costs about 0.1 s of its start-up. Up-to-date
# files are skipped (a second run only reads timestamps); a stale .pyc is never used.
compile_python() {
  .venv/bin/python -m compileall -q -x '/(node_modules|\.venv|__pycache__)/' core plugins >/dev/null ||
    log "compileall: some sources did not compile (they are compiled when imported)"
}

install_apt
install_python
compile_python
install_browser
log "ready: .venv/bin/setplan"
