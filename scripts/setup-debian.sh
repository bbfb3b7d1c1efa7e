#!/usr/bin/env bash
# Installs what cfii needs to build and test on Debian 12, if it is missing:
# compiler, CMake, SUNDIALS (CVODE), libyaml, muparser, LAPACK, SuiteSparse
# (KLU), nettle, Check, Python 3 with venv, and the plot scripts' packages in
# .venv. Needs root (or sudo) only when a Debian package is missing.
set -euo pipefail
pkgs=(build-essential cmake pkg-config libsundials-dev libyaml-dev libmuparser-dev
      liblapack-dev libblas-dev libsuitesparse-dev nettle-dev check python3 python3-venv valgrind)
missing=()
for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
    echo "cfii: all build dependencies are installed"
else
    echo "cfii: installing ${missing[*]}"
    sudo=""
    [ "$(id -u)" = 0 ] || sudo=sudo
    export DEBIAN_FRONTEND=noninteractive
    $sudo apt-get update -qq
    $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
    echo "cfii: dependencies installed"
fi

# The plot scripts' Python packages, pinned in scripts/requirements.txt, in
# .venv at the top of the checkout (made again when the requirements change).
top=$(cd "$(dirname "$0")/.." && pwd)
req="$top/scripts/requirements.txt"
stamp="$top/.venv/requirements.sha256"
want=$(sha256sum "$req" | cut -d' ' -f1)
if [ ! -x "$top/.venv/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "cfii: installing the plot scripts' packages into .venv"
    rm -rf "$top/.venv"
    /usr/bin/python3 -m venv "$top/.venv"
    "$top/.venv/bin/pip" install -q --disable-pip-version-check -r "$req"
    echo "$want" >"$stamp"
fi
