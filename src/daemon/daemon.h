/* daemon: gripd's state around the service layer — the loaded configuration,
 * DBCs and service (two slots, so that SIGHUP can build a new one beside the
 * running one and swap only if it loads), the I/O counters, and the two
 * loops that feed it: SocketCAN (loop.c) and candump logs (offline.c). */
#ifndef GRIPD_DAEMON_DAEMON_H
#define GRIPD_DAEMON_DAEMON_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/persist.h"
#include "gripd/service.h"
#include "options.h"

/* Everything one configuration needs at run time; ~3 MB, static storage. */
struct daemon_slot {
	struct gripd_config config;
	struct dbc dbc_in;
	struct dbc dbc_out;
	struct service service;
};

/* Input the daemon itself rejected or ignored, and its own I/O (the service's
 * counters cover supervision and the filter, unknown ids, error frames and
 * bus-off reports, and the estimate frames). Cumulative. */
struct daemon_counters {
	uint64_t lines;          /* offline: lines read */
	uint64_t skipped_lines;  /* offline: lines not starting with '(' (canplayer skips them) */
	uint64_t bad_lines;      /* offline: malformed lines (truncated, bad hex, DLC > 8, ...) */
	uint64_t long_lines;     /* offline: lines longer than CANDUMP_LINE_MAX */
	uint64_t frames_in;      /* frames given to the service */
	uint64_t rejected;       /* frames the service's supervision rejected (CRC, counter, length, ...) */
	uint64_t input_rejected; /* signal values rejected (qualifier, not available, implausible) */
	uint64_t send_dropped;   /* live: sends refused (queue full, EAGAIN/ENOBUFS) */
	uint64_t send_errors;    /* live: other send failures */
	uint64_t timer_runs;     /* service_on_timer calls */
	uint64_t reloads;        /* SIGHUP: configurations swapped in */
	uint64_t reload_failures;/* SIGHUP: new configurations that did not load (old one kept) */
};

/* Counters of the service that the daemon reports cumulative over reloads
 * (service_counters' of the same names). */
struct daemon_service_totals {
	uint64_t unknown_id;     /* frames of an id no configured message has: ignored */
	uint64_t error_frames;   /* CAN error frames */
	uint64_t bus_off;        /* error frames reporting bus-off */
	uint64_t frames_out;     /* estimate frames written or sent */
};

/* The state file of what the running service learned (state.c). */
struct daemon_state {
	char path[CONFIG_PATH_MAX];       /* "": none */
	char fingerprint[CONFIG_FINGERPRINT_MAX]; /* the running configuration's */
	int64_t interval_us;              /* live: save this often; 0: only at stop */
	struct observer_learned saved;    /* what the file holds ... */
	bool saved_known;                 /* ... when read or written by this process */
	uint64_t saves, save_failures;
};

struct daemon {
	struct options opt;
	struct daemon_slot *slots[2];
	int active;                  /* index of the running slot */
	struct daemon_counters n;
	struct daemon_service_totals retired; /* of the services reloads swapped out */
	FILE *dump_inputs;           /* --dump-inputs, or NULL */
	FILE *dump_estimates;        /* --dump-estimates, or NULL */
	const char *input_name;      /* offline: the input's name in messages ("-" = stdin) */
	uint64_t input_line;         /* offline: the line being fed, for messages (0: live) */
	struct daemon_state state;   /* the learned state file */
	volatile int stop;           /* set to leave a loop */
};

/* The running service. */
static inline struct daemon_slot *daemon_current(struct daemon *d)
{
	return d->slots[d->active];
}

/* Sets up d with its options and two slots of caller storage. */
void daemon_init(struct daemon *d, const struct options *opt, struct daemon_slot *a,
		 struct daemon_slot *b);

/* Loads the configuration file, the two DBC files it names and the service
 * into slot idx, logging what failed with its file and line. Returns
 * GRIPD_EXIT_OK, GRIPD_EXIT_CONFIG or GRIPD_EXIT_DBC. SIGHUP loads into the
 * spare slot (1 - active) and swaps only when this succeeded. */
int daemon_load(struct daemon *d, int idx);

/* One frame (offline line or CAN read) at t_us: to the service, its
 * rejections counted and logged, the dumps written. The frames to send are
 * in *out; returns out->n. */
int daemon_feed(struct daemon *d, const struct canframe *f, int64_t t_us,
		struct service_out *out);

/* Timeouts up to t_us, as daemon_feed. */
int daemon_timer(struct daemon *d, int64_t t_us, struct service_out *out);

/* The running service's counters plus those of the services it replaced. */
void daemon_service_totals(const struct daemon *d, struct daemon_service_totals *ret);

/* Makes slot idx (loaded by daemon_load) the running one, keeping the
 * totals of the one it replaces; counts a reload. */
void daemon_swap(struct daemon *d, int idx);

/* Logs every counter (daemon, service, per message and input) at prio. */
void daemon_log_counters(struct daemon *d, int prio);

/* Opens --dump-inputs/--dump-estimates; GRIPD_EXIT_OK or GRIPD_EXIT_FILE. */
int daemon_open_dumps(struct daemon *d);

/* Flushes and closes the dumps; false if a write failed. */
bool daemon_close_dumps(struct daemon *d);

/* The state file of the running configuration (state.c): --state, else in
 * live mode [State] File=, else $STATE_DIRECTORY/learned.state when systemd
 * set it, else none. */
void daemon_state_configure(struct daemon *d, bool live);

/* Starts the running service from the state file (unless --forget-state).
 * A missing file is a first start; a file that is refused (corrupt,
 * truncated, another version, another car, a value out of range) is logged
 * as a warning and the configured values are used. Never fails. */
void daemon_state_load(struct daemon *d);

/* Writes what the running service learned, unless the file holds it
 * already (why: for the debug message). No allocation: may run in the
 * steady loop. Returns 0 or a negative errno (logged as a warning). */
int daemon_state_save(struct daemon *d, const char *why);

/* The loops. Each returns a GRIPD_EXIT_* code. */
int offline_run(struct daemon *d, FILE *in, FILE *out);
int loop_run(struct daemon *d);

#endif
