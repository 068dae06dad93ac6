/* Fuzz target: the frame path through the service (service.c) with a shipped configuration and
 * its real DBC: arbitrary frames (known and unknown ids, any length and payload, error frames)
 * at arbitrary times (forward, backwards, jumps of days), and the timer at its deadlines.
 * Oracles: every estimate handed out is finite with every standard deviation >= 0; a frame's
 * VALID bit is the call's; VALID set implies each carried estimate lies within its DBC range and
 * the frame decodes back to the estimate it was made from; the next deadline never lies in the
 * past after the timer ran; the calls' counters add up. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "fuzz.h"
#include "gripd/codec.h"
#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/e2e.h"
#include "gripd/service.h"

#define MAX_RECORDS 4096 /* bounds one input's time */

/*
 * The input: a byte choosing the configuration (enum fuzz_conf), then records.
 *   op >= 0xF0    the timer: service_on_timer at the deadline (or 100 ms on
 *                 when none is pending)
 *   otherwise     a frame: one flags byte
 *                   bits 0-1  time step: 0 +u16 us, 1 +u16 ms, 2 -u16 us,
 *                             3 +-i32 ms (jumps of up to 24 days either way)
 *                   bit 2     protect it as its message's E2E profile says
 *                             (checksum and the next alive counter)
 *                   bit 3     id from 4 bytes (bit 31 extended, bit 29 error
 *                             frame), else the id of supervised message op % n
 *                 then the time step's bytes, the id's if any, a length byte
 *                 (bit 7 CAN FD, low 7 bits capped at 64) and the payload;
 *                 before it, the timer at every deadline up to its time.
 * tests/tools/fuzz/make_seeds.py writes the seeds in this encoding.
 */
static struct service svc;
static struct gripd_config cfg;
static uint8_t counters[SERVICE_MSG_MAX];

static double est_si(const struct observer_output *est, int e, int *known)
{
	*known = 1;
	switch (e) {
	case CONFIG_EST_BETA: return (double)est->beta_rad;
	case CONFIG_EST_BETA_SD: return (double)est->beta_sd_rad;
	case CONFIG_EST_MU: return (double)est->mu;
	case CONFIG_EST_MU_SD: return (double)est->mu_sd;
	case CONFIG_EST_VG: return (double)est->vg_mps;
	case CONFIG_EST_YAW_RATE: return (double)est->yaw_rate_rps;
	case CONFIG_EST_FY_FL: return (double)est->fy_n[0];
	case CONFIG_EST_FY_FR: return (double)est->fy_n[1];
	case CONFIG_EST_FY_RL: return (double)est->fy_n[2];
	case CONFIG_EST_FY_RR: return (double)est->fy_n[3];
	default: *known = 0; return 0.0;
	}
}

static void check_finite(double v, const char *what)
{
	FUZZ_CHECK(isfinite(v), "%s is %g", what, v);
}

static void check_sd(double v, const char *what)
{
	FUZZ_CHECK(isfinite(v) && v >= 0.0, "%s is %g", what, v);
}

