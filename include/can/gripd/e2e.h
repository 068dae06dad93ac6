/* End-to-end protection of CAN payloads: CRCs, AUTOSAR E2E profiles 1, 2 and 5, Toyota's checksum, alive-counter supervision. */
#ifndef GRIPD_E2E_H
#define GRIPD_E2E_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/*
 * Where the parameters come from (see /work/shared/notes/can.md):
 *   CRC-8 SAE J1850   poly 0x1D, init 0xFF, xorout 0xFF, check("123456789") 0x4B
 *   same, init 0x00 and no xorout (what profile 1 computes net of its
 *                     start value and final xor), check 0x37 (reveng's CRC-8/GSM-A)
 *   CRC8H2F           poly 0x2F, init 0xFF, xorout 0xFF, check 0xDF
 *   CRC-16 CCITT-FALSE poly 0x1021, init 0xFFFF, no xorout, check 0x29B1
 * All are MSB-first (no reflection). Bitwise, no tables: at 8 bytes a frame
 * and a few hundred frames a second the cost is noise, and there is no
 * table to initialise or to get wrong.
 *
 * The profile checks are stateless (CRC, length, counter range) and return
 * the counter; the counter's sequence is judged by struct e2e_alive, one
 * per message, so that the same supervisor serves every profile.
 *
 * gripd's own code goes through the dispatch by profile (struct
 * e2e_protection, e2e_check, e2e_protect) and the alive counter. The CRCs,
 * each profile's validate/protect/check, e2e_alive_status_name and
 * e2e_alive_usable are public all the same: they are the E2E API of the
 * installed libgripd, and test_e2e checks each one on its own against
 * known answers (the AUTOSAR CRC library's check values, real VW MQB
 * frames, the real RAV4 log).
 */

/* Raw register updates, for chaining; the named functions apply init/xorout. */
uint8_t e2e_crc8_j1850_update(uint8_t reg, const uint8_t *data, size_t len);
uint8_t e2e_crc8h2f_update(uint8_t reg, const uint8_t *data, size_t len);
uint16_t e2e_crc16_ccitt_update(uint16_t reg, const uint8_t *data, size_t len);
/* The same register updates one bit at a time, as the polynomial defines
 * them (poly 0x1D: SAE J1850, 0x2F: AUTOSAR CRC8H2F; CRC16 0x1021): the
 * reference the table-driven updates above are checked against. */
uint8_t e2e_crc8_update_bitwise(uint8_t reg, uint8_t poly, const uint8_t *data, size_t len);
uint16_t e2e_crc16_ccitt_update_bitwise(uint16_t reg, const uint8_t *data, size_t len);

uint8_t e2e_crc8_sae_j1850(const uint8_t *data, size_t len);      /* init 0xFF, xorout 0xFF */
uint8_t e2e_crc8_sae_j1850_zero(const uint8_t *data, size_t len); /* init 0x00, xorout 0x00 */
uint8_t e2e_crc8h2f(const uint8_t *data, size_t len);             /* init 0xFF, xorout 0xFF */
uint16_t e2e_crc16_ccitt_false(const uint8_t *data, size_t len);  /* init 0xFFFF, xorout 0 */

enum e2e_status {
	E2E_OK,
	E2E_WRONG_CRC,
	E2E_WRONG_LENGTH,  /* frame length differs from the configured one */
	E2E_BAD_COUNTER,   /* a counter value the profile never sends (15 in profile 1) */
	E2E_STATUS_X_MAX,
	E2E_STATUS_INVALID = -1 /* the configuration is invalid */
};

/* ---- Profile 1: CRC-8 SAE J1850 (net init 0x00, no xorout) over the data
 * id byte(s) and then every payload byte but the CRC byte; 4-bit counter
 * 0..14. */
