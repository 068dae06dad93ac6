/* Tests of the observer's vehicle model: Dugoff, the four-wheel dynamics
 * against an independent body-frame formulation, the linear single-track
 * steady state, exact mirror symmetry, the inputs and the wheel-speed speed. */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "gripd/vehicle.h"

#ifdef GRIPD_REAL_FLOAT
#define REL_TOL 1e-4
#else
#define REL_TOL 1e-9
#endif

static void test_defaults_valid(void **state)
{
	struct vehicle_params p;
	const char *field = "untouched";

	(void)state;
	vehicle_params_defaults(&p);
	assert_int_equal(vehicle_params_validate(&p, &field), 0);
	assert_string_equal(field, "untouched");
}

static void test_validation_names_field(void **state)
{
	struct vehicle_params p;
	const char *field = NULL;

	(void)state;
	vehicle_params_defaults(&p);
	p.mass_kg = GD_R(-1.0);
	assert_int_equal(vehicle_params_validate(&p, &field), -EINVAL);
	assert_string_equal(field, "mass_kg");

	vehicle_params_defaults(&p);
	p.track_m = (gd_real)NAN;
	assert_int_equal(vehicle_params_validate(&p, &field), -EINVAL);
	assert_string_equal(field, "track_m");

	vehicle_params_defaults(&p);
	p.drive = (enum vehicle_drive)7;
	assert_int_equal(vehicle_params_validate(&p, &field), -EINVAL);
	assert_string_equal(field, "drive");

	vehicle_params_defaults(&p);
	p.c_front_npr = GD_R(60.0); /* kN/rad typed for N/rad */
	assert_int_equal(vehicle_params_validate(&p, NULL), -EINVAL);
}

static void test_dugoff_linear_and_saturating(void **state)
{
	const gd_real c = GD_R(60000.0), fz = GD_R(4000.0), mu = GD_R(0.9);
	const gd_real mufz = mu * fz;
	gd_real h = GD_R(1e-4), slope, prev, f;
	double t;

	(void)state;
	/* exactly 0 at zero slip, odd */
	assert_true(vehicle_dugoff_fy(c, GD_R(0.0), mufz) == GD_R(0.0));
	assert_true(vehicle_dugoff_fy(c, GD_R(0.3), mufz) == -vehicle_dugoff_fy(c, GD_R(-0.3), mufz));
	/* slope C at small slip */
	slope = (vehicle_dugoff_fy(c, h, mufz) - vehicle_dugoff_fy(c, -h, mufz)) / (GD_R(2.0) * h);
	assert_true(fabs((double)slope / (double)c - 1.0) < REL_TOL * 10);
	/* exactly linear up to the knee mu Fz / 2 */
	f = vehicle_dugoff_fy(c, GD_R(0.49) * mufz / c, mufz);
	assert_true(fabs((double)f - 0.49 * (double)mufz) < REL_TOL * (double)mufz);
	/* continuous at the knee */
	f = vehicle_dugoff_fy(c, GD_R(0.5001) * mufz / c, mufz);
	assert_true(fabs((double)f - 0.5 * (double)mufz) < 1e-3 * (double)mufz);
	/* monotone, below mu Fz, tending to it */
	prev = GD_R(0.0);
	for (t = 0.001; t < 100.0; t *= 1.2) {
		f = vehicle_dugoff_fy(c, (gd_real)t, mufz);
		assert_true(f >= prev);
		assert_true(f <= mufz);
		prev = f;
	}
	assert_true((double)mufz - (double)prev < 1e-3 * (double)mufz);
	/* beyond the knee it is c tan a (2 - lambda) lambda, the published form */
	{
		double ta = 0.1, lam = (double)mufz / (2.0 * (double)c * ta);
		double ref = (double)c * ta * (2.0 - lam) * lam;

		f = vehicle_dugoff_fy(c, (gd_real)ta, mufz);
		assert_true(fabs((double)f - ref) < REL_TOL * 10 * ref);
	}
}

