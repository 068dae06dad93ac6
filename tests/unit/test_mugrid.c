/* Unit tests of mu's grid posterior (mugrid_): the prior, the evidence a
 * sample brings, the candidate that is not taken in, the forgetting kept as
 * one factor, the floor of the friction in use, the refusal of bad bias
 * variances, and the marginal likelihood against a reference computed by
 * another route. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/mugrid.h"

#ifdef GRIPD_REAL_FLOAT
#define TOL 1e-4 /* relative */
#define P_TOL 1e-3 /* a node's probability, absolute */
#else
#define TOL 1e-11
#define P_TOL 1e-9
#endif

static const gd_real no_bias[MUGRID_AXLES][MUGRID_BIASES];

static void assert_close(double a, double b, double tol)
{
	if (!(fabs(a - b) <= tol * (fabs(a) + fabs(b) + 1e-30)))
		fail_msg("%.17g != %.17g (tolerance %g)", a, b, tol);
}

/* A saturated axle at mu = 0.5: the residual against the curve of node mu
 * is (0.5 - mu) Fz where the curve saturates, with a stiffness regressor
 * that vanishes there and a shape regressor of the departure. */
static void sample_at(const struct mugrid *g, gd_real mu_true, struct mugrid_sample s[MUGRID_AXLES])
{
	const gd_real fz = GD_R(8000.0);
	int a, i;

	for (a = 0; a < MUGRID_AXLES; a++) {
		for (i = 0; i < MUGRID_N; i++) {
			s[a].r[i] = (mu_true - g->mu[i]) * fz;
			s[a].a[i][MUGRID_BIAS_STIFFNESS] = GD_R(0.05) * fz;
			s[a].a[i][MUGRID_BIAS_SHAPE] = GD_R(0.2) * g->mu[i] * fz;
			s[a].a[i][MUGRID_BIAS_SLIP] = GD_R(1000.0);
		}
		s[a].v = GD_R(200.0) * GD_R(200.0);
	}
}

static void bias_vars(gd_real ret[MUGRID_AXLES][MUGRID_BIASES])
{
	int a;

	for (a = 0; a < MUGRID_AXLES; a++) {
		ret[a][MUGRID_BIAS_STIFFNESS] = GD_R(0.05) * GD_R(0.05);
		ret[a][MUGRID_BIAS_SHAPE] = GD_R(0.16);
		ret[a][MUGRID_BIAS_SLIP] = GD_R(0.005) * GD_R(0.005);
	}
}

static void test_prior(void **state)
{
	struct mugrid g;
	double sum = 0.0;
	int i;

	(void)state;
	assert_int_equal(mugrid_init(&g, GD_R(0.1), GD_R(1.3), GD_R(0.8), GD_R(0.3)), 0);
	for (i = 0; i < MUGRID_N; i++)
		sum += (double)g.p[i];
	assert_close(sum, 1.0, TOL);
	/* the truncated Gaussian's mean and sd (docs/model.md: 0.78, 0.26) */
	assert_true(g.mean > GD_R(0.76) && g.mean < GD_R(0.80));
	assert_true(g.sd > GD_R(0.25) && g.sd < GD_R(0.28));
	assert_int_equal(mugrid_init(&g, GD_R(0.0), GD_R(1.3), GD_R(0.8), GD_R(0.3)), -EINVAL);
	assert_int_equal(mugrid_init(&g, GD_R(0.5), GD_R(0.4), GD_R(0.8), GD_R(0.3)), -EINVAL);
	assert_int_equal(mugrid_init(&g, GD_R(0.1), GD_R(1.3), GD_R(0.8), GD_R(0.0)), -EINVAL);
}

/* A candidate leaves the grid as it was; taken in, the grid's posterior is
 * the candidate's, and the evidence moves mu toward the sample's. */
