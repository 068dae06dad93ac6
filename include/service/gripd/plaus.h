/* Plausibility of the inputs against each other and of the estimate against physics: yaw rate
 * against the rear wheels and against ay/v, the wheel speeds against each other, the steering's
 * sign against the yaw rate's, bounds on beta and Vg (docs/daemon.md, "Plausibility"). */
#ifndef GRIPD_PLAUS_H
#define GRIPD_PLAUS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/diag.h"

/* The checks; each has a status bit in the estimate frames (service.h). */
enum plaus_check {
	PLAUS_YAW_WHEELS = 0, /* yaw rate against (rear right - rear left) / track */
	PLAUS_YAW_AY,         /* yaw rate against ay / v */
	PLAUS_WHEELS,         /* each wheel speed against the other three */
	PLAUS_STEER_SIGN,     /* steering angle's sign against the yaw rate's, steady cornering */
	PLAUS_BOUNDS,         /* |beta| and Vg within physical bounds, Vg within the wheel speeds */
	PLAUS_STEER_YAW,      /* the yaw rate the steering predicts (steady state), steady cornering */
	PLAUS_STUCK,          /* an input frozen while what implies its movement moves */
	PLAUS_YAW_JOINT,      /* the yaw rate beyond half the tolerance of each of the three above */
	PLAUS_X_MAX,
	PLAUS_INVALID = -1
};

/* Thresholds ([Plausibility] in gripd.conf(5); where each default comes
 * from: plaus_config_defaults and docs/daemon.md). SI units. */
struct plaus_config {
	bool enabled;               /* Enable=: no: every check skipped */
	double min_speed_mps;       /* MinSpeed=: below it nothing but the bounds is checked */
	double ax_max_mps2;         /* AccelMax=: |ax| above it (wheel slip): wheel checks skipped */
	double yaw_tol_rps;         /* YawRateTolerance=: yaw-rate sensor zero and resolution */
	double yaw_rel_tol;         /* YawRateRelTolerance=: share of |yaw rate| */
	double radius_tol;          /* WheelRadiusTolerance=: rear tyres' rolling radii may differ by this share */
	double ay_tol_mps2;         /* AccelYTolerance=: road bank, sensor zero */
	double ay_rel_tol;          /* AccelYRelTolerance=: share of |v r| (roll tilt, gain) */
	double wheel_tol_mps;       /* WheelSpeedTolerance= */
	double wheel_rel_tol;       /* WheelSpeedRelTolerance=: share of the speed (tyre sizes, slip) */
	double steer_min_rad;       /* SteerSignMinAngle=: steering-wheel angle judged for its sign */
	double yaw_min_rps;         /* SteerSignMinYawRate=: yaw rate judged for its sign */
	double beta_max_rad;        /* BetaMax= */
	double vg_max_mps;          /* VgMax= */
	double stiff_tol;           /* StiffnessTolerance=: the configured cornering stiffnesses' share of error */
	double steer_yaw_rel_tol;   /* SteerYawRelTolerance=: steering ratio, compliance and Ackermann */
	int64_t stuck_us;           /* StuckTime=: an input unchanged this long while its witness moves */
	int64_t trip_us;            /* TripTime=: failing this long trips a check (bounds: at once) */
	int64_t clear_us;           /* ClearTime=: passing this long clears it again */
};

/* One filter step's view: the decoded inputs (SI, ISO 8855, as the
 * observer got them) and the estimate. A false _ok skips what needs it. */
struct plaus_input {
	double steer_wheel_rad;     /* steering-wheel angle, left positive */
	double wheel_mps[4];        /* FL, FR, RL, RR (wheels 11, 12, 21, 22) */
	double yaw_rate_rps;        /* counter-clockwise positive */
	double ax_mps2, ay_mps2;
	bool steer_ok, wheel_ok[4], yaw_ok, ax_ok, ay_ok;
	double vg_mps, beta_rad;    /* the estimate */
	bool est_ok;                /* the filter ran and updated (not held, not low speed) */
	/* what the observer learned (observer_learned_get), with sds: */
	double yaw_zero_rps, yaw_zero_sd_rps;       /* the yaw-rate sensor's zero */
	double steer_zero_rad, steer_zero_sd_rad;   /* the steering-wheel angle's zero */
	double understeer, understeer_sd;           /* the understeer gradient, road-wheel rad per m/s^2 */
};

