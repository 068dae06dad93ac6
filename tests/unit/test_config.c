/* Tests of the configuration reader: defaults, units, sign-magnitude keys, every error with file, line and key. */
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

#include "gripd/config.h"
#include "gripd/e2e.h"

#define NAME "test.conf"

/* The diagnostic as a user reads it: "file:line:column: message". */
static const char *text_of(const struct diag *d)
{
	static char buf[DIAG_FILE_MAX + DIAG_MSG_MAX + 48];

	diag_format(d, buf, sizeof(buf));
	return buf;
}

/* |a - b| <= eps, with both values printed when it fails. */
#define assert_near(a, b, eps) near_check((a), (b), (eps), #a, __FILE__, __LINE__)
static void near_check(double a, double b, double eps, const char *what, const char *file, int line)
{
	if (!(fabs(a - b) <= eps)) {
		print_error("%s:%d: %s = %.17g, expected %.17g +- %g\n", file, line, what, a, b, eps);
		fail();
	}
}

/* A small valid configuration for gripd's own DBC. */
static const char base[] =
	"[Interface]\n"
	"Input=vcan0\n"
	"\n"
	"[DBC]\n"
	"Input=in.dbc\n"
	"Output=/abs/out.dbc\n"
	"\n"
	"[Estimator]\n"
	"Trigger=ESP_DYNAMICS\n"
	"\n"
	"[Message ESP_WHEEL_SPEEDS]\n"
	"E2E=profile2\n"
	"DataID=0xB0\n"
	"\n"
	"[Message ESP_DYNAMICS]\n"
	"E2E=profile2\n"
	"DataID=0xB1\n"
	"\n"
	"[Message ESP_STEERING]\n"
	"E2E=none\n"
	"Timeout=45ms\n"
	"\n"
	"[SteeringWheelAngle]\n"
	"Message=ESP_STEERING\n"
	"Signal=ESP_STR_SWA\n"
	"Unit=deg\n"
	"\n"
	"[WheelSpeedFL]\n"
	"Message=ESP_WHEEL_SPEEDS\n"
	"Signal=ESP_WS_FL\n"
	"Unit=km/h\n"
	"NotAvailable=8191\n"
	"\n"
	"[WheelSpeedFR]\n"
	"Message=ESP_WHEEL_SPEEDS\n"
	"Signal=ESP_WS_FR\n"
	"Unit=km/h\n"
	"\n"
	"[WheelSpeedRL]\n"
	"Message=ESP_WHEEL_SPEEDS\n"
	"Signal=ESP_WS_RL\n"
	"Unit=km/h\n"
	"\n"
	"[WheelSpeedRR]\n"
	"Message=ESP_WHEEL_SPEEDS\n"
	"Signal=ESP_WS_RR\n"
	"Unit=km/h\n"
	"\n"
	"[YawRate]\n"
	"Message=ESP_DYNAMICS\n"
	"Signal=ESP_DYN_YAW_RATE\n"
	"Unit=deg/s\n"
	"Qualifier=ESP_DYN_QBIT_YAW\n"
	"NotAvailable=-32768\n"
	"\n"
	"[AccelX]\n"
	"Message=ESP_DYNAMICS\n"
	"Signal=ESP_DYN_AX\n"
	"\n"
	"[AccelY]\n"
	"Message=ESP_DYNAMICS\n"
	"Signal=ESP_DYN_AY\n"
	"Scale=2\n"
	"Offset=0.5\n"
	"Invert=yes\n"
	"\n"
	"[Output GRIPD_SIDESLIP]\n"
	"Beta=GRIPD_SS_BETA\n"
	"Valid=GRIPD_SS_VALID\n"
	"\n"
	"[Vehicle]\n"
	"\n"
	"[Tuning]\n";

/* base with the first occurrence of find replaced by repl (caller frees). */
static char *edit(const char *find, const char *repl)
{
	const char *p = strstr(base, find);
	size_t n;
	char *out;

	assert_non_null(p);
	n = strlen(base) - strlen(find) + strlen(repl) + 1;
	out = malloc(n);
	assert_non_null(out);
	snprintf(out, n, "%.*s%s%s", (int)(p - base), base, repl, p + strlen(find));
	return out;
}

/* 1-based line of the first line containing mark, 0 if none. */
static uint32_t line_of(const char *text, const char *mark)
{
	const char *p = strstr(text, mark);
	uint32_t line = 1;
	const char *q;

	if (!p)
		return 0;
	for (q = text; q < p; q++)
		if (*q == '\n')
			line++;
	return line;
}

static int load_text(const char *text, struct gripd_config *c, struct diag *err)
{
	return config_load_buffer(c, NAME, "/etc/gripd", text, strlen(text), NULL, err);
}

