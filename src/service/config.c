/* gripd's configuration file: INI sections into struct gripd_config, every error with file, line and key. */
#include "gripd/config.h"

#include "gripd/e2e.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define ARRAY_SIZE(a) (sizeof(a) / sizeof((a)[0]))

/* Sizes of the INI tables used while reading (start-up only, on the heap). */
#define CONFIG_INI_ENTRIES_MAX 512
#define CONFIG_INI_SECTIONS_MAX 64

#define MSG_PREFIX "Message "
#define OUT_PREFIX "Output "

#define DEG (3.14159265358979323846 / 180.0)

/* --- names ------------------------------------------------------------------ */

struct input_info {
	const char *name;
	enum config_quantity q;
	double min, max;       /* default plausible range, in the input's SI unit */
	bool required;
};

/* Default ranges: what a passenger car can physically produce, with margin:
 * steering wheel +-1000 deg (about 3 turns lock to lock is +-540), wheels
 * 0..100 m/s (360 km/h), yaw rate +-2.5 rad/s (143 deg/s), accelerations
 * +-20 m/s^2 (2 g), brake pressure -10..350 bar. */
static const struct input_info input_info[CONFIG_IN_X_MAX] = {
	[CONFIG_IN_STEERING_WHEEL_ANGLE] = { "SteeringWheelAngle", CONFIG_Q_ANGLE, -1000.0 * DEG, 1000.0 * DEG, true },
	[CONFIG_IN_WHEEL_SPEED_FL] = { "WheelSpeedFL", CONFIG_Q_SPEED, 0.0, 100.0, true },
	[CONFIG_IN_WHEEL_SPEED_FR] = { "WheelSpeedFR", CONFIG_Q_SPEED, 0.0, 100.0, true },
	[CONFIG_IN_WHEEL_SPEED_RL] = { "WheelSpeedRL", CONFIG_Q_SPEED, 0.0, 100.0, true },
	[CONFIG_IN_WHEEL_SPEED_RR] = { "WheelSpeedRR", CONFIG_Q_SPEED, 0.0, 100.0, true },
	[CONFIG_IN_YAW_RATE] = { "YawRate", CONFIG_Q_RATE, -2.5, 2.5, true },
	[CONFIG_IN_AX] = { "AccelX", CONFIG_Q_ACCEL, -20.0, 20.0, true },
	[CONFIG_IN_AY] = { "AccelY", CONFIG_Q_ACCEL, -20.0, 20.0, true },
	[CONFIG_IN_BRAKE_PRESSURE] = { "BrakePressure", CONFIG_Q_PRESSURE, -10.0e5, 350.0e5, false },
};

struct estimate_info {
	const char *key;
	enum config_quantity q;
};

static const struct estimate_info estimate_info[CONFIG_EST_X_MAX] = {
	[CONFIG_EST_BETA] = { "Beta", CONFIG_Q_ANGLE },
	[CONFIG_EST_BETA_SD] = { "BetaSD", CONFIG_Q_ANGLE },
	[CONFIG_EST_MU] = { "Mu", CONFIG_Q_NONE },
	[CONFIG_EST_MU_SD] = { "MuSD", CONFIG_Q_NONE },
	[CONFIG_EST_NIS] = { "NIS", CONFIG_Q_NONE },
	[CONFIG_EST_FY_11] = { "Fy11", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_12] = { "Fy12", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_21] = { "Fy21", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_22] = { "Fy22", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_SD_11] = { "FySD11", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_SD_12] = { "FySD12", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_SD_21] = { "FySD21", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_SD_22] = { "FySD22", CONFIG_Q_FORCE },
	[CONFIG_EST_VG] = { "Vg", CONFIG_Q_SPEED },
	[CONFIG_EST_YAW_RATE] = { "YawRate", CONFIG_Q_RATE },
	[CONFIG_EST_MU_USED] = { "MuUsed", CONFIG_Q_NONE },
	[CONFIG_EST_C_FRONT] = { "StiffnessFront", CONFIG_Q_NONE },
	[CONFIG_EST_C_FRONT_SD] = { "StiffnessFrontSD", CONFIG_Q_NONE },
	[CONFIG_EST_C_REAR] = { "StiffnessRear", CONFIG_Q_NONE },
	[CONFIG_EST_C_REAR_SD] = { "StiffnessRearSD", CONFIG_Q_NONE },
	[CONFIG_EST_YAW_RATE_ZERO] = { "YawRateZero", CONFIG_Q_RATE },
	[CONFIG_EST_STEER_ZERO] = { "SteerZero", CONFIG_Q_ANGLE },
	[CONFIG_EST_AY_ZERO] = { "AyZero", CONFIG_Q_ACCEL },
	[CONFIG_EST_AY_GAIN] = { "AyGain", CONFIG_Q_NONE },
	[CONFIG_EST_VALID] = { "Valid", CONFIG_Q_NONE },
	[CONFIG_EST_MU_OBSERVABLE] = { "MuObservable", CONFIG_Q_NONE },
	[CONFIG_EST_INPUT_DEGRADED] = { "InputDegraded", CONFIG_Q_NONE },
	[CONFIG_EST_FILTER_RESET] = { "FilterReset", CONFIG_Q_NONE },
	[CONFIG_EST_MU_GATED] = { "MuGated", CONFIG_Q_NONE },
	[CONFIG_EST_LEARNING] = { "Learning", CONFIG_Q_NONE },
	[CONFIG_EST_IMPL_YAW_WHEELS] = { "ImplausibleYawWheels", CONFIG_Q_NONE },
	[CONFIG_EST_IMPL_YAW_AY] = { "ImplausibleYawAy", CONFIG_Q_NONE },
	[CONFIG_EST_IMPL_WHEELS] = { "ImplausibleWheels", CONFIG_Q_NONE },
	[CONFIG_EST_IMPL_STEER] = { "ImplausibleSteer", CONFIG_Q_NONE },
	[CONFIG_EST_OUT_OF_BOUNDS] = { "OutOfBounds", CONFIG_Q_NONE },
	[CONFIG_EST_INCONSISTENT] = { "ModelInconsistent", CONFIG_Q_NONE },
};

