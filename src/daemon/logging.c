/* logging: one line per message on standard error, prefixed with its syslog
 * priority (sd-daemon(3)'s "<N>" convention) only when standard error is the
 * journal: a person reading a terminal or a file gets plain lines. */
#include "logging.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int max_priority = LOG_INFO;
static bool priority_prefix;

/* systemd.exec(5): for a service whose standard error is connected to the
 * journal, $JOURNAL_STREAM holds that stream's "DEVICE:INODE" in decimal; it
 * is inherited by children whose stderr goes elsewhere, so it counts only
 * when it names the stream that stderr is now. */
bool log_stderr_is_journal(void)
{
	const char *e = getenv("JOURNAL_STREAM");
	unsigned long long dev, ino;
	struct stat st;
	char *end;

	if (e == NULL || *e < '0' || *e > '9')
		return false;
	errno = 0;
	dev = strtoull(e, &end, 10);
	if (errno != 0 || *end != ':' || end[1] < '0' || end[1] > '9')
		return false;
	ino = strtoull(end + 1, &end, 10);
	if (errno != 0 || *end != '\0')
		return false;
	if (isatty(STDERR_FILENO) || fstat(STDERR_FILENO, &st) < 0)
		return false;
	return (unsigned long long)st.st_dev == dev && (unsigned long long)st.st_ino == ino;
}

void log_open(void)
{
	int saved = errno;

	priority_prefix = log_stderr_is_journal();
	errno = saved;
}

void log_set_max_priority(int prio)
{
	max_priority = prio;
}

int log_get_max_priority(void)
{
	return max_priority;
}

void log_msg(int prio, const char *fmt, ...)
{
	char buf[1024];
	va_list ap;
	int n, m;
	size_t len;
	int saved = errno;

	if (prio > max_priority)
		return;
	if (priority_prefix)
		n = snprintf(buf, sizeof(buf), "<%d>gripd: ", prio);
	else
		n = snprintf(buf, sizeof(buf), "gripd: ");
	if (n < 0)
		return;
	va_start(ap, fmt);
	m = vsnprintf(buf + n, sizeof(buf) - (size_t)n, fmt, ap);
	va_end(ap);
	if (m < 0)
		return;
	len = (size_t)n + (size_t)m;
	if (len > sizeof(buf) - 2)
		len = sizeof(buf) - 2; /* truncated: keep the newline */
	buf[len++] = '\n';
	{
		size_t off = 0;

		while (off < len) {
			ssize_t w = write(STDERR_FILENO, buf + off, len - off);

			if (w < 0 && errno == EINTR)
				continue;
			if (w <= 0)
				break;
			off += (size_t)w;
		}
	}
	errno = saved;
}

bool log_burst_ok(unsigned long long count, bool *ret_announce_suppress)
{
	*ret_announce_suppress = (count == (unsigned long long)LOG_BURST + 1);
	return count <= (unsigned long long)LOG_BURST || *ret_announce_suppress;
}
