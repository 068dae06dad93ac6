/* The run loop: truth at 1 ms, the ESP's messages at their cycle and phase,
 * faults between the ESP and the bus. */
#include "sim_run.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define RAD2DEG (180.0 / M_PI)

void sim_run_default_config(struct sim_run_config *cfg)
{
	memset(cfg, 0, sizeof(*cfg));
	cfg->seed = 1;
	sim_vehicle_default_params(&cfg->vehicle);
	sim_driver_default_params(&cfg->driver);
	sim_sensor_default_params(&cfg->sensors);
}

static int64_t tick_of(double t_s)
{
	int64_t us = (int64_t)llround(t_s * 1e6);
	return us / SIM_TRUTH_DT_US * SIM_TRUTH_DT_US;
}

int sim_run_init(struct sim_run *r, const struct sim_run_config *cfg, const struct sim_scenario *sc,
		 const struct sim_esp *esp, char *err, size_t err_size)
{
	for (int i = 0; i < cfg->faults.n; i++) {
		const struct sim_fault *f = &cfg->faults.f[i];
		if (f->kind == SIM_FAULT_NA && !esp->sig[f->signal].has_na) {
			snprintf(err, err_size, "fault na: signal %s has no \"%s\" value in the DBC",
				 sim_esp_signal_name((enum sim_sig)f->signal), SIM_ESP_NA_TEXT);
			return -EINVAL;
		}
	}
	r->cfg = *cfg;
	r->esp = esp;
	r->scenario = *sc;
	r->warming = cfg->warmup_s > 0.0;
	r->warm_end_us = 0;
	memset(r->glitch_done, 0, sizeof(r->glitch_done));
	memset(r->fault_hold, 0, sizeof(r->fault_hold));
	if (r->warming) {
		struct sim_scenario warm;
		double a;
		double v0 = sim_speed_profile_at(&sc->speed, 0.0, &a);
		if (sim_scenario_ordinary(&warm, sc->road.mu0, cfg->warmup_s, 50.0 / 3.6, v0) < 0) {
			snprintf(err, err_size, "warm-up of %g s: expected 20 to 600 s", cfg->warmup_s);
			return -EINVAL;
		}
		r->warm_end_us = tick_of(cfg->warmup_s);
		sim_truth_init(&r->truth, &cfg->vehicle, &cfg->driver, &warm);
	} else {
		sim_truth_init(&r->truth, &cfg->vehicle, &cfg->driver, sc);
	}
	sim_sensors_init(&r->sensors, &cfg->sensors, cfg->seed);
	sim_rng_init(&r->fault_rng, cfg->seed, 7);
	for (int m = 0; m < SIM_MSG_N; m++)
		r->counter[m] = 15; /* the first frame carries 0 */
	r->last_tx_us = -1000000;
	r->q_head = r->q_len = 0;
	r->hold_len = 0;
	r->hold_release_us = 0;
	r->finished = false;
	memset(&r->stats, 0, sizeof(r->stats));
	return 0;
}


static void push(struct sim_run *r, const struct sim_event *ev)
{
	if (r->q_len >= SIM_RUN_QUEUE_MAX) {
		r->stats.lost_queue_full++;
		return;
	}
	r->queue[(r->q_head + r->q_len) % SIM_RUN_QUEUE_MAX] = *ev;
	r->q_len++;
}

/* A frame goes on the bus no earlier than the bus is free. */
static void transmit(struct sim_run *r, struct sim_event *ev)
{
	if (ev->frame.t_us < r->last_tx_us + SIM_RUN_BUS_GAP_US) {
		ev->frame.t_us = r->last_tx_us + SIM_RUN_BUS_GAP_US;
		ev->faulted = ev->faulted || !ev->frame.error;
	}
	r->last_tx_us = ev->frame.t_us;
	if (ev->frame.error)
		r->stats.error_frames++;
	else
		r->stats.frames++;
	push(r, ev);
}

static void error_frame(struct sim_run *r, int64_t t_us, uint32_t cls, uint8_t d1)
{
	struct sim_event ev;
	memset(&ev, 0, sizeof(ev));
	ev.kind = SIM_EV_FRAME;
	ev.frame.t_us = t_us;
	ev.frame.can_id = SIM_CAN_ERR_FLAG | cls;
	ev.frame.len = 8;
	ev.frame.data[1] = d1;
	ev.frame.error = true;
	ev.frame.msg = -1;
	transmit(r, &ev);
}

