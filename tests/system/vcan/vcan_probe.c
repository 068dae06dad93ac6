/* vcan_probe: checks the SocketCAN features gripd relies on, on a real vcan:
 * CAN_RAW filters, error frames through CAN_RAW_ERR_FILTER, kernel receive
 * timestamps (SO_TIMESTAMP), queue overflow counts (SO_RXQ_OVFL); prints the
 * loopback latency. Built static, so that it runs in the busybox guest too.
 *
 *   vcan_probe [-i IFACE] [-n FRAMES] [-e]     (-e: the figures come from an
 *                                               emulated machine; say so)
 * Exit status 0 when every check passed, 1 when one failed, 2 on a usage or
 * set-up error (no PF_CAN, no such interface).
 */
#include <errno.h>
#include <inttypes.h>
#include <net/if.h>
#include <poll.h>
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

enum { PROBE_MAX_FRAMES = 20000 };
enum { PROBE_POLL_MS = 1000 };    /* a frame not back within 1 s is lost */
enum { PROBE_QUIET_MS = 100 };    /* how long "no more frames" is watched */
enum { PROBE_FLOOD = 200 };       /* frames sent at a socket that cannot take them */

static int probe_failures;

static void probe_fail(const char *what)
{
	printf("vcan_probe: FAIL: %s\n", what);
	probe_failures++;
}

static int64_t probe_now_us(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_REALTIME, &ts); /* SO_TIMESTAMP is CLOCK_REALTIME */
	return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

/* CLOCK_REALTIME less CLOCK_MONOTONIC, us: constant unless the wall clock
 * was stepped (a guest that sets its clock from the host while booting). */
static int64_t probe_wall_offset_us(void)
{
	struct timespec m;

	clock_gettime(CLOCK_MONOTONIC, &m);
	return probe_now_us() - ((int64_t)m.tv_sec * 1000000 + m.tv_nsec / 1000);
}

static int probe_open(int ifindex, const char *ifname)
{
	struct sockaddr_can addr;
	int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);

	if (s < 0) {
		printf("vcan_probe: socket(PF_CAN, SOCK_RAW, CAN_RAW): %s\n", strerror(errno));
		exit(2);
	}
	memset(&addr, 0, sizeof(addr));
	addr.can_family = AF_CAN;
	addr.can_ifindex = ifindex;
	if (bind(s, (const struct sockaddr *)&addr, sizeof(addr)) < 0) {
		printf("vcan_probe: bind to %s: %s\n", ifname, strerror(errno));
		exit(2);
	}
	return s;
}

static void probe_setsockopt(int s, int level, int name, const void *val, socklen_t len, const char *what)
{
	if (setsockopt(s, level, name, val, len) < 0) {
		printf("vcan_probe: setsockopt %s: %s\n", what, strerror(errno));
		exit(2);
	}
}

/* One received frame with what recvmsg said about it. */
struct probe_rx {
	struct can_frame frame;
	int64_t kernel_us;  /* SO_TIMESTAMP, CLOCK_REALTIME, us; -1 when absent */
	uint32_t drops;     /* SO_RXQ_OVFL total so far (absent means none yet) */
};

