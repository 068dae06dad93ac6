/* The truth's --params file in gripd.conf's dialect: one table maps each key to its field, unit and range. */
#include "sim_truthfile.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "gripd/config.h"

#define SIM_G 9.80665

/* How a value is written and read. */
enum kind {
	K_PLAIN,    /* field = value, in the unit of the table */
	K_PER_G,    /* value in rad/g (gripd.conf's RollGradient=), field in rad per m/s^2 */
	K_TIMESPAN, /* gripd.conf's time span ("80ms", a bare number is seconds), field in s */
	K_DRIVE,    /* Drive=fwd|rwd|awd, with AWDFrontShare= for awd: field is the front share */
};

struct key {
	const char *section, *name;
	size_t offset;   /* into the struct the table describes */
	enum kind kind;
	double min, max; /* in the file's unit */
	const char *unit;
	const char *old_section, *old_name; /* the same in the old dialect, refused with a pointer here */
};

#define V(f) offsetof(struct sim_vehicle_params, f)
#define TF(f) (offsetof(struct sim_vehicle_params, tyre_front) + offsetof(struct sim_tyre_params, f))
#define TR(f) (offsetof(struct sim_vehicle_params, tyre_rear) + offsetof(struct sim_tyre_params, f))
#define VK(k, f, lo, hi, u, os, on) {"Vehicle", k, V(f), K_PLAIN, lo, hi, u, os, on}

/* [Vehicle]: the keys gripd.conf has too carry its names and units (docs/gripd.conf.md). */
static const struct key keys[] = {
	VK("Mass", mass_kg, 100.0, 10000.0, "kg", "vehicle", "mass_kg"),
	VK("YawInertia", yaw_inertia_kgm2, 100.0, 20000.0, "kg m^2", "vehicle", "yaw_inertia_kgm2"),
	VK("L1", cg_to_front_m, 0.1, 5.0, "m", "vehicle", "cg_to_front_m"),
	VK("L2", cg_to_rear_m, 0.1, 5.0, "m", "vehicle", "cg_to_rear_m"),
	VK("TrackFront", track_front_m, 0.5, 3.0, "m", "vehicle", "track_front_m"),
	VK("TrackRear", track_rear_m, 0.5, 3.0, "m", "vehicle", "track_rear_m"),
	VK("CGHeight", cg_height_m, 0.1, 2.0, "m", "vehicle", "cg_height_m"),
	VK("Width", width_m, 0.5, 3.0, "m", "vehicle", "width_m"),
	VK("FrontOverhang", front_overhang_m, 0.0, 3.0, "m", "vehicle", "front_overhang_m"),
	VK("RearOverhang", rear_overhang_m, 0.0, 3.0, "m", "vehicle", "rear_overhang_m"),
	VK("SteeringRatio", steer_ratio, 5.0, 30.0, "1", "vehicle", "steer_ratio"),
	VK("WheelRadius", wheel_radius_m, 0.1, 1.0, "m", "vehicle", "wheel_radius_m"),
	{"Vehicle", "RollGradient", V(roll_gradient_rad_per_mps2), K_PER_G, 0.0, 0.35, "rad/g (deg/g x pi/180)",
	 "suspension", "roll_gradient_deg_per_g"},
	VK("RollFrequency", roll_freq_hz, 0.2, 10.0, "Hz", "suspension", "roll_freq_hz"),
	VK("RollDamping", roll_damping, 0.05, 3.0, "1", "suspension", "roll_damping"),
	VK("RollFrontShare", roll_front_share, 0.0, 1.0, "1", "suspension", "roll_front_share"),
	{"Vehicle", "PitchGradient", V(pitch_gradient_rad_per_mps2), K_PER_G, 0.0, 0.35, "rad/g (deg/g x pi/180)",
	 "suspension", "pitch_gradient_deg_per_g"},
	VK("PitchFrequency", pitch_freq_hz, 0.2, 10.0, "Hz", "suspension", "pitch_freq_hz"),
	VK("PitchDamping", pitch_damping, 0.05, 3.0, "1", "suspension", "pitch_damping"),
	{"Vehicle", "LoadLag", V(load_lag_s), K_TIMESPAN, 0.001, 1.0, "time span", "suspension", "load_lag_s"},
	VK("DragArea", cda_m2, 0.0, 10.0, "m^2", "resistance", "cda_m2"),
	VK("AirDensity", air_density_kg_m3, 0.5, 2.0, "kg/m^3", "resistance", "air_density_kg_m3"),
	VK("RollingResistance", rolling_resistance, 0.0, 0.1, "1", "resistance", "rolling_resistance"),
	VK("BrakeFrontShare", brake_front_share, 0.0, 1.0, "1", "driveline", "brake_front_share"),
	{"Vehicle", "Drive", V(drive_front_share), K_DRIVE, 0.0, 1.0, "fwd, rwd, or awd with AWDFrontShare=",
	 "driveline", "drive_front_share"},
	VK("GripUseMax", grip_use_max, 0.1, 1.0, "1", "driveline", "grip_use_max"),
#define TYRE(sec, M, os)                                                                                        \
	{sec, "CorneringStiffness", M(c_alpha0_n_per_rad), K_PLAIN, 1000.0, 500000.0, "N/rad at NominalLoad=",  \
	 os, "c_alpha0_n_per_rad"},                                                                             \
	{sec, "NominalLoad", M(fz0_n), K_PLAIN, 100.0, 50000.0, "N", os, "fz0_n"},                              \
	{sec, "StiffnessLoadCoefficient", M(q_cz), K_PLAIN, -1.0, 1.0, "1", os, "q_cz"},                        \
	{sec, "GripLoadCoefficient", M(q_mu), K_PLAIN, -1.0, 1.0, "1", os, "q_mu"},                             \
	{sec, "ShapeFactor", M(c_shape), K_PLAIN, 1.0, 2.0, "1", os, "c_shape"},                                \
	{sec, "CurvatureFactor", M(e_curv), K_PLAIN, -5.0, 0.99, "1", os, "e_curv"},                            \
	{sec, "RelaxationLength", M(relax_len_m), K_PLAIN, 0.01, 5.0, "m", os, "relax_len_m"},                  \
	{sec, "SlipStiffnessPerLoad", M(c_kappa_per_fz), K_PLAIN, 1.0, 100.0, "Fx/Fz per unit slip", os, "c_kappa_per_fz"}
	TYRE("TyreFront", TF, "tyre_front"),
	TYRE("TyreRear", TR, "tyre_rear"),
#undef TYRE
};
#define N_KEYS (sizeof(keys) / sizeof(keys[0]))

