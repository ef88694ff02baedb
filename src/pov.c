/* pov.c: export of a scene as a POV-Ray 3.7 scene of the same image.
 *
 * The file is written in this order: a header comment, #version, global
 * settings, background, camera, one texture per material, one mesh2 per
 * (material, no_image, no_shadow, smooth) class of triangles, and the lights. Numbers are
 * written with digits enough to read back as the same double (or float),
 * so POV-Ray sees penumbra's geometry and camera bit for bit.
 *
 * Lights, with light_model_povray (what --light-model povray renders):
 *   point light        light_source { <c> color rgb C [shadowless] [fade] }
 *   area_light         light_source { <c> color rgb C area_light A1, A2, N1, N2
 *                      [adaptive n] [jitter] [circular] [orient] [shadowless] [fade] }
 *   polygon_light      a parallelogram becomes an area light with axes along
 *                      two edges and a POV_POLYGON_GRID (or --pov-samples) grid;
 *                      a one-sided one is a spotlight of tightness 0 and radius
 *                      and falloff 90 pointing along its normal, which POV-Ray
 *                      turns off for points behind the light's plane (decided at
 *                      the centre, as light_faces does). Any other polygon
 *                      becomes a cluster of point lights at the cell centres of
 *                      a grid over it that fall inside, each 1/k of the colour:
 *                      an approximation whose shadow fraction is the share of
 *                      unblocked points, but whose cosine is taken per point.
 * Without light_model_povray the lights approximate penumbra's physical model
 * (a Lambertian emitter of radiance L and area A seen by a receiver of
 * reflectance rho = pigment * diffuse gives rho / pi * L * integral of
 * cos cos' / r^2): each light gets the colour L * A / pi, inverse-square falloff
 * by fade_power 2 with a fade_distance f of POV_FADE_FRACTION of the scene's
 * size (POV-Ray's 2 / (1 + (d/f)^2) is 2 f^2 / d^2 to a relative error of
 * (f/d)^2, so the colour is divided by 2 f^2), and the emitter's cosine by a
 * spotlight of tightness 1 pointing along the normal (and a second one back to
 * back when a two-sided light has geometry behind it). Cosines and distance
 * are then those of the light's centre, so the match is close only where the
 * light looks small. A point light of intensity I gets I / pi and the same
 * falloff, which is exact to (f/d)^2.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "camera.h"
#include "polygon.h"
#include "pov.h"
#include "status.h"

#define POV_POLYGON_GRID 9      /* grid side of a polygon light without --pov-samples */
#define POV_FADE_FRACTION 1e-6  /* physical model: fade_distance over the scene's size */
#define POV_MAX_GRID 1024       /* largest grid side POV-Ray is asked for */
#define POV_CLUSTER_MAX_GRID 32 /* largest grid side of a point-light cluster */

/* The output file and what went wrong while writing it. */
typedef struct pov_out {
	FILE *f;
	bool nonfinite; /* a NaN or an infinity was about to be written */
} pov_out;

/* How a light is written: its frame, grid, colour and the spotlights it needs. */
typedef struct pov_light_form {
	v3 centre, axis1, axis2, normal;
	int n1, n2;
	double color[3];
	bool spot;        /* written as spotlight(s) along the normal */
	double tightness; /* 0: on/off by side; 1: the emitter's cosine */
	bool front, back; /* spotlight: one along +normal, one along -normal */
	bool fade;        /* writes fade_distance / fade_power */
	double fade_distance, fade_power;
} pov_light_form;

/* Writes a double that reads back exactly: with 15 digits when they are
 * enough (most numbers written in a scene), else with 17. */
static void pov_num(pov_out *o, double v)
{
	char buf[40];
	if (!isfinite(v)) {
		o->nonfinite = true;
		v = 0;
	}
	snprintf(buf, sizeof buf, "%.15g", v);
	if (strtod(buf, NULL) != v)
		snprintf(buf, sizeof buf, "%.17g", v);
	fputs(buf, o->f);
}

/* Writes a float with the fewest digits (6 to 9) that read back to the same float. */
static void pov_float(pov_out *o, float v)
{
	char buf[40];
	if (!isfinite(v)) {
		o->nonfinite = true;
		v = 0;
	}
	for (int prec = 6; prec <= 9; prec++) {
		snprintf(buf, sizeof buf, "%.*g", prec, (double)v);
		if (strtof(buf, NULL) == v)
			break;
	}
	fputs(buf, o->f);
}

