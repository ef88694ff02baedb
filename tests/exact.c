/* tests/exact.c: the exact integrator against closed forms and exact
 * references (ALGORITHM.md section 9), each on many points. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "exact.h"
#include "handscene.h"
#include "light.h"
#include "polygon.h"
#include "tap.h"

#define PI 3.14159265358979323846
/* Most vertices of a reference polygon. */
#define REF_MAX 320

/* A deterministic generator for test configurations. */
static uint64_t rng_state = 0x2545f4914f6cdd1dull;

/* Uniform double in [lo, hi). */
static double uniform(double lo, double hi)
{
	rng_state ^= rng_state << 13;
	rng_state ^= rng_state >> 7;
	rng_state ^= rng_state << 17;
	return lo + (hi - lo) * (double)(rng_state >> 11) * 0x1.0p-53;
}

/* ---- closed forms ---- */

/* Howell B-3 with signed sides: form factor to the parallel rectangle
 * [0,x]x[0,y] at height h from a differential area under its corner. */
static double corner_ff(double x, double y, double h)
{
	double a = x / h, b = y / h;
	double sa = sqrt(1 + a * a), sb = sqrt(1 + b * b);
	return (a / sa * atan(b / sa) + b / sb * atan(a / sb)) / (2 * PI);
}

/* E/Le at (px, py, 0), normal +z, of the rectangle [x0,x1]x[y0,y1] at height h (0 if empty). */
static double rect_e(double x0, double x1, double y0, double y1, double h, double px, double py)
{
	if (!(x1 > x0) || !(y1 > y0))
		return 0;
	x0 -= px, x1 -= px, y0 -= py, y1 -= py;
	return PI * (corner_ff(x1, y1, h) - corner_ff(x0, y1, h) - corner_ff(x1, y0, h) +
		     corner_ff(x0, y0, h));
}

/* ---- scenes built by hand ---- */

/* Appends the quad a b c d as two triangles sharing the diagonal a c. */
static void add_quad(scene *s, v3 a, v3 b, v3 c, v3 d, uint32_t flags)
{
	uint32_t i = hand_vertex(s, a), j = hand_vertex(s, b), k = hand_vertex(s, c), l = hand_vertex(s, d);
	hand_tri(s, i, j, k, flags);
	hand_tri(s, i, k, l, flags);
}

