/* DBC parser: one pass over the text, no recursion, into the fixed tables of struct dbc. */
#include "gripd/dbc.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define PSEUDO_MESSAGE "VECTOR__INDEPENDENT_SIG_MSG"
#define PSEUDO_ID 0xC0000000u
#define MAX_FILE_BYTES (64u * 1024u * 1024u)
#define NO_CYCLE (-1)
#define NO_NODE "Vector__XXX" /* what Vector's tools write where a file names no node */

/* Parser state beside the output tables. */
struct parser {
	const char *buf, *p, *end;
	const char *name;
	struct dbc *db;
	struct diag *err;
	/* position cache for line_of(): line number of pos_ptr, start of its line */
	const char *pos_ptr, *pos_line_start;
	uint32_t pos_line;
	int32_t cur_msg;       /* message the next SG_ belongs to; -1 none, -2 the pseudo-message */
	bool have_pseudo;
	uint32_t pseudo_id;
	int32_t cycle_default; /* BA_DEF_DEF_ "GenMsgCycleTime" */
	bool cycle_set[DBC_MAX_MESSAGES];
	int16_t vff[DBC_MAX_MESSAGES]; /* BA_ "VFrameFormat" index, -1 none */
	bool vff_defined;      /* a BA_DEF_ of VFrameFormat was seen */
	uint64_t vff_fd_mask;  /* VFrameFormat values that are CAN FD */
	int vff_default;       /* 1 FD, 0 not, from BA_DEF_DEF_ */
	const char *mux_at[DBC_MAX_SIGNALS];   /* per signal: its multiplexer indicator, for errors */
	const char *mul_val_at[DBC_MAX_SIGNALS]; /* per signal: its SG_MUL_VAL_, for errors */
	dbc_text_ref msg_long[DBC_MAX_MESSAGES], sig_long[DBC_MAX_SIGNALS]; /* System*LongSymbol */
	const char *msg_long_at[DBC_MAX_MESSAGES], *sig_long_at[DBC_MAX_SIGNALS];
	/* checked once every BU_ and VFrameFormat is known (resolve) */
	struct dbc_where len_at[DBC_MAX_MESSAGES], tx_at[DBC_MAX_MESSAGES];
	const char *rx_at[DBC_MAX_SIGNALS];    /* per signal: its first receiver, NULL if none */
};

/* ---- positions and errors ---- */

static void position(struct parser *ps, const char *at, uint32_t *ret_line, uint32_t *ret_col)
{
	if (at < ps->pos_ptr) {
		ps->pos_ptr = ps->buf;
		ps->pos_line_start = ps->buf;
		ps->pos_line = 1;
	}
	for (const char *q = ps->pos_ptr; q < at; q++)
		if (*q == '\n') {
			ps->pos_line++;
			ps->pos_line_start = q + 1;
		}
	ps->pos_ptr = at;
	*ret_line = ps->pos_line;
	*ret_col = (uint32_t)(at - ps->pos_line_start) + 1;
}

static uint32_t line_of(struct parser *ps, const char *at)
{
	uint32_t line, col;
	position(ps, at, &line, &col);
	return line;
}

static struct dbc_where where_of(struct parser *ps, const char *at)
{
	struct dbc_where w;
	position(ps, at, &w.line, &w.column);
	return w;
}

__attribute__((format(printf, 4, 5)))
static int fail(struct parser *ps, const char *at, int code, const char *fmt, ...)
{
	if (ps->err) {
		va_list ap;
		uint32_t line, column;

		position(ps, at, &line, &column);
		ps->err->line = line;
		ps->err->column = column;
		ps->err->code = code;
		va_start(ap, fmt);
		vsnprintf(ps->err->msg, sizeof(ps->err->msg), fmt, ap);
		va_end(ap);
	}
	return code;
}

#define SYNTAX(ps, at, ...) fail((ps), (at), -EINVAL, __VA_ARGS__)

/* ---- characters ---- */

static bool is_alpha(char c)
{
	return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}

static bool is_digit(char c)
{
	return c >= '0' && c <= '9';
}

static bool at_end(const struct parser *ps)
{
	return ps->p >= ps->end;
}

static char peek(const struct parser *ps)
{
	return at_end(ps) ? '\0' : *ps->p;
}

/* Spaces, tabs, CR, line ends and // comments. */
static void skip_space(struct parser *ps)
{
	while (!at_end(ps)) {
		char c = *ps->p;
		if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
			ps->p++;
		} else if (c == '/' && ps->p + 1 < ps->end && ps->p[1] == '/') {
			while (!at_end(ps) && *ps->p != '\n')
				ps->p++;
		} else {
			break;
		}
	}
}

/* Spaces, tabs and CR, but not the line end. */
static void skip_blank(struct parser *ps)
{
	while (!at_end(ps) && (*ps->p == ' ' || *ps->p == '\t' || *ps->p == '\r' ||
			       *ps->p == '\f' || *ps->p == '\v'))
		ps->p++;
}

/* ---- tokens ---- */

static int expect_char(struct parser *ps, char c, const char *what)
{
	skip_space(ps);
	if (peek(ps) != c)
		return SYNTAX(ps, ps->p, "expected '%c' %s", c, what);
	ps->p++;
	return 0;
}

/* An identifier into buf (cap bytes with the NUL). */
static int lex_ident(struct parser *ps, char *buf, size_t cap, const char *what)
{
	skip_space(ps);
	const char *start = ps->p;
	if (!is_alpha(peek(ps)))
		return SYNTAX(ps, start, "expected %s", what);
	while (!at_end(ps) && (is_alpha(*ps->p) || is_digit(*ps->p)))
		ps->p++;
	size_t n = (size_t)(ps->p - start);
	if (n >= cap)
		return SYNTAX(ps, start, "expected %s of at most %zu characters", what, cap - 1);
	memcpy(buf, start, n);
	buf[n] = '\0';
	return 0;
}

/* Peek at the identifier at the cursor (after spaces) without consuming it. */
static bool next_ident_is(struct parser *ps, const char *word)
{
	skip_space(ps);
	size_t n = strlen(word);
	if ((size_t)(ps->end - ps->p) < n || memcmp(ps->p, word, n) != 0)
		return false;
	const char *after = ps->p + n;
	return after >= ps->end || !(is_alpha(*after) || is_digit(*after));
}

static int lex_uint(struct parser *ps, uint64_t max, uint64_t *ret, const char *what)
{
	skip_space(ps);
	const char *start = ps->p;
	uint64_t v = 0;
	bool over = false;
	if (!is_digit(peek(ps)))
		return SYNTAX(ps, start, "expected %s", what);
	while (!at_end(ps) && is_digit(*ps->p)) {
		uint64_t d = (uint64_t)(*ps->p - '0');
		if (v > (UINT64_MAX - d) / 10)
			over = true;
		else
			v = v * 10 + d;
		ps->p++;
	}
	if (is_alpha(peek(ps)) || peek(ps) == '.')
		return SYNTAX(ps, start, "expected %s (a whole number)", what);
	if (over || v > max)
		return SYNTAX(ps, start, "expected %s of at most %llu", what, (unsigned long long)max);
	*ret = v;
	return 0;
}

static int lex_int64(struct parser *ps, int64_t *ret, const char *what)
{
	skip_space(ps);
	const char *start = ps->p;
	bool neg = false;
	uint64_t mag;
	if (peek(ps) == '-' || peek(ps) == '+') {
		neg = *ps->p == '-';
		ps->p++;
		if (!is_digit(peek(ps)))
			return SYNTAX(ps, start, "expected %s", what);
	}
	int r = lex_uint(ps, neg ? (uint64_t)INT64_MAX + 1u : (uint64_t)INT64_MAX, &mag, what);
	if (r < 0)
		return r;
	if (neg)
		*ret = mag == (uint64_t)INT64_MAX + 1u ? INT64_MIN : -(int64_t)mag;
	else
		*ret = (int64_t)mag;
	return 0;
}

