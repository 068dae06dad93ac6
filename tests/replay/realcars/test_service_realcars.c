/* The shipped real-car configurations on real data: the VW MQB vectors through the profile-2 checks,
 * and one minute of a 2017 RAV4 through the whole service, compared frame by frame with the
 * independent decodings beside the recording. Arguments: <source dir> <shared dir>. */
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

#include "gripd/candump.h"
#include "gripd/codec.h"
#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/service.h"

#define DEG (M_PI / 180.0)

static const char *source_dir = ".";
static const char *shared_dir = "../shared";

static struct dbc db_in, db_out;
static struct gripd_config cfg;
static struct service svc;

static void start(const char *conf, const char *car_dbc)
{
	char conf_path[1024], in_path[1024], out_path[1024];
	struct config_override ov = { 0 };
	struct diag derr;
	struct diag err;

	snprintf(conf_path, sizeof(conf_path), "%s/conf/%s", source_dir, conf);
	snprintf(in_path, sizeof(in_path), "%s/data/%s", shared_dir, car_dbc);
	snprintf(out_path, sizeof(out_path), "%s/dbc/gripd.dbc", source_dir);
	ov.dbc_input = in_path;
	ov.dbc_output = out_path;
	if (config_load(&cfg, conf_path, &ov, &err) < 0)
		fail_msg("%s", err.msg);
	if (dbc_parse_file(&db_in, cfg.dbc_input, &derr) < 0)
		fail_msg("%s: %s", cfg.dbc_input, derr.msg);
	if (dbc_parse_file(&db_out, cfg.dbc_output, &derr) < 0)
		fail_msg("%s: %s", cfg.dbc_output, derr.msg);
	if (service_init(&svc, &cfg, &db_in, &db_out, &err) < 0)
		fail_msg("%s", err.msg);
}

static int msg_index(const char *name)
{
	int i;

	for (i = 0; i < svc.n_msgs; i++)
		if (strcmp(svc.msgs[i].name, name) == 0)
			return i;
	fail_msg("no message %s", name);
	return -1;
}

/* Hand decoding of the two sign-magnitude pairs, independent of the codec
 * (Intel bit positions from vw_mqb.dbc). */
static double vw_yaw_rps(const uint8_t *d)
{
	uint64_t v = 0;
	int i;

	for (i = 7; i >= 0; i--)
		v = (v << 8) | d[i];
	return (double)((v >> 40) & 0x3FFFu) * 0.01 * DEG * (((v >> 54) & 1u) ? -1.0 : 1.0);
}

static double vw_swa_rad(const uint8_t *d)
{
	uint64_t v = 0;
	int i;

	for (i = 7; i >= 0; i--)
		v = (v << 8) | d[i];
	return (double)((v >> 16) & 0x1FFFu) * 0.1 * DEG * (((v >> 29) & 1u) ? -1.0 : 1.0);
}

