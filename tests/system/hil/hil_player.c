/* hil_player: replays a candump -l log onto a CAN interface at its own time
 * stamps (like canplayer), error frames included. gripsim's --replay skips
 * error frames; on vcan a CAN_RAW socket may write a frame with CAN_ERR_FLAG
 * and every socket whose CAN_RAW_ERR_FILTER takes its class receives it, so
 * the bench plays gripsim's bus-off fault with this program to put the
 * error frames on the bus the way a controller's driver would.
 *
 *   hil_player [-i IFACE] LOG
 *
 * Exit status 0 when every frame was sent, 1 when a write failed, 2 on a
 * usage, set-up or log error.
 */
#include <errno.h>
#include <inttypes.h>
#include <net/if.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>

#include "gripd/candump.h"
#include "hil_can.h"

static int open_socket(const char *ifname)
{
	int fd = hil_can_socket("hil_player");

	if (fd < 0)
		return -1;
	/* send only: receive nothing, so no queue fills while we play */
	if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, NULL, 0) < 0) {
		fprintf(stderr, "hil_player: setsockopt(CAN_RAW_FILTER): %s\n", strerror(errno));
		close(fd);
		return -1;
	}
	return hil_can_bind(fd, ifname, "hil_player");
}

/* to_can: the log's frame as the kernel's struct; -EINVAL for CAN FD (the
 * bench is classic CAN). */
static int to_can(const struct canframe *f, struct can_frame *cf)
{
	if ((f->flags & CANFRAME_FD) || f->len > CAN_MAX_DLEN)
		return -EINVAL;
	memset(cf, 0, sizeof(*cf));
	if (f->flags & CANFRAME_ERROR)
		cf->can_id = CAN_ERR_FLAG | (f->id & CAN_ERR_MASK);
	else
		cf->can_id = f->id | ((f->flags & CANFRAME_EXTENDED) ? CAN_EFF_FLAG : 0u) |
			     ((f->flags & CANFRAME_REMOTE) ? CAN_RTR_FLAG : 0u);
	cf->len = f->len;
	if (!(f->flags & CANFRAME_REMOTE))
		memcpy(cf->data, f->data, f->len);
	return 0;
}

static void add_us(struct timespec *ts, uint64_t us)
{
	uint64_t ns = (uint64_t)ts->tv_nsec + (us % 1000000u) * 1000u;

	ts->tv_sec += (time_t)(us / 1000000u + ns / 1000000000u);
	ts->tv_nsec = (long)(ns % 1000000000u);
}

int main(int argc, char **argv)
{
	const char *ifname = "vcan0";
	struct candump_reader rd;
	struct candump_line l;
	const struct canframe *f = &l.frame;
	struct diag err;
	struct timespec start;
	uint64_t first_us = 0, sent = 0, errors_sent = 0;
	int c, fd, r, started = 0;
	FILE *in;

	while ((c = getopt(argc, argv, "i:h")) != -1) {
		if (c == 'i') {
			ifname = optarg;
		} else {
			fprintf(c == 'h' ? stdout : stderr,
				"Usage: hil_player [-i IFACE] LOG\n"
				"Replays a candump -l log onto IFACE (default vcan0) at its time stamps,\n"
				"error frames included.\n");
			return c == 'h' ? 0 : 2;
		}
	}
	if (optind + 1 != argc) {
		fprintf(stderr, "hil_player: one log file expected (see -h)\n");
		return 2;
	}
	in = fopen(argv[optind], "r");
	if (in == NULL) {
		fprintf(stderr, "hil_player: %s: %s\n", argv[optind], strerror(errno));
		return 2;
	}
	fd = open_socket(ifname);
	if (fd < 0)
		return 2;
	candump_reader_init(&rd, in, argv[optind]);
	while ((r = candump_read_frame(&rd, &l, &err)) == 1) {
		struct can_frame cf;
		struct timespec due;

		if (to_can(f, &cf) < 0) {
			fprintf(stderr, "hil_player: %s:%" PRIu64 ": a CAN FD frame: the bench plays classic CAN only\n",
				argv[optind], rd.line);
			return 2;
		}
		if (!started) {
			clock_gettime(CLOCK_MONOTONIC, &start);
			first_us = f->time_us;
			started = 1;
		}
		if (f->time_us < first_us) {
			fprintf(stderr, "hil_player: %s:%" PRIu64 ": time stamp before the first frame's\n",
				argv[optind], rd.line);
			return 2;
		}
		due = start;
		add_us(&due, f->time_us - first_us);
		while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due, NULL) == EINTR)
			;
		if (write(fd, &cf, sizeof(cf)) != (ssize_t)sizeof(cf)) {
			fprintf(stderr, "hil_player: write of %s:%" PRIu64 ": %s\n", argv[optind], rd.line,
				strerror(errno));
			return 1;
		}
		sent++;
		if (f->flags & CANFRAME_ERROR)
			errors_sent++;
	}
	if (r < 0) {
		char text[DIAG_FILE_MAX + DIAG_MSG_MAX];

		diag_format(&err, text, sizeof(text));
		fprintf(stderr, "hil_player: %s\n", text);
		return 2;
	}
	fclose(in);
	close(fd);
	printf("hil_player: %" PRIu64 " frames sent on %s, %" PRIu64 " of them error frames\n", sent, ifname,
	       errors_sent);
	return 0;
}
