/*
 * integ_dense.c: cfii's dense linear solvers for CVODE's Newton matrix
 * I - gamma J (docs/solver.md): SUNDIALS' dense LU in two diagonal blocks
 * when some states do not depend on every other (the autonomous states split
 * off, in the order of the matrix that integrator.c scatters the Jacobian
 * into), LAPACK's LU, and integ_dense_solve, the same solvers for the tests.
 */
#include "cfii/integrator.h"

#include "cfii/linalg.h"

#include <stdlib.h>
#include <string.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_dense.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "integ_internal.h"
#include "sundials_compat.h"

/* ---------------------------------------- LAPACK as CVODE's linear solver */

/* A SUNLinearSolver over LAPACK's dgetrf/dgetrs (the one cfii is linked
 * with), on CVODE's dense matrix, in place. */
typedef struct lapls {
    long lastflag; /* first: direct_lastflag reads it */
    int n;
    int *piv;
} lapls;

#define LAP(ls) ((lapls *)(ls)->content)

static int lap_setup(SUNLinearSolver ls, SUNMatrix A)
{
    lapls *l = LAP(ls);
    int info = la_lu_factor(SUNDenseMatrix_Data(A), l->n, l->piv);
    l->lastflag = info;
    return info > 0 ? SUNLS_LUFACT_FAIL : info < 0 ? CFII_LS_FAIL_UNREC : CFII_LS_SUCCESS;
}

static int lap_solve(SUNLinearSolver ls, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    (void)tol;
    lapls *l = LAP(ls);
    N_VScale(1.0, b, x);
    int info = la_lu_solve(SUNDenseMatrix_Data(A), l->n, l->piv, N_VGetArrayPointer(x));
    l->lastflag = info;
    return info ? CFII_LS_FAIL_UNREC : CFII_LS_SUCCESS;
}

static int lap_free(SUNLinearSolver ls)
{
    if (!ls) return CFII_LS_SUCCESS;
    if (ls->content) {
        free(LAP(ls)->piv);
        free(ls->content);
        ls->content = NULL;
    }
    SUNLinSolFreeEmpty(ls);
    return CFII_LS_SUCCESS;
}

static SUNLinearSolver lap_new(int n, SUNContext ctx)
{
    SUNLinearSolver ls = SUNLinSolNewEmpty(ctx);
    if (!ls) return NULL;
    lapls *l = calloc(1, sizeof *l);
    ls->content = l;
    if (!l || !(l->piv = calloc((size_t)n, sizeof *l->piv))) {
        lap_free(ls);
        return NULL;
    }
    l->n = n;
    integ_direct_ops(ls, lap_setup, lap_solve, lap_free);
    return ls;
}

/* ------------- dense LU in two blocks: the autonomous states split off */

/* With the states ordered so that the autonomous ones come last (S: those
 * that do not depend on every other state, such as the exosystems', or a
 * subsystem that the others feed but that sees none of them), the Newton
 * matrix I - gamma J is block upper triangular, [A_RR A_RS; 0 A_SS]:
 * linsys_fn (integrator.c) scatters it in that order, each diagonal block
 * is factored in place by SUNDIALS' dense LU, and a solve is A_SS x_S = b_S,
 * then A_RR x_R = b_R - A_RS x_S. */
typedef struct splitls {
    long lastflag;       /* first: direct_lastflag reads it */
    sunindextype n, nr;  /* all states, and those of R (S is the rest) */
    size_t *iperm;       /* the state of each row and column of the matrix */
    double **cr, **cs;   /* column pointers of A_RR and A_SS into the matrix */
    sunindextype *piv;   /* pivots: R's, then S's */
    size_t ncoup, *coup; /* A_RS's entries: (row, column) in the matrix */
    double *tmp;
} splitls;

#define SPL(ls) ((splitls *)(ls)->content)

static int split_setup(SUNLinearSolver ls, SUNMatrix A)
{
    splitls *p = SPL(ls);
    double *D = SUNDenseMatrix_Data(A);
    const sunindextype n = p->n, nr = p->nr, ns = n - nr;
    for (sunindextype j = 0; j < nr; j++)
        p->cr[j] = D + j * n;
    for (sunindextype j = 0; j < ns; j++)
        p->cs[j] = D + (nr + j) * n + nr;
    sunindextype f = SUNDlsMat_denseGETRF(p->cr, nr, nr, p->piv);
    if (!f && (f = SUNDlsMat_denseGETRF(p->cs, ns, ns, p->piv + nr))) f += nr;
    p->lastflag = (long)f;
    return f ? SUNLS_LUFACT_FAIL : CFII_LS_SUCCESS;
}

