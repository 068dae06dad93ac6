/* Generic additive-noise unscented Kalman filter (scaled sigma points, Julier
 * 2002; weights as in Wan & van der Merwe 2000) on caller-owned storage. */
#include "gripd/ukf.h"

#include <assert.h>
#include <errno.h>
#include <limits.h>
#include <stddef.h>
#include <string.h>

#include "gripd/la.h"

/* Relative jitter added to the diagonal of P, scaled by its mean absolute
 * diagonal, one entry per rung of the recovery ladder.  The first rung is a
 * few hundred ulps (what rounding in P -= W^T W can take away); each next one
 * is a hundred times larger.  The last stays small against P (1e-4 of the
 * mean variance in double, 1e-2 in float): beyond that jitter would change
 * the estimate rather than repair it, and the reset to P0 is the honest rung. */
#ifdef GRIPD_REAL_FLOAT
static const gd_real ukf_jitter_rel[] = {GD_R(1e-5), GD_R(1e-4), GD_R(1e-3), GD_R(1e-2)};
#else
static const gd_real ukf_jitter_rel[] = {GD_R(1e-12), GD_R(1e-10), GD_R(1e-8), GD_R(1e-6),
                                         GD_R(1e-4)};
#endif
#define UKF_JITTER_RUNGS ((int)(sizeof(ukf_jitter_rel) / sizeof(ukf_jitter_rel[0])))

_Static_assert(UKF_NSIG_MAX == 2 * UKF_NX_MAX + 1, "one centre point and two per state");
_Static_assert(UKF_NZ_MAX <= 16, "the measurement mask is an unsigned int of bits");

void ukf_config_defaults(struct ukf_config *cfg)
{
	memset(cfg, 0, sizeof(*cfg));
	cfg->alpha = GD_R(1);
	cfg->beta = GD_R(2);
	cfg->kappa = GD_R(0);
}

static int ukf_bounds_ok(const struct ukf *u, const gd_real *x)
{
	for (int i = 0; i < u->nx; i++)
		if (!(x[i] >= u->x_min[i] && x[i] <= u->x_max[i]))
			return 0;
	return 1;
}

int ukf_init(struct ukf *u, const struct ukf_config *cfg)
{
	assert(u && cfg);
	memset(u, 0, sizeof(*u));
	const int nx = cfg->nx, nz = cfg->nz, nu = cfg->nu;
	if (nx < 1 || nx > UKF_NX_MAX || nz < 1 || nz > UKF_NZ_MAX || nu < 0 || nu > UKF_NU_MAX)
		return -EINVAL;
	if (!cfg->f || !cfg->h || !cfg->x0 || !cfg->p0 || !cfg->q || !cfg->r)
		return -EINVAL;
	if ((cfg->lin_rows >> nz) != 0u || (cfg->nonlin_states >> nx) != 0u ||
	    (cfg->lin_rows && !cfg->h_grad))
		return -EINVAL;
	const gd_real alpha = cfg->alpha, beta = cfg->beta, kappa = cfg->kappa;
	if (!la_all_finite(&alpha, 1) || !la_all_finite(&beta, 1) || !la_all_finite(&kappa, 1) ||
	    !(alpha > GD_R(0)))
		return -EINVAL;
	/* c = n + lambda with lambda = alpha^2 (n + kappa) - n. */
	const gd_real n = (gd_real)nx;
	const gd_real c = alpha * alpha * (n + kappa);
	if (!(c > GD_R(0)) || !la_all_finite(&c, 1))
		return -EINVAL;
	const gd_real lambda = c - n;

	u->nx = nx;
	u->nz = nz;
	u->nu = nu;
	u->nsig = 2 * nx + 1;
	u->gamma = GD_SQRT(c);
	u->wm[0] = lambda / c;
	u->wc[0] = u->wm[0] + (GD_R(1) - alpha * alpha + beta);
	for (int i = 1; i < u->nsig; i++) {
		u->wm[i] = GD_R(0.5) / c;
		u->wc[i] = u->wm[i];
	}
	if (!la_all_finite(u->wm, u->nsig) || !la_all_finite(u->wc, u->nsig))
		return -EINVAL;

	if (!la_all_finite(cfg->x0, nx))
		return -EINVAL;
	for (int i = 0; i < nx; i++) {
		if (!la_all_finite(cfg->p0 + i * nx, nx) || !la_all_finite(cfg->q + i * nx, nx))
			return -EINVAL;
		memcpy(u->x0 + i, cfg->x0 + i, sizeof(gd_real));
		memcpy(u->p0 + i * nx, cfg->p0 + i * nx, (size_t)nx * sizeof(gd_real));
		memcpy(u->q + i * nx, cfg->q + i * nx, (size_t)nx * sizeof(gd_real));
	}
	for (int i = 0; i < nz; i++) {
		if (!la_all_finite(cfg->r + i * nz, nz))
			return -EINVAL;
		memcpy(u->r + i * nz, cfg->r + i * nz, (size_t)nz * sizeof(gd_real));
	}
	/* The filter reads the lower triangles; make the stored copies exactly
	 * symmetric so that what the caller reads back is what is used. */
	la_symmetrise(u->p0, nx, nx);
	la_symmetrise(u->q, nx, nx);
	la_symmetrise(u->r, nz, nz);
	memcpy(u->l, u->p0, (size_t)(nx * nx) * sizeof(gd_real));
	if (la_chol(u->l, nx, nx, NULL) < 0)
		return -EINVAL;

	for (int i = 0; i < nx; i++) {
		u->x_min[i] = -GD_REAL_MAX;
		u->x_max[i] = GD_REAL_MAX;
	}
	if (cfg->x_min || cfg->x_max) {
		u->has_bounds = 1;
		for (int i = 0; i < nx; i++) {
			if (cfg->x_min) {
				if (!(cfg->x_min[i] >= -GD_REAL_MAX))
					return -EINVAL; /* NaN or -inf */
				u->x_min[i] = cfg->x_min[i];
			}
			if (cfg->x_max) {
				if (!(cfg->x_max[i] <= GD_REAL_MAX))
					return -EINVAL;
				u->x_max[i] = cfg->x_max[i];
			}
			if (!(u->x_min[i] <= u->x_max[i]))
				return -EINVAL;
		}
		if (!ukf_bounds_ok(u, cfg->x0))
			return -EINVAL;
	}

	u->f = cfg->f;
	u->h = cfg->h;
	u->h_grad = cfg->h_grad;
	u->ctx = cfg->ctx;
	u->lin_rows = cfg->lin_rows;
	u->nonlin_states = cfg->nonlin_states;
	u->nis_gate = GD_R(0);
	u->events = 0;
	ukf_reset(u);
	return 0;
}

