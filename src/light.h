/* light.h: lights as emitters: convex parts, unshadowed irradiance [light_]. */
#ifndef PENUMBRA_LIGHT_H
#define PENUMBRA_LIGHT_H

#include "scene.h"

/* Fills l->part_verts/part_first/nparts with the convex parts of l's polygon
 * (ear-clipping triangulation merged into convex pieces); a point light gets
 * none. Returns 0, or -1 when the polygon is not simple or memory runs out. */
int light_make_parts(scene_light *l);

/* True when light l emits towards point p (its front side, or either side
 * when two-sided); always true for a point light. */
bool light_faces(const scene_light *l, v3 p);

/* Unshadowed direct irradiance factor (to be multiplied by the light's colour)
 * at point p with unit geometric normal ng and shading normal ns: Lambert's
 * formula over the light clipped to the front of both tangent planes, or
 * cos / r^2 for a point light. */
double light_irradiance_free(const scene_light *l, v3 p, v3 ng, v3 ns);

/* Width kept of an area_light axis of one sample, relative to its length. */
#define LIGHT_POV_THIN 1e-5

/* Reshapes an area light as POV-Ray's grid samples it: an axis of one sample
 * (N1 or N2 of 1) has all its samples on the centre line, so it collapses
 * (to LIGHT_POV_THIN of its length: a line light); with both, the light is a
 * point light at its centre. Other lights are left alone. Returns 0, or -1
 * when memory runs out. */
int light_pov_grid(scene_light *l);

#endif
