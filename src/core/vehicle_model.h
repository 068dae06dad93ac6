/* The hot part of the vehicle model, inline: vehicle.c wraps it as the
 * public vehicle_step, and the observer's process and
 * measurement functions inline it, once per sigma point, so that the state
 * stays in registers.  Private to src/core.  Equations: docs/model.md. */
#ifndef GRIPD_VEHICLE_MODEL_H
#define GRIPD_VEHICLE_MODEL_H

#include "gripd/vehicle.h"

static inline gd_real vehicle_model_dugoff(gd_real c_npr, gd_real tan_alpha, gd_real mu_fz_n)
{
	/* Dugoff with lambda = mu Fz / (2 |c tan a|): linear below the knee
	 * |c tan a| = mu Fz / 2, above it c tan a (2 - lambda) lambda, which is
	 * sign * (mu Fz - lambda mu Fz / 2).  Written this way tan a = 0 needs no
	 * guard (lambda -> infinity is the linear branch) and there is one
	 * division only where the tyre saturates. */
	gd_real lin = c_npr * tan_alpha;
	gd_real half = GD_R(0.5) * mu_fz_n;
	gd_real mag = GD_FABS(lin);
	gd_real out;

	if (mag <= half)
		return lin;
	out = mu_fz_n - half * half / mag;
	return lin > 0 ? out : -out;
}

/* Beyond this grip use u = |c tan a| / (mu Fz) the algebraic curve (n != 3)
 * is mu Fz to within u^-n / n < 1e-9 (n >= 3), and u^n could overflow float. */
#define VEHICLE_MODEL_ALGEBRAIC_U_MAX GD_R(1000.0)

/* (1 + v)^(-1/3) for v in [0, 1]: a degree-6 polynomial through the
 * Chebyshev nodes (error 1.1e-6), then one Newton step on y^-3 = 1 + v
 * (relative error below 2.4e-12, far below the model's accuracy).  With
 * libm's cbrt a filter step took 8 000 instructions more; this runs four
 * times per sigma point. */
static inline gd_real vehicle_model_inv_cbrt_1p(gd_real v)
{
	/* The polynomial by Estrin's scheme and the Newton step y (4 - a y^3) / 3
	 * as 4/3 y - (a/3) y^4: short dependency chains, since the step's time
	 * is this chain's latency, four tyres at a time. */
	gd_real a = GD_R(1.0) + v;
	gd_real v2 = v * v;
	gd_real v4 = v2 * v2;
	gd_real p01 = GD_R(0.9999989251) + v * GD_R(-0.3332270373);
	gd_real p23 = GD_R(0.2204418511) + v * GD_R(-0.1611349527);
	gd_real p46 = GD_R(0.1046579151) + v * GD_R(-0.0471023242) + v2 * GD_R(0.0100667186);
	gd_real y = p01 + v2 * p23 + v4 * p46;
	gd_real y2 = y * y;

	return GD_R(4.0 / 3.0) * y - a * GD_R(1.0 / 3.0) * (y2 * y2);
}

static inline gd_real vehicle_model_algebraic(gd_real c_npr, gd_real tan_alpha, gd_real mu_fz_n,
                                              gd_real inv_mu_fz, gd_real n)
{
	/* lin / (1 + u^n)^(1/n), with inv_mu_fz = 1 / (mu Fz) from the caller
	 * (the model has 1/Fz per step and 1/mu per sigma point: one division
	 * per sigma point in place of four).  n = 3, the default, without libm:
	 * for u <= 1 lin (1 + u^3)^(-1/3), beyond it mu Fz (1 + u^-3)^(-1/3), so
	 * that the root is only ever taken in [1, 2].  n = 2 by sqrt, others by
	 * pow, exactly mu Fz far out. */
	gd_real lin = c_npr * tan_alpha;
	gd_real mag = GD_FABS(lin);
	gd_real u, w, out;

	if (!(mu_fz_n > GD_R(0.0)))
		return GD_R(0.0); /* wheel lifted */
	if (n == GD_R(3.0)) {
		if (mag <= mu_fz_n) {
			u = mag * inv_mu_fz;
			return lin * vehicle_model_inv_cbrt_1p(u * u * u);
		}
		w = mu_fz_n / mag;
		out = mu_fz_n * vehicle_model_inv_cbrt_1p(w * w * w);
		return lin > 0 ? out : -out;
	}
	if (mag >= VEHICLE_MODEL_ALGEBRAIC_U_MAX * mu_fz_n)
		return lin > 0 ? mu_fz_n : -mu_fz_n;
	u = mag * inv_mu_fz;
	if (n == GD_R(2.0))
		return lin / GD_SQRT(GD_R(1.0) + u * u);
	return lin / GD_POW(GD_R(1.0) + GD_POW(u, n), GD_R(1.0) / n);
}

