/* Tests of candump log lines: parse, every error with its column, exact round trip, the line reader, the real RAV4 log.
 * Usage: test_candump [SHARED_DIR]  (with it, also round-trips the real log of SHARED_DIR/data/) */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "gripd/candump.h"
#include "test_rng.h"

static const char *shared_dir;

static int parse_str(const char *s, struct candump_line *f, struct diag *e)
{
	return candump_parse(s, strlen(s), f, e);
}

/* Parse, check it formats back to exactly the same text. */
static void roundtrip(const char *s, struct candump_line *f)
{
	char buf[CANDUMP_TEXT_MAX];
	struct diag e;
	int n;

	assert_int_equal(parse_str(s, f, &e), 0);
	n = candump_format(f, buf, sizeof(buf));
	assert_int_equal(n, (int)strlen(s));
	assert_string_equal(buf, s);
}

static void test_parse(void **state)
{
	static const uint8_t d44[] = { 0x2A, 0x36, 0x6C, 0x2B, 0xBA };
	struct candump_line f;
	unsigned k;

	(void)state;
	roundtrip("(1436509052.249713) vcan0 044#2A366C2BBA", &f);
	assert_true(f.frame.time_us == 1436509052249713ull);
	assert_string_equal(f.ifname, "vcan0");
	assert_int_equal(f.frame.id, 0x044);
	assert_int_equal(f.frame.flags, 0);
	assert_int_equal(f.frame.len, 5);
	assert_memory_equal(f.frame.data, d44, sizeof(d44));
	assert_int_equal(f.sec_digits, 10);

	roundtrip("(0000000001.000001) can1 1FFFFFFF#", &f);
	assert_true(f.frame.time_us == 1000001u);
	assert_int_equal(f.frame.flags, CANFRAME_EXTENDED);
	assert_int_equal(f.frame.id, 0x1FFFFFFF);
	assert_int_equal(f.frame.len, 0);

	roundtrip("(7.000000) can0 00000123#DEADBEEF", &f);
	assert_int_equal(f.frame.flags, CANFRAME_EXTENDED);
	assert_int_equal(f.frame.id, 0x123);

	roundtrip("(5.123456) can0 20000004#0000080000000000", &f);
	assert_int_equal(f.frame.flags, CANFRAME_ERROR | CANFRAME_EXTENDED);
	assert_int_equal(f.frame.id, 0x004); /* CAN_ERR_CRTL */
	assert_int_equal(f.frame.len, 8);
	assert_int_equal(f.frame.data[2], 0x08);

	roundtrip("(1.000000) can0 123#R", &f);
	assert_int_equal(f.frame.flags, CANFRAME_REMOTE);
	assert_int_equal(f.frame.len, 0);
	roundtrip("(1.000000) can0 123#R8", &f);
	assert_int_equal(f.frame.flags, CANFRAME_REMOTE);
	assert_int_equal(f.frame.len, 8);

	roundtrip("(1.000000) can0 123#1122334455667788_F", &f);
	assert_int_equal(f.frame.len, 8);
	assert_int_equal(f.frame.len8_dlc, 15);

	roundtrip("(1.000000) can0 123##5000102030405060708090A0B", &f);
	assert_int_equal(f.frame.flags, CANFRAME_FD | CANFRAME_BRS);
	assert_int_equal(f.fd_flags_other, CANDUMP_FD_FDF);
	assert_int_equal(f.frame.len, 12);
	for (k = 0; k < 12; k++)
		assert_int_equal(f.frame.data[k], k);

	roundtrip("(1.000000) can0 123#00 R", &f);
	assert_int_equal(f.dir, 'R');
	roundtrip("(1.000000) can0 123#00 T", &f);
	assert_int_equal(f.dir, 'T');

	/* Lower case in, upper case out; CRLF and LF accepted. */
	assert_int_equal(parse_str("(2.000000) can0 1ab#c0ffee\r\n", &f, NULL), 0);
	assert_int_equal(f.frame.id, 0x1AB);
	assert_int_equal(f.frame.data[0], 0xC0);
	{
		char buf[CANDUMP_TEXT_MAX];

		assert_int_equal(candump_format(&f, buf, sizeof(buf)), 26);
		assert_string_equal(buf, "(2.000000) can0 1AB#C0FFEE");
		/* Too small a buffer: -ENOSPC, exactly one byte more is enough. */
		assert_int_equal(candump_format(&f, buf, 26), -ENOSPC);
		assert_int_equal(candump_format(&f, buf, 27), 26);
	}

	/* Lines canplayer skips. */
	assert_int_equal(parse_str("", &f, NULL), CANDUMP_SKIP);
	assert_int_equal(parse_str("\n", &f, NULL), CANDUMP_SKIP);
	assert_int_equal(parse_str("# recorded on the A9", &f, NULL), CANDUMP_SKIP);
	assert_int_equal(parse_str(" (1.000000) can0 123#00", &f, NULL), CANDUMP_SKIP);
}

static void test_fd_64(void **state)
{
	char line[CANDUMP_TEXT_MAX + 8];
	struct candump_line f;
	struct diag e;
	int n, k;

	(void)state;
	n = snprintf(line, sizeof(line), "(1.000000) can0 12345678##4");
	for (k = 0; k < 64; k++)
		n += snprintf(line + n, sizeof(line) - (size_t)n, "%02X", (unsigned)(255 - k));
	roundtrip(line, &f);
	assert_int_equal(f.frame.len, 64);
	assert_int_equal(f.frame.data[63], 192);

	/* 65 bytes: the 65th is the error, at its column. */
	snprintf(line + n, sizeof(line) - (size_t)n, "AA");
	assert_int_equal(parse_str(line, &f, &e), -ERANGE);
	assert_int_equal(e.column, 28 + 128);
	assert_non_null(strstr(e.msg, "CAN FD frame longer than 64 bytes"));
}

