/* Benchmark of the generic UKF alone: one predict + update of a toy 8-state,
 * 3-measurement model whose f and h are deliberately cheap, so that the cost
 * shown is the filter's own.  Prints the median and worst time per step and
 * the filter's footprint.  For the instruction count:
 *   valgrind --tool=callgrind --toggle-collect=bench_steps ./bench_ukf --count 1000
 * runs exactly 1000 steps inside bench_steps (no warm-up, no timing): divide
 * the reported Ir by 1000. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gripd/ukf.h"

/* Toy state, loosely shaped like the observer's: speed, yaw rate, sideslip,
 * four forces relaxing to a bilinear steady state, and a slow parameter. */
enum { T_V, T_R, T_B, T_F1, T_F2, T_F3, T_F4, T_MU, T_N };
enum { TI_DELTA, TI_AX, TI_N };
enum { TM_V, TM_R, TM_AY, TM_N };

static void toy_f(gd_real *ret, const gd_real *x, const gd_real *u, gd_real dt, void *ctx)
{
	(void)ctx;
	const gd_real fsum = x[T_F1] + x[T_F2] + x[T_F3] + x[T_F4];
	const gd_real mom = GD_R(1.1) * (x[T_F1] + x[T_F2]) - GD_R(1.5) * (x[T_F3] + x[T_F4]);
	ret[T_V] = x[T_V] + dt * u[TI_AX];
	ret[T_R] = x[T_R] + dt * GD_R(0.4) * mom;
	ret[T_B] = x[T_B] + dt * (GD_R(0.6) * fsum / x[T_V] - x[T_R]);
	const gd_real k = GD_R(0.8);
	const gd_real a1 = u[TI_DELTA] - x[T_B] - GD_R(1.1) * x[T_R];
	const gd_real a2 = -x[T_B] + GD_R(1.5) * x[T_R];
	ret[T_F1] = x[T_F1] + k * (x[T_MU] * a1 * (GD_R(1) - GD_R(0.1) * a1 * a1) - x[T_F1]);
	ret[T_F2] = x[T_F2] + k * (x[T_MU] * a1 * (GD_R(1) - GD_R(0.1) * a1 * a1) - x[T_F2]);
	ret[T_F3] = x[T_F3] + k * (x[T_MU] * a2 * (GD_R(1) - GD_R(0.1) * a2 * a2) - x[T_F3]);
	ret[T_F4] = x[T_F4] + k * (x[T_MU] * a2 * (GD_R(1) - GD_R(0.1) * a2 * a2) - x[T_F4]);
	ret[T_MU] = x[T_MU];
}

static void toy_h(gd_real *ret, const gd_real *x, const gd_real *u, void *ctx)
{
	(void)ctx;
	(void)u;
	ret[TM_V] = x[T_V];
	ret[TM_R] = x[T_R];
	ret[TM_AY] = GD_R(0.6) * (x[T_F1] + x[T_F2] + x[T_F3] + x[T_F4]);
}

static gd_real zbuf[TM_N];
static gd_real ubuf[TI_N];

/* The measured loop: steps predict + update pairs. */
__attribute__((noinline)) void bench_steps(struct ukf *u, int steps);
__attribute__((noinline)) void bench_steps(struct ukf *u, int steps)
{
	for (int s = 0; s < steps; s++) {
		ubuf[TI_DELTA] = GD_R(0.02) * (gd_real)(s % 50) * GD_R(0.02);
		ubuf[TI_AX] = GD_R(0.1);
		(void)ukf_predict(u, ubuf, GD_R(0.01));
		zbuf[TM_V] = u->x[T_V] + GD_R(0.01);
		zbuf[TM_R] = u->x[T_R] - GD_R(0.002);
		zbuf[TM_AY] = GD_R(0.6) * (u->x[T_F1] + u->x[T_F2] + u->x[T_F3] + u->x[T_F4]) + GD_R(0.05);
		(void)ukf_update(u, zbuf, 0x7, ubuf, NULL);
	}
}

static int cmp_ll(const void *a, const void *b)
{
	long long x = *(const long long *)a, y = *(const long long *)b;
	return (x > y) - (x < y);
}

static long long now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (long long)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

int main(int argc, char **argv)
{
	const int count_only = argc > 2 && strcmp(argv[1], "--count") == 0;
	const int steps = count_only ? atoi(argv[2]) : argc > 1 ? atoi(argv[1]) : 20000;
	if (steps < 1) {
		fprintf(stderr, "usage: bench_ukf [steps] | bench_ukf --count steps\n");
		return 2;
	}
	static const gd_real x0[T_N] = {20, 0, 0, 0, 0, 0, 0, 1};
	gd_real p0[T_N * T_N] = {0}, q[T_N * T_N] = {0}, r[TM_N * TM_N] = {0};
	for (int i = 0; i < T_N; i++) {
		p0[i * T_N + i] = GD_R(0.1);
		q[i * T_N + i] = GD_R(1e-4);
	}
	r[0] = GD_R(0.01);
	r[4] = GD_R(1e-4);
	r[8] = GD_R(0.04);
	struct ukf_config cfg;
	ukf_config_defaults(&cfg);
	cfg.nx = T_N;
	cfg.nz = TM_N;
	cfg.nu = TI_N;
	cfg.x0 = x0;
	cfg.p0 = p0;
	cfg.q = q;
	cfg.r = r;
	cfg.f = toy_f;
	cfg.h = toy_h;
	static struct ukf u;
	if (ukf_init(&u, &cfg) < 0) {
		fprintf(stderr, "bench_ukf: ukf_init failed\n");
		return 1;
	}
	if (count_only) {
		bench_steps(&u, steps);
		printf("bench_ukf: %d steps, %s; predicts %u updates %u\n", steps, GD_REAL_NAME,
		       u.n.predicts, u.n.updates);
		return 0;
	}
	bench_steps(&u, 100); /* warm up */

	enum { SAMPLES = 2001 };
	static long long t[SAMPLES];
	const int n = steps < SAMPLES ? steps : SAMPLES;
	const int per = steps / n;
	for (int i = 0; i < n; i++) {
		long long t0 = now_ns();
		bench_steps(&u, per);
		t[i] = (now_ns() - t0) / per;
	}
	qsort(t, (size_t)n, sizeof(t[0]), cmp_ll);
	printf("bench_ukf (%s, nx %d, nz %d, %d sigma points): %d steps of predict+update\n",
	       GD_REAL_NAME, T_N, TM_N, u.nsig, n * per + 100);
	printf("  median %lld ns, worst %lld ns per step%s\n", t[n / 2], t[n - 1],
	       per > 1 ? " (worst: of a batch average)" : "");
	printf("  footprint: sizeof(struct ukf) = %zu bytes\n", sizeof(struct ukf));
	printf("  counters: predicts %u updates %u jitter %u reset %u innov_fail %u nonfinite %u\n",
	       u.n.predicts, u.n.updates, u.n.chol_jitter, u.n.chol_reset, u.n.innov_fail,
	       u.n.nonfinite_model);
	return 0;
}
