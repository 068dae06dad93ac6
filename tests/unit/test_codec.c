/* Codec tests: random round trips against an independent bit walk (seed printed),
 * rounding, saturation and frame-length refusals; the word encoder against
 * the general one on every signal of gripd.dbc and the VW MQB DBC. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include <errno.h>
#include <float.h>
#include <math.h>

#include "gripd/codec.h"
#include "gripd/dbc.h"

#define ROUNDS 20000

static uint64_t rng;
static uint64_t seed;

static uint64_t next(void)
{
	rng ^= rng >> 12;
	rng ^= rng << 25;
	rng ^= rng >> 27;
	return rng * UINT64_C(2685821657736338717);
}

static unsigned below(unsigned n)
{
	return (unsigned)(next() % n);
}

static int setup_seed(void **state)
{
	(void)state;
	const char *env = getenv("GRIPD_SEED");
	seed = env ? strtoull(env, NULL, 0) : (uint64_t)time(NULL);
	rng = seed * UINT64_C(0x9E3779B97F4A7C15) + 1u;
	if (!rng)
		rng = 1;
	printf("test_codec: seed %llu (GRIPD_SEED=%llu to repeat)\n", (unsigned long long)seed,
	       (unsigned long long)seed);
	return 0;
}

/* The reference: the classic bit walk, independent of the codec's big-endian
 * index formula. Motorola goes from the start (MSB) down within a byte and
 * jumps to bit 7 of the next byte; Intel counts up from the start (LSB). */
static void walk(const struct dbc_signal *s, unsigned *ret_bits /* MSB first for Motorola */)
{
	unsigned b = s->start_bit;
	for (unsigned i = 0; i < s->length; i++) {
		ret_bits[i] = b;
		if (s->byte_order == DBC_INTEL)
			b++;
		else if (b % 8u == 0)
			b += 15u;
		else
			b--;
	}
}

static uint64_t ref_get(const struct dbc_signal *s, const uint8_t *d)
{
	unsigned pos[64];
	uint64_t v = 0;
	walk(s, pos);
	for (unsigned i = 0; i < s->length; i++) {
		uint64_t bit = ((unsigned)d[pos[i] / 8u] >> (pos[i] % 8u)) & 1u;
		if (s->byte_order == DBC_INTEL)
			v |= bit << i;
		else
			v = (v << 1) | bit;
	}
	return v;
}

static void ref_mask(const struct dbc_signal *s, uint8_t *mask, size_t len)
{
	unsigned pos[64];
	memset(mask, 0, len);
	walk(s, pos);
	for (unsigned i = 0; i < s->length; i++)
		mask[pos[i] / 8u] = (uint8_t)(mask[pos[i] / 8u] | (1u << (pos[i] % 8u)));
}

static const unsigned lengths[] = {1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};

/* A random signal that fits a random frame. */
static size_t random_signal(struct dbc_signal *s, unsigned max_bits)
{
	size_t len = lengths[below(sizeof(lengths) / sizeof(lengths[0]))];
	memset(s, 0, sizeof(*s));
	unsigned frame_bits = 8u * (unsigned)len;
	unsigned cap = frame_bits < max_bits ? frame_bits : max_bits;
	s->length = (uint8_t)(1u + below(cap));
	s->byte_order = (uint8_t)(below(2) ? DBC_INTEL : DBC_MOTOROLA);
	s->is_signed = below(2) != 0;
	s->mux_parent = -1;
	s->factor = 1.0;
	unsigned first = below(frame_bits - s->length + 1u); /* Intel LSB or big-endian MSB index */
	if (s->byte_order == DBC_INTEL)
		s->start_bit = (uint16_t)first;
	else
		s->start_bit = (uint16_t)(8u * (first / 8u) + 7u - first % 8u);
	return len;
}

static uint64_t field_mask(unsigned n)
{
	return n >= 64 ? UINT64_MAX : (UINT64_C(1) << n) - 1u;
}

/* put → get returns the value, agrees with the reference walk, and leaves every
 * other bit of the frame as it was. */
static void test_bits_round_trip(void **state)
{
	(void)state;
	uint8_t frame[DBC_MAX_PAYLOAD], before[DBC_MAX_PAYLOAD], mask[DBC_MAX_PAYLOAD];
	for (unsigned round = 0; round < ROUNDS; round++) {
		struct dbc_signal s;
		size_t len = random_signal(&s, 64);
		for (size_t i = 0; i < len; i++)
			frame[i] = before[i] = (uint8_t)next();
		uint64_t got, v = next() & field_mask(s.length);

		assert_int_equal(codec_get_bits(&s, frame, len, &got), 0);
		if (got != ref_get(&s, frame))
			print_error("seed %llu round %u: start %u len %u order %u\n", (unsigned long long)seed,
				    round, s.start_bit, s.length, s.byte_order);
		assert_int_equal(got, ref_get(&s, frame));

		assert_int_equal(codec_put_bits(&s, v, frame, len), 0);
		assert_int_equal(codec_get_bits(&s, frame, len, &got), 0);
		assert_int_equal(got, v);
		assert_int_equal(ref_get(&s, frame), v);
		ref_mask(&s, mask, len);
		for (size_t i = 0; i < len; i++)
			assert_int_equal(frame[i] & ~mask[i] & 0xFF, before[i] & ~mask[i] & 0xFF);

		/* one byte short of the signal: refused, nothing read or written */
		size_t need = 0;
		for (size_t i = 0; i < len; i++)
			if (mask[i])
				need = i + 1;
		assert_int_equal(codec_get_bits(&s, frame, need - 1, &got), -EMSGSIZE);
		assert_int_equal(codec_put_bits(&s, 0, frame, need - 1), -EMSGSIZE);
		assert_int_equal(codec_get_bits(&s, frame, need, &got), 0);
	}
}

