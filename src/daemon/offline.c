/* offline: a candump -l log in, the estimate frames out as a candump -l log,
 * as fast as the input comes. Time is the log's own: the service's timeouts
 * fire at the log times where they fall due, output frames carry the time
 * of the frame (or deadline) that made them. Output is bounded by input: in
 * a gap of the log (no line for longer than the trigger's timeout) only the
 * first heartbeat set is written, and a log whose time goes back restarts
 * the service's supervision (service.h); both are warned with the line. No
 * clock decides anything (one is read for the progress line on a terminal
 * only), so the same log gives the same output, byte for byte. */
#include "daemon.h"

#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "gripd/candump.h"
#include "logging.h"

/* Stream buffers of our own: stdio would malloc them on first use, which
 * would be in the steady loop. */
static char in_buf[1 << 16];
static char out_buf[1 << 16];

/* At most this many timer calls between two input frames: a service whose
 * deadline does not move on must not hang the replay. With the gap rule a
 * frame costs at most one call per message timeout and one per heartbeat
 * of a trigger timeout (a handful): this is far above that. */
#define OFFLINE_TIMER_MAX 100000

/* The progress line (a terminal only): looked at every this many lines,
 * rewritten at most this often. */
#define PROGRESS_LINES 4096
#define PROGRESS_US 500000

/* What the replay did, for its summary line. */
struct offline_tally {
	uint64_t sets;          /* estimate sets written (one per step or heartbeat) */
	uint64_t sets_valid;    /* ... with VALID */
	uint64_t sets_mu_obs;   /* ... with MU_OBSERVABLE */
	uint64_t gaps;          /* gaps whose later heartbeats were left out */
	uint64_t backwards;     /* jumps back that restarted the service */
};

/* Signals in offline mode: SIGTERM/SIGINT end the replay early (the output
 * so far is flushed, the counters logged, exit status 0), SIGUSR1 logs the
 * counters between two lines. Only flags here; the loop acts on them. */
static volatile sig_atomic_t got_stop, got_usr1;

static void on_signal(int sig)
{
	if (sig == SIGUSR1)
		got_usr1 = 1;
	else
		got_stop = 1;
}

static void catch_signals(void)
{
	struct sigaction sa;

	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	/* A stop interrupts a read that waits on a pipe; SIGUSR1 does not. */
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGINT, &sa, NULL);
	sa.sa_flags = SA_RESTART;
	sigaction(SIGUSR1, &sa, NULL);
}

/* The frames of one call as candump lines, one write for them all. */
static int write_out(struct daemon *d, FILE *out, const struct service_out *o, uint64_t ts_us,
		     uint8_t sec_digits, struct offline_tally *tl)
{
	static char text[SERVICE_OUT_MAX * CANDUMP_TEXT_MAX + 1];
	struct candump_line l;
	int k;

	if (o->n <= 0)
		return 0;
	tl->sets++;
	tl->sets_valid += (o->status & SERVICE_STATUS_VALID) != 0;
	tl->sets_mu_obs += (o->status & SERVICE_STATUS_MU_OBSERVABLE) != 0;

	k = candump_line_set(&l, &o->frames[0], daemon_current(d)->config.if_output);
	if (k >= 0) {
		l.sec_digits = sec_digits;
		l.frame.time_us = ts_us;
		k = candump_format_set(&l, o->frames, (size_t)o->n, text, sizeof(text));
	}
	if (k < 0 || fwrite(text, 1, (size_t)k, out) != (size_t)k) {
		log_msg(LOG_ERR, "writing %s failed: %s",
			strcmp(d->opt.output_path, "-") == 0 ? "standard output" : d->opt.output_path,
			strerror(errno));
		return -EIO;
	}
	return 0;
}

static const char *input_label(const struct daemon *d)
{
	return strcmp(d->input_name, "-") == 0 ? "<stdin>" : d->input_name;
}

/* A log time as candump writes it: seconds.microseconds. */
#define LOG_TS_FMT "%" PRId64 ".%06" PRId64
#define LOG_TS_ARG(t) ((t) / 1000000), ((t) % 1000000)

/* Whether the count-th warning of a kind is logged; the first one past the
 * burst says that further ones (what) are only counted. */
static bool warn_burst(const struct daemon *d, uint64_t count, const char *what)
{
	bool announce;

	if (!log_burst_ok(count, &announce))
		return false;
	if (announce)
		log_msg(LOG_WARNING, "%s: further %s are only counted", input_label(d), what);
	return !announce;
}

