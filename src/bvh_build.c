/* bvh_build.c: the builder of the hierarchy: binned SAH splits gathered into
 * four-wide nodes, large subtrees built in threads, then flattened in
 * depth-first order (so the result does not depend on the thread count). */
#define _DEFAULT_SOURCE /* madvise */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#include "bvh_impl.h"

/* Bins per axis of the SAH sweep. */
#define NBINS 32
/* Node levels split by SAH; deeper levels split at the median (bounds the depth). */
#define SAH_DEPTH 40
/* Smallest subtree, in triangles, worth a thread of its own. */
#define PARALLEL_MIN 65536
/* Nodes per arena chunk. */
#define CHUNK_NODES 4096
/* The size of a huge page, and the smallest array worth asking them for
 * (fewer TLB misses in traversal of large hierarchies). */
#define HUGE_PAGE ((size_t)2 << 20)
#define HUGE_MIN ((size_t)1 << 20)
/* SAH costs of a node visit and of one four-triangle block test. */
#define COST_NODE 1.0
#define COST_BLOCK 1.0

/* An axis-aligned box in float; lane 3 carries no geometry. */
typedef struct box {
	_Alignas(16) float lo[4];
	float hi[4];
} box;

/* A triangle being sorted into the tree: its bounds, and its scene index in
 * the bits of b.hi[3]. */
typedef struct bref {
	box b;
} bref;

/* The scene index of r. */
static uint32_t bref_tri(const bref *r)
{
	uint32_t t;
	memcpy(&t, &r->b.hi[3], sizeof t);
	return t;
}

/* A contiguous range of references with the bounds of their triangles and of
 * their doubled centroids (lo + hi). */
typedef struct item {
	size_t begin, end;
	box geom, cent;
	int final; /* decided to stay a leaf */
} item;

typedef struct tnode tnode;

/* A child of a temporary node: a subtree, or a leaf range when node is NULL. */
typedef struct tchild {
	box bounds;
	tnode *node;
	size_t begin, end;
} tchild;

/* A temporary node of up to four children. */
struct tnode {
	int n;
	tchild c[BVH_WIDTH];
};

/* A block of temporary nodes, chained for freeing. */
typedef struct chunk {
	struct chunk *next;
	size_t used;
	tnode nodes[CHUNK_NODES];
} chunk;

/* A subtree waiting to be built, and where its root goes. */
typedef struct job {
	item it;
	int depth;
	tnode **slot;
} job;

/* What all builder threads share; every field but refs is under lock. */
typedef struct build_ctx {
	bref *refs;
	pthread_mutex_t lock;
	pthread_cond_t wake;
	int nthreads;
	job *jobs;        /* pending subtrees, taken last in first out */
	size_t njobs, jobs_cap;
	int active;       /* jobs being built */
	chunk *chunks;    /* every chunk allocated */
	int failed;       /* out of memory somewhere */
} build_ctx;

/* One thread's builder state. */
typedef struct task {
	build_ctx *ctx;
	chunk *cur;
} task;

static tnode *build_node(task *t, item *it, int depth);

/* An empty box (lo = +inf, hi = -inf). */
static box box_empty(void)
{
	box b;
	for (int k = 0; k < 4; k++)
		b.lo[k] = INFINITY, b.hi[k] = -INFINITY;
	return b;
}

/* Grows a to contain b. */
static inline void box_grow(box *a, const box *b)
{
	f4_store(a->lo, f4_min(f4_load(a->lo), f4_load(b->lo)));
	f4_store(a->hi, f4_max(f4_load(a->hi), f4_load(b->hi)));
}

/* The doubled centroid of b (lo + hi). */
static inline f4 box_centroid2(const box *b) { return f4_add(f4_load(b->lo), f4_load(b->hi)); }

/* Grows a to contain the doubled centroid of b. */
static inline void box_grow_centroid(box *a, const box *b)
{
	f4 c = box_centroid2(b);
	f4_store(a->lo, f4_min(f4_load(a->lo), c));
	f4_store(a->hi, f4_max(f4_load(a->hi), c));
}

