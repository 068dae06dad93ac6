/* Fault injection for the robustness tests: what can go wrong between the
 * ESP and gripd, as command-line specifications. */
#ifndef SIM_FAULT_H
#define SIM_FAULT_H

#include <stddef.h>
#include <stdint.h>

#define SIM_FAULTS_MAX 16

enum sim_fault_kind {
	SIM_FAULT_DROP,    /* drop:P[:ID]            each frame (of ID) lost with probability P */
	SIM_FAULT_STOP,    /* stop:ID:T0:DUR         ID not sent for DUR s from T0 s */
	SIM_FAULT_BADCRC,  /* badcrc:ID:T0:DUR       ID sent with a wrong CRC */
	SIM_FAULT_FREEZE,  /* freeze:ID:T0:DUR       ID's alive counter frozen */
	SIM_FAULT_NA,      /* na:SIGNAL:T0:DUR       SIGNAL sent as its "not available" raw value */
	SIM_FAULT_OOR,     /* oor:SIGNAL:T0:DUR      SIGNAL sent at the top of its raw range */
	SIM_FAULT_BURST,   /* burst:T0:DUR           frames held back and sent back to back at T0+DUR */
	SIM_FAULT_BUSOFF,  /* busoff:T0:DUR          error passive, bus-off, silence, restart (error frames in the log) */
	SIM_FAULT_GLITCH,  /* glitch:SIGNAL:T0[:VALUE] one frame from T0 s on carries SIGNAL at VALUE (its
			    * physical unit), by default a tenth of the raw range off: wrong, in range, good CRC */
	/* a wrong sensor, from T0 s for DUR s (default: to the end), on the physical value before
	 * quantisation, in the DBC's unit; frames keep a good CRC and counter */
	SIM_FAULT_STUCK,   /* stuck:SIGNAL:T0[:DUR]         SIGNAL frozen at its value at T0 */
	SIM_FAULT_OFFSET,  /* offset:SIGNAL:T0:VALUE[:DUR]  VALUE added */
	SIM_FAULT_SCALE,   /* scale:SIGNAL:T0:FACTOR[:DUR]  multiplied by FACTOR */
	SIM_FAULT_FLIP,    /* flip:SIGNAL:T0[:DUR]          sign flipped */
	SIM_FAULT_DRIFT,   /* drift:SIGNAL:T0:RATE[:DUR]    RATE per second since T0 added */
	SIM_FAULT_KIND_MAX,
	SIM_FAULT_INVALID = -1
};

struct sim_fault {
	enum sim_fault_kind kind;
	double prob;        /* drop */
	uint32_t can_id;    /* 0: every message (drop only) */
	int signal;         /* enum sim_sig for na/oor/glitch */
	int has_value;      /* glitch: value given */
	double value;       /* glitch: physical value sent; offset, scale, drift: VALUE, FACTOR, RATE */
	double t0_s, dur_s;
};

struct sim_faults {
	int n;
	struct sim_fault f[SIM_FAULTS_MAX];
};

/* Parse one specification (the syntax above; ids in hex 0x.. or decimal,
 * times in seconds from the start). 0, or -EINVAL with a message in err. */
int sim_fault_parse(const char *spec, struct sim_fault *ret, char *err, size_t err_size);
/* Add a parsed fault: 0 or -ENOSPC. */
int sim_faults_add(struct sim_faults *fs, const struct sim_fault *f);
/* Is t_s inside the fault's window? */
int sim_fault_active(const struct sim_fault *f, double t_s);

/* What a stuck sensor holds (caller storage, one per fault, zeroed at the start). */
struct sim_fault_hold {
	int held;
	double value;
};
/* Is f a wrong-sensor fault (stuck, offset, scale, flip, drift)? */
int sim_fault_is_sensor(const struct sim_fault *f);
/* The value a wrong sensor sends at t_s instead of phys (f active at t_s). */
double sim_fault_sensor_value(const struct sim_fault *f, struct sim_fault_hold *h, double t_s, double phys);

#endif
