/* Fuzz target: the configuration loader (config.c, ini.c) on any text, and service_init on
 * what it accepts, against the real DBC the file names (the RAV4's, the VW MQB's or gripd's
 * own). Oracles: a failure is a negative errno with a message that names the file, and leaves
 * the caller's configuration untouched; a success gives a configuration service_init either
 * takes or refuses with a message, and a service that runs its timer. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "fuzz.h"
#include "gripd/config.h"
#include "gripd/dbc.h"
#include "gripd/service.h"

static struct gripd_config cfg, canary;
static struct service svc;

static enum fuzz_db input_dbc(const char *path)
{
	if (strstr(path, "toyota"))
		return FUZZ_DB_RAV4;
	if (strstr(path, "vw_mqb"))
		return FUZZ_DB_VW_MQB;
	return FUZZ_DB_GRIPD;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char dir[1024];
	struct diag err;
	int r;

	snprintf(dir, sizeof(dir), "%s/conf", fuzz_source_dir());
	/* what "untouched" is compared against */
	memset(&canary, 0x5A, sizeof(canary));
	memcpy(&cfg, &canary, sizeof(cfg));
	memset(&err, 0, sizeof(err));
	r = config_load_buffer(&cfg, "fuzz.conf", dir, (const char *)data, size, NULL, &err);
#ifdef GRIPD_FUZZ_TWIN
	cfg.path[0] ^= 1; /* the twin: a configuration changed on failure must be caught */
#endif
	if (r < 0) {
		FUZZ_CHECK(r == -EINVAL || r == -ENOSPC || r == -ERANGE || r == -ENAMETOOLONG || r == -ENOMEM,
			   "config_load_buffer returned %d: %s", r, err.msg);
		FUZZ_CHECK(err.msg[0] != '\0', "error %d without a message", r);
		FUZZ_CHECK(strcmp(err.file, "fuzz.conf") == 0, "error %d does not name the file: %s", r, err.msg);
		FUZZ_CHECK(err.code == r, "error code %d but returned %d: %s", err.code, r, err.msg);
		FUZZ_CHECK(memcmp(&cfg, &canary, sizeof(cfg)) == 0, "a failed load (%d) changed the configuration", r);
		return 0;
	}
	FUZZ_CHECK(r == 0, "config_load_buffer returned %d", r);
	char fp[CONFIG_FINGERPRINT_MAX];
	config_fingerprint(&cfg, fp);
	FUZZ_CHECK(strlen(fp) == CONFIG_FINGERPRINT_MAX - 1, "fingerprint '%s'", fp);

	memset(&err, 0, sizeof(err));
	r = service_init(&svc, &cfg, fuzz_dbc(input_dbc(cfg.dbc_input)), fuzz_dbc(FUZZ_DB_GRIPD), &err);
	if (r < 0) {
		FUZZ_CHECK(err.msg[0] != '\0', "service_init: error %d without a message", r);
		return 0;
	}
	FUZZ_CHECK(r == 0, "service_init returned %d", r);
	FUZZ_CHECK(svc.n_msgs >= 1 && svc.n_msgs <= SERVICE_MSG_MAX && svc.trigger >= 0 && svc.trigger < svc.n_msgs,
		   "%d messages, trigger %d", svc.n_msgs, svc.trigger);
	static struct service_out out;
	int64_t d = service_next_deadline(&svc);
	int n = service_on_timer(&svc, d == INT64_MAX ? 1000000 : d, &out);
	FUZZ_CHECK(n >= 0 && n <= SERVICE_OUT_MAX, "service_on_timer returned %d", n);
	char text[8192];
	FUZZ_CHECK(service_format_counters(&svc, text, sizeof(text)) > 0, "no counters text");
	return 0;
}
