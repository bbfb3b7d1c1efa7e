#!/usr/bin/env bash
# The README's two commands on a fresh Debian system: builds a minbase root
# of the suite with debootstrap (bookworm = Debian 12, trixie = Debian 13),
# clones this repository's committed HEAD into it, and runs
# scripts/quickstart.sh and then scripts/test.sh there as root, printing the
# time of each. The host's extra CA certificates, pip configuration and
# proxy settings are copied in, so that downloads work behind a proxy with
# its own certificate authority. Needs root (debootstrap, chroot, mounts)
# and about 3 GB in TMPDIR (default /var/tmp); the root is removed at the
# end unless --keep is given.
#   dev/test-fresh.sh bookworm|trixie [--keep]
set -euo pipefail
usage() {
    echo "cfii: test-fresh.sh: $1 (usage: dev/test-fresh.sh bookworm|trixie [--keep])" >&2
    exit 2
}
[ $# -ge 1 ] || usage "which Debian suite?"
suite=$1
case "$suite" in
bookworm | trixie) ;;
*) usage "unknown suite '$suite'" ;;
esac
[ $# -le 2 ] || usage "too many arguments"
keep=0
case "${2:-}" in
"") ;;
--keep) keep=1 ;;
*) usage "unknown argument '$2'" ;;
esac
[ "$(id -u)" = 0 ] || usage "needs root (debootstrap, chroot and mounts)"
top=$(cd "$(dirname "$0")/.." && pwd)
head=$(git -C "$top" rev-parse --short HEAD)
[ -z "$(git -C "$top" status --porcelain --untracked-files=no)" ] ||
    echo "cfii: test-fresh: the work tree has uncommitted changes; testing the committed $head"

if ! command -v debootstrap >/dev/null; then
    echo "cfii: installing debootstrap"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null 2>&1 || {
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null
    }
fi
# The Debian archive of this machine's own apt sources.
mirror=$("$top/scripts/debian-archive.sh")

# The canonical path: the checks below compare it with what the kernel says.
root=$(mktemp -d "${TMPDIR:-/var/tmp}/cfii-fresh-$suite.XXXXXX")
root=$(cd "$root" && pwd -P)
# A root folder open to all, as / is: apt's _apt and the SLURM test's munge
# user must reach their files.
chmod 755 "$root"
# Ends every process still running in the root, unmounts everything under
# it (lazily, so that nothing can keep it), and removes the root only when
# nothing is mounted there any more.
bg=""
cleanup() {
    # To the end, whatever fails or arrives: no set -e, no signals.
    set +e
    trap '' INT TERM
    local m p
    # The background command (debootstrap runs outside the root), then
    # every process inside it.
    [ -n "$bg" ] && kill -TERM "$bg" 2>/dev/null
    for p in /proc/[0-9]*; do
        if [ "$(readlink "$p/root" 2>/dev/null)" = "$root" ]; then
            kill -KILL "${p#/proc/}" 2>/dev/null
        fi
    done
    [ -n "$bg" ] && wait "$bg" 2>/dev/null
    for m in dev sys proc; do
        umount -R -l "$root/$m" 2>/dev/null || true
    done
    if awk -v r="$root/" 'index($2, r) == 1 { found = 1 } END { exit !found }' /proc/self/mounts; then
        echo "cfii: test-fresh: something is still mounted under $root; not removed" >&2
    elif [ "$keep" = 1 ]; then
        echo "cfii: test-fresh: the root is kept in $root"
    else
        rm -rf --one-file-system "$root"
    fi
}
trap cleanup EXIT
trap 'exit 143' TERM
trap 'exit 130' INT
trap 'echo "cfii: test-fresh: failed at line $LINENO: $BASH_COMMAND" >&2' ERR

t0=$SECONDS
echo "cfii: test-fresh: debootstrap $suite (minbase) from $mirror into $root"
# In the background, as the commands below, so that a signal is acted on at once.
debootstrap --variant=minbase --include=git,ca-certificates "$suite" "$root" "$mirror" \
    >"$root.debootstrap.log" 2>&1 &
bg=$!
wait "$bg" || {
    tail -n 20 "$root.debootstrap.log" >&2
    echo "cfii: test-fresh: debootstrap failed" >&2
    exit 1
}
rm -f "$root.debootstrap.log"
bg=""
echo "cfii: test-fresh: $suite root made in $((SECONDS - t0)) s"

# What downloads need: the host's extra certificate authorities, pip's and
# apt's proxy settings, name resolution.
cp /etc/hosts "$root/etc/hosts"
[ -r /etc/resolv.conf ] && cp -L /etc/resolv.conf "$root/etc/resolv.conf"
if compgen -G "/usr/local/share/ca-certificates/*.crt" >/dev/null; then
    cp /usr/local/share/ca-certificates/*.crt "$root/usr/local/share/ca-certificates/"
fi
[ -r /etc/pip.conf ] && cp /etc/pip.conf "$root/etc/pip.conf"
for f in /etc/apt/apt.conf.d/*; do
    grep -qis proxy "$f" && cp "$f" "$root/etc/apt/apt.conf.d/"
done
# Slaves of the host's mounts, so that unmounting them here cannot unmount
# the host's own (on a host whose mounts are shared, as systemd makes them).
mount -t proc proc "$root/proc"
mount --rbind /sys "$root/sys"
mount --make-rslave "$root/sys"
mount --rbind /dev "$root/dev"
mount --make-rslave "$root/dev"
chroot "$root" update-ca-certificates >/dev/null

git clone -q "$top" "$root/root/cfii"
echo "cfii: test-fresh: cloned $head into $root/root/cfii"
# A clean environment, as a new login would have, with the proxy settings.
envs=(HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8)
for v in http_proxy https_proxy no_proxy HTTP_PROXY HTTPS_PROXY NO_PROXY; do
    [ -n "${!v:-}" ] && envs+=("$v=${!v}")
done
status=0
times=()
for cmd in scripts/quickstart.sh scripts/test.sh; do
    echo "cfii: test-fresh: $suite: $cmd"
    t=$SECONDS
    # In the background, so that a signal to this script is acted on at once.
    chroot "$root" /usr/bin/env -i "${envs[@]}" bash -c "cd /root/cfii && $cmd" &
    bg=$!
    wait "$bg" || status=$?
    times+=("$cmd $((SECONDS - t)) s")
    [ "$status" = 0 ] || break
done
for t in "${times[@]}"; do echo "cfii: test-fresh: $suite: $t"; done
if [ "$status" = 0 ]; then
    echo "cfii: test-fresh: $suite: the README's two commands passed"
else
    echo "cfii: test-fresh: $suite: failed (exit $status)" >&2
fi
exit "$status"
