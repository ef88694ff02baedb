/* lazyvis.c: the lazy BSP in line space and the point queries that filter the
 * light polygon down it (Mora et al.'s lazy visibility evaluation). */
#include "lazyvis.h"
#include "grow.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "polygon.h"
#include "rng.h"

/* Relative tolerance of side values (a fraction of the shaft's scale). */
#define LV_EPS 1e-11
/* Relative tolerance of lengths (plane sides of the light's vertices). */
#define LV_EPS_LEN 1e-10
/* Fragments smaller than this fraction of L' are dropped. */
#define LV_AREA_EPS 1e-14
/* Between queries, a tree larger than this starts over (bounded memory: with
 * two threads all trees at once stay under the 20 MB of the exact-mode goal). */
#define LV_TREE_BUDGET ((size_t)8 << 20)
/* A single query that needs more than this fails as out of memory. */
#define LV_TREE_LIMIT ((size_t)1 << 31)
/* Fixed nodes: the shared VISIBLE and INVISIBLE leaves, then the root. */
#define LV_NODE_VISIBLE 0
#define LV_NODE_INVISIBLE 1
#define LV_NODE_ROOT 2
/* Classification of an occluder against a line. */
#define LV_NEG 1
#define LV_POS 2

/* A linear function of a point x: x . w + c. */
typedef struct lv_linear {
	v3 w;
	double c;
} lv_linear;

/* An occluder as seen from the current query point: its central projection
 * onto the light plane (counter-clockwise) and bounds. */
typedef struct lv_proj {
	uint32_t stamp; /* the query it was computed for */
	int n;          /* -1: not a convex polygon seen from there */
	double lo_u, lo_v, hi_u, hi_v, tol, area;
	lv_pt v[SHAFT_POLY_MAX + 1];
	int flipped;         /* v holds the vertices in reverse order */
	uint32_t edge_stamp; /* the query that edges were computed for */
	uint32_t edges;      /* bit k: edge k may bound the union; all bits: unknown */
} lv_proj;

/* A cluster's bounding box as seen from the query point. */
typedef struct lv_cbox {
	uint32_t stamp;
	int ok; /* 0: some corner is not nearer the light than the point */
	double lo_u, lo_v, hi_u, hi_v;
} lv_cbox;

/* An entry of a list and the chain slots it reaches. */
typedef struct lv_pair {
	uint32_t entry, mask;
} lv_pair;

/* How a fragment relates to an occluder's projection. */
enum lv_relation { LV_DISJOINT, LV_PARTIAL, LV_COVERS };

/* One pending fragment of a query: where it is in the tree and its vertices. */
typedef struct lv_entry {
	int32_t node;
	uint32_t off, n; /* vertices in the arena, above those of every entry below */
} lv_entry;

struct lv_tree {
	/* the pass */
	lv_pt *light;
	v3 *light3;
	int nlight, light_cap;
	double light_area, scale, tol_len;
	lv_occ *occ;
	size_t nocc, occ_cap;
	lv_cluster *clusters; /* the hierarchy over the occluders */
	size_t nclusters, cluster_cap;
	uint32_t root_entry;
	lv_cbox *cbox;        /* clusters seen from the query point */
	size_t cbox_cap;
	uint32_t *order;      /* scratch for building the hierarchy */
	size_t order_cap;
	uint32_t *estack;     /* entries still to look at */
	size_t estack_cap;
	lv_pair *pairs;       /* entries and the chain slots they reach */
	size_t pair_cap;
	uint64_t key, draws;
	int64_t cover;        /* the occluder that last covered a whole fragment, or -1 */
	/* the tree's pools, reset per pass */
	lv_node *nodes;
	size_t nnodes, node_cap;
	lv_line *lines;
	size_t nlines, line_cap;
	uint32_t *ids;
	size_t nids, id_cap;
	v3 *q;      /* Q: a convex polygon holding the group's points */
	int nq, q_cap;
	int single; /* one point only will be queried */
	lv_blocked_fn blocked; /* non-NULL: occluders were left out (lv_set_partial) */
	void *blocked_ctx;
	/* expansion scratch */
	lv_linear *forms;
	size_t form_cap;
	/* query scratch and output */
	v3 p;           /* the current query point */
	uint32_t stamp; /* the current query's number */
	lv_proj *proj;  /* occluders seen from it, computed on demand */
	size_t proj_cap;
	uint32_t *partial;  /* positions in a leaf's list of the occluders overlapping the fragment */
	size_t partial_cap;
	double *weight;     /* their running total of projected areas */
	size_t weight_cap;
	lv_pt *arena;
	size_t arena_cap;
	lv_entry *stack;
	size_t stack_cap;
	double *s;
	size_t s_cap;
	lv_pt *out;
	size_t nout, out_cap;
	lv_frag *frags;
	size_t nfrags, frag_cap;
	size_t peak_pool_bytes;
};

/* The smaller of two numbers (not NaN-aware, unlike fmin, and inlined). */
static inline double lv_min(double a, double b) { return a < b ? a : b; }
/* The larger of two numbers. */
static inline double lv_max(double a, double b) { return a > b ? a : b; }

/* Makes room for n elements of size sz in *arr of capacity *cap; false when out of memory. */
static bool lv_reserve(void **arr, size_t *cap, size_t n, size_t sz)
{
	return grow_reserve(arr, cap, n, sz, 64);
}

/* A new empty tree. */
lv_tree *lv_new(void)
{
	return calloc(1, sizeof(lv_tree));
}

/* Frees a tree and its pools. */
void lv_free(lv_tree *t)
{
	if (!t)
		return;
	free(t->light), free(t->light3), free(t->occ);
	free(t->nodes), free(t->lines), free(t->ids);
	free(t->q), free(t->forms), free(t->clusters), free(t->cbox), free(t->order);
	free(t->estack), free(t->pairs);
	free(t->proj), free(t->partial), free(t->weight), free(t->arena), free(t->stack), free(t->s), free(t->out), free(t->frags);
	free(t);
}

/* Bytes the tree itself holds now. */
static size_t lv_tree_bytes(const lv_tree *t)
{
	return t->nnodes * sizeof(lv_node) + t->nlines * sizeof(lv_line) + t->nids * sizeof(uint32_t);
}

/* The tree's current counters. */
lv_counts lv_count(const lv_tree *t)
{
	lv_counts c = { t->nnodes, t->nlines, t->nids, lv_tree_bytes(t) };
	return c;
}

/* Bytes held by the pools. */
size_t lv_pool_bytes(const lv_tree *t)
{
	return t->node_cap * sizeof(lv_node) + t->line_cap * sizeof(lv_line) +
	       t->id_cap * sizeof(uint32_t);
}