static void test_candidate_then_take(void **state)
{
	struct mugrid g, before;
	struct mugrid_sample s[MUGRID_AXLES];
	struct mugrid_post post, again;
	gd_real bias[MUGRID_AXLES][MUGRID_BIASES];

	(void)state;
	assert_int_equal(mugrid_init(&g, GD_R(0.1), GD_R(1.3), GD_R(0.8), GD_R(0.3)), 0);
	bias_vars(bias);
	sample_at(&g, GD_R(0.5), s);
	before = g;
	assert_int_equal(mugrid_candidate(&g, s, GD_R(1.0), (const gd_real(*)[MUGRID_BIASES])bias,
	                                  GD_R(0.0), &post), 0);
	assert_memory_equal(&g, &before, sizeof(g));
	assert_true(fabs((double)post.mean - 0.5) < 0.1);
	assert_true(post.sd < before.sd);
	mugrid_take(&g, &post);
	assert_memory_equal(g.p, post.p, sizeof(g.p));
	/* the sums now hold the sample: the posterior of the grid alone is
	 * the candidate's */
	assert_int_equal(mugrid_candidate(&g, NULL, GD_R(0.0), (const gd_real(*)[MUGRID_BIASES])bias,
	                                  GD_R(0.0), &again), 0);
	assert_close((double)again.mean, (double)post.mean, TOL);
	assert_close((double)again.sd, (double)post.sd, TOL);
}

/* Forgetting kept as one factor is the same as forgetting every step. */
static void test_decay_is_lazy_and_exact(void **state)
{
	struct mugrid g;
	struct mugrid_sample s[MUGRID_AXLES], none[MUGRID_AXLES];
	struct mugrid_post post;
	gd_real bias[MUGRID_AXLES][MUGRID_BIASES];
	double keep = 1.0;
	int k, a, i;

	(void)state;
	assert_int_equal(mugrid_init(&g, GD_R(0.1), GD_R(1.3), GD_R(0.8), GD_R(0.3)), 0);
	bias_vars(bias);
	sample_at(&g, GD_R(0.5), s);
	assert_int_equal(mugrid_candidate(&g, s, GD_R(0.5), (const gd_real(*)[MUGRID_BIASES])bias,
	                                  GD_R(0.0), &post), 0);
	mugrid_take(&g, &post);
	for (k = 0; k < 5; k++) {
		mugrid_decay(&g, GD_R(0.99));
		keep *= 0.99;
	}
	/* a sample of weight zero applies the pending factor */
	memset(none, 0, sizeof(none));
	for (a = 0; a < MUGRID_AXLES; a++)
		none[a].v = GD_R(1.0);
	assert_int_equal(mugrid_candidate(&g, none, GD_R(0.0), (const gd_real(*)[MUGRID_BIASES])bias,
	                                  GD_R(0.0), &post), 0);
	mugrid_take(&g, &post);
	for (a = 0; a < MUGRID_AXLES; a++)
		for (i = 0; i < MUGRID_N; i++) {
			double r = (double)s[a].r[i];

			assert_close((double)g.s_rr[a][i], keep * 0.5 * r * r / (double)s[a].v, TOL);
		}
	assert_close((double)g.fade, 1.0, 0.0);
}

/* Evidence faded below 1e-30 is gone: the posterior is the prior again. */
static void test_decay_forgets(void **state)
{
	struct mugrid g, prior;
	struct mugrid_sample s[MUGRID_AXLES];
	struct mugrid_post post;
	gd_real bias[MUGRID_AXLES][MUGRID_BIASES];
	int k, i;

	(void)state;
	assert_int_equal(mugrid_init(&g, GD_R(0.1), GD_R(1.3), GD_R(0.8), GD_R(0.3)), 0);
	prior = g;
	bias_vars(bias);
	sample_at(&g, GD_R(0.4), s);
	assert_int_equal(mugrid_candidate(&g, s, GD_R(1.0), (const gd_real(*)[MUGRID_BIASES])bias,
	                                  GD_R(0.0), &post), 0);
	mugrid_take(&g, &post);
	assert_true(fabs((double)g.mean - (double)prior.mean) > 0.2);
	for (k = 0; k < 100; k++)
		mugrid_decay(&g, GD_R(0.5));
	assert_true(g.fade >= GD_R(1e-30));
	for (i = 0; i < MUGRID_N; i++)
		assert_true(g.s_rr[0][i] == GD_R(0.0));
	assert_int_equal(mugrid_posterior(&g, (const gd_real(*)[MUGRID_BIASES])bias, GD_R(0.0)), 0);
	assert_close((double)g.mean, (double)prior.mean, TOL);
	assert_close((double)g.sd, (double)prior.sd, TOL);
}

/* Nothing below the friction in use, except the top node when the floor is
 * above the whole grid. */
