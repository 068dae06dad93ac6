/* candump -l log lines: a strict parser with column-precise errors, the exact inverse formatter, a line reader. */
#include "gripd/candump.h"

#include <errno.h>
#include <stdarg.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>

static const char hex_upper[] = "0123456789ABCDEF";

/* A line's diagnostic: no file and line 0 (the reader adds them). */
static int __attribute__((format(printf, 4, 5)))
fail(struct diag *err, int r, uint32_t column, const char *fmt, ...)
{
	va_list ap;

	if (err) {
		diag_clear(err);
		err->column = column;
		err->code = r;
		va_start(ap, fmt);
		vsnprintf(err->msg, sizeof(err->msg), fmt, ap);
		va_end(ap);
	}
	return r;
}

/* A hex digit's value plus one, 0 for every other byte: one lookup per
 * digit instead of three range tests. */
static const uint8_t hex_plus1[256] = {
	['0'] = 1, ['1'] = 2, ['2'] = 3, ['3'] = 4, ['4'] = 5, ['5'] = 6, ['6'] = 7, ['7'] = 8,
	['8'] = 9, ['9'] = 10,
	['A'] = 11, ['B'] = 12, ['C'] = 13, ['D'] = 14, ['E'] = 15, ['F'] = 16,
	['a'] = 11, ['b'] = 12, ['c'] = 13, ['d'] = 14, ['e'] = 15, ['f'] = 16,
};

/* The value of a hex digit, -1 for any other byte. */
static int hex_val(char c)
{
	return (int)hex_plus1[(unsigned char)c] - 1;
}

static bool is_digit(char c)
{
	return c >= '0' && c <= '9';
}

static bool is_blank(char c)
{
	return c == ' ' || c == '\t';
}

/* A byte for a message: 'c' or 0xNN (a static buffer per call site is not
 * needed: the result is copied by the caller's vsnprintf right away). */
struct shown {
	char text[8];
};

static struct shown show_byte(char c)
{
	struct shown r;

	if ((unsigned char)c > 0x20 && (unsigned char)c < 0x7f)
		snprintf(r.text, sizeof(r.text), "'%c'", c);
	else
		snprintf(r.text, sizeof(r.text), "0x%02X", (unsigned)(unsigned char)c);
	return r;
}

#define printable(c) (show_byte(c).text)

/* Column of position i (0-based) */
#define COL(i) ((uint32_t)(i) + 1u)

/* Payload hex pairs from s[*pos] up to the first byte that is not a hex
 * digit; stores at most max bytes. The errors are those of a walk pair by
 * pair: at the first pair past max bytes, else at a digit without its
 * second. */
static int parse_data(const char *s, size_t n, size_t *pos, uint8_t *data, unsigned max,
		      const char *kind, unsigned *ret_len, struct diag *err)
{
	size_t start = *pos, i = start;
	unsigned len = 0, hi, lo;

	while (i + 1 < n && (hi = hex_plus1[(unsigned char)s[i]]) != 0 &&
	       (lo = hex_plus1[(unsigned char)s[i + 1]]) != 0) {
		if (len < max)
			data[len] = (uint8_t)((hi - 1u) << 4 | (lo - 1u));
		len++;
		i += 2;
	}
	if (len > max)
		return fail(err, -ERANGE, COL(start + 2u * max), "%s frame longer than %u bytes", kind, max);
	if (i < n && hex_plus1[(unsigned char)s[i]]) { /* a digit without its second */
		if (i + 1 >= n)
			return fail(err, -EINVAL, COL(i + 1),
				    "odd number of hex digits: expected a second digit of byte %u", len);
		return fail(err, -EINVAL, COL(i + 1),
			    "expected the second hex digit of byte %u, got %s", len, printable(s[i + 1]));
	}
	*pos = i;
	*ret_len = len;
	return 0;
}

/* ---- Eight characters at a time (SWAR: the bytes of one 64-bit word,
 * the line's first character in the lowest byte). Only where 8 bytes of the
 * line remain: the line need not end in a NUL or lie in a larger buffer. */

#define ONES UINT64_C(0x0101010101010101)

static uint64_t load8(const char *s)
{
	uint64_t x = 0;

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
	memcpy(&x, s, sizeof(x));
#else
	for (unsigned k = 0; k < 8u; k++)
		x |= (uint64_t)(unsigned char)s[k] << (8u * k);
#endif
	return x;
}

