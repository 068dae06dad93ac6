/* gripd's configuration file: the loader, which walks the sections into struct gripd_config. */
#include "gripd/config.h"

#include "config_private.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Sizes of the INI tables used while reading (start-up only, on the heap). */
#define CONFIG_INI_ENTRIES_MAX 512
#define CONFIG_INI_SECTIONS_MAX 64

/* --- defaults ------------------------------------------------------------------- */

void config_defaults(struct gripd_config *ret)
{
	int i;

	memset(ret, 0, sizeof(*ret));
	snprintf(ret->if_input, sizeof(ret->if_input), "can0");
	snprintf(ret->if_output, sizeof(ret->if_output), "can0");
	ret->timeout_cycles = 4;
	ret->recovery_frames = 3;
	ret->settle_us = 200000;
	ret->max_step_us = 0;
	for (i = 0; i < CONFIG_SENSOR_X_MAX; i++)
		config_channel_defaults(&ret->channels[i], (enum config_sensor)i);
	vehicle_params_defaults(&ret->vehicle);
	observer_tuning_defaults(&ret->tuning);
	plaus_config_defaults(&ret->plaus);
	consist_config_defaults(&ret->consist);
	ret->state_save_interval_us = CONFIG_STATE_SAVE_INTERVAL_US;
}

/* --- the loader's own sections ------------------------------------------------------ */

static int get_path(struct reader *r, const char *sec, const char *key, char *dst, size_t size,
		    struct config_where *w)
{
	const struct ini_entry *e = ini_get(r->ini, sec, key);
	int n;

	if (!e)
		return -ENOENT;
	config_where_set(w, e);
	if (e->value[0] == '\0')
		return ini_entry_error(r->ini, e, r->err, "empty path");
	if (e->value[0] == '/' || !r->dir || !r->dir[0])
		n = snprintf(dst, size, "%s", e->value);
	else
		n = snprintf(dst, size, "%s/%s", r->dir, e->value);
	if (n < 0 || (size_t)n >= size)
		return ini_entry_error(r->ini, e, r->err, "path longer than %zu characters", size - 1);
	return 0;
}

/* A required key is absent: ini's message names the section (or its absence). */
static int missing_key(struct reader *r, const char *sec, const char *key)
{
	const char *unused;

	ini_get_str(r->ini, sec, key, &unused, r->err);
	r->err->code = -EINVAL;
	return -EINVAL;
}

static int read_interface(struct reader *r)
{
	const char *sec = "Interface";
	const struct ini_entry *e;
	int k;

	e = ini_get(r->ini, sec, "Input");
	if (e) {
		k = config_copy_str(r, e, r->c->if_input, sizeof(r->c->if_input));
		if (k < 0)
			return k;
		memcpy(r->c->if_output, r->c->if_input, sizeof(r->c->if_output));
	}
	e = ini_get(r->ini, sec, "Output");
	if (e) {
		k = config_copy_str(r, e, r->c->if_output, sizeof(r->c->if_output));
		if (k < 0)
			return k;
	}
	return 0;
}

static int read_dbc(struct reader *r)
{
	struct gripd_config *c = r->c;
	const struct ini_entry *e;
	int k;

	k = get_path(r, "DBC", "Input", c->dbc_input, sizeof(c->dbc_input), &c->dbc_input_where);
	if (k == -ENOENT)
		return missing_key(r, "DBC", "Input");
	if (k < 0)
		return k;
	k = get_path(r, "DBC", "Output", c->dbc_output, sizeof(c->dbc_output), &c->dbc_output_where);
	if (k == -ENOENT)
		return missing_key(r, "DBC", "Output");
	if (k < 0)
		return k;
	e = ini_get(r->ini, "DBC", "UnsafeSkipUnitCheck");
	if (!e)
		return 0;
	config_where_set(&c->unit_check_where, e);
	return config_opt_bool(r, "DBC", "UnsafeSkipUnitCheck", &c->unit_check_skipped);
}

static int read_supervision(struct reader *r)
{
	struct gripd_config *c = r->c;
	const char *sec = "Supervision";
	unsigned long v;
	bool set;
	int k;

	k = config_opt_uint(r, sec, "TimeoutCycles", 1, 100, &v, &set);
	if (k < 0)
		return k;
	if (set)
		c->timeout_cycles = (uint32_t)v;
	k = config_opt_uint(r, sec, "RecoveryFrames", 1, 1000, &v, &set);
	if (k < 0)
		return k;
	if (set)
		c->recovery_frames = (uint32_t)v;
	k = config_get_timespan(r, sec, "SettleTime", 0, &c->settle_us);
	if (k < 0 && k != -ENOENT)
		return k;
	k = config_get_timespan(r, sec, "MaxStepGap", 1000, &c->max_step_us);
	if (k < 0 && k != -ENOENT)
		return k;
	return 0;
}

