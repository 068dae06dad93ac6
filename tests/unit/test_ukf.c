/* Unit tests of the generic UKF (ukf_): exactness on a linear Gaussian system
 * against a Kalman filter written here, refusal of non-finite inputs and
 * model outputs, the recovery ladder, weights, NIS consistency, the mask,
 * the NIS gate, and the structured update against the sigma-point one. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/la.h"
#include "gripd/ukf.h"
#include "test_rng.h"

/* The linear test system: constant velocity in the plane, acceleration as
 * the input, position and the x velocity measured.
 * State [px m, vx m/s, py m, vy m/s], input [ax, ay] m/s^2. */
enum { S_PX, S_VX, S_PY, S_VY, S_N };
enum { I_AX, I_AY, I_N };
enum { M_PX, M_PY, M_VX, M_N };

#define DT 0.1
#define SIGMA_A 0.5      /* process noise: white acceleration, m/s^2 */
#define Q_FLOOR 1e-6     /* added to Q's diagonal so that Q is SPD */

#ifdef GRIPD_REAL_FLOAT
#define KF_TOL 1e-3      /* relative, float UKF against the double KF */
#else
#define KF_TOL 1e-9
#endif

static const double r_lin[M_N * M_N] = {
	0.25, 0.05, 0.0,
	0.05, 0.25, 0.0,
	0.0, 0.0, 0.04,
};

/* Test hooks in the model context: a sigma point to poison, counted over
 * calls, and which rows h returns (for the mask test). */
struct model_ctx {
	int calls;
	int poison_call;       /* f or h returns poison on this call (0: never) */
	gd_real poison;
	int rows[M_N], nrows;  /* h returns these rows of the full measurement */
	int nonlinear;         /* h measures range and bearing instead of px, py */
};

static void lin_f(gd_real *ret_x, const gd_real *x, const gd_real *u, gd_real dt, void *vctx)
{
	struct model_ctx *c = vctx;
	const gd_real h2 = GD_R(0.5) * dt * dt;
	ret_x[S_PX] = x[S_PX] + dt * x[S_VX] + h2 * u[I_AX];
	ret_x[S_VX] = x[S_VX] + dt * u[I_AX];
	ret_x[S_PY] = x[S_PY] + dt * x[S_VY] + h2 * u[I_AY];
	ret_x[S_VY] = x[S_VY] + dt * u[I_AY];
	if (++c->calls == c->poison_call)
		ret_x[S_PY] = c->poison;
}

static void lin_h(gd_real *ret_z, const gd_real *x, const gd_real *u, void *vctx)
{
	struct model_ctx *c = vctx;
	(void)u;
	gd_real full[M_N];
	if (c->nonlinear) {
		full[M_PX] = GD_SQRT(x[S_PX] * x[S_PX] + x[S_PY] * x[S_PY]);
		full[M_PY] = GD_ATAN2(x[S_PY], x[S_PX]);
	} else {
		full[M_PX] = x[S_PX];
		full[M_PY] = x[S_PY];
	}
	full[M_VX] = x[S_VX];
	for (int k = 0; k < c->nrows; k++)
		ret_z[k] = full[c->rows[k]];
	if (++c->calls == c->poison_call)
		ret_z[0] = c->poison;
}

static void lin_q(double *q)
{
	/* Q = sigma_a^2 G G^T per axis (G = [dt^2/2, dt]) plus the floor. */
	memset(q, 0, sizeof(double) * S_N * S_N);
	const double g0 = 0.5 * DT * DT, g1 = DT, s2 = SIGMA_A * SIGMA_A;
	for (int a = 0; a < 2; a++) {
		const int p = 2 * a, v = 2 * a + 1;
		q[p * S_N + p] = s2 * g0 * g0 + Q_FLOOR;
		q[p * S_N + v] = q[v * S_N + p] = s2 * g0 * g1;
		q[v * S_N + v] = s2 * g1 * g1 + Q_FLOOR;
	}
}

static const double x0_lin[S_N] = {10.0, 2.0, -5.0, 0.5};
static const double p0_diag[S_N] = {4.0, 1.0, 4.0, 1.0};

/* A filter on the linear system, with the rows of the measurement given. */
static void lin_filter(struct ukf *u, struct model_ctx *ctx, const int *rows, int nrows,
                       const struct ukf_config *over)
{
	static gd_real x0[S_N], p0[S_N * S_N], q[S_N * S_N], r[M_N * M_N];
	double qd[S_N * S_N];
	lin_q(qd);
	memset(p0, 0, sizeof(p0));
	for (int i = 0; i < S_N; i++) {
		x0[i] = (gd_real)x0_lin[i];
		p0[i * S_N + i] = (gd_real)p0_diag[i];
	}
	p0[S_PX * S_N + S_VX] = p0[S_VX * S_N + S_PX] = GD_R(0.5); /* some correlation */
	for (int i = 0; i < S_N * S_N; i++)
		q[i] = (gd_real)qd[i];
	for (int a = 0; a < nrows; a++)
		for (int b = 0; b < nrows; b++)
			r[a * nrows + b] = (gd_real)r_lin[rows[a] * M_N + rows[b]];
	memset(ctx, 0, sizeof(*ctx));
	memcpy(ctx->rows, rows, sizeof(int) * (size_t)nrows);
	ctx->nrows = nrows;

	struct ukf_config cfg;
	if (over)
		cfg = *over;
	else
		ukf_config_defaults(&cfg);
	cfg.nx = S_N;
	cfg.nz = nrows;
	cfg.nu = I_N;
	cfg.x0 = x0;
	cfg.p0 = p0;
	cfg.q = q;
	cfg.r = r;
	cfg.f = lin_f;
	cfg.h = lin_h;
	cfg.ctx = ctx;
	assert_int_equal(ukf_init(u, &cfg), 0);
}

static const int all_rows[M_N] = {M_PX, M_PY, M_VX};

/* ---- The exact Kalman filter, in double, written out plainly. ---- */

struct kf {
	double x[S_N], p[S_N * S_N];
};

static void mat_mul(double *c, const double *a, const double *b, int n, int m, int p)
{
	for (int i = 0; i < n; i++)
		for (int j = 0; j < p; j++) {
			double s = 0;
			for (int k = 0; k < m; k++)
				s += a[i * m + k] * b[k * p + j];
			c[i * p + j] = s;
		}
}

static void mat_t(double *t, const double *a, int n, int m)
{
	for (int i = 0; i < n; i++)
		for (int j = 0; j < m; j++)
			t[j * n + i] = a[i * m + j];
}

static void kf_predict(struct kf *k, const double *u)
{
	const double f[S_N * S_N] = {1, DT, 0, 0, 0, 1, 0, 0, 0, 0, 1, DT, 0, 0, 0, 1};
	const double g[S_N * I_N] = {0.5 * DT * DT, 0, DT, 0, 0, 0.5 * DT * DT, 0, DT};
	double x[S_N], gu[S_N], fp[S_N * S_N], ft[S_N * S_N], q[S_N * S_N];
	mat_mul(x, f, k->x, S_N, S_N, 1);
	mat_mul(gu, g, u, S_N, I_N, 1);
	for (int i = 0; i < S_N; i++)
		k->x[i] = x[i] + gu[i];
	mat_mul(fp, f, k->p, S_N, S_N, S_N);
	mat_t(ft, f, S_N, S_N);
	mat_mul(k->p, fp, ft, S_N, S_N, S_N);
	lin_q(q);
	for (int i = 0; i < S_N * S_N; i++)
		k->p[i] += q[i];
}