static int split_solve(SUNLinearSolver ls, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    (void)tol;
    splitls *p = SPL(ls);
    const double *D = SUNDenseMatrix_Data(A), *in = N_VGetArrayPointer(b);
    double *out = N_VGetArrayPointer(x), *w = p->tmp;
    const sunindextype n = p->n, nr = p->nr;
    for (sunindextype q = 0; q < n; q++)
        w[q] = in[p->iperm[q]];
    SUNDlsMat_denseGETRS(p->cs, n - nr, p->piv + nr, w + nr);
    for (size_t k = 0; k < p->ncoup; k++) {
        const size_t r = p->coup[2 * k], c = p->coup[2 * k + 1];
        w[r] -= D[c * (size_t)n + r] * w[c];
    }
    SUNDlsMat_denseGETRS(p->cr, nr, p->piv, w);
    for (sunindextype q = 0; q < n; q++)
        out[p->iperm[q]] = w[q];
    p->lastflag = 0;
    return CFII_LS_SUCCESS;
}

static int split_free(SUNLinearSolver ls)
{
    if (!ls) return CFII_LS_SUCCESS;
    splitls *p = ls->content;
    if (p) {
        free(p->iperm);
        free(p->cr);
        free(p->piv);
        free(p->coup);
        free(p->tmp);
        free(p);
        ls->content = NULL;
    }
    SUNLinSolFreeEmpty(ls);
    return CFII_LS_SUCCESS;
}

/* The rows of the pattern (ny x ny, compressed columns, nnz = colptr[ny]
 * entries), its transpose: row r's entries are rp[r]..rp[r+1] of rcol,
 * their columns in ascending order, and of rent, their places in the
 * compressed columns. Returns 0, or 1 when out of memory (nothing set). */
int integ_pattern_rows(size_t ny, const size_t *colptr, const size_t *rowind, size_t **rp,
                       size_t **rcol, size_t **rent)
{
    const size_t nnz = colptr[ny];
    size_t *p = calloc(ny + 2, sizeof *p), *c = malloc((nnz + 1) * sizeof *c);
    size_t *e = malloc((nnz + 1) * sizeof *e);
    if (!p || !c || !e) {
        free(p), free(c), free(e);
        return 1;
    }
    /* Counts into p[r + 2], starts into p[r + 1] as rows fill, then p[r]. */
    for (size_t k = 0; k < nnz; k++)
        p[rowind[k] + 2]++;
    for (size_t r = 0; r < ny; r++)
        p[r + 2] += p[r + 1];
    for (size_t col = 0; col < ny; col++)
        for (size_t k = colptr[col]; k < colptr[col + 1]; k++) {
            const size_t q = p[rowind[k] + 1]++;
            c[q] = col;
            e[q] = k;
        }
    *rp = p, *rcol = c, *rent = e;
    return 0;
}

/* Marks in inS the autonomous states of the pattern, given by its rows:
 * those that do not depend, through any chain of entries, on every state.
 * Together they are closed: their rows have entries in their own columns
 * only. Returns how many, or -1 when out of memory. */
static long autonomous_states(size_t ny, const size_t *rp, const size_t *rcol, unsigned char *inS)
{
    /* A depth-first search from each state over the columns of the rows it
     * reaches. */
    long k = -1;
    size_t *stack = malloc((ny + 1) * sizeof *stack);
    unsigned char *seen = malloc(ny + 1);
    if (!stack || !seen) goto out;
    k = 0;
    for (size_t i = 0; i < ny; i++) {
        memset(seen, 0, ny);
        size_t top = 0, nseen = 1;
        seen[i] = 1;
        stack[top++] = i;
        while (top && nseen < ny) {
            const size_t r = stack[--top];
            for (size_t e = rp[r]; e < rp[r + 1]; e++)
                if (!seen[rcol[e]]) {
                    seen[rcol[e]] = 1;
                    nseen++;
                    stack[top++] = rcol[e];
                }
        }
        inS[i] = nseen < ny;
        k += inS[i];
    }
out:
    free(stack);
    free(seen);
    return k;
}

/* The split solver over perm (the autonomous states last, ns of them) for
 * the pattern, or NULL when out of memory. */
static SUNLinearSolver split_new(size_t ny, size_t ns, const size_t *perm, const size_t *colptr,
                                 const size_t *rowind, SUNContext ctx)
{
    SUNLinearSolver ls = SUNLinSolNewEmpty(ctx);
    if (!ls) return NULL;
    splitls *p = calloc(1, sizeof *p);
    ls->content = p;
    const size_t nr = ny - ns;
    size_t ncoup = 0;
    for (size_t c = 0; c < ny; c++)
        for (size_t e = colptr[c]; e < colptr[c + 1]; e++)
            ncoup += perm[c] >= nr && perm[rowind[e]] < nr;
    if (!p || !(p->iperm = malloc(ny * sizeof *p->iperm)) ||
        !(p->cr = malloc(ny * sizeof *p->cr)) || !(p->piv = malloc(ny * sizeof *p->piv)) ||
        !(p->coup = malloc((2 * ncoup + 1) * sizeof *p->coup)) ||
        !(p->tmp = malloc(ny * sizeof *p->tmp))) {
        split_free(ls);
        return NULL;
    }
    p->n = (sunindextype)ny;
    p->nr = (sunindextype)nr;
    p->cs = p->cr + nr;
    for (size_t i = 0; i < ny; i++)
        p->iperm[perm[i]] = i;
    for (size_t c = 0; c < ny; c++)
        for (size_t e = colptr[c]; e < colptr[c + 1]; e++)
            if (perm[c] >= nr && perm[rowind[e]] < nr) {
                p->coup[2 * p->ncoup] = perm[rowind[e]];
                p->coup[2 * p->ncoup + 1] = perm[c];
                p->ncoup++;
            }
    integ_direct_ops(ls, split_setup, split_solve, split_free);
    return ls;
}

