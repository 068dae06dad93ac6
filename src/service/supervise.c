/* Supervision of one input message: kind, DLC, length, E2E CRC and alive counter, timeout and recovery. */
#include "gripd/supervise.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "gripd/canframe.h"
#include "gripd/e2e.h"

static const char *const verdict_names[SUPERVISE_X_MAX] = {
	[SUPERVISE_OK] = "ok",
	[SUPERVISE_KIND] = "wrong frame kind",
	[SUPERVISE_BAD_DLC] = "DLC over 8 on classic CAN",
	[SUPERVISE_SHORT] = "short frame",
	[SUPERVISE_LONG] = "long frame",
	[SUPERVISE_CRC] = "bad CRC",
	[SUPERVISE_COUNTER_REPEATED] = "repeated alive counter",
	[SUPERVISE_COUNTER_WRONG] = "wrong alive-counter sequence",
};

const char *supervise_verdict_name(enum supervise_verdict v)
{
	return v >= 0 && v < SUPERVISE_X_MAX ? verdict_names[v] : "(invalid)";
}

static int profile_build(struct supervise_msg *m, const struct config_message *cm)
{
	struct e2e_protection *p = &m->e2e;

	memset(p, 0, sizeof(*p));
	p->profile = cm->e2e;
	switch (p->profile) {
	case E2E_PROFILE_NONE:
		break;
	case E2E_PROFILE_1:
		p->p1.data_id = cm->data_id;
		p->p1.id_mode = (enum e2e_p1_id_mode)cm->p1_id_mode;
		p->p1.len = m->length;
		p->p1.crc_offset_bits = cm->crc_offset_bits;
		p->p1.counter_offset_bits = cm->counter_offset_bits;
		p->p1.id_nibble_offset_bits = cm->id_nibble_offset_bits;
		break;
	case E2E_PROFILE_2:
		memcpy(p->p2.data_ids, cm->data_ids, sizeof(p->p2.data_ids));
		p->p2.len = m->length;
		break;
	case E2E_PROFILE_5:
		p->p5.data_id = cm->data_id;
		p->p5.len = m->length;
		p->p5.offset_bits = cm->crc_offset_bits;
		break;
	case E2E_PROFILE_TOYOTA:
		if (m->extended || m->length < 1 || m->length > 8)
			return -EINVAL;
		break;
	default:
		return -EINVAL;
	}
	return e2e_protection_validate(p);
}

int supervise_init(struct supervise_msg *m, const struct config_message *cm, uint32_t id,
		   bool extended, bool fd, uint8_t length, int64_t timeout_us,
		   uint32_t recovery_frames)
{
	struct e2e_alive_config ac;

	if (timeout_us <= 0 || recovery_frames == 0)
		return -EINVAL;
	memset(m, 0, sizeof(*m));
	m->id = id;
	m->extended = extended;
	m->fd = fd;
	m->length = length;
	m->counter_check = cm->counter_check;
	m->max_counter_delta = cm->max_counter_delta;
	m->timeout_us = timeout_us;
	m->recovery_frames = recovery_frames;
	m->last_counter = -1;
	if (profile_build(m, cm) < 0)
		return -EINVAL;
	if (m->counter_check) {
		ac.modulus = (uint16_t)e2e_profile_counter_modulus(m->e2e.profile);
		ac.max_delta = m->max_counter_delta;
		ac.recover_frames = 0;
		if (ac.modulus == 0 || ac.max_delta >= ac.modulus ||
		    e2e_alive_init(&m->alive, &ac) < 0)
			return -EINVAL;
	}
	return 0;
}

static enum supervise_verdict reject(struct supervise_msg *m, enum supervise_verdict v)
{
	m->good_run = 0;
	switch (v) {
	case SUPERVISE_KIND: m->n.wrong_kind++; break;
	case SUPERVISE_BAD_DLC: m->n.bad_dlc++; break;
	case SUPERVISE_SHORT: m->n.short_frame++; break;
	case SUPERVISE_LONG: m->n.long_frame++; break;
	case SUPERVISE_CRC: m->n.crc++; break;
	case SUPERVISE_COUNTER_REPEATED: m->n.counter_repeated++; break;
	case SUPERVISE_COUNTER_WRONG: m->n.counter_wrong++; break;
	default: break;
	}
	return v;
}

