#!/usr/bin/env bash
# Speed of the CSV's numbers (not a test): formats every number of a CSV
# (default: Example 1's, written by build/cfii with the defaults) at the
# scenario's default precision 10, 20 times, with glibc's printf %.10g and
# with cfii's nf_double (src/numfmt.cc, from BUILD's libcfii_core.a), three
# rounds, and prints the nanoseconds per number of each. BUILD (default
# build) may be the build folder of another checkout, for a comparison.
#   dev/bench-numfmt.sh [CSV] [BUILD]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${2:-build}
if [ ! -f "$build/libcfii_core.a" ]; then
    if [ -n "${2:-}" ]; then
        echo "cfii: bench-numfmt.sh: $build/libcfii_core.a does not exist" >&2
        exit 2
    fi
    scripts/build.sh >/dev/null
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
csv=${1:-}
if [ -n "$csv" ] && [ ! -r "$csv" ]; then
    echo "cfii: bench-numfmt.sh: cannot read $csv" >&2
    exit 2
fi
if [ -z "$csv" ]; then
    csv=$dir/example1.csv
    ./build/cfii run scenarios/example1.yaml -q -o "$csv"
fi
cat >"$dir/bench.c" <<'C'
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
size_t nf_double(char *buf, double x, int precision);
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
int main(int argc, char **argv)
{
    FILE *f = fopen(argv[1], "r");
    static char line[1 << 16];
    size_t n = 0, cap = 1 << 16, sum = 0;
    double *v = malloc(cap * sizeof *v);
    if (!f) {
        perror(argv[1]);
        return 1;
    }
    if (!v) return 1;
    if (!fgets(line, sizeof line, f)) { /* the header */
        fprintf(stderr, "cfii: bench-numfmt.sh: %s is empty\n", argv[1]);
        return 1;
    }
    while (fgets(line, sizeof line, f))
        for (char *p = line, *e;; p = e + 1) {
            double x = strtod(p, &e);
            if (e == p) break;
            if (n == cap && !(v = realloc(v, (cap *= 2) * sizeof *v))) return 1;
            v[n++] = x;
            if (*e != ',') break;
        }
    if (!n) {
        fprintf(stderr, "cfii: bench-numfmt.sh: %s has no numbers below its header\n", argv[1]);
        return 1;
    }
    char buf[64];
    for (int round = 0; round < 3; round++) {
        double t0 = now();
        for (int r = 0; r < 20; r++)
            for (size_t i = 0; i < n; i++)
                sum += (size_t)snprintf(buf, sizeof buf, "%.10g", v[i]);
        double t1 = now();
        for (int r = 0; r < 20; r++)
            for (size_t i = 0; i < n; i++)
                sum += nf_double(buf, v[i], 10);
        double t2 = now();
        printf("%zu numbers: printf %.1f ns, nf_double %.1f ns a number\n", n,
               (t1 - t0) * 1e9 / 20 / n, (t2 - t1) * 1e9 / 20 / n);
    }
    return sum == 0;
}
C
"${CC:-cc}" -O2 "$dir/bench.c" "$build/libcfii_core.a" -lstdc++ -lm -o "$dir/bench"
"$dir/bench" "$csv"
