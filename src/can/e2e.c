/* End-to-end protection: CRCs, AUTOSAR E2E profiles 1, 2 and 5, Toyota's checksum, alive-counter supervision. */
#include "gripd/e2e.h"

#include <errno.h>
#include <string.h>
#include <strings.h>

/* ---- CRCs (MSB first) */

static uint8_t crc8_update(uint8_t reg, uint8_t poly, const uint8_t *data, size_t len)
{
	size_t i;
	int b;

	for (i = 0; i < len; i++) {
		reg ^= data[i];
		for (b = 0; b < 8; b++)
			reg = (uint8_t)((reg & 0x80u) ? (unsigned)(reg << 1) ^ poly : (unsigned)(reg << 1));
	}
	return reg;
}

uint8_t e2e_crc8_j1850_update(uint8_t reg, const uint8_t *data, size_t len)
{
	return crc8_update(reg, 0x1Du, data, len);
}

uint8_t e2e_crc8h2f_update(uint8_t reg, const uint8_t *data, size_t len)
{
	return crc8_update(reg, 0x2Fu, data, len);
}

uint16_t e2e_crc16_ccitt_update(uint16_t reg, const uint8_t *data, size_t len)
{
	size_t i;
	int b;

	for (i = 0; i < len; i++) {
		reg ^= (uint16_t)(data[i] << 8);
		for (b = 0; b < 8; b++)
			reg = (uint16_t)((reg & 0x8000u) ? (unsigned)(reg << 1) ^ 0x1021u
							 : (unsigned)(reg << 1));
	}
	return reg;
}

uint8_t e2e_crc8_sae_j1850(const uint8_t *data, size_t len)
{
	return (uint8_t)(e2e_crc8_j1850_update(0xFFu, data, len) ^ 0xFFu);
}

uint8_t e2e_crc8_sae_j1850_zero(const uint8_t *data, size_t len)
{
	return e2e_crc8_j1850_update(0x00u, data, len);
}

uint8_t e2e_crc8h2f(const uint8_t *data, size_t len)
{
	return (uint8_t)(e2e_crc8h2f_update(0xFFu, data, len) ^ 0xFFu);
}

uint16_t e2e_crc16_ccitt_false(const uint8_t *data, size_t len)
{
	return e2e_crc16_ccitt_update(0xFFFFu, data, len);
}

/* ---- nibbles at bit offsets (a multiple of 4; bit 0 = LSB of byte 0) */

static uint8_t get_nibble(const uint8_t *data, unsigned offset_bits)
{
	uint8_t b = data[offset_bits / 8u];

	return (uint8_t)((offset_bits % 8u) ? b >> 4 : b & 0x0Fu);
}

static void put_nibble(uint8_t *data, unsigned offset_bits, uint8_t v)
{
	uint8_t *b = &data[offset_bits / 8u];

	if (offset_bits % 8u)
		*b = (uint8_t)((*b & 0x0Fu) | (unsigned)(v & 0x0Fu) << 4);
	else
		*b = (uint8_t)((*b & 0xF0u) | (v & 0x0Fu));
}

/* ---- Profile 1 */

int e2e_p1_validate(const struct e2e_p1_config *cfg)
{
	unsigned bits = 8u * cfg->len;

	if (cfg->len < 1 || cfg->len > 64)
		return -EINVAL;
	if (cfg->id_mode < E2E_P1_ID_BOTH || cfg->id_mode >= E2E_P1_ID_X_MAX)
		return -EINVAL;
	if (cfg->crc_offset_bits % 8u || cfg->crc_offset_bits + 8u > bits)
		return -EINVAL;
	if (cfg->counter_offset_bits % 4u || cfg->counter_offset_bits + 4u > bits)
		return -EINVAL;
	if (cfg->counter_offset_bits / 8u == cfg->crc_offset_bits / 8u)
		return -EINVAL;
	if (cfg->id_mode == E2E_P1_ID_NIBBLE) {
		if (cfg->id_nibble_offset_bits % 4u || cfg->id_nibble_offset_bits + 4u > bits ||
		    cfg->id_nibble_offset_bits / 8u == cfg->crc_offset_bits / 8u ||
		    cfg->id_nibble_offset_bits == cfg->counter_offset_bits)
			return -EINVAL;
	}
	return 0;
}

