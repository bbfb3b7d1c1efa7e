#!/usr/bin/env bash
# Builds cfii and runs every test (ctest), installing dependencies if missing.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
cd build
ctest --output-on-failure