/* Half the surface area of a box (0 when empty). Float suffices: the
 * scaled coordinates stay below 2^(BVH_SCALE_EXP + 1). */
static inline double box_half_area(const box *b)
{
	float d[3];
	for (int k = 0; k < 3; k++) {
		float e = b->hi[k] - b->lo[k];
		d[k] = e > 0 ? e : 0;
	}
	return (double)(d[0] * d[1] + d[1] * d[2] + d[2] * d[0]);
}

/* Number of four-triangle blocks needed for n triangles. */
static double blocks_of(size_t n) { return (double)((n + BVH_WIDTH - 1) / BVH_WIDTH); }

/* x rounded to float, clamped to the finite range. */
static float float_near(double x)
{
	if (x > FLT_MAX)
		return FLT_MAX;
	if (x < -FLT_MAX)
		return -FLT_MAX;
	return (float)x;
}

/* The largest float not above x (clamped to the finite range). */
static float float_down(double x)
{
	float f = float_near(x);
	return (double)f > x ? nextafterf(f, -INFINITY) : f;
}

/* The smallest float not below x (clamped to the finite range). */
static float float_up(double x)
{
	float f = float_near(x);
	return (double)f < x ? nextafterf(f, INFINITY) : f;
}

/* True when triangle i of s can be held: valid indices, finite vertices. */
static bool tri_usable(const scene *s, size_t i)
{
	for (int k = 0; k < 3; k++) {
		uint32_t v = s->tris[i].v[k];
		if (v >= s->npos || !v3_finite(s->pos[v]))
			return false;
	}
	return true;
}

/* The power of two that brings the largest coordinate of the usable vertices
 * into [2^(BVH_SCALE_EXP - 1), 2^BVH_SCALE_EXP). */
static double scale_for(const scene *s)
{
	double m = 0;
	for (size_t i = 0; i < s->ntris; i++)
		if (tri_usable(s, i))
			for (int k = 0; k < 3; k++)
				m = fmax(m, v3_maxabs(s->pos[s->tris[i].v[k]]));
	if (m == 0)
		return 1.0;
	int e;
	frexp(m, &e);
	return ldexp(1.0, BVH_SCALE_EXP - e);
}

/* Fills refs with the usable triangles' scaled bounds (rounded outwards);
 * returns their number. */
static size_t refs_fill(const scene *s, double scale, bref *refs)
{
	size_t n = 0;
	for (size_t i = 0; i < s->ntris; i++) {
		if (!tri_usable(s, i))
			continue;
		v3 lo = v3_make(INFINITY, INFINITY, INFINITY), hi = v3_neg(lo);
		for (int k = 0; k < 3; k++) {
			v3 p = v3_scale(s->pos[s->tris[i].v[k]], scale);
			lo = v3_min(lo, p);
			hi = v3_max(hi, p);
		}
		bref *r = &refs[n++];
		uint32_t tri = (uint32_t)i;
		for (int k = 0; k < 3; k++) {
			r->b.lo[k] = float_down(v3_at(lo, k));
			r->b.hi[k] = float_up(v3_at(hi, k));
		}
		r->b.lo[3] = 0;
		memcpy(&r->b.hi[3], &tri, sizeof tri);
	}
	return n;
}

/* Sets the geometry and centroid bounds of it from its references. */
static void item_bound(const bref *refs, item *it)
{
	it->geom = box_empty();
	it->cent = box_empty();
	for (size_t i = it->begin; i < it->end; i++) {
		box_grow(&it->geom, &refs[i].b);
		box_grow_centroid(&it->cent, &refs[i].b);
	}
}

/* Bins to use for n references: fewer for small ranges, whose sweep
 * would otherwise cost more than their binning. */
static int bin_count(size_t n) { return n >= 128 ? NBINS : n >= 24 ? 16 : 8; }

/* The bin (of nb) of doubled centroid coordinate c (any value, NaN included). */
static inline int bin_of(float c, float cmin, float scale, int nb)
{
	float x = (c - cmin) * scale;
	if (!(x > 0))
		return 0;
	if (x >= (float)(nb - 1))
		return nb - 1;
	return (int)x;
}

