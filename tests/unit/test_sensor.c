/* Tests of signal-to-input conversion: sign-magnitude pairs, added fractions, units, inversion, NA values, qualifiers, ranges. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/codec.h"
#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/sensor.h"

/* The diagnostic as a user reads it: "file:line:column: message". */
static const char *text_of(const struct diag *d)
{
	static char buf[DIAG_FILE_MAX + DIAG_MSG_MAX + 48];

	diag_format(d, buf, sizeof(buf));
	return buf;
}

#define DEG (M_PI / 180.0)

/* One message in both byte orders: a VW-like sign-magnitude yaw rate, a
 * Toyota-like Motorola angle with its fraction, a signed value with an NA
 * code, a 2-bit qualifier. */
static const char test_dbc[] =
	"VERSION \"\"\n"
	"BU_: ESP GRIPD\n"
	"BO_ 257 TEST: 8 ESP\n"
	" SG_ MAG : 40|14@1+ (0.01,0) [0|163.82] \"deg/s\" GRIPD\n"
	" SG_ SIGN : 54|1@1+ (1,0) [0|1] \"\" GRIPD\n"
	" SG_ QUAL : 12|2@1+ (1,0) [0|3] \"\" GRIPD\n"
	" SG_ ANGLE : 3|12@0- (1.5,0) [-500|500] \"deg\" GRIPD\n"
	" SG_ FRACTION : 39|4@0- (0.1,0) [-0.7|0.7] \"deg\" GRIPD\n"
	" SG_ SIGNED : 16|16@1- (0.001,0) [-32.767|32.767] \"m/s^2\" GRIPD\n";

static struct dbc db;
static struct gripd_config cfg;

static int setup(void **state)
{
	struct diag err;

	(void)state;
	return dbc_parse_buffer(&db, test_dbc, sizeof(test_dbc) - 1, "test.dbc", &err);
}

static const struct dbc_signal *sig(const char *name)
{
	const struct dbc_signal *s = dbc_find_signal(&db, NULL, name);

	assert_non_null(s);
	return s;
}

static void put(uint8_t *d, const char *name, double v)
{
	assert_true(codec_encode(&db, sig(name), v, d, 8) >= 0);
}

static void put_raw(uint8_t *d, const char *name, uint64_t raw)
{
	assert_int_equal(codec_put_bits(sig(name), raw, d, 8), 0);
}

/* A channel on input in with the signals named. */
static void channel(struct sensor_channel *ch, enum config_sensor in, const char *signal,
		    const char *sign, const char *add, const char *qual, const char *unit)
{
	struct config_channel *cc = &cfg.channels[in];
	struct diag err;

	config_defaults(&cfg);
	snprintf(cfg.path, sizeof(cfg.path), "t.conf");
	cc->mapped = true;
	snprintf(cc->message, sizeof(cc->message), "TEST");
	snprintf(cc->signal, sizeof(cc->signal), "%s", signal);
	snprintf(cc->sign_signal, sizeof(cc->sign_signal), "%s", sign ? sign : "");
	snprintf(cc->add_signal, sizeof(cc->add_signal), "%s", add ? add : "");
	snprintf(cc->qualifier, sizeof(cc->qualifier), "%s", qual ? qual : "");
	if (unit)
		assert_int_equal(config_unit(config_sensor_quantity(in), unit, &cc->scale, &cc->offset), 0);
	memset(&err, 0, sizeof(err));
	if (sensor_init(ch, &cfg, in, &db, 0, &err) < 0)
		fail_msg("%s", err.msg);
}

