/* stochastic.c (tests): the stochastic integrator on hand-built scenes:
 * unbiased on unoccluded points for every estimator and kind of light, exact
 * ratio estimator where nothing occludes, deterministic per point, robust
 * offsets (no acne, no leaking at contacts), sample counts and counters. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "light.h"
#include "stoch_fixture.h"
#include "tap.h"

#define UP v3_make(0, 0, 1)
#define DOWN v3_make(0, 0, -1)

static const char *const est_name[] = { "area", "solid-angle", "ratio" };

/* A worker for scene s with the given estimator, sample count and seed. */
static stoch_worker *worker(const scene *s, const bvh *b, stoch_estimator e, int n, uint64_t seed)
{
	stoch_opts o = { n, e, seed, NULL, NULL };
	stoch_worker *w = stoch_worker_new(s, b, &o);
	if (!w) {
		printf("Bail out! stoch_worker_new failed\n");
		exit(1);
	}
	return w;
}

/* Builds the hierarchy of s or stops. */
static bvh *build(const scene *s)
{
	bvh *b = bvh_build(s, 1);
	if (!b) {
		printf("Bail out! bvh_build failed\n");
		exit(1);
	}
	return b;
}

/* One unoccluded case: a light, a point, and the visible fraction of the light's area. */
typedef struct lit_case {
	const char *name;
	size_t light;
	shade_point pt;
	double visible;
	int samples;
} lit_case;

/* Lambert's formula through light_irradiance_free against Howell's closed form
 * B-3 (a unit square light at height 1 over a point below its corner). */
static void test_howell(void)
{
	scene s;
	fx_init(&s);
	size_t li = fx_area_light(&s, v3_make(0.5, 0.5, 1), v3_make(1, 0, 0), v3_make(0, 1, 0), 4, 4);
	bvh *b = build(&s);
	stoch_worker *w = worker(&s, b, STOCH_AREA, 16, 1);
	shade_point p = fx_point(v3_make(0, 0, 0), UP, UP, 0);
	shade_result r;
	fx_shade(w, li, &p, 1, &r);
	tap_close(r.e_free, V3_PI * 0.13853160599489298, 1e-9, "e_free under a unit square's corner is pi F(1,1,1)");
	stoch_worker_free(w);
	bvh_free(b);
	scene_free(&s);
}

/* Over many seeds, the mean of estimator est at case c against e_free. */
static void check_mean(const scene *s, const bvh *b, const lit_case *c, stoch_estimator est)
{
	enum { SEEDS = 400 };
	fx_stat se = { 0 }, sv = { 0 };
	double e_free = 0;
	bool ratio_exact = true;
	for (int k = 0; k < SEEDS; k++) {
		stoch_worker *w = worker(s, b, est, c->samples, (uint64_t)k * 7919 + 3);
		shade_result r;
		fx_shade(w, c->light, &c->pt, 1, &r);
		stoch_worker_free(w);
		fx_stat_add(&se, r.e);
		fx_stat_add(&sv, r.visible);
		e_free = r.e_free;
		ratio_exact = ratio_exact && r.e == r.e_free;
	}
	if (est == STOCH_RATIO) {
		tap_ok(ratio_exact && e_free > 0, "%s: ratio equals e_free = %.12g exactly for %d seeds", c->name,
		       e_free, SEEDS);
		return;
	}
	double m = fx_mean(&se), tol = 3 * fx_se(&se) + 1e-12 * e_free;
	tap_ok(fabs(m - e_free) <= tol && e_free > 0, "%s: %s mean %.6g vs analytic %.6g (3 SE %.2g)", c->name,
	       est_name[est], m, e_free, tol);
	double mv = fx_mean(&sv), tv = 3 * fx_se(&sv) + 1e-12;
	tap_ok(fabs(mv - c->visible) <= tv, "%s: %s visible fraction %.6g vs %.6g (3 SE %.2g)", c->name,
	       est_name[est], mv, c->visible, tv);
}

