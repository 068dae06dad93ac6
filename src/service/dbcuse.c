/* The DBC messages and signals in use: refused where the parser recorded a flaw, warned about where real files need it. */
#include "gripd/dbcuse.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "gripd/outcheck.h"
#include "gripd/units.h"

/* What uses a signal or message, for the messages. */
struct user {
	const struct gripd_config *c;
	const char *dbc_path;          /* c->dbc_input or c->dbc_output */
	const struct config_where *at; /* the configuration key or section */
};

static void user_text(const struct user *u, char *buf, size_t size)
{
	if (u->at->key[0])
		snprintf(buf, size, "%s= in [%s], %.120s:%u", u->at->key, u->at->section, u->c->path,
			 (unsigned)u->at->line);
	else
		snprintf(buf, size, "[%s], %.120s:%u", u->at->section, u->c->path, (unsigned)u->at->line);
}

static int refuse(const struct user *u, struct dbc_where at, struct diag *err,
		  const char *what, const char *name, enum dbc_flaw f, const char *detail)
{
	char by[INI_NAME_MAX * 2 + INI_PATH_MAX];

	user_text(u, by, sizeof(by));
	diag_set(err, u->dbc_path, at.line, at.column, -EBADMSG, "%s %s, which %.200s uses, has %s%s",
		 what, name, by, dbc_flaw_name(f), detail);
	return -EBADMSG;
}

static int check_signal(const struct user *u, const struct dbc_signal *sig, struct diag *err)
{
	struct dbc_where at;
	char detail[96];
	int f;

	for (f = 0; f < DBC_FLAW_SIGNAL_X_MAX; f++) {
		if (f == DBC_FLAW_RECEIVER || !dbc_signal_flaw(sig, (enum dbc_flaw)f, &at))
			continue;
		switch (f) {
		case DBC_FLAW_FACTOR:
			snprintf(detail, sizeof(detail), " (read as %g)", sig->factor);
			break;
		case DBC_FLAW_OFFSET:
			snprintf(detail, sizeof(detail), " (read as %g)", sig->offset);
			break;
		case DBC_FLAW_RANGE:
			snprintf(detail, sizeof(detail), " ([%g|%g])", sig->minimum, sig->maximum);
			break;
		default:
			detail[0] = '\0';
			break;
		}
		return refuse(u, at, err, "signal", sig->name, (enum dbc_flaw)f, detail);
	}
	return 0;
}

static int check_message(const struct user *u, const struct dbc_message *m, struct diag *err)
{
	struct dbc_where at;
	char detail[96];
	int f;

	for (f = DBC_FLAW_SIGNAL_X_MAX; f < DBC_FLAW_X_MAX; f++) {
		if (!dbc_message_flaw(m, (enum dbc_flaw)f, &at))
			continue;
		detail[0] = '\0';
		if (f == DBC_FLAW_CLASSIC_LENGTH)
			snprintf(detail, sizeof(detail), " (%u bytes; a classic frame has at most 8)",
				 (unsigned)m->length);
		else if (f == DBC_FLAW_TRANSMITTER)
			snprintf(detail, sizeof(detail), " ('%s')", m->transmitter);
		return refuse(u, at, err, "message", m->name, (enum dbc_flaw)f, detail);
	}
	return 0;
}

static int check_inputs(const struct service *s, const struct gripd_config *c, const struct dbc *db,
			struct diag *err)
{
	struct user u = { c, c->dbc_input, NULL };
	int i, k;

	for (i = 0; i < c->n_messages; i++) {
		const struct dbc_message *m = dbc_find_message_by_name(db, c->messages[i].name);

		u.at = &c->messages[i].where;
		if (m && (k = check_message(&u, m, err)) < 0)
			return k;
	}
	for (i = 0; i < CONFIG_SENSOR_X_MAX; i++) {
		const struct config_channel *cc = &c->channels[i];
		const struct sensor_channel *ch = &s->channels[i];
		const struct {
			const struct dbc_signal *sig;
			const struct config_where *at;
		} used[] = {
			{ ch->sig, &cc->signal_where },
			{ ch->add, &cc->add_where },
			{ ch->sign, &cc->sign_where },
			{ ch->qual, &cc->qualifier_where },
		};
		size_t j;

		if (!cc->mapped)
			continue;
		for (j = 0; j < sizeof(used) / sizeof(used[0]); j++) {
			u.at = used[j].at;
			if (used[j].sig && (k = check_signal(&u, used[j].sig, err)) < 0)
				return k;
		}
	}
	return 0;
}

