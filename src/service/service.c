/* gripd's service layer: frames in, supervision and inputs, observer steps, estimate frames out. */
#include "gripd/service.h"

#include <errno.h>
#include <linux/can/error.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gripd/codec.h"
#include "gripd/dbc.h"
#include "gripd/dbcuse.h"
#include "gripd/e2e.h"

/* The inputs without which no estimate is trusted (all but brake pressure). */
static bool input_required(enum config_sensor in)
{
	return in != CONFIG_SENSOR_BRAKE_PRESSURE;
}

static const struct dbc_message *find_message(const struct dbc *db, const char *name)
{
	return dbc_find_message_by_name(db, name);
}

static int init_messages(struct service *s, const struct gripd_config *c, const struct dbc *db,
			 struct diag *err)
{
	int i, k;

	for (i = 0; i < c->n_messages; i++) {
		const struct config_message *cm = &c->messages[i];
		const struct dbc_message *dm = find_message(db, cm->name);
		struct service_msg *m = &s->msgs[i];
		int64_t timeout_us = cm->timeout_us;
		uint32_t recovery = cm->recovery_frames ? cm->recovery_frames : c->recovery_frames;

		if (!dm)
			return config_error_at(c, &cm->where, err, "the input DBC %s has no message %s",
					       c->dbc_input, cm->name);
		if (timeout_us == 0) {
			if (dm->cycle_time_ms <= 0)
				return config_error_at(c, &cm->where, err,
						       "no Timeout= and the DBC gives %s no GenMsgCycleTime",
						       cm->name);
			timeout_us = (int64_t)c->timeout_cycles * dm->cycle_time_ms * 1000;
		}
		snprintf(m->name, sizeof(m->name), "%s", cm->name);
		k = supervise_init(&m->sup, cm, dm->id, dm->extended, dm->fd, dm->length, timeout_us,
				   recovery);
		if (k < 0)
			return config_error_at(c, &cm->where, err,
					       "E2E=%s does not fit message %s (%u bytes%s)",
					       e2e_profile_name(cm->e2e), cm->name, (unsigned)dm->length,
					       dm->extended ? ", extended id" : "");
		m->trigger = strcmp(cm->name, c->trigger) == 0;
		if (m->trigger)
			s->trigger = i;
		s->watch_ids[i] = dm->id | (dm->extended ? SERVICE_WATCH_EXTENDED : 0u);
	}
	s->n_msgs = c->n_messages;
	s->n_watch = c->n_messages;
	return 0;
}

static int init_channels(struct service *s, const struct gripd_config *c, const struct dbc *db,
			 struct diag *err)
{
	int i, j, k;

	for (i = 0; i < CONFIG_SENSOR_X_MAX; i++) {
		const struct config_channel *cc = &c->channels[i];
		const struct dbc_message *dm;
		struct service_msg *m;

		s->msg_of_channel[i] = -1;
		if (!cc->mapped)
			continue;
		for (j = 0; j < s->n_msgs; j++)
			if (strcmp(s->msgs[j].name, cc->message) == 0)
				break;
		if (j == s->n_msgs)
			return config_error_at(c, &cc->message_where, err,
					       "no [Message %s] section", cc->message);
		dm = find_message(db, cc->message);
		k = sensor_init(&s->channels[i], c, (enum config_sensor)i, db,
				(uint32_t)(dm - db->messages), err);
		if (k < 0)
			return k;
		m = &s->msgs[j];
		s->msg_of_channel[i] = j;
		m->channels[m->n_channels++] = i;
	}
	return 0;
}

/* The physical range (in the DBC's units) an integer signal's field can
 * carry, narrowed to the DBC's own [min|max] where that is a real range
 * (min < max). Float signals: 0 (no limit worth checking). */
static int field_range(const struct dbc_signal *sig, double *ret_lo, double *ret_hi)
{
	double lo, hi, t;

	if (sig->value_type != DBC_VALUE_INTEGER)
		return 0;
	if (sig->is_signed) {
		lo = -ldexp(1.0, sig->length - 1) * sig->factor + sig->offset;
		hi = (ldexp(1.0, sig->length - 1) - 1.0) * sig->factor + sig->offset;
	} else {
		lo = sig->offset;
		hi = (ldexp(1.0, sig->length) - 1.0) * sig->factor + sig->offset;
	}
	if (lo > hi) {
		t = lo;
		lo = hi;
		hi = t;
	}
	if (sig->minimum < sig->maximum) {
		lo = sig->minimum > lo ? sig->minimum : lo;
		hi = sig->maximum < hi ? sig->maximum : hi;
	}
	*ret_lo = lo;
	*ret_hi = hi;
	return 1;
}

/* The state behind estimate e, or -1 (an sd, NIS, a status bit, a learned zero). */
static int estimate_state(int e)
{
	switch (e) {
	case CONFIG_EST_BETA: return OBS_ST_BETA;
	case CONFIG_EST_MU: return OBS_ST_MU;
	case CONFIG_EST_FY_FL: return OBS_ST_FY_FL;
	case CONFIG_EST_FY_FR: return OBS_ST_FY_FR;
	case CONFIG_EST_FY_RL: return OBS_ST_FY_RL;
	case CONFIG_EST_FY_RR: return OBS_ST_FY_RR;
	case CONFIG_EST_VG: return OBS_ST_VG;
	case CONFIG_EST_YAW_RATE: return OBS_ST_YAW_RATE;
	case CONFIG_EST_C_FRONT: return OBS_ST_C_FRONT;
	case CONFIG_EST_C_REAR: return OBS_ST_C_REAR;
	default: return -1;
	}
}

/*
 * Can the field of estimate e carry every value the configured filter can
 * give it? A state estimate's range is the observer's own bound of that
 * state (observer_init sets them from the configuration: mu MuMin=..MuMax=,
 * the stiffness scales StiffnessScaleMin=..StiffnessScaleMax=, each force a
 * multiple of its wheel's static load from [Vehicle], beta, Vg, the yaw
 * rate); mu's sd and the friction in use must reach MuMax= too. Other sds
 * larger than their field are sent as its maximum (documented), NIS
 * likewise, and the learned zeros' bounds are the core's, which gripd.dbc
 * covers. Run after observer_init.
 */