static void test_base_and_defaults(void **state)
{
	static struct gripd_config c;
	struct vehicle_params vp;
	struct observer_tuning tu;
	struct diag err;
	const struct config_channel *ch;

	(void)state;
	assert_int_equal(load_text(base, &c, &err), 0);
	assert_string_equal(c.if_input, "vcan0");
	assert_string_equal(c.if_output, "vcan0"); /* Output= defaults to Input= */
	assert_string_equal(c.dbc_input, "/etc/gripd/in.dbc");
	assert_string_equal(c.dbc_output, "/abs/out.dbc");
	assert_string_equal(c.trigger, "ESP_DYNAMICS");
	assert_int_equal(c.n_messages, 3);
	assert_int_equal(c.n_outputs, 1);
	assert_int_equal(c.timeout_cycles, 4);
	assert_int_equal(c.recovery_frames, 3);
	assert_true(c.settle_us == 200000);
	assert_true(c.max_step_us == 0);

	/* messages */
	assert_int_equal(c.messages[0].e2e, E2E_PROFILE_2);
	assert_int_equal(c.messages[0].data_ids[0], 0xB0);
	assert_int_equal(c.messages[0].data_ids[15], 0xB0);
	assert_true(c.messages[0].counter_check);
	assert_int_equal(c.messages[0].max_counter_delta, 2);
	assert_true(c.messages[0].timeout_us == 0); /* from GenMsgCycleTime later */
	assert_int_equal(c.messages[2].e2e, E2E_PROFILE_NONE);
	assert_false(c.messages[2].counter_check);
	assert_true(c.messages[2].timeout_us == 45000);

	/* channels: units, defaults, explicit scale */
	ch = &c.channels[CONFIG_SENSOR_STEERING_WHEEL_ANGLE];
	assert_true(ch->mapped);
	assert_string_equal(ch->message, "ESP_STEERING");
	assert_near(ch->scale, M_PI / 180.0, 1e-15);
	assert_int_equal(ch->sign_negative, 1);
	assert_true(ch->qualifier_bad == 1);
	assert_near(ch->min, -1000.0 * M_PI / 180.0, 1e-12);
	ch = &c.channels[CONFIG_SENSOR_WHEEL_SPEED_FL];
	assert_near(ch->scale, 1.0 / 3.6, 1e-15);
	assert_int_equal(ch->n_na, 1);
	assert_true(ch->na_raw[0] == 8191);
	assert_near(ch->min, 0.0, 0.0);
	assert_near(ch->max, 100.0, 0.0);
	ch = &c.channels[CONFIG_SENSOR_YAW_RATE];
	assert_true(ch->na_raw[0] == -32768);
	assert_string_equal(ch->qualifier, "ESP_DYN_QBIT_YAW");
	ch = &c.channels[CONFIG_SENSOR_AX];
	assert_near(ch->scale, 1.0, 0.0); /* no Unit=: already SI */
	assert_false(ch->invert);
	ch = &c.channels[CONFIG_SENSOR_AY];
	assert_near(ch->scale, 2.0, 0.0);
	assert_near(ch->offset, 0.5, 0.0);
	assert_true(ch->invert);
	assert_false(c.channels[CONFIG_SENSOR_BRAKE_PRESSURE].mapped);

	/* outputs: profile 2 by default, data ID left to the DBC */
	assert_string_equal(c.outputs[0].name, "GRIPD_SIDESLIP");
	assert_int_equal(c.outputs[0].e2e, E2E_PROFILE_2);
	assert_false(c.outputs[0].data_id_set);
	assert_string_equal(c.outputs[0].signal[CONFIG_EST_BETA], "GRIPD_SS_BETA");
	assert_string_equal(c.outputs[0].signal[CONFIG_EST_VALID], "GRIPD_SS_VALID");
	assert_string_equal(c.outputs[0].signal[CONFIG_EST_MU], "");
	assert_int_equal(c.outputs[0].signal_where[CONFIG_EST_BETA].line,
			 line_of(base, "Beta=GRIPD_SS_BETA"));

	/* vehicle and tuning: the core's defaults, field by field */
	memset(&vp, 0, sizeof(vp));
	memset(&tu, 0, sizeof(tu));
	vehicle_params_defaults(&vp);
	observer_tuning_defaults(&tu);
	assert_memory_equal(&c.vehicle, &vp, sizeof(vp));
	assert_memory_equal(&c.tuning, &tu, sizeof(tu));
}

static void test_sign_magnitude_and_lists(void **state)
{
	static struct gripd_config c;
	struct diag err;
	char *t = edit("Qualifier=ESP_DYN_QBIT_YAW\nNotAvailable=-32768\n",
		       "Qualifier=ESP_DYN_QBIT_YAW\nQualifierBad=0x0\nNotAvailable=16383, 0x3FFE -1\n"
		       "SignSignal=ESP_DYN_QBIT_AX\nSignNegative=0\nAddSignal=ESP_DYN_AY\n"
		       "Min=-1.5\nMax=1.25\n");

	(void)state;
	assert_int_equal(load_text(t, &c, &err), 0);
	assert_string_equal(c.channels[CONFIG_SENSOR_YAW_RATE].sign_signal, "ESP_DYN_QBIT_AX");
	assert_int_equal(c.channels[CONFIG_SENSOR_YAW_RATE].sign_negative, 0);
	assert_true(c.channels[CONFIG_SENSOR_YAW_RATE].qualifier_bad == 0);
	assert_string_equal(c.channels[CONFIG_SENSOR_YAW_RATE].add_signal, "ESP_DYN_AY");
	assert_int_equal(c.channels[CONFIG_SENSOR_YAW_RATE].n_na, 3);
	assert_true(c.channels[CONFIG_SENSOR_YAW_RATE].na_raw[0] == 16383);
	assert_true(c.channels[CONFIG_SENSOR_YAW_RATE].na_raw[1] == 0x3FFE);
	assert_true(c.channels[CONFIG_SENSOR_YAW_RATE].na_raw[2] == -1);
	assert_near(c.channels[CONFIG_SENSOR_YAW_RATE].min, -1.5, 0.0);
	assert_near(c.channels[CONFIG_SENSOR_YAW_RATE].max, 1.25, 0.0);
	assert_int_equal(c.channels[CONFIG_SENSOR_YAW_RATE].sign_where.line, line_of(t, "SignSignal="));
	free(t);
}

