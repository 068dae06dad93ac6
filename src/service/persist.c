/* persist: the learned state file — text out and in, CRC-32, written atomically (persist.h). */
#include "gripd/persist.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define ARRAY_SIZE(a) (sizeof(a) / sizeof((a)[0]))

/* Significant digits that read back to the same value. */
#ifdef GRIPD_REAL_FLOAT
#define PERSIST_DIGITS 9
#else
#define PERSIST_DIGITS 17
#endif

#define CRC_KEY "crc32 = "
#define FINGERPRINT_KEY "fingerprint"
#define NUMBER_MAX 64 /* longest number token */
#define STRINGIFY(x) #x
#define XSTRINGIFY(x) STRINGIFY(x)
#define FIRST_LINE PERSIST_MAGIC " " XSTRINGIFY(PERSIST_VERSION)

/* Stable names: a state file of an older gripd must still read. */
static const char *const param_names[] = {
	[OBS_LEARN_C_FRONT] = "c_front",
	[OBS_LEARN_C_REAR] = "c_rear",
	[OBS_LEARN_YAW_ZERO] = "yaw_zero_rps",
	[OBS_LEARN_REAR_SPEED_SCALE] = "rear_speed_scale_per_m",
	[OBS_LEARN_STEER_ZERO] = "steer_zero_rad",
	[OBS_LEARN_UNDERSTEER] = "understeer_rad_per_mps2",
	[OBS_LEARN_AY_ZERO] = "ay_zero_mps2",
	[OBS_LEARN_AY_GAIN] = "ay_gain",
};
_Static_assert(ARRAY_SIZE(param_names) == OBS_LEARN_N,
	       "every learned parameter needs its key in the state file");

/* A parameter's line: key, " = ", three numbers of at most 24 characters
 * (-1.2345678901234567e-308) and their spaces, the newline. */
#define PARAM_LINE_MAX (32 + 3 + 3 * 25 + 1)
#define HEADER_MAX (256 + PERSIST_FINGERPRINT_MAX)
_Static_assert(HEADER_MAX + OBS_LEARN_N * PARAM_LINE_MAX + sizeof(CRC_KEY) + 9 < PERSIST_FILE_MAX,
	       "PERSIST_FILE_MAX too small for a state file");

const char *persist_param_name(enum observer_learned_param p)
{
	return p >= 0 && p < OBS_LEARN_N ? param_names[p] : "(invalid)";
}

uint32_t persist_crc32(uint32_t crc, const void *p, size_t n)
{
	const unsigned char *b = p;
	int k;

	crc = ~crc;
	while (n-- > 0) {
		crc ^= *b++;
		for (k = 0; k < 8; k++)
			crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
	}
	return ~crc;
}

static int __attribute__((format(printf, 4, 5)))
fail(struct diag *err, int r, uint32_t line, const char *fmt, ...)
{
	va_list ap;

	char what[DIAG_MSG_MAX];

	if (err == NULL)
		return r;
	va_start(ap, fmt);
	vsnprintf(what, sizeof(what), fmt, ap);
	va_end(ap);
	diag_set(err, NULL, line, 0, r, "%s", what);
	return r;
}

static bool fingerprint_ok(const char *fp)
{
	size_t n = 0;

	for (; *fp != '\0'; fp++, n++) {
		char c = *fp;

		if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
		      c == '_' || c == '-'))
			return false;
	}
	return n > 0 && n <= PERSIST_FINGERPRINT_MAX;
}

/* --- writing -------------------------------------------------------------------- */

static int append(char *buf, size_t size, size_t *pos, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));

static int append(char *buf, size_t size, size_t *pos, const char *fmt, ...)
{
	va_list ap;
	int k;

	if (*pos >= size)
		return -ENOSPC;
	va_start(ap, fmt);
	k = vsnprintf(buf + *pos, size - *pos, fmt, ap);
	va_end(ap);
	if (k < 0 || (size_t)k >= size - *pos)
		return -ENOSPC;
	*pos += (size_t)k;
	return 0;
}