/* The byte-wise codec_get_bits/codec_put_bits against the bit-wise
 * reference on every geometry of an 8-byte and a 64-byte frame (every
 * start bit, every length 1..64, both byte orders, the signal fitting or
 * not), with random values and random bytes around them: the same bits
 * read, the same frame written, the same refusals. */
static void test_bytewise_matches_bitwise(void **state)
{
	static const size_t frame_lens[] = {8, DBC_MAX_PAYLOAD};
	uint8_t a[DBC_MAX_PAYLOAD], b[DBC_MAX_PAYLOAD];

	(void)state;
	for (unsigned f = 0; f < 2; f++) {
		size_t len = frame_lens[f];
		for (unsigned order = 0; order < 2; order++)
			for (unsigned start = 0; start < 8u * len; start++)
				for (unsigned n = 1; n <= 64u; n++) {
					struct dbc_signal s;
					uint64_t ga = 0, gb = 0, v = next();
					int ra, rb;

					memset(&s, 0, sizeof(s));
					s.byte_order = (uint8_t)(order ? DBC_MOTOROLA : DBC_INTEL);
					s.start_bit = (uint16_t)start;
					s.length = (uint8_t)n;
					s.mux_parent = -1;
					s.factor = 1.0;
					for (size_t i = 0; i < len; i++)
						a[i] = b[i] = (uint8_t)next();
					ra = codec_get_bits(&s, a, len, &ga);
					rb = codec_get_bits_bitwise(&s, b, len, &gb);
					assert_int_equal(ra, rb);
					if (ra == 0 && ga != gb)
						fail_msg("get: start %u length %u order %u frame %zu: 0x%" PRIx64
							 " bit-wise 0x%" PRIx64, start, n, order, len, ga, gb);
					assert_int_equal(codec_put_bits(&s, v, a, len),
							 codec_put_bits_bitwise(&s, v, b, len));
					if (memcmp(a, b, len) != 0)
						fail_msg("put: start %u length %u order %u frame %zu", start, n,
							 order, len);
				}
	}
}

/* raw → physical → raw is the identity for every factor and offset real
 * files use, and for random ones. */
static void test_physical_round_trip(void **state)
{
	(void)state;
	static const double factors[] = {1, 0.1, 0.01, 0.001, 0.03, 0.0075, 5, 20, 0.244, 0.03589,
					 1.5, -2, 1e-5, 0.005, 0.25, 3.0517578125e-05};
	static const double offsets[] = {0, -125, -18.375, -67.67, -40, 100, -1.27, 0.5};
	for (unsigned round = 0; round < ROUNDS; round++) {
		struct dbc_signal s;
		random_signal(&s, 32);
		if (below(4) == 0) {
			s.factor = ldexp((double)(next() % 1000000 + 1), -(int)below(30)) * (below(2) ? 1 : -1);
			s.offset = ((double)(int64_t)(next() % 2000001) - 1000000.0) / 1000.0;
		} else {
			s.factor = factors[below(sizeof(factors) / sizeof(factors[0]))];
			s.offset = offsets[below(sizeof(offsets) / sizeof(offsets[0]))];
		}
		uint64_t raw = next() & field_mask(s.length), back = ~raw;
		double p = codec_physical(&s, raw);
		int r = codec_to_bits(&s, p, &back);
		if (r != 0 || back != raw)
			print_error("seed %llu round %u: len %u signed %d factor %.17g offset %.17g raw %llu -> %.17g -> %llu (%d)\n",
				    (unsigned long long)seed, round, s.length, s.is_signed, s.factor, s.offset,
				    (unsigned long long)raw, p, (unsigned long long)back, r);
		assert_int_equal(r, 0);
		assert_int_equal(back, raw);
	}
}

/* Float signals: bits → value → bits, for every non-NaN pattern class. */
static void test_float_round_trip(void **state)
{
	(void)state;
	for (unsigned round = 0; round < ROUNDS; round++) {
		struct dbc_signal s;
		memset(&s, 0, sizeof(s));
		s.byte_order = DBC_INTEL;
		s.mux_parent = -1;
		s.factor = below(2) ? 1.0 : 4.0; /* a power of two scales exactly */
		bool f32 = below(2) != 0;
		s.value_type = f32 ? DBC_VALUE_FLOAT32 : DBC_VALUE_FLOAT64;
		s.length = f32 ? 32 : 64;
		uint64_t b = next() & field_mask(s.length);
		double v = codec_raw_value(&s, b);
		if (isnan(v) || isinf(v))
			continue;
		if (s.factor != 1.0 && (fabs(v) > 1e300 || fabs(v) < 1e-300))
			continue; /* scaling would overflow or lose subnormal bits */
		uint64_t back = ~b;
		int r = codec_to_bits(&s, codec_physical(&s, b), &back);
		assert_int_equal(r, 0);
		if (back != b)
			print_error("seed %llu round %u: float bits %llx -> %llx\n", (unsigned long long)seed, round,
				    (unsigned long long)b, (unsigned long long)back);
		assert_int_equal(back, b);
	}
}