/* Inverse of a 3 x 3 by cofactors: fine for a test oracle. */
static void inv3(double *ri, const double *a)
{
	const double c00 = a[4] * a[8] - a[5] * a[7], c01 = a[5] * a[6] - a[3] * a[8],
	             c02 = a[3] * a[7] - a[4] * a[6];
	const double det = a[0] * c00 + a[1] * c01 + a[2] * c02;
	ri[0] = c00 / det;
	ri[1] = (a[2] * a[7] - a[1] * a[8]) / det;
	ri[2] = (a[1] * a[5] - a[2] * a[4]) / det;
	ri[3] = c01 / det;
	ri[4] = (a[0] * a[8] - a[2] * a[6]) / det;
	ri[5] = (a[2] * a[3] - a[0] * a[5]) / det;
	ri[6] = c02 / det;
	ri[7] = (a[1] * a[6] - a[0] * a[7]) / det;
	ri[8] = (a[0] * a[4] - a[1] * a[3]) / det;
}

/* Update with all three rows, Joseph form; returns the NIS, and the
 * innovation and sqrt(S_ii) of each row. */
static double kf_update(struct kf *k, const double *z, double *ret_nu, double *ret_sd)
{
	const double h[M_N * S_N] = {1, 0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0};
	double ht[S_N * M_N], ph[S_N * M_N], s[M_N * M_N], si[M_N * M_N], kg[S_N * M_N];
	double hx[M_N], nu[M_N], t[M_N];
	mat_t(ht, h, M_N, S_N);
	mat_mul(ph, k->p, ht, S_N, S_N, M_N);
	mat_mul(s, h, ph, M_N, S_N, M_N);
	for (int i = 0; i < M_N * M_N; i++)
		s[i] += r_lin[i];
	inv3(si, s);
	mat_mul(kg, ph, si, S_N, M_N, M_N);
	mat_mul(hx, h, k->x, M_N, S_N, 1);
	for (int i = 0; i < M_N; i++) {
		nu[i] = z[i] - hx[i];
		ret_nu[i] = nu[i];
		ret_sd[i] = sqrt(s[i * M_N + i]);
	}
	mat_mul(t, si, nu, M_N, M_N, 1);
	double nis = 0;
	for (int i = 0; i < M_N; i++)
		nis += nu[i] * t[i];
	double dx[S_N];
	mat_mul(dx, kg, nu, S_N, M_N, 1);
	for (int i = 0; i < S_N; i++)
		k->x[i] += dx[i];
	/* P = (I - K H) P (I - K H)^T + K R K^T */
	double a[S_N * S_N], kh[S_N * S_N], ap[S_N * S_N], at[S_N * S_N], kr[S_N * M_N],
		kt[M_N * S_N], krk[S_N * S_N];
	mat_mul(kh, kg, h, S_N, M_N, S_N);
	for (int i = 0; i < S_N * S_N; i++)
		a[i] = (i % (S_N + 1) == 0 ? 1.0 : 0.0) - kh[i];
	mat_mul(ap, a, k->p, S_N, S_N, S_N);
	mat_t(at, a, S_N, S_N);
	mat_mul(k->p, ap, at, S_N, S_N, S_N);
	mat_mul(kr, kg, r_lin, S_N, M_N, M_N);
	mat_t(kt, kg, S_N, M_N);
	mat_mul(krk, kr, kt, S_N, M_N, S_N);
	for (int i = 0; i < S_N * S_N; i++)
		k->p[i] += krk[i];
	return nis;
}

/* Truth simulation: the same linear system driven by sampled noise. */
struct truth {
	double x[S_N];
};

static void truth_step(struct truth *t, const double *u, struct test_rng *rng)
{
	const double a[2] = {SIGMA_A * test_rng_normal(rng), SIGMA_A * test_rng_normal(rng)};
	for (int ax = 0; ax < 2; ax++) {
		const int p = 2 * ax, v = 2 * ax + 1;
		const double acc = u[ax] + a[ax];
		t->x[p] += DT * t->x[v] + 0.5 * DT * DT * acc + sqrt(Q_FLOOR) * test_rng_normal(rng);
		t->x[v] += DT * acc + sqrt(Q_FLOOR) * test_rng_normal(rng);
	}
}

/* z = H x + v, v ~ N(0, R), with R's Cholesky factor written out. */
static void truth_measure(const struct truth *t, double *z, struct test_rng *rng)
{
	const double l00 = sqrt(r_lin[0]), l10 = r_lin[1] / l00,
	             l11 = sqrt(r_lin[4] - l10 * l10), l22 = sqrt(r_lin[8]);
	const double n0 = test_rng_normal(rng), n1 = test_rng_normal(rng),
	             n2 = test_rng_normal(rng);
	z[M_PX] = t->x[S_PX] + l00 * n0;
	z[M_PY] = t->x[S_PY] + l10 * n0 + l11 * n1;
	z[M_VX] = t->x[S_VX] + l22 * n2;
}

static void input_at(int step, double *u)
{
	u[I_AX] = 0.8 * sin(0.05 * step);
	u[I_AY] = -0.3 + 0.5 * cos(0.03 * step);
}

static void to_real(gd_real *d, const double *s, int n)
{
	for (int i = 0; i < n; i++)
		d[i] = (gd_real)s[i];
}

/* The same numbers in double, so that the oracle gets what the filter got. */
static void round_trip(double *v, int n)
{
	for (int i = 0; i < n; i++)
		v[i] = (double)(gd_real)v[i];
}

static void assert_agree(const struct ukf *u, const struct kf *k, int step)
{
	double xs = 1.0, ps = 0.0;
	for (int i = 0; i < S_N; i++)
		xs = fmax(xs, fabs(k->x[i]));
	for (int i = 0; i < S_N * S_N; i++)
		ps = fmax(ps, fabs(k->p[i]));
	for (int i = 0; i < S_N; i++)
		if (fabs((double)u->x[i] - k->x[i]) > KF_TOL * xs)
			fail_msg("step %d: x[%d] ukf %.17g kf %.17g", step, i, (double)u->x[i],
			         k->x[i]);
	for (int i = 0; i < S_N * S_N; i++)
		if (fabs((double)u->p[i] - k->p[i]) > KF_TOL * ps)
			fail_msg("step %d: P[%d][%d] ukf %.17g kf %.17g", step, i / S_N, i % S_N,
			         (double)u->p[i], k->p[i]);
}

static void test_linear_matches_kalman(void **state)
{
	(void)state;
	struct test_rng rng = {test_seed("test_linear_matches_kalman", 20261213)};
	struct ukf u;
	struct model_ctx ctx;
	lin_filter(&u, &ctx, all_rows, M_N, NULL);
	struct kf k;
	memcpy(k.x, x0_lin, sizeof(k.x));
	for (int i = 0; i < S_N * S_N; i++)
		k.p[i] = (double)u.p0[i];
	struct truth t;
	memcpy(t.x, x0_lin, sizeof(t.x));

	for (int step = 0; step < 200; step++) {
		double ud[I_N], zd[M_N];
		gd_real ur[I_N], zr[M_N];
		input_at(step, ud);
		round_trip(ud, I_N);
		truth_step(&t, ud, &rng);
		truth_measure(&t, zd, &rng);
		round_trip(zd, M_N);
		to_real(ur, ud, I_N);
		to_real(zr, zd, M_N);

		assert_int_equal(ukf_predict(&u, ur, GD_R(DT)), 0);
		kf_predict(&k, ud);
		assert_agree(&u, &k, step);
		struct ukf_update_info info;
		assert_int_equal(ukf_update(&u, zr, 0x7, ur, &info), 0);
		double knu[M_N], ksd[M_N];
		const double nis = kf_update(&k, zd, knu, ksd);
		assert_agree(&u, &k, step);
		assert_int_equal(info.nz_used, M_N);
		for (int i = 0; i < M_N; i++) {
			if (fabs((double)info.innov[i] - knu[i]) > KF_TOL * fmax(1.0, fabs(knu[i])) * 10)
				fail_msg("step %d: innov[%d] ukf %.17g kf %.17g", step, i,
				         (double)info.innov[i], knu[i]);
			if (fabs((double)info.innov_sd[i] - ksd[i]) > KF_TOL * ksd[i] * 10)
				fail_msg("step %d: innov_sd[%d] ukf %.17g kf %.17g", step, i,
				         (double)info.innov_sd[i], ksd[i]);
		}
		if (fabs((double)info.nis - nis) > KF_TOL * fmax(1.0, nis) * 10)
			fail_msg("step %d: NIS ukf %.17g kf %.17g", step, (double)info.nis, nis);
	}
	assert_int_equal(u.n.predicts, 200);
	assert_int_equal(u.n.updates, 200);
	assert_int_equal(u.n.chol_jitter + u.n.chol_reset + u.n.innov_fail, 0);
}

