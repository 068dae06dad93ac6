/* DBC parser tests: the bugs other parsers shipped (can.md), the constructs real files
 * carry, and malformed inputs with the position and message each must give. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include <errno.h>

#include "gripd/codec.h"
#include "gripd/dbc.h"

static struct dbc db;
static struct diag err;

static int parse(const char *text)
{
	return dbc_parse_buffer(&db, text, strlen(text), "test.dbc", &err);
}

static void parse_ok(const char *text)
{
	int r = parse(text);
	if (r != 0) {
		char msg[512];
		diag_format(&err, msg, sizeof(msg));
		print_error("unexpected parse error %d: %s\n", r, msg);
	}
	assert_int_equal(r, 0);
}

/* The parse must fail with code at line:col with a message containing needle. */
static void expect_error(const char *text, int code, unsigned line, unsigned col, const char *needle)
{
	int r = parse(text);
	char msg[512];
	diag_format(&err, msg, sizeof(msg));
	if (r != code || err.line != line || err.column != col || !strstr(err.msg, needle))
		print_error("got %d \"%s\"; wanted %d at %u:%u with \"%s\"\n", r, msg, code, line, col, needle);
	assert_int_equal(r, code);
	assert_int_equal(err.code, code);
	assert_int_equal(err.line, line);
	assert_int_equal(err.column, col);
	assert_non_null(strstr(err.msg, needle));
	assert_string_equal(err.file, "test.dbc");
	assert_int_equal(db.n_messages, 0); /* emptied on failure */
	assert_int_equal(db.n_signals, 0);
}

static const struct dbc_signal *sig(const char *name)
{
	const struct dbc_signal *s = dbc_find_signal(&db, NULL, name);
	if (!s)
		print_error("no signal %s\n", name);
	assert_non_null(s);
	return s;
}

/* Decode a signal of the parsed file; the frame is the signal's message length. */
static double phys(const char *name, const uint8_t *data)
{
	const struct dbc_signal *s = sig(name);
	double v = 0.0;
	assert_int_equal(codec_decode(&db, s, data, dbc_signal_message(&db, s)->length, &v), 0);
	return v;
}

static uint64_t bits(const char *name, const uint8_t *data)
{
	const struct dbc_signal *s = sig(name);
	uint64_t b = 0;
	assert_int_equal(codec_decode_bits(&db, s, data, dbc_signal_message(&db, s)->length, &b), 0);
	return b;
}

/* ---- regressions: bugs users reported in other parsers (can.md) ---- */

/* cantools #42: Motorola signals crossing or ending on a byte boundary. */
static void test_motorola_byte_boundaries(void **state)
{
	(void)state;
	parse_ok("BO_ 1 M: 8 X\n"
		 " SG_ END : 7|8@0+ (1,0) [0|0] \"\" X\n"     /* byte 0 exactly */
		 " SG_ CROSS : 11|12@0+ (1,0) [0|0] \"\" X\n" /* byte 1 low nibble, byte 2 */
		 " SG_ END2 : 29|6@0+ (1,0) [0|0] \"\" X\n"   /* byte 3 bits 5..0 */
		 " SG_ CROSS3 : 37|20@0+ (1,0) [0|0] \"\" X\n" /* byte 4 bits 5..0, byte 5, byte 6 bits 7..2 */
		 " SG_ LAST : 57|2@0+ (1,0) [0|0] \"\" X\n");  /* byte 7 bits 1..0: the frame's end */
	const uint8_t d[8] = {0xA5, 0x3C, 0x96, 0xE7, 0x5A, 0xC3, 0x81, 0x03};
	assert_int_equal(bits("END", d), 0xA5);
	assert_int_equal(bits("CROSS", d), 0xC96);
	assert_int_equal(bits("END2", d), 0x27);
	assert_int_equal(bits("CROSS3", d), (0x1Au << 14) | (0xC3u << 6) | (0x81u >> 2));
	assert_int_equal(bits("LAST", d), 3);

	/* encoding each back into a zeroed frame gives exactly its bits */
	uint8_t e[8] = {0};
	const char *names[] = {"END", "CROSS", "END2", "CROSS3", "LAST"};
	for (size_t i = 0; i < 5; i++)
		assert_int_equal(codec_encode(&db, sig(names[i]), (double)bits(names[i], d), e, 8), 0);
	const uint8_t want[8] = {0xA5, 0x0C, 0x96, 0x27, 0x1A, 0xC3, 0x80, 0x03};
	assert_memory_equal(e, want, 8);
}

/* cantools #641: signed Motorola signals. */
static void test_signed_motorola(void **state)
{
	(void)state;
	parse_ok("BO_ 37 STEER_ANGLE_SENSOR: 8 XXX\n"
		 " SG_ STEER_ANGLE : 3|12@0- (1.5,0) [-500|500] \"deg\" XXX\n"
		 " SG_ S16 : 23|16@0- (1,0) [0|0] \"\" XXX\n"
		 " SG_ STEER_FRACTION : 39|4@0- (0.1,0) [-0.7|0.7] \"deg\" XXX\n");
	uint8_t d[8] = {0x0F, 0xFF, 0xFF, 0xFE, 0x80, 0, 0, 0};
	assert_true(phys("STEER_ANGLE", d) == -1.5);      /* raw 0xFFF = -1 */
	assert_true(phys("S16", d) == -2.0);              /* 0xFFFE */
	assert_true(phys("STEER_FRACTION", d) == -0.8);   /* 0x8 = -8, * 0.1 */
	d[0] = 0x08;
	d[1] = 0x00;
	assert_true(phys("STEER_ANGLE", d) == -3072.0);   /* 0x800 = -2048 */
	d[0] = 0x07;
	d[1] = 0xFF;
	assert_true(phys("STEER_ANGLE", d) == 3070.5);    /* 0x7FF = 2047 */
}

