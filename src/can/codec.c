/* Signal codec: bit extraction and insertion, sign extension, scaling, rounding, saturation. */
#include "gripd/codec.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <string.h>

/* Frame bit of the signal's value bit i (0 = least significant), in the
 * numbering of can.md: frame bit k is byte k/8, bit k%8.
 * Intel: value bit i is frame bit start + i.
 * Motorola: the start bit is the MSB; with msb = 8*(start/8) + 7 - start%8
 * the signal covers big-endian indices msb..msb+len-1, and big-endian index b
 * is byte b/8, bit 7 - b%8. Value bit i sits at big-endian index msb+len-1-i. */
static unsigned frame_bit(const struct dbc_signal *sig, unsigned i)
{
	if (sig->byte_order == DBC_INTEL)
		return sig->start_bit + i;
	unsigned msb = 8u * (sig->start_bit / 8u) + 7u - sig->start_bit % 8u;
	unsigned b = msb + sig->length - 1u - i;
	return 8u * (b / 8u) + 7u - b % 8u;
}

/* One past the last payload byte the signal touches. */
static size_t bytes_needed(const struct dbc_signal *sig)
{
	unsigned end;
	if (sig->byte_order == DBC_INTEL) {
		end = sig->start_bit + sig->length; /* bits */
	} else {
		unsigned msb = 8u * (sig->start_bit / 8u) + 7u - sig->start_bit % 8u;
		end = msb + sig->length;
	}
	return (end + 7u) / 8u;
}

/* Byte-wise: the value's bits run through the frame in runs of whole
 * bytes or less. Value bit 0 sits at frame bit frame_bit(sig, 0); the next
 * value bits go up within that byte to its bit 7, then on to bit 0 of the
 * next byte: byte + 1 for Intel, byte - 1 for Motorola (its big-endian
 * indices fall as the value bits rise, and bit 7 - b%8 rises with them).
 * So each run is one shift and mask of one byte, the same bits as
 * frame_bit() names one at a time (test_codec compares both on every
 * start, length and byte order). */
static void first_run(const struct dbc_signal *sig, int *ret_byte, int *ret_step, unsigned *ret_bit)
{
	unsigned k = frame_bit(sig, 0);

	*ret_byte = (int)(k / 8u);
	*ret_bit = k % 8u;
	*ret_step = sig->byte_order == DBC_INTEL ? 1 : -1;
}

/* The bytes of a value that spans several, gathered into one word: byte k
 * of the run (data[byte + k * step]) as bits 8k..8k+7, so that the value is
 * the word shifted down by bit. Only where bit + length < 64 (nb <= 8). */
static uint64_t gather(const uint8_t *data, int byte, int step, unsigned nb)
{
	uint64_t w = 0;
	unsigned k;

	for (k = 0; k < nb; k++, byte += step)
		w |= (uint64_t)data[byte] << (8u * k);
	return w;
}

static void scatter(uint8_t *data, int byte, int step, unsigned nb, uint64_t w)
{
	unsigned k;

	for (k = 0; k < nb; k++, byte += step)
		data[byte] = (uint8_t)(w >> (8u * k));
}

/* The value's length bits from value bit 0 at data[byte] bit bit on, a
 * run per byte touched, the next byte at byte + step. */
static inline uint64_t get_runs(const uint8_t *data, int byte, int step, unsigned bit, unsigned length)
{
	uint64_t v = 0;
	unsigned i = 0;

	if (bit + length <= 8u) /* one run */
		return ((unsigned)data[byte] >> bit) & ((1u << length) - 1u);
	if (bit + length < 64u) /* the bytes as one word */
		return (gather(data, byte, step, (bit + length + 7u) / 8u) >> bit) &
		       ((UINT64_C(1) << length) - 1u);
	while (i < length) {
		unsigned n = 8u - bit;
		if (n > length - i)
			n = length - i;
		v |= (uint64_t)(((unsigned)data[byte] >> bit) & ((1u << n) - 1u)) << i;
		i += n;
		bit = 0;
		byte += step;
	}
	return v;
}

/* get_runs' inverse: the low length bits of bits into the same places,
 * every other bit untouched. */