/* Unoccluded points under lights of every kind: each estimator is unbiased. */
static void test_unoccluded(void)
{
	scene s;
	fx_init(&s);
	size_t sq = fx_area_light(&s, v3_make(0, 0, 1), v3_make(1, 0, 0), v3_make(0, 1, 0), 5, 5);
	size_t thin = fx_area_light(&s, v3_make(0.5, 0, 0.5), v3_make(6, 0, 0), v3_make(0, 0.1, 0), 16, 2);
	v3 ell[6] = { { -1, -1, 1 }, { -1, 1, 1 }, { 0, 1, 1 }, { 0, 0, 1 }, { 1, 0, 1 }, { 1, -1, 1 } };
	size_t lpoly = fx_polygon_light(&s, ell, 6); /* concave, counter-clockwise seen from below */
	double c60 = cos(V3_PI / 3), s60 = sin(V3_PI / 3);
	size_t tilt = fx_area_light(&s, v3_make(0.3, 0.2, 1.5), v3_make(1.2, 0, 0), v3_make(0, c60, s60), 4, 4);
	size_t below = fx_area_light(&s, v3_make(1, 0, 0.25), v3_make(0, 1, 0), v3_make(0, 0, 1.5), 3, 6);
	size_t disc = fx_circular_light(&s, v3_make(0.2, -0.1, 1), v3_make(1, 0, 0), v3_make(0, 0.7, 0), 24);
	bvh *b = build(&s);
	v3 o = v3_make(0, 0, 0), o2 = v3_make(0, 0, 2);
	v3 ns40 = v3_make(sin(0.7), 0, cos(0.7));
	lit_case cases[] = {
		{ "square above", sq, fx_point(o, UP, UP, 11), 1, 16 },
		{ "square off-centre", sq, fx_point(v3_make(0.7, 0.3, 0), UP, UP, 12), 1, 16 },
		{ "square far aside", sq, fx_point(v3_make(2.5, -1, 0), UP, UP, 13), 1, 16 },
		{ "square, 7 samples (ragged rows)", sq, fx_point(v3_make(0.2, 0.1, 0), UP, UP, 14), 1, 7 },
		{ "square, its 5x5 grid", sq, fx_point(v3_make(-0.3, 0.6, 0), UP, UP, 15), 1, 0 },
		{ "square seen from above (two-sided)", sq, fx_point(o2, DOWN, DOWN, 16), 1, 16 },
		{ "square, tilted shading normal", sq, fx_point(o, UP, ns40, 17), 1, 16 },
		{ "long thin light", thin, fx_point(v3_make(1, 0.2, 0), UP, UP, 18), 1, 32 },
		{ "concave polygon light", lpoly, fx_point(v3_make(0.3, 0.4, 0), UP, UP, 19), 1, 24 },
		{ "tilted light", tilt, fx_point(v3_make(-0.2, 0.1, 0), UP, UP, 20), 1, 16 },
		{ "light partly below the horizon", below, fx_point(o, UP, UP, 21), 1.0 / 1.5, 18 },
		{ "circular area light", disc, fx_point(v3_make(0.4, 0.2, 0), UP, UP, 22), 1, 32 },
	};
	for (size_t i = 0; i < sizeof cases / sizeof *cases; i++)
		for (int e = STOCH_AREA; e <= STOCH_RATIO; e++)
			check_mean(&s, b, &cases[i], (stoch_estimator)e);
	bvh_free(b);
	scene_free(&s);
}

