/* Tests of the learned state file: exact round trip, every kind of bad file refused with its line, atomic save under SIGKILL. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "gripd/config.h"
#include "gripd/persist.h"
#include "test_rng.h"

#define FP "0123456789abcdef"
#define FP_OTHER "fedcba9876543210"

static struct test_rng rng;

/* A folder of its own under /tmp, removed with its files by rm_dir. */
static void make_dir(char *buf, size_t size)
{
	snprintf(buf, size, "/tmp/gripd-test-persist-XXXXXX");
	assert_non_null(mkdtemp(buf));
}

static void rm_dir(const char *dir)
{
	char cmd[PATH_MAX + 32];

	snprintf(cmd, sizeof(cmd), "rm -rf '%s'", dir);
	assert_int_equal(system(cmd), 0);
}

static void write_file(const char *path, const char *buf, size_t n)
{
	FILE *fp = fopen(path, "wb");

	assert_non_null(fp);
	assert_int_equal(fwrite(buf, 1, n, fp), n);
	assert_int_equal(fclose(fp), 0);
}

/* Random learned values over many magnitudes and signs. */
static void random_learned(struct observer_learned *l)
{
	int p;

	for (p = 0; p < OBS_LEARN_N; p++) {
		double mag = pow(10.0, test_rng_range(&rng, -12.0, 6.0));

		l->value[p] = (gd_real)((test_rng_uniform(&rng) < 0.5 ? -1.0 : 1.0) * mag *
					test_rng_uniform(&rng));
		l->sd[p] = (gd_real)(pow(10.0, test_rng_range(&rng, -9.0, 2.0)));
		l->evidence_s[p] = (gd_real)test_rng_range(&rng, 0.0, 1e6);
	}
	l->value[OBS_LEARN_C_FRONT] = GD_R(0.95);
	l->evidence_s[OBS_LEARN_C_REAR] = GD_R(0.0);
}

/* Byte-exact comparison: a round trip must give back the very same bits. */
static void assert_learned_equal(const struct observer_learned *a, const struct observer_learned *b)
{
	int p;

	for (p = 0; p < OBS_LEARN_N; p++) {
		if (memcmp(&a->value[p], &b->value[p], sizeof(gd_real)) != 0 ||
		    memcmp(&a->sd[p], &b->sd[p], sizeof(gd_real)) != 0 ||
		    memcmp(&a->evidence_s[p], &b->evidence_s[p], sizeof(gd_real)) != 0)
			fail_msg("%s: %.17g %.17g %.17g read back as %.17g %.17g %.17g",
				 persist_param_name((enum observer_learned_param)p), (double)a->value[p],
				 (double)a->sd[p], (double)a->evidence_s[p], (double)b->value[p],
				 (double)b->sd[p], (double)b->evidence_s[p]);
	}
}

/* A sentinel to show that a refused file leaves the output untouched. */
static void sentinel(struct observer_learned *l)
{
	memset(l, 0x5a, sizeof(*l));
}

static void assert_sentinel(const struct observer_learned *l)
{
	struct observer_learned s;

	sentinel(&s);
	assert_memory_equal(l, &s, sizeof(s));
}

/* text (without a crc32 line) with its correct crc32 line appended. */
static size_t with_crc(char *buf, size_t size, const char *text)
{
	int n = snprintf(buf, size, "%s", text);

	assert_true(n > 0 && (size_t)n < size);
	n += snprintf(buf + n, size - (size_t)n, "crc32 = %08x\n",
		      (unsigned)persist_crc32(0, buf, (size_t)n));
	assert_true((size_t)n < size);
	return (size_t)n;
}

/* A good body, with line `bad_line` (1-based) replaced by `bad` when not NULL. */
static size_t body(char *buf, size_t size, int bad_line, const char *bad)
{
	static const char *const lines[] = {
		"gripd-learned 1\n",
		"# comment\n",
		"fingerprint = " FP "\n",
		"c_front = 0.95 0.01 10\n",
		"c_rear = 1.05 0.02 10\n",
		"yaw_zero_rps = -0.007 0.001 30\n",
		"rear_speed_scale_per_m = 0.0001 0.00005 30\n",
		"steer_zero_rad = 0.01 0.002 30\n",
		"understeer_rad_per_mps2 = 0.002 0.001 30\n",
		"ay_zero_mps2 = 0.05 0.02 30\n",
		"ay_gain = 1.06 0.01 30\n",
	};
	char text[PERSIST_FILE_MAX];
	size_t pos = 0, i;

	for (i = 0; i < sizeof(lines) / sizeof(lines[0]); i++) {
		const char *s = (int)i + 1 == bad_line && bad != NULL ? bad : lines[i];

		pos += (size_t)snprintf(text + pos, sizeof(text) - pos, "%s", s);
	}
	return with_crc(buf, size, text);
}