int persist_format(char *buf, size_t size, const char *fingerprint,
		   const struct observer_learned *l)
{
	size_t pos = 0;
	int p, k;

	if (!fingerprint_ok(fingerprint))
		return -EINVAL;
	k = append(buf, size, &pos,
		   "%s %d\n"
		   "# what gripd learned of the car (docs/daemon.md): key = value sd evidence_s\n"
		   "# written by gripd and checked by its crc32 line: an edited file is refused\n"
		   "%s = %s\n",
		   PERSIST_MAGIC, PERSIST_VERSION, FINGERPRINT_KEY, fingerprint);
	for (p = 0; k == 0 && p < OBS_LEARN_N; p++)
		k = append(buf, size, &pos, "%s = %.*g %.*g %.*g\n", param_names[p],
			   PERSIST_DIGITS, (double)l->value[p], PERSIST_DIGITS, (double)l->sd[p],
			   PERSIST_DIGITS, (double)l->evidence_s[p]);
	if (k == 0)
		k = append(buf, size, &pos, CRC_KEY "%08" PRIx32 "\n", persist_crc32(0, buf, pos));
	if (k < 0)
		return k;
	if (pos > (size_t)INT_MAX)
		return -ENOSPC;
	return (int)pos;
}

/* --- reading -------------------------------------------------------------------- */

/* One line of the text: [p, p + n) without its newline. */
struct line {
	const char *p;
	size_t n;
	uint32_t no;
};

static bool line_is(const struct line *ln, const char *s)
{
	size_t k = strlen(s);

	return ln->n >= k && memcmp(ln->p, s, k) == 0;
}

/* A number token at *pp (ending at a space or the line's end) as gd_real.
 * 0, or -EBADMSG when it is not a number. */
static int parse_number(const char **pp, const char *end, gd_real *ret)
{
	char tok[NUMBER_MAX];
	const char *p = *pp;
	size_t n = 0;
	char *e;
	gd_real v;

	while (p + n < end && p[n] != ' ')
		n++;
	if (n == 0 || n >= sizeof(tok) || isspace((unsigned char)p[0]))
		return -EBADMSG; /* strtod would skip a leading blank */
	memcpy(tok, p, n);
	tok[n] = '\0';
#ifdef GRIPD_REAL_FLOAT
	v = strtof(tok, &e);
#else
	v = strtod(tok, &e);
#endif
	if (e != tok + n)
		return -EBADMSG;
	*ret = v; /* an overflow reads as inf: refused as not finite, not as garbage */
	*pp = p + n;
	return 0;
}

/* "key = value sd evidence_s" of parameter pi. */
static int parse_param(const struct line *ln, size_t key_len, int pi, struct observer_learned *l,
		       struct diag *err)
{
	const char *p = ln->p + key_len + 3, *end = ln->p + ln->n;
	const char *name = param_names[pi];
	gd_real v[3];
	int i;

	for (i = 0; i < 3; i++) {
		if (i > 0) {
			if (p >= end || *p != ' ')
				return fail(err, -EBADMSG, ln->no,
					    "%s: expected three numbers (value sd evidence_s)", name);
			p++;
		}
		if (p >= end || parse_number(&p, end, &v[i]) < 0)
			return fail(err, -EBADMSG, ln->no,
				    "%s: expected three numbers (value sd evidence_s)", name);
	}
	if (p != end)
		return fail(err, -EBADMSG, ln->no, "%s: more than three numbers", name);
	if (!isfinite(v[0]))
		return fail(err, -ERANGE, ln->no, "%s: the value is not finite", name);
	if (!isfinite(v[1]) || !(v[1] > GD_R(0.0)))
		return fail(err, -ERANGE, ln->no, "%s: the sd %g is not positive and finite", name,
			    (double)v[1]);
	if (!isfinite(v[2]) || v[2] < GD_R(0.0))
		return fail(err, -ERANGE, ln->no, "%s: the evidence %g s is negative or not finite",
			    name, (double)v[2]);
	l->value[pi] = v[0];
	l->sd[pi] = v[1];
	l->evidence_s[pi] = v[2];
	return 0;
}

