/* The allocation audit of the state file's save, as the live loop makes it
 * every SaveInterval=: gripd's start-up runs in-process (configuration, DBC
 * files, service, the state file read), then, with every malloc & co. of the
 * process counted (the C library's own too: snprintf, open, rename), the
 * replay of a log with a save in the middle of it, at its end, and once more
 * with nothing new learned. Any allocation while counting fails the test;
 * so does a save that did not write a file that reads back.
 *
 * Usage: alloc_state CONFIG INPUT-DBC OUTPUT-DBC LOG FOLDER */
#include <errno.h>
#include <inttypes.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "daemon.h"
#include "logging.h"
#include "options.h"

void *__libc_malloc(size_t n);
void *__libc_calloc(size_t a, size_t b);
void *__libc_realloc(void *p, size_t n);
void *__libc_memalign(size_t align, size_t n);
void __libc_free(void *p);
void *memalign(size_t align, size_t n);

static volatile int counting;
static volatile unsigned long calls;

static void *counted(void *p)
{
	if (counting)
		calls++;
	return p;
}

void *malloc(size_t n)
{
	return counted(__libc_malloc(n));
}

void *calloc(size_t a, size_t b)
{
	return counted(__libc_calloc(a, b));
}

void *realloc(void *p, size_t n)
{
	return counted(__libc_realloc(p, n));
}

void *aligned_alloc(size_t align, size_t n)
{
	return counted(__libc_memalign(align, n));
}

void *memalign(size_t align, size_t n)
{
	return counted(__libc_memalign(align, n));
}

int posix_memalign(void **ret, size_t align, size_t n)
{
	void *p = counted(__libc_memalign(align, n));

	if (p == NULL)
		return ENOMEM;
	*ret = p;
	return 0;
}

void free(void *p)
{
	if (p != NULL)
		counted(p);
	__libc_free(p);
}

static struct daemon_slot slot_a, slot_b;
static struct daemon d;

int main(int argc, char **argv)
{
	static char path[CONFIG_PATH_MAX];
	struct observer_learned l;
	struct diag err;
	struct options opt;
	unsigned long n_calls;
	uint64_t saves;
	FILE *in, *out;
	int rc, r1, r2, r3;

	if (argc != 6) {
		fprintf(stderr, "usage: alloc_state CONFIG INPUT-DBC OUTPUT-DBC LOG FOLDER\n");
		return 2;
	}
	snprintf(path, sizeof(path), "%s/learned.state", argv[5]);
	remove(path);
	memset(&opt, 0, sizeof(opt));
	opt.config_path = argv[1];
	opt.dbc_input = argv[2];
	opt.dbc_output = argv[3];
	opt.input_path = argv[4];
	opt.output_path = "/dev/null";
	opt.state_path = path;

	/* Start-up: may allocate. */
	daemon_init(&d, &opt, &slot_a, &slot_b);
	if (daemon_load(&d, 0) != GRIPD_EXIT_OK)
		return 2;
	daemon_state_configure(&d, true);
	d.state.interval_us = 1; /* as live mode has it */
	daemon_state_load(&d);
	in = fopen(opt.input_path, "r");
	out = fopen(opt.output_path, "w");
	if (in == NULL || out == NULL) {
		perror("alloc_state: open");
		return 2;
	}
	counting = 1;
	{
		void *volatile p = malloc(8);

		free(p);
	}
	counting = 0;
	if (calls != 2) {
		printf("alloc_state: FAIL: the counter did not see a test allocation\n");
		return 1;
	}

	/* Saves in the steady state: one before any frame (the configured
	 * values: the file is new), one after the replay (learned), one with
	 * nothing new (skipped). */
	calls = 0;
	counting = 1;
	r1 = daemon_state_save(&d, "periodic");
	rc = offline_run(&d, in, out);
	r2 = daemon_state_save(&d, "periodic");
	saves = d.state.saves;
	r3 = daemon_state_save(&d, "periodic");
	counting = 0;
	n_calls = calls;
	fclose(in);
	fclose(out);

	printf("alloc_state: %lu frames in, %" PRIu64 " saves; allocations and frees while "
	       "counting: %lu\n", (unsigned long)d.n.frames_in, d.state.saves, n_calls);
	if (rc != GRIPD_EXIT_OK || r1 < 0 || r2 < 0 || r3 < 0) {
		printf("alloc_state: FAIL: replay %d, saves %d %d %d\n", rc, r1, r2, r3);
		return 1;
	}
	if (saves != 2 || d.state.saves != 2) {
		printf("alloc_state: FAIL: %" PRIu64 " saves, expected 2 (the third has nothing new)\n",
		       d.state.saves);
		return 1;
	}
	service_learned_get(&daemon_current(&d)->service, &l);
	{
		struct observer_learned back;

		if (persist_load(path, d.state.fingerprint, &back, NULL, &err) != 0 ||
		    memcmp(&back, &l, sizeof(l)) != 0) {
			printf("alloc_state: FAIL: the file does not read back: %s\n", err.msg);
			return 1;
		}
	}
	if (n_calls != 0) {
		printf("alloc_state: FAIL: saving the state allocated\n");
		return 1;
	}
	remove(path);
	printf("alloc_state: PASS\n");
	return 0;
}