static inline void put_runs(uint8_t *data, int byte, int step, unsigned bit, unsigned length, uint64_t bits)
{
	unsigned i = 0;

	if (bit + length <= 8u) {
		/* one run: most signals (status bits, bytes) lie in one byte */
		unsigned mask = ((1u << length) - 1u) << bit;
		data[byte] = (uint8_t)(((unsigned)data[byte] & ~mask) | ((unsigned)(bits << bit) & mask));
		return;
	}
	if (bit + length < 64u) { /* the bytes as one word */
		unsigned nb = (bit + length + 7u) / 8u;
		uint64_t mask = ((UINT64_C(1) << length) - 1u) << bit;
		uint64_t w = gather(data, byte, step, nb);

		scatter(data, byte, step, nb, (w & ~mask) | ((bits << bit) & mask));
		return;
	}
	while (i < length) {
		unsigned n = 8u - bit;
		if (n > length - i)
			n = length - i;
		unsigned mask = ((1u << n) - 1u) << bit;
		unsigned run = (unsigned)((bits >> i) << bit) & mask;
		data[byte] = (uint8_t)(((unsigned)data[byte] & ~mask) | run);
		i += n;
		bit = 0;
		byte += step;
	}
}

int codec_get_bits(const struct dbc_signal *sig, const uint8_t *data, size_t len, uint64_t *ret_bits)
{
	if (bytes_needed(sig) > len)
		return -EMSGSIZE;
	unsigned bit;
	int byte, step;

	first_run(sig, &byte, &step, &bit);
	*ret_bits = get_runs(data, byte, step, bit, sig->length);
	return 0;
}

int codec_put_bits(const struct dbc_signal *sig, uint64_t bits, uint8_t *data, size_t len)
{
	if (bytes_needed(sig) > len)
		return -EMSGSIZE;
	unsigned bit;
	int byte, step;

	first_run(sig, &byte, &step, &bit);
	put_runs(data, byte, step, bit, sig->length, bits);
	return 0;
}

/* One bit at a time, as frame_bit() numbers them: the reference. */
int codec_get_bits_bitwise(const struct dbc_signal *sig, const uint8_t *data, size_t len, uint64_t *ret_bits)
{
	if (bytes_needed(sig) > len)
		return -EMSGSIZE;
	uint64_t v = 0;
	for (unsigned i = 0; i < sig->length; i++) {
		unsigned k = frame_bit(sig, i);
		v |= (uint64_t)(((unsigned)data[k / 8u] >> (k % 8u)) & 1u) << i;
	}
	*ret_bits = v;
	return 0;
}

int codec_put_bits_bitwise(const struct dbc_signal *sig, uint64_t bits, uint8_t *data, size_t len)
{
	if (bytes_needed(sig) > len)
		return -EMSGSIZE;
	for (unsigned i = 0; i < sig->length; i++) {
		unsigned k = frame_bit(sig, i);
		uint8_t mask = (uint8_t)(1u << (k % 8u));
		if ((bits >> i) & 1u)
			data[k / 8u] = (uint8_t)(data[k / 8u] | mask);
		else
			data[k / 8u] = (uint8_t)(data[k / 8u] & ~mask);
	}
	return 0;
}

int64_t codec_sign_extend(uint64_t bits, unsigned length)
{
	if (length >= 64u)
		return (int64_t)bits; /* two's complement on every target we build for */
	uint64_t sign = UINT64_C(1) << (length - 1u);
	uint64_t field = bits & ((UINT64_C(1) << length) - 1u);
	/* (field ^ sign) - sign is the sign-extended value, computed without
	 * shifting into the sign bit */
	return (int64_t)(field ^ sign) - (int64_t)sign;
}

int64_t codec_raw_integer(const struct dbc_signal *sig, uint64_t bits)
{
	if (sig->is_signed)
		return codec_sign_extend(bits, sig->length);
	return (int64_t)bits;
}

static inline double raw_value(const struct dbc_signal *sig, uint64_t bits)
{
	if (sig->value_type == DBC_VALUE_FLOAT32) {
		uint32_t w = (uint32_t)bits;
		float f;
		memcpy(&f, &w, sizeof(f));
		return (double)f;
	}
	if (sig->value_type == DBC_VALUE_FLOAT64) {
		double d;
		memcpy(&d, &bits, sizeof(d));
		return d;
	}
	if (sig->is_signed)
		return (double)codec_sign_extend(bits, sig->length);
	return (double)bits;
}

double codec_raw_value(const struct dbc_signal *sig, uint64_t bits)
{
	return raw_value(sig, bits);
}

