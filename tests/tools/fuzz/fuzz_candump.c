/* Fuzz target: the candump log reader on any bytes, with the formatter as its round-trip oracle:
 * every frame read formats back to a line that parses to the same frame and formats to the
 * same text; the reader ends, and errors say where. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "fuzz.h"
#include "gripd/candump.h"

static void check_same(const struct candump_line *la, const struct candump_line *lb, const char *text)
{
	const struct canframe *a = &la->frame, *b = &lb->frame;

	FUZZ_CHECK(a->time_us == b->time_us && a->id == b->id && a->len == b->len &&
		   a->len8_dlc == b->len8_dlc && a->flags == b->flags &&
		   la->fd_flags_other == lb->fd_flags_other && la->sec_digits == lb->sec_digits &&
		   la->dir == lb->dir && strcmp(la->ifname, lb->ifname) == 0,
		   "'%s' parses to another frame than the one formatted", text);
	if (!(a->flags & CANFRAME_REMOTE))
		FUZZ_CHECK(memcmp(a->data, b->data, a->len) == 0, "'%s': payload differs after the round trip", text);
}

/* format -> parse -> format of a frame the parser accepted */
static void round_trip(const struct candump_line *l)
{
	const struct canframe *f = &l->frame;
	char text[CANDUMP_TEXT_MAX], again[CANDUMP_TEXT_MAX];
	struct candump_line back;
	struct diag err;
	int n, n2, r;

	FUZZ_CHECK(f->len <= CANFRAME_DATA_MAX, "a frame of %u bytes", f->len);
	FUZZ_CHECK(!(f->flags & CANFRAME_FD) || canframe_fd_len_valid(f->len), "an FD frame of %u bytes", f->len);
	FUZZ_CHECK((f->flags & CANFRAME_FD) || f->len <= CANFRAME_CLASSIC_MAX, "a classic frame of %u bytes", f->len);
	n = candump_format(l, text, sizeof(text));
	FUZZ_CHECK(n > 0 && (size_t)n < sizeof(text), "a frame the parser accepted does not format (%d)", n);
	FUZZ_CHECK(strlen(text) == (size_t)n, "candump_format returned %d for %zu characters", n, strlen(text));
	memset(&back, 0xA5, sizeof(back));
	r = candump_parse(text, (size_t)n, &back, &err);
	FUZZ_CHECK(r == 0, "the formatted line '%s' does not parse: %d col %u %s", text, r, err.column, err.msg);
#ifdef GRIPD_FUZZ_TWIN
	back.frame.time_us++; /* the twin: a parser off by a microsecond must be caught */
#endif
	check_same(l, &back, text);
	n2 = candump_format(&back, again, sizeof(again));
	FUZZ_CHECK(n2 == n && memcmp(text, again, (size_t)n) == 0, "'%s' formats back as '%s'", text, again);
	/* too small a buffer is refused, not overrun */
	FUZZ_CHECK(candump_format(l, again, (size_t)n) == -ENOSPC, "a buffer of %d bytes for '%s' not refused", n, text);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct candump_line f;
	struct diag err;
	struct candump_reader rd;
	uint64_t frames = 0, errors = 0;
	FILE *fp;
	int r;

	/* the whole input as one line */
	memset(&f, 0x5A, sizeof(f));
	r = candump_parse((const char *)data, size, &f, &err);
	FUZZ_CHECK(r == 0 || r == CANDUMP_SKIP || r == -EINVAL || r == -ERANGE, "candump_parse returned %d", r);
	if (r == 0)
		round_trip(&f);
	else if (r < 0)
		FUZZ_CHECK(err.msg[0] != '\0' && err.column >= 1 && err.column <= size + 1,
			   "error %d at column %u of %zu bytes without a message", r, err.column, size);
	/* its fast path for common lines gives what the general parser gives */
	{
		struct candump_line g;
		struct diag err2;
		int r2;

		memset(&g, 0x5A, sizeof(g));
		r2 = candump_parse_reference((const char *)data, size, &g, &err2);
		FUZZ_CHECK(r2 == r, "candump_parse %d, the general parser %d", r, r2);
		if (r == 0)
			FUZZ_CHECK(f.frame.time_us == g.frame.time_us && f.frame.id == g.frame.id &&
					   f.frame.flags == g.frame.flags && f.frame.len == g.frame.len &&
					   f.frame.len8_dlc == g.frame.len8_dlc &&
					   memcmp(f.frame.data, g.frame.data, sizeof(f.frame.data)) == 0 &&
					   f.sec_digits == g.sec_digits &&
					   f.fd_flags_other == g.fd_flags_other && f.dir == g.dir &&
					   memcmp(f.ifname, g.ifname, sizeof(f.ifname)) == 0,
				   "candump_parse and the general parser read different lines");
		else if (r < 0)
			FUZZ_CHECK(err.column == err2.column && strcmp(err.msg, err2.msg) == 0,
				   "candump_parse and the general parser report different errors");
	}

	/* the input as a log */
	if (size == 0)
		return 0;
	fp = fmemopen((void *)(uintptr_t)data, size, "r");
	FUZZ_CHECK(fp != NULL, "fmemopen failed");
	candump_reader_init(&rd, fp, "<fuzz input>");
	for (;;) {
		uint64_t before = rd.line;

		r = candump_read_frame(&rd, &f, &err);
		if (r == 0)
			break;
		FUZZ_CHECK(rd.line > before, "the reader did not move on (line %llu)", (unsigned long long)rd.line);
		FUZZ_CHECK(rd.line <= size, "line %llu of a %zu-byte log", (unsigned long long)rd.line, size);
		if (r == 1) {
			frames++;
			round_trip(&f);
		} else {
			errors++;
			FUZZ_CHECK(r == -EINVAL || r == -ERANGE || r == -EMSGSIZE, "candump_read_frame returned %d", r);
			FUZZ_CHECK(err.line == rd.line, "error on line %llu reported as line %llu",
				   (unsigned long long)rd.line, (unsigned long long)err.line);
		}
	}
	FUZZ_CHECK(frames + errors + rd.skipped <= rd.line, "more results than lines");
	fclose(fp);
	return 0;
}