static uint8_t p1_crc(const struct e2e_p1_config *cfg, const uint8_t *data, uint8_t counter)
{
	uint8_t id[2] = { (uint8_t)(cfg->data_id & 0xFFu), (uint8_t)(cfg->data_id >> 8) };
	unsigned crc_byte = cfg->crc_offset_bits / 8u;
	uint8_t reg = 0x00;

	switch (cfg->id_mode) {
	case E2E_P1_ID_BOTH:
		reg = e2e_crc8_j1850_update(reg, id, 2);
		break;
	case E2E_P1_ID_ALT:
		reg = e2e_crc8_j1850_update(reg, &id[counter % 2u], 1);
		break;
	case E2E_P1_ID_LOW:
		reg = e2e_crc8_j1850_update(reg, id, 1);
		break;
	case E2E_P1_ID_NIBBLE:
		id[1] = 0;
		reg = e2e_crc8_j1850_update(reg, id, 2);
		break;
	case E2E_P1_ID_X_MAX:
	case E2E_P1_ID_INVALID:
		break;
	}
	reg = e2e_crc8_j1850_update(reg, data, crc_byte);
	return e2e_crc8_j1850_update(reg, data + crc_byte + 1, cfg->len - crc_byte - 1u);
}

int e2e_p1_protect(const struct e2e_p1_config *cfg, uint8_t *data, size_t len, uint8_t counter)
{
	if (e2e_p1_validate(cfg) < 0 || len != cfg->len || counter >= E2E_P1_COUNTER_MOD)
		return -EINVAL;
	put_nibble(data, cfg->counter_offset_bits, counter);
	if (cfg->id_mode == E2E_P1_ID_NIBBLE)
		put_nibble(data, cfg->id_nibble_offset_bits, (uint8_t)((cfg->data_id >> 8) & 0x0Fu));
	data[cfg->crc_offset_bits / 8u] = p1_crc(cfg, data, counter);
	return 0;
}

enum e2e_status e2e_p1_check(const struct e2e_p1_config *cfg, const uint8_t *data, size_t len,
			     uint8_t *ret_counter)
{
	uint8_t counter;

	if (e2e_p1_validate(cfg) < 0)
		return E2E_STATUS_INVALID;
	if (len != cfg->len)
		return E2E_WRONG_LENGTH;
	counter = get_nibble(data, cfg->counter_offset_bits);
	if (data[cfg->crc_offset_bits / 8u] != p1_crc(cfg, data, counter))
		return E2E_WRONG_CRC;
	if (cfg->id_mode == E2E_P1_ID_NIBBLE &&
	    get_nibble(data, cfg->id_nibble_offset_bits) != ((cfg->data_id >> 8) & 0x0Fu))
		return E2E_WRONG_CRC; /* the data id does not match: a frame of another message */
	if (counter >= E2E_P1_COUNTER_MOD)
		return E2E_BAD_COUNTER;
	if (ret_counter)
		*ret_counter = counter;
	return E2E_OK;
}

/* ---- Profile 2 */

void e2e_p2_config_single(struct e2e_p2_config *cfg, uint8_t data_id, uint8_t len)
{
	memset(cfg->data_ids, data_id, sizeof(cfg->data_ids));
	cfg->len = len;
}

int e2e_p2_validate(const struct e2e_p2_config *cfg)
{
	return cfg->len >= 2 && cfg->len <= 64 ? 0 : -EINVAL;
}

static uint8_t p2_crc(const struct e2e_p2_config *cfg, const uint8_t *data, uint8_t counter)
{
	uint8_t reg = e2e_crc8h2f_update(0xFFu, data + 1, cfg->len - 1u);

	reg = e2e_crc8h2f_update(reg, &cfg->data_ids[counter & 0x0Fu], 1);
	return (uint8_t)(reg ^ 0xFFu);
}

int e2e_p2_protect(const struct e2e_p2_config *cfg, uint8_t *data, size_t len, uint8_t counter)
{
	if (e2e_p2_validate(cfg) < 0 || len != cfg->len || counter >= E2E_P2_COUNTER_MOD)
		return -EINVAL;
	put_nibble(data, 8, counter);
	data[0] = p2_crc(cfg, data, counter);
	return 0;
}

enum e2e_status e2e_p2_check(const struct e2e_p2_config *cfg, const uint8_t *data, size_t len,
			     uint8_t *ret_counter)
{
	uint8_t counter;

	if (e2e_p2_validate(cfg) < 0)
		return E2E_STATUS_INVALID;
	if (len != cfg->len)
		return E2E_WRONG_LENGTH;
	counter = get_nibble(data, 8);
	if (data[0] != p2_crc(cfg, data, counter))
		return E2E_WRONG_CRC;
	if (ret_counter)
		*ret_counter = counter;
	return E2E_OK;
}

/* ---- Profile 5 */

int e2e_p5_validate(const struct e2e_p5_config *cfg)
{
	if (cfg->len < 3 || cfg->len > 64)
		return -EINVAL;
	if (cfg->offset_bits % 8u || cfg->offset_bits / 8u + 3u > cfg->len)
		return -EINVAL;
	return 0;
}