static inline double physical_of_raw(const struct dbc_signal *sig, double raw)
{
	if (sig->factor == 1.0 && sig->offset == 0.0)
		return raw;
	double scaled = raw * sig->factor; /* two statements: no fused multiply-add */
	return scaled + sig->offset;
}

double codec_physical(const struct dbc_signal *sig, uint64_t bits)
{
	return physical_of_raw(sig, raw_value(sig, bits));
}

/* Does the raw value of a multiplexer select sig? */
static bool selects(const struct dbc *db, const struct dbc_signal *sig, uint64_t mux_bits)
{
	const struct dbc_signal *mux = &db->signals[sig->mux_parent];
	uint64_t v = mux_bits;
	if (mux->is_signed) {
		int64_t sv = codec_sign_extend(mux_bits, mux->length);
		if (sv < 0)
			return false; /* indices are non-negative */
		v = (uint64_t)sv;
	}
	if (sig->n_ranges == 0)
		return v == sig->mux_value;
	for (uint32_t i = sig->first_range; i < sig->first_range + sig->n_ranges; i++)
		if (v >= db->ranges[i].lo && v <= db->ranges[i].hi)
			return true;
	return false;
}

int codec_present(const struct dbc *db, const struct dbc_signal *sig, const uint8_t *data, size_t len)
{
	const struct dbc_message *msg = &db->messages[sig->message];
	if (len < msg->length)
		return -EMSGSIZE;
	const struct dbc_signal *s = sig;
	for (unsigned depth = 0; s->mux_parent >= 0; depth++) {
		uint64_t bits;
		if (depth >= DBC_MAX_MUX_DEPTH)
			return -ELOOP; /* the parser rejects such chains */
		int r = codec_get_bits(&db->signals[s->mux_parent], data, len, &bits);
		if (r < 0)
			return r;
		if (!selects(db, s, bits))
			return 0;
		s = &db->signals[s->mux_parent];
	}
	return 1;
}

int codec_decode_bits(const struct dbc *db, const struct dbc_signal *sig, const uint8_t *data, size_t len,
		      uint64_t *ret_bits)
{
	int r = codec_present(db, sig, data, len);
	if (r < 0)
		return r;
	if (r == 0)
		return -ENODATA;
	return codec_get_bits(sig, data, len, ret_bits);
}

int codec_decode(const struct dbc *db, const struct dbc_signal *sig, const uint8_t *data, size_t len,
		 double *ret_physical)
{
	uint64_t bits;
	int r = codec_decode_bits(db, sig, data, len, &bits);
	if (r < 0)
		return r;
	*ret_physical = codec_physical(sig, bits);
	return 0;
}

/* 2^n for n in 0..64, exactly as ldexp(1.0, n) gives it: a power of two
 * converts to double without rounding, and 2^64 is written out. */
static double pow2(unsigned n)
{
	return n < 64u ? (double)(UINT64_C(1) << n) : 0x1p64;
}

/* An integer signal's raw range: [lo, hi_excl) as doubles (both exact, the
 * maximum beyond 2^53 compared as the next power of two), the bits sent
 * at each end, and the field's mask. */
static void int_range(const struct dbc_signal *sig, struct codec_int_range *ret)
{
	unsigned n = sig->length;

	ret->is_signed = sig->is_signed;
	ret->mask = n >= 64u ? UINT64_MAX : (UINT64_C(1) << n) - 1u;
	if (sig->is_signed) {
		ret->lo = -pow2(n - 1u);
		ret->hi_excl = pow2(n - 1u);
		ret->bits_lo = (uint64_t)(n >= 64u ? INT64_MIN : -((int64_t)1 << (n - 1u))) & ret->mask;
		ret->bits_hi = (uint64_t)(n >= 64u ? INT64_MAX : ((int64_t)1 << (n - 1u)) - 1) & ret->mask;
	} else {
		ret->lo = 0.0;
		ret->hi_excl = pow2(n);
		ret->bits_lo = 0;
		ret->bits_hi = ret->mask;
	}
}

/* A raw value to an integer signal's bits: rounded half to even (the
 * default rounding mode, as Python's round()), saturated to the range. */
