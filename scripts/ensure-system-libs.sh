#!/usr/bin/env bash
# Install the Debian packages Qt's xcb platform plugin and Xvfb need (GUIDE.md, "System packages"),
# only those that are missing. As root it uses apt-get; otherwise it says what to install and fails.
set -euo pipefail
pkgs=(xvfb xauth libxcb-cursor0 libxcb-icccm4 libxcb-keysyms1 libxcb-image0 libxcb-render-util0
      libxcb-shape0 libxcb-xinerama0 libxcb-randr0 libxcb-xkb1 libxkbcommon-x11-0 libegl1 libgl1
      libfontconfig1 libdbus-1-3 libglib2.0-0 libx11-xcb1 libxcb-glx0 libxcb-shm0 libxcb-sync1
      libxcb-xfixes0)
if ! command -v dpkg-query >/dev/null 2>&1; then
    echo "ensure-system-libs: not a Debian system; install the equivalents of: ${pkgs[*]}" >&2
    exit 0
fi
missing=()
for p in "${pkgs[@]}"; do
    status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
    [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -ne 0 ]; then
    echo "error: missing system packages for Qt/Xvfb: ${missing[*]}" >&2
    echo "       install them with: sudo apt-get install ${missing[*]}" >&2
    exit 1
fi
echo "Installing system packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
