#!/usr/bin/env bash
# Installs the Debian 12 packages Sheer builds, tests and runs with (as root or through sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libthrust-dev libglm-dev libtinyobjloader-dev libstb-dev libcli11-dev nlohmann-json3-dev
  libglfw3-dev libepoxy-dev libimgui-dev
  libgtest-dev libbenchmark-dev libembree-dev
  ffmpeg xvfb xauth xdotool clang-format
  clang libclang-rt-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
echo "Installing: ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
