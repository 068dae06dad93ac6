/* Tests of the accelerometer's roll-tilt filter: its steady state is the
 * static roll, its step response is the closed-loop second-order mode of
 * docs/model.md (peak and its time against the textbook formulas), it lags
 * a sine by the mode's phase, it is stable at a long step, and frequency 0
 * is the static model exactly. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include <cmocka.h>

#include "gripd/roll.h"
#include "gripd/vehicle.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#ifdef GRIPD_REAL_FLOAT
#define REL_TOL 1e-4
#else
#define REL_TOL 1e-9
#endif

static double static_tilt(const struct vehicle_params *p, double ay)
{
	double rho = (double)p->roll_gradient_rad_per_g;

	return ay * rho / (1.0 + rho);
}

static void test_first_ay_and_steady_state(void **state)
{
	struct vehicle_params p;
	struct roll_filter f;
	double tilt = 0.0;
	int k;

	(void)state;
	vehicle_params_defaults(&p);
	roll_filter_reset(&f);
	/* the first ay primes the filter at its steady roll */
	tilt = (double)roll_filter_step(&f, &p, GD_R(4.0), GD_R(0.01));
	assert_true(fabs(tilt - static_tilt(&p, 4.0)) < REL_TOL * 4.0);
	/* a new constant ay: the tilt settles at its static value */
	for (k = 0; k < 1000; k++)
		tilt = (double)roll_filter_step(&f, &p, GD_R(-6.0), GD_R(0.01));
	assert_true(fabs(tilt - static_tilt(&p, -6.0)) < 1e-4 * 6.0);
	/* reset: primed anew */
	roll_filter_reset(&f);
	tilt = (double)roll_filter_step(&f, &p, GD_R(2.0), GD_R(0.01));
	assert_true(fabs(tilt - static_tilt(&p, 2.0)) < REL_TOL * 2.0);
}

static void test_static_when_frequency_zero(void **state)
{
	struct vehicle_params p;
	struct roll_filter f;
	double ay;

	(void)state;
	vehicle_params_defaults(&p);
	p.roll_freq_hz = GD_R(0.0);
	assert_int_equal(vehicle_params_validate(&p, NULL), 0);
	roll_filter_reset(&f);
	for (ay = -8.0; ay <= 8.0; ay += 0.5) {
		double tilt = (double)roll_filter_step(&f, &p, (gd_real)ay, GD_R(0.01));

		assert_true(fabs(tilt - static_tilt(&p, ay)) < REL_TOL * 8.0);
	}
}

/* Step of ay from 0 to A: the closed loop phi'' + 2 z w phi' + w^2 (1 + rho) phi
 * = w^2 rho A / g has natural frequency wc = w sqrt(1 + rho) and damping
 * zc = z / sqrt(1 + rho); its peak overshoot is exp(-pi zc / sqrt(1 - zc^2))
 * at t = pi / (wc sqrt(1 - zc^2)). */
static void test_step_response_is_the_mode(void **state)
{
	struct vehicle_params p;
	struct roll_filter f;
	const double a = 5.0, dt = 1e-3;
	double rho, wc, zc, os, tp, peak = 0.0, t_peak = 0.0, fin;
	int k;

	(void)state;
	vehicle_params_defaults(&p);
	rho = (double)p.roll_gradient_rad_per_g;
	wc = 2.0 * M_PI * (double)p.roll_freq_hz * sqrt(1.0 + rho);
	zc = (double)p.roll_damping / sqrt(1.0 + rho);
	os = exp(-M_PI * zc / sqrt(1.0 - zc * zc));
	tp = M_PI / (wc * sqrt(1.0 - zc * zc));
	fin = static_tilt(&p, a);
	roll_filter_reset(&f);
	(void)roll_filter_step(&f, &p, GD_R(0.0), (gd_real)dt);
	/* the step input rises over the first step (the filter takes ay as
	 * linear over a step): half a step of delay */
	for (k = 1; k <= 3000; k++) {
		double tilt = (double)roll_filter_step(&f, &p, (gd_real)a, (gd_real)dt);

		if (tilt > peak) {
			peak = tilt;
			t_peak = (k - 0.5) * dt;
		}
	}
	print_message("step: overshoot %.4f (theory %.4f) at %.4f s (theory %.4f)\n",
	              peak / fin - 1.0, os, t_peak, tp);
	assert_true(fabs(peak / fin - 1.0 - os) < 2e-3);
	assert_true(fabs(t_peak - tp) < 2.0 * dt);
}

