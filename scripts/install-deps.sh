#!/usr/bin/env bash
# Installs every Debian package the build, tests and benchmarks need (idempotent,
# non-interactive), then the dashboard's npm packages when a package.json exists.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config ccache git clang-format
  clang-14 libclang-rt-14-dev
  libeigen3-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  liboctomap-dev
  cyclonedds-dev cyclonedds-tools
  libembree-dev
  libassimp-dev
  libopencv-dev
  libcpp-httplib-dev libboost-dev libssl-dev
  nlohmann-json3-dev
  libyaml-cpp-dev
  libspdlog-dev libfmt-dev
  libcli11-dev
  zlib1g-dev libzstd-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libpcl-dev
  libopen3d-dev
  nodejs chromium
  gnuplot-nox
  nftables iproute2 jq curl
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

# npm comes with NodeSource's nodejs but is a separate package in Debian's own archive.
command -v npm >/dev/null 2>&1 || dpkg-query -W -f='${Status}' npm 2>/dev/null | grep -q "install ok installed" || missing+=(npm)

if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  echo "install-deps: installing ${#missing[@]} Debian packages: ${missing[*]}"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all Debian packages present"
fi

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -f "$root/web_static/package.json" ]; then
  (cd "$root/web_static" && npm ci --no-audit --no-fund)
fi