/* NIS of the consistent filter, time-averaged over 1000 steps with 3
 * measurements, inside the chi-square 95 % band [2.850, 3.154]
 * (estimation.md).  The default seed is fixed: with another seed one run in
 * twenty is expected outside the band. */
static void test_nis_consistent(void **state)
{
	(void)state;
	struct test_rng rng = {test_seed("test_nis_consistent", 1)};
	struct ukf u;
	struct model_ctx ctx;
	lin_filter(&u, &ctx, all_rows, M_N, NULL);
	struct truth t;
	for (int i = 0; i < S_N; i++)
		t.x[i] = x0_lin[i] + sqrt(p0_diag[i]) * test_rng_normal(&rng);
	/* P0 has the px-vx correlation 0.5 too; drawing with the diagonal only
	 * is a small inconsistency in the first steps, long forgotten after 1000. */
	double sum = 0;
	const int steps = 1000;
	for (int step = 0; step < steps; step++) {
		double ud[I_N], zd[M_N];
		gd_real ur[I_N], zr[M_N];
		input_at(step, ud);
		round_trip(ud, I_N);
		truth_step(&t, ud, &rng);
		truth_measure(&t, zd, &rng);
		to_real(ur, ud, I_N);
		to_real(zr, zd, M_N);
		assert_int_equal(ukf_predict(&u, ur, GD_R(DT)), 0);
		struct ukf_update_info info;
		assert_int_equal(ukf_update(&u, zr, 0x7, ur, &info), 0);
		sum += (double)info.nis;
	}
	const double mean = sum / steps;
	printf("# mean NIS over %d steps, 3 dof: %.4f (95 %% band [2.850, 3.154])\n", steps, mean);
	assert_true(mean >= 2.850 && mean <= 3.154);
}

/* Snapshot of the state the filter promises not to touch on a refusal. */
struct snap {
	gd_real x[UKF_NX_MAX], p[UKF_NX_MAX * UKF_NX_MAX];
};

static void take(struct snap *s, const struct ukf *u)
{
	memcpy(s->x, u->x, sizeof(s->x));
	memcpy(s->p, u->p, sizeof(s->p));
}

static void assert_same(const struct snap *s, const struct ukf *u)
{
	assert_memory_equal(s->x, u->x, sizeof(s->x));
	assert_memory_equal(s->p, u->p, sizeof(s->p));
	assert_true(la_all_finite(u->x, u->nx));
	assert_true(la_all_finite(u->p, u->nx * u->nx));
}

static void warm_up(struct ukf *u, int steps)
{
	for (int s = 0; s < steps; s++) {
		double ud[I_N];
		gd_real ur[I_N];
		input_at(s, ud);
		to_real(ur, ud, I_N);
		assert_int_equal(ukf_predict(u, ur, GD_R(DT)), 0);
		gd_real z[M_N] = {u->x[S_PX], u->x[S_PY], u->x[S_VX]};
		z[0] += GD_R(0.1);
		assert_int_equal(ukf_update(u, z, 0x7, ur, NULL), 0);
	}
}

static void test_nonfinite_inputs_refused(void **state)
{
	(void)state;
	const gd_real bad[3] = {(gd_real)NAN, (gd_real)INFINITY, -(gd_real)INFINITY};
	struct ukf u;
	struct model_ctx ctx;
	lin_filter(&u, &ctx, all_rows, M_N, NULL);
	warm_up(&u, 5);
	struct snap s;
	take(&s, &u);
	uint32_t refused = 0;
	const gd_real good_u[I_N] = {GD_R(0.1), GD_R(0.2)};
	const gd_real good_z[M_N] = {u.x[S_PX], u.x[S_PY], u.x[S_VX]};
	for (int b = 0; b < 3; b++) {
		/* dt */
		assert_int_equal(ukf_predict(&u, good_u, bad[b]), -EINVAL);
		assert_same(&s, &u);
		/* each input, in predict and in update */
		for (int i = 0; i < I_N; i++) {
			gd_real ub[I_N] = {good_u[0], good_u[1]};
			ub[i] = bad[b];
			assert_int_equal(ukf_predict(&u, ub, GD_R(DT)), -EINVAL);
			assert_same(&s, &u);
			assert_int_equal(ukf_update(&u, good_z, 0x7, ub, NULL), -EINVAL);
			assert_same(&s, &u);
		}
		/* each measurement row */
		for (int k = 0; k < M_N; k++) {
			gd_real zb[M_N] = {good_z[0], good_z[1], good_z[2]};
			zb[k] = bad[b];
			struct ukf_update_info info = {.nis = GD_R(-1)};
			assert_int_equal(ukf_update(&u, zb, 0x7, good_u, &info), -EINVAL);
			assert_true(info.nis == GD_R(-1)); /* not written on failure */
			assert_same(&s, &u);
		}
		refused += 1 + 2 * I_N + M_N;
	}
	assert_int_equal(ukf_predict(&u, good_u, GD_R(-0.01)), -EINVAL); /* time backwards */
	refused++;
	assert_same(&s, &u);
	assert_int_equal(u.n.rejected_input, refused);
	assert_int_equal(ctx.calls, 0 + 2 * 5 * (2 * S_N + 1)); /* f, h never called */

	/* A NaN in a row the mask leaves out is not looked at. */
	gd_real zn[M_N] = {good_z[0], (gd_real)NAN, good_z[2]};
	struct ukf_update_info info;
	assert_int_equal(ukf_update(&u, zn, 0x5, good_u, &info), 0);
	assert_int_equal(info.nz_used, 2);
	assert_true(info.innov_sd[1] == GD_R(0) && info.innov_sd[0] > GD_R(0));
	assert_true(la_all_finite(u.x, S_N) && la_all_finite(u.p, S_N * S_N));
	/* An empty mask changes nothing. */
	take(&s, &u);
	assert_int_equal(ukf_update(&u, zn, 0, good_u, &info), 0);
	assert_int_equal(info.nz_used, 0);
	assert_same(&s, &u);
}

static void test_nonfinite_model_refused(void **state)
{
	(void)state;
	const gd_real bad[3] = {(gd_real)NAN, (gd_real)INFINITY, -(gd_real)INFINITY};
	const gd_real uin[I_N] = {GD_R(0.1), GD_R(0.2)};
	for (int b = 0; b < 3; b++) {
		/* Poison one sigma point: the centre, one of the first half, and
		 * the last one. */
		const int which[3] = {1, 4, 2 * S_N + 1};
		for (int w = 0; w < 3; w++) {
			struct ukf u;
			struct model_ctx ctx;
			lin_filter(&u, &ctx, all_rows, M_N, NULL);
			warm_up(&u, 3);
			struct snap s;
			take(&s, &u);
			ctx.calls = 0;
			ctx.poison = bad[b];
			ctx.poison_call = which[w];
			assert_int_equal(ukf_predict(&u, uin, GD_R(DT)), -ERANGE);
			assert_same(&s, &u);
			assert_int_equal(u.n.nonfinite_model, 1);
			ctx.calls = 0;
			gd_real z[M_N] = {u.x[S_PX], u.x[S_PY], u.x[S_VX]};
			assert_int_equal(ukf_update(&u, z, 0x7, uin, NULL), -ERANGE);
			assert_same(&s, &u);
			assert_int_equal(u.n.nonfinite_model, 2);
			/* and the filter carries on */
			ctx.poison_call = 0;
			assert_int_equal(ukf_predict(&u, uin, GD_R(DT)), 0);
			assert_int_equal(ukf_update(&u, z, 0x7, uin, NULL), 0);
		}
	}
}

