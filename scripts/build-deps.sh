#!/usr/bin/env bash
# Builds two of cfii's libraries from source, into .deps/ (static,
# position-independent): CVODE with optimisation, from SUNDIALS 6.4.1
# (Debian 12's version) or 7.1.1 (Debian 13's), and muparser 2.3.3
# (.deps/muparser). Works as an ordinary user: nothing outside the checkout
# is written.
#
# Why CVODE: Debian's binary libsundials is compiled without optimisation
# (its functions keep every local on the stack), which makes CVODE's vector
# and matrix operations several times slower than they should be; Example 1
# runs in about 42 ms instead of 70 (docs/solver.md).
# Why muparser: Debian ships it only as a shared library built with OpenMP,
# and with it come libstdc++ and libgomp, whose symbol relocations are most
# of the dynamic linker's work at every start; with the static archive cfii
# links libstdc++ statically too, and a run starts about 1 ms sooner
# (docs/solver.md).
# cfii builds against either: CMakeLists.txt prefers .deps/ when it is there
# and otherwise uses the system's (or the one -DSUNDIALS_DIR names).
#
# Which SUNDIALS: without --sundials, the version of this machine's Debian
# release (6 on Debian 12, 7 on Debian 13 and later), into
# .deps/sundials-VERSION, and .deps/sundials (the one CMakeLists.txt takes by
# default) points at it. Each version asked for with --sundials is built
# into .deps/sundials-VERSION too, and used with
# -DSUNDIALS_DIR=.deps/sundials-VERSION/lib/cmake/sundials (test.sh runs the
# suite against both).
#
# Where the sources come from: Debian's source packages, through apt from the
# Debian archive the machine already uses (signed indices), with a private
# source list and state in .deps/, so the system's apt configuration is not
# touched and no root is needed. Elsewhere (no apt, or no archive), a tarball
# of the upstream release you downloaded yourself:
#   CFII_SUNDIALS_SRC=/path/sundials-7.1.1.tar.gz   (github.com/LLNL/sundials releases)
#   CFII_MUPARSER_SRC=/path/muparser-2.3.3.tar.gz   (github.com/beltoforion/muparser releases)
# When neither works, the system's library is used. Needs cmake and C and
# C++ compilers.
#
# SIMD: like GROMACS (GMX_SIMD=AUTO), the build uses what this machine has:
# on an x86-64 with AVX2 and FMA it is compiled for x86-64-v3, which makes
# the dense LU, its solves and the vector operations about a third shorter
# (docs/solver.md), and such a build does not run on older processors. Set
# CFII_MARCH to choose: CFII_MARCH=x86-64 (any x86-64, e.g. for a cluster
# whose nodes are older than the machine that builds), or another -march
# value. Not AVX-512 (-march=native here): valgrind 3.19 cannot run it.
#   scripts/build-deps.sh [--sundials 6|7]... [--fuzz]
set -euo pipefail
usage() {
    echo "cfii: build-deps.sh: $1 (usage: scripts/build-deps.sh [--sundials 6|7]... [--fuzz])" >&2
    exit 2
}
versions=()
fuzz=0
explicit=0
while [ $# -gt 0 ]; do
    case "$1" in
    --fuzz) fuzz=1 ;;
    --sundials)
        [ $# -ge 2 ] || usage "--sundials needs a version"
        case "$2" in
        6 | 6.4.1) versions+=(6.4.1) explicit=1 ;;
        7 | 7.1.1) versions+=(7.1.1) explicit=1 ;;
        *) usage "unknown SUNDIALS version '$2' (6 or 7)" ;;
        esac
        shift
        ;;
    *) usage "unknown argument '$1'" ;;
    esac
    shift
done
if [ ${#versions[@]} -eq 0 ]; then
    codename=$(. /etc/os-release 2>/dev/null && echo "${VERSION_CODENAME:-}")
    case "$codename" in
    bookworm | bullseye | buster) versions=(6.4.1) ;;
    *) versions=(7.1.1) ;;
    esac