/* [Sensors]: optional, each key defaulting to sim_sensor_default_params(),
 * in the units of the sensors' data sheets (gripd.conf has no such section). */
#define S(f) offsetof(struct sim_sensor_params, f)
#define SK(k, f, lo, hi, u, on) {"Sensors", k, S(f), K_PLAIN, lo, hi, u, "sensors", on}
static const struct key sensor_keys[] = {
	SK("YawRateOffset", yaw_bias_degps, -5.0, 5.0, "deg/s", "yaw_rate_offset_degps"),
	SK("YawRateNoise", yaw_noise_degps, 0.0, 5.0, "deg/s", "yaw_rate_noise_degps"),
	SK("AyOffset", ay_bias_mps2, -2.0, 2.0, "m/s^2", "ay_offset_mps2"),
	SK("AyNoise", ay_noise_mps2, 0.0, 2.0, "m/s^2", "ay_noise_mps2"),
	SK("AxOffset", ax_bias_mps2, -2.0, 2.0, "m/s^2", "ax_offset_mps2"),
	SK("AxNoise", ax_noise_mps2, 0.0, 2.0, "m/s^2", "ax_noise_mps2"),
	SK("SteeringWheelAngleOffset", swa_offset_deg, -20.0, 20.0, "deg", "swa_offset_deg"),
	SK("SteeringWheelAngleNoise", swa_noise_deg, 0.0, 10.0, "deg", "swa_noise_deg"),
	SK("SteeringWheelSpeedNoise", swa_speed_noise_degps, 0.0, 100.0, "deg/s", "swa_speed_noise_degps"),
	SK("WheelSpeedNoise", ws_noise_kmh, 0.0, 5.0, "km/h", "wheel_speed_noise_kmh"),
	SK("WheelRadiusErrorFL", ws_scale_err[SIM_FL], -0.1, 0.1, "1", "wheel_radius_error_fl"),
	SK("WheelRadiusErrorFR", ws_scale_err[SIM_FR], -0.1, 0.1, "1", "wheel_radius_error_fr"),
	SK("WheelRadiusErrorRL", ws_scale_err[SIM_RL], -0.1, 0.1, "1", "wheel_radius_error_rl"),
	SK("WheelRadiusErrorRR", ws_scale_err[SIM_RR], -0.1, 0.1, "1", "wheel_radius_error_rr"),
	SK("BrakePressureNoise", brake_noise_bar, 0.0, 10.0, "bar", "brake_noise_bar"),
	SK("BrakeGain", brake_gain_n_per_bar, 1.0, 10000.0, "N/bar", "brake_gain_n_per_bar"),
};
#define N_SENSOR_KEYS (sizeof(sensor_keys) / sizeof(sensor_keys[0]))

#define ENTRIES_MAX 128
#define SECTIONS_MAX 16
_Static_assert(ENTRIES_MAX >= N_KEYS + N_SENSOR_KEYS + 16, "room for every key and a few repeats");

