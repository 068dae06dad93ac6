/* options: getopt_long over gripd's command line. */
#include "options.h"

#include <errno.h>
#include <getopt.h>
#include <string.h>

#ifndef GRIPD_DEFAULT_CONFIG
#define GRIPD_DEFAULT_CONFIG "/etc/gripd/gripd.conf"
#endif

enum {
	OPT_DUMP_INPUTS = 0x100,
	OPT_DUMP_ESTIMATES,
	OPT_CHECK,
	OPT_DBC_INPUT,
	OPT_DBC_OUTPUT,
	OPT_STATE,
	OPT_FORGET_STATE,
};

void options_usage(FILE *out)
{
	fputs("Usage: gripd [OPTION]...\n"
	      "Estimates sideslip, lateral tyre forces and road friction from ESP frames\n"
	      "on CAN, and sends the estimates as CAN frames (both described by DBC files).\n"
	      "\n"
	      "  -c, --config FILE        configuration file (default " GRIPD_DEFAULT_CONFIG ")\n"
	      "  -i, --interface IFACE    CAN interface for input and output, overriding\n"
	      "                           the configuration's [Interface]\n"
	      "  -r, --input LOG|-        offline mode: read a candump -l log (- = stdin)\n"
	      "                           instead of CAN\n"
	      "  -w, --output LOG|-       offline mode: write the estimate frames as a\n"
	      "                           candump -l log (default - = stdout)\n"
	      "      --dbc-input FILE     input DBC, overriding the configuration's [DBC] Input=\n"
	      "      --dbc-output FILE    output DBC, overriding [DBC] Output=\n"
	      "      --dump-inputs FILE   write every accepted input value (CSV, SI units)\n"
	      "      --dump-estimates FILE  write the filter's estimates of every step (CSV)\n"
	      "      --state FILE         the file of what was learned of the car: read at\n"
	      "                           the start when it exists, written at the end (and\n"
	      "                           live every [State] SaveInterval=); overrides\n"
	      "                           [State] File=\n"
	      "      --forget-state       do not read the state file: start from the\n"
	      "                           configured values (the file is replaced at the\n"
	      "                           next save)\n"
	      "      --check              load the configuration and DBC files, then exit\n"
	      "  -v, --verbose            log debug messages too\n"
	      "  -q, --quiet              log warnings and errors only\n"
	      "  -h, --help               print this help and exit\n"
	      "  -V, --version            print the version and exit\n"
	      "\n"
	      "Signals: SIGTERM/SIGINT stop, SIGHUP re-reads the configuration,\n"
	      "SIGUSR1 logs the counters.\n"
	      "\n"
	      "Exit status: 0 stopped or input ended, 1 runtime failure, 2 usage,\n"
	      "3 configuration, 4 DBC, 5 CAN interface, 6 offline file.\n",
	      out);
}

void options_version(FILE *out)
{
	fputs("gripd " GRIPD_VERSION "\n", out);
}

/* One option from getopt_long into *o; -EINVAL (said on err) for a wrong one. */
static int apply_option(struct options *o, int c, char **argv, FILE *err)
{
	switch (c) {
	case 'c':
		o->config_path = optarg;
		break;
	case 'i':
		o->interface = optarg;
		break;
	case 'r':
		o->input_path = optarg;
		break;
	case 'w':
		o->output_path = optarg;
		break;
	case OPT_DBC_INPUT:
		o->dbc_input = optarg;
		break;
	case OPT_DBC_OUTPUT:
		o->dbc_output = optarg;
		break;
	case OPT_DUMP_INPUTS:
		o->dump_inputs = optarg;
		break;
	case OPT_DUMP_ESTIMATES:
		o->dump_estimates = optarg;
		break;
	case OPT_CHECK:
		o->check_only = true;
		break;
	case OPT_STATE:
		o->state_path = optarg;
		break;
	case OPT_FORGET_STATE:
		o->forget_state = true;
		break;
	case 'v':
		o->verbosity++;
		break;
	case 'q':
		o->verbosity--;
		break;
	case 'h':
		o->help = true;
		break;
	case 'V':
		o->version = true;
		break;
	case ':':
		fprintf(err, "gripd: option '%s' needs an argument\n", argv[optind - 1]);
		return -EINVAL;
	default:
		if (optopt != 0)
			fprintf(err, "gripd: unknown option '-%c'\n", optopt);
		else
			fprintf(err, "gripd: unknown option '%s'\n", argv[optind - 1]);
		return -EINVAL;
	}
	return 0;
}

/* What the options say together; -EINVAL (said on err) when they disagree. */
static int check_options(const struct options *o, int argc, char **argv, FILE *err)
{
	if (optind < argc) {
		fprintf(err, "gripd: unexpected argument '%s'\n", argv[optind]);
		return -EINVAL;
	}
	if (o->config_path[0] == '\0') {
		fprintf(err, "gripd: --config needs a file name\n");
		return -EINVAL;
	}
	if (o->state_path != NULL && o->state_path[0] == '\0') {
		fprintf(err, "gripd: --state needs a file name\n");
		return -EINVAL;
	}
	if (o->output_path != NULL && o->input_path == NULL) {
		fprintf(err, "gripd: --output is for offline mode: it needs --input\n");
		return -EINVAL;
	}
	return 0;
}

int options_parse(struct options *ret, int argc, char **argv, FILE *err)
{
	static const struct option longopts[] = {
		{ "config", required_argument, NULL, 'c' },
		{ "interface", required_argument, NULL, 'i' },
		{ "input", required_argument, NULL, 'r' },
		{ "output", required_argument, NULL, 'w' },
		{ "dbc-input", required_argument, NULL, OPT_DBC_INPUT },
		{ "dbc-output", required_argument, NULL, OPT_DBC_OUTPUT },
		{ "dump-inputs", required_argument, NULL, OPT_DUMP_INPUTS },
		{ "dump-estimates", required_argument, NULL, OPT_DUMP_ESTIMATES },
		{ "check", no_argument, NULL, OPT_CHECK },
		{ "state", required_argument, NULL, OPT_STATE },
		{ "forget-state", no_argument, NULL, OPT_FORGET_STATE },
		{ "verbose", no_argument, NULL, 'v' },
		{ "quiet", no_argument, NULL, 'q' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 },
	};
	struct options o;
	int c;

	memset(&o, 0, sizeof(o));
	o.config_path = GRIPD_DEFAULT_CONFIG;
	opterr = 0;
	optind = 1;
	while ((c = getopt_long(argc, argv, ":c:i:r:w:vqhV", longopts, NULL)) != -1) {
		if (apply_option(&o, c, argv, err) < 0)
			goto usage;
	}
	if (check_options(&o, argc, argv, err) < 0)
		goto usage;
	if (o.input_path != NULL && o.output_path == NULL)
		o.output_path = "-";
	*ret = o;
	return 0;

usage:
	fputs("Try 'gripd --help'.\n", err);
	return -EINVAL;
}
