/* topo.c: the closedness, winding, bounds, interior boxes and edge
 * adjacency of the scene's objects, each found once on first need and shared
 * by the worker threads. */
#include "topo.h"
#include "grow.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

/* Where the analysis of an object stands. */
enum topo_state { TOPO_TODO, TOPO_BUSY, TOPO_DONE, TOPO_FAILED };

struct topo {
	const scene *s;
	atomic_uchar *state;  /* per object: enum topo_state */
	topo_object *obj;     /* per object, valid once its state is TOPO_DONE */
	uint32_t *corner;     /* per triangle corner: the id of its position */
	uint32_t *adj;        /* per triangle corner k: the triangle across edge k */
	pthread_mutex_t lock;
	pthread_cond_t done;  /* signalled whenever an analysis ends */
};

/* The (empty) analysis of scene s. */
topo *topo_new(const scene *s)
{
	topo *t = calloc(1, sizeof *t);
	if (!t)
		return NULL;
	t->s = s;
	size_t no = s->nobjects ? s->nobjects : 1, nc = 3 * (s->ntris ? s->ntris : 1);
	t->state = malloc(no * sizeof *t->state);
	t->obj = calloc(no, sizeof *t->obj);
	t->corner = malloc(nc * sizeof *t->corner);
	t->adj = malloc(nc * sizeof *t->adj);
	bool mem = t->state && t->obj && t->corner && t->adj;
	bool lock = mem && pthread_mutex_init(&t->lock, NULL) == 0;
	if (!lock || pthread_cond_init(&t->done, NULL) != 0) {
		if (lock)
			pthread_mutex_destroy(&t->lock);
		free(t->state), free(t->obj), free(t->corner), free(t->adj), free(t);
		return NULL;
	}
	for (size_t i = 0; i < no; i++)
		atomic_init(&t->state[i], TOPO_TODO);
	return t; /* corner and adj are filled object by object */
}

/* Frees the analysis. */
void topo_free(topo *t)
{
	if (!t)
		return;
	for (size_t i = 0; i < t->s->nobjects; i++)
		free(t->obj[i].boxes);
	pthread_cond_destroy(&t->done);
	pthread_mutex_destroy(&t->lock);
	free(t->state), free(t->obj), free(t->corner), free(t->adj), free(t);
}

/* The triangle across edge k of tri, once its object is analysed. */
uint32_t topo_across(const topo *t, uint32_t tri, int k)
{
	uint32_t o = t->s->tris[tri].object;
	if (o >= t->s->nobjects || atomic_load_explicit(&t->state[o], memory_order_acquire) != TOPO_DONE)
		return SCENE_NONE;
	const scene_object *ob = &t->s->objects[o];
	if (tri < ob->first_tri || tri - ob->first_tri >= ob->ntris || ob->first_tri + (size_t)ob->ntris > t->s->ntris)
		return SCENE_NONE; /* (a triangle outside its object's range was never looked at) */
	return t->adj[3 * (size_t)tri + (size_t)k];
}

/* The id of the position of corner k of tri. */
uint32_t topo_corner(const topo *t, uint32_t tri, int k)
{
	return t->corner[3 * (size_t)tri + (size_t)k];
}

/* A triangle corner's position, for finding equal positions. */
typedef struct topo_ckey {
	v3 p;
	uint32_t c;
} topo_ckey;

/* Orders corner keys by position, then corner. */
static int topo_ckey_cmp(const void *pa, const void *pb)
{
	const topo_ckey *a = pa, *b = pb;
	for (int k = 0; k < 3; k++) {
		double x = v3_at(a->p, k), y = v3_at(b->p, k);
		if (x != y)
			return x < y ? -1 : 1;
	}
	return (a->c > b->c) - (a->c < b->c);
}

/* The scene vertex of corner c. */
static uint32_t topo_vertex(const scene *s, size_t c)
{
	return s->tris[c / 3].v[c % 3];
}

/* Gives every corner of object ob the lowest corner id at its position:
 * over the object's distinct vertex indices, sorted by position (a mesh
 * has about one sixth as many as corners), when they span a range not much
 * larger than the corners; else over every corner. */
