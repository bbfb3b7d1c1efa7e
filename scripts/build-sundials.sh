#!/usr/bin/env bash
# Builds CVODE from Debian's own source package of SUNDIALS 6.4.1 with
# optimisation, into .deps/sundials (static, position-independent).
#
# Why: Debian 12's binary libsundials is compiled without optimisation (its
# functions keep every local on the stack), which makes CVODE's vector and
# matrix operations several times slower than they should be; Example 1 runs
# in about 42 ms instead of 70 (docs/solver.md). cfii builds against either:
# CMakeLists.txt prefers .deps/sundials when it exists and otherwise uses the
# system's libsundials-dev.
#
# The source comes through apt from the Debian archive the machine already
# uses (signed indices), with a private source list, so the system's apt
# configuration is not touched. Needs cmake and a C compiler.
#
# SIMD: like GROMACS (GMX_SIMD=AUTO), the build uses what this machine has:
# on an x86-64 with AVX2 and FMA it is compiled for x86-64-v3, which makes
# the dense LU, its solves and the vector operations about a third shorter
# (docs/solver.md), and such a build does not run on older processors. Set
# CFII_MARCH to choose: CFII_MARCH=x86-64 (any x86-64, e.g. for a cluster
# whose nodes are older than the machine that builds), or another -march
# value. Not AVX-512 (-march=native here): valgrind 3.19 cannot run it.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
prefix="$top/.deps/sundials"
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
if [ -f "$prefix/lib/cmake/sundials/SUNDIALSConfig.cmake" ]; then
    [ "$(cat "$prefix/cfii-build" 2>/dev/null)" = "$stamp" ] && exit 0
    echo "cfii: .deps/sundials was built for another target; building it for $stamp"
    rm -rf "$prefix"
fi
work="$top/.deps/sundials-src"
rm -rf "$work"
mkdir -p "$work/lists/partial" "$work/parts"
# The Debian archive and keyring of this machine's own apt sources.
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
opts=(-o Dir::Etc::SourceList=/dev/null -o "Dir::Etc::SourceParts=$work/parts"
      -o "Dir::State::Lists=$work/lists" -o Debug::NoLocking=1)
echo "cfii: fetching Debian's SUNDIALS 6.4.1 source from $uri"
apt-get "${opts[@]}" update -qq >/dev/null
(cd "$work" && apt-get "${opts[@]}" source --download-only -qq sundials=6.4.1+dfsg1-3 >/dev/null 2>&1) || {
    echo "cfii: could not fetch the SUNDIALS source; the system's libsundials will be used" >&2
    exit 0
}
tar -C "$work" -xf "$work"/sundials_6.4.1+dfsg1.orig.tar.xz
src=$(find "$work" -maxdepth 1 -type d -name 'sundials-6.4.1*' | head -n 1)
echo "cfii: building CVODE with optimisation ($stamp) into .deps/sundials"
failed() {
    echo "cfii: building CVODE failed; the log is $work/build.log" >&2
    exit 1
}
cmake -S "$src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix" \
    -DBUILD_CVODE=ON -DBUILD_ARKODE=OFF -DBUILD_CVODES=OFF -DBUILD_IDA=OFF -DBUILD_IDAS=OFF \
    -DBUILD_KINSOL=OFF -DBUILD_SHARED_LIBS=OFF -DBUILD_STATIC_LIBS=ON -DEXAMPLES_ENABLE_C=OFF \
    -DEXAMPLES_INSTALL=OFF -DBUILD_FORTRAN_MODULE_INTERFACE=OFF \
    -DCMAKE_POSITION_INDEPENDENT_CODE=ON \
    -DCMAKE_C_FLAGS_RELEASE="-O3 -DNDEBUG${march:+ -march=$march}" >"$work/build.log" 2>&1 || failed
cmake --build "$work/build" -j"$(nproc)" >>"$work/build.log" 2>&1 || failed
cmake --install "$work/build" >>"$work/build.log" 2>&1 || failed
echo "$stamp" >"$prefix/cfii-build"
rm -rf "$work"
echo "cfii: CVODE built"
