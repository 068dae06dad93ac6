/* Tests of end-to-end protection: CRC known answers, profiles 1/2/5, Toyota's checksum, the alive-counter supervisor,
 * and with a SHARED_DIR argument the real VW MQB vectors and the real RAV4 log.
 * Usage: test_e2e [SHARED_DIR] */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gripd/candump.h"
#include "gripd/e2e.h"

static const char *shared_dir;

static const uint8_t check_input[] = "123456789";
#define CHECK_LEN 9u

/* The AUTOSAR CRC library's table of check values (SWS CRC Library,
 * 8-bit SAE J1850, 8-bit 0x2F and 16-bit CCITT-FALSE), plus "123456789". */
struct kat {
	const char *hex;
	uint8_t j1850, h2f;
	uint16_t ccitt;
};

static const struct kat kats[] = {
	{ "00000000", 0x59, 0x12, 0x84C0 },
	{ "F20183", 0x37, 0xC2, 0xD374 },
	{ "0FAA0055", 0x79, 0xC6, 0x2023 },
	{ "00FF5511", 0xB8, 0x77, 0xB8F9 },
	{ "332255AABBCCDDEEFF", 0xCB, 0x11, 0xF53F },
	{ "926B55", 0x8C, 0x33, 0x0745 },
	{ "FFFFFFFF", 0x74, 0x6C, 0x1D0F },
};

static size_t unhex(const char *s, uint8_t *out)
{
	size_t n = 0;
	unsigned v;

	while (s[0] && s[1] && sscanf(s, "%2x", &v) == 1) {
		out[n++] = (uint8_t)v;
		s += 2;
	}
	return n;
}

static void test_crc_known_answers(void **state)
{
	uint8_t buf[16];
	size_t i, n;

	(void)state;
	assert_int_equal(e2e_crc8_sae_j1850(check_input, CHECK_LEN), 0x4B);
	assert_int_equal(e2e_crc8_sae_j1850_zero(check_input, CHECK_LEN), 0x37);
	assert_int_equal(e2e_crc8h2f(check_input, CHECK_LEN), 0xDF);
	assert_int_equal(e2e_crc16_ccitt_false(check_input, CHECK_LEN), 0x29B1);
	for (i = 0; i < sizeof(kats) / sizeof(kats[0]); i++) {
		n = unhex(kats[i].hex, buf);
		assert_int_equal(e2e_crc8_sae_j1850(buf, n), kats[i].j1850);
		assert_int_equal(e2e_crc8h2f(buf, n), kats[i].h2f);
		assert_int_equal(e2e_crc16_ccitt_false(buf, n), kats[i].ccitt);
	}
	/* Chaining the raw register over pieces equals one pass. */
	assert_int_equal((uint8_t)(e2e_crc8h2f_update(e2e_crc8h2f_update(0xFF, check_input, 4),
						      check_input + 4, 5) ^ 0xFF), 0xDF);
	assert_int_equal(e2e_crc16_ccitt_update(e2e_crc16_ccitt_update(0xFFFF, check_input, 2),
						check_input + 2, 7), 0x29B1);
	assert_int_equal(e2e_crc8_sae_j1850(NULL, 0), 0x00);
}

/* The table-driven updates against the bitwise ones: every register with
 * every byte (all 256 x 256 for CRC8; all 65536 registers x 256 bytes for
 * CRC16), and multi-byte runs from a fixed generator. */
