/* candump -l log lines (can-utils format): parse one line into a frame, format a frame back, read lines. */
#ifndef GRIPD_CANDUMP_H
#define GRIPD_CANDUMP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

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
#define CANDUMP_DATA_MAX 64     /* CAN FD payload */
#define CANDUMP_CLASSIC_MAX 8
#define CANDUMP_SEC_DIGITS_MAX 12
#define CANDUMP_SFF_MAX 0x7FFu
#define CANDUMP_EFF_MAX 0x1FFFFFFFu
#define CANDUMP_ERR_FLAG 0x20000000u /* CAN_ERR_FLAG of <linux/can.h> */
#define CANDUMP_FD_BRS 0x01u
#define CANDUMP_FD_ESI 0x02u
#define CANDUMP_FD_FDF 0x04u

/* The longest text candump_format can produce, plus the NUL:
 * "(" sec "." usec ") " ifname " " id "##" flag data " R" */
#define CANDUMP_TEXT_MAX                                                                   \
	(1 + CANDUMP_SEC_DIGITS_MAX + 1 + 6 + 2 + (CANDUMP_IFNAME_MAX - 1) + 1 + 8 + 2 + 1 +  \
	 2 * CANDUMP_DATA_MAX + 2 + 1)

/* The longest line the reader takes (real lines are under CANDUMP_TEXT_MAX;
 * the slack allows for blanks). */
#define CANDUMP_LINE_MAX 512
_Static_assert(CANDUMP_LINE_MAX >= CANDUMP_TEXT_MAX, "the reader takes every line the formatter writes");

struct candump_frame {
	uint64_t ts_us;     /* timestamp, microseconds (the log's own clock) */
	uint32_t id;        /* 11- or 29-bit id; for an error frame the error class bits */
	uint8_t len;        /* payload bytes (remote frame: requested length) */
	uint8_t len8_dlc;   /* classic 8-byte frame sent with raw DLC 9..15, else 0 */
	uint8_t fd_flags;   /* CAN FD flags nibble (CANDUMP_FD_*) */
	uint8_t sec_digits; /* width of the seconds field as read; 0 = no padding */
	bool extended;      /* 8-digit id */
	bool fd;
	bool remote;
	bool error;         /* error frame (8-digit id with CANDUMP_ERR_FLAG) */
	char dir;           /* '\0', or candump's 'R' (received) / 'T' (transmitted) mark */
	char ifname[CANDUMP_IFNAME_MAX];
	uint8_t data[CANDUMP_DATA_MAX];
};

/* Where a line went wrong: column is 1-based, msg says what was expected. */
struct candump_error {
	uint64_t line;   /* set by the reader; 0 from candump_parse */
	uint32_t column; /* 0 if none */
	char msg[128];
};

#define CANDUMP_SKIP 1 /* a line that does not start with '(' (canplayer skips them) */

/* Parse one line of len bytes (a trailing "\n" or "\r\n" is allowed; no NUL
 * needed). Returns 0 with *ret filled, CANDUMP_SKIP, or a negative errno
 * with *ret untouched and *err filled: -EINVAL for malformed text, -ERANGE
 * for an id, length or timestamp out of range. err may be NULL. */
int candump_parse(const char *line, size_t len, struct candump_frame *ret,
		  struct candump_error *err);

/* Format a frame as a line without the line end. Returns the length (not
 * counting the NUL), -ENOSPC if size is too small (CANDUMP_TEXT_MAX always
 * suffices) or -EINVAL if the frame cannot be written (length, id, ...). */
int candump_format(const struct candump_frame *f, char *buf, size_t size);

/* FD payload lengths the bus can carry: 0..8, 12, 16, 20, 24, 32, 48, 64. */
bool candump_fd_len_valid(unsigned len);

/* Line reader over a FILE (a file or stdin), fixed buffer, no heap. */
struct candump_reader {
	FILE *f;
	uint64_t line;    /* number of the last line read, 1-based */
	uint64_t skipped; /* lines candump_read_frame skipped */
	char buf[CANDUMP_LINE_MAX + 1]; /* one more byte tells "too long" apart */
};

void candump_reader_init(struct candump_reader *r, FILE *f);

/* The next line, without its line end: returns 1 with *ret_line and *ret_len
 * (valid until the next call), 0 at end of file, -EMSGSIZE for a line
 * longer than CANDUMP_LINE_MAX (the rest of it is consumed, so reading can
 * go on with the next line), -EIO on a read error. */
int candump_read_line(struct candump_reader *r, const char **ret_line, size_t *ret_len);

/* The next frame, skipping the lines candump_parse skips: 1 with *ret,
 * 0 at end of file, or a negative errno with err->line and err->column set
 * (the reader can go on with the next line). */
int candump_read_frame(struct candump_reader *r, struct candump_frame *ret,
		       struct candump_error *err);

/* Write a frame as one line with "\n": 0 or -EIO / -EINVAL. */
int candump_write(FILE *f, const struct candump_frame *fr);

#endif