static int check_range(const struct service *s, const struct gripd_config *c,
		       const struct config_output *co, int e, const struct dbc_signal *sig,
		       double scale, double offset, struct diag *err)
{
	static const char *const mu_keys[2] = { "MuMin", "MuMax" };
	static const char *const c_keys[2] = { "StiffnessScaleMin", "StiffnessScaleMax" };
	const struct observer *obs = &s->obs;
	const char *const *keys = NULL;
	const struct config_where *where = NULL;
	const char *unit = dbc_text(s->out_dbc, sig->unit);
	double lo, hi, need[2], t;
	int st = estimate_state(e), side;
	char what[128];

	if (e == CONFIG_EST_MU_SD || e == CONFIG_EST_MU_USED) {
		need[0] = 0.0;
		need[1] = (double)c->tuning.mu_max;
	} else if (st >= 0 && st < obs->nx && obs->ukf.has_bounds) {
		need[0] = (double)(obs->ukf.x_min[st] * obs->scale[st]);
		need[1] = (double)(obs->ukf.x_max[st] * obs->scale[st]);
	} else {
		return 0;
	}
	if (e == CONFIG_EST_MU || e == CONFIG_EST_MU_SD || e == CONFIG_EST_MU_USED) {
		keys = mu_keys;
		where = c->mu_where;
	} else if (e == CONFIG_EST_C_FRONT || e == CONFIG_EST_C_REAR) {
		keys = c_keys;
		where = c->c_scale_where;
	}
	if (!field_range(sig, &lo, &hi))
		return 0;
	/* the SI bounds in the signal's own unit */
	need[0] = (need[0] - offset) / scale;
	need[1] = (need[1] - offset) / scale;
	if (need[0] > need[1]) {
		t = need[0];
		need[0] = need[1];
		need[1] = t;
	}
	t = 1e-9 * (fabs(need[0]) + fabs(need[1]) + 1.0);
	if (lo <= need[0] + t && hi >= need[1] - t)
		return 0;
	side = hi < need[1] - t ? 1 : 0;
	if (keys && !(side == 0 && e != CONFIG_EST_MU && keys == mu_keys)) {
		char line[32];

		if (where[side].line)
			snprintf(line, sizeof(line), "line %u", (unsigned)where[side].line);
		else
			snprintf(line, sizeof(line), "the default");
		snprintf(what, sizeof(what), "%s=%g ([Tuning], %s)", keys[side], need[side], line);
	} else {
		snprintf(what, sizeof(what), "%g..%g%s%s, the filter's range%s", need[0], need[1],
			 unit[0] ? " " : "", unit,
			 e >= CONFIG_EST_FY_FL && e <= CONFIG_EST_FY_RR ?
				 " from the wheel's static load ([Vehicle])" : "");
		keys = NULL;
	}
	return config_error_at(c, &co->signal_where[e], err,
			       "signal %s of the output DBC carries %g..%g%s%s, which does not cover "
			       "%s: widen the signal%s%s%s",
			       sig->name, lo, hi, unit[0] ? " " : "", unit, what,
			       keys ? " or change " : "", keys ? keys[side] : "", keys ? "=" : "");
}

/* Every output signal against the configured filter's ranges (check_range). */
static int check_ranges(const struct service *s, const struct gripd_config *c,
			struct diag *err)
{
	int i, e;

	for (i = 0; i < s->n_outputs; i++)
		for (e = 0; e < CONFIG_EST_X_MAX; e++)
			if (s->outputs[i].sig[e] &&
			    check_range(s, c, &c->outputs[i], e, s->outputs[i].sig[e],
					s->outputs[i].si_scale[e], s->outputs[i].si_offset[e], err) < 0)
				return -EINVAL;
	return 0;
}

/* The status bit each status estimate carries. */
static const uint32_t status_bit[CONFIG_EST_X_MAX - CONFIG_EST_VALID] = {
	[CONFIG_EST_VALID - CONFIG_EST_VALID] = SERVICE_STATUS_VALID,
	[CONFIG_EST_MU_OBSERVABLE - CONFIG_EST_VALID] = SERVICE_STATUS_MU_OBSERVABLE,
	[CONFIG_EST_INPUT_DEGRADED - CONFIG_EST_VALID] = SERVICE_STATUS_INPUT_DEGRADED,
	[CONFIG_EST_FILTER_RESET - CONFIG_EST_VALID] = SERVICE_STATUS_FILTER_RESET,
	[CONFIG_EST_MU_GATED - CONFIG_EST_VALID] = SERVICE_STATUS_MU_GATED,
	[CONFIG_EST_LEARNING - CONFIG_EST_VALID] = SERVICE_STATUS_LEARNING,
	[CONFIG_EST_IMPL_YAW_WHEELS - CONFIG_EST_VALID] = SERVICE_STATUS_IMPL_YAW_WHEELS,
	[CONFIG_EST_IMPL_YAW_AY - CONFIG_EST_VALID] = SERVICE_STATUS_IMPL_YAW_AY,
	[CONFIG_EST_IMPL_WHEELS - CONFIG_EST_VALID] = SERVICE_STATUS_IMPL_WHEELS,
	[CONFIG_EST_IMPL_STEER - CONFIG_EST_VALID] = SERVICE_STATUS_IMPL_STEER,
	[CONFIG_EST_OUT_OF_BOUNDS - CONFIG_EST_VALID] = SERVICE_STATUS_OUT_OF_BOUNDS,
	[CONFIG_EST_INCONSISTENT - CONFIG_EST_VALID] = SERVICE_STATUS_INCONSISTENT,
};
_Static_assert(SERVICE_STATUS_INCONSISTENT == 1u << (SERVICE_STATUS_BITS - 1), "SERVICE_STATUS_BITS counts them");
#define STATUS_HALF (SERVICE_STATUS_BITS / 2) /* status bits per status_word table */

/* A status bit's field takes one of two values, 0 or 1, the same in every
 * frame of a set: each encoded here once, as emit would, into its word
 * bits, and OR'ed into the output's table of the six status bits it lies
 * among (status_word). A frame's status fields are then two lookups,
 * which gives what encoding them in turn gives when no two fields share a
 * bit (the order, which decides a shared bit, does not matter then) and
 * none saturates.
 * outcheck.c refuses both at start-up, so status_or is set wherever the
 * frame is a word; should either happen all the same, emit encodes the
 * status fields as the values. */
