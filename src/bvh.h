/* bvh.h: the own bounding volume hierarchy over the scene's triangles:
 * binned SAH build, flattened nodes, closest-hit, any-hit and shaft culling [bvh_].
 * Rays are traced in float against a copy of the geometry scaled by a power
 * of two (watertight: no ray slips between the triangles of a closed mesh);
 * whether a hit lies inside (tmin, tmax) is decided in double on the scene's
 * own triangle whenever float rounding could matter (hits within a few degrees
 * of grazing aside), so the interval ends hold to double precision. Queries
 * are thread-safe: the hierarchy is read only. */
#ifndef PENUMBRA_BVH_H
#define PENUMBRA_BVH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "scene.h"

typedef struct bvh bvh;

/* A ray segment org + t*dir, t in [tmin, tmax]. dir need not be unit. */
typedef struct bvh_ray {
	v3 org, dir;
	double tmin, tmax;
} bvh_ray;

/* The closest hit: triangle index, ray parameter, barycentrics of v[1], v[2]. */
typedef struct bvh_hit {
	uint32_t tri;
	double t, u, v;
} bvh_hit;

/* A half-space bound: point x is outside when v3_dot(n, x) > d. */
typedef struct bvh_plane {
	v3 n;
	double d;
} bvh_plane;

/* Builds the hierarchy over all triangles of s (s must outlive it); NULL when out of memory. */
bvh *bvh_build(const scene *s, int nthreads);
/* Frees a hierarchy. */
void bvh_free(bvh *b);
/* Closest hit along r among all triangles with r->tmin < t < r->tmax; false
 * when nothing is hit. t is computed in double on the triangle's plane. */
bool bvh_closest(const bvh *b, const bvh_ray *r, bvh_hit *hit);
/* True when any shadow-casting triangle (not SCENE_TRI_NO_SHADOW) meets r
 * with r->tmin < t < r->tmax. */
bool bvh_occluded(const bvh *b, const bvh_ray *r);
/* bvh_occluded that also tells which triangle it found (*tri, when true). */
bool bvh_occluded_by(const bvh *b, const bvh_ray *r, uint32_t *tri);
/* Any-hit tests of n rays org + t*dirs[i], tmin < t < tmax[i], that share one
 * origin (the shadow rays of one point): sets hit[i] to 1 when ray i is blocked
 * by a shadow-casting triangle, else 0. Returns the number of blocked rays.
 * Traced in packets of 16 consecutive rays: it pays most when neighbouring
 * rays have close directions (neighbouring samples of a light) and tmin >= 0. */
int bvh_occluded_shared(const bvh *b, v3 org, double tmin, const v3 *dirs, const double *tmax,
			int n, uint8_t *hit);
/* Closest hits of n rays org + t*dirs[i], tmin < t < tmax[i], that share one
 * origin (the primary rays of a pinhole camera): sets found[i] to 1 and
 * hits[i] as bvh_closest would when ray i hits, else found[i] to 0. Returns
 * the number of rays that hit. Traced in packets of 16 consecutive rays,
 * front to back: it pays when neighbouring rays have close directions
 * (neighbouring pixels) and tmin >= 0. */
int bvh_closest_shared(const bvh *b, v3 org, double tmin, const v3 *dirs, const double *tmax, int n,
		       bvh_hit *hits, uint8_t *found);
/* Stores into (*out)[0 ..) (growing it, *cap its capacity) the shadow-casting
 * triangles that may meet the convex region inside all planes; never drops one
 * that does. Returns their number, or (size_t)-1 when out of memory. */
size_t bvh_cull(const bvh *b, const bvh_plane *planes, int nplanes, uint32_t **out, size_t *cap);
/* Number of nodes, for --stats. */
size_t bvh_node_count(const bvh *b);
/* Bytes of memory the hierarchy holds, for --stats. */
size_t bvh_memory(const bvh *b);

#endif
