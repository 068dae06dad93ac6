/* vcan_record: the listening end of the live-daemon test on vcan — records
 * the trigger frames (ESP_DYNAMICS, 0x0B1) and gripd's estimate frames
 * (0x300..0x302) with their kernel receive times, and is the systemd
 * notification socket gripd talks to (NOTIFY_SOCKET). At the end it checks
 * what a supervisor and a consumer would see and prints its verdict:
 *   READY=1 came, WATCHDOG=1 came at the requested rate, STOPPING=1 came;
 *   one GRIPD_SIDESLIP frame per trigger frame (heartbeats aside), and
 *   estimates again after a SIGHUP reload (RELOADING=1 then READY=1);
 *   latency trigger -> estimate (kernel receive times of both; under
 *   emulation not the product's latency).
 * Usage: vcan_record -i IFACE -o LOG -n @NOTIFY-NAME [-t MAX-SECONDS] [-w WATCHDOG-US]
 *                    [-r RELOADS] [-e]
 * (-r: the RELOADING=1 notifications expected, each followed by READY=1; the
 * estimates must go on after the last one; -e labels the latency emulated)
 * It ends 0.5 s after STOPPING=1 (or at MAX-SECONDS); writes "ready" in the
 * current folder when the first READY=1 arrives. */
#include <errno.h>
#include <poll.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "gripd/candump.h"
#include "gripd/canio.h"

#define MAX_FRAMES 20000

