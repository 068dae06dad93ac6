/* The robot driver: preview path follower (curvature feed-forward plus
 * preview-error feedback) through a lagged, rate- and angle-limited steering
 * actuator, and a PI speed controller with drive and brake distribution. */
#ifndef SIM_DRIVER_H
#define SIM_DRIVER_H

#include "sim_path.h"
#include "sim_vehicle.h"

#define SIM_SPEED_POINTS_MAX 32

/* Target speed over time: linear between points, constant after the last. */
struct sim_speed_profile {
	int n;
	double t_s[SIM_SPEED_POINTS_MAX];
	double v_mps[SIM_SPEED_POINTS_MAX];
};

/* Open-loop sine steer (instead of the path) between t0 and t0 + cycles/f. */
struct sim_sine_steer {
	int enabled;
	double t0_s;
	double amp_swa_rad;     /* steering-wheel amplitude */
	double freq_hz;
	int cycles;
};

struct sim_driver_params {
	double preview_min_m;       /* preview distance = min + time * speed */
	double preview_time_s;
	double ff_time_s;           /* curvature feed-forward looks this far ahead */
	double understeer_est_rad_per_mps2; /* the driver's idea of the car's understeer gradient */
	double actuator_lag_s;      /* first-order lag of the steering actuator */
	double swa_rate_max_radps;  /* steering-wheel rate limit */
	double swa_max_rad;         /* steering-wheel angle limit */
	double speed_kp_per_s;      /* PI speed control, m/s^2 per m/s */
	double speed_ki_per_s2;
};

struct sim_driver {
	struct sim_driver_params par;
	double delta_rad;           /* actuator output, road-wheel angle */
	double speed_int_mps;       /* speed error integral, m */
	double q;                   /* path parameter of the nearest point */
	double lat_err_m;           /* signed distance of the CG from the path (left of it positive) */
};

void sim_driver_default_params(struct sim_driver_params *p);
void sim_driver_init(struct sim_driver *d, const struct sim_driver_params *par, double q0);
double sim_speed_profile_at(const struct sim_speed_profile *sp, double t_s, double *ret_accel_mps2);
/* One control step of dt_s at time t_s: updates the actuator and fills the
 * steering angles and longitudinal force commands of *in (mu untouched). */
void sim_driver_step(struct sim_driver *d, const struct sim_vehicle_params *vp, const struct sim_path *path,
		     const struct sim_speed_profile *sp, const struct sim_sine_steer *sine,
		     const double x[SIM_STATE_N], double t_s, double dt_s, struct sim_vehicle_input *in);
/* The speed control alone, toward v_ref (m/s) with the feed-forward
 * acceleration a_ff (m/s^2): fills the longitudinal force commands of *in. */
void sim_driver_speed(struct sim_driver *d, const struct sim_vehicle_params *vp, double v_ref, double a_ff,
		      const double x[SIM_STATE_N], double dt_s, struct sim_vehicle_input *in);

#endif