/* Appends a closed axis-aligned box. */
static void add_box(scene *s, v3 lo, v3 hi)
{
	v3 c[8];
	for (int i = 0; i < 8; i++)
		c[i] = v3_make(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
	static const int f[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
				     { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
	uint32_t base = (uint32_t)s->npos;
	size_t first = s->ntris;
	for (int i = 0; i < 8; i++)
		hand_vertex(s, c[i]);
	for (int i = 0; i < 6; i++) {
		hand_tri(s, base + f[i][0], base + f[i][1], base + f[i][2], 0);
		hand_tri(s, base + f[i][0], base + f[i][2], base + f[i][3], 0);
	}
	hand_object(s, "box", first);
}

/* Appends a UV sphere with shared vertices (nu around, nv from pole to pole),
 * closed, or open without the fan around its top pole. */
static void add_sphere(scene *s, v3 c, double r, int nu, int nv, bool open_top)
{
	size_t first_tri = s->ntris;
	uint32_t top = hand_vertex(s, v3_add(c, v3_make(0, 0, r))), first = (uint32_t)s->npos;
	for (int j = 1; j < nv; j++)
		for (int i = 0; i < nu; i++) {
			double th = PI * j / nv, ph = 2 * PI * i / nu;
			hand_vertex(s, v3_add(c, v3_make(r * sin(th) * cos(ph), r * sin(th) * sin(ph), r * cos(th))));
		}
	uint32_t bottom = hand_vertex(s, v3_add(c, v3_make(0, 0, -r)));
	for (int i = 0; i < nu; i++) {
		uint32_t a = first + (uint32_t)i, b = first + (uint32_t)((i + 1) % nu);
		if (!open_top)
			hand_tri(s, top, a, b, 0);
		uint32_t la = first + (uint32_t)((nv - 2) * nu + i), lb = first + (uint32_t)((nv - 2) * nu + (i + 1) % nu);
		hand_tri(s, bottom, lb, la, 0);
	}
	for (int j = 0; j + 2 < nv; j++)
		for (int i = 0; i < nu; i++) {
			uint32_t a = first + (uint32_t)(j * nu + i), b = first + (uint32_t)(j * nu + (i + 1) % nu);
			uint32_t c2 = a + (uint32_t)nu, d = b + (uint32_t)nu;
			hand_tri(s, a, c2, d, 0);
			hand_tri(s, a, d, b, 0);
		}
	hand_object(s, "sphere", first_tri);
}

/* Appends a polygon light (counter-clockwise seen from where it emits). */
static size_t add_light(scene *s, const v3 *v, int n, bool two_sided)
{
	s->lights = realloc(s->lights, (s->nlights + 1) * sizeof *s->lights);
	scene_light *l = &s->lights[s->nlights];
	memset(l, 0, sizeof *l);
	l->kind = two_sided ? SCENE_LIGHT_AREA : SCENE_LIGHT_POLYGON;
	l->color[0] = l->color[1] = l->color[2] = 1;
	l->verts = malloc((size_t)n * sizeof *v);
	memcpy(l->verts, v, (size_t)n * sizeof *v);
	l->nverts = (size_t)n;
	l->normal = v3_norm(poly_newell(v, n));
	v3 c = { 0, 0, 0 };
	for (int i = 0; i < n; i++)
		c = v3_add(c, v[i]);
	l->centre = v3_scale(c, 1.0 / n);
	l->two_sided = two_sided;
	l->n1 = l->n2 = 1;
	if (light_make_parts(l) != 0)
		tap_diag("light_make_parts failed");
	return s->nlights++;
}

/* A horizontal rectangle light [x0,x1]x[y0,y1] at height h emitting downwards. */
static size_t add_rect_light(scene *s, double x0, double x1, double y0, double y1, double h)
{
	v3 v[4] = { { x0, y0, h }, { x0, y1, h }, { x1, y1, h }, { x1, y0, h } };
	return add_light(s, v, 4, false);
}

/* ---- running the integrator ---- */

/* Shades points on the plane n . x = d with light li, in groups of gsize
 * consecutive points; returns 0 when every call succeeded. */
static int shade(const scene *s, size_t li, v3 n, double d, shade_point *pts, size_t np, size_t gsize,
		 uint64_t seed, shade_result *out)
{
	bvh *b = bvh_build(s, 1);
	exact_worker *w = b ? exact_worker_new(s, b, seed, NULL) : NULL;
	int rc = w ? 0 : -1;
	for (size_t first = 0; rc == 0 && first < np; first += gsize) {
		shade_group g = { n, d, 7, first, first + gsize <= np ? gsize : np - first };
		rc = exact_shade_group(w, li, &g, pts, out + first);
	}
	exact_worker_free(w);
	bvh_free(b);
	return rc;
}

/* Points of a grid over [x0,x1]x[y0,y1] on the floor z = 0, in rows. */
static size_t floor_grid(shade_point *pts, double x0, double x1, double y0, double y1, int nx, int ny)
{
	size_t k = 0;
	for (int j = 0; j < ny; j++)
		for (int i = 0; i < nx; i++) {
			double x = x0 + (x1 - x0) * (i + 0.5) / nx, y = y0 + (y1 - y0) * (j + 0.5) / ny;
			pts[k] = (shade_point){ { x, y, 0 }, { 0, 0, 1 }, { 0, 0, 1 }, 0, (uint32_t)k };
			k++;
		}
	return k;
}

/* Largest relative error of got against want over n values (absolute below floor). */
static double worst_rel(const double *got, const double *want, size_t n, double floor)
{
	double w = 0;
	for (size_t i = 0; i < n; i++)
		w = fmax(w, fabs(got[i] - want[i]) / fmax(fabs(want[i]), floor));
	return w;
}

/* ---- an exact reference: central projections of convex occluders ---- */

/* A convex occluder for the reference: a planar convex polygon, or (solid)
 * the vertices of a convex polyhedron lying between the receiver and the light. */
typedef struct ref_poly {
	v3 v[REF_MAX];
	int n;
	bool solid;
} ref_poly;

/* Orders 2D points by x, then y. */
static int cmp2(const void *pa, const void *pb)
{
	const double *a = pa, *b = pb;
	return a[0] != b[0] ? (a[0] < b[0] ? -1 : 1) : (a[1] > b[1]) - (a[1] < b[1]);
}

/* Convex hull, counter-clockwise around nrm, of points on a plane (in place; returns its size). */
static int hull_on_plane(v3 *p, int n, v3 nrm)
{
	v3 e1 = v3_norm(v3_cross(fabs(nrm.x) < 0.9 ? v3_make(1, 0, 0) : v3_make(0, 1, 0), nrm));
	v3 e2 = v3_cross(nrm, e1), o = p[0];
	double (*k)[3] = malloc((size_t)n * sizeof *k);
	for (int i = 0; i < n; i++)
		k[i][0] = v3_dot(v3_sub(p[i], o), e1), k[i][1] = v3_dot(v3_sub(p[i], o), e2), k[i][2] = i;
	qsort(k, (size_t)n, sizeof *k, cmp2);
	int *h = malloc((size_t)(2 * n + 1) * sizeof *h), m = 0;
	for (int pass = 0; pass < 2; pass++) {
		int lo = m + 2; /* the upper chain never pops the rightmost point */
		for (int ii = 0; ii < n; ii++) {
			int i = pass ? n - 1 - ii : ii;
			while (m >= (pass ? lo : 2)) {
				double *a = k[h[m - 2]], *b = k[h[m - 1]];
				if ((b[0] - a[0]) * (k[i][1] - a[1]) - (b[1] - a[1]) * (k[i][0] - a[0]) > 0)
					break;
				m--;
			}
			h[m++] = i;
		}
		m--;
	}
	v3 *out = malloc((size_t)(m > 0 ? m : 1) * sizeof *out);
	for (int i = 0; i < m; i++)
		out[i] = p[(int)k[h[i]][2]];
	memcpy(p, out, (size_t)m * sizeof *out);
	free(out), free(h), free(k);
	return m;
}

/* Central projection from p onto the light plane (ln . x = dl) of the occluder
 * part between p's tangent plane and the light; returns its vertex count. */
static int project_occluder(const ref_poly *o, v3 p, v3 n, v3 ln, double dl, v3 *out)
{
	v3 a[REF_MAX + 2], b[REF_MAX + 2];
	double side = v3_dot(ln, p) > dl ? 1 : -1, delta = 1e-7;
	int m = o->n;
	if (o->solid) {
		memcpy(b, o->v, (size_t)m * sizeof *b);
	} else {
		/* above p's tangent plane, in front of the light, and where rays from p
		 * through it reach the light plane */
		m = poly_clip(o->v, o->n, n, v3_dot(n, p) + delta, a);
		m = poly_clip(a, m, v3_scale(ln, side), side * dl + delta, b);
		m = poly_clip(b, m, v3_scale(ln, -side), -side * v3_dot(ln, p) + delta, a);
		memcpy(b, a, (size_t)m * sizeof *a);
	}
	for (int i = 0; i < m; i++) {
		double t = (dl - v3_dot(ln, p)) / v3_dot(ln, v3_sub(b[i], p));
		out[i] = v3_madd(p, v3_sub(b[i], p), t);
	}
	return m >= 3 ? hull_on_plane(out, m, v3_scale(ln, side)) : 0;
}

/* Clips poly (counter-clockwise around nrm) to the inside of convex clip; returns its size. */
static int clip_convex(v3 *poly, int n, const v3 *clip, int nc, v3 nrm)
{
	v3 tmp[REF_MAX * 2];
	for (int i = 0; i < nc && n >= 3; i++) {
		v3 a = clip[i], b = clip[(i + 1) % nc];
		v3 in = v3_cross(nrm, v3_sub(b, a));
		n = poly_clip(poly, n, in, v3_dot(in, a), tmp);
		memcpy(poly, tmp, (size_t)n * sizeof *tmp);
	}
	return n;
}

/* Irradiance at p (geometric normal n, shading normal ns) of the convex light
 * minus the central projections of the convex occluders (inclusion-exclusion
 * over at most 6 occluders). */
static double ref_visible(const v3 *light, int nl, v3 p, v3 n, v3 ns, const ref_poly *occ, int k)
{
	v3 l0[REF_MAX * 2];
	nl = poly_clip(light, nl, ns, v3_dot(ns, p), l0);
	if (nl < 3)
		return 0;
	light = l0;
	static v3 lp[REF_MAX * 2], proj[6][REF_MAX * 2];
	int nproj[6];
	int m = poly_clip(light, nl, n, v3_dot(n, p), lp);
	if (m < 3)
		return 0;
	v3 ln = v3_norm(poly_newell(light, nl));
	double dl = v3_dot(ln, light[0]);
	if (v3_dot(ln, p) < dl)
		ln = v3_neg(ln), dl = -dl;
	for (int j = 0; j < k; j++)
		nproj[j] = project_occluder(&occ[j], p, n, ln, dl, proj[j]);
	double e = 0;
	for (int mask = 0; mask < 1 << k; mask++) {
		v3 poly[REF_MAX * 2];
		memcpy(poly, lp, (size_t)m * sizeof *lp);
		int pn = m, sign = 1;
		for (int j = 0; j < k && pn >= 3; j++)
			if (mask >> j & 1) {
				sign = -sign;
				pn = nproj[j] >= 3 ? clip_convex(poly, pn, proj[j], nproj[j], ln) : 0;
			}
		if (pn >= 3)
			e += sign * poly_irradiance(poly, pn, p, ns);
	}
	return e;
}

/* The corners of box [lo, hi] as a solid reference occluder. */
static ref_poly ref_box(v3 lo, v3 hi)
{
	ref_poly r = { .n = 8, .solid = true };
	for (int i = 0; i < 8; i++)
		r.v[i] = v3_make(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
	return r;
}

/* A planar reference occluder from n vertices. */
static ref_poly ref_planar(const v3 *v, int n)
{
	ref_poly r = { .n = n, .solid = false };
	memcpy(r.v, v, (size_t)n * sizeof *v);
	return r;
}

/* ---- transforms, to test arbitrary frames ---- */

/* A rigid motion: rotation rows r and translation o. */
typedef struct motion {
	v3 r[3], o;
} motion;

/* A random rigid motion. */
static motion random_motion(double reach)
{
	motion m;
	double a = uniform(0, 2 * PI), b = uniform(0, PI), c = uniform(0, 2 * PI);
	v3 z = v3_make(sin(b) * cos(a), sin(b) * sin(a), cos(b));
	v3 x = v3_norm(v3_cross(fabs(z.x) < 0.9 ? v3_make(1, 0, 0) : v3_make(0, 1, 0), z));
	v3 y = v3_cross(z, x);
	m.r[0] = v3_add(v3_scale(x, cos(c)), v3_scale(y, sin(c)));
	m.r[1] = v3_cross(z, m.r[0]);
	m.r[2] = z;
	m.o = v3_make(uniform(-reach, reach), uniform(-reach, reach), uniform(-reach, reach));
	return m;
}

/* Applies the rotation of m to a direction. */
static v3 move_dir(const motion *m, v3 v)
{
	return v3_add(v3_add(v3_scale(m->r[0], v.x), v3_scale(m->r[1], v.y)), v3_scale(m->r[2], v.z));
}

/* Applies m to a point. */
static v3 move_point(const motion *m, v3 v)
{
	return v3_add(move_dir(m, v), m->o);
}

/* Moves a whole scene, its lights and the points. */
static void move_scene(scene *s, shade_point *pts, size_t np, const motion *m)
{
	for (size_t i = 0; i < s->npos; i++)
		s->pos[i] = move_point(m, s->pos[i]);
	for (size_t i = 0; i < s->nlights; i++) {
		scene_light *l = &s->lights[i];
		for (size_t k = 0; k < l->nverts; k++)
			l->verts[k] = move_point(m, l->verts[k]);
		l->centre = move_point(m, l->centre);
		l->normal = move_dir(m, l->normal);
		light_make_parts(l);
	}
	for (size_t i = 0; i < np; i++) {
		pts[i].p = move_point(m, pts[i].p);
		pts[i].ng = move_dir(m, pts[i].ng);
		pts[i].ns = move_dir(m, pts[i].ns);
	}
}

/* Adds the floor z = 0 (the receiver's own triangles) as a large quad. */
static void add_floor(scene *s, double r)
{
	add_quad(s, v3_make(-r, -r, 0), v3_make(r, -r, 0), v3_make(r, r, 0), v3_make(-r, r, 0), 0);
}

/* ---- 1. unoccluded rectangle lights: Howell's closed form ---- */

static void test_unoccluded(void)
{
	enum { NX = 24, NY = 20 };
	static shade_point pts[NX * NY];
	static shade_result out[NX * NY];
	double worst = 0, worst_vis = 0;
	int bad = 0;
	for (int c = 0; c < 8; c++) {
		scene s = { 0 };
		double x0 = uniform(-2, 1), x1 = x0 + uniform(0.2, 3), y0 = uniform(-2, 1), y1 = y0 + uniform(0.2, 3);
		double h = uniform(0.3, 4);
		add_floor(&s, 50);
		if (c % 2) {
			/* a two-sided area light facing up: its back face lights the floor */
			v3 v[4] = { { x0, y0, h }, { x1, y0, h }, { x1, y1, h }, { x0, y1, h } };
			add_light(&s, v, 4, true);
		} else {
			add_rect_light(&s, x0, x1, y0, y1, h);
		}
		size_t np = floor_grid(pts, x0 - 3, x1 + 3, y0 - 3, y1 + 3, NX, NY);
		if (shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 37, 1, out) != 0)
			bad++;
		for (size_t i = 0; i < np; i++) {
			double want = rect_e(x0, x1, y0, y1, h, pts[i].p.x, pts[i].p.y);
			worst = fmax(worst, fabs(out[i].e - want) / want);
			worst = fmax(worst, fabs(out[i].e_free - want) / want);
			worst_vis = fmax(worst_vis, fabs(out[i].visible - 1));
		}
		scene_free(&s);
	}
	tap_ok(bad == 0, "unoccluded: every group shaded");
	tap_ok(worst <= 1e-9, "unoccluded rectangle lights, 8 x 480 points: Howell B-3 to 1e-9 (worst %.3g)", worst);
	tap_ok(worst_vis <= 1e-12, "unoccluded: visible fraction 1 (worst error %.3g)", worst_vis);
}

/* ---- 2. an occluder covering exactly half of the light ---- */

/* Builds a square light and a half-plane occluder whose edge lies in a
 * symmetry plane of the light through every point of the returned line. */
static size_t half_config(scene *s, shade_point *pts, bool diagonal, int npts)
{
	double cx = uniform(-1, 1), cy = uniform(-1, 1), a = uniform(0.2, 1.5), h = uniform(1, 3);
	double ho = uniform(0.1, 0.9) * h, big = 20;
	add_floor(s, 60);
	add_rect_light(s, cx - a, cx + a, cy - a, cy + a, h);
	size_t k = 0;
	if (!diagonal) {
		add_quad(s, v3_make(cx, -big, ho), v3_make(cx + big, -big, ho), v3_make(cx + big, big, ho),
			 v3_make(cx, big, ho), 0);
		for (int i = 0; i < npts; i++, k++)
			pts[k] = (shade_point){ { cx, cy + uniform(-4, 4), 0 }, { 0, 0, 1 }, { 0, 0, 1 }, 0, (uint32_t)k };
	} else {
		v3 d = v3_make(1, 1, 0), e = v3_make(1, -1, 0);
		v3 c = v3_make(cx, cy, ho);
		add_quad(s, v3_madd(c, d, -big), v3_madd(v3_madd(c, d, -big), e, big),
			 v3_madd(v3_madd(c, d, big), e, big), v3_madd(c, d, big), 0);
		for (int i = 0; i < npts; i++, k++) {
			double t = uniform(-3, 3);
			pts[k] = (shade_point){ { cx + t, cy + t, 0 }, { 0, 0, 1 }, { 0, 0, 1 }, 0, (uint32_t)k };
		}
	}
	return k;
}

static void test_half(void)
{
	enum { N = 60 };
	static shade_point pts[N];
	static shade_result out[N];
	double worst = 0;
	int bad = 0, configs = 0;
	for (int c = 0; c < 16; c++) {
		scene s = { 0 };
		size_t np = half_config(&s, pts, c % 2, N);
		if (c >= 4) {
			motion m = random_motion(c >= 10 ? 1000 : 10);
			move_scene(&s, pts, np, &m);
		}
		v3 n = pts[0].ng;
		if (shade(&s, 0, n, v3_dot(n, pts[0].p), pts, np, 16, 3, out) != 0)
			bad++;
		for (size_t i = 0; i < np; i++)
			worst = fmax(worst, fabs(out[i].e / out[i].e_free - 0.5) / 0.5);
		configs++;
		scene_free(&s);
	}
	tap_ok(bad == 0, "half: every group shaded");
	tap_ok(worst <= 1e-9, "half-covering occluders, %d configurations x %d points (straight, diagonal, "
	       "moved up to 1000 away): e = e_free / 2 to 1e-9 (worst %.3g)", configs, N, worst);
}

/* ---- 3. light and occluder rectangles parallel to the receiver ---- */

/* A horizontal rectangle. */
typedef struct rect {
	double x0, x1, y0, y1, h;
} rect;

/* The central projection from (px, py, 0) of occluder r onto the plane z = hl. */
static rect project_rect(rect r, double px, double py, double hl)
{
	double k = hl / r.h;
	rect p = { px + k * (r.x0 - px), px + k * (r.x1 - px), py + k * (r.y0 - py), py + k * (r.y1 - py), hl };
	return p;
}

/* The intersection of two rectangles (empty ones have x1 <= x0). */
static rect meet(rect a, rect b)
{
	rect r = { fmax(a.x0, b.x0), fmin(a.x1, b.x1), fmax(a.y0, b.y0), fmin(a.y1, b.y1), a.h };
	return r;
}

/* Closed-form visible irradiance: the light minus the projections of one or two occluders. */
static double parallel_closed_form(rect l, const rect *o, int no, double px, double py)
{
	double e = rect_e(l.x0, l.x1, l.y0, l.y1, l.h, px, py);
	rect p0 = meet(l, project_rect(o[0], px, py, l.h));
	e -= rect_e(p0.x0, p0.x1, p0.y0, p0.y1, l.h, px, py);
	if (no > 1) {
		rect p1 = meet(l, project_rect(o[1], px, py, l.h)), both = meet(p0, p1);
		e -= rect_e(p1.x0, p1.x1, p1.y0, p1.y1, l.h, px, py);
		e += rect_e(both.x0, both.x1, both.y0, both.y1, l.h, px, py);
	}
	return e;
}

/* Adds a rectangle occluder, split into triangles along a diagonal (and more when fine). */
static void add_rect_occluder(scene *s, rect r, bool fine)
{
	if (!fine) {
		add_quad(s, v3_make(r.x0, r.y0, r.h), v3_make(r.x1, r.y0, r.h), v3_make(r.x1, r.y1, r.h),
			 v3_make(r.x0, r.y1, r.h), 0);
		return;
	}
	/* a 3 x 2 grid of quads: seams and shared vertices inside the occluder */
	for (int j = 0; j < 2; j++)
		for (int i = 0; i < 3; i++) {
			double xa = r.x0 + (r.x1 - r.x0) * i / 3, xb = r.x0 + (r.x1 - r.x0) * (i + 1) / 3;
			double ya = r.y0 + (r.y1 - r.y0) * j / 2, yb = r.y0 + (r.y1 - r.y0) * (j + 1) / 2;
			add_quad(s, v3_make(xa, ya, r.h), v3_make(xb, ya, r.h), v3_make(xb, yb, r.h), v3_make(xa, yb, r.h), 0);
		}
}

static void test_parallel(void)
{
	enum { NX = 30, NY = 24 };
	static shade_point pts[NX * NY];
	static shade_result out[NX * NY];
	double worst = 0;
	int bad = 0, umbra = 0, penumbra = 0, lit = 0;
	for (int c = 0; c < 12; c++) {
		scene s = { 0 };
		rect l = { -0.5, 0.5, -0.4, 0.6, 2 };
		l.x0 += uniform(-0.3, 0.3), l.x1 += uniform(-0.3, 0.3), l.h = uniform(1.5, 3);
		rect o[2] = { { -0.4, 0.5, -0.45, 0.4, l.h * uniform(0.4, 0.7) },
			      { 0.1, 0.9, 0.2, 0.7, 0 } };
		o[1].h = l.h * uniform(0.75, 0.9);
		int no = c % 3 == 2 ? 2 : 1;
		add_floor(&s, 40);
		add_rect_light(&s, l.x0, l.x1, l.y0, l.y1, l.h);
		for (int k = 0; k < no; k++)
			add_rect_occluder(&s, o[k], c % 2);
		size_t np = floor_grid(pts, -3, 3, -3, 3, NX, NY);
		if (shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 64, 5, out) != 0)
			bad++;
		for (size_t i = 0; i < np; i++) {
			double want = parallel_closed_form(l, o, no, pts[i].p.x, pts[i].p.y);
			double free_e = rect_e(l.x0, l.x1, l.y0, l.y1, l.h, pts[i].p.x, pts[i].p.y);
			double err = fabs(out[i].e - want) / (fabs(want) + 1e-3 * free_e);
			worst = fmax(worst, err);
			if (want <= 1e-12 * free_e)
				umbra++;
			else if (want < free_e * (1 - 1e-12))
				penumbra++;
			else
				lit++;
		}
		scene_free(&s);
	}
	tap_ok(bad == 0, "parallel: every group shaded");
	tap_diag("parallel: %d umbra, %d penumbra, %d lit points", umbra, penumbra, lit);
	tap_ok(umbra > 100 && penumbra > 1500 && lit > 3000, "parallel: the grid covers umbra, penumbra and lit regions");
	tap_ok(worst <= 1e-7, "parallel rectangles (one or two occluders, seams): closed form to 1e-7 (worst %.3g)", worst);
}

/* ---- references over whole point sets ---- */

/* Compares out[i].e with the reference for the light li of s and the convex
 * occluders occ; returns the worst error relative to e_free + |want| scaled. */
static double compare_ref(const scene *s, size_t li, const shade_point *pts, const shade_result *out,
			  size_t np, const ref_poly *occ, int nocc, int *shadowed)
{
	const scene_light *l = &s->lights[li];
	double worst = 0;
	*shadowed = 0;
	for (size_t i = 0; i < np; i++) {
		double want = ref_visible(l->verts, (int)l->nverts, pts[i].p, pts[i].ng, pts[i].ns, occ, nocc);
		double free_e = ref_visible(l->verts, (int)l->nverts, pts[i].p, pts[i].ng, pts[i].ns, occ, 0);
		double err = fabs(out[i].e - want) / (fabs(want) + 1e-3 * free_e + 1e-300);
		if (err > worst) {
			worst = err;
			if (err > 1e-7)
				tap_diag("point %zu (%.6g %.6g %.6g): e %.12g want %.12g free %.12g (exact free %.12g)", i,
					 pts[i].p.x, pts[i].p.y, pts[i].p.z, out[i].e, want, free_e, out[i].e_free);
		}
		if (want < free_e * 0.999)
			(*shadowed)++;
	}
	return worst;
}

/* Points of the wall x = 0 ... or any plane: a grid o + i/nx*a + j/ny*b with normal n. */
static size_t plane_grid(shade_point *pts, v3 o, v3 a, v3 b, v3 n, int nx, int ny)
{
	size_t k = 0;
	for (int j = 0; j < ny; j++)
		for (int i = 0; i < nx; i++) {
			v3 p = v3_add(v3_add(o, v3_scale(a, (i + 0.5) / nx)), v3_scale(b, (j + 0.5) / ny));
			pts[k] = (shade_point){ p, n, n, 0, (uint32_t)k };
			k++;
		}
	return k;
}

/* Ray-quad test for the stochastic reference: does segment p -> q cross the planar quad? */
static bool segment_hits_quad(v3 p, v3 q, const v3 *v)
{
	v3 n = poly_newell(v, 4);
	double dp = v3_dot(n, v3_sub(p, v[0])), dq = v3_dot(n, v3_sub(q, v[0]));
	if ((dp > 0) == (dq > 0) || dp == dq)
		return false;
	v3 x = v3_madd(p, v3_sub(q, p), dp / (dp - dq));
	for (int i = 0; i < 4; i++)
		if (v3_dot(n, v3_cross(v3_sub(v[(i + 1) % 4], v[i]), v3_sub(x, v[i]))) < 0)
			return false;
	return true;
}

/* ---- 4. the wall beside a wide light (the light straddles the wall's plane) ---- */

static void test_wall(void)
{
	enum { NX = 36, NY = 20 };
	static shade_point pts[NX * NY];
	static shade_result out[NX * NY];
	scene s = { 0 };
	add_floor(&s, 40);
	add_rect_light(&s, -2, 2, -1, 1, 2);
	v3 wall[4] = { { 0, -0.6, 0.4 }, { 0, 0.6, 0.4 }, { 0, 0.6, 1.4 }, { 0, -0.6, 1.4 } };
	add_quad(&s, wall[0], wall[1], wall[2], wall[3], 0);
	size_t np = floor_grid(pts, -3, 3, -2, 2, NX, NY);
	int bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 48, 9, out) != 0, shadowed, left = 0, right = 0;
	ref_poly occ = ref_planar(wall, 4);
	double worst = compare_ref(&s, 0, pts, out, np, &occ, 1, &shadowed);
	for (size_t i = 0; i < np; i++)
		if (out[i].e < 0.99 * out[i].e_free)
			*(pts[i].p.x < 0 ? &left : &right) += 1;
	tap_ok(!bad, "wall: every group shaded");
	tap_diag("wall: %d shadowed points, %d left and %d right of the wall in exact mode", shadowed, left, right);
	tap_ok(left > 50 && right > 50, "wall: shadows on both sides of the wall's plane (two-sided chains)");
	tap_ok(worst <= 1e-7, "wall beside a wide light: exact reference to 1e-7 on %zu points (worst %.3g)", np, worst);
	static shade_result single[NX * NY];
	bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 1, 9, single) != 0;
	double w1 = compare_ref(&s, 0, pts, single, np, &occ, 1, &shadowed);
	tap_ok(!bad && w1 <= 1e-7, "wall, one point per group: exact reference to 1e-7 (worst %.3g)", w1);
	/* an independent stochastic reference: stratified samples of the light, segment tests */
	double zmax = 0;
	int checked = 0;
	for (size_t i = 0; i < np; i += 37) {
		enum { M = 256 };
		double sum = 0, sum2 = 0;
		v3 p = pts[i].p;
		for (int a = 0; a < M; a++)
			for (int b = 0; b < M; b++) {
				v3 x = { -2 + 4 * (a + uniform(0, 1)) / M, -1 + 2 * (b + uniform(0, 1)) / M, 2 };
				v3 d = v3_sub(x, p);
				double r2 = v3_dot(d, d), f = d.z * d.z / (r2 * r2) * 8;
				if (segment_hits_quad(p, x, wall))
					f = 0;
				sum += f, sum2 += f * f;
			}
		double mean = sum / (M * M), sd = sqrt(fmax(0, sum2 / (M * M) - mean * mean) / (M * M));
		/* stratification makes the true error far smaller than sd; 4 sd is generous */
		double z = fabs(mean - out[i].e) / (sd + 1e-12);
		zmax = fmax(zmax, z);
		checked++;
	}
	tap_ok(zmax < 4, "wall: %d points agree with a 65536-sample stochastic estimate (worst %.2f sd)", checked, zmax);
	scene_free(&s);
}

