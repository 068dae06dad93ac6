/* canio: argument checks, error sentences, error-frame decoding, and a set
 * sent through a socket pair that stands in for CAN_RAW (canio_send_set
 * stopped part-way by a full queue). Real CAN sockets are exercised by
 * canio_vcan and the vcan bench; here the kernel may have no CAN. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "gripd/canio.h"

static void test_no_such_interface(void **state)
{
	struct canio c;
	struct canio_id id = { 0x0B1, false };
	struct canio_options opt = { false, true };
	int r;

	(void)state;
	r = canio_open(&c, "gripdnone0", &id, 1, &opt);
	/* A kernel without CAN says so first; one with CAN finds no interface. */
	assert_true(r == -EAFNOSUPPORT || r == -ENODEV);
	assert_int_equal(c.fd, -1);
}

static void test_argument_checks(void **state)
{
	struct canio c;
	struct canio_id ids[CANIO_MAX_IDS + 1];
	size_t i;

	(void)state;
	memset(ids, 0, sizeof(ids));
	for (i = 0; i < CANIO_MAX_IDS + 1; i++)
		ids[i].id = (uint32_t)i;
	assert_int_equal(canio_open(&c, "vcan0", ids, CANIO_MAX_IDS + 1, NULL), -E2BIG);
	assert_int_equal(canio_open(&c, "a-name-longer-than-ifnamsiz", ids, 1, NULL), -ENAMETOOLONG);
	assert_int_equal(canio_open(&c, "", ids, 1, NULL), -ENODEV);
	ids[0].id = 0x800; /* not an 11-bit id */
	assert_int_equal(canio_open(&c, "vcan0", ids, 1, NULL), -EINVAL);
	ids[0].id = 0x20000000; /* not a 29-bit id */
	ids[0].extended = true;
	assert_int_equal(canio_open(&c, "vcan0", ids, 1, NULL), -EINVAL);
	assert_int_equal(c.fd, -1);
}

static void test_strerror(void **state)
{
	(void)state;
	assert_non_null(strstr(canio_strerror(-EAFNOSUPPORT), "the kernel has no CAN support"));
	assert_non_null(strstr(canio_strerror(-ENODEV), "no such network interface"));
	assert_non_null(canio_strerror(-EIO));
}

static struct canframe data_frame(uint32_t id, uint8_t seed)
{
	struct canframe f;
	uint8_t i;

	memset(&f, 0, sizeof(f));
	f.id = id;
	f.len = 8;
	for (i = 0; i < 8; i++)
		f.data[i] = (uint8_t)(seed + 31 * i);
	return f;
}

/* A canio on one end of a datagram socket pair: what canio_send_set writes
 * is read back from the other end, one CAN_MTU datagram per frame. */
static void pair_open(struct canio *c, int *ret_peer, int sndbuf)
{
	int sv[2];

	assert_int_equal(socketpair(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0, sv), 0);
	if (sndbuf > 0)
		assert_int_equal(setsockopt(sv[0], SOL_SOCKET, SO_SNDBUF, &sndbuf, sizeof(sndbuf)), 0);
	memset(c, 0, sizeof(*c));
	c->fd = sv[0];
	*ret_peer = sv[1];
}

/* Reads the frames waiting at the peer into ids[] (their can_id), checking
 * each one's bytes against data_frame(id, seed of its id). */
static int pair_read(int peer, uint32_t *ids, int max)
{
	struct can_frame k;
	int n = 0;

	while (n < max && read(peer, &k, sizeof(k)) == (ssize_t)CAN_MTU) {
		struct canframe want = data_frame(k.can_id & CAN_SFF_MASK, (uint8_t)k.can_id);

		assert_int_equal(k.len, 8);
		assert_memory_equal(k.data, want.data, 8);
		ids[n++] = k.can_id;
	}
	return n;
}