static void read_sensors(struct sim_run *r, enum sim_msg m, double phys[SIM_SIG_N])
{
	for (int s = 0; s < SIM_SIG_N; s++)
		phys[s] = 0.0;
	if (m == SIM_MSG_WHEEL_SPEEDS) {
		struct sim_wheel_reading w;
		sim_sensors_wheels(&r->sensors, &r->truth, &w);
		for (int i = 0; i < SIM_WHEEL_N; i++)
			phys[SIM_SIG_WS_FL + i] = w.speed_kmh[i];
	} else if (m == SIM_MSG_DYNAMICS) {
		struct sim_dyn_reading d;
		sim_sensors_dynamics(&r->sensors, &r->truth, &d);
		phys[SIM_SIG_DYN_YAW_RATE] = d.yaw_rate_degps;
		phys[SIM_SIG_DYN_AY] = d.ay_mps2;
		phys[SIM_SIG_DYN_AX] = d.ax_mps2;
	} else {
		struct sim_steer_reading st;
		sim_sensors_steering(&r->sensors, &r->truth, &st);
		phys[SIM_SIG_STR_SWA] = st.swa_deg;
		phys[SIM_SIG_STR_SWA_SPEED] = st.swa_speed_degps;
		phys[SIM_SIG_STR_BRAKE_PRESSURE] = st.brake_bar;
		phys[SIM_SIG_STR_BRAKE_ACTIVE] = st.brake_active ? 1.0 : 0.0;
	}
}

static void truth_row(const struct sim_truth *t, struct sim_truth_row *row)
{
	row->t_us = t->t_us;
	row->beta_rad = t->out.beta_rad;
	row->vg_mps = t->out.vg_mps;
	row->yaw_rate_radps = t->x[SIM_R_RADPS];
	row->ax_mps2 = t->out.ax_mps2;
	row->ay_mps2 = t->out.ay_mps2;
	row->ay_meas_mps2 = t->out.ay_meas_mps2;
	for (int w = 0; w < SIM_WHEEL_N; w++) {
		row->fy_n[w] = t->out.fy_n[w];
		row->fz_n[w] = t->out.fz_n[w];
		row->fx_n[w] = t->out.fx_n[w];
	}
	row->mu = sim_truth_mu(t);
	row->x_m = t->x[SIM_X_M];
	row->y_m = t->x[SIM_Y_M];
	row->psi_rad = t->x[SIM_PSI_RAD];
	row->swa_deg = t->drv.delta_rad * t->vp.steer_ratio * RAD2DEG;
	row->delta_rad = t->drv.delta_rad;
	row->phi_rad = t->x[SIM_PHI_RAD];
}

static void send_message(struct sim_run *r, enum sim_msg m, int64_t t_us)
{
	const struct sim_esp_message *msg = sim_esp_message(m);
	double t_s = (double)t_us * 1e-6;
	struct sim_event ev;
	memset(&ev, 0, sizeof(ev));
	ev.kind = SIM_EV_FRAME;
	ev.frame.t_us = t_us;
	ev.frame.can_id = msg->id;
	ev.frame.len = SIM_ESP_DLC;
	ev.frame.msg = (int)m;
	read_sensors(r, m, ev.phys);
	for (int s = 0; s < SIM_SIG_N; s++) {
		if (sim_esp_signal_msg((enum sim_sig)s) != m)
			continue;
		bool sat;
		double v = ev.phys[s];
		/* wrong sensors: the value changed before it is quantised */
		for (int i = 0; i < r->cfg.faults.n; i++) {
			const struct sim_fault *f = &r->cfg.faults.f[i];
			if (f->signal == s && sim_fault_is_sensor(f) && sim_fault_active(f, t_s)) {
				v = sim_fault_sensor_value(f, &r->fault_hold[i], t_s, v);
				ev.faulted = true;
			}
		}
		ev.raw[s] = sim_esp_quantise(r->esp, (enum sim_sig)s, v, &sat);
		if (sat)
			r->stats.saturated++;
	}

	bool freeze = false, badcrc = false, lost = false, burst = false;
	int64_t burst_end = 0;
	for (int i = 0; i < r->cfg.faults.n; i++) {
		const struct sim_fault *f = &r->cfg.faults.f[i];
		int on = sim_fault_active(f, t_s);
		switch (f->kind) {
		case SIM_FAULT_DROP:
			if ((f->can_id == 0 || f->can_id == msg->id) && sim_rng_uniform(&r->fault_rng) < f->prob)
				lost = true;
			break;
		case SIM_FAULT_STOP:
			lost = lost || (on && f->can_id == msg->id);
			break;
		case SIM_FAULT_BADCRC:
			badcrc = badcrc || (on && f->can_id == msg->id);
			break;
		case SIM_FAULT_FREEZE:
			freeze = freeze || (on && f->can_id == msg->id);
			break;
		case SIM_FAULT_NA:
		case SIM_FAULT_OOR:
			if (on && sim_esp_signal_msg((enum sim_sig)f->signal) == m) {
				/* "not available", or the top of the field short of it */
				const struct sim_esp_sig *g = &r->esp->sig[f->signal];
				int64_t top = g->raw_max - (g->has_na && g->na_raw == g->raw_max);
				ev.raw[f->signal] = f->kind == SIM_FAULT_NA ? g->na_raw : top;
				ev.faulted = true;
			}
			break;
		case SIM_FAULT_GLITCH:
			if (on && !r->glitch_done[i] && sim_esp_signal_msg((enum sim_sig)f->signal) == m) {
				const struct sim_esp_sig *g = &r->esp->sig[f->signal];
				int64_t v;
				if (f->has_value) {
					v = sim_esp_quantise(r->esp, (enum sim_sig)f->signal, f->value, NULL);
				} else {
					/* a tenth of the field off, towards the middle of the range */
					int64_t step = (g->raw_max - g->raw_min) / 10;
					v = ev.raw[f->signal] + (ev.raw[f->signal] > (g->raw_max + g->raw_min) / 2 ? -step : step);
					if (g->has_na && v == g->na_raw)
						v += v > g->raw_min ? -1 : 1;
				}
				ev.raw[f->signal] = v;
				ev.faulted = true;
				r->glitch_done[i] = true;
			}
			break;
		case SIM_FAULT_BURST:
			if (on) {
				burst = true;
				burst_end = tick_of(f->t0_s + f->dur_s);
			}
			break;
		case SIM_FAULT_BUSOFF:
			lost = lost || on;
			break;
		default:
			break;
		}
	}
	if (!freeze)
		r->counter[m] = (uint8_t)((r->counter[m] + 1u) & 0x0Fu);
	sim_esp_pack(r->esp, m, ev.raw, r->counter[m], ev.frame.data);
	if (badcrc)
		ev.frame.data[0] ^= 0xFFu;
	ev.faulted = ev.faulted || freeze || badcrc;
	if (lost) {
		r->stats.dropped++;
		return;
	}
	if (burst) {
		if (r->hold_len >= SIM_RUN_HOLD_MAX) {
			r->stats.dropped++;
			return;
		}
		ev.faulted = true;
		r->hold[r->hold_len++] = ev;
		r->hold_release_us = burst_end;
		r->stats.held++;
		return;
	}
	transmit(r, &ev);
}

