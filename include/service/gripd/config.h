/* gripd's configuration file (gripd.conf(5)): interfaces, DBC files, signal mapping, supervision, vehicle, tuning. */
#ifndef GRIPD_CONFIG_H
#define GRIPD_CONFIG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/consist.h"
#include "gripd/e2e.h"
#include "gripd/ini.h"
#include "gripd/observer.h"
#include "gripd/plaus.h"

/*
 * The file is read once at start-up (config_load) into a struct gripd_config
 * of fixed size; nothing here is used at run time except the plain data it
 * leaves behind. Every key is documented in docs/gripd.conf.md. Errors name
 * file, line and key in a struct diag (formatted, "gripd.conf:12: key 'Unit'
 * in [YawRate]: ..."); unknown sections and keys are errors.
 *
 * Units of the estimator inputs after conversion (ISO 8855 axes: x forward,
 * y left, z up; angles and rates positive counter-clockwise seen from above):
 *   steering-wheel angle rad, wheel speeds m/s, yaw rate rad/s, ax and ay
 *   m/s^2, brake pressure Pa.
 */

#define CONFIG_PATH_MAX 512   /* a file name, including the NUL */
#define CONFIG_IFNAME_MAX 16  /* a network interface name (IFNAMSIZ) */
#define CONFIG_NAME_MAX 64    /* a DBC message or signal name, including the NUL */
#define CONFIG_MSG_MAX 8      /* supervised input messages */
#define CONFIG_OUT_MAX 8      /* output (estimate) messages */
#define CONFIG_NA_MAX 4       /* "not available" raw values per signal */
#define CONFIG_DATA_ID_MAX 16 /* profile-2 data-ID table, one per counter value */

/* The estimator inputs a DBC signal can be mapped to; each has a section of
 * the same name in the file ([SteeringWheelAngle], [WheelSpeedFL], ...). */
enum config_sensor {
	CONFIG_SENSOR_STEERING_WHEEL_ANGLE, /* rad, positive to the left */
	CONFIG_SENSOR_WHEEL_SPEED_FL,       /* m/s */
	CONFIG_SENSOR_WHEEL_SPEED_FR,       /* m/s */
	CONFIG_SENSOR_WHEEL_SPEED_RL,       /* m/s */
	CONFIG_SENSOR_WHEEL_SPEED_RR,       /* m/s */
	CONFIG_SENSOR_YAW_RATE,             /* rad/s, positive counter-clockwise */
	CONFIG_SENSOR_AX,                   /* m/s^2, positive forward */
	CONFIG_SENSOR_AY,                   /* m/s^2, positive to the left */
	CONFIG_SENSOR_BRAKE_PRESSURE,       /* Pa, master-cylinder pressure; optional */
	CONFIG_SENSOR_X_MAX,
	CONFIG_SENSOR_INVALID = -1
};

/* What kind of quantity an input (or an output estimate) is: decides which
 * unit names are accepted for it. */
enum config_quantity {
	CONFIG_Q_ANGLE,     /* SI: rad */
	CONFIG_Q_RATE,      /* SI: rad/s */
	CONFIG_Q_SPEED,     /* SI: m/s */
	CONFIG_Q_ACCEL,     /* SI: m/s^2 */
	CONFIG_Q_PRESSURE,  /* SI: Pa */
	CONFIG_Q_FORCE,     /* SI: N */
	CONFIG_Q_NONE,      /* dimensionless */
	CONFIG_Q_X_MAX,
	CONFIG_Q_INVALID = -1
};

/* Where a setting came from, for errors found after loading (a signal the
 * DBC does not have): the line of the key, or of the section header. */
struct config_where {
	uint32_t line;                /* 0: compiled-in default */
	char key[INI_NAME_MAX];       /* "" for a section header */
	char section[INI_NAME_MAX];
};

