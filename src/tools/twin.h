/* twin: a plain twin of gripd's observer, for the benchmark (issue 13).  The
 * same filter as observer_step on the nominal path gripd-bench takes (every
 * input valid, the algebraic tyre, the roll mode, the ay gain not estimated),
 * written from docs/model.md as a textbook would: a generic UKF (P factored
 * every time, every sigma point through the whole model, moments by plain
 * loops, the gain by a Cholesky solve of S), libm as the formulas are
 * written, nothing cached and no structure exploited.  Double only, whatever
 * GRIPD_REAL is.  gripd-bench prints gripd's cost as ratios to it, and
 * test_twin checks that the two are the same filter. */
#ifndef GRIPD_TOOLS_TWIN_H
#define GRIPD_TOOLS_TWIN_H

#include "gripd/observer.h"

/* The state, in gripd's order and scaling (docs/model.md, "The filter's
 * state, and its scaling"): the order decides the square root of P, and so
 * the sigma points. */
enum twin_state {
	TWIN_VG = 0, /* units of 10 m/s */
	TWIN_R,      /* rad/s */
	TWIN_BETA,   /* rad */
	TWIN_MU,
	TWIN_KF,     /* front stiffness scale */
	TWIN_KR,     /* rear stiffness scale */
	TWIN_FY_FL,  /* forces in units of the axle's static wheel load */
	TWIN_FY_FR,
	TWIN_FY_RL,
	TWIN_FY_RR,
	TWIN_NX
};
enum twin_meas { TWIN_Z_VX = 0, TWIN_Z_R, TWIN_Z_AY, TWIN_NZ };
#define TWIN_NSIG (2 * TWIN_NX + 1)
#define TWIN_GRID_N 48 /* mu's nodes */
#define TWIN_BIASES 3  /* stiffness, shape, sideslip */

/* The car in SI units, double. */
struct twin_car {
	double m, iz, l1, l2, track, h, ratio;
	double c0[2];       /* per tyre, front and rear, N/rad */
	double c_load_sens, relax_len, shape_n;
	int drive;          /* enum vehicle_drive */
	double awd_front, brake_front, roll_front;
	double roll_grad, roll_freq_hz, roll_damping;
};

/* A line z = a + b x learned by a two-state Kalman filter. */
struct twin_line {
	double th[2];       /* a, b */
	double p[2][2];
	double q[2];        /* variance per second */
	double r_var;       /* of a one-second sample */
	double lo[2], hi[2];
	double evidence_s;
};

struct twin_grid {
	double mu[TWIN_GRID_N], logp0[TWIN_GRID_N], p[TWIN_GRID_N];
	/* per axle and node: sum w r^2 / v, sum w r a / v, sum w a a' / v */
	double srr[2][TWIN_GRID_N];
	double sra[2][TWIN_GRID_N][TWIN_BIASES];
	double saa[2][TWIN_GRID_N][TWIN_BIASES][TWIN_BIASES];
	double mean, sd;
};

struct twin {
	struct twin_car car;
	/* tuning */
	double p0_sd[TWIN_NX], q_sd[TWIN_NX], r_sd[TWIN_NZ];
	double mu_min, mu_max, x0_mu, c_min, c_max, v_min, v_resume, dt_max;
	double lin_util_max, mu_gate_nis, mu_used_margin;
	int learn;
	/* the UKF */
	double scale[TWIN_NX];
	double wm[TWIN_NSIG], wc[TWIN_NSIG], gamma;
	double x[TWIN_NX], p[TWIN_NX][TWIN_NX], p0[TWIN_NX][TWIN_NX];
	double lo[TWIN_NX], hi[TWIN_NX];
	int low_speed;
	/* the roll mode */
	double roll_phi, roll_rate, roll_ay_prev, tilt;
	int roll_primed;
	/* the learned zeros */
	struct twin_line yaw_line, steer_line, ay_line;
	/* the friction in use and the steadiness test */
	double mu_used_mps2, mu_peak;
	double ay_lp, ay_rate, yaw_lp, yaw_acc, steer_lp, steer_rate, steady_s;
	/* mu */
	struct twin_grid grid;
	double grid_elapsed_s;
	int grid_steps, grid_gated;
	/* the curve at every node and its regressors, steady state at the last
	 * evidence (ss) and relaxed as the tyres relax (rel) */
	double ss_f[2][TWIN_GRID_N], ss_a[2][TWIN_GRID_N][TWIN_BIASES];
	double rel_f[2][TWIN_GRID_N], rel_a[2][TWIN_GRID_N][TWIN_BIASES];
	double relax_elapsed_s;
	int relax_have;
};

struct twin_output {
	double vg_mps, yaw_rate_rps, beta_rad;
	double fy_n[VEHICLE_WHEEL_N];
	double mu, mu_sd, c_front, c_rear;
	double nis;
	int updated, gated, learning, low_speed;
};

/* Returns 0, -EINVAL (parameters or tuning refused by gripd's own checks)
 * or -ENOTSUP (off the twin's path: Dugoff, the static roll, the ay gain
 * estimated). */
int twin_init(struct twin *t, const struct vehicle_params *veh, const struct observer_tuning *tun);

/* One step.  Returns 0; -EINVAL when an input is missing or out of range or
 * dt is not in (0, dt_max] (the twin has no refusal path: nothing changed);
 * -EDOM when P or S does not factor (no recovery ladder). */
int twin_step(struct twin *t, const struct observer_sample *in, struct twin_output *ret);

#endif
