/*
 * output.c: CSV, metrics, bound checks and the summary JSON of a run.
 *
 * Metrics are integrals over the output samples (trapezoidal rule): IAE and
 * ISE of e, RMS of e after the settle time, control energy of u; the time
 * saturated counts the output intervals that start with |v| >= uM.
 *
 * A run with a CSV hands its rows to a thread of their own, so that their
 * signals, metrics and formatting overlap the integration: out_row copies
 * t and the state of each row into one of NCHUNK blocks of CHUNK_ROWS rows
 * and hands a full block over; the writer, started at row LAUNCH_ROWS so
 * that it has built a closed loop of its own (from the same scenario) by
 * the first block, takes the blocks in order, evaluates each row's signals
 * on that loop, adds the row to the metrics and bounds and writes it. A
 * run of fewer rows takes them at out_close, on its own closed loop,
 * without the thread. A row whose signals are not finite ends the CSV
 * before it; the run's thread learns of it at its next row, and out_close
 * reports it. out_close hands over the last rows and waits for the writer,
 * so a closed CSV, partial or final, holds every row given to out_row up
 * to the first bad one, whole. A run without a CSV (a sweep's) takes its
 * rows in its own thread, without the controller where no bound needs it.
 */
#define _POSIX_C_SOURCE 200809L
#include "cfii/output.h"

#include "cfii/numfmt.h"
#include "cfii/ofile.h"

#include <errno.h>
#include <fnmatch.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NCHUNK 4
#define CHUNK_ROWS 128
/* The writer starts at this row, to have built its loop by the first block. */
#define LAUNCH_ROWS 16

/* The CSV writer thread and its blocks of rows (t and the ny states each). */
typedef struct writer {
    pthread_t thread;
    pthread_mutex_t mu;
    pthread_cond_t ready, freed;
    double *block[NCHUNK];
    size_t nrows[NCHUNK];
    int next;   /* the writer's next block */
    int nready; /* blocks handed over and not yet written */
    int done;   /* no more blocks */
    int err;    /* errno of the first failed write, or 0 */
    size_t ny;
    char *line;        /* one CSV row: r->nsel numbers of at most NF_MAX bytes and separators */
    int started;       /* the thread runs: from row LAUNCH_ROWS on */
    struct out_run *r; /* its rows' metrics and bounds: the writer's until it stops */
    cl_model *m;       /* the writer's own closed loop, for the signals */
    double *row;       /* the signals of one row */
    /* CFII_ESOLVER (a row's signals not finite) or CFII_ENOMEM (no closed
     * loop): the rows from there on are not written; failed tells the run's
     * thread, once why holds the message. */
    cfii_status why;
    cfii_msg why_msg;
    atomic_int failed;
} writer;

typedef struct metrics {
    double max_e, max_e_settle, iae, ise, ise_settle, sat_time, energy;
    double prev_e, prev_u, prev_t;
    int prev_sat;
} metrics;

typedef struct bound {
    double worst, at; /* largest |signal| on the window, and where */
    int seen;
} bound;

struct out_run {
    cl_model *m;
    const scn_scenario *s;
    size_t *sel, nsel;
    double *row;
    of_file *of;  /* the CSV (ofile.h), or NULL */
    FILE *f;      /* its stream until out_close */
    metrics *met; /* per subsystem */
    cl_subinfo *info;
    bound *bounds; /* per expect */
    long *expect_col;
    long nrows;
    int tprec; /* t's significant digits (scn_grid_digits) */
    double t_last, settle;
    char *fbuf;
    writer *w;       /* NULL: no CSV */
    cfii_status why; /* the stopped writer's failure (a row's signals, or no closed loop) */
    cfii_msg why_msg;
    int fill;  /* the block out_row fills */
    int plant; /* no CSV and no bound on a controller column: cl_signals_plant */
};

/* The CSV's name in messages: the file it is being written to, or stdout. */
static const char *csv_label(const out_run *r)
{
    return r->of ? of_name(r->of) : "stdout";
}

static cfii_status take_row(struct out_run *r, cl_model *m, double *row, double t, const double *y,
                            cfii_msg *msg);

