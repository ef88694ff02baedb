/* tests/camera.c: primary rays of POV-Ray cameras against values worked out
 * by hand from POV-Ray 3.7's camera model (Parse_Camera and CreateCameraRay). */
#include <math.h>
#include <string.h>

#include "camera.h"
#include "tap.h"

/* POV-Ray's default camera, nothing given. */
static scene_camera cam_default(void)
{
	scene_camera sc = { 0 };
	sc.location = v3_make(0, 0, 0);
	sc.direction = v3_make(0, 0, 1);
	sc.up = v3_make(0, 1, 0);
	sc.right = v3_make(1.33, 0, 0);
	sc.sky = v3_make(0, 1, 0);
	sc.transform = xf_identity();
	return sc;
}

/* True when a and b agree to tol in every component. */
static bool v3_near(v3 a, v3 b, double tol)
{
	return fabs(a.x - b.x) <= tol && fabs(a.y - b.y) <= tol && fabs(a.z - b.z) <= tol;
}

/* Checks vector got against want, printing both when they differ. */
static void check_v3(v3 got, v3 want, double tol, const char *what)
{
	if (!v3_near(got, want, tol))
		tap_diag("%s: got <%.17g, %.17g, %.17g> want <%.17g, %.17g, %.17g>", what, got.x, got.y, got.z,
			 want.x, want.y, want.z);
	tap_ok(v3_near(got, want, tol), "%s", what);
}

/* The default camera: right takes the image aspect, rays through pixel centres. */
static void check_default(void)
{
	scene_camera sc = cam_default();
	cam c;
	char err[200] = "";
	tap_ok(cam_init(&c, &sc, 640, 480, err, sizeof err) == 0, "default camera initialises");
	check_v3(c.right, v3_make(4.0 / 3, 0, 0), 1e-15, "default camera: right = 4/3 x for 640x480");
	v3 o, d;
	cam_ray(&c, 0.5, 0.5, &o, &d);
	check_v3(o, v3_make(0, 0, 0), 0, "default camera: origin at location");
	check_v3(d, v3_make(-0.665625, 239.5 / 480, 1), 1e-15, "default camera: first pixel centre");
	cam_ray(&c, 320, 240, &o, &d);
	check_v3(d, v3_make(0, 0, 1), 1e-15, "default camera: image centre along direction");
	tap_ok(cam_init(&c, &sc, 1280, 720, err, sizeof err) == 0, "default camera at 1280x720");
	check_v3(c.right, v3_make(16.0 / 9, 0, 0), 1e-15, "default camera: right = 16/9 x for 1280x720");
	sc.up = v3_make(0, 2, 0);
	sc.given = SCENE_CAM_UP;
	cam_init(&c, &sc, 300, 100, err, sizeof err);
	check_v3(c.right, v3_make(3, 0, 0), 1e-15, "up 2y without right: right = 3 x, the aspect alone");
	check_v3(c.up, v3_make(0, 2, 0), 1e-15, "up 2y without right: up kept 2 long, as POV-Ray keeps it");
}

/* POV-Ray's own pixel mapping (3.7, CreateCameraRay with x += 0.5, y -= 0.5)
 * agrees with cam_ray at every pixel centre of a small image. */
static void check_pixel_centres(void)
{
	scene_camera sc = cam_default();
	cam c;
	cam_init(&c, &sc, 7, 5, NULL, 0);
	int bad = 0;
	for (int j = 0; j < 5; j++)
		for (int i = 0; i < 7; i++) {
			double x = i + 0.5, y = j - 0.5;
			double x0 = x / 7 - 0.5, y0 = ((5 - 1) - y) / 5 - 0.5;
			v3 want = v3_add(c.dir, v3_add(v3_scale(c.right, x0), v3_scale(c.up, y0)));
			v3 o, d;
			cam_ray(&c, i + 0.5, j + 0.5, &o, &d);
			bad += !v3_near(d, want, 1e-15);
		}
	tap_ok(bad == 0, "pixel centres as POV-Ray 3.7 computes them (%d differ)", bad);
}