/* Writes a vector as <x, y, z>. */
static void pov_vec(pov_out *o, v3 v)
{
	fputc('<', o->f);
	pov_num(o, v.x);
	fputs(", ", o->f);
	pov_num(o, v.y);
	fputs(", ", o->f);
	pov_num(o, v.z);
	fputc('>', o->f);
}

/* Writes a float colour as rgb <r, g, b>. */
static void pov_rgb(pov_out *o, const float c[3])
{
	fputs("rgb <", o->f);
	for (int i = 0; i < 3; i++) {
		if (i)
			fputs(", ", o->f);
		pov_float(o, c[i]);
	}
	fputc('>', o->f);
}

/* Writes a double colour as rgb <r, g, b>. */
static void pov_rgb_d(pov_out *o, const double c[3])
{
	fputs("rgb ", o->f);
	pov_vec(o, v3_make(c[0], c[1], c[2]));
}

/* The last component of a path (the file name). */
static const char *pov_basename(const char *path)
{
	const char *slash = strrchr(path, '/');
	return slash ? slash + 1 : path;
}

/* Writes the header comment, #version, global settings and the background. */
static void pov_write_header(pov_out *o, const scene *s, const pov_opts *po)
{
	fputs("// POV-Ray 3.7 scene exported by penumbra", o->f);
	if (s->has_camera && s->camera.loc.file)
		fprintf(o->f, " from %s", pov_basename(s->camera.loc.file));
	fprintf(o->f, ", lights for penumbra's %s light model.\n",
		po->light_model_povray ? "povray" : "physical");
	fprintf(o->f, "// Render: povray +W%d +H%d -A +WT2 -D +Oout.png FILE.pov\n", po->width, po->height);
	fputs("// (+FE writes a linear OpenEXR image; PNG output is sRGB-encoded, as penumbra's.)\n",
	      o->f);
	fputs("#version 3.7;\n\nglobal_settings {\n\tassumed_gamma 1.0\n\tambient_light ", o->f);
	pov_rgb(o, s->ambient_light);
	fputs("\n}\n\nbackground { color ", o->f);
	pov_rgb(o, s->background);
	fputs(" }\n\n", o->f);
}

/* Writes the scene's camera as written, as a comment. */
static void pov_write_camera_source(pov_out *o, const scene_camera *sc)
{
	static const char *names[] = { "location", "look_at", "up", "right", "sky", "angle", "direction" };
	fputs("// The scene's camera:", o->f);
	for (int i = 0; i < 7; i++) {
		if (!(sc->given & (1u << i)))
			continue;
		fprintf(o->f, " %s ", names[i]);
		if (i == 5)
			pov_num(o, sc->angle);
		else
			pov_vec(o, i == 0 ? sc->location : i == 1 ? sc->look_at : i == 2 ? sc->up :
				   i == 3 ? sc->right : i == 4 ? sc->sky : sc->direction);
	}
	fputs("\n// written below as the vectors penumbra shoots its primary rays with.\n", o->f);
}

/* Writes penumbra's primary-ray camera: POV-Ray's perspective camera shoots
 * direction + (x/W - 1/2) right + (1/2 - y/H) up, the same rays as cam_ray;
 * its orthographic one, given up and right and no angle, shoots direction
 * from location + (x/W - 1/2) right + (1/2 - y/H) up, as cam_ray does too. */
static void pov_write_camera(pov_out *o, const scene *s, const cam *c)
{
	pov_write_camera_source(o, &s->camera);
	fprintf(o->f, "camera {\n\t%s\n\tlocation ", c->ortho ? "orthographic" : "perspective");
	pov_vec(o, c->org);
	fputs("\n\tdirection ", o->f);
	pov_vec(o, c->dir);
	fputs("\n\tright ", o->f);
	pov_vec(o, c->right);
	fputs("\n\tup ", o->f);
	pov_vec(o, c->up);
	fputs("\n}\n", o->f);
	fprintf(o->f, "#if (image_width * %d != image_height * %d)\n"
		"\t#warning \"this camera was exported for %d x %d pixels: other sizes change the aspect\"\n"
		"#end\n\n", c->height, c->width, c->width, c->height);
}