/* A decimal number as strtod reads it in the C locale: [+-]digits[.digits][e[+-]digits]. */
static int lex_double(struct parser *ps, double *ret, const char *what)
{
	char tmp[80];
	skip_space(ps);
	const char *start = ps->p, *q = ps->p;
	bool digits = false;
	if (q < ps->end && (*q == '+' || *q == '-'))
		q++;
	while (q < ps->end && is_digit(*q)) {
		q++;
		digits = true;
	}
	if (q < ps->end && *q == '.') {
		q++;
		while (q < ps->end && is_digit(*q)) {
			q++;
			digits = true;
		}
	}
	if (!digits)
		return SYNTAX(ps, start, "expected %s", what);
	if (q < ps->end && (*q == 'e' || *q == 'E')) {
		const char *e = q + 1;
		if (e < ps->end && (*e == '+' || *e == '-'))
			e++;
		if (e < ps->end && is_digit(*e)) {
			while (e < ps->end && is_digit(*e))
				e++;
			q = e;
		}
	}
	if ((size_t)(q - start) >= sizeof(tmp))
		return SYNTAX(ps, start, "expected %s of at most %zu characters", what, sizeof(tmp) - 1);
	memcpy(tmp, start, (size_t)(q - start));
	tmp[q - start] = '\0';
	*ret = strtod(tmp, NULL);
	ps->p = q;
	return 0;
}

static int pool_put(struct parser *ps, const char *at, const char *s, size_t n, dbc_text_ref *ret)
{
	struct dbc *db = ps->db;
	if (n == 0) {
		*ret = 0;
		return 0;
	}
	if (n + 1 > DBC_POOL_BYTES - db->pool_used)
		return fail(ps, at, -ENOSPC, "at most %u bytes of text in all (DBC_POOL_BYTES)",
			    (unsigned)DBC_POOL_BYTES);
	*ret = db->pool_used;
	memcpy(db->pool + db->pool_used, s, n);
	db->pool[db->pool_used + n] = '\0';
	db->pool_used += (uint32_t)n + 1;
	return 0;
}

/* Copy body..close into dst (at most cap - 1 bytes and a NUL), \" as ". */
static void unescape(char *dst, size_t cap, const char *body, const char *close)
{
	size_t k = 0;
	for (const char *q = body; q < close && k + 1 < cap; q++) {
		if (*q == '\\' && q + 1 < close && q[1] == '"')
			q++;
		dst[k++] = *q;
	}
	dst[k] = '\0';
}

/* A quoted string, may span lines; \" stands for a quote. Stored in the pool
 * when ret is not NULL; copied into buf (cap bytes, truncated: the names
 * looked for are short) when buf is not NULL. */
static int lex_string(struct parser *ps, dbc_text_ref *ret, char *buf, size_t cap, const char *what)
{
	skip_space(ps);
	const char *open = ps->p;
	if (peek(ps) != '"')
		return SYNTAX(ps, open, "expected %s (a quoted string)", what);
	ps->p++;
	const char *body = ps->p;
	size_t n = 0; /* bytes after unescaping */
	for (;;) {
		if (at_end(ps))
			return SYNTAX(ps, open, "expected the closing '\"' of the string begun here");
		if (*ps->p == '\\' && ps->p + 1 < ps->end && ps->p[1] == '"')
			ps->p++;
		else if (*ps->p == '"')
			break;
		ps->p++;
		n++;
	}
	const char *close = ps->p;
	ps->p++;
	if (buf)
		unescape(buf, cap, body, close);
	if (!ret)
		return 0;
	struct dbc *db = ps->db;
	if (n == 0) {
		*ret = 0;
		return 0;
	}
	if (n + 1 > DBC_POOL_BYTES - db->pool_used)
		return fail(ps, open, -ENOSPC, "at most %u bytes of text in all (DBC_POOL_BYTES)",
			    (unsigned)DBC_POOL_BYTES);
	unescape(db->pool + db->pool_used, n + 1, body, close);
	*ret = db->pool_used;
	db->pool_used += (uint32_t)n + 1;
	return 0;
}

/* Skip to the ';' that ends a statement, stepping over strings. */
static int skip_statement(struct parser *ps, const char *kw_at, const char *kw)
{
	while (!at_end(ps)) {
		char c = *ps->p;
		if (c == ';') {
			ps->p++;
			return 0;
		}
		if (c == '"') {
			int r = lex_string(ps, NULL, NULL, 0, "a string");
			if (r < 0)
				return r;
			continue;
		}
		ps->p++;
	}
	return SYNTAX(ps, kw_at, "expected ';' ending this %s statement", kw);
}

static int end_statement(struct parser *ps, const char *kw)
{
	skip_space(ps);
	if (peek(ps) != ';')
		return SYNTAX(ps, ps->p, "expected ';' ending the %s statement", kw);
	ps->p++;
	return 0;
}

/* ---- lookups while parsing (the sorted index is built at the end) ---- */

static int32_t message_by_raw_id(const struct dbc *db, uint64_t raw_id)
{
	for (uint32_t i = 0; i < db->n_messages; i++) {
		const struct dbc_message *m = &db->messages[i];
		uint64_t r = m->id | (m->extended ? DBC_ID_EXTENDED : 0u);
		if (r == raw_id)
			return (int32_t)i;
	}
	return -1;
}

static int32_t signal_in(const struct dbc *db, int32_t msg, const char *name)
{
	if (msg < 0)
		return -1;
	const struct dbc_message *m = &db->messages[msg];
	for (uint32_t i = m->first_signal; i < (uint32_t)m->first_signal + m->n_signals; i++)
		if (strcmp(db->signals[i].name, name) == 0)
			return (int32_t)i;
	return -1;
}

/* A reference to an undefined message: counted, except the pseudo-message's. */
static void ignored(struct parser *ps, uint64_t raw_id)
{
	if (!(ps->have_pseudo && raw_id == ps->pseudo_id))
		ps->db->n_ignored++;
}

/* ---- statements ---- */