void ukf_reset(struct ukf *u)
{
	memcpy(u->x, u->x0, sizeof(u->x));
	memcpy(u->p, u->p0, sizeof(u->p));
}

int ukf_weights_nonnegative(const struct ukf *u)
{
	for (int i = 0; i < u->nsig; i++)
		if (!(u->wm[i] >= GD_R(0)))
			return 0;
	return 1;
}

/*
 * The step.  Every routine below that loops over the state takes its size as
 * a parameter N and is always inlined.  ukf_predict and ukf_update
 * instantiate it for each constant N of UKF_FOR_EACH_NX, the sizes the
 * observer runs at (10 states, 11 with the ay gain): with a constant N the
 * compiler unrolls the short loops over the state (UKF_UNROLL) and folds the
 * index arithmetic, which at these sizes costs more than the arithmetic with
 * a run-time n.  Every other size runs the same code with N a run-time value
 * (the default case): the same arithmetic, without the unrolling, and about
 * 14 kB of text per size saved.
 */
/* Unrolling is for the optimised builds; GCC at -O0 warns that it ignores
 * some of the annotations. */
#ifdef __OPTIMIZE__
#define UKF_UNROLL _Pragma("GCC unroll 10")
#else
#define UKF_UNROLL
#endif
/* The rank-one sums over the lower triangle run on 16-byte vectors (GNU C
 * vector extension: SSE2 on x86-64, NEON on ARM, plain code elsewhere): rows
 * of the sigma-point scratch and of the accumulators have the stride
 * UKF_NX_PAD, and a row r of the lower triangle is blocks 0..r / UKF_VL.
 * Lanes past the triangle are computed and ignored.  may_alias: the same
 * memory is read as scalars too. */
typedef gd_real ukf_vec __attribute__((vector_size(16), may_alias));
#define UKF_VL ((int)(16 / sizeof(gd_real)))
#define UKF_VEC(p) ((ukf_vec *)(void *)(p))
#define UKF_CVEC(p) ((const ukf_vec *)(const void *)(p))
_Static_assert(UKF_NX_PAD >= UKF_NX_MAX && UKF_NX_PAD % 4 == 0,
               "UKF_NX_PAD holds a state in whole vectors of float and of double");
#define UKF_INLINE static inline __attribute__((always_inline))
#define UKF_FOR_EACH_NX(X) X(10) X(11)

/* The recovery ladder, when gamma^2 P did not factor: jitter scaled to the
 * diagonal, growing rung by rung, then P (and x, when it is not finite) back
 * to the initial values.  Each rung that was needed is counted, and the P
 * that was factored is written back, so that u->l always factors
 * gamma^2 u->p.  Rare: not instantiated per size. */