enum supervise_verdict supervise_frame(struct supervise_msg *m, const struct canframe *f,
				       int64_t t_us)
{
	bool fd = (f->flags & CANFRAME_FD) != 0;
	uint8_t counter = 0;
	enum e2e_status es;

	m->n.frames++;
	if ((f->flags & (CANFRAME_REMOTE | CANFRAME_ERROR)) || fd != m->fd)
		return reject(m, SUPERVISE_KIND);
	if (!fd && (f->len8_dlc > 8 || f->len > CANFRAME_CLASSIC_MAX))
		return reject(m, SUPERVISE_BAD_DLC);
	if (f->len < m->length)
		return reject(m, SUPERVISE_SHORT);
	if (f->len > m->length)
		return reject(m, SUPERVISE_LONG);
	es = e2e_check(&m->e2e, m->id, f->data, f->len, &counter);
	if (es != E2E_OK) {
		/* E2E_BAD_COUNTER (15 in profile 1) is a counter fault. */
		if (es == E2E_BAD_COUNTER)
			return reject(m, SUPERVISE_COUNTER_WRONG);
		return reject(m, SUPERVISE_CRC);
	}
	if (m->counter_check) {
		uint16_t lost = 0;
		enum e2e_alive_status as = e2e_alive_update(&m->alive, counter, &lost);

		switch (as) {
		case E2E_ALIVE_REPEATED:
			return reject(m, SUPERVISE_COUNTER_REPEATED);
		case E2E_ALIVE_WRONG_SEQUENCE:
		case E2E_ALIVE_BAD_COUNTER:
			return reject(m, SUPERVISE_COUNTER_WRONG);
		case E2E_ALIVE_SKIPPED:
		case E2E_ALIVE_RECOVERING:
			m->n.counter_lost += lost;
			break;
		default: /* OK, FIRST: our own recovery run decides when data is usable */
			break;
		}
		m->last_counter = counter;
	}
	m->n.accepted++;
	m->have_good = true;
	m->last_good_us = t_us;
	m->timed_out = false;
	if (m->good_run < UINT32_MAX)
		m->good_run++;
	return SUPERVISE_OK;
}

bool supervise_poll(struct supervise_msg *m, int64_t now_us)
{
	/* The latch holds until the next good frame: a poll dated before the
	 * last good frame (time went back) must not make the message fresh
	 * again, or its deadline (none while timed out) and its freshness
	 * would disagree. */
	bool fresh = m->have_good && !m->timed_out && now_us - m->last_good_us < m->timeout_us;

	if (!fresh && m->have_good && !m->timed_out) {
		m->timed_out = true;
		m->n.timeouts++;
		m->good_run = 0;
		if (m->counter_check)
			e2e_alive_reset(&m->alive);
	}
	return fresh;
}

void supervise_interrupt(struct supervise_msg *m)
{
	m->good_run = 0;
}

void supervise_clock_back(struct supervise_msg *m)
{
	m->good_run = 0;
	if (m->have_good && !m->timed_out) {
		m->timed_out = true;
		if (m->counter_check)
			e2e_alive_reset(&m->alive);
	}
}

bool supervise_healthy(const struct supervise_msg *m, int64_t now_us)
{
	return m->have_good && !m->timed_out && now_us - m->last_good_us < m->timeout_us &&
	       m->good_run >= m->recovery_frames;
}

int supervise_counters_format(const struct supervise_counters *n, char *buf, size_t size)
{
	return snprintf(buf, size,
			"frames=%u accepted=%u short=%u long=%u bad_dlc=%u wrong_kind=%u crc=%u "
			"counter_repeated=%u counter_wrong=%u counter_lost=%u timeouts=%u",
			n->frames, n->accepted, n->short_frame, n->long_frame, n->bad_dlc,
			n->wrong_kind, n->crc, n->counter_repeated, n->counter_wrong,
			n->counter_lost, n->timeouts);
}