/* Fy / (mu Fz) of the algebraic curve computed the long way, in double */
static double algebraic_ref(double u, double n)
{
	return u / pow(1.0 + pow(u, n), 1.0 / n);
}

static void test_algebraic_linear_start_and_saturating(void **state)
{
	const gd_real c = GD_R(60000.0), fz = GD_R(4000.0), mu = GD_R(0.9);
	const gd_real mufz = mu * fz;
	const gd_real shapes[] = { GD_R(1.5), GD_R(2.0), GD_R(3.0), GD_R(4.5) };
	gd_real h = GD_R(1e-4), slope, prev, f;
	size_t i;
	double t;

	(void)state;
	for (i = 0; i < sizeof(shapes) / sizeof(shapes[0]); i++) {
		gd_real n = shapes[i];

		/* exactly 0 at zero slip, odd, slope c */
		assert_true(vehicle_algebraic_fy(c, GD_R(0.0), mufz, n) == GD_R(0.0));
		assert_true(vehicle_algebraic_fy(c, GD_R(0.3), mufz, n) ==
		            -vehicle_algebraic_fy(c, GD_R(-0.3), mufz, n));
		/* (the secant over +-h is below c by the curve's own u^n / n) */
		slope = (vehicle_algebraic_fy(c, h, mufz, n) - vehicle_algebraic_fy(c, -h, mufz, n)) /
		        (GD_R(2.0) * h);
		assert_true(fabs((double)slope / (double)c - 1.0) <
		            REL_TOL * 10 + pow((double)(c * h / mufz), (double)n) / (double)n);
		/* the published form at a few grip uses (the n = 2, 3 fast paths too) */
		for (t = 0.1; t < 5.0; t *= 1.7) {
			double ta = t * (double)mufz / (double)c;

			f = vehicle_algebraic_fy(c, (gd_real)ta, mufz, n);
			assert_true(fabs((double)f / (double)mufz - algebraic_ref(t, (double)n)) <
			            REL_TOL * 10);
		}
		/* monotone (to the last rounding: near mu Fz single precision
		 * resolves 2e-4 N), below mu Fz, tending to it, mu Fz far out */
		prev = GD_R(0.0);
		for (t = 0.001; t < 100.0; t *= 1.2) {
			f = vehicle_algebraic_fy(c, (gd_real)t, mufz, n);
			assert_true(f >= prev - GD_R(2.0) * GD_EPS * mufz);
			assert_true(f <= mufz);
			prev = f;
		}
		assert_true((double)mufz - (double)prev < 1e-3 * (double)mufz);
		f = vehicle_algebraic_fy(c, GD_R(1e6), mufz, n);
		/* (to the n = 3 root's error, 2.4e-12, or the last rounding) */
		assert_true(f <= mufz && (double)mufz - (double)f <=
		            fmax(4.0 * (double)GD_EPS, 3e-12) * (double)mufz);
		/* a lifted wheel carries nothing, whatever the slip */
		assert_true(vehicle_algebraic_fy(c, GD_R(0.1), GD_R(0.0), n) == GD_R(0.0));
		/* nor does a vanishing grip, and nothing turns into NaN on the way
		 * (a denormal mu Fz would make 1 / (mu Fz) infinite) */
		assert_true(vehicle_algebraic_fy(c, GD_R(0.0), GD_R(1e-38), n) == GD_R(0.0));
		assert_true(vehicle_algebraic_fy(c, GD_R(0.1), GD_R(1e-38), n) == GD_R(0.0));
	}
	/* n = 3: at half the grip the curve has given up 4 % of the linear force
	 * (Dugoff nothing), at u = 1 it is 2^(-1/3) mu Fz (Dugoff 0.75) */
	f = vehicle_algebraic_fy(c, GD_R(0.5) * mufz / c, mufz, GD_R(3.0));
	assert_true(fabs((double)f / (double)mufz - 0.5 / cbrt(1.125)) < REL_TOL * 10);
	assert_true((double)f / (double)mufz < 0.49);
	f = vehicle_algebraic_fy(c, mufz / c, mufz, GD_R(3.0));
	assert_true(fabs((double)f / (double)mufz - 1.0 / cbrt(2.0)) < REL_TOL * 10);
}

