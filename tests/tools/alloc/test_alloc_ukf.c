/* Allocation audit of the UKF: thousands of steps, through every path (good
 * steps, refused inputs, a non-finite model, the recovery ladder, masked and
 * gated updates) without one call to the allocator; and proof that the
 * counter sees a call when there is one. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "alloc_count.h"
#include "gripd/ukf.h"

/* A small nonlinear model: a damped pendulum pair with a slow parameter,
 * 8 states, 3 measurements, 2 inputs.  Its physics is beside the point. */
enum { A_TH1, A_OM1, A_TH2, A_OM2, A_B1, A_B2, A_K, A_C, A_N };
enum { AM_TH1, AM_TH2, AM_E, AM_N };

static int poison_next; /* f returns NaN on its next call when set */

static void pend_f(gd_real *ret, const gd_real *x, const gd_real *u, gd_real dt, void *ctx)
{
	(void)ctx;
	const gd_real s1 = GD_SIN(x[A_TH1]), s2 = GD_SIN(x[A_TH2]);
	const gd_real cpl = x[A_K] * (x[A_TH2] - x[A_TH1]);
	ret[A_TH1] = x[A_TH1] + dt * x[A_OM1];
	ret[A_OM1] = x[A_OM1] + dt * (-GD_R(9.81) * s1 - x[A_C] * x[A_OM1] + cpl + u[0] + x[A_B1]);
	ret[A_TH2] = x[A_TH2] + dt * x[A_OM2];
	ret[A_OM2] = x[A_OM2] + dt * (-GD_R(9.81) * s2 - x[A_C] * x[A_OM2] - cpl + u[1] + x[A_B2]);
	ret[A_B1] = x[A_B1];
	ret[A_B2] = x[A_B2];
	ret[A_K] = x[A_K];
	ret[A_C] = x[A_C];
	if (poison_next) {
		poison_next = 0;
		ret[A_OM2] = (gd_real)NAN;
	}
}

static void pend_h(gd_real *ret, const gd_real *x, const gd_real *u, void *ctx)
{
	(void)ctx;
	(void)u;
	ret[AM_TH1] = x[A_TH1];
	ret[AM_TH2] = x[A_TH2];
	ret[AM_E] = GD_R(0.5) * (x[A_OM1] * x[A_OM1] + x[A_OM2] * x[A_OM2]);
}

static void make_filter(struct ukf *u)
{
	static const gd_real x0[A_N] = {GD_R(0.3), 0, GD_R(-0.2), 0, 0, 0, 1, GD_R(0.2)};
	gd_real p0[A_N * A_N] = {0}, q[A_N * A_N] = {0}, r[AM_N * AM_N] = {0};
	for (int i = 0; i < A_N; i++) {
		p0[i * A_N + i] = GD_R(0.05);
		q[i * A_N + i] = GD_R(1e-5);
	}
	for (int i = 0; i < AM_N; i++)
		r[i * AM_N + i] = GD_R(1e-3);
	struct ukf_config cfg;
	ukf_config_defaults(&cfg);
	cfg.nx = A_N;
	cfg.nz = AM_N;
	cfg.nu = 2;
	cfg.x0 = x0;
	cfg.p0 = p0;
	cfg.q = q;
	cfg.r = r;
	cfg.f = pend_f;
	cfg.h = pend_h;
	assert_int_equal(ukf_init(u, &cfg), 0);
}

static void test_ukf_steps_allocate_nothing(void **state)
{
	(void)state;
	static struct ukf u;
	make_filter(&u);
	/* The _fail twin (tests/tools/alloc/CMakeLists.txt) sets this: one allocation
	 * per step inside the audited window, which must make this test fail. */
	const int inject = getenv("GRIPD_ALLOC_INJECT") != NULL;
	alloc_count_reset();

	int refused = 0, recovered = 0, gated = 0;
	for (int s = 0; s < 5000; s++) {
		const gd_real t = GD_R(0.01) * (gd_real)s;
		gd_real uin[2] = {GD_R(0.2) * GD_SIN(t), GD_R(-0.1)};
		gd_real z[AM_N] = {GD_R(0.3) * GD_COS(GD_R(3.1) * t), GD_R(-0.2) * GD_COS(GD_R(3.1) * t),
		                   GD_R(0.4)};
		if (s % 97 == 5)
			uin[1] = (gd_real)NAN;
		if (s % 89 == 7)
			z[AM_E] = (gd_real)INFINITY;
		if (s % 101 == 11)
			poison_next = 1;
		if (s % 251 == 13) {
			/* an indefinite covariance: the ladder (jitter or reset) */
			u.p[A_TH1 * A_N + A_OM1] = u.p[A_OM1 * A_N + A_TH1] = GD_R(10);
			recovered++;
		}
		if (inject) {
			void *volatile leak = malloc(8);
			free(leak);
		}
		if (ukf_predict(&u, uin, GD_R(0.01)) < 0)
			refused++;
		const unsigned mask = s % 3 == 0 ? 0x3u : 0x7u;
		u.nis_gate = s % 7 == 0 ? GD_R(1e-9) : GD_R(0);
		struct ukf_update_info info;
		const int rc = ukf_update(&u, z, mask, uin, &info);
		if (rc == -EAGAIN)
			gated++;
		else if (rc < 0)
			refused++;
	}
	const struct alloc_counts c = alloc_count_get();
	print_message("# 5000 steps: %d refused, %d gated, %d ladder; allocator calls: malloc %lu "
	              "calloc %lu realloc %lu free %lu posix_memalign %lu aligned_alloc %lu\n",
	              refused, gated, recovered, c.malloc_calls, c.calloc_calls, c.realloc_calls,
	              c.free_calls, c.posix_memalign_calls, c.aligned_alloc_calls);
	assert_int_equal(alloc_count_total(), 0);
	/* The paths were taken. */
	assert_true(refused > 0 && gated > 0);
	assert_true(u.n.chol_jitter + u.n.chol_reset > 0);
	assert_true(u.n.nonfinite_model > 0 && u.n.rejected_input > 0);
	assert_true(u.n.updates > 1000);
}

/* Each wrapped entry point is counted: a call made here shows up. */
static void test_counter_counts(void **state)
{
	(void)state;
	alloc_count_reset();
	assert_int_equal(alloc_count_total(), 0);
	void *volatile p = malloc(24);
	assert_non_null(p);
	void *volatile q = calloc(3, 8);
	assert_non_null(q);
	p = realloc(p, 48);
	assert_non_null(p);
	void *a = NULL;
	assert_int_equal(posix_memalign(&a, 64, 128), 0);
	void *volatile b = aligned_alloc(64, 128);
	assert_non_null(b);
	free(p);
	free(q);
	free(a);
	free(b);
	const struct alloc_counts c = alloc_count_get();
	assert_int_equal(c.malloc_calls, 1);
	assert_int_equal(c.calloc_calls, 1);
	assert_int_equal(c.realloc_calls, 1);
	assert_int_equal(c.posix_memalign_calls, 1);
	assert_int_equal(c.aligned_alloc_calls, 1);
	assert_int_equal(c.free_calls, 4);
	assert_int_equal(alloc_count_total(), 9);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_ukf_steps_allocate_nothing),
		cmocka_unit_test(test_counter_counts),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