static void ukf_recover(struct ukf *u)
{
	const int nx = u->nx;
	const gd_real g2 = u->gamma * u->gamma;
	gd_real scale = GD_R(0);
	for (int i = 0; i < nx; i++)
		scale += GD_FABS(u->p[i * nx + i]);
	scale /= (gd_real)nx;
	if (la_lower_all_finite(u->p, nx, nx) && scale > GD_R(0) && scale <= GD_REAL_MAX) {
		for (int k = 0; k < UKF_JITTER_RUNGS; k++) {
			const gd_real d = ukf_jitter_rel[k] * scale;
			for (int i = 0; i < nx; i++) {
				for (int j = 0; j < i; j++)
					u->l[i * nx + j] = g2 * u->p[i * nx + j];
				u->l[i * nx + i] = g2 * (u->p[i * nx + i] + d);
			}
			if (la_chol(u->l, nx, nx, NULL) == 0) {
				for (int i = 0; i < nx; i++)
					u->p[i * nx + i] += d;
				u->n.chol_jitter++;
				u->events |= UKF_EVENT_JITTER;
				return;
			}
		}
	}

	u->n.chol_reset++;
	u->events |= UKF_EVENT_RESET;
	memcpy(u->p, u->p0, sizeof(u->p));
	if (!la_all_finite(u->x, nx))
		memcpy(u->x, u->x0, sizeof(u->x));
	for (int i = 0; i < nx; i++)
		for (int j = 0; j <= i; j++)
			u->l[i * nx + j] = g2 * u->p[i * nx + j];
	/* P0 was factored at ukf_init; the same arithmetic cannot fail now. */
	int rc = la_chol(u->l, nx, nx, NULL);
	assert(rc == 0);
	(void)rc;
}

/* gamma L into u->l, the Cholesky factor of gamma^2 P: the sigma-point
 * offsets themselves.  Recovering if need be. */
UKF_INLINE void ukf_factor_p(struct ukf *u, const int N)
{
	if (la_chol_scaled(u->l, N, u->p, N, u->gamma * u->gamma, N, NULL) != 0)
		ukf_recover(u);
}

/* The bounds on the mean (ukf_init made them -+GD_REAL_MAX when absent). */
UKF_INLINE void ukf_clamp(struct ukf *u, const int N)
{
	if (!u->has_bounds)
		return;
	int hit = 0;
	UKF_UNROLL
	for (int i = 0; i < N; i++) {
		const gd_real v = u->x[i], lo = u->x_min[i], hi = u->x_max[i];
		const gd_real c = v < lo ? lo : (v > hi ? hi : v);
		hit |= c != v;
		u->x[i] = c;
	}
	if (hit)
		u->n.clamped++;
}

/* Commit a new mean and the lower triangle of a new covariance (acc, rows of
 * UKF_NX_PAD), mirrored into the full u->p; then the bounds. */
UKF_INLINE void ukf_commit(struct ukf *u, const gd_real *restrict x,
                           const gd_real *restrict acc, const int N)
{
	gd_real *restrict p = u->p;
	UKF_UNROLL
	for (int i = 0; i < N; i++) {
		u->x[i] = x[i];
		UKF_UNROLL
		for (int j = 0; j < i; j++) {
			const gd_real v = acc[i * UKF_NX_PAD + j];
			p[i * N + j] = v;
			p[j * N + i] = v;
		}
		p[i * N + i] = acc[i * UKF_NX_PAD + i];
	}
	ukf_clamp(u, N);
}

/* The sigma points x +- (gamma L) e_j of column j, patched into pp and pm,
 * which hold those of column j - 1 (or x itself, for j = 0): the points of
 * column j differ from x only in the entries r >= j, so one entry is put back
 * and N - j are set, instead of rebuilding whole points. */
UKF_INLINE void ukf_pair_points(const struct ukf *u, int j, gd_real *restrict pp,
                                gd_real *restrict pm, const int N)
{
	const gd_real *restrict x = u->x;
	const gd_real *restrict l = u->l;
	if (j > 0)
		pp[j - 1] = pm[j - 1] = x[j - 1];
	UKF_UNROLL
	for (int r = j; r < N; r++) {
		const gd_real v = l[r * N + j];
		pp[r] = x[r] + v;
		pm[r] = x[r] - v;
	}
}

