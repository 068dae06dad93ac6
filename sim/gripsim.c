/* gripsim: drive a truth vehicle through a scenario and speak ESP on CAN
 * (candump log, truth CSV, live SocketCAN replay). */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim_output.h"
#include "sim_replay.h"
#include "sim_run.h"
#include "sim_scenario.h"
#include "sim_truthfile.h"

static void usage(FILE *out)
{
	fprintf(out,
		"Usage: gripsim --scenario NAME [options]\n"
		"Simulate a vehicle (the truth) and the ESP frames gripd reads.\n\n"
		"  -s, --scenario NAME   scenario preset (see --list)\n"
		"      --seed N          noise and fault seed (default 1)\n"
		"  -l, --log FILE        candump -l log of the ESP frames ('-' for stdout)\n"
		"  -t, --truth FILE      truth CSV, one row per ESP_DYNAMICS frame, same time stamps\n"
		"      --sensors FILE    sensor CSV: every signal sent, before and after quantisation\n"
		"      --iface NAME      interface name written in the log (default vcan0, or the replay's)\n"
		"  -r, --replay IFACE    send the frames live on a SocketCAN interface (e.g. vcan0)\n"
		"      --speed X         replay X times faster than real time (default 1)\n"
		"  -f, --fault SPEC      inject a fault (repeatable, up to %d):\n"
		"                          drop:P[:ID]        lose each frame (of ID) with probability P\n"
		"                          stop:ID:T0:DUR     message ID silent for DUR s from T0 s\n"
		"                          badcrc:ID:T0:DUR   wrong E2E CRC\n"
		"                          freeze:ID:T0:DUR   alive counter frozen\n"
		"                          na:SIGNAL:T0:DUR   signal sent as \"not available\"\n"
		"                          oor:SIGNAL:T0:DUR  signal at the top of its raw range\n"
		"                          burst:T0:DUR       frames held back, sent back to back at the end\n"
		"                          busoff:T0:DUR      error passive, bus-off, silence, restart\n"
		"                          glitch:SIGNAL:T0[:VALUE]  one frame from T0 s on carries SIGNAL wrong\n"
		"                                             but in range (VALUE in the DBC's unit; default a\n"
		"                                             tenth of the raw range off), good CRC and counter\n"
		"                        a wrong sensor from T0 s for DUR s (default: to the end), good CRC\n"
		"                        and counter, VALUE/RATE in the DBC's unit of SIGNAL:\n"
		"                          stuck:SIGNAL:T0[:DUR]         frozen at its value at T0\n"
		"                          offset:SIGNAL:T0:VALUE[:DUR]  VALUE added\n"
		"                          scale:SIGNAL:T0:FACTOR[:DUR]  multiplied by FACTOR\n"
		"                          flip:SIGNAL:T0[:DUR]          sign flipped\n"
		"                          drift:SIGNAL:T0:RATE[:DUR]    RATE per second since T0 added\n"
		"                        fault times count from the start of the log (warm-up included)\n"
		"      --mu X            the road's friction (before any step); the ordinary road's bends\n"
		"                        and rates follow it\n"
		"      --warmup SECONDS  first drive SECONDS (20-600) of ordinary driving on the same road\n"
		"                        (mu before any step), then the scenario, in one log; the scenario\n"
		"                        starts at t = SECONDS\n"
		"      --dbc FILE        the DBC to encode with (default: dbc/gripd.dbc, built in)\n"
		"      --params FILE     truth vehicle and sensor parameters in gripd.conf's dialect\n"
		"                        ([Vehicle] Mass=1500 ...; default: compiled, = sim/truth.ini;\n"
		"                        [Sensors] optional: offsets, noise; docs/sim.md)\n"
		"      --print-params    print the truth parameters in that format and exit\n"
		"      --list            list the scenarios and exit\n"
		"  -h, --help            this text\n"
		"  -V, --version         print the version and exit\n"
		"Without --log, --truth, --sensors or --replay the log goes to stdout.\n",
		SIM_FAULTS_MAX);
}

static FILE *open_out(const char *path)
{
	if (strcmp(path, "-") == 0)
		return stdout;
	return fopen(path, "w");
}