static int topo_number_corners(topo *t, const scene_object *ob)
{
	const scene *s = t->s;
	size_t n = 3 * (size_t)ob->ntris, base = 3 * (size_t)ob->first_tri;
	uint32_t vlo = UINT32_MAX, vhi = 0;
	for (size_t i = 0; i < n; i++) {
		uint32_t v = topo_vertex(s, base + i);
		vlo = v < vlo ? v : vlo, vhi = v > vhi ? v : vhi;
	}
	size_t range = (size_t)(vhi - vlo) + 1;
	bool by_vertex = range <= 4 * n;
	uint32_t *low = by_vertex ? malloc(range * sizeof *low) : NULL;
	topo_ckey *k = malloc((by_vertex ? range : n) * sizeof *k);
	if (!k || (by_vertex && !low)) {
		free(k), free(low);
		return -1;
	}
	size_t m = 0;
	if (by_vertex) {
		for (size_t v = 0; v < range; v++)
			low[v] = UINT32_MAX;
		for (size_t i = 0; i < n; i++) {
			uint32_t *l = &low[topo_vertex(s, base + i) - vlo];
			if (*l == UINT32_MAX) {
				*l = (uint32_t)(base + i);
				k[m++] = (topo_ckey){ s->pos[topo_vertex(s, base + i)], (uint32_t)(base + i) };
			}
		}
	} else {
		for (size_t i = 0; i < n; i++)
			k[m++] = (topo_ckey){ s->pos[topo_vertex(s, base + i)], (uint32_t)(base + i) };
	}
	qsort(k, m, sizeof *k, topo_ckey_cmp);
	for (size_t i = 0, first = 0; i < m; i++) {
		if (i > 0 && !(k[i].p.x == k[i - 1].p.x && k[i].p.y == k[i - 1].p.y && k[i].p.z == k[i - 1].p.z))
			first = i;
		if (by_vertex)
			low[topo_vertex(s, k[i].c) - vlo] = k[first].c;
		else
			t->corner[k[i].c] = k[first].c;
	}
	if (by_vertex)
		for (size_t i = 0; i < n; i++)
			t->corner[base + i] = low[topo_vertex(s, base + i) - vlo];
	free(k), free(low);
	return 0;
}

/* One use of an edge by a triangle of an object, for the closedness test
 * and adjacency: the position ids of its ends, lower first, as one key. */
typedef struct topo_dedge {
	uint64_t key;
	uint32_t tri;  /* the triangle within its object */
	uint8_t back;  /* the triangle runs the edge from the higher id to the lower */
	uint8_t k;     /* the edge's index in the triangle */
} topo_dedge;

/* The use of edge k of triangle i (within object ob). */
static topo_dedge topo_edge_use(const topo *t, const scene_object *ob, uint32_t i, int k)
{
	uint64_t a = topo_corner(t, ob->first_tri + i, k), b = topo_corner(t, ob->first_tri + i, (k + 1) % 3);
	return (topo_dedge){ a < b ? a << 32 | b : b << 32 | a, i, a > b, (uint8_t)k };
}

/* Digit d of an edge use for the radix sort: 0 its direction, 1 its higher
 * end's id, 2 its lower end's (ids less base). */
static uint32_t topo_digit(const topo_dedge *e, int d, uint64_t base)
{
	return d == 0 ? e->back : (uint32_t)((d == 1 ? e->key & 0xffffffffu : e->key >> 32) - base);
}

/* Sorts the edge uses e[0..n) of an object (position ids from base, below
 * base + n) by key, forward uses first, then by triangle and edge: they come
 * by triangle and edge, and three stable counting passes (direction, higher
 * end, lower end) keep that order among equals. Returns 0, -1 when out of memory. */
static int topo_sort_edges(topo_dedge *e, size_t n, uint64_t base)
{
	topo_dedge *tmp = malloc(n * sizeof *tmp);
	size_t *count = malloc((n + 1) * sizeof *count);
	if (!tmp || !count) {
		free(tmp), free(count);
		return -1;
	}
	for (int d = 0; d < 3; d++) {
		size_t range = d == 0 ? 2 : n;
		memset(count, 0, (range + 1) * sizeof *count);
		for (size_t i = 0; i < n; i++)
			count[topo_digit(&e[i], d, base) + 1]++;
		for (size_t r = 0; r < range; r++)
			count[r + 1] += count[r];
		for (size_t i = 0; i < n; i++)
			tmp[count[topo_digit(&e[i], d, base)]++] = e[i];
		memcpy(e, tmp, n * sizeof *e);
	}
	free(tmp), free(count);
	return 0;
}