UKF_INLINE int ukf_predict_n(struct ukf *u, const gd_real *uin, gd_real dt, const int N)
{
	const int nsig = 2 * N + 1;
	ukf_factor_p(u, N);

	/* Propagate every sigma point straight into its row of u->sig (stride
	 * UKF_NX_PAD; f writes the first N entries, the rest stay zero). */
	enum { PAD = UKF_NX_PAD };
	gd_real *restrict sig = u->sig;
	const ukf_process_fn f = u->f;
	void *ctx = u->ctx;
	gd_real pp[UKF_NX_MAX], pm[UKF_NX_MAX];
	memcpy(pp, u->x, sizeof(gd_real) * (size_t)N);
	memcpy(pm, u->x, sizeof(gd_real) * (size_t)N);
	f(sig, u->x, uin, dt, ctx);
	UKF_UNROLL
	for (int j = 0; j < N; j++) {
		ukf_pair_points(u, j, pp, pm, N);
		f(sig + (1 + j) * PAD, pp, uin, dt, ctx);
		f(sig + (1 + N + j) * PAD, pm, uin, dt, ctx);
	}

	/* Mean.  Every weight but the centre's is the same w (ukf_init), so the
	 * sum is taken first and weighted once; whole rows as vectors (the pad
	 * lanes are zero and stay zero). */
	const int NB = (N + UKF_VL - 1) / UKF_VL;
	const gd_real w0 = u->wm[0], w = u->wm[1];
	_Alignas(16) gd_real xm[PAD];
	ukf_vec *xv = UKF_VEC(xm);
	UKF_UNROLL
	for (int b = 0; b < NB; b++)
		xv[b] = UKF_CVEC(sig + PAD)[b];
	for (int i = 2; i < nsig; i++) {
		UKF_UNROLL
		for (int b = 0; b < NB; b++)
			xv[b] += UKF_CVEC(sig + i * PAD)[b];
	}
	UKF_UNROLL
	for (int b = 0; b < NB; b++)
		xv[b] = w0 * UKF_CVEC(sig)[b] + w * xv[b];
	gd_real nf = GD_R(0);
	UKF_UNROLL
	for (int r = 0; r < N; r++)
		nf += xm[r] - xm[r];
	/* A NaN or infinity in any propagated point makes the weighted sum
	 * non-finite (0 * inf is NaN too), so checking the mean is enough. */
	if (nf != GD_R(0)) {
		u->n.nonfinite_model++;
		return -ERANGE;
	}

	/* Deviations in place, then P = Q + wc0 d0 d0^T + w sum_i d_i d_i^T,
	 * lower triangle.  The sum is taken unweighted, two sigma points at a
	 * time, into acc. */
	for (int i = 0; i < nsig; i++) {
		UKF_UNROLL
		for (int b = 0; b < NB; b++)
			UKF_VEC(sig + i * PAD)[b] -= xv[b];
	}
	_Alignas(16) gd_real acc[UKF_NX_MAX * PAD];
	UKF_UNROLL
	for (int r = 0; r < N; r++) {
		UKF_UNROLL
		for (int b = 0; b <= r / UKF_VL; b++)
			UKF_VEC(acc + r * PAD)[b] = (ukf_vec){0};
	}
	for (int i = 1; i < nsig; i += 2) {
		const gd_real *restrict a = sig + i * PAD, *restrict bb = sig + (i + 1) * PAD;
		const ukf_vec *av = UKF_CVEC(a), *bv = UKF_CVEC(bb);
		UKF_UNROLL
		for (int r = 0; r < N; r++) {
			const gd_real ar = a[r], br = bb[r];
			ukf_vec *cr = UKF_VEC(acc + r * PAD);
			UKF_UNROLL
			for (int b = 0; b <= r / UKF_VL; b++)
				cr[b] += ar * av[b] + br * bv[b];
		}
	}
	{
		const gd_real wc0 = u->wc[0], wc = u->wc[1];
		const gd_real *restrict d0 = sig, *restrict q = u->q;
		UKF_UNROLL
		for (int r = 0; r < N; r++) {
			const gd_real d0r = wc0 * d0[r];
			UKF_UNROLL
			for (int k = 0; k <= r; k++) {
				const gd_real v = q[r * N + k] + d0r * d0[k] + wc * acc[r * PAD + k];
				acc[r * PAD + k] = v;
				nf += v - v;
			}
		}
	}
	/* nf is zero still: the mean was checked above. */
	if (nf != GD_R(0)) {
		u->n.nonfinite_model++;
		return -ERANGE;
	}
	ukf_commit(u, xm, acc, N);
	u->n.predicts++;
	return 0;
}

/* Every size the observer does not use: the same code, N at run time, kept
 * out of line so that the dispatch to the unrolled sizes stays light. */
static __attribute__((noinline)) int ukf_predict_any(struct ukf *u, const gd_real *uin, gd_real dt)
{
	return ukf_predict_n(u, uin, dt, u->nx);
}