static bool starts_with(const char *s, const char *prefix)
{
	return strncmp(s, prefix, strlen(prefix)) == 0;
}

/* Sections first: unknown names, and messages or outputs listed twice
 * (ini merges the entries of same-named sections, so a duplicate must
 * be caught before any of them is read). */
static int check_sections(struct reader *r)
{
	static const char *const fixed[] = { "Interface", "DBC", "Estimator", "Supervision",
					     "Vehicle", "Tuning", "State", "Plausibility",
					     "Consistency" };
	struct gripd_config *c = r->c;
	const struct ini_section *s;

	for (s = ini_section_next(r->ini, NULL); s; s = ini_section_next(r->ini, s)) {
		const struct ini_section *t;
		bool known = false;
		struct config_where w;
		size_t j;

		config_where_section(&w, s);
		for (j = 0; j < ARRAY_SIZE(fixed); j++)
			known = known || strcmp(s->name, fixed[j]) == 0;
		for (j = 0; j < CONFIG_SENSOR_X_MAX; j++)
			known = known || strcmp(s->name, config_sensor_name((enum config_sensor)j)) == 0;
		if (starts_with(s->name, MSG_PREFIX) || starts_with(s->name, OUT_PREFIX)) {
			for (t = ini_section_next(r->ini, NULL); t != s; t = ini_section_next(r->ini, t))
				if (strcmp(t->name, s->name) == 0)
					return config_error_at(c, &w, r->err,
							       "[%s] listed twice (first on line %u)",
							       s->name, t->line);
			continue;
		}
		if (!known) {
			config_err_at(r->err, c->path, s->line, "unknown section [%s]", s->name);
			return -EINVAL;
		}
	}
	return 0;
}

/* [Message <name>] and [Output <name>], in file order. */
static int read_named_sections(struct reader *r)
{
	struct gripd_config *c = r->c;
	const struct ini_section *s;
	int k;

	for (s = ini_section_next(r->ini, NULL); s; s = ini_section_next(r->ini, s)) {
		struct config_where w;

		config_where_section(&w, s);
		if (starts_with(s->name, MSG_PREFIX)) {
			if (c->n_messages == CONFIG_MSG_MAX) {
				config_error_at(c, &w, r->err, "more than %d [Message] sections",
						CONFIG_MSG_MAX);
				r->err->code = -ENOSPC;
				return -ENOSPC;
			}
			k = config_read_message(r, s, &c->messages[c->n_messages]);
			if (k < 0)
				return k;
			c->n_messages++;
		} else if (starts_with(s->name, OUT_PREFIX)) {
			if (c->n_outputs == CONFIG_OUT_MAX) {
				config_error_at(c, &w, r->err, "more than %d [Output] sections",
						CONFIG_OUT_MAX);
				r->err->code = -ENOSPC;
				return -ENOSPC;
			}
			k = config_read_output(r, s, &c->outputs[c->n_outputs]);
			if (k < 0)
				return k;
			c->n_outputs++;
		}
	}
	return 0;
}

static int read_all(struct reader *r)
{
	struct gripd_config *c = r->c;
	int k, i;

	k = check_sections(r);
	if (k < 0)
		return k;
	k = read_named_sections(r);
	if (k < 0)
		return k;
	k = read_interface(r);
	if (k < 0)
		return k;
	k = read_dbc(r);
	if (k < 0)
		return k;
	k = read_supervision(r);
	if (k < 0)
		return k;
	if (c->n_messages == 0) {
		config_err_at(r->err, c->path, 0, "no [Message <name>] section");
		return -EINVAL;
	}
	k = config_get_name(r, "Estimator", "Trigger", c->trigger, sizeof(c->trigger), &c->trigger_where);
	if (k == -ENOENT)
		return missing_key(r, "Estimator", "Trigger");
	if (k < 0)
		return k;
	if (!config_find_message(c, c->trigger))
		return config_error_at(c, &c->trigger_where, r->err,
				       "no [Message %s] section for the trigger", c->trigger);
	for (i = 0; i < CONFIG_SENSOR_X_MAX; i++) {
		k = config_read_channel(r, (enum config_sensor)i);
		if (k < 0)
			return k;
	}
	if (c->n_outputs == 0) {
		config_err_at(r->err, c->path, 0, "no [Output <name>] section");
		return -EINVAL;
	}
	k = config_read_vehicle(r);
	if (k < 0)
		return k;
	k = config_read_tuning(r);
	if (k < 0)
		return k;
	k = config_read_state(r);
	if (k < 0)
		return k;
	k = config_read_plausibility(r);
	if (k < 0)
		return k;
	k = config_read_consistency(r);
	if (k < 0)
		return k;
	return ini_check_unused(r->ini, r->err);
}

