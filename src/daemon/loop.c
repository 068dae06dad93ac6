/* loop: the live daemon — one thread, one epoll set over the CAN socket(s),
 * a signalfd (SIGTERM/SIGINT stop, SIGHUP reloads, SIGUSR1 logs the
 * counters), a timerfd at the service's next deadline (input timeouts,
 * heartbeats while the trigger is lost; set only when that moves earlier,
 * see arm_deadline) and a timerfd for the systemd
 * watchdog, which is fed from this same loop so that a stuck loop is seen.
 *
 * The service's clock is CLOCK_BOOTTIME: monotonic like CLOCK_MONOTONIC (an
 * NTP step does not move it) but counting a suspend, so that the inputs of
 * before a suspend are as old as they are and the service sees the suspend
 * as the gap it is (every input timed out, one heartbeat set, the filter
 * restarting on fresh inputs), where CLOCK_MONOTONIC would resume as if no
 * time had passed. canio's receive times are CLOCK_MONOTONIC: they are
 * carried over by the two clocks' difference, read once per batch. */
#include "daemon.h"

#include <errno.h>
#include <inttypes.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include "gripd/canio.h"
#include "logging.h"
#include "notify.h"

enum loop_source { SRC_CAN_IN, SRC_CAN_OUT, SRC_SIGNAL, SRC_DEADLINE, SRC_WATCHDOG, SRC_STATE,
		  SRC_X_MAX };

/* The sockets of one configuration: input, and output when it is another
 * interface (else out == &in). */
struct loop_can {
	struct canio in;
	struct canio out_own;
	struct canio *out;
};

struct loop {
	struct daemon *d;
	struct notify notify;
	int epfd, sigfd, deadline_fd, watchdog_fd;
	int state_fd;            /* timerfd of the state file's periodic save */
	struct loop_can can[2];  /* per daemon slot */
	struct service_out o;
	unsigned long long drop_events; /* reads that found new kernel drops */
	int64_t suspended_us;    /* CLOCK_BOOTTIME - CLOCK_MONOTONIC: the time suspended so far */
	int64_t armed_us;        /* deadline_fd's expiry (CLOCK_BOOTTIME us), DEADLINE_NONE: none */
};

static int64_t clock_us(clockid_t id)
{
	struct timespec ts;

	clock_gettime(id, &ts);
	return (int64_t)ts.tv_sec * 1000000 + (int64_t)(ts.tv_nsec / 1000);
}

/* A change of CLOCK_BOOTTIME - CLOCK_MONOTONIC smaller than this is the
 * two reads' wobble, not a suspend. */
#define SUSPEND_MIN_US 1000

/* The service's clock (see the top of the file). */
static int64_t now_service_us(void)
{
	return clock_us(CLOCK_BOOTTIME);
}

static int epoll_add(int epfd, int fd, enum loop_source src)
{
	struct epoll_event ev;

	memset(&ev, 0, sizeof(ev));
	ev.events = EPOLLIN;
	ev.data.u32 = (uint32_t)src;
	return epoll_ctl(epfd, EPOLL_CTL_ADD, fd, &ev) < 0 ? -errno : 0;
}

static void can_close(struct loop_can *lc)
{
	if (lc->out == &lc->out_own)
		canio_close(&lc->out_own);
	canio_close(&lc->in);
	lc->out = NULL;
}