/* Line 1: "gripd-learned <version>". */
static int parse_magic(const struct line *ln, struct diag *err)
{
	size_t k = strlen(PERSIST_MAGIC), i;
	unsigned long v = 0;

	if (!line_is(ln, PERSIST_MAGIC " ") || ln->n == k + 1)
		return fail(err, -EBADMSG, 1, "not a gripd state file (expected '%s %d')",
			    PERSIST_MAGIC, PERSIST_VERSION);
	for (i = k + 1; i < ln->n; i++) {
		if (ln->p[i] < '0' || ln->p[i] > '9' || v > 1000000)
			return fail(err, -EBADMSG, 1, "not a gripd state file (expected '%s %d')",
				    PERSIST_MAGIC, PERSIST_VERSION);
		v = v * 10u + (unsigned long)(ln->p[i] - '0');
	}
	if (v != PERSIST_VERSION)
		return fail(err, -EPROTONOSUPPORT, 1,
			    "format version %lu; this gripd reads version %d", v, PERSIST_VERSION);
	return 0;
}

/* The last line: "crc32 = xxxxxxxx", over everything before it. */
static int check_crc(const char *buf, const struct line *ln, struct diag *err)
{
	uint32_t want = 0, got;
	size_t k = strlen(CRC_KEY), i;

	if (!line_is(ln, "crc32"))
		return fail(err, -EBADMSG, ln->no,
			    "no crc32 line at the end: the file is truncated");
	if (!line_is(ln, CRC_KEY) || ln->n != k + 8)
		return fail(err, -EBADMSG, ln->no, "malformed crc32 line: the file is corrupt");
	for (i = k; i < ln->n; i++) {
		char c = ln->p[i];
		uint32_t d;

		if (c >= '0' && c <= '9')
			d = (uint32_t)(c - '0');
		else if (c >= 'a' && c <= 'f')
			d = (uint32_t)(c - 'a' + 10);
		else
			return fail(err, -EBADMSG, ln->no, "malformed crc32 line: the file is corrupt");
		want = want << 4 | d;
	}
	got = persist_crc32(0, buf, (size_t)(ln->p - buf));
	if (got != want)
		return fail(err, -EBADMSG, ln->no,
			    "checksum mismatch (the file says %08" PRIx32 ", its content is %08" PRIx32
			    "): the file is corrupt", want, got);
	return 0;
}

/* The next line of [*pos, len); false at the end. */
static bool next_line(const char *buf, size_t len, size_t *pos, uint32_t *no, struct line *ret)
{
	const char *nl;

	if (*pos >= len)
		return false;
	nl = memchr(buf + *pos, '\n', len - *pos);
	ret->p = buf + *pos;
	ret->n = nl != NULL ? (size_t)(nl - ret->p) : len - *pos;
	ret->no = ++*no;
	*pos += ret->n + (nl != NULL ? 1u : 0u);
	return true;
}

int persist_parse(const char *buf, size_t len, const char *fingerprint,
		  struct observer_learned *ret_l, uint32_t ret_line[OBS_LEARN_N],
		  struct diag *err)
{
	struct observer_learned l;
	uint32_t seen[OBS_LEARN_N] = { 0 }, fp_line = 0, no = 0, n_lines = 0;
	struct line ln, last = { NULL, 0, 0 };
	size_t pos = 0, body_end;
	int r, p;

	if (err != NULL)
		memset(err, 0, sizeof(*err));
	memset(&l, 0, sizeof(l));
	if (len == 0)
		return fail(err, -EBADMSG, 0, "empty file");

