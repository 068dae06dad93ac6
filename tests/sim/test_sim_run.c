/* The ESP traffic of a run: E2E profile 2 against real VW frames, cycle
 * times, truth time stamps, each fault, and determinism (same seed, same bytes). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim_output.h"
#include "sim_run.h"

static struct sim_run run;
static struct dbc db;
static struct sim_esp esp;

/* CRC8H2F written again from can.md, independent of e2e_: over bytes 1..7
 * then the data-ID byte (DBC-SPEC.md: the low byte of the CAN id). */
static uint8_t crc8h2f(const uint8_t d[8], uint8_t data_id)
{
	uint8_t crc = 0xFF;
	for (int i = 1; i <= 8; i++) {
		crc ^= i < 8 ? d[i] : data_id;
		for (int b = 0; b < 8; b++)
			crc = (uint8_t)(crc & 0x80u ? ((unsigned)crc << 1) ^ 0x2Fu : (unsigned)crc << 1);
	}
	return (uint8_t)(crc ^ 0xFFu);
}

static int crc_ok(const struct sim_frame *f)
{
	int mine = crc8h2f(f->data, (uint8_t)(f->can_id & 0xFFu)) == f->data[0];
	int theirs = sim_esp_check(&esp, (enum sim_msg)f->msg, f->data);
	assert_int_equal(mine, theirs);
	return mine;
}

static int setup(void **state)
{
	(void)state;
	struct diag derr;
	char err[256];
	if (sim_esp_load_dbc(&db, NULL, &derr) < 0 || sim_esp_init(&esp, &db, err, sizeof(err)) < 0)
		return -1;
	return 0;
}

static void test_crc_real_vw_frames(void **state)
{
	(void)state;
	const char *path = GRIPD_SHARED_DIR "/data/vw_mqb/vw_mqb_crc_test_vectors.txt";
	FILE *f = fopen(path, "r");
	if (!f) {
		print_message("%s: cannot open (set GRIPD_SHARED_DIR): skipped\n", path);
		skip();
	}
	char line[256];
	int n = 0;
	while (fgets(line, sizeof(line), f)) {
		char name[32], hex[32];
		unsigned id, ctr;
		if (sscanf(line, "%31s 0x%x ctr=%u %31s", name, &id, &ctr, hex) != 4)
			continue;
		uint8_t data_id;
		if (strcmp(name, "ESP_02") == 0)
			data_id = 0xAA; /* constant data ID (shared/data/README.md) */
		else if (strcmp(name, "LWI_01") == 0)
			data_id = 0x86;
		else
			continue;
		uint8_t d[8];
		for (int i = 0; i < 8; i++) {
			unsigned b;
			sscanf(hex + 2 * i, "%2x", &b);
			d[i] = (uint8_t)b;
		}
		if (crc8h2f(d, data_id) != d[0])
			fail_msg("%s ctr %u %s: CRC %02X, frame says %02X", name, ctr, hex, crc8h2f(d, data_id), d[0]);
		n++;
	}
	fclose(f);
	assert_true(n >= 32);
	print_message("the test's own CRC8H2F matches %d real VW frames\n", n);
}

static void start(const char *name, uint64_t seed, const char *const *faults, int n_faults)
{
	struct sim_run_config cfg;
	struct sim_scenario sc;
	sim_run_default_config(&cfg);
	cfg.seed = seed;
	for (int i = 0; i < n_faults; i++) {
		struct sim_fault f;
		char err[256];
		if (sim_fault_parse(faults[i], &f, err, sizeof(err)) < 0)
			fail_msg("%s", err);
		assert_int_equal(sim_faults_add(&cfg.faults, &f), 0);
	}
	assert_int_equal(sim_scenario_find(name, &sc), 0);
	char err[256];
	if (sim_run_init(&run, &cfg, &sc, &esp, err, sizeof(err)) < 0)
		fail_msg("%s", err);
}

static void test_clean_run(void **state)
{
	(void)state;
	start("chicane60", 3, NULL, 0);
	struct sim_event ev;
	int64_t last[SIM_MSG_N] = {-1, -1, -1}, last_dyn = -1;
	int counter[SIM_MSG_N] = {-1, -1, -1};
	int n_frames = 0, n_truth = 0;
	while (sim_run_next(&run, &ev)) {
		if (ev.kind == SIM_EV_TRUTH) {
			assert_true(ev.truth.t_us == last_dyn); /* the truth row shares the frame's time stamp */
			n_truth++;
			continue;
		}
		const struct sim_frame *f = &ev.frame;
		assert_false(f->error);
		assert_false(ev.faulted);
		int m = sim_esp_message_find(f->can_id);
		assert_true(m >= 0);
		assert_true(crc_ok(f));
		assert_int_equal(f->len, 8);
		if (last[m] >= 0)
			assert_true(f->t_us - last[m] == 10000); /* DBC-SPEC.md: 10 ms */
		last[m] = f->t_us;
		int c = f->data[1] & 0x0F;
		if (counter[m] >= 0)
			assert_int_equal(c, (counter[m] + 1) % 16);
		else
			assert_int_equal(c, 0);
		counter[m] = c;
		if (m == SIM_MSG_DYNAMICS)
			last_dyn = f->t_us;
		/* each signal's raw value is the sensor's value at the DBC's resolution */
		for (int s = 0; s < SIM_SIG_N; s++) {
			if ((int)sim_esp_signal_msg((enum sim_sig)s) != m)
				continue;
			double factor = esp.sig[s].sig->factor;
			double back = sim_esp_physical(&esp, (enum sim_sig)s, ev.raw[s]);
			if (fabs(back - ev.phys[s]) > 0.5 * factor * (1.0 + 1e-9))
				fail_msg("%s: sent %.6f for %.6f", sim_esp_signal_name((enum sim_sig)s), back, ev.phys[s]);
		}
		n_frames++;
	}
	assert_int_equal(n_frames, 3 * n_truth);
	assert_true(n_truth == 1260 || n_truth == 1261);
	assert_true(run.stats.saturated == 0);
}