struct bad_line {
	const char *text;
	int ret;
	uint32_t column;
	const char *what;
};

static void test_errors(void **state)
{
	static const struct bad_line cases[] = {
		{ "(", -EINVAL, 2, "expected the timestamp's seconds" },
		{ "(x.000000) can0 123#00", -EINVAL, 2, "expected the timestamp's seconds" },
		{ "(12", -EINVAL, 4, "expected '.'" },
		{ "(12.34) can0 123#00", -EINVAL, 7, "expected 6 digits of microseconds" },
		{ "(12.1234567) can0 123#00", -EINVAL, 11, "expected ')'" },
		{ "(1234567890123.000000) can0 123#00", -ERANGE, 14, "longer than 12 digits" },
		{ "(1.000000)", -EINVAL, 11, "expected a blank after ')'" },
		{ "(1.000000) ", -EINVAL, 12, "expected an interface name" },
		{ "(1.000000) abcdefghijklmnop 123#00", -ERANGE, 12, "interface name longer than 15" },
		{ "(1.000000) can0", -EINVAL, 16, "expected a CAN id" },
		{ "(1.000000) can0 123", -EINVAL, 20, "expected '#' after the id" },
		{ "(1.000000) can0 12G#00", -EINVAL, 19, "expected a hex digit or '#' in the id, got 'G'" },
		{ "(1.000000) can0 1234#00", -EINVAL, 17, "expected 3 (standard) or 8 (extended) hex digits of id, got 4" },
		{ "(1.000000) can0 #00", -EINVAL, 17, "got 0" },
		{ "(1.000000) can0 800#00", -ERANGE, 17, "standard id 0x800 above 0x7FF" },
		{ "(1.000000) can0 40000000#00", -ERANGE, 17, "above 0x1FFFFFFF" },
		{ "(1.000000) can0 A0000001#00", -ERANGE, 17, "bits above CAN_ERR_FLAG" },
		{ "(1.000000) can0 123#123", -EINVAL, 24, "odd number of hex digits" },
		{ "(1.000000) can0 123#1G", -EINVAL, 22, "expected the second hex digit of byte 0, got 'G'" },
		{ "(1.000000) can0 123#12G4", -EINVAL, 23, "expected a hex digit or end of line, got 'G'" },
		{ "(1.000000) can0 123#112233445566778899", -ERANGE, 37, "classic frame longer than 8 bytes" },
		{ "(1.000000) can0 123##", -EINVAL, 22, "expected the CAN FD flags" },
		{ "(1.000000) can0 123##0112233445566778899", -ERANGE, 41, "CAN FD length 9 is not one of" },
		{ "(1.000000) can0 20000004##0", -EINVAL, 26, "an error frame cannot be CAN FD" },
		{ "(1.000000) can0 123#R9", -ERANGE, 22, "remote frame length 9 over 8" },
		{ "(1.000000) can0 123#RR", -EINVAL, 22, "expected end of line, got 'R'" },
		{ "(1.000000) can0 123#1122_F", -EINVAL, 25, "needs 8 data bytes, got 2" },
		{ "(1.000000) can0 123#1122334455667788_8", -EINVAL, 38, "expected a raw DLC 9..F" },
		{ "(1.000000) can0 123#1122334455667788_", -EINVAL, 38, "expected a raw DLC 9..F" },
		{ "(1.000000) can0 123#00 X", -EINVAL, 23, "expected a hex digit or end of line, got 0x20" },
		{ "(1.000000) can0 123#00 ", -EINVAL, 23, "end of line" },
		{ "(1.000000) can0 123#00#11", -EINVAL, 23, "got '#'" },
	};
	struct candump_line f, before;
	struct diag e;
	size_t i;

	(void)state;
	memset(&before, 0x5A, sizeof(before));
	for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		memcpy(&f, &before, sizeof(f));
		memset(&e, 0, sizeof(e));
		assert_int_equal(parse_str(cases[i].text, &f, &e), cases[i].ret);
		print_message("case %zu: '%s': col %u: %s\n", i, cases[i].text, e.column, e.msg);
		assert_int_equal(e.column, cases[i].column);
		assert_non_null(strstr(e.msg, cases[i].what));
		assert_int_equal(e.code, cases[i].ret);
		assert_true(e.line == 0 && e.file[0] == '\0'); /* a line alone has no place in a file */
		assert_memory_equal(&f, &before, sizeof(f)); /* untouched on failure */
	}
}

static void test_nul_bytes(void **state)
{
	static const char data_nul[] = "(1.000000) can0 123#00\0";
	static const char if_nul[] = "(1.000000) ca\0 123#00";
	struct candump_line f;
	struct diag e;

	(void)state;
	assert_int_equal(candump_parse(data_nul, sizeof(data_nul) - 1, &f, &e), -EINVAL);
	assert_int_equal(e.column, 23);
	assert_non_null(strstr(e.msg, "got 0x00"));
	assert_int_equal(candump_parse(if_nul, sizeof(if_nul) - 1, &f, &e), -EINVAL);
	assert_int_equal(e.column, 14);
	assert_non_null(strstr(e.msg, "byte 0x00 in the interface name"));
}

/* Every byte value in a data digit's place and in an id digit's place:
 * the hex digits (0-9, A-F, a-f, by <ctype.h>'s isxdigit in the C locale)
 * read as their value, every other byte refused. */