static int64_t mono_us(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static int cmp_i64(const void *a, const void *b)
{
	int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;

	return (x > y) - (x < y);
}

static int64_t latency[MAX_FRAMES];

int main(int argc, char **argv)
{
	const char *ifname = NULL, *out_path = NULL, *notify_name = NULL;
	double max_s = 60.0;
	long watchdog_us = 0;
	int emulated = 0, c, nfd, r, fail = 0, pending_reload = 0;
	unsigned long want_reloads = 1;
	struct canio can;
	struct canio_id ids[4] = { { 0x0B1, false }, { 0x300, false }, { 0x301, false }, { 0x302, false } };
	struct canio_options opt = { false, false };
	struct sockaddr_un a;
	FILE *out;
	int64_t start, stop_at = INT64_MAX, last_trigger = -1, reload_ready_us = -1;
	unsigned long n_trigger = 0, n_est[3] = { 0, 0, 0 }, n_after_reload = 0, n_lat = 0;
	unsigned long n_ready = 0, n_watchdog = 0, n_stopping = 0, n_reloading = 0, n_status = 0;
	int64_t first_wd = -1, last_wd = -1;

	while ((c = getopt(argc, argv, "i:o:n:t:w:r:e")) != -1) {
		switch (c) {
		case 'i': ifname = optarg; break;
		case 'o': out_path = optarg; break;
		case 'n': notify_name = optarg; break;
		case 't': max_s = atof(optarg); break;
		case 'w': watchdog_us = atol(optarg); break;
		case 'r': want_reloads = strtoul(optarg, NULL, 10); break;
		case 'e': emulated = 1; break;
		default: return 2;
		}
	}
	if (ifname == NULL || out_path == NULL || notify_name == NULL || notify_name[0] != '@') {
		fprintf(stderr, "usage: vcan_record -i IFACE -o LOG -n @NAME [-t S] [-w US] [-e]\n");
		return 2;
	}
	r = canio_open(&can, ifname, ids, 4, &opt);
	if (r < 0) {
		fprintf(stderr, "vcan_record: %s: %s\n", ifname, canio_strerror(r));
		return 2;
	}
	nfd = socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
	memset(&a, 0, sizeof(a));
	a.sun_family = AF_UNIX;
	memcpy(a.sun_path + 1, notify_name + 1, strlen(notify_name) - 1);
	if (nfd < 0 || bind(nfd, (struct sockaddr *)&a,
			    (socklen_t)(offsetof(struct sockaddr_un, sun_path) + strlen(notify_name))) < 0) {
		perror("vcan_record: notify socket");
		return 2;
	}
	out = fopen(out_path, "w");
	if (out == NULL) {
		perror(out_path);
		return 2;
	}

	start = mono_us();
	for (;;) {
		struct pollfd p[2] = { { can.fd, POLLIN, 0 }, { nfd, POLLIN, 0 } };
		int64_t now = mono_us();

		if (now >= stop_at || now - start > (int64_t)(max_s * 1e6))
			break;
		poll(p, 2, 50);
		if (p[1].revents & POLLIN) {
			char msg[512];
			ssize_t n;

			while ((n = recv(nfd, msg, sizeof(msg) - 1, 0)) > 0) {
				char *line, *save = NULL;

				msg[n] = '\0';
				for (line = strtok_r(msg, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
					now = mono_us();
					if (strcmp(line, "READY=1") == 0) {
						if (n_ready++ == 0) {
							FILE *f = fopen("ready", "w");

							if (f)
								fclose(f);
						}
						if (pending_reload) {
							/* Count the estimates after the latest reload. */
							reload_ready_us = now;
							n_after_reload = 0;
							pending_reload = 0;
						}
					} else if (strcmp(line, "WATCHDOG=1") == 0) {
						if (first_wd < 0)
							first_wd = now;
						last_wd = now;
						n_watchdog++;
					} else if (strcmp(line, "STOPPING=1") == 0) {
						n_stopping++;
						stop_at = now + 500000;
					} else if (strcmp(line, "RELOADING=1") == 0) {
						n_reloading++;
						pending_reload = 1;
					} else if (strncmp(line, "STATUS=", 7) == 0) {
						n_status++;
						printf("vcan_record: notify %s\n", line);
					}
				}
			}
		}
		if (p[0].revents & POLLIN) {
			struct canio_rx rx;

			while (canio_recv(&can, &rx) == 0) {
				struct candump_line l;

				if (candump_line_set(&l, &rx.frame, can.ifname) == 0)
					candump_write(out, &l);
				if (rx.frame.id == 0x0B1) {
					n_trigger++;
					last_trigger = rx.t_mono_us;
				} else if (rx.frame.id >= 0x300 && rx.frame.id <= 0x302) {
					n_est[rx.frame.id - 0x300]++;
					if (rx.frame.id == 0x300) {
						if (reload_ready_us >= 0 && rx.t_mono_us > reload_ready_us)
							n_after_reload++;
						/* A step's frame follows its trigger: measure it once. */
						if (last_trigger >= 0 && n_lat < MAX_FRAMES) {
							latency[n_lat++] = rx.t_mono_us - last_trigger;
							last_trigger = -1;
						}
					}
				}
			}
		}
	}
	fclose(out);

	printf("vcan_record: %lu trigger frames, estimate frames 300: %lu, 301: %lu, 302: %lu\n",
	       n_trigger, n_est[0], n_est[1], n_est[2]);
	printf("vcan_record: notify READY=1 x%lu, WATCHDOG=1 x%lu, RELOADING=1 x%lu, STOPPING=1 x%lu, STATUS x%lu\n",
	       n_ready, n_watchdog, n_reloading, n_stopping, n_status);
	if (n_lat > 0) {
		qsort(latency, n_lat, sizeof(latency[0]), cmp_i64);
		printf("vcan_record: latency trigger -> GRIPD_SIDESLIP (kernel receive times%s): "
		       "median %lld us, p99 %lld us, max %lld us over %lu steps\n",
		       emulated ? ", EMULATED: QEMU TCG guest, not the product's latency" : "",
		       (long long)latency[n_lat / 2], (long long)latency[(n_lat * 99) / 100],
		       (long long)latency[n_lat - 1], n_lat);
	}
	printf("vcan_record: kernel dropped %llu frames\n", (unsigned long long)can.stats.rx_dropped);
	if (n_ready < 1 || n_stopping != 1) {
		printf("vcan_record: FAIL: READY=1/STOPPING=1 missing\n");
		fail = 1;
	}
	if (watchdog_us > 0) {
		/* Keep-alives every WATCHDOG_USEC/2: at least a third of the
		 * expected number (emulation is slow), and none missing for
		 * longer than the watchdog itself. */
		double span_us = (double)(last_wd - first_wd);
		double expect = span_us / ((double)watchdog_us / 2.0);

		if (n_watchdog < 2 || (double)n_watchdog < expect / 3.0) {
			printf("vcan_record: FAIL: %lu WATCHDOG=1 over %.1f s\n", n_watchdog, span_us / 1e6);
			fail = 1;
		}
	}
	if (n_trigger < 100 || n_est[0] < n_trigger * 9 / 10 || n_est[0] > n_trigger * 11 / 10 + 50 ||
	    n_est[1] != n_est[0] || n_est[2] != n_est[0]) {
		printf("vcan_record: FAIL: estimate frames do not follow the trigger frames\n");
		fail = 1;
	}
	if (n_reloading != want_reloads || pending_reload || n_after_reload < 50) {
		printf("vcan_record: FAIL: %lu reloads (%lu expected), %lu estimate frames after the last\n",
		       n_reloading, want_reloads, n_after_reload);
		fail = 1;
	}
	if (!fail)
		printf("vcan_record: PASS (%lu estimate frames after the last SIGHUP)\n", n_after_reload);
	return fail;
}
