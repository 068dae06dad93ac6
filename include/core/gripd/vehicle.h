/* The observer's vehicle model: parameters, tyres, four-wheel dynamics
 * in (Vg, yaw rate, sideslip) and the model inputs derived from ESP signals.
 * Equations and their derivation: docs/model.md. */
#ifndef GRIPD_VEHICLE_H
#define GRIPD_VEHICLE_H

#include "gripd/real.h"

/* Wheels in the paper's numbering: first digit axle (1 front, 2 rear), second
 * side (1 left, 2 right).  ISO 8855 axes: x forward, y left, z up. */
enum vehicle_wheel {
	VEHICLE_WHEEL_FL = 0, /* front left */
	VEHICLE_WHEEL_FR,     /* front right */
	VEHICLE_WHEEL_RL,     /* rear left */
	VEHICLE_WHEEL_RR,     /* rear right */
	VEHICLE_WHEEL_N,
	VEHICLE_WHEEL_INVALID = -1
};

enum vehicle_drive {
	VEHICLE_DRIVE_FWD = 0,
	VEHICLE_DRIVE_RWD,
	VEHICLE_DRIVE_AWD,
	VEHICLE_DRIVE_X_MAX,
	VEHICLE_DRIVE_INVALID = -1
};

/* The steady-state lateral tyre curve (docs/model.md, "Lateral tyre force"). */
enum vehicle_tyre {
	VEHICLE_TYRE_ALGEBRAIC = 0, /* c tan a / (1 + |c tan a / (mu Fz)|^n)^(1/n) */
	VEHICLE_TYRE_DUGOFF,        /* the paper's: linear to mu Fz / 2 */
	VEHICLE_TYRE_X_MAX,
	VEHICLE_TYRE_INVALID = -1
};

#define VEHICLE_G_MPS2 GD_R(9.80665) /* standard gravity */
#define VEHICLE_MIN_LOAD_N GD_R(1e-3)  /* a wheel load below this is a lifted wheel */
#define VEHICLE_MIN_GRIP_N GD_R(1e-9)  /* a grip mu Fz below this is none */
/* The share of its lateral force a tyre keeps however hard it brakes or
 * drives: ABS and traction control hold the slip near the peak, where a
 * passenger tyre still gives about a third of its grip laterally (chosen,
 * docs/model.md "Combined slip"). */
#define VEHICLE_LAT_GRIP_MIN_SHARE GD_R(0.3)

/* Everything the model needs to know about the car.  Defaults (see
 * vehicle_params_defaults and docs/model.md): a VW Golf 7-class front-driven
 * hatchback with a driver on board. */
struct vehicle_params {
	gd_real mass_kg;                  /* 1400: 1300 kg kerb + 75 kg driver + fuel */
	gd_real yaw_inertia_kgm2;         /* 2200: dynamic index Iz/(m L1 L2) ~ 0.95 */
	gd_real l1_m;                     /* 1.030: CG to front axle (61 % on the front) */
	gd_real l2_m;                     /* 1.607: CG to rear axle (wheelbase 2.637) */
	gd_real track_m;                  /* 1.535: mean of front 1.549 and rear 1.520 */
	gd_real cg_height_m;              /* 0.55 */
	gd_real steering_ratio;           /* 15.0: steering-wheel angle / road-wheel angle */
	gd_real c_front_npr;              /* 60000: cornering stiffness per front tyre, N/rad */
	gd_real c_rear_npr;               /* 55000: cornering stiffness per rear tyre, N/rad */
	gd_real c_load_sens;              /* 0.5: dC/C per dFz/Fz0 (0: C independent of load) */
	gd_real relax_len_m;              /* 0.40: tyre relaxation length */
	gd_real tyre_shape;               /* 3: the algebraic curve's n (1..10), unitless */
	enum vehicle_tyre tyre;           /* ALGEBRAIC (next to drive: no padding) */
	enum vehicle_drive drive;         /* FWD */
	gd_real awd_front_share;          /* 0.5: share of drive force on the front axle (AWD) */
	gd_real brake_front_share;        /* 0.70: share of brake force on the front axle */
	gd_real roll_front_share;         /* 0.60: share of lateral load transfer on the front */
	gd_real roll_gradient_rad_per_g;  /* 0.070 (4 deg/g): body roll per g of ay */
	gd_real roll_freq_hz;             /* 1.8: the roll mode's natural frequency (0: static) */
	gd_real roll_damping;             /* 0.5: its damping ratio */
};

