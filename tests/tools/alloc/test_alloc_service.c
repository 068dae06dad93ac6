/* Allocation audit of the service layer: after config_load, the DBC parse and service_init,
 * thousands of frames through every path (steps, each kind of rejection, timeouts, heartbeats,
 * recovery, the counters' text) without one call to the allocator. */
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

#include "alloc_count.h"
#include "gripd/config.h"
#include "gripd/service.h"

#include "../../unit/esp_frames.h" /* struct esp, make_ws/make_str/make_dyn, db */

#define CYCLE_US 10000

static struct gripd_config cfg;
static struct service svc;

static void feed(const struct canframe *f, struct service_out *out)
{
	service_on_frame(&svc, f, (int64_t)f->time_us, out, NULL);
}

static void test_no_heap_in_the_loop(void **state)
{
	char dir[512], path[600], text[8192];
	const char *slash = strrchr(__FILE__, '/');
	struct diag derr;
	struct diag err;
	struct esp e = { .t_us = 1000000 };
	struct canframe f;
	struct service_out out;
	struct alloc_counts n;
	unsigned long start_up;
	uint32_t valid_before;
	int i, k;

	(void)state;
	assert_non_null(slash);
	snprintf(dir, sizeof(dir), "%.*s/../../..", (int)(slash - __FILE__), __FILE__);

	/* start-up: allocation allowed (and seen, which proves the counter works) */
	alloc_count_reset();
	snprintf(path, sizeof(path), "%s/conf/gripd-sim.conf", dir);
	if (config_load(&cfg, path, NULL, &err) < 0)
		fail_msg("%s", err.msg);
	snprintf(path, sizeof(path), "%s/dbc/gripd.dbc", dir);
	assert_int_equal(dbc_parse_file(&db, path, &derr), 0);
	start_up = alloc_count_total();
	print_message("start-up: %lu allocator calls (config and DBC reading)\n", start_up);
	assert_true(start_up > 0);
	if (service_init(&svc, &cfg, &db, &db, &err) < 0)
		fail_msg("%s", err.msg);

	/* the steady loop */
	alloc_count_reset();
	steady_turn(&e);
	for (i = 0; i < 3000; i++) {
		unsigned phase = (unsigned)i % 500u;

		/* faults along the way: a short frame, a bad CRC, a DLC of 12, an
		 * unknown id, the wheel speeds stopping for 100 ms, the trigger
		 * stopping for 100 ms (with the timer), NA values */
		make_ws(&e, &f);
		if (phase == 100)
			f.len = 5;
		if (phase == 110)
			f.len8_dlc = 12;
		if (phase == 120) {
			uint8_t ctr = (uint8_t)((e.ctr_ws + 15u) & 0x0Fu); /* the frame's own */

			put_raw(msg("ESP_WHEEL_SPEEDS"), "ESP_WS_RR", 8191, f.data);
			protect(&f, &ctr);
		}
		if (!(phase >= 200 && phase < 210))
			feed(&f, &out);
		make_str(&e, &f);
		feed(&f, &out);
		make_dyn(&e, &f);
		if (phase == 150)
			f.data[3] ^= 0x01;
		if (!(phase >= 300 && phase < 310))
			feed(&f, &out);
		f.id = 0x7FF;
		feed(&f, &out);
		for (k = 0; k < 10; k++) {
			int64_t t = e.t_us + k * 1000;

			if (service_next_deadline(&svc) <= t)
				service_on_timer(&svc, t, &out);
		}
		e.t_us += CYCLE_US;
	}
	k = service_format_counters(&svc, text, sizeof(text));
	print_message("%s", text);
	n = alloc_count_get();
	print_message("steady loop: 3000 cycles, %u steps, %u frames out, %u heartbeats; allocator "
		      "calls: malloc %lu calloc %lu realloc %lu free %lu\n",
		      svc.n.steps, svc.n.frames_out, svc.n.heartbeats, n.malloc_calls, n.calloc_calls,
		      n.realloc_calls, n.free_calls);
	assert_true(k > 0);
	assert_int_equal(alloc_count_total(), 0);
	/* and the loop did go through the paths it claims */
	valid_before = svc.n.frames_out_valid;
	assert_true(svc.n.steps > 2500);
	assert_true(valid_before > 2000);
	assert_true(svc.n.heartbeats > 0);
	assert_int_equal(svc.n.filter_resets, 13); /* start, 6 wheel-speed and 6 trigger returns */
	assert_true(svc.msgs[0].sup.n.short_frame == 6);
	assert_true(svc.msgs[0].sup.n.bad_dlc == 6);
	assert_true(svc.msgs[1].sup.n.crc == 6);
	assert_true(svc.msgs[0].sup.n.timeouts == 6);
	assert_true(svc.msgs[1].sup.n.timeouts == 6);
	assert_true(svc.channels[CONFIG_SENSOR_WHEEL_SPEED_RR].n.not_available == 6);
	assert_true(svc.n.unknown_id == 3000);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_no_heap_in_the_loop),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
