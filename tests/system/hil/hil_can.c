/* hil_can: the bench's CAN_RAW socket and its bind to an interface. */
#include "hil_can.h"

#include <errno.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>

int hil_can_socket(const char *prog)
{
	int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);

	if (fd < 0)
		fprintf(stderr, "%s: socket(PF_CAN, SOCK_RAW, CAN_RAW): %s\n", prog, strerror(errno));
	return fd < 0 ? -1 : fd;
}

int hil_can_bind(int fd, const char *ifname, const char *prog)
{
	struct sockaddr_can addr;
	unsigned idx = if_nametoindex(ifname);

	if (idx == 0) {
		fprintf(stderr, "%s: interface %s: %s\n", prog, ifname, strerror(errno));
		close(fd);
		return -1;
	}
	memset(&addr, 0, sizeof(addr));
	addr.can_family = AF_CAN;
	addr.can_ifindex = (int)idx;
	if (bind(fd, (struct sockaddr *)&addr, sizeof(addr)) < 0) {
		fprintf(stderr, "%s: bind to %s: %s\n", prog, ifname, strerror(errno));
		close(fd);
		return -1;
	}
	return fd;
}