/* The writer's reason to stop taking rows, once it has one. */
static cfii_status writer_failed(const writer *w, cfii_msg *msg)
{
    if (!atomic_load(&w->failed)) return CFII_OK;
    *msg = w->why_msg;
    return w->why;
}

/* Formats one row's selected signals into the CSV; returns 0 or an errno. */
static int write_row(writer *w, const double *row)
{
    const struct out_run *r = w->r;
    char *p = w->line;
    for (size_t k = 0; k < r->nsel; k++) {
        if (k) *p++ = ',';
        p += nf_double(p, row[r->sel[k]], k ? r->s->precision : r->tprec);
    }
    *p++ = '\n';
    if (fwrite(w->line, 1, (size_t)(p - w->line), r->f) != (size_t)(p - w->line))
        return errno ? errno : EIO;
    return 0;
}

/* Takes one block's rows on the closed loop m (signals into row) and writes
 * them, up to the first whose signals are not finite; returns 0 or an
 * errno. */
static int write_block(writer *w, cl_model *m, double *row, const double *v, size_t nrows)
{
    for (size_t i = 0; i < nrows && !atomic_load(&w->failed); i++, v += 1 + w->ny) {
        cfii_status rc = take_row(w->r, m, row, v[0], v + 1, &w->why_msg);
        if (rc) {
            w->why = rc;
            atomic_store(&w->failed, 1);
            break;
        }
        int e = write_row(w, row);
        if (e) return e;
    }
    return 0;
}

static void *writer_main(void *arg)
{
    writer *w = arg;
    cfii_status rc = cl_build(w->r->s, &w->m, &w->why_msg);
    if (!rc && !(w->row = calloc(cl_ncolumns(w->m), sizeof *w->row))) rc = CFII_ENOMEM;
    if (rc) {
        w->why = rc;
        if (!w->why_msg.text[0]) cfii_msgf(&w->why_msg, "%s", cfii_status_str(rc));
        cfii_msg_prefix(&w->why_msg, "cannot evaluate the CSV's signals: ");
        atomic_store(&w->failed, 1);
    }
    pthread_mutex_lock(&w->mu);
    for (;;) {
        while (!w->nready && !w->done)
            pthread_cond_wait(&w->ready, &w->mu);
        if (!w->nready) break;
        const int b = w->next, failed = w->err != 0;
        pthread_mutex_unlock(&w->mu);
        const int e = failed ? 0 : write_block(w, w->m, w->row, w->block[b], w->nrows[b]);
        pthread_mutex_lock(&w->mu);
        if (e && !w->err) w->err = e;
        w->next = (b + 1) % NCHUNK;
        w->nready--;
        pthread_cond_signal(&w->freed);
    }
    pthread_mutex_unlock(&w->mu);
    return NULL;
}

/* Starts the writer's thread; returns 0 or an errno. SIGINT, SIGTERM and
 * SIGHUP, which stop a run after its current row, stay the run's thread's;
 * a SIGPIPE of the writer's (a CSV on standard output whose reader is gone)
 * ends the process as before. */
static int writer_launch(writer *w)
{
    sigset_t all, old;
    sigemptyset(&all);
    sigaddset(&all, SIGINT);
    sigaddset(&all, SIGTERM);
    sigaddset(&all, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &all, &old);
    const int e = pthread_create(&w->thread, NULL, writer_main, w);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    w->started = !e;
    return e;
}

/* Hands block r->fill over to the writer and waits for a free one; returns
 * the writer's error (an errno), or 0. */
static int writer_push(out_run *r)
{
    writer *w = r->w;
    pthread_mutex_lock(&w->mu);
    w->nready++;
    pthread_cond_signal(&w->ready);
    while (w->nready == NCHUNK)
        pthread_cond_wait(&w->freed, &w->mu);
    r->fill = (w->next + w->nready) % NCHUNK;
    w->nrows[r->fill] = 0;
    const int e = w->err;
    pthread_mutex_unlock(&w->mu);
    return e;
}