static void test_tyre_selects_the_curve(void **state)
{
	struct vehicle_params p;
	const gd_real c = GD_R(60000.0), mufz = GD_R(3600.0), ta = GD_R(0.05);

	(void)state;
	vehicle_params_defaults(&p);
	assert_int_equal(p.tyre, VEHICLE_TYRE_ALGEBRAIC);
	assert_true(vehicle_tyre_fy(&p, c, ta, mufz) == vehicle_algebraic_fy(c, ta, mufz, p.tyre_shape));
	p.tyre = VEHICLE_TYRE_DUGOFF;
	assert_true(vehicle_tyre_fy(&p, c, ta, mufz) == vehicle_dugoff_fy(c, ta, mufz));
	assert_true(vehicle_tyre_fy(&p, c, ta, mufz) !=
	            vehicle_algebraic_fy(c, ta, mufz, p.tyre_shape));
	/* out of range: named */
	{
		const char *field = NULL;

		p.tyre = VEHICLE_TYRE_X_MAX;
		assert_int_equal(vehicle_params_validate(&p, &field), -EINVAL);
		assert_string_equal(field, "tyre");
		vehicle_params_defaults(&p);
		p.tyre_shape = GD_R(0.5);
		assert_int_equal(vehicle_params_validate(&p, &field), -EINVAL);
		assert_string_equal(field, "tyre_shape");
	}
}

/* The four steady forces stay finite, and vanish, when the friction or a
 * wheel's load vanishes, with and without slip, for both tyres. */
static void test_tyre_forces_finite_at_vanishing_grip(void **state)
{
	static const gd_real mus[] = { GD_R(0.0), GD_R(1e-30), GD_R(1e-7), GD_R(1e-38) };
	struct vehicle_params p;
	struct vehicle_inputs in;
	struct vehicle_state x = { 0 };
	gd_real fy[VEHICLE_WHEEL_N];
	size_t i;
	int tyre, w, k;

	(void)state;
	vehicle_params_defaults(&p);
	x.vg_mps = GD_R(20.0);
	for (tyre = 0; tyre < VEHICLE_TYRE_X_MAX; tyre++) {
		p.tyre = (enum vehicle_tyre)tyre;
		for (k = 0; k < 2; k++) {
			/* k = 0 straight (no slip), k = 1 a hard turn that lifts the
			 * inner wheels: ay 30 m/s^2 moves more than their static load */
			vehicle_inputs_compute(&p, k ? GD_R(2.0) : GD_R(0.0), GD_R(0.0),
			                       k ? GD_R(30.0) : GD_R(0.0), GD_R(20.0), GD_R(0.01), &in);
			if (k)
				assert_true(in.fz_n[VEHICLE_WHEEL_FL] == GD_R(0.0));
			for (i = 0; i < sizeof(mus) / sizeof(mus[0]); i++) {
				vehicle_tyre_forces(&p, &in, &x, mus[i], fy);
				for (w = 0; w < VEHICLE_WHEEL_N; w++)
					assert_true(isfinite(fy[w]) && fabs((double)fy[w]) < 1e-3);
			}
		}
	}
}

/* ---- independent formulation: body-frame vx, vy, r with RK4 ---------------- */

struct indep {
	double vx, vy, r, fy[4];
};

/* derivatives with the same tyre (vehicle_tyre_fy) and the same inputs,
 * everything else written from scratch: wheel positions, atan2 slip angles,
 * rotation of each wheel's force into the body frame, r x F moments */