/* Explicit right: kept as given, whatever the image aspect; right -x mirrors. */
static void check_right(void)
{
	scene_camera sc = cam_default();
	cam c;
	v3 o, d;
	sc.right = v3_make(4.0 / 3, 0, 0);
	sc.given = SCENE_CAM_RIGHT;
	cam_init(&c, &sc, 1280, 720, NULL, 0);
	cam_ray(&c, 1280, 720, &o, &d);
	check_v3(d, v3_make(2.0 / 3, -0.5, 1), 1e-15, "right 4/3 x given at 1280x720: kept, corner ray");
	sc.right = v3_make(-1, 0, 0);
	cam_init(&c, &sc, 100, 100, NULL, 0);
	cam_ray(&c, 0, 50, &o, &d);
	check_v3(d, v3_make(0.5, 0, 1), 1e-15, "right -x: the left image edge looks to +x");

	/* right-handed: location <0,2,-5> look_at <0,1,0> right -4/3 x; handedness
	 * (up x direction) . right < 0, so right = -4/3 * unit(sky x dir) */
	sc = cam_default();
	sc.location = v3_make(0, 2, -5);
	sc.look_at = v3_make(0, 1, 0);
	sc.right = v3_make(-4.0 / 3, 0, 0);
	sc.given = SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT | SCENE_CAM_RIGHT;
	tap_ok(cam_init(&c, &sc, 640, 480, NULL, 0) == 0, "right-handed look_at camera initialises");
	double s26 = sqrt(26.0);
	check_v3(c.dir, v3_make(0, -1 / s26, 5 / s26), 1e-15, "right-handed look_at: direction");
	check_v3(c.right, v3_make(-4.0 / 3, 0, 0), 1e-15, "right-handed look_at: right stays -4/3 x");
	check_v3(c.up, v3_make(0, 5 / s26, 1 / s26), 1e-15, "right-handed look_at: up = dir x unit right");
}

/* look_at with sky: the frame turns around sky, lengths kept. */
static void check_look_at_sky(void)
{
	scene_camera sc = cam_default();
	cam c;
	sc.location = v3_make(5, 0, 0);
	sc.look_at = v3_make(0, 0, 0);
	sc.sky = v3_make(0, 0, 1);
	sc.given = SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT | SCENE_CAM_SKY;
	tap_ok(cam_init(&c, &sc, 400, 200, NULL, 0) == 0, "look_at with sky z initialises");
	tap_ok(!cam_sky_along_view(&sc), "sky z is not along the view along -x");
	check_v3(c.dir, v3_make(-1, 0, 0), 1e-15, "sky z: direction towards look_at, length 1");
	check_v3(c.right, v3_make(0, -2, 0), 1e-15, "sky z: right = 2 * (z x -x) = -2 y");
	check_v3(c.up, v3_make(0, 0, 1), 1e-15, "sky z: up = z");

	/* sky along the view: POV-Ray keeps the given right (here the default x) */
	sc = cam_default();
	sc.location = v3_make(0, 5, 0);
	sc.look_at = v3_make(0, 0, 0);
	sc.given = SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT;
	tap_ok(cam_init(&c, &sc, 100, 100, NULL, 0) == 0, "looking straight down with sky y initialises");
	tap_ok(cam_sky_along_view(&sc), "straight down: sky y is along the view");
	check_v3(c.right, v3_make(1, 0, 0), 1e-15, "straight down: the default right is kept");
	check_v3(c.up, v3_make(0, 0, 1), 1e-15, "straight down: up = -y x x = z");

	/* "sky z up z" before look_at, as right-handed scenes write it: up lies
	 * along the default direction, which look_at replaces; (up x direction)
	 * . right is 0, not > 0, so right comes out negated, as in POV-Ray */
	sc = cam_default();
	sc.location = v3_make(0, -6, 0);
	sc.look_at = v3_make(0, 0, 0);
	sc.sky = sc.up = v3_make(0, 0, 1);
	sc.given = SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT | SCENE_CAM_SKY | SCENE_CAM_UP;
	tap_ok(cam_init(&c, &sc, 400, 300, NULL, 0) == 0, "up along direction before look_at initialises");
	check_v3(c.right, v3_make(4.0 / 3, 0, 0), 1e-15, "up z: right = -(4/3) (z x y) = (4/3) x");
	check_v3(c.up, v3_make(0, 0, 1), 1e-15, "up z: up along direction x right, |up| kept: z");
}