/* Opens the sockets the configuration of slot idx needs. Logs failures. */
static int can_open(struct loop *l, int idx)
{
	struct daemon_slot *s = l->d->slots[idx];
	struct loop_can *lc = &l->can[idx];
	struct canio_id ids[CANIO_MAX_IDS];
	struct canio_options opt = { false, true };
	size_t n = 0;
	int i, r;

	for (i = 0; i < s->service.n_watch && n < CANIO_MAX_IDS; i++) {
		uint32_t w = s->service.watch_ids[i];

		ids[n].extended = (w & SERVICE_WATCH_EXTENDED) != 0;
		ids[n].id = w & ~SERVICE_WATCH_EXTENDED;
		n++;
	}
	for (i = 0; i < s->service.n_msgs; i++)
		if (s->service.msgs[i].sup.fd)
			opt.fd_frames = true;

	r = canio_open(&lc->in, s->config.if_input, ids, n, &opt);
	if (r < 0) {
		log_msg(LOG_ERR, "CAN interface %s (input): %s", s->config.if_input, canio_strerror(r));
		return r;
	}
	if (strcmp(s->config.if_output, s->config.if_input) == 0) {
		lc->out = &lc->in;
	} else {
		struct canio_options oopt = { opt.fd_frames, true };

		r = canio_open(&lc->out_own, s->config.if_output, NULL, 0, &oopt);
		if (r < 0) {
			log_msg(LOG_ERR, "CAN interface %s (output): %s", s->config.if_output,
				canio_strerror(r));
			canio_close(&lc->in);
			return r;
		}
		lc->out = &lc->out_own;
	}
	log_msg(LOG_INFO, "listening on %s for %zu ids, sending on %s", s->config.if_input, n,
		s->config.if_output);
	return 0;
}

static int can_watch(struct loop *l, int idx)
{
	struct loop_can *lc = &l->can[idx];
	int r = epoll_add(l->epfd, lc->in.fd, SRC_CAN_IN);

	if (r == 0 && lc->out != &lc->in)
		r = epoll_add(l->epfd, lc->out->fd, SRC_CAN_OUT);
	return r;
}

static void can_unwatch(struct loop *l, int idx)
{
	struct loop_can *lc = &l->can[idx];

	epoll_ctl(l->epfd, EPOLL_CTL_DEL, lc->in.fd, NULL);
	if (lc->out != NULL && lc->out != &lc->in)
		epoll_ctl(l->epfd, EPOLL_CTL_DEL, lc->out->fd, NULL);
}

/* A set goes out in one sendmmsg(). */
_Static_assert(SERVICE_OUT_MAX <= CANIO_SEND_MAX, "an estimate set fits one canio_send_set call");

static void send_out(struct loop *l, const struct service_out *o)
{
	struct daemon *d = l->d;
	struct canio *out = l->can[d->active].out;
	int st[SERVICE_OUT_MAX];
	bool announce;
	int i, r;

	if (o->n <= 0)
		return;
	canio_send_set(out, o->frames, (size_t)o->n, st);
	for (i = 0; i < o->n; i++) {
		r = st[i];
		if (r == -EAGAIN || r == -ENOBUFS) {
			d->n.send_dropped++;
			if (log_burst_ok(d->n.send_dropped, &announce))
				log_msg(LOG_WARNING, announce ? "further dropped sends are only counted"
						: "%s: send queue full, estimate frame %03" PRIX32 " dropped",
					out->ifname, o->frames[i].id);
		} else if (r < 0) {
			d->n.send_errors++;
			if (log_burst_ok(d->n.send_errors, &announce))
				log_msg(LOG_WARNING, announce ? "further send errors are only counted"
						: "%s: sending estimate frame %03" PRIX32 ": %s",
					out->ifname, o->frames[i].id, strerror(-r));
		}
	}
}

/* The deadline timer is one-shot at an absolute CLOCK_BOOTTIME time and is
 * set only when the service's next deadline comes before the armed one, or
 * nothing is armed: most frames only move a deadline later (an input's
 * timeout starts again), and a timer that then fires early finds nothing due
 * (service_on_timer may run more often than needed) and is set anew at the
 * deadline of that moment, so each timeout is still handled when it falls
 * due. DEADLINE_NONE: not armed (never set, fired, or a reload). */
#define DEADLINE_NONE INT64_MAX

/* Arms the deadline timer at the service's next deadline (CLOCK_BOOTTIME us)
 * when that is earlier than the armed one. */
static void arm_deadline(struct loop *l)
{
	int64_t due = service_next_deadline(&daemon_current(l->d)->service);
	struct itimerspec its;

	if (due == INT64_MAX || due >= l->armed_us)
		return; /* none, or the armed timer comes first: it fires, then is set anew */
	if (due < 1)
		due = 1; /* zero would disarm */
	memset(&its, 0, sizeof(its));
	its.it_value.tv_sec = (time_t)(due / 1000000);
	its.it_value.tv_nsec = (long)(due % 1000000) * 1000;
	if (timerfd_settime(l->deadline_fd, TFD_TIMER_ABSTIME, &its, NULL) == 0)
		l->armed_us = due;
}

