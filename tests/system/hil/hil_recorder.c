/* hil_recorder: the bench's listener on a CAN interface. Records the ESP
 * trigger frames and gripd's estimate frames (plus any other ids asked for,
 * and error frames) as a candump -l log with the kernel's receive time
 * stamps, pairs every trigger frame with the estimate set that answers it,
 * and reports the latency from the trigger's kernel receive time to the
 * set's first frame and to its last (median, 99th percentile, maximum), the
 * triggers left without a set, the sets without a trigger (gripd's
 * heartbeats while the trigger is lost) and the frames the kernel dropped
 * (SO_RXQ_OVFL). Static, so that it runs in the busybox guest too.
 *
 *   hil_recorder [-i IFACE] [-o LOG] [-t ID] [-e ID,ID,..] [-x ID,..] [-E]
 *                [-d SECONDS] [-n FRAMES] [-I SECONDS] [-r READY] [-T]
 *
 * Pairing: gripd answers the trigger frames in the order they come, each with
 * one frame of every estimate id, so an estimate set answers the oldest
 * trigger still waiting (first in, first out; a late set is still paired
 * right). gripd does not answer the triggers before its first step: the
 * triggers waiting when the first set of the run arrives, all but the
 * newest, are counted as "before the first set". A set with no trigger
 * waiting is a heartbeat. A trigger waiting longer than the pairing window
 * (-w, 1 s) is counted as unanswered.
 *
 * Exit status: 0 recorded (the figures are judged by the caller), 2 usage or
 * set-up error (no PF_CAN, no such interface, cannot write the log).
 */
#include <errno.h>
#include <inttypes.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "hil_can.h"

enum {
	REC_MAX_IDS = 16,        /* estimate ids, and extra ids to log */
	REC_MAX_SETS = 200000,   /* latencies kept: 33 min of 10 ms cycles */
	REC_MAX_PENDING = 4096,  /* triggers waiting for their set */
	REC_POLL_MS = 50,        /* how often the stop conditions are looked at */
};

struct rec_opts {
	const char *ifname;
	const char *log_path;     /* NULL: no log; "-": stdout */
	const char *ready_path;   /* created once the socket listens */
	uint32_t trigger_id;
	uint32_t est_ids[REC_MAX_IDS];
	int n_est;
	uint32_t extra_ids[REC_MAX_IDS];
	int n_extra;
	bool error_frames;
	double duration_s;        /* 0: no limit */
	uint64_t max_frames;      /* 0: no limit */
	double idle_s;            /* 0: no idle stop */
	double window_s;          /* pairing window */
	bool emulated;
};

/* The set being assembled: which estimate ids it has, and when it began. */
struct rec_set {
	bool open;
	uint32_t have;            /* bit k: est_ids[k] received */
	bool paired;
	int64_t trigger_us;       /* kernel time of the trigger it answers */
	int64_t first_us;
};

struct rec_state {
	int64_t pending[REC_MAX_PENDING]; /* kernel times of waiting triggers, a ring */
	int pend_head, pend_len;
	struct rec_set set;
	bool any_set;             /* a set was seen: later unanswered triggers are not start-up */
	uint64_t frames, logged, triggers, sets, complete_sets, orphan_sets, incomplete_sets;
	uint64_t unanswered, unanswered_start, error_frames, dropped, no_timestamp, pending_overflow;
	uint32_t ovfl_last;
	int64_t first_frame_us, last_frame_us;
	int64_t lat_first_us[REC_MAX_SETS];
	int64_t lat_set_us[REC_MAX_SETS];
	size_t n_lat_first, n_lat_set;
};

static struct rec_state rec;   /* large: static storage, not the stack */
static volatile sig_atomic_t rec_stop;

static void on_signal(int sig)
{
	(void)sig;
	rec_stop = 1;
}

