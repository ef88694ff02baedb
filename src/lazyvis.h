/* lazyvis.h: the lazy BSP of lines from a convex light polygon through its
 * occluders, grown only where point queries go, and the queries that filter
 * the light into visible and hidden fragments (ALGORITHM.md sections 2, 5, 6) [lv_]. */
#ifndef PENUMBRA_LAZYVIS_H
#define PENUMBRA_LAZYVIS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "plucker.h"
#include "shaft.h"

/* A point of the light plane z = 0 in frame coordinates. */
typedef struct lv_pt {
	double u, v;
} lv_pt;

/* Leaf and node kinds. */
enum lv_kind {
	LV_INNER,     /* splits lines by the sign of their side against one occluder edge */
	LV_VISIBLE,   /* lines that meet no occluder */
	LV_INVISIBLE, /* lines that meet one */
	LV_UNDEFINED, /* not decided yet: holds the occluders still to insert */
	LV_UNIFORM    /* no listed occluder meets it: the fragment of one query
		       * point is all hidden or all visible, as one segment test
		       * tells (the cell as a whole need not be: its lines through
		       * different points can form separate pieces) */
};

/* Whether the segment from query point p to light point (u, v, 0) (frame
 * coordinates) meets a shadow-casting triangle: the test of LV_UNIFORM cells.
 * *hint is 0 or 1 + a triangle to try first (the one that blocked the last
 * segment tested in the same leaf); it becomes 1 + the one found. */
typedef bool (*lv_blocked_fn)(void *ctx, v3 p, double u, double v, uint32_t *hint);

/* One node, 16 bytes: an inner node (line, negative child, positive child) or
 * an UNDEFINED leaf (first, count of its occluder list); c of an UNDEFINED or
 * UNIFORM leaf holds the hint of its last segment test. */
typedef struct lv_node {
	int32_t kind;
	int32_t a, b, c;
} lv_node;

/* An occluder edge as a line, in the form of its side against view lines. */
typedef struct lv_line {
	uint32_t stamp;  /* (what queries read first, together) */
	double tol;      /* side values within tol of zero count as zero */
	pl_affine2 seen; /* the form at the query point of query number stamp */
	pl_form f;
	pl_line h;
} lv_line;

/* What the tree knows of one occluder. */
typedef struct lv_occ {
	const shaft_poly *poly;
	int32_t first_line; /* its edges as lines, -1 until it is first expanded */
	int32_t two_sided;  /* L' straddles its plane: the chain takes both crossings */
	v3 lo, hi;          /* bounds */
} lv_occ;

/* A cluster of occluders (a node of a hierarchy over them): bounds and two
 * children. Lists in the tree hold entries: an occluder (id < number of
 * occluders) or a cluster (id - number of occluders), tested as a whole
 * through its bounding box while that decides, else through its children. */
typedef struct lv_cluster {
	v3 lo, hi;
	uint32_t child[2];
} lv_cluster;

/* One fragment of the light reached by a query. */
typedef struct lv_frag {
	int32_t first, n; /* vertices in the query's vertex array */
	int32_t visible;
} lv_frag;

/* The result of a query, valid until the next one. */
typedef struct lv_result {
	const lv_pt *pts;    /* vertices of all fragments */
	const lv_frag *frags;
	size_t nfrags;
	size_t nvisible;     /* fragments that are visible */
	int whole;           /* 1: all of L' is visible without a split, -1: all hidden */
} lv_result;

/* Counters of one tree (since its last reset). */
typedef struct lv_counts {
	size_t nodes, lines, ids;
	size_t bytes; /* memory the tree holds now */
} lv_counts;

typedef struct lv_tree lv_tree;

/* A new empty tree with its pools (reused across groups); NULL when out of memory. */
lv_tree *lv_new(void);
/* Frees a tree and its pools. */
void lv_free(lv_tree *t);
/* Starts the tree of one pass: light L' (light[0..nlight), counter-clockwise
 * in the frame's z = 0 plane), Q (q[0..nq), a convex polygon holding every
 * point that will be queried; nq = 0 when unknown), single (1 when one point
 * only will be queried: the tree then keeps only what that point needs), the
 * occluders occ[sel[i]] for i < nocc (occ[i] when sel is NULL), the shaft's
 * scale, and the key of its random stream. Returns 0, -1 when out of memory. */
int lv_reset(lv_tree *t, const v3 *light, int nlight, const v3 *q, int nq, int single,
	     const shaft_poly *occ, const uint32_t *sel, size_t nocc, double scale, uint64_t key);
/* Tells the tree of the pass just reset that occluders were left out of it
 * (closed surfaces' inner parts, whose edges bound no hidden lines of the
 * pass): it then decides lines that meet no listed occluder by segment tests
 * through blocked(ctx, ...) instead of taking them as visible. */
void lv_set_partial(lv_tree *t, lv_blocked_fn blocked, void *ctx);
/* Filters L' as seen from point p (frame coordinates, on the receiver) down
 * the tree, growing it where needed. Returns 0, -1 when out of memory. */
int lv_query(lv_tree *t, v3 p, lv_result *res);
/* The tree's current counters. */
lv_counts lv_count(const lv_tree *t);
/* Bytes held by the pools (at their largest), for --stats. */
size_t lv_pool_bytes(const lv_tree *t);

#endif