static void test_every_byte_as_hex_digit(void **state)
{
	struct candump_line f;
	struct diag e;
	unsigned c;

	(void)state;
	for (c = 0; c < 256u; c++) {
		char data_line[] = "(1.000000) can0 123#A?";
		char id_line[] = "(1.000000) can0 12?#00";
		unsigned v = c <= '9' ? c - '0' : (c | 0x20u) - 'a' + 10u;
		int hex = isxdigit((int)c) != 0;

		data_line[21] = (char)c;
		id_line[18] = (char)c;
		if (hex) {
			assert_int_equal(candump_parse(data_line, sizeof(data_line) - 1, &f, &e), 0);
			assert_int_equal(f.frame.len, 1);
			assert_int_equal(f.frame.data[0], 0xA0u | v);
			assert_int_equal(candump_parse(id_line, sizeof(id_line) - 1, &f, &e), 0);
			assert_int_equal(f.frame.id, 0x120u | v);
		} else {
			assert_true(candump_parse(data_line, sizeof(data_line) - 1, &f, &e) < 0);
			assert_true(candump_parse(id_line, sizeof(id_line) - 1, &f, &e) < 0);
		}
	}
}

static void test_format_rejects(void **state)
{
	struct candump_line f;
	char buf[CANDUMP_TEXT_MAX];

	(void)state;
	assert_int_equal(parse_str("(1.000000) can0 123#00", &f, NULL), 0);
	f.frame.len = 9;
	assert_int_equal(candump_format(&f, buf, sizeof(buf)), -EINVAL);
	f.frame.len = 1;
	f.frame.id = 0x800;
	assert_int_equal(candump_format(&f, buf, sizeof(buf)), -EINVAL);
	f.frame.id = 0x123;
	f.frame.flags |= CANFRAME_FD;
	f.frame.len = 9;
	assert_int_equal(candump_format(&f, buf, sizeof(buf)), -EINVAL);
	f.frame.len = 12;
	assert_true(candump_format(&f, buf, sizeof(buf)) > 0);
	f.ifname[0] = '\0';
	assert_int_equal(candump_format(&f, buf, sizeof(buf)), -EINVAL);
}

static void assert_frame_equal(const struct candump_line *a, const struct candump_line *b)
{
	assert_true(a->frame.time_us == b->frame.time_us);
	assert_int_equal(a->frame.id, b->frame.id);
	assert_int_equal(a->frame.flags, b->frame.flags);
	assert_int_equal(a->frame.len, b->frame.len);
	assert_int_equal(a->frame.len8_dlc, b->frame.len8_dlc);
	assert_int_equal(a->fd_flags_other, b->fd_flags_other);
	assert_int_equal(a->sec_digits, b->sec_digits);
	assert_int_equal(a->dir, b->dir);
	assert_string_equal(a->ifname, b->ifname);
	if (!(a->frame.flags & CANFRAME_REMOTE))
		assert_memory_equal(a->frame.data, b->frame.data, a->frame.len);
}

/* Random frames of every kind: format -> parse -> format gives the same text
 * and the same frame. */
static void test_random_roundtrip(void **state)
{
	static const uint8_t fd_lens[] = { 0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64 };
	unsigned seed = (unsigned)time(NULL);
	int iter;

	(void)state;
	print_message("seed %u\n", seed);
	srand(seed);
	for (iter = 0; iter < 20000; iter++) {
		struct candump_line f, g;
		char a[CANDUMP_TEXT_MAX], b[CANDUMP_TEXT_MAX];
		struct diag e;
		int kind = rand() % 5, n, k;

		memset(&f, 0, sizeof(f));
		f.frame.time_us = ((uint64_t)rand() << 20 ^ (uint64_t)rand()) % UINT64_C(1000000000000000000);
		f.sec_digits = (uint8_t)(rand() % 2 ? 10 : 0);
		snprintf(f.ifname, sizeof(f.ifname), "%s%d", rand() % 2 ? "can" : "vcan", rand() % 100);
		if (rand() % 2)
			f.frame.flags |= CANFRAME_EXTENDED;
		f.frame.id = (uint32_t)rand() &
			     ((f.frame.flags & CANFRAME_EXTENDED) ? CANFRAME_EFF_MAX : CANFRAME_SFF_MAX);
		if (kind == 0) { /* classic */
			f.frame.len = (uint8_t)(rand() % 9);
			if (f.frame.len == 8 && rand() % 2)
				f.frame.len8_dlc = (uint8_t)(9 + rand() % 7);
		} else if (kind == 1) { /* FD, every flags nibble */
			unsigned nibble = (unsigned)rand() % 16u;

			f.frame.flags |= CANFRAME_FD;
			if (nibble & CANDUMP_FD_BRS)
				f.frame.flags |= CANFRAME_BRS;
			if (nibble & CANDUMP_FD_ESI)
				f.frame.flags |= CANFRAME_ESI;
			f.fd_flags_other = (uint8_t)(nibble & ~(CANDUMP_FD_BRS | CANDUMP_FD_ESI));
			f.frame.len = fd_lens[rand() % 16];
		} else if (kind == 2) { /* remote */
			f.frame.flags |= CANFRAME_REMOTE;
			f.frame.len = (uint8_t)(rand() % 9);
		} else if (kind == 3) { /* error */
			f.frame.flags |= CANFRAME_ERROR | CANFRAME_EXTENDED;
			f.frame.len = 8;
		} else {
			f.frame.len = (uint8_t)(rand() % 9);
			f.dir = rand() % 2 ? 'R' : 'T';
		}
		if (!(f.frame.flags & CANFRAME_REMOTE))
			for (k = 0; k < f.frame.len; k++)
				f.frame.data[k] = (uint8_t)rand();
		n = candump_format(&f, a, sizeof(a));
		assert_true(n > 0);
		if (candump_parse(a, (size_t)n, &g, &e) != 0) {
			print_message("seed %u iter %d: '%s': col %u %s\n", seed, iter, a, e.column, e.msg);
			fail();
		}
		if (f.sec_digits == 0)
			f.sec_digits = g.sec_digits; /* the parser records the width it saw */
		assert_frame_equal(&f, &g);
		assert_int_equal(candump_format(&g, b, sizeof(b)), n);
		assert_string_equal(a, b);
	}
}