static uint16_t p5_crc(const struct e2e_p5_config *cfg, const uint8_t *data)
{
	const uint8_t id[2] = { (uint8_t)(cfg->data_id & 0xFFu), (uint8_t)(cfg->data_id >> 8) };
	unsigned off = cfg->offset_bits / 8u;
	uint16_t reg = 0xFFFFu;

	reg = e2e_crc16_ccitt_update(reg, data, off);
	reg = e2e_crc16_ccitt_update(reg, data + off + 2, cfg->len - off - 2u);
	return e2e_crc16_ccitt_update(reg, id, 2);
}

int e2e_p5_protect(const struct e2e_p5_config *cfg, uint8_t *data, size_t len, uint8_t counter)
{
	unsigned off = cfg->offset_bits / 8u;
	uint16_t crc;

	if (e2e_p5_validate(cfg) < 0 || len != cfg->len)
		return -EINVAL;
	data[off + 2] = counter;
	crc = p5_crc(cfg, data);
	data[off] = (uint8_t)(crc & 0xFFu);
	data[off + 1] = (uint8_t)(crc >> 8);
	return 0;
}

enum e2e_status e2e_p5_check(const struct e2e_p5_config *cfg, const uint8_t *data, size_t len,
			     uint8_t *ret_counter)
{
	unsigned off;
	uint16_t crc;

	if (e2e_p5_validate(cfg) < 0)
		return E2E_STATUS_INVALID;
	if (len != cfg->len)
		return E2E_WRONG_LENGTH;
	off = cfg->offset_bits / 8u;
	crc = p5_crc(cfg, data);
	if (data[off] != (crc & 0xFFu) || data[off + 1] != (crc >> 8))
		return E2E_WRONG_CRC;
	if (ret_counter)
		*ret_counter = data[off + 2];
	return E2E_OK;
}

/* ---- Toyota */

uint8_t e2e_toyota_checksum(uint16_t id, const uint8_t *data, size_t len)
{
	unsigned sum = (unsigned)len + (id & 0xFFu) + (unsigned)(id >> 8);
	size_t i;

	for (i = 0; i + 1 < len; i++)
		sum += data[i];
	return (uint8_t)(sum & 0xFFu);
}

int e2e_toyota_protect(uint16_t id, uint8_t *data, size_t len)
{
	if (len < 1 || len > 8 || id > 0x7FFu)
		return -EINVAL;
	data[len - 1] = e2e_toyota_checksum(id, data, len);
	return 0;
}

enum e2e_status e2e_toyota_check(uint16_t id, const uint8_t *data, size_t len)
{
	if (id > 0x7FFu)
		return E2E_STATUS_INVALID;
	if (len < 1 || len > 8)
		return E2E_WRONG_LENGTH;
	return data[len - 1] == e2e_toyota_checksum(id, data, len) ? E2E_OK : E2E_WRONG_CRC;
}

/* ---- Alive counter */

const char *e2e_alive_status_name(enum e2e_alive_status s)
{
	switch (s) {
	case E2E_ALIVE_OK:
		return "ok";
	case E2E_ALIVE_SKIPPED:
		return "skipped";
	case E2E_ALIVE_FIRST:
		return "first";
	case E2E_ALIVE_REPEATED:
		return "repeated";
	case E2E_ALIVE_WRONG_SEQUENCE:
		return "wrong sequence";
	case E2E_ALIVE_BAD_COUNTER:
		return "bad counter";
	case E2E_ALIVE_RECOVERING:
		return "recovering";
	case E2E_ALIVE_INVALID:
		return "invalid";
	case E2E_ALIVE_X_MAX:
		break;
	}
	return "(invalid)";
}

bool e2e_alive_usable(enum e2e_alive_status s)
{
	return s == E2E_ALIVE_OK || s == E2E_ALIVE_SKIPPED;
}

int e2e_alive_init(struct e2e_alive *a, const struct e2e_alive_config *cfg)
{
	if (cfg->modulus < 2 || cfg->modulus > 256 || cfg->max_delta < 1 ||
	    cfg->max_delta >= cfg->modulus)
		return -EINVAL;
	memset(a, 0, sizeof(*a));
	a->cfg = *cfg;
	return 0;
}

void e2e_alive_reset(struct e2e_alive *a)
{
	a->have_last = false;
	a->good_run = 0;
}

enum e2e_alive_status e2e_alive_update(struct e2e_alive *a, uint16_t counter, uint16_t *ret_lost)
{
	enum e2e_alive_status s;
	uint16_t delta, lost = 0;