static uint64_t fnv(uint64_t h, const char *s, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		h ^= (uint8_t)s[i];
		h *= 0x100000001B3ull;
	}
	return h;
}

/* Hash of the log and truth CSV text of a run. */
static uint64_t run_hash(const char *name, uint64_t seed, const char *const *faults, int n)
{
	start(name, seed, faults, n);
	uint64_t h = 0xCBF29CE484222325ull;
	struct sim_event ev;
	char buf[CANDUMP_TEXT_MAX + 1024];
	while (sim_run_next(&run, &ev)) {
		if (ev.kind == SIM_EV_FRAME) {
			int len = sim_output_candump_line(buf, sizeof(buf), SIM_EPOCH_US, "vcan0", &ev.frame);
			assert_true(len > 0);
			h = fnv(h, buf, (size_t)len);
		} else {
			FILE *m = fmemopen(buf, sizeof(buf), "w");
			assert_non_null(m);
			assert_int_equal(sim_output_truth_row(m, SIM_EPOCH_US, &ev.truth), 0);
			long len = ftell(m);
			fclose(m);
			h = fnv(h, buf, (size_t)len);
		}
	}
	return h;
}

static void test_determinism(void **state)
{
	(void)state;
	static const char *const faults[] = {"drop:0.05", "burst:3:0.4", "busoff:6:0.2"};
	uint64_t a = run_hash("chicane60", 7, faults, 3);
	uint64_t b = run_hash("chicane60", 7, faults, 3);
	uint64_t c = run_hash("chicane60", 8, faults, 3);
	uint64_t d = run_hash("chicane60", 7, NULL, 0);
	print_message("seed 7: %016" PRIx64 " twice %016" PRIx64 ", seed 8: %016" PRIx64 ", no faults %016" PRIx64 "\n",
		      a, b, c, d);
	assert_true(a == b);
	assert_true(a != c);
	assert_true(a != d);
}

static void test_faults(void **state)
{
	(void)state;
	static const char *const faults[] = {
		"stop:0x0B1:2:0.5", "freeze:0x0B0:3:0.3", "badcrc:0x0B2:4:0.2", "na:ESP_DYN_YAW_RATE:5:0.1",
		"oor:ESP_WS_FL:5:0.1", "burst:6:0.5", "busoff:8:0.5",
	};
	start("chicane60", 11, faults, (int)(sizeof(faults) / sizeof(faults[0])));
	struct sim_event ev;
	int frozen = -1, n_frozen = 0, n_badcrc = 0, n_na = 0, n_oor = 0, n_err = 0, n_burst = 0;
	int64_t last_t = -1, burst_t = -1;
	uint32_t err_ids[4] = {0};
	while (sim_run_next(&run, &ev)) {
		if (ev.kind != SIM_EV_FRAME)
			continue;
		const struct sim_frame *f = &ev.frame;
		double t = (double)f->t_us * 1e-6;
		assert_true(f->t_us > last_t); /* time stamps strictly increase */
		last_t = f->t_us;
		if (f->error) {
			if (n_err < 4)
				err_ids[n_err] = f->can_id;
			n_err++;
			continue;
		}
		if (f->can_id == 0x0B1 && t >= 2.0 && t < 2.5)
			fail_msg("0x0B1 sent at %.3f s during its stop", t);
		if (t >= 8.0 && t < 8.5)
			fail_msg("frame 0x%03" PRIX32 " sent at %.3f s during bus-off", f->can_id, t);
		if (t > 6.0 && t < 6.5)
			fail_msg("frame sent at %.3f s inside the burst's hold", t);
		if (t >= 6.5 && t < 6.51) {
			if (burst_t < 0)
				burst_t = f->t_us;
			n_burst++;
		}
		int c = f->data[1] & 0x0F;
		if (f->can_id == 0x0B0 && t >= 3.0 && t < 3.3) {
			if (frozen < 0)
				frozen = c;
			assert_int_equal(c, frozen);
			assert_true(crc_ok(f));
			n_frozen++;
		}
		int in_badcrc = f->can_id == 0x0B2 && t >= 4.0 && t < 4.2;
		assert_int_equal(!crc_ok(f), in_badcrc);
		n_badcrc += in_badcrc;
		if (f->can_id == 0x0B1 && t >= 5.0 && t < 5.1) {
			assert_int_equal(f->data[2], 0x00);
			assert_int_equal(f->data[3], 0x80); /* raw -32768, "not available" */
			n_na++;
		}
		if (f->can_id == 0x0B0 && t >= 5.0 && t < 5.1) {
			unsigned raw = (unsigned)(f->data[1] >> 4) | ((unsigned)f->data[2] << 4) | ((unsigned)(f->data[3] & 1u) << 12);
			assert_int_equal(raw, 8190); /* top of the range, not the 8191 "not available" */
			n_oor++;
		}
	}
	print_message("faults: %d frozen, %d bad CRC, %d n/a, %d out of range, %d frames in the burst, %d error frames; "
		      "dropped %" PRIu64 "\n",
		      n_frozen, n_badcrc, n_na, n_oor, n_burst, n_err, run.stats.dropped);
	assert_int_equal(n_frozen, 30);
	assert_int_equal(n_badcrc, 20);
	assert_int_equal(n_na, 10);
	assert_int_equal(n_oor, 10);
	/* 0.5 s of three 10 ms messages held, then sent with the three of 6.50 s */
	assert_int_equal(run.stats.held, 150);
	assert_int_equal(n_burst, 153);
	assert_int_equal(run.stats.dropped, 50 + 150); /* the stop and the bus-off */
	assert_int_equal(n_err, 3);
	assert_true(err_ids[0] == (SIM_CAN_ERR_FLAG | SIM_CAN_ERR_CRTL));
	assert_true(err_ids[1] == (SIM_CAN_ERR_FLAG | SIM_CAN_ERR_BUSOFF));
	assert_true(err_ids[2] == (SIM_CAN_ERR_FLAG | SIM_CAN_ERR_RESTARTED));
}

