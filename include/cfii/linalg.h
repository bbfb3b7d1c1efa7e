/*
 * linalg.h: the small dense linear algebra the load-time checks need,
 * delegated to LAPACK.
 */
#ifndef CFII_LINALG_H
#define CFII_LINALG_H

#include "cfii/error.h"

/* Largest real part of the eigenvalues of the n x n row-major matrix A (LAPACK dgeev). */
cfii_status la_max_real_eig(const double *A, int n, double *maxre);

/* Companion matrix (48) of the paper for c_1..c_{m}: A[i][0] = -c_i, A[i][i+1] = 1.
 * out must hold m*m doubles. */
void la_companion(const double *c, int m, double *out);

/* Inverse of a symmetric positive-definite n x n matrix (LAPACK dpotrf and
 * dpotri). Returns CFII_ESCENARIO when A is not positive definite. */
cfii_status la_spd_inverse(const double *A, int n, double *inv);

/* LU factorisation with partial pivoting of the n x n column-major matrix a,
 * in place (LAPACK dgetrf); returns LAPACK's info (0: ok, > 0: singular). */
int la_lu_factor(double *a, int n, int *piv);

/* Solves with the factors of la_lu_factor, b overwritten by x (LAPACK dgetrs). */
int la_lu_solve(const double *a, int n, const int *piv, double *b);

#endif
