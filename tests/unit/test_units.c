/* Input units: the DBC's unit decides, Unit= may only restate it, a signal without
 * one needs Unit=, and the deliberate bypass for tests of what wrong units do. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/units.h"

#include "startup_fixture.h"

#define DEG (3.14159265358979323846 / 180.0)

/* gripd-sim.conf's [YawRate] and [WheelSpeedFL] Unit= lines */
#define YAW_UNIT "Signal=ESP_DYN_YAW_RATE\nUnit=deg/s\n"
#define WS_UNIT "Signal=ESP_WS_FL\nUnit=km/h\n"
/* gripd.dbc's ESP_DYN_YAW_RATE unit */
#define YAW_DBC "[-327.67|327.67] \"deg/s\""

static double yaw_scale(void)
{
	return fix_svc.channels[CONFIG_SENSOR_YAW_RATE].scale;
}

static void test_dbc_unit_names(void **state)
{
	enum config_quantity q;
	double scale, offset;

	(void)state;
	assert_int_equal(units_of_dbc("deg/s", &q, &scale, &offset), 0);
	assert_int_equal(q, CONFIG_Q_RATE);
	assert_true(fabs(scale - DEG) < 1e-15);
	assert_int_equal(units_of_dbc("Unit_DegreOfArcPerSecon", &q, &scale, &offset), 0);
	assert_int_equal(q, CONFIG_Q_RATE);
	assert_true(fabs(scale - DEG) < 1e-15);
	assert_int_equal(units_of_dbc("Unit_KiloMeterPerHour", &q, &scale, &offset), 0);
	assert_int_equal(q, CONFIG_Q_SPEED);
	assert_true(fabs(scale - 1.0 / 3.6) < 1e-15);
	assert_int_equal(units_of_dbc("Unit_ForceOfGravi", &q, &scale, &offset), 0);
	assert_int_equal(q, CONFIG_Q_ACCEL);
	assert_int_equal(units_of_dbc("\xC2\xB0", &q, &scale, &offset), 0);
	assert_int_equal(q, CONFIG_Q_ANGLE);
	assert_int_equal(units_of_dbc("\xB0/s", &q, &scale, &offset), 0);
	assert_int_equal(q, CONFIG_Q_RATE);
	assert_int_equal(units_of_dbc("", &q, &scale, &offset), -ENOENT);
	assert_int_equal(units_of_dbc("-", &q, &scale, &offset), -ENOENT);
	assert_int_equal(units_of_dbc("1", &q, &scale, &offset), -EINVAL);
	assert_int_equal(units_of_dbc("furlong/fortnight", &q, &scale, &offset), -EINVAL);
}

/* The finding: Unit=rad/s on a deg/s yaw rate passed; now an error at the
 * Unit= line naming the signal, the DBC's unit and the configured one. */
static void test_wrong_rate_unit_refused(void **state)
{
	const struct edit c[] = { { YAW_UNIT, "Signal=ESP_DYN_YAW_RATE\nUnit=rad/s\n" }, { NULL, NULL } };
	const char *const needles[] = { "ESP_DYN_YAW_RATE", "'deg/s'", "Unit=rad/s", NULL };

	(void)state;
	fix_apply(fix_conf_text, fix_conf, c);
	fix_expect_error(NULL, NULL, c, "gripd.conf", fix_line_of(fix_conf_text, "Unit=rad/s"), 0, needles);
}

/* Unit=m/s on a km/h wheel speed. */
static void test_wrong_speed_unit_refused(void **state)
{
	const struct edit c[] = { { WS_UNIT, "Signal=ESP_WS_FL\nUnit=m/s\n" }, { NULL, NULL } };
	const char *const needles[] = { "ESP_WS_FL", "'km/h'", "Unit=m/s", NULL };

	(void)state;
	fix_apply(fix_conf_text, fix_conf, c);
	fix_expect_error(NULL, NULL, c, "gripd.conf", fix_line_of(fix_conf_text, "Unit=m/s"), 0, needles);
}

/* Unit= left out meant the SI unit (rad/s for a deg/s signal); now the DBC's
 * unit is read. The twin: Unit= restating it gives the same conversion. */
