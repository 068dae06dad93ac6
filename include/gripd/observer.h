/* The joint UKF observer of sideslip, lateral tyre forces and road friction
 * (after Cheng et al. 2011): ESP signals in, estimates with their standard
 * deviations out.  Model, scaling and criteria: docs/model.md. */
#ifndef GRIPD_OBSERVER_H
#define GRIPD_OBSERVER_H

#include <stdint.h>

#include "gripd/real.h"
#include "gripd/roll.h"
#include "gripd/ukf.h"
#include "gripd/vehicle.h"

/* State indices.  The filter works on the scaled state (docs/model.md):
 * Vg in units of OBSERVER_VG_UNIT_MPS, yaw rate in rad/s, beta in rad, each
 * Fy in units of its axle's static wheel load, mu and the ay gain unitless. */
enum observer_state {
	OBS_ST_VG = 0,
	OBS_ST_YAW_RATE,
	OBS_ST_BETA,
	OBS_ST_FY11,
	OBS_ST_FY12,
	OBS_ST_FY21,
	OBS_ST_FY22,
	OBS_ST_MU,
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
	gd_real mu_obs_min_info;          /* observable when one update removes at least
	                                     this share of mu's variance */
	int estimate_ay_gain;             /* 1: OBS_ST_AY_GAIN is estimated (9 states) */
};

void observer_tuning_defaults(struct observer_tuning *ret_t);

/* 0, or -EINVAL with *ret_field set to the first bad field's name. */
int observer_tuning_validate(const struct observer_tuning *t, const char **ret_field);

/* One sample of what the daemon gets from the ESP over CAN.  A field whose
 * valid flag is 0, or that is not finite or out of its physical range, is not
 * used. */
struct observer_input {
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
	OBS_STATUS_MU_AT_BOUND = 1u << 8     /* mu held at mu_min or mu_max */
};

struct observer_counters {
	uint32_t steps;             /* observer_step calls */
	uint32_t low_speed_steps;
	uint32_t refused_steps;     /* dt or steering unusable */
	uint32_t rejected_fields;   /* input fields not used (invalid, non-finite, out of range) */
	uint32_t resets;            /* state re-initialisations (resume, recovery) */
	uint32_t update_failures;   /* ukf_update returned an error */
	uint32_t mu_sd_capped;      /* mu's variance capped at the range's */
	uint32_t mu_observable_steps;
};

/* Every estimate with its standard deviation. */
struct observer_output {
	gd_real vg_mps, vg_sd_mps;
	gd_real yaw_rate_rps, yaw_rate_sd_rps;
	gd_real beta_rad, beta_sd_rad;
	gd_real fy_n[VEHICLE_WHEEL_N], fy_sd_n[VEHICLE_WHEEL_N];
	gd_real mu, mu_sd;
	gd_real ay_gain, ay_gain_sd;   /* sd 0 when not estimated */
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
	struct roll_filter roll;       /* the accelerometer's roll tilt */
	gd_real tilt_mps2;             /* this step's tilt, g roll, m/s^2 */
	gd_real q_dt_s;                /* dt the UKF's Q currently holds */
	gd_real pending_dt_s;          /* time of refused steps, added to the next */
	int low_speed;                 /* 1 while holding (and before the first start) */
	struct observer_counters n;
	uint32_t ukf_recoveries_seen;
	uint32_t ukf_resets_seen;
	struct observer_output last;
};

/* Returns 0, or -EINVAL (bad parameters or tuning; *ret_field names the
 * first bad field if ret_field is not NULL).  o is caller storage. */
int observer_init(struct observer *o, const struct vehicle_params *veh,
                  const struct observer_tuning *tun, const char **ret_field);

/* One step: inputs derived, predict over in->dt_s, update with the usable
 * measurements.  Always fills *ret (finite values); returns 0, or -EINVAL when
 * the step was refused (dt or steering unusable: estimates held). */
int observer_step(struct observer *o, const struct observer_input *in,
                  struct observer_output *ret);

/* Back to the initial state and covariance (counted as a reset). */
void observer_reset(struct observer *o);

/* The counters, cumulative since init. */
const struct observer_counters *observer_counters(const struct observer *o);

#endif