static void test_vw_vectors(void **state)
{
	char path[1024], line[256];
	int esp02 = -1, lwi01 = -1, n_esp = 0, n_lwi = 0, n_neg_yaw = 0, n_neg_swa = 0, flipped = 0;
	int64_t t = 1000000;
	FILE *fp;

	(void)state;
	start("vw-mqb.conf", "vw_mqb/vw_mqb.dbc");
	esp02 = msg_index("ESP_02");
	lwi01 = msg_index("LWI_01");
	assert_int_equal(svc.msgs[esp02].sup.e2e.profile, E2E_PROFILE_2);
	assert_int_equal(svc.msgs[msg_index("ESP_19")].sup.e2e.profile, E2E_PROFILE_NONE);
	assert_true(svc.watch_ids[esp02] == 0x101);

	snprintf(path, sizeof(path), "%s/data/vw_mqb/vw_mqb_crc_test_vectors.txt", shared_dir);
	fp = fopen(path, "r");
	assert_non_null(fp);
	while (fgets(line, sizeof(line), fp)) {
		char name[32], hex[32];
		unsigned id, ctr;
		struct canframe f;
		struct service_out out;
		uint32_t crc_before;
		int mi, i, bit;

		/* "ESP_02 0x101 ctr= 0 F2007EFFA12A4000 crc_ok=True" */
		if (line[0] == '#' || sscanf(line, "%31s 0x%x ctr=%u %31s", name, &id, &ctr, hex) != 4)
			continue;
		if (strcmp(name, "ESP_02") != 0 && strcmp(name, "LWI_01") != 0)
			continue;
		mi = strcmp(name, "ESP_02") == 0 ? esp02 : lwi01;
		memset(&f, 0, sizeof(f));
		f.id = id;
		f.len = 8;
		for (i = 0; i < 8; i++) {
			unsigned b;

			assert_int_equal(sscanf(hex + 2 * i, "%2x", &b), 1);
			f.data[i] = (uint8_t)b;
		}
		/* the real frame passes its CRC (and the counter, in sequence) */
		t += 10000;
		crc_before = svc.msgs[mi].sup.n.crc;
		service_on_frame(&svc, &f, t, &out, NULL);
		assert_int_equal(svc.msgs[mi].sup.n.crc, crc_before);
		assert_int_equal(svc.msgs[mi].sup.n.accepted, mi == esp02 ? n_esp + 1 : n_lwi + 1);
		if (mi == esp02) {
			double want = vw_yaw_rps(f.data);

			n_esp++;
			n_neg_yaw += want < 0.0;
			assert_true(fabs(svc.channels[CONFIG_SENSOR_YAW_RATE].value - want) < 1e-12);
		} else {
			double want = vw_swa_rad(f.data);

			n_lwi++;
			n_neg_swa += want < 0.0;
			assert_true(fabs(svc.channels[CONFIG_SENSOR_STEERING_WHEEL_ANGLE].value - want) < 1e-12);
		}
		/* the same frame with one bit flipped (each bit of bytes 1..7 in
		 * turn, one per frame) fails it */
		bit = 8 + (flipped % 56);
		f.data[bit / 8] ^= (uint8_t)(1u << (bit % 8));
		t += 10000;
		crc_before = svc.msgs[mi].sup.n.crc;
		service_on_frame(&svc, &f, t, &out, NULL);
		assert_int_equal(svc.msgs[mi].sup.n.crc, crc_before + 1);
		flipped++;
	}
	fclose(fp);
	print_message("VW MQB: %d ESP_02 and %d LWI_01 real frames passed, %d bit flips failed; "
		      "%d negative yaw rates, %d negative steering angles decoded\n",
		      n_esp, n_lwi, flipped, n_neg_yaw, n_neg_swa);
	assert_int_equal(n_esp, 16);
	assert_int_equal(n_lwi, 16);
	assert_true(n_neg_yaw > 0 && n_neg_swa > 0); /* the sign bit was exercised */
}

/* |got - want| in units of half the last printed digit of want: the CSV
 * prints 4 significant digits (-1.363, 0.4672, -0.56), so a ratio <= 1
 * means "the same value". want is in the CSV's unit, scale converts. */
static double digits_ratio(double got, double want, double scale, double abs_floor)
{
	double step = want != 0.0 ? pow(10.0, floor(log10(fabs(want))) - 3.0) : abs_floor;

	if (step < abs_floor)
		step = abs_floor;
	return fabs(got - want * scale) / (0.5 * step * fabs(scale) * (1.0 + 1e-9));
}

/* One CSV row as numbers. */
static int csv_row(FILE *fp, double *v, int n)
{
	char line[512], *p, *end;
	int i;

	if (!fgets(line, sizeof(line), fp))
		return 0;
	p = line;
	for (i = 0; i < n; i++) {
		v[i] = strtod(p, &end);
		if (end == p)
			return -1;
		p = end + (*end == ',');
	}
	return 1;
}