/* ---- 6. contacts and degeneracies ---- */

/* Drops the grid points inside the footprint [x0,x1]x[y0,y1] (hidden under a box). */
static size_t drop_inside(shade_point *pts, size_t np, double x0, double x1, double y0, double y1)
{
	size_t k = 0;
	for (size_t i = 0; i < np; i++) {
		v3 p = pts[i].p;
		if (p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1)
			continue;
		pts[k] = pts[i];
		pts[k].sample = (uint32_t)k;
		k++;
	}
	return k;
}

/* A box resting on the floor: no light under it, no darkening beyond its shadow. */
static void test_box_on_floor(void)
{
	enum { NX = 40, NY = 30, EXTRA = 160 };
	static shade_point pts[NX * NY + EXTRA];
	static shade_result out[NX * NY + EXTRA];
	scene s = { 0 };
	add_floor(&s, 40);
	add_box(&s, v3_make(-0.5, -0.5, 0), v3_make(0.5, 0.5, 1));
	add_rect_light(&s, 0.5, 2.5, -1, 1, 3);
	size_t np = drop_inside(pts, floor_grid(pts, -3, 3, -2, 2, NX, NY), -0.5, 0.5, -0.5, 0.5);
	/* rows hugging the walls, 1e-4 away, on the shadowed and on the lit side */
	for (int i = 0; i < EXTRA / 4; i++) {
		double t = -0.5 + (i + 0.5) / (EXTRA / 4);
		v3 hug[4] = { { -0.5 - 1e-4, t, 0 }, { 0.5 + 1e-4, t, 0 }, { t, -0.5 - 1e-4, 0 }, { t, 0.5 + 1e-4, 0 } };
		for (int k = 0; k < 4; k++, np++)
			pts[np] = (shade_point){ hug[k], { 0, 0, 1 }, { 0, 0, 1 }, 0, (uint32_t)np };
	}
	int bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 40, 11, out) != 0, shadowed;
	ref_poly box = ref_box(v3_make(-0.5, -0.5, 1e-6), v3_make(0.5, 0.5, 1));
	double worst = compare_ref(&s, 0, pts, out, np, &box, 1, &shadowed);
	tap_ok(!bad, "box on floor: every group shaded");
	tap_ok(shadowed > 200, "box on floor: %d points in its shadow", shadowed);
	tap_ok(worst <= 1e-7, "box resting on the floor, %zu points incl. 1e-4 from its walls: exact reference "
	       "to 1e-7 (worst %.3g)", np, worst);
	scene_free(&s);
}

