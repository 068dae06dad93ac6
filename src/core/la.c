/* Small dense linear algebra for the estimator core: Cholesky, triangular
 * solves and the products the UKF needs, row-major on caller storage. */
#include "gripd/la.h"

#include <assert.h>
#include <errno.h>
#include <stddef.h>

/* The sizes instantiated with constant trip counts (the UKF's maxima). */
#define LA_UNROLL_MAX 10
#define LA_FOR_SMALL_N(X) X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10)
/* Unrolling is for the optimised builds; GCC at -O0 warns that it ignores
 * some of the annotations. */
#ifdef __OPTIMIZE__
#define LA_UNROLL _Pragma("GCC unroll 10")
#else
#define LA_UNROLL
#endif

/* The factorisation L L^T = sc A, row by row (Cholesky-Banachiewicz): row i
 * of L needs only A's row i and L's rows 0..i-1, and each entry is one dot
 * product.  Always inlined, and instantiated by la_chol_scaled for each small
 * constant n, so that the compiler sees fixed trip counts and unrolls the
 * short inner loops: for the 8 x 8 of the observer the loop overhead was more
 * than the arithmetic.  The scaling rides on the first read of each entry. */
static inline __attribute__((always_inline)) int la_chol_n(gd_real *l, const int ldl,
                                                          const gd_real *a, const int lda,
                                                          const gd_real sc, const int n,
                                                          int *ret_pivot)
{
	gd_real dinv[LA_UNROLL_MAX];
	LA_UNROLL
	for (int i = 0; i < n; i++) {
		gd_real *ri = l + (ptrdiff_t)i * ldl;
		const gd_real *ai = a + (ptrdiff_t)i * lda;
		LA_UNROLL
		for (int j = 0; j < i; j++) {
			const gd_real *rj = l + (ptrdiff_t)j * ldl;
			gd_real s = sc * ai[j];
			LA_UNROLL
			for (int k = 0; k < j; k++)
				s -= ri[k] * rj[k];
			ri[j] = s * dinv[j];
		}
		gd_real d = sc * ai[i];
		LA_UNROLL
		for (int k = 0; k < i; k++)
			d -= ri[k] * ri[k];
		/* Written so that a NaN fails the test too; an infinity is refused
		 * explicitly, so sqrt never sees either. */
		if (!(d > GD_R(0) && d <= GD_REAL_MAX)) {
			if (ret_pivot)
				*ret_pivot = i;
			return -EDOM;
		}
		const gd_real lii = GD_SQRT(d);
		ri[i] = lii;
		dinv[i] = GD_R(1) / lii;
	}
	return 0;
}

/* Any n, in place: the column-by-column form, which needs no scratch.  Its
 * arithmetic is la_chol_n's, operation for operation (the same sums in the
 * same order, the same reciprocal of each pivot), so both give the same bits. */
static int la_chol_any(gd_real *a, int n, int lda, int *ret_pivot)
{
	for (int j = 0; j < n; j++) {
		gd_real *rj = a + (ptrdiff_t)j * lda;
		gd_real d = rj[j];
		for (int k = 0; k < j; k++)
			d -= rj[k] * rj[k];
		if (!(d > GD_R(0) && d <= GD_REAL_MAX)) {
			if (ret_pivot)
				*ret_pivot = j;
			return -EDOM;
		}
		gd_real ljj = GD_SQRT(d);
		gd_real inv = GD_R(1) / ljj;
		rj[j] = ljj;
		for (int i = j + 1; i < n; i++) {
			gd_real *ri = a + (ptrdiff_t)i * lda;
			gd_real s = ri[j];
			for (int k = 0; k < j; k++)
				s -= ri[k] * rj[k];
			ri[j] = s * inv;
		}
	}
	return 0;
}

int la_chol(gd_real *a, int n, int lda, int *ret_pivot)
{
	assert(a && n >= 0 && lda >= n);
	return la_chol_any(a, n, lda, ret_pivot);
}

int la_chol_scaled(gd_real *restrict l, int ldl, const gd_real *restrict a, int lda, gd_real s,
                   int n, int *ret_pivot)
{
	assert(l && a && n >= 0 && ldl >= n && lda >= n);
	switch (n) {
#define LA_CHOL_CASE(N) \
	case N:         \
		return la_chol_n(l, ldl, a, lda, s, N, ret_pivot);
		LA_FOR_SMALL_N(LA_CHOL_CASE)
#undef LA_CHOL_CASE
	default:
		for (int i = 0; i < n; i++)
			for (int j = 0; j <= i; j++)
				l[(ptrdiff_t)i * ldl + j] = s * a[(ptrdiff_t)i * lda + j];
		return la_chol_any(l, n, ldl, ret_pivot);
	}
}

void la_solve_l(const gd_real *l, int n, int ldl, gd_real *b)
{
	for (int i = 0; i < n; i++) {
		const gd_real *ri = l + (ptrdiff_t)i * ldl;
		gd_real s = b[i];
		for (int k = 0; k < i; k++)
			s -= ri[k] * b[k];
		b[i] = s / ri[i];
	}
}

void la_symmetrise(gd_real *a, int n, int lda)
{
	for (int i = 0; i < n; i++)
		for (int j = 0; j < i; j++) {
			gd_real m = GD_R(0.5) * (a[(ptrdiff_t)i * lda + j] + a[(ptrdiff_t)j * lda + i]);
			a[(ptrdiff_t)i * lda + j] = m;
			a[(ptrdiff_t)j * lda + i] = m;
		}
}

int la_all_finite(const gd_real *v, int n)
{
	/* x - x is 0 for every finite x and NaN for a NaN or an infinity; one
	 * branch at the end instead of one per entry. */
	gd_real s = GD_R(0);
	for (int i = 0; i < n; i++)
		s += v[i] - v[i];
	return s == GD_R(0);
}

int la_lower_all_finite(const gd_real *a, int n, int lda)
{
	gd_real s = GD_R(0);
	for (int i = 0; i < n; i++) {
		const gd_real *ri = a + (ptrdiff_t)i * lda;
		for (int j = 0; j <= i; j++)
			s += ri[j] - ri[j];
	}
	return s == GD_R(0);
}

gd_real la_dot(const gd_real *x, const gd_real *y, int n)
{
	gd_real s = GD_R(0);
	for (int i = 0; i < n; i++)
		s += x[i] * y[i];
	return s;
}
