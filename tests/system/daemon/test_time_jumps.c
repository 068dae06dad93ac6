/* The service's clock as an input that jumps: gaps of a second, an hour and a day, time going back, arrival jitter, and the supervision latch under an earlier poll. */
#include <setjmp.h>
#include <stdbool.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/service.h"
#include "gripd/supervise.h"

#include "esp_frames.h" /* struct esp, make_ws/make_str/make_dyn, db (gripd.dbc) */

#define N_OUT 5          /* estimate frames per set in conf/gripd-sim.conf */
#define CYCLE_US 10000   /* every ESP message of gripd.dbc: 10 ms */
#define TIMEOUT_US 40000 /* TimeoutCycles (4) x 10 ms: every message's timeout */
#define SECOND_US INT64_C(1000000)
#define HOUR_US (3600 * SECOND_US)
#define DAY_US (24 * HOUR_US)

static struct gripd_config cfg; /* conf/gripd-sim.conf */
static struct service svc;

/* What one 10 ms cycle of the three ESP messages produced. */
struct cycle {
	int n_out;
	uint32_t status;
};

/* One cycle, the wheel speeds left out when !with_ws. */
static void cycle_of(struct esp *e, bool with_ws, struct cycle *ret)
{
	struct canframe f;
	struct service_out out;

	if (with_ws) {
		make_ws(e, &f);
		service_on_frame(&svc, &f, (int64_t)f.time_us, &out, NULL);
	}
	make_str(e, &f);
	service_on_frame(&svc, &f, (int64_t)f.time_us, &out, NULL);
	make_dyn(e, &f);
	ret->n_out = service_on_frame(&svc, &f, (int64_t)f.time_us, &out, NULL);
	ret->status = out.status;
	e->t_us += CYCLE_US;
}

static void cycle(struct esp *e, struct cycle *ret)
{
	cycle_of(e, true, ret);
}

/* Cycles until a set is VALID; returns how many it took. */
static int run_until_valid(struct esp *e, int max_cycles)
{
	struct cycle c;
	int i;

	for (i = 0; i < max_cycles; i++) {
		cycle(e, &c);
		if (c.status & SERVICE_STATUS_VALID)
			return i + 1;
	}
	fail_msg("not VALID after %d cycles", max_cycles);
	return -1;
}

/* The offline loop's way: the timer at each deadline up to t_end. Returns
 * the sets written; fails when the deadline stops advancing (the loop would
 * not end) within max_calls. */
static int timers_until(int64_t t_end, int max_calls)
{
	struct service_out out;
	int64_t due, last = INT64_MIN;
	int calls = 0, sets = 0;

	while ((due = service_next_deadline(&svc)) <= t_end) {
		if (++calls > max_calls)
			fail_msg("the deadline does not advance: %d timer calls, stuck at %lld", calls,
				 (long long)due);
		if (due < last)
			fail_msg("a deadline before the previous one: %lld after %lld", (long long)due,
				 (long long)last);
		last = due;
		if (service_on_timer(&svc, due, &out) > 0)
			sets++;
	}
	return sets;
}

static void fresh_service(struct esp *e)
{
	struct diag err;

	memset(&err, 0, sizeof(err));
	if (service_init(&svc, &cfg, &db, &db, &err) < 0)
		fail_msg("service_init: %s", err.msg);
	memset(e, 0, sizeof(*e));
	steady_turn(e);
	e->t_us = 1000 * SECOND_US;
}

/* GRIPD_SIM_CONF and GRIPD_DBC: conf/gripd-sim.conf and dbc/gripd.dbc, from CMake. */
static int group_setup(void **state)
{
	struct diag derr;
	struct diag err;

	(void)state;
	memset(&derr, 0, sizeof(derr));
	memset(&err, 0, sizeof(err));
	if (dbc_parse_file(&db, GRIPD_DBC, &derr) < 0 || config_load(&cfg, GRIPD_SIM_CONF, NULL, &err) < 0) {
		fprintf(stderr, "%s: %s%s\n", GRIPD_SIM_CONF, derr.msg, err.msg);
		return -1;
	}
	return 0;
}

/* Live mode after a stall (the timer fires once, late, at the real time):
 * one heartbeat set at that time, the next one a cycle later, the message
 * timeouts counted once each; then the inputs return and VALID with them. */
