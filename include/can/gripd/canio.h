/* canio: SocketCAN CAN_RAW sockets for the daemon — exactly the frames in use
 * (CAN_RAW_FILTER), error frames (bus-off, controller state), kernel receive
 * timestamps (SO_TIMESTAMP), frames the kernel dropped (SO_RXQ_OVFL), and
 * non-blocking send and receive with counters. Besides the daemon's timers,
 * the only module that reads a clock. */
#ifndef GRIPD_CANIO_H
#define GRIPD_CANIO_H

#include <net/if.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/canframe.h"

/* Ids one socket can filter for (gripd maps a handful of messages). */
#define CANIO_MAX_IDS 64

/* One id to receive. */
struct canio_id {
	uint32_t id;        /* 11-bit or 29-bit identifier, without flags */
	bool extended;      /* 29-bit identifier */
};

/* What canio_open() does besides the id filter. */
struct canio_options {
	bool fd_frames;     /* enable CAN FD (CAN_RAW_FD_FRAMES) */
	bool error_frames;  /* deliver error frames: bus-off, controller state, restarted, tx timeout */
};

/* Counters, each only ever incremented. */
struct canio_stats {
	uint64_t rx_frames;        /* data frames received */
	uint64_t rx_error_frames;  /* error frames received */
	uint64_t rx_dropped;       /* frames the kernel dropped: socket queue overflow (SO_RXQ_OVFL);
				    * known when the next frame after the overflow is received */
	uint64_t rx_no_timestamp;  /* frames without a kernel timestamp: clock read instead */
	uint64_t rx_bad_size;      /* reads that were not CAN_MTU or CANFD_MTU long */
	uint64_t tx_frames;        /* frames sent */
	uint64_t tx_dropped;       /* sends refused with EAGAIN/ENOBUFS: queue full, frame dropped */
	uint64_t tx_errors;        /* other send failures (ENETDOWN, ...) */
};

struct canio {
	int fd;                     /* CAN_RAW socket, non-blocking, -1 when closed */
	int ifindex;
	char ifname[IFNAMSIZ];
	bool fd_frames;             /* CAN FD enabled */
	bool ovfl_seen;             /* ovfl_last holds the kernel's drop count */
	uint32_t ovfl_last;         /* last SO_RXQ_OVFL value (cumulative in the kernel) */
	struct canio_stats stats;
};

/* What an error frame says (linux/can/error.h), decoded. */
struct canio_bus_error {
	uint32_t err_class;   /* CAN_ERR_* class bits of the id (linux/can/error.h) */
	uint8_t ctrl;         /* data[1]: CAN_ERR_CRTL_* controller state bits */
	bool bus_off;         /* CAN_ERR_BUSOFF */
	bool restarted;       /* CAN_ERR_RESTARTED: the controller is back */
	bool error_passive;   /* CAN_ERR_CRTL_{RX,TX}_PASSIVE */
	bool error_warning;   /* CAN_ERR_CRTL_{RX,TX}_WARNING */
};

/* One received frame. */
struct canio_rx {
	struct canframe frame;     /* time_us = t_real_us; an error frame has CANFRAME_ERROR
				    * and its class bits (CAN_ERR_*, without CAN_ERR_FLAG)
				    * in frame.id */
	struct canio_bus_error bus_error; /* decoded when CANFRAME_ERROR */
	bool kernel_time;          /* t_* come from the kernel's receive timestamp */
	int64_t t_real_us;         /* receive time, CLOCK_REALTIME, us since the epoch */
	int64_t t_mono_us;         /* the same instant on CLOCK_MONOTONIC, us */
};

/* Opens a non-blocking CAN_RAW socket on interface ifname (bound to its
 * index) that receives exactly ids[0..n_ids-1] (data frames only, no remote
 * frames; n_ids = 0 receives no data frame: a send-only socket).
 * Errors: -EAFNOSUPPORT (the kernel has no CAN), -ENODEV (no such
 * interface), -ENAMETOOLONG, -E2BIG (more than CANIO_MAX_IDS), -EINVAL (id
 * out of range), or what socket/setsockopt/bind said. *c is left closed. */
int canio_open(struct canio *c, const char *ifname, const struct canio_id *ids, size_t n_ids,
	       const struct canio_options *opt);

/* Receives one frame. -EAGAIN when none is waiting; -EBADMSG for a read of
 * the wrong size (counted); other negative errno on a socket error. The
 * kernel's receive timestamp is used when present; only without one is a
 * clock read instead (counted in rx_no_timestamp). */
int canio_recv(struct canio *c, struct canio_rx *ret);

/* Sends one data frame (CANFRAME_FD: CAN FD, BRS and ESI as flagged; else
 * classic with len <= 8; time_us is ignored). -EAGAIN or -ENOBUFS when the queue is full
 * (counted in tx_dropped; the frame is lost, the caller does not retry: the
 * next cycle carries newer values); -EINVAL for a frame that cannot be sent
 * (remote, error, length), -EPROTONOSUPPORT for FD on a classic socket. */
int canio_send(struct canio *c, const struct canframe *f);

/* Frames canio_send_set() hands the kernel in one sendmmsg(). */
#define CANIO_SEND_MAX 16

/* Sends frames[0..n) in order, CANIO_SEND_MAX at a time in one sendmmsg()
 * each (more calls only after a refused frame). Each frame is judged and
 * counted as canio_send() would judge and count it, and a refused frame does
 * not stop the ones after it; unless ret_status is NULL, ret_status[i] is
 * what canio_send() would have returned for frames[i] (0 when sent). Returns
 * the number of frames sent. */
size_t canio_send_set(struct canio *c, const struct canframe *frames, size_t n, int *ret_status);

void canio_close(struct canio *c);

/* A sentence for an error canio_open() returned, for the daemon's log
 * ("the kernel has no CAN support ..." for -EAFNOSUPPORT). Never NULL. */
const char *canio_strerror(int err);

/* Decodes an error frame's class (f->id) and controller bits (f->data[1]);
 * canio_recv does it for every error frame (canio_rx.bus_error). Public so
 * that test_canio can check the decoding without a CAN socket. */
void canio_decode_error(const struct canframe *f, struct canio_bus_error *ret);

#endif