static double *field_at(void *base, const struct key *k)
{
	return (double *)(void *)((char *)base + k->offset);
}

static const struct key *find_old(const char *section, const char *name)
{
	for (size_t i = 0; i < N_KEYS + N_SENSOR_KEYS; i++) {
		const struct key *k = i < N_KEYS ? &keys[i] : &sensor_keys[i - N_KEYS];
		if (strcmp(k->old_section, section) == 0 && (!name || strcmp(k->old_name, name) == 0))
			return k;
	}
	return NULL;
}

static void err_line(struct diag *err, const struct ini *ini, uint16_t file, uint32_t line,
		     const char *fmt, ...) __attribute__((format(printf, 5, 6)));
static void err_line(struct diag *err, const struct ini *ini, uint16_t file, uint32_t line,
		     const char *fmt, ...)
{
	char what[DIAG_MSG_MAX];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(what, sizeof(what), fmt, ap);
	va_end(ap);
	diag_set(err, ini->files[file], line, 0, -EINVAL, "%s", what);
}

/* The dialect before gripd.conf's ("[vehicle] mass_kg = 1500"): refused at
 * its first line, naming the key that replaces it. */
static int refuse_old_dialect(struct ini *ini, struct diag *err)
{
	for (size_t i = 0; i < ini->n_entries; i++) {
		const struct ini_entry *e = &ini->entries[i];
		const struct key *k = find_old(e->section, e->key);
		if (k)
			return ini_entry_error(ini, e, err,
					       "the old --params dialect: write %s= in [%s] (%s; docs/sim.md)",
					       k->name, k->section, k->unit);
		if ((k = find_old(e->section, NULL)))
			return ini_entry_error(ini, e, err,
					       "the old --params dialect: [%s] is now [%s] (docs/sim.md)",
					       e->section, k->section);
	}
	for (const struct ini_section *s = ini_section_next(ini, NULL); s; s = ini_section_next(ini, s)) {
		const struct key *k = find_old(s->name, NULL);
		if (k) {
			err_line(err, ini, s->file, s->line,
				 "section [%s]: the old --params dialect: [%s] is now [%s] (docs/sim.md)", s->name,
				 s->name, k->section);
			return -EINVAL;
		}
	}
	return 0;
}

static int read_drive(struct ini *ini, const struct key *k, double *ret, struct diag *err)
{
	const struct ini_entry *e = ini_get(ini, k->section, k->name);
	if (!e) {
		double unused;
		return ini_get_double(ini, k->section, k->name, 0.0, 1.0, &unused, err); /* the missing-key message */
	}
	double share;
	int awd = 0;
	if (strcasecmp(e->value, "fwd") == 0 || strcasecmp(e->value, "front") == 0)
		share = 1.0;
	else if (strcasecmp(e->value, "rwd") == 0 || strcasecmp(e->value, "rear") == 0)
		share = 0.0;
	else if (strcasecmp(e->value, "awd") == 0 || strcasecmp(e->value, "all") == 0)
		awd = 1;
	else
		return ini_entry_error(ini, e, err, "expected fwd, rwd or awd, got '%s'", e->value);
	const struct ini_entry *a = ini_get(ini, k->section, "AWDFrontShare");
	if (!awd) {
		if (a)
			return ini_entry_error(ini, a, err, "only with Drive=awd (Drive=%s at line %u)", e->value,
					       (unsigned)e->line);
	} else {
		int rc = ini_get_double(ini, k->section, "AWDFrontShare", 0.0, 1.0, &share, err);
		if (rc < 0)
			return rc;
	}
	*ret = share;
	return 0;
}

static int read_key(struct ini *ini, const struct key *k, double *ret, struct diag *err)
{
	double v;
	int rc;
	switch (k->kind) {
	case K_PLAIN:
		return ini_get_double(ini, k->section, k->name, k->min, k->max, ret, err);
	case K_PER_G:
		rc = ini_get_double(ini, k->section, k->name, k->min, k->max, &v, err);
		if (rc == 0)
			*ret = v / SIM_G;
		return rc;
	case K_TIMESPAN: {
		const struct ini_entry *e = ini_get(ini, k->section, k->name);
		int64_t us;
		if (!e)
			return ini_get_double(ini, k->section, k->name, k->min, k->max, &v, err);
		if (config_parse_timespan(e->value, &us) < 0)
			return ini_entry_error(ini, e, err, "expected a time span (80ms, 0.08s), got '%s'",
					       e->value);
		v = (double)us / 1e6;
		if (!(v >= k->min && v <= k->max)) {
			ini_entry_error(ini, e, err, "%s is outside the range %gms..%gms", e->value, k->min * 1e3,
					k->max * 1e3);
			return -ERANGE;
		}
		*ret = v;
		return 0;
	}
	case K_DRIVE:
		return read_drive(ini, k, ret, err);
	}
	return -EINVAL;
}