static int64_t now_real_us(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_REALTIME, &ts);
	return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static int64_t now_mono_us(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

/* parse_id: a CAN id in C notation (0x300, 768); 11-bit or 29-bit. */
static int parse_id(const char *s, uint32_t *ret)
{
	char *end;
	unsigned long v;

	errno = 0;
	v = strtoul(s, &end, 0);
	if (errno != 0 || end == s || *end != '\0' || v > CAN_EFF_MASK)
		return -EINVAL;
	*ret = (uint32_t)v;
	return 0;
}

/* parse_id_list: "0x300,0x301" into ids; -EINVAL naming nothing (the caller does). */
static int parse_id_list(const char *s, uint32_t *ids, int *n)
{
	char buf[256], *tok, *save = NULL;

	if (strlen(s) >= sizeof(buf))
		return -EINVAL;
	strcpy(buf, s);
	*n = 0;
	for (tok = strtok_r(buf, ",", &save); tok != NULL; tok = strtok_r(NULL, ",", &save)) {
		if (*n >= REC_MAX_IDS || parse_id(tok, &ids[*n]) < 0)
			return -EINVAL;
		(*n)++;
	}
	return *n > 0 ? 0 : -EINVAL;
}

static int parse_seconds(const char *s, double *ret)
{
	char *end;
	double v;

	errno = 0;
	v = strtod(s, &end);
	if (errno != 0 || end == s || *end != '\0' || !(v >= 0.0) || v > 1e6)
		return -EINVAL;
	*ret = v;
	return 0;
}

static void usage(FILE *to)
{
	fprintf(to,
		"Usage: hil_recorder [options]\n"
		"Records trigger and estimate frames on a CAN interface (candump -l log with\n"
		"kernel time stamps) and reports the trigger-to-estimate latency.\n"
		"  -i IFACE      CAN interface (default vcan0)\n"
		"  -o LOG        write the candump -l log here ('-' = stdout)\n"
		"  -t ID         the trigger frame's id (default 0x0B1, ESP_DYNAMICS)\n"
		"  -e ID,...     the estimate set's ids (default 0x300,0x301,0x302)\n"
		"  -x ID,...     further ids to log (not paired)\n"
		"  -E            log error frames too (every class)\n"
		"  -d SECONDS    stop after this long (default: no limit)\n"
		"  -n FRAMES     stop after this many frames (default: no limit)\n"
		"  -I SECONDS    stop when nothing arrived for this long, once a frame has\n"
		"  -w SECONDS    pairing window: a trigger unanswered this long is lost (default 1)\n"
		"  -r FILE       create FILE once the socket listens\n"
		"  -T            the figures come from an emulated machine (QEMU TCG): say so\n"
		"  -h            this help\n"
		"Stops on SIGINT/SIGTERM too. Exit status 0 when recorded, 2 on a usage or\n"
		"set-up error.\n");
}

static int parse_args(int argc, char **argv, struct rec_opts *o)
{
	int c;

	memset(o, 0, sizeof(*o));
	o->ifname = "vcan0";
	o->trigger_id = 0x0B1;
	o->est_ids[0] = 0x300;
	o->est_ids[1] = 0x301;
	o->est_ids[2] = 0x302;
	o->n_est = 3;
	o->window_s = 1.0;
	while ((c = getopt(argc, argv, "i:o:t:e:x:Ed:n:I:w:r:Th")) != -1) {
		switch (c) {
		case 'i':
			if (strlen(optarg) >= IFNAMSIZ) {
				fprintf(stderr, "hil_recorder: -i '%s': interface name too long\n", optarg);
				return -1;
			}
			o->ifname = optarg;
			break;
		case 'o':
			o->log_path = optarg;
			break;
		case 't':
			if (parse_id(optarg, &o->trigger_id) < 0) {
				fprintf(stderr, "hil_recorder: -t '%s': not a CAN id\n", optarg);
				return -1;
			}
			break;
		case 'e':
			if (parse_id_list(optarg, o->est_ids, &o->n_est) < 0) {
				fprintf(stderr, "hil_recorder: -e '%s': a list of 1 to %d CAN ids\n", optarg, REC_MAX_IDS);
				return -1;
			}
			break;
		case 'x':
			if (parse_id_list(optarg, o->extra_ids, &o->n_extra) < 0) {
				fprintf(stderr, "hil_recorder: -x '%s': a list of 1 to %d CAN ids\n", optarg, REC_MAX_IDS);
				return -1;
			}
			break;
		case 'E':
			o->error_frames = true;
			break;
		case 'd':
		case 'I':
		case 'w':
			if (parse_seconds(optarg, c == 'd' ? &o->duration_s : c == 'I' ? &o->idle_s : &o->window_s) < 0) {
				fprintf(stderr, "hil_recorder: -%c '%s': not a number of seconds\n", c, optarg);
				return -1;
			}
			break;
		case 'n': {
			char *end;

			errno = 0;
			o->max_frames = strtoull(optarg, &end, 10);
			if (errno != 0 || end == optarg || *end != '\0') {
				fprintf(stderr, "hil_recorder: -n '%s': not a frame count\n", optarg);
				return -1;
			}
			break;
		}
		case 'r':
			o->ready_path = optarg;
			break;
		case 'T':
			o->emulated = true;
			break;
		case 'h':
			usage(stdout);
			exit(0);
		default:
			usage(stderr);
			return -1;
		}
	}
	if (optind != argc) {
		fprintf(stderr, "hil_recorder: unexpected argument '%s'\n", argv[optind]);
		return -1;
	}
	for (c = 0; c < o->n_est; c++) {
		if (o->est_ids[c] == o->trigger_id) {
			fprintf(stderr, "hil_recorder: the trigger id 0x%03" PRIX32 " is also an estimate id\n", o->trigger_id);
			return -1;
		}
	}
	return 0;
}

/* open_socket: CAN_RAW on ifname receiving the trigger, estimate and extra
 * ids (and error frames with -E), kernel time stamps and drop counts on. */
static int open_socket(const struct rec_opts *o)
{
	struct can_filter flt[1 + 2 * REC_MAX_IDS];
	can_err_mask_t err_mask = o->error_frames ? CAN_ERR_MASK : 0;
	int on = 1, n = 0, i, fd;

	fd = hil_can_socket("hil_recorder");
	if (fd < 0)
		return -1;
	flt[n].can_id = o->trigger_id | (o->trigger_id > CAN_SFF_MASK ? CAN_EFF_FLAG : 0u);
	flt[n++].can_mask = CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_EFF_MASK;
	for (i = 0; i < o->n_est; i++) {
		flt[n].can_id = o->est_ids[i] | (o->est_ids[i] > CAN_SFF_MASK ? CAN_EFF_FLAG : 0u);
		flt[n++].can_mask = CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_EFF_MASK;
	}
	for (i = 0; i < o->n_extra; i++) {
		flt[n].can_id = o->extra_ids[i] | (o->extra_ids[i] > CAN_SFF_MASK ? CAN_EFF_FLAG : 0u);
		flt[n++].can_mask = CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_EFF_MASK;
	}
	if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, (socklen_t)((size_t)n * sizeof(flt[0]))) < 0 ||
	    setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0 ||
	    setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof(on)) < 0 ||
	    setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on)) < 0) {
		fprintf(stderr, "hil_recorder: setsockopt: %s\n", strerror(errno));
		close(fd);
		return -1;
	}
	return hil_can_bind(fd, o->ifname, "hil_recorder");
}