static void indep_deriv(const struct vehicle_params *p, const struct vehicle_inputs *in, double mu,
                        const struct indep *s, struct indep *d)
{
	const double l1 = (double)p->l1_m, l2 = (double)p->l2_m, e2 = (double)p->track_m / 2.0;
	const double m = (double)p->mass_kg, iz = (double)p->yaw_inertia_kgm2;
	const double px[4] = { l1, l1, -l2, -l2 };
	const double py[4] = { e2, -e2, e2, -e2 };
	const double delta[4] = { (double)in->delta_rad, (double)in->delta_rad, 0.0, 0.0 };
	double fx_b = 0, fy_b = 0, mz = 0, v = sqrt(s->vx * s->vx + s->vy * s->vy);
	int w;

	for (w = 0; w < 4; w++) {
		double ux = s->vx - py[w] * s->r, uy = s->vy + px[w] * s->r;
		double alpha = delta[w] - atan2(uy, ux);
		/* the friction ellipse, as docs/model.md states it: the pure
		 * lateral force times sqrt(1 - (Fx / mu Fz)^2), at least 30 % of it,
		 * none below a 1 % share */
		double grip = mu * (double)in->fz_n[w];
		double share = grip > 0.0 ? (double)in->fx_n[w] / grip : 0.0;
		double lat = share * share > 1e-4 ? fmax(sqrt(fmax(1.0 - share * share, 0.0)), 0.3) : 1.0;
		double fss = lat * (double)vehicle_tyre_fy(p, in->c_npr[w], (gd_real)tan(alpha),
		                                           (gd_real)grip);
		double fxw = (double)in->fx_n[w], fyw = s->fy[w];
		double bx = fxw * cos(delta[w]) - fyw * sin(delta[w]);
		double by = fxw * sin(delta[w]) + fyw * cos(delta[w]);

		fx_b += bx;
		fy_b += by;
		mz += px[w] * by - py[w] * bx;
		d->fy[w] = v / (double)p->relax_len_m * (fss - s->fy[w]);
	}
	d->vx = fx_b / m + s->r * s->vy;
	d->vy = fy_b / m - s->r * s->vx;
	d->r = mz / iz;
}

static void indep_axpy(struct indep *o, const struct indep *a, double h, const struct indep *d)
{
	int w;

	o->vx = a->vx + h * d->vx;
	o->vy = a->vy + h * d->vy;
	o->r = a->r + h * d->r;
	for (w = 0; w < 4; w++)
		o->fy[w] = a->fy[w] + h * d->fy[w];
}

static void indep_rk4(const struct vehicle_params *p, const struct vehicle_inputs *in, double mu,
                      struct indep *s, double dt)
{
	struct indep k1, k2, k3, k4, t;
	int w;

	indep_deriv(p, in, mu, s, &k1);
	indep_axpy(&t, s, dt / 2, &k1);
	indep_deriv(p, in, mu, &t, &k2);
	indep_axpy(&t, s, dt / 2, &k2);
	indep_deriv(p, in, mu, &t, &k3);
	indep_axpy(&t, s, dt, &k3);
	indep_deriv(p, in, mu, &t, &k4);
	s->vx += dt / 6 * (k1.vx + 2 * k2.vx + 2 * k3.vx + k4.vx);
	s->vy += dt / 6 * (k1.vy + 2 * k2.vy + 2 * k3.vy + k4.vy);
	s->r += dt / 6 * (k1.r + 2 * k2.r + 2 * k3.r + k4.r);
	for (w = 0; w < 4; w++)
		s->fy[w] += dt / 6 * (k1.fy[w] + 2 * k2.fy[w] + 2 * k3.fy[w] + k4.fy[w]);
}

/* Largest errors of the model against the independent formulation over a
 * 3 s braking slalom that saturates the tyres (mu 0.8), relative to the
 * largest values of each signal. */