static void test_messages_and_vehicle_keys(void **state)
{
	static struct gripd_config c;
	struct diag err;
	char *t = edit("[Message ESP_STEERING]\nE2E=none\nTimeout=45ms\n",
		       "[Message ESP_STEERING]\nE2E=profile2\n"
		       "DataIDs=1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 0xFF\nCounter=no\n"
		       "MaxCounterDelta=5\nTimeout=0.1s\nRecoveryFrames=7\n");
	char *u;

	(void)state;
	assert_int_equal(load_text(t, &c, &err), 0);
	assert_int_equal(c.messages[2].data_ids[0], 1);
	assert_int_equal(c.messages[2].data_ids[15], 0xFF);
	assert_false(c.messages[2].counter_check);
	assert_int_equal(c.messages[2].max_counter_delta, 5);
	assert_true(c.messages[2].timeout_us == 100000);
	assert_int_equal(c.messages[2].recovery_frames, 7);
	free(t);

	u = edit("[Vehicle]\n", "[Vehicle]\nMass=1712\nDrive=awd\nSteeringRatio=16.88\n"
				"[Supervision]\nTimeoutCycles=6\nRecoveryFrames=5\nSettleTime=1.5s\n"
				"MaxStepGap=80ms\n[Tuning]\nInitialSD.Beta=0.02\nProcessSD.Mu=0.05\n"
				"MeasurementSD.Ay=0.3\nEstimateAyGain=yes\nMuMin=0.1\n");
	assert_int_equal(load_text(u, &c, &err), 0);
	assert_near((double)c.vehicle.mass_kg, 1712.0, 1e-3);
	assert_int_equal(c.vehicle.drive, VEHICLE_DRIVE_AWD);
	assert_near((double)c.vehicle.steering_ratio, 16.88, 1e-5);
	assert_int_equal(c.timeout_cycles, 6);
	assert_int_equal(c.recovery_frames, 5);
	assert_true(c.settle_us == 1500000);
	assert_true(c.max_step_us == 80000);
	assert_near((double)c.tuning.p0_sd[OBS_ST_BETA], 0.02, 1e-7);
	assert_near((double)c.tuning.q_sd_per_sqrt_s[OBS_ST_MU], 0.05, 1e-7);
	assert_near((double)c.tuning.r_sd[OBS_MEAS_AY], 0.3, 1e-7);
	assert_int_equal(c.tuning.estimate_ay_gain, 1);
	assert_near((double)c.tuning.mu_min, 0.1, 1e-7);
	free(u);
}

static void test_profile_layouts(void **state)
{
	static struct gripd_config c;
	struct diag err;
	char *t = edit("[Message ESP_STEERING]\nE2E=none\nTimeout=45ms\n",
		       "[Message ESP_STEERING]\nE2E=profile1\nDataID=0x0123\nDataIDMode=nibble\n"
		       "CRCOffset=56\nCounterOffset=4\nDataIDNibbleOffset=12\n");
	char *u = edit("[Message ESP_STEERING]\nE2E=none\nTimeout=45ms\n",
		       "[Message ESP_STEERING]\nE2E=profile5\nDataID=0xBEEF\nCRCOffset=16\n");

	(void)state;
	assert_int_equal(load_text(t, &c, &err), 0);
	assert_int_equal(c.messages[2].e2e, E2E_PROFILE_1);
	assert_int_equal(c.messages[2].data_id, 0x0123);
	assert_int_equal(c.messages[2].p1_id_mode, E2E_P1_ID_NIBBLE);
	assert_int_equal(c.messages[2].crc_offset_bits, 56);
	assert_int_equal(c.messages[2].counter_offset_bits, 4);
	assert_int_equal(c.messages[2].id_nibble_offset_bits, 12);
	assert_true(c.messages[2].counter_check);
	assert_int_equal(load_text(u, &c, &err), 0);
	assert_int_equal(c.messages[2].e2e, E2E_PROFILE_5);
	assert_int_equal(c.messages[2].data_id, 0xBEEF);
	assert_int_equal(c.messages[2].crc_offset_bits, 16);
	/* the defaults: AUTOSAR's (CRC byte 0, counter low nibble of byte 1, both ID bytes) */
	assert_int_equal(load_text(base, &c, &err), 0);
	assert_int_equal(c.messages[0].p1_id_mode, E2E_P1_ID_BOTH);
	assert_int_equal(c.messages[0].crc_offset_bits, 0);
	assert_int_equal(c.messages[0].counter_offset_bits, 8);
	free(t);
	free(u);
}

/* Each [Vehicle] and [Tuning] key sets its own field: every field differs
 * from the default once every key is given a value off the default. */
