/* Generic additive-noise unscented Kalman filter on caller-owned storage. */
#ifndef GRIPD_UKF_H
#define GRIPD_UKF_H

#include <stdint.h>

#include "gripd/real.h"

/* Compile-time maxima: every array below is sized by these. */
#define UKF_NX_MAX 11                     /* state dimension */
#define UKF_NZ_MAX 6                      /* measurement dimension */
#define UKF_NU_MAX 24                     /* input vector length */
#define UKF_NSIG_MAX (2 * UKF_NX_MAX + 1) /* sigma points */
/* Row stride of the sigma-point scratch: UKF_NX_MAX rounded up to whole
 * 16-byte vectors of float or double, so that rows can be read as vectors. */
#define UKF_NX_PAD 12

/* x_out = f(x, u, dt): one step of the process model, noise-free.  Must be
 * pure: the filter calls it once per sigma point. */
typedef void (*ukf_process_fn)(gd_real *ret_x, const gd_real *x, const gd_real *u, gd_real dt,
                               void *ctx);
/* z = h(x, u): the predicted measurement vector for state x. */
typedef void (*ukf_measure_fn)(gd_real *ret_z, const gd_real *x, const gd_real *u, void *ctx);
/* The gradient of h's affine rows (ukf_config.lin_rows), nz x nx row-major:
 * writes the nx entries of each of those rows (the others are not read).
 * Called once per update with the predicted mean; by definition of the rows
 * the gradient does not depend on x, but it may on u and ctx. */
typedef void (*ukf_gradient_fn)(gd_real *ret_h, const gd_real *x, const gd_real *u, void *ctx);

struct ukf_config {
	int nx, nz, nu;            /* dimensions, each <= its maximum; nu may be 0 */
	gd_real alpha;             /* sigma-point spread, (0, 1]; default 1 */
	gd_real beta;              /* prior-distribution term; default 2 (Gaussian) */
	gd_real kappa;             /* secondary scaling; default 0 */
	const gd_real *x0;         /* nx, initial mean */
	const gd_real *p0;         /* nx*nx row-major, initial covariance (SPD) */
	const gd_real *q;          /* nx*nx row-major, process noise per predict */
	const gd_real *r;          /* nz*nz row-major, measurement noise */
	const gd_real *x_min;      /* nx or NULL: lower bounds applied to the mean */
	const gd_real *x_max;      /* nx or NULL: upper bounds applied to the mean */
	ukf_process_fn f;
	ukf_measure_fn h;
	void *ctx;                 /* passed to f, h and h_grad */
	/* The measurement's structure, optional (docs/ukf.md, "The structured
	 * update"); both masks 0 (the default): every row through every sigma
	 * point. */
	unsigned lin_rows;         /* bit k: row k of h is affine in the state, its
	                              gradient given by h_grad */
	unsigned nonlin_states;    /* bit i: a row not in lin_rows reads state i */
	ukf_gradient_fn h_grad;    /* needed when lin_rows is not 0 */
};

/* Defaults that keep every mean weight non-negative (alpha 1, beta 2, kappa 0:
 * centre mean weight 0, others 1/(2n)). */
void ukf_config_defaults(struct ukf_config *cfg);

/* What happened, cumulatively, since ukf_init.  Each rung of the recovery
 * ladder has its own counter. */
struct ukf_counters {
	uint32_t predicts, updates;
	uint32_t chol_jitter;      /* factorisation of P succeeded only after jitter */
	uint32_t chol_reset;       /* jitter did not help: P reset to P0 */
	uint32_t innov_fail;       /* innovation covariance not SPD: update skipped */
	uint32_t rejected_input;   /* non-finite u, z or dt: call refused, state kept */
	uint32_t nonfinite_model;  /* f or h produced non-finite values: step refused */
	uint32_t clamped;          /* mean clamped to x_min/x_max */
	uint32_t gated;            /* update refused by the NIS gate */
};

/* What the recovery ladder did in one call of ukf_predict or ukf_update
 * (bits of ukf.events and ukf_update_info.events). */
enum {
	UKF_EVENT_JITTER = 1u << 0,     /* P factored only after jitter */
	UKF_EVENT_RESET = 1u << 1,      /* jitter did not help: P back to P0 */
	UKF_EVENT_INNOV_FAIL = 1u << 2, /* innovation covariance not SPD */
};

/* Returned by ukf_update. */
struct ukf_update_info {
	gd_real nis;               /* normalised innovation squared, nu' S^-1 nu */
	int nz_used;               /* measurements used (degrees of freedom) */
	gd_real innov[UKF_NZ_MAX]; /* innovation, indexed by measurement row z[i]; 0 if unused */
	gd_real innov_sd[UKF_NZ_MAX]; /* sqrt of the diagonal of S, by row; 0 if unused */
	unsigned events;           /* UKF_EVENT_* of this call */
};

