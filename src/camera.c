/* camera.c: POV-Ray 3.7's perspective and orthographic cameras (see
 * cam_ortho_size for the second). The scene's vectors are combined
 * in POV-Ray's fixed order (right, direction, angle, up, sky, location, then
 * look_at, then the camera's transformations), except that right, unless the
 * scene gives it, takes the image's aspect: |right| = width / height, which is
 * POV-Ray's default 1.33 at 4:3 whatever the length of up. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>

#include "camera.h"

/* Degrees to radians. */
#define CAM_DEG (3.14159265358979323846 / 180)

/* Writes a printf-style message into err (when there is room) and returns -1. */
static int cam_fail(char *err, size_t errlen, const char *fmt, ...)
{
	if (err && errlen) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(err, errlen, fmt, ap);
		va_end(ap);
	}
	return -1;
}

/* True when the squared length of v is a normal double: v is nonzero, and its
 * length and products of it neither overflow nor underflow. */
static bool cam_len_ok(v3 v)
{
	return isnormal(v3_dot(v, v));
}

/* True when the squared distance of point p from the origin is finite. */
static bool cam_point_ok(v3 p)
{
	return isfinite(v3_dot(p, p));
}

/* True when a and b are parallel, whatever their (in range) lengths. */
static bool cam_parallel(v3 a, v3 b)
{
	return v3_len(v3_cross(v3_norm(a), v3_norm(b))) <= 1e-12;
}

/* Checks a vector of the camera (up, right, sky, direction): 0, or -1 with
 * a message. */
static int cam_check_vector(v3 v, const char *name, char *err, size_t errlen)
{
	if (v3_maxabs(v) == 0)
		return cam_fail(err, errlen, "camera %s must not be a zero vector", name);
	if (!cam_len_ok(v))
		return cam_fail(err, errlen, "camera %s is too %s: its squared length is %s the range of numbers",
				name, v3_maxabs(v) > 1 ? "long" : "short", v3_maxabs(v) > 1 ? "beyond" : "below");
	return 0;
}

/* Checks the vectors as written; returns 0 or -1 with a message. */
static int cam_check_input(const scene_camera *sc, char *err, size_t errlen)
{
	bool look = sc->given & SCENE_CAM_LOOK_AT;
	if (!cam_point_ok(sc->location) || (look && !cam_point_ok(sc->look_at)))
		return cam_fail(err, errlen, "camera %s is too far from the origin: its squared distance is beyond "
				"the range of numbers", cam_point_ok(sc->location) ? "look_at" : "location");
	if (cam_check_vector(sc->direction, "direction", err, errlen) || cam_check_vector(sc->up, "up", err, errlen) ||
	    cam_check_vector(sc->right, "right", err, errlen) ||
	    (look && cam_check_vector(sc->sky, "sky", err, errlen)))
		return -1;
	if ((sc->given & SCENE_CAM_ANGLE) && !(sc->angle > 0 && sc->angle < 180))
		return cam_fail(err, errlen, "camera angle must be between 0 and 180 degrees (exclusive), not %g",
				sc->angle);
	if (!look && cam_parallel(sc->up, sc->direction))
		return cam_fail(err, errlen, "camera up must not be parallel to direction");
	return 0;
}

/* True when look_at cannot turn right about sky, sky being along the view
 * from location to look_at: POV-Ray then keeps the right vector it had. */
bool cam_sky_along_view(const scene_camera *sc)
{
	return (sc->given & SCENE_CAM_LOOK_AT) && cam_parallel(sc->sky, v3_sub(sc->look_at, sc->location));
}

/* Sets c's vectors from look_at as POV-Ray does: direction points at it, right
 * is sky x direction, up is direction x right, lengths and handedness kept
 * (right is negated unless (up x direction) . right > 0, so that an up along
 * direction, as in "sky z up z" with the default direction, is no error and
 * leaves right negated, as POV-Ray does). */
static int cam_look_at(cam *c, const scene_camera *sc, char *err, size_t errlen)
{
	double dlen = v3_len(c->dir), ulen = v3_len(c->up), rlen = v3_len(c->right);
	double handedness = v3_dot(v3_cross(v3_norm(c->up), v3_norm(c->dir)), v3_norm(c->right));
	v3 d = v3_sub(sc->look_at, c->org);
	if (!cam_point_ok(d))
		return cam_fail(err, errlen, "camera location and look_at are too far apart: their squared distance "
				"is beyond the range of numbers");
	if (v3_len(d) <= 1e-12 * (v3_maxabs(c->org) + v3_maxabs(sc->look_at)) || v3_len(d) == 0)
		return cam_fail(err, errlen, "camera location and look_at must be different points");
	d = v3_norm(d);
	v3 r = cam_sky_along_view(sc) ? c->right : v3_cross(v3_norm(sc->sky), d);
	r = v3_norm(r);
	v3 u = v3_cross(d, r);
	if (v3_len(u) <= 1e-12)
		return cam_fail(err, errlen, "camera sky is along the view to look_at, and so is right, which "
				"POV-Ray uses instead: the camera has no horizontal direction");
	c->dir = v3_scale(d, dlen);
	c->right = v3_scale(r, handedness > 0 ? rlen : -rlen);
	c->up = v3_scale(v3_norm(u), ulen);
	return 0;
}