	/* Line 1, the format and version, before anything else: another version
	 * may have another layout. */
	next_line(buf, len, &pos, &no, &ln);
	if (pos == len && buf[len - 1] != '\n' && ln.n < strlen(FIRST_LINE) &&
	    memcmp(ln.p, FIRST_LINE, ln.n) == 0)
		return fail(err, -EBADMSG, 1, "the file is truncated in its first line");
	r = parse_magic(&ln, err);
	if (r < 0)
		return r;

	/* The checksum line, and that the file ends with it. */
	if (buf[len - 1] != '\n') {
		for (pos = 0, no = 0; next_line(buf, len, &pos, &no, &ln);)
			;
		return fail(err, -EBADMSG, no, "the last line has no newline: the file is truncated");
	}
	for (pos = 0, no = 0; next_line(buf, len, &pos, &no, &ln);) {
		last = ln;
		n_lines++;
	}
	if (n_lines < 2)
		return fail(err, -EBADMSG, 2, "no crc32 line at the end: the file is truncated");
	r = check_crc(buf, &last, err);
	if (r < 0)
		return r;
	body_end = (size_t)(last.p - buf);

	/* The body: the fingerprint and one line per parameter. */
	pos = 0;
	no = 0;
	next_line(buf, body_end, &pos, &no, &ln); /* the magic */
	while (next_line(buf, body_end, &pos, &no, &ln)) {
		size_t k;

		if (ln.n == 0 || ln.p[0] == '#')
			continue;
		for (k = 0; k < ln.n && ln.p[k] != ' '; k++)
			;
		if (k == 0 || ln.n < k + 3 || memcmp(ln.p + k, " = ", 3) != 0)
			return fail(err, -EBADMSG, ln.no, "expected 'key = value'");
		if (k == strlen(FINGERPRINT_KEY) && memcmp(ln.p, FINGERPRINT_KEY, k) == 0) {
			const char *v = ln.p + k + 3;
			size_t vn = ln.n - k - 3;

			if (fp_line != 0)
				return fail(err, -EBADMSG, ln.no, "fingerprint given twice (first on line %u)",
					    fp_line);
			fp_line = ln.no;
			if (vn != strlen(fingerprint) || memcmp(v, fingerprint, vn) != 0)
				return fail(err, -ESTALE, ln.no,
					    "written for another car or configuration (fingerprint %.*s, "
					    "this configuration's is %s)",
					    (int)(vn < PERSIST_FINGERPRINT_MAX ? vn : PERSIST_FINGERPRINT_MAX),
					    v, fingerprint);
			continue;
		}
		for (p = 0; p < OBS_LEARN_N; p++)
			if (strlen(param_names[p]) == k && memcmp(ln.p, param_names[p], k) == 0)
				break;
		if (p == OBS_LEARN_N)
			return fail(err, -EBADMSG, ln.no, "unknown key '%.*s'", (int)(k < 40 ? k : 40),
				    ln.p);
		if (seen[p] != 0)
			return fail(err, -EBADMSG, ln.no, "%s given twice (first on line %u)",
				    param_names[p], seen[p]);
		seen[p] = ln.no;
		r = parse_param(&ln, k, p, &l, err);
		if (r < 0)
			return r;
	}
	if (fp_line == 0)
		return fail(err, -EBADMSG, 0, "no fingerprint line");
	for (p = 0; p < OBS_LEARN_N; p++)
		if (seen[p] == 0)
			return fail(err, -EBADMSG, 0, "no line for %s", param_names[p]);
	*ret_l = l;
	if (ret_line != NULL)
		memcpy(ret_line, seen, sizeof(seen));
	return 0;
}