struct cmp {
	double beta, r, v, fy;              /* largest errors */
	double max_beta, max_r, max_fy;     /* largest values */
};

static void compare_run(double dt, enum vehicle_tyre tyre, struct cmp *c)
{
	struct vehicle_params p;
	struct vehicle_state x;
	struct indep s;
	const double mu = 0.8;
	int k, w, steps = (int)(3.0 / dt + 0.5);

	vehicle_params_defaults(&p);
	p.tyre = tyre;
	memset(&x, 0, sizeof(x));
	memset(&s, 0, sizeof(s));
	memset(c, 0, sizeof(*c));
	x.vg_mps = GD_R(20.0);
	s.vx = 20.0;
	for (k = 0; k < steps; k++) {
		double t = k * dt;
		double sw = 1.2 * sin(2.0 * M_PI * 0.7 * t);
		double ax = -1.5, ay = 5.0 * sin(2.0 * M_PI * 0.7 * t - 0.5);
		struct vehicle_inputs in;
		double beta_i, v_i;

		/* both take their relaxation speed from the independent state */
		v_i = sqrt(s.vx * s.vx + s.vy * s.vy);
		vehicle_inputs_compute(&p, (gd_real)sw, (gd_real)ax, (gd_real)ay, (gd_real)v_i,
		                       (gd_real)dt, &in);
		vehicle_step(&p, &in, (gd_real)mu, &x);
		indep_rk4(&p, &in, mu, &s, dt);

		beta_i = atan2(s.vy, s.vx);
		v_i = sqrt(s.vx * s.vx + s.vy * s.vy);
		c->beta = fmax(c->beta, fabs((double)x.beta_rad - beta_i));
		c->r = fmax(c->r, fabs((double)x.yaw_rate_rps - s.r));
		c->v = fmax(c->v, fabs((double)x.vg_mps - v_i));
		c->max_beta = fmax(c->max_beta, fabs(beta_i));
		c->max_r = fmax(c->max_r, fabs(s.r));
		for (w = 0; w < 4; w++) {
			c->fy = fmax(c->fy, fabs((double)x.fy_n[w] - s.fy[w]));
			c->max_fy = fmax(c->max_fy, fabs(s.fy[w]));
		}
	}
	print_message("%s dt %.1e: max |beta| %.4f rad err %.2e; max |r| %.3f err %.2e; v err %.2e; "
	              "max |Fy| %.0f N err %.2f N\n",
	              tyre == VEHICLE_TYRE_DUGOFF ? "dugoff" : "algebraic", dt, c->max_beta, c->beta, c->max_r, c->r, c->v, c->max_fy, c->fy);
}

static void model_matches_body_frame(enum vehicle_tyre tyre)
{
	struct cmp a, b;

	compare_run(1e-3, tyre, &a);
	compare_run(0.5e-3, tyre, &b);
	/* the manoeuvre is not trivial ... */
	assert_true(a.max_beta > 0.01);
	assert_true(a.max_r > 0.2);
	assert_true(a.max_fy > 2000.0);
	/* ... the two formulations agree to 1 % at 1 ms ... */
	assert_true(a.beta < 0.01 * a.max_beta);
	assert_true(a.r < 0.01 * a.max_r);
	assert_true(a.v < 0.01);
	assert_true(a.fy < 0.01 * a.max_fy);
#ifndef GRIPD_REAL_FLOAT
	/* ... and the difference is the model's first-order step: it halves
	 * with the step (a wrong term would leave an error that does not) */
	assert_true(b.beta < 0.6 * a.beta);
	assert_true(b.r < 0.6 * a.r);
	assert_true(b.fy < 0.6 * a.fy);
#endif
}

static void test_model_matches_body_frame(void **state)
{
	(void)state;
	model_matches_body_frame(VEHICLE_TYRE_ALGEBRAIC);
	model_matches_body_frame(VEHICLE_TYRE_DUGOFF);
}