static void status_fields_init(struct service_output *o)
{
	uint64_t seen = 0;
	int c, b;

	o->status_or = o->word;
	for (c = 0; c < o->n_carried && o->status_or; c++) {
		if (o->field[c].word_mask & seen)
			o->status_or = false;
		seen |= o->field[c].word_mask;
	}
	memset(o->status_word, 0, sizeof(o->status_word));
	for (c = o->n_values; c < o->n_carried && o->status_or; c++) {
		int e = o->carried[c], k = 0;
		uint64_t bits[2];
		unsigned v, half;

		for (b = 0; b < 2; b++) {
			double phys = ((double)b - o->si_offset[e]) / o->si_scale[e];

			bits[b] = 0;
			if (codec_field_encode_word(&o->field[c], phys, &bits[b]) != 0)
				o->status_or = false;
		}
		while (!(status_bit[e - CONFIG_EST_VALID] >> k & 1u))
			k++;
		half = (unsigned)k / STATUS_HALF;
		for (v = 0; v < 1u << STATUS_HALF; v++)
			o->status_word[half][v] |= bits[v >> (k % STATUS_HALF) & 1u];
	}
}

static int init_outputs(struct service *s, const struct gripd_config *c, const struct dbc *db,
			struct diag *err)
{
	int i, e;

	for (i = 0; i < c->n_outputs; i++) {
		const struct config_output *co = &c->outputs[i];
		const struct dbc_message *dm = find_message(db, co->name);
		struct service_output *o = &s->outputs[i];

		if (!dm)
			return config_error_at(c, &co->where, err, "the output DBC %s has no message %s",
					       c->dbc_output, co->name);
		snprintf(o->name, sizeof(o->name), "%s", co->name);
		o->id = dm->id;
		o->extended = dm->extended;
		o->fd = dm->fd;
		o->length = dm->length;
		o->e2e = co->e2e;
		o->data_id = co->data_id_set ? co->data_id : (uint8_t)(dm->id & 0xFFu);
		if (o->e2e == E2E_PROFILE_2) {
			struct e2e_p2_config *p = &o->p2;

			e2e_p2_config_single(p, o->data_id, o->length);
			if (e2e_p2_validate(p) < 0)
				return config_error_at(c, &co->where, err,
						       "profile 2 does not fit message %s (%u bytes)",
						       co->name, (unsigned)dm->length);
		}
		o->word = true;
		for (e = 0; e < CONFIG_EST_X_MAX; e++) {
			const struct dbc_signal *sig;
			enum config_quantity q = config_estimate_quantity((enum config_estimate)e);
			const char *unit;

			if (!co->signal[e][0])
				continue;
			sig = dbc_find_signal(db, dm, co->signal[e]);
			if (!sig)
				return config_error_at(c, &co->signal_where[e], err,
						       "message %s of the output DBC has no signal %s",
						       co->name, co->signal[e]);
			if (sig->mux_kind != DBC_MUX_NONE)
				return config_error_at(c, &co->signal_where[e], err,
						       "signal %s is multiplexed; estimates go in plain signals",
						       co->signal[e]);
			unit = dbc_text(db, sig->unit);
			if (e >= CONFIG_EST_VALID) {
				if (sig->length != 1)
					return config_error_at(c, &co->signal_where[e], err,
							       "status signal %s has %u bits; expected 1",
							       co->signal[e], (unsigned)sig->length);
				o->si_scale[e] = 1.0;
				o->si_offset[e] = 0.0;
			} else if (config_unit(q, unit, &o->si_scale[e], &o->si_offset[e]) < 0) {
				return config_error_at(c, &co->signal_where[e], err,
						       "signal %s has unit '%s', which gripd cannot convert %s to",
						       co->signal[e], unit,
						       config_estimate_name((enum config_estimate)e));
			}
			o->sig[e] = sig;
			codec_field_init(&o->field[o->n_carried], db, sig);
			o->word = o->word && o->field[o->n_carried].word;
			if (e < CONFIG_EST_VALID)
				o->n_values = o->n_carried + 1;
			o->carried[o->n_carried++] = (uint8_t)e;
		}
		status_fields_init(o);
	}
	s->n_outputs = c->n_outputs;
	return 0;
}

/* Plausibility and consistency (plaus.c, consist.c): their configuration
 * was range-checked key by key; what is left is the combination. */
static int monitors_init(struct service *s, const struct gripd_config *c, struct diag *err)
{
	struct diag bad = { .msg = "bad value of Track" }; /* plaus_init's refusal: the vehicle */
	struct config_where w = { 0 };
	const struct vehicle_params *v = &c->vehicle;
	struct plaus_vehicle pv = {
		.track_m = (double)v->track_m, .l1_m = (double)v->l1_m, .l2_m = (double)v->l2_m,
		.mass_kg = (double)v->mass_kg, .steering_ratio = (double)v->steering_ratio,
		.c_front_npr = (double)v->c_front_npr, .c_rear_npr = (double)v->c_rear_npr,
	};

	if (plaus_config_validate(&c->plaus, &bad) < 0 || plaus_init(&s->plaus, &c->plaus, &pv) < 0) {
		snprintf(w.section, sizeof(w.section), "Plausibility");
		return config_error_at(c, &w, err, "%s", bad.msg);
	}
	if (consist_init(&s->consist, &c->consist) < 0) {
		snprintf(bad.msg, sizeof(bad.msg), "bad value of ?");
		consist_config_validate(&c->consist, &bad);
		snprintf(w.section, sizeof(w.section), "Consistency");
		return config_error_at(c, &w, err, "%s", bad.msg);
	}
	return 0;
}

