/* The benchmark's inputs (bench_inputs.h). */
#include "bench_inputs.h"

#include "sim_openloop.h"

void bench_inputs_make(struct observer_sample ret[BENCH_INPUTS_N])
{
	static struct sim_openloop car;
	struct sim_vehicle_params vp;
	struct sim_sensor_params sp;
	int k;

	sim_openloop_default_params(&vp, &sp);
	sim_openloop_init(&car, &vp, &sp, 60.0 / 3.6, 20110605u);
	for (k = 0; k < BENCH_INPUTS_N; k++) {
		sim_openloop_step(&car, sim_openloop_chicane_delta(&vp, k * BENCH_INPUTS_DT_S, 2.0), 1.0,
		                  BENCH_INPUTS_DT_S);
		sim_openloop_sense(&car, BENCH_INPUTS_DT_S, &ret[k]);
	}
}