/* Writes one #declare'd texture per material. */
static void pov_write_materials(pov_out *o, const scene *s)
{
	for (size_t i = 0; i < s->nmaterials; i++) {
		const scene_material *m = &s->materials[i];
		fprintf(o->f, "#declare Penumbra_Texture_%zu = texture {\n\tpigment { color ", i);
		pov_rgb(o, m->pigment);
		fputs(" }\n\tfinish { ambient ", o->f);
		pov_float(o, m->ambient);
		fputs(" diffuse ", o->f);
		pov_float(o, m->diffuse);
		if (m->emission[0] != 0 || m->emission[1] != 0 || m->emission[2] != 0) {
			fputs(" emission ", o->f);
			pov_rgb(o, m->emission);
		}
		fputs(" }\n}\n", o->f);
	}
	if (s->nmaterials)
		fputc('\n', o->f);
}

/* True when the triangle has three valid shading normals. */
static bool pov_tri_smooth(const scene *s, const scene_tri *t)
{
	return (t->flags & SCENE_TRI_SMOOTH) && t->n[0] < s->nnrm && t->n[1] < s->nnrm && t->n[2] < s->nnrm;
}

/* The class of a triangle: triangles of one class share one mesh2. */
static uint64_t pov_tri_class(const scene *s, const scene_tri *t)
{
	uint64_t smooth = pov_tri_smooth(s, t) ? 1 : 0;
	uint64_t shadow = t->flags & SCENE_TRI_NO_SHADOW ? 1 : 0;
	uint64_t image = t->flags & SCENE_TRI_NO_IMAGE ? 1 : 0;
	return (uint64_t)t->material << 3 | image << 2 | shadow << 1 | smooth;
}

/* A triangle with its class, for sorting triangles into meshes. */
typedef struct pov_key {
	uint64_t cls;
	size_t tri;
} pov_key;

/* Orders keys by class, then by triangle index (a deterministic order). */
static int pov_key_cmp(const void *a, const void *b)
{
	const pov_key *x = a, *y = b;
	if (x->cls != y->cls)
		return x->cls < y->cls ? -1 : 1;
	return x->tri < y->tri ? -1 : x->tri > y->tri;
}

/* Gives index idx a local number in the mesh being written unless it has one:
 * map[idx] (SCENE_NONE while unnumbered) gets it, used[] lists the numbered
 * global indices in order. Returns the new count of used[]. */
static size_t pov_number(uint32_t *map, uint32_t *used, size_t used_n, uint32_t idx)
{
	if (map[idx] == SCENE_NONE) {
		map[idx] = (uint32_t)used_n;
		used[used_n++] = idx;
	}
	return used_n;
}

/* Scratch arrays for writing the meshes. */
typedef struct pov_mesh_buf {
	uint32_t *vmap, *vused, *nmap, *nused;
} pov_mesh_buf;

/* Writes a vector list block (vertex_vectors or normal_vectors). */
static void pov_write_vectors(pov_out *o, const char *name, const v3 *src, const uint32_t *used, size_t n)
{
	fprintf(o->f, "\t%s {\n\t\t%zu", name, n);
	for (size_t i = 0; i < n; i++) {
		fputs(",\n\t\t", o->f);
		pov_vec(o, src[used[i]]);
	}
	fputs("\n\t}\n", o->f);
}

/* Writes an index list block (face_indices or normal_indices) of the keys'
 * triangles, through map; normals when nrm is true. */
static void pov_write_indices(pov_out *o, const char *name, const scene *s, const pov_key *k, size_t n,
			      const uint32_t *map, bool nrm)
{
	fprintf(o->f, "\t%s {\n\t\t%zu", name, n);
	for (size_t i = 0; i < n; i++) {
		const scene_tri *t = &s->tris[k[i].tri];
		const uint32_t *idx = nrm ? t->n : t->v;
		fprintf(o->f, ",\n\t\t<%u, %u, %u>", map[idx[0]], map[idx[1]], map[idx[2]]);
	}
	fputs("\n\t}\n", o->f);
}

/* Clears the local numbering of a mesh's indices. */
static void pov_unnumber(uint32_t *map, const uint32_t *used, size_t n)
{
	for (size_t i = 0; i < n; i++)
		map[used[i]] = SCENE_NONE;
}

