/* What the DBC parser lets through but a user of the signal must refuse (enum dbc_flaw):
 * recorded with its position, refused at start-up where gripd reads or writes the
 * signal, and a second parse into the same storage that keeps nothing of the first. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/dbc.h"

#include "startup_fixture.h"

static struct dbc db;

static void parse_ok(const char *text)
{
	struct diag err;
	char msg[512];

	if (dbc_parse_buffer(&db, text, strlen(text), "t.dbc", &err) < 0) {
		diag_format(&err, msg, sizeof(msg));
		fail_msg("unexpected parse error: %s", msg);
	}
}

static void expect_signal_flaw(const char *sig_name, enum dbc_flaw f, unsigned line, unsigned col)
{
	const struct dbc_signal *s = dbc_find_signal(&db, NULL, sig_name);
	struct dbc_where at = { 0, 0 };

	assert_non_null(s);
	if (!dbc_signal_flaw(s, f, &at))
		fail_msg("signal %s: no flaw '%s'", sig_name, dbc_flaw_name(f));
	assert_int_equal(at.line, line);
	assert_int_equal(at.column, col);
}

static void expect_message_flaw(const char *msg_name, enum dbc_flaw f, unsigned line, unsigned col)
{
	const struct dbc_message *m = dbc_find_message_by_name(&db, msg_name);
	struct dbc_where at = { 0, 0 };

	assert_non_null(m);
	if (!dbc_message_flaw(m, f, &at))
		fail_msg("message %s: no flaw '%s'", msg_name, dbc_flaw_name(f));
	assert_int_equal(at.line, line);
	assert_int_equal(at.column, col);
}

/* Each flaw the parser records, at the token that has it; clean signals and
 * messages carry none. */
static void test_flaws_recorded(void **state)
{
	static const char text[] =
		"VERSION \"\"\n"                                                     /* 1 */
		"BU_: A B\n"                                                         /* 2 */
		"BO_ 1 M9: 9 A\n"                                                    /* 3 */
		" SG_ F0 : 0|8@1+ (0,0) [0|1] \"\" B\n"                              /* 4 */
		" SG_ FINF : 8|8@1+ (1e999,0) [0|1] \"\" B\n"                        /* 5 */
		" SG_ FUNDER : 16|8@1+ (1e-400,0) [0|1] \"\" B\n"                    /* 6 */
		" SG_ OINF : 24|8@1+ (1,-1e999) [0|1] \"\" B\n"                      /* 7 */
		" SG_ RANGE : 32|8@1+ (1,0) [5|1] \"\" B\n"                          /* 8 */
		" SG_ SBIT : 40|1@1- (1,0) [0|1] \"\" B\n"                           /* 9 */
		" SG_ RX : 41|1@1+ (1,0) [0|1] \"\" B,Nobody\n"                      /* 10 */
		" SG_ CLEAN : 48|8@1+ (0.5,-3) [0|0] \"km/h\" Vector__XXX\n"          /* 11 */
		"BO_ 2 TWO_MUX: 8 Stranger\n"                                        /* 12 */
		" SG_ MA M : 0|8@1+ (1,0) [0|255] \"\" B\n"                          /* 13 */
		" SG_ MB M : 8|8@1+ (1,0) [0|255] \"\" B\n"                          /* 14 */
		"BO_ 3 OK8: 8 A\n"                                                   /* 15 */
		" SG_ X : 0|8@1+ (1,0) [0|255] \"\" B\n"                             /* 16 */
		"BO_ 4 FD33: 33 A\n"                                                 /* 17 */
		"BO_ 5 CLASSIC33: 33 A\n"                                            /* 18 */
		"BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"StandardCAN_FD\";\n"
		"BA_ \"VFrameFormat\" BO_ 4 2;\n";

	(void)state;
	parse_ok(text);
	/* columns: of the token, found in the text (1-based) */
	expect_message_flaw("M9", DBC_FLAW_CLASSIC_LENGTH, 3, fix_column_of(text, "M9: 9") + 4);
	expect_signal_flaw("F0", DBC_FLAW_FACTOR, 4, fix_column_of(text, "(0,0) [0|1]") + 1);
	expect_signal_flaw("FINF", DBC_FLAW_FACTOR, 5, fix_column_of(text, "1e999,0"));
	expect_signal_flaw("FUNDER", DBC_FLAW_FACTOR, 6, fix_column_of(text, "1e-400"));
	expect_signal_flaw("OINF", DBC_FLAW_OFFSET, 7, fix_column_of(text, "-1e999"));
	expect_signal_flaw("RANGE", DBC_FLAW_RANGE, 8, fix_column_of(text, "5|1]"));
	expect_signal_flaw("SBIT", DBC_FLAW_SIGNED_BIT, 9, fix_column_of(text, "1@1-") + 3);
	expect_signal_flaw("RX", DBC_FLAW_RECEIVER, 10, fix_column_of(text, "Nobody"));
	expect_message_flaw("TWO_MUX", DBC_FLAW_TRANSMITTER, 12, fix_column_of(text, "Stranger"));
	expect_message_flaw("TWO_MUX", DBC_FLAW_MULTIPLEXERS, 14, fix_column_of(text, "MB M") + 3);
	expect_message_flaw("CLASSIC33", DBC_FLAW_CLASSIC_LENGTH, 18, fix_column_of(text, "CLASSIC33: 33") + 11);
	assert_true(fix_column_of(text, "(0,0) [0|1]") == 18); /* the helper itself, counted by hand */
	/* the twins: nothing where nothing is wrong */
	assert_int_equal(dbc_find_signal(&db, NULL, "CLEAN")->flaws, 0);
	assert_int_equal(dbc_find_signal(&db, NULL, "X")->flaws, 0);
	assert_int_equal(dbc_find_message_by_name(&db, "OK8")->flaws, 0);
	assert_int_equal(dbc_find_message_by_name(&db, "FD33")->flaws, 0);
	assert_false(dbc_signal_flaw(dbc_find_signal(&db, NULL, "F0"), DBC_FLAW_OFFSET, NULL));
	assert_false(dbc_signal_flaw(dbc_find_signal(&db, NULL, "F0"), DBC_FLAW_CLASSIC_LENGTH, NULL));
	assert_false(dbc_message_flaw(dbc_find_message_by_name(&db, "M9"), DBC_FLAW_FACTOR, NULL));
}