static bool at_blank(const struct parser *ps)
{
	char c = peek(ps);
	return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

/* The new-symbol list: names on the NS_ line and on the indented lines after
 * it. It ends at a line that starts in column 1, or at BS_, BU_ or BO_. */
static int parse_ns(struct parser *ps)
{
	int r = expect_char(ps, ':', "after NS_");
	if (r < 0)
		return r;
	for (;;) {
		skip_blank(ps);
		if (at_end(ps))
			return 0;
		if (*ps->p == '\n') {
			ps->p++;
			if (!at_end(ps) && !at_blank(ps))
				return 0;
			continue;
		}
		if (!is_alpha(*ps->p) || next_ident_is(ps, "BS_") || next_ident_is(ps, "BU_") ||
		    next_ident_is(ps, "BO_"))
			return 0;
		while (!at_end(ps) && (is_alpha(*ps->p) || is_digit(*ps->p)))
			ps->p++;
	}
}

static int parse_bs(struct parser *ps)
{
	int r = expect_char(ps, ':', "after BS_");
	if (r < 0)
		return r;
	/* optional "baudrate : btr1 , btr2" on the same line */
	while (!at_end(ps) && *ps->p != '\n')
		ps->p++;
	return 0;
}

static int parse_bu(struct parser *ps)
{
	struct dbc *db = ps->db;
	int r = expect_char(ps, ':', "after BU_");
	if (r < 0)
		return r;
	for (;;) {
		skip_blank(ps);
		if (at_end(ps) || *ps->p == '\n')
			return 0;
		if (*ps->p == ',') {
			ps->p++;
			continue;
		}
		if (db->n_nodes >= DBC_MAX_NODES)
			return fail(ps, ps->p, -ENOSPC, "at most %d nodes (DBC_MAX_NODES)", DBC_MAX_NODES);
		r = lex_ident(ps, db->nodes[db->n_nodes].name, DBC_NAME_MAX, "a node name");
		if (r < 0)
			return r;
		db->nodes[db->n_nodes].comment = 0; /* not the previous file's (a reload) */
		db->n_nodes++;
	}
}

static bool is_statement_keyword(const char *w)
{
	static const char *const kw[] = {
		"BO_", "SG_", "CM_", "BA_", "BA_DEF_", "BA_DEF_DEF_", "VAL_", "VAL_TABLE_",
		"SIG_VALTYPE_", "SG_MUL_VAL_", "BO_TX_BU_", "SIG_GROUP_", "EV_", "BU_",
		"BS_", "NS_", "VERSION", "BU_SG_REL_", "BA_REL_", "BA_DEF_REL_",
		"BA_DEF_DEF_REL_", "ENVVAR_DATA_", "SGTYPE_", "SIG_TYPE_REF_",
	};
	for (size_t i = 0; i < sizeof(kw) / sizeof(kw[0]); i++)
		if (strcmp(w, kw[i]) == 0)
			return true;
	return false;
}

static int parse_bo(struct parser *ps)
{
	struct dbc *db = ps->db;
	char name[DBC_NAME_MAX], tx[DBC_NAME_MAX] = "";
	uint64_t raw_id, len;
	int r;

	skip_space(ps);
	const char *id_at = ps->p;
	if ((r = lex_uint(ps, UINT32_MAX, &raw_id, "a message id")) < 0)
		return r;
	skip_space(ps);
	const char *name_at = ps->p;
	if ((r = lex_ident(ps, name, sizeof(name), "a message name")) < 0)
		return r;
	if ((r = expect_char(ps, ':', "after the message name")) < 0)
		return r;
	skip_space(ps);
	const char *len_at = ps->p;
	if ((r = lex_uint(ps, UINT64_MAX, &len, "a message length in bytes")) < 0)
		return r;
	if (len > DBC_MAX_PAYLOAD)
		return SYNTAX(ps, len_at, "expected a message length of 0..%d bytes", DBC_MAX_PAYLOAD);
	/* transmitter: optional, but not the keyword of the next statement */
	skip_space(ps);
	const char *tx_at = ps->p;
	if (is_alpha(peek(ps))) {
		const char *save = ps->p;
		if ((r = lex_ident(ps, tx, sizeof(tx), "the transmitting node")) < 0)
			return r;
		if (is_statement_keyword(tx)) {
			ps->p = save;
			tx[0] = '\0';
		}
	}

	/* Vector's tools park signals of no message in a pseudo-message, by
	 * name and with the id 0xC0000000 (which no frame can have) */
	if (strcmp(name, PSEUDO_MESSAGE) == 0 || raw_id == PSEUDO_ID) {
		ps->cur_msg = -2;
		ps->have_pseudo = true;
		ps->pseudo_id = (uint32_t)raw_id;
		return 0;
	}
	bool ext = (raw_id & DBC_ID_EXTENDED) != 0;
	uint32_t id = (uint32_t)raw_id & ~DBC_ID_EXTENDED;
	if (ext && id > DBC_ID_EXT_MASK)
		return SYNTAX(ps, id_at, "expected an extended id of at most 0x1FFFFFFF (plus bit 31), not 0x%X",
			      (unsigned)id);
	if (!ext && id > DBC_ID_STD_MASK)
		return SYNTAX(ps, id_at, "expected a standard id of at most 0x7FF (or bit 31 set for an extended id), not 0x%X",
			      (unsigned)id);
	if (db->n_messages >= DBC_MAX_MESSAGES)
		return fail(ps, id_at, -ENOSPC, "at most %d messages (DBC_MAX_MESSAGES)", DBC_MAX_MESSAGES);
	for (uint32_t i = 0; i < db->n_messages; i++)
		if (strcmp(db->messages[i].name, name) == 0)
			return SYNTAX(ps, name_at, "expected a new message name: '%s' is defined at line %u too",
				      name, db->messages[i].line);
	int32_t dup = message_by_raw_id(db, raw_id);
	if (dup >= 0)
		return SYNTAX(ps, id_at, "expected a new message id: %llu is message '%s' at line %u too",
			      (unsigned long long)raw_id, db->messages[dup].name, db->messages[dup].line);

	struct dbc_message *m = &db->messages[db->n_messages];
	memset(m, 0, sizeof(*m));
	memcpy(m->name, name, sizeof(name));
	memcpy(m->transmitter, tx, sizeof(tx));
	m->id = id;
	m->extended = ext;
	m->length = (uint8_t)len;
	m->first_signal = (uint16_t)db->n_signals;
	m->multiplexer = -1;
	m->cycle_time_ms = NO_CYCLE;
	m->line = line_of(ps, id_at);
	ps->cycle_set[db->n_messages] = false;
	ps->vff[db->n_messages] = -1;
	ps->len_at[db->n_messages] = where_of(ps, len_at);
	ps->tx_at[db->n_messages] = where_of(ps, tx_at);
	ps->cur_msg = (int32_t)db->n_messages;
	db->n_messages++;
	return 0;
}

/* Frame bits a signal needs: one past its highest frame bit, in the bit
 * numbering of its byte order (Motorola: big-endian index per can.md). */
static uint32_t signal_end_bit(uint32_t start, uint32_t length, bool intel)
{
	if (intel)
		return start + length;
	uint32_t msb = 8u * (start / 8u) + 7u - start % 8u;
	return msb + length;
}

static void flaw_signal(struct parser *ps, struct dbc_signal *s, enum dbc_flaw f, const char *at)
{
	s->flaws |= (uint16_t)(1u << f);
	s->flaw_column[f] = where_of(ps, at).column;
}

static int parse_sg(struct parser *ps, const char *kw_at)
{
	struct dbc *db = ps->db;
	struct dbc_signal s;
	char mux[24];
	uint64_t start, length;
	int r;

	if (ps->cur_msg == -1)
		return SYNTAX(ps, kw_at, "expected SG_ only in the lines after a BO_ line");
	memset(&s, 0, sizeof(s));
	s.mux_parent = -1;
	skip_space(ps);
	const char *name_at = ps->p;
	if ((r = lex_ident(ps, s.name, sizeof(s.name), "a signal name")) < 0)
		return r;

	skip_space(ps);
	const char *mux_at = ps->p;
	if (is_alpha(peek(ps))) {
		if ((r = lex_ident(ps, mux, sizeof(mux), "a multiplexer indicator")) < 0)
			return r;
		if (strcmp(mux, "M") == 0) {
			s.mux_kind = DBC_MUX_MULTIPLEXER;
		} else if (mux[0] == 'm') {
			size_t i = 1;
			uint64_t v = 0;
			if (!is_digit(mux[1]))
				return SYNTAX(ps, mux_at, "expected a multiplexer index after 'm' (m<n> or m<n>M)");
			while (is_digit(mux[i])) {
				if (v > (UINT64_MAX - 9u) / 10u)
					return SYNTAX(ps, mux_at, "expected a multiplexer index of at most 64 bits");
				v = v * 10u + (uint64_t)(mux[i] - '0');
				i++;
			}
			if (mux[i] == 'M' && mux[i + 1] == '\0')
				s.mux_kind = DBC_MUX_BOTH;
			else if (mux[i] == '\0')
				s.mux_kind = DBC_MUX_MULTIPLEXED;
			else
				return SYNTAX(ps, mux_at, "expected a multiplexer indicator (M, m<n> or m<n>M), not '%s'", mux);
			s.mux_value = v;
		} else {
			return SYNTAX(ps, mux_at, "expected ':' or a multiplexer indicator (M, m<n> or m<n>M), not '%s'", mux);
		}
	}
	if ((r = expect_char(ps, ':', "after the signal name")) < 0)
		return r;
	skip_space(ps);
	const char *start_at = ps->p;
	if ((r = lex_uint(ps, DBC_MAX_PAYLOAD * 8 - 1, &start, "a start bit")) < 0)
		return r;
	if ((r = expect_char(ps, '|', "between start bit and length")) < 0)
		return r;
	skip_space(ps);
	const char *len_at = ps->p;
	if ((r = lex_uint(ps, UINT64_MAX, &length, "a signal length in bits")) < 0)
		return r;
	if (length < 1 || length > DBC_MAX_SIGNAL_BITS)
		return SYNTAX(ps, len_at, "expected a signal length of 1..%d bits (signal '%s' has %llu)",
			      DBC_MAX_SIGNAL_BITS, s.name, (unsigned long long)length);
	if ((r = expect_char(ps, '@', "before the byte order")) < 0)
		return r;
	skip_space(ps);
	if (peek(ps) != '0' && peek(ps) != '1')
		return SYNTAX(ps, ps->p, "expected byte order 0 (Motorola) or 1 (Intel) after '@'");
	s.byte_order = *ps->p == '1' ? DBC_INTEL : DBC_MOTOROLA;
	ps->p++;
	skip_space(ps);
	if (peek(ps) != '+' && peek(ps) != '-')
		return SYNTAX(ps, ps->p, "expected '+' (unsigned) or '-' (signed) after the byte order");
	const char *sign_at = ps->p;
	s.is_signed = *ps->p == '-';
	ps->p++;
	const char *factor_at, *offset_at, *min_at;
	if ((r = expect_char(ps, '(', "before the factor")) < 0)
		return r;
	skip_space(ps);
	factor_at = ps->p;
	if ((r = lex_double(ps, &s.factor, "a factor")) < 0 ||
	    (r = expect_char(ps, ',', "between factor and offset")) < 0)
		return r;
	skip_space(ps);
	offset_at = ps->p;
	if ((r = lex_double(ps, &s.offset, "an offset")) < 0 ||
	    (r = expect_char(ps, ')', "after the offset")) < 0 ||
	    (r = expect_char(ps, '[', "before the minimum")) < 0)
		return r;
	skip_space(ps);
	min_at = ps->p;
	if ((r = lex_double(ps, &s.minimum, "a minimum")) < 0 ||
	    (r = expect_char(ps, '|', "between minimum and maximum")) < 0 ||
	    (r = lex_double(ps, &s.maximum, "a maximum")) < 0 ||
	    (r = expect_char(ps, ']', "after the maximum")) < 0 ||
	    (r = lex_string(ps, &s.unit, NULL, 0, "a unit")) < 0)
		return r;

	/* receivers: names separated by commas or blanks, up to the line end */
	char rx[1024];
	size_t rx_n = 0;
	const char *rx_at = ps->p, *rx_first = NULL;
	for (;;) {
		skip_blank(ps);
		if (at_end(ps) || *ps->p == '\n')
			break;
		if (*ps->p == ',') {
			ps->p++;
			continue;
		}
		const char *n_at = ps->p;
		if (!is_alpha(*ps->p))
			return SYNTAX(ps, n_at, "expected a receiving node name or the end of the line");
		if (!rx_first)
			rx_first = n_at;
		while (!at_end(ps) && (is_alpha(*ps->p) || is_digit(*ps->p)))
			ps->p++;
		size_t n = (size_t)(ps->p - n_at);
		if (rx_n + n + 2 > sizeof(rx))
			return SYNTAX(ps, n_at, "expected at most %zu bytes of receiver names", sizeof(rx) - 1);
		if (rx_n)
			rx[rx_n++] = ',';
		memcpy(rx + rx_n, n_at, n);
		rx_n += n;
	}
	/* most signals share their receivers with the signal before */
	if (db->n_signals > 0 && rx_n > 0 &&
	    strlen(dbc_text(db, db->signals[db->n_signals - 1].receivers)) == rx_n &&
	    memcmp(dbc_text(db, db->signals[db->n_signals - 1].receivers), rx, rx_n) == 0)
		s.receivers = db->signals[db->n_signals - 1].receivers;
	else if ((r = pool_put(ps, rx_at, rx, rx_n, &s.receivers)) < 0)
		return r;

	if (ps->cur_msg == -2)
		return 0; /* a signal of the pseudo-message: checked, not kept */

	struct dbc_message *m = &db->messages[ps->cur_msg];
	uint32_t end = signal_end_bit((uint32_t)start, (uint32_t)length, s.byte_order == DBC_INTEL);
	if (end > 8u * m->length)
		return SYNTAX(ps, start_at,
			      "expected signal '%s' to fit in its %u-byte frame: %s %llu|%llu ends at bit %u",
			      s.name, m->length, s.byte_order == DBC_INTEL ? "Intel" : "Motorola",
			      (unsigned long long)start, (unsigned long long)length, end);
	if (signal_in(db, ps->cur_msg, s.name) >= 0)
		return SYNTAX(ps, name_at, "expected a new signal name: '%s' is in message '%s' already",
			      s.name, m->name);
	if (db->n_signals >= DBC_MAX_SIGNALS)
		return fail(ps, name_at, -ENOSPC, "at most %d signals (DBC_MAX_SIGNALS)", DBC_MAX_SIGNALS);
	s.message = (uint16_t)ps->cur_msg;
	s.start_bit = (uint16_t)start;
	s.length = (uint8_t)length;
	s.line = line_of(ps, name_at);
	/* what only a user of the signal refuses (enum dbc_flaw), in file order */
	if (s.is_signed && s.length == 1)
		flaw_signal(ps, &s, DBC_FLAW_SIGNED_BIT, sign_at);
	if (!isnormal(s.factor))
		flaw_signal(ps, &s, DBC_FLAW_FACTOR, factor_at);
	if (!isfinite(s.offset))
		flaw_signal(ps, &s, DBC_FLAW_OFFSET, offset_at);
	if (!isfinite(s.minimum) || !isfinite(s.maximum) || s.minimum > s.maximum)
		flaw_signal(ps, &s, DBC_FLAW_RANGE, min_at);
	if (s.mux_kind == DBC_MUX_MULTIPLEXER && m->multiplexer < 0)
		m->multiplexer = (int32_t)db->n_signals;
	ps->mux_at[db->n_signals] = mux_at;
	ps->rx_at[db->n_signals] = rx_first;
	db->signals[db->n_signals++] = s;
	m->n_signals++;
	return 0;
}

/* The message id after CM_ BO_, BA_ SG_, VAL_, ...: its index (-1 if no
 * message has it) and the id as written. */
static int parse_target_msg(struct parser *ps, int32_t *ret_msg, uint64_t *ret_raw)
{
	uint64_t raw;
	int r = lex_uint(ps, UINT32_MAX, &raw, "a message id");
	if (r < 0)
		return r;
	*ret_raw = raw;
	*ret_msg = message_by_raw_id(ps->db, raw);
	return 0;
}

static int parse_cm(struct parser *ps)
{
	struct dbc *db = ps->db;
	char kw[16], name[DBC_NAME_MAX];
	dbc_text_ref text;
	dbc_text_ref *dst = NULL;
	int32_t msg = -1, sig;
	uint64_t raw = 0;
	bool undefined = false;
	int r;

	skip_space(ps);
	if (peek(ps) == '"') {
		if ((r = lex_string(ps, &text, NULL, 0, "a comment")) < 0)
			return r;
		if (!db->comment)
			db->comment = text;
		return end_statement(ps, "CM_");
	}
	const char *kw_at = ps->p;
	if ((r = lex_ident(ps, kw, sizeof(kw), "BU_, BO_, SG_, EV_ or a string after CM_")) < 0)
		return r;
	if (strcmp(kw, "BO_") == 0) {
		if ((r = parse_target_msg(ps, &msg, &raw)) < 0)
			return r;
		if (msg >= 0)
			dst = &db->messages[msg].comment;
		else
			undefined = true;
	} else if (strcmp(kw, "SG_") == 0) {
		if ((r = parse_target_msg(ps, &msg, &raw)) < 0 ||
		    (r = lex_ident(ps, name, sizeof(name), "a signal name")) < 0)
			return r;
		sig = signal_in(db, msg, name);
		if (sig >= 0)
			dst = &db->signals[sig].comment;
		else
			undefined = true;
	} else if (strcmp(kw, "BU_") == 0) {
		if ((r = lex_ident(ps, name, sizeof(name), "a node name")) < 0)
			return r;
		for (uint32_t i = 0; i < db->n_nodes; i++)
			if (strcmp(db->nodes[i].name, name) == 0)
				dst = &db->nodes[i].comment;
	} else if (strcmp(kw, "EV_") == 0) {
		if ((r = lex_ident(ps, name, sizeof(name), "an environment variable name")) < 0)
			return r;
	} else {
		return SYNTAX(ps, kw_at, "expected BU_, BO_, SG_, EV_ or a string after CM_, not '%s'", kw);
	}
	if ((r = lex_string(ps, dst ? &text : NULL, NULL, 0, "a comment")) < 0)
		return r;
	if (dst)
		*dst = text;
	if (undefined)
		ignored(ps, raw);
	return end_statement(ps, "CM_");
}

/* The value of a BA_/BA_DEF_DEF_: a number, or a string (copied into buf). */
struct attr_value {
	bool is_string;
	double num;
	char str[DBC_NAME_MAX];
};

static int parse_attr_value(struct parser *ps, struct attr_value *v)
{
	skip_space(ps);
	if (peek(ps) == '"') {
		v->is_string = true;
		return lex_string(ps, NULL, v->str, sizeof(v->str), "an attribute value");
	}
	v->is_string = false;
	return lex_double(ps, &v->num, "an attribute value (a number or a string)");
}

/* "StandardCAN_FD", "ExtendedCAN_FD": the labels Vector's tools give CAN FD. */
static bool label_is_fd(const char *label)
{
	size_t n = strlen(label);
	return n >= 6 && strcmp(label + n - 6, "CAN_FD") == 0;
}

static int parse_ba_def(struct parser *ps)
{
	char name[DBC_NAME_MAX], type[16];
	int r;

	skip_space(ps);
	if (next_ident_is(ps, "BU_") || next_ident_is(ps, "BO_") || next_ident_is(ps, "SG_") ||
	    next_ident_is(ps, "EV_"))
		ps->p += 3;
	if ((r = lex_string(ps, NULL, name, sizeof(name), "an attribute name")) < 0)
		return r;
	skip_space(ps);
	const char *type_at = ps->p;
	if ((r = lex_ident(ps, type, sizeof(type), "an attribute type (INT, HEX, FLOAT, STRING or ENUM)")) < 0)
		return r;
	if (strcmp(name, "VFrameFormat") == 0)
		ps->vff_defined = true;
	if (strcmp(type, "INT") == 0 || strcmp(type, "HEX") == 0 || strcmp(type, "FLOAT") == 0) {
		double lo, hi;
		if ((r = lex_double(ps, &lo, "the attribute's minimum")) < 0 ||
		    (r = lex_double(ps, &hi, "the attribute's maximum")) < 0)
			return r;
		/* an INT VFrameFormat numbers Vector's list, where 14 and 15 are
		 * StandardCAN_FD and ExtendedCAN_FD (cantools reads it so too) */
		if (strcmp(name, "VFrameFormat") == 0)
			ps->vff_fd_mask = UINT64_C(1) << 14 | UINT64_C(1) << 15;
	} else if (strcmp(type, "STRING") == 0) {
		/* no parameters */
	} else if (strcmp(type, "ENUM") == 0) {
		bool vff = strcmp(name, "VFrameFormat") == 0;
		char label[DBC_NAME_MAX];
		for (unsigned i = 0;; i++) {
			skip_space(ps);
			if (peek(ps) == ';')
				break;
			if (i > 0 && peek(ps) == ',') {
				ps->p++;
				skip_space(ps);
			}
			r = lex_string(ps, NULL, label, sizeof(label), "an ENUM label");
			if (r < 0)
				return r;
			if (vff && i < 64 && label_is_fd(label))
				ps->vff_fd_mask |= UINT64_C(1) << i;
		}
	} else {
		return SYNTAX(ps, type_at, "expected an attribute type (INT, HEX, FLOAT, STRING or ENUM), not '%s'", type);
	}
	return end_statement(ps, "BA_DEF_");
}

static int parse_ba_def_def(struct parser *ps)
{
	char name[DBC_NAME_MAX];
	struct attr_value v;
	int r;

	if ((r = lex_string(ps, NULL, name, sizeof(name), "an attribute name")) < 0)
		return r;
	skip_space(ps);
	const char *v_at = ps->p;
	if ((r = parse_attr_value(ps, &v)) < 0)
		return r;
	if (strcmp(name, "GenMsgCycleTime") == 0) {
		if (v.is_string || v.num < 0 || v.num > INT32_MAX || v.num != (double)(int32_t)v.num)
			return SYNTAX(ps, v_at, "expected a GenMsgCycleTime default in whole milliseconds");
		ps->cycle_default = (int32_t)v.num;
	} else if (strcmp(name, "VFrameFormat") == 0) {
		if (v.is_string)
			ps->vff_default = label_is_fd(v.str);
		else if (v.num >= 0 && v.num <= 63 && v.num == (double)(int)v.num)
			ps->vff_default = -2 - (int)v.num; /* an index: resolved at the end */
		else
			return SYNTAX(ps, v_at, "expected a VFrameFormat default label or index 0..63");
	}
	return end_statement(ps, "BA_DEF_DEF_");
}

static int parse_ba(struct parser *ps)
{
	struct dbc *db = ps->db;
	char name[DBC_NAME_MAX], kw[16], obj[DBC_NAME_MAX];
	struct attr_value v;
	int32_t msg = -1;
	uint64_t raw = 0;
	bool on_message = false, is_signal = false;
	int r;

	if ((r = lex_string(ps, NULL, name, sizeof(name), "an attribute name")) < 0)
		return r;
	skip_space(ps);
	if (is_alpha(peek(ps))) {
		const char *kw_at = ps->p;
		if ((r = lex_ident(ps, kw, sizeof(kw), "BU_, BO_, SG_ or EV_")) < 0)
			return r;
		if (strcmp(kw, "BO_") == 0) {
			if ((r = parse_target_msg(ps, &msg, &raw)) < 0)
				return r;
			on_message = true;
		} else if (strcmp(kw, "SG_") == 0) {
			if ((r = parse_target_msg(ps, &msg, &raw)) < 0 ||
			    (r = lex_ident(ps, obj, sizeof(obj), "a signal name")) < 0)
				return r;
			is_signal = true;
		} else if (strcmp(kw, "BU_") == 0 || strcmp(kw, "EV_") == 0) {
			if ((r = lex_ident(ps, obj, sizeof(obj), "a node or variable name")) < 0)
				return r;
		} else {
			return SYNTAX(ps, kw_at, "expected BU_, BO_, SG_, EV_ or a value after the attribute name, not '%s'", kw);
		}
	}
	skip_space(ps);
	const char *v_at = ps->p;
	/* a name longer than CANdb++'s 32 characters, given as an attribute:
	 * the message or signal takes it once all references are read */
	bool long_msg = on_message && strcmp(name, "SystemMessageLongSymbol") == 0;
	bool long_sig = is_signal && strcmp(name, "SystemSignalLongSymbol") == 0;
	if ((long_msg || long_sig) && peek(ps) == '"') {
		dbc_text_ref ref;
		if ((r = lex_string(ps, &ref, NULL, 0, "a long name")) < 0)
			return r;
		int32_t sig = long_sig ? signal_in(db, msg, obj) : -1;
		if (long_msg && msg >= 0) {
			ps->msg_long[msg] = ref;
			ps->msg_long_at[msg] = v_at;
		} else if (sig >= 0) {
			ps->sig_long[sig] = ref;
			ps->sig_long_at[sig] = v_at;
		} else {
			ignored(ps, raw);
		}
		return end_statement(ps, "BA_");
	}
	if ((r = parse_attr_value(ps, &v)) < 0)
		return r;
	if (on_message && msg < 0 && (strcmp(name, "GenMsgCycleTime") == 0 || strcmp(name, "VFrameFormat") == 0))
		ignored(ps, raw);
	if (on_message && msg >= 0 && strcmp(name, "GenMsgCycleTime") == 0) {
		if (v.is_string || v.num < 0 || v.num > INT32_MAX || v.num != (double)(int32_t)v.num)
			return SYNTAX(ps, v_at, "expected a GenMsgCycleTime in whole milliseconds");
		db->messages[msg].cycle_time_ms = (int32_t)v.num;
		ps->cycle_set[msg] = true;
	} else if (on_message && msg >= 0 && strcmp(name, "VFrameFormat") == 0) {
		if (v.is_string) {
			ps->vff[msg] = label_is_fd(v.str) ? 1000 : 1001;
		} else {
			if (v.num < 0 || v.num > 63 || v.num != (double)(int)v.num)
				return SYNTAX(ps, v_at, "expected a VFrameFormat index of 0..63");
			ps->vff[msg] = (int16_t)v.num;
		}
	}
	return end_statement(ps, "BA_");
}

static int parse_val(struct parser *ps, const char *kw_at)
{
	struct dbc *db = ps->db;
	char name[DBC_NAME_MAX];
	int32_t msg, sig;
	uint64_t raw_id;
	int r;

	skip_space(ps);
	if (!is_digit(peek(ps)))
		return skip_statement(ps, kw_at, "VAL_"); /* an environment variable's table */
	if ((r = parse_target_msg(ps, &msg, &raw_id)) < 0 ||
	    (r = lex_ident(ps, name, sizeof(name), "a signal name")) < 0)
		return r;
	sig = signal_in(db, msg, name);
	if (sig < 0)
		ignored(ps, raw_id);
	uint32_t first = db->n_values;
	uint32_t n = 0;
	for (;;) {
		skip_space(ps);
		if (peek(ps) == ';') {
			ps->p++;
			break;
		}
		const char *v_at = ps->p;
		int64_t raw = 0;
		dbc_text_ref text = 0;
		if ((r = lex_int64(ps, &raw, "a raw value (a whole number) or ';'")) < 0)
			return r;
		if ((r = lex_string(ps, sig >= 0 ? &text : NULL, NULL, 0, "the text of the value")) < 0)
			return r;
		if (sig < 0)
			continue;
		if (db->n_values >= DBC_MAX_VALUES)
			return fail(ps, v_at, -ENOSPC, "at most %d value-table entries (DBC_MAX_VALUES)", DBC_MAX_VALUES);
		if (n >= UINT16_MAX)
			return fail(ps, v_at, -ENOSPC, "at most %d value-table entries per signal", UINT16_MAX);
		db->values[db->n_values].raw = raw;
		db->values[db->n_values].text = text;
		db->n_values++;
		n++;
	}
	if (sig >= 0) {
		/* a later VAL_ for the same signal replaces the earlier one */
		db->signals[sig].first_value = first;
		db->signals[sig].n_values = (uint16_t)n;
	}
	return 0;
}

static int parse_sig_valtype(struct parser *ps)
{
	struct dbc *db = ps->db;
	char name[DBC_NAME_MAX];
	int32_t msg, sig;
	uint64_t raw_id, type;
	int r;

	skip_space(ps);
	if ((r = parse_target_msg(ps, &msg, &raw_id)) < 0 ||
	    (r = lex_ident(ps, name, sizeof(name), "a signal name")) < 0)
		return r;
	skip_space(ps);
	if (peek(ps) == ':')
		ps->p++;
	skip_space(ps);
	const char *t_at = ps->p;
	if ((r = lex_uint(ps, 3, &type, "a value type (0 integer, 1 float32, 2 float64)")) < 0)
		return r;
	if (type == 3)
		return SYNTAX(ps, t_at, "expected a value type (0 integer, 1 float32, 2 float64)");
	sig = signal_in(db, msg, name);
	if (sig < 0) {
		ignored(ps, raw_id);
		return end_statement(ps, "SIG_VALTYPE_");
	}
	struct dbc_signal *s = &db->signals[sig];
	unsigned need = type == DBC_VALUE_FLOAT32 ? 32u : type == DBC_VALUE_FLOAT64 ? 64u : 0u;
	if (need && s->length != need)
		return SYNTAX(ps, t_at, "expected a %u-bit signal for value type %u: '%s' (line %u) has %u bits",
			      need, (unsigned)type, s->name, s->line, s->length);
	s->value_type = (uint8_t)type;
	return end_statement(ps, "SIG_VALTYPE_");
}

static int parse_sg_mul_val(struct parser *ps, const char *kw_at)
{
	struct dbc *db = ps->db;
	char name[DBC_NAME_MAX], mux_name[DBC_NAME_MAX];
	int32_t msg, sig, mux;
	uint64_t raw_id;
	int r;

	if ((r = parse_target_msg(ps, &msg, &raw_id)) < 0)
		return r;
	skip_space(ps);
	const char *name_at = ps->p;
	if ((r = lex_ident(ps, name, sizeof(name), "a multiplexed signal name")) < 0)
		return r;
	skip_space(ps);
	const char *mux_at = ps->p;
	if ((r = lex_ident(ps, mux_name, sizeof(mux_name), "its multiplexer signal's name")) < 0)
		return r;
	sig = signal_in(db, msg, name);
	mux = signal_in(db, msg, mux_name);
	if (msg >= 0 && sig < 0)
		return SYNTAX(ps, name_at, "expected a signal of message '%s', not '%s'", db->messages[msg].name, name);
	if (msg >= 0 && mux < 0)
		return SYNTAX(ps, mux_at, "expected a multiplexer signal of message '%s', not '%s'",
			      db->messages[msg].name, mux_name);
	if (mux >= 0) {
		uint8_t k = db->signals[mux].mux_kind;
		if (k != DBC_MUX_MULTIPLEXER && k != DBC_MUX_BOTH)
			return SYNTAX(ps, mux_at, "expected a multiplexer (M or m<n>M): '%s' is not one", mux_name);
		uint8_t sk = db->signals[sig].mux_kind;
		if (sk == DBC_MUX_NONE)
			return SYNTAX(ps, name_at, "expected a multiplexed signal (m<n>): '%s' is not one", name);
		if (sig == mux)
			return SYNTAX(ps, mux_at, "expected a multiplexer other than the signal itself");
		/* some tools write a cascaded multiplexer as M and place it with
		 * SG_MUL_VAL_: it is then multiplexed and a multiplexer */
		if (sk == DBC_MUX_MULTIPLEXER)
			db->signals[sig].mux_kind = DBC_MUX_BOTH;
	}
	if (msg < 0)
		ignored(ps, raw_id);
	uint32_t first = db->n_ranges, n = 0;
	for (;;) {
		uint64_t lo, hi;
		skip_space(ps);
		const char *lo_at = ps->p;
		if ((r = lex_uint(ps, UINT64_MAX, &lo, "a range's low multiplexer value")) < 0 ||
		    (r = expect_char(ps, '-', "between the range's low and high values")) < 0 ||
		    (r = lex_uint(ps, UINT64_MAX, &hi, "a range's high multiplexer value")) < 0)
			return r;
		if (hi < lo)
			return SYNTAX(ps, lo_at, "expected a range low-high with low <= high");
		if (sig >= 0) {
			if (db->n_ranges >= DBC_MAX_MUX_RANGES)
				return fail(ps, lo_at, -ENOSPC, "at most %d multiplexer ranges (DBC_MAX_MUX_RANGES)",
					    DBC_MAX_MUX_RANGES);
			db->ranges[db->n_ranges].lo = lo;
			db->ranges[db->n_ranges].hi = hi;
			db->n_ranges++;
			n++;
		}
		skip_space(ps);
		if (peek(ps) == ',') {
			ps->p++;
			continue;
		}
		break;
	}
	if (sig >= 0) {
		db->signals[sig].mux_parent = mux;
		db->signals[sig].first_range = first;
		db->signals[sig].n_ranges = (uint16_t)n;
		ps->mul_val_at[sig] = kw_at;
	}
	return end_statement(ps, "SG_MUL_VAL_");
}

/* ---- after the last statement ---- */

/* Long names (System{Message,Signal}LongSymbol) replace the short ones. */
static int rename_long(struct parser *ps)
{
	struct dbc *db = ps->db;
	for (uint32_t i = 0; i < db->n_messages; i++) {
		if (!ps->msg_long[i])
			continue;
		const char *n = dbc_text(db, ps->msg_long[i]);
		if (strlen(n) >= DBC_NAME_MAX || !is_alpha(n[0]))
			return SYNTAX(ps, ps->msg_long_at[i], "expected a long message name of 1..%d characters",
				      DBC_NAME_MAX - 1);
		const struct dbc_message *other = dbc_find_message_by_name(db, n);
		if (other && other != &db->messages[i])
			return SYNTAX(ps, ps->msg_long_at[i], "expected a new message name: '%s' is message at line %u",
				      n, other->line);
		memcpy(db->messages[i].name, n, strlen(n) + 1);
	}
	for (uint32_t i = 0; i < db->n_signals; i++) {
		if (!ps->sig_long[i])
			continue;
		const char *n = dbc_text(db, ps->sig_long[i]);
		if (strlen(n) >= DBC_NAME_MAX || !is_alpha(n[0]))
			return SYNTAX(ps, ps->sig_long_at[i], "expected a long signal name of 1..%d characters",
				      DBC_NAME_MAX - 1);
		const struct dbc_signal *other = dbc_find_signal(db, &db->messages[db->signals[i].message], n);
		if (other && other != &db->signals[i])
			return SYNTAX(ps, ps->sig_long_at[i], "expected a new signal name: '%s' is in the message already", n);
		memcpy(db->signals[i].name, n, strlen(n) + 1);
	}
	return 0;
}

static bool is_node(const struct dbc *db, const char *name)
{
	if (strcmp(name, NO_NODE) == 0)
		return true;
	for (uint32_t i = 0; i < db->n_nodes; i++)
		if (strcmp(db->nodes[i].name, name) == 0)
			return true;
	return false;
}

static void flaw_message(struct dbc_message *m, enum dbc_flaw f, struct dbc_where at)
{
	m->flaws |= (uint16_t)(1u << f);
	m->flaw_at[f - DBC_FLAW_SIGNAL_X_MAX] = at;
}

/* The first receiver on the signal's line (from at) that BU_ does not name. */
static void check_receivers(struct parser *ps, struct dbc_signal *s, const char *at)
{
	char name[DBC_NAME_MAX];
	const char *q = at;

	while (q && q < ps->end && *q != '\n') {
		if (!is_alpha(*q)) {
			q++;
			continue;
		}
		const char *n_at = q;
		while (q < ps->end && (is_alpha(*q) || is_digit(*q)))
			q++;
		size_t n = (size_t)(q - n_at);
		if (n < sizeof(name)) {
			memcpy(name, n_at, n);
			name[n] = '\0';
			if (is_node(ps->db, name))
				continue;
		}
		flaw_signal(ps, s, DBC_FLAW_RECEIVER, n_at);
		return;
	}
}

static int resolve(struct parser *ps)
{
	struct dbc *db = ps->db;
	int r = rename_long(ps);
	if (r < 0)
		return r;

	for (uint32_t i = 0; i < db->n_messages; i++) {
		struct dbc_message *m = &db->messages[i];
		if (!ps->cycle_set[i])
			m->cycle_time_ms = ps->cycle_default;
		int16_t f = ps->vff[i];
		if (!ps->vff_defined)
			m->fd = false; /* an undefined attribute has no meaning */
		else if (f == 1000 || f == 1001)
			m->fd = f == 1000;
		else if (f >= 0)
			m->fd = f < 64 && (ps->vff_fd_mask >> f & 1u) != 0;
		else if (ps->vff_default >= 0)
			m->fd = ps->vff_default == 1;
		else if (ps->vff_default <= -2) {
			int k = -2 - ps->vff_default;
			m->fd = k < 64 && (ps->vff_fd_mask >> k & 1u) != 0;
		}
		if (!m->fd && m->length > 8)
			flaw_message(m, DBC_FLAW_CLASSIC_LENGTH, ps->len_at[i]);
		if (m->transmitter[0] && !is_node(db, m->transmitter))
			flaw_message(m, DBC_FLAW_TRANSMITTER, ps->tx_at[i]);
		/* the root multiplexer: an M that SG_MUL_VAL_ did not place under another */
		uint32_t end = (uint32_t)m->first_signal + m->n_signals;
		unsigned roots = 0;
		m->multiplexer = -1;
		for (uint32_t s = m->first_signal; s < end; s++)
			if (db->signals[s].mux_kind == DBC_MUX_MULTIPLEXER) {
				if (roots == 0)
					m->multiplexer = (int32_t)s;
				else if (roots == 1)
					flaw_message(m, DBC_FLAW_MULTIPLEXERS, where_of(ps, ps->mux_at[s]));
				roots++;
			}
		/* multiplexed signals without SG_MUL_VAL_ hang on the root */
		for (uint32_t s = m->first_signal; s < end; s++) {
			struct dbc_signal *sig = &db->signals[s];
			if (sig->mux_kind != DBC_MUX_MULTIPLEXED && sig->mux_kind != DBC_MUX_BOTH)
				continue;
			if (sig->mux_parent >= 0)
				continue;
			if (roots == 0)
				return SYNTAX(ps, ps->mux_at[s], "expected a multiplexer signal (M) in message '%s' (line %u) for multiplexed signal '%s'",
					      m->name, m->line, sig->name);
			if (roots > 1)
				return SYNTAX(ps, ps->mux_at[s], "expected an SG_MUL_VAL_ naming the multiplexer of '%s': message '%s' has %u multiplexer (M) signals",
					      sig->name, m->name, roots);
			sig->mux_parent = m->multiplexer;
		}
	}
	/* receivers BU_ does not name (every BU_ is read by now) */
	for (uint32_t s = 0; s < db->n_signals; s++)
		check_receivers(ps, &db->signals[s], ps->rx_at[s]);
	/* multiplexer chains must end (SG_MUL_VAL_ could make a loop) */
	for (uint32_t s = 0; s < db->n_signals; s++) {
		int32_t k = (int32_t)s;
		unsigned depth = 0;
		while (k >= 0 && db->signals[k].mux_parent >= 0) {
			k = db->signals[k].mux_parent;
			if (++depth > DBC_MAX_MUX_DEPTH)
				return SYNTAX(ps, ps->mul_val_at[s] ? ps->mul_val_at[s] : ps->mux_at[s],
					      "expected multiplexers nested at most %d deep without a loop (signal '%s')",
					      DBC_MAX_MUX_DEPTH, db->signals[s].name);
		}
	}
	/* the id index, by insertion sort (start-up only, n small) */
	for (uint32_t i = 0; i < db->n_messages; i++) {
		uint16_t v = (uint16_t)i;
		uint64_t key = db->messages[i].id | (db->messages[i].extended ? DBC_ID_EXTENDED : 0u);
		uint32_t j = i;
		while (j > 0) {
			const struct dbc_message *o = &db->messages[db->by_id[j - 1]];
			uint64_t ok = o->id | (o->extended ? DBC_ID_EXTENDED : 0u);
			if (ok <= key)
				break;
			db->by_id[j] = db->by_id[j - 1];
			j--;
		}
		db->by_id[j] = v;
	}
	return 0;
}

/* Everything a parse fills, reset: a file parsed into storage that held
 * another keeps nothing of it (a node without CM_ had kept the old comment). */
static void empty(struct dbc *db)
{
	memset(db, 0, sizeof(*db));
	db->pool_used = 1;
}

static int parse_all(struct parser *ps)
{
	char kw[32];
	int r;

	/* a UTF-8 byte-order mark */
	if (ps->end - ps->p >= 3 && memcmp(ps->p, "\xEF\xBB\xBF", 3) == 0)
		ps->p += 3;
	for (;;) {
		skip_space(ps);
		if (at_end(ps))
			return resolve(ps);
		const char *kw_at = ps->p;
		if (!is_alpha(*ps->p))
			return SYNTAX(ps, kw_at, "expected a keyword (VERSION, NS_, BU_, BO_, SG_, CM_, BA_, VAL_, ...)");
		if ((r = lex_ident(ps, kw, sizeof(kw), "a keyword")) < 0)
			return r;
		if (strcmp(kw, "SG_") != 0)
			ps->cur_msg = -1;

		if (strcmp(kw, "VERSION") == 0)
			r = lex_string(ps, NULL, NULL, 0, "the version string");
		else if (strcmp(kw, "NS_") == 0)
			r = parse_ns(ps);
		else if (strcmp(kw, "BS_") == 0)
			r = parse_bs(ps);
		else if (strcmp(kw, "BU_") == 0)
			r = parse_bu(ps);
		else if (strcmp(kw, "BO_") == 0)
			r = parse_bo(ps);
		else if (strcmp(kw, "SG_") == 0)
			r = parse_sg(ps, kw_at);
		else if (strcmp(kw, "CM_") == 0)
			r = parse_cm(ps);
		else if (strcmp(kw, "BA_DEF_") == 0)
			r = parse_ba_def(ps);
		else if (strcmp(kw, "BA_DEF_DEF_") == 0)
			r = parse_ba_def_def(ps);
		else if (strcmp(kw, "BA_") == 0)
			r = parse_ba(ps);
		else if (strcmp(kw, "VAL_") == 0)
			r = parse_val(ps, kw_at);
		else if (strcmp(kw, "SIG_VALTYPE_") == 0)
			r = parse_sig_valtype(ps);
		else if (strcmp(kw, "SG_MUL_VAL_") == 0)
			r = parse_sg_mul_val(ps, kw_at);
		else if (strcmp(kw, "VAL_TABLE_") == 0 || strcmp(kw, "BO_TX_BU_") == 0 ||
			 strcmp(kw, "SIG_GROUP_") == 0 || strcmp(kw, "EV_") == 0 ||
			 strcmp(kw, "ENVVAR_DATA_") == 0 || strcmp(kw, "BU_SG_REL_") == 0 ||
			 strcmp(kw, "BU_EV_REL_") == 0 || strcmp(kw, "BU_BO_REL_") == 0 ||
			 strcmp(kw, "BA_REL_") == 0 || strcmp(kw, "BA_DEF_REL_") == 0 ||
			 strcmp(kw, "BA_DEF_DEF_REL_") == 0 || strcmp(kw, "BA_DEF_SGTYPE_") == 0 ||
			 strcmp(kw, "BA_SGTYPE_") == 0 || strcmp(kw, "SGTYPE_") == 0 ||
			 strcmp(kw, "SGTYPE_VAL_") == 0 || strcmp(kw, "SIG_TYPE_REF_") == 0 ||
			 strcmp(kw, "SIGTYPE_VALTYPE_") == 0 || strcmp(kw, "CAT_DEF_") == 0 ||
			 strcmp(kw, "CAT_") == 0 || strcmp(kw, "FILTER") == 0)
			r = skip_statement(ps, kw_at, kw);
		else
			r = SYNTAX(ps, kw_at, "expected a DBC keyword, not '%s'", kw);
		if (r < 0)
			return r;
	}
}

int dbc_parse_buffer(struct dbc *db, const char *buf, size_t len, const char *name,
		     struct diag *ret_err)
{
	/* the parser state is large (per-message and per-signal scratch): static
	 * storage would make the parser non-reentrant, so it lives on the heap
	 * for the duration of the parse (start-up only) */
	struct parser *ps = calloc(1, sizeof(*ps));
	if (!ps) {
		empty(db);
		diag_set(ret_err, name ? name : "<buffer>", 0, 0, -ENOMEM,
			 "expected memory for the parser's scratch state: %s", strerror(ENOMEM));
		return -ENOMEM;
	}
	empty(db);
	ps->buf = ps->p = ps->pos_ptr = ps->pos_line_start = buf;
	ps->end = buf + len;
	ps->pos_line = 1;
	ps->name = name ? name : "<buffer>";
	ps->db = db;
	ps->err = ret_err;
	ps->cur_msg = -1;
	ps->cycle_default = NO_CYCLE;
	ps->vff_default = -1;
	if (ret_err) {
		diag_clear(ret_err);
		snprintf(ret_err->file, sizeof(ret_err->file), "%s", ps->name);
	}
	int r = parse_all(ps);
	free(ps);
	if (r < 0)
		empty(db);
	else if (ret_err)
		ret_err->file[0] = '\0';
	return r;
}

int dbc_parse_file(struct dbc *db, const char *path, struct diag *ret_err)
{
	int r = 0;
	char *buf = NULL;
	size_t len = 0;
	const char *what = "";
	int fd = open(path, O_RDONLY | O_CLOEXEC);
	if (fd < 0) {
		r = -errno;
		what = "a readable file";
		goto out;
	}
	struct stat st;
	if (fstat(fd, &st) < 0) {
		r = -errno;
		what = "a readable file";
		goto out;
	}
	if (!S_ISREG(st.st_mode) || (uint64_t)st.st_size > MAX_FILE_BYTES) {
		r = S_ISREG(st.st_mode) ? -EFBIG : -EINVAL;
		what = "a regular file of at most 64 MiB";
		goto out;
	}
	len = (size_t)st.st_size;
	buf = malloc(len + 1);
	if (!buf) {
		r = -ENOMEM;
		what = "memory for the file";
		goto out;
	}
	for (size_t got = 0; got < len;) {
		ssize_t n = read(fd, buf + got, len - got);
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0) {
			r = -errno;
			what = "a readable file";
			goto out;
		}
		if (n == 0) {
			len = got; /* shrank while reading */
			break;
		}
		got += (size_t)n;
	}
	r = dbc_parse_buffer(db, buf, len, path, ret_err);
	what = NULL;
out:
	if (fd >= 0)
		close(fd);
	free(buf);
	if (r < 0 && what) {
		empty(db);
		diag_set(ret_err, path, 0, 0, r, "expected %s: %s", what, strerror(-r));
	}
	return r;
}