/* The index of the lowest byte of m with a bit set (m != 0). */
static unsigned first_flagged(uint64_t m)
{
#if defined(__GNUC__) || defined(__clang__)
	return (unsigned)__builtin_ctzll(m) / 8u;
#else
	unsigned k = 0;

	while (!(m >> (8u * k) & 0xFFu))
		k++;
	return k;
#endif
}

/* How many of x's bytes, from the first, are decimal digits (0..8). With
 * t = x ^ '0' per byte a digit is a byte of 0..9; t + 6 has its high
 * nibble set exactly where t > 9, as t itself where t > 15. A byte of t
 * from 0xFA on carries into the next byte, which lies after the first
 * non-digit and does not count. */
static unsigned digit_run(uint64_t x)
{
	uint64_t t = x ^ (0x30u * ONES);
	uint64_t bad = ((t + 6u * ONES) | t) & (0xF0u * ONES);

	return bad ? first_flagged(bad) : 8u;
}

/* The value of the first n (1..8) digits of x, whose bytes are digits. */
static uint64_t digits_value(uint64_t x, unsigned n)
{
	uint64_t v = (x ^ (0x30u * ONES)) << (8u * (8u - n)); /* leading zeros for the missing */

	v = (v * 10u + (v >> 8)) & UINT64_C(0x00FF00FF00FF00FF);  /* pairs */
	v = (v * 100u + (v >> 16)) & UINT64_C(0x0000FFFF0000FFFF); /* fours */
	return (v * 10000u + (v >> 32)) & UINT64_C(0xFFFFFFFF);
}

/* Bytes in [lo, hi] of a word whose bytes are below 0x80: bit 7 set there.
 * Adding 0x80 - lo (or 0x7F - hi) leaves each byte below 0x100: no carry. */
static uint64_t bytes_in(uint64_t x, unsigned lo, unsigned hi)
{
	return (x + (0x80u - lo) * ONES) & ~(x + (0x7Fu - hi) * ONES) & (0x80u * ONES);
}

/* Eight hex digits as four bytes (the first pair the lowest byte), or
 * false if any of the eight is not one. */
static bool hex8(uint64_t x, uint32_t *ret)
{
	uint64_t y = x | (0x20u * ONES); /* 'A'..'F' as 'a'..'f' */
	uint64_t nib, v;

	if (x & (0x80u * ONES))
		return false;
	if ((bytes_in(x, '0', '9') | bytes_in(y, 'a', 'f')) != 0x80u * ONES)
		return false;
	/* a digit's value: its low nibble, plus 9 for a letter (bit 6) */
	nib = (x & (0x0Fu * ONES)) + 9u * (x >> 6 & ONES);
	v = (nib << 4 | nib >> 8) & UINT64_C(0x00FF00FF00FF00FF);
	v = (v | v >> 8) & UINT64_C(0x0000FFFF0000FFFF);
	*ret = (uint32_t)(v | v >> 16);
	return true;
}

/* The common line, "(sec.usec) ifname III#DD..." (or 8 digits of id) with
 * single blanks, a classic data frame of a standard or extended id and no
 * mark, read in one pass without the general parser's bookkeeping. s[0] is
 * '(' and the line end is off. Returns 0 with *ret filled as the general
 * parser fills it, or 1 (*ret untouched) for any other line, which the
 * general parser then reads, errors and all (test_candump compares both). */
