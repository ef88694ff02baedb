/* tests/pov/export.c: pov_export on a scene built by hand: meshes per class,
 * the camera's vectors read back bit for bit, every kind of light in both
 * light models, and errors that leave no file behind. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "camera.h"
#include "pov.h"
#include "status.h"
#include "../tap.h"

#define PI 3.14159265358979323846

/* The hand-built scene and the arrays it points into. */
typedef struct fixture {
	scene s;
	v3 pos[16], nrm[4];
	scene_tri tris[8];
	scene_material mats[2];
	scene_light lights[4];
	v3 sq[4], para[4], tri[3];
	char *dir;
} fixture;

/* A flat triangle of material m with the given flags. */
static scene_tri flat_tri(uint32_t a, uint32_t b, uint32_t c, uint32_t m, uint32_t flags)
{
	return (scene_tri){ { a, b, c }, { SCENE_NONE, SCENE_NONE, SCENE_NONE }, m, 0, flags };
}

/* The floor (two triangles), a smooth triangle and a no_shadow triangle. */
static void fixture_geometry(fixture *f)
{
	v3 p[] = { { -5, 0, -5 }, { -5, 0, 5 }, { 5, 0, 5 }, { 5, 0, -5 },
		   { 0, 0.5, 0 }, { 1, 0.5, 0 }, { 0, 1.5, 0.1 },
		   { -2, 0.2, 1 }, { -1, 0.2, 1 }, { -1.5, 1.2, 1 } };
	memcpy(f->pos, p, sizeof p);
	f->s.npos = sizeof p / sizeof p[0];
	f->nrm[0] = v3_make(0, 0, -1), f->nrm[1] = v3_norm(v3_make(0.2, 0, -1));
	f->nrm[2] = v3_norm(v3_make(0, 0.3, -1));
	f->s.nnrm = 3;
	f->tris[0] = flat_tri(0, 1, 2, 0, 0);
	f->tris[1] = flat_tri(0, 2, 3, 0, 0);
	f->tris[2] = (scene_tri){ { 4, 5, 6 }, { 0, 1, 2 }, 1, 1, SCENE_TRI_SMOOTH };
	f->tris[3] = flat_tri(7, 8, 9, 1, SCENE_TRI_NO_SHADOW);
	f->s.ntris = 4;
	f->mats[0] = (scene_material){ .pigment = { 0.8f, 0.8f, 0.8f }, .diffuse = 1, .ambient = 0 };
	f->mats[1] = (scene_material){ .pigment = { 0.8f, 0.3f, 0.2f }, .diffuse = 0.6f, .ambient = 0.1f };
	f->s.nmaterials = 2;
}

/* An area light over the floor: a 1 x 1 square at height 4, 9 x 9. */
static void fixture_area_light(fixture *f)
{
	v3 c = { 0, 4, 0 }, a1 = { 1, 0, 0 }, a2 = { 0, 0, 1 };
	for (int k = 0; k < 4; k++)
		f->sq[k] = v3_madd(v3_madd(c, a1, (k == 1 || k == 2) ? 0.5 : -0.5), a2, k >= 2 ? 0.5 : -0.5);
	f->lights[0] = (scene_light){ .kind = SCENE_LIGHT_AREA, .color = { 2, 2, 2 }, .centre = c,
				      .verts = f->sq, .nverts = 4, .normal = { 0, -1, 0 }, .two_sided = true,
				      .axis1 = a1, .axis2 = a2, .n1 = 9, .n2 = 9, .adaptive = 1, .jitter = true };
}