/* Missing sign extension: Intel signed fields of every width. */
static void test_sign_extension(void **state)
{
	(void)state;
	parse_ok("BO_ 2 I: 8 X\n"
		 " SG_ S12 : 0|12@1- (1,0) [0|0] \"\" X\n"
		 " SG_ S1 : 12|1@1- (1,0) [0|0] \"\" X\n"
		 " SG_ U3 : 13|3@1+ (1,0) [0|0] \"\" X\n"
		 " SG_ S48 : 16|48@1- (1,0) [0|0] \"\" X\n"
		 "BO_ 3 J: 8 X\n"
		 " SG_ S64 : 0|64@1- (1,0) [0|0] \"\" X\n");
	uint8_t d[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
	assert_true(phys("S12", d) == -1.0);
	assert_true(phys("S1", d) == -1.0);
	assert_true(phys("U3", d) == 7.0);
	assert_true(phys("S48", d) == -1.0);
	assert_true(phys("S64", d) == -1.0);
	const uint8_t min12[8] = {0x00, 0x08, 0, 0, 0, 0, 0, 0x80};
	assert_true(phys("S12", min12) == -2048.0);
	assert_true(phys("S48", min12) == -140737488355328.0); /* -2^47 */
	const uint8_t max12[8] = {0xFF, 0x07, 0, 0, 0, 0, 0, 0};
	assert_true(phys("S12", max12) == 2047.0);
	assert_true(phys("S1", max12) == 0.0);
	assert_int_equal(codec_sign_extend(0x800, 12), -2048);
	assert_int_equal(codec_sign_extend(0x7FF, 12), 2047);
	assert_int_equal(codec_sign_extend(1, 1), -1);
	assert_int_equal(codec_sign_extend(UINT64_C(0x8000000000000000), 64), INT64_MIN);
	assert_int_equal(codec_sign_extend(UINT64_C(0x4000000000000000), 63), -(INT64_C(1) << 62));
}

/* Float signals read as integers (SIG_VALTYPE_). */
static void test_float_signals(void **state)
{
	(void)state;
	parse_ok("BO_ 4 F: 12 X\n"
		 " SG_ F32 : 0|32@1- (1,0) [0|0] \"\" X\n"
		 " SG_ F64 : 39|64@0- (2,1) [0|0] \"\" X\n"
		 "SIG_VALTYPE_ 4 F32 : 1;\n"
		 "SIG_VALTYPE_ 4 F64 : 2;\n");
	assert_int_equal(sig("F32")->value_type, DBC_VALUE_FLOAT32);
	assert_int_equal(sig("F64")->value_type, DBC_VALUE_FLOAT64);
	/* 1.5f = 0x3FC00000 little-endian; -2.25 = 0xC002000000000000 big-endian */
	const uint8_t d[12] = {0x00, 0x00, 0xC0, 0x3F, 0xC0, 0x02, 0, 0, 0, 0, 0, 0};
	assert_true(phys("F32", d) == 1.5);
	assert_true(phys("F64", d) == -2.25 * 2.0 + 1.0);
	uint8_t e[12] = {0};
	assert_int_equal(codec_encode(&db, sig("F32"), 1.5, e, 12), 0);
	assert_int_equal(codec_encode(&db, sig("F64"), -3.5, e, 12), 0);
	assert_memory_equal(e, d, 12);
	/* a float type on a signal of the wrong width is rejected where it is declared */
	expect_error("BO_ 4 F: 8 X\n"
		     " SG_ F : 0|16@1- (1,0) [0|0] \"\" X\n"
		     "SIG_VALTYPE_ 4 F : 1;\n",
		     -EINVAL, 3, 20, "expected a 32-bit signal for value type 1: 'F' (line 2) has 16 bits");
}

/* dbc_parser_cpp #28: the BO_ id on the next line (a segfault there). */
static void test_bo_id_on_next_line(void **state)
{
	(void)state;
	parse_ok("BO_\n"
		 "  100 NEXT_LINE:\n"
		 "  8 X\n"
		 " SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n");
	const struct dbc_message *m = dbc_find_message(&db, 100);
	assert_non_null(m);
	assert_string_equal(m->name, "NEXT_LINE");
	assert_int_equal(m->length, 8);
	assert_string_equal(m->transmitter, "X");
	assert_int_equal(m->n_signals, 1);
	assert_int_equal(m->line, 2);
	/* and a BO_ cut off at the end of the file is an error, not a crash */
	expect_error("BO_\n", -EINVAL, 2, 1, "expected a message id");
	expect_error("BO_ 100", -EINVAL, 1, 8, "expected a message name");
	expect_error("BO_ 100 A:", -EINVAL, 1, 11, "expected a message length");
}

/* dbcppp #58: SIG_GROUP_ (a segfault there). */
static void test_sig_group(void **state)
{
	(void)state;
	parse_ok("BO_ 5 G: 8 X\n"
		 " SG_ A : 0|8@1+ (1,0) [0|0] \"\" X\n"
		 " SG_ B : 8|8@1+ (1,0) [0|0] \"\" X\n"
		 "SIG_GROUP_ 5 grp 1 : A B;\n"
		 "SIG_GROUP_ 5 empty 1 :;\n"
		 "SIG_GROUP_ 99 other 1 : X;\n");
	assert_int_equal(db.n_messages, 1);
	assert_int_equal(db.n_signals, 2);
	expect_error("BO_ 5 G: 8 X\n"
		     "SIG_GROUP_ 5 grp 1 : A B\n",
		     -EINVAL, 2, 1, "expected ';' ending this SIG_GROUP_ statement");
}

/* SavvyCAN #158: \r characters (CRLF files, stray CRs). */
static void test_carriage_returns(void **state)
{
	(void)state;
	parse_ok("VERSION \"\"\r\n\r\nNS_ :\r\n\tCM_\r\n\r\nBS_:\r\n\r\nBU_: A B\r\n\r\n"
		 "BO_ 6 CR: 8 A\r\n"
		 " SG_ S : 0|8@1+ (1,0) [0|0] \"u\" B\r\n"
		 " SG_ T : 8|8@1+ (1,0) [0|0] \"\" A,B\r\r\n"
		 "CM_ SG_ 6 S \"two\r\nlines\";\r\n");
	assert_int_equal(db.n_nodes, 2);
	assert_string_equal(db.nodes[1].name, "B");
	assert_string_equal(dbc_text(&db, sig("S")->receivers), "B");
	assert_string_equal(dbc_text(&db, sig("T")->receivers), "A,B");
	assert_string_equal(dbc_text(&db, sig("S")->unit), "u");
	assert_string_equal(dbc_text(&db, sig("S")->comment), "two\r\nlines");
	assert_int_equal(sig("T")->line, 12);
	/* lines are counted at \n: an error after CRLF lines is on the right line */
	expect_error("BO_ 6 CR: 8 A\r\n SG_ S : 0|8@2+ (1,0) [0|0] \"\" B\r\n", -EINVAL, 2, 14,
		     "expected byte order 0 (Motorola) or 1 (Intel)");
}

/* cantools #146: a multiplexer index missing in the file, or a multiplexer
 * value that selects no signal in the frame. */
static void test_missing_multiplexer_index(void **state)
{
	(void)state;
	expect_error("BO_ 7 X: 8 N\n"
		     " SG_ SEL M : 0|8@1+ (1,0) [0|0] \"\" N\n"
		     " SG_ A m : 8|8@1+ (1,0) [0|0] \"\" N\n",
		     -EINVAL, 3, 8, "expected a multiplexer index after 'm'");
	expect_error("BO_ 7 X: 8 N\n"
		     " SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" N\n",
		     -EINVAL, 2, 8, "expected a multiplexer signal (M) in message 'X' (line 1)");
	expect_error("BO_ 7 X: 8 N\n"
		     " SG_ A m1x : 8|8@1+ (1,0) [0|0] \"\" N\n",
		     -EINVAL, 2, 8, "expected a multiplexer indicator (M, m<n> or m<n>M)");

	parse_ok("BO_ 7 X: 8 N\n"
		 " SG_ SEL M : 0|8@1+ (1,0) [0|0] \"\" N\n"
		 " SG_ A m0 : 8|8@1+ (1,0) [0|0] \"\" N\n"
		 " SG_ B m1 : 8|16@1- (1,0) [0|0] \"\" N\n");
	const uint8_t unassigned[8] = {7, 0x12, 0x34, 0, 0, 0, 0, 0};
	double v = -1.0;
	assert_true(phys("SEL", unassigned) == 7.0);
	assert_int_equal(codec_decode(&db, sig("A"), unassigned, 8, &v), -ENODATA);
	assert_int_equal(codec_decode(&db, sig("B"), unassigned, 8, &v), -ENODATA);
	assert_true(v == -1.0); /* untouched */
	assert_int_equal(codec_present(&db, sig("A"), unassigned, 8), 0);
	const uint8_t one[8] = {1, 0x12, 0x34, 0, 0, 0, 0, 0};
	assert_int_equal(codec_decode(&db, sig("A"), one, 8, &v), -ENODATA);
	assert_true(phys("B", one) == 0x3412);
}

/* canmatrix #488: zero-length signals. */
static void test_zero_length_signal(void **state)
{
	(void)state;
	expect_error("BO_ 8 Z: 8 X\n"
		     " SG_ Z : 0|0@1+ (1,0) [0|0] \"\" X\n",
		     -EINVAL, 2, 12, "expected a signal length of 1..64 bits (signal 'Z' has 0)");
	expect_error("BO_ 8 Z: 8 X\n"
		     " SG_ Z : 0|65@1+ (1,0) [0|0] \"\" X\n",
		     -EINVAL, 2, 12, "expected a signal length of 1..64 bits (signal 'Z' has 65)");
}

/* COVESA #32: signals that end past the frame (an out-of-bounds read there). */
static void test_signal_past_frame_end(void **state)
{
	(void)state;
	expect_error("BO_ 9 P: 8 X\n"
		     " SG_ P : 60|8@1+ (1,0) [0|0] \"\" X\n",
		     -EINVAL, 2, 10, "expected signal 'P' to fit in its 8-byte frame: Intel 60|8 ends at bit 68");
	expect_error("BO_ 9 P: 8 X\n"
		     " SG_ Q : 56|16@0+ (1,0) [0|0] \"\" X\n",
		     -EINVAL, 2, 10, "expected signal 'Q' to fit in its 8-byte frame: Motorola 56|16 ends at bit 79");
	expect_error("BO_ 9 P: 3 X\n"
		     " SG_ R : 16|9@1+ (1,0) [0|0] \"\" X\n",
		     -EINVAL, 2, 10, "3-byte frame");
	expect_error("BO_ 9 P: 0 X\n"
		     " SG_ R : 0|1@1+ (1,0) [0|0] \"\" X\n",
		     -EINVAL, 2, 10, "0-byte frame");
	expect_error("BO_ 9 P: 64 X\n"
		     " SG_ R : 512|1@1+ (1,0) [0|0] \"\" X\n",
		     -EINVAL, 2, 10, "expected a start bit of at most 511");
	/* the last bit of a 64-byte frame is fine, either way round */
	parse_ok("BO_ 9 P: 64 X\n"
		 " SG_ R : 511|1@1+ (1,0) [0|0] \"\" X\n"
		 " SG_ S : 504|1@0+ (1,0) [0|0] \"\" X\n");
}

/* opendbc #3403 and out-of-bounds reads: a frame shorter than its message
 * updates nothing, and the codec never reads past the buffer it is given. */
static void test_short_frame_refused(void **state)
{
	(void)state;
	parse_ok("BO_ 10 S: 8 X\n"
		 " SG_ LOW : 0|8@1+ (1,0) [0|0] \"\" X\n"
		 " SG_ HIGH : 56|8@1+ (1,0) [0|0] \"\" X\n");
	for (size_t len = 0; len < 8; len++) {
		uint8_t *frame = malloc(len ? len : 1); /* exactly len bytes: ASan sees any over-read */
		assert_non_null(frame);
		memset(frame, 0x5A, len);
		double v = -1.0;
		uint64_t b = 7;
		assert_int_equal(codec_decode(&db, sig("LOW"), frame, len, &v), -EMSGSIZE);
		assert_int_equal(codec_decode(&db, sig("HIGH"), frame, len, &v), -EMSGSIZE);
		assert_int_equal(codec_decode_bits(&db, sig("LOW"), frame, len, &b), -EMSGSIZE);
		assert_int_equal(codec_encode(&db, sig("HIGH"), 1.0, frame, len), -EMSGSIZE);
		assert_true(v == -1.0);
		assert_int_equal(b, 7);
		/* the raw accessor checks only the signal's own bytes */
		assert_int_equal(codec_get_bits(sig("HIGH"), frame, len, &b), -EMSGSIZE);
		if (len >= 1) {
			assert_int_equal(codec_get_bits(sig("LOW"), frame, len, &b), 0);
			assert_int_equal(b, 0x5A);
		}
		free(frame);
	}
	/* a longer buffer (CAN FD padding) is fine */
	const uint8_t padded[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
	double v;
	assert_int_equal(codec_decode(&db, sig("HIGH"), padded, sizeof(padded), &v), 0);
	assert_true(v == 8.0);
}

/* ---- constructs real files contain ---- */

static const char tolerant[] =
	"VERSION \"1.0\"\r\n"                                                   /* 1 */
	"\r\n"                                                                  /* 2 */
	"NS_ :\r\n"                                                             /* 3 */
	"\tNS_DESC_\r\n"                                                        /* 4 */
	"\tCM_\r\n"                                                             /* 5 */
	"    BA_DEF_\r\n"                                                       /* 6 */
	"\tSIG_GROUP_ \r\n"                                                     /* 7 */
	"\r\n"                                                                  /* 8 */
	"BS_: 500000 : 12,34\r\n"                                               /* 9 */
	"\r\n"                                                                  /* 10 */
	"BU_: ECU1 ECU2,ECU3\r\n"                                               /* 11 */
	"VAL_TABLE_ Onoff 1 \"on\" 0 \"off\" ;\r\n"                             /* 12 */
	"\r\n"                                                                  /* 13 */
	"BO_ 100 ENGINE: 8 ECU1\r\n"                                            /* 14 */
	" SG_ RPM:0|16@1+(0.25,0)[0|16383.75]\"rpm\" ECU2,ECU3\r\n"             /* 15 */
	"\tSG_ TEMP\t:\t16|8@1-\t(1,-40)\t[-40|215]\t\"\xB0" "C\"\t ECU2\r\n"   /* 16 */
	" SG_ FLAGS : 24|4@1+ (1,0) [0|0] \"\" Vector__XXX\r\n"                 /* 17 */
	" SG_ NORX : 28|4@1+ (1,0) [0|0] \"\"\r\n"                              /* 18 */
	"\r\n"                                                                  /* 19 */
	"BO_\r\n"                                                               /* 20 */
	"  2147484160 EXT_MSG:\r\n"                                             /* 21 */
	"  8 ECU2\r\n"                                                          /* 22 */
	" SG_ EXT_SIG : 7|8@0+ (1,0) [0|255] \"\" ECU1\r\n"                     /* 23 */
	"\r\n"                                                                  /* 24 */
	"BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\r\n"         /* 25 */
	" SG_ ORPHAN : 0|8@1+ (1,0) [0|0] \"\" Vector__XXX\r\n"                 /* 26 */
	"\r\n"                                                                  /* 27 */
	"BO_ 200 FD_MSG: 64 ECU1\r\n"                                           /* 28 */
	" SG_ FD_TAIL : 504|8@1+ (1,0) [0|0] \"\" ECU2\r\n"                     /* 29 */
	"\r\n"                                                                  /* 30 */
	"BO_TX_BU_ 100 : ECU1,ECU2;\r\n"
	"SIG_GROUP_ 100 grp 1 : RPM TEMP;\r\n"
	"EV_ EnvVar: 0 [0|100] \"\" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;\r\n"
	"ENVVAR_DATA_ EnvVar: 4;\r\n"
	"CM_ \"global comment\";\r\n"
	"CM_ BO_ 100 \"Engine; it says \\\"hot\\\"\r\n over two lines\";\r\n"
	"CM_ SG_ 100 TEMP \"coolant \xB0" "C\";\r\n"
	"CM_ SG_ 3221225472 ORPHAN \"of the pseudo-message\";\r\n"
	"CM_ BU_ ECU1 \"the engine ECU\";\r\n"
	"CM_ EV_ EnvVar \"an environment variable\";\r\n"
	"BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\r\n"
	"BA_DEF_ BO_  \"VFrameFormat\" ENUM  \"StandardCAN\",\"ExtendedCAN\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";\r\n"
	"BA_DEF_  \"BusType\" STRING ;\r\n"
	"BA_DEF_ SG_ \"GenSigStartValue\" FLOAT 0 1e10;\r\n"
	"BA_DEF_ BU_ \"NodeLayerModules\" HEX 0 255;\r\n"
	"BA_DEF_REL_ BU_SG_REL_ \"GenSigTimeoutTime\" INT 0 65535;\r\n"
	"BA_DEF_DEF_ \"GenMsgCycleTime\" 50;\r\n"
	"BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\r\n"
	"BA_DEF_DEF_ \"BusType\" \"CAN\";\r\n"
	"BA_DEF_DEF_REL_ \"GenSigTimeoutTime\" 0;\r\n"
	"BA_ \"BusType\" \"CAN FD\";\r\n"
	"BA_ \"GenMsgCycleTime\" BO_ 100 10;\r\n"
	"BA_ \"VFrameFormat\" BO_ 200 2;\r\n"
	"BA_ \"GenSigStartValue\" SG_ 100 RPM 0;\r\n"
	"BA_ \"NodeLayerModules\" BU_ ECU1 3;\r\n"
	"BA_ \"GenMsgCycleTime\" BO_ 3221225472 1;\r\n"
	"BA_REL_ \"GenSigTimeoutTime\" BU_SG_REL_ ECU2 SG_ 100 RPM 100;\r\n"
	"BU_SG_REL_ ECU2 SG_ 100 RPM;\r\n"
	"VAL_ 100 FLAGS 0 \"none\" 1 \"a\" 15 \"all\" ;\r\n"
	"VAL_ 100 TEMP -40 \"cold\" 215 \"n/a\";\r\n"
	"VAL_ 999 NOPE 1 \"x\";\r\n"
	"VAL_ EnvVar 0 \"zero\";\r\n"
	"SIG_VALTYPE_ 100 NOPE : 1;\r\n"
	"CM_ SG_ 100 NOPE \"a signal nobody defined\";\r\n";

static void test_tolerated_constructs(void **state)
{
	(void)state;
	parse_ok(tolerant);
	assert_int_equal(db.n_messages, 3); /* the pseudo-message is skipped */
	assert_null(dbc_find_message_by_name(&db, "VECTOR__INDEPENDENT_SIG_MSG"));
	assert_null(dbc_find_signal(&db, NULL, "ORPHAN"));
	assert_int_equal(db.n_ignored, 3); /* VAL_ 999, SIG_VALTYPE_ and CM_ of NOPE */
	assert_string_equal(dbc_text(&db, db.comment), "global comment");

	assert_int_equal(db.n_nodes, 3);
	assert_string_equal(db.nodes[2].name, "ECU3");
	assert_string_equal(dbc_text(&db, db.nodes[0].comment), "the engine ECU");

	const struct dbc_message *e = dbc_find_message(&db, 100);
	assert_non_null(e);
	assert_string_equal(e->name, "ENGINE");
	assert_int_equal(e->line, 14);
	assert_int_equal(e->cycle_time_ms, 10);
	assert_false(e->fd);
	assert_false(e->extended);
	assert_int_equal(e->n_signals, 4);
	assert_string_equal(dbc_text(&db, e->comment), "Engine; it says \"hot\"\r\n over two lines");

	const struct dbc_signal *rpm = dbc_find_signal(&db, e, "RPM"); /* no spaces at all */
	assert_non_null(rpm);
	assert_int_equal(rpm->start_bit, 0);
	assert_int_equal(rpm->length, 16);
	assert_int_equal(rpm->byte_order, DBC_INTEL);
	assert_false(rpm->is_signed);
	assert_true(rpm->factor == 0.25);
	assert_true(rpm->maximum == 16383.75);
	assert_string_equal(dbc_text(&db, rpm->unit), "rpm");
	assert_string_equal(dbc_text(&db, rpm->receivers), "ECU2,ECU3");
	assert_int_equal(rpm->line, 15);

	const struct dbc_signal *temp = sig("TEMP"); /* tabs everywhere, a cp1252 degree sign */
	assert_true(temp->is_signed);
	assert_true(temp->offset == -40.0);
	assert_true(temp->minimum == -40.0);
	assert_string_equal(dbc_text(&db, temp->unit), "\xB0" "C");
	assert_string_equal(dbc_text(&db, temp->comment), "coolant \xB0" "C");
	assert_string_equal(dbc_value_text(&db, temp, -40), "cold");
	assert_string_equal(dbc_value_text(&db, temp, 215), "n/a");
	assert_null(dbc_value_text(&db, temp, 0));
	int64_t raw = 0;
	assert_int_equal(dbc_value_raw(&db, temp, "n/a", &raw), 0);
	assert_int_equal(raw, 215);
	assert_int_equal(dbc_value_raw(&db, temp, "warm", &raw), -ENOENT);
	assert_int_equal(raw, 215);
	assert_int_equal(sig("FLAGS")->n_values, 3);
	assert_string_equal(dbc_value_text(&db, sig("FLAGS"), 15), "all");
	assert_string_equal(dbc_text(&db, sig("NORX")->receivers), "");

	/* bit 31: extended id, masked */
	const struct dbc_message *x = dbc_find_message(&db, DBC_ID_EXTENDED | 0x200);
	assert_non_null(x);
	assert_string_equal(x->name, "EXT_MSG");
	assert_true(x->extended);
	assert_int_equal(x->id, 0x200);
	assert_int_equal(x->line, 21);
	assert_null(dbc_find_message(&db, 0x200)); /* the standard id 0x200 is another frame */
	assert_int_equal(x->cycle_time_ms, 50);    /* the BA_DEF_DEF_ default */
	assert_false(x->fd);

	const struct dbc_message *fd = dbc_find_message_by_name(&db, "FD_MSG");
	assert_non_null(fd);
	assert_true(fd->fd); /* VFrameFormat 2 = "StandardCAN_FD" */
	assert_int_equal(fd->length, 64);
	const uint8_t frame[64] = {[63] = 0xA7};
	assert_true(phys("FD_TAIL", frame) == 167.0);
	assert_ptr_equal(dbc_signal_message(&db, sig("FD_TAIL")), fd);
	assert_null(dbc_find_message(&db, 300));
	assert_null(dbc_find_signal(&db, e, "FD_TAIL"));
}

/* The pseudo-message of unused signals under another name, with its id. */
static void test_pseudo_message_by_id(void **state)
{
	(void)state;
	parse_ok("BO_ 3221225472 Foo: 0 Vector__XXX\n"
		 " SG_ signal_without_sender : 0|8@1- (1,0) [0|0] \"\" Vector__XXX\n"
		 "BO_ 1 Real: 1 X\n"
		 " SG_ s : 0|8@1- (1,0) [0|0] \"\" Vector__XXX\n"
		 "CM_ BO_ 3221225472 \"This is a message for not used signals\";\n"
		 "VAL_ 3221225472 signal_without_sender 1 \"x\";\n");
	assert_int_equal(db.n_messages, 1);
	assert_int_equal(db.n_signals, 1);
	assert_int_equal(db.n_ignored, 0);
	assert_string_equal(db.messages[0].name, "Real");
}

/* No cycle time anywhere: -1. BA_DEF_DEF_ given after the BA_ lines still applies. */
static void test_cycle_time_default(void **state)
{
	(void)state;
	parse_ok("BO_ 1 A: 8 X\nBO_ 2 B: 8 X\n");
	assert_int_equal(db.messages[0].cycle_time_ms, -1);
	parse_ok("BO_ 1 A: 8 X\nBO_ 2 B: 8 X\n"
		 "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 1000;\n"
		 "BA_ \"GenMsgCycleTime\" BO_ 2 20;\n"
		 "BA_DEF_DEF_ \"GenMsgCycleTime\" 100;\n");
	assert_int_equal(dbc_find_message(&db, 1)->cycle_time_ms, 100);
	assert_int_equal(dbc_find_message(&db, 2)->cycle_time_ms, 20);
	expect_error("BO_ 1 A: 8 X\nBA_ \"GenMsgCycleTime\" BO_ 1 \"fast\";\n", -EINVAL, 2, 29,
		     "expected a GenMsgCycleTime in whole milliseconds");
	expect_error("BO_ 1 A: 8 X\nBA_ \"GenMsgCycleTime\" BO_ 1 2.5;\n", -EINVAL, 2, 29,
		     "expected a GenMsgCycleTime in whole milliseconds");
}

/* Names past CANdb++'s 32 characters come as System*LongSymbol attributes;
 * references elsewhere use the short name. */
static void test_long_names(void **state)
{
	(void)state;
	parse_ok("BO_ 82 Message_1_1234567890123456789012: 8 ECU1\n"
		 " SG_ signal_1_12345678901234567890123 : 0|8@1- (1,0) [0|0] \"\" ECU2\n"
		 " SG_ short : 8|8@1- (1,0) [0|0] \"\" ECU2\n"
		 "BA_DEF_ SG_ \"SystemSignalLongSymbol\" STRING ;\n"
		 "BA_DEF_ BO_ \"SystemMessageLongSymbol\" STRING ;\n"
		 "BA_ \"SystemMessageLongSymbol\" BO_ 82 \"Message_1_12345678901234567890123456789012\";\n"
		 "BA_ \"SystemSignalLongSymbol\" SG_ 82 signal_1_12345678901234567890123 \"signal_1_12345678901234567890123456789012\";\n"
		 "VAL_ 82 signal_1_12345678901234567890123 1 \"one\";\n");
	const struct dbc_message *m = dbc_find_message(&db, 82);
	assert_string_equal(m->name, "Message_1_12345678901234567890123456789012");
	const struct dbc_signal *l = dbc_find_signal(&db, m, "signal_1_12345678901234567890123456789012");
	assert_non_null(l);
	assert_string_equal(dbc_value_text(&db, l, 1), "one");
	assert_null(dbc_find_signal(&db, m, "signal_1_12345678901234567890123"));
	expect_error("BO_ 82 M: 8 E\n SG_ a : 0|8@1- (1,0) [0|0] \"\" E\n SG_ b : 8|8@1- (1,0) [0|0] \"\" E\n"
		     "BA_ \"SystemSignalLongSymbol\" SG_ 82 a \"b\";\n",
		     -EINVAL, 4, 39, "expected a new signal name: 'b' is in the message already");
}

/* VFrameFormat as an ENUM (the label says CAN_FD) or as an INT (Vector's
 * numbering: 14 StandardCAN_FD, 15 ExtendedCAN_FD), its default, and no
 * definition at all (no meaning: classic). */
static void test_frame_format(void **state)
{
	(void)state;
	static const char msgs[] = "BO_ 1 A: 64 X\nBO_ 2 B: 8 X\nBO_ 3 C: 8 X\n";
	char text[1024];
	snprintf(text, sizeof(text), "%s"
		 "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"StandardCAN_FD\",\"FD_LIKE\";\n"
		 "BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN_FD\";\n"
		 "BA_ \"VFrameFormat\" BO_ 2 0;\nBA_ \"VFrameFormat\" BO_ 3 3;\n", msgs);
	parse_ok(text);
	assert_true(dbc_find_message(&db, 1)->fd);   /* the default */
	assert_false(dbc_find_message(&db, 2)->fd);
	assert_false(dbc_find_message(&db, 3)->fd);  /* "FD_LIKE" is no CAN FD label */
	snprintf(text, sizeof(text), "%s"
		 "BA_DEF_ BO_ \"VFrameFormat\" INT 0 15;\n"
		 "BA_DEF_DEF_ \"VFrameFormat\" 0;\n"
		 "BA_ \"VFrameFormat\" BO_ 1 14;\nBA_ \"VFrameFormat\" BO_ 2 15;\nBA_ \"VFrameFormat\" BO_ 3 2;\n", msgs);
	parse_ok(text);
	assert_true(dbc_find_message(&db, 1)->fd);
	assert_true(dbc_find_message(&db, 2)->fd);
	assert_false(dbc_find_message(&db, 3)->fd);
	snprintf(text, sizeof(text), "%s" "BA_ \"VFrameFormat\" BO_ 1 14;\n", msgs);
	parse_ok(text);
	assert_false(dbc_find_message(&db, 1)->fd);
	expect_error("BO_ 1 A: 8 X\nBA_ \"VFrameFormat\" BO_ 1 64;\n", -EINVAL, 2, 26,
		     "expected a VFrameFormat index of 0..63");
}

/* M, m<n>, m<n>M and SG_MUL_VAL_ (extended multiplexing). */
static void test_multiplexing(void **state)
{
	(void)state;
	parse_ok("BO_ 300 MUXED: 8 X\n"
		 " SG_ SEL M : 0|8@1+ (1,0) [0|0] \"\" X\n"
		 " SG_ A m0 : 8|8@1+ (1,0) [0|0] \"\" X\n"
		 " SG_ B m1 : 8|16@1- (1,0) [0|0] \"\" X\n"
		 " SG_ SUB m2M : 8|4@1+ (1,0) [0|0] \"\" X\n"
		 " SG_ C m3 : 16|8@1+ (1,0) [0|0] \"\" X\n"
		 " SG_ PLAIN : 56|8@1+ (1,0) [0|0] \"\" X\n"
		 "SG_MUL_VAL_ 300 SUB SEL 2-2;\n"
		 "SG_MUL_VAL_ 300 C SUB 3-4, 9-9;\n");
	const struct dbc_message *m = dbc_find_message(&db, 300);
	assert_int_equal(m->multiplexer, sig("SEL") - db.signals);
	assert_int_equal(sig("SEL")->mux_kind, DBC_MUX_MULTIPLEXER);
	assert_int_equal(sig("A")->mux_kind, DBC_MUX_MULTIPLEXED);
	assert_int_equal(sig("SUB")->mux_kind, DBC_MUX_BOTH);
	assert_int_equal(sig("SUB")->mux_value, 2);
	assert_int_equal(sig("C")->mux_parent, sig("SUB") - db.signals);
	assert_int_equal(sig("C")->n_ranges, 2);
	assert_int_equal(sig("PLAIN")->mux_parent, -1);

	struct {
		uint8_t sel, sub;
		int a, b, sub_p, c;
	} cases[] = {
		{0, 0, 1, 0, 0, 0}, {1, 0, 0, 1, 0, 0}, {2, 3, 0, 0, 1, 1}, {2, 4, 0, 0, 1, 1},
		{2, 5, 0, 0, 1, 0}, {2, 9, 0, 0, 1, 1}, {7, 3, 0, 0, 0, 0}, {3, 3, 0, 0, 0, 0},
	};
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		uint8_t d[8] = {cases[i].sel, cases[i].sub, 0x77, 0, 0, 0, 0, 0x11};
		assert_int_equal(codec_present(&db, sig("A"), d, 8), cases[i].a);
		assert_int_equal(codec_present(&db, sig("B"), d, 8), cases[i].b);
		assert_int_equal(codec_present(&db, sig("SUB"), d, 8), cases[i].sub_p);
		assert_int_equal(codec_present(&db, sig("C"), d, 8), cases[i].c);
		assert_int_equal(codec_present(&db, sig("PLAIN"), d, 8), 1);
		assert_int_equal(codec_present(&db, sig("SEL"), d, 8), 1);
		double v;
		assert_int_equal(codec_decode(&db, sig("C"), d, 8, &v), cases[i].c ? 0 : -ENODATA);
		if (cases[i].c)
			assert_true(v == 0x77);
	}

	expect_error("BO_ 300 MUXED: 8 X\n"
		     " SG_ SEL M : 0|8@1+ (1,0) [0|0] \"\" X\n"
		     " SG_ A m0 : 8|8@1+ (1,0) [0|0] \"\" X\n"
		     "SG_MUL_VAL_ 300 A NOPE 1-1;\n",
		     -EINVAL, 4, 19, "expected a multiplexer signal of message 'MUXED', not 'NOPE'");
	expect_error("BO_ 300 MUXED: 8 X\n"
		     " SG_ SEL M : 0|8@1+ (1,0) [0|0] \"\" X\n"
		     " SG_ A m0 : 8|8@1+ (1,0) [0|0] \"\" X\n"
		     "SG_MUL_VAL_ 300 A SEL 3-1;\n",
		     -EINVAL, 4, 23, "expected a range low-high with low <= high");
	/* two multiplexers (M) and a signal that does not say which is its own */
	expect_error("BO_ 300 MUXED: 8 X\n"
		     " SG_ SEL M : 0|8@1+ (1,0) [0|0] \"\" X\n"
		     " SG_ SEL2 M : 8|8@1+ (1,0) [0|0] \"\" X\n"
		     " SG_ A m1 : 16|8@1+ (1,0) [0|0] \"\" X\n",
		     -EINVAL, 4, 8, "expected an SG_MUL_VAL_ naming the multiplexer of 'A': message 'MUXED' has 2 multiplexer (M) signals");
	/* a cascade written with a second M placed by SG_MUL_VAL_ (as some tools write it) */
	parse_ok("BO_ 2147483649 CASCADE: 8 X\n"
		 " SG_ B1 m1 : 24|8@1- (1,0) [0|0] \"\" X\n"
		 " SG_ B0 m0 : 16|8@1- (1,0) [0|0] \"\" X\n"
		 " SG_ A2_MUX_B M : 8|8@1- (1,0) [0|0] \"\" X\n"
		 " SG_ A1 m1 : 8|8@1- (1,0) [0|0] \"\" X\n"
		 " SG_ MUX_A M : 0|8@1- (1,0) [0|0] \"\" X\n"
		 "SG_MUL_VAL_ 2147483649 A1 MUX_A 1-1;\n"
		 "SG_MUL_VAL_ 2147483649 A2_MUX_B MUX_A 2-2;\n"
		 "SG_MUL_VAL_ 2147483649 B0 A2_MUX_B 0-0;\n"
		 "SG_MUL_VAL_ 2147483649 B1 A2_MUX_B 1-1;\n");
	const struct dbc_message *c = dbc_find_message(&db, DBC_ID_EXTENDED | 1u);
	assert_int_equal(c->multiplexer, sig("MUX_A") - db.signals);
	assert_int_equal(sig("A2_MUX_B")->mux_kind, DBC_MUX_BOTH);
	const uint8_t casc[8] = {2, 1, 0x10, 0x20, 0, 0, 0, 0};
	assert_int_equal(codec_present(&db, sig("A1"), casc, 8), 0);
	assert_int_equal(codec_present(&db, sig("A2_MUX_B"), casc, 8), 1);
	assert_int_equal(codec_present(&db, sig("B0"), casc, 8), 0);
	assert_true(phys("B1", casc) == 0x20);
	/* a loop of multiplexers made with SG_MUL_VAL_ */
	expect_error("BO_ 300 MUXED: 8 X\n"
		     " SG_ SEL M : 0|8@1+ (1,0) [0|0] \"\" X\n"
		     " SG_ P m1M : 8|8@1+ (1,0) [0|0] \"\" X\n"
		     " SG_ Q m1M : 16|8@1+ (1,0) [0|0] \"\" X\n"
		     "SG_MUL_VAL_ 300 P Q 1-1;\n"
		     "SG_MUL_VAL_ 300 Q P 1-1;\n",
		     -EINVAL, 5, 1, "without a loop");
}

/* gripd's own DBC, read through dbc_parse_file. */
static void test_gripd_dbc(void **state)
{
	(void)state;
	char path[1024];
	const char *here = __FILE__; /* .../tests/unit/test_dbc.c */
	const char *cut = strstr(here, "tests/unit/test_dbc.c");
	assert_non_null(cut);
	snprintf(path, sizeof(path), "%.*sdbc/gripd.dbc", (int)(cut - here), here);
	int r = dbc_parse_file(&db, path, &err);
	if (r < 0) {
		char msg[512];
		diag_format(&err, msg, sizeof(msg));
		print_error("%s\n", msg);
	}
	assert_int_equal(r, 0);
	assert_int_equal(db.n_messages, 8);
	assert_int_equal(db.n_ignored, 0);
	static const uint32_t ids[] = {0xB0, 0xB1, 0xB2, 0x300, 0x301, 0x302, 0x303, 0x304};
	for (size_t i = 0; i < sizeof(ids) / sizeof(ids[0]); i++) {
		const struct dbc_message *m = dbc_find_message(&db, ids[i]);
		assert_non_null(m);
		assert_int_equal(m->length, 8);
		assert_int_equal(m->cycle_time_ms, 10);
		assert_false(m->fd);
		assert_non_null(strstr(dbc_text(&db, m->comment), "E2E profile 2"));
		char id_text[32];
		snprintf(id_text, sizeof(id_text), "data ID 0x%02X", (unsigned)(ids[i] & 0xFFu));
		assert_non_null(strstr(dbc_text(&db, m->comment), id_text));
		/* every message: CRC in byte 0, counter in the low nibble of byte 1 */
		const struct dbc_signal *crc = &db.signals[m->first_signal];
		const struct dbc_signal *ctr = &db.signals[m->first_signal + 1];
		assert_int_equal(crc->start_bit, 0);
		assert_int_equal(crc->length, 8);
		assert_int_equal(ctr->start_bit, 8);
		assert_int_equal(ctr->length, 4);
		for (uint32_t k = m->first_signal; k < (uint32_t)m->first_signal + m->n_signals; k++)
			assert_int_equal(db.signals[k].byte_order, DBC_INTEL);
	}
	const struct dbc_signal *yaw = dbc_find_signal(&db, dbc_find_message(&db, 0xB1), "ESP_DYN_YAW_RATE");
	assert_non_null(yaw);
	assert_true(yaw->is_signed);
	assert_true(yaw->factor == 0.01);
	assert_string_equal(dbc_value_text(&db, yaw, -32768), "not available");
	/* the raw value of a frame that carries "not available", through the codec */
	const uint8_t na[8] = {0, 0, 0x00, 0x80, 0, 0, 0, 0};
	uint64_t b = 0;
	assert_int_equal(codec_decode_bits(&db, yaw, na, 8, &b), 0);
	assert_int_equal(codec_raw_integer(yaw, b), -32768);
	assert_string_equal(dbc_value_text(&db, yaw, codec_raw_integer(yaw, b)), "not available");
	assert_string_equal(dbc_text(&db, yaw->unit), "deg/s");
	assert_string_equal(dbc_value_text(&db, sig("ESP_WS_RR"), 8191), "not available");
	assert_string_equal(dbc_value_text(&db, sig("ESP_STR_BRAKE_PRESSURE"), 4095), "not available");
	assert_int_equal(sig("GRIPD_FY_22")->start_bit, 52);
	assert_int_equal(sig("GRIPD_FY_22")->length, 12);
	assert_true(sig("GRIPD_FY_22")->factor == 10.0);
	/* mu reaches 2.55; the friction in use and the learned values */
	assert_true(sig("GRIPD_SS_MU")->factor == 0.01);
	assert_int_equal(sig("GRIPD_MU_USED")->length, 8);
	assert_true(sig("GRIPD_MU_USED")->factor == sig("GRIPD_SS_MU")->factor);
	assert_int_equal(sig("GRIPD_FR_MU_GATED")->start_bit, 24);
	assert_int_equal(sig("GRIPD_FR_LEARNING")->start_bit, 25);
	assert_true(sig("GRIPD_LRN_YAW_ZERO")->is_signed);
	assert_string_equal(dbc_text(&db, sig("GRIPD_LRN_STEER_ZERO")->unit), "deg");
	assert_int_equal(sig("GRIPD_SS_FILTER_RESET")->start_bit, 15);
	assert_int_equal(sig("GRIPD_FYSD_VG")->start_bit, 48);
	assert_string_equal(dbc_find_message(&db, 0x300)->transmitter, "GRIPD");
}

/* ---- malformed inputs: each names where and what was expected ---- */

static void test_malformed(void **state)
{
	(void)state;
	expect_error("BO_ 1 A 8 X\n", -EINVAL, 1, 9, "expected ':' after the message name");
	expect_error("BO_ 1 A: 65 X\n", -EINVAL, 1, 10, "expected a message length of 0..64 bytes");
	expect_error("BO_ 4294967295 A: 8 X\n", -EINVAL, 1, 5, "expected an extended id of at most 0x1FFFFFFF");
	expect_error("BO_ 2048 A: 8 X\n", -EINVAL, 1, 5, "expected a standard id of at most 0x7FF");
	expect_error("BO_ 99999999999 A: 8 X\n", -EINVAL, 1, 5, "expected a message id of at most 4294967295");
	expect_error("BO_ 1x A: 8 X\n", -EINVAL, 1, 5, "expected a message id (a whole number)");
	expect_error("BO_ 1 A: 8 X\nBO_ 1 B: 8 X\n", -EINVAL, 2, 5, "1 is message 'A' at line 1 too");
	expect_error("BO_ 1 A: 8 X\nBO_ 2 A: 8 X\n", -EINVAL, 2, 7, "'A' is defined at line 1 too");
	expect_error("BO_ 1 A: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n SG_ S : 8|8@1+ (1,0) [0|0] \"\" X\n",
		     -EINVAL, 3, 6, "'S' is in message 'A' already");
	expect_error(" SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n", -EINVAL, 1, 2, "expected SG_ only in the lines after a BO_ line");
	expect_error("BO_ 1 A: 8 X\nCM_ \"c\";\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n", -EINVAL, 3, 2,
		     "expected SG_ only in the lines after a BO_ line");
	expect_error("BO_ 1 A: 8 X\n SG_ S : 0|8@1* (1,0) [0|0] \"\" X\n", -EINVAL, 2, 15,
		     "expected '+' (unsigned) or '-' (signed)");
	expect_error("BO_ 1 A: 8 X\n SG_ S : 0|8@1+ (,0) [0|0] \"\" X\n", -EINVAL, 2, 18, "expected a factor");
	expect_error("BO_ 1 A: 8 X\n SG_ S : 0|8@1+ (1 0) [0|0] \"\" X\n", -EINVAL, 2, 20,
		     "expected ',' between factor and offset");
	expect_error("BO_ 1 A: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] rpm X\n", -EINVAL, 2, 29,
		     "expected a unit (a quoted string)");
	expect_error("BO_ 1 A: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X; Y\n", -EINVAL, 2, 33,
		     "expected a receiving node name or the end of the line");
	expect_error("BO_ 1 A: 8 X\n SG_ S 0|8@1+ (1,0) [0|0] \"\" X\n", -EINVAL, 2, 8,
		     "expected ':' after the signal name");
	expect_error("CM_ \"never closed;\n\n", -EINVAL, 1, 5, "expected the closing '\"' of the string begun here");
	expect_error("VERSION \"\"\nFOO_ bar;\n", -EINVAL, 2, 1, "expected a DBC keyword, not 'FOO_'");
	expect_error("BO_ 1 A: 8 X\n%\n", -EINVAL, 2, 1, "expected a keyword");
	expect_error("CM_ \"x\"\nBO_ 1 A: 8 X\n", -EINVAL, 2, 1, "expected ';' ending the CM_ statement");
	expect_error("CM_ XX_ 1 \"x\";\n", -EINVAL, 1, 5, "expected BU_, BO_, SG_, EV_ or a string after CM_, not 'XX_'");
	expect_error("BO_ 1 A: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\nVAL_ 1 S 1.5 \"x\";\n", -EINVAL, 3, 10,
		     "expected a raw value (a whole number) or ';'");
	expect_error("BO_ 1 A: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\nVAL_ 1 S 1 \"x\" 2;\n", -EINVAL, 3, 17,
		     "expected the text of the value (a quoted string)");
	expect_error("BA_DEF_ BO_ \"X\" LIST 1 2;\n", -EINVAL, 1, 17, "expected an attribute type (INT, HEX, FLOAT, STRING or ENUM)");
	expect_error("BO_ 1 A: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\nSIG_VALTYPE_ 1 S : 3;\n", -EINVAL, 3, 20,
		     "expected a value type (0 integer, 1 float32, 2 float64)");
	expect_error("NS_\nBS_:\n", -EINVAL, 2, 1, "expected ':' after NS_");
	/* the NS_ list: on its line, on indented lines, ended by column 1 or BS_ */
	parse_ok("NS_ : NS_DESC_ CM_\n  BA_\n\n\tVAL_\nBS_:\n");
	parse_ok("NS_ :\n  CM_\n  BS_:\n  BU_: A\n");
	assert_int_equal(db.n_nodes, 1);
	parse_ok("NS_ :\n");
	expect_error("NS_ :\n  CM_ ;\n", -EINVAL, 2, 7, "expected a keyword");

	char longname[200];
	snprintf(longname, sizeof(longname), "BO_ 1 %064d: 8 X\n", 0);
	longname[6] = 'N'; /* a 64-character identifier */
	expect_error(longname, -EINVAL, 1, 7, "expected a message name of at most 63 characters");
}

/* A table maximum gives -ENOSPC at the statement that overflows it. */
static void test_table_full(void **state)
{
	(void)state;
	size_t cap = (DBC_MAX_MESSAGES + 1) * 32;
	char *text = malloc(cap);
	assert_non_null(text);
	size_t n = 0;
	for (unsigned i = 0; i <= DBC_MAX_MESSAGES; i++)
		n += (size_t)snprintf(text + n, cap - n, "BO_ %u M%u: 8 X\n", i, i);
	expect_error(text, -ENOSPC, DBC_MAX_MESSAGES + 1, 5, "at most 256 messages (DBC_MAX_MESSAGES)");
	free(text);
}

static void test_file_errors(void **state)
{
	(void)state;
	int r = dbc_parse_file(&db, "/nonexistent/gripd.dbc", &err);
	assert_int_equal(r, -ENOENT);
	assert_int_equal(err.code, -ENOENT);
	assert_int_equal(err.line, 0);
	char msg[512];
	diag_format(&err, msg, sizeof(msg));
	assert_string_equal(msg, "/nonexistent/gripd.dbc: expected a readable file: No such file or directory");
	assert_int_equal(dbc_parse_file(&db, "/", &err), -EINVAL);

	/* a syntax error formats as file:line:column */
	assert_int_equal(parse("BO_ 1 A 8 X\n"), -EINVAL);
	diag_format(&err, msg, sizeof(msg));
	assert_string_equal(msg, "test.dbc:1:9: expected ':' after the message name");
	/* no error struct: still a clean error code */
	assert_int_equal(dbc_parse_buffer(&db, "BO_ 1 A 8 X\n", 12, NULL, NULL), -EINVAL);
	/* the empty file is a valid, empty database */
	assert_int_equal(dbc_parse_buffer(&db, "", 0, NULL, &err), 0);
	assert_int_equal(db.n_messages, 0);
	assert_null(dbc_find_message(&db, 0));
}

/* Every prefix of a valid file either parses or fails with a position inside
 * the text: no crash, no read past the end (the ASan build checks that). */
static void test_every_prefix(void **state)
{
	(void)state;
	size_t len = strlen(tolerant);
	for (size_t n = 0; n <= len; n++) {
		char *copy = malloc(n ? n : 1); /* exactly n bytes, no NUL */
		assert_non_null(copy);
		memcpy(copy, tolerant, n);
		int r = dbc_parse_buffer(&db, copy, n, "prefix", &err);
		if (r < 0) {
			assert_int_equal(r, -EINVAL);
			assert_true(err.line >= 1 && err.line <= 80);
			assert_true(err.column >= 1);
			assert_true(err.msg[0] != '\0');
		}
		free(copy);
	}
}

/* Random mutations of a valid file (bytes flipped, deleted, inserted, lines
 * swapped): every one parses or fails cleanly with a position inside the
 * text; the ASan build checks for any bad access. Seed printed. */
static void test_mutations(void **state)
{
	(void)state;
	const char *env = getenv("GRIPD_SEED");
	uint64_t seed = env ? strtoull(env, NULL, 0) : (uint64_t)time(NULL);
	uint64_t x = seed * UINT64_C(0x9E3779B97F4A7C15) + 1u;
	printf("test_dbc mutations: seed %llu (GRIPD_SEED=%llu to repeat)\n", (unsigned long long)seed,
	       (unsigned long long)seed);
	static const char alphabet[] = " \t\r\n\";:|@+-()[],0123456789mMx_\\\xB0\xFF";
	size_t base = strlen(tolerant);
	char *buf = malloc(base + 64);
	assert_non_null(buf);
	unsigned ok = 0, rejected = 0;
	for (unsigned round = 0; round < 4000; round++) {
		size_t n = base;
		memcpy(buf, tolerant, n);
		unsigned edits = 1u + (unsigned)(x % 4u);
		for (unsigned e = 0; e < edits; e++) {
			x ^= x >> 12;
			x ^= x << 25;
			x ^= x >> 27;
			uint64_t r = x * UINT64_C(2685821657736338717);
			size_t at = (size_t)(r % (n ? n : 1));
			char c = alphabet[(r >> 32) % (sizeof(alphabet) - 1)];
			switch ((r >> 48) % 3) {
			case 0:
				if (n)
					buf[at] = c;
				break;
			case 1:
				if (n) {
					memmove(buf + at, buf + at + 1, n - at - 1);
					n--;
				}
				break;
			default:
				if (n < base + 63) {
					memmove(buf + at + 1, buf + at, n - at);
					buf[at] = c;
					n++;
				}
				break;
			}
		}
		char *exact = malloc(n ? n : 1);
		assert_non_null(exact);
		memcpy(exact, buf, n);
		int r = dbc_parse_buffer(&db, exact, n, "mutant", &err);
		if (r == 0) {
			ok++;
		} else {
			rejected++;
			if (r != -EINVAL || err.line < 1 || err.line > 90 || err.column < 1 || !err.msg[0])
				print_error("seed %llu round %u: %d at %u:%u %s\n", (unsigned long long)seed, round, r,
					    (unsigned)err.line, err.column, err.msg);
			assert_int_equal(r, -EINVAL);
			assert_true(err.line >= 1 && err.line <= 90);
			assert_true(err.column >= 1);
		}
		free(exact);
	}
	free(buf);
	printf("test_dbc mutations: %u parsed, %u rejected with a position\n", ok, rejected);
	assert_true(rejected > 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_motorola_byte_boundaries),
		cmocka_unit_test(test_signed_motorola),
		cmocka_unit_test(test_sign_extension),
		cmocka_unit_test(test_float_signals),
		cmocka_unit_test(test_bo_id_on_next_line),
		cmocka_unit_test(test_sig_group),
		cmocka_unit_test(test_carriage_returns),
		cmocka_unit_test(test_missing_multiplexer_index),
		cmocka_unit_test(test_zero_length_signal),
		cmocka_unit_test(test_signal_past_frame_end),
		cmocka_unit_test(test_short_frame_refused),
		cmocka_unit_test(test_tolerated_constructs),
		cmocka_unit_test(test_pseudo_message_by_id),
		cmocka_unit_test(test_cycle_time_default),
		cmocka_unit_test(test_long_names),
		cmocka_unit_test(test_frame_format),
		cmocka_unit_test(test_multiplexing),
		cmocka_unit_test(test_gripd_dbc),
		cmocka_unit_test(test_malformed),
		cmocka_unit_test(test_table_full),
		cmocka_unit_test(test_file_errors),
		cmocka_unit_test(test_every_prefix),
		cmocka_unit_test(test_mutations),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
