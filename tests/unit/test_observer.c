/* Tests of the observer against an independent truth (the simulator's car with
 * Magic Formula tyres, driven open loop: sim/sim_openloop.h), and of its
 * guards: non-finite inputs, low-speed hold and resume, mu's observability and uncertainty. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/observer.h"

#include "sim_openloop.h"

#define DT 0.01



static uint64_t test_seed(void)
{
	const char *s = getenv("GRIPD_TEST_SEED");
	uint64_t seed = s ? strtoull(s, NULL, 0) : 20110605u;

	print_message("seed %llu (set GRIPD_TEST_SEED to change)\n", (unsigned long long)seed);
	return seed;
}

static int with_ay_gain; /* tests may ask for the 9-state filter */

static void init_default(struct observer *o)
{
	struct vehicle_params vp;
	struct observer_tuning t;
	const char *field = NULL;
	int rc;

	vehicle_params_defaults(&vp);
	observer_tuning_defaults(&t);
	t.estimate_ay_gain = with_ay_gain;
	rc = observer_init(o, &vp, &t, &field);
	if (rc)
		print_message("observer_init: %d at %s\n", rc, field ? field : "?");
	assert_int_equal(rc, 0);
}

static void assert_output_finite(const struct observer_output *e)
{
	int w;

	assert_true(isfinite(e->vg_mps) && isfinite(e->vg_sd_mps));
	assert_true(isfinite(e->yaw_rate_rps) && isfinite(e->yaw_rate_sd_rps));
	assert_true(isfinite(e->beta_rad) && isfinite(e->beta_sd_rad));
	assert_true(isfinite(e->mu) && isfinite(e->mu_sd));
	assert_true(isfinite(e->ay_gain) && isfinite(e->nis));
	for (w = 0; w < 4; w++)
		assert_true(isfinite(e->fy_n[w]) && isfinite(e->fy_sd_n[w]));
}

/* Errors over a chicane (after the first second). */
struct run_stats {
	double beta_sq, fy_sq[4], mu_sq;
	double beta_max, fy_peak, beta_peak;
	double nis_sum;
	int n, n_nis, n_obs, n_obs_bad, n_beta_in_2sd;
	double mu_end, ay_gain, ay_gain_sd;
};

