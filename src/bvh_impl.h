/* bvh_impl.h: the private layout of the hierarchy shared by its builder
 * (bvh_build.c) and its queries (bvh.c), and the 4-wide float operations both
 * use: SSE when the compiler offers it, plain C otherwise [bvh_, f4_]. */
#ifndef PENUMBRA_BVH_IMPL_H
#define PENUMBRA_BVH_IMPL_H

#include <stdint.h>
#include <string.h>

#include "bvh.h"

#if defined(__SSE2__) && !defined(BVH_SCALAR)
#include <emmintrin.h>
#endif

/* Triangles per leaf block, children per node. */
#define BVH_WIDTH 4
/* Children per wide node (the single-ray traversals' copy of the tree). */
#define BVH_WIDE 8
/* Largest leaf, in triangles (two blocks). */
#define BVH_LEAF_MAX 8
/* Deepest node level the builder may create; traversal stacks are sized from it. */
#define BVH_MAX_DEPTH 64
/* Entries of a traversal stack: three pushes per level and the root. */
#define BVH_STACK (3 * BVH_MAX_DEPTH + 4)
/* Entries of a wide traversal stack: seven pushes per level and the root. */
#define BVH_WIDE_STACK (7 * BVH_MAX_DEPTH + 8)
/* Most triangles a hierarchy holds (so that block numbers fit a leaf reference). */
#define BVH_MAX_TRIS ((1u << 30) - 2)
/* The hierarchy's float geometry is the scene's scaled by a power of two so
 * that the largest coordinate is just below 2^BVH_SCALE_EXP: products in the
 * triangle test neither overflow nor underflow for any scene. */
#define BVH_SCALE_EXP 32
/* 2^BVH_SCALE_EXP: the largest coordinate magnitude of the float geometry. */
#define BVH_SCALE_LIMIT 0x1p32
/* Flag in bvh_tri4.id: the triangle casts no shadow. */
#define BVH_ID_NO_SHADOW 0x80000000u
/* Flag in bvh_tri4.id: the triangle is not seen by closest-hit rays (no_image). */
#define BVH_ID_NO_IMAGE 0x40000000u
/* The triangle index of a bvh_tri4.id, without its flags. */
#define BVH_ID_TRI(id) ((id) & ~(BVH_ID_NO_SHADOW | BVH_ID_NO_IMAGE))

/* A child reference: >= 0 an inner node index; < 0 a leaf whose blocks are
 * described by ~ref: first block << 1 | (number of blocks - 1). */
typedef int32_t bvh_ref;
/* The reference of an empty child slot (and of an empty hierarchy's root). */
#define BVH_REF_EMPTY INT32_MIN

/* True when r refers to a leaf. */
static inline int bvh_ref_is_leaf(bvh_ref r) { return r < 0 && r != BVH_REF_EMPTY; }
/* First block of leaf r. */
static inline uint32_t bvh_ref_first(bvh_ref r) { return (uint32_t)~r >> 1; }
/* Number of blocks of leaf r. */
static inline uint32_t bvh_ref_blocks(bvh_ref r) { return ((uint32_t)~r & 1u) + 1; }
/* The reference of a leaf of nblocks (1 or 2) blocks from block first. */
static inline bvh_ref bvh_ref_leaf(uint32_t first, uint32_t nblocks)
{
	return (bvh_ref)~((first << 1) | (nblocks - 1));
}

/* A node with four child slots: bounds as b[axis][slot] (lo) and
 * b[3 + axis][slot] (hi); an empty slot has lo = +inf, hi = -inf. */
typedef struct bvh_node {
	_Alignas(16) float b[6][BVH_WIDTH];
	bvh_ref child[BVH_WIDTH];
	uint32_t pad[4];
} bvh_node;

/* A wide node: the four-wide tree with inner children opened into their
 * parents' slots, up to eight, for fewer levels per ray. Bounds as in
 * bvh_node: b[axis][slot] (lo) and b[3 + axis][slot] (hi), an empty slot
 * inverted. Children are wide node indices or the leaves of the four-wide
 * tree. Four cache lines. */