/* Writes one mesh2 of the triangles k[0..n), all of one class. */
static void pov_write_mesh(pov_out *o, const scene *s, const pov_key *k, size_t n, pov_mesh_buf *b)
{
	const scene_tri *t0 = &s->tris[k[0].tri];
	bool smooth = k[0].cls & 1;
	size_t nv = 0, nn = 0;
	for (size_t i = 0; i < n; i++)
		for (int j = 0; j < 3; j++) {
			const scene_tri *t = &s->tris[k[i].tri];
			nv = pov_number(b->vmap, b->vused, nv, t->v[j]);
			if (smooth)
				nn = pov_number(b->nmap, b->nused, nn, t->n[j]);
		}
	fputs("mesh2 {\n", o->f);
	pov_write_vectors(o, "vertex_vectors", s->pos, b->vused, nv);
	if (smooth)
		pov_write_vectors(o, "normal_vectors", s->nrm, b->nused, nn);
	pov_write_indices(o, "face_indices", s, k, n, b->vmap, false);
	if (smooth)
		pov_write_indices(o, "normal_indices", s, k, n, b->nmap, true);
	fprintf(o->f, "\ttexture { Penumbra_Texture_%u }\n", t0->material);
	if (t0->flags & SCENE_TRI_NO_SHADOW)
		fputs("\tno_shadow\n", o->f);
	if (t0->flags & SCENE_TRI_NO_IMAGE)
		fputs("\tno_image\n", o->f);
	fputs("}\n", o->f);
	pov_unnumber(b->vmap, b->vused, nv);
	if (smooth)
		pov_unnumber(b->nmap, b->nused, nn);
}

/* Allocates an index array of n entries, all SCENE_NONE. */
static uint32_t *pov_index_array(size_t n)
{
	uint32_t *a = malloc((n ? n : 1) * sizeof *a);
	if (a)
		for (size_t i = 0; i < n; i++)
			a[i] = SCENE_NONE;
	return a;
}

/* Writes every triangle, one mesh2 per class. Returns 0, -1 when out of memory. */
static int pov_write_meshes(pov_out *o, const scene *s)
{
	pov_key *k = malloc((s->ntris ? s->ntris : 1) * sizeof *k);
	pov_mesh_buf b = { pov_index_array(s->npos), pov_index_array(s->npos), pov_index_array(s->nnrm),
			   pov_index_array(s->nnrm) };
	int rc = k && b.vmap && b.vused && b.nmap && b.nused ? 0 : -1;
	if (rc == 0) {
		for (size_t i = 0; i < s->ntris; i++)
			k[i] = (pov_key){ pov_tri_class(s, &s->tris[i]), i };
		qsort(k, s->ntris, sizeof *k, pov_key_cmp);
		for (size_t i = 0, j; i < s->ntris; i = j) {
			for (j = i + 1; j < s->ntris && k[j].cls == k[i].cls; j++)
				;
			pov_write_mesh(o, s, k + i, j - i, &b);
		}
		if (s->ntris)
			fputc('\n', o->f);
	}
	free(k), free(b.vmap), free(b.vused), free(b.nmap), free(b.nused);
	return rc;
}

/* True when the light's polygon is a parallelogram (v0 + v2 == v1 + v3 up to rounding). */
static bool pov_is_parallelogram(const scene_light *l)
{
	if (l->nverts != 4)
		return false;
	const v3 *v = l->verts;
	double size = fmax(v3_len(v3_sub(v[2], v[0])), v3_len(v3_sub(v[3], v[1])));
	v3 gap = v3_sub(v3_add(v[0], v[2]), v3_add(v[1], v[3]));
	return size > 0 && v3_len(gap) <= 1e-9 * size;
}

/* The grid side of lights that have none of their own. */
static int pov_default_grid(const pov_opts *po)
{
	return po->samples > 0 ? po->samples : POV_POLYGON_GRID;
}

/* A POV-Ray grid size: the --pov-samples override or the light's own. */
static int pov_grid(const pov_opts *po, int own)
{
	int n = po->samples > 0 ? po->samples : own;
	return n < 1 ? 1 : n > POV_MAX_GRID ? POV_MAX_GRID : n;
}

