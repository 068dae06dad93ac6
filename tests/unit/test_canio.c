/* canio: argument checks, error sentences and error-frame decoding. Real
 * sockets are exercised by the vcan bench; here the kernel may have no CAN. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <string.h>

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
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
