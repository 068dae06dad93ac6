/* Plausibility checks across the inputs and the estimate, each debounced in time (docs/daemon.md, "Plausibility"). */
#include "gripd/plaus.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define YAW_LP_TAU_S 0.5    /* the yaw rate's low pass: "what it was half a second ago" */
#define STEADY_SHARE 0.25   /* steady: the yaw rate within this share of its low pass */
/* the transient allowance v dbeta/dt is capped: gripsim's fastest lane change
 * (chicane80) needs up to about 2.5 m/s^2 of it, and a yaw rate that flips
 * its sign at once must not pass for a transient */
#define TRANSIENT_MAX_MPS2 3.0

/* steering against the yaw rate (docs/daemon.md): */
#define STEER_ZERO_MAX_RAD 0.087 /* a steering-wheel angle's zero as fitted: within 5 deg
                                    (toe alignment +-0.2 deg at the road wheel, 3 deg at the
                                    wheel, and the sensor's end-of-line calibration) */
#define STEER_ZERO_KNOWN_RAD 0.01 /* a learned zero with this sd or less is used as known */
#define STEER_NOISE_RAD 0.02     /* the steering angle's noise and resolution at the wheel */
#define YAW_ZERO_KNOWN_RPS 0.005 /* a learned yaw-rate zero with this sd or less is used as known */
#define YAW_NOISE_RPS 0.01       /* the yaw rate's noise after the check's debounce */
#define STEER_STEADY_RAD 0.1     /* steady: the steering within this (plus 10 %) of its low pass */
#define UNDERSTEER_KNOWN_SHARE 0.1 /* a learned understeer gradient with an sd below this
                                      share of the configured band narrows it */
#define JOINT_SHARE 0.5          /* the yaw rate against all three witnesses at once */
#define STEER_AY_MAX_MPS2 4.0    /* linear tyres: |ay| within 0.4 g */

/* the frozen-value check's witnesses: low-passed over this time, and how
 * far each must move while its input repeats one value (docs/daemon.md) */
#define WITNESS_TAU_S 0.2
static const double witness_move[PLAUS_FZ_N] = {
	[PLAUS_FZ_YAW] = 0.03,       /* rad/s: 170 steps of 0.01 deg/s */
	[PLAUS_FZ_AY] = 0.5,         /* m/s^2: 500 steps of 0.001 */
	[PLAUS_FZ_AX] = 0.5,         /* m/s^2 */
	[PLAUS_FZ_STEER] = 0.05,     /* rad at the wheel: 29 steps of 0.1 deg */
	[PLAUS_FZ_WHEEL_FL] = 1.0,   /* m/s: 120 steps of 0.03 km/h */
	[PLAUS_FZ_WHEEL_FR] = 1.0,
	[PLAUS_FZ_WHEEL_RL] = 1.0,
	[PLAUS_FZ_WHEEL_RR] = 1.0,
};

enum verdict { V_SKIP, V_PASS, V_FAIL };

static const char *const check_names[PLAUS_X_MAX] = {
	[PLAUS_YAW_WHEELS] = "yaw_wheels", [PLAUS_YAW_AY] = "yaw_ay", [PLAUS_WHEELS] = "wheels",
	[PLAUS_STEER_SIGN] = "steer_sign", [PLAUS_BOUNDS] = "bounds",
	[PLAUS_STEER_YAW] = "steer_yaw", [PLAUS_STUCK] = "stuck", [PLAUS_YAW_JOINT] = "yaw_joint",
};

void plaus_config_defaults(struct plaus_config *ret)
{
	memset(ret, 0, sizeof(*ret));
	ret->enabled = true;
	/* the slip-angle kinematics need a few m/s (notes/estimation.md), and a
	 * car reversing (the wheel speeds have no sign) rarely goes faster */
	ret->min_speed_mps = 5.0;
	/* 0.25 g: a tyre's longitudinal slip stays near 2 % (slip stiffness
	 * ~15 wheel loads per unit slip), so left and right differ far less
	 * than the tolerances below; harder braking or traction is skipped */
	ret->ax_max_mps2 = 2.5;
	/* ESP yaw-rate sensors' zero error over temperature is of 1-2 deg/s
	 * (the RAV4 reads -0.41 deg/s, gripsim's 0.25): 2 deg/s */
	ret->yaw_tol_rps = 0.035;
	/* rolling radii change with load transfer in a turn; the wheel-based yaw
	 * rate reads some per cent off in a hard corner */
	ret->yaw_rel_tol = 0.15;
	/* two rear tyres' rolling radii: wear and pressure, up to 1 % (3 mm of
	 * tread on a 310 mm radius); at 30 m/s over a 1.56 m track 0.19 rad/s */
	ret->radius_tol = 0.01;
	/* crossfall and superelevation up to 8 % (g 0.08) and the sensor zero */
	ret->ay_tol_mps2 = 0.8;
	/* the body's roll tilts the accelerometer by g phi (3-4 deg/g: 6-7 %)
	 * and braking slip lowers the wheel speed: 20 % */
	ret->ay_rel_tol = 0.2;
	/* tyre sizes within a few per cent (ETRTO tolerances, a worn against a
	 * new tyre), noise and resolution of a wheel-speed sensor */
	ret->wheel_tol_mps = 1.0;
	ret->wheel_rel_tol = 0.06;
	/* 10 deg at the wheel and 3 deg/s: well above a steering zero's and a
	 * yaw-rate zero's error */
	ret->steer_min_rad = 0.17;
	ret->yaw_min_rps = 0.05;
	/* beyond ~10-15 deg of sideslip a passenger car is spinning (ESP holds
	 * a few degrees); the observer's own bound is 0.5 rad */
	ret->beta_max_rad = 0.26;
	/* 300 km/h */
	ret->vg_max_mps = 83.3;
	/* a user's cornering stiffnesses, from a tyre's data sheet or a guess
	 * by class, are off by up to 15 % (docs/model.md) */
	ret->stiff_tol = 0.15;
	/* a rack's ratio varies by some per cent over its travel, compliance
	 * and roll steer move the road-wheel angle by a few per cent more */
	ret->steer_yaw_rel_tol = 0.1;
	/* a real sensor at speed never repeats its raw value for 1 s while what
	 * implies its movement moves by many of its steps */
	ret->stuck_us = 1000000;
	ret->trip_us = 300000;  /* longer than any transient of gripsim's manoeuvres (docs/daemon.md) */
	ret->clear_us = 1000000;
}

int plaus_config_validate(const struct plaus_config *c, struct diag *err)
{
	const struct {
		const char *key;
		double v, lo, hi;
	} f[] = {
		{ "MinSpeed", c->min_speed_mps, 0.1, 50.0 },
		{ "AccelMax", c->ax_max_mps2, 0.1, 40.0 },
		{ "YawRateTolerance", c->yaw_tol_rps, 0.0, 10.0 },
		{ "YawRateRelTolerance", c->yaw_rel_tol, 0.0, 10.0 },
		{ "WheelRadiusTolerance", c->radius_tol, 0.0, 1.0 },
		{ "AccelYTolerance", c->ay_tol_mps2, 0.0, 40.0 },
		{ "AccelYRelTolerance", c->ay_rel_tol, 0.0, 10.0 },
		{ "WheelSpeedTolerance", c->wheel_tol_mps, 0.0, 100.0 },
		{ "WheelSpeedRelTolerance", c->wheel_rel_tol, 0.0, 10.0 },
		{ "SteerSignMinAngle", c->steer_min_rad, 0.0, 20.0 },
		{ "SteerSignMinYawRate", c->yaw_min_rps, 0.0, 10.0 },
		{ "BetaMax", c->beta_max_rad, 0.001, 1.6 },
		{ "VgMax", c->vg_max_mps, 1.0, 200.0 },
		{ "StiffnessTolerance", c->stiff_tol, 0.0, 0.9 },
		{ "SteerYawRelTolerance", c->steer_yaw_rel_tol, 0.0, 10.0 },
	};
	size_t i;

	for (i = 0; i < sizeof(f) / sizeof(f[0]); i++)
		if (!(f[i].v >= f[i].lo && f[i].v <= f[i].hi)) {
			diag_set(err, NULL, 0, 0, -EINVAL, "bad value of %s", f[i].key);
			return -EINVAL;
		}
	if (c->trip_us < 0 || c->clear_us < 0 || c->stuck_us < 0) {
		diag_set(err, NULL, 0, 0, -EINVAL, "bad value of %s",
			 c->trip_us < 0 ? "TripTime" : c->clear_us < 0 ? "ClearTime" : "StuckTime");
		return -EINVAL;
	}
	return 0;
}

static bool positive(double x)
{
	return x > 0.0 && isfinite(x);
}

/* The understeer gradient of the linear single-track car, road-wheel rad
 * per m/s^2, with its axles' stiffnesses scaled by a and b. */
static double understeer(const struct plaus_vehicle *v, double a, double b)
{
	double l = v->l1_m + v->l2_m;

	return v->mass_kg / l * (v->l2_m / (2.0 * a * v->c_front_npr) - v->l1_m / (2.0 * b * v->c_rear_npr));
}

int plaus_init(struct plaus *p, const struct plaus_config *c, const struct plaus_vehicle *veh)
{
	int i;

	if (plaus_config_validate(c, NULL) < 0 || !positive(veh->track_m) || !positive(veh->l1_m) ||
	    !positive(veh->l2_m) || !positive(veh->mass_kg) || !positive(veh->steering_ratio) ||
	    !positive(veh->c_front_npr) || !positive(veh->c_rear_npr))
		return -EINVAL;
	memset(p, 0, sizeof(*p));
	p->cfg = *c;
	p->veh = *veh;
	/* the band over both axles' stiffness errors: least understeer with a
	 * stiff front and a soft rear, most with the opposite */
	p->k_nom = understeer(veh, 1.0, 1.0);
	p->k_lo = understeer(veh, 1.0 + c->stiff_tol, 1.0 - c->stiff_tol);
	p->k_hi = understeer(veh, 1.0 - c->stiff_tol, 1.0 + c->stiff_tol);
	for (i = 0; i < PLAUS_FZ_N; i++)
		p->fz[i].since_us = INT64_MIN;
	for (i = 0; i < PLAUS_X_MAX; i++) {
		p->st[i].fail_since_us = INT64_MIN;
		p->st[i].pass_since_us = INT64_MIN;
	}
	p->last_us = INT64_MIN;
	return 0;
}

static bool all_wheels(const struct plaus_input *in)
{
	return in->wheel_ok[0] && in->wheel_ok[1] && in->wheel_ok[2] && in->wheel_ok[3];
}

/* The median of the four wheel speeds: one wrong wheel does not move it far. */
static double wheel_median(const double w[4])
{
	double a[4];
	int i, j;

	memcpy(a, w, sizeof(a));
	for (i = 1; i < 4; i++)
		for (j = i; j > 0 && a[j - 1] > a[j]; j--) {
			double t = a[j];

			a[j] = a[j - 1];
			a[j - 1] = t;
		}
	return 0.5 * (a[1] + a[2]);
}

static double clampd(double x, double lim)
{
	return x > lim ? lim : x < -lim ? -lim : x;
}

/* The yaw rate the steering predicts in a steady turn of the linear
 * single-track car, r = v delta / (L + K v^2), over the band of the steering
 * zero's and the understeer gradient's honest errors, widened by the steering
 * ratio's share and the yaw rate's zero and noise; judged only cornering
 * steadily with linear tyres (docs/daemon.md). */
static enum verdict steer_yaw(const struct plaus *p, const struct plaus_input *in, double v, double *ret_z)
{
	const struct plaus_config *c = &p->cfg;
	const struct plaus_vehicle *veh = &p->veh;
	double l = veh->l1_m + veh->l2_m, r = in->yaw_rate_rps, sw = in->steer_wheel_rad;
	double zero = 0.0, zero_tol = STEER_ZERO_MAX_RAD, yzero = 0.0, ytol = c->yaw_tol_rps;
	double d[2], k[2] = { p->k_lo, p->k_hi }, lo = HUGE_VAL, hi = -HUGE_VAL;
	int i, j;

	/* linear tyres: below 0.4 g (a dry road's tyre is linear to about half
	 * its grip); the friction estimate is no gate, a wrong steering angle
	 * drags it down */
	if (!(fabs(in->ay_mps2) <= STEER_AY_MAX_MPS2) || fabs(r - p->yaw_lp_rps) > STEADY_SHARE * fabs(r) + YAW_NOISE_RPS ||
	    fabs(sw - p->steer_lp_rad) > STEER_STEADY_RAD + 0.1 * fabs(sw))
		return V_SKIP;
	/* near the critical speed of an oversteering band the relation has no bound */
	if (l + (k[0] < k[1] ? k[0] : k[1]) * v * v < 0.5 * l)
		return V_SKIP;
	if (in->steer_zero_sd_rad <= STEER_ZERO_KNOWN_RAD) {
		zero = clampd(in->steer_zero_rad, STEER_ZERO_MAX_RAD);
		zero_tol = 3.0 * in->steer_zero_sd_rad;
	}
	if (in->yaw_zero_sd_rps <= YAW_ZERO_KNOWN_RPS) {
		yzero = clampd(in->yaw_zero_rps, c->yaw_tol_rps);
		ytol = 3.0 * in->yaw_zero_sd_rps;
	}
	/* the learned understeer gradient narrows the band, never widens it:
	 * a wrong steering the learning absorbs stays within the configured car */
	if (isfinite(in->understeer) && in->understeer_sd >= 0.0 &&
	    in->understeer_sd <= UNDERSTEER_KNOWN_SHARE * (p->k_hi - p->k_lo)) {
		double a = in->understeer - 3.0 * in->understeer_sd, b = in->understeer + 3.0 * in->understeer_sd;

		if (a < k[1] && b > k[0]) {
			k[0] = a > k[0] ? a : k[0];
			k[1] = b < k[1] ? b : k[1];
		}
	}
	d[0] = (sw - zero - zero_tol - STEER_NOISE_RAD) / veh->steering_ratio;
	d[1] = (sw - zero + zero_tol + STEER_NOISE_RAD) / veh->steering_ratio;
	for (i = 0; i < 2; i++)
		for (j = 0; j < 2; j++) {
			double rp = v * d[i] / (l + k[j] * v * v);

			lo = rp < lo ? rp : lo;
			hi = rp > hi ? rp : hi;
		}
	lo -= c->steer_yaw_rel_tol * fabs(lo) + ytol + YAW_NOISE_RPS;
	hi += c->steer_yaw_rel_tol * fabs(hi) + ytol + YAW_NOISE_RPS;
	r -= yzero;
	*ret_z = (r - 0.5 * (lo + hi)) / (0.5 * (hi - lo));
	return r < lo || r > hi ? V_FAIL : V_PASS;
}

/* What one step says of each check. v: the median wheel speed. */
static void judge(const struct plaus *p, const struct plaus_input *in, double v,
		  enum verdict ret[PLAUS_X_MAX])
{
	const struct plaus_config *c = &p->cfg;
	bool wheels = all_wheels(in), moving = wheels && v >= c->min_speed_mps;
	bool no_slip = in->ax_ok && fabs(in->ax_mps2) <= c->ax_max_mps2;
	double r = in->yaw_rate_rps, e, tol, z[3] = { 0.0, 0.0, 0.0 };
	int w;

	for (w = 0; w < PLAUS_X_MAX; w++)
		ret[w] = V_SKIP;
	/* yaw rate against the rear wheels (pure rolling of the unsteered axle) */
	if (moving && no_slip && in->yaw_ok) {
		e = fabs(r - (in->wheel_mps[3] - in->wheel_mps[2]) / p->veh.track_m);
		tol = c->yaw_tol_rps + c->yaw_rel_tol * fabs(r) + c->radius_tol * v / p->veh.track_m;
		ret[PLAUS_YAW_WHEELS] = e > tol ? V_FAIL : V_PASS;
		z[0] = (r - (in->wheel_mps[3] - in->wheel_mps[2]) / p->veh.track_m) / tol;
	}
	/* ay = v (r + dbeta/dt); the transient term is allowed for by how far the
	 * yaw rate moved within the low pass's time */
	if (moving && in->yaw_ok && in->ay_ok) {
		e = fabs(in->ay_mps2 - v * r);
		tol = v * fabs(r - p->yaw_lp_rps);
		tol = c->ay_tol_mps2 + c->ay_rel_tol * fabs(v * r) +
		      (tol < TRANSIENT_MAX_MPS2 ? tol : TRANSIENT_MAX_MPS2);
		ret[PLAUS_YAW_AY] = e > tol ? V_FAIL : V_PASS;
		z[1] = (v * r - in->ay_mps2) / tol;
	}
	/* each wheel against the median, allowing half the track's yaw spread */
	if (moving && no_slip && in->yaw_ok) {
		double med = wheel_median(in->wheel_mps);

		tol = c->wheel_tol_mps + c->wheel_rel_tol * med + 0.5 * p->veh.track_m * fabs(r);
		ret[PLAUS_WHEELS] = V_PASS;
		for (w = 0; w < 4; w++)
			if (fabs(in->wheel_mps[w] - med) > tol)
				ret[PLAUS_WHEELS] = V_FAIL;
	}
	/* steady cornering: the wheel turned into the corner the car yaws into */
	if (moving && in->yaw_ok && in->steer_ok && fabs(r) >= c->yaw_min_rps &&
	    fabs(in->steer_wheel_rad) >= c->steer_min_rad &&
	    fabs(r - p->yaw_lp_rps) <= STEADY_SHARE * fabs(r))
		ret[PLAUS_STEER_SIGN] = (in->steer_wheel_rad > 0.0) != (r > 0.0) ? V_FAIL : V_PASS;
	if (moving && no_slip && in->yaw_ok && in->steer_ok && in->ay_ok && in->est_ok)
		ret[PLAUS_STEER_YAW] = steer_yaw(p, in, v, &z[2]);
	/* the yaw rate against its three witnesses at once: each one's errors
	 * (the rear radii, the road's bank and the body's roll, the steering's
	 * zero and the stiffnesses) have their own causes, so all three beyond
	 * JOINT_SHARE of their tolerance on the same side is the yaw rate's */
	if (ret[PLAUS_YAW_WHEELS] != V_SKIP && ret[PLAUS_YAW_AY] != V_SKIP && ret[PLAUS_STEER_YAW] != V_SKIP) {
		double lo = fmin(z[0], fmin(z[1], z[2])), hi = fmax(z[0], fmax(z[1], z[2]));

		ret[PLAUS_YAW_JOINT] = lo > JOINT_SHARE || hi < -JOINT_SHARE ? V_FAIL : V_PASS;
	}
	/* the estimate's bounds; Vg within the wheel speeds while they roll */
	if (in->est_ok) {
		bool bad = !(fabs(in->beta_rad) <= c->beta_max_rad) ||
			   !(in->vg_mps >= 0.0 && in->vg_mps <= c->vg_max_mps);

		if (!bad && moving && no_slip) {
			double lo = in->wheel_mps[0], hi = in->wheel_mps[0];

			for (w = 1; w < 4; w++) {
				lo = in->wheel_mps[w] < lo ? in->wheel_mps[w] : lo;
				hi = in->wheel_mps[w] > hi ? in->wheel_mps[w] : hi;
			}
			bad = in->vg_mps < lo * (1.0 - c->wheel_rel_tol) - c->wheel_tol_mps ||
			      in->vg_mps > hi * (1.0 + c->wheel_rel_tol) + c->wheel_tol_mps;
		}
		ret[PLAUS_BOUNDS] = bad ? V_FAIL : V_PASS;
	}
}

/* Debounce: trip after failing trip_us without a break (bounds at once),
 * clear after passing clear_us without a break. A skipped step breaks
 * both runs: what was not looked at proves nothing. */
static void debounce(struct plaus *p, int i, enum verdict v, int64_t t_us)
{
	struct plaus_state *s = &p->st[i];
	int64_t trip = i == PLAUS_BOUNDS ? 0 : p->cfg.trip_us;

	if (v == V_FAIL) {
		p->n.failed_steps[i]++;
		s->pass_since_us = INT64_MIN;
		if (s->fail_since_us == INT64_MIN)
			s->fail_since_us = t_us;
		if (!s->tripped && t_us - s->fail_since_us >= trip) {
			s->tripped = true;
			p->n.trips[i]++;
		}
	} else if (v == V_PASS) {
		s->fail_since_us = INT64_MIN;
		if (s->pass_since_us == INT64_MIN)
			s->pass_since_us = t_us;
		if (s->tripped && t_us - s->pass_since_us >= p->cfg.clear_us)
			s->tripped = false;
	} else {
		s->fail_since_us = INT64_MIN;
		s->pass_since_us = INT64_MIN;
	}
	if (s->tripped)
		p->n.tripped_steps[i]++;
}

/* The frozen-value check: each input against its witness, low-passed
 * (WITNESS_TAU_S). An input that has repeated one value (bit-identical:
 * the same raw value decodes to the same number) for StuckTime= while its
 * witness moved by witness_move[] fails; only at speed. */
static enum verdict frozen(struct plaus *p, const struct plaus_input *in, double v, bool moving,
			   double dt_s, int64_t t_us)
{
	const struct plaus_vehicle *veh = &p->veh;
	double x[PLAUS_FZ_N], w[PLAUS_FZ_N], a = dt_s / WITNESS_TAU_S, v_lp;
	bool ok[PLAUS_FZ_N], any = false, fail = false;
	int i, k;

	a = a < 1.0 ? a : 1.0;
	v_lp = p->w_have ? p->v_lp_mps + a * (v - p->v_lp_mps) : v;
	x[PLAUS_FZ_YAW] = in->yaw_rate_rps;
	ok[PLAUS_FZ_YAW] = in->yaw_ok;
	w[PLAUS_FZ_YAW] = (in->wheel_mps[3] - in->wheel_mps[2]) / veh->track_m;
	x[PLAUS_FZ_AY] = in->ay_mps2;
	ok[PLAUS_FZ_AY] = in->ay_ok && in->yaw_ok;
	w[PLAUS_FZ_AY] = v * in->yaw_rate_rps;
	x[PLAUS_FZ_AX] = in->ax_mps2;
	ok[PLAUS_FZ_AX] = in->ax_ok;
	w[PLAUS_FZ_AX] = p->w_have && dt_s > 0.0 ? (v_lp - p->v_lp_mps) / dt_s : 0.0;
	x[PLAUS_FZ_STEER] = in->steer_wheel_rad;
	ok[PLAUS_FZ_STEER] = in->steer_ok && in->yaw_ok && in->ay_ok;
	w[PLAUS_FZ_STEER] = v > 0.0 ? veh->steering_ratio * ((veh->l1_m + veh->l2_m) * in->yaw_rate_rps / v +
							    p->k_nom * in->ay_mps2)
				    : 0.0;
	for (i = 0; i < 4; i++) {
		double sum = 0.0;

		for (k = 0; k < 4; k++)
			sum += k == i ? 0.0 : in->wheel_mps[k];
		x[PLAUS_FZ_WHEEL_FL + i] = in->wheel_mps[i];
		ok[PLAUS_FZ_WHEEL_FL + i] = true;
		w[PLAUS_FZ_WHEEL_FL + i] = sum / 3.0;
	}
	for (i = 0; i < PLAUS_FZ_N; i++) {
		struct plaus_frozen_state *f = &p->fz[i];

		ok[i] = ok[i] && moving && isfinite(x[i]) && isfinite(w[i]);
		if (!ok[i] || !p->w_have) {
			p->w_lp[i] = isfinite(w[i]) ? w[i] : 0.0;
			f->since_us = INT64_MIN;
			continue;
		}
		p->w_lp[i] += a * (w[i] - p->w_lp[i]);
		any = true;
		if (f->since_us == INT64_MIN || memcmp(&x[i], &f->value, sizeof(x[i])) != 0) {
			f->value = x[i];
			f->since_us = t_us;
			f->w_lo = f->w_hi = p->w_lp[i];
			continue;
		}
		f->w_lo = p->w_lp[i] < f->w_lo ? p->w_lp[i] : f->w_lo;
		f->w_hi = p->w_lp[i] > f->w_hi ? p->w_lp[i] : f->w_hi;
		if (t_us - f->since_us >= p->cfg.stuck_us && f->w_hi - f->w_lo > witness_move[i])
			fail = true;
	}
	p->v_lp_mps = v_lp;
	p->w_have = true;
	return fail ? V_FAIL : any ? V_PASS : V_SKIP;
}

uint32_t plaus_step(struct plaus *p, const struct plaus_input *in, int64_t t_us)
{
	enum verdict v[PLAUS_X_MAX];
	uint32_t bits = 0;
	double med = all_wheels(in) ? wheel_median(in->wheel_mps) : 0.0, dt_s, a;
	int i;

	if (!p->cfg.enabled)
		return 0;
	if (p->last_us != INT64_MIN && t_us <= p->last_us) {
		/* time not advancing: nothing judged, nothing changed */
		for (i = 0; i < PLAUS_X_MAX; i++)
			if (p->st[i].tripped)
				bits |= 1u << i;
		return bits;
	}
	dt_s = p->last_us == INT64_MIN ? 0.0 : (double)(t_us - p->last_us) * 1e-6;
	a = dt_s / YAW_LP_TAU_S;
	a = p->last_us == INT64_MIN || a > 1.0 ? 1.0 : a;
	if (in->yaw_ok && isfinite(in->yaw_rate_rps))
		p->yaw_lp_rps += a * (in->yaw_rate_rps - p->yaw_lp_rps);
	if (in->steer_ok && isfinite(in->steer_wheel_rad))
		p->steer_lp_rad += a * (in->steer_wheel_rad - p->steer_lp_rad);
	judge(p, in, med, v);
	v[PLAUS_STUCK] = frozen(p, in, med, all_wheels(in) && med >= p->cfg.min_speed_mps, dt_s, t_us);
	for (i = 0; i < PLAUS_X_MAX; i++) {
		debounce(p, i, v[i], t_us);
		if (p->st[i].tripped)
			bits |= 1u << i;
	}
	p->last_us = t_us;
	return bits;
}

int plaus_counters_format(const struct plaus_counters *n, char *buf, size_t size)
{
	size_t pos = 0;
	int i, k;

	k = snprintf(buf, size, "plausibility (trips/failed steps/tripped steps):");
	for (i = 0; i < PLAUS_X_MAX && k >= 0; i++) {
		pos += (size_t)k;
		if (pos >= size)
			return (int)pos;
		k = snprintf(buf + pos, size - pos, " %s=%u/%u/%u", check_names[i], n->trips[i],
			     n->failed_steps[i], n->tripped_steps[i]);
	}
	return k < 0 ? k : (int)(pos + (size_t)k);
}
