/* tests/convex.c: which triangle sets are closed convex primitives, and
 * whether one hides a light polygon from a point, against segment tests. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "convex.h"
#include "handscene.h"
#include "tap.h"

#define PI 3.14159265358979323846

/* A deterministic generator for test configurations. */
static uint64_t rng_state = 0x9e3779b97f4a7c15ull;

/* Uniform double in [lo, hi). */
static double uniform(double lo, double hi)
{
	rng_state ^= rng_state << 13;
	rng_state ^= rng_state >> 7;
	rng_state ^= rng_state << 17;
	return lo + (hi - lo) * (double)(rng_state >> 11) * 0x1.0p-53;
}

/* Appends the faces of box lo-hi (outward, two triangles each) without
 * skip (-1: none) and, when dent, with the centre of its top face pushed in. */
static void add_box_faces(scene *s, v3 lo, v3 hi, int skip, bool dent, uint32_t flags)
{
	static const int f[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
				     { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
	uint32_t base = (uint32_t)s->npos;
	for (int i = 0; i < 8; i++)
		hand_vertex(s, v3_make(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z));
	for (int i = 0; i < 6; i++) {
		if (i == skip)
			continue;
		const int *q = f[i];
		if (dent && i == 1) {
			/* the top face as four triangles around a centre pushed down */
			v3 m = v3_make((lo.x + hi.x) / 2, (lo.y + hi.y) / 2, hi.z - 0.3 * (hi.z - lo.z));
			uint32_t c = hand_vertex(s, m);
			for (int k = 0; k < 4; k++)
				hand_tri(s, c, base + (uint32_t)q[k], base + (uint32_t)q[(k + 1) % 4], flags);
			continue;
		}
		hand_tri(s, base + (uint32_t)q[0], base + (uint32_t)q[1], base + (uint32_t)q[2], flags);
		hand_tri(s, base + (uint32_t)q[0], base + (uint32_t)q[2], base + (uint32_t)q[3], flags);
	}
}

/* Appends a UV sphere (nu around, nv from pole to pole), outward. */
static void add_sphere_faces(scene *s, v3 c, double r, int nu, int nv)
{
	uint32_t top = hand_vertex(s, v3_add(c, v3_make(0, 0, r))), first = (uint32_t)s->npos;
	for (int j = 1; j < nv; j++)
		for (int i = 0; i < nu; i++) {
			double th = PI * j / nv, ph = 2 * PI * i / nu;
			hand_vertex(s, v3_add(c, v3_make(r * sin(th) * cos(ph), r * sin(th) * sin(ph), r * cos(th))));
		}
	uint32_t bottom = hand_vertex(s, v3_add(c, v3_make(0, 0, -r)));
	for (int i = 0; i < nu; i++) {
		uint32_t a = first + (uint32_t)i, b = first + (uint32_t)((i + 1) % nu);
		hand_tri(s, top, a, b, 0);
		uint32_t la = first + (uint32_t)((nv - 2) * nu + i), lb = first + (uint32_t)((nv - 2) * nu + (i + 1) % nu);
		hand_tri(s, bottom, lb, la, 0);
	}
	for (int j = 0; j + 2 < nv; j++)
		for (int i = 0; i < nu; i++) {
			uint32_t a = first + (uint32_t)(j * nu + i), b = first + (uint32_t)(j * nu + (i + 1) % nu);
			hand_tri(s, a, a + (uint32_t)nu, b + (uint32_t)nu, 0);
			hand_tri(s, a, b + (uint32_t)nu, b, 0);
		}
}

/* The primitive of triangle tri (CVX_NONE when none). */
static uint32_t prim_of(cvx_set *c, uint32_t tri)
{
	uint32_t id = CVX_NONE;
	if (cvx_of(c, tri, &id) != 0)
		return CVX_NONE - 1;
	return id;
}

/* True when every triangle of object o has primitive id (or all none when id is CVX_NONE). */
static bool object_is(cvx_set *c, const scene *s, uint32_t o, uint32_t id)
{
	const scene_object *ob = &s->objects[o];
	for (uint32_t i = 0; i < ob->ntris; i++)
		if (prim_of(c, ob->first_tri + i) != id)
			return false;
	return true;
}

/* Which sets are primitives: closed convex ones, not open, dented,
 * doubled or shadowless ones. */
static void test_classify(void)
{
	scene s;
	memset(&s, 0, sizeof s);
	size_t f = s.ntris;
	add_box_faces(&s, v3_make(0, 0, 0), v3_make(1, 2, 3), -1, false, 0);
	hand_object(&s, "mesh", f); /* 0: a box */
	f = s.ntris;
	add_sphere_faces(&s, v3_make(5, 0, 0), 1, 24, 12);
	hand_object(&s, "mesh", f); /* 1: a sphere */
	f = s.ntris;
	add_box_faces(&s, v3_make(0, 5, 0), v3_make(1, 6, 1), 3, false, 0);
	hand_object(&s, "mesh", f); /* 2: a box without one face */
	f = s.ntris;
	add_box_faces(&s, v3_make(0, 8, 0), v3_make(1, 9, 1), -1, true, 0);
	hand_object(&s, "mesh", f); /* 3: a closed box with a dent */
	f = s.ntris;
	add_box_faces(&s, v3_make(3, 8, 0), v3_make(4, 9, 1), -1, false, SCENE_TRI_NO_SHADOW);
	hand_object(&s, "mesh", f); /* 4: a box that casts no shadow */
	f = s.ntris;
	uint32_t a = hand_vertex(&s, v3_make(0, 0, 9)), b = hand_vertex(&s, v3_make(1, 0, 9)), c = hand_vertex(&s, v3_make(0, 1, 9));
	uint32_t d = hand_vertex(&s, v3_make(0, 0, 10));
	hand_tri(&s, a, b, c, 0), hand_tri(&s, a, c, b, 0), hand_tri(&s, a, b, d, 0), hand_tri(&s, a, d, b, 0);
	hand_object(&s, "mesh", f); /* 5: two triangles, each doubled in the opposite order */
	f = s.ntris;
	add_box_faces(&s, v3_make(10, 0, 0), v3_make(11, 1, 1), -1, false, 0);
	add_box_faces(&s, v3_make(12, 0, 0), v3_make(13, 1, 1), -1, false, 0);
	hand_object(&s, "mesh", f); /* 6: two boxes in one object (a union) */
	cvx_set *cs = cvx_new(&s);
	uint32_t box = prim_of(cs, s.objects[0].first_tri), sphere = prim_of(cs, s.objects[1].first_tri);
	tap_ok(box != CVX_NONE && object_is(cs, &s, 0, box), "a box is a primitive");
	tap_ok(sphere != CVX_NONE && sphere != box && object_is(cs, &s, 1, sphere), "a sphere is a primitive");
	tap_ok(object_is(cs, &s, 2, CVX_NONE), "a box without one face is none");
	tap_ok(object_is(cs, &s, 3, CVX_NONE), "a closed box with a dent is none");
	tap_ok(object_is(cs, &s, 4, CVX_NONE), "a box that casts no shadow is none");
	tap_ok(object_is(cs, &s, 5, CVX_NONE), "doubled triangles are none");
	uint32_t u0 = prim_of(cs, s.objects[6].first_tri), u1 = prim_of(cs, s.objects[6].first_tri + 12);
	tap_ok(u0 != CVX_NONE && u1 != CVX_NONE && u0 != u1 && prim_of(cs, s.objects[6].first_tri + 11) == u0 &&
		       prim_of(cs, s.objects[6].first_tri + 23) == u1,
	       "two boxes of one object are two primitives");
	cvx_free(cs);
	scene_free(&s);
}

/* True when the segment p-q (world) meets triangle a b c (Möller-Trumbore, inside). */
static bool segment_hits(v3 p, v3 q, v3 a, v3 b, v3 c)
{
	v3 d = v3_sub(q, p), e1 = v3_sub(b, a), e2 = v3_sub(c, a), pv = v3_cross(d, e2);
	double det = v3_dot(e1, pv);
	if (fabs(det) < 1e-300)
		return false;
	v3 tv = v3_sub(p, a), qv = v3_cross(tv, e1);
	double u = v3_dot(tv, pv) / det, v = v3_dot(d, qv) / det, t = v3_dot(e2, qv) / det;
	return u >= 0 && v >= 0 && u + v <= 1 && t > 0 && t < 1;
}

/* True when segment p-q meets a triangle of object o. */
static bool object_blocks(const scene *s, uint32_t o, v3 p, v3 q)
{
	const scene_object *ob = &s->objects[o];
	for (uint32_t i = 0; i < ob->ntris; i++) {
		const scene_tri *t = &s->tris[ob->first_tri + i];
		if (segment_hits(p, q, s->pos[t->v[0]], s->pos[t->v[1]], s->pos[t->v[2]]))
			return true;
	}
	return false;
}

/* The frame of a light plane through origin with normal ez (pointing to the points). */
static shaft_frame frame_of(v3 origin, v3 ez)
{
	ez = v3_norm(ez);
	v3 ex = v3_norm(v3_cross(fabs(ez.x) < 0.9 ? v3_make(1, 0, 0) : v3_make(0, 1, 0), ez));
	return (shaft_frame){ origin, ex, v3_cross(ez, ex), ez };
}

/* cvx_hides against segments from the point to a grid over the light: it
 * must never say hidden when a segment passes, and it must say hidden for
 * most of the configurations where every segment is blocked clearly. */
static void test_hides(void)
{
	scene s;
	memset(&s, 0, sizeof s);
	size_t f = s.ntris;
	add_box_faces(&s, v3_make(-1, -1, 4), v3_make(1, 1.5, 5), -1, false, 0);
	hand_object(&s, "mesh", f);
	f = s.ntris;
	add_sphere_faces(&s, v3_make(0.3, -0.2, 5), 1.2, 32, 16);
	hand_object(&s, "mesh", f);
	cvx_set *cs = cvx_new(&s);
	int wrong = 0, hidden = 0, blocked_all = 0;
	for (int trial = 0; trial < 4000; trial++) {
		uint32_t o = (uint32_t)(trial & 1);
		uint32_t id = prim_of(cs, s.objects[o].first_tri);
		/* a light above at z ~ 9, a point below at z ~ 0: the frame's z points down to the point */
		v3 lc = v3_make(uniform(-1, 1), uniform(-1, 1), uniform(8.5, 9.5));
		shaft_frame fr = frame_of(lc, v3_make(uniform(-0.2, 0.2), uniform(-0.2, 0.2), -1));
		double r = uniform(0.05, 2.5);
		v3 light[5];
		int n = 3 + trial % 3;
		for (int k = 0; k < n; k++) {
			double a = 2 * PI * (k + uniform(0, 0.3)) / n;
			light[k] = v3_make(r * cos(a), r * sin(a), 0);
		}
		v3 pw = v3_make(uniform(-1.5, 1.5), uniform(-1.5, 1.5), uniform(-0.5, 0.5));
		v3 p = shaft_point_to_frame(&fr, pw);
		bool says = cvx_hides(cs, id, &fr, p, light, n, 10);
		bool all = true;
		for (int i = 0; i <= 16 && all; i++)
			for (int j = 0; j <= 16 - i && all; j++)
				for (int k = 1; k + 1 < n && all; k++) {
					/* points of the fan triangle light[0], light[k], light[k+1] */
					double u = i / 16.0, v = j / 16.0;
					v3 l = v3_add(light[0], v3_add(v3_scale(v3_sub(light[k], light[0]), u),
								     v3_scale(v3_sub(light[k + 1], light[0]), v)));
					all = object_blocks(&s, o, pw, shaft_point_to_world(&fr, l));
				}
		wrong += says && !all;
		hidden += says;
		blocked_all += all;
	}
	tap_diag("%d configurations hidden by cvx_hides, %d with every segment blocked", hidden, blocked_all);
	tap_ok(wrong == 0, "never hidden when a segment to the light passes");
	tap_ok(hidden > 0 && hidden >= blocked_all / 2, "hidden for most configurations where every segment is blocked");
	cvx_free(cs);
	scene_free(&s);
}

/* A primitive that straddles the light plane or reaches the point's height is not used. */
static void test_between(void)
{
	scene s;
	memset(&s, 0, sizeof s);
	add_box_faces(&s, v3_make(-5, -5, 4), v3_make(5, 5, 10), -1, false, 0); /* up through the light at z = 9 */
	hand_object(&s, "mesh", 0);
	cvx_set *cs = cvx_new(&s);
	uint32_t id = prim_of(cs, 0);
	shaft_frame fr = frame_of(v3_make(0, 0, 9), v3_make(0, 0, -1));
	v3 light[4] = { { -1, -1, 0 }, { 1, -1, 0 }, { 1, 1, 0 }, { -1, 1, 0 } };
	tap_ok(id != CVX_NONE && !cvx_hides(cs, id, &fr, shaft_point_to_frame(&fr, v3_make(0, 0, 0)), light, 4, 10),
	       "a box through the light plane hides nothing");
	cvx_free(cs);
	scene_free(&s);
}

int main(void)
{
	test_classify();
	test_hides();
	test_between();
	return tap_done();
}