int service_init(struct service *s, const struct gripd_config *c, const struct dbc *in_dbc,
		 const struct dbc *out_dbc, struct diag *err)
{
	const struct service_msg *trig;
	const struct dbc_message *dm;
	const char *field = NULL;
	int k;

	memset(s, 0, sizeof(*s));
	s->out_dbc = out_dbc;
	s->trigger = -1;
	k = init_messages(s, c, in_dbc, err);
	if (k < 0)
		return k;
	if (s->trigger < 0)
		return config_error_at(c, &c->trigger_where, err, "no [Message %s] section", c->trigger);
	k = init_channels(s, c, in_dbc, err);
	if (k < 0)
		return k;
	k = init_outputs(s, c, out_dbc, err);
	if (k < 0)
		return k;
	k = dbcuse_check(s, c, in_dbc, out_dbc, err); /* flaws, units, frame layout */
	if (k < 0)
		return k;
	if (observer_init(&s->obs, &c->vehicle, &c->tuning, &field) < 0) {
		struct config_where w = { 0 };

		snprintf(w.section, sizeof(w.section), "Vehicle/Tuning");
		return config_error_at(c, &w, err, "the observer refuses field %s", field ? field : "?");
	}
	k = check_ranges(s, c, err);
	if (k < 0)
		return k;
	k = monitors_init(s, c, err);
	if (k < 0)
		return k;

	/* The trigger's cycle: from the DBC, else its timeout over TimeoutCycles. */
	trig = &s->msgs[s->trigger];
	dm = find_message(in_dbc, trig->name);
	if (dm && dm->cycle_time_ms > 0)
		s->heartbeat_us = (int64_t)dm->cycle_time_ms * 1000;
	else
		s->heartbeat_us = trig->sup.timeout_us / (int64_t)(c->timeout_cycles ? c->timeout_cycles : 1);
	if (s->heartbeat_us <= 0)
		s->heartbeat_us = 10000;
	s->settle_us = c->settle_us;
	s->max_step_us = c->max_step_us ? c->max_step_us : trig->sup.timeout_us;
	s->lost = true;
	s->reset_pending = true;
	s->next_heartbeat_us = INT64_MAX;
	s->now_us = INT64_MIN;
	s->clock_slack_us = INT64_MAX;
	for (k = 0; k < s->n_msgs; k++)
		if (s->msgs[k].sup.timeout_us < s->clock_slack_us)
			s->clock_slack_us = s->msgs[k].sup.timeout_us;
	s->last = s->obs.last;
	return 0;
}

/* --- run time --------------------------------------------------------------------- */

/* The index in s->msgs of the supervised message frame f belongs to (same
 * id, same standard/extended kind), or -1 if none. */
static int find_msg(const struct service *s, const struct canframe *f)
{
	bool extended = (f->flags & CANFRAME_EXTENDED) != 0;
	int i;

	for (i = 0; i < s->n_msgs; i++)
		if (s->msgs[i].sup.id == f->id && s->msgs[i].sup.extended == extended)
			return i;
	return -1;
}

/* Timeout transitions of every message; a timed-out message interrupts its channels. */
static void poll_all(struct service *s, int64_t t_us)
{
	int i, j;

	for (i = 0; i < s->n_msgs; i++) {
		struct service_msg *m = &s->msgs[i];

		if (!supervise_poll(&m->sup, t_us))
			for (j = 0; j < m->n_channels; j++)
				sensor_interrupt(&s->channels[m->channels[j]]);
	}
}

static int64_t channel_timeout(const struct service *s, int in)
{
	return s->msgs[s->msg_of_channel[in]].sup.timeout_us;
}

static uint32_t channel_recovery(const struct service *s, int in)
{
	return s->msgs[s->msg_of_channel[in]].sup.recovery_frames;
}

struct health {
	bool required_usable;  /* every required input has a value younger than its timeout */
	bool required_fresh;   /* ... and has recovered, and its message is healthy */
	bool degraded;         /* some mapped input or message is not fresh */
};

static struct health assess(const struct service *s, int64_t t_us)
{
	struct health h = { true, true, false };
	int i;

	for (i = 0; i < CONFIG_SENSOR_X_MAX; i++) {
		const struct sensor_channel *ch = &s->channels[i];
		int mi = s->msg_of_channel[i];
		bool usable, fresh;

		if (mi < 0)
			continue;
		usable = sensor_usable(ch, t_us, channel_timeout(s, i));
		fresh = usable && sensor_fresh(ch, t_us, channel_timeout(s, i), channel_recovery(s, i)) &&
			supervise_healthy(&s->msgs[mi].sup, t_us);
		if (!fresh)
			h.degraded = true;
		if (input_required((enum config_sensor)i)) {
			h.required_usable = h.required_usable && usable;
			h.required_fresh = h.required_fresh && fresh;
		}
	}
	return h;
}

/* Every estimate in SI units (status bits 0 or 1), once per set: the
 * frames carry some of them several times. */
_Static_assert(CONFIG_EST_X_MAX == CONFIG_EST_INCONSISTENT + 1, "estimates_si sets every estimate");
static void estimates_si(const struct observer_output *est, const struct observer_learned *l,
			 uint32_t status, double *ret)
{
	int e;

	ret[CONFIG_EST_BETA] = (double)est->beta_rad;
	ret[CONFIG_EST_BETA_SD] = (double)est->beta_sd_rad;
	ret[CONFIG_EST_MU] = (double)est->mu;
	ret[CONFIG_EST_MU_SD] = (double)est->mu_sd;
	ret[CONFIG_EST_NIS] = (double)est->nis;
	ret[CONFIG_EST_FY_FL] = (double)est->fy_n[VEHICLE_WHEEL_FL];
	ret[CONFIG_EST_FY_FR] = (double)est->fy_n[VEHICLE_WHEEL_FR];
	ret[CONFIG_EST_FY_RL] = (double)est->fy_n[VEHICLE_WHEEL_RL];
	ret[CONFIG_EST_FY_RR] = (double)est->fy_n[VEHICLE_WHEEL_RR];
	ret[CONFIG_EST_FY_SD_FL] = (double)est->fy_sd_n[VEHICLE_WHEEL_FL];
	ret[CONFIG_EST_FY_SD_FR] = (double)est->fy_sd_n[VEHICLE_WHEEL_FR];
	ret[CONFIG_EST_FY_SD_RL] = (double)est->fy_sd_n[VEHICLE_WHEEL_RL];
	ret[CONFIG_EST_FY_SD_RR] = (double)est->fy_sd_n[VEHICLE_WHEEL_RR];
	ret[CONFIG_EST_VG] = (double)est->vg_mps;
	ret[CONFIG_EST_YAW_RATE] = (double)est->yaw_rate_rps;
	ret[CONFIG_EST_MU_USED] = (double)est->mu_used;
	ret[CONFIG_EST_C_FRONT] = (double)est->c_front;
	ret[CONFIG_EST_C_FRONT_SD] = (double)est->c_front_sd;
	ret[CONFIG_EST_C_REAR] = (double)est->c_rear;
	ret[CONFIG_EST_C_REAR_SD] = (double)est->c_rear_sd;
	ret[CONFIG_EST_YAW_RATE_ZERO] = (double)l->value[OBS_LEARN_YAW_ZERO];
	ret[CONFIG_EST_STEER_ZERO] = (double)l->value[OBS_LEARN_STEER_ZERO];
	ret[CONFIG_EST_AY_ZERO] = (double)l->value[OBS_LEARN_AY_ZERO];
	ret[CONFIG_EST_AY_GAIN] = (double)l->value[OBS_LEARN_AY_GAIN];
	for (e = CONFIG_EST_VALID; e < CONFIG_EST_X_MAX; e++)
		ret[e] = (status & status_bit[e - CONFIG_EST_VALID]) ? 1.0 : 0.0;
}