/* Shoelace area of a 2D polygon (positive when counter-clockwise). */
static double lv_area(const lv_pt *p, uint32_t n)
{
	double s = 0;
	for (uint32_t i = 0, j = n - 1; i < n; j = i++)
		s += (p[j].u - p[0].u) * (p[i].v - p[0].v) - (p[i].u - p[0].u) * (p[j].v - p[0].v);
	return 0.5 * s;
}

/* Empties the tree down to its root holding every occluder. */
static int lv_restart(lv_tree *t)
{
	if (!lv_reserve((void **)&t->nodes, &t->node_cap, 3, sizeof *t->nodes) ||
	    !lv_reserve((void **)&t->ids, &t->id_cap, 1, sizeof *t->ids))
		return -1;
	t->nodes[LV_NODE_VISIBLE] = (lv_node){ LV_VISIBLE, 0, 0, 0 };
	t->nodes[LV_NODE_INVISIBLE] = (lv_node){ LV_INVISIBLE, 0, 0, 0 };
	t->nodes[LV_NODE_ROOT] = t->nocc ? (lv_node){ LV_UNDEFINED, 0, 1, 0 }
				 : (lv_node){ t->blocked ? LV_UNIFORM : LV_VISIBLE, 0, 0, 0 };
	t->nnodes = 3;
	for (size_t i = 0; i < t->nocc; i++)
		t->occ[i].first_line = -1;
	t->ids[0] = t->root_entry;
	t->nids = 1;
	t->nlines = 0;
	return 0;
}

/* Bounds of entry e (an occluder or a cluster). */
static void lv_entry_bounds(const lv_tree *t, uint32_t e, v3 *lo, v3 *hi)
{
	if (e < t->nocc)
		*lo = t->occ[e].lo, *hi = t->occ[e].hi;
	else
		*lo = t->clusters[e - t->nocc].lo, *hi = t->clusters[e - t->nocc].hi;
}

/* Twice the centre of occluder i along axis a. */
static double lv_centre2(const lv_tree *t, uint32_t i, int a)
{
	return v3_at(t->occ[i].lo, a) + v3_at(t->occ[i].hi, a);
}

/* Partially orders ids[0..n) so that ids[k] has the k-th centre along axis a. */
static void lv_select(const lv_tree *t, uint32_t *ids, size_t n, size_t k, int a)
{
	ptrdiff_t lo = 0, hi = (ptrdiff_t)n - 1, kk = (ptrdiff_t)k;
	while (lo < hi) {
		double pivot = lv_centre2(t, ids[lo + (hi - lo) / 2], a);
		ptrdiff_t i = lo, j = hi;
		while (i <= j) {
			while (lv_centre2(t, ids[i], a) < pivot)
				i++;
			while (lv_centre2(t, ids[j], a) > pivot)
				j--;
			if (i <= j) {
				uint32_t tmp = ids[i];
				ids[i++] = ids[j];
				ids[j--] = tmp;
			}
		}
		if (kk <= j)
			hi = j;
		else if (kk >= i)
			lo = i;
		else
			return;
	}
}

/* Builds the clusters over ids[0..n) by median splits; returns the entry. */
static uint32_t lv_build_range(lv_tree *t, uint32_t *ids, size_t n)
{
	if (n == 1)
		return ids[0];
	v3 lo = v3_make(INFINITY, INFINITY, INFINITY), hi = v3_neg(lo);
	for (size_t i = 0; i < n; i++) {
		v3 c = v3_add(t->occ[ids[i]].lo, t->occ[ids[i]].hi);
		lo = v3_min(lo, c), hi = v3_max(hi, c);
	}
	v3 ext = v3_sub(hi, lo);
	int a = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
	size_t half = n / 2;
	lv_select(t, ids, n, half, a);
	uint32_t left = lv_build_range(t, ids, half), right = lv_build_range(t, ids + half, n - half);
	lv_cluster c;
	v3 l0, h0, l1, h1;
	lv_entry_bounds(t, left, &l0, &h0);
	lv_entry_bounds(t, right, &l1, &h1);
	c.lo = v3_min(l0, l1), c.hi = v3_max(h0, h1);
	c.child[0] = left, c.child[1] = right;
	t->clusters[t->nclusters] = c;
	return (uint32_t)(t->nocc + t->nclusters++);
}

/* Builds the hierarchy over all occluders of the pass. */
static int lv_build_clusters(lv_tree *t)
{
	if (!lv_reserve((void **)&t->clusters, &t->cluster_cap, t->nocc, sizeof *t->clusters) ||
	    !lv_reserve((void **)&t->cbox, &t->cbox_cap, t->nocc, sizeof *t->cbox) ||
	    !lv_reserve((void **)&t->order, &t->order_cap, t->nocc, sizeof *t->order))
		return -1;
	for (size_t i = 0; i < t->nocc; i++) {
		t->order[i] = (uint32_t)i;
		t->cbox[i].stamp = 0;
	}
	t->nclusters = 0;
	t->root_entry = lv_build_range(t, t->order, t->nocc);
	return 0;
}

/* Starts the tree of one pass. */
int lv_reset(lv_tree *t, const v3 *light, int nlight, const v3 *q, int nq, int single,
	     const shaft_poly *occ, const uint32_t *sel, size_t nocc, double scale, uint64_t key)
{
	t->single = single;
	size_t qc = (size_t)t->q_cap;
	if (nq < 0 || !lv_reserve((void **)&t->q, &qc, (size_t)nq + 1, sizeof *t->q))
		return -1;
	t->q_cap = (int)qc;
	memcpy(t->q, q, (size_t)nq * sizeof *q);
	t->nq = nq;
	size_t lc = (size_t)t->light_cap, lc3 = lc;
	if (nlight < 3 || nocc > INT32_MAX / 2 ||
	    !lv_reserve((void **)&t->light, &lc, (size_t)nlight, sizeof *t->light) ||
	    !lv_reserve((void **)&t->light3, &lc3, (size_t)nlight, sizeof *t->light3))
		return -1;
	t->light_cap = (int)(lc < lc3 ? lc : lc3);
	for (int i = 0; i < nlight; i++) {
		t->light[i] = (lv_pt){ light[i].x, light[i].y };
		t->light3[i] = v3_make(light[i].x, light[i].y, 0);
	}
	t->nlight = nlight;
	t->light_area = lv_area(t->light, (uint32_t)nlight);
	t->scale = scale > 0 ? scale : 1;
	t->tol_len = LV_EPS_LEN * t->scale;
	t->key = key;
	t->draws = 0;
	t->cover = -1;
	if (!lv_reserve((void **)&t->occ, &t->occ_cap, nocc ? nocc : 1, sizeof *t->occ))
		return -1;
	for (size_t i = 0; i < nocc; i++) {
		const shaft_poly *o = &occ[sel ? sel[i] : i];
		v3 lo = o->v[0], hi = lo;
		for (int k = 1; k < o->n; k++)
			lo = v3_min(lo, o->v[k]), hi = v3_max(hi, o->v[k]);
		t->occ[i] = (lv_occ){ o, -1, 0, lo, hi };
	}
	t->nocc = nocc;
	if (nocc && lv_build_clusters(t) != 0)
		return -1;
	if (!lv_reserve((void **)&t->proj, &t->proj_cap, nocc ? nocc : 1, sizeof *t->proj))
		return -1;
	for (size_t i = 0; i < nocc; i++)
		t->proj[i].stamp = t->proj[i].edge_stamp = 0;
	t->stamp = 0;
	t->blocked = NULL;
	t->blocked_ctx = NULL;
	return lv_restart(t);
}

