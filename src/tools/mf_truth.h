/* An independent truth for the observer's tests and example: a car integrated
 * in body-frame vx, vy, r with Magic Formula tyres (load-sensitive stiffness
 * and grip), tyre lag, suspension-lagged load transfer, body roll tilting the
 * accelerometer, drag, rolling resistance, a speed-holding driver and noisy
 * ESP sensors.  Plain double, header-only, shares no code with the observer
 * (whose model is a four-wheel (Vg, beta) model with its own tyre curve). */
#ifndef GRIPD_MF_TRUTH_H
#define GRIPD_MF_TRUTH_H

#include <math.h>
#include <stdint.h>
#include <string.h>

struct mft_params {
	double m, iz, l1, l2, e, h;        /* kg, kg m^2, m */
	double ratio;                      /* steering ratio */
	double c_front, c_rear;            /* cornering stiffness per tyre at static load, N/rad */
	double a4;                         /* load at which stiffness peaks / 2, N (sin(2 atan(Fz/a4))) */
	double mf_c, mf_e;                 /* Magic Formula shape and curvature */
	double mu_load;                    /* grip falls by this share per static load added */
	double sigma;                      /* relaxation length, m */
	double tau_load;                   /* load transfer lag, s */
	double roll_grad;                  /* body roll per g, rad */
	double tau_roll;                   /* roll lag, s */
	double roll_front;                 /* share of lateral load transfer on the front */
	double cda, crr;                   /* drag area m^2, rolling resistance coefficient */
	double v_set;                      /* driver's speed, m/s */
	/* sensor noise sds and biases */
	double sd_wheel, sd_yaw, sd_ax, sd_ay, sd_steer, bias_yaw, bias_ay;
};

struct mft_state {
	double vx, vy, r;                  /* body frame, m/s and rad/s */
	double fy[4];                      /* lateral force of each tyre (wheel frame), N */
	double dfz_long, dfz_lat;          /* lagged load transfer (per wheel, total lateral) */
	double phi;                        /* roll angle, rad */
	double ax, ay;                     /* body accelerations of the last step, m/s^2 */
	double fz[4], fx[4];               /* loads and longitudinal forces of the last step */
	double drive;                      /* driver's longitudinal force, N */
	uint64_t rng;
};

#define MFT_G 9.80665

/* Golf 7-class car with its own tyre and chassis details. */
static inline void mft_params_defaults(struct mft_params *p)
{
	memset(p, 0, sizeof(*p));
	p->m = 1400.0;
	p->iz = 2200.0;
	p->l1 = 1.030;
	p->l2 = 1.607;
	p->e = 1.535;
	p->h = 0.55;
	p->ratio = 15.0;
	p->c_front = 60000.0;
	p->c_rear = 55000.0;
	p->a4 = 8000.0;
	p->mf_c = 1.3;
	p->mf_e = -0.5;
	p->mu_load = 0.10;
	p->sigma = 0.5;
	p->tau_load = 0.08;
	p->roll_grad = 0.070;
	p->tau_roll = 0.12;
	p->roll_front = 0.60;
	p->cda = 0.65;
	p->crr = 0.012;
	p->v_set = 60.0 / 3.6;
	p->sd_wheel = 0.05;
	p->sd_yaw = 0.003;
	p->sd_ax = 0.08;
	p->sd_ay = 0.08;
	p->sd_steer = 0.002;
	p->bias_yaw = 0.001;
	p->bias_ay = 0.03;
}

static inline void mft_init(struct mft_state *s, double v, uint64_t seed)
{
	memset(s, 0, sizeof(*s));
	s->vx = v;
	s->rng = seed ? seed : 0x9e3779b97f4a7c15ull;
}

