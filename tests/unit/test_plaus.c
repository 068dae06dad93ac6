/* plaus_: each check trips on its own fault after TripTime, not on a consistent steady turn, and clears after ClearTime. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <errno.h>
#include <math.h>
#include <string.h>

#include "gripd/plaus.h"

#define TRACK_M 1.56
#define STEP_US 10000

/* gripd's default car (vehicle.h): understeer gradient 0.0021 rad per m/s^2 */
static const struct plaus_vehicle car = {
	.track_m = TRACK_M, .l1_m = 1.030, .l2_m = 1.607, .mass_kg = 1400.0,
	.steering_ratio = 15.0, .c_front_npr = 60000.0, .c_rear_npr = 55000.0,
};

/* A steady left turn at v on radius, everything consistent; the steering
 * as the car's linear single-track model has it: ratio (L / R + K ay). */
static void turn(struct plaus_input *in, double v, double radius)
{
	double r = v / radius, l = car.l1_m + car.l2_m;
	double k = car.mass_kg / l * (car.l2_m / (2.0 * car.c_front_npr) - car.l1_m / (2.0 * car.c_rear_npr));

	memset(in, 0, sizeof(*in));
	in->yaw_rate_rps = r;
	in->ay_mps2 = v * r;
	in->wheel_mps[0] = in->wheel_mps[2] = v - 0.5 * TRACK_M * r;
	in->wheel_mps[1] = in->wheel_mps[3] = v + 0.5 * TRACK_M * r;
	in->steer_wheel_rad = car.steering_ratio * (l / radius + k * v * r);
	in->vg_mps = v;
	in->beta_rad = 0.01;
	/* nothing learned yet */
	in->yaw_zero_sd_rps = in->steer_zero_sd_rad = in->understeer_sd = 1.0;
	in->steer_ok = in->yaw_ok = in->ax_ok = in->ay_ok = in->est_ok = true;
	in->wheel_ok[0] = in->wheel_ok[1] = in->wheel_ok[2] = in->wheel_ok[3] = true;
}

/* 20 m/s on 125 m: ay 3.2 m/s^2, steering 0.42 rad */
static void steady_turn(struct plaus_input *in)
{
	turn(in, 20.0, 125.0);
}

/* Sensor noise of a few resolution steps (no real input repeats its raw
 * value at speed), far below every check's tolerance; frozen: the inputs
 * (enum plaus_frozen bits) left without it. */
static void dither(struct plaus_input *in, int64_t t, unsigned frozen)
{
	double d = 1e-4 * (double)((t / STEP_US) % 7 - 3);
	int w;

	if (!(frozen & (1u << PLAUS_FZ_YAW)))
		in->yaw_rate_rps += d;
	if (!(frozen & (1u << PLAUS_FZ_AY)))
		in->ay_mps2 += 10.0 * d;
	if (!(frozen & (1u << PLAUS_FZ_AX)))
		in->ax_mps2 += 10.0 * d;
	if (!(frozen & (1u << PLAUS_FZ_STEER)))
		in->steer_wheel_rad += 10.0 * d;
	for (w = 0; w < 4; w++)
		if (!(frozen & (1u << (PLAUS_FZ_WHEEL_FL + w))))
			in->wheel_mps[w] += 10.0 * d;
}

/* Run n steps of in (dithered, but for the frozen inputs) from *t; returns
 * the bits of the last. */
static uint32_t run_frozen(struct plaus *p, const struct plaus_input *in, int64_t *t, int n,
			   unsigned frozen)
{
	uint32_t bits = 0;
	int i;

	for (i = 0; i < n; i++) {
		struct plaus_input d = *in;

		dither(&d, *t, frozen);
		bits = plaus_step(p, &d, *t);
		*t += STEP_US;
	}
	return bits;
}

static uint32_t run(struct plaus *p, const struct plaus_input *in, int64_t *t, int n)
{
	return run_frozen(p, in, t, n, 0);
}

static void init(struct plaus *p)
{
	struct plaus_config c;

	plaus_config_defaults(&c);
	assert_int_equal(plaus_init(p, &c, &car), 0);
}