/* The car as configured ([Vehicle]): what the steady-state single-track
 * relation needs. */
struct plaus_vehicle {
	double track_m;             /* rear track */
	double l1_m, l2_m;          /* CG to the front and to the rear axle */
	double mass_kg;
	double steering_ratio;      /* steering-wheel angle / road-wheel angle */
	double c_front_npr, c_rear_npr; /* cornering stiffness per tyre, N/rad */
};

/* The inputs the frozen-value check watches, each against a witness: a
 * signal whose movement implies this one's. */
enum plaus_frozen {
	PLAUS_FZ_YAW = 0,           /* witness: the rear wheels' speed difference / track */
	PLAUS_FZ_AY,                /* witness: v r */
	PLAUS_FZ_AX,                /* witness: the wheels' dv/dt */
	PLAUS_FZ_STEER,             /* witness: the steering angle v, r and ay imply */
	PLAUS_FZ_WHEEL_FL,          /* witness of each wheel: the mean of the other three */
	PLAUS_FZ_WHEEL_FR,
	PLAUS_FZ_WHEEL_RL,
	PLAUS_FZ_WHEEL_RR,
	PLAUS_FZ_N
};

struct plaus_frozen_state {
	double value;               /* the input's last value (bit-identical repeats count) */
	int64_t since_us;           /* when it last changed; INT64_MIN: not watched */
	double w_lo, w_hi;          /* the witness's range since then */
};

struct plaus_counters {
	uint32_t trips[PLAUS_X_MAX];      /* times each check tripped */
	uint32_t failed_steps[PLAUS_X_MAX]; /* steps each check failed (tripped or not yet) */
	uint32_t tripped_steps[PLAUS_X_MAX]; /* steps each check was tripped */
};

struct plaus_state {
	int64_t fail_since_us;      /* start of the current failing run; INT64_MIN: none */
	int64_t pass_since_us;      /* start of the current passing run; INT64_MIN: none */
	bool tripped;
};

/* Caller storage; plaus_init fills it. */
struct plaus {
	struct plaus_config cfg;
	struct plaus_vehicle veh;
	double k_lo, k_hi;          /* understeer gradient's band, road-wheel rad per m/s^2 */
	double k_nom;               /* ... as configured */
	struct plaus_state st[PLAUS_X_MAX];
	double yaw_lp_rps;          /* yaw rate low-passed (steadiness, transient allowance) */
	double steer_lp_rad;        /* steering angle low-passed over the same time */
	double w_lp[PLAUS_FZ_N];    /* the witnesses, low-passed */
	double v_lp_mps;            /* the median wheel speed low-passed (the ax witness) */
	bool w_have;                /* the witnesses have been seeded */
	struct plaus_frozen_state fz[PLAUS_FZ_N];
	int64_t last_us;            /* previous step; INT64_MIN: none yet */
	struct plaus_counters n;
};

void plaus_config_defaults(struct plaus_config *ret);

/* 0, or -EINVAL with *err (may be NULL) saying "bad value of <key>" for the
 * first bad field's [Plausibility] key (no file or position: the caller
 * knows where the configuration came from). */
int plaus_config_validate(const struct plaus_config *c, struct diag *err);

/* 0, or -EINVAL (bad config or vehicle; *p untouched). */
int plaus_init(struct plaus *p, const struct plaus_config *c, const struct plaus_vehicle *veh);

/* One step at t_us: returns the tripped checks, bit (1u << enum plaus_check). */
uint32_t plaus_step(struct plaus *p, const struct plaus_input *in, int64_t t_us);

/* "plausibility: yaw_wheels=trips/failed/tripped ..." into buf (snprintf's return). */
int plaus_counters_format(const struct plaus_counters *n, char *buf, size_t size);

#endif
