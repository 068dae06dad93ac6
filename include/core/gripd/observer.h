/* The joint UKF observer of sideslip, lateral tyre forces and road friction
 * (after Cheng et al. 2011): ESP signals in, estimates with their standard
 * deviations out.  Model, scaling and criteria: docs/model.md. */
#ifndef GRIPD_OBSERVER_H
#define GRIPD_OBSERVER_H

#include <stdint.h>

#include "gripd/learn.h"
#include "gripd/mugrid.h"
#include "gripd/real.h"
#include "gripd/roll.h"
#include "gripd/ukf.h"
#include "gripd/vehicle.h"

/* State indices.  The filter works on the scaled state (docs/model.md):
 * Vg in units of OBSERVER_VG_UNIT_MPS, yaw rate in rad/s, beta in rad, each
 * Fy in units of its axle's static wheel load, mu, the two cornering-stiffness
 * scales (the axle's stiffness over the configured one) and the ay gain
 * unitless.  The stiffness scales are slow, learned states: updated only
 * while the tyres are surely linear, otherwise held as consider states whose
 * uncertainty still enters mu's (docs/model.md, "Learning the car"). */
enum observer_state {
	OBS_ST_VG = 0,
	OBS_ST_YAW_RATE,
	OBS_ST_BETA,
	OBS_ST_MU,
	OBS_ST_C_FRONT, /* front cornering stiffness / configured, 1 */
	OBS_ST_C_REAR,  /* rear cornering stiffness / configured, 1 */
	OBS_ST_FY_FL,   /* the forces after what the tyre curve depends on: the */
	OBS_ST_FY_FR,   /* factor's force columns then move only the forces, and */
	OBS_ST_FY_RL,   /* their sigma points share the centre's steady-state */
	OBS_ST_FY_RR,   /* forces (obs_process) */
	OBS_ST_AY_GAIN, /* only when tuning.estimate_ay_gain; otherwise fixed */
	OBS_ST_N
};

#define OBSERVER_VG_UNIT_MPS GD_R(10.0)

/* Measurement rows. */
enum observer_meas {
	OBS_MEAS_VX = 0,  /* longitudinal speed from the wheel speeds, m/s */
	OBS_MEAS_YAW_RATE, /* rad/s */
	OBS_MEAS_AY,      /* m/s^2, as the sensor reads it */
	OBS_MEAS_N
};

_Static_assert(OBS_ST_N <= UKF_NX_MAX, "observer state exceeds UKF_NX_MAX");
_Static_assert(OBS_MEAS_N <= UKF_NZ_MAX, "observer measurement exceeds UKF_NZ_MAX");

/* Filter tuning, all standard deviations in physical units (Vg m/s, yaw rate
 * rad/s, beta rad, forces N, mu and ay gain 1).  Defaults: observer_tuning_defaults. */
struct observer_tuning {
	gd_real x0_mu;                    /* initial friction estimate */
	gd_real p0_sd[OBS_ST_N];          /* initial standard deviations */
	gd_real q_sd_per_sqrt_s[OBS_ST_N]; /* random-walk intensity: sd growth over 1 s */
	gd_real r_sd[OBS_MEAS_N];         /* measurement noise sds */
	gd_real alpha, beta, kappa;       /* sigma-point parameters (alpha 1, beta 2, kappa 0) */
	gd_real mu_min, mu_max;           /* physical range of mu */
	gd_real v_min_mps;                /* below: low-speed hold */
	gd_real v_resume_mps;             /* above (> v_min_mps): filter resumes */
	gd_real dt_max_s;                 /* a longer step is refused (input gap) */
	int estimate_ay_gain;             /* 1: OBS_ST_AY_GAIN is estimated (11 states) */
	/* learning the car (docs/model.md, "Learning the car") */
	int learn;                        /* 1: stiffness and sensor zeros learned online */
	gd_real lin_util_max;             /* stiffness learned while every tyre uses less
	                                     than this share of the lowest plausible grip */
	gd_real c_scale_min, c_scale_max; /* bounds of the stiffness scales */
	gd_real zero_sd[4];               /* prior sds of the sensor zeros, OBS_ZERO_* order */
	gd_real zero_q_sd_per_sqrt_s[4];  /* their random walk: sd growth over 1 s */
	/* honest mu */
	gd_real mu_obs_max_sd;            /* mu observable only with its sd below this */
	gd_real mu_gate_nis;              /* an update whose NIS per measurement row exceeds
	                                     this leaves mu and the stiffness alone (0: none) */
	gd_real mu_used_margin;           /* mu is kept above the friction in use less this */
};