/* probe_recv: one frame within timeout_ms; 1 received, 0 none, -errno. */
static int probe_recv(int s, int timeout_ms, struct probe_rx *ret)
{
	union {
		char buf[CMSG_SPACE(sizeof(struct timeval)) + CMSG_SPACE(sizeof(uint32_t))];
		struct cmsghdr align;
	} ctrl;
	struct probe_rx rx;
	struct iovec iov;
	struct msghdr msg;
	struct cmsghdr *c;
	struct pollfd pfd = { .fd = s, .events = POLLIN, .revents = 0 };
	ssize_t n;
	int p = poll(&pfd, 1, timeout_ms);

	if (p < 0)
		return -errno;
	if (p == 0)
		return 0;
	memset(&rx, 0, sizeof(rx));
	rx.kernel_us = -1;
	iov.iov_base = &rx.frame;
	iov.iov_len = sizeof(rx.frame);
	memset(&msg, 0, sizeof(msg));
	msg.msg_iov = &iov;
	msg.msg_iovlen = 1;
	msg.msg_control = ctrl.buf;
	msg.msg_controllen = sizeof(ctrl.buf);
	n = recvmsg(s, &msg, 0);
	if (n < 0)
		return -errno;
	if ((size_t)n != sizeof(struct can_frame))
		return -EPROTO;
	for (c = CMSG_FIRSTHDR(&msg); c != NULL; c = CMSG_NXTHDR(&msg, c)) {
		if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMP) {
			struct timeval tv;

			memcpy(&tv, CMSG_DATA(c), sizeof(tv));
			rx.kernel_us = (int64_t)tv.tv_sec * 1000000 + tv.tv_usec;
		} else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
			memcpy(&rx.drops, CMSG_DATA(c), sizeof(rx.drops));
		}
	}
	*ret = rx;
	return 1;
}

static void probe_send(int s, const struct can_frame *f)
{
	ssize_t n = write(s, f, sizeof(*f));

	if (n != (ssize_t)sizeof(*f)) {
		printf("vcan_probe: write id 0x%" PRIx32 ": %s\n", f->can_id, n < 0 ? strerror(errno) : "short write");
		exit(2);
	}
}

static int probe_same(const struct can_frame *a, const struct can_frame *b)
{
	return a->can_id == b->can_id && a->len == b->len && memcmp(a->data, b->data, a->len) == 0;
}

static struct can_frame probe_frame(canid_t id, uint8_t len, const char *data)
{
	struct can_frame f;

	memset(&f, 0, sizeof(f));
	f.can_id = id;
	f.len = len;
	memcpy(f.data, data, len);
	return f;
}

/* The receiver's filters: one standard id, one extended id, one standard range. */
static const struct can_filter probe_filters[] = {
	{ .can_id = 0x123, .can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG },
	{ .can_id = 0x18DAF110 | CAN_EFF_FLAG, .can_mask = CAN_EFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG },
	{ .can_id = 0x200, .can_mask = 0x700 | CAN_EFF_FLAG | CAN_RTR_FLAG }, /* 0x200..0x2FF */
};
static const can_err_mask_t probe_err_mask = CAN_ERR_BUSOFF | CAN_ERR_CRTL;

static void probe_setup_rx(int s)
{
	int on = 1;
	struct can_filter got[8];
	socklen_t len = sizeof(got);

	probe_setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, probe_filters, sizeof(probe_filters), "CAN_RAW_FILTER");
	probe_setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &probe_err_mask, sizeof(probe_err_mask), "CAN_RAW_ERR_FILTER");
	probe_setsockopt(s, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof(on), "SO_TIMESTAMP");
	probe_setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on), "SO_RXQ_OVFL");
	if (getsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, got, &len) < 0 || len != sizeof(probe_filters) ||
	    memcmp(got, probe_filters, sizeof(probe_filters)) != 0)
		probe_fail("CAN_RAW_FILTER read back differs from what was set");
}

/* Frames sent, and whether the receiver's filters must let each through. */
struct probe_case {
	const char *what;
	struct can_frame frame;
	int delivered;
};