/* The defaults above. */
void vehicle_params_defaults(struct vehicle_params *ret_p);

/* 0, or -EINVAL with *ret_field (if not NULL) set to the name of the first
 * bad field (a static string, e.g. "mass_kg"). */
int vehicle_params_validate(const struct vehicle_params *p, const char **ret_field);

/* The tyre curves and the model's step below are the out-of-line form of
 * what the observer inlines (src/core/vehicle_model.h): libgripd's vehicle
 * model for an embedder (a simulation, a study of the tyre curves), and
 * what test_vehicle checks the model's physics on.  Nothing in gripd's
 * programs calls them. */

/* Dugoff lateral force, N, for cornering stiffness c_npr, the tangent of the
 * slip angle and the available grip mu*Fz (N).  Linear (c tan a) while
 * |c tan a| <= mu Fz / 2, tends to mu Fz; 0 at tan a = 0; odd in tan a. */
gd_real vehicle_dugoff_fy(gd_real c_npr, gd_real tan_alpha, gd_real mu_fz_n);

/* The algebraic saturation curve, N: Fy = c tan a / (1 + |c tan a / (mu Fz)|^n)^(1/n)
 * for shape n >= 1.  Slope c at a = 0 and the curve departs from it only as
 * |tan a|^(n+1); tends to mu Fz, monotonic, odd in tan a; 0 if mu Fz is
 * below VEHICLE_MIN_GRIP_N. */
gd_real vehicle_algebraic_fy(gd_real c_npr, gd_real tan_alpha, gd_real mu_fz_n, gd_real n);

/* The lateral force of the tyre p selects (p->tyre, p->tyre_shape), N. */
gd_real vehicle_tyre_fy(const struct vehicle_params *p, gd_real c_npr, gd_real tan_alpha,
                        gd_real mu_fz_n);

/* The model state in physical units. */
struct vehicle_state {
	gd_real vg_mps;                   /* speed of the CG, m/s */
	gd_real yaw_rate_rps;             /* rad/s, counter-clockwise positive */
	gd_real beta_rad;                 /* sideslip at the CG, atan(vy/vx) */
	gd_real fy_n[VEHICLE_WHEEL_N];    /* lateral force in each wheel's frame, N */
};

/* What the ESP signals give the model for one step, computed once per step
 * (vehicle_inputs_compute) and then shared by every sigma point. */
struct vehicle_inputs {
	gd_real delta_rad;                /* road-wheel angle of both front wheels */
	gd_real sin_delta, cos_delta, tan_delta;
	gd_real fz_n[VEHICLE_WHEEL_N];    /* vertical loads, >= 0 */
	gd_real c_npr[VEHICLE_WHEEL_N];   /* cornering stiffness at that load */
	gd_real inv_fz_n[VEHICLE_WHEEL_N]; /* 1 / fz_n, 1/N (0 for a lifted wheel) */
	gd_real fx_n[VEHICLE_WHEEL_N];    /* longitudinal force in each wheel's frame */
	gd_real fx_sq_n2[VEHICLE_WHEEL_N]; /* its square, N^2 (the friction ellipse) */
	gd_real fx_body_x_n, fx_body_y_n; /* the fx_n's body-frame X and Y, N */
	gd_real fx_body_mz_nm;            /* and their yaw moment about the CG, N m */
	gd_real dt_s;
	gd_real per_mass;                 /* 1 / m, 1/kg */
	gd_real dt_per_mass;              /* dt / m, s/kg */
	gd_real dt_per_yaw_inertia;       /* dt / Iz, s/(kg m^2) */
	gd_real relax_keep;               /* exp(-V dt / sigma): share of Fy - Fy_ss kept */
	gd_real relax_mean;               /* (1 - relax_keep) / (V dt / sigma): step mean */
};

