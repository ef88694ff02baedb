/* camera.h: POV-Ray's perspective and orthographic cameras turned into primary rays [cam_]. */
#ifndef PENUMBRA_CAMERA_H
#define PENUMBRA_CAMERA_H

#include "scene.h"

/* A ready camera: a ray through image point (px, py) has origin org and
 * direction dir + (px/width - 0.5) * right + (0.5 - py/height) * up; an
 * orthographic one has origin org + (px/width - 0.5) * right + (0.5 -
 * py/height) * up and direction dir. */
typedef struct cam {
	v3 org, dir, right, up;
	int width, height;
	bool ortho;
} cam;

/* Sets c up from the scene camera for an image of width x height pixels;
 * returns 0, or -1 with a message in err when the camera is degenerate. */
int cam_init(cam *c, const scene_camera *sc, int width, int height, char *err, size_t errlen);
/* True when look_at cannot turn right about sky, sky being along the view
 * from location to look_at: POV-Ray then keeps the right vector it had. */
bool cam_sky_along_view(const scene_camera *sc);
/* The ray through image point (px, py), in pixels from the top-left corner
 * ((0.5, 0.5) is the centre of the first pixel); dir is not normalised. */
void cam_ray(const cam *c, double px, double py, v3 *org, v3 *dir);

#endif
