/* The body's roll mode seen by the accelerometer.  docs/model.md, "Inputs". */
#include "gripd/roll.h"

#include <assert.h>
#include <stddef.h>

void roll_filter_reset(struct roll_filter *f)
{
	assert(f);
	f->phi_rad = GD_R(0.0);
	f->rate_rps = GD_R(0.0);
	f->ay_prev_mps2 = GD_R(0.0);
	f->primed = 0;
}

gd_real roll_filter_step(struct roll_filter *f, const struct vehicle_params *p, gd_real ay_mps2,
                         gd_real dt_s)
{
	/* Roll phi follows the body's ay with gradient rho (rad/g), frequency w
	 * and damping z:  phi'' + 2 z w phi' + w^2 phi = w^2 rho ay_body / g,
	 * and the sensor reads ay = ay_body + g phi (small angles).  With only
	 * the sensor's ay known, ay_body = ay - g phi closes the loop:
	 *   phi'' + 2 z w phi' + w^2 (1 + rho) phi = w^2 rho ay / g.
	 * Trapezoidal (Tustin) step, stable at any dt, with ay linear over it. */
	const gd_real rho = p->roll_gradient_rad_per_g;
	gd_real w, a, b, c, h, det, rhs0, rhs1, u;

	assert(f && p && dt_s > GD_R(0.0));
	if (!(p->roll_freq_hz > GD_R(0.0)) || !f->primed) {
		/* static roll, or the first ay: the steady roll of this ay */
		f->primed = 1;
		f->phi_rad = rho * ay_mps2 / ((GD_R(1.0) + rho) * VEHICLE_G_MPS2);
		f->rate_rps = GD_R(0.0);
		f->ay_prev_mps2 = ay_mps2;
		return VEHICLE_G_MPS2 * f->phi_rad;
	}
	w = GD_R(6.283185307179586) * p->roll_freq_hz;
	a = w * w * (GD_R(1.0) + rho);
	b = GD_R(2.0) * p->roll_damping * w;
	c = w * w * rho / VEHICLE_G_MPS2;
	h = GD_R(0.5) * dt_s;
	u = h * (ay_mps2 + f->ay_prev_mps2); /* dt times the step's mean ay */
	/* (I - A h) s' = (I + A h) s + B u, A = [0 1; -a -b], B = [0; c] */
	rhs0 = f->phi_rad + h * f->rate_rps;
	rhs1 = f->rate_rps * (GD_R(1.0) - b * h) - a * h * f->phi_rad + c * u;
	det = GD_R(1.0) + b * h + a * h * h;
	f->phi_rad = ((GD_R(1.0) + b * h) * rhs0 + h * rhs1) / det;
	f->rate_rps = (rhs1 - a * h * rhs0) / det;
	f->ay_prev_mps2 = ay_mps2;
	return VEHICLE_G_MPS2 * f->phi_rad;
}
