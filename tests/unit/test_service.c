/* Tests of the service layer with synthetic ESP frames encoded per dbc/gripd.dbc: steps, rejections, degradation, recovery, output frames. */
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
#include <linux/can/error.h>

#include "gripd/codec.h"
#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/e2e.h"
#include "gripd/service.h"

#include "esp_frames.h"
#include "test_rng.h"  /* struct esp, make_ws/make_str/make_dyn, db (gripd.dbc) */

#define N_OUT 5 /* estimate frames per step in conf/gripd-sim.conf */
#define CYCLE_US 10000 /* every ESP message of gripd.dbc: 10 ms */
#define DEG (M_PI / 180.0)

/* The diagnostic as a user reads it: "file:line:column: message". */
static const char *text_of(const struct diag *d)
{
	static char buf[DIAG_FILE_MAX + DIAG_MSG_MAX + 48];

	diag_format(d, buf, sizeof(buf));
	return buf;
}

static struct gripd_config cfg;  /* conf/gripd-sim.conf */
static struct service svc;
static char conf_path[600];

/* What one cycle produced. */
struct cycle {
	int n_out;                  /* frames out of the trigger */
	uint32_t status;
	bool stepped;
	struct service_out out;
};

/* The index in svc.msgs of the message frame f belongs to, or -1. */
static int msg_of(const struct canframe *f)
{
	int i;

	for (i = 0; i < svc.n_msgs; i++)
		if (svc.msgs[i].sup.id == f->id &&
		    svc.msgs[i].sup.extended == ((f->flags & CANFRAME_EXTENDED) != 0))
			return i;
	return -1;
}

/* What service_on_frame said of the last frame on_frame gave it. */
static struct service_frame_result said;

static int on_frame(const struct canframe *f, struct service_out *out)
{
	memset(&said, 0x5A, sizeof(said));
	return service_on_frame(&svc, f, (int64_t)f->time_us, out, &said);
}

/* The frame's result names message mi, verdict v, and every channel of the
 * message as cv (SENSOR_INVALID: not sampled). */
static void assert_said(int mi, enum supervise_verdict v, enum sensor_verdict cv)
{
	int k;

	assert_int_equal(said.msg, mi);
	assert_int_equal(said.verdict, v);
	assert_false(said.bus_off);
	assert_int_equal(said.n_channels, mi >= 0 ? svc.msgs[mi].n_channels : 0);
	for (k = 0; k < said.n_channels; k++)
		assert_int_equal(said.channel[k], cv);
}

/* One 10 ms cycle: the three frames unless left out (mask bit 0 WS, 1 STR,
 * 2 DYN), then the next cycle. */
static void cycle(struct esp *e, unsigned skip, struct cycle *ret)
{
	struct canframe f;
	struct service_out out;

	memset(ret, 0, sizeof(*ret));
	if (!(skip & 1u)) {
		make_ws(e, &f);
		assert_int_equal(on_frame(&f, &out), 0);
	}
	if (!(skip & 2u)) {
		make_str(e, &f);
		assert_int_equal(on_frame(&f, &out), 0);
	}
	if (!(skip & 4u)) {
		make_dyn(e, &f);
		ret->n_out = on_frame(&f, &ret->out);
		ret->status = ret->out.status;
		ret->stepped = ret->out.stepped;
	}
	e->t_us += CYCLE_US;
}

static void setup_service(void)
{
	struct diag err;

	memset(&err, 0, sizeof(err));
	if (service_init(&svc, &cfg, &db, &db, &err) < 0)
		fail_msg("service_init: %s", err.msg);
}

static int group_setup(void **state)
{
	char dir[512], dbc_path[600];
	const char *slash = strrchr(__FILE__, '/');
	struct diag derr;
	struct diag err;

	(void)state;
	if (!slash)
		return -1;
	snprintf(dir, sizeof(dir), "%.*s/../..", (int)(slash - __FILE__), __FILE__);
	snprintf(dbc_path, sizeof(dbc_path), "%s/dbc/gripd.dbc", dir);
	snprintf(conf_path, sizeof(conf_path), "%s/conf/gripd-sim.conf", dir);
	if (dbc_parse_file(&db, dbc_path, &derr) < 0) {
		fprintf(stderr, "%s: %s\n", dbc_path, derr.msg);
		return -1;
	}
	if (config_load(&cfg, conf_path, NULL, &err) < 0) {
		fprintf(stderr, "%s\n", err.msg);
		return -1;
	}
	return 0;
}

/* Run until the outputs are valid; returns the cycles it took. */
static int run_until_valid(struct esp *e, int max_cycles)
{
	struct cycle c;
	int i;

	for (i = 0; i < max_cycles; i++) {
		cycle(e, 0, &c);
		if (c.status & SERVICE_STATUS_VALID)
			return i + 1;
	}
	fail_msg("not valid after %d cycles", max_cycles);
	return -1;
}

static void test_init_tables(void **state)
{
	(void)state;
	setup_service();
	assert_int_equal(svc.n_watch, 3);
	assert_true(svc.watch_ids[0] == 0xB0);
	assert_true(svc.watch_ids[1] == 0xB1);
	assert_true(svc.watch_ids[2] == 0xB2);
	assert_int_equal(svc.n_msgs, 3);
	assert_int_equal(svc.trigger, 1);
	assert_true(svc.msgs[svc.trigger].trigger);
	/* timeouts: TimeoutCycles (4) x GenMsgCycleTime (10 ms) */
	assert_true(svc.msgs[0].sup.timeout_us == 40000);
	assert_true(svc.msgs[2].sup.timeout_us == 40000);
	assert_int_equal(svc.msgs[0].sup.recovery_frames, 3);
	assert_true(svc.heartbeat_us == CYCLE_US);
	assert_int_equal(svc.msgs[0].n_channels, 4);
	assert_int_equal(svc.msgs[1].n_channels, 3);
	assert_int_equal(svc.msgs[2].n_channels, 2); /* steering and brake pressure */
	assert_int_equal(svc.n_outputs, N_OUT);
	assert_int_equal(svc.outputs[0].data_id, 0x00);
	assert_int_equal(svc.outputs[2].data_id, 0x02);
	assert_int_equal(svc.outputs[3].data_id, 0x03); /* GRIPD_FRICTION */
	assert_int_equal(svc.outputs[4].data_id, 0x04); /* GRIPD_LEARN */
	assert_true(service_next_deadline(&svc) == INT64_MAX);
}

