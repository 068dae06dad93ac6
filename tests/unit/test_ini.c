/* Tests of the INI reader: syntax, every error with its line and column, typed getters, unknown keys. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "gripd/ini.h"

#define N_ENTRIES 16
#define N_SECTIONS 8

/* The diagnostic as a user reads it: "file:line:column: message". */
static const char *text_of(const struct diag *d)
{
	static char buf[DIAG_FILE_MAX + DIAG_MSG_MAX + 48];

	diag_format(d, buf, sizeof(buf));
	return buf;
}

struct fixture {
	struct ini ini;
	struct ini_entry entries[N_ENTRIES];
	struct ini_section sections[N_SECTIONS];
	struct diag err;
};

/* The entry of that key, found without a lookup (which would mark it used). */
static const struct ini_entry *entry_of(const struct fixture *f, const char *key)
{
	for (size_t i = 0; i < f->ini.n_entries; i++)
		if (strcmp(f->entries[i].key, key) == 0)
			return &f->entries[i];
	return NULL;
}

static struct fixture *fx_new(void)
{
	struct fixture *f = calloc(1, sizeof(*f));

	assert_non_null(f);
	ini_init(&f->ini, f->entries, N_ENTRIES, f->sections, N_SECTIONS);
	return f;
}

static int parse(struct fixture *f, const char *text)
{
	return ini_parse_buffer(&f->ini, "t.ini", text, strlen(text), &f->err);
}

static void test_syntax(void **state)
{
	static const char text[] = "\xEF\xBB\xBF# comment\r\n"
				   "; another\n"
				   "\n"
				   "  [ Can ]  \r\n"
				   "interface = vcan0\r\n"
				   "\tdbc=a.dbc\n"
				   "quoted = \"  two words  \"\n"
				   "single='x # not a comment'\n"
				   "empty =\n"
				   "inline = 1 # kept\n"
				   "[vehicle.golf7]\n"
				   "mass_kg = 1500";
	struct fixture *f = fx_new();
	const struct ini_entry *e;

	(void)state;
	assert_int_equal(parse(f, text), 0);
	assert_int_equal(f->ini.n_entries, 7);
	assert_int_equal(f->ini.n_sections, 2);
	assert_string_equal(f->sections[0].name, "Can");
	assert_int_equal(f->sections[0].line, 4);
	assert_string_equal(f->sections[1].name, "vehicle.golf7");
	assert_int_equal(f->sections[1].line, 11);

	e = &f->entries[0];
	assert_string_equal(e->section, "Can");
	assert_string_equal(e->key, "interface");
	assert_string_equal(e->value, "vcan0");
	assert_int_equal(e->line, 5);
	assert_int_equal(e->column, 13);
	assert_string_equal(f->ini.files[e->file], "t.ini");

	assert_string_equal(f->entries[1].key, "dbc");
	assert_string_equal(f->entries[1].value, "a.dbc");
	assert_int_equal(f->entries[1].column, 6);
	assert_string_equal(f->entries[2].value, "  two words  ");
	assert_string_equal(f->entries[3].value, "x # not a comment");
	assert_string_equal(f->entries[4].value, "");
	assert_string_equal(f->entries[5].value, "1 # kept");
	assert_string_equal(f->entries[6].section, "vehicle.golf7");
	assert_string_equal(f->entries[6].value, "1500");
	assert_int_equal(f->entries[6].line, 12);
	free(f);
}

struct bad_case {
	const char *text;
	int ret;
	uint32_t line, column;
	const char *what; /* substring of the message */
};

