/* The scenario presets (what each one is for: docs/sim.md, "Scenarios"). */
#include "sim_scenario.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#define KMH(v) ((v) / 3.6)
#define CAR_WIDTH_M 1.80 /* the truth car's width; the ISO lanes derive from it */
#define SIM_G 9.80665
#define N_PRESETS 10
#define ORD_DT_S 0.05          /* step of the speed profile's integration */
#define ORD_END_HOLD_S 8.0     /* the end speed held this long, on a straight */
#define ORD_K_MAX_PER_M (1.0 / 30.0)

/* The ordinary-driving pattern (chosen: a mix of country road and town
 * speeds, rates of everyday driving): target speed, rate of change
 * (m/s^2 on a dry road), then held for hold_s. */
static const struct { double v_kmh, rate_mps2, hold_s; } ord_speeds[] = {
	{80.0, 1.2, 10.0}, {100.0, 0.8, 12.0}, {60.0, 1.8, 8.0}, {30.0, 2.2, 6.0},
	{70.0, 1.5, 10.0}, {90.0, 1.0, 8.0}, {50.0, 2.0, 8.0}, {40.0, 1.0, 6.0},
};
/* and its bends: straight before (s), bend duration (s: a quarter clothoid
 * in, half arc, a quarter clothoid out), share of the lateral acceleration
 * budget and direction */
static const struct { double gap_s, bend_s, share; int dir; } ord_bends[] = {
	{3.0, 6.0, 1.0, 1}, {2.5, 5.0, 0.55, -1}, {4.0, 7.0, 0.8, -1}, {2.0, 4.0, 0.4, 1},
	{5.0, 8.0, 0.9, 1}, {3.0, 6.0, 0.65, -1}, {2.0, 5.0, 1.0, 1}, {4.0, 6.0, 0.7, -1},
};
#define N_ORD_SPEEDS ((int)(sizeof(ord_speeds) / sizeof(ord_speeds[0])))
#define N_ORD_BENDS ((int)(sizeof(ord_bends) / sizeof(ord_bends[0])))

static void speed_const(struct sim_speed_profile *sp, double v)
{
	sp->n = 1;
	sp->t_s[0] = 0.0;
	sp->v_mps[0] = v;
}

static void chicane(struct sim_scenario *s, double v_kmh, double mu)
{
	s->path = (struct sim_path){.type = SIM_PATH_ISO3888, .x0_m = 0.0, .car_width_m = CAR_WIDTH_M};
	s->road.mu0 = mu;
	speed_const(&s->speed, KMH(v_kmh));
	s->start_q = -60.0;
	s->duration_s = (60.0 + SIM_ISO_S5_END_M + 40.0) / KMH(v_kmh);
}

static void slalom(struct sim_scenario *s, double v_kmh, double amp_m, double mu)
{
	s->path = (struct sim_path){.type = SIM_PATH_SLALOM, .x0_m = 0.0, .amp_m = amp_m,
				    .wavelength_m = 36.0, .periods = 6, .car_width_m = CAR_WIDTH_M};
	s->road.mu0 = mu;
	speed_const(&s->speed, KMH(v_kmh));
	s->start_q = -40.0;
	s->duration_s = (40.0 + 6 * 36.0 + 40.0) / KMH(v_kmh);
}

static int speed_point(struct sim_speed_profile *sp, double t_s, double v_mps)
{
	if (sp->n >= SIM_SPEED_POINTS_MAX)
		return -ENOSPC;
	sp->t_s[sp->n] = t_s;
	sp->v_mps[sp->n] = v_mps;
	sp->n++;
	return 0;
}

/* Speed profile of ordinary driving: the pattern from v_start, cut so that
 * the ramp to v_end and ORD_END_HOLD_S still fit. */
static void ordinary_speeds(struct sim_speed_profile *sp, double rate_scale, double duration_s, double v_start,
			    double v_end)
{
	sp->n = 0;
	double t = 6.0, v = v_start;
	speed_point(sp, 0.0, v);
	speed_point(sp, t, v);
	for (int i = 0; sp->n + 4 <= SIM_SPEED_POINTS_MAX; i++) {
		double vt = KMH(ord_speeds[i % N_ORD_SPEEDS].v_kmh);
		double rate = ord_speeds[i % N_ORD_SPEEDS].rate_mps2 * rate_scale;
		double t1 = t + fabs(vt - v) / rate, t2 = t1 + ord_speeds[i % N_ORD_SPEEDS].hold_s;
		double t_end = t2 + fabs(v_end - vt) / (1.5 * rate_scale) + ORD_END_HOLD_S;
		if (t_end > duration_s)
			break;
		speed_point(sp, t1, vt);
		speed_point(sp, t2, vt);
		t = t2;
		v = vt;
	}
	double t1 = t + fabs(v_end - v) / (1.5 * rate_scale);
	speed_point(sp, t1, v_end);
	speed_point(sp, fmax(duration_s, t1), v_end);
}

