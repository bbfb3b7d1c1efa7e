#!/usr/bin/env bash
# Builds two of cfii's libraries from Debian's own source packages, into
# .deps/ (static, position-independent): CVODE from SUNDIALS 6.4.1 with
# optimisation (.deps/sundials), and muparser 2.3.3 (.deps/muparser).
#
# Why CVODE: Debian 12's binary libsundials is compiled without optimisation
# (its functions keep every local on the stack), which makes CVODE's vector
# and matrix operations several times slower than they should be; Example 1
# runs in about 42 ms instead of 70 (docs/solver.md).
# Why muparser: Debian ships it only as a shared library built with OpenMP,
# and with it come libstdc++ and libgomp, whose symbol relocations are most
# of the dynamic linker's work at every start; with the static archive cfii
# links libstdc++ statically too, and a run starts about 1 ms sooner
# (docs/solver.md).
# cfii builds against either: CMakeLists.txt prefers .deps/ when it is there
# and otherwise uses the system's libsundials-dev and libmuparser-dev.
#
# The sources come through apt from the Debian archive the machine already
# uses (signed indices), with a private source list, so the system's apt
# configuration is not touched. Needs cmake and C and C++ compilers. When a
# source cannot be fetched, the system's library is used.
#
# SIMD: like GROMACS (GMX_SIMD=AUTO), the build uses what this machine has:
# on an x86-64 with AVX2 and FMA it is compiled for x86-64-v3, which makes
# the dense LU, its solves and the vector operations about a third shorter
# (docs/solver.md), and such a build does not run on older processors. Set
# CFII_MARCH to choose: CFII_MARCH=x86-64 (any x86-64, e.g. for a cluster
# whose nodes are older than the machine that builds), or another -march
# value. Not AVX-512 (-march=native here): valgrind 3.19 cannot run it.
#   scripts/build-deps.sh [--fuzz]
set -euo pipefail
case "${1:-}" in
"" | --fuzz) ;;
*)
    echo "cfii: build-deps.sh: unknown argument '$1' (usage: scripts/build-deps.sh [--fuzz])" >&2
    exit 2
    ;;
esac
top=$(cd "$(dirname "$0")/.." && pwd)
march=${CFII_MARCH:-auto}
if [ "$march" = auto ]; then
    march=
    flags=" $(grep -m 1 '^flags' /proc/cpuinfo 2>/dev/null || true) "
    if [ "$(uname -m)" = x86_64 ]; then
        march=x86-64-v3
        for f in avx avx2 bmi1 bmi2 f16c fma abm movbe xsave; do
            [[ "$flags" == *" $f "* ]] || march=
        done
    fi
fi
if [ -n "$march" ] && ! echo 'int main(void) { return 0; }' |
    "${CC:-cc}" -march="$march" -x c - -o /dev/null 2>/dev/null; then
    echo "cfii: CFII_MARCH=$march: the C compiler (${CC:-cc}) does not accept -march=$march" \
        "(try x86-64, x86-64-v2, x86-64-v3 or native)" >&2
    exit 2
fi
stamp="march=${march:-default}"
opt="-O3 -DNDEBUG${march:+ -march=$march}"

# up_to_date NAME: whether .deps/NAME exists, built for this target (else
# removes a build for another target).
up_to_date() {
    local prefix="$top/.deps/$1"
    [ -f "$prefix/cfii-build" ] || return 1
    [ "$(cat "$prefix/cfii-build")" = "$stamp" ] && return 0
    echo "cfii: .deps/$1 was built for another target; building it for $stamp"
    rm -rf "$prefix"
    return 1
}

