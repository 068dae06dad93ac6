/* gripd's configuration: units, time spans and the typed values of its entries. */
#include "gripd/config.h"

#include "config_private.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* --- units and time spans ------------------------------------------------------ */

struct unit_info {
	const char *name;
	enum config_quantity q;
	double scale, offset;
};

static const struct unit_info units[] = {
	{ "rad", CONFIG_Q_ANGLE, 1.0, 0.0 },
	{ "deg", CONFIG_Q_ANGLE, 3.14159265358979323846 / 180.0, 0.0 },
	{ "rad/s", CONFIG_Q_RATE, 1.0, 0.0 },
	{ "deg/s", CONFIG_Q_RATE, 3.14159265358979323846 / 180.0, 0.0 },
	{ "m/s", CONFIG_Q_SPEED, 1.0, 0.0 },
	{ "km/h", CONFIG_Q_SPEED, 1.0 / 3.6, 0.0 },
	{ "mph", CONFIG_Q_SPEED, 0.44704, 0.0 },          /* international mile / hour */
	{ "m/s^2", CONFIG_Q_ACCEL, 1.0, 0.0 },
	{ "m/s2", CONFIG_Q_ACCEL, 1.0, 0.0 },
	{ "g", CONFIG_Q_ACCEL, 9.80665, 0.0 },            /* standard gravity */
	{ "Pa", CONFIG_Q_PRESSURE, 1.0, 0.0 },
	{ "kPa", CONFIG_Q_PRESSURE, 1.0e3, 0.0 },
	{ "MPa", CONFIG_Q_PRESSURE, 1.0e6, 0.0 },
	{ "bar", CONFIG_Q_PRESSURE, 1.0e5, 0.0 },
	{ "N", CONFIG_Q_FORCE, 1.0, 0.0 },
	{ "kN", CONFIG_Q_FORCE, 1.0e3, 0.0 },
	{ "", CONFIG_Q_NONE, 1.0, 0.0 },
	{ "1", CONFIG_Q_NONE, 1.0, 0.0 },
};

int config_unit(enum config_quantity q, const char *unit, double *ret_scale, double *ret_offset)
{
	size_t i;

	for (i = 0; i < ARRAY_SIZE(units); i++) {
		if (strcmp(units[i].name, unit) != 0)
			continue;
		if (units[i].q != q)
			return -EINVAL;
		*ret_scale = units[i].scale;
		*ret_offset = units[i].offset;
		return 0;
	}
	return -EINVAL;
}

const char *config_quantity_units(enum config_quantity q)
{
	switch (q) {
	case CONFIG_Q_ANGLE: return "deg, rad";
	case CONFIG_Q_RATE: return "deg/s, rad/s";
	case CONFIG_Q_SPEED: return "km/h, m/s, mph";
	case CONFIG_Q_ACCEL: return "g, m/s^2";
	case CONFIG_Q_PRESSURE: return "bar, Pa, kPa, MPa";
	case CONFIG_Q_FORCE: return "N, kN";
	case CONFIG_Q_NONE: return "1";
	default: return "(none)";
	}
}

int config_parse_timespan(const char *s, int64_t *ret_us)
{
	static const struct {
		const char *suffix;
		double us;
	} suffixes[] = {
		{ "us", 1.0 }, { "usec", 1.0 }, { "ms", 1e3 }, { "msec", 1e3 }, { "s", 1e6 },
		{ "sec", 1e6 }, { "min", 60e6 }, { "", 1e6 },
	};
	char *endp;
	double v;
	size_t i;

	while (*s == ' ' || *s == '\t')
		s++;
	if (!((*s >= '0' && *s <= '9') || *s == '.'))
		return -EINVAL;
	errno = 0;
	v = strtod(s, &endp);
	if (endp == s || errno == ERANGE || !isfinite(v))
		return -EINVAL;
	while (*endp == ' ' || *endp == '\t')
		endp++;
	for (i = 0; i < ARRAY_SIZE(suffixes); i++) {
		if (strcmp(endp, suffixes[i].suffix) == 0) {
			double us = v * suffixes[i].us;

			if (!(us >= 0.0) || us > 3600e6)
				return -ERANGE;
			*ret_us = (int64_t)llround(us);
			return 0;
		}
	}
	return -EINVAL;
}

/* --- errors ---------------------------------------------------------------------- */

/* what at file:line (line 0: the file as a whole), code -EINVAL. */
void config_err_at(struct diag *err, const char *file, uint32_t line, const char *fmt, ...)
{
	char what[DIAG_MSG_MAX];
	va_list ap;

	if (!err)
		return;
	va_start(ap, fmt);
	vsnprintf(what, sizeof(what), fmt, ap);
	va_end(ap);
	diag_set(err, file, line, 0, -EINVAL, "%s", what);
}

/* --- reading an entry's value ---------------------------------------------------- */

