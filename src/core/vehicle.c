/* The observer's vehicle model: tyres (algebraic or Dugoff), four-wheel dynamics, inputs
 * from ESP signals.  Every equation is derived in docs/model.md. */
#include "gripd/vehicle.h"

#include "vehicle_model.h"

#include <errno.h>
#include <stddef.h>

void vehicle_params_defaults(struct vehicle_params *ret_p)
{
	/* VW Golf 7-class hatchback (docs/model.md, "Default parameters"). */
	ret_p->mass_kg = GD_R(1400.0);
	ret_p->yaw_inertia_kgm2 = GD_R(2200.0);
	ret_p->l1_m = GD_R(1.030);
	ret_p->l2_m = GD_R(1.607);
	ret_p->track_m = GD_R(1.535);
	ret_p->cg_height_m = GD_R(0.55);
	ret_p->steering_ratio = GD_R(15.0);
	ret_p->c_front_npr = GD_R(60000.0);
	ret_p->c_rear_npr = GD_R(55000.0);
	ret_p->c_load_sens = GD_R(0.5);
	ret_p->relax_len_m = GD_R(0.40);
	ret_p->tyre = VEHICLE_TYRE_ALGEBRAIC;
	ret_p->tyre_shape = GD_R(3.0);
	ret_p->drive = VEHICLE_DRIVE_FWD;
	ret_p->awd_front_share = GD_R(0.5);
	ret_p->brake_front_share = GD_R(0.70);
	ret_p->roll_front_share = GD_R(0.60);
	ret_p->roll_gradient_rad_per_g = GD_R(0.070);
	ret_p->roll_freq_hz = GD_R(1.8);
	ret_p->roll_damping = GD_R(0.5);
}

static int in_range(gd_real v, gd_real lo, gd_real hi)
{
	return isfinite(v) && v >= lo && v <= hi;
}

int vehicle_params_validate(const struct vehicle_params *p, const char **ret_field)
{
	const char *bad = NULL;

	/* Ranges wide enough for any road car, narrow enough to catch unit slips
	 * (grams for kilograms, degrees for radians, kN for N). */
	if (!in_range(p->mass_kg, GD_R(100.0), GD_R(60000.0)))
		bad = "mass_kg";
	else if (!in_range(p->yaw_inertia_kgm2, GD_R(10.0), GD_R(1.0e6)))
		bad = "yaw_inertia_kgm2";
	else if (!in_range(p->l1_m, GD_R(0.1), GD_R(10.0)))
		bad = "l1_m";
	else if (!in_range(p->l2_m, GD_R(0.1), GD_R(10.0)))
		bad = "l2_m";
	else if (!in_range(p->track_m, GD_R(0.5), GD_R(4.0)))
		bad = "track_m";
	else if (!in_range(p->cg_height_m, GD_R(0.0), GD_R(3.0)))
		bad = "cg_height_m";
	else if (!in_range(p->steering_ratio, GD_R(1.0), GD_R(50.0)))
		bad = "steering_ratio";
	else if (!in_range(p->c_front_npr, GD_R(1000.0), GD_R(1.0e6)))
		bad = "c_front_npr";
	else if (!in_range(p->c_rear_npr, GD_R(1000.0), GD_R(1.0e6)))
		bad = "c_rear_npr";
	else if (!in_range(p->c_load_sens, GD_R(0.0), GD_R(1.0)))
		bad = "c_load_sens";
	else if (!in_range(p->relax_len_m, GD_R(0.01), GD_R(5.0)))
		bad = "relax_len_m";
	else if (p->tyre < 0 || p->tyre >= VEHICLE_TYRE_X_MAX)
		bad = "tyre";
	else if (!in_range(p->tyre_shape, GD_R(1.0), GD_R(10.0)))
		bad = "tyre_shape";
	else if (p->drive < 0 || p->drive >= VEHICLE_DRIVE_X_MAX)
		bad = "drive";
	else if (!in_range(p->awd_front_share, GD_R(0.0), GD_R(1.0)))
		bad = "awd_front_share";
	else if (!in_range(p->brake_front_share, GD_R(0.0), GD_R(1.0)))
		bad = "brake_front_share";
	else if (!in_range(p->roll_front_share, GD_R(0.0), GD_R(1.0)))
		bad = "roll_front_share";
	else if (!in_range(p->roll_gradient_rad_per_g, GD_R(0.0), GD_R(0.5)))
		bad = "roll_gradient_rad_per_g";
	else if (!in_range(p->roll_freq_hz, GD_R(0.0), GD_R(10.0)))
		bad = "roll_freq_hz";
	else if (!in_range(p->roll_damping, GD_R(0.05), GD_R(3.0)))
		bad = "roll_damping";

	if (!bad)
		return 0;
	if (ret_field)
		*ret_field = bad;
	return -EINVAL;
}