/* Lets empty cells be decided by segment tests. */
void lv_set_partial(lv_tree *t, lv_blocked_fn blocked, void *ctx)
{
	t->blocked = blocked;
	t->blocked_ctx = ctx;
	if (!t->nocc)
		t->nodes[LV_NODE_ROOT].kind = LV_UNIFORM;
}

/* LV_VISIBLE or LV_INVISIBLE for the line from the query point through
 * light point x, where no listed occluder meets it and all lines around
 * agree; the segment test starts from the hint of leaf. */
static int lv_uniform_at(lv_tree *t, int32_t leaf, lv_pt x)
{
	if (!t->blocked)
		return LV_VISIBLE;
	uint32_t hint = (uint32_t)t->nodes[leaf].c;
	bool hidden = t->blocked(t->blocked_ctx, t->p, x.u, x.v, &hint);
	t->nodes[leaf].c = (int32_t)hint;
	return hidden ? LV_INVISIBLE : LV_VISIBLE;
}

/* The same through the centre of fragment f. */
static int lv_uniform_kind(lv_tree *t, int32_t leaf, const lv_pt *f, uint32_t n)
{
	lv_pt c = { 0, 0 };
	for (uint32_t k = 0; k < n; k++)
		c.u += f[k].u / n, c.v += f[k].v / n;
	return lv_uniform_at(t, leaf, c);
}

/* Fills the line of edge a -> b with its form and tolerance. */
static void lv_make_line(const lv_tree *t, lv_line *l, v3 a, v3 b)
{
	l->h = pl_through(a, b);
	l->stamp = 0;
	l->f = pl_form_of(l->h, v3_make(1, 0, 0), v3_make(0, 1, 0));
	l->tol = LV_EPS * t->scale * (t->scale * v3_len(l->h.d) + v3_len(l->h.m));
}

/* Gives occluder o its edge lines, wound so that lines from L' that stab it
 * have side >= 0 against each, and decides whether L' straddles its plane. */
static int lv_prepare(lv_tree *t, lv_occ *o)
{
	const shaft_poly *p = o->poly;
	if (!lv_reserve((void **)&t->lines, &t->line_cap, t->nlines + (size_t)p->n, sizeof *t->lines))
		return -1;
	v3 nrm = v3_norm(poly_newell(p->v, p->n));
	double lo = INFINITY, hi = -INFINITY;
	for (int i = 0; i < t->nlight; i++) {
		double d = v3_dot(nrm, v3_sub(t->light3[i], p->v[0]));
		lo = lv_min(lo, d), hi = lv_max(hi, d);
	}
	bool reverse = lo >= -t->tol_len && hi > t->tol_len;
	o->two_sided = !reverse && !(hi <= t->tol_len && lo < -t->tol_len);
	o->first_line = (int32_t)t->nlines;
	for (int i = 0; i < p->n; i++) {
		int j = (i + 1) % p->n;
		v3 a = reverse ? p->v[p->n - 1 - i] : p->v[i];
		v3 b = reverse ? p->v[p->n - 1 - j] : p->v[j];
		lv_make_line(t, &t->lines[t->nlines++], a, b);
	}
	return 0;
}

/* Precomputes, for each of the k chain lines from first, the side of the
 * lines through a point x as linear functions of x: side(line(l_i, x), h) for
 * every vertex l_i of L', then side(line(x, q_k), h) for every vertex q_k of Q. */
static int lv_chain_forms(lv_tree *t, int32_t first, int k)
{
	size_t per = (size_t)(t->nlight + t->nq);
	if (!lv_reserve((void **)&t->forms, &t->form_cap, (size_t)k * per, sizeof *t->forms))
		return -1;
	for (int j = 0; j < k; j++) {
		const pl_line *h = &t->lines[first + j].h;
		lv_linear *f = t->forms + (size_t)j * per;
		for (int i = 0; i < t->nlight; i++) {
			v3 l = t->light3[i];
			f[i] = (lv_linear){ v3_add(h->m, v3_cross(h->d, l)), -v3_dot(l, h->m) };
		}
		for (int i = 0; i < t->nq; i++) {
			v3 q = t->q[i];
			f[t->nlight + i] = (lv_linear){ v3_sub(v3_cross(q, h->d), h->m), v3_dot(q, h->m) };
		}
	}
	return 0;
}

/* Signs of the linear forms f[0..nf) over the vertices of o: LV_POS, LV_NEG,
 * or both (mixed, or all within tol of zero). */
static int lv_signs(const lv_linear *f, int nf, const v3 *v, int nv, double tol)
{
	int cls = 0;
	for (int q = 0; q < nv; q++)
		for (int i = 0; i < nf; i++) {
			double s = v3_dot(v[q], f[i].w) + f[i].c;
			cls |= s > tol ? LV_POS : s < -tol ? LV_NEG : 0;
			if (cls == (LV_POS | LV_NEG))
				return cls;
		}
	return cls ? cls : LV_POS | LV_NEG;
}

/* Which sides of chain line j the lines that matter through the points v take
 * (an occluder's vertices, or a box's corners):
 * those lie both among the lines from L' through o and among the lines from
 * o to Q, each a convex hull of vertex-to-vertex lines (section 1); 0 when
 * none can matter. */
static int lv_classify(const lv_tree *t, const v3 *v, int nv, int j, double tol)
{
	size_t per = (size_t)(t->nlight + t->nq);
	const lv_linear *f = t->forms + (size_t)j * per;
	/* the cheaper family first; the other only when the first is undecided */
	bool q_first = t->nq > 0 && t->nq <= t->nlight;
	int cls = q_first ? lv_signs(f + t->nlight, t->nq, v, nv, tol) : lv_signs(f, t->nlight, v, nv, tol);
	if (cls == (LV_POS | LV_NEG) && t->nq > 0)
		cls = q_first ? lv_signs(f, t->nlight, v, nv, tol) : lv_signs(f + t->nlight, t->nq, v, nv, tol);
	return cls;
}

