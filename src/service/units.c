/* Units of the estimator inputs: every input's unit comes from its DBC signal; Unit= is checked against it. */
#include "gripd/units.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#define ARRAY_SIZE(a) (sizeof(a) / sizeof((a)[0]))

/* Spellings of DBC units that are not config_unit's names, and the name
 * each stands for. Vector's names are those VW's vw_mqb.dbc uses (opendbc);
 * "°" is written in UTF-8 by most tools and in cp1252 by older ones. */
static const struct {
	const char *dbc;
	const char *unit;
} aliases[] = {
	{ "Unit_DegreOfArc", "deg" },
	{ "Unit_DegreOfArcPerSecon", "deg/s" },
	{ "Unit_KiloMeterPerHour", "km/h" },
	{ "Unit_MeterPerSecon", "m/s" },
	{ "Unit_MeterPerSeconSquar", "m/s^2" },
	{ "Unit_ForceOfGravi", "g" },
	{ "Unit_Bar", "bar" },
	{ "Unit_KiloPascal", "kPa" },
	{ "Unit_Newto", "N" },
	{ "Unit_KiloNewto", "kN" },
	{ "\xC2\xB0", "deg" },
	{ "\xB0", "deg" },
	{ "\xC2\xB0/s", "deg/s" },
	{ "\xB0/s", "deg/s" },
	{ "kph", "km/h" },
	{ "m/s\xC2\xB2", "m/s^2" },
};

static const char *const quantity_names[CONFIG_Q_X_MAX] = {
	[CONFIG_Q_ANGLE] = "an angle",
	[CONFIG_Q_RATE] = "an angular rate",
	[CONFIG_Q_SPEED] = "a speed",
	[CONFIG_Q_ACCEL] = "an acceleration",
	[CONFIG_Q_PRESSURE] = "a pressure",
	[CONFIG_Q_FORCE] = "a force",
	[CONFIG_Q_NONE] = "dimensionless",
};

int units_of_dbc(const char *unit, enum config_quantity *ret_q, double *ret_scale,
		 double *ret_offset)
{
	const char *name = unit;
	size_t i;
	int q;

	if (unit[0] == '\0' || strcmp(unit, "-") == 0)
		return -ENOENT;
	for (i = 0; i < ARRAY_SIZE(aliases); i++)
		if (strcmp(aliases[i].dbc, unit) == 0)
			name = aliases[i].unit;
	/* "1" is config_unit's name for dimensionless; in a DBC it means nothing */
	for (q = 0; q < CONFIG_Q_NONE; q++)
		if (config_unit((enum config_quantity)q, name, ret_scale, ret_offset) == 0) {
			*ret_q = (enum config_quantity)q;
			return 0;
		}
	return -EINVAL;
}

static bool same_conversion(double scale_a, double offset_a, double scale_b, double offset_b)
{
	return fabs(scale_a - scale_b) <= 1e-12 * fabs(scale_b) && offset_a == offset_b;
}

/* One input: ch's conversion, or -EINVAL with *err. */
static int check_one(struct sensor_channel *ch, const struct gripd_config *c, enum config_sensor in,
		     struct diag *err)
{
	const struct config_channel *cc = &c->channels[in];
	enum config_quantity want = config_sensor_quantity(in), q = CONFIG_Q_INVALID, qa;
	const char *unit = dbc_text(ch->db, ch->sig->unit);
	double scale, offset, sa, oa;
	bool given = cc->unit[0] || cc->scale_set;
	int k = units_of_dbc(unit, &q, &scale, &offset);

	if (c->unit_check_skipped) {
		/* Unit= or Scale= as given (sensor_init copied them), else the
		 * DBC's unit if it fits, else SI: what gripd did before it checked */
		if (!given && k == 0 && q == want) {
			ch->scale = scale;
			ch->offset = offset;
		}
		return 0;
	}
	if (k == 0 && q != want)
		return config_error_at(c, &cc->signal_where, err,
				       "the input DBC gives signal %s (%.160s:%u) the unit '%s', %s; [%s] is %s",
				       ch->sig->name, c->dbc_input, (unsigned)ch->sig->line, unit, quantity_names[q],
				       config_sensor_name(in), quantity_names[want]);
	if (k == 0 && cc->unit[0] && !same_conversion(cc->scale, cc->offset, scale, offset))
		return config_error_at(c, &cc->unit_where, err,
				       "Unit=%s, but the input DBC gives signal %s (%.160s:%u) the unit '%s': "
				       "remove Unit= (gripd converts the DBC's unit) or map the signal meant",
				       cc->unit, ch->sig->name, c->dbc_input, (unsigned)ch->sig->line, unit);
	if (k == 0 && cc->scale_set)
		return config_error_at(c, &cc->unit_where, err,
				       "Scale=/Offset= on signal %s (%.160s:%u), whose unit '%s' the input DBC gives "
				       "and gripd converts: remove them",
				       ch->sig->name, c->dbc_input, (unsigned)ch->sig->line, unit);
	if (k == -ENOENT && !given)
		return config_error_at(c, &cc->signal_where, err,
				       "the input DBC gives signal %s (%.160s:%u) no unit: give Unit=",
				       ch->sig->name, c->dbc_input, (unsigned)ch->sig->line);
	if (k < 0 && !given)
		return config_error_at(c, &cc->signal_where, err,
				       "the input DBC gives signal %s (%.160s:%u) the unit '%s', which gripd "
				       "does not know: give Unit=",
				       ch->sig->name, c->dbc_input, (unsigned)ch->sig->line, unit);
	if (k == 0) {
		ch->scale = scale;
		ch->offset = offset;
	}
	/* AddSignal= is added before the conversion: its unit must be Signal='s */
	if (ch->add && units_of_dbc(dbc_text(ch->db, ch->add->unit), &qa, &sa, &oa) == 0 &&
	    (qa != want || !same_conversion(sa, oa, ch->scale, ch->offset)))
		return config_error_at(c, &cc->add_where, err,
				       "the input DBC gives signal %s (%.160s:%u) the unit '%s', but it is added "
				       "to %s, read as '%s'",
				       ch->add->name, c->dbc_input, (unsigned)ch->add->line, dbc_text(ch->db, ch->add->unit),
				       ch->sig->name, k == 0 ? unit : cc->unit[0] ? cc->unit : "Scale=/Offset=");
	return 0;
}

int units_check_inputs(struct sensor_channel ch[CONFIG_SENSOR_X_MAX], const struct gripd_config *c,
		       struct diag *err)
{
	int in, k;

	for (in = 0; in < CONFIG_SENSOR_X_MAX; in++) {
		if (!c->channels[in].mapped || !ch[in].sig)
			continue;
		k = check_one(&ch[in], c, (enum config_sensor)in, err);
		if (k < 0)
			return k;
	}
	return 0;
}
