/* Allocation audit of the observer: init and thousands of steps through every
 * path (chicane at speed, low-speed hold and resume, corrupted and refused
 * inputs, reset, the UKF's recovery ladder) without one call to the
 * allocator. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "alloc_count.h"
#include "gripd/observer.h"

#include "sim_openloop.h"

#define DT 0.01

static void step_truth(struct observer *o, struct sim_openloop *car, double delta, double mu, int corrupt)
{
	struct observer_sample in;
	struct observer_output e;

	sim_openloop_step(car, delta, mu, DT);
	sim_openloop_sense(car, DT, &in);
	switch (corrupt) {
	case 1: in.ay_mps2 = (gd_real)NAN; break;
	case 2: in.steer_wheel_rad = (gd_real)INFINITY; break;
	case 3: in.dt_s = (gd_real)-1.0; break;
	case 4: in.wheel_valid[0] = in.wheel_valid[1] = in.wheel_valid[2] = in.wheel_valid[3] = 0; break;
	default: break;
	}
	observer_step(o, &in, &e);
	assert_true(isfinite(e.beta_rad) && isfinite(e.mu));
}

static void test_observer_allocates_nothing(void **state)
{
	static struct observer o;
	struct vehicle_params vp;
	struct observer_tuning tun;
	static struct sim_openloop car;
	struct sim_vehicle_params tp;
	struct sim_sensor_params sp;
	unsigned long calls;
	int k, i;

	(void)state;
	sim_openloop_default_params(&tp, &sp);
	sim_openloop_init(&car, &tp, &sp, 60.0 / 3.6, 7);
	vehicle_params_defaults(&vp);
	observer_tuning_defaults(&tun);

	alloc_count_reset();
	assert_int_equal(observer_init(&o, &vp, &tun, NULL), 0);
	/* chicane, with corrupted inputs now and then */
	for (k = 0; k < 800; k++)
		step_truth(&o, &car, sim_openloop_chicane_delta(&tp, k * DT, 2.0), 1.0, k % 50 == 0 ? 1 + (k / 50) % 4 : 0);
	/* recovery ladder */
	for (i = 0; i < o.nx; i++)
		o.ukf.p[i * o.nx + i] = GD_R(-1.0);
	for (k = 0; k < 100; k++)
		step_truth(&o, &car, 0.0, 1.0, 0);
	/* stop (low-speed hold), start again */
	car.v_set_mps = 0.0;
	for (k = 0; k < 1500; k++)
		step_truth(&o, &car, 0.02, 1.0, 0);
	car.v_set_mps = 15.0;
	for (k = 0; k < 800; k++)
		step_truth(&o, &car, 0.0, 0.5, 0);
	observer_reset(&o);
	for (k = 0; k < 100; k++)
		step_truth(&o, &car, 0.01, 0.5, 0);

	calls = alloc_count_total(); /* before anything prints */
	print_message("allocator calls: %lu (resets %u, low-speed steps %u, refused %u)\n",
	              calls, observer_counters(&o)->resets,
	              observer_counters(&o)->low_speed_steps, observer_counters(&o)->refused_steps);
	assert_true(observer_counters(&o)->low_speed_steps > 0);
	assert_true(observer_counters(&o)->refused_steps > 0);
	assert_true(o.ukf.n.chol_reset + o.ukf.n.chol_jitter > 0);
	assert_int_equal(calls, 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_observer_allocates_nothing),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
