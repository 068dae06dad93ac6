/* What the random-car family evaluation needs of gripsim: ordinary driving
 * within 35 % of the grip on every road, braking in a corner, the warm-up
 * prefix, the single-sample glitch and the sensor offsets of a --params file. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim_run.h"
#include "sim_truthfile.h"

#define SIM_G 9.80665

static struct sim_run run;
static struct sim_truth truth;
static struct dbc db;
static struct sim_esp esp;

static int setup(void **state)
{
	(void)state;
	struct diag derr;
	char err[256];
	if (sim_esp_load_dbc(&db, NULL, &derr) < 0 || sim_esp_init(&esp, &db, err, sizeof(err)) < 0)
		return -1;
	return 0;
}

struct drive {
	double max_ay, max_dev, min_v, max_v, min_ax, max_ax_in_corner_brake;
};

static void drive(const struct sim_scenario *sc, struct drive *d)
{
	struct sim_vehicle_params vp;
	struct sim_driver_params dp;
	sim_vehicle_default_params(&vp);
	sim_driver_default_params(&dp);
	sim_truth_init(&truth, &vp, &dp, sc);
	memset(d, 0, sizeof(*d));
	d->min_v = INFINITY;
	while (!sim_truth_done(&truth)) {
		sim_truth_step(&truth);
		d->max_ay = fmax(d->max_ay, fabs(truth.out.ay_mps2));
		d->max_dev = fmax(d->max_dev, fabs(truth.drv.lat_err_m));
		d->min_v = fmin(d->min_v, truth.out.vg_mps);
		d->max_v = fmax(d->max_v, truth.out.vg_mps);
		d->min_ax = fmin(d->min_ax, truth.out.ax_mps2);
		if (truth.out.ax_mps2 < -2.5 && fabs(truth.out.ay_mps2) > 1.0)
			d->max_ax_in_corner_brake = fmax(d->max_ax_in_corner_brake, -truth.out.ax_mps2);
	}
}

static void test_ordinary_within_35_percent(void **state)
{
	(void)state;
	const double mus[] = {1.0, 0.6, 0.3};
	const double durations[] = {60.0, 90.0, 120.0};
	for (int i = 0; i < 3; i++) {
		for (int j = 0; j < 3; j++) {
			struct sim_scenario sc;
			assert_int_equal(sim_scenario_ordinary(&sc, mus[i], durations[j], 50.0 / 3.6, 60.0 / 3.6), 0);
			struct drive d;
			drive(&sc, &d);
			double share = d.max_ay / (mus[i] * SIM_G);
			print_message("ordinary mu %.1f %3.0f s: max |ay| %.2f m/s^2 (%.0f %% of the grip), "
				      "%.0f..%.0f km/h, ax down to %.2f, path error %.2f m\n",
				      mus[i], durations[j], d.max_ay, 100.0 * share, 3.6 * d.min_v, 3.6 * d.max_v,
				      d.min_ax, d.max_dev);
			assert_true(share <= 0.35);
			assert_true(share >= 0.15); /* and the tyres are worked: bends, not a straight */
			assert_true(d.max_v * 3.6 <= 101.0);
			assert_true(d.max_dev < 0.5);
			/* it ends at the end speed */
			assert_true(fabs(truth.out.vg_mps - 60.0 / 3.6) < 0.3);
		}
	}
	struct sim_scenario sc;
	assert_int_equal(sim_scenario_find("ordinary", &sc), 0);
	assert_true(sc.duration_s >= 60.0 && sc.duration_s <= 120.0);
	struct drive d;
	drive(&sc, &d);
	assert_true(d.min_v * 3.6 > 28.0 && d.min_v * 3.6 < 35.0); /* 30 to 100 km/h */
	assert_true(d.max_v * 3.6 > 95.0);
	assert_true(d.min_ax < -1.5 && d.min_ax > -3.0); /* gentle braking */
	/* --mu builds the road again: gentler bends on snow */
	sim_scenario_set_mu(&sc, 0.3);
	assert_true(fabs(sc.road.mu0 - 0.3) < 1e-12);
	drive(&sc, &d);
	assert_true(d.max_ay / (0.3 * SIM_G) <= 0.35);
	assert_int_equal(sim_scenario_ordinary(&sc, 1.0, 10.0, 10.0, 10.0), -EINVAL);
}

static void test_brake_corner(void **state)
{
	(void)state;
	struct sim_scenario sc;
	assert_int_equal(sim_scenario_find("brake-corner", &sc), 0);
	struct drive d;
	drive(&sc, &d);
	print_message("brake-corner: max |ay| %.2f m/s^2, braking in the corner up to %.2f m/s^2, path error %.2f m\n",
		      d.max_ay, d.max_ax_in_corner_brake, d.max_dev);
	assert_true(d.max_ax_in_corner_brake >= 3.0 && d.max_ax_in_corner_brake <= 6.0);
	assert_true(d.max_ay > 3.0);
	assert_true(d.max_dev < 0.5);
	/* the road under a --mu override */
	sim_scenario_set_mu(&sc, 0.6);
	assert_true(fabs(sc.road.mu0 - 0.6) < 1e-12);
}

