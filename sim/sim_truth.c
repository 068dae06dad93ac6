/* The truth run of a scenario. */
#include "sim_truth.h"

#include <math.h>

static void update_out(struct sim_truth *t)
{
	double dx[SIM_STATE_N];
	sim_vehicle_deriv(&t->vp, &t->in, t->x, dx, &t->out);
}

static void road_under_wheels(struct sim_truth *t)
{
	double c = cos(t->x[SIM_PSI_RAD]), s = sin(t->x[SIM_PSI_RAD]);
	for (int w = 0; w < SIM_WHEEL_N; w++) {
		double px, py;
		sim_vehicle_wheel_pos(&t->vp, (enum sim_wheel)w, &px, &py);
		double xe = t->x[SIM_X_M] + c * px - s * py;
		double ye = t->x[SIM_Y_M] + s * px + c * py;
		t->in.mu[w] = sim_road_mu(&t->sc.road, xe, ye);
	}
}

void sim_truth_init(struct sim_truth *t, const struct sim_vehicle_params *vp,
		    const struct sim_driver_params *dp, const struct sim_scenario *sc)
{
	t->vp = *vp;
	t->sc = *sc;
	struct sim_path_point p0;
	sim_path_point(&sc->path, sc->start_q, &p0);
	double a;
	double v0 = sim_speed_profile_at(&sc->speed, 0.0, &a);
	sim_vehicle_init_state(t->x, p0.x_m, p0.y_m, p0.heading_rad, v0);
	sim_driver_init(&t->drv, dp, sc->start_q);
	for (int w = 0; w < SIM_WHEEL_N; w++) {
		t->in.delta_rad[w] = 0.0;
		t->in.fx_cmd_n[w] = 0.0;
	}
	road_under_wheels(t);
	t->brake_force_n = 0.0;
	t->swa_rate_radps = 0.0;
	t->t_us = 0;
	t->t0_us = 0;
	update_out(t);
}

void sim_truth_switch(struct sim_truth *t, const struct sim_scenario *sc)
{
	struct sim_path_point now, p0;
	sim_path_point(&t->sc.path, t->drv.q, &now);
	double e_head = t->x[SIM_PSI_RAD] - now.heading_rad;
	double lat = t->drv.lat_err_m;
	t->sc = *sc;
	sim_path_point(&sc->path, sc->start_q, &p0);
	t->x[SIM_X_M] = p0.x_m - sin(p0.heading_rad) * lat;
	t->x[SIM_Y_M] = p0.y_m + cos(p0.heading_rad) * lat;
	t->x[SIM_PSI_RAD] = p0.heading_rad + atan2(sin(e_head), cos(e_head));
	t->drv.q = sc->start_q;
	t->t0_us = t->t_us;
	road_under_wheels(t);
	update_out(t);
}

/* The step after the driver filled t->in (d0: the road-wheel angle before). */
static void advance(struct sim_truth *t, double d0, double dt)
{
	double fsum = 0.0;
	for (int w = 0; w < SIM_WHEEL_N; w++)
		fsum += t->in.fx_cmd_n[w];
	t->brake_force_n = fsum < 0.0 ? -fsum : 0.0;
	t->swa_rate_radps = (t->drv.delta_rad - d0) * t->vp.steer_ratio / dt;
	sim_vehicle_step(&t->vp, &t->in, t->x, dt);
	t->t_us += SIM_TRUTH_DT_US;
	update_out(t);
}

void sim_truth_step(struct sim_truth *t)
{
	double dt = SIM_TRUTH_DT_US * 1e-6;
	double d0 = t->drv.delta_rad;
	road_under_wheels(t);
	sim_driver_step(&t->drv, &t->vp, &t->sc.path, &t->sc.speed, &t->sc.sine, t->x,
			(double)(t->t_us - t->t0_us) * 1e-6, dt, &t->in);
	advance(t, d0, dt);
}

void sim_truth_step_open(struct sim_truth *t, double delta_rad, double v_ref_mps, double a_ref_mps2, double mu)
{
	double dt = SIM_TRUTH_DT_US * 1e-6;
	double d0 = t->drv.delta_rad;
	for (int w = 0; w < SIM_WHEEL_N; w++)
		t->in.mu[w] = mu;
	t->drv.delta_rad = delta_rad;
	t->in.delta_rad[SIM_FL] = t->in.delta_rad[SIM_FR] = delta_rad;
	t->in.delta_rad[SIM_RL] = t->in.delta_rad[SIM_RR] = 0.0;
	sim_driver_speed(&t->drv, &t->vp, v_ref_mps, a_ref_mps2, t->x, dt, &t->in);
	advance(t, d0, dt);
}

int sim_truth_done(const struct sim_truth *t)
{
	return (double)(t->t_us - t->t0_us) * 1e-6 >= t->sc.duration_s;
}

double sim_truth_mu(const struct sim_truth *t)
{
	return sim_road_mu(&t->sc.road, t->x[SIM_X_M], t->x[SIM_Y_M]);
}