static void test_rav4_recording(void **state)
{
	char path[1024], hdr[512];
	struct candump_reader rd;
	struct diag cerr;
	struct candump_line l;
	const struct canframe *f = &l.frame;
	static struct service_out out;
	FILE *log, *kin, *gt;
	int kin_i, steer_i, wheel_i;
	long n_frames = 0, n_kin = 0, n_steer = 0, n_wheel = 0, n_out_steps = 0, n_valid = 0,
	     n_mu_obs = 0;
	double max_beta = 0.0, max_err_yaw = 0.0, max_err_ay = 0.0, max_err_ax = 0.0,
	       max_err_ws = 0.0, max_err_swa = 0.0;
	int k;

	(void)state;
	start("toyota-rav4.conf", "toyota_rav4_2017/toyota_new_mc_pt_generated.dbc");
	kin_i = msg_index("KINEMATICS");
	steer_i = msg_index("STEER_ANGLE_SENSOR");
	wheel_i = msg_index("WHEEL_SPEEDS");

	snprintf(path, sizeof(path), "%s/data/toyota_rav4_2017/comma2k19_rav4_2018-08-02_seg40_can0.log",
		 shared_dir);
	log = fopen(path, "r");
	assert_non_null(log);
	snprintf(path, sizeof(path), "%s/data/toyota_rav4_2017/comma2k19_rav4_seg40_kinematics_decoded.csv",
		 shared_dir);
	kin = fopen(path, "r");
	assert_non_null(kin);
	snprintf(path, sizeof(path), "%s/data/toyota_rav4_2017/comma2k19_rav4_seg40_groundtruth.csv",
		 shared_dir);
	gt = fopen(path, "r");
	assert_non_null(gt);
	assert_non_null(fgets(hdr, sizeof(hdr), kin));
	assert_non_null(fgets(hdr, sizeof(hdr), gt));

	candump_reader_init(&rd, log, "comma2k19_rav4_2018-08-02_seg40_can0.log");
	while ((k = candump_read_frame(&rd, &l, &cerr)) == 1) {
		int64_t t = (int64_t)f->time_us;
		int mi = -1, i;

		n_frames++;
		/* the daemon's offline loop: timers due before this frame first */
		while (service_next_deadline(&svc) <= t)
			service_on_timer(&svc, service_next_deadline(&svc), &out);
		for (i = 0; i < svc.n_msgs; i++)
			if (svc.msgs[i].sup.id == f->id && !(f->flags & CANFRAME_EXTENDED))
				mi = i;
		service_on_frame(&svc, f, t, &out, NULL);
		if (mi == kin_i) {
			/* t, accel_y_mps2, yaw_rate_degps, accel_x_mps2 */
			double v[4], e;

			assert_int_equal(csv_row(kin, v, 4), 1);
			assert_true(llround(v[0] * 1e6) == t);
			n_kin++;
			/* the DBC's signs vs ISO: ay and ax inverted (conf/toyota-rav4.conf) */
			e = digits_ratio(svc.channels[CONFIG_SENSOR_YAW_RATE].value, v[2], DEG, 0.01);
			max_err_yaw = fmax(max_err_yaw, e);
			e = digits_ratio(svc.channels[CONFIG_SENSOR_AY].value, v[1], -1.0, 1e-4);
			max_err_ay = fmax(max_err_ay, e);
			e = digits_ratio(svc.channels[CONFIG_SENSOR_AX].value, v[3], -1.0, 1e-4);
			max_err_ax = fmax(max_err_ax, e);
			assert_true(svc.channels[CONFIG_SENSOR_YAW_RATE].last_good_us == t);
			if (out.stepped) {
				n_out_steps++;
				assert_int_equal(out.n, 5); /* the five [Output] sections of conf/toyota-rav4.conf */
				assert_true(isfinite((double)out.est.beta_rad) && isfinite((double)out.est.mu));
				if (out.status & SERVICE_STATUS_VALID) {
					n_valid++;
					max_beta = fmax(max_beta, fabs((double)out.est.beta_rad));
					if (out.status & SERVICE_STATUS_MU_OBSERVABLE)
						n_mu_obs++;
				}
			}
		} else if (mi == wheel_i) {
			/* t_wheel, fl, fr, rl, rr, t_steer, steer_deg, t_speed, speed */
			double v[9], e = 0.0;

			assert_int_equal(csv_row(gt, v, 9), 1);
			assert_true(llround(v[0] * 1e6) == t);
			n_wheel++;
			e = fmax(e, fabs(svc.channels[CONFIG_SENSOR_WHEEL_SPEED_FL].value - v[1]));
			e = fmax(e, fabs(svc.channels[CONFIG_SENSOR_WHEEL_SPEED_FR].value - v[2]));
			e = fmax(e, fabs(svc.channels[CONFIG_SENSOR_WHEEL_SPEED_RL].value - v[3]));
			e = fmax(e, fabs(svc.channels[CONFIG_SENSOR_WHEEL_SPEED_RR].value - v[4]));
			max_err_ws = fmax(max_err_ws, e);
			/* the steering angle of the same row: compared when its frame came */
			if (svc.channels[CONFIG_SENSOR_STEERING_WHEEL_ANGLE].last_good_us == llround(v[5] * 1e6)) {
				e = fabs(svc.channels[CONFIG_SENSOR_STEERING_WHEEL_ANGLE].value - v[6] * DEG);
				max_err_swa = fmax(max_err_swa, e);
				n_steer++;
			}
		}
	}
	assert_int_equal(k, 0);
	fclose(log);
	fclose(kin);
	fclose(gt);

	print_message("RAV4: %ld frames, %ld KINEMATICS, %ld WHEEL_SPEEDS, %ld steering rows "
		      "compared\n", n_frames, n_kin, n_wheel, n_steer);
	print_message("max error vs the independent decodings: yaw, ay, ax %.2f, %.2f, %.2f half "
		      "printed digits; wheels %.2e m/s, steering %.2e rad\n",
		      max_err_yaw, max_err_ay, max_err_ax, max_err_ws, max_err_swa);
	print_message("%ld steps, %ld VALID, max |beta| %.3f deg while valid, mu observable in %ld\n",
		      n_out_steps, n_valid, max_beta / DEG, n_mu_obs);
	/* every frame of the three messages accepted: Toyota's checksum passes
	 * on every protected frame, no frame short, no fault bit */
	assert_int_equal(svc.msgs[kin_i].sup.n.frames, 4974);
	assert_int_equal(svc.msgs[kin_i].sup.n.accepted, 4974);
	assert_int_equal(svc.msgs[steer_i].sup.n.accepted, 4974);
	assert_int_equal(svc.msgs[wheel_i].sup.n.accepted, 4974);
	assert_int_equal(svc.msgs[kin_i].sup.n.crc + svc.msgs[steer_i].sup.n.crc, 0);
	assert_int_equal(svc.msgs[kin_i].sup.n.timeouts + svc.msgs[steer_i].sup.n.timeouts +
				 svc.msgs[wheel_i].sup.n.timeouts, 0);
	assert_int_equal(n_kin, 4974);
	assert_int_equal(n_wheel, 4974);
	assert_true(n_steer > 4900);
	/* the same values as the car maker's decoding, to its printed precision */
	assert_true(max_err_yaw <= 1.0);
	assert_true(max_err_ay <= 1.0);
	assert_true(max_err_ax <= 1.0);
	assert_true(max_err_ws <= 1e-5);
	assert_true(max_err_swa <= 0.0006 * DEG);
	/* plausible highway estimates: valid nearly throughout, small sideslip */
	assert_true(n_out_steps >= 4970);
	assert_true(n_valid > 4900);
	assert_true(max_beta < 1.0 * DEG);
	assert_int_equal(svc.n.encode_failed, 0);
	/* mu: honestly "not observable" on a straight highway */
	assert_true(n_mu_obs <= n_valid / 20);
}

