/* consist_: chi-square quantiles, a consistent filter's NIS never trips, a large one trips after TripTime and clears after ClearTime. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "gripd/consist.h"

#define STEP_US 10000

/* notes/estimation.md's table, within Wilson-Hilferty's error */
static void test_quantiles(void **state)
{
	(void)state;
	assert_true(fabs(consist_chi2_quantile(0.95, 1) - 3.841) < 0.1);
	assert_true(fabs(consist_chi2_quantile(0.99, 2) - 9.210) < 0.1);
	assert_true(fabs(consist_chi2_quantile(0.95, 3) - 7.815) < 0.05);
	assert_true(fabs(consist_chi2_quantile(0.99, 4) - 13.277) < 0.05);
	/* 1000 steps of 3 rows: the mean's 95 % band [2.850, 3.154] per step */
	assert_true(fabs(consist_chi2_quantile(0.975, 3000) / 1000.0 - 3.154) < 0.005);
	assert_true(fabs(consist_chi2_quantile(0.025, 3000) / 1000.0 - 2.850) < 0.005);
}

static double gauss(void)
{
	double u = (rand() + 1.0) / ((double)RAND_MAX + 2.0), v = (rand() + 1.0) / ((double)RAND_MAX + 2.0);

	return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

/* NIS of a consistent filter: chi-square with 3 rows. */
static double chi2_3(void)
{
	double a = gauss(), b = gauss(), c = gauss();

	return a * a + b * b + c * c;
}

static void init(struct consist *m)
{
	struct consist_config c;

	consist_config_defaults(&c);
	assert_int_equal(consist_init(m, &c), 0);
}

static void test_consistent_never_trips(void **state)
{
	struct consist m;
	unsigned seed = (unsigned)time(NULL);
	int64_t t = 0;
	int i;

	(void)state;
	printf("seed %u\n", seed);
	srand(seed);
	init(&m);
	for (i = 0; i < 100000; i++, t += STEP_US)
		assert_false(consist_step(&m, chi2_3(), 3, t));
	assert_int_equal(m.n.trips, 0);
	assert_true(fabs(m.mean_per_row - 1.0) < 0.5);
}

/* 50 times the NIS (a wrong unit): inconsistent after TripTime, consistent
 * again ClearTime after the window is back in its band. */
static void test_trip_and_clear(void **state)
{
	struct consist m;
	int64_t t = 0, tripped_at = -1, in_band_at = -1, cleared_at = -1;
	int i;

	(void)state;
	srand(1);
	init(&m);
	for (i = 0; i < 1000; i++, t += STEP_US)
		assert_false(consist_step(&m, chi2_3(), 3, t));
	for (i = 0; i < 500; i++, t += STEP_US)
		if (consist_step(&m, 50.0 * chi2_3(), 3, t) && tripped_at < 0)
			tripped_at = t;
	assert_true(tripped_at >= 1000 * STEP_US);
	/* above the band from about the 21st bad update on (9 x 1.14 per row), then 50 ms */
	assert_true(tripped_at - 1000 * STEP_US <= 40 * STEP_US + 50000);
	assert_true(tripped_at - 1000 * STEP_US >= 50000);
	for (i = 0; i < 1000; i++, t += STEP_US) {
		bool bad = consist_step(&m, chi2_3(), 3, t);

		if (in_band_at < 0 && m.mean_per_row <= m.upper_per_row)
			in_band_at = t;
		if (!bad && cleared_at < 0)
			cleared_at = t;
	}
	assert_true(in_band_at > 0 && cleared_at > 0);
	assert_true(cleared_at - in_band_at >= 500000 - STEP_US && cleared_at - in_band_at <= 500000 + STEP_US);
	assert_int_equal(m.n.trips, 1);
}

/* A filter too pessimistic (NIS far below the band) is counted, not flagged;
 * steps without an update and bad values leave the window alone. */
static void test_below_and_bad(void **state)
{
	struct consist m;
	int64_t t = 0;
	int i;

	(void)state;
	init(&m);
	for (i = 0; i < 500; i++, t += STEP_US)
		assert_false(consist_step(&m, 0.01, 3, t));
	assert_true(m.n.below_steps > 400);
	assert_false(consist_step(&m, 0.0, 0, t += STEP_US));
	assert_false(consist_step(&m, NAN, 3, t += STEP_US));
	assert_false(consist_step(&m, -1.0, 3, t += STEP_US));
	assert_false(consist_step(&m, 1.0, 99, t += STEP_US));
	assert_int_equal(m.n.bad_nis, 3);
	assert_int_equal(m.n.updates, 500);
}

static void test_config(void **state)
{
	struct consist_config c;
	struct consist m;
	struct diag f;
	int64_t t = 0;
	int i;

	(void)state;
	consist_config_defaults(&c);
	c.window = 0;
	assert_int_equal(consist_config_validate(&c, &f), -EINVAL);
	assert_string_equal(f.msg, "bad value of Window");
	consist_config_defaults(&c);
	c.probability = 1.0;
	assert_int_equal(consist_init(&m, &c), -EINVAL);
	consist_config_defaults(&c);
	c.enabled = false;
	assert_int_equal(consist_init(&m, &c), 0);
	for (i = 0; i < 100; i++, t += STEP_US)
		assert_false(consist_step(&m, 1e6, 3, t));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_quantiles),
		cmocka_unit_test(test_consistent_never_trips),
		cmocka_unit_test(test_trip_and_clear),
		cmocka_unit_test(test_below_and_bad),
		cmocka_unit_test(test_config),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
