/* gripd-bench-dump: gripd-bench's inputs (the built-in chicane, the
 * simulator's truth car driven open loop: bench_inputs.h) run once
 * through a fresh observer, one CSV line per step: the observer_sample and
 * what observer_step made of it.  scripts/bench_filterpy.py reads it, runs
 * its filterpy twin of the filter on the same inputs and compares.
 * Usage: gripd-bench-dump [FILE]     (default: standard output) */
#include <stdio.h>
#include <string.h>

#include "gripd/observer.h"

#include "bench_inputs.h"

static void header(FILE *out)
{
	fputs("k,dt_s,steer_wheel_rad,wheel_fl_mps,wheel_fr_mps,wheel_rl_mps,wheel_rr_mps,"
	      "yaw_rate_rps,ax_mps2,ay_mps2,valid_mask,"
	      "vg_mps,yaw_rate_est_rps,beta_rad,fy_fl_n,fy_fr_n,fy_rl_n,fy_rr_n,mu,mu_sd,"
	      "vg_sd_mps,beta_sd_rad,fy_fl_sd_n,fy_fr_sd_n,fy_rl_sd_n,fy_rr_sd_n,"
	      "c_front,c_rear,c_front_sd,c_rear_sd,mu_used,nis,nis_dof,status,rc\n",
	      out);
}

/* The sample's valid flags as bits: steer, wheels 1-4, yaw rate, ax, ay. */
static unsigned valid_mask(const struct observer_sample *s)
{
	unsigned m = s->steer_valid ? 1u : 0u;
	int w;

	for (w = 0; w < VEHICLE_WHEEL_N; w++)
		m |= s->wheel_valid[w] ? 1u << (1 + w) : 0u;
	m |= s->yaw_rate_valid ? 1u << 5 : 0u;
	m |= s->ax_valid ? 1u << 6 : 0u;
	m |= s->ay_valid ? 1u << 7 : 0u;
	return m;
}

/* %.17g: the inputs and outputs read back to the same double. */
static void row(FILE *out, int k, const struct observer_sample *s, const struct observer_output *e,
                int rc)
{
	int w;

	fprintf(out, "%d,%.17g,%.17g", k, (double)s->dt_s, (double)s->steer_wheel_rad);
	for (w = 0; w < VEHICLE_WHEEL_N; w++)
		fprintf(out, ",%.17g", (double)s->wheel_mps[w]);
	fprintf(out, ",%.17g,%.17g,%.17g,%u", (double)s->yaw_rate_rps, (double)s->ax_mps2,
	        (double)s->ay_mps2, valid_mask(s));
	fprintf(out, ",%.17g,%.17g,%.17g", (double)e->vg_mps, (double)e->yaw_rate_rps, (double)e->beta_rad);
	for (w = 0; w < VEHICLE_WHEEL_N; w++)
		fprintf(out, ",%.17g", (double)e->fy_n[w]);
	fprintf(out, ",%.17g,%.17g,%.17g,%.17g", (double)e->mu, (double)e->mu_sd, (double)e->vg_sd_mps,
	        (double)e->beta_sd_rad);
	for (w = 0; w < VEHICLE_WHEEL_N; w++)
		fprintf(out, ",%.17g", (double)e->fy_sd_n[w]);
	fprintf(out, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%u,%d\n", (double)e->c_front,
	        (double)e->c_rear, (double)e->c_front_sd, (double)e->c_rear_sd, (double)e->mu_used,
	        (double)e->nis, e->nis_dof, (unsigned)e->status, rc);
}

int main(int argc, char **argv)
{
	static struct observer o;
	static struct observer_sample inputs[BENCH_INPUTS_N];
	struct vehicle_params vp;
	struct observer_tuning tun;
	FILE *out = stdout;
	int k;

	if (argc > 2 || (argc == 2 && (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")))) {
		fputs("Usage: gripd-bench-dump [FILE]\n"
		      "Runs gripd-bench's chicane once through a fresh observer and writes one CSV\n"
		      "line per step (inputs, then estimates) to FILE or standard output.\n",
		      argc > 2 ? stderr : stdout);
		return argc > 2 ? 2 : 0;
	}
	if (argc == 2 && !(out = fopen(argv[1], "w"))) {
		perror(argv[1]);
		return 1;
	}
	vehicle_params_defaults(&vp);
	observer_tuning_defaults(&tun);
	if (observer_init(&o, &vp, &tun, NULL) < 0) {
		fputs("gripd-bench-dump: observer_init failed\n", stderr);
		return 1;
	}
	bench_inputs_make(inputs);
	header(out);
	for (k = 0; k < BENCH_INPUTS_N; k++) {
		struct observer_output e;
		int rc = observer_step(&o, &inputs[k], &e);

		row(out, k, &inputs[k], &e, rc);
	}
	if (out != stdout ? fclose(out) != 0 : fflush(out) != 0) {
		perror("gripd-bench-dump");
		return 1;
	}
	return 0;
}
