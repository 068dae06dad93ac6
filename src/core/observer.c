/* The joint UKF observer: ESP signals -> model inputs -> predict/update on
 * the scaled state -> estimates with sds.  Design: docs/model.md. */
#include "gripd/observer.h"

#include <assert.h>
#include <errno.h>
#include <stddef.h>
#include <string.h>

#include "vehicle_model.h"

/* Physical ranges of the input signals; beyond them a value is a fault. */
#define STEER_MAX_RAD GD_R(20.0)
#define WHEEL_MIN_MPS GD_R(-1.0)
#define WHEEL_MAX_MPS GD_R(120.0)
#define YAW_RATE_MAX_RPS GD_R(5.0)
#define ACCEL_MAX_MPS2 GD_R(40.0)

/* Bounds of the mean (scaled state): wide physical limits. */
#define BETA_MAX_RAD GD_R(0.5)   /* also the range of vehicle_sincos' polynomial */
#define FY_MAX_UNITS GD_R(3.0)   /* static wheel loads */
#define AY_GAIN_MIN GD_R(0.8)
#define AY_GAIN_MAX GD_R(1.3)

void observer_tuning_defaults(struct observer_tuning *ret_t)
{
	/* docs/model.md, "Tuning" says where each figure comes from. */
	memset(ret_t, 0, sizeof(*ret_t));
	ret_t->x0_mu = GD_R(1.0);
	ret_t->p0_sd[OBS_ST_VG] = GD_R(0.5);
	ret_t->p0_sd[OBS_ST_YAW_RATE] = GD_R(0.05);
	ret_t->p0_sd[OBS_ST_BETA] = GD_R(0.03);
	ret_t->p0_sd[OBS_ST_FY_FL] = GD_R(500.0);
	ret_t->p0_sd[OBS_ST_FY_FR] = GD_R(500.0);
	ret_t->p0_sd[OBS_ST_FY_RL] = GD_R(500.0);
	ret_t->p0_sd[OBS_ST_FY_RR] = GD_R(500.0);
	ret_t->p0_sd[OBS_ST_MU] = GD_R(1.0);
	ret_t->p0_sd[OBS_ST_C_FRONT] = GD_R(0.15);
	ret_t->p0_sd[OBS_ST_C_REAR] = GD_R(0.15);
	ret_t->p0_sd[OBS_ST_AY_GAIN] = GD_R(0.05);
	ret_t->q_sd_per_sqrt_s[OBS_ST_VG] = GD_R(0.02);
	ret_t->q_sd_per_sqrt_s[OBS_ST_YAW_RATE] = GD_R(0.02);
	ret_t->q_sd_per_sqrt_s[OBS_ST_BETA] = GD_R(0.003);
	ret_t->q_sd_per_sqrt_s[OBS_ST_FY_FL] = GD_R(800.0);
	ret_t->q_sd_per_sqrt_s[OBS_ST_FY_FR] = GD_R(800.0);
	ret_t->q_sd_per_sqrt_s[OBS_ST_FY_RL] = GD_R(800.0);
	ret_t->q_sd_per_sqrt_s[OBS_ST_FY_RR] = GD_R(800.0);
	ret_t->q_sd_per_sqrt_s[OBS_ST_MU] = GD_R(0.1);
	ret_t->q_sd_per_sqrt_s[OBS_ST_C_FRONT] = GD_R(2e-4);
	ret_t->q_sd_per_sqrt_s[OBS_ST_C_REAR] = GD_R(2e-4);
	ret_t->q_sd_per_sqrt_s[OBS_ST_AY_GAIN] = GD_R(0.01);
	ret_t->r_sd[OBS_MEAS_VX] = GD_R(0.05);
	ret_t->r_sd[OBS_MEAS_YAW_RATE] = GD_R(0.004);
	ret_t->r_sd[OBS_MEAS_AY] = GD_R(0.12);
	ret_t->alpha = GD_R(1.0);
	ret_t->beta = GD_R(2.0);
	ret_t->kappa = GD_R(0.0);
	ret_t->mu_min = GD_R(0.1);
	ret_t->mu_max = GD_R(1.3);
	ret_t->v_min_mps = GD_R(3.0);
	ret_t->v_resume_mps = GD_R(4.0);
	ret_t->dt_max_s = GD_R(0.1);
	ret_t->estimate_ay_gain = 0;
	ret_t->learn = 1;
	ret_t->lin_util_max = GD_R(0.5);
	ret_t->c_scale_min = GD_R(0.6);
	ret_t->c_scale_max = GD_R(1.6);
	ret_t->zero_sd[OBS_ZERO_YAW_RATE] = GD_R(0.01);
	ret_t->zero_sd[OBS_ZERO_STEER] = GD_R(0.04);
	ret_t->zero_sd[OBS_ZERO_AY] = GD_R(0.2);
	ret_t->zero_sd[OBS_ZERO_AY_GAIN] = GD_R(0.03);
	ret_t->zero_q_sd_per_sqrt_s[OBS_ZERO_YAW_RATE] = GD_R(2e-5);
	ret_t->zero_q_sd_per_sqrt_s[OBS_ZERO_STEER] = GD_R(1e-4);
	ret_t->zero_q_sd_per_sqrt_s[OBS_ZERO_AY] = GD_R(1e-3);
	ret_t->zero_q_sd_per_sqrt_s[OBS_ZERO_AY_GAIN] = GD_R(1e-4);
	ret_t->mu_obs_max_sd = GD_R(0.075);
	ret_t->mu_gate_nis = GD_R(16.27);
	ret_t->mu_used_margin = GD_R(0.05);
}

static int positive(gd_real v)
{
	return isfinite(v) && v > GD_R(0.0);
}

int observer_tuning_validate(const struct observer_tuning *t, const char **ret_field)
{
	const char *bad = NULL;
	int i;

	for (i = 0; i < OBS_ST_N && !bad; i++) {
		if (!positive(t->p0_sd[i]))
			bad = "p0_sd";
		else if (!positive(t->q_sd_per_sqrt_s[i]))
			bad = "q_sd_per_sqrt_s";
	}
	for (i = 0; i < OBS_MEAS_N && !bad; i++)
		if (!positive(t->r_sd[i]))
			bad = "r_sd";
	if (bad)
		;
	else if (!positive(t->alpha) || t->alpha > GD_R(1.0))
		bad = "alpha";
	else if (!isfinite(t->beta) || t->beta < GD_R(0.0))
		bad = "beta";
	else if (!isfinite(t->kappa) || t->kappa < GD_R(0.0) || t->kappa > GD_R(10.0))
		bad = "kappa";
	else if (!positive(t->mu_min))
		bad = "mu_min";
	else if (!isfinite(t->mu_max) || t->mu_max <= t->mu_min || t->mu_max > GD_R(3.0))
		bad = "mu_max";
	else if (!isfinite(t->x0_mu) || t->x0_mu < t->mu_min || t->x0_mu > t->mu_max)
		bad = "x0_mu";
	else if (!positive(t->v_min_mps))
		bad = "v_min_mps";
	else if (!isfinite(t->v_resume_mps) || t->v_resume_mps <= t->v_min_mps)
		bad = "v_resume_mps";
	else if (!positive(t->dt_max_s) || t->dt_max_s > GD_R(1.0))
		bad = "dt_max_s";
	else if (t->estimate_ay_gain != 0 && t->estimate_ay_gain != 1)
		bad = "estimate_ay_gain";
	else if (t->learn != 0 && t->learn != 1)
		bad = "learn";
	else if (!positive(t->lin_util_max) || t->lin_util_max > GD_R(1.0))
		bad = "lin_util_max";
	else if (!positive(t->c_scale_min) || t->c_scale_min > GD_R(1.0))
		bad = "c_scale_min";
	else if (!isfinite(t->c_scale_max) || t->c_scale_max < GD_R(1.0) || t->c_scale_max > GD_R(5.0))
		bad = "c_scale_max";
	else if (!isfinite(t->mu_obs_max_sd) || t->mu_obs_max_sd < GD_R(0.0))
		bad = "mu_obs_max_sd";
	else if (!isfinite(t->mu_gate_nis) || t->mu_gate_nis < GD_R(0.0))
		bad = "mu_gate_nis";
	else if (!isfinite(t->mu_used_margin) || t->mu_used_margin < GD_R(0.0) ||
	         t->mu_used_margin > GD_R(1.0))
		bad = "mu_used_margin";
	for (i = 0; i < OBS_ZERO_N && !bad; i++) {
		if (!positive(t->zero_sd[i]))
			bad = "zero_sd";
		else if (!isfinite(t->zero_q_sd_per_sqrt_s[i]) || t->zero_q_sd_per_sqrt_s[i] < GD_R(0.0))
			bad = "zero_q_sd_per_sqrt_s";
	}
	if (!bad)
		return 0;
	if (ret_field)
		*ret_field = bad;
	return -EINVAL;
}

/* ---- the model on the scaled state ---------------------------------------- */

static void unscale(const struct observer *o, const gd_real *x, struct vehicle_state *s)
{
	s->vg_mps = x[OBS_ST_VG] * o->scale[OBS_ST_VG];
	s->yaw_rate_rps = x[OBS_ST_YAW_RATE];
	s->beta_rad = x[OBS_ST_BETA];
	s->fy_n[VEHICLE_WHEEL_FL] = x[OBS_ST_FY_FL] * o->scale[OBS_ST_FY_FL];
	s->fy_n[VEHICLE_WHEEL_FR] = x[OBS_ST_FY_FR] * o->scale[OBS_ST_FY_FR];
	s->fy_n[VEHICLE_WHEEL_RL] = x[OBS_ST_FY_RL] * o->scale[OBS_ST_FY_RL];
	s->fy_n[VEHICLE_WHEEL_RR] = x[OBS_ST_FY_RR] * o->scale[OBS_ST_FY_RR];
}

static gd_real model_mu(const struct observer *o, const gd_real *x)
{
	/* sigma points may leave the physical range; the model does not */
	gd_real mu = x[OBS_ST_MU];

	return mu < o->tun.mu_min ? o->tun.mu_min : mu > o->tun.mu_max ? o->tun.mu_max : mu;
}

static gd_real model_c(const struct observer *o, gd_real k)
{
	return k < o->tun.c_scale_min ? o->tun.c_scale_min : k > o->tun.c_scale_max ? o->tun.c_scale_max : k;
}

/* How many of the states ahead of the forces sigma point x has exactly as
 * the predict's centre: OBS_ST_FY_FL for the forces' columns of a lower
 * factor (they leave Vg, r, beta, mu and the stiffness as they are), fewer
 * for the columns before them. */