/* A one-sided light seen from behind gives nothing and traces nothing. */
static void test_one_sided(void)
{
	scene s;
	fx_init(&s);
	v3 sq[4] = { { -0.5, -0.5, 1 }, { -0.5, 0.5, 1 }, { 0.5, 0.5, 1 }, { 0.5, -0.5, 1 } };
	size_t li = fx_polygon_light(&s, sq, 4); /* emits downwards */
	bvh *b = build(&s);
	for (int e = STOCH_AREA; e <= STOCH_RATIO; e++) {
		stoch_worker *w = worker(&s, b, (stoch_estimator)e, 16, 5);
		shade_point pts[2] = { fx_point(v3_make(0, 0, 2), DOWN, DOWN, 1), fx_point(v3_make(0, 0, 0), UP, UP, 2) };
		shade_result r[2];
		fx_shade(w, li, pts, 2, r);
		stoch_stats st = { 0 };
		stoch_stats_add(w, &st);
		tap_ok(r[0].e == 0 && r[0].e_free == 0 && r[0].visible == 0 && r[1].e > 0 && st.shadow_rays == 16,
		       "%s: a one-sided light lights its front only (back %g, front %g, %llu rays)", est_name[e],
		       r[0].e, r[1].e, (unsigned long long)st.shadow_rays);
		stoch_worker_free(w);
	}
	bvh_free(b);
	scene_free(&s);
}

/* The penumbra scene: a floor, a square occluder at height 0.5, a square light at height 1. */
static void penumbra_scene(scene *s, size_t *li)
{
	fx_init(s);
	fx_quad(s, v3_make(-3, -3, 0), v3_make(3, -3, 0), v3_make(3, 3, 0), v3_make(-3, 3, 0));
	fx_quad(s, v3_make(-0.3, -0.3, 0.5), v3_make(0.3, -0.3, 0.5), v3_make(0.3, 0.3, 0.5), v3_make(-0.3, 0.3, 0.5));
	*li = fx_area_light(s, v3_make(0, 0, 1), v3_make(1, 0, 0), v3_make(0, 1, 0), 8, 8);
}

/* True when the results agree bit for bit. */
static bool same(const shade_result *a, const shade_result *b, size_t n)
{
	for (size_t i = 0; i < n; i++)
		if (memcmp(&a[i], &b[i], sizeof *a) != 0)
			return false;
	return true;
}

/* The same (seed, sample) gives the same bits in any order, group or worker. */
static void test_determinism(void)
{
	enum { NPTS = 64 };
	scene s;
	size_t li;
	penumbra_scene(&s, &li);
	bvh *b = build(&s);
	shade_point pts[NPTS], rev[NPTS];
	for (int i = 0; i < NPTS; i++) {
		pts[i] = fx_point(v3_make(-1.1 + 2.2 * i / NPTS, 0.05 * (i % 7), 0), UP, UP, (uint32_t)(1000 + 37 * i));
		rev[NPTS - 1 - i] = pts[i];
	}
	for (int e = STOCH_AREA; e <= STOCH_RATIO; e++) {
		shade_result a[NPTS], c[NPTS], d[NPTS], other[NPTS];
		stoch_worker *w = worker(&s, b, (stoch_estimator)e, 32, 42);
		fx_shade(w, li, pts, NPTS, a);
		stoch_worker *w2 = worker(&s, b, (stoch_estimator)e, 32, 42);
		fx_shade(w2, li, rev, NPTS, c);
		for (int i = 0; i < NPTS; i++)
			d[i] = c[NPTS - 1 - i];
		for (int i = NPTS - 1; i >= 0; i--) /* one point per group, backwards, on the first worker */
			fx_shade(w, li, &pts[i], 1, &c[i]);
		stoch_worker *w3 = worker(&s, b, (stoch_estimator)e, 32, 43);
		fx_shade(w3, li, pts, NPTS, other);
		int reseeded = 0, penumbra = 0;
		for (int i = 0; i < NPTS; i++) {
			bool shadowed = a[i].e > 0 && a[i].e < a[i].e_free;
			penumbra += shadowed;
			reseeded += shadowed && other[i].e != a[i].e;
		}
		tap_ok(same(a, d, NPTS) && same(a, c, NPTS), "%s: bit-identical in reverse order, per point, per worker",
		       est_name[e]);
		tap_ok(reseeded == penumbra && penumbra > NPTS / 4, "%s: another seed changes %d of %d penumbra points",
		       est_name[e], reseeded, penumbra);
		/* each image sample has its own pattern: twins of the points, one sample id on */
		shade_point twin[NPTS];
		shade_result t[NPTS];
		for (int i = 0; i < NPTS; i++)
			twin[i] = pts[i], twin[i].sample++;
		fx_shade(w, li, twin, NPTS, t);
		int fresh = 0;
		for (int i = 0; i < NPTS; i++)
			fresh += a[i].e > 0 && a[i].e < a[i].e_free && t[i].e != a[i].e;
		tap_ok(fresh == penumbra, "%s: the next sample id at the same point changes %d of %d penumbra points",
		       est_name[e], fresh, penumbra);
		stoch_worker_free(w);
		stoch_worker_free(w2);
		stoch_worker_free(w3);
	}
	bvh_free(b);
	scene_free(&s);
}

