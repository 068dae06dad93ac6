/* Slow learning of a straight line z = a + b x from samples: a two-parameter
 * linear Kalman filter with a random walk on (a, b), bounds, an outlier gate
 * and an evidence clock.  The observer learns the sensor zeros with it
 * (docs/model.md, "Learning the car"). */
#ifndef GRIPD_LEARN_H
#define GRIPD_LEARN_H

#include "gripd/real.h"

enum learn_coef {
	LEARN_A = 0, /* offset */
	LEARN_B,     /* slope */
	LEARN_N
};

struct learn_line {
	gd_real theta[LEARN_N];      /* (a, b) */
	gd_real p00, p01, p11;       /* their covariance */
	gd_real q[LEARN_N];          /* random-walk variance added per second */
	gd_real r_var;               /* variance of one sample's error, as if white at 1 s */
	gd_real lo[LEARN_N], hi[LEARN_N]; /* bounds of (a, b) */
	gd_real gate_sd;             /* a sample more than this many sds off is refused */
	gd_real evidence_s;          /* seconds of samples taken */
};

/* theta0, sd0: prior values and sds; q_sd: sd growth over 1 s; r_sd: sd of a
 * one-second mean of the samples' error; lo, hi: bounds (lo < theta0 < hi).
 * Returns 0 or -EINVAL (a value not finite, an sd not positive, bad bounds). */
int learn_line_init(struct learn_line *l, const gd_real theta0[LEARN_N],
                    const gd_real sd0[LEARN_N], const gd_real q_sd[LEARN_N], gd_real r_sd,
                    const gd_real lo[LEARN_N], const gd_real hi[LEARN_N]);

/* Random walk over dt_s (> 0): the variances grow, capped at their priors'
 * range so that an unused line does not forget without bound. */
void learn_line_predict(struct learn_line *l, gd_real dt_s);

/* One sample z at x, standing for dt_s seconds of driving (its weight: the
 * error of a sample lasting dt_s has variance r_var / dt_s).  Returns 0, or
 * -EINVAL (x, z or dt_s not finite or dt_s <= 0: nothing changed), or
 * -EAGAIN (an outlier beyond gate_sd: nothing changed). */
int learn_line_update(struct learn_line *l, gd_real x, gd_real z, gd_real dt_s);

/* The same with extra_var (>= 0) added to this sample's error variance:
 * the uncertainty of what the sample was computed from. */
int learn_line_update_var(struct learn_line *l, gd_real x, gd_real z, gd_real dt_s,
                          gd_real extra_var);

/* The sd of coefficient k. */
gd_real learn_line_sd(const struct learn_line *l, int k);

/* Sets value and sd of coefficient k (their correlation dropped).  Returns 0
 * or -ERANGE (not finite, sd not positive, or outside the bounds). */
int learn_line_set(struct learn_line *l, int k, gd_real value, gd_real sd);

#endif
