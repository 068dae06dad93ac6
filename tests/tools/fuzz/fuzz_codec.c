/* Fuzz target: the signal codec (codec.c) round trips, on the real DBCs' signals and on signals
 * made from the input (any start bit, length, byte order, sign, factor and offset that fit a
 * payload). Oracles: put_bits -> get_bits gives the bits back and touches no other bit; a value
 * encoded and decoded comes back to within half a step unless it was saturated, encoding the
 * decoded value gives the same bits, and encoding keeps the order of two values. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fuzz.h"
#include "gripd/codec.h"
#include "gripd/dbc.h"

/*
 * The input: a selector byte (bits 0-1: 0..2 a real DBC's signal, chosen by
 * the next two bytes, 3 a made-up one from the next eight bytes), two values
 * (8 raw bytes each, as doubles) and the payload (up to 64 bytes; the rest
 * of the input).
 */
static double take_double(struct fuzz_reader *r)
{
	uint8_t b[8];
	double v;

	for (int i = 0; i < 8; i++)
		b[i] = (uint8_t)fuzz_take(r);
	memcpy(&v, b, sizeof(v));
	return v;
}

/* factors and offsets as real DBCs have them, and some that none has */
static const double scales[] = { 1, 0.1, 0.01, 0.001, 0.5, 0.25, 0.0625, 2, 10, 100, 0.03125, 1e-5, 0.05, 3.6, -1, -0.01 };
static const double offsets[] = { 0, -327.68, -100, 40, -0.5, 1, -2048, 1e6, -40, 0.25, 100, -1e-3, 16, -16, 655.35, -3276.8 };

/* A signal that fits a payload of len bytes, from 8 bytes of input. */
static int made_up(struct fuzz_reader *r, struct dbc_signal *s, unsigned len)
{
	memset(s, 0, sizeof(*s));
	s->length = (uint8_t)(1u + fuzz_take(r) % 64u);
	s->byte_order = (uint8_t)(fuzz_take(r) & 1u);
	s->is_signed = (fuzz_take(r) & 1u) != 0;
	s->value_type = DBC_VALUE_INTEGER;
	unsigned vt = fuzz_take(r);
	if (vt == 1)
		s->value_type = DBC_VALUE_FLOAT32, s->length = 32;
	else if (vt == 2)
		s->value_type = DBC_VALUE_FLOAT64, s->length = 64;
	s->start_bit = (uint16_t)((fuzz_take(r) | fuzz_take(r) << 8) % (len * 8u));
	s->factor = scales[fuzz_take(r) % 16u];
	s->offset = offsets[fuzz_take(r) % 16u];
	s->mux_parent = -1;
	/* does it fit? (Intel: start is the LSB going up; Motorola: the MSB
	 * going down within a byte, then to the next byte's bit 7) */
	if (s->byte_order == DBC_INTEL)
		return s->start_bit + s->length <= len * 8u ? 0 : -1;
	unsigned msb = s->start_bit, bytes_after = (s->length - 1u + (7u - msb % 8u)) / 8u;
	return msb / 8u + bytes_after < len ? 0 : -1;
}

/* Signals whose values a double carries to better than half a raw step
 * (raw below 2^48: raw * factor + offset rounds by some 2^-53 of it, a few
 * 2^-5 steps at most), so that encoding the decoded value must give the same
 * bits. A 52-bit raw of ones times 100 does not: the double nearest to it
 * is 64 away, and back it comes one step short. */
static int sane(const struct dbc_signal *s)
{
	double f = fabs(s->factor);

	return s->value_type == DBC_VALUE_INTEGER && s->length <= 48 && f >= 1e-6 && f <= 1e6 && fabs(s->offset) <= 1e7;
}

static int64_t raw_of(const struct dbc_signal *s, uint64_t bits)
{
	return s->is_signed ? codec_sign_extend(bits, s->length) : (int64_t)bits;
}

static void check_bits(const struct dbc_signal *s, const uint8_t *payload, unsigned len, uint64_t bits)
{
	uint8_t a[DBC_MAX_PAYLOAD], ones[DBC_MAX_PAYLOAD] = { 0 };
	uint64_t mask = s->length >= 64 ? UINT64_MAX : (UINT64_C(1) << s->length) - 1u, got = 0;

	/* the signal's own bits: all ones written into zeros */
	FUZZ_CHECK(codec_put_bits(s, UINT64_MAX, ones, len) == 0, "%s does not fit %u bytes", s->name, len);
	FUZZ_CHECK(codec_get_bits(s, ones, len, &got) == 0 && got == mask, "%s: all ones read back as %llx",
		   s->name, (unsigned long long)got);
	memcpy(a, payload, len);
	FUZZ_CHECK(codec_put_bits(s, bits, a, len) == 0, "put_bits %s", s->name);
#ifdef GRIPD_FUZZ_TWIN
	a[len - 1] ^= 0x80; /* the twin: a stray bit written must be caught */
#endif
	FUZZ_CHECK(codec_get_bits(s, a, len, &got) == 0 && got == (bits & mask),
		   "%s (start %u, %u bits, %s): put %llx, got %llx", s->name, s->start_bit, s->length,
		   s->byte_order == DBC_INTEL ? "Intel" : "Motorola", (unsigned long long)(bits & mask),
		   (unsigned long long)got);
	for (unsigned i = 0; i < len; i++)
		FUZZ_CHECK(((a[i] ^ payload[i]) & ~ones[i]) == 0, "%s: put_bits changed byte %u outside the signal", s->name, i);
	/* one byte short of the signal's last byte is refused */
	unsigned last = 0;
	for (unsigned i = 0; i < len; i++)
		if (ones[i])
			last = i;
	FUZZ_CHECK(codec_get_bits(s, a, last, &got) == -EMSGSIZE, "%s: read from %u bytes", s->name, last);
}