static int parse_common(const char *s, size_t n, struct candump_line *ret)
{
	uint64_t sec = 0, usec = 0, w = 0; /* w: the data bytes, byte k as bits 8k.. */
	size_t i = 1, dot, ifname, iflen, id_at, rest;
	uint32_t id = 0;
	unsigned d, k, hi, digits, bad;
	uint8_t flags = 0;

	static const uint64_t pow10[9] = { 1u, 10u, 100u, 1000u, 10000u, 100000u, 1000000u, 10000000u,
					   100000000u };

	/* eight digits at a time while eight bytes remain (more than 12 are
	 * refused below, so the value's wrap past 19 does not matter) */
	while (i + 8u <= n) {
		uint64_t x = load8(s + i);

		k = digit_run(x);
		if (k > 0)
			sec = sec * pow10[k] + digits_value(x, k);
		i += k;
		if (k < 8u)
			break;
	}
	while (i < n && (d = (unsigned)(unsigned char)s[i] - '0') <= 9u) {
		sec = sec * 10u + d;
		i++;
	}
	dot = i;
	if (dot == 1 || dot - 1 > CANDUMP_SEC_DIGITS_MAX || n - dot < 9 || s[dot] != '.')
		return 1;
	{ /* s[dot + 1 .. dot + 8]: "uuuuuu) " */
		uint64_t x = load8(s + dot + 1);

		if (digit_run(x) < 6u)
			return 1;
		usec = digits_value(x, 6);
	}
	if (s[dot + 7] != ')' || s[dot + 8] != ' ')
		return 1;
	ifname = i = dot + 9;
	while (i < n && (unsigned char)(s[i] - 0x21) < 0x7f - 0x21)
		i++;
	iflen = i - ifname;
	if (iflen == 0 || iflen >= CANDUMP_IFNAME_MAX || i >= n || s[i] != ' ')
		return 1;
	id_at = ++i;
	while (i < n && i - id_at < 9 && (hi = hex_plus1[(unsigned char)s[i]]) != 0) {
		id = id << 4 | (hi - 1u);
		i++;
	}
	digits = (unsigned)(i - id_at);
	if (i >= n || s[i] != '#')
		return 1;
	if (digits == 8) {
		if (id > CANFRAME_EFF_MAX) /* an error frame too: the general parser's */
			return 1;
		flags = CANFRAME_EXTENDED;
	} else if (digits != 3 || id > CANFRAME_SFF_MAX) {
		return 1;
	}
	i++;
	rest = n - i; /* hex pairs to the end, nothing after them */
	if (rest % 2u != 0 || rest > 2u * CANFRAME_CLASSIC_MAX)
		return 1;
	if (rest == 2u * CANFRAME_CLASSIC_MAX) { /* the common frame: 16 digits, 8 at a time */
		uint32_t first, second;

		if (!hex8(load8(s + i), &first) || !hex8(load8(s + i + 8), &second))
			return 1;
		w = (uint64_t)second << 32 | first;
		i += rest;
		rest = 0;
		k = CANFRAME_CLASSIC_MAX;
	} else {
		k = 0;
	}
	for (bad = 0; k < rest / 2u; k++, i += 2) {
		/* a digit's value, or all ones for any other byte (bad then
		 * above 0xFF): one test after the loop */
		unsigned v = (hex_plus1[(unsigned char)s[i]] - 1u) << 4 | (hex_plus1[(unsigned char)s[i + 1]] - 1u);

		bad |= v;
		w |= (uint64_t)(v & 0xFFu) << (8u * k);
	}
	if (bad > 0xFFu)
		return 1;
	/* field by field (a memset of the whole line costs more than the
	 * parse); fixed sizes, so that the copies are a few stores */
	ret->frame.time_us = sec * 1000000u + usec;
	ret->frame.id = id;
	ret->frame.flags = flags;
	ret->frame.len = (uint8_t)k;
	ret->frame.len8_dlc = 0;
	for (d = 0; d < CANFRAME_CLASSIC_MAX; d++)
		ret->frame.data[d] = (uint8_t)(w >> (8u * d)); /* zero past k */
	memset(ret->frame.data + CANFRAME_CLASSIC_MAX, 0, sizeof(ret->frame.data) - CANFRAME_CLASSIC_MAX);
	ret->sec_digits = (uint8_t)(dot - 1);
	ret->fd_flags_other = 0;
	ret->dir = 0;
	memset(ret->ifname, 0, sizeof(ret->ifname));
	memcpy(ret->ifname, s + ifname, iflen);
	return 0;
}

static int parse_general(const char *s, size_t n, struct candump_line *ret, struct diag *err);

/* The line without its line end ("\n", "\r\n"); false for a line to skip. */
static bool line_body(const char *s, size_t *n)
{
	if (*n > 0 && s[*n - 1] == '\n')
		(*n)--;
	if (*n > 0 && s[*n - 1] == '\r')
		(*n)--;
	return *n > 0 && s[0] == '(';
}

int candump_parse(const char *s, size_t n, struct candump_line *ret, struct diag *err)
{
	if (!line_body(s, &n))
		return CANDUMP_SKIP;
	if (parse_common(s, n, ret) == 0)
		return 0;
	return parse_general(s, n, ret, err);
}

int candump_parse_reference(const char *s, size_t n, struct candump_line *ret, struct diag *err)
{
	if (!line_body(s, &n))
		return CANDUMP_SKIP;
	return parse_general(s, n, ret, err);
}

