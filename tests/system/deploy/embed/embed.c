/* embed: a program outside gripd's tree, built against the installed
 * libgripd with nothing but `pkg-config --cflags --libs gripd`. It drives the
 * observer through 5 s of a steady left turn at 20 m/s (ay 4 m/s^2, neutral
 * steer) and checks that the estimates run, stay finite and turn the right
 * way, then prints the scalar type the library was built with.
 * Exit 0 good, 1 a check failed. */
#include <math.h>
#include <stdio.h>

#include "gripd/observer.h"

static struct observer obs; /* caller storage, not moved after init */

int main(void)
{
	struct vehicle_params car;
	struct observer_tuning tun;
	struct observer_output est;
	const char *bad = NULL;
	const double v = 20.0, ay = 4.0;          /* m/s, m/s^2 */
	const double yaw = ay / v;                 /* rad/s on a steady circle */
	int k, rc, fails = 0;

	vehicle_params_defaults(&car);
	observer_tuning_defaults(&tun);
	rc = observer_init(&obs, &car, &tun, &bad);
	if (rc < 0) {
		fprintf(stderr, "embed: observer_init: %d (%s)\n", rc, bad ? bad : "?");
		return 1;
	}
	for (k = 0; k < 500; k++) {
		/* kinematic steering for the yaw rate, at the wheel through a ratio
		 * of 15.5 (a typical passenger car; any plausible value does) */
		double steer = 15.5 * yaw * 2.6 / v;
		struct observer_sample in = {
			.dt_s = (gd_real)0.01,
			.steer_wheel_rad = (gd_real)steer, .steer_valid = 1,
			.wheel_mps = { (gd_real)v, (gd_real)v, (gd_real)v, (gd_real)v },
			.wheel_valid = { 1, 1, 1, 1 },
			.yaw_rate_rps = (gd_real)yaw, .yaw_rate_valid = 1,
			.ax_mps2 = 0, .ax_valid = 1, .ay_mps2 = (gd_real)ay, .ay_valid = 1,
		};

		if (observer_step(&obs, &in, &est) < 0) {
			fprintf(stderr, "embed: step %d refused\n", k);
			fails++;
		}
	}
	if (!(est.status & OBS_STATUS_RUNNING)) {
		fprintf(stderr, "embed: the observer is not running after 5 s at 20 m/s\n");
		fails++;
	}
	if (!isfinite((double)est.beta_rad) || !isfinite((double)est.mu) ||
	    !(fabs((double)est.vg_mps - v) < 1.0)) {
		fprintf(stderr, "embed: estimates off: vg %g m/s, beta %g rad, mu %g\n",
			(double)est.vg_mps, (double)est.beta_rad, (double)est.mu);
		fails++;
	}
	/* a left turn: the front tyres push left (positive y, ISO 8855) */
	if (!((double)est.fy_n[VEHICLE_WHEEL_FL] > 0.0 && (double)est.fy_n[VEHICLE_WHEEL_FR] > 0.0)) {
		fprintf(stderr, "embed: front lateral forces %g %g N, expected > 0 in a left turn\n",
			(double)est.fy_n[VEHICLE_WHEEL_FL], (double)est.fy_n[VEHICLE_WHEEL_FR]);
		fails++;
	}
	printf("embed: libgripd in %s (%zu-byte scalars), struct observer %zu bytes, "
	       "vg %.2f m/s, Fy front %.0f %.0f N, mu %.2f\n",
	       GD_REAL_NAME, sizeof(gd_real), sizeof(struct observer), (double)est.vg_mps,
	       (double)est.fy_n[VEHICLE_WHEEL_FL], (double)est.fy_n[VEHICLE_WHEEL_FR], (double)est.mu);
	return fails ? 1 : 0;
}
