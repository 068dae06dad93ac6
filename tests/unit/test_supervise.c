/* Tests of message supervision: every verdict for every E2E profile, counter sequences, timeouts, recovery. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/canframe.h"
#include "gripd/e2e.h"
#include "gripd/supervise.h"

#define TIMEOUT_US 40000

static void message(struct config_message *cm, enum e2e_profile e2e)
{
	memset(cm, 0, sizeof(*cm));
	snprintf(cm->name, sizeof(cm->name), "TEST");
	cm->e2e = e2e;
	cm->data_id = 0x1234;
	memset(cm->data_ids, 0x5A, sizeof(cm->data_ids));
	cm->counter_check = e2e == E2E_PROFILE_1 || e2e == E2E_PROFILE_2 ||
			    e2e == E2E_PROFILE_5;
	cm->max_counter_delta = 2;
	cm->p1_id_mode = E2E_P1_ID_BOTH;
	cm->crc_offset_bits = 0;
	cm->counter_offset_bits = 8;
	cm->id_nibble_offset_bits = 12;
}

/* A protected frame with payload seed and counter ctr, per m's profile. */
static void frame(const struct supervise_msg *m, uint8_t seed, unsigned ctr, struct canframe *f)
{
	int i;

	memset(f, 0, sizeof(*f));
	assert_true(m->length <= sizeof(f->data));
	f->id = m->id;
	f->len = m->length;
	/* the bound on data as well: GCC -O3 cannot see the assertion */
	for (i = 0; i < (int)m->length && i < (int)sizeof(f->data); i++)
		f->data[i] = (uint8_t)(seed + 37 * i);
	assert_int_equal(e2e_protect(&m->e2e, m->id, f->data, f->len, (uint8_t)ctr), 0);
}

static void test_profiles(void **state)
{
	static const enum e2e_profile profiles[] = { E2E_PROFILE_1, E2E_PROFILE_2,
						    E2E_PROFILE_5, E2E_PROFILE_TOYOTA,
						    E2E_PROFILE_NONE };
	size_t p;

	(void)state;
	for (p = 0; p < sizeof(profiles) / sizeof(profiles[0]); p++) {
		struct config_message cm;
		struct supervise_msg m;
		struct canframe f;
		unsigned mod = profiles[p] == E2E_PROFILE_1 ? 15u
			       : profiles[p] == E2E_PROFILE_5 ? 256u : 16u;
		int64_t t = 1000000;
		unsigned i, ctr = 0;

		print_message("profile %s\n", e2e_profile_name(profiles[p]));
		message(&cm, profiles[p]);
		assert_int_equal(supervise_init(&m, &cm, 0x123, false, false, 8, TIMEOUT_US, 3), 0);
		/* a run of good frames, through the counter's wrap */
		for (i = 0; i < 40; i++, ctr = (ctr + 1u) % mod) {
			frame(&m, (uint8_t)i, ctr, &f);
			t += 10000;
			assert_int_equal(supervise_frame(&m, &f, t), SUPERVISE_OK);
			assert_true(supervise_healthy(&m, t) == (i >= 2));
		}
		assert_int_equal(m.n.accepted, 40);
		if (profiles[p] != E2E_PROFILE_NONE) {
			/* every single-bit flip outside the checksum fails the CRC */
			int bit, crc_byte = profiles[p] == E2E_PROFILE_TOYOTA ? 7 : 0;

			for (bit = 0; bit < 64; bit++) {
				if (bit / 8 == crc_byte ||
				    (profiles[p] == E2E_PROFILE_5 && bit / 8 == 1))
					continue;
				frame(&m, 99, ctr, &f);
				f.data[bit / 8] ^= (uint8_t)(1u << (bit % 8));
				t += 10000;
				assert_int_equal(supervise_frame(&m, &f, t), SUPERVISE_CRC);
				assert_false(supervise_healthy(&m, t));
			}
			assert_true(m.n.crc >= 48);
		}
		if (m.counter_check) {
			/* after the CRC faults: good again, then a repeated counter */
			frame(&m, 1, ctr, &f);
			t += 10000;
			assert_int_equal(supervise_frame(&m, &f, t), SUPERVISE_OK);
			frame(&m, 2, ctr, &f);
			assert_int_equal(supervise_frame(&m, &f, t + 5000), SUPERVISE_COUNTER_REPEATED);
			/* a jump of 2 (1 lost) is accepted, of 3 (over MaxCounterDelta) is not */
			ctr = (ctr + 2u) % mod;
			frame(&m, 3, ctr, &f);
			t += 10000;
			assert_int_equal(supervise_frame(&m, &f, t), SUPERVISE_OK);
			assert_int_equal(m.n.counter_lost, 1);
			ctr = (ctr + 3u) % mod;
			frame(&m, 4, ctr, &f);
			t += 10000;
			assert_int_equal(supervise_frame(&m, &f, t), SUPERVISE_COUNTER_WRONG);
			/* the wrong one became the reference: the next in sequence is good */
			ctr = (ctr + 1u) % mod;
			frame(&m, 5, ctr, &f);
			t += 10000;
			assert_int_equal(supervise_frame(&m, &f, t), SUPERVISE_OK);
			assert_int_equal(m.n.counter_repeated, 1);
			assert_int_equal(m.n.counter_wrong, 1);
		}
		ctr = (ctr + 1u) % mod;
		/* length, DLC, kind: each its own verdict and counter */
		frame(&m, 6, ctr, &f);
		f.len = 7;
		assert_int_equal(supervise_frame(&m, &f, t + 1), SUPERVISE_SHORT);
		frame(&m, 6, ctr, &f);
		f.len8_dlc = 9;
		assert_int_equal(supervise_frame(&m, &f, t + 2), SUPERVISE_BAD_DLC);
		frame(&m, 6, ctr, &f);
		f.flags |= CANFRAME_REMOTE;
		assert_int_equal(supervise_frame(&m, &f, t + 3), SUPERVISE_KIND);
		frame(&m, 6, ctr, &f);
		f.flags |= CANFRAME_FD;
		f.len = 12;
		assert_int_equal(supervise_frame(&m, &f, t + 4), SUPERVISE_KIND);
		assert_int_equal(m.n.short_frame, 1);
		assert_int_equal(m.n.bad_dlc, 1);
		assert_int_equal(m.n.wrong_kind, 2);
	}
}

