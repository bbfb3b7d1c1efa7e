#!/usr/bin/env bash
# Fuzzes the scenario loader (with expression compilation and one evaluation
# of the closed loop) and the expression compiler with libFuzzer, for SECONDS
# in all (default 60), split between the two targets. The seed corpus is
# every scenario in scenarios/ and tests/data/ (the bad ones too). A crash, a
# hang or a sanitizer report stops it with a non-zero status; the input is in
# build-fuzz/artifacts/: add it to tests/data/bad/ as a regression file and fix
# the cause. muparser is linked compiled under AddressSanitizer too
# (scripts/build-deps.sh --fuzz), so that memory errors inside it show.
#   dev/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
scripts/setup-debian.sh >/dev/null
if ! command -v clang >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
    echo "cfii: installing clang and its fuzzer runtime"
    sudo=""
    [ "$(id -u)" = 0 ] || sudo=sudo
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev >/dev/null
fi
scripts/build-deps.sh --fuzz
# muparser under AddressSanitizer too when build-deps.sh could build it.
mup=()
[ -f .deps/muparser-asan/lib/cmake/muparser/muparserConfig.cmake ] &&
    mup=(-Dmuparser_DIR="$PWD/.deps/muparser-asan/lib/cmake/muparser")
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCFII_FUZZ=ON \
    -DBUILD_TESTING=OFF "${mup[@]}" >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target fuzz_scenario fuzz_expr >/dev/null
corpus=build-fuzz/corpus
mkdir -p "$corpus/scenario" "$corpus/expr" build-fuzz/artifacts
cp scenarios/*.yaml tests/data/*.yaml tests/data/bad/*.yaml "$corpus/scenario/"
# Expression seeds: every quoted expression of the scenarios.
grep -ho '"[^"]*"' scenarios/*.yaml tests/data/*.yaml | tr -d '"' | sort -u |
    awk '{ f = sprintf("'"$corpus"'/expr/seed%04d", NR); printf "%s", $0 > f; close(f) }'
half=$((secs / 2))
[ "$half" -ge 1 ] || half=1
status=0
for target in scenario expr; do
    echo "cfii: fuzzing $target for $half s"
    ASAN_OPTIONS=detect_leaks=1 ./build-fuzz/fuzz_"$target" "$corpus/$target" \
        -max_total_time="$half" -timeout=10 -rss_limit_mb=4096 -max_len=65536 \
        -artifact_prefix=build-fuzz/artifacts/"$target"- -print_final_stats=1 \
        >build-fuzz/"$target".log 2>&1 || status=$?
    grep -E "^stat::number_of_executed_units|^stat::new_units_added" build-fuzz/"$target".log | tr '\n' ' '
    echo
    if [ "$status" != 0 ]; then
        echo "cfii: fuzzing $target found a problem (see build-fuzz/$target.log):" >&2
        grep -E "ERROR|SUMMARY|Test unit written" build-fuzz/"$target".log >&2 || true
        exit 1
    fi
done
echo "cfii: fuzzing found nothing in $secs s"