const char *config_input_name(enum config_input in)
{
	return in >= 0 && in < CONFIG_IN_X_MAX ? input_info[in].name : "(invalid)";
}

const char *config_estimate_name(enum config_estimate e)
{
	return e >= 0 && e < CONFIG_EST_X_MAX ? estimate_info[e].key : "(invalid)";
}

enum config_quantity config_input_quantity(enum config_input in)
{
	return in >= 0 && in < CONFIG_IN_X_MAX ? input_info[in].q : CONFIG_Q_INVALID;
}

enum config_quantity config_estimate_quantity(enum config_estimate e)
{
	return e >= 0 && e < CONFIG_EST_X_MAX ? estimate_info[e].q : CONFIG_Q_INVALID;
}

/* --- units and time spans ------------------------------------------------------ */

struct unit_info {
	const char *name;
	enum config_quantity q;
	double scale, offset;
};

static const struct unit_info units[] = {
	{ "rad", CONFIG_Q_ANGLE, 1.0, 0.0 },
	{ "deg", CONFIG_Q_ANGLE, 3.14159265358979323846 / 180.0, 0.0 },
	{ "rad/s", CONFIG_Q_RATE, 1.0, 0.0 },
	{ "deg/s", CONFIG_Q_RATE, 3.14159265358979323846 / 180.0, 0.0 },
	{ "m/s", CONFIG_Q_SPEED, 1.0, 0.0 },
	{ "km/h", CONFIG_Q_SPEED, 1.0 / 3.6, 0.0 },
	{ "mph", CONFIG_Q_SPEED, 0.44704, 0.0 },          /* international mile / hour */
	{ "m/s^2", CONFIG_Q_ACCEL, 1.0, 0.0 },
	{ "m/s2", CONFIG_Q_ACCEL, 1.0, 0.0 },
	{ "g", CONFIG_Q_ACCEL, 9.80665, 0.0 },            /* standard gravity */
	{ "Pa", CONFIG_Q_PRESSURE, 1.0, 0.0 },
	{ "kPa", CONFIG_Q_PRESSURE, 1.0e3, 0.0 },
	{ "MPa", CONFIG_Q_PRESSURE, 1.0e6, 0.0 },
	{ "bar", CONFIG_Q_PRESSURE, 1.0e5, 0.0 },
	{ "N", CONFIG_Q_FORCE, 1.0, 0.0 },
	{ "kN", CONFIG_Q_FORCE, 1.0e3, 0.0 },
	{ "", CONFIG_Q_NONE, 1.0, 0.0 },
	{ "1", CONFIG_Q_NONE, 1.0, 0.0 },
};

int config_unit(enum config_quantity q, const char *unit, double *ret_scale, double *ret_offset)
{
	size_t i;

	for (i = 0; i < ARRAY_SIZE(units); i++) {
		if (strcmp(units[i].name, unit) != 0)
			continue;
		if (units[i].q != q)
			return -EINVAL;
		*ret_scale = units[i].scale;
		*ret_offset = units[i].offset;
		return 0;
	}
	return -EINVAL;
}

static const char *quantity_units(enum config_quantity q)
{
	switch (q) {
	case CONFIG_Q_ANGLE: return "deg, rad";
	case CONFIG_Q_RATE: return "deg/s, rad/s";
	case CONFIG_Q_SPEED: return "km/h, m/s, mph";
	case CONFIG_Q_ACCEL: return "g, m/s^2";
	case CONFIG_Q_PRESSURE: return "bar, Pa, kPa, MPa";
	case CONFIG_Q_FORCE: return "N, kN";
	case CONFIG_Q_NONE: return "1";
	default: return "(none)";
	}
}

int config_parse_timespan(const char *s, int64_t *ret_us)
{
	static const struct {
		const char *suffix;
		double us;
	} suffixes[] = {
		{ "us", 1.0 }, { "usec", 1.0 }, { "ms", 1e3 }, { "msec", 1e3 }, { "s", 1e6 },
		{ "sec", 1e6 }, { "min", 60e6 }, { "", 1e6 },
	};
	char *endp;
	double v;
	size_t i;

	while (*s == ' ' || *s == '\t')
		s++;
	if (!((*s >= '0' && *s <= '9') || *s == '.'))
		return -EINVAL;
	errno = 0;
	v = strtod(s, &endp);
	if (endp == s || errno == ERANGE || !isfinite(v))
		return -EINVAL;
	while (*endp == ' ' || *endp == '\t')
		endp++;
	for (i = 0; i < ARRAY_SIZE(suffixes); i++) {
		if (strcmp(endp, suffixes[i].suffix) == 0) {
			double us = v * suffixes[i].us;

			if (!(us >= 0.0) || us > 3600e6)
				return -ERANGE;
			*ret_us = (int64_t)llround(us);
			return 0;
		}
	}
	return -EINVAL;
}

/* --- defaults ------------------------------------------------------------------- */

static void channel_defaults(struct config_channel *ch, enum config_input in)
{
	memset(ch, 0, sizeof(*ch));
	ch->sign_negative = 1;
	ch->qualifier_bad = 1;
	ch->scale = 1.0;
	ch->offset = 0.0;
	ch->min = input_info[in].min;
	ch->max = input_info[in].max;
}

void config_defaults(struct gripd_config *ret)
{
	int i;

	memset(ret, 0, sizeof(*ret));
	snprintf(ret->if_input, sizeof(ret->if_input), "can0");
	snprintf(ret->if_output, sizeof(ret->if_output), "can0");
	ret->timeout_cycles = 4;
	ret->recovery_frames = 3;
	ret->settle_us = 200000;
	ret->max_step_us = 0;
	for (i = 0; i < CONFIG_IN_X_MAX; i++)
		channel_defaults(&ret->channels[i], (enum config_input)i);
	vehicle_params_defaults(&ret->vehicle);
	observer_tuning_defaults(&ret->tuning);
	plaus_config_defaults(&ret->plaus);
	consist_config_defaults(&ret->consist);
	ret->state_save_interval_us = CONFIG_STATE_SAVE_INTERVAL_US;
}

/* --- errors ---------------------------------------------------------------------- */

