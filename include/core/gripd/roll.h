/* The accelerometer's roll tilt: the body rolls with a second-order mode
 * driven by the lateral acceleration, and the tilted sensor reads
 * ay + g sin(roll).  From the sensor's ay alone this filter follows the tilt
 * through the mode's lag, so that the observer can take it out of the
 * loads and put it into the predicted measurement.  docs/model.md, "Inputs". */
#ifndef GRIPD_ROLL_H
#define GRIPD_ROLL_H

#include "gripd/vehicle.h"

struct roll_filter {
	gd_real phi_rad;        /* body roll, rad (positive: the sensor tilts to add to ay) */
	gd_real rate_rps;       /* its rate, rad/s */
	gd_real ay_prev_mps2;   /* the sensor's ay of the previous step */
	int primed;             /* 0 until the first ay */
};

/* Unprimed: the next roll_filter_step starts from the steady roll of its ay. */
void roll_filter_reset(struct roll_filter *f);

/* Advances the filter by dt_s with the sensor's ay (m/s^2) and returns the
 * tilt g phi, m/s^2: what the sensor reads above the body's ay.  With
 * p->roll_freq_hz = 0 the roll is static: ay rho / (1 + rho), rho the roll
 * gradient in rad/g.  Finite inputs give a finite result; dt_s > 0. */
gd_real roll_filter_step(struct roll_filter *f, const struct vehicle_params *p, gd_real ay_mps2,
                         gd_real dt_s);

#endif