static int close_out(FILE *f, const char *path)
{
	if (!f)
		return 0;
	int bad = ferror(f);
	if (f != stdout)
		bad = fclose(f) != 0 || bad;
	else
		bad = fflush(f) != 0 || bad;
	if (bad) {
		fprintf(stderr, "gripsim: %s: write failed: %s\n", path, strerror(errno));
		return -EIO;
	}
	return 0;
}

enum { OPT_DBC = 255, OPT_SEED = 256, OPT_SENSORS, OPT_IFACE, OPT_SPEED, OPT_PARAMS, OPT_PRINT_PARAMS, OPT_LIST, OPT_MU, OPT_WARMUP };

/* large (event queues, DBC tables): not on the stack */
static struct sim_run run;
static struct dbc db;
static struct sim_esp esp;

struct options {
	const char *scenario, *log_path, *truth_path, *sensors_path;
	const char *iface, *replay, *params, *dbc_path;
	double speed, mu;
	int print_params;
	struct sim_run_config cfg;
};

/* The command line into *o: -1 to go on, else the exit status (0 after
 * --help, --version or --list; 2 for a usage error, said on stderr). */
static int parse_options(int argc, char **argv, struct options *o)
{
	static const struct option opts[] = {
		{"scenario", required_argument, NULL, 's'},
		{"seed", required_argument, NULL, OPT_SEED},
		{"log", required_argument, NULL, 'l'},
		{"truth", required_argument, NULL, 't'},
		{"sensors", required_argument, NULL, OPT_SENSORS},
		{"iface", required_argument, NULL, OPT_IFACE},
		{"replay", required_argument, NULL, 'r'},
		{"speed", required_argument, NULL, OPT_SPEED},
		{"fault", required_argument, NULL, 'f'},
		{"params", required_argument, NULL, OPT_PARAMS},
		{"dbc", required_argument, NULL, OPT_DBC},
		{"print-params", no_argument, NULL, OPT_PRINT_PARAMS},
		{"list", no_argument, NULL, OPT_LIST},
		{"mu", required_argument, NULL, OPT_MU},
		{"warmup", required_argument, NULL, OPT_WARMUP},
		{"help", no_argument, NULL, 'h'},
		{"version", no_argument, NULL, 'V'},
		{NULL, 0, NULL, 0},
	};
	*o = (struct options){.speed = 1.0};
	sim_run_default_config(&o->cfg);

	int c;
	while ((c = getopt_long(argc, argv, "s:l:t:r:f:hV", opts, NULL)) != -1) {
		char *end;
		switch (c) {
		case 's': o->scenario = optarg; break;
		case 'l': o->log_path = optarg; break;
		case 't': o->truth_path = optarg; break;
		case 'r': o->replay = optarg; break;
		case OPT_SENSORS: o->sensors_path = optarg; break;
		case OPT_IFACE: o->iface = optarg; break;
		case OPT_PARAMS: o->params = optarg; break;
		case OPT_DBC: o->dbc_path = optarg; break;
		case OPT_PRINT_PARAMS: o->print_params = 1; break;
		case OPT_SEED:
			errno = 0;
			o->cfg.seed = strtoull(optarg, &end, 0);
			if (errno || end == optarg || *end || optarg[0] == '-') {
				fprintf(stderr, "gripsim: --seed '%s': expected an unsigned integer\n", optarg);
				return 2;
			}
			break;
		case OPT_SPEED:
			errno = 0;
			o->speed = strtod(optarg, &end);
			if (errno || end == optarg || *end || !(o->speed > 0.0 && o->speed <= 1e6)) {
				fprintf(stderr, "gripsim: --speed '%s': expected a factor > 0 (2 = twice real time)\n", optarg);
				return 2;
			}
			break;
		case OPT_MU:
			errno = 0;
			o->mu = strtod(optarg, &end);
			if (errno || end == optarg || *end || !(o->mu >= 0.05 && o->mu <= 2.0)) {
				fprintf(stderr, "gripsim: --mu '%s': expected a friction coefficient 0.05 to 2\n", optarg);
				return 2;
			}
			break;
		case OPT_WARMUP:
			errno = 0;
			o->cfg.warmup_s = strtod(optarg, &end);
			if (errno || end == optarg || *end || !(o->cfg.warmup_s >= 20.0 && o->cfg.warmup_s <= 600.0)) {
				fprintf(stderr, "gripsim: --warmup '%s': expected 20 to 600 seconds\n", optarg);
				return 2;
			}
			break;
		case 'f': {
			struct sim_fault f;
			char err[256];
			if (sim_fault_parse(optarg, &f, err, sizeof(err)) < 0) {
				fprintf(stderr, "gripsim: --fault: %s\n", err);
				return 2;
			}
			if (sim_faults_add(&o->cfg.faults, &f) < 0) {
				fprintf(stderr, "gripsim: --fault '%s': at most %d faults\n", optarg, SIM_FAULTS_MAX);
				return 2;
			}
			break;
		}
		case OPT_LIST:
			for (int i = 0; i < sim_scenario_count(); i++) {
				struct sim_scenario s;
				sim_scenario_get(i, &s);
				printf("%-16s %5.1f s  %s\n", s.name, s.duration_s, s.summary);
			}
			return 0;
		case 'h':
			usage(stdout);
			return 0;
		case 'V':
			printf("gripsim %s\n", GRIPD_VERSION);
			return 0;
		default:
			usage(stderr);
			return 2;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "gripsim: unexpected argument '%s' (see --help)\n", argv[optind]);
		return 2;
	}
	return -1;
}

