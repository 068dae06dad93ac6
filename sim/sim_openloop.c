/* The truth car driven open loop, read by its sensors into the observer. */
#include "sim_openloop.h"

#include <math.h>
#include <string.h>

#define SIM_G 9.80665
#define RAD2DEG (180.0 / M_PI)

void sim_openloop_default_params(struct sim_vehicle_params *ret_vp, struct sim_sensor_params *ret_sp)
{
	struct sim_vehicle_params vp;
	struct sim_sensor_params sp;

	/* the chassis the core assumes by default (src/core/vehicle.c) */
	sim_vehicle_default_params(&vp);
	vp.mass_kg = 1400.0;
	vp.yaw_inertia_kgm2 = 2200.0;
	vp.cg_to_front_m = 1.030;
	vp.cg_to_rear_m = 1.607;
	vp.track_front_m = vp.track_rear_m = 1.535;
	vp.cg_height_m = 0.55;
	vp.steer_ratio = 15.0;
	vp.roll_gradient_rad_per_mps2 = 0.070 / SIM_G;
	vp.roll_front_share = 0.60;
	vp.brake_front_share = 0.70;
	vp.cda_m2 = 0.65;
	/* the truth's own tyres: the default curve, stiffness 60000 / 55000 N/rad
	 * at each axle's static load, relaxation length 0.5 m */
	vp.tyre_front.c_alpha0_n_per_rad = 60000.0;
	vp.tyre_front.fz0_n = sim_vehicle_static_load(&vp, SIM_FL);
	vp.tyre_front.relax_len_m = 0.5;
	vp.tyre_rear.c_alpha0_n_per_rad = 55000.0;
	vp.tyre_rear.fz0_n = sim_vehicle_static_load(&vp, SIM_RL);
	vp.tyre_rear.relax_len_m = 0.5;

	sim_sensor_default_params(&sp);
	sp.yaw_noise_degps = 0.003 * RAD2DEG;
	sp.yaw_bias_degps = 0.001 * RAD2DEG;
	sp.ay_noise_mps2 = 0.08;
	sp.ay_bias_mps2 = 0.03;
	sp.ax_noise_mps2 = 0.08;
	sp.ax_bias_mps2 = 0.0;
	sp.swa_noise_deg = 0.002 * RAD2DEG;
	sp.swa_offset_deg = 0.0;
	sp.ws_noise_kmh = 0.05 * 3.6;
	for (int w = 0; w < SIM_WHEEL_N; w++)
		sp.ws_scale_err[w] = 0.0;
	*ret_vp = vp;
	*ret_sp = sp;
}

void sim_openloop_init(struct sim_openloop *c, const struct sim_vehicle_params *vp,
		       const struct sim_sensor_params *sp, double v_mps, uint64_t seed)
{
	struct sim_scenario sc;
	struct sim_driver_params dp;

	memset(&sc, 0, sizeof(sc));
	sc.name = "open loop";
	sc.path.type = SIM_PATH_STRAIGHT;
	sc.road.mu0 = 1.0;
	sc.speed.n = 1;
	sc.speed.v_mps[0] = v_mps;
	sc.duration_s = HUGE_VAL;
	sim_driver_default_params(&dp);
	sim_truth_init(&c->truth, vp, &dp, &sc);
	sim_sensors_init(&c->sensors, sp, seed);
	c->v_set_mps = v_mps;
	c->a_set_mps2 = 0.0;
}

void sim_openloop_step(struct sim_openloop *c, double delta_rad, double mu, double dt_s)
{
	long n = lround(dt_s / (SIM_TRUTH_DT_US * 1e-6));

	for (long i = 0; i < (n > 1 ? n : 1); i++) {
		if (c->v_set_mps <= 0.0 && c->a_set_mps2 < 0.0) {
			c->v_set_mps = 0.0;
			c->a_set_mps2 = 0.0;
		}
		sim_truth_step_open(&c->truth, delta_rad, c->v_set_mps, c->a_set_mps2, mu);
		c->v_set_mps += c->a_set_mps2 * SIM_TRUTH_DT_US * 1e-6;
	}
}

void sim_openloop_sense(struct sim_openloop *c, double dt_s, struct observer_sample *ret)
{
	struct sim_wheel_reading ws;
	struct sim_dyn_reading dyn;
	struct sim_steer_reading st;

	sim_sensors_wheels(&c->sensors, &c->truth, &ws);
	sim_sensors_dynamics(&c->sensors, &c->truth, &dyn);
	sim_sensors_steering(&c->sensors, &c->truth, &st);
	memset(ret, 0, sizeof(*ret));
	ret->dt_s = (gd_real)dt_s;
	ret->steer_wheel_rad = (gd_real)(st.swa_deg / RAD2DEG);
	for (int w = 0; w < SIM_WHEEL_N; w++) {
		ret->wheel_mps[w] = (gd_real)(ws.speed_kmh[w] / 3.6);
		ret->wheel_valid[w] = 1;
	}
	ret->yaw_rate_rps = (gd_real)(dyn.yaw_rate_degps / RAD2DEG);
	ret->ax_mps2 = (gd_real)dyn.ax_mps2;
	ret->ay_mps2 = (gd_real)dyn.ay_mps2;
	ret->steer_valid = ret->yaw_rate_valid = ret->ax_valid = ret->ay_valid = 1;
}

double sim_openloop_beta(const struct sim_openloop *c)
{
	return c->truth.out.beta_rad;
}

double sim_openloop_chicane_delta(const struct sim_vehicle_params *vp, double t_s, double swa_amp_rad)
{
	double sw = 0.0;

	if (t_s >= 1.0 && t_s < 3.0)
		sw = swa_amp_rad * sin(M_PI * (t_s - 1.0));
	else if (t_s >= 3.5 && t_s < 5.5)
		sw = -swa_amp_rad * sin(M_PI * (t_s - 3.5));
	return sw / vp->steer_ratio;
}
