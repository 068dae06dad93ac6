/* gripd's configuration: [Vehicle], [Tuning], [Plausibility], [Consistency], [State]; fingerprint. */
#include "gripd/config.h"

#include "config_private.h"

#include <errno.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

/* [Vehicle] and [Tuning]: one key per field, value in the field's unit. */
enum field_kind { F_REAL, F_BOOL_INT, F_DRIVE, F_TYRE };

struct field {
	const char *key;
	size_t offset;
	enum field_kind kind;
	double min, max;
};

#define VF(k, f, lo, hi) { k, offsetof(struct vehicle_params, f), F_REAL, lo, hi }
static const struct field vehicle_fields[] = {
	VF("Mass", mass_kg, 100.0, 1e5),
	VF("YawInertia", yaw_inertia_kgm2, 10.0, 1e6),
	VF("L1", l1_m, 0.05, 20.0),
	VF("L2", l2_m, 0.05, 20.0),
	VF("Track", track_m, 0.3, 5.0),
	VF("CGHeight", cg_height_m, 0.05, 5.0),
	VF("SteeringRatio", steering_ratio, 1.0, 100.0),
	VF("CorneringStiffnessFront", c_front_npr, 100.0, 1e7),
	VF("CorneringStiffnessRear", c_rear_npr, 100.0, 1e7),
	VF("CorneringStiffnessLoadSensitivity", c_load_sens, 0.0, 1.0),
	VF("RelaxationLength", relax_len_m, 0.0, 10.0),
	VF("TyreShape", tyre_shape, 1.0, 10.0),
	{ "TyreModel", offsetof(struct vehicle_params, tyre), F_TYRE, 0, 0 },
	{ "Drive", offsetof(struct vehicle_params, drive), F_DRIVE, 0, 0 },
	VF("AWDFrontShare", awd_front_share, 0.0, 1.0),
	VF("BrakeFrontShare", brake_front_share, 0.0, 1.0),
	VF("RollFrontShare", roll_front_share, 0.0, 1.0),
	VF("RollGradient", roll_gradient_rad_per_g, 0.0, 1.0),
	VF("RollFrequency", roll_freq_hz, 0.0, 10.0),
	VF("RollDamping", roll_damping, 0.05, 3.0),
};

static const char *const state_key[OBS_ST_N] = {
	[OBS_ST_VG] = "Vg", [OBS_ST_YAW_RATE] = "YawRate", [OBS_ST_BETA] = "Beta",
	[OBS_ST_FY_FL] = "Fy11", [OBS_ST_FY_FR] = "Fy12", [OBS_ST_FY_RL] = "Fy21",
	[OBS_ST_FY_RR] = "Fy22", [OBS_ST_MU] = "Mu", [OBS_ST_C_FRONT] = "StiffnessFront",
	[OBS_ST_C_REAR] = "StiffnessRear", [OBS_ST_AY_GAIN] = "AyGain",
};
static const char *const zero_key[OBS_ZERO_N] = {
	[OBS_ZERO_YAW_RATE] = "YawRate", [OBS_ZERO_STEER] = "Steer", [OBS_ZERO_AY] = "Ay",
	[OBS_ZERO_AY_GAIN] = "AyGain",
};
static const char *const meas_key[OBS_MEAS_N] = {
	[OBS_MEAS_VX] = "Vx", [OBS_MEAS_YAW_RATE] = "YawRate", [OBS_MEAS_AY] = "Ay",
};

#define TF(k, f, lo, hi) { k, offsetof(struct observer_tuning, f), F_REAL, lo, hi }
static const struct field tuning_fields[] = {
	TF("InitialMu", x0_mu, 0.0, 2.0),
	TF("SigmaAlpha", alpha, 1e-4, 1.0),
	TF("SigmaBeta", beta, 0.0, 10.0),
	TF("SigmaKappa", kappa, -10.0, 10.0),
	TF("MuMin", mu_min, 0.0, 2.0),
	TF("MuMax", mu_max, 0.0, 2.0),
	TF("MinSpeed", v_min_mps, 0.0, 50.0),
	TF("ResumeSpeed", v_resume_mps, 0.0, 50.0),
	TF("MaxStep", dt_max_s, 1e-4, 10.0),
	{ "EstimateAyGain", offsetof(struct observer_tuning, estimate_ay_gain), F_BOOL_INT, 0, 0 },
	{ "Learn", offsetof(struct observer_tuning, learn), F_BOOL_INT, 0, 0 },
	TF("LinearUtilisationMax", lin_util_max, 0.05, 1.0),
	TF("StiffnessScaleMin", c_scale_min, 0.2, 1.0),
	TF("StiffnessScaleMax", c_scale_max, 1.0, 5.0),
	TF("MuObservableMaxSD", mu_obs_max_sd, 0.0, 2.0),
	TF("MuGateNIS", mu_gate_nis, 0.0, 1e6),
	TF("MuUsedMargin", mu_used_margin, 0.0, 1.0),
};

