/* The output DBC against what gripd writes: no estimate on the CRC or counter bits, no
 * two estimates in one bit, every status bit able to say 0 and 1. Each edit of
 * gripd.dbc's GRIPD_SIDESLIP loaded before and made frames carry nonsense. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/outcheck.h"

#include "startup_fixture.h"

/* The output DBC edited (the input DBC is the unedited gripd.dbc); refused at
 * the configuration key key= of [Output GRIPD_SIDESLIP]. */
static void expect_refused(const struct edit *out, const struct edit *conf, const char *key,
			   const char *const *needles)
{
	char at[64];

	fix_apply(fix_conf_text, fix_conf, conf);
	snprintf(at, sizeof(at), "\n%s=", key);
	fix_expect_error(NULL, out, conf, "gripd.conf", fix_line_of(fix_conf_text, at) + 1, 0, needles);
	snprintf(at, sizeof(at), "key '%s' in [Output GRIPD_SIDESLIP]", key);
	if (!strstr(fix_err.msg, at))
		fail_msg("the message does not name %s", at);
}

/* The finding: beta over the CRC byte. */
static void test_estimate_on_crc_refused(void **state)
{
	const struct edit e[] = { { "GRIPD_SS_BETA : 16|16@1-", "GRIPD_SS_BETA : 0|16@1-" }, { NULL, NULL } };
	const char *const needles[] = { "GRIPD_SS_BETA", "byte 0", "CRC", NULL };

	(void)state;
	expect_refused(e, NULL, "Beta", needles);
}

/* A status bit in the alive counter's nibble. */
static void test_status_on_counter_refused(void **state)
{
	const struct edit e[] = { { "GRIPD_SS_MU_OBSERVABLE : 13|1@1+", "GRIPD_SS_MU_OBSERVABLE : 9|1@1+" },
				  { NULL, NULL } };
	const char *const needles[] = { "GRIPD_SS_MU_OBSERVABLE", "byte 1", "alive counter", NULL };

	(void)state;
	expect_refused(e, NULL, "MuObservable", needles);
}

/* Byte 0 is free when the frame is sent without E2E protection: the twin. */
static void test_byte0_free_without_e2e(void **state)
{
	const struct edit e[] = { { "GRIPD_SS_NIS : 56|8@1+", "GRIPD_SS_NIS : 0|8@1+" }, { NULL, NULL } };
	const struct edit none[] = { { "[Output GRIPD_SIDESLIP]\nE2E=profile2\nDataID=0x00\n",
				       "[Output GRIPD_SIDESLIP]\nE2E=none\n" },
				     { NULL, NULL } };
	const char *const needles[] = { "GRIPD_SS_NIS", "byte 0", NULL };

	(void)state;
	expect_refused(e, NULL, "NIS", needles);
	fix_expect_ok(NULL, e, none);
}

/* Two estimates sharing bits: beta's sd moved onto beta. */
static void test_overlapping_estimates_refused(void **state)
{
	const struct edit e[] = { { "GRIPD_SS_BETA_SD : 32|8@1+", "GRIPD_SS_BETA_SD : 24|8@1+" }, { NULL, NULL } };
	const char *const needles[] = { "GRIPD_SS_BETA_SD", "GRIPD_SS_BETA ", "Beta=", "byte 3", NULL };

	(void)state;
	expect_refused(e, NULL, "BetaSD", needles);
}

/* One signal named for two estimates. */
static void test_one_signal_two_estimates_refused(void **state)
{
	const struct edit c[] = { { "BetaSD=GRIPD_SS_BETA_SD\n", "BetaSD=GRIPD_SS_BETA\n" }, { NULL, NULL } };
	const char *const needles[] = { "GRIPD_SS_BETA", "Beta= already", NULL };

	(void)state;
	expect_refused(NULL, c, "BetaSD", needles);
}

/* The finding: a VALID bit with an offset of 1 can only say 1 (raw 0) and
 * saturates for 0; a factor of 2 cannot say 1. */
static void test_status_bit_values(void **state)
{
	const struct edit off[] = { { "GRIPD_SS_VALID : 12|1@1+ (1,0)", "GRIPD_SS_VALID : 12|1@1+ (1,1)" },
				    { NULL, NULL } };
	const struct edit fac[] = { { "GRIPD_SS_VALID : 12|1@1+ (1,0)", "GRIPD_SS_VALID : 12|1@1+ (2,0)" },
				    { NULL, NULL } };
	const char *const needles[] = { "GRIPD_SS_VALID", "0 and 1", NULL };

	(void)state;
	expect_refused(off, NULL, "Valid", needles);
	expect_refused(fac, NULL, "Valid", needles);
}

/* The unedited output DBC passes, and so do the frames' own CRC and counter
 * signals beside the estimates (gripd does not write them by name). */
static void test_unedited_passes(void **state)
{
	(void)state;
	fix_expect_ok(NULL, NULL, NULL);
	assert_int_equal(outcheck_outputs(&fix_svc, &fix_cfg, &fix_err), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_estimate_on_crc_refused),
		cmocka_unit_test(test_status_on_counter_refused),
		cmocka_unit_test(test_byte0_free_without_e2e),
		cmocka_unit_test(test_overlapping_estimates_refused),
		cmocka_unit_test(test_one_signal_two_estimates_refused),
		cmocka_unit_test(test_status_bit_values),
		cmocka_unit_test(test_unedited_passes),
	};

	return cmocka_run_group_tests(tests, fix_setup, NULL);
}
