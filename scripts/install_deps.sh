#!/usr/bin/env bash
# Installs the Debian packages form needs (run as root, or with sudo available).
set -euo pipefail
PKGS=(build-essential cmake pkg-config
      libeigen3-dev libtbb-dev robin-map-dev
      libgtest-dev libgmock-dev libbenchmark-dev
      libyaml-cpp-dev libcli11-dev libfmt-dev
      liblz4-dev libzstd-dev libbz2-dev libsqlite3-dev libpcap-dev nlohmann-json3-dev
      pybind11-dev python3-dev python3-numpy python3-pytest
      chromium)  # headless browser for the `form report` page test
missing=()
for p in "${PKGS[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install_deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