/* The four tyres' grip at one friction mu, for one step's inputs: the
 * friction ellipse's factor on the lateral force (docs/model.md, "Combined
 * slip"), mu Fz (N) and 1 / (mu Fz) (1/N). */
struct vehicle_grip {
	gd_real e[VEHICLE_WHEEL_N];
	gd_real g_n[VEHICLE_WHEEL_N];
	gd_real inv_g[VEHICLE_WHEEL_N];
};

/* Inputs for one step of dt_s from the steering-wheel angle (rad), the
 * measured ax, ay (m/s^2, ay as the sensor reads it, body roll included) and
 * the speed used for the tyre relaxation (m/s, the wheel speeds'). */
void vehicle_inputs_compute(const struct vehicle_params *p, gd_real steer_wheel_rad,
                            gd_real ax_mps2, gd_real ay_mps2, gd_real relax_speed_mps,
                            gd_real dt_s, struct vehicle_inputs *ret_in);

/* The same with the accelerometer's tilt given (tilt_mps2, what the sensor
 * reads above the body's ay: roll_filter_step); vehicle_inputs_compute is
 * this with the static tilt ay rho / (1 + rho). */
void vehicle_inputs_compute_tilt(const struct vehicle_params *p, gd_real steer_wheel_rad,
                                 gd_real ax_mps2, gd_real ay_mps2, gd_real tilt_mps2,
                                 gd_real relax_speed_mps, gd_real dt_s,
                                 struct vehicle_inputs *ret_in);

/* Static vertical load of one wheel on axle 0 (front) or 1 (rear), N. */
gd_real vehicle_static_wheel_load_n(const struct vehicle_params *p, int axle);

/* Steady-state (relaxed) forces of the four tyres (p->tyre) for state x, inputs
 * in and friction mu. */
void vehicle_tyre_forces(const struct vehicle_params *p, const struct vehicle_inputs *in,
                         const struct vehicle_state *x, gd_real mu, gd_real ret_fy_ss_n[VEHICLE_WHEEL_N]);

/* One step of the model: x advanced by in->dt_s with friction mu.  The slip
 * angles use x's speed; the caller keeps vg_mps above a few m/s. */
void vehicle_step(const struct vehicle_params *p, const struct vehicle_inputs *in, gd_real mu,
                  struct vehicle_state *x);

/* Speed estimate at the CG's longitudinal axis (vx, m/s) from the four wheel
 * speeds (m/s, rolling speed of each wheel), the measured yaw rate, the
 * current sideslip estimate and ax.  valid_mask bit w set for a usable wheel
 * speed.  Each speed is first moved to the CG (track and steer geometry), then
 * the robust choice: braking -> mean of the two fastest, driving -> the
 * undriven axle (AWD: the two slowest), otherwise the median.  Returns the
 * number of wheels used (0: *ret_vx_mps untouched). */
int vehicle_vx_from_wheels(const struct vehicle_params *p, const struct vehicle_inputs *in,
                           const gd_real wheel_mps[VEHICLE_WHEEL_N], unsigned valid_mask,
                           gd_real yaw_rate_rps, gd_real beta_rad, gd_real ax_mps2,
                           gd_real *ret_vx_mps);

/* sin and cos of a small angle (|a| <= 0.5 rad by polynomial, libm beyond). */
void vehicle_sincos(gd_real a, gd_real *ret_s, gd_real *ret_c);

#endif