/* An occluder crossing the light's plane, and a light partly below the receiver's plane. */
static void test_crossings(void)
{
	enum { NX = 30, NY = 30 };
	static shade_point pts[NX * NY];
	static shade_result out[NX * NY];
	scene s = { 0 };
	add_floor(&s, 40);
	add_rect_light(&s, -1, 1, -1, 1, 2);
	v3 blade[4] = { { 0.3, -0.5, 0.5 }, { 0.3, 0.5, 0.5 }, { 0.3, 0.5, 4 }, { 0.3, -0.5, 4 } };
	add_quad(&s, blade[0], blade[1], blade[2], blade[3], 0);
	size_t np = floor_grid(pts, -3, 3, -3, 3, NX, NY);
	int bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 30, 13, out) != 0, shadowed;
	ref_poly occ = ref_planar(blade, 4);
	double worst = compare_ref(&s, 0, pts, out, np, &occ, 1, &shadowed);
	tap_ok(!bad && shadowed > 100, "occluder through the light's plane: %d shadowed points", shadowed);
	tap_ok(worst <= 1e-7, "occluder through the light's plane: exact reference to 1e-7 (worst %.3g)", worst);
	scene_free(&s);

	scene t = { 0 };
	add_floor(&t, 40);
	/* a tilted light crossing z = 0, emitting towards -y, and a plate in front of it */
	v3 lv[4] = { { 1, 1, -0.6 }, { 1, 1.8, 1.6 }, { -1, 1.8, 1.6 }, { -1, 1, -0.6 } };
	add_light(&t, lv, 4, false);
	if (t.lights[0].normal.y > 0)
		tap_diag("tilted light emits the wrong way");
	v3 plate[4] = { { -0.4, 0.3, 0.2 }, { 0.4, 0.3, 0.2 }, { 0.4, 0.3, 0.7 }, { -0.4, 0.3, 0.7 } };
	add_quad(&t, plate[0], plate[1], plate[2], plate[3], 0);
	np = floor_grid(pts, -2.5, 2.5, -3, 0.9, NX, NY);
	bad = shade(&t, 0, v3_make(0, 0, 1), 0, pts, np, 30, 17, out) != 0;
	occ = ref_planar(plate, 4);
	worst = compare_ref(&t, 0, pts, out, np, &occ, 1, &shadowed);
	double vis_worst = -INFINITY;
	for (size_t i = 0; i < np; i++)
		vis_worst = fmax(vis_worst, out[i].visible - 1);
	tap_ok(!bad && shadowed > 100, "light partly below the receiver: %d shadowed points", shadowed);
	tap_ok(worst <= 1e-7, "light partly below the receiver: exact reference to 1e-7 (worst %.3g)", worst);
	tap_ok(vis_worst < -0.05, "light partly below the receiver: its hidden part is not counted visible (%.3g)", vis_worst);
	scene_free(&t);
}

