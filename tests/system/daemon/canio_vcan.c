/* canio on a real vcan (label vcan; in the QEMU guest here): the id filter
 * passes exactly the ids asked for (standard and extended apart, no remote
 * frames), receive times come from the kernel, frames the kernel dropped
 * when the socket queue overflowed are counted exactly (SO_RXQ_OVFL:
 * received + dropped = sent), frames go out and come back unchanged, one at
 * a time and as a set (canio_send_set: in order, a refused frame alone).
 * Usage: canio_vcan IFACE */
#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "gripd/canio.h"

static int failures;

#define CHECK(cond, ...)                                   \
	do {                                               \
		if (!(cond)) {                             \
			printf("canio_vcan: FAIL: " __VA_ARGS__); \
			printf("\n");                      \
			failures++;                        \
		}                                          \
	} while (0)

static int64_t mono_us(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static struct canframe frame(uint32_t id, bool ext, uint8_t len, uint8_t seed)
{
	struct canframe f;
	uint8_t i;

	memset(&f, 0, sizeof(f));
	f.id = id;
	f.flags = ext ? CANFRAME_EXTENDED : 0u;
	f.len = len;
	for (i = 0; i < len; i++)
		f.data[i] = (uint8_t)(seed + 17 * i);
	return f;
}

/* Receives what is waiting, for up to 200 ms after the last frame. */
static int drain(struct canio *c, struct canio_rx *got, int max)
{
	int n = 0;
	int64_t until = mono_us() + 200000;

	while (mono_us() < until) {
		if (n < max && canio_recv(c, &got[n]) == 0) {
			n++;
			until = mono_us() + 200000;
		} else {
			usleep(1000);
		}
	}
	return n;
}

static struct canio_rx got[64];

int main(int argc, char **argv)
{
	const char *ifname = argc > 1 ? argv[1] : "vcan0";
	struct canio rx, tx;
	struct canio_id ids[2] = { { 0x0B1, false }, { 0x0B1, true } };
	struct canio_options opt = { false, true };
	struct canframe f;
	int r, n, i, raw;
	int64_t t0;

	r = canio_open(&rx, ifname, ids, 2, &opt);
	CHECK(r == 0, "canio_open(%s): %s", ifname, canio_strerror(r));
	r = canio_open(&tx, ifname, NULL, 0, &opt);
	CHECK(r == 0, "canio_open(%s) for sending: %s", ifname, canio_strerror(r));
	if (failures)
		return 1;

	/* 1. The filter: only 0x0B1 standard and 0x0B1 extended come through. */
	t0 = mono_us();
	canio_send(&tx, (f = frame(0x0B1, false, 8, 1), &f));
	canio_send(&tx, (f = frame(0x0B2, false, 8, 2), &f));
	canio_send(&tx, (f = frame(0x0B1, true, 3, 3), &f));
	canio_send(&tx, (f = frame(0x1B1, true, 8, 4), &f));
	canio_send(&tx, (f = frame(0x0B0, false, 0, 5), &f));
	/* A remote frame of the same id, through a plain socket (canio sends data only). */
	raw = socket(PF_CAN, SOCK_RAW, CAN_RAW);
	if (raw >= 0) {
		struct sockaddr_can a;
		struct can_frame k;

		memset(&a, 0, sizeof(a));
		a.can_family = AF_CAN;
		a.can_ifindex = (int)if_nametoindex(ifname);
		memset(&k, 0, sizeof(k));
		k.can_id = 0x0B1 | CAN_RTR_FLAG;
		k.len = 8;
		CHECK(bind(raw, (struct sockaddr *)&a, sizeof(a)) == 0 && write(raw, &k, sizeof(k)) == CAN_MTU,
		      "sending a remote frame");
		close(raw);
	}
	canio_send(&tx, (f = frame(0x0B1, false, 8, 6), &f));
	CHECK(tx.stats.tx_frames == 6, "tx_frames %llu, 6 sent", (unsigned long long)tx.stats.tx_frames);
	n = drain(&rx, got, 64);
	CHECK(n == 3, "%d frames through the filter, expected 3", n);
	if (n == 3) {
		struct canframe w0 = frame(0x0B1, false, 8, 1), w1 = frame(0x0B1, true, 3, 3),
				     w2 = frame(0x0B1, false, 8, 6);

		CHECK(got[0].frame.id == 0x0B1 && !(got[0].frame.flags & CANFRAME_EXTENDED) && got[0].frame.len == 8 &&
			      memcmp(got[0].frame.data, w0.data, 8) == 0, "first frame not 0B1#... as sent");
		CHECK(got[1].frame.id == 0x0B1 && (got[1].frame.flags & CANFRAME_EXTENDED) && got[1].frame.len == 3 &&
			      memcmp(got[1].frame.data, w1.data, 3) == 0, "second frame not 000000B1#... as sent");
		CHECK(got[2].frame.id == 0x0B1 && !(got[2].frame.flags & CANFRAME_REMOTE) &&
			      memcmp(got[2].frame.data, w2.data, 8) == 0, "third frame not the last 0B1");
	}
	for (i = 0; i < n; i++) {
		CHECK(got[i].kernel_time, "frame %d without a kernel timestamp", i);
		CHECK(got[i].t_mono_us >= t0 - 1000 && got[i].t_mono_us <= mono_us(),
		      "frame %d: receive time %lld us not within the test", i, (long long)(got[i].t_mono_us - t0));
		CHECK(i == 0 || got[i].t_mono_us >= got[i - 1].t_mono_us, "receive times go backwards");
	}
	CHECK(rx.stats.rx_no_timestamp == 0 && rx.stats.rx_dropped == 0, "no_timestamp %llu dropped %llu",
	      (unsigned long long)rx.stats.rx_no_timestamp, (unsigned long long)rx.stats.rx_dropped);
	printf("canio_vcan: filter: 7 frames sent, %d received (0B1 standard and extended only), "
	       "kernel timestamps %s\n", n, rx.stats.rx_no_timestamp == 0 ? "on all" : "MISSING");

	/* 2. Overflow: send far more than the receive queue holds, read nothing
	 * meanwhile: every frame is either received or counted as dropped. */
	{
		int sent = 0, recvd = 0, tries = 0;
		uint64_t dropped0 = rx.stats.rx_dropped;

		for (i = 0; i < 20000; i++) {
			f = frame(0x0B1, false, 8, (uint8_t)i);
			r = canio_send(&tx, &f);
			if (r == 0)
				sent++;
			else if (r == -EAGAIN || r == -ENOBUFS) {
				if (++tries > 100000)
					break;
				i--;
				usleep(50);
			} else {
				CHECK(0, "send: %s", strerror(-r));
				break;
			}
		}
		usleep(200000);
		while (canio_recv(&rx, &got[0]) == 0)
			recvd++;
		/* The kernel reports its drop count with each frame it queues,
		 * as it stood then: the frames queued before the overflow carry
		 * the old count, the next one after it the new. */
		f = frame(0x0B1, false, 8, 0xAA);
		if (canio_send(&tx, &f) == 0)
			sent++;
		usleep(50000);
		while (canio_recv(&rx, &got[0]) == 0)
			recvd++;
		printf("canio_vcan: overflow: %d sent, %d received, %llu counted as dropped by the kernel, "
		       "%llu sends refused (queue full)\n", sent, recvd,
		       (unsigned long long)(rx.stats.rx_dropped - dropped0),
		       (unsigned long long)tx.stats.tx_dropped);
		CHECK(rx.stats.rx_dropped - dropped0 > 0, "no drop counted although the queue overflowed");
		CHECK((uint64_t)recvd + (rx.stats.rx_dropped - dropped0) == (uint64_t)sent,
		      "received + dropped != sent");
		CHECK(tx.stats.tx_dropped == (uint64_t)tries, "tx_dropped %llu, refusals %d",
		      (unsigned long long)tx.stats.tx_dropped, tries);
	}

	/* 3. A set in one call (canio_send_set, sendmmsg): in order, a frame
	 * that cannot be sent refused alone, the ones after it still sent. */
	{
		struct canframe set[3] = { frame(0x0B1, false, 8, 0x31), frame(0x0B1, false, 8, 0x32),
					   frame(0x0B1, true, 2, 0x33) };
		int st[3] = { 1, 1, 1 };
		uint64_t tx0 = tx.stats.tx_frames;
		size_t sent;

		set[1].flags |= CANFRAME_REMOTE; /* canio sends data frames only */
		sent = canio_send_set(&tx, set, 3, st);
		CHECK(sent == 2 && st[0] == 0 && st[1] == -EINVAL && st[2] == 0,
		      "canio_send_set: %zu sent, statuses %d %d %d (expected 2: 0 -EINVAL 0)", sent, st[0], st[1],
		      st[2]);
		CHECK(tx.stats.tx_frames - tx0 == 2, "canio_send_set: tx_frames +%llu, expected +2",
		      (unsigned long long)(tx.stats.tx_frames - tx0));
		n = drain(&rx, got, 64);
		CHECK(n == 2 && got[0].frame.id == 0x0B1 && !(got[0].frame.flags & CANFRAME_EXTENDED) &&
			      memcmp(got[0].frame.data, set[0].data, 8) == 0 &&
			      (got[1].frame.flags & CANFRAME_EXTENDED) && got[1].frame.len == 2 &&
			      memcmp(got[1].frame.data, set[2].data, 2) == 0,
		      "canio_send_set: %d frames came back, expected the first and the third in order", n);
		printf("canio_vcan: set: 3 frames in one call, the remote one refused (EINVAL), %d received in order\n",
		       n);
	}

	/* 4. Sets into an overflowing receive queue, nothing read meanwhile:
	 * every frame of every set is sent or refused (vcan refuses none: it
	 * drops at the receiver; test_canio makes sendmmsg stop part-way), each
	 * counted once, the statuses agree with the counters, and received +
	 * dropped = sent. */
	{
		struct canframe set[CANIO_SEND_MAX];
		int st[CANIO_SEND_MAX];
		uint64_t tx0 = tx.stats.tx_frames, drop0 = tx.stats.tx_dropped, kdrop0 = rx.stats.rx_dropped;
		uint64_t sent = 0, refused = 0, other = 0, partial = 0, recvd = 0;
		size_t got_sent;
		int s, j;

		for (s = 0; s < 500; s++) {
			int ok = 0;

			for (j = 0; j < CANIO_SEND_MAX; j++)
				set[j] = frame(0x0B1, false, 8, (uint8_t)(s + j));
			got_sent = canio_send_set(&tx, set, CANIO_SEND_MAX, st);
			for (j = 0; j < CANIO_SEND_MAX; j++) {
				if (st[j] == 0)
					ok++;
				else if (st[j] == -EAGAIN || st[j] == -ENOBUFS)
					refused++;
				else
					other++;
			}
			CHECK(got_sent == (size_t)ok, "set %d: %zu reported sent, %d statuses 0", s, got_sent, ok);
			sent += (uint64_t)ok;
			if (ok > 0 && ok < CANIO_SEND_MAX)
				partial++;
			if (ok == 0)
				usleep(200);
		}
		usleep(200000);
		while (canio_recv(&rx, &got[0]) == 0)
			recvd++;
		f = frame(0x0B1, false, 8, 0xBB); /* carries the kernel's drop count */
		if (canio_send(&tx, &f) == 0)
			sent++;
		usleep(50000);
		while (canio_recv(&rx, &got[0]) == 0)
			recvd++;
		printf("canio_vcan: sets: %d sets of %d, %llu frames sent, %llu refused (queue full; %llu sets "
		       "partly sent), %llu received, %llu dropped by the kernel\n",
		       s, CANIO_SEND_MAX, (unsigned long long)sent, (unsigned long long)refused,
		       (unsigned long long)partial, (unsigned long long)recvd,
		       (unsigned long long)(rx.stats.rx_dropped - kdrop0));
		CHECK(other == 0, "%llu frames refused with another error", (unsigned long long)other);
		CHECK(tx.stats.tx_frames - tx0 == sent, "tx_frames +%llu, %llu sent",
		      (unsigned long long)(tx.stats.tx_frames - tx0), (unsigned long long)sent);
		CHECK(tx.stats.tx_dropped - drop0 == refused, "tx_dropped +%llu, %llu refused",
		      (unsigned long long)(tx.stats.tx_dropped - drop0), (unsigned long long)refused);
		CHECK(recvd + (rx.stats.rx_dropped - kdrop0) == sent, "received + dropped != sent");
	}

	canio_close(&rx);
	canio_close(&tx);
	if (failures)
		return 1;
	printf("canio_vcan: PASS\n");
	return 0;
}
