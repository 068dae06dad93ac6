/* Estimator inputs from DBC signals: qualifiers, "not available" values, sign-magnitude, units, plausibility. */
#include "gripd/sensor.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gripd/codec.h"
#include "gripd/dbc.h"

static const char *const verdict_names[SENSOR_X_MAX] = {
	[SENSOR_OK] = "ok",
	[SENSOR_QUALIFIER] = "qualifier bit set",
	[SENSOR_NOT_AVAILABLE] = "not-available value",
	[SENSOR_IMPLAUSIBLE] = "implausible value",
};

const char *sensor_verdict_name(enum sensor_verdict v)
{
	return v >= 0 && v < SENSOR_X_MAX ? verdict_names[v] : "(invalid)";
}

/* A signal of the channel's message, by the name in the config. */
static int resolve(const struct gripd_config *c, const struct config_where *w, const struct dbc *db,
		   const struct dbc_message *msg, const char *name, unsigned max_bits,
		   const struct dbc_signal **ret, struct diag *err)
{
	const struct dbc_signal *sig = dbc_find_signal(db, msg, name);

	if (!sig)
		return config_error_at(c, w, err, "message %s of the input DBC has no signal %s",
				       msg->name, name);
	if (sig->mux_kind == DBC_MUX_MULTIPLEXED || sig->mux_kind == DBC_MUX_BOTH)
		return config_error_at(c, w, err, "signal %s is multiplexed; gripd maps plain signals only",
				       name);
	if (sig->length > max_bits)
		return config_error_at(c, w, err, "signal %s has %u bits; expected at most %u", name,
				       (unsigned)sig->length, max_bits);
	*ret = sig;
	return 0;
}

int sensor_init(struct sensor_channel *ch, const struct gripd_config *c, enum config_sensor in,
		const struct dbc *db, uint32_t msg_index, struct diag *err)
{
	const struct config_channel *cc = &c->channels[in];
	const struct dbc_message *msg = &db->messages[msg_index];
	int k;

	memset(ch, 0, sizeof(*ch));
	ch->input = in;
	ch->db = db;
	k = resolve(c, &cc->signal_where, db, msg, cc->signal, 64, &ch->sig, err);
	if (k < 0)
		return k;
	if (cc->add_signal[0]) {
		k = resolve(c, &cc->add_where, db, msg, cc->add_signal, 64, &ch->add, err);
		if (k < 0)
			return k;
	}
	if (cc->sign_signal[0]) {
		k = resolve(c, &cc->sign_where, db, msg, cc->sign_signal, 1, &ch->sign, err);
		if (k < 0)
			return k;
		if (ch->sig->is_signed)
			return config_error_at(c, &cc->sign_where, err,
					       "%s is signed already; a sign-magnitude pair needs an unsigned magnitude",
					       cc->signal);
	}
	if (cc->qualifier[0]) {
		k = resolve(c, &cc->qualifier_where, db, msg, cc->qualifier, 64, &ch->qual, err);
		if (k < 0)
			return k;
	}
	codec_field_init(&ch->f_sig, db, ch->sig);
	if (ch->add)
		codec_field_init(&ch->f_add, db, ch->add);
	if (ch->sign)
		codec_field_init(&ch->f_sign, db, ch->sign);
	if (ch->qual)
		codec_field_init(&ch->f_qual, db, ch->qual);
	/* resolve() refused multiplexed signals, so word is all it takes */
	ch->word = ch->f_sig.word && (!ch->add || ch->f_add.word) && (!ch->sign || ch->f_sign.word) &&
		   (!ch->qual || ch->f_qual.word);
	ch->sign_negative = cc->sign_negative;
	ch->qualifier_bad = cc->qualifier_bad;
	ch->scale = cc->scale;
	ch->offset = cc->offset;
	ch->invert = cc->invert;
	ch->n_na = cc->n_na;
	memcpy(ch->na_raw, cc->na_raw, sizeof(ch->na_raw));
	ch->min = cc->min;
	ch->max = cc->max;
	return 0;
}