/* Coplanar occluders touching along an edge (with T-junctions), and plates meeting at an edge. */
static void test_touching(void)
{
	enum { NX = 32, NY = 32 };
	static shade_point pts[NX * NY];
	static shade_result out[NX * NY];
	scene s = { 0 };
	add_floor(&s, 40);
	add_rect_light(&s, -1, 1, -0.8, 1.2, 2.5);
	/* left half as two triangles, right half as four: the seam x = 0 has T-junctions */
	add_quad(&s, v3_make(-0.5, -0.5, 1), v3_make(0, -0.5, 1), v3_make(0, 0.5, 1), v3_make(-0.5, 0.5, 1), 0);
	add_quad(&s, v3_make(0, -0.5, 1), v3_make(0.5, -0.5, 1), v3_make(0.5, -1.0 / 6, 1), v3_make(0, -1.0 / 6, 1), 0);
	add_quad(&s, v3_make(0, -1.0 / 6, 1), v3_make(0.5, -1.0 / 6, 1), v3_make(0.5, 0.5, 1), v3_make(0, 0.5, 1), 0);
	/* a vertical plate hanging from the union's edge x = 0.5 */
	v3 hang[4] = { { 0.5, -0.5, 0.4 }, { 0.5, 0.5, 0.4 }, { 0.5, 0.5, 1 }, { 0.5, -0.5, 1 } };
	add_quad(&s, hang[0], hang[1], hang[2], hang[3], 0);
	size_t np = floor_grid(pts, -3, 3, -3, 3, NX, NY);
	int bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 64, 19, out) != 0, shadowed;
	v3 top[4] = { { -0.5, -0.5, 1 }, { 0.5, -0.5, 1 }, { 0.5, 0.5, 1 }, { -0.5, 0.5, 1 } };
	ref_poly occ[2] = { ref_planar(top, 4), ref_planar(hang, 4) };
	double worst = compare_ref(&s, 0, pts, out, np, occ, 2, &shadowed);
	tap_ok(!bad && shadowed > 200, "touching occluders: %d shadowed points", shadowed);
	tap_ok(worst <= 1e-7, "coplanar occluders with T-junctions and a plate meeting them at an edge: exact "
	       "reference to 1e-7 (worst %.3g)", worst);
	scene_free(&s);
}