/* candump_format against the format written out with printf: random
 * lines of every kind (time and padding, interface, standard, extended and
 * error ids, classic, raw DLC, FD with every flags nibble, remote, mark). */
static void test_format_printf(void **state)
{
	static const uint8_t fd_lens[] = { 0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64 };
	unsigned seed = (unsigned)time(NULL);
	int iter;

	(void)state;
	print_message("seed %u\n", seed);
	srand(seed);
	for (iter = 0; iter < 50000; iter++) {
		struct candump_line l;
		struct canframe *f = &l.frame;
		char got[CANDUMP_TEXT_MAX], want[2 * CANDUMP_TEXT_MAX];
		int kind = rand() % 5, n = 0, k;
		unsigned long long sec;

		memset(&l, 0, sizeof(l));
		switch (iter < 72 ? 4 : rand() % 4) {
		case 4: { /* first the seconds either side of each power of ten, 1 to 10^11 */
			uint64_t p10 = 1;

			for (k = 0; k < iter / 6; k++)
				p10 *= 10u;
			f->time_us = (p10 + (uint64_t)(iter % 3) - 1u) * 1000000u + (uint64_t)rand() % 1000000u;
			if (iter % 6 >= 3) /* and the microseconds' ends */
				f->time_us = f->time_us / 1000000u * 1000000u + (iter % 2 ? 999999u : 0u);
			break;
		}
		case 0: f->time_us = (uint64_t)rand() % 2000000u; break;
		case 1: f->time_us = UINT64_C(999999999999999999) - (uint64_t)rand() % 1000u; break;
		default: f->time_us = ((uint64_t)rand() << 24 ^ (uint64_t)rand()) % UINT64_C(1000000000000000); break;
		}
		sec = (unsigned long long)(f->time_us / 1000000u);
		l.sec_digits = (uint8_t)(rand() % 3 ? 0 : rand() % (CANDUMP_SEC_DIGITS_MAX + 1));
		snprintf(l.ifname, sizeof(l.ifname), "%s%d", rand() % 2 ? "can" : "vcan", rand() % 1000);
		if (rand() % 2)
			f->flags |= CANFRAME_EXTENDED;
		f->id = ((uint32_t)rand() << 8 ^ (uint32_t)rand()) &
			(f->flags & CANFRAME_EXTENDED ? CANFRAME_EFF_MAX : CANFRAME_SFF_MAX);
		if (kind == 0) {
			f->len = (uint8_t)(rand() % 9);
			if (f->len == 8 && rand() % 2)
				f->len8_dlc = (uint8_t)(9 + rand() % 7);
		} else if (kind == 1) {
			unsigned nibble = (unsigned)rand() % 16u;

			f->flags |= CANFRAME_FD;
			if (nibble & CANDUMP_FD_BRS)
				f->flags |= CANFRAME_BRS;
			if (nibble & CANDUMP_FD_ESI)
				f->flags |= CANFRAME_ESI;
			l.fd_flags_other = (uint8_t)(nibble & ~(CANDUMP_FD_BRS | CANDUMP_FD_ESI));
			f->len = fd_lens[rand() % 16];
		} else if (kind == 2) {
			f->flags |= CANFRAME_REMOTE;
			f->len = (uint8_t)(rand() % 9);
		} else if (kind == 3) {
			f->flags |= CANFRAME_ERROR | CANFRAME_EXTENDED;
			f->len = 8;
		} else {
			f->len = (uint8_t)(rand() % 9);
		}
		if (rand() % 4 == 0 && !(f->flags & CANFRAME_FD) && !(f->flags & CANFRAME_ERROR))
			l.dir = rand() % 2 ? 'R' : 'T';
		if (!(f->flags & CANFRAME_REMOTE))
			for (k = 0; k < f->len; k++)
				f->data[k] = (uint8_t)rand();

		n += snprintf(want + n, sizeof(want) - (size_t)n, "(%0*llu.%06u) %s ", (int)l.sec_digits, sec,
			      (unsigned)(f->time_us % 1000000u), l.ifname);
		if (f->flags & CANFRAME_EXTENDED)
			n += snprintf(want + n, sizeof(want) - (size_t)n, "%08X",
				      (unsigned)(f->id | (f->flags & CANFRAME_ERROR ? CANDUMP_ERR_FLAG : 0u)));
		else
			n += snprintf(want + n, sizeof(want) - (size_t)n, "%03X", (unsigned)f->id);
		n += snprintf(want + n, sizeof(want) - (size_t)n, "#");
		if (f->flags & CANFRAME_FD)
			n += snprintf(want + n, sizeof(want) - (size_t)n, "#%X",
				      (unsigned)l.fd_flags_other | (f->flags & CANFRAME_BRS ? CANDUMP_FD_BRS : 0u) |
					      (f->flags & CANFRAME_ESI ? CANDUMP_FD_ESI : 0u));
		if (f->flags & CANFRAME_REMOTE) {
			n += snprintf(want + n, sizeof(want) - (size_t)n, "R");
			if (f->len)
				n += snprintf(want + n, sizeof(want) - (size_t)n, "%u", (unsigned)f->len);
		} else {
			for (k = 0; k < f->len; k++)
				n += snprintf(want + n, sizeof(want) - (size_t)n, "%02X", (unsigned)f->data[k]);
			if (f->len8_dlc)
				n += snprintf(want + n, sizeof(want) - (size_t)n, "_%X", (unsigned)f->len8_dlc);
		}
		if (l.dir)
			n += snprintf(want + n, sizeof(want) - (size_t)n, " %c", l.dir);
		k = candump_format(&l, got, sizeof(got));
		if (k != n || strcmp(got, want) != 0) {
			print_message("seed %u iter %d: got %d '%s', want %d '%s'\n", seed, iter, k, got, n, want);
			fail();
		}
	}
}

