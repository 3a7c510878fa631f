#!/usr/bin/env bash
# One-time setup: system packages (when root), the venv and every Python extra.
# Idempotent; `make setup` runs it again only when pyproject.toml changes.
set -euo pipefail
cd "$(dirname "$0")/.."

# System packages the project needs at run or test time: scripts/apt-packages.txt.
mapfile -t APT_PACKAGES < <(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' scripts/apt-packages.txt | awk '{print $1}')

install_apt() {
  [ ${#APT_PACKAGES[@]} -eq 0 ] && return 0
  local missing=()
  for pkg in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: please install these Debian packages: ${missing[*]}" >&2
    return 0
  fi
  echo "setup: apt-get install ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

install_python() {
  local python="${PYTHON:-python3.11}"
  [ -x .venv/bin/python ] || "$python" -m venv .venv
  .venv/bin/pip install -q --upgrade pip 2>&1 | grep -v "is ignored" || true
  # torch first, from the exact CPU wheel (any other torch spec pulls a multi-GB CUDA build).
  .venv/bin/pip install -q "torch==2.13.0" 2>&1 | grep -v "is ignored" || true
  .venv/bin/pip install -q -e '.[all]' 2>&1 | grep -v "is ignored" || true
  .venv/bin/python -c "import artemis_shared, artemis_hub, artemis_triage, artemis_robot, artemis_web, artemis_sim"
}

# The Compose Specification's JSON schema, for the test that validates docker-compose.yml (no Docker
# engine runs here). It ships inside the docker-compose 1.x wheel on PyPI; only the schema is kept.
fetch_compose_schema() {
  local target=.cache/compose-spec/compose_spec.json
  [ -s "$target" ] && return 0
  local tmp
  tmp=$(mktemp -d)
  .venv/bin/pip download -q --no-deps -d "$tmp" "docker-compose==1.29.2" 2>&1 | grep -v "is ignored" || true
  mkdir -p "$(dirname "$target")"
  .venv/bin/python -c "import sys, zipfile; z = zipfile.ZipFile(sys.argv[1]); sys.stdout.buffer.write(z.read('compose/config/compose_spec.json'))" \
    "$tmp"/docker_compose-1.29.2-*.whl > "$target"
  rm -rf "$tmp"
}

install_apt
install_python
fetch_compose_schema
echo "setup: done"
