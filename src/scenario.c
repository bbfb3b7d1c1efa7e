/*
 * scenario.c: loading a scenario file (libyaml's document API) into the
 * structs of scenario.h, and freeing them.
 *
 * The file is read whole, checked for flow collections nested too deep for
 * libyaml's scanner, hashed (SHA-256, nettle) and parsed into a libyaml
 * document. `--set PATH=VALUE` overrides are applied to that document
 * (scn_set.c), remembering which nodes came from which override, so that
 * every later message can point at the file's line and column or at the
 * --set argument. The document is then walked section by section
 * (read_root, with the readers of scn_sections.c, which validate them and
 * check the Hurwitz conditions of docs/model.md sections 1 and 3).
 * The output times (scn_grid_*) come from the time section alone.
 */
#define _POSIX_C_SOURCE 200809L
#include "cfii/scenario.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <nettle/sha2.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml.h>

#include "cfii/expr.h"

#include "scn_internal.h"

/* ------------------------------------------------------------------ root */

static cfii_status read_root(rd *r, yaml_node_t *root)
{
    static const char *const keys[] = {
        "name",   "description", "parameters", "plant",   "disturbances", "controller", "time",
        "solver", "output",      "expect",     "signals", "sweep",        NULL};
    yaml_node_t *vals[12];
    cfii_status rc = scn_get_map(r, root, "the scenario", keys, vals);
    if (rc) return rc;
    if (vals[0] && (rc = scn_get_str(r, vals[0], "name", &r->s->name))) return rc;
    if (vals[1] && vals[1]->type != YAML_SCALAR_NODE)
        return scn_err(r, vals[1], "description must be text");
    if (vals[2] && (rc = scn_read_parameters(r, vals[2]))) return rc;
    if (!vals[3]) return scn_err(r, root, "missing required section 'plant'");
    if ((rc = scn_read_plant(r, vals[3]))) return rc;
    if (vals[4] && (rc = scn_read_disturbances(r, vals[4]))) return rc;
    if (vals[10] && (rc = scn_read_signals(r, vals[10]))) return rc;
    if (!vals[6]) return scn_err(r, root, "missing required section 'time'");
    if ((rc = scn_read_time(r, vals[6]))) return rc;
    if (!vals[5]) return scn_err(r, root, "missing required section 'controller'");
    if ((rc = scn_read_controller(r, vals[5]))) return rc;
    if (vals[7] && (rc = scn_read_solver(r, vals[7]))) return rc;
    if (vals[8] && (rc = scn_read_output(r, vals[8]))) return rc;
    if (vals[9] && (rc = scn_read_expect(r, vals[9]))) return rc;
    if (vals[11] && (rc = scn_read_sweep(r, vals[11]))) return rc;
    return CFII_OK;
}

/* ------------------------------------------------------------------ load */

/* Reads the whole file, at most SCN_MAX_BYTES of it (a device such as
 * /dev/zero, or a file that is no scenario, must not fill the memory). A
 * signal while opening or reading (a FIFO nobody writes) ends the wait:
 * CFII_EINTR, for the CLI's 128 + signal. */
cfii_status scn_read_file(const char *path, unsigned char **buf, size_t *len, cfii_msg *msg)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        if (errno == EINTR) {
            cfii_msgf(msg, "%s: interrupted while opening", path);
            return CFII_EINTR;
        }
        cfii_msgf(msg, "%s: cannot open: %s", path, strerror(errno));
        return CFII_EIO;
    }
    cfii_status rc = CFII_ESCENARIO;
    size_t cap = 65536, n = 0;
    unsigned char *b = NULL, *nb;
    struct stat st;
    if (!fstat(fd, &st) && S_ISREG(st.st_mode) && st.st_size > SCN_MAX_BYTES) {
        cfii_msgf(msg, "%s: larger than %d MiB, the most a scenario may hold (is it a scenario?)",
                  path, SCN_MAX_BYTES >> 20);
        goto out;
    }
    rc = CFII_ENOMEM;
    if (!(b = malloc(cap))) goto out;
    for (;;) {
        if (n == cap) {
            if (cap > SCN_MAX_BYTES) {
                cfii_msgf(msg,
                          "%s: larger than %d MiB, the most a scenario may hold (is it a "
                          "scenario?)",
                          path, SCN_MAX_BYTES >> 20);
                rc = CFII_ESCENARIO;
                goto out;
            }
            if (!(nb = realloc(b, cap *= 2))) goto out;
            b = nb;
        }
        ssize_t got = read(fd, b + n, cap - n);
        if (got < 0) {
            rc = errno == EINTR ? CFII_EINTR : CFII_EIO;
            cfii_msgf(msg,
                      rc == CFII_EINTR ? "%s: interrupted while reading%s" : "%s: cannot read: %s",
                      path, rc == CFII_EINTR ? "" : strerror(errno));
            goto out;
        }
        if (got == 0) break;
        n += (size_t)got;
    }
    if (n > SCN_MAX_BYTES) {
        cfii_msgf(msg, "%s: larger than %d MiB, the most a scenario may hold (is it a scenario?)",
                  path, SCN_MAX_BYTES >> 20);
        rc = CFII_ESCENARIO;
        goto out;
    }
    *buf = b;
    *len = n;
    b = NULL;
    rc = CFII_OK;
