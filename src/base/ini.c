/* INI reader: systemd-unit-like files into caller-owned tables, with file:line for every entry. */
#include "gripd/ini.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

struct ini_parse {
	struct ini *ini;
	uint16_t file;
	bool have_section;
	char section[INI_NAME_MAX];
	struct diag *err;
};

/* The message without file and position; err->code -EINVAL, set otherwise by
 * coded() where another errno is returned. */
static void err_vset(struct diag *err, const char *file, uint32_t line, uint32_t column,
		     const char *fmt, va_list ap)
{
	char what[DIAG_MSG_MAX];

	if (!err)
		return;
	vsnprintf(what, sizeof(what), fmt, ap);
	diag_set(err, file, line, column, -EINVAL, "%s", what);
}

static void __attribute__((format(printf, 5, 6)))
err_set(struct diag *err, const char *file, uint32_t line, uint32_t column, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	err_vset(err, file, line, column, fmt, ap);
	va_end(ap);
}

/* The errno a failure returns, in its diagnostic too. */
static int coded(struct diag *err, int code)
{
	if (err)
		err->code = code;
	return code;
}

void ini_init(struct ini *ini, struct ini_entry *entries, size_t entries_max,
	      struct ini_section *sections, size_t sections_max)
{
	memset(ini, 0, sizeof(*ini));
	ini->entries = entries;
	ini->entries_max = entries_max;
	ini->sections = sections;
	ini->sections_max = sections_max;
}

static bool is_blank(char c)
{
	return c == ' ' || c == '\t';
}

static bool is_key_char(char c)
{
	return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
	       c == '_' || c == '.' || c == '-';
}

/* Column (1-based) of p within the line starting at base. */
static uint32_t col_of(const char *base, const char *p)
{
	return (uint32_t)(p - base) + 1u;
}

#define PERR(ps, lineno, col, ...)                                                           \
	err_set((ps)->err, (ps)->ini->files[(ps)->file], (lineno), (col), __VA_ARGS__)

static int parse_section(struct ini_parse *ps, uint32_t lineno, const char *base, const char *p,
			 const char *end)
{
	struct ini *ini = ps->ini;
	const char *close = memchr(p, ']', (size_t)(end - p));
	const char *n0 = p + 1, *n1, *q;
	struct ini_section *s;

	if (!close) {
		PERR(ps, lineno, col_of(base, end), "expected ']' to close the section header");
		return -EINVAL;
	}
	while (n0 < close && is_blank(*n0))
		n0++;
	n1 = close;
	while (n1 > n0 && is_blank(n1[-1]))
		n1--;
	if (n0 == n1) {
		PERR(ps, lineno, col_of(base, n0), "expected a section name between '[' and ']'");
		return -EINVAL;
	}
	for (q = n0; q < n1; q++) {
		if (*q == '[' || (unsigned char)*q < 0x20 || *q == 0x7f) {
			PERR(ps, lineno, col_of(base, q),
			     "expected a printable section name, not byte 0x%02X",
			     (unsigned)(unsigned char)*q);
			return -EINVAL;
		}
	}
	if ((size_t)(n1 - n0) >= INI_NAME_MAX) {
		PERR(ps, lineno, col_of(base, n0), "section name longer than %d bytes",
		     INI_NAME_MAX - 1);
		return -ENAMETOOLONG;
	}
	for (q = close + 1; q < end && is_blank(*q); q++)
		;
	if (q < end) {
		PERR(ps, lineno, col_of(base, q), "expected end of line after ']'");
		return -EINVAL;
	}
	if (ini->n_sections >= ini->sections_max) {
		PERR(ps, lineno, col_of(base, p), "more than %zu sections (table full)",
		     ini->sections_max);
		return -ENOSPC;
	}
	s = &ini->sections[ini->n_sections++];
	memcpy(s->name, n0, (size_t)(n1 - n0));
	s->name[n1 - n0] = '\0';
	s->file = ps->file;
	s->line = lineno;
	memcpy(ps->section, s->name, sizeof(ps->section));
	ps->have_section = true;
	return 0;
}

