/* gripd's service layer: decoded CAN frames in (with their time), supervision, filter steps, estimate frames out. */
#ifndef GRIPD_SERVICE_H
#define GRIPD_SERVICE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/canframe.h"
#include "gripd/codec.h"
#include "gripd/config.h"
#include "gripd/consist.h"
#include "gripd/e2e.h"
#include "gripd/sensor.h"
#include "gripd/observer.h"
#include "gripd/plaus.h"
#include "gripd/supervise.h"

struct dbc;
struct dbc_signal;

/*
 * Everything between "a frame arrived at t" and "these frames go out": the
 * daemon does only the I/O. Library code: it never prints, never reads a
 * clock (every call carries its time, in microseconds of any monotonic
 * clock, the log's own in offline mode) and never allocates; struct service
 * is caller storage, filled once by service_init from a loaded
 * configuration and the two parsed DBCs, which must outlive it.
 *
 * A filter step runs when a good frame of the trigger message arrives; dt
 * is the time since the previous step. The step's estimates go out in the
 * configured output messages, each E2E-protected (profile 2, alive counter),
 * with four status bits:
 *   VALID          the estimate can be trusted: no required input (all but
 *                  brake pressure) older than its message timeout, the
 *                  filter running (not lost, settled SettleTime= since its
 *                  last reset, above its minimum speed, the step not
 *                  refused, every value finite), no plausibility check
 *                  tripped and the filter consistent. Never set on a held
 *                  or stale estimate.
 *   MU_OBSERVABLE  the observer says the tyre forces carried information on mu.
 *   INPUT_DEGRADED some input (required or optional) is not fresh, or a
 *                  message was rejected or timed out within its recovery
 *                  window, or the observer dropped an input field.
 *   FILTER_RESET   the filter was (re)initialised in this step.
 *   MU_GATED       this step's innovation lay outside the observer's chi-square
 *                  gate and was not applied to mu (nor to the stiffness).
 *   LEARNING       the observer learned the cornering stiffness in this step.
 *   IMPL_*, OUT_OF_BOUNDS  a plausibility check across the inputs, or of the
 *                  estimate's bounds, has tripped (struct plaus); VALID clear.
 *   INCONSISTENT   the windowed NIS lies above its chi-square band (struct
 *                  consist); VALID clear.
 * Held frames (lost inputs, heartbeats) carry neither of the last two, nor
 * the plausibility and consistency bits (nothing was judged).
 * When a required input times out the filter stops stepping (its inputs
 * would be stale) and frames go out with VALID clear. When every required
 * input is fresh again (RecoveryFrames good frames each) the filter is reset,
 * the step's frames carry FILTER_RESET, and VALID returns SettleTime later.
 * When the trigger message itself stops, service_on_timer sends the last
 * estimate with VALID clear and INPUT_DEGRADED set, once per trigger cycle,
 * so a consumer sees "gripd alive, estimate unusable".
 */

#define SERVICE_OUT_MAX CONFIG_OUT_MAX   /* frames one call can produce */
#define SERVICE_MSG_MAX CONFIG_MSG_MAX   /* supervised input messages */
#define SERVICE_WATCH_EXTENDED 0x80000000u /* in watch_ids: CAN_EFF_FLAG, an extended id */

/* Status bits (service_out.status, and the status signals of every frame). */
enum service_status {
	SERVICE_STATUS_VALID = 1u << 0,
	SERVICE_STATUS_MU_OBSERVABLE = 1u << 1,
	SERVICE_STATUS_INPUT_DEGRADED = 1u << 2,
	SERVICE_STATUS_FILTER_RESET = 1u << 3,
	SERVICE_STATUS_MU_GATED = 1u << 4,   /* an outlying innovation left mu alone */
	SERVICE_STATUS_LEARNING = 1u << 5,   /* the cornering stiffness was learned this step */
	/* a plausibility check failed (docs/daemon.md, "Plausibility"); VALID is clear */
	SERVICE_STATUS_IMPL_YAW_WHEELS = 1u << 6, /* yaw rate against the rear wheels' speeds */
	SERVICE_STATUS_IMPL_YAW_AY = 1u << 7,     /* yaw rate against ay / v */
	SERVICE_STATUS_IMPL_WHEELS = 1u << 8,     /* a wheel speed against the others */
	SERVICE_STATUS_IMPL_STEER = 1u << 9,      /* steering's sign against the yaw rate's */
	SERVICE_STATUS_OUT_OF_BOUNDS = 1u << 10,  /* beta or Vg outside physical bounds */
	/* the windowed NIS above its chi-square band too long ("Consistency
	 * monitor"); VALID is clear */
	SERVICE_STATUS_INCONSISTENT = 1u << 11,
};
#define SERVICE_STATUS_BITS 12 /* the bits above: 0..11 */