/* The general parser, for a line body that starts with '(' (line_body). */
static int parse_general(const char *s, size_t n, struct candump_line *ret, struct diag *err)
{
	struct candump_line l;
	struct canframe *f = &l.frame;
	uint64_t sec = 0, usec = 0;
	size_t i = 0, start;
	unsigned digits, len = 0, nibble;
	uint32_t id = 0;
	int r;

	memset(&l, 0, sizeof(l));

	/* (sec.usec) */
	i = 1;
	for (start = i; i < n && is_digit(s[i]); i++) {
		if (i - start >= CANDUMP_SEC_DIGITS_MAX)
			return fail(err, -ERANGE, COL(i), "timestamp seconds longer than %d digits",
				    CANDUMP_SEC_DIGITS_MAX);
		sec = sec * 10u + (uint64_t)(s[i] - '0');
	}
	if (i == start)
		return fail(err, -EINVAL, COL(i), "expected the timestamp's seconds (decimal digits)");
	l.sec_digits = (uint8_t)(i - start);
	if (i >= n || s[i] != '.')
		return fail(err, -EINVAL, COL(i), "expected '.' after the timestamp's seconds");
	i++;
	for (start = i; i < n && is_digit(s[i]) && i - start < 6; i++)
		usec = usec * 10u + (uint64_t)(s[i] - '0');
	if (i - start < 6)
		return fail(err, -EINVAL, COL(i), "expected 6 digits of microseconds");
	if (i >= n || s[i] != ')')
		return fail(err, -EINVAL, COL(i), "expected ')' after 6 digits of microseconds");
	i++;
	f->time_us = sec * 1000000u + usec;

	/* interface */
	if (i >= n || !is_blank(s[i]))
		return fail(err, -EINVAL, COL(i), "expected a blank after ')'");
	while (i < n && is_blank(s[i]))
		i++;
	/* up to the first byte that is not printable ASCII (a blank ends the name) */
	for (start = i; i < n && (unsigned char)(s[i] - 0x21) < 0x7f - 0x21; i++)
		;
	if (i < n && !is_blank(s[i]))
		return fail(err, -EINVAL, COL(i), "unexpected byte %s in the interface name",
			    printable(s[i]));
	if (i == start)
		return fail(err, -EINVAL, COL(i), "expected an interface name");
	if (i - start >= CANDUMP_IFNAME_MAX)
		return fail(err, -ERANGE, COL(start), "interface name longer than %d bytes",
			    CANDUMP_IFNAME_MAX - 1);
	memcpy(l.ifname, s + start, i - start);
	while (i < n && is_blank(s[i]))
		i++;

	/* id */
	for (start = i; i < n && hex_val(s[i]) >= 0; i++)
		if (i - start < 8)
			id = id << 4 | (uint32_t)hex_val(s[i]);
	if (i == start && i >= n)
		return fail(err, -EINVAL, COL(i), "expected a CAN id (hex)");
	if (i >= n)
		return fail(err, -EINVAL, COL(i), "expected '#' after the id");
	if (s[i] != '#')
		return fail(err, -EINVAL, COL(i), "expected a hex digit or '#' in the id, got %s",
			    printable(s[i]));
	digits = (unsigned)(i - start);
	if (digits == 3) {
		if (id > CANFRAME_SFF_MAX)
			return fail(err, -ERANGE, COL(start), "standard id 0x%03X above 0x7FF", id);
	} else if (digits == 8) {
		if (id & CANDUMP_ERR_FLAG) {
			if (id & ~(CANDUMP_ERR_FLAG | CANFRAME_EFF_MAX))
				return fail(err, -ERANGE, COL(start),
					    "error frame id 0x%08X has bits above CAN_ERR_FLAG", id);
			f->flags |= CANFRAME_ERROR;
			id &= CANFRAME_EFF_MAX;
		} else if (id > CANFRAME_EFF_MAX) {
			return fail(err, -ERANGE, COL(start), "extended id 0x%08X above 0x1FFFFFFF", id);
		}
		f->flags |= CANFRAME_EXTENDED;
	} else {
		return fail(err, -EINVAL, COL(start),
			    "expected 3 (standard) or 8 (extended) hex digits of id, got %u", digits);
	}
	f->id = id;
	i++; /* '#' */

	if (i < n && s[i] == '#') {
		/* CAN FD: flags nibble, then data */
		i++;
		if (f->flags & CANFRAME_ERROR)
			return fail(err, -EINVAL, COL(i - 1), "an error frame cannot be CAN FD");
		if (i >= n || hex_val(s[i]) < 0)
			return fail(err, -EINVAL, COL(i), "expected the CAN FD flags (one hex digit) after '##'");
		nibble = (unsigned)hex_val(s[i]);
		f->flags |= CANFRAME_FD;
		if (nibble & CANDUMP_FD_BRS)
			f->flags |= CANFRAME_BRS;
		if (nibble & CANDUMP_FD_ESI)
			f->flags |= CANFRAME_ESI;
		l.fd_flags_other = (uint8_t)(nibble & ~(CANDUMP_FD_BRS | CANDUMP_FD_ESI));
		i++;
		r = parse_data(s, n, &i, f->data, CANFRAME_DATA_MAX, "CAN FD", &len, err);
		if (r < 0)
			return r;
		if (!canframe_fd_len_valid(len))
			return fail(err, -ERANGE, COL(i),
				    "CAN FD length %u is not one of 0-8, 12, 16, 20, 24, 32, 48, 64", len);
		f->len = (uint8_t)len;
	} else if (i < n && (s[i] == 'R' || s[i] == 'r')) {
		i++;
		f->flags |= CANFRAME_REMOTE;
		if (i < n && is_digit(s[i])) {
			if (s[i] > '8')
				return fail(err, -ERANGE, COL(i), "remote frame length %c over 8", s[i]);
			f->len = (uint8_t)(s[i] - '0');
			i++;
		}
	} else {
		r = parse_data(s, n, &i, f->data, CANFRAME_CLASSIC_MAX, "classic", &len, err);
		if (r < 0)
			return r;
		f->len = (uint8_t)len;
		if (i < n && s[i] == '_') {
			int dlc;

			i++;
			dlc = i < n ? hex_val(s[i]) : -1;
			if (len != CANFRAME_CLASSIC_MAX)
				return fail(err, -EINVAL, COL(i - 1),
					    "a raw DLC ('_') needs 8 data bytes, got %u", len);
			if (dlc < 9)
				return fail(err, -EINVAL, COL(i), "expected a raw DLC 9..F after '_'");
			f->len8_dlc = (uint8_t)dlc;
			i++;
		}
	}

	/* optional direction mark, then the end */
	if (i + 2 == n && s[i] == ' ' && (s[i + 1] == 'R' || s[i + 1] == 'T')) {
		l.dir = s[i + 1];
		i += 2;
	}
	if (i < n) {
		if ((f->flags & CANFRAME_REMOTE) || f->len8_dlc)
			return fail(err, -EINVAL, COL(i), "expected end of line, got %s",
				    printable(s[i]));
		return fail(err, -EINVAL, COL(i), "expected a hex digit or end of line, got %s",
			    printable(s[i]));
	}
	*ret = l;
	return 0;
}

