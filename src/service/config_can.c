/* gripd's configuration: the CAN mapping ([Message <name>] and its E2E, the inputs, [Output]). */
#include "gripd/config.h"

#include "config_private.h"

#include "gripd/e2e.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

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
static const struct input_info input_info[CONFIG_SENSOR_X_MAX] = {
	[CONFIG_SENSOR_STEERING_WHEEL_ANGLE] = { "SteeringWheelAngle", CONFIG_Q_ANGLE, -1000.0 * DEG, 1000.0 * DEG, true },
	[CONFIG_SENSOR_WHEEL_SPEED_FL] = { "WheelSpeedFL", CONFIG_Q_SPEED, 0.0, 100.0, true },
	[CONFIG_SENSOR_WHEEL_SPEED_FR] = { "WheelSpeedFR", CONFIG_Q_SPEED, 0.0, 100.0, true },
	[CONFIG_SENSOR_WHEEL_SPEED_RL] = { "WheelSpeedRL", CONFIG_Q_SPEED, 0.0, 100.0, true },
	[CONFIG_SENSOR_WHEEL_SPEED_RR] = { "WheelSpeedRR", CONFIG_Q_SPEED, 0.0, 100.0, true },
	[CONFIG_SENSOR_YAW_RATE] = { "YawRate", CONFIG_Q_RATE, -2.5, 2.5, true },
	[CONFIG_SENSOR_AX] = { "AccelX", CONFIG_Q_ACCEL, -20.0, 20.0, true },
	[CONFIG_SENSOR_AY] = { "AccelY", CONFIG_Q_ACCEL, -20.0, 20.0, true },
	[CONFIG_SENSOR_BRAKE_PRESSURE] = { "BrakePressure", CONFIG_Q_PRESSURE, -10.0e5, 350.0e5, false },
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
	[CONFIG_EST_FY_FL] = { "Fy11", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_FR] = { "Fy12", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_RL] = { "Fy21", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_RR] = { "Fy22", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_SD_FL] = { "FySD11", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_SD_FR] = { "FySD12", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_SD_RL] = { "FySD21", CONFIG_Q_FORCE },
	[CONFIG_EST_FY_SD_RR] = { "FySD22", CONFIG_Q_FORCE },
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

const char *config_sensor_name(enum config_sensor in)
{
	return in >= 0 && in < CONFIG_SENSOR_X_MAX ? input_info[in].name : "(invalid)";
}

const char *config_estimate_name(enum config_estimate e)
{
	return e >= 0 && e < CONFIG_EST_X_MAX ? estimate_info[e].key : "(invalid)";
}

enum config_quantity config_sensor_quantity(enum config_sensor in)
{
	return in >= 0 && in < CONFIG_SENSOR_X_MAX ? input_info[in].q : CONFIG_Q_INVALID;
}

enum config_quantity config_estimate_quantity(enum config_estimate e)
{
	return e >= 0 && e < CONFIG_EST_X_MAX ? estimate_info[e].q : CONFIG_Q_INVALID;
}

void config_channel_defaults(struct config_channel *ch, enum config_sensor in)
{
	memset(ch, 0, sizeof(*ch));
	ch->sign_negative = 1;
	ch->qualifier_bad = 1;
	ch->scale = 1.0;
	ch->offset = 0.0;
	ch->min = input_info[in].min;
	ch->max = input_info[in].max;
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

/* --- [Message], the inputs, [Output] ---------------------------------------------- */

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

int config_read_message(struct reader *r, const struct ini_section *s, struct config_message *m)
{
	const char *sec = s->name;
	const char *name = s->name + strlen(MSG_PREFIX);
	const struct ini_entry *e;
	unsigned long v;
	bool set, counter_set = false;
	int k;

	memset(m, 0, sizeof(*m));
	config_where_section(&m->where, s);
	if (strlen(name) >= sizeof(m->name) || !config_is_dbc_name(name))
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
		k = config_parse_int_list(r, e, false, 0, 0xFF, ids, CONFIG_DATA_ID_MAX, &n);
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
	k = config_opt_uint(r, sec, "MaxCounterDelta", 1, 14, &v, &set);
	if (k < 0)
		return k;
	if (set)
		m->max_counter_delta = (uint8_t)v;
	k = config_get_timespan(r, sec, "Timeout", 1000, &m->timeout_us);
	if (k < 0 && k != -ENOENT)
		return k;
	k = config_opt_uint(r, sec, "RecoveryFrames", 1, 1000, &v, &set);
	if (k < 0)
		return k;
	if (set)
		m->recovery_frames = (uint32_t)v;
	return 0;
}

/* Message=, Signal= and the keys of the signals beside it. */
static int channel_names(struct reader *r, const char *sec, struct config_channel *ch)
{
	const struct ini_entry *e;
	unsigned long v;
	bool set;
	int k;

	k = config_get_name(r, sec, "Message", ch->message, sizeof(ch->message), &ch->message_where);
	if (k == -ENOENT)
		return config_error_at(r->c, &ch->where, r->err, "missing key 'Message'");
	if (k < 0)
		return k;
	k = config_get_name(r, sec, "Signal", ch->signal, sizeof(ch->signal), &ch->signal_where);
	if (k == -ENOENT)
		return config_error_at(r->c, &ch->where, r->err, "missing key 'Signal'");
	if (k < 0)
		return k;
	k = config_get_name(r, sec, "AddSignal", ch->add_signal, sizeof(ch->add_signal), &ch->add_where);
	if (k < 0 && k != -ENOENT)
		return k;
	k = config_get_name(r, sec, "SignSignal", ch->sign_signal, sizeof(ch->sign_signal),
			    &ch->sign_where);
	if (k < 0 && k != -ENOENT)
		return k;
	e = ini_get(r->ini, sec, "SignNegative");
	if (e && !ch->sign_signal[0])
		return ini_entry_error(r->ini, e, r->err, "SignNegative= without SignSignal=");
	k = config_opt_uint(r, sec, "SignNegative", 0, 1, &v, &set);
	if (k < 0)
		return k;
	if (set)
		ch->sign_negative = (uint8_t)v;
	k = config_get_name(r, sec, "Qualifier", ch->qualifier, sizeof(ch->qualifier),
			    &ch->qualifier_where);
	if (k < 0 && k != -ENOENT)
		return k;
	e = ini_get(r->ini, sec, "QualifierBad");
	if (e && !ch->qualifier[0])
		return ini_entry_error(r->ini, e, r->err, "QualifierBad= without Qualifier=");
	k = config_opt_uint(r, sec, "QualifierBad", 0, 0xFFFFFFFFul, &v, &set);
	if (k < 0)
		return k;
	if (set)
		ch->qualifier_bad = v;
	return 0;
}

/* Unit= or Scale=/Offset=, and Invert=. */
static int channel_conversion(struct reader *r, const char *sec, enum config_sensor in,
			      struct config_channel *ch)
{
	const struct ini_entry *eu, *es, *eo;
	int k;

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
					       eu->value, sec, config_quantity_units(input_info[in].q));
		memcpy(ch->unit, eu->value, strlen(eu->value) + 1);
		config_where_set(&ch->unit_where, eu);
	} else if (es || eo) {
		ch->scale_set = true;
		config_where_set(&ch->unit_where, es ? es : eo);
	}
	k = config_opt_double(r, sec, "Scale", -1e12, 1e12, &ch->scale);
	if (k < 0)
		return k;
	if (es && ch->scale == 0.0)
		return ini_entry_error(r->ini, es, r->err, "a scale of 0 would erase the signal");
	k = config_opt_double(r, sec, "Offset", -1e12, 1e12, &ch->offset);
	if (k < 0)
		return k;
	k = config_opt_bool(r, sec, "Invert", &ch->invert);
	if (k < 0)
		return k;
	return 0;
}