static void drain_can(struct loop *l, struct canio *c)
{
	struct canio_rx rx;
	int r, budget = 1000; /* let signals and timers in under a flood */
	uint64_t dropped = c->stats.rx_dropped;
	int64_t suspended_us = now_service_us() - clock_us(CLOCK_MONOTONIC);

	/* The two reads are not at one instant: the difference wobbles by a
	 * microsecond, which would move the frames' times (and the filter's dt)
	 * against the kernel's stamps. It is taken up only when a suspend moved
	 * it by more than SUSPEND_MIN_US. */
	if (suspended_us - l->suspended_us > SUSPEND_MIN_US || l->suspended_us - suspended_us > SUSPEND_MIN_US)
		l->suspended_us = suspended_us;

	while (budget-- > 0) {
		r = canio_recv(c, &rx);
		if (r == -EAGAIN || r == -EINTR)
			break;
		if (r == -EBADMSG)
			continue;
		if (r < 0) {
			log_msg(LOG_ERR, "%s: receive failed: %s", c->ifname, strerror(-r));
			break;
		}
		if (c != &l->can[l->d->active].in && !(rx.frame.flags & CANFRAME_ERROR))
			continue; /* the output socket only reports bus errors */
		daemon_feed(l->d, &rx.frame, rx.t_mono_us + l->suspended_us, &l->o);
		send_out(l, &l->o);
	}
	if (c->stats.rx_dropped != dropped) {
		bool announce;

		l->drop_events++;
		if (log_burst_ok(l->drop_events, &announce))
			log_msg(LOG_WARNING, announce ? "further kernel drops are only counted"
					: "%s: the kernel dropped %" PRIu64 " frames (socket queue overflow)",
				c->ifname, c->stats.rx_dropped - dropped);
	}
}

static void log_can_counters(struct loop *l, int prio)
{
	struct loop_can *lc = &l->can[l->d->active];
	const struct canio *cs[2] = { &lc->in, lc->out };
	int i;

	for (i = 0; i < 2; i++) {
		const struct canio_stats *st = &cs[i]->stats;

		if (i == 1 && cs[1] == cs[0])
			break;
		log_msg(prio, "counters: %s rx_frames=%" PRIu64 " rx_error_frames=%" PRIu64
			" rx_dropped=%" PRIu64 " rx_no_timestamp=%" PRIu64 " rx_bad_size=%" PRIu64
			" tx_frames=%" PRIu64 " tx_dropped=%" PRIu64 " tx_errors=%" PRIu64,
			cs[i]->ifname, st->rx_frames, st->rx_error_frames, st->rx_dropped,
			st->rx_no_timestamp, st->rx_bad_size, st->tx_frames, st->tx_dropped, st->tx_errors);
	}
}

static void status(struct loop *l, const char *what)
{
	struct daemon_slot *s = daemon_current(l->d);
	char msg[256];

	snprintf(msg, sizeof(msg), "STATUS=%s: %s -> %s, %d input messages", what,
		 s->config.if_input, s->config.if_output, s->service.n_msgs);
	notify_send(&l->notify, msg);
}

/* Arms (or disarms) the periodic save of the state file. */
static void arm_state(struct loop *l)
{
	const struct daemon_state *st = &l->d->state;
	int64_t p = st->path[0] != '\0' ? st->interval_us : 0;
	struct itimerspec its;

	memset(&its, 0, sizeof(its));
	if (p > 0) {
		its.it_value.tv_sec = its.it_interval.tv_sec = (time_t)(p / 1000000);
		its.it_value.tv_nsec = its.it_interval.tv_nsec = (long)(p % 1000000) * 1000;
	}
	timerfd_settime(l->state_fd, 0, &its, NULL);
}

