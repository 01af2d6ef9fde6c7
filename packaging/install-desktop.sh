#!/usr/bin/env bash
# Install vgyro's desktop entry and icons for the current user (Linux, freedesktop menus).
# Usage: packaging/install-desktop.sh [VGYRO]     VGYRO: the vgyro executable the menu entry starts
#        (default: dist/vgyro/vgyro if built, else `vgyro` on PATH). Undo: --uninstall.
# Files go under ${XDG_DATA_HOME:-~/.local/share}: applications/vgyro.desktop and
# icons/hicolor/{SIZExSIZE,scalable}/apps/vgyro.{png,svg}.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
data="${XDG_DATA_HOME:-$HOME/.local/share}"
sizes=(16 32 48 64 128 256 512)

if [ "${1:-}" = "--uninstall" ]; then
  rm -f "$data/applications/vgyro.desktop" "$data/icons/hicolor/scalable/apps/vgyro.svg"
  for s in "${sizes[@]}"; do rm -f "$data/icons/hicolor/${s}x${s}/apps/vgyro.png"; done
  echo "removed vgyro's desktop entry and icons from $data"
  exit 0
fi

exe="${1:-}"
if [ -z "$exe" ]; then
  if [ -x "$here/dist/vgyro/vgyro" ]; then exe="$here/dist/vgyro/vgyro"; else exe="$(command -v vgyro || true)"; fi
fi
if [ -z "$exe" ] || [ ! -x "$exe" ]; then
  echo "error: no vgyro executable found; build it (packaging/build.sh) or pass its path" >&2
  exit 2
fi
exe="$(cd "$(dirname "$exe")" && pwd)/$(basename "$exe")"

for s in "${sizes[@]}"; do
  install -D -m 644 "$here/resources/icons/vgyro-$s.png" "$data/icons/hicolor/${s}x${s}/apps/vgyro.png"
done
install -D -m 644 "$here/resources/vgyro.svg" "$data/icons/hicolor/scalable/apps/vgyro.svg"
mkdir -p "$data/applications"
# quote the path in Exec (desktop entry spec) so a folder with spaces works
sed "s|^Exec=vgyro |Exec=\"$exe\" |" "$here/packaging/vgyro.desktop" > "$data/applications/vgyro.desktop"
chmod 644 "$data/applications/vgyro.desktop"
command -v update-desktop-database >/dev/null && update-desktop-database -q "$data/applications" || true
command -v gtk-update-icon-cache >/dev/null && gtk-update-icon-cache -q -t "$data/icons/hicolor" || true
echo "installed $data/applications/vgyro.desktop (Exec=$exe) and icons"