int ukf_predict(struct ukf *u, const gd_real *uin, gd_real dt)
{
	assert(u && u->nx > 0 && u->nx <= UKF_NX_MAX);
	u->events = 0;
	if (!(dt >= GD_R(0) && dt <= GD_REAL_MAX) || (u->nu > 0 && !uin) ||
	    !la_all_finite(uin, u->nu)) {
		u->n.rejected_input++;
		return -EINVAL;
	}
	switch (u->nx) {
#define UKF_PREDICT_CASE(N) \
	case N:             \
		return ukf_predict_n(u, uin, dt, N);
		UKF_FOR_EACH_NX(UKF_PREDICT_CASE)
#undef UKF_PREDICT_CASE
	default:
		return ukf_predict_any(u, uin, dt);
	}
}

/* The update's sigma points redrawn from the predicted covariance, through
 * h, into rows of nz; then, when the mask leaves rows out, packed into rows
 * of m in place (row i moves down, never over a row not yet read). */
UKF_INLINE void ukf_measure_points(struct ukf *u, const int *rows, const int m,
                                   const gd_real *uin, const int N)
{
	const int nz = u->nz, nsig = 2 * N + 1;
	gd_real *restrict zs = u->zsig;
	const ukf_measure_fn h = u->h;
	void *ctx = u->ctx;
	gd_real pp[UKF_NX_MAX], pm[UKF_NX_MAX];

	ukf_factor_p(u, N);
	memcpy(pp, u->x, sizeof(gd_real) * (size_t)N);
	memcpy(pm, u->x, sizeof(gd_real) * (size_t)N);
	h(zs, u->x, uin, ctx);
	UKF_UNROLL
	for (int j = 0; j < N; j++) {
		ukf_pair_points(u, j, pp, pm, N);
		h(zs + (1 + j) * nz, pp, uin, ctx);
		h(zs + (1 + N + j) * nz, pm, uin, ctx);
	}
	if (m < nz)
		for (int i = 0; i < nsig; i++)
			for (int k = 0; k < m; k++)
				zs[i * m + k] = zs[i * nz + rows[k]];
}

/* The predicted measurement zm (m rows), as the mean in predict; -ERANGE
 * when it is not finite. */
UKF_INLINE int ukf_measure_mean(struct ukf *u, const int m, gd_real *zm, const int N)
{
	const int nsig = 2 * N + 1;
	const gd_real *restrict zs = u->zsig;
	const gd_real w0 = u->wm[0], w = u->wm[1];
	gd_real nf = GD_R(0);

	for (int k = 0; k < m; k++) {
		gd_real acc = GD_R(0);
		UKF_UNROLL
		for (int i = 1; i < nsig; i++)
			acc += zs[i * m + k];
		zm[k] = w0 * zs[k] + w * acc;
		nf += zm[k] - zm[k];
	}
	if (nf != GD_R(0)) {
		u->n.nonfinite_model++;
		return -ERANGE;
	}
	return 0;
}

/* Cross covariance.  The state deviations of the sigma points are
 * +-(gamma L) e_j, the centre's is zero, and every weight but the centre's is
 * w, so Pxz = w (gamma L) D with D_j = Z_{1+j} - Z_{1+n+j} (the predicted mean
 * cancels).  Kept transposed in wt, m x N in rows of UKF_NX_PAD, ready for
 * the triangular solve. */
UKF_INLINE void ukf_cross_cov(const struct ukf *u, const int m, gd_real *restrict wt, const int N)
{
	enum { PAD = UKF_NX_PAD };
	const gd_real *restrict zs = u->zsig;
	const gd_real wc = u->wc[1];
	const gd_real *restrict l = u->l;

	for (int k = 0; k < m; k++) {
		gd_real d[UKF_NX_MAX];
		UKF_UNROLL
		for (int j = 0; j < N; j++)
			d[j] = wc * (zs[(1 + j) * m + k] - zs[(1 + N + j) * m + k]);
		gd_real *restrict wk = wt + k * PAD;
		UKF_UNROLL
		for (int r = 0; r < N; r++) {
			gd_real acc = GD_R(0);
			UKF_UNROLL
			for (int j = 0; j <= r; j++)
				acc += l[r * N + j] * d[j];
			wk[r] = acc;
		}
		UKF_UNROLL
		for (int r = N; r < PAD; r++)
			wk[r] = GD_R(0);
	}
}

/* Innovation covariance S = R + wc0 dz0 dz0^T + w sum dz_i dz_i^T (lower,
 * m x m), from the deviations dz_i = Z_i - zm (written over the points). */