static void test_clean_turn_never_trips(void **state)
{
	struct plaus p;
	struct plaus_input in;
	int64_t t = 0;

	(void)state;
	init(&p);
	steady_turn(&in);
	assert_int_equal(run(&p, &in, &t, 1000), 0);
	assert_int_equal(p.n.trips[PLAUS_YAW_WHEELS] + p.n.trips[PLAUS_YAW_AY] + p.n.trips[PLAUS_WHEELS] +
				 p.n.trips[PLAUS_STEER_SIGN] + p.n.trips[PLAUS_BOUNDS] + p.n.trips[PLAUS_STEER_YAW] +
				 p.n.trips[PLAUS_STUCK],
			 0);
	assert_int_equal(p.n.failed_steps[PLAUS_STEER_YAW] + p.n.failed_steps[PLAUS_STUCK], 0);
	/* every input constant, and so its witness (a steady turn at a steady
	 * speed): no frozen sensor */
	assert_int_equal(run_frozen(&p, &in, &t, 500, (1u << PLAUS_FZ_N) - 1u), 0);
	assert_int_equal(p.n.failed_steps[PLAUS_STUCK], 0);
}

/* The steering reads 0.5 rad more at the wheel (more than twice the turn's): the yaw
 * rate it predicts is far above the measured one once the steering is
 * steady again; and the unchanged turn passes after ClearTime. */
static void test_steer_yaw(void **state)
{
	struct plaus p;
	struct plaus_input in, bad;
	int64_t t = 0;

	(void)state;
	init(&p);
	steady_turn(&in);
	run(&p, &in, &t, 100);
	bad = in;
	bad.steer_wheel_rad += 0.5;
	assert_true(run(&p, &bad, &t, 300) & (1u << PLAUS_STEER_YAW));
	assert_int_equal(p.n.trips[PLAUS_STEER_YAW], 1);
	assert_int_equal(p.n.trips[PLAUS_STEER_SIGN], 0);
	assert_int_equal(run(&p, &in, &t, 300) & (1u << PLAUS_STEER_YAW), 0);
	/* the twin: a steering 10 % high is within the configured car's band */
	bad = in;
	bad.steer_wheel_rad *= 1.1;
	assert_int_equal(run(&p, &bad, &t, 300) & (1u << PLAUS_STEER_YAW), 0);
}

/* A steering 50 % high: within the band of the configured stiffnesses'
 * 15 % at 20 m/s, but not once the understeer gradient (and the zeros)
 * are learned. */
static uint32_t steer_high_learned(bool know_understeer)
{
	struct plaus p;
	struct plaus_input in;
	int64_t t = 0;
	double l = car.l1_m + car.l2_m;

	init(&p);
	steady_turn(&in);
	in.yaw_zero_sd_rps = 0.001;
	in.steer_zero_sd_rad = 0.002;
	in.understeer = car.mass_kg / l * (car.l2_m / (2.0 * car.c_front_npr) - car.l1_m / (2.0 * car.c_rear_npr));
	in.understeer_sd = know_understeer ? 1e-5 : 1.0;
	run(&p, &in, &t, 100);
	in.steer_wheel_rad *= 1.5;
	return run(&p, &in, &t, 300) & (1u << PLAUS_STEER_YAW);
}

static void test_steer_yaw_learned(void **state)
{
	(void)state;
	assert_int_equal(steer_high_learned(true), 1u << PLAUS_STEER_YAW);
	assert_int_equal(steer_high_learned(false), 0);
}

/* Speeding up in the 125 m turn: the rear wheels' difference grows while
 * the yaw rate repeats its value; the same ramp with a live yaw rate passes. */
static uint32_t ramp(bool freeze_yaw)
{
	struct plaus p;
	struct plaus_input in;
	int64_t t = 0;
	uint32_t bits = 0;
	double r0;
	int i;

	init(&p);
	steady_turn(&in);
	r0 = in.yaw_rate_rps;
	for (i = 0; i < 300; i++) {
		turn(&in, 20.0 + 0.02 * i, 125.0);
		if (freeze_yaw)
			in.yaw_rate_rps = r0;
		bits |= run_frozen(&p, &in, &t, 1, freeze_yaw ? 1u << PLAUS_FZ_YAW : 0u);
	}
	return bits;
}

/* A yaw rate 5 deg/s high in a 60 m circle at 12 m/s: within the rear
 * wheels' and ay's tolerances each, but beyond half of each of the three
 * witnesses' on the same side; 2 deg/s is not. */