/* Every field of the core's structs has its key: a field added there
 * without a key here fails the build instead of being silently unset. */
#define ROUND_UP(n, a) (((n) + (a) - 1u) / (a) * (a))
_Static_assert(sizeof(struct vehicle_params) ==
		       ROUND_UP((ARRAY_SIZE(vehicle_fields) - 2u) * sizeof(gd_real) +
					sizeof(enum vehicle_drive) + sizeof(enum vehicle_tyre),
				_Alignof(struct vehicle_params)),
	       "struct vehicle_params has a field without a [Vehicle] key");
_Static_assert(sizeof(struct observer_tuning) ==
		       ROUND_UP((ARRAY_SIZE(tuning_fields) - 2u + 2u * OBS_ST_N + OBS_MEAS_N +
				 2u * OBS_ZERO_N) *
					sizeof(gd_real) +
					2u * sizeof(int),
				_Alignof(struct observer_tuning)),
	       "struct observer_tuning has a field without a [Tuning] key");

static int read_field(struct reader *r, const char *sec, const struct field *f, void *base)
{
	char *p = (char *)base + f->offset;
	double d;
	bool b;
	int k;

	switch (f->kind) {
	case F_REAL:
		k = ini_get_double(r->ini, sec, f->key, f->min, f->max, &d, r->err);
		if (k == 0)
			*(gd_real *)(void *)p = (gd_real)d;
		break;
	case F_BOOL_INT:
		k = ini_get_bool(r->ini, sec, f->key, &b, r->err);
		if (k == 0)
			*(int *)(void *)p = b ? 1 : 0;
		break;
	case F_DRIVE: {
		const struct ini_entry *e = ini_get(r->ini, sec, f->key);

		if (!e)
			return 0;
		if (strcasecmp(e->value, "fwd") == 0 || strcasecmp(e->value, "front") == 0)
			*(enum vehicle_drive *)(void *)p = VEHICLE_DRIVE_FWD;
		else if (strcasecmp(e->value, "rwd") == 0 || strcasecmp(e->value, "rear") == 0)
			*(enum vehicle_drive *)(void *)p = VEHICLE_DRIVE_RWD;
		else if (strcasecmp(e->value, "awd") == 0 || strcasecmp(e->value, "all") == 0)
			*(enum vehicle_drive *)(void *)p = VEHICLE_DRIVE_AWD;
		else
			return ini_entry_error(r->ini, e, r->err, "expected fwd, rwd or awd, got '%s'",
					       e->value);
		return 0;
	}
	case F_TYRE: {
		const struct ini_entry *e = ini_get(r->ini, sec, f->key);

		if (!e)
			return 0;
		if (strcasecmp(e->value, "algebraic") == 0)
			*(enum vehicle_tyre *)(void *)p = VEHICLE_TYRE_ALGEBRAIC;
		else if (strcasecmp(e->value, "dugoff") == 0)
			*(enum vehicle_tyre *)(void *)p = VEHICLE_TYRE_DUGOFF;
		else
			return ini_entry_error(r->ini, e, r->err, "expected algebraic or dugoff, got '%s'",
					       e->value);
		return 0;
	}
	default:
		return -EINVAL;
	}
	return k == -ENOENT ? 0 : k;
}