void config_where_set(struct config_where *w, const struct ini_entry *e)
{
	w->line = e->line;
	snprintf(w->key, sizeof(w->key), "%s", e->key);
	snprintf(w->section, sizeof(w->section), "%s", e->section);
}

void config_where_section(struct config_where *w, const struct ini_section *s)
{
	w->line = s->line;
	w->key[0] = '\0';
	snprintf(w->section, sizeof(w->section), "%s", s->name);
}

int config_copy_str(struct reader *r, const struct ini_entry *e, char *dst, size_t size)
{
	size_t n = strlen(e->value);

	if (n == 0)
		return ini_entry_error(r->ini, e, r->err, "empty value");
	if (n >= size)
		return ini_entry_error(r->ini, e, r->err, "'%s' is longer than %zu characters",
				       e->value, size - 1);
	memcpy(dst, e->value, n + 1);
	return 0;
}

/* A DBC name: C identifier characters only (what the DBC grammar allows). */
bool config_is_dbc_name(const char *p)
{
	if (!*p)
		return false;
	for (; *p; p++) {
		char ch = *p;

		if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
		      (ch >= '0' && ch <= '9') || ch == '_'))
			return false;
	}
	return true;
}

static int copy_name(struct reader *r, const struct ini_entry *e, char *dst, size_t size)
{
	if (e->value[0] && !config_is_dbc_name(e->value))
		return ini_entry_error(r->ini, e, r->err,
				       "'%s' is not a DBC name (letters, digits, '_')", e->value);
	return config_copy_str(r, e, dst, size);
}

int config_get_name(struct reader *r, const char *sec, const char *key, char *dst, size_t size,
		    struct config_where *w)
{
	const struct ini_entry *e = ini_get(r->ini, sec, key);

	if (!e)
		return -ENOENT;
	if (w)
		config_where_set(w, e);
	return copy_name(r, e, dst, size);
}

int config_get_timespan(struct reader *r, const char *sec, const char *key, int64_t min_us,
			int64_t *ret_us)
{
	const struct ini_entry *e = ini_get(r->ini, sec, key);
	int64_t us;
	int k;

	if (!e)
		return -ENOENT;
	k = config_parse_timespan(e->value, &us);
	if (k < 0)
		return ini_entry_error(r->ini, e, r->err,
				       "expected a time span such as 100ms, 0.5s or 2min, got '%s'",
				       e->value);
	if (us < min_us)
		return ini_entry_error(r->ini, e, r->err, "'%s' is shorter than %lld us", e->value,
				       (long long)min_us);
	*ret_us = us;
	return 0;
}

/* Optional numbers: -ENOENT (absent) is not an error. */
int config_opt_double(struct reader *r, const char *sec, const char *key, double min, double max,
		      double *ret)
{
	int k = ini_get_double(r->ini, sec, key, min, max, ret, r->err);

	return k == -ENOENT ? 0 : k;
}

int config_opt_uint(struct reader *r, const char *sec, const char *key, unsigned long min,
		    unsigned long max, unsigned long *ret, bool *ret_set)
{
	int k = ini_get_uint(r->ini, sec, key, min, max, ret, r->err);

	if (ret_set)
		*ret_set = k == 0;
	return k == -ENOENT ? 0 : k;
}

int config_opt_bool(struct reader *r, const char *sec, const char *key, bool *ret)
{
	int k = ini_get_bool(r->ini, sec, key, ret, r->err);

	return k == -ENOENT ? 0 : k;
}
/* Space-separated integers (decimal, or 0x hex; a sign allowed when signed_ok). */
int config_parse_int_list(struct reader *r, const struct ini_entry *e, bool signed_ok, int64_t min,
			  int64_t max, int64_t *ret, int n_max, int *ret_n)
{
	const char *p = e->value;
	int n = 0;

	for (;;) {
		char *endp;
		long long v;
		const char *q;

		while (*p == ' ' || *p == '\t' || *p == ',')
			p++;
		if (*p == '\0')
			break;
		q = p;
		if ((*q == '-' || *q == '+') && signed_ok)
			q++;
		if (!(*q >= '0' && *q <= '9'))
			return ini_entry_error(r->ini, e, r->err, "expected integers, got '%s'",
					       e->value);
		errno = 0;
		v = strtoll(p, &endp, 0);
		if (errno == ERANGE || (*endp != '\0' && *endp != ' ' && *endp != '\t' && *endp != ','))
			return ini_entry_error(r->ini, e, r->err, "expected integers, got '%s'",
					       e->value);
		if (v < min || v > max)
			return ini_entry_error(r->ini, e, r->err, "%lld is outside %lld..%lld", v,
					       (long long)min, (long long)max);
		if (n == n_max)
			return ini_entry_error(r->ini, e, r->err, "more than %d values", n_max);
		ret[n++] = v;
		p = endp;
	}
	if (n == 0)
		return ini_entry_error(r->ini, e, r->err, "empty list");
	*ret_n = n;
	return 0;
}
