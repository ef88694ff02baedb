/* pov.h: export of a scene as a POV-Ray 3.7 scene of the same image [pov_].
 *
 * The exported file renders without edits in POV-Ray 3.7 with
 *   povray +W<width> +H<height> -A +WT2 -D +Oout.png file.pov
 * and its image lines up with penumbra's pixel for pixel: the camera is
 * written as the vectors of penumbra's own camera (cam_init for the same
 * image size: location, direction, right, up), and POV-Ray's perspective
 * camera shoots, through the centre (x + 1/2, y + 1/2) of pixel (x, y), the
 * ray direction + ((x + 1/2)/W - 1/2) right + (1/2 - (y + 1/2)/H) up, which is
 * cam_ray's. Geometry is one mesh2 per material (flat triangles, plus
 * normal_vectors for smooth ones), lights are light_source blocks, and no
 * light is visible to the camera (a light_source has no geometry).
 *
 * POV-Ray 3.7's light model, measured with POV-Ray 3.7.0.10 on linear EXR
 * output and read in its source (trace.cpp, point.cpp). The colour of a
 * point p with shading normal n (turned towards the viewer) and pigment P is
 *   P * (ambient * ambient_light + sum over lights of diffuse * C * cos * fade * V)
 * where, for a light of colour C and centre c:
 *  - cos = n . (c - p) / |c - p|, towards the centre only (not averaged over
 *    the grid); a light whose centre is under the tangent plane (cos < 1e-10)
 *    adds nothing, even when part of it is above. No emitter cosine and no
 *    1/d^2 falloff. brilliance 1 (the default) keeps cos to the first power.
 *  - fade = 2 / (1 + (d / fade_distance)^fade_power), d = |c - p|, only when
 *    fade_power > 0 and fade_distance > 0; fade_power alone does nothing in
 *    3.7.0 (measured), so an exported 1/d^2 needs a small fade_distance.
 *  - V is the weighted share of the N1 x N2 grid points c + (u/(N1-1) - 1/2)
 *    axis1 + (v/(N2-1) - 1/2) axis2 (the outer ones on the edges) whose
 *    shadow ray is not blocked. The weights come from recursive quadrant
 *    averaging: V(a, b) = (V(a, floor(m)) + V(ceil(m), b)) / 2 with
 *    m = (a + b)/2 and V(a, a+1) = (vis(a) + vis(a+1)) / 2, per axis, so for
 *    N = 2^k + 1 they are the trapezoid weights 1/(2(N-1)) at the ends and
 *    1/(N-1) inside (measured: one blocked edge column of 5 gives V = 7/8,
 *    two of 9 give 13/16; N = 3 weighs 1/4, 1/2, 1/4; N = 4 weighs 1/4 each;
 *    N = 6: 1/8, 1/4, 1/8, 1/8, 1/4, 1/8). As N grows V tends to the visible
 *    share of the light's area, which --light-model povray computes exactly.
 *    POV-Ray's default adaptive level is 100, so without `adaptive` the whole
 *    grid is traced; `adaptive n` subdivides a quadrant below level n only
 *    when its corners differ by more than 0.1, and can miss small shadows.
 *  - jitter moves every grid point by a uniform offset in [-1/2, 1/2) of a
 *    cell along each axis, so the outer points spread half a cell past the
 *    edges: jittered renders converge to the exact one only as N grows.
 *  - circular maps the grid onto the inscribed ellipse, square shells onto
 *    circles: the points are denser towards the diagonals, so V is not the
 *    visible share of the ellipse's area. orient turns the axes towards p.
 *  - area_illumination on (an error in penumbra's language) would instead average
 *    diffuse * C * cos * fade over the grid points.
 *  - n of a smooth triangle is the interpolated normal turned towards the
 *    viewer; penumbra turns it to the side of the geometric normal, so at the
 *    silhouettes of smooth meshes a few pixels differ (in POV-Ray they go
 *    dark where the interpolated normal faces away from the camera).
 *  - shadow rays ignore hits nearer than 1e-3 to the shaded point or to the
 *    light (SHADOW_TOLERANCE): light leaks into contact shadows within 1e-3
 *    scene units of the occluder, one pixel wide at 1280 x 720.
 * Defaults: finish ambient 0.1, diffuse 0.6, no specular or phong;
 * global ambient_light 1 (it multiplies the ambient term); background black.
 * With assumed_gamma 1.0 every colour is linear. Output: +FE (OpenEXR) is
 * linear half floats, not clamped; PNG (the default, +FN) is 8-bit and
 * sRGB-encoded (File_Gamma defaults to sRGB: linear 0.5 becomes 188, as in
 * penumbra's PNG), or linear with File_Gamma=1.0 (0.5 becomes 128).
 */
#ifndef PENUMBRA_POV_H
#define PENUMBRA_POV_H

#include <stdbool.h>
#include <stddef.h>

#include "scene.h"

/* Settings of one export. */
typedef struct pov_opts {
	int width, height; /* the image size the camera is set up for (its aspect) */
	int samples;       /* N > 0: every area light gets an N x N grid (a side of 1 stays 1
			    * with light_model_povray); 0: each light's N1 x N2 */
	/* true: the lights as written (what penumbra's --light-model povray renders);
	 * false: the lights rescaled to approximate penumbra's physical model (see pov.c) */
	bool light_model_povray;
} pov_opts;

/* Writes scene s as a POV-Ray 3.7 scene to path, through a temporary file
 * renamed on success (no partial file is ever left). Returns PN_EXIT_OK, or
 * with a message in err: PN_EXIT_USAGE (an image size below 1), PN_EXIT_SCENE
 * (a degenerate camera, a value that is not finite), PN_EXIT_OUTPUT (the file
 * cannot be written) or PN_EXIT_RESOURCE (out of memory). */
int pov_export(const scene *s, const pov_opts *o, const char *path, char *err, size_t errlen);

#endif