/* Python's round(): half to even. cantools rounds this way. */
static void test_rounding(void **state)
{
	(void)state;
	struct dbc_signal s = {.length = 16, .is_signed = true, .factor = 1.0, .mux_parent = -1,
			       .byte_order = DBC_INTEL};
	static const struct {
		double in;
		int64_t out;
	} cases[] = {
		{2.5, 2}, {3.5, 4}, {-2.5, -2}, {-3.5, -4}, {0.5, 0}, {1.5, 2}, {-0.5, 0},
		{2.4999999999999996, 2}, {2.5000000000000004, 3}, {-0.49, 0}, {7.51, 8},
	};
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		uint64_t b;
		assert_int_equal(codec_to_bits(&s, cases[i].in, &b), 0);
		assert_int_equal(codec_sign_extend(b, 16), cases[i].out);
	}
	/* (0.25 - 0) / 0.1 is 2.4999999999999996 in doubles: 2, as in cantools */
	s.factor = 0.1;
	uint64_t b;
	assert_int_equal(codec_to_bits(&s, 0.25, &b), 0);
	assert_int_equal(b, 2);
	assert_int_equal(codec_to_bits(&s, 0.35, &b), 0); /* 3.4999999999999996 */
	assert_int_equal(b, 3);
}

static void test_saturation(void **state)
{
	(void)state;
	uint64_t b = 0;
	struct dbc_signal u8 = {.length = 8, .factor = 0.5, .mux_parent = -1, .byte_order = DBC_INTEL};
	assert_int_equal(codec_to_bits(&u8, 127.5, &b), 0);
	assert_int_equal(b, 255);
	assert_int_equal(codec_to_bits(&u8, 127.74, &b), 0); /* 255.48 */
	assert_int_equal(b, 255);
	/* 255.5 rounds to even, 256: past the range */
	b = 0;
	assert_int_equal(codec_to_bits(&u8, 127.75, &b), CODEC_SATURATED);
	assert_int_equal(b, 255);
	assert_int_equal(codec_to_bits(&u8, 200.0, &b), CODEC_SATURATED);
	assert_int_equal(b, 255);
	assert_int_equal(codec_to_bits(&u8, -1.0, &b), CODEC_SATURATED);
	assert_int_equal(b, 0);
	assert_int_equal(codec_to_bits(&u8, -0.2, &b), 0); /* rounds to 0: in range */
	assert_int_equal(b, 0);
	assert_int_equal(codec_to_bits(&u8, INFINITY, &b), CODEC_SATURATED);
	assert_int_equal(b, 255);
	assert_int_equal(codec_to_bits(&u8, NAN, &b), -EDOM);

	/* gripd's lateral force field: 12 bits signed, 5 N */
	struct dbc_signal fy = {.length = 12, .is_signed = true, .factor = 5.0, .mux_parent = -1,
				.byte_order = DBC_INTEL};
	assert_int_equal(codec_to_bits(&fy, 10235.0, &b), 0);
	assert_int_equal(b, 0x7FF);
	assert_int_equal(codec_to_bits(&fy, 20000.0, &b), CODEC_SATURATED);
	assert_int_equal(b, 0x7FF);
	assert_int_equal(codec_to_bits(&fy, -10240.0, &b), 0);
	assert_int_equal(b, 0x800);
	assert_int_equal(codec_to_bits(&fy, -20000.0, &b), CODEC_SATURATED);
	assert_int_equal(b, 0x800);
	assert_int_equal(codec_to_bits(&fy, -INFINITY, &b), CODEC_SATURATED);
	assert_int_equal(b, 0x800);

	struct dbc_signal u64 = {.length = 64, .factor = 1.0, .mux_parent = -1, .byte_order = DBC_INTEL};
	assert_int_equal(codec_to_bits(&u64, 1e30, &b), CODEC_SATURATED);
	assert_int_equal(b, UINT64_MAX);
	assert_int_equal(codec_to_bits(&u64, 18446744073709549568.0, &b), 0); /* largest double below 2^64 */
	assert_int_equal(b, UINT64_C(18446744073709549568));
	struct dbc_signal s64 = {.length = 64, .is_signed = true, .factor = 1.0, .mux_parent = -1,
				 .byte_order = DBC_INTEL};
	assert_int_equal(codec_to_bits(&s64, -1e30, &b), CODEC_SATURATED);
	assert_int_equal(b, UINT64_C(0x8000000000000000));
	assert_int_equal(codec_to_bits(&s64, 9223372036854775808.0, &b), CODEC_SATURATED);
	assert_int_equal(b, UINT64_C(0x7FFFFFFFFFFFFFFF));
	assert_int_equal(codec_to_bits(&s64, -9223372036854775808.0, &b), 0);
	assert_int_equal(b, UINT64_C(0x8000000000000000));

	/* the ends of the raw range at every length, the limits taken from ldexp */
	for (unsigned n = 1; n <= 64u; n++) {
		struct dbc_signal u = {.length = (uint8_t)n, .factor = 1.0, .mux_parent = -1,
				       .byte_order = DBC_INTEL};
		struct dbc_signal sg = u;
		uint64_t all = field_mask(n);

		sg.is_signed = true;
		assert_int_equal(codec_to_bits(&u, ldexp(1.0, (int)n), &b), CODEC_SATURATED);
		assert_int_equal(b, all);
		if (n <= 53u) {
			assert_int_equal(codec_to_bits(&u, ldexp(1.0, (int)n) - 1.0, &b), 0);
			assert_int_equal(b, all);
		}
		assert_int_equal(codec_to_bits(&sg, ldexp(1.0, (int)n - 1), &b), CODEC_SATURATED);
		assert_int_equal(b, all >> 1);
		assert_int_equal(codec_to_bits(&sg, -ldexp(1.0, (int)n - 1), &b), 0);
		assert_int_equal(b, (all >> 1) + 1u);
		assert_int_equal(codec_to_bits(&sg, -ldexp(1.0, (int)n - 1) - ldexp(1.0, (int)n), &b),
				 CODEC_SATURATED);
		assert_int_equal(b, (all >> 1) + 1u);
	}

	struct dbc_signal f32 = {.length = 32, .value_type = DBC_VALUE_FLOAT32, .factor = 1.0,
				 .mux_parent = -1, .byte_order = DBC_INTEL};
	assert_int_equal(codec_to_bits(&f32, 1e39, &b), CODEC_SATURATED);
	float fmax = FLT_MAX;
	uint32_t w;
	memcpy(&w, &fmax, sizeof(w));
	assert_int_equal(b, w);
	assert_int_equal(codec_to_bits(&f32, NAN, &b), 0); /* a float field carries NaN */
	assert_true(isnan(codec_raw_value(&f32, b)));

	struct dbc_signal zero = {.length = 8, .factor = 0.0, .mux_parent = -1, .byte_order = DBC_INTEL};
	assert_int_equal(codec_to_bits(&zero, 1.0, &b), -EDOM);
}

