/* notify: the sd_notify datagrams arrive on a path socket and on an abstract
 * one, the watchdog period is half of WATCHDOG_USEC, and only for our pid. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "notify.h"

/* A receiving socket bound to name ('@' = abstract); returns its fd. */
static int listener(const char *name)
{
	struct sockaddr_un a;
	size_t len = strlen(name);
	socklen_t alen;
	int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);

	assert_true(fd >= 0);
	memset(&a, 0, sizeof(a));
	a.sun_family = AF_UNIX;
	memcpy(a.sun_path, name, len);
	if (name[0] == '@')
		a.sun_path[0] = '\0';
	alen = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len + (name[0] == '@' ? 0 : 1));
	assert_int_equal(bind(fd, (struct sockaddr *)&a, alen), 0);
	return fd;
}

static void expect_datagram(int fd, const char *want)
{
	char buf[256];
	ssize_t n = recv(fd, buf, sizeof(buf) - 1, MSG_DONTWAIT);

	assert_true(n >= 0);
	buf[n] = '\0';
	assert_string_equal(buf, want);
}

static void test_path_socket(void **state)
{
	char path[108];
	struct notify n;
	int fd;

	(void)state;
	snprintf(path, sizeof(path), "/tmp/gripd-notify-test-%ld", (long)getpid());
	unlink(path);
	fd = listener(path);
	setenv("NOTIFY_SOCKET", path, 1);
	unsetenv("WATCHDOG_USEC");
	unsetenv("WATCHDOG_PID");
	assert_int_equal(notify_init(&n), 0);
	assert_false(notify_watchdog_enabled(&n));
	assert_int_equal(notify_send(&n, "READY=1\nSTATUS=running"), 0);
	expect_datagram(fd, "READY=1\nSTATUS=running");
	assert_int_equal(n.sent, 1);
	notify_close(&n);
	close(fd);
	unlink(path);
}

static void test_abstract_socket(void **state)
{
	char name[64];
	struct notify n;
	int fd;

	(void)state;
	snprintf(name, sizeof(name), "@gripd-notify-test-%ld", (long)getpid());
	fd = listener(name);
	setenv("NOTIFY_SOCKET", name, 1);
	setenv("WATCHDOG_USEC", "3000000", 1);
	unsetenv("WATCHDOG_PID");
	assert_int_equal(notify_init(&n), 0);
	assert_true(notify_watchdog_enabled(&n));
	assert_int_equal(notify_watchdog_period_us(&n), 1500000);
	assert_int_equal(notify_send(&n, "WATCHDOG=1"), 0);
	expect_datagram(fd, "WATCHDOG=1");
	notify_close(&n);
	close(fd);
}

static void test_watchdog_pid(void **state)
{
	char pid[32];
	struct notify n;

	(void)state;
	unsetenv("NOTIFY_SOCKET");
	setenv("WATCHDOG_USEC", "1000000", 1);
	snprintf(pid, sizeof(pid), "%ld", (long)getpid() + 1);
	setenv("WATCHDOG_PID", pid, 1);
	assert_int_equal(notify_init(&n), 0);
	assert_false(notify_watchdog_enabled(&n)); /* another process's watchdog */
	snprintf(pid, sizeof(pid), "%ld", (long)getpid());
	setenv("WATCHDOG_PID", pid, 1);
	assert_int_equal(notify_init(&n), 0);
	assert_true(notify_watchdog_enabled(&n));
	/* No socket: sending is a successful no-op. */
	assert_int_equal(notify_send(&n, "READY=1"), 0);
	assert_int_equal(n.sent, 0);
}

static void test_malformed(void **state)
{
	struct notify n;

	(void)state;
	unsetenv("WATCHDOG_PID");
	setenv("WATCHDOG_USEC", "12x", 1);
	assert_int_equal(notify_init(&n), -EINVAL);
	setenv("WATCHDOG_USEC", "-5", 1);
	assert_int_equal(notify_init(&n), -EINVAL);
	unsetenv("WATCHDOG_USEC");
	setenv("NOTIFY_SOCKET", "relative/path", 1);
	assert_int_equal(notify_init(&n), -EINVAL);
	unsetenv("NOTIFY_SOCKET");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_path_socket),
		cmocka_unit_test(test_abstract_socket),
		cmocka_unit_test(test_watchdog_pid),
		cmocka_unit_test(test_malformed),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