static int centre_shared(const struct observer *o, const gd_real *x)
{
	int i;

	if (!o->centre.valid)
		return 0;
	for (i = 0; i < OBS_ST_FY_FL; i++)
		if (!(x[i] == o->centre.key[i]))
			break;
	return i;
}

/* The tyre curve at the mean, and what it took (the slip, the grip), for the
 * sigma points that share it: vehicle_model_steady's arithmetic, step by
 * step. */
static void centre_set(struct observer *o, const gd_real *x)
{
	struct vehicle_state s;
	gd_real v;
	int i;

	_Static_assert(OBS_ST_VG < OBS_ST_BETA && OBS_ST_YAW_RATE < OBS_ST_BETA &&
	               OBS_ST_BETA < OBS_ST_MU && OBS_ST_MU < OBS_ST_C_FRONT &&
	               OBS_ST_C_FRONT < OBS_ST_C_REAR && OBS_ST_C_REAR < OBS_ST_FY_FL &&
	               OBS_ST_FY_RR + 1 == OBS_ST_AY_GAIN,
	               "what the slip depends on, then mu, the front and the rear stiffness, then the forces");
	unscale(o, x, &s);
	v = s.vg_mps;
	vehicle_model_sincos(s.beta_rad, &o->centre.sin_beta, &o->centre.cos_beta);
	vehicle_model_tan_alpha(&o->veh, &o->in, v * o->centre.cos_beta, v * o->centre.sin_beta,
	                        s.yaw_rate_rps, o->centre.tan_alpha);
	vehicle_model_grips(&o->in, model_mu(o, x), &o->centre.grip);
	vehicle_model_curves_front(&o->veh, &o->in, o->centre.tan_alpha, &o->centre.grip,
	                           model_c(o, x[OBS_ST_C_FRONT]), o->centre.fss_n);
	vehicle_model_curves_rear(&o->veh, &o->in, o->centre.tan_alpha, &o->centre.grip,
	                          model_c(o, x[OBS_ST_C_REAR]), o->centre.fss_n);
	for (i = 0; i < OBS_ST_FY_FL; i++)
		o->centre.key[i] = x[i];
	o->centre.valid = 1;
}

static void obs_process(gd_real *ret_x, const gd_real *x, const gd_real *u, gd_real dt, void *ctx)
{
	const struct observer *o = ctx;
	const struct vehicle_params *p = &o->veh;
	struct vehicle_state s;
	int shared;

	(void)u;
	(void)dt; /* o->in holds the same dt */
	unscale(o, x, &s);
	shared = centre_shared(o, x);
	if (shared == OBS_ST_FY_FL) {
		vehicle_model_step_from(p, &o->in, o->centre.sin_beta, o->centre.cos_beta, o->centre.fss_n, &s);
	} else if (shared > OBS_ST_BETA) {
		/* Vg, r and beta the centre's: its slip; mu too: its grip; the
		 * front stiffness too: its front forces */
		struct vehicle_grip own;
		const struct vehicle_grip *gr = &o->centre.grip;
		gd_real fss[VEHICLE_WHEEL_N];

		if (shared == OBS_ST_MU) {
			vehicle_model_grips(&o->in, model_mu(o, x), &own);
			gr = &own;
		}
		if (shared > OBS_ST_C_FRONT) {
			fss[VEHICLE_WHEEL_FL] = o->centre.fss_n[VEHICLE_WHEEL_FL];
			fss[VEHICLE_WHEEL_FR] = o->centre.fss_n[VEHICLE_WHEEL_FR];
		} else {
			vehicle_model_curves_front(p, &o->in, o->centre.tan_alpha, gr, model_c(o, x[OBS_ST_C_FRONT]), fss);
		}
		vehicle_model_curves_rear(p, &o->in, o->centre.tan_alpha, gr, model_c(o, x[OBS_ST_C_REAR]), fss);
		vehicle_model_step_from(p, &o->in, o->centre.sin_beta, o->centre.cos_beta, fss, &s);
	} else {
		vehicle_model_step(p, &o->in, model_mu(o, x), model_c(o, x[OBS_ST_C_FRONT]),
		                   model_c(o, x[OBS_ST_C_REAR]), &s);
	}
	ret_x[OBS_ST_VG] = s.vg_mps * o->inv_scale[OBS_ST_VG];
	ret_x[OBS_ST_YAW_RATE] = s.yaw_rate_rps;
	ret_x[OBS_ST_BETA] = s.beta_rad;
	ret_x[OBS_ST_FY_FL] = s.fy_n[VEHICLE_WHEEL_FL] * o->inv_scale[OBS_ST_FY_FL];
	ret_x[OBS_ST_FY_FR] = s.fy_n[VEHICLE_WHEEL_FR] * o->inv_scale[OBS_ST_FY_FR];
	ret_x[OBS_ST_FY_RL] = s.fy_n[VEHICLE_WHEEL_RL] * o->inv_scale[OBS_ST_FY_RL];
	ret_x[OBS_ST_FY_RR] = s.fy_n[VEHICLE_WHEEL_RR] * o->inv_scale[OBS_ST_FY_RR];
	ret_x[OBS_ST_MU] = x[OBS_ST_MU];
	ret_x[OBS_ST_C_FRONT] = x[OBS_ST_C_FRONT];
	ret_x[OBS_ST_C_REAR] = x[OBS_ST_C_REAR];
	if (o->nx > OBS_ST_AY_GAIN)
		ret_x[OBS_ST_AY_GAIN] = x[OBS_ST_AY_GAIN];
}

static void obs_measure(gd_real *ret_z, const gd_real *x, const gd_real *u, void *ctx)
{
	const struct observer *o = ctx;
	struct vehicle_state s;
	gd_real gain = o->nx > OBS_ST_AY_GAIN ? x[OBS_ST_AY_GAIN] : o->ay_gain_nominal;
	gd_real ay;

	(void)u;
	unscale(o, x, &s);
	vehicle_model_measure(&o->veh, &o->in, &s, &ret_z[OBS_MEAS_VX], &ay);
	ret_z[OBS_MEAS_YAW_RATE] = s.yaw_rate_rps;
	/* the sensor's ay: the body's and the roll's tilt, either the roll
	 * mode's (a tilt that lags ay) or, static or with the estimated gain,
	 * in proportion to it */
	if (o->nx <= OBS_ST_AY_GAIN && o->veh.roll_freq_hz > GD_R(0.0))
		ret_z[OBS_MEAS_AY] = ay + o->tilt_mps2;
	else
		ret_z[OBS_MEAS_AY] = gain * ay;
}

/* The gradient of obs_measure's affine rows, r and ay, when the ay gain is
 * not a state (then ay is the gain times a sum of the forces: bilinear, and
 * the UKF takes every row through every sigma point).  The rest of the row
 * is zero: ay reads only the forces (scaled), r only r. */
static void obs_measure_grad(gd_real *ret_h, const gd_real *x, const gd_real *u, void *ctx)
{
	const struct observer *o = ctx;
	const int nx = o->nx;
	gd_real *hr = ret_h + OBS_MEAS_YAW_RATE * nx, *ha = ret_h + OBS_MEAS_AY * nx;
	/* obs_measure's ay: ay + tilt with the roll mode, else the fixed gain's */
	gd_real k = o->veh.roll_freq_hz > GD_R(0.0) ? GD_R(1.0) : o->ay_gain_nominal;
	gd_real d[VEHICLE_WHEEL_N];
	int i;

	(void)x;
	(void)u;
	assert(nx <= OBS_ST_AY_GAIN);
	for (i = 0; i < nx; i++)
		hr[i] = ha[i] = GD_R(0.0);
	hr[OBS_ST_YAW_RATE] = GD_R(1.0);
	vehicle_model_measure_ay_grad(&o->veh, &o->in, d);
	ha[OBS_ST_FY_FL] = k * d[VEHICLE_WHEEL_FL] * o->scale[OBS_ST_FY_FL];
	ha[OBS_ST_FY_FR] = k * d[VEHICLE_WHEEL_FR] * o->scale[OBS_ST_FY_FR];
	ha[OBS_ST_FY_RL] = k * d[VEHICLE_WHEEL_RL] * o->scale[OBS_ST_FY_RL];
	ha[OBS_ST_FY_RR] = k * d[VEHICLE_WHEEL_RR] * o->scale[OBS_ST_FY_RR];
}

/* ---- set-up ---------------------------------------------------------------- */

/* The understeer gradient of the configured car, road-wheel rad per m/s^2:
 * m / L (L2 / Cf - L1 / Cr) with the axles' stiffness (two tyres each). */
static gd_real understeer_nominal(const struct vehicle_params *p)
{
	gd_real l = p->l1_m + p->l2_m;

	return p->mass_kg / l * (p->l2_m / (GD_R(2.0) * p->c_front_npr) -
	                         p->l1_m / (GD_R(2.0) * p->c_rear_npr));
}

/* The three lines that learn the sensor zeros (docs/model.md, "Learning the
 * car"); r_sd is the error of a one-second mean of each line's sample, the
 * model's own departures (transients, the kinematic approximations)
 * included, chosen. */
static int learn_init(struct observer *o)
{
	const struct observer_tuning *t = &o->tun;
	gd_real ratio = o->veh.steering_ratio;
	gd_real k_us = understeer_nominal(&o->veh) * ratio;
	gd_real k_sd = GD_R(0.5) * GD_FABS(k_us) + ratio * GD_R(1e-3);
	gd_real k_hi = GD_R(3.0) * GD_FABS(k_us) + ratio * GD_R(5e-3);
	int rc;

	{
		const gd_real th[LEARN_N] = { GD_R(0.0), GD_R(0.0) };
		const gd_real sd[LEARN_N] = { t->zero_sd[OBS_ZERO_YAW_RATE], GD_R(0.003) };
		const gd_real q[LEARN_N] = { t->zero_q_sd_per_sqrt_s[OBS_ZERO_YAW_RATE], GD_R(1e-5) };
		const gd_real lo[LEARN_N] = { GD_R(-0.1), GD_R(-0.02) };
		const gd_real hi[LEARN_N] = { GD_R(0.1), GD_R(0.02) };

		rc = learn_line_init(&o->zero_yaw, th, sd, q, GD_R(0.003), lo, hi);
	}
	if (rc == 0) {
		const gd_real th[LEARN_N] = { GD_R(0.0), k_us };
		const gd_real sd[LEARN_N] = { t->zero_sd[OBS_ZERO_STEER], k_sd };
		const gd_real q[LEARN_N] = { t->zero_q_sd_per_sqrt_s[OBS_ZERO_STEER], GD_R(1e-4) * ratio };
		const gd_real lo[LEARN_N] = { GD_R(-0.3), -k_hi };
		const gd_real hi[LEARN_N] = { GD_R(0.3), k_hi };

		rc = learn_line_init(&o->zero_steer, th, sd, q, GD_R(0.01), lo, hi);
	}
	if (rc == 0) {
		const gd_real th[LEARN_N] = { GD_R(0.0), o->ay_gain_nominal };
		const gd_real sd[LEARN_N] = { t->zero_sd[OBS_ZERO_AY], t->zero_sd[OBS_ZERO_AY_GAIN] };
		const gd_real q[LEARN_N] = { t->zero_q_sd_per_sqrt_s[OBS_ZERO_AY],
		                             t->zero_q_sd_per_sqrt_s[OBS_ZERO_AY_GAIN] };
		const gd_real lo[LEARN_N] = { GD_R(-1.5), GD_R(1.0) };
		const gd_real hi[LEARN_N] = { GD_R(1.5), GD_R(1.0) + GD_R(0.5) };

		rc = learn_line_init(&o->zero_ay, th, sd, q, GD_R(0.1), lo, hi);
	}
	return rc;
}