/* angle: the direction's length from |right|; the horizontal field of view is
 * the angle, also after look_at. */
static void check_angle(void)
{
	scene_camera sc = cam_default();
	cam c;
	v3 o, d;
	sc.angle = 90;
	sc.given = SCENE_CAM_ANGLE;
	cam_init(&c, &sc, 800, 600, NULL, 0);
	check_v3(c.dir, v3_make(0, 0, 2.0 / 3), 1e-15, "angle 90 at 800x600: |direction| = (4/3) / (2 tan 45)");
	cam_ray(&c, 0, 300, &o, &d);
	check_v3(d, v3_make(-2.0 / 3, 0, 2.0 / 3), 1e-15, "angle 90: the left edge ray is at 45 degrees");

	sc.location = v3_make(0, 0, -10);
	sc.look_at = v3_make(3, 0, 0);
	sc.angle = 60;
	sc.given = SCENE_CAM_ANGLE | SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT;
	cam_init(&c, &sc, 400, 300, NULL, 0);
	double len = (4.0 / 3) / (2 * tan(30 * 3.14159265358979323846 / 180));
	check_v3(c.dir, v3_scale(v3_norm(v3_make(3, 0, 10)), len), 1e-14, "angle 60 then look_at: direction");
	v3 dl, dr;
	cam_ray(&c, 0, 150, &o, &dl);
	cam_ray(&c, 400, 150, &o, &dr);
	double fov = acos(v3_dot(v3_norm(dl), v3_norm(dr))) * 180 / 3.14159265358979323846;
	tap_close(fov, 60, 1e-12, "angle 60 with look_at: horizontal field of view 60 degrees");
}

/* The camera's transformations apply last, to location and the three vectors. */
static void check_transform(void)
{
	scene_camera sc = cam_default();
	cam c;
	/* rotate <0, 90, 0> (z goes to x), then translate <1, 2, 3> */
	xf t = { { { 0, 0, 1, 1 }, { 0, 1, 0, 2 }, { -1, 0, 0, 3 } } };
	sc.location = v3_make(0, 0, -5);
	sc.transform = t;
	sc.given = SCENE_CAM_LOCATION;
	cam_init(&c, &sc, 640, 480, NULL, 0);
	check_v3(c.org, v3_make(-4, 2, 3), 1e-15, "transform: location rotated then translated");
	check_v3(c.dir, v3_make(1, 0, 0), 1e-15, "transform: direction rotated, not translated");
	check_v3(c.right, v3_make(0, 0, -4.0 / 3), 1e-15, "transform: right rotated");
	check_v3(c.up, v3_make(0, 1, 0), 1e-15, "transform: up kept");
}

/* A far camera within the range of doubles works: location 1e150 away,
 * looking back at the origin with its default vectors. */
static void check_far(void)
{
	scene_camera sc = cam_default();
	cam c;
	v3 o, d;
	sc.location = v3_make(0, 0, -1e150);
	sc.look_at = v3_make(0, 0, 0);
	sc.given = SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT;
	tap_ok(cam_init(&c, &sc, 64, 64, NULL, 0) == 0, "a camera 1e150 away initialises");
	cam_ray(&c, 32, 32, &o, &d);
	check_v3(d, v3_make(0, 0, 1), 1e-15, "far camera: the centre ray points at the origin");
}