/* One supervised input message: [Message <name>]. */
struct config_message {
	char name[CONFIG_NAME_MAX];   /* as in the input DBC */
	struct config_where where;    /* its section header */
	enum e2e_profile e2e;         /* E2E= (e2e.h), default none */
	uint16_t data_id;             /* DataID=: profile 1 and 5 (16 bit), profile 2 (8 bit) */
	uint8_t data_ids[CONFIG_DATA_ID_MAX]; /* profile 2: per counter value */
	uint8_t p1_id_mode;           /* DataIDMode=: profile 1, enum e2e_p1_id_mode, default both */
	uint16_t crc_offset_bits;     /* CRCOffset=: profiles 1 and 5, default 0 */
	uint16_t counter_offset_bits; /* CounterOffset=: profile 1, default 8 */
	uint16_t id_nibble_offset_bits; /* DataIDNibbleOffset=: profile 1 nibble mode, default 12 */
	bool counter_check;           /* Counter=, default yes when the profile has a counter */
	uint8_t max_counter_delta;    /* MaxCounterDelta=, default 2: a jump of 1..this is accepted */
	int64_t timeout_us;           /* Timeout=; 0 = TimeoutCycles x GenMsgCycleTime */
	uint32_t recovery_frames;     /* RecoveryFrames=; 0 = [Supervision] default */
};

#define CONFIG_UNIT_MAX 16 /* Unit= value's bytes with the NUL (the longest name is "m/s^2") */

/* One estimator input: [SteeringWheelAngle], [WheelSpeedFL], ... */
struct config_channel {
	bool mapped;                     /* the section exists */
	struct config_where where;       /* its section header */
	char message[CONFIG_NAME_MAX];   /* Message= */
	char signal[CONFIG_NAME_MAX];    /* Signal= (the value, or the magnitude) */
	char add_signal[CONFIG_NAME_MAX];/* AddSignal=: added in physical units (Toyota STEER_FRACTION) */
	char sign_signal[CONFIG_NAME_MAX]; /* SignSignal=: sign bit of a sign-magnitude pair */
	uint8_t sign_negative;           /* SignNegative=: its raw value meaning negative, default 1 */
	char qualifier[CONFIG_NAME_MAX]; /* Qualifier=: a quality bit/field of the same message */
	uint64_t qualifier_bad;          /* QualifierBad=: raw value marking the value unusable, default 1 */
	double scale, offset;            /* input = (physical * scale + offset), then * -1 if invert;
					  * from Unit= or Scale=/Offset= here, from the DBC's unit at
					  * service_init when neither is given (units_check_inputs) */
	char unit[CONFIG_UNIT_MAX];      /* Unit= as written, "" if absent */
	bool scale_set;                  /* Scale= or Offset= given */
	struct config_where unit_where;  /* where Unit= (or Scale=/Offset=) is */
	bool invert;                     /* Invert=: the DBC's sign convention differs from ISO 8855 */
	int n_na;                        /* NotAvailable=: raw values of Signal= that mean "no value" */
	int64_t na_raw[CONFIG_NA_MAX];
	double min, max;                 /* Min=, Max=: plausible range, in the input's unit */
	/* where the name keys are, for errors found against the DBC */
	struct config_where message_where, signal_where, add_where, sign_where, qualifier_where;
};