static void test_sign_magnitude(void **state)
{
	static const double yaw_dps[] = { 0.0, 12.34, -12.34, 163.82, -0.01, -45.6 };
	struct sensor_channel ch;
	uint8_t d[8];
	size_t i;

	(void)state;
	channel(&ch, CONFIG_SENSOR_YAW_RATE, "MAG", "SIGN", NULL, NULL, "deg/s");
	for (i = 0; i < sizeof(yaw_dps) / sizeof(yaw_dps[0]); i++) {
		memset(d, 0, sizeof(d));
		put(d, "MAG", fabs(yaw_dps[i]));
		put_raw(d, "SIGN", yaw_dps[i] < 0.0 ? 1u : 0u);
		if (fabs(yaw_dps[i]) * DEG > 2.5) {
			/* 163.82 deg/s is 2.86 rad/s: outside the default +-2.5 */
			assert_int_equal(sensor_sample(&ch, d, 8, (int64_t)i), SENSOR_IMPLAUSIBLE);
			continue;
		}
		assert_int_equal(sensor_sample(&ch, d, 8, (int64_t)i), SENSOR_OK);
		assert_true(fabs(ch.value - yaw_dps[i] * DEG) < 1e-12);
	}
	/* SignNegative=0: the other polarity */
	cfg.channels[CONFIG_SENSOR_YAW_RATE].sign_negative = 0;
	assert_int_equal(sensor_init(&ch, &cfg, CONFIG_SENSOR_YAW_RATE, &db, 0, NULL), 0);
	memset(d, 0, sizeof(d));
	put(d, "MAG", 10.0);
	put_raw(d, "SIGN", 0);
	assert_int_equal(sensor_sample(&ch, d, 8, 100), SENSOR_OK);
	assert_true(fabs(ch.value + 10.0 * DEG) < 1e-12);
	/* a signed magnitude or a wide sign field is refused at init */
	{
		struct diag err;

		snprintf(cfg.channels[CONFIG_SENSOR_YAW_RATE].signal, CONFIG_NAME_MAX, "SIGNED");
		assert_int_equal(sensor_init(&ch, &cfg, CONFIG_SENSOR_YAW_RATE, &db, 0, &err), -EINVAL);
		assert_non_null(strstr(err.msg, "signed already"));
		snprintf(cfg.channels[CONFIG_SENSOR_YAW_RATE].signal, CONFIG_NAME_MAX, "MAG");
		snprintf(cfg.channels[CONFIG_SENSOR_YAW_RATE].sign_signal, CONFIG_NAME_MAX, "QUAL");
		assert_int_equal(sensor_init(&ch, &cfg, CONFIG_SENSOR_YAW_RATE, &db, 0, &err), -EINVAL);
		assert_non_null(strstr(err.msg, "at most 1"));
	}
}

static void test_added_fraction_motorola(void **state)
{
	struct sensor_channel ch;
	uint8_t d[8];
	int a, fr;

	(void)state;
	channel(&ch, CONFIG_SENSOR_STEERING_WHEEL_ANGLE, "ANGLE", NULL, "FRACTION", NULL, "deg");
	/* every 1.5 deg step with every fraction -0.7..0.7 */
	for (a = -100; a <= 100; a += 7) {
		for (fr = -7; fr <= 7; fr++) {
			double want = a * 1.5 + fr * 0.1;

			memset(d, 0, sizeof(d));
			put(d, "ANGLE", a * 1.5);
			put(d, "FRACTION", fr * 0.1);
			assert_int_equal(sensor_sample(&ch, d, 8, 1), SENSOR_OK);
			if (fabs(ch.value - want * DEG) > 1e-12)
				fail_msg("angle %d fraction %d: %.15g rad, want %.15g", a, fr, ch.value,
					 want * DEG);
		}
	}
}