enum e2e_p1_id_mode {
	E2E_P1_ID_BOTH,   /* low byte, then high byte */
	E2E_P1_ID_ALT,    /* low byte for an even counter, high byte for an odd one */
	E2E_P1_ID_LOW,    /* low byte only (the high byte is 0) */
	E2E_P1_ID_NIBBLE, /* low byte, then 0x00; the high byte's low nibble is sent in the payload */
	E2E_P1_ID_X_MAX,
	E2E_P1_ID_INVALID = -1
};

struct e2e_p1_config {
	uint16_t data_id;
	enum e2e_p1_id_mode id_mode;
	uint8_t len;                   /* payload bytes, 1..64 */
	uint16_t crc_offset_bits;      /* a multiple of 8; AUTOSAR's default 0 */
	uint16_t counter_offset_bits;  /* a multiple of 4; default 8 (low nibble of byte 1) */
	uint16_t id_nibble_offset_bits; /* a multiple of 4, E2E_P1_ID_NIBBLE only; default 12 */
};

#define E2E_P1_COUNTER_MOD 15u

int e2e_p1_validate(const struct e2e_p1_config *cfg);
/* Writes counter (0..14), the id nibble if any and the CRC into data[0..len-1]. */
int e2e_p1_protect(const struct e2e_p1_config *cfg, uint8_t *data, size_t len, uint8_t counter);
enum e2e_status e2e_p1_check(const struct e2e_p1_config *cfg, const uint8_t *data, size_t len,
			     uint8_t *ret_counter);

/* ---- Profile 2 (VW): CRC8H2F over bytes 1..len-1 and then data_ids[counter];
 * CRC in byte 0, counter 0..15 in the low nibble of byte 1. */
struct e2e_p2_config {
	uint8_t data_ids[16]; /* the data id byte for each counter value */
	uint8_t len;          /* payload bytes, 2..64 */
};

#define E2E_P2_COUNTER_MOD 16u

/* Fills a configuration whose data id does not depend on the counter. */
void e2e_p2_config_single(struct e2e_p2_config *cfg, uint8_t data_id, uint8_t len);
int e2e_p2_validate(const struct e2e_p2_config *cfg);
int e2e_p2_protect(const struct e2e_p2_config *cfg, uint8_t *data, size_t len, uint8_t counter);
enum e2e_status e2e_p2_check(const struct e2e_p2_config *cfg, const uint8_t *data, size_t len,
			     uint8_t *ret_counter);

/* ---- Profile 5: CRC-16 CCITT-FALSE over the payload without the two CRC
 * bytes, then the data id low byte and high byte; CRC little-endian at
 * offset, 8-bit counter in the byte after it. */
struct e2e_p5_config {
	uint16_t data_id;
	uint8_t len;          /* payload bytes, 3..64 */
	uint16_t offset_bits; /* a multiple of 8; default 0 */
};

#define E2E_P5_COUNTER_MOD 256u

int e2e_p5_validate(const struct e2e_p5_config *cfg);
int e2e_p5_protect(const struct e2e_p5_config *cfg, uint8_t *data, size_t len, uint8_t counter);
enum e2e_status e2e_p5_check(const struct e2e_p5_config *cfg, const uint8_t *data, size_t len,
			     uint8_t *ret_counter);

/* ---- Toyota: last byte = (len + (id & 0xFF) + (id >> 8) + data[0..len-2]) & 0xFF,
 * for standard (11-bit) ids and len 1..8. */
uint8_t e2e_toyota_checksum(uint16_t id, const uint8_t *data, size_t len);
int e2e_toyota_protect(uint16_t id, uint8_t *data, size_t len);
enum e2e_status e2e_toyota_check(uint16_t id, const uint8_t *data, size_t len);

/* ---- One message's protection, as a configuration names it (E2E=). */
enum e2e_profile {
	E2E_PROFILE_NONE,
	E2E_PROFILE_1,      /* CRC-8 SAE J1850 in byte 0, 4-bit counter low nibble of byte 1 */
	E2E_PROFILE_2,      /* CRC8H2F in byte 0, counter low nibble of byte 1, data-ID byte */
	E2E_PROFILE_5,      /* CRC-16 in bytes 0-1, 8-bit counter in byte 2 */
	E2E_PROFILE_TOYOTA, /* byte-sum checksum in the last byte, no counter */
	E2E_PROFILE_X_MAX,
	E2E_PROFILE_INVALID = -1
};