static void test_crc32(void **state)
{
	(void)state;
	/* The check value of CRC-32/ISO-HDLC (zlib's crc32). */
	assert_int_equal(persist_crc32(0, "123456789", 9), 0xCBF43926u);
	assert_int_equal(persist_crc32(persist_crc32(0, "1234", 4), "56789", 5), 0xCBF43926u);
	assert_int_equal(persist_crc32(0, "", 0), 0);
}

static void test_names(void **state)
{
	int p, q;

	(void)state;
	assert_string_equal(persist_param_name(OBS_LEARN_C_FRONT), "c_front");
	assert_string_equal(persist_param_name(OBS_LEARN_YAW_ZERO), "yaw_zero_rps");
	assert_string_equal(persist_param_name(OBS_LEARN_N), "(invalid)");
	for (p = 0; p < OBS_LEARN_N; p++)
		for (q = 0; q < p; q++)
			assert_string_not_equal(persist_param_name((enum observer_learned_param)p),
						persist_param_name((enum observer_learned_param)q));
}

static void test_round_trip(void **state)
{
	char buf[PERSIST_FILE_MAX], dir[64], path[128];
	struct observer_learned a, b;
	uint32_t line[OBS_LEARN_N];
	struct diag err;
	int i, n, p;

	(void)state;
	make_dir(dir, sizeof(dir));
	snprintf(path, sizeof(path), "%s/learned.state", dir);
	for (i = 0; i < 500; i++) {
		random_learned(&a);
		n = persist_format(buf, sizeof(buf), FP, &a);
		assert_true(n > 0);
		assert_int_equal(strncmp(buf, "gripd-learned 1\n", 16), 0);
		sentinel(&b);
		assert_int_equal(persist_parse(buf, (size_t)n, FP, &b, line, &err), 0);
		assert_learned_equal(&a, &b);
		for (p = 0; p < OBS_LEARN_N; p++)
			assert_int_equal(line[p], 5 + p); /* magic, two comments, fingerprint */
		if (i % 50 == 0) {
			assert_int_equal(persist_save(path, FP, &a, &err), 0);
			sentinel(&b);
			assert_int_equal(persist_load(path, FP, &b, NULL, &err), 0);
			assert_learned_equal(&a, &b);
		}
	}
	/* What it looks like, for the record. */
	n = persist_format(buf, sizeof(buf), FP, &a);
	printf("%.*s", n, buf);
	/* No temporary file is left behind. */
	snprintf(path, sizeof(path), "%s/learned.state.tmp", dir);
	assert_int_equal(access(path, F_OK), -1);
	rm_dir(dir);
}

static void test_format_errors(void **state)
{
	char buf[PERSIST_FILE_MAX];
	struct observer_learned a;

	(void)state;
	random_learned(&a);
	assert_int_equal(persist_format(buf, sizeof(buf), "", &a), -EINVAL);
	assert_int_equal(persist_format(buf, sizeof(buf), "a b", &a), -EINVAL);
	assert_int_equal(persist_format(buf, sizeof(buf), "x\nc_front = 1 1 1", &a), -EINVAL);
	assert_int_equal(persist_format(buf, 100, FP, &a), -ENOSPC);
}