/* Decode every carried field of f and compare it with what the service
 * says it sent, within half a resolution step (after saturation). */
static void check_decodes(const struct service_out *out, const struct canframe *f)
{
	const struct service_output *o = NULL;
	const struct observer_learned *learned = &out->learned;
	struct e2e_p2_config p;
	uint8_t ctr;
	int i, e;

	for (i = 0; i < svc.n_outputs; i++)
		if (svc.outputs[i].id == f->id)
			o = &svc.outputs[i];
	assert_non_null(o);
	e2e_p2_config_single(&p, o->data_id, f->len);
	assert_int_equal(e2e_p2_check(&p, f->data, f->len, &ctr), E2E_OK);
	for (e = 0; e < CONFIG_EST_X_MAX; e++) {
		const struct dbc_signal *s = o->sig[e];
		const struct observer_output *est = &out->est;
		double si, want, got, lo, hi;

		if (!s)
			continue;
		switch (e) {
		case CONFIG_EST_BETA: si = (double)est->beta_rad; break;
		case CONFIG_EST_BETA_SD: si = (double)est->beta_sd_rad; break;
		case CONFIG_EST_MU: si = (double)est->mu; break;
		case CONFIG_EST_MU_SD: si = (double)est->mu_sd; break;
		case CONFIG_EST_NIS: si = (double)est->nis; break;
		case CONFIG_EST_FY_FL: case CONFIG_EST_FY_FR: case CONFIG_EST_FY_RL: case CONFIG_EST_FY_RR:
			si = (double)est->fy_n[e - CONFIG_EST_FY_FL]; break;
		case CONFIG_EST_FY_SD_FL: case CONFIG_EST_FY_SD_FR: case CONFIG_EST_FY_SD_RL:
		case CONFIG_EST_FY_SD_RR:
			si = (double)est->fy_sd_n[e - CONFIG_EST_FY_SD_FL]; break;
		case CONFIG_EST_VG: si = (double)est->vg_mps; break;
		case CONFIG_EST_MU_USED: si = (double)est->mu_used; break;
		case CONFIG_EST_C_FRONT: si = (double)est->c_front; break;
		case CONFIG_EST_C_FRONT_SD: si = (double)est->c_front_sd; break;
		case CONFIG_EST_C_REAR: si = (double)est->c_rear; break;
		case CONFIG_EST_C_REAR_SD: si = (double)est->c_rear_sd; break;
		case CONFIG_EST_YAW_RATE_ZERO: si = (double)learned->value[OBS_LEARN_YAW_ZERO]; break;
		case CONFIG_EST_STEER_ZERO: si = (double)learned->value[OBS_LEARN_STEER_ZERO]; break;
		case CONFIG_EST_AY_ZERO: si = (double)learned->value[OBS_LEARN_AY_ZERO]; break;
		case CONFIG_EST_AY_GAIN: si = (double)learned->value[OBS_LEARN_AY_GAIN]; break;
		case CONFIG_EST_VALID: si = (out->status & SERVICE_STATUS_VALID) ? 1 : 0; break;
		case CONFIG_EST_MU_OBSERVABLE: si = (out->status & SERVICE_STATUS_MU_OBSERVABLE) ? 1 : 0; break;
		case CONFIG_EST_INPUT_DEGRADED: si = (out->status & SERVICE_STATUS_INPUT_DEGRADED) ? 1 : 0; break;
		case CONFIG_EST_FILTER_RESET: si = (out->status & SERVICE_STATUS_FILTER_RESET) ? 1 : 0; break;
		case CONFIG_EST_MU_GATED: si = (out->status & SERVICE_STATUS_MU_GATED) ? 1 : 0; break;
		case CONFIG_EST_LEARNING: si = (out->status & SERVICE_STATUS_LEARNING) ? 1 : 0; break;
		case CONFIG_EST_IMPL_YAW_WHEELS: si = (out->status & SERVICE_STATUS_IMPL_YAW_WHEELS) ? 1 : 0; break;
		case CONFIG_EST_IMPL_YAW_AY: si = (out->status & SERVICE_STATUS_IMPL_YAW_AY) ? 1 : 0; break;
		case CONFIG_EST_IMPL_WHEELS: si = (out->status & SERVICE_STATUS_IMPL_WHEELS) ? 1 : 0; break;
		case CONFIG_EST_IMPL_STEER: si = (out->status & SERVICE_STATUS_IMPL_STEER) ? 1 : 0; break;
		case CONFIG_EST_OUT_OF_BOUNDS: si = (out->status & SERVICE_STATUS_OUT_OF_BOUNDS) ? 1 : 0; break;
		case CONFIG_EST_INCONSISTENT: si = (out->status & SERVICE_STATUS_INCONSISTENT) ? 1 : 0; break;
		default: fail(); return;
		}
		/* the field's physical range */
		if (s->is_signed) {
			lo = -ldexp(1.0, s->length - 1) * s->factor + s->offset;
			hi = (ldexp(1.0, s->length - 1) - 1.0) * s->factor + s->offset;
		} else {
			lo = s->offset;
			hi = (ldexp(1.0, s->length) - 1.0) * s->factor + s->offset;
		}
		want = (si - o->si_offset[e]) / o->si_scale[e];
		want = want < lo ? lo : want > hi ? hi : want;
		assert_int_equal(codec_decode(&db, s, f->data, f->len, &got), 0);
		if (!(fabs(got - want) <= s->factor / 2.0 + 1e-9)) {
			print_error("%s: decoded %.9g, sent %.9g (SI %.9g), resolution %g\n", s->name, got,
				    want, si, s->factor);
			fail();
		}
	}
}

