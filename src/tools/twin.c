/* The benchmark's plain twin of the observer (twin.h), written from
 * docs/model.md: the equations as they stand there, in double, with libm. */
#include "twin.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#define G 9.80665
#define VG_UNIT 10.0

/* ---- small helpers ---------------------------------------------------------- */

static double clampd(double v, double lo, double hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

/* Cholesky factor of the symmetric n x n matrix a (row-major, lower
 * triangle read) into l (lower, upper zeroed); -EDOM on a pivot <= 0. */
static int chol(int n, const double *a, double *l)
{
	int i, j, k;

	for (i = 0; i < n * n; i++)
		l[i] = 0.0;
	for (j = 0; j < n; j++) {
		double d = a[j * n + j];

		for (k = 0; k < j; k++)
			d -= l[j * n + k] * l[j * n + k];
		if (!(d > 0.0))
			return -EDOM;
		l[j * n + j] = sqrt(d);
		for (i = j + 1; i < n; i++) {
			double v = a[i * n + j];

			for (k = 0; k < j; k++)
				v -= l[i * n + k] * l[j * n + k];
			l[i * n + j] = v / l[j * n + j];
		}
	}
	return 0;
}

/* Solve (L L') y = b for y with the factor l. */
static void chol_solve(int n, const double *l, const double *b, double *y)
{
	double w[TWIN_NX];
	int i, k;

	for (i = 0; i < n; i++) {
		double v = b[i];

		for (k = 0; k < i; k++)
			v -= l[i * n + k] * w[k];
		w[i] = v / l[i * n + i];
	}
	for (i = n - 1; i >= 0; i--) {
		double v = w[i];

		for (k = i + 1; k < n; k++)
			v -= l[k * n + i] * y[k];
		y[i] = v / l[i * n + i];
	}
}

/* ---- the car ------------------------------------------------------------------ */

/* What the model takes from the sensors for one step (docs/model.md,
 * "Inputs from what an ESP sends"). */
struct twin_u {
	double delta;   /* road-wheel angle, rad */
	double ax;      /* m/s^2 */
	double ay_body; /* the sensor's ay less its zero and the roll's tilt */
	double tilt;    /* g phi, m/s^2 */
	double v_relax; /* the speed the tyres roll their relaxation length at */
	double dt;
};

static double static_load(const struct twin_car *c, int axle)
{
	return 0.5 * c->m * G * (axle == 0 ? c->l2 : c->l1) / (c->l1 + c->l2);
}

/* Vertical loads, load-dependent stiffness and longitudinal forces. */
static void wheel_inputs(const struct twin_car *c, double ax, double ay_body, double fz[4],
                         double cs[4], double fx[4])
{
	double l = c->l1 + c->l2;
	double dlong = 0.5 * c->m * ax * c->h / l;
	double dlat_f = c->roll_front * c->m * ay_body * c->h / c->track;
	double dlat_r = (1.0 - c->roll_front) * c->m * ay_body * c->h / c->track;
	double fx_total = c->m * ax, front;
	int w;

	fz[VEHICLE_WHEEL_FL] = static_load(c, 0) - dlong - dlat_f;
	fz[VEHICLE_WHEEL_FR] = static_load(c, 0) - dlong + dlat_f;
	fz[VEHICLE_WHEEL_RL] = static_load(c, 1) + dlong - dlat_r;
	fz[VEHICLE_WHEEL_RR] = static_load(c, 1) + dlong + dlat_r;
	for (w = 0; w < 4; w++) {
		int axle = w < VEHICLE_WHEEL_RL ? 0 : 1;

		if (fz[w] < 1e-3)
			fz[w] = 0.0;
		cs[w] = c->c0[axle] * (1.0 + c->c_load_sens * (fz[w] / static_load(c, axle) - 1.0));
		if (cs[w] < 0.05 * c->c0[axle])
			cs[w] = 0.05 * c->c0[axle];
	}
	if (fx_total >= 0.0)
		front = c->drive == VEHICLE_DRIVE_FWD ? 1.0 : c->drive == VEHICLE_DRIVE_RWD ? 0.0 : c->awd_front;
	else
		front = c->brake_front;
	fx[VEHICLE_WHEEL_FL] = fx[VEHICLE_WHEEL_FR] = 0.5 * fx_total * front;
	fx[VEHICLE_WHEEL_RL] = fx[VEHICLE_WHEEL_RR] = 0.5 * fx_total * (1.0 - front);
}

/* tan of the four slip angles: alpha = delta - atan(w / u) in front,
 * -atan(w / u) behind, u and w each wheel's velocity in body axes. */
static void tan_slip(const struct twin_car *c, double delta, double vg, double beta, double r,
                     double ta[4])
{
	double vx = vg * cos(beta), vy = vg * sin(beta);
	double u_l = vx - 0.5 * c->track * r, u_r = vx + 0.5 * c->track * r;
	double w_f = vy + c->l1 * r, w_r = vy - c->l2 * r;

	ta[VEHICLE_WHEEL_FL] = tan(delta - atan2(w_f, u_l));
	ta[VEHICLE_WHEEL_FR] = tan(delta - atan2(w_f, u_r));
	ta[VEHICLE_WHEEL_RL] = tan(-atan2(w_r, u_l));
	ta[VEHICLE_WHEEL_RR] = tan(-atan2(w_r, u_r));
}

/* The friction ellipse's share of the pure lateral force, at least 0.3. */
static double ellipse(double fx, double mu, double fz)
{
	double s = fx / (mu * fz);

	return sqrt(fmax(1.0 - s * s, 0.09));
}

/* The algebraic curve c tan a / (1 + u^n)^(1/n), u = |c tan a| / (mu Fz),
 * and its slope d/d(tan a) = c (1 + u^n)^(-(n+1)/n). */
static double tyre_pure(const struct twin_car *c, double cs, double ta, double mu, double fz,
                        double *ret_slope)
{
	double n = c->shape_n, u;

	if (!(fz > 0.0)) {
		if (ret_slope)
			*ret_slope = 0.0;
		return 0.0;
	}
	u = fabs(cs * ta) / (mu * fz);
	if (ret_slope)
		*ret_slope = cs * pow(1.0 + pow(u, n), -(n + 1.0) / n);
	return cs * ta / pow(1.0 + pow(u, n), 1.0 / n);
}

/* The process model on the scaled state (docs/model.md, (M1)-(M3), the
 * relaxation's exact step and the body's Euler step with the mean force). */
static void process(const struct twin *t, const struct twin_u *u, const double *x, double *ret)
{
	const struct twin_car *c = &t->car;
	double vg = x[TWIN_VG] * VG_UNIT, r = x[TWIN_R], beta = x[TWIN_BETA];
	double mu = clampd(x[TWIN_MU], t->mu_min, t->mu_max);
	double k[2] = { clampd(x[TWIN_KF], t->c_min, t->c_max), clampd(x[TWIN_KR], t->c_min, t->c_max) };
	double fz[4], cs[4], fx[4], ta[4], fy[4], fm[4], fn[4];
	double a, keep, mean, sd = sin(u->delta), cd = cos(u->delta);
	double bx, by, mz, r_new;
	int w;

	wheel_inputs(c, u->ax, u->ay_body, fz, cs, fx);
	tan_slip(c, u->delta, vg, beta, r, ta);
	a = u->v_relax * u->dt / c->relax_len;
	keep = exp(-a);
	mean = a > 0.0 ? -expm1(-a) / a : 1.0;
	for (w = 0; w < 4; w++) {
		double fss = 0.0;

		if (fz[w] > 0.0)
			fss = ellipse(fx[w], mu, fz[w]) *
			      tyre_pure(c, k[w < VEHICLE_WHEEL_RL ? 0 : 1] * cs[w], ta[w], mu, fz[w], NULL);
		fy[w] = x[TWIN_FY_FL + w] * t->scale[TWIN_FY_FL + w];
		fm[w] = fss + (fy[w] - fss) * mean;
		fn[w] = fss + (fy[w] - fss) * keep;
	}
	bx = (fx[0] + fx[1]) * cd - (fm[0] + fm[1]) * sd + fx[2] + fx[3];
	by = (fx[0] + fx[1]) * sd + (fm[0] + fm[1]) * cd + fm[2] + fm[3];
	mz = c->l1 * ((fx[0] + fx[1]) * sd + (fm[0] + fm[1]) * cd) - c->l2 * (fm[2] + fm[3]) +
	     0.5 * c->track * ((fx[1] - fx[0]) * cd + (fm[0] - fm[1]) * sd + (fx[3] - fx[2]));
	r_new = r + u->dt * mz / c->iz;
	ret[TWIN_VG] = (vg + u->dt * (bx * cos(beta) + by * sin(beta)) / c->m) / VG_UNIT;
	ret[TWIN_BETA] = beta + u->dt * (by * cos(beta) - bx * sin(beta)) / (c->m * vg) -
	                 u->dt * 0.5 * (r + r_new);
	ret[TWIN_R] = r_new;
	ret[TWIN_MU] = x[TWIN_MU];
	ret[TWIN_KF] = x[TWIN_KF];
	ret[TWIN_KR] = x[TWIN_KR];
	for (w = 0; w < 4; w++)
		ret[TWIN_FY_FL + w] = fn[w] / t->scale[TWIN_FY_FL + w];
}

/* The measurement model: vx = Vg cos beta, r, and ay = Y / m + the tilt. */
static void measure(const struct twin *t, const struct twin_u *u, const double *x, double *ret)
{
	const struct twin_car *c = &t->car;
	double fz[4], cs[4], fx[4], fy[4];
	int w;

	wheel_inputs(c, u->ax, u->ay_body, fz, cs, fx);
	for (w = 0; w < 4; w++)
		fy[w] = x[TWIN_FY_FL + w] * t->scale[TWIN_FY_FL + w];
	ret[TWIN_Z_VX] = x[TWIN_VG] * VG_UNIT * cos(x[TWIN_BETA]);
	ret[TWIN_Z_R] = x[TWIN_R];
	ret[TWIN_Z_AY] = ((fx[0] + fx[1]) * sin(u->delta) + (fy[0] + fy[1]) * cos(u->delta) + fy[2] + fy[3]) /
	                 c->m + u->tilt;
}

/* ---- a generic UKF ------------------------------------------------------------- */

static void sigma_points(const struct twin *t, double pts[TWIN_NSIG][TWIN_NX], int *rc)
{
	double l[TWIN_NX * TWIN_NX];
	int i, j;

	*rc = chol(TWIN_NX, &t->p[0][0], l);
	if (*rc < 0)
		return;
	for (i = 0; i < TWIN_NX; i++)
		pts[0][i] = t->x[i];
	for (j = 0; j < TWIN_NX; j++)
		for (i = 0; i < TWIN_NX; i++) {
			pts[1 + j][i] = t->x[i] + t->gamma * l[i * TWIN_NX + j];
			pts[1 + TWIN_NX + j][i] = t->x[i] - t->gamma * l[i * TWIN_NX + j];
		}
}

static void clamp_mean(struct twin *t)
{
	int i;

	for (i = 0; i < TWIN_NX; i++)
		t->x[i] = clampd(t->x[i], t->lo[i], t->hi[i]);
}

static int twin_ukf_predict(struct twin *t, const struct twin_u *u)
{
	double pts[TWIN_NSIG][TWIN_NX], y[TWIN_NSIG][TWIN_NX], m[TWIN_NX];
	int i, j, k, rc;

	sigma_points(t, pts, &rc);
	if (rc < 0)
		return rc;
	for (k = 0; k < TWIN_NSIG; k++)
		process(t, u, pts[k], y[k]);
	for (i = 0; i < TWIN_NX; i++) {
		m[i] = 0.0;
		for (k = 0; k < TWIN_NSIG; k++)
			m[i] += t->wm[k] * y[k][i];
	}
	for (i = 0; i < TWIN_NX; i++)
		for (j = 0; j < TWIN_NX; j++) {
			double v = 0.0;

			for (k = 0; k < TWIN_NSIG; k++)
				v += t->wc[k] * (y[k][i] - m[i]) * (y[k][j] - m[j]);
			t->p[i][j] = v;
		}
	/* the process noise: a random walk, q^2 dt in scaled units */
	for (i = 0; i < TWIN_NX; i++) {
		double q = t->q_sd[i] / t->scale[i];

		t->p[i][i] += q * q * u->dt;
	}
	for (i = 0; i < TWIN_NX; i++)
		t->x[i] = m[i];
	clamp_mean(t);
	return 0;
}

/* The update with measurement z and noise r (diagonal); the states of hold
 * are consider states (Schmidt: their mean and block of P stay).  gate > 0:
 * -EAGAIN, nothing changed, when the NIS exceeds it. */
static int twin_ukf_update(struct twin *t, const struct twin_u *u, const double *z,
                      const double *r, unsigned hold, double gate, double *ret_nis)
{
	double pts[TWIN_NSIG][TWIN_NX], zs[TWIN_NSIG][TWIN_NZ], zm[TWIN_NZ];
	double s[TWIN_NZ * TWIN_NZ], ls[TWIN_NZ * TWIN_NZ], pxz[TWIN_NX][TWIN_NZ];
	double k[TWIN_NX][TWIN_NZ], nu[TWIN_NZ], y[TWIN_NZ], nis, pn[TWIN_NX][TWIN_NX];
	int a, b, i, j, n, rc;

	sigma_points(t, pts, &rc);
	if (rc < 0)
		return rc;
	for (n = 0; n < TWIN_NSIG; n++)
		measure(t, u, pts[n], zs[n]);
	for (a = 0; a < TWIN_NZ; a++) {
		zm[a] = 0.0;
		for (n = 0; n < TWIN_NSIG; n++)
			zm[a] += t->wm[n] * zs[n][a];
	}
	for (a = 0; a < TWIN_NZ; a++)
		for (b = 0; b < TWIN_NZ; b++) {
			double v = a == b ? r[a] : 0.0;

			for (n = 0; n < TWIN_NSIG; n++)
				v += t->wc[n] * (zs[n][a] - zm[a]) * (zs[n][b] - zm[b]);
			s[a * TWIN_NZ + b] = v;
		}
	for (i = 0; i < TWIN_NX; i++)
		for (a = 0; a < TWIN_NZ; a++) {
			double v = 0.0;

			for (n = 0; n < TWIN_NSIG; n++)
				v += t->wc[n] * (pts[n][i] - t->x[i]) * (zs[n][a] - zm[a]);
			pxz[i][a] = v;
		}
	rc = chol(TWIN_NZ, s, ls);
	if (rc < 0)
		return rc;
	for (a = 0; a < TWIN_NZ; a++)
		nu[a] = z[a] - zm[a];
	chol_solve(TWIN_NZ, ls, nu, y);
	nis = 0.0;
	for (a = 0; a < TWIN_NZ; a++)
		nis += nu[a] * y[a];
	*ret_nis = nis;
	if (gate > 0.0 && !(nis <= gate))
		return -EAGAIN;
	/* K = Pxz S^-1, a row at a time: S k_i' = pxz_i' */
	for (i = 0; i < TWIN_NX; i++)
		chol_solve(TWIN_NZ, ls, pxz[i], k[i]);
	for (i = 0; i < TWIN_NX; i++)
		for (j = 0; j < TWIN_NX; j++) {
			double v = 0.0;

			for (a = 0; a < TWIN_NZ; a++)
				v += k[i][a] * pxz[j][a];
			pn[i][j] = ((hold >> i) & 1u) && ((hold >> j) & 1u) ? t->p[i][j] : t->p[i][j] - v;
		}
	for (i = 0; i < TWIN_NX; i++)
		for (j = 0; j < TWIN_NX; j++)
			t->p[i][j] = 0.5 * (pn[i][j] + pn[j][i]);
	for (i = 0; i < TWIN_NX; i++) {
		if ((hold >> i) & 1u)
			continue;
		for (a = 0; a < TWIN_NZ; a++)
			t->x[i] += k[i][a] * nu[a];
	}
	clamp_mean(t);
	return 0;
}

/* ---- the lines that learn the sensor zeros -------------------------------------- */

static void line_init(struct twin_line *l, double a, double b, double sd_a, double sd_b, double q_a,
                      double q_b, double r_sd, double lo_a, double hi_a, double lo_b, double hi_b)
{
	memset(l, 0, sizeof(*l));
	l->th[0] = a;
	l->th[1] = b;
	l->p[0][0] = sd_a * sd_a;
	l->p[1][1] = sd_b * sd_b;
	l->q[0] = q_a * q_a;
	l->q[1] = q_b * q_b;
	l->r_var = r_sd * r_sd;
	l->lo[0] = lo_a;
	l->hi[0] = hi_a;
	l->lo[1] = lo_b;
	l->hi[1] = hi_b;
}

static double line_sd(const struct twin_line *l, int k)
{
	return sqrt(l->p[k][k]);
}

/* The random walk, each variance at most that of a value uniform over its
 * bounds, the correlation coefficient kept. */
static void line_predict(struct twin_line *l, double dt)
{
	double v[2];
	int k;

	for (k = 0; k < 2; k++) {
		double w = l->hi[k] - l->lo[k];

		v[k] = fmin(l->p[k][k] + l->q[k] * dt, w * w / 12.0);
	}
	if (l->p[0][0] > 0.0 && l->p[1][1] > 0.0)
		l->p[0][1] = l->p[1][0] = l->p[0][1] * sqrt(v[0] / l->p[0][0] * v[1] / l->p[1][1]);
	l->p[0][0] = v[0];
	l->p[1][1] = v[1];
}

/* A sample z at x standing for dt seconds, with extra variance; refused
 * beyond 5 sd. */
static void line_update(struct twin_line *l, double x, double z, double dt, double extra)
{
	double h[2] = { 1.0, x }, ph[2], s, nu, kk[2], pn[2][2];
	int i, j;

	for (i = 0; i < 2; i++)
		ph[i] = l->p[i][0] * h[0] + l->p[i][1] * h[1];
	s = h[0] * ph[0] + h[1] * ph[1] + l->r_var / dt + extra;
	nu = z - (l->th[0] + l->th[1] * x);
	if (nu * nu > 25.0 * s)
		return;
	for (i = 0; i < 2; i++)
		kk[i] = ph[i] / s;
	for (i = 0; i < 2; i++)
		for (j = 0; j < 2; j++)
			pn[i][j] = l->p[i][j] - kk[i] * ph[j];
	if (!(pn[0][0] > 0.0) || !(pn[1][1] > 0.0))
		return;
	for (i = 0; i < 2; i++)
		l->th[i] = clampd(l->th[i] + kk[i] * nu, l->lo[i], l->hi[i]);
	memcpy(l->p, pn, sizeof(pn));
	l->evidence_s += dt;
}

/* ---- mu's grid --------------------------------------------------------------------- */

struct twin_sample {
	double r[TWIN_GRID_N];
	double a[TWIN_GRID_N][TWIN_BIASES];
	double v;
};

/* The log marginal likelihood of one axle's sums (docs/model.md, "The
 * marginal likelihood"): -1/2 [S_rr - s' M^-1 s] - 1/2 log det(I + D F),
 * M = D^-1 + F, the biases of variance 0 left out. */
static double marginal(double srr, const double sra[TWIN_BIASES],
                       double saa[TWIN_BIASES][TWIN_BIASES], const double d[TWIN_BIASES],
                       int *rc)
{
	double m[TWIN_BIASES * TWIN_BIASES], l[TWIN_BIASES * TWIN_BIASES], s[TWIN_BIASES];
	double y[TWIN_BIASES], logdet = 0.0, q = srr;
	int idx[TWIN_BIASES], n = 0, i, j;

	for (i = 0; i < TWIN_BIASES; i++)
		if (d[i] > 0.0)
			idx[n++] = i;
	for (i = 0; i < n; i++) {
		s[i] = sra[idx[i]];
		for (j = 0; j < n; j++)
			m[i * n + j] = saa[idx[i]][idx[j]] + (i == j ? 1.0 / d[idx[i]] : 0.0);
		logdet += log(d[idx[i]]);
	}
	*rc = 0;
	if (n == 0)
		return -0.5 * q;
	*rc = chol(n, m, l);
	if (*rc < 0)
		return 0.0;
	chol_solve(n, l, s, y);
	for (i = 0; i < n; i++) {
		q -= s[i] * y[i];
		logdet += 2.0 * log(l[i * n + i]);
	}
	return -0.5 * (q + logdet);
}

/* The posterior with the samples smp taken in at weight w (NULL: none),
 * nothing below mu_lb but the top node; -EINVAL when it is not finite. */
static int grid_candidate(const struct twin_grid *g, const struct twin_sample *smp, double w,
                          double d[2][TWIN_BIASES], double mu_lb, double ret_p[TWIN_GRID_N],
                          double *ret_mean, double *ret_sd)
{
	double ll[TWIN_GRID_N], top = -INFINITY, sum = 0.0, mean = 0.0, var = 0.0;
	int i, a, j, k, rc;

	for (i = 0; i < TWIN_GRID_N; i++) {
		ll[i] = -INFINITY;
		if (g->mu[i] < mu_lb && i < TWIN_GRID_N - 1)
			continue;
		ll[i] = g->logp0[i];
		for (a = 0; a < 2; a++) {
			double srr = g->srr[a][i], sra[TWIN_BIASES], saa[TWIN_BIASES][TWIN_BIASES];

			for (j = 0; j < TWIN_BIASES; j++) {
				sra[j] = g->sra[a][i][j];
				for (k = 0; k < TWIN_BIASES; k++)
					saa[j][k] = g->saa[a][i][j][k];
			}
			if (smp) {
				double iv = w / smp[a].v, r = smp[a].r[i];

				srr += iv * r * r;
				for (j = 0; j < TWIN_BIASES; j++) {
					sra[j] += iv * r * smp[a].a[i][j];
					for (k = 0; k < TWIN_BIASES; k++)
						saa[j][k] += iv * smp[a].a[i][j] * smp[a].a[i][k];
				}
			}
			ll[i] += marginal(srr, sra, saa, d[a], &rc);
			if (rc < 0)
				return -EINVAL;
		}
		if (!isfinite(ll[i]))
			return -EINVAL;
		top = fmax(top, ll[i]);
	}
	for (i = 0; i < TWIN_GRID_N; i++) {
		ret_p[i] = exp(ll[i] - top);
		sum += ret_p[i];
	}
	for (i = 0; i < TWIN_GRID_N; i++) {
		ret_p[i] /= sum;
		mean += ret_p[i] * g->mu[i];
	}
	for (i = 0; i < TWIN_GRID_N; i++)
		var += ret_p[i] * (g->mu[i] - mean) * (g->mu[i] - mean);
	*ret_mean = mean;
	*ret_sd = sqrt(var);
	return 0;
}

static void grid_posterior(struct twin_grid *g, double d[2][TWIN_BIASES], double mu_lb)
{
	double p[TWIN_GRID_N], mean, sd;

	if (grid_candidate(g, NULL, 0.0, d, mu_lb, p, &mean, &sd) < 0)
		return;
	memcpy(g->p, p, sizeof(p));
	g->mean = mean;
	g->sd = sd;
}

static void grid_init(struct twin_grid *g, double mu_min, double mu_max, double mu0, double sd0)
{
	double none[2][TWIN_BIASES] = { { 0.0 } };
	int i;

	memset(g, 0, sizeof(*g));
	for (i = 0; i < TWIN_GRID_N; i++) {
		double d;

		g->mu[i] = mu_min + (mu_max - mu_min) * i / (TWIN_GRID_N - 1.0);
		d = (g->mu[i] - mu0) / sd0;
		g->logp0[i] = -0.5 * d * d;
	}
	grid_posterior(g, none, 0.0);
}

/* The evidence fades: every sum times keep. */
static void grid_decay(struct twin_grid *g, double keep)
{
	int a, i, j, k;

	for (a = 0; a < 2; a++)
		for (i = 0; i < TWIN_GRID_N; i++) {
			g->srr[a][i] *= keep;
			for (j = 0; j < TWIN_BIASES; j++) {
				g->sra[a][i][j] *= keep;
				for (k = 0; k < TWIN_BIASES; k++)
					g->saa[a][i][j][k] *= keep;
			}
		}
}

static void grid_take(struct twin_grid *g, const struct twin_sample *smp, double w)
{
	int a, i, j, k;

	for (a = 0; a < 2; a++)
		for (i = 0; i < TWIN_GRID_N; i++) {
			double iv = w / smp[a].v, r = smp[a].r[i];

			g->srr[a][i] += iv * r * r;
			for (j = 0; j < TWIN_BIASES; j++) {
				g->sra[a][i][j] += iv * r * smp[a].a[i][j];
				for (k = 0; k < TWIN_BIASES; k++)
					g->saa[a][i][j][k] += iv * smp[a].a[i][j] * smp[a].a[i][k];
			}
		}
}

static double grid_quantile(const struct twin_grid *g, double q)
{
	double c = 0.0;
	int i;

	for (i = 0; i < TWIN_GRID_N; i++) {
		c += g->p[i];
		if (c >= q)
			return g->mu[i];
	}
	return g->mu[TWIN_GRID_N - 1];
}

/* The biases' variances per axle: the stiffness scale's relative variance,
 * the shape's 0.4^2, the sideslip's (at least 0.005 rad squared). */
static void grid_bias_var(const struct twin *t, double d[2][TWIN_BIASES])
{
	d[0][0] = t->p[TWIN_KF][TWIN_KF] / (t->x[TWIN_KF] * t->x[TWIN_KF]);
	d[1][0] = t->p[TWIN_KR][TWIN_KR] / (t->x[TWIN_KR] * t->x[TWIN_KR]);
	d[0][1] = d[1][1] = 0.16;
	d[0][2] = d[1][2] = fmax(t->p[TWIN_BETA][TWIN_BETA], 0.005 * 0.005);
}

/* The tyre relaxes: y' = (V / sigma) (u - y).  Over the span T since the
 * last evidence, with u taken as a straight line from its old value to its
 * new one, the exact solution is
 *   y(T) = e^-a y(0) + (1 - e^-a) u(0) + (u(T) - u(0)) (1 - (1 - e^-a) / a),
 * a = V T / sigma.  The node's curve and its regressors go through it; after a
 * gap of more than 0.5 s they start again at the steady state. */
static double relax_one(double y0, double u0, double u1, double a)
{
	double e = exp(-a);
	double ramp = a > 1e-6 ? 1.0 - (1.0 - e) / a : a / 2.0; /* its limit for small a */

	return e * y0 + (1.0 - e) * u0 + (u1 - u0) * ramp;
}

static void grid_relax(struct twin *t, struct twin_sample *smp, double v)
{
	double dt = t->relax_elapsed_s, a = v * dt / t->car.relax_len;
	int axle, i, j, restart = !t->relax_have || dt > 0.5 || dt <= 0.0 || v <= 0.0;

	t->relax_elapsed_s = 0.0;
	t->relax_have = 1;
	for (axle = 0; axle < 2; axle++)
		for (i = 0; i < TWIN_GRID_N; i++) {
			double f = smp[axle].r[i];

			t->rel_f[axle][i] = restart ? f : relax_one(t->rel_f[axle][i], t->ss_f[axle][i], f, a);
			t->ss_f[axle][i] = f;
			for (j = 0; j < TWIN_BIASES; j++) {
				double x = smp[axle].a[i][j];

				t->rel_a[axle][i][j] = restart ? x : relax_one(t->rel_a[axle][i][j], t->ss_a[axle][i][j], x, a);
				t->ss_a[axle][i][j] = x;
				smp[axle].a[i][j] = t->rel_a[axle][i][j];
			}
		}
}

/* Each axle's estimated force against the curve at every node, relaxed as
 * the tyre relaxes, at the estimated slip; one period's evidence moves mu by
 * at most its sd. */
static void grid_evidence(struct twin *t, const struct twin_u *u, double elapsed, double mu_lb)
{
	const struct twin_car *c = &t->car;
	struct twin_grid *g = &t->grid;
	struct twin_sample smp[2];
	double fz[4], cs[4], fx[4], ta[4], d[2][TWIN_BIASES], w = fmin(elapsed / 0.5, 1.0);
	double p[TWIN_GRID_N], mean, sd;
	int axle, i, tries;

	wheel_inputs(c, u->ax, u->ay_body, fz, cs, fx);
	tan_slip(c, u->delta, t->x[TWIN_VG] * VG_UNIT, t->x[TWIN_BETA], t->x[TWIN_R], ta);
	for (axle = 0; axle < 2; axle++) {
		int s0 = TWIN_FY_FL + 2 * axle, s1 = s0 + 1;
		double sc = t->scale[s0], k = t->x[axle == 0 ? TWIN_KF : TWIN_KR];
		double f_est = (t->x[s0] + t->x[s1]) * sc;

		smp[axle].v = (t->p[s0][s0] + t->p[s1][s1] + 2.0 * t->p[s0][s1]) * sc * sc + 30.0 * 30.0 +
		              0.03 * 0.03 * f_est * f_est;
		for (i = 0; i < TWIN_GRID_N; i++) {
			double f = 0.0, slope = 0.0, fk = 0.0, fl = 0.0;
			int wh;

			for (wh = 2 * axle; wh < 2 * axle + 2; wh++) {
				double sl, e = fz[wh] > 0.0 ? ellipse(fx[wh], g->mu[i], fz[wh]) : 1.0;

				f += e * tyre_pure(c, k * cs[wh], ta[wh], g->mu[i], fz[wh], &sl);
				slope += e * sl;
				fk += e * sl * ta[wh];
				fl += k * cs[wh] * ta[wh];
			}
			smp[axle].r[i] = f; /* the curve for now: the residual once relaxed */
			smp[axle].a[i][0] = fk;
			smp[axle].a[i][1] = fl - f;
			smp[axle].a[i][2] = slope;
		}
	}
	grid_relax(t, smp, t->x[TWIN_VG] * VG_UNIT);
	for (axle = 0; axle < 2; axle++) {
		int s0 = TWIN_FY_FL + 2 * axle;
		double f_est = (t->x[s0] + t->x[s0 + 1]) * t->scale[s0];

		for (i = 0; i < TWIN_GRID_N; i++)
			smp[axle].r[i] = f_est - t->rel_f[axle][i];
	}
	grid_bias_var(t, d);
	for (tries = 0; tries < 8; tries++) {
		double move;

		if (grid_candidate(g, smp, w, d, mu_lb, p, &mean, &sd) < 0)
			return;
		move = fabs(mean - g->mean);
		if (move <= g->sd) {
			grid_take(g, smp, w);
			memcpy(g->p, p, sizeof(p));
			g->mean = mean;
			g->sd = sd;
			return;
		}
		w *= tries == 0 ? g->sd / move : 0.5;
	}
	grid_posterior(g, d, mu_lb);
}

/* mu into the UKF at the grid's mean and variance, capped so that the
 * lower sigma point stays above the friction in use less its margin; the
 * cross covariances keep their correlations. */
static void mu_to_ukf(struct twin *t)
{
	double lb = fmax(t->mu_used_mps2 / G - t->mu_used_margin, t->mu_min);
	double room = fmax((t->grid.mean - lb) / t->gamma, 0.0);
	double v_old = t->p[TWIN_MU][TWIN_MU];
	double v_new = fmax(fmin(t->grid.sd * t->grid.sd, room * room), 1e-8);
	int i;

	if (v_old > 0.0)
		for (i = 0; i < TWIN_NX; i++)
			if (i != TWIN_MU) {
				t->p[TWIN_MU][i] *= sqrt(v_new / v_old);
				t->p[i][TWIN_MU] *= sqrt(v_new / v_old);
			}
	t->p[TWIN_MU][TWIN_MU] = v_new;
	t->x[TWIN_MU] = t->grid.mean;
}

/* ---- set-up ------------------------------------------------------------------------- */

static int is_slow(int i)
{
	return i == TWIN_MU || i == TWIN_KF || i == TWIN_KR;
}

int twin_init(struct twin *t, const struct vehicle_params *veh, const struct observer_tuning *tun)
{
	struct twin_car *c = &t->car;
	double k_us, k_sd, k_hi, n = TWIN_NX;
	int i;

	if (vehicle_params_validate(veh, NULL) < 0 || observer_tuning_validate(tun, NULL) < 0)
		return -EINVAL;
	if (veh->tyre != VEHICLE_TYRE_ALGEBRAIC || !((double)veh->roll_freq_hz > 0.0) || tun->estimate_ay_gain)
		return -ENOTSUP;
	memset(t, 0, sizeof(*t));
	c->m = (double)veh->mass_kg;
	c->iz = (double)veh->yaw_inertia_kgm2;
	c->l1 = (double)veh->l1_m;
	c->l2 = (double)veh->l2_m;
	c->track = (double)veh->track_m;
	c->h = (double)veh->cg_height_m;
	c->ratio = (double)veh->steering_ratio;
	c->c0[0] = (double)veh->c_front_npr;
	c->c0[1] = (double)veh->c_rear_npr;
	c->c_load_sens = (double)veh->c_load_sens;
	c->relax_len = (double)veh->relax_len_m;
	c->shape_n = (double)veh->tyre_shape;
	c->drive = veh->drive;
	c->awd_front = (double)veh->awd_front_share;
	c->brake_front = (double)veh->brake_front_share;
	c->roll_front = (double)veh->roll_front_share;
	c->roll_grad = (double)veh->roll_gradient_rad_per_g;
	c->roll_freq_hz = (double)veh->roll_freq_hz;
	c->roll_damping = (double)veh->roll_damping;

	for (i = 0; i < TWIN_NX; i++) {
		t->p0_sd[i] = (double)tun->p0_sd[i];
		t->q_sd[i] = (double)tun->q_sd_per_sqrt_s[i];
	}
	for (i = 0; i < TWIN_NZ; i++)
		t->r_sd[i] = (double)tun->r_sd[i];
	t->mu_min = (double)tun->mu_min;
	t->mu_max = (double)tun->mu_max;
	t->x0_mu = (double)tun->x0_mu;
	t->c_min = (double)tun->c_scale_min;
	t->c_max = (double)tun->c_scale_max;
	t->v_min = (double)tun->v_min_mps;
	t->v_resume = (double)tun->v_resume_mps;
	t->dt_max = (double)tun->dt_max_s;
	t->lin_util_max = (double)tun->lin_util_max;
	t->mu_gate_nis = (double)tun->mu_gate_nis;
	t->mu_used_margin = (double)tun->mu_used_margin;
	t->learn = tun->learn;

	/* the scaled state, the sigma points' weights (Wan & van der Merwe) */
	for (i = 0; i < TWIN_NX; i++)
		t->scale[i] = 1.0;
	t->scale[TWIN_VG] = VG_UNIT;
	t->scale[TWIN_FY_FL] = t->scale[TWIN_FY_FR] = static_load(c, 0);
	t->scale[TWIN_FY_RL] = t->scale[TWIN_FY_RR] = static_load(c, 1);
	{
		double alpha = (double)tun->alpha, beta = (double)tun->beta, kappa = (double)tun->kappa;
		double lambda = alpha * alpha * (n + kappa) - n;

		t->gamma = sqrt(n + lambda);
		t->wm[0] = lambda / (n + lambda);
		t->wc[0] = t->wm[0] + 1.0 - alpha * alpha + beta;
		for (i = 1; i < TWIN_NSIG; i++)
			t->wm[i] = t->wc[i] = 0.5 / (n + lambda);
	}
	t->x[TWIN_VG] = t->v_resume / VG_UNIT;
	t->x[TWIN_MU] = t->x0_mu;
	t->x[TWIN_KF] = t->x[TWIN_KR] = 1.0;
	for (i = 0; i < TWIN_NX; i++) {
		double sd = t->p0_sd[i] / t->scale[i];

		t->p0[i][i] = t->p[i][i] = sd * sd;
	}
	t->lo[TWIN_VG] = 0.0;
	t->hi[TWIN_VG] = 120.0 / VG_UNIT;
	t->lo[TWIN_R] = -5.0;
	t->hi[TWIN_R] = 5.0;
	t->lo[TWIN_BETA] = -0.5;
	t->hi[TWIN_BETA] = 0.5;
	t->lo[TWIN_MU] = t->mu_min;
	t->hi[TWIN_MU] = t->mu_max;
	t->lo[TWIN_KF] = t->lo[TWIN_KR] = t->c_min;
	t->hi[TWIN_KF] = t->hi[TWIN_KR] = t->c_max;
	for (i = TWIN_FY_FL; i <= TWIN_FY_RR; i++) {
		t->lo[i] = -3.0;
		t->hi[i] = 3.0;
	}
	t->low_speed = 1;

	/* the zero lines: docs/model.md's table "The three lines" */
	{
		double l = c->l1 + c->l2;

		k_us = c->ratio * c->m / l * (c->l2 / (2.0 * c->c0[0]) - c->l1 / (2.0 * c->c0[1]));
		k_sd = 0.5 * fabs(k_us) + c->ratio * 1e-3;
		k_hi = 3.0 * fabs(k_us) + c->ratio * 5e-3;
	}
	line_init(&t->yaw_line, 0.0, 0.0, (double)tun->zero_sd[OBS_ZERO_YAW_RATE], 0.003,
	          (double)tun->zero_q_sd_per_sqrt_s[OBS_ZERO_YAW_RATE], 1e-5, 0.003, -0.1, 0.1, -0.02, 0.02);
	line_init(&t->steer_line, 0.0, k_us, (double)tun->zero_sd[OBS_ZERO_STEER], k_sd,
	          (double)tun->zero_q_sd_per_sqrt_s[OBS_ZERO_STEER], 1e-4 * c->ratio, 0.01, -0.3, 0.3,
	          -k_hi, k_hi);
	line_init(&t->ay_line, 0.0, 1.0 + c->roll_grad, (double)tun->zero_sd[OBS_ZERO_AY],
	          (double)tun->zero_sd[OBS_ZERO_AY_GAIN], (double)tun->zero_q_sd_per_sqrt_s[OBS_ZERO_AY],
	          (double)tun->zero_q_sd_per_sqrt_s[OBS_ZERO_AY_GAIN], 0.1, -1.5, 1.5, 1.0, 1.5);
	grid_init(&t->grid, t->mu_min, t->mu_max, t->x0_mu, t->p0_sd[TWIN_MU]);
	return 0;
}

/* ---- the step ----------------------------------------------------------------------- */

/* The accelerometer's roll tilt g phi: phi'' + 2 z w phi' + w^2 (1 + rho) phi
 * = w^2 rho ay / g, by the trapezoidal rule with ay linear over the step;
 * the first ay starts it at its steady roll. */
static double roll_step(struct twin *t, double rho, double ay, double dt)
{
	const struct twin_car *c = &t->car;
	double w = 2.0 * 3.14159265358979323846 * c->roll_freq_hz, h = 0.5 * dt;
	/* x' = A x + B ay, A = [0 1; -w^2 (1 + rho)  -2 z w], B = [0; w^2 rho / g] */
	double a10 = -w * w * (1.0 + rho), a11 = -2.0 * c->roll_damping * w, b1 = w * w * rho / G;
	double r0, r1, m00, m01, m10, m11, det;

	if (!t->roll_primed) {
		t->roll_primed = 1;
		t->roll_phi = rho * ay / ((1.0 + rho) * G);
		t->roll_rate = 0.0;
		t->roll_ay_prev = ay;
		return G * t->roll_phi;
	}
	/* (I - h A) x' = (I + h A) x + h B (ay_prev + ay) */
	r0 = t->roll_phi + h * t->roll_rate;
	r1 = t->roll_rate + h * (a10 * t->roll_phi + a11 * t->roll_rate) + h * b1 * (t->roll_ay_prev + ay);
	m00 = 1.0;
	m01 = -h;
	m10 = -h * a10;
	m11 = 1.0 - h * a11;
	det = m00 * m11 - m01 * m10;
	t->roll_phi = (r0 * m11 - m01 * r1) / det;
	t->roll_rate = (m00 * r1 - m10 * r0) / det;
	t->roll_ay_prev = ay;
	return G * t->roll_phi;
}

/* The speed of the CG along its axis from the four wheels: each moved to the
 * CG, then the mean of the two fastest braking, of the undriven axle
 * driving (AWD: the two slowest), else the median. */
static double vx_from_wheels(const struct twin *t, const double wheel[4], double delta, double r,
                             double beta, double ax)
{
	const struct twin_car *c = &t->car;
	double v[4], tmp, sum = 0.0;
	int axle[4], i, j, k = 0, undriven;

	for (i = 0; i < 4; i++) {
		if (i < VEHICLE_WHEEL_RL)
			v[i] = (wheel[i] - (wheel[i] * beta + c->l1 * r) * sin(delta)) / cos(delta);
		else
			v[i] = wheel[i];
		v[i] += (i == VEHICLE_WHEEL_FL || i == VEHICLE_WHEEL_RL ? 0.5 : -0.5) * c->track * r;
		axle[i] = i < VEHICLE_WHEEL_RL ? 0 : 1;
	}
	for (i = 0; i < 4; i++)
		for (j = i + 1; j < 4; j++)
			if (v[j] < v[i]) {
				int ta = axle[i];

				tmp = v[i];
				v[i] = v[j];
				v[j] = tmp;
				axle[i] = axle[j];
				axle[j] = ta;
			}
	if (ax < -0.3)
		return 0.5 * (v[2] + v[3]);
	if (ax > 0.3) {
		undriven = c->drive == VEHICLE_DRIVE_FWD ? 1 : c->drive == VEHICLE_DRIVE_RWD ? 0 : -1;
		if (undriven < 0)
			return 0.5 * (v[0] + v[1]);
		for (i = 0; i < 4; i++)
			if (axle[i] == undriven) {
				sum += v[i];
				k++;
			}
		return sum / k;
	}
	return 0.5 * (v[1] + v[2]);
}

/* The kinematic state at speed v (docs/model.md, "Low-speed hold"): P back
 * to P0 but for the slow states' block. */
static void set_kinematic(struct twin *t, double v, double r, double ay, double delta)
{
	const struct twin_car *c = &t->car;
	double l = c->l1 + c->l2, may = c->m * ay / (1.0 + c->roll_grad);
	double ff = 0.5 * may * c->l2 / l / cos(delta), fr = 0.5 * may * c->l1 / l;
	int i, j;

	t->x[TWIN_VG] = v / VG_UNIT;
	t->x[TWIN_R] = r;
	t->x[TWIN_BETA] = atan(c->l2 * tan(delta) / l);
	t->x[TWIN_FY_FL] = t->x[TWIN_FY_FR] = ff / t->scale[TWIN_FY_FL];
	t->x[TWIN_FY_RL] = t->x[TWIN_FY_RR] = fr / t->scale[TWIN_FY_RL];
	clamp_mean(t);
	for (i = 0; i < TWIN_NX; i++)
		for (j = 0; j < TWIN_NX; j++)
			if (!is_slow(i) || !is_slow(j))
				t->p[i][j] = is_slow(i) || is_slow(j) ? 0.0 : t->p0[i][j];
}

static int in_range(double v, double lo, double hi)
{
	return isfinite(v) && v >= lo && v <= hi;
}

int twin_step(struct twin *t, const struct observer_sample *in, struct twin_output *ret)
{
	const struct twin_car *c = &t->car;
	double dt = (double)in->dt_s, wheel[4];
	double ax = (double)in->ax_mps2, ay_read = (double)in->ay_mps2;
	double yaw_read = (double)in->yaw_rate_rps, sw_read = (double)in->steer_wheel_rad;
	double ay, yaw, steer, vx, ayb, mu_low, sd_b, z[TWIN_NZ], r[TWIN_NZ], nis = 0.0;
	struct twin_u u;
	unsigned hold;
	int w, rc, learning = 0, gated = 0, updated = 0;

	/* the nominal path only: every input there and in range */
	if (!in_range(dt, 1e-9, t->dt_max) || !in->steer_valid || !in->yaw_rate_valid || !in->ax_valid ||
	    !in->ay_valid || !in_range(sw_read, -20.0, 20.0) || !in_range(yaw_read, -5.0, 5.0) ||
	    !in_range(ax, -40.0, 40.0) || !in_range(ay_read, -40.0, 40.0))
		return -EINVAL;
	for (w = 0; w < 4; w++) {
		wheel[w] = (double)in->wheel_mps[w];
		if (!in->wheel_valid[w] || !in_range(wheel[w], -1.0, 120.0))
			return -EINVAL;
	}

	/* the readings less their learned zeros; the roll with the learned gain */
	ay = ay_read - t->ay_line.th[0];
	yaw = yaw_read - t->yaw_line.th[0];
	steer = sw_read - t->steer_line.th[0];
	t->tilt = roll_step(t, fmax(t->ay_line.th[1] - 1.0, 0.0), ay, dt);
	u.delta = steer / c->ratio;
	u.ax = ax;
	u.ay_body = ay - t->tilt;
	u.tilt = t->tilt;
	u.v_relax = fmax(t->x[TWIN_VG] * VG_UNIT, 0.0);
	u.dt = dt;
	vx = vx_from_wheels(t, wheel, u.delta, yaw, t->x[TWIN_BETA], ax);

	/* the friction in use, its recent peak, the steadiness of the turn and
	 * the lowest plausible grip */
	ayb = ay - t->tilt;
	t->mu_used_mps2 += dt / (0.1 + dt) * (sqrt(ax * ax + ayb * ayb) - t->mu_used_mps2);
	t->mu_peak -= t->mu_peak * dt / 20.0;
	t->mu_peak = fmax(t->mu_peak, t->mu_used_mps2 / G);
	{
		double k = dt / (0.5 + dt), pa = t->ay_lp, pr = t->yaw_lp, ps = t->steer_lp;

		t->ay_lp += k * (ayb - t->ay_lp);
		t->ay_rate += k * ((t->ay_lp - pa) / dt - t->ay_rate);
		t->yaw_lp += k * (yaw - t->yaw_lp);
		t->yaw_acc += k * ((t->yaw_lp - pr) / dt - t->yaw_acc);
		t->steer_lp += k * (steer - t->steer_lp);
		t->steer_rate += k * ((t->steer_lp - ps) / dt - t->steer_rate);
		if (fabs(t->ay_rate) < 0.3 && fabs(t->yaw_acc) < 0.02 && fabs(t->steer_rate) < 0.05 &&
		    fabs(ayb - t->ay_lp) < 0.5 && fabs(yaw - t->yaw_lp) < 0.02 && fabs(steer - t->steer_lp) < 0.02)
			t->steady_s += dt;
		else
			t->steady_s = 0.0;
	}
	mu_low = fmax(fmax(grid_quantile(&t->grid, 0.05), t->mu_peak), t->mu_min);

	/* the sensor zeros (docs/model.md, "The three lines") */
	if (t->learn) {
		double b_r = t->yaw_line.th[0], yaw_c = yaw_read - b_r;
		int standing = 1;

		sd_b = line_sd(&t->yaw_line, 0);
		line_predict(&t->yaw_line, dt);
		line_predict(&t->steer_line, dt);
		line_predict(&t->ay_line, dt);
		for (w = 0; w < 4; w++)
			standing = standing && fabs(wheel[w]) < 0.05;
		if (standing)
			line_update(&t->yaw_line, 0.0, yaw_read, dt, 0.0);
		else if (!t->low_speed && vx > 8.0 && fabs(ax) < 0.5 && fabs(yaw_read) < 0.15 &&
		         fabs(ay_read) < 1.0)
			line_update(&t->yaw_line, vx,
			            yaw_read - (wheel[VEHICLE_WHEEL_RR] - wheel[VEHICLE_WHEEL_RL]) / c->track, dt, 0.0);
		if (!t->low_speed && vx >= 8.0 && t->steady_s >= 1.0 && fabs(ax) <= 2.0 && sd_b <= 0.006) {
			double l = c->l1 + c->l2, e, ay_body, g_sd = t->ay_line.th[1] * vx * sd_b;

			line_update(&t->ay_line, vx * yaw_c, ay_read, dt, g_sd * g_sd);
			ay_body = (ay_read - t->ay_line.th[0]) / t->ay_line.th[1];
			e = c->ratio * l * sd_b / vx;
			if (fabs(ay_body) < t->lin_util_max * mu_low * G)
				line_update(&t->steer_line, ay_body, sw_read - c->ratio * l * yaw_c / vx, dt, e * e);
		}
	}

	/* the low-speed hold, with hysteresis */
	if (!t->low_speed && vx < t->v_min)
		t->low_speed = 1;
	if (t->low_speed) {
		if (vx <= t->v_resume) {
			t->grid_elapsed_s += dt;
			t->relax_elapsed_s += dt;
			t->grid_steps++;
			grid_decay(&t->grid, 1.0 - dt / (2.0 + dt));
			mu_to_ukf(t);
			set_kinematic(t, fmax(vx, 0.0), yaw, ay, u.delta);
			goto out;
		}
		set_kinematic(t, vx, yaw, ay, u.delta);
		t->low_speed = 0;
	}

	/* predict: time passes for mu's evidence, mu enters at the grid's mean
	 * and variance; the slow states' means stay as they were */
	t->grid_elapsed_s += dt;
	t->relax_elapsed_s += dt;
	t->grid_steps++;
	grid_decay(&t->grid, 1.0 - dt / (2.0 + dt));
	mu_to_ukf(t);
	{
		double slow[TWIN_NX];

		memcpy(slow, t->x, sizeof(slow));
		rc = twin_ukf_predict(t, &u);
		if (rc < 0)
			return rc;
		t->x[TWIN_MU] = slow[TWIN_MU];
		t->x[TWIN_KF] = slow[TWIN_KF];
		t->x[TWIN_KR] = slow[TWIN_KR];
	}

	/* update: the zeros' uncertainty in R; the stiffness learned only with
	 * every tyre surely linear, not in a steady turn and the zeros known;
	 * an outlier by the NIS gate is taken by the fast states only */
	z[TWIN_Z_VX] = vx;
	z[TWIN_Z_R] = yaw;
	z[TWIN_Z_AY] = ay;
	{
		double sd_a = line_sd(&t->ay_line, 0), sd_g = line_sd(&t->ay_line, 1) * ayb;
		double sd_y = line_sd(&t->yaw_line, 0);

		r[TWIN_Z_VX] = t->r_sd[TWIN_Z_VX] * t->r_sd[TWIN_Z_VX];
		r[TWIN_Z_R] = t->r_sd[TWIN_Z_R] * t->r_sd[TWIN_Z_R] + sd_y * sd_y;
		r[TWIN_Z_AY] = t->r_sd[TWIN_Z_AY] * t->r_sd[TWIN_Z_AY] + sd_a * sd_a + sd_g * sd_g;
	}
	learning = t->learn && vx > 8.0 && t->steady_s < 1.0 && line_sd(&t->yaw_line, 0) <= 0.006 &&
	           line_sd(&t->steer_line, 0) <= 0.02;
	{
		double fz[4], cs[4], fx[4];

		wheel_inputs(c, u.ax, u.ay_body, fz, cs, fx);
		for (w = 0; w < 4 && learning; w++)
			if (fabs(t->x[TWIN_FY_FL + w] * t->scale[TWIN_FY_FL + w]) > t->lin_util_max * mu_low * fz[w])
				learning = 0;
	}
	hold = (1u << TWIN_MU) | (learning ? 0u : (1u << TWIN_KF) | (1u << TWIN_KR));
	rc = twin_ukf_update(t, &u, z, r, hold, t->mu_gate_nis, &nis);
	if (rc == -EAGAIN) {
		gated = 1;
		rc = twin_ukf_update(t, &u, z, r, (1u << TWIN_MU) | (1u << TWIN_KF) | (1u << TWIN_KR), 0.0, &nis);
	}
	if (rc < 0 && rc != -EDOM)
		return rc;
	updated = rc == 0;

	/* mu's grid: every fifth step, the tyres' evidence unless an outlier
	 * came in since */
	if (gated)
		t->grid_gated = 1;
	if (updated && t->grid_steps >= 5) {
		double floor = t->mu_used_mps2 / G - t->mu_used_margin;

		if (!t->grid_gated) {
			grid_evidence(t, &u, t->grid_elapsed_s, floor);
		} else {
			double d[2][TWIN_BIASES];

			grid_bias_var(t, d);
			grid_posterior(&t->grid, d, floor);
		}
		t->grid_elapsed_s = 0.0;
		t->grid_steps = 0;
		t->grid_gated = 0;
	}
	t->x[TWIN_MU] = t->grid.mean;
out:
	ret->vg_mps = t->x[TWIN_VG] * VG_UNIT;
	ret->yaw_rate_rps = t->x[TWIN_R];
	ret->beta_rad = t->x[TWIN_BETA];
	for (w = 0; w < 4; w++)
		ret->fy_n[w] = t->x[TWIN_FY_FL + w] * t->scale[TWIN_FY_FL + w];
	ret->mu = t->grid.mean;
	ret->mu_sd = t->grid.sd;
	ret->c_front = t->x[TWIN_KF];
	ret->c_rear = t->x[TWIN_KR];
	ret->nis = nis;
	ret->updated = updated;
	ret->gated = gated;
	ret->learning = learning && updated && !gated;
	ret->low_speed = t->low_speed;
	return 0;
}