/* Linear single-track steady state (textbook, e.g. Gillespie ch. 6): with
 * axle stiffnesses Cf, Cr, understeer gradient K = m/L (L2/Cf - L1/Cr),
 * r = V delta / (L + K V^2), beta = r (L2/V - m L1 V / (L Cr)). */
static void steady_state_at(double speed)
{
	struct vehicle_params p;
	struct vehicle_state x;
	const double sw = 0.15, dt = 2e-3;
	double delta, l, cf, cr, kus, r_ss, beta_ss;
	int k;

	vehicle_params_defaults(&p);
	p.c_load_sens = GD_R(0.0);
	memset(&x, 0, sizeof(x));
	delta = sw / (double)p.steering_ratio;
	l = (double)(p.l1_m + p.l2_m);
	cf = 2.0 * (double)p.c_front_npr;
	cr = 2.0 * (double)p.c_rear_npr;
	kus = (double)p.mass_kg / l * ((double)p.l2_m / cf - (double)p.l1_m / cr);
	r_ss = speed * delta / (l + kus * speed * speed);
	beta_ss = r_ss * ((double)p.l2_m / speed - (double)p.mass_kg * (double)p.l1_m * speed / (l * cr));

	for (k = 0; k < 5000; k++) { /* 10 s */
		struct vehicle_inputs in;

		x.vg_mps = (gd_real)speed; /* speed held, as the textbook assumes */
		vehicle_inputs_compute(&p, (gd_real)sw, GD_R(0.0), GD_R(0.0), (gd_real)speed,
		                       (gd_real)dt, &in);
		vehicle_step(&p, &in, GD_R(1.0), &x);
	}
	print_message("V %.0f m/s: r %.6f (single track %.6f), beta %.6f (%.6f), K %.3f deg/g\n",
	              speed, (double)x.yaw_rate_rps, r_ss, (double)x.beta_rad, beta_ss,
	              kus * 9.81 * 180.0 / M_PI);
	assert_true(fabs((double)x.yaw_rate_rps - r_ss) < 2e-3 * fabs(r_ss));
	assert_true(fabs((double)x.beta_rad - beta_ss) < 2e-3 * fabs(beta_ss) + 2e-6);
}

static void test_steady_state_single_track(void **state)
{
	(void)state;
	steady_state_at(10.0); /* beta positive */
	steady_state_at(25.0); /* beta negative */
}

static void test_mirror_exact(void **state)
{
	struct vehicle_params p;
	struct vehicle_state a, b;
	int k, w;

	(void)state;
	vehicle_params_defaults(&p);
	memset(&a, 0, sizeof(a));
	a.vg_mps = GD_R(18.0);
	b = a;
	for (k = 0; k < 2000; k++) {
		gd_real t = (gd_real)k * GD_R(0.005);
		gd_real sw = GD_R(2.0) * GD_SIN(GD_R(3.0) * t) + GD_R(0.3);
		gd_real ax = GD_R(-2.0) * GD_COS(t), ay = GD_R(6.0) * GD_SIN(GD_R(3.0) * t - GD_R(0.4));
		struct vehicle_inputs ia, ib;

		vehicle_inputs_compute(&p, sw, ax, ay, a.vg_mps, GD_R(0.005), &ia);
		vehicle_inputs_compute(&p, -sw, ax, -ay, b.vg_mps, GD_R(0.005), &ib);
		vehicle_step(&p, &ia, GD_R(0.7), &a);
		vehicle_step(&p, &ib, GD_R(0.7), &b);
		assert_true(b.vg_mps == a.vg_mps);
		assert_true(b.beta_rad == -a.beta_rad);
		assert_true(b.yaw_rate_rps == -a.yaw_rate_rps);
		assert_true(b.fy_n[VEHICLE_WHEEL_FL] == -a.fy_n[VEHICLE_WHEEL_FR]);
		assert_true(b.fy_n[VEHICLE_WHEEL_FR] == -a.fy_n[VEHICLE_WHEEL_FL]);
		assert_true(b.fy_n[VEHICLE_WHEEL_RL] == -a.fy_n[VEHICLE_WHEEL_RR]);
		assert_true(b.fy_n[VEHICLE_WHEEL_RR] == -a.fy_n[VEHICLE_WHEEL_RL]);
	}
	/* and the run was not trivially symmetric */
	assert_true(GD_FABS(a.beta_rad) > GD_R(1e-4));
	for (w = 0; w < VEHICLE_WHEEL_N; w++)
		assert_true(isfinite(a.fy_n[w]));
}