int sim_truthfile_load(const char *path, struct sim_vehicle_params *ret, struct diag *err)
{
	struct sim_sensor_params s;
	return sim_truthfile_load_all(path, ret, &s, err);
}

int sim_truthfile_load_all(const char *path, struct sim_vehicle_params *ret, struct sim_sensor_params *ret_sensors,
			   struct diag *err)
{
	struct ini_entry entries[ENTRIES_MAX];
	struct ini_section sections[SECTIONS_MAX];
	struct ini ini;
	ini_init(&ini, entries, ENTRIES_MAX, sections, SECTIONS_MAX);
	int rc = ini_parse_file(&ini, path, err);
	if (rc < 0)
		return rc;
	rc = refuse_old_dialect(&ini, err);
	if (rc < 0)
		return rc;
	struct sim_vehicle_params p;
	memset(&p, 0, sizeof(p));
	for (size_t i = 0; i < N_KEYS; i++) {
		rc = read_key(&ini, &keys[i], field_at(&p, &keys[i]), err);
		if (rc < 0)
			return rc;
	}
	struct sim_sensor_params sp;
	sim_sensor_default_params(&sp);
	for (size_t i = 0; i < N_SENSOR_KEYS; i++) {
		rc = read_key(&ini, &sensor_keys[i], field_at(&sp, &sensor_keys[i]), err);
		if (rc < 0 && rc != -ENOENT)
			return rc;
	}
	rc = ini_check_unused(&ini, err);
	if (rc < 0)
		return rc;
	*ret = p;
	*ret_sensors = sp;
	return 0;
}

/* The shortest decimal (10 to 17 digits) of x that reads back as x. */
static void shortest(char *buf, size_t size, double x)
{
	for (int prec = 10; prec <= 17; prec++) {
		snprintf(buf, size, "%.*g", prec, x);
		if (strtod(buf, NULL) == x)
			return;
	}
}

/* A rad/g value whose reading (value / g) is the field itself, where one
 * exists; otherwise the nearest. */
static void per_g(char *buf, size_t size, double field)
{
	double v = field * SIM_G;
	double c = v;
	for (int i = 0; i < 4; i++)
		c = nextafter(c, -INFINITY);
	for (int i = 0; i < 9; i++, c = nextafter(c, INFINITY))
		if (c / SIM_G == field) {
			v = c;
			break;
		}
	shortest(buf, size, v);
}

static int write_key(FILE *out, const struct key *k, const void *base)
{
	const double x = *(const double *)(const void *)((const char *)base + k->offset);
	char buf[40];
	switch (k->kind) {
	case K_PLAIN:
		shortest(buf, sizeof(buf), x);
		break;
	case K_PER_G:
		per_g(buf, sizeof(buf), x);
		break;
	case K_TIMESPAN:
		snprintf(buf, sizeof(buf), "%.0fms", x * 1e3);
		if (fabs(x * 1e3 - round(x * 1e3)) > 1e-9)
			snprintf(buf, sizeof(buf), "%.0fus", x * 1e6);
		break;
	case K_DRIVE:
		if (x == 1.0)
			return fprintf(out, "%s=fwd\n", k->name) < 0 ? -EIO : 0;
		if (x == 0.0)
			return fprintf(out, "%s=rwd\n", k->name) < 0 ? -EIO : 0;
		shortest(buf, sizeof(buf), x);
		return fprintf(out, "%s=awd\nAWDFrontShare=%s\n", k->name, buf) < 0 ? -EIO : 0;
	}
	return fprintf(out, "%s=%s\n", k->name, buf) < 0 ? -EIO : 0;
}

static int write_keys(FILE *out, const struct key *k, size_t n, const void *base, int first)
{
	const char *sec = "";
	for (size_t i = 0; i < n; i++) {
		if (strcmp(sec, k[i].section) != 0) {
			sec = k[i].section;
			if (fprintf(out, "%s[%s]\n", first && i == 0 ? "" : "\n", sec) < 0)
				return -EIO;
		}
		int rc = write_key(out, &k[i], base);
		if (rc < 0)
			return rc;
	}
	return 0;
}

int sim_truthfile_write_all(FILE *out, const struct sim_vehicle_params *p, const struct sim_sensor_params *s)
{
	int rc = write_keys(out, keys, N_KEYS, p, 1);
	return rc < 0 ? rc : write_keys(out, sensor_keys, N_SENSOR_KEYS, s, 0);
}

int sim_truthfile_write(FILE *out, const struct sim_vehicle_params *p)
{
	return write_keys(out, keys, N_KEYS, p, 1);
}
