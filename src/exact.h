/* exact.h: the exact soft-shadow integrator (lazy visibility in Plücker space) [exact_]. */
#ifndef PENUMBRA_EXACT_H
#define PENUMBRA_EXACT_H

#include <stdint.h>
#include <stdio.h>

#include "bvh.h"
#include "scene.h"
#include "shade.h"
#include "topo.h"

/* Counters of one worker, summed over workers for --stats. */
typedef struct exact_stats {
	uint64_t groups;          /* (group, light) pairs processed */
	uint64_t occluders_sum, occluders_max; /* occluders per (group, light) */
	uint64_t nodes_sum, nodes_max;         /* tree nodes per (group, light) */
	uint64_t queries, fragments;           /* point queries, visible fragments */
	uint64_t inner_sum;                    /* occluders left out as inner, summed over (group, light) */
	uint64_t segment_tests;                /* segment tests that decided uniform cells */
	uint64_t convex_umbrae;                /* queries found hidden by one convex primitive, without the tree */
	uint64_t peak_tree_bytes;              /* largest tree memory at once in this worker */
	double time_cull, time_query;          /* seconds in culling and clipping, in queries */
} exact_stats;

typedef struct exact_worker exact_worker;

/* A per-thread worker over scene s and its hierarchy b; seed drives the random
 * occluder choice (with the group id, so results do not depend on threads).
 * The workers of one render share the analysis of the objects, shared (or,
 * when NULL, the worker makes its own). */
exact_worker *exact_worker_new(const scene *s, const bvh *b, uint64_t seed, topo *shared);
/* Makes the worker write to out one line per query of every pass that
 * serves primary sample number sample: light, pass, query index in the pass,
 * tree nodes and bytes after it, its time in microseconds, its fragments. */
void exact_worker_trace(exact_worker *w, uint32_t sample, FILE *out);
/* Frees a worker and its node pool. */
void exact_worker_free(exact_worker *w);
/* Computes, for light li and every point of group g (points pts[g->first ..]),
 * the exact irradiance into out[0 .. g->count). Returns 0, -1 when out of memory. */
int exact_shade_group(exact_worker *w, size_t li, const shade_group *g,
		      const shade_point *pts, shade_result *out);
/* Adds the worker's counters into *acc. */
void exact_stats_add(const exact_worker *w, exact_stats *acc);

#endif
