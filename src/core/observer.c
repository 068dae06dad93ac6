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
	ret_t->x0_mu = GD_R(0.8);
	ret_t->p0_sd[OBS_ST_VG] = GD_R(0.5);
	ret_t->p0_sd[OBS_ST_YAW_RATE] = GD_R(0.05);
	ret_t->p0_sd[OBS_ST_BETA] = GD_R(0.03);
	ret_t->p0_sd[OBS_ST_FY11] = GD_R(500.0);
	ret_t->p0_sd[OBS_ST_FY12] = GD_R(500.0);
	ret_t->p0_sd[OBS_ST_FY21] = GD_R(500.0);
	ret_t->p0_sd[OBS_ST_FY22] = GD_R(500.0);
	ret_t->p0_sd[OBS_ST_MU] = GD_R(0.3);
	ret_t->p0_sd[OBS_ST_AY_GAIN] = GD_R(0.05);
	ret_t->q_sd_per_sqrt_s[OBS_ST_VG] = GD_R(0.02);
	ret_t->q_sd_per_sqrt_s[OBS_ST_YAW_RATE] = GD_R(0.02);
	ret_t->q_sd_per_sqrt_s[OBS_ST_BETA] = GD_R(0.003);
	ret_t->q_sd_per_sqrt_s[OBS_ST_FY11] = GD_R(800.0);
	ret_t->q_sd_per_sqrt_s[OBS_ST_FY12] = GD_R(800.0);
	ret_t->q_sd_per_sqrt_s[OBS_ST_FY21] = GD_R(800.0);
	ret_t->q_sd_per_sqrt_s[OBS_ST_FY22] = GD_R(800.0);
	ret_t->q_sd_per_sqrt_s[OBS_ST_MU] = GD_R(0.1);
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
	ret_t->mu_obs_min_info = GD_R(0.002);
	ret_t->estimate_ay_gain = 0;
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
	else if (!isfinite(t->mu_obs_min_info) || t->mu_obs_min_info < GD_R(0.0) ||
	         t->mu_obs_min_info >= GD_R(1.0))
		bad = "mu_obs_min_info";
	else if (t->estimate_ay_gain != 0 && t->estimate_ay_gain != 1)
		bad = "estimate_ay_gain";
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
	s->fy_n[VEHICLE_WHEEL_11] = x[OBS_ST_FY11] * o->scale[OBS_ST_FY11];
	s->fy_n[VEHICLE_WHEEL_12] = x[OBS_ST_FY12] * o->scale[OBS_ST_FY12];
	s->fy_n[VEHICLE_WHEEL_21] = x[OBS_ST_FY21] * o->scale[OBS_ST_FY21];
	s->fy_n[VEHICLE_WHEEL_22] = x[OBS_ST_FY22] * o->scale[OBS_ST_FY22];
}

static gd_real model_mu(const struct observer *o, const gd_real *x)
{
	/* sigma points may leave the physical range; the model does not */
	gd_real mu = x[OBS_ST_MU];

	return mu < o->tun.mu_min ? o->tun.mu_min : mu > o->tun.mu_max ? o->tun.mu_max : mu;
}