/* gripd's own DBC has nothing to refuse. */
static void test_gripd_dbc_clean(void **state)
{
	uint32_t i;

	(void)state;
	parse_ok(fix_dbc);
	for (i = 0; i < db.n_signals; i++)
		if (db.signals[i].flaws)
			fail_msg("signal %s has flaws 0x%x", db.signals[i].name, db.signals[i].flaws);
	for (i = 0; i < db.n_messages; i++)
		assert_int_equal(db.messages[i].flaws, 0);
}

/* A signal line in a 0-byte message: no signal fits, refused where it is. */
static void test_signal_in_empty_message(void **state)
{
	static const char text[] = "BU_: A\nBO_ 1 EMPTY: 0 A\n SG_ S : 0|1@1+ (1,0) [0|1] \"\" A\n";
	struct diag err;

	(void)state;
	assert_int_equal(dbc_parse_buffer(&db, text, strlen(text), "t.dbc", &err), -EINVAL);
	assert_int_equal(err.line, 3);
	assert_int_equal(err.column, 10);
	assert_non_null(strstr(err.msg, "0-byte frame"));
}

/* A second file parsed into the same storage (a SIGHUP reload) keeps nothing
 * of the first: here the node comment, which the second file does not give. */
static void test_reparse_resets(void **state)
{
	static const char first[] = "BU_: ESP\nCM_ BU_ ESP \"the first file's node comment\";\n"
				    "BO_ 1 A: 8 ESP\n SG_ S : 0|8@1+ (0,0) [0|1] \"\" ESP\n";
	static const char second[] = "BU_: ESP\nCM_ \"a longer global comment, so that the pool "
				     "of the second file reaches past the old reference\";\n"
				     "BO_ 2 B: 8 ESP\n SG_ T : 0|8@1+ (1,0) [0|1] \"\" ESP\n";
	uint32_t i;

	(void)state;
	parse_ok(first);
	assert_string_equal(dbc_text(&db, db.nodes[0].comment), "the first file's node comment");
	parse_ok(second);
	assert_int_equal(db.n_nodes, 1);
	assert_string_equal(dbc_text(&db, db.nodes[0].comment), "");
	assert_int_equal(db.nodes[0].comment, 0);
	assert_int_equal(db.messages[0].flaws, 0);
	assert_int_equal(db.signals[0].flaws, 0);
	/* and what no longer exists is zero, not the first file's */
	for (i = 0; i < sizeof(db.signals[1].name); i++)
		assert_int_equal(db.signals[1].name[i], 0);
}

/* --- refused at start-up where gripd uses it (gripd-sim.conf, gripd.dbc) --- */

#define YAW "ESP_DYN_YAW_RATE : 16|16@1- ("

/* The input DBC's ESP_DYN_YAW_RATE (the YawRate input) edited: refused at
 * in.dbc's line of the signal, column of the token. */