static void test_inputs_loads_and_forces(void **state)
{
	struct vehicle_params p;
	struct vehicle_inputs in;
	double m, g = (double)VEHICLE_G_MPS2, sum;
	int w;

	(void)state;
	vehicle_params_defaults(&p);
	m = (double)p.mass_kg;
	/* static: axle loads from the CG position, total m g */
	vehicle_inputs_compute(&p, GD_R(0.0), GD_R(0.0), GD_R(0.0), GD_R(20.0), GD_R(0.01), &in);
	assert_true(fabs((double)in.fz_n[0] - m * g * (double)p.l2_m / (2.0 * (double)(p.l1_m + p.l2_m))) < 1e-3 * m);
	/* braking 4 m/s^2 while turning left 5 m/s^2 (as measured) */
	vehicle_inputs_compute(&p, GD_R(1.5), GD_R(-4.0), GD_R(5.0), GD_R(20.0), GD_R(0.01), &in);
	sum = 0;
	for (w = 0; w < VEHICLE_WHEEL_N; w++)
		sum += (double)in.fz_n[w];
	assert_true(fabs(sum - m * g) < 1e-4 * m * g);
	assert_true(in.fz_n[VEHICLE_WHEEL_FR] > in.fz_n[VEHICLE_WHEEL_FL]); /* right loaded */
	assert_true(in.fz_n[VEHICLE_WHEEL_RR] > in.fz_n[VEHICLE_WHEEL_RL]);
	assert_true(in.fz_n[VEHICLE_WHEEL_FL] + in.fz_n[VEHICLE_WHEEL_FR] >
	            2 * vehicle_static_wheel_load_n(&p, 0)); /* front loaded by braking */
	/* pitch moment balance: m ax h = L * (rear gain) */
	{
		double front = (double)(in.fz_n[0] + in.fz_n[1]) - 2.0 * (double)vehicle_static_wheel_load_n(&p, 0);

		assert_true(fabs(front - m * 4.0 * (double)p.cg_height_m / (double)(p.l1_m + p.l2_m)) < 1e-3 * m);
	}
	/* brake balance: 70 % of m ax on the front */
	assert_true(fabs((double)(in.fx_n[0] + in.fx_n[1]) - (-4.0 * m * 0.7)) < 1e-4 * m);
	assert_true(fabs((double)(in.fx_n[2] + in.fx_n[3]) - (-4.0 * m * 0.3)) < 1e-4 * m);
	/* driving, FWD: all on the front */
	vehicle_inputs_compute(&p, GD_R(0.0), GD_R(2.0), GD_R(0.0), GD_R(20.0), GD_R(0.01), &in);
	assert_true(fabs((double)(in.fx_n[0] + in.fx_n[1]) - 2.0 * m) < 1e-4 * m);
	assert_true(in.fx_n[2] == GD_R(0.0));
	/* road-wheel angle and relaxation */
	vehicle_inputs_compute(&p, GD_R(1.5), GD_R(0.0), GD_R(0.0), GD_R(20.0), GD_R(0.01), &in);
	assert_true(fabs((double)in.delta_rad - 0.1) < 1e-6);
	assert_true(fabs((double)in.relax_keep - exp(-20.0 * 0.01 / 0.4)) < 1e-6);
	assert_true(fabs((double)in.relax_mean - (1.0 - exp(-0.5)) / 0.5) < 1e-6);
}