static struct dbc db;

/* Through the message-level API on gripd's own frames: encode into a random
 * background, decode back, other bits untouched; saturation reported and
 * confined to the signal's own bits. */
static void test_message_round_trip(void **state)
{
	(void)state;
	static const char text[] =
		"BO_ 769 GRIPD_FORCES: 8 GRIPD\n"
		" SG_ GRIPD_FY_CRC : 0|8@1+ (1,0) [0|255] \"\" Vector__XXX\n"
		" SG_ GRIPD_FY_COUNTER : 8|4@1+ (1,0) [0|15] \"\" Vector__XXX\n"
		" SG_ GRIPD_FY_VALID : 12|1@1+ (1,0) [0|1] \"\" Vector__XXX\n"
		" SG_ GRIPD_FY_11 : 16|12@1- (5,0) [-10240|10235] \"N\" Vector__XXX\n"
		" SG_ GRIPD_FY_12 : 28|12@1- (5,0) [-10240|10235] \"N\" Vector__XXX\n"
		" SG_ GRIPD_FY_21 : 40|12@1- (5,0) [-10240|10235] \"N\" Vector__XXX\n"
		" SG_ GRIPD_FY_22 : 52|12@1- (5,0) [-10240|10235] \"N\" Vector__XXX\n"
		"BO_ 37 KINEMATICS: 8 XXX\n"
		" SG_ ACCEL_Y : 33|10@0+ (0.03589,-18.375) [0|65535] \"m/s^2\" XXX\n"
		" SG_ YAW_RATE : 1|10@0+ (0.244,-125) [0|65535] \"deg/s\" XXX\n"
		" SG_ ACCEL_X : 17|10@0+ (0.03589,-18.375) [0|65535] \"m/s^2\" XXX\n";
	struct diag err;
	assert_int_equal(dbc_parse_buffer(&db, text, sizeof(text) - 1, "inline", &err), 0);
	uint8_t frame[8], before[8], mask[8];
	for (unsigned round = 0; round < ROUNDS; round++) {
		const struct dbc_signal *s = &db.signals[below(db.n_signals)];
		for (size_t i = 0; i < 8; i++)
			frame[i] = before[i] = (uint8_t)next();
		uint64_t raw = next() & field_mask(s->length);
		double p = codec_physical(s, raw), got = NAN;
		assert_int_equal(codec_encode(&db, s, p, frame, 8), 0);
		assert_int_equal(codec_decode(&db, s, frame, 8, &got), 0);
		assert_true(got == p);
		ref_mask(s, mask, 8);
		for (size_t i = 0; i < 8; i++)
			assert_int_equal(frame[i] & ~mask[i] & 0xFF, before[i] & ~mask[i] & 0xFF);
		/* far outside: saturated, still only its own bits */
		memcpy(frame, before, 8);
		assert_int_equal(codec_encode(&db, s, (next() & 1) ? 1e12 : -1e12, frame, 8), CODEC_SATURATED);
		for (size_t i = 0; i < 8; i++)
			assert_int_equal(frame[i] & ~mask[i] & 0xFF, before[i] & ~mask[i] & 0xFF);
	}
	/* a short frame is refused by encode too, and left alone */
	uint8_t shortf[7] = {1, 2, 3, 4, 5, 6, 7};
	assert_int_equal(codec_encode(&db, &db.signals[0], 1.0, shortf, 7), -EMSGSIZE);
	const uint8_t same[7] = {1, 2, 3, 4, 5, 6, 7};
	assert_memory_equal(shortf, same, 7);
}