fi
for t in CFII_SUNDIALS_SRC CFII_MUPARSER_SRC; do
    [ -z "${!t:-}" ] || [ -r "${!t}" ] || usage "$t=${!t}: no such file"
done
# A SUNDIALS tarball is the version its name says, and one being built.
if [ -n "${CFII_SUNDIALS_SRC:-}" ]; then
    tv=$(basename "$CFII_SUNDIALS_SRC" | grep -o -E '6\.4\.1|7\.1\.1' | head -n 1 || true)
    [ -n "$tv" ] || usage "CFII_SUNDIALS_SRC=$CFII_SUNDIALS_SRC: which version is it? its name must say 6.4.1 or 7.1.1, as the upstream release's does"
    [[ " ${versions[*]} " == *" $tv "* ]] ||
        usage "CFII_SUNDIALS_SRC is SUNDIALS $tv, but ${versions[*]} is being built: add --sundials ${tv%%.*}"
fi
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

# fetch WORK SUITE PACKAGE=VERSION: downloads the Debian source package of
# that suite (bookworm, trixie) into WORK.
fetch() {
    local work=$1 suite=$2 pkg=$3
    rm -rf "$work"
    command -v apt-get >/dev/null || return 1
    mkdir -p "$work/lists/partial" "$work/parts" "$work/cache/archives/partial"
    # The Debian archive and keyring of this machine's own apt sources.
    local uri keyring=/usr/share/keyrings/debian-archive-keyring.gpg
    [ -r "$keyring" ] || return 1
    uri=$("$top/scripts/debian-archive.sh")
    cat >"$work/parts/src.sources" <<SRC
Types: deb-src
URIs: $uri
Suites: $suite
Components: main
Signed-By: $keyring
SRC
    local opts=(-o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$work/parts"
                -o "Dir::State::Lists=$work/lists" -o "Dir::Cache=$work/cache"
                -o Debug::NoLocking=1)
    echo "cfii: fetching Debian's source of $pkg ($suite) from $uri" >&2
    apt-get "${opts[@]}" update -qq >/dev/null 2>&1 || return 1
    # The revision named, else the suite's current one (a point release
    # replaces a revision; its upstream tarball stays the same).
    (cd "$work" && apt-get "${opts[@]}" source --download-only -qq "$pkg" >/dev/null 2>&1) ||
        (cd "$work" && apt-get "${opts[@]}" source --download-only -qq "${pkg%%=*}" >/dev/null 2>&1)
}

# unpack WORK ARCHIVE NAME: unpacks ARCHIVE in WORK and prints the folder it
# made (the one whose name starts with NAME).
unpack() {
    tar -C "$1" -xf "$2" && find "$1" -mindepth 1 -maxdepth 1 -type d -name "$3*" | head -n 1
}