/* Links triangle e->tri across its edge e->k to f->tri, when f's casts shadows. */
static void topo_link(topo *tp, const scene_object *ob, const topo_dedge *e, const topo_dedge *f)
{
	uint32_t u = ob->first_tri + f->tri;
	if (!(tp->s->tris[u].flags & SCENE_TRI_NO_SHADOW))
		tp->adj[3 * ((size_t)ob->first_tri + e->tri) + e->k] = u;
}

/* The root of x in the union-find forest. */
static uint32_t topo_uf_root(uint32_t *up, uint32_t x)
{
	while (up[x] != x)
		x = up[x] = up[up[x]];
	return x;
}

/* Over the sorted edge uses e[0..n) of object ob: links the two triangles
 * of every edge used once each way, joins the triangles that share an edge
 * (up), and tells whether every edge is used as often one way as the other
 * (the triangles form closed surfaces). */
static bool topo_link_edges(topo *tp, const scene_object *ob, const topo_dedge *e, size_t n, uint32_t *up)
{
	bool balanced = true;
	for (size_t i = 0, j; i < n; i = j) {
		size_t fwd = 0;
		for (j = i; j < n && e[j].key == e[i].key; j++)
			fwd += !e[j].back;
		if (j - i == 2 && fwd == 1) {
			topo_link(tp, ob, &e[i], &e[i + 1]);
			topo_link(tp, ob, &e[i + 1], &e[i]);
		}
		balanced &= 2 * fwd == j - i;
		for (size_t k = i + 1; k < j; k++)
			up[topo_uf_root(up, e[k].tri)] = topo_uf_root(up, e[i].tri);
	}
	return balanced;
}

/* The winding of a closed object: +1 when every connected surface encloses
 * positive volume (normals out), -1 when every one is negative, 0 when mixed. */
static int topo_winding(const scene *s, const scene_object *ob, uint32_t *up, v3 c)
{
	double *vol = calloc(ob->ntris, sizeof *vol);
	if (!vol)
		return 0;
	for (uint32_t t = 0; t < ob->ntris; t++) {
		const scene_tri *tr = &s->tris[ob->first_tri + t];
		v3 a = v3_sub(s->pos[tr->v[0]], c), b = v3_sub(s->pos[tr->v[1]], c), d = v3_sub(s->pos[tr->v[2]], c);
		vol[topo_uf_root(up, t)] += v3_dot(a, v3_cross(b, d));
	}
	int pos = 0, neg = 0, flat = 0;
	for (uint32_t t = 0; t < ob->ntris; t++)
		if (up[t] == t)
			pos |= vol[t] > 0, neg |= vol[t] < 0, flat |= !(vol[t] > 0) && !(vol[t] < 0);
	free(vol);
	return flat || (pos && neg) ? 0 : pos ? 1 : -1;
}


static int topo_find_interior(topo *t, const scene_object *ob, topo_object *res);

/* Finds whether object ob is closed and which way its winding points, its
 * bounds, its edge adjacency and boxes inside it, into res. */