static void writer_free(writer *w)
{
    for (int b = 0; b < NCHUNK; b++)
        free(w->block[b]);
    cl_free(w->m);
    free(w->row);
    free(w->line);
    free(w);
}

/* Frees a writer whose mutex and conditions were initialised. */
static void writer_destroy(writer *w)
{
    pthread_cond_destroy(&w->freed);
    pthread_cond_destroy(&w->ready);
    pthread_mutex_destroy(&w->mu);
    writer_free(w);
}

static cfii_status writer_start(out_run *r)
{
    writer *w = calloc(1, sizeof *w);
    if (!w) return CFII_ENOMEM;
    w->r = r;
    w->ny = cl_size(r->m);
    atomic_init(&w->failed, 0);
    int ok = (w->line = malloc((r->nsel + 1) * (NF_MAX + 1))) != NULL;
    for (int b = 0; ok && b < NCHUNK; b++)
        ok = (w->block[b] = malloc(CHUNK_ROWS * (1 + w->ny) * sizeof **w->block)) != NULL;
    if (!ok) {
        writer_free(w);
        return CFII_ENOMEM;
    }
    pthread_mutex_init(&w->mu, NULL);
    pthread_cond_init(&w->ready, NULL);
    pthread_cond_init(&w->freed, NULL);
    r->w = w;
    r->fill = 0;
    return CFII_OK;
}

/* Hands over the rows so far, waits for the writer to finish and frees it;
 * returns its error (an errno), or 0. The rows of a run of fewer than
 * LAUNCH_ROWS are taken here, on the run's own closed loop, and the thread
 * is never started. */
static int writer_stop(out_run *r)
{
    writer *w = r->w;
    if (!w) return 0;
    if (w->started) {
        pthread_mutex_lock(&w->mu);
        if (w->nrows[r->fill]) w->nready++;
        w->done = 1;
        pthread_cond_signal(&w->ready);
        pthread_mutex_unlock(&w->mu);
        pthread_join(w->thread, NULL);
    } else {
        w->err = write_block(w, r->m, r->row, w->block[r->fill], w->nrows[r->fill]);
    }
    const int e = w->err;
    if (writer_failed(w, &r->why_msg)) r->why = w->why;
    writer_destroy(w);
    r->w = NULL;
    return e;
}

cfii_status out_select(const cl_model *m, const scn_scenario *s, size_t **idx, size_t *n,
                       cfii_msg *msg)
{
    size_t nc = cl_ncolumns(m), k = 0;
    char *use = calloc(nc, 1);
    size_t *out = calloc(nc, sizeof *out);
    cfii_status rc = CFII_ENOMEM;
    if (!use || !out) goto out;
    /* t first, then the columns in the order given (a pattern's matches in
     * the CSV's order), each once; all of them without output.columns. */
    use[0] = 1;
    out[k++] = 0;
    for (size_t p = 0; p < s->ncolumns; p++) {
        int hit = 0;
        for (size_t c = 0; c < nc; c++)
            if (!fnmatch(s->columns[p], cl_column_name(m, c), 0)) {
                hit = 1;
                if (!use[c]) out[k++] = c;
                use[c] = 1;
            }
        if (!hit) {
            cfii_msgf(msg, "%s: output.columns: '%s' matches no signal", s->path, s->columns[p]);
            rc = CFII_ESCENARIO;
            goto out;
        }
    }
    for (size_t c = 1; c < nc && !s->columns; c++)
        out[k++] = c;
    *idx = out;
    *n = k;
    out = NULL;
    rc = CFII_OK;
out:
    free(use);
    free(out);
    return rc;
}