static void test_crc_tables_match_bitwise(void **state)
{
	uint8_t buf[64];
	unsigned reg, byte, i, k, n;
	uint32_t x = 12345u;

	(void)state;
	for (reg = 0; reg < 256u; reg++)
		for (byte = 0; byte < 256u; byte++) {
			uint8_t b = (uint8_t)byte;

			assert_int_equal(e2e_crc8_j1850_update((uint8_t)reg, &b, 1),
					 e2e_crc8_update_bitwise((uint8_t)reg, 0x1Du, &b, 1));
			assert_int_equal(e2e_crc8h2f_update((uint8_t)reg, &b, 1),
					 e2e_crc8_update_bitwise((uint8_t)reg, 0x2Fu, &b, 1));
		}
	for (reg = 0; reg < 65536u; reg++)
		for (byte = 0; byte < 256u; byte++) {
			uint8_t b = (uint8_t)byte;

			if (e2e_crc16_ccitt_update((uint16_t)reg, &b, 1) !=
			    e2e_crc16_ccitt_update_bitwise((uint16_t)reg, &b, 1))
				fail_msg("CRC16 table: register 0x%04X byte 0x%02X", reg, byte);
		}
	for (k = 0; k < 1000u; k++) {
		x = x * 1103515245u + 12345u;
		n = (x >> 16) % (sizeof(buf) + 1u);
		for (i = 0; i < n; i++) {
			x = x * 1103515245u + 12345u;
			buf[i] = (uint8_t)(x >> 16);
		}
		assert_int_equal(e2e_crc8_j1850_update((uint8_t)k, buf, n),
				 e2e_crc8_update_bitwise((uint8_t)k, 0x1Du, buf, n));
		assert_int_equal(e2e_crc8h2f_update((uint8_t)k, buf, n),
				 e2e_crc8_update_bitwise((uint8_t)k, 0x2Fu, buf, n));
		assert_int_equal(e2e_crc16_ccitt_update((uint16_t)(k * 77u), buf, n),
				 e2e_crc16_ccitt_update_bitwise((uint16_t)(k * 77u), buf, n));
	}
}

/* Flip every bit of a protected frame: the check must fail each time. */
typedef enum e2e_status (*check_fn)(const void *cfg, const uint8_t *d, size_t n);

static enum e2e_status chk_p1(const void *c, const uint8_t *d, size_t n)
{
	return e2e_p1_check(c, d, n, NULL);
}
static enum e2e_status chk_p2(const void *c, const uint8_t *d, size_t n)
{
	return e2e_p2_check(c, d, n, NULL);
}
static enum e2e_status chk_p5(const void *c, const uint8_t *d, size_t n)
{
	return e2e_p5_check(c, d, n, NULL);
}

