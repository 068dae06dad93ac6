/* canio: SocketCAN CAN_RAW (Documentation/networking/can.rst): a filter for
 * exactly the ids in use, error frames, kernel receive timestamps through
 * recvmsg, and the kernel's dropped-frame count (SO_RXQ_OVFL). */
#include "gripd/canio.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

/* Room for the two control messages we ask for: SO_TIMESTAMP and SO_RXQ_OVFL
 * (plus slack for a 64-bit time value on 32-bit targets). */
#define CANIO_CMSG_SPACE (CMSG_SPACE(sizeof(struct timeval)) + CMSG_SPACE(sizeof(uint32_t)) + 64)

static void canio_reset(struct canio *c)
{
	memset(c, 0, sizeof(*c));
	c->fd = -1;
}

int canio_open(struct canio *c, const char *ifname, const struct canio_id *ids, size_t n_ids,
	       const struct canio_options *opt)
{
	struct can_filter filters[CANIO_MAX_IDS];
	struct sockaddr_can addr;
	unsigned int idx;
	size_t len, i;
	int fd, on = 1, r;

	canio_reset(c);
	len = strlen(ifname);
	if (len == 0)
		return -ENODEV;
	if (len >= IFNAMSIZ)
		return -ENAMETOOLONG;
	if (n_ids > CANIO_MAX_IDS)
		return -E2BIG;
	for (i = 0; i < n_ids; i++) {
		uint32_t max = ids[i].extended ? CAN_EFF_MASK : CAN_SFF_MASK;

		if (ids[i].id > max)
			return -EINVAL;
		/* Match id and frame format exactly; the RTR bit in the mask with
		 * RTR clear in the id keeps remote frames out. */
		filters[i].can_id = ids[i].id | (ids[i].extended ? CAN_EFF_FLAG : 0U);
		filters[i].can_mask = max | CAN_EFF_FLAG | CAN_RTR_FLAG;
	}

	/* The socket first: on a kernel without CAN this is where it says so
	 * (EAFNOSUPPORT), before any question about the interface. */
	fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
	if (fd < 0)
		return -errno;

	idx = if_nametoindex(ifname);
	if (idx == 0) {
		r = -ENODEV;
		goto fail;
	}
	if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, n_ids > 0 ? filters : NULL,
		       (socklen_t)(n_ids * sizeof(filters[0]))) < 0)
		goto fail_errno;
	if (opt != NULL && opt->error_frames) {
		can_err_mask_t mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF |
				      CAN_ERR_RESTARTED;

		if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof(mask)) < 0)
			goto fail_errno;
	}
	if (opt != NULL && opt->fd_frames) {
		if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof(on)) < 0)
			goto fail_errno;
		c->fd_frames = true;
	}
	if (setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof(on)) < 0)
		goto fail_errno;
	if (setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on)) < 0)
		goto fail_errno;

	memset(&addr, 0, sizeof(addr));
	addr.can_family = AF_CAN;
	addr.can_ifindex = (int)idx;
	if (bind(fd, (struct sockaddr *)&addr, sizeof(addr)) < 0)
		goto fail_errno;

	c->fd = fd;
	c->ifindex = (int)idx;
	memcpy(c->ifname, ifname, len + 1);
	return 0;

fail_errno:
	r = -errno;
fail:
	close(fd);
	c->fd_frames = false;
	return r;
}

static int64_t timespec_us(const struct timespec *ts)
{
	return (int64_t)ts->tv_sec * 1000000 + (int64_t)(ts->tv_nsec / 1000);
}

