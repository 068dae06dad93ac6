/* gripd: the command line, start-up in dependency order (configuration, DBC
 * files, service), then the live loop or the offline replay, and the exit
 * code that says what failed. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "daemon.h"
#include "logging.h"
#include "options.h"

/* The two configuration slots (SIGHUP builds the new one beside the old). */
static struct daemon_slot slot_a, slot_b;
static struct daemon d;

static FILE *open_or_std(const char *path, const char *mode, FILE *std, const char *what)
{
	FILE *fp;

	if (strcmp(path, "-") == 0)
		return std;
	fp = fopen(path, mode);
	if (fp == NULL)
		log_msg(LOG_ERR, "cannot open %s %s: %s", what, path, strerror(errno));
	return fp;
}

static int run_offline(void)
{
	FILE *in, *out;
	int rc;

	in = open_or_std(d.opt.input_path, "r", stdin, "input log");
	if (in == NULL)
		return GRIPD_EXIT_FILE;
	out = open_or_std(d.opt.output_path, "w", stdout, "output log");
	if (out == NULL) {
		if (in != stdin)
			fclose(in);
		return GRIPD_EXIT_FILE;
	}
	daemon_state_configure(&d, false);
	daemon_state_load(&d);
	rc = daemon_open_dumps(&d);
	if (rc == GRIPD_EXIT_OK) {
		rc = offline_run(&d, in, out);
		/* What was learned, however the replay ended: it is the next one's start. */
		if (daemon_state_save(&d, "end of the replay") < 0 && rc == GRIPD_EXIT_OK)
			rc = GRIPD_EXIT_RUNTIME;
	}
	if (!daemon_close_dumps(&d) && rc == GRIPD_EXIT_OK)
		rc = GRIPD_EXIT_RUNTIME;
	daemon_log_counters(&d, LOG_INFO);
	if (in != stdin)
		fclose(in);
	if (out != stdout) {
		if (fclose(out) != 0 && rc == GRIPD_EXIT_OK) {
			log_msg(LOG_ERR, "writing %s failed: %s", d.opt.output_path, strerror(errno));
			rc = GRIPD_EXIT_RUNTIME;
		}
	} else if (fflush(stdout) != 0 && rc == GRIPD_EXIT_OK) {
		rc = GRIPD_EXIT_RUNTIME;
	}
	return rc;
}

int main(int argc, char **argv)
{
	struct options opt;
	int rc;

	log_open();
	if (options_parse(&opt, argc, argv, stderr) < 0)
		return GRIPD_EXIT_USAGE;
	if (opt.help) {
		options_usage(stdout);
		return GRIPD_EXIT_OK;
	}
	if (opt.version) {
		options_version(stdout);
		return GRIPD_EXIT_OK;
	}
	if (opt.verbosity > 0)
		log_set_max_priority(LOG_DEBUG);
	else if (opt.verbosity < 0)
		log_set_max_priority(LOG_WARNING);

	daemon_init(&d, &opt, &slot_a, &slot_b);
	rc = daemon_load(&d, 0);
	if (rc != GRIPD_EXIT_OK)
		return rc;
	if (opt.check_only) {
		log_msg(LOG_INFO, "%s: configuration and DBC files are good", opt.config_path);
		return GRIPD_EXIT_OK;
	}
	if (opt.input_path != NULL)
		return run_offline();

	daemon_state_configure(&d, true);
	daemon_state_load(&d);
	rc = daemon_open_dumps(&d);
	if (rc == GRIPD_EXIT_OK)
		rc = loop_run(&d);
	if (!daemon_close_dumps(&d) && rc == GRIPD_EXIT_OK)
		rc = GRIPD_EXIT_RUNTIME;
	return rc;
}