/* log_frame: one candump -l line, "(sec.usec) iface id#data"; ids as
 * candump writes them (3 hex digits, 8 for extended and error frames). */
static void log_frame(FILE *log, const char *ifname, int64_t t_us, const struct can_frame *cf)
{
	uint32_t id = cf->can_id;
	int i;

	fprintf(log, "(%" PRId64 ".%06" PRId64 ") %s ", t_us / 1000000, t_us % 1000000, ifname);
	if (id & CAN_ERR_FLAG)
		fprintf(log, "%08" PRIX32 "#", id & (CAN_ERR_FLAG | CAN_ERR_MASK));
	else if (id & CAN_EFF_FLAG)
		fprintf(log, "%08" PRIX32 "#", id & CAN_EFF_MASK);
	else
		fprintf(log, "%03" PRIX32 "#", id & CAN_SFF_MASK);
	if (id & CAN_RTR_FLAG) {
		fputc('R', log);
	} else {
		for (i = 0; i < cf->len && i < CAN_MAX_DLEN; i++)
			fprintf(log, "%02X", cf->data[i]);
	}
	fputc('\n', log);
}

static void pending_push(int64_t t_us)
{
	if (rec.pend_len == REC_MAX_PENDING) {
		/* gripd answers nothing at all: the oldest is lost either way */
		rec.pend_head = (rec.pend_head + 1) % REC_MAX_PENDING;
		rec.pend_len--;
		rec.unanswered++;
		rec.pending_overflow++;
	}
	rec.pending[(rec.pend_head + rec.pend_len) % REC_MAX_PENDING] = t_us;
	rec.pend_len++;
}