/* The chain leaves (bit per slot) that the lines through the points v[0..nv)
 * reach in the chain of k lines from first: one-sided slots 0..k-1; two-sided
 * slots 0..k-2 after a positive root and k-1..2k-3 after a negative one.
 * *mixed tells whether some line of the chain saw them on both sides. */
static uint32_t lv_chain_mask(const lv_tree *t, const v3 *v, int nv, int32_t first, int k, bool two,
			      bool *mixed)
{
	int cls[SHAFT_POLY_MAX];
	uint32_t mask = 0, known = 1; /* bit i: cls[i] is set */
	*mixed = false;
	cls[0] = lv_classify(t, v, nv, 0, t->lines[first].tol);
	*mixed |= cls[0] == (LV_POS | LV_NEG);
	if (!two) {
		for (int i = 0; i < k; i++) {
			if (i > 0) {
				cls[i] = lv_classify(t, v, nv, i, t->lines[first + i].tol);
				*mixed |= cls[i] == (LV_POS | LV_NEG);
			}
			if (cls[i] & LV_NEG)
				mask |= 1u << i;
			if (!(cls[i] & LV_POS))
				break;
		}
		return mask;
	}
	for (int side = 0; side < 2; side++) {
		int go = side == 0 ? LV_POS : LV_NEG, leave = side == 0 ? LV_NEG : LV_POS;
		if (!(cls[0] & go))
			continue;
		for (int i = 1; i < k; i++) {
			if (!(known >> i & 1u)) {
				cls[i] = lv_classify(t, v, nv, i, t->lines[first + i].tol);
				*mixed |= cls[i] == (LV_POS | LV_NEG);
				known |= 1u << i;
			}
			if (cls[i] & leave)
				mask |= 1u << (side * (k - 1) + i - 1);
			if (!(cls[i] & go))
				break;
		}
	}
	return mask;
}

/* A new node; its index. The pool must have room. */
static int32_t lv_push_node(lv_tree *t, lv_node n)
{
	t->nodes[t->nnodes] = n;
	return (int32_t)t->nnodes++;
}

/* Gives every slot of the chain its node: VISIBLE, or UNDEFINED with the list
 * of the entries that reach it (pairs[0..np)); slot_node receives the nodes. */
static int lv_fill_slots(lv_tree *t, size_t np, int nslots, int32_t *slot_node)
{
	size_t total = 0;
	uint32_t counts[2 * SHAFT_POLY_MAX] = { 0 };
	for (size_t j = 0; j < np; j++)
		for (int s = 0; s < nslots; s++)
			counts[s] += t->pairs[j].mask >> s & 1u;
	for (int s = 0; s < nslots; s++)
		total += counts[s];
	if (!lv_reserve((void **)&t->ids, &t->id_cap, t->nids + total, sizeof *t->ids))
		return -1;
	for (int s = 0; s < nslots; s++) {
		if (!counts[s]) {
			slot_node[s] = t->blocked ? lv_push_node(t, (lv_node){ LV_UNIFORM, 0, 0, 0 }) : LV_NODE_VISIBLE;
			continue;
		}
		uint32_t first = (uint32_t)t->nids;
		for (size_t j = 0; j < np; j++)
			if (t->pairs[j].mask >> s & 1u)
				t->ids[t->nids++] = t->pairs[j].entry;
		slot_node[s] = lv_push_node(t, (lv_node){ LV_UNDEFINED, (int32_t)first, (int32_t)counts[s], 0 });
	}
	return 0;
}

/* Links the chain's inner nodes (the first one replacing leaf) to each other and to the slots. */
static void lv_link_chain(lv_tree *t, int32_t leaf, int32_t first, int k, bool two, const int32_t *slot)
{
	int32_t inner[2 * SHAFT_POLY_MAX];
	int ninner = two ? 2 * k - 1 : k;
	inner[0] = leaf;
	for (int i = 1; i < ninner; i++)
		inner[i] = lv_push_node(t, (lv_node){ LV_INNER, 0, 0, 0 });
	if (!two) {
		for (int i = 0; i < k; i++)
			t->nodes[inner[i]] = (lv_node){ LV_INNER, first + i, slot[i],
							i + 1 < k ? inner[i + 1] : LV_NODE_INVISIBLE };
		return;
	}
	/* inner[1 .. k-1]: chain after a positive root; inner[k .. 2k-2]: after a negative one */
	t->nodes[leaf] = (lv_node){ LV_INNER, first, inner[k], inner[1] };
	for (int i = 1; i < k; i++) {
		int32_t pnext = i + 1 < k ? inner[i + 1] : LV_NODE_INVISIBLE;
		int32_t nnext = i + 1 < k ? inner[k + i] : LV_NODE_INVISIBLE;
		t->nodes[inner[i]] = (lv_node){ LV_INNER, first + i, slot[i - 1], pnext };
		t->nodes[inner[k + i - 1]] = (lv_node){ LV_INNER, first + i, nnext, slot[k - 1 + i - 1] };
	}
}

/* Pushes an entry to look at. */
static int lv_push_entry(lv_tree *t, size_t *n, uint32_t e)
{
	if (!lv_reserve((void **)&t->estack, &t->estack_cap, *n + 1, sizeof *t->estack))
		return -1;
	t->estack[(*n)++] = e;
	return 0;
}