static void live_jump_forward(int64_t gap_us)
{
	struct esp e;
	struct service_out out;
	int64_t now;
	uint32_t hb;

	fresh_service(&e);
	run_until_valid(&e, 200);
	hb = svc.n.heartbeats;
	now = e.t_us + gap_us;
	assert_int_equal(service_on_timer(&svc, now, &out), N_OUT);
	assert_false(out.status & SERVICE_STATUS_VALID);
	assert_true(out.status & SERVICE_STATUS_INPUT_DEGRADED);
	assert_int_equal(svc.n.heartbeats, hb + 1);
	assert_true(service_next_deadline(&svc) == now + svc.heartbeat_us);
	assert_int_equal(svc.msgs[svc.trigger].sup.n.timeouts, 1);
	/* the same call again: nothing new is due */
	assert_int_equal(service_on_timer(&svc, now, &out), 0);
	e.t_us = now + CYCLE_US;
	run_until_valid(&e, 200);
	assert_int_equal(svc.n.clock_backwards, 0);
}

static void test_live_gap_second(void **state)
{
	(void)state;
	live_jump_forward(SECOND_US);
}

static void test_live_gap_hour(void **state)
{
	(void)state;
	live_jump_forward(HOUR_US);
}

static void test_live_gap_day(void **state)
{
	(void)state;
	live_jump_forward(DAY_US);
}

/* The offline loop's deadlines across a gap cost one set per heartbeat
 * cycle (the gap rule that cuts them is offline.c's): what matters here is
 * that they advance, in order, and end. */
static void test_deadlines_advance_across_gap(void **state)
{
	struct esp e;
	int sets;

	(void)state;
	fresh_service(&e);
	run_until_valid(&e, 200);
	sets = timers_until(e.t_us + SECOND_US, 1000);
	/* the trigger's timeout 40 ms after its last frame, then every 10 ms */
	assert_in_range(sets, (SECOND_US - TIMEOUT_US) / CYCLE_US - 2, (SECOND_US - TIMEOUT_US) / CYCLE_US + 2);
}

/* the reproducer of a latched trigger, at the service: the trigger latched timed out, then
 * a frame dated 0.96 s earlier. The deadline must keep advancing (it stayed
 * in the past for ever), the jump must be counted and nothing must be VALID
 * until every input has recovered on the new clock. */
static void back_after_timeout(int64_t back_us)
{
	struct esp e;
	struct canframe f;
	struct service_out out;
	struct cycle c;
	int64_t t_late, t_back;
	int i, n;

	fresh_service(&e);
	run_until_valid(&e, 200);
	t_late = e.t_us + 400000; /* 0.4 s of silence: every message timed out */
	timers_until(t_late, 1000);
	assert_true(svc.msgs[svc.trigger].sup.timed_out);
	/* a wheel-speed frame from before the silence's end */
	t_back = t_late - back_us;
	e.t_us = t_back;
	make_ws(&e, &f);
	service_on_frame(&svc, &f, t_back, &out, NULL);
	assert_int_equal(svc.n.clock_backwards, 1);
	n = timers_until(t_back + SECOND_US, 1000);
	assert_true(n >= 1);
	/* the inputs come back on the new clock: no VALID before RecoveryFrames
	 * cycles and SettleTime (200 ms), then VALID */
	e.t_us = t_back + SECOND_US;
	for (i = 0; i < 3; i++) {
		cycle(&e, &c);
		assert_false(c.status & SERVICE_STATUS_VALID);
	}
	run_until_valid(&e, 100);
	assert_int_equal(svc.n.clock_backwards, 1);
}

static void test_back_second_after_timeout(void **state)
{
	(void)state;
	back_after_timeout(960000);
}

static void test_back_hour_after_timeout(void **state)
{
	(void)state;
	back_after_timeout(HOUR_US);
}

/* Back while everything is fresh: a held input from the "future" must not
 * make a set VALID on the new clock (its true age is unknown). */
static void test_back_while_valid(void **state)
{
	struct esp e;
	struct cycle c;
	int i, valid_at;

	(void)state;
	fresh_service(&e);
	run_until_valid(&e, 200);
	e.t_us -= 10 * SECOND_US;
	/* the wheel speeds never come again: no step may be VALID */
	for (i = 0; i < 100; i++) {
		cycle_of(&e, false, &c);
		assert_false(c.status & SERVICE_STATUS_VALID);
	}
	assert_int_equal(svc.n.clock_backwards, 1);
	valid_at = run_until_valid(&e, 200);
	/* RecoveryFrames (3) cycles, then SettleTime (200 ms = 20 cycles) */
	assert_in_range(valid_at, 20, 40);
}