static void log_gap(struct daemon *d, const struct offline_tally *tl, uint64_t line, int64_t from,
		    int64_t to, int64_t beat)
{
	if (warn_burst(d, tl->gaps, "gaps"))
		log_msg(LOG_WARNING, "%s:%" PRIu64 ": a gap of %" PRId64 ".%06" PRId64 " s in the log (from "
			LOG_TS_FMT " to " LOG_TS_FMT "): one heartbeat set at " LOG_TS_FMT
			", none after it until this line", input_label(d), line,
			LOG_TS_ARG(to - from), LOG_TS_ARG(from), LOG_TS_ARG(to), LOG_TS_ARG(beat));
}

static void log_backwards(struct daemon *d, const struct offline_tally *tl, uint64_t line,
			  int64_t from, int64_t to)
{
	if (warn_burst(d, tl->backwards, "jumps back in time"))
		log_msg(LOG_WARNING, "%s:%" PRIu64 ": the log's time goes back %" PRId64 ".%06" PRId64
			" s (from " LOG_TS_FMT " to " LOG_TS_FMT "): every input recovers anew and the "
			"filter restarts", input_label(d), line, LOG_TS_ARG(from - to), LOG_TS_ARG(from),
			LOG_TS_ARG(to));
}

static int64_t wall_us(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

/* "frames, log time, rate" over itself on a terminal: written, then the
 * cursor back to the line's start, so that a message overwrites it. */
static void progress(const struct daemon *d, int64_t log_t, int64_t start_us, int64_t now_us)
{
	char buf[160];
	double el = (double)(now_us - start_us) * 1e-6;
	int n = snprintf(buf, sizeof(buf), "%s: %" PRIu64 " frames, log time " LOG_TS_FMT
			 ", %.0f frames/s\033[K\r", input_label(d), d->n.frames_in, LOG_TS_ARG(log_t),
			 el > 0.0 ? (double)d->n.frames_in / el : 0.0);

	if (n > 0 && write(STDERR_FILENO, buf, (size_t)n < sizeof(buf) ? (size_t)n : sizeof(buf) - 1) < 0)
		return;
}

static void summary(const struct daemon *d, const struct offline_tally *tl)
{
	double sets = tl->sets > 0 ? (double)tl->sets : 1.0;
	struct daemon_service_totals t;

	daemon_service_totals(d, &t);
	log_msg(LOG_NOTICE, "%s: %" PRIu64 " frames in, %" PRIu64 " estimate sets out (%" PRIu64
		" frames), %.1f %% valid, %.1f %% mu observable; %" PRIu64 " gaps, %" PRIu64
		" jumps back in time", input_label(d), d->n.frames_in, tl->sets, t.frames_out,
		100.0 * (double)tl->sets_valid / sets, 100.0 * (double)tl->sets_mu_obs / sets, tl->gaps,
		tl->backwards);
}

static void log_bad_line(struct daemon *d, uint64_t line, uint32_t column, const char *msg)
{
	bool announce;
	const char *name = input_label(d);

	if (!log_burst_ok(d->n.bad_lines, &announce))
		return;
	if (announce)
		log_msg(LOG_WARNING, "%s: further bad lines are only counted", name);
	else if (column > 0)
		log_msg(LOG_WARNING, "%s:%" PRIu64 ":%u: bad line, skipped: %s", name, line, column, msg);
	else
		log_msg(LOG_WARNING, "%s:%" PRIu64 ": bad line, skipped: %s", name, line, msg);
}

/* The service's deadlines up to the frame at t, at their own times; in a
 * gap (t more than the trigger's timeout after the previous frame at
 * prev_t) only up to the first one that writes a set. Returns 0, or
 * GRIPD_EXIT_RUNTIME when writing failed or the deadline does not advance. */
static int run_deadlines(struct daemon *d, FILE *out, struct service_out *o, int64_t prev_t,
			 int64_t t, uint64_t line, uint8_t sec_digits, struct offline_tally *tl)
{
	const struct service *s = &daemon_current(d)->service;
	bool gap = prev_t != INT64_MIN && t > prev_t &&
		   (uint64_t)t - (uint64_t)prev_t > (uint64_t)s->msgs[s->trigger].sup.timeout_us;
	int64_t due, beat = INT64_MIN;
	int guard = 0;

	while ((due = service_next_deadline(s)) <= t) {
		if (beat != INT64_MIN) {
			tl->gaps++;
			log_gap(d, tl, line, prev_t, t, beat);
			break;
		}
		if (++guard > OFFLINE_TIMER_MAX) {
			log_msg(LOG_ERR, "the service's deadline does not advance (at %" PRId64
				" us): stopping", due);
			return GRIPD_EXIT_RUNTIME;
		}
		daemon_timer(d, due, o);
		if (write_out(d, out, o, (uint64_t)due, sec_digits, tl) < 0)
			return GRIPD_EXIT_RUNTIME;
		if (gap && o->n > 0)
			beat = due;
	}
	return 0;
}

int offline_run(struct daemon *d, FILE *in, FILE *out)
{
	static struct candump_reader rd;
	static struct service_out o;
	struct offline_tally tl;
	struct candump_line l;
	struct diag err;
	uint8_t sec_digits = 0;
	int64_t prev_t = INT64_MIN, start_us = 0, shown_us = 0;
	bool tty = isatty(STDERR_FILENO) == 1;
	int r;

	memset(&tl, 0, sizeof(tl));
	setvbuf(in, in_buf, _IOFBF, sizeof(in_buf));
	setvbuf(out, out_buf, _IOFBF, sizeof(out_buf));
	candump_reader_init(&rd, in, input_label(d));
	catch_signals();
	if (tty) {
		start_us = wall_us();
		shown_us = start_us - PROGRESS_US; /* the first look shows it */
	}

	for (;;) {
		const char *line;
		size_t len;
		int64_t t, before;
		uint32_t back;
		char m[64];

		if (got_usr1) {
			got_usr1 = 0;
			daemon_log_counters(d, LOG_INFO);
		}
		if (got_stop) {
			log_msg(LOG_NOTICE, "stopped by a signal at line %" PRIu64, rd.line);
			break;
		}
		if (tty && d->n.lines % PROGRESS_LINES == 0 && prev_t != INT64_MIN) {
			int64_t now = wall_us();

			if (now - shown_us >= PROGRESS_US) {
				progress(d, prev_t, start_us, now);
				shown_us = now;
			}
		}
		r = candump_read_line(&rd, &line, &len);
		if (r <= 0 && r != -EMSGSIZE && got_stop) {
			log_msg(LOG_NOTICE, "stopped by a signal at line %" PRIu64, rd.line);
			break;
		}
		if (r == 0)
			break;
		d->n.lines++;
		if (r == -EMSGSIZE) {
			d->n.long_lines++;
			d->n.bad_lines++;
			snprintf(m, sizeof(m), "line longer than %d bytes", CANDUMP_LINE_MAX);
			log_bad_line(d, rd.line, 0, m);
			continue;
		}
		if (r < 0) {
			log_msg(LOG_ERR, "reading %s failed at line %" PRIu64 ": %s",
				strcmp(d->input_name, "-") == 0 ? "standard input" : d->input_name,
				rd.line, strerror(-r));
			return GRIPD_EXIT_RUNTIME;
		}
		r = candump_parse(line, len, &l, &err);
		if (r == CANDUMP_SKIP) {
			d->n.skipped_lines++;
			continue;
		}
		if (r < 0) {
			d->n.bad_lines++;
			log_bad_line(d, rd.line, err.column, err.msg);
			continue;
		}
		if (l.frame.time_us > (uint64_t)INT64_MAX) {
			d->n.bad_lines++;
			log_bad_line(d, rd.line, 2, "timestamp out of range");
			continue;
		}
		t = (int64_t)l.frame.time_us;
		sec_digits = l.sec_digits;

		if (run_deadlines(d, out, &o, prev_t, t, rd.line, sec_digits, &tl) != 0)
			return GRIPD_EXIT_RUNTIME;
		before = daemon_current(d)->service.now_us;
		back = service_counters(&daemon_current(d)->service)->clock_backwards;
		d->input_line = rd.line;
		daemon_feed(d, &l.frame, t, &o);
		d->input_line = 0;
		if (service_counters(&daemon_current(d)->service)->clock_backwards != back) {
			tl.backwards++;
			log_backwards(d, &tl, rd.line, before, t);
		}
		prev_t = t;
		if (write_out(d, out, &o, l.frame.time_us, sec_digits, &tl) < 0)
			return GRIPD_EXIT_RUNTIME;
	}

	if (tty)
		(void)!write(STDERR_FILENO, "\033[K", 3);
	summary(d, &tl);
	if (fflush(out) != 0 || ferror(out)) {
		log_msg(LOG_ERR, "writing %s failed: %s",
			strcmp(d->opt.output_path, "-") == 0 ? "standard output" : d->opt.output_path,
			strerror(errno));
		return GRIPD_EXIT_RUNTIME;
	}
	return GRIPD_EXIT_OK;
}