/* "file:line: what" (line 0: "file: what"), truncated to the buffer. */
static void __attribute__((format(printf, 4, 5)))
err_at(struct ini_error *err, const char *file, uint32_t line, const char *fmt, ...)
{
	va_list ap;
	size_t n;
	int k;

	if (!err)
		return;
	memset(err, 0, sizeof(*err));
	k = snprintf(err->file, sizeof(err->file), "%.*s", (int)sizeof(err->file) - 1, file);
	(void)k;
	if (line)
		k = snprintf(err->msg, sizeof(err->msg), "%.200s:%u: ", file, line);
	else
		k = snprintf(err->msg, sizeof(err->msg), "%.200s: ", file);
	n = k > 0 ? (size_t)k : 0;
	if (n >= sizeof(err->msg))
		return;
	err->line = line;
	va_start(ap, fmt);
	vsnprintf(err->msg + n, sizeof(err->msg) - n, fmt, ap);
	va_end(ap);
}

/* --- the reader ----------------------------------------------------------------- */

struct reader {
	struct ini *ini;
	struct gripd_config *c;
	const char *dir;              /* relative paths are resolved against this */
	struct ini_error *err;
};

static void where_set(struct config_where *w, const struct ini_entry *e)
{
	w->line = e->line;
	snprintf(w->key, sizeof(w->key), "%s", e->key);
	snprintf(w->section, sizeof(w->section), "%s", e->section);
}

static void where_section(struct config_where *w, const struct ini_section *s)
{
	w->line = s->line;
	w->key[0] = '\0';
	snprintf(w->section, sizeof(w->section), "%s", s->name);
}

static int copy_str(struct reader *r, const struct ini_entry *e, char *dst, size_t size)
{
	size_t n = strlen(e->value);

	if (n == 0)
		return ini_entry_error(r->ini, e, r->err, "empty value");
	if (n >= size)
		return ini_entry_error(r->ini, e, r->err, "'%s' is longer than %zu characters",
				       e->value, size - 1);
	memcpy(dst, e->value, n + 1);
	return 0;
}

/* A DBC name: C identifier characters only (what the DBC grammar allows). */
static bool is_dbc_name(const char *p)
{
	if (!*p)
		return false;
	for (; *p; p++) {
		char ch = *p;

		if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
		      (ch >= '0' && ch <= '9') || ch == '_'))
			return false;
	}
	return true;
}

static int copy_name(struct reader *r, const struct ini_entry *e, char *dst, size_t size)
{
	if (e->value[0] && !is_dbc_name(e->value))
		return ini_entry_error(r->ini, e, r->err,
				       "'%s' is not a DBC name (letters, digits, '_')", e->value);
	return copy_str(r, e, dst, size);
}

static int get_name(struct reader *r, const char *sec, const char *key, char *dst, size_t size,
		    struct config_where *w)
{
	const struct ini_entry *e = ini_get(r->ini, sec, key);

	if (!e)
		return -ENOENT;
	if (w)
		where_set(w, e);
	return copy_name(r, e, dst, size);
}

static int get_path(struct reader *r, const char *sec, const char *key, char *dst, size_t size,
		    struct config_where *w)
{
	const struct ini_entry *e = ini_get(r->ini, sec, key);
	int n;

	if (!e)
		return -ENOENT;
	where_set(w, e);
	if (e->value[0] == '\0')
		return ini_entry_error(r->ini, e, r->err, "empty path");
	if (e->value[0] == '/' || !r->dir || !r->dir[0])
		n = snprintf(dst, size, "%s", e->value);
	else
		n = snprintf(dst, size, "%s/%s", r->dir, e->value);
	if (n < 0 || (size_t)n >= size)
		return ini_entry_error(r->ini, e, r->err, "path longer than %zu characters", size - 1);
	return 0;
}

static int get_timespan(struct reader *r, const char *sec, const char *key, int64_t min_us,
			int64_t *ret_us)
{
	const struct ini_entry *e = ini_get(r->ini, sec, key);
	int64_t us;
	int k;

	if (!e)
		return -ENOENT;
	k = config_parse_timespan(e->value, &us);
	if (k < 0)
		return ini_entry_error(r->ini, e, r->err,
				       "expected a time span such as 100ms, 0.5s or 2min, got '%s'",
				       e->value);
	if (us < min_us)
		return ini_entry_error(r->ini, e, r->err, "'%s' is shorter than %lld us", e->value,
				       (long long)min_us);
	*ret_us = us;
	return 0;
}

/* Optional numbers: -ENOENT (absent) is not an error. */
static int opt_double(struct reader *r, const char *sec, const char *key, double min, double max,
		      double *ret)
{
	int k = ini_get_double(r->ini, sec, key, min, max, ret, r->err);

	return k == -ENOENT ? 0 : k;
}

static int opt_uint(struct reader *r, const char *sec, const char *key, unsigned long min,
		    unsigned long max, unsigned long *ret, bool *ret_set)
{
	int k = ini_get_uint(r->ini, sec, key, min, max, ret, r->err);

	if (ret_set)
		*ret_set = k == 0;
	return k == -ENOENT ? 0 : k;
}

static int opt_bool(struct reader *r, const char *sec, const char *key, bool *ret)
{
	int k = ini_get_bool(r->ini, sec, key, ret, r->err);

	return k == -ENOENT ? 0 : k;
}

static int get_e2e(struct reader *r, const char *sec, bool output, enum e2e_profile *ret)
{
	const struct ini_entry *e = ini_get(r->ini, sec, "E2E");
	enum e2e_profile p;

	if (!e)
		return 0;
	p = e2e_profile_from_name(e->value);
	if (p != E2E_PROFILE_INVALID) {
		if (output && p != E2E_PROFILE_NONE && p != E2E_PROFILE_2)
			return ini_entry_error(r->ini, e, r->err,
					       "estimate frames are sent with none or profile2, not '%s'",
					       e->value);
		*ret = p;
		return 0;
	}
	return ini_entry_error(r->ini, e, r->err,
			       "expected none, profile1, profile2, profile5 or toyota, got '%s'",
			       e->value);
}