/* "00" to "FF": a byte's two upper-case hex digits in one lookup (a
 * frame's data is most of its line). */
static const char hex_pairs[] = "000102030405060708090A0B0C0D0E0F101112131415161718191A1B1C1D1E1F"
				"202122232425262728292A2B2C2D2E2F303132333435363738393A3B3C3D3E3F"
				"404142434445464748494A4B4C4D4E4F505152535455565758595A5B5C5D5E5F"
				"606162636465666768696A6B6C6D6E6F707172737475767778797A7B7C7D7E7F"
				"808182838485868788898A8B8C8D8E8F909192939495969798999A9B9C9D9E9F"
				"A0A1A2A3A4A5A6A7A8A9AAABACADAEAFB0B1B2B3B4B5B6B7B8B9BABBBCBDBEBF"
				"C0C1C2C3C4C5C6C7C8C9CACBCCCDCECFD0D1D2D3D4D5D6D7D8D9DADBDCDDDEDF"
				"E0E1E2E3E4E5E6E7E8E9EAEBECEDEEEFF0F1F2F3F4F5F6F7F8F9FAFBFCFDFEFF";

static void put_byte(char *p, uint8_t v)
{
	memcpy(p, &hex_pairs[2u * v], 2);
}

/* len data bytes as hex; a classic frame's 8 written out without a loop
 * (the compiler kept the loop of a fixed 8). */
static size_t put_data(char *p, const uint8_t *data, unsigned len)
{
	unsigned k;

	if (len == 8u) {
		put_byte(p, data[0]);
		put_byte(p + 2, data[1]);
		put_byte(p + 4, data[2]);
		put_byte(p + 6, data[3]);
		put_byte(p + 8, data[4]);
		put_byte(p + 10, data[5]);
		put_byte(p + 12, data[6]);
		put_byte(p + 14, data[7]);
		return 16;
	}
	for (k = 0; k < len; k++)
		put_byte(p + 2u * k, data[k]);
	return 2u * len;
}

/* An id: 3 hex digits (standard) or 8 (extended), a byte at a time after
 * the odd digit of a standard one. */
static size_t put_id(char *p, uint32_t v, bool extended)
{
	if (!extended) {
		p[0] = hex_upper[(v >> 8) & 0xFu];
		put_byte(p + 1, (uint8_t)v);
		return 3;
	}
	put_byte(p, (uint8_t)(v >> 24));
	put_byte(p + 2, (uint8_t)(v >> 16));
	put_byte(p + 4, (uint8_t)(v >> 8));
	put_byte(p + 6, (uint8_t)v);
	return 8;
}