static int topo_analyse(topo *t, const scene_object *ob, topo_object *res)
{
	const scene *s = t->s;
	res->kind = TOPO_OPEN;
	res->lo = res->hi = v3_make(0, 0, 0);
	if (ob->first_tri + (size_t)ob->ntris > s->ntris)
		return 0;
	for (size_t c = 3 * (size_t)ob->first_tri; c < 3 * ((size_t)ob->first_tri + ob->ntris); c++)
		t->adj[c] = SCENE_NONE, t->corner[c] = (uint32_t)c;
	if (ob->ntris < 4)
		return 0;
	if (topo_number_corners(t, ob) != 0)
		return -1;
	size_t ne = 3 * (size_t)ob->ntris;
	topo_dedge *e = malloc(ne * sizeof *e);
	uint32_t *up = malloc(ob->ntris * sizeof *up);
	if (!e || !up) {
		free(e), free(up);
		return -1;
	}
	v3 lo = v3_make(INFINITY, INFINITY, INFINITY), hi = v3_neg(lo);
	for (uint32_t i = 0; i < ob->ntris; i++) {
		const scene_tri *tr = &s->tris[ob->first_tri + i];
		up[i] = i;
		for (int k = 0; k < 3; k++) {
			e[3 * (size_t)i + (size_t)k] = topo_edge_use(t, ob, i, k);
			lo = v3_min(lo, s->pos[tr->v[k]]);
			hi = v3_max(hi, s->pos[tr->v[k]]);
		}
	}
	if (topo_sort_edges(e, ne, 3 * (uint64_t)ob->first_tri) != 0) {
		free(e), free(up);
		return -1;
	}
	bool closed = topo_link_edges(t, ob, e, ne, up);
	free(e);
	res->lo = lo, res->hi = hi;
	int w = closed ? topo_winding(s, ob, up, v3_scale(v3_add(lo, hi), 0.5)) : 0;
	free(up);
	res->kind = w > 0 ? TOPO_OUTWARD : w < 0 ? TOPO_INWARD : TOPO_OPEN;
	return res->kind == TOPO_OPEN ? 0 : topo_find_interior(t, ob, res);
}

/* Cells of the interior grid along an object's longest side. */
#define TOPO_GRID 32
/* Cell flags of the interior grid. */
#define TOPO_CELL_SURFACE 1u /* a triangle's bounds meet it */
#define TOPO_CELL_INSIDE 2u  /* one bit per ray axis: 2, 4, 8 */
#define TOPO_CELL_ALL 14u
#define TOPO_CELL_USED 16u
/* Most interior boxes kept per object. */
#define TOPO_BOXES 32

/* The interior grid of one object. */
typedef struct topo_grid {
	v3 lo;
	double cell;
	int n[3];
	uint8_t *flag;
} topo_grid;

/* A crossing of a grid row (along one axis) by a triangle. */
typedef struct topo_cross {
	uint32_t row;
	int sign;
	double t;
} topo_cross;

/* Index of cell (i, j, k). */
static size_t topo_cell(const topo_grid *g, int i, int j, int k)
{
	return ((size_t)k * (size_t)g->n[1] + (size_t)j) * (size_t)g->n[0] + (size_t)i;
}

/* The cell index along axis a holding coordinate x, clamped to the grid. */
static int topo_cell_at(const topo_grid *g, int a, double x)
{
	double f = floor((x - v3_at(g->lo, a)) / g->cell);
	return f < 0 ? 0 : f >= g->n[a] ? g->n[a] - 1 : (int)f;
}

/* Marks the cells that a triangle's bounds of object ob meet. */
static void topo_mark_surface(topo_grid *g, const scene *s, const scene_object *ob)
{
	double pad = 1e-6 * g->cell;
	for (uint32_t t = 0; t < ob->ntris; t++) {
		const scene_tri *tr = &s->tris[ob->first_tri + t];
		v3 a = s->pos[tr->v[0]], b = s->pos[tr->v[1]], c = s->pos[tr->v[2]];
		v3 lo = v3_min(a, v3_min(b, c)), hi = v3_max(a, v3_max(b, c));
		int r0[3], r1[3];
		for (int k = 0; k < 3; k++) {
			r0[k] = topo_cell_at(g, k, v3_at(lo, k) - pad);
			r1[k] = topo_cell_at(g, k, v3_at(hi, k) + pad);
		}
		for (int z = r0[2]; z <= r1[2]; z++)
			for (int y = r0[1]; y <= r1[1]; y++)
				for (int x = r0[0]; x <= r1[0]; x++)
					g->flag[topo_cell(g, x, y, z)] |= TOPO_CELL_SURFACE;
	}
}

/* Orders crossings by row, then position. */
static int topo_cross_cmp(const void *pa, const void *pb)
{
	const topo_cross *a = pa, *b = pb;
	if (a->row != b->row)
		return a->row < b->row ? -1 : 1;
	return (a->t > b->t) - (a->t < b->t);
}

/* The 2D edge function of q against a -> b. */
static double topo_edge2(double au, double av, double bu, double bv, double qu, double qv)
{
	return (bu - au) * (qv - av) - (bv - av) * (qu - au);
}