/* The scenario, the DBC and the run: -1 to go on, else the exit status. */
static int set_up(struct options *o)
{
	if (o->params) {
		struct diag ierr;
		if (sim_truthfile_load_all(o->params, &o->cfg.vehicle, &o->cfg.sensors, &ierr) < 0) {
			char msg[DIAG_FILE_MAX + DIAG_MSG_MAX + 32];
			diag_format(&ierr, msg, sizeof(msg));
			fprintf(stderr, "gripsim: %s\n", msg);
			return 2;
		}
	}
	if (o->print_params)
		return sim_truthfile_write_all(stdout, &o->cfg.vehicle, &o->cfg.sensors) < 0 ? 1 : 0;
	if (!o->scenario) {
		fprintf(stderr, "gripsim: no --scenario given (see --list)\n");
		return 2;
	}
	struct sim_scenario sc;
	if (sim_scenario_find(o->scenario, &sc) < 0) {
		fprintf(stderr, "gripsim: unknown scenario '%s'; known:", o->scenario);
		for (int i = 0; i < sim_scenario_count(); i++) {
			struct sim_scenario s;
			sim_scenario_get(i, &s);
			fprintf(stderr, " %s", s.name);
		}
		fprintf(stderr, "\n");
		return 2;
	}
	if (o->mu > 0.0)
		sim_scenario_set_mu(&sc, o->mu);
	if (!o->log_path && !o->truth_path && !o->sensors_path && !o->replay)
		o->log_path = "-";
	if (!o->iface)
		o->iface = o->replay ? o->replay : "vcan0";
	if (strlen(o->iface) >= 16 || strpbrk(o->iface, " #()")) {
		fprintf(stderr, "gripsim: interface name '%s': at most 15 characters, no blanks\n", o->iface);
		return 2;
	}

	struct diag derr;
	if (sim_esp_load_dbc(&db, o->dbc_path, &derr) < 0) {
		char msg[512];
		diag_format(&derr, msg, sizeof(msg));
		fprintf(stderr, "gripsim: %s\n", msg);
		return 2;
	}
	char err[256];
	if (sim_esp_init(&esp, &db, err, sizeof(err)) < 0) {
		fprintf(stderr, "gripsim: %s: %s\n", o->dbc_path ? o->dbc_path : "built-in DBC", err);
		return 2;
	}
	if (sim_run_init(&run, &o->cfg, &sc, &esp, err, sizeof(err)) < 0) {
		fprintf(stderr, "gripsim: %s\n", err);
		return 2;
	}

	return -1;
}

struct outputs {
	FILE *log, *truth, *sens;
	struct sim_replay rp;
};

