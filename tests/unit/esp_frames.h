/* Synthetic ESP frames per dbc/gripd.dbc, encoded with the codec and protected with E2E profile 2 (shared by the service tests). */
#ifndef GRIPD_TEST_ESP_FRAMES_H
#define GRIPD_TEST_ESP_FRAMES_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/canframe.h"
#include "gripd/codec.h"
#include "gripd/dbc.h"
#include "gripd/e2e.h"

/* The test's parsed gripd.dbc (defined by the including test). */
static struct dbc db;

/* The simulated ESP: what its frames say, and their alive counters. */
struct esp {
	double ws_kmh[4];           /* FL FR RL RR */
	double yaw_dps, ay, ax;
	double swa_deg, brake_bar;
	uint8_t ctr_ws, ctr_dyn, ctr_str;
	int64_t t_us;               /* start of the current cycle */
};

static inline void steady_turn(struct esp *e)
{
	/* 20 m/s on a gentle left curve (about 150 m radius): consistent
	 * enough for the filter, and every estimate non-zero. */
	e->ws_kmh[0] = 71.4;
	e->ws_kmh[1] = 72.6;
	e->ws_kmh[2] = 71.5;
	e->ws_kmh[3] = 72.5;
	e->yaw_dps = 7.6;
	e->ay = 2.65;
	e->ax = 0.0;
	e->swa_deg = 35.0;
	e->brake_bar = 0.0;
}

static inline const struct dbc_message *msg(const char *name)
{
	const struct dbc_message *m = dbc_find_message_by_name(&db, name);

	assert_non_null(m);
	return m;
}

static inline void put(const struct dbc_message *m, const char *sig, double v, uint8_t *data)
{
	const struct dbc_signal *s = dbc_find_signal(&db, m, sig);

	assert_non_null(s);
	assert_true(codec_encode(&db, s, v, data, m->length) >= 0);
}

static inline void put_raw(const struct dbc_message *m, const char *sig, uint64_t raw, uint8_t *data)
{
	const struct dbc_signal *s = dbc_find_signal(&db, m, sig);

	assert_non_null(s);
	assert_int_equal(codec_put_bits(s, raw, data, m->length), 0);
}

static inline void frame_init(struct canframe *f, const struct dbc_message *m, int64_t t_us)
{
	memset(f, 0, sizeof(*f));
	f->time_us = (uint64_t)t_us;
	f->id = m->id;
	f->len = m->length;
}

static inline void protect(struct canframe *f, uint8_t *ctr)
{
	struct e2e_p2_config p;

	e2e_p2_config_single(&p, (uint8_t)(f->id & 0xFFu), f->len);
	assert_int_equal(e2e_p2_protect(&p, f->data, f->len, *ctr), 0);
	*ctr = (uint8_t)((*ctr + 1u) & 0x0Fu);
}

static inline void make_ws(struct esp *e, struct canframe *f)
{
	const struct dbc_message *m = msg("ESP_WHEEL_SPEEDS");

	frame_init(f, m, e->t_us);
	put(m, "ESP_WS_FL", e->ws_kmh[0], f->data);
	put(m, "ESP_WS_FR", e->ws_kmh[1], f->data);
	put(m, "ESP_WS_RL", e->ws_kmh[2], f->data);
	put(m, "ESP_WS_RR", e->ws_kmh[3], f->data);
	protect(f, &e->ctr_ws);
}

static inline void make_str(struct esp *e, struct canframe *f)
{
	const struct dbc_message *m = msg("ESP_STEERING");

	frame_init(f, m, e->t_us + 1000);
	put(m, "ESP_STR_SWA", e->swa_deg, f->data);
	put(m, "ESP_STR_BRAKE_PRESSURE", e->brake_bar, f->data);
	protect(f, &e->ctr_str);
}

static inline void make_dyn(struct esp *e, struct canframe *f)
{
	const struct dbc_message *m = msg("ESP_DYNAMICS");

	frame_init(f, m, e->t_us + 2000);
	put(m, "ESP_DYN_YAW_RATE", e->yaw_dps, f->data);
	put(m, "ESP_DYN_AY", e->ay, f->data);
	put(m, "ESP_DYN_AX", e->ax, f->data);
	protect(f, &e->ctr_dyn);
}

#endif