static void test_errors(void **state)
{
	static const struct bad_case cases[] = {
		{ "[a]\nx=1\n[unterminated\n", -EINVAL, 3, 14, "expected ']'" },
		{ "[ ]\n", -EINVAL, 1, 3, "expected a section name" },
		{ "[a] junk\n", -EINVAL, 1, 5, "expected end of line after ']'" },
		{ "[a]\n  just words\n", -EINVAL, 2, 8, "expected '=' after key 'just'" },
		{ "[a]\nnoequals\n", -EINVAL, 2, 9, "expected '=' after key 'noequals'" },
		{ "[a]\n = 3\n", -EINVAL, 2, 2, "expected a key before '='" },
		{ "[a]\n$x = 3\n", -EINVAL, 2, 1, "expected a key" },
		{ "x = 1\n", -EINVAL, 1, 1, "expected a [section] header" },
		{ "[a]\nx = \"open\n", -EINVAL, 2, 10, "expected a closing \"" },
		{ "[a]\nx = 'a' b\n", -EINVAL, 2, 8, "expected end of line after the closing quote" },
		{ "[a]\n[b c\x01]\n", -EINVAL, 2, 5, "byte 0x01" },
	};
	size_t i;

	(void)state;
	for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		struct fixture *f = fx_new();
		int r = parse(f, cases[i].text);

		print_message("case %zu: %s\n", i, text_of(&f->err));
		assert_int_equal(r, cases[i].ret);
		assert_string_equal(f->err.file, "t.ini");
		assert_int_equal(f->err.line, cases[i].line);
		assert_int_equal(f->err.column, cases[i].column);
		assert_int_equal(f->err.code, r);
		assert_non_null(strstr(f->err.msg, cases[i].what));
		assert_true(strncmp(f->err.msg, "t.ini", 5) != 0); /* the position is apart */
		free(f);
	}
}

static void test_nul_byte(void **state)
{
	static const char text[] = "[a]\nx = a\0b\n";
	struct fixture *f = fx_new();

	(void)state;
	assert_int_equal(ini_parse_buffer(&f->ini, "t.ini", text, sizeof(text) - 1, &f->err), -EINVAL);
	assert_int_equal(f->err.line, 2);
	assert_int_equal(f->err.column, 6);
	assert_string_equal(text_of(&f->err), "t.ini:2:6: unexpected NUL byte");
	free(f);
}

static void test_too_long(void **state)
{
	static char text[4 * INI_LINE_MAX];
	struct fixture *f = fx_new();
	size_t n;

	(void)state;
	/* A line of exactly INI_LINE_MAX bytes (plus CR) is fine ... */
	n = (size_t)snprintf(text, sizeof(text), "[a]\n#");
	memset(text + n, 'c', INI_LINE_MAX - 1);
	memcpy(text + n + INI_LINE_MAX - 1, "\r\n[b]\nk = ", 10);
	n += INI_LINE_MAX - 1 + 10;
	/* ... a value one byte over the limit is not. */
	memset(text + n, 'v', INI_VALUE_MAX);
	text[n + INI_VALUE_MAX] = '\0';
	assert_int_equal(parse(f, text), -ENAMETOOLONG);
	assert_int_equal(f->err.line, 4);
	assert_int_equal(f->err.column, 5);
	assert_non_null(strstr(text_of(&f->err), "value longer than"));
	free(f);

	f = fx_new();
	memset(text, 'x', INI_LINE_MAX + 1);
	text[INI_LINE_MAX + 1] = '\0';
	assert_int_equal(parse(f, text), -ENAMETOOLONG);
	assert_int_equal(f->err.line, 1);
	assert_int_equal(f->err.column, INI_LINE_MAX + 1);
	free(f);

	f = fx_new();
	n = (size_t)snprintf(text, sizeof(text), "[a]\n");
	memset(text + n, 'k', INI_NAME_MAX);
	strcpy(text + n + INI_NAME_MAX, " = 1\n");
	assert_int_equal(parse(f, text), -ENAMETOOLONG);
	assert_int_equal(f->err.line, 2);
	assert_int_equal(f->err.column, 1);
	assert_non_null(strstr(text_of(&f->err), "key longer than"));
	free(f);
}

