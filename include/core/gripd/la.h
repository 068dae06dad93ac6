/* Small dense linear algebra for the estimator core, on caller storage. */
#ifndef GRIPD_LA_H
#define GRIPD_LA_H

#include "gripd/real.h"

/*
 * Conventions.  Matrices are row-major: element (i, j) of a matrix with
 * leading dimension ld is a[i * ld + j], ld >= the number of columns.  Sizes
 * are small (the UKF's compile-time maxima) and come in as plain ints.  No
 * function allocates, recurses or uses a variable-length array, and none
 * forms an explicit inverse: systems are solved with a Cholesky factor and
 * triangular substitution.  "Lower" routines read and write only the lower
 * triangle (j <= i); the strictly upper triangle is left as it was.
 */

/* In-place Cholesky factorisation A = L L^T of the symmetric matrix whose
 * lower triangle is in a (n x n, leading dimension lda).  On success the lower
 * triangle holds L (its diagonal > 0, every entry finite) and 0 is returned.
 * A pivot that is not positive, or not finite (a NaN or an infinity anywhere
 * in the lower triangle ends up in one), stops the factorisation: -EDOM is
 * returned, *ret_pivot (if not NULL) receives the 0-based index of that pivot,
 * and the lower triangle is left partly factored.  No NaN is produced by the
 * factorisation itself. */
int la_chol(gd_real *a, int n, int lda, int *ret_pivot);

/* The same factorisation of s A into separate storage: the lower triangle of
 * a (leading dimension lda) is read, L is written into the lower triangle of
 * l (ldl), which must not overlap a.  The result is that of la_chol on a copy
 * of A scaled by s, to the last bit.  The fast one: unrolled for each n up to
 * 10 (la_chol, for start-up and rare paths, is a plain loop). */
int la_chol_scaled(gd_real *restrict l, int ldl, const gd_real *restrict a, int lda, gd_real s,
                   int n, int *ret_pivot);

/* Solve L y = b in place (b has n entries, L lower triangular with a nonzero
 * diagonal, as la_chol leaves it). */
void la_solve_l(const gd_real *l, int n, int ldl, gd_real *b);

/* a := (a + a^T) / 2, exactly symmetric afterwards. */
void la_symmetrise(gd_real *a, int n, int lda);

/* 1 when all n entries of v are finite, 0 otherwise. */
int la_all_finite(const gd_real *v, int n);
/* 1 when every entry of the lower triangle of a is finite. */
int la_lower_all_finite(const gd_real *a, int n, int lda);

/* Dot product of two n-vectors. */
gd_real la_dot(const gd_real *x, const gd_real *y, int n);

#endif