cfii_status out_open(cl_model *m, const scn_scenario *s, const char *csv_path, out_run **out,
                     cfii_msg *msg)
{
    cfii_status rc = CFII_ENOMEM;
    out_run *r = calloc(1, sizeof *r);
    if (!r) goto out;
    r->m = m;
    r->s = s;
    r->tprec = scn_grid_digits(s);
    r->settle = s->settle;
    size_t nsub = s->nsub;
    r->row = calloc(cl_ncolumns(m), sizeof *r->row);
    r->met = calloc(nsub, sizeof *r->met);
    r->info = calloc(nsub, sizeof *r->info);
    r->bounds = calloc(s->nexpect + 1, sizeof *r->bounds);
    r->expect_col = calloc(s->nexpect + 1, sizeof *r->expect_col);
    if (!r->row || !r->met || !r->info || !r->bounds || !r->expect_col) goto out;
    for (size_t j = 0; j < nsub; j++)
        cl_subsystem(m, j, &r->info[j]);
    for (size_t i = 0; i < s->nexpect; i++)
        r->expect_col[i] = cl_column_index(m, s->expects[i].signal);
    if ((rc = out_select(m, s, &r->sel, &r->nsel, msg))) goto out;
    rc = CFII_ENOMEM;
    if (csv_path) {
        if ((rc = of_open(csv_path, &r->of, msg))) goto out;
        r->f = of_stream(r->of);
        rc = CFII_ENOMEM;
        if (!of_to_stdout(r->of) && (r->fbuf = malloc(1 << 16)))
            setvbuf(r->f, r->fbuf, _IOFBF, 1 << 16);
    }
    if (r->f) {
        for (size_t k = 0; k < r->nsel; k++)
            fprintf(r->f, "%s%s", k ? "," : "", cl_column_name(m, r->sel[k]));
        fputc('\n', r->f);
        if ((rc = writer_start(r))) goto out;
    } else {
        /* The metrics need e, u and v only; the bounds their columns. */
        r->plant = 1;
        for (size_t i = 0; i < s->nexpect; i++)
            if (r->expect_col[i] >= 0 && cl_column_uses_controller(m, (size_t)r->expect_col[i]))
                r->plant = 0;
    }
    *out = r;
    r = NULL;
    rc = CFII_OK;
out:
    out_free(r);
    return rc;
}

/* One row: its signals at (t, y) on the closed loop m into row, and its
 * share of the metrics and bounds. */
static cfii_status take_row(out_run *r, cl_model *m, double *row, double t, const double *y,
                            cfii_msg *msg)
{
    const scn_scenario *s = r->s;
    if (r->plant ? cl_signals_plant(m, t, y, row) : cl_signals(m, t, y, row)) {
        char bad[512];
        cl_bad(m, bad, sizeof bad);
        cfii_msgf(msg, "a signal is not finite at t = %.9g: %s", t, bad);
        return CFII_ESOLVER;
    }
    for (size_t j = 0; j < s->nsub; j++) {
        metrics *mt = &r->met[j];
        const cl_subinfo *in = &r->info[j];
        double e = row[in->col_e], u = row[in->col_u], v = row[in->col_v], ae = fabs(e);
        if (ae > mt->max_e) mt->max_e = ae;
        if (t >= r->settle && ae > mt->max_e_settle) mt->max_e_settle = ae;
        if (r->nrows) {
            double dt = t - mt->prev_t;
            mt->iae += 0.5 * dt * (fabs(mt->prev_e) + ae);
            mt->ise += 0.5 * dt * (mt->prev_e * mt->prev_e + e * e);
            if (mt->prev_t >= r->settle)
                mt->ise_settle += 0.5 * dt * (mt->prev_e * mt->prev_e + e * e);
            mt->energy += 0.5 * dt * (mt->prev_u * mt->prev_u + u * u);
            if (mt->prev_sat) mt->sat_time += dt;
        }
        mt->prev_e = e;
        mt->prev_u = u;
        mt->prev_t = t;
        mt->prev_sat = fabs(v) >= in->uM;
    }
    for (size_t i = 0; i < s->nexpect; i++) {
        const scn_expect *x = &s->expects[i];
        if (t < x->after - 1e-12 || t > x->before + 1e-12) continue;
        double a = fabs(row[r->expect_col[i]]);
        bound *b = &r->bounds[i];
        if (!b->seen || a > b->worst) {
            b->worst = a;
            b->at = t;
        }
        b->seen = 1;
    }
    r->nrows++;
    r->t_last = t;
    return CFII_OK;
}