/* A grid size of an area_light: as pov_grid, but under POV-Ray's light model
 * a side of one sample stays one (the axis collapsed, as penumbra renders it). */
static int pov_area_grid(const pov_opts *po, int own)
{
	return po->light_model_povray && own == 1 ? 1 : pov_grid(po, own);
}

/* The size of the scene, for the physical model's fade distance. */
static double pov_scene_size(const scene *s)
{
	v3 lo, hi;
	double size = scene_bounds(s, &lo, &hi) ? v3_len(v3_sub(hi, lo)) : 0;
	for (size_t i = 0; i < s->nlights; i++)
		size = fmax(size, 2 * v3_maxabs(s->lights[i].centre));
	return size > 0 ? size : 1;
}

/* Whether some scene vertex lies in front of (side > 0) or behind (side < 0)
 * the plane of light l. */
static bool pov_geometry_on_side(const scene *s, const scene_light *l, int side)
{
	for (size_t i = 0; i < s->npos; i++)
		if (side * v3_dot(l->normal, v3_sub(s->pos[i], l->centre)) > 0)
			return true;
	return false;
}

/* Sets the spotlights of a light that emits by the cosine (physical model):
 * one per face that emits and has geometry in front of it. */
static void pov_form_faces(pov_light_form *f, const scene *s, const scene_light *l)
{
	f->spot = true, f->tightness = 1;
	f->front = !l->two_sided || pov_geometry_on_side(s, l, 1);
	f->back = l->two_sided && pov_geometry_on_side(s, l, -1);
	if (!f->front && !f->back)
		f->front = true;
}

/* Sets the form's colour, fade and spotlights for the light model; area is
 * the light's area (0 for a point light). */
static void pov_form_model(pov_light_form *f, const scene *s, const scene_light *l, double area,
			   const pov_opts *po, double scene_size)
{
	double scale = 1;
	f->spot = false;
	if (po->light_model_povray) {
		f->fade = l->fade_distance > 0 && l->fade_power > 0;
		f->fade_distance = l->fade_distance, f->fade_power = l->fade_power;
		if (l->kind == SCENE_LIGHT_POLYGON && !l->two_sided)
			f->spot = true, f->tightness = 0, f->front = true, f->back = false;
	} else {
		double fd = POV_FADE_FRACTION * scene_size;
		f->fade = true, f->fade_distance = fd, f->fade_power = 2;
		scale = (l->kind == SCENE_LIGHT_POINT ? 1 : area) / (V3_PI * 2 * fd * fd);
		if (l->kind != SCENE_LIGHT_POINT)
			pov_form_faces(f, s, l);
	}
	for (int i = 0; i < 3; i++)
		f->color[i] = l->color[i] * scale;
}

/* Writes one light_source; flip points a spotlight along -normal. */
static void pov_write_source(pov_out *o, const pov_light_form *f, bool flip)
{
	fputs("light_source {\n\t", o->f);
	pov_vec(o, f->centre);
	fputs("\n\tcolor ", o->f);
	pov_rgb_d(o, f->color);
	fputc('\n', o->f);
	if (f->spot) {
		fputs("\tspotlight point_at ", o->f);
		pov_vec(o, v3_madd(f->centre, f->normal, flip ? -1 : 1));
		fputs(" radius 90 falloff 90 tightness ", o->f);
		pov_num(o, f->tightness);
		fputc('\n', o->f);
	}
	if (f->n1 > 1 || f->n2 > 1) {
		fputs("\tarea_light ", o->f);
		pov_vec(o, f->axis1);
		fputs(", ", o->f);
		pov_vec(o, f->axis2);
		fprintf(o->f, ", %d, %d\n", f->n1, f->n2);
	}
}

/* Writes the end of a light_source: area options, fade, closing brace. */
static void pov_write_source_end(pov_out *o, const pov_light_form *f, const scene_light *l)
{
	if ((f->n1 > 1 || f->n2 > 1) && l->kind == SCENE_LIGHT_AREA) {
		if (l->adaptive >= 0)
			fprintf(o->f, "\tadaptive %d\n", l->adaptive);
		if (l->jitter)
			fputs("\tjitter\n", o->f);
		if (l->circular)
			fputs("\tcircular\n", o->f);
		if (l->orient)
			fputs("\torient\n", o->f);
	}
	if (l->shadowless)
		fputs("\tshadowless\n", o->f);
	if (f->fade) {
		fputs("\tfade_distance ", o->f);
		pov_num(o, f->fade_distance);
		fputs(" fade_power ", o->f);
		pov_num(o, f->fade_power);
		fputc('\n', o->f);
	}
	fputs("}\n", o->f);
}