static void test_steps_and_outputs(void **state)
{
	struct esp e = { .t_us = 1000000 };
	struct cycle c;
	const struct service_counters *n = service_counters(&svc);
	uint8_t last_ctr[N_OUT] = { 0 };
	int i, j, first_valid = -1, reset_seen = 0, decoded = 0;

	(void)state;
	setup_service();
	steady_turn(&e);
	/* The first two cycles: inputs not recovered yet (3 good frames each):
	 * no estimate exists, nothing goes out. */
	for (i = 0; i < 2; i++) {
		cycle(&e, 0, &c);
		assert_int_equal(c.n_out, 0);
		assert_false(c.stepped);
	}
	assert_int_equal(n->steps, 0);
	assert_int_equal(n->steps_skipped, 2);
	/* Then a step per trigger frame, three frames each. */
	for (i = 0; i < 100; i++) {
		cycle(&e, 0, &c);
		assert_true(c.stepped);
		assert_int_equal(c.n_out, N_OUT);
		assert_int_equal(n->steps, (uint32_t)(i + 1));
		if (i == 0) {
			assert_true(c.status & SERVICE_STATUS_FILTER_RESET);
			assert_false(c.status & SERVICE_STATUS_VALID);
			reset_seen = 1;
		}
		/* VALID only once the settle time (200 ms) has passed since the reset */
		if ((c.status & SERVICE_STATUS_VALID) && first_valid < 0)
			first_valid = i;
		if (first_valid >= 0 && i > first_valid)
			assert_true(c.status & SERVICE_STATUS_VALID);
		assert_false(c.status & SERVICE_STATUS_INPUT_DEGRADED);
		for (j = 0; j < c.n_out; j++) {
			const struct canframe *f = &c.out.frames[j];

			assert_true(f->id == 0x300u + (uint32_t)j);
			assert_int_equal(f->len, 8);
			assert_true(f->time_us == (uint64_t)(e.t_us - CYCLE_US + 2000));
			/* alive counter: +1 per frame, mod 16 */
			if (i > 0)
				assert_int_equal(f->data[1] & 0x0F, (last_ctr[j] + 1) & 0x0F);
			last_ctr[j] = f->data[1] & 0x0F;
			check_decodes(&c.out, f);
			decoded++;
		}
	}
	assert_true(reset_seen);
	print_message("first VALID at step %d (settle 200 ms = 20 steps)\n", first_valid);
	assert_true(first_valid >= 19 && first_valid <= 22);
	assert_int_equal(decoded, 100 * N_OUT);
	/* the filter saw a left turn: positive yaw rate, forces to the left */
	assert_true((double)c.out.est.yaw_rate_rps > 0.05);
	assert_true((double)c.out.est.fy_n[VEHICLE_WHEEL_FL] > 100.0);
	assert_true((double)c.out.est.vg_mps > 19.0 && (double)c.out.est.vg_mps < 21.0);
	assert_int_equal(n->frames_out, 100 * N_OUT);
	assert_int_equal(n->encode_failed, 0);
	assert_int_equal(svc.msgs[0].sup.n.accepted, 102);
	assert_int_equal(svc.channels[CONFIG_SENSOR_YAW_RATE].n.accepted, 102);
}

/* Bring the service to steady valid output. */
static void warm_up(struct esp *e)
{
	setup_service();
	steady_turn(e);
	run_until_valid(e, 40);
}

static void test_short_frame(void **state)
{
	struct esp e = { .t_us = 5000000 };
	struct canframe f;
	struct service_out out;
	struct cycle c;
	double before;
	int i;

	(void)state;
	warm_up(&e);
	before = svc.channels[CONFIG_SENSOR_WHEEL_SPEED_FL].value;
	e.ws_kmh[0] = 10.0; /* what the short frame would say */
	make_ws(&e, &f);
	f.len = 7;
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.msgs[0].sup.n.short_frame, 1);
	assert_said(0, SUPERVISE_SHORT, SENSOR_INVALID);
	/* rejected: signals unchanged */
	assert_true(svc.channels[CONFIG_SENSOR_WHEEL_SPEED_FL].value == before);
	e.ws_kmh[0] = 71.4;
	make_str(&e, &f);
	on_frame(&f, &out);
	assert_said(msg_of(&f), SUPERVISE_OK, SENSOR_OK);
	make_dyn(&e, &f);
	assert_int_equal(on_frame(&f, &out), N_OUT);
	e.t_us += CYCLE_US;
	/* degraded, still valid: the held wheel speeds are 10 ms old */
	assert_true(out.status & SERVICE_STATUS_INPUT_DEGRADED);
	assert_true(out.status & SERVICE_STATUS_VALID);
	/* recovery: 3 good frames in a row clear the degradation */
	for (i = 0; i < 3; i++) {
		cycle(&e, 0, &c);
		if (i < 2)
			assert_true(c.status & SERVICE_STATUS_INPUT_DEGRADED);
	}
	assert_false(c.status & SERVICE_STATUS_INPUT_DEGRADED);
	assert_true(c.status & SERVICE_STATUS_VALID);

	/* a classic frame with raw DLC 9..15 */
	make_ws(&e, &f);
	f.len8_dlc = 12;
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.msgs[0].sup.n.bad_dlc, 1);
	assert_said(0, SUPERVISE_BAD_DLC, SENSOR_INVALID);
	/* a frame longer than the DBC's 8 bytes cannot be classic; an FD frame for a classic message */
	make_ws(&e, &f);
	f.flags |= CANFRAME_FD;
	f.len = 12;
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.msgs[0].sup.n.wrong_kind, 1);
	make_ws(&e, &f);
	f.flags |= CANFRAME_REMOTE;
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.msgs[0].sup.n.wrong_kind, 2);
	assert_said(0, SUPERVISE_KIND, SENSOR_INVALID);
	assert_int_equal(svc.msgs[0].sup.n.accepted, svc.msgs[0].sup.n.frames - 4);
}