static void test_profile1_counter_15_and_layout(void **state)
{
	struct config_message cm;
	struct supervise_msg m;
	struct canframe f;

	(void)state;
	message(&cm, E2E_PROFILE_1);
	cm.crc_offset_bits = 56;   /* CRC in the last byte */
	cm.counter_offset_bits = 4; /* counter in the high nibble of byte 0 */
	cm.p1_id_mode = E2E_P1_ID_ALT;
	assert_int_equal(supervise_init(&m, &cm, 0x200, false, false, 8, TIMEOUT_US, 3), 0);
	assert_int_equal(m.e2e.p1.crc_offset_bits, 56);
	assert_int_equal(m.e2e.p1.id_mode, E2E_P1_ID_ALT);
	frame(&m, 7, 3, &f);
	assert_int_equal(supervise_frame(&m, &f, 10000), SUPERVISE_OK);
	assert_true((f.data[0] >> 4) == 3);
	/* counter 15 is never sent in profile 1: with a correct CRC over it
	 * (alternating data ID: the high byte for an odd counter, then bytes
	 * 0..6) it is a counter fault, not a CRC one */
	{
		const uint8_t id_hi = 0x12;
		uint8_t reg;

		frame(&m, 7, 4, &f);
		f.data[0] = (uint8_t)((f.data[0] & 0x0Fu) | 0xF0u);
		reg = e2e_crc8_j1850_update(0x00, &id_hi, 1);
		f.data[7] = e2e_crc8_j1850_update(reg, f.data, 7);
		assert_int_equal(supervise_frame(&m, &f, 20000), SUPERVISE_COUNTER_WRONG);
		f.data[7] ^= 1u;
		assert_int_equal(supervise_frame(&m, &f, 30000), SUPERVISE_CRC);
	}
	/* a layout that does not fit the message is refused at init */
	cm.crc_offset_bits = 64;
	assert_int_equal(supervise_init(&m, &cm, 0x200, false, false, 8, TIMEOUT_US, 3), -EINVAL);
	message(&cm, E2E_PROFILE_5);
	assert_int_equal(supervise_init(&m, &cm, 0x200, false, false, 2, TIMEOUT_US, 3), -EINVAL);
	message(&cm, E2E_PROFILE_TOYOTA);
	assert_int_equal(supervise_init(&m, &cm, 0x200, true, false, 8, TIMEOUT_US, 3), -EINVAL);
	message(&cm, E2E_PROFILE_NONE);
	assert_int_equal(supervise_init(&m, &cm, 0x200, false, false, 8, 0, 3), -EINVAL);
}

static void test_timeout_and_recovery(void **state)
{
	struct config_message cm;
	struct supervise_msg m;
	struct canframe f;
	unsigned ctr = 0;
	int64_t t = 500000;
	int i;

	(void)state;
	message(&cm, E2E_PROFILE_2);
	assert_int_equal(supervise_init(&m, &cm, 0x101, false, false, 8, TIMEOUT_US, 3), 0);
	assert_true(supervise_deadline(&m) == INT64_MAX); /* nothing yet: nothing to time out */
	assert_false(supervise_poll(&m, t));
	assert_int_equal(m.n.timeouts, 0);
	for (i = 0; i < 5; i++) {
		frame(&m, 1, ctr++, &f);
		t += 10000;
		supervise_frame(&m, &f, t);
	}
	assert_true(supervise_deadline(&m) == t + TIMEOUT_US);
	assert_true(supervise_poll(&m, t + TIMEOUT_US - 1));
	assert_true(supervise_healthy(&m, t + TIMEOUT_US - 1));
	assert_false(supervise_poll(&m, t + TIMEOUT_US));
	assert_false(supervise_healthy(&m, t + TIMEOUT_US));
	assert_false(supervise_poll(&m, t + 2 * TIMEOUT_US));
	assert_int_equal(m.n.timeouts, 1); /* one transition, counted once */
	assert_true(supervise_deadline(&m) == INT64_MAX);
	/* back, with the counter far on (the sequence restarts after a timeout) */
	t += 200000;
	ctr += 7;
	for (i = 0; i < 3; i++) {
		frame(&m, 2, ctr++ % 16u, &f);
		t += 10000;
		assert_int_equal(supervise_frame(&m, &f, t), SUPERVISE_OK);
		assert_true(supervise_healthy(&m, t) == (i == 2)); /* RecoveryFrames=3 */
	}
	assert_int_equal(m.n.counter_wrong, 0);
	assert_string_equal(supervise_verdict_name(SUPERVISE_CRC), "bad CRC");
	{
		char buf[256];

		assert_true(supervise_counters_format(&m.n, buf, sizeof(buf)) > 0);
		assert_non_null(strstr(buf, "timeouts=1"));
		assert_non_null(strstr(buf, "accepted=8"));
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_profiles),
		cmocka_unit_test(test_profile1_counter_15_and_layout),
		cmocka_unit_test(test_timeout_and_recovery),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
