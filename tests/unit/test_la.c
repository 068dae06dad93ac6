/* Unit tests of the small dense linear algebra (la_): Cholesky on random SPD
 * matrices and its refusal of others, the triangular solve, the helpers the
 * UKF uses. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "gripd/la.h"
#include "gripd/ukf.h"
#include "test_rng.h"

/* Every size up to the UKF's maximum (each has its own unrolled Cholesky), and
 * two past it (the generic path). */
#define N (UKF_NX_MAX + 2)
#define TRIALS 200 /* random matrices per size */

#ifdef GRIPD_REAL_FLOAT
#define TOL 2e-5 /* relative, about 200 ulps of float */
#else
#define TOL 1e-13
#endif

static struct test_rng rng;

static int setup(void **state)
{
	(void)state;
	rng.s = test_seed("test_la", (uint64_t)time(NULL));
	return 0;
}

/* A = B B^T + c I with B uniform in [-1, 1]: SPD, condition number bounded
 * by (n + c) / c roughly. */
static void random_spd(gd_real *a, int n, int lda, double c)
{
	double b[N * N];
	for (int i = 0; i < n * n; i++)
		b[i] = test_rng_range(&rng, -1.0, 1.0);
	for (int i = 0; i < n; i++)
		for (int j = 0; j < n; j++) {
			double s = i == j ? c : 0.0;
			for (int k = 0; k < n; k++)
				s += b[i * n + k] * b[j * n + k];
			a[i * lda + j] = (gd_real)s;
		}
}

static double max_abs(const gd_real *a, int n, int lda)
{
	double m = 0.0;
	for (int i = 0; i < n; i++)
		for (int j = 0; j < n; j++)
			m = fmax(m, fabs((double)a[i * lda + j]));
	return m;
}

static void test_chol_random_spd(void **state)
{
	(void)state;
	for (int n = 1; n <= N; n++) {
		for (int t = 0; t < TRIALS; t++) {
			/* A leading dimension larger than n, to exercise it. */
			const int lda = N + 1;
			gd_real a[N * (N + 1)], f[N * (N + 1)];
			random_spd(a, n, lda, 0.1);
			/* Poison the upper triangle of the copy: it must not be read
			 * nor written. */
			memcpy(f, a, sizeof(a));
			for (int i = 0; i < n; i++)
				for (int j = i + 1; j < n; j++)
					f[i * lda + j] = GD_R(12345);
			int piv = -7;
			assert_int_equal(la_chol(f, n, lda, &piv), 0);
			assert_int_equal(piv, -7);
			const double scale = max_abs(a, n, lda);
			for (int i = 0; i < n; i++) {
				assert_true(f[i * lda + i] > 0);
				for (int j = i + 1; j < n; j++)
					assert_true(f[i * lda + j] == GD_R(12345));
				for (int j = 0; j <= i; j++) {
					double s = 0.0;
					for (int k = 0; k <= j; k++)
						s += (double)f[i * lda + k] * (double)f[j * lda + k];
					double err = fabs(s - (double)a[i * lda + j]);
					if (err > TOL * scale * n)
						fail_msg("n=%d trial %d: (L L^T)[%d][%d] = %.17g, A = %.17g", n,
						         t, i, j, s, (double)a[i * lda + j]);
				}
			}
		}
	}
}

/* la_chol_scaled gives, bit for bit, la_chol of the scaled copy, reads only
 * the lower triangle of its source and leaves it alone; and refuses what
 * la_chol refuses, at the same pivot. */
