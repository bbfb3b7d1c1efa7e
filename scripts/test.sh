#!/usr/bin/env bash
# Builds cfii and runs every test (ctest), installing dependencies if missing
# (scripts/build.sh):
#  - build/: against the optimised CVODE of this Debian release's SUNDIALS
#    (6.4.1 on Debian 12, 7.1.1 on Debian 13) and the static muparser, both
#    from Debian's sources (scripts/build-deps.sh): every test;
#  - build-sundials6/ or build-sundials7/: against the other major version,
#    built the same way, with the test that both give the same results
#    (sundials_agree);
#  - build-system/: against Debian's own libsundials-dev and libmuparser-dev,
#    which cfii must keep building and working with;
#  - build-asan/: under AddressSanitizer and UndefinedBehaviorSanitizer.
# The last three leave out the tests that do not touch what they change
# (valgrind, SLURM, Grid Engine and plots; under the sanitizers valgrind,
# SLURM, Grid Engine and the installation),
# and build-system/ the scenario loader's walk over every value (values), a
# few hundred short runs of `cfii check`: Debian 13's libsundials links
# OpenMPI, whose loading makes each start 0.15 s.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
(cd build && ctest --output-on-failure)

# The other SUNDIALS major version.
have=$(./build/cfii --version | sed -n 's/.*(SUNDIALS \([0-9]*\)\..*/\1/p')
other=7
[ "$have" = 7 ] && other=6
# A tarball given for this version (CFII_SUNDIALS_SRC) is not the other's.
[[ "$(basename "${CFII_SUNDIALS_SRC:-}")" == *"$other".* ]] || unset CFII_SUNDIALS_SRC
scripts/build-deps.sh --sundials "$other"
odir=$(find "$PWD/.deps" -maxdepth 1 -name "sundials-$other.*" -type d | head -n 1)
[ -n "$odir" ] || { echo "cfii: test.sh: no SUNDIALS $other in .deps" >&2; exit 1; }
echo "cfii: the same tests against SUNDIALS ${odir##*-}"
cmake -S . -B "build-sundials$other" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSUNDIALS_DIR="$odir/lib/cmake/sundials" -DCFII_COMPARE_WITH="$PWD/build/cfii" >/dev/null
cmake --build "build-sundials$other" -j"$(nproc)" >/dev/null
(cd "build-sundials$other" && ctest --output-on-failure -E "^(valgrind|slurm|gridengine|plots)$")

echo "cfii: the same tests against the system's SUNDIALS and muparser"
multiarch=$(gcc -print-multiarch 2>/dev/null || echo x86_64-linux-gnu)
cmake -S . -B build-system -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSUNDIALS_DIR="/usr/lib/$multiarch/cmake/sundials" \
    -Dmuparser_DIR="/usr/lib/$multiarch/cmake/muparser" >/dev/null
cmake --build build-system -j"$(nproc)" >/dev/null
(cd build-system && ctest --output-on-failure -E "^(valgrind|slurm|gridengine|plots|values)$")

echo "cfii: the tests under AddressSanitizer and UndefinedBehaviorSanitizer"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCFII_SANITIZE=ON >/dev/null
cmake --build build-asan -j"$(nproc)" >/dev/null
cd build-asan
ctest --output-on-failure -E "^(valgrind|slurm|gridengine|install)$"
