/* diag: filling and formatting the one diagnostic form. */
#include "gripd/diag.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void diag_clear(struct diag *d)
{
	if (d)
		memset(d, 0, sizeof(*d));
}

void diag_set(struct diag *d, const char *file, uint64_t line, uint32_t column, int code,
	      const char *fmt, ...)
{
	va_list ap;

	if (!d)
		return;
	snprintf(d->file, sizeof(d->file), "%s", file ? file : "");
	d->line = line;
	d->column = column;
	d->code = code;
	va_start(ap, fmt);
	vsnprintf(d->msg, sizeof(d->msg), fmt, ap);
	va_end(ap);
}

int diag_format(const struct diag *d, char *buf, size_t size)
{
	if (d->file[0] == '\0')
		return snprintf(buf, size, "%s", d->msg);
	if (d->line == 0)
		return snprintf(buf, size, "%s: %s", d->file, d->msg);
	if (d->column == 0)
		return snprintf(buf, size, "%s:%llu: %s", d->file, (unsigned long long)d->line, d->msg);
	return snprintf(buf, size, "%s:%llu:%u: %s", d->file, (unsigned long long)d->line,
			d->column, d->msg);
}