static void test_table_full(void **state)
{
	char text[64 * N_ENTRIES];
	struct fixture *f = fx_new();
	size_t n = 0;
	int i;

	(void)state;
	n += (size_t)snprintf(text + n, sizeof(text) - n, "[s]\n");
	for (i = 0; i <= N_ENTRIES; i++)
		n += (size_t)snprintf(text + n, sizeof(text) - n, "k%d = %d\n", i, i);
	assert_int_equal(parse(f, text), -ENOSPC);
	assert_int_equal(f->err.line, N_ENTRIES + 2);
	assert_int_equal(f->err.column, 1);
	assert_non_null(strstr(text_of(&f->err), "more than 16 entries"));
	assert_int_equal(f->ini.n_entries, N_ENTRIES);
	free(f);

	f = fx_new();
	n = 0;
	for (i = 0; i <= N_SECTIONS; i++)
		n += (size_t)snprintf(text + n, sizeof(text) - n, "[s%d]\n", i);
	assert_int_equal(parse(f, text), -ENOSPC);
	assert_int_equal(f->err.line, N_SECTIONS + 1);
	free(f);
}

static void test_file(void **state)
{
	char path[] = "/tmp/gripd_test_ini_XXXXXX";
	char longline[INI_LINE_MAX + 64];
	struct fixture *f = fx_new();
	FILE *fp;
	int fd;

	(void)state;
	fd = mkstemp(path);
	assert_true(fd >= 0);
	fp = fdopen(fd, "w");
	assert_non_null(fp);
	fputs("[can]\r\ninterface = can0\r\n\r\n[x]\nk = v", fp); /* no final newline */
	fclose(fp);
	assert_int_equal(ini_parse_file(&f->ini, path, &f->err), 0);
	assert_int_equal(f->ini.n_entries, 2);
	assert_string_equal(f->entries[0].value, "can0");
	assert_string_equal(f->entries[1].value, "v");
	assert_int_equal(f->entries[1].line, 5);
	assert_string_equal(f->ini.files[f->entries[1].file], path);

	/* A line far longer than the reader's buffer: an error, no overflow. */
	fp = fopen(path, "w");
	assert_non_null(fp);
	memset(longline, 'z', sizeof(longline) - 1);
	longline[sizeof(longline) - 1] = '\0';
	fprintf(fp, "[a]\nk = 1\n%s%s\nnext = 2\n", longline, longline);
	fclose(fp);
	assert_int_equal(ini_parse_file(&f->ini, path, &f->err), -ENAMETOOLONG);
	assert_int_equal(f->err.line, 3);
	assert_int_equal(f->err.column, INI_LINE_MAX + 1);
	assert_string_equal(f->err.file, path);
	unlink(path);

	assert_int_equal(ini_parse_file(&f->ini, path, &f->err), -ENOENT);
	assert_non_null(strstr(text_of(&f->err), "cannot open"));
	free(f);
}

