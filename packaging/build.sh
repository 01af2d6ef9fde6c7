#!/usr/bin/env bash
# Build the one-folder application into dist/vgyro/ with PyInstaller, from the project's .venv.
# Usage: packaging/build.sh            then: dist/vgyro/vgyro gui --demo
# PYTHON=/path/to/python packaging/build.sh uses another environment that has vgyro installed.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-.venv/bin/python}"
if [ ! -x "$PY" ]; then
  make .venv/.installed
fi
# the `package` extra; installed only when missing, so an existing environment is left as it is
"$PY" -c 'import PyInstaller' 2>/dev/null || "$PY" -m pip install -q 'pyinstaller>=6.0'
start=$(date +%s)
"$PY" -m PyInstaller --noconfirm --clean --log-level WARN \
  --distpath dist --workpath build/pyinstaller packaging/vgyro.spec
echo "built dist/vgyro/ in $(( $(date +%s) - start )) s, $(du -sh dist/vgyro | cut -f1)"
