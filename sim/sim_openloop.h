/* The truth car driven open loop, its ESP sensors read straight into the
 * observer's input (no CAN between): the observer's tests, gripd-example and
 * gripd-bench drive it with a road-wheel angle, a speed to hold and the
 * road's friction, step by step. */
#ifndef SIM_OPENLOOP_H
#define SIM_OPENLOOP_H

#include <stdint.h>

#include "gripd/observer.h"
#include "sim_sensor.h"
#include "sim_truth.h"

struct sim_openloop {
	struct sim_truth truth;         /* the car: truth.x, truth.out (forces, beta), truth.vp */
	struct sim_sensors sensors;     /* sensors.par may be changed between steps */
	double v_set_mps;               /* the speed the driver holds, may be changed between steps */
	double a_set_mps2;              /* and the rate it changes at, down to 0 m/s (0: held) */
};

/* The car of the core's vehicle_params_defaults (a Golf 7-class hatchback:
 * mass, inertia, axle positions, track, stiffness at static load, roll
 * gradient, load and brake shares) with the truth's own tyre curve, roll and
 * pitch dynamics, drag and rolling resistance; and ESP sensors with noise
 * and small fixed biases (yaw rate 0.057 deg/s, ay 0.03 m/s^2), no offsets
 * or wheel scale errors. */
void sim_openloop_default_params(struct sim_vehicle_params *ret_vp, struct sim_sensor_params *ret_sp);
/* Straight driving at v_mps, the sensors' noise from seed. */
void sim_openloop_init(struct sim_openloop *c, const struct sim_vehicle_params *vp,
		       const struct sim_sensor_params *sp, double v_mps, uint64_t seed);
/* dt_s on (whole SIM_TRUTH_DT_US steps, at least one) with the front wheels
 * at delta_rad and friction mu under every wheel. */
void sim_openloop_step(struct sim_openloop *c, double delta_rad, double mu, double dt_s);
/* The sensors now, in the observer's units, every input valid, dt_s the
 * step. */
void sim_openloop_sense(struct sim_openloop *c, double dt_s, struct observer_sample *ret);
double sim_openloop_beta(const struct sim_openloop *c);
/* The built-in chicane: after 1 s straight, two steering sweeps of opposite
 * sign (swa_amp_rad at the steering wheel, 2 s each, 0.5 s apart), then
 * straight. The road-wheel angle at t_s. */
double sim_openloop_chicane_delta(const struct sim_vehicle_params *vp, double t_s, double swa_amp_rad);

#endif
