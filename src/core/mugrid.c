/* The friction coefficient's grid posterior (mugrid.h). */
#include "gripd/mugrid.h"

#include <assert.h>
#include <errno.h>
#include <stdint.h>
#include <string.h>

/* exp and log without libm: the same bits on every machine (libm picks its
 * code by the processor, and a grid decision - the cap's halving - can turn
 * a last-bit difference into another path; the HIL bench compares gripd
 * live in a guest with gripd offline on the host).  frexp and ldexp are
 * exact; for normal numbers they are done here on the exponent bits, which
 * gives the same results without a call. */

#ifdef GRIPD_REAL_FLOAT
typedef uint32_t grid_bits;
#define GRID_MANT_BITS 23
#define GRID_EXP_MASK 0xffu
#define GRID_EXP_BIAS 127
#else
typedef uint64_t grid_bits;
#define GRID_MANT_BITS 52
#define GRID_EXP_MASK 0x7ffu
#define GRID_EXP_BIAS 1023
#endif
_Static_assert(sizeof(grid_bits) == sizeof(gd_real), "gd_real is an IEEE binary32 or binary64");

/* frexp: x = m 2^e with m in [1/2, 1). */
static gd_real grid_frexp(gd_real x, int *ret_e)
{
	grid_bits b;
	unsigned field;

	memcpy(&b, &x, sizeof(b));
	field = (unsigned)(b >> GRID_MANT_BITS) & GRID_EXP_MASK;
	if (field == 0 || field == GRID_EXP_MASK)
		return GD_FREXP(x, ret_e); /* zero, subnormal, inf, NaN */
	*ret_e = (int)field - (GRID_EXP_BIAS - 1);
	b = (b & ~((grid_bits)GRID_EXP_MASK << GRID_MANT_BITS)) |
	    ((grid_bits)(GRID_EXP_BIAS - 1) << GRID_MANT_BITS);
	memcpy(&x, &b, sizeof(x));
	return x;
}

/* ldexp: x 2^k.  For 2^k a normal number the product is the correctly
 * rounded x 2^k, which is ldexp's result. */
static gd_real grid_ldexp(gd_real x, int k)
{
	grid_bits b;
	gd_real p;

	if (k < 1 - GRID_EXP_BIAS || k > GRID_EXP_BIAS)
		return GD_LDEXP(x, k);
	b = (grid_bits)(k + GRID_EXP_BIAS) << GRID_MANT_BITS;
	memcpy(&p, &b, sizeof(p));
	return x * p;
}
static gd_real grid_exp(gd_real x)
{
	/* x = k ln2 + r, |r| <= ln2 / 2; e^r by its Taylor series to r^13
	 * (truncation below 2e-17 relative) */
	const gd_real ln2 = GD_R(0.69314718055994530942);
	gd_real kf = GD_FLOOR(x / ln2 + GD_R(0.5));
	gd_real r = x - kf * ln2, t = GD_R(1.0);
	int n;

	for (n = 13; n >= 1; n--)
		t = GD_R(1.0) + t * r / (gd_real)n;
	return grid_ldexp(t, (int)kf);
}

static gd_real grid_log(gd_real x)
{
	/* x = m 2^e with m in [sqrt(1/2), sqrt(2)); log m = 2 atanh(s),
	 * s = (m - 1) / (m + 1), |s| <= 0.172, by its series to s^21 */
	const gd_real ln2 = GD_R(0.69314718055994530942);
	int e;
	gd_real m = grid_frexp(x, &e), s, s2, t = GD_R(0.0);
	int n;

	if (m < GD_R(0.70710678118654752440)) {
		m *= GD_R(2.0);
		e--;
	}
	s = (m - GD_R(1.0)) / (m + GD_R(1.0));
	s2 = s * s;
	for (n = 21; n >= 1; n -= 2)
		t = GD_R(1.0) / (gd_real)n + s2 * t;
	return GD_R(2.0) * s * t + (gd_real)e * ln2;
}

static void moments(struct mugrid *g)
{
	gd_real m = GD_R(0.0), v = GD_R(0.0);
	int i;

	for (i = 0; i < MUGRID_N; i++)
		m += g->p[i] * g->mu[i];
	for (i = 0; i < MUGRID_N; i++) {
		gd_real d = g->mu[i] - m;

		v += g->p[i] * d * d;
	}
	g->mean = m;
	g->sd = GD_SQRT(v);
}

int mugrid_init(struct mugrid *g, gd_real mu_min, gd_real mu_max, gd_real mu0, gd_real sd0)
{
	static const gd_real none[MUGRID_AXLES][MUGRID_BIASES];
	int i, rc;

	assert(g);
	if (!isfinite(mu_min) || !isfinite(mu_max) || !isfinite(mu0) || !isfinite(sd0) ||
	    !(mu_min > GD_R(0.0)) || !(mu_max > mu_min) || !(sd0 > GD_R(0.0)))
		return -EINVAL;
	memset(g, 0, sizeof(*g));
	for (i = 0; i < MUGRID_N; i++) {
		gd_real d;

		g->mu[i] = mu_min + (mu_max - mu_min) * (gd_real)i / (gd_real)(MUGRID_N - 1);
		g->inv_mu[i] = GD_R(1.0) / g->mu[i];
		d = (g->mu[i] - mu0) / sd0;
		g->logp0[i] = GD_R(-0.5) * d * d;
	}
	rc = mugrid_posterior(g, none, GD_R(0.0));
	assert(rc == 0);
	(void)rc;
	return 0;
}