void canio_decode_error(const struct canframe *f, struct canio_bus_error *ret)
{
	memset(ret, 0, sizeof(*ret));
	ret->err_class = f->id & CAN_ERR_MASK;
	ret->ctrl = f->len > 1 ? f->data[1] : 0;
	ret->bus_off = (ret->err_class & CAN_ERR_BUSOFF) != 0;
	ret->restarted = (ret->err_class & CAN_ERR_RESTARTED) != 0;
	if (ret->err_class & CAN_ERR_CRTL) {
		ret->error_passive =
			(ret->ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
		ret->error_warning =
			(ret->ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
	}
}

/* The kernel's frame as the project's frame (canframe is what the service,
 * the logs and the tests all speak). */
static void from_kernel(const struct canfd_frame *k, bool fd, struct canframe *f)
{
	unsigned max = fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
	unsigned len = k->len > max ? max : k->len; /* never trust a length beyond the read */
	bool error = (k->can_id & CAN_ERR_FLAG) != 0;
	bool extended = error || (k->can_id & CAN_EFF_FLAG) != 0;

	memset(f, 0, sizeof(*f));
	if (error)
		f->flags |= CANFRAME_ERROR;
	if (extended)
		f->flags |= CANFRAME_EXTENDED;
	if (!error && (k->can_id & CAN_RTR_FLAG) != 0)
		f->flags |= CANFRAME_REMOTE;
	if (error)
		f->id = k->can_id & CAN_ERR_MASK; /* the class bits, as candump_parse gives them */
	else
		f->id = k->can_id & (extended ? CAN_EFF_MASK : CAN_SFF_MASK);
	f->len = (uint8_t)len;
	if (fd) {
		f->flags |= CANFRAME_FD;
		if (k->flags & CANFD_BRS)
			f->flags |= CANFRAME_BRS;
		if (k->flags & CANFD_ESI)
			f->flags |= CANFRAME_ESI;
	} else {
		const struct can_frame *c = (const struct can_frame *)(const void *)k;

		if (len == CAN_MAX_DLEN && c->len8_dlc > CAN_MAX_DLEN && c->len8_dlc <= CAN_MAX_RAW_DLC)
			f->len8_dlc = c->len8_dlc;
	}
	memcpy(f->data, k->data, len);
}

int canio_recv(struct canio *c, struct canio_rx *ret)
{
	struct canfd_frame frame;
	union {
		char buf[CANIO_CMSG_SPACE];
		struct cmsghdr align;
	} ctrl;
	struct iovec iov = { .iov_base = &frame, .iov_len = sizeof(frame) };
	struct msghdr msg;
	struct cmsghdr *cm;
	struct timeval tv = { 0, 0 };
	bool have_tv = false;
	struct timespec now_real, now_mono;
	int64_t t_real, age;
	ssize_t n;

	memset(&msg, 0, sizeof(msg));
	memset(&frame, 0, sizeof(frame));
	msg.msg_iov = &iov;
	msg.msg_iovlen = 1;
	msg.msg_control = ctrl.buf;
	msg.msg_controllen = sizeof(ctrl.buf);

	n = recvmsg(c->fd, &msg, MSG_DONTWAIT);
	if (n < 0)
		return -errno;
	if (n != (ssize_t)CAN_MTU && n != (ssize_t)CANFD_MTU) {
		c->stats.rx_bad_size++;
		return -EBADMSG;
	}

	for (cm = CMSG_FIRSTHDR(&msg); cm != NULL; cm = CMSG_NXTHDR(&msg, cm)) {
		if (cm->cmsg_level != SOL_SOCKET)
			continue;
		if (cm->cmsg_type == SO_TIMESTAMP && cm->cmsg_len >= CMSG_LEN(sizeof(tv))) {
			memcpy(&tv, CMSG_DATA(cm), sizeof(tv));
			have_tv = true;
		} else if (cm->cmsg_type == SO_RXQ_OVFL &&
			   cm->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
			uint32_t ovfl;

			memcpy(&ovfl, CMSG_DATA(cm), sizeof(ovfl));
			/* The kernel's count is cumulative over the socket's life
			 * (and wraps): add what is new since the last frame. */
			c->stats.rx_dropped += (uint32_t)(ovfl - c->ovfl_last);
			c->ovfl_last = ovfl;
			c->ovfl_seen = true;
		}
	}

	/* Both clocks right after the read: the kernel's realtime stamp is
	 * carried over to CLOCK_MONOTONIC by its age, so input timeouts do not
	 * jump when the wall clock is stepped. */
	clock_gettime(CLOCK_REALTIME, &now_real);
	clock_gettime(CLOCK_MONOTONIC, &now_mono);
	if (have_tv && (tv.tv_sec != 0 || tv.tv_usec != 0)) {
		t_real = (int64_t)tv.tv_sec * 1000000 + (int64_t)tv.tv_usec;
		age = timespec_us(&now_real) - t_real;
		if (age < 0)
			age = 0; /* the wall clock was stepped back in between */
		ret->kernel_time = true;
	} else {
		t_real = timespec_us(&now_real);
		age = 0;
		ret->kernel_time = false;
		c->stats.rx_no_timestamp++;
	}

	from_kernel(&frame, n == (ssize_t)CANFD_MTU, &ret->frame);
	ret->frame.time_us = t_real > 0 ? (uint64_t)t_real : 0;
	ret->t_real_us = t_real;
	ret->t_mono_us = timespec_us(&now_mono) - age;
	if (ret->frame.flags & CANFRAME_ERROR) {
		canio_decode_error(&ret->frame, &ret->bus_error);
		c->stats.rx_error_frames++;
	} else {
		memset(&ret->bus_error, 0, sizeof(ret->bus_error));
		c->stats.rx_frames++;
	}
	return 0;
}

/* The project's frame as the kernel's, checked as canio_send() documents;
 * *ret_mtu: the bytes to write. */
static int to_kernel(const struct canio *c, const struct canframe *f, struct canfd_frame *k,
		     size_t *ret_mtu)
{
	bool fd = f->flags & CANFRAME_FD, extended = f->flags & CANFRAME_EXTENDED;

	if (f->flags & (CANFRAME_REMOTE | CANFRAME_ERROR))
		return -EINVAL;
	if (fd && !c->fd_frames)
		return -EPROTONOSUPPORT;
	if (f->len > (fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN))
		return -EINVAL;
	if (f->id > (extended ? CAN_EFF_MASK : CAN_SFF_MASK))
		return -EINVAL;
	memset(k, 0, sizeof(*k));
	k->can_id = f->id | (extended ? CAN_EFF_FLAG : 0U);
	k->len = f->len;
	if (fd)
		k->flags = (uint8_t)(((f->flags & CANFRAME_BRS) ? CANFD_BRS : 0) |
				     ((f->flags & CANFRAME_ESI) ? CANFD_ESI : 0));
	memcpy(k->data, f->data, f->len);
	*ret_mtu = fd ? CANFD_MTU : CAN_MTU;
	return 0;
}

/* Counts a refused send (errno e) and returns it as canio_send() does. */
static int send_failed(struct canio *c, int e)
{
	if (e == EAGAIN || e == ENOBUFS)
		c->stats.tx_dropped++;
	else
		c->stats.tx_errors++;
	return -e;
}

/* Counts a send that wrote n of mtu bytes. */
static int send_done(struct canio *c, size_t n, size_t mtu)
{
	if (n != mtu) {
		c->stats.tx_errors++;
		return -EIO;
	}
	c->stats.tx_frames++;
	return 0;
}

int canio_send(struct canio *c, const struct canframe *f)
{
	struct canfd_frame k;
	size_t mtu;
	ssize_t n;
	int r = to_kernel(c, f, &k, &mtu);

	if (r < 0)
		return r;
	n = send(c->fd, &k, mtu, MSG_DONTWAIT | MSG_NOSIGNAL);
	if (n < 0)
		return send_failed(c, errno);
	return send_done(c, (size_t)n, mtu);
}

/* Up to CANIO_SEND_MAX frames. sendmmsg() reports an error only when its
 * first message failed; after a partial send its count says where the rest
 * begins, and the next call names the error of the first frame that did
 * not go (or sends it, if the queue drained meanwhile). */
static size_t send_chunk(struct canio *c, const struct canframe *frames, size_t n, int *ret_status)
{
	struct canfd_frame k[CANIO_SEND_MAX];
	struct iovec iov[CANIO_SEND_MAX];
	struct mmsghdr msg[CANIO_SEND_MAX];
	size_t at[CANIO_SEND_MAX]; /* msg[j] is frames[at[j]] */
	size_t m = 0, i, j, sent = 0;
	int r;

	memset(msg, 0, n * sizeof(msg[0]));
	for (i = 0; i < n; i++) {
		r = to_kernel(c, &frames[i], &k[m], &iov[m].iov_len);
		if (ret_status != NULL)
			ret_status[i] = r;
		if (r < 0)
			continue;
		iov[m].iov_base = &k[m];
		msg[m].msg_hdr.msg_iov = &iov[m];
		msg[m].msg_hdr.msg_iovlen = 1;
		at[m++] = i;
	}
	for (j = 0; j < m;) {
		r = sendmmsg(c->fd, &msg[j], (unsigned int)(m - j), MSG_DONTWAIT | MSG_NOSIGNAL);
		if (r <= 0) {
			/* msg[j] failed (a count of 0 cannot happen: taken as EIO
			 * so that the loop always moves on) */
			r = send_failed(c, r < 0 ? errno : EIO);
			if (ret_status != NULL)
				ret_status[at[j]] = r;
			j++;
			continue;
		}
		for (i = j; i < j + (size_t)r; i++) {
			int st = send_done(c, msg[i].msg_len, iov[i].iov_len);

			if (ret_status != NULL)
				ret_status[at[i]] = st;
			if (st == 0)
				sent++;
		}
		j += (size_t)r;
	}
	return sent;
}

size_t canio_send_set(struct canio *c, const struct canframe *frames, size_t n, int *ret_status)
{
	size_t done, sent = 0;

	for (done = 0; done < n; done += CANIO_SEND_MAX) {
		size_t chunk = n - done < CANIO_SEND_MAX ? n - done : CANIO_SEND_MAX;

		sent += send_chunk(c, frames + done, chunk, ret_status != NULL ? ret_status + done : NULL);
	}
	return sent;
}

void canio_close(struct canio *c)
{
	if (c->fd >= 0)
		close(c->fd);
	c->fd = -1;
}

const char *canio_strerror(int err)
{
	switch (err) {
	case -EAFNOSUPPORT:
		return "the kernel has no CAN support (socket(PF_CAN) failed with EAFNOSUPPORT; "
		       "load the can and can_raw modules, or replay a log with --input)";
	case -EPROTONOSUPPORT:
		return "the kernel has no CAN_RAW protocol (load the can_raw module)";
	case -ENODEV:
		return "no such network interface";
	case -ENAMETOOLONG:
		return "interface name too long";
	case -E2BIG:
		return "too many CAN ids for one socket's filter";
	case -EINVAL:
		return "invalid CAN id or option";
	case -ENETDOWN:
		return "the interface is down";
	case -EACCES:
	case -EPERM:
		return "not permitted (does a sandbox forbid AF_CAN?)";
	default:
		return strerror(-err);
	}
}