/* A set formatted at once gives the lines candump_format gives each frame
 * on the set's line (its time, interface, mark), each with its line end;
 * too small a buffer is -ENOSPC with the buffer untouched, a bad frame
 * anywhere -EINVAL. */
static void test_format_set(void **state)
{
	static const uint8_t fd_lens[] = { 0, 1, 8, 12, 64 };
	unsigned seed = (unsigned)time(NULL);
	int iter;

	(void)state;
	print_message("seed %u\n", seed);
	srand(seed);
	for (iter = 0; iter < 5000; iter++) {
		static char want[9 * CANDUMP_TEXT_MAX + 1], got[9 * CANDUMP_TEXT_MAX + 1];
		struct canframe set[9];
		struct candump_line l, one;
		size_t n = (size_t)(rand() % 9), i, w = 0;
		int k, r;

		memset(&l, 0, sizeof(l));
		l.frame.time_us = ((uint64_t)rand() << 20 ^ (uint64_t)rand()) % UINT64_C(1000000000000000000);
		l.sec_digits = (uint8_t)(rand() % 2 ? 10 : 0);
		l.fd_flags_other = (uint8_t)(rand() % 2 ? 0u : (unsigned)(rand() % 16) & ~(unsigned)(CANDUMP_FD_BRS | CANDUMP_FD_ESI));
		l.dir = rand() % 3 == 0 ? 'T' : 0;
		snprintf(l.ifname, sizeof(l.ifname), "%s%d", rand() % 2 ? "can" : "vcan", rand() % 100);
		for (i = 0; i < n; i++) {
			struct canframe *f = &set[i];
			int kind = rand() % 4;

			memset(f, 0, sizeof(*f));
			f->time_us = (uint64_t)rand(); /* not used */
			if (rand() % 2)
				f->flags |= CANFRAME_EXTENDED;
			f->id = (uint32_t)rand() & ((f->flags & CANFRAME_EXTENDED) ? CANFRAME_EFF_MAX : CANFRAME_SFF_MAX);
			if (kind == 0) {
				f->len = (uint8_t)(rand() % 9);
				if (f->len == 8 && rand() % 2)
					f->len8_dlc = (uint8_t)(9 + rand() % 7);
			} else if (kind == 1) {
				f->flags |= CANFRAME_FD | (rand() % 2 ? CANFRAME_BRS : 0) | (rand() % 2 ? CANFRAME_ESI : 0);
				f->len = fd_lens[rand() % 5];
			} else if (kind == 2) {
				f->flags |= CANFRAME_REMOTE;
				f->len = (uint8_t)(rand() % 9);
			} else {
				f->flags |= CANFRAME_ERROR | CANFRAME_EXTENDED;
				f->len = 8;
			}
			if (!(f->flags & CANFRAME_REMOTE))
				for (k = 0; k < f->len; k++)
					f->data[k] = (uint8_t)rand();
			one = l;
			one.frame = *f;
			one.frame.time_us = l.frame.time_us;
			k = candump_format(&one, want + w, sizeof(want) - w);
			assert_true(k > 0);
			w += (size_t)k;
			want[w++] = '\n';
		}
		want[w] = '\0';
		r = candump_format_set(&l, set, n, got, sizeof(got));
		if (r != (int)w || strcmp(got, want) != 0) {
			print_message("seed %u iter %d: %d bytes, expected %zu:\n%s---\n%s", seed, iter, r, w, got,
				      want);
			fail();
		}
		memset(got, 'x', sizeof(got));
		assert_int_equal(candump_format_set(&l, set, n, got, w), -ENOSPC); /* no room for the NUL */
		for (i = 0; i < w; i++)
			assert_int_equal(got[i], 'x');
		assert_int_equal(candump_format_set(&l, set, n, got, w + 1), (int)w);
		if (n > 0) {
			set[rand() % (int)n].len = 65; /* no such length */
			assert_int_equal(candump_format_set(&l, set, n, got, sizeof(got)), -EINVAL);
		}
	}
}

/* The fast path's eight-at-a-time reading against the general parser:
 * every byte value at every position of common lines (seconds of 1 to 14
 * digits, 0 to 8 data bytes, standard and extended ids), each line also
 * cut short by one, ending where the line ends (no NUL after it: ASan in
 * the sanitize build sees a read past it). */