/* The bin scale of axis k of it for nb bins, or 0 when that axis cannot be split. */
static float bin_scale(const item *it, int k, int nb)
{
	float ext = it->cent.hi[k] - it->cent.lo[k];
	if (!(ext > 0) || !isfinite(ext))
		return 0;
	return (float)nb / ext;
}

/* A candidate split: references of bins [0, pos] (of nb) of axis go left. */
typedef struct split {
	int axis, pos, nb;
	double cost; /* SAH cost relative to the parent's area, in blocks */
} split;

/* The bins of the three axes of one item. */
typedef struct bins {
	box b[3][NBINS];
	size_t n[3][NBINS];
	float scale[3];
	int nb;
} bins;

/* Adds the reference box b (doubled centroid c) to the bins of bn. */
static inline void bins_add(bins *bn, const box *b, const float *c, const float *cmin)
{
	for (int k = 0; k < 3; k++) {
		int j = bin_of(c[k], cmin[k], bn->scale[k], bn->nb);
		box_grow(&bn->b[k][j], b);
		bn->n[k][j]++;
	}
}

/* Accumulates the bins of every splittable axis in one pass over the
 * references, alternating between two sets of bins (neighbouring
 * references often share a bin; two sets halve the chains of updates). */
static void bins_fill(const bref *refs, const item *it, bins *bn)
{
	bins other;
	bn->nb = other.nb = bin_count(it->end - it->begin);
	for (int k = 0; k < 3; k++) {
		bn->scale[k] = other.scale[k] = bin_scale(it, k, bn->nb);
		for (int i = 0; i < bn->nb; i++) {
			bn->b[k][i] = other.b[k][i] = box_empty();
			bn->n[k][i] = other.n[k][i] = 0;
		}
	}
	size_t i = it->begin;
	for (; i + 1 < it->end; i += 2) {
		_Alignas(16) float c0[4], c1[4];
		f4_store(c0, box_centroid2(&refs[i].b));
		f4_store(c1, box_centroid2(&refs[i + 1].b));
		bins_add(bn, &refs[i].b, c0, it->cent.lo);
		bins_add(&other, &refs[i + 1].b, c1, it->cent.lo);
	}
	if (i < it->end) {
		_Alignas(16) float c0[4];
		f4_store(c0, box_centroid2(&refs[i].b));
		bins_add(bn, &refs[i].b, c0, it->cent.lo);
	}
	for (int k = 0; k < 3; k++)
		for (int j = 0; j < bn->nb; j++) {
			box_grow(&bn->b[k][j], &other.b[k][j]);
			bn->n[k][j] += other.n[k][j];
		}
}

/* Sweeps the nb bins of axis k, improving *best with the cheapest split there. */
static void bins_sweep(const box *bb, const size_t *cnt, int k, int nb, split *best)
{
	double right_cost[NBINS];
	box acc = box_empty();
	size_t n = 0;
	for (int i = nb - 1; i > 0; i--) {
		box_grow(&acc, &bb[i]);
		n += cnt[i];
		right_cost[i] = n ? box_half_area(&acc) * blocks_of(n) : -1;
	}
	acc = box_empty();
	n = 0;
	for (int i = 0; i < nb - 1; i++) {
		box_grow(&acc, &bb[i]);
		n += cnt[i];
		if (n == 0 || right_cost[i + 1] < 0)
			continue;
		double c = box_half_area(&acc) * blocks_of(n) + right_cost[i + 1];
		if (c < best->cost)
			best->axis = k, best->pos = i, best->nb = nb, best->cost = c;
	}
}

/* The cheapest binned SAH split of it; cost is INFINITY when there is none. */
static split split_find(const bref *refs, const item *it)
{
	split best = { -1, -1, 0, INFINITY };
	bins bn;
	bins_fill(refs, it, &bn);
	for (int k = 0; k < 3; k++)
		if (bn.scale[k] != 0)
			bins_sweep(bn.b[k], bn.n[k], k, bn.nb, &best);
	double a = box_half_area(&it->geom);
	best.cost = a > 0 && isfinite(a) ? best.cost / a : INFINITY;
	return best;
}