static unsigned flips_failing(check_fn fn, const void *cfg, const uint8_t *d, size_t n)
{
	uint8_t f[64];
	unsigned bit, failing = 0;

	for (bit = 0; bit < 8u * n; bit++) {
		memcpy(f, d, n);
		f[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
		if (fn(cfg, f, n) != E2E_OK)
			failing++;
	}
	return failing;
}

static void test_p1(void **state)
{
	struct e2e_p1_config cfg = { .data_id = 0x1234, .id_mode = E2E_P1_ID_BOTH, .len = 8,
				     .crc_offset_bits = 0, .counter_offset_bits = 8 };
	uint8_t d[8] = { 0, 0, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66 }, ref[10];
	uint8_t counter = 99;
	enum e2e_p1_id_mode m;
	int c;

	(void)state;
	assert_int_equal(e2e_p1_protect(&cfg, d, sizeof(d), 5), 0);
	assert_int_equal(d[1] & 0x0F, 5);
	/* The CRC as can.md defines it: J1850 from 0x00, no xorout, over id low,
	 * id high, then the payload without the CRC byte. */
	ref[0] = 0x34;
	ref[1] = 0x12;
	memcpy(ref + 2, d + 1, 7);
	assert_int_equal(d[0], e2e_crc8_sae_j1850_zero(ref, 9));
	assert_int_equal(e2e_p1_check(&cfg, d, sizeof(d), &counter), E2E_OK);
	assert_int_equal(counter, 5);
	assert_int_equal(flips_failing(chk_p1, &cfg, d, sizeof(d)), 64);
	assert_int_equal(e2e_p1_check(&cfg, d, 7, NULL), E2E_WRONG_LENGTH);
	cfg.data_id = 0x1235; /* a frame of another message */
	assert_int_equal(e2e_p1_check(&cfg, d, sizeof(d), NULL), E2E_WRONG_CRC);
	cfg.data_id = 0x1234;

	/* Counter 15 is never sent: protect refuses it, check reports it. */
	assert_int_equal(e2e_p1_protect(&cfg, d, sizeof(d), 15), -EINVAL);
	d[1] |= 0x0F;
	ref[2] = d[1];
	d[0] = e2e_crc8_sae_j1850_zero(ref, 9);
	assert_int_equal(e2e_p1_check(&cfg, d, sizeof(d), NULL), E2E_BAD_COUNTER);

	/* ALT: the low id byte for even counters, the high one for odd. */
	cfg.id_mode = E2E_P1_ID_ALT;
	for (c = 0; c < 2; c++) {
		assert_int_equal(e2e_p1_protect(&cfg, d, sizeof(d), (uint8_t)c), 0);
		ref[0] = c ? 0x12 : 0x34;
		memcpy(ref + 1, d + 1, 7);
		assert_int_equal(d[0], e2e_crc8_sae_j1850_zero(ref, 8));
	}
	/* NIBBLE: id low byte then 0x00; the high byte's low nibble (2) is sent
	 * in the high nibble of byte 1. */
	cfg.id_mode = E2E_P1_ID_NIBBLE;
	cfg.id_nibble_offset_bits = 12;
	assert_int_equal(e2e_p1_protect(&cfg, d, sizeof(d), 3), 0);
	assert_int_equal(d[1], 0x23);
	ref[0] = 0x34;
	ref[1] = 0x00;
	memcpy(ref + 2, d + 1, 7);
	assert_int_equal(d[0], e2e_crc8_sae_j1850_zero(ref, 9));
	assert_int_equal(e2e_p1_check(&cfg, d, sizeof(d), NULL), E2E_OK);
	cfg.data_id = 0x1334;
	assert_int_equal(e2e_p1_check(&cfg, d, sizeof(d), NULL), E2E_WRONG_CRC);
	cfg.data_id = 0x1234;

	/* CRC not in byte 0: the bytes on both sides of it are covered. */
	cfg.id_mode = E2E_P1_ID_BOTH;
	cfg.crc_offset_bits = 56;
	cfg.counter_offset_bits = 4;
	assert_int_equal(e2e_p1_protect(&cfg, d, sizeof(d), 14), 0);
	assert_int_equal(d[0] >> 4, 14);
	ref[0] = 0x34;
	ref[1] = 0x12;
	memcpy(ref + 2, d, 7);
	assert_int_equal(d[7], e2e_crc8_sae_j1850_zero(ref, 9));
	assert_int_equal(flips_failing(chk_p1, &cfg, d, sizeof(d)), 64);

	/* Invalid layouts. */
	for (m = E2E_P1_ID_BOTH; m < E2E_P1_ID_X_MAX; m++) {
		cfg.id_mode = m;
		assert_int_equal(e2e_p1_validate(&cfg), 0);
	}
	cfg.counter_offset_bits = 60; /* in the CRC byte */
	assert_int_equal(e2e_p1_validate(&cfg), -EINVAL);
	assert_int_equal(e2e_p1_check(&cfg, d, sizeof(d), NULL), E2E_STATUS_INVALID);
	cfg.counter_offset_bits = 4;
	cfg.crc_offset_bits = 4;
	assert_int_equal(e2e_p1_validate(&cfg), -EINVAL);
	cfg.crc_offset_bits = 64;
	assert_int_equal(e2e_p1_validate(&cfg), -EINVAL);
	cfg.crc_offset_bits = 0;
	cfg.len = 0;
	assert_int_equal(e2e_p1_validate(&cfg), -EINVAL);
}

static void test_p2(void **state)
{
	struct e2e_p2_config cfg;
	uint8_t d[8] = { 0, 0xA0, 1, 2, 3, 4, 5, 6 }, ref[8], counter = 99;
	int c;

	(void)state;
	e2e_p2_config_single(&cfg, 0x86, 8);
	for (c = 0; c < 16; c++)
		cfg.data_ids[c] = (uint8_t)(0x40 + c);
	for (c = 0; c < 16; c++) {
		assert_int_equal(e2e_p2_protect(&cfg, d, sizeof(d), (uint8_t)c), 0);
		assert_int_equal(d[1], 0xA0 | c); /* the high nibble is left alone */
		memcpy(ref, d + 1, 7);
		ref[7] = (uint8_t)(0x40 + c);
		assert_int_equal(d[0], e2e_crc8h2f(ref, 8));
		assert_int_equal(e2e_p2_check(&cfg, d, sizeof(d), &counter), E2E_OK);
		assert_int_equal(counter, c);
		assert_int_equal(flips_failing(chk_p2, &cfg, d, sizeof(d)), 64);
	}
	assert_int_equal(e2e_p2_protect(&cfg, d, sizeof(d), 16), -EINVAL);
	assert_int_equal(e2e_p2_check(&cfg, d, 6, NULL), E2E_WRONG_LENGTH);
	cfg.data_ids[15] ^= 1;
	assert_int_equal(e2e_p2_check(&cfg, d, sizeof(d), NULL), E2E_WRONG_CRC);
	cfg.len = 1;
	assert_int_equal(e2e_p2_validate(&cfg), -EINVAL);
	assert_int_equal(e2e_p2_check(&cfg, d, 1, NULL), E2E_STATUS_INVALID);
}

static void test_p5(void **state)
{
	struct e2e_p5_config cfg = { .data_id = 0xBEEF, .len = 16, .offset_bits = 0 };
	uint8_t d[16], ref[16], counter = 0;
	uint16_t crc;
	unsigned k;

	(void)state;
	for (k = 0; k < sizeof(d); k++)
		d[k] = (uint8_t)(k * 37u);
	assert_int_equal(e2e_p5_protect(&cfg, d, sizeof(d), 200), 0);
	assert_int_equal(d[2], 200);
	/* CCITT-FALSE over bytes 2..15, then id low, id high; little-endian. */
	memcpy(ref, d + 2, 14);
	ref[14] = 0xEF;
	ref[15] = 0xBE;
	crc = e2e_crc16_ccitt_false(ref, 16);
	assert_int_equal(d[0], crc & 0xFF);
	assert_int_equal(d[1], crc >> 8);
	assert_int_equal(e2e_p5_check(&cfg, d, sizeof(d), &counter), E2E_OK);
	assert_int_equal(counter, 200);
	assert_int_equal(flips_failing(chk_p5, &cfg, d, sizeof(d)), 128);
	assert_int_equal(e2e_p5_check(&cfg, d, 8, NULL), E2E_WRONG_LENGTH);

	/* CRC at byte 4: bytes 0..3 and 6.. are covered, counter at byte 6. */
	cfg.offset_bits = 32;
	assert_int_equal(e2e_p5_protect(&cfg, d, sizeof(d), 7), 0);
	assert_int_equal(d[6], 7);
	memcpy(ref, d, 4);
	memcpy(ref + 4, d + 6, 10);
	ref[14] = 0xEF;
	ref[15] = 0xBE;
	crc = e2e_crc16_ccitt_false(ref, 16);
	assert_int_equal(d[4] | d[5] << 8, crc);
	assert_int_equal(flips_failing(chk_p5, &cfg, d, sizeof(d)), 128);
	cfg.offset_bits = 8 * 14;
	assert_int_equal(e2e_p5_validate(&cfg), -EINVAL);
	cfg.offset_bits = 3;
	assert_int_equal(e2e_p5_validate(&cfg), -EINVAL);
}

static void test_toyota(void **state)
{
	/* A KINEMATICS frame and a STEER_ANGLE_SENSOR frame of the RAV4 log. */
	uint8_t k[8] = { 0x02, 0x00, 0x10, 0x00, 0xC0, 0x00, 0x00, 0 };
	static const uint8_t s[8] = { 0x00, 0x00, 0x10, 0x00, 0xC0, 0x00, 0x00, 0xFD };

	(void)state;
	/* 8 + 0x25 + 0 + 0x10 + 0xC0 = 0xFD */
	assert_int_equal(e2e_toyota_checksum(0x025, s, 8), 0xFD);
	assert_int_equal(e2e_toyota_check(0x025, s, 8), E2E_OK);
	assert_int_equal(e2e_toyota_check(0x024, s, 8), E2E_WRONG_CRC);
	assert_int_equal(e2e_toyota_protect(0x024, k, 8), 0);
	assert_int_equal(k[7], (8 + 0x24 + 0x02 + 0x10 + 0xC0) & 0xFF);
	assert_int_equal(e2e_toyota_checksum(0x3B7, k, 1), (1 + 0xB7 + 3) & 0xFF);
	assert_int_equal(e2e_toyota_check(0x025, s, 0), E2E_WRONG_LENGTH);
	assert_int_equal(e2e_toyota_check(0x025, s, 9), E2E_WRONG_LENGTH);
	assert_int_equal(e2e_toyota_check(0x800, s, 8), E2E_STATUS_INVALID);
	assert_int_equal(e2e_toyota_protect(0x800, k, 8), -EINVAL);
}

struct step {
	uint16_t counter;
	enum e2e_alive_status want;
	uint16_t lost;
};

static void run_steps(struct e2e_alive *a, const struct step *st, size_t n)
{
	size_t i;

	for (i = 0; i < n; i++) {
		uint16_t lost = 999;
		enum e2e_alive_status s = e2e_alive_update(a, st[i].counter, &lost);

		if (s != st[i].want || lost != st[i].lost) {
			print_message("step %zu: counter %u: got %s lost %u, want %s lost %u\n", i,
				      st[i].counter, e2e_alive_status_name(s), lost,
				      e2e_alive_status_name(st[i].want), st[i].lost);
			fail();
		}
	}
}

static void test_alive_sequence(void **state)
{
	const struct e2e_alive_config cfg = { .modulus = 16, .max_delta = 2, .recover_frames = 2 };
	static const struct step st[] = {
		{ 0, E2E_ALIVE_FIRST, 0 },
		{ 1, E2E_ALIVE_RECOVERING, 0 },
		{ 2, E2E_ALIVE_RECOVERING, 0 },
		{ 3, E2E_ALIVE_OK, 0 },
		{ 5, E2E_ALIVE_SKIPPED, 1 },
		{ 5, E2E_ALIVE_REPEATED, 0 },
		{ 6, E2E_ALIVE_RECOVERING, 0 },
		{ 8, E2E_ALIVE_RECOVERING, 1 },
		{ 9, E2E_ALIVE_OK, 0 },
		{ 13, E2E_ALIVE_WRONG_SEQUENCE, 3 },
		{ 14, E2E_ALIVE_RECOVERING, 0 },
		{ 15, E2E_ALIVE_RECOVERING, 0 },
		{ 0, E2E_ALIVE_OK, 0 },  /* wraps */
		{ 16, E2E_ALIVE_BAD_COUNTER, 0 },
		{ 1, E2E_ALIVE_RECOVERING, 0 }, /* judged against 0, the last good one */
		{ 2, E2E_ALIVE_RECOVERING, 0 },
		{ 4, E2E_ALIVE_SKIPPED, 1 },
		{ 3, E2E_ALIVE_WRONG_SEQUENCE, 14 }, /* going back is a big step forward */
	};
	struct e2e_alive a;

	(void)state;
	assert_int_equal(e2e_alive_init(&a, &cfg), 0);
	run_steps(&a, st, sizeof(st) / sizeof(st[0]));
	assert_true(a.n_frames == 18);
	assert_true(a.n_ok == 3 && a.n_skipped == 2 && a.n_first == 1 && a.n_repeated == 1);
	assert_true(a.n_wrong_sequence == 2 && a.n_bad_counter == 1 && a.n_recovering == 8);
	assert_true(a.n_lost == 3); /* frames lost within max_delta: 4, 7 and 3 */

	e2e_alive_reset(&a);
	assert_int_equal(e2e_alive_update(&a, 9, NULL), E2E_ALIVE_FIRST);
	assert_false(e2e_alive_usable(E2E_ALIVE_FIRST));
	assert_false(e2e_alive_usable(E2E_ALIVE_RECOVERING));
	assert_false(e2e_alive_usable(E2E_ALIVE_REPEATED));
	assert_true(e2e_alive_usable(E2E_ALIVE_SKIPPED));
	assert_true(e2e_alive_usable(E2E_ALIVE_OK));
}

static void test_alive_profiles(void **state)
{
	/* Profile 1 counts 0..14, profile 5 0..255; recover at once. */
	const struct e2e_alive_config p1 = { .modulus = E2E_P1_COUNTER_MOD, .max_delta = 1 };
	const struct e2e_alive_config p5 = { .modulus = E2E_P5_COUNTER_MOD, .max_delta = 3 };
	const struct e2e_alive_config bad[] = {
		{ .modulus = 1, .max_delta = 1 },
		{ .modulus = 257, .max_delta = 1 },
		{ .modulus = 16, .max_delta = 0 },
		{ .modulus = 16, .max_delta = 16 },
	};
	static const struct step s1[] = {
		{ 13, E2E_ALIVE_FIRST, 0 }, { 14, E2E_ALIVE_OK, 0 }, { 0, E2E_ALIVE_OK, 0 },
		{ 15, E2E_ALIVE_BAD_COUNTER, 0 }, { 2, E2E_ALIVE_WRONG_SEQUENCE, 1 },
		{ 3, E2E_ALIVE_OK, 0 },
	};
	static const struct step s5[] = {
		{ 254, E2E_ALIVE_FIRST, 0 }, { 255, E2E_ALIVE_OK, 0 }, { 2, E2E_ALIVE_SKIPPED, 2 },
		{ 6, E2E_ALIVE_WRONG_SEQUENCE, 3 }, { 7, E2E_ALIVE_OK, 0 },
	};
	struct e2e_alive a;
	size_t i;

	(void)state;
	assert_int_equal(e2e_alive_init(&a, &p1), 0);
	run_steps(&a, s1, sizeof(s1) / sizeof(s1[0]));
	assert_int_equal(e2e_alive_init(&a, &p5), 0);
	run_steps(&a, s5, sizeof(s5) / sizeof(s5[0]));
	for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++)
		assert_int_equal(e2e_alive_init(&a, &bad[i]), -EINVAL);
}