/* Every byte changed in several ways: refused, never read. */
static void test_corrupt_byte(void **state)
{
	static const unsigned char flips[] = { 0x01, 0x02, 0x10, 0x20, 0x80, 0xff };
	char good[PERSIST_FILE_MAX], bad[PERSIST_FILE_MAX];
	struct observer_learned a, b;
	struct diag err;
	size_t i, k;
	int n, r, refused = 0;

	(void)state;
	random_learned(&a);
	n = persist_format(good, sizeof(good), FP, &a);
	assert_true(n > 0);
	for (i = 0; i < (size_t)n; i++) {
		for (k = 0; k < sizeof(flips) + 1; k++) {
			memcpy(bad, good, (size_t)n);
			if (k < sizeof(flips))
				bad[i] = (char)(bad[i] ^ flips[k]);
			else
				bad[i] = (char)(1 + test_rng_u64(&rng) % 255);
			if (bad[i] == good[i])
				continue;
			sentinel(&b);
			memset(&err, 0, sizeof(err));
			r = persist_parse(bad, (size_t)n, FP, &b, NULL, &err);
			if (r >= 0)
				fail_msg("byte %zu changed from 0x%02x to 0x%02x: not refused", i,
					 (unsigned char)good[i], (unsigned char)bad[i]);
			assert_true(err.msg[0] != '\0');
			assert_sentinel(&b);
			refused++;
		}
	}
	printf("# %d corrupted files refused\n", refused);
	/* The message says what and where. */
	memcpy(bad, good, (size_t)n);
	bad[70] = (char)(bad[70] ^ 0x01);
	assert_int_equal(persist_parse(bad, (size_t)n, FP, &b, NULL, &err), -EBADMSG);
	assert_non_null(strstr(err.msg, "checksum mismatch"));
	assert_int_equal(err.line, 5 + OBS_LEARN_N);
}

/* Cut at every length: refused, as text and as a file. */
static void test_truncated(void **state)
{
	char good[PERSIST_FILE_MAX], dir[64], path[128];
	struct observer_learned a, b;
	struct diag err;
	int n, len;

	(void)state;
	make_dir(dir, sizeof(dir));
	snprintf(path, sizeof(path), "%s/learned.state", dir);
	random_learned(&a);
	n = persist_format(good, sizeof(good), FP, &a);
	for (len = 0; len < n; len++) {
		int r;

		sentinel(&b);
		memset(&err, 0, sizeof(err));
		r = persist_parse(good, (size_t)len, FP, &b, NULL, &err);
		if (r != -EBADMSG)
			fail_msg("cut at %d of %d bytes: %d (%s), expected -EBADMSG", len, n, r, err.msg);
		assert_true(err.msg[0] != '\0');
		assert_sentinel(&b);
		write_file(path, good, (size_t)len);
		assert_int_equal(persist_load(path, FP, &b, NULL, &err), -EBADMSG);
		assert_sentinel(&b);
	}
	/* The whole file reads. */
	assert_int_equal(persist_parse(good, (size_t)n, FP, &b, NULL, &err), 0);
	/* The messages of the common cuts. */
	assert_int_equal(persist_parse(good, 0, FP, &b, NULL, &err), -EBADMSG);
	assert_string_equal(err.msg, "empty file");
	assert_int_equal(persist_parse(good, 5, FP, &b, NULL, &err), -EBADMSG);
	assert_string_equal(err.msg, "the file is truncated in its first line");
	assert_int_equal(persist_parse(good, (size_t)n - 1, FP, &b, NULL, &err), -EBADMSG);
	assert_string_equal(err.msg, "the last line has no newline: the file is truncated");
	assert_int_equal(err.line, 5 + OBS_LEARN_N);
	len = (int)(strstr(good, "crc32 = ") - good);
	assert_int_equal(persist_parse(good, (size_t)len, FP, &b, NULL, &err), -EBADMSG);
	assert_string_equal(err.msg, "no crc32 line at the end: the file is truncated");
	assert_int_equal(err.line, 4 + OBS_LEARN_N);
	rm_dir(dir);
}

static void test_foreign(void **state)
{
	char buf[PERSIST_FILE_MAX], dir[64], path[128];
	struct observer_learned a, b;
	struct diag err;
	int n;

	(void)state;
	make_dir(dir, sizeof(dir));
	snprintf(path, sizeof(path), "%s/learned.state", dir);
	random_learned(&a);
	assert_int_equal(persist_save(path, FP_OTHER, &a, &err), 0);
	sentinel(&b);
	assert_int_equal(persist_load(path, FP, &b, NULL, &err), -ESTALE);
	assert_int_equal(err.line, 4);
	assert_string_equal(err.msg, "written for another car or configuration (fingerprint "
				     FP_OTHER ", this configuration's is " FP ")");
	assert_sentinel(&b);
	/* A fingerprint that is a prefix of the other is another one too. */
	n = persist_format(buf, sizeof(buf), "0123", &a);
	assert_int_equal(persist_parse(buf, (size_t)n, FP, &b, NULL, &err), -ESTALE);
	n = persist_format(buf, sizeof(buf), FP, &a);
	assert_int_equal(persist_parse(buf, (size_t)n, "0123", &b, NULL, &err), -ESTALE);
	assert_sentinel(&b);
	rm_dir(dir);
}

