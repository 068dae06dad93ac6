/* What gripd's fuzz targets share: the libFuzzer entry points, the real DBCs and configurations they start from, and the oracle's failure. */
#ifndef GRIPD_FUZZ_H
#define GRIPD_FUZZ_H

#include <stddef.h>
#include <stdint.h>

struct dbc;
struct gripd_config;
struct service;

/* libFuzzer's entry point; the replay driver (fuzz_replay.c) calls the same
 * one, so that every build can run a target over its corpus. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The binary targets' input, read byte by byte; past its end every byte is 0
 * (so that any input is a whole one). */
struct fuzz_reader {
	const uint8_t *p, *end;
};

static inline unsigned fuzz_take(struct fuzz_reader *r)
{
	return r->p < r->end ? *r->p++ : 0u;
}

/* little-endian */
static inline uint32_t fuzz_take_u32(struct fuzz_reader *r)
{
	uint32_t v = 0;

	for (int i = 0; i < 4; i++)
		v |= (uint32_t)fuzz_take(r) << (8 * i);
	return v;
}

/* The real DBC files the targets use, parsed once on first use from the
 * source tree and the shared data folder (paths compiled in, overridden by
 * GRIPD_FUZZ_SOURCE_DIR / GRIPD_FUZZ_SHARED_DIR in the environment). */
enum fuzz_db {
	FUZZ_DB_GRIPD,   /* dbc/gripd.dbc: gripsim's inputs and every car's outputs */
	FUZZ_DB_RAV4,    /* data/toyota_rav4_2017/toyota_new_mc_pt_generated.dbc */
	FUZZ_DB_VW_MQB,  /* data/vw_mqb/vw_mqb.dbc */
	FUZZ_DB_X_MAX,
};

/* The shipped configurations (conf/), each with its car's input DBC. */
enum fuzz_conf {
	FUZZ_CONF_SIM,   /* conf/gripd-sim.conf, input dbc/gripd.dbc */
	FUZZ_CONF_RAV4,  /* conf/toyota-rav4.conf */
	FUZZ_CONF_VW_MQB,/* conf/vw-mqb.conf */
	FUZZ_CONF_X_MAX,
};

const struct dbc *fuzz_dbc(enum fuzz_db which);
enum fuzz_db fuzz_conf_dbc(enum fuzz_conf which);
const char *fuzz_source_dir(void);

/* Load a shipped configuration into *c and start *s on it (aborts with a
 * message if the shipped files do not load: the harness is then broken). */
void fuzz_start_service(struct service *s, struct gripd_config *c, enum fuzz_conf which);

/* An oracle failed: print what and where, then abort() so that libFuzzer
 * (or the replay driver) records the input. */
void fuzz_fail(const char *file, int line, const char *fmt, ...) __attribute__((format(printf, 3, 4), noreturn));
#define FUZZ_CHECK(cond, ...) \
	do { if (!(cond)) fuzz_fail(__FILE__, __LINE__, __VA_ARGS__); } while (0)

#endif
