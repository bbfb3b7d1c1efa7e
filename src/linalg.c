/*
 * linalg.c: eigenvalues through LAPACK's dgeev, used for the Hurwitz checks of
 * the auxiliary system (48) and of the observers' W - Gamma C, and the
 * Cholesky-based inverse of the input-inertia matrix M (docs/model.md section 6),
 * and the dense LU factorisation and solves of the integrator's linear solver.
 */
#include "cfii/linalg.h"

#include <stdlib.h>
#include <string.h>

extern void dgeev_(const char *jobvl, const char *jobvr, const int *n, double *a, const int *lda,
                   double *wr, double *wi, double *vl, const int *ldvl, double *vr, const int *ldvr,
                   double *work, const int *lwork, int *info);

extern void dgetrf_(const int *m, const int *n, double *a, const int *lda, int *ipiv, int *info);
extern void dgetrs_(const char *trans, const int *n, const int *nrhs, const double *a,
                    const int *lda, const int *ipiv, double *b, const int *ldb, int *info);

int la_lu_factor(double *a, int n, int *piv)
{
    int info = 0;
    dgetrf_(&n, &n, a, &n, piv, &info);
    return info;
}

int la_lu_solve(const double *a, int n, const int *piv, double *b)
{
    int info = 0, one = 1;
    dgetrs_("N", &n, &one, a, &n, piv, b, &n, &info);
    return info;
}

extern void dpotrf_(const char *uplo, const int *n, double *a, const int *lda, int *info);
extern void dpotri_(const char *uplo, const int *n, double *a, const int *lda, int *info);

cfii_status la_spd_inverse(const double *A, int n, double *inv)
{
    int info = 0;
    double *a = malloc(sizeof(double) * (size_t)(n * n));
    if (!a) return CFII_ENOMEM;
    memcpy(a, A, sizeof(double) * (size_t)(n * n));
    dpotrf_("L", &n, a, &n, &info);
    if (info == 0) dpotri_("L", &n, a, &n, &info);
    if (info == 0) {
        /* dpotri fills one triangle (column-major "L" is the row-major upper one). */
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++)
                inv[i * n + j] = j >= i ? a[i * n + j] : a[j * n + i];
    }
    free(a);
    return info == 0 ? CFII_OK : CFII_ESCENARIO;
}

cfii_status la_max_real_eig(const double *A, int n, double *maxre)
{
    cfii_status rc = CFII_ENOMEM;
    int lwork = 8 * n + 16, info = 0, one = 1;
    double *a = malloc(sizeof(double) * (size_t)(n * n + 2 * n + lwork));
    if (!a) goto out;
    double *wr = a + n * n, *wi = wr + n, *work = wi + n, dummy = 0;
    /* LAPACK is column-major: pass the transpose, which has the same eigenvalues. */
    for (int i = 0; i < n * n; i++)
        a[i] = A[i];
    dgeev_("N", "N", &n, a, &n, wr, wi, &dummy, &one, &dummy, &one, work, &lwork, &info);
    rc = CFII_ESCENARIO;
    if (info != 0) goto out;
    double m = wr[0];
    for (int i = 1; i < n; i++)
        if (wr[i] > m) m = wr[i];
    *maxre = m;
    rc = CFII_OK;
out:
    free(a);
    return rc;
}

void la_companion(const double *c, int m, double *out)
{
    for (int i = 0; i < m * m; i++)
        out[i] = 0;
    for (int i = 0; i < m; i++) {
        out[i * m] = -c[i];
        if (i + 1 < m) out[i * m + i + 1] = 1;
    }
}
