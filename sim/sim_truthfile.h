/* The truth vehicle's parameters from an INI file (sim/truth.ini). */
#ifndef SIM_TRUTHFILE_H
#define SIM_TRUTHFILE_H

#include <stdio.h>

#include "gripd/ini.h"
#include "sim_sensor.h"
#include "sim_vehicle.h"

/* Read path into *ret (every key required, none unknown). On failure a
 * negative errno, *ret untouched, err says file, line and key. */
int sim_truthfile_load(const char *path, struct sim_vehicle_params *ret, struct diag *err);
/* The same with the optional [sensors] section (offsets, noise, wheel radius
 * errors; a key left out keeps sim_sensor_default_params()'s value). */
int sim_truthfile_load_all(const char *path, struct sim_vehicle_params *ret, struct sim_sensor_params *ret_sensors,
			   struct diag *err);
/* Write p and s in the file's format (what --print-params prints). 0 or -EIO. */
int sim_truthfile_write_all(FILE *out, const struct sim_vehicle_params *p, const struct sim_sensor_params *s);
/* Write p in the file's format (the compiled defaults make sim/truth.ini). 0 or -EIO. */
int sim_truthfile_write(FILE *out, const struct sim_vehicle_params *p);

#endif