/* Arrival jitter (a frame read after a timer that ran at a later time, by
 * less than the shortest timeout) is not a new clock. */
static void test_jitter_is_not_a_jump(void **state)
{
	struct esp e;
	struct service_out out;
	struct cycle c;
	int i;

	(void)state;
	fresh_service(&e);
	run_until_valid(&e, 200);
	for (i = 0; i < 50; i++) {
		/* the timer 5 ms into the cycle, then the cycle's frames */
		service_on_timer(&svc, e.t_us + 5000, &out);
		cycle(&e, &c);
		assert_true(c.status & SERVICE_STATUS_VALID);
	}
	assert_true(svc.clock_slack_us == TIMEOUT_US);
	assert_int_equal(svc.n.clock_backwards, 0);
}

/* Many jumps either way, each followed by a few cycles with a timer run
 * before each as the live loop does: the next deadline always lies ahead,
 * each jump back beyond the slack is counted once, VALID comes back. */
static void test_back_and_forth(void **state)
{
	static const int64_t jumps[] = { DAY_US, -HOUR_US, SECOND_US, -SECOND_US, -DAY_US / 2, HOUR_US,
					 -30000, 20 * SECOND_US, -2 * SECOND_US };
	struct esp e;
	struct cycle c;
	uint32_t want_back = 0;
	size_t k;
	int i;

	(void)state;
	fresh_service(&e);
	run_until_valid(&e, 200);
	for (k = 0; k < sizeof(jumps) / sizeof(jumps[0]); k++) {
		e.t_us += jumps[k];
		if (jumps[k] < -TIMEOUT_US)
			want_back++;
		for (i = 0; i < 5; i++) {
			struct service_out out;

			/* the live loop: the timer at the real time, then the next
			 * deadline must lie after it, or the loop would spin */
			service_on_timer(&svc, e.t_us, &out);
			assert_true(service_next_deadline(&svc) > e.t_us);
			cycle(&e, &c);
		}
		assert_int_equal(svc.n.clock_backwards, want_back);
	}
	run_until_valid(&e, 200);
}

/* supervise: the timed-out latch holds under a poll dated before the last
 * good frame. */
static void test_supervise_latch_holds(void **state)
{
	struct supervise_msg m;
	struct config_message cm;
	struct canframe f;

	(void)state;
	memset(&cm, 0, sizeof(cm));
	cm.e2e = E2E_PROFILE_NONE;
	assert_int_equal(supervise_init(&m, &cm, 0x123, false, false, 8, 100000, 3), 0);
	memset(&f, 0, sizeof(f));
	f.id = 0x123;
	f.len = 8;
	assert_int_equal(supervise_frame(&m, &f, 1000000), SUPERVISE_OK);
	assert_true(supervise_poll(&m, 1050000));
	assert_false(supervise_poll(&m, 1200000));
	assert_true(m.timed_out);
	assert_true(supervise_deadline(&m) == INT64_MAX);
	/* earlier than the last good frame: still timed out */
	assert_false(supervise_poll(&m, 900000));
	assert_false(supervise_healthy(&m, 900000));
	assert_int_equal(m.n.timeouts, 1);
	/* a good frame clears it */
	assert_int_equal(supervise_frame(&m, &f, 1300000), SUPERVISE_OK);
	assert_true(supervise_poll(&m, 1300000));
	/* the clock goes back: timed out, no timeout counted, must recover */
	supervise_clock_back(&m);
	assert_true(m.timed_out);
	assert_false(supervise_poll(&m, 1300000));
	assert_int_equal(m.n.timeouts, 1);
	assert_int_equal(m.good_run, 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_live_gap_second),
		cmocka_unit_test(test_live_gap_hour),
		cmocka_unit_test(test_live_gap_day),
		cmocka_unit_test(test_deadlines_advance_across_gap),
		cmocka_unit_test(test_back_second_after_timeout),
		cmocka_unit_test(test_back_hour_after_timeout),
		cmocka_unit_test(test_back_while_valid),
		cmocka_unit_test(test_jitter_is_not_a_jump),
		cmocka_unit_test(test_back_and_forth),
		cmocka_unit_test(test_supervise_latch_holds),
	};

	return cmocka_run_group_tests(tests, group_setup, NULL);
}
