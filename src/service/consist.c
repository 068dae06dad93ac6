/* Consistency monitor: the windowed NIS against its chi-square band, debounced in time. */
#include "gripd/consist.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define DOF_MAX 16 /* more rows than any update has: a bad input */

void consist_config_defaults(struct consist_config *ret)
{
	memset(ret, 0, sizeof(*ret));
	ret->enabled = true;
	/* two seconds at 100 Hz: a window of 50 updates lets a clean run's
	 * hard braking (gripsim's straight-brake) reach 20 per row, one of 200
	 * holds every clean run below 7 while a wrong unit stays above 20
	 * (docs/daemon.md, "Consistency monitor") */
	ret->window = 200;
	/* the 99 % column of notes/estimation.md's table */
	ret->probability = 0.99;
	/* measured: the clean runs' worst window of 200 lies 5 to 6 times above
	 * the 99 % edge (1.14 per row: the real RAV4 6.5, gripsim's hard
	 * braking 5.5); the RAV4 with a yaw rate read in rad/s instead of deg/s
	 * never below 20 once the filter has run 0.3 s, and mostly thousands */
	ret->allowance = 9.0;
	/* the window's mean moves slowly: a short debounce is enough */
	ret->trip_us = 50000;
	ret->clear_us = 500000;
}

int consist_config_validate(const struct consist_config *c, struct diag *err)
{
	const char *bad = NULL;

	if (c->window < 1 || c->window > CONSIST_WINDOW_MAX)
		bad = "Window";
	else if (!(c->probability >= 0.5 && c->probability <= 0.999999))
		bad = "Probability";
	else if (!(c->allowance >= 1.0 && c->allowance <= 1e6))
		bad = "Allowance";
	else if (c->trip_us < 0)
		bad = "TripTime";
	else if (c->clear_us < 0)
		bad = "ClearTime";
	if (!bad)
		return 0;
	diag_set(err, NULL, 0, 0, -EINVAL, "bad value of %s", bad);
	return -EINVAL;
}

/* The standard normal quantile of p in (0, 1), by bisection on erfc (start-up only). */
static double normal_quantile(double p)
{
	double lo = -10.0, hi = 10.0;
	int i;

	for (i = 0; i < 100; i++) {
		double mid = 0.5 * (lo + hi);

		if (0.5 * erfc(-mid / sqrt(2.0)) < p)
			lo = mid;
		else
			hi = mid;
	}
	return 0.5 * (lo + hi);
}

static double wilson_hilferty(double z, int k)
{
	double a = 2.0 / (9.0 * (double)k), b = 1.0 - a + z * sqrt(a);

	return b > 0.0 ? (double)k * b * b * b : 0.0;
}

double consist_chi2_quantile(double p, int k)
{
	return wilson_hilferty(normal_quantile(p), k < 1 ? 1 : k);
}

int consist_init(struct consist *m, const struct consist_config *c)
{
	if (consist_config_validate(c, NULL) < 0)
		return -EINVAL;
	memset(m, 0, sizeof(*m));
	m->cfg = *c;
	m->z_hi = normal_quantile(c->probability);
	m->z_lo = -m->z_hi;
	m->above_since_us = INT64_MIN;
	m->within_since_us = INT64_MIN;
	return 0;
}

bool consist_step(struct consist *m, double nis, int dof, int64_t t_us)
{
	double lo, hi;
	bool above;

	if (!m->cfg.enabled)
		return false;
	if (dof == 0)
		return m->inconsistent;
	if (dof < 0 || dof > DOF_MAX || !(nis >= 0.0) || !isfinite(nis)) {
		m->n.bad_nis++;
		return m->inconsistent;
	}
	m->n.updates++;
	if (m->len == m->cfg.window) {
		m->sum_nis -= m->nis[m->head];
		m->sum_dof -= m->dof[m->head];
		m->len--;
	}
	m->nis[m->head] = nis;
	m->dof[m->head] = dof;
	m->head = (m->head + 1) % m->cfg.window;
	m->len++;
	m->sum_nis += nis;
	m->sum_dof += dof;
	if (m->len == 1 || m->head == 0) {
		/* re-add from scratch once per window: no drift of the running sum */
		int i;

		m->sum_nis = 0.0;
		for (i = 0; i < m->len; i++)
			m->sum_nis += m->nis[i];
	}
	/* sum of the window's NIS ~ chi-square with sum_dof degrees of freedom */
	hi = wilson_hilferty(m->z_hi, m->sum_dof) / (double)m->sum_dof;
	lo = wilson_hilferty(m->z_lo, m->sum_dof) / (double)m->sum_dof;
	m->mean_per_row = m->sum_nis / (double)m->sum_dof;
	m->upper_per_row = hi * m->cfg.allowance;
	above = m->mean_per_row > m->upper_per_row;
	if (m->mean_per_row < lo)
		m->n.below_steps++;
	if (above) {
		m->n.above_steps++;
		m->within_since_us = INT64_MIN;
		if (m->above_since_us == INT64_MIN)
			m->above_since_us = t_us;
		if (!m->inconsistent && t_us - m->above_since_us >= m->cfg.trip_us) {
			m->inconsistent = true;
			m->n.trips++;
		}
	} else {
		m->above_since_us = INT64_MIN;
		if (m->within_since_us == INT64_MIN)
			m->within_since_us = t_us;
		if (m->inconsistent && t_us - m->within_since_us >= m->cfg.clear_us)
			m->inconsistent = false;
	}
	if (m->inconsistent)
		m->n.inconsistent_steps++;
	return m->inconsistent;
}

int consist_counters_format(const struct consist *m, char *buf, size_t size)
{
	return snprintf(buf, size,
			"consistency: updates=%u above=%u below=%u trips=%u inconsistent_steps=%u "
			"bad_nis=%u window_nis_per_row=%.3g limit=%.3g",
			m->n.updates, m->n.above_steps, m->n.below_steps, m->n.trips,
			m->n.inconsistent_steps, m->n.bad_nis, m->mean_per_row, m->upper_per_row);
}