static int parse_assignment(struct ini_parse *ps, uint32_t lineno, const char *base,
			    const char *p, const char *end)
{
	struct ini *ini = ps->ini;
	const char *k1 = p, *q, *v0, *v1;
	struct ini_entry *e;

	while (k1 < end && is_key_char(*k1))
		k1++;
	q = k1;
	while (q < end && is_blank(*q))
		q++;
	if (q == end || *q != '=') {
		if (k1 == p)
			PERR(ps, lineno, col_of(base, p), "expected a key (letters, digits, '_.-')");
		else
			PERR(ps, lineno, col_of(base, q), "expected '=' after key '%.*s'",
			     (int)(k1 - p), p);
		return -EINVAL;
	}
	if (k1 == p) {
		PERR(ps, lineno, col_of(base, p), "expected a key before '='");
		return -EINVAL;
	}
	if ((size_t)(k1 - p) >= INI_NAME_MAX) {
		PERR(ps, lineno, col_of(base, p), "key longer than %d bytes", INI_NAME_MAX - 1);
		return -ENAMETOOLONG;
	}
	if (!ps->have_section) {
		PERR(ps, lineno, col_of(base, p),
		     "expected a [section] header before the first key");
		return -EINVAL;
	}
	v0 = q + 1;
	while (v0 < end && is_blank(*v0))
		v0++;
	v1 = end;
	if (v0 < end && (*v0 == '"' || *v0 == '\'')) {
		const char *close = memchr(v0 + 1, *v0, (size_t)(end - v0 - 1));

		if (!close) {
			PERR(ps, lineno, col_of(base, end), "expected a closing %c to match the one at column %u",
			     *v0, col_of(base, v0));
			return -EINVAL;
		}
		if (close + 1 != end) {
			PERR(ps, lineno, col_of(base, close + 1),
			     "expected end of line after the closing quote");
			return -EINVAL;
		}
		v0++;
		v1 = close;
	}
	if ((size_t)(v1 - v0) >= INI_VALUE_MAX) {
		PERR(ps, lineno, col_of(base, v0), "value longer than %d bytes", INI_VALUE_MAX - 1);
		return -ENAMETOOLONG;
	}
	if (ini->n_entries >= ini->entries_max) {
		PERR(ps, lineno, col_of(base, p), "more than %zu entries (table full)",
		     ini->entries_max);
		return -ENOSPC;
	}
	e = &ini->entries[ini->n_entries++];
	memcpy(e->section, ps->section, sizeof(e->section));
	memcpy(e->key, p, (size_t)(k1 - p));
	e->key[k1 - p] = '\0';
	memcpy(e->value, v0, (size_t)(v1 - v0));
	e->value[v1 - v0] = '\0';
	e->file = ps->file;
	e->line = lineno;
	e->column = col_of(base, v0);
	e->used = false;
	return 0;
}

/* One line without its '\n'; len may exceed INI_LINE_MAX (then it is an error). */
static int parse_line(struct ini_parse *ps, uint32_t lineno, const char *base, size_t len)
{
	const char *p = base, *end = base + len, *nul;

	if (len > 0 && base[len - 1] == '\r')
		end--;
	if ((size_t)(end - base) > INI_LINE_MAX) {
		PERR(ps, lineno, INI_LINE_MAX + 1u, "line longer than %d bytes", INI_LINE_MAX);
		return -ENAMETOOLONG;
	}
	nul = memchr(base, '\0', (size_t)(end - base));
	if (nul) {
		PERR(ps, lineno, col_of(base, nul), "unexpected NUL byte");
		return -EINVAL;
	}
	if (lineno == 1 && end - p >= 3 && memcmp(p, "\xEF\xBB\xBF", 3) == 0)
		p += 3;
	while (p < end && is_blank(*p))
		p++;
	while (end > p && is_blank(end[-1]))
		end--;
	if (p == end || *p == '#' || *p == ';')
		return 0;
	if (*p == '[')
		return parse_section(ps, lineno, base, p, end);
	return parse_assignment(ps, lineno, base, p, end);
}

static int add_file(struct ini *ini, const char *name, struct diag *err, uint16_t *ret)
{
	if (ini->n_files >= INI_FILES_MAX) {
		err_set(err, name, 0, 0, "more than %d configuration files", INI_FILES_MAX);
		return -ENOSPC;
	}
	if (strlen(name) >= INI_PATH_MAX) {
		err_set(err, name, 0, 0, "file name longer than %d bytes", INI_PATH_MAX - 1);
		return -ENAMETOOLONG;
	}
	snprintf(ini->files[ini->n_files], INI_PATH_MAX, "%s", name);
	*ret = (uint16_t)ini->n_files++;
	return 0;
}