/* Degenerate cameras are refused with a message. */
static void check_degenerate(void)
{
	struct {
		const char *what;
		scene_camera sc;
		int w, h;
	} cases[16];
	int n = 0;
	for (int i = 0; i < 16; i++)
		cases[i].sc = cam_default(), cases[i].w = 64, cases[i].h = 48;
	cases[n].what = "look_at equal to location";
	cases[n].sc.location = cases[n].sc.look_at = v3_make(1, 2, 3);
	cases[n++].sc.given = SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT;
	cases[n].what = "up parallel to direction";
	cases[n++].sc.up = v3_make(0, 0, 2);
	cases[n].what = "zero direction";
	cases[n++].sc.direction = v3_make(0, 0, 0);
	cases[n].what = "zero up";
	cases[n++].sc.up = v3_make(0, 0, 0);
	cases[n].what = "zero right";
	cases[n].sc.right = v3_make(0, 0, 0);
	cases[n++].sc.given = SCENE_CAM_RIGHT;
	const double angles[] = { 0, 180, -10, NAN };
	for (int k = 0; k < 4; k++) {
		cases[n].what = "angle outside (0, 180)";
		cases[n].sc.angle = angles[k];
		cases[n++].sc.given = SCENE_CAM_ANGLE;
	}
	cases[n].what = "a flattening transformation (scale <1, 1, 0>)";
	cases[n++].sc.transform.m[2][2] = 0;
	cases[n].what = "an empty image";
	cases[n++].w = 0;
	cases[n].what = "a non-finite location";
	cases[n++].sc.location = v3_make(INFINITY, 0, 0);
	cases[n].what = "a location whose squared distance overflows";
	cases[n++].sc.location = v3_make(0, 0, -1e300);
	cases[n].what = "a direction whose squared length underflows";
	cases[n++].sc.direction = v3_make(0, 0, 1e-200);
	cases[n].what = "an up whose squared length overflows";
	cases[n++].sc.up = v3_make(0, 1e200, 0);
	cases[n].what = "a translation past the doubles";
	cases[n++].sc.transform.m[0][3] = INFINITY;
	for (int i = 0; i < n; i++) {
		cam c;
		char err[200] = "";
		int rc = cam_init(&c, &cases[i].sc, cases[i].w, cases[i].h, err, sizeof err);
		tap_ok(rc == -1 && err[0] != 0, "refused: %s (%s)", cases[i].what, err);
	}
}

/* orthographic: parallel rays from the image plane; without up and right
 * (or with angle) the image spans at look_at what the perspective camera
 * would, otherwise right and up are its size, as in POV-Ray. */
static void check_orthographic(void)
{
	scene_camera sc = cam_default();
	cam c;
	v3 o, d;
	sc.orthographic = true;
	sc.location = v3_make(0, 0, -5);
	sc.look_at = v3_make(0, 0, 0);
	sc.given = SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT;
	tap_ok(cam_init(&c, &sc, 400, 300, NULL, 0) == 0 && c.ortho, "orthographic initialises");
	check_v3(c.right, v3_make(20.0 / 3, 0, 0), 1e-14, "orthographic: right = (4/3) * 5 (look_at 5 away)");
	check_v3(c.up, v3_make(0, 5, 0), 1e-14, "orthographic: up = 5");
	cam_ray(&c, 0, 0, &o, &d);
	check_v3(o, v3_make(-10.0 / 3, 2.5, -5), 1e-14, "orthographic: the corner ray starts at the corner");
	check_v3(d, v3_make(0, 0, 1), 1e-15, "orthographic: ... along direction");
	sc.angle = 90;
	sc.given |= SCENE_CAM_ANGLE;
	cam_init(&c, &sc, 400, 300, NULL, 0);
	check_v3(c.right, v3_make(10, 0, 0), 1e-14, "orthographic angle 90: right = 2 * 5 * tan 45");
	sc.right = v3_make(2, 0, 0);
	sc.up = v3_make(0, 1.5, 0);
	sc.given = SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT | SCENE_CAM_RIGHT | SCENE_CAM_UP;
	cam_init(&c, &sc, 400, 300, NULL, 0);
	check_v3(c.right, v3_make(2, 0, 0), 1e-15, "orthographic with right and up: right as written");
	check_v3(c.up, v3_make(0, 1.5, 0), 1e-15, "orthographic with right and up: up as written");
}

int main(void)
{
	check_default();
	check_pixel_centres();
	check_right();
	check_look_at_sky();
	check_angle();
	check_transform();
	check_far();
	check_degenerate();
	check_orthographic();
	return tap_done();
}
