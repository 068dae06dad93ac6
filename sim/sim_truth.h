/* The truth run: vehicle, driver and road of one scenario, stepped at 1 ms. */
#ifndef SIM_TRUTH_H
#define SIM_TRUTH_H

#include <stdint.h>

#include "sim_driver.h"
#include "sim_scenario.h"
#include "sim_vehicle.h"

#define SIM_TRUTH_DT_US 1000 /* integration step, us */

struct sim_truth {
	struct sim_vehicle_params vp;
	struct sim_scenario sc;
	struct sim_driver drv;
	struct sim_vehicle_input in;    /* the inputs of the last step */
	double x[SIM_STATE_N];
	struct sim_vehicle_out out;     /* forces and accelerations at the current state */
	double brake_force_n;           /* total commanded brake force, N (>= 0) */
	double swa_rate_radps;          /* steering-wheel rate over the last step */
	int64_t t_us;                   /* time since the start */
	int64_t t0_us;                  /* when the scenario started (after a warm-up) */
};

void sim_truth_init(struct sim_truth *t, const struct sim_vehicle_params *vp,
		    const struct sim_driver_params *dp, const struct sim_scenario *sc);
/* End a warm-up: go on with scenario sc from now, the car placed at its
 * start with the same motion, lateral offset and heading error. */
void sim_truth_switch(struct sim_truth *t, const struct sim_scenario *sc);
/* Advance one SIM_TRUTH_DT_US step. */
void sim_truth_step(struct sim_truth *t);
/* Advance one step driven open loop: the front wheels at delta_rad (no
 * actuator), the speed held at v_ref_mps (changing at a_ref_mps2, fed
 * forward) by the driver's speed control, the road's friction mu under every
 * wheel (the scenario's path and road unused). */
void sim_truth_step_open(struct sim_truth *t, double delta_rad, double v_ref_mps, double a_ref_mps2, double mu);
/* True once the scenario's duration has passed (after its start). */
int sim_truth_done(const struct sim_truth *t);
/* Road friction under the CG now. */
double sim_truth_mu(const struct sim_truth *t);

#endif