/* Partitions it's references by sp into l and r (both non-empty). */
static void split_apply(bref *refs, const item *it, const split *sp, item *l, item *r)
{
	int k = sp->axis;
	float sc = bin_scale(it, k, sp->nb), cmin = it->cent.lo[k];
	size_t i = it->begin, j = it->end;
	*l = (item){ .begin = it->begin, .geom = box_empty(), .cent = box_empty() };
	*r = (item){ .end = it->end, .geom = box_empty(), .cent = box_empty() };
	while (i < j) {
		const box *b = &refs[i].b;
		if (bin_of(b->lo[k] + b->hi[k], cmin, sc, sp->nb) <= sp->pos) {
			box_grow(&l->geom, b);
			box_grow_centroid(&l->cent, b);
			i++;
		} else {
			box_grow(&r->geom, b);
			box_grow_centroid(&r->cent, b);
			bref tmp = refs[i];
			refs[i] = refs[--j];
			refs[j] = tmp;
		}
	}
	l->end = r->begin = i;
}

/* Splits it in the middle of its range (for inputs SAH cannot separate). */
static void split_median(bref *refs, const item *it, item *l, item *r)
{
	size_t mid = it->begin + (it->end - it->begin) / 2;
	*l = (item){ .begin = it->begin, .end = mid };
	*r = (item){ .begin = mid, .end = it->end };
	item_bound(refs, l);
	item_bound(refs, r);
}

/* Splits it into l and r, or marks it final when a leaf is cheaper. The
 * split costs no node visit: l and r take free slots of the node being
 * gathered, whose test covers all four slots at once. */
static bool item_split(bref *refs, item *it, int depth, item *l, item *r)
{
	size_t n = it->end - it->begin;
	if (n <= BVH_WIDTH) {
		it->final = 1;
		return false;
	}
	split sp = { -1, -1, 0, INFINITY };
	if (depth < SAH_DEPTH)
		sp = split_find(refs, it);
	if (n <= BVH_LEAF_MAX && blocks_of(n) <= sp.cost) {
		it->final = 1;
		return false;
	}
	if (sp.axis >= 0)
		split_apply(refs, it, &sp, l, r);
	else
		split_median(refs, it, l, r);
	return true;
}

/* Index of the item to split next, or -1 when all are final: the largest by
 * area while SAH splits, by count below (so each level quarters the counts). */
static int items_pick(const item *its, int n, int depth)
{
	int best = -1;
	double best_key = -1;
	for (int i = 0; i < n; i++) {
		double key = depth < SAH_DEPTH ? box_half_area(&its[i].geom)
					       : (double)(its[i].end - its[i].begin);
		if (its[i].final)
			continue;
		if (!(key <= DBL_MAX))
			key = DBL_MAX;
		if (key > best_key)
			best = i, best_key = key;
	}
	return best;
}

/* Splits it into up to four children (fewer when leaves are cheaper). */
static int items_gather(bref *refs, const item *it, int depth, item *its)
{
	int n = 1;
	its[0] = *it;
	its[0].final = 0;
	while (n < BVH_WIDTH) {
		int i = items_pick(its, n, depth);
		if (i < 0)
			break;
		item l, r;
		if (item_split(refs, &its[i], depth, &l, &r)) {
			its[i] = l;
			its[n++] = r;
		}
	}
	return n;
}

/* Marks a small child final when a leaf is cheaper than splitting it further. */
static void item_settle(const bref *refs, item *it, int depth)
{
	size_t n = it->end - it->begin;
	if (it->final || n <= BVH_WIDTH || n > BVH_LEAF_MAX)
		return;
	split sp = { -1, -1, 0, INFINITY };
	if (depth < SAH_DEPTH)
		sp = split_find(refs, it);
	if (COST_BLOCK * blocks_of(n) <= COST_NODE + COST_BLOCK * sp.cost)
		it->final = 1;
}