static void tick(struct sim_run *r)
{
	int64_t t = r->truth.t_us;

	if (r->warming && t >= r->warm_end_us) {
		sim_truth_switch(&r->truth, &r->scenario);
		r->warming = false;
	}
	if (r->hold_len > 0 && t >= r->hold_release_us) {
		for (int i = 0; i < r->hold_len; i++) {
			r->hold[i].frame.t_us = t;
			transmit(r, &r->hold[i]);
		}
		r->hold_len = 0;
	}
	for (int i = 0; i < r->cfg.faults.n; i++) {
		const struct sim_fault *f = &r->cfg.faults.f[i];
		if (f->kind != SIM_FAULT_BUSOFF)
			continue;
		int64_t t0 = tick_of(f->t0_s), t1 = tick_of(f->t0_s + f->dur_s);
		if (t == t0)
			error_frame(r, t, SIM_CAN_ERR_CRTL, SIM_CAN_ERR_CRTL_TX_PASSIVE);
		if (t == t0 + SIM_TRUTH_DT_US)
			error_frame(r, t, SIM_CAN_ERR_BUSOFF, 0);
		if (t == t1)
			error_frame(r, t, SIM_CAN_ERR_RESTARTED, 0);
	}
	for (int m = 0; m < SIM_MSG_N; m++) {
		const struct sim_esp_message *msg = sim_esp_message((enum sim_msg)m);
		if (t % r->esp->cycle_us[m] != msg->phase_us)
			continue;
		send_message(r, (enum sim_msg)m, t);
		if (m == SIM_MSG_DYNAMICS) {
			struct sim_event ev;
			memset(&ev, 0, sizeof(ev));
			ev.kind = SIM_EV_TRUTH;
			truth_row(&r->truth, &ev.truth);
			push(r, &ev);
		}
	}
	sim_truth_step(&r->truth);
}

int sim_run_next(struct sim_run *r, struct sim_event *ret)
{
	while (r->q_len == 0) {
		if (r->finished)
			return 0;
		if (!r->warming && sim_truth_done(&r->truth)) {
			/* a burst still held at the end goes out now */
			for (int i = 0; i < r->hold_len; i++) {
				r->hold[i].frame.t_us = r->truth.t_us;
				transmit(r, &r->hold[i]);
			}
			r->hold_len = 0;
			r->finished = true;
			continue;
		}
		tick(r);
	}
	*ret = r->queue[r->q_head];
	r->q_head = (r->q_head + 1) % SIM_RUN_QUEUE_MAX;
	r->q_len--;
	return 1;
}
