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

enum verdict { V_SKIP, V_PASS, V_FAIL };

static const char *const check_names[PLAUS_X_MAX] = {
	[PLAUS_YAW_WHEELS] = "yaw_wheels", [PLAUS_YAW_AY] = "yaw_ay", [PLAUS_WHEELS] = "wheels",
	[PLAUS_STEER_SIGN] = "steer_sign", [PLAUS_BOUNDS] = "bounds",
};

const char *plaus_check_name(enum plaus_check c)
{
	return c >= 0 && c < PLAUS_X_MAX ? check_names[c] : "(invalid)";
}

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
	ret->trip_us = 300000;  /* longer than any transient of gripsim's manoeuvres (docs/daemon.md) */
	ret->clear_us = 1000000;
}

int plaus_config_validate(const struct plaus_config *c, const char **ret_field)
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
	};
	size_t i;

	for (i = 0; i < sizeof(f) / sizeof(f[0]); i++)
		if (!(f[i].v >= f[i].lo && f[i].v <= f[i].hi)) {
			if (ret_field)
				*ret_field = f[i].key;
			return -EINVAL;
		}
	if (c->trip_us < 0 || c->clear_us < 0) {
		if (ret_field)
			*ret_field = c->trip_us < 0 ? "TripTime" : "ClearTime";
		return -EINVAL;
	}
	return 0;
}

int plaus_init(struct plaus *p, const struct plaus_config *c, double track_m)
{
	int i;

	if (plaus_config_validate(c, NULL) < 0 || !(track_m > 0.0 && isfinite(track_m)))
		return -EINVAL;
	memset(p, 0, sizeof(*p));
	p->cfg = *c;
	p->track_m = track_m;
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

/* What one step says of each check. v: the median wheel speed. */
static void judge(const struct plaus *p, const struct plaus_input *in, double v,
		  enum verdict ret[PLAUS_X_MAX])
{
	const struct plaus_config *c = &p->cfg;
	bool wheels = all_wheels(in), moving = wheels && v >= c->min_speed_mps;
	bool no_slip = in->ax_ok && fabs(in->ax_mps2) <= c->ax_max_mps2;
	double r = in->yaw_rate_rps, e, tol;
	int w;

	for (w = 0; w < PLAUS_X_MAX; w++)
		ret[w] = V_SKIP;
	/* yaw rate against the rear wheels (pure rolling of the unsteered axle) */
	if (moving && no_slip && in->yaw_ok) {
		e = fabs(r - (in->wheel_mps[3] - in->wheel_mps[2]) / p->track_m);
		tol = c->yaw_tol_rps + c->yaw_rel_tol * fabs(r) + c->radius_tol * v / p->track_m;
		ret[PLAUS_YAW_WHEELS] = e > tol ? V_FAIL : V_PASS;
	}
	/* ay = v (r + dbeta/dt); the transient term is allowed for by how far the
	 * yaw rate moved within the low pass's time */
	if (moving && in->yaw_ok && in->ay_ok) {
		e = fabs(in->ay_mps2 - v * r);
		tol = v * fabs(r - p->yaw_lp_rps);
		tol = c->ay_tol_mps2 + c->ay_rel_tol * fabs(v * r) +
		      (tol < TRANSIENT_MAX_MPS2 ? tol : TRANSIENT_MAX_MPS2);
		ret[PLAUS_YAW_AY] = e > tol ? V_FAIL : V_PASS;
	}
	/* each wheel against the median, allowing half the track's yaw spread */
	if (moving && no_slip && in->yaw_ok) {
		double med = wheel_median(in->wheel_mps);

		tol = c->wheel_tol_mps + c->wheel_rel_tol * med + 0.5 * p->track_m * fabs(r);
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

uint32_t plaus_step(struct plaus *p, const struct plaus_input *in, int64_t t_us)
{
	enum verdict v[PLAUS_X_MAX];
	uint32_t bits = 0;
	double med = all_wheels(in) ? wheel_median(in->wheel_mps) : 0.0;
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
	if (in->yaw_ok && isfinite(in->yaw_rate_rps)) {
		if (p->last_us == INT64_MIN) {
			p->yaw_lp_rps = in->yaw_rate_rps;
		} else {
			double a = (double)(t_us - p->last_us) * 1e-6 / YAW_LP_TAU_S;

			p->yaw_lp_rps += (a < 1.0 ? a : 1.0) * (in->yaw_rate_rps - p->yaw_lp_rps);
		}
	}
	judge(p, in, med, v);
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
