/* test_twin: gripd-bench's plain twin (src/tools/twin.c) is the same filter
 * as observer_step.  Both run on the benchmark's inputs (the chicane, then
 * straight; the 1000 inputs three times over, as gripd-bench cycles them,
 * so that the wrap's jump is in), and the test fails when the twin's
 * sideslip, lateral forces or mu depart from gripd's beyond the tolerances
 * below, or when either filter stops running.  Exit 0 pass, 1 fail.
 * --perturb gives the twin rear tyres 1 % stiffer than gripd's: the test
 * must then fail (test_twin_fail expects its FAIL), which shows that it can.
 * Usage: test_twin [--perturb] [passes]   (default 3) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_inputs.h"
#include "twin.h"

/* Tolerances over the whole run.  Measured: at most 7e-6 deg of beta,
 * 0.09 N of force and 1.7e-5 of mu apart in the double build, 2.1e-4 deg,
 * 0.13 N and 1.8e-5 in the float build (the twin is double in both), the NIS
 * gate refusing the same 14 updates in each; the tolerances are 5 to 100
 * times that.  The twin differs from gripd by libm's sin,
 * cos and tan against gripd's polynomials, atan2 against the slip angles'
 * identity, the cube root's series, a factor of P instead of gamma^2 P, the
 * ellipse always taken, the grid's own exp and log and its lazy fading. */
#define TOL_BETA_DEG 0.001
#define TOL_FY_N 1.0
#define TOL_MU 0.001

static struct observer_sample inputs[BENCH_INPUTS_N];

int main(int argc, char **argv)
{
	static struct observer o;
	static struct twin tw;
	struct vehicle_params vp;
	struct observer_tuning tun;
	struct observer_output e;
	struct twin_output te;
	double d_beta = 0.0, d_fy = 0.0, d_mu = 0.0, d_musd = 0.0, d_c = 0.0;
	long k_beta = 0, k_fy = 0, k_mu = 0, k, steps;
	int perturb = argc > 1 && strcmp(argv[1], "--perturb") == 0;
	int passes = argc > 1 + perturb ? atoi(argv[1 + perturb]) : 3, updates = 0, gated_o = 0, gated_t = 0, fail = 0;
	int learn_o = 0, learn_t = 0;

	if (passes < 1 || passes > 100) {
		fprintf(stderr, "test_twin: passes 1 to 100\n");
		return 2;
	}
	bench_inputs_make(inputs);
	vehicle_params_defaults(&vp);
	observer_tuning_defaults(&tun);
	if (observer_init(&o, &vp, &tun, NULL) < 0) {
		fprintf(stderr, "test_twin: observer_init failed\n");
		return 1;
	}
	if (perturb)
		vp.c_rear_npr *= GD_R(1.01);
	if (twin_init(&tw, &vp, &tun) < 0) {
		fprintf(stderr, "test_twin: init failed\n");
		return 1;
	}
	steps = (long)passes * BENCH_INPUTS_N;
	for (k = 0; k < steps; k++) {
		const struct observer_sample *in = &inputs[k % BENCH_INPUTS_N];
		double d;
		int w;

		if (observer_step(&o, in, &e) < 0 || twin_step(&tw, in, &te) < 0) {
			fprintf(stderr, "test_twin: step %ld refused\n", k);
			return 1;
		}
		updates += te.updated;
		gated_t += te.gated;
		gated_o += (e.status & OBS_STATUS_MU_GATED) != 0;
		learn_t += te.learning;
		learn_o += (e.status & OBS_STATUS_LEARNING) != 0;
		d = fabs(te.beta_rad - (double)e.beta_rad) * 180.0 / 3.14159265358979323846;
		if (!(d <= d_beta)) {
			d_beta = d;
			k_beta = k;
		}
		for (w = 0; w < VEHICLE_WHEEL_N; w++) {
			d = fabs(te.fy_n[w] - (double)e.fy_n[w]);
			if (!(d <= d_fy)) {
				d_fy = d;
				k_fy = k;
			}
		}
		d = fabs(te.mu - (double)e.mu);
		if (!(d <= d_mu)) {
			d_mu = d;
			k_mu = k;
		}
		d_musd = fmax(d_musd, fabs(te.mu_sd - (double)e.mu_sd));
		d_c = fmax(d_c, fmax(fabs(te.c_front - (double)e.c_front), fabs(te.c_rear - (double)e.c_rear)));
	}
	printf("test_twin: %ld steps (%s gripd, double twin), %d updates, gated gripd %d twin %d,"
	       " learning gripd %d twin %d\n",
	       steps, GD_REAL_NAME, updates, gated_o, gated_t, learn_o, learn_t);
	printf("  largest difference: beta %.3g deg (step %ld), Fy %.3g N (step %ld), mu %.3g (step %ld),"
	       " mu sd %.3g, stiffness scales %.3g\n",
	       d_beta, k_beta, d_fy, k_fy, d_mu, k_mu, d_musd, d_c);
	printf("  tolerances: beta %.3g deg, Fy %.3g N, mu %.3g\n", TOL_BETA_DEG, TOL_FY_N, TOL_MU);
	if (!(d_beta <= TOL_BETA_DEG) || !(d_fy <= TOL_FY_N) || !(d_mu <= TOL_MU) || updates < steps - 1)
		fail = 1;
	puts(fail ? "test_twin: FAIL" : "test_twin: PASS");
	return fail;
}
