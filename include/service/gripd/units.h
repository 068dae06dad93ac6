/* Units of the estimator inputs: the DBC's unit decides, Unit= may only say the same. */
#ifndef GRIPD_UNITS_H
#define GRIPD_UNITS_H

#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/ini.h"
#include "gripd/sensor.h"

/* A DBC signal's unit as gripd reads it: the names config_unit knows ("deg/s",
 * "km/h", ...), the degree sign in UTF-8 and cp1252 ("°", "°/s"), and
 * Vector's unit names that VW's files carry ("Unit_DegreOfArcPerSecon",
 * "Unit_KiloMeterPerHour", ...). Returns 0 with its quantity and the
 * conversion si = value * *ret_scale + *ret_offset; -ENOENT for no unit
 * ("" or "-"); -EINVAL for a unit gripd does not know. Public for its unit
 * test, which checks the DBC unit vocabulary through it. */
int units_of_dbc(const char *unit, enum config_quantity *ret_q, double *ret_scale,
		 double *ret_offset);

/* Each mapped input's conversion, checked against the input DBC's unit of
 * its Signal= and set in ch[in].scale/offset (ch as sensor_init resolved
 * them):
 * - a DBC unit gripd knows decides, and must be of the input's quantity;
 *   Unit= may restate it (any spelling of the same conversion), and a
 *   different Unit= or any Scale=/Offset= is an error naming the signal,
 *   the DBC's unit and the configured one;
 * - a signal with no unit, or one gripd does not know, needs Unit= or
 *   Scale=/Offset=;
 * - AddSignal= is added in Signal='s physical unit: a known unit of it must
 *   have the same conversion.
 * With [DBC] UnsafeSkipUnitCheck=yes nothing is refused: Unit= or Scale=
 * is used as given, else a DBC unit of the right quantity, else SI.
 * Returns 0 or -EINVAL with *err at the configuration key. */
int units_check_inputs(struct sensor_channel ch[CONFIG_SENSOR_X_MAX], const struct gripd_config *c,
		       struct diag *err);

#endif
