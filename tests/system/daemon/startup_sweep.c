/* The start-up failure sweep (SQLite's OOM loops, curl's runtests -t): gripd's
 * start-up — configuration file, both DBC files, the service — with the
 * N-th allocation or file open made by gripd's code failing, for N = 1, 2, ...
 * until start-up succeeds. Every failure must end in the configuration or
 * DBC exit code with a logged message, and leave no allocation and no file
 * descriptor behind.
 * Usage: startup_sweep CONFIG INPUT-DBC OUTPUT-DBC */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "daemon.h"
#include "options.h"

void *__real_malloc(size_t n);
void *__real_calloc(size_t a, size_t b);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
FILE *__real_fopen(const char *path, const char *mode);
int __real_open(const char *path, int flags, ...);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t a, size_t b);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);
FILE *__wrap_fopen(const char *path, const char *mode);
int __wrap_open(const char *path, int flags, ...);

static unsigned calls, fail_at; /* fail_at 0: never fail */
static long live;               /* allocations not yet freed */

static int should_fail(void)
{
	return fail_at != 0 && ++calls == fail_at;
}

void *__wrap_malloc(size_t n)
{
	void *p = should_fail() ? NULL : __real_malloc(n);

	live += p != NULL;
	return p;
}

void *__wrap_calloc(size_t a, size_t b)
{
	void *p = should_fail() ? NULL : __real_calloc(a, b);

	live += p != NULL;
	return p;
}

void *__wrap_realloc(void *p, size_t n)
{
	void *q;

	if (should_fail())
		return NULL;
	q = __real_realloc(p, n);
	if (p == NULL && q != NULL)
		live++;
	return q;
}

void __wrap_free(void *p)
{
	live -= p != NULL;
	__real_free(p);
}

FILE *__wrap_fopen(const char *path, const char *mode)
{
	if (should_fail()) {
		errno = EMFILE;
		return NULL;
	}
	return __real_fopen(path, mode);
}

int __wrap_open(const char *path, int flags, ...)
{
	mode_t mode = 0;

	if (flags & O_CREAT) {
		va_list ap;

		va_start(ap, flags);
		mode = (mode_t)va_arg(ap, int);
		va_end(ap);
	}
	if (should_fail()) {
		errno = EMFILE;
		return -1;
	}
	return __real_open(path, flags, mode);
}

static int open_fds(void)
{
	DIR *d = opendir("/proc/self/fd");
	struct dirent *e;
	int n = 0;

	if (d == NULL)
		return -1;
	while ((e = readdir(d)) != NULL)
		n += e->d_name[0] != '.';
	closedir(d);
	return n - 1; /* the directory's own */
}

static struct daemon_slot slot_a, slot_b;
static struct daemon d;

int main(int argc, char **argv)
{
	struct options opt;
	int rc, fds0, failures = 0;
	long live0;
	unsigned n, counts[8] = { 0 };

	if (argc != 4) {
		fprintf(stderr, "usage: startup_sweep CONFIG INPUT-DBC OUTPUT-DBC\n");
		return 2;
	}
	memset(&opt, 0, sizeof(opt));
	opt.config_path = argv[1];
	opt.dbc_input = argv[2];
	opt.dbc_output = argv[3];

	for (n = 1; n < 1000; n++) {
		off_t before, after;

		fflush(stderr);
		before = lseek(STDERR_FILENO, 0, SEEK_END);
		fds0 = open_fds();
		live0 = live;
		calls = 0;
		fail_at = n;
		daemon_init(&d, &opt, &slot_a, &slot_b);
		rc = daemon_load(&d, 0);
		fail_at = 0;
		after = lseek(STDERR_FILENO, 0, SEEK_END);
		if (calls < n) { /* nothing left to fail: start-up went through */
			if (rc != GRIPD_EXIT_OK) {
				printf("startup_sweep: FAIL: start-up failed with %d without an injected failure\n", rc);
				failures++;
			}
			break;
		}
		if (rc < 0 || rc >= 8)
			rc = 7;
		counts[rc]++;
		if (rc != GRIPD_EXIT_CONFIG && rc != GRIPD_EXIT_DBC) {
			printf("startup_sweep: FAIL: failure %u gave exit code %d\n", n, rc);
			failures++;
		}
		if (before >= 0 && after <= before) {
			printf("startup_sweep: FAIL: failure %u logged nothing\n", n);
			failures++;
		}
		if (live != live0 || open_fds() != fds0) {
			printf("startup_sweep: FAIL: failure %u left %ld allocations and %d descriptors behind\n",
			       n, live - live0, open_fds() - fds0);
			failures++;
		}
	}
	printf("startup_sweep: %u allocations and opens in start-up; each one failed in turn: "
	       "%u configuration errors (exit 3), %u DBC errors (exit 4), %u other\n",
	       n - 1, counts[GRIPD_EXIT_CONFIG], counts[GRIPD_EXIT_DBC],
	       n - 1 - counts[GRIPD_EXIT_CONFIG] - counts[GRIPD_EXIT_DBC]);
	if (n < 3) {
		printf("startup_sweep: FAIL: fewer resources than expected: is the wrapping in place?\n");
		failures++;
	}
	if (failures)
		return 1;
	printf("startup_sweep: PASS\n");
	return 0;
}
