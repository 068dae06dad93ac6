/* bench_inputs: the benchmark's inputs, the simulator's truth car driven
 * open loop through the paper's chicane at 60 km/h on a dry road and then
 * straight (sim_openloop.h), shared by gripd-bench and test_twin. */
#ifndef GRIPD_TOOLS_BENCH_INPUTS_H
#define GRIPD_TOOLS_BENCH_INPUTS_H

#include "gripd/observer.h"

#define BENCH_INPUTS_DT_S 0.01
#define BENCH_INPUTS_N 1000 /* 10 s */

/* Fills ret[0 .. BENCH_INPUTS_N - 1]. */
void bench_inputs_make(struct observer_sample ret[BENCH_INPUTS_N]);

#endif