/* A one-sided parallelogram polygon light, a triangle light and a point light. */
static void fixture_other_lights(fixture *f)
{
	v3 para[] = { { 2, 3, 0 }, { 3, 3, 0 }, { 3.5, 3, 1 }, { 2.5, 3, 1 } };
	v3 tri[] = { { -3, 3, 0 }, { -2, 3, 0 }, { -2, 3, 1 } };
	memcpy(f->para, para, sizeof para);
	memcpy(f->tri, tri, sizeof tri);
	f->lights[1] = (scene_light){ .kind = SCENE_LIGHT_POLYGON, .color = { 1, 0.5f, 0.25f },
				      .centre = { 2.75, 3, 0.5 }, .verts = f->para, .nverts = 4,
				      .normal = { 0, -1, 0 }, .n1 = 1, .n2 = 1, .adaptive = -1 };
	f->lights[2] = (scene_light){ .kind = SCENE_LIGHT_POLYGON, .color = { 1, 1, 1 },
				      .centre = { -7.0 / 3, 3, 1.0 / 3 }, .verts = f->tri, .nverts = 3,
				      .normal = { 0, -1, 0 }, .two_sided = true, .n1 = 1, .n2 = 1, .adaptive = -1 };
	f->lights[3] = (scene_light){ .kind = SCENE_LIGHT_POINT, .color = { 0.5f, 0.5f, 0.5f },
				      .centre = { 1, 6, -2 }, .n1 = 1, .n2 = 1, .adaptive = -1,
				      .fade_distance = 3, .fade_power = 2 };
	f->s.nlights = 4;
}

/* Builds the scene, with a camera that uses look_at, sky and angle. */
static void fixture_init(fixture *f, char *dir)
{
	memset(f, 0, sizeof *f);
	f->s.pos = f->pos, f->s.nrm = f->nrm, f->s.tris = f->tris, f->s.materials = f->mats;
	f->s.lights = f->lights;
	fixture_geometry(f);
	fixture_area_light(f);
	fixture_other_lights(f);
	f->s.ambient_light[0] = f->s.ambient_light[1] = f->s.ambient_light[2] = 1;
	f->s.background[2] = 0.25f;
	f->s.has_camera = true;
	f->s.camera = (scene_camera){ .location = { 0.3, 3, -6 }, .direction = { 0, 0, 1 }, .up = { 0, 1, 0 },
				      .right = { 1.33, 0, 0 }, .sky = { 0.1, 1, 0 }, .look_at = { 0, 0.5, 0 },
				      .angle = 45, .transform = xf_identity(),
				      .given = SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT | SCENE_CAM_SKY |
					       SCENE_CAM_ANGLE };
	f->dir = dir;
}

/* Reads a whole file into a new string (NULL when it cannot). */
static char *slurp(const char *path)
{
	FILE *fp = fopen(path, "rb");
	if (!fp)
		return NULL;
	fseek(fp, 0, SEEK_END);
	long n = ftell(fp);
	rewind(fp);
	char *s = malloc((size_t)n + 1);
	if (s && fread(s, 1, (size_t)n, fp) != (size_t)n)
		free(s), s = NULL;
	if (s)
		s[n] = 0;
	fclose(fp);
	return s;
}

/* How many times needle occurs in hay. */
static int occurrences(const char *hay, const char *needle)
{
	int n = 0;
	for (const char *p = hay; (p = strstr(p, needle)); p += strlen(needle))
		n++;
	return n;
}

/* How many entries the directory holds besides . and .. */
static int dir_entries(const char *dir)
{
	DIR *d = opendir(dir);
	int n = 0;
	for (struct dirent *e; d && (e = readdir(d));)
		n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
	if (d)
		closedir(d);
	return n;
}

/* Exports the fixture into dir/name; the exit code. */
static int export_to(fixture *f, const char *name, int samples, bool povray_model, char *path, size_t n)
{
	char err[512];
	snprintf(path, n, "%s/%s", f->dir, name);
	pov_opts o = { 160, 90, samples, povray_model };
	int rc = pov_export(&f->s, &o, path, err, sizeof err);
	if (rc != PN_EXIT_OK)
		tap_diag("export %s: %s", name, err);
	return rc;
}

/* Reads the vector after "\t<key> <" in text; false when it is not there. */
static bool read_vec(const char *text, const char *key, v3 *v)
{
	char pat[64];
	snprintf(pat, sizeof pat, "\n\t%s <", key);
	const char *p = strstr(text, pat);
	return p && sscanf(p + strlen(pat), "%lf, %lf, %lf>", &v->x, &v->y, &v->z) == 3;
}