static void check_out(const struct service_out *out, int n, const char *call)
{
	const struct observer_output *y = &out->est;

	FUZZ_CHECK(n == out->n && n >= 0 && n <= SERVICE_OUT_MAX, "%s returned %d for %d frames", call, n, out->n);
	if (n == 0)
		return;
	FUZZ_CHECK(n == svc.n_outputs, "%s: %d frames for %d outputs", call, n, svc.n_outputs);
	check_finite((double)y->vg_mps, "vg");
	check_sd((double)y->vg_sd_mps, "vg_sd");
	check_finite((double)y->yaw_rate_rps, "yaw_rate");
	check_sd((double)y->yaw_rate_sd_rps, "yaw_rate_sd");
	check_finite((double)y->beta_rad, "beta");
	check_sd((double)y->beta_sd_rad, "beta_sd");
	for (int w = 0; w < 4; w++) {
		check_finite((double)y->fy_n[w], "fy");
		check_sd((double)y->fy_sd_n[w], "fy_sd");
	}
	check_finite((double)y->mu, "mu");
	check_sd((double)y->mu_sd, "mu_sd");
	check_finite((double)y->mu_used, "mu_used");
	check_finite((double)y->c_front, "c_front");
	check_sd((double)y->c_front_sd, "c_front_sd");
	check_finite((double)y->c_rear, "c_rear");
	check_sd((double)y->c_rear_sd, "c_rear_sd");
	check_sd((double)y->nis, "nis");
	for (int k = 0; k < OBS_LEARN_N; k++) {
		check_finite((double)out->learned.value[k], "a learned value");
		check_sd((double)out->learned.sd[k], "a learned sd");
	}

	for (int i = 0; i < n; i++) {
		const struct service_output *o = &svc.outputs[i];
		const struct canframe *f = &out->frames[i];
		int valid = (out->status & SERVICE_STATUS_VALID) != 0;

		FUZZ_CHECK(f->id == o->id && f->len == o->length, "%s: frame %d is not output %s", call, i, o->name);
		for (int e = 0; e < CONFIG_EST_X_MAX; e++) {
			const struct dbc_signal *sig = o->sig[e];
			double phys, want, tol;
			int known, r;

			if (!sig)
				continue;
			r = codec_decode(svc.out_dbc, sig, f->data, f->len, &phys);
#ifdef GRIPD_FUZZ_TWIN
			if (e == CONFIG_EST_VALID)
				phys = 1.0 - phys; /* the twin: a VALID bit not the call's must be caught */
#endif
			FUZZ_CHECK(r == 0, "%s: %s does not decode from %s (%d)", call, sig->name, o->name, r);
			if (e == CONFIG_EST_VALID) {
				FUZZ_CHECK(phys == (valid ? 1.0 : 0.0), "%s: %s says %g, the call's status %svalid", call,
					   sig->name, phys, valid ? "" : "in");
				continue;
			}
			if (!valid || e > CONFIG_EST_VALID)
				continue;
			/* VALID: the value must lie in the signal's range, as the DBC states it */
			if (sig->minimum < sig->maximum) {
				tol = fabs(sig->factor);
				FUZZ_CHECK(phys >= sig->minimum - tol && phys <= sig->maximum + tol,
					   "%s: VALID frame %s carries %s = %g outside [%g, %g]", call, o->name, sig->name,
					   phys, sig->minimum, sig->maximum);
			}
			/* ... and be the estimate, to the field's resolution */
			want = est_si(y, e, &known);
			if (known && !(out->first_saturated[i] & (UINT32_C(1) << e)) && o->saturated[e] == 0) {
				double got = phys * o->si_scale[e] + o->si_offset[e];

				tol = fabs(sig->factor * o->si_scale[e]) * 0.5 + 1e-9 * fabs(want) + 1e-12;
				FUZZ_CHECK(fabs(got - want) <= tol, "%s: VALID frame %s: %s decodes to %.17g, the estimate is %.17g",
					   call, o->name, sig->name, got, want);
			}
		}
	}
}

/* The index in svc.msgs of the message frame f belongs to, or -1. */
static int msg_of(const struct canframe *f)
{
	int i;

	for (i = 0; i < svc.n_msgs; i++)
		if (svc.msgs[i].sup.id == f->id &&
		    svc.msgs[i].sup.extended == ((f->flags & CANFRAME_EXTENDED) != 0))
			return i;
	return -1;
}

/* Protect a payload as its message's profile says, with the next counter. */
static void protect(int mi, struct canframe *f)
{
	const struct supervise_msg *m = &svc.msgs[mi].sup;
	struct e2e_protection p;

	p = m->e2e;
	if (p.profile == E2E_PROFILE_NONE)
		return;
	(void)e2e_protect(&p, f->id, f->data, f->len, counters[mi]);
	counters[mi] = (uint8_t)(counters[mi] + 1u);
	if (p.profile == E2E_PROFILE_1 || p.profile == E2E_PROFILE_2)
		counters[mi] = (uint8_t)(counters[mi] % 15u);
}

/* What the daemon does before a frame at t: the timer at every deadline
 * up to t, as offline mode does it (at most MAX_TIMERS of them: a gap of a
 * day is millions of heartbeat cycles; the rest are skipped, which calling
 * the service late allows). */