static void test_floor(void **state)
{
	struct mugrid g;
	int i;

	(void)state;
	assert_int_equal(mugrid_init(&g, GD_R(0.1), GD_R(1.3), GD_R(0.8), GD_R(0.3)), 0);
	assert_int_equal(mugrid_posterior(&g, no_bias, GD_R(0.9)), 0);
	for (i = 0; i < MUGRID_N; i++)
		if (g.mu[i] < GD_R(0.9))
			assert_true(g.p[i] == GD_R(0.0));
	assert_true(g.mean > GD_R(0.9));
	assert_int_equal(mugrid_posterior(&g, no_bias, GD_R(2.0)), 0);
	assert_close((double)g.p[MUGRID_N - 1], 1.0, TOL);
	assert_close((double)mugrid_quantile(&g, GD_R(0.5)), (double)g.mu[MUGRID_N - 1], 0.0);
}

/* A bias variance below zero or not finite is refused, the result untouched. */
static void test_refuses_bad_variances(void **state)
{
	struct mugrid g;
	struct mugrid_post post, copy;
	gd_real bias[MUGRID_AXLES][MUGRID_BIASES];

	(void)state;
	assert_int_equal(mugrid_init(&g, GD_R(0.1), GD_R(1.3), GD_R(0.8), GD_R(0.3)), 0);
	memset(&post, 0x5a, sizeof(post));
	copy = post;
	bias_vars(bias);
	bias[1][MUGRID_BIAS_SHAPE] = GD_R(-1.0);
	assert_int_equal(mugrid_candidate(&g, NULL, GD_R(0.0), (const gd_real(*)[MUGRID_BIASES])bias,
	                                  GD_R(0.0), &post), -EINVAL);
	assert_memory_equal(&post, &copy, sizeof(post));
	bias[1][MUGRID_BIAS_SHAPE] = (gd_real)INFINITY;
	assert_int_equal(mugrid_posterior(&g, (const gd_real(*)[MUGRID_BIASES])bias, GD_R(0.0)), -EINVAL);
}

/* The reference marginal log-likelihood of one axle at one node, in double
 * and by another route than the grid's Cholesky: M = D^-1 + F inverted by
 * cofactors (the biases with variance 0 left out), log det(I + D F) as
 * log det D + log det M. */
static double ref_marginal(double srr, const double sa[3], double saa[3][3], const double d[3])
{
	int idx[3], n = 0, j, k;
	double m[3][3] = { { 0 } }, inv[3][3] = { { 0 } }, det = 0.0, log_det_d = 0.0, q = srr;

	for (j = 0; j < 3; j++)
		if (d[j] > 0.0) {
			idx[n++] = j;
			log_det_d += log(d[j]);
		}
	for (j = 0; j < n; j++)
		for (k = 0; k < n; k++)
			m[j][k] = saa[idx[j]][idx[k]] + (j == k ? 1.0 / d[idx[j]] : 0.0);
	if (n == 1) {
		det = m[0][0];
		inv[0][0] = 1.0 / det;
	} else if (n == 2) {
		det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
		inv[0][0] = m[1][1] / det;
		inv[1][1] = m[0][0] / det;
		inv[0][1] = inv[1][0] = -m[0][1] / det;
	} else if (n == 3) {
		for (j = 0; j < 3; j++)
			for (k = 0; k < 3; k++) {
				int j1 = (j + 1) % 3, j2 = (j + 2) % 3, k1 = (k + 1) % 3, k2 = (k + 2) % 3;

				/* the cofactor of (k, j) */
				inv[j][k] = m[k1][j1] * m[k2][j2] - m[k1][j2] * m[k2][j1];
			}
		det = m[0][0] * inv[0][0] + m[0][1] * inv[1][0] + m[0][2] * inv[2][0];
		for (j = 0; j < 3; j++)
			for (k = 0; k < 3; k++)
				inv[j][k] /= det;
	}
	for (j = 0; j < n; j++)
		for (k = 0; k < n; k++)
			q -= sa[idx[j]] * inv[j][k] * sa[idx[k]];
	return -0.5 * (q + log_det_d + (n ? log(det) : 0.0));
}

/* The candidate's posterior against the reference, for random samples and
 * bias variances with all three biases, two and none: the grid's unrolled
 * three-bias path and its general one are both checked. */