static inline gd_real vehicle_model_tyre(const struct vehicle_params *p, gd_real c_npr,
                                         gd_real tan_alpha, gd_real mu_fz_n, gd_real inv_mu_fz)
{
	if (p->tyre == VEHICLE_TYRE_DUGOFF)
		return vehicle_model_dugoff(c_npr, tan_alpha, mu_fz_n);
	return vehicle_model_algebraic(c_npr, tan_alpha, mu_fz_n, inv_mu_fz, p->tyre_shape);
}

/* Taylor series to a^9 / a^10: below 0.5 rad the truncation error is under
 * 2e-11, far below float's resolution and the model's accuracy; each is
 * exactly odd / even, which keeps the model's mirror symmetry exact.  Inline:
 * it runs twice per sigma point. */
static inline void vehicle_model_sincos(gd_real a, gd_real *ret_s, gd_real *ret_c)
{
	if (GD_FABS(a) <= GD_R(0.5)) {
		gd_real a2 = a * a;

		*ret_s = a * (GD_R(1.0) - a2 * GD_R(1.0 / 6.0) * (GD_R(1.0) - a2 * GD_R(1.0 / 20.0) *
		         (GD_R(1.0) - a2 * GD_R(1.0 / 42.0) * (GD_R(1.0) - a2 * GD_R(1.0 / 72.0)))));
		*ret_c = GD_R(1.0) - a2 * GD_R(0.5) * (GD_R(1.0) - a2 * GD_R(1.0 / 12.0) *
		         (GD_R(1.0) - a2 * GD_R(1.0 / 30.0) * (GD_R(1.0) - a2 * GD_R(1.0 / 56.0) *
		         (GD_R(1.0) - a2 * GD_R(1.0 / 90.0)))));
		return;
	}
	*ret_s = GD_SIN(a);
	*ret_c = GD_COS(a);
}

/* max without libm's NaN rules (the arguments here are finite): inlined,
 * where fmax is a call */
static inline gd_real vehicle_model_max(gd_real a, gd_real b)
{
	return a > b ? a : b;
}

/* A denominator kept positive: the wheels' forward speed, which the caller
 * keeps well above zero (low-speed hold). */
#define VEHICLE_MODEL_MIN_WHEEL_MPS GD_R(0.1)

/* Friction below this is taken as none: 1/mu stays finite in float. */
#define VEHICLE_MODEL_MIN_MU GD_R(1e-6)

/* The friction ellipse (docs/model.md, "Combined slip"; Wong, Theory of
 * Ground Vehicles): a tyre carrying the longitudinal force Fx gives
 * Fy0 sqrt(1 - (Fx / mu Fz)^2) of its pure lateral force Fy0, at least
 * VEHICLE_LAT_GRIP_MIN_SHARE of it.  Returns that factor for wheel w, with
 * its grip mu Fz and 1 / (mu Fz).  A longitudinal share below 1 % (the
 * factor's change below 5e-5) is taken as none: no root on most steps. */
static inline gd_real vehicle_model_grip(const struct vehicle_inputs *in, int w, gd_real mu_eff,
                                         gd_real inv_mu, gd_real *ret_g, gd_real *ret_inv_g)
{
	gd_real inv = inv_mu * in->inv_fz_n[w];
	gd_real share2 = in->fx_sq_n2[w] * inv * inv;

	*ret_g = mu_eff * in->fz_n[w];
	*ret_inv_g = inv;
	if (share2 > GD_R(1e-4)) {
		gd_real lat2 = GD_R(1.0) - share2;

		if (lat2 < VEHICLE_LAT_GRIP_MIN_SHARE * VEHICLE_LAT_GRIP_MIN_SHARE)
			lat2 = VEHICLE_LAT_GRIP_MIN_SHARE * VEHICLE_LAT_GRIP_MIN_SHARE;
		return GD_SQRT(lat2);
	}
	return GD_R(1.0);
}

/* tan(alpha) of the four tyres for body velocity (vx, vy) and yaw rate r:
 * tan(delta - atan(w/u)) = (tan delta u - w) / (u + tan delta w) in front,
 * -w / u behind (docs/model.md, "Slip angles"). */
