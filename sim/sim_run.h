/* A whole simulation run as a stream of events: ESP frames (after fault
 * injection) and truth rows, in time order. */
#ifndef SIM_RUN_H
#define SIM_RUN_H

#include <stdbool.h>
#include <stdint.h>

#include "sim_esp.h"
#include "sim_fault.h"
#include "sim_rng.h"
#include "sim_sensor.h"
#include "sim_truth.h"

#define SIM_RUN_QUEUE_MAX 1024  /* events waiting to be taken */
#define SIM_RUN_HOLD_MAX 512    /* frames a burst can hold back */
#define SIM_RUN_BUS_GAP_US 5    /* spacing of frames sent back to back */
_Static_assert(SIM_RUN_QUEUE_MAX > SIM_RUN_HOLD_MAX + 16, "a flushed burst and one tick's events fit the queue");

/* Error-frame classes of <linux/can/error.h>, for the log. */
#define SIM_CAN_ERR_FLAG 0x20000000u
#define SIM_CAN_ERR_CRTL 0x00000004u
#define SIM_CAN_ERR_BUSOFF 0x00000040u
#define SIM_CAN_ERR_RESTARTED 0x00000100u
#define SIM_CAN_ERR_CRTL_TX_PASSIVE 0x20u

struct sim_frame {
	int64_t t_us;            /* since the start of the run */
	uint32_t can_id;         /* 11-bit id, or SIM_CAN_ERR_FLAG | class for an error frame */
	uint8_t len;
	uint8_t data[SIM_ESP_DLC];
	bool error;
	int msg;                 /* enum sim_msg, -1 for an error frame */
};

struct sim_truth_row {
	int64_t t_us;
	double beta_rad, vg_mps, yaw_rate_radps;
	double ax_mps2, ay_mps2;           /* CG acceleration in body axes (not what the sensor reads) */
	double ay_meas_mps2;               /* what the roll-tilted accelerometer reads, noise-free */
	double fy_n[SIM_WHEEL_N];          /* wheel-frame lateral forces */
	double fz_n[SIM_WHEEL_N];
	double fx_n[SIM_WHEEL_N];
	double mu;                         /* road friction under the CG */
	double x_m, y_m, psi_rad;
	double swa_deg, delta_rad;         /* steering-wheel and road-wheel angle */
	double phi_rad;                    /* roll */
};

enum sim_event_kind { SIM_EV_FRAME, SIM_EV_TRUTH };

struct sim_event {
	enum sim_event_kind kind;
	struct sim_frame frame;
	/* for an ESP frame: the physical values the sensors gave (before
	 * quantisation) and the raw values sent (after any fault) */
	double phys[SIM_SIG_N];
	int64_t raw[SIM_SIG_N];
	bool faulted;                      /* a fault changed or delayed this frame */
	struct sim_truth_row truth;
};

struct sim_run_config {
	uint64_t seed;
	struct sim_vehicle_params vehicle;
	struct sim_driver_params driver;
	struct sim_sensor_params sensors;
	struct sim_faults faults;
	double warmup_s;         /* > 0: this much ordinary driving on the same road first, in the same run */
};

struct sim_run_stats {
	uint64_t frames, dropped, held, error_frames, saturated, lost_queue_full;
};

struct sim_run {
	struct sim_run_config cfg;
	const struct sim_esp *esp;
	struct sim_truth truth;
	struct sim_scenario scenario;      /* the scenario after the warm-up */
	bool warming;                      /* still in the warm-up */
	int64_t warm_end_us;
	bool glitch_done[SIM_FAULTS_MAX];
	struct sim_fault_hold fault_hold[SIM_FAULTS_MAX]; /* stuck sensors' values */
	struct sim_sensors sensors;
	struct sim_rng fault_rng;
	uint8_t counter[SIM_MSG_N];
	int64_t last_tx_us;
	struct sim_event queue[SIM_RUN_QUEUE_MAX];
	int q_head, q_len;
	struct sim_event hold[SIM_RUN_HOLD_MAX];
	int hold_len;
	int64_t hold_release_us;
	bool finished;
	struct sim_run_stats stats;
};

/* Defaults for everything but the scenario: seed 1, no faults, no warm-up. */
void sim_run_default_config(struct sim_run_config *cfg);
/* Start a run of sc; esp (the ESP's messages in the DBC) must outlive it.
 * 0, or -EINVAL with a message in err (a fault the DBC cannot carry, e.g.
 * "not available" for a signal without such a value, a warm-up out of
 * sim_scenario_ordinary's range). With cfg->warmup_s > 0 the run is
 * sim_scenario_ordinary() on sc's road (mu before any step) from 50 km/h to
 * sc's start speed, then sc, which starts at the tick of warmup_s. */
int sim_run_init(struct sim_run *r, const struct sim_run_config *cfg, const struct sim_scenario *sc,
		 const struct sim_esp *esp, char *err, size_t err_size);
/* The next event: 1 with *ret filled, 0 at the end of the run. */
int sim_run_next(struct sim_run *r, struct sim_event *ret);

#endif
