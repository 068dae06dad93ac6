/* DBC database: parse a CAN description file at start-up into fixed tables. */
#ifndef GRIPD_DBC_H
#define GRIPD_DBC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/diag.h"

/* Table maxima. Sized for the largest real file the project meets, opendbc's
 * VW MQB DBC: 113 messages, 1348 signals (41 in one message), 641 value-table
 * entries, 18 nodes and 29667 bytes of text (units, receivers, comments,
 * value texts) as this parser stores them. Each maximum is at least 1.5 times
 * that (messages 2.3, signals 1.5, values 3.2, nodes 3.6, text 4.4). A file
 * that exceeds one is rejected with -ENOSPC naming the limit. */
#define DBC_MAX_MESSAGES 256
#define DBC_MAX_SIGNALS 2048
#define DBC_MAX_VALUES 2048      /* VAL_ entries, all signals together */
#define DBC_MAX_NODES 64         /* BU_ names */
#define DBC_MAX_MUX_RANGES 256   /* SG_MUL_VAL_ ranges, all signals together */
#define DBC_POOL_BYTES (128u * 1024u) /* units, receivers, comments, value texts */
#define DBC_NAME_MAX 64          /* a name's bytes including the NUL */
#define DBC_MAX_PAYLOAD 64       /* CAN FD */
#define DBC_MAX_SIGNAL_BITS 64
#define DBC_MAX_MUX_DEPTH 8      /* nested multiplexers (extended multiplexing) */

/* Bit 31 of a DBC message id (and of a SocketCAN can_id) marks an extended id. */
#define DBC_ID_EXTENDED 0x80000000u
#define DBC_ID_EXT_MASK 0x1FFFFFFFu
#define DBC_ID_STD_MASK 0x7FFu

/* Text references are byte offsets into db->pool; 0 is the empty string. */
typedef uint32_t dbc_text_ref;

enum dbc_byte_order {
	DBC_MOTOROLA = 0, /* @0: big-endian, start bit = most significant bit */
	DBC_INTEL = 1,    /* @1: little-endian, start bit = least significant bit */
	DBC_BYTE_ORDER_X_MAX,
};

enum dbc_value_type {
	DBC_VALUE_INTEGER = 0,
	DBC_VALUE_FLOAT32 = 1, /* SIG_VALTYPE_ ... : 1 */
	DBC_VALUE_FLOAT64 = 2, /* SIG_VALTYPE_ ... : 2 */
	DBC_VALUE_X_MAX,
};

enum dbc_mux_kind {
	DBC_MUX_NONE = 0,
	DBC_MUX_MULTIPLEXER,  /* M */
	DBC_MUX_MULTIPLEXED,  /* m<n> */
	DBC_MUX_BOTH,         /* m<n>M (or an M placed by SG_MUL_VAL_): multiplexed, and multiplexer of others */
	DBC_MUX_X_MAX,
};

/*
 * What the parser accepts but a user of the signal or message must refuse:
 * real files carry some of these in messages nobody reads (VW MQB and the
 * RAV4 name receivers and transmitters that their BU_ does not list), so the
 * parser records them, with where they are, instead of rejecting the file.
 * dbc_signal.flaws and dbc_message.flaws hold 1u << each.
 */
enum dbc_flaw {
	/* of a signal, all on its SG_ line */
	DBC_FLAW_FACTOR = 0,     /* factor 0, subnormal or not finite (1e-400 reads as 0, 1e999 as inf) */
	DBC_FLAW_OFFSET,         /* offset not finite */
	DBC_FLAW_RANGE,          /* minimum above maximum, or either not finite */
	DBC_FLAW_SIGNED_BIT,     /* a signed 1-bit signal: its raw values are 0 and -1 */
	DBC_FLAW_RECEIVER,       /* a receiver that BU_ does not name (Vector__XXX is no node) */
	DBC_FLAW_SIGNAL_X_MAX,
	/* of a message */
	DBC_FLAW_CLASSIC_LENGTH = DBC_FLAW_SIGNAL_X_MAX, /* over 8 bytes without a CAN FD VFrameFormat */
	DBC_FLAW_MULTIPLEXERS,   /* two multiplexers (M) that no SG_MUL_VAL_ nests */
	DBC_FLAW_TRANSMITTER,    /* a transmitter that BU_ does not name */
	DBC_FLAW_X_MAX,
	DBC_FLAW_INVALID = -1
};

