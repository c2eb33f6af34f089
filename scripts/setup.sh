#!/usr/bin/env bash
# One command: install the Debian packages, build form, and run the built-in demo
# (a simulated sequence with ground truth; nothing to download).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install_deps.sh
./scripts/build.sh
./python/link_package.sh build   # makes `import form` work from anywhere
./build/bin/form demo "$@"