/* codec_field_get/codec_field_encode against codec_decode_bits/codec_encode
 * on every geometry of an 8- and a 64-byte message (start bit, length 1..64,
 * byte order), with random value types, scales, values (in range, outside,
 * NaN) and buffer lengths (short of the message, of the signal, whole):
 * the same returns, bits and frames. */
static void test_field_matches_codec(void **state)
{
	static const size_t frame_lens[] = {8, DBC_MAX_PAYLOAD};
	static const double factors[] = {1.0, 0.1, 5.0, -0.5, 0.03589};
	uint8_t a[DBC_MAX_PAYLOAD], b[DBC_MAX_PAYLOAD];
	unsigned compared = 0;

	(void)state;
	memset(&db, 0, sizeof(db));
	db.n_messages = 1;
	db.n_signals = 1;
	for (unsigned f = 0; f < 2; f++) {
		size_t len = frame_lens[f];
		for (unsigned order = 0; order < 2; order++)
			for (unsigned start = 0; start < 8u * len; start++)
				for (unsigned n = 1; n <= 64u; n++) {
					struct dbc_signal *s = &db.signals[0];
					struct codec_field fl;
					uint64_t ga = 0, gb = 0;
					size_t msg_len = below(4) ? len : 1u + below((unsigned)len), use;
					double phys;
					int ra, rb;

					memset(s, 0, sizeof(*s));
					s->byte_order = (uint8_t)(order ? DBC_MOTOROLA : DBC_INTEL);
					s->start_bit = (uint16_t)start;
					s->length = (uint8_t)n;
					s->is_signed = below(2) != 0;
					s->mux_parent = -1;
					s->factor = factors[below(5)];
					s->offset = below(2) ? 0.0 : -18.375;
					s->value_type = DBC_VALUE_INTEGER;
					if (n == 32 && below(2))
						s->value_type = DBC_VALUE_FLOAT32;
					if (n == 64 && below(2))
						s->value_type = DBC_VALUE_FLOAT64;
					db.messages[0].length = (uint8_t)msg_len;
					codec_field_init(&fl, &db, s);
					switch (below(4)) {
					case 0: use = msg_len - 1u; break;
					case 1: use = len; break;
					default: use = msg_len; break;
					}
					for (size_t i = 0; i < len; i++)
						a[i] = b[i] = (uint8_t)next();
					ra = codec_field_get(&fl, a, use, &ga);
					rb = codec_decode_bits(&db, s, b, use, &gb);
					assert_int_equal(ra, rb);
					if (ra == 0 && ga != gb)
						fail_msg("get: start %u length %u order %u message %zu", start, n,
							 order, msg_len);
					switch (below(8)) {
					case 0: phys = NAN; break;
					case 1: phys = 1e30 * (below(2) ? 1.0 : -1.0); break;
					default:
						phys = codec_physical(s, next() & field_mask(n)) +
						       s->factor * ((double)below(100) - 50.0) / 99.0;
						break;
					}
					ra = codec_field_encode(&fl, phys, a, use);
					rb = codec_encode(&db, s, phys, b, use);
					assert_int_equal(ra, rb);
					if (memcmp(a, b, len) != 0)
						fail_msg("encode %.17g: start %u length %u order %u message %zu",
							 phys, start, n, order, msg_len);
					compared++;
				}
	}
	print_message("%u signals compared\n", compared);
}

/* ---- codec_field_encode_word against codec_field_encode, the general
 * encoder it stands in for on the service's hot path: from the same random
 * frame, the same return and the same bytes. */

static const char *shared_dir; /* argv[1]: the folder with data/vw_mqb/ */
static unsigned word_compared;