/* A fresh temporary node from t's arena; NULL when out of memory. */
static tnode *node_alloc(task *t)
{
	if (!t->cur || t->cur->used == CHUNK_NODES) {
		chunk *c = malloc(sizeof *c);
		if (!c)
			return NULL;
		c->used = 0;
		pthread_mutex_lock(&t->ctx->lock);
		c->next = t->ctx->chunks;
		t->ctx->chunks = c;
		pthread_mutex_unlock(&t->ctx->lock);
		t->cur = c;
	}
	return &t->cur->nodes[t->cur->used++];
}

/* Queues a subtree for any thread; false when the queue cannot grow. */
static bool job_push(build_ctx *ctx, const item *it, int depth, tnode **slot)
{
	bool ok = true;
	pthread_mutex_lock(&ctx->lock);
	if (ctx->njobs == ctx->jobs_cap) {
		size_t cap = ctx->jobs_cap ? 2 * ctx->jobs_cap : 64;
		job *j = realloc(ctx->jobs, cap * sizeof *j);
		if (j)
			ctx->jobs = j, ctx->jobs_cap = cap;
		else
			ok = false;
	}
	if (ok) {
		ctx->jobs[ctx->njobs++] = (job){ *it, depth, slot };
		pthread_cond_signal(&ctx->wake);
	}
	pthread_mutex_unlock(&ctx->lock);
	return ok;
}

/* Waits for a job; false when every job is done. */
static bool job_pop(build_ctx *ctx, job *out)
{
	pthread_mutex_lock(&ctx->lock);
	while (ctx->njobs == 0 && ctx->active > 0)
		pthread_cond_wait(&ctx->wake, &ctx->lock);
	bool got = ctx->njobs > 0;
	if (got) {
		*out = ctx->jobs[--ctx->njobs];
		ctx->active++;
	} else {
		pthread_cond_broadcast(&ctx->wake);
	}
	pthread_mutex_unlock(&ctx->lock);
	return got;
}

/* Marks a job done (and memory exhausted when it failed). */
static void job_done(build_ctx *ctx, bool ok)
{
	pthread_mutex_lock(&ctx->lock);
	ctx->active--;
	if (!ok)
		ctx->failed = 1;
	if (ctx->active == 0 && ctx->njobs == 0)
		pthread_cond_broadcast(&ctx->wake);
	pthread_mutex_unlock(&ctx->lock);
}

/* Thread body: builds queued subtrees until none is left. */
static void *worker_run(void *arg)
{
	task t = { arg, NULL };
	job j;
	while (job_pop(t.ctx, &j)) {
		*j.slot = build_node(&t, &j.it, j.depth);
		job_done(t.ctx, *j.slot != NULL);
	}
	return NULL;
}

/* True when child it should be a leaf. */
static bool item_is_leaf(const item *it)
{
	return it->final || it->end - it->begin <= BVH_WIDTH;
}

/* Builds the subtree of it into *slot, or queues it for another thread when
 * it is large; false when out of memory. */
static bool child_build(task *t, const item *it, int depth, tnode **slot)
{
	if (t->ctx->nthreads > 1 && it->end - it->begin >= PARALLEL_MIN &&
	    job_push(t->ctx, it, depth, slot))
		return true;
	item copy = *it;
	*slot = build_node(t, &copy, depth);
	return *slot != NULL;
}

/* Builds the temporary subtree of it; NULL when out of memory. */
static tnode *build_node(task *t, item *it, int depth)
{
	tnode *nd = node_alloc(t);
	if (!nd)
		return NULL;
	item its[BVH_WIDTH];
	nd->n = items_gather(t->ctx->refs, it, depth, its);
	for (int i = 0; i < nd->n; i++) {
		item_settle(t->ctx->refs, &its[i], depth + 1);
		nd->c[i] = (tchild){ its[i].geom, NULL, its[i].begin, its[i].end };
	}
	for (int i = 0; i < nd->n; i++)
		if (!item_is_leaf(&its[i]) && !child_build(t, &its[i], depth + 1, &nd->c[i].node))
			return NULL;
	return nd;
}