static int int_to_bits(const struct codec_int_range *r, double raw, uint64_t *ret_bits)
{
	if (isnan(raw))
		return -EDOM;
	raw = nearbyint(raw);
	if (raw < r->lo) {
		*ret_bits = r->bits_lo;
		return CODEC_SATURATED;
	}
	if (raw >= r->hi_excl) {
		*ret_bits = r->bits_hi;
		return CODEC_SATURATED;
	}
	*ret_bits = r->is_signed ? (uint64_t)(int64_t)raw & r->mask : (uint64_t)raw;
	return 0;
}

/* A raw value to a float signal's bits: float64 the value itself, float32
 * rounded to float and saturated to +-FLT_MAX. */
static int float_to_bits(const struct dbc_signal *sig, double raw, uint64_t *ret_bits)
{
	int sat = 0;

	if (sig->value_type == DBC_VALUE_FLOAT64) {
		uint64_t b;
		memcpy(&b, &raw, sizeof(b));
		*ret_bits = b;
		return 0;
	}
	if (raw > (double)FLT_MAX) {
		raw = (double)FLT_MAX;
		sat = CODEC_SATURATED;
	} else if (raw < -(double)FLT_MAX) {
		raw = -(double)FLT_MAX;
		sat = CODEC_SATURATED;
	}
	float f = (float)raw;
	uint32_t w;
	memcpy(&w, &f, sizeof(w));
	*ret_bits = w;
	return sat;
}

int codec_to_bits(const struct dbc_signal *sig, double physical, uint64_t *ret_bits)
{
	struct codec_int_range r;

	if (sig->factor == 0.0)
		return -EDOM;
	double raw = (physical - sig->offset) / sig->factor;

	if (sig->value_type != DBC_VALUE_INTEGER)
		return float_to_bits(sig, raw, ret_bits);
	int_range(sig, &r);
	return int_to_bits(&r, raw, ret_bits);
}

int codec_encode(const struct dbc *db, const struct dbc_signal *sig, double physical, uint8_t *data, size_t len)
{
	const struct dbc_message *msg = &db->messages[sig->message];
	if (len < msg->length)
		return -EMSGSIZE;
	uint64_t bits;
	int r = codec_to_bits(sig, physical, &bits);
	if (r < 0)
		return r;
	int w = codec_put_bits(sig, bits, data, len);
	return w < 0 ? w : r;
}

/* The word's bytes the other way round: a Motorola field, contiguous in the
 * big-endian word (frame byte 0 most significant), placed in the
 * little-endian one. */
static inline uint64_t swap_bytes(uint64_t x)
{
#if defined(__GNUC__) || defined(__clang__)
	return __builtin_bswap64(x);
#else
	x = ((x & UINT64_C(0x00FF00FF00FF00FF)) << 8) | ((x >> 8) & UINT64_C(0x00FF00FF00FF00FF));
	x = ((x & UINT64_C(0x0000FFFF0000FFFF)) << 16) | ((x >> 16) & UINT64_C(0x0000FFFF0000FFFF));
	return (x << 32) | (x >> 32);
#endif
}

/* Where the field lies in the message's word. Intel: value bit i is frame
 * bit start + i, which is word bit start + i. Motorola: value bit i is at
 * big-endian index msb + len - 1 - i (frame_bit()), which is bit
 * 63 - (msb + len - 1 - i) of the big-endian word: the value shifted up by
 * 64 - (msb + len) there, byte-swapped into the little-endian word. */
static void word_place(struct codec_field *ret, const struct dbc_signal *sig)
{
	uint64_t field = ret->range.mask;

	ret->word = ret->msg_len <= 8u && ret->need <= ret->msg_len;
	ret->word_swap = false;
	ret->word_shift = 0;
	ret->word_mask = 0;
	ret->offset = sig->offset;
	ret->factor = sig->factor;
	if (sig->factor == 0.0)
		ret->word_kind = CODEC_WORD_REFUSED;
	else if (sig->value_type != DBC_VALUE_INTEGER)
		ret->word_kind = CODEC_WORD_FLOAT;
	else if (sig->length <= 50u)
		ret->word_kind = CODEC_WORD_INT_50;
	else
		ret->word_kind = CODEC_WORD_INT;
	if (!ret->word)
		return;
	if (sig->byte_order == DBC_INTEL) {
		ret->word_shift = (uint8_t)sig->start_bit;
		ret->word_mask = field << ret->word_shift;
	} else {
		unsigned msb = 8u * (sig->start_bit / 8u) + 7u - sig->start_bit % 8u;

		ret->word_swap = true;
		ret->word_shift = (uint8_t)(64u - (msb + sig->length));
		ret->word_mask = swap_bytes(field << ret->word_shift);
	}
}