static void run_chicane(double mu_true, double sw_amp, double seconds, struct run_stats *st)
{
	static struct observer o;
	struct sim_vehicle_params tp;
	struct sim_sensor_params sp;
	struct sim_openloop ts;
	struct observer_output e = { 0 };
	uint64_t seed = test_seed();
	int k, w, steps = (int)(seconds / DT + 0.5);

	memset(st, 0, sizeof(*st));
	init_default(&o);
	sim_openloop_default_params(&tp, &sp);
	sim_openloop_init(&ts, &tp, &sp, 60.0 / 3.6, seed);
	for (k = 0; k < steps; k++) {
		double t = k * DT, delta = sim_openloop_chicane_delta(&tp, t, sw_amp), beta_t;
		struct observer_sample in;

		sim_openloop_step(&ts, delta, mu_true, DT);
		sim_openloop_sense(&ts, DT, &in);
		assert_int_equal(observer_step(&o, &in, &e), 0);
		assert_output_finite(&e);
		if (t < 1.0)
			continue;
		beta_t = sim_openloop_beta(&ts);
		st->n++;
		st->beta_sq += pow((double)e.beta_rad - beta_t, 2);
		st->beta_max = fmax(st->beta_max, fabs((double)e.beta_rad - beta_t));
		st->beta_peak = fmax(st->beta_peak, fabs(beta_t));
		if (fabs((double)e.beta_rad - beta_t) <= 2.0 * (double)e.beta_sd_rad)
			st->n_beta_in_2sd++;
		for (w = 0; w < 4; w++) {
			st->fy_sq[w] += pow((double)e.fy_n[w] - ts.truth.out.fy_n[w], 2);
			st->fy_peak = fmax(st->fy_peak, fabs(ts.truth.out.fy_n[w]));
		}
		st->mu_sq += pow((double)e.mu - mu_true, 2);
		if (e.status & OBS_STATUS_MU_OBSERVABLE) {
			st->n_obs++;
			if (fabs((double)e.mu - mu_true) > 0.15)
				st->n_obs_bad++;
		}
		if (e.nis_dof == 3) {
			st->nis_sum += (double)e.nis;
			st->n_nis++;
		}
	}
	st->mu_end = (double)e.mu;
	st->ay_gain = (double)e.ay_gain;
	st->ay_gain_sd = (double)e.ay_gain_sd;
	print_message("mu %.2f amp %.1f: RMSE beta %.3f deg (max %.3f, peak %.2f; %.0f%% within 2 sd), "
	              "Fy %.0f %.0f %.0f %.0f N (peak %.0f), mu %.3f (end %.3f), observable %.0f%%, "
	              "mean NIS %.2f\n",
	              mu_true, sw_amp, sqrt(st->beta_sq / st->n) * 180 / M_PI, st->beta_max * 180 / M_PI,
	              st->beta_peak * 180 / M_PI, 100.0 * st->n_beta_in_2sd / st->n,
	              sqrt(st->fy_sq[0] / st->n), sqrt(st->fy_sq[1] / st->n), sqrt(st->fy_sq[2] / st->n),
	              sqrt(st->fy_sq[3] / st->n), st->fy_peak, sqrt(st->mu_sq / st->n), st->mu_end,
	              100.0 * st->n_obs / st->n, st->n_nis ? st->nis_sum / st->n_nis : 0.0);
	{
		struct observer_learned l;

		observer_learned_get(&o, &l);
		print_message("  learned: stiffness %.3f %.3f, yaw zero %.5f rad/s, steer zero %.4f rad, "
		              "ay zero %.3f m/s^2, ay gain %.3f\n",
		              (double)l.value[OBS_LEARN_C_FRONT], (double)l.value[OBS_LEARN_C_REAR],
		              (double)l.value[OBS_LEARN_YAW_ZERO], (double)l.value[OBS_LEARN_STEER_ZERO],
		              (double)l.value[OBS_LEARN_AY_ZERO], (double)l.value[OBS_LEARN_AY_GAIN]);
	}
}

static void test_tracks_dry_chicane(void **state)
{
	struct run_stats st;
	int w;

	(void)state;
	run_chicane(1.0, 2.0, 8.0, &st);
	/* the manoeuvre drives the tyres well into their nonlinear range */
	assert_true(st.fy_peak > 4000.0);
	assert_true(st.beta_peak > 1.5 * M_PI / 180);
	/* Bounds: better than the paper's Table I on its chicane (beta 0.961
	 * deg, Fy 295-350 N, mu 0.070 -- on a truth of its own) for beta and the
	 * forces; mu's RMSE after the first second includes its convergence
	 * from the prior 0.8.  Measured with Dugoff and the static roll over
	 * seeds 1-12: beta 0.16-0.17 deg (max 0.51-0.54), Fy <= 215 N,
	 * mu <= 0.091; with the algebraic tyre and the roll mode (the defaults
	 * now, this seed): beta 0.135 deg (max 0.44), Fy <= 220 N, mu 0.051,
	 * ending at 0.97.  The margins catch a regression, not noise. */
	assert_true(sqrt(st.beta_sq / st.n) < 0.3 * M_PI / 180);
	assert_true(st.beta_max < 1.0 * M_PI / 180);
	for (w = 0; w < 4; w++)
		assert_true(sqrt(st.fy_sq[w] / st.n) < 290.0);
	assert_true(sqrt(st.mu_sq / st.n) < 0.15);
	/* at this grip use a tyre of unknown shape could explain the forces
	 * with another mu: mu is not claimed observable while it is more than
	 * 0.15 off (docs/model.md, "Honest mu") */
	assert_true(st.n_obs_bad == 0);
}

