/* config_private: what the files of gripd's configuration reader share (not installed). */
#ifndef GRIPD_CONFIG_PRIVATE_H
#define GRIPD_CONFIG_PRIVATE_H

#include "gripd/config.h"
#include "gripd/ini.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define ARRAY_SIZE(a) (sizeof(a) / sizeof((a)[0]))

#define MSG_PREFIX "Message "
#define OUT_PREFIX "Output "

/* One reading of a file: its entries, the config being filled, where
 * relative paths start and where errors go. */
struct reader {
	struct ini *ini;
	struct gripd_config *c;
	const char *dir;              /* relative paths are resolved against this */
	struct diag *err;
};

/* --- config_value.c: units, errors, entries' values -------------------------------- */

/* The unit names accepted for a quantity, for messages ("deg, rad"). */
const char *config_quantity_units(enum config_quantity q);

/* *err at file:line (line 0: the file as a whole), code -EINVAL; err may be NULL. */
void config_err_at(struct diag *err, const char *file, uint32_t line, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));

void config_where_set(struct config_where *w, const struct ini_entry *e);
void config_where_section(struct config_where *w, const struct ini_section *s);
int config_copy_str(struct reader *r, const struct ini_entry *e, char *dst, size_t size);
/* A DBC name: C identifier characters only (what the DBC grammar allows). */
bool config_is_dbc_name(const char *p);
/* A DBC name key: -ENOENT if absent (no message), w (may be NULL) set to where it is. */
int config_get_name(struct reader *r, const char *sec, const char *key, char *dst, size_t size,
		    struct config_where *w);
/* A time span key, at least min_us: -ENOENT if absent (no message). */
int config_get_timespan(struct reader *r, const char *sec, const char *key, int64_t min_us,
			int64_t *ret_us);
/* Optional numbers: -ENOENT (absent) is not an error. */
int config_opt_double(struct reader *r, const char *sec, const char *key, double min, double max,
		      double *ret);
int config_opt_uint(struct reader *r, const char *sec, const char *key, unsigned long min,
		    unsigned long max, unsigned long *ret, bool *ret_set);
int config_opt_bool(struct reader *r, const char *sec, const char *key, bool *ret);
/* Space-separated integers (decimal, or 0x hex; a sign allowed when signed_ok). */
int config_parse_int_list(struct reader *r, const struct ini_entry *e, bool signed_ok, int64_t min,
			  int64_t max, int64_t *ret, int n_max, int *ret_n);

/* --- config_can.c: the CAN mapping sections ----------------------------------------- */

void config_channel_defaults(struct config_channel *ch, enum config_sensor in);
int config_read_message(struct reader *r, const struct ini_section *s, struct config_message *m);
int config_read_channel(struct reader *r, enum config_sensor in);
int config_read_output(struct reader *r, const struct ini_section *s, struct config_output *o);

/* --- config_vehicle.c: the parameter tables ------------------------------------------ */

int config_read_vehicle(struct reader *r);
int config_read_tuning(struct reader *r);
int config_read_plausibility(struct reader *r);
int config_read_consistency(struct reader *r);
int config_read_state(struct reader *r);

#endif