/* The same scenario with and without a warm-up: after the warm-up the run
 * is the scenario again, shifted by the warm-up, up to the small motion the
 * car carries over. */
static void test_warmup_prefix(void **state)
{
	(void)state;
	struct sim_run_config cfg;
	struct sim_scenario sc;
	char err[256];
	sim_run_default_config(&cfg);
	assert_int_equal(sim_scenario_find("chicane60", &sc), 0);
	if (sim_run_init(&run, &cfg, &sc, &esp, err, sizeof(err)) < 0)
		fail_msg("%s", err);
	static double cold_ay[2000];
	int n_cold = 0;
	struct sim_event ev;
	while (sim_run_next(&run, &ev))
		if (ev.kind == SIM_EV_TRUTH && n_cold < 2000)
			cold_ay[n_cold++] = ev.truth.ay_mps2;
	cfg.warmup_s = 75.0;
	if (sim_run_init(&run, &cfg, &sc, &esp, err, sizeof(err)) < 0)
		fail_msg("%s", err);
	int n_warm = 0, n_pre = 0;
	double max_diff = 0.0, max_pre_ay = 0.0, last_dyn_us = -1.0;
	int64_t gap_max = 0, last = -1;
	while (sim_run_next(&run, &ev)) {
		if (ev.kind != SIM_EV_TRUTH) {
			if (ev.frame.msg == SIM_MSG_DYNAMICS) {
				if (last >= 0 && ev.frame.t_us - last > gap_max)
					gap_max = ev.frame.t_us - last;
				last = ev.frame.t_us;
			}
			continue;
		}
		last_dyn_us = (double)ev.truth.t_us;
		if (ev.truth.t_us < 75000000) {
			n_pre++;
			max_pre_ay = fmax(max_pre_ay, fabs(ev.truth.ay_mps2));
		} else if (n_warm < n_cold) {
			max_diff = fmax(max_diff, fabs(ev.truth.ay_mps2 - cold_ay[n_warm++]));
		}
	}
	print_message("warm-up 75 s: %d rows before, max |ay| %.2f; the chicane after it within %.3f m/s^2 of the "
		      "cold run's ay; no gap in the frames (largest %lld us)\n",
		      n_pre, max_pre_ay, max_diff, (long long)gap_max);
	assert_int_equal(n_pre, 7500);
	assert_int_equal(n_warm, n_cold);
	assert_true(max_diff < 0.1);
	assert_true(max_pre_ay <= 0.35 * SIM_G);
	assert_int_equal(gap_max, 10000);
	assert_true(last_dyn_us > 75e6 + 12e6);
	cfg.warmup_s = 5.0;
	assert_int_equal(sim_run_init(&run, &cfg, &sc, &esp, err, sizeof(err)), -EINVAL);
}

static void test_glitch_one_frame(void **state)
{
	(void)state;
	struct sim_run_config cfg;
	struct sim_scenario sc;
	char err[256];
	sim_run_default_config(&cfg);
	const char *specs[] = {"glitch:ESP_STR_SWA:3.0", "glitch:ESP_DYN_YAW_RATE:4:-20"};
	for (int i = 0; i < 2; i++) {
		struct sim_fault f;
		if (sim_fault_parse(specs[i], &f, err, sizeof(err)) < 0)
			fail_msg("%s", err);
		assert_int_equal(sim_faults_add(&cfg.faults, &f), 0);
	}
	struct sim_fault f;
	assert_true(sim_fault_parse("glitch:ESP_STR_SWA", &f, err, sizeof(err)) < 0);
	assert_non_null(strstr(err, "glitch:SIGNAL:T0[:VALUE]"));
	assert_true(sim_fault_parse("glitch:NO_SUCH:1", &f, err, sizeof(err)) < 0);
	assert_int_equal(sim_scenario_find("chicane60", &sc), 0);
	if (sim_run_init(&run, &cfg, &sc, &esp, err, sizeof(err)) < 0)
		fail_msg("%s", err);
	struct sim_event ev;
	int n_swa = 0, n_yaw = 0;
	while (sim_run_next(&run, &ev)) {
		if (ev.kind != SIM_EV_FRAME || !ev.faulted)
			continue;
		assert_true(sim_esp_check(&esp, (enum sim_msg)ev.frame.msg, ev.frame.data)); /* a good CRC */
		if (ev.frame.msg == SIM_MSG_STEERING) {
			n_swa++;
			assert_int_equal(ev.frame.t_us, 3005000);
			double sent = sim_esp_physical(&esp, SIM_SIG_STR_SWA, ev.raw[SIM_SIG_STR_SWA]);
			assert_true(fabs(sent - ev.phys[SIM_SIG_STR_SWA]) > 100.0);
			assert_true(ev.raw[SIM_SIG_STR_SWA] >= esp.sig[SIM_SIG_STR_SWA].raw_min &&
				    ev.raw[SIM_SIG_STR_SWA] <= esp.sig[SIM_SIG_STR_SWA].raw_max);
		} else if (ev.frame.msg == SIM_MSG_DYNAMICS) {
			n_yaw++;
			assert_int_equal(ev.frame.t_us, 4002000);
			double sent = sim_esp_physical(&esp, SIM_SIG_DYN_YAW_RATE, ev.raw[SIM_SIG_DYN_YAW_RATE]);
			assert_true(fabs(sent + 20.0) < 0.05);
		}
	}
	assert_int_equal(n_swa, 1);
	assert_int_equal(n_yaw, 1);
}