out:
    free(b);
    close(fd);
    return rc;
}

static void dist_free(scn_dist *d)
{
    free(d->name);
    free(d->init);
    free(d->W);
    free(d->C);
    for (int i = 0; i < d->r; i++) {
        if (d->varpi) free(d->varpi[i].src);
        if (d->snames) free(d->snames[i]);
        if (d->rates) free(d->rates[i].src);
    }
    free(d->varpi);
    free(d->snames);
    free(d->rates);
    free(d->output.src);
}

static void sub_free(scn_subsystem *b)
{
    free(b->name);
    free(b->yr.src);
    free(b->yr_dot.src);
    free(b->c);
    for (int i = 0; b->ch && i < b->n; i++) {
        scn_channel *c = &b->ch[i];
        free(c->state.src);
        for (int k = 0; c->phi && k < c->q; k++)
            free(c->phi[k].src);
        free(c->phi);
        free(c->thhat0);
        free(c->f.src);
        free(c->W);
        free(c->C);
        free(c->Gamma);
        free(c->etahf0);
    }
    free(b->ch);
}

void scn_sweep_clear(scn_sweep *w)
{
    if (!w) return;
    for (size_t i = 0; i < w->naxes; i++) {
        free(w->axes[i].path);
        for (size_t j = 0; j < w->axes[i].nvalues; j++)
            free(w->axes[i].values[j]);
        free(w->axes[i].values);
    }
    free(w->axes);
    free(w->list);
    memset(w, 0, sizeof *w);
}

void scn_free(scn_scenario *s)
{
    if (!s) return;
    for (size_t i = 0; i < s->nsets; i++)
        free(s->sets[i]);
    free(s->sets);
    for (size_t i = 0; i < s->nparam; i++)
        free(s->params[i].name);
    free(s->params);
    for (size_t i = 0; i < s->nstate; i++) {
        free(s->states[i].name);
        free(s->states[i].rate.src);
    }
    free(s->states);
    for (size_t i = 0; i < s->ninput; i++)
        free(s->inputs[i].name);
    free(s->inputs);
    for (size_t i = 0; i < s->ndist; i++)
        dist_free(&s->dists[i]);
    free(s->dists);
    for (size_t i = 0; i < s->nsub; i++)
        sub_free(&s->subs[i]);
    free(s->subs);
    for (size_t i = 0; i < s->nsignal; i++) {
        free(s->signals[i].name);
        free(s->signals[i].expr.src);
    }
    free(s->signals);
    free(s->inertia);
    free(s->inertia_inv);
    scn_sweep_clear(&s->sweep);
    for (size_t i = 0; i < s->ncolumns; i++)
        free(s->columns[i]);
    free(s->columns);
    for (size_t i = 0; i < s->nexpect; i++)
        free(s->expects[i].signal);
    free(s->expects);
    cfii_warnings_clear(&s->warnings);
    free(s->name);
    free(s->path);
    free(s);
}

cfii_status scn_load(const char *path, char *const *sets, size_t nsets, scn_scenario **out,
                     cfii_msg *msg)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    cfii_status rc = scn_read_file(path, &buf, &len, msg);
    if (!rc) rc = scn_load_buffer(path, buf, len, sets, nsets, out, msg);
    free(buf);
    return rc;
}

/* libyaml's scanner slows down quadratically with the depth of flow
 * collections ([ and {); a scenario never needs more than a few levels, so
 * deeper nesting is rejected before parsing. Quotes and comments are skipped. */