/* A sender that drops up to max_delta-1 frames in a row: never a wrong
 * sequence, and the supervisor's lost count equals the drops. */
static void test_alive_random_drops(void **state)
{
	const struct e2e_alive_config cfg = { .modulus = 16, .max_delta = 4, .recover_frames = 3 };
	unsigned seed = (unsigned)time(NULL);
	struct e2e_alive a;
	uint64_t dropped = 0, usable = 0, sent = 0;
	unsigned counter = 0;
	int i;

	(void)state;
	print_message("seed %u\n", seed);
	srand(seed);
	assert_int_equal(e2e_alive_init(&a, &cfg), 0);
	for (i = 0; i < 100000; i++) {
		unsigned drop = (rand() % 4 == 0) ? (unsigned)(rand() % 4) : 0u;
		enum e2e_alive_status s;

		counter = (counter + 1u + drop) % 16u;
		if (i > 0)
			dropped += drop;
		s = e2e_alive_update(&a, (uint16_t)counter, NULL);
		sent++;
		if (i == 0)
			assert_int_equal(s, E2E_ALIVE_FIRST);
		else if (i <= 3)
			assert_int_equal(s, E2E_ALIVE_RECOVERING);
		else if (!e2e_alive_usable(s))
			fail_msg("seed %u frame %d: %s", seed, i, e2e_alive_status_name(s));
		usable += e2e_alive_usable(s);
	}
	assert_true(a.n_lost == dropped);
	assert_true(a.n_wrong_sequence == 0 && a.n_repeated == 0);
	assert_true(usable == sent - 4);
}