static void test_bad_crc_and_counter(void **state)
{
	struct esp e = { .t_us = 9000000 };
	struct canframe f;
	struct service_out out;
	uint32_t steps, lost;
	struct cycle c;
	int i;

	(void)state;
	warm_up(&e);
	steps = svc.n.steps;
	/* bad CRC on the trigger: rejected, no step */
	make_ws(&e, &f);
	on_frame(&f, &out);
	make_str(&e, &f);
	on_frame(&f, &out);
	make_dyn(&e, &f);
	f.data[4] ^= 0x10;
	assert_int_equal(on_frame(&f, &out), 0);
	assert_false(out.stepped);
	assert_int_equal(svc.msgs[1].sup.n.crc, 1);
	assert_int_equal(svc.n.steps, steps);
	e.t_us += CYCLE_US;
	/* the next good one steps, degraded (recovery window), still valid */
	cycle(&e, 0, &c);
	assert_true(c.stepped);
	assert_true(c.status & SERVICE_STATUS_INPUT_DEGRADED);
	assert_true(c.status & SERVICE_STATUS_VALID);
	for (i = 0; i < 3; i++)
		cycle(&e, 0, &c);
	assert_false(c.status & SERVICE_STATUS_INPUT_DEGRADED);

	/* repeated alive counter on the trigger: no new data, no step */
	make_dyn(&e, &f);
	e.ctr_dyn = (uint8_t)((e.ctr_dyn + 15u) & 0x0Fu); /* send the same counter again */
	f.time_us += 500;
	{
		struct canframe g;

		make_dyn(&e, &g);
		g.time_us = f.time_us - 250;
		assert_int_equal(on_frame(&g, &out), N_OUT); /* the original */
	}
	assert_int_equal(on_frame(&f, &out), 0);      /* its repetition */
	assert_int_equal(svc.msgs[1].sup.n.counter_repeated, 1);
	e.t_us += CYCLE_US;
	/* a wrong sequence (jump of 5 > MaxCounterDelta 2) */
	e.ctr_dyn = (uint8_t)((e.ctr_dyn + 4u) & 0x0Fu);
	make_ws(&e, &f);
	on_frame(&f, &out);
	make_str(&e, &f);
	on_frame(&f, &out);
	make_dyn(&e, &f);
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.msgs[1].sup.n.counter_wrong, 1);
	e.t_us += CYCLE_US;
	/* a jump of 2 (one frame lost) is accepted and counted (the frame
	 * with the bad CRC above was one lost already) */
	lost = svc.msgs[1].sup.n.counter_lost;
	assert_int_equal(lost, 1);
	e.ctr_dyn = (uint8_t)((e.ctr_dyn + 1u) & 0x0Fu);
	cycle(&e, 0, &c);
	assert_true(c.stepped);
	assert_int_equal(svc.msgs[1].sup.n.counter_lost, lost + 1);
}

static void test_not_available_and_qualifier(void **state)
{
	struct esp e = { .t_us = 13000000 };
	const struct dbc_message *m;
	struct canframe f;
	struct service_out out;
	double before;
	struct cycle c;
	int i;

	(void)state;
	warm_up(&e);
	/* FL wheel speed "not available" (raw 8191) */
	before = svc.channels[CONFIG_SENSOR_WHEEL_SPEED_FL].value;
	m = msg("ESP_WHEEL_SPEEDS");
	make_ws(&e, &f);
	e.ctr_ws = (uint8_t)((e.ctr_ws + 15u) & 0x0Fu);
	put_raw(m, "ESP_WS_FL", 8191, f.data);
	protect(&f, &e.ctr_ws);
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.channels[CONFIG_SENSOR_WHEEL_SPEED_FL].n.not_available, 1);
	assert_true(svc.channels[CONFIG_SENSOR_WHEEL_SPEED_FL].value == before);
	/* the other wheels of the same frame are fine */
	assert_int_equal(svc.channels[CONFIG_SENSOR_WHEEL_SPEED_FR].n.not_available, 0);
	/* ... and the frame's result says which value was refused, and why */
	assert_int_equal(said.msg, msg_of(&f));
	assert_int_equal(said.verdict, SUPERVISE_OK);
	for (i = 0; i < said.n_channels; i++)
		assert_int_equal(said.channel[i],
				 svc.msgs[said.msg].channels[i] == CONFIG_SENSOR_WHEEL_SPEED_FL
					 ? SENSOR_NOT_AVAILABLE : SENSOR_OK);
	make_str(&e, &f);
	on_frame(&f, &out);
	make_dyn(&e, &f);
	assert_int_equal(on_frame(&f, &out), N_OUT);
	assert_true(out.status & SERVICE_STATUS_INPUT_DEGRADED);
	e.t_us += CYCLE_US;

	/* yaw-rate qualifier set: the sample is not used, degraded */
	m = msg("ESP_DYNAMICS");
	make_ws(&e, &f);
	on_frame(&f, &out);
	make_str(&e, &f);
	on_frame(&f, &out);
	make_dyn(&e, &f);
	e.ctr_dyn = (uint8_t)((e.ctr_dyn + 15u) & 0x0Fu);
	put_raw(m, "ESP_DYN_QBIT_YAW", 1, f.data);
	protect(&f, &e.ctr_dyn);
	assert_int_equal(on_frame(&f, &out), N_OUT);
	assert_int_equal(svc.channels[CONFIG_SENSOR_YAW_RATE].n.qualifier, 1);
	for (i = 0; i < said.n_channels; i++)
		if (svc.msgs[said.msg].channels[i] == CONFIG_SENSOR_YAW_RATE)
			assert_int_equal(said.channel[i], SENSOR_QUALIFIER);
	assert_true(out.status & SERVICE_STATUS_INPUT_DEGRADED);
	e.t_us += CYCLE_US;

	/* implausible: ay of 30 m/s^2 (the range is +-20) */
	e.ay = 30.0;
	cycle(&e, 0, &c);
	assert_int_equal(svc.channels[CONFIG_SENSOR_AY].n.implausible, 1);
	assert_true(c.status & SERVICE_STATUS_INPUT_DEGRADED);
	e.ay = 2.65;
	for (i = 0; i < 3; i++)
		cycle(&e, 0, &c);
	assert_false(c.status & SERVICE_STATUS_INPUT_DEGRADED);
	assert_true(c.status & SERVICE_STATUS_VALID);
}

static void test_stopped_message_and_recovery(void **state)
{
	struct esp e = { .t_us = 17000000 };
	int64_t stop_us, invalid_us = -1, valid_again_us = -1, resume_us;
	bool reset_seen = false;
	struct cycle c;
	int i;

	(void)state;
	warm_up(&e);
	/* the wheel speeds stop */
	stop_us = e.t_us;
	for (i = 0; i < 20; i++) {
		cycle(&e, 1u, &c);
		assert_int_equal(c.n_out, N_OUT); /* the trigger still runs: frames go out */
		if (!(c.status & SERVICE_STATUS_VALID) && invalid_us < 0)
			invalid_us = e.t_us - CYCLE_US + 2000;
		if (invalid_us >= 0)
			assert_false(c.status & SERVICE_STATUS_VALID); /* never valid again while stale */
		/* from the timeout on: degraded and not valid */
		if (e.t_us - CYCLE_US + 2000 - (stop_us - CYCLE_US) >= 40000) {
			assert_true(c.status & SERVICE_STATUS_INPUT_DEGRADED);
			assert_false(c.status & SERVICE_STATUS_VALID);
		}
	}
	/* last good WS frame at stop_us - CYCLE_US; timeout 40 ms */
	print_message("VALID cleared %lld us after the last wheel-speed frame\n",
		      (long long)(invalid_us - (stop_us - CYCLE_US)));
	assert_true(invalid_us - (stop_us - CYCLE_US) >= 40000);
	assert_true(invalid_us - (stop_us - CYCLE_US) <= 50000);
	assert_int_equal(svc.msgs[0].sup.n.timeouts, 1);
	assert_true(svc.n.steps_skipped > 0);
	/* they come back: after 3 good frames the filter restarts (FILTER_RESET),
	 * VALID again 200 ms later */
	resume_us = e.t_us;
	for (i = 0; i < 60; i++) {
		cycle(&e, 0, &c);
		if (c.status & SERVICE_STATUS_FILTER_RESET)
			reset_seen = true;
		if ((c.status & SERVICE_STATUS_VALID) && valid_again_us < 0)
			valid_again_us = e.t_us - CYCLE_US;
	}
	assert_true(reset_seen);
	assert_true(valid_again_us > 0);
	print_message("VALID again %lld us after the wheel speeds returned\n",
		      (long long)(valid_again_us - resume_us));
	assert_true(valid_again_us - resume_us >= 200000);
	assert_true(valid_again_us - resume_us <= 250000);
	assert_false(c.status & SERVICE_STATUS_INPUT_DEGRADED);
}