# fetch WORK PACKAGE=VERSION: downloads the Debian source package into WORK.
fetch() {
    local work=$1 pkg=$2
    rm -rf "$work"
    mkdir -p "$work/lists/partial" "$work/parts"
    # The Debian archive and keyring of this machine's own apt sources.
    local uri
    uri=$(sed -n 's/^URIs: *//p' /etc/apt/sources.list.d/*.sources 2>/dev/null | grep -v security | head -n 1 || true)
    [ -n "$uri" ] || uri=$(sed -n 's/^deb \(\[[^]]*\] \)\{0,1\}\(http[^ ]*\) .*/\2/p' /etc/apt/sources.list 2>/dev/null | grep -v security | head -n 1 || true)
    [ -n "$uri" ] || uri=http://deb.debian.org/debian
    cat >"$work/parts/src.sources" <<SRC
Types: deb-src
URIs: $uri
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
    local opts=(-o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$work/parts"
                -o "Dir::State::Lists=$work/lists" -o Debug::NoLocking=1)
    echo "cfii: fetching Debian's source of $pkg from $uri"
    apt-get "${opts[@]}" update -qq >/dev/null &&
        (cd "$work" && apt-get "${opts[@]}" source --download-only -qq "$pkg" >/dev/null 2>&1)
}

# build NAME SRC_DIR CMAKE_ARGS...: configures, builds and installs into
# .deps/NAME, and records the target.
build() {
    local name=$1 src=$2 work=$3
    shift 3
    local prefix="$top/.deps/$name"
    failed() {
        echo "cfii: building $name failed; the log is $work/build.log" >&2
        exit 1
    }
    cmake -S "$src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix" \
        -DBUILD_SHARED_LIBS=OFF -DCMAKE_POSITION_INDEPENDENT_CODE=ON "$@" >"$work/build.log" 2>&1 ||
        failed
    cmake --build "$work/build" -j"$(nproc)" >>"$work/build.log" 2>&1 || failed
    cmake --install "$work/build" >>"$work/build.log" 2>&1 || failed
    echo "$stamp" >"$prefix/cfii-build"
    rm -rf "$work"
    echo "cfii: $name built"
}

if ! up_to_date sundials; then
    work="$top/.deps/sundials-src"
    if fetch "$work" sundials=6.4.1+dfsg1-3; then
        tar -C "$work" -xf "$work"/sundials_6.4.1+dfsg1.orig.tar.xz
        src=$(find "$work" -maxdepth 1 -type d -name 'sundials-6.4.1*' | head -n 1)
        echo "cfii: building CVODE with optimisation ($stamp) into .deps/sundials"
        build sundials "$src" "$work" \
            -DBUILD_CVODE=ON -DBUILD_ARKODE=OFF -DBUILD_CVODES=OFF -DBUILD_IDA=OFF \
            -DBUILD_IDAS=OFF -DBUILD_KINSOL=OFF -DBUILD_STATIC_LIBS=ON -DEXAMPLES_ENABLE_C=OFF \
            -DEXAMPLES_INSTALL=OFF -DBUILD_FORTRAN_MODULE_INTERFACE=OFF \
            -DCMAKE_C_FLAGS_RELEASE="$opt"
    else
        echo "cfii: could not fetch the SUNDIALS source; the system's libsundials will be used" >&2
        rm -rf "$work"
    fi
fi

# muparser_from_source NAME WHAT CMAKE_ARGS...: muparser 2.3.3 from Debian's
# source into .deps/NAME, unless it is there for this target.
muparser_from_source() {
    local name=$1 what=$2
    shift 2
    up_to_date "$name" && return 0
    local work="$top/.deps/$name-src"
    if fetch "$work" muparser=2.3.3-0.1; then
        tar -C "$work" -xf "$work"/muparser_2.3.3.orig.tar.gz
        local src
        src=$(find "$work" -maxdepth 1 -type d -name 'muparser-2.3.3*' | head -n 1)
        echo "cfii: building muparser ($what) into .deps/$name"
        build "$name" "$src" "$work" -DENABLE_OPENMP=OFF -DENABLE_SAMPLES=OFF "$@"
    else
        echo "cfii: could not fetch the muparser source; $what: not built" >&2
        rm -rf "$work"
    fi
}

# Without it the system's libmuparser is used.
muparser_from_source muparser "$stamp, static, without OpenMP" -DCMAKE_CXX_FLAGS_RELEASE="$opt"

# --fuzz: muparser once more, compiled with clang under AddressSanitizer
# (.deps/muparser-asan) for scripts/fuzz.sh, so that the fuzzers also see
# memory errors inside muparser: its mupGetErrorMsg writes past its 2048-byte
# buffer for a long expression, which an uninstrumented build lets corrupt
# memory unseen until a crash at exit. Without it the fuzzers use the other.
if [ "${1:-}" = --fuzz ]; then
    stamp="asan"
    muparser_from_source muparser-asan "AddressSanitizer" -DCMAKE_C_COMPILER=clang \
        -DCMAKE_CXX_COMPILER=clang++ \
        -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g -fno-omit-frame-pointer -fsanitize=address,fuzzer-no-link"
fi
