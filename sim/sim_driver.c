/* The robot driver: path following and speed control for the truth vehicle. */
#include "sim_driver.h"

#include <math.h>

#define SIM_G 9.80665

void sim_driver_default_params(struct sim_driver_params *p)
{
	/* Chosen, not measured: a steering robot is quicker than a human (human
	 * drivers reach 500-1000 deg/s on a lane change). */
	p->preview_min_m = 3.0;
	p->preview_time_s = 0.6;
	p->ff_time_s = 0.12;
	p->understeer_est_rad_per_mps2 = 1.4e-3;
	p->actuator_lag_s = 0.05;
	p->swa_rate_max_radps = 800.0 * M_PI / 180.0;
	p->swa_max_rad = 540.0 * M_PI / 180.0;
	p->speed_kp_per_s = 1.5;
	p->speed_ki_per_s2 = 0.3;
}

void sim_driver_init(struct sim_driver *d, const struct sim_driver_params *par, double q0)
{
	d->par = *par;
	d->delta_rad = 0.0;
	d->speed_int_mps = 0.0;
	d->q = q0;
	d->lat_err_m = 0.0;
}

double sim_speed_profile_at(const struct sim_speed_profile *sp, double t_s, double *ret_accel_mps2)
{
	*ret_accel_mps2 = 0.0;
	if (sp->n <= 0)
		return 0.0;
	if (t_s <= sp->t_s[0])
		return sp->v_mps[0];
	for (int i = 1; i < sp->n; i++) {
		if (t_s < sp->t_s[i]) {
			double dt = sp->t_s[i] - sp->t_s[i - 1];
			double a = (sp->v_mps[i] - sp->v_mps[i - 1]) / dt;
			*ret_accel_mps2 = a;
			return sp->v_mps[i - 1] + a * (t_s - sp->t_s[i - 1]);
		}
	}
	return sp->v_mps[sp->n - 1];
}

static double wrap_pi(double a)
{
	while (a > M_PI)
		a -= 2.0 * M_PI;
	while (a < -M_PI)
		a += 2.0 * M_PI;
	return a;
}

static double path_steer(struct sim_driver *d, const struct sim_vehicle_params *vp, const struct sim_path *path,
			 const double x[SIM_STATE_N])
{
	const struct sim_driver_params *p = &d->par;
	double v = fmax(x[SIM_VX_MPS], 1.0);
	double l = sim_vehicle_wheelbase(vp);
	struct sim_path_point c, ff;
	d->q = sim_path_closest(path, x[SIM_X_M], x[SIM_Y_M], d->q);
	sim_path_point(path, d->q, &c);
	/* lateral error: the CG's offset from the path, along the path's normal */
	double ex = x[SIM_X_M] - c.x_m, ey = x[SIM_Y_M] - c.y_m;
	d->lat_err_m = -sin(c.heading_rad) * ex + cos(c.heading_rad) * ey;
	double course = x[SIM_PSI_RAD] + atan2(x[SIM_VY_MPS], x[SIM_VX_MPS]);
	double e_head = wrap_pi(c.heading_rad - course);
	double ld = p->preview_min_m + p->preview_time_s * v;
	/* the path's offset at the preview point, linearised: what the car would
	 * miss by holding its course */
	double e_prev = -d->lat_err_m + ld * e_head;
	sim_path_point(path, d->q + p->ff_time_s * v / c.ds_dq, &ff);
	double gain = l + p->understeer_est_rad_per_mps2 * v * v;
	return gain * (ff.curvature_per_m + 2.0 * e_prev / (ld * ld));
}

void sim_driver_speed(struct sim_driver *d, const struct sim_vehicle_params *vp, double v_ref, double a_ff,
		      const double x[SIM_STATE_N], double dt_s, struct sim_vehicle_input *in)
{
	const struct sim_driver_params *p = &d->par;
	double v = x[SIM_VX_MPS];
	double err = v_ref - v;
	d->speed_int_mps += err * dt_s;
	double lim = 2.0 / fmax(p->speed_ki_per_s2, 1e-6); /* anti-windup: at most 2 m/s^2 from the integral */
	d->speed_int_mps = fmax(-lim, fmin(lim, d->speed_int_mps));
	double a_cmd = a_ff + p->speed_kp_per_s * err + p->speed_ki_per_s2 * d->speed_int_mps;
	double m = vp->mass_kg;
	double resist = 0.5 * vp->air_density_kg_m3 * vp->cda_m2 * v * fabs(v) + vp->rolling_resistance * m * SIM_G;
	double f = m * a_cmd + resist;
	double front, rear;
	if (f >= 0.0) {
		front = vp->drive_front_share;
		rear = 1.0 - vp->drive_front_share;
	} else {
		front = vp->brake_front_share;
		rear = 1.0 - vp->brake_front_share;
	}
	in->fx_cmd_n[SIM_FL] = in->fx_cmd_n[SIM_FR] = 0.5 * front * f;
	in->fx_cmd_n[SIM_RL] = in->fx_cmd_n[SIM_RR] = 0.5 * rear * f;
}

void sim_driver_step(struct sim_driver *d, const struct sim_vehicle_params *vp, const struct sim_path *path,
		     const struct sim_speed_profile *sp, const struct sim_sine_steer *sine,
		     const double x[SIM_STATE_N], double t_s, double dt_s, struct sim_vehicle_input *in)
{
	const struct sim_driver_params *p = &d->par;

	/* steering */
	double delta_cmd = path_steer(d, vp, path, x);
	if (sine && sine->enabled && t_s >= sine->t0_s && t_s < sine->t0_s + sine->cycles / sine->freq_hz)
		delta_cmd = sine->amp_swa_rad * sin(2.0 * M_PI * sine->freq_hz * (t_s - sine->t0_s)) / vp->steer_ratio;
	else if (sine && sine->enabled && t_s >= sine->t0_s)
		delta_cmd = 0.0; /* hands fixed straight after the sine */
	double dmax = p->swa_max_rad / vp->steer_ratio;
	delta_cmd = fmax(-dmax, fmin(dmax, delta_cmd));
	double rate = (delta_cmd - d->delta_rad) / p->actuator_lag_s;
	double rmax = p->swa_rate_max_radps / vp->steer_ratio;
	rate = fmax(-rmax, fmin(rmax, rate));
	d->delta_rad += rate * dt_s;
	in->delta_rad[SIM_FL] = in->delta_rad[SIM_FR] = d->delta_rad;
	in->delta_rad[SIM_RL] = in->delta_rad[SIM_RR] = 0.0;

	/* speed */
	double a_ff;
	double v_ref = sim_speed_profile_at(sp, t_s, &a_ff);
	sim_driver_speed(d, vp, v_ref, a_ff, x, dt_s, in);
}