/* Space-separated integers (decimal, or 0x hex; a sign allowed when signed_ok). */
static int parse_int_list(struct reader *r, const struct ini_entry *e, bool signed_ok, int64_t min,
			  int64_t max, int64_t *ret, int n_max, int *ret_n)
{
	const char *p = e->value;
	int n = 0;

	for (;;) {
		char *endp;
		long long v;
		const char *q;

		while (*p == ' ' || *p == '\t' || *p == ',')
			p++;
		if (*p == '\0')
			break;
		q = p;
		if ((*q == '-' || *q == '+') && signed_ok)
			q++;
		if (!(*q >= '0' && *q <= '9'))
			return ini_entry_error(r->ini, e, r->err, "expected integers, got '%s'",
					       e->value);
		errno = 0;
		v = strtoll(p, &endp, 0);
		if (errno == ERANGE || (*endp != '\0' && *endp != ' ' && *endp != '\t' && *endp != ','))
			return ini_entry_error(r->ini, e, r->err, "expected integers, got '%s'",
					       e->value);
		if (v < min || v > max)
			return ini_entry_error(r->ini, e, r->err, "%lld is outside %lld..%lld", v,
					       (long long)min, (long long)max);
		if (n == n_max)
			return ini_entry_error(r->ini, e, r->err, "more than %d values", n_max);
		ret[n++] = v;
		p = endp;
	}
	if (n == 0)
		return ini_entry_error(r->ini, e, r->err, "empty list");
	*ret_n = n;
	return 0;
}

/* A required key is absent: ini's message names the section (or its absence). */
static int missing_key(struct reader *r, const char *sec, const char *key)
{
	const char *unused;

	ini_get_str(r->ini, sec, key, &unused, r->err);
	return -EINVAL;
}

static int read_interface(struct reader *r)
{
	const char *sec = "Interface";
	const struct ini_entry *e;
	int k;

	e = ini_get(r->ini, sec, "Input");
	if (e) {
		k = copy_str(r, e, r->c->if_input, sizeof(r->c->if_input));
		if (k < 0)
			return k;
		memcpy(r->c->if_output, r->c->if_input, sizeof(r->c->if_output));
	}
	e = ini_get(r->ini, sec, "Output");
	if (e) {
		k = copy_str(r, e, r->c->if_output, sizeof(r->c->if_output));
		if (k < 0)
			return k;
	}
	return 0;
}

static int read_dbc(struct reader *r)
{
	struct gripd_config *c = r->c;
	const struct ini_entry *e;
	int k;

	k = get_path(r, "DBC", "Input", c->dbc_input, sizeof(c->dbc_input), &c->dbc_input_where);
	if (k == -ENOENT)
		return missing_key(r, "DBC", "Input");
	if (k < 0)
		return k;
	k = get_path(r, "DBC", "Output", c->dbc_output, sizeof(c->dbc_output), &c->dbc_output_where);
	if (k == -ENOENT)
		return missing_key(r, "DBC", "Output");
	if (k < 0)
		return k;
	e = ini_get(r->ini, "DBC", "UnsafeSkipUnitCheck");
	if (!e)
		return 0;
	where_set(&c->unit_check_where, e);
	return opt_bool(r, "DBC", "UnsafeSkipUnitCheck", &c->unit_check_skipped);
}

static int read_supervision(struct reader *r)
{
	struct gripd_config *c = r->c;
	const char *sec = "Supervision";
	unsigned long v;
	bool set;
	int k;

	k = opt_uint(r, sec, "TimeoutCycles", 1, 100, &v, &set);
	if (k < 0)
		return k;
	if (set)
		c->timeout_cycles = (uint32_t)v;
	k = opt_uint(r, sec, "RecoveryFrames", 1, 1000, &v, &set);
	if (k < 0)
		return k;
	if (set)
		c->recovery_frames = (uint32_t)v;
	k = get_timespan(r, sec, "SettleTime", 0, &c->settle_us);
	if (k < 0 && k != -ENOENT)
		return k;
	k = get_timespan(r, sec, "MaxStepGap", 1000, &c->max_step_us);
	if (k < 0 && k != -ENOENT)
		return k;
	return 0;
}

/* Profile 1 and 5 layouts (AUTOSAR's configurable offsets); the profile's
 * own check (e2e_p*_validate) judges them against the DBC length later. */
static int read_layout(struct reader *r, const char *sec, struct config_message *m)
{
	static const char *const modes[E2E_P1_ID_X_MAX] = {
		[E2E_P1_ID_BOTH] = "both", [E2E_P1_ID_ALT] = "alt", [E2E_P1_ID_LOW] = "low",
		[E2E_P1_ID_NIBBLE] = "nibble",
	};
	const struct ini_entry *e;
	unsigned long v;
	int i, k;

	e = ini_get(r->ini, sec, "DataIDMode");
	if (e) {
		if (m->e2e != E2E_PROFILE_1)
			return ini_entry_error(r->ini, e, r->err, "DataIDMode= is for E2E=profile1 only");
		for (i = 0; i < E2E_P1_ID_X_MAX; i++)
			if (strcasecmp(e->value, modes[i]) == 0)
				break;
		if (i == E2E_P1_ID_X_MAX)
			return ini_entry_error(r->ini, e, r->err,
					       "expected both, alt, low or nibble, got '%s'", e->value);
		m->p1_id_mode = (uint8_t)i;
	}
	e = ini_get(r->ini, sec, "CRCOffset");
	if (e) {
		if (m->e2e != E2E_PROFILE_1 && m->e2e != E2E_PROFILE_5)
			return ini_entry_error(r->ini, e, r->err,
					       "CRCOffset= is for E2E=profile1 and profile5 only");
		k = ini_get_uint(r->ini, sec, "CRCOffset", 0, 504, &v, r->err);
		if (k < 0)
			return k;
		if (v % 8u)
			return ini_entry_error(r->ini, e, r->err, "%lu is not a multiple of 8 bits", v);
		m->crc_offset_bits = (uint16_t)v;
	}
	e = ini_get(r->ini, sec, "CounterOffset");
	if (e) {
		if (m->e2e != E2E_PROFILE_1)
			return ini_entry_error(r->ini, e, r->err,
					       "CounterOffset= is for E2E=profile1 only");
		k = ini_get_uint(r->ini, sec, "CounterOffset", 0, 508, &v, r->err);
		if (k < 0)
			return k;
		if (v % 4u)
			return ini_entry_error(r->ini, e, r->err, "%lu is not a multiple of 4 bits", v);
		m->counter_offset_bits = (uint16_t)v;
	}
	e = ini_get(r->ini, sec, "DataIDNibbleOffset");
	if (e) {
		if (m->e2e != E2E_PROFILE_1 || m->p1_id_mode != E2E_P1_ID_NIBBLE)
			return ini_entry_error(r->ini, e, r->err,
					       "DataIDNibbleOffset= is for E2E=profile1 with DataIDMode=nibble only");
		k = ini_get_uint(r->ini, sec, "DataIDNibbleOffset", 0, 508, &v, r->err);
		if (k < 0)
			return k;
		if (v % 4u)
			return ini_entry_error(r->ini, e, r->err, "%lu is not a multiple of 4 bits", v);
		m->id_nibble_offset_bits = (uint16_t)v;
	}
	return 0;
}

