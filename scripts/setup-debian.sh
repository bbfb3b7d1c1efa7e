#!/usr/bin/env bash
# Installs what cfii needs to build and test on Debian 12, if it is missing:
# compiler, CMake, SUNDIALS (CVODE), libyaml, muparser, LAPACK, nettle, Check,
# and Python 3 for the end-to-end test. Needs root (or sudo) only when
# something is missing.
set -euo pipefail
pkgs=(build-essential cmake pkg-config libsundials-dev libyaml-dev libmuparser-dev
      liblapack-dev nettle-dev check python3)
missing=()
for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
    echo "cfii: all build dependencies are installed"
    exit 0
fi
echo "cfii: installing ${missing[*]}"
sudo=""
[ "$(id -u)" = 0 ] || sudo=sudo
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "cfii: dependencies installed"