/* "00" to "99": two decimal digits per division. */
static const char digit_pairs[] = "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
				  "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
				  "8081828384858687888990919293949596979899";

static unsigned count_leading_zeros(uint64_t v) /* v != 0 */
{
#if defined(__GNUC__) || defined(__clang__)
	return (unsigned)__builtin_clzll(v);
#else
	unsigned n = 0;

	while (!(v >> 63)) {
		v <<= 1;
		n++;
	}
	return n;
#endif
}

/* v in decimal, left-padded with zeros to width digits: the number of
 * digits counted first, then written from the right two at a time (the
 * padding falls out: v is 0 by then). */
static size_t put_dec(char *p, uint64_t v, unsigned width)
{
	static const uint64_t pow10[20] = {
		1u, 10u, 100u, 1000u, 10000u, 100000u, 1000000u, 10000000u, 100000000u,
		1000000000u, UINT64_C(10000000000), UINT64_C(100000000000), UINT64_C(1000000000000),
		UINT64_C(10000000000000), UINT64_C(100000000000000), UINT64_C(1000000000000000),
		UINT64_C(10000000000000000), UINT64_C(100000000000000000),
		UINT64_C(1000000000000000000), UINT64_C(10000000000000000000),
	};
	unsigned digits, k;

	/* the digits from the bit length (each bit 0.30103 digits, so
	 * 1233 / 4096 of them), then one comparison to correct it */
	digits = v ? ((64u - (unsigned)count_leading_zeros(v)) * 1233u >> 12) + 1u : 1u;
	if (digits < 20u && v >= pow10[digits])
		digits++;
	else if (digits > 1u && v < pow10[digits - 1u])
		digits--;
	if (digits < width)
		digits = width;
	for (k = digits; k >= 2u; k -= 2u) {
		unsigned pair = (unsigned)(v % 100u);

		v /= 100u;
		p[k - 2u] = digit_pairs[2u * pair];
		p[k - 1u] = digit_pairs[2u * pair + 1u];
	}
	if (k == 1u)
		p[0] = (char)('0' + v % 10u);
	return digits;
}

/* The microseconds, 0..999999, as candump writes them: exactly 6 digits,
 * three pairs. */
static size_t put_usec(char *p, uint32_t v)
{
	uint32_t a = v / 10000u, b = v / 100u % 100u, c = v % 100u;

	memcpy(p, &digit_pairs[2u * a], 2);
	memcpy(p + 2, &digit_pairs[2u * b], 2);
	memcpy(p + 4, &digit_pairs[2u * c], 2);
	return 6;
}

int candump_line_set(struct candump_line *ret, const struct canframe *f, const char *ifname)
{
	size_t iflen = strnlen(ifname, CANDUMP_IFNAME_MAX);

	if (iflen == 0 || iflen >= CANDUMP_IFNAME_MAX)
		return -EINVAL;
	memset(ret, 0, sizeof(*ret));
	ret->frame = *f;
	memcpy(ret->ifname, ifname, iflen);
	return 0;
}

/* What candump_format refuses of the line itself (interface, time, mark);
 * *ret_iflen: the interface name's length. */
static int check_line(const struct candump_line *l, size_t *ret_iflen)
{
	const struct canframe *f = &l->frame;
	size_t iflen = strnlen(l->ifname, CANDUMP_IFNAME_MAX);

	if (iflen == 0 || iflen >= CANDUMP_IFNAME_MAX)
		return -EINVAL;
	if (l->sec_digits > CANDUMP_SEC_DIGITS_MAX ||
	    f->time_us / 1000000u >= 1000000000000u /* 10^CANDUMP_SEC_DIGITS_MAX */)
		return -EINVAL;
	if (l->dir && l->dir != 'R' && l->dir != 'T')
		return -EINVAL;
	*ret_iflen = iflen;
	return 0;
}

/* ... and of its frame (length, raw DLC, id). */
static int check_frame(const struct canframe *f)
{
	bool extended = f->flags & CANFRAME_EXTENDED, error = f->flags & CANFRAME_ERROR;
	bool fd = f->flags & CANFRAME_FD, remote = f->flags & CANFRAME_REMOTE;

	if (fd ? (!canframe_fd_len_valid(f->len) || remote || error) : f->len > CANFRAME_CLASSIC_MAX)
		return -EINVAL;
	if (f->len8_dlc && (fd || remote || f->len != CANFRAME_CLASSIC_MAX || f->len8_dlc < 9 ||
			    f->len8_dlc > 15))
		return -EINVAL;
	if (extended ? f->id > CANFRAME_EFF_MAX : (f->id > CANFRAME_SFF_MAX || error))
		return -EINVAL;
	return 0;
}