int ini_parse_buffer(struct ini *ini, const char *name, const char *buf, size_t len,
		     struct diag *err)
{
	struct ini_parse ps = { .ini = ini, .err = err };
	uint32_t lineno = 0;
	size_t pos = 0;
	int r;

	r = add_file(ini, name, err, &ps.file);
	if (r < 0)
		return coded(err, r);
	while (pos < len) {
		const char *nl = memchr(buf + pos, '\n', len - pos);
		size_t n = nl ? (size_t)(nl - (buf + pos)) : len - pos;

		lineno++;
		r = parse_line(&ps, lineno, buf + pos, n);
		if (r < 0)
			return coded(err, r);
		pos += n + (nl ? 1u : 0u);
	}
	return 0;
}

int ini_parse_file(struct ini *ini, const char *path, struct diag *err)
{
	struct ini_parse ps = { .ini = ini, .err = err };
	/* One line plus "\r" plus one byte to tell "too long" apart. */
	char line[INI_LINE_MAX + 2];
	uint32_t lineno = 0;
	FILE *f;
	int r = 0, c;

	f = fopen(path, "re");
	if (!f) {
		r = -errno;
		err_set(err, path, 0, 0, "cannot open: %s", strerror(-r));
		return coded(err, r);
	}
	r = add_file(ini, path, err, &ps.file);
	if (r < 0)
		goto out;
	for (;;) {
		size_t n = 0;

		c = getc(f);
		if (c == EOF)
			break;
		lineno++;
		while (c != EOF && c != '\n') {
			if (n < sizeof(line))
				line[n++] = (char)c;
			else if (n == sizeof(line))
				break; /* already too long: parse_line reports it */
			c = getc(f);
		}
		r = parse_line(&ps, lineno, line, n);
		if (r < 0)
			goto out;
	}
	if (ferror(f)) {
		r = -EIO;
		err_set(err, path, lineno, 0, "read error");
	}
out:
	fclose(f);
	return r < 0 ? coded(err, r) : 0;
}

static const char *ini_entry_file(const struct ini *ini, const struct ini_entry *e)
{
	return e->file < ini->n_files ? ini->files[e->file] : "(unknown)";
}

static bool entry_is(const struct ini_entry *e, const char *section, const char *key)
{
	return strcmp(e->section, section) == 0 && strcmp(e->key, key) == 0;
}

const struct ini_entry *ini_get(struct ini *ini, const char *section, const char *key)
{
	struct ini_entry *found = NULL;
	size_t i;

	for (i = 0; i < ini->n_entries; i++) {
		if (entry_is(&ini->entries[i], section, key)) {
			ini->entries[i].used = true;
			found = &ini->entries[i];
		}
	}
	return found;
}

const struct ini_section *ini_section_next(const struct ini *ini, const struct ini_section *prev)
{
	size_t i = prev ? (size_t)(prev - ini->sections) + 1u : 0u;

	return i < ini->n_sections ? &ini->sections[i] : NULL;
}

static int entry_verror(const struct ini *ini, const struct ini_entry *e, struct diag *err,
			const char *fmt, va_list ap)
{
	char what[DIAG_MSG_MAX];

	vsnprintf(what, sizeof(what), fmt, ap);
	err_set(err, ini_entry_file(ini, e), e->line, 0, "key '%s' in [%s]: %s", e->key,
		e->section, what);
	return -EINVAL;
}

int ini_entry_error(const struct ini *ini, const struct ini_entry *e, struct diag *err,
		    const char *fmt, ...)
{
	va_list ap;
	int r;

	va_start(ap, fmt);
	r = entry_verror(ini, e, err, fmt, ap);
	va_end(ap);
	return r;
}

/* Missing key: name the section's first header if there is one. */
static int missing(const struct ini *ini, const char *section, const char *key,
		   struct diag *err)
{
	size_t i;

	for (i = 0; i < ini->n_sections; i++) {
		const struct ini_section *s = &ini->sections[i];

		if (strcmp(s->name, section) == 0) {
			err_set(err, ini->files[s->file], s->line, 0, "[%s]: missing key '%s'",
				section, key);
			return coded(err, -ENOENT);
		}
	}
	err_set(err, ini->n_files ? ini->files[0] : "(no file)", 0, 0,
		"missing section [%s] (looking for key '%s')", section, key);
	return coded(err, -ENOENT);
}