static void test_dispatch(void **state)
{
	struct e2e_protection p;
	uint8_t d[8] = { 0, 0, 1, 2, 3, 4, 5, 6 }, counter = 99;
	int k;

	(void)state;
	for (k = 0; k < E2E_PROFILE_X_MAX; k++)
		assert_int_equal(e2e_profile_from_name(e2e_profile_name((enum e2e_profile)k)), k);
	assert_int_equal(e2e_profile_from_name("p2"), E2E_PROFILE_INVALID);
	assert_int_equal(e2e_profile_from_name("Profile2"), E2E_PROFILE_2); /* E2E= in any case */
	assert_string_equal(e2e_profile_name(E2E_PROFILE_1), "profile1");
	assert_string_equal(e2e_profile_name(E2E_PROFILE_INVALID), "(invalid)");
	assert_int_equal(e2e_profile_counter_modulus(E2E_PROFILE_1), 15);
	assert_int_equal(e2e_profile_counter_modulus(E2E_PROFILE_2), 16);
	assert_int_equal(e2e_profile_counter_modulus(E2E_PROFILE_5), 256);
	assert_int_equal(e2e_profile_counter_modulus(E2E_PROFILE_TOYOTA), 0);

	memset(&p, 0, sizeof(p));
	p.profile = E2E_PROFILE_2;
	e2e_p2_config_single(&p.p2, 0xAA, 8);
	assert_int_equal(e2e_protection_validate(&p), 0);
	assert_int_equal(e2e_protect(&p, 0x101, d, 8, 9), 0);
	assert_int_equal(e2e_check(&p, 0x101, d, 8, &counter), E2E_OK);
	assert_int_equal(counter, 9);
	assert_int_equal(e2e_p2_check(&p.p2, d, 8, NULL), E2E_OK);
	d[5] ^= 0x10;
	assert_int_equal(e2e_check(&p, 0x101, d, 8, NULL), E2E_WRONG_CRC);

	p.profile = E2E_PROFILE_TOYOTA;
	assert_int_equal(e2e_protect(&p, 0x025, d, 8, 0), 0);
	assert_int_equal(e2e_check(&p, 0x025, d, 8, NULL), E2E_OK);
	assert_int_equal(e2e_check(&p, 0x026, d, 8, NULL), E2E_WRONG_CRC);
	assert_int_equal(e2e_check(&p, 0x12345, d, 8, NULL), E2E_STATUS_INVALID);

	p.profile = E2E_PROFILE_NONE;
	assert_int_equal(e2e_check(&p, 0x025, d, 3, NULL), E2E_OK);
	p.profile = E2E_PROFILE_5;
	p.p5 = (struct e2e_p5_config){ .data_id = 7, .len = 2 };
	assert_int_equal(e2e_protection_validate(&p), -EINVAL);
	assert_int_equal(e2e_check(&p, 0, d, 2, NULL), E2E_STATUS_INVALID);
	p.profile = E2E_PROFILE_INVALID;
	assert_int_equal(e2e_protection_validate(&p), -EINVAL);
	assert_int_equal(e2e_protect(&p, 0, d, 8, 0), -EINVAL);
}

