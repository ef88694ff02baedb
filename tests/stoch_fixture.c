/* stoch_fixture.c: scenes built by hand for the stochastic integrator's tests. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "light.h"
#include "polygon.h"
#include "stoch_fixture.h"

#define FX_MAX_POS 8192
#define FX_MAX_TRIS 8192
#define FX_MAX_LIGHTS 32

/* Stops the test program when the fixture itself cannot be built. */
static void fx_fail(const char *what)
{
	printf("Bail out! fixture: %s\n", what);
	exit(1);
}

/* Starts an empty scene with room for the tests' geometry and lights. */
void fx_init(scene *s)
{
	memset(s, 0, sizeof *s);
	s->pos = calloc(FX_MAX_POS, sizeof *s->pos);
	s->tris = calloc(FX_MAX_TRIS, sizeof *s->tris);
	s->lights = calloc(FX_MAX_LIGHTS, sizeof *s->lights);
	s->materials = calloc(1, sizeof *s->materials);
	if (!s->pos || !s->tris || !s->lights || !s->materials)
		fx_fail("out of memory");
	s->materials[0] = (scene_material){ .pigment = { 1, 1, 1 }, .diffuse = 1, .ambient = 0 };
	s->nmaterials = 1;
}

/* Appends a vertex; returns its index. */
static uint32_t fx_vertex(scene *s, v3 p)
{
	if (s->npos == FX_MAX_POS)
		fx_fail("too many vertices");
	s->pos[s->npos] = p;
	return (uint32_t)s->npos++;
}

/* Appends the triangle a, b, c. */
static void fx_tri(scene *s, uint32_t a, uint32_t b, uint32_t c)
{
	if (s->ntris == FX_MAX_TRIS)
		fx_fail("too many triangles");
	scene_tri t = { { a, b, c }, { SCENE_NONE, SCENE_NONE, SCENE_NONE }, 0, 0, 0 };
	s->tris[s->ntris++] = t;
}

/* Adds the quad a, b, c, d (counter-clockwise) as two triangles. */
void fx_quad(scene *s, v3 a, v3 b, v3 c, v3 d)
{
	uint32_t i = fx_vertex(s, a), j = fx_vertex(s, b), k = fx_vertex(s, c), l = fx_vertex(s, d);
	fx_tri(s, i, j, k);
	fx_tri(s, i, k, l);
}

/* Adds the closed axis-aligned box [lo, hi] as twelve triangles. */
void fx_box(scene *s, v3 lo, v3 hi)
{
	xf id = xf_identity();
	fx_box_xf(s, &id, lo, hi);
}

