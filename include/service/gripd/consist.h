/* The filter's consistency: the NIS of the last updates against its chi-square band (docs/daemon.md,
 * "Consistency monitor"). */
#ifndef GRIPD_CONSIST_H
#define GRIPD_CONSIST_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "gripd/diag.h"

#define CONSIST_WINDOW_MAX 1000 /* updates a window can hold */

/* [Consistency] in gripd.conf(5). */
struct consist_config {
	bool enabled;        /* Enable= */
	int window;          /* Window=: updates averaged, 1..CONSIST_WINDOW_MAX */
	double probability;  /* Probability=: of the chi-square band's upper edge, 0.5..0.999999 */
	double allowance;    /* Allowance=: the upper edge times this is still "consistent" */
	int64_t trip_us;     /* TripTime=: above the band this long: inconsistent */
	int64_t clear_us;    /* ClearTime=: within it this long: consistent again */
};

struct consist_counters {
	uint32_t updates;        /* steps with an update (NIS and its rows) */
	uint32_t above_steps;    /* ... whose window lay above the band */
	uint32_t below_steps;    /* ... below its lower edge (the filter pessimistic: counted only) */
	uint32_t trips;          /* times the filter was found inconsistent */
	uint32_t inconsistent_steps;
	uint32_t bad_nis;        /* NIS not finite or negative, or rows out of range: not used */
};

/* Caller storage; consist_init fills it. */
struct consist {
	struct consist_config cfg;
	double z_hi, z_lo;       /* standard normal quantiles of the two edges */
	double nis[CONSIST_WINDOW_MAX];
	int dof[CONSIST_WINDOW_MAX];
	int head, len;
	double sum_nis;          /* over the window */
	int sum_dof;
	double mean_per_row;     /* the window's NIS per measurement row (last step) */
	double upper_per_row;    /* the band's upper edge per row times the allowance */
	int64_t above_since_us, within_since_us; /* INT64_MIN: not in such a run */
	bool inconsistent;
	struct consist_counters n;
};

void consist_config_defaults(struct consist_config *ret);

/* 0, or -EINVAL with *err (may be NULL) saying "bad value of <key>" for the
 * first bad field's [Consistency] key (no file or position). */
int consist_config_validate(const struct consist_config *c, struct diag *err);

/* 0, or -EINVAL (bad config; *m untouched). */
int consist_init(struct consist *m, const struct consist_config *c);

/* One step at t_us with the update's NIS over dof measurement rows (dof 0:
 * no update, the window unchanged). Returns true while the filter is found
 * inconsistent. */
bool consist_step(struct consist *m, double nis, int dof, int64_t t_us);

/* The p-quantile of chi-square with k degrees of freedom (Wilson-Hilferty), k >= 1.
 * Public for its unit test, which holds it against tabulated quantiles. */
double consist_chi2_quantile(double p, int k);

/* "consistency: updates=.. above=.. ..." into buf (snprintf's return). */
int consist_counters_format(const struct consist *m, char *buf, size_t size);

#endif
