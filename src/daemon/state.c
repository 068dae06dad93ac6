/* state: the daemon's side of the learned state file — which file, reading
 * it into the running service at the start, writing it at the end, on a
 * reload and (live) every SaveInterval=, with the messages for each outcome.
 * The file itself is persist.c's. */
#include "daemon.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "logging.h"

#define STATE_FILE_NAME "learned.state" /* in $STATE_DIRECTORY */

static void set_path(struct daemon_state *st, const char *path)
{
	size_t n = strlen(path);

	if (n >= sizeof(st->path)) {
		log_msg(LOG_WARNING, "state file name too long, no state file: %s", path);
		st->path[0] = '\0';
		return;
	}
	memcpy(st->path, path, n + 1);
}

void daemon_state_configure(struct daemon *d, bool live)
{
	struct daemon_state *st = &d->state;
	const struct gripd_config *c = &daemon_current(d)->config;
	const char *env;

	st->path[0] = '\0';
	st->saved_known = false;
	st->interval_us = live ? c->state_save_interval_us : 0;
	config_fingerprint(c, st->fingerprint);
	if (d->opt.state_path != NULL) {
		set_path(st, d->opt.state_path);
	} else if (!live) {
		/* A replay never touches the car's own file unless told to. */
	} else if (c->state_file_set) {
		set_path(st, c->state_file);
	} else if ((env = getenv("STATE_DIRECTORY")) != NULL && env[0] == '/') {
		/* systemd's StateDirectory=; with several, the first. */
		size_t n = strcspn(env, ":");

		if (n + 1 + sizeof(STATE_FILE_NAME) > sizeof(st->path))
			log_msg(LOG_WARNING, "STATE_DIRECTORY too long, no state file: %s", env);
		else
			snprintf(st->path, sizeof(st->path), "%.*s/%s", (int)n, env, STATE_FILE_NAME);
	}
	if (st->path[0] == '\0')
		log_msg(LOG_DEBUG, "no state file: what is learned is not kept");
}

/* "c_front=0.962(0.011) ..." for the log. */
static void format_learned(const struct observer_learned *l, char *buf, size_t size)
{
	size_t pos = 0;
	int p, k;

	buf[0] = '\0';
	for (p = 0; p < OBS_LEARN_N; p++) {
		k = snprintf(buf + pos, size - pos, "%s%s=%.4g(%.2g)", p > 0 ? " " : "",
			     persist_param_name((enum observer_learned_param)p), (double)l->value[p],
			     (double)l->sd[p]);
		if (k < 0 || (size_t)k >= size - pos)
			return;
		pos += (size_t)k;
	}
}

void daemon_state_load(struct daemon *d)
{
	struct daemon_state *st = &d->state;
	struct service *s = &daemon_current(d)->service;
	struct observer_learned l;
	uint32_t line[OBS_LEARN_N];
	struct diag err;
	char text[512];
	gd_real evidence_s = GD_R(0.0);
	int r, p = -1;

	if (st->path[0] == '\0')
		return;
	if (d->opt.forget_state) {
		log_msg(LOG_NOTICE, "--forget-state: not reading %s, starting from the configured "
			"values (the file is replaced at the next save)", st->path);
		return;
	}
	r = persist_load(st->path, st->fingerprint, &l, line, &err);
	if (r == -ENOENT) {
		log_msg(LOG_INFO, "state file %s: none yet, starting from the configured values",
			st->path);
		return;
	}
	if (r < 0) {
		if (err.line > 0)
			log_msg(LOG_WARNING, "state file %s:%u: %s; refused, starting from the configured "
				"values (the file is replaced at the next save)", st->path, (unsigned)err.line,
				err.msg);
		else
			log_msg(LOG_WARNING, "state file %s: %s; refused, starting from the configured "
				"values (the file is replaced at the next save)", st->path, err.msg);
		return;
	}
	r = service_learned_set(s, &l, &p);
	if (r < 0) {
		if (p >= 0)
			log_msg(LOG_WARNING, "state file %s:%u: %s = %.9g (sd %.3g) is outside what this "
				"configuration allows; refused, starting from the configured values (the "
				"file is replaced at the next save)", st->path, line[p],
				persist_param_name((enum observer_learned_param)p), (double)l.value[p],
				(double)l.sd[p]);
		else
			log_msg(LOG_WARNING, "state file %s: the learned values do not fit this "
				"configuration together (%s); refused, starting from the configured values "
				"(the file is replaced at the next save)", st->path, strerror(-r));
		return;
	}
	st->saved = l;
	st->saved_known = true;
	for (p = 0; p < OBS_LEARN_N; p++)
		if (l.evidence_s[p] > evidence_s)
			evidence_s = l.evidence_s[p];
	format_learned(&l, text, sizeof(text));
	log_msg(LOG_INFO, "state file %s: starting from what was learned (%.0f s of driving): %s",
		st->path, (double)evidence_s, text);
}

int daemon_state_save(struct daemon *d, const char *why)
{
	struct daemon_state *st = &d->state;
	struct observer_learned l;
	struct diag err;
	bool announce;
	int r;

	if (st->path[0] == '\0')
		return 0;
	service_learned_get(&daemon_current(d)->service, &l);
	if (st->saved_known && memcmp(&l, &st->saved, sizeof(l)) == 0) {
		log_msg(LOG_DEBUG, "state file %s: nothing new learned, not written (%s)", st->path,
			why);
		return 0;
	}
	r = persist_save(st->path, st->fingerprint, &l, &err);
	if (r < 0) {
		st->save_failures++;
		if (log_burst_ok(st->save_failures, &announce))
			log_msg(LOG_WARNING, announce ? "further failures to write the state file are "
					"only counted" : "state file %s: not written (%s): %s", st->path, why,
				err.msg);
		return r;
	}
	st->saves++;
	st->saved = l;
	st->saved_known = true;
	log_msg(LOG_DEBUG, "state file %s: written (%s)", st->path, why);
	return 0;
}
