#!/usr/bin/env bash
# Configures and builds cfii into build/ (installing dependencies if missing,
# and CVODE from Debian's source with optimisation: scripts/build-sundials.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
scripts/build-sundials.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$(nproc)"
