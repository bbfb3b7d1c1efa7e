/*
 * linalg.c: eigenvalues through LAPACK's dgeev, used for the Hurwitz checks of
 * the auxiliary system (48) and of the observers' W - Gamma C.
 */
#include "cfii/linalg.h"

#include <stdlib.h>

extern void dgeev_(const char *jobvl, const char *jobvr, const int *n, double *a, const int *lda,
                   double *wr, double *wi, double *vl, const int *ldvl, double *vr, const int *ldvr,
                   double *work, const int *lwork, int *info);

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