static inline void vehicle_model_tan_alpha(const struct vehicle_params *p, const struct vehicle_inputs *in,
                                           gd_real vx, gd_real vy, gd_real r,
                                           gd_real ret_tan[VEHICLE_WHEEL_N])
{
	gd_real half_e_r = GD_R(0.5) * p->track_m * r;
	gd_real td = in->tan_delta;
	gd_real u_l = vx - half_e_r, u_r = vx + half_e_r;
	gd_real w_f = vy + p->l1_m * r;
	gd_real w_r = vy - p->l2_m * r;

	ret_tan[VEHICLE_WHEEL_FL] = (td * u_l - w_f) / vehicle_model_max(u_l + td * w_f, VEHICLE_MODEL_MIN_WHEEL_MPS);
	ret_tan[VEHICLE_WHEEL_FR] = (td * u_r - w_f) / vehicle_model_max(u_r + td * w_f, VEHICLE_MODEL_MIN_WHEEL_MPS);
	ret_tan[VEHICLE_WHEEL_RL] = -w_r / vehicle_model_max(u_l, VEHICLE_MODEL_MIN_WHEEL_MPS);
	ret_tan[VEHICLE_WHEEL_RR] = -w_r / vehicle_model_max(u_r, VEHICLE_MODEL_MIN_WHEEL_MPS);
}

/* The tyre's force (vehicle_model_tyre) and its slope dFy / d(tan alpha),
 * N: c y^(n+1) for the algebraic curve (y = Fy / (c tan a)), c or
 * c (mu Fz / 2)^2 / (c tan a)^2 for Dugoff's. */
static inline gd_real vehicle_model_tyre_slope(const struct vehicle_params *p, gd_real c_npr,
                                               gd_real tan_alpha, gd_real mu_fz_n,
                                               gd_real inv_mu_fz, gd_real *ret_slope)
{
	gd_real f = vehicle_model_tyre(p, c_npr, tan_alpha, mu_fz_n, inv_mu_fz);
	gd_real lin = c_npr * tan_alpha, mag = GD_FABS(lin);

	if (!(mu_fz_n > GD_R(0.0))) {
		*ret_slope = GD_R(0.0);
	} else if (p->tyre == VEHICLE_TYRE_DUGOFF) {
		gd_real half = GD_R(0.5) * mu_fz_n;

		*ret_slope = mag <= half ? c_npr : c_npr * (half / mag) * (half / mag);
	} else if (mag < GD_R(1e-9) * mu_fz_n) {
		*ret_slope = c_npr;
	} else {
		gd_real y = f / lin, y2 = y * y;

		*ret_slope = p->tyre_shape == GD_R(3.0) ? c_npr * y2 * y2
		                                        : c_npr * GD_POW(y, p->tyre_shape + GD_R(1.0));
	}
	return f;
}

/* Steady-state lateral forces for body velocity (vx, vy), yaw rate r,
 * friction mu, and the front and rear cornering stiffness scaled by kf, kr
 * (1: as the inputs have them). */
/* The four tyres' grip at friction mu (struct vehicle_grip). */
static inline void vehicle_model_grips(const struct vehicle_inputs *in, gd_real mu,
                                       struct vehicle_grip *ret)
{
	/* a friction below VEHICLE_MODEL_MIN_MU is none (keeps 1/mu finite) */
	gd_real mu_eff = mu > VEHICLE_MODEL_MIN_MU ? mu : GD_R(0.0);
	gd_real inv_mu = mu_eff > GD_R(0.0) ? GD_R(1.0) / mu_eff : GD_R(0.0);

	/* straight-line: this runs for most sigma points */
	ret->e[VEHICLE_WHEEL_FL] = vehicle_model_grip(in, VEHICLE_WHEEL_FL, mu_eff, inv_mu,
	                                              &ret->g_n[VEHICLE_WHEEL_FL], &ret->inv_g[VEHICLE_WHEEL_FL]);
	ret->e[VEHICLE_WHEEL_FR] = vehicle_model_grip(in, VEHICLE_WHEEL_FR, mu_eff, inv_mu,
	                                              &ret->g_n[VEHICLE_WHEEL_FR], &ret->inv_g[VEHICLE_WHEEL_FR]);
	ret->e[VEHICLE_WHEEL_RL] = vehicle_model_grip(in, VEHICLE_WHEEL_RL, mu_eff, inv_mu,
	                                              &ret->g_n[VEHICLE_WHEEL_RL], &ret->inv_g[VEHICLE_WHEEL_RL]);
	ret->e[VEHICLE_WHEEL_RR] = vehicle_model_grip(in, VEHICLE_WHEEL_RR, mu_eff, inv_mu,
	                                              &ret->g_n[VEHICLE_WHEEL_RR], &ret->inv_g[VEHICLE_WHEEL_RR]);
}

