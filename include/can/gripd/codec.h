/* Signal codec: raw bits and physical values of DBC signals in a CAN payload.
 * The service decodes through codec_decode* and encodes through
 * codec_encode; the bit-level functions (codec_get_bits, codec_sign_extend,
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

#endif
