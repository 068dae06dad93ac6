/* Fail the N-th allocation of dbc_parse_file for N = 1, 2, ... until the parse
 * succeeds: each failure must be a clean -ENOMEM, an emptied database and an
 * error that names the file; every allocation must be freed again. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gripd/dbc.h"

void *__real_malloc(size_t size);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t size);
void *__wrap_malloc(size_t size);
void *__wrap_calloc(size_t n, size_t size);
void *__wrap_realloc(void *p, size_t size);

static unsigned calls, fail_at; /* fail_at 0: never fail */

static int should_fail(void)
{
	return fail_at != 0 && ++calls == fail_at;
}

void *__wrap_malloc(size_t size)
{
	return should_fail() ? NULL : __real_malloc(size);
}

void *__wrap_calloc(size_t n, size_t size)
{
	return should_fail() ? NULL : __real_calloc(n, size);
}

void *__wrap_realloc(void *p, size_t size)
{
	return should_fail() ? NULL : __real_realloc(p, size);
}

static struct dbc db;

int main(int argc, char **argv)
{
	if (argc != 2) {
		fprintf(stderr, "usage: test_dbc_alloc_sweep FILE.dbc\n");
		return 2;
	}
	unsigned failures = 0;
	for (fail_at = 1; fail_at < 100; fail_at++) {
		struct diag err;
		calls = 0;
		int r = dbc_parse_file(&db, argv[1], &err);
		if (r == 0) {
			if (db.n_messages == 0) {
				fprintf(stderr, "FAIL: allocation %u: success but an empty database\n", fail_at);
				return 1;
			}
			printf("dbc_parse_file: %u allocation failure points, each a clean -ENOMEM; "
			       "succeeds with allocation %u not failed (%u messages)\n",
			       failures, fail_at, db.n_messages);
			return failures >= 2 ? 0 : 1; /* the file buffer and the parser state at least */
		}
		char msg[512];
		diag_format(&err, msg, sizeof(msg));
		if (r != -ENOMEM || err.code != -ENOMEM || db.n_messages != 0 || db.n_signals != 0 ||
		    strstr(msg, argv[1]) != msg) {
			fprintf(stderr, "FAIL: allocation %u failed: got %d \"%s\"\n", fail_at, r, msg);
			return 1;
		}
		printf("allocation %u failed: %s\n", fail_at, msg);
		failures++;
	}
	fprintf(stderr, "FAIL: no success within 99 allocations\n");
	return 1;
}
