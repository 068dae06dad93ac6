/* ESP frames through gripd's own DBC: codec_ for the signals, e2e_ for the
 * profile 2 CRC and alive counter (DBC-SPEC.md). */
#include "sim_esp.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gripd/codec.h"
#include "sim_dbc_text.h"

static const struct sim_esp_message messages[SIM_MSG_N] = {
	[SIM_MSG_WHEEL_SPEEDS] = {"ESP_WHEEL_SPEEDS", 0x0B0, 0},
	[SIM_MSG_DYNAMICS] = {"ESP_DYNAMICS", 0x0B1, 2000},
	[SIM_MSG_STEERING] = {"ESP_STEERING", 0x0B2, 5000},
};

static const struct {
	const char *name;
	enum sim_msg msg;
} signals[SIM_SIG_N] = {
	[SIM_SIG_WS_FL] = {"ESP_WS_FL", SIM_MSG_WHEEL_SPEEDS},
	[SIM_SIG_WS_FR] = {"ESP_WS_FR", SIM_MSG_WHEEL_SPEEDS},
	[SIM_SIG_WS_RL] = {"ESP_WS_RL", SIM_MSG_WHEEL_SPEEDS},
	[SIM_SIG_WS_RR] = {"ESP_WS_RR", SIM_MSG_WHEEL_SPEEDS},
	[SIM_SIG_DYN_QBIT_YAW] = {"ESP_DYN_QBIT_YAW", SIM_MSG_DYNAMICS},
	[SIM_SIG_DYN_QBIT_AY] = {"ESP_DYN_QBIT_AY", SIM_MSG_DYNAMICS},
	[SIM_SIG_DYN_QBIT_AX] = {"ESP_DYN_QBIT_AX", SIM_MSG_DYNAMICS},
	[SIM_SIG_DYN_YAW_RATE] = {"ESP_DYN_YAW_RATE", SIM_MSG_DYNAMICS},
	[SIM_SIG_DYN_AY] = {"ESP_DYN_AY", SIM_MSG_DYNAMICS},
	[SIM_SIG_DYN_AX] = {"ESP_DYN_AX", SIM_MSG_DYNAMICS},
	[SIM_SIG_STR_QBIT_SWA] = {"ESP_STR_QBIT_SWA", SIM_MSG_STEERING},
	[SIM_SIG_STR_SWA] = {"ESP_STR_SWA", SIM_MSG_STEERING},
	[SIM_SIG_STR_SWA_SPEED] = {"ESP_STR_SWA_SPEED", SIM_MSG_STEERING},
	[SIM_SIG_STR_BRAKE_PRESSURE] = {"ESP_STR_BRAKE_PRESSURE", SIM_MSG_STEERING},
	[SIM_SIG_STR_BRAKE_ACTIVE] = {"ESP_STR_BRAKE_ACTIVE", SIM_MSG_STEERING},
};

#define CYCLE_US 10000 /* DBC-SPEC.md: every ESP message every 10 ms */

const struct sim_esp_message *sim_esp_message(enum sim_msg m)
{
	return &messages[m];
}

const char *sim_esp_signal_name(enum sim_sig s)
{
	return signals[s].name;
}

enum sim_msg sim_esp_signal_msg(enum sim_sig s)
{
	return signals[s].msg;
}

int sim_esp_signal_find(const char *name)
{
	for (int i = 0; i < SIM_SIG_N; i++)
		if (strcmp(signals[i].name, name) == 0)
			return i;
	return -ENOENT;
}

int sim_esp_message_find(uint32_t id)
{
	for (int i = 0; i < SIM_MSG_N; i++)
		if (messages[i].id == id)
			return i;
	return -ENOENT;
}

int sim_esp_load_dbc(struct dbc *db, const char *path, struct diag *err)
{
	if (path)
		return dbc_parse_file(db, path, err);
	return dbc_parse_buffer(db, sim_dbc_text, sim_dbc_text_len, "gripd.dbc (built in)", err);
}