/* "(sec.usec) ifname " of a checked line; returns its length. */
static size_t put_prefix(char *p, const struct candump_line *l, size_t iflen)
{
	uint64_t t = l->frame.time_us;
	size_t n = 0;

	p[n++] = '(';
	n += put_dec(p + n, t / 1000000u, l->sec_digits);
	p[n++] = '.';
	n += put_usec(p + n, (uint32_t)(t % 1000000u));
	p[n++] = ')';
	p[n++] = ' ';
	memcpy(p + n, l->ifname, iflen);
	n += iflen;
	p[n++] = ' ';
	return n;
}

/* "id#data" and the mark of a checked frame f on line l; returns its length. */
static size_t put_frame(char *p, const struct candump_line *l, const struct canframe *f)
{
	bool extended = f->flags & CANFRAME_EXTENDED, error = f->flags & CANFRAME_ERROR;
	bool fd = f->flags & CANFRAME_FD, remote = f->flags & CANFRAME_REMOTE;
	size_t n = 0;
	unsigned nibble;

	n += put_id(p + n, f->id | (error ? CANDUMP_ERR_FLAG : 0u), extended);
	p[n++] = '#';
	if (fd) {
		nibble = l->fd_flags_other & ~(CANDUMP_FD_BRS | CANDUMP_FD_ESI);
		if (f->flags & CANFRAME_BRS)
			nibble |= CANDUMP_FD_BRS;
		if (f->flags & CANFRAME_ESI)
			nibble |= CANDUMP_FD_ESI;
		p[n++] = '#';
		p[n++] = hex_upper[nibble & 0xFu];
	}
	if (remote) {
		p[n++] = 'R';
		if (f->len)
			p[n++] = (char)('0' + f->len);
	} else {
		n += put_data(p + n, f->data, f->len);
		if (f->len8_dlc) {
			p[n++] = '_';
			p[n++] = hex_upper[f->len8_dlc];
		}
	}
	if (l->dir) {
		p[n++] = ' ';
		p[n++] = l->dir;
	}
	return n;
}

int candump_format(const struct candump_line *l, char *buf, size_t size)
{
	char spare[CANDUMP_TEXT_MAX];
	char *tmp = size >= CANDUMP_TEXT_MAX ? buf : spare; /* buf untouched on -ENOSPC */
	size_t n, iflen;

	if (check_line(l, &iflen) < 0 || check_frame(&l->frame) < 0)
		return -EINVAL;
	n = put_prefix(tmp, l, iflen);
	n += put_frame(tmp + n, l, &l->frame);
	if (n + 1 > size)
		return -ENOSPC;
	if (tmp != buf)
		memcpy(buf, tmp, n);
	buf[n] = '\0';
	return (int)n;
}

/* The length put_frame gives f on l. */
static size_t frame_text_len(const struct candump_line *l, const struct canframe *f)
{
	size_t n = (f->flags & CANFRAME_EXTENDED ? 8u : 3u) + 1u;

	if (f->flags & CANFRAME_FD)
		n += 2u;
	if (f->flags & CANFRAME_REMOTE)
		n += f->len ? 2u : 1u;
	else
		n += 2u * f->len + (f->len8_dlc ? 2u : 0u);
	return n + (l->dir ? 2u : 0u);
}

#define PREFIX_COPY 32
_Static_assert(PREFIX_COPY <= CANDUMP_TEXT_MAX, "the prefix buffer holds PREFIX_COPY bytes");

int candump_format_set(const struct candump_line *l, const struct canframe *frames, size_t n_frames,
		       char *buf, size_t size)
{
	char prefix[CANDUMP_TEXT_MAX];
	size_t n = 0, np, iflen, i, need;

	if (check_line(l, &iflen) < 0 || n_frames > (size_t)INT32_MAX / CANDUMP_TEXT_MAX)
		return -EINVAL;
	np = put_prefix(prefix, l, iflen);
	need = 1; /* the NUL */
	for (i = 0; i < n_frames; i++) {
		if (check_frame(&frames[i]) < 0)
			return -EINVAL;
		need += np + frame_text_len(l, &frames[i]) + 1u;
	}
	if (need > size)
		return -ENOSPC;
	for (i = 0; i < n_frames; i++) {
		/* a fixed 32 bytes where the prefix is shorter and the buffer has
		 * room (the frame's text overwrites the rest): a few moves
		 * instead of a call per line */
		if (np <= PREFIX_COPY && size - n >= PREFIX_COPY)
			memcpy(buf + n, prefix, PREFIX_COPY);
		else
			memcpy(buf + n, prefix, np);
		n += np;
		n += put_frame(buf + n, l, &frames[i]);
		buf[n++] = '\n';
	}
	buf[n] = '\0';
	return (int)n;
}

