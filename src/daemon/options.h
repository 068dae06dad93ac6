/* options: gripd's command line and its exit codes. */
#ifndef GRIPD_DAEMON_OPTIONS_H
#define GRIPD_DAEMON_OPTIONS_H

#include <stdbool.h>
#include <stdio.h>

/* What the exit status says failed (documented in docs/daemon.md and gripd(8) and
 * --help; a unit can keep systemd from restarting on 2..4 with
 * RestartPreventExitStatus=). */
enum gripd_exit {
	GRIPD_EXIT_OK = 0,       /* stopped by SIGTERM/SIGINT, or the input log ended */
	GRIPD_EXIT_RUNTIME = 1,  /* failure while running (event loop, write error, ...) */
	GRIPD_EXIT_USAGE = 2,    /* bad command line */
	GRIPD_EXIT_CONFIG = 3,   /* the configuration file cannot be read or is wrong */
	GRIPD_EXIT_DBC = 4,      /* a DBC file named by the configuration cannot be read or is wrong */
	GRIPD_EXIT_CAN = 5,      /* a CAN interface cannot be opened */
	GRIPD_EXIT_FILE = 6,     /* an offline-mode file (--input, --output, --dump-*) cannot be opened */
};

struct options {
	const char *config_path;     /* --config FILE */
	const char *interface;       /* --interface IFACE: overrides the configuration's, or NULL */
	const char *input_path;      /* --input LOG|-: offline mode, or NULL */
	const char *output_path;     /* --output LOG|- (offline mode, default "-") */
	const char *dbc_input;       /* --dbc-input FILE: overrides [DBC] Input=, or NULL */
	const char *dbc_output;      /* --dbc-output FILE: overrides [DBC] Output=, or NULL */
	const char *dump_inputs;     /* --dump-inputs FILE: decoded inputs per step, or NULL */
	const char *dump_estimates;  /* --dump-estimates FILE: filter estimates per step, or NULL */
	const char *state_path;      /* --state FILE: the learned state file, or NULL */
	bool forget_state;           /* --forget-state: do not read the state file */
	bool check_only;             /* --check: load the configuration and DBCs, then exit */
	int verbosity;               /* +1 per --verbose, -1 per --quiet */
	bool help;
	bool version;
};

/* Parses argv into *ret. 0, or -EINVAL after printing why to err. */
int options_parse(struct options *ret, int argc, char **argv, FILE *err);

void options_usage(FILE *out);
void options_version(FILE *out);

#endif