/* NotAvailable=, Min=, Max=, and the [Message] section of Message=. */
static int channel_range(struct reader *r, const char *sec, struct config_channel *ch)
{
	const struct ini_entry *e;
	int k;

	e = ini_get(r->ini, sec, "NotAvailable");
	if (e) {
		k = config_parse_int_list(r, e, true, INT64_MIN + 1, INT64_MAX, ch->na_raw,
					  CONFIG_NA_MAX, &ch->n_na);
		if (k < 0)
			return k;
	}
	k = config_opt_double(r, sec, "Min", -1e12, 1e12, &ch->min);
	if (k < 0)
		return k;
	k = config_opt_double(r, sec, "Max", -1e12, 1e12, &ch->max);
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

int config_read_channel(struct reader *r, enum config_sensor in)
{
	struct config_channel *ch = &r->c->channels[in];
	const char *sec = input_info[in].name;
	const struct ini_section *s;
	int k;

	for (s = ini_section_next(r->ini, NULL); s; s = ini_section_next(r->ini, s))
		if (strcmp(s->name, sec) == 0)
			break;
	if (!s) {
		if (!input_info[in].required)
			return 0;
		config_err_at(r->err, r->c->path, 0,
			      "missing section [%s]: every estimator input but BrakePressure must be mapped",
			      sec);
		return -EINVAL;
	}
	ch->mapped = true;
	config_where_section(&ch->where, s);

	k = channel_names(r, sec, ch);
	if (k < 0)
		return k;
	k = channel_conversion(r, sec, in, ch);
	if (k < 0)
		return k;
	return channel_range(r, sec, ch);
}

int config_read_output(struct reader *r, const struct ini_section *s, struct config_output *o)
{
	const char *sec = s->name;
	const char *name = s->name + strlen(OUT_PREFIX);
	unsigned long v;
	int k, i, n = 0;

	memset(o, 0, sizeof(*o));
	config_where_section(&o->where, s);
	if (strlen(name) >= sizeof(o->name) || !config_is_dbc_name(name))
		return config_error_at(r->c, &o->where, r->err,
				       "'%s' is not a DBC message name (letters, digits, '_')", name);
	snprintf(o->name, sizeof(o->name), "%s", name);
	o->e2e = E2E_PROFILE_2;
	k = get_e2e(r, sec, true, &o->e2e);
	if (k < 0)
		return k;
	k = config_opt_uint(r, sec, "DataID", 0, 0xFF, &v, &o->data_id_set);
	if (k < 0)
		return k;
	if (o->data_id_set) {
		if (o->e2e != E2E_PROFILE_2)
			return ini_entry_error(r->ini, ini_get(r->ini, sec, "DataID"), r->err,
					       "E2E=none has no data ID");
		o->data_id = (uint8_t)v;
	}
	for (i = 0; i < CONFIG_EST_X_MAX; i++) {
		k = config_get_name(r, sec, estimate_info[i].key, o->signal[i], sizeof(o->signal[i]),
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
