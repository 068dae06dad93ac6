/* gripd-bench: time of one observer step (predict + update) and the filter's
 * memory footprint, and the same for the filter's plain twin (twin.h), the
 * yardstick gripd's cost is given against (issue 13).  Inputs come from the
 * built-in chicane, the simulator's truth car driven open loop
 * (bench_inputs.h), generated before any timing.
 * Usage: gripd-bench [--twin] [steps]    median and worst of each step's time
 *        gripd-bench [--twin] --count N  N steps, no timing (for callgrind: run
 *                                        it with N and with 0 and subtract)
 *        gripd-bench --versus [steps]    gripd and the twin timed step by step
 *                                        alternately in one run: both medians
 *                                        and their ratio
 * GRIPD_BENCH_AY_GAIN=1 in the environment benchmarks the 9-state filter
 * (ay gain estimated; the twin has none).  The float figures come from a
 * second build tree configured with -DGRIPD_REAL=float (scripts/bench.sh
 * does both); the twin is double in both. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gripd/observer.h"

#include "bench_inputs.h"
#include "twin.h"

#define N_INPUTS BENCH_INPUTS_N /* 10 s: the chicane, then straight */
#define MAX_STEPS 200000
#define STR_(x) #x
#define STR(x) STR_(x)
#define STEPS_RANGE "expected a number of steps, 0 to " STR(MAX_STEPS)

static struct observer_sample inputs[N_INPUTS];
static double times_ns[MAX_STEPS];
static double twin_times_ns[MAX_STEPS];

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