static void word_compare(const struct codec_field *fl, double phys)
{
	uint8_t a[8], b[8];
	size_t len = fl->msg_len;
	uint64_t w;
	int ra, rb;

	for (size_t i = 0; i < 8; i++)
		a[i] = b[i] = (uint8_t)next();
	w = codec_word_load(b, len);
	{ /* the getter on the same random frame, at every buffer length */
		size_t use = below(4) == 0 ? below((unsigned)len + 1u) : len;
		uint64_t ga = 0, gb = 0;
		int qa = codec_field_get(fl, a, use, &ga), qb = codec_field_get_word(fl, w, use, &gb);

		if (fl->sig->mux_parent >= 0) /* multiplexed: the word getter is not for it */
			qa = -EINVAL;
		if (qa == qb) { /* ... and with the values */
			uint64_t gc = 7;
			double raw = 1.5, value = 2.5;
			int qc = codec_field_value_word(fl, w, use, &gc, &raw, &value);

			if (qc != qb)
				fail_msg("value_word %d, get_word %d", qc, qb);
			if (qc == 0) {
				double want_raw = codec_raw_value(fl->sig, gb), want = codec_physical(fl->sig, gb);

				assert_true(gc == gb);
				assert_memory_equal(&raw, &want_raw, sizeof(raw)); /* NaN bits too */
				assert_memory_equal(&value, &want, sizeof(value));
			} else {
				assert_true(gc == 7 && raw == 1.5 && value == 2.5);
			}
		}
		if (qa != qb || (qa == 0 && ga != gb))
			fail_msg("get: signal %s (start %u length %u %s): general %d %" PRIx64 ", word %d %" PRIx64,
				 fl->sig->name[0] ? fl->sig->name : "(geometry)", (unsigned)fl->sig->start_bit,
				 (unsigned)fl->sig->length, fl->sig->byte_order == DBC_INTEL ? "Intel" : "Motorola",
				 qa, ga, qb, gb);
	}
	ra = codec_field_encode(fl, phys, a, len);
	rb = codec_field_encode_word(fl, phys, &w);
	codec_word_store(w, b, len);
	if (ra != rb || memcmp(a, b, len) != 0)
		fail_msg("signal %s (start %u length %u %s %s factor %.17g offset %.17g): phys %a (%.17g): "
			 "general %d %02x%02x%02x%02x%02x%02x%02x%02x, word %d %02x%02x%02x%02x%02x%02x%02x%02x",
			 fl->sig->name[0] ? fl->sig->name : "(geometry)", (unsigned)fl->sig->start_bit,
			 (unsigned)fl->sig->length, fl->sig->byte_order == DBC_INTEL ? "Intel" : "Motorola",
			 fl->sig->is_signed ? "signed" : "unsigned", fl->sig->factor, fl->sig->offset, phys, phys,
			 ra, a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], rb, b[0], b[1], b[2], b[3], b[4],
			 b[5], b[6], b[7]);
	word_compared++;
}

/* A raw value as the physical value that divides back to it (or next to
 * it: the division need not be exact), and its two neighbours. */
static void word_compare_raw(const struct codec_field *fl, double raw)
{
	const struct dbc_signal *sig = fl->sig;
	double phys = raw * sig->factor + sig->offset;

	word_compare(fl, phys);
	word_compare(fl, nextafter(phys, INFINITY));
	word_compare(fl, nextafter(phys, -INFINITY));
}

/* Every value an encoder can get wrong, then random ones. */
static void word_compare_signal(const struct codec_field *fl, unsigned n_random)
{
	static const double phys_edges[] = {
		NAN, -NAN, INFINITY, -INFINITY, DBL_MAX, -DBL_MAX, 1e300, -1e300, 1e30, -1e30,
		(double)FLT_MAX, -(double)FLT_MAX, 0x1.fffffep127 * 1.5, 0.0, -0.0, DBL_MIN, -DBL_MIN,
		5e-324, -5e-324, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 0.49999999999999994,
		-0.49999999999999994, 1.0, -1.0, 0x1p52, -0x1p52, 0x1p52 + 1.0, 0x1p53, -0x1p53,
		0x1p53 + 2.0, 0x1p62, 0x1p63, -0x1p63, 0x1p64, -0x1p64, 4503599627370495.5,
		-4503599627370495.5,
	};
	const struct dbc_signal *sig = fl->sig;
	unsigned n = sig->length;
	double top = n >= 64u ? 0x1p64 : (double)(UINT64_C(1) << n);
	double lo = sig->is_signed ? -top / 2.0 : 0.0, hi = sig->is_signed ? top / 2.0 : top;
	size_t i;

	for (i = 0; i < sizeof(phys_edges) / sizeof(phys_edges[0]); i++) {
		word_compare(fl, phys_edges[i]);
		word_compare(fl, phys_edges[i] * sig->factor + sig->offset);
	}
	/* the ends of the raw range, and half a step either side of each;
	 * negative raw values for an unsigned field */
	static const double near[] = {-2.0, -1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5, 2.0};
	for (i = 0; i < sizeof(near) / sizeof(near[0]); i++) {
		word_compare_raw(fl, lo + near[i]);
		word_compare_raw(fl, hi - 1.0 + near[i]);
		word_compare_raw(fl, near[i]);
	}
	for (unsigned k = 0; k < n_random; k++) {
		double raw;

		switch (below(4)) {
		case 0: /* exactly half a raw step */
			raw = (double)(int64_t)(next() & field_mask(n < 52u ? n : 52u)) + 0.5;
			if (sig->is_signed)
				raw -= hi;
			break;
		case 1: /* anywhere in the range and a little past it */
			raw = lo + (hi - lo) * ((double)(next() >> 11) * 0x1p-53 * 1.2 - 0.1);
			break;
		case 2: /* a field's bits */
			raw = codec_raw_value(sig, next() & field_mask(n));
			break;
		default: /* any double at all */
		{
			uint64_t b = next();
			memcpy(&raw, &b, sizeof(raw));
			break;
		}
		}
		word_compare_raw(fl, raw);
	}
}