const char *dbc_text(const struct dbc *db, dbc_text_ref ref)
{
	return ref < db->pool_used ? db->pool + ref : "";
}

const struct dbc_message *dbc_find_message(const struct dbc *db, uint32_t can_id)
{
	uint32_t lo = 0, hi = db->n_messages;
	while (lo < hi) {
		uint32_t mid = lo + (hi - lo) / 2;
		const struct dbc_message *m = &db->messages[db->by_id[mid]];
		uint32_t key = m->id | (m->extended ? DBC_ID_EXTENDED : 0u);
		if (key == can_id)
			return m;
		if (key < can_id)
			lo = mid + 1;
		else
			hi = mid;
	}
	return NULL;
}

const struct dbc_message *dbc_find_message_by_name(const struct dbc *db, const char *name)
{
	for (uint32_t i = 0; i < db->n_messages; i++)
		if (strcmp(db->messages[i].name, name) == 0)
			return &db->messages[i];
	return NULL;
}

const struct dbc_signal *dbc_find_signal(const struct dbc *db, const struct dbc_message *msg,
					 const char *name)
{
	uint32_t first = msg ? msg->first_signal : 0;
	uint32_t n = msg ? msg->n_signals : db->n_signals;
	for (uint32_t i = first; i < first + n; i++)
		if (strcmp(db->signals[i].name, name) == 0)
			return &db->signals[i];
	return NULL;
}