static uint32_t yaw_offset_in_circle(double offset_rps, struct plaus *p)
{
	struct plaus_input in;
	int64_t t = 0;

	init(p);
	turn(&in, 12.0, 60.0);
	run(p, &in, &t, 100);
	in.yaw_rate_rps += offset_rps;
	return run(p, &in, &t, 300);
}

static void test_yaw_joint(void **state)
{
	struct plaus p;

	(void)state;
	assert_int_equal(yaw_offset_in_circle(0.087, &p), 1u << PLAUS_YAW_JOINT);
	assert_int_equal(p.n.failed_steps[PLAUS_YAW_WHEELS] + p.n.failed_steps[PLAUS_YAW_AY] +
				 p.n.failed_steps[PLAUS_STEER_YAW],
			 0);
	assert_int_equal(yaw_offset_in_circle(0.035, &p), 0);
}

static void test_frozen_yaw(void **state)
{
	(void)state;
	assert_true(ramp(true) & (1u << PLAUS_STUCK));
	assert_int_equal(ramp(false) & (1u << PLAUS_STUCK), 0);
}

/* A fault applied from the steady turn: tripped only after TripTime (bounds
 * at once), exactly its own bit among those listed, cleared ClearTime after
 * the fault ends. */
static void check_fault(void (*fault)(struct plaus_input *), uint32_t want, uint32_t allowed)
{
	struct plaus p;
	struct plaus_input in, bad;
	int64_t t = 0, trip_us = 300000, clear_us = 1000000;
	int steps_trip = (int)(trip_us / STEP_US), steps_clear = (int)(clear_us / STEP_US);
	uint32_t bits;

	init(&p);
	steady_turn(&in);
	run(&p, &in, &t, 100);
	bad = in;
	fault(&bad);
	if (want != (1u << PLAUS_BOUNDS)) {
		bits = run(&p, &bad, &t, steps_trip); /* the failing run spans 0 .. trip - 1 step */
		assert_int_equal(bits & want, 0);
	}
	bits = run(&p, &bad, &t, 2);
	assert_true((bits & want) == want);
	assert_int_equal(bits & ~(want | allowed), 0);
	bits = run(&p, &in, &t, steps_clear);
	assert_true((bits & want) == want); /* passing, but not yet for ClearTime */
	bits = run(&p, &in, &t, 2);
	assert_int_equal(bits, 0);
}

static void yaw_flipped(struct plaus_input *in) { in->yaw_rate_rps = -in->yaw_rate_rps; }
static void ay_offset(struct plaus_input *in) { in->ay_mps2 += 3.0; }
static void wheel_stuck_low(struct plaus_input *in) { in->wheel_mps[0] = 10.0; }
static void steer_flipped(struct plaus_input *in) { in->steer_wheel_rad = -in->steer_wheel_rad; }
static void beta_huge(struct plaus_input *in) { in->beta_rad = 0.4; }
static void vg_off_wheels(struct plaus_input *in) { in->vg_mps = 40.0; }
static void rear_right_fast(struct plaus_input *in) { in->wheel_mps[3] += 1.5; }

static void test_yaw_flip(void **state)
{
	(void)state;
	/* the steering sign waits for the turn to be steady again (the yaw rate's low pass) */
	check_fault(yaw_flipped, (1u << PLAUS_YAW_WHEELS) | (1u << PLAUS_YAW_AY), 1u << PLAUS_STEER_SIGN);
}

static void test_ay_offset(void **state)
{
	(void)state;
	check_fault(ay_offset, 1u << PLAUS_YAW_AY, 0);
}

static void test_wheel_stuck(void **state)
{
	(void)state;
	check_fault(wheel_stuck_low, 1u << PLAUS_WHEELS, 1u << PLAUS_BOUNDS);
}

static void test_rear_wheel_difference(void **state)
{
	(void)state;
	/* 1.5 m/s on one rear wheel: 0.96 rad/s of wheel yaw rate more, within the wheel check's tolerance */
	check_fault(rear_right_fast, 1u << PLAUS_YAW_WHEELS, 0);
}

static void test_steer_flip(void **state)
{
	(void)state;
	check_fault(steer_flipped, 1u << PLAUS_STEER_SIGN, 0);
}

