#!/usr/bin/env bash
# Configures and builds cfii into build/ (installing dependencies if missing,
# and CVODE and muparser from Debian's sources: scripts/build-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
scripts/build-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$(nproc)"