/* ---- real data */

struct vw_message {
	const char *name;
	uint16_t id;
	uint8_t data_ids[16];
	unsigned frames;
	unsigned counters_seen; /* bit mask */
};

static void test_vw_mqb_vectors(void **state)
{
	/* Data ids: README.md of the shared data for LWI_01, ESP_02, ESP_05 and
	 * ESP_10. ESP_21's per-counter table and the single ids of LH_EPS_03 and
	 * Airbag_01 were derived from these same vectors (for each frame, the
	 * one byte that completes its CRC; the same byte for all 16 counters of
	 * LH_EPS_03 and of Airbag_01). */
#define ALL16(x) { x, x, x, x, x, x, x, x, x, x, x, x, x, x, x, x }
	struct vw_message msgs[] = {
		{ "LWI_01", 0x086, ALL16(0x86), 0, 0 },
		{ "ESP_02", 0x101, ALL16(0xAA), 0, 0 },
		{ "ESP_05", 0x106, ALL16(0x07), 0, 0 },
		{ "ESP_10", 0x116, ALL16(0xAC), 0, 0 },
		{ "ESP_21", 0x0FD, { 0xB4, 0xEF, 0xF8, 0x49, 0x1E, 0xE5, 0xC2, 0xC0, 0x97, 0x19, 0x3C,
				     0xC9, 0xF1, 0x98, 0xD6, 0x61 }, 0, 0 },
		{ "LH_EPS_03", 0x09F, ALL16(0xF5), 0, 0 },
		{ "Airbag_01", 0x040, ALL16(0x40), 0, 0 },
	};
#undef ALL16
	char path[1024], line[256];
	unsigned frames = 0, flips = 0, flips_failed = 0;
	FILE *fp;
	size_t m;

	(void)state;
	if (!shared_dir)
		skip();
	snprintf(path, sizeof(path), "%s/data/vw_mqb/vw_mqb_crc_test_vectors.txt", shared_dir);
	fp = fopen(path, "r");
	if (!fp)
		print_message("cannot open %s\n", path);
	assert_non_null(fp);
	while (fgets(line, sizeof(line), fp)) {
		char name[32], hex[32], ok[8];
		unsigned id, ctr;
		uint8_t d[8], counter = 99;
		struct e2e_p2_config cfg;
		struct vw_message *msg = NULL;

		if (line[0] == '#' || line[0] == '\n')
			continue;
		assert_int_equal(sscanf(line, "%31s 0x%x ctr=%u %31s crc_ok=%7s", name, &id, &ctr, hex, ok), 5);
		assert_string_equal(ok, "True");
		assert_int_equal(unhex(hex, d), 8);
		for (m = 0; m < sizeof(msgs) / sizeof(msgs[0]); m++)
			if (strcmp(msgs[m].name, name) == 0)
				msg = &msgs[m];
		if (!msg)
			fail_msg("%s: unknown message %s", path, name);
		assert_int_equal(msg->id, id);
		memcpy(cfg.data_ids, msg->data_ids, 16);
		cfg.len = 8;
		if (e2e_p2_check(&cfg, d, 8, &counter) != E2E_OK)
			fail_msg("%s: %s counter %u: %s fails its CRC", path, name, ctr, hex);
		assert_int_equal(counter, ctr);
		msg->frames++;
		msg->counters_seen |= 1u << ctr;
		frames++;
		flips += 64;
		flips_failed += flips_failing(chk_p2, &cfg, d, 8);
		/* protect() reproduces the frame from its payload. */
		{
			uint8_t e[8];

			memcpy(e, d, 8);
			e[0] ^= 0x5A;
			assert_int_equal(e2e_p2_protect(&cfg, e, 8, counter), 0);
			assert_memory_equal(e, d, 8);
		}
	}
	fclose(fp);
	print_message("VW MQB: %u real frames pass profile 2; %u of %u single-bit flips fail it\n",
		      frames, flips_failed, flips);
	for (m = 0; m < sizeof(msgs) / sizeof(msgs[0]); m++) {
		assert_int_equal(msgs[m].frames, 16);
		assert_int_equal(msgs[m].counters_seen, 0xFFFF);
	}
	assert_int_equal(frames, 112);
	assert_int_equal(flips_failed, flips);
}