/* The sensor zeros the observer learns (observer_learned, zero_sd). */
enum observer_zero {
	OBS_ZERO_YAW_RATE = 0, /* what the yaw-rate sensor reads at zero yaw rate, rad/s */
	OBS_ZERO_STEER,        /* steering-wheel angle read when the wheels point straight, rad */
	OBS_ZERO_AY,           /* what the ay sensor reads at zero lateral acceleration, m/s^2 */
	OBS_ZERO_AY_GAIN,      /* sensor ay over body ay in a steady turn, 1 (1 + roll gradient) */
	OBS_ZERO_N
};

void observer_tuning_defaults(struct observer_tuning *ret_t);

/* 0, or -EINVAL with *ret_field set to the first bad field's name. */
int observer_tuning_validate(const struct observer_tuning *t, const char **ret_field);

/* One sample of what the daemon gets from the ESP over CAN.  A field whose
 * valid flag is 0, or that is not finite or out of its physical range, is not
 * used. */
struct observer_sample {
	gd_real dt_s;                              /* since the previous step, > 0 */
	gd_real steer_wheel_rad;                   /* steering-wheel angle, left positive */
	gd_real wheel_mps[VEHICLE_WHEEL_N];        /* wheel rolling speeds */
	gd_real yaw_rate_rps;                      /* counter-clockwise positive */
	gd_real ax_mps2, ay_mps2;                  /* body-fixed accelerometer */
	uint8_t steer_valid;
	uint8_t wheel_valid[VEHICLE_WHEEL_N];
	uint8_t yaw_rate_valid;
	uint8_t ax_valid, ay_valid;
};

/* Status bits of one step (observer_output.status). */
enum observer_status_bit {
	OBS_STATUS_RUNNING = 1u << 0,        /* predict ran this step */
	OBS_STATUS_UPDATED = 1u << 1,        /* a measurement update succeeded */
	OBS_STATUS_LOW_SPEED = 1u << 2,      /* low-speed hold: estimates held */
	OBS_STATUS_MU_OBSERVABLE = 1u << 3,  /* the tyre forces carry information on mu */
	OBS_STATUS_INPUT_REJECTED = 1u << 4, /* at least one input field was not used */
	OBS_STATUS_STEP_REFUSED = 1u << 5,   /* dt or steering unusable: nothing done */
	OBS_STATUS_FILTER_RESET = 1u << 6,   /* state re-initialised this step */
	OBS_STATUS_RECOVERED = 1u << 7,      /* the UKF's recovery ladder was used */
	OBS_STATUS_MU_AT_BOUND = 1u << 8,    /* mu held at mu_min or mu_max */
	OBS_STATUS_MU_GATED = 1u << 9,       /* an outlying innovation left mu alone */
	OBS_STATUS_LEARNING = 1u << 10       /* the stiffness was learned this step */
};

