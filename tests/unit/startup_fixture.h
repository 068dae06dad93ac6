/* Start-up fixture for the DBC-in-use, unit and output-layout tests: gripd-sim.conf
 * and gripd.dbc from the tree, each edited by exact text replacements, through
 * config_load_buffer, dbc_parse_buffer and service_init. Include once per test. */
#ifndef GRIPD_TEST_STARTUP_FIXTURE_H
#define GRIPD_TEST_STARTUP_FIXTURE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/dbcuse.h"
#include "gripd/ini.h"
#include "gripd/service.h"

/* One replacement: from must occur exactly once in the text. */
struct edit {
	const char *from, *to;
};

#define FIX_TEXT_MAX (128u * 1024u)

static char fix_dir[512];
static char fix_dbc[FIX_TEXT_MAX], fix_conf[FIX_TEXT_MAX];
static char fix_in_text[FIX_TEXT_MAX], fix_out_text[FIX_TEXT_MAX], fix_conf_text[FIX_TEXT_MAX];
static struct dbc fix_in, fix_out;
static struct gripd_config fix_cfg;
static struct service fix_svc;
static struct diag fix_err;

static void fix_read(const char *rel, char *dst)
{
	char path[700];
	FILE *fp;
	size_t n;

	snprintf(path, sizeof(path), "%s/%s", fix_dir, rel);
	fp = fopen(path, "rb");
	if (!fp)
		fail_msg("cannot open %s", path);
	n = fread(dst, 1, FIX_TEXT_MAX - 1, fp);
	fclose(fp);
	assert_true(n < FIX_TEXT_MAX - 1);
	dst[n] = '\0';
}

/* The source tree from this file's path, and the two texts. */
static int fix_setup(void **state)
{
	const char *slash = strrchr(__FILE__, '/');

	(void)state;
	if (!slash)
		return -1;
	snprintf(fix_dir, sizeof(fix_dir), "%.*s/../..", (int)(slash - __FILE__), __FILE__);
	fix_read("dbc/gripd.dbc", fix_dbc);
	fix_read("conf/gripd-sim.conf", fix_conf);
	return 0;
}

/* dst = src with each edit applied in turn (NULL or { NULL } ends the list). */
static void fix_apply(char *dst, const char *src, const struct edit *edits)
{
	snprintf(dst, FIX_TEXT_MAX, "%s", src);
	for (; edits && edits->from; edits++) {
		char *at = strstr(dst, edits->from);
		size_t nf = strlen(edits->from), nt = strlen(edits->to), rest;

		if (!at || strstr(at + 1, edits->from))
			fail_msg("the text to replace is not there exactly once: '%s'", edits->from);
		rest = strlen(at + nf);
		assert_true(strlen(dst) - nf + nt < FIX_TEXT_MAX);
		memmove(at + nt, at + nf, rest + 1);
		memcpy(at, edits->to, nt);
	}
}

/* Parse the edited input and output DBC (named in.dbc and out.dbc) and the
 * edited configuration, then service_init: its return value. A DBC or
 * configuration that does not parse fails the test. */
static int fix_start(const struct edit *in_edits, const struct edit *out_edits,
		     const struct edit *conf_edits)
{
	struct config_override ov = { .dbc_input = "in.dbc", .dbc_output = "out.dbc" };
	struct diag de;
	char conf_dir[600];

	fix_apply(fix_in_text, fix_dbc, in_edits);
	fix_apply(fix_out_text, fix_dbc, out_edits);
	fix_apply(fix_conf_text, fix_conf, conf_edits);
	if (dbc_parse_buffer(&fix_in, fix_in_text, strlen(fix_in_text), "in.dbc", &de) < 0 ||
	    dbc_parse_buffer(&fix_out, fix_out_text, strlen(fix_out_text), "out.dbc", &de) < 0) {
		char msg[512];

		diag_format(&de, msg, sizeof(msg));
		fail_msg("DBC: %s", msg);
	}
	snprintf(conf_dir, sizeof(conf_dir), "%s/conf", fix_dir);
	memset(&fix_err, 0, sizeof(fix_err));
	if (config_load_buffer(&fix_cfg, "gripd.conf", conf_dir, fix_conf_text, strlen(fix_conf_text),
			       &ov, &fix_err) < 0)
		fail_msg("configuration: %s:%u: %s", fix_err.file, (unsigned)fix_err.line, fix_err.msg);
	memset(&fix_err, 0, sizeof(fix_err));
	return service_init(&fix_svc, &fix_cfg, &fix_in, &fix_out, &fix_err);
}

/* service_init must succeed. */
static void fix_expect_ok(const struct edit *in_edits, const struct edit *out_edits,
			  const struct edit *conf_edits)
{
	int k = fix_start(in_edits, out_edits, conf_edits);

	if (k < 0)
		fail_msg("service_init refused: %s:%u:%u: %s", fix_err.file, (unsigned)fix_err.line, fix_err.column,
			 fix_err.msg);
}

/* service_init must fail at file:line (line and column checked when not 0):
 * -EINVAL at the configuration (gripd.conf), -EBADMSG at a DBC (in.dbc,
 * out.dbc);
 * its message holding every one of the NULL-terminated needles. */
static void fix_expect_error(const struct edit *in_edits, const struct edit *out_edits,
			     const struct edit *conf_edits, const char *file, unsigned line,
			     unsigned column, const char *const *needles)
{
	int k = fix_start(in_edits, out_edits, conf_edits);

	print_message("  -> %s:%u:%u: %s\n", fix_err.file, (unsigned)fix_err.line, fix_err.column, fix_err.msg);
	assert_int_equal(k, strcmp(file, "gripd.conf") == 0 ? -EINVAL : -EBADMSG);
	assert_string_equal(fix_err.file, file);
	assert_true(fix_err.line > 0);
	if (line)
		assert_int_equal(fix_err.line, line);
	if (column)
		assert_int_equal(fix_err.column, column);
	for (; needles && *needles; needles++)
		if (!strstr(fix_err.msg, *needles))
			fail_msg("the message lacks '%s'", *needles);
}

/* The 1-based line of the first line of text holding needle. */
static __attribute__((unused)) unsigned fix_line_of(const char *text, const char *needle)
{
	const char *at = strstr(text, needle), *p;
	unsigned line = 1;

	if (!at)
		fail_msg("'%s' is not in the text", needle);
	for (p = text; p < at; p++)
		line += *p == '\n';
	return line;
}

/* The 1-based column of needle on its line. */
static __attribute__((unused)) unsigned fix_column_of(const char *text, const char *needle)
{
	const char *at = strstr(text, needle), *p = at;

	if (!at)
		fail_msg("'%s' is not in the text", needle);
	while (p > text && p[-1] != '\n')
		p--;
	return (unsigned)(at - p) + 1;
}

#endif
