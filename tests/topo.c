/* tests/topo.c: which objects are closed and how they are wound, which
 * triangle lies across each mesh edge, the boxes found inside closed
 * objects, and the same answers when several threads ask at once. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "handscene.h"
#include "tap.h"
#include "topo.h"

/* Appends box lo-hi as one object: two triangles per face, wound outward
 * (inward when flip), without face skip (-1: none); with split, every face
 * has vertices of its own (equal positions, different indices), as a mesh
 * file with per-face normals gives them. */
static uint32_t add_box(scene *s, v3 lo, v3 hi, int skip, bool flip, bool split)
{
	static const int f[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
				     { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
	size_t first = s->ntris;
	uint32_t base = (uint32_t)s->npos;
	for (int i = 0; i < 6; i++) {
		if (split || i == 0) {
			base = (uint32_t)s->npos;
			for (int k = 0; k < 8; k++)
				hand_vertex(s, v3_make(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z));
		}
		if (i == skip)
			continue;
		uint32_t q[4];
		for (int k = 0; k < 4; k++)
			q[k] = base + (uint32_t)f[i][flip ? 3 - k : k];
		hand_tri(s, q[0], q[1], q[2], 0);
		hand_tri(s, q[0], q[2], q[3], 0);
	}
	return hand_object(s, "mesh", first);
}

/* A closed box whose 8 vertices lie far apart among unused ones (its
 * vertex indices span more than four times its corners). */
static uint32_t add_spread_box(scene *s, v3 lo, v3 hi)
{
	static const int f[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
				     { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
	size_t first = s->ntris;
	uint32_t v[8];
	for (int k = 0; k < 8; k++) {
		v[k] = hand_vertex(s, v3_make(k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z));
		for (int gap = 0; gap < 40; gap++)
			hand_vertex(s, v3_make(-7, -7, -7));
	}
	for (int i = 0; i < 6; i++) {
		hand_tri(s, v[f[i][0]], v[f[i][1]], v[f[i][2]], 0);
		hand_tri(s, v[f[i][0]], v[f[i][2]], v[f[i][3]], 0);
	}
	return hand_object(s, "mesh", first);
}

/* True when triangles a and b share the positions of edge k of a. */
static bool share_edge(const scene *s, uint32_t a, int k, uint32_t b)
{
	v3 p = s->pos[s->tris[a].v[k]], q = s->pos[s->tris[a].v[(k + 1) % 3]];
	int found = 0;
	for (int j = 0; j < 3; j++) {
		v3 x = s->pos[s->tris[b].v[j]];
		found += (x.x == p.x && x.y == p.y && x.z == p.z) || (x.x == q.x && x.y == q.y && x.z == q.z);
	}
	return found == 2 && a != b;
}

/* Counts the edges of object o with a triangle across, and checks each one. */
static int count_links(const topo *t, const scene *s, uint32_t o, bool *all_right)
{
	const scene_object *ob = &s->objects[o];
	int n = 0;
	*all_right = true;
	for (uint32_t i = ob->first_tri; i < ob->first_tri + ob->ntris; i++)
		for (int k = 0; k < 3; k++) {
			uint32_t u = topo_across(t, i, k);
			if (u == SCENE_NONE)
				continue;
			n++;
			*all_right &= u >= ob->first_tri && u < ob->first_tri + ob->ntris && share_edge(s, i, k, u);
		}
	return n;
}

/* Closedness, winding, adjacency and interior boxes of single objects. */
static void test_objects(void)
{
	scene s;
	memset(&s, 0, sizeof s);
	uint32_t out = add_box(&s, v3_make(0, 0, 0), v3_make(1, 2, 3), -1, false, false);
	uint32_t in = add_box(&s, v3_make(5, 0, 0), v3_make(6, 1, 1), -1, true, false);
	uint32_t split = add_box(&s, v3_make(0, 5, 0), v3_make(2, 6, 1), -1, false, true);
	uint32_t open = add_box(&s, v3_make(0, 9, 0), v3_make(1, 10, 1), 2, false, false);
	uint32_t twin = add_box(&s, v3_make(0, 0, 0), v3_make(1, 2, 3), -1, false, false);
	uint32_t spread = add_spread_box(&s, v3_make(4, 4, 4), v3_make(5, 5, 5));
	topo *t = topo_new(&s);
	tap_ok(t != NULL, "an analysis of %zu objects", s.nobjects);
	if (!t)
		return;
	tap_ok(topo_across(t, 0, 0) == SCENE_NONE, "no triangle is across an edge before its object is analysed");
	const topo_object *a = topo_get(t, out), *b = topo_get(t, in), *c = topo_get(t, split), *d = topo_get(t, open);
	const topo_object *e = topo_get(t, twin);
	tap_ok(a && a->kind == TOPO_OUTWARD, "a box wound outward is closed and outward");
	tap_ok(b && b->kind == TOPO_INWARD, "the same wound the other way is closed and inward");
	tap_ok(c && c->kind == TOPO_OUTWARD, "a box whose faces have vertices of their own is closed (equal positions join)");
	tap_ok(d && d->kind == TOPO_OPEN, "a box without one face is open");
	tap_ok(e && e->kind == TOPO_OUTWARD, "a second box on the same place is closed on its own");
	tap_ok(a && a->lo.x == 0 && a->lo.y == 0 && a->lo.z == 0 && a->hi.x == 1 && a->hi.y == 2 && a->hi.z == 3,
	       "the bounds of the box");
	bool right;
	int n = count_links(t, &s, out, &right);
	tap_ok(n == 36 && right, "every one of the 36 edge uses of a closed box has the right triangle across (%d)", n);
	n = count_links(t, &s, split, &right);
	tap_ok(n == 36 && right, "so does the box with split vertices (%d)", n);
	n = count_links(t, &s, open, &right);
	tap_ok(n == 30 - 4 && right, "the open box: all but the 4 edge uses around the hole (%d)", n);
	n = count_links(t, &s, twin, &right);
	tap_ok(n == 36 && right, "the twin box links only to its own triangles (%d)", n);
	const topo_object *g = topo_get(t, spread);
	n = count_links(t, &s, spread, &right);
	tap_ok(g && g->kind == TOPO_OUTWARD && n == 36 && right,
	       "a box whose vertices lie far apart among others is closed and fully linked (%d)", n);
	double vol = 0;
	for (uint32_t k = 0; a && k < a->nboxes; k++) {
		v3 lo = a->boxes[2 * k], hi = a->boxes[2 * k + 1];
		bool inside = lo.x > 0 && lo.y > 0 && lo.z > 0 && hi.x < 1 && hi.y < 2 && hi.z < 3;
		vol += inside ? (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z) : -100;
	}
	tap_ok(a && a->nboxes > 0 && vol > 0.5 * 6, "interior boxes lie inside the box and fill most of it (%.3f of 6)", vol);
	tap_ok(d && d->nboxes == 0, "an open object has no interior boxes");
	topo_free(t);
	scene_free(&s);
}

/* Many closed boxes, for the threads. */
#define MANY 64

/* What one thread of test_threads does. */
typedef struct asker {
	topo *t;
	int start;
	const topo_object *got[MANY];
} asker;

/* Asks for every object, starting at a different one per thread. */
static void *ask_all(void *arg)
{
	asker *a = arg;
	for (int i = 0; i < MANY; i++) {
		int o = (a->start + i) % MANY;
		a->got[o] = topo_get(a->t, (uint32_t)o);
	}
	return NULL;
}

/* Four threads asking at once get the one analysis of each object, the same
 * as one thread alone finds. */
static void test_threads(void)
{
	scene s;
	memset(&s, 0, sizeof s);
	for (int i = 0; i < MANY; i++)
		add_box(&s, v3_make(i, 0, 0), v3_make(i + 0.5 + 0.01 * i, 1, 1), i % 7 == 3 ? 1 : -1, i % 5 == 2, i % 2);
	topo *alone = topo_new(&s), *shared = topo_new(&s);
	asker ask[4];
	pthread_t th[4];
	int started = 0;
	for (int k = 0; k < 4 && shared; k++) {
		ask[k].t = shared;
		ask[k].start = (k * MANY) / 4;
		started += pthread_create(&th[k], NULL, ask_all, &ask[k]) == 0;
	}
	for (int k = 0; k < started; k++)
		pthread_join(th[k], NULL);
	bool same = alone && shared && started == 4, one = same;
	int kinds[3] = { 0, 0, 0 };
	for (int o = 0; o < MANY && same; o++) {
		const topo_object *x = topo_get(alone, (uint32_t)o), *y = ask[0].got[o];
		for (int k = 1; k < 4; k++)
			one &= ask[k].got[o] == y;
		same &= x && y && x->kind == y->kind && x->nboxes == y->nboxes &&
			(x->nboxes == 0 || memcmp(x->boxes, y->boxes, 2 * x->nboxes * sizeof *x->boxes) == 0);
		for (uint32_t i = s.objects[o].first_tri; same && i < s.objects[o].first_tri + s.objects[o].ntris; i++)
			for (int k = 0; k < 3; k++)
				same &= topo_across(alone, i, k) == topo_across(shared, i, k);
		if (x)
			kinds[x->kind]++;
	}
	tap_ok(one, "four threads asking at once get one analysis of each object");
	tap_ok(same, "the same kinds, boxes and triangles across as one thread alone finds");
	tap_ok(kinds[TOPO_OPEN] == 9 && kinds[TOPO_INWARD] == 11 && kinds[TOPO_OUTWARD] == 44,
	       "open, inward and outward boxes: %d, %d, %d", kinds[TOPO_OPEN], kinds[TOPO_INWARD], kinds[TOPO_OUTWARD]);
	topo_free(alone);
	topo_free(shared);
	scene_free(&s);
}

int main(void)
{
	test_objects();
	test_threads();
	return tap_done();
}