/* The order of the dense Newton matrix for the pattern (its columns and,
 * from integ_pattern_rows, its rows): with split, the autonomous states last, *ns
 * of them (0 when none are, or all), else the states' own; perm (ny) takes
 * each state to its row and column there, pos (nnz) each entry of the
 * pattern to its place in the column-major matrix. Returns 0, or 1 when out
 * of memory. */
int integ_dense_order(size_t ny, const size_t *colptr, const size_t *rowind, const size_t *rp,
                      const size_t *rcol, int split, size_t *perm, size_t *pos, size_t *ns)
{
    unsigned char *inS = calloc(ny + 1, 1);
    if (!inS) return 1;
    long k = split ? autonomous_states(ny, rp, rcol, inS) : 0;
    if (k < 0) {
        free(inS);
        return 1;
    }
    *ns = k > 0 && (size_t)k < ny ? (size_t)k : 0;
    for (size_t i = 0, kr = 0, ks = ny - *ns; i < ny; i++)
        perm[i] = *ns && inS[i] ? ks++ : kr++;
    free(inS);
    for (size_t c = 0; c < ny; c++)
        for (size_t e = colptr[c]; e < colptr[c + 1]; e++)
            pos[e] = perm[c] * ny + perm[rowind[e]];
    return 0;
}

/* The dense linear solver on A in the order of integ_dense_order: split in two
 * when ns > 0, else LAPACK's or SUNDIALS' LU. NULL when out of memory. */
SUNLinearSolver integ_dense_new(scn_linsol lsk, size_t ny, size_t ns, const size_t *perm,
                                const size_t *colptr, const size_t *rowind, N_Vector y, SUNMatrix A,
                                SUNContext ctx)
{
    if (ns) return split_new(ny, ns, perm, colptr, rowind, ctx);
    return lsk == SCN_LS_LAPACK ? lap_new((int)ny, ctx) : SUNLinSol_Dense(y, A, ctx);
}

cfii_status integ_dense_solve(size_t ny, const size_t *colptr, const size_t *rowind,
                              const double *a, const double *b, double *x, size_t *split)
{
    cfii_status rc = CFII_ENOMEM;
    SUNContext ctx = NULL;
    N_Vector vb = NULL, vx = NULL;
    SUNMatrix A = NULL;
    SUNLinearSolver LS = NULL;
    const size_t nnz = colptr[ny];
    size_t *perm = malloc((ny + 1) * sizeof *perm), *pos = malloc((nnz + 1) * sizeof *pos), ns;
    size_t *rp = NULL, *rcol = NULL, *rent = NULL;
    if (!perm || !pos || integ_pattern_rows(ny, colptr, rowind, &rp, &rcol, &rent) ||
        SUNContext_Create(CFII_COMM_NULL, &ctx))
        goto out;
    if (!(vb = N_VNew_Serial((sunindextype)ny, ctx)) || !(vx = N_VClone(vb)) ||
        !(A = SUNDenseMatrix((sunindextype)ny, (sunindextype)ny, ctx)))
        goto out;
    if (integ_dense_order(ny, colptr, rowind, rp, rcol, 1, perm, pos, &ns)) goto out;
    double *D = SUNDenseMatrix_Data(A);
    for (size_t c = 0; c < ny; c++)
        for (size_t r = 0; r < ny; r++)
            D[perm[c] * ny + perm[r]] = a[c * ny + r];
    memcpy(N_VGetArrayPointer(vb), b, ny * sizeof *b);
    if (!(LS = integ_dense_new(SCN_LS_DENSE, ny, ns, perm, colptr, rowind, vb, A, ctx))) goto out;
    rc = CFII_ESOLVER;
    if (SUNLinSolInitialize(LS) || SUNLinSolSetup(LS, A) || SUNLinSolSolve(LS, A, vx, vb, 0))
        goto out;
    memcpy(x, N_VGetArrayPointer(vx), ny * sizeof *x);
    *split = ns;
    rc = CFII_OK;
out:
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (vx) N_VDestroy(vx);
    if (vb) N_VDestroy(vb);
    if (ctx) SUNContext_Free(&ctx);
    free(perm);
    free(pos);
    free(rp);
    free(rcol);
    free(rent);
    return rc;
}