static void test_version_and_magic(void **state)
{
	char buf[PERSIST_FILE_MAX];
	struct observer_learned b;
	struct diag err;
	size_t n;

	(void)state;
	sentinel(&b);
	n = body(buf, sizeof(buf), 0, NULL);
	assert_int_equal(persist_parse(buf, n, FP, &b, NULL, &err), 0);
	assert_true(b.value[OBS_LEARN_C_FRONT] == GD_R(0.95));

	sentinel(&b);
	n = body(buf, sizeof(buf), 1, "gripd-learned 2\n");
	assert_int_equal(persist_parse(buf, n, FP, &b, NULL, &err), -EPROTONOSUPPORT);
	assert_int_equal(err.line, 1);
	assert_string_equal(err.msg, "format version 2; this gripd reads version 1");
	/* Another version is recognised whatever follows, even with no checksum. */
	assert_int_equal(persist_parse("gripd-learned 0\nx\n", 18, FP, &b, NULL, &err),
			 -EPROTONOSUPPORT);
	n = body(buf, sizeof(buf), 1, "gripd-learned x\n");
	assert_int_equal(persist_parse(buf, n, FP, &b, NULL, &err), -EBADMSG);
	assert_string_equal(err.msg, "not a gripd state file (expected 'gripd-learned 1')");
	assert_int_equal(persist_parse("[Vehicle]\nMass=1500\n", 20, FP, &b, NULL, &err), -EBADMSG);
	assert_int_equal(err.line, 1);
	assert_string_equal(err.msg, "not a gripd state file (expected 'gripd-learned 1')");
	assert_int_equal(persist_parse("gripd-learned \n", 15, FP, &b, NULL, &err), -EBADMSG);
	assert_int_equal(persist_parse("gripd-learned 1\n", 16, FP, &b, NULL, &err), -EBADMSG);
	assert_sentinel(&b);
}

/* Files with a correct checksum but a wrong content (what a buggy or a
 * foreign writer could leave): each refused with its line. */
static void test_bad_content(void **state)
{
	static const struct {
		int line;
		const char *text;
		int r;
		const char *msg;
	} cases[] = {
		{ 4, "c_front = nan 0.01 10\n", -ERANGE, "c_front: the value is not finite" },
		{ 4, "c_front = inf 0.01 10\n", -ERANGE, "c_front: the value is not finite" },
		{ 4, "c_front = -inf 0.01 10\n", -ERANGE, "c_front: the value is not finite" },
		{ 4, "c_front = 1e999 0.01 10\n", -ERANGE, "c_front: the value is not finite" },
		{ 5, "c_rear = 1 nan 10\n", -ERANGE, "c_rear: the sd nan is not positive and finite" },
		{ 5, "c_rear = 1 0 10\n", -ERANGE, "c_rear: the sd 0 is not positive and finite" },
		{ 5, "c_rear = 1 -0.1 10\n", -ERANGE, "c_rear: the sd -0.1 is not positive and finite" },
		{ 6, "yaw_zero_rps = 0 1 -1\n", -ERANGE,
		  "yaw_zero_rps: the evidence -1 s is negative or not finite" },
		{ 6, "yaw_zero_rps = 0 1 inf\n", -ERANGE,
		  "yaw_zero_rps: the evidence inf s is negative or not finite" },
		{ 4, "c_front = 0.95 0.01\n", -EBADMSG, "c_front: expected three numbers (value sd evidence_s)" },
		{ 4, "c_front = 0.95  0.01 1\n", -EBADMSG, "c_front: expected three numbers (value sd evidence_s)" },
		{ 4, "c_front = 0.95 0.01 1 2\n", -EBADMSG, "c_front: more than three numbers" },
		{ 4, "c_front = 0.95x 0.01 1\n", -EBADMSG, "c_front: expected three numbers (value sd evidence_s)" },
		{ 4, "c_front = 0.95 0.01 1 \n", -EBADMSG, "c_front: more than three numbers" },
		{ 4, "c_front =\t0.95 0.01 1\n", -EBADMSG, "expected 'key = value'" },
		{ 4, "c_front = \t0.95 0.01 1\n", -EBADMSG, "c_front: expected three numbers (value sd evidence_s)" },
		{ 4, "c_front=0.95 0.01 1\n", -EBADMSG, "expected 'key = value'" },
		{ 4, "c_middle = 1 1 1\n", -EBADMSG, "unknown key 'c_middle'" },
		{ 5, "c_front = 1 1 1\n", -EBADMSG, "c_front given twice (first on line 4)" },
		{ 3, "fingerprint = " FP_OTHER "\n", -ESTALE,
		  "written for another car or configuration (fingerprint " FP_OTHER
		  ", this configuration's is " FP ")" },
		{ 3, "# no fingerprint\n", -EBADMSG, "no fingerprint line" },
		{ 11, "# no ay gain\n", -EBADMSG, "no line for ay_gain" },
	};
	char buf[PERSIST_FILE_MAX];
	struct observer_learned b;
	struct diag err;
	size_t i, n;

	(void)state;
	for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		n = body(buf, sizeof(buf), cases[i].line, cases[i].text);
		sentinel(&b);
		memset(&err, 0, sizeof(err));
		if (persist_parse(buf, n, FP, &b, NULL, &err) != cases[i].r ||
		    strcmp(err.msg, cases[i].msg) != 0)
			fail_msg("case %zu (%s): got %d '%s', expected %d '%s'", i, cases[i].text,
				 persist_parse(buf, n, FP, &b, NULL, &err), err.msg, cases[i].r,
				 cases[i].msg);
		/* The line, except for what is missing from the whole file. */
		assert_int_equal(err.line, strncmp(cases[i].msg, "no ", 3) == 0 ? 0u
										 : (unsigned)cases[i].line);
		assert_sentinel(&b);
	}
}