UKF_INLINE void ukf_innov_cov(struct ukf *u, const int *rows, const int m, const gd_real *zm,
                              gd_real *s, const int N)
{
	const int nz = u->nz, nsig = 2 * N + 1;
	gd_real *restrict zs = u->zsig;
	const gd_real wc0 = u->wc[0], wc = u->wc[1];

	for (int k = 0; k < m; k++) {
		UKF_UNROLL
		for (int i = 0; i < nsig; i++)
			zs[i * m + k] -= zm[k];
	}
	for (int a = 0; a < m; a++)
		for (int b = 0; b <= a; b++) {
			gd_real acc = GD_R(0);
			UKF_UNROLL
			for (int i = 1; i < nsig; i++)
				acc += zs[i * m + a] * zs[i * m + b];
			s[a * m + b] = u->r[rows[a] * nz + rows[b]] + wc0 * zs[a] * zs[b] + wc * acc;
		}
}

/* The gain applied: W = Ls^-1 Pxz^T (forward substitution, N right-hand
 * sides, in wt), x + W^T e and P - W^T W, checked and committed.  Consider
 * states (Schmidt): their gain rows are zero, so their mean stays and so
 * does their block of P; the cross terms with the other states are updated
 * as usual (docs/ukf.md).  -ERANGE (nothing changed) when the result is not
 * finite. */
UKF_INLINE int ukf_apply_gain(struct ukf *u, const int m, const gd_real *ls, gd_real *wt,
                              const gd_real *e, const int N)
{
	enum { PAD = UKF_NX_PAD };
	const int NB = (N + UKF_VL - 1) / UKF_VL;

	for (int a = 0; a < m; a++) {
		ukf_vec *wa = UKF_VEC(wt + a * PAD);
		for (int b = 0; b < a; b++) {
			const gd_real sab = ls[a * m + b];
			const ukf_vec *wb = UKF_CVEC(wt + b * PAD);
			UKF_UNROLL
			for (int v = 0; v < NB; v++)
				wa[v] -= sab * wb[v];
		}
		const gd_real inv = GD_R(1) / ls[a * m + a];
		UKF_UNROLL
		for (int v = 0; v < NB; v++)
			wa[v] *= inv;
	}
	const unsigned hold = u->hold_mask;
	gd_real upd[UKF_NX_MAX];
	UKF_UNROLL
	for (int r = 0; r < N; r++)
		upd[r] = (hold >> r) & 1u ? GD_R(0) : GD_R(1);
	/* x + W^T e, and sum_a w_a w_a^T (lower) into acc. */
	gd_real xn[UKF_NX_MAX] = {0}; /* all set below; GCC cannot see it for a run-time N */
	_Alignas(16) gd_real acc[UKF_NX_MAX * PAD];
	UKF_UNROLL
	for (int r = 0; r < N; r++) {
		xn[r] = u->x[r];
		UKF_UNROLL
		for (int b = 0; b <= r / UKF_VL; b++)
			UKF_VEC(acc + r * PAD)[b] = (ukf_vec){0};
	}
	for (int a = 0; a < m; a++) {
		const gd_real *restrict wa = wt + a * PAD;
		const ukf_vec *wav = UKF_CVEC(wa);
		const gd_real ea = e[a];
		UKF_UNROLL
		for (int r = 0; r < N; r++) {
			const gd_real war = wa[r];
			xn[r] += upd[r] * war * ea;
			ukf_vec *cr = UKF_VEC(acc + r * PAD);
			UKF_UNROLL
			for (int b = 0; b <= r / UKF_VL; b++)
				cr[b] += war * wav[b];
		}
	}
	/* P - W^T W (lower, in acc), checked, committed. */
	const gd_real *restrict p = u->p;
	gd_real nf = GD_R(0);
	UKF_UNROLL
	for (int r = 0; r < N; r++) {
		nf += xn[r] - xn[r];
		UKF_UNROLL
		for (int k = 0; k <= r; k++) {
			const gd_real keep = upd[r] + upd[k] > GD_R(0) ? GD_R(1) : GD_R(0);
			const gd_real v = p[r * N + k] - keep * acc[r * PAD + k];
			acc[r * PAD + k] = v;
			nf += v - v;
		}
	}
	if (nf != GD_R(0)) {
		u->n.nonfinite_model++;
		return -ERANGE;
	}
	ukf_commit(u, xn, acc, N);
	u->n.updates++;
	return 0;
}

