/* daemon: loading a configuration into a slot, feeding frames to the running
 * service with the daemon's own accounting and messages, the counters, and
 * the debug dumps. */
#include "daemon.h"

#include <errno.h>
#include <inttypes.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <string.h>

#include "gripd/dbcuse.h"
#include "logging.h"

void daemon_init(struct daemon *d, const struct options *opt, struct daemon_slot *a,
		 struct daemon_slot *b)
{
	memset(d, 0, sizeof(*d));
	d->opt = *opt;
	d->slots[0] = a;
	d->slots[1] = b;
	d->active = 0;
	d->input_name = opt->input_path;
}

/* Copies src into dst[size], cut to fit. */
static void copy_name(char *dst, size_t size, const char *src)
{
	size_t n = strnlen(src, size - 1);

	memcpy(dst, src, n);
	dst[n] = '\0';
}

/* "file:line:column: message", leaving out what is not known (diag_format). */
static void log_diag(int prio, const char *what, const struct diag *e, int r)
{
	char buf[DIAG_FILE_MAX + DIAG_MSG_MAX + 48];
	struct diag d = *e;

	if (d.msg[0] == '\0')
		snprintf(d.msg, sizeof(d.msg), "%s", strerror(-r));
	diag_format(&d, buf, sizeof(buf));
	log_msg(prio, "%s%s", what, buf);
}

static int load_dbc(struct dbc *db, const char *path, const struct gripd_config *c,
		    const struct config_where *w, const char *key)
{
	struct diag de;
	char buf[512];
	int r;

	memset(&de, 0, sizeof(de));
	r = dbc_parse_file(db, path, &de);
	if (r >= 0)
		return 0;
	if (de.line == 0 && de.msg[0] == '\0')
		snprintf(buf, sizeof(buf), "%s: %s", path, strerror(-r));
	else
		diag_format(&de, buf, sizeof(buf));
	log_msg(LOG_ERR, "DBC error: %s (the DBC file of %s:%u [DBC] %s=)", buf, c->path, w->line, key);
	return r;
}

int daemon_load(struct daemon *d, int idx)
{
	struct daemon_slot *s = d->slots[idx];
	struct config_override ov;
	struct diag ie;
	int r;

	memset(&ov, 0, sizeof(ov));
	ov.if_input = d->opt.interface;
	ov.dbc_input = d->opt.dbc_input;
	ov.dbc_output = d->opt.dbc_output;
	memset(&ie, 0, sizeof(ie));
	r = config_load(&s->config, d->opt.config_path, &ov, &ie);
	if (r < 0) {
		if (ie.file[0] == '\0')
			copy_name(ie.file, sizeof(ie.file), d->opt.config_path);
		log_diag(LOG_ERR, "configuration error: ", &ie, r);
		return GRIPD_EXIT_CONFIG;
	}
	if (load_dbc(&s->dbc_in, s->config.dbc_input, &s->config, &s->config.dbc_input_where,
		     "Input") < 0)
		return GRIPD_EXIT_DBC;
	if (load_dbc(&s->dbc_out, s->config.dbc_output, &s->config, &s->config.dbc_output_where,
		     "Output") < 0)
		return GRIPD_EXIT_DBC;
	memset(&ie, 0, sizeof(ie));
	r = service_init(&s->service, &s->config, &s->dbc_in, &s->dbc_out, &ie);
	if (r < 0) {
		if (ie.file[0] == '\0')
			copy_name(ie.file, sizeof(ie.file), s->config.path);
		/* -EBADMSG: a DBC part the configuration uses is wrong (dbcuse.h) */
		log_diag(LOG_ERR, r == -EBADMSG ? "DBC error: " : "configuration error: ", &ie, r);
		return r == -EBADMSG ? GRIPD_EXIT_DBC : GRIPD_EXIT_CONFIG;
	}
	for (unsigned n = 0; dbcuse_warning(&s->service, &s->config, n, ie.msg, sizeof(ie.msg)) > 0; n++)
		log_msg(LOG_WARNING, "%s", ie.msg);
	log_msg(LOG_DEBUG, "loaded %s: input DBC %s (%u messages), output DBC %s (%u messages), "
		"%d supervised messages, %d outputs", s->config.path, s->config.dbc_input,
		s->dbc_in.n_messages, s->config.dbc_output, s->dbc_out.n_messages,
		s->service.n_msgs, s->service.n_outputs);
	return GRIPD_EXIT_OK;
}