/* Appends the crossings of the grid rows along axis a by one triangle. */
static int topo_row_crossings(const topo_grid *g, v3 p0, v3 p1, v3 p2, int a, topo_cross **cx,
			       size_t *n, size_t *cap)
{
	int b = (a + 1) % 3, c = (a + 2) % 3;
	double u[3] = { v3_at(p0, b), v3_at(p1, b), v3_at(p2, b) }, v[3] = { v3_at(p0, c), v3_at(p1, c), v3_at(p2, c) };
	double w[3] = { v3_at(p0, a), v3_at(p1, a), v3_at(p2, a) };
	double area = topo_edge2(u[0], v[0], u[1], v[1], u[2], v[2]);
	if (area == 0)
		return 0;
	int jb0 = topo_cell_at(g, b, fmin(u[0], fmin(u[1], u[2]))), jb1 = topo_cell_at(g, b, fmax(u[0], fmax(u[1], u[2])));
	int jc0 = topo_cell_at(g, c, fmin(v[0], fmin(v[1], v[2]))), jc1 = topo_cell_at(g, c, fmax(v[0], fmax(v[1], v[2])));
	for (int jc = jc0; jc <= jc1; jc++)
		for (int jb = jb0; jb <= jb1; jb++) {
			/* rows off the cell centres by odd fractions, away from grid-aligned vertices */
			double qu = v3_at(g->lo, b) + (jb + 0.5137) * g->cell, qv = v3_at(g->lo, c) + (jc + 0.4711) * g->cell;
			double e0 = topo_edge2(u[1], v[1], u[2], v[2], qu, qv) / area;
			double e1 = topo_edge2(u[2], v[2], u[0], v[0], qu, qv) / area;
			double e2 = 1 - e0 - e1;
			if (!(e0 > 0 && e1 > 0 && e2 > 0))
				continue;
			if (!grow_reserve((void **)cx, cap, *n + 1, sizeof **cx, 16))
				return -1;
			(*cx)[(*n)++] = (topo_cross){ (uint32_t)(jc * g->n[b] + jb), area > 0 ? 1 : -1,
						       e0 * w[0] + e1 * w[1] + e2 * w[2] };
		}
	return 0;
}

/* Marks the cells whose winding number along rays in axis a is not zero. */
static int topo_mark_inside(topo_grid *g, const scene *s, const scene_object *ob, int a)
{
	topo_cross *cx = NULL;
	size_t n = 0, cap = 0;
	int b = (a + 1) % 3, c = (a + 2) % 3;
	for (uint32_t t = 0; t < ob->ntris; t++) {
		const scene_tri *tr = &s->tris[ob->first_tri + t];
		if (topo_row_crossings(g, s->pos[tr->v[0]], s->pos[tr->v[1]], s->pos[tr->v[2]], a, &cx, &n, &cap) != 0) {
			free(cx);
			return -1;
		}
	}
	qsort(cx, n, sizeof *cx, topo_cross_cmp);
	for (size_t i = 0; i < n;) {
		uint32_t row = cx[i].row;
		int jb = (int)(row % (uint32_t)g->n[b]), jc = (int)(row / (uint32_t)g->n[b]), wind = 0;
		for (int k = 0; k < g->n[a]; k++) {
			double x = v3_at(g->lo, a) + (k + 0.5) * g->cell;
			while (i < n && cx[i].row == row && cx[i].t < x)
				wind += cx[i++].sign;
			int idx[3];
			idx[a] = k, idx[b] = jb, idx[c] = jc;
			if (wind != 0)
				g->flag[topo_cell(g, idx[0], idx[1], idx[2])] |= (uint8_t)(TOPO_CELL_INSIDE << a);
		}
		while (i < n && cx[i].row == row)
			i++;
	}
	free(cx);
	return 0;
}

/* Keeps the inside marks only on components of surface-free cells that agree
 * on all three axes in every cell and do not touch the grid's border. */