cfii_status out_row(void *ud, double t, const double *y, cfii_msg *msg)
{
    out_run *r = ud;
    writer *w = r->w;
    if (!w) return take_row(r, r->m, r->row, t, y, msg);
    cfii_status rc = writer_failed(w, msg);
    if (rc) return rc;
    double *dst = w->block[r->fill] + w->nrows[r->fill] * (1 + w->ny);
    dst[0] = t;
    memcpy(dst + 1, y, w->ny * sizeof *y);
    const size_t n = ++w->nrows[r->fill];
    int e;
    if (!w->started && n == LAUNCH_ROWS && (e = writer_launch(w))) {
        cfii_msgf(msg, "cannot start the CSV writer: %s", strerror(e));
        return CFII_ENOMEM;
    }
    if (n < CHUNK_ROWS) return CFII_OK;
    if ((e = writer_push(r))) {
        cfii_msgf(msg, "cannot write %s: %s", csv_label(r), strerror(e));
        return CFII_EIO;
    }
    return CFII_OK;
}

cfii_status out_check_expect(const out_run *r, FILE *err, cfii_msg *msg)
{
    cfii_status rc = CFII_OK;
    size_t used = 0;
    if (msg) msg->text[0] = 0;
    for (size_t i = 0; i < r->s->nexpect; i++) {
        const scn_expect *x = &r->s->expects[i];
        const bound *b = &r->bounds[i];
        if (x->skip || (b->seen && b->worst <= x->max_abs)) continue;
        rc = CFII_EBOUND;
        char line[600];
        if (b->seen)
            snprintf(
                line, sizeof line,
                "bound failed: |%s| reaches %.6g at t = %.6g, above %.6g on [%g, %g] (by %.3g)",
                x->signal, b->worst, b->at, x->max_abs, x->after, x->before, b->worst - x->max_abs);
        else
            snprintf(line, sizeof line, "bound failed: no sample of %s on [%g, %g]", x->signal,
                     x->after, x->before);
        if (err) fprintf(err, "cfii: %s\n", line);
        if (msg && used < sizeof msg->text)
            used += (size_t)snprintf(msg->text + used, sizeof msg->text - used, "%s%s",
                                     used ? "; " : "", line);
    }
    return rc;
}

int out_csv_complete(const out_run *r)
{
    return r && r->of && !of_to_stdout(r->of) && of_complete(r->of);
}

const char *out_csv_name(const out_run *r)
{
    if (!r || !r->of || of_to_stdout(r->of)) return NULL;
    return of_name(r->of);
}

cfii_status out_close(out_run *r, out_end how, cfii_msg *msg)
{
    cfii_status rc = CFII_OK;
    if (!r->f) return CFII_OK;
    const int e = writer_stop(r);
    if (r->why) {
        /* A row whose signals are not finite ends the CSV there, as one
         * found by out_row would; without a closed loop, nothing is kept. */
        *msg = r->why_msg;
        rc = r->why;
        if (how != OUT_DISCARD) how = rc == CFII_ESOLVER ? OUT_KEEP_PARTIAL : OUT_DISCARD;
    } else if (e && how == OUT_COMMIT) {
        cfii_msgf(msg, "cannot write %s: %s", csv_label(r), strerror(e));
        how = OUT_DISCARD;
        rc = CFII_EIO;
    }
    r->f = NULL;
    cfii_msg m;
    if (how == OUT_COMMIT) {
        if ((rc = of_commit(r->of, &m))) *msg = m;
    } else if (how == OUT_KEEP_PARTIAL) {
        /* The rows so far, under NAME.partial; its failure leaves the
         * earlier status, which says why the run stopped. */
        of_keep(r->of, &m);
    } else {
        of_discard(r->of);
    }
    return rc;
}

/* Writes s as a JSON string, the bytes that start no UTF-8 sequence as
 * U+FFFD (JSON is UTF-8; a file name need not be); 1 when there were any. */