/* Every raw value of the VW accelerations inside the DBC's own [min|max] is
 * taken and the one past it refused: conf/vw-mqb.conf's Min=/Max= must not
 * cut into the range (Max=12.4 refused ESP_02's 1.27 g, Max=15 the
 * longitudinal readings above 15 m/s^2). */
static void test_vw_accel_ranges(void **state)
{
	static const enum config_sensor ins[] = { CONFIG_SENSOR_AY, CONFIG_SENSOR_AX };
	size_t i;

	(void)state;
	start("vw-mqb.conf", "vw_mqb/vw_mqb.dbc");
	for (i = 0; i < sizeof(ins) / sizeof(ins[0]); i++) {
		struct sensor_channel *ch = &svc.channels[ins[i]];
		const struct dbc_signal *sig = ch->sig;
		uint64_t raw, top = (1ull << sig->length) - 1u;
		int taken = 0, refused = 0, past = 0;

		assert_false(sig->is_signed);
		for (raw = 0; raw <= top; raw++) {
			uint8_t data[8] = { 0 }; /* qualifier bits 0: a good value */
			double phys = (double)raw * sig->factor + sig->offset;
			bool in_range = phys >= sig->minimum - 1e-9 && phys <= sig->maximum + 1e-9;
			enum sensor_verdict v;

			assert_int_equal(codec_put_bits(sig, raw, data, sizeof(data)), 0);
			v = sensor_sample(ch, data, sizeof(data), 1000000);
			if (in_range != (v == SENSOR_OK))
				fail_msg("%s raw %llu (%g): %s", sig->name, (unsigned long long)raw, phys,
					 in_range ? "refused inside the DBC's range" : "taken past it");
			taken += v == SENSOR_OK;
			refused += v != SENSOR_OK;
			past += !in_range;
		}
		print_message("%s: raw 0..%llu, %d taken, %d refused (past [%g|%g])\n", sig->name,
			      (unsigned long long)top, taken, refused, sig->minimum, sig->maximum);
		assert_int_equal(refused, past);
		assert_true(past >= 1 && past <= 2); /* VW's top raw values: error (and init) */
	}
}

int main(int argc, char **argv)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_vw_vectors),
		cmocka_unit_test(test_vw_accel_ranges),
		cmocka_unit_test(test_rav4_recording),
	};

	if (argc > 1)
		source_dir = argv[1];
	if (argc > 2)
		shared_dir = argv[2];
	return cmocka_run_group_tests(tests, NULL, NULL);
}