static int read_message(struct reader *r, const struct ini_section *s, struct config_message *m)
{
	const char *sec = s->name;
	const char *name = s->name + strlen(MSG_PREFIX);
	const struct ini_entry *e;
	unsigned long v;
	bool set, counter_set = false;
	int k;

	memset(m, 0, sizeof(*m));
	where_section(&m->where, s);
	if (strlen(name) >= sizeof(m->name) || !is_dbc_name(name))
		return config_error_at(r->c, &m->where, r->err,
				       "'%s' is not a DBC message name (letters, digits, '_')", name);
	snprintf(m->name, sizeof(m->name), "%s", name);
	m->max_counter_delta = 2;
	m->p1_id_mode = E2E_P1_ID_BOTH;
	m->crc_offset_bits = 0;
	m->counter_offset_bits = 8;
	m->id_nibble_offset_bits = 12;

	k = get_e2e(r, sec, false, &m->e2e);
	if (k < 0)
		return k;
	m->counter_check = m->e2e == E2E_PROFILE_1 || m->e2e == E2E_PROFILE_2 ||
			   m->e2e == E2E_PROFILE_5;

	e = ini_get(r->ini, sec, "DataID");
	if (e) {
		unsigned long max = m->e2e == E2E_PROFILE_2 ? 0xFFu : 0xFFFFu;

		if (m->e2e == E2E_PROFILE_NONE || m->e2e == E2E_PROFILE_TOYOTA)
			return ini_entry_error(r->ini, e, r->err, "E2E=%s has no data ID",
					       e2e_profile_name(m->e2e));
		k = ini_get_uint(r->ini, sec, "DataID", 0, max, &v, r->err);
		if (k < 0)
			return k;
		m->data_id = (uint16_t)v;
		memset(m->data_ids, (int)(v & 0xFFu), sizeof(m->data_ids));
	}
	e = ini_get(r->ini, sec, "DataIDs");
	if (e) {
		int64_t ids[CONFIG_DATA_ID_MAX];
		int n = 0, i;

		if (m->e2e != E2E_PROFILE_2)
			return ini_entry_error(r->ini, e, r->err,
					       "a data-ID table is for E2E=profile2 only");
		if (ini_get(r->ini, sec, "DataID"))
			return ini_entry_error(r->ini, e, r->err, "give DataID= or DataIDs=, not both");
		k = parse_int_list(r, e, false, 0, 0xFF, ids, CONFIG_DATA_ID_MAX, &n);
		if (k < 0)
			return k;
		if (n != CONFIG_DATA_ID_MAX)
			return ini_entry_error(r->ini, e, r->err,
					       "expected %d data IDs (one per counter value), got %d",
					       CONFIG_DATA_ID_MAX, n);
		for (i = 0; i < n; i++)
			m->data_ids[i] = (uint8_t)ids[i];
	}
	if ((m->e2e == E2E_PROFILE_1 || m->e2e == E2E_PROFILE_2 ||
	     m->e2e == E2E_PROFILE_5) &&
	    !ini_get(r->ini, sec, "DataID") && !ini_get(r->ini, sec, "DataIDs"))
		return config_error_at(r->c, &m->where, r->err, "E2E=%s needs DataID=%s",
				       e2e_profile_name(m->e2e),
				       m->e2e == E2E_PROFILE_2 ? " or DataIDs=" : "");

	k = read_layout(r, sec, m);
	if (k < 0)
		return k;
	e = ini_get(r->ini, sec, "Counter");
	if (e) {
		k = ini_get_bool(r->ini, sec, "Counter", &m->counter_check, r->err);
		if (k < 0)
			return k;
		counter_set = true;
		if (m->counter_check && (m->e2e == E2E_PROFILE_NONE || m->e2e == E2E_PROFILE_TOYOTA))
			return ini_entry_error(r->ini, e, r->err, "E2E=%s has no alive counter",
					       e2e_profile_name(m->e2e));
	}
	(void)counter_set;
	k = opt_uint(r, sec, "MaxCounterDelta", 1, 14, &v, &set);
	if (k < 0)
		return k;
	if (set)
		m->max_counter_delta = (uint8_t)v;
	k = get_timespan(r, sec, "Timeout", 1000, &m->timeout_us);
	if (k < 0 && k != -ENOENT)
		return k;
	k = opt_uint(r, sec, "RecoveryFrames", 1, 1000, &v, &set);
	if (k < 0)
		return k;
	if (set)
		m->recovery_frames = (uint32_t)v;
	return 0;
}