static int is_spd(const struct ukf *u)
{
	gd_real l[UKF_NX_MAX * UKF_NX_MAX];
	memcpy(l, u->p, sizeof(l));
	return la_chol(l, u->nx, u->nx, NULL) == 0;
}

static void test_recovery_jitter(void **state)
{
	(void)state;
	struct ukf u;
	struct model_ctx ctx;
	lin_filter(&u, &ctx, all_rows, M_N, NULL);
	/* P = I except a correlation just above one between py and vy: smallest
	 * eigenvalue -delta, which the first rungs of jitter repair. */
#ifdef GRIPD_REAL_FLOAT
	const gd_real delta = GD_R(1e-6);
#else
	const gd_real delta = GD_R(1e-13);
#endif
	memset(u.p, 0, sizeof(u.p));
	for (int i = 0; i < S_N; i++)
		u.p[i * S_N + i] = GD_R(1);
	u.p[S_PY * S_N + S_VY] = u.p[S_VY * S_N + S_PY] = GD_R(1) + delta;
	assert_false(is_spd(&u));
	const gd_real uin[I_N] = {0, 0};
	assert_int_equal(ukf_predict(&u, uin, GD_R(DT)), 0);
	assert_int_equal(u.n.chol_jitter, 1);
	assert_int_equal(u.n.chol_reset, 0);
	assert_int_equal(u.events, UKF_EVENT_JITTER);
	assert_true(la_all_finite(u.x, S_N) && la_all_finite(u.p, S_N * S_N));
	/* Not reset: P still carries the near-unit correlation. */
	assert_true(u.p[S_PY * S_N + S_VY] > GD_R(0.9));
	/* The same repair on the update's redraw. */
	u.p[S_PX * S_N + S_VX] = u.p[S_VX * S_N + S_PX] =
		GD_SQRT(u.p[S_PX * S_N + S_PX] * u.p[S_VX * S_N + S_VX]) * (GD_R(1) + delta);
	gd_real z[M_N] = {u.x[S_PX], u.x[S_PY], u.x[S_VX]};
	struct ukf_update_info ui;
	assert_int_equal(ukf_update(&u, z, 0x7, uin, &ui), 0);
	assert_int_equal(u.n.chol_jitter, 2);
	assert_int_equal(u.n.chol_reset, 0);
	assert_int_equal(ui.events, UKF_EVENT_JITTER);
	/* The next call reports only what it did itself. */
	assert_int_equal(ukf_predict(&u, uin, GD_R(DT)), 0);
	assert_int_equal(u.events, 0);
	assert_int_equal(u.n.chol_jitter, 2);
	assert_true(la_all_finite(u.x, S_N) && la_all_finite(u.p, S_N * S_N));
	assert_true(is_spd(&u));
}

static void test_recovery_reset(void **state)
{
	(void)state;
	const gd_real uin[I_N] = {GD_R(0.3), GD_R(-0.2)};
	struct ukf u, ref;
	struct model_ctx ctx, ctx_ref;
	lin_filter(&u, &ctx, all_rows, M_N, NULL);
	lin_filter(&ref, &ctx_ref, all_rows, M_N, NULL);
	warm_up(&u, 4);
	/* Eigenvalues 3 and -1 in the (px, vx) block: no small jitter helps. */
	u.p[S_PX * S_N + S_PX] = GD_R(1);
	u.p[S_VX * S_N + S_VX] = GD_R(1);
	u.p[S_PX * S_N + S_VX] = u.p[S_VX * S_N + S_PX] = GD_R(2);
	/* The reference: the same mean, P back to P0, then predict. */
	memcpy(ref.x, u.x, sizeof(ref.x));
	assert_int_equal(ukf_predict(&u, uin, GD_R(DT)), 0);
	assert_int_equal(ukf_predict(&ref, uin, GD_R(DT)), 0);
	assert_int_equal(u.n.chol_reset, 1);
	assert_int_equal(u.n.chol_jitter, 0);
	assert_int_equal(u.events, UKF_EVENT_RESET);
	assert_int_equal(ref.events, 0);
	assert_memory_equal(u.x, ref.x, sizeof(u.x));
	assert_memory_equal(u.p, ref.p, sizeof(u.p));

	/* A NaN written into P and x: both go back to the initial values. */
	u.p[S_VY * S_N + S_PY] = (gd_real)NAN;
	u.x[S_VX] = (gd_real)NAN;
	lin_filter(&ref, &ctx_ref, all_rows, M_N, NULL);
	assert_int_equal(ukf_predict(&u, uin, GD_R(DT)), 0);
	assert_int_equal(ukf_predict(&ref, uin, GD_R(DT)), 0);
	assert_int_equal(u.n.chol_reset, 2);
	assert_memory_equal(u.x, ref.x, sizeof(u.x));
	assert_memory_equal(u.p, ref.p, sizeof(u.p));
	assert_true(la_all_finite(u.x, S_N) && la_all_finite(u.p, S_N * S_N));
}

static void test_weights(void **state)
{
	(void)state;
	struct ukf u;
	struct model_ctx ctx;
	lin_filter(&u, &ctx, all_rows, M_N, NULL);
	assert_int_equal(u.nsig, 2 * S_N + 1);
	assert_true(ukf_weights_nonnegative(&u));
	double sm = 0, sc = 0;
	for (int i = 0; i < u.nsig; i++) {
		assert_true(u.wm[i] >= GD_R(0));
		sm += (double)u.wm[i];
		sc += (double)u.wc[i];
	}
	assert_true(fabs(sm - 1.0) < 10 * (double)GD_EPS);
	/* Defaults: centre mean weight 0, the others 1/(2n); wc adds
	 * 1 - alpha^2 + beta = 2 to the centre; gamma = sqrt(n). */
	assert_true(u.wm[0] == GD_R(0));
	assert_true(fabs((double)u.wm[1] - 1.0 / (2 * S_N)) < 10 * (double)GD_EPS);
	assert_true(fabs(sc - 3.0) < 10 * (double)GD_EPS);
	assert_true(fabs((double)u.gamma - 2.0) < 10 * (double)GD_EPS);

	/* alpha = 1e-3, the common choice: centre weight about -n/(alpha^2 n) = -1e6. */
	struct ukf_config over;
	ukf_config_defaults(&over);
	over.alpha = GD_R(1e-3);
	lin_filter(&u, &ctx, all_rows, M_N, &over);
	assert_false(ukf_weights_nonnegative(&u));
	assert_true(u.wm[0] < GD_R(-9e5));
	sm = 0;
	for (int i = 0; i < u.nsig; i++)
		sm += (double)u.wm[i];
	assert_true(fabs(sm - 1.0) < 1e7 * (double)GD_EPS);
}

/* Updating with rows 0 and 2 of a nonlinear measurement equals a filter whose
 * h returns just those two rows, with R restricted to them. */