/* What encoding frame i (outputs[i]) did: the counters, and the first
 * clamp of each estimate since service_init. sat / failed: bit c for
 * carried[c]. */
static void count_encoded(struct service *s, struct service_output *o, uint64_t sat, uint64_t failed,
			  uint64_t *ret_first)
{
	int c;

	for (c = 0; c < o->n_carried; c++) {
		int e = o->carried[c];

		if (sat >> c & 1u) {
			s->n.encode_saturated++;
			if (o->saturated[e]++ == 0)
				*ret_first |= UINT64_C(1) << e;
		} else if (failed >> c & 1u) {
			s->n.encode_failed++;
		}
	}
}

/* The estimate frames for est with status bits status, stamped t_us. */
static void emit(struct service *s, const struct observer_output *est, uint32_t status,
		 int64_t t_us, bool have_learned, struct service_out *ret)
{
	double si[CONFIG_EST_X_MAX], phys[CONFIG_EST_X_MAX];
	uint64_t sat, failed;
	int i, c, n_enc;

	/* The sensor zeros as learned so far (a held frame too: they move
	 * slowly); have_learned: the step put them in ret->learned already. */
	if (!have_learned)
		observer_learned_get(&s->obs, &ret->learned);
	estimates_si(est, &ret->learned, status, si);
	for (i = 0; i < s->n_outputs && ret->n < SERVICE_OUT_MAX; i++) {
		struct service_output *o = &s->outputs[i];
		struct canframe *f = &ret->frames[ret->n];

		memset(f, 0, sizeof(*f));
		ret->first_saturated[ret->n] = 0;
		f->time_us = t_us > 0 ? (uint64_t)t_us : 0u;
		f->id = o->id;
		f->flags = (uint8_t)((o->extended ? CANFRAME_EXTENDED : 0u) | (o->fd ? CANFRAME_FD : 0u));
		f->len = o->length;
		/* the values; the status bits too unless taken as encoded at start-up */
		n_enc = o->status_or ? o->n_values : o->n_carried;
		for (c = 0; c < n_enc; c++) {
			int e = o->carried[c];

			phys[c] = (si[e] - o->si_offset[e]) / o->si_scale[e];
		}
		sat = failed = 0;
		if (o->word) {
			/* a frame of up to 8 bytes: every signal into one word, its
			 * bytes stored once (the same bytes, codec.h) */
			uint64_t word = 0;

			if (codec_fields_encode_word(o->field, phys, (unsigned)n_enc, &word, &sat, &failed) < 0)
				failed = ~UINT64_C(0); /* not reached: init checked every field */
			if (o->status_or)
				word |= o->status_word[0][status & ((1u << STATUS_HALF) - 1u)] |
					o->status_word[1][status >> STATUS_HALF & ((1u << STATUS_HALF) - 1u)];
			codec_word_store(word, f->data, f->len);
		} else {
			for (c = 0; c < o->n_carried; c++) {
				int k = codec_field_encode(&o->field[c], phys[c], f->data, f->len);

				if (k == CODEC_SATURATED)
					sat |= UINT64_C(1) << c;
				else if (k < 0)
					failed |= UINT64_C(1) << c;
			}
		}
		if (sat | failed)
			count_encoded(s, o, sat, failed, &ret->first_saturated[ret->n]);
		if (o->e2e == E2E_PROFILE_2) {
			e2e_p2_protect(&o->p2, f->data, f->len, o->counter);
			o->counter = (uint8_t)((o->counter + 1u) & 0x0Fu);
		}
		ret->n++;
		s->n.frames_out++;
		if (status & SERVICE_STATUS_VALID)
			s->n.frames_out_valid++;
	}
	ret->status = status;
	ret->est = *est;
}

static void reset_filter(struct service *s, int64_t t_us)
{
	observer_reset(&s->obs);
	s->n.filter_resets++;
	s->reset_pending = true;
	s->reset_us = t_us;
	s->started = false;
}

static bool output_finite(const struct observer_output *o)
{
	int w;

	if (!isfinite((double)o->beta_rad) || !isfinite((double)o->mu) ||
	    !isfinite((double)o->vg_mps) || !isfinite((double)o->beta_sd_rad) ||
	    !isfinite((double)o->mu_sd))
		return false;
	for (w = 0; w < VEHICLE_WHEEL_N; w++)
		if (!isfinite((double)o->fy_n[w]) || !isfinite((double)o->fy_sd_n[w]))
			return false;
	return true;
}