static void test_every_field_has_its_key(void **state)
{
	static struct gripd_config c, d;
	static const char *const veh =
		"Mass=1500\nYawInertia=2500\nL1=1.1\nL2=1.5\nTrack=1.6\nCGHeight=0.6\n"
		"SteeringRatio=16\nCorneringStiffnessFront=61000\nCorneringStiffnessRear=56000\n"
		"CorneringStiffnessLoadSensitivity=0.4\nRelaxationLength=0.5\nTyreShape=2.5\n"
		"TyreModel=dugoff\nDrive=rwd\n"
		"AWDFrontShare=0.4\nBrakeFrontShare=0.65\nRollFrontShare=0.55\nRollGradient=0.08\n"
		"RollFrequency=1.3\nRollDamping=0.7\n";
	static const char *const states[] = { "Vg", "YawRate", "Beta", "Mu", "StiffnessFront",
					      "StiffnessRear", "Fy11", "Fy12", "Fy21", "Fy22",
					      "AyGain" };
	_Static_assert(sizeof(states) / sizeof(states[0]) == OBS_ST_N, "a key per state");
	static const char *const meas[] = { "Vx", "YawRate", "Ay" };
	static const char *const zeros[] = { "YawRate", "Steer", "Ay", "AyGain" };
	_Static_assert(sizeof(zeros) / sizeof(zeros[0]) == OBS_ZERO_N, "a key per sensor zero");
	char text[8192], repl[4096];
	struct diag err;
	size_t i, n = 0;
	char *t;

	(void)state;
	n += (size_t)snprintf(repl + n, sizeof(repl) - n, "[Vehicle]\n%s[Tuning]\n", veh);
	n += (size_t)snprintf(repl + n, sizeof(repl) - n,
			      "InitialMu=0.7\nSigmaAlpha=0.9\nSigmaBeta=1.5\nSigmaKappa=0.5\n"
			      "MuMin=0.15\nMuMax=1.2\nMinSpeed=2.5\nResumeSpeed=4.5\nMaxStep=0.09\n"
			      "EstimateAyGain=yes\n");
	/* learning the car and honest mu */
	n += (size_t)snprintf(repl + n, sizeof(repl) - n,
			      "Learn=no\nLinearUtilisationMax=0.4\nStiffnessScaleMin=0.7\n"
			      "StiffnessScaleMax=1.4\nMuObservableMaxSD=0.08\nMuGateNIS=20\n"
			      "MuUsedMargin=0.1\n");
	for (i = 0; i < OBS_ZERO_N; i++)
		n += (size_t)snprintf(repl + n, sizeof(repl) - n, "ZeroSD.%s=%g\nZeroProcessSD.%s=%g\n",
				      zeros[i], 0.0321 + 0.001 * (double)i, zeros[i],
				      0.000654 + 0.0001 * (double)i);
	for (i = 0; i < OBS_ST_N; i++)
		n += (size_t)snprintf(repl + n, sizeof(repl) - n,
				      "InitialSD.%s=%g\nProcessSD.%s=%g\n", states[i],
				      0.0123 + 0.001 * (double)i, states[i], 0.0456 + 0.001 * (double)i);
	for (i = 0; i < OBS_MEAS_N; i++)
		n += (size_t)snprintf(repl + n, sizeof(repl) - n, "MeasurementSD.%s=%g\n", meas[i],
				      0.0789 + 0.001 * (double)i);
	assert_true(n < sizeof(repl));
	t = edit("[Vehicle]\n\n[Tuning]\n", repl);
	snprintf(text, sizeof(text), "%s", t);
	free(t);
	if (load_text(text, &c, &err) < 0)
		fail_msg("%s", text_of(&err));
	assert_int_equal(load_text(base, &d, &err), 0);
#define DIFFERS(f) assert_true(c.f != d.f)
	DIFFERS(vehicle.mass_kg); DIFFERS(vehicle.yaw_inertia_kgm2); DIFFERS(vehicle.l1_m);
	DIFFERS(vehicle.l2_m); DIFFERS(vehicle.track_m); DIFFERS(vehicle.cg_height_m);
	DIFFERS(vehicle.steering_ratio); DIFFERS(vehicle.c_front_npr); DIFFERS(vehicle.c_rear_npr);
	DIFFERS(vehicle.c_load_sens); DIFFERS(vehicle.relax_len_m); DIFFERS(vehicle.drive);
	DIFFERS(vehicle.tyre_shape); DIFFERS(vehicle.tyre);
	DIFFERS(vehicle.roll_freq_hz); DIFFERS(vehicle.roll_damping);
	DIFFERS(vehicle.awd_front_share); DIFFERS(vehicle.brake_front_share);
	DIFFERS(vehicle.roll_front_share); DIFFERS(vehicle.roll_gradient_rad_per_g);
	DIFFERS(tuning.x0_mu); DIFFERS(tuning.alpha); DIFFERS(tuning.beta); DIFFERS(tuning.kappa);
	DIFFERS(tuning.mu_min); DIFFERS(tuning.mu_max); DIFFERS(tuning.v_min_mps);
	DIFFERS(tuning.v_resume_mps); DIFFERS(tuning.dt_max_s);
	DIFFERS(tuning.estimate_ay_gain);
	for (i = 0; i < OBS_ST_N; i++) {
		DIFFERS(tuning.p0_sd[i]);
		DIFFERS(tuning.q_sd_per_sqrt_s[i]);
		assert_near((double)c.tuning.p0_sd[i], 0.0123 + 0.001 * (double)i, 1e-6);
	}
	for (i = 0; i < OBS_MEAS_N; i++)
		DIFFERS(tuning.r_sd[i]);
	DIFFERS(tuning.learn); DIFFERS(tuning.lin_util_max); DIFFERS(tuning.c_scale_min);
	DIFFERS(tuning.c_scale_max); DIFFERS(tuning.mu_obs_max_sd); DIFFERS(tuning.mu_gate_nis);
	DIFFERS(tuning.mu_used_margin);
	for (i = 0; i < OBS_ZERO_N; i++) {
		DIFFERS(tuning.zero_sd[i]);
		DIFFERS(tuning.zero_q_sd_per_sqrt_s[i]);
		assert_near((double)c.tuning.zero_sd[i], 0.0321 + 0.001 * (double)i, 1e-6);
		assert_near((double)c.tuning.zero_q_sd_per_sqrt_s[i], 0.000654 + 0.0001 * (double)i, 1e-9);
	}
#undef DIFFERS
	assert_int_equal(c.tuning.learn, 0);
	assert_near((double)c.tuning.lin_util_max, 0.4, 1e-6);
	assert_near((double)c.tuning.c_scale_min, 0.7, 1e-6);
	assert_near((double)c.tuning.c_scale_max, 1.4, 1e-6);
	assert_near((double)c.tuning.mu_obs_max_sd, 0.08, 1e-6);
	assert_near((double)c.tuning.mu_gate_nis, 20.0, 1e-6);
	assert_near((double)c.tuning.mu_used_margin, 0.1, 1e-6);
	/* where the bounds the estimate signals must cover were set */
	assert_int_equal(c.mu_where[1].line, line_of(text, "MuMax=1.2"));
	assert_int_equal(c.mu_where[0].line, line_of(text, "MuMin=0.15"));
	assert_int_equal(c.c_scale_where[0].line, line_of(text, "StiffnessScaleMin=0.7"));
	assert_int_equal(c.c_scale_where[1].line, line_of(text, "StiffnessScaleMax=1.4"));
	assert_string_equal(c.c_scale_where[1].key, "StiffnessScaleMax");
	assert_int_equal(d.mu_where[1].line, 0);
	assert_string_equal(d.mu_where[1].key, "MuMax");
	assert_string_equal(d.mu_where[1].section, "Tuning");
	assert_near((double)c.vehicle.roll_gradient_rad_per_g, 0.08, 1e-6);
	assert_int_equal(c.vehicle.drive, VEHICLE_DRIVE_RWD);
}