static enum sensor_verdict reject(struct sensor_channel *ch, enum sensor_verdict v)
{
	ch->good_run = 0;
	switch (v) {
	case SENSOR_QUALIFIER: ch->n.qualifier++; break;
	case SENSOR_NOT_AVAILABLE: ch->n.not_available++; break;
	case SENSOR_IMPLAUSIBLE: ch->n.implausible++; break;
	default: break;
	}
	return v;
}

/* A field's bits: out of the frame's word w where the channel has one. */
static int get(const struct sensor_channel *ch, const struct codec_field *fl, uint64_t w, const uint8_t *data,
	       size_t len, uint64_t *ret_bits)
{
	if (ch->word)
		return codec_field_get_word(fl, w, len, ret_bits);
	return codec_field_get(fl, data, len, ret_bits);
}

enum sensor_verdict sensor_sample(struct sensor_channel *ch, const uint8_t *data, size_t len,
				  int64_t t_us)
{
	uint64_t bits, w = ch->word ? codec_word_load(data, len) : 0;
	double raw, phys, v;
	int i;

	ch->n.samples++;
	/* Supervision has checked the length, so the codec cannot fail on it;
	 * treat any failure as an implausible sample all the same. */
	if (ch->qual) {
		if (get(ch, &ch->f_qual, w, data, len, &bits) < 0)
			return reject(ch, SENSOR_IMPLAUSIBLE);
		if (bits == ch->qualifier_bad)
			return reject(ch, SENSOR_QUALIFIER);
	}
	if (ch->word) { /* the bits, raw and physical value in one call */
		if (codec_field_value_word(&ch->f_sig, w, len, &bits, &raw, &phys) < 0)
			return reject(ch, SENSOR_IMPLAUSIBLE);
	} else {
		if (codec_field_get(&ch->f_sig, data, len, &bits) < 0)
			return reject(ch, SENSOR_IMPLAUSIBLE);
		raw = codec_raw_value(ch->sig, bits);
		phys = codec_physical(ch->sig, bits);
	}
	for (i = 0; i < ch->n_na; i++)
		if (raw == (double)ch->na_raw[i])
			return reject(ch, SENSOR_NOT_AVAILABLE);
	if (ch->add) {
		uint64_t ab;

		if (get(ch, &ch->f_add, w, data, len, &ab) < 0)
			return reject(ch, SENSOR_IMPLAUSIBLE);
		phys += codec_physical(ch->add, ab);
	}
	if (ch->sign) {
		uint64_t sb;

		if (get(ch, &ch->f_sign, w, data, len, &sb) < 0)
			return reject(ch, SENSOR_IMPLAUSIBLE);
		if (sb == ch->sign_negative)
			phys = -phys;
	}
	v = phys * ch->scale + ch->offset;
	if (ch->invert)
		v = -v;
	if (!isfinite(v) || v < ch->min || v > ch->max)
		return reject(ch, SENSOR_IMPLAUSIBLE);
	ch->value = v;
	ch->have_good = true;
	ch->last_good_us = t_us;
	if (ch->good_run < UINT32_MAX)
		ch->good_run++;
	ch->n.accepted++;
	return SENSOR_OK;
}

void sensor_interrupt(struct sensor_channel *ch)
{
	ch->good_run = 0;
}

bool sensor_usable(const struct sensor_channel *ch, int64_t now_us, int64_t timeout_us)
{
	return ch->have_good && now_us - ch->last_good_us < timeout_us;
}

bool sensor_fresh(const struct sensor_channel *ch, int64_t now_us, int64_t timeout_us,
		  uint32_t recovery_frames)
{
	return sensor_usable(ch, now_us, timeout_us) && ch->good_run >= recovery_frames;
}

int sensor_counters_format(const struct sensor_counters *n, char *buf, size_t size)
{
	return snprintf(buf, size, "samples=%u accepted=%u qualifier=%u not_available=%u implausible=%u",
			n->samples, n->accepted, n->qualifier, n->not_available, n->implausible);
}