static int read_channel(struct reader *r, enum config_input in)
{
	struct config_channel *ch = &r->c->channels[in];
	const char *sec = input_info[in].name;
	const struct ini_section *s;
	const struct ini_entry *e, *eu, *es, *eo;
	unsigned long v;
	bool set;
	int k;

	for (s = ini_section_next(r->ini, NULL); s; s = ini_section_next(r->ini, s))
		if (strcmp(s->name, sec) == 0)
			break;
	if (!s) {
		if (!input_info[in].required)
			return 0;
		err_at(r->err, r->c->path, 0,
		       "missing section [%s]: every estimator input but BrakePressure must be mapped",
		       sec);
		return -EINVAL;
	}
	ch->mapped = true;
	where_section(&ch->where, s);

	k = get_name(r, sec, "Message", ch->message, sizeof(ch->message), &ch->message_where);
	if (k == -ENOENT)
		return config_error_at(r->c, &ch->where, r->err, "missing key 'Message'");
	if (k < 0)
		return k;
	k = get_name(r, sec, "Signal", ch->signal, sizeof(ch->signal), &ch->signal_where);
	if (k == -ENOENT)
		return config_error_at(r->c, &ch->where, r->err, "missing key 'Signal'");
	if (k < 0)
		return k;
	k = get_name(r, sec, "AddSignal", ch->add_signal, sizeof(ch->add_signal), &ch->add_where);
	if (k < 0 && k != -ENOENT)
		return k;
	k = get_name(r, sec, "SignSignal", ch->sign_signal, sizeof(ch->sign_signal), &ch->sign_where);
	if (k < 0 && k != -ENOENT)
		return k;
	e = ini_get(r->ini, sec, "SignNegative");
	if (e && !ch->sign_signal[0])
		return ini_entry_error(r->ini, e, r->err, "SignNegative= without SignSignal=");
	k = opt_uint(r, sec, "SignNegative", 0, 1, &v, &set);
	if (k < 0)
		return k;
	if (set)
		ch->sign_negative = (uint8_t)v;
	k = get_name(r, sec, "Qualifier", ch->qualifier, sizeof(ch->qualifier), &ch->qualifier_where);
	if (k < 0 && k != -ENOENT)
		return k;
	e = ini_get(r->ini, sec, "QualifierBad");
	if (e && !ch->qualifier[0])
		return ini_entry_error(r->ini, e, r->err, "QualifierBad= without Qualifier=");
	k = opt_uint(r, sec, "QualifierBad", 0, 0xFFFFFFFFul, &v, &set);
	if (k < 0)
		return k;
	if (set)
		ch->qualifier_bad = v;

	eu = ini_get(r->ini, sec, "Unit");
	es = ini_get(r->ini, sec, "Scale");
	eo = ini_get(r->ini, sec, "Offset");
	if (eu && (es || eo))
		return ini_entry_error(r->ini, es ? es : eo, r->err,
				       "give Unit= or Scale=/Offset=, not both");
	if (eu) {
		k = config_unit(input_info[in].q, eu->value, &ch->scale, &ch->offset);
		if (k < 0 || strlen(eu->value) >= sizeof(ch->unit))
			return ini_entry_error(r->ini, eu, r->err, "unknown unit '%s' for [%s] (one of %s)",
					       eu->value, sec, quantity_units(input_info[in].q));
		memcpy(ch->unit, eu->value, strlen(eu->value) + 1);
		where_set(&ch->unit_where, eu);
	} else if (es || eo) {
		ch->scale_set = true;
		where_set(&ch->unit_where, es ? es : eo);
	}
	k = opt_double(r, sec, "Scale", -1e12, 1e12, &ch->scale);
	if (k < 0)
		return k;
	if (es && ch->scale == 0.0)
		return ini_entry_error(r->ini, es, r->err, "a scale of 0 would erase the signal");
	k = opt_double(r, sec, "Offset", -1e12, 1e12, &ch->offset);
	if (k < 0)
		return k;
	k = opt_bool(r, sec, "Invert", &ch->invert);
	if (k < 0)
		return k;
	e = ini_get(r->ini, sec, "NotAvailable");
	if (e) {
		k = parse_int_list(r, e, true, INT64_MIN + 1, INT64_MAX, ch->na_raw, CONFIG_NA_MAX,
				   &ch->n_na);
		if (k < 0)
			return k;
	}
	k = opt_double(r, sec, "Min", -1e12, 1e12, &ch->min);
	if (k < 0)
		return k;
	k = opt_double(r, sec, "Max", -1e12, 1e12, &ch->max);
	if (k < 0)
		return k;
	if (!(ch->min < ch->max)) {
		e = ini_get(r->ini, sec, "Max");
		if (!e)
			e = ini_get(r->ini, sec, "Min");
		return ini_entry_error(r->ini, e, r->err, "Min= (%g) must be below Max= (%g)",
				       ch->min, ch->max);
	}
	if (!config_find_message(r->c, ch->message)) {
		e = ini_get(r->ini, sec, "Message");
		return ini_entry_error(r->ini, e, r->err,
				       "no [Message %s] section says how to supervise it", ch->message);
	}
	return 0;
}

static int read_output(struct reader *r, const struct ini_section *s, struct config_output *o)
{
	const char *sec = s->name;
	const char *name = s->name + strlen(OUT_PREFIX);
	unsigned long v;
	int k, i, n = 0;

	memset(o, 0, sizeof(*o));
	where_section(&o->where, s);
	if (strlen(name) >= sizeof(o->name) || !is_dbc_name(name))
		return config_error_at(r->c, &o->where, r->err,
				       "'%s' is not a DBC message name (letters, digits, '_')", name);
	snprintf(o->name, sizeof(o->name), "%s", name);
	o->e2e = E2E_PROFILE_2;
	k = get_e2e(r, sec, true, &o->e2e);
	if (k < 0)
		return k;
	k = opt_uint(r, sec, "DataID", 0, 0xFF, &v, &o->data_id_set);
	if (k < 0)
		return k;
	if (o->data_id_set) {
		if (o->e2e != E2E_PROFILE_2)
			return ini_entry_error(r->ini, ini_get(r->ini, sec, "DataID"), r->err,
					       "E2E=none has no data ID");
		o->data_id = (uint8_t)v;
	}
	for (i = 0; i < CONFIG_EST_X_MAX; i++) {
		k = get_name(r, sec, estimate_info[i].key, o->signal[i], sizeof(o->signal[i]),
			     &o->signal_where[i]);
		if (k == -ENOENT)
			continue;
		if (k < 0)
			return k;
		n++;
	}
	if (n == 0)
		return config_error_at(r->c, &o->where, r->err,
				       "carries no estimate (keys Beta=, Mu=, Fy11=, Valid=, ...)");
	return 0;
}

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
	[OBS_ST_FY11] = "Fy11", [OBS_ST_FY12] = "Fy12", [OBS_ST_FY21] = "Fy21",
	[OBS_ST_FY22] = "Fy22", [OBS_ST_MU] = "Mu", [OBS_ST_C_FRONT] = "StiffnessFront",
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

