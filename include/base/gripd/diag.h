/* diag: where and why an input was refused — the one form of diagnostic that
 * every parser and validator of gripd fills (INI, DBC, candump, the
 * configuration, the parameter checks of the core). Library code fills it
 * and returns a negative errno; the daemon formats and logs it once. */
#ifndef GRIPD_DIAG_H
#define GRIPD_DIAG_H

#include <stddef.h>
#include <stdint.h>

#define DIAG_FILE_MAX 256 /* a file name or a label ("<buffer>"), with the NUL */
#define DIAG_MSG_MAX 384  /* what is wrong, with the NUL */

struct diag {
	char file[DIAG_FILE_MAX]; /* "" when no file applies (a parameter check) */
	uint64_t line;            /* 1-based; 0 when no line applies */
	uint32_t column;          /* 1-based byte column; 0 when none applies */
	int code;                 /* the negative errno returned with it; 0 = none */
	char msg[DIAG_MSG_MAX];   /* what is wrong, without file and position */
};

/* Empty: no file, no position, code 0, "" (d may be NULL). */
void diag_clear(struct diag *d);

/* Fill every field (d may be NULL: nothing is done). file may be NULL for
 * none; the message is formatted with fmt and truncated to DIAG_MSG_MAX. */
__attribute__((format(printf, 6, 7)))
void diag_set(struct diag *d, const char *file, uint64_t line, uint32_t column, int code,
	      const char *fmt, ...);

/* "file:line:column: msg", leaving out what is absent ("file:line: msg",
 * "file: msg", "msg"). Returns what snprintf returns. */
int diag_format(const struct diag *d, char *buf, size_t size);

#endif