static void test_chol_scaled(void **state)
{
	(void)state;
	for (int n = 1; n <= N; n++) {
		for (int t = 0; t < TRIALS / 2; t++) {
			gd_real a[N * N], keep[N * N], c[N * N], l[N * N];
			random_spd(a, n, n, 0.1);
			const gd_real s = (gd_real)test_rng_range(&rng, 0.5, 20.0);
			for (int i = 0; i < n; i++)
				for (int j = i + 1; j < n; j++)
					a[i * n + j] = (gd_real)NAN; /* never read */
			if (t % 4 == 3) /* indefinite now and then */
				a[(n - 1) * n + (n - 1)] = -a[(n - 1) * n + (n - 1)];
			if (t % 4 == 2) /* or a NaN in the last row */
				a[(n - 1) * n] = (gd_real)NAN;
			memcpy(keep, a, sizeof(a));
			for (int i = 0; i < n * n; i++) {
				c[i] = s * a[i];
				l[i] = GD_R(-99);
			}
			int pc = -1, pl = -1;
			const int rc = la_chol(c, n, n, &pc);
			const int rl = la_chol_scaled(l, n, a, n, s, n, &pl);
			assert_int_equal(rc, rl);
			assert_memory_equal(a, keep, sizeof(a));
			if (rc == 0) {
				for (int i = 0; i < n; i++) {
					assert_memory_equal(l + i * n, c + i * n, sizeof(gd_real) * (size_t)(i + 1));
					for (int j = i + 1; j < n; j++)
						assert_true(l[i * n + j] == GD_R(-99));
				}
			} else {
				assert_int_equal(rc, -EDOM);
				assert_int_equal(pc, pl);
				assert_int_equal(pl, n - 1);
			}
		}
	}
}

/* Factor a copy of a SPD matrix far enough to know pivot k's value, then
 * lower A[k][k] so that pivot k becomes -delta: it must fail at k exactly. */
static void test_chol_indefinite(void **state)
{
	(void)state;
	for (int n = 1; n <= N; n++) {
		for (int t = 0; t < TRIALS / 4; t++) {
			gd_real a[N * N], f[N * N];
			random_spd(a, n, n, 0.5);
			const int k = (int)(test_rng_uniform(&rng) * n);
			memcpy(f, a, sizeof(a));
			assert_int_equal(la_chol(f, n, n, NULL), 0);
			const double pivot = (double)f[k * n + k] * (double)f[k * n + k];
			a[k * n + k] = (gd_real)((double)a[k * n + k] - pivot - 0.25);
			memcpy(f, a, sizeof(a));
			int piv = -1;
			assert_int_equal(la_chol(f, n, n, &piv), -EDOM);
			assert_int_equal(piv, k);
			for (int i = 0; i < n * n; i++)
				assert_true(isfinite(f[i]));
		}
	}
	/* A classic indefinite one: eigenvalues 3 and -1. */
	gd_real b[4] = {1, 2, 2, 1};
	int piv = -1;
	assert_int_equal(la_chol(b, 2, 2, &piv), -EDOM);
	assert_int_equal(piv, 1);
	/* Negative definite: fails at once. */
	gd_real c[1] = {-1};
	assert_int_equal(la_chol(c, 1, 1, &piv), -EDOM);
	assert_int_equal(piv, 0);
}

