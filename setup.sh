#!/usr/bin/env bash
# Installs the Debian 12 packages the project builds with. Idempotent; run as root
# (or with sudo available). Nothing is downloaded at build time.
set -euo pipefail
PKGS=(build-essential cmake ninja-build pkg-config
      libglm-dev libopenimageio-dev openimageio-tools libopenexr-dev libtbb-dev
      libcli11-dev nlohmann-json3-dev libxsimd-dev libgtest-dev libgmock-dev libbenchmark-dev
      libtinyobjloader-dev libtinygltf-dev libdraco-dev
      libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri
      parallel)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
