/*
 * batch.c: a sweep's runs in worker processes (one fork per run, at most
 * `jobs` at once), each writing its summary row to its own file by rename;
 * resume by skipping the rows that exist; shard summaries and their merge.
 */
#define _GNU_SOURCE /* F_OFD_SETLK, prctl */
#include "cfii/batch.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cfii/ofile.h"
#include "cfii/run.h"

#define DEF_MAGIC "cfii-sweep 1"

/* ------------------------------------------------------------ CSV text */

typedef struct sbuf {
    char *s;
    size_t len, cap;
} sbuf;

static int sb_add(sbuf *b, const char *s, size_t n)
{
    if (b->len + n + 1 > b->cap) {
        size_t nc = (b->cap ? 2 * b->cap : 256) + n;
        char *p = realloc(b->s, nc);
        if (!p) return -1;
        b->s = p;
        b->cap = nc;
    }
    memcpy(b->s + b->len, s, n);
    b->len += n;
    b->s[b->len] = 0;
    return 0;
}

/* One CSV field, quoted when it needs to be (RFC 4180), after a comma unless first. */
static int sb_field(sbuf *b, const char *v, int first)
{
    if (!first && sb_add(b, ",", 1)) return -1;
    if (!strpbrk(v, ",\"\n\r")) return sb_add(b, v, strlen(v));
    if (sb_add(b, "\"", 1)) return -1;
    for (const char *p = v; *p; p++) {
        if (*p == '\n' || *p == '\r') {
            if (sb_add(b, " ", 1)) return -1;
        } else if (sb_add(b, p, 1) || (*p == '"' && sb_add(b, "\"", 1))) {
            return -1;
        }
    }
    return sb_add(b, "\"", 1);
}

/* A number field; a metric without a value (NaN: no sample after the
 * settle time) is an empty field, as it is null in the summary JSON. */
static int sb_num(sbuf *b, double x)
{
    char buf[40] = "";
    if (isfinite(x)) snprintf(buf, sizeof buf, "%.10g", x);
    return sb_field(b, buf, 0);
}

static const char *const metric_names[] = {
    "max_abs_e",          "max_abs_e_after_settle", "iae",           "ise",
    "rms_e_after_settle", "time_saturated",         "control_energy"};

static char *header(const sw_def *d, char *const *subnames, size_t nsub)
{
    sbuf b = {0};
    int bad = sb_field(&b, "run", 1);
    for (size_t i = 0; i < sw_ncolumns(d); i++)
        bad |= sb_field(&b, sw_column(d, i), 0);
    bad |= sb_field(&b, "status", 0) | sb_field(&b, "t_reached", 0);
    for (size_t j = 0; j < nsub; j++)
        for (size_t m = 0; m < sizeof metric_names / sizeof *metric_names; m++) {
            char name[512];
            snprintf(name, sizeof name, "%.200s.%s", subnames[j], metric_names[m]);
            bad |= sb_field(&b, name, 0);
        }
    bad |= sb_field(&b, "steps", 0) | sb_field(&b, "rhs_evals", 0) |
           sb_field(&b, "wall_time_s", 0) | sb_field(&b, "message", 0);
    if (bad) {
        free(b.s);
        return NULL;
    }
    return b.s;
}

static const char *status_word(cfii_status st)
{
    switch (st) {
    case CFII_OK:
        return "ok";
    case CFII_EBOUND:
        return "bound failed";
    case CFII_ESOLVER:
        return "solver failure";
    case CFII_ESCENARIO:
        return "invalid";
    case CFII_EIO:
        return "io error";
    default:
        return "failed";
    }
}

/* The summary row of run k from its outcome (nsub metric blocks). */
static char *result_row(const sw_def *d, size_t k, const run_outcome *r, size_t nsub,
                        const char *status, const char *message)
{
    sbuf b = {0};
    char id[32], **vals = NULL;
    size_t nv = 0;
    sw_run_id(d, k, id, sizeof id);
    int bad = sb_field(&b, id, 1);
    if (sw_run_values(d, k, &vals, &nv)) bad = 1;
    for (size_t i = 0; !bad && i < nv; i++)
        bad |= sb_field(&b, vals[i], 0);
    scn_free_parts(vals, nv);
    bad |= sb_field(&b, status, 0);
    bad |= r ? sb_num(&b, r->t_reached) : sb_field(&b, "", 0);
    const size_t nm = sizeof metric_names / sizeof *metric_names;
    for (size_t j = 0; j < nsub; j++) {
        const out_submetrics *m = r && r->metrics && j < r->nsub ? &r->metrics[j] : NULL;
        const double v[] = {m ? m->max_e : 0, m ? m->max_e_settle : 0, m ? m->iae : 0,
                            m ? m->ise : 0,   m ? m->rms_settle : 0,   m ? m->sat_time : 0,
                            m ? m->energy : 0};
        for (size_t q = 0; q < nm; q++)
            bad |= m ? sb_num(&b, v[q]) : sb_field(&b, "", 0);
    }
    if (r) {
        bad |= sb_num(&b, (double)r->stats.steps) | sb_num(&b, (double)r->stats.rhs_evals) |
               sb_num(&b, r->wall_time);
    } else {
        bad |= sb_field(&b, "", 0) | sb_field(&b, "", 0) | sb_field(&b, "", 0);
    }
    bad |= sb_field(&b, message ? message : "", 0);
    if (bad) {
        free(b.s);
        return NULL;
    }
    return b.s;
}

/* The fields of one of our own CSV lines (quotes understood); owned copies. */
static size_t split_row(const char *line, char **f, size_t max)
{
    size_t n = 0;
    const char *p = line;
    while (n < max) {
        sbuf b = {0};
        sb_add(&b, "", 0);
        if (*p == '"') {
            for (p++; *p && !(*p == '"' && p[1] != '"'); p++) {
                if (*p == '"') p++;
                sb_add(&b, p, 1);
            }
            if (*p == '"') p++;
        } else {
            size_t len = strcspn(p, ",\n");
            sb_add(&b, p, len);
            p += len;
        }
        f[n++] = b.s;
        if (*p != ',') break;
        p++;
    }
    return n;
}

/* ------------------------------------------------------------ files */

static char *path_join(const char *dir, const char *name)
{
    return cfii_join(dir, "/", name);
}

static void row_path(const char *outdir, const sw_def *d, size_t k, const char *ext, char *buf,
                     size_t size)
{
    char id[32];
    sw_run_id(d, k, id, sizeof id);
    snprintf(buf, size, "%s/runs/%s%s", outdir, id, ext);
}

/* A row file's one line (a new string, without its newline), or NULL when
 * the file is missing, empty, cut (no newline at its end) or holds more
 * than one line. */
static char *read_line(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) return NULL;
    char *line = NULL, *more = NULL;
    size_t cap = 0, mcap = 0;
    ssize_t n = getline(&line, &cap, f);
    const int extra = n > 0 && getline(&more, &mcap, f) >= 0;
    fclose(f);
    free(more);
    if (n <= 0 || extra || line[n - 1] != '\n' || strlen(line) != (size_t)n) {
        free(line);
        return NULL;
    }
    line[n - 1] = 0;
    return line;
}

static const char *const row_statuses[] = {"ok",       "bound failed", "solver failure", "invalid",
                                           "io error", "failed",       "crashed",        NULL};

/* Whether a row is whole: nfields fields (the header's), the run's id
 * first, a status cfii writes at sf, and numbers (or empty fields) from
 * there to the message. */