int scn_too_deep(const unsigned char *buf, size_t len, size_t *line, size_t *col)
{
    size_t depth = 0, ln = 1, c = 0;
    char quote = 0, last = 0; /* last: the line's last character but blanks, 0 at its start */
    for (size_t i = 0; i < len; i++) {
        unsigned char ch = buf[i];
        c++;
        if (ch == '\n') {
            ln++;
            c = 0;
            last = 0;
            if (quote == '#') quote = 0;
            continue;
        }
        if (quote) {
            if (quote == '"' && ch == '\\')
                i++, c++;
            else if (ch == (unsigned char)quote)
                quote = 0, last = (char)ch;
            continue;
        }
        if (ch == ' ' || ch == '\t') continue;
        /* A quote opens a quoted scalar only where a node starts (after
         * the line's indentation, ':', ',', '[', '{', '-' or '?'): in a
         * plain scalar (don't) it is a character like any other. A '#'
         * opens a comment at the start of a line or after a blank. */
        if ((ch == '"' || ch == '\'') && (!last || strchr(":,[{-?", last)))
            quote = (char)ch;
        else if (ch == '#' && (i == 0 || strchr(" \t\n", buf[i - 1])))
            quote = '#';
        else if (ch == '[' || ch == '{') {
            if (++depth > SCN_MAX_FLOW_DEPTH) {
                *line = ln;
                *col = c;
                return 1;
            }
        } else if ((ch == ']' || ch == '}') && depth) {
            depth--;
        }
        last = (char)ch;
    }
    return 0;
}

cfii_status scn_load_buffer(const char *path, const unsigned char *buf, size_t len,
                            char *const *sets, size_t nsets, scn_scenario **out, cfii_msg *msg)
{
    size_t dline, dcol;
    if (scn_too_deep(buf, len, &dline, &dcol)) {
        cfii_msgf(msg, "%s:%zu:%zu: YAML nested deeper than %d levels of [ and {", path, dline,
                  dcol, SCN_MAX_FLOW_DEPTH);
        return CFII_ESCENARIO;
    }
    cfii_status rc = CFII_ENOMEM;
    yaml_parser_t parser;
    int have_parser = 0;
    rd r = {.file = path, .msg = msg};
    scn_scenario *s = calloc(1, sizeof *s);
    if (!s) goto out;
    r.s = s;
    if (!(s->path = cfii_strdup(path))) goto out;
    if (nsets) {
        if (!(s->sets = calloc(nsets, sizeof *s->sets))) goto out;
        for (; s->nsets < nsets; s->nsets++)
            if (!(s->sets[s->nsets] = cfii_strdup(sets[s->nsets]))) goto out;
    }
    s->solver = (scn_solver){.rtol = 1e-6,
                             .atol = 1e-8,
                             .atol_v = 0,
                             .plant_tol = 0.1,
                             .max_steps = 50000,
                             .max_order = 5,
                             .nonlin_conv_coef = 0.1,
                             .max_nonlin_iters = 3,
                             .jacobian = SCN_JAC_HYBRID,
                             .newton = SCN_NEWTON_PROJECTED,
                             .linear_solver = SCN_LS_AUTO,
                             .lsetup_dgamma = 0.3,
                             .lsetup_frequency = 20,
                             .saturation_restart = 1,
                             .v_scale = SCN_VSCALE_LIMIT};
    s->precision = 10;

    struct sha256_ctx sha;
    uint8_t dig[SHA256_DIGEST_SIZE];
    sha256_init(&sha);
    sha256_update(&sha, len, buf);
    sha256_digest(&sha, sizeof dig, dig);
    for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
        snprintf(s->sha256 + 2 * i, 3, "%02x", dig[i]);

    rc = CFII_ENOMEM;
    if (!yaml_parser_initialize(&parser)) goto out;
    have_parser = 1;
    yaml_parser_set_input_string(&parser, buf, len);
    rc = CFII_ESCENARIO;
    if (!yaml_parser_load(&parser, &r.doc)) {
        if (parser.error == YAML_MEMORY_ERROR) {
            rc = CFII_ENOMEM;
            cfii_msgf(msg, "%s: out of memory while parsing", path);
        } else {
            size_t line = parser.problem_mark.line + 1, col = parser.problem_mark.column + 1;
            if (parser.error == YAML_READER_ERROR) {
                /* Encoding errors come with a byte offset, not a mark. */
                line = 1;
                col = 1;
                for (size_t i = 0; i < parser.problem_offset && i < len; i++, col++)
                    if (buf[i] == '\n') {
                        line++;
                        col = 0;
                    }
            }
            const size_t at = parser.problem_mark.index;
            if (parser.error == YAML_SCANNER_ERROR && parser.context &&
                !strcmp(parser.context, "while scanning a simple key") &&
                at - parser.context_mark.index > 1024)
                /* YAML's limit on a key written without '?' (1.2, 7.4.2). */
                cfii_msgf(msg,
                          "%s:%zu:%zu: a key longer than 1024 characters, which YAML does not "
                          "allow (or a line without its ':')",
                          path, parser.context_mark.line + 1, parser.context_mark.column + 1);
            else
                cfii_msgf(msg, "%s:%zu:%zu: YAML syntax error: %s%s%s%s", path, line, col,
                          parser.problem ? parser.problem : "malformed", parser.context ? " " : "",
                          parser.context ? parser.context : "",
                          parser.error == YAML_SCANNER_ERROR && at < len && buf[at] == '\t'
                              ? " (a tab: YAML indents with spaces only)"
                              : "");
        }
        goto out;
    }
    r.have_doc = 1;
    yaml_node_t *root = yaml_document_get_root_node(&r.doc);
    if (!root) {
        cfii_msgf(msg, "%s: the scenario is empty", path);
        goto out;
    }
    {
        yaml_document_t next;
        if (!yaml_parser_load(&parser, &next)) {
            cfii_msgf(msg, "%s:%zu:%zu: YAML syntax error: %s", path, parser.problem_mark.line + 1,
                      parser.problem_mark.column + 1,
                      parser.problem ? parser.problem : "malformed");
            goto out;
        }
        int more = yaml_document_get_root_node(&next) != NULL;
        size_t line = next.start_mark.line + 1;
        yaml_document_delete(&next);
        if (more) {
            cfii_msgf(msg, "%s:%zu:1: a scenario is one YAML document; a second one starts here",
                      path, line);
            goto out;
        }
    }
    r.nset_of = (int)(r.doc.nodes.top - r.doc.nodes.start);
    rc = CFII_ENOMEM;
    if (!(r.set_of = calloc((size_t)r.nset_of + 1, sizeof *r.set_of))) goto out;
    for (size_t i = 0; i < nsets; i++)
        if ((rc = scn_apply_set(&r, (int)i, sets[i]))) goto out;
    if ((rc = expr_symtab_new(&r.pst))) goto out;
    root = yaml_document_get_root_node(&r.doc);
    if ((rc = read_root(&r, root))) goto out;
    *out = s;
    s = NULL;
    rc = CFII_OK;
out:
    expr_symtab_free(r.pst);
    free(r.set_of);
    if (r.have_doc) yaml_document_delete(&r.doc);
    if (have_parser) yaml_parser_delete(&parser);
    scn_free(s);
    return rc;
}

