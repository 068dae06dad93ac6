/* dbc-dump: decode random payloads and encode given values with gripd's DBC codec, for cross-checks. */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gripd/codec.h"
#include "gripd/dbc.h"

static uint64_t rng_state;

/* xorshift64*: a reproducible stream from the printed seed */
static uint64_t rng_next(void)
{
	rng_state ^= rng_state >> 12;
	rng_state ^= rng_state << 25;
	rng_state ^= rng_state >> 27;
	return rng_state * UINT64_C(2685821657736338717);
}

static uint32_t can_id(const struct dbc_message *m)
{
	return m->id | (m->extended ? DBC_ID_EXTENDED : 0u);
}

static void print_hex(const uint8_t *data, size_t n)
{
	for (size_t i = 0; i < n; i++)
		printf("%02X", data[i]);
	if (n == 0)
		printf("-");
}

static int info(const struct dbc *db)
{
	uint32_t fd = 0, mux = 0, flt = 0, moto = 0, sgn = 0, ext = 0;
	for (uint32_t i = 0; i < db->n_messages; i++) {
		fd += db->messages[i].fd;
		ext += db->messages[i].extended;
	}
	for (uint32_t i = 0; i < db->n_signals; i++) {
		const struct dbc_signal *s = &db->signals[i];
		mux += s->mux_kind != DBC_MUX_NONE;
		flt += s->value_type != DBC_VALUE_INTEGER;
		moto += s->byte_order == DBC_MOTOROLA;
		sgn += s->is_signed;
	}
	printf("messages %" PRIu32 " (extended %" PRIu32 ", fd %" PRIu32 ")\n", db->n_messages, ext, fd);
	printf("signals %" PRIu32 " (motorola %" PRIu32 ", signed %" PRIu32 ", float %" PRIu32 ", mux %" PRIu32 ")\n",
	       db->n_signals, moto, sgn, flt, mux);
	printf("values %" PRIu32 " nodes %" PRIu32 " ranges %" PRIu32 " pool %" PRIu32 " ignored %" PRIu32 "\n",
	       db->n_values, db->n_nodes, db->n_ranges, db->pool_used, db->n_ignored);
	uint32_t most = 0;
	for (uint32_t i = 0; i < db->n_messages; i++)
		if (db->messages[i].n_signals > most)
			most = db->messages[i].n_signals;
	printf("most signals in a message %" PRIu32 "\n", most);
	for (uint32_t i = 0; i < db->n_messages; i++) {
		const struct dbc_message *m = &db->messages[i];
		printf("M %" PRIX32 " %s %u cycle %" PRId32 " fd %d signals %u\n", can_id(m), m->name, m->length,
		       m->cycle_time_ms, m->fd, m->n_signals);
		for (uint32_t k = m->first_signal; k < (uint32_t)m->first_signal + m->n_signals; k++) {
			const struct dbc_signal *s = &db->signals[k];
			printf("S %" PRIX32 " %s %u %u %s %s %u %.17g %.17g %.17g %.17g %s", can_id(m), s->name,
			       s->start_bit, s->length, s->byte_order == DBC_INTEL ? "intel" : "motorola",
			       s->is_signed ? "signed" : "unsigned", s->value_type, s->factor, s->offset,
			       s->minimum, s->maximum, s->mux_parent >= 0 ? db->signals[s->mux_parent].name : "-");
			if (s->n_ranges)
				for (uint32_t r = s->first_range; r < s->first_range + s->n_ranges; r++)
					printf("%s%" PRIu64 "-%" PRIu64, r == s->first_range ? " " : ",",
					       db->ranges[r].lo, db->ranges[r].hi);
			else if (s->mux_parent >= 0)
				printf(" %" PRIu64 "-%" PRIu64, s->mux_value, s->mux_value);
			else
				printf(" -");
			printf(" values %u unit ", s->n_values);
			print_hex((const uint8_t *)dbc_text(db, s->unit), strlen(dbc_text(db, s->unit)));
			printf("\n");
		}
	}
	return 0;
}

/* D <id> <payload> name=value ... for the signals the payload carries;
 * S <id> <payload> when the frame is shorter than its message (refused). */
static int print_decoded(const struct dbc *db, const struct dbc_message *m, const uint8_t *data, size_t len)
{
	if (len < m->length) {
		double v;
		if (m->n_signals && codec_decode(db, &db->signals[m->first_signal], data, len, &v) != -EMSGSIZE) {
			fprintf(stderr, "dbc-dump: %s: a %zu-byte frame was not refused\n", m->name, len);
			return -1;
		}
		printf("S %" PRIX32 " ", can_id(m));
		print_hex(data, len);
		printf("\n");
		return 0;
	}
	printf("D %" PRIX32 " ", can_id(m));
	print_hex(data, len);
	for (uint32_t s = m->first_signal; s < (uint32_t)m->first_signal + m->n_signals; s++) {
		double v;
		int r = codec_decode(db, &db->signals[s], data, len, &v);
		if (r == -ENODATA)
			continue;
		if (r < 0) {
			fprintf(stderr, "dbc-dump: %s.%s: %s\n", m->name, db->signals[s].name, strerror(-r));
			return -1;
		}
		printf(" %s=%.17g", db->signals[s].name, v);
	}
	printf("\n");
	return 0;
}