/* Arc length the speed profile covers in its first i steps of ORD_DT_S. */
static double arc_at(const struct sim_speed_profile *sp, int i)
{
	double x = 0.0, a;
	for (int j = 0; j < i; j++)
		x += sim_speed_profile_at(sp, j * ORD_DT_S, &a) * ORD_DT_S;
	return x;
}

int sim_scenario_ordinary(struct sim_scenario *ret, double mu, double duration_s, double v_start_mps,
			  double v_end_mps)
{
	if (!(duration_s >= 20.0 && duration_s <= 600.0) || !(mu > 0.0) || !(v_start_mps > 0.0) ||
	    !(v_end_mps > 0.0))
		return -EINVAL;
	struct sim_scenario s;
	memset(&s, 0, sizeof(s));
	s.name = "ordinary";
	s.summary = "ordinary driving on one road: bends, 30-100 km/h, gentle braking and acceleration, "
		    "|ay| at most 35 % of the grip (dry: mu 1.0)";
	s.road.mu0 = mu;
	s.duration_s = duration_s;
	s.start_q = 0.0;
	/* braking and acceleration as gentle as on a dry road relative to the grip */
	double rate_scale = fmin(1.0, mu / 0.6);
	ordinary_speeds(&s.speed, rate_scale, duration_s, v_start_mps, v_end_mps);

	/* The bends are laid along the arc length the speed profile covers:
	 * each bend's curvature from the highest speed near it, so that
	 * v^2 k stays within the budget however the speed changes there. */
	int n = (int)(duration_s / ORD_DT_S) + 1;
	double a;
	double ay_budget = SIM_ORDINARY_AY_SHARE * mu * SIM_G;
	s.path = (struct sim_path){.type = SIM_PATH_CURVES, .car_width_m = CAR_WIDTH_M};
	double t = 0.0, s_end = 0.0; /* where the laid road ends (arc length) */
	for (int b = 0; s.path.n_seg + 4 <= SIM_PATH_SEGMENTS_MAX; b++) {
		double gap = ord_bends[b % N_ORD_BENDS].gap_s, dur = ord_bends[b % N_ORD_BENDS].bend_s;
		double t0 = t + gap, t1 = t0 + dur;
		if (t1 > duration_s - ORD_END_HOLD_S - 2.0)
			break;
		int i0 = (int)(t0 / ORD_DT_S), i1 = (int)(t1 / ORD_DT_S);
		double vmax = 0.0;
		for (int i = i0 - (int)(1.0 / ORD_DT_S); i <= i1 + (int)(1.0 / ORD_DT_S); i++)
			if (i >= 0 && i < n)
				vmax = fmax(vmax, sim_speed_profile_at(&s.speed, i * ORD_DT_S, &a));
		double k = fmin(ORD_K_MAX_PER_M, ord_bends[b % N_ORD_BENDS].share * ay_budget / (vmax * vmax));
		k *= ord_bends[b % N_ORD_BENDS].dir;
		double s0 = arc_at(&s.speed, i0), s1 = arc_at(&s.speed, i1), len = s1 - s0;
		sim_path_curves_add(&s.path, s0 - s_end, 0.0, 0.0);
		sim_path_curves_add(&s.path, 0.25 * len, 0.0, k);
		sim_path_curves_add(&s.path, 0.5 * len, k, k);
		sim_path_curves_add(&s.path, 0.25 * len, k, 0.0);
		s_end = s1;
		t = t1;
	}
	sim_path_curves_close(&s.path);
	*ret = s;
	return 0;
}

void sim_scenario_set_mu(struct sim_scenario *s, double mu)
{
	if (s->path.type == SIM_PATH_CURVES && strcmp(s->name, "ordinary") == 0) {
		double a;
		double v0 = sim_speed_profile_at(&s->speed, 0.0, &a);
		double v1 = sim_speed_profile_at(&s->speed, s->duration_s, &a);
		sim_scenario_ordinary(s, mu, s->duration_s, v0, v1);
		return;
	}
	s->road.mu0 = mu;
}