static void reload(struct loop *l)
{
	struct daemon *d = l->d;
	int old = d->active, spare = 1 - old;

	notify_send(&l->notify, "RELOADING=1");
	if (daemon_load(d, spare) != GRIPD_EXIT_OK) {
		d->n.reload_failures++;
		log_msg(LOG_ERR, "SIGHUP: %s not reloaded, keeping the running configuration",
			d->opt.config_path);
		notify_send(&l->notify, "READY=1\nSTATUS=reload failed, running the old configuration");
		return;
	}
	if (can_open(l, spare) < 0 || can_watch(l, spare) < 0) {
		d->n.reload_failures++;
		can_close(&l->can[spare]);
		log_msg(LOG_ERR, "SIGHUP: the new configuration's interfaces did not open, "
			"keeping the running configuration");
		notify_send(&l->notify, "READY=1\nSTATUS=reload failed, running the old configuration");
		return;
	}
	daemon_state_save(d, "reload"); /* the old configuration's, under its fingerprint */
	can_unwatch(l, old);
	can_close(&l->can[old]);
	daemon_swap(d, spare);
	daemon_state_configure(d, true);
	daemon_state_load(d);
	arm_state(l);
	log_msg(LOG_NOTICE, "SIGHUP: %s reloaded, the estimator restarts", d->opt.config_path);
	notify_send(&l->notify, "READY=1");
	status(l, "reloaded");
	l->armed_us = DEADLINE_NONE; /* set it for the new service, over the old one's */
	arm_deadline(l);
}

/* Returns true to keep running. */
static bool handle_signal(struct loop *l)
{
	struct signalfd_siginfo si;
	ssize_t n = read(l->sigfd, &si, sizeof(si));

	if (n != (ssize_t)sizeof(si))
		return true;
	switch (si.ssi_signo) {
	case SIGTERM:
	case SIGINT:
		log_msg(LOG_INFO, "%s: stopping", si.ssi_signo == SIGTERM ? "SIGTERM" : "SIGINT");
		return false;
	case SIGHUP:
		reload(l);
		return true;
	case SIGUSR1:
		daemon_log_counters(l->d, LOG_INFO);
		log_can_counters(l, LOG_INFO);
		return true;
	default:
		return true;
	}
}