static void test_trigger_stops(void **state)
{
	struct esp e = { .t_us = 21000000 };
	struct service_out out;
	int64_t last_trigger_us, t, d;
	int heartbeats = 0;
	struct cycle c;
	int i;

	(void)state;
	warm_up(&e);
	last_trigger_us = e.t_us - CYCLE_US + 2000;
	/* the deadline is the trigger's timeout */
	d = service_next_deadline(&svc);
	assert_true(d <= last_trigger_us + 40000);
	/* the trigger stops; the other two go on; the daemon's timer fires every
	 * millisecond between their frames (a timeout, once latched, holds for a
	 * timer dated before the frame that found it) */
	for (t = last_trigger_us, i = 0; i < 10 || t < e.t_us; t += 1000) {
		if (i < 10 && t == e.t_us) {
			cycle(&e, 4u, &c);
			assert_int_equal(c.n_out, 0);
			i++;
		}
		service_on_timer(&svc, t, &out);
		if (out.n > 0) {
			int j;

			assert_true(t >= last_trigger_us + 40000);
			assert_int_equal(out.n, N_OUT);
			assert_false(out.status & SERVICE_STATUS_VALID);
			assert_true(out.status & SERVICE_STATUS_INPUT_DEGRADED);
			for (j = 0; j < out.n; j++)
				check_decodes(&out, &out.frames[j]);
			heartbeats++;
		}
	}
	/* 40 ms timeout of a 100 ms pause: heartbeats at 10 ms intervals from then on */
	print_message("%d heartbeats in %lld us\n", heartbeats, (long long)(e.t_us - last_trigger_us));
	assert_true(heartbeats >= 5 && heartbeats <= 7);
	assert_int_equal(svc.n.heartbeats, (uint32_t)heartbeats);
	assert_int_equal(svc.msgs[1].sup.n.timeouts, 1);
	d = service_next_deadline(&svc);
	assert_true(d >= e.t_us - CYCLE_US && d <= e.t_us + CYCLE_US);
	/* back: recovery, reset, valid again; no valid frame before the settle time */
	for (i = 0; i < 30; i++) {
		cycle(&e, 0, &c);
		if (i < 20)
			assert_false(c.status & SERVICE_STATUS_VALID);
	}
	assert_true(c.status & SERVICE_STATUS_VALID);
	assert_true(service_next_deadline(&svc) < e.t_us + 40000);
}

/* A bus-off error frame: the next estimates are degraded and not valid, the
 * filter restarts once the inputs have recovered, VALID comes back after it
 * has settled. */
static void test_bus_off(void **state)
{
	struct esp e = { .t_us = 23000000 };
	struct canframe f;
	struct service_out out;
	int64_t busoff_us, valid_again_us = -1;
	bool reset_seen = false;
	struct cycle c;
	int i;

	(void)state;
	warm_up(&e);
	cycle(&e, 0, &c);
	assert_true(c.status & SERVICE_STATUS_VALID);
	memset(&f, 0, sizeof(f));
	f.flags |= CANFRAME_ERROR;
	f.id = CAN_ERR_BUSOFF;
	f.len = 8;
	busoff_us = e.t_us;
	f.time_us = (uint64_t)busoff_us;
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.n.bus_off, 1);
	assert_int_equal(said.msg, -1);
	assert_true(said.bus_off);
	assert_int_equal(said.verdict, SUPERVISE_INVALID);
	assert_int_equal(said.n_channels, 0);
	/* the bus comes back at once (vcan): still not valid until recovered and settled */
	for (i = 0; i < 40; i++) {
		cycle(&e, 0, &c);
		/* RecoveryFrames=3: degraded until the third good frame of each input */
		if (i < 2)
			assert_true(c.status & SERVICE_STATUS_INPUT_DEGRADED);
		if (i < 20) /* SettleTime=200ms after the reset */
			assert_false(c.status & SERVICE_STATUS_VALID);
		if (c.status & SERVICE_STATUS_FILTER_RESET)
			reset_seen = true;
		if ((c.status & SERVICE_STATUS_VALID) && valid_again_us < 0)
			valid_again_us = e.t_us - CYCLE_US;
	}
	assert_true(reset_seen);
	assert_true(valid_again_us > 0);
	print_message("VALID again %lld us after the bus-off frame\n",
		      (long long)(valid_again_us - busoff_us));
	assert_true(valid_again_us - busoff_us >= 200000);
	assert_true(valid_again_us - busoff_us <= 260000);
	/* other error classes do not restart anything */
	f.id = CAN_ERR_CRTL;
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.n.bus_off, 1);
	assert_said(-1, SUPERVISE_INVALID, SENSOR_INVALID);
	cycle(&e, 0, &c);
	assert_true(c.status & SERVICE_STATUS_VALID);
}

