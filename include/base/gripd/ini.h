/* INI reader (systemd-unit-like syntax) for gripd's configuration: start-up only, fixed tables. */
#ifndef GRIPD_INI_H
#define GRIPD_INI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/diag.h"

/*
 * Syntax, line by line (after trimming blanks and tabs at both ends; a
 * trailing "\r" of a CRLF line end and a UTF-8 byte-order mark on the first
 * line are dropped):
 *   (empty)                  ignored
 *   # text   or   ; text     comment, ignored
 *   [name]                   starts section "name" (name trimmed, not empty)
 *   key = value              an entry of the current section; key made of
 *                            letters, digits and "_.-"; value trimmed, may be
 *                            wrapped in "..." or '...' to keep blanks
 * There are no inline comments ("x = 1 # y" has the value "1 # y"), no
 * escapes and no line continuations. A key may repeat (ini_get returns the
 * last one); a section name may repeat, its entries then all belong to that
 * name.
 */

#define INI_LINE_MAX 1024 /* longest line, in bytes, without the line end */
#define INI_NAME_MAX 64   /* section and key names, including the NUL */
#define INI_VALUE_MAX 512 /* values, including the NUL */
#define INI_PATH_MAX 256  /* file names kept for messages, including the NUL */
#define INI_FILES_MAX 8   /* files (or buffers) one struct ini may hold */

_Static_assert(INI_VALUE_MAX <= INI_LINE_MAX + 1, "a value fits on one line");

struct ini_entry {
	char section[INI_NAME_MAX];
	char key[INI_NAME_MAX];
	char value[INI_VALUE_MAX];
	uint16_t file;    /* index into ini.files */
	uint32_t line;    /* 1-based */
	uint32_t column;  /* 1-based byte column where the value starts */
	bool used;        /* set by every lookup that found it */
};

struct ini_section {
	char name[INI_NAME_MAX];
	uint16_t file;
	uint32_t line;
};

/* The caller owns the entry and section tables (sizes are its choice). */
struct ini {
	struct ini_entry *entries;
	size_t entries_max;
	size_t n_entries;
	struct ini_section *sections;
	size_t sections_max;
	size_t n_sections;
	char files[INI_FILES_MAX][INI_PATH_MAX];
	size_t n_files;
};

void ini_init(struct ini *ini, struct ini_entry *entries, size_t entries_max,
	      struct ini_section *sections, size_t sections_max);

/* Append the entries of a file / a buffer (name is used in messages). More
 * than one file may be read into the same struct ini (drop-ins); sections
 * do not carry over from one file to the next. On error the entries read
 * so far stay, the error is described in *err (struct diag: file, line,
 * column, the message without them) and a negative errno is
 * returned: -EINVAL syntax, -ENOSPC a table is full, -ENAMETOOLONG a line
 * or field too long, or the errno of open/read. */
int ini_parse_file(struct ini *ini, const char *path, struct diag *err);
int ini_parse_buffer(struct ini *ini, const char *name, const char *buf, size_t len,
		     struct diag *err);

/* Lookups mark what they find as used. ini_get: the last entry of that key
 * in that section (all of them are marked), NULL if none. */
const struct ini_entry *ini_get(struct ini *ini, const char *section, const char *key);

/* Section headers in file order: start with prev = NULL. */
const struct ini_section *ini_section_next(const struct ini *ini, const struct ini_section *prev);

/* Typed getters. Return 0 and set *ret, or a negative errno with *ret
 * untouched and *err filled (err may be NULL):
 *   -ENOENT  no such key (so a caller with a default may preset *ret and
 *            ignore -ENOENT); the message names file and section
 *   -EINVAL  the value does not parse as the type
 *   -ERANGE  outside min..max
 * Formatted (diag_format), messages read "file:line: key 'k' in [s]: ...";
 * err->code is the errno returned. */
int ini_get_str(struct ini *ini, const char *section, const char *key, const char **ret,
		struct diag *err);
int ini_get_double(struct ini *ini, const char *section, const char *key, double min,
		   double max, double *ret, struct diag *err);
/* Decimal or 0x-prefixed hexadecimal, no sign. */
int ini_get_uint(struct ini *ini, const char *section, const char *key, unsigned long min,
		 unsigned long max, unsigned long *ret, struct diag *err);
/* 1 yes y true t on / 0 no n false f off, any case (systemd's words). */
int ini_get_bool(struct ini *ini, const char *section, const char *key, bool *ret,
		 struct diag *err);

/* The first entry no lookup has used as an error: -EINVAL with
 * "file:line: unknown key 'k' in [s]", 0 if every entry was used. */
int ini_check_unused(const struct ini *ini, struct diag *err);

/* For a consumer's own complaint about an entry: fills *err with the
 * entry's file and line and "key 'k' in [s]: <fmt...>", returns -EINVAL. */
int ini_entry_error(const struct ini *ini, const struct ini_entry *e, struct diag *err,
		    const char *fmt, ...) __attribute__((format(printf, 4, 5)));

#endif
