/* Signal codec: raw bits and physical values of DBC signals in a CAN payload.
 * The service decodes and encodes through codec_field (each signal's place
 * worked out once), the same as codec_decode_bits and codec_encode; the
 * bit-level functions (codec_get_bits, codec_sign_extend,
 * codec_raw_integer, codec_present) are public all the same as the DBC
 * codec API of the installed libgripd, and test_codec/test_dbc check each
 * against cantools. */
#ifndef GRIPD_CODEC_H
#define GRIPD_CODEC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/dbc.h"

/* codec_encode's positive return: the value lay outside the signal's raw
 * range and the nearest end of the range was sent instead. */
#define CODEC_SATURATED 1

/* The raw bits of sig in data (len bytes), zero-extended, as the frame holds
 * them (Intel or Motorola per can.md's rule). No frame-length policy: only
 * -EMSGSIZE if the signal's bits lie past len. */
int codec_get_bits(const struct dbc_signal *sig, const uint8_t *data, size_t len, uint64_t *ret_bits);

/* Write the low sig->length bits of bits into data, other bits untouched;
 * -EMSGSIZE if the signal's bits lie past len. */
int codec_put_bits(const struct dbc_signal *sig, uint64_t bits, uint8_t *data, size_t len);

/* The same two one bit at a time (codec_get_bits/codec_put_bits move whole
 * runs of a byte): the reference test_codec checks them against. */
int codec_get_bits_bitwise(const struct dbc_signal *sig, const uint8_t *data, size_t len, uint64_t *ret_bits);
int codec_put_bits_bitwise(const struct dbc_signal *sig, uint64_t bits, uint8_t *data, size_t len);

/* Two's-complement sign extension of a length-bit field (1..64). */
int64_t codec_sign_extend(uint64_t bits, unsigned length);

/* The raw value as the integer VAL_ tables name: sign-extended for a signed
 * signal, else the bits (an unsigned 64-bit value above INT64_MAX wraps, as
 * no value table can name it). Meaningless for float signals. */
int64_t codec_raw_integer(const struct dbc_signal *sig, uint64_t bits);

/* The raw value as a number: the unsigned or sign-extended integer, or the
 * IEEE float32/float64 the bits hold. Exact for integers up to 2^53. */
double codec_raw_value(const struct dbc_signal *sig, uint64_t bits);

/* Physical value of raw bits: raw * factor + offset (like cantools: the raw
 * value itself when factor is 1 and offset 0). */
double codec_physical(const struct dbc_signal *sig, uint64_t bits);

/* Is sig present in this payload? 1 yes, 0 no (its multiplexer holds another
 * value, at any level of nesting), or negative errno as codec_decode. */
int codec_present(const struct dbc *db, const struct dbc_signal *sig, const uint8_t *data, size_t len);

/* Decode sig from a frame of its message: -EMSGSIZE if len is shorter than
 * the message's length (a short frame updates nothing, opendbc #3403),
 * -ENODATA if the signal's multiplexer does not select it; otherwise 0 and
 * the raw bits / physical value. */
int codec_decode_bits(const struct dbc *db, const struct dbc_signal *sig, const uint8_t *data, size_t len,
		      uint64_t *ret_bits);
int codec_decode(const struct dbc *db, const struct dbc_signal *sig, const uint8_t *data, size_t len,
		 double *ret_physical);

/* Physical value to raw bits: (phys - offset) / factor, rounded half to even
 * (as cantools' round()), saturated to the raw range of the signal. Float
 * signals take the quotient itself (float32: rounded to float, saturated to
 * +-FLT_MAX). Returns 0, CODEC_SATURATED, or -EDOM for a NaN into an
 * integer signal or a zero factor. */
int codec_to_bits(const struct dbc_signal *sig, double physical, uint64_t *ret_bits);

/* Encode a physical value into data (len must cover the message; other bits
 * are untouched): 0, CODEC_SATURATED, or negative errno (-EMSGSIZE, -EDOM;
 * data untouched then). Multiplexing is the caller's: encode the
 * multiplexer's value too. */
int codec_encode(const struct dbc *db, const struct dbc_signal *sig, double physical, uint8_t *data, size_t len);

/* A signal's place in its message worked out once, for the steady loop
 * (the service decodes and encodes the same signals frame after frame):
 * codec_field_get and codec_field_encode give the same bits, data and
 * returns as codec_decode_bits and codec_encode on the same signal
 * (test_codec compares them), without finding the message's length and the
 * first byte and bit of the signal on each call. db and sig outlive it. */