/* Counts the nodes and leaf blocks of a temporary subtree; returns its depth. */
static int tree_count(const tnode *nd, size_t *nodes, size_t *blocks)
{
	int depth = 0;
	++*nodes;
	for (int i = 0; i < nd->n; i++) {
		const tchild *c = &nd->c[i];
		if (c->node) {
			int d = tree_count(c->node, nodes, blocks);
			depth = d > depth ? d : depth;
		} else {
			*blocks += (size_t)blocks_of(c->end - c->begin);
		}
	}
	return depth + 1;
}

/* Writes lane j of block bl from scene triangle tri (scaled, rounded to
 * nearest), with its vertex indices when packed. */
static void block_lane(const scene *s, double scale, bool packed, uint32_t tri, bvh_tri4 *bl, int j)
{
	const scene_tri *st = &s->tris[tri];
	bl->verts[j] = 0;
	for (int k = 0; k < 3; k++) {
		v3 p = v3_scale(s->pos[st->v[k]], scale);
		for (int a = 0; a < 3; a++)
			bl->v[k][a][j] = float_near(v3_at(p, a));
		if (packed)
			bl->verts[j] |= (uint64_t)st->v[k] << (BVH_VERT_BITS * k);
	}
	bl->id[j] = tri | (st->flags & SCENE_TRI_NO_SHADOW ? BVH_ID_NO_SHADOW : 0)
		    | (st->flags & SCENE_TRI_NO_IMAGE ? BVH_ID_NO_IMAGE : 0);
}

/* Fills the blocks of a leaf range; returns its reference. */
static bvh_ref leaf_emit(bvh *b, const bref *refs, size_t begin, size_t end)
{
	uint32_t first = (uint32_t)b->nblocks;
	uint32_t nbl = 0;
	for (size_t i = begin; i < end; i += BVH_WIDTH, nbl++) {
		bvh_tri4 *bl = &b->blocks[b->nblocks++];
		for (int j = 0; j < BVH_WIDTH; j++) {
			size_t r = i + (size_t)j < end ? i + (size_t)j : i;
			block_lane(b->s, b->scale, b->packed, bref_tri(&refs[r]), bl, j);
		}
	}
	return bvh_ref_leaf(first, nbl);
}

/* Stores child bounds c into slot i of node nd. */
static void node_set_bounds(bvh_node *nd, int i, const box *c)
{
	for (int k = 0; k < 3; k++) {
		nd->b[k][i] = c->lo[k];
		nd->b[3 + k][i] = c->hi[k];
	}
}

/* Copies a temporary subtree into the flat arrays in depth-first order. */
static bvh_ref tree_flatten(bvh *b, const bref *refs, const tnode *tn)
{
	size_t idx = b->nnodes++;
	bvh_node *nd = &b->nodes[idx];
	box empty = box_empty();
	for (int i = 0; i < BVH_WIDTH; i++) {
		node_set_bounds(nd, i, &empty);
		nd->child[i] = BVH_REF_EMPTY;
	}
	memset(nd->pad, 0, sizeof nd->pad);
	for (int i = 0; i < tn->n; i++) {
		const tchild *c = &tn->c[i];
		bvh_ref r = c->node ? tree_flatten(b, refs, c->node) : leaf_emit(b, refs, c->begin, c->end);
		nd = &b->nodes[idx];
		node_set_bounds(nd, i, &c->bounds);
		nd->child[i] = r;
	}
	return (bvh_ref)idx;
}

/* A slot of a wide node being gathered: a child reference and its bounds. */
typedef struct wide_slot {
	bvh_ref ref;
	box bounds;
} wide_slot;

/* Appends the children of four-wide node r to slots[n ..); returns the new count. */
static int wide_slots_add(const bvh *b, bvh_ref r, wide_slot *slots, int n)
{
	const bvh_node *nd = &b->nodes[r];
	for (int i = 0; i < BVH_WIDTH; i++) {
		if (nd->child[i] == BVH_REF_EMPTY)
			continue;
		wide_slot *w = &slots[n++];
		w->ref = nd->child[i];
		w->bounds = box_empty();
		for (int k = 0; k < 3; k++)
			w->bounds.lo[k] = nd->b[k][i], w->bounds.hi[k] = nd->b[3 + k][i];
	}
	return n;
}