/* The estimates an output message may carry ([Output <name>] keys). */
enum config_estimate {
	CONFIG_EST_BETA,           /* Beta=: sideslip angle, rad */
	CONFIG_EST_BETA_SD,        /* BetaSD= */
	CONFIG_EST_MU,             /* Mu=: friction coefficient, 1 */
	CONFIG_EST_MU_SD,          /* MuSD= */
	CONFIG_EST_NIS,            /* NIS=: normalised innovation squared, 1 */
	CONFIG_EST_FY_FL,          /* Fy11=: lateral force front left, N */
	CONFIG_EST_FY_FR,          /* Fy12= */
	CONFIG_EST_FY_RL,          /* Fy21= */
	CONFIG_EST_FY_RR,          /* Fy22= */
	CONFIG_EST_FY_SD_FL,       /* FySD11= */
	CONFIG_EST_FY_SD_FR,       /* FySD12= */
	CONFIG_EST_FY_SD_RL,       /* FySD21= */
	CONFIG_EST_FY_SD_RR,       /* FySD22= */
	CONFIG_EST_VG,             /* Vg=: speed over ground, m/s */
	CONFIG_EST_YAW_RATE,       /* YawRate=: filtered yaw rate, rad/s */
	/* honest mu and what was learned of the car (docs/model.md) */
	CONFIG_EST_MU_USED,        /* MuUsed=: friction in use, horizontal acceleration / g, 1 */
	CONFIG_EST_C_FRONT,        /* StiffnessFront=: front cornering-stiffness scale, 1 */
	CONFIG_EST_C_FRONT_SD,     /* StiffnessFrontSD= */
	CONFIG_EST_C_REAR,         /* StiffnessRear=: rear cornering-stiffness scale, 1 */
	CONFIG_EST_C_REAR_SD,      /* StiffnessRearSD= */
	CONFIG_EST_YAW_RATE_ZERO,  /* YawRateZero=: learned yaw-rate zero, rad/s */
	CONFIG_EST_STEER_ZERO,     /* SteerZero=: learned steering-wheel zero, rad */
	CONFIG_EST_AY_ZERO,        /* AyZero=: learned ay zero, m/s^2 */
	CONFIG_EST_AY_GAIN,        /* AyGain=: learned sensor ay / body ay, 1 */
	/* status bits: from here on every estimate is a 1-bit signal */
	CONFIG_EST_VALID,          /* Valid=: status bit */
	CONFIG_EST_MU_OBSERVABLE,  /* MuObservable=: status bit */
	CONFIG_EST_INPUT_DEGRADED, /* InputDegraded=: status bit */
	CONFIG_EST_FILTER_RESET,   /* FilterReset=: status bit */
	CONFIG_EST_MU_GATED,       /* MuGated=: status bit */
	CONFIG_EST_LEARNING,       /* Learning=: status bit */
	/* plausibility and consistency (docs/daemon.md) */
	CONFIG_EST_IMPL_YAW_WHEELS, /* ImplausibleYawWheels=: status bit */
	CONFIG_EST_IMPL_YAW_AY,    /* ImplausibleYawAy=: status bit */
	CONFIG_EST_IMPL_WHEELS,    /* ImplausibleWheels=: status bit */
	CONFIG_EST_IMPL_STEER,     /* ImplausibleSteer=: status bit */
	CONFIG_EST_OUT_OF_BOUNDS,  /* OutOfBounds=: status bit */
	CONFIG_EST_INCONSISTENT,   /* ModelInconsistent=: status bit */
	CONFIG_EST_X_MAX,
	CONFIG_EST_INVALID = -1
};

/* One estimate message: [Output <name>]. */
struct config_output {
	char name[CONFIG_NAME_MAX];        /* as in the output DBC */
	struct config_where where;
	enum e2e_profile e2e;              /* E2E=: none or profile2 (default) */
	uint8_t data_id;                   /* DataID=, default the low byte of the CAN id */
	bool data_id_set;
	char signal[CONFIG_EST_X_MAX][CONFIG_NAME_MAX]; /* "" = not carried */
	struct config_where signal_where[CONFIG_EST_X_MAX];
};

struct gripd_config {
	char path[CONFIG_PATH_MAX];              /* the file read */
	char if_input[CONFIG_IFNAME_MAX];        /* [Interface] Input= */
	char if_output[CONFIG_IFNAME_MAX];       /* [Interface] Output=, default Input= */
	char dbc_input[CONFIG_PATH_MAX];         /* [DBC] Input=, resolved against the file's folder */
	char dbc_output[CONFIG_PATH_MAX];        /* [DBC] Output= */
	struct config_where dbc_input_where, dbc_output_where;
	/* [DBC] UnsafeSkipUnitCheck=yes: input units are not checked against the
	 * DBC's (a test of what wrong units do; never for a car) */
	bool unit_check_skipped;
	struct config_where unit_check_where;

	char trigger[CONFIG_NAME_MAX];           /* [Estimator] Trigger=: message that steps the filter */
	struct config_where trigger_where;

	/* [Supervision] */
	uint32_t timeout_cycles;                 /* TimeoutCycles=, default 4 */
	uint32_t recovery_frames;                /* RecoveryFrames=, default 3 */
	int64_t settle_us;                       /* SettleTime=, default 200 ms */
	int64_t max_step_us;                     /* MaxStepGap=: larger dt resets the filter; 0 = trigger timeout */

	int n_messages;
	struct config_message messages[CONFIG_MSG_MAX];
	struct config_channel channels[CONFIG_SENSOR_X_MAX];
	int n_outputs;
	struct config_output outputs[CONFIG_OUT_MAX];