/* A closed tessellated sphere over the floor: no light through its seams. */
static void test_sphere(void)
{
	enum { NX = 36, NY = 36 };
	static shade_point pts[NX * NY];
	static shade_result out[NX * NY];
	scene s = { 0 };
	add_floor(&s, 40);
	add_rect_light(&s, -1, 1, -0.7, 1.3, 3);
	size_t first = s.npos;
	add_sphere(&s, v3_make(0.2, 0, 1.2), 0.5, 24, 12, false);
	ref_poly sph = { .n = 0, .solid = true };
	for (size_t i = first; i < s.npos && sph.n < REF_MAX; i++)
		sph.v[sph.n++] = s.pos[i];
	size_t np = floor_grid(pts, -2, 2.4, -2.2, 2.2, NX, NY);
	int bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 36, 23, out) != 0, shadowed;
	double worst = compare_ref(&s, 0, pts, out, np, &sph, 1, &shadowed);
	tap_ok(!bad && shadowed > 200, "sphere: %d shadowed points (%zu triangles)", shadowed, s.ntris - 2);
	tap_ok(worst <= 1e-7, "closed sphere mesh over the floor: the projected hull reference to 1e-7 (worst %.3g)", worst);
	/* every point its own group: the trees of single points keep only what they need */
	bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 1, 23, out) != 0;
	worst = compare_ref(&s, 0, pts, out, np, &sph, 1, &shadowed);
	tap_ok(!bad && worst <= 1e-7, "sphere, one point per group: the reference to 1e-7 (worst %.3g)", worst);
	scene_free(&s);
}

/* Spheres whose shadows overlap (one above the other: their projections
 * overlap from most points, so coverage by several layers), and a sphere
 * open at its top pole (its rim edges bound nothing, yet every line through
 * the hole from below still leaves through its far side). */
static void test_sphere_layers(void)
{
	enum { NX = 30, NY = 30 };
	static shade_point pts[NX * NY];
	static shade_result out[NX * NY];
	for (int open = 0; open < 2; open++) {
		scene s = { 0 };
		add_floor(&s, 40);
		add_rect_light(&s, -1, 1, -0.7, 1.3, 3);
		ref_poly sph[2] = { { .n = 0, .solid = true }, { .n = 0, .solid = true } };
		for (int k = 0; k < 2 - open; k++) {
			size_t first = s.npos;
			add_sphere(&s, v3_make(0.2 - 0.25 * k, 0.1 * k, 1.0 + 0.9 * k), 0.4 - 0.1 * k, 20, 10, open);
			for (size_t i = first; i < s.npos && sph[k].n < REF_MAX; i++)
				sph[k].v[sph[k].n++] = s.pos[i];
		}
		size_t np = floor_grid(pts, -2, 2.4, -2.2, 2.2, NX, NY);
		int shadowed, bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 30, 29, out) != 0;
		double worst = compare_ref(&s, 0, pts, out, np, sph, 2 - open, &shadowed);
		tap_ok(!bad && shadowed > 150 && worst <= 1e-7, "%s: the reference to 1e-7 on %d shadowed points (worst %.3g)",
		       open ? "sphere open at its top" : "two spheres, overlapping shadows", shadowed, worst);
		scene_free(&s);
	}
}

/* A closed room around the light (its faces must all stay), a closed pillar
 * inside (its back faces may go), and an open box (its back faces must stay). */