int ini_get_str(struct ini *ini, const char *section, const char *key, const char **ret,
		struct diag *err)
{
	const struct ini_entry *e = ini_get(ini, section, key);

	if (!e)
		return missing(ini, section, key, err);
	*ret = e->value;
	return 0;
}

int ini_get_double(struct ini *ini, const char *section, const char *key, double min,
		   double max, double *ret, struct diag *err)
{
	const struct ini_entry *e = ini_get(ini, section, key);
	char *endp;
	double v;

	if (!e)
		return missing(ini, section, key, err);
	errno = 0;
	v = strtod(e->value, &endp);
	if (e->value[0] == '\0' || *endp != '\0' || !isfinite(v) || errno == ERANGE)
		return ini_entry_error(ini, e, err, "expected a finite decimal number, got '%s'",
				       e->value);
	if (!(v >= min && v <= max)) {
		ini_entry_error(ini, e, err, "%s is outside the range %g..%g", e->value, min, max);
		return coded(err, -ERANGE);
	}
	*ret = v;
	return 0;
}

/* Decimal or 0x hex digits only (strtoul would take blanks and a sign):
 * 0, -EINVAL (not a number) or -ERANGE (over ULONG_MAX). */
static int parse_uint(const char *s, size_t n, unsigned long *ret)
{
	unsigned long v = 0, base = 10, d;
	size_t i = 0;

	if (n > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
		base = 16;
		i = 2;
	}
	if (i == n)
		return -EINVAL;
	for (; i < n; i++) {
		char c = s[i];

		if (c >= '0' && c <= '9')
			d = (unsigned long)(c - '0');
		else if (base == 16 && c >= 'a' && c <= 'f')
			d = (unsigned long)(c - 'a' + 10);
		else if (base == 16 && c >= 'A' && c <= 'F')
			d = (unsigned long)(c - 'A' + 10);
		else
			return -EINVAL;
		if (v > (ULONG_MAX - d) / base)
			return -ERANGE;
		v = v * base + d;
	}
	*ret = v;
	return 0;
}

int ini_get_uint(struct ini *ini, const char *section, const char *key, unsigned long min,
		 unsigned long max, unsigned long *ret, struct diag *err)
{
	const struct ini_entry *e = ini_get(ini, section, key);
	unsigned long v = 0;
	int r;

	if (!e)
		return missing(ini, section, key, err);
	r = parse_uint(e->value, strlen(e->value), &v);
	if (r == -EINVAL)
		return ini_entry_error(ini, e, err,
				       "expected an unsigned integer (decimal or 0x hex), got '%s'",
				       e->value);
	if (r < 0 || v < min || v > max) {
		ini_entry_error(ini, e, err, "%s is outside the range %lu..%lu (0x%lX..0x%lX)",
				e->value, min, max, min, max);
		return coded(err, -ERANGE);
	}
	*ret = v;
	return 0;
}

int ini_get_bool(struct ini *ini, const char *section, const char *key, bool *ret,
		 struct diag *err)
{
	static const char *const yes[] = { "1", "yes", "y", "true", "t", "on" };
	static const char *const no[] = { "0", "no", "n", "false", "f", "off" };
	const struct ini_entry *e = ini_get(ini, section, key);
	size_t i;

	if (!e)
		return missing(ini, section, key, err);
	for (i = 0; i < sizeof(yes) / sizeof(yes[0]); i++) {
		if (strcasecmp(e->value, yes[i]) == 0) {
			*ret = true;
			return 0;
		}
		if (strcasecmp(e->value, no[i]) == 0) {
			*ret = false;
			return 0;
		}
	}
	return ini_entry_error(ini, e, err, "expected a boolean (yes/no, true/false, on/off, 1/0), got '%s'",
			       e->value);
}

static const struct ini_entry *ini_first_unused(const struct ini *ini)
{
	size_t i;

	for (i = 0; i < ini->n_entries; i++)
		if (!ini->entries[i].used)
			return &ini->entries[i];
	return NULL;
}

int ini_check_unused(const struct ini *ini, struct diag *err)
{
	const struct ini_entry *e = ini_first_unused(ini);

	if (!e)
		return 0;
	err_set(err, ini_entry_file(ini, e), e->line, 0, "unknown key '%s' in [%s]", e->key,
		e->section);
	return -EINVAL;
}