static void test_getters(void **state)
{
	static const char text[] = "[v]\n"
				   "mass = 1500.5\n"
				   "neg = -3e-2\n"
				   "bad = 12kg\n"
				   "inf = inf\n"
				   "count = -42\n"
				   "countbad = 4.2\n"
				   "id = 0x1FF\n"
				   "iddec = 511\n"
				   "idneg = -1\n"
				   "idhex_bad = 0x\n"
				   "on = Yes\n"
				   "off = off\n"
				   "maybe = perhaps\n";
	struct fixture *f = fx_new();
	double d = 7.0;
	unsigned long u = 7;
	bool b = false;
	const char *s = NULL;

	(void)state;
	assert_int_equal(parse(f, text), 0);

	assert_int_equal(ini_get_double(&f->ini, "v", "mass", 0.0, 5000.0, &d, &f->err), 0);
	assert_true(d == 1500.5);
	assert_int_equal(ini_get_double(&f->ini, "v", "neg", -1.0, 1.0, &d, &f->err), 0);
	assert_true(d == -3e-2);
	d = 7.0;
	assert_int_equal(ini_get_double(&f->ini, "v", "mass", 0.0, 1000.0, &d, &f->err), -ERANGE);
	assert_int_equal(f->err.code, -ERANGE);
	assert_true(d == 7.0);
	assert_int_equal(f->err.line, 2);
	assert_string_equal(text_of(&f->err), "t.ini:2: key 'mass' in [v]: 1500.5 is outside the range 0..1000");
	assert_int_equal(ini_get_double(&f->ini, "v", "bad", 0.0, 1e9, &d, &f->err), -EINVAL);
	assert_string_equal(text_of(&f->err), "t.ini:4: key 'bad' in [v]: expected a finite decimal number, got '12kg'");
	assert_int_equal(ini_get_double(&f->ini, "v", "inf", -1e300, 1e300, &d, &f->err), -EINVAL);
	assert_int_equal(f->err.line, 5);
	assert_true(d == 7.0);

	assert_int_equal(ini_get_uint(&f->ini, "v", "id", 0, 0x7FF, &u, &f->err), 0);
	assert_int_equal(u, 0x1FF);
	assert_int_equal(ini_get_uint(&f->ini, "v", "iddec", 0, 0x7FF, &u, &f->err), 0);
	assert_int_equal(u, 511);
	u = 7;
	assert_int_equal(ini_get_uint(&f->ini, "v", "id", 0, 0xFF, &u, &f->err), -ERANGE);
	assert_non_null(strstr(text_of(&f->err), "outside the range 0..255 (0x0..0xFF)"));
	assert_int_equal(ini_get_uint(&f->ini, "v", "idneg", 0, 0x7FF, &u, &f->err), -EINVAL);
	assert_int_equal(f->err.line, 10);
	assert_int_equal(ini_get_uint(&f->ini, "v", "idhex_bad", 0, 0x7FF, &u, &f->err), -EINVAL);
	assert_int_equal(f->err.line, 11);
	assert_int_equal(u, 7);

	assert_int_equal(ini_get_bool(&f->ini, "v", "on", &b, &f->err), 0);
	assert_true(b);
	assert_int_equal(ini_get_bool(&f->ini, "v", "off", &b, &f->err), 0);
	assert_false(b);
	b = true;
	assert_int_equal(ini_get_bool(&f->ini, "v", "maybe", &b, &f->err), -EINVAL);
	assert_int_equal(f->err.line, 14);
	assert_true(b);

	assert_int_equal(ini_get_str(&f->ini, "v", "mass", &s, &f->err), 0);
	assert_string_equal(s, "1500.5");

	/* Missing key in an existing section, and a missing section. */
	d = 3.0;
	assert_int_equal(ini_get_double(&f->ini, "v", "nope", 0.0, 1.0, &d, &f->err), -ENOENT);
	assert_int_equal(f->err.code, -ENOENT);
	assert_true(d == 3.0);
	assert_string_equal(text_of(&f->err), "t.ini:1: [v]: missing key 'nope'");
	assert_int_equal(ini_get_str(&f->ini, "w", "k", &s, &f->err), -ENOENT);
	assert_string_equal(text_of(&f->err), "t.ini: missing section [w] (looking for key 'k')");
	free(f);
}

static void test_unused_and_repeats(void **state)
{
	static const char a[] = "[can]\ninterface = can0\ndbc = a.dbc\ndbc = b.dbc\n"
				"[vehicle]\nmass = 1500\nwheelbase = 2.6\n";
	static const char b[] = "[vehicle]\nmass = 1600\nwheelbsae = 2.7\n[extra]\nk = 1\n";
	struct fixture *f = fx_new();
	const struct ini_entry *e;
	const struct ini_section *s;
	double d = 0.0;
	int n = 0;

	(void)state;
	assert_int_equal(ini_parse_buffer(&f->ini, "base.ini", a, strlen(a), &f->err), 0);
	assert_int_equal(ini_parse_buffer(&f->ini, "dropin.ini", b, strlen(b), &f->err), 0);

	/* The last assignment wins, across files. */
	assert_int_equal(ini_get_double(&f->ini, "vehicle", "mass", 0.0, 5000.0, &d, &f->err), 0);
	assert_true(d == 1600.0);
	e = ini_get(&f->ini, "vehicle", "mass");
	assert_string_equal(f->ini.files[e->file], "dropin.ini");
	assert_int_equal(e->line, 2);

	e = ini_get(&f->ini, "can", "dbc");
	assert_string_equal(e->value, "b.dbc");
	assert_non_null(ini_get(&f->ini, "can", "interface"));
	assert_non_null(ini_get(&f->ini, "vehicle", "wheelbase"));

	/* The typo in the drop-in is the first unused entry. */
	e = entry_of(f, "wheelbsae");
	assert_non_null(e);
	assert_int_equal(ini_check_unused(&f->ini, &f->err), -EINVAL);
	assert_string_equal(text_of(&f->err), "dropin.ini:3: unknown key 'wheelbsae' in [vehicle]");
	assert_int_equal(f->err.line, 3);
	assert_int_equal(ini_entry_error(&f->ini, e, &f->err, "did you mean '%s'?", "wheelbase"), -EINVAL);
	assert_string_equal(text_of(&f->err), "dropin.ini:3: key 'wheelbsae' in [vehicle]: did you mean 'wheelbase'?");

	ini_get(&f->ini, "vehicle", "wheelbsae");
	assert_int_equal(ini_check_unused(&f->ini, &f->err), -EINVAL);
	assert_string_equal(text_of(&f->err), "dropin.ini:5: unknown key 'k' in [extra]");
	ini_get(&f->ini, "extra", "k");
	assert_int_equal(ini_check_unused(&f->ini, &f->err), 0);

	n = 0;
	for (s = ini_section_next(&f->ini, NULL); s; s = ini_section_next(&f->ini, s))
		n++;
	assert_int_equal(n, 4);
	free(f);
}