/* An integer signal's raw range, for encoding (codec_field). */
struct codec_int_range {
	double lo, hi_excl;       /* raw values in [lo, hi_excl) are sent as they are */
	uint64_t bits_lo, bits_hi; /* the bits sent below and above */
	uint64_t mask;            /* the field's bits */
	bool is_signed;
};

struct codec_field {
	const struct dbc *db;
	const struct dbc_signal *sig;
	uint16_t msg_len; /* bytes: a shorter frame is -EMSGSIZE */
	uint16_t need;    /* one past the last byte the signal touches */
	uint16_t byte;    /* where value bit 0 is: byte, bit (0 = least significant) */
	uint8_t bit;
	int8_t step;      /* the byte of the next run of bits: +1 Intel, -1 Motorola */
	struct codec_int_range range; /* integer signals */
	/* The message as one 64-bit word (codec_field_encode_word): frame byte
	 * k is bits 8k..8k+7 of the word. An Intel field is the value shifted
	 * up by word_shift; a Motorola one runs the other way through the
	 * bytes, so it is the value shifted up in the byte-swapped word. */
	bool word;          /* the message (and so the signal) fits: msg_len <= 8 */
	bool word_swap;     /* Motorola */
	uint8_t word_shift;
	uint8_t word_kind;  /* enum codec_word_kind: how the value becomes bits */
	uint64_t word_mask; /* the field's bits in the word */
	double offset, factor; /* the signal's, beside the rest */
};

/* How codec_field_encode_word turns a value into bits, chosen once. */
enum codec_word_kind {
	CODEC_WORD_REFUSED,  /* a zero factor: -EDOM */
	CODEC_WORD_INT_50,   /* an integer field of up to 50 bits: raw values
			      * that matter lie within +-2^50, rounded with one
			      * add and subtract (codec.c) */
	CODEC_WORD_INT,      /* a wider integer field */
	CODEC_WORD_FLOAT,    /* float32 / float64 */
	CODEC_WORD_X_MAX,
	CODEC_WORD_INVALID = -1
};

/* sig must be one of db's signals. */
void codec_field_init(struct codec_field *ret, const struct dbc *db, const struct dbc_signal *sig);

/* As codec_decode_bits(fl->db, fl->sig, ...). */
int codec_field_get(const struct codec_field *fl, const uint8_t *data, size_t len, uint64_t *ret_bits);

/* As codec_encode(fl->db, fl->sig, ...). */
int codec_field_encode(const struct codec_field *fl, double physical, uint8_t *data, size_t len);

/* The frame of a message of up to 8 bytes as one word and back: byte k is
 * bits 8k..8k+7; bytes from len on read as 0 and are not written. */
uint64_t codec_word_load(const uint8_t *data, size_t len);
void codec_word_store(uint64_t word, uint8_t *data, size_t len);

/* As codec_field_encode(fl, physical, data, fl->msg_len) on the frame
 * *word holds (the same returns, and the same bits of the frame), for a
 * field with fl->word set: the service encodes every signal of a message
 * into one word and stores its bytes once. The general encoder stays the
 * reference (test_codec compares the two). -EINVAL without fl->word. */
int codec_field_encode_word(const struct codec_field *fl, double physical, uint64_t *word);

/* As codec_field_get(fl, data, len, ...) with word = codec_word_load(data,
 * len), for a field with fl->word and no multiplexer (a frame's fields
 * then come out of one load): the same returns and bits; -EINVAL for a
 * field without word or a multiplexed one. */
int codec_field_get_word(const struct codec_field *fl, uint64_t word, size_t len, uint64_t *ret_bits);

/* codec_field_get_word, and of the bits codec_raw_value and codec_physical
 * (the same values) in the same call: a sensor's reading is one call.
 * Outputs untouched on failure. */
int codec_field_value_word(const struct codec_field *fl, uint64_t word, size_t len, uint64_t *ret_bits,
			   double *ret_raw, double *ret_physical);

/* codec_field_encode_word on fields[i] with physical[i] for i in 0..n, in
 * that order (a later field's bits over an earlier one's): the same word,
 * and bit i of *ret_saturated / *ret_failed set where field i's call
 * would have returned CODEC_SATURATED / a negative errno. Returns 0, or
 * -EINVAL (nothing written) for n > 64 or a field without word. */
int codec_fields_encode_word(const struct codec_field *fields, const double *physical, unsigned n,
			     uint64_t *word, uint64_t *ret_saturated, uint64_t *ret_failed);

#endif