static void test_drop_probability(void **state)
{
	(void)state;
	static const char *const faults[] = {"drop:0.1"};
	const uint64_t seed = 12345;
	start("chicane60", seed, faults, 1);
	struct sim_event ev;
	uint64_t sent = 0;
	while (sim_run_next(&run, &ev))
		if (ev.kind == SIM_EV_FRAME)
			sent++;
	double share = (double)run.stats.dropped / (double)(sent + run.stats.dropped);
	print_message("drop:0.1 with seed %" PRIu64 ": %.4f of %" PRIu64 " frames lost\n", seed, share,
		      sent + run.stats.dropped);
	/* binomial, n = 3780: sd 0.005 */
	assert_true(fabs(share - 0.1) < 0.02);
}

static void test_fault_needs_dbc_value(void **state)
{
	(void)state;
	struct sim_run_config cfg;
	struct sim_scenario sc;
	struct sim_fault f;
	char err[256];
	sim_run_default_config(&cfg);
	assert_int_equal(sim_fault_parse("na:ESP_STR_SWA:1:1", &f, err, sizeof(err)), 0);
	assert_int_equal(sim_faults_add(&cfg.faults, &f), 0);
	assert_int_equal(sim_scenario_find("chicane60", &sc), 0);
	assert_int_equal(sim_run_init(&run, &cfg, &sc, &esp, err, sizeof(err)), -EINVAL);
	assert_non_null(strstr(err, "ESP_STR_SWA has no \"not available\" value"));
}

static void test_fault_syntax(void **state)
{
	(void)state;
	static const char *const bad[] = {
		"", "drop", "drop:1.5", "drop:0.1:0x999", "stop:0x0B1:1", "stop:0x123:1:1", "stop:0x0B1:1:0",
		"na:NOPE:1:1", "burst:1", "busoff:-1:1", "explode:1:1", "badcrc:0x0B2:x:1",
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct sim_fault f;
		char err[256] = "";
		if (sim_fault_parse(bad[i], &f, err, sizeof(err)) != -EINVAL)
			fail_msg("'%s' was accepted", bad[i]);
		assert_true(strstr(err, "fault '") != NULL);
	}
	struct sim_fault f;
	char err[256];
	assert_int_equal(sim_fault_parse("oor:ESP_DYN_AY:1.5:2", &f, err, sizeof(err)), 0);
	assert_int_equal(f.kind, SIM_FAULT_OOR);
	assert_int_equal(f.signal, SIM_SIG_DYN_AY);
	assert_true(f.t0_s == 1.5 && f.dur_s == 2.0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_crc_real_vw_frames),
		cmocka_unit_test(test_clean_run),
		cmocka_unit_test(test_determinism),
		cmocka_unit_test(test_faults),
		cmocka_unit_test(test_drop_probability),
		cmocka_unit_test(test_fault_syntax),
		cmocka_unit_test(test_fault_needs_dbc_value),
	};
	return cmocka_run_group_tests(tests, setup, NULL);
}