int config_read_vehicle(struct reader *r)
{
	const char *field = NULL;
	size_t i;
	int k;

	for (i = 0; i < ARRAY_SIZE(vehicle_fields); i++) {
		k = read_field(r, "Vehicle", &vehicle_fields[i], &r->c->vehicle);
		if (k < 0)
			return k;
	}
	if (vehicle_params_validate(&r->c->vehicle, &field) < 0) {
		struct config_where w = { 0 };
		const struct ini_section *s;

		snprintf(w.section, sizeof(w.section), "Vehicle");
		for (s = ini_section_next(r->ini, NULL); s; s = ini_section_next(r->ini, s))
			if (strcmp(s->name, "Vehicle") == 0)
				w.line = s->line;
		return config_error_at(r->c, &w, r->err,
				       "the vehicle parameters are inconsistent (field %s)",
				       field ? field : "?");
	}
	return 0;
}

/* Where a [Tuning] key is: its line, or line 0 (the default) when the file has none. */
static void tuning_where(struct reader *r, const char *key, struct config_where *w)
{
	const struct ini_entry *e = ini_get(r->ini, "Tuning", key);

	if (e) {
		config_where_set(w, e);
		return;
	}
	memset(w, 0, sizeof(*w));
	snprintf(w->key, sizeof(w->key), "%s", key);
	snprintf(w->section, sizeof(w->section), "Tuning");
}

int config_read_tuning(struct reader *r)
{
	const char *sec = "Tuning";
	const char *field = NULL;
	char key[INI_NAME_MAX];
	size_t i;
	int k;

	for (i = 0; i < ARRAY_SIZE(tuning_fields); i++) {
		k = read_field(r, sec, &tuning_fields[i], &r->c->tuning);
		if (k < 0)
			return k;
	}
	for (i = 0; i < OBS_ST_N; i++) {
		struct field f = { key, 0, F_REAL, 0.0, 1e6 };

		snprintf(key, sizeof(key), "InitialSD.%s", state_key[i]);
		f.offset = offsetof(struct observer_tuning, p0_sd) + i * sizeof(gd_real);
		k = read_field(r, sec, &f, &r->c->tuning);
		if (k < 0)
			return k;
		snprintf(key, sizeof(key), "ProcessSD.%s", state_key[i]);
		f.offset = offsetof(struct observer_tuning, q_sd_per_sqrt_s) + i * sizeof(gd_real);
		k = read_field(r, sec, &f, &r->c->tuning);
		if (k < 0)
			return k;
	}
	for (i = 0; i < OBS_ZERO_N; i++) {
		struct field f = { key, 0, F_REAL, 0.0, 1e6 };

		snprintf(key, sizeof(key), "ZeroSD.%s", zero_key[i]);
		f.offset = offsetof(struct observer_tuning, zero_sd) + i * sizeof(gd_real);
		k = read_field(r, sec, &f, &r->c->tuning);
		if (k < 0)
			return k;
		snprintf(key, sizeof(key), "ZeroProcessSD.%s", zero_key[i]);
		f.offset = offsetof(struct observer_tuning, zero_q_sd_per_sqrt_s) + i * sizeof(gd_real);
		k = read_field(r, sec, &f, &r->c->tuning);
		if (k < 0)
			return k;
	}
	for (i = 0; i < OBS_MEAS_N; i++) {
		struct field f = { key, 0, F_REAL, 0.0, 1e6 };

		snprintf(key, sizeof(key), "MeasurementSD.%s", meas_key[i]);
		f.offset = offsetof(struct observer_tuning, r_sd) + i * sizeof(gd_real);
		k = read_field(r, sec, &f, &r->c->tuning);
		if (k < 0)
			return k;
	}
	/* Where the bounds the estimate signals must cover were set, for
	 * service_init's check of the output DBC's fields. */
	tuning_where(r, "MuMin", &r->c->mu_where[0]);
	tuning_where(r, "MuMax", &r->c->mu_where[1]);
	tuning_where(r, "StiffnessScaleMin", &r->c->c_scale_where[0]);
	tuning_where(r, "StiffnessScaleMax", &r->c->c_scale_where[1]);
	if (observer_tuning_validate(&r->c->tuning, &field) < 0) {
		struct config_where w = { 0 };
		const struct ini_section *s;

		snprintf(w.section, sizeof(w.section), "Tuning");
		for (s = ini_section_next(r->ini, NULL); s; s = ini_section_next(r->ini, s))
			if (strcmp(s->name, sec) == 0)
				w.line = s->line;
		return config_error_at(r->c, &w, r->err, "the tuning is inconsistent (field %s)",
				       field ? field : "?");
	}
	return 0;
}