/* ------------------------------------------------------------- time grid */

/* How near tend the last step of the grid must come to be moved onto it. */
static double grid_snap(const scn_scenario *s)
{
    return fmax(1e-9 * s->dt, SCN_TIME_RES * fmax(fabs(s->t0), fabs(s->tend)));
}

/* The steps of the grid, n, and whether tend is a row after t0 + n dt. */
static long grid_steps(const scn_scenario *s, int *extra)
{
    const long n = (long)floor((s->tend - s->t0) / s->dt + 1e-9);
    *extra = n == 0 || s->tend - (s->t0 + (double)n * s->dt) > grid_snap(s);
    return n;
}

long scn_grid_rows(const scn_scenario *s)
{
    int extra;
    return grid_steps(s, &extra) + 1 + extra;
}

double scn_grid_time(const scn_scenario *s, long k)
{
    int extra;
    const long n = grid_steps(s, &extra);
    if (k == 0) return s->t0;
    if (k > n || (k == n && !extra)) return s->tend;
    return s->t0 + (double)k * s->dt;
}

int scn_grid_digits(const scn_scenario *s)
{
    const long rows = scn_grid_rows(s);
    double gap = s->dt;
    if (rows >= 2) gap = fmin(gap, scn_grid_time(s, rows - 1) - scn_grid_time(s, rows - 2));
    if (rows >= 2) gap = fmin(gap, scn_grid_time(s, 1) - scn_grid_time(s, 0));
    /* %.Ng prints |t| < 10^(E+1) to a unit of 10^(E-N+1): one tenth of the
     * smallest gap at most. */
    const double big = fmax(fabs(s->t0), fabs(s->tend));
    const int need = (int)floor(log10(big)) - (int)floor(log10(gap)) + 2;
    return need > s->precision ? (need < 17 ? need : 17) : s->precision;
}