static int check_outputs(const struct service *s, const struct gripd_config *c, const struct dbc *db,
			 struct diag *err)
{
	struct user u = { c, c->dbc_output, NULL };
	int i, e, k;

	for (i = 0; i < s->n_outputs; i++) {
		const struct config_output *co = &c->outputs[i];
		const struct dbc_message *m = dbc_find_message_by_name(db, co->name);

		u.at = &co->where;
		if (m && (k = check_message(&u, m, err)) < 0)
			return k;
		for (e = 0; e < CONFIG_EST_X_MAX; e++) {
			u.at = &co->signal_where[e];
			if (s->outputs[i].sig[e] && (k = check_signal(&u, s->outputs[i].sig[e], err)) < 0)
				return k;
		}
	}
	return 0;
}

int dbcuse_check(struct service *s, const struct gripd_config *c, const struct dbc *in_dbc,
		 const struct dbc *out_dbc, struct diag *err)
{
	int k = check_inputs(s, c, in_dbc, err);

	if (k < 0)
		return k;
	k = check_outputs(s, c, out_dbc, err);
	if (k < 0)
		return k;
	k = units_check_inputs(s->channels, c, err);
	if (k < 0)
		return k;
	return outcheck_outputs(s, c, err);
}

/* The first used signal (inputs, then outputs) with a receiver BU_ does not
 * list, and how many used signals have one: one warning per DBC. */
static unsigned receiver_flaws(const struct service *s, const struct gripd_config *c, bool output,
			       const struct dbc_signal **ret_first)
{
	unsigned n = 0;
	int i, e;

	*ret_first = NULL;
	if (!output) {
		for (i = 0; i < CONFIG_SENSOR_X_MAX; i++) {
			const struct sensor_channel *ch = &s->channels[i];
			const struct dbc_signal *sigs[4] = { ch->sig, ch->add, ch->sign, ch->qual };
			size_t j;

			if (!c->channels[i].mapped)
				continue;
			for (j = 0; j < 4; j++)
				if (sigs[j] && dbc_signal_flaw(sigs[j], DBC_FLAW_RECEIVER, NULL) && n++ == 0)
					*ret_first = sigs[j];
		}
		return n;
	}
	for (i = 0; i < s->n_outputs; i++)
		for (e = 0; e < CONFIG_EST_X_MAX; e++) {
			const struct dbc_signal *sig = s->outputs[i].sig[e];

			if (sig && dbc_signal_flaw(sig, DBC_FLAW_RECEIVER, NULL) && n++ == 0)
				*ret_first = sig;
		}
	return n;
}

int dbcuse_warning(const struct service *s, const struct gripd_config *c, unsigned n, char *buf,
		   size_t size)
{
	unsigned k = 0;
	int side;

	for (side = 0; side < 2; side++) {
		const struct dbc_signal *first;
		unsigned count = receiver_flaws(s, c, side == 1, &first);
		struct dbc_where at;

		if (count == 0 || k++ != n)
			continue;
		dbc_signal_flaw(first, DBC_FLAW_RECEIVER, &at);
		snprintf(buf, size,
			 "%s:%u:%u: signal %s names a receiver that BU_ does not list (%u signal%s in use "
			 "do%s): ignored, gripd does not read receivers",
			 side ? c->dbc_output : c->dbc_input, (unsigned)at.line, (unsigned)at.column,
			 first->name, count, count == 1 ? "" : "s", count == 1 ? "es" : "");
		return 1;
	}
	if (c->unit_check_skipped && k++ == n) {
		snprintf(buf, size,
			 "%s:%u: [DBC] UnsafeSkipUnitCheck=yes: the inputs' Unit= are not checked against "
			 "the input DBC, so the estimates may be wrong (for tests only)",
			 c->path, (unsigned)c->unit_check_where.line);
		return 1;
	}
	return 0;
}