static void fill_input(const struct service *s, int64_t t_us, int64_t dt_us,
		       struct observer_sample *in)
{
	static const int wheel_of[VEHICLE_WHEEL_N] = {
		[VEHICLE_WHEEL_FL] = CONFIG_SENSOR_WHEEL_SPEED_FL,
		[VEHICLE_WHEEL_FR] = CONFIG_SENSOR_WHEEL_SPEED_FR,
		[VEHICLE_WHEEL_RL] = CONFIG_SENSOR_WHEEL_SPEED_RL,
		[VEHICLE_WHEEL_RR] = CONFIG_SENSOR_WHEEL_SPEED_RR,
	};
	int w;

#define CH_VALUE(in) ((gd_real)s->channels[(in)].value)
#define CH_OK(in)                                                                            \
	((uint8_t)(s->msg_of_channel[(in)] >= 0 &&                                           \
		   sensor_usable(&s->channels[(in)], t_us, channel_timeout(s, (in)))))
	memset(in, 0, sizeof(*in));
	in->dt_s = (gd_real)((double)dt_us * 1e-6);
	in->steer_wheel_rad = CH_VALUE(CONFIG_SENSOR_STEERING_WHEEL_ANGLE);
	in->steer_valid = CH_OK(CONFIG_SENSOR_STEERING_WHEEL_ANGLE);
	for (w = 0; w < VEHICLE_WHEEL_N; w++) {
		in->wheel_mps[w] = CH_VALUE(wheel_of[w]);
		in->wheel_valid[w] = CH_OK(wheel_of[w]);
	}
	in->yaw_rate_rps = CH_VALUE(CONFIG_SENSOR_YAW_RATE);
	/* The measurements are used only when their latest sample was good (a
	 * held value would be fused twice); the model inputs may be held. */
	in->yaw_rate_valid = CH_OK(CONFIG_SENSOR_YAW_RATE) && s->channels[CONFIG_SENSOR_YAW_RATE].good_run > 0;
	in->ax_mps2 = CH_VALUE(CONFIG_SENSOR_AX);
	in->ax_valid = CH_OK(CONFIG_SENSOR_AX);
	in->ay_mps2 = CH_VALUE(CONFIG_SENSOR_AY);
	in->ay_valid = CH_OK(CONFIG_SENSOR_AY) && s->channels[CONFIG_SENSOR_AY].good_run > 0;
#undef CH_VALUE
#undef CH_OK
}

/* The plausibility checks and the consistency monitor on this step's
 * inputs and estimate: their status bits (each of which clears VALID). */
static uint32_t monitors_step(struct service *s, const struct observer_sample *in,
			      const struct observer_output *est, const struct observer_learned *l, bool est_ok,
			      int64_t t_us)
{
	static const uint32_t bit[PLAUS_X_MAX] = {
		[PLAUS_YAW_WHEELS] = SERVICE_STATUS_IMPL_YAW_WHEELS,
		[PLAUS_YAW_AY] = SERVICE_STATUS_IMPL_YAW_AY,
		[PLAUS_WHEELS] = SERVICE_STATUS_IMPL_WHEELS,
		[PLAUS_STEER_SIGN] = SERVICE_STATUS_IMPL_STEER,
		[PLAUS_BOUNDS] = SERVICE_STATUS_OUT_OF_BOUNDS,
		[PLAUS_STEER_YAW] = SERVICE_STATUS_IMPL_STEER,   /* the steering against the yaw rate */
		[PLAUS_STUCK] = SERVICE_STATUS_INPUT_DEGRADED,   /* a frozen input is a degraded one */
		[PLAUS_YAW_JOINT] = SERVICE_STATUS_IMPL_YAW_WHEELS, /* the yaw rate against all its witnesses */
	};
	struct plaus_input p;
	uint32_t tripped, status = 0;
	int i;

	p.steer_wheel_rad = (double)in->steer_wheel_rad;
	p.steer_ok = in->steer_valid;
	for (i = 0; i < VEHICLE_WHEEL_N; i++) {
		p.wheel_mps[i] = (double)in->wheel_mps[i];
		p.wheel_ok[i] = in->wheel_valid[i];
	}
	p.yaw_rate_rps = (double)in->yaw_rate_rps;
	p.yaw_ok = in->yaw_rate_valid;
	p.ax_mps2 = (double)in->ax_mps2;
	p.ax_ok = in->ax_valid;
	p.ay_mps2 = (double)in->ay_mps2;
	p.ay_ok = in->ay_valid;
	p.vg_mps = (double)est->vg_mps;
	p.beta_rad = (double)est->beta_rad;
	p.est_ok = est_ok;
	p.yaw_zero_rps = (double)l->value[OBS_LEARN_YAW_ZERO];
	p.yaw_zero_sd_rps = (double)l->sd[OBS_LEARN_YAW_ZERO];
	p.steer_zero_rad = (double)l->value[OBS_LEARN_STEER_ZERO];
	p.steer_zero_sd_rad = (double)l->sd[OBS_LEARN_STEER_ZERO];
	p.understeer = (double)l->value[OBS_LEARN_UNDERSTEER];
	p.understeer_sd = (double)l->sd[OBS_LEARN_UNDERSTEER];
	tripped = plaus_step(&s->plaus, &p, t_us);
	for (i = 0; i < PLAUS_X_MAX; i++)
		if (tripped & (1u << i))
			status |= bit[i];
	if (consist_step(&s->consist, (double)est->nis, est->nis_dof, t_us))
		status |= SERVICE_STATUS_INCONSISTENT;
	return status;
}