static void test_closed_and_open(void)
{
	enum { NX = 30, NY = 30 };
	static shade_point pts[NX * NY];
	static shade_result out[NX * NY];
	scene s = { 0 };
	add_box(&s, v3_make(-4, -4, 0), v3_make(4, 4, 4)); /* the room: the floor is its bottom face */
	add_rect_light(&s, -0.6, 0.6, -0.6, 0.6, 3.5);
	add_box(&s, v3_make(0.8, -0.3, 0.5), v3_make(1.4, 0.3, 2.5));
	/* an open box without a lid: bottom and four walls, 2 triangles each */
	v3 lo = { -1.6, -0.4, 1.2 }, hi = { -0.8, 0.4, 1.8 };
	v3 faces[5][4] = {
		{ { lo.x, lo.y, lo.z }, { lo.x, hi.y, lo.z }, { hi.x, hi.y, lo.z }, { hi.x, lo.y, lo.z } },
		{ { lo.x, lo.y, lo.z }, { hi.x, lo.y, lo.z }, { hi.x, lo.y, hi.z }, { lo.x, lo.y, hi.z } },
		{ { hi.x, lo.y, lo.z }, { hi.x, hi.y, lo.z }, { hi.x, hi.y, hi.z }, { hi.x, lo.y, hi.z } },
		{ { hi.x, hi.y, lo.z }, { lo.x, hi.y, lo.z }, { lo.x, hi.y, hi.z }, { hi.x, hi.y, hi.z } },
		{ { lo.x, hi.y, lo.z }, { lo.x, lo.y, lo.z }, { lo.x, lo.y, hi.z }, { lo.x, hi.y, hi.z } } };
	size_t first = s.ntris;
	for (int f = 0; f < 5; f++)
		add_quad(&s, faces[f][0], faces[f][1], faces[f][2], faces[f][3], 0);
	hand_object(&s, "mesh", first);
	size_t np = floor_grid(pts, -3.5, 3.5, -3.5, 3.5, NX, NY);
	int bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 36, 37, out) != 0, shadowed;
	ref_poly occ[6] = { ref_box(v3_make(0.8, -0.3, 0.5), v3_make(1.4, 0.3, 2.5)) };
	for (int f = 0; f < 5; f++)
		occ[1 + f] = ref_planar(faces[f], 4);
	double worst = compare_ref(&s, 0, pts, out, np, occ, 6, &shadowed);
	tap_ok(!bad && shadowed > 100, "room, pillar and open box: %d shadowed points", shadowed);
	tap_ok(worst <= 1e-7, "light inside a closed room, a closed pillar, an open box: exact reference to 1e-7 "
	       "(worst %.3g)", worst);
	scene_free(&s);

	/* a closed room wound inside out around the floor points, the light
	 * outside it, and in the same object a larger box wound outwards: the
	 * object's surfaces disagree, so none of its faces may go (the ceiling,
	 * facing away from the light by its winding, keeps the room dark) */
	scene u = { 0 };
	add_floor(&u, 40);
	add_rect_light(&u, -1, 1, -1, 1, 5);
	add_box(&u, v3_make(-3, -3, -0.5), v3_make(3, 3, 3));
	for (size_t i = u.ntris - 12; i < u.ntris; i++) {
		uint32_t tmp = u.tris[i].v[1];
		u.tris[i].v[1] = u.tris[i].v[2];
		u.tris[i].v[2] = tmp;
	}
	add_box(&u, v3_make(10, 10, -5), v3_make(20, 20, 4));
	for (size_t i = u.ntris - 12; i < u.ntris; i++)
		u.tris[i].object = 0;
	u.objects[0].ntris = 24;
	u.nobjects = 1;
	np = floor_grid(pts, -2, 2, -2, 2, NX, NY);
	bad = shade(&u, 0, v3_make(0, 0, 1), 0, pts, np, 36, 43, out) != 0;
	double most = 0;
	for (size_t i = 0; i < np; i++)
		most = fmax(most, out[i].e / out[i].e_free);
	tap_ok(!bad && most == 0, "a closed room wound inside out, in one object with an outward box, stays dark "
	       "(largest e/e_free %.3g)", most);
	scene_free(&u);

	/* a square ring of four boxes as one closed object: its inside must not
	 * fill the hole that the light shines through */
	scene r = { 0 };
	add_floor(&r, 40);
	add_rect_light(&r, -0.5, 0.5, -0.5, 0.5, 3);
	v3 lo4[4] = { { -1, -1, 1 }, { 0.6, -1, 1 }, { -0.6, -1, 1 }, { -0.6, 0.6, 1 } };
	v3 hi4[4] = { { -0.6, 1, 1.8 }, { 1, 1, 1.8 }, { 0.6, -0.6, 1.8 }, { 0.6, 1, 1.8 } };
	size_t ring_first = r.ntris;
	ref_poly ring[4];
	for (int k = 0; k < 4; k++) {
		add_box(&r, lo4[k], hi4[k]);
		ring[k] = ref_box(lo4[k], hi4[k]);
	}
	r.nobjects = 1;
	r.objects[0].first_tri = (uint32_t)ring_first;
	r.objects[0].ntris = (uint32_t)(r.ntris - ring_first);
	for (size_t i = ring_first; i < r.ntris; i++)
		r.tris[i].object = 0;
	np = floor_grid(pts, -2.5, 2.5, -2.5, 2.5, NX, NY);
	bad = shade(&r, 0, v3_make(0, 0, 1), 0, pts, np, 36, 47, out) != 0;
	worst = compare_ref(&r, 0, pts, out, np, ring, 4, &shadowed);
	tap_ok(!bad && shadowed > 100 && worst <= 1e-7, "a ring of boxes lets the light through its hole: exact "
	       "reference to 1e-7 (%d shadowed, worst %.3g)", shadowed, worst);
	scene_free(&r);

	/* a closed lantern around the light, the floor outside it: no light at all */
	scene t = { 0 };
	add_floor(&t, 40);
	add_rect_light(&t, -0.5, 0.5, -0.5, 0.5, 2);
	add_box(&t, v3_make(-1, -1, 1), v3_make(1, 1, 3));
	np = floor_grid(pts, -3, 3, -3, 3, NX, NY);
	bad = shade(&t, 0, v3_make(0, 0, 1), 0, pts, np, 36, 41, out) != 0;
	most = 0;
	for (size_t i = 0; i < np; i++)
		most = fmax(most, out[i].e / out[i].e_free);
	tap_ok(!bad && most == 0, "a light inside a closed lantern lights nothing outside it (largest e/e_free %.3g)", most);
	scene_free(&t);
}