static void test_send_set_in_order(void **state)
{
	/* the seed of each is its id's low byte, as pair_read checks */
	struct canframe set[4] = { data_frame(0x300, 0x00), data_frame(0x301, 0x01), data_frame(0x302, 0x02),
				   data_frame(0x303, 0x03) };
	int st[4] = { 1, 1, 1, 1 };
	uint32_t ids[8];
	struct canio c;
	int peer;

	(void)state;
	set[1].flags |= CANFRAME_REMOTE;  /* refused alone: EINVAL */
	set[2].flags |= CANFRAME_FD;      /* not an FD socket: EPROTONOSUPPORT */
	set[2].len = 8;
	pair_open(&c, &peer, 0);
	assert_int_equal(canio_send_set(&c, set, 4, st), 2);
	assert_int_equal(st[0], 0);
	assert_int_equal(st[1], -EINVAL);
	assert_int_equal(st[2], -EPROTONOSUPPORT);
	assert_int_equal(st[3], 0);
	assert_int_equal(c.stats.tx_frames, 2);
	assert_int_equal(c.stats.tx_dropped + c.stats.tx_errors, 0); /* refused before the kernel */
	assert_int_equal(pair_read(peer, ids, 8), 2);
	assert_int_equal(ids[0], 0x300);
	assert_int_equal(ids[1], 0x303);
	/* no statuses wanted */
	assert_int_equal(canio_send_set(&c, set, 1, NULL), 1);
	assert_int_equal(pair_read(peer, ids, 8), 1);
	assert_int_equal(canio_send_set(&c, set, 0, st), 0);
	close(peer);
	canio_close(&c);
}

/* A queue that holds a few frames only: sendmmsg sends some and stops; every
 * frame after is tried and refused (EAGAIN, counted in tx_dropped), none is
 * lost unaccounted, and what went out is the set's head in order. More than
 * CANIO_SEND_MAX frames go in several sendmmsg calls. */
static void test_send_set_full_queue(void **state)
{
	enum { N = CANIO_SEND_MAX + 5 };
	struct canframe set[N];
	int st[N];
	uint32_t ids[N];
	struct canio c;
	int peer, i, sent, refused = 0, got;

	(void)state;
	for (i = 0; i < N; i++)
		set[i] = data_frame((uint32_t)(0x100 + i), (uint8_t)(0x100 + i));
	pair_open(&c, &peer, 1); /* the kernel's minimum send buffer */
	sent = (int)canio_send_set(&c, set, N, st);
	for (i = 0; i < N; i++) {
		if (i < sent) {
			assert_int_equal(st[i], 0);
		} else {
			assert_int_equal(st[i], -EAGAIN);
			refused++;
		}
	}
	print_message("set of %d into a full queue: %d sent, %d refused\n", N, sent, refused);
	assert_true(sent > 0 && sent < CANIO_SEND_MAX); /* stopped part-way in the first call */
	assert_int_equal((int)c.stats.tx_frames, sent);
	assert_int_equal((int)c.stats.tx_dropped, refused);
	assert_int_equal(c.stats.tx_errors, 0);
	got = pair_read(peer, ids, N);
	assert_int_equal(got, sent);
	for (i = 0; i < got; i++)
		assert_int_equal(ids[i], 0x100 + (uint32_t)i);
	/* drained: a whole set goes again */
	assert_int_equal(canio_send_set(&c, set, 3, st), 3);
	assert_int_equal(pair_read(peer, ids, N), 3);
	close(peer);
	canio_close(&c);
}

static void test_decode_error(void **state)
{
	struct canframe f;
	struct canio_bus_error e;

	(void)state;
	memset(&f, 0, sizeof(f));
	f.flags |= CANFRAME_ERROR;
	f.flags |= CANFRAME_EXTENDED;
	f.id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
	f.len = CAN_ERR_DLC;
	canio_decode_error(&f, &e);
	assert_true(e.bus_off);
	assert_false(e.restarted);
	assert_false(e.error_passive);

	f.id = CAN_ERR_FLAG | CAN_ERR_CRTL;
	f.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
	canio_decode_error(&f, &e);
	assert_false(e.bus_off);
	assert_true(e.error_passive);
	assert_false(e.error_warning);
	assert_int_equal(e.ctrl, CAN_ERR_CRTL_TX_PASSIVE);

	f.data[1] = CAN_ERR_CRTL_RX_WARNING;
	canio_decode_error(&f, &e);
	assert_true(e.error_warning);
	assert_false(e.error_passive);

	f.id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
	f.data[1] = 0;
	canio_decode_error(&f, &e);
	assert_true(e.restarted);
	assert_int_equal(e.err_class, CAN_ERR_RESTARTED);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_no_such_interface),
		cmocka_unit_test(test_argument_checks),
		cmocka_unit_test(test_strerror),
		cmocka_unit_test(test_decode_error),
		cmocka_unit_test(test_send_set_in_order),
		cmocka_unit_test(test_send_set_full_queue),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
