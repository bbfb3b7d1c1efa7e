#!/usr/bin/env bash
# Builds cfii and runs every test (ctest), installing dependencies if missing:
# once with the optimised CVODE that scripts/build.sh uses (build/), once
# under AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/, without
# valgrind and SLURM), and once more against Debian's own libsundials-dev and
# libmuparser-dev (build-system/), which cfii must keep building and working
# with (there the tests that do not touch them differently, valgrind, SLURM
# and the plots, are not repeated).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
(cd build && ctest --output-on-failure)
echo "cfii: the same tests against the system's SUNDIALS and muparser"
cmake -S . -B build-system -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSUNDIALS_DIR=/usr/lib/x86_64-linux-gnu/cmake/sundials \
    -Dmuparser_DIR=/usr/lib/x86_64-linux-gnu/cmake/muparser >/dev/null
cmake --build build-system -j"$(nproc)" >/dev/null
(cd build-system && ctest --output-on-failure -E "^(valgrind|slurm|plots)$")
echo "cfii: the tests under AddressSanitizer and UndefinedBehaviorSanitizer"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCFII_SANITIZE=ON >/dev/null
cmake --build build-asan -j"$(nproc)" >/dev/null
cd build-asan
ctest --output-on-failure -E "^(valgrind|slurm)$"