void codec_field_init(struct codec_field *ret, const struct dbc *db, const struct dbc_signal *sig)
{
	unsigned bit;
	int byte, step;

	first_run(sig, &byte, &step, &bit);
	ret->db = db;
	ret->sig = sig;
	ret->msg_len = db->messages[sig->message].length;
	ret->need = (uint16_t)bytes_needed(sig);
	ret->byte = (uint16_t)byte;
	ret->bit = (uint8_t)bit;
	ret->step = (int8_t)step;
	int_range(sig, &ret->range);
	word_place(ret, sig);
}

int codec_field_get(const struct codec_field *fl, const uint8_t *data, size_t len, uint64_t *ret_bits)
{
	if (len < fl->msg_len)
		return -EMSGSIZE;
	if (fl->sig->mux_parent >= 0) {
		int r = codec_present(fl->db, fl->sig, data, len);
		if (r < 0)
			return r;
		if (r == 0)
			return -ENODATA;
	}
	if (fl->need > len)
		return -EMSGSIZE;
	*ret_bits = get_runs(data, fl->byte, fl->step, fl->bit, fl->sig->length);
	return 0;
}

int codec_field_encode(const struct codec_field *fl, double physical, uint8_t *data, size_t len)
{
	if (len < fl->msg_len)
		return -EMSGSIZE;
	const struct dbc_signal *sig = fl->sig;
	uint64_t bits;
	int r;

	if (sig->factor == 0.0)
		return -EDOM;
	double raw = (physical - sig->offset) / sig->factor;
	if (sig->value_type == DBC_VALUE_INTEGER)
		r = int_to_bits(&fl->range, raw, &bits);
	else
		r = float_to_bits(sig, raw, &bits);
	if (r < 0)
		return r;
	if (fl->need > len)
		return -EMSGSIZE;
	put_runs(data, fl->byte, fl->step, fl->bit, fl->sig->length, bits);
	return r;
}

uint64_t codec_word_load(const uint8_t *data, size_t len)
{
	uint64_t w = 0;

	if (len >= 8u) { /* the common frame: one load */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
		memcpy(&w, data, sizeof(w));
#else
		for (unsigned k = 0; k < 8u; k++)
			w |= (uint64_t)data[k] << (8u * k);
#endif
		return w;
	}
	for (size_t k = 0; k < len; k++)
		w |= (uint64_t)data[k] << (8u * k);
	return w;
}

int codec_field_value_word(const struct codec_field *fl, uint64_t word, size_t len, uint64_t *ret_bits,
			   double *ret_raw, double *ret_physical)
{
	uint64_t bits;
	int r = codec_field_get_word(fl, word, len, &bits);

	if (r < 0)
		return r;
	*ret_bits = bits;
	*ret_raw = raw_value(fl->sig, bits);
	*ret_physical = physical_of_raw(fl->sig, *ret_raw);
	return 0;
}

int codec_field_get_word(const struct codec_field *fl, uint64_t word, size_t len, uint64_t *ret_bits)
{
	if (!fl->word || fl->sig->mux_parent >= 0)
		return -EINVAL;
	if (len < fl->msg_len)
		return -EMSGSIZE; /* the field lies within the message (word): no other length check */
	if (fl->word_swap)
		word = swap_bytes(word);
	*ret_bits = (word >> fl->word_shift) & fl->range.mask;
	return 0;
}

void codec_word_store(uint64_t word, uint8_t *data, size_t len)
{
	if (len >= 8u) { /* the common frame: one store */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
		memcpy(data, &word, sizeof(word));
#else
		for (unsigned k = 0; k < 8u; k++)
			data[k] = (uint8_t)(word >> (8u * k));
#endif
		return;
	}
	for (size_t k = 0; k < len; k++)
		data[k] = (uint8_t)(word >> (8u * k));
}

/* nearbyint(x) without the library call, where no excess precision can
 * spoil it: below 2^52, adding 2^52 with x's sign leaves no fraction bits,
 * so the sum is x rounded to an integer in the current rounding mode (to
 * even by default, as nearbyint), and taking 2^52 away again is exact; at
 * 2^52 and above (and +-inf) x is an integer already. Only a zero's sign
 * can differ (-0.3 gives +0), which no integer conversion sees. */