static int topo_settle_inside(topo_grid *g)
{
	size_t total = (size_t)g->n[0] * (size_t)g->n[1] * (size_t)g->n[2];
	uint32_t *stack = malloc(total * sizeof *stack), *comp = malloc(total * sizeof *comp);
	uint8_t *seen = calloc(total, 1);
	if (!stack || !comp || !seen) {
		free(stack), free(comp), free(seen);
		return -1;
	}
	for (size_t start = 0; start < total; start++) {
		if (seen[start] || (g->flag[start] & TOPO_CELL_SURFACE))
			continue;
		size_t ns = 0, nc = 0;
		bool good = true;
		stack[ns++] = (uint32_t)start;
		seen[start] = 1;
		while (ns > 0) {
			uint32_t cidx = stack[--ns];
			comp[nc++] = cidx;
			int x = (int)(cidx % (uint32_t)g->n[0]), y = (int)(cidx / (uint32_t)g->n[0] % (uint32_t)g->n[1]);
			int z = (int)(cidx / ((uint32_t)g->n[0] * (uint32_t)g->n[1]));
			if ((g->flag[cidx] & TOPO_CELL_ALL) != TOPO_CELL_ALL || x == 0 || y == 0 || z == 0 ||
			    x == g->n[0] - 1 || y == g->n[1] - 1 || z == g->n[2] - 1)
				good = false;
			int nb[6][3] = { { x - 1, y, z }, { x + 1, y, z }, { x, y - 1, z }, { x, y + 1, z }, { x, y, z - 1 }, { x, y, z + 1 } };
			for (int k = 0; k < 6; k++) {
				if (nb[k][0] < 0 || nb[k][1] < 0 || nb[k][2] < 0 || nb[k][0] >= g->n[0] || nb[k][1] >= g->n[1] ||
				    nb[k][2] >= g->n[2])
					continue;
				size_t q = topo_cell(g, nb[k][0], nb[k][1], nb[k][2]);
				if (!seen[q] && !(g->flag[q] & TOPO_CELL_SURFACE)) {
					seen[q] = 1;
					stack[ns++] = (uint32_t)q;
				}
			}
		}
		for (size_t k = 0; k < nc; k++)
			g->flag[comp[k]] = good ? TOPO_CELL_ALL : 0;
	}
	for (size_t k = 0; k < total; k++)
		if (g->flag[k] & TOPO_CELL_SURFACE)
			g->flag[k] = TOPO_CELL_SURFACE;
	free(stack), free(comp), free(seen);
	return 0;
}

/* True when cells [x0,x1] x [y0,y1] x [z0,z1] are all inside and unused. */
static bool topo_cells_free(const topo_grid *g, int x0, int x1, int y0, int y1, int z0, int z1)
{
	for (int z = z0; z <= z1; z++)
		for (int y = y0; y <= y1; y++)
			for (int x = x0; x <= x1; x++)
				if (g->flag[topo_cell(g, x, y, z)] != TOPO_CELL_ALL)
					return false;
	return true;
}

/* Merges inside cells greedily into boxes appended to res (capacity *cap). */
static int topo_merge_cells(topo_object *res, size_t *cap, topo_grid *g)
{
	for (int z = 0; z < g->n[2]; z++)
		for (int y = 0; y < g->n[1]; y++)
			for (int x = 0; x < g->n[0]; x++) {
				if (g->flag[topo_cell(g, x, y, z)] != TOPO_CELL_ALL)
					continue;
				int x1 = x, y1 = y, z1 = z;
				while (x1 + 1 < g->n[0] && topo_cells_free(g, x1 + 1, x1 + 1, y, y, z, z))
					x1++;
				while (y1 + 1 < g->n[1] && topo_cells_free(g, x, x1, y1 + 1, y1 + 1, z, z))
					y1++;
				while (z1 + 1 < g->n[2] && topo_cells_free(g, x, x1, y, y1, z1 + 1, z1 + 1))
					z1++;
				for (int c = z; c <= z1; c++)
					for (int b = y; b <= y1; b++)
						for (int a = x; a <= x1; a++)
							g->flag[topo_cell(g, a, b, c)] |= TOPO_CELL_USED;
				if (!grow_reserve((void **)&res->boxes, cap, 2 * (size_t)res->nboxes + 2, sizeof *res->boxes, 16))
					return -1;
				double shrink = 1e-6 * g->cell;
				v3 lo = v3_add(g->lo, v3_make(x * g->cell + shrink, y * g->cell + shrink, z * g->cell + shrink));
				v3 hi = v3_add(g->lo, v3_make((x1 + 1) * g->cell - shrink, (y1 + 1) * g->cell - shrink,
							      (z1 + 1) * g->cell - shrink));
				res->boxes[2 * res->nboxes] = lo;
				res->boxes[2 * res->nboxes + 1] = hi;
				res->nboxes++;
			}
	return 0;
}