static void fill_output(const struct observer *o, uint32_t status, struct observer_output *ret);

/* The state's scales (each state of order one: Vg in 10 m/s, the forces in
 * their axle's static wheel load) and the process noise per second in them. */
static void set_scales(struct observer *o)
{
	const gd_real fz0f = vehicle_static_wheel_load_n(&o->veh, 0);
	const gd_real fz0r = vehicle_static_wheel_load_n(&o->veh, 1);
	int i;

	for (i = 0; i < OBS_ST_N; i++)
		o->scale[i] = GD_R(1.0);
	o->scale[OBS_ST_VG] = OBSERVER_VG_UNIT_MPS;
	o->scale[OBS_ST_FY_FL] = o->scale[OBS_ST_FY_FR] = fz0f;
	o->scale[OBS_ST_FY_RL] = o->scale[OBS_ST_FY_RR] = fz0r;
	for (i = 0; i < OBS_ST_N; i++) {
		gd_real qs = o->tun.q_sd_per_sqrt_s[i] / o->scale[i];

		o->inv_scale[i] = GD_R(1.0) / o->scale[i];
		o->q_rate[i] = qs * qs;
	}
}

/* The UKF on the scaled state: its prior, noises and bounds from the
 * tuning.  -EINVAL with *ret_field "alpha" when the UKF refuses (the only
 * refusal a valid tuning allows). */
static int init_ukf(struct observer *o, const char **ret_field)
{
	const struct observer_tuning *tun = &o->tun;
	const int nx = o->nx;
	struct ukf_config cfg;
	gd_real x0[UKF_NX_MAX] = {0}, p0[UKF_NX_MAX * UKF_NX_MAX] = {0};
	gd_real q[UKF_NX_MAX * UKF_NX_MAX] = {0}, r[UKF_NZ_MAX * UKF_NZ_MAX] = {0};
	gd_real lo[UKF_NX_MAX], hi[UKF_NX_MAX];
	int i, rc;

	x0[OBS_ST_VG] = tun->v_resume_mps * o->inv_scale[OBS_ST_VG];
	x0[OBS_ST_MU] = tun->x0_mu;
	x0[OBS_ST_C_FRONT] = GD_R(1.0);
	x0[OBS_ST_C_REAR] = GD_R(1.0);
	if (nx > OBS_ST_AY_GAIN)
		x0[OBS_ST_AY_GAIN] = o->ay_gain_nominal;
	for (i = 0; i < nx; i++) {
		gd_real sd = tun->p0_sd[i] / o->scale[i];

		p0[i * nx + i] = sd * sd;
		q[i * nx + i] = o->q_rate[i] * GD_R(0.01);
	}
	o->q_dt_s = GD_R(0.01);
	for (i = 0; i < OBS_MEAS_N; i++)
		r[i * OBS_MEAS_N + i] = tun->r_sd[i] * tun->r_sd[i];
	lo[OBS_ST_VG] = GD_R(0.0);
	hi[OBS_ST_VG] = WHEEL_MAX_MPS * o->inv_scale[OBS_ST_VG];
	lo[OBS_ST_YAW_RATE] = -YAW_RATE_MAX_RPS;
	hi[OBS_ST_YAW_RATE] = YAW_RATE_MAX_RPS;
	lo[OBS_ST_BETA] = -BETA_MAX_RAD;
	hi[OBS_ST_BETA] = BETA_MAX_RAD;
	for (i = OBS_ST_FY_FL; i <= OBS_ST_FY_RR; i++) {
		lo[i] = -FY_MAX_UNITS;
		hi[i] = FY_MAX_UNITS;
	}
	lo[OBS_ST_MU] = tun->mu_min;
	hi[OBS_ST_MU] = tun->mu_max;
	lo[OBS_ST_C_FRONT] = lo[OBS_ST_C_REAR] = tun->c_scale_min;
	hi[OBS_ST_C_FRONT] = hi[OBS_ST_C_REAR] = tun->c_scale_max;
	lo[OBS_ST_AY_GAIN] = AY_GAIN_MIN;
	hi[OBS_ST_AY_GAIN] = AY_GAIN_MAX;

	ukf_config_defaults(&cfg);
	cfg.nx = nx;
	cfg.nz = OBS_MEAS_N;
	cfg.nu = 0;
	cfg.alpha = tun->alpha;
	cfg.beta = tun->beta;
	cfg.kappa = tun->kappa;
	cfg.x0 = x0;
	cfg.p0 = p0;
	cfg.q = q;
	cfg.r = r;
	cfg.x_min = lo;
	cfg.x_max = hi;
	cfg.f = obs_process;
	cfg.h = obs_measure;
	cfg.ctx = o;
	if (nx <= OBS_ST_AY_GAIN) {
		/* the structured update (docs/ukf.md): r and ay affine, vx = Vg cos beta */
		cfg.lin_rows = (1u << OBS_MEAS_YAW_RATE) | (1u << OBS_MEAS_AY);
		cfg.nonlin_states = (1u << OBS_ST_VG) | (1u << OBS_ST_BETA);
		cfg.h_grad = obs_measure_grad;
	}
	rc = ukf_init(&o->ukf, &cfg);
	if (rc < 0 && ret_field)
		*ret_field = "alpha";
	return rc;
}

int observer_init(struct observer *o, const struct vehicle_params *veh,
                  const struct observer_tuning *tun, const char **ret_field)
{
	int rc;

	assert(o && veh && tun);
	rc = vehicle_params_validate(veh, ret_field);
	if (rc < 0)
		return rc;
	rc = observer_tuning_validate(tun, ret_field);
	if (rc < 0)
		return rc;

	memset(o, 0, sizeof(*o));
	o->veh = *veh;
	o->tun = *tun;
	o->nx = tun->estimate_ay_gain ? OBS_ST_N : OBS_ST_AY_GAIN;
	set_scales(o);
	o->ay_gain_nominal = GD_R(1.0) + veh->roll_gradient_rad_per_g;
	rc = init_ukf(o, ret_field);
	if (rc < 0)
		return rc;
	o->low_speed = 1; /* held until the first step at speed */
	roll_filter_reset(&o->roll);
	o->c_var0 = tun->p0_sd[OBS_ST_C_FRONT] * tun->p0_sd[OBS_ST_C_FRONT];
	o->veh_roll = *veh;
	/* chi-square quantiles of 0.999 for 1, 2 and 3 rows, in proportion to
	 * the configured gate of three rows */
	o->mu_gate[0] = GD_R(0.0);
	o->mu_gate[1] = tun->mu_gate_nis * GD_R(10.83 / 16.27);
	o->mu_gate[2] = tun->mu_gate_nis * GD_R(13.82 / 16.27);
	o->mu_gate[3] = tun->mu_gate_nis;
	rc = mugrid_init(&o->mu_grid, tun->mu_min, tun->mu_max, tun->x0_mu, tun->p0_sd[OBS_ST_MU]);
	if (rc < 0) {
		if (ret_field)
			*ret_field = "x0_mu";
		return rc;
	}
	rc = learn_init(o);
	if (rc < 0) {
		if (ret_field)
			*ret_field = "zero_sd";
		return rc;
	}
	vehicle_inputs_compute(&o->veh, GD_R(0.0), GD_R(0.0), GD_R(0.0), GD_R(0.0), GD_R(0.01), &o->in);
	/* what a refused first step holds: the prior, with its spread, at low
	 * speed (never an all-zero estimate claiming sd 0 and mu below mu_min) */
	fill_output(o, OBS_STATUS_LOW_SPEED, &o->last);
	return 0;
}

const struct observer_counters *observer_counters(const struct observer *o)
{
	return &o->n;
}

/* ---- the step -------------------------------------------------------------- */

static int usable(uint8_t valid, gd_real v, gd_real lo, gd_real hi)
{
	return valid && isfinite(v) && v >= lo && v <= hi;
}

/* The slow states: what a restart of the fast ones keeps. */
static int is_slow(int i)
{
	return i == OBS_ST_MU || i == OBS_ST_C_FRONT || i == OBS_ST_C_REAR || i == OBS_ST_AY_GAIN;
}

/* P back to P0 except the block of the slow states (mu, the stiffness
 * scales, the ay gain), which carries over; their cross terms with the fast
 * states are dropped. */
static void reset_fast_covariance(struct ukf *u, int nx)
{
	gd_real keep[UKF_NX_MAX * UKF_NX_MAX];
	int i, j;

	memcpy(keep, u->p, sizeof(gd_real) * (size_t)(nx * nx));
	memcpy(u->p, u->p0, sizeof(gd_real) * (size_t)(nx * nx));
	for (i = 0; i < nx; i++)
		for (j = 0; j < nx; j++)
			if (is_slow(i) || is_slow(j))
				u->p[i * nx + j] = is_slow(i) && is_slow(j) ? keep[i * nx + j] : GD_R(0.0);
}

/* Kinematic state for speed v: what the filter holds at low speed and starts
 * from when it resumes.  Sideslip of a car rolling without tyre slip, yaw rate
 * measured, forces of a steady turn at the measured ay; the covariance back
 * to P0 except the slow states' block, which carries over. */