/* Every signal of a DBC in a message that fits a word. */
static unsigned word_compare_dbc(const char *path, unsigned n_random)
{
	struct diag derr;
	unsigned fields = 0;

	if (dbc_parse_file(&db, path, &derr) < 0) {
		char msg[512];
		diag_format(&derr, msg, sizeof(msg));
		fail_msg("%s", msg);
	}
	for (uint32_t i = 0; i < db.n_signals; i++) {
		struct codec_field fl;

		codec_field_init(&fl, &db, &db.signals[i]);
		if (!fl.word)
			continue;
		word_compare_signal(&fl, n_random);
		fields++;
	}
	return fields;
}

static void dbc_path(char *path, size_t size, const char *rel)
{
	const char *here = __FILE__; /* .../tests/unit/test_codec.c */
	const char *cut = strstr(here, "tests/unit/test_codec.c");

	assert_non_null(cut);
	snprintf(path, size, "%.*s%s", (int)(cut - here), here, rel);
}

static void test_word_gripd_dbc(void **state)
{
	char path[1024];
	unsigned fields;

	(void)state;
	word_compared = 0;
	dbc_path(path, sizeof(path), "dbc/gripd.dbc");
	fields = word_compare_dbc(path, 2000);
	assert_int_equal(fields, db.n_signals); /* every message of 8 bytes */
	print_message("gripd.dbc: %u signals, %u values compared\n", fields, word_compared);
}

static void test_word_vw_mqb_dbc(void **state)
{
	char path[1024];
	unsigned fields, motorola = 0, is_signed = 0;

	(void)state;
	if (!shared_dir)
		skip();
	word_compared = 0;
	snprintf(path, sizeof(path), "%s/data/vw_mqb/vw_mqb.dbc", shared_dir);
	fields = word_compare_dbc(path, 200);
	for (uint32_t i = 0; i < db.n_signals; i++) {
		motorola += db.signals[i].byte_order == DBC_MOTOROLA;
		is_signed += db.signals[i].is_signed;
	}
	assert_true(fields > 0);
	unsigned muxed = 0;
	for (uint32_t i = 0; i < db.n_signals; i++)
		muxed += db.signals[i].mux_parent >= 0;
	assert_true(muxed > 0); /* the getter's refusal is exercised */
	print_message("vw_mqb.dbc: %u of %u signals fit a word (%u Motorola, %u signed, %u multiplexed), "
		      "%u values compared\n", fields, (unsigned)db.n_signals, motorola, is_signed, muxed,
		      word_compared);
}

/* Every geometry of messages of 1..8 bytes (start bit, length, byte order),
 * signed and unsigned, the float types, random scales: both byte orders
 * and every width whatever the DBCs hold. */
static void test_word_every_geometry(void **state)
{
	static const double factors[] = {1.0, 0.1, 5.0, -0.5, 0.03589, 0.01, 0x1p-4, 1e-9, 0.0};
	unsigned fields = 0;

	(void)state;
	word_compared = 0;
	memset(&db, 0, sizeof(db));
	db.n_messages = 1;
	db.n_signals = 1;
	for (unsigned len = 1; len <= 8u; len++)
		for (unsigned order = 0; order < 2; order++)
			for (unsigned start = 0; start < 8u * len; start++)
				for (unsigned n = 1; n <= 64u; n++)
				for (unsigned sign = 0; sign < 2; sign++) {
					struct dbc_signal *s = &db.signals[0];
					struct codec_field fl;

					memset(s, 0, sizeof(*s));
					s->byte_order = (uint8_t)(order ? DBC_MOTOROLA : DBC_INTEL);
					s->start_bit = (uint16_t)start;
					s->length = (uint8_t)n;
					s->is_signed = sign != 0;
					s->mux_parent = -1;
					s->factor = factors[below(9)];
					s->offset = below(2) ? 0.0 : -18.375 * s->factor;
					s->value_type = DBC_VALUE_INTEGER;
					if (n == 32 && below(2))
						s->value_type = DBC_VALUE_FLOAT32;
					if (n == 64 && below(2))
						s->value_type = DBC_VALUE_FLOAT64;
					if (n < 32 && below(16) == 0) /* hand-made: the parser refuses it */
						s->value_type = DBC_VALUE_FLOAT32;
					db.messages[0].length = (uint8_t)len;
					codec_field_init(&fl, &db, s);
					if (!fl.word) /* the signal runs past the message */
						continue;
					/* more for the widest: the conversions differ past 2^53 and 2^63 */
					word_compare_signal(&fl, n > 52u ? 100u : 4u);
					fields++;
				}
	assert_true(fields > 10000);
	print_message("%u geometries, %u values compared\n", fields, word_compared);
}

/* codec_fields_encode_word against codec_field_encode field by field:
 * random sets of up to 64 fields in one message of 1..8 bytes, overlapping
 * (a later one's bits over an earlier one's) and not, with edge and random
 * values; the same bytes, and a mask bit where the general call saturated
 * or failed. */