typedef struct bvh_wide {
	_Alignas(64) float b[6][BVH_WIDE];
	bvh_ref child[BVH_WIDE];
	uint32_t pad[BVH_WIDE];
} bvh_wide;

/* Bits of one scene vertex index in bvh_tri4.verts. */
#define BVH_VERT_BITS 21
/* Most scene vertices whose indices bvh_tri4.verts holds. */
#define BVH_VERT_MAX ((size_t)1 << BVH_VERT_BITS)

/* Four triangles of one leaf in lanes: v[vertex][axis][lane] in float, the
 * scene triangle of each lane in id (with BVH_ID_NO_SHADOW), and, when the
 * scene has at most BVH_VERT_MAX vertices (bvh.packed), its three vertex
 * indices packed in verts (BVH_VERT_BITS bits each, v[0] lowest), so that the
 * double-precision tests read the scene's vertices without its triangle
 * array; unused lanes repeat lane 0, so they report the same hits. Three
 * whole cache lines, so that a block test touches three lines, not four. */
typedef struct bvh_tri4 {
	_Alignas(64) float v[3][3][BVH_WIDTH];
	uint32_t id[BVH_WIDTH];
	uint64_t verts[BVH_WIDTH];
} bvh_tri4;

/* The hierarchy. Its float geometry is the scene's times scale (see BVH_SCALE_EXP). */
struct bvh {
	const scene *s;
	double scale;
	bool plain;  /* double-precision tests may use the scene's own coordinates */
	bool packed; /* blocks hold their triangles' vertex indices (bvh_tri4.verts) */
	bvh_node *nodes;
	size_t nnodes;
	bvh_wide *wide; /* the same tree in wide nodes, for single rays */
	size_t nwide;
	bvh_ref wide_root;
	bvh_tri4 *blocks;
	size_t nblocks;
	bvh_ref root;
	float root_lo[3], root_hi[3]; /* bounds of everything, for the root test */
	size_t ntris;                 /* triangles held */
	int depth;                    /* deepest node level */
};

#if defined(__SSE2__) && !defined(BVH_SCALAR)

/* Four floats. */
typedef __m128 f4;
/* Loads four aligned floats. */
static inline f4 f4_load(const float *p) { return _mm_load_ps(p); }
/* Stores four floats to aligned memory. */
static inline void f4_store(float *p, f4 a) { _mm_store_ps(p, a); }
/* Four copies of x. */
static inline f4 f4_set1(float x) { return _mm_set1_ps(x); }
/* Lane-wise a + b. */
static inline f4 f4_add(f4 a, f4 b) { return _mm_add_ps(a, b); }
/* Lane-wise a - b. */
static inline f4 f4_sub(f4 a, f4 b) { return _mm_sub_ps(a, b); }
/* Lane-wise a * b. */
static inline f4 f4_mul(f4 a, f4 b) { return _mm_mul_ps(a, b); }
/* Lane-wise minimum (b when either is NaN). */
static inline f4 f4_min(f4 a, f4 b) { return _mm_min_ps(a, b); }
/* Lane-wise maximum (b when either is NaN). */
static inline f4 f4_max(f4 a, f4 b) { return _mm_max_ps(a, b); }
/* Bit mask of the lanes where a <= b. */
static inline int f4_le(f4 a, f4 b) { return _mm_movemask_ps(_mm_cmple_ps(a, b)); }
/* Bit mask of the lanes where a < b. */
static inline int f4_lt(f4 a, f4 b) { return _mm_movemask_ps(_mm_cmplt_ps(a, b)); }
/* Bit mask of the lanes where a == b. */
static inline int f4_eq(f4 a, f4 b) { return _mm_movemask_ps(_mm_cmpeq_ps(a, b)); }
/* Bit mask of the lanes whose sign bit is set. */
static inline int f4_signs(f4 a) { return _mm_movemask_ps(a); }
/* a with its sign flipped in the lanes where s is negative. */
static inline f4 f4_xorsign(f4 a, f4 s)
{
	return _mm_xor_ps(a, _mm_and_ps(s, _mm_set1_ps(-0.0f)));
}
/* Lane-wise absolute value. */
static inline f4 f4_abs(f4 a) { return _mm_andnot_ps(_mm_set1_ps(-0.0f), a); }
/* Lane i of a. */
static inline float f4_lane(f4 a, int i)
{
	_Alignas(16) float t[4];
	_mm_store_ps(t, a);
	return t[i];
}