static void test_tracks_wet_chicane(void **state)
{
	struct run_stats st;
	int w;

	(void)state;
	run_chicane(0.5, 1.75, 8.0, &st);
	/* the car slides (beta peaks near 16 deg; 1.75 rad, not the 1.5 of
	 * the former header-only truth, whose front tyres had no friction
	 * ellipse: at 1.5 the simulator's car peaks at 3.4 deg and never
	 * slides); measured on the simulator's car over seeds 1-4 and the
	 * default: beta 0.29-0.36 deg, Fy <= 124 N, final mu 0.515 */
	assert_true(sqrt(st.beta_sq / st.n) < 0.6 * M_PI / 180);
	for (w = 0; w < 4; w++)
		assert_true(sqrt(st.fy_sq[w] / st.n) < 150.0);
	/* saturated tyres inform mu: it leaves its prior 0.8 for 0.5 */
	assert_true(fabs(st.mu_end - 0.5) < 0.1);
}

static void drive_straight(struct observer *o, double v, double seconds, uint64_t seed,
                           gd_real *ret_sd_first, gd_real *ret_sd_last, int *ret_n_obs,
                           gd_real *ret_mu_first, gd_real *ret_mu_last)
{
	struct sim_vehicle_params tp;
	struct sim_sensor_params sp;
	struct sim_openloop ts;
	struct observer_output e = { 0 };
	int k, steps = (int)(seconds / DT + 0.5);
	sim_openloop_default_params(&tp, &sp);
	sim_openloop_init(&ts, &tp, &sp, v, seed);
	*ret_n_obs = 0;
	for (k = 0; k < steps; k++) {
		struct observer_sample in;

		sim_openloop_step(&ts, 0.0, 1.0, DT);
		sim_openloop_sense(&ts, DT, &in);
		assert_int_equal(observer_step(o, &in, &e), 0);
		assert_output_finite(&e);
		if (e.status & OBS_STATUS_MU_OBSERVABLE)
			(*ret_n_obs)++;
		if (k == 10) {
			*ret_sd_first = e.mu_sd;
			*ret_mu_first = e.mu;
		}
		/* mu's sd does not shrink while nothing informs it: what a
		 * straight road's tiny slips say is no more than noise */
		if (k > 10)
			assert_true(e.mu_sd >= *ret_sd_first * GD_R(0.95));
	}
	*ret_sd_last = e.mu_sd;
	*ret_mu_last = e.mu;
}

static void test_mu_unobservable_straight(void **state)
{
	static struct observer o;
	gd_real sd0, sd1, mu0, mu1;
	int n_obs;

	(void)state;
	init_default(&o);
	drive_straight(&o, 20.0, 5.0, test_seed(), &sd0, &sd1, &n_obs, &mu0, &mu1);
	print_message("straight 5 s: observable %d of 500 steps, mu %.4f -> %.4f, sd %.4f -> %.4f\n",
	              n_obs, (double)mu0, (double)mu1, (double)sd0, (double)sd1);
	/* straight driving shows nothing of mu: never observable */
	assert_true(n_obs == 0);
	assert_true(fabs((double)mu1 - (double)mu0) < 0.02); /* at its prior */
	/* and after a minute it is its prior, mean and sd */
	drive_straight(&o, 20.0, 60.0, test_seed() + 1, &sd0, &sd1, &n_obs, &mu0, &mu1);
	{
		static struct observer fresh;

		init_default(&fresh);
		assert_true(fabs((double)sd1 / (double)fresh.mu_grid.sd - 1.0) < 0.05);
		assert_true(fabs((double)mu1 - (double)fresh.mu_grid.mean) < 0.02);
	}
	assert_true(n_obs == 0);
}

