/* Sensor readings from DBC signals: unit conversion, sign-magnitude, "not available" values, qualifiers, plausibility. */
#ifndef GRIPD_SENSOR_H
#define GRIPD_SENSOR_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/codec.h"
#include "gripd/config.h"

struct dbc;
struct dbc_signal;

/*
 * One channel turns the signals of a good frame into one estimator input
 * (config.h lists the inputs and their units). In this order:
 *   1. Qualifier= raw value equal to QualifierBad=  -> rejected (qualifier)
 *   2. Signal= raw value in NotAvailable=            -> rejected (not available)
 *   3. physical = Signal's physical value (+ AddSignal's physical value);
 *      for a sign-magnitude pair, negated when SignSignal's raw value is
 *      SignNegative=
 *   4. input = physical * scale + offset, negated when Invert=yes
 *   5. not finite, or outside Min..Max               -> rejected (implausible)
 * A rejected sample leaves the channel's value as it was.
 *
 * Freshness: the channel holds its last good value; it is "usable" while
 * that value is younger than the message timeout, and "fresh" when, in
 * addition, recovery_frames good samples arrived in a row since the last
 * rejection or timeout.
 */

enum sensor_verdict {
	SENSOR_OK = 0,
	SENSOR_QUALIFIER,        /* the quality bit says substitute / init / error */
	SENSOR_NOT_AVAILABLE,    /* a "not available" raw value */
	SENSOR_IMPLAUSIBLE,      /* not finite or outside the plausible range */
	SENSOR_X_MAX,
	SENSOR_INVALID = -1
};

struct sensor_counters {
	uint32_t samples;        /* frames that reached the channel */
	uint32_t accepted;
	uint32_t qualifier;
	uint32_t not_available;
	uint32_t implausible;
};

struct sensor_channel {
	/* resolved at init */
	enum config_sensor input;
	const struct dbc *db;             /* the input DBC (outlives the channel) */
	const struct dbc_signal *sig;     /* Signal= */
	const struct dbc_signal *add;     /* AddSignal= or NULL */
	const struct dbc_signal *sign;    /* SignSignal= or NULL */
	const struct dbc_signal *qual;    /* Qualifier= or NULL */
	struct codec_field f_sig, f_add, f_sign, f_qual; /* where each of them is in the frame */
	bool word;                        /* every field has codec_field.word: read from one load */
	uint8_t sign_negative;
	uint64_t qualifier_bad;
	double scale, offset;
	bool invert;
	int n_na;
	int64_t na_raw[CONFIG_NA_MAX];
	double min, max;
	/* state */
	double value;                     /* last good value, in the input's unit */
	bool have_good;
	int64_t last_good_us;
	uint32_t good_run;
	struct sensor_counters n;
};

/* Resolve the channel's signals in message msg_index of db. Returns 0, or
 * -EINVAL with *err naming the config key (a signal the message does not
 * have, a sign or qualifier signal of the wrong width, a multiplexed signal). */
int sensor_init(struct sensor_channel *ch, const struct gripd_config *c, enum config_sensor in,
		const struct dbc *db, uint32_t msg_index, struct diag *err);

/* Convert one sample from a frame that passed supervision, at t_us. */
enum sensor_verdict sensor_sample(struct sensor_channel *ch, const uint8_t *data, size_t len,
				  int64_t t_us);

/* Forget the recovery run (its message was rejected or timed out). */
void sensor_interrupt(struct sensor_channel *ch);

/* Has a good value younger than timeout_us at now_us. */
bool sensor_usable(const struct sensor_channel *ch, int64_t now_us, int64_t timeout_us);

/* Usable and recovered (good_run >= recovery_frames). */
bool sensor_fresh(const struct sensor_channel *ch, int64_t now_us, int64_t timeout_us,
		  uint32_t recovery_frames);

const char *sensor_verdict_name(enum sensor_verdict v);

/* "samples=.. accepted=.. qualifier=.. ..." into buf; returns what snprintf returns. */
int sensor_counters_format(const struct sensor_counters *n, char *buf, size_t size);

#endif
