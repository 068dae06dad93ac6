/* The fuzz targets' shared start-up: the real DBCs and configurations, parsed once, and the oracle's abort. */
#include "fuzz.h"

#include <stdio.h>
#include <stdlib.h>

#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/service.h"

static const char *dir_from(const char *env, const char *built_in)
{
	const char *v = getenv(env);

	return v && v[0] ? v : built_in;
}

const char *fuzz_source_dir(void)
{
	return dir_from("GRIPD_FUZZ_SOURCE_DIR", GRIPD_FUZZ_SOURCE);
}

static const char *shared_dir(void)
{
	return dir_from("GRIPD_FUZZ_SHARED_DIR", GRIPD_FUZZ_SHARED);
}

static void dbc_path(enum fuzz_db which, char *buf, size_t size)
{
	switch (which) {
	case FUZZ_DB_GRIPD:
		snprintf(buf, size, "%s/dbc/gripd.dbc", fuzz_source_dir());
		break;
	case FUZZ_DB_RAV4:
		snprintf(buf, size, "%s/data/toyota_rav4_2017/toyota_new_mc_pt_generated.dbc", shared_dir());
		break;
	case FUZZ_DB_VW_MQB:
	default:
		snprintf(buf, size, "%s/data/vw_mqb/vw_mqb.dbc", shared_dir());
		break;
	}
}

const struct dbc *fuzz_dbc(enum fuzz_db which)
{
	static struct dbc dbs[FUZZ_DB_X_MAX];
	static int loaded[FUZZ_DB_X_MAX];
	char path[1024];
	struct diag err;

	if ((unsigned)which >= FUZZ_DB_X_MAX)
		which = FUZZ_DB_GRIPD;
	if (!loaded[which]) {
		dbc_path(which, path, sizeof(path));
		if (dbc_parse_file(&dbs[which], path, &err) < 0) {
			char msg[512];

			diag_format(&err, msg, sizeof(msg));
			fuzz_fail(__FILE__, __LINE__, "cannot load %s: %s", path, msg);
		}
		loaded[which] = 1;
	}
	return &dbs[which];
}

enum fuzz_db fuzz_conf_dbc(enum fuzz_conf which)
{
	switch (which) {
	case FUZZ_CONF_RAV4:
		return FUZZ_DB_RAV4;
	case FUZZ_CONF_VW_MQB:
		return FUZZ_DB_VW_MQB;
	case FUZZ_CONF_SIM:
	default:
		return FUZZ_DB_GRIPD;
	}
}

void fuzz_start_service(struct service *s, struct gripd_config *c, enum fuzz_conf which)
{
	static const char *const names[FUZZ_CONF_X_MAX] = { "gripd-sim.conf", "toyota-rav4.conf", "vw-mqb.conf" };
	char path[1024];
	struct diag err;

	if ((unsigned)which >= FUZZ_CONF_X_MAX)
		which = FUZZ_CONF_SIM;
	snprintf(path, sizeof(path), "%s/conf/%s", fuzz_source_dir(), names[which]);
	/* the DBCs come parsed from fuzz_dbc: the override only keeps
	 * config_load from resolving the shipped relative paths */
	struct config_override ov = { .dbc_input = "in.dbc", .dbc_output = "out.dbc" };
	if (config_load(c, path, &ov, &err) < 0)
		fuzz_fail(__FILE__, __LINE__, "%s", err.msg);
	if (service_init(s, c, fuzz_dbc(fuzz_conf_dbc(which)), fuzz_dbc(FUZZ_DB_GRIPD), &err) < 0)
		fuzz_fail(__FILE__, __LINE__, "%s", err.msg);
}
