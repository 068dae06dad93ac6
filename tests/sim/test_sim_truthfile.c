/* sim/truth.ini holds exactly the compiled truth parameters, a bad file is
 * refused with its file, line and key, and the old dialect with the new key. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim_truthfile.h"

/* The diagnostic as a user reads it: "file:line:column: message". */
static const char *text_of(const struct diag *d)
{
	static char buf[DIAG_FILE_MAX + DIAG_MSG_MAX + 48];

	diag_format(d, buf, sizeof(buf));
	return buf;
}

#define N_DOUBLES (sizeof(struct sim_vehicle_params) / sizeof(double))
_Static_assert(sizeof(struct sim_vehicle_params) % sizeof(double) == 0, "the parameters are all doubles");

static void as_doubles(const struct sim_vehicle_params *p, double out[N_DOUBLES])
{
	memcpy(out, p, sizeof(*p));
}

static void test_file_matches_defaults(void **state)
{
	(void)state;
	struct sim_vehicle_params def, file;
	struct diag err;
	sim_vehicle_default_params(&def);
	int rc = sim_truthfile_load(GRIPSIM_TRUTH_INI, &file, &err);
	if (rc < 0)
		fail_msg("%s", err.msg);
	double a[N_DOUBLES], b[N_DOUBLES];
	as_doubles(&def, a);
	as_doubles(&file, b);
	for (size_t i = 0; i < N_DOUBLES; i++)
		if (a[i] != b[i]) /* exactly: the family's truth is read from such files */
			fail_msg("parameter %zu: compiled %.17g, truth.ini %.17g", i, a[i], b[i]);
	/* and what --print-params writes reads back the same */
	char buf[8192];
	FILE *m = fmemopen(buf, sizeof(buf), "w");
	assert_non_null(m);
	assert_int_equal(sim_truthfile_write(m, &def), 0);
	fclose(m);
	const char *path = "test_sim_truthfile.ini";
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fputs(buf, f);
	fclose(f);
	rc = sim_truthfile_load(path, &file, &err);
	if (rc < 0)
		fail_msg("%s", err.msg);
	as_doubles(&file, b);
	for (size_t i = 0; i < N_DOUBLES; i++)
		if (a[i] != b[i])
			fail_msg("parameter %zu: written %.17g, read back %.17g", i, a[i], b[i]);
	remove(path);
}

static void expect_error(const char *text, const char *want)
{
	const char *path = "test_sim_truthfile_bad.ini";
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fputs(text, f);
	fclose(f);
	struct sim_vehicle_params p;
	memset(&p, 0x5A, sizeof(p));
	struct sim_vehicle_params before = p;
	struct diag err;
	int rc = sim_truthfile_load(path, &p, &err);
	assert_true(rc < 0);
	if (!strstr(text_of(&err), want))
		fail_msg("error '%s' does not contain '%s'", text_of(&err), want);
	assert_memory_equal(&p, &before, sizeof(p)); /* untouched on failure */
	remove(path);
}

/* The file text with the first find replaced by replace (of the same length). */
static void expect_error_replacing(const char *file, const char *find, const char *replace, const char *want)
{
	char text[9000];
	snprintf(text, sizeof(text), "%s", file);
	char *p = strstr(text, find);
	assert_non_null(p);
	assert_int_equal(strlen(find), strlen(replace));
	memcpy(p, replace, strlen(replace));
	expect_error(text, want);
}

static void test_bad_files(void **state)
{
	(void)state;
	struct sim_vehicle_params def;
	sim_vehicle_default_params(&def);
	char buf[8192];
	FILE *m = fmemopen(buf, sizeof(buf), "w");
	assert_non_null(m);
	sim_truthfile_write(m, &def);
	fclose(m);

	char text[9000];
	snprintf(text, sizeof(text), "%s\n[Vehicle]\nMasss=1500\n", buf);
	expect_error(text, "unknown key 'Masss' in [Vehicle]");
	expect_error("[Vehicle]\nMass=1500\n", "missing key 'YawInertia'"); /* a key missing */
	expect_error_replacing(buf, "Mass=1500", "Mass=-150", ":2: key 'Mass' in [Vehicle]");
	/* Drive= takes gripd.conf's words; AWDFrontShare= only with awd */
	expect_error_replacing(buf, "Drive=fwd", "Drive=4x4",
			       "key 'Drive' in [Vehicle]: expected fwd, rwd or awd, got '4x4'");
	snprintf(text, sizeof(text), "%s\n[Vehicle]\nAWDFrontShare=0.4\n", buf);
	expect_error(text, "key 'AWDFrontShare' in [Vehicle]: only with Drive=awd");
	expect_error_replacing(buf, "LoadLag=80ms", "LoadLag=80kg", "key 'LoadLag' in [Vehicle]: expected a time span");
}

static void test_awd_and_time_span(void **state)
{
	(void)state;
	struct sim_vehicle_params def, file;
	struct diag err;
	sim_vehicle_default_params(&def);
	def.drive_front_share = 0.4;
	def.load_lag_s = 0.125;
	const char *path = "test_sim_truthfile_awd.ini";
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	assert_int_equal(sim_truthfile_write(f, &def), 0);
	fclose(f);
	if (sim_truthfile_load(path, &file, &err) < 0)
		fail_msg("%s", err.msg);
	assert_memory_equal(&def, &file, sizeof(def));
	remove(path);
}

/* Every key of the dialect before gripd.conf's is refused at its line with
 * the key that replaces it (one parser: nothing of the old one is read). */
static void test_old_dialect_refused(void **state)
{
	(void)state;
	expect_error("# old\n[vehicle]\nmass_kg = 1500\n",
		     ":3: key 'mass_kg' in [vehicle]: the old --params dialect: write Mass= in [Vehicle] (kg");
	expect_error("[suspension]\nroll_gradient_deg_per_g = 3.5\n",
		     ":2: key 'roll_gradient_deg_per_g' in [suspension]: the old --params dialect: write "
		     "RollGradient= in [Vehicle] (rad/g");
	expect_error("[tyre_rear]\nq_cz = 0.25\n", "write StiffnessLoadCoefficient= in [TyreRear]");
	expect_error("[sensors]\nyaw_rate_offset_degps = 0.3\n", "write YawRateOffset= in [Sensors] (deg/s");
	expect_error("[driveline]\ndrive_front_share = 1\n", "write Drive= in [Vehicle] (fwd, rwd, or awd");
	/* an old section with a key it never had, and one with no key at all */
	expect_error("[vehicle]\nfoo = 1\n", ":2: key 'foo' in [vehicle]: the old --params dialect: [vehicle] is now [Vehicle]");
	expect_error("\n[tyre_front]\n", ":2: section [tyre_front]: the old --params dialect: [tyre_front] is now [TyreFront]");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_file_matches_defaults),
		cmocka_unit_test(test_bad_files),
		cmocka_unit_test(test_awd_and_time_span),
		cmocka_unit_test(test_old_dialect_refused),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