/* xorshift64* and Box-Muller: reproducible from the seed. */
static inline double mft_uniform(struct mft_state *s)
{
	s->rng ^= s->rng >> 12;
	s->rng ^= s->rng << 25;
	s->rng ^= s->rng >> 27;
	return ((double)((s->rng * 2685821657736338717ull) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

static inline double mft_gauss(struct mft_state *s)
{
	double u1 = mft_uniform(s), u2 = mft_uniform(s);

	return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

static inline double mft_static_load(const struct mft_params *p, int axle)
{
	return 0.5 * p->m * MFT_G * (axle == 0 ? p->l2 : p->l1) / (p->l1 + p->l2);
}

/* Magic Formula lateral force for slip angle alpha, load fz, friction mu. */
static inline double mft_tyre(const struct mft_params *p, int axle, double alpha, double fz, double mu)
{
	double fz0 = mft_static_load(p, axle);
	double c0 = axle == 0 ? p->c_front : p->c_rear;
	double calpha, d, b, ba;

	if (fz <= 0.0)
		return 0.0;
	calpha = c0 * sin(2.0 * atan(fz / p->a4)) / sin(2.0 * atan(fz0 / p->a4));
	d = mu * (1.0 - p->mu_load * (fz - fz0) / fz0) * fz;
	b = calpha / (p->mf_c * d);
	ba = b * alpha;
	return d * sin(p->mf_c * atan(ba - p->mf_e * (ba - atan(ba))));
}

/* One step of dt with road-wheel angle delta and friction mu (RK2 on the
 * rigid body, exact lag for loads, roll and tyres over the step). */
static inline void mft_step(const struct mft_params *p, struct mft_state *s, double delta, double mu,
                            double dt)
{
	const double px[4] = { p->l1, p->l1, -p->l2, -p->l2 };
	const double py[4] = { p->e / 2, -p->e / 2, p->e / 2, -p->e / 2 };
	const double dl[4] = { delta, delta, 0.0, 0.0 };
	double fz0f = mft_static_load(p, 0), fz0r = mft_static_load(p, 1);
	double v = sqrt(s->vx * s->vx + s->vy * s->vy);
	double k1[3], k2[3], mid[3];
	double resist, fx_tot;
	int w, pass;

	/* driver: a proportional speed hold on the front wheels (FWD), brakes 70/30 */
	resist = 0.5 * 1.2 * p->cda * v * v + p->crr * p->m * MFT_G;
	s->drive = resist + p->m * 0.8 * (p->v_set - s->vx);
	fx_tot = s->drive;
	if (fx_tot >= 0) {
		s->fx[0] = s->fx[1] = 0.5 * fx_tot;
		s->fx[2] = s->fx[3] = 0.0;
	} else {
		s->fx[0] = s->fx[1] = 0.35 * fx_tot;
		s->fx[2] = s->fx[3] = 0.15 * fx_tot;
	}

	/* loads from the lagged transfer of the last accelerations */
	s->fz[0] = fz0f - s->dfz_long - p->roll_front * s->dfz_lat;
	s->fz[1] = fz0f - s->dfz_long + p->roll_front * s->dfz_lat;
	s->fz[2] = fz0r + s->dfz_long - (1.0 - p->roll_front) * s->dfz_lat;
	s->fz[3] = fz0r + s->dfz_long + (1.0 - p->roll_front) * s->dfz_lat;
	for (w = 0; w < 4; w++)
		if (s->fz[w] < 0.0)
			s->fz[w] = 0.0;

	/* tyre lag toward the Magic Formula force at the current slip */
	for (w = 0; w < 4; w++) {
		double ux = s->vx - py[w] * s->r, uy = s->vy + px[w] * s->r;
		double alpha = dl[w] - atan2(uy, ux);
		double fss = mft_tyre(p, w < 2 ? 0 : 1, alpha, s->fz[w], mu);
		double keep = exp(-v * dt / p->sigma);

		s->fy[w] = fss + (s->fy[w] - fss) * keep;
	}

	/* rigid body, midpoint rule with the tyre forces of this step */
	for (pass = 0; pass < 2; pass++) {
		double *k = pass == 0 ? k1 : k2;
		double vx = pass == 0 ? s->vx : mid[0], vy = pass == 0 ? s->vy : mid[1];
		double r = pass == 0 ? s->r : mid[2];
		double bx = 0, by = 0, mz = 0, vv = sqrt(vx * vx + vy * vy);

		for (w = 0; w < 4; w++) {
			double fxb = s->fx[w] * cos(dl[w]) - s->fy[w] * sin(dl[w]);
			double fyb = s->fx[w] * sin(dl[w]) + s->fy[w] * cos(dl[w]);

			bx += fxb;
			by += fyb;
			mz += px[w] * fyb - py[w] * fxb;
		}
		resist = 0.5 * 1.2 * p->cda * vv * vv + p->crr * p->m * MFT_G;
		bx -= resist * (vv > 0 ? vx / vv : 1.0);
		by -= resist * (vv > 0 ? vy / vv : 0.0);
		k[0] = bx / p->m + r * vy;
		k[1] = by / p->m - r * vx;
		k[2] = mz / p->iz;
		if (pass == 0) {
			s->ax = bx / p->m;
			s->ay = by / p->m;
			mid[0] = s->vx + 0.5 * dt * k[0];
			mid[1] = s->vy + 0.5 * dt * k[1];
			mid[2] = s->r + 0.5 * dt * k[2];
		}
	}
	s->vx += dt * k2[0];
	s->vy += dt * k2[1];
	s->r += dt * k2[2];

	/* suspension: load transfer and roll follow the accelerations with a lag */
	{
		double kl = exp(-dt / p->tau_load), kr = exp(-dt / p->tau_roll);
		double long_ss = 0.5 * p->m * s->ax * p->h / (p->l1 + p->l2);
		double lat_ss = p->m * s->ay * p->h / p->e;
		double phi_ss = p->roll_grad * s->ay / MFT_G;

		s->dfz_long = long_ss + (s->dfz_long - long_ss) * kl;
		s->dfz_lat = lat_ss + (s->dfz_lat - lat_ss) * kl;
		s->phi = phi_ss + (s->phi - phi_ss) * kr;
	}
}

/* What the ESP sends, with noise: steering-wheel angle, wheel speeds (each
 * wheel's rolling speed), yaw rate, ax and ay as a body-fixed accelerometer
 * tilted by roll reads them. */
struct mft_sensors {
	double steer_wheel, wheel[4], yaw_rate, ax, ay;
};

static inline void mft_sense(const struct mft_params *p, struct mft_state *s, double delta,
                             struct mft_sensors *o)
{
	const double px[4] = { p->l1, p->l1, -p->l2, -p->l2 };
	const double py[4] = { p->e / 2, -p->e / 2, p->e / 2, -p->e / 2 };
	const double dl[4] = { delta, delta, 0.0, 0.0 };
	int w;

	o->steer_wheel = delta * p->ratio + p->sd_steer * mft_gauss(s);
	for (w = 0; w < 4; w++) {
		double ux = s->vx - py[w] * s->r, uy = s->vy + px[w] * s->r;

		o->wheel[w] = ux * cos(dl[w]) + uy * sin(dl[w]) + p->sd_wheel * mft_gauss(s);
	}
	o->yaw_rate = s->r + p->bias_yaw + p->sd_yaw * mft_gauss(s);
	o->ax = s->ax + p->sd_ax * mft_gauss(s);
	o->ay = s->ay + MFT_G * sin(s->phi) + p->bias_ay + p->sd_ay * mft_gauss(s);
}

static inline double mft_beta(const struct mft_state *s)
{
	return atan2(s->vy, s->vx);
}

/* The built-in manoeuvre: a chicane at 60 km/h, two steering sweeps of
 * opposite sign (amplitude sw_amp rad at the wheel, period 2 s) after 1 s
 * straight, then straight again.  Returns the road-wheel angle at t. */
static inline double mft_chicane_delta(const struct mft_params *p, double t, double sw_amp)
{
	double sw = 0.0;

	if (t >= 1.0 && t < 3.0)
		sw = sw_amp * sin(M_PI * (t - 1.0));
	else if (t >= 3.5 && t < 5.5)
		sw = -sw_amp * sin(M_PI * (t - 3.5));
	return sw / p->ratio;
}

#endif