struct e2e_protection {
	enum e2e_profile profile;
	union {
		struct e2e_p1_config p1;
		struct e2e_p2_config p2;
		struct e2e_p5_config p5;
	};
};

/* "none", "profile1", "profile2", "profile5", "toyota": what a configuration
 * file says (E2E=); "(invalid)" for anything else. */
const char *e2e_profile_name(enum e2e_profile p);
/* The profile of a name above, in any case; E2E_PROFILE_INVALID if none. */
enum e2e_profile e2e_profile_from_name(const char *name);
/* The counter's modulus (15, 16, 256), or 0 for a profile without a counter. */
unsigned e2e_profile_counter_modulus(enum e2e_profile p);
int e2e_protection_validate(const struct e2e_protection *p);

/* Check a received payload. *ret_counter (may be NULL) gets the counter if
 * the profile has one and the check passed. NONE always passes. id is used
 * by E2E_PROFILE_TOYOTA only. */
enum e2e_status e2e_check(const struct e2e_protection *p, uint32_t id, const uint8_t *data,
			  size_t len, uint8_t *ret_counter);
/* Protect an outgoing payload (counter ignored by NONE and TOYOTA). */
int e2e_protect(const struct e2e_protection *p, uint32_t id, uint8_t *data, size_t len,
		uint8_t counter);

/* ---- Alive-counter supervision, one per message. */
struct e2e_alive_config {
	uint16_t modulus;       /* counter values 0..modulus-1 (15, 16 or 256 above), 2..256 */
	uint16_t max_delta;     /* the largest step still accepted: 1 = no frame may be lost */
	uint16_t recover_frames; /* good steps reported RECOVERING after a fault (or the first
				  * frame) before the next one is usable again; 0 = at once */
};

enum e2e_alive_status {
	E2E_ALIVE_OK,             /* counter advanced by 1: usable */
	E2E_ALIVE_SKIPPED,        /* advanced by 2..max_delta (frames lost): usable */
	E2E_ALIVE_FIRST,          /* first frame since init/reset: not usable yet */
	E2E_ALIVE_REPEATED,       /* same counter as the last frame: no new data, a fault */
	E2E_ALIVE_WRONG_SEQUENCE, /* advanced by more than max_delta: a fault */
	E2E_ALIVE_BAD_COUNTER,    /* counter >= modulus: a fault */
	E2E_ALIVE_RECOVERING,     /* a good step, one of the recover_frames after a fault: not usable */
	E2E_ALIVE_X_MAX,
	E2E_ALIVE_INVALID = -1
};

struct e2e_alive {
	struct e2e_alive_config cfg;
	bool have_last;
	uint16_t last;
	uint16_t good_run; /* good steps since the last fault, up to recover_frames */
	/* counters for the daemon's statistics */
	uint64_t n_frames, n_ok, n_skipped, n_lost, n_first, n_repeated, n_wrong_sequence,
		n_bad_counter, n_recovering;
};

const char *e2e_alive_status_name(enum e2e_alive_status s);
bool e2e_alive_usable(enum e2e_alive_status s);

/* -EINVAL for a bad configuration (modulus outside 2..256, max_delta 0 or
 * >= modulus). */
int e2e_alive_init(struct e2e_alive *a, const struct e2e_alive_config *cfg);
/* Forget the last counter (after a timeout): the next frame is FIRST. */
void e2e_alive_reset(struct e2e_alive *a);
/* Judge the counter of the next frame that passed its CRC check. *ret_lost
 * (may be NULL) gets the number of frames missing before it (SKIPPED,
 * WRONG_SEQUENCE, and RECOVERING after a skip), else 0. */
enum e2e_alive_status e2e_alive_update(struct e2e_alive *a, uint16_t counter, uint16_t *ret_lost);

#endif