/* Random mutations of a valid file (run under ASan in the sanitize build):
 * each parses, or fails with a line and column that lie in the text. */
static void test_mutations(void **state)
{
	static const char base[] = "# gripd\n[can]\ninterface = can0\r\ndbc = \"a b.dbc\"\n"
				   "; x\n[vehicle.golf7]\nmass_kg = 1500\nname='x'\n";
	static const char alphabet[] = "[]=#;\"' \t\r\nab_.-09\x01\x00\xff";
	unsigned seed = (unsigned)time(NULL) ^ 0x9e3779b9u;
	unsigned ok = 0, bad = 0;
	int iter;

	(void)state;
	print_message("seed %u\n", seed);
	srand(seed);
	for (iter = 0; iter < 50000; iter++) {
		char text[sizeof(base) + 8];
		size_t n = sizeof(base) - 1, k, lines = 1;
		struct fixture *f = fx_new();
		int e, edits = 1 + rand() % 3, r;

		memcpy(text, base, n);
		for (e = 0; e < edits; e++) {
			size_t at = (size_t)rand() % (n + 1);
			char c = alphabet[rand() % (int)(sizeof(alphabet) - 1)];
			int op = rand() % 3;

			if (op == 0 && at < n) {
				text[at] = c;
			} else if (op == 1 && n + 1 < sizeof(text)) {
				memmove(text + at + 1, text + at, n - at);
				text[at] = c;
				n++;
			} else if (at < n) {
				memmove(text + at, text + at + 1, n - at - 1);
				n--;
			}
		}
		for (k = 0; k < n; k++)
			lines += text[k] == '\n';
		r = ini_parse_buffer(&f->ini, "m.ini", text, n, &f->err);
		if (r == 0) {
			ok++;
			for (k = 0; k < f->ini.n_entries; k++)
				assert_true(f->entries[k].line >= 1 && f->entries[k].line <= lines);
		} else {
			bad++;
			if (r != -EINVAL || f->err.line < 1 || f->err.line > lines || f->err.column < 1 ||
			    f->err.column > INI_LINE_MAX + 1 || strncmp(text_of(&f->err), "m.ini:", 6) != 0)
				fail_msg("seed %u iter %d: ret %d at %u:%u '%s'", seed, iter, r, (unsigned)f->err.line,
					 f->err.column, text_of(&f->err));
		}
		free(f);
	}
	print_message("%u parsed, %u rejected\n", ok, bad);
	assert_true(ok > 0 && bad > 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_syntax),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_nul_byte),
		cmocka_unit_test(test_too_long),
		cmocka_unit_test(test_table_full),
		cmocka_unit_test(test_file),
		cmocka_unit_test(test_getters),
		cmocka_unit_test(test_unused_and_repeats),
		cmocka_unit_test(test_mutations),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