static void test_chol_zero_pivot(void **state)
{
	(void)state;
	/* Exact arithmetic: 1 - 1*1 = 0 at pivot 1 (rank one). */
	gd_real a[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
	int piv = -1;
	assert_int_equal(la_chol(a, 3, 3, &piv), -EDOM);
	assert_int_equal(piv, 1);
	gd_real z[4] = {0, 0, 0, 1};
	assert_int_equal(la_chol(z, 2, 2, &piv), -EDOM);
	assert_int_equal(piv, 0);
	/* Pivot 2 is zero: [[4 2 2] [2 2 1] [2 1 1]]: 4, then 2-1=1, then
	 * 1 - 1 - 0 = 0. */
	gd_real b[9] = {4, 2, 2, 2, 2, 1, 2, 1, 1};
	assert_int_equal(la_chol(b, 3, 3, &piv), -EDOM);
	assert_int_equal(piv, 2);
}

/* A NaN or an infinity anywhere in the lower triangle stops at its row; one
 * in the strictly upper triangle is never read. */
static void test_chol_nonfinite(void **state)
{
	(void)state;
	const gd_real bad[3] = {(gd_real)NAN, (gd_real)INFINITY, -(gd_real)INFINITY};
	for (int n = 1; n <= N; n++) {
		for (int t = 0; t < TRIALS / 4; t++) {
			gd_real a[N * N];
			random_spd(a, n, n, 0.5);
			const int i = (int)(test_rng_uniform(&rng) * n);
			const int j = (int)(test_rng_uniform(&rng) * (i + 1));
			a[i * n + j] = bad[t % 3];
			int piv = -1;
			assert_int_equal(la_chol(a, n, n, &piv), -EDOM);
			assert_int_equal(piv, i);
			/* Whatever was factored before the stop is finite: no NaN is
			 * made, only the poisoned entry itself may remain. */
			for (int r = 0; r < i; r++)
				for (int c = 0; c <= r; c++)
					assert_true(isfinite(a[r * n + c]));
		}
	}
	gd_real u[4] = {2, (gd_real)NAN, 1, 2};
	assert_int_equal(la_chol(u, 2, 2, NULL), 0);
	assert_true(isfinite(u[2]) && isfinite(u[3]));
}

static void test_solves_known(void **state)
{
	(void)state;
	/* L = [[2 0 0] [1 3 0] [-1 2 4]], y = [1 -2 0.5]: b = L y = [2 -5 -3]. */
	const gd_real l[9] = {2, 99, 99, 1, 3, 99, -1, 2, 4};
	gd_real b[3] = {2, -5, -3};
	la_solve_l(l, 3, 3, b);
	assert_true(fabs((double)b[0] - 1.0) < 1e-6 && fabs((double)b[1] + 2.0) < 1e-6 &&
	            fabs((double)b[2] - 0.5) < 1e-6);
}

/* Random L from la_chol, random x: solving L y = L x gives x back. */
static void test_solves_random(void **state)
{
	(void)state;
	for (int n = 1; n <= N; n++) {
		for (int t = 0; t < TRIALS / 4; t++) {
			gd_real l[N * N];
			random_spd(l, n, n, 0.5);
			assert_int_equal(la_chol(l, n, n, NULL), 0);
			for (int i = 0; i < n; i++)
				for (int j = i + 1; j < n; j++)
					l[i * n + j] = GD_R(0);
			gd_real x[N], v[N];
			for (int i = 0; i < n; i++)
				x[i] = (gd_real)test_rng_range(&rng, -1, 1);
			for (int i = 0; i < n; i++) {
				double s = 0;
				for (int k = 0; k <= i; k++)
					s += (double)l[i * n + k] * (double)x[k];
				v[i] = (gd_real)s;
			}
			la_solve_l(l, n, n, v);
			/* The factor's condition number is at most sqrt(2n/0.5). */
			const double tol = 1e3 * TOL * n;
			for (int i = 0; i < n; i++)
				assert_true(fabs((double)(v[i] - x[i])) < tol);
		}
	}
}

static void test_symmetry_and_finite(void **state)
{
	(void)state;
	gd_real a[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
	la_symmetrise(a, 3, 3);
	assert_true(a[1] == 3 && a[3] == 3 && a[2] == 5 && a[6] == 5 && a[5] == 7 && a[7] == 7);
	const gd_real x[3] = {1, -2, 0.5}, y[3] = {4, 1, -6};
	assert_true(la_dot(x, y, 3) == GD_R(-1.0));
	assert_true(la_dot(x, y, 0) == GD_R(0.0));
	gd_real v[4] = {1, -2, 3, GD_REAL_MAX};
	assert_true(la_all_finite(v, 4));
	assert_true(la_all_finite(v, 0));
	v[2] = (gd_real)NAN;
	assert_false(la_all_finite(v, 4));
	v[2] = -(gd_real)INFINITY;
	assert_false(la_all_finite(v, 4));
	gd_real c[4] = {1, (gd_real)NAN, 2, 3};
	assert_true(la_lower_all_finite(c, 2, 2)); /* the NaN is above the diagonal */
	c[2] = (gd_real)INFINITY;
	assert_false(la_lower_all_finite(c, 2, 2));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_chol_random_spd),
		cmocka_unit_test(test_chol_scaled),
		cmocka_unit_test(test_chol_indefinite),
		cmocka_unit_test(test_chol_zero_pivot),
		cmocka_unit_test(test_chol_nonfinite),
		cmocka_unit_test(test_solves_known),
		cmocka_unit_test(test_solves_random),
		cmocka_unit_test(test_symmetry_and_finite),
	};
	return cmocka_run_group_tests(tests, setup, NULL);
}