static int probe_filter_cases(int tx, int rx)
{
	const struct probe_case cases[] = {
		{ "standard 0x123, 8 bytes", probe_frame(0x123, 8, "\x11\x22\x33\x44\x55\x66\x77\x88"), 1 },
		{ "standard 0x124", probe_frame(0x124, 2, "\x01\x02"), 0 },
		{ "extended 0x00000123 (same bits as 0x123)", probe_frame(0x123 | CAN_EFF_FLAG, 1, "\x09"), 0 },
		{ "extended 0x18DAF110, 3 bytes", probe_frame(0x18DAF110 | CAN_EFF_FLAG, 3, "\x02\x10\x03"), 1 },
		{ "extended 0x18DAF111", probe_frame(0x18DAF111 | CAN_EFF_FLAG, 3, "\x02\x10\x03"), 0 },
		{ "standard 0x2A5, no data", probe_frame(0x2A5, 0, ""), 1 },
		{ "remote request 0x123", probe_frame(0x123 | CAN_RTR_FLAG, 0, ""), 0 },
		{ "standard 0x7FF", probe_frame(0x7FF, 8, "\xff\xff\xff\xff\xff\xff\xff\xff"), 0 },
		{ "error frame: bus-off", probe_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, CAN_ERR_DLC, "\0\0\0\0\0\0\0\0"), 1 },
		{ "error frame: lost arbitration (not in the error mask)",
		  probe_frame(CAN_ERR_FLAG | CAN_ERR_LOSTARB, CAN_ERR_DLC, "\x05\0\0\0\0\0\0\0"), 0 },
		{ "error frame: controller error-passive",
		  probe_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, CAN_ERR_DLC, "\0\x10\0\0\0\0\0\0"), 1 },
		{ "extended 0x18DAF110 again, 8 bytes", probe_frame(0x18DAF110 | CAN_EFF_FLAG, 8, "gripd-ok"), 1 },
	};
	const size_t ncases = sizeof(cases) / sizeof(cases[0]);
	size_t i, want = 0, delivered = 0, held = 0;
	struct probe_rx r;
	int64_t t_first = probe_now_us(), prev_us = 0, offset0 = probe_wall_offset_us();
	int got, stamps_judged = 1;
	char msg[160];

	for (i = 0; i < ncases; i++)
		probe_send(tx, &cases[i].frame);
	for (i = 0; i < ncases; i++) {
		if (!cases[i].delivered) {
			held++;
			continue;
		}
		got = probe_recv(rx, PROBE_POLL_MS, &r);
		if (got <= 0) {
			snprintf(msg, sizeof(msg), "%s: not received (%s)", cases[i].what, got < 0 ? strerror(-got) : "timeout");
			probe_fail(msg);
			return -1;
		}
		want++;
		if (!probe_same(&r.frame, &cases[i].frame)) {
			snprintf(msg, sizeof(msg), "expected %s, received id 0x%08" PRIx32 " len %u", cases[i].what,
			         r.frame.can_id, r.frame.len);
			probe_fail(msg);
			continue;
		}
		if (stamps_judged &&
		    (r.kernel_us < t_first || r.kernel_us < prev_us || r.kernel_us > probe_now_us())) {
			int64_t step = probe_wall_offset_us() - offset0;

			/* a wall clock stepped by more than 1 ms during the round
			 * (a guest setting its clock while it boots) moves the
			 * window, not the kernel's stamps: said, and the rest of
			 * this round's stamps not judged (the latency rounds
			 * below judge them again) */
			if (step > 1000 || step < -1000) {
				printf("vcan_probe: %s: the wall clock was stepped by %" PRId64
				       " us during the round; its stamps are not judged\n", cases[i].what, step);
				stamps_judged = 0;
			} else {
				snprintf(msg, sizeof(msg), "%s: kernel timestamp %" PRId64 " us outside the send window or not monotonic",
				         cases[i].what, r.kernel_us);
				probe_fail(msg);
			}
		}
		prev_us = r.kernel_us;
		delivered++;
	}
	got = probe_recv(rx, PROBE_QUIET_MS, &r);
	if (got > 0) {
		snprintf(msg, sizeof(msg), "a filtered-out frame got through: id 0x%08" PRIx32, r.frame.can_id);
		probe_fail(msg);
	}
	/* The sender must not hear its own frames (CAN_RAW_RECV_OWN_MSGS is off by default). */
	got = probe_recv(tx, 0, &r);
	if (got > 0) {
		snprintf(msg, sizeof(msg), "the sending socket received id 0x%08" PRIx32, r.frame.can_id);
		probe_fail(msg);
	}
	printf("vcan_probe: filters: %zu frames sent (standard, extended, remote, error), %zu delivered as expected of %zu, %zu held back by CAN_RAW_FILTER / CAN_RAW_ERR_FILTER\n",
	       ncases, delivered, want, held);
	return 0;
}