static void test_fast_path_every_byte(void **state)
{
	static const char *const seeds[] = {
		"(1767225600.002000) vcan0 0B1#06002E003D00B6FF",
		"(1767225600.002000) vcan0 18DAF110#06002e003d00b6ff",
		"(5.123456) can0 123#0102030405060708",
		"(12345678.999999) can0 7FF#A0B0C0D0E0F09a9F",
		"(123456789012.000001) c 000#0000000000000000",
		"(1234567890123.000001) c 000#0000000000000000",
		"(12345678901234.000001) c 000#0000000000000000",
		"(1.000000) can0 123#01020304050607",
		"(1.000000) can0 123#",
		"(99999999.000000) vcan0 123#0102",
	};
	unsigned compared = 0, parsed = 0;

	(void)state;
	for (size_t sd = 0; sd < sizeof(seeds) / sizeof(seeds[0]); sd++) {
		size_t n0 = strlen(seeds[sd]);

		for (size_t at = 0; at < n0; at++)
			for (unsigned c = 0; c < 256; c++)
				for (size_t cut = 0; cut < 2; cut++) {
					struct candump_line f, g;
					struct diag e, e2;
					size_t n = n0 - cut;
					char *line = malloc(n); /* exactly the line: a read past it is caught */
					int r, r2;

					assert_non_null(line);
					memcpy(line, seeds[sd], n);
					if (at < n)
						line[at] = (char)c;
					memset(&e, 0, sizeof(e));
					memset(&e2, 0, sizeof(e2));
					r = candump_parse(line, n, &f, &e);
					r2 = candump_parse_reference(line, n, &g, &e2);
					if (r != r2)
						fail_msg("'%.*s': %d, the general parser %d", (int)n, line, r, r2);
					if (r == 0) {
						assert_frame_equal(&f, &g);
						assert_memory_equal(f.frame.data, g.frame.data, sizeof(f.frame.data));
						assert_memory_equal(f.ifname, g.ifname, sizeof(f.ifname));
						parsed++;
					} else if (r < 0) {
						assert_int_equal(e.column, e2.column);
						assert_string_equal(e.msg, e2.msg);
					}
					free(line);
					compared++;
				}
	}
	print_message("%u lines compared, %u parsed\n", compared, parsed);
}

/* Random mutations of valid lines (run under ASan in the sanitize build):
 * every result is a frame that formats and parses back to itself, a skip,
 * or an error whose column lies on the line; and candump_parse (its fast
 * path for common lines) gives what the general parser gives, errors
 * included. */
static void test_mutations(void **state)
{
	static const char *const seeds[] = {
		"(1436509052.249713) vcan0 044#2A366C2BBA",
		"(0000000001.000001) can1 1FFFFFFF#0102030405060708_C",
		"(5.123456) can0 20000004#0000080000000000 R",
		"(1.000000) can0 123##5000102030405060708090A0B",
		"(1.000000) can0 123#R8",
		"(0000046408.584930) can0 18DAF110#0102030405060708",
		"(1.000000) can0 7FF#",
	};
	enum { N_SEEDS = sizeof(seeds) / sizeof(seeds[0]) };
	static const char alphabet[] = "0123456789ABCDEFabcdefRrT#_.() \t\r\n\x01\xff";
	unsigned seed = (unsigned)time(NULL) ^ 0x5bd1e995u;
	unsigned ok = 0, skipped = 0, errors = 0;
	int iter;

	(void)state;
	print_message("seed %u\n", seed);
	srand(seed);
	for (iter = 0; iter < 200000; iter++) {
		char line[CANDUMP_TEXT_MAX + 16], out[CANDUMP_TEXT_MAX];
		struct candump_line f, g;
		struct diag e, e2;
		size_t n;
		int k, edits = 1 + rand() % 3, r, r2;

		memcpy(line, seeds[iter % N_SEEDS], strlen(seeds[iter % N_SEEDS]));
		n = strlen(seeds[iter % N_SEEDS]);
		for (k = 0; k < edits; k++) {
			size_t at = (size_t)rand() % (n + 1);
			char c = alphabet[rand() % (int)(sizeof(alphabet) - 1)];
			int op = rand() % 3;

			if (op == 0 && at < n) { /* replace */
				line[at] = c;
			} else if (op == 1 && n + 1 < sizeof(line)) { /* insert */
				memmove(line + at + 1, line + at, n - at);
				line[at] = c;
				n++;
			} else if (at < n) { /* delete */
				memmove(line + at, line + at + 1, n - at - 1);
				n--;
			}
		}
		memset(&e, 0, sizeof(e));
		r = candump_parse(line, n, &f, &e);
		/* the fast path for common lines agrees with the general parser */
		memset(&e2, 0, sizeof(e2));
		r2 = candump_parse_reference(line, n, &g, &e2);
		if (r2 != r)
			fail_msg("seed %u iter %d: '%.*s': %d, the general parser %d", seed, iter, (int)n, line,
				 r, r2);
		if (r == 0) {
			assert_frame_equal(&f, &g);
			assert_memory_equal(f.frame.data, g.frame.data, sizeof(f.frame.data));
			assert_memory_equal(f.ifname, g.ifname, sizeof(f.ifname));
		} else if (r < 0) {
			assert_int_equal(e.column, e2.column);
			assert_string_equal(e.msg, e2.msg);
		}
		if (r == CANDUMP_SKIP) {
			skipped++;
		} else if (r == 0) {
			ok++;
			k = candump_format(&f, out, sizeof(out));
			if (k < 0 || candump_parse(out, (size_t)k, &g, NULL) != 0)
				fail_msg("seed %u iter %d: '%.*s' parsed but does not format back", seed, iter,
					 (int)n, line);
			assert_frame_equal(&f, &g);
		} else {
			errors++;
			if ((r != -EINVAL && r != -ERANGE) || e.column < 1 || e.column > n + 1 || !e.msg[0])
				fail_msg("seed %u iter %d: '%.*s': ret %d col %u '%s'", seed, iter, (int)n,
					 line, r, e.column, e.msg);
		}
	}
	print_message("%u parsed, %u skipped, %u rejected\n", ok, skipped, errors);
	assert_true(ok > 0 && errors > 0 && skipped > 0);
}

