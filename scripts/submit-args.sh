# The arguments every submit script takes, checked alike (sourced by
# slurm/, pbs/, gridengine/, lsf/ and htcondor/submit.sh, from the folder
# above theirs, in the source tree and installed):
#   submit.sh N SCENARIO OUTDIR [cfii sweep options...]
# submit_args "$@" sets n to N, a whole number from 1 to 9999999, and
# refuses (usage, exit 2) anything else, or an empty SCENARIO or OUTDIR,
# before anything is submitted.
usage() {
    [ $# = 0 ] || echo "$(basename "$0"): $*" >&2
    echo "usage: $0 N SCENARIO OUTDIR [cfii sweep options...]" >&2
    exit 2
}
submit_args() {
    [ $# -ge 3 ] || usage
    n=$1
    case $n in
    '' | *[!0-9]*) usage "N, the number of shards, must be a whole number, 1 or more (not '$n')" ;;
    esac
    # At most 7 digits (no overflow below), leading zeros read as decimal.
    [ ${#n} -le 7 ] && [ $((10#$n)) -ge 1 ] ||
        usage "N, the number of shards, must be a whole number from 1 to 9999999 (not '$n')"
    n=$((10#$n))
    [ -n "$2" ] || usage "the SCENARIO is empty"
    [ -n "$3" ] || usage "the OUTDIR is empty"
}