static int row_whole(const char *row, const char *id, size_t nfields, size_t sf)
{
    char *f[4096];
    const size_t n = split_row(row, f, 4096);
    int ok = n == nfields && n > sf + 1 && !strcmp(f[0], id);
    if (ok) {
        ok = 0;
        for (size_t q = 0; row_statuses[q]; q++)
            ok |= !strcmp(f[sf], row_statuses[q]);
    }
    for (size_t i = sf + 1; ok && i + 1 < n; i++) {
        char *end;
        if (*f[i]) {
            strtod(f[i], &end);
            ok = !*end && !strchr(" \t", *f[i]);
        }
    }
    for (size_t i = 0; i < n; i++)
        free(f[i]);
    return ok;
}

static int mkdir_p(const char *dir)
{
    return mkdir(dir, 0777) && errno != EEXIST ? -1 : 0;
}

/* What sweep.def says. */
typedef struct def_info {
    char id[65];
    size_t nruns;
    char *hdr;  /* the summary's header */
    char *cfii; /* the cfii and SUNDIALS versions that defined it ("" when unknown) */
    char *sundials;
    char *lock;      /* "DEV:INO" of the sweep.lock it was defined with, or NULL */
    char *canonical; /* the definition's canonical text (sw_def's) */
} def_info;

static void def_clear(def_info *di)
{
    free(di->hdr);
    free(di->cfii);
    free(di->sundials);
    free(di->lock);
    free(di->canonical);
    memset(di, 0, sizeof *di);
}

/* The value of "key=" in a line (a new string), or NULL. */
static char *take(const char *line, const char *key)
{
    size_t n = strlen(key);
    return strncmp(line, key, n) ? NULL : cfii_strdup(line + n);
}

/* Reads sweep.def: the id, the run count, the header, the versions, the
 * lock file and the canonical text (the lines after the header). */
static int read_def(const char *dir, def_info *di)
{
    memset(di, 0, sizeof *di);
    char *p = path_join(dir, "sweep.def");
    FILE *f = p ? fopen(p, "r") : NULL;
    free(p);
    if (!f) return -1;
    /* Whole, as written: its last line, check=SHA-256 of all before it. */
    {
        sbuf all = {0};
        char chunk[65536];
        size_t n;
        while ((n = fread(chunk, 1, sizeof chunk, f)) > 0)
            if (sb_add(&all, chunk, n)) break;
        const char *last = NULL;
        if (all.len > 72 && all.s[all.len - 1] == '\n') {
            last = all.s + all.len - 1;
            while (last > all.s && last[-1] != '\n')
                last--;
        }
        char sum[65];
        int whole = last && !strncmp(last, "check=", 6) && strlen(last) == 6 + 64 + 1 &&
                    strlen(all.s) == all.len;
        if (whole) {
            sw_sha256_hex(all.s, (size_t)(last - all.s), sum);
            whole = !strncmp(last + 6, sum, 64);
        }
        free(all.s);
        if (!whole) {
            fclose(f);
            return -1;
        }
        rewind(f);
    }
    char *line = NULL, *v;
    size_t cap = 0;
    int ok = 0;
    sbuf canon = {0};
    if (getline(&line, &cap, f) > 0 && !strncmp(line, DEF_MAGIC, strlen(DEF_MAGIC))) {
        while (getline(&line, &cap, f) > 0) {
            line[strcspn(line, "\n")] = 0;
            if (!strncmp(line, "check=", 6)) break;
            if (ok & 4) {
                if (sb_add(&canon, line, strlen(line)) || sb_add(&canon, "\n", 1)) ok = -8;
            } else if (!strncmp(line, "id=", 3)) {
                snprintf(di->id, sizeof di->id, "%s", line + 3);
                ok |= 1;
            } else if (!strncmp(line, "runs=", 5)) {
                di->nruns = (size_t)strtoull(line + 5, NULL, 10);
                ok |= 2;
            } else if ((v = take(line, "cfii="))) {
                free(di->cfii);
                di->cfii = v;
            } else if ((v = take(line, "sundials="))) {
                free(di->sundials);
                di->sundials = v;
            } else if ((v = take(line, "lock="))) {
                free(di->lock);
                di->lock = v;
            } else if ((v = take(line, "header="))) {
                di->hdr = v;
                ok |= 4;
            }
        }
    }
    free(line);
    fclose(f);
    di->canonical = canon.s;
    if (!di->cfii) di->cfii = cfii_strdup("");
    if (!di->sundials) di->sundials = cfii_strdup("");
    if (ok != 7 || !di->hdr || !di->cfii || !di->sundials) {
        def_clear(di);
        return -1;
    }
    return 0;
}

/* The definition's canonical text without its scenario_sha256 line: the
 * same for two definitions that differ only in the scenario file's bytes. */
static char *without_sha(const char *canon)
{
    sbuf b = {0};
    for (const char *p = canon ? canon : ""; *p;) {
        size_t n = strcspn(p, "\n");
        if (strncmp(p, "scenario_sha256=", 16) && (sb_add(&b, p, n) || sb_add(&b, "\n", 1))) break;
        p += n;
        if (*p) p++;
    }
    if (!b.s) sb_add(&b, "", 0);
    return b.s;
}

/* ------------------------------------------------------------ one run */

/* The child's work: run k and write its row. Returns the process status. */
static int child_run(const sw_def *d, size_t k, const char *outdir, char *const *subnames,
                     size_t nsub, const bt_opts *o)
{
    char **sets = NULL, rowp[4096], csvp[4096];
    size_t nsets = 0;
    if (sw_run_sets(d, k, &sets, &nsets)) return CFII_ENOMEM;
    row_path(outdir, d, k, ".csv", csvp, sizeof csvp);
    run_opts ro = {o->keep_csv ? csvp : NULL, NULL, o->version, NULL, 0, NULL, NULL, 0};
    /* Every run of the sweep from the bytes it was defined with. */
    ro.data = o->scenario_data;
    ro.len = o->scenario_len;
    run_outcome r;
    run_file(d->scenario, sets, nsets, &ro, &r);
    sw_free_sets(sets, nsets);
    const char *msg = r.status ? r.msg.text : NULL; /* a failed bound says which and by how much */
    int differ = 0;
    if (r.status == CFII_OK || r.status == CFII_EBOUND) {
        /* the subsystem names must be those of the header */
        int same = r.nsub == nsub;
        for (size_t j = 0; same && j < nsub; j++)
            same = !strcmp(r.subnames[j], subnames[j]);
        if (!same) msg = "the run's subsystems differ from the sweep's", differ = 1;
    }
    char *row = result_row(d, k, &r, nsub, differ ? "invalid" : status_word(r.status), msg);
    run_outcome_clear(&r);
    if (!row) return CFII_ENOMEM;
    row_path(outdir, d, k, ".row", rowp, sizeof rowp);
    cfii_msg m;
    int rc = of_write_text(rowp, row, &m);
    free(row);
    return rc;
}

/* ------------------------------------------------------------ the sweep */

/* The CPUs a cgroup's quota allows (quota / period), or 0 for none. cgroup
 * v2: cpu.max ("max 100000" or "QUOTA PERIOD") of the process's cgroup and
 * of every cgroup above it; v1: cpu.cfs_quota_us and cpu.cfs_period_us of
 * its cgroup of the cpu controller. */