/* Number of children of four-wide node r. */
static int node_children(const bvh *b, bvh_ref r)
{
	int n = 0;
	for (int i = 0; i < BVH_WIDTH; i++)
		n += b->nodes[r].child[i] != BVH_REF_EMPTY;
	return n;
}

/* The slots of the wide node of four-wide node r into slots (room for
 * BVH_WIDE + BVH_WIDTH): its children, then, largest box first, inner
 * children replaced by theirs while they fit. Returns their number. */
static int wide_gather(const bvh *b, bvh_ref r, wide_slot *slots)
{
	int n = wide_slots_add(b, r, slots, 0);
	for (;;) {
		int best = -1;
		double best_area = -1;
		for (int i = 0; i < n; i++) {
			if (slots[i].ref < 0 || n - 1 + node_children(b, slots[i].ref) > BVH_WIDE)
				continue;
			double a = box_half_area(&slots[i].bounds);
			if (a > best_area)
				best = i, best_area = a;
		}
		if (best < 0)
			return n;
		bvh_ref open = slots[best].ref;
		slots[best] = slots[--n];
		n = wide_slots_add(b, open, slots, n);
	}
}

/* Number of wide nodes of the subtree of four-wide reference r. */
static size_t wide_count(const bvh *b, bvh_ref r)
{
	if (r < 0)
		return 0;
	wide_slot slots[BVH_WIDE + BVH_WIDTH];
	int n = wide_gather(b, r, slots);
	size_t count = 1;
	for (int i = 0; i < n; i++)
		count += wide_count(b, slots[i].ref);
	return count;
}

/* Writes the wide subtree of four-wide reference r in depth-first order;
 * returns its wide reference (leaves are shared with the four-wide tree). */
static bvh_ref wide_flatten(bvh *b, bvh_ref r)
{
	if (r < 0)
		return r;
	wide_slot slots[BVH_WIDE + BVH_WIDTH];
	int n = wide_gather(b, r, slots);
	size_t idx = b->nwide++;
	bvh_wide *w = &b->wide[idx];
	memset(w, 0, sizeof *w);
	for (int i = 0; i < BVH_WIDE; i++) {
		for (int k = 0; k < 3; k++)
			w->b[k][i] = INFINITY, w->b[3 + k][i] = -INFINITY;
		w->child[i] = BVH_REF_EMPTY;
	}
	for (int i = 0; i < n; i++) {
		bvh_ref c = wide_flatten(b, slots[i].ref);
		w = &b->wide[idx];
		for (int k = 0; k < 3; k++)
			w->b[k][i] = slots[i].bounds.lo[k], w->b[3 + k][i] = slots[i].bounds.hi[k];
		w->child[i] = c;
	}
	return (bvh_ref)idx;
}

/* Frees every arena chunk. */
static void chunks_free(chunk *c)
{
	while (c) {
		chunk *next = c->next;
		free(c);
		c = next;
	}
}

/* Allocates n objects of size sz aligned to 64 bytes (at least one); large
 * arrays in whole huge pages, advised to be backed by them. */
static void *alloc_aligned(size_t n, size_t sz)
{
	if (n == 0)
		n = 1;
	if (n > (SIZE_MAX - HUGE_PAGE) / sz)
		return NULL;
	size_t bytes = (n * sz + 63) / 64 * 64;
	if (bytes < HUGE_MIN)
		return aligned_alloc(64, bytes);
	bytes = (bytes + HUGE_PAGE - 1) / HUGE_PAGE * HUGE_PAGE;
	void *p = aligned_alloc(HUGE_PAGE, bytes);
#ifdef MADV_HUGEPAGE
	if (p)
		madvise(p, bytes, MADV_HUGEPAGE); /* a hint: failure changes nothing */
#endif
	return p;
}

