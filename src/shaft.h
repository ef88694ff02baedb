/* shaft.h: for one group of receiving points and one convex light part: the
 * light clipped to the receiver's front (L'), a local frame on the light plane,
 * the shaft conv(L' u Q), its occluders culled through the BVH and clipped to
 * the wedge (ALGORITHM.md sections 3 and 4) [shaft_]. */
#ifndef PENUMBRA_SHAFT_H
#define PENUMBRA_SHAFT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "bvh.h"
#include "scene.h"
#include "shade.h"
#include "topo.h"

/* Most vertices of an occluder: a triangle clipped by two planes has at
 * most 5, a section of a box (6) clipped by two planes at most 8. */
#define SHAFT_POLY_MAX 8
/* Most planes a shaft has: L', R, and the band between their outlines. */
#define SHAFT_MAX_PLANES 96

/* An occluder in frame coordinates: a triangle clipped to the wedge, or a
 * section of a closed object's interior box (a convex polygon). */
typedef struct shaft_poly {
	v3 v[SHAFT_POLY_MAX];
	int n;
	uint32_t tri; /* the scene triangle it came from; SCENE_NONE inside an object */
	uint32_t nbmask; /* bit i: edge v[i] -> v[i+1] is a mesh edge shared with one other
			  * shadow-casting triangle, whose third vertex is nb[i] */
	v3 nb[SHAFT_POLY_MAX];
} shaft_poly;

/* The frame of one pass: light plane z = 0, emitting towards z > 0 where the
 * receiving points are; origin at the centroid of L'. */
typedef struct shaft_frame {
	v3 origin;
	v3 ex, ey, ez; /* world directions of the frame axes */
} shaft_frame;

/* Everything one pass needs about its light part, points and occluders.
 * Arrays are owned and grown by the shaft, reused from pass to pass. */
typedef struct shaft {
	shaft_frame f;
	v3 rn;           /* receiver plane in frame coordinates: rn . x = rd, */
	double rd;       /* rn towards the light */
	double scale;    /* extent of L' and the points in frame coordinates */
	double tol;      /* length tolerance of decisions at that scale */
	double tol_r;    /* occluders are kept above rn . x >= rd + tol_r */
	double tol_l;    /* and in front of the light plane, z >= tol_l */
	double light_area;  /* area of the whole part, before clipping */
	v3 *light;       /* L' in frame coordinates (z = 0), counter-clockwise around +z */
	int nlight, light_cap;
	v3 *pts;         /* the pass's points in frame coordinates, projected onto R */
	size_t npts, pts_cap;
	shaft_poly *occ; /* occluders, in the BVH's order */
	size_t nocc, occ_cap;
	uint32_t *sel;   /* those of the current (narrowed) pass, by index */
	size_t nsel, sel_cap;
	size_t ninner;   /* occluders left out of sel: every edge of theirs is shared
			  * with a neighbour that continues the surface as seen from
			  * every point of L' or from every point of Q, so they bound
			  * no hidden lines */
	bvh_plane planes[SHAFT_MAX_PLANES]; /* bounding planes of the shaft, world space */
	int nplanes;
	v3 *hull;        /* Q: the points' convex hull (or a bounding polygon) */
	int nhull, hull_cap;
	void *scratch;   /* scratch bytes for the hull */
	size_t scratch_cap;
	uint32_t *cand;  /* candidates from the BVH */
	size_t cand_cap;
	v3 light_lo, light_hi; /* world bounds of L' */
	topo *topo;          /* what is known of the scene's objects (closed ones
			      * drop their back faces and add interior boxes);
			      * NULL: every object counts as open */
	const scene *objs_of; /* the scene obj_seen was made for */
	uint32_t *obj_seen;  /* the pass that last met each object */
	uint32_t pass;
	uint32_t *met;       /* objects met by the current pass */
	size_t nmet, met_cap;
} shaft;

/* Initialises an empty shaft (no memory held yet, no topo). */
void shaft_init(shaft *sh);
/* Frees the shaft's arrays (not its topo). */
void shaft_free(shaft *sh);

/* Starts a pass for convex light part[0..n) emitting along unit emit_n (the
 * side of the light plane where the points are), the receiver plane
 * rn . x = rd (unit rn towards the viewer), and the points pts[idx[k]].p,
 * k < nidx. Computes L' and the frame, and the points in frame coordinates.
 * Returns the number of vertices of L' (0: the light is behind the receiver),
 * or -1 when out of memory. */
int shaft_begin(shaft *sh, const v3 *part, int n, v3 emit_n, v3 rn, double rd,
		const shade_point *pts, const uint32_t *idx, size_t nidx);

/* Finds the pass's occluders: the shadow-casting triangles of s that may meet
 * the shaft, clipped to the wedge (front of R and of the light plane), in
 * frame coordinates; sel: all of them but the inner ones (ninner). Returns 0,
 * or -1 when out of memory. */
int shaft_occluders(shaft *sh, const scene *s, const bvh *b);

/* Narrows the pass (same frame, same wedge, same occluders) to the light
 * piece light[0..n) (frame coordinates, z = 0, counter-clockwise, inside the
 * current L') and the points pts[0 .. npts) (the caller reorders them
 * beforehand): sel becomes those of the occluders from[0..nfrom) that may meet
 * the narrower shaft and are not inner for it (those add to ninner). Returns
 * 0, or -1 when out of memory. */
int shaft_narrow(shaft *sh, const v3 *light, int n, size_t npts, const uint32_t *from, size_t nfrom);

/* Whether the segment from frame point p (on the receiver) to the light point
 * (u, v, 0) meets a shadow-casting triangle of b (over scene s) inside the
 * pass's wedge. *hint is 0 or 1 + a triangle to try first; when the segment
 * is blocked it becomes 1 + a triangle that blocks it. */
bool shaft_segment_blocked(const shaft *sh, const scene *s, const bvh *b, v3 p, double u, double v,
			   uint32_t *hint);

/* A world-space direction in frame coordinates. */
v3 shaft_dir_to_frame(const shaft_frame *f, v3 d);
/* A world-space point in frame coordinates. */
v3 shaft_point_to_frame(const shaft_frame *f, v3 p);
/* A frame point in world coordinates. */
v3 shaft_point_to_world(const shaft_frame *f, v3 p);

#endif