static int64_t pending_pop(void)
{
	int64_t t = rec.pending[rec.pend_head];

	rec.pend_head = (rec.pend_head + 1) % REC_MAX_PENDING;
	rec.pend_len--;
	return t;
}

/* expire: triggers waiting longer than the pairing window are unanswered. */
static void expire(const struct rec_opts *o, int64_t now_us)
{
	int64_t window_us = (int64_t)(o->window_s * 1e6);

	while (rec.pend_len > 0 && now_us - rec.pending[rec.pend_head] > window_us) {
		pending_pop();
		rec.unanswered++;
	}
}

static void close_set(void)
{
	if (rec.set.open && rec.set.have != 0) {
		rec.sets++;
		if (!rec.set.paired)
			rec.orphan_sets++;
	}
	rec.set.open = false;
}

static void on_estimate(const struct rec_opts *o, int k, int64_t t_us)
{
	uint32_t all = (1u << o->n_est) - 1u;
	uint32_t bit = 1u << k;

	if (rec.set.open && (rec.set.have & bit)) {
		/* a second frame of the same id: the open set stays incomplete */
		rec.incomplete_sets++;
		close_set();
	}
	if (!rec.set.open) {
		memset(&rec.set, 0, sizeof(rec.set));
		rec.set.open = true;
		rec.set.first_us = t_us;
		expire(o, t_us);
		if (!rec.any_set) {
			/* gripd's first step: the triggers before it were never answered */
			while (rec.pend_len > 1) {
				pending_pop();
				rec.unanswered++;
				rec.unanswered_start++;
			}
		}
		rec.any_set = true;
		if (rec.pend_len > 0) {
			rec.set.paired = true;
			rec.set.trigger_us = pending_pop();
			if (rec.n_lat_first < REC_MAX_SETS)
				rec.lat_first_us[rec.n_lat_first++] = t_us - rec.set.trigger_us;
		}
	}
	rec.set.have |= bit;
	if (rec.set.have == all) {
		rec.complete_sets++;
		if (rec.set.paired && rec.n_lat_set < REC_MAX_SETS)
			rec.lat_set_us[rec.n_lat_set++] = t_us - rec.set.trigger_us;
		close_set();
	}
}

static void on_frame(const struct rec_opts *o, const struct can_frame *cf, int64_t t_us)
{
	uint32_t id = cf->can_id & (cf->can_id & CAN_EFF_FLAG ? CAN_EFF_MASK : CAN_SFF_MASK);
	int k;

	if (rec.frames == 0)
		rec.first_frame_us = t_us;
	rec.last_frame_us = t_us;
	rec.frames++;
	if (cf->can_id & CAN_ERR_FLAG) {
		rec.error_frames++;
		return;
	}
	if (cf->can_id & CAN_RTR_FLAG)
		return;
	if (id == o->trigger_id) {
		rec.triggers++;
		pending_push(t_us);
		return;
	}
	for (k = 0; k < o->n_est; k++) {
		if (id == o->est_ids[k]) {
			on_estimate(o, k, t_us);
			return;
		}
	}
}

