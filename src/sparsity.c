/*
 * sparsity.c: structural sparsity patterns and the Curtis-Powell-Reid column
 * grouping of the difference-quotient Jacobian. No equation of docs/model.md
 * lives here; this is the numerics behind cl_jac (docs/solver.md).
 *
 * The grouping is the greedy sequential colouring of the column-intersection
 * graph: column k gets the smallest group none of whose columns shares a row
 * with it. Its cost is the sum over rows of the square of the row's count.
 */
#include "cfii/sparsity.h"

#include <stdlib.h>

void sp_free(sp_pattern *p)
{
    if (!p) return;
    free(p->gcols);
    free(p->gptr);
    free(p->rowind);
    free(p->colptr);
    free(p);
}

/* Groups of one column each. */
void sp_ungroup(sp_pattern *p)
{
    p->ngroups = p->n;
    for (size_t k = 0; k <= p->n; k++)
        p->gptr[k] = k;
    for (size_t k = 0; k < p->n; k++)
        p->gcols[k] = k;
}

/* The most entries the greedy colouring may visit (about a second). */
#define SP_COLOUR_BUDGET 2e8

/* Greedy colouring; rows in compressed-row form with the diagonal. */
static cfii_status colour(sp_pattern *p, const size_t *rowptr, const size_t *colind)
{
    const size_t n = p->n;
    cfii_status rc = CFII_ENOMEM;
    size_t *grp = malloc((n + 1) * sizeof *grp), *seen = malloc((n + 1) * sizeof *seen);
    size_t *count = NULL;
    if (!grp || !seen) goto out;
    const size_t none = (size_t)-1;
    for (size_t k = 0; k < n; k++)
        grp[k] = none, seen[k] = none;
    size_t ng = 0;
    for (size_t k = 0; k < n; k++) {
        /* Groups of the columns that share a row with column k. */
        for (size_t a = p->colptr[k]; a < p->colptr[k + 1]; a++) {
            size_t i = p->rowind[a];
            for (size_t b = rowptr[i]; b < rowptr[i + 1]; b++) {
                size_t c = colind[b];
                if (grp[c] != none) seen[grp[c]] = k;
            }
        }
        size_t g = 0;
        while (g < ng && seen[g] == k)
            g++;
        grp[k] = g;
        if (g == ng) ng++;
    }
    if (!(count = calloc(ng + 1, sizeof *count))) goto out;
    for (size_t k = 0; k < n; k++)
        count[grp[k] + 1]++;
    for (size_t g = 0; g < ng; g++)
        count[g + 1] += count[g];
    for (size_t g = 0; g <= ng; g++)
        p->gptr[g] = count[g];
    for (size_t k = 0; k < n; k++)
        p->gcols[count[grp[k]]++] = k;
    p->ngroups = ng;
    rc = CFII_OK;
out:
    free(count);
    free(seen);
    free(grp);
    return rc;
}

cfii_status sp_from_rows(size_t n, const size_t *rowptr, const size_t *colind, sp_pattern **out)
{
    cfii_status rc = CFII_ENOMEM;
    sp_pattern *p = calloc(1, sizeof *p);
    size_t *rp = NULL, *ci = NULL, *next = NULL;
    if (!p) goto out;
    p->n = n;
    /* Rows with the diagonal added where it is missing. */
    const size_t given = rowptr[n];
    if (!(rp = malloc((n + 1) * sizeof *rp)) || !(ci = malloc((given + n + 1) * sizeof *ci)))
        goto out;
    size_t nnz = 0;
    for (size_t i = 0; i < n; i++) {
        rp[i] = nnz;
        int diag = 0;
        for (size_t b = rowptr[i]; b < rowptr[i + 1]; b++) {
            ci[nnz++] = colind[b];
            diag |= colind[b] == i;
        }
        if (!diag) ci[nnz++] = i;
    }
    rp[n] = nnz;
    p->nnz = nnz;
    /* Transposed into columns; rows come out ascending. */
    if (!(p->colptr = calloc(n + 1, sizeof *p->colptr)) ||
        !(p->rowind = malloc((nnz + 1) * sizeof *p->rowind)) ||
        !(next = malloc((n + 1) * sizeof *next)) ||
        !(p->gptr = malloc((n + 1) * sizeof *p->gptr)) ||
        !(p->gcols = malloc((n + 1) * sizeof *p->gcols)))
        goto out;
    for (size_t b = 0; b < nnz; b++)
        p->colptr[ci[b] + 1]++;
    for (size_t k = 0; k < n; k++)
        p->colptr[k + 1] += p->colptr[k];
    for (size_t k = 0; k < n; k++)
        next[k] = p->colptr[k];
    for (size_t i = 0; i < n; i++)
        for (size_t b = rp[i]; b < rp[i + 1]; b++)
            p->rowind[next[ci[b]]++] = i;
    /* The colouring visits, for every column, every row it has, and every
     * entry of those rows: cubic in n for a dense pattern (one subsystem of
     * hundreds of channels, whose every virtual control depends on all the
     * earlier ones), where it would find about n groups anyway. Past a
     * budget, each column is a group of its own. */
    double work = 0;
    for (size_t k = 0; k < n; k++)
        for (size_t a = p->colptr[k]; a < p->colptr[k + 1]; a++)
            work += (double)(rp[p->rowind[a] + 1] - rp[p->rowind[a]]);
    if (work > SP_COLOUR_BUDGET)
        sp_ungroup(p);
    else if ((rc = colour(p, rp, ci)))
        goto out;
    rc = CFII_OK;
    *out = p;
    p = NULL;
out:
    free(next);
    free(ci);
    free(rp);
    sp_free(p);
    return rc;
}