int persist_load(const char *path, const char *fingerprint, struct observer_learned *ret_l,
		 uint32_t ret_line[OBS_LEARN_N], struct diag *err)
{
	char buf[PERSIST_FILE_MAX + 1];
	size_t len = 0;
	int fd, r;

	if (err != NULL)
		memset(err, 0, sizeof(*err));
	fd = open(path, O_RDONLY | O_CLOEXEC);
	if (fd < 0) {
		r = -errno;
		return fail(err, r, 0, "cannot open: %s", strerror(-r));
	}
	for (;;) {
		ssize_t k = read(fd, buf + len, sizeof(buf) - len);

		if (k < 0 && errno == EINTR)
			continue;
		if (k < 0) {
			r = -errno;
			close(fd);
			return fail(err, r, 0, "cannot read: %s", strerror(-r));
		}
		if (k == 0)
			break;
		len += (size_t)k;
		if (len == sizeof(buf)) {
			close(fd);
			return fail(err, -EFBIG, 0, "longer than %d bytes: not a gripd state file",
				    PERSIST_FILE_MAX);
		}
	}
	close(fd);
	return persist_parse(buf, len, fingerprint, ret_l, ret_line, err);
}

/* --- atomic save ----------------------------------------------------------------- */

static int write_all(int fd, const char *p, size_t n)
{
	while (n > 0) {
		ssize_t k = write(fd, p, n);

		if (k < 0 && errno == EINTR)
			continue;
		if (k < 0)
			return -errno;
		if (k == 0)
			return -EIO;
		p += k;
		n -= (size_t)k;
	}
	return 0;
}

/* fsync of the folder that holds path, so that the rename is on disk. */
static int sync_folder(const char *path)
{
	char dir[PATH_MAX];
	const char *slash = strrchr(path, '/');
	int fd, r = 0;

	if (slash == NULL)
		snprintf(dir, sizeof(dir), ".");
	else if (slash == path)
		snprintf(dir, sizeof(dir), "/");
	else
		snprintf(dir, sizeof(dir), "%.*s", (int)(slash - path), path);
	fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd < 0)
		return -errno;
	if (fsync(fd) < 0 && errno != EINVAL) /* EINVAL: the file system cannot sync folders */
		r = -errno;
	close(fd);
	return r;
}

int persist_save(const char *path, const char *fingerprint, const struct observer_learned *l,
		 struct diag *err)
{
	char buf[PERSIST_FILE_MAX];
	char tmp[PATH_MAX];
	int n, fd, r;

	if (err != NULL)
		memset(err, 0, sizeof(*err));
	n = persist_format(buf, sizeof(buf), fingerprint, l);
	if (n < 0)
		return fail(err, n, 0, "cannot format the state: %s", strerror(-n));
	r = snprintf(tmp, sizeof(tmp), "%s.tmp", path);
	if (r < 0 || (size_t)r >= sizeof(tmp))
		return fail(err, -ENAMETOOLONG, 0, "the file name is too long");

	fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
	if (fd < 0) {
		r = -errno;
		return fail(err, r, 0, "cannot create %s: %s", tmp, strerror(-r));
	}
	r = write_all(fd, buf, (size_t)n);
	if (r < 0) {
		close(fd);
		unlink(tmp);
		return fail(err, r, 0, "writing %s: %s", tmp, strerror(-r));
	}
	if (fsync(fd) < 0) {
		r = -errno;
		close(fd);
		unlink(tmp);
		return fail(err, r, 0, "fsync of %s: %s", tmp, strerror(-r));
	}
	if (close(fd) < 0) {
		r = -errno;
		unlink(tmp);
		return fail(err, r, 0, "closing %s: %s", tmp, strerror(-r));
	}
	if (rename(tmp, path) < 0) {
		r = -errno;
		unlink(tmp);
		return fail(err, r, 0, "renaming %s over it: %s", tmp, strerror(-r));
	}
	r = sync_folder(path);
	if (r < 0)
		return fail(err, r, 0, "written, but the fsync of its folder failed: %s", strerror(-r));
	return 0;
}