static void test_mask(void **state)
{
	(void)state;
	const int sub[2] = {M_PX, M_VX};
	struct ukf a, b;
	struct model_ctx ca, cb;
	lin_filter(&a, &ca, all_rows, M_N, NULL);
	lin_filter(&b, &cb, sub, 2, NULL);
	ca.nonlinear = cb.nonlinear = 1;
	struct test_rng rng = {test_seed("test_mask", 99)};
	for (int step = 0; step < 50; step++) {
		double ud[I_N];
		gd_real ur[I_N];
		input_at(step, ud);
		to_real(ur, ud, I_N);
		assert_int_equal(ukf_predict(&a, ur, GD_R(DT)), 0);
		assert_int_equal(ukf_predict(&b, ur, GD_R(DT)), 0);
		gd_real za[M_N], zb[2];
		za[0] = (gd_real)(11.0 + test_rng_normal(&rng) * 0.5);
		za[1] = (gd_real)NAN; /* unused row: never read */
		za[2] = (gd_real)(2.0 + test_rng_normal(&rng) * 0.2);
		zb[0] = za[0];
		zb[1] = za[2];
		struct ukf_update_info ia, ib;
		assert_int_equal(ukf_update(&a, za, 0x5, ur, &ia), 0);
		assert_int_equal(ukf_update(&b, zb, 0x3, ur, &ib), 0);
		assert_int_equal(ia.nz_used, 2);
		assert_true(ia.nis == ib.nis);
		assert_true(ia.innov[0] == ib.innov[0] && ia.innov[2] == ib.innov[1]);
		assert_true(ia.innov[1] == GD_R(0));
		assert_memory_equal(a.x, b.x, sizeof(a.x));
		assert_memory_equal(a.p, b.p, sizeof(a.p));
	}
	/* And the mask matters: all three rows give another answer. */
	gd_real z3[M_N] = {GD_R(11), GD_R(0.1), GD_R(2)};
	struct ukf_update_info ia;
	assert_int_equal(ukf_update(&a, z3, 0x7, NULL, &ia), -EINVAL); /* nu = 2 needs uin */
	const gd_real ur[I_N] = {0, 0};
	const gd_real z2[2] = {z3[0], z3[2]};
	assert_int_equal(ukf_update(&a, z3, 0x7, ur, &ia), 0);
	assert_int_equal(ukf_update(&b, z2, 0x3, ur, NULL), 0);
	assert_int_equal(ia.nz_used, 3);
	assert_true(memcmp(a.x, b.x, sizeof(a.x)) != 0);
}

static void test_nis_gate(void **state)
{
	(void)state;
	struct ukf u;
	struct model_ctx ctx;
	lin_filter(&u, &ctx, all_rows, M_N, NULL);
	warm_up(&u, 20);
	u.nis_gate = GD_R(11.345); /* chi-square 99 %, 3 dof */
	const gd_real uin[I_N] = {0, 0};
	assert_int_equal(ukf_predict(&u, uin, GD_R(DT)), 0);
	struct snap s;
	take(&s, &u);
	/* 30 m off in px: about 60 standard deviations of R alone. */
	gd_real z[M_N] = {u.x[S_PX] + GD_R(30), u.x[S_PY], u.x[S_VX]};
	struct ukf_update_info info;
	assert_int_equal(ukf_update(&u, z, 0x7, uin, &info), -EAGAIN);
	assert_same(&s, &u);
	assert_int_equal(u.n.gated, 1);
	assert_true(info.nis > GD_R(11.345));
	assert_true(fabs((double)info.innov[0] - 30.0) < 1e-3);
	/* A measurement at the prediction passes. */
	z[0] = u.x[S_PX];
	assert_int_equal(ukf_update(&u, z, 0x7, uin, &info), 0);
	assert_true(info.nis < GD_R(1e-3));
	assert_int_equal(u.n.gated, 1);
	/* Without the gate the outlier is taken. */
	u.nis_gate = GD_R(0);
	z[0] = u.x[S_PX] + GD_R(30);
	assert_int_equal(ukf_update(&u, z, 0x7, uin, &info), 0);
}

/* A measurement that does not depend on the state, with zero noise: S = 0,
 * refused with -EDOM and counted. */
static void const_h(gd_real *ret_z, const gd_real *x, const gd_real *u, void *ctx)
{
	(void)x;
	(void)u;
	(void)ctx;
	ret_z[0] = GD_R(1);
}

static void test_innovation_not_spd(void **state)
{
	(void)state;
	struct ukf u;
	struct model_ctx ctx;
	lin_filter(&u, &ctx, all_rows, M_N, NULL);
	u.h = const_h;
	u.nz = 1;
	u.r[0] = GD_R(0);
	struct snap s;
	take(&s, &u);
	const gd_real z[1] = {GD_R(2)};
	const gd_real uin[I_N] = {0, 0};
	assert_int_equal(ukf_update(&u, z, 0x1, uin, NULL), -EDOM);
	assert_int_equal(u.n.innov_fail, 1);
	assert_int_equal(u.events, UKF_EVENT_INNOV_FAIL);
	assert_same(&s, &u);
}

static void test_bounds(void **state)
{
	(void)state;
	static const gd_real lo[S_N] = {-1000, -1, -1000, -1};
	static const gd_real hi[S_N] = {1000, 2.5, 1000, 1};
	struct ukf_config over;
	ukf_config_defaults(&over);
	over.x_min = lo;
	over.x_max = hi;
	struct ukf u;
	struct model_ctx ctx;
	lin_filter(&u, &ctx, all_rows, M_N, &over);
	const gd_real uin[I_N] = {GD_R(5), GD_R(0)}; /* accelerate hard in x */
	for (int s = 0; s < 10; s++) {
		assert_int_equal(ukf_predict(&u, uin, GD_R(DT)), 0);
		assert_true(u.x[S_VX] <= hi[S_VX]);
	}
	assert_true(u.x[S_VX] == hi[S_VX]);
	assert_true(u.n.clamped >= 1);

	/* x0 outside the bounds, or bounds crossed: refused at init. */
	static const gd_real hi_bad[S_N] = {1000, 1, 1000, 1}; /* vx0 = 2 > 1 */
	struct ukf_config cfg;
	ukf_config_defaults(&cfg);
	cfg.nx = S_N;
	cfg.nz = M_N;
	cfg.nu = I_N;
	gd_real x0[S_N], p0[S_N * S_N];
	memcpy(x0, u.x0, sizeof(x0));
	memcpy(p0, u.p0, sizeof(p0));
	cfg.x0 = x0;
	cfg.p0 = p0;
	cfg.q = u.q;
	cfg.r = u.r;
	cfg.f = lin_f;
	cfg.h = lin_h;
	cfg.x_max = hi_bad;
	struct ukf v;
	assert_int_equal(ukf_init(&v, &cfg), -EINVAL);
}

static void test_init_refusals(void **state)
{
	(void)state;
	struct ukf u;
	struct model_ctx ctx;
	lin_filter(&u, &ctx, all_rows, M_N, NULL);
	struct ukf_config good;
	ukf_config_defaults(&good);
	gd_real x0[S_N], p0[S_N * S_N], q[S_N * S_N], r[M_N * M_N];
	memcpy(x0, u.x0, sizeof(x0));
	memcpy(p0, u.p0, sizeof(p0));
	memcpy(q, u.q, sizeof(q));
	memcpy(r, u.r, sizeof(r));
	good.nx = S_N;
	good.nz = M_N;
	good.nu = I_N;
	good.x0 = x0;
	good.p0 = p0;
	good.q = q;
	good.r = r;
	good.f = lin_f;
	good.h = lin_h;
	good.ctx = &ctx;
	struct ukf v;
	assert_int_equal(ukf_init(&v, &good), 0);

	struct ukf_config c = good;
	c.nx = UKF_NX_MAX + 1;
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	c = good;
	c.nx = 0;
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	c = good;
	c.nz = UKF_NZ_MAX + 1;
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	c = good;
	c.nu = -1;
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	c = good;
	c.f = NULL;
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	c = good;
	c.kappa = -(gd_real)S_N; /* n + lambda = 0 */
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	c = good;
	c.alpha = (gd_real)NAN;
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	/* P0 not SPD, P0 with a NaN, Q with an infinity, x0 with a NaN. */
	gd_real pb[S_N * S_N];
	memcpy(pb, p0, sizeof(pb));
	pb[S_VY * S_N + S_VY] = GD_R(-1);
	c = good;
	c.p0 = pb;
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	memcpy(pb, p0, sizeof(pb));
	pb[1] = (gd_real)NAN;
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	gd_real qb[S_N * S_N];
	memcpy(qb, q, sizeof(qb));
	qb[5] = (gd_real)INFINITY;
	c = good;
	c.q = qb;
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	gd_real xb[S_N];
	memcpy(xb, x0, sizeof(xb));
	xb[2] = (gd_real)NAN;
	c = good;
	c.x0 = xb;
	assert_int_equal(ukf_init(&v, &c), -EINVAL);
	/* ukf_reset puts x0, P0 back and keeps the counters. */
	assert_int_equal(ukf_init(&v, &good), 0);
	const gd_real uin[I_N] = {1, 1};
	assert_int_equal(ukf_predict(&v, uin, GD_R(DT)), 0);
	ukf_reset(&v);
	assert_memory_equal(v.x, x0, sizeof(x0));
	assert_int_equal(v.n.predicts, 1);
}