#define DBC_FLAW_MESSAGE_N (DBC_FLAW_X_MAX - DBC_FLAW_SIGNAL_X_MAX)

/* A place in the file: 1-based line and byte column. */
struct dbc_where {
	uint32_t line, column;
};

struct dbc_value {
	int64_t raw;       /* raw value the text names */
	dbc_text_ref text;
};

struct dbc_mux_range {
	uint64_t lo, hi;   /* raw multiplexer values, inclusive */
};

struct dbc_signal {
	char name[DBC_NAME_MAX];
	uint16_t message;      /* index into db->messages */
	uint16_t start_bit;    /* as written in the file: LSB (Intel) or MSB (Motorola) */
	uint8_t length;        /* bits, 1..64 */
	uint8_t byte_order;    /* enum dbc_byte_order */
	uint8_t value_type;    /* enum dbc_value_type */
	uint8_t mux_kind;      /* enum dbc_mux_kind */
	bool is_signed;
	uint64_t mux_value;    /* m<n>: present when the multiplexer's raw value is n */
	int32_t mux_parent;    /* index into db->signals of its multiplexer, -1 if none */
	uint32_t first_range;  /* SG_MUL_VAL_ ranges (replace mux_value when n_ranges > 0) */
	uint16_t n_ranges;
	uint16_t n_values;     /* value-table entries, from db->values[first_value] */
	uint32_t first_value;
	double factor;         /* physical = raw * factor + offset */
	double offset;
	double minimum;        /* as written; informative, never applied */
	double maximum;
	dbc_text_ref unit;
	dbc_text_ref receivers; /* comma-separated node names */
	dbc_text_ref comment;
	uint32_t line;         /* where the SG_ line is, for the caller's messages */
	uint16_t flaws;        /* 1u << enum dbc_flaw, signal flaws only */
	uint32_t flaw_column[DBC_FLAW_SIGNAL_X_MAX]; /* where each flaw is on the SG_ line */
};

struct dbc_message {
	char name[DBC_NAME_MAX];
	char transmitter[DBC_NAME_MAX];
	uint32_t id;           /* 11- or 29-bit identifier, without DBC_ID_EXTENDED */
	bool extended;
	bool fd;               /* VFrameFormat names a CAN FD format */
	uint8_t length;        /* payload bytes, 0..64 */
	uint16_t first_signal; /* signals are db->signals[first_signal .. + n_signals) */
	uint16_t n_signals;
	int32_t multiplexer;   /* index into db->signals of the (first) root M signal, -1 if none */
	int32_t cycle_time_ms; /* GenMsgCycleTime or its BA_DEF_DEF_ default; -1 if neither */
	dbc_text_ref comment;
	uint32_t line;         /* where the BO_ line is */
	uint16_t flaws;        /* 1u << enum dbc_flaw, message flaws only */
	struct dbc_where flaw_at[DBC_FLAW_MESSAGE_N]; /* [flaw - DBC_FLAW_SIGNAL_X_MAX] */
};

struct dbc_node {
	char name[DBC_NAME_MAX];
	dbc_text_ref comment;
};

/* The whole database; signals of a message are contiguous, in file order. */
struct dbc {
	uint32_t n_messages, n_signals, n_values, n_nodes, n_ranges;
	uint32_t pool_used;
	uint32_t n_ignored;    /* CM_/BA_/VAL_/SIG_VALTYPE_ naming an undefined message or signal */
	dbc_text_ref comment;  /* first global CM_ "..." */
	struct dbc_message messages[DBC_MAX_MESSAGES];
	uint16_t by_id[DBC_MAX_MESSAGES]; /* message indices sorted by (extended, id) */
	struct dbc_signal signals[DBC_MAX_SIGNALS];
	struct dbc_value values[DBC_MAX_VALUES];
	struct dbc_node nodes[DBC_MAX_NODES];
	struct dbc_mux_range ranges[DBC_MAX_MUX_RANGES];
	char pool[DBC_POOL_BYTES];
};

