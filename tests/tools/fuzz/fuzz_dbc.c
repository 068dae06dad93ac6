/* Fuzz target: the DBC parser on any text. Oracles: a success leaves tables that agree with
 * themselves (every message found by its id, every reference inside its table); a failure says
 * where and leaves the database empty; parsing into a database that held another file gives
 * exactly what parsing into a fresh one gives (a reload keeps nothing of the previous file). */
#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz.h"
#include "gripd/dbc.h"

/* A small file that fills every table a parse fills (nodes with comments,
 * messages and signals with comments, values, multiplexer ranges, the
 * global comment), parsed before each input into the reused database. */
static const char dirty_dbc[] =
	"VERSION \"dirty\"\n"
	"BU_: ECU1 ECU2\n"
	"BO_ 256 M1: 8 ECU1\n"
	" SG_ MUX M : 0|4@1+ (1,0) [0|15] \"\" ECU2\n"
	" SG_ SUB m1M : 4|4@1+ (1,0) [0|15] \"\" ECU2\n"
	" SG_ S1 m2 : 8|16@1- (0.5,-3) [-10|10] \"deg/s\" ECU2\n"
	"BO_ 2147483904 M2: 64 ECU2\n"
	" SG_ F : 0|32@0+ (2,1) [0|100] \"km/h\" ECU1\n"
	"CM_ \"global comment\";\n"
	"CM_ BU_ ECU1 \"node comment\";\n"
	"CM_ BO_ 256 \"message comment\";\n"
	"CM_ SG_ 256 S1 \"signal comment\";\n"
	"BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n"
	"BA_DEF_DEF_ \"GenMsgCycleTime\" 20;\n"
	"BA_ \"GenMsgCycleTime\" BO_ 256 10;\n"
	"VAL_ 256 MUX 0 \"zero\" 1 \"one\" 2 \"two\";\n"
	"SG_MUL_VAL_ 256 S1 SUB 2-3, 5-7;\n";

static struct dbc fresh, reused;

static void check_tables(const struct dbc *db)
{
	FUZZ_CHECK(db->n_messages <= DBC_MAX_MESSAGES && db->n_signals <= DBC_MAX_SIGNALS &&
		   db->n_values <= DBC_MAX_VALUES && db->n_nodes <= DBC_MAX_NODES &&
		   db->n_ranges <= DBC_MAX_MUX_RANGES && db->pool_used <= DBC_POOL_BYTES,
		   "a count past its table");
	FUZZ_CHECK(db->comment < db->pool_used, "global comment outside the pool");
	for (uint32_t i = 0; i < db->n_messages; i++) {
		const struct dbc_message *m = &db->messages[i];
		uint32_t can_id = m->id | (m->extended ? DBC_ID_EXTENDED : 0u);
		const struct dbc_message *found = dbc_find_message(db, can_id);

		FUZZ_CHECK(found && found->id == m->id && found->extended == m->extended,
			   "message %s (id %u) not found by its id", m->name, m->id);
		FUZZ_CHECK(dbc_find_message_by_name(db, m->name) != NULL, "message %s not found by name", m->name);
		FUZZ_CHECK(m->length <= DBC_MAX_PAYLOAD, "message %s: %u bytes", m->name, m->length);
		FUZZ_CHECK((uint32_t)m->first_signal + m->n_signals <= db->n_signals,
			   "message %s: signals past the table", m->name);
		FUZZ_CHECK(m->multiplexer < (int32_t)db->n_signals, "message %s: multiplexer past the table", m->name);
		FUZZ_CHECK(m->comment < db->pool_used, "message %s: comment outside the pool", m->name);
		for (uint32_t k = 0; k < m->n_signals; k++)
			FUZZ_CHECK(db->signals[m->first_signal + k].message == i,
				   "signal %s of message %s points elsewhere", db->signals[m->first_signal + k].name, m->name);
	}
	for (uint32_t i = 0; i < db->n_signals; i++) {
		const struct dbc_signal *s = &db->signals[i];

		FUZZ_CHECK(s->length >= 1 && s->length <= DBC_MAX_SIGNAL_BITS, "signal %s: %u bits", s->name, s->length);
		FUZZ_CHECK(s->message < db->n_messages, "signal %s: message past the table", s->name);
		FUZZ_CHECK(s->mux_parent < (int32_t)db->n_signals, "signal %s: multiplexer past the table", s->name);
		FUZZ_CHECK((uint64_t)s->first_value + s->n_values <= db->n_values, "signal %s: values past the table", s->name);
		FUZZ_CHECK((uint64_t)s->first_range + s->n_ranges <= db->n_ranges, "signal %s: ranges past the table", s->name);
		FUZZ_CHECK(s->unit < db->pool_used && s->receivers < db->pool_used && s->comment < db->pool_used,
			   "signal %s: text outside the pool", s->name);
		FUZZ_CHECK(dbc_signal_message(db, s) == &db->messages[s->message], "signal %s: wrong message", s->name);
	}
	for (uint32_t i = 0; i < db->n_values; i++)
		FUZZ_CHECK(db->values[i].text < db->pool_used, "value %u: text outside the pool", i);
	for (uint32_t i = 0; i < db->n_nodes; i++)
		FUZZ_CHECK(db->nodes[i].comment < db->pool_used, "node %s: comment outside the pool", db->nodes[i].name);
}

/* Everything a parse fills, compared entry by entry (names as strings: the
 * bytes after a name's NUL are not the parser's to clear). */