static void apply_override(struct gripd_config *c, const struct config_override *ov)
{
	if (!ov)
		return;
	if (ov->if_input) {
		snprintf(c->if_input, sizeof(c->if_input), "%s", ov->if_input);
		if (!ov->if_output)
			snprintf(c->if_output, sizeof(c->if_output), "%s", ov->if_input);
	}
	if (ov->if_output)
		snprintf(c->if_output, sizeof(c->if_output), "%s", ov->if_output);
	if (ov->dbc_input)
		snprintf(c->dbc_input, sizeof(c->dbc_input), "%s", ov->dbc_input);
	if (ov->dbc_output)
		snprintf(c->dbc_output, sizeof(c->dbc_output), "%s", ov->dbc_output);
}

/* Parse with ini into a scratch config, copy out only on success. */
static int load(struct gripd_config *ret, const char *name, const char *dir, const char *path,
		const char *buf, size_t len, const struct config_override *ov,
		struct diag *err)
{
	struct diag dummy;
	struct ini_entry *entries;
	struct ini_section *sections;
	struct gripd_config *c;
	struct ini ini;
	struct reader r;
	int k;

	if (!err)
		err = &dummy;
	diag_clear(err);
	entries = calloc(CONFIG_INI_ENTRIES_MAX, sizeof(*entries));
	sections = calloc(CONFIG_INI_SECTIONS_MAX, sizeof(*sections));
	c = malloc(sizeof(*c));
	if (!entries || !sections || !c) {
		free(entries);
		free(sections);
		free(c);
		config_err_at(err, name, 0, "out of memory");
		err->code = -ENOMEM;
		return -ENOMEM;
	}
	ini_init(&ini, entries, CONFIG_INI_ENTRIES_MAX, sections, CONFIG_INI_SECTIONS_MAX);
	config_defaults(c);
	snprintf(c->path, sizeof(c->path), "%s", name);
	if (path)
		k = ini_parse_file(&ini, path, err);
	else
		k = ini_parse_buffer(&ini, name, buf, len, err);
	if (k == 0) {
		r.ini = &ini;
		r.c = c;
		r.dir = dir;
		r.err = err;
		k = read_all(&r);
	}
	if (k == 0) {
		apply_override(c, ov);
		*ret = *c;
	}
	free(entries);
	free(sections);
	free(c);
	return k;
}

int config_load(struct gripd_config *ret, const char *path, const struct config_override *ov,
		struct diag *err)
{
	char dir[CONFIG_PATH_MAX];
	const char *slash = strrchr(path, '/');

	if (strlen(path) >= CONFIG_PATH_MAX) {
		diag_set(err, NULL, 0, 0, -ENAMETOOLONG, "config file name too long");
		return -ENAMETOOLONG;
	}
	if (!slash)
		snprintf(dir, sizeof(dir), ".");
	else if (slash == path)
		snprintf(dir, sizeof(dir), "/");
	else
		snprintf(dir, sizeof(dir), "%.*s", (int)(slash - path), path);
	return load(ret, path, strcmp(dir, "/") == 0 ? "" : dir, path, NULL, 0, ov, err);
}

int config_load_buffer(struct gripd_config *ret, const char *name, const char *dir,
		       const char *buf, size_t len, const struct config_override *ov,
		       struct diag *err)
{
	return load(ret, name, dir, NULL, buf, len, ov, err);
}

const struct config_message *config_find_message(const struct gripd_config *c, const char *name)
{
	int i;

	for (i = 0; i < c->n_messages; i++)
		if (strcmp(c->messages[i].name, name) == 0)
			return &c->messages[i];
	return NULL;
}

int config_error_at(const struct gripd_config *c, const struct config_where *w,
		    struct diag *err, const char *fmt, ...)
{
	char what[DIAG_MSG_MAX];
	va_list ap;

	if (!err)
		return -EINVAL;
	va_start(ap, fmt);
	vsnprintf(what, sizeof(what), fmt, ap);
	va_end(ap);
	if (w->key[0])
		config_err_at(err, c->path, w->line, "key '%s' in [%s]: %s", w->key, w->section, what);
	else
		config_err_at(err, c->path, w->line, "[%s]: %s", w->section, what);
	return -EINVAL;
}
