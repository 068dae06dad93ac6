/* Deterministic pseudo-random numbers for the simulator (xoshiro256**, seeded by splitmix64). */
#ifndef SIM_RNG_H
#define SIM_RNG_H

#include <stdint.h>

struct sim_rng {
	uint64_t s[4];
	int have_spare;     /* Box-Muller makes two normals at a time */
	double spare;
};

/* Every stream of the simulator derives from (seed, stream): independent
 * streams per sensor keep one sensor's noise unchanged when another changes. */
void sim_rng_init(struct sim_rng *rng, uint64_t seed, uint64_t stream);
/* Uniform in [0, 1). */
double sim_rng_uniform(struct sim_rng *rng);
/* Standard normal. */
double sim_rng_gauss(struct sim_rng *rng);

#endif
