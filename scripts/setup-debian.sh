#!/usr/bin/env bash
# Installs what cfii needs to build and test on Debian 12 or 13, if it is
# missing: compiler, CMake, SUNDIALS (CVODE), libyaml, muparser, LAPACK,
# SuiteSparse (KLU), nettle, Check, Python 3 with venv, valgrind and man-db
# (tests), and the plot scripts' packages in .venv. Needs root (or sudo
# without a password) only when a Debian package is missing; without either,
# or on another system, it says what is missing and how to point the build at
# existing libraries, and exits 1. CFII_NO_APT=1 skips the packages.
set -euo pipefail
# What scripts/build.sh needs (Check: it builds the tests too), and what only
# the tests and the plot scripts need.
build_pkgs=(build-essential cmake pkg-config libsundials-dev libyaml-dev libmuparser-dev
            liblapack-dev libblas-dev libsuitesparse-dev nettle-dev check)
test_pkgs=(python3 python3-venv valgrind man-db strace)
pkgs=("${build_pkgs[@]}" "${test_pkgs[@]}")
top=$(cd "$(dirname "$0")/.." && pwd)

# help_without_apt FIRST: what to do where apt-get cannot be run; FIRST is
# the first way (have the packages installed), the other is pointing the
# build at libraries the user has.
help_without_apt() {
    cat >&2 <<MSG
cfii: either $1,
  or point the build at libraries you have and skip this step with
  CFII_NO_APT=1:
    - SUNDIALS 6 (6.2 or later) or 7 (CVODE): a cluster module or spack
      (-DSUNDIALS_DIR=PREFIX/lib/cmake/sundials), or scripts/build-deps.sh,
      which builds CVODE and muparser into .deps/ as an ordinary user, from
      Debian's sources through apt or from the upstream tarballs you give it
      (CFII_SUNDIALS_SRC=sundials-7.1.1.tar.gz CFII_MUPARSER_SRC=...);
    - muparser: -Dmuparser_DIR=PREFIX/lib/cmake/muparser, or .deps/ as above;
    - libyaml and nettle: found by pkg-config (PKG_CONFIG_PATH);
    - KLU (SuiteSparse, optional): CMAKE_PREFIX_PATH or -DKLU_DIR=;
    - LAPACK and BLAS: -DBLA_VENDOR= or CMAKE_PREFIX_PATH;
    - Check (the tests only): pkg-config, or -DBUILD_TESTING=OFF.
  For example, with the other libraries installed:
    CFII_NO_APT=1 scripts/build.sh        (CVODE and muparser into .deps/, then cfii)
  or, with a SUNDIALS of your own:
    cmake -S . -B build -DSUNDIALS_DIR=/path/to/sundials/lib/cmake/sundials
    cmake --build build -j 4 && (cd build && ctest -L quick)
  (README.md, "Installing and building elsewhere"; docs/solver.md, "Building elsewhere").
MSG
}

if [ "${CFII_NO_APT:-0}" = 1 ]; then
    echo "cfii: CFII_NO_APT=1: no Debian packages checked or installed"
elif ! command -v dpkg-query >/dev/null || ! command -v apt-get >/dev/null; then
    echo "cfii: this is not a Debian system (no dpkg-query or apt-get), so the packages cfii" \
        "needs cannot be checked or installed here" >&2
    help_without_apt "install the equivalents of ${build_pkgs[*]} (to build) and ${test_pkgs[*]} (to test) with this system's package manager"
    exit 1
else
    missing=()
    sudo=()
    for p in "${pkgs[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    if [ ${#missing[@]} -eq 0 ]; then
        echo "cfii: all build dependencies are installed"
    else
        if [ "$(id -u)" != 0 ]; then
            if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
                sudo=(sudo -n)
            else
                need=()
                for p in "${missing[@]}"; do
                    [[ " ${build_pkgs[*]} " == *" $p "* ]] && need+=("$p")
                done
                echo "cfii: missing Debian packages: ${missing[*]}; installing them needs root" \
                    "(or sudo without a password), and this is user $(id -un)" >&2
                if [ ${#need[@]} -gt 0 ]; then
                    help_without_apt "ask for them to be installed (apt-get install ${missing[*]})"
                    exit 1
                fi
                # The build can go on; the tests that need them say so.
                echo "cfii: they are needed only by the tests and the plot scripts; building without them" >&2
                missing=()
            fi
        fi
    fi
    if [ ${#missing[@]} -gt 0 ]; then
        echo "cfii: installing ${missing[*]}"
        export DEBIAN_FRONTEND=noninteractive
        "${sudo[@]}" apt-get update -qq
        "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
        echo "cfii: dependencies installed"
    fi
fi

# The plot scripts' Python packages, pinned in scripts/requirements.txt, in
# .venv at the top of the checkout (made again when the requirements change).
req="$top/scripts/requirements.txt"
stamp="$top/.venv/requirements.sha256"
want=$(sha256sum "$req" | cut -d' ' -f1)
if [ ! -x "$top/.venv/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "cfii: installing the plot scripts' packages into .venv"
    rm -rf "$top/.venv"
    py=python3
    [ -x /usr/bin/python3 ] && py=/usr/bin/python3 # Debian's, which python3-venv serves
    if "$py" -m venv "$top/.venv" &&
        "$top/.venv/bin/pip" install -q --disable-pip-version-check -r "$req"; then
        echo "$want" >"$stamp"
    else
        # Not needed to build: the plot scripts and their test need it.
        rm -rf "$top/.venv"
        echo "cfii: could not make .venv with the plot scripts' packages (python3 -m venv, pip):" \
            "the plots test will fail, the rest works" >&2
    fi
fi