/* An orthographic camera's image size, as POV-Ray 3.7 sets it: with angle, or
 * with neither up nor right given, right and up are scaled by the distance
 * from location to look_at (POV-Ray's default look_at <0, 0, 1> when not
 * given) over the direction's length, so that the image spans at look_at what
 * the perspective camera of the same items would; otherwise right and up are
 * the image's size as written. */
static void cam_ortho_size(cam *c, const scene_camera *sc)
{
	if (!(sc->given & SCENE_CAM_ANGLE) && (sc->given & (SCENE_CAM_UP | SCENE_CAM_RIGHT)))
		return;
	v3 at = sc->given & SCENE_CAM_LOOK_AT ? sc->look_at : v3_make(0, 0, 1);
	double k = v3_len(v3_sub(at, sc->location)) / v3_len(c->dir);
	if (k > 0 && isfinite(k)) {
		c->right = v3_scale(c->right, k);
		c->up = v3_scale(c->up, k);
	}
}

/* True when right, up and direction span space (not within rounding of a plane). */
static bool cam_spans(const cam *c)
{
	double det = v3_dot(v3_cross(v3_norm(c->right), v3_norm(c->up)), v3_norm(c->dir));
	return fabs(det) > 1e-12;
}

/* True when the camera's position and vectors are within the range of numbers. */
static bool cam_in_range(const cam *c)
{
	return cam_point_ok(c->org) && cam_len_ok(c->dir) && cam_len_ok(c->up) && cam_len_ok(c->right);
}

/* Sets c up from the scene camera for an image of width x height pixels;
 * returns 0, or -1 with a message in err when the camera is degenerate. */
int cam_init(cam *c, const scene_camera *sc, int width, int height, char *err, size_t errlen)
{
	if (width <= 0 || height <= 0)
		return cam_fail(err, errlen, "image size must be positive, not %d x %d", width, height);
	if (cam_check_input(sc, err, errlen) < 0)
		return -1;
	c->width = width;
	c->height = height;
	c->org = sc->location;
	c->up = sc->up;
	c->right = sc->right;
	if (!(sc->given & SCENE_CAM_RIGHT))
		c->right = v3_scale(v3_norm(sc->right), (double)width / height);
	c->dir = sc->direction;
	if (sc->given & SCENE_CAM_ANGLE)
		c->dir = v3_scale(v3_norm(c->dir), v3_len(c->right) / (2 * tan(sc->angle * CAM_DEG / 2)));
	if (!cam_len_ok(c->dir))
		return cam_fail(err, errlen, "camera angle %g with a right vector %g long gives a direction beyond "
				"the range of numbers", sc->angle, v3_len(c->right));
	if ((sc->given & SCENE_CAM_LOOK_AT) && cam_look_at(c, sc, err, errlen) < 0)
		return -1;
	c->ortho = sc->orthographic;
	if (c->ortho)
		cam_ortho_size(c, sc);
	c->org = xf_point(&sc->transform, c->org);
	c->dir = xf_dir(&sc->transform, c->dir);
	c->up = xf_dir(&sc->transform, c->up);
	c->right = xf_dir(&sc->transform, c->right);
	if (!cam_in_range(c))
		return cam_fail(err, errlen, "camera transforms take it beyond the range of numbers");
	if (!cam_spans(c))
		return cam_fail(err, errlen, "camera right, up and direction must not lie in one plane");
	return 0;
}

/* The ray through image point (px, py), in pixels from the top-left corner
 * ((0.5, 0.5) is the centre of the first pixel); dir is not normalised. */
void cam_ray(const cam *c, double px, double py, v3 *org, v3 *dir)
{
	double x = px / c->width - 0.5, y = 0.5 - py / c->height;
	v3 off = v3_add(v3_scale(c->right, x), v3_scale(c->up, y));
	*org = c->ortho ? v3_add(c->org, off) : c->org;
	*dir = c->ortho ? c->dir : v3_add(c->dir, off);
}