/* No acne: flat tessellated receivers far from the origin and the faces of a
 * box see a grazing light through no blocker at all. */
static void test_acne(void)
{
	scene s;
	fx_init(&s);
	v3 at = v3_make(3000, -2000, 5000);
	for (int i = 0; i < 16; i++)
		for (int j = 0; j < 16; j++) {
			v3 a = v3_add(at, v3_make(i, j, 0)), b = v3_add(a, v3_make(1, 0, 0));
			fx_quad(&s, a, b, v3_add(b, v3_make(0, 1, 0)), v3_add(a, v3_make(0, 1, 0)));
		}
	fx_box(&s, v3_add(at, v3_make(6, 6, 0)), v3_add(at, v3_make(8, 8, 2)));
	/* low in the sky, beyond the floor's +x end: every floor point and three box faces see it */
	size_t li = fx_area_light(&s, v3_add(at, v3_make(40, 7, 1.5)), v3_make(0, 2, 0), v3_make(0, 0, 1), 4, 4);
	bvh *b = build(&s);
	enum { NPTS = 400 };
	shade_point pts[NPTS];
	shade_result r[NPTS];
	uint64_t state = 7;
	for (int i = 0; i < NPTS; i++) {
		state = state * 6364136223846793005u + 1442695040888963407u;
		double u = (double)(state >> 11) * 0x1p-53;
		state = state * 6364136223846793005u + 1442695040888963407u;
		double v = (double)(state >> 11) * 0x1p-53;
		v3 p = v3_add(at, v3_make(8.0 + 8 * u, 16 * v, 0)); /* floor beyond the box */
		if (i % 4 == 1)
			pts[i] = fx_point(v3_add(at, v3_make(8, 6 + 2 * u, 2 * v)), v3_make(1, 0, 0), v3_make(1, 0, 0), (uint32_t)i);
		else if (i % 4 == 2)
			pts[i] = fx_point(v3_add(at, v3_make(6 + 2 * u, 6 + 2 * v, 2)), UP, UP, (uint32_t)i);
		else
			pts[i] = fx_point(p, UP, UP, (uint32_t)i);
	}
	/* exact grid points and tile edges too */
	pts[0] = fx_point(v3_add(at, v3_make(10, 10, 0)), UP, UP, 0);
	pts[4] = fx_point(v3_add(at, v3_make(12.5, 3, 0)), UP, UP, 4);
	pts[8] = fx_point(v3_add(at, v3_make(8, 8, 2)), UP, UP, 8);
	for (int e = STOCH_AREA; e <= STOCH_SOLID_ANGLE; e++) {
		stoch_worker *w = worker(&s, b, (stoch_estimator)e, 16, 9);
		fx_shade(w, li, pts, NPTS, r);
		stoch_stats st = { 0 };
		stoch_stats_add(w, &st);
		tap_ok(st.occluded == 0 && st.shadow_rays > 0, "%s: no acne: %llu of %llu rays blocked", est_name[e],
		       (unsigned long long)st.occluded, (unsigned long long)st.shadow_rays);
		stoch_worker_free(w);
	}
	bvh_free(b);
	scene_free(&s);
}