static void test_reader(void **state)
{
	char longline[3 * CANDUMP_LINE_MAX];
	struct candump_reader r;
	struct candump_line f;
	struct diag e;
	FILE *fp = tmpfile();

	(void)state;
	assert_non_null(fp);
	memset(longline, '0', sizeof(longline) - 1);
	longline[sizeof(longline) - 1] = '\0';
	memcpy(longline, "(1.000000) can0 123#", 20);
	fprintf(fp, "# header\n(1.000000) can0 001#01\r\n%s\n\n(2.000000) can0 002#0\n"
		    "(3.000000) can0 003#03", longline);
	rewind(fp);
	candump_reader_init(&r, fp, "reader.log");

	assert_int_equal(candump_read_frame(&r, &f, &e), 1);
	assert_int_equal(f.frame.id, 1);
	assert_int_equal(r.line, 2);
	assert_int_equal(r.skipped, 1);
	assert_int_equal(candump_read_frame(&r, &f, &e), -EMSGSIZE);
	assert_true(e.line == 3);
	assert_non_null(strstr(e.msg, "line longer than"));
	assert_int_equal(candump_read_frame(&r, &f, &e), -EINVAL);
	assert_true(e.line == 5);
	assert_int_equal(e.column, 22);
	assert_string_equal(e.file, "reader.log"); /* the reader names its log */
	assert_int_equal(e.code, -EINVAL);
	{
		char text[DIAG_FILE_MAX + DIAG_MSG_MAX];

		diag_format(&e, text, sizeof(text));
		print_message("%s\n", text);
		assert_true(strncmp(text, "reader.log:5:22: ", 17) == 0);
	}
	assert_int_equal(candump_read_frame(&r, &f, &e), 1);
	assert_int_equal(f.frame.id, 3);
	assert_true(r.line == 6);
	assert_int_equal(candump_read_frame(&r, &f, &e), 0);
	assert_int_equal(r.skipped, 2);
	fclose(fp);

	/* A line of exactly CANDUMP_LINE_MAX bytes is read whole. */
	fp = tmpfile();
	assert_non_null(fp);
	memset(longline, 'x', CANDUMP_LINE_MAX);
	longline[CANDUMP_LINE_MAX] = '\0';
	fprintf(fp, "%s\r\n%s1\n", longline, longline);
	rewind(fp);
	candump_reader_init(&r, fp, "reader.log");
	{
		const char *line;
		size_t len;

		assert_int_equal(candump_read_line(&r, &line, &len), 1);
		assert_int_equal(len, CANDUMP_LINE_MAX);
		assert_int_equal(candump_read_line(&r, &line, &len), -EMSGSIZE);
		assert_int_equal(candump_read_line(&r, &line, &len), 0);
	}
	fclose(fp);
}

/* What candump_read_line must give for text[0, size): the lines split at
 * '\n', one '\r' before it dropped, too long past CANDUMP_LINE_MAX. */
struct ref_line {
	size_t at, len;
	bool too_long;
};

static size_t ref_split(const char *text, size_t size, struct ref_line *ret, size_t max)
{
	size_t n = 0, at = 0, end;

	while (at < size && n < max) {
		const char *nl = memchr(text + at, '\n', size - at);

		end = nl != NULL ? (size_t)(nl - text) : size;
		ret[n].at = at;
		ret[n].len = end - at;
		if (ret[n].len > 0 && text[end - 1] == '\r')
			ret[n].len--;
		ret[n].too_long = ret[n].len > CANDUMP_LINE_MAX;
		n++;
		at = end + 1;
	}
	return n;
}

/* A random log: lines of every length around the limits (empty, one byte
 * short of CANDUMP_LINE_MAX, at it, one over, several blocks long), with
 * "\r\n" ends, NUL bytes and no line end at the end of some. */
static size_t random_log(struct test_rng *rng, char *text, size_t size)
{
	static const size_t lens[] = { 0, 1, 45, CANDUMP_LINE_MAX - 1, CANDUMP_LINE_MAX,
				       CANDUMP_LINE_MAX + 1, CANDUMP_LINE_MAX + 2,
				       CANDUMP_READ_BLOCK - 1, CANDUMP_READ_BLOCK + 7 };
	size_t n = 0;

	while (n + 3 * CANDUMP_READ_BLOCK < size) {
		uint64_t pick = test_rng_u64(rng);
		size_t len = pick % 8 ? 30 + (size_t)(pick >> 8) % 40 : lens[(pick >> 8) % 9], k;

		for (k = 0; k < len; k++) {
			uint64_t c = test_rng_u64(rng) % 64;

			text[n++] = c == 0 ? '\0' : c == 1 ? '\r' : (char)('0' + c % 43);
		}
		if ((pick >> 16) % 4 == 0)
			text[n++] = '\r';
		text[n++] = '\n';
	}
	if (test_rng_u64(rng) % 2)
		text[n++] = 'x'; /* a last line without its line end */
	return n;
}

/* Reads fp to its end and checks every line against the reference. */
static void check_reader(FILE *fp, const char *text, const struct ref_line *ref, size_t n_ref,
			 const char *how)
{
	struct candump_reader *r = malloc(sizeof(*r));
	const char *line;
	size_t len, i = 0;
	int k;

	assert_non_null(r);
	candump_reader_init(r, fp, "blocks.log");
	while ((k = candump_read_line(r, &line, &len)) != 0) {
		assert_true(i < n_ref);
		if (ref[i].too_long) {
			assert_int_equal(k, -EMSGSIZE);
		} else {
			if (k != 1 || len != ref[i].len || memcmp(line, text + ref[i].at, len) != 0)
				print_message("%s: line %zu (%zu bytes at %zu) read wrong\n", how, i + 1,
					      ref[i].len, ref[i].at);
			assert_int_equal(k, 1);
			assert_int_equal(len, ref[i].len);
			assert_memory_equal(line, text + ref[i].at, len);
		}
		i++;
		assert_true(r->line == i);
	}
	assert_int_equal(i, n_ref);
	assert_int_equal(candump_read_line(r, &line, &len), 0); /* and stays at the end */
	free(r);
}

