/* Supervision of one input message: frame length, E2E CRC and alive counter, timeout, recovery. */
#ifndef GRIPD_SUPERVISE_H
#define GRIPD_SUPERVISE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/config.h"
#include "gripd/e2e.h"

struct canframe;

/*
 * What a receiving ECU checks before it uses a message (can.md, "End-to-end
 * protection"), in this order; the first failure decides the verdict and
 * the frame's signals are not used at all:
 *   1. kind: a remote frame, or CAN FD for a classic message or vice versa;
 *   2. DLC: a classic frame sent with a raw DLC of 9..15;
 *   3. length: shorter or longer than the DBC's message length;
 *   4. CRC (profile 1, 2, 5, Toyota's sum) with the configured data ID;
 *   5. alive counter (when checked): the same value again ("repeated": no new
 *      data) or a jump of more than MaxCounterDelta ("wrong sequence"). A
 *      jump of 2..MaxCounterDelta is accepted and counts the frames lost.
 *      After a wrong sequence the new value becomes the reference, so the
 *      next frame in sequence is good again.
 * Timeout: the message is timed out when no good frame arrived for
 * timeout_us (TimeoutCycles x GenMsgCycleTime, or Timeout=).
 * Recovery: after any rejection or a timeout the message is "healthy" again
 * once recovery_frames consecutive good frames arrived (RecoveryFrames=,
 * default 3), i.e. after about 3 cycle times.
 */

enum supervise_verdict {
	SUPERVISE_OK = 0,
	SUPERVISE_KIND,              /* remote frame, or FD / classic mismatch */
	SUPERVISE_BAD_DLC,           /* classic raw DLC 9..15 */
	SUPERVISE_SHORT,             /* fewer bytes than the DBC says */
	SUPERVISE_LONG,              /* more bytes than the DBC says */
	SUPERVISE_CRC,               /* checksum wrong */
	SUPERVISE_COUNTER_REPEATED,  /* alive counter did not move */
	SUPERVISE_COUNTER_WRONG,     /* alive counter jumped too far */
	SUPERVISE_X_MAX,
	SUPERVISE_INVALID = -1
};

/* Cumulative, one set per supervised message. */
struct supervise_counters {
	uint32_t frames;            /* frames of this id seen */
	uint32_t accepted;          /* passed every check */
	uint32_t wrong_kind;        /* SUPERVISE_KIND */
	uint32_t bad_dlc;           /* SUPERVISE_BAD_DLC */
	uint32_t short_frame;       /* SUPERVISE_SHORT */
	uint32_t long_frame;        /* SUPERVISE_LONG */
	uint32_t crc;               /* SUPERVISE_CRC */
	uint32_t counter_repeated;  /* SUPERVISE_COUNTER_REPEATED */
	uint32_t counter_wrong;     /* SUPERVISE_COUNTER_WRONG */
	uint32_t counter_lost;      /* frames lost, from accepted counter jumps */
	uint32_t timeouts;          /* transitions into timed out */
};

struct supervise_msg {
	/* resolved at init */
	uint32_t id;                /* 11- or 29-bit id */
	bool extended;
	bool fd;                    /* the DBC says CAN FD */
	uint8_t length;             /* bytes, from the DBC */
	struct e2e_protection e2e;  /* the profile and its parameters, built once */
	bool counter_check;
	uint8_t max_counter_delta;
	int64_t timeout_us;
	uint32_t recovery_frames;
	/* state */
	struct e2e_alive alive;     /* the counter's sequence (counter_check only) */
	int last_counter;           /* -1: none yet */
	bool have_good;
	int64_t last_good_us;       /* time of the last good frame */
	uint32_t good_run;          /* consecutive good frames since the last rejection or timeout */
	bool timed_out;             /* latched by supervise_poll until the next good frame */
	struct supervise_counters n;
};

/* Set up from the message's configuration and its DBC description.
 * Returns 0 or -EINVAL (a profile's bytes do not fit the message, timeout 0). */
int supervise_init(struct supervise_msg *m, const struct config_message *cm, uint32_t id,
		   bool extended, bool fd, uint8_t length, int64_t timeout_us,
		   uint32_t recovery_frames);

/* Check one frame received at t_us (its id is the caller's match) and
 * update state and counters. */
enum supervise_verdict supervise_frame(struct supervise_msg *m, const struct canframe *f,
				       int64_t t_us);

/* Timeout check at now_us: true while a good frame is younger than the
 * timeout and the message is not latched timed out. A transition into timed
 * out is counted once and resets the recovery run; the latch holds until the
 * next good frame, whatever now_us says (an earlier time does not undo it). */
bool supervise_poll(struct supervise_msg *m, int64_t now_us);

/* Something outside the message's own frames (a bus-off) says frames were
 * lost: its good run starts again from zero, so it must recover anew. */
void supervise_interrupt(struct supervise_msg *m);

/* The clock went back (the caller's time is earlier than frames already
 * seen): nothing received so far can be dated on the new clock, so the
 * message is timed out (latched, not counted as a timeout) and must recover
 * anew from frames on the new clock. */
void supervise_clock_back(struct supervise_msg *m);

/* Fresh (supervise_poll true) and recovered (good_run >= recovery_frames). */
bool supervise_healthy(const struct supervise_msg *m, int64_t now_us);

/* The time at which the message times out if nothing good arrives
 * (INT64_MAX if it never had a good frame or is already timed out).
 * Inline: the service asks it of every message for every frame. */
static inline int64_t supervise_deadline(const struct supervise_msg *m)
{
	if (!m->have_good || m->timed_out)
		return INT64_MAX;
	return m->last_good_us + m->timeout_us;
}

const char *supervise_verdict_name(enum supervise_verdict v);

/* "frames=.. accepted=.. short=.. ..." into buf; returns what snprintf returns. */
int supervise_counters_format(const struct supervise_counters *n, char *buf, size_t size);

#endif