static void test_fields_match_field(void **state)
{
	static const double edges[] = {NAN, INFINITY, -INFINITY, 1e300, -1e300, 0.5, -0.5, 2.5, -0.0};
	static struct dbc_signal sigs[64];
	struct codec_field fields[64];
	double phys[64];
	unsigned sets = 0;

	(void)state;
	memset(&db, 0, sizeof(db));
	db.n_messages = 1;
	for (unsigned round = 0; round < 20000; round++) {
		unsigned len = 1u + below(8), n = 1u + below(round % 4u == 0 ? 64u : 12u), i;
		uint8_t a[8], b[8];
		uint64_t w, sat = 0, failed = 0, want_sat = 0, want_failed = 0;

		db.messages[0].length = (uint8_t)len;
		for (i = 0; i < n; i++) {
			struct dbc_signal *s = &sigs[i];

			do {
				memset(s, 0, sizeof(*s));
				s->byte_order = (uint8_t)(below(2) ? DBC_MOTOROLA : DBC_INTEL);
				s->start_bit = (uint16_t)below(8u * len);
				s->length = (uint8_t)(1u + below(below(4) ? 16u : 64u));
				s->is_signed = below(2) != 0;
				s->mux_parent = -1;
				s->factor = below(8) ? 0.01 * (double)(1u + below(100)) : 0.0;
				s->offset = below(2) ? 0.0 : -40.0;
				codec_field_init(&fields[i], &db, s);
			} while (!fields[i].word);
			switch (below(4)) {
			case 0: phys[i] = edges[below(9)]; break;
			case 1: phys[i] = (double)(below(200)) * 0.5 * s->factor + s->offset; break;
			default: phys[i] = codec_physical(s, next() & field_mask(s->length)); break;
			}
		}
		for (i = 0; i < 8; i++)
			a[i] = b[i] = (uint8_t)next();
		for (i = 0; i < n; i++) {
			int r = codec_field_encode(&fields[i], phys[i], a, len);

			if (r == CODEC_SATURATED)
				want_sat |= UINT64_C(1) << i;
			else if (r < 0)
				want_failed |= UINT64_C(1) << i;
		}
		w = codec_word_load(b, len);
		assert_int_equal(codec_fields_encode_word(fields, phys, n, &w, &sat, &failed), 0);
		codec_word_store(w, b, len);
		assert_memory_equal(a, b, len);
		assert_true(sat == want_sat);
		assert_true(failed == want_failed);
		sets++;
	}
	/* refused: too many fields, or one without a word; nothing written */
	uint64_t w = 7, sat = 1, failed = 1;
	assert_int_equal(codec_fields_encode_word(fields, phys, 65, &w, &sat, &failed), -EINVAL);
	db.messages[0].length = 12;
	codec_field_init(&fields[1], &db, &sigs[1]);
	assert_int_equal(codec_fields_encode_word(fields, phys, 2, &w, &sat, &failed), -EINVAL);
	assert_true(w == 7 && sat == 1 && failed == 1);
	print_message("%u sets compared\n", sets);
}

/* A field of a longer message has no word; the word encoder refuses it. */
static void test_word_refused(void **state)
{
	struct codec_field fl;
	uint64_t w = 0x1122334455667788u;

	(void)state;
	memset(&db, 0, sizeof(db));
	db.n_messages = 1;
	db.n_signals = 1;
	db.signals[0].length = 8;
	db.signals[0].byte_order = DBC_INTEL;
	db.signals[0].factor = 1.0;
	db.signals[0].mux_parent = -1;
	db.messages[0].length = 12;
	codec_field_init(&fl, &db, &db.signals[0]);
	assert_false(fl.word);
	assert_int_equal(codec_field_encode_word(&fl, 1.0, &w), -EINVAL);
	assert_int_equal(codec_field_get_word(&fl, w, 12, &w), -EINVAL);
	assert_true(w == 0x1122334455667788u);
	db.messages[0].length = 8;
	codec_field_init(&fl, &db, &db.signals[0]);
	assert_true(fl.word);
	assert_int_equal(codec_field_encode_word(&fl, 1.0, &w), 0);
	assert_true(w == 0x1122334455667701u);
}

int main(int argc, char **argv)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_bits_round_trip),
		cmocka_unit_test(test_bytewise_matches_bitwise),
		cmocka_unit_test(test_physical_round_trip),
		cmocka_unit_test(test_float_round_trip),
		cmocka_unit_test(test_rounding),
		cmocka_unit_test(test_saturation),
		cmocka_unit_test(test_message_round_trip),
		cmocka_unit_test(test_field_matches_codec),
		cmocka_unit_test(test_word_refused),
		cmocka_unit_test(test_fields_match_field),
		cmocka_unit_test(test_word_every_geometry),
		cmocka_unit_test(test_word_gripd_dbc),
		cmocka_unit_test(test_word_vw_mqb_dbc),
	};

	if (argc > 1)
		shared_dir = argv[1];
	return cmocka_run_group_tests(tests, setup_seed, NULL);
}