void mugrid_reset(struct mugrid *g)
{
	static const gd_real none[MUGRID_AXLES][MUGRID_BIASES];

	memset(g->s_rr, 0, sizeof(g->s_rr));
	memset(g->s_ra, 0, sizeof(g->s_ra));
	memset(g->s_aa, 0, sizeof(g->s_aa));
	(void)mugrid_posterior(g, none, GD_R(0.0));
}

void mugrid_decay(struct mugrid *g, gd_real keep)
{
	int a, i, k;

	for (a = 0; a < MUGRID_AXLES; a++)
		for (i = 0; i < MUGRID_N; i++) {
			g->s_rr[a][i] *= keep;
			for (k = 0; k < MUGRID_BIASES; k++)
				g->s_ra[a][i][k] *= keep;
			for (k = 0; k < MUGRID_BIASES * (MUGRID_BIASES + 1) / 2; k++)
				g->s_aa[a][i][k] *= keep;
		}
}

/* index of (j, k), k <= j, in a packed lower triangle */
#define TRI(j, k) ((j) * ((j) + 1) / 2 + (k))

void mugrid_add(struct mugrid *g, int axle, const gd_real r[MUGRID_N],
                const gd_real a[MUGRID_N][MUGRID_BIASES], gd_real v, gd_real w)
{
	gd_real iv = w / v;
	int i, j, k;

	assert(axle >= 0 && axle < MUGRID_AXLES && v > GD_R(0.0));
	for (i = 0; i < MUGRID_N; i++) {
		g->s_rr[axle][i] += iv * r[i] * r[i];
		for (j = 0; j < MUGRID_BIASES; j++) {
			g->s_ra[axle][i][j] += iv * r[i] * a[i][j];
			for (k = 0; k <= j; k++)
				g->s_aa[axle][i][TRI(j, k)] += iv * a[i][j] * a[i][k];
		}
	}
}

/* With r = A b + e over the samples, b ~ N(0, D) shared by all of them and
 * e white, F = A' V^-1 A and s = A' V^-1 r: the marginal log-likelihood is
 * -1/2 [S_rr - s' M^-1 s] - 1/2 log det(I + D F), M = D^-1 + F, and
 * det(I + D F) = det(D) det(M).  The biases with a zero variance are left
 * out.  M is factored (Cholesky, n <= MUGRID_BIASES); -EDOM if it fails. */
static int marginal(const gd_real *sa, const gd_real *saa, gd_real srr, const gd_real *d,
                    gd_real *ret_ll)
{
	gd_real l[MUGRID_BIASES][MUGRID_BIASES], y[MUGRID_BIASES];
	int idx[MUGRID_BIASES], n = 0, j, k, m;
	gd_real q = srr, logdet = GD_R(0.0);

	for (j = 0; j < MUGRID_BIASES; j++)
		if (d[j] > GD_R(0.0))
			idx[n++] = j;
	for (j = 0; j < n; j++) {
		for (k = 0; k <= j; k++) {
			gd_real v = saa[TRI(idx[j], idx[k])];

			if (j == k)
				v += GD_R(1.0) / d[idx[j]];
			for (m = 0; m < k; m++)
				v -= l[j][m] * l[k][m];
			if (j == k) {
				if (!(v > GD_R(0.0)))
					return -EDOM;
				l[j][j] = GD_SQRT(v);
				logdet += GD_R(2.0) * grid_log(l[j][j]) + grid_log(d[idx[j]]);
			} else {
				l[j][k] = v / l[k][k];
			}
		}
	}
	for (j = 0; j < n; j++) {
		gd_real v = sa[idx[j]];

		for (m = 0; m < j; m++)
			v -= l[j][m] * y[m];
		y[j] = v / l[j][j];
		q -= y[j] * y[j];
	}
	*ret_ll = GD_R(-0.5) * (q + logdet);
	return 0;
}

int mugrid_posterior(struct mugrid *g, const gd_real bias_var[MUGRID_AXLES][MUGRID_BIASES],
                     gd_real mu_lb)
{
	gd_real ll[MUGRID_N], top = -GD_REAL_MAX, sum = GD_R(0.0);
	int a, i, k;

	for (a = 0; a < MUGRID_AXLES; a++)
		for (k = 0; k < MUGRID_BIASES; k++)
			if (!(bias_var[a][k] >= GD_R(0.0)) || !isfinite(bias_var[a][k]))
				return -EINVAL;
	for (i = 0; i < MUGRID_N; i++) {
		gd_real l = g->logp0[i];

		for (a = 0; a < MUGRID_AXLES; a++) {
			gd_real la;

			if (marginal(g->s_ra[a][i], g->s_aa[a][i], g->s_rr[a][i], bias_var[a], &la) < 0)
				return -EINVAL;
			l += la;
		}
		if (!isfinite(l))
			return -EINVAL;
		ll[i] = l;
		if (g->mu[i] >= mu_lb || i == MUGRID_N - 1)
			if (l > top)
				top = l;
	}
	for (i = 0; i < MUGRID_N; i++) {
		gd_real d = ll[i] - top;

		/* below the friction in use, none (the top node stays possible) */
		if (g->mu[i] < mu_lb && i < MUGRID_N - 1)
			g->p[i] = GD_R(0.0);
		else
			g->p[i] = d > GD_R(-60.0) ? grid_exp(d) : GD_R(0.0);
		sum += g->p[i];
	}
	for (i = 0; i < MUGRID_N; i++)
		g->p[i] /= sum;
	moments(g);
	return 0;
}

gd_real mugrid_quantile(const struct mugrid *g, gd_real q)
{
	gd_real c = GD_R(0.0);
	int i;

	assert(q > GD_R(0.0) && q < GD_R(1.0));
	for (i = 0; i < MUGRID_N; i++) {
		c += g->p[i];
		if (c >= q)
			return g->mu[i];
	}
	return g->mu[MUGRID_N - 1];
}