/* ---- Every size: a random linear system of each dimension 1..UKF_NX_MAX
 * (each has its own unrolled instance of the step), with 1..UKF_NZ_MAX
 * measurements, against a Kalman filter in double; every other update
 * leaves row 0 out through the mask. ---- */

#define GL_NU 2
struct gen_lin {
	int n, m;
	gd_real f[UKF_NX_MAX * UKF_NX_MAX], b[UKF_NX_MAX * GL_NU], h[UKF_NZ_MAX * UKF_NX_MAX];
};

static void gl_f(gd_real *ret_x, const gd_real *x, const gd_real *u, gd_real dt, void *vctx)
{
	const struct gen_lin *g = vctx;
	(void)dt;
	for (int i = 0; i < g->n; i++) {
		gd_real s = GD_R(0);
		for (int k = 0; k < g->n; k++)
			s += g->f[i * g->n + k] * x[k];
		for (int k = 0; k < GL_NU; k++)
			s += g->b[i * GL_NU + k] * u[k];
		ret_x[i] = s;
	}
}

static void gl_h(gd_real *ret_z, const gd_real *x, const gd_real *u, void *vctx)
{
	const struct gen_lin *g = vctx;
	(void)u;
	for (int i = 0; i < g->m; i++) {
		gd_real s = GD_R(0);
		for (int k = 0; k < g->n; k++)
			s += g->h[i * g->n + k] * x[k];
		ret_z[i] = s;
	}
}

/* a (n x n) = scale (G G^T + c I), G uniform in [-1, 1], rounded to gd_real. */
static void gl_spd(double *a, int n, double scale, double c, struct test_rng *rng)
{
	double g[UKF_NX_MAX * UKF_NX_MAX];
	for (int i = 0; i < n * n; i++)
		g[i] = test_rng_range(rng, -1, 1);
	for (int i = 0; i < n; i++)
		for (int j = 0; j <= i; j++) {
			double s = i == j ? c : 0.0;
			for (int k = 0; k < n; k++)
				s += g[i * n + k] * g[j * n + k];
			a[i * n + j] = a[j * n + i] = (double)(gd_real)(scale * s);
		}
}

/* Solve A X = B in place (A n x n, B n x k), Gaussian elimination with
 * partial pivoting: the oracle's own, independent of la_. */
static void gl_solve(double *a, double *b, int n, int k)
{
	for (int c = 0; c < n; c++) {
		int piv = c;
		for (int r = c + 1; r < n; r++)
			if (fabs(a[r * n + c]) > fabs(a[piv * n + c]))
				piv = r;
		for (int j = 0; j < n; j++) {
			double t = a[c * n + j];
			a[c * n + j] = a[piv * n + j];
			a[piv * n + j] = t;
		}
		for (int j = 0; j < k; j++) {
			double t = b[c * k + j];
			b[c * k + j] = b[piv * k + j];
			b[piv * k + j] = t;
		}
		for (int r = 0; r < n; r++) {
			if (r == c)
				continue;
			const double f = a[r * n + c] / a[c * n + c];
			for (int j = 0; j < n; j++)
				a[r * n + j] -= f * a[c * n + j];
			for (int j = 0; j < k; j++)
				b[r * k + j] -= f * b[c * k + j];
		}
	}
	for (int c = 0; c < n; c++)
		for (int j = 0; j < k; j++)
			b[c * k + j] /= a[c * n + c];
}

enum { GN = UKF_NX_MAX, GM = UKF_NZ_MAX };

static void test_every_size_matches_kalman(void **state)
{
	(void)state;
	struct test_rng rng = {test_seed("test_every_size_matches_kalman", 31337)};
	for (int n = 1; n <= UKF_NX_MAX; n++) {
		const int m = 1 + (n - 1) % UKF_NZ_MAX;
		static struct gen_lin g;
		g.n = n;
		g.m = m;
		for (int i = 0; i < n * n; i++)
			g.f[i] = (gd_real)((i % (n + 1) == 0 ? 1.0 : 0.0) + 0.1 * test_rng_range(&rng, -1, 1));
		for (int i = 0; i < n * GL_NU; i++)
			g.b[i] = (gd_real)test_rng_range(&rng, -1, 1);
		for (int i = 0; i < m * n; i++)
			g.h[i] = (gd_real)test_rng_range(&rng, -1, 1);
		double q[GN * GN], r[GM * GM], p0[GN * GN], x[GN], p[GN * GN];
		gl_spd(q, n, 0.01, 0.1, &rng);
		gl_spd(r, m, 0.1, 0.5, &rng);
		gl_spd(p0, n, 0.5, 0.2, &rng);
		gd_real qr[GN * GN], rr[GM * GM], p0r[GN * GN], x0r[GN];
		for (int i = 0; i < n; i++) {
			x[i] = (double)(gd_real)test_rng_range(&rng, -2, 2);
			x0r[i] = (gd_real)x[i];
		}
		to_real(qr, q, n * n);
		to_real(rr, r, m * m);
		to_real(p0r, p0, n * n);
		memcpy(p, p0, sizeof(double) * (size_t)(n * n));

		struct ukf_config cfg;
		ukf_config_defaults(&cfg);
		cfg.nx = n;
		cfg.nz = m;
		cfg.nu = GL_NU;
		cfg.x0 = x0r;
		cfg.p0 = p0r;
		cfg.q = qr;
		cfg.r = rr;
		cfg.f = gl_f;
		cfg.h = gl_h;
		cfg.ctx = &g;
		static struct ukf u;
		assert_int_equal(ukf_init(&u, &cfg), 0);

		for (int step = 0; step < 40; step++) {
			double ud[GL_NU];
			gd_real ur[GL_NU];
			for (int k = 0; k < GL_NU; k++) {
				ud[k] = (double)(gd_real)test_rng_range(&rng, -1, 1);
				ur[k] = (gd_real)ud[k];
			}
			/* KF predict */
			double xn[GN], t[GN * GN];
			for (int i = 0; i < n; i++) {
				xn[i] = 0;
				for (int k = 0; k < n; k++)
					xn[i] += (double)g.f[i * n + k] * x[k];
				for (int k = 0; k < GL_NU; k++)
					xn[i] += (double)g.b[i * GL_NU + k] * ud[k];
			}
			memcpy(x, xn, sizeof(double) * (size_t)n);
			for (int i = 0; i < n; i++)
				for (int j = 0; j < n; j++) {
					t[i * n + j] = 0;
					for (int k = 0; k < n; k++)
						t[i * n + j] += (double)g.f[i * n + k] * p[k * n + j];
				}
			for (int i = 0; i < n; i++)
				for (int j = 0; j < n; j++) {
					double s2 = q[i * n + j];
					for (int k = 0; k < n; k++)
						s2 += t[i * n + k] * (double)g.f[j * n + k];
					p[i * n + j] = s2;
				}
			assert_int_equal(ukf_predict(&u, ur, GD_R(0.1)), 0);

			/* the rows used: all, or all but row 0 on odd steps */
			int rows[GM], mu = 0;
			unsigned mask = 0;
			for (int k = 0; k < m; k++)
				if (!(step % 2 == 1 && k == 0 && m > 1)) {
					rows[mu++] = k;
					mask |= 1u << k;
				}
			double hx[GM], zd[GM];
			gd_real zr[GM];
			for (int k = 0; k < m; k++) {
				hx[k] = 0;
				for (int j = 0; j < n; j++)
					hx[k] += (double)g.h[k * n + j] * x[j];
				zd[k] = (double)(gd_real)(hx[k] + test_rng_normal(&rng) * 0.3);
				zr[k] = (gd_real)zd[k];
			}
			/* KF update on the used rows: S = H P H^T + R, K^T = S^-1 H P,
			 * x += K nu, P -= K S K^T (= P H^T K^T, symmetric form below). */
			double hp[GM * GN] = {0}, s[GM * GM] = {0}, kt[GM * GN], nu[GM], sn[GM], sc[GM * GM];
			for (int a = 0; a < mu; a++)
				for (int j = 0; j < n; j++) {
					hp[a * n + j] = 0;
					for (int k = 0; k < n; k++)
						hp[a * n + j] += (double)g.h[rows[a] * n + k] * p[k * n + j];
				}
			for (int a = 0; a < mu; a++)
				for (int b = 0; b < mu; b++) {
					s[a * mu + b] = r[rows[a] * m + rows[b]];
					for (int k = 0; k < n; k++)
						s[a * mu + b] += hp[a * n + k] * (double)g.h[rows[b] * n + k];
				}
			memcpy(sc, s, sizeof(s));
			memcpy(kt, hp, sizeof(hp));
			gl_solve(sc, kt, mu, n);
			for (int a = 0; a < mu; a++)
				nu[a] = sn[a] = zd[rows[a]] - hx[rows[a]];
			memcpy(sc, s, sizeof(s));
			gl_solve(sc, sn, mu, 1);
			double nis = 0;
			for (int a = 0; a < mu; a++)
				nis += nu[a] * sn[a];
			for (int i = 0; i < n; i++)
				for (int a = 0; a < mu; a++)
					x[i] += kt[a * n + i] * nu[a];
			for (int i = 0; i < n; i++)
				for (int j = 0; j < n; j++)
					for (int a = 0; a < mu; a++)
						p[i * n + j] -= hp[a * n + i] * kt[a * n + j];
			for (int i = 0; i < n; i++)
				for (int j = 0; j < i; j++)
					p[i * n + j] = p[j * n + i] = 0.5 * (p[i * n + j] + p[j * n + i]);

			struct ukf_update_info info;
			assert_int_equal(ukf_update(&u, zr, mask, ur, &info), 0);
			assert_int_equal(info.nz_used, mu);

			double xs = 1.0, ps = 0.0;
			for (int i = 0; i < n; i++)
				xs = fmax(xs, fabs(x[i]));
			for (int i = 0; i < n * n; i++)
				ps = fmax(ps, fabs(p[i]));
			for (int i = 0; i < n; i++)
				if (fabs((double)u.x[i] - x[i]) > KF_TOL * xs)
					fail_msg("n=%d m=%d step %d: x[%d] ukf %.17g kf %.17g", n, m, step, i,
					         (double)u.x[i], x[i]);
			for (int i = 0; i < n * n; i++)
				if (fabs((double)u.p[i] - p[i]) > KF_TOL * ps)
					fail_msg("n=%d m=%d step %d: P[%d][%d] ukf %.17g kf %.17g", n, m, step,
					         i / n, i % n, (double)u.p[i], p[i]);
			if (fabs((double)info.nis - nis) > 10 * KF_TOL * fmax(1.0, nis))
				fail_msg("n=%d m=%d step %d: NIS ukf %.17g kf %.17g", n, m, step,
				         (double)info.nis, nis);
		}
		assert_int_equal(u.n.chol_jitter + u.n.chol_reset + u.n.innov_fail, 0);
	}
}