static void test_units(void **state)
{
	static const struct {
		enum config_quantity q;
		const char *unit;
		double scale;
	} ok[] = {
		{ CONFIG_Q_ANGLE, "deg", M_PI / 180.0 }, { CONFIG_Q_ANGLE, "rad", 1.0 },
		{ CONFIG_Q_RATE, "deg/s", M_PI / 180.0 }, { CONFIG_Q_RATE, "rad/s", 1.0 },
		{ CONFIG_Q_SPEED, "km/h", 1.0 / 3.6 }, { CONFIG_Q_SPEED, "m/s", 1.0 },
		{ CONFIG_Q_SPEED, "mph", 0.44704 }, { CONFIG_Q_ACCEL, "g", 9.80665 },
		{ CONFIG_Q_ACCEL, "m/s^2", 1.0 }, { CONFIG_Q_PRESSURE, "bar", 1e5 },
		{ CONFIG_Q_PRESSURE, "kPa", 1e3 }, { CONFIG_Q_FORCE, "N", 1.0 },
		{ CONFIG_Q_FORCE, "kN", 1e3 }, { CONFIG_Q_NONE, "", 1.0 },
	};
	double s, o;
	size_t i;

	(void)state;
	for (i = 0; i < sizeof(ok) / sizeof(ok[0]); i++) {
		s = o = -7.0;
		assert_int_equal(config_unit(ok[i].q, ok[i].unit, &s, &o), 0);
		assert_near(s, ok[i].scale, 1e-15);
		assert_near(o, 0.0, 0.0);
	}
	/* a unit of another quantity, an unknown one, case matters */
	assert_int_equal(config_unit(CONFIG_Q_RATE, "deg", &s, &o), -EINVAL);
	assert_int_equal(config_unit(CONFIG_Q_SPEED, "g", &s, &o), -EINVAL);
	assert_int_equal(config_unit(CONFIG_Q_ANGLE, "grad", &s, &o), -EINVAL);
	assert_int_equal(config_unit(CONFIG_Q_SPEED, "KM/H", &s, &o), -EINVAL);
	assert_int_equal(config_sensor_quantity(CONFIG_SENSOR_YAW_RATE), CONFIG_Q_RATE);
	assert_int_equal(config_sensor_quantity(CONFIG_SENSOR_AY), CONFIG_Q_ACCEL);
	assert_int_equal(config_estimate_quantity(CONFIG_EST_FY_SD_RL), CONFIG_Q_FORCE);
	assert_string_equal(config_sensor_name(CONFIG_SENSOR_WHEEL_SPEED_RR), "WheelSpeedRR");
	assert_string_equal(config_estimate_name(CONFIG_EST_MU_OBSERVABLE), "MuObservable");
	/* every estimate has its own [Output] key */
	{
		int e, f;

		for (e = 0; e < CONFIG_EST_X_MAX; e++) {
			assert_non_null(config_estimate_name((enum config_estimate)e));
			assert_true(config_estimate_quantity((enum config_estimate)e) != CONFIG_Q_INVALID);
			for (f = 0; f < e; f++)
				assert_true(strcmp(config_estimate_name((enum config_estimate)e),
						   config_estimate_name((enum config_estimate)f)) != 0);
		}
	}
	assert_string_equal(config_estimate_name(CONFIG_EST_MU_USED), "MuUsed");
	assert_string_equal(config_estimate_name(CONFIG_EST_LEARNING), "Learning");
	assert_int_equal(config_estimate_quantity(CONFIG_EST_YAW_RATE_ZERO), CONFIG_Q_RATE);
	assert_int_equal(config_estimate_quantity(CONFIG_EST_STEER_ZERO), CONFIG_Q_ANGLE);
	assert_int_equal(config_estimate_quantity(CONFIG_EST_AY_ZERO), CONFIG_Q_ACCEL);
	assert_int_equal(config_estimate_quantity(CONFIG_EST_C_FRONT), CONFIG_Q_NONE);
}

static void test_timespan(void **state)
{
	static const struct {
		const char *s;
		int64_t us;
	} ok[] = {
		{ "100ms", 100000 }, { "0.5s", 500000 }, { "2 min", 120000000 }, { "250us", 250 },
		{ "3", 3000000 },    { "1.5 sec", 1500000 }, { "7msec", 7000 },
	};
	static const char *const bad[] = { "", "ms", "-5ms", "10 parsecs", "1e", "abc", "5 m s" };
	int64_t us;
	size_t i;

	(void)state;
	for (i = 0; i < sizeof(ok) / sizeof(ok[0]); i++) {
		us = -1;
		assert_int_equal(config_parse_timespan(ok[i].s, &us), 0);
		assert_true(us == ok[i].us);
	}
	for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		us = -1;
		assert_true(config_parse_timespan(bad[i], &us) < 0);
		assert_true(us == -1);
	}
	assert_int_equal(config_parse_timespan("2h", &us), -EINVAL);
	assert_int_equal(config_parse_timespan("61min", &us), -ERANGE);
}