/* A sine ay of frequency f lags by the closed loop's phase
 * atan2(2 zc r, 1 - r^2), r = 2 pi f / wc, with the gain 1 / |1 - r^2 + 2i zc r|. */
static void test_sine_lags_by_the_modes_phase(void **state)
{
	struct vehicle_params p;
	struct roll_filter f;
	const double dt = 1e-3, freq = 0.5, a = 4.0;
	double rho, wc, zc, r, phase, gain, s = 0.0, c = 0.0, got_gain, got_phase;
	int k, n = (int)(20.0 / dt), n0 = (int)(10.0 / dt);

	(void)state;
	vehicle_params_defaults(&p);
	rho = (double)p.roll_gradient_rad_per_g;
	wc = 2.0 * M_PI * (double)p.roll_freq_hz * sqrt(1.0 + rho);
	zc = (double)p.roll_damping / sqrt(1.0 + rho);
	r = 2.0 * M_PI * freq / wc;
	phase = atan2(2.0 * zc * r, 1.0 - r * r);
	gain = 1.0 / sqrt((1.0 - r * r) * (1.0 - r * r) + 4.0 * zc * zc * r * r);
	roll_filter_reset(&f);
	for (k = 0; k < n; k++) {
		double t = k * dt;
		double tilt = (double)roll_filter_step(&f, &p, (gd_real)(a * sin(2.0 * M_PI * freq * t)),
		                                       (gd_real)dt);

		if (k >= n0) { /* the last 10 periods: Fourier coefficients */
			s += tilt * sin(2.0 * M_PI * freq * t);
			c += tilt * cos(2.0 * M_PI * freq * t);
		}
	}
	got_gain = 2.0 * sqrt(s * s + c * c) / (n - n0) / static_tilt(&p, a);
	got_phase = -atan2(c, s);
	print_message("0.5 Hz: gain %.4f (theory %.4f), lag %.2f deg (theory %.2f)\n", got_gain,
	              gain, got_phase * 180.0 / M_PI, phase * 180.0 / M_PI);
	assert_true(fabs(got_gain - gain) < 5e-3);
	assert_true(fabs(got_phase - phase) < 0.01);
	assert_true(phase > 0.2); /* the lag the static model ignores is not small */
}

static void test_stable_at_a_long_step(void **state)
{
	struct vehicle_params p;
	struct roll_filter f;
	double tilt = 0.0;
	int k;

	(void)state;
	vehicle_params_defaults(&p);
	p.roll_freq_hz = GD_R(10.0); /* the stiffest mode the validation allows */
	roll_filter_reset(&f);
	(void)roll_filter_step(&f, &p, GD_R(0.0), GD_R(0.1));
	for (k = 0; k < 200; k++) {
		tilt = (double)roll_filter_step(&f, &p, GD_R(3.0), GD_R(0.1));
		assert_true(isfinite(tilt) && fabs(tilt) < 2.0 * static_tilt(&p, 3.0));
	}
	assert_true(fabs(tilt - static_tilt(&p, 3.0)) < 1e-3);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_first_ay_and_steady_state),
		cmocka_unit_test(test_static_when_frequency_zero),
		cmocka_unit_test(test_step_response_is_the_mode),
		cmocka_unit_test(test_sine_lags_by_the_modes_phase),
		cmocka_unit_test(test_stable_at_a_long_step),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