/* Cumulative counters of the service itself (the per-message and
 * per-input ones are in service.msgs[i].sup.n and service.channels[j].n). */
struct service_counters {
	uint32_t frames;            /* service_on_frame calls */
	uint32_t unknown_id;        /* id not supervised (the CAN filter should prevent it) */
	uint32_t error_frames;      /* CAN error frames (not data) */
	uint32_t bus_off;           /* error frames reporting bus-off: filter restarted */
	uint32_t steps;             /* observer steps run */
	uint32_t steps_refused;     /* observer refused the step (dt, steering) */
	uint32_t steps_skipped;     /* trigger arrived while a required input was lost */
	uint32_t filter_resets;     /* resets by the service (start, recovery, gap) */
	uint32_t time_backwards;    /* trigger time not after the previous step */
	uint32_t clock_backwards;   /* time went back beyond clock_slack_us: supervision restarted */
	uint32_t frames_out;        /* estimate frames produced */
	uint32_t frames_out_valid;  /* ... with VALID set */
	uint32_t heartbeats;        /* invalid frames sent by the timer (trigger lost) */
	uint32_t encode_saturated;  /* values clamped to their field's range */
	uint32_t encode_failed;     /* codec refused a value (non-finite): field left 0 */
};

/* The frames to send for one call. */
struct service_out {
	int n;                                    /* frames[0..n) */
	struct canframe frames[SERVICE_OUT_MAX];  /* time_us: the t_us of the call */
	uint32_t status;                          /* SERVICE_STATUS_* they carry */
	bool stepped;                             /* an observer step ran in this call */
	struct observer_output est;               /* what they carry (valid when n > 0) */
	struct observer_learned learned;          /* the learned sensor zeros they carry */
	/* per frame: bit e set when estimate e of frames[i] (outputs[i]) was
	 * clamped to its field for the first time since service_init */
	uint64_t first_saturated[SERVICE_OUT_MAX];
};
_Static_assert(CONFIG_EST_X_MAX <= 64, "first_saturated holds a bit per estimate");
_Static_assert(CONFIG_EST_X_MAX <= UINT8_MAX, "service_output.carried holds estimate indices");

/* What service_on_frame did with one frame. */
struct service_frame_result {
	int msg;                        /* index in service.msgs, or -1: an error frame, or an
					 * id no supervised message has (counted in unknown_id) */
	bool bus_off;                   /* an error frame reporting bus-off: every message
					 * recovers anew and the filter restarts */
	enum supervise_verdict verdict; /* the message's supervision; SUPERVISE_INVALID when
					 * msg is -1 */
	int n_channels;                 /* service.msgs[msg].n_channels; 0 when msg is -1 */
	/* channel[k]: the verdict on the value of service.msgs[msg].channels[k];
	 * SENSOR_INVALID when it was not sampled (the frame was rejected) */
	enum sensor_verdict channel[CONFIG_SENSOR_X_MAX];
};

/* One supervised input message. */
struct service_msg {
	char name[CONFIG_NAME_MAX];
	struct supervise_msg sup;
	int channels[CONFIG_SENSOR_X_MAX];            /* indices into service.channels */
	int n_channels;
	bool trigger;
};

/* One estimate message. */
struct service_output {
	char name[CONFIG_NAME_MAX];
	uint32_t id;
	bool fd;
	bool extended;
	uint8_t length;
	enum e2e_profile e2e;
	uint8_t data_id;
	uint8_t counter;                          /* alive counter of the next frame, 0..15 */
	const struct dbc_signal *sig[CONFIG_EST_X_MAX]; /* NULL: not carried */
	int n_carried;
	uint8_t carried[CONFIG_EST_X_MAX];         /* the estimates with a signal, in order */
	struct codec_field field[CONFIG_EST_X_MAX];   /* field[c]: where sig[carried[c]] goes */
	bool word;                                /* every field has codec_field.word: the
						   * frame is encoded as one word */
	int n_values;                             /* carried[0..n_values): estimates; the
						   * rest status bits */
	bool status_or;                           /* word, and the status fields OR'ed in as
						   * encoded at start-up (service.c) */
	/* status_or: the status fields' word bits for status bits 0..5 and
	 * 6..11, indexed by those six bits of service_out.status */
	uint64_t status_word[2][1u << (SERVICE_STATUS_BITS / 2)];
	struct e2e_p2_config p2;                  /* e2e == E2E_PROFILE_2: its configuration */
	double si_scale[CONFIG_EST_X_MAX];        /* SI = physical * si_scale + si_offset */
	double si_offset[CONFIG_EST_X_MAX];
	uint32_t saturated[CONFIG_EST_X_MAX];     /* values clamped to each signal's field */
};

