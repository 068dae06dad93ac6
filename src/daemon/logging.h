/* logging: the daemon's messages on standard error, one line each; when
 * standard error is the journal, each line is prefixed with its syslog
 * priority ("<3>" error .. "<7>" debug) so that journald files it at the
 * right level. On a terminal, a pipe or a file the lines are plain. */
#ifndef GRIPD_DAEMON_LOGGING_H
#define GRIPD_DAEMON_LOGGING_H

#include <stdbool.h>
#include <syslog.h>

/* Decides once, at start-up, whether lines carry the "<N>" prefix: only when
 * log_stderr_is_journal(). Before it is called they do not. */
void log_open(void);

/* True when $JOURNAL_STREAM names standard error's device and inode (as
 * systemd sets it for StandardError=journal) and stderr is not a terminal. */
bool log_stderr_is_journal(void);

/* Messages above this priority (numerically greater) are dropped.
 * Default LOG_INFO; --verbose raises it to LOG_DEBUG, --quiet lowers it to
 * LOG_WARNING. */
void log_set_max_priority(int prio);
int log_get_max_priority(void);

/* One line "[<prio>]gripd: <message>\n", written with a single write(2) from a
 * stack buffer (no heap, no stdio buffer, safe to call in the steady loop). */
void log_msg(int prio, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Per-kind rate limit for messages about bad input: true for the first
 * LOG_BURST occurrences of *count (which the caller increments itself), and
 * once more to announce that further ones are only counted. */
enum { LOG_BURST = 20 };
bool log_burst_ok(unsigned long long count, bool *ret_announce_suppress);

#endif