/* receive: one frame with its kernel time stamp and the drop count. */
static int receive(int fd, struct can_frame *cf, int64_t *t_us)
{
	char ctrl[CMSG_SPACE(sizeof(struct timeval)) + CMSG_SPACE(sizeof(uint32_t))];
	struct iovec iov = { cf, sizeof(*cf) };
	struct msghdr msg;
	struct cmsghdr *cm;
	bool have_ts = false;
	ssize_t n;

	memset(&msg, 0, sizeof(msg));
	msg.msg_iov = &iov;
	msg.msg_iovlen = 1;
	msg.msg_control = ctrl;
	msg.msg_controllen = sizeof(ctrl);
	n = recvmsg(fd, &msg, MSG_DONTWAIT);
	if (n < 0)
		return -errno;
	if (n != (ssize_t)sizeof(*cf))
		return -EBADMSG;
	for (cm = CMSG_FIRSTHDR(&msg); cm != NULL; cm = CMSG_NXTHDR(&msg, cm)) {
		if (cm->cmsg_level != SOL_SOCKET)
			continue;
		if (cm->cmsg_type == SO_TIMESTAMP && cm->cmsg_len >= CMSG_LEN(sizeof(struct timeval))) {
			struct timeval tv;

			memcpy(&tv, CMSG_DATA(cm), sizeof(tv));
			*t_us = (int64_t)tv.tv_sec * 1000000 + (int64_t)tv.tv_usec;
			have_ts = true;
		} else if (cm->cmsg_type == SO_RXQ_OVFL && cm->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
			uint32_t ovfl;

			memcpy(&ovfl, CMSG_DATA(cm), sizeof(ovfl));
			/* cumulative in the kernel, from the socket's creation */
			rec.dropped += (uint32_t)(ovfl - rec.ovfl_last);
			rec.ovfl_last = ovfl;
		}
	}
	if (!have_ts) {
		rec.no_timestamp++;
		*t_us = now_real_us();
	}
	return 0;
}

static int cmp_i64(const void *a, const void *b)
{
	int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;

	return (x > y) - (x < y);
}

/* stats: median, 99th percentile (nearest rank) and maximum of v[0..n-1]
 * (sorted in place), in ms. */
static void stats(int64_t *v, size_t n, double *med, double *p99, double *max)
{
	size_t r;

	*med = *p99 = *max = 0.0;
	if (n == 0)
		return;
	qsort(v, n, sizeof(v[0]), cmp_i64);
	*med = n % 2 ? (double)v[n / 2] : 0.5 * (double)(v[n / 2 - 1] + v[n / 2]);
	r = (99 * n + 99) / 100;   /* ceil(0.99 n), 1-based */
	*p99 = (double)v[r - 1];
	*max = (double)v[n - 1];
	*med /= 1000.0;
	*p99 /= 1000.0;
	*max /= 1000.0;
}

static void report(const struct rec_opts *o)
{
	double fm, fp, fx, sm, sp, sx;
	double span_s = rec.frames ? (double)(rec.last_frame_us - rec.first_frame_us) / 1e6 : 0.0;
	const char *label = o->emulated ? " [measured under QEMU TCG emulation, not the product's latency]" : "";

	stats(rec.lat_first_us, rec.n_lat_first, &fm, &fp, &fx);
	stats(rec.lat_set_us, rec.n_lat_set, &sm, &sp, &sx);
	printf("hil_recorder: %" PRIu64 " frames in %.3f s on %s: %" PRIu64 " trigger frames (0x%03" PRIX32
	       "), %" PRIu64 " estimate sets (%" PRIu64 " complete, %" PRIu64 " incomplete, %" PRIu64
	       " without a trigger: heartbeats), %" PRIu64 " error frames\n",
	       rec.frames, span_s, o->ifname, rec.triggers, o->trigger_id, rec.sets, rec.complete_sets,
	       rec.incomplete_sets, rec.orphan_sets, rec.error_frames);
	printf("hil_recorder: trigger frames without an estimate set: %" PRIu64 " (%" PRIu64
	       " before gripd's first step, %" PRIu64 " later, %d still waiting at the end)\n",
	       rec.unanswered + (uint64_t)rec.pend_len, rec.unanswered_start,
	       rec.unanswered - rec.unanswered_start, rec.pend_len);
	/* the kernel sends the SO_RXQ_OVFL count only once it is not zero */
	printf("hil_recorder: dropped frames (SO_RXQ_OVFL): %" PRIu64 "; frames without a kernel time stamp: %" PRIu64 "\n",
	       rec.dropped, rec.no_timestamp);
	printf("hil_recorder: latency trigger -> first estimate frame: median %.3f ms, p99 %.3f ms, max %.3f ms (%zu sets)%s\n",
	       fm, fp, fx, rec.n_lat_first, label);
	printf("hil_recorder: latency trigger -> complete estimate set: median %.3f ms, p99 %.3f ms, max %.3f ms (%zu sets)%s\n",
	       sm, sp, sx, rec.n_lat_set, label);
	/* One line for scripts: key=value, times in microseconds. */
	printf("HIL-RECORDER frames=%" PRIu64 " triggers=%" PRIu64 " sets=%" PRIu64 " complete_sets=%" PRIu64
	       " incomplete_sets=%" PRIu64 " orphan_sets=%" PRIu64 " unanswered=%" PRIu64
	       " unanswered_start=%" PRIu64 " waiting=%d error_frames=%" PRIu64 " dropped=%" PRIu64
	       " no_timestamp=%" PRIu64 " lat_first_med_us=%.0f lat_first_p99_us=%.0f lat_first_max_us=%.0f"
	       " lat_set_med_us=%.0f lat_set_p99_us=%.0f lat_set_max_us=%.0f paired=%zu emulated=%d\n",
	       rec.frames, rec.triggers, rec.sets, rec.complete_sets, rec.incomplete_sets, rec.orphan_sets,
	       rec.unanswered, rec.unanswered_start, rec.pend_len, rec.error_frames, rec.dropped,
	       rec.no_timestamp, fm * 1000.0, fp * 1000.0, fx * 1000.0, sm * 1000.0, sp * 1000.0, sx * 1000.0,
	       rec.n_lat_set, o->emulated ? 1 : 0);
}