static void test_missing_file(void **state)
{
	char dir[64], path[128];
	struct observer_learned b;
	struct diag err;

	(void)state;
	make_dir(dir, sizeof(dir));
	snprintf(path, sizeof(path), "%s/learned.state", dir);
	sentinel(&b);
	assert_int_equal(persist_load(path, FP, &b, NULL, &err), -ENOENT);
	assert_string_equal(err.msg, "cannot open: No such file or directory");
	assert_sentinel(&b);
	/* A folder where the file should be, and a file too long to be one. */
	assert_int_equal(mkdir(path, 0700), 0);
	assert_int_equal(persist_load(path, FP, &b, NULL, &err), -EISDIR);
	assert_int_equal(rmdir(path), 0);
	{
		static char big[PERSIST_FILE_MAX + 10];

		memset(big, '#', sizeof(big));
		write_file(path, big, sizeof(big));
		assert_int_equal(persist_load(path, FP, &b, NULL, &err), -EFBIG);
	}
	assert_sentinel(&b);
	rm_dir(dir);
}

/* Under qemu-user (the cross builds' tests) fork, setuid and signals are
 * the emulator's, not a kernel's: a child that setuids or is SIGKILLed in
 * the middle of an emulated syscall can hang it.  Those parts are what the
 * native builds test; the cross builds test the rest (ENVIRONMENT
 * GRIPD_UNDER_EMULATOR, tests/CMakeLists.txt). */
static int under_emulator(void)
{
	return getenv("GRIPD_UNDER_EMULATOR") != NULL;
}

