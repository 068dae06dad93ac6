/* The friction coefficient's distribution on a grid.  What a tyre says
 * about mu is one-sided (a tyre on its linear curve says only that mu is not
 * small), and no Gaussian carries that; a grid posterior over
 * [mu_min, mu_max] does: flat above a lower bound while the tyres are
 * linear, a peak once they saturate.  The evidence is each axle's force
 * residual against the tyre curve at every node, with the axle's stiffness
 * error marginalised as a bias shared by all samples, so that a stiffness
 * error cannot pass for friction.  docs/model.md, "Honest mu". */
#ifndef GRIPD_MUGRID_H
#define GRIPD_MUGRID_H

#include "gripd/real.h"

#define MUGRID_N 48    /* nodes, evenly spaced over [mu_min, mu_max] */
#define MUGRID_AXLES 2 /* residual sums kept per axle */

/* The biases a residual may carry over a whole stretch of driving, each
 * marginalised (a bias does not average out): */
enum mugrid_bias {
	MUGRID_BIAS_STIFFNESS = 0, /* regressor k df/dk: the stiffness's relative error */
	MUGRID_BIAS_SHAPE,         /* f_lin - f: the curve's departure from linear */
	MUGRID_BIAS_SLIP,          /* df/d(beta): the sideslip's error, rad */
	MUGRID_BIASES
};

struct mugrid {
	gd_real mu[MUGRID_N];     /* the nodes */
	gd_real inv_mu[MUGRID_N]; /* their inverses */
	gd_real logp0[MUGRID_N];  /* the prior, log */
	gd_real p[MUGRID_N];      /* the posterior, summing to 1 */
	/* exponentially forgotten sums, by axle and node, of the weighted
	 * residuals r and the biases' regressors a_k: sum w r^2 / v,
	 * sum w r a_k / v and sum w a_j a_k / v (the lower triangle) */
	gd_real s_rr[MUGRID_AXLES][MUGRID_N];
	gd_real s_ra[MUGRID_AXLES][MUGRID_N][MUGRID_BIASES];
	gd_real s_aa[MUGRID_AXLES][MUGRID_N][MUGRID_BIASES * (MUGRID_BIASES + 1) / 2];
	gd_real fade;             /* the forgetting not yet applied: the sums are
	                             fade times the stored ones */
	gd_real mean, sd;         /* of p */
};

/* One axle's sample at every node: the residual r[i] (N), the biases'
 * regressors a[i][k] (N per unit of bias k) and the residual's white
 * variance v (N^2, > 0, the same for every node). */
struct mugrid_sample {
	gd_real r[MUGRID_N];
	gd_real a[MUGRID_N][MUGRID_BIASES];
	gd_real v;
};

/* A candidate: the posterior (p summing to 1, its mean and sd) and the sums
 * the grid would hold with the sample taken in, at the forgetting it was
 * computed with. */
struct mugrid_post {
	gd_real p[MUGRID_N];
	gd_real mean, sd;
	gd_real s_rr[MUGRID_AXLES][MUGRID_N];
	gd_real s_ra[MUGRID_AXLES][MUGRID_N][MUGRID_BIASES];
	gd_real s_aa[MUGRID_AXLES][MUGRID_N][MUGRID_BIASES * (MUGRID_BIASES + 1) / 2];
	gd_real fade;
};
/* A prior: a Gaussian of mean mu0 and sd sd0 truncated to [mu_min, mu_max],
 * and no evidence.  Returns 0 or -EINVAL (not finite, 0 < mu_min < mu_max,
 * sd0 > 0). */
int mugrid_init(struct mugrid *g, gd_real mu_min, gd_real mu_max, gd_real mu0, gd_real sd0);

/* Back to the prior: the evidence forgotten. */
void mugrid_reset(struct mugrid *g);

/* Evidence fades: every sum times keep (0 < keep <= 1).  Kept as one factor
 * until the next mugrid_take, so that a step without evidence costs one
 * multiplication; below 1e-30 the evidence is forgotten outright. */
void mugrid_decay(struct mugrid *g, gd_real keep);

/* The posterior the evidence would give with both axles' samples s taken
 * in at weight w (effective independent samples; s NULL: none), without
 * taking them in, into *ret with the sums it would leave.  The biases,
 * bias_var and mu_lb as for mugrid_posterior.  Returns 0, or -EINVAL: for
 * a bias variance not finite or below zero *ret unchanged, for a sum not
 * finite *ret not a candidate. */
int mugrid_candidate(const struct mugrid *g, const struct mugrid_sample s[MUGRID_AXLES], gd_real w,
                     const gd_real bias_var[MUGRID_AXLES][MUGRID_BIASES], gd_real mu_lb,
                     struct mugrid_post *ret);
/* Takes a candidate of g in: its sums and its posterior.  post must come
 * from mugrid_candidate on g as g is now (no mugrid_decay in between). */
void mugrid_take(struct mugrid *g, const struct mugrid_post *post);
/* The posterior from the prior and the evidence, each axle's biases
 * marginalised with their variances bias_var[axle][k] (0: that bias is
 * left out), nothing below mu_lb (the friction in use).  Returns 0, or
 * -EINVAL (a non-finite sum or a bias variance < 0: p unchanged). */
int mugrid_posterior(struct mugrid *g, const gd_real bias_var[MUGRID_AXLES][MUGRID_BIASES],
                     gd_real mu_lb);

/* The q-quantile of the posterior, 0 < q < 1. */
gd_real mugrid_quantile(const struct mugrid *g, gd_real q);

#endif
