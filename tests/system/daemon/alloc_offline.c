/* The allocation audit of the steady loop: gripd's start-up (configuration,
 * DBC files, service, files and dumps) runs in-process, then the allocation
 * counter is armed and the offline loop replays a whole log — frames good
 * and bad, every one through the service, the filter, the formatter and the
 * dumps. Any malloc, calloc, realloc, aligned allocation (or free) while
 * armed fails the test.
 *
 * Two ways to count, two programs from this file: alloc_offline defines
 * malloc & co. itself and forwards to glibc's __libc_* entry points, so it
 * also sees the C library's own allocations (a stdio buffer made on first
 * use, printf) — not in the sanitizer build, whose runtime owns malloc;
 * test_alloc_daemon uses tests/tools/alloc's harness (--wrap: gripd's own calls),
 * in every build.
 *
 * Usage: alloc_offline CONFIG INPUT-DBC OUTPUT-DBC LOG [--expect-bad-lines]
 * (without arguments: the compiled-in ALLOC_DEFAULT_* ones, bad lines expected) */
#include <errno.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon.h"
#include "logging.h"
#include "options.h"

static volatile int armed;
static volatile unsigned long allocations, frees;

#ifndef GRIPD_ALLOC_HARNESS
static void count(int alloc)
{
	if (!armed)
		return;
	if (alloc)
		allocations++;
	else
		frees++;
}
#endif

#ifdef GRIPD_ALLOC_HARNESS
/* tests/tools/alloc's counter (--wrap of the allocator in gripd's own objects). */
#include "alloc_count.h"

static void arm(void)
{
	alloc_count_reset();
	armed = 1;
}

static void disarm(void)
{
	struct alloc_counts c = alloc_count_get();

	armed = 0;
	allocations = c.malloc_calls + c.calloc_calls + c.realloc_calls + c.posix_memalign_calls +
		      c.aligned_alloc_calls;
	frees = c.free_calls;
}
#define ALLOC_MODE "tests/tools/alloc --wrap harness (gripd's own calls)"
#else
void *__libc_malloc(size_t n);
void *__libc_calloc(size_t a, size_t b);
void *__libc_realloc(void *p, size_t n);
void *__libc_memalign(size_t align, size_t n);
void __libc_free(void *p);

void *malloc(size_t n)
{
	count(1);
	return __libc_malloc(n);
}

void *calloc(size_t a, size_t b)
{
	count(1);
	return __libc_calloc(a, b);
}

void *realloc(void *p, size_t n)
{
	count(1);
	return __libc_realloc(p, n);
}

void *aligned_alloc(size_t align, size_t n)
{
	count(1);
	return __libc_memalign(align, n);
}

void *memalign(size_t align, size_t n);
void *memalign(size_t align, size_t n)
{
	count(1);
	return __libc_memalign(align, n);
}

int posix_memalign(void **ret, size_t align, size_t n)
{
	void *p;

	count(1);
	p = __libc_memalign(align, n);
	if (p == NULL)
		return ENOMEM;
	*ret = p;
	return 0;
}

void free(void *p)
{
	if (p != NULL)
		count(0);
	__libc_free(p);
}
static void arm(void)
{
	allocations = frees = 0;
	armed = 1;
}

static void disarm(void)
{
	armed = 0;
}
#define ALLOC_MODE "interposed malloc (every allocation in the process, the C library's too)"
#endif

static struct daemon_slot slot_a, slot_b;
static struct daemon d;
static struct daemon_service_totals totals;

int main(int argc, char **argv)
{
	struct options opt;
	FILE *in, *out;
	unsigned long before;
	int rc;

	bool expect_bad;
	const char *const *av = (const char *const *)argv;
#ifdef ALLOC_DEFAULT_CONF
	static const char *const defaults[] = { "alloc", ALLOC_DEFAULT_CONF, ALLOC_DEFAULT_DBC, ALLOC_DEFAULT_DBC,
				    ALLOC_DEFAULT_LOG, "--expect-bad-lines", NULL };

	if (argc == 1) {
		argc = 6;
		av = defaults;
	}
#endif
	if (argc != 5 && !(argc == 6 && strcmp(av[5], "--expect-bad-lines") == 0)) {
		fprintf(stderr, "usage: alloc_offline CONFIG INPUT-DBC OUTPUT-DBC LOG [--expect-bad-lines]\n");
		return 2;
	}
	expect_bad = argc == 6;
	memset(&opt, 0, sizeof(opt));
	opt.config_path = av[1];
	opt.dbc_input = av[2];
	opt.dbc_output = av[3];
	opt.input_path = av[4];
	opt.output_path = "/dev/null";
	opt.dump_inputs = "/dev/null";
	opt.dump_estimates = "/dev/null";

	/* Start-up: may allocate. */
	daemon_init(&d, &opt, &slot_a, &slot_b);
	rc = daemon_load(&d, 0);
	if (rc != GRIPD_EXIT_OK)
		return 2;
	in = fopen(opt.input_path, "r");
	out = fopen(opt.output_path, "w");
	if (in == NULL || out == NULL || daemon_open_dumps(&d) != GRIPD_EXIT_OK) {
		perror("alloc_offline: open");
		return 2;
	}
	/* Sanity: the counter sees an allocation when armed. */
	arm();
	{
		void *volatile p = malloc(16);

		free(p);
	}
	disarm();
	if (allocations != 1 || frees != 1) {
		fprintf(stderr, "alloc_offline: FAIL: the counter did not see a test allocation\n");
		return 1;
	}

	/* The steady loop. */
	arm();
	rc = offline_run(&d, in, out);
	daemon_log_counters(&d, LOG_INFO); /* the SIGUSR1 path */
	disarm();
	before = allocations;

	daemon_close_dumps(&d);
	fclose(in);
	fclose(out);
	daemon_service_totals(&d, &totals);
	printf("alloc_offline: %s: %lu lines, %lu frames in, %lu frames out, %lu bad lines, "
	       "%lu rejected; allocations after start-up: %lu, frees: %lu\n",
	       ALLOC_MODE, (unsigned long)d.n.lines, (unsigned long)d.n.frames_in,
	       (unsigned long)totals.frames_out, (unsigned long)d.n.bad_lines,
	       (unsigned long)d.n.rejected, before, (unsigned long)frees);
	if (rc != GRIPD_EXIT_OK) {
		printf("alloc_offline: FAIL: offline loop returned %d\n", rc);
		return 1;
	}
	if (totals.frames_out == 0 || (expect_bad && d.n.bad_lines == 0)) {
		printf("alloc_offline: FAIL: the log did not exercise estimates and bad lines\n");
		return 1;
	}
	if (before != 0 || frees != 0) {
		printf("alloc_offline: FAIL: the steady loop allocated\n");
		return 1;
	}
	printf("alloc_offline: PASS\n");
	return 0;
}