gd_real vehicle_dugoff_fy(gd_real c_npr, gd_real tan_alpha, gd_real mu_fz_n)
{
	return vehicle_model_dugoff(c_npr, tan_alpha, mu_fz_n);
}

gd_real vehicle_algebraic_fy(gd_real c_npr, gd_real tan_alpha, gd_real mu_fz_n, gd_real n)
{
	gd_real g = mu_fz_n > VEHICLE_MIN_GRIP_N ? mu_fz_n : GD_R(0.0);

	return vehicle_model_algebraic(c_npr, tan_alpha, g, g > GD_R(0.0) ? GD_R(1.0) / g : GD_R(0.0),
	                               n);
}

gd_real vehicle_tyre_fy(const struct vehicle_params *p, gd_real c_npr, gd_real tan_alpha,
                        gd_real mu_fz_n)
{
	gd_real g = mu_fz_n > VEHICLE_MIN_GRIP_N ? mu_fz_n : GD_R(0.0);

	return vehicle_model_tyre(p, c_npr, tan_alpha, g, g > GD_R(0.0) ? GD_R(1.0) / g : GD_R(0.0));
}

void vehicle_sincos(gd_real a, gd_real *ret_s, gd_real *ret_c)
{
	vehicle_model_sincos(a, ret_s, ret_c);
}


gd_real vehicle_static_wheel_load_n(const struct vehicle_params *p, int axle)
{
	gd_real l = p->l1_m + p->l2_m;
	gd_real lever = axle == 0 ? p->l2_m : p->l1_m;

	return GD_R(0.5) * p->mass_kg * VEHICLE_G_MPS2 * lever / l;
}

void vehicle_inputs_compute(const struct vehicle_params *p, gd_real steer_wheel_rad,
                            gd_real ax_mps2, gd_real ay_mps2, gd_real relax_speed_mps,
                            gd_real dt_s, struct vehicle_inputs *ret_in)
{
	gd_real rho = p->roll_gradient_rad_per_g;

	vehicle_inputs_compute_tilt(p, steer_wheel_rad, ax_mps2, ay_mps2,
	                            ay_mps2 * rho / (GD_R(1.0) + rho), relax_speed_mps, dt_s, ret_in);
}

void vehicle_inputs_compute_tilt(const struct vehicle_params *p, gd_real steer_wheel_rad,
                                 gd_real ax_mps2, gd_real ay_mps2, gd_real tilt_mps2,
                                 gd_real relax_speed_mps, gd_real dt_s,
                                 struct vehicle_inputs *ret_in)
{
	gd_real l = p->l1_m + p->l2_m;
	gd_real m = p->mass_kg;
	gd_real h = p->cg_height_m;
	gd_real fz0f = vehicle_static_wheel_load_n(p, 0);
	gd_real fz0r = vehicle_static_wheel_load_n(p, 1);
	/* the sensor's ay includes g sin(roll) (docs/model.md, "Inputs") */
	gd_real ay = ay_mps2 - tilt_mps2;
	gd_real dlong = GD_R(0.5) * m * ax_mps2 * h / l;            /* per wheel */
	gd_real dlat_f = m * ay * h * p->roll_front_share / p->track_m;
	gd_real dlat_r = m * ay * h * (GD_R(1.0) - p->roll_front_share) / p->track_m;
	gd_real fx_total = m * ax_mps2;
	gd_real front_share;
	gd_real a, v;
	int w;

	ret_in->delta_rad = steer_wheel_rad / p->steering_ratio;
	vehicle_model_sincos(ret_in->delta_rad, &ret_in->sin_delta, &ret_in->cos_delta);
	ret_in->tan_delta = ret_in->sin_delta / ret_in->cos_delta;