/* A good trigger frame arrived at t_us. */
static void step(struct service *s, int64_t t_us, struct service_out *ret)
{
	struct health h = assess(s, t_us);
	struct observer_sample in;
	struct observer_output est;
	uint32_t status = 0, monitors;
	int64_t dt_us;
	int k;

	if (s->ever_stepped && t_us <= s->last_step_us) {
		s->n.time_backwards++;
		return;
	}
	if (!h.required_usable)
		s->lost = true;
	if (s->lost) {
		if (!h.required_fresh) {
			/* Keep the consumers informed: the held estimate, not valid. */
			s->n.steps_skipped++;
			if (s->ever_stepped)
				emit(s, &s->last, SERVICE_STATUS_INPUT_DEGRADED, t_us, false, ret);
			return;
		}
		s->lost = false;
		reset_filter(s, t_us);
	}
	if (!s->started) {
		dt_us = s->heartbeat_us;
	} else {
		dt_us = t_us - s->last_step_us;
		if (dt_us > s->max_step_us) {
			reset_filter(s, t_us);
			dt_us = s->heartbeat_us;
		}
	}
	fill_input(s, t_us, dt_us, &in);
	k = observer_step(&s->obs, &in, &est);
	s->n.steps++;
	if (k < 0)
		s->n.steps_refused++;
	if (est.status & OBS_STATUS_FILTER_RESET)
		s->reset_us = t_us;
	if ((est.status & OBS_STATUS_FILTER_RESET) || s->reset_pending)
		status |= SERVICE_STATUS_FILTER_RESET;
	if (est.status & OBS_STATUS_MU_OBSERVABLE)
		status |= SERVICE_STATUS_MU_OBSERVABLE;
	if (est.status & OBS_STATUS_MU_GATED)
		status |= SERVICE_STATUS_MU_GATED;
	if (est.status & OBS_STATUS_LEARNING)
		status |= SERVICE_STATUS_LEARNING;
	if (h.degraded || (est.status & OBS_STATUS_INPUT_REJECTED))
		status |= SERVICE_STATUS_INPUT_DEGRADED;
	/* what was learned, once for the monitors and the frames (nothing
	 * between them touches the observer) */
	observer_learned_get(&s->obs, &ret->learned);
	monitors = monitors_step(s, &in, &est, &ret->learned,
				 k == 0 && (est.status & OBS_STATUS_UPDATED) &&
					 !(est.status & OBS_STATUS_LOW_SPEED),
				 t_us);
	status |= monitors;
	if (k == 0 && h.required_usable && t_us - s->reset_us >= s->settle_us &&
	    (est.status & OBS_STATUS_RUNNING) &&
	    !(est.status & (OBS_STATUS_LOW_SPEED | OBS_STATUS_STEP_REFUSED)) && output_finite(&est) &&
	    !monitors)
		status |= SERVICE_STATUS_VALID;
	s->reset_pending = false;
	s->started = true;
	s->ever_stepped = true;
	s->last_step_us = t_us;
	s->last = est;
	s->next_heartbeat_us = INT64_MAX;
	ret->stepped = true;
	emit(s, &est, status, t_us, true, ret);
}

static void out_clear(struct service_out *ret)
{
	ret->n = 0;
	ret->status = 0;
	ret->stepped = false;
}

/* The controller reported bus-off: it left the bus, frames were lost and none
 * arrive until it restarts. Nothing received before it counts towards
 * recovery, and the filter restarts from fresh inputs instead of predicting
 * across the gap, so no estimate is VALID until the inputs have recovered and
 * the filter has settled again. */
static void on_bus_off(struct service *s)
{
	int i, j;

	s->n.bus_off++;
	s->lost = true;
	for (i = 0; i < s->n_msgs; i++) {
		supervise_interrupt(&s->msgs[i].sup);
		for (j = 0; j < s->msgs[i].n_channels; j++)
			sensor_interrupt(&s->channels[s->msgs[i].channels[j]]);
	}
}

/* The time of any call: the latest one kept; a supervised message's frame
 * dated back beyond the slack restarts supervision and the filter on the new
 * clock (service.h). Other calls dated earlier (a timer, an error frame, an
 * unknown id) store no time: they change nothing. */
static void clock_advance(struct service *s, int64_t t_us, bool frame)
{
	int i, j;

	if (s->now_us == INT64_MIN || t_us >= s->now_us) {
		s->now_us = t_us;
		return;
	}
	if (!frame || (uint64_t)s->now_us - (uint64_t)t_us <= (uint64_t)s->clock_slack_us)
		return;
	s->n.clock_backwards++;
	s->lost = true;
	for (i = 0; i < s->n_msgs; i++) {
		supervise_clock_back(&s->msgs[i].sup);
		for (j = 0; j < s->msgs[i].n_channels; j++)
			sensor_interrupt(&s->channels[s->msgs[i].channels[j]]);
	}
	s->next_heartbeat_us = INT64_MAX;
	s->last_step_us = t_us - 1; /* a trigger frame at t_us is not "back in time" */
	s->now_us = t_us;
}

int service_on_frame(struct service *s, const struct canframe *f, int64_t t_us,
		     struct service_out *ret, struct service_frame_result *ret_frame)
{
	struct service_frame_result res;
	struct service_msg *m;
	int j;

	out_clear(ret);
	res.msg = -1;
	res.bus_off = false;
	res.verdict = SUPERVISE_INVALID;
	res.n_channels = 0;
	s->n.frames++;
	if (!(f->flags & CANFRAME_ERROR))
		res.msg = find_msg(s, f);
	clock_advance(s, t_us, res.msg >= 0);
	if (f->flags & CANFRAME_ERROR) {
		s->n.error_frames++;
		if (f->id & CAN_ERR_BUSOFF) {
			on_bus_off(s);
			res.bus_off = true;
		}
	} else if (res.msg < 0) {
		s->n.unknown_id++;
	} else {
		m = &s->msgs[res.msg];
		poll_all(s, t_us);
		res.n_channels = m->n_channels;
		res.verdict = supervise_frame(&m->sup, f, t_us);
		for (j = 0; j < m->n_channels; j++) {
			struct sensor_channel *ch = &s->channels[m->channels[j]];

			if (res.verdict == SUPERVISE_OK) {
				res.channel[j] = sensor_sample(ch, f->data, f->len, t_us);
			} else {
				res.channel[j] = SENSOR_INVALID;
				sensor_interrupt(ch);
			}
		}
		if (res.verdict == SUPERVISE_OK && m->trigger)
			step(s, t_us, ret);
	}
	if (ret_frame)
		*ret_frame = res;
	return ret->n;
}

int service_on_timer(struct service *s, int64_t t_us, struct service_out *ret)
{
	struct service_msg *trig = &s->msgs[s->trigger];

	out_clear(ret);
	clock_advance(s, t_us, false);
	poll_all(s, t_us);
	if (supervise_poll(&trig->sup, t_us) || !s->ever_stepped) {
		s->next_heartbeat_us = INT64_MAX;
		return 0;
	}
	/* The trigger is lost: no step, so the filter must restart when it returns. */
	s->lost = true;
	if (s->next_heartbeat_us == INT64_MAX)
		s->next_heartbeat_us = t_us;
	if (t_us >= s->next_heartbeat_us) {
		s->n.heartbeats++;
		emit(s, &s->last, SERVICE_STATUS_INPUT_DEGRADED, t_us, false, ret);
		s->next_heartbeat_us += s->heartbeat_us;
		if (s->next_heartbeat_us <= t_us)
			s->next_heartbeat_us = t_us + s->heartbeat_us;
	}
	return ret->n;
}