/* Turns the temporary tree into b's flat arrays; false when out of memory. */
static bool bvh_flatten(bvh *b, const bref *refs, const tnode *root)
{
	size_t nodes = 0, blocks = 0;
	b->depth = tree_count(root, &nodes, &blocks);
	b->nodes = alloc_aligned(nodes, sizeof *b->nodes);
	b->blocks = alloc_aligned(blocks, sizeof *b->blocks);
	if (!b->nodes || !b->blocks)
		return false;
	b->root = tree_flatten(b, refs, root);
	b->wide = alloc_aligned(wide_count(b, b->root), sizeof *b->wide);
	if (!b->wide)
		return false;
	b->wide_root = wide_flatten(b, b->root);
	return true;
}

/* Sets the root bounds of b from the references. */
static void bvh_set_root_bounds(bvh *b, const bref *refs, size_t n)
{
	box all = box_empty();
	for (size_t i = 0; i < n; i++)
		box_grow(&all, &refs[i].b);
	memcpy(b->root_lo, all.lo, sizeof all.lo);
	memcpy(b->root_hi, all.hi, sizeof all.hi);
}

/* Runs the builder pool (this thread and nthreads - 1 more) on the root. */
static void pool_run(build_ctx *ctx, tnode **root, item *all)
{
	pthread_t th[256];
	int started = 0;
	job_push(ctx, all, 1, root);
	for (int i = 1; i < ctx->nthreads; i++)
		if (pthread_create(&th[started], NULL, worker_run, ctx) == 0)
			started++;
	worker_run(ctx);
	for (int i = 0; i < started; i++)
		pthread_join(th[i], NULL);
}

/* Builds the tree over refs[0 .. n) into b with up to nthreads threads. */
static bool bvh_build_refs(bvh *b, bref *refs, size_t n, int nthreads)
{
	build_ctx ctx = { .refs = refs, .nthreads = nthreads };
	if (pthread_mutex_init(&ctx.lock, NULL) != 0)
		return false;
	if (pthread_cond_init(&ctx.wake, NULL) != 0) {
		pthread_mutex_destroy(&ctx.lock);
		return false;
	}
	tnode *root = NULL;
	item all = { .begin = 0, .end = n };
	item_bound(refs, &all);
	if (nthreads > 1) {
		pool_run(&ctx, &root, &all);
	} else {
		task t = { &ctx, NULL };
		root = build_node(&t, &all, 1);
	}
	bool ok = root && !ctx.failed && bvh_flatten(b, refs, root) && b->depth <= BVH_MAX_DEPTH;
	chunks_free(ctx.chunks);
	free(ctx.jobs);
	pthread_cond_destroy(&ctx.wake);
	pthread_mutex_destroy(&ctx.lock);
	return ok;
}

/* Builds the hierarchy over all triangles of s (s must outlive it); NULL when out of memory. */
bvh *bvh_build(const scene *s, int nthreads)
{
	if (s->ntris > BVH_MAX_TRIS)
		return NULL;
	bvh *b = calloc(1, sizeof *b);
	bref *refs = malloc((s->ntris ? s->ntris : 1) * sizeof *refs);
	if (!b || !refs) {
		free(refs);
		free(b);
		return NULL;
	}
	b->s = s;
	b->scale = scale_for(s);
	b->plain = b->scale > BVH_SCALE_LIMIT * 1e-60 && b->scale < BVH_SCALE_LIMIT * 1e60;
	b->packed = s->npos <= BVH_VERT_MAX;
	b->root = b->wide_root = BVH_REF_EMPTY;
	b->ntris = refs_fill(s, b->scale, refs);
	bvh_set_root_bounds(b, refs, b->ntris);
	nthreads = nthreads < 1 ? 1 : nthreads > 256 ? 256 : nthreads;
	bool ok = b->ntris == 0 || bvh_build_refs(b, refs, b->ntris, nthreads);
	free(refs);
	if (!ok) {
		bvh_free(b);
		return NULL;
	}
	return b;
}

/* Frees a hierarchy. */
void bvh_free(bvh *b)
{
	if (!b)
		return;
	free(b->nodes);
	free(b->wide);
	free(b->blocks);
	free(b);
}