# source_of WORK ENV_TARBALL SUITE PACKAGE=VERSION ORIG NAME: the unpacked
# source folder, from the tarball the variable ENV_TARBALL names, else from
# Debian's source package (ORIG: its upstream tarball). Status 1: no source
# to be had; 3: the tarball given is not one.
source_of() {
    local work=$1 tarball=${!2:-} suite=$3 pkg=$4 orig=$5 name=$6
    if [ -n "$tarball" ]; then
        rm -rf "$work"
        mkdir -p "$work"
        local dir
        dir=$(unpack "$work" "$tarball" "$name") && [ -n "$dir" ] || {
            echo "cfii: $2=$tarball: not a tarball with a $name* folder" >&2
            rm -rf "$work"
            return 3
        }
        echo "$dir"
    elif fetch "$work" "$suite" "$pkg"; then
        unpack "$work" "$work/$orig" "$name"
    else
        return 1
    fi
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

# SUNDIALS: VERSION, Debian's suite that has it, and its upstream tarball.
for v in "${versions[@]}"; do
    name=sundials-$v
    if [ "$v" = 6.4.1 ]; then suite=bookworm deb=6.4.1+dfsg1-3; else suite=trixie deb=7.1.1+dfsg1-10; fi
    if up_to_date "$name"; then
        echo "cfii: .deps/$name is up to date ($stamp)"
        continue
    fi
    work="$top/.deps/$name-src"
    # A tarball given for another version is not this one's.
    tvar=CFII_SUNDIALS_SRC
    [[ "${CFII_SUNDIALS_SRC:-}" == *"$v"* ]] || tvar=CFII_NO_TARBALL
    rc=0
    src=$(source_of "$work" $tvar $suite sundials=$deb "sundials_$v+dfsg1.orig.tar.xz" "sundials-$v") ||
        rc=$?
    [ "$rc" != 3 ] || exit 1
    if [ "$rc" = 0 ] && [ -n "$src" ]; then
        echo "cfii: building CVODE $v with optimisation ($stamp) into .deps/$name"
        build "$name" "$src" "$work" \
            -DBUILD_CVODE=ON -DBUILD_ARKODE=OFF -DBUILD_CVODES=OFF -DBUILD_IDA=OFF \
            -DBUILD_IDAS=OFF -DBUILD_KINSOL=OFF -DBUILD_STATIC_LIBS=ON -DEXAMPLES_ENABLE_C=OFF \
            -DEXAMPLES_INSTALL=OFF -DBUILD_FORTRAN_MODULE_INTERFACE=OFF \
            -DCMAKE_C_FLAGS_RELEASE="$opt"
    else
        echo "cfii: could not fetch the source of SUNDIALS $v (no apt, or no Debian archive:" \
            "set CFII_SUNDIALS_SRC to a sundials-$v tarball); the system's libsundials will be used" >&2
        rm -rf "$work"
    fi
done
# .deps/sundials: this release's version, or the first asked for when there
# is none yet.
if [ -f "$top/.deps/sundials-${versions[0]}/cfii-build" ] &&
    { [ "$explicit" = 0 ] || [ ! -e "$top/.deps/sundials" ]; }; then
    rm -rf "$top/.deps/sundials"
    ln -s "sundials-${versions[0]}" "$top/.deps/sundials"
fi

# muparser_from_source NAME WHAT CMAKE_ARGS...: muparser 2.3.3 from Debian's
# source into .deps/NAME, unless it is there for this target.
muparser_from_source() {
    local name=$1 what=$2
    shift 2
    if up_to_date "$name"; then
        echo "cfii: .deps/$name is up to date ($stamp)"
        return 0
    fi
    local work="$top/.deps/$name-src" src
    local rc=0
    src=$(source_of "$work" CFII_MUPARSER_SRC bookworm muparser=2.3.3-0.1 \
        muparser_2.3.3.orig.tar.gz muparser-) || rc=$?
    [ "$rc" != 3 ] || exit 1
    if [ "$rc" = 0 ] && [ -n "$src" ]; then
        echo "cfii: building muparser ($what) into .deps/$name"
        build "$name" "$src" "$work" -DENABLE_OPENMP=OFF -DENABLE_SAMPLES=OFF "$@"
    else
        echo "cfii: could not fetch the muparser source (no apt, or no Debian archive:" \
            "set CFII_MUPARSER_SRC to a muparser tarball); $what: not built" >&2
        rm -rf "$work"
    fi
}

# Without it the system's libmuparser is used.
muparser_from_source muparser "$stamp, static, without OpenMP" -DCMAKE_CXX_FLAGS_RELEASE="$opt"

# --fuzz: muparser once more, compiled with clang under AddressSanitizer
# (.deps/muparser-asan) for dev/fuzz.sh, so that the fuzzers also see
# memory errors inside muparser: its mupGetErrorMsg writes past its 2048-byte
# buffer for a long expression, which an uninstrumented build lets corrupt
# memory unseen until a crash at exit. Without it the fuzzers use the other.
if [ "$fuzz" = 1 ]; then
    stamp="asan"
    muparser_from_source muparser-asan "AddressSanitizer" -DCMAKE_C_COMPILER=clang \
        -DCMAKE_CXX_COMPILER=clang++ \
        -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g -fno-omit-frame-pointer -fsanitize=address,fuzzer-no-link"
fi