static void test_marginal_against_reference(void **state)
{
	static const int drop[] = { -1, MUGRID_BIAS_SHAPE, MUGRID_BIAS_STIFFNESS, -2 };
	unsigned seed = 20261217u;
	int t, c;

	(void)state;
	for (c = 0; c < (int)(sizeof(drop) / sizeof(drop[0])); c++)
		for (t = 0; t < 20; t++) {
			struct mugrid g;
			struct mugrid_sample s[MUGRID_AXLES];
			struct mugrid_post post;
			gd_real bias[MUGRID_AXLES][MUGRID_BIASES];
			double ll[MUGRID_N], top = -1e300, sum = 0.0, w = 0.3;
			int a, i, j, k;

			assert_int_equal(mugrid_init(&g, GD_R(0.1), GD_R(1.3), GD_R(0.8), GD_R(0.3)), 0);
			for (a = 0; a < MUGRID_AXLES; a++) {
				for (i = 0; i < MUGRID_N; i++) {
					seed = seed * 1664525u + 1013904223u;
					s[a].r[i] = (gd_real)(((double)(seed >> 8) / 16777216.0 - 0.5) * 2000.0);
					for (k = 0; k < MUGRID_BIASES; k++) {
						seed = seed * 1664525u + 1013904223u;
						s[a].a[i][k] = (gd_real)(((double)(seed >> 8) / 16777216.0 - 0.3) * 3000.0);
					}
				}
				s[a].v = GD_R(150.0) * GD_R(150.0);
				bias[a][MUGRID_BIAS_STIFFNESS] = GD_R(0.03) * GD_R(0.03);
				bias[a][MUGRID_BIAS_SHAPE] = GD_R(0.16);
				bias[a][MUGRID_BIAS_SLIP] = GD_R(0.01) * GD_R(0.01);
				if (drop[c] >= 0)
					bias[a][drop[c]] = GD_R(0.0);
				if (drop[c] == -2)
					for (k = 0; k < MUGRID_BIASES; k++)
						bias[a][k] = GD_R(0.0);
			}
			assert_int_equal(mugrid_candidate(&g, s, (gd_real)w,
			                                  (const gd_real(*)[MUGRID_BIASES])bias, GD_R(0.0), &post), 0);
			for (i = 0; i < MUGRID_N; i++) {
				double d = ((double)g.mu[i] - 0.8) / 0.3;

				ll[i] = -0.5 * d * d;
				for (a = 0; a < MUGRID_AXLES; a++) {
					double iv = w / (double)s[a].v, sa[3], saa[3][3], dv[3];

					for (j = 0; j < 3; j++) {
						sa[j] = iv * (double)s[a].r[i] * (double)s[a].a[i][j];
						dv[j] = (double)bias[a][j];
						for (k = 0; k < 3; k++)
							saa[j][k] = iv * (double)s[a].a[i][j] * (double)s[a].a[i][k];
					}
					ll[i] += ref_marginal(iv * (double)s[a].r[i] * (double)s[a].r[i], sa, saa, dv);
				}
				if (ll[i] > top)
					top = ll[i];
			}
			for (i = 0; i < MUGRID_N; i++)
				sum += ll[i] - top > -60.0 ? exp(ll[i] - top) : 0.0;
			for (i = 0; i < MUGRID_N; i++) {
				double p = ll[i] - top > -60.0 ? exp(ll[i] - top) / sum : 0.0;

				if (!(fabs((double)post.p[i] - p) <= P_TOL))
					fail_msg("case %d, draw %d, node %d: p %.17g, reference %.17g", c, t, i,
					         (double)post.p[i], p);
			}
			/* the sums it would leave are the sample's */
			for (a = 0; a < MUGRID_AXLES; a++)
				for (i = 0; i < MUGRID_N; i++)
					assert_close((double)post.s_rr[a][i],
					             w / (double)s[a].v * (double)s[a].r[i] * (double)s[a].r[i], TOL);
		}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_prior),
		cmocka_unit_test(test_candidate_then_take),
		cmocka_unit_test(test_decay_is_lazy_and_exact),
		cmocka_unit_test(test_decay_forgets),
		cmocka_unit_test(test_floor),
		cmocka_unit_test(test_refuses_bad_variances),
		cmocka_unit_test(test_marginal_against_reference),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
