/* End-to-end protection: CRCs, AUTOSAR E2E profiles 1, 2 and 5, Toyota's checksum, alive-counter supervision. */
#include "gripd/e2e.h"

#include <errno.h>
#include <string.h>
#include <strings.h>

/* ---- CRCs (MSB first)
 *
 * Table-driven: one lookup per byte. Entry i is the register after
 * shifting the byte i through the polynomial eight times (for CRC16, i in
 * the register's high byte), as the bitwise updates below compute it; the
 * tables were generated from those and test_e2e checks every entry, for
 * every register and byte, against them. */

static const uint8_t crc8_1d[256] = {
	0x00, 0x1D, 0x3A, 0x27, 0x74, 0x69, 0x4E, 0x53, 0xE8, 0xF5, 0xD2, 0xCF,
	0x9C, 0x81, 0xA6, 0xBB, 0xCD, 0xD0, 0xF7, 0xEA, 0xB9, 0xA4, 0x83, 0x9E,
	0x25, 0x38, 0x1F, 0x02, 0x51, 0x4C, 0x6B, 0x76, 0x87, 0x9A, 0xBD, 0xA0,
	0xF3, 0xEE, 0xC9, 0xD4, 0x6F, 0x72, 0x55, 0x48, 0x1B, 0x06, 0x21, 0x3C,
	0x4A, 0x57, 0x70, 0x6D, 0x3E, 0x23, 0x04, 0x19, 0xA2, 0xBF, 0x98, 0x85,
	0xD6, 0xCB, 0xEC, 0xF1, 0x13, 0x0E, 0x29, 0x34, 0x67, 0x7A, 0x5D, 0x40,
	0xFB, 0xE6, 0xC1, 0xDC, 0x8F, 0x92, 0xB5, 0xA8, 0xDE, 0xC3, 0xE4, 0xF9,
	0xAA, 0xB7, 0x90, 0x8D, 0x36, 0x2B, 0x0C, 0x11, 0x42, 0x5F, 0x78, 0x65,
	0x94, 0x89, 0xAE, 0xB3, 0xE0, 0xFD, 0xDA, 0xC7, 0x7C, 0x61, 0x46, 0x5B,
	0x08, 0x15, 0x32, 0x2F, 0x59, 0x44, 0x63, 0x7E, 0x2D, 0x30, 0x17, 0x0A,
	0xB1, 0xAC, 0x8B, 0x96, 0xC5, 0xD8, 0xFF, 0xE2, 0x26, 0x3B, 0x1C, 0x01,
	0x52, 0x4F, 0x68, 0x75, 0xCE, 0xD3, 0xF4, 0xE9, 0xBA, 0xA7, 0x80, 0x9D,
	0xEB, 0xF6, 0xD1, 0xCC, 0x9F, 0x82, 0xA5, 0xB8, 0x03, 0x1E, 0x39, 0x24,
	0x77, 0x6A, 0x4D, 0x50, 0xA1, 0xBC, 0x9B, 0x86, 0xD5, 0xC8, 0xEF, 0xF2,
	0x49, 0x54, 0x73, 0x6E, 0x3D, 0x20, 0x07, 0x1A, 0x6C, 0x71, 0x56, 0x4B,
	0x18, 0x05, 0x22, 0x3F, 0x84, 0x99, 0xBE, 0xA3, 0xF0, 0xED, 0xCA, 0xD7,
	0x35, 0x28, 0x0F, 0x12, 0x41, 0x5C, 0x7B, 0x66, 0xDD, 0xC0, 0xE7, 0xFA,
	0xA9, 0xB4, 0x93, 0x8E, 0xF8, 0xE5, 0xC2, 0xDF, 0x8C, 0x91, 0xB6, 0xAB,
	0x10, 0x0D, 0x2A, 0x37, 0x64, 0x79, 0x5E, 0x43, 0xB2, 0xAF, 0x88, 0x95,
	0xC6, 0xDB, 0xFC, 0xE1, 0x5A, 0x47, 0x60, 0x7D, 0x2E, 0x33, 0x14, 0x09,
	0x7F, 0x62, 0x45, 0x58, 0x0B, 0x16, 0x31, 0x2C, 0x97, 0x8A, 0xAD, 0xB0,
	0xE3, 0xFE, 0xD9, 0xC4,
};
static const uint8_t crc8_2f[256] = {
	0x00, 0x2F, 0x5E, 0x71, 0xBC, 0x93, 0xE2, 0xCD, 0x57, 0x78, 0x09, 0x26,
	0xEB, 0xC4, 0xB5, 0x9A, 0xAE, 0x81, 0xF0, 0xDF, 0x12, 0x3D, 0x4C, 0x63,
	0xF9, 0xD6, 0xA7, 0x88, 0x45, 0x6A, 0x1B, 0x34, 0x73, 0x5C, 0x2D, 0x02,
	0xCF, 0xE0, 0x91, 0xBE, 0x24, 0x0B, 0x7A, 0x55, 0x98, 0xB7, 0xC6, 0xE9,
	0xDD, 0xF2, 0x83, 0xAC, 0x61, 0x4E, 0x3F, 0x10, 0x8A, 0xA5, 0xD4, 0xFB,
	0x36, 0x19, 0x68, 0x47, 0xE6, 0xC9, 0xB8, 0x97, 0x5A, 0x75, 0x04, 0x2B,
	0xB1, 0x9E, 0xEF, 0xC0, 0x0D, 0x22, 0x53, 0x7C, 0x48, 0x67, 0x16, 0x39,
	0xF4, 0xDB, 0xAA, 0x85, 0x1F, 0x30, 0x41, 0x6E, 0xA3, 0x8C, 0xFD, 0xD2,
	0x95, 0xBA, 0xCB, 0xE4, 0x29, 0x06, 0x77, 0x58, 0xC2, 0xED, 0x9C, 0xB3,
	0x7E, 0x51, 0x20, 0x0F, 0x3B, 0x14, 0x65, 0x4A, 0x87, 0xA8, 0xD9, 0xF6,
	0x6C, 0x43, 0x32, 0x1D, 0xD0, 0xFF, 0x8E, 0xA1, 0xE3, 0xCC, 0xBD, 0x92,
	0x5F, 0x70, 0x01, 0x2E, 0xB4, 0x9B, 0xEA, 0xC5, 0x08, 0x27, 0x56, 0x79,
	0x4D, 0x62, 0x13, 0x3C, 0xF1, 0xDE, 0xAF, 0x80, 0x1A, 0x35, 0x44, 0x6B,
	0xA6, 0x89, 0xF8, 0xD7, 0x90, 0xBF, 0xCE, 0xE1, 0x2C, 0x03, 0x72, 0x5D,
	0xC7, 0xE8, 0x99, 0xB6, 0x7B, 0x54, 0x25, 0x0A, 0x3E, 0x11, 0x60, 0x4F,
	0x82, 0xAD, 0xDC, 0xF3, 0x69, 0x46, 0x37, 0x18, 0xD5, 0xFA, 0x8B, 0xA4,
	0x05, 0x2A, 0x5B, 0x74, 0xB9, 0x96, 0xE7, 0xC8, 0x52, 0x7D, 0x0C, 0x23,
	0xEE, 0xC1, 0xB0, 0x9F, 0xAB, 0x84, 0xF5, 0xDA, 0x17, 0x38, 0x49, 0x66,
	0xFC, 0xD3, 0xA2, 0x8D, 0x40, 0x6F, 0x1E, 0x31, 0x76, 0x59, 0x28, 0x07,
	0xCA, 0xE5, 0x94, 0xBB, 0x21, 0x0E, 0x7F, 0x50, 0x9D, 0xB2, 0xC3, 0xEC,
	0xD8, 0xF7, 0x86, 0xA9, 0x64, 0x4B, 0x3A, 0x15, 0x8F, 0xA0, 0xD1, 0xFE,
	0x33, 0x1C, 0x6D, 0x42,
};
static const uint16_t crc16_1021[256] = {
	0x0000, 0x1021, 0x2042, 0x3063, 0x4084, 0x50A5, 0x60C6, 0x70E7,
	0x8108, 0x9129, 0xA14A, 0xB16B, 0xC18C, 0xD1AD, 0xE1CE, 0xF1EF,
	0x1231, 0x0210, 0x3273, 0x2252, 0x52B5, 0x4294, 0x72F7, 0x62D6,
	0x9339, 0x8318, 0xB37B, 0xA35A, 0xD3BD, 0xC39C, 0xF3FF, 0xE3DE,
	0x2462, 0x3443, 0x0420, 0x1401, 0x64E6, 0x74C7, 0x44A4, 0x5485,
	0xA56A, 0xB54B, 0x8528, 0x9509, 0xE5EE, 0xF5CF, 0xC5AC, 0xD58D,
	0x3653, 0x2672, 0x1611, 0x0630, 0x76D7, 0x66F6, 0x5695, 0x46B4,
	0xB75B, 0xA77A, 0x9719, 0x8738, 0xF7DF, 0xE7FE, 0xD79D, 0xC7BC,
	0x48C4, 0x58E5, 0x6886, 0x78A7, 0x0840, 0x1861, 0x2802, 0x3823,
	0xC9CC, 0xD9ED, 0xE98E, 0xF9AF, 0x8948, 0x9969, 0xA90A, 0xB92B,
	0x5AF5, 0x4AD4, 0x7AB7, 0x6A96, 0x1A71, 0x0A50, 0x3A33, 0x2A12,
	0xDBFD, 0xCBDC, 0xFBBF, 0xEB9E, 0x9B79, 0x8B58, 0xBB3B, 0xAB1A,
	0x6CA6, 0x7C87, 0x4CE4, 0x5CC5, 0x2C22, 0x3C03, 0x0C60, 0x1C41,
	0xEDAE, 0xFD8F, 0xCDEC, 0xDDCD, 0xAD2A, 0xBD0B, 0x8D68, 0x9D49,
	0x7E97, 0x6EB6, 0x5ED5, 0x4EF4, 0x3E13, 0x2E32, 0x1E51, 0x0E70,
	0xFF9F, 0xEFBE, 0xDFDD, 0xCFFC, 0xBF1B, 0xAF3A, 0x9F59, 0x8F78,
	0x9188, 0x81A9, 0xB1CA, 0xA1EB, 0xD10C, 0xC12D, 0xF14E, 0xE16F,
	0x1080, 0x00A1, 0x30C2, 0x20E3, 0x5004, 0x4025, 0x7046, 0x6067,
	0x83B9, 0x9398, 0xA3FB, 0xB3DA, 0xC33D, 0xD31C, 0xE37F, 0xF35E,
	0x02B1, 0x1290, 0x22F3, 0x32D2, 0x4235, 0x5214, 0x6277, 0x7256,
	0xB5EA, 0xA5CB, 0x95A8, 0x8589, 0xF56E, 0xE54F, 0xD52C, 0xC50D,
	0x34E2, 0x24C3, 0x14A0, 0x0481, 0x7466, 0x6447, 0x5424, 0x4405,
	0xA7DB, 0xB7FA, 0x8799, 0x97B8, 0xE75F, 0xF77E, 0xC71D, 0xD73C,
	0x26D3, 0x36F2, 0x0691, 0x16B0, 0x6657, 0x7676, 0x4615, 0x5634,
	0xD94C, 0xC96D, 0xF90E, 0xE92F, 0x99C8, 0x89E9, 0xB98A, 0xA9AB,
	0x5844, 0x4865, 0x7806, 0x6827, 0x18C0, 0x08E1, 0x3882, 0x28A3,
	0xCB7D, 0xDB5C, 0xEB3F, 0xFB1E, 0x8BF9, 0x9BD8, 0xABBB, 0xBB9A,
	0x4A75, 0x5A54, 0x6A37, 0x7A16, 0x0AF1, 0x1AD0, 0x2AB3, 0x3A92,
	0xFD2E, 0xED0F, 0xDD6C, 0xCD4D, 0xBDAA, 0xAD8B, 0x9DE8, 0x8DC9,
	0x7C26, 0x6C07, 0x5C64, 0x4C45, 0x3CA2, 0x2C83, 0x1CE0, 0x0CC1,
	0xEF1F, 0xFF3E, 0xCF5D, 0xDF7C, 0xAF9B, 0xBFBA, 0x8FD9, 0x9FF8,
	0x6E17, 0x7E36, 0x4E55, 0x5E74, 0x2E93, 0x3EB2, 0x0ED1, 0x1EF0,
};

uint8_t e2e_crc8_update_bitwise(uint8_t reg, uint8_t poly, const uint8_t *data, size_t len)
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

uint16_t e2e_crc16_ccitt_update_bitwise(uint16_t reg, const uint8_t *data, size_t len)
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

static uint8_t crc8_table_update(const uint8_t table[256], uint8_t reg, const uint8_t *data, size_t len)
{
	size_t i;

	for (i = 0; i < len; i++)
		reg = table[reg ^ data[i]];
	return reg;
}

uint8_t e2e_crc8_j1850_update(uint8_t reg, const uint8_t *data, size_t len)
{
	return crc8_table_update(crc8_1d, reg, data, len);
}

uint8_t e2e_crc8h2f_update(uint8_t reg, const uint8_t *data, size_t len)
{
	return crc8_table_update(crc8_2f, reg, data, len);
}

uint16_t e2e_crc16_ccitt_update(uint16_t reg, const uint8_t *data, size_t len)
{
	size_t i;

	for (i = 0; i < len; i++)
		reg = (uint16_t)((unsigned)(reg << 8) ^ crc16_1021[(reg >> 8) ^ data[i]]);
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
