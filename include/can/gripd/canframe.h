/* canframe: one CAN frame (classic, FD, remote or error) as gripd's layers pass it, whatever carried it: a candump log line (candump.h) or a SocketCAN socket (canio.h). */
#ifndef GRIPD_CANFRAME_H
#define GRIPD_CANFRAME_H

#include <stdbool.h>
#include <stdint.h>

#define CANFRAME_DATA_MAX 64      /* CAN FD payload, bytes */
#define CANFRAME_CLASSIC_MAX 8    /* classic payload, bytes */
#define CANFRAME_SFF_MAX 0x7FFu   /* largest standard (11-bit) id */
#define CANFRAME_EFF_MAX 0x1FFFFFFFu /* largest extended (29-bit) id */

/* canframe.flags */
enum canframe_flag {
	CANFRAME_EXTENDED = 1u << 0, /* 29-bit id; always set on an error frame */
	CANFRAME_REMOTE = 1u << 1,   /* remote request: len is the requested length, no data */
	CANFRAME_ERROR = 1u << 2,    /* error frame: id holds the CAN_ERR_* class bits
				      * (linux/can/error.h) without CAN_ERR_FLAG */
	CANFRAME_FD = 1u << 3,       /* CAN FD */
	CANFRAME_BRS = 1u << 4,      /* CAN FD: bit rate switch */
	CANFRAME_ESI = 1u << 5,      /* CAN FD: error state indicator */
};

struct canframe {
	uint64_t time_us;  /* when it was received or is due, microseconds on the caller's
			    * clock: a log's own time (candump), CLOCK_REALTIME (canio_recv),
			    * the service's time of the call that made it (service_out) */
	uint32_t id;       /* 11- or 29-bit id (CANFRAME_EXTENDED), without flags */
	uint8_t flags;     /* CANFRAME_* */
	uint8_t len;       /* payload bytes; a remote frame: the requested length */
	uint8_t len8_dlc;  /* a classic 8-byte frame sent with raw DLC 9..15, else 0 */
	uint8_t data[CANFRAME_DATA_MAX];
};

/* Payload lengths a CAN FD frame can carry: 0..8, 12, 16, 20, 24, 32, 48, 64. */
static inline bool canframe_fd_len_valid(unsigned len)
{
	return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 ||
	       len == 48 || len == 64;
}

#endif