static inline double round_to_integer(double x)
{
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD == 0
	if (fabs(x) < 0x1p52) {
		double c = copysign(0x1p52, x);
		return (x + c) - c;
	}
	return x;
#else
	return nearbyint(x);
#endif
}

/* int_to_bits with round_to_integer, and the conversion through int64_t
 * (one instruction) wherever the range allows it. */
static inline int int_to_bits_fast(const struct codec_int_range *r, double raw, uint64_t *ret_bits)
{
	if (isnan(raw))
		return -EDOM;
	raw = round_to_integer(raw);
	if (raw < r->lo) {
		*ret_bits = r->bits_lo;
		return CODEC_SATURATED;
	}
	if (raw >= r->hi_excl) {
		*ret_bits = r->bits_hi;
		return CODEC_SATURATED;
	}
	if (r->hi_excl <= 0x1p63) /* every signed field, unsigned ones up to 63 bits */
		*ret_bits = (uint64_t)(int64_t)raw; /* masked to the field by encode_word */
	else
		*ret_bits = (uint64_t)raw;
	return 0;
}

/* int_to_bits for a field of up to 50 bits, whose range lies within
 * +-2^49 (signed) or [0, 2^50): below 2^51 in magnitude, adding 1.5 * 2^52
 * puts the sum in [2^52, 2^53), where the doubles are the integers, so the
 * sum less 1.5 * 2^52 is the raw value rounded in the current rounding
 * mode (nearbyint) whatever its sign; from 2^51 on the result still lies
 * beyond the same end of the range as the value (the operations are
 * monotonic), which is all saturation looks at; NaN fails both tests. */
static inline int int50_to_bits(const struct codec_int_range *r, double raw, uint64_t *ret_bits)
{
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD == 0
	double x = (raw + 0x1.8p52) - 0x1.8p52;

	if (!(x >= r->lo)) {
		if (isnan(raw))
			return -EDOM;
		*ret_bits = r->bits_lo;
		return CODEC_SATURATED;
	}
	if (x >= r->hi_excl) {
		*ret_bits = r->bits_hi;
		return CODEC_SATURATED;
	}
	*ret_bits = (uint64_t)(int64_t)x; /* masked to the field by encode_word */
	return 0;
#else
	return int_to_bits_fast(r, raw, ret_bits);
#endif
}

/* codec_field_encode_word's work on a word held by value (in a register
 * across a message's fields). */
static inline int encode_word(const struct codec_field *fl, double physical, uint64_t *word)
{
	uint64_t bits, placed;
	double raw;
	int r;

	raw = (physical - fl->offset) / fl->factor;
	if (fl->word_kind == CODEC_WORD_INT_50) /* nearly every field: the test first */
		r = int50_to_bits(&fl->range, raw, &bits);
	else if (fl->word_kind == CODEC_WORD_INT)
		r = int_to_bits_fast(&fl->range, raw, &bits);
	else if (fl->word_kind == CODEC_WORD_FLOAT)
		r = float_to_bits(fl->sig, raw, &bits);
	else
		return -EDOM; /* CODEC_WORD_REFUSED */
	if (r < 0)
		return r;
	placed = (bits & fl->range.mask) << fl->word_shift;
	if (fl->word_swap)
		placed = swap_bytes(placed);
	*word = (*word & ~fl->word_mask) | placed;
	return r;
}

int codec_field_encode_word(const struct codec_field *fl, double physical, uint64_t *word)
{
	if (!fl->word)
		return -EINVAL;
	return encode_word(fl, physical, word);
}

int codec_fields_encode_word(const struct codec_field *fields, const double *physical, unsigned n,
			     uint64_t *word, uint64_t *ret_saturated, uint64_t *ret_failed)
{
	uint64_t w = *word, sat = 0, failed = 0;
	unsigned i;

	if (n > 64u)
		return -EINVAL;
	for (i = 0; i < n; i++) {
		int r;

		if (!fields[i].word)
			return -EINVAL; /* nothing written yet */
		r = encode_word(&fields[i], physical[i], &w);

		if (r == CODEC_SATURATED)
			sat |= UINT64_C(1) << i;
		else if (r < 0)
			failed |= UINT64_C(1) << i;
	}
	*word = w;
	*ret_saturated = sat;
	*ret_failed = failed;
	return 0;
}