/* One broken configuration: replace find by repl; the error must name
 * the file, the line of mark (0: no line) and contain what. */
struct bad_case {
	const char *find, *repl;
	const char *mark;   /* a text on the offending line, NULL: no line */
	const char *what;
};

static const struct bad_case bad_cases[] = {
	{ "[Vehicle]\n", "[Bogus]\nx=1\n[Vehicle]\n", "[Bogus]", "unknown section [Bogus]" },
	{ "Unit=deg/s\n", "Unit=deg/s\nFoo=1\n", "Foo=1", "unknown key 'Foo' in [YawRate]" },
	{ "Unit=deg/s\n", "Unit=furlong\n", "Unit=furlong", "unknown unit 'furlong'" },
	{ "Unit=deg/s\n", "Unit=km/h\n", "Unit=km/h\nQualifier", "deg/s, rad/s" },
	{ "Unit=deg/s\n", "Unit=deg/s\nScale=2\n", "Scale=2", "not both" },
	{ "Scale=2\n", "Scale=0\n", "Scale=0", "scale of 0" },
	{ "Scale=2\n", "Scale=two\n", "Scale=two", "key 'Scale' in [AccelY]" },
	{ "Invert=yes\n", "Invert=maybe\n", "Invert=maybe", "expected a boolean" },
	{ "NotAvailable=8191\n", "NotAvailable=lots\n", "NotAvailable=lots", "expected integers" },
	{ "NotAvailable=8191\n", "NotAvailable=1 2 3 4 5\n", "NotAvailable=1 2", "more than 4 values" },
	{ "NotAvailable=8191\n", "NotAvailable=\n", "NotAvailable=\n", "empty list" },
	{ "NotAvailable=8191\n", "NotAvailable=8191\nMin=5\nMax=1\n", "Max=1", "must be below" },
	{ "NotAvailable=8191\n", "SignNegative=1\n", "SignNegative=1", "without SignSignal" },
	{ "NotAvailable=-32768\n", "SignSignal=ESP_DYN_QBIT_AX\nSignNegative=2\n", "SignNegative=2",
	  "outside the range" },
	{ "NotAvailable=8191\n", "QualifierBad=1\n", "QualifierBad=1", "without Qualifier" },
	{ "Signal=ESP_DYN_AX\n", "Signal=ESP-DYN-AX\n", "Signal=ESP-DYN-AX", "not a DBC name" },
	{ "Message=ESP_DYNAMICS\nSignal=ESP_DYN_AX\n", "Message=NOPE\nSignal=ESP_DYN_AX\n",
	  "Message=NOPE", "no [Message NOPE] section" },
	{ "Message=ESP_DYNAMICS\nSignal=ESP_DYN_AX\n", "Message=ESP_DYNAMICS\n", "[AccelX]",
	  "missing key 'Signal'" },
	{ "[AccelY]\n", "[AccelYY]\n", "[AccelYY]", "unknown section [AccelYY]" },
	{ "E2E=profile2\nDataID=0xB0\n", "E2E=profile9\nDataID=0xB0\n", "E2E=profile9",
	  "expected none, profile1" },
	{ "E2E=none\nTimeout=45ms\n", "E2E=none\nDataID=3\n", "DataID=3", "has no data ID" },
	{ "E2E=profile2\nDataID=0xB0\n", "E2E=profile2\n", "[Message ESP_WHEEL_SPEEDS]",
	  "needs DataID" },
	{ "DataID=0xB0\n", "DataID=0x1B0\n", "DataID=0x1B0", "outside the range" },
	{ "DataID=0xB0\n", "DataIDs=1 2 3\n", "DataIDs=1 2 3", "expected 16 data IDs" },
	{ "DataID=0xB0\n", "DataID=0xB0\nDataIDs=1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16\n",
	  "DataIDs=", "not both" },
	{ "E2E=none\nTimeout=45ms\n", "E2E=none\nCounter=yes\n", "Counter=yes", "no alive counter" },
	{ "Timeout=45ms\n", "Timeout=fast\n", "Timeout=fast", "expected a time span" },
	{ "Timeout=45ms\n", "Timeout=0.5ms\n", "Timeout=0.5ms", "shorter than" },
	{ "DataID=0xB1\n", "DataID=0xB1\nMaxCounterDelta=15\n", "MaxCounterDelta=15",
	  "outside the range" },
	{ "DataID=0xB1\n", "DataID=0xB1\nDataIDMode=alt\n", "DataIDMode=alt", "profile1 only" },
	{ "E2E=none\nTimeout=45ms\n", "E2E=profile1\nDataID=0x10\nDataIDMode=sideways\n",
	  "DataIDMode=sideways", "expected both, alt, low or nibble" },
	{ "E2E=none\nTimeout=45ms\n", "E2E=profile1\nDataID=0x10\nCRCOffset=4\n", "CRCOffset=4",
	  "not a multiple of 8" },
	{ "E2E=none\nTimeout=45ms\n", "E2E=profile5\nDataID=0x10\nCounterOffset=8\n",
	  "CounterOffset=8", "profile1 only" },
	{ "E2E=none\nTimeout=45ms\n", "E2E=profile1\nDataID=0x10\nDataIDNibbleOffset=12\n",
	  "DataIDNibbleOffset=12", "DataIDMode=nibble only" },
	{ "E2E=none\nTimeout=45ms\n", "E2E=toyota\nCRCOffset=8\n", "CRCOffset=8",
	  "profile1 and profile5 only" },
	{ "[Message ESP_STEERING]\n", "[Message ESP_DYNAMICS]\n", "[Message ESP_DYNAMICS]\nE2E=none",
	  "listed twice" },
	{ "[Message ESP_STEERING]\n", "[Message ESP STEERING]\n", "[Message ESP STEERING]",
	  "not a DBC message name" },
	{ "Trigger=ESP_DYNAMICS\n", "\n", "[Estimator]", "missing key 'Trigger'" },
	{ "Trigger=ESP_DYNAMICS\n", "Trigger=NOPE\n", "Trigger=NOPE", "for the trigger" },
	{ "Input=in.dbc\n", "\n", "[DBC]", "missing key 'Input'" },
	{ "Output=/abs/out.dbc\n", "Output=\n", "Output=\n", "empty path" },
	{ "Beta=GRIPD_SS_BETA\nValid=GRIPD_SS_VALID\n", "E2E=none\n", "[Output GRIPD_SIDESLIP]",
	  "carries no estimate" },
	{ "[Output GRIPD_SIDESLIP]\n", "[Output GRIPD_SIDESLIP]\nE2E=profile5\n", "E2E=profile5",
	  "none or profile2" },
	{ "[Output GRIPD_SIDESLIP]\n", "[Output GRIPD_SIDESLIP]\nE2E=none\nDataID=1\n", "DataID=1",
	  "has no data ID" },
	{ "[Output GRIPD_SIDESLIP]\nBeta=GRIPD_SS_BETA\nValid=GRIPD_SS_VALID\n", "", NULL,
	  "no [Output <name>] section" },
	{ "[AccelY]\nMessage=ESP_DYNAMICS\nSignal=ESP_DYN_AY\n", "[Foo]\n", "[Foo]",
	  "unknown section" },
	{ "[AccelX]\nMessage=ESP_DYNAMICS\nSignal=ESP_DYN_AX\n", "", NULL, "missing section [AccelX]" },
	{ "[Vehicle]\n", "[Vehicle]\nMass=-5\n", "Mass=-5", "outside the range" },
	{ "[Vehicle]\n", "[Vehicle]\nDrive=tank\n", "Drive=tank", "expected fwd, rwd or awd" },
	{ "[Vehicle]\n", "[Vehicle]\nTyreModel=fiala\n", "TyreModel=fiala",
	  "expected algebraic or dugoff" },
	{ "[Vehicle]\n", "[Vehicle]\nTyreShape=0.5\n", "TyreShape=0.5", "outside the range" },
	{ "[Vehicle]\n", "[Vehicle]\nRollDamping=0\n", "RollDamping=0", "outside the range" },
	{ "[Vehicle]\n", "[Vehicle]\nWeight=1000\n", "Weight=1000", "unknown key 'Weight' in [Vehicle]" },
	{ "[Tuning]\n", "[Tuning]\nMuMin=0.9\nMuMax=0.5\n", "[Tuning]", "the tuning is inconsistent" },
	{ "[Tuning]\n", "[Tuning]\nInitialSD.Foo=1\n", "InitialSD.Foo", "unknown key 'InitialSD.Foo'" },
	/* learning the car and honest mu: each key's value is checked on its line */
	{ "[Tuning]\n", "[Tuning]\nLearn=sometimes\n", "Learn=sometimes", "key 'Learn' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nLinearUtilisationMax=1.5\n", "LinearUtilisationMax=1.5",
	  "key 'LinearUtilisationMax' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nStiffnessScaleMin=0.1\n", "StiffnessScaleMin=0.1",
	  "key 'StiffnessScaleMin' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nStiffnessScaleMax=0.9\n", "StiffnessScaleMax=0.9",
	  "key 'StiffnessScaleMax' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nMuObservableMaxSD=-0.1\n", "MuObservableMaxSD=-0.1",
	  "key 'MuObservableMaxSD' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nMuGateNIS=lots\n", "MuGateNIS=lots", "key 'MuGateNIS' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nMuUsedMargin=2\n", "MuUsedMargin=2",
	  "key 'MuUsedMargin' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nZeroSD.YawRate=-1\n", "ZeroSD.YawRate=-1",
	  "key 'ZeroSD.YawRate' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nZeroSD.Steer=x\n", "ZeroSD.Steer=x", "key 'ZeroSD.Steer' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nZeroSD.Ay=1e9\n", "ZeroSD.Ay=1e9", "key 'ZeroSD.Ay' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nZeroSD.AyGain=-0.5\n", "ZeroSD.AyGain=-0.5",
	  "key 'ZeroSD.AyGain' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nZeroProcessSD.YawRate=-1\n", "ZeroProcessSD.YawRate=-1",
	  "key 'ZeroProcessSD.YawRate' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nZeroProcessSD.Steer=x\n", "ZeroProcessSD.Steer=x",
	  "key 'ZeroProcessSD.Steer' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nZeroProcessSD.Ay=-2\n", "ZeroProcessSD.Ay=-2",
	  "key 'ZeroProcessSD.Ay' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nZeroProcessSD.AyGain=y\n", "ZeroProcessSD.AyGain=y",
	  "key 'ZeroProcessSD.AyGain' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nInitialSD.StiffnessFront=-1\n", "InitialSD.StiffnessFront=-1",
	  "key 'InitialSD.StiffnessFront' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nProcessSD.StiffnessRear=z\n", "ProcessSD.StiffnessRear=z",
	  "key 'ProcessSD.StiffnessRear' in [Tuning]" },
	{ "[Tuning]\n", "[Tuning]\nZeroSD.Foo=1\n", "ZeroSD.Foo", "unknown key 'ZeroSD.Foo'" },
	/* checked together: the core refuses a zero sd, named with the section's line */
	{ "[Tuning]\n", "[Tuning]\nZeroSD.Ay=0\n", "[Tuning]", "the tuning is inconsistent (field zero_sd)" },
	/* the new estimates are [Output] keys; a name that is not a DBC name is refused on its line */
	{ "[Output GRIPD_SIDESLIP]\n", "[Output GRIPD_SIDESLIP]\nMuUsed=GRIPD-MU-USED\n",
	  "MuUsed=GRIPD-MU-USED", "not a DBC name" },
	{ "[Interface]\nInput=vcan0\n", "[Interface]\nInput=an_interface_name_far_too_long\n",
	  "Input=an_interface", "longer than 15 characters" },
};