/* Writes the light_source(s) of one form (one per face for spotlights). */
static void pov_write_form(pov_out *o, const pov_light_form *f, const scene_light *l)
{
	if (!f->spot || f->front) {
		pov_write_source(o, f, false);
		pov_write_source_end(o, f, l);
	}
	if (f->spot && f->back) {
		pov_write_source(o, f, true);
		pov_write_source_end(o, f, l);
	}
}

/* The area of a light's polygon (0 for a point light). */
static double pov_light_area(const scene_light *l)
{
	return l->nverts >= 3 ? poly_area(l->verts, (int)l->nverts) : 0;
}

/* Writes an area light, or a polygon light that is a parallelogram. */
static void pov_write_parallelogram(pov_out *o, const scene *s, const scene_light *l, const pov_opts *po,
				    double size)
{
	pov_light_form f = { 0 };
	f.normal = l->normal;
	if (l->kind == SCENE_LIGHT_AREA) {
		f.centre = l->centre, f.axis1 = l->axis1, f.axis2 = l->axis2;
		f.n1 = pov_area_grid(po, l->n1), f.n2 = pov_area_grid(po, l->n2);
	} else {
		const v3 *v = l->verts;
		f.centre = v3_scale(v3_add(v3_add(v[0], v[1]), v3_add(v[2], v[3])), 0.25);
		f.axis1 = v3_sub(v[1], v[0]), f.axis2 = v3_sub(v[3], v[0]);
		f.n1 = f.n2 = pov_grid(po, pov_default_grid(po));
	}
	pov_form_model(&f, s, l, pov_light_area(l), po, size);
	pov_write_form(o, &f, l);
}

/* True when point p of the polygon's plane lies inside the polygon (even-odd
 * rule in the plane's coordinates u, w). */
static bool pov_inside(const scene_light *l, v3 p, v3 u, v3 w)
{
	bool in = false;
	double px = v3_dot(p, u), py = v3_dot(p, w);
	for (size_t i = 0, j = l->nverts - 1; i < l->nverts; j = i++) {
		double xi = v3_dot(l->verts[i], u), yi = v3_dot(l->verts[i], w);
		double xj = v3_dot(l->verts[j], u), yj = v3_dot(l->verts[j], w);
		if ((yi > py) != (yj > py) && px < xj + (py - yj) * (xi - xj) / (yi - yj))
			in = !in;
	}
	return in;
}

/* A frame of the polygon's plane: u along its first edge, w = normal x u. */
static void pov_plane_frame(const scene_light *l, v3 *u, v3 *w)
{
	*u = v3_norm(v3_sub(l->verts[1], l->verts[0]));
	*w = v3_norm(v3_cross(l->normal, *u));
}

/* Counts (and with out != NULL stores) the grid cell centres inside the polygon. */
static size_t pov_cluster_points(const scene_light *l, int g, v3 *out)
{
	v3 u, w;
	pov_plane_frame(l, &u, &w);
	double lo[2] = { INFINITY, INFINITY }, hi[2] = { -INFINITY, -INFINITY };
	for (size_t i = 0; i < l->nverts; i++) {
		double a = v3_dot(l->verts[i], u), b = v3_dot(l->verts[i], w);
		lo[0] = fmin(lo[0], a), hi[0] = fmax(hi[0], a), lo[1] = fmin(lo[1], b), hi[1] = fmax(hi[1], b);
	}
	v3 origin = v3_sub(l->verts[0], v3_madd(v3_scale(u, v3_dot(l->verts[0], u)), w, v3_dot(l->verts[0], w)));
	size_t n = 0;
	for (int i = 0; i < g; i++)
		for (int j = 0; j < g; j++) {
			double a = lo[0] + (hi[0] - lo[0]) * (i + 0.5) / g, b = lo[1] + (hi[1] - lo[1]) * (j + 0.5) / g;
			v3 p = v3_madd(v3_madd(origin, u, a), w, b);
			if (!pov_inside(l, p, u, w))
				continue;
			if (out)
				out[n] = p;
			n++;
		}
	return n;
}