int64_t service_next_deadline(const struct service *s)
{
	int64_t d = INT64_MAX;
	int i;

	for (i = 0; i < s->n_msgs; i++) {
		int64_t m = supervise_deadline(&s->msgs[i].sup);

		if (m < d)
			d = m;
	}
	if (s->ever_stepped && s->msgs[s->trigger].sup.timed_out) {
		int64_t h = s->next_heartbeat_us == INT64_MAX ? s->now_us : s->next_heartbeat_us;

		if (h < d)
			d = h;
	}
	return d < s->now_us ? s->now_us : d;
}

const struct service_counters *service_counters(const struct service *s)
{
	return &s->n;
}

/* Advance *pos by what snprintf wrote, clamped to the buffer (output truncated, NUL kept). */
static void append(size_t size, size_t *pos, int k)
{
	if (k < 0)
		return;
	*pos += (size_t)k;
	if (*pos >= size)
		*pos = size - 1;
}

/* The estimate signals that were sent as their field's nearest end:
 * " NAME=count" each, or " NAME" each when !with_counts. */
static void append_saturated(const struct service *s, char *buf, size_t size, size_t *pos,
			     bool with_counts)
{
	int i, e;

	for (i = 0; i < s->n_outputs; i++)
		for (e = 0; e < CONFIG_EST_X_MAX; e++) {
			unsigned n = s->outputs[i].saturated[e];

			if (n == 0)
				continue;
			if (with_counts)
				append(size, pos, snprintf(buf + *pos, size - *pos, " %s=%u",
							   s->outputs[i].sig[e]->name, n));
			else
				append(size, pos, snprintf(buf + *pos, size - *pos, " %s",
							   s->outputs[i].sig[e]->name));
		}
}

int service_format_counters(const struct service *s, char *buf, size_t size)
{
	const struct observer_counters *oc = observer_counters(&s->obs);
	size_t pos = 0;
	int i;

	if (size == 0)
		return -ENOSPC;
	buf[0] = '\0';
	append(size, &pos,
	       snprintf(buf + pos, size - pos,
			"service: frames=%u unknown_id=%u error_frames=%u bus_off=%u steps=%u steps_refused=%u "
			"steps_skipped=%u filter_resets=%u time_backwards=%u frames_out=%u "
			"frames_out_valid=%u heartbeats=%u encode_saturated=%u",
			s->n.frames, s->n.unknown_id, s->n.error_frames, s->n.bus_off, s->n.steps,
			s->n.steps_refused, s->n.steps_skipped, s->n.filter_resets,
			s->n.time_backwards, s->n.frames_out, s->n.frames_out_valid, s->n.heartbeats,
			s->n.encode_saturated));
	if (s->n.encode_saturated) {
		append(size, &pos, snprintf(buf + pos, size - pos, " (of"));
		append_saturated(s, buf, size, &pos, false);
		append(size, &pos, snprintf(buf + pos, size - pos, ")"));
	}
	append(size, &pos, snprintf(buf + pos, size - pos, " encode_failed=%u clock_backwards=%u\n",
				    s->n.encode_failed, s->n.clock_backwards));
	for (i = 0; i < s->n_msgs; i++) {
		append(size, &pos, snprintf(buf + pos, size - pos, "message %s: ", s->msgs[i].name));
		append(size, &pos, supervise_counters_format(&s->msgs[i].sup.n, buf + pos, size - pos));
		append(size, &pos, snprintf(buf + pos, size - pos, "\n"));
	}
	for (i = 0; i < CONFIG_SENSOR_X_MAX; i++) {
		if (s->msg_of_channel[i] < 0)
			continue;
		append(size, &pos, snprintf(buf + pos, size - pos, "input %s: ",
						 config_sensor_name((enum config_sensor)i)));
		append(size, &pos, sensor_counters_format(&s->channels[i].n, buf + pos, size - pos));
		append(size, &pos, snprintf(buf + pos, size - pos, "\n"));
	}
	append(size, &pos,
	       snprintf(buf + pos, size - pos,
			"observer: steps=%u low_speed_steps=%u refused_steps=%u rejected_fields=%u "
			"resets=%u update_failures=%u mu_observable_steps=%u "
			"mu_gated=%u mu_raised=%u learn_steps=%u mu_step_capped=%u\n",
			oc->steps, oc->low_speed_steps, oc->refused_steps, oc->rejected_fields,
			oc->resets, oc->update_failures, oc->mu_observable_steps,
			oc->mu_gated, oc->mu_raised, oc->learn_steps, oc->mu_step_capped));
	append(size, &pos, plaus_counters_format(&s->plaus.n, buf + pos, size - pos));
	append(size, &pos, snprintf(buf + pos, size - pos, "\n"));
	append(size, &pos, consist_counters_format(&s->consist, buf + pos, size - pos));
	append(size, &pos, snprintf(buf + pos, size - pos, "\n"));
	if (s->n.encode_saturated) {
		append(size, &pos, snprintf(buf + pos, size - pos, "saturated:"));
		append_saturated(s, buf, size, &pos, true);
		append(size, &pos, snprintf(buf + pos, size - pos, "\n"));
	}
	return (int)pos;
}

void service_learned_get(const struct service *s, struct observer_learned *ret_l)
{
	observer_learned_get(&s->obs, ret_l);
}

int service_learned_set(struct service *s, const struct observer_learned *l, int *ret_param)
{
	/* Scratch for finding which value is refused: static, it is large. */
	static struct observer probe;
	struct observer_learned one;
	int r, p;

	r = observer_learned_set(&s->obs, l);
	if (r >= 0 || ret_param == NULL)
		return r;
	*ret_param = -1;
	for (p = 0; p < OBS_LEARN_N; p++) {
		if (observer_init(&probe, &s->obs.veh, &s->obs.tun, NULL) < 0)
			break;
		observer_learned_get(&probe, &one);
		one.value[p] = l->value[p];
		one.sd[p] = l->sd[p];
		one.evidence_s[p] = l->evidence_s[p];
		if (observer_learned_set(&probe, &one) < 0) {
			*ret_param = p;
			break;
		}
	}
	return r;
}