#else

/* Four floats. */
typedef struct f4 {
	float v[4];
} f4;
/* Loads four floats. */
static inline f4 f4_load(const float *p) { f4 r; memcpy(r.v, p, sizeof r.v); return r; }
/* Stores four floats. */
static inline void f4_store(float *p, f4 a) { memcpy(p, a.v, sizeof a.v); }
/* Four copies of x. */
static inline f4 f4_set1(float x) { f4 r = { { x, x, x, x } }; return r; }
/* Lane-wise a + b. */
static inline f4 f4_add(f4 a, f4 b)
{
	for (int i = 0; i < 4; i++)
		a.v[i] += b.v[i];
	return a;
}
/* Lane-wise a - b. */
static inline f4 f4_sub(f4 a, f4 b)
{
	for (int i = 0; i < 4; i++)
		a.v[i] -= b.v[i];
	return a;
}
/* Lane-wise a * b. */
static inline f4 f4_mul(f4 a, f4 b)
{
	for (int i = 0; i < 4; i++)
		a.v[i] *= b.v[i];
	return a;
}
/* Lane-wise minimum (b when either is NaN). */
static inline f4 f4_min(f4 a, f4 b)
{
	for (int i = 0; i < 4; i++)
		a.v[i] = a.v[i] < b.v[i] ? a.v[i] : b.v[i];
	return a;
}
/* Lane-wise maximum (b when either is NaN). */
static inline f4 f4_max(f4 a, f4 b)
{
	for (int i = 0; i < 4; i++)
		a.v[i] = a.v[i] > b.v[i] ? a.v[i] : b.v[i];
	return a;
}
/* Bit mask of the lanes where a <= b. */
static inline int f4_le(f4 a, f4 b)
{
	int m = 0;
	for (int i = 0; i < 4; i++)
		m |= (a.v[i] <= b.v[i]) << i;
	return m;
}
/* Bit mask of the lanes where a < b. */
static inline int f4_lt(f4 a, f4 b)
{
	int m = 0;
	for (int i = 0; i < 4; i++)
		m |= (a.v[i] < b.v[i]) << i;
	return m;
}
/* Bit mask of the lanes where a == b. */
static inline int f4_eq(f4 a, f4 b)
{
	int m = 0;
	for (int i = 0; i < 4; i++)
		m |= (a.v[i] == b.v[i]) << i;
	return m;
}
/* Bit mask of the lanes whose sign bit is set. */
static inline int f4_signs(f4 a)
{
	int m = 0;
	for (int i = 0; i < 4; i++)
		m |= (signbit(a.v[i]) != 0) << i;
	return m;
}
/* a with its sign flipped in the lanes where s is negative. */
static inline f4 f4_xorsign(f4 a, f4 s)
{
	for (int i = 0; i < 4; i++)
		if (signbit(s.v[i]))
			a.v[i] = -a.v[i];
	return a;
}
/* Lane-wise absolute value. */
static inline f4 f4_abs(f4 a)
{
	for (int i = 0; i < 4; i++)
		a.v[i] = fabsf(a.v[i]);
	return a;
}
/* Lane i of a. */
static inline float f4_lane(f4 a, int i) { return a.v[i]; }

#endif

/* Bit mask of the lanes whose id casts shadows. */
static inline int bvh_tri4_casters(const bvh_tri4 *t)
{
	int m = 0;
	for (int i = 0; i < BVH_WIDTH; i++)
		m |= ((t->id[i] & BVH_ID_NO_SHADOW) == 0) << i;
	return m;
}

/* Bit mask of the lanes whose id is seen by closest-hit rays. */
static inline int bvh_tri4_seen(const bvh_tri4 *t)
{
	int m = 0;
	for (int i = 0; i < BVH_WIDTH; i++)
		m |= ((t->id[i] & BVH_ID_NO_IMAGE) == 0) << i;
	return m;
}

#endif