/* Adds the box [lo, hi] moved by the transform t. */
void fx_box_xf(scene *s, const xf *t, v3 lo, v3 hi)
{
	v3 c[8];
	for (int i = 0; i < 8; i++)
		c[i] = xf_point(t, v3_make(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z));
	static const int faces[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
					 { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
	for (int f = 0; f < 6; f++)
		fx_quad(s, c[faces[f][0]], c[faces[f][1]], c[faces[f][2]], c[faces[f][3]]);
}

/* Appends a light with polygon v[0..n) and fills its convex parts. */
static size_t fx_light(scene *s, scene_light *l, const v3 *v, int n)
{
	if (s->nlights == FX_MAX_LIGHTS)
		fx_fail("too many lights");
	l->verts = malloc((size_t)n * sizeof *l->verts);
	if (!l->verts)
		fx_fail("out of memory");
	memcpy(l->verts, v, (size_t)n * sizeof *v);
	l->nverts = (size_t)n;
	l->color[0] = l->color[1] = l->color[2] = 1;
	if (light_make_parts(l) != 0)
		fx_fail("light_make_parts failed");
	s->lights[s->nlights] = *l;
	return s->nlights++;
}

/* Adds an area_light; returns its index. */
size_t fx_area_light(scene *s, v3 centre, v3 axis1, v3 axis2, int n1, int n2)
{
	scene_light l = { 0 };
	l.kind = SCENE_LIGHT_AREA;
	l.centre = centre, l.axis1 = axis1, l.axis2 = axis2, l.n1 = n1, l.n2 = n2;
	l.normal = v3_norm(v3_cross(axis1, axis2));
	l.two_sided = true;
	l.adaptive = -1;
	v3 h1 = v3_scale(axis1, 0.5), h2 = v3_scale(axis2, 0.5);
	v3 v[4] = { v3_sub(v3_sub(centre, h1), h2), v3_sub(v3_add(centre, h1), h2),
		    v3_add(v3_add(centre, h1), h2), v3_add(v3_sub(centre, h1), h2) };
	return fx_light(s, &l, v, 4);
}

/* Adds a circular area_light: the k-gon inscribed in the ellipse of the axes. */
size_t fx_circular_light(scene *s, v3 centre, v3 axis1, v3 axis2, int k)
{
	scene_light l = { 0 };
	l.kind = SCENE_LIGHT_AREA;
	l.centre = centre, l.axis1 = axis1, l.axis2 = axis2, l.n1 = 8, l.n2 = 8;
	l.normal = v3_norm(v3_cross(axis1, axis2));
	l.two_sided = true, l.circular = true;
	l.adaptive = -1;
	v3 v[256];
	for (int i = 0; i < k && i < 256; i++) {
		double a = 2 * V3_PI * i / k;
		v[i] = v3_madd(v3_madd(centre, axis1, 0.5 * cos(a)), axis2, 0.5 * sin(a));
	}
	return fx_light(s, &l, v, k);
}

/* Adds a one-sided polygon_light; returns its index. */
size_t fx_polygon_light(scene *s, const v3 *v, int n)
{
	scene_light l = { 0 };
	l.kind = SCENE_LIGHT_POLYGON;
	l.normal = v3_norm(poly_newell(v, n));
	v3 c = { 0, 0, 0 };
	for (int i = 0; i < n; i++)
		c = v3_add(c, v[i]);
	l.centre = v3_scale(c, 1.0 / n);
	l.n1 = l.n2 = 1;
	l.adaptive = -1;
	return fx_light(s, &l, v, n);
}

/* Adds a point light. */
size_t fx_point_light(scene *s, v3 at)
{
	if (s->nlights == FX_MAX_LIGHTS)
		fx_fail("too many lights");
	scene_light l = { 0 };
	l.kind = SCENE_LIGHT_POINT;
	l.centre = at;
	l.color[0] = l.color[1] = l.color[2] = 1;
	l.n1 = l.n2 = 1;
	l.adaptive = -1;
	s->lights[s->nlights] = l;
	return s->nlights++;
}

/* A receiving point. */
shade_point fx_point(v3 p, v3 ng, v3 ns, uint32_t sample)
{
	shade_point sp = { p, ng, ns, 0, sample };
	return sp;
}

/* Shades pts[0 .. n) with light li as one group. */
int fx_shade(stoch_worker *w, size_t li, const shade_point *pts, size_t n, shade_result *out)
{
	shade_group g = { pts[0].ng, v3_dot(pts[0].ng, pts[0].p), 0, 0, n };
	return stoch_shade_group(w, li, &g, pts, out);
}

/* Adds one value. */
void fx_stat_add(fx_stat *st, double x)
{
	st->n += 1, st->sum += x, st->sum2 += x * x;
}

/* The mean. */
double fx_mean(const fx_stat *st)
{
	return st->n > 0 ? st->sum / st->n : 0;
}

/* The standard error of the mean. */
double fx_se(const fx_stat *st)
{
	if (st->n < 2)
		return 0;
	double m = fx_mean(st), var = (st->sum2 - st->n * m * m) / (st->n - 1);
	return var > 0 ? sqrt(var / st->n) : 0;
}

/* Irradiance from an axis-aligned rectangle at height z above p (normal +z). */
double fx_rect_irradiance(double x0, double x1, double y0, double y1, double z, v3 p)
{
	if (!(x1 > x0) || !(y1 > y0))
		return 0;
	/* counter-clockwise seen from below, where p is */
	v3 v[4] = { { x0, y0, z }, { x0, y1, z }, { x1, y1, z }, { x1, y0, z } };
	return fabs(poly_irradiance(v, 4, p, v3_make(0, 0, 1)));
}