static void test_invert_offset_na_qualifier_range(void **state)
{
	struct config_channel *cc = &cfg.channels[CONFIG_SENSOR_AY];
	struct sensor_channel ch;
	uint8_t d[8];

	(void)state;
	channel(&ch, CONFIG_SENSOR_AY, "SIGNED", NULL, NULL, "QUAL", NULL);
	cc->invert = true;
	cc->scale = 2.0;
	cc->offset = 0.25;
	cc->n_na = 2;
	cc->na_raw[0] = -32768; /* signed raw, sign-extended */
	cc->na_raw[1] = 32767;
	cc->qualifier_bad = 2;  /* a 2-bit qualifier: only 2 is bad */
	cc->min = -10.0;
	cc->max = 10.0;
	assert_int_equal(sensor_init(&ch, &cfg, CONFIG_SENSOR_AY, &db, 0, NULL), 0);

	memset(d, 0, sizeof(d));
	put(d, "SIGNED", 1.5);
	put_raw(d, "QUAL", 1);
	assert_int_equal(sensor_sample(&ch, d, 8, 1000), SENSOR_OK);
	assert_true(fabs(ch.value - -(1.5 * 2.0 + 0.25)) < 1e-12);
	assert_true(ch.last_good_us == 1000);
	/* the qualifier's bad value */
	put_raw(d, "QUAL", 2);
	put(d, "SIGNED", 3.0);
	assert_int_equal(sensor_sample(&ch, d, 8, 2000), SENSOR_QUALIFIER);
	assert_true(fabs(ch.value - -3.25) < 1e-12); /* unchanged */
	assert_true(ch.last_good_us == 1000);
	put_raw(d, "QUAL", 3);
	/* NA codes, including the negative one */
	put_raw(d, "SIGNED", 0x8000u);
	assert_int_equal(sensor_sample(&ch, d, 8, 3000), SENSOR_NOT_AVAILABLE);
	put_raw(d, "SIGNED", 0x7FFFu);
	assert_int_equal(sensor_sample(&ch, d, 8, 4000), SENSOR_NOT_AVAILABLE);
	/* outside Min..Max after conversion: 5 * 2 + 0.25 = 10.25 */
	put(d, "SIGNED", 5.0);
	assert_int_equal(sensor_sample(&ch, d, 8, 5000), SENSOR_IMPLAUSIBLE);
	put(d, "SIGNED", -4.8);
	assert_int_equal(sensor_sample(&ch, d, 8, 6000), SENSOR_OK);
	assert_true(fabs(ch.value - 9.35) < 1e-9);
	assert_int_equal(ch.n.samples, 6);
	assert_int_equal(ch.n.accepted, 2);
	assert_int_equal(ch.n.qualifier, 1);
	assert_int_equal(ch.n.not_available, 2);
	assert_int_equal(ch.n.implausible, 1);
	/* freshness: a good run of 1 after the rejection, usable within the timeout */
	assert_int_equal(ch.good_run, 1);
	assert_true(sensor_usable(&ch, 6000 + 39999, 40000));
	assert_false(sensor_usable(&ch, 6000 + 40000, 40000));
	assert_false(sensor_fresh(&ch, 7000, 40000, 3));
	assert_true(sensor_fresh(&ch, 7000, 40000, 1));
	sensor_interrupt(&ch);
	assert_false(sensor_fresh(&ch, 7000, 40000, 1));
	assert_true(sensor_usable(&ch, 7000, 40000));
	/* a signal the message does not have: the config key is named */
	{
		struct diag err;

		snprintf(cc->qualifier, CONFIG_NAME_MAX, "NOPE");
		cc->qualifier_where.line = 17;
		snprintf(cc->qualifier_where.key, INI_NAME_MAX, "Qualifier");
		snprintf(cc->qualifier_where.section, INI_NAME_MAX, "AccelY");
		assert_int_equal(sensor_init(&ch, &cfg, CONFIG_SENSOR_AY, &db, 0, &err), -EINVAL);
		assert_string_equal(text_of(&err), "t.conf:17: key 'Qualifier' in [AccelY]: message TEST of the "
					     "input DBC has no signal NOPE");
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_sign_magnitude),
		cmocka_unit_test(test_added_fraction_motorola),
		cmocka_unit_test(test_invert_offset_na_qualifier_range),
	};

	return cmocka_run_group_tests(tests, setup, NULL);
}
