/*
 * run.c: one run of a scenario from file to CSV, summary and bound checks
 * (the sequence of scenario.c, closedloop.c, integrator.c and output.c), with
 * an optional progress bar of the simulated time.
 */
#define _POSIX_C_SOURCE 200809L
#include "cfii/run.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cfii/closedloop.h"
#include "cfii/scenario.h"

typedef struct progress {
    out_run *r;
    FILE *tty; /* NULL: no bar */
    double t0, tend, last;
    const volatile int *stop;
} progress;

static cfii_status on_output(void *ud, double t, const double *y, cfii_msg *msg)
{
    progress *p = ud;
    cfii_status rc = out_row(p->r, t, y, msg);
    if (!rc && p->stop && *p->stop) {
        cfii_msgf(msg, "interrupted at t = %.9g", t);
        rc = CFII_EINTR;
    }
    if (p->tty) {
        double w = cfii_now();
        if (w - p->last > 0.1 || t >= p->tend) {
            int width = 40, done = (int)(width * (t - p->t0) / (p->tend - p->t0));
            fprintf(p->tty, "\r[%.*s%*s] t = %.4g / %.4g", done,
                    "########################################", width - done, "", t, p->tend);
            p->last = w;
        }
    }
    return rc;
}

void run_file(const char *scenario, char *const *sets, size_t nsets, const run_opts *o,
              run_outcome *out)
{
    scn_scenario *s = NULL;
    cl_model *m = NULL;
    out_run *r = NULL;
    of_file *sum = NULL;
    double w0 = cfii_now();
    memset(out, 0, sizeof *out);
    cfii_status rc = o->data
                         ? scn_load_buffer(scenario, o->data, o->len, sets, nsets, &s, &out->msg)
                         : scn_load(scenario, sets, nsets, &s, &out->msg);
    if (rc) goto done;
    for (size_t i = 0; o->diag && i < s->warnings.n; i++)
        fprintf(o->diag, "cfii: %s\n", s->warnings.items[i]);
    if ((rc = cl_build(s, &m, &out->msg))) goto done;
    for (size_t i = 0; o->diag && i < cl_warnings(m)->n; i++)
        fprintf(o->diag, "cfii: %s\n", cl_warnings(m)->items[i]);
    if ((rc = out_open(m, s, o->csv, &r, &out->msg))) goto done;
    /* The summary's file is made before the run, so that a summary that
     * cannot be written (a missing folder) fails the run before its CSV is
     * complete; a FIFO is opened at the end, when its reader may be there. */
    struct stat st;
    if (o->summary && !(stat(o->summary, &st) == 0 && S_ISFIFO(st.st_mode)) &&
        (rc = of_open(o->summary, &sum, &out->msg)))
        goto done;
    rc = CFII_ENOMEM;
    out->subnames = calloc(s->nsub, sizeof *out->subnames);
    out->metrics = calloc(s->nsub, sizeof *out->metrics);
    if (!out->subnames || !out->metrics) goto done;
    out->nsub = s->nsub;
    for (size_t j = 0; j < s->nsub; j++)
        if (!(out->subnames[j] = cfii_strdup(s->subs[j].name))) goto done;

    progress p = {r, o->progress ? o->diag : NULL, s->t0, s->tend, 0, o->stop};
    rc = integ_run(m, s, on_output, &p, &out->stats, &out->msg);
    if (rc == CFII_ESOLVER || rc == CFII_EINTR) cfii_msg_prefix(&out->msg, "%s: ", scenario);
    if (p.tty) fputc('\n', p.tty);
    cfii_msg cmsg;
    cfii_status rc_close = out_close(r,
                                     rc == CFII_OK                            ? OUT_COMMIT
                                     : rc == CFII_ESOLVER || rc == CFII_EINTR ? OUT_KEEP_PARTIAL
                                                                              : OUT_DISCARD,
                                     &cmsg);
    if (rc_close && (!rc || rc_close == CFII_ESOLVER)) {
        if (rc_close == CFII_ESOLVER) cfii_msg_prefix(&cmsg, "%s: ", scenario);
        rc = rc_close;
        out->msg = cmsg;
    }
    out->wall_time = cfii_now() - w0;
    out->t_reached = out_t_reached(r);
    for (size_t j = 0; j < s->nsub; j++) {
        out_metrics(r, j, &out->metrics[j]);
        /* An input at its limit most of the run: the loop ran open, which
         * an otherwise clean exit would not say. */
        const double span = out->t_reached - s->t0, sat = out->metrics[j].sat_time;
        if (o->diag && span > 0 && sat > 0.5 * span)
            fprintf(
                o->diag,
                "cfii: warning: subsystem '%s': its input was at its limit for %.0f %% of the "
                "run (%g of %g s): the loop ran open; a larger limit, smaller gains or a larger "
                "h (docs/tutorial.md, section 7)\n",
                s->subs[j].name, 100 * sat / span, sat, span);
    }
    out->nexpect = 0;
    for (size_t i = 0; i < s->nexpect; i++)
        out->nexpect += !s->expects[i].skip;
    cfii_msg bmsg = {{0}};
    cfii_status rc_bound = rc ? CFII_OK : out_check_expect(r, o->diag, &bmsg);
    if (o->summary) {
        cfii_msg smsg;
        out_meta meta = {rc ? cfii_status_str(rc) : cfii_status_str(rc_bound),
                         out->wall_time,
                         &out->stats,
                         o->version,
                         rc ? out->msg.text : rc_bound ? bmsg.text : NULL,
                         o->diag};
        /* A signal that came before the FIFO's open would not end its
         * wait: the run is interrupted already. */
        cfii_status rs = CFII_OK;
        if (!sum && o->stop && *o->stop) {
            cfii_msgf(&smsg, "interrupted before opening %s", o->summary);
            rs = CFII_EINTR;
        } else if (!sum) {
            rs = of_open(o->summary, &sum, &smsg);
        }
        if (!rs) rs = out_summary(r, sum, &meta, &smsg);
        if (rs && !rc) {
            rc = rs;
            out->msg = smsg;
        }
    }
    if (out_csv_name(r) && !(out->csv_name = cfii_strdup(out_csv_name(r)))) rc = CFII_ENOMEM;
    out->csv_complete = out_csv_complete(r);
    if (!rc && rc_bound) {
        rc = rc_bound;
        out->msg = bmsg; /* which bounds failed, and by how much */
    }
done:
    if (!out->wall_time) out->wall_time = cfii_now() - w0;
    out->status = rc;
    of_free(sum);
    out_free(r);
    cl_free(m);
    scn_free(s);
}

void run_outcome_clear(run_outcome *out)
{
    if (!out) return;
    for (size_t j = 0; out->subnames && j < out->nsub; j++)
        free(out->subnames[j]);
    free(out->subnames);
    free(out->metrics);
    free(out->csv_name);
    memset(out, 0, sizeof *out);
}
