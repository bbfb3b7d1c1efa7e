/*
 * sparsity.h: a structural sparsity pattern in compressed-column form and its
 * column grouping for difference quotients (Curtis, Powell and Reid, 1974):
 * columns that share no row go into one group, so one right-hand side per
 * group gives every column of the group.
 */
#ifndef CFII_SPARSITY_H
#define CFII_SPARSITY_H

#include <stddef.h>

#include "cfii/error.h"

typedef struct sp_pattern {
    size_t n, nnz;
    size_t *colptr; /* n + 1 */
    size_t *rowind; /* nnz, ascending within each column */
    size_t ngroups;
    size_t *gptr;  /* ngroups + 1 */
    size_t *gcols; /* n: the columns of group g are gcols[gptr[g] .. gptr[g+1]) */
} sp_pattern;

/* Builds the pattern of an n x n matrix from its rows in compressed-row form
 * (row i has the columns colind[rowptr[i] .. rowptr[i+1]), in any order,
 * without repeats), adds the diagonal, and groups the columns greedily in
 * their natural order. */
cfii_status sp_from_rows(size_t n, const size_t *rowptr, const size_t *colind, sp_pattern **out);

/* Every column in a group of its own (the plain difference quotient). */
void sp_ungroup(sp_pattern *p);

void sp_free(sp_pattern *p);

#endif
