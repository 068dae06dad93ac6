/* Fuzz target: the observer on any inputs (NaN, Inf, denormals, huge values; dt of 0, negative or
 * huge), in the core's scalar type (built in double and in float). Oracles: every step fills
 * finite outputs with every standard deviation >= 0, returns 0 or -EINVAL, keeps an accepted
 * step's mu within [mu_min, mu_max], and what was learned stays finite. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "gripd/observer.h"
#include "gripd/real.h"
#include "gripd/vehicle.h"
#include "fuzz.h"

#define MAX_STEPS 4096 /* bounds one input's time */

/* The values a filter should meet only from a broken sensor or bus. */
static gd_real special(unsigned k)
{
	static const double table[] = {
		(double)NAN, (double)INFINITY, -(double)INFINITY, 0.0, -0.0, DBL_MIN / 4.0 /* denormal */,
		-DBL_MIN / 4.0, (double)FLT_MIN / 4.0, DBL_MAX, -DBL_MAX, (double)FLT_MAX, -(double)FLT_MAX, 1e300, -1e300, 1e30, -1e30,
		1e9, -1e9, 1e-9, -1e-9, 1e-30, 1e-300, 3.0e38, 1.0, -1.0, 100.0, -100.0, 1e6, -1e6,
	};

	return (gd_real)table[k % (sizeof(table) / sizeof(table[0]))];
}

/* One value: its raw bits, a special value, or a plausible one (nominal plus
 * a 16-bit offset in steps of step), chosen by the first byte. */
static gd_real take_value(struct fuzz_reader *r, double nominal, double step)
{
	unsigned mode = fuzz_take(r);

	if (mode < 16) {
		uint8_t bytes[sizeof(gd_real)];
		gd_real v;

		for (size_t i = 0; i < sizeof(bytes); i++)
			bytes[i] = (uint8_t)fuzz_take(r);
		memcpy(&v, bytes, sizeof(v));
		return v;
	}
	if (mode < 48)
		return special(fuzz_take(r));
	{
		int16_t off = (int16_t)(uint16_t)(fuzz_take(r) | fuzz_take(r) << 8);

		return (gd_real)(nominal + step * (double)off);
	}
}

static void check_finite(gd_real v, const char *what, uint32_t step)
{
	FUZZ_CHECK(isfinite(v), "step %u: %s is %g", step, what, (double)v);
}

static void check_sd(gd_real v, const char *what, uint32_t step)
{
	FUZZ_CHECK(isfinite(v) && v >= GD_R(0.0), "step %u: %s is %g", step, what, (double)v);
}

static void check_output(const struct observer *o, const struct observer_output *y, int r, uint32_t step)
{
	FUZZ_CHECK(r == 0 || r == -EINVAL, "step %u: observer_step returned %d", step, r);
	check_finite(y->vg_mps, "vg", step);
	check_sd(y->vg_sd_mps, "vg_sd", step);
	check_finite(y->yaw_rate_rps, "yaw_rate", step);
	check_sd(y->yaw_rate_sd_rps, "yaw_rate_sd", step);
	check_finite(y->beta_rad, "beta", step);
	check_sd(y->beta_sd_rad, "beta_sd", step);
	for (int w = 0; w < VEHICLE_WHEEL_N; w++) {
		check_finite(y->fy_n[w], "fy", step);
		check_sd(y->fy_sd_n[w], "fy_sd", step);
	}
	check_finite(y->mu, "mu", step);
	check_sd(y->mu_sd, "mu_sd", step);
	check_finite(y->ay_gain, "ay_gain", step);
	check_sd(y->ay_gain_sd, "ay_gain_sd", step);
	check_finite(y->mu_used, "mu_used", step);
	check_finite(y->c_front, "c_front", step);
	check_sd(y->c_front_sd, "c_front_sd", step);
	check_finite(y->c_rear, "c_rear", step);
	check_sd(y->c_rear_sd, "c_rear_sd", step);
	check_finite(y->mu_info, "mu_info", step);
	check_sd(y->nis, "nis", step);
	FUZZ_CHECK(y->nis_dof >= 0, "step %u: nis_dof %d", step, y->nis_dof);
	if (r == 0)
		FUZZ_CHECK(y->mu >= o->tun.mu_min && y->mu <= o->tun.mu_max, "step %u: mu %g outside [%g, %g]", step,
			   (double)y->mu, (double)o->tun.mu_min, (double)o->tun.mu_max);
}

static struct observer obs;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct fuzz_reader rd = { data, data + size };
	struct vehicle_params veh;
	struct observer_tuning tun;
	struct observer_learned learned;
	unsigned flags = fuzz_take(&rd);
	uint32_t step;
	int r;

	vehicle_params_defaults(&veh);
	observer_tuning_defaults(&tun);
	/* the variants the configuration can choose: ay gain estimated, learning on */
	tun.estimate_ay_gain = (int)(flags & 1u);
	tun.learn = (int)((flags >> 1) & 1u);
	r = observer_init(&obs, &veh, &tun, NULL);
	FUZZ_CHECK(r == 0, "observer_init refused the defaults: %d", r);

	for (step = 0; step < MAX_STEPS && rd.p < rd.end; step++) {
		struct observer_sample in;
		struct observer_output out;
		unsigned valid;

		memset(&out, 0xFF, sizeof(out)); /* NaN everywhere: every field must be filled */
		in.dt_s = take_value(&rd, 0.01, 0.0005);
		in.steer_wheel_rad = take_value(&rd, 0.0, 0.001);
		for (int w = 0; w < VEHICLE_WHEEL_N; w++)
			in.wheel_mps[w] = take_value(&rd, 20.0, 0.01);
		in.yaw_rate_rps = take_value(&rd, 0.0, 0.0005);
		in.ax_mps2 = take_value(&rd, 0.0, 0.005);
		in.ay_mps2 = take_value(&rd, 0.0, 0.005);
		valid = ~fuzz_take(&rd); /* all valid unless the input says otherwise */
		in.steer_valid = (uint8_t)(valid & 1u);
		for (int w = 0; w < VEHICLE_WHEEL_N; w++)
			in.wheel_valid[w] = (uint8_t)((valid >> (1 + w)) & 1u);
		in.yaw_rate_valid = (uint8_t)((valid >> 5) & 1u);
		in.ax_valid = (uint8_t)((valid >> 6) & 1u);
		in.ay_valid = (uint8_t)((valid >> 7) & 1u);
		r = observer_step(&obs, &in, &out);
#ifdef GRIPD_FUZZ_TWIN
		out.beta_sd_rad = -out.beta_sd_rad - GD_R(1e-9); /* the twin: a negative sd must be caught */
#endif
		check_output(&obs, &out, r, step);
		/* now and then a reset, as the service does after a gap */
		if ((flags & 0x80u) && step % 512 == 511)
			observer_reset(&obs);
	}
	observer_learned_get(&obs, &learned);
	for (int k = 0; k < OBS_LEARN_N; k++) {
		FUZZ_CHECK(isfinite(learned.value[k]), "learned value %d is %g", k, (double)learned.value[k]);
		check_sd(learned.sd[k], "learned sd", step);
		check_sd(learned.evidence_s[k], "learned evidence", step);
	}
	return 0;
}