static int read_vehicle(struct reader *r)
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
		where_set(w, e);
		return;
	}
	memset(w, 0, sizeof(*w));
	snprintf(w->key, sizeof(w->key), "%s", key);
	snprintf(w->section, sizeof(w->section), "Tuning");
}

static int read_tuning(struct reader *r)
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

static int read_plausibility(struct reader *r)
{
	const char *sec = "Plausibility";
	struct plaus_config *p = &r->c->plaus;
	size_t i;
	int k;

	k = opt_bool(r, sec, "Enable", &p->enabled);
	for (i = 0; k == 0 && i < ARRAY_SIZE(plaus_fields); i++)
		k = read_double_field(r, sec, &plaus_fields[i], p);
	if (k == 0)
		k = get_timespan(r, sec, "TripTime", 0, &p->trip_us);
	if (k == 0 || k == -ENOENT)
		k = get_timespan(r, sec, "ClearTime", 0, &p->clear_us);
	if (k == 0 || k == -ENOENT)
		k = get_timespan(r, sec, "StuckTime", 0, &p->stuck_us);
	return k == -ENOENT ? 0 : k;
}

static int read_consistency(struct reader *r)
{
	const char *sec = "Consistency";
	struct consist_config *m = &r->c->consist;
	unsigned long v;
	bool set;
	int k;

	k = opt_bool(r, sec, "Enable", &m->enabled);
	if (k == 0)
		k = opt_uint(r, sec, "Window", 1, CONSIST_WINDOW_MAX, &v, &set);
	if (k == 0 && set)
		m->window = (int)v;
	if (k == 0)
		k = opt_double(r, sec, "Probability", 0.5, 0.999999, &m->probability);
	if (k == 0)
		k = opt_double(r, sec, "Allowance", 1.0, 1e6, &m->allowance);
	if (k == 0)
		k = get_timespan(r, sec, "TripTime", 0, &m->trip_us);
	if (k == 0 || k == -ENOENT)
		k = get_timespan(r, sec, "ClearTime", 0, &m->clear_us);
	return k == -ENOENT ? 0 : k;
}

/* --- [State] and the car's fingerprint ------------------------------------------- */

/* [State] File= and SaveInterval=. An empty File= means no state file, not
 * even the daemon's default in $STATE_DIRECTORY. */
static int read_state(struct reader *r)
{
	struct gripd_config *c = r->c;
	const struct ini_entry *e = ini_get(r->ini, "State", "File");
	int k;

	if (e) {
		where_set(&c->state_file_where, e);
		c->state_file_set = true;
		c->state_file[0] = '\0';
		if (e->value[0] != '\0') {
			if (e->value[0] != '/')
				return ini_entry_error(r->ini, e, r->err,
						       "'%s' is not an absolute path (an empty File= "
						       "means no state file)", e->value);
			k = copy_str(r, e, c->state_file, sizeof(c->state_file));
			if (k < 0)
				return k;
		}
	}
	k = get_timespan(r, "State", "SaveInterval", 0, &c->state_save_interval_us);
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
	static const enum config_input learned_inputs[] = {
		CONFIG_IN_STEERING_WHEEL_ANGLE, CONFIG_IN_WHEEL_SPEED_FL, CONFIG_IN_WHEEL_SPEED_FR,
		CONFIG_IN_WHEEL_SPEED_RL, CONFIG_IN_WHEEL_SPEED_RR, CONFIG_IN_YAW_RATE, CONFIG_IN_AY,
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
			 input_info[learned_inputs[i]].name, ch->mapped ? 1 : 0, ch->message,
			 ch->signal, ch->add_signal, ch->sign_signal, (unsigned)ch->sign_negative,
			 ch->scale, ch->offset, ch->invert ? 1 : 0);
		h = fnv1a(h, item);
	}
	snprintf(item, sizeof(item), "Tuning.EstimateAyGain=%d\n", c->tuning.estimate_ay_gain);
	h = fnv1a(h, item);
	snprintf(ret, CONFIG_FINGERPRINT_MAX, "%016llx", (unsigned long long)h);
}

static bool starts_with(const char *s, const char *prefix)
{
	return strncmp(s, prefix, strlen(prefix)) == 0;
}

static int read_all(struct reader *r)
{
	static const char *const fixed[] = { "Interface", "DBC", "Estimator", "Supervision",
					     "Vehicle", "Tuning", "State", "Plausibility",
					     "Consistency" };
	struct gripd_config *c = r->c;
	const struct ini_section *s;
	int k, i;

	/* Sections first: unknown names, and messages or outputs listed twice
	 * (ini merges the entries of same-named sections, so a duplicate must
	 * be caught before any of them is read). */
	for (s = ini_section_next(r->ini, NULL); s; s = ini_section_next(r->ini, s)) {
		const struct ini_section *t;
		bool known = false;
		struct config_where w;
		size_t j;

		where_section(&w, s);
		for (j = 0; j < ARRAY_SIZE(fixed); j++)
			known = known || strcmp(s->name, fixed[j]) == 0;
		for (j = 0; j < CONFIG_IN_X_MAX; j++)
			known = known || strcmp(s->name, input_info[j].name) == 0;
		if (starts_with(s->name, MSG_PREFIX) || starts_with(s->name, OUT_PREFIX)) {
			for (t = ini_section_next(r->ini, NULL); t != s; t = ini_section_next(r->ini, t))
				if (strcmp(t->name, s->name) == 0)
					return config_error_at(c, &w, r->err,
							       "[%s] listed twice (first on line %u)",
							       s->name, t->line);
			continue;
		}
		if (!known) {
			err_at(r->err, c->path, s->line, "unknown section [%s]", s->name);
			return -EINVAL;
		}
	}
	for (s = ini_section_next(r->ini, NULL); s; s = ini_section_next(r->ini, s)) {
		struct config_where w;

		where_section(&w, s);
		if (starts_with(s->name, MSG_PREFIX)) {
			if (c->n_messages == CONFIG_MSG_MAX) {
				config_error_at(c, &w, r->err, "more than %d [Message] sections",
						CONFIG_MSG_MAX);
				return -ENOSPC;
			}
			k = read_message(r, s, &c->messages[c->n_messages]);
			if (k < 0)
				return k;
			c->n_messages++;
		} else if (starts_with(s->name, OUT_PREFIX)) {
			if (c->n_outputs == CONFIG_OUT_MAX) {
				config_error_at(c, &w, r->err, "more than %d [Output] sections",
						CONFIG_OUT_MAX);
				return -ENOSPC;
			}
			k = read_output(r, s, &c->outputs[c->n_outputs]);
			if (k < 0)
				return k;
			c->n_outputs++;
		}
	}
	k = read_interface(r);
	if (k < 0)
		return k;
	k = read_dbc(r);
	if (k < 0)
		return k;
	k = read_supervision(r);
	if (k < 0)
		return k;
	if (c->n_messages == 0) {
		err_at(r->err, c->path, 0, "no [Message <name>] section");
		return -EINVAL;
	}
	k = get_name(r, "Estimator", "Trigger", c->trigger, sizeof(c->trigger), &c->trigger_where);
	if (k == -ENOENT)
		return missing_key(r, "Estimator", "Trigger");
	if (k < 0)
		return k;
	if (!config_find_message(c, c->trigger))
		return config_error_at(c, &c->trigger_where, r->err,
				       "no [Message %s] section for the trigger", c->trigger);
	for (i = 0; i < CONFIG_IN_X_MAX; i++) {
		k = read_channel(r, (enum config_input)i);
		if (k < 0)
			return k;
	}
	if (c->n_outputs == 0) {
		err_at(r->err, c->path, 0, "no [Output <name>] section");
		return -EINVAL;
	}
	k = read_vehicle(r);
	if (k < 0)
		return k;
	k = read_tuning(r);
	if (k < 0)
		return k;
	k = read_state(r);
	if (k < 0)
		return k;
	k = read_plausibility(r);
	if (k < 0)
		return k;
	k = read_consistency(r);
	if (k < 0)
		return k;
	return ini_check_unused(r->ini, r->err);
}