static void expect_yaw_refused(const char *from, const char *to, const char *token,
			       const char *needle)
{
	const struct edit e[] = { { from, to }, { NULL, NULL } };
	const char *const needles[] = { "ESP_DYN_YAW_RATE", "Signal= in [YawRate]", needle, NULL };
	char edited[FIX_TEXT_MAX];

	fix_apply(edited, fix_dbc, e);
	fix_expect_error(e, NULL, NULL, "in.dbc", fix_line_of(edited, YAW),
			 fix_column_of(edited, token), needles);
}

static void test_factor_zero_refused(void **state)
{
	(void)state;
	expect_yaw_refused(YAW "0.01,0)", YAW "0,0)", "0,0) [-327", "factor");
}

static void test_factor_inf_refused(void **state)
{
	(void)state;
	expect_yaw_refused(YAW "0.01,0)", YAW "1e999,0)", "1e999", "factor");
}

static void test_factor_underflow_refused(void **state)
{
	(void)state;
	expect_yaw_refused(YAW "0.01,0)", YAW "1e-400,0)", "1e-400", "factor");
}

static void test_offset_inf_refused(void **state)
{
	(void)state;
	expect_yaw_refused(YAW "0.01,0)", YAW "0.01,-1e999)", "-1e999", "offset");
}

static void test_min_above_max_refused(void **state)
{
	(void)state;
	expect_yaw_refused("(0.01,0) [-327.67|327.67] \"deg/s\"", "(0.01,0) [327.67|-327.67] \"deg/s\"",
			   "327.67|-327.67", "minimum above");
}

/* The qualifier (Qualifier= in [YawRate]) as a signed 1-bit field. */
static void test_signed_bit_refused(void **state)
{
	const struct edit e[] = { { "ESP_DYN_QBIT_YAW : 12|1@1+", "ESP_DYN_QBIT_YAW : 12|1@1-" },
				  { NULL, NULL } };
	const char *const needles[] = { "ESP_DYN_QBIT_YAW", "Qualifier= in [YawRate]", "signed 1-bit",
					NULL };
	char edited[FIX_TEXT_MAX];

	(void)state;
	fix_apply(edited, fix_dbc, e);
	fix_expect_error(e, NULL, NULL, "in.dbc", fix_line_of(edited, "ESP_DYN_QBIT_YAW : "),
			 fix_column_of(edited, "ESP_DYN_QBIT_YAW : 12|1@1-") +
				 (unsigned)strlen("ESP_DYN_QBIT_YAW : 12|1@1"),
			 needles);
}

/* ESP_DYNAMICS ([Message ESP_DYNAMICS]) as a classic frame of 9 and 33 bytes. */
static void test_classic_length_refused(void **state)
{
	static const char *const lengths[] = { "9", "33" };
	size_t i;

	(void)state;
	for (i = 0; i < 2; i++) {
		char to[64];
		struct edit e[] = { { "BO_ 177 ESP_DYNAMICS: 8 ESP", to }, { NULL, NULL } };
		const char *const needles[] = { "ESP_DYNAMICS", "[Message ESP_DYNAMICS]", "over 8 bytes",
						NULL };

		snprintf(to, sizeof(to), "BO_ 177 ESP_DYNAMICS: %s ESP", lengths[i]);
		fix_apply(fix_in_text, fix_dbc, e);
		fix_expect_error(e, NULL, NULL, "in.dbc", fix_line_of(fix_in_text, "BO_ 177 "),
				 (unsigned)strlen("BO_ 177 ESP_DYNAMICS: ") + 1, needles);
	}
}

/* Two root multiplexers in ESP_DYNAMICS (the qualifier bits made M). */
static void test_two_multiplexers_refused(void **state)
{
	const struct edit e[] = { { "ESP_DYN_QBIT_AY : ", "ESP_DYN_QBIT_AY M : " },
				  { "ESP_DYN_QBIT_AX : ", "ESP_DYN_QBIT_AX M : " },
				  { NULL, NULL } };
	const char *const needles[] = { "ESP_DYNAMICS", "second multiplexer", NULL };
	char edited[FIX_TEXT_MAX];

	(void)state;
	fix_apply(edited, fix_dbc, e);
	fix_expect_error(e, NULL, NULL, "in.dbc", fix_line_of(edited, "ESP_DYN_QBIT_AX M"),
			 fix_column_of(edited, "M : 14|1"), needles);
}

static void test_transmitter_not_in_bu_refused(void **state)
{
	const struct edit e[] = { { "BO_ 177 ESP_DYNAMICS: 8 ESP", "BO_ 177 ESP_DYNAMICS: 8 Stranger" },
				  { NULL, NULL } };
	const char *const needles[] = { "ESP_DYNAMICS", "transmitter", "Stranger", NULL };
	char edited[FIX_TEXT_MAX];

	(void)state;
	fix_apply(edited, fix_dbc, e);
	fix_expect_error(e, NULL, NULL, "in.dbc", fix_line_of(edited, "BO_ 177 "),
			 fix_column_of(edited, "Stranger"), needles);
}