static void test_errors(void **state)
{
	static struct gripd_config c, before;
	size_t i;

	(void)state;
	for (i = 0; i < sizeof(bad_cases) / sizeof(bad_cases[0]); i++) {
		const struct bad_case *bc = &bad_cases[i];
		struct diag err;
		char *t;
		uint32_t line;
		int k;

		t = edit(bc->find, bc->repl);
		memset(&c, 0x5A, sizeof(c));
		memcpy(&before, &c, sizeof(c));
		memset(&err, 0, sizeof(err));
		k = load_text(t, &c, &err);
		line = bc->mark ? line_of(t, bc->mark) : 0;
		print_message("case %zu: %s\n", i, text_of(&err));
		assert_true(k < 0);
		/* outputs untouched on failure */
		assert_memory_equal(&c, &before, sizeof(c));
		assert_string_equal(err.file, NAME);
		if (bc->mark)
			assert_true(line > 0);
		assert_int_equal(err.line, line);
		assert_int_equal(err.code, k);
		assert_null(strstr(err.msg, NAME)); /* the message is without its position */
		assert_non_null(strstr(text_of(&err), NAME));
		assert_non_null(strstr(text_of(&err), bc->what));
		if (line) {
			char prefix[64];

			snprintf(prefix, sizeof(prefix), "%s:%u:", NAME, line);
			assert_true(strncmp(text_of(&err), prefix, strlen(prefix)) == 0);
		}
		free(t);
	}
}