/* A rotation by angle a about the z axis, then a translation by at. */
static xf turn_z(double a, v3 at)
{
	xf t = { { { cos(a), -sin(a), 0, at.x }, { sin(a), cos(a), 0, at.y }, { 0, 0, 1, at.z } } };
	return t;
}

/* No leaking: floor points right behind a box, or behind a bare wall (one
 * quad), that hides the light from them are fully dark; floor points right in
 * front of them are fully lit. The scene (floor, unit box and wall on it,
 * light beyond them) is placed by frame t. Gaps are relative to the scene's
 * magnitude S (its largest coordinate): the closed box must shadow from gap
 * 0 on, the bare wall (which a point at gap 0 lies on) from 1e-8 S on. */
static void test_contact(const char *where, const xf *t)
{
	scene s;
	fx_init(&s);
	fx_quad(&s, xf_point(t, v3_make(-4, -4, 0)), xf_point(t, v3_make(4, -4, 0)), xf_point(t, v3_make(4, 4, 0)),
		xf_point(t, v3_make(-4, 4, 0)));
	fx_box_xf(&s, t, v3_make(0, 0, 0), v3_make(1, 1, 1));
	fx_quad(&s, xf_point(t, v3_make(0, 2, 0)), xf_point(t, v3_make(0, 3, 0)), xf_point(t, v3_make(0, 3, 1)),
		xf_point(t, v3_make(0, 2, 1)));
	size_t li = fx_area_light(&s, xf_point(t, v3_make(3, 1.5, 0.5)), xf_dir(t, v3_make(0, 2.6, 0)),
				  xf_dir(t, v3_make(0, 0, 0.6)), 4, 4);
	bvh *b = build(&s);
	double mag = 0;
	for (size_t i = 0; i < s.npos; i++)
		mag = fmax(mag, v3_maxabs(s.pos[i]));
	static const double box_gaps[] = { 0, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4 };
	static const double wall_gaps[] = { 1e-8, 1e-7, 1e-6, 1e-5, 1e-4 };
	enum { NB = sizeof box_gaps / sizeof *box_gaps, NW = sizeof wall_gaps / sizeof *wall_gaps, NP = 5 * (NB + NW) };
	shade_point dark[NP], lit[NP];
	for (int i = 0; i < NP; i++) {
		bool wall = i >= 5 * NB;
		double gap = mag * (wall ? wall_gaps[i / 5 - NB] : box_gaps[i / 5]), y = 0.1 + 0.2 * (i % 5) + 2 * wall;
		dark[i] = fx_point(xf_point(t, v3_make(-gap, y, 0)), UP, UP, (uint32_t)i);
		lit[i] = fx_point(xf_point(t, v3_make((wall ? 0 : 1) + gap, y, 0)), UP, UP, (uint32_t)(100 + i));
	}
	for (int e = STOCH_AREA; e <= STOCH_RATIO; e++) {
		stoch_worker *w = worker(&s, b, (stoch_estimator)e, 64, 3);
		shade_result rd[NP], rl[NP];
		fx_shade(w, li, dark, NP, rd);
		int leaks = 0;
		for (int i = 0; i < NP; i++)
			leaks += rd[i].e != 0 || rd[i].visible != 0;
		tap_ok(leaks == 0, "%s, %s: no leak behind a box (gaps 0 .. 1e-4 S) or a wall (1e-8 .. 1e-4 S): "
		       "%d of %d points lit", where, est_name[e], leaks, NP);
		stoch_stats before = { 0 }, after = { 0 };
		stoch_stats_add(w, &before);
		fx_shade(w, li, lit, NP, rl);
		stoch_stats_add(w, &after);
		tap_ok(after.occluded == before.occluded && after.shadow_rays > before.shadow_rays,
		       "%s, %s: no acne at the foot of the lit walls (%llu blocked)", where, est_name[e],
		       (unsigned long long)(after.occluded - before.occluded));
		stoch_worker_free(w);
	}
	bvh_free(b);
	scene_free(&s);
}