	/* ay > 0 (turning left) loads the right-hand wheels */
	ret_in->fz_n[VEHICLE_WHEEL_FL] = fz0f - dlong - dlat_f;
	ret_in->fz_n[VEHICLE_WHEEL_FR] = fz0f - dlong + dlat_f;
	ret_in->fz_n[VEHICLE_WHEEL_RL] = fz0r + dlong - dlat_r;
	ret_in->fz_n[VEHICLE_WHEEL_RR] = fz0r + dlong + dlat_r;
	for (w = 0; w < VEHICLE_WHEEL_N; w++) {
		gd_real fz0 = w < VEHICLE_WHEEL_RL ? fz0f : fz0r;
		gd_real c0 = w < VEHICLE_WHEEL_RL ? p->c_front_npr : p->c_rear_npr;
		gd_real c;

		/* wheel lifted (below a milligram-force: also keeps 1/Fz finite) */
		if (ret_in->fz_n[w] < VEHICLE_MIN_LOAD_N)
			ret_in->fz_n[w] = GD_R(0.0);
		c = c0 * (GD_R(1.0) + p->c_load_sens * (ret_in->fz_n[w] / fz0 - GD_R(1.0)));
		ret_in->c_npr[w] = GD_FMAX(c, GD_R(0.05) * c0);
		ret_in->inv_fz_n[w] = ret_in->fz_n[w] > GD_R(0.0) ? GD_R(1.0) / ret_in->fz_n[w]
		                                                  : GD_R(0.0);
	}

	/* driving: the drive layout; braking: the brake balance */
	if (fx_total >= GD_R(0.0)) {
		if (p->drive == VEHICLE_DRIVE_FWD)
			front_share = GD_R(1.0);
		else if (p->drive == VEHICLE_DRIVE_RWD)
			front_share = GD_R(0.0);
		else
			front_share = p->awd_front_share;
	} else {
		front_share = p->brake_front_share;
	}
	ret_in->fx_n[VEHICLE_WHEEL_FL] = GD_R(0.5) * fx_total * front_share;
	ret_in->fx_n[VEHICLE_WHEEL_FR] = ret_in->fx_n[VEHICLE_WHEEL_FL];
	ret_in->fx_n[VEHICLE_WHEEL_RL] = GD_R(0.5) * fx_total * (GD_R(1.0) - front_share);
	ret_in->fx_n[VEHICLE_WHEEL_RR] = ret_in->fx_n[VEHICLE_WHEEL_RL];
	for (w = 0; w < VEHICLE_WHEEL_N; w++)
		ret_in->fx_sq_n2[w] = ret_in->fx_n[w] * ret_in->fx_n[w];

	{
		const gd_real *fx = ret_in->fx_n;
		gd_real fx_f = fx[VEHICLE_WHEEL_FL] + fx[VEHICLE_WHEEL_FR];

		ret_in->fx_body_x_n = fx_f * ret_in->cos_delta + (fx[VEHICLE_WHEEL_RL] + fx[VEHICLE_WHEEL_RR]);
		ret_in->fx_body_y_n = fx_f * ret_in->sin_delta;
		ret_in->fx_body_mz_nm = p->l1_m * ret_in->fx_body_y_n +
		                        GD_R(0.5) * p->track_m *
		                        ((fx[VEHICLE_WHEEL_FR] - fx[VEHICLE_WHEEL_FL]) * ret_in->cos_delta +
		                         (fx[VEHICLE_WHEEL_RR] - fx[VEHICLE_WHEEL_RL]));
	}
	ret_in->dt_s = dt_s;
	ret_in->per_mass = GD_R(1.0) / m;
	ret_in->dt_per_mass = dt_s * ret_in->per_mass;
	ret_in->dt_per_yaw_inertia = dt_s / p->yaw_inertia_kgm2;

	/* exact solution of dFy/dt = (V / sigma)(Fy_ss - Fy) over the step for a
	 * constant Fy_ss: the share kept and the mean over the step */
	v = GD_FMAX(relax_speed_mps, GD_R(0.0));
	a = v * dt_s / p->relax_len_m;
	ret_in->relax_keep = GD_EXP(-a);
	if (a > GD_R(1e-3))
		ret_in->relax_mean = (GD_R(1.0) - ret_in->relax_keep) / a;
	else
		ret_in->relax_mean = GD_R(1.0) - GD_R(0.5) * a + a * a / GD_R(6.0);
}