/* --- [Plausibility] and [Consistency] ---------------------------------------------- */

static const struct field plaus_fields[] = {
	{ "MinSpeed", offsetof(struct plaus_config, min_speed_mps), F_REAL, 0.1, 50.0 },
	{ "AccelMax", offsetof(struct plaus_config, ax_max_mps2), F_REAL, 0.1, 40.0 },
	{ "YawRateTolerance", offsetof(struct plaus_config, yaw_tol_rps), F_REAL, 0.0, 10.0 },
	{ "YawRateRelTolerance", offsetof(struct plaus_config, yaw_rel_tol), F_REAL, 0.0, 10.0 },
	{ "WheelRadiusTolerance", offsetof(struct plaus_config, radius_tol), F_REAL, 0.0, 1.0 },
	{ "AccelYTolerance", offsetof(struct plaus_config, ay_tol_mps2), F_REAL, 0.0, 40.0 },
	{ "AccelYRelTolerance", offsetof(struct plaus_config, ay_rel_tol), F_REAL, 0.0, 10.0 },
	{ "WheelSpeedTolerance", offsetof(struct plaus_config, wheel_tol_mps), F_REAL, 0.0, 100.0 },
	{ "WheelSpeedRelTolerance", offsetof(struct plaus_config, wheel_rel_tol), F_REAL, 0.0, 10.0 },
	{ "SteerSignMinAngle", offsetof(struct plaus_config, steer_min_rad), F_REAL, 0.0, 20.0 },
	{ "SteerSignMinYawRate", offsetof(struct plaus_config, yaw_min_rps), F_REAL, 0.0, 10.0 },
	{ "BetaMax", offsetof(struct plaus_config, beta_max_rad), F_REAL, 0.001, 1.6 },
	{ "VgMax", offsetof(struct plaus_config, vg_max_mps), F_REAL, 1.0, 200.0 },
	{ "StiffnessTolerance", offsetof(struct plaus_config, stiff_tol), F_REAL, 0.0, 0.9 },
	{ "SteerYawRelTolerance", offsetof(struct plaus_config, steer_yaw_rel_tol), F_REAL, 0.0, 10.0 },
};

/* A double key into a struct of doubles (read_field writes gd_real). */
static int read_double_field(struct reader *r, const char *sec, const struct field *f, void *base)
{
	double d;
	int k = ini_get_double(r->ini, sec, f->key, f->min, f->max, &d, r->err);

	if (k == 0)
		*(double *)(void *)((char *)base + f->offset) = d;
	return k == -ENOENT ? 0 : k;
}

int config_read_plausibility(struct reader *r)
{
	const char *sec = "Plausibility";
	struct plaus_config *p = &r->c->plaus;
	size_t i;
	int k;

	k = config_opt_bool(r, sec, "Enable", &p->enabled);
	for (i = 0; k == 0 && i < ARRAY_SIZE(plaus_fields); i++)
		k = read_double_field(r, sec, &plaus_fields[i], p);
	if (k == 0)
		k = config_get_timespan(r, sec, "TripTime", 0, &p->trip_us);
	if (k == 0 || k == -ENOENT)
		k = config_get_timespan(r, sec, "ClearTime", 0, &p->clear_us);
	if (k == 0 || k == -ENOENT)
		k = config_get_timespan(r, sec, "StuckTime", 0, &p->stuck_us);
	return k == -ENOENT ? 0 : k;
}

int config_read_consistency(struct reader *r)
{
	const char *sec = "Consistency";
	struct consist_config *m = &r->c->consist;
	unsigned long v;
	bool set;
	int k;

	k = config_opt_bool(r, sec, "Enable", &m->enabled);
	if (k == 0)
		k = config_opt_uint(r, sec, "Window", 1, CONSIST_WINDOW_MAX, &v, &set);
	if (k == 0 && set)
		m->window = (int)v;
	if (k == 0)
		k = config_opt_double(r, sec, "Probability", 0.5, 0.999999, &m->probability);
	if (k == 0)
		k = config_opt_double(r, sec, "Allowance", 1.0, 1e6, &m->allowance);
	if (k == 0)
		k = config_get_timespan(r, sec, "TripTime", 0, &m->trip_us);
	if (k == 0 || k == -ENOENT)
		k = config_get_timespan(r, sec, "ClearTime", 0, &m->clear_us);
	return k == -ENOENT ? 0 : k;
}