/* A save that cannot be made leaves the old file as it was. */
static void test_unwritable(void **state)
{
	char dir[64], path[128], tmp[256];
	struct observer_learned a, b, c;
	struct diag err;

	(void)state;
	make_dir(dir, sizeof(dir));
	snprintf(path, sizeof(path), "%s/learned.state", dir);
	snprintf(tmp, sizeof(tmp), "%s.tmp", path);
	random_learned(&a);
	random_learned(&c);
	assert_int_equal(persist_save(path, FP, &a, &err), 0);

	/* The temporary file cannot be made (a folder is in its way: refused
	 * even to root). */
	assert_int_equal(mkdir(tmp, 0700), 0);
	assert_int_equal(persist_save(path, FP, &c, &err), -EISDIR);
	assert_non_null(strstr(err.msg, "cannot create "));
	assert_int_equal(persist_load(path, FP, &b, NULL, &err), 0);
	assert_learned_equal(&a, &b);
	assert_int_equal(rmdir(tmp), 0);

	/* A read-only folder. Root writes anyway: then a child that has become
	 * nobody tries. */
	assert_int_equal(chmod(dir, 0555), 0);
	if (under_emulator()) {
		printf("# under an emulator: the read-only folder is tested natively\n");
	} else if (geteuid() != 0) {
		assert_int_equal(persist_save(path, FP, &c, &err), -EACCES);
		assert_string_equal(strstr(err.msg, ": Permission denied"), ": Permission denied");
		assert_int_equal(persist_load(path, FP, &b, NULL, &err), 0);
		assert_learned_equal(&a, &b);
	} else {
		pid_t pid = fork();
		int st;

		assert_true(pid >= 0);
		if (pid == 0) {
			if (setgid(65534) < 0 || setuid(65534) < 0)
				_exit(2);
			if (persist_save(path, FP, &c, &err) != -EACCES ||
			    strstr(err.msg, ": Permission denied") == NULL)
				_exit(1);
			if (persist_load(path, FP, &b, NULL, &err) != 0 ||
			    memcmp(&a, &b, sizeof(a)) != 0)
				_exit(1);
			_exit(0);
		}
		assert_int_equal(waitpid(pid, &st, 0), pid);
		assert_true(WIFEXITED(st));
		if (WEXITSTATUS(st) == 2)
			printf("# cannot become nobody: the read-only folder is not tested\n");
		else
			assert_int_equal(WEXITSTATUS(st), 0);
	}
	assert_int_equal(chmod(dir, 0700), 0);

	/* No such folder, a folder under a file, a name too long. */
	snprintf(tmp, sizeof(tmp), "%s/none/learned.state", dir);
	assert_int_equal(persist_save(tmp, FP, &c, &err), -ENOENT);
	snprintf(tmp, sizeof(tmp), "%s/sub/learned.state", path);
	assert_int_equal(persist_save(tmp, FP, &c, &err), -ENOTDIR);
	{
		static char longname[PATH_MAX + 10];

		memset(longname, 'x', sizeof(longname) - 1);
		longname[0] = '/';
		assert_int_equal(persist_save(longname, FP, &c, &err), -ENAMETOOLONG);
	}
	assert_int_equal(persist_load(path, FP, &b, NULL, &err), 0);
	assert_learned_equal(&a, &b);
	rm_dir(dir);
}

/* A writer that replaces the file in place, byte by byte: what the kill
 * test must catch (its twin). */
static void torn_save(const char *path, const char *buf, size_t n)
{
	int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	size_t i;

	if (fd < 0)
		_exit(3);
	for (i = 0; i < n; i++)
		if (write(fd, buf + i, 1) != 1)
			_exit(3);
	close(fd);
}

struct kill_result {
	int absent, old_or_new[2], torn;
};

/* The time one save of this writer takes here and now, ns: the mean of a
 * few (an fsync's cost depends on the disk and on what else runs). */
static uint64_t save_time_ns(const char *path, int atomic, const struct observer_learned *l,
                             const char *text, size_t len)
{
	struct timespec t0, t1;
	int k;

	assert_int_equal(clock_gettime(CLOCK_MONOTONIC, &t0), 0);
	for (k = 0; k < 8; k++) {
		if (atomic)
			assert_int_equal(persist_save(path, FP, l, NULL), 0);
		else
			torn_save(path, text, len);
	}
	assert_int_equal(clock_gettime(CLOCK_MONOTONIC, &t1), 0);
	assert_int_equal(unlink(path), 0);
	return ((uint64_t)(t1.tv_sec - t0.tv_sec) * 1000000000u + (uint64_t)t1.tv_nsec -
	        (uint64_t)t0.tv_nsec) / 8u;
}

/* A child saves A and B in turn, forever; it is killed at a random moment,
 * N times over; after each kill the file must be absent (only before the
 * first save completed), A or B.  The moments are drawn over four saves'
 * time as measured just before (at least 3 ms), so that on a slow or busy
 * disk the kills still land in the first, the second and later saves. */
static struct kill_result kill_during_writes(int n_kills, int atomic)
{
	char dir[64], path[128], text[2][PERSIST_FILE_MAX];
	struct observer_learned ab[2], b;
	struct diag err;
	struct kill_result res = { 0, { 0, 0 }, 0 };
	int len[2], i, k, existed = 0;
	uint64_t window_ns;

