/* convex.h: the closed convex primitives of a scene (a box, a tessellated
 * sphere, cylinder or cone: a connected set of shadow-casting triangles,
 * joined by shared vertices, that bounds a convex solid), found on demand,
 * and whether one of them hides a whole light polygon from a point: the
 * exact integrator's shortcut through umbrae [cvx_]. */
#ifndef PENUMBRA_CONVEX_H
#define PENUMBRA_CONVEX_H

#include <stdbool.h>
#include <stdint.h>

#include "scene.h"
#include "shaft.h"

/* No primitive. */
#define CVX_NONE UINT32_MAX

typedef struct cvx_set cvx_set;

/* An empty set over scene s (which must outlive it); NULL when out of memory. */
cvx_set *cvx_new(const scene *s);
/* Frees the set. */
void cvx_free(cvx_set *c);
/* Stores into *id the closed convex primitive that scene triangle tri
 * bounds, or CVX_NONE when it bounds none (an open or concave surface, one
 * too large to examine, or one with triangles that cast no shadow).
 * Examines the triangle's object on first need. Returns 0, -1 when out of
 * memory. */
int cvx_of(cvx_set *c, uint32_t tri, uint32_t *id);
/* True when primitive id hides every line from frame point p (p.z > 0) to
 * the convex polygon light[0..n) of the frame's plane z = 0: all of the
 * primitive lies clearly between that plane and p, and the polygon lies
 * inside the primitive's projection from p by a margin (scale: the size of
 * the light and the points in frame coordinates). */
bool cvx_hides(const cvx_set *c, uint32_t id, const shaft_frame *f, v3 p, const v3 *light, int n, double scale);

#endif