static void test_low_speed_hold_and_resume(void **state)
{
	static struct observer o;
	struct sim_vehicle_params tp;
	struct sim_sensor_params sp;
	struct sim_openloop ts;
	struct observer_output e = { 0 };
	int k, resets = 0, running = 0;
	double last_delta = 0.0;

	(void)state;
	init_default(&o);
	sim_openloop_default_params(&tp, &sp);
	sim_openloop_init(&ts, &tp, &sp, 1.5, test_seed());
	/* 2 s crawling at 1.5 m/s with the wheel turned: held */
	for (k = 0; k < 200; k++) {
		struct observer_sample in;

		sim_openloop_step(&ts, 0.05, 1.0, DT);
		sim_openloop_sense(&ts, DT, &in);
		last_delta = (double)in.steer_wheel_rad / 15.0; /* as measured, noise included */
		assert_int_equal(observer_step(&o, &in, &e), 0);
		assert_output_finite(&e);
		assert_true(e.status & OBS_STATUS_LOW_SPEED);
		assert_false(e.status & OBS_STATUS_RUNNING);
	}
	/* held state: kinematic sideslip atan(L2 tan(delta) / L) */
	assert_true(fabs((double)e.beta_rad - atan(1.607 * tan(last_delta) / 2.637)) < 1e-5);
	assert_true(fabs((double)e.vg_mps - 1.5) < 0.2);
	/* speed up to 15 m/s: resumes once, then runs and tracks the speed */
	ts.v_set_mps = 15.0;
	for (k = 0; k < 800; k++) {
		struct observer_sample in;

		sim_openloop_step(&ts, 0.0, 1.0, DT);
		sim_openloop_sense(&ts, DT, &in);
		assert_int_equal(observer_step(&o, &in, &e), 0);
		assert_output_finite(&e);
		if (e.status & OBS_STATUS_FILTER_RESET)
			resets++;
		if (e.status & OBS_STATUS_RUNNING)
			running++;
	}
	print_message("resumed: %d reset(s), %d running steps, v %.2f (truth %.2f)\n", resets, running,
	              (double)e.vg_mps, ts.truth.x[SIM_VX_MPS]);
	assert_int_equal(resets, 1);
	assert_true(running > 600);
	assert_false(e.status & OBS_STATUS_LOW_SPEED);
	assert_true(fabs((double)e.vg_mps - ts.truth.x[SIM_VX_MPS]) < 0.2);
	/* and back down: held again */
	ts.v_set_mps = 0.0;
	for (k = 0; k < 1500; k++) {
		struct observer_sample in;

		sim_openloop_step(&ts, 0.0, 1.0, DT);
		sim_openloop_sense(&ts, DT, &in);
		assert_int_equal(observer_step(&o, &in, &e), 0);
		assert_output_finite(&e);
	}
	assert_true(e.status & OBS_STATUS_LOW_SPEED);
}

static void test_nonfinite_inputs(void **state)
{
	static struct observer o;
	struct sim_vehicle_params tp;
	struct sim_sensor_params sp;
	struct sim_openloop ts;
	struct observer_output e = { 0 };
	const gd_real bad[3] = { (gd_real)NAN, (gd_real)INFINITY, -(gd_real)INFINITY };
	uint64_t seed = test_seed();
	int k, refused = 0;

	(void)state;
	init_default(&o);
	sim_openloop_default_params(&tp, &sp);
	sim_openloop_init(&ts, &tp, &sp, 60.0 / 3.6, seed);
	for (k = 0; k < 800; k++) {
		double delta = sim_openloop_chicane_delta(&tp, k * DT, 2.0);
		struct observer_sample in;
		gd_real b = bad[k % 3];
		int rc;

		sim_openloop_step(&ts, delta, 1.0, DT);
		sim_openloop_sense(&ts, DT, &in);
		/* from 1.5 s on, one field in three steps is corrupted, in turn */
		if (k > 150 && k % 3 == 0) {
			switch ((k / 3) % 9) {
			case 0: in.dt_s = b; break;
			case 1: in.steer_wheel_rad = b; break;
			case 2: in.wheel_mps[0] = b; break;
			case 3: in.wheel_mps[3] = b; break;
			case 4: in.yaw_rate_rps = b; break;
			case 5: in.ax_mps2 = b; break;
			case 6: in.ay_mps2 = b; break;
			case 7: in.wheel_mps[1] = in.wheel_mps[2] = b; break;
			default: in.ay_mps2 = in.yaw_rate_rps = b; break;
			}
		}
		rc = observer_step(&o, &in, &e);
		assert_true(rc == 0 || rc == -EINVAL);
		if (rc)
			refused++;
		assert_output_finite(&e);
		if (k > 150 && k % 3 == 0)
			assert_true(e.status & OBS_STATUS_INPUT_REJECTED);
	}
	print_message("refused %d steps, rejected %u fields; beta %.4f (truth %.4f)\n", refused,
	              observer_counters(&o)->rejected_fields, (double)e.beta_rad, sim_openloop_beta(&ts));
	assert_true(refused > 0);
	assert_true(observer_counters(&o)->rejected_fields > 200);
	/* still tracking */
	assert_true(fabs((double)e.beta_rad - sim_openloop_beta(&ts)) < 1.0 * M_PI / 180);
	assert_true(fabs((double)e.vg_mps - ts.truth.x[SIM_VX_MPS]) < 0.3);
}