int sim_esp_init(struct sim_esp *e, const struct dbc *db, char *err, size_t err_size)
{
	struct sim_esp t;
	memset(&t, 0, sizeof(t));
	t.db = db;
	for (int m = 0; m < SIM_MSG_N; m++) {
		const struct dbc_message *msg = dbc_find_message_by_name(db, messages[m].name);
		if (!msg) {
			snprintf(err, err_size, "DBC has no message %s", messages[m].name);
			return -EINVAL;
		}
		if (msg->id != messages[m].id || msg->extended || msg->length != SIM_ESP_DLC ||
		    msg->cycle_time_ms * 1000 != CYCLE_US) {
			snprintf(err, err_size, "DBC line %u: %s is 0x%03X, %u bytes, %d ms; DBC-SPEC.md says 0x%03X, 8 bytes, 10 ms",
				 (unsigned)msg->line, msg->name, (unsigned)msg->id, (unsigned)msg->length,
				 (int)msg->cycle_time_ms, (unsigned)messages[m].id);
			return -EINVAL;
		}
		t.msg[m] = msg;
		t.cycle_us[m] = msg->cycle_time_ms * 1000;
		t.e2e[m].profile = E2E_PROFILE_2;
		e2e_p2_config_single(&t.e2e[m].p2, (uint8_t)(msg->id & 0xFFu), SIM_ESP_DLC);
	}
	for (int s = 0; s < SIM_SIG_N; s++) {
		const struct dbc_signal *sig = dbc_find_signal(db, t.msg[signals[s].msg], signals[s].name);
		if (!sig) {
			snprintf(err, err_size, "DBC message %s has no signal %s", messages[signals[s].msg].name,
				 signals[s].name);
			return -EINVAL;
		}
		if (sig->value_type != DBC_VALUE_INTEGER || sig->length > 32 || sig->offset != 0.0) {
			snprintf(err, err_size, "DBC line %u: %s is not an integer signal without offset",
				 (unsigned)sig->line, sig->name);
			return -EINVAL;
		}
		struct sim_esp_sig *g = &t.sig[s];
		g->sig = sig;
		g->raw_min = sig->is_signed ? -((int64_t)1 << (sig->length - 1)) : 0;
		g->raw_max = sig->is_signed ? ((int64_t)1 << (sig->length - 1)) - 1 : ((int64_t)1 << sig->length) - 1;
		g->has_na = dbc_value_raw(db, sig, SIM_ESP_NA_TEXT, &g->na_raw) == 0;
	}
	*e = t;
	return 0;
}

int64_t sim_esp_quantise(const struct sim_esp *e, enum sim_sig s, double phys, bool *ret_saturated)
{
	const struct sim_esp_sig *g = &e->sig[s];
	uint64_t bits;
	int rc = codec_to_bits(g->sig, phys, &bits);
	int64_t raw;
	if (rc < 0) /* NaN: the lowest value */
		raw = g->raw_min;
	else
		raw = (int64_t)codec_raw_value(g->sig, bits);
	bool sat = rc != 0;
	if (g->has_na && raw == g->na_raw) {
		raw += raw == g->raw_max ? -1 : 1;
		sat = true;
	}
	if (ret_saturated)
		*ret_saturated = sat;
	return raw;
}

double sim_esp_physical(const struct sim_esp *e, enum sim_sig s, int64_t raw)
{
	return (double)raw * e->sig[s].sig->factor + e->sig[s].sig->offset;
}

void sim_esp_pack(const struct sim_esp *e, enum sim_msg m, const int64_t raw[SIM_SIG_N], uint8_t counter,
		  uint8_t data[SIM_ESP_DLC])
{
	memset(data, 0, SIM_ESP_DLC);
	for (int s = 0; s < SIM_SIG_N; s++) {
		if (signals[s].msg != m)
			continue;
		int rc = codec_put_bits(e->sig[s].sig, (uint64_t)raw[s], data, SIM_ESP_DLC);
		(void)rc; /* every signal lies inside the 8 bytes (checked by sim_esp_init's length check) */
	}
	e2e_protect(&e->e2e[m], e->msg[m]->id, data, SIM_ESP_DLC, counter);
}

int sim_esp_check(const struct sim_esp *e, enum sim_msg m, const uint8_t data[SIM_ESP_DLC])
{
	return e2e_check(&e->e2e[m], e->msg[m]->id, data, SIM_ESP_DLC, NULL) == E2E_OK;
}