static void obs_process(gd_real *ret_x, const gd_real *x, const gd_real *u, gd_real dt, void *ctx)
{
	const struct observer *o = ctx;
	struct vehicle_state s;

	(void)u;
	(void)dt; /* o->in holds the same dt */
	unscale(o, x, &s);
	vehicle_model_step(&o->veh, &o->in, model_mu(o, x), &s);
	ret_x[OBS_ST_VG] = s.vg_mps * o->inv_scale[OBS_ST_VG];
	ret_x[OBS_ST_YAW_RATE] = s.yaw_rate_rps;
	ret_x[OBS_ST_BETA] = s.beta_rad;
	ret_x[OBS_ST_FY11] = s.fy_n[VEHICLE_WHEEL_11] * o->inv_scale[OBS_ST_FY11];
	ret_x[OBS_ST_FY12] = s.fy_n[VEHICLE_WHEEL_12] * o->inv_scale[OBS_ST_FY12];
	ret_x[OBS_ST_FY21] = s.fy_n[VEHICLE_WHEEL_21] * o->inv_scale[OBS_ST_FY21];
	ret_x[OBS_ST_FY22] = s.fy_n[VEHICLE_WHEEL_22] * o->inv_scale[OBS_ST_FY22];
	ret_x[OBS_ST_MU] = x[OBS_ST_MU];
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

/* ---- set-up ---------------------------------------------------------------- */

int observer_init(struct observer *o, const struct vehicle_params *veh,
                  const struct observer_tuning *tun, const char **ret_field)
{
	struct ukf_config cfg;
	gd_real x0[UKF_NX_MAX], p0[UKF_NX_MAX * UKF_NX_MAX], q[UKF_NX_MAX * UKF_NX_MAX];
	gd_real r[UKF_NZ_MAX * UKF_NZ_MAX], lo[UKF_NX_MAX], hi[UKF_NX_MAX];
	gd_real fz0f, fz0r;
	int i, nx, rc;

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
	nx = tun->estimate_ay_gain ? OBS_ST_N : OBS_ST_AY_GAIN;
	o->nx = nx;
	fz0f = vehicle_static_wheel_load_n(veh, 0);
	fz0r = vehicle_static_wheel_load_n(veh, 1);
	for (i = 0; i < OBS_ST_N; i++)
		o->scale[i] = GD_R(1.0);
	o->scale[OBS_ST_VG] = OBSERVER_VG_UNIT_MPS;
	o->scale[OBS_ST_FY11] = o->scale[OBS_ST_FY12] = fz0f;
	o->scale[OBS_ST_FY21] = o->scale[OBS_ST_FY22] = fz0r;
	for (i = 0; i < OBS_ST_N; i++) {
		gd_real qs = tun->q_sd_per_sqrt_s[i] / o->scale[i];

		o->inv_scale[i] = GD_R(1.0) / o->scale[i];
		o->q_rate[i] = qs * qs;
	}
	o->mu_var_cap = (tun->mu_max - tun->mu_min) * (tun->mu_max - tun->mu_min) / GD_R(12.0);
	o->ay_gain_nominal = GD_R(1.0) + veh->roll_gradient_rad_per_g;

	memset(x0, 0, sizeof(x0));
	memset(p0, 0, sizeof(p0));
	memset(q, 0, sizeof(q));
	memset(r, 0, sizeof(r));
	x0[OBS_ST_VG] = tun->v_resume_mps * o->inv_scale[OBS_ST_VG];
	x0[OBS_ST_MU] = tun->x0_mu;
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
	for (i = OBS_ST_FY11; i <= OBS_ST_FY22; i++) {
		lo[i] = -FY_MAX_UNITS;
		hi[i] = FY_MAX_UNITS;
	}
	lo[OBS_ST_MU] = tun->mu_min;
	hi[OBS_ST_MU] = tun->mu_max;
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
	rc = ukf_init(&o->ukf, &cfg);
	if (rc < 0) {
		if (ret_field)
			*ret_field = "alpha"; /* the only UKF refusal valid tuning allows */
		return rc;
	}
	o->low_speed = 1; /* held until the first step at speed */
	roll_filter_reset(&o->roll);
	vehicle_inputs_compute(&o->veh, GD_R(0.0), GD_R(0.0), GD_R(0.0), GD_R(0.0), GD_R(0.01), &o->in);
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

/* Kinematic state for speed v: what the filter holds at low speed and starts
 * from when it resumes.  Sideslip of a car rolling without tyre slip, yaw rate
 * measured, forces of a steady turn at the measured ay; the covariance back
 * to P0 except mu's (and the ay gain's) variance, which carry over. */
static void set_kinematic(struct observer *o, gd_real v, gd_real yaw_rate, gd_real ay)
{
	struct ukf *u = &o->ukf;
	int nx = o->nx, i;
	gd_real l = o->veh.l1_m + o->veh.l2_m;
	gd_real var_mu = u->p[OBS_ST_MU * nx + OBS_ST_MU];
	gd_real var_g = nx > OBS_ST_AY_GAIN ? u->p[OBS_ST_AY_GAIN * nx + OBS_ST_AY_GAIN] : GD_R(0.0);
	gd_real gain = nx > OBS_ST_AY_GAIN ? u->x[OBS_ST_AY_GAIN] : o->ay_gain_nominal;
	gd_real may = o->veh.mass_kg * ay / gain;
	gd_real ff = GD_R(0.5) * may * o->veh.l2_m / l / o->in.cos_delta;
	gd_real fr = GD_R(0.5) * may * o->veh.l1_m / l;

	u->x[OBS_ST_VG] = v * o->inv_scale[OBS_ST_VG];
	u->x[OBS_ST_YAW_RATE] = yaw_rate;
	u->x[OBS_ST_BETA] = GD_ATAN(o->veh.l2_m * o->in.tan_delta / l);
	u->x[OBS_ST_FY11] = ff * o->inv_scale[OBS_ST_FY11];
	u->x[OBS_ST_FY12] = ff * o->inv_scale[OBS_ST_FY12];
	u->x[OBS_ST_FY21] = fr * o->inv_scale[OBS_ST_FY21];
	u->x[OBS_ST_FY22] = fr * o->inv_scale[OBS_ST_FY22];
	for (i = 0; i < nx; i++) {
		if (u->x[i] < u->x_min[i])
			u->x[i] = u->x_min[i];
		if (u->x[i] > u->x_max[i])
			u->x[i] = u->x_max[i];
	}
	memcpy(u->p, u->p0, sizeof(gd_real) * (size_t)(nx * nx));
	for (i = 0; i < nx; i++) {
		u->p[OBS_ST_MU * nx + i] = u->p[i * nx + OBS_ST_MU] = GD_R(0.0);
		if (nx > OBS_ST_AY_GAIN)
			u->p[OBS_ST_AY_GAIN * nx + i] = u->p[i * nx + OBS_ST_AY_GAIN] = GD_R(0.0);
	}
	u->p[OBS_ST_MU * nx + OBS_ST_MU] = var_mu;
	if (nx > OBS_ST_AY_GAIN)
		u->p[OBS_ST_AY_GAIN * nx + OBS_ST_AY_GAIN] = var_g;
}

void observer_reset(struct observer *o)
{
	ukf_reset(&o->ukf);
	roll_filter_reset(&o->roll);
	o->tilt_mps2 = GD_R(0.0);
	o->low_speed = 1;
	o->pending_dt_s = GD_R(0.0);
	o->n.resets++;
}

/* mu's variance grows while nothing informs it, up to that of a uniform mu
 * over its range (a documented clamp, counted). */
static void mu_variance_cap(struct observer *o)
{
	struct ukf *u = &o->ukf;
	int nx = o->nx, i;
	gd_real v = u->p[OBS_ST_MU * nx + OBS_ST_MU];
	gd_real k;

	if (v <= o->mu_var_cap)
		return;
	k = GD_SQRT(o->mu_var_cap / v);
	for (i = 0; i < nx; i++) {
		u->p[OBS_ST_MU * nx + i] *= k;
		if (i != OBS_ST_MU)
			u->p[i * nx + OBS_ST_MU] *= k;
	}
	u->p[OBS_ST_MU * nx + OBS_ST_MU] *= k;
	o->n.mu_sd_capped++;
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
		ret->fy_n[w] = u->x[OBS_ST_FY11 + w] * o->scale[OBS_ST_FY11 + w];
		ret->fy_sd_n[w] = sd[OBS_ST_FY11 + w];
	}
	ret->mu = u->x[OBS_ST_MU];
	ret->mu_sd = sd[OBS_ST_MU];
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

int observer_step(struct observer *o, const struct observer_input *in,
                  struct observer_output *ret)
{
	struct ukf *u = &o->ukf;
	const struct observer_tuning *t = &o->tun;
	uint32_t status = 0, rejected = 0;
	gd_real ax = GD_R(0.0), ay = GD_R(0.0), yaw = GD_R(0.0), vx = GD_R(0.0), v_ref, dt;
	gd_real z[OBS_MEAS_N], mu_prior, gain_prior, var_prior, var_post, info = GD_R(0.0);
	unsigned wheel_mask = 0, mask = 0;
	int have_vx, have_yaw, have_ay, w, rc;
	struct ukf_update_info ui;
	uint32_t rec;

	assert(o && in && ret);
	o->n.steps++;
	ret->nis = GD_R(0.0);
	ret->nis_dof = 0;
	ret->mu_info = GD_R(0.0);

	/* 1. which inputs are usable */
	dt = in->dt_s;
	if (!isfinite(dt) || dt <= GD_R(0.0) || dt > t->dt_max_s ||
	    !usable(in->steer_valid, in->steer_wheel_rad, -STEER_MAX_RAD, STEER_MAX_RAD)) {
		o->n.refused_steps++;
		o->n.rejected_fields++;
		if (isfinite(dt) && dt > GD_R(0.0) && dt <= t->dt_max_s)
			o->pending_dt_s += dt;
		*ret = o->last;
		ret->status = (o->last.status & (OBS_STATUS_LOW_SPEED | OBS_STATUS_MU_AT_BOUND)) |
		              OBS_STATUS_STEP_REFUSED | OBS_STATUS_INPUT_REJECTED;
		ret->nis = GD_R(0.0);
		ret->nis_dof = 0;
		ret->mu_info = GD_R(0.0);
		return -EINVAL;
	}
	if (usable(in->ax_valid, in->ax_mps2, -ACCEL_MAX_MPS2, ACCEL_MAX_MPS2))
		ax = in->ax_mps2;
	else
		rejected++;
	have_ay = usable(in->ay_valid, in->ay_mps2, -ACCEL_MAX_MPS2, ACCEL_MAX_MPS2);
	if (have_ay)
		ay = in->ay_mps2;
	else
		rejected++;
	have_yaw = usable(in->yaw_rate_valid, in->yaw_rate_rps, -YAW_RATE_MAX_RPS, YAW_RATE_MAX_RPS);
	if (have_yaw)
		yaw = in->yaw_rate_rps;
	else
		rejected++;
	for (w = 0; w < VEHICLE_WHEEL_N; w++) {
		if (usable(in->wheel_valid[w], in->wheel_mps[w], WHEEL_MIN_MPS, WHEEL_MAX_MPS))
			wheel_mask |= 1u << w;
		else
			rejected++;
	}
	if (rejected) {
		status |= OBS_STATUS_INPUT_REJECTED;
		o->n.rejected_fields += rejected;
	}

	/* a gap longer than dt_max (refused steps in a row): start afresh */
	dt += o->pending_dt_s;
	o->pending_dt_s = GD_R(0.0);
	if (dt > t->dt_max_s) {
		/* too long to predict across: restart from the kinematic state and
		 * predict this step's own dt only */
		dt = in->dt_s;
		if (!o->low_speed) {
			o->low_speed = 1;
			status |= OBS_STATUS_FILTER_RESET;
			o->n.resets++;
		}
	}

	/* 2. the step's model inputs, computed once for every sigma point; the
	 * relaxation runs on the current speed estimate */
	if (have_ay)
		o->tilt_mps2 = roll_filter_step(&o->roll, &o->veh, ay, dt);
	vehicle_inputs_compute_tilt(&o->veh, in->steer_wheel_rad, ax, ay,
	                            have_ay ? o->tilt_mps2 : GD_R(0.0),
	                            u->x[OBS_ST_VG] * o->scale[OBS_ST_VG], dt, &o->in);
	have_vx = vehicle_vx_from_wheels(&o->veh, &o->in, in->wheel_mps, wheel_mask, yaw,
	                                 u->x[OBS_ST_BETA], ax, &vx) > 0;

	/* 3. low-speed hold, with hysteresis */
	v_ref = have_vx ? vx : u->x[OBS_ST_VG] * o->scale[OBS_ST_VG];
	if (!o->low_speed && v_ref < t->v_min_mps)
		o->low_speed = 1;
	if (o->low_speed) {
		if (!have_vx || v_ref <= t->v_resume_mps) {
			gd_real *pmu = &u->p[OBS_ST_MU * o->nx + OBS_ST_MU];

			*pmu += o->q_rate[OBS_ST_MU] * dt;
			set_kinematic(o, have_vx ? (v_ref > GD_R(0.0) ? v_ref : GD_R(0.0)) : GD_R(0.0),
			              yaw, ay);
			mu_variance_cap(o);
			o->n.low_speed_steps++;
			fill_output(o, status | OBS_STATUS_LOW_SPEED, ret);
			o->last = *ret;
			return 0;
		}
		set_kinematic(o, v_ref, yaw, ay);
		o->low_speed = 0;
		o->n.resets++;
		status |= OBS_STATUS_FILTER_RESET;
	}

	/* 4. predict; the model is the identity on mu (and the ay gain), so
	 * their means are put back exactly, not as the weighted sum's rounding */
	set_q(o, dt);
	mu_prior = u->x[OBS_ST_MU];
	gain_prior = o->nx > OBS_ST_AY_GAIN ? u->x[OBS_ST_AY_GAIN] : GD_R(0.0);
	rc = ukf_predict(u, NULL, dt);
	if (rc == 0) {
		u->x[OBS_ST_MU] = mu_prior;
		if (o->nx > OBS_ST_AY_GAIN)
			u->x[OBS_ST_AY_GAIN] = gain_prior;
	}
	if (rc < 0) {
		/* cannot happen with finite inputs; should it, start afresh */
		set_kinematic(o, v_ref, yaw, ay);
		o->n.resets++;
		fill_output(o, status | OBS_STATUS_FILTER_RESET, ret);
		o->last = *ret;
		return 0;
	}
	status |= OBS_STATUS_RUNNING;

	/* 5. update with what was measured */
	z[OBS_MEAS_VX] = vx;
	z[OBS_MEAS_YAW_RATE] = yaw;
	z[OBS_MEAS_AY] = ay;
	if (have_vx)
		mask |= 1u << OBS_MEAS_VX;
	if (have_yaw)
		mask |= 1u << OBS_MEAS_YAW_RATE;
	if (have_ay)
		mask |= 1u << OBS_MEAS_AY;
	var_prior = u->p[OBS_ST_MU * o->nx + OBS_ST_MU];
	if (mask) {
		rc = ukf_update(u, z, mask, NULL, &ui);
		if (rc == 0) {
			status |= OBS_STATUS_UPDATED;
			ret->nis = ui.nis;
			ret->nis_dof = ui.nz_used;
		} else {
			o->n.update_failures++;
		}
	}

	/* 6. mu: observable when this update removed a share of its variance;
	 * otherwise its mean is held (docs/model.md, "Observability of mu") */
	var_post = u->p[OBS_ST_MU * o->nx + OBS_ST_MU];
	if (var_prior > GD_R(0.0) && var_post < var_prior)
		info = GD_R(1.0) - var_post / var_prior;
	if (info >= t->mu_obs_min_info && info > GD_R(0.0)) {
		status |= OBS_STATUS_MU_OBSERVABLE;
		o->n.mu_observable_steps++;
	} else {
		u->x[OBS_ST_MU] = mu_prior;
	}
	mu_variance_cap(o);

	/* 7. what the UKF's recovery ladder did */
	rec = u->n.chol_jitter + u->n.chol_reset + u->n.innov_fail;
	if (rec != o->ukf_recoveries_seen) {
		status |= OBS_STATUS_RECOVERED;
		o->ukf_recoveries_seen = rec;
	}
	if (u->n.chol_reset != o->ukf_resets_seen) {
		status |= OBS_STATUS_FILTER_RESET;
		o->n.resets += u->n.chol_reset - o->ukf_resets_seen;
		o->ukf_resets_seen = u->n.chol_reset;
	}

	fill_output(o, status, ret);
	ret->mu_info = info;
	o->last = *ret;
	return 0;
}