/* ---- The structured update (docs/ukf.md, "The structured update") against
 * the sigma-point one, on random states and covariances.  Five rows: two
 * non-affine ones that read states 0..2 only (a vx = Vg cos beta and a
 * product), three affine ones (dense, a single state, sparse), one of them
 * with an offset from the input.  Every mask, hold masks, the gate, two sets
 * of weights; states, covariance, NIS, innovations, counters and events
 * compared.  A declaration that leaves out a column the non-affine rows need
 * must be caught by the same comparison (the test can fail). ---- */

enum { SU_NZ = 5, SU_NU = 1 };

struct su_model {
	int n;
	gd_real h[SU_NZ * UKF_NX_MAX]; /* the affine rows' gradients (rows 1, 2, 4) */
	int nan_grad;                  /* 1: h and h_grad give NaN in row 4; 2: h_grad alone */
};

static void su_h(gd_real *ret_z, const gd_real *x, const gd_real *u, void *vctx)
{
	const struct su_model *g = vctx;
	ret_z[0] = x[0] * GD_COS(x[2]) + GD_R(0.3) * x[0] * x[0];
	ret_z[3] = GD_SIN(x[1]) * x[0] + x[2] * x[2];
	for (int k = 1; k < SU_NZ; k += k == 2 ? 2 : 1) {
		gd_real s = k == 1 ? u[0] : GD_R(0);
		for (int i = 0; i < g->n; i++)
			s += g->h[k * g->n + i] * x[i];
		ret_z[k] = s;
	}
	if (g->nan_grad == 1)
		ret_z[4] = (gd_real)NAN;
}

static void su_grad(gd_real *ret_h, const gd_real *x, const gd_real *u, void *vctx)
{
	const struct su_model *g = vctx;
	(void)x;
	(void)u;
	for (int k = 1; k < SU_NZ; k += k == 2 ? 2 : 1)
		memcpy(ret_h + k * g->n, g->h + k * g->n, sizeof(gd_real) * (size_t)g->n);
	if (g->nan_grad)
		ret_h[4 * g->n + g->n - 1] = (gd_real)NAN;
}

static void su_f(gd_real *ret_x, const gd_real *x, const gd_real *u, gd_real dt, void *vctx)
{
	const struct su_model *g = vctx;
	(void)u;
	(void)dt;
	memcpy(ret_x, x, sizeof(gd_real) * (size_t)g->n);
}

#ifdef GRIPD_REAL_FLOAT
#define SU_TOL 2e-4
#else
#define SU_TOL 1e-11
#endif

/* The largest difference between the two filters' results, relative to
 * their scale; the return codes, counters and events must be equal. */
static double su_compare(const struct ukf *a, const struct ukf *b, int rca, int rcb,
                         const struct ukf_update_info *ia, const struct ukf_update_info *ib)
{
	const int n = a->nx;
	double d = 0.0;
	assert_int_equal(rca, rcb);
	assert_memory_equal(&a->n, &b->n, sizeof(a->n));
	assert_int_equal(a->events, b->events);
	for (int i = 0; i < n; i++) {
		const double sd = sqrt((double)b->p[i * n + i]);
		d = fmax(d, fabs((double)a->x[i] - (double)b->x[i]) / fmax(sd, 1e-3));
		for (int j = 0; j < n; j++) {
			const double s = sqrt((double)b->p[i * n + i] * (double)b->p[j * n + j]);
			d = fmax(d, fabs((double)a->p[i * n + j] - (double)b->p[i * n + j]) / s);
		}
	}
	if (rca == 0 || rca == -EAGAIN) {
		assert_int_equal(ia->nz_used, ib->nz_used);
		d = fmax(d, fabs((double)ia->nis - (double)ib->nis) / fmax(1.0, (double)ib->nis));
		for (int k = 0; k < SU_NZ; k++) {
			const double sd = (double)ib->innov_sd[k];
			d = fmax(d, fabs((double)ia->innov[k] - (double)ib->innov[k]) / fmax(sd, 1e-3));
			d = fmax(d, fabs((double)ia->innov_sd[k] - (double)ib->innov_sd[k]) / fmax(sd, 1e-3));
		}
	}
	return d;
}

/* One random case of size n: the structured filter (declared with
 * nonlin_states), the sigma-point one, both from the same x and P; the
 * largest difference over every mask. */
static double su_case(int n, unsigned nonlin_states, int weights, int variants,
                      struct test_rng *rng, int *ret_gated)
{
	static struct su_model g;
	static struct ukf a, b;
	double p[GN * GN], r[GM * GM], worst = 0.0;
	gd_real pr[GN * GN], rr[GM * GM], x0[GN];