	make_dir(dir, sizeof(dir));
	snprintf(path, sizeof(path), "%s/learned.state", dir);
	random_learned(&ab[0]);
	random_learned(&ab[1]);
	for (k = 0; k < 2; k++)
		len[k] = persist_format(text[k], sizeof(text[k]), FP, &ab[k]);
	window_ns = 4u * save_time_ns(path, atomic, &ab[0], text[0], (size_t)len[0]);
	if (window_ns < 3000000u)
		window_ns = 3000000u;
	for (i = 0; i < n_kills; i++) {
		uint64_t d_ns = test_rng_u64(&rng) % window_ns;
		struct timespec ts = { (time_t)(d_ns / 1000000000u), (long)(d_ns % 1000000000u) };
		pid_t pid = fork();
		int st, r;

		assert_true(pid >= 0);
		if (pid == 0) {
			for (k = 0;; k ^= 1) {
				if (atomic) {
					if (persist_save(path, FP, &ab[k], NULL) < 0)
						_exit(3);
				} else {
					torn_save(path, text[k], (size_t)len[k]);
				}
			}
		}
		nanosleep(&ts, NULL);
		assert_int_equal(kill(pid, SIGKILL), 0);
		assert_int_equal(waitpid(pid, &st, 0), pid);
		assert_true(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
		sentinel(&b);
		r = persist_load(path, FP, &b, NULL, &err);
		if (r == -ENOENT && !existed) {
			res.absent++;
		} else if (r == 0 && memcmp(&b, &ab[0], sizeof(b)) == 0) {
			res.old_or_new[0]++;
		} else if (r == 0 && memcmp(&b, &ab[1], sizeof(b)) == 0) {
			res.old_or_new[1]++;
		} else {
			res.torn++;
			if (atomic)
				fail_msg("kill %d: the file is neither absent, A nor B: %d (line %u: %s)", i,
					 r, (unsigned)err.line, err.msg);
		}
		existed = existed || r != -ENOENT;
	}
	rm_dir(dir);
	printf("# %s writer, %d kills over %.1f ms: absent %d, A %d, B %d, torn %d\n",
	       atomic ? "atomic" : "in-place", n_kills, (double)window_ns / 1e6, res.absent,
	       res.old_or_new[0], res.old_or_new[1], res.torn);
	return res;
}

static void test_killed_during_write(void **state)
{
	struct kill_result r;

	(void)state;
	if (under_emulator())
		skip();
	r = kill_during_writes(300, 1);
	assert_int_equal(r.torn, 0);
	/* The kills landed at many moments: both contents were seen. */
	assert_true(r.old_or_new[0] > 0 && r.old_or_new[1] > 0);
}

/* The twin: the same check on a writer that is not atomic must see torn files. */
static void test_killed_during_write_detects_torn_writer(void **state)
{
	struct kill_result r;

	(void)state;
	if (under_emulator())
		skip();
	r = kill_during_writes(100, 0);
	assert_true(r.torn > 0);
}

/* What the observer gives is what a state file takes, and back: a fresh
 * observer's values (the configured ones, with their prior sds) make a file
 * that reads, and the observer refuses a value outside its bounds. */
static void test_observer_round_trip(void **state)
{
	static struct observer o;
	struct vehicle_params veh;
	struct observer_tuning tun;
	struct observer_learned a, b, c;
	char buf[PERSIST_FILE_MAX];
	struct diag err;
	int n;

	(void)state;
	vehicle_params_defaults(&veh);
	observer_tuning_defaults(&tun);
	assert_int_equal(observer_init(&o, &veh, &tun, NULL), 0);
	observer_learned_get(&o, &a);
	n = persist_format(buf, sizeof(buf), FP, &a);
	assert_true(n > 0);
	if (persist_parse(buf, (size_t)n, FP, &b, NULL, &err) != 0)
		fail_msg("a fresh observer's state does not read back: line %u: %s\n%.*s", (unsigned)err.line,
			 err.msg, n, buf);
	assert_learned_equal(&a, &b);
	assert_int_equal(observer_learned_set(&o, &b), 0);
	observer_learned_get(&o, &c);
	assert_learned_equal(&a, &c);
	/* Out of the configured bounds: refused, nothing changed. */
	b.value[OBS_LEARN_C_FRONT] = tun.c_scale_max * GD_R(1.5);
	assert_int_equal(observer_learned_set(&o, &b), -ERANGE);
	b.value[OBS_LEARN_C_FRONT] = tun.c_scale_min * GD_R(0.5);
	assert_int_equal(observer_learned_set(&o, &b), -ERANGE);
	observer_learned_get(&o, &c);
	assert_learned_equal(&a, &c);
}

/* The fingerprint: what gives the learned values their meaning changes it,
 * tuning of the filter does not; float rounding of a parameter does not
 * (the float build gives the same one). */
static void test_fingerprint(void **state)
{
	static struct gripd_config base, c;
	char f0[CONFIG_FINGERPRINT_MAX], f1[CONFIG_FINGERPRINT_MAX];

	(void)state;
	config_defaults(&base);
	base.channels[CONFIG_SENSOR_YAW_RATE].mapped = true;
	snprintf(base.channels[CONFIG_SENSOR_YAW_RATE].message, CONFIG_NAME_MAX, "ESP_DYNAMICS");
	snprintf(base.channels[CONFIG_SENSOR_YAW_RATE].signal, CONFIG_NAME_MAX, "ESP_YAW_RATE");
	config_fingerprint(&base, f0);
	assert_int_equal(strlen(f0), 16);
	assert_int_equal(strspn(f0, "0123456789abcdef"), 16);
	c = base;
	config_fingerprint(&c, f1);
	assert_string_equal(f0, f1);
	/* Not in it: filter tuning, the learning bounds, the state file itself,
	 * the interfaces, the plausible ranges of the inputs. */
	c.tuning.q_sd_per_sqrt_s[OBS_ST_MU] *= GD_R(2.0);
	c.tuning.mu_max = GD_R(1.5);
	c.tuning.c_scale_max = GD_R(2.0);
	c.state_save_interval_us = 1000000;
	snprintf(c.state_file, sizeof(c.state_file), "/x");
	snprintf(c.if_input, sizeof(c.if_input), "can1");
	c.channels[CONFIG_SENSOR_YAW_RATE].max = 1.0;
	config_fingerprint(&c, f1);
	assert_string_equal(f0, f1);
	/* A parameter as the float build holds it. */
	c = base;
	c.vehicle.mass_kg = (gd_real)(float)1523.7;
	base.vehicle.mass_kg = GD_R(1523.7);
	config_fingerprint(&base, f0);
	config_fingerprint(&c, f1);
	assert_string_equal(f0, f1);
	/* In it: every vehicle parameter, the conversions, the ay gain's state. */
	c = base;
	c.vehicle.mass_kg = GD_R(1530.0);
	config_fingerprint(&c, f1);
	assert_string_not_equal(f0, f1);
	c = base;
	c.vehicle.c_front_npr *= GD_R(1.01);
	config_fingerprint(&c, f1);
	assert_string_not_equal(f0, f1);
	c = base;
	c.vehicle.tyre = c.vehicle.tyre == VEHICLE_TYRE_DUGOFF ? VEHICLE_TYRE_ALGEBRAIC
							  : VEHICLE_TYRE_DUGOFF;
	config_fingerprint(&c, f1);
	assert_string_not_equal(f0, f1);
	c = base;
	c.channels[CONFIG_SENSOR_YAW_RATE].invert = !c.channels[CONFIG_SENSOR_YAW_RATE].invert;
	config_fingerprint(&c, f1);
	assert_string_not_equal(f0, f1);
	c = base;
	c.channels[CONFIG_SENSOR_AY].offset = 0.1;
	config_fingerprint(&c, f1);
	assert_string_not_equal(f0, f1);
	c = base;
	snprintf(c.channels[CONFIG_SENSOR_YAW_RATE].signal, CONFIG_NAME_MAX, "YAW_RATE_2");
	config_fingerprint(&c, f1);
	assert_string_not_equal(f0, f1);
	c = base;
	c.tuning.estimate_ay_gain = !c.tuning.estimate_ay_gain;
	config_fingerprint(&c, f1);
	assert_string_not_equal(f0, f1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_crc32),
		cmocka_unit_test(test_names),
		cmocka_unit_test(test_round_trip),
		cmocka_unit_test(test_format_errors),
		cmocka_unit_test(test_corrupt_byte),
		cmocka_unit_test(test_truncated),
		cmocka_unit_test(test_foreign),
		cmocka_unit_test(test_version_and_magic),
		cmocka_unit_test(test_bad_content),
		cmocka_unit_test(test_missing_file),
		cmocka_unit_test(test_unwritable),
		cmocka_unit_test(test_killed_during_write),
		cmocka_unit_test(test_killed_during_write_detects_torn_writer),
		cmocka_unit_test(test_observer_round_trip),
		cmocka_unit_test(test_fingerprint),
	};

	rng.s = test_seed("test_persist", 20261216);
	return cmocka_run_group_tests(tests, NULL, NULL);
}