static void test_unit_from_dbc(void **state)
{
	const struct edit c[] = { { YAW_UNIT, "Signal=ESP_DYN_YAW_RATE\n" }, { NULL, NULL } };

	(void)state;
	fix_expect_ok(NULL, NULL, c);
	assert_true(fabs(yaw_scale() - DEG) < 1e-15);
	fix_expect_ok(NULL, NULL, NULL);
	assert_true(fabs(yaw_scale() - DEG) < 1e-15);
	assert_true(fabs(fix_svc.channels[CONFIG_SENSOR_WHEEL_SPEED_FL].scale - 1.0 / 3.6) < 1e-15);
}

/* A signal without a unit needs Unit=; with it, Unit= decides. */
static void test_no_dbc_unit_needs_unit(void **state)
{
	const struct edit d[] = { { YAW_DBC, "[-327.67|327.67] \"\"" }, { NULL, NULL } };
	const struct edit c[] = { { YAW_UNIT, "Signal=ESP_DYN_YAW_RATE\n" }, { NULL, NULL } };
	const char *const needles[] = { "ESP_DYN_YAW_RATE", "no unit", "Unit=", NULL };

	(void)state;
	fix_apply(fix_conf_text, fix_conf, c);
	fix_expect_error(d, NULL, c, "gripd.conf", fix_line_of(fix_conf_text, "Signal=ESP_DYN_YAW_RATE"), 0,
			 needles);
	fix_expect_ok(d, NULL, NULL);
	assert_true(fabs(yaw_scale() - DEG) < 1e-15);
}

/* A unit gripd does not know needs Unit= as well. */
static void test_unknown_dbc_unit_needs_unit(void **state)
{
	const struct edit d[] = { { YAW_DBC, "[-327.67|327.67] \"grad/s\"" }, { NULL, NULL } };
	const struct edit c[] = { { YAW_UNIT, "Signal=ESP_DYN_YAW_RATE\n" }, { NULL, NULL } };
	const char *const needles[] = { "ESP_DYN_YAW_RATE", "'grad/s'", "does not know", NULL };

	(void)state;
	fix_apply(fix_conf_text, fix_conf, c);
	fix_expect_error(d, NULL, c, "gripd.conf", fix_line_of(fix_conf_text, "Signal=ESP_DYN_YAW_RATE"), 0,
			 needles);
	fix_expect_ok(d, NULL, NULL);
}

/* Vector's unit names (VW MQB): Unit= may restate them, not contradict them. */
static void test_vector_unit_names(void **state)
{
	const struct edit d[] = { { YAW_DBC, "[-327.67|327.67] \"Unit_DegreOfArcPerSecon\"" }, { NULL, NULL } };
	const struct edit c[] = { { YAW_UNIT, "Signal=ESP_DYN_YAW_RATE\nUnit=rad/s\n" }, { NULL, NULL } };
	const char *const needles[] = { "'Unit_DegreOfArcPerSecon'", "Unit=rad/s", NULL };

	(void)state;
	fix_expect_ok(d, NULL, NULL);
	assert_true(fabs(yaw_scale() - DEG) < 1e-15);
	fix_apply(fix_conf_text, fix_conf, c);
	fix_expect_error(d, NULL, c, "gripd.conf", fix_line_of(fix_conf_text, "Unit=rad/s"), 0, needles);
}

/* A DBC unit of another quantity: the wrong signal is mapped. */
static void test_wrong_quantity_refused(void **state)
{
	const struct edit d[] = { { "ESP_WS_FL : 12|13@1+ (0.03,0) [0|245.7] \"km/h\"",
				    "ESP_WS_FL : 12|13@1+ (0.03,0) [0|245.7] \"deg\"" },
				  { NULL, NULL } };
	const char *const needles[] = { "ESP_WS_FL", "'deg'", "an angle", "a speed", NULL };

	(void)state;
	fix_expect_error(d, NULL, NULL, "gripd.conf", fix_line_of(fix_conf, "Signal=ESP_WS_FL"), 0, needles);
}