/* The structured update's moments (docs/ukf.md, "The structured update"):
 * zm, Pxz^T (in wt, as ukf_cross_cov) and S (as ukf_innov_cov) that the
 * sigma points would give, computed where they are known in closed form.
 * An affine row with gradient H_k: its mean is h at the mean, its cross
 * covariance P H_k^T and its covariance with any row the same projection,
 * H_k Pxz_a (the unscented transform is exact on it).  A row a that reads
 * only the states below c: at the points of the factor's columns j >= c it
 * equals the centre's value (a lower factor's column j moves states j and
 * after only), so with y_i = Z_i - Z_0 and ybar = zm - Z_0 = w sum_i y_i,
 *
 *     S_aa' = R + w sum_{j<c} (y_{1+j} y_{1+j}^T + y_{1+n+j} y_{1+n+j}^T)
 *               + (wc_0 - wm_0 - 1) ybar ybar^T
 *     Pxz_a = w sum_{j<c} (gamma L) e_j (y_{1+j} - y_{1+n+j})
 *
 * (ukf_innov_cov's sum expanded about Z_0; the weights sum to one): h runs at
 * the centre and at the 2c points of those columns only.  -ERANGE when h or
 * the gradient is not finite. */
UKF_INLINE int ukf_structured_moments(struct ukf *u, const int *rows, const int m,
                                      const gd_real *uin, gd_real *zm, gd_real *restrict wt,
                                      gd_real *s, const int N)
{
	enum { PAD = UKF_NX_PAD };
	const int nz = u->nz;
	gd_real *restrict zs = u->zsig;
	const gd_real *restrict l = u->l, *restrict p = u->p;
	const gd_real w = u->wc[1];
	const gd_real k0 = u->wc[0] - u->wm[0] - GD_R(1);
	gd_real yp[UKF_NZ_MAX][UKF_NX_MAX], ym[UKF_NZ_MAX][UKF_NX_MAX], ybar[UKF_NZ_MAX];
	gd_real pp[UKF_NX_MAX], pm[UKF_NX_MAX];
	int nzi[UKF_NZ_MAX][UKF_NX_MAX], nnz[UKF_NZ_MAX]; /* an affine row's non-zero entries */
	unsigned lin = 0u; /* bit k: used row k is affine */
	int cols = 0;      /* the factor's columns whose points go through h */
	gd_real nf = GD_R(0);

	for (int k = 0; k < m; k++)
		if ((u->lin_rows >> rows[k]) & 1u)
			lin |= 1u << k;
	if (lin != (1u << m) - 1u && u->nonlin_states != 0u) /* ukf_init: no bit beyond nx */
		cols = (int)(sizeof(unsigned) * CHAR_BIT) - __builtin_clz(u->nonlin_states);

	ukf_factor_p(u, N);
	memcpy(pp, u->x, sizeof(gd_real) * (size_t)N);
	memcpy(pm, u->x, sizeof(gd_real) * (size_t)N);
	u->h(zs, u->x, uin, u->ctx);
	for (int j = 0; j < cols; j++) {
		ukf_pair_points(u, j, pp, pm, N);
		u->h(zs + (1 + j) * nz, pp, uin, u->ctx);
		u->h(zs + (1 + N + j) * nz, pm, uin, u->ctx);
	}
	if (lin)
		u->h_grad(u->hg, u->x, uin, u->ctx);

	for (int k = 0; k < m; k++) {
		const int rk = rows[k];
		const gd_real z0 = zs[rk];
		gd_real *restrict wk = wt + k * PAD;
		UKF_UNROLL
		for (int r = 0; r < PAD; r++)
			wk[r] = GD_R(0);
		if ((lin >> k) & 1u) {
			/* Pxz_k = P H_k^T, from the rows of P where H_k is not 0 */
			const gd_real *restrict hk = u->hg + rk * N;
			nnz[k] = 0;
			for (int i = 0; i < N; i++) {
				const gd_real hki = hk[i];
				nf += hki - hki;
				if (hki == GD_R(0))
					continue;
				nzi[k][nnz[k]++] = i;
				UKF_UNROLL
				for (int r = 0; r < N; r++)
					wk[r] += hki * p[i * N + r];
			}
			zm[k] = z0;
		} else {
			gd_real sum = GD_R(0), d[UKF_NX_MAX];
			for (int j = 0; j < cols; j++) {
				yp[k][j] = zs[(1 + j) * nz + rk] - z0;
				ym[k][j] = zs[(1 + N + j) * nz + rk] - z0;
				sum += yp[k][j] + ym[k][j];
				d[j] = w * (yp[k][j] - ym[k][j]);
			}
			ybar[k] = w * sum;
			zm[k] = z0 + ybar[k];
			/* the first cols columns of (gamma L), lower triangle */
			for (int j = 0; j < cols; j++) {
				const gd_real dj = d[j];
				for (int r = j; r < N; r++)
					wk[r] += l[r * N + j] * dj;
			}
		}
		nf += zm[k] - zm[k];
	}
	if (nf != GD_R(0)) {
		u->n.nonfinite_model++;
		return -ERANGE;
	}

	for (int a = 0; a < m; a++)
		for (int b = 0; b <= a; b++) {
			/* an affine row's covariance with any row is H_k Pxz */
			const int ka = (lin >> a) & 1u ? a : b, kb = ka == a ? b : a;
			gd_real v = GD_R(0);
			if (((lin >> a) | (lin >> b)) & 1u) {
				const gd_real *restrict hk = u->hg + rows[ka] * N, *restrict wo = wt + kb * PAD;
				for (int q = 0; q < nnz[ka]; q++)
					v += hk[nzi[ka][q]] * wo[nzi[ka][q]];
			} else {
				gd_real acc = GD_R(0);
				for (int j = 0; j < cols; j++)
					acc += yp[a][j] * yp[b][j] + ym[a][j] * ym[b][j];
				v = w * acc + k0 * ybar[a] * ybar[b];
			}
			s[a * m + b] = u->r[rows[a] * nz + rows[b]] + v;
		}
	return 0;
}

