#!/usr/bin/env bash
# The quick start: installs what is missing, builds, and runs the paper's
# Example 1, writing out/example1.csv and out/example1.json.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
mkdir -p out
./build/cfii run scenarios/example1.yaml -o out/example1.csv --summary out/example1.json
echo "cfii: CSV in out/example1.csv, summary in out/example1.json"