struct observer_counters {
	uint32_t steps;             /* observer_step calls */
	uint32_t low_speed_steps;
	uint32_t refused_steps;     /* dt or steering unusable */
	uint32_t rejected_fields;   /* input fields not used (invalid, non-finite, out of range) */
	uint32_t resets;            /* state re-initialisations (resume, recovery) */
	uint32_t update_failures;   /* ukf_update returned an error */
	uint32_t mu_observable_steps;
	uint32_t mu_gated;          /* updates whose innovation was outside mu's gate */
	uint32_t mu_raised;         /* mu raised to the friction in use */
	uint32_t learn_steps;       /* steps that learned the stiffness */
	uint32_t mu_step_capped;    /* updates whose change of mu was capped at its sd */
};

/* What the observer has learned of the car, each with its sd: what a state
 * file keeps across restarts (observer_learned_get / _set). */
enum observer_learned_param {
	OBS_LEARN_C_FRONT = 0,  /* front cornering stiffness / configured, 1 */
	OBS_LEARN_C_REAR,       /* rear cornering stiffness / configured, 1 */
	OBS_LEARN_YAW_ZERO,     /* yaw-rate sensor's zero, rad/s */
	OBS_LEARN_REAR_SPEED_SCALE, /* (rear right - rear left rolling radius) / track, 1/m */
	OBS_LEARN_STEER_ZERO,   /* steering-wheel angle's zero, rad */
	OBS_LEARN_UNDERSTEER,   /* understeer gradient, road-wheel rad per m/s^2 */
	OBS_LEARN_AY_ZERO,      /* ay sensor's zero, m/s^2 */
	OBS_LEARN_AY_GAIN,      /* sensor ay over body ay in a steady turn, 1 */
	OBS_LEARN_N
};

struct observer_learned {
	gd_real value[OBS_LEARN_N];
	gd_real sd[OBS_LEARN_N];
	gd_real evidence_s[OBS_LEARN_N]; /* seconds of driving that informed each */
};

/* Every estimate with its standard deviation. */
struct observer_output {
	gd_real vg_mps, vg_sd_mps;
	gd_real yaw_rate_rps, yaw_rate_sd_rps;
	gd_real beta_rad, beta_sd_rad;
	gd_real fy_n[VEHICLE_WHEEL_N], fy_sd_n[VEHICLE_WHEEL_N];
	gd_real mu, mu_sd;
	gd_real ay_gain, ay_gain_sd;   /* sd 0 when not estimated */
	gd_real mu_used;               /* friction in use: horizontal acceleration / g, a
	                                  lower bound of mu (docs/model.md) */
	gd_real c_front, c_front_sd;   /* stiffness scales (1: as configured) */
	gd_real c_rear, c_rear_sd;
	gd_real mu_info;               /* share of mu's variance removed by this update */
	gd_real nis;                   /* of this step's update; 0 if none */
	int nis_dof;                   /* measurements used; 0 if no update */
	uint32_t status;               /* OBS_STATUS_* bits */
};

/* The observer, on caller storage.  Its UKF keeps a pointer to it: do not
 * copy or move a struct observer after observer_init. */
