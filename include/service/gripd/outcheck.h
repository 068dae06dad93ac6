/* The output DBC's layout against what gripd writes into each estimate frame. */
#ifndef GRIPD_OUTCHECK_H
#define GRIPD_OUTCHECK_H

#include "gripd/config.h"
#include "gripd/ini.h"
#include "gripd/service.h"

/* Every [Output] message as init_outputs resolved it (s->outputs, in
 * s->out_dbc): no two signals gripd writes share a bit, none lies on the
 * bytes E2E protection writes (profile 2: the CRC in byte 0, the alive
 * counter in the low nibble of byte 1), and every status signal encodes 0
 * and 1 exactly (a 1-bit field with factor 1 and offset 0). Finite scaling
 * is the DBC flaw check's (dbcuse). Returns
 * 0 or -EINVAL with *err at the estimate's configuration key. */
int outcheck_outputs(const struct service *s, const struct gripd_config *c, struct diag *err);

#endif