static int json_str(FILE *f, const char *s)
{
    int bad = 0;
    fputc('"', f);
    for (const char *p = s; p && *p;) {
        const unsigned char c = (unsigned char)*p;
        const size_t n = cfii_utf8_len(p);
        if (!n) {
            fputs("\\ufffd", f);
            bad = 1;
            p++;
            continue;
        }
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", c);
        else if (c < 0x20)
            fprintf(f, "\\u%04x", c);
        else
            fwrite(p, 1, n, f);
        p += n;
    }
    fputc('"', f);
    return bad;
}

/* Adds field to the comma-separated list of the fields with bytes that are
 * not UTF-8, once. */
static void note_bad(char *list, size_t size, const char *field)
{
    const size_t len = strlen(list), n = strlen(field);
    for (const char *p = list; (p = strstr(p, field)); p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ',' || !p[n])) return;
    snprintf(list + len, size - len, "%s%s", len ? ", " : "", field);
}

/* JSON has no NaN or infinity. */
static void json_num(FILE *f, double x)
{
    if (isfinite(x))
        fprintf(f, "%.10g", x);
    else
        fputs("null", f);
}

/* x as the shortest of %.15g, %.16g and %.17g that reads back as x: the
 * value itself (what `cfii check --json` gives the plot scripts, which
 * draw the limits and bounds cfii checks); null when it is not finite. */
static void json_exact(FILE *f, double x)
{
    if (!isfinite(x)) {
        fputs("null", f);
        return;
    }
    char buf[40];
    for (int p = 15; p <= 17; p++) {
        snprintf(buf, sizeof buf, "%.*g", p, x);
        if (strtod(buf, NULL) == x) break;
    }
    fputs(buf, f);
}

static void json_kx(FILE *f, const char *sep, const char *key, double x)
{
    fprintf(f, "%s\"%s\": ", sep, key);
    json_exact(f, x);
}

/* Writes `<sep>"key": "text"`; 1 when text was not all UTF-8. */
static int json_ks(FILE *f, const char *sep, const char *key, const char *text)
{
    fprintf(f, "%s\"%s\": ", sep, key);
    return json_str(f, text);
}

/* Writes `<sep>"key": x`. */
static void json_kv(FILE *f, const char *sep, const char *key, double x)
{
    fprintf(f, "%s\"%s\": ", sep, key);
    json_num(f, x);
}

void out_metrics(const out_run *r, size_t j, out_submetrics *m)
{
    const metrics *mt = &r->met[j];
    double span = r->t_last - r->settle;
    /* No sample at or after the settle time: no value (the run stopped
     * before it), not 0. */
    *m = (out_submetrics){mt->max_e,
                          r->nrows && r->t_last >= r->settle ? mt->max_e_settle : NAN,
                          mt->iae,
                          mt->ise,
                          span > 0 ? sqrt(mt->ise_settle / span) : NAN,
                          mt->sat_time,
                          mt->energy};
}

double out_t_reached(const out_run *r)
{
    return r->nrows ? r->t_last : r->s->t0;
}