	g.n = n;
	g.nan_grad = 0;
	for (int i = 0; i < SU_NZ * n; i++)
		g.h[i] = GD_R(0);
	for (int i = 0; i < n; i++) {
		g.h[1 * n + i] = (gd_real)test_rng_range(rng, -1, 1); /* dense */
		if (i % 3 == 1)
			g.h[4 * n + i] = (gd_real)test_rng_range(rng, -2, 2); /* sparse */
	}
	g.h[2 * n + (n > 1 ? 1 : 0)] = GD_R(1); /* one state, as the yaw rate */
	gl_spd(p, n, 0.05, 0.05, rng);
	gl_spd(r, SU_NZ, 0.02, 0.3, rng);
	to_real(pr, p, n * n);
	to_real(rr, r, SU_NZ * SU_NZ);
	for (int i = 0; i < n; i++)
		x0[i] = (gd_real)test_rng_range(rng, -1, 1);
	x0[0] = (gd_real)test_rng_range(rng, 1, 3);

	struct ukf_config cfg;
	ukf_config_defaults(&cfg);
	if (weights) {
		cfg.alpha = GD_R(0.8);
		cfg.beta = GD_R(1.5);
		cfg.kappa = GD_R(1);
	}
	cfg.nx = n;
	cfg.nz = SU_NZ;
	cfg.nu = SU_NU;
	cfg.x0 = x0;
	cfg.p0 = pr;
	cfg.q = pr;
	cfg.r = rr;
	cfg.f = su_f;
	cfg.h = su_h;
	cfg.ctx = &g;
	assert_int_equal(ukf_init(&b, &cfg), 0);
	cfg.lin_rows = (1u << 1) | (1u << 2) | (1u << 4);
	cfg.nonlin_states = nonlin_states;
	cfg.h_grad = su_grad;
	assert_int_equal(ukf_init(&a, &cfg), 0);

	const gd_real uin[SU_NU] = {(gd_real)test_rng_range(rng, -1, 1)};
	gd_real z[SU_NZ];
	su_h(z, x0, uin, &g);
	for (int k = 0; k < SU_NZ; k++)
		z[k] += (gd_real)(sqrt(r[k * SU_NZ + k] + p[0]) * 2.0 * test_rng_normal(rng));
	for (unsigned mask = 1; mask < 1u << SU_NZ; mask++) {
		for (int variant = 0; variant < variants; variant++) {
			/* plain; two states held; held and gated at a low threshold */
			unsigned hold = variant ? (1u << (n - 1)) | (n > 2 ? 1u << 2 : 0u) : 0u;
			gd_real gate = variant == 2 ? GD_R(2) : GD_R(0);
			struct ukf_update_info ia, ib;
			memset(&ia, 0, sizeof(ia));
			memset(&ib, 0, sizeof(ib));
			ukf_reset(&a);
			ukf_reset(&b);
			a.hold_mask = b.hold_mask = hold;
			a.nis_gate = b.nis_gate = gate;
			int rca = ukf_update(&a, z, mask, uin, &ia);
			int rcb = ukf_update(&b, z, mask, uin, &ib);
			if (rcb == -EAGAIN)
				(*ret_gated)++;
			else
				assert_int_equal(rcb, 0);
			worst = fmax(worst, su_compare(&a, &b, rca, rcb, &ia, &ib));
		}
	}
	/* a non-finite gradient is a non-finite h: refused the same way */
	g.nan_grad = 1;
	ukf_reset(&a);
	ukf_reset(&b);
	a.hold_mask = b.hold_mask = 0u;
	a.nis_gate = b.nis_gate = GD_R(0);
	{
		struct ukf_update_info ia, ib;
		int rca = ukf_update(&a, z, 1u << 4, uin, &ia);
		int rcb = ukf_update(&b, z, 1u << 4, uin, &ib);
		assert_int_equal(rcb, -ERANGE);
		(void)su_compare(&a, &b, rca, rcb, &ia, &ib);
	}
	/* the gradient alone: refused as well, nothing changed */
	g.nan_grad = 2;
	{
		const struct ukf_counters before = a.n;
		assert_int_equal(ukf_update(&a, z, (1u << 4) | 1u, uin, NULL), -ERANGE);
		assert_int_equal(a.n.nonfinite_model, before.nonfinite_model + 1);
		assert_memory_equal(a.x, x0, sizeof(gd_real) * (size_t)n);
		assert_memory_equal(a.p, pr, sizeof(gd_real) * (size_t)(n * n));
	}
	g.nan_grad = 0;
	return worst;
}

static void test_structured_update(void **state)
{
	(void)state;
	struct test_rng rng = {test_seed("test_structured_update", 4242)};
	const int sizes[] = {3, 4, 7, 10, 11};
	double worst = 0.0, wrong = INFINITY;
	int gated = 0;
	for (size_t si = 0; si < sizeof(sizes) / sizeof(sizes[0]); si++)
		for (int c = 0; c < 20; c++) {
			const int n = sizes[si];
			/* rows 0 and 3 read states 0, 1 and 2 */
			worst = fmax(worst, su_case(n, 0x7u, c & 1, 3, &rng, &gated));
			/* declared as reading state 1 only (column 2 left out) */
			wrong = fmin(wrong, su_case(n, 0x2u, c & 1, 1, &rng, &gated));
		}
	printf("# structured against sigma points: largest difference %.3g (tolerance %.3g); "
	       "a wrong declaration differs by at least %.3g; %d gated\n",
	       worst, SU_TOL, wrong, gated);
	assert_true(worst <= SU_TOL);
	assert_true(wrong > 100.0 * SU_TOL);
	assert_true(gated > 0);
}

/* lin_rows and nonlin_states within nz and nx; lin_rows needs h_grad. */
static void test_structured_refusals(void **state)
{
	(void)state;
	static struct su_model g;
	static struct ukf u;
	gd_real p[4 * 4] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, r[SU_NZ * SU_NZ] = {0};
	gd_real x0[4] = {1, 0, 0, 0};
	for (int k = 0; k < SU_NZ; k++)
		r[k * SU_NZ + k] = GD_R(1);
	g.n = 4;
	struct ukf_config cfg;
	ukf_config_defaults(&cfg);
	cfg.nx = 4;
	cfg.nz = SU_NZ;
	cfg.nu = SU_NU;
	cfg.x0 = x0;
	cfg.p0 = p;
	cfg.q = p;
	cfg.r = r;
	cfg.f = su_f;
	cfg.h = su_h;
	cfg.ctx = &g;
	cfg.lin_rows = 1u << 1;
	assert_int_equal(ukf_init(&u, &cfg), -EINVAL); /* no h_grad */
	cfg.h_grad = su_grad;
	assert_int_equal(ukf_init(&u, &cfg), 0);
	cfg.lin_rows = 1u << SU_NZ;
	assert_int_equal(ukf_init(&u, &cfg), -EINVAL);
	cfg.lin_rows = 1u << 1;
	cfg.nonlin_states = 1u << 4;
	assert_int_equal(ukf_init(&u, &cfg), -EINVAL);
	cfg.nonlin_states = 0xfu;
	assert_int_equal(ukf_init(&u, &cfg), 0);
}

int main(void)
{
	printf("# gd_real is %s\n", GD_REAL_NAME);
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_linear_matches_kalman),
		cmocka_unit_test(test_every_size_matches_kalman),
		cmocka_unit_test(test_nis_consistent),
		cmocka_unit_test(test_nonfinite_inputs_refused),
		cmocka_unit_test(test_nonfinite_model_refused),
		cmocka_unit_test(test_recovery_jitter),
		cmocka_unit_test(test_recovery_reset),
		cmocka_unit_test(test_weights),
		cmocka_unit_test(test_mask),
		cmocka_unit_test(test_nis_gate),
		cmocka_unit_test(test_innovation_not_spd),
		cmocka_unit_test(test_bounds),
		cmocka_unit_test(test_init_refusals),
		cmocka_unit_test(test_structured_update),
		cmocka_unit_test(test_structured_refusals),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
