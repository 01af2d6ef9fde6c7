#!/usr/bin/env bash
# Build the one-folder application into dist/vgyro/ with PyInstaller (from the project's .venv).
# Usage: packaging/build.sh        then: dist/vgyro/vgyro gui --demo
set -euo pipefail
cd "$(dirname "$0")/.."
make .venv/.installed >/dev/null
.venv/bin/python -m pip install -q -e '.[package]'
.venv/bin/pyinstaller --noconfirm --clean --distpath dist --workpath build/pyinstaller packaging/vgyro.spec
echo "built: dist/vgyro/vgyro"