static void test_sensor_offsets_from_file(void **state)
{
	(void)state;
	struct sim_vehicle_params vp, vp2;
	struct sim_sensor_params sp, sp2, def;
	struct diag ierr;
	sim_sensor_default_params(&def);
	/* truth.ini holds the compiled sensor defaults */
	if (sim_truthfile_load_all(GRIPSIM_TRUTH_INI, &vp, &sp, &ierr) < 0)
		fail_msg("%s", ierr.msg);
	assert_memory_equal(&sp, &def, sizeof(sp));
	/* written and read back: the same */
	sp.yaw_bias_degps = -0.41;
	sp.swa_offset_deg = 1.7;
	sp.ay_bias_mps2 = -0.18;
	const char *path = "test_sim_family.ini";
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	assert_int_equal(sim_truthfile_write_all(f, &vp, &sp), 0);
	fclose(f);
	if (sim_truthfile_load_all(path, &vp2, &sp2, &ierr) < 0)
		fail_msg("%s", ierr.msg);
	assert_true(fabs(sp2.yaw_bias_degps + 0.41) < 1e-12 && fabs(sp2.swa_offset_deg - 1.7) < 1e-12 &&
		    fabs(sp2.ay_bias_mps2 + 0.18) < 1e-12);
	/* a file without [Sensors] keeps the defaults */
	f = fopen(path, "w");
	assert_non_null(f);
	assert_int_equal(sim_truthfile_write(f, &vp), 0);
	fputs("\n[Sensors]\nSteeringWheelAngleOffset=-2\n", f);
	fclose(f);
	if (sim_truthfile_load_all(path, &vp2, &sp2, &ierr) < 0)
		fail_msg("%s", ierr.msg);
	assert_true(fabs(sp2.swa_offset_deg + 2.0) < 1e-12);
	assert_true(fabs(sp2.yaw_bias_degps - def.yaw_bias_degps) < 1e-12);
	/* an unknown or out-of-range sensor key is refused */
	f = fopen(path, "w");
	assert_non_null(f);
	assert_int_equal(sim_truthfile_write(f, &vp), 0);
	fputs("\n[Sensors]\nYawRateOffset=9\n", f);
	fclose(f);
	assert_true(sim_truthfile_load_all(path, &vp2, &sp2, &ierr) < 0);
	assert_non_null(strstr(ierr.msg, "key 'YawRateOffset' in [Sensors]"));
	remove(path);

	/* and the offset reaches the frames */
	struct sim_run_config cfg;
	struct sim_scenario sc;
	char err[256];
	sim_run_default_config(&cfg);
	cfg.sensors.yaw_bias_degps = 0.5;
	cfg.sensors.yaw_noise_degps = 0.0;
	assert_int_equal(sim_scenario_find("straight-brake", &sc), 0);
	if (sim_run_init(&run, &cfg, &sc, &esp, err, sizeof(err)) < 0)
		fail_msg("%s", err);
	struct sim_event ev;
	double sum = 0.0;
	int n = 0;
	while (sim_run_next(&run, &ev) && n < 200)
		if (ev.kind == SIM_EV_FRAME && ev.frame.msg == SIM_MSG_DYNAMICS) {
			sum += sim_esp_physical(&esp, SIM_SIG_DYN_YAW_RATE, ev.raw[SIM_SIG_DYN_YAW_RATE]);
			n++;
		}
	assert_true(fabs(sum / n - 0.5) < 0.02);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_ordinary_within_35_percent),
		cmocka_unit_test(test_brake_corner),
		cmocka_unit_test(test_warmup_prefix),
		cmocka_unit_test(test_glitch_one_frame),
		cmocka_unit_test(test_sensor_offsets_from_file),
	};
	return cmocka_run_group_tests(tests, setup, NULL);
}
