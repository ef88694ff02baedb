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

/* Two floats of a node's box row as two doubles (exactly). */
static inline __m128d row_pair(const float *row)
{
	return _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64((const __m128i *)row)));
}

/* The lanes of the pair (x, y, z) of box corners outside plane pl with offset
 * d, beyond rounding: point_outside on two points at once, bit for bit. */
static inline int pair_outside(const bvh_plane *pl, __m128d x, __m128d y, __m128d z, double d)
{
	const __m128d sign = _mm_set1_pd(-0.0);
	__m128d px = _mm_mul_pd(_mm_set1_pd(pl->n.x), x), py = _mm_mul_pd(_mm_set1_pd(pl->n.y), y);
	__m128d pz = _mm_mul_pd(_mm_set1_pd(pl->n.z), z);
	__m128d s = _mm_add_pd(_mm_add_pd(px, py), pz);
	__m128d mag = _mm_add_pd(_mm_add_pd(_mm_add_pd(_mm_andnot_pd(sign, px), _mm_andnot_pd(sign, py)),
					    _mm_andnot_pd(sign, pz)),
				 _mm_set1_pd(fabs(d)));
	__m128d out = _mm_cmpgt_pd(_mm_sub_pd(s, _mm_set1_pd(d)), _mm_mul_pd(_mm_set1_pd(8 * DBL_EPSILON), mag));
	return _mm_movemask_pd(out);
}

/* Bit i set when slot i of nd lies entirely outside one of the planes: its
 * corner least far along the plane's normal is outside (the boxes are scaled
 * by scale). Two slots at a time, in double as point_outside. */
static unsigned slots_outside(const bvh_node *nd, const bvh_plane *planes, int np, double scale)
{
	unsigned out = 0;
	for (int k = 0; k < np && out != (1u << BVH_WIDTH) - 1; k++) {
		const bvh_plane *pl = &planes[k];
		const float *cx = nd->b[pl->n.x >= 0 ? 0 : 3], *cy = nd->b[pl->n.y >= 0 ? 1 : 4];
		const float *cz = nd->b[pl->n.z >= 0 ? 2 : 5];
		double d = pl->d * scale;
		for (int h = 0; h < BVH_WIDTH; h += 2)
			out |= (unsigned)pair_outside(pl, row_pair(cx + h), row_pair(cy + h), row_pair(cz + h), d) << h;
	}
	return out;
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
			id = BVH_ID_TRI(id);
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
		unsigned away = slots_outside(nd, planes, nplanes, b->scale);
		for (int i = BVH_WIDTH - 1; i >= 0; i--)
			if (nd->child[i] != BVH_REF_EMPTY && !(away >> i & 1u))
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