static void build(int i, struct sim_scenario *s)
{
	memset(s, 0, sizeof(*s));
	switch (i) {
	case 0:
		s->name = "chicane60";
		s->summary = "ISO 3888-1 double lane change, 60 km/h, dry (mu 1.0): the paper's chicane";
		chicane(s, 60.0, 1.0);
		break;
	case 1:
		s->name = "chicane80";
		s->summary = "ISO 3888-1 double lane change, 80 km/h, dry (mu 1.0)";
		chicane(s, 80.0, 1.0);
		break;
	case 2:
		s->name = "chicane-severe";
		s->summary = "ISO 3888-1 double lane change, 70 km/h, damp (mu 0.8): near the grip limit";
		chicane(s, 70.0, 0.8);
		break;
	case 3:
		s->name = "slalom-wet";
		s->summary = "slalom, cones 18 m apart, +-1.0 m, 45 km/h, wet (mu 0.6)";
		slalom(s, 45.0, 1.0, 0.6);
		break;
	case 4:
		s->name = "sine-snow";
		s->summary = "open-loop sine steer, 60 deg at the wheel, 0.5 Hz, 4 cycles, 40 km/h, snow (mu 0.3)";
		s->path = (struct sim_path){.type = SIM_PATH_STRAIGHT, .car_width_m = CAR_WIDTH_M};
		s->road.mu0 = 0.3;
		speed_const(&s->speed, KMH(40.0));
		s->sine = (struct sim_sine_steer){.enabled = 1, .t0_s = 3.0, .amp_swa_rad = 60.0 * M_PI / 180.0,
						  .freq_hz = 0.5, .cycles = 4};
		s->start_q = 0.0;
		s->duration_s = 15.0;
		break;
	case 5:
		s->name = "mu-step";
		s->summary = "slalom +-0.9 m at 45 km/h, mu 1.0 then 0.5 from the middle of the slalom (by position)";
		slalom(s, 45.0, 0.9, 1.0);
		s->road.n = 1;
		s->road.x_m[0] = 3 * 36.0;
		s->road.mu[0] = 0.5;
		break;
	case 6:
		s->name = "straight-brake";
		s->summary = "straight, 100 km/h, brake at 6 m/s^2 to 30 km/h, accelerate to 80 km/h, brake at 3 m/s^2 (mu 1.0)";
		s->path = (struct sim_path){.type = SIM_PATH_STRAIGHT, .car_width_m = CAR_WIDTH_M};
		s->road.mu0 = 1.0;
		s->speed = (struct sim_speed_profile){
			.n = 6,
			.t_s = {0.0, 3.0, 3.0 + (KMH(100.0) - KMH(30.0)) / 6.0, 9.0, 9.0 + (KMH(80.0) - KMH(30.0)) / 2.0, 17.0},
			.v_mps = {KMH(100.0), KMH(100.0), KMH(30.0), KMH(30.0), KMH(80.0), KMH(80.0)},
		};
		/* and the second braking */
		s->speed.n = 8;
		s->speed.t_s[6] = 17.0 + (KMH(80.0) - KMH(20.0)) / 3.0;
		s->speed.v_mps[6] = KMH(20.0);
		s->speed.t_s[7] = 24.0;
		s->speed.v_mps[7] = KMH(20.0);
		s->start_q = 0.0;
		s->duration_s = 24.0;
		break;
	case 8:
		sim_scenario_ordinary(s, 1.0, 90.0, KMH(50.0), KMH(50.0));
		break;
	case 9:
		s->name = "brake-corner";
		s->summary = "60 m straight, 40 m clothoid into a radius-100 m corner at 70 km/h (3.8 m/s^2), "
			     "brake at 5 m/s^2 to 30 km/h in the corner (mu 1.0)";
		s->path = (struct sim_path){.type = SIM_PATH_CURVES, .car_width_m = CAR_WIDTH_M};
		sim_path_curves_add(&s->path, 40.0, 0.0, 0.01);
		sim_path_curves_add(&s->path, 600.0, 0.01, 0.01);
		sim_path_curves_close(&s->path);
		s->road.mu0 = 1.0;
		s->speed = (struct sim_speed_profile){
			.n = 4,
			.t_s = {0.0, 8.5, 8.5 + (KMH(70.0) - KMH(30.0)) / 5.0, 15.0},
			.v_mps = {KMH(70.0), KMH(70.0), KMH(30.0), KMH(30.0)},
		};
		s->start_q = -60.0;
		s->duration_s = 15.0;
		break;
	default:
		s->name = "circle";
		s->summary = "steady-state circle, radius 60 m, 22 to 81 km/h in 70 s: lateral acceleration rising slowly to ~8.5 m/s^2 (mu 1.0)";
		s->path = (struct sim_path){.type = SIM_PATH_CIRCLE, .radius_m = 60.0, .car_width_m = CAR_WIDTH_M};
		s->road.mu0 = 1.0;
		s->speed = (struct sim_speed_profile){.n = 3, .t_s = {0.0, 5.0, 75.0},
						      .v_mps = {6.0, 6.0, 22.5}};
		s->start_q = 0.0;
		s->duration_s = 75.0;
		break;
	}
}

int sim_scenario_count(void)
{
	return N_PRESETS;
}

void sim_scenario_get(int i, struct sim_scenario *ret)
{
	build(i, ret);
}

int sim_scenario_find(const char *name, struct sim_scenario *ret)
{
	for (int i = 0; i < sim_scenario_count(); i++) {
		struct sim_scenario s;
		build(i, &s);
		if (strcmp(s.name, name) == 0) {
			*ret = s;
			return 0;
		}
	}
	return -ENOENT;
}