static void set_kinematic(struct observer *o, gd_real v, gd_real yaw_rate, gd_real ay)
{
	struct ukf *u = &o->ukf;
	int nx = o->nx, i;
	gd_real l = o->veh.l1_m + o->veh.l2_m;
	gd_real gain = nx > OBS_ST_AY_GAIN ? u->x[OBS_ST_AY_GAIN] : o->ay_gain_nominal;
	gd_real may = o->veh.mass_kg * ay / gain;
	gd_real ff = GD_R(0.5) * may * o->veh.l2_m / l / o->in.cos_delta;
	gd_real fr = GD_R(0.5) * may * o->veh.l1_m / l;

	u->x[OBS_ST_VG] = v * o->inv_scale[OBS_ST_VG];
	u->x[OBS_ST_YAW_RATE] = yaw_rate;
	u->x[OBS_ST_BETA] = GD_ATAN(o->veh.l2_m * o->in.tan_delta / l);
	u->x[OBS_ST_FY_FL] = ff * o->inv_scale[OBS_ST_FY_FL];
	u->x[OBS_ST_FY_FR] = ff * o->inv_scale[OBS_ST_FY_FR];
	u->x[OBS_ST_FY_RL] = fr * o->inv_scale[OBS_ST_FY_RL];
	u->x[OBS_ST_FY_RR] = fr * o->inv_scale[OBS_ST_FY_RR];
	for (i = 0; i < nx; i++) {
		if (u->x[i] < u->x_min[i])
			u->x[i] = u->x_min[i];
		if (u->x[i] > u->x_max[i])
			u->x[i] = u->x_max[i];
	}
	reset_fast_covariance(u, nx);
}

void observer_reset(struct observer *o)
{
	struct ukf *u = &o->ukf;
	gd_real cf = u->x[OBS_ST_C_FRONT], cr = u->x[OBS_ST_C_REAR];
	gd_real pf = u->p[OBS_ST_C_FRONT * o->nx + OBS_ST_C_FRONT];
	gd_real pr = u->p[OBS_ST_C_REAR * o->nx + OBS_ST_C_REAR];
	gd_real pfr = u->p[OBS_ST_C_FRONT * o->nx + OBS_ST_C_REAR];

	/* the fast states and mu start afresh; the learned stiffness stays */
	ukf_reset(u);
	mugrid_reset(&o->mu_grid);
	o->grid_elapsed_s = GD_R(0.0);
	o->grid_steps = 0;
	o->grid_gated = 0;
	o->relax_have = 0;
	o->relax_elapsed_s = GD_R(0.0);
	if (isfinite(cf) && isfinite(cr) && isfinite(pf) && isfinite(pr) && isfinite(pfr) &&
	    pf > GD_R(0.0) && pr > GD_R(0.0) && pfr * pfr < pf * pr) {
		u->x[OBS_ST_C_FRONT] = cf;
		u->x[OBS_ST_C_REAR] = cr;
		u->p[OBS_ST_C_FRONT * o->nx + OBS_ST_C_FRONT] = pf;
		u->p[OBS_ST_C_REAR * o->nx + OBS_ST_C_REAR] = pr;
		u->p[OBS_ST_C_FRONT * o->nx + OBS_ST_C_REAR] = pfr;
		u->p[OBS_ST_C_REAR * o->nx + OBS_ST_C_FRONT] = pfr;
	}
	roll_filter_reset(&o->roll);
	o->tilt_mps2 = GD_R(0.0);
	o->low_speed = 1;
	o->pending_dt_s = GD_R(0.0);
	o->n.resets++;
}

static void set_q(struct observer *o, gd_real dt)
{
	int nx = o->nx, i;

	if (dt == o->q_dt_s)
		return;
	for (i = 0; i < nx; i++)
		o->ukf.q[i * nx + i] = o->q_rate[i] * dt;
	o->q_dt_s = dt;
}

static void fill_output(const struct observer *o, uint32_t status, struct observer_output *ret)
{
	const struct ukf *u = &o->ukf;
	int nx = o->nx, w;
	gd_real sd[OBS_ST_N];
	int i;

	for (i = 0; i < nx; i++) {
		gd_real v = u->p[i * nx + i];

		sd[i] = GD_SQRT(v > GD_R(0.0) ? v : GD_R(0.0)) * o->scale[i];
	}
	ret->vg_mps = u->x[OBS_ST_VG] * o->scale[OBS_ST_VG];
	ret->vg_sd_mps = sd[OBS_ST_VG];
	ret->yaw_rate_rps = u->x[OBS_ST_YAW_RATE];
	ret->yaw_rate_sd_rps = sd[OBS_ST_YAW_RATE];
	ret->beta_rad = u->x[OBS_ST_BETA];
	ret->beta_sd_rad = sd[OBS_ST_BETA];
	for (w = 0; w < VEHICLE_WHEEL_N; w++) {
		ret->fy_n[w] = u->x[OBS_ST_FY_FL + w] * o->scale[OBS_ST_FY_FL + w];
		ret->fy_sd_n[w] = sd[OBS_ST_FY_FL + w];
	}
	ret->mu = o->mu_grid.mean;
	ret->mu_sd = o->mu_grid.sd;
	ret->mu_used = o->mu_used_mps2 / VEHICLE_G_MPS2;
	ret->c_front = u->x[OBS_ST_C_FRONT];
	ret->c_front_sd = sd[OBS_ST_C_FRONT];
	ret->c_rear = u->x[OBS_ST_C_REAR];
	ret->c_rear_sd = sd[OBS_ST_C_REAR];
	if (nx > OBS_ST_AY_GAIN) {
		ret->ay_gain = u->x[OBS_ST_AY_GAIN];
		ret->ay_gain_sd = sd[OBS_ST_AY_GAIN];
	} else {
		ret->ay_gain = o->ay_gain_nominal;
		ret->ay_gain_sd = GD_R(0.0);
	}
	if (ret->mu <= o->tun.mu_min || ret->mu >= o->tun.mu_max)
		status |= OBS_STATUS_MU_AT_BOUND;
	ret->status = status;
}

/* Time constants of the friction in use and of the steadiness test (chosen:
 * longer than the accelerometers' noise, shorter than a lane change). */
