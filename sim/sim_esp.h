/* The ESP's three messages of gripd's DBC (dbc/gripd.dbc, DBC-SPEC.md),
 * encoded with the project's codec and protected with E2E profile 2. */
#ifndef SIM_ESP_H
#define SIM_ESP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/dbc.h"
#include "gripd/e2e.h"

enum sim_msg { SIM_MSG_WHEEL_SPEEDS, SIM_MSG_DYNAMICS, SIM_MSG_STEERING, SIM_MSG_N };

enum sim_sig {
	SIM_SIG_WS_FL, SIM_SIG_WS_FR, SIM_SIG_WS_RL, SIM_SIG_WS_RR,
	SIM_SIG_DYN_QBIT_YAW, SIM_SIG_DYN_QBIT_AY, SIM_SIG_DYN_QBIT_AX,
	SIM_SIG_DYN_YAW_RATE, SIM_SIG_DYN_AY, SIM_SIG_DYN_AX,
	SIM_SIG_STR_QBIT_SWA, SIM_SIG_STR_SWA, SIM_SIG_STR_SWA_SPEED,
	SIM_SIG_STR_BRAKE_PRESSURE, SIM_SIG_STR_BRAKE_ACTIVE,
	SIM_SIG_N
};

#define SIM_ESP_DLC 8
#define SIM_ESP_NA_TEXT "not available" /* the VAL_ text of the "not available" raw value */

/* What the simulator needs to know that the DBC does not say. */
struct sim_esp_message {
	const char *name;   /* as in the DBC */
	uint32_t id;        /* as DBC-SPEC.md fixes it (checked against the DBC) */
	int phase_us;       /* offset within the cycle at which the ESP sends it */
};

/* The DBC's view of one signal, found at start-up. */
struct sim_esp_sig {
	const struct dbc_signal *sig;
	bool has_na;
	int64_t na_raw;
	int64_t raw_min, raw_max;
};

struct sim_esp {
	const struct dbc *db;
	const struct dbc_message *msg[SIM_MSG_N];
	int cycle_us[SIM_MSG_N];               /* GenMsgCycleTime */
	struct e2e_protection e2e[SIM_MSG_N];
	struct sim_esp_sig sig[SIM_SIG_N];
};

const struct sim_esp_message *sim_esp_message(enum sim_msg m);
const char *sim_esp_signal_name(enum sim_sig s);
enum sim_msg sim_esp_signal_msg(enum sim_sig s);
/* The signal called name: its index, or -ENOENT. */
int sim_esp_signal_find(const char *name);
/* The message with CAN id: its index, or -ENOENT. */
int sim_esp_message_find(uint32_t id);

/* gripd's DBC as built into the program (dbc/gripd.dbc at build time), or
 * the file at path: 0, or the negative errno of the parser with *err filled. */
int sim_esp_load_dbc(struct dbc *db, const char *path, struct diag *err);
/* Find the messages and signals in db (which must outlive e) and set up
 * their E2E protection: 0, or -EINVAL with a message in err (a message or
 * signal missing, another id, length or cycle than DBC-SPEC.md's). */
int sim_esp_init(struct sim_esp *e, const struct dbc *db, char *err, size_t err_size);

/* Physical value to raw, rounded by the codec to the signal's resolution,
 * saturated to its field and kept off the "not available" code.
 * *ret_saturated tells (may be NULL). */
int64_t sim_esp_quantise(const struct sim_esp *e, enum sim_sig s, double phys, bool *ret_saturated);
/* Physical value of a raw value. */
double sim_esp_physical(const struct sim_esp *e, enum sim_sig s, int64_t raw);
/* Pack the raw values of m's signals, the alive counter and the CRC. */
void sim_esp_pack(const struct sim_esp *e, enum sim_msg m, const int64_t raw[SIM_SIG_N], uint8_t counter,
		  uint8_t data[SIM_ESP_DLC]);
/* E2E profile 2 check of a frame of m: 1 good, 0 bad. */
int sim_esp_check(const struct sim_esp *e, enum sim_msg m, const uint8_t data[SIM_ESP_DLC]);

#endif
