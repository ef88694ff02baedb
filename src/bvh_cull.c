/* bvh_cull.c: shaft culling for the exact integrator: the shadow casters
 * that may meet a convex region, found by testing node boxes and then the
 * triangles themselves against the region's bounding planes, in double. */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "bvh_impl.h"

/* True when point x is outside plane pl with offset d, beyond rounding. */
static bool point_outside(const bvh_plane *pl, v3 x, double d)
{
	double s = pl->n.x * x.x + pl->n.y * x.y + pl->n.z * x.z;
	double mag = fabs(pl->n.x * x.x) + fabs(pl->n.y * x.y) + fabs(pl->n.z * x.z) + fabs(d);
	return s - d > 8 * DBL_EPSILON * mag;
}

/* True when slot i of nd lies entirely outside one of the planes: its corner
 * least far along the plane's normal is outside (the boxes are scaled by scale). */
static bool slot_outside(const bvh_node *nd, int i, const bvh_plane *planes, int np, double scale)
{
	for (int k = 0; k < np; k++) {
		const bvh_plane *pl = &planes[k];
		v3 c = v3_make(nd->b[pl->n.x >= 0 ? 0 : 3][i], nd->b[pl->n.y >= 0 ? 1 : 4][i],
			       nd->b[pl->n.z >= 0 ? 2 : 5][i]);
		if (point_outside(pl, c, pl->d * scale))
			return true;
	}
	return false;
}

/* True when all three vertices of scene triangle tri are outside one plane. */
static bool tri_outside(const scene *s, uint32_t tri, const bvh_plane *planes, int np)
{
	const scene_tri *st = &s->tris[tri];
	for (int k = 0; k < np; k++) {
		int out = 0;
		for (int j = 0; j < 3; j++)
			out += point_outside(&planes[k], s->pos[st->v[j]], planes[k].d);
		if (out == 3)
			return true;
	}
	return false;
}

/* A growing output list of triangle indices, filled from its start. */
typedef struct cull_out {
	uint32_t **buf;
	size_t *cap, len;
} cull_out;

/* Appends tri to o; false when out of memory. */
static bool cull_push(cull_out *o, uint32_t tri)
{
	if (o->len == *o->cap) {
		size_t cap = *o->cap ? 2 * *o->cap : 256;
		uint32_t *nb = realloc(*o->buf, cap * sizeof *nb);
		if (!nb)
			return false;
		*o->buf = nb;
		*o->cap = cap;
	}
	(*o->buf)[o->len++] = tri;
	return true;
}

/* Appends the shadow casters of leaf ref not outside a plane; false when out of memory. */
static bool leaf_cull(const bvh *b, bvh_ref ref, const bvh_plane *planes, int np, cull_out *o)
{
	const bvh_tri4 *bl = &b->blocks[bvh_ref_first(ref)];
	for (uint32_t i = 0, n = bvh_ref_blocks(ref); i < n; i++, bl++)
		for (int j = 0; j < BVH_WIDTH; j++) {
			uint32_t id = bl->id[j];
			if ((j > 0 && id == bl->id[0]) || (id & BVH_ID_NO_SHADOW))
				continue; /* a repeated lane, or no shadow */
			if (!tri_outside(b->s, id, planes, np) && !cull_push(o, id))
				return false;
		}
	return true;
}

/* Stores into (*out)[0 ..) (growing it, *cap its capacity) the shadow-casting
 * triangles that may meet the convex region inside all planes; never drops one
 * that does. Returns their number, or (size_t)-1 when out of memory. */
size_t bvh_cull(const bvh *b, const bvh_plane *planes, int nplanes, uint32_t **out, size_t *cap)
{
	bvh_ref stack[BVH_STACK];
	int sp = 0;
	cull_out o = { out, cap, 0 };
	if (b->root == BVH_REF_EMPTY)
		return 0;
	stack[sp++] = b->root;
	while (sp > 0) {
		bvh_ref cur = stack[--sp];
		if (cur < 0) {
			if (!leaf_cull(b, cur, planes, nplanes, &o))
				return (size_t)-1;
			continue;
		}
		const bvh_node *nd = &b->nodes[cur];
		for (int i = BVH_WIDTH - 1; i >= 0; i--)
			if (nd->child[i] != BVH_REF_EMPTY && !slot_outside(nd, i, planes, nplanes, b->scale))
				stack[sp++] = nd->child[i];
	}
	return o.len;
}

/* Number of nodes, for --stats. */
size_t bvh_node_count(const bvh *b) { return b->nnodes; }

/* Bytes of memory the hierarchy holds, for --stats. */
size_t bvh_memory(const bvh *b)
{
	return sizeof *b + b->nnodes * sizeof *b->nodes + b->nwide * sizeof *b->wide + b->nblocks * sizeof *b->blocks;
}