static void test_misc_frames_and_counters(void **state)
{
	struct esp e = { .t_us = 25000000 };
	struct canframe f;
	struct service_out out;
	char buf[4096];
	int k;

	(void)state;
	warm_up(&e);
	/* unknown id, error frame */
	memset(&f, 0, sizeof(f));
	f.id = 0x123;
	f.len = 8;
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.n.unknown_id, 1);
	assert_said(-1, SUPERVISE_INVALID, SENSOR_INVALID);
	f.id = 0xB0; /* the wheel-speed id, but extended: another frame */
	f.flags |= CANFRAME_EXTENDED;
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.n.unknown_id, 2);
	assert_said(-1, SUPERVISE_INVALID, SENSOR_INVALID);
	f.flags |= CANFRAME_ERROR;
	assert_int_equal(on_frame(&f, &out), 0);
	assert_int_equal(svc.n.error_frames, 1);
	/* a trigger that goes back in time does not step */
	make_dyn(&e, &f);
	f.time_us -= 2 * CYCLE_US;
	assert_int_equal(service_on_frame(&svc, &f, (int64_t)f.time_us, &out, NULL), 0);
	assert_int_equal(svc.n.time_backwards, 1);

	k = service_format_counters(&svc, buf, sizeof(buf));
	assert_true(k > 0 && (size_t)k < sizeof(buf));
	assert_non_null(strstr(buf, "unknown_id=2"));
	assert_non_null(strstr(buf, "time_backwards=1"));
	assert_non_null(strstr(buf, "message ESP_WHEEL_SPEEDS: frames="));
	assert_non_null(strstr(buf, "input YawRate: samples="));
	assert_non_null(strstr(buf, "observer: steps="));
	/* truncation keeps a NUL-terminated prefix */
	k = service_format_counters(&svc, buf, 20);
	assert_int_equal(k, 19);
	assert_int_equal(strlen(buf), 19);
	assert_int_equal(service_format_counters(&svc, buf, 0), -ENOSPC);
}

/* How often each estimate of each output was reported saturated for the first time. */
static unsigned first_saturated_seen[SERVICE_OUT_MAX][CONFIG_EST_X_MAX];

static void count_first_saturated(const struct service_out *out, int i)
{
	int e;

	for (e = 0; e < CONFIG_EST_X_MAX; e++)
		first_saturated_seen[i][e] += (unsigned)((out->first_saturated[i] >> e) & 1u);
}

/* Random ESP values over and past every range, random faults (short
 * frames, DLC, bad CRC, counter jumps, NA codes, gaps), random timer calls:
 * nothing crashes, every output is finite and decodes, VALID only while
 * every required input is younger than its timeout. */
/* twins: services fed the same calls as svc, each call's output compared
 * with svc's (frames, bytes, status, first clamps) and at the end the
 * encoding counters. */
static void same_out(const struct service_out *a, const struct service_out *b)
{
	int j;

	assert_int_equal(a->n, b->n);
	assert_int_equal(a->status, b->status);
	for (j = 0; j < a->n; j++) {
		assert_int_equal(a->frames[j].id, b->frames[j].id);
		assert_int_equal(a->frames[j].len, b->frames[j].len);
		assert_memory_equal(a->frames[j].data, b->frames[j].data, a->frames[j].len);
		assert_true(a->first_saturated[j] == b->first_saturated[j]);
	}
}

static void random_inputs(const struct gripd_config *c, const char *name, struct service *twins, int n_twins)
{
	struct test_rng rng = { test_seed(name, 20261213u) };
	struct esp e = { .t_us = 30000000 };
	struct canframe f;
	static struct service_out out, twin_out;
	struct diag err;
	long n_out = 0, n_valid = 0;
	int i, j, w;

	memset(&err, 0, sizeof(err));
	if (service_init(&svc, c, &db, &db, &err) < 0)
		fail_msg("service_init: %s", err.msg);
	memset(first_saturated_seen, 0, sizeof(first_saturated_seen));
	steady_turn(&e);
	for (i = 0; i < 20000; i++) {
		unsigned which = (unsigned)(test_rng_u64(&rng) % 3u);
		double u = test_rng_uniform(&rng);

		/* values: mostly plausible, sometimes wild */
		for (w = 0; w < 4; w++)
			e.ws_kmh[w] = u < 0.9 ? test_rng_range(&rng, 0.0, 200.0) : test_rng_range(&rng, 0.0, 246.0);
		e.yaw_dps = test_rng_range(&rng, -u * 300.0, u * 300.0);
		e.ay = test_rng_range(&rng, -u * 32.0, u * 32.0);
		e.ax = test_rng_range(&rng, -u * 32.0, u * 32.0);
		e.swa_deg = test_rng_range(&rng, -u * 3000.0, u * 3000.0);
		if (which == 0)
			make_ws(&e, &f);
		else if (which == 1)
			make_str(&e, &f);
		else
			make_dyn(&e, &f);
		f.time_us = (uint64_t)e.t_us;
		/* faults */
		u = test_rng_uniform(&rng);
		if (u < 0.02)
			f.len = (uint8_t)(test_rng_u64(&rng) % 9u);
		else if (u < 0.03)
			f.len8_dlc = (uint8_t)(9u + test_rng_u64(&rng) % 7u);
		else if (u < 0.05)
			f.data[test_rng_u64(&rng) % 8u] ^= (uint8_t)(1u << (test_rng_u64(&rng) % 8u));
		else if (u < 0.06)
			e.ctr_dyn = (uint8_t)(test_rng_u64(&rng) & 0x0Fu);
		service_on_frame(&svc, &f, e.t_us, &out, NULL);
		for (w = 0; w < n_twins; w++) {
			service_on_frame(&twins[w], &f, e.t_us, &twin_out, NULL);
			same_out(&out, &twin_out);
		}
		for (j = 0; j < out.n; j++) {
			check_decodes(&out, &out.frames[j]);
			count_first_saturated(&out, j);
		}
		if (out.n > 0) {
			n_out++;
			assert_true(isfinite((double)out.est.beta_rad) && isfinite((double)out.est.mu) &&
				    isfinite((double)out.est.vg_mps) && isfinite((double)out.est.nis));
		}
		if (out.status & SERVICE_STATUS_VALID) {
			n_valid++;
			for (w = 0; w < CONFIG_SENSOR_X_MAX; w++)
				if (w != CONFIG_SENSOR_BRAKE_PRESSURE)
					assert_true(sensor_usable(&svc.channels[w], e.t_us, 40000));
		}
		/* time: 1..5 ms per frame, now and then a gap of up to 150 ms */
		e.t_us += 1000 + (int64_t)(test_rng_u64(&rng) % 4000u);
		if (test_rng_uniform(&rng) < 0.002)
			e.t_us += (int64_t)(test_rng_u64(&rng) % 150000u);
		if (service_next_deadline(&svc) <= e.t_us) {
			service_on_timer(&svc, e.t_us, &out);
			for (w = 0; w < n_twins; w++) {
				service_on_timer(&twins[w], e.t_us, &twin_out);
				same_out(&out, &twin_out);
			}
			for (j = 0; j < out.n; j++) {
				check_decodes(&out, &out.frames[j]);
				count_first_saturated(&out, j);
				assert_false(out.status & SERVICE_STATUS_VALID);
			}
		}
	}
	print_message("random inputs: %ld outputs, %ld valid, %u steps, %u resets, %u saturated\n",
		      n_out, n_valid, svc.n.steps, svc.n.filter_resets, svc.n.encode_saturated);
	assert_true(n_out > 1000);
	assert_int_equal(svc.n.encode_failed, 0);
	for (w = 0; w < n_twins; w++) {
		assert_int_equal(twins[w].n.encode_saturated, svc.n.encode_saturated);
		assert_int_equal(twins[w].n.encode_failed, svc.n.encode_failed);
		for (i = 0; i < svc.n_outputs; i++)
			assert_memory_equal(twins[w].outputs[i].saturated, svc.outputs[i].saturated,
					    sizeof(svc.outputs[i].saturated));
	}
	/* the counters name each signal that saturated, and their counts add up */
	{
		static char buf[8192];
		const char *p;
		unsigned long sum = 0;
		int k;

		k = service_format_counters(&svc, buf, sizeof(buf));
		assert_true(k > 0 && (size_t)k < sizeof(buf));
		p = strstr(buf, "saturated:");
		if (svc.n.encode_saturated == 0) {
			assert_null(p);
		} else {
			assert_non_null(p);
			print_message("%.*s\n", (int)strcspn(p, "\n"), p);
			for (i = 0; i < svc.n_outputs; i++)
				for (j = 0; j < CONFIG_EST_X_MAX; j++) {
					sum += svc.outputs[i].saturated[j];
					/* "first time" reported once per signal that saturated */
					assert_int_equal(first_saturated_seen[i][j],
							 svc.outputs[i].saturated[j] ? 1 : 0);
				}
			assert_true(sum == svc.n.encode_saturated);
		}
	}
}

