/* Parsing of fault specifications. */
#include "sim_fault.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim_esp.h"

static const char *const kind_names[SIM_FAULT_KIND_MAX] = {
	"drop", "stop", "badcrc", "freeze", "na", "oor", "burst", "busoff", "glitch",
	"stuck", "offset", "scale", "flip", "drift",
};

#define FIELDS_MAX 5

static int parse_double(const char *s, double *ret)
{
	char *end;
	errno = 0;
	double v = strtod(s, &end);
	if (errno || end == s || *end || !isfinite(v))
		return -EINVAL;
	*ret = v;
	return 0;
}

static int parse_id(const char *s, uint32_t *ret)
{
	char *end;
	errno = 0;
	unsigned long v = strtoul(s, &end, 0);
	if (errno || end == s || *end || v > 0x7FFu)
		return -EINVAL;
	*ret = (uint32_t)v;
	return 0;
}

int sim_fault_parse(const char *spec, struct sim_fault *ret, char *err, size_t err_size)
{
	char buf[128];
	char *field[FIELDS_MAX];
	int n = 0;
	if (strlen(spec) >= sizeof(buf)) {
		snprintf(err, err_size, "fault '%.40s...': too long", spec);
		return -EINVAL;
	}
	strcpy(buf, spec);
	for (char *p = buf; n < FIELDS_MAX;) {
		field[n++] = p;
		p = strchr(p, ':');
		if (!p)
			break;
		*p++ = '\0';
	}
	struct sim_fault f = {.kind = SIM_FAULT_INVALID, .signal = -1};
	for (int k = 0; k < SIM_FAULT_KIND_MAX; k++)
		if (strcmp(field[0], kind_names[k]) == 0)
			f.kind = (enum sim_fault_kind)k;
	if (f.kind == SIM_FAULT_INVALID) {
		snprintf(err, err_size, "fault '%s': unknown kind '%s' (drop, stop, badcrc, freeze, na, oor, burst, busoff, glitch, stuck, offset, scale, flip, drift)",
			 spec, field[0]);
		return -EINVAL;
	}
	const char *usage = NULL;
	int ok = 0;
	switch (f.kind) {
	case SIM_FAULT_DROP:
		usage = "drop:P[:ID]";
		ok = (n == 2 || n == 3) && parse_double(field[1], &f.prob) == 0 && f.prob >= 0.0 && f.prob <= 1.0 &&
		     (n == 2 || parse_id(field[2], &f.can_id) == 0);
		f.dur_s = INFINITY;
		break;
	case SIM_FAULT_STOP:
	case SIM_FAULT_BADCRC:
	case SIM_FAULT_FREEZE:
		usage = f.kind == SIM_FAULT_STOP ? "stop:ID:T0:DUR" : f.kind == SIM_FAULT_BADCRC ? "badcrc:ID:T0:DUR" : "freeze:ID:T0:DUR";
		ok = n == 4 && parse_id(field[1], &f.can_id) == 0 && sim_esp_message_find(f.can_id) >= 0 &&
		     parse_double(field[2], &f.t0_s) == 0 && parse_double(field[3], &f.dur_s) == 0;
		break;
	case SIM_FAULT_NA:
	case SIM_FAULT_OOR:
		usage = f.kind == SIM_FAULT_NA ? "na:SIGNAL:T0:DUR" : "oor:SIGNAL:T0:DUR";
		f.signal = n == 4 ? sim_esp_signal_find(field[1]) : -1;
		ok = n == 4 && f.signal >= 0 && parse_double(field[2], &f.t0_s) == 0 && parse_double(field[3], &f.dur_s) == 0;
		break;
	case SIM_FAULT_GLITCH:
		usage = "glitch:SIGNAL:T0[:VALUE]";
		f.signal = n >= 3 ? sim_esp_signal_find(field[1]) : -1;
		f.has_value = n == 4;
		ok = (n == 3 || n == 4) && f.signal >= 0 && parse_double(field[2], &f.t0_s) == 0 &&
		     (n == 3 || parse_double(field[3], &f.value) == 0);
		f.dur_s = INFINITY;
		break;
	case SIM_FAULT_STUCK:
	case SIM_FAULT_FLIP:
		/* SIGNAL:T0[:DUR] */
		usage = f.kind == SIM_FAULT_STUCK ? "stuck:SIGNAL:T0[:DUR]" : "flip:SIGNAL:T0[:DUR]";
		f.signal = n >= 3 ? sim_esp_signal_find(field[1]) : -1;
		f.dur_s = INFINITY;
		ok = (n == 3 || n == 4) && f.signal >= 0 && parse_double(field[2], &f.t0_s) == 0 &&
		     (n == 3 || parse_double(field[3], &f.dur_s) == 0);
		break;
	case SIM_FAULT_OFFSET:
	case SIM_FAULT_SCALE:
	case SIM_FAULT_DRIFT:
		/* SIGNAL:T0:X[:DUR] */
		usage = f.kind == SIM_FAULT_OFFSET ? "offset:SIGNAL:T0:VALUE[:DUR]" :
			f.kind == SIM_FAULT_SCALE ? "scale:SIGNAL:T0:FACTOR[:DUR]" : "drift:SIGNAL:T0:RATE[:DUR]";
		f.signal = n >= 4 ? sim_esp_signal_find(field[1]) : -1;
		f.dur_s = INFINITY;
		f.has_value = 1;
		ok = (n == 4 || n == 5) && f.signal >= 0 && parse_double(field[2], &f.t0_s) == 0 &&
		     parse_double(field[3], &f.value) == 0 && (n == 4 || parse_double(field[4], &f.dur_s) == 0);
		break;
	default:
		usage = f.kind == SIM_FAULT_BURST ? "burst:T0:DUR" : "busoff:T0:DUR";
		ok = n == 3 && parse_double(field[1], &f.t0_s) == 0 && parse_double(field[2], &f.dur_s) == 0;
		break;
	}
	if (ok && !(f.dur_s > 0.0 && f.t0_s >= 0.0))
		ok = 0;
	if (!ok) {
		snprintf(err, err_size, "fault '%s': expected %s (ID one of 0x0B0 0x0B1 0x0B2, SIGNAL an ESP signal name, times in s, DUR > 0)",
			 spec, usage);
		return -EINVAL;
	}
	*ret = f;
	return 0;
}

int sim_faults_add(struct sim_faults *fs, const struct sim_fault *f)
{
	if (fs->n >= SIM_FAULTS_MAX)
		return -ENOSPC;
	fs->f[fs->n++] = *f;
	return 0;
}

int sim_fault_active(const struct sim_fault *f, double t_s)
{
	return t_s >= f->t0_s && t_s < f->t0_s + f->dur_s;
}

int sim_fault_is_sensor(const struct sim_fault *f)
{
	return f->kind == SIM_FAULT_STUCK || f->kind == SIM_FAULT_OFFSET || f->kind == SIM_FAULT_SCALE ||
	       f->kind == SIM_FAULT_FLIP || f->kind == SIM_FAULT_DRIFT;
}

double sim_fault_sensor_value(const struct sim_fault *f, struct sim_fault_hold *h, double t_s, double phys)
{
	switch (f->kind) {
	case SIM_FAULT_STUCK:
		if (!h->held) {
			h->held = 1;
			h->value = phys;
		}
		return h->value;
	case SIM_FAULT_OFFSET: return phys + f->value;
	case SIM_FAULT_SCALE: return phys * f->value;
	case SIM_FAULT_FLIP: return -phys;
	case SIM_FAULT_DRIFT: return phys + f->value * (t_s - f->t0_s);
	default: return phys;
	}
}