/* The eight corners of a box. */
static void lv_corners(v3 lo, v3 hi, v3 *c)
{
	for (int i = 0; i < 8; i++)
		c[i] = v3_make(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
}

/* Inserts the leaf's entries (but the chosen occluder) into the new chain:
 * pairs of an entry and its slots; a cluster that some chain line sees on
 * both sides is replaced by its children. Returns the number of pairs. */
static int64_t lv_insert_entries(lv_tree *t, uint32_t off, uint32_t cnt, uint32_t chosen, int32_t first,
				 int k, bool two)
{
	size_t ns = 0, np = 0;
	for (uint32_t j = 0; j < cnt; j++)
		if (lv_push_entry(t, &ns, t->ids[off + j]) != 0)
			return -1;
	while (ns > 0) {
		uint32_t e = t->estack[--ns];
		bool mixed;
		uint32_t mask;
		if (e == chosen)
			continue;
		if (e < t->nocc) {
			const shaft_poly *o = t->occ[e].poly;
			mask = lv_chain_mask(t, o->v, o->n, first, k, two, &mixed);
		} else {
			const lv_cluster *c = &t->clusters[e - t->nocc];
			v3 corner[8];
			lv_corners(c->lo, c->hi, corner);
			mask = lv_chain_mask(t, corner, 8, first, k, two, &mixed);
			if (mixed && mask) {
				uint32_t c0 = c->child[0], c1 = c->child[1];
				if (lv_push_entry(t, &ns, c0) != 0 || lv_push_entry(t, &ns, c1) != 0)
					return -1;
				continue;
			}
		}
		if (!mask)
			continue;
		if (!lv_reserve((void **)&t->pairs, &t->pair_cap, np + 1, sizeof *t->pairs))
			return -1;
		t->pairs[np++] = (lv_pair){ e, mask };
	}
	return (int64_t)np;
}

/* Expands UNDEFINED leaf: the chain of occluder chosen replaces it, and the
 * other entries of its list are inserted into the chain. */
static int lv_expand(lv_tree *t, int32_t leaf, uint32_t chosen)
{
	uint32_t off = (uint32_t)t->nodes[leaf].a, cnt = (uint32_t)t->nodes[leaf].b;
	lv_occ *o = &t->occ[chosen];
	if (o->first_line < 0 && lv_prepare(t, o) != 0)
		return -1;
	int k = o->poly->n;
	bool two = o->two_sided;
	int nslots = two ? 2 * (k - 1) : k;
	if (lv_chain_forms(t, o->first_line, k) != 0)
		return -1;
	int64_t np = lv_insert_entries(t, off, cnt, chosen, o->first_line, k, two);
	if (np < 0 || !lv_reserve((void **)&t->nodes, &t->node_cap, t->nnodes + (size_t)(2 * k + nslots), sizeof *t->nodes))
		return -1;
	int32_t slot[2 * SHAFT_POLY_MAX];
	if (lv_fill_slots(t, (size_t)np, nslots, slot) != 0)
		return -1;
	lv_link_chain(t, leaf, o->first_line, k, two, slot);
	return 0;
}

/* True when the polygon v[0..n) is convex and counter-clockwise (straight corners allowed). */
static bool lv_convex(const lv_pt *v, int n, double tol)
{
	for (int i = 0; i < n; i++) {
		lv_pt a = v[(i + n - 1) % n], b = v[i], c = v[(i + 1) % n];
		double ux = b.u - a.u, uy = b.v - a.v, wx = c.u - b.u, wy = c.v - b.v;
		if (ux * wy - uy * wx < -tol * (fabs(ux) + fabs(uy) + fabs(wx) + fabs(wy)))
			return false;
	}
	return true;
}

/* Projects occluder i from the query point onto the light plane (its part
 * nearer to the light than the point), once per query. */
static const lv_proj *lv_projection(lv_tree *t, uint32_t i)
{
	lv_proj *pr = &t->proj[i];
	if (pr->stamp == t->stamp)
		return pr;
	pr->stamp = t->stamp;
	const shaft_poly *o = t->occ[i].poly;
	v3 p = t->p, c[SHAFT_POLY_MAX + 1];
	double zmax = p.z * (1 - 1e-6);
	bool near = true;
	for (int k = 0; k < o->n && near; k++)
		near = zmax - o->v[k].z >= 0;
	const v3 *cv = o->v;
	int n = o->n;
	if (!near) {
		n = poly_clip(o->v, o->n, v3_make(0, 0, -1), -zmax, c);
		cv = c;
	}
	pr->n = n;
	pr->lo_u = pr->lo_v = INFINITY;
	pr->hi_u = pr->hi_v = -INFINITY;
	for (int k = 0; k < n; k++) {
		double f = p.z / (p.z - cv[k].z);
		lv_pt q = { p.x + (cv[k].x - p.x) * f, p.y + (cv[k].y - p.y) * f };
		pr->v[k] = q;
		pr->lo_u = lv_min(pr->lo_u, q.u), pr->hi_u = lv_max(pr->hi_u, q.u);
		pr->lo_v = lv_min(pr->lo_v, q.v), pr->hi_v = lv_max(pr->hi_v, q.v);
	}
	pr->flipped = n >= 3 && lv_area(pr->v, (uint32_t)n) < 0;
	if (pr->flipped)
		for (int a = 0, b = n - 1; a < b; a++, b--) {
			lv_pt tmp = pr->v[a];
			pr->v[a] = pr->v[b];
			pr->v[b] = tmp;
		}
	double mag = lv_max(lv_max(fabs(pr->lo_u), fabs(pr->hi_u)), lv_max(fabs(pr->lo_v), fabs(pr->hi_v)));
	pr->tol = 1e-9 * (t->scale + (n > 0 ? mag : 0));
	if (n > 3 && !lv_convex(pr->v, n, pr->tol))
		pr->n = -1; /* (a triangle is convex once wound counter-clockwise) */
	pr->area = pr->n >= 3 ? lv_area(pr->v, (uint32_t)pr->n) : 0;
	return pr;
}

/* True when every point of b lies strictly outside one edge of the convex
 * counter-clockwise polygon a (by more than tol). */
static bool lv_separated(const lv_pt *a, int na, const lv_pt *b, int nb, double tol)
{
	for (int i = 0, j = na - 1; i < na; j = i++) {
		double eu = a[i].u - a[j].u, ev = a[i].v - a[j].v, lim = -tol * (fabs(eu) + fabs(ev));
		bool out = true;
		for (int k = 0; k < nb && out; k++)
			out = eu * (b[k].v - a[j].v) - ev * (b[k].u - a[j].u) < lim;
		if (out)
			return true;
	}
	return false;
}

/* True when every point of b lies strictly inside the convex counter-clockwise polygon a. */
static bool lv_inside(const lv_pt *a, int na, const lv_pt *b, int nb, double tol)
{
	for (int i = 0, j = na - 1; i < na; j = i++) {
		double eu = a[i].u - a[j].u, ev = a[i].v - a[j].v, lim = tol * (fabs(eu) + fabs(ev));
		for (int k = 0; k < nb; k++)
			if (!(eu * (b[k].v - a[j].v) - ev * (b[k].u - a[j].u) > lim))
				return false;
	}
	return true;
}

/* How fragment f (n vertices, bounds box) relates to occluder i seen from the
 * query point; only clear-cut answers are DISJOINT or COVERS. */
static int lv_relate(lv_tree *t, uint32_t i, const lv_pt *f, uint32_t n, const double *box)
{
	const lv_proj *pr = lv_projection(t, i);
	if (pr->n < 0)
		return LV_PARTIAL;
	if (pr->n < 3)
		return LV_DISJOINT;
	double tol = pr->tol;
	if (pr->lo_u > box[2] + tol || pr->hi_u < box[0] - tol || pr->lo_v > box[3] + tol || pr->hi_v < box[1] - tol)
		return LV_DISJOINT;
	if (lv_separated(pr->v, pr->n, f, (int)n, tol) || lv_separated(f, (int)n, pr->v, pr->n, tol))
		return LV_DISJOINT;
	return lv_inside(pr->v, pr->n, f, (int)n, tol) ? LV_COVERS : LV_PARTIAL;
}

/* The first position whose running total exceeds r (binary search). */
static uint32_t lv_pick(const double *run, uint32_t n, double r)
{
	uint32_t lo = 0, hi = n - 1;
	while (lo < hi) {
		uint32_t mid = lo + (hi - lo) / 2;
		if (run[mid] > r)
			hi = mid;
		else
			lo = mid + 1;
	}
	return lo;
}

/* Whether a cluster's box, seen from the query point, may overlap the
 * fragment's bounds (box); cached per query. */
static bool lv_cluster_meets(lv_tree *t, uint32_t c, const double *box, double tol)
{
	lv_cbox *cb = &t->cbox[c];
	if (cb->stamp != t->stamp) {
		const lv_cluster *cl = &t->clusters[c];
		v3 corner[8], p = t->p;
		double zmax = p.z * (1 - 1e-6);
		lv_corners(cl->lo, cl->hi, corner);
		cb->stamp = t->stamp;
		cb->ok = 1;
		cb->lo_u = cb->lo_v = INFINITY;
		cb->hi_u = cb->hi_v = -INFINITY;
		for (int k = 0; k < 8 && cb->ok; k++) {
			if (!(corner[k].z < zmax)) {
				cb->ok = 0;
				break;
			}
			double f = p.z / (p.z - corner[k].z);
			double u = p.x + (corner[k].x - p.x) * f, v = p.y + (corner[k].y - p.y) * f;
			cb->lo_u = lv_min(cb->lo_u, u), cb->hi_u = lv_max(cb->hi_u, u);
			cb->lo_v = lv_min(cb->lo_v, v), cb->hi_v = lv_max(cb->hi_v, v);
		}
	}
	if (!cb->ok)
		return true;
	double tl = tol + 1e-9 * lv_max(lv_max(fabs(cb->lo_u), fabs(cb->hi_u)), lv_max(fabs(cb->lo_v), fabs(cb->hi_v)));
	return !(cb->lo_u > box[2] + tl || cb->hi_u < box[0] - tl || cb->lo_v > box[3] + tl || cb->hi_v < box[1] - tl);
}

/* Records occluder i as overlapping the fragment, with its weight. */
static int lv_add_partial(lv_tree *t, uint32_t *np, double *total, uint32_t i, double cap)
{
	if (!lv_reserve((void **)&t->partial, &t->partial_cap, (size_t)*np + 1, sizeof *t->partial) ||
	    !lv_reserve((void **)&t->weight, &t->weight_cap, (size_t)*np + 1, sizeof *t->weight))
		return -1;
	const lv_proj *pr = &t->proj[i];
	*total += lv_min(pr->n >= 3 ? pr->area : cap, cap) + 1e-300;
	t->weight[*np] = *total;
	t->partial[(*np)++] = i;
	return 0;
}

/* Keeps, for the only point ever queried, just the overlapping occluders in the leaf's list. */
static int lv_keep_partial(lv_tree *t, int32_t leaf, uint32_t np)
{
	if (!lv_reserve((void **)&t->ids, &t->id_cap, t->nids + np, sizeof *t->ids))
		return -1;
	t->nodes[leaf].a = (int32_t)t->nids;
	t->nodes[leaf].b = (int32_t)np;
	memcpy(t->ids + t->nids, t->partial, np * sizeof *t->ids);
	t->nids += np;
	return 0;
}


/* True when the segment a-b meets the interior of the convex counter-clockwise
 * fragment f (deeper than the tolerance: a segment along its boundary does not). */
static bool lv_segment_enters(lv_pt a, lv_pt b, const lv_pt *f, uint32_t n, double tol)
{
	double t0 = 0, t1 = 1;
	for (uint32_t i = 0, j = n - 1; i < n; j = i++) {
		double eu = f[i].u - f[j].u, ev = f[i].v - f[j].v, lim = tol * (fabs(eu) + fabs(ev));
		if (eu == 0 && ev == 0)
			continue; /* a repeated vertex bounds nothing */
		double g0 = eu * (a.v - f[j].v) - ev * (a.u - f[j].u) - lim;
		double g1 = eu * (b.v - f[j].v) - ev * (b.u - f[j].u) - lim;
		if (g0 <= 0 && g1 <= 0)
			return false;
		if (g0 < 0)
			t0 = lv_max(t0, g0 / (g0 - g1));
		else if (g1 < 0)
			t1 = lv_min(t1, g0 / (g0 - g1));
		if (t0 >= t1)
			return false;
	}
	return true;
}

/* True when edge a-b of an occluder (centre m) may bound the union of the
 * occluders as seen from p: unless the triangle across it (third vertex nb)
 * lies on the other side of the plane through p and the edge, as then the
 * lines just past the edge meet that triangle instead. */
static bool lv_edge_may_bound(v3 p, v3 a, v3 b, v3 m, const v3 *nb)
{
	if (!nb)
		return true;
	v3 pa = v3_sub(a, p), pb = v3_sub(b, p), n = v3_cross(pa, pb), pm = v3_sub(m, p), pn = v3_sub(*nb, p);
	double so = v3_dot(n, pm), sn = v3_dot(n, pn), nl = v3_len(n);
	return !(so * sn < 0 && fabs(so) > 1e-9 * nl * v3_len(pm) && fabs(sn) > 1e-9 * nl * v3_len(pn));
}

/* The edges of occluder i that may bound the union seen from the query point
 * (a bit per edge), once per query; all bits when part of it is not nearer
 * the light than the point. */
static uint32_t lv_bounding_edges(lv_tree *t, uint32_t i)
{
	lv_proj *pr = &t->proj[i];
	if (pr->edge_stamp == t->stamp)
		return pr->edges;
	pr->edge_stamp = t->stamp;
	const shaft_poly *o = t->occ[i].poly;
	v3 p = t->p, m = { 0, 0, 0 };
	double zmax = p.z * (1 - 1e-6);
	pr->edges = UINT32_MAX;
	for (int k = 0; k < o->n; k++) {
		if (!(o->v[k].z < zmax))
			return pr->edges;
		m = v3_add(m, o->v[k]);
	}
	m = v3_scale(m, 1.0 / o->n);
	pr->edges = 0;
	for (int k = 0; k < o->n; k++)
		if (lv_edge_may_bound(p, o->v[k], o->v[(k + 1) % o->n], m, o->nbmask >> k & 1u ? &o->nb[k] : NULL))
			pr->edges |= 1u << k;
	return pr->edges;
}

/* True when occluder i has an edge that may bound the union and enters f;
 * *bad when it cannot be told (part of it is not nearer the light than p). */
static bool lv_occluder_bounds(lv_tree *t, uint32_t i, const lv_pt *f, uint32_t n, double tol, bool *bad)
{
	uint32_t edges = lv_bounding_edges(t, i);
	if (edges == UINT32_MAX) {
		*bad = true;
		return true;
	}
	/* wholly nearer the light, so its projection is its own vertices, projected */
	const lv_proj *pr = &t->proj[i];
	int k = t->occ[i].poly->n;
	for (int a = 0; a < k; a++) {
		int b = (a + 1) % k;
		if (edges >> a & 1u &&
		    lv_segment_enters(pr->v[pr->flipped ? k - 1 - a : a], pr->v[pr->flipped ? k - 1 - b : b], f, n, tol))
			return true;
	}
	return false;
}

/* Where point c lies against the projection of occluder i: 1 inside, -1
 * outside, 0 too near its outline to tell. */
static int lv_point_side(const lv_tree *t, uint32_t i, lv_pt c)
{
	const lv_proj *pr = &t->proj[i];
	int side = 1;
	for (int a = 0, b = pr->n - 1; a < pr->n; b = a++) {
		double eu = pr->v[a].u - pr->v[b].u, ev = pr->v[a].v - pr->v[b].v, lim = pr->tol * (fabs(eu) + fabs(ev));
		double g = eu * (c.v - pr->v[b].v) - ev * (c.u - pr->v[b].u);
		if (g < -lim)
			return -1;
		if (g <= lim)
			side = 0;
	}
	return side;
}

/* Decides fragment f (n vertices) from the occluders that overlap it,
 * partial[0..np), as a whole: when no edge of theirs that may bound their
 * union enters f, f is all hidden or all visible, and a point inside f tells
 * which. Else moves the occluders with such an edge to the front of partial
 * (*nbound of them) and returns LV_UNDEFINED. */
static int lv_union_decide(lv_tree *t, int32_t leaf, const lv_pt *f, uint32_t n, uint32_t np, uint32_t *nbound)
{
	double tol = 1e-9;
	uint32_t nb = 0;
	bool bad = false;
	for (uint32_t k = 0; k < np; k++) {
		uint32_t i = t->partial[k];
		if (t->proj[i].n < 3 || lv_occluder_bounds(t, i, f, n, tol, &bad)) {
			t->partial[k] = t->partial[nb];
			t->partial[nb++] = i;
		}
	}
	*nbound = bad ? 0 : nb;
	if (bad || nb > 0)
		return LV_UNDEFINED;
	lv_pt c = { 0, 0 };
	for (uint32_t k = 0; k < n; k++)
		c.u += f[k].u / n, c.v += f[k].v / n;
	for (int trial = 0; trial <= (int)n; trial++) {
		lv_pt x = trial == 0 ? c : (lv_pt){ (2 * c.u + f[trial - 1].u) / 3, (2 * c.v + f[trial - 1].v) / 3 };
		bool unsure = false;
		for (uint32_t k = 0; k < np; k++) {
			int side = lv_point_side(t, t->partial[k], x);
			if (side > 0)
				return LV_INVISIBLE;
			unsure |= side == 0;
		}
		if (!unsure)
			return lv_uniform_at(t, leaf, x);
	}
	return LV_UNDEFINED;
}

/* The bounds of fragment f: lowest u and v, then highest u and v. */
static void lv_bounds(const lv_pt *f, uint32_t n, double *box)
{
	box[0] = box[1] = INFINITY;
	box[2] = box[3] = -INFINITY;
	for (uint32_t k = 0; k < n; k++) {
		box[0] = lv_min(box[0], f[k].u), box[1] = lv_min(box[1], f[k].v);
		box[2] = lv_max(box[2], f[k].u), box[3] = lv_max(box[3], f[k].v);
	}
}

/* True when the occluder that last covered a fragment covers f too: a
 * neighbouring point's light is often hidden by the same one. */
static bool lv_covered_again(lv_tree *t, const lv_pt *f, uint32_t n, const double *box)
{
	return t->cover >= 0 && lv_relate(t, (uint32_t)t->cover, f, n, box) == LV_COVERS;
}

/* Decides an UNDEFINED leaf for the current fragment without growing the tree
 * when its occluders all miss it (LV_VISIBLE) or one covers it (LV_INVISIBLE);
 * else returns LV_UNDEFINED with *chosen a random occluder that overlaps the
 * fragment (by projected area). */
static int lv_leaf_test(lv_tree *t, int32_t leaf, const lv_pt *f, uint32_t n, uint32_t *chosen)
{
	uint32_t off = (uint32_t)t->nodes[leaf].a, cnt = (uint32_t)t->nodes[leaf].b, np = 0;
	double box[4];
	lv_bounds(f, n, box);
	if (lv_covered_again(t, f, n, box))
		return LV_INVISIBLE;
	double cap = (box[2] - box[0]) * (box[3] - box[1]), total = 0, tol = 1e-9 * t->scale;
	size_t ns = 0;
	for (uint32_t j = 0; j < cnt; j++)
		if (lv_push_entry(t, &ns, t->ids[off + j]) != 0)
			return -1;
	while (ns > 0) {
		uint32_t e = t->estack[--ns];
		if (e >= t->nocc) {
			uint32_t c = e - (uint32_t)t->nocc;
			if (lv_cluster_meets(t, c, box, tol) &&
			    (lv_push_entry(t, &ns, t->clusters[c].child[0]) != 0 ||
			     lv_push_entry(t, &ns, t->clusters[c].child[1]) != 0))
				return -1;
			continue;
		}
		int r = lv_relate(t, e, f, n, box);
		if (r == LV_COVERS) {
			t->cover = e;
			return LV_INVISIBLE;
		}
		if (r == LV_PARTIAL && lv_add_partial(t, &np, &total, e, cap) != 0)
			return -1;
	}
	if (np == 0)
		return lv_uniform_kind(t, leaf, f, n);
	uint32_t nbound = 0, noverlap = np;
	int whole = lv_union_decide(t, leaf, f, n, np, &nbound);
	if (whole != LV_UNDEFINED)
		return whole;
	if (nbound > 0) {
		/* split by an occluder whose outline crosses the fragment */
		total = 0;
		for (uint32_t k = 0; k < nbound; k++) {
			const lv_proj *pr = &t->proj[t->partial[k]];
			total += lv_min(pr->n >= 3 ? pr->area : cap, cap) + 1e-300;
			t->weight[k] = total;
		}
		np = nbound;
	}
	*chosen = t->partial[lv_pick(t->weight, np, total * rng_unit(rng_bits(t->key, t->draws++)))];
	if (t->single && lv_keep_partial(t, leaf, noverlap) != 0)
		return -1;
	return LV_UNDEFINED;
}

/* Appends a finished fragment to the query's output. */
static int lv_emit(lv_tree *t, const lv_pt *v, uint32_t n, int visible)
{
	if (!lv_reserve((void **)&t->out, &t->out_cap, t->nout + n, sizeof *t->out) ||
	    !lv_reserve((void **)&t->frags, &t->frag_cap, t->nfrags + 1, sizeof *t->frags))
		return -1;
	memcpy(t->out + t->nout, v, n * sizeof *v);
	t->frags[t->nfrags++] = (lv_frag){ (int32_t)t->nout, (int32_t)n, visible };
	t->nout += n;
	return 0;
}

/* Splits fragment v[0..n) with side values s (near-zero already zeroed) into
 * the negative part at neg and the positive part at pos; returns their sizes. */
static void lv_split(const lv_pt *v, const double *s, uint32_t n, lv_pt *neg, uint32_t *nn,
		     lv_pt *pos, uint32_t *np)
{
	uint32_t a = 0, b = 0;
	for (uint32_t i = 0; i < n; i++) {
		uint32_t j = i + 1 < n ? i + 1 : 0;
		if (s[i] <= 0)
			neg[a++] = v[i];
		if (s[i] >= 0)
			pos[b++] = v[i];
		if ((s[i] < 0 && s[j] > 0) || (s[i] > 0 && s[j] < 0)) {
			double f = s[i] / (s[i] - s[j]);
			lv_pt x = { v[i].u + f * (v[j].u - v[i].u), v[i].v + f * (v[j].v - v[i].v) };
			neg[a++] = x;
			pos[b++] = x;
		}
	}
	*nn = a;
	*np = b;
}

/* Pushes a query entry. */
static int lv_push(lv_tree *t, size_t *depth, lv_entry e)
{
	if (!lv_reserve((void **)&t->stack, &t->stack_cap, *depth + 1, sizeof *t->stack))
		return -1;
	t->stack[(*depth)++] = e;
	return 0;
}

/* Filters the top entry through inner node nd: follows a child (returns 0), or
 * splits the fragment along s = 0 into two entries, negative below and positive
 * on top (returns 1); -1 when out of memory. */
static int lv_step_inner(lv_tree *t, size_t *depth, v3 p, lv_node nd)
{
	lv_entry *e = &t->stack[*depth - 1];
	lv_line *l = &t->lines[nd.a];
	if (l->stamp != t->stamp) {
		l->seen = pl_form_at(&l->f, p);
		l->stamp = t->stamp;
	}
	pl_affine2 f = l->seen;
	if (!lv_reserve((void **)&t->s, &t->s_cap, e->n, sizeof *t->s))
		return -1;
	const lv_pt *v = t->arena + e->off;
	bool pos = false, neg = false;
	for (uint32_t i = 0; i < e->n; i++) {
		double s = pl_affine2_at(f, v[i].u, v[i].v);
		if (s > l->tol)
			pos = true;
		else if (s < -l->tol)
			neg = true;
		else
			s = 0;
		t->s[i] = s;
	}
	if (!neg || !pos) {
		e->node = neg ? nd.b : nd.c;
		return 0;
	}
	lv_entry old = *e;
	uint32_t top = old.off + old.n, n = old.n, nn, np;
	if (!lv_reserve((void **)&t->arena, &t->arena_cap, (size_t)top + 2 * (size_t)n + 2, sizeof *t->arena))
		return -1;
	lv_pt *neg_at = t->arena + top, *pos_at = neg_at + n + 1;
	lv_split(t->arena + old.off, t->s, n, neg_at, &nn, pos_at, &np);
	memmove(neg_at + nn, pos_at, np * sizeof *pos_at);
	double min_area = LV_AREA_EPS * t->light_area;
	bool keep_neg = nn >= 3 && lv_area(neg_at, nn) > min_area;
	bool keep_pos = np >= 3 && lv_area(neg_at + nn, np) > min_area;
	(*depth)--;
	if (keep_neg && lv_push(t, depth, (lv_entry){ nd.b, top, nn }) != 0)
		return -1;
	if (keep_pos && lv_push(t, depth, (lv_entry){ nd.c, top + nn, np }) != 0)
		return -1;
	return 1;
}

/* Copies L' into the arena as the query's first entry. */
static int lv_start_query(lv_tree *t, size_t *depth)
{
	if (!lv_reserve((void **)&t->arena, &t->arena_cap, (size_t)t->nlight, sizeof *t->arena))
		return -1;
	memcpy(t->arena, t->light, (size_t)t->nlight * sizeof *t->light);
	t->nout = 0;
	t->nfrags = 0;
	*depth = 0;
	return lv_push(t, depth, (lv_entry){ LV_NODE_ROOT, 0, (uint32_t)t->nlight });
}

/* Filters L' as seen from p down the tree, growing it where the fragments go. */
int lv_query(lv_tree *t, v3 p, lv_result *res)
{
	if (lv_tree_bytes(t) > LV_TREE_BUDGET && lv_restart(t) != 0)
		return -1;
	size_t depth, splits = 0;
	if (lv_start_query(t, &depth) != 0)
		return -1;
	t->p = p;
	if (++t->stamp == 0) {
		for (size_t i = 0; i < t->nocc; i++)
			t->proj[i].stamp = t->proj[i].edge_stamp = 0;
		for (size_t i = 0; i < t->nlines; i++)
			t->lines[i].stamp = 0;
		t->stamp = 1;
	}
	double box[4];
	lv_bounds(t->light, (uint32_t)t->nlight, box);
	if (lv_covered_again(t, t->light, (uint32_t)t->nlight, box)) {
		/* all of L' hidden behind one occluder: no need to walk the tree */
		if (lv_emit(t, t->light, (uint32_t)t->nlight, 0) != 0)
			return -1;
		depth = 0;
	}
	size_t nvisible = 0;
	while (depth > 0) {
		lv_entry *e = &t->stack[depth - 1];
		lv_node nd = t->nodes[e->node];
		if (nd.kind == LV_INNER) {
			int r = lv_step_inner(t, &depth, p, nd);
			if (r < 0)
				return -1;
			splits += (size_t)r;
			continue;
		}
		int kind = nd.kind;
		if (kind == LV_UNIFORM) {
			/* one line decides the fragment, not the cell: the lines of a
			 * cell through different points need not form one piece */
			kind = lv_uniform_kind(t, e->node, t->arena + e->off, e->n);
		}
		if (kind == LV_UNDEFINED) {
			uint32_t chosen = 0;
			kind = lv_leaf_test(t, e->node, t->arena + e->off, e->n, &chosen);
			if (kind < 0)
				return -1;
			if (kind == LV_UNDEFINED) {
				if (lv_tree_bytes(t) > LV_TREE_LIMIT || lv_expand(t, e->node, chosen) != 0)
					return -1;
				continue;
			}
		}
		int visible = kind == LV_VISIBLE;
		if (lv_emit(t, t->arena + e->off, e->n, visible) != 0)
			return -1;
		nvisible += (size_t)visible;
		depth--;
	}
	res->pts = t->out;
	res->frags = t->frags;
	res->nfrags = t->nfrags;
	res->nvisible = nvisible;
	res->whole = splits == 0 && t->nfrags == 1 ? (nvisible ? 1 : -1) : 0;
	return 0;
}