#define MU_USED_TAU_S GD_R(0.1)
#define MU_PEAK_TAU_S GD_R(20.0)
#define STEADY_TAU_S GD_R(0.5)
#define STEADY_AY_RATE_MPS3 GD_R(0.3)  /* a turn steadier than this is steady: */
#define STEADY_YAW_ACC_RPS2 GD_R(0.02)
#define STEADY_STEER_RATE_RPS GD_R(0.05) /* at the steering wheel */
#define STEADY_MIN_S GD_R(1.0)         /* ... for this long, and each signal near its
                                          low-passed value (4 noise sds, gripsim's): */
#define STEADY_AY_DEV_MPS2 GD_R(0.5)
#define STEADY_YAW_DEV_RPS GD_R(0.02)
#define STEADY_STEER_DEV_RAD GD_R(0.02)
#define LEARN_MIN_VX_MPS GD_R(8.0)     /* below: the kinematic relations are too coarse */
#define STANDSTILL_MPS GD_R(0.05)      /* every wheel slower than this: standing */
/* The stiffness is learned once the zeros are known this well (chosen,
 * measured): the scale is slow (its process noise 2e-4 per root second) and
 * gathers left and right turns alike, in which a zero's error has opposite
 * signs, and the zeros' remaining sds are already in R of the yaw and ay
 * rows.  Gated at zeros known to 0.002 rad/s (YAW_ZERO_KNOWN_RPS) and
 * 0.005 rad it was still unlearned after 60-120 s of ordinary
 * driving without a standstill (10 random cars: 6.1 / 5.4 % off the
 * effective stiffness, the user's error); at three and four times those it
 * learned to 3.4 / 3.9 %, with beta RMSE braking in a corner 0.147 ->
 * 0.093 deg (warm medians). */
#define STIFF_YAW_ZERO_KNOWN_RPS GD_R(0.006)  /* 0.34 deg/s */
#define STIFF_STEER_ZERO_KNOWN_RAD GD_R(0.02) /* 1.15 deg at the steering wheel */
/* The steering and ay lines take samples once the yaw-rate zero is known as
 * well as the stiffness needs it (chosen, measured): its remaining sd is
 * noise in their samples.  Gated at 0.002 rad/s the chain was yaw zero, then
 * steering zero, then stiffness, and 60-120 s of ordinary driving rarely
 * reached the stiffness; at 0.006 (10 random cars, warm medians) the learned
 * stiffness went from 3.7 / 5.5 % to 1.7 / 3.2 % off the effective value,
 * the steering zero from 0.060 to 0.037 deg, sine-snow's mu RMSE from 0.119
 * to 0.094 and the worst beta braking in a corner from 1.34 to 0.43 deg
 * (the ay zero 0.0054 -> 0.0071 m/s^2).  Without a gate (0.0101, above the
 * prior's sd) the lines learned the yaw zero's error as their own: steering
 * zero 0.130 deg, sine-snow 0.200. */
#define YAW_ZERO_KNOWN_RPS STIFF_YAW_ZERO_KNOWN_RPS
#define YAW_LINE_MAX_AX_MPS2 GD_R(0.5) /* the yaw line's samples: hardly braking, */
#define YAW_LINE_MAX_AY_MPS2 GD_R(1.0) /* nearly straight */

/* The sensor zeros from the kinematic relations that hold whatever the tyres
 * do (docs/model.md, "Learning the car").  yaw, ay: the sensor's readings;
 * vx the wheels' speed; ay_lin: the body ay below which the tyres are linear. */
static void learn_zeros(struct observer *o, const struct observer_sample *in, int have_yaw,
                        int have_ay, unsigned wheel_mask, gd_real vx, gd_real ay_lin, gd_real dt)
{
	gd_real yaw = in->yaw_rate_rps, ay = in->ay_mps2;
	gd_real b_r = o->zero_yaw.theta[LEARN_A];
	gd_real yaw_c = yaw - b_r;
	gd_real sd_b = learn_line_sd(&o->zero_yaw, LEARN_A);
	int w, standing = wheel_mask == (1u << VEHICLE_WHEEL_N) - 1u;

	learn_line_predict(&o->zero_yaw, dt);
	learn_line_predict(&o->zero_steer, dt);
	learn_line_predict(&o->zero_ay, dt);
	for (w = 0; w < VEHICLE_WHEEL_N; w++)
		standing &= GD_FABS(in->wheel_mps[w]) < STANDSTILL_MPS;

	/* yaw-rate zero: at a standstill the sensor reads its zero; moving, the
	 * rear wheels' speed difference over the track is the yaw rate, up to
	 * their rolling radii's difference (the line's slope in vx).  Only
	 * rolling nearly straight and without braking or drive: a braked or
	 * driven wheel slips in proportion to its force over its load, and the
	 * load differs left and right in a turn (at 2.6 m/s^2 and 2 m/s^2 of
	 * braking the slips differ by 0.4 %, 0.07 rad/s at 90 km/h). */
	if (have_yaw && standing) {
		(void)learn_line_update(&o->zero_yaw, GD_R(0.0), yaw, dt);
	} else if (have_yaw && !o->low_speed && vx > LEARN_MIN_VX_MPS &&
	           (wheel_mask & (1u << VEHICLE_WHEEL_RL)) && (wheel_mask & (1u << VEHICLE_WHEEL_RR)) &&
	           GD_FABS(in->ax_mps2) < YAW_LINE_MAX_AX_MPS2 && GD_FABS(yaw) < GD_R(0.15) &&
	           (!have_ay || GD_FABS(ay) < YAW_LINE_MAX_AY_MPS2)) {
		gd_real r_w = (in->wheel_mps[VEHICLE_WHEEL_RR] - in->wheel_mps[VEHICLE_WHEEL_RL]) /
		              o->veh.track_m;

		(void)learn_line_update(&o->zero_yaw, vx, yaw - r_w, dt);
	}
	if (!have_yaw || !have_ay || o->low_speed || vx < LEARN_MIN_VX_MPS ||
	    o->steady_s < STEADY_MIN_S || GD_FABS(in->ax_mps2) > GD_R(2.0))
		return;

	/* both lines below use the learned yaw-rate zero: until it is known
	 * (YAW_ZERO_KNOWN_RPS) they learn nothing, and its remaining error is
	 * noise of their samples */
	if (sd_b > YAW_ZERO_KNOWN_RPS)
		return;

	/* in a steady turn the body's ay is vx r, and the sensor reads it with
	 * the roll's tilt (the gain) above its zero */
	(void)learn_line_update_var(&o->zero_ay, vx * yaw_c, ay, dt,
	                            (o->zero_ay.theta[LEARN_B] * vx * sd_b) * (o->zero_ay.theta[LEARN_B] * vx * sd_b));

	/* the linear single-track car in a steady turn: the road-wheel angle is
	 * L r / vx + K ay; the steering wheel reads ratio times that above its
	 * zero (K: the understeer gradient, learned alongside) */
	{
		gd_real gain = o->zero_ay.theta[LEARN_B];
		gd_real ay_body = (ay - o->zero_ay.theta[LEARN_A]) / gain;
		gd_real l = o->veh.l1_m + o->veh.l2_m;

		gd_real e = o->veh.steering_ratio * l * sd_b / vx;

		if (GD_FABS(ay_body) < ay_lin)
			(void)learn_line_update_var(&o->zero_steer, ay_body,
			                            in->steer_wheel_rad - o->veh.steering_ratio * l * yaw_c / vx,
			                            dt, e * e);
	}
}

/* mu's grid (docs/model.md, "Honest mu"); the figures are chosen: */
#define GRID_PERIOD_STEPS 5u         /* evidence taken every 5th step (20 Hz at 10 ms):
                                       counted in steps, not seconds, so that a replay
                                       with other receive times samples the same steps */
#define GRID_CORR_S GD_R(0.5)       /* the model errors' correlation time: evidence
                                       over GRID_CORR_S counts as one sample */
#define GRID_MEMORY_S GD_R(2.0)     /* evidence fades with this time constant */
#define GRID_SHAPE_SHARE GD_R(0.03) /* the tyre curve's shape error, share of the force */
#define GRID_SHAPE_VAR GD_R(0.16)   /* the relative error of the curve's departure from
                                       linear: sd 0.4 (n = 3 against the best n of real
                                       tyres, 2.2 to 3.5: docs/model.md) */
#define GRID_FORCE_SD_N GD_R(30.0)  /* a floor of the residual's sd, per axle */
#define GRID_SLIP_SD_RAD GD_R(0.005) /* a floor of the sideslip bias's sd (0.29 deg) */

/* Time passes for mu: its evidence fades. */
static void grid_time(struct observer *o, gd_real dt)
{
	o->grid_elapsed_s += dt;
	o->relax_elapsed_s += dt;
	o->grid_steps++;
	mugrid_decay(&o->mu_grid, GD_R(1.0) - dt / (GRID_MEMORY_S + dt));
}

/* The UKF's consider state mu at the grid's mean and variance; its cross
 * covariances keep their correlation coefficients.  The variance is capped
 * so that the sigma points, gamma sds either side of the mean, stay above
 * the friction in use less its margin (the grid's own floor): no road below
 * it could carry the measured acceleration, and a sigma point there
 * saturates every tyre at once and drags the predicted force down, which
 * the filter makes up with slip.  Measured on a random car braking gently
 * in a 0.27 g bend at 100 km/h: without the cap beta drifted 1.8 deg and
 * the grid read the slip error as saturation (mu 0.18, declared
 * observable, on a dry road); with mu held at the truth the same run was
 * within 0.07 deg. */
static void mu_to_ukf(struct observer *o)
{
	struct ukf *u = &o->ukf;
	const int nx = o->nx;
	gd_real v_old = u->p[OBS_ST_MU * nx + OBS_ST_MU];
	gd_real v_new = o->mu_grid.sd * o->mu_grid.sd;
	gd_real lb = o->mu_used_mps2 / VEHICLE_G_MPS2 - o->tun.mu_used_margin, room;
	int i;

	if (lb < o->tun.mu_min)
		lb = o->tun.mu_min;
	room = (o->mu_grid.mean - lb) / u->gamma;
	if (room < GD_R(0.0))
		room = GD_R(0.0);
	if (v_new > room * room)
		v_new = room * room;
	if (v_new < GD_R(1e-8))
		v_new = GD_R(1e-8);
	if (v_old > GD_R(0.0)) {
		gd_real k = GD_SQRT(v_new / v_old);

		for (i = 0; i < nx; i++)
			if (i != OBS_ST_MU) {
				u->p[OBS_ST_MU * nx + i] *= k;
				u->p[i * nx + OBS_ST_MU] *= k;
			}
	}
	u->p[OBS_ST_MU * nx + OBS_ST_MU] = v_new;
	u->x[OBS_ST_MU] = o->mu_grid.mean;
}

/* The biases' variances of each axle: the stiffness scale's relative
 * variance, the shape's (GRID_SHAPE_VAR) and the sideslip's. */
static void grid_bias_var(const struct observer *o, gd_real ret[MUGRID_AXLES][MUGRID_BIASES])
{
	const struct ukf *u = &o->ukf;
	const int nx = o->nx;
	gd_real kf = u->x[OBS_ST_C_FRONT], kr = u->x[OBS_ST_C_REAR];
	gd_real vb = u->p[OBS_ST_BETA * nx + OBS_ST_BETA];

	ret[0][MUGRID_BIAS_STIFFNESS] = u->p[OBS_ST_C_FRONT * nx + OBS_ST_C_FRONT] / (kf * kf);
	ret[1][MUGRID_BIAS_STIFFNESS] = u->p[OBS_ST_C_REAR * nx + OBS_ST_C_REAR] / (kr * kr);
	ret[0][MUGRID_BIAS_SHAPE] = ret[1][MUGRID_BIAS_SHAPE] = GRID_SHAPE_VAR;
	/* the filter's own sideslip variance, at least GRID_SLIP_SD_RAD's: its
	 * errors from a wrong configuration are larger than it knows */
	ret[0][MUGRID_BIAS_SLIP] = ret[1][MUGRID_BIAS_SLIP] =
		vb > GRID_SLIP_SD_RAD * GRID_SLIP_SD_RAD ? vb : GRID_SLIP_SD_RAD * GRID_SLIP_SD_RAD;
}

#define GRID_RELAX_GAP_S GD_R(0.5) /* a longer gap: the curve restarts in steady state */

/* The tyres' forces lag their slip angles by the relaxation length: the
 * UKF's force is relaxed, and compared with the steady-state curve it would
 * read as saturation while the force builds up.  So the curve at every node
 * (and its regressors) is relaxed the same way over the span since the last
 * evidence, the steady-state values taken as linear in time between the two
 * evidence times (first-order hold).  In place: smp's r and a hold the
 * steady-state curve and its regressors on entry, the relaxed ones on
 * return. */
static void grid_relax(struct observer *o, struct mugrid_sample smp[MUGRID_AXLES], gd_real v_mps)
{
	gd_real t = o->relax_elapsed_s, a, keep, c0, c1;
	int axle, i, b;

	o->relax_elapsed_s = GD_R(0.0);
	if (!o->relax_have || t > GRID_RELAX_GAP_S || t <= GD_R(0.0) || v_mps <= GD_R(0.0)) {
		for (axle = 0; axle < MUGRID_AXLES; axle++) {
			o->relax_ss[axle] = smp[axle];
			o->relax_out[axle] = smp[axle];
		}
		o->relax_have = 1;
		return;
	}
	a = v_mps * t / o->veh.relax_len_m;
	keep = GD_EXP(-a);
	/* y1 = keep y0 + c0 u0 + c1 u1 for u linear from u0 to u1 */
	c1 = a > GD_R(1e-6) ? GD_R(1.0) - (GD_R(1.0) - keep) / a : a / GD_R(2.0);
	c0 = GD_R(1.0) - keep - c1;
	for (axle = 0; axle < MUGRID_AXLES; axle++) {
		struct mugrid_sample *ss = &o->relax_ss[axle], *y = &o->relax_out[axle], *u1 = &smp[axle];

		for (i = 0; i < MUGRID_N; i++) {
			gd_real r = keep * y->r[i] + c0 * ss->r[i] + c1 * u1->r[i];

			ss->r[i] = u1->r[i];
			y->r[i] = u1->r[i] = r;
			for (b = 0; b < MUGRID_BIASES; b++) {
				gd_real x = keep * y->a[i][b] + c0 * ss->a[i][b] + c1 * u1->a[i][b];

				ss->a[i][b] = u1->a[i][b];
				y->a[i][b] = u1->a[i][b] = x;
			}
		}
	}
}

/* The tyres' evidence on mu over the last elapsed_s: per axle, the force
 * the UKF estimates against the steady-state curve at each node, at the
 * estimated slip angles and the learned stiffness.  The errors of the
 * stiffness, the curve's shape and the sideslip are biases over a stretch
 * of driving, and marginalised as such; what is white is the force's own
 * uncertainty and a floor. */
static void grid_evidence(struct observer *o, gd_real elapsed_s, gd_real mu_lb)
{
	const struct ukf *u = &o->ukf;
	const struct vehicle_params *p = &o->veh;
	const int nx = o->nx;
	struct mugrid *g = &o->mu_grid;
	struct mugrid_sample smp[MUGRID_AXLES];
	struct mugrid_post post;
	gd_real ta[VEHICLE_WHEEL_N], s, c, bias[MUGRID_AXLES][MUGRID_BIASES];
	gd_real v = u->x[OBS_ST_VG] * o->scale[OBS_ST_VG];
	gd_real weight = elapsed_s / GRID_CORR_S, f_est_axle[MUGRID_AXLES];
	int axle, i, tries;

	if (weight > GD_R(1.0))
		weight = GD_R(1.0);
	vehicle_model_sincos(u->x[OBS_ST_BETA], &s, &c);
	vehicle_model_tan_alpha(p, &o->in, v * c, v * s, u->x[OBS_ST_YAW_RATE], ta);
	for (axle = 0; axle < MUGRID_AXLES; axle++) {
		int w0 = axle == 0 ? VEHICLE_WHEEL_FL : VEHICLE_WHEEL_RL;
		int s0 = OBS_ST_FY_FL + w0, s1 = s0 + 1, sk = axle == 0 ? OBS_ST_C_FRONT : OBS_ST_C_REAR;
		gd_real sc = o->scale[s0];
		gd_real k = u->x[sk];
		gd_real f_est = (u->x[s0] + u->x[s1]) * sc;

		f_est_axle[axle] = f_est;
		smp[axle].v = (u->p[s0 * nx + s0] + u->p[s1 * nx + s1] + GD_R(2.0) * u->p[s0 * nx + s1]) * sc * sc +
		              GRID_FORCE_SD_N * GRID_FORCE_SD_N + GRID_SHAPE_SHARE * GRID_SHAPE_SHARE * f_est * f_est;
		for (i = 0; i < MUGRID_N; i++) {
			gd_real f = GD_R(0.0), slope = GD_R(0.0), fk = GD_R(0.0), fl = GD_R(0.0);
			int w;

			for (w = w0; w < w0 + 2; w++) {
				gd_real gr, ig, sl;
				gd_real e = vehicle_model_grip(&o->in, w, g->mu[i], g->inv_mu[i], &gr, &ig);

				f += e * vehicle_model_tyre_slope(p, k * o->in.c_npr[w], ta[w], gr, ig, &sl);
				slope += e * sl;
				/* the curve depends on c tan a alone below its grip, so
				 * k df/dk = tan a df/d(tan a) */
				fk += e * sl * ta[w];
				fl += k * o->in.c_npr[w] * ta[w];
			}
			smp[axle].r[i] = f; /* the curve; the residual after relaxing */
			smp[axle].a[i][MUGRID_BIAS_STIFFNESS] = fk;
			/* the departure from the linear force: saturation and the
			 * friction ellipse's share, both as uncertain as the curve */
			smp[axle].a[i][MUGRID_BIAS_SHAPE] = fl - f;
			/* both axles' slip falls as beta grows: the residual rises */
			smp[axle].a[i][MUGRID_BIAS_SLIP] = slope;
		}
	}
	grid_relax(o, smp, v);
	for (axle = 0; axle < MUGRID_AXLES; axle++)
		for (i = 0; i < MUGRID_N; i++)
			smp[axle].r[i] = f_est_axle[axle] - smp[axle].r[i];
	grid_bias_var(o, bias);
	/* one sample never moves mu by more than its sd: a sample that would
	 * is taken with its weight scaled by sd / move (and halved after that
	 * while it still does), counted.  The scaling keeps the result
	 * continuous in the inputs, so that the last bits of a libm cannot
	 * send two machines down two paths. */
	for (tries = 0; tries < 8; tries++) {
		gd_real move;

		if (mugrid_candidate(g, smp, weight, (const gd_real(*)[MUGRID_BIASES])bias, mu_lb, &post) < 0)
			return;
		move = GD_FABS(post.mean - g->mean);
		if (move <= g->sd) {
			mugrid_take(g, &post);
			return;
		}
		weight *= tries == 0 ? g->sd / move : GD_R(0.5);
		if (tries == 0)
			o->n.mu_step_capped++;
	}
	(void)mugrid_posterior(g, (const gd_real(*)[MUGRID_BIASES])bias, mu_lb);
}

/* Every tyre's predicted force below lin_util_max of the lowest plausible
 * grip mu_low Fz (the body's ay alone misses tyres that push against each
 * other in a yaw transient). */
static int tyres_linear(const struct observer *o, gd_real mu_low)
{
	const struct ukf *u = &o->ukf;
	int w;

	for (w = 0; w < VEHICLE_WHEEL_N; w++) {
		gd_real f = GD_FABS(u->x[OBS_ST_FY_FL + w] * o->scale[OBS_ST_FY_FL + w]);

		if (f > o->tun.lin_util_max * mu_low * o->in.fz_n[w])
			return 0;
	}
	return 1;
}

/* What one step has found of its inputs, handed from stage to stage. */
struct obs_step {
	gd_real dt_s;        /* the span to predict: this step's and refused ones' */
	gd_real ax_mps2;     /* longitudinal acceleration; 0 when not usable */
	gd_real ay_mps2;     /* lateral acceleration, learned offset removed; 0 when not usable */
	gd_real yaw_rps;     /* yaw rate, learned zero removed; 0 when not usable */
	gd_real steer_rad;   /* steering-wheel angle, learned zero removed */
	gd_real vx_mps;      /* speed from the wheels; valid when have_vx */
	gd_real v_ref_mps;   /* the speed the low-speed hold judges */
	gd_real mu_low;      /* the lowest plausible grip */
	unsigned wheel_mask; /* bit w: wheel w usable */
	int have_vx, have_yaw, have_ay;
	int learning;        /* the stiffness is learned in this update */
	int gated;           /* the update was an outlier for mu */
	unsigned ukf_events; /* UKF_EVENT_* of the step's predict and updates */
	uint32_t status;     /* OBS_STATUS_* so far */
};

/* The step cannot run (no time step, or no steering): the last output again,
 * marked refused; the time is kept for the next step that runs. */
static int refuse_step(struct observer *o, const struct observer_sample *in,
                       struct observer_output *ret)
{
	const gd_real dt = in->dt_s;

	o->n.refused_steps++;
	o->n.rejected_fields++;
	if (isfinite(dt) && dt > GD_R(0.0) && dt <= o->tun.dt_max_s)
		o->pending_dt_s += dt;
	*ret = o->last;
	ret->status = (o->last.status & (OBS_STATUS_LOW_SPEED | OBS_STATUS_MU_AT_BOUND)) |
	              OBS_STATUS_STEP_REFUSED | OBS_STATUS_INPUT_REJECTED;
	ret->nis = GD_R(0.0);
	ret->nis_dof = 0;
	ret->mu_info = GD_R(0.0);
	return -EINVAL;
}

/* 1. Which inputs are usable, with the learned zeros removed; the time step,
 * with refused steps' time added.  -EINVAL when the step cannot run. */
static int take_inputs(struct observer *o, const struct observer_sample *in, struct obs_step *s)
{
	const struct observer_tuning *t = &o->tun;
	unsigned rejected = 0;
	gd_real dt = in->dt_s;
	int w;

	if (!isfinite(dt) || dt <= GD_R(0.0) || dt > t->dt_max_s ||
	    !usable(in->steer_valid, in->steer_wheel_rad, -STEER_MAX_RAD, STEER_MAX_RAD))
		return -EINVAL;
	if (usable(in->ax_valid, in->ax_mps2, -ACCEL_MAX_MPS2, ACCEL_MAX_MPS2))
		s->ax_mps2 = in->ax_mps2;
	else
		rejected++;
	s->have_ay = usable(in->ay_valid, in->ay_mps2, -ACCEL_MAX_MPS2, ACCEL_MAX_MPS2);
	if (s->have_ay)
		s->ay_mps2 = in->ay_mps2 - o->zero_ay.theta[LEARN_A];
	else
		rejected++;
	s->have_yaw = usable(in->yaw_rate_valid, in->yaw_rate_rps, -YAW_RATE_MAX_RPS, YAW_RATE_MAX_RPS);
	if (s->have_yaw)
		s->yaw_rps = in->yaw_rate_rps - o->zero_yaw.theta[LEARN_A];
	else
		rejected++;
	for (w = 0; w < VEHICLE_WHEEL_N; w++) {
		if (usable(in->wheel_valid[w], in->wheel_mps[w], WHEEL_MIN_MPS, WHEEL_MAX_MPS))
			s->wheel_mask |= 1u << w;
		else
			rejected++;
	}
	if (rejected) {
		s->status |= OBS_STATUS_INPUT_REJECTED;
		o->n.rejected_fields += rejected;
	}
	s->steer_rad = in->steer_wheel_rad - o->zero_steer.theta[LEARN_A];

	/* a gap longer than dt_max (refused steps in a row): start afresh */
	dt += o->pending_dt_s;
	o->pending_dt_s = GD_R(0.0);
	if (dt > t->dt_max_s) {
		/* too long to predict across: restart from the kinematic state and
		 * predict this step's own dt only */
		dt = in->dt_s;
		if (!o->low_speed) {
			o->low_speed = 1;
			s->status |= OBS_STATUS_FILTER_RESET;
			o->n.resets++;
		}
	}
	s->dt_s = dt;
	return 0;
}

/* 2. The step's model inputs, computed once for every sigma point; the
 * relaxation runs on the current speed estimate.  The roll filter takes the
 * learned ay gain as its roll gradient. */
static void model_inputs(struct observer *o, const struct observer_sample *in, struct obs_step *s)
{
	struct ukf *u = &o->ukf;

	if (s->have_ay) {
		gd_real rho = o->zero_ay.theta[LEARN_B] - GD_R(1.0);

		o->veh_roll.roll_gradient_rad_per_g = rho < GD_R(0.0) ? GD_R(0.0) : rho;
		o->tilt_mps2 = roll_filter_step(&o->roll, &o->veh_roll, s->ay_mps2, s->dt_s);
	}
	vehicle_inputs_compute_tilt(&o->veh, s->steer_rad, s->ax_mps2, s->ay_mps2,
	                            s->have_ay ? o->tilt_mps2 : GD_R(0.0),
	                            u->x[OBS_ST_VG] * o->scale[OBS_ST_VG], s->dt_s, &o->in);
	s->have_vx = vehicle_vx_from_wheels(&o->veh, &o->in, in->wheel_mps, s->wheel_mask,
	                                    s->yaw_rps, u->x[OBS_ST_BETA], s->ax_mps2,
	                                    &s->vx_mps) > 0;
}

/* 3. The friction in use (docs/model.md, "Honest mu"): the horizontal
 * acceleration without the roll's tilt, low-passed, and its recent peak;
 * whether the manoeuvre is steady; and the lowest grip that is still
 * plausible: the grid's 5 % quantile, or the recent peak of the friction in
 * use. */
static void friction_in_use(struct observer *o, struct obs_step *s)
{
	const gd_real dt = s->dt_s, ax = s->ax_mps2, yaw = s->yaw_rps, steer = s->steer_rad;
	const gd_real ayb = s->have_ay ? s->ay_mps2 - o->tilt_mps2 : GD_R(0.0);
	gd_real k = dt / (MU_USED_TAU_S + dt);
	gd_real ah = GD_SQRT(ax * ax + ayb * ayb);
	gd_real pa = o->ay_lp_mps2, pr = o->yaw_lp_rps, ps = o->steer_lp_rad;
	gd_real mu_low;

	o->mu_used_mps2 += k * (ah - o->mu_used_mps2);
	o->mu_peak -= o->mu_peak * dt / MU_PEAK_TAU_S;
	if (o->mu_used_mps2 / VEHICLE_G_MPS2 > o->mu_peak)
		o->mu_peak = o->mu_used_mps2 / VEHICLE_G_MPS2;
	/* steady: the low-passed ay, yaw rate and steering angle have changed
	 * slowly for STEADY_MIN_S */
	k = dt / (STEADY_TAU_S + dt);
	o->ay_lp_mps2 += k * (ayb - o->ay_lp_mps2);
	o->ay_rate_mps3 += k * ((o->ay_lp_mps2 - pa) / dt - o->ay_rate_mps3);
	o->yaw_lp_rps += k * (yaw - o->yaw_lp_rps);
	o->yaw_rate_rps2 += k * ((o->yaw_lp_rps - pr) / dt - o->yaw_rate_rps2);
	o->steer_lp_rad += k * (steer - o->steer_lp_rad);
	o->steer_rate_rps += k * ((o->steer_lp_rad - ps) / dt - o->steer_rate_rps);
	/* the rates of the low-passed signals lag; each signal's distance from
	 * its low-passed value catches the start of a manoeuvre at once */
	if (s->have_ay && s->have_yaw && GD_FABS(o->ay_rate_mps3) < STEADY_AY_RATE_MPS3 &&
	    GD_FABS(o->yaw_rate_rps2) < STEADY_YAW_ACC_RPS2 &&
	    GD_FABS(o->steer_rate_rps) < STEADY_STEER_RATE_RPS &&
	    GD_FABS(ayb - o->ay_lp_mps2) < STEADY_AY_DEV_MPS2 &&
	    GD_FABS(yaw - o->yaw_lp_rps) < STEADY_YAW_DEV_RPS &&
	    GD_FABS(steer - o->steer_lp_rad) < STEADY_STEER_DEV_RAD)
		o->steady_s += dt;
	else
		o->steady_s = GD_R(0.0);

	mu_low = mugrid_quantile(&o->mu_grid, GD_R(0.05));
	if (mu_low < o->mu_peak)
		mu_low = o->mu_peak;
	if (mu_low < o->tun.mu_min)
		mu_low = o->tun.mu_min;
	s->mu_low = mu_low;
}

/* 4. The low-speed hold, with hysteresis.  1 when the step ends here (the
 * kinematic state, *ret filled). */
static int low_speed_hold(struct observer *o, struct obs_step *s, struct observer_output *ret)
{
	struct ukf *u = &o->ukf;
	const struct observer_tuning *t = &o->tun;
	const gd_real v_ref = s->have_vx ? s->vx_mps : u->x[OBS_ST_VG] * o->scale[OBS_ST_VG];

	s->v_ref_mps = v_ref;
	if (!o->low_speed && v_ref < t->v_min_mps)
		o->low_speed = 1;
	if (!o->low_speed)
		return 0;
	if (!s->have_vx || v_ref <= t->v_resume_mps) {
		grid_time(o, s->dt_s);
		mu_to_ukf(o);
		set_kinematic(o, s->have_vx ? (v_ref > GD_R(0.0) ? v_ref : GD_R(0.0)) : GD_R(0.0),
		              s->yaw_rps, s->ay_mps2);
		o->n.low_speed_steps++;
		fill_output(o, s->status | OBS_STATUS_LOW_SPEED, ret);
		o->last = *ret;
		return 1;
	}
	set_kinematic(o, v_ref, s->yaw_rps, s->ay_mps2);
	o->low_speed = 0;
	o->n.resets++;
	s->status |= OBS_STATUS_FILTER_RESET;
	return 0;
}

/* What the UKF's recovery ladder did in this step's calls. */
static void recovery_status(struct observer *o, struct obs_step *s)
{
	if (s->ukf_events)
		s->status |= OBS_STATUS_RECOVERED;
	if (s->ukf_events & UKF_EVENT_RESET) {
		s->status |= OBS_STATUS_FILTER_RESET;
		o->n.resets++;
	}
}

/* 5. Predict; the model is the identity on the slow states, so their means
 * are put back exactly, not as the weighted sum's rounding.  mu enters at
 * its grid's mean and variance.  1 when the step ends here (the prediction
 * failed: a fresh start, *ret filled). */
static int predict(struct observer *o, struct obs_step *s, struct observer_output *ret)
{
	struct ukf *u = &o->ukf;
	const int nx = o->nx;
	gd_real mu_prior, gain_prior, cf, cr;
	int rc;

	grid_time(o, s->dt_s);
	mu_to_ukf(o);
	set_q(o, s->dt_s);
	mu_prior = u->x[OBS_ST_MU];
	gain_prior = nx > OBS_ST_AY_GAIN ? u->x[OBS_ST_AY_GAIN] : GD_R(0.0);
	cf = u->x[OBS_ST_C_FRONT];
	cr = u->x[OBS_ST_C_REAR];
	centre_set(o, u->x);
	rc = ukf_predict(u, NULL, s->dt_s);
	o->centre.valid = 0;
	s->ukf_events |= u->events;
	if (rc == 0) {
		u->x[OBS_ST_MU] = mu_prior;
		u->x[OBS_ST_C_FRONT] = cf;
		u->x[OBS_ST_C_REAR] = cr;
		if (nx > OBS_ST_AY_GAIN)
			u->x[OBS_ST_AY_GAIN] = gain_prior;
		s->status |= OBS_STATUS_RUNNING;
		return 0;
	}
	/* cannot happen with finite inputs; should it, start afresh */
	set_kinematic(o, s->v_ref_mps, s->yaw_rps, s->ay_mps2);
	o->n.resets++;
	recovery_status(o, s);
	fill_output(o, s->status | OBS_STATUS_FILTER_RESET, ret);
	o->last = *ret;
	return 1;
}

/* 6. Update with what was measured.  The stiffness is learned only while
 * every tyre is surely linear (the friction in use well below the lowest
 * plausible grip), and after the sensor zeros (an unknown steering zero
 * would pass for a stiffness error); otherwise it is a consider state.  The
 * learned zeros' uncertainty is measurement noise of the rows they correct.
 * An outlier by mu's gate is taken by the fast states only. */
static void update(struct observer *o, struct obs_step *s, struct observer_output *ret)
{
	struct ukf *u = &o->ukf;
	const struct observer_tuning *t = &o->tun;
	const int nx = o->nx;
	gd_real z[OBS_MEAS_N];
	unsigned mask = 0, hold;
	struct ukf_update_info ui;
	int rows, rc;

	z[OBS_MEAS_VX] = s->vx_mps;
	z[OBS_MEAS_YAW_RATE] = s->yaw_rps;
	z[OBS_MEAS_AY] = s->ay_mps2;
	if (s->have_vx)
		mask |= 1u << OBS_MEAS_VX;
	if (s->have_yaw)
		mask |= 1u << OBS_MEAS_YAW_RATE;
	if (s->have_ay)
		mask |= 1u << OBS_MEAS_AY;
	{
		gd_real sd_b = learn_line_sd(&o->zero_yaw, LEARN_A);
		gd_real sd_a = learn_line_sd(&o->zero_ay, LEARN_A);
		gd_real sd_g = learn_line_sd(&o->zero_ay, LEARN_B) * (s->ay_mps2 - o->tilt_mps2);

		u->r[OBS_MEAS_YAW_RATE * OBS_MEAS_N + OBS_MEAS_YAW_RATE] =
			t->r_sd[OBS_MEAS_YAW_RATE] * t->r_sd[OBS_MEAS_YAW_RATE] + sd_b * sd_b;
		u->r[OBS_MEAS_AY * OBS_MEAS_N + OBS_MEAS_AY] =
			t->r_sd[OBS_MEAS_AY] * t->r_sd[OBS_MEAS_AY] + sd_a * sd_a + sd_g * sd_g;
	}
	s->learning = t->learn && s->vx_mps > LEARN_MIN_VX_MPS && o->steady_s < STEADY_MIN_S &&
	              learn_line_sd(&o->zero_yaw, LEARN_A) <= STIFF_YAW_ZERO_KNOWN_RPS &&
	              learn_line_sd(&o->zero_steer, LEARN_A) <= STIFF_STEER_ZERO_KNOWN_RAD &&
	              tyres_linear(o, s->mu_low);
	if (!mask)
		return;
	hold = (1u << OBS_ST_MU) |
	       (s->learning ? 0u : (1u << OBS_ST_C_FRONT) | (1u << OBS_ST_C_REAR));
	rows = (s->have_vx ? 1 : 0) + (s->have_yaw ? 1 : 0) + (s->have_ay ? 1 : 0);
	u->hold_mask = hold;
	u->nis_gate = o->mu_gate[rows];
	rc = ukf_update(u, z, mask, NULL, &ui);
	s->ukf_events |= u->events;
	if (rc == -EAGAIN) {
		/* an outlier: the fast states take it, mu and the stiffness not */
		s->gated = 1;
		o->n.mu_gated++;
		s->status |= OBS_STATUS_MU_GATED;
		u->hold_mask = hold | (1u << OBS_ST_MU) | (1u << OBS_ST_C_FRONT) |
		               (1u << OBS_ST_C_REAR) |
		               (nx > OBS_ST_AY_GAIN ? 1u << OBS_ST_AY_GAIN : 0u);
		u->nis_gate = GD_R(0.0);
		rc = ukf_update(u, z, mask, NULL, &ui);
		s->ukf_events |= u->events;
	}
	u->hold_mask = 0;
	u->nis_gate = GD_R(0.0);
	if (rc != 0) {
		o->n.update_failures++;
		return;
	}
	s->status |= OBS_STATUS_UPDATED;
	ret->nis = ui.nis;
	ret->nis_dof = ui.nz_used;
	if (s->learning && !s->gated) {
		s->status |= OBS_STATUS_LEARNING;
		o->n.learn_steps++;
		o->c_evidence_s += s->dt_s;
	}
}

/* 7. mu's grid takes the tyres' evidence (docs/model.md, "Honest mu"): every
 * GRID_PERIOD_STEPS, unless an outlier came in since; never below the
 * friction in use; observable when its sd is small.  Returns the share of
 * mu's variance this step removed (0 when the grid did not take evidence). */
static gd_real grid_update(struct observer *o, struct obs_step *s)
{
	const gd_real floor = o->mu_used_mps2 / VEHICLE_G_MPS2 - o->tun.mu_used_margin;
	gd_real var_prior, var_post, info = GD_R(0.0);

	if (s->gated)
		o->grid_gated = 1;
	if ((s->status & OBS_STATUS_UPDATED) && o->grid_steps >= GRID_PERIOD_STEPS) {
		/* counted when the friction in use takes a share of the
		 * distribution away */
		if (floor > mugrid_quantile(&o->mu_grid, GD_R(0.02)))
			o->n.mu_raised++;
		var_prior = o->mu_grid.sd * o->mu_grid.sd;
		if (!o->grid_gated) {
			grid_evidence(o, o->grid_elapsed_s, floor);
		} else {
			gd_real bias[MUGRID_AXLES][MUGRID_BIASES];

			grid_bias_var(o, bias);
			(void)mugrid_posterior(&o->mu_grid, (const gd_real(*)[MUGRID_BIASES])bias, floor);
		}
		o->grid_elapsed_s = GD_R(0.0);
		o->grid_steps = 0;
		o->grid_gated = 0;
		var_post = o->mu_grid.sd * o->mu_grid.sd;
		if (var_prior > GD_R(0.0) && var_post < var_prior)
			info = GD_R(1.0) - var_post / var_prior;
	}
	o->ukf.x[OBS_ST_MU] = o->mu_grid.mean;
	if (o->mu_grid.sd <= o->tun.mu_obs_max_sd) {
		s->status |= OBS_STATUS_MU_OBSERVABLE;
		o->n.mu_observable_steps++;
	}
	return info;
}

int observer_step(struct observer *o, const struct observer_sample *in,
                  struct observer_output *ret)
{
	struct obs_step s;
	gd_real info;

	assert(o && in && ret);
	o->n.steps++;
	ret->nis = GD_R(0.0);
	ret->nis_dof = 0;
	ret->mu_info = GD_R(0.0);
	/* what the stages read before they set it (the rest each sets first) */
	s.ax_mps2 = s.ay_mps2 = s.yaw_rps = GD_R(0.0);
	s.wheel_mask = 0;
	s.gated = s.learning = 0;
	s.ukf_events = 0;
	s.status = 0;

	if (take_inputs(o, in, &s) < 0)
		return refuse_step(o, in, ret);
	model_inputs(o, in, &s);
	friction_in_use(o, &s);
	if (o->tun.learn)
		learn_zeros(o, in, s.have_yaw, s.have_ay, s.wheel_mask, s.vx_mps,
		            o->tun.lin_util_max * s.mu_low * VEHICLE_G_MPS2, s.dt_s);
	if (low_speed_hold(o, &s, ret))
		return 0;
	if (predict(o, &s, ret))
		return 0;
	update(o, &s, ret);
	info = grid_update(o, &s);
	recovery_status(o, &s);

	fill_output(o, s.status, ret);
	ret->mu_info = info;
	o->last = *ret;
	return 0;
}

void observer_learned_get(const struct observer *o, struct observer_learned *ret_l)
{
	const struct ukf *u = &o->ukf;
	const gd_real ratio = o->veh.steering_ratio;
	gd_real learn_s = o->c_evidence_s;

	assert(o && ret_l);
	memset(ret_l, 0, sizeof(*ret_l));
	ret_l->value[OBS_LEARN_C_FRONT] = u->x[OBS_ST_C_FRONT];
	ret_l->sd[OBS_LEARN_C_FRONT] = GD_SQRT(u->p[OBS_ST_C_FRONT * o->nx + OBS_ST_C_FRONT]);
	ret_l->evidence_s[OBS_LEARN_C_FRONT] = learn_s;
	ret_l->value[OBS_LEARN_C_REAR] = u->x[OBS_ST_C_REAR];
	ret_l->sd[OBS_LEARN_C_REAR] = GD_SQRT(u->p[OBS_ST_C_REAR * o->nx + OBS_ST_C_REAR]);
	ret_l->evidence_s[OBS_LEARN_C_REAR] = learn_s;
	ret_l->value[OBS_LEARN_YAW_ZERO] = o->zero_yaw.theta[LEARN_A];
	ret_l->sd[OBS_LEARN_YAW_ZERO] = learn_line_sd(&o->zero_yaw, LEARN_A);
	ret_l->value[OBS_LEARN_REAR_SPEED_SCALE] = o->zero_yaw.theta[LEARN_B];
	ret_l->sd[OBS_LEARN_REAR_SPEED_SCALE] = learn_line_sd(&o->zero_yaw, LEARN_B);
	ret_l->evidence_s[OBS_LEARN_YAW_ZERO] = o->zero_yaw.evidence_s;
	ret_l->evidence_s[OBS_LEARN_REAR_SPEED_SCALE] = o->zero_yaw.evidence_s;
	ret_l->value[OBS_LEARN_STEER_ZERO] = o->zero_steer.theta[LEARN_A];
	ret_l->sd[OBS_LEARN_STEER_ZERO] = learn_line_sd(&o->zero_steer, LEARN_A);
	ret_l->value[OBS_LEARN_UNDERSTEER] = o->zero_steer.theta[LEARN_B] / ratio;
	ret_l->sd[OBS_LEARN_UNDERSTEER] = learn_line_sd(&o->zero_steer, LEARN_B) / ratio;
	ret_l->evidence_s[OBS_LEARN_STEER_ZERO] = o->zero_steer.evidence_s;
	ret_l->evidence_s[OBS_LEARN_UNDERSTEER] = o->zero_steer.evidence_s;
	ret_l->value[OBS_LEARN_AY_ZERO] = o->zero_ay.theta[LEARN_A];
	ret_l->sd[OBS_LEARN_AY_ZERO] = learn_line_sd(&o->zero_ay, LEARN_A);
	ret_l->value[OBS_LEARN_AY_GAIN] = o->zero_ay.theta[LEARN_B];
	ret_l->sd[OBS_LEARN_AY_GAIN] = learn_line_sd(&o->zero_ay, LEARN_B);
	ret_l->evidence_s[OBS_LEARN_AY_ZERO] = o->zero_ay.evidence_s;
	ret_l->evidence_s[OBS_LEARN_AY_GAIN] = o->zero_ay.evidence_s;
}

int observer_learned_set(struct observer *o, const struct observer_learned *l)
{
	struct ukf *u = &o->ukf;
	const gd_real ratio = o->veh.steering_ratio;
	struct learn_line yaw = o->zero_yaw, st = o->zero_steer, ay = o->zero_ay;
	const int nx = o->nx;
	int i, k;

	assert(o && l);
	for (k = 0; k < OBS_LEARN_N; k++)
		if (!isfinite(l->value[k]) || !isfinite(l->sd[k]) || !(l->sd[k] > GD_R(0.0)) ||
		    !isfinite(l->evidence_s[k]) || l->evidence_s[k] < GD_R(0.0))
			return -ERANGE;
	for (k = OBS_LEARN_C_FRONT; k <= OBS_LEARN_C_REAR; k++)
		if (l->value[k] < o->tun.c_scale_min || l->value[k] > o->tun.c_scale_max ||
		    l->sd[k] * l->sd[k] > o->c_var0 * GD_R(4.0))
			return -ERANGE;
	/* the lines check their own bounds; on copies, so that nothing changes
	 * unless everything fits */
	if (learn_line_set(&yaw, LEARN_A, l->value[OBS_LEARN_YAW_ZERO], l->sd[OBS_LEARN_YAW_ZERO]) < 0 ||
	    learn_line_set(&yaw, LEARN_B, l->value[OBS_LEARN_REAR_SPEED_SCALE],
	                   l->sd[OBS_LEARN_REAR_SPEED_SCALE]) < 0 ||
	    learn_line_set(&st, LEARN_A, l->value[OBS_LEARN_STEER_ZERO], l->sd[OBS_LEARN_STEER_ZERO]) < 0 ||
	    learn_line_set(&st, LEARN_B, l->value[OBS_LEARN_UNDERSTEER] * ratio,
	                   l->sd[OBS_LEARN_UNDERSTEER] * ratio) < 0 ||
	    learn_line_set(&ay, LEARN_A, l->value[OBS_LEARN_AY_ZERO], l->sd[OBS_LEARN_AY_ZERO]) < 0 ||
	    learn_line_set(&ay, LEARN_B, l->value[OBS_LEARN_AY_GAIN], l->sd[OBS_LEARN_AY_GAIN]) < 0)
		return -ERANGE;
	yaw.evidence_s = l->evidence_s[OBS_LEARN_YAW_ZERO];
	st.evidence_s = l->evidence_s[OBS_LEARN_STEER_ZERO];
	ay.evidence_s = l->evidence_s[OBS_LEARN_AY_ZERO];
	o->zero_yaw = yaw;
	o->zero_steer = st;
	o->zero_ay = ay;
	for (i = 0; i < nx; i++) {
		if (i == OBS_ST_C_FRONT || i == OBS_ST_C_REAR)
			continue;
		u->p[OBS_ST_C_FRONT * nx + i] = u->p[i * nx + OBS_ST_C_FRONT] = GD_R(0.0);
		u->p[OBS_ST_C_REAR * nx + i] = u->p[i * nx + OBS_ST_C_REAR] = GD_R(0.0);
	}
	u->p[OBS_ST_C_FRONT * nx + OBS_ST_C_REAR] = u->p[OBS_ST_C_REAR * nx + OBS_ST_C_FRONT] = GD_R(0.0);
	u->x[OBS_ST_C_FRONT] = l->value[OBS_LEARN_C_FRONT];
	u->x[OBS_ST_C_REAR] = l->value[OBS_LEARN_C_REAR];
	u->p[OBS_ST_C_FRONT * nx + OBS_ST_C_FRONT] = l->sd[OBS_LEARN_C_FRONT] * l->sd[OBS_LEARN_C_FRONT];
	u->p[OBS_ST_C_REAR * nx + OBS_ST_C_REAR] = l->sd[OBS_LEARN_C_REAR] * l->sd[OBS_LEARN_C_REAR];
	o->c_evidence_s = l->evidence_s[OBS_LEARN_C_FRONT];
	return 0;
}