/* stdin: <id> <payload hex> per line (a recording); stdout as print_decoded,
 * or U <id> for an id the DBC does not describe. */
static int frames(const struct dbc *db)
{
	char line[512];
	uint8_t data[DBC_MAX_PAYLOAD];
	while (fgets(line, sizeof(line), stdin)) {
		char *save = NULL;
		char *id_s = strtok_r(line, " \t\r\n", &save);
		char *hex = strtok_r(NULL, " \t\r\n", &save);
		if (!id_s)
			continue;
		uint32_t id = (uint32_t)strtoul(id_s, NULL, 16);
		size_t len = 0;
		for (const char *h = hex ? hex : ""; h[0] && h[1] && len < sizeof(data); h += 2) {
			unsigned byte;
			if (sscanf(h, "%2x", &byte) != 1)
				break;
			data[len++] = (uint8_t)byte;
		}
		const struct dbc_message *m = dbc_find_message(db, id);
		if (!m) {
			printf("U %" PRIX32 "\n", id);
			continue;
		}
		if (print_decoded(db, m, data, len) < 0)
			return 1;
	}
	return 0;
}

/* D <id> <payload> name=value ... for count random payloads of every message */
static int decode(const struct dbc *db, unsigned count)
{
	uint8_t data[DBC_MAX_PAYLOAD];
	for (uint32_t i = 0; i < db->n_messages; i++) {
		const struct dbc_message *m = &db->messages[i];
		for (unsigned c = 0; c < count; c++) {
			for (size_t b = 0; b < m->length; b++)
				data[b] = (uint8_t)(rng_next() >> 56);
			if (print_decoded(db, m, data, m->length) < 0)
				return 1;
		}
	}
	return 0;
}

/* stdin: <id> name=value ...; stdout: E <id> <payload> [saturated=name,...] */
static int encode(const struct dbc *db)
{
	char line[65536];
	uint8_t data[DBC_MAX_PAYLOAD];
	while (fgets(line, sizeof(line), stdin)) {
		char *save = NULL;
		char *tok = strtok_r(line, " \t\r\n", &save);
		if (!tok)
			continue;
		uint32_t id = (uint32_t)strtoul(tok, NULL, 16);
		const struct dbc_message *m = dbc_find_message(db, id);
		if (!m) {
			fprintf(stderr, "dbc-dump: no message %s\n", tok);
			return 1;
		}
		memset(data, 0, sizeof(data));
		char sat[8192] = "";
		size_t sat_n = 0;
		while ((tok = strtok_r(NULL, " \t\r\n", &save))) {
			char *eq = strchr(tok, '=');
			if (!eq) {
				fprintf(stderr, "dbc-dump: expected name=value, not %s\n", tok);
				return 1;
			}
			*eq = '\0';
			const struct dbc_signal *s = dbc_find_signal(db, m, tok);
			if (!s) {
				fprintf(stderr, "dbc-dump: no signal %s in %s\n", tok, m->name);
				return 1;
			}
			int r = codec_encode(db, s, strtod(eq + 1, NULL), data, m->length);
			if (r < 0) {
				fprintf(stderr, "dbc-dump: %s.%s: %s\n", m->name, tok, strerror(-r));
				return 1;
			}
			if (r == CODEC_SATURATED)
				sat_n += (size_t)snprintf(sat + sat_n, sizeof(sat) - sat_n, "%s%s",
							  sat_n ? "," : "", tok);
			if (sat_n >= sizeof(sat))
				sat_n = sizeof(sat) - 1;
		}
		printf("E %" PRIX32 " ", id);
		print_hex(data, m->length);
		if (sat_n)
			printf(" saturated=%s", sat);
		printf("\n");
	}
	return 0;
}

int main(int argc, char **argv)
{
	if (argc < 3) {
		fprintf(stderr, "usage: dbc-dump FILE info | decode COUNT SEED | encode < requests | frames < recording\n");
		return 2;
	}
	static struct dbc db;
	struct diag err;
	int r = dbc_parse_file(&db, argv[1], &err);
	if (r < 0) {
		char msg[512];
		diag_format(&err, msg, sizeof(msg));
		fprintf(stderr, "dbc-dump: %s\n", msg);
		return 1;
	}
	if (strcmp(argv[2], "info") == 0)
		return info(&db);
	if (strcmp(argv[2], "decode") == 0 && argc == 5) {
		/* splitmix64 of the seed: every seed its own non-zero state */
		uint64_t z = strtoull(argv[4], NULL, 0) + UINT64_C(0x9E3779B97F4A7C15);
		z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
		z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
		rng_state = (z ^ (z >> 31)) | 1u;
		return decode(&db, (unsigned)strtoul(argv[3], NULL, 0));
	}
	if (strcmp(argv[2], "encode") == 0)
		return encode(&db);
	if (strcmp(argv[2], "frames") == 0)
		return frames(&db);
	fprintf(stderr, "dbc-dump: unknown mode %s\n", argv[2]);
	return 2;
}