/* The replay socket and the output files, with their headers: -1 to go on,
 * else the exit status. */
static int open_outputs(const struct options *o, struct outputs *out)
{
	if (o->replay) {
		int rc = sim_replay_open(&out->rp, o->replay, o->speed);
		if (rc < 0) {
			fprintf(stderr, "gripsim: --replay %s: %s: %s\n", o->replay, out->rp.stage, strerror(-rc));
			if (rc == -EAFNOSUPPORT)
				fprintf(stderr, "gripsim: this kernel has no CAN support (modprobe can-raw vcan; see docs/vcan.md)\n");
			return 1;
		}
	}
	out->log = out->truth = out->sens = NULL;
	if (o->log_path && !(out->log = open_out(o->log_path))) {
		fprintf(stderr, "gripsim: --log %s: %s\n", o->log_path, strerror(errno));
		return 1;
	}
	if (o->truth_path && !(out->truth = open_out(o->truth_path))) {
		fprintf(stderr, "gripsim: --truth %s: %s\n", o->truth_path, strerror(errno));
		return 1;
	}
	if (o->sensors_path && !(out->sens = open_out(o->sensors_path))) {
		fprintf(stderr, "gripsim: --sensors %s: %s\n", o->sensors_path, strerror(errno));
		return 1;
	}
	if (out->truth)
		sim_output_truth_header(out->truth);
	if (out->sens)
		sim_output_sensor_header(out->sens);

	return -1;
}

/* The run's events to the outputs: 0, or 1 after a failed send. */
static int run_events(const struct options *o, struct outputs *out)
{
	FILE *log = out->log, *truth = out->truth, *sens = out->sens;
	const char *iface = o->iface, *replay = o->replay;
	struct sim_replay *rpp = &out->rp;
	struct sim_event ev;
	int status = 0;
	while (sim_run_next(&run, &ev)) {
		if (ev.kind == SIM_EV_TRUTH) {
			if (truth)
				sim_output_truth_row(truth, SIM_EPOCH_US, &ev.truth);
			continue;
		}
		if (log) {
			char line[CANDUMP_TEXT_MAX];
			if (sim_output_candump_line(line, sizeof(line), SIM_EPOCH_US, iface, &ev.frame) >= 0)
				fprintf(log, "%s\n", line);
		}
		if (sens)
			sim_output_sensor_rows(sens, SIM_EPOCH_US, &ev);
		if (replay) {
			int rc = sim_replay_send(rpp, &ev.frame);
			if (rc < 0) {
				fprintf(stderr, "gripsim: --replay %s: %s at t=%.3f s: %s\n", replay, rpp->stage,
					(double)ev.frame.t_us * 1e-6, strerror(-rc));
				status = 1;
				break;
			}
		}
	}
	return status;
}

/* Close the replay and the outputs, and say what the run lost: status, or
 * 1 if a write failed. */
static int finish(const struct options *o, struct outputs *out, int status)
{
	if (o->replay) {
		fprintf(stderr, "gripsim: replayed %" PRIu64 " frames on %s (%" PRIu64 " error frames refused by the interface)\n",
			out->rp.sent, o->replay, out->rp.skipped_error_frames);
		sim_replay_close(&out->rp);
	}
	if (close_out(out->log, o->log_path) < 0 || close_out(out->truth, o->truth_path) < 0 || close_out(out->sens, o->sensors_path) < 0)
		status = 1;
	if (run.stats.saturated)
		fprintf(stderr, "gripsim: %" PRIu64 " signal values saturated to their DBC field\n", run.stats.saturated);
	if (run.stats.lost_queue_full)
		fprintf(stderr, "gripsim: %" PRIu64 " events lost (queue full)\n", run.stats.lost_queue_full);
	return status;
}

int main(int argc, char **argv)
{
	struct options o;
	struct outputs out;
	int rc = parse_options(argc, argv, &o);

	if (rc < 0)
		rc = set_up(&o);
	if (rc < 0)
		rc = open_outputs(&o, &out);
	if (rc < 0)
		rc = finish(&o, &out, run_events(&o, &out));
	return rc;
}