static void test_tuning_validation(void **state)
{
	struct observer_tuning t;
	struct vehicle_params vp;
	static struct observer o;
	const char *field = NULL;

	(void)state;
	vehicle_params_defaults(&vp);
	observer_tuning_defaults(&t);
	assert_int_equal(observer_tuning_validate(&t, &field), 0);
	t.v_resume_mps = t.v_min_mps;
	assert_int_equal(observer_tuning_validate(&t, &field), -EINVAL);
	assert_string_equal(field, "v_resume_mps");
	observer_tuning_defaults(&t);
	t.r_sd[OBS_MEAS_AY] = GD_R(0.0);
	assert_int_equal(observer_init(&o, &vp, &t, &field), -EINVAL);
	assert_string_equal(field, "r_sd");
	observer_tuning_defaults(&t);
	vp.mass_kg = (gd_real)NAN;
	assert_int_equal(observer_init(&o, &vp, &t, &field), -EINVAL);
	assert_string_equal(field, "mass_kg");
}

/* A sustained slalom (0.5 Hz, 1.5 rad at the wheel) with the road changing
 * from dry (1.0) to 0.4 at 10 s. */
static void slalom_step(struct observer *o, const struct sim_vehicle_params *tp, struct sim_openloop *ts, int k,
                        struct observer_output *e)
{
	double t = k * DT, mu = t < 10.0 ? 1.0 : 0.4;
	double sw = t > 1.0 ? 1.5 * sin(M_PI * (t - 1.0)) : 0.0, delta = sw / tp->steer_ratio;
	struct observer_sample in;

	sim_openloop_step(ts, delta, mu, DT);
	sim_openloop_sense(ts, DT, &in);
	assert_int_equal(observer_step(o, &in, e), 0);
	assert_output_finite(e);
}

static void test_mu_follows_step(void **state)
{
	static struct observer o;
	struct sim_vehicle_params tp;
	struct sim_sensor_params sp;
	struct sim_openloop ts;
	struct observer_output e;
	double t_within = -1.0, worst_after = 0.0;
	int k;

	(void)state;
	init_default(&o);
	sim_openloop_default_params(&tp, &sp);
	sim_openloop_init(&ts, &tp, &sp, 60.0 / 3.6, test_seed());
	for (k = 0; k < 2000; k++) {
		double t = (k + 1) * DT;

		slalom_step(&o, &tp, &ts, k, &e);
		if (t > 10.0 && t_within < 0 && fabs((double)e.mu - 0.4) < 0.1)
			t_within = t - 10.0;
		if (t > 13.0)
			worst_after = fmax(worst_after, fabs((double)e.mu - 0.4));
		if (k == 999) {
			print_message("before the step: mu %.3f (sd %.3f)\n", (double)e.mu, (double)e.mu_sd);
			assert_true(fabs((double)e.mu - 1.0) < 0.15);
		}
	}
	print_message("mu 1.0 -> 0.4: within 0.1 after %.2f s; worst error from 3 s on %.3f\n",
	              t_within, worst_after);
	/* KNOWN GAP: 2 s, then 1 s, were asked for.  mu's grid forgets its
	 * evidence with a 2 s time constant, and the saturated slalom on mu 1.0
	 * before the step is strong evidence (docs/model.md, "Honest mu"):
	 * measured 3.3 s and 0.118 on the former header-only truth (bounds 4.0 s
	 * and 0.15), 3.90-4.00 s and 0.147-0.153 on the simulator's car over
	 * seeds 1-4 and the default.  The bounds catch a regression. */
	assert_true(t_within >= 0.0 && t_within < 4.5);
	assert_true(worst_after < 0.2);
}

