/* can_count: counts the CAN frames of given ids on an interface for a while,
 * and how many of them have one bit set (the estimate frames' VALID bit), so
 * that a guest script can tell whether gripd serves estimates. Static, no
 * libgripd: it runs in a guest with nothing but the kernel's SocketCAN.
 *
 *   can_count IFACE SECONDS BIT ID...
 * BIT: a bit position in DBC Intel numbering (byte = BIT / 8, bit = BIT % 8),
 * or -1 for none. IDs in decimal or 0x hex (standard ids).
 * Prints one line per id, "id 0x300 frames 123 bit 120", then
 * "total frames N bit M"; exit 0, or 2 on a usage or socket error. */
#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#define IDS_MAX 16

static double now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static int parse_long(const char *s, long min, long max, long *ret)
{
	char *end = NULL;
	long v;

	errno = 0;
	v = strtol(s, &end, 0);
	if (errno != 0 || end == s || *end != '\0' || v < min || v > max)
		return -1;
	*ret = v;
	return 0;
}

int main(int argc, char **argv)
{
	struct can_filter filters[IDS_MAX];
	unsigned long frames[IDS_MAX] = { 0 }, with_bit[IDS_MAX] = { 0 };
	unsigned long total = 0, total_bit = 0;
	struct sockaddr_can addr;
	long seconds, bit, v;
	int n_ids, i, fd;
	unsigned int idx;
	double end;

	if (argc < 5 || argc - 4 > IDS_MAX) {
		fprintf(stderr, "usage: can_count IFACE SECONDS BIT ID... (at most %d ids)\n", IDS_MAX);
		return 2;
	}
	if (parse_long(argv[2], 1, 3600, &seconds) < 0 || parse_long(argv[3], -1, 63, &bit) < 0) {
		fprintf(stderr, "can_count: bad SECONDS '%s' or BIT '%s'\n", argv[2], argv[3]);
		return 2;
	}
	n_ids = argc - 4;
	for (i = 0; i < n_ids; i++) {
		if (parse_long(argv[4 + i], 0, CAN_SFF_MASK, &v) < 0) {
			fprintf(stderr, "can_count: bad id '%s'\n", argv[4 + i]);
			return 2;
		}
		filters[i].can_id = (canid_t)v;
		filters[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
	}
	fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
	if (fd < 0) {
		fprintf(stderr, "can_count: socket(PF_CAN): %s\n", strerror(errno));
		return 2;
	}
	idx = if_nametoindex(argv[1]);
	if (idx == 0) {
		fprintf(stderr, "can_count: no interface %s: %s\n", argv[1], strerror(errno));
		return 2;
	}
	if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters,
		       (socklen_t)((size_t)n_ids * sizeof(filters[0]))) < 0) {
		fprintf(stderr, "can_count: CAN_RAW_FILTER: %s\n", strerror(errno));
		return 2;
	}
	memset(&addr, 0, sizeof(addr));
	addr.can_family = AF_CAN;
	addr.can_ifindex = (int)idx;
	if (bind(fd, (struct sockaddr *)&addr, sizeof(addr)) < 0) {
		fprintf(stderr, "can_count: bind %s: %s\n", argv[1], strerror(errno));
		return 2;
	}

	end = now_s() + (double)seconds;
	for (;;) {
		struct pollfd p = { .fd = fd, .events = POLLIN };
		double left = end - now_s();
		struct can_frame f;
		ssize_t r;

		if (left <= 0.0)
			break;
		if (poll(&p, 1, (int)(left * 1000.0) + 1) <= 0)
			continue;
		r = read(fd, &f, sizeof(f));
		if (r != (ssize_t)sizeof(f))
			continue;
		for (i = 0; i < n_ids; i++) {
			if ((f.can_id & CAN_SFF_MASK) != filters[i].can_id)
				continue;
			frames[i]++;
			total++;
			if (bit >= 0 && bit / 8 < f.can_dlc && (f.data[bit / 8] >> (bit % 8) & 1u)) {
				with_bit[i]++;
				total_bit++;
			}
		}
	}
	for (i = 0; i < n_ids; i++)
		printf("id 0x%03X frames %lu bit %lu\n", (unsigned)filters[i].can_id, frames[i], with_bit[i]);
	printf("total frames %lu bit %lu\n", total, total_bit);
	close(fd);
	return 0;
}