/* Point lights: one ray, cos / r^2 when visible, 0 when blocked. */
static void test_point_light(void)
{
	scene s;
	fx_init(&s);
	fx_box(&s, v3_make(2, -0.5, 0.2), v3_make(3, 0.5, 1.2));
	size_t li = fx_point_light(&s, v3_make(0, 0, 2));
	size_t behind = fx_point_light(&s, v3_make(5, 0, 1));
	bvh *b = build(&s);
	stoch_worker *w = worker(&s, b, STOCH_AREA, 64, 1);
	shade_point p = fx_point(v3_make(1, 0, 0), UP, UP, 3);
	shade_result r, rb;
	fx_shade(w, li, &p, 1, &r);
	fx_shade(w, behind, &p, 1, &rb);
	stoch_stats st = { 0 };
	stoch_stats_add(w, &st);
	double want = 2 / pow(5, 1.5);
	tap_ok(fabs(r.e - want) < 1e-12 && r.e == r.e_free && r.visible == 1, "point light: e %.15g (want %.15g)", r.e, want);
	tap_ok(rb.e == 0 && rb.e_free > 0 && rb.visible == 0 && st.shadow_rays == 2 && st.occluded == 1,
	       "point light behind a box: dark, one ray each (%llu rays, %llu blocked)",
	       (unsigned long long)st.shadow_rays, (unsigned long long)st.occluded);
	stoch_worker_free(w);
	bvh_free(b);
	scene_free(&s);
}

/* Sample counts: --samples, else the area_light's grid, else 32; counters add up. */
static void test_counts(void)
{
	scene s;
	fx_init(&s);
	size_t grid = fx_area_light(&s, v3_make(0, 0, 1), v3_make(1, 0, 0), v3_make(0, 1, 0), 4, 3);
	v3 tri[3] = { { 0, 0, 1 }, { 0, 1, 1 }, { 1, 0, 1 } };
	size_t poly = fx_polygon_light(&s, tri, 3);
	bvh *b = build(&s);
	shade_point p = fx_point(v3_make(0.1, 0.1, 0), UP, UP, 1);
	shade_result r;
	static const struct {
		int samples;
		size_t light;
		uint64_t want;
	} c[] = { { 0, 0, 12 }, { 0, 1, 32 }, { 5, 0, 5 }, { 1, 1, 1 }, { 1000, 0, 1000 } };
	for (size_t i = 0; i < sizeof c / sizeof *c; i++) {
		for (int e = STOCH_AREA; e <= STOCH_SOLID_ANGLE; e++) {
			stoch_worker *w = worker(&s, b, (stoch_estimator)e, c[i].samples, 1);
			fx_shade(w, c[i].light ? poly : grid, &p, 1, &r);
			fx_shade(w, c[i].light ? poly : grid, &p, 1, &r);
			stoch_stats st = { 1, 2, 0 };
			stoch_stats_add(w, &st);
			tap_ok(st.shadow_rays == 1 + 2 * c[i].want && st.occluded == 2,
			       "%s, --samples %d, %s light: %llu rays per point", est_name[e], c[i].samples,
			       c[i].light ? "polygon" : "4x3 area", (unsigned long long)(st.shadow_rays - 1) / 2);
			stoch_worker_free(w);
		}
	}
	bvh_free(b);
	scene_free(&s);
}

/* A caller's ray caster: the own BVH's answers, counting the rays cast, or everything blocked. */
typedef struct counting_tracer {
	const bvh *b;
	bool block_all;
	uint64_t rays, calls;
} counting_tracer;

/* The stoch_trace_fn of counting_tracer. */
static int count_trace(void *ctx, v3 org, double tmin, const v3 *dirs, const double *tmax, int n, uint8_t *hit)
{
	counting_tracer *c = ctx;
	c->rays += (uint64_t)n;
	c->calls++;
	if (!c->block_all)
		return bvh_occluded_shared(c->b, org, tmin, dirs, tmax, n, hit);
	memset(hit, 1, (size_t)n);
	return n;
}

