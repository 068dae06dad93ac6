/* Estimate frames: the output DBC's signals against what gripd writes, so a frame never carries two values in one bit. */
#include "gripd/outcheck.h"

#include <errno.h>
#include <string.h>

#include "gripd/codec.h"

/* Profile 2's protected bits, as e2e_p2_protect writes them (e2e.h; can.md:
 * CRC byte 0, counter low nibble of byte 1). */
#define P2_CRC_BYTE 0
#define P2_COUNTER_BYTE 1
#define P2_COUNTER_MASK 0x0Fu

/* The frame bits sig occupies, as a byte mask of the payload. */
static void signal_mask(const struct dbc_signal *sig, uint8_t *mask, size_t len)
{
	uint64_t ones = sig->length >= 64 ? UINT64_MAX : (UINT64_C(1) << sig->length) - 1u;

	memset(mask, 0, len);
	/* the signal fits the message (the parser checked), so this cannot fail */
	(void)codec_put_bits(sig, ones, mask, len);
}

/* The first byte where a and b share a bit, or -1. */
static int first_shared(const uint8_t *a, const uint8_t *b, size_t len)
{
	size_t i;

	for (i = 0; i < len; i++)
		if (a[i] & b[i])
			return (int)i;
	return -1;
}

/* Does sig carry physical value v exactly, without saturating? */
static bool holds(const struct dbc_signal *sig, double v)
{
	uint64_t bits;

	return codec_to_bits(sig, v, &bits) == 0 && codec_physical(sig, bits) == v;
}

static int check_output(const struct service_output *o, const struct config_output *co,
			const struct gripd_config *c, struct diag *err)
{
	uint8_t mask[CONFIG_EST_X_MAX][DBC_MAX_PAYLOAD], prot[DBC_MAX_PAYLOAD];
	size_t len = o->length;
	int e, f, b;

	memset(prot, 0, sizeof(prot));
	if (o->e2e == E2E_PROFILE_2 && len > P2_COUNTER_BYTE) {
		prot[P2_CRC_BYTE] = 0xFFu;
		prot[P2_COUNTER_BYTE] = P2_COUNTER_MASK;
	}
	for (e = 0; e < CONFIG_EST_X_MAX; e++) {
		const struct dbc_signal *sig = o->sig[e];

		if (!sig)
			continue;
		signal_mask(sig, mask[e], len);
		b = first_shared(mask[e], prot, len);
		if (b >= 0)
			return config_error_at(c, &co->signal_where[e], err,
					       "signal %s (%.160s:%u) lies on byte %d, which E2E=profile2 "
					       "writes (%s): move the signal or send E2E=none",
					       sig->name, c->dbc_output, (unsigned)sig->line, b,
					       b == P2_CRC_BYTE ? "the CRC" : "the alive counter, bits 0-3");
		for (f = 0; f < e; f++) {
			if (!o->sig[f])
				continue;
			b = first_shared(mask[e], mask[f], len);
			if (b < 0)
				continue;
			if (o->sig[f] == sig)
				return config_error_at(c, &co->signal_where[e], err,
						       "signal %s carries %s= already: one signal holds one estimate",
						       sig->name, config_estimate_name((enum config_estimate)f));
			return config_error_at(c, &co->signal_where[e], err,
					       "signal %s (%.160s:%u) shares byte %d with signal %s "
					       "(line %u), which carries %s=: the two would overwrite each other",
					       sig->name, c->dbc_output, (unsigned)sig->line, b, o->sig[f]->name,
					       (unsigned)o->sig[f]->line,
					       config_estimate_name((enum config_estimate)f));
		}
		if (e >= CONFIG_EST_VALID && (!holds(sig, 0.0) || !holds(sig, 1.0)))
			return config_error_at(c, &co->signal_where[e], err,
					       "status signal %s (%.160s:%u) cannot carry both 0 and 1 "
					       "(factor %g, offset %g, %s): expected (1,0) unsigned",
					       sig->name, c->dbc_output, (unsigned)sig->line, sig->factor, sig->offset,
					       sig->is_signed ? "signed" : "unsigned");
	}
	return 0;
}

int outcheck_outputs(const struct service *s, const struct gripd_config *c, struct diag *err)
{
	int i, k;

	for (i = 0; i < s->n_outputs; i++) {
		k = check_output(&s->outputs[i], &c->outputs[i], c, err);
		if (k < 0)
			return k;
	}
	return 0;
}