static void test_rav4_toyota_checksum(void **state)
{
	char path[1024];
	struct candump_reader r;
	struct candump_line l;
	struct canframe *f = &l.frame;
	struct diag e;
	unsigned n024 = 0, n025 = 0, flips = 0, flips_failed = 0, bit;
	FILE *fp;
	int k;

	(void)state;
	if (!shared_dir)
		skip();
	snprintf(path, sizeof(path), "%s/data/toyota_rav4_2017/comma2k19_rav4_2018-08-02_seg40_can0.log",
		 shared_dir);
	fp = fopen(path, "r");
	if (!fp)
		print_message("cannot open %s\n", path);
	assert_non_null(fp);
	candump_reader_init(&r, fp, path);
	while ((k = candump_read_frame(&r, &l, &e)) == 1) {
		if (f->id != 0x024 && f->id != 0x025)
			continue;
		if (e2e_toyota_check((uint16_t)f->id, f->data, f->len) != E2E_OK)
			fail_msg("%s:%llu: 0x%03X fails Toyota's checksum", path,
				 (unsigned long long)r.line, f->id);
		if (f->id == 0x024)
			n024++;
		else
			n025++;
		for (bit = 0; bit < 8u * f->len; bit++) {
			f->data[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
			flips++;
			flips_failed += e2e_toyota_check((uint16_t)f->id, f->data, f->len) != E2E_OK;
			f->data[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
		}
	}
	if (k < 0)
		fail_msg("%s:%llu:%u: %s", path, (unsigned long long)e.line, e.column, e.msg);
	fclose(fp);
	print_message("RAV4: Toyota's checksum passes on %u KINEMATICS and %u STEER_ANGLE_SENSOR frames; "
		      "%u of %u single-bit flips fail it\n", n024, n025, flips_failed, flips);
	assert_true(n024 > 4000 && n025 > 4000);
	assert_int_equal(flips_failed, flips);
}

int main(int argc, char **argv)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_crc_known_answers),
		cmocka_unit_test(test_crc_tables_match_bitwise),
		cmocka_unit_test(test_p1),
		cmocka_unit_test(test_p2),
		cmocka_unit_test(test_p5),
		cmocka_unit_test(test_toyota),
		cmocka_unit_test(test_alive_sequence),
		cmocka_unit_test(test_alive_profiles),
		cmocka_unit_test(test_alive_random_drops),
		cmocka_unit_test(test_dispatch),
		cmocka_unit_test(test_vw_mqb_vectors),
		cmocka_unit_test(test_rav4_toyota_checksum),
	};

	if (argc > 1)
		shared_dir = argv[1];
	return cmocka_run_group_tests(tests, NULL, NULL);
}