static void test_bounds_at_once(void **state)
{
	(void)state;
	check_fault(beta_huge, 1u << PLAUS_BOUNDS, 0);
	check_fault(vg_off_wheels, 1u << PLAUS_BOUNDS, 0);
}

/* Noise that fails now and then, each failing run shorter than TripTime, never trips. */
static void test_flicker_does_not_trip(void **state)
{
	struct plaus p;
	struct plaus_input in, bad;
	int64_t t = 0;
	int i;

	(void)state;
	init(&p);
	steady_turn(&in);
	bad = in;
	yaw_flipped(&bad);
	for (i = 0; i < 100; i++) {
		assert_int_equal(run(&p, &bad, &t, 25), 0); /* 250 ms failing */
		assert_int_equal(run(&p, &in, &t, 1), 0);
	}
	assert_true(p.n.failed_steps[PLAUS_YAW_AY] >= 2500);
	assert_int_equal(p.n.trips[PLAUS_YAW_AY], 0);
}

/* Not meaningful, not judged: standstill, hard braking (wheel slip), inputs not usable. */
static void test_skipped(void **state)
{
	struct plaus p;
	struct plaus_input in;
	int64_t t = 0;
	int w;

	(void)state;
	init(&p);
	steady_turn(&in);
	for (w = 0; w < 4; w++)
		in.wheel_mps[w] = 2.0; /* below MinSpeed: a flipped yaw rate means nothing here */
	in.yaw_rate_rps = -0.2;
	in.est_ok = false;
	assert_int_equal(run(&p, &in, &t, 200), 0);
	steady_turn(&in);
	in.ax_mps2 = -6.0; /* braking: the wheels slip, wheel checks skipped */
	in.wheel_mps[2] = 10.0;
	in.wheel_mps[3] = 10.0;
	in.vg_mps = 20.0;
	assert_int_equal(run(&p, &in, &t, 200) & ((1u << PLAUS_YAW_WHEELS) | (1u << PLAUS_WHEELS) |
						 (1u << PLAUS_BOUNDS)), 0);
	steady_turn(&in);
	in.yaw_ok = false;
	in.yaw_rate_rps = NAN;
	assert_int_equal(run(&p, &in, &t, 200), 0);
}

static void test_config(void **state)
{
	struct plaus_config c;
	struct plaus p;
	struct diag f;

	(void)state;
	plaus_config_defaults(&c);
	assert_int_equal(plaus_config_validate(&c, &f), 0);
	c.beta_max_rad = NAN;
	assert_int_equal(plaus_config_validate(&c, &f), -EINVAL);
	assert_string_equal(f.msg, "bad value of BetaMax");
	assert_int_equal(f.code, -EINVAL);
	plaus_config_defaults(&c);
	c.trip_us = -1;
	assert_int_equal(plaus_config_validate(&c, &f), -EINVAL);
	assert_string_equal(f.msg, "bad value of TripTime");
	plaus_config_defaults(&c);
	{
		struct plaus_vehicle bad = car;

		bad.track_m = 0.0;
		assert_int_equal(plaus_init(&p, &c, &bad), -EINVAL);
		bad = car;
		bad.c_rear_npr = NAN;
		assert_int_equal(plaus_init(&p, &c, &bad), -EINVAL);
	}
	c.enabled = false;
	assert_int_equal(plaus_init(&p, &c, &car), 0);
	{
		struct plaus_input in;
		int64_t t = 0;

		steady_turn(&in);
		yaw_flipped(&in);
		assert_int_equal(run(&p, &in, &t, 200), 0);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_clean_turn_never_trips),
		cmocka_unit_test(test_yaw_flip),
		cmocka_unit_test(test_ay_offset),
		cmocka_unit_test(test_wheel_stuck),
		cmocka_unit_test(test_rear_wheel_difference),
		cmocka_unit_test(test_steer_flip),
		cmocka_unit_test(test_steer_yaw),
		cmocka_unit_test(test_steer_yaw_learned),
		cmocka_unit_test(test_frozen_yaw),
		cmocka_unit_test(test_yaw_joint),
		cmocka_unit_test(test_bounds_at_once),
		cmocka_unit_test(test_flicker_does_not_trip),
		cmocka_unit_test(test_skipped),
		cmocka_unit_test(test_config),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