	a->n_frames++;
	if (counter >= a->cfg.modulus) {
		/* Keep the last good counter: the next valid one is judged against it. */
		a->good_run = 0;
		a->n_bad_counter++;
		s = E2E_ALIVE_BAD_COUNTER;
		goto out;
	}
	if (!a->have_last) {
		a->have_last = true;
		a->last = counter;
		a->good_run = 0;
		a->n_first++;
		s = E2E_ALIVE_FIRST;
		goto out;
	}
	delta = (uint16_t)((counter + a->cfg.modulus - a->last) % a->cfg.modulus);
	a->last = counter;
	if (delta == 0) {
		a->good_run = 0;
		a->n_repeated++;
		s = E2E_ALIVE_REPEATED;
		goto out;
	}
	lost = (uint16_t)(delta - 1u);
	if (delta > a->cfg.max_delta) {
		a->good_run = 0;
		a->n_wrong_sequence++;
		s = E2E_ALIVE_WRONG_SEQUENCE;
		goto out;
	}
	a->n_lost += lost;
	if (a->good_run < a->cfg.recover_frames) {
		a->good_run++;
		a->n_recovering++;
		s = E2E_ALIVE_RECOVERING;
		goto out;
	}
	if (lost) {
		a->n_skipped++;
		s = E2E_ALIVE_SKIPPED;
	} else {
		a->n_ok++;
		s = E2E_ALIVE_OK;
	}
out:
	if (ret_lost)
		*ret_lost = lost;
	return s;
}

/* ---- Dispatch by profile */

static const char *const profile_names[E2E_PROFILE_X_MAX] = {
	[E2E_PROFILE_NONE] = "none",
	[E2E_PROFILE_1] = "profile1",
	[E2E_PROFILE_2] = "profile2",
	[E2E_PROFILE_5] = "profile5",
	[E2E_PROFILE_TOYOTA] = "toyota",
};

const char *e2e_profile_name(enum e2e_profile p)
{
	return p >= 0 && p < E2E_PROFILE_X_MAX ? profile_names[p] : "(invalid)";
}

enum e2e_profile e2e_profile_from_name(const char *name)
{
	int p;

	for (p = 0; p < E2E_PROFILE_X_MAX; p++)
		if (strcasecmp(profile_names[p], name) == 0)
			return (enum e2e_profile)p;
	return E2E_PROFILE_INVALID;
}

unsigned e2e_profile_counter_modulus(enum e2e_profile p)
{
	switch (p) {
	case E2E_PROFILE_1:
		return E2E_P1_COUNTER_MOD;
	case E2E_PROFILE_2:
		return E2E_P2_COUNTER_MOD;
	case E2E_PROFILE_5:
		return E2E_P5_COUNTER_MOD;
	case E2E_PROFILE_NONE:
	case E2E_PROFILE_TOYOTA:
	case E2E_PROFILE_X_MAX:
	case E2E_PROFILE_INVALID:
		break;
	}
	return 0;
}

int e2e_protection_validate(const struct e2e_protection *p)
{
	switch (p->profile) {
	case E2E_PROFILE_NONE:
	case E2E_PROFILE_TOYOTA:
		return 0;
	case E2E_PROFILE_1:
		return e2e_p1_validate(&p->p1);
	case E2E_PROFILE_2:
		return e2e_p2_validate(&p->p2);
	case E2E_PROFILE_5:
		return e2e_p5_validate(&p->p5);
	case E2E_PROFILE_X_MAX:
	case E2E_PROFILE_INVALID:
		break;
	}
	return -EINVAL;
}

enum e2e_status e2e_check(const struct e2e_protection *p, uint32_t id, const uint8_t *data,
			  size_t len, uint8_t *ret_counter)
{
	switch (p->profile) {
	case E2E_PROFILE_NONE:
		return E2E_OK;
	case E2E_PROFILE_1:
		return e2e_p1_check(&p->p1, data, len, ret_counter);
	case E2E_PROFILE_2:
		return e2e_p2_check(&p->p2, data, len, ret_counter);
	case E2E_PROFILE_5:
		return e2e_p5_check(&p->p5, data, len, ret_counter);
	case E2E_PROFILE_TOYOTA:
		return id > 0x7FFu ? E2E_STATUS_INVALID : e2e_toyota_check((uint16_t)id, data, len);
	case E2E_PROFILE_X_MAX:
	case E2E_PROFILE_INVALID:
		break;
	}
	return E2E_STATUS_INVALID;
}

int e2e_protect(const struct e2e_protection *p, uint32_t id, uint8_t *data, size_t len,
		uint8_t counter)
{
	switch (p->profile) {
	case E2E_PROFILE_NONE:
		return 0;
	case E2E_PROFILE_1:
		return e2e_p1_protect(&p->p1, data, len, counter);
	case E2E_PROFILE_2:
		return e2e_p2_protect(&p->p2, data, len, counter);
	case E2E_PROFILE_5:
		return e2e_p5_protect(&p->p5, data, len, counter);
	case E2E_PROFILE_TOYOTA:
		return id > 0x7FFu ? -EINVAL : e2e_toyota_protect((uint16_t)id, data, len);
	case E2E_PROFILE_X_MAX:
	case E2E_PROFILE_INVALID:
		break;
	}
	return -EINVAL;
}