struct service {
	const struct dbc *out_dbc;                /* outlives the service */
	int n_msgs;
	struct service_msg msgs[SERVICE_MSG_MAX];
	int msg_of_channel[CONFIG_SENSOR_X_MAX];      /* -1: not mapped */
	struct sensor_channel channels[CONFIG_SENSOR_X_MAX];
	int trigger;                              /* index into msgs */
	int n_outputs;
	struct service_output outputs[SERVICE_OUT_MAX];

	/* The ids the daemon's CAN_RAW filter must pass (SERVICE_WATCH_EXTENDED
	 * set for an extended id), one per supervised message. */
	int n_watch;
	uint32_t watch_ids[SERVICE_MSG_MAX];

	struct observer obs;
	struct plaus plaus;                       /* cross-signal plausibility */
	struct consist consist;                   /* the filter's consistency (NIS) */
	int64_t settle_us, max_step_us, heartbeat_us;
	bool started;                             /* a step ran since the last reset */
	bool ever_stepped;                        /* a step ran since init */
	bool lost;                                /* a required input is lost: not stepping */
	bool reset_pending;                       /* next step's frames carry FILTER_RESET */
	int64_t last_step_us;
	int64_t reset_us;                         /* when the filter was last reset */
	int64_t next_heartbeat_us;                /* INT64_MAX: trigger alive */
	int64_t now_us;                           /* latest time of any call (INT64_MIN: none yet) */
	int64_t clock_slack_us;                   /* how far time may go back unnoticed: the shortest timeout */
	struct observer_output last;              /* last estimate */
	struct service_counters n;
};

/* Resolve every table: messages, signals, units, E2E, timeouts (from
 * GenMsgCycleTime when not configured), the observer. Returns 0, or a
 * negative errno with *err naming the config file, line and key (a message
 * or signal the DBC does not have, a timeout that cannot be derived, a unit
 * that cannot be converted, an estimate signal whose field cannot carry what
 * the configured filter can give it (mu up to MuMax=, the stiffness scales
 * between StiffnessScaleMin= and StiffnessScaleMax=, each force up to the
 * filter's bound from [Vehicle], ...), bad vehicle parameters), or -EBADMSG
 * with *err at the DBC's file, line and column (a message or signal in use
 * with a flaw the parser recorded, dbcuse.h); *s is then unusable.
 * in_dbc and out_dbc (and nothing else) must outlive *s: c may go. */
int service_init(struct service *s, const struct gripd_config *c, const struct dbc *in_dbc,
		 const struct dbc *out_dbc, struct diag *err);

/* A frame received at t_us (f->time_us is not used). Fills *ret (ret->n may
 * be 0) and, unless ret_frame is NULL, *ret_frame with what became of f;
 * returns ret->n. Bad frames are counted, never an error. */
int service_on_frame(struct service *s, const struct canframe *f, int64_t t_us,
		     struct service_out *ret, struct service_frame_result *ret_frame);

/* Timeouts at t_us (the daemon calls it at service_next_deadline from a
 * timerfd; calling it more often is harmless). Fills *ret (heartbeat
 * frames while the trigger is lost) and returns ret->n. */
int service_on_timer(struct service *s, int64_t t_us, struct service_out *ret);

/* When service_on_timer must run next (INT64_MAX: nothing pending); never
 * before the latest time the service was given, so that a caller running
 * the timer at each deadline always makes progress.
 *
 * Time going back: a supervised message's frame dated more than
 * clock_slack_us (the shortest message timeout) before the latest call is a
 * new clock (a log that jumps back, a receive stamp from before a suspend):
 * nothing received so far can be dated on it, so every message must recover
 * anew and the filter restarts, as after a bus-off; counted in
 * clock_backwards. Less than that is arrival jitter and changes nothing. */
int64_t service_next_deadline(const struct service *s);

const struct service_counters *service_counters(const struct service *s);

/* Every counter, one line per message and input ("ESP_02: frames=.. crc=..")
 * and, when any value was clamped to its field, one line naming each such
 * signal ("saturated: GRIPD_SS_MU=35091 ..."),
 * into buf, for SIGUSR1 and exit. Returns the length written (truncated
 * output is NUL-terminated) or -ENOSPC if size is 0. */
int service_format_counters(const struct service *s, char *buf, size_t size);

/* What the observer has learned of the car so far (for the state file). */
void service_learned_get(const struct service *s, struct observer_learned *ret_l);

/* Starts the observer from what a previous run learned (a state file).
 * Returns 0, or -ERANGE (nothing changed) when the observer refuses it (a
 * value outside this configuration's bounds); *ret_param, if not NULL, is
 * then the first parameter refused on its own, or -1 when only their
 * combination is. */
int service_learned_set(struct service *s, const struct observer_learned *l, int *ret_param);

#endif
