/* stochastic.h: the sampled soft-shadow integrator (shadow rays on the own BVH) [stoch_]. */
#ifndef PENUMBRA_STOCHASTIC_H
#define PENUMBRA_STOCHASTIC_H

#include <stdint.h>

#include "bvh.h"
#include "scene.h"
#include "shade.h"

/* Estimators of --estimator. */
typedef enum stoch_estimator {
	STOCH_AREA,        /* uniform area sampling, cos cos / r^2 (default) */
	STOCH_SOLID_ANGLE, /* uniform spherical-triangle sampling (Arvo 1995) */
	STOCH_RATIO        /* analytic unshadowed irradiance times sampled visibility */
} stoch_estimator;

/* A shadow-ray caster with bvh_occluded_shared's contract: any-hit tests of
 * the n rays org + t*dirs[i], tmin < t < tmax[i]; sets hit[i] to 0 or 1 and
 * returns the number blocked. Lets a benchmark cast the very rays of a render
 * through another ray tracer; called from the render's threads at once. */
typedef int (*stoch_trace_fn)(void *ctx, v3 org, double tmin, const v3 *dirs, const double *tmax, int n,
			      uint8_t *hit);

/* Settings of a stochastic render. */
typedef struct stoch_opts {
	int samples;       /* per point and light; 0: the light's N1 x N2, else 32 */
	stoch_estimator estimator;
	uint64_t seed;
	stoch_trace_fn trace; /* NULL: the own BVH (bvh_occluded_shared) */
	void *trace_ctx;
} stoch_opts;

/* Counters for --stats. */
typedef struct stoch_stats {
	uint64_t shadow_rays, occluded;
	double time_trace;
} stoch_stats;

typedef struct stoch_worker stoch_worker;

/* A per-thread worker. */
stoch_worker *stoch_worker_new(const scene *s, const bvh *b, const stoch_opts *o);
/* Frees a worker. */
void stoch_worker_free(stoch_worker *w);
/* Estimates, for light li and every point of group g, the irradiance into
 * out[0 .. g->count); deterministic per point (keyed by pts[i].sample). */
int stoch_shade_group(stoch_worker *w, size_t li, const shade_group *g,
		      const shade_point *pts, shade_result *out);
/* Adds the worker's counters into *acc. */
void stoch_stats_add(const stoch_worker *w, stoch_stats *acc);

#endif