UKF_INLINE int ukf_update_n(struct ukf *u, const gd_real *z, const int *rows, const int m,
                            const gd_real *uin, struct ukf_update_info *ret, const int N)
{
	_Alignas(16) gd_real wt[UKF_NZ_MAX * UKF_NX_PAD]; /* m x N: Pxz^T, then W */
	gd_real zm[UKF_NZ_MAX], s[UKF_NZ_MAX * UKF_NZ_MAX], ls[UKF_NZ_MAX * UKF_NZ_MAX];
	gd_real nu[UKF_NZ_MAX], e[UKF_NZ_MAX];
	int rc;

	if (u->lin_rows | u->nonlin_states) {
		rc = ukf_structured_moments(u, rows, m, uin, zm, wt, s, N);
		if (rc < 0)
			return rc;
	} else {
		ukf_measure_points(u, rows, m, uin, N);
		rc = ukf_measure_mean(u, m, zm, N);
		if (rc < 0)
			return rc;
		ukf_cross_cov(u, m, wt, N);
		ukf_innov_cov(u, rows, m, zm, s, N);
	}
	if (la_chol_scaled(ls, m, s, m, GD_R(1), m, NULL) < 0) {
		u->n.innov_fail++;
		u->events |= UKF_EVENT_INNOV_FAIL;
		return -EDOM;
	}

	/* e = Ls^-1 nu, NIS = |e|^2; the gate, or the gain. */
	for (int k = 0; k < m; k++) {
		nu[k] = z[rows[k]] - zm[k];
		e[k] = nu[k];
	}
	la_solve_l(ls, m, m, e);
	const gd_real nis = la_dot(e, e, m);
	if (u->nis_gate > GD_R(0) && !(nis <= u->nis_gate)) {
		rc = -EAGAIN;
		u->n.gated++;
	} else {
		rc = ukf_apply_gain(u, m, ls, wt, e, N);
		if (rc < 0)
			return rc;
	}

	if (ret) {
		memset(ret, 0, sizeof(*ret));
		ret->nis = nis;
		ret->nz_used = m;
		ret->events = u->events;
		for (int k = 0; k < m; k++) {
			ret->innov[rows[k]] = nu[k];
			ret->innov_sd[rows[k]] = GD_SQRT(s[k * m + k]);
		}
	}
	return rc;
}

static __attribute__((noinline)) int ukf_update_any(struct ukf *u, const gd_real *z,
                                                    const int *rows, int m, const gd_real *uin,
                                                    struct ukf_update_info *ret)
{
	return ukf_update_n(u, z, rows, m, uin, ret, u->nx);
}

int ukf_update(struct ukf *u, const gd_real *z, unsigned mask, const gd_real *uin,
               struct ukf_update_info *ret)
{
	assert(u && u->nx > 0 && u->nx <= UKF_NX_MAX && z);
	u->events = 0;
	const int nz = u->nz;
	int rows[UKF_NZ_MAX];
	int m = 0;
	for (int k = 0; k < nz; k++)
		if (mask & (1u << k))
			rows[m++] = k;

	/* x - x is 0 for a finite x, NaN for a NaN or an infinity. */
	gd_real zbad = GD_R(0);
	for (int k = 0; k < m; k++)
		zbad += z[rows[k]] - z[rows[k]];
	if (zbad != GD_R(0) || (u->nu > 0 && !uin) || !la_all_finite(uin, u->nu)) {
		u->n.rejected_input++;
		return -EINVAL;
	}
	if (m == 0) {
		if (ret)
			memset(ret, 0, sizeof(*ret));
		return 0;
	}
	switch (u->nx) {
#define UKF_UPDATE_CASE(N) \
	case N:            \
		return ukf_update_n(u, z, rows, m, uin, ret, N);
		UKF_FOR_EACH_NX(UKF_UPDATE_CASE)
#undef UKF_UPDATE_CASE
	default:
		return ukf_update_any(u, z, rows, m, uin, ret);
	}
}