/* The steady-state force of wheel w at its tan(alpha) t and grip, its
 * stiffness scaled by k. */
static inline gd_real vehicle_model_curve(const struct vehicle_params *p, const struct vehicle_inputs *in,
                                          const gd_real t[VEHICLE_WHEEL_N], const struct vehicle_grip *gr,
                                          gd_real k, int w)
{
	return gr->e[w] * vehicle_model_tyre(p, k * in->c_npr[w], t[w], gr->g_n[w], gr->inv_g[w]);
}

/* Both front (rear) wheels' steady-state forces, the stiffness scaled by k.
 * Always inlined: GCC 12 made calls of them, 390 instructions a step. */
#define VEHICLE_MODEL_INLINE static inline __attribute__((always_inline))

VEHICLE_MODEL_INLINE void vehicle_model_curves_front(const struct vehicle_params *p,
                                                     const struct vehicle_inputs *in,
                                                     const gd_real t[VEHICLE_WHEEL_N],
                                                     const struct vehicle_grip *gr, gd_real k,
                                                     gd_real ret_fy_ss_n[VEHICLE_WHEEL_N])
{
	ret_fy_ss_n[VEHICLE_WHEEL_FL] = vehicle_model_curve(p, in, t, gr, k, VEHICLE_WHEEL_FL);
	ret_fy_ss_n[VEHICLE_WHEEL_FR] = vehicle_model_curve(p, in, t, gr, k, VEHICLE_WHEEL_FR);
}

VEHICLE_MODEL_INLINE void vehicle_model_curves_rear(const struct vehicle_params *p,
                                                    const struct vehicle_inputs *in,
                                                    const gd_real t[VEHICLE_WHEEL_N],
                                                    const struct vehicle_grip *gr, gd_real k,
                                                    gd_real ret_fy_ss_n[VEHICLE_WHEEL_N])
{
	ret_fy_ss_n[VEHICLE_WHEEL_RL] = vehicle_model_curve(p, in, t, gr, k, VEHICLE_WHEEL_RL);
	ret_fy_ss_n[VEHICLE_WHEEL_RR] = vehicle_model_curve(p, in, t, gr, k, VEHICLE_WHEEL_RR);
}

static inline void vehicle_model_tyre_forces(const struct vehicle_params *p, const struct vehicle_inputs *in,
                        gd_real vx, gd_real vy, gd_real r, gd_real mu, gd_real kf, gd_real kr,
                        gd_real ret_fy_ss_n[VEHICLE_WHEEL_N])
{
	gd_real t[VEHICLE_WHEEL_N];
	struct vehicle_grip gr;

	vehicle_model_tan_alpha(p, in, vx, vy, r, t);
	vehicle_model_grips(in, mu, &gr);
	vehicle_model_curves_front(p, in, t, &gr, kf, ret_fy_ss_n);
	vehicle_model_curves_rear(p, in, t, &gr, kr, ret_fy_ss_n);
}

/* Body-frame resultant of the wheel forces fy (lateral, wheel frame) and the
 * inputs' fx: X, Y and the yaw moment about the CG. */
static inline void vehicle_model_body_forces(const struct vehicle_params *p, const struct vehicle_inputs *in,
                               const gd_real fy[VEHICLE_WHEEL_N], gd_real *ret_fx, gd_real *ret_fy,
                               gd_real *ret_mz)
{
	gd_real sd = in->sin_delta, cd = in->cos_delta;
	gd_real fy_f = fy[VEHICLE_WHEEL_FL] + fy[VEHICLE_WHEEL_FR];
	gd_real fy_r = fy[VEHICLE_WHEEL_RL] + fy[VEHICLE_WHEEL_RR];
	gd_real fy_f_y = fy_f * cd;

	/* the longitudinal forces' share was summed once per step */
	*ret_fx = in->fx_body_x_n - fy_f * sd;
	*ret_fy = in->fx_body_y_n + fy_f_y + fy_r;
	*ret_mz = in->fx_body_mz_nm + p->l1_m * fy_f_y - p->l2_m * fy_r +
	          GD_R(0.5) * p->track_m * (fy[VEHICLE_WHEEL_FL] - fy[VEHICLE_WHEEL_FR]) * sd;
}

/* Below this speed the sideslip equation's 1/Vg is held (the caller's
 * low-speed hold keeps the filter well above it). */
#define VEHICLE_MODEL_MIN_VG_MPS GD_R(0.5)