/* Receivers BU_ does not list: the RAV4's DBC has them on its wheel speeds,
 * so they are a warning, and start-up goes on. */
static void test_receiver_not_in_bu_warned(void **state)
{
	const struct edit e[] = { { "[-327.67|327.67] \"deg/s\" GRIPD", "[-327.67|327.67] \"deg/s\" GRIPD,Nobody" },
				  { NULL, NULL } };
	char buf[512], edited[FIX_TEXT_MAX];
	char want[64];

	(void)state;
	fix_expect_ok(NULL, NULL, NULL);
	assert_int_equal(dbcuse_warning(&fix_svc, &fix_cfg, 0, buf, sizeof(buf)), 0);
	fix_apply(edited, fix_dbc, e);
	fix_expect_ok(e, NULL, NULL);
	assert_int_equal(dbcuse_warning(&fix_svc, &fix_cfg, 0, buf, sizeof(buf)), 1);
	print_message("  -> %s\n", buf);
	snprintf(want, sizeof(want), "in.dbc:%u:%u: signal ESP_DYN_YAW_RATE", fix_line_of(edited, YAW),
		 fix_column_of(edited, "Nobody"));
	assert_non_null(strstr(buf, want));
	assert_int_equal(dbcuse_warning(&fix_svc, &fix_cfg, 1, buf, sizeof(buf)), 0);
}

/* A flaw in a signal or message nobody uses is no reason to refuse the file:
 * the steering-wheel speed (not mapped) with a factor of 0, and a message
 * outside the configuration of 9 classic bytes. */
static void test_unused_flaws_accepted(void **state)
{
	const struct edit e[] = { { "ESP_STR_SWA_SPEED : 32|16@1- (1,0)", "ESP_STR_SWA_SPEED : 32|16@1- (0,0)" },
				  { "BO_ 772 GRIPD_LEARN: 8 GRIPD", "BO_ 772 GRIPD_LEARN: 9 Stranger" },
				  { NULL, NULL } };

	(void)state;
	fix_expect_ok(e, NULL, NULL);
}

/* The output DBC's signals are checked the same: an infinite factor on the
 * sideslip signal, a VALID bit sent by a node BU_ does not list. */
static void test_output_flaws_refused(void **state)
{
	const struct edit inf[] = { { "GRIPD_SS_BETA : 16|16@1- (0.001,0)", "GRIPD_SS_BETA : 16|16@1- (1e999,0)" },
				    { NULL, NULL } };
	const struct edit tx[] = { { "BO_ 768 GRIPD_SIDESLIP: 8 GRIPD", "BO_ 768 GRIPD_SIDESLIP: 8 Stranger" },
				   { NULL, NULL } };
	const char *const n_inf[] = { "GRIPD_SS_BETA", "Beta= in [Output GRIPD_SIDESLIP]", "factor", NULL };
	const char *const n_tx[] = { "GRIPD_SIDESLIP", "transmitter", NULL };
	char edited[FIX_TEXT_MAX];

	(void)state;
	fix_apply(edited, fix_dbc, inf);
	fix_expect_error(NULL, inf, NULL, "out.dbc", fix_line_of(edited, "GRIPD_SS_BETA : "),
			 fix_column_of(edited, "1e999"), n_inf);
	fix_apply(edited, fix_dbc, tx);
	fix_expect_error(NULL, tx, NULL, "out.dbc", fix_line_of(edited, "BO_ 768 "),
			 fix_column_of(edited, "Stranger"), n_tx);
}

/* The twin of every refusal above: the unedited files start. */
static void test_unedited_start(void **state)
{
	(void)state;
	fix_expect_ok(NULL, NULL, NULL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_flaws_recorded),
		cmocka_unit_test(test_gripd_dbc_clean),
		cmocka_unit_test(test_signal_in_empty_message),
		cmocka_unit_test(test_reparse_resets),
		cmocka_unit_test(test_factor_zero_refused),
		cmocka_unit_test(test_factor_inf_refused),
		cmocka_unit_test(test_factor_underflow_refused),
		cmocka_unit_test(test_offset_inf_refused),
		cmocka_unit_test(test_min_above_max_refused),
		cmocka_unit_test(test_signed_bit_refused),
		cmocka_unit_test(test_classic_length_refused),
		cmocka_unit_test(test_two_multiplexers_refused),
		cmocka_unit_test(test_transmitter_not_in_bu_refused),
		cmocka_unit_test(test_receiver_not_in_bu_warned),
		cmocka_unit_test(test_unused_flaws_accepted),
		cmocka_unit_test(test_output_flaws_refused),
		cmocka_unit_test(test_unedited_start),
	};

	return cmocka_run_group_tests(tests, fix_setup, NULL);
}