/* True when a and b are the same doubles. */
static bool same_vec(v3 a, v3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

/* The camera is written as cam_init's vectors, exactly. */
static void test_camera(fixture *f, const char *text)
{
	char err[256];
	cam c;
	v3 loc, dir, right, up;
	int ok = cam_init(&c, &f->s.camera, 160, 90, err, sizeof err) == 0;
	ok = ok && read_vec(text, "location", &loc) && read_vec(text, "direction", &dir) &&
	     read_vec(text, "right", &right) && read_vec(text, "up", &up);
	tap_ok(ok, "the camera's four vectors are in the file");
	tap_ok(ok && same_vec(loc, c.org) && same_vec(dir, c.dir) && same_vec(right, c.right) &&
		       same_vec(up, c.up),
	       "they read back bit for bit as penumbra's primary-ray camera");
	tap_ok(strstr(text, "image_width * 90 != image_height * 160") != NULL,
	       "a render at another aspect is warned about");
}

/* Meshes: one per (material, no_shadow, smooth) class, with the right blocks. */
static void test_meshes(const char *text)
{
	tap_ok(occurrences(text, "\nmesh2 {") == 3, "three mesh2: floor, smooth triangle, no_shadow triangle");
	tap_ok(occurrences(text, "normal_vectors {\n\t\t3,") == 1 && occurrences(text, "normal_indices") == 1,
	       "the smooth triangle alone has its three normals");
	tap_ok(occurrences(text, "\tno_shadow\n") == 1, "no_shadow is kept");
	tap_ok(strstr(text, "vertex_vectors {\n\t\t4,\n\t\t<-5, 0, -5>") != NULL,
	       "the floor's mesh holds its own four vertices");
	tap_ok(strstr(text, "pigment { color rgb <0.8, 0.3, 0.2> }\n\tfinish { ambient 0.1 diffuse 0.6 }") != NULL,
	       "materials become textures with their finish");
	tap_ok(strstr(text, "assumed_gamma 1.0") && strstr(text, "background { color rgb <0, 0, 0.25> }"),
	       "gamma and background");
}

/* Lights as written (the povray light model). */
static void test_lights_povray(const char *text)
{
	tap_ok(strstr(text, "area_light <1, 0, 0>, <0, 0, 1>, 9, 9\n\tadaptive 1\n\tjitter\n}") != NULL,
	       "the area light keeps its grid, adaptive and jitter");
	tap_ok(strstr(text, "area_light <1, 0, 0>, <0.5, 0, 1>, 9, 9\n") != NULL,
	       "the parallelogram light is an area light along its edges");
	tap_ok(occurrences(text, "radius 90 falloff 90 tightness 0") == 1,
	       "the one-sided light shines on its front only (a spotlight of tightness 0)");
	tap_ok(strstr(text, "// polygon_light of 3 vertices: ") != NULL,
	       "the triangle light becomes a cluster of point lights");
	tap_ok(strstr(text, "<1, 6, -2>\n\tcolor rgb <0.5, 0.5, 0.5>\n\tfade_distance 3 fade_power 2\n}") != NULL,
	       "the point light keeps its colour and fading");
}

/* The number inside "%zu point lights", or -1. */
static int cluster_size(const char *text)
{
	const char *p = strstr(text, "// polygon_light of 3 vertices: ");
	int n = -1;
	if (p)
		sscanf(p + strlen("// polygon_light of 3 vertices: "), "%d", &n);
	return n;
}

/* The triangle light's cluster: about half the grid's cells, colour 1/k each. */
static void test_cluster(const char *text)
{
	int k = cluster_size(text);
	tap_ok(k >= 36 && k <= 45, "the cluster covers about half a 9 x 9 grid (%d points)", k);
	const char *p = strstr(text, "// polygon_light of 3 vertices: ");
	double c = 0;
	const char *q = p ? strstr(p, "color rgb <") : NULL;
	if (q)
		sscanf(q + strlen("color rgb <"), "%lf", &c);
	tap_close(c * k, 1.0, 1e-12, "the cluster's colours add up to the light's");
}

/* Lights approximating the physical model: colour L A / pi / (2 f^2), 1/d^2
 * fading, the emitter's cosine as spotlights. */
static void test_lights_physical(fixture *f, const char *text)
{
	const char *p = strstr(text, "// area_light");
	double c = 0, fd = 0;
	const char *q = p ? strstr(p, "color rgb <") : NULL, *r = p ? strstr(p, "fade_distance ") : NULL;
	if (q)
		sscanf(q + strlen("color rgb <"), "%lf", &c);
	if (r)
		sscanf(r + strlen("fade_distance "), "%lf", &fd);
	tap_close(fd, 1e-6 * sqrt(202.25), 1e-12, "physical: fade_distance is 1e-6 of the scene's size");
	tap_close(c * 2 * fd * fd, 2.0 * 1.0 / PI, 1e-9, "physical: area light colour is L A / pi over 2 f^2");
	tap_ok(p && strstr(p, "spotlight point_at <0, 3, 0> radius 90 falloff 90 tightness 1") != NULL,
	       "physical: the emitter's cosine is a spotlight of tightness 1 towards the floor");
	tap_ok(p && !strstr(p, "point_at <0, 5, 0>"), "... with no light upwards, where there is no geometry");
	(void)f;
}

/* An export with --pov-samples N sets every grid to N x N. */
static void test_samples(fixture *f)
{
	char path[1024];
	int rc = export_to(f, "five.pov", 5, true, path, sizeof path);
	char *text = rc == PN_EXIT_OK ? slurp(path) : NULL;
	tap_ok(text && strstr(text, "<0, 0, 1>, 5, 5\n") && strstr(text, "<0.5, 0, 1>, 5, 5\n"),
	       "--pov-samples 5 gives both area lights a 5 x 5 grid");
	tap_ok(text && cluster_size(text) >= 9 && cluster_size(text) <= 15, "and the cluster a 5 x 5 one");
	free(text);
}

/* Errors: no file is left, not even the temporary one. */
static void test_errors(fixture *f)
{
	char path[1024], err[512];
	pov_opts o = { 160, 90, 0, true };
	snprintf(path, sizeof path, "%s/missing/x.pov", f->dir);
	int before = dir_entries(f->dir);
	tap_ok(pov_export(&f->s, &o, path, err, sizeof err) == PN_EXIT_OUTPUT && strstr(err, "missing/x.pov"),
	       "a missing directory is an output error naming the file");
	f->pos[5].y = NAN;
	snprintf(path, sizeof path, "%s/nan.pov", f->dir);
	tap_ok(pov_export(&f->s, &o, path, err, sizeof err) == PN_EXIT_SCENE, "a NaN vertex is a scene error");
	tap_ok(access(path, F_OK) != 0 && dir_entries(f->dir) == before, "and leaves no file behind");
	f->pos[5].y = 0.5;
	o.width = 0;
	tap_ok(pov_export(&f->s, &o, path, err, sizeof err) == PN_EXIT_USAGE, "an image of width 0 is refused");
}

/* Runs the povray-model and physical-model exports and their checks. */
static void test_models(fixture *f)
{
	char path[1024];
	int rc = export_to(f, "scene.pov", 0, true, path, sizeof path);
	tap_ok(rc == PN_EXIT_OK, "the scene exports");
	char *text = slurp(path);
	tap_ok(text && strncmp(text, "// POV-Ray 3.7 scene", 20) == 0 && strstr(text, "\n#version 3.7;\n"),
	       "as a POV-Ray 3.7 scene");
	if (text) {
		test_camera(f, text);
		test_meshes(text);
		test_lights_povray(text);
		test_cluster(text);
	}
	free(text);
	rc = export_to(f, "physical.pov", 0, false, path, sizeof path);
	text = rc == PN_EXIT_OK ? slurp(path) : NULL;
	tap_ok(text != NULL, "the physical-model export is written");
	if (text)
		test_lights_physical(f, text);
	free(text);
}

/* Removes the files the tests wrote and the directory. */
static void cleanup(const char *dir)
{
	const char *names[] = { "scene.pov", "physical.pov", "five.pov" };
	char path[1024];
	for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
		snprintf(path, sizeof path, "%s/%s", dir, names[i]);
		unlink(path);
	}
	rmdir(dir);
}

int main(void)
{
	char dir[] = "pov-export-test.XXXXXX";
	if (!mkdtemp(dir)) {
		perror("mkdtemp");
		return 1;
	}
	static fixture f;
	fixture_init(&f, dir);
	test_models(&f);
	test_samples(&f);
	test_errors(&f);
	cleanup(dir);
	return tap_done();
}