int main(int argc, char **argv)
{
	struct rec_opts o;
	struct sigaction sa;
	FILE *log = NULL;
	int64_t start_us, last_rx_us;
	int fd, k;

	if (parse_args(argc, argv, &o) < 0)
		return 2;
	fd = open_socket(&o);
	if (fd < 0)
		return 2;
	if (o.log_path != NULL) {
		log = strcmp(o.log_path, "-") == 0 ? stdout : fopen(o.log_path, "w");
		if (log == NULL) {
			fprintf(stderr, "hil_recorder: -o %s: %s\n", o.log_path, strerror(errno));
			return 2;
		}
	}
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	if (o.ready_path != NULL) {
		FILE *r = fopen(o.ready_path, "w");

		if (r == NULL) {
			fprintf(stderr, "hil_recorder: -r %s: %s\n", o.ready_path, strerror(errno));
			return 2;
		}
		fclose(r);
	}
	start_us = now_mono_us();
	last_rx_us = start_us;
	while (!rec_stop) {
		struct pollfd p = { fd, POLLIN, 0 };
		int64_t now;

		k = poll(&p, 1, REC_POLL_MS);
		if (k < 0 && errno != EINTR) {
			fprintf(stderr, "hil_recorder: poll: %s\n", strerror(errno));
			break;
		}
		for (;;) {
			struct can_frame cf;
			int64_t t_us;
			int r = receive(fd, &cf, &t_us);

			if (r == -EAGAIN || r == -EWOULDBLOCK || r == -EINTR)
				break;
			if (r < 0) {
				fprintf(stderr, "hil_recorder: recvmsg: %s\n", strerror(-r));
				rec_stop = 1;
				break;
			}
			on_frame(&o, &cf, t_us);
			if (log != NULL)
				log_frame(log, o.ifname, t_us, &cf);
			last_rx_us = now_mono_us();
			if (o.max_frames != 0 && rec.frames >= o.max_frames) {
				rec_stop = 1;
				break;
			}
		}
		now = now_mono_us();
		if (o.duration_s > 0.0 && (double)(now - start_us) >= o.duration_s * 1e6)
			break;
		if (o.idle_s > 0.0 && rec.frames > 0 && (double)(now - last_rx_us) >= o.idle_s * 1e6)
			break;
	}
	/* what is still queued when we were told to stop */
	for (;;) {
		struct can_frame cf;
		int64_t t_us;

		if (receive(fd, &cf, &t_us) < 0)
			break;
		on_frame(&o, &cf, t_us);
		if (log != NULL)
			log_frame(log, o.ifname, t_us, &cf);
	}
	if (rec.set.open)
		rec.incomplete_sets++;
	close_set();
	if (log != NULL && log != stdout && fclose(log) != 0) {
		fprintf(stderr, "hil_recorder: -o %s: %s\n", o.log_path, strerror(errno));
		return 2;
	}
	if (log == stdout)
		fflush(stdout);
	report(&o);
	close(fd);
	return 0;
}