cfii_status out_summary(const out_run *r, of_file *o, const out_meta *meta, cfii_msg *msg)
{
    const scn_scenario *s = r->s;
    cfii_status rc;
    FILE *f = of_stream(o);
    char nonutf8[256] = ""; /* the fields with bytes that are not UTF-8 */
    if (json_ks(f, "{\n  ", "cfii_version", meta->version))
        note_bad(nonutf8, sizeof nonutf8, "cfii_version");
    json_ks(f, ",\n  ", "sundials_version", integ_sundials_version());
    if (json_ks(f, ",\n  ", "scenario", s->path)) note_bad(nonutf8, sizeof nonutf8, "scenario");
    fprintf(f, ",\n  \"scenario_sha256\": \"%s\",\n  \"overrides\": [", s->sha256);
    for (size_t i = 0; i < s->nsets; i++) {
        fputs(i ? ", " : "", f);
        if (json_str(f, s->sets[i])) note_bad(nonutf8, sizeof nonutf8, "overrides");
    }
    fprintf(f, "],\n  \"status\": ");
    json_str(f, meta->status);
    if (meta->message && json_ks(f, ",\n  ", "message", meta->message))
        note_bad(nonutf8, sizeof nonutf8, "message");
    json_kv(f, ",\n  ", "t_start", s->t0);
    json_kv(f, ",\n  ", "t_end", s->tend);
    json_kv(f, ",\n  ", "t_reached", out_t_reached(r));
    fprintf(f, ",\n  \"rows\": %ld,\n  \"settle_time\": ", r->nrows);
    json_num(f, r->settle);
    json_kv(f, ",\n  ", "wall_time_s", meta->wall_time);
    fprintf(f, ",\n  \"subsystems\": {");
    for (size_t j = 0; j < s->nsub; j++) {
        out_submetrics mt;
        out_metrics(r, j, &mt);
        fprintf(f, "%s\n    ", j ? "," : "");
        if (json_str(f, r->info[j].name)) note_bad(nonutf8, sizeof nonutf8, "subsystems");
        json_kv(f, ": {", "max_abs_e", mt.max_e);
        json_kv(f, ", ", "max_abs_e_after_settle", mt.max_e_settle);
        json_kv(f, ", ", "iae", mt.iae);
        json_kv(f, ", ", "ise", mt.ise);
        json_kv(f, ", ", "rms_e_after_settle", mt.rms_settle);
        json_kv(f, ", ", "time_saturated", mt.sat_time);
        json_kv(f, ", ", "control_energy", mt.energy);
        fputc('}', f);
    }
    fprintf(f, "\n  },\n  \"expect\": [");
    for (size_t i = 0; i < s->nexpect; i++) {
        const scn_expect *x = &s->expects[i];
        const bound *b = &r->bounds[i];
        fprintf(f, "%s\n    {\"signal\": ", i ? "," : "");
        if (json_str(f, x->signal)) note_bad(nonutf8, sizeof nonutf8, "expect");
        json_kv(f, ", ", "after", x->after);
        json_kv(f, ", ", "before", x->before);
        json_kv(f, ", ", "max_abs", x->max_abs);
        json_kv(f, ", ", "observed", b->seen ? b->worst : NAN);
        json_kv(f, ", ", "at", b->seen ? b->at : NAN);
        fprintf(f, ", \"pass\": %s}",
                x->skip                             ? "null"
                : b->seen && b->worst <= x->max_abs ? "true"
                                                    : "false");
    }
    const integ_stats *st = meta->stats;
    fprintf(f,
            "%s],\n  \"solver\": {\"steps\": %ld, \"rhs_evals\": %ld, \"rhs_evals_jacobian\": %ld, "
            "\"jac_evals\": %ld, \"lin_setups\": %ld, \"nonlin_iters\": %ld, "
            "\"nonlin_conv_fails\": %ld, \"err_test_fails\": %ld, \"projections\": %ld, "
            "\"last_order\": %d, \"last_step\": ",
            s->nexpect ? "\n  " : "", st->steps, st->rhs_evals, st->rhs_evals_jac, st->jac_evals,
            st->lin_setups, st->nonlin_iters, st->nonlin_fails, st->err_fails, st->projections,
            st->order);
    json_num(f, st->last_step);
    fprintf(f,
            ", \"linear_solver\": \"%s\", \"jacobian_nonzeros\": %ld, "
            "\"jacobian_groups\": %ld, \"dense_split\": %ld, \"restarts\": %ld",
            scn_linsol_name(st->linear_solver), st->jac_nnz, st->jac_groups, st->dense_split,
            st->restarts);
    json_kv(f, ", ", "rtol", s->solver.rtol);
    json_kv(f, ", ", "atol", s->solver.atol);
    json_kv(f, ", ", "plant_tol", s->solver.plant_tol);
    json_ks(f, ", ", "v_scale", scn_vscale_name(s->solver.v_scale));
    json_kv(f, ", ", "time_total", st->time_total);
    if (s->solver.timing) {
        json_kv(f, ", ", "time_rhs", st->time_rhs);
        json_kv(f, ", ", "time_jacobian", st->time_jac);
        json_kv(f, ", ", "time_setup", st->time_setup);
        json_kv(f, ", ", "time_solve", st->time_solve);
        json_kv(f, ", ", "time_projection", st->time_projection);
    }
    fprintf(f, "}\n}\n");
    if (ferror(f)) {
        cfii_msgf(msg, "cannot write %s: %s", of_name(o), strerror(errno));
        rc = CFII_EIO;
    } else {
        rc = of_commit(o, msg);
    }
    if (!rc && nonutf8[0] && meta->diag)
        fprintf(meta->diag,
                "cfii: warning: the summary's %s: bytes that are not UTF-8, written as U+FFFD\n",
                nonutf8);
    return rc;
}