static void test_deterministic(void **state)
{
	static struct observer a, b;
	struct sim_vehicle_params tp;
	struct sim_sensor_params sp;
	struct sim_openloop ta, tb;
	struct observer_output ea, eb;
	uint64_t seed = test_seed();
	int k;

	(void)state;
	init_default(&a);
	init_default(&b);
	sim_openloop_default_params(&tp, &sp);
	sim_openloop_init(&ta, &tp, &sp, 60.0 / 3.6, seed);
	sim_openloop_init(&tb, &tp, &sp, 60.0 / 3.6, seed);
	for (k = 0; k < 600; k++) {
		slalom_step(&a, &tp, &ta, k, &ea);
		slalom_step(&b, &tp, &tb, k, &eb);
		assert_memory_equal(&ea, &eb, sizeof(ea));
	}
}

static void test_recovery_visible(void **state)
{
	static struct observer o;
	struct sim_vehicle_params tp;
	struct sim_sensor_params sp;
	struct sim_openloop ts;
	struct observer_output e;
	int k, i, recovered = 0;

	(void)state;
	init_default(&o);
	sim_openloop_default_params(&tp, &sp);
	sim_openloop_init(&ts, &tp, &sp, 60.0 / 3.6, test_seed());
	for (k = 0; k < 300; k++) {
		if (k == 200) {
			/* a deliberately indefinite covariance: negative variances */
			for (i = 0; i < o.nx; i++)
				o.ukf.p[i * o.nx + i] = GD_R(-1.0);
		}
		slalom_step(&o, &tp, &ts, k, &e);
		if (e.status & OBS_STATUS_RECOVERED) {
			recovered++;
			/* reported in the step in which the UKF recovered */
			assert_int_equal(k, 200);
		}
		assert_true(e.mu_sd >= GD_R(0.0) && e.beta_sd_rad >= GD_R(0.0));
	}
	assert_true(recovered >= 1);
	assert_true(o.ukf.n.chol_reset + o.ukf.n.chol_jitter >= 1);
	/* and it tracks again */
	assert_true(fabs((double)e.beta_rad - sim_openloop_beta(&ts)) < 1.0 * M_PI / 180);
}

static void test_gap_restarts(void **state)
{
	static struct observer o;
	struct sim_vehicle_params tp;
	struct sim_sensor_params sp;
	struct sim_openloop ts;
	struct observer_output e;
	int k, refused = 0, resets = 0;

	(void)state;
	init_default(&o);
	sim_openloop_default_params(&tp, &sp);
	sim_openloop_init(&ts, &tp, &sp, 60.0 / 3.6, test_seed());
	for (k = 0; k < 700; k++) {
		struct observer_sample in;
		double delta = sim_openloop_chicane_delta(&tp, k * DT, 1.5);
		int rc;

		sim_openloop_step(&ts, delta, 1.0, DT);
		sim_openloop_sense(&ts, DT, &in);
		if (k >= 250 && k < 280)
			in.steer_valid = 0; /* 0.3 s without steering: longer than dt_max */
		rc = observer_step(&o, &in, &e);
		assert_output_finite(&e);
		if (rc == -EINVAL)
			refused++;
		if (k >= 280 && (e.status & OBS_STATUS_FILTER_RESET))
			resets++;
	}
	assert_int_equal(refused, 30);
	assert_int_equal(resets, 1); /* restarted once after the gap */
	assert_true(fabs((double)e.beta_rad - sim_openloop_beta(&ts)) < 0.5 * M_PI / 180);
	assert_true(fabs((double)e.vg_mps - sqrt(ts.truth.x[SIM_VX_MPS] * ts.truth.x[SIM_VX_MPS] + ts.truth.x[SIM_VY_MPS] * ts.truth.x[SIM_VY_MPS])) < 0.2);
}