const struct dbc_message *dbc_signal_message(const struct dbc *db, const struct dbc_signal *sig)
{
	return &db->messages[sig->message];
}

bool dbc_signal_flaw(const struct dbc_signal *sig, enum dbc_flaw f, struct dbc_where *ret_at)
{
	if (f < 0 || f >= DBC_FLAW_SIGNAL_X_MAX || !(sig->flaws >> f & 1u))
		return false;
	if (ret_at) {
		ret_at->line = sig->line;
		ret_at->column = sig->flaw_column[f];
	}
	return true;
}

bool dbc_message_flaw(const struct dbc_message *msg, enum dbc_flaw f, struct dbc_where *ret_at)
{
	if (f < DBC_FLAW_SIGNAL_X_MAX || f >= DBC_FLAW_X_MAX || !(msg->flaws >> f & 1u))
		return false;
	if (ret_at)
		*ret_at = msg->flaw_at[f - DBC_FLAW_SIGNAL_X_MAX];
	return true;
}

const char *dbc_flaw_name(enum dbc_flaw f)
{
	static const char *const names[DBC_FLAW_X_MAX] = {
		[DBC_FLAW_FACTOR] = "a factor of 0, subnormal or not finite",
		[DBC_FLAW_OFFSET] = "an offset that is not finite",
		[DBC_FLAW_RANGE] = "a minimum above its maximum (or one not finite)",
		[DBC_FLAW_SIGNED_BIT] = "a signed 1-bit field (raw values 0 and -1)",
		[DBC_FLAW_RECEIVER] = "a receiver that BU_ does not name",
		[DBC_FLAW_CLASSIC_LENGTH] = "over 8 bytes without a CAN FD frame format (VFrameFormat)",
		[DBC_FLAW_MULTIPLEXERS] = "a second multiplexer (M) that no SG_MUL_VAL_ nests",
		[DBC_FLAW_TRANSMITTER] = "a transmitter that BU_ does not name",
	};
	return f >= 0 && f < DBC_FLAW_X_MAX ? names[f] : "(invalid)";
}

const char *dbc_value_text(const struct dbc *db, const struct dbc_signal *sig, int64_t raw)
{
	for (uint32_t i = sig->first_value; i < sig->first_value + sig->n_values; i++)
		if (db->values[i].raw == raw)
			return dbc_text(db, db->values[i].text);
	return NULL;
}

int dbc_value_raw(const struct dbc *db, const struct dbc_signal *sig, const char *text,
		  int64_t *ret_raw)
{
	for (uint32_t i = sig->first_value; i < sig->first_value + sig->n_values; i++)
		if (strcmp(dbc_text(db, db->values[i].text), text) == 0) {
			*ret_raw = db->values[i].raw;
			return 0;
		}
	return -ENOENT;
}
