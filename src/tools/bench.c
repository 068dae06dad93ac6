/* gripd-bench: time of one observer step (predict + update) and the filter's
 * memory footprint.  Inputs come from the built-in chicane, the simulator's
 * truth car driven open loop (sim_openloop.h), generated before any timing.
 * Usage: gripd-bench [steps]      median and worst of each step's time
 *        gripd-bench --count N    N steps, no timing (for callgrind: run it
 *                                 with N and with 0 and subtract)
 * GRIPD_BENCH_AY_GAIN=1 in the environment benchmarks the 9-state filter
 * (ay gain estimated).  The float figures come from a second build tree
 * configured with -DGRIPD_REAL=float (scripts/bench.sh does both). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gripd/observer.h"

#include "sim_openloop.h"

#define DT 0.01
#define N_INPUTS 1000 /* 10 s: the chicane, then straight */
#define MAX_STEPS 200000
#define STR_(x) #x
#define STR(x) STR_(x)
#define STEPS_RANGE "expected a number of steps, 0 to " STR(MAX_STEPS)

static struct observer_sample inputs[N_INPUTS];
static double times_ns[MAX_STEPS];

static void make_inputs(void)
{
	static struct sim_openloop car;
	struct sim_vehicle_params vp;
	struct sim_sensor_params sp;
	int k;

	sim_openloop_default_params(&vp, &sp);
	sim_openloop_init(&car, &vp, &sp, 60.0 / 3.6, 20110605u);
	for (k = 0; k < N_INPUTS; k++) {
		sim_openloop_step(&car, sim_openloop_chicane_delta(&vp, k * DT, 2.0), 1.0, DT);
		sim_openloop_sense(&car, DT, &inputs[k]);
	}
}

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
	fputs("Usage: gripd-bench [STEPS]\n"
	      "       gripd-bench --count N\n"
	      "Times one observer step (predict + update) on a built-in chicane and prints\n"
	      "the median, 99th percentile and worst, and the filter's memory footprint.\n"
	      "\n"
	      "  STEPS          steps to time, 0 to " STR(MAX_STEPS) " (default 100000)\n"
	      "  -n, --count N  run N steps without timing them (for callgrind: run with N\n"
	      "                 and with 0 and subtract)\n"
	      "  -h, --help     print this help and exit\n"
	      "  -V, --version  print the version and exit\n"
	      "\n"
	      "GRIPD_BENCH_AY_GAIN=1 benchmarks the filter with the ay gain estimated.\n"
	      "Exit status: 0 done, 1 the observer refused its defaults, 2 usage.\n",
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

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "count", required_argument, NULL, 'n' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 },
	};
	static struct observer o;
	struct vehicle_params vp;
	struct observer_tuning tun;
	struct observer_output e;
	long steps = 100000, k;
	int c, count_only = 0;
	double sink = 0.0;

	opterr = 0;
	while ((c = getopt_long(argc, argv, "+:n:hV", longopts, NULL)) != -1) {
		switch (c) {
		case 'n':
			if (parse_steps(optarg, &steps) < 0)
				return usage_error("--count", optarg, STEPS_RANGE);
			count_only = 1;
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
	make_inputs();
	vehicle_params_defaults(&vp);
	observer_tuning_defaults(&tun);
	if (getenv("GRIPD_BENCH_AY_GAIN") && atoi(getenv("GRIPD_BENCH_AY_GAIN")) == 1)
		tun.estimate_ay_gain = 1;
	if (observer_init(&o, &vp, &tun, NULL) < 0) {
		fprintf(stderr, "gripd-bench: observer_init failed\n");
		return 1;
	}
	/* one pass to start the filter (outside both the timing and the count) */
	for (k = 0; k < N_INPUTS; k++)
		observer_step(&o, &inputs[k], &e);

	if (count_only) {
		for (k = 0; k < steps; k++) {
			observer_step(&o, &inputs[k % N_INPUTS], &e);
			sink += (double)e.beta_rad;
		}
		printf("gripd-bench: %ld steps (%s), checksum %.6g\n", steps, GD_REAL_NAME, sink);
		return 0;
	}
	for (k = 0; k < steps; k++) {
		double t0 = now_ns();

		observer_step(&o, &inputs[k % N_INPUTS], &e);
		times_ns[k] = now_ns() - t0;
		sink += (double)e.beta_rad;
	}
	if (steps == 0)
		return 0;
	qsort(times_ns, (size_t)steps, sizeof(times_ns[0]), cmp_double);
	printf("gripd-bench: observer step (predict + update), %s, %d states, %ld steps\n",
	       GD_REAL_NAME, o.nx, steps);
	printf("  median %.3f us, 99th percentile %.3f us, worst %.3f us\n",
	       times_ns[steps / 2] / 1e3, times_ns[(long)(0.99 * (double)(steps - 1))] / 1e3,
	       times_ns[steps - 1] / 1e3);
	printf("  footprint: sizeof(struct observer) = %zu bytes (struct ukf %zu)\n",
	       sizeof(struct observer), sizeof(struct ukf));
	printf("  (checksum %.6g)\n", sink);
	return 0;
}