/* A socket with the smallest receive buffer, flooded: SO_RXQ_OVFL must count
 * every frame that did not fit. */
static void probe_overflow(int tx, int ifindex, const char *ifname)
{
	int s = probe_open(ifindex, ifname), on = 1, rcvbuf = 0, got;
	const struct can_filter only = { .can_id = 0x3FF, .can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG };
	uint32_t received = 0, drops = 0, i;
	struct probe_rx r;
	char msg[160];

	probe_setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, &only, sizeof(only), "CAN_RAW_FILTER");
	probe_setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on), "SO_RXQ_OVFL");
	probe_setsockopt(s, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf), "SO_RCVBUF"); /* the kernel's minimum */
	for (i = 0; i < PROBE_FLOOD; i++) {
		struct can_frame f = probe_frame(0x3FF, 4, "\0\0\0\0");

		memcpy(f.data, &i, sizeof(i));
		probe_send(tx, &f);
	}
	while ((got = probe_recv(s, PROBE_QUIET_MS, &r)) > 0)
		received++;
	/* A frame carries the drop count as it stood when it was queued: the
	 * queue is empty now, so one more frame brings the final count. */
	probe_send(tx, &(struct can_frame){ .can_id = 0x3FF, .len = 0 });
	got = probe_recv(s, PROBE_POLL_MS, &r);
	if (got <= 0)
		probe_fail("overflow: the frame after the flood was not received");
	else
		drops = r.drops;
	close(s);
	printf("vcan_probe: overflow: %d frames sent to a socket with the minimum receive buffer: %" PRIu32 " received, %" PRIu32 " counted dropped by SO_RXQ_OVFL\n",
	       PROBE_FLOOD, received, drops);
	if (received == 0 || drops == 0 || received + drops != PROBE_FLOOD) {
		snprintf(msg, sizeof(msg), "overflow: received %" PRIu32 " + dropped %" PRIu32 " should be %d, both non-zero",
		         received, drops, PROBE_FLOOD);
		probe_fail(msg);
	}
}

static int probe_cmp(const void *a, const void *b)
{
	int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;

	return (x > y) - (x < y);
}

static int64_t lat_send_us[PROBE_MAX_FRAMES]; /* write() to kernel receive timestamp */
static int64_t lat_user_us[PROBE_MAX_FRAMES]; /* kernel receive timestamp to recvmsg() return */