/* Longitudinal and lateral velocity of the CG in body axes. */
static void body_velocity(const struct vehicle_state *x, gd_real *ret_vx, gd_real *ret_vy)
{
	gd_real s, c;

	vehicle_model_sincos(x->beta_rad, &s, &c);
	*ret_vx = x->vg_mps * c;
	*ret_vy = x->vg_mps * s;
}


void vehicle_tyre_forces(const struct vehicle_params *p, const struct vehicle_inputs *in,
                         const struct vehicle_state *x, gd_real mu, gd_real ret_fy_ss_n[VEHICLE_WHEEL_N])
{
	gd_real vx, vy;

	body_velocity(x, &vx, &vy);
	vehicle_model_tyre_forces(p, in, vx, vy, x->yaw_rate_rps, mu, GD_R(1.0), GD_R(1.0), ret_fy_ss_n);
}






int vehicle_vx_from_wheels(const struct vehicle_params *p, const struct vehicle_inputs *in,
                           const gd_real wheel_mps[VEHICLE_WHEEL_N], unsigned valid_mask,
                           gd_real yaw_rate_rps, gd_real beta_rad, gd_real ax_mps2,
                           gd_real *ret_vx_mps)
{
	/* |ax| below this counts as coasting (slip negligible) */
	const gd_real ax_coast = GD_R(0.3);
	gd_real half_e_r = GD_R(0.5) * p->track_m * yaw_rate_rps;
	gd_real v[VEHICLE_WHEEL_N];
	int axle_of[VEHICLE_WHEEL_N];
	int n = 0, i, j, w;
	int undriven = -1; /* axle: 0 front, 1 rear */

	for (w = 0; w < VEHICLE_WHEEL_N; w++) {
		gd_real ws = wheel_mps[w], est;

		if (!(valid_mask & (1u << w)))
			continue;
		if (w < VEHICLE_WHEEL_RL) {
			/* rolling speed = u cos(delta) + (vy + L1 r) sin(delta), with
			 * u = vx -+ (E/2) r and vy ~ vx beta ~ ws beta */
			gd_real lat = ws * beta_rad + p->l1_m * yaw_rate_rps;

			est = (ws - lat * in->sin_delta) / in->cos_delta;
		} else {
			est = ws;
		}
		est += (w == VEHICLE_WHEEL_FL || w == VEHICLE_WHEEL_RL) ? half_e_r : -half_e_r;
		/* insertion into ascending order */
		for (i = n; i > 0 && v[i - 1] > est; i--) {
			v[i] = v[i - 1];
			axle_of[i] = axle_of[i - 1];
		}
		v[i] = est;
		axle_of[i] = w < VEHICLE_WHEEL_RL ? 0 : 1;
		n++;
	}
	if (n == 0)
		return 0;

	if (ax_mps2 < -ax_coast) {
		/* braking: every wheel slips backwards; the fastest slip least */
		*ret_vx_mps = n >= 2 ? GD_R(0.5) * (v[n - 1] + v[n - 2]) : v[n - 1];
		return n >= 2 ? 2 : 1;
	}
	if (ax_mps2 > ax_coast) {
		if (p->drive == VEHICLE_DRIVE_FWD)
			undriven = 1;
		else if (p->drive == VEHICLE_DRIVE_RWD)
			undriven = 0;
		if (undriven >= 0) {
			gd_real sum = GD_R(0.0);
			int k = 0;

			for (j = 0; j < n; j++) {
				if (axle_of[j] == undriven) {
					sum += v[j];
					k++;
				}
			}
			if (k > 0) {
				*ret_vx_mps = sum / (gd_real)k;
				return k;
			}
		}
		/* AWD, or no undriven wheel: the slowest spin least */
		*ret_vx_mps = n >= 2 ? GD_R(0.5) * (v[0] + v[1]) : v[0];
		return n >= 2 ? 2 : 1;
	}
	/* coasting: the median */
	if (n & 1) {
		*ret_vx_mps = v[n / 2];
		return 1;
	}
	*ret_vx_mps = GD_R(0.5) * (v[n / 2 - 1] + v[n / 2]);
	return 2;
}

void vehicle_step(const struct vehicle_params *p, const struct vehicle_inputs *in, gd_real mu,
                  struct vehicle_state *x)
{
	vehicle_model_step(p, in, mu, GD_R(1.0), GD_R(1.0), x);
}

