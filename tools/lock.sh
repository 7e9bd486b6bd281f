#!/usr/bin/env bash
# Re-resolve the lock: every dependency of ffstwin (runtime, test, cluster and mutation extras) at
# the newest versions pyproject.toml allows, installed into a throw-away venv and frozen into
# requirements.lock. `make lock` runs it; `make test` then installs exactly what it wrote.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
venv=$(mktemp -d)/venv
trap 'rm -rf "$(dirname "$venv")"' EXIT
"$PYTHON" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check '.[test,cluster,mutation]'
{
  echo "# The locked install: pip constraints for 'pip install -c requirements.lock -e .[test]'."
  echo "# Made by 'make lock' (tools/lock.sh) with $("$venv/bin/python" --version) on $(uname -sm)."
  "$venv/bin/python" -m pip freeze --disable-pip-version-check --exclude ffstwin | LC_ALL=C sort -f
} > requirements.lock
echo "requirements.lock: $(grep -c '==' requirements.lock) packages; mujoco $(grep -i '^mujoco==' requirements.lock | cut -d= -f3)"