/* A wall receiver beside the light: the light straddles the receiver's plane and is seen at grazing angles. */
static void test_grazing(void)
{
	enum { NX = 30, NY = 30 };
	static shade_point pts[NX * NY];
	static shade_result out[NX * NY];
	scene s = { 0 };
	add_quad(&s, v3_make(0, -5, 0), v3_make(0, 5, 0), v3_make(0, 5, 5), v3_make(0, -5, 5), 0);
	add_rect_light(&s, -0.5, 1.5, -1, 1, 2);
	v3 plate[4] = { { 0.1, -0.3, 1.5 }, { 0.6, -0.3, 1.5 }, { 0.6, 0.3, 1.5 }, { 0.1, 0.3, 1.5 } };
	add_quad(&s, plate[0], plate[1], plate[2], plate[3], 0);
	size_t np = plane_grid(pts, v3_make(0, -2, 0), v3_make(0, 4, 0), v3_make(0, 0, 1.999), v3_make(1, 0, 0), NX, NY);
	int bad = shade(&s, 0, v3_make(1, 0, 0), 0, pts, np, 30, 29, out) != 0, shadowed;
	ref_poly occ = ref_planar(plate, 4);
	double worst = compare_ref(&s, 0, pts, out, np, &occ, 1, &shadowed);
	tap_ok(!bad && shadowed > 50, "grazing: %d shadowed points on the wall", shadowed);
	tap_ok(worst <= 1e-7, "wall receiver at grazing incidence, light straddling its plane: exact reference "
	       "to 1e-7 (worst %.3g)", worst);
	/* the same with bent shading normals */
	for (size_t i = 0; i < np; i++) {
		double a = uniform(-0.3, 0.3), b = uniform(-0.3, 0.3);
		pts[i].ns = v3_norm(v3_make(1, a, b));
	}
	bad = shade(&s, 0, v3_make(1, 0, 0), 0, pts, np, 30, 29, out) != 0;
	worst = compare_ref(&s, 0, pts, out, np, &occ, 1, &shadowed);
	double free_worst = 0;
	for (size_t i = 0; i < np; i++) {
		double lf = light_irradiance_free(&s.lights[0], pts[i].p, pts[i].ng, pts[i].ns);
		free_worst = fmax(free_worst, fabs(out[i].e_free - lf) / fmax(lf, 1e-3));
	}
	tap_ok(!bad && worst <= 1e-7, "bent shading normals: exact reference to 1e-7 (worst %.3g)", worst);
	tap_ok(free_worst <= 1e-7, "bent shading normals: e_free agrees with light_irradiance_free (worst %.3g)", free_worst);
	scene_free(&s);
}

/* ---- point lights, determinism, counters ---- */

/* True when segment p -> q crosses the box [lo, hi] (slab test). */
static bool segment_hits_box(v3 p, v3 q, v3 lo, v3 hi)
{
	double t0 = 0, t1 = 1;
	for (int a = 0; a < 3; a++) {
		double o = v3_at(p, a), d = v3_at(q, a) - o, l = v3_at(lo, a), h = v3_at(hi, a);
		if (d == 0) {
			if (o < l || o > h)
				return false;
			continue;
		}
		double ta = (l - o) / d, tb = (h - o) / d;
		t0 = fmax(t0, fmin(ta, tb));
		t1 = fmin(t1, fmax(ta, tb));
	}
	return t0 <= t1;
}

static void test_point_light(void)
{
	enum { NX = 40, NY = 40 };
	static shade_point pts[NX * NY];
	static shade_result out[NX * NY];
	scene s = { 0 };
	add_floor(&s, 40);
	v3 lo = { -0.5, -0.5, 0 }, hi = { 0.5, 0.5, 1 };
	add_box(&s, lo, hi);
	s.lights = calloc(1, sizeof *s.lights);
	s.nlights = 1;
	s.lights[0].kind = SCENE_LIGHT_POINT;
	s.lights[0].centre = v3_make(0.7, 0.3, 3);
	size_t np = drop_inside(pts, floor_grid(pts, -3, 3, -3, 3, NX, NY), -0.5, 0.5, -0.5, 0.5);
	int bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 50, 31, out) != 0, wrong = 0, dark = 0;
	double worst = 0;
	for (size_t i = 0; i < np; i++) {
		v3 d = v3_sub(s.lights[0].centre, pts[i].p);
		double r2 = v3_dot(d, d), want_free = d.z / sqrt(r2) / r2;
		bool hidden = segment_hits_box(pts[i].p, s.lights[0].centre, v3_make(-0.5, -0.5, 1e-9), hi);
		double want = hidden ? 0 : want_free;
		dark += hidden;
		worst = fmax(worst, fabs(out[i].e_free - want_free) / want_free);
		if (fabs(out[i].e - want) > 1e-12 * want_free || out[i].visible != (hidden ? 0 : 1))
			wrong++;
	}
	tap_ok(!bad && dark > 20, "point light: %d points in the box's shadow", dark);
	tap_ok(wrong == 0 && worst < 1e-14, "point light: cos/r^2 and the exact segment test on %zu points (%d wrong)", np, wrong);
	scene_free(&s);
}

/* The same seed gives the same bits; another seed (another random occluder
 * order) gives the same values to rounding. */
static void test_determinism(void)
{
	enum { NX = 24, NY = 24 };
	static shade_point pts[NX * NY];
	static shade_result a[NX * NY], b[NX * NY], c[NX * NY];
	scene s = { 0 };
	add_floor(&s, 40);
	add_rect_light(&s, -1, 1, -0.7, 1.3, 3);
	add_sphere(&s, v3_make(0.2, 0, 1.2), 0.5, 16, 8, false);
	add_box(&s, v3_make(-1.5, -1, 0.2), v3_make(-1, 0.5, 0.8));
	size_t np = floor_grid(pts, -2.5, 2.5, -2.5, 2.5, NX, NY);
	int bad = shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 48, 77, a) != 0;
	bad |= shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 48, 77, b) != 0;
	bad |= shade(&s, 0, v3_make(0, 0, 1), 0, pts, np, 48, 12345, c) != 0;
	double ea[NX * NY], ec[NX * NY];
	for (size_t i = 0; i < np; i++)
		ea[i] = a[i].e, ec[i] = c[i].e;
	tap_ok(!bad && memcmp(a, b, np * sizeof *a) == 0, "the same seed gives identical results");
	double w = worst_rel(ec, ea, np, 1e-3 * a[np / 2].e_free);
	tap_ok(w < 1e-9, "another seed changes nothing beyond rounding (worst %.3g)", w);
	scene_free(&s);
}

/* --stats counters after one shading run. */
static void test_stats(void)
{
	enum { N = 100 };
	static shade_point pts[N];
	static shade_result out[N];
	scene s = { 0 };
	add_floor(&s, 40);
	add_rect_light(&s, -1, 1, -1, 1, 3);
	add_box(&s, v3_make(-0.3, -0.3, 1), v3_make(0.3, 0.3, 1.5));
	size_t np = floor_grid(pts, -1, 1, -1, 1, 10, 10);
	bvh *b = bvh_build(&s, 1);
	exact_worker *w = exact_worker_new(&s, b, 1, NULL);
	shade_group g = { { 0, 0, 1 }, 0, 1, 0, np };
	int rc = exact_shade_group(w, 0, &g, pts, out);
	exact_stats st = { 0 };
	exact_stats_add(w, &st);
	tap_ok(rc == 0 && st.groups == 1 && st.queries == np, "stats: 1 group, %llu queries",
	       (unsigned long long)st.queries);
	tap_ok(st.occluders_sum == 11 && st.occluders_max == 11, "stats: occluders: the box's 10 triangles but its back faces, a section of its inside (%llu)",
	       (unsigned long long)st.occluders_sum);
	tap_ok(st.nodes_sum > 3 && st.peak_tree_bytes > 0 && st.fragments >= np,
	       "stats: %llu nodes, %llu bytes, %llu visible fragments", (unsigned long long)st.nodes_sum,
	       (unsigned long long)st.peak_tree_bytes, (unsigned long long)st.fragments);
	exact_worker_free(w);
	bvh_free(b);
	scene_free(&s);
}

int main(void)
{
	test_unoccluded();
	test_half();
	test_parallel();
	test_wall();
	test_box_on_floor();
	test_crossings();
	test_touching();
	test_sphere();
	test_sphere_layers();
	test_closed_and_open();
	test_grazing();
	test_point_light();
	test_determinism();
	test_stats();
	return tap_done();
}