#define MAX_TIMERS 64
static void run_due_timers(int64_t t)
{
	static struct service_out out;

	for (int k = 0; k < MAX_TIMERS; k++) {
		int64_t d = service_next_deadline(&svc), after;
		int n;

		if (d > t)
			return;
		memset(&out, 0xFF, sizeof(out));
		n = service_on_timer(&svc, d, &out);
		check_out(&out, n, "service_on_timer");
		after = service_next_deadline(&svc);
		FUZZ_CHECK(after > d, "after the timer at its deadline %lld the deadline is %lld: it does not advance",
			   (long long)d, (long long)after);
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct fuzz_reader rd = { data, data + size };
	static struct service_out out;
	int64_t t = 1000000;
	uint32_t frames = 0;

	fuzz_start_service(&svc, &cfg, (enum fuzz_conf)(fuzz_take(&rd) % FUZZ_CONF_X_MAX));
	memset(counters, 0, sizeof(counters));
	for (int rec = 0; rec < MAX_RECORDS && rd.p < rd.end; rec++) {
		unsigned op = fuzz_take(&rd);
		int n;

		if (op >= 0xF0) {
			int64_t d = service_next_deadline(&svc);

			t = d == INT64_MAX ? t + 100000 : (d > t ? d : t);
			memset(&out, 0xFF, sizeof(out));
			n = service_on_timer(&svc, t, &out);
			check_out(&out, n, "service_on_timer");
			d = service_next_deadline(&svc);
			FUZZ_CHECK(d > t, "after the timer at %lld the deadline is %lld: it does not advance",
				   (long long)t, (long long)d);
			continue;
		}

		unsigned flags = fuzz_take(&rd);
		struct canframe f;
		int mi = -1;

		switch (flags & 3u) {
		case 0: t += (int64_t)(fuzz_take(&rd) | fuzz_take(&rd) << 8); break;
		case 1: t += 1000 * (int64_t)(fuzz_take(&rd) | fuzz_take(&rd) << 8); break;
		case 2: t -= (int64_t)(fuzz_take(&rd) | fuzz_take(&rd) << 8); break;
		default: t += 1000 * (int64_t)(int32_t)fuzz_take_u32(&rd); break;
		}
		memset(&f, 0, sizeof(f));
		if (flags & 8u) {
			uint32_t id = fuzz_take_u32(&rd);

			if (id & 0x80000000u)
				f.flags |= CANFRAME_EXTENDED;
			if (id & 0x20000000u) /* CAN_ERR_FLAG */
				f.flags |= CANFRAME_ERROR | CANFRAME_EXTENDED;
			f.id = id & (f.flags ? CANFRAME_EFF_MAX : CANFRAME_SFF_MAX);
		} else {
			mi = (int)(op % (unsigned)svc.n_msgs);
			f.id = svc.msgs[mi].sup.id;
			if (svc.msgs[mi].sup.extended)
				f.flags |= CANFRAME_EXTENDED;
		}
		unsigned len = fuzz_take(&rd);
		if (len & 0x80u)
			f.flags |= CANFRAME_FD;
		f.len = (uint8_t)((len & 0x7Fu) > CANFRAME_DATA_MAX ? CANFRAME_DATA_MAX : (len & 0x7Fu));
		/* the bound again in the loop: GCC 12 at -O2 vectorises the loop
		 * without it and warns of a write past data (-Wstringop-overflow) */
		for (unsigned i = 0; i < f.len && i < CANFRAME_DATA_MAX; i++)
			f.data[i] = (uint8_t)fuzz_take(&rd);
		f.time_us = t > 0 ? (uint64_t)t : 0u;
		if (flags & 4u) {
			if (mi < 0)
				mi = msg_of(&f);
			if (mi >= 0)
				protect(mi, &f);
		}
		run_due_timers(t);
		memset(&out, 0xFF, sizeof(out));
		n = service_on_frame(&svc, &f, t, &out, NULL);
		frames++;
		check_out(&out, n, "service_on_frame");
	}
	const struct service_counters *c = service_counters(&svc);
	FUZZ_CHECK(c->frames == frames, "%u frames counted for %u given", c->frames, frames);
	FUZZ_CHECK(c->frames_out_valid <= c->frames_out, "%u VALID frames of %u", c->frames_out_valid, c->frames_out);
	FUZZ_CHECK(c->steps_refused <= c->steps, "%u steps refused of %u", c->steps_refused, c->steps);
	char text[8192];
	FUZZ_CHECK(service_format_counters(&svc, text, sizeof(text)) > 0, "no counters text");
	return 0;
}