static void test_random_inputs(void **state)
{
	(void)state;
	random_inputs(&cfg, "test_random_inputs", NULL, 0);
}

/* The same with GRIPD_SIDESLIP carrying the NIS (which the random inputs
 * saturate) but not Beta, BetaSD, Mu and MuSD: its field is then not the
 * estimate's place in the enum, and the first clamp must still be
 * reported under the estimate. */
static void test_random_inputs_nis_first(void **state)
{
	static struct gripd_config c;
	int e;

	(void)state;
	c = cfg;
	assert_string_equal(c.outputs[0].name, "GRIPD_SIDESLIP");
	assert_true(c.outputs[0].signal[CONFIG_EST_NIS][0] != '\0');
	for (e = CONFIG_EST_BETA; e < CONFIG_EST_NIS; e++)
		c.outputs[0].signal[e][0] = '\0';
	random_inputs(&c, "test_random_inputs_nis_first", NULL, 0);
	assert_true(svc.outputs[0].carried[0] == CONFIG_EST_NIS);
	assert_true(svc.outputs[0].saturated[CONFIG_EST_NIS] > 0);
}

/* emit's three ways to a frame give the same frames: every field through
 * codec_field_encode (o->word off), every field through the word encoder
 * (status_or off), and the status fields as encoded at start-up. Both
 * twins are the one service with a way switched off after init. */
static void test_emit_paths_same(void **state)
{
	static struct service twins[2];
	struct diag err;
	int t, i, forced = 0;

	(void)state;
	for (t = 0; t < 2; t++) {
		memset(&err, 0, sizeof(err));
		if (service_init(&twins[t], &cfg, &db, &db, &err) < 0)
			fail_msg("service_init: %s", err.msg);
		for (i = 0; i < twins[t].n_outputs; i++) {
			struct service_output *o = &twins[t].outputs[i];

			forced += o->status_or;
			o->status_or = false;
			if (t == 0)
				o->word = false;
		}
	}
	assert_int_equal(forced, 2 * cfg.n_outputs); /* gripd.dbc: every output had it */
	random_inputs(&cfg, "test_emit_paths_same", twins, 2);
}

