#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test through CTest. Tests that need
# ../shared (real sensor data) skip when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install_deps.sh
./scripts/build.sh
ctest --test-dir build --output-on-failure -j "${JOBS:-$(nproc)}" "$@"