static void check_values(const struct dbc_signal *s, double x1, double x2)
{
	uint64_t b1, b2, again;
	int r1 = codec_to_bits(s, x1, &b1), r2 = codec_to_bits(s, x2, &b2);

	if (s->factor == 0.0) {
		FUZZ_CHECK(r1 == -EDOM, "a zero factor gave %d", r1);
		return;
	}
	if (s->value_type != DBC_VALUE_INTEGER) {
		FUZZ_CHECK(r1 >= 0, "a float signal refused %g (%d)", x1, r1);
		return;
	}
	FUZZ_CHECK(r1 == 0 || r1 == CODEC_SATURATED || (r1 == -EDOM && isnan((x1 - s->offset) / s->factor)),
		   "%s: %g gave %d", s->name, x1, r1);
	if (r1 < 0 || !sane(s))
		return;
	double y = codec_physical(s, b1);
	FUZZ_CHECK(isfinite(y), "%s: bits %llx decode to %g", s->name, (unsigned long long)b1, y);
	if (r1 == 0) {
		double tol = fabs(s->factor) * 0.5 * (1 + 1e-9) + 1e-12 * fabs(x1) + 1e-300;
		FUZZ_CHECK(fabs(y - x1) <= tol, "%s: %.17g encodes and decodes as %.17g", s->name, x1, y);
	}
	FUZZ_CHECK(codec_to_bits(s, y, &again) == 0 && again == b1, "%s: %.17g (from bits %llx) encodes as %llx",
		   s->name, y, (unsigned long long)b1, (unsigned long long)again);
	if (r2 >= 0 && x1 <= x2) {
		int64_t a = raw_of(s, b1), b = raw_of(s, b2);
		int ordered = s->is_signed ? (s->factor > 0 ? a <= b : a >= b)
					   : (s->factor > 0 ? (uint64_t)a <= (uint64_t)b : (uint64_t)a >= (uint64_t)b);
		FUZZ_CHECK(ordered, "%s: %.17g <= %.17g but their raw values are %lld, %lld", s->name, x1, x2,
			   (long long)a, (long long)b);
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct fuzz_reader rd = { data, data + size };
	unsigned sel = fuzz_take(&rd) & 3u;
	struct dbc_signal own;
	const struct dbc_signal *s;
	const struct dbc *db = NULL;
	unsigned len;

	if (sel < 3) {
		db = fuzz_dbc((enum fuzz_db)sel);
		unsigned k = (fuzz_take(&rd) | fuzz_take(&rd) << 8) % db->n_signals;
		s = &db->signals[k];
		len = dbc_signal_message(db, s)->length;
		if (len == 0)
			return 0;
	} else {
		len = 1u + fuzz_take(&rd) % 64u;
		if (made_up(&rd, &own, len) < 0)
			return 0;
		memcpy(own.name, "made_up", 8);
		s = &own;
	}
	double x1 = take_double(&rd), x2 = take_double(&rd);
	uint8_t payload[DBC_MAX_PAYLOAD] = { 0 };
	uint64_t bits;

	for (unsigned i = 0; i < len; i++)
		payload[i] = (uint8_t)fuzz_take(&rd);
	memcpy(&bits, &x1, sizeof(bits));
	check_bits(s, payload, len, bits);
	check_values(s, x1, x2);
	if (db) {
		/* encode into the payload, then the bits read back are to_bits' */
		uint8_t frame[DBC_MAX_PAYLOAD];
		uint64_t want, got;
		int r;

		memcpy(frame, payload, len);
		r = codec_encode(db, s, x1, frame, len);
		if (r >= 0) {
			FUZZ_CHECK(codec_to_bits(s, x1, &want) == r, "encode and to_bits disagree on %g", x1);
			FUZZ_CHECK(codec_get_bits(s, frame, len, &got) == 0 && got == want,
				   "%s: encoded %llx, read %llx", s->name, (unsigned long long)want, (unsigned long long)got);
		} else {
			FUZZ_CHECK(memcmp(frame, payload, len) == 0, "%s: a refused encode changed the frame", s->name);
		}
		double phys;
		r = codec_decode(db, s, frame, len, &phys);
		FUZZ_CHECK(r == 0 || r == -ENODATA, "%s: decode of a whole frame gave %d", s->name, r);
		FUZZ_CHECK(codec_decode(db, s, frame, len - 1, &phys) == -EMSGSIZE, "%s: a short frame decoded", s->name);
	}
	return 0;
}