cfii_status out_resolved(const cl_model *m, const scn_scenario *s, const char *path,
                         const char *version, cfii_msg *msg)
{
    size_t *sel = NULL, nsel = 0;
    of_file *o = NULL;
    cfii_status rc = out_select(m, s, &sel, &nsel, msg);
    if (rc || (rc = of_open(path, &o, msg))) goto out;
    FILE *f = of_stream(o);
    json_ks(f, "{\n  ", "cfii_version", version);
    json_ks(f, ",\n  ", "sundials_version", integ_sundials_version());
    json_ks(f, ",\n  ", "scenario", s->path);
    fprintf(f, ",\n  \"scenario_sha256\": \"%s\",\n  \"overrides\": [", s->sha256);
    for (size_t i = 0; i < s->nsets; i++) {
        fputs(i ? ", " : "", f);
        json_str(f, s->sets[i]);
    }
    fputc(']', f);
    json_kx(f, ",\n  ", "t_start", s->t0);
    json_kx(f, ",\n  ", "t_end", s->tend);
    json_kx(f, ",\n  ", "step", s->dt);
    json_kx(f, ",\n  ", "settle_time", s->settle);
    fprintf(f, ",\n  \"precision\": %d,\n  \"columns\": [", s->precision);
    for (size_t k = 0; k < nsel; k++) {
        fputs(k ? ", " : "", f);
        json_str(f, cl_column_name(m, sel[k]));
    }
    fprintf(f, "],\n  \"subsystems\": [");
    for (size_t j = 0; j < s->nsub; j++) {
        const scn_subsystem *b = &s->subs[j];
        const scn_input *u = &s->inputs[b->input];
        fprintf(f, "%s\n    {\"name\": ", j ? "," : "");
        json_str(f, b->name);
        json_ks(f, ", ", "input", u->name);
        json_kx(f, ", ", "limit", u->limit);
        fprintf(f, ", \"order\": %d}", b->n);
    }
    fprintf(f, "\n  ],\n  \"limits\": {");
    for (size_t j = 0; j < s->nsub; j++) {
        static const char *const cols[] = {"u", "v"};
        for (int c = 0; c < 2; c++) {
            char name[600];
            snprintf(name, sizeof name, "%.500s.%s", s->subs[j].name, cols[c]);
            fputs(j || c ? ", " : "", f);
            json_str(f, name);
            fputs(": ", f);
            json_exact(f, s->inputs[s->subs[j].input].limit);
        }
    }
    fprintf(f, "},\n  \"expect\": [");
    for (size_t i = 0; i < s->nexpect; i++) {
        const scn_expect *x = &s->expects[i];
        fprintf(f, "%s\n    {\"signal\": ", i ? "," : "");
        json_str(f, x->signal);
        json_kx(f, ", ", "after", x->after);
        json_kx(f, ", ", "before", x->before);
        json_kx(f, ", ", "max_abs", x->max_abs);
        fprintf(f, ", \"checked\": %s}", x->skip ? "false" : "true");
    }
    fprintf(f, "%s]\n}\n", s->nexpect ? "\n  " : "");
    if (ferror(f)) {
        cfii_msgf(msg, "cannot write %s: %s", of_name(o), strerror(errno));
        rc = CFII_EIO;
    } else {
        rc = of_commit(o, msg);
    }
out:
    of_free(o);
    free(sel);
    return rc;
}

void out_free(out_run *r)
{
    if (!r) return;
    writer_stop(r);
    of_free(r->of);
    free(r->fbuf);
    free(r->sel);
    free(r->row);
    free(r->met);
    free(r->info);
    free(r->bounds);
    free(r->expect_col);
    free(r);
}
