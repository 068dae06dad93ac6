/* The DBC messages and signals a configuration uses, checked beyond their names at start-up. */
#ifndef GRIPD_DBCUSE_H
#define GRIPD_DBCUSE_H

#include <stddef.h>

#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/ini.h"
#include "gripd/service.h"

/*
 * What service_init checks once every name is resolved (s->channels and
 * s->outputs filled, s->out_dbc set):
 * - every message and signal in use, of either DBC, for the flaws the
 *   parser recorded (enum dbc_flaw): each is an error at the DBC's
 *   file:line:column naming the configuration key that uses it, except a
 *   receiver that BU_ does not list (the RAV4's DBC names such receivers
 *   for its wheel speeds; gripd never reads receivers), which is a warning;
 * - the inputs' units (units_check_inputs);
 * - the output frames' layout (outcheck_outputs).
 * Returns 0; -EBADMSG for a flaw in a DBC part in use, *err at the DBC's
 * file, line and column; -EINVAL for a unit or layout error, *err at the
 * configuration key.
 */
int dbcuse_check(struct service *s, const struct gripd_config *c, const struct dbc *in_dbc,
		 const struct dbc *out_dbc, struct diag *err);

/* The n-th start-up warning of a service that dbcuse_check passed, from 0,
 * formatted into buf ("file:line:column: ..."): 1, or 0 when there are no
 * more. The caller logs them. */
int dbcuse_warning(const struct service *s, const struct gripd_config *c, unsigned n, char *buf,
		   size_t size);

#endif