static void check_same(const struct dbc *a, const struct dbc *b)
{
	FUZZ_CHECK(a->n_messages == b->n_messages && a->n_signals == b->n_signals && a->n_values == b->n_values &&
		   a->n_nodes == b->n_nodes && a->n_ranges == b->n_ranges && a->pool_used == b->pool_used &&
		   a->n_ignored == b->n_ignored && a->comment == b->comment,
		   "a reused database's counts differ from a fresh one's");
	FUZZ_CHECK(memcmp(a->pool, b->pool, a->pool_used) == 0, "a reused database's text pool differs");
	for (uint32_t i = 0; i < a->n_messages; i++) {
		const struct dbc_message *x = &a->messages[i], *y = &b->messages[i];

		FUZZ_CHECK(strcmp(x->name, y->name) == 0 && strcmp(x->transmitter, y->transmitter) == 0 &&
			   x->id == y->id && x->extended == y->extended && x->fd == y->fd && x->length == y->length &&
			   x->first_signal == y->first_signal && x->n_signals == y->n_signals &&
			   x->multiplexer == y->multiplexer && x->cycle_time_ms == y->cycle_time_ms &&
			   x->comment == y->comment && x->line == y->line,
			   "message %s differs when parsed into a reused database", x->name);
		FUZZ_CHECK(a->by_id[i] == b->by_id[i], "by_id[%u] differs in a reused database", i);
	}
	for (uint32_t i = 0; i < a->n_signals; i++) {
		const struct dbc_signal *x = &a->signals[i], *y = &b->signals[i];

		FUZZ_CHECK(strcmp(x->name, y->name) == 0 && x->message == y->message && x->start_bit == y->start_bit &&
			   x->length == y->length && x->byte_order == y->byte_order && x->value_type == y->value_type &&
			   x->mux_kind == y->mux_kind && x->is_signed == y->is_signed && x->mux_value == y->mux_value &&
			   x->mux_parent == y->mux_parent && x->first_range == y->first_range &&
			   x->n_ranges == y->n_ranges && x->n_values == y->n_values && x->first_value == y->first_value &&
			   memcmp(&x->factor, &y->factor, sizeof(x->factor)) == 0 &&
			   memcmp(&x->offset, &y->offset, sizeof(x->offset)) == 0 &&
			   memcmp(&x->minimum, &y->minimum, sizeof(x->minimum)) == 0 &&
			   memcmp(&x->maximum, &y->maximum, sizeof(x->maximum)) == 0 && x->unit == y->unit &&
			   x->receivers == y->receivers && x->comment == y->comment && x->line == y->line,
			   "signal %s differs when parsed into a reused database", x->name);
	}
	for (uint32_t i = 0; i < a->n_values; i++)
		FUZZ_CHECK(a->values[i].raw == b->values[i].raw && a->values[i].text == b->values[i].text,
			   "value %u differs when parsed into a reused database", i);
	for (uint32_t i = 0; i < a->n_nodes; i++)
		FUZZ_CHECK(strcmp(a->nodes[i].name, b->nodes[i].name) == 0 && a->nodes[i].comment == b->nodes[i].comment,
			   "node %s differs when parsed into a reused database", a->nodes[i].name);
	for (uint32_t i = 0; i < a->n_ranges; i++)
		FUZZ_CHECK(a->ranges[i].lo == b->ranges[i].lo && a->ranges[i].hi == b->ranges[i].hi,
			   "mux range %u differs when parsed into a reused database", i);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct diag err, err2;
	const char *text = (const char *)data;
	int r, r2;

	memset(&fresh, 0, sizeof(fresh));
	r = dbc_parse_buffer(&fresh, text, size, "fuzz.dbc", &err);
	if (r < 0) {
		char msg[512];

		FUZZ_CHECK(err.code == r, "error code %d but returned %d", err.code, r);
		FUZZ_CHECK(err.msg[0] != '\0', "error %d without a message", r);
		FUZZ_CHECK(r == -ENOMEM || err.line >= 1, "error %d without a line: %s", r, err.msg);
		FUZZ_CHECK(fresh.n_messages == 0 && fresh.n_signals == 0 && fresh.n_nodes == 0,
			   "a failed parse left tables filled");
		FUZZ_CHECK(diag_format(&err, msg, sizeof(msg)) > 0, "empty error text");
	} else {
		FUZZ_CHECK(r == 0, "dbc_parse_buffer returned %d", r);
		check_tables(&fresh);
	}

	if (dbc_parse_buffer(&reused, dirty_dbc, sizeof(dirty_dbc) - 1, "dirty.dbc", NULL) != 0)
		fuzz_fail(__FILE__, __LINE__, "the harness's own DBC does not parse");
	r2 = dbc_parse_buffer(&reused, text, size, "fuzz.dbc", &err2);
#ifdef GRIPD_FUZZ_TWIN
	if (r2 == 0 && reused.n_signals > 0)
		reused.signals[0].comment++; /* the twin: a stale comment must be caught */
#endif
	FUZZ_CHECK(r2 == r, "returned %d into a reused database, %d into a fresh one", r2, r);
	if (r == 0)
		check_same(&fresh, &reused);
	else
		FUZZ_CHECK(err.line == err2.line && err.column == err2.column && strcmp(err.msg, err2.msg) == 0,
			   "another error into a reused database: %u:%u %s / %u:%u %s", (unsigned)err.line, err.column,
			   err.msg, (unsigned)err2.line, err2.column, err2.msg);
	return 0;
}