/* A frame's id as candump writes it, and its time as seconds.microseconds. */
#define FRAME_ID_FMT "%0*" PRIX32
#define FRAME_ID_ARG(f) (((f)->flags & CANFRAME_EXTENDED) ? 8 : 3), (f)->id
#define FRAME_TS_FMT "%" PRIu64 ".%06" PRIu64
#define FRAME_TS_ARG(f) ((f)->time_us / 1000000u), ((f)->time_us % 1000000u)

static void dump_estimates(FILE *fp, int64_t t_us, const struct service_out *o)
{
	const struct observer_output *e = &o->est;
	const struct observer_learned *l = &o->learned;

	fprintf(fp, "%" PRId64 ",%" PRIu32 ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
		"%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
		t_us, o->status, (double)e->vg_mps, (double)e->yaw_rate_rps, (double)e->beta_rad,
		(double)e->beta_sd_rad, (double)e->mu, (double)e->mu_sd, (double)e->fy_n[0],
		(double)e->fy_n[1], (double)e->fy_n[2], (double)e->fy_n[3], (double)e->fy_sd_n[0],
		(double)e->fy_sd_n[1], (double)e->fy_sd_n[2], (double)e->fy_sd_n[3], (double)e->nis);
	/* honest mu and what was learned (docs/model.md) */
	fprintf(fp, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", (double)e->mu_used,
		(double)e->c_front, (double)e->c_front_sd, (double)e->c_rear, (double)e->c_rear_sd,
		(double)l->value[OBS_LEARN_YAW_ZERO], (double)l->value[OBS_LEARN_STEER_ZERO],
		(double)l->value[OBS_LEARN_AY_ZERO], (double)l->value[OBS_LEARN_AY_GAIN]);
}

/* The first time each estimate signal is clamped to its field, say which;
 * later ones are counted (service_format_counters' "saturated:" line). */
static void log_saturations(const struct service *s, const struct service_out *out)
{
	int i, e;

	for (i = 0; i < out->n && i < s->n_outputs; i++) {
		const struct canframe *f = &out->frames[i];

		if (out->first_saturated[i] == 0)
			continue; /* nearly always: a look at each bit costs more than the rest of the frame */
		for (e = 0; e < CONFIG_EST_X_MAX; e++)
			if ((out->first_saturated[i] >> e) & 1u)
				log_msg(LOG_NOTICE, "signal %s of %s at " FRAME_TS_FMT ": %s outside the "
					"signal's field, sent as its nearest end (further ones are counted)",
					s->outputs[i].sig[e]->name, s->outputs[i].name, FRAME_TS_ARG(f),
					config_estimate_name((enum config_estimate)e));
	}
}

/* "LOG:LINE: " in offline mode (the line being fed), "" live: formatted
 * only for a line that is logged, not for every frame. */
#define WHERE_MAX (CONFIG_PATH_MAX + 32)
static const char *frame_where(const struct daemon *d, char *buf, size_t size)
{
	if (d->input_line == 0 || d->input_name == NULL)
		return "";
	snprintf(buf, size, "%s:%" PRIu64 ": ", strcmp(d->input_name, "-") == 0 ? "<stdin>" : d->input_name,
		 d->input_line);
	return buf;
}

/* The input DBC's name of the message with f's id, for a message. */
static const char *message_name(struct daemon *d, const struct canframe *f)
{
	const struct dbc_message *dm = dbc_find_message(
		&daemon_current(d)->dbc_in,
		f->id | ((f->flags & CANFRAME_EXTENDED) ? DBC_ID_EXTENDED : 0u));

	return dm != NULL ? dm->name : "?";
}

/* An error frame: bus-off warned, others noticed (at most a burst of each). */
static void log_error_frame(struct daemon *d, const struct canframe *f,
			    const struct service_frame_result *fr, char wbuf[WHERE_MAX])
{
	struct daemon_service_totals t;
	bool announce;

	daemon_service_totals(d, &t);
	if (fr->bus_off) {
		if (log_burst_ok(t.bus_off, &announce))
			log_msg(LOG_WARNING, announce ? "further bus-off reports are only counted"
					: "%sbus-off reported at " FRAME_TS_FMT " (error frame " FRAME_ID_FMT ")",
				frame_where(d, wbuf, WHERE_MAX), FRAME_TS_ARG(f), 8, f->id | CAN_ERR_FLAG);
	} else if (log_burst_ok(t.error_frames, &announce)) {
		log_msg(LOG_NOTICE, announce ? "further error frames are only counted"
				: "%sCAN error frame " FRAME_ID_FMT " at " FRAME_TS_FMT " (class 0x%" PRIX32 ")",
			frame_where(d, wbuf, WHERE_MAX), 8, f->id | CAN_ERR_FLAG, FRAME_TS_ARG(f),
			(uint32_t)(f->id & CAN_ERR_MASK));
	}
}