static void test_override_and_files(void **state)
{
	static struct gripd_config c;
	struct config_override ov = { .if_input = "can1", .dbc_input = "/x/car.dbc" };
	struct diag err;
	char dir[512], path[600];
	const char *slash;
	static const char *const confs[] = { "gripd-sim.conf", "vw-mqb.conf", "toyota-rav4.conf" };
	size_t i;

	(void)state;
	assert_int_equal(config_load_buffer(&c, NAME, "/etc/gripd", base, strlen(base), &ov, &err), 0);
	assert_string_equal(c.if_input, "can1");
	assert_string_equal(c.if_output, "can1");
	assert_string_equal(c.dbc_input, "/x/car.dbc");
	assert_string_equal(c.dbc_output, "/abs/out.dbc");

	/* The shipped files load (from this source file's clone). */
	slash = strrchr(__FILE__, '/');
	assert_non_null(slash);
	snprintf(dir, sizeof(dir), "%.*s/../../conf", (int)(slash - __FILE__), __FILE__);
	for (i = 0; i < sizeof(confs) / sizeof(confs[0]); i++) {
		snprintf(path, sizeof(path), "%s/%s", dir, confs[i]);
		memset(&err, 0, sizeof(err));
		if (config_load(&c, path, NULL, &err) < 0)
			fail_msg("%s: %s", path, text_of(&err));
		assert_non_null(strstr(c.dbc_output, "/../dbc/gripd.dbc"));
		assert_int_equal(c.n_outputs, 5);
		/* the friction in use and what was learned go out in every shipped file */
		assert_string_equal(c.outputs[3].name, "GRIPD_FRICTION");
		assert_string_equal(c.outputs[3].signal[CONFIG_EST_MU_USED], "GRIPD_MU_USED");
		assert_string_equal(c.outputs[3].signal[CONFIG_EST_MU_GATED], "GRIPD_FR_MU_GATED");
		assert_string_equal(c.outputs[3].signal[CONFIG_EST_LEARNING], "GRIPD_FR_LEARNING");
		assert_string_equal(c.outputs[4].name, "GRIPD_LEARN");
		assert_string_equal(c.outputs[4].signal[CONFIG_EST_AY_GAIN], "GRIPD_LRN_AY_GAIN");
	}
	/* The RAV4's sign choices survive loading. */
	assert_true(c.channels[CONFIG_SENSOR_AY].invert);
	assert_true(c.channels[CONFIG_SENSOR_AX].invert);
	assert_false(c.channels[CONFIG_SENSOR_YAW_RATE].invert);
	assert_string_equal(c.channels[CONFIG_SENSOR_STEERING_WHEEL_ANGLE].add_signal, "STEER_FRACTION");
	assert_int_equal(config_find_message(&c, "KINEMATICS")->e2e, E2E_PROFILE_TOYOTA);

	/* A file that does not exist: errno and the name. */
	memset(&err, 0, sizeof(err));
	assert_int_equal(config_load(&c, "/nonexistent/gripd.conf", NULL, &err), -ENOENT);
	assert_non_null(strstr(text_of(&err), "/nonexistent/gripd.conf"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_base_and_defaults),
		cmocka_unit_test(test_sign_magnitude_and_lists),
		cmocka_unit_test(test_messages_and_vehicle_keys),
		cmocka_unit_test(test_profile_layouts),
		cmocka_unit_test(test_every_field_has_its_key),
		cmocka_unit_test(test_units),
		cmocka_unit_test(test_timespan),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_override_and_files),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