/* The stochastic mode casts every shadow ray through the caller's tracer when given one. */
static void test_tracer(void)
{
	enum { NPTS = 32 };
	scene s;
	size_t li;
	penumbra_scene(&s, &li);
	bvh *b = build(&s);
	shade_point pts[NPTS];
	for (int i = 0; i < NPTS; i++)
		pts[i] = fx_point(v3_make(-1.1 + 2.2 * i / NPTS, 0.03 * (i % 5), 0), UP, UP, (uint32_t)(7 + 11 * i));
	shade_result own[NPTS], via[NPTS], dark[NPTS];
	stoch_worker *w = worker(&s, b, STOCH_AREA, 48, 5);
	fx_shade(w, li, pts, NPTS, own);
	stoch_stats st = { 0 };
	stoch_stats_add(w, &st);
	stoch_worker_free(w);
	counting_tracer ct = { b, false, 0, 0 };
	stoch_opts o = { 48, STOCH_AREA, 5, count_trace, &ct };
	w = stoch_worker_new(&s, b, &o);
	fx_shade(w, li, pts, NPTS, via);
	tap_ok(same(own, via, NPTS) && ct.rays == st.shadow_rays && ct.rays > 0,
	       "a tracer given through stoch_opts casts all %llu rays (in %llu calls), same bits as the own BVH",
	       (unsigned long long)ct.rays, (unsigned long long)ct.calls);
	stoch_worker_free(w);
	ct.block_all = true;
	w = stoch_worker_new(&s, b, &o);
	fx_shade(w, li, pts, NPTS, dark);
	int lit = 0;
	for (int i = 0; i < NPTS; i++)
		lit += dark[i].e != 0 || dark[i].visible != 0;
	tap_ok(lit == 0 && own[0].e > 0, "a tracer that blocks every ray leaves all %d points dark (%d lit)", NPTS, lit);
	stoch_worker_free(w);
	bvh_free(b);
	scene_free(&s);
}

/* Bad input: a light index out of range fails; non-finite points give zeros. */
static void test_bad_input(void)
{
	scene s;
	fx_init(&s);
	size_t li = fx_area_light(&s, v3_make(0, 0, 1), v3_make(1, 0, 0), v3_make(0, 1, 0), 2, 2);
	scene_light *l = &s.lights[fx_area_light(&s, v3_make(0, 0, 1), v3_make(1, 0, 0), v3_make(2, 0, 0), 2, 2)];
	bvh *b = build(&s);
	stoch_worker *w = worker(&s, b, STOCH_SOLID_ANGLE, 8, 1);
	shade_point p = fx_point(v3_make(NAN, 0, 0), UP, UP, 1);
	shade_point q = fx_point(v3_make(0, 0, 0), UP, UP, 1);
	shade_result r = { 1, 1, 1 }, rd = { 1, 1, 1 };
	int rc = fx_shade(w, 7, &q, 1, &r);
	fx_shade(w, li, &p, 1, &r);
	fx_shade(w, (size_t)(l - s.lights), &q, 1, &rd);
	tap_ok(rc != 0, "a light index out of range is refused");
	tap_ok(r.e == 0 && r.e_free == 0 && r.visible == 0, "a non-finite point gets zeros");
	tap_ok(rd.e == 0 && isfinite(rd.e_free) && rd.visible == 0, "a degenerate (zero-area) light gives nothing");
	stoch_worker_free(w);
	bvh_free(b);
	scene_free(&s);
}

int main(void)
{
	test_howell();
	test_unoccluded();
	test_one_sided();
	test_determinism();
	test_acne();
	xf here = xf_identity(), far = turn_z(0.5236, v3_make(1234.567, -987.654, 321.123));
	test_contact("at the origin", &here);
	test_contact("turned, far from the origin", &far);
	test_point_light();
	test_counts();
	test_tracer();
	test_bad_input();
	return tap_done();
}