/* Volume of box k of b. */
static double topo_box_volume(const v3 *b, size_t k)
{
	v3 e = v3_sub(b[2 * k + 1], b[2 * k]);
	return e.x * e.y * e.z;
}

/* Keeps the largest of the boxes (at most TOPO_BOXES, none below a
 * hundredth of the largest): few occluders that hide much. */
static void topo_keep_big_boxes(topo_object *res)
{
	v3 *b = res->boxes;
	size_t n = res->nboxes;
	for (size_t i = 1; i < n; i++)
		for (size_t j = i; j > 0 && topo_box_volume(b, j - 1) < topo_box_volume(b, j); j--) {
			v3 lo = b[2 * j], hi = b[2 * j + 1];
			b[2 * j] = b[2 * j - 2], b[2 * j + 1] = b[2 * j - 1];
			b[2 * j - 2] = lo, b[2 * j - 1] = hi;
		}
	size_t keep = n < TOPO_BOXES ? n : TOPO_BOXES;
	while (keep > 1 && topo_box_volume(b, keep - 1) < 0.01 * topo_box_volume(b, 0))
		keep--;
	res->nboxes = (uint32_t)keep;
}

/* Finds boxes inside closed object ob (lines through them cross its surface). */
static int topo_find_interior(topo *t, const scene_object *ob, topo_object *res)
{
	v3 lo = res->lo, ext = v3_sub(res->hi, lo);
	double big = v3_maxabs(ext);
	res->nboxes = 0;
	if (!(big > 0) || ob->ntris < 8)
		return 0;
	topo_grid g = { lo, big / TOPO_GRID, { 1, 1, 1 }, NULL };
	for (int a = 0; a < 3; a++) {
		double cells = ceil(v3_at(ext, a) / g.cell);
		g.n[a] = cells < 1 ? 1 : cells > TOPO_GRID ? TOPO_GRID : (int)cells;
	}
	if (g.n[0] < 3 || g.n[1] < 3 || g.n[2] < 3)
		return 0;
	g.flag = calloc((size_t)g.n[0] * (size_t)g.n[1] * (size_t)g.n[2], 1);
	if (!g.flag)
		return -1;
	topo_mark_surface(&g, t->s, ob);
	int rc = 0;
	for (int a = 0; a < 3 && rc == 0; a++)
		rc = topo_mark_inside(&g, t->s, ob, a);
	if (rc == 0)
		rc = topo_settle_inside(&g);
	size_t cap = 0;
	if (rc == 0)
		rc = topo_merge_cells(res, &cap, &g);
	free(g.flag);
	if (rc == 0)
		topo_keep_big_boxes(res);
	return rc;
}

/* The analysis of object o: made by the first thread that asks, while the
 * others that ask for o wait for it. */
const topo_object *topo_get(topo *t, uint32_t o)
{
	int st = atomic_load_explicit(&t->state[o], memory_order_acquire);
	if (st == TOPO_DONE)
		return &t->obj[o];
	pthread_mutex_lock(&t->lock);
	while ((st = atomic_load_explicit(&t->state[o], memory_order_acquire)) == TOPO_BUSY)
		pthread_cond_wait(&t->done, &t->lock);
	if (st == TOPO_TODO)
		atomic_store_explicit(&t->state[o], TOPO_BUSY, memory_order_relaxed);
	pthread_mutex_unlock(&t->lock);
	if (st == TOPO_TODO) {
		st = topo_analyse(t, &t->s->objects[o], &t->obj[o]) == 0 ? TOPO_DONE : TOPO_FAILED;
		pthread_mutex_lock(&t->lock);
		atomic_store_explicit(&t->state[o], (unsigned char)st, memory_order_release);
		pthread_cond_broadcast(&t->done);
		pthread_mutex_unlock(&t->lock);
	}
	return st == TOPO_DONE ? &t->obj[o] : NULL;
}