	struct vehicle_params vehicle;           /* [Vehicle], defaults vehicle_params_default */
	struct observer_tuning tuning;           /* [Tuning], defaults observer_tuning_default */
	struct plaus_config plaus;               /* [Plausibility], defaults plaus_config_defaults */
	struct consist_config consist;           /* [Consistency], defaults consist_config_defaults */
	/* [State]: the file of what was learned of the car (the daemon's) */
	char state_file[CONFIG_PATH_MAX];        /* File=: an absolute path; "" none given */
	bool state_file_set;                     /* File= given (empty: no state file at all) */
	struct config_where state_file_where;
	int64_t state_save_interval_us;          /* SaveInterval=, default 10 min; 0: only at stop */
	/* where the bounds the estimate signals must cover were set ([Tuning];
	 * line 0: the default), for service_init's range check */
	struct config_where mu_where[2];         /* MuMin=, MuMax= */
	struct config_where c_scale_where[2];    /* StiffnessScaleMin=, StiffnessScaleMax= */
};

/* Replace what the file says, for the daemon's command line and for tests
 * that run from a clone (NULL fields: keep the file's value). */
struct config_override {
	const char *if_input;
	const char *if_output;
	const char *dbc_input;   /* used as given, not resolved against the file */
	const char *dbc_output;
};

#define CONFIG_STATE_SAVE_INTERVAL_US (600LL * 1000000) /* [State] SaveInterval= default */
#define CONFIG_FINGERPRINT_MAX 17 /* 16 hex digits and the NUL */

/* The car's fingerprint for its state file: a hash (FNV-1a, 64 bit) of what
 * gives the learned values their meaning — every [Vehicle] parameter, the
 * conversion of the inputs whose zeros and gains are learned (message,
 * signal, scale, offset, sign) and EstimateAyGain=. A state file written
 * under another fingerprint is another car's, or this car's before one of
 * those changed, and is refused. Neither noise tuning nor the learning
 * bounds are in it: values outside the bounds are refused on their own. The
 * same in the float and the double build. */
void config_fingerprint(const struct gripd_config *c, char ret[CONFIG_FINGERPRINT_MAX]);

/* Every field at its default (no interfaces, no DBCs, nothing mapped).
 * Public for a program that builds its configuration in code (the tests do). */
void config_defaults(struct gripd_config *ret);

/* Read path into *ret. Returns 0, or a negative errno with *err filled:
 * -EINVAL a bad or unknown key or section, a missing required key,
 * -ENOSPC too many messages or outputs, -ENOMEM, or open/read errors.
 * *ret is left untouched on failure. ov may be NULL. */
int config_load(struct gripd_config *ret, const char *path, const struct config_override *ov,
		struct diag *err);

/* The same from a buffer: name is used in messages, relative DBC paths are
 * resolved against dir (NULL: the current folder). Public for a caller
 * without a file: the fuzzer, the tests. */
int config_load_buffer(struct gripd_config *ret, const char *name, const char *dir,
		       const char *buf, size_t len, const struct config_override *ov,
		       struct diag *err);

/* Unit name -> SI conversion for a quantity: si = value * *ret_scale + *ret_offset.
 * Returns 0 or -EINVAL (unknown unit, or a unit of another quantity). Names:
 * deg rad (angle); deg/s rad/s (rate); km/h m/s mph (speed); g m/s^2
 * (accel); bar kPa MPa Pa (pressure); N kN (force); "" or 1 (none). */
int config_unit(enum config_quantity q, const char *unit, double *ret_scale, double *ret_offset);

/* The quantity of each input, and of each estimate. */
enum config_quantity config_sensor_quantity(enum config_sensor in);
enum config_quantity config_estimate_quantity(enum config_estimate e);

/* Section name of an input ("YawRate"), key name of an estimate ("Beta"). */
const char *config_sensor_name(enum config_sensor in);
const char *config_estimate_name(enum config_estimate e);

/* systemd time span: "100ms", "0.5s", "2 min", "250us"; a bare number is
 * seconds. Returns 0 or -EINVAL / -ERANGE (negative, or over an hour). */
int config_parse_timespan(const char *s, int64_t *ret_us);

/* The message's section, by DBC name; NULL if the file did not list it.
 * Public: the loader's files share it and its test reads a loaded file with it. */
const struct config_message *config_find_message(const struct gripd_config *c, const char *name);

/* Fill *err with the file, w's line and "key 'k' in [s]: <what>" (formatted:
 * "file:line: key 'k' in [s]: <what>") for a setting found bad after loading
 * (service_init uses it). Returns -EINVAL. */
int config_error_at(const struct gripd_config *c, const struct config_where *w,
		    struct diag *err, const char *fmt, ...) __attribute__((format(printf, 4, 5)));

#endif