/* The step from the steady-state forces fss at the state's slip (with sin
 * and cos of its beta): the relaxation, exact for fss held over the step;
 * the body sees the force's mean over the step. */
static inline void vehicle_model_step_from(const struct vehicle_params *p,
                                           const struct vehicle_inputs *in, gd_real s, gd_real c,
                                           const gd_real fss[VEHICLE_WHEEL_N], struct vehicle_state *x)
{
	gd_real fmean[VEHICLE_WHEEL_N], fnew[VEHICLE_WHEEL_N];
	gd_real bx, by, mz, beta = x->beta_rad, r = x->yaw_rate_rps, v = x->vg_mps;
	int w;

	{
		gd_real keep = in->relax_keep, mean = in->relax_mean;

		for (w = 0; w < VEHICLE_WHEEL_N; w++) {
			gd_real d = x->fy_n[w] - fss[w];

			fmean[w] = fss[w] + d * mean;
			fnew[w] = fss[w] + d * keep;
		}
	}
	vehicle_model_body_forces(p, in, fmean, &bx, &by, &mz);

	/* Newton in body axes turned into (Vg, beta), docs/model.md eq. (M1)-(M3);
	 * the -r term of beta' takes the step's mean yaw rate (trapezoidal), which
	 * halves the step's error at no cost */
	{
		gd_real r_new = r + in->dt_per_yaw_inertia * mz;

		x->vg_mps = v + in->dt_per_mass * (bx * c + by * s);
		x->beta_rad = beta + in->dt_per_mass * (by * c - bx * s) / vehicle_model_max(v, VEHICLE_MODEL_MIN_VG_MPS) -
		              in->dt_s * GD_R(0.5) * (r + r_new);
		x->yaw_rate_rps = r_new;
		for (w = 0; w < VEHICLE_WHEEL_N; w++)
			x->fy_n[w] = fnew[w];
	}
}

/* sin and cos of the state's beta and the steady-state forces at its slip:
 * what the step needs of the tyre curve. */
static inline void vehicle_model_steady(const struct vehicle_params *p, const struct vehicle_inputs *in,
                                        gd_real mu, gd_real kf, gd_real kr, const struct vehicle_state *x,
                                        gd_real *ret_s, gd_real *ret_c, gd_real ret_fss[VEHICLE_WHEEL_N])
{
	vehicle_model_sincos(x->beta_rad, ret_s, ret_c);
	vehicle_model_tyre_forces(p, in, x->vg_mps * *ret_c, x->vg_mps * *ret_s, x->yaw_rate_rps, mu, kf, kr,
	                          ret_fss);
}

static inline void vehicle_model_step(const struct vehicle_params *p,
                                      const struct vehicle_inputs *in, gd_real mu,
                                      gd_real kf, gd_real kr, struct vehicle_state *x)
{
	gd_real s, c, fss[VEHICLE_WHEEL_N];

	vehicle_model_steady(p, in, mu, kf, kr, x, &s, &c, fss);
	vehicle_model_step_from(p, in, s, c, fss, x);
}

static inline void vehicle_model_measure(const struct vehicle_params *p,
                                         const struct vehicle_inputs *in,
                                         const struct vehicle_state *x, gd_real *ret_vx_mps,
                                         gd_real *ret_ay_mps2)
{
	const gd_real *fy = x->fy_n;
	gd_real s, c;

	(void)p;
	vehicle_model_sincos(x->beta_rad, &s, &c);
	*ret_vx_mps = x->vg_mps * c;
	/* the Y component of body_forces, alone */
	*ret_ay_mps2 = (in->fx_body_y_n + (fy[VEHICLE_WHEEL_FL] + fy[VEHICLE_WHEEL_FR]) * in->cos_delta +
	                (fy[VEHICLE_WHEEL_RL] + fy[VEHICLE_WHEEL_RR])) * in->per_mass;
}

/* The gradient of vehicle_model_measure's ay in the four forces, in which it
 * is linear (the UKF's structured update takes the ay row as affine). */
static inline void vehicle_model_measure_ay_grad(const struct vehicle_params *p,
                                                 const struct vehicle_inputs *in,
                                                 gd_real ret_day_dfy[VEHICLE_WHEEL_N])
{
	(void)p;
	ret_day_dfy[VEHICLE_WHEEL_FL] = in->cos_delta * in->per_mass;
	ret_day_dfy[VEHICLE_WHEEL_FR] = in->cos_delta * in->per_mass;
	ret_day_dfy[VEHICLE_WHEEL_RL] = in->per_mass;
	ret_day_dfy[VEHICLE_WHEEL_RR] = in->per_mass;
}

#endif