/* A frame of a supervised message: its rejection, and each value rejected
 * or dumped. */
static void log_message_frame(struct daemon *d, const struct canframe *f, int64_t t_us,
			      const struct service_frame_result *fr, char wbuf[WHERE_MAX])
{
	const struct service *s = &daemon_current(d)->service;
	const struct service_msg *m = &s->msgs[fr->msg];
	const char *name = NULL;
	bool announce;
	int k;

	if (fr->verdict != SUPERVISE_OK) {
		d->n.rejected++;
		if (log_burst_ok(d->n.rejected, &announce)) {
			if (announce)
				log_msg(LOG_WARNING, "further rejected frames are only counted");
			else
				log_msg(LOG_WARNING, "%sframe " FRAME_ID_FMT " (%s) at " FRAME_TS_FMT
					" rejected: %s (length %u)", frame_where(d, wbuf, WHERE_MAX), FRAME_ID_ARG(f),
					message_name(d, f),
					FRAME_TS_ARG(f), supervise_verdict_name(fr->verdict), (unsigned)f->len);
		}
	}
	for (k = 0; k < fr->n_channels; k++) {
		const struct sensor_channel *ch = &s->channels[m->channels[k]];
		enum sensor_verdict v = fr->channel[k];

		if (v != SENSOR_OK && v != SENSOR_INVALID) {
			d->n.input_rejected++;
			if (log_burst_ok(d->n.input_rejected, &announce)) {
				if (announce) {
					log_msg(LOG_NOTICE, "further rejected signal values are only counted");
				} else {
					if (name == NULL)
						name = message_name(d, f);
					log_msg(LOG_NOTICE, "%sframe " FRAME_ID_FMT " (%s) at " FRAME_TS_FMT
						": %s value rejected: %s", frame_where(d, wbuf, WHERE_MAX),
						FRAME_ID_ARG(f), name,
						FRAME_TS_ARG(f), config_sensor_name(ch->input),
						sensor_verdict_name(v));
				}
			}
		}
		if (d->dump_inputs != NULL && v == SENSOR_OK)
			fprintf(d->dump_inputs, "%" PRId64 ",%s,%.17g\n", t_us,
				config_sensor_name(ch->input), ch->value);
	}
}

int daemon_feed(struct daemon *d, const struct canframe *f, int64_t t_us,
		struct service_out *out)
{
	struct service *s = &daemon_current(d)->service;
	struct service_frame_result fr;
	char wbuf[WHERE_MAX];
	bool announce;
	int n;

	n = service_on_frame(s, f, t_us, out, &fr);
	d->n.frames_in++;

	if (f->flags & CANFRAME_ERROR) {
		log_error_frame(d, f, &fr, wbuf);
	} else if (fr.msg < 0) {
		struct daemon_service_totals t;

		daemon_service_totals(d, &t);
		if (log_burst_ok(t.unknown_id, &announce))
			log_msg(LOG_DEBUG, announce ? "further frames of unknown ids are only counted"
					: "%sframe " FRAME_ID_FMT " at " FRAME_TS_FMT ": id not in the configuration, ignored",
				frame_where(d, wbuf, WHERE_MAX), FRAME_ID_ARG(f), FRAME_TS_ARG(f));
	} else {
		log_message_frame(d, f, t_us, &fr, wbuf);
	}

	if (d->dump_estimates != NULL && out->stepped)
		dump_estimates(d->dump_estimates, t_us, out);
	log_saturations(s, out);
	return n;
}

int daemon_timer(struct daemon *d, int64_t t_us, struct service_out *out)
{
	int n = service_on_timer(&daemon_current(d)->service, t_us, out);

	log_saturations(&daemon_current(d)->service, out);
	d->n.timer_runs++;
	return n;
}