/* The block reader against a plain split of the same bytes, from a file,
 * from a stream without a descriptor (fmemopen: fread) and from a pipe that
 * the writer fills in random pieces (read returns part lines). */
static void test_reader_blocks(void **state)
{
	enum { LOG_MAX = 12 * CANDUMP_READ_BLOCK, REF_MAX = LOG_MAX };
	struct test_rng rng = { test_seed("test_reader_blocks", (uint64_t)time(NULL)) };
	char *text = malloc(LOG_MAX);
	struct ref_line *ref = malloc(REF_MAX * sizeof(*ref));
	size_t size, n_ref, n_long = 0, i;
	int fds[2];
	pid_t pid;
	FILE *fp;

	(void)state;
	assert_non_null(text);
	assert_non_null(ref);
	size = random_log(&rng, text, LOG_MAX);
	n_ref = ref_split(text, size, ref, REF_MAX);
	for (i = 0; i < n_ref; i++)
		n_long += ref[i].too_long;
	print_message("%zu bytes, %zu lines, %zu too long\n", size, n_ref, n_long);
	assert_true(n_long > 0 && n_long < n_ref);

	fp = tmpfile();
	assert_non_null(fp);
	assert_int_equal(fwrite(text, 1, size, fp), size);
	rewind(fp);
	check_reader(fp, text, ref, n_ref, "file");
	fclose(fp);

	fp = fmemopen(text, size, "r");
	assert_non_null(fp);
	check_reader(fp, text, ref, n_ref, "fmemopen");
	fclose(fp);

	/* Under qemu-user (the cross variants set GRIPD_UNDER_EMULATOR) the
	 * writer never starts: a forked child, and a thread tried instead,
	 * both spun before their first write (qemu-aarch64 7.2, seen in CI);
	 * the native variants read the pipe. */
	if (getenv("GRIPD_UNDER_EMULATOR")) {
		print_message("pipe: not run under the emulator\n");
		free(ref);
		free(text);
		return;
	}
	assert_int_equal(pipe(fds), 0);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		size_t at = 0;

		close(fds[0]);
		while (at < size) {
			size_t piece = 1 + (size_t)(test_rng_u64(&rng) % 700);

			if (piece > size - at)
				piece = size - at;
			if (write(fds[1], text + at, piece) != (ssize_t)piece)
				_exit(1);
			at += piece;
		}
		_exit(0);
	}
	close(fds[1]);
	fp = fdopen(fds[0], "r");
	assert_non_null(fp);
	check_reader(fp, text, ref, n_ref, "pipe");
	fclose(fp);
	waitpid(pid, NULL, 0);
	free(ref);
	free(text);
}

/* Every line of the real RAV4 log parses and formats back byte for byte. */
static void test_rav4_log(void **state)
{
	char path[1024], buf[CANDUMP_TEXT_MAX];
	struct candump_reader r;
	struct candump_line f;
	struct diag e;
	const char *line;
	size_t len;
	uint64_t frames = 0, last_ts = 0, backwards = 0, kinematics = 0;
	FILE *fp;
	int k;

	(void)state;
	if (!shared_dir)
		skip();
	snprintf(path, sizeof(path), "%s/data/toyota_rav4_2017/comma2k19_rav4_2018-08-02_seg40_can0.log",
		 shared_dir);
	fp = fopen(path, "r");
	if (!fp)
		print_message("cannot open %s\n", path);
	assert_non_null(fp);
	candump_reader_init(&r, fp, "reader.log");
	while ((k = candump_read_line(&r, &line, &len)) == 1) {
		k = candump_parse(line, len, &f, &e);
		if (k != 0) {
			print_message("%s:%llu:%u: %s\n", path, (unsigned long long)r.line, e.column, e.msg);
			fail();
		}
		k = candump_format(&f, buf, sizeof(buf));
		if (k != (int)len || memcmp(buf, line, len) != 0) {
			print_message("%s:%llu: '%.*s' formats as '%s'\n", path,
				      (unsigned long long)r.line, (int)len, line, buf);
			fail();
		}
		if (f.frame.time_us < last_ts)
			backwards++;
		last_ts = f.frame.time_us;
		if (f.frame.id == 0x024)
			kinematics++;
		frames++;
	}
	assert_int_equal(k, 0);
	fclose(fp);
	print_message("%llu frames round-tripped byte for byte (%llu KINEMATICS, %llu timestamps going back)\n",
		      (unsigned long long)frames, (unsigned long long)kinematics,
		      (unsigned long long)backwards);
	assert_true(frames == 53800); /* the count the README gives */
	assert_true(kinematics > 4000); /* 83 Hz for a minute */
}

int main(int argc, char **argv)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_parse),
		cmocka_unit_test(test_fd_64),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_nul_bytes),
		cmocka_unit_test(test_every_byte_as_hex_digit),
		cmocka_unit_test(test_format_rejects),
		cmocka_unit_test(test_random_roundtrip),
		cmocka_unit_test(test_format_printf),
		cmocka_unit_test(test_format_set),
		cmocka_unit_test(test_fast_path_every_byte),
		cmocka_unit_test(test_mutations),
		cmocka_unit_test(test_reader),
		cmocka_unit_test(test_reader_blocks),
		cmocka_unit_test(test_rav4_log),
	};

	if (argc > 1)
		shared_dir = argv[1];
	return cmocka_run_group_tests(tests, NULL, NULL);
}