_Static_assert(DBC_MAX_MESSAGES <= UINT16_MAX, "message index must fit dbc_signal.message and by_id");
_Static_assert(DBC_MAX_SIGNALS <= UINT16_MAX, "first_signal/n_signals are 16 bits");
_Static_assert(DBC_MAX_SIGNALS <= INT32_MAX, "mux_parent is a signed 32-bit index");
_Static_assert(DBC_MAX_PAYLOAD * 8 - 1 <= UINT16_MAX, "start_bit is 16 bits");
_Static_assert(DBC_MAX_SIGNAL_BITS <= UINT8_MAX, "length is 8 bits");
_Static_assert(DBC_MAX_PAYLOAD <= UINT8_MAX, "message length is 8 bits");
_Static_assert(DBC_POOL_BYTES <= UINT32_MAX, "text references are 32-bit offsets");

/* Parse a whole DBC text (len bytes, no NUL needed). name labels errors (may
 * be NULL). On success returns 0 with *db filled; on failure a negative errno
 * (-EINVAL syntax or meaning, -ENOSPC a table maximum, -ENOMEM) with *ret_err
 * (if not NULL) filled, and *db emptied: the file as given (name, or
 * "<buffer>"), the 1-based line and byte column (line 0 when no position
 * applies), the errno and "expected ..." or what is wrong; diag_format gives
 * "file:line:column: expected ...". struct dbc is about 570 KiB: give it
 * static storage or allocate it at start-up. The parser allocates about 80 KiB
 * of scratch state for the duration of the call (start-up only) and reads
 * numbers with strtod, so LC_NUMERIC must be "C" (the default). Signals may
 * overlap (real files have such signals); references to undefined messages
 * or signals in CM_, BA_, VAL_ and SIG_VALTYPE_ are skipped and counted in
 * db->n_ignored. What a signal or message may carry but its user must refuse
 * is recorded in its flaws (enum dbc_flaw). A parse resets every part of *db
 * first, so a second file parsed into the same storage keeps nothing of the
 * first. */
int dbc_parse_buffer(struct dbc *db, const char *buf, size_t len, const char *name,
		     struct diag *ret_err);

/* Read and parse a file. Allocates a buffer for the file's bytes and frees it
 * before returning (start-up only). Errors as dbc_parse_buffer, plus the
 * negative errno of open/read/malloc. */
int dbc_parse_file(struct dbc *db, const char *path, struct diag *ret_err);

/* The text of a reference (never NULL; "" for none). */
const char *dbc_text(const struct dbc *db, dbc_text_ref ref);

/* The message with this SocketCAN-style id (DBC_ID_EXTENDED set for an
 * extended id), by binary search; NULL if none. */
const struct dbc_message *dbc_find_message(const struct dbc *db, uint32_t can_id);
const struct dbc_message *dbc_find_message_by_name(const struct dbc *db, const char *name);

/* A signal by name within msg, or in the whole file when msg is NULL (the
 * first one defined); NULL if none. */
const struct dbc_signal *dbc_find_signal(const struct dbc *db, const struct dbc_message *msg,
					 const char *name);

/* The message a signal belongs to. Public: the DBC API's way back from a
 * signal (the fuzzers and tests use it). */
const struct dbc_message *dbc_signal_message(const struct dbc *db, const struct dbc_signal *sig);

/* Does the signal or message carry flaw f, and where (line and column)?
 * False for a flaw of the other kind. */
bool dbc_signal_flaw(const struct dbc_signal *sig, enum dbc_flaw f, struct dbc_where *ret_at);
bool dbc_message_flaw(const struct dbc_message *msg, enum dbc_flaw f, struct dbc_where *ret_at);

/* What flaw f is, in a few words ("factor 0, subnormal or not finite"). */
const char *dbc_flaw_name(enum dbc_flaw f);

/* The value-table text of a raw value, or NULL if the table has none. Public:
 * dbc_value_raw's inverse, part of the installed DBC API (its test uses it). */
const char *dbc_value_text(const struct dbc *db, const struct dbc_signal *sig, int64_t raw);

/* The raw value named text in the signal's value table: 0 and *ret_raw, or -ENOENT. */
int dbc_value_raw(const struct dbc *db, const struct dbc_signal *sig, const char *text,
		  int64_t *ret_raw);

#endif