void daemon_service_totals(const struct daemon *d, struct daemon_service_totals *ret)
{
	const struct service_counters *n = service_counters(&d->slots[d->active]->service);

	*ret = d->retired;
	ret->unknown_id += n->unknown_id;
	ret->error_frames += n->error_frames;
	ret->bus_off += n->bus_off;
	ret->frames_out += n->frames_out;
}

void daemon_swap(struct daemon *d, int idx)
{
	daemon_service_totals(d, &d->retired);
	d->active = idx;
	d->n.reloads++;
}

void daemon_log_counters(struct daemon *d, int prio)
{
	static char buf[16384]; /* static: the counters may be printed from the steady loop */
	const struct daemon_counters *c = &d->n;
	struct daemon_service_totals t;
	char *line, *next;
	int r;

	daemon_service_totals(d, &t);
	log_msg(prio, "counters: lines=%" PRIu64 " skipped_lines=%" PRIu64 " bad_lines=%" PRIu64
		" long_lines=%" PRIu64 " frames_in=%" PRIu64 " unknown_id=%" PRIu64 " rejected=%" PRIu64
		" input_rejected=%" PRIu64 " error_frames=%" PRIu64 " bus_off=%" PRIu64
		" frames_out=%" PRIu64 " send_dropped=%" PRIu64 " send_errors=%" PRIu64
		" timer_runs=%" PRIu64 " reloads=%" PRIu64 " reload_failures=%" PRIu64,
		c->lines, c->skipped_lines, c->bad_lines, c->long_lines, c->frames_in, t.unknown_id,
		c->rejected, c->input_rejected, t.error_frames, t.bus_off, t.frames_out,
		c->send_dropped, c->send_errors, c->timer_runs, c->reloads, c->reload_failures);
	r = service_format_counters(&daemon_current(d)->service, buf, sizeof(buf));
	if (r < 0)
		return;
	for (line = buf; line != NULL && *line != '\0'; line = next) {
		next = strchr(line, '\n');
		if (next != NULL)
			*next++ = '\0';
		if (*line != '\0')
			log_msg(prio, "counters: %s", line);
	}
}

/* Stream buffers of our own: stdio would malloc one on the first write,
 * which would be in the steady loop. */
static char dump_inputs_buf[1 << 16];
static char dump_estimates_buf[1 << 16];

static FILE *open_dump(const char *path, char *buf, size_t size)
{
	FILE *fp = fopen(path, "w");

	if (fp == NULL) {
		log_msg(LOG_ERR, "cannot open %s for writing: %s", path, strerror(errno));
		return NULL;
	}
	setvbuf(fp, buf, _IOFBF, size);
	return fp;
}

int daemon_open_dumps(struct daemon *d)
{
	if (d->opt.dump_inputs != NULL) {
		d->dump_inputs = open_dump(d->opt.dump_inputs, dump_inputs_buf, sizeof(dump_inputs_buf));
		if (d->dump_inputs == NULL)
			return GRIPD_EXIT_FILE;
		fputs("t_us,input,value\n", d->dump_inputs);
	}
	if (d->opt.dump_estimates != NULL) {
		d->dump_estimates = open_dump(d->opt.dump_estimates, dump_estimates_buf,
					      sizeof(dump_estimates_buf));
		if (d->dump_estimates == NULL)
			return GRIPD_EXIT_FILE;
		fputs("t_us,status,vg_mps,yaw_rate_rps,beta_rad,beta_sd_rad,mu,mu_sd,"
		      "fy11_n,fy12_n,fy21_n,fy22_n,fy_sd11_n,fy_sd12_n,fy_sd21_n,fy_sd22_n,nis,"
		      "mu_used,c_front,c_front_sd,c_rear,c_rear_sd,yaw_zero_rps,steer_zero_rad,"
		      "ay_zero_mps2,ay_gain\n",
		      d->dump_estimates);
	}
	return GRIPD_EXIT_OK;
}

static bool close_dump(FILE **fp, const char *path)
{
	bool ok = true;

	if (*fp == NULL)
		return true;
	if (ferror(*fp))
		ok = false;
	if (fclose(*fp) != 0)
		ok = false;
	if (!ok)
		log_msg(LOG_ERR, "writing %s failed: %s", path, strerror(errno));
	*fp = NULL;
	return ok;
}

bool daemon_close_dumps(struct daemon *d)
{
	bool a = close_dump(&d->dump_inputs, d->opt.dump_inputs);
	bool b = close_dump(&d->dump_estimates, d->opt.dump_estimates);

	return a && b;
}