static double cgroup_cpus(void)
{
    FILE *f = fopen("/proc/self/cgroup", "r");
    char line[4096], p[4400];
    double best = 0;
    while (f && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = 0;
        char *c1 = strchr(line, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
        if (!c2) continue;
        *c2 = 0;
        const char *ctrl = c1 + 1, *path = c2 + 1;
        int v2 = !*ctrl, cpu = 0;
        for (const char *t = ctrl; *t;) {
            size_t n = strcspn(t, ",");
            cpu |= n == 3 && !strncmp(t, "cpu", 3);
            t += n + (t[n] == ',');
        }
        if (!v2 && !cpu) continue;
        /* This cgroup and those above it (v2; v1: the one mounted). */
        char dir[4096];
        snprintf(dir, sizeof dir, "%s", path);
        for (;;) {
            double quota = -1, period = 0;
            if (v2) {
                snprintf(p, sizeof p, "/sys/fs/cgroup%s/cpu.max", strcmp(dir, "/") ? dir : "");
                FILE *g = fopen(p, "r");
                char q[64] = "";
                if (g && fscanf(g, "%63s %lf", q, &period) == 2 && strcmp(q, "max"))
                    quota = strtod(q, NULL);
                if (g) fclose(g);
            } else {
                const char *mounts[] = {ctrl, "cpu", "cpu,cpuacct"};
                for (int m = 0; m < 3 && quota < 0; m++) {
                    snprintf(p, sizeof p, "/sys/fs/cgroup/%s%s/cpu.cfs_quota_us", mounts[m],
                             strcmp(dir, "/") ? dir : "");
                    FILE *g = fopen(p, "r");
                    if (!g) continue;
                    if (fscanf(g, "%lf", &quota) != 1) quota = -1;
                    fclose(g);
                    snprintf(p, sizeof p, "/sys/fs/cgroup/%s%s/cpu.cfs_period_us", mounts[m],
                             strcmp(dir, "/") ? dir : "");
                    if ((g = fopen(p, "r"))) {
                        if (fscanf(g, "%lf", &period) != 1) period = 0;
                        fclose(g);
                    }
                }
            }
            if (quota > 0 && period > 0 && (best <= 0 || quota / period < best))
                best = quota / period;
            char *slash = strrchr(dir, '/');
            if (!v2 || !slash || slash == dir) break;
            *slash = 0;
        }
    }
    if (f) fclose(f);
    return best;
}

int bt_default_jobs(void)
{
    long n = 0;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (!sched_getaffinity(0, sizeof set, &set)) n = CPU_COUNT(&set);
    if (n < 1) n = sysconf(_SC_NPROCESSORS_ONLN);
    const double q = cgroup_cpus();
    if (q > 0 && ceil(q) < (double)n) n = (long)ceil(q);
    return n < 1 ? 1 : n > 4096 ? 4096 : (int)n;
}

static void progress_line(const bt_result *res, size_t done_now, size_t todo, double t0)
{
    double el = cfii_now() - t0,
           left = done_now ? el / (double)done_now * (double)(todo - done_now) : 0;
    fprintf(stderr, "\rcfii sweep: %zu/%zu done, %zu failed, about %.0f s left   ",
            res->skipped + done_now, res->total, res->failed, left);
}

/* Is the status field of a row the word w? */
static int row_failed_with(const char *row, size_t status_field, const char *w)
{
    char *f[4096];
    size_t n = split_row(row, f, status_field + 1 < 4096 ? status_field + 1 : 4096);
    int is = n > status_field && !strcmp(f[status_field], w);
    for (size_t i = 0; i < n; i++)
        free(f[i]);
    return is;
}

/* Is the status field of a row other than ok? */
static int row_failed(const char *row, size_t status_field)
{
    char *f[4096];
    size_t n = split_row(row, f, status_field + 1 < 4096 ? status_field + 1 : 4096);
    int failed = n <= status_field || strcmp(f[status_field], "ok");
    for (size_t i = 0; i < n; i++)
        free(f[i]);
    return failed;
}

/* Whether run k's row file holds a finished run: one line of nfields
 * fields, the header's count, opening with the run's id, whose status is
 * not the transient "io error" (a full disk, say). An empty, cut or foreign
 * row, or one of an I/O error, is run again on resume. */
static int row_finished(const char *rp, const sw_def *d, size_t k, size_t nfields)
{
    char *row = read_line(rp);
    if (!row) return 0;
    char id[32];
    const size_t sf = 1 + sw_ncolumns(d);
    sw_run_id(d, k, id, sizeof id);
    const int done = row_whole(row, id, nfields, sf) && !row_failed_with(row, sf, "io error");
    free(row);
    return done;
}

/* Whether the folder runs holds any row file. */
static int has_rows(const char *runs)
{
    DIR *dir = opendir(runs);
    int found = 0;
    for (struct dirent *e; dir && !found && (e = readdir(dir));) {
        const size_t len = strlen(e->d_name);
        found = len > 4 && !strcmp(e->d_name + len - 4, ".row");
    }
    if (dir) closedir(dir);
    return found;
}

static cfii_status write_summary(const sw_def *d, const char *outdir, const char *hdr,
                                 const bt_opts *o, bt_result *res, cfii_msg *msg)
{
    char name[128];
    if (o->nshard > 1)
        snprintf(name, sizeof name, "summary-shard-%d-of-%d.csv", o->shard, o->nshard);
    else
        snprintf(name, sizeof name, "summary.csv");
    snprintf(res->summary, sizeof res->summary, "%s/%s", outdir, name);
    of_file *of = NULL;
    cfii_status rc = of_open(res->summary, &of, msg);
    if (rc) return rc;
    FILE *f = of_stream(of);
    sbuf missing = {0};
    size_t nmissing = 0;
    fprintf(f, "%s\n", hdr);
    size_t status_field = 1 + sw_ncolumns(d);
    res->failed = 0;
    int stopped = 0;
    for (size_t k = 0; k < d->nruns && !stopped; k++) {
        if (!(k & 1023) && o->stop && *o->stop) stopped = 1;
        if (stopped || !sw_in_shard(k, o->shard, o->nshard)) continue;
        char rp[4096];
        row_path(outdir, d, k, ".row", rp, sizeof rp);
        char *row = read_line(rp);
        if (!row) {
            /* Removed, or being run again, by another process (--fresh):
             * this summary would lack it. */
            char id[32], note[40];
            sw_run_id(d, k, id, sizeof id);
            snprintf(note, sizeof note, "%s%s", nmissing ? ", " : "", id);
            if (nmissing++ < 20) sb_add(&missing, note, strlen(note));
            continue;
        }
        res->failed += (size_t)row_failed(row, status_field);
        fprintf(f, "%s\n", row);
        free(row);
    }
    if (stopped) {
        cfii_msgf(msg, "interrupted while writing the summary: the finished runs are kept; rerun "
                       "the same sweep to write it");
        rc = CFII_EINTR;
    } else if (nmissing) {
        cfii_msgf(msg,
                  "no summary written: %zu of the runs have no row (%s%s): another cfii process "
                  "removed them or runs them again (--fresh?); rerun the sweep when it has ended",
                  nmissing, missing.s ? missing.s : "", nmissing > 20 ? ", ..." : "");
        rc = CFII_EBOUND;
    } else if (ferror(f)) {
        cfii_msgf(msg, "cannot write %s: %s", of_name(of), strerror(errno));
        rc = CFII_EIO;
    } else {
        rc = of_commit(of, msg);
    }
    free(missing.s);
    of_free(of);
    return rc;
}

/* ------------------------------------------------------------ locks
 *
 * Several processes may work in one OUTDIR at once: the shards of one sweep
 * (xargs -P, a SLURM array), or two whole sweeps started by mistake. A run
 * is worked on by the process that holds the write lock on byte 1 + k of
 * OUTDIR/sweep.lock (fcntl record locks, which NFS carries across hosts and
 * the kernel drops when a process dies, however it dies); byte 0 guards
 * reading and writing sweep.def. Only the holder of run k's lock removes
 * its temporary files, so one process never deletes another's. */

typedef struct locks {
    int fd;        /* -1: no locking (the file system has none) */
    int off;       /* set when locking failed: warned once */
    int ofd;       /* open file description locks (Linux 3.15): a run's child shares them */
    char tag[40];  /* the lock file's own random tag (its contents), "" without locks */
    char why[160]; /* why there are no locks */
} locks;

/* fcntl with the open file description's command when there are such
 * locks, else the process's (F_SETLK, F_SETLKW, F_GETLK). */
static int lock_cmd(const locks *lk, int cmd)
{
#ifdef F_OFD_SETLK
    if (lk->ofd) return cmd == F_SETLK ? F_OFD_SETLK : cmd == F_SETLKW ? F_OFD_SETLKW : F_OFD_GETLK;
#endif
    (void)lk;
    return cmd;
}

/* 0: byte `at` locked; 1: held by another process (or, waiting, a signal
 * came first); -1: this file system cannot lock (then nothing is locked). */
static int lock_byte(locks *lk, off_t at, int wait)
{
    if (lk->fd < 0) return 0;
    struct flock fl = {.l_type = F_WRLCK, .l_whence = SEEK_SET, .l_start = at, .l_len = 1};
    if (!fcntl(lk->fd, lock_cmd(lk, wait ? F_SETLKW : F_SETLK), &fl)) return 0;
    if (errno == EAGAIN || errno == EACCES || errno == EINTR) return 1;
    return -1;
}

static void unlock_byte(locks *lk, off_t at)
{
    if (lk->fd < 0) return;
    struct flock fl = {.l_type = F_UNLCK, .l_whence = SEEK_SET, .l_start = at, .l_len = 1};
    fcntl(lk->fd, lock_cmd(lk, F_SETLK), &fl);
}

static void locks_off(locks *lk, const char *why)
{
    if (lk->fd >= 0) close(lk->fd);
    lk->fd = -1;
    if (!lk->why[0]) snprintf(lk->why, sizeof lk->why, "%s", why);
    if (!lk->off)
        fprintf(stderr,
                "cfii: warning: cannot lock %s (%s): other cfii processes in this folder "
                "are not seen, so run one sweep or shard per folder at a time\n",
                "sweep.lock", why);
    lk->off = 1;
}

/* Opens OUTDIR/sweep.lock and takes byte 0 (sweep.def's). A run's child
 * shares the open file description, and with it the lock on its run: a
 * child that outlives its sweep (for the instant before PR_SET_PDEATHSIG
 * ends it) still holds its run, so no other process takes the run up
 * meanwhile. */
static void locks_open(locks *lk, const char *outdir)
{
    char *p = path_join(outdir, "sweep.lock");
    lk->fd = p ? open(p, O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644) : -1;
    lk->off = 0;
    lk->ofd = 1;
    lk->why[0] = 0;
    free(p);
    struct stat st;
    if (lk->fd >= 0 && (fstat(lk->fd, &st) || !S_ISREG(st.st_mode))) {
        locks_off(lk, "not a regular file");
        return;
    }
    int r = lock_byte(lk, 0, 1);
    if (r < 0 && errno == EINVAL && lk->fd >= 0) {
        lk->ofd = 0; /* a kernel without open file description locks */
        r = lock_byte(lk, 0, 1);
    }
    if (lk->fd < 0 || r < 0) {
        locks_off(lk, strerror(errno));
        return;
    }
    /* The file's tag tells it from one made anew at the same name (which
     * may well have the same inode number): the first process to hold
     * byte 0 of a new, empty file writes it. */
    char buf[sizeof lk->tag] = "";
    ssize_t n = pread(lk->fd, buf, sizeof buf - 1, 0);
    buf[n > 0 ? n : 0] = 0;
    buf[strspn(buf, "0123456789abcdef")] = 0;
    if (strlen(buf) != 32) {
        unsigned char raw[16];
        if (getrandom(raw, sizeof raw, 0) != (ssize_t)sizeof raw) {
            struct timespec ts;
            clock_gettime(CLOCK_REALTIME, &ts);
            snprintf((char *)raw, sizeof raw, "%08lx%07lx", (long)ts.tv_nsec ^ (long)getpid(),
                     (long)ts.tv_sec);
        }
        for (size_t i = 0; i < sizeof raw; i++)
            snprintf(buf + 2 * i, 3, "%02x", raw[i]);
        if (pwrite(lk->fd, buf, 32, 0) != 32 || ftruncate(lk->fd, 32)) {
            locks_off(lk, strerror(errno));
            return;
        }
    }
    snprintf(lk->tag, sizeof lk->tag, "%s", buf);
}

/* "DEV:INO/TAG" of OUTDIR and of its lock file, or "" without locks. A
 * folder copied elsewhere (cp -r, rsync) is another folder, which records
 * its own; a lock file replaced in the same folder is suspect. */
static void lock_identity(const locks *lk, const char *outdir, char *buf, size_t size)
{
    struct stat dt, lt;
    if (lk->fd < 0 || stat(outdir, &dt) || fstat(lk->fd, &lt)) {
        snprintf(buf, size, "%s", "");
        return;
    }
    /* The lock file's inode too: a copy moved over it keeps the tag. */
    snprintf(buf, size, "%llu:%llu/%llu/%s", (unsigned long long)dt.st_dev,
             (unsigned long long)dt.st_ino, (unsigned long long)lt.st_ino, lk->tag);
}

/* Whether another process holds any of the runs [lo, hi) (one F_GETLK). */
static int range_held(const locks *lk, size_t lo, size_t hi, size_t *which)
{
    if (lk->fd < 0 || hi <= lo) return 0;
    struct flock fl = {.l_type = F_WRLCK,
                       .l_whence = SEEK_SET,
                       .l_start = (off_t)lo + 1,
                       .l_len = (off_t)(hi - lo)};
    if (fcntl(lk->fd, lock_cmd(lk, F_GETLK), &fl)) return 0;
    if (fl.l_type == F_UNLCK) return 0;
    *which = fl.l_start > 0 ? (size_t)fl.l_start - 1 : 0;
    return 1;
}

/* Locks run k for this process: 0 locked, 1 another process has it. */
static int lock_run(locks *lk, size_t k, int wait)
{
    int r = lock_byte(lk, (off_t)k + 1, wait);
    if (r < 0) locks_off(lk, strerror(errno));
    return r > 0;
}

/* Run k's file named ID + ext (+ "." + pid when pid > 0) is removed. */
static void remove_run_file(const char *outdir, const sw_def *d, size_t k, const char *ext,
                            long pid)
{
    char p[4096], e[64];
    snprintf(e, sizeof e, pid > 0 ? "%s.%ld" : "%s", ext, pid);
    row_path(outdir, d, k, e, p, sizeof p);
    remove(p);
}

/* Removes the temporary files (ID.row.partial.PID, ID.csv.partial.PID) left in
 * runs by processes that died (SIGKILL, a node lost): those of runs no
 * live process holds. Without locks, only those whose PID is not alive on
 * this machine. */
static void clean_stale(const char *runs, const sw_def *d, locks *lk)
{
    DIR *dir = opendir(runs);
    if (!dir) return;
    for (struct dirent *e; (e = readdir(dir));) {
        const char *nm = e->d_name, *dot = strrchr(nm, '.');
        if (nm[0] != 'r' || !dot || !(strstr(nm, ".tmp.") || strstr(nm, ".partial."))) continue;
        char *end;
        unsigned long long k = strtoull(nm + 1, &end, 10);
        long pid = strtol(dot + 1, &end, 10);
        if (end == dot + 1 || *end || k >= d->nruns) continue;
        int busy = lk->fd >= 0 && lock_run(lk, k, 0);
        if (lk->fd < 0) busy = pid <= 0 || kill((pid_t)pid, 0) == 0 || errno != ESRCH;
        if (busy) continue;
        char *p = path_join(runs, nm);
        if (p) remove(p);
        free(p);
        unlock_byte(lk, (off_t)k + 1);
    }
    closedir(dir);
}

/* The text of sweep.def for d: its id, size, the versions that define it,
 * the lock file, the summary's header and the canonical definition. */
static char *def_text(const sw_def *d, const char *hdr, const bt_opts *o, const char *lock)
{
    sbuf b = {0};
    char line[400];
    snprintf(line, sizeof line,
             "%s\nid=%s\nruns=%zu\ncfii=%s\nsundials=%s\nlock=%s\nheader=", DEF_MAGIC, d->id,
             d->nruns, o->version ? o->version : "", integ_sundials_version(), lock);
    int bad = sb_add(&b, line, strlen(line)) || sb_add(&b, hdr, strlen(hdr)) ||
              sb_add(&b, "\n", 1) || sb_add(&b, d->canonical, strlen(d->canonical));
    /* The file's own hash, last: an edit anywhere makes it damaged. */
    char sum[65], tail[80];
    if (!bad && b.len && b.s[b.len - 1] != '\n') bad = sb_add(&b, "\n", 1);
    if (!bad) {
        sw_sha256_hex(b.s, b.len, sum);
        snprintf(tail, sizeof tail, "check=%s\n", sum);
        bad = sb_add(&b, tail, strlen(tail));
    }
    if (bad) {
        free(b.s);
        return NULL;
    }
    return b.s;
}

/* Under byte 0: OUTDIR must hold this sweep (defined by this build, with
 * this lock file), or nothing yet, when sweep.def is written. */
static cfii_status define(const sw_def *d, const char *outdir, const char *hdr, const bt_opts *o,
                          locks *lk, cfii_msg *msg)
{
    cfii_status rc = CFII_ENOMEM;
    char *runs = path_join(outdir, "runs"), *defp = path_join(outdir, "sweep.def"), *text = NULL;
    char *was = NULL, *now = NULL, lock[128];
    def_info di = {0};
    if (!runs || !defp) goto out;
    lock_identity(lk, outdir, lock, sizeof lock);
    rc = CFII_EUSAGE;
    if (!read_def(outdir, &di)) {
        if (strcmp(di.id, d->id)) {
            if (!(was = without_sha(di.canonical)) || !(now = without_sha(d->canonical))) {
                rc = CFII_ENOMEM;
                goto out;
            }
            const char *old_sha = strstr(di.canonical, "scenario_sha256=");
            const int same_file = old_sha && !strncmp(old_sha + 16, d->sha256, 64);
            if (!same_file)
                cfii_msgf(msg,
                          "%s: the scenario %s has changed since this sweep was defined there "
                          "(SHA-256 %.12s then, %.12s now%s): every run of a sweep uses the "
                          "scenario it was defined with; restore the file, or use another "
                          "directory",
                          outdir, d->scenario, old_sha ? old_sha + 16 : "?", d->sha256,
                          strcmp(was, now) ? "; the sweep it defines has changed too" : "");
            else
                cfii_msgf(msg,
                          "%s holds another sweep (id %.12s, this one %.12s): use another "
                          "directory",
                          outdir, di.id, d->id);
            goto out;
        }
        if (strcmp(di.cfii, o->version ? o->version : "") ||
            strcmp(di.sundials, integ_sundials_version())) {
            cfii_msgf(msg,
                      "%s: this sweep was defined by cfii %s with SUNDIALS %s, and this is cfii "
                      "%s with SUNDIALS %s: their runs would be mixed in one summary; finish it "
                      "with that build, or use another directory",
                      outdir, *di.cfii ? di.cfii : "(an older version)",
                      *di.sundials ? di.sundials : "(unknown)", o->version ? o->version : "",
                      integ_sundials_version());
            goto out;
        }
        const char *slash = di.lock ? strchr(di.lock, '/') : NULL;
        const int same_dir = slash && !strncmp(di.lock, lock, (size_t)(slash - di.lock) + 1);
        if (lk->fd < 0 && di.lock && *di.lock && !o->new_lock) {
            cfii_msgf(msg,
                      "%s/sweep.lock cannot serve as the lock of this sweep (%s), which was "
                      "defined with one: a cfii process working in %s would not be seen. Mend "
                      "it (remove it when no cfii works there), then run again with --new-lock",
                      outdir, lk->why[0] ? lk->why : "no locks", outdir);
            goto out;
        }
        /* A folder copied or restored elsewhere records its own lock. */
        if (lk->fd >= 0 && di.lock && strcmp(di.lock, lock)) {
            if (same_dir && !o->new_lock) {
                cfii_msgf(msg,
                          "%s/sweep.lock is not the lock file this sweep was defined with (it "
                          "was removed or replaced), so a cfii process still working in %s "
                          "would not be seen and a run could be run twice. When none is, run "
                          "again with --new-lock",
                          outdir, outdir);
                goto out;
            }
            rc = CFII_ENOMEM;
            if (!(text = def_text(d, hdr, o, lock))) goto out;
            if ((rc = of_write_text(defp, text, msg))) goto out;
        }
    } else if (!access(defp, F_OK)) {
        cfii_msgf(msg,
                  "%s is not a sweep definition that this cfii wrote (damaged, edited, or an "
                  "older cfii's), so the runs in %s belong to an unknown sweep: use another "
                  "directory",
                  defp, outdir);
        goto out;
    } else if (has_rows(runs)) {
        cfii_msgf(msg,
                  "%s holds the rows of runs but no sweep.def, so the sweep they belong to is "
                  "unknown: use another directory",
                  outdir);
        goto out;
    } else {
        rc = CFII_ENOMEM;
        if (!(text = def_text(d, hdr, o, lock))) goto out;
        if ((rc = of_write_text(defp, text, msg))) goto out;
    }
    rc = CFII_OK;
out:
    def_clear(&di);
    free(was);
    free(now);
    free(text);
    free(defp);
    free(runs);
    return rc;
}

/* Locks (l_type F_WRLCK) or unlocks (F_UNLCK) the runs [lo, hi) at once: 0, or -1. */
static int range_lock(const locks *lk, short type, size_t lo, size_t hi)
{
    if (lk->fd < 0 || hi <= lo) return 0;
    struct flock fl = {
        .l_type = type, .l_whence = SEEK_SET, .l_start = (off_t)lo + 1, .l_len = (off_t)(hi - lo)};
    return fcntl(lk->fd, lock_cmd(lk, F_SETLK), &fl) ? -1 : 0;
}

/* --fresh: forgets the finished runs of this shard while it holds all of
 * them, so that no process runs one meanwhile; refused (CFII_EUSAGE) while
 * another process holds one of them. */
static cfii_status forget_runs(const sw_def *d, const char *outdir, const bt_opts *o, locks *lk,
                               cfii_msg *msg)
{
    size_t held = 0, k;
    const int all = o->nshard <= 1;
    int busy = 0;
    if (all) {
        busy = range_held(lk, 0, d->nruns, &held) || range_lock(lk, F_WRLCK, 0, d->nruns);
    } else {
        for (k = 0; k < d->nruns && !busy; k++)
            if (sw_in_shard(k, o->shard, o->nshard) && lock_run(lk, k, 0)) busy = 1, held = k;
        for (size_t j = 0; busy && j + 1 < k; j++)
            if (sw_in_shard(j, o->shard, o->nshard)) unlock_byte(lk, (off_t)j + 1);
    }
    if (busy) {
        char id[32];
        sw_run_id(d, held, id, sizeof id);
        cfii_msgf(msg,
                  "--fresh: another cfii process is running runs of this sweep in %s (%s, for "
                  "one): wait for it to end, or use another directory",
                  outdir, id);
        return CFII_EUSAGE;
    }
    for (k = 0; k < d->nruns; k++)
        if (sw_in_shard(k, o->shard, o->nshard)) remove_run_file(outdir, d, k, ".row", 0);
    if (all) {
        range_lock(lk, F_UNLCK, 0, d->nruns);
    } else {
        for (k = 0; k < d->nruns; k++)
            if (sw_in_shard(k, o->shard, o->nshard)) unlock_byte(lk, (off_t)k + 1);
    }
    return CFII_OK;
}

/* Which runs have a row file: have[k] = 1 (one pass over the folder, not a
 * look-up per run). */
static void rows_present(const char *runs, const sw_def *d, unsigned char *have)
{
    DIR *dir = opendir(runs);
    for (struct dirent *e; dir && (e = readdir(dir));) {
        const char *nm = e->d_name;
        const size_t len = strlen(nm);
        char *end;
        if (nm[0] != 'r' || len < 5 || strcmp(nm + len - 4, ".row")) continue;
        unsigned long long k = strtoull(nm + 1, &end, 10);
        if (end == nm + len - 4 && k < d->nruns) have[k] = 1;
    }
    if (dir) closedir(dir);
}

cfii_status bt_sweep(const sw_def *d, const char *outdir, char *const *subnames, size_t nsub,
                     const bt_opts *o, bt_result *res, cfii_msg *msg)
{
    cfii_status rc = CFII_ENOMEM;
    char *hdr = NULL, *runs = NULL;
    unsigned char *have = NULL;
    size_t *todo = NULL, ntodo = 0;
    pid_t *pids = NULL;
    size_t *pidk = NULL, *later = NULL, nlater = 0;
    locks lk = {-1, 0, 0, "", ""};
    int jobs = o->jobs > 0 ? o->jobs : 1;
    double t0 = cfii_now();
    const pid_t self = getpid();
    memset(res, 0, sizeof *res);
    if (!(hdr = header(d, subnames, nsub))) goto out;
    if (!(runs = path_join(outdir, "runs"))) goto out;
    rc = CFII_EIO;
    if (mkdir_p(outdir) || mkdir_p(runs)) {
        cfii_msgf(msg, "cannot create %s: %s", runs, strerror(errno));
        goto out;
    }
    /* The directory must hold this sweep, or nothing yet; byte 0 (taken by
     * locks_open) makes the reading and the writing of sweep.def one step. */
    locks_open(&lk, outdir);
    rc = define(d, outdir, hdr, o, &lk, msg);
    unlock_byte(&lk, 0);
    if (rc) goto out;
    if (o->fresh && (rc = forget_runs(d, outdir, o, &lk, msg))) goto out;
    clean_stale(runs, d, &lk);
    rc = CFII_ENOMEM;
    if (!(todo = calloc(d->nruns + 1, sizeof *todo)) ||
        !(later = calloc(d->nruns + 1, sizeof *later)) || !(have = calloc(d->nruns + 1, 1)))
        goto out;
    if (!(pids = calloc((size_t)jobs, sizeof *pids)) ||
        !(pidk = calloc((size_t)jobs, sizeof *pidk)))
        goto out;
    char *hf[4096];
    const size_t nfields = split_row(hdr, hf, 4096);
    for (size_t i = 0; i < nfields; i++)
        free(hf[i]);
    rows_present(runs, d, have);
    for (size_t k = 0; k < d->nruns; k++) {
        if (!(k & 4095) && o->stop && *o->stop) break;
        if (!sw_in_shard(k, o->shard, o->nshard)) continue;
        res->total++;
        char rp[4096];
        row_path(outdir, d, k, ".row", rp, sizeof rp);
        if (have[k] && row_finished(rp, d, k, nfields))
            res->skipped++;
        else
            todo[ntodo++] = k;
    }

    size_t next = 0, active = 0, done = 0;
    rc = CFII_OK;
    int stopping = 0, waiting = 0, ioerr = 0;
    while (next < ntodo || active || nlater) {
        if (!stopping && o->stop && *o->stop) {
            /* Interrupted: start nothing more, end the running ones. */
            stopping = 1;
            next = ntodo;
            for (int j = 0; j < jobs; j++)
                if (pids[j]) kill(pids[j], SIGTERM);
        }
        while (next < ntodo && active < (size_t)jobs && !(o->stop && *o->stop)) {
            size_t k = todo[next++];
            /* Another process (a shard, a second sweep) has run k: later.
             * Once nothing else is left, wait for it. */
            if (lock_run(&lk, k, waiting && !active)) {
                later[nlater++] = k;
                continue;
            }
            char rp[4096];
            row_path(outdir, d, k, ".row", rp, sizeof rp);
            if (row_finished(rp, d, k, nfields)) {
                /* finished meanwhile by another process */
                unlock_byte(&lk, (off_t)k + 1);
                res->skipped++;
                continue;
            }
            remove_run_file(outdir, d, k, ".csv.partial", 0); /* an earlier try's */
            fflush(NULL);
            pid_t pid = fork();
            if (pid < 0) {
                cfii_msgf(msg, "cannot start a run: %s", strerror(errno));
                unlock_byte(&lk, (off_t)k + 1);
                rc = CFII_EIO;
                next = ntodo;
                nlater = 0;
                break;
            }
            if (pid == 0) {
                /* A run dies with the signals the sweep itself catches, and
                 * with the sweep: a run whose sweep was killed must not
                 * write a row over what a later sweep did (it holds its
                 * run's lock until it has gone, see locks_open). */
                signal(SIGINT, SIG_DFL);
                signal(SIGTERM, SIG_DFL);
                signal(SIGHUP, SIG_DFL);
                signal(SIGPIPE, SIG_DFL);
                if (prctl(PR_SET_PDEATHSIG, SIGKILL) || getppid() != self) _exit(CFII_EINTR);
                /* The sweep's bookkeeping is not the run's: freed, so that
                 * nothing the run's process holds is lost to a leak check
                 * (which register still points to it is the compiler's). */
                free(todo);
                free(later);
                free(have);
                free(pids);
                free(pidk);
                free(hdr);
                free(runs);
                _exit(child_run(d, k, outdir, subnames, nsub, o));
            }
            size_t slot = 0;
            while (pids[slot])
                slot++;
            pids[slot] = pid;
            pidk[slot] = k;
            active++;
        }
        if (!active) {
            if (next < ntodo) continue;
            if (!nlater || stopping || rc) break;
            /* What is left is other processes' now: take it up again, and
             * wait for the first of them (a signal ends the wait). */
            memcpy(todo, later, nlater * sizeof *todo);
            ntodo = nlater;
            nlater = next = 0;
            waiting = 1;
            continue;
        }
        int st;
        pid_t pid = waitpid(-1, &st, 0);
        if (pid < 0) {
            if (errno == EINTR) continue;
            break;
        }
        size_t slot = 0;
        while (slot < (size_t)jobs && pids[slot] != pid)
            slot++;
        if (slot == (size_t)jobs) continue;
        size_t k = pidk[slot];
        pids[slot] = 0;
        active--;
        done++;
        res->ran++;
        /* What a killed run leaves behind is removed while k is still ours. */
        remove_run_file(outdir, d, k, ".row.partial", (long)pid);
        remove_run_file(outdir, d, k, ".csv.partial", (long)pid);
        char rp[4096];
        row_path(outdir, d, k, ".row", rp, sizeof rp);
        char *row = read_line(rp);
        /* Ended by the interruption (the sweep's own SIGTERM, or a signal to
         * the whole process group, whose handler has run by now): not a
         * result, and run again on resume. */
        if (!row && (stopping || (o->stop && *o->stop))) {
            unlock_byte(&lk, (off_t)k + 1);
            continue;
        }
        if (!row) {
            /* The run's process died without a result: record that. One
             * that could not write its row (a full disk) is an I/O error,
             * run again on resume. */
            char why[128];
            const int io = WIFEXITED(st) && WEXITSTATUS(st) == CFII_EIO;
            if (WIFSIGNALED(st))
                snprintf(why, sizeof why, "the run's process was killed by signal %d",
                         WTERMSIG(st));
            else if (io)
                snprintf(why, sizeof why, "the run's process could not write its row");
            else
                snprintf(why, sizeof why, "the run's process exited with status %d and no result",
                         WEXITSTATUS(st));
            row = result_row(d, k, NULL, nsub, io ? "io error" : "crashed", why);
            cfii_msg m;
            if (!row || of_write_text(rp, row, &m)) {
                /* Not even that could be written: the sweep fails (exit 5),
                 * and says why. */
                if (!ioerr) {
                    ioerr = 1;
                    if (row)
                        *msg = m;
                    else
                        cfii_msgf(msg, "out of memory");
                    cfii_msg_prefix(msg, "run %zu: ", k);
                }
            }
        }
        unlock_byte(&lk, (off_t)k + 1);
        if (row && row_failed(row, 1 + sw_ncolumns(d))) res->failed++;
        free(row);
        if (o->progress) progress_line(res, done, ntodo, t0);
    }
    if (o->progress && ntodo) fputc('\n', stderr);
    if (stopping) {
        cfii_msgf(msg,
                  "interrupted: the finished runs are kept in %s; rerun the same sweep to "
                  "resume",
                  runs);
        rc = CFII_EINTR;
        goto out;
    }
    if (o->stop && *o->stop) {
        cfii_msgf(msg, "interrupted before the runs started");
        rc = CFII_EINTR;
        goto out;
    }
    if (ioerr) {
        cfii_msg_prefix(msg, "no summary written: ");
        rc = CFII_EIO;
        goto out;
    }
    cfii_status rs = write_summary(d, outdir, hdr, o, res, msg);
    if (!rc) rc = rs;
    res->wall_time = cfii_now() - t0;
out:
    if (lk.fd >= 0) close(lk.fd);
    free(have);
    free(later);
    free(todo);
    free(pids);
    free(pidk);
    free(runs);
    free(hdr);
    return rc;
}

/* ------------------------------------------------------------ the folder's files */

/* Whether the file that path names (through its links: where an output
 * named path would go) is one of the files of the sweep in dir: its
 * sweep.def, its sweep.lock, any file in its runs/ folder and, with
 * summaries, its summary.csv or the summary given. */
static int is_sweep_file(const char *dir, const char *path, int summaries, const char *summary)
{
    static const char *const names[] = {"sweep.def", "sweep.lock", "summary.csv"};
    char *t = of_target(path);
    if (!t) return 1;
    int hit = summary && of_same_file(t, summary);
    for (size_t q = 0; !hit && q < (summaries ? 3u : 2u); q++) {
        char *p = path_join(dir, names[q]);
        hit = !p || of_same_file(t, p);
        free(p);
    }
    if (!hit) {
        char *runs = path_join(dir, "runs"), *slash = strrchr(t, '/');
        char *folder = slash ? strndup(t, slash == t ? 1 : (size_t)(slash - t)) : cfii_strdup(".");
        struct stat a, b;
        hit =
            !runs || !folder ||
            (!stat(runs, &a) && !stat(folder, &b) && a.st_dev == b.st_dev && a.st_ino == b.st_ino);
        free(folder);
        free(runs);
    }
    free(t);
    return hit;
}

cfii_status bt_check_input(const char *outdir, const bt_opts *o, const char *what, const char *path,
                           cfii_msg *msg)
{
    char name[160], *summary = NULL;
    if (o->nshard > 1) {
        snprintf(name, sizeof name, "summary-shard-%d-of-%d.csv", o->shard, o->nshard);
        if (!(summary = path_join(outdir, name))) return CFII_ENOMEM;
    }
    const int hit = is_sweep_file(outdir, path, 1, summary);
    free(summary);
    if (!hit) return CFII_OK;
    cfii_msgf(msg, "the %s %s is one of the files the sweep writes in %s, which would replace it",
              what, path, outdir);
    return CFII_EUSAGE;
}

/* ------------------------------------------------------------ merge */

static void fmt_id(char *buf, size_t size, size_t n, size_t k);

/* Whether a row read for run k of n is whole: nfields fields (the
 * header's), the first the run's id. */
static int row_intact(const char *row, size_t n, size_t k, size_t nfields, size_t sf)
{
    char id[64];
    fmt_id(id, sizeof id, n, k);
    return row_whole(row, id, nfields, sf);
}

/* Run k's id in a sweep of n runs, as sw_run_id writes it. */
static void fmt_id(char *buf, size_t size, size_t n, size_t k)
{
    int width = 4;
    for (size_t m = n ? n - 1 : 0; m >= 10000 && width < 20; m /= 10)
        width++;
    snprintf(buf, size, "r%0*zu", width, k);
}

cfii_status bt_merge(char *const *dirs, size_t ndirs, const char *out, size_t *nruns, cfii_msg *msg)
{
    cfii_status rc = CFII_EIO;
    char id[65] = "", *hdr = NULL, **rows = NULL, *outp = NULL;
    int *owner = NULL, *dup = NULL;
    size_t n = 0;
    sbuf doubled = {0}, missing = {0}, damaged = {0};
    size_t ndoubled = 0, nmissing = 0, ndamaged = 0, nfields = 0;
    def_info first = {0};
    for (size_t i = 0; i < ndirs; i++) {
        def_info di;
        if (read_def(dirs[i], &di)) {
            cfii_msgf(msg, "%s: no sweep here (no readable sweep.def)", dirs[i]);
            goto out;
        }
        /* The output is none of the inputs: a definition, a lock or a row. */
        const int clash = out && is_sweep_file(dirs[i], out, 0, NULL);
        if (clash) {
            cfii_msgf(msg, "-o %s is one of the files of the sweep in %s, which it would replace",
                      out, dirs[i]);
            def_clear(&di);
            rc = CFII_EUSAGE;
            goto out;
        }
        if (i == 0) {
            first = di;
            memcpy(id, di.id, sizeof id);
            n = di.nruns;
            hdr = di.hdr;
            first.hdr = NULL; /* hdr's */
            continue;
        }
        const int other = strcmp(id, di.id) || di.nruns != n,
                  build = strcmp(first.cfii, di.cfii) || strcmp(first.sundials, di.sundials);
        if (other)
            cfii_msgf(msg, "%s holds another sweep than %s (id %.12s against %.12s)", dirs[i],
                      dirs[0], di.id, id);
        else if (build)
            cfii_msgf(msg,
                      "%s was run by cfii %s with SUNDIALS %s, %s by cfii %s with SUNDIALS %s: "
                      "runs of two builds are not merged",
                      dirs[i], *di.cfii ? di.cfii : "(an older version)",
                      *di.sundials ? di.sundials : "(unknown)", dirs[0],
                      *first.cfii ? first.cfii : "(an older version)",
                      *first.sundials ? first.sundials : "(unknown)");
        def_clear(&di);
        if (other || build) {
            rc = CFII_EUSAGE;
            goto out;
        }
    }
    size_t sfield = 0;
    {
        char *hf[4096];
        nfields = split_row(hdr, hf, 4096);
        while (sfield < nfields && strcmp(hf[sfield], "status"))
            sfield++;
        for (size_t i = 0; i < nfields; i++)
            free(hf[i]);
    }
    rc = CFII_ENOMEM;
    if (!(rows = calloc(n + 1, sizeof *rows)) || !(owner = calloc(n + 1, sizeof *owner)) ||
        !(dup = calloc(n + 1, sizeof *dup)))
        goto out;
    for (size_t i = 0; i < ndirs; i++) {
        char *runs = path_join(dirs[i], "runs");
        DIR *dir = runs ? opendir(runs) : NULL;
        if (!dir) {
            free(runs);
            continue;
        }
        for (struct dirent *e; (e = readdir(dir));) {
            const char *nm = e->d_name;
            size_t len = strlen(nm);
            char *end;
            if (nm[0] != 'r' || len < 5 || strcmp(nm + len - 4, ".row")) continue;
            unsigned long long k = strtoull(nm + 1, &end, 10);
            if (end != nm + len - 4 || k >= n) continue;
            char *p = path_join(runs, nm);
            char *row = p ? read_line(p) : NULL;
            struct stat rst;
            /* An empty file is a run not finished; one that is not one
             * whole line (cut, or more than one) is damaged. */
            const int cut = !row && p && !stat(p, &rst) && rst.st_size > 0;
            free(p);
            if (!row && !cut) continue;
            if (cut || !row_intact(row, n, k, nfields, sfield)) {
                /* Cut or damaged (a full disk, a crash before the rows were
                 * durable): not a result. */
                char idb[64], note[600];
                fmt_id(idb, sizeof idb, n, k);
                snprintf(note, sizeof note, "%s%s (in %.250s)", ndamaged ? ", " : "", idb, dirs[i]);
                if (ndamaged++ < 20) sb_add(&damaged, note, strlen(note));
                free(row);
                continue;
            }
            if (rows[k]) {
                /* Doubled: remember the second directory; listed in run order below. */
                if (!dup[k]) ndoubled++;
                dup[k] = (int)i + 1;
                free(row);
                continue;
            }
            rows[k] = row;
            owner[k] = (int)i;
        }
        closedir(dir);
        free(runs);
    }
    for (size_t k = 0, listed = 0; k < n; k++)
        if (dup[k] && listed++ < 20) {
            char note[600], idb[64];
            fmt_id(idb, sizeof idb, n, k);
            snprintf(note, sizeof note, "%s%s (in %.250s and %.250s)", listed > 1 ? ", " : "", idb,
                     dirs[owner[k]], dirs[dup[k] - 1]);
            sb_add(&doubled, note, strlen(note));
        }
    for (size_t k = 0; k < n; k++)
        if (!rows[k]) {
            char idb[64], note[80];
            fmt_id(idb, sizeof idb, n, k);
            snprintf(note, sizeof note, "%s%s", nmissing ? ", " : "", idb);
            if (nmissing++ < 20) sb_add(&missing, note, strlen(note));
        }
    /* A run that failed for an I/O reason (a full disk) is not a result:
     * the sweep is not complete until a rerun has run it again. */
    sbuf ioerr = {0};
    size_t nioerr = 0;
    {
        char *hf[4096];
        size_t nh = split_row(hdr, hf, 4096), sf = 0;
        while (sf < nh && strcmp(hf[sf], "status"))
            sf++;
        for (size_t i = 0; i < nh; i++)
            free(hf[i]);
        for (size_t k = 0; k < n && sf < nh; k++) {
            if (!rows[k]) continue;
            char *f[4096];
            size_t nf = split_row(rows[k], f, sf + 1);
            int io = nf > sf && !strcmp(f[sf], "io error");
            for (size_t i = 0; i < nf; i++)
                free(f[i]);
            if (!io) continue;
            char idb[64], note[80];
            fmt_id(idb, sizeof idb, n, k);
            snprintf(note, sizeof note, "%s%s", nioerr ? ", " : "", idb);
            if (nioerr++ < 20) sb_add(&ioerr, note, strlen(note));
        }
    }
    if (ndamaged) {
        cfii_msgf(msg,
                  "%zu row%s damaged (%s%s): rerun the sweep (or its shard) to run %s again, "
                  "then merge",
                  ndamaged, ndamaged == 1 ? " is" : "s are", damaged.s,
                  ndamaged > 20 ? ", ..." : "", ndamaged == 1 ? "it" : "them");
        free(ioerr.s);
        rc = CFII_EBOUND;
        goto out;
    }
    if (nioerr && !nmissing && !ndoubled) {
        cfii_msgf(msg,
                  "%zu of the %zu runs failed with an I/O error (%s%s): rerun the sweep (or its "
                  "shard) to run them again, then merge",
                  nioerr, n, ioerr.s, nioerr > 20 ? ", ..." : "");
        free(ioerr.s);
        rc = CFII_EBOUND;
        goto out;
    }
    free(ioerr.s);
    if (nmissing || ndoubled) {
        cfii_msgf(msg,
                  "the runs do not add up to the sweep of %zu runs:%s%zu missing%s%s%s; %zu "
                  "doubled%s%s%s",
                  n, " ", nmissing, nmissing ? " (" : "", nmissing ? missing.s : "",
                  nmissing ? (nmissing > 20 ? ", ...)" : ")") : "", ndoubled, ndoubled ? " (" : "",
                  ndoubled ? doubled.s : "", ndoubled ? (ndoubled > 20 ? ", ...)" : ")") : "");
        rc = CFII_EBOUND;
        goto out;
    }
    rc = CFII_ENOMEM;
    if (!(outp = out ? cfii_strdup(out) : path_join(dirs[0], "summary.csv"))) goto out;
    sbuf text = {0};
    int bad = sb_add(&text, hdr, strlen(hdr));
    for (size_t k = 0; k < n && !bad; k++)
        bad = sb_add(&text, "\n", 1) || sb_add(&text, rows[k], strlen(rows[k]));
    if (bad) {
        free(text.s);
        goto out;
    }
    rc = of_write_text(outp, text.s, msg);
    free(text.s);
    if (rc) goto out;
    cfii_msgf(msg, "%s", outp);
    *nruns = n;
    rc = CFII_OK;
out:
    for (size_t k = 0; rows && k < n; k++)
        free(rows[k]);
    free(rows);
    free(owner);
    free(dup);
    free(hdr);
    free(outp);
    free(doubled.s);
    free(missing.s);
    free(damaged.s);
    def_clear(&first);
    return rc;
}