static void test_vx_from_wheels(void **state)
{
	struct vehicle_params p;
	struct vehicle_inputs in;
	gd_real ws[4], vx = GD_R(-1.0);
	const gd_real r = GD_R(0.4);
	int n, w;

	(void)state;
	vehicle_params_defaults(&p);
	vehicle_inputs_compute(&p, GD_R(0.0), GD_R(0.0), GD_R(0.0), GD_R(20.0), GD_R(0.01), &in);
	/* turning on the spot of a circle: left wheels slower by E r / 2 */
	for (w = 0; w < 4; w++)
		ws[w] = GD_R(20.0) + ((w & 1) ? GD_R(0.5) : GD_R(-0.5)) * p.track_m * r;
	n = vehicle_vx_from_wheels(&p, &in, ws, 0xfu, r, GD_R(0.0), GD_R(0.0), &vx);
	assert_int_equal(n, 2);
	assert_true(fabs((double)vx - 20.0) < 1e-4);
	/* braking, one wheel locked: the two fastest */
	ws[0] = ws[1] = ws[2] = ws[3] = GD_R(20.0);
	ws[2] = GD_R(0.0);
	ws[3] = GD_R(19.0);
	n = vehicle_vx_from_wheels(&p, &in, ws, 0xfu, GD_R(0.0), GD_R(0.0), GD_R(-6.0), &vx);
	assert_int_equal(n, 2);
	assert_true(fabs((double)vx - 20.0) < 1e-5);
	/* driving a FWD car with spinning fronts: the rear */
	ws[0] = GD_R(25.0);
	ws[1] = GD_R(24.0);
	ws[2] = ws[3] = GD_R(20.0);
	n = vehicle_vx_from_wheels(&p, &in, ws, 0xfu, GD_R(0.0), GD_R(0.0), GD_R(3.0), &vx);
	assert_int_equal(n, 2);
	assert_true(fabs((double)vx - 20.0) < 1e-5);
	/* coasting with one bad wheel: the median ignores it */
	ws[0] = GD_R(20.0);
	ws[1] = GD_R(20.2);
	ws[2] = GD_R(19.8);
	ws[3] = GD_R(60.0);
	n = vehicle_vx_from_wheels(&p, &in, ws, 0xfu, GD_R(0.0), GD_R(0.0), GD_R(0.0), &vx);
	assert_true(fabs((double)vx - 20.1) < 1e-5);
	/* only invalid wheels: nothing */
	vx = GD_R(-1.0);
	n = vehicle_vx_from_wheels(&p, &in, ws, 0u, GD_R(0.0), GD_R(0.0), GD_R(0.0), &vx);
	assert_int_equal(n, 0);
	assert_true(vx == GD_R(-1.0));
}

static void test_sincos(void **state)
{
	double a;

	(void)state;
	for (a = -1.0; a <= 1.0; a += 0.01) {
		gd_real s, c;

		vehicle_sincos((gd_real)a, &s, &c);
		assert_true(fabs((double)s - sin(a)) < REL_TOL * 10);
		assert_true(fabs((double)c - cos(a)) < REL_TOL * 10);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_defaults_valid),
		cmocka_unit_test(test_validation_names_field),
		cmocka_unit_test(test_dugoff_linear_and_saturating),
		cmocka_unit_test(test_algebraic_linear_start_and_saturating),
		cmocka_unit_test(test_tyre_selects_the_curve),
		cmocka_unit_test(test_tyre_forces_finite_at_vanishing_grip),
		cmocka_unit_test(test_model_matches_body_frame),
		cmocka_unit_test(test_steady_state_single_track),
		cmocka_unit_test(test_mirror_exact),
		cmocka_unit_test(test_inputs_loads_and_forces),
		cmocka_unit_test(test_vx_from_wheels),
		cmocka_unit_test(test_sincos),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