/* Writes a polygon light that is not a parallelogram as a cluster of point
 * lights inside it. Returns 0, -1 when out of memory. */
static int pov_write_cluster(pov_out *o, const scene *s, const scene_light *l, const pov_opts *po, double size)
{
	int g = pov_default_grid(po);
	g = g > POV_CLUSTER_MAX_GRID ? POV_CLUSTER_MAX_GRID : g;
	size_t n = pov_cluster_points(l, g, NULL);
	v3 *pts = malloc((n ? n : 1) * sizeof *pts);
	if (!pts)
		return -1;
	if (n)
		pov_cluster_points(l, g, pts);
	else
		pts[0] = l->centre, n = 1;
	fprintf(o->f, "// polygon_light of %zu vertices: %zu point lights inside it\n", l->nverts, n);
	pov_light_form f = { .normal = l->normal, .n1 = 1, .n2 = 1 };
	pov_form_model(&f, s, l, pov_light_area(l), po, size);
	for (int c = 0; c < 3; c++)
		f.color[c] /= (double)n;
	for (size_t i = 0; i < n; i++) {
		f.centre = pts[i];
		pov_write_form(o, &f, l);
	}
	free(pts);
	return 0;
}

/* Writes a point light. */
static void pov_write_point(pov_out *o, const scene *s, const scene_light *l, const pov_opts *po, double size)
{
	pov_light_form f = { .centre = l->centre, .n1 = 1, .n2 = 1 };
	pov_form_model(&f, s, l, 0, po, size);
	pov_write_form(o, &f, l);
}

/* Writes the scene location of a light as a comment. */
static void pov_write_light_loc(pov_out *o, const scene_light *l)
{
	static const char *kinds[] = { "point light_source", "area_light", "polygon_light" };
	fprintf(o->f, "// %s", kinds[l->kind]);
	if (l->loc.file)
		fprintf(o->f, " at %s:%d:%d", pov_basename(l->loc.file), l->loc.line, l->loc.col);
	fputc('\n', o->f);
}

/* Writes every light. Returns 0, -1 when out of memory. */
static int pov_write_lights(pov_out *o, const scene *s, const pov_opts *po)
{
	double size = pov_scene_size(s);
	for (size_t i = 0; i < s->nlights; i++) {
		const scene_light *l = &s->lights[i];
		pov_write_light_loc(o, l);
		if (l->kind == SCENE_LIGHT_POINT)
			pov_write_point(o, s, l, po, size);
		else if (l->kind == SCENE_LIGHT_AREA || pov_is_parallelogram(l))
			pov_write_parallelogram(o, s, l, po, size);
		else if (pov_write_cluster(o, s, l, po, size) != 0)
			return -1;
	}
	return 0;
}

/* True when every triangle's vertices and material exist. */
static bool pov_tris_valid(const scene *s)
{
	for (size_t i = 0; i < s->ntris; i++) {
		const scene_tri *t = &s->tris[i];
		if (t->v[0] >= s->npos || t->v[1] >= s->npos || t->v[2] >= s->npos || t->material >= s->nmaterials)
			return false;
	}
	return true;
}

/* Checks what the export needs of the scene; PN_EXIT_OK or an error in err. */
static int pov_check(const scene *s, const pov_opts *po, char *err, size_t errlen)
{
	if (po->width < 1 || po->height < 1) {
		snprintf(err, errlen, "cannot export an image of %d x %d pixels", po->width, po->height);
		return PN_EXIT_USAGE;
	}
	if (!pov_tris_valid(s)) {
		snprintf(err, errlen, "inconsistent scene: a triangle names a missing vertex or material");
		return PN_EXIT_INTERNAL;
	}
	for (size_t i = 0; i < s->nlights; i++) {
		const scene_light *l = &s->lights[i];
		if (l->kind != SCENE_LIGHT_POINT && l->nverts < 3) {
			snprintf(err, errlen, "%s:%d:%d: light has no polygon to export",
				 l->loc.file ? l->loc.file : "?", l->loc.line, l->loc.col);
			return PN_EXIT_INTERNAL;
		}
	}
	return PN_EXIT_OK;
}