static void test_init_errors(void **state)
{
	static struct gripd_config c;
	static struct dbc d2;
	struct diag err;
	char want[700];
	int k;

	(void)state;
	/* a signal the DBC does not have: the config's file, line and key */
	c = cfg;
	snprintf(c.channels[CONFIG_SENSOR_YAW_RATE].signal, CONFIG_NAME_MAX, "NOPE");
	memset(&err, 0, sizeof(err));
	k = service_init(&svc, &c, &db, &db, &err);
	assert_int_equal(k, -EINVAL);
	snprintf(want, sizeof(want), "%s:%u: key 'Signal' in [YawRate]: ", conf_path,
		 cfg.channels[CONFIG_SENSOR_YAW_RATE].signal_where.line);
	print_message("%s\n", err.msg);
	assert_true(cfg.channels[CONFIG_SENSOR_YAW_RATE].signal_where.line > 0);
	assert_true(strncmp(text_of(&err), want, strlen(want)) == 0);
	assert_non_null(strstr(err.msg, "no signal NOPE"));

	/* a sign bit that is not one bit wide */
	c = cfg;
	snprintf(c.channels[CONFIG_SENSOR_YAW_RATE].sign_signal, CONFIG_NAME_MAX, "ESP_DYN_AX");
	c.channels[CONFIG_SENSOR_YAW_RATE].sign_where = c.channels[CONFIG_SENSOR_YAW_RATE].signal_where;
	assert_int_equal(service_init(&svc, &c, &db, &db, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "at most 1"));

	/* an output signal whose unit cannot carry the estimate */
	c = cfg;
	snprintf(c.outputs[0].signal[CONFIG_EST_BETA], CONFIG_NAME_MAX, "GRIPD_SS_MU");
	assert_int_equal(service_init(&svc, &c, &db, &db, &err), -EINVAL);
	print_message("%s\n", err.msg);
	assert_non_null(strstr(err.msg, "key 'Beta' in [Output GRIPD_SIDESLIP]"));
	assert_non_null(strstr(err.msg, "cannot convert"));

	/* a status bit in a wide field */
	c = cfg;
	snprintf(c.outputs[0].signal[CONFIG_EST_VALID], CONFIG_NAME_MAX, "GRIPD_SS_NIS");
	assert_int_equal(service_init(&svc, &c, &db, &db, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "expected 1"));

	/* a message the DBC lacks; a missing cycle time without Timeout= */
	c = cfg;
	snprintf(c.messages[0].name, CONFIG_NAME_MAX, "ESP_NOPE");
	assert_int_equal(service_init(&svc, &c, &db, &db, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "[Message ESP_WHEEL_SPEEDS]"));
	assert_non_null(strstr(err.msg, "has no message ESP_NOPE"));
	d2 = db;
	d2.messages[dbc_find_message_by_name(&d2, "ESP_STEERING") - d2.messages].cycle_time_ms = -1;
	assert_int_equal(service_init(&svc, &cfg, &d2, &db, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "no Timeout="));

	/* every estimate signal must carry what the configuration allows: mu
	 * (and its sd, and the friction in use) up to MuMax=. gripd.dbc's mu
	 * fields reach 2.55, beyond the largest MuMax= the file accepts (2). */
	c = cfg;
	c.tuning.mu_max = GD_R(2.0);
	c.tuning.x0_mu = GD_R(0.8);
	assert_int_equal(service_init(&svc, &c, &db, &db, &err), 0);
	/* a DBC whose mu field stops at 1.275 (gripd.dbc as it once was) */
	d2 = db;
	{
		const struct dbc_message *m = dbc_find_message_by_name(&d2, "GRIPD_SIDESLIP");
		struct dbc_signal *mu = (struct dbc_signal *)dbc_find_signal(&d2, m, "GRIPD_SS_MU");

		assert_non_null(mu);
		mu->factor = 0.005;
		mu->maximum = 1.275;
	}
	c = cfg; /* MuMax= at its default, 1.3 */
	memset(&err, 0, sizeof(err));
	assert_int_equal(service_init(&svc, &c, &db, &d2, &err), -EINVAL);
	print_message("%s\n", err.msg);
	snprintf(want, sizeof(want), "%s:%u: key 'Mu' in [Output GRIPD_SIDESLIP]: ", conf_path,
		 cfg.outputs[0].signal_where[CONFIG_EST_MU].line);
	assert_true(strncmp(text_of(&err), want, strlen(want)) == 0);
	assert_non_null(strstr(err.msg, "signal GRIPD_SS_MU of the output DBC carries 0..1.275"));
	assert_non_null(strstr(err.msg, "MuMax=1.3 ([Tuning], the default): widen the signal or change MuMax="));
	/* MuMax= set in the file: its line is named too */
	c.tuning.mu_max = GD_R(1.5);
	c.mu_where[1].line = 77;
	assert_int_equal(service_init(&svc, &c, &db, &d2, &err), -EINVAL);
	print_message("%s\n", err.msg);
	assert_non_null(strstr(err.msg, "MuMax=1.5 ([Tuning], line 77)"));
	/* within the field: accepted */
	c.tuning.mu_max = GD_R(1.25);
	assert_int_equal(service_init(&svc, &c, &db, &d2, &err), 0);
	/* the friction in use is held to the same bound */
	d2 = db;
	{
		const struct dbc_message *m = dbc_find_message_by_name(&d2, "GRIPD_FRICTION");
		struct dbc_signal *mu = (struct dbc_signal *)dbc_find_signal(&d2, m, "GRIPD_MU_USED");

		assert_non_null(mu);
		mu->factor = 0.001;
		mu->maximum = 0.255;
	}
	c = cfg;
	assert_int_equal(service_init(&svc, &c, &db, &d2, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "key 'MuUsed' in [Output GRIPD_FRICTION]"));
	/* the stiffness scales between StiffnessScaleMin= and StiffnessScaleMax= */
	d2 = db;
	{
		const struct dbc_message *m = dbc_find_message_by_name(&d2, "GRIPD_FRICTION");
		struct dbc_signal *cf = (struct dbc_signal *)dbc_find_signal(&d2, m, "GRIPD_FR_C_REAR");

		assert_non_null(cf);
		cf->offset = 0.7; /* 0.7 .. 5.815 */
		cf->maximum = 5.815;
		cf->minimum = 0.7;
	}
	c = cfg;
	c.c_scale_where[0].line = 12;
	assert_int_equal(service_init(&svc, &c, &db, &d2, &err), -EINVAL);
	print_message("%s\n", err.msg);
	assert_non_null(strstr(err.msg, "key 'StiffnessRear' in [Output GRIPD_FRICTION]"));
	assert_non_null(strstr(err.msg, "StiffnessScaleMin=0.6 ([Tuning], line 12)"));
	c.tuning.c_scale_min = GD_R(0.75);
	assert_int_equal(service_init(&svc, &c, &db, &d2, &err), 0);
	/* a state the [Tuning] does not bound: the filter's own range of each
	 * force (three static wheel loads) must fit gripd.dbc's +-20470 N; a
	 * 3.2 t van's does not, and the error says where the bound comes from */
	c = cfg;
	assert_int_equal(service_init(&svc, &c, &db, &db, &err), 0);
	c.vehicle.mass_kg = GD_R(3200.0);
	c.vehicle.yaw_inertia_kgm2 = GD_R(5000.0);
	memset(&err, 0, sizeof(err));
	assert_int_equal(service_init(&svc, &c, &db, &db, &err), -EINVAL);
	print_message("%s\n", err.msg);
	assert_non_null(strstr(err.msg, "key 'Fy11' in [Output GRIPD_FORCES]"));
	assert_non_null(strstr(err.msg, "carries -20480..20470 N, which does not cover"));
	assert_non_null(strstr(err.msg, "from the wheel's static load ([Vehicle])"));
	assert_null(strstr(err.msg, "or change"));

	/* bad vehicle parameters reach the observer's own check */
	c = cfg;
	c.vehicle.l1_m = GD_R(-1.0);
	assert_int_equal(service_init(&svc, &c, &db, &db, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "l1_m"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_init_tables),
		cmocka_unit_test(test_steps_and_outputs),
		cmocka_unit_test(test_short_frame),
		cmocka_unit_test(test_bad_crc_and_counter),
		cmocka_unit_test(test_not_available_and_qualifier),
		cmocka_unit_test(test_stopped_message_and_recovery),
		cmocka_unit_test(test_trigger_stops),
		cmocka_unit_test(test_bus_off),
		cmocka_unit_test(test_misc_frames_and_counters),
		cmocka_unit_test(test_random_inputs),
		cmocka_unit_test(test_random_inputs_nis_first),
		cmocka_unit_test(test_emit_paths_same),
		cmocka_unit_test(test_init_errors),
	};

	return cmocka_run_group_tests(tests, group_setup, NULL);
}