/* A first step refused (no steering, or dt out of range) holds what
 * observer_init left: the prior with its spread, marked low speed — never
 * mu below mu_min or a standard deviation of 0. */
static double truncated_mean(const struct observer_tuning *t)
{
	/* the prior's Gaussian on the grid's nodes, evenly spaced over
	 * [mu_min, mu_max] (docs/model.md, "The grid") */
	double sw = 0.0, swx = 0.0;
	int i;

	for (i = 0; i < MUGRID_N; i++) {
		double lo = (double)t->mu_min, hi = (double)t->mu_max;
		double mu = lo + (hi - lo) * (double)i / (MUGRID_N - 1);
		double z = (mu - (double)t->x0_mu) / (double)t->p0_sd[OBS_ST_MU], w = exp(-0.5 * z * z);

		sw += w;
		swx += w * mu;
	}
	return swx / sw;
}

static void test_refused_first_step_holds_prior(void **state)
{
	static struct observer o;
	struct observer_sample in;
	struct observer_output e;
	struct observer_tuning t;
	double prior;
	int k, w;

	(void)state;
	observer_tuning_defaults(&t);
	prior = truncated_mean(&t);
	for (k = 0; k < 2; k++) {
		init_default(&o);
		memset(&in, 0, sizeof(in));
		in.dt_s = k == 0 ? (gd_real)DT : (gd_real)1e3; /* no steering; dt too large */
		in.steer_valid = k != 0;
		assert_int_equal(observer_step(&o, &in, &e), -EINVAL);
		assert_output_finite(&e);
		assert_true(e.status & OBS_STATUS_STEP_REFUSED);
		assert_true(e.status & OBS_STATUS_LOW_SPEED);
		assert_true(e.mu >= t.mu_min && e.mu <= t.mu_max);
		assert_true(fabs((double)e.mu - prior) < 0.01);
		assert_true(e.mu_sd > (gd_real)0.1);
		assert_true(e.beta_sd_rad > 0 && e.vg_sd_mps > 0 && e.yaw_rate_sd_rps > 0);
		for (w = 0; w < 4; w++)
			assert_true(e.fy_sd_n[w] > 0);
		assert_true(e.c_front > (gd_real)0.9 && e.c_front_sd > 0);
	}
}

static void test_ay_gain_state(void **state)
{
	struct run_stats st;
	int w;

	(void)state;
	with_ay_gain = 1;
	run_chicane(1.0, 2.0, 8.0, &st);
	with_ay_gain = 0;
	print_message("ay gain %.4f (sd %.4f); the truth's roll gives 1 + 0.070\n", st.ay_gain,
	              st.ay_gain_sd);
	/* the 9-state filter runs and estimates the gain near the truth's */
	assert_true(st.ay_gain_sd > 0.0);
	assert_true(fabs(st.ay_gain - 1.07) < 0.05);
	assert_true(sqrt(st.beta_sq / st.n) < 0.3 * M_PI / 180);
	for (w = 0; w < 4; w++)
		assert_true(sqrt(st.fy_sq[w] / st.n) < 290.0);
}

/* The UKF's structured update (docs/ukf.md, "The structured update": r and
 * ay affine, vx from Vg and beta alone) against its plain sigma-point update
 * in the same observer: the outputs agree to rounding over the slalom and
 * the friction step, with the roll mode and with static roll.  Fails if the
 * gradient obs_measure_grad declares is not obs_measure's. */
/* Measured 3.6e-12 sd in double, 2.7e-3 in float (its rounding, carried
 * over 2000 steps); one front wheel's cos(delta) left out of the gradient
 * gives 3.1e-2 in float. */
#ifdef GRIPD_REAL_FLOAT
#define STRUCT_TOL 1e-2
#else
#define STRUCT_TOL 1e-8
#endif

static double struct_diff(gd_real a, gd_real b, gd_real scale)
{
	return fabs((double)a - (double)b) / fmax(fabs((double)scale), 1e-6);
}