struct observer {
	struct vehicle_params veh;
	struct observer_tuning tun;
	struct ukf ukf;
	int nx;                        /* OBS_ST_N, or OBS_ST_N - 1 without the ay gain */
	gd_real scale[OBS_ST_N];       /* physical = scale * scaled */
	gd_real inv_scale[OBS_ST_N];
	gd_real q_rate[OBS_ST_N];      /* scaled variance added per second */
	gd_real mu_var_cap;            /* variance of a uniform mu over [mu_min, mu_max] */
	gd_real ay_gain_nominal;       /* 1 + roll gradient (rad/g) */
	struct vehicle_inputs in;      /* this step's inputs, read by the model functions */
	/* the predict's centre: what the tyre curve gave at the mean.  The
	 * sigma points of the forces' columns have the same Vg, r, beta, mu and
	 * stiffness, and reuse it all; those of mu's and the stiffness scales'
	 * columns the same Vg, r and beta, and reuse the slip (and the grip, and
	 * the front forces, as far as they agree: obs_process) */
	struct {
		gd_real key[OBS_ST_FY_FL]; /* the mean's states ahead of the forces */
		gd_real sin_beta, cos_beta;
		gd_real tan_alpha[VEHICLE_WHEEL_N];
		struct vehicle_grip grip;
		gd_real fss_n[VEHICLE_WHEEL_N];
		int valid;
	} centre;
	struct roll_filter roll;       /* the accelerometer's roll tilt */
	gd_real tilt_mps2;             /* this step's tilt, g roll, m/s^2 */
	gd_real q_dt_s;                /* dt the UKF's Q currently holds */
	gd_real pending_dt_s;          /* time of refused steps, added to the next */
	int low_speed;                 /* 1 while holding (and before the first start) */
	/* learning the car (docs/model.md, "Learning the car") */
	struct learn_line zero_yaw;    /* yaw read - rear wheels' yaw = zero + scale vx */
	struct learn_line zero_steer;  /* steering - ratio L r / vx = zero + ratio K ay */
	struct learn_line zero_ay;     /* ay read = zero + gain vx r (steady) */
	struct vehicle_params veh_roll; /* veh with the learned roll gradient */
	gd_real c_var0;                /* prior variance of the stiffness scales */
	gd_real mu_used_mps2;          /* horizontal acceleration, low-passed, m/s^2 */
	gd_real mu_peak;               /* recent peak friction in use (decays) */
	gd_real ay_lp_mps2, ay_rate_mps3; /* steadiness of the turn: low-passed signals */
	gd_real yaw_lp_rps, yaw_rate_rps2; /* and their rates */
	gd_real steer_lp_rad, steer_rate_rps;
	gd_real steady_s;              /* how long the turn (or straight) has been steady */
	gd_real c_evidence_s;          /* seconds of driving that taught the stiffness */
	gd_real mu_gate[OBS_MEAS_N + 1]; /* NIS gates by rows used */
	/* mu's distribution (docs/model.md, "Honest mu"): the UKF holds mu as a
	 * consider state at the grid's mean and variance */
	struct mugrid mu_grid;
	gd_real grid_elapsed_s;        /* since the grid last took evidence */
	uint32_t grid_steps;           /* steps since then */
	int grid_gated;                /* an outlier since then: the next evidence is skipped */
	/* the curve at every node relaxed as the tyres relax (docs/model.md,
	 * "The relaxation lag"): the steady-state force and its regressors at
	 * the last evidence, and their relaxed values */
	struct mugrid_sample relax_ss[MUGRID_AXLES], relax_out[MUGRID_AXLES];
	gd_real relax_elapsed_s;       /* since the relaxed curve was last advanced */
	int relax_have;                /* relax_* hold a curve */
	struct observer_counters n;
	struct observer_output last;
};

/* Returns 0, or -EINVAL (bad parameters or tuning; *ret_field names the
 * first bad field if ret_field is not NULL).  o is caller storage. */
int observer_init(struct observer *o, const struct vehicle_params *veh,
                  const struct observer_tuning *tun, const char **ret_field);

/* One step: inputs derived, predict over in->dt_s, update with the usable
 * measurements.  Always fills *ret (finite values); returns 0, or -EINVAL when
 * the step was refused (dt or steering unusable: estimates held). */
int observer_step(struct observer *o, const struct observer_sample *in,
                  struct observer_output *ret);

/* What has been learned so far (values of a car not yet learned are the
 * configuration's, with the prior sds). */
void observer_learned_get(const struct observer *o, struct observer_learned *ret_l);

/* Starts from what a previous run learned.  Returns 0, or -ERANGE (nothing
 * changed) when a value or sd is not finite or outside its bounds. */
int observer_learned_set(struct observer *o, const struct observer_learned *l);

/* Back to the initial state and covariance (counted as a reset; what was
 * learned is kept). */
void observer_reset(struct observer *o);

/* The counters, cumulative since init. */
const struct observer_counters *observer_counters(const struct observer *o);

#endif