static void apply_override(struct gripd_config *c, const struct config_override *ov)
{
	if (!ov)
		return;
	if (ov->if_input) {
		snprintf(c->if_input, sizeof(c->if_input), "%s", ov->if_input);
		if (!ov->if_output)
			snprintf(c->if_output, sizeof(c->if_output), "%s", ov->if_input);
	}
	if (ov->if_output)
		snprintf(c->if_output, sizeof(c->if_output), "%s", ov->if_output);
	if (ov->dbc_input)
		snprintf(c->dbc_input, sizeof(c->dbc_input), "%s", ov->dbc_input);
	if (ov->dbc_output)
		snprintf(c->dbc_output, sizeof(c->dbc_output), "%s", ov->dbc_output);
}

/* Parse with ini into a scratch config, copy out only on success. */
static int load(struct gripd_config *ret, const char *name, const char *dir, const char *path,
		const char *buf, size_t len, const struct config_override *ov,
		struct ini_error *err)
{
	struct ini_error dummy;
	struct ini_entry *entries;
	struct ini_section *sections;
	struct gripd_config *c;
	struct ini ini;
	struct reader r;
	int k;

	if (!err)
		err = &dummy;
	memset(err, 0, sizeof(*err));
	entries = calloc(CONFIG_INI_ENTRIES_MAX, sizeof(*entries));
	sections = calloc(CONFIG_INI_SECTIONS_MAX, sizeof(*sections));
	c = malloc(sizeof(*c));
	if (!entries || !sections || !c) {
		free(entries);
		free(sections);
		free(c);
		err_at(err, name, 0, "out of memory");
		return -ENOMEM;
	}
	ini_init(&ini, entries, CONFIG_INI_ENTRIES_MAX, sections, CONFIG_INI_SECTIONS_MAX);
	config_defaults(c);
	snprintf(c->path, sizeof(c->path), "%s", name);
	if (path)
		k = ini_parse_file(&ini, path, err);
	else
		k = ini_parse_buffer(&ini, name, buf, len, err);
	if (k == 0) {
		r.ini = &ini;
		r.c = c;
		r.dir = dir;
		r.err = err;
		k = read_all(&r);
	}
	if (k == 0) {
		apply_override(c, ov);
		*ret = *c;
	}
	free(entries);
	free(sections);
	free(c);
	return k;
}

int config_load(struct gripd_config *ret, const char *path, const struct config_override *ov,
		struct ini_error *err)
{
	char dir[CONFIG_PATH_MAX];
	const char *slash = strrchr(path, '/');

	if (strlen(path) >= CONFIG_PATH_MAX) {
		if (err) {
			memset(err, 0, sizeof(*err));
			snprintf(err->msg, sizeof(err->msg), "config file name too long");
		}
		return -ENAMETOOLONG;
	}
	if (!slash)
		snprintf(dir, sizeof(dir), ".");
	else if (slash == path)
		snprintf(dir, sizeof(dir), "/");
	else
		snprintf(dir, sizeof(dir), "%.*s", (int)(slash - path), path);
	return load(ret, path, strcmp(dir, "/") == 0 ? "" : dir, path, NULL, 0, ov, err);
}

int config_load_buffer(struct gripd_config *ret, const char *name, const char *dir,
		       const char *buf, size_t len, const struct config_override *ov,
		       struct ini_error *err)
{
	return load(ret, name, dir, NULL, buf, len, ov, err);
}

const struct config_message *config_find_message(const struct gripd_config *c, const char *name)
{
	int i;

	for (i = 0; i < c->n_messages; i++)
		if (strcmp(c->messages[i].name, name) == 0)
			return &c->messages[i];
	return NULL;
}

int config_error_at(const struct gripd_config *c, const struct config_where *w,
		    struct ini_error *err, const char *fmt, ...)
{
	char what[INI_MSG_MAX];
	va_list ap;

	if (!err)
		return -EINVAL;
	va_start(ap, fmt);
	vsnprintf(what, sizeof(what), fmt, ap);
	va_end(ap);
	if (w->key[0])
		err_at(err, c->path, w->line, "key '%s' in [%s]: %s", w->key, w->section, what);
	else
		err_at(err, c->path, w->line, "[%s]: %s", w->section, what);
	return -EINVAL;
}