void candump_reader_init(struct candump_reader *r, FILE *f, const char *name)
{
	r->f = f;
	r->name = name;
	r->line = 0;
	r->skipped = 0;
	r->head = 0;
	r->tail = 0;
}

/* More of the stream after buf[tail], the part not yet returned moved to
 * the block's start first (the caller leaves room). Returns the number of
 * bytes read, 0 at end of file, or -EIO. */
static ssize_t refill(struct candump_reader *r)
{
	size_t keep = r->tail - r->head, room;
	ssize_t got;
	int fd = fileno(r->f);

	if (r->head > 0) {
		memmove(r->buf, r->buf + r->head, keep);
		r->head = 0;
		r->tail = keep;
	}
	room = sizeof(r->buf) - r->tail;
	if (fd >= 0) {
		got = read(fd, r->buf + r->tail, room);
		if (got < 0)
			return -EIO; /* EINTR too: a stop signal ends the read, as getc's would */
	} else {
		got = (ssize_t)fread(r->buf + r->tail, 1, room, r->f);
		if (got == 0 && ferror(r->f))
			return -EIO;
	}
	r->tail += (size_t)got;
	return got;
}

int candump_read_line(struct candump_reader *r, const char **ret_line, size_t *ret_len)
{
	size_t scanned = 0, end, n; /* buf[head, head + scanned) holds no line end */
	bool over = false;
	const char *nl, *line;
	ssize_t got;

	if (r->head == r->tail) {
		got = refill(r);
		if (got <= 0)
			return got < 0 ? -EIO : 0;
	}
	r->line++;
	for (;;) {
		nl = memchr(r->buf + r->head + scanned, '\n', r->tail - r->head - scanned);
		if (nl != NULL)
			break;
		scanned = r->tail - r->head;
		if (scanned > CANDUMP_LINE_MAX + 1u) {
			/* too long whatever follows ("\r" and all): drop what is read of it */
			over = true;
			r->head = r->tail;
			scanned = 0;
		}
		got = refill(r);
		if (got < 0)
			return -EIO;
		if (got == 0)
			break; /* end of file: the last line has no line end */
	}
	end = nl != NULL ? (size_t)(nl - r->buf) : r->tail;
	line = r->buf + r->head;
	n = end - r->head;
	r->head = nl != NULL ? end + 1u : end;
	if (n > 0 && line[n - 1] == '\r')
		n--;
	if (over || n > CANDUMP_LINE_MAX)
		return -EMSGSIZE;
	*ret_line = line;
	*ret_len = n;
	return 1;
}

/* Where the line read last is: the reader's file and line (column and
 * message are the parser's, or set here). */
static void at_line(const struct candump_reader *r, struct diag *err)
{
	if (err) {
		snprintf(err->file, sizeof(err->file), "%s", r->name ? r->name : "");
		err->line = r->line;
	}
}

int candump_read_frame(struct candump_reader *r, struct candump_line *ret, struct diag *err)
{
	const char *line;
	size_t len;
	int k;

	for (;;) {
		k = candump_read_line(r, &line, &len);
		if (k == -EMSGSIZE) {
			fail(err, k, CANDUMP_LINE_MAX + 1u, "line longer than %d bytes", CANDUMP_LINE_MAX);
			at_line(r, err);
			return k;
		}
		if (k <= 0) {
			if (k < 0)
				fail(err, k, 0, "read error");
			at_line(r, err);
			return k;
		}
		k = candump_parse(line, len, ret, err);
		if (k == CANDUMP_SKIP) {
			r->skipped++;
			continue;
		}
		if (k < 0) {
			at_line(r, err);
			return k;
		}
		return 1;
	}
}

int candump_write(FILE *f, const struct candump_line *l)
{
	char buf[CANDUMP_TEXT_MAX];
	int n = candump_format(l, buf, sizeof(buf));

	if (n < 0)
		return n;
	buf[n] = '\n';
	if (fwrite(buf, 1, (size_t)n + 1u, f) != (size_t)n + 1u)
		return -EIO;
	return 0;
}
