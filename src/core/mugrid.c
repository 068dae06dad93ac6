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
/* e^x for |x| <= 700 (the grid's x lies in (-60, 0]). */
static gd_real grid_exp(gd_real x)
{
	/* x = k ln2 + r, |r| <= ln2 / 2; e^r by its Taylor series to r^13
	 * (truncation below 2e-17 relative) */
	const gd_real ln2 = GD_R(0.69314718055994530942);
	gd_real y = x / ln2 + GD_R(0.5), kf, r, t = GD_R(1.0);
	int k, n;

	assert(x >= GD_R(-700.0) && x <= GD_R(700.0));
	/* floor(y) without a call */
	k = (int)y;
	if ((gd_real)k > y)
		k--;
	kf = (gd_real)k;
	r = x - kf * ln2;
	for (n = 13; n >= 1; n--)
		t = GD_R(1.0) + t * r / (gd_real)n;
	return grid_ldexp(t, k);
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

/* log(a b) for a, b > 0 normal, without forming a b (which could leave
 * the range of a float): the mantissas' product and the exponents' sum. */
static gd_real grid_log2(gd_real a, gd_real b)
{
	const gd_real ln2 = GD_R(0.69314718055994530942);
	int ea, eb, e;
	gd_real m = grid_frexp(a, &ea) * grid_frexp(b, &eb), s, s2, t = GD_R(0.0);
	int n;

	/* m in [1/4, 1): into [sqrt(1/2), sqrt(2)) */
	e = ea + eb;
	while (m < GD_R(0.70710678118654752440)) {
		m *= GD_R(2.0);
		e--;
	}
	s = (m - GD_R(1.0)) / (m + GD_R(1.0));
	s2 = s * s;
	for (n = 21; n >= 1; n -= 2)
		t = GD_R(1.0) / (gd_real)n + s2 * t;
	return GD_R(2.0) * s * t + (gd_real)e * ln2;
}

static void moments(const gd_real p[MUGRID_N], const gd_real mu[MUGRID_N], gd_real *ret_mean,
                    gd_real *ret_sd)
{
	gd_real m = GD_R(0.0), v = GD_R(0.0);
	int i;

	for (i = 0; i < MUGRID_N; i++)
		m += p[i] * mu[i];
	for (i = 0; i < MUGRID_N; i++) {
		gd_real d = mu[i] - m;

		v += p[i] * d * d;
	}
	*ret_mean = m;
	*ret_sd = GD_SQRT(v);
}

static void zero_sums(struct mugrid *g)
{
	memset(g->s_rr, 0, sizeof(g->s_rr));
	memset(g->s_ra, 0, sizeof(g->s_ra));
	memset(g->s_aa, 0, sizeof(g->s_aa));
	g->fade = GD_R(1.0);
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
	g->fade = GD_R(1.0);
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

	zero_sums(g);
	(void)mugrid_posterior(g, none, GD_R(0.0));
}

#define MUGRID_FADE_MIN GD_R(1e-30) /* evidence this faded is gone (e^-69) */

void mugrid_decay(struct mugrid *g, gd_real keep)
{
	g->fade *= keep;
	if (g->fade < MUGRID_FADE_MIN)
		zero_sums(g);
}

/* index of (j, k), k <= j, in a packed lower triangle */
#define TRI(j, k) ((j) * ((j) + 1) / 2 + (k))
#define MUGRID_TRI (MUGRID_BIASES * (MUGRID_BIASES + 1) / 2)

void mugrid_take(struct mugrid *g, const struct mugrid_post *post)
{
	/* a candidate of this grid as it is: no forgetting since */
	assert(post->fade == g->fade);
	memcpy(g->s_rr, post->s_rr, sizeof(g->s_rr));
	memcpy(g->s_ra, post->s_ra, sizeof(g->s_ra));
	memcpy(g->s_aa, post->s_aa, sizeof(g->s_aa));
	g->fade = GD_R(1.0);
	memcpy(g->p, post->p, sizeof(g->p));
	g->mean = post->mean;
	g->sd = post->sd;
}

/* The biases with a variance above zero (the others are left out), their
 * indices and inverse variances; and log det D. */
struct active {
	int n, idx[MUGRID_BIASES];
	gd_real inv_d[MUGRID_BIASES];
	gd_real log_det_d;
};

static void active_biases(const gd_real d[MUGRID_BIASES], struct active *ret)
{
	gd_real det = GD_R(1.0);
	int j;

	ret->n = 0;
	for (j = 0; j < MUGRID_BIASES; j++)
		if (d[j] > GD_R(0.0)) {
			ret->idx[ret->n] = j;
			ret->inv_d[ret->n++] = GD_R(1.0) / d[j];
			det *= d[j];
		}
	ret->log_det_d = ret->n ? grid_log(det) : GD_R(0.0);
}

/* marginal for all three biases active: the same operations in the same
 * order as the general loop below, without its index arithmetic (the grid's
 * commonest case, 96 times per evidence). */
static int marginal3(const gd_real *sa, const gd_real *saa, gd_real srr, const struct active *act,
                     gd_real *ret_q, gd_real *ret_det)
{
	gd_real l00, l10, l11, l20, l21, l22, y0, y1, y2, v, det_m;

	v = saa[TRI(0, 0)] + act->inv_d[0];
	if (!(v > GD_R(0.0)))
		return -EDOM;
	l00 = GD_SQRT(v);
	det_m = GD_R(1.0) * v;
	l10 = saa[TRI(1, 0)] / l00;
	v = saa[TRI(1, 1)] + act->inv_d[1];
	v -= l10 * l10;
	if (!(v > GD_R(0.0)))
		return -EDOM;
	l11 = GD_SQRT(v);
	det_m *= v;
	l20 = saa[TRI(2, 0)] / l00;
	v = saa[TRI(2, 1)];
	v -= l20 * l10;
	l21 = v / l11;
	v = saa[TRI(2, 2)] + act->inv_d[2];
	v -= l20 * l20;
	v -= l21 * l21;
	if (!(v > GD_R(0.0)))
		return -EDOM;
	l22 = GD_SQRT(v);
	det_m *= v;
	y0 = sa[0] / l00;
	v = sa[1];
	v -= l10 * y0;
	y1 = v / l11;
	v = sa[2];
	v -= l20 * y0;
	v -= l21 * y1;
	y2 = v / l22;
	v = srr;
	v -= y0 * y0;
	v -= y1 * y1;
	v -= y2 * y2;
	*ret_q = v + act->log_det_d;
	*ret_det = det_m;
	return 0;
}

/* With r = A b + e over the samples, b ~ N(0, D) shared by all of them and
 * e white, F = A' V^-1 A and s = A' V^-1 r: the marginal log-likelihood is
 * -1/2 [S_rr - s' M^-1 s] - 1/2 log det(I + D F), M = D^-1 + F, and
 * det(I + D F) = det(D) det(M).  M is factored (Cholesky, n <= MUGRID_BIASES)
 * and det(M) taken as the product of the squared pivots.  Returns in *ret_q
 * S_rr - s' M^-1 s + log det D and in *ret_det det(M), whose logarithm the
 * caller takes once for both axles (grid_log2); -EDOM if the factorisation
 * fails. */
static int marginal(const gd_real *sa, const gd_real *saa, gd_real srr, const struct active *act,
                    gd_real *ret_q, gd_real *ret_det)
{
	gd_real l[MUGRID_BIASES][MUGRID_BIASES], y[MUGRID_BIASES];
	gd_real q = srr, det_m = GD_R(1.0);
	int j, k, m;

	for (j = 0; j < act->n; j++) {
		for (k = 0; k <= j; k++) {
			gd_real v = saa[TRI(act->idx[j], act->idx[k])];

			if (j == k)
				v += act->inv_d[j];
			for (m = 0; m < k; m++)
				v -= l[j][m] * l[k][m];
			if (j == k) {
				if (!(v > GD_R(0.0)))
					return -EDOM;
				l[j][j] = GD_SQRT(v);
				det_m *= v;
			} else {
				l[j][k] = v / l[k][k];
			}
		}
	}
	for (j = 0; j < act->n; j++) {
		gd_real v = sa[act->idx[j]];

		for (m = 0; m < j; m++)
			v -= l[j][m] * y[m];
		y[j] = v / l[j][j];
		q -= y[j] * y[j];
	}
	*ret_q = q + act->log_det_d;
	*ret_det = det_m;
	return 0;
}

int mugrid_candidate(const struct mugrid *g, const struct mugrid_sample s[MUGRID_AXLES], gd_real w,
                     const gd_real bias_var[MUGRID_AXLES][MUGRID_BIASES], gd_real mu_lb,
                     struct mugrid_post *ret)
{
	gd_real ll[MUGRID_N], p[MUGRID_N], top = -GD_REAL_MAX, sum = GD_R(0.0), iv[MUGRID_AXLES];
	struct active act[MUGRID_AXLES];
	const gd_real f = g->fade;
	int a, i, j, k;

	for (a = 0; a < MUGRID_AXLES; a++) {
		for (k = 0; k < MUGRID_BIASES; k++)
			if (!(bias_var[a][k] >= GD_R(0.0)) || !isfinite(bias_var[a][k]))
				return -EINVAL;
		active_biases(bias_var[a], &act[a]);
		iv[a] = s ? w / s[a].v : GD_R(0.0);
	}
	for (i = 0; i < MUGRID_N; i++) {
		gd_real l = g->logp0[i], q[MUGRID_AXLES], det[MUGRID_AXLES];
		/* below the friction in use a node gets no probability (the top
		 * node stays possible): its likelihood is not needed, its sums
		 * are */
		int below = g->mu[i] < mu_lb && i < MUGRID_N - 1;

		for (a = 0; a < MUGRID_AXLES; a++) {
			gd_real *sa = ret->s_ra[a][i], *saa = ret->s_aa[a][i];

			_Static_assert(MUGRID_BIASES == 3, "the sums written out for three biases");
			ret->s_rr[a][i] = f * g->s_rr[a][i];
			sa[0] = f * g->s_ra[a][i][0];
			sa[1] = f * g->s_ra[a][i][1];
			sa[2] = f * g->s_ra[a][i][2];
			for (j = 0; j < MUGRID_TRI; j++)
				saa[j] = f * g->s_aa[a][i][j];
			if (s) {
				/* (w / v) r a_j and (w / v) a_j a_k, k <= j, each
				 * product from the left */
				const gd_real r = s[a].r[i], *ra = s[a].a[i];
				const gd_real v0 = iv[a] * ra[0], v1 = iv[a] * ra[1], v2 = iv[a] * ra[2];

				ret->s_rr[a][i] += iv[a] * r * r;
				sa[0] += iv[a] * r * ra[0];
				sa[1] += iv[a] * r * ra[1];
				sa[2] += iv[a] * r * ra[2];
				saa[TRI(0, 0)] += v0 * ra[0];
				saa[TRI(1, 0)] += v1 * ra[0];
				saa[TRI(1, 1)] += v1 * ra[1];
				saa[TRI(2, 0)] += v2 * ra[0];
				saa[TRI(2, 1)] += v2 * ra[1];
				saa[TRI(2, 2)] += v2 * ra[2];
			}
			if (below)
				continue;
			if ((act[a].n == MUGRID_BIASES ? marginal3(sa, saa, ret->s_rr[a][i], &act[a], &q[a], &det[a])
			                               : marginal(sa, saa, ret->s_rr[a][i], &act[a], &q[a], &det[a])) < 0)
				return -EINVAL;
		}
		_Static_assert(MUGRID_AXLES == 2, "one logarithm for both axles' determinants");
		if (!below)
			l += GD_R(-0.5) * (q[0] + q[1] + grid_log2(det[0], det[1]));
		if (below) {
			ll[i] = GD_R(0.0);
			continue;
		}
		if (!isfinite(l))
			return -EINVAL;
		ll[i] = l;
		if (l > top)
			top = l;
	}
	for (i = 0; i < MUGRID_N; i++) {
		gd_real d = ll[i] - top;

		/* below the friction in use, none (the top node stays possible) */
		if (g->mu[i] < mu_lb && i < MUGRID_N - 1)
			p[i] = GD_R(0.0);
		else
			p[i] = d > GD_R(-60.0) ? grid_exp(d) : GD_R(0.0);
		sum += p[i];
	}
	for (i = 0; i < MUGRID_N; i++)
		ret->p[i] = p[i] / sum;
	moments(ret->p, g->mu, &ret->mean, &ret->sd);
	ret->fade = f;
	return 0;
}

int mugrid_posterior(struct mugrid *g, const gd_real bias_var[MUGRID_AXLES][MUGRID_BIASES],
                     gd_real mu_lb)
{
	struct mugrid_post post;
	int rc = mugrid_candidate(g, NULL, GD_R(0.0), bias_var, mu_lb, &post);

	if (rc < 0)
		return rc;
	memcpy(g->p, post.p, sizeof(g->p));
	g->mean = post.mean;
	g->sd = post.sd;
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