/* --- [State] and the car's fingerprint ------------------------------------------- */

/* [State] File= and SaveInterval=. An empty File= means no state file, not
 * even the daemon's default in $STATE_DIRECTORY. */
int config_read_state(struct reader *r)
{
	struct gripd_config *c = r->c;
	const struct ini_entry *e = ini_get(r->ini, "State", "File");
	int k;

	if (e) {
		config_where_set(&c->state_file_where, e);
		c->state_file_set = true;
		c->state_file[0] = '\0';
		if (e->value[0] != '\0') {
			if (e->value[0] != '/')
				return ini_entry_error(r->ini, e, r->err,
						       "'%s' is not an absolute path (an empty File= "
						       "means no state file)", e->value);
			k = config_copy_str(r, e, c->state_file, sizeof(c->state_file));
			if (k < 0)
				return k;
		}
	}
	k = config_get_timespan(r, "State", "SaveInterval", 0, &c->state_save_interval_us);
	return k == -ENOENT ? 0 : k;
}

/* FNV-1a, 64 bit. */
static uint64_t fnv1a(uint64_t h, const char *s)
{
	for (; *s != '\0'; s++) {
		h ^= (unsigned char)*s;
		h *= 0x100000001b3ull;
	}
	return h;
}

void config_fingerprint(const struct gripd_config *c, char ret[CONFIG_FINGERPRINT_MAX])
{
	/* The inputs whose zero, scale or sign the observer learns. */
	static const enum config_sensor learned_inputs[] = {
		CONFIG_SENSOR_STEERING_WHEEL_ANGLE, CONFIG_SENSOR_WHEEL_SPEED_FL, CONFIG_SENSOR_WHEEL_SPEED_FR,
		CONFIG_SENSOR_WHEEL_SPEED_RL, CONFIG_SENSOR_WHEEL_SPEED_RR, CONFIG_SENSOR_YAW_RATE, CONFIG_SENSOR_AY,
	};
	uint64_t h = 0xcbf29ce484222325ull;
	char item[4 * CONFIG_NAME_MAX + 128];
	size_t i;

	h = fnv1a(h, "gripd-fingerprint 1\n");
	/* Six significant digits: what a configuration says, the same whether
	 * the core reads it as double or as float. */
	for (i = 0; i < ARRAY_SIZE(vehicle_fields); i++) {
		const struct field *f = &vehicle_fields[i];
		const char *p = (const char *)&c->vehicle + f->offset;

		if (f->kind == F_REAL)
			snprintf(item, sizeof(item), "Vehicle.%s=%.6g\n", f->key,
				 (double)*(const gd_real *)(const void *)p);
		else if (f->kind == F_DRIVE)
			snprintf(item, sizeof(item), "Vehicle.%s=%d\n", f->key,
				 (int)*(const enum vehicle_drive *)(const void *)p);
		else if (f->kind == F_TYRE)
			snprintf(item, sizeof(item), "Vehicle.%s=%d\n", f->key,
				 (int)*(const enum vehicle_tyre *)(const void *)p);
		else
			snprintf(item, sizeof(item), "Vehicle.%s=%d\n", f->key,
				 *(const int *)(const void *)p);
		h = fnv1a(h, item);
	}
	for (i = 0; i < ARRAY_SIZE(learned_inputs); i++) {
		const struct config_channel *ch = &c->channels[learned_inputs[i]];

		snprintf(item, sizeof(item), "%s=%d %s %s %s %s %u %.9g %.9g %d\n",
			 config_sensor_name(learned_inputs[i]), ch->mapped ? 1 : 0, ch->message,
			 ch->signal, ch->add_signal, ch->sign_signal, (unsigned)ch->sign_negative,
			 ch->scale, ch->offset, ch->invert ? 1 : 0);
		h = fnv1a(h, item);
	}
	snprintf(item, sizeof(item), "Tuning.EstimateAyGain=%d\n", c->tuning.estimate_ay_gain);
	h = fnv1a(h, item);
	snprintf(ret, CONFIG_FINGERPRINT_MAX, "%016llx", (unsigned long long)h);
}
