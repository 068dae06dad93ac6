/* persist: the state file of what the observer learned of the car, kept across restarts. */
#ifndef GRIPD_PERSIST_H
#define GRIPD_PERSIST_H

#include <stddef.h>
#include <stdint.h>

#include "gripd/diag.h"
#include "gripd/observer.h"

/*
 * A state file is short human-readable text, written only by gripd:
 *
 *   gripd-learned 1
 *   # what gripd learned of the car: key = value sd evidence_s ...
 *   fingerprint = 5c1f0e3a9b27d486
 *   c_front = 0.9612 0.0113 845.5
 *   ...                                  one line per learned parameter
 *   crc32 = 3e1d0b7a
 *
 * The first line names the format and its version; the fingerprint is the
 * configuration's (config_fingerprint: the vehicle parameters, the input
 * conversions and the tuning that give the learned values their meaning), so
 * that another car's file, or a file of the same car before its [Vehicle]
 * section changed, is refused; the last line is the CRC-32 (IEEE 802.3) of
 * every byte before it. Values are written with the digits that read back
 * exactly (17 significant digits, 9 in the float build).
 *
 * Library code: nothing is logged; errors are a negative errno with the line
 * and what was wrong in struct diag. Neither call allocates.
 */

#define PERSIST_MAGIC "gripd-learned"
#define PERSIST_VERSION 1
#define PERSIST_FILE_MAX 4096       /* longest state file read or written */
#define PERSIST_FINGERPRINT_MAX 64  /* longest fingerprint, without the NUL */

/* The key of a learned parameter in a state file ("c_front",
 * "yaw_zero_rps", ...); stable across versions. "(invalid)" for an invalid p. */
const char *persist_param_name(enum observer_learned_param p);

/* CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of p[0..n), continuing
 * from crc (0 to start). Public for the tests, which forge files with a
 * valid checksum. */
uint32_t persist_crc32(uint32_t crc, const void *p, size_t n);

/* persist_save and persist_load without the file: public so that their
 * tests can cut, corrupt and compare texts in memory.
 *
 * The file's text for l into buf[size]. Returns its length, or -EINVAL (a
 * fingerprint that is empty, too long or not [0-9A-Za-z_-]) or -ENOSPC. */
int persist_format(char *buf, size_t size, const char *fingerprint,
		   const struct observer_learned *l);

/* Reads a file's text. Returns 0 with *ret_l filled (and ret_line[p], if
 * not NULL, the line of each parameter), or, with *err filled and *ret_l
 * untouched:
 *   -EBADMSG          not a state file, malformed, truncated, checksum wrong
 *   -EPROTONOSUPPORT  another version of the format
 *   -ESTALE           written for another configuration (fingerprint)
 *   -ERANGE           a value not finite, an sd not positive, an evidence
 *                     negative
 * Range checks against the configured bounds are the observer's
 * (observer_learned_set). */
int persist_parse(const char *buf, size_t len, const char *fingerprint,
		  struct observer_learned *ret_l, uint32_t ret_line[OBS_LEARN_N],
		  struct diag *err);

/* Reads path as persist_parse; also -ENOENT (no file yet: not an error for
 * the caller, a first start), -EFBIG (longer than PERSIST_FILE_MAX) or the
 * errno of open/read. */
int persist_load(const char *path, const char *fingerprint, struct observer_learned *ret_l,
		 uint32_t ret_line[OBS_LEARN_N], struct diag *err);

/* Writes l to path atomically: the text to "<path>.tmp" in the same folder,
 * fsync, rename over path, fsync of the folder. A crash or a kill at any
 * moment leaves path absent, the old file or the new one, never a part.
 * Returns 0 or a negative errno with *err saying which step failed (path is
 * then as it was). */
int persist_save(const char *path, const char *fingerprint, const struct observer_learned *l,
		 struct diag *err);

#endif
