#!/usr/bin/env bash
# Prints the Debian archive this machine's apt sources use (deb822 .sources
# files first, then the one-line sources.list of a debootstrap system),
# leaving out the security archive; http://deb.debian.org/debian when there
# is none. Used by build-deps.sh and dev/test-fresh.sh.
set -euo pipefail
uri=$(sed -n 's/^URIs: *//p' /etc/apt/sources.list.d/*.sources 2>/dev/null |
    grep -v security | grep debian | head -n 1 || true)
[ -n "$uri" ] || uri=$(sed -n 's/^deb \(\[[^]]*\] \)\{0,1\}\(http[^ ]*\) .*/\2/p' /etc/apt/sources.list 2>/dev/null |
    grep -v security | grep debian | head -n 1 || true)
echo "${uri:-http://deb.debian.org/debian}"