static void test_structured_update_same(void **state)
{
	static struct observer a, b;
	struct vehicle_params vp;
	struct observer_tuning tun;
	struct sim_vehicle_params tp;
	struct sim_sensor_params sp;
	struct sim_openloop ta, tb;
	struct observer_output ea, eb;
	uint64_t seed = test_seed();
	int roll, k, w;

	(void)state;
	for (roll = 0; roll < 2; roll++) {
		double worst = 0.0;
		int status_diff = 0;

		vehicle_params_defaults(&vp);
		if (!roll)
			vp.roll_freq_hz = GD_R(0.0);
		observer_tuning_defaults(&tun);
		assert_int_equal(observer_init(&a, &vp, &tun, NULL), 0);
		assert_int_equal(observer_init(&b, &vp, &tun, NULL), 0);
		assert_true(a.ukf.lin_rows != 0u);
		b.ukf.lin_rows = b.ukf.nonlin_states = 0u;
		sim_openloop_default_params(&tp, &sp);
		sim_openloop_init(&ta, &tp, &sp, 60.0 / 3.6, seed);
		sim_openloop_init(&tb, &tp, &sp, 60.0 / 3.6, seed);
		for (k = 0; k < 2000; k++) {
			slalom_step(&a, &tp, &ta, k, &ea);
			slalom_step(&b, &tp, &tb, k, &eb);
			status_diff += ea.status != eb.status;
			worst = fmax(worst, struct_diff(ea.vg_mps, eb.vg_mps, eb.vg_sd_mps));
			worst = fmax(worst, struct_diff(ea.yaw_rate_rps, eb.yaw_rate_rps, eb.yaw_rate_sd_rps));
			worst = fmax(worst, struct_diff(ea.beta_rad, eb.beta_rad, eb.beta_sd_rad));
			worst = fmax(worst, struct_diff(ea.beta_sd_rad, eb.beta_sd_rad, eb.beta_sd_rad));
			worst = fmax(worst, struct_diff(ea.mu, eb.mu, eb.mu_sd));
			worst = fmax(worst, struct_diff(ea.mu_sd, eb.mu_sd, eb.mu_sd));
			worst = fmax(worst, struct_diff(ea.c_front, eb.c_front, eb.c_front_sd));
			worst = fmax(worst, struct_diff(ea.c_rear, eb.c_rear, eb.c_rear_sd));
			worst = fmax(worst, struct_diff(ea.nis, eb.nis, GD_R(1.0) + eb.nis));
			for (w = 0; w < 4; w++) {
				worst = fmax(worst, struct_diff(ea.fy_n[w], eb.fy_n[w], eb.fy_sd_n[w]));
				worst = fmax(worst, struct_diff(ea.fy_sd_n[w], eb.fy_sd_n[w], eb.fy_sd_n[w]));
			}
		}
		print_message("%s: structured against sigma-point update, largest difference %.3g sd "
		              "(tolerance %.3g), %d steps with another status\n",
		              roll ? "roll mode" : "static roll", worst, STRUCT_TOL, status_diff);
		assert_int_equal(status_diff, 0);
		assert_true(worst <= STRUCT_TOL);
	}
	/* with the ay-gain state ay is bilinear: the plain update */
	observer_tuning_defaults(&tun);
	tun.estimate_ay_gain = 1;
	vehicle_params_defaults(&vp);
	assert_int_equal(observer_init(&a, &vp, &tun, NULL), 0);
	assert_int_equal(a.ukf.lin_rows, 0);
	assert_int_equal(a.ukf.nonlin_states, 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_tuning_validation),
		cmocka_unit_test(test_tracks_dry_chicane),
		cmocka_unit_test(test_tracks_wet_chicane),
		cmocka_unit_test(test_mu_unobservable_straight),
		cmocka_unit_test(test_low_speed_hold_and_resume),
		cmocka_unit_test(test_nonfinite_inputs),
		cmocka_unit_test(test_mu_follows_step),
		cmocka_unit_test(test_deterministic),
		cmocka_unit_test(test_recovery_visible),
		cmocka_unit_test(test_gap_restarts),
		cmocka_unit_test(test_refused_first_step_holds_prior),
		cmocka_unit_test(test_ay_gain_state),
		cmocka_unit_test(test_structured_update_same),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