int loop_run(struct daemon *d)
{
	static struct loop l; /* holds the output buffer: not on the stack */
	struct epoll_event evs[8];
	sigset_t set;
	int r, i, rc = GRIPD_EXIT_OK;
	bool run = true;

	memset(&l, 0, sizeof(l));
	l.d = d;
	l.suspended_us = now_service_us() - clock_us(CLOCK_MONOTONIC);
	l.armed_us = DEADLINE_NONE;
	l.epfd = l.sigfd = l.deadline_fd = l.watchdog_fd = l.state_fd = -1;
	l.can[0].in.fd = l.can[1].in.fd = -1;

	r = notify_init(&l.notify);
	if (r < 0)
		log_msg(LOG_WARNING, "ignoring a malformed NOTIFY_SOCKET/WATCHDOG_USEC: %s", strerror(-r));

	sigemptyset(&set);
	sigaddset(&set, SIGTERM);
	sigaddset(&set, SIGINT);
	sigaddset(&set, SIGHUP);
	sigaddset(&set, SIGUSR1);
	if (sigprocmask(SIG_BLOCK, &set, NULL) < 0)
		goto fail_errno;
	signal(SIGPIPE, SIG_IGN);
	l.sigfd = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
	l.epfd = epoll_create1(EPOLL_CLOEXEC);
	l.deadline_fd = timerfd_create(CLOCK_BOOTTIME, TFD_NONBLOCK | TFD_CLOEXEC);
	l.state_fd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
	if (l.sigfd < 0 || l.epfd < 0 || l.deadline_fd < 0 || l.state_fd < 0)
		goto fail_errno;

	if (can_open(&l, d->active) < 0) {
		rc = GRIPD_EXIT_CAN;
		goto out;
	}
	if (can_watch(&l, d->active) < 0 || epoll_add(l.epfd, l.sigfd, SRC_SIGNAL) < 0 ||
	    epoll_add(l.epfd, l.deadline_fd, SRC_DEADLINE) < 0 ||
	    epoll_add(l.epfd, l.state_fd, SRC_STATE) < 0)
		goto fail_errno;
	arm_state(&l);

	if (notify_watchdog_enabled(&l.notify)) {
		uint64_t p = notify_watchdog_period_us(&l.notify);
		struct itimerspec its;

		l.watchdog_fd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
		if (l.watchdog_fd < 0)
			goto fail_errno;
		if (p == 0)
			p = 1;
		memset(&its, 0, sizeof(its));
		its.it_value.tv_sec = its.it_interval.tv_sec = (time_t)(p / 1000000);
		its.it_value.tv_nsec = its.it_interval.tv_nsec = (long)(p % 1000000) * 1000;
		if (timerfd_settime(l.watchdog_fd, 0, &its, NULL) < 0 ||
		    epoll_add(l.epfd, l.watchdog_fd, SRC_WATCHDOG) < 0)
			goto fail_errno;
		log_msg(LOG_INFO, "systemd watchdog: keep-alive every %" PRIu64 " ms", p / 1000);
	}

	arm_deadline(&l);
	r = notify_send(&l.notify, "READY=1");
	if (r < 0)
		log_msg(LOG_WARNING, "sd_notify: READY=1 to %s failed: %s", getenv("NOTIFY_SOCKET"),
			strerror(-r));
	status(&l, "running");
	log_msg(LOG_INFO, "running (gripd " GRIPD_VERSION ")");

	while (run) {
		int n = epoll_wait(l.epfd, evs, (int)(sizeof(evs) / sizeof(evs[0])), -1);

		if (n < 0) {
			if (errno == EINTR)
				continue;
			goto fail_errno;
		}
		for (i = 0; i < n && run; i++) {
			uint64_t ticks;

			switch ((enum loop_source)evs[i].data.u32) {
			case SRC_CAN_IN:
				drain_can(&l, &l.can[d->active].in);
				arm_deadline(&l);
				break;
			case SRC_CAN_OUT:
				drain_can(&l, l.can[d->active].out);
				arm_deadline(&l);
				break;
			case SRC_DEADLINE:
				if (read(l.deadline_fd, &ticks, sizeof(ticks)) < 0 && errno == EAGAIN)
					break;
				l.armed_us = DEADLINE_NONE; /* one-shot: it fired */
				daemon_timer(d, now_service_us(), &l.o);
				send_out(&l, &l.o);
				arm_deadline(&l);
				break;
			case SRC_WATCHDOG:
				if (read(l.watchdog_fd, &ticks, sizeof(ticks)) < 0 && errno == EAGAIN)
					break;
				notify_send(&l.notify, "WATCHDOG=1");
				break;
			case SRC_STATE:
				if (read(l.state_fd, &ticks, sizeof(ticks)) < 0 && errno == EAGAIN)
					break;
				daemon_state_save(d, "periodic");
				break;
			case SRC_SIGNAL:
				run = handle_signal(&l);
				break;
			case SRC_X_MAX:
			default:
				break;
			}
		}
	}
	goto out;

fail_errno:
	log_msg(LOG_ERR, "event loop: %s", strerror(errno));
	rc = GRIPD_EXIT_RUNTIME;
out:
	notify_send(&l.notify, "STOPPING=1");
	if (l.can[d->active].in.fd >= 0) {
		/* The service ran: keep what it learned. */
		daemon_state_save(d, "stop");
		daemon_log_counters(d, LOG_INFO);
		log_can_counters(&l, LOG_INFO);
	}
	can_close(&l.can[0]);
	can_close(&l.can[1]);
	if (l.watchdog_fd >= 0)
		close(l.watchdog_fd);
	if (l.deadline_fd >= 0)
		close(l.deadline_fd);
	if (l.state_fd >= 0)
		close(l.state_fd);
	if (l.sigfd >= 0)
		close(l.sigfd);
	if (l.epfd >= 0)
		close(l.epfd);
	notify_close(&l.notify);
	return rc;
}
