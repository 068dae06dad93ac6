/* candump -l log lines (can-utils format), one of the forms a CAN frame (canframe.h) travels in:
 * parse a line into a frame and what only the line says, format it back, read lines. */
#ifndef GRIPD_CANDUMP_H
#define GRIPD_CANDUMP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "gripd/canframe.h"
#include "gripd/diag.h"

/*
 * A line is "(<sec>.<usec>) <ifname> <frame>[ R| T]", where <frame> is
 *   III#DD...            classic, 3 hex digits: standard 11-bit id
 *   IIIIIIII#DD...       classic, 8 hex digits: extended 29-bit id, or an
 *                        error frame when bit 0x20000000 (CAN_ERR_FLAG) is set
 *   ...#DD..._L          classic 8-byte frame sent with raw DLC L (9..F)
 *   ...#R[L]             remote frame, optional requested length L (0..8)
 *   ...##F DD...         CAN FD with flags nibble F (BRS 1, ESI 2, FDF 4),
 *                        written without the blank
 * The optional trailing " R"/" T" is candump's receive/transmit mark.
 * Hex is read in either case and written in upper case, as candump does.
 * <usec> has exactly 6 digits; the width of <sec> is kept so that a
 * zero-padded log ("(0000046408.584930)") formats back unchanged.
 */

#define CANDUMP_IFNAME_MAX 16   /* IFNAMSIZ: 15 characters and the NUL */
#define CANDUMP_SEC_DIGITS_MAX 12
#define CANDUMP_ERR_FLAG 0x20000000u /* CAN_ERR_FLAG of <linux/can.h>: an error frame's id */
#define CANDUMP_FD_BRS 0x01u    /* the FD flags nibble */
#define CANDUMP_FD_ESI 0x02u
#define CANDUMP_FD_FDF 0x04u

/* The longest text candump_format can produce, plus the NUL:
 * "(" sec "." usec ") " ifname " " id "##" flag data " R" */
#define CANDUMP_TEXT_MAX                                                                   \
	(1 + CANDUMP_SEC_DIGITS_MAX + 1 + 6 + 2 + (CANDUMP_IFNAME_MAX - 1) + 1 + 8 + 2 + 1 +  \
	 2 * CANFRAME_DATA_MAX + 2 + 1)

/* The longest line the reader takes (real lines are under CANDUMP_TEXT_MAX;
 * the slack allows for blanks). */
#define CANDUMP_LINE_MAX 512
_Static_assert(CANDUMP_LINE_MAX >= CANDUMP_TEXT_MAX, "the reader takes every line the formatter writes");

/* One log line: the frame, and what only the line says. */
struct candump_line {
	struct canframe frame;   /* frame.time_us: the log's own clock */
	uint8_t sec_digits;      /* width of the seconds field as read; 0 = no padding */
	uint8_t fd_flags_other;  /* bits of the FD flags nibble the frame has no flag for
				  * (CANDUMP_FD_FDF, 0x08), kept to write the line back */
	char dir;                /* '\0', or candump's 'R' (received) / 'T' (transmitted) mark */
	char ifname[CANDUMP_IFNAME_MAX];
};

#define CANDUMP_SKIP 1 /* a line that does not start with '(' (canplayer skips them) */

/* Parse one line of len bytes (a trailing "\n" or "\r\n" is allowed; no NUL
 * needed). Returns 0 with *ret filled, CANDUMP_SKIP, or a negative errno
 * with *ret untouched and *err filled (no file, line 0; column 1-based, msg
 * says what was expected): -EINVAL for malformed text, -ERANGE for an id,
 * length or timestamp out of range. err may be NULL. */
int candump_parse(const char *line, size_t len, struct candump_line *ret, struct diag *err);

/* candump_parse's general parser alone, without its fast path for the
 * common line (a classic frame, single blanks, no mark): the same results.
 * Public so that test_candump can compare the two. */
int candump_parse_reference(const char *line, size_t len, struct candump_line *ret, struct diag *err);

/* The line frame f makes on interface ifname: no padding of the seconds,
 * no direction mark. Returns 0, or -EINVAL (*ret untouched) for an empty
 * name or one of CANDUMP_IFNAME_MAX bytes or more. */
int candump_line_set(struct candump_line *ret, const struct canframe *f, const char *ifname);

/* Format a line without the line end. Returns the length (not counting the
 * NUL), -ENOSPC if size is too small (CANDUMP_TEXT_MAX always suffices) or
 * -EINVAL if the line cannot be written (length, id, ...). */
int candump_format(const struct candump_line *l, char *buf, size_t size);

/* The lines of frames[0..n_frames) at l's time on l's interface (with l's
 * sec_digits, fd_flags_other and mark; the frames' own time_us is not
 * used), each with its line end: the same text as candump_format gives each
 * frame put in l, the time and interface formatted once. Returns the length
 * (not counting the NUL), -ENOSPC if size is too small (buf untouched;
 * n_frames * CANDUMP_TEXT_MAX + 1 always suffices) or -EINVAL if a line
 * cannot be written. */
int candump_format_set(const struct candump_line *l, const struct canframe *frames, size_t n_frames,
		       char *buf, size_t size);

/* Line reader over a FILE (a file, a pipe or stdin), fixed buffer, no heap.
 * It reads blocks and splits them into lines itself: a line is returned
 * where it lies in the block, without a copy. A stream with a descriptor is
 * read with read(2) on it, which returns what a pipe holds without waiting
 * for a whole block (fread would), so a replay from a pipe goes on line by
 * line as before; a stream without one (fmemopen) is read with fread.
 * Nothing else may read from the stream while the reader does. */
#define CANDUMP_READ_BLOCK 65536
_Static_assert(CANDUMP_READ_BLOCK >= 4 * (CANDUMP_LINE_MAX + 2),
	       "a part line moved to the block's start leaves room to read the rest");

struct candump_reader {
	FILE *f;
	const char *name; /* the log's name in diagnostics ("<stdin>"); outlives the reader */
	uint64_t line;    /* number of the last line read, 1-based */
	uint64_t skipped; /* lines candump_read_frame skipped */
	size_t head;      /* buf[head, tail): read from the stream, not yet returned */
	size_t tail;
	char buf[CANDUMP_READ_BLOCK];
};

/* name: the log's file name, or "<stdin>"; it must outlive the reader. */
void candump_reader_init(struct candump_reader *r, FILE *f, const char *name);

/* The next line, without its line end: returns 1 with *ret_line and *ret_len
 * (valid until the next call), 0 at end of file, -EMSGSIZE for a line
 * longer than CANDUMP_LINE_MAX (the rest of it is consumed, so reading can
 * go on with the next line), -EIO on a read error (an interrupted read
 * too: a signal that should stop the caller). */
int candump_read_line(struct candump_reader *r, const char **ret_line, size_t *ret_len);

/* The next line that holds a frame, skipping the lines candump_parse skips
 * (the daemon reads line by line to count every kind of line; this is the
 * reader for the library's other users: the tests, the HIL player):
 * 1 with *ret, 0 at end of file, or a negative errno with *err naming the
 * reader's file, the line and the column (the reader can go on with the
 * next line). err may be NULL. */
int candump_read_frame(struct candump_reader *r, struct candump_line *ret, struct diag *err);

/* Write a line with "\n": 0 or -EIO / -EINVAL. */
int candump_write(FILE *f, const struct candump_line *l);

#endif