/* Writes the whole POV-Ray scene to o. Returns 0, -1 when out of memory. */
static int pov_write_scene(pov_out *o, const scene *s, const pov_opts *po, const cam *c)
{
	pov_write_header(o, s, po);
	pov_write_camera(o, s, c);
	pov_write_materials(o, s);
	if (pov_write_meshes(o, s) != 0)
		return -1;
	return pov_write_lights(o, s, po);
}

/* Builds the name of a hidden temporary file next to path: "DIR/.NAME.XXXXXX". */
static bool pov_temp_name(const char *path, char *buf, size_t n)
{
	const char *base = pov_basename(path);
	int dirlen = (int)(base - path);
	int w = snprintf(buf, n, "%.*s.%s.XXXXXX", dirlen, path, base);
	return w > 0 && (size_t)w < n;
}

/* The permissions a new file gets under the process umask. */
static mode_t pov_file_mode(void)
{
	mode_t mask = umask(077);
	umask(mask);
	return 0666 & ~mask;
}

/* Writes the scene into the open temporary file fd (closed here). Returns
 * PN_EXIT_OK or an exit code with the reason in why. */
static int pov_write_fd(int fd, const scene *s, const pov_opts *po, const cam *c, char *why, size_t n)
{
	FILE *f = fdopen(fd, "w");
	if (!f) {
		snprintf(why, n, "%s", strerror(errno));
		close(fd);
		return PN_EXIT_OUTPUT;
	}
	pov_out o = { f, false };
	int rc = PN_EXIT_OK;
	if (pov_write_scene(&o, s, po, c) != 0)
		rc = PN_EXIT_RESOURCE, snprintf(why, n, "out of memory");
	else if (o.nonfinite)
		rc = PN_EXIT_SCENE, snprintf(why, n, "the scene holds a value that is not finite");
	errno = 0;
	if (rc == PN_EXIT_OK && (fflush(f) != 0 || ferror(f) || fsync(fileno(f)) != 0))
		rc = PN_EXIT_OUTPUT, snprintf(why, n, "%s", strerror(errno ? errno : EIO));
	if (fclose(f) != 0 && rc == PN_EXIT_OK)
		rc = PN_EXIT_OUTPUT, snprintf(why, n, "%s", strerror(errno));
	return rc;
}

/* Writes the scene to path through a temporary file renamed on success. */
static int pov_write_file(const scene *s, const pov_opts *po, const cam *c, const char *path, char *err,
			  size_t errlen)
{
	char why[512], tmp[4096];
	if (!pov_temp_name(path, tmp, sizeof tmp)) {
		snprintf(err, errlen, "cannot write %s: path too long", path);
		return PN_EXIT_OUTPUT;
	}
	int fd = mkstemp(tmp), rc;
	if (fd < 0) {
		snprintf(err, errlen, "cannot write %s: cannot create a temporary file there: %s", path,
			 strerror(errno));
		return PN_EXIT_OUTPUT;
	}
	if (fchmod(fd, pov_file_mode()) != 0)
		rc = PN_EXIT_OUTPUT, snprintf(why, sizeof why, "%s", strerror(errno)), close(fd);
	else
		rc = pov_write_fd(fd, s, po, c, why, sizeof why);
	if (rc == PN_EXIT_OK && rename(tmp, path) != 0)
		rc = PN_EXIT_OUTPUT, snprintf(why, sizeof why, "%s", strerror(errno));
	if (rc != PN_EXIT_OK) {
		unlink(tmp);
		snprintf(err, errlen, "cannot write %s: %s", path, why);
	}
	return rc;
}

/* Writes s as a POV-Ray 3.7 scene to path through a temporary file. */
int pov_export(const scene *s, const pov_opts *po, const char *path, char *err, size_t errlen)
{
	char why[512];
	cam c;
	int rc = pov_check(s, po, err, errlen);
	if (rc != PN_EXIT_OK)
		return rc;
	if (cam_init(&c, &s->camera, po->width, po->height, why, sizeof why) != 0) {
		snprintf(err, errlen, "cannot export the camera: %s", why);
		return PN_EXIT_SCENE;
	}
	return pov_write_file(s, po, &c, path, err, errlen);
}