/* Scale=/Offset= is for a signal the DBC gives no unit gripd knows. */
static void test_scale_only_without_dbc_unit(void **state)
{
	const struct edit c[] = { { YAW_UNIT, "Signal=ESP_DYN_YAW_RATE\nScale=0.0174532925199\n" },
				  { NULL, NULL } };
	const struct edit d[] = { { YAW_DBC, "[-327.67|327.67] \"\"" }, { NULL, NULL } };
	const char *const needles[] = { "Scale=", "ESP_DYN_YAW_RATE", "'deg/s'", NULL };

	(void)state;
	fix_apply(fix_conf_text, fix_conf, c);
	fix_expect_error(NULL, NULL, c, "gripd.conf", fix_line_of(fix_conf_text, "Scale="), 0, needles);
	fix_expect_ok(d, NULL, c);
	assert_true(fabs(yaw_scale() - 0.0174532925199) < 1e-15);
}

/* AddSignal= is added in Signal='s unit: a deg/s signal added to a deg angle
 * is refused; the twin, the same signal in deg, starts. */
static void test_add_signal_unit(void **state)
{
	const struct edit c[] = { { "Signal=ESP_STR_SWA\n", "Signal=ESP_STR_SWA\nAddSignal=ESP_STR_SWA_SPEED\n" },
				  { NULL, NULL } };
	const struct edit d[] = { { "[-32768|32767] \"deg/s\"", "[-32768|32767] \"deg\"" }, { NULL, NULL } };
	const char *const needles[] = { "ESP_STR_SWA_SPEED", "'deg/s'", "ESP_STR_SWA", "'deg'", NULL };

	(void)state;
	fix_apply(fix_conf_text, fix_conf, c);
	fix_expect_error(NULL, NULL, c, "gripd.conf", fix_line_of(fix_conf_text, "AddSignal="), 0, needles);
	fix_expect_ok(d, NULL, c);
}

/* [DBC] UnsafeSkipUnitCheck=yes: the wrong unit is used as given (for a
 * test of what it does), and start-up says so. =no checks as usual. */
static void test_unit_check_bypass(void **state)
{
	const struct edit c[] = { { YAW_UNIT, "Signal=ESP_DYN_YAW_RATE\nUnit=rad/s\n" },
				  { "[DBC]\n", "[DBC]\nUnsafeSkipUnitCheck=yes\n" },
				  { NULL, NULL } };
	const struct edit c_no[] = { { YAW_UNIT, "Signal=ESP_DYN_YAW_RATE\nUnit=rad/s\n" },
				     { "[DBC]\n", "[DBC]\nUnsafeSkipUnitCheck=no\n" },
				     { NULL, NULL } };
	char buf[512];

	(void)state;
	fix_expect_ok(NULL, NULL, c);
	assert_true(yaw_scale() == 1.0);
	assert_true(fix_cfg.unit_check_skipped);
	assert_int_equal(dbcuse_warning(&fix_svc, &fix_cfg, 0, buf, sizeof(buf)), 1);
	print_message("  -> %s\n", buf);
	assert_non_null(strstr(buf, "UnsafeSkipUnitCheck=yes"));
	assert_non_null(strstr(buf, "gripd.conf:"));
	assert_int_equal(dbcuse_warning(&fix_svc, &fix_cfg, 1, buf, sizeof(buf)), 0);
	fix_expect_error(NULL, NULL, c_no, "gripd.conf", 0, 0, NULL);
	assert_false(fix_cfg.unit_check_skipped);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_dbc_unit_names),
		cmocka_unit_test(test_wrong_rate_unit_refused),
		cmocka_unit_test(test_wrong_speed_unit_refused),
		cmocka_unit_test(test_unit_from_dbc),
		cmocka_unit_test(test_no_dbc_unit_needs_unit),
		cmocka_unit_test(test_unknown_dbc_unit_needs_unit),
		cmocka_unit_test(test_vector_unit_names),
		cmocka_unit_test(test_wrong_quantity_refused),
		cmocka_unit_test(test_scale_only_without_dbc_unit),
		cmocka_unit_test(test_add_signal_unit),
		cmocka_unit_test(test_unit_check_bypass),
	};

	return cmocka_run_group_tests(tests, fix_setup, NULL);
}