static double now_ns(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static void usage(FILE *out)
{
	fputs("Usage: gripd-bench [--twin] [STEPS]\n"
	      "       gripd-bench [--twin] --count N\n"
	      "       gripd-bench --versus [STEPS]\n"
	      "Times one observer step (predict + update) on a built-in chicane and prints\n"
	      "the median, 99th percentile and worst, and the filter's memory footprint.\n"
	      "\n"
	      "  STEPS          steps to time, 0 to " STR(MAX_STEPS) " (default 100000)\n"
	      "  -n, --count N  run N steps without timing them (for callgrind: run with N\n"
	      "                 and with 0 and subtract)\n"
	      "  -t, --twin     the filter's plain twin (src/tools/twin.c) instead of gripd's\n"
	      "  -x, --versus   time gripd and the twin alternately, step by step, in one\n"
	      "                 run, and print both medians and their ratio\n"
	      "  -h, --help     print this help and exit\n"
	      "  -V, --version  print the version and exit\n"
	      "\n"
	      "GRIPD_BENCH_AY_GAIN=1 benchmarks the filter with the ay gain estimated\n"
	      "(not with the twin).\n"
	      "Exit status: 0 done, 1 a filter refused its defaults or a step, 2 usage.\n",
	      out);
}

/* "PROG: WHAT 'ARG'[: WHY]" and a pointer to --help; the usage status. */
static int usage_error(const char *what, const char *arg, const char *why)
{
	fprintf(stderr, "gripd-bench: %s '%s'%s%s\nTry 'gripd-bench --help'.\n", what, arg, why ? ": " : "",
		why ? why : "");
	return 2;
}

/* A whole argument as a step count in [0, MAX_STEPS], else -EINVAL. */
static int parse_steps(const char *arg, long *ret)
{
	char *end;
	long v;

	errno = 0;
	v = strtol(arg, &end, 10);
	if (errno != 0 || end == arg || *end != '\0' || v < 0 || v > MAX_STEPS)
		return -EINVAL;
	*ret = v;
	return 0;
}

static double median_us(double *ns, long n)
{
	qsort(ns, (size_t)n, sizeof(ns[0]), cmp_double);
	return ns[n / 2] / 1e3;
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "count", required_argument, NULL, 'n' },
		{ "twin", no_argument, NULL, 't' },
		{ "versus", no_argument, NULL, 'x' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 },
	};
	static struct observer o;
	static struct twin tw;
	struct vehicle_params vp;
	struct observer_tuning tun;
	struct observer_output e;
	struct twin_output te;
	long steps = 100000, k;
	int c, count_only = 0, use_twin = 0, versus = 0;
	double sink = 0.0;

	opterr = 0;
	while ((c = getopt_long(argc, argv, "+:n:txhV", longopts, NULL)) != -1) {
		switch (c) {
		case 'n':
			if (parse_steps(optarg, &steps) < 0)
				return usage_error("--count", optarg, STEPS_RANGE);
			count_only = 1;
			break;
		case 't':
			use_twin = 1;
			break;
		case 'x':
			versus = 1;
			break;
		case 'h':
			usage(stdout);
			return 0;
		case 'V':
			printf("gripd-bench %s\n", GRIPD_VERSION);
			return 0;
		case ':':
			return usage_error("option", argv[optind - 1], "needs an argument");
		default:
			return usage_error("unknown option", argv[optind - 1], NULL);
		}
	}
	if (argc - optind > (count_only ? 0 : 1))
		return usage_error("unexpected argument", argv[argc - 1], NULL);
	if (optind < argc && parse_steps(argv[optind], &steps) < 0)
		return usage_error("steps", argv[optind], STEPS_RANGE);
	if (versus && (use_twin || count_only))
		return usage_error("option", "--versus", "not with --twin or --count");
	bench_inputs_make(inputs);
	vehicle_params_defaults(&vp);
	observer_tuning_defaults(&tun);
	if (getenv("GRIPD_BENCH_AY_GAIN") && atoi(getenv("GRIPD_BENCH_AY_GAIN")) == 1)
		tun.estimate_ay_gain = 1;
	if ((!use_twin || versus) && observer_init(&o, &vp, &tun, NULL) < 0) {
		fprintf(stderr, "gripd-bench: observer_init failed\n");
		return 1;
	}
	if ((use_twin || versus) && twin_init(&tw, &vp, &tun) < 0) {
		fprintf(stderr, "gripd-bench: twin_init failed (the twin has no ay gain state)\n");
		return 1;
	}
	/* one pass to start the filters (outside both the timing and the count) */
	for (k = 0; k < N_INPUTS; k++) {
		if (!use_twin || versus)
			observer_step(&o, &inputs[k], &e);
		if ((use_twin || versus) && twin_step(&tw, &inputs[k], &te) < 0) {
			fprintf(stderr, "gripd-bench: the twin refused step %ld\n", k);
			return 1;
		}
	}

	if (count_only) {
		for (k = 0; k < steps; k++) {
			if (use_twin) {
				(void)twin_step(&tw, &inputs[k % N_INPUTS], &te);
				sink += te.beta_rad;
			} else {
				observer_step(&o, &inputs[k % N_INPUTS], &e);
				sink += (double)e.beta_rad;
			}
		}
		printf("gripd-bench: %ld steps (%s), checksum %.6g\n", steps,
		       use_twin ? "twin, double" : GD_REAL_NAME, sink);
		return 0;
	}
	if (versus) {
		/* each step of the inputs through both, the order alternating, so
		 * that neither always runs with the caches the other left */
		double g_us, t_us;

		for (k = 0; k < steps; k++) {
			const struct observer_sample *in = &inputs[k % N_INPUTS];
			double t0, t1, t2;

			if (k & 1) {
				t0 = now_ns();
				(void)twin_step(&tw, in, &te);
				t1 = now_ns();
				observer_step(&o, in, &e);
				t2 = now_ns();
				twin_times_ns[k] = t1 - t0;
				times_ns[k] = t2 - t1;
			} else {
				t0 = now_ns();
				observer_step(&o, in, &e);
				t1 = now_ns();
				(void)twin_step(&tw, in, &te);
				t2 = now_ns();
				times_ns[k] = t1 - t0;
				twin_times_ns[k] = t2 - t1;
			}
			sink += (double)e.beta_rad - te.beta_rad;
		}
		if (steps == 0)
			return 0;
		g_us = median_us(times_ns, steps);
		t_us = median_us(twin_times_ns, steps);
		printf("gripd-bench: gripd (%s) and its plain twin (double), timed alternately, %ld steps each\n",
		       GD_REAL_NAME, steps);
		printf("  median gripd %.3f us, twin %.3f us, ratio gripd / twin %.3f\n", g_us, t_us, g_us / t_us);
		printf("  (checksum %.6g)\n", sink);
		return 0;
	}
	for (k = 0; k < steps; k++) {
		double t0 = now_ns();

		if (use_twin) {
			(void)twin_step(&tw, &inputs[k % N_INPUTS], &te);
			times_ns[k] = now_ns() - t0;
			sink += te.beta_rad;
		} else {
			observer_step(&o, &inputs[k % N_INPUTS], &e);
			times_ns[k] = now_ns() - t0;
			sink += (double)e.beta_rad;
		}
	}
	if (steps == 0)
		return 0;
	qsort(times_ns, (size_t)steps, sizeof(times_ns[0]), cmp_double);
	if (use_twin)
		printf("gripd-bench: the plain twin's step (predict + update), double, %d states, %ld steps\n",
		       TWIN_NX, steps);
	else
		printf("gripd-bench: observer step (predict + update), %s, %d states, %ld steps\n",
		       GD_REAL_NAME, o.nx, steps);
	printf("  median %.3f us, 99th percentile %.3f us, worst %.3f us\n",
	       times_ns[steps / 2] / 1e3, times_ns[(long)(0.99 * (double)(steps - 1))] / 1e3,
	       times_ns[steps - 1] / 1e3);
	if (use_twin)
		printf("  footprint: sizeof(struct twin) = %zu bytes\n", sizeof(struct twin));
	else
		printf("  footprint: sizeof(struct observer) = %zu bytes (struct ukf %zu)\n",
		       sizeof(struct observer), sizeof(struct ukf));
	printf("  (checksum %.6g)\n", sink);
	return 0;
}