struct ukf {
	int nx, nz, nu, nsig;
	gd_real wm[UKF_NSIG_MAX], wc[UKF_NSIG_MAX]; /* mean and covariance weights */
	gd_real gamma;                              /* sqrt(n + lambda) */
	gd_real x[UKF_NX_MAX];                      /* mean */
	gd_real p[UKF_NX_MAX * UKF_NX_MAX];         /* covariance, row-major */
	gd_real x0[UKF_NX_MAX];
	gd_real p0[UKF_NX_MAX * UKF_NX_MAX];
	gd_real q[UKF_NX_MAX * UKF_NX_MAX];         /* may be changed between steps (symmetric: lower triangle read) */
	gd_real r[UKF_NZ_MAX * UKF_NZ_MAX];         /* may be changed between steps (symmetric: lower triangle read) */
	gd_real x_min[UKF_NX_MAX], x_max[UKF_NX_MAX];
	int has_bounds;
	gd_real nis_gate;                           /* 0: no gate (set after ukf_init) */
	unsigned hold_mask;                         /* consider states (bit i: state i): an
	                                               update leaves their mean and their
	                                               covariance block as they were and
	                                               updates the rest with them as known
	                                               uncertainty (Schmidt); 0 after ukf_init */
	ukf_process_fn f;
	ukf_measure_fn h;
	ukf_gradient_fn h_grad;
	void *ctx;
	unsigned lin_rows, nonlin_states;           /* from ukf_config; setting both
	                                               to 0 after ukf_init gives the
	                                               plain sigma-point update (the
	                                               tests compare the two) */
	struct ukf_counters n;
	unsigned events;                            /* UKF_EVENT_* of the last predict or
	                                               update, whatever it returned */
	/* Scratch of the step (not state: contents between calls mean nothing).
	 * sig's rows have the stride UKF_NX_PAD; its pad lanes must stay zero. */
	_Alignas(16) gd_real sig[UKF_NSIG_MAX * UKF_NX_PAD]; /* rows of UKF_NX_PAD */
	gd_real zsig[UKF_NSIG_MAX * UKF_NZ_MAX];
	gd_real l[UKF_NX_MAX * UKF_NX_MAX];
	gd_real hg[UKF_NZ_MAX * UKF_NX_MAX];        /* h_grad's output, nz x nx */
};

/* Returns 0, or -EINVAL for bad dimensions, a missing function or matrix, a
 * non-finite x0, P0, Q or R, a non-SPD P0, n + lambda <= 0, bounds that cross
 * or that x0 violates, lin_rows or nonlin_states with bits beyond nz or nx,
 * lin_rows without h_grad.  P0, Q and R are stored symmetrised.  On failure *u is
 * left unusable. */
int ukf_init(struct ukf *u, const struct ukf_config *cfg);

/* Propagate mean and covariance through f over dt seconds with input uin
 * (nu values; may be NULL when nu is 0): P = sum wc_i d_i d_i^T + q, so q is
 * the noise of one predict (scale it with dt in u->q before the call if the
 * model wants that).
 * Returns 0, -EINVAL (non-finite or negative dt or non-finite input: nothing
 * changed) or -ERANGE (f gave a non-finite value: x and P as they were).  A
 * failed factorisation of P is recovered by the ladder (jitter, then reset)
 * and counted; that alone is not an error, and its repair of P stays even if
 * f then fails.  Bounds, when configured, clamp the new mean (counted). */
int ukf_predict(struct ukf *u, const gd_real *uin, gd_real dt);

/* Fuse measurement z (nz values).  mask selects the rows used (bit i for
 * z[i]); rows left out of the mask are ignored (neither read nor checked), and
 * the update is exactly that of a filter built with the used rows of h and R
 * only.  A mask with no row of 0..nz-1 set changes nothing and returns 0 with
 * nz_used 0.  Returns 0, -EINVAL (non-finite z in a used row or non-finite
 * input, nothing changed), -ERANGE (h non-finite, nothing changed), -EDOM
 * (innovation covariance not SPD: update skipped) or -EAGAIN (refused by the
 * NIS gate: NIS > u->nis_gate, nothing changed).  The gate is one threshold
 * whatever the number of rows used: set u->nis_gate before the call to suit
 * the mask (chi-square quantile of nz_used degrees of freedom), 0 for none.
 * ret may be NULL; it is written on success and on -EAGAIN (so that a
 * refused measurement's NIS can still be reported). */
int ukf_update(struct ukf *u, const gd_real *z, unsigned mask, const gd_real *uin,
               struct ukf_update_info *ret);

/* Put the mean and covariance back to x0 and P0 (counters kept). */
void ukf_reset(struct ukf *u);

/* 1 when every mean weight is >= 0: the check of the fixed-point-safe
 * brief (non-negative sigma-point weights) that a caller choosing its own
 * alpha, beta and kappa can make; the observer's defaults satisfy it. */
int ukf_weights_nonnegative(const struct ukf *u);

#endif
