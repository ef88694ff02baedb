/* check.c: the --check summary of a scene. */
#include <math.h>
#include <string.h>

#include "check.h"

/* Prints a number with 6 significant digits (never "-0"). */
static void put_num(FILE *f, double x)
{
	if (x == 0 || fabs(x) < 5e-13)
		x = 0;
	fprintf(f, "%.6g", x);
}

/* Prints a vector as <x, y, z>. */
static void put_v3(FILE *f, v3 v)
{
	fputc('<', f);
	put_num(f, v.x);
	fputs(", ", f);
	put_num(f, v.y);
	fputs(", ", f);
	put_num(f, v.z);
	fputc('>', f);
}

/* Prints a colour as <r, g, b>. */
static void put_rgb(FILE *f, const float c[3])
{
	put_v3(f, v3_make(c[0], c[1], c[2]));
}

/* Prints the object count and the count of each kind, kinds in alphabetical order. */
static void put_objects(const scene *s, FILE *f)
{
	fprintf(f, "objects: %zu\n", s->nobjects);
	const char *done = "";
	for (;;) {
		const char *next = NULL;
		for (size_t i = 0; i < s->nobjects; i++) {
			const char *k = s->objects[i].kind;
			if (strcmp(k, done) > 0 && (!next || strcmp(k, next) < 0))
				next = k;
		}
		if (!next)
			break;
		size_t n = 0, tris = 0;
		for (size_t i = 0; i < s->nobjects; i++)
			if (strcmp(s->objects[i].kind, next) == 0)
				n++, tris += s->objects[i].ntris;
		fprintf(f, "  %s: %zu (%zu triangle%s)\n", next, n, tris, tris == 1 ? "" : "s");
		done = next;
	}
}

/* Prints the materials with the number of triangles of each. */
static void put_materials(const scene *s, FILE *f)
{
	fprintf(f, "materials: %zu\n", s->nmaterials);
	for (size_t m = 0; m < s->nmaterials; m++) {
		size_t n = 0;
		for (size_t i = 0; i < s->ntris; i++)
			n += s->tris[i].material == m;
		const scene_material *mt = &s->materials[m];
		fprintf(f, "  material %zu: pigment ", m + 1);
		put_rgb(f, mt->pigment);
		fputs(", diffuse ", f);
		put_num(f, mt->diffuse);
		fputs(", ambient ", f);
		put_num(f, mt->ambient);
		if (mt->emission[0] != 0 || mt->emission[1] != 0 || mt->emission[2] != 0) {
			fputs(", emission ", f);
			put_rgb(f, mt->emission);
		}
		fprintf(f, " (%zu triangle%s)\n", n, n == 1 ? "" : "s");
	}
}

/* Area of a planar polygon. */
static double polygon_area(const v3 *v, size_t n)
{
	v3 s = { 0, 0, 0 };
	for (size_t i = 0; i < n; i++)
		s = v3_add(s, v3_cross(v[i], v[(i + 1) % n]));
	return 0.5 * v3_len(s);
}

/* Prints one light. */
static void put_light(const scene_light *l, size_t i, FILE *f)
{
	static const char *const kinds[] = { "point", "area", "polygon" };
	fprintf(f, "  light %zu: %s at ", i + 1, kinds[l->kind]);
	put_v3(f, l->centre);
	fputs(", colour ", f);
	put_rgb(f, l->color);
	if (l->kind != SCENE_LIGHT_POINT) {
		fprintf(f, ", %zu vertices, area ", l->nverts);
		put_num(f, polygon_area(l->verts, l->nverts));
		fputs(", normal ", f);
		put_v3(f, l->normal);
		fputs(l->two_sided ? ", two-sided" : ", one-sided", f);
	}
	if (l->kind == SCENE_LIGHT_AREA)
		fprintf(f, ", grid %d x %d%s%s%s", l->n1, l->n2, l->circular ? ", circular" : "",
			l->jitter ? ", jitter" : "", l->orient ? ", orient" : "");
	if (l->adaptive >= 0)
		fprintf(f, ", adaptive %d", l->adaptive);
	if (l->fade_distance > 0 || l->fade_power > 0) {
		fputs(", fade ", f);
		put_num(f, l->fade_distance);
		fputc(' ', f);
		put_num(f, l->fade_power);
	}
	if (l->shadowless)
		fputs(", shadowless", f);
	fputc('\n', f);
}

/* True when t is the identity. */
static bool is_identity(const xf *t)
{
	xf id = xf_identity();
	return memcmp(t, &id, sizeof id) == 0;
}

/* Prints the camera items the scene gave. */
static void put_camera(const scene *s, FILE *f)
{
	const scene_camera *c = &s->camera;
	if (!s->has_camera) {
		fputs("camera: none\n", f);
		return;
	}
	fputs("camera:", f);
	static const char *const names[] = { "location", "look_at", "up", "right", "sky", "angle", "direction" };
	const v3 *vals[] = { &c->location, &c->look_at, &c->up, &c->right, &c->sky, NULL, &c->direction };
	for (int i = 0; i < 7; i++) {
		if (!(c->given & (1u << i)))
			continue;
		fprintf(f, " %s ", names[i]);
		if (vals[i])
			put_v3(f, *vals[i]);
		else
			put_num(f, c->angle);
	}
	if (c->orthographic)
		fputs(" orthographic", f);
	if (!is_identity(&c->transform))
		fputs(" (transformed)", f);
	fputc('\n', f);
}

/* Prints the --check summary. */
void check_print(const scene *s, FILE *f)
{
	put_objects(s, f);
	fprintf(f, "triangles: %zu\n", s->ntris);
	fprintf(f, "degenerate triangles skipped: %zu\n", s->degenerate_tris);
	size_t smooth = 0, no_shadow = 0, no_image = 0;
	for (size_t i = 0; i < s->ntris; i++) {
		smooth += (s->tris[i].flags & SCENE_TRI_SMOOTH) != 0;
		no_shadow += (s->tris[i].flags & SCENE_TRI_NO_SHADOW) != 0;
		no_image += (s->tris[i].flags & SCENE_TRI_NO_IMAGE) != 0;
	}
	fprintf(f, "smooth: %zu, no_shadow: %zu", smooth, no_shadow);
	if (no_image)
		fprintf(f, ", no_image: %zu", no_image); /* only then: scenes without it print as before */
	fputc('\n', f);
	fprintf(f, "vertices: %zu, normals: %zu\n", s->npos, s->nnrm);
	put_materials(s, f);
	fprintf(f, "lights: %zu\n", s->nlights);
	for (size_t i = 0; i < s->nlights; i++)
		put_light(&s->lights[i], i, f);
	put_camera(s, f);
	fputs("background ", f);
	put_rgb(f, s->background);
	fputs(", ambient_light ", f);
	put_rgb(f, s->ambient_light);
	fputs(", assumed_gamma ", f);
	put_num(f, s->assumed_gamma);
	fputc('\n', f);
	v3 lo, hi;
	if (scene_bounds(s, &lo, &hi)) {
		fputs("bounds: ", f);
		put_v3(f, lo);
		fputs(" to ", f);
		put_v3(f, hi);
		fputc('\n', f);
	} else {
		fputs("bounds: empty\n", f);
	}
}