/* Ping through vcan one frame at a time; the payload carries the sequence. */
static void probe_latency(int tx, int rx, uint32_t frames, int emulated)
{
	uint32_t i, seq;
	uint32_t drops = 0;
	struct probe_rx r;
	char msg[160];
	int got;

	for (i = 0; i < frames; i++) {
		struct can_frame f = probe_frame(0x200 | (i & 0xFF), 8, "\0\0\0\0\xa5\x5a\xc3\x3c");
		int64_t t_send, t_user;

		memcpy(f.data, &i, sizeof(i));
		t_send = probe_now_us();
		probe_send(tx, &f);
		got = probe_recv(rx, PROBE_POLL_MS, &r);
		t_user = probe_now_us();
		if (got <= 0) {
			snprintf(msg, sizeof(msg), "latency frame %" PRIu32 " not received (%s)", i, got < 0 ? strerror(-got) : "timeout");
			probe_fail(msg);
			return;
		}
		memcpy(&seq, r.frame.data, sizeof(seq));
		if (!probe_same(&r.frame, &f) || seq != i) {
			snprintf(msg, sizeof(msg), "latency frame %" PRIu32 ": received id 0x%03" PRIx32 " seq %" PRIu32, i, r.frame.can_id, seq);
			probe_fail(msg);
			return;
		}
		/* the timestamp has 1 us resolution, the clock reads below it truncated */
		if (r.kernel_us < 0 || r.kernel_us + 1 < t_send || r.kernel_us > t_user) {
			snprintf(msg, sizeof(msg), "latency frame %" PRIu32 ": kernel timestamp %" PRId64 " not within [%" PRId64 ", %" PRId64 "]",
			         i, r.kernel_us, t_send, t_user);
			probe_fail(msg);
			return;
		}
		lat_send_us[i] = r.kernel_us > t_send ? r.kernel_us - t_send : 0;
		lat_user_us[i] = t_user > r.kernel_us ? t_user - r.kernel_us : 0;
		drops = r.drops;
	}
	if (drops != 0) {
		snprintf(msg, sizeof(msg), "latency run: SO_RXQ_OVFL reports %" PRIu32 " dropped frames", drops);
		probe_fail(msg);
	}
	qsort(lat_send_us, frames, sizeof(lat_send_us[0]), probe_cmp);
	qsort(lat_user_us, frames, sizeof(lat_user_us[0]), probe_cmp);
	printf("vcan_probe: loopback latency over %" PRIu32 " frames, %s:\n", frames,
	       emulated ? "MEASURED UNDER EMULATION (QEMU TCG guest), not the product's latency"
	                : "measured on this host");
	printf("vcan_probe:   write() to kernel receive timestamp: median %" PRId64 " us, max %" PRId64 " us\n",
	       lat_send_us[frames / 2], lat_send_us[frames - 1]);
	printf("vcan_probe:   kernel receive timestamp to recvmsg() return: median %" PRId64 " us, max %" PRId64 " us\n",
	       lat_user_us[frames / 2], lat_user_us[frames - 1]);
	printf("vcan_probe:   dropped frames (SO_RXQ_OVFL): %" PRIu32 "\n", drops);
}

int main(int argc, char **argv)
{
	const char *ifname = "vcan0";
	unsigned long frames = 500;
	int emulated = 0, opt, tx, rx, ifindex;
	char *end;

	while ((opt = getopt(argc, argv, "i:n:e")) != -1) {
		switch (opt) {
		case 'i':
			ifname = optarg;
			break;
		case 'n':
			errno = 0;
			frames = strtoul(optarg, &end, 10);
			if (errno != 0 || *end != '\0' || frames < 1 || frames > PROBE_MAX_FRAMES) {
				fprintf(stderr, "vcan_probe: -n '%s': a frame count from 1 to %d\n", optarg, PROBE_MAX_FRAMES);
				return 2;
			}
			break;
		case 'e':
			emulated = 1;
			break;
		default:
			fprintf(stderr, "usage: vcan_probe [-i IFACE] [-n FRAMES] [-e]\n");
			return 2;
		}
	}
	ifindex = (int)if_nametoindex(ifname);
	if (ifindex == 0) {
		printf("vcan_probe: interface %s: %s\n", ifname, strerror(errno));
		return 2;
	}
	printf("vcan_probe: %s (index %d)\n", ifname, ifindex);
	tx = probe_open(ifindex, ifname);
	rx = probe_open(ifindex, ifname);
	probe_setup_rx(rx);
	/* the sender listens for our ids too, to prove it does not hear itself */
	probe_setsockopt(tx, SOL_CAN_RAW, CAN_RAW_FILTER, probe_filters, sizeof(probe_filters), "CAN_RAW_FILTER (sender)");
	probe_setsockopt(tx, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &probe_err_mask, sizeof(probe_err_mask), "CAN_RAW_ERR_FILTER (sender)");

	if (probe_filter_cases(tx, rx) == 0) {
		probe_overflow(tx, ifindex, ifname);
		probe_latency(tx, rx, (uint32_t)frames, emulated);
	}
	close(tx);
	close(rx);
	printf("vcan_probe: %s (%d failed checks)\n", probe_failures ? "FAIL" : "PASS", probe_failures);
	return probe_failures ? 1 : 0;
}
