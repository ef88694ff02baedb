/* bvh.c: ray queries of the hierarchy: closest hit, any hit, and any hits of
 * rays sharing an origin in packets. Traversal runs in float on the scaled
 * copy of the geometry, four triangles at a time with the watertight
 * ray/triangle test of Woop, Benthin and Wald (2013); single rays go down the
 * eight-wide nodes (two four-wide box tests each), packets the four-wide. Hits
 * within rounding of either end of the ray's interval are decided again in
 * double on the scene's own triangle, and the t of a closest hit is always
 * computed so (the hit point lies on the triangle's plane). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bvh_impl.h"

/* Smallest magnitude of a direction component (the largest is in [0.5, 1))
 * before inversion. */
#define DIR_TINY 0x1p-60f
/* Relative widening of the far box distances, covering float rounding. */
#define BOX_SLACK (1.0f + 1.0f / (1 << 20))
/* Hits within this many times the magnitude of the coordinates involved
 * (origin and triangle) of either end of the ray's interval are decided in
 * double, and so are hits whose float t's error bound (t_error) exceeds it.
 * 2^-14: at 2^-18 the bound of a triangle much larger than its distance to
 * the origin (a floor seen by the camera) exceeds the band on every hit, and
 * each would be decided in double. */
#define REFINE_REL 0x1p-14f
/* Widening of the ray's interval in box tests, relative to the origin's
 * magnitude: covers the rounding of the origin to float (a triangle's true
 * crossing of the ray lies in its box, so boxes need no more; the triangle
 * tests widen by their own error band). */
#define BOX_BAND 0x1p-20f
/* Largest origin coordinate (scaled) the float traversal accepts. */
#define ORG_LIMIT 0x1p100

/* The planes of the triangles last decided in double for rays from one
 * origin: normal and n . (p0 - origin), so that another ray from there
 * needs only n . dir (shadow rays from a floor check the floor each time). */
typedef struct plane_cache {
	uint32_t tri[2];
	v3 n[2];
	double num[2];
	int next;
} plane_cache;

/* The origin of one or more rays, in the hierarchy's scaled float space. */
typedef struct ray_org {
	f4 o[3];
	float of[3];
	float omag;      /* largest coordinate magnitude */
	float box_band;  /* widening of the ray's interval in box tests: the origin's rounding */
	plane_cache *pc; /* planes of rays from this origin */
} ray_org;

/* A direction in scaled float space, scaled again by a power of two so that
 * its largest component is in [0.5, 1); internal t = user t * conv. */
typedef struct ray_dir {
	f4 inv[3], inv_far[3]; /* inv_far: widened by BOX_SLACK, for the far planes */
	int near[3], far[3];   /* rows of bvh_node.b holding each axis' near and far planes */
	int kx, ky, kz;      /* axes of the watertight test */
	f4 sx, sy, sz;       /* its shear constants */
	float tmin, tmax;    /* the user's interval, internal units */
	double conv;
	const bvh_ray *user;
} ray_dir;

/* Lane-wise a / b. */
static inline f4 f4_div(f4 a, f4 b)
{
#if defined(__SSE2__) && !defined(BVH_SCALAR)
	return _mm_div_ps(a, b);
#else
	for (int i = 0; i < 4; i++)
		a.v[i] /= b.v[i];
	return a;
#endif
}

/* Larger of two doubles (either when one is NaN). */
static inline double dmax(double a, double b) { return a > b ? a : b; }

/* Largest absolute component of a. */
static inline double abs_max(v3 a) { return dmax(fabs(a.x), dmax(fabs(a.y), fabs(a.z))); }

/* The power of two k with m * k in [0.5, 1), for finite m > 0, and 1 / k in *inv. */
static double pow2_unit(double m, double *inv)
{
	uint64_t u;
	memcpy(&u, &m, sizeof u);
	int ex = (int)(u >> 52 & 0x7ff);
	if (ex < 2 || ex > 2044) {
		int e;
		frexp(m, &e);
		*inv = ldexp(1.0, e);
		return ldexp(1.0, -e);
	}
	double k;
	uint64_t uk = (uint64_t)(2045 - ex) << 52, ui = (uint64_t)(ex + 1) << 52;
	memcpy(&k, &uk, sizeof k);
	memcpy(inv, &ui, sizeof *inv);
	return k;
}

/* The user's t converted to internal units as a float (clamped, NaN kept). */
static float t_internal(double t, double conv)
{
	double x = t * conv;
	if (x > FLT_MAX)
		return INFINITY;
	if (x < -FLT_MAX)
		return -INFINITY;
	return (float)x;
}

/* Prepares the origin org (with an empty plane cache pc); false when it is
 * beyond the traversal's range. */
static bool prep_origin(const bvh *b, v3 org, ray_org *ro, plane_cache *pc)
{
	pc->tri[0] = pc->tri[1] = UINT32_MAX;
	pc->next = 0;
	ro->pc = pc;
	v3 o = v3_scale(org, b->scale);
	double m = abs_max(o);
	if (!(m <= ORG_LIMIT))
		return false;
	ro->of[0] = (float)o.x, ro->of[1] = (float)o.y, ro->of[2] = (float)o.z;
	for (int k = 0; k < 3; k++)
		ro->o[k] = f4_set1(ro->of[k]);
	ro->omag = (float)m;
	ro->box_band = BOX_BAND * ro->omag;
	return true;
}

/* The float direction of dir (scaled, then brought to [0.5, 1) by a power of
 * two) into d, its conversion factor into *conv; false when no hit is
 * possible along it over (tmin, tmax). */
static bool dir_float(const bvh *b, v3 dir, double tmin, double tmax, float d[3], double *conv)
{
	v3 v = v3_scale(dir, b->scale);
	double m = abs_max(v);
	if (!(m > 0) || !(m <= DBL_MAX) || !(tmin < tmax))
		return false;
	double k = pow2_unit(m, conv);
	d[0] = (float)(v.x * k), d[1] = (float)(v.y * k), d[2] = (float)(v.z * k);
	return true;
}

/* Direction component dk kept away from zero (so that its inverse is finite). */
static inline float clamp_component(float dk)
{
	return fabsf(dk) < DIR_TINY ? copysignf(DIR_TINY, dk) : dk;
}

/* The inverse of direction component dk, kept finite. */
static inline float inv_component(float dk) { return 1.0f / clamp_component(dk); }

/* Sets up the box test part of rd for direction d. */
static void prep_boxes(ray_dir *rd, const float d[3])
{
	for (int k = 0; k < 3; k++) {
		float inv = inv_component(d[k]);
		int back = signbit(inv) != 0;
		rd->inv[k] = f4_set1(inv);
		rd->inv_far[k] = f4_set1(inv * BOX_SLACK);
		rd->near[k] = k + 3 * back;
		rd->far[k] = k + 3 - 3 * back;
	}
}

/* Sets up the watertight triangle test and the interval of rd for direction
 * d of ray r with conversion factor conv. */
static void prep_shear(ray_dir *rd, const float d[3], const bvh_ray *r, double conv)
{
	int kz = fabsf(d[0]) > fabsf(d[1]) ? (fabsf(d[0]) > fabsf(d[2]) ? 0 : 2) : (fabsf(d[1]) > fabsf(d[2]) ? 1 : 2);
	int kx = kz == 2 ? 0 : kz + 1, ky = kx == 2 ? 0 : kx + 1;
	if (d[kz] < 0) {
		int t = kx;
		kx = ky;
		ky = t;
	}
	float sz = 1.0f / d[kz];
	rd->kx = kx, rd->ky = ky, rd->kz = kz;
	rd->sx = f4_set1(d[kx] * sz);
	rd->sy = f4_set1(d[ky] * sz);
	rd->sz = f4_set1(sz);
	rd->conv = conv;
	rd->tmin = t_internal(r->tmin, conv);
	rd->tmax = t_internal(r->tmax, conv);
	rd->user = r;
}

/* Prepares r for single-ray traversal of b; false when no hit is possible. */
static bool prep_ray(const bvh *b, const bvh_ray *r, ray_org *ro, ray_dir *rd, plane_cache *pc)
{
	float d[3];
	double conv;
	if (!prep_origin(b, r->org, ro, pc) || !dir_float(b, r->dir, r->tmin, r->tmax, d, &conv))
		return false;
	prep_boxes(rd, d);
	prep_shear(rd, d, r, conv);
	return true;
}

/* Tests four boxes against the ray over [tmin, tmax], their planes in rows
 * b + row * stride (rows as in bvh_node.b); returns the mask of boxes hit and
 * their entry distances. */
static inline int boxes_hit(const float *b, int stride, const ray_org *ro, const ray_dir *rd, f4 tmin, f4 tmax,
			    f4 *tnear)
{
	f4 nx = f4_mul(f4_sub(f4_load(b + rd->near[0] * stride), ro->o[0]), rd->inv[0]);
	f4 ny = f4_mul(f4_sub(f4_load(b + rd->near[1] * stride), ro->o[1]), rd->inv[1]);
	f4 nz = f4_mul(f4_sub(f4_load(b + rd->near[2] * stride), ro->o[2]), rd->inv[2]);
	f4 fx = f4_mul(f4_sub(f4_load(b + rd->far[0] * stride), ro->o[0]), rd->inv_far[0]);
	f4 fy = f4_mul(f4_sub(f4_load(b + rd->far[1] * stride), ro->o[1]), rd->inv_far[1]);
	f4 fz = f4_mul(f4_sub(f4_load(b + rd->far[2] * stride), ro->o[2]), rd->inv_far[2]);
	f4 tn = f4_max(f4_max(nx, ny), f4_max(nz, tmin));
	f4 tf = f4_min(f4_min(fx, fy), f4_min(fz, tmax));
	*tnear = tn;
	return f4_le(tn, tf);
}

/* Tests the eight child boxes of wide node nd against the ray over [tmin,
 * tmax]; returns the mask of slots hit and their entry distances in tl. */
static inline int wide_hit(const bvh_wide *nd, const ray_org *ro, const ray_dir *rd, f4 tmin, f4 tmax, float tl[8])
{
	f4 t0, t1;
	int m = boxes_hit(nd->b[0], BVH_WIDE, ro, rd, tmin, tmax, &t0);
	m |= boxes_hit(nd->b[0] + 4, BVH_WIDE, ro, rd, tmin, tmax, &t1) << 4;
	f4_store(tl, t0);
	f4_store(tl + 4, t1);
	return m;
}

/* The sheared coordinates of vertex k of block bl relative to the ray origin. */
static inline void shear_vertex(const bvh_tri4 *bl, int k, const ray_org *ro, const ray_dir *rd, f4 *x, f4 *y,
				f4 *z)
{
	f4 vz = f4_sub(f4_load(bl->v[k][rd->kz]), ro->o[rd->kz]);
	*x = f4_sub(f4_sub(f4_load(bl->v[k][rd->kx]), ro->o[rd->kx]), f4_mul(rd->sx, vz));
	*y = f4_sub(f4_sub(f4_load(bl->v[k][rd->ky]), ro->o[rd->ky]), f4_mul(rd->sy, vz));
	*z = f4_mul(rd->sz, vz);
}

/* Recomputes in double the edge functions of the lanes where one is zero
 * in float (products of floats are exact in double, so the signs are right). */
static void edges_exact(int lanes, f4 ax, f4 ay, f4 bx, f4 by, f4 cx, f4 cy, f4 *u, f4 *v, f4 *w)
{
	_Alignas(16) float a[2][4], bb[2][4], c[2][4], uu[4], vv[4], ww[4];
	f4_store(a[0], ax), f4_store(a[1], ay);
	f4_store(bb[0], bx), f4_store(bb[1], by);
	f4_store(c[0], cx), f4_store(c[1], cy);
	f4_store(uu, *u), f4_store(vv, *v), f4_store(ww, *w);
	for (int i = 0; i < 4; i++) {
		if (!(lanes >> i & 1))
			continue;
		uu[i] = (float)((double)c[0][i] * bb[1][i] - (double)c[1][i] * bb[0][i]);
		vv[i] = (float)((double)a[0][i] * c[1][i] - (double)a[1][i] * c[0][i]);
		ww[i] = (float)((double)bb[0][i] * a[1][i] - (double)bb[1][i] * a[0][i]);
	}
	*u = f4_load(uu), *v = f4_load(vv), *w = f4_load(ww);
}

/* A bound of the float error of t * det (the watertight test's numerator),
 * per lane, from the magnitudes of the sheared vertices and edge functions
 * (the error analysis of Pharr, Jakob and Humphreys' watertight test, with the
 * origin's own rounding to float added): it grows without bound as the ray
 * grazes the triangle. */
static inline f4 t_error(f4 ax, f4 ay, f4 az, f4 bx, f4 by, f4 bz, f4 cx, f4 cy, f4 cz, f4 u, f4 v, f4 w,
			 float omag)
{
	const float eps = 0x1p-24f * 1.01f, g2 = 2 * eps, g3 = 3 * eps, g5 = 5 * eps;
	f4 mx = f4_max(f4_max(f4_abs(ax), f4_abs(bx)), f4_abs(cx));
	f4 my = f4_max(f4_max(f4_abs(ay), f4_abs(by)), f4_abs(cy));
	f4 mz = f4_max(f4_max(f4_abs(az), f4_abs(bz)), f4_abs(cz));
	f4 me = f4_max(f4_max(f4_abs(u), f4_abs(v)), f4_abs(w));
	f4 org = f4_set1(2 * eps * omag);
	/* with the sheared coordinates' errors dx = g5 (mx + mz) + org, dy =
	 * g5 (my + mz) + org, dz = g3 mz + org, the edge functions' error is
	 * de = 2 (g2 mx my + dy mx + dx my) = 2 ((g2 + 2 g5) mx my + (g5 mz +
	 * org) (mx + my)), and the bound 6 (g3 me mz + de mz + dz me) */
	f4 half_de = f4_add(f4_mul(f4_set1(g2 + 2 * g5), f4_mul(mx, my)),
			    f4_mul(f4_add(f4_mul(f4_set1(g5), mz), org), f4_add(mx, my)));
	f4 me_part = f4_mul(me, f4_add(f4_mul(f4_set1(2 * g3), mz), org));
	return f4_mul(f4_set1(2 * 3), f4_add(me_part, f4_mul(f4_mul(f4_set1(2), half_de), mz)));
}

/* The lanes whose edge functions u, v, w do not have opposite signs (a zero
 * may go either way). */
static inline int edges_inside(f4 u, f4 v, f4 w)
{
	f4 zero = f4_set1(0.0f);
	return 15 & ~(f4_lt(f4_min(f4_min(u, v), w), zero) & f4_lt(zero, f4_max(f4_max(u, v), w)));
}

/* The lanes, among those edges_inside keeps, where an edge function is zero:
 * the smallest or the largest of the three is then zero. A non-zero float
 * edge function has the sign of the exact one, so only these lanes can
 * change when recomputed exactly. */
static inline int edges_zero(f4 u, f4 v, f4 w)
{
	f4 zero = f4_set1(0.0f);
	return f4_eq(f4_min(f4_min(u, v), w), zero) | f4_eq(f4_max(f4_max(u, v), w), zero);
}

/* The largest coordinate magnitude of each lane's triangle in bl. */
static inline f4 block_mag(const bvh_tri4 *bl)
{
	const float *v = bl->v[0][0];
	f4 m0 = f4_max(f4_abs(f4_load(v)), f4_abs(f4_load(v + 4))), m1 = f4_abs(f4_load(v + 8));
	m0 = f4_max(m0, f4_max(f4_abs(f4_load(v + 12)), f4_abs(f4_load(v + 16))));
	m1 = f4_max(m1, f4_max(f4_abs(f4_load(v + 20)), f4_abs(f4_load(v + 24))));
	m0 = f4_max(m0, f4_abs(f4_load(v + 28)));
	m1 = f4_max(m1, f4_abs(f4_load(v + 32)));
	return f4_max(m0, m1);
}

/* The error bands of float hits on the lanes of bl: REFINE_REL times the
 * magnitude of the origin's and of each triangle's coordinates. */
static inline f4 block_band(const bvh_tri4 *bl, const ray_org *ro)
{
	return f4_mul(f4_max(block_mag(bl), f4_set1(ro->omag)), f4_set1(2 * REFINE_REL));
}

/* Watertight test of the four triangles of bl: returns the mask of lanes hit
 * with tmin - band < t < min(tmax + band, cap) (band: the lanes' error bands,
 * block_band, into *band when a lane may hit), and their t (internal units)
 * in *t. Lanes whose float t may be off by more than band (the ray grazes
 * the triangle) are kept whatever their t, and flagged in *graze for a
 * decision in double. */
static inline int block_hit(const bvh_tri4 *bl, const ray_org *ro, const ray_dir *rd, float cap, f4 *t, f4 *band,
			    int *graze)
{
	f4 ax, ay, az, bx, by, bz, cx, cy, cz;
	shear_vertex(bl, 0, ro, rd, &ax, &ay, &az);
	shear_vertex(bl, 1, ro, rd, &bx, &by, &bz);
	shear_vertex(bl, 2, ro, rd, &cx, &cy, &cz);
	f4 u = f4_sub(f4_mul(cx, by), f4_mul(cy, bx));
	f4 v = f4_sub(f4_mul(ax, cy), f4_mul(ay, cx));
	f4 w = f4_sub(f4_mul(bx, ay), f4_mul(by, ax));
	int mask = edges_inside(u, v, w);
	*graze = 0;
	if (!mask)
		return 0;
	int on_edge = mask & edges_zero(u, v, w);
	if (on_edge) {
		edges_exact(on_edge, ax, ay, bx, by, cx, cy, &u, &v, &w);
		mask = edges_inside(u, v, w);
		if (!mask)
			return 0;
	}
	f4 bd = *band = block_band(bl, ro);
	f4 lo = f4_sub(f4_set1(rd->tmin), bd), hi = f4_min(f4_add(f4_set1(rd->tmax), bd), f4_set1(cap));
	f4 det = f4_add(f4_add(u, v), w);
	f4 tt = f4_add(f4_add(f4_mul(u, az), f4_mul(v, bz)), f4_mul(w, cz));
	tt = f4_xorsign(tt, det);
	det = f4_abs(det);
	int grazing = f4_lt(f4_mul(det, bd), t_error(ax, ay, az, bx, by, bz, cx, cy, cz, u, v, w, ro->omag));
	mask &= (f4_lt(f4_mul(lo, det), tt) & f4_lt(tt, f4_mul(hi, det))) | grazing;
	if (mask)
		*t = f4_div(tt, det);
	*graze = grazing & mask;
	return mask;
}

/* The scene triangle of lane j of block bl. */
static inline uint32_t lane_tri(const bvh_tri4 *bl, int j) { return BVH_ID_TRI(bl->id[j]); }

/* The scene vertex indices of the triangle of lane j of block bl, into vi:
 * from the block when it holds them, else from the scene's triangle. */
static inline void lane_verts(const bvh *b, const bvh_tri4 *bl, int j, uint32_t vi[3])
{
	if (b->packed) {
		uint64_t p = bl->verts[j], m = BVH_VERT_MAX - 1;
		vi[0] = (uint32_t)(p & m);
		vi[1] = (uint32_t)(p >> BVH_VERT_BITS & m);
		vi[2] = (uint32_t)(p >> 2 * BVH_VERT_BITS);
	} else {
		const scene_tri *st = &b->s->tris[lane_tri(bl, j)];
		vi[0] = st->v[0], vi[1] = st->v[1], vi[2] = st->v[2];
	}
}

/* Starts loading the scene data that the double-precision tests of lane j of
 * block bl read: its vertices (or its triangle when the block lacks them). */
static inline void lane_prefetch(const bvh *b, const bvh_tri4 *bl, int j)
{
	if (b->packed) {
		uint32_t vi[3];
		lane_verts(b, bl, j, vi);
		for (int k = 0; k < 3; k++)
			__builtin_prefetch(&b->s->pos[vi[k]]);
	} else {
		__builtin_prefetch(&b->s->tris[lane_tri(bl, j)]);
	}
}

/* Scene vertex vi, scaled like the hierarchy when the scene's magnitude
 * needs it (scaling by a power of two changes neither t nor the barycentrics). */
static inline v3 scene_vertex(const bvh *b, uint32_t vi)
{
	v3 p = b->s->pos[vi];
	return b->plain ? p : v3_scale(p, b->scale);
}

/* Ray origin or direction, scaled like scene_vertex. */
static v3 ray_vector(const bvh *b, v3 a) { return b->plain ? a : v3_scale(a, b->scale); }

/* The ray parameter (user units) where r meets the plane of the triangle of
 * lane j of bl, for a ray from the origin of pc, through the cache. */
static double plane_t_cached(const bvh *b, plane_cache *pc, const bvh_tri4 *bl, int j, const bvh_ray *r)
{
	uint32_t tri = lane_tri(bl, j);
	int k = pc->tri[0] == tri ? 0 : pc->tri[1] == tri ? 1 : -1;
	if (k < 0) {
		uint32_t vi[3];
		lane_verts(b, bl, j, vi);
		k = pc->next;
		pc->next ^= 1;
		v3 p0 = scene_vertex(b, vi[0]);
		pc->n[k] = v3_cross(v3_sub(scene_vertex(b, vi[1]), p0), v3_sub(scene_vertex(b, vi[2]), p0));
		pc->num[k] = v3_dot(pc->n[k], v3_sub(p0, ray_vector(b, r->org)));
		pc->tri[k] = tri;
	}
	return pc->num[k] / v3_dot(pc->n[k], ray_vector(b, r->dir));
}

/* Whether a float hit at internal *t (within band of the user's interval) on
 * lane j of bl lies inside that open interval, deciding in double when t is
 * within band of an end or the ray grazes the triangle; *t becomes the
 * double t (internal units) when it was computed. */
static bool hit_inside(const bvh *b, const ray_org *ro, const ray_dir *rd, const bvh_tri4 *bl, int j, bool graze,
		       float band, float *t)
{
	if (!graze && *t > rd->tmin + band && *t < rd->tmax - band)
		return true;
	double td = plane_t_cached(b, ro->pc, bl, j, rd->user);
	if (!(td > rd->user->tmin && td < rd->user->tmax))
		return false;
	*t = t_internal(td, rd->conv);
	return true;
}

/* Index of the lowest set bit of a non-zero mask. */
static inline int mask_first(int m) { return __builtin_ctz((unsigned)m); }

/* Bit mask of the lanes of t that cast shadows. */
static inline int casters(const bvh_tri4 *t)
{
#if defined(__SSE2__) && !defined(BVH_SCALAR)
	return ~_mm_movemask_ps(_mm_castsi128_ps(_mm_load_si128((const __m128i *)t->id))) & 15;
#else
	return bvh_tri4_casters(t);
#endif
}

/* Bit mask of the lanes of t that closest-hit rays see (not no_image). */
static inline int seen(const bvh_tri4 *t)
{
#if defined(__SSE2__) && !defined(BVH_SCALAR)
	__m128i id = _mm_load_si128((const __m128i *)t->id);
	return ~_mm_movemask_ps(_mm_castsi128_ps(_mm_slli_epi32(id, 1))) & 15;
#else
	return bvh_tri4_seen(t);
#endif
}

/* Any-hit test of the blocks of leaf ref. */
static bool leaf_occluded(const bvh *b, bvh_ref ref, const ray_org *ro, const ray_dir *rd, uint32_t *tri)
{
	const bvh_tri4 *bl = &b->blocks[bvh_ref_first(ref)];
	for (uint32_t i = 0, n = bvh_ref_blocks(ref); i < n; i++, bl++) {
		f4 t, band;
		int graze, m = block_hit(bl, ro, rd, INFINITY, &t, &band, &graze);
		for (m &= casters(bl); m; m &= m - 1) {
			int j = mask_first(m);
			float tj = f4_lane(t, j);
			if (hit_inside(b, ro, rd, bl, j, graze >> j & 1, f4_lane(band, j), &tj)) {
				*tri = lane_tri(bl, j);
				return true;
			}
		}
	}
	return false;
}

/* Any-hit traversal of a prepared ray; *tri receives the triangle found. */
static bool occluded_prep(const bvh *b, const ray_org *ro, const ray_dir *rd, uint32_t *tri)
{
	bvh_ref stack[BVH_WIDE_STACK];
	int sp = 0;
	bvh_ref cur = b->wide_root;
	f4 tmin = f4_set1(rd->tmin - ro->box_band), tmax = f4_set1(rd->tmax + ro->box_band);
	for (;;) {
		if (cur >= 0) {
			const bvh_wide *nd = &b->wide[cur];
			_Alignas(16) float tn[BVH_WIDE];
			int m = wide_hit(nd, ro, rd, tmin, tmax, tn);
			if (m) {
				cur = nd->child[mask_first(m)];
				for (m &= m - 1; m; m &= m - 1)
					stack[sp++] = nd->child[mask_first(m)];
				continue;
			}
		} else if (leaf_occluded(b, cur, ro, rd, tri)) {
			return true;
		}
		if (sp == 0)
			return false;
		cur = stack[--sp];
	}
}

/* True when any shadow-casting triangle (not SCENE_TRI_NO_SHADOW) meets r
 * with r->tmin < t < r->tmax. */
bool bvh_occluded(const bvh *b, const bvh_ray *r)
{
	uint32_t tri;
	return bvh_occluded_by(b, r, &tri);
}

bool bvh_occluded_by(const bvh *b, const bvh_ray *r, uint32_t *tri)
{
	ray_org ro;
	ray_dir rd;
	plane_cache pc;
	if (b->root == BVH_REF_EMPTY || !prep_ray(b, r, &ro, &rd, &pc))
		return false;
	return occluded_prep(b, &ro, &rd, tri);
}

/* Rays per packet: PACKET_GROUPS groups of four lanes. */
#define PACKET_GROUPS 4
#define PACKET (4 * PACKET_GROUPS)
/* Largest ratio between the longest and a shortest direction of one packet
 * (shorter ones are traced alone). */
#define PACKET_SPREAD 0x1p20

/* Up to PACKET rays with one origin, one per lane, for packet traversal:
 * node tests run on all lanes together, leaf tests one lane at a time. All
 * lanes share one power-of-two scaling of their directions, so t means the
 * same along each (and the frustum stays tight). */
typedef struct packet {
	const ray_org *ro;
	f4 inv[PACKET_GROUPS][3], inv_far[PACKET_GROUPS][3]; /* inv_far: widened by BOX_SLACK */
	f4 tmin[PACKET_GROUPS], tmax[PACKET_GROUPS]; /* widened by the box band */
	int near[3], far[3]; /* rows of the near and far planes when all lanes agree, else -1 */
	f4 rlo[3], rhi[3];   /* the frustum: inverses of the extreme direction components */
	f4 fmin, fmax;       /* and the range of the lanes' intervals */
	bool frustum;        /* whether to use it (it holds for t >= 0 only) */
	int alive;           /* lanes not yet decided */
	int ready;           /* lanes whose one[] is set up */
	_Alignas(16) float d[3][PACKET]; /* directions, axis by axis */
	double conv;
	v3 org;
	double utmin;
	const v3 *dirs;
	const double *tmax_user;
	bvh_ray user[PACKET];
	ray_dir one[PACKET];
} packet;

/* Scaled directions of the n rays into v, their magnitudes into m (0 for a
 * ray that cannot hit anything); returns the largest magnitude. */
static double packet_magnitudes(const bvh *b, double tmin, const v3 *dirs, const double *tmax, int n, v3 *v,
				double *m)
{
	double mmax = 0;
	for (int i = 0; i < n; i++) {
		v[i] = v3_scale(dirs[i], b->scale);
		m[i] = abs_max(v[i]);
		if (m[i] > 0 && m[i] <= DBL_MAX && tmin < tmax[i])
			mmax = dmax(mmax, m[i]);
		else
			m[i] = 0;
	}
	return mmax;
}

/* Sets the lanes' inverse directions and intervals from pk->d (dead lanes
 * already hold a live lane's direction). */
static void packet_lanes(packet *pk, const float *lo, const float *hi)
{
	for (int g = 0; g < PACKET_GROUPS; g++) {
		for (int a = 0; a < 3; a++) {
			pk->inv[g][a] = f4_div(f4_set1(1.0f), f4_load(&pk->d[a][4 * g]));
			pk->inv_far[g][a] = f4_mul(pk->inv[g][a], f4_set1(BOX_SLACK));
		}
		pk->tmin[g] = f4_load(&lo[4 * g]);
		pk->tmax[g] = f4_load(&hi[4 * g]);
	}
}

/* Sets the packet's frustum: per axis the range [a, z] of the lanes'
 * direction components (by its inverses), whether they all go one way, and
 * the range of t. */
static void packet_frustum(packet *pk, float fmin, float fmax)
{
	for (int k = 0; k < 3; k++) {
		f4 lo = f4_load(pk->d[k]), hi = lo;
		for (int g = 1; g < PACKET_GROUPS; g++) {
			f4 x = f4_load(&pk->d[k][4 * g]);
			lo = f4_min(lo, x), hi = f4_max(hi, x);
		}
		_Alignas(16) float l4[4], h4[4];
		f4_store(l4, lo), f4_store(h4, hi);
		float a = l4[0], z = h4[0];
		for (int i = 1; i < 4; i++)
			a = l4[i] < a ? l4[i] : a, z = h4[i] > z ? h4[i] : z;
		pk->rlo[k] = f4_set1(1.0f / a);
		pk->rhi[k] = f4_set1(1.0f / z);
		pk->near[k] = a > 0 ? k : z < 0 ? 3 + k : -1;
		pk->far[k] = a > 0 ? 3 + k : z < 0 ? k : -1;
	}
	pk->fmin = f4_set1(fmin);
	pk->fmax = f4_set1(fmax);
	pk->frustum = pk->utmin >= 0;
}

/* Sets up packet pk from the n (<= PACKET) rays from origin org (prepared
 * as ro). Rays that cannot hit anything start decided (no hit); rays much
 * shorter than the others are left out: returns their mask, for the caller
 * to trace alone. */
static int packet_init(const bvh *b, const ray_org *ro, v3 org, double tmin, const v3 *dirs,
		       const double *tmax, int n, packet *pk)
{
	_Alignas(16) float lo[PACKET], hi[PACKET];
	v3 v[PACKET];
	double m[PACKET], k = 1;
	double mmax = packet_magnitudes(b, tmin, dirs, tmax, n, v, m);
	pk->ro = ro, pk->org = org, pk->utmin = tmin, pk->dirs = dirs, pk->tmax_user = tmax;
	pk->alive = pk->ready = 0;
	pk->conv = 1;
	if (mmax > 0)
		k = pow2_unit(mmax, &pk->conv);
	float flo = t_internal(tmin, pk->conv) - ro->box_band, fhi = -INFINITY;
	int lone = 0;
	for (int i = 0; i < n; i++) {
		if (m[i] > 0 && m[i] * PACKET_SPREAD < mmax) {
			lone |= 1 << i;
		} else if (m[i] > 0) {
			pk->alive |= 1 << i;
			pk->d[0][i] = clamp_component((float)(v[i].x * k));
			pk->d[1][i] = clamp_component((float)(v[i].y * k));
			pk->d[2][i] = clamp_component((float)(v[i].z * k));
			lo[i] = flo;
			hi[i] = t_internal(tmax[i], pk->conv) + ro->box_band;
			fhi = hi[i] > fhi ? hi[i] : fhi;
		}
	}
	int live = pk->alive ? mask_first(pk->alive) : 0;
	for (int i = 0; i < PACKET; i++)
		if (!(pk->alive >> i & 1)) {
			for (int a = 0; a < 3; a++)
				pk->d[a][i] = pk->alive ? pk->d[a][live] : 1.0f;
			lo[i] = INFINITY, hi[i] = -INFINITY;
		}
	packet_lanes(pk, lo, hi);
	packet_frustum(pk, flo, fhi);
	return lone;
}

/* The child slots of nd that some ray of the packet's frustum may hit: with
 * L, H the slab of axis k relative to the origin and a <= d_k <= z the
 * frustum's direction range, o + t d (t >= 0) meets the slab for some d when
 * t z >= L and t a <= H; these bound t below or above by the signs of a, z.
 * Boxes reachable only at t < 0 may be dropped: so without the frustum when
 * the rays' interval starts below 0. */
static inline int frustum_slots(const bvh_node *nd, const packet *pk, f4 *tnear)
{
	f4 tn = pk->fmin, tf = pk->fmax;
	*tnear = tn;
	if (!pk->frustum)
		return 15;
	for (int k = 0; k < 3; k++) {
		f4 l = f4_sub(f4_load(nd->b[k]), pk->ro->o[k]);
		f4 h = f4_sub(f4_load(nd->b[3 + k]), pk->ro->o[k]);
		f4 tl = f4_mul(l, pk->rhi[k]), th = f4_mul(h, pk->rlo[k]);
		if (pk->near[k] == k)
			tn = f4_max(tn, tl), tf = f4_min(tf, f4_mul(th, f4_set1(BOX_SLACK)));
		else if (pk->near[k] > 0)
			tn = f4_max(tn, th), tf = f4_min(tf, f4_mul(tl, f4_set1(BOX_SLACK)));
		else
			tn = f4_max(tn, f4_max(tl, th));
	}
	*tnear = tn;
	return f4_le(tn, tf);
}

/* The lanes of group g that hit a box whose near and far planes along each
 * axis, relative to the origin, are n and f (all lanes going the same way). */
static inline int box_lanes_same(const packet *pk, int g, const f4 n[3], const f4 f[3])
{
	f4 tn = f4_max(f4_max(f4_mul(n[0], pk->inv[g][0]), f4_mul(n[1], pk->inv[g][1])),
		       f4_max(f4_mul(n[2], pk->inv[g][2]), pk->tmin[g]));
	f4 tf = f4_min(f4_min(f4_mul(f[0], pk->inv_far[g][0]), f4_mul(f[1], pk->inv_far[g][1])),
		       f4_min(f4_mul(f[2], pk->inv_far[g][2]), pk->tmax[g]));
	return f4_le(tn, tf);
}

/* The lanes of group g that hit a box whose planes relative to the origin
 * are lo and hi, for lanes of any direction signs. */
static inline int box_lanes_any(const packet *pk, int g, const f4 lo[3], const f4 hi[3])
{
	f4 tn = pk->tmin[g], tf = f4_set1(INFINITY);
	for (int k = 0; k < 3; k++) {
		f4 a = f4_mul(lo[k], pk->inv[g][k]), z = f4_mul(hi[k], pk->inv[g][k]);
		tn = f4_max(tn, f4_min(a, z));
		tf = f4_min(tf, f4_max(a, z));
	}
	return f4_le(tn, f4_min(f4_mul(tf, f4_set1(BOX_SLACK)), pk->tmax[g]));
}

/* The lanes of mask m that hit child slot c, whose planes relative to the
 * origin are rel[row][slot]: rows pk->near[k], pk->far[k] when the lanes
 * all go one way along every axis (same), else lo = rows 0..2, hi = 3..5. */
static inline int slot_lanes(const packet *pk, const float rel[6][4], int c, int m, bool same)
{
	f4 a[3], z[3];
	int hit = 0;
	for (int k = 0; k < 3; k++) {
		a[k] = f4_set1(rel[same ? pk->near[k] : k][c]);
		z[k] = f4_set1(rel[same ? pk->far[k] : 3 + k][c]);
	}
	for (int g = 0; g < PACKET_GROUPS; g++)
		if (m >> (4 * g) & 15)
			hit |= (same ? box_lanes_same(pk, g, a, z) : box_lanes_any(pk, g, a, z)) << (4 * g);
	return hit & m;
}

/* Sets up lane i's single-ray triangle test, once. */
static inline void lane_ready(packet *pk, int i)
{
	if (pk->ready >> i & 1)
		return;
	float d[3] = { pk->d[0][i], pk->d[1][i], pk->d[2][i] };
	pk->user[i] = (bvh_ray){ pk->org, pk->dirs[i], pk->utmin, pk->tmax_user[i] };
	prep_shear(&pk->one[i], d, &pk->user[i], pk->conv);
	pk->ready |= 1 << i;
}

/* Decides the lanes of mask m of the packet at leaf ref, one ray at a time. */
static void leaf_packet(const bvh *b, bvh_ref ref, packet *pk, int m, uint8_t *hit)
{
	uint32_t tri;
	for (; m; m &= m - 1) {
		int i = mask_first(m);
		lane_ready(pk, i);
		if (leaf_occluded(b, ref, pk->ro, &pk->one[i], &tri)) {
			hit[i] = 1;
			pk->alive &= ~(1 << i);
		}
	}
}

/* Stores the planes of nd relative to the packet's origin into rel; returns
 * whether the lanes all go one way along every axis. */
static inline bool node_rel(const bvh_node *nd, const packet *pk, float rel[6][4])
{
	const f4 *o = pk->ro->o;
	f4_store(rel[0], f4_sub(f4_load(nd->b[0]), o[0]));
	f4_store(rel[1], f4_sub(f4_load(nd->b[1]), o[1]));
	f4_store(rel[2], f4_sub(f4_load(nd->b[2]), o[2]));
	f4_store(rel[3], f4_sub(f4_load(nd->b[3]), o[0]));
	f4_store(rel[4], f4_sub(f4_load(nd->b[4]), o[1]));
	f4_store(rel[5], f4_sub(f4_load(nd->b[5]), o[2]));
	return pk->near[0] >= 0 && pk->near[1] >= 0 && pk->near[2] >= 0;
}

/* Pushes onto the stack the children of nd that lanes of m hit (the
 * frustum test first rules out children no lane may hit), returning the
 * first in *cur and its lanes; 0 when none is hit. */
static int node_packet(const bvh_node *nd, const packet *pk, int m, bvh_ref *cur, bvh_ref *stack, int *masks,
		       int *sp)
{
	f4 tn;
	int f = frustum_slots(nd, pk, &tn), first = 0;
	if (!f)
		return 0;
	_Alignas(16) float rel[6][4];
	bool same = node_rel(nd, pk, rel);
	for (; f; f &= f - 1) {
		int c = mask_first(f);
		if (nd->child[c] == BVH_REF_EMPTY)
			continue; /* its inverted box passes the tests of lanes going both ways */
		int mc = slot_lanes(pk, rel, c, m, same);
		if (!mc)
			continue;
		if (first) {
			stack[*sp] = nd->child[c];
			masks[(*sp)++] = mc;
		} else {
			first = mc;
			*cur = nd->child[c];
		}
	}
	return first;
}

/* Any-hit traversal of a packet; sets hit[i] for its blocked lanes. */
static void occluded_packet(const bvh *b, packet *pk, uint8_t *hit)
{
	bvh_ref stack[BVH_STACK];
	int masks[BVH_STACK];
	int sp = 0;
	bvh_ref cur = b->root;
	int m = pk->alive;
	for (;;) {
		m &= pk->alive;
		if (m && cur >= 0) {
			m = node_packet(&b->nodes[cur], pk, m, &cur, stack, masks, &sp);
			if (m)
				continue;
		} else if (m) {
			leaf_packet(b, cur, pk, m, hit);
		}
		if (sp == 0 || !pk->alive)
			return;
		cur = stack[--sp];
		m = masks[sp];
	}
}

/* Any-hit tests of n rays org + t*dirs[i], tmin < t < tmax[i], sharing one
 * origin, in packets; sets hit[i] to 1 when ray i is blocked, else 0.
 * Returns the number blocked. */
int bvh_occluded_shared(const bvh *b, v3 org, double tmin, const v3 *dirs, const double *tmax,
			int n, uint8_t *hit)
{
	ray_org ro;
	plane_cache pc;
	int count = 0;
	if (n <= 0)
		return 0;
	memset(hit, 0, (size_t)n);
	if (b->root == BVH_REF_EMPTY || !prep_origin(b, org, &ro, &pc))
		return 0;
	for (int i = 0; i < n; i += PACKET) {
		packet pk;
		int lone = packet_init(b, &ro, org, tmin, dirs + i, tmax + i, n - i < PACKET ? n - i : PACKET, &pk);
		for (; lone; lone &= lone - 1) {
			int k = i + mask_first(lone);
			bvh_ray r = { org, dirs[k], tmin, tmax[k] };
			hit[k] = bvh_occluded(b, &r);
		}
		occluded_packet(b, &pk, hit + i);
	}
	for (int i = 0; i < n; i++)
		count += hit[i];
	return count;
}

/* The closest hit so far of a traversal: its float t, block and lane (bl
 * NULL while there is none). */
typedef struct closest {
	float t;
	int lane;
	const bvh_tri4 *bl;
} closest;

/* Closest-hit test of the blocks of leaf ref, improving *c. */
static void leaf_closest(const bvh *b, bvh_ref ref, const ray_org *ro, const ray_dir *rd, closest *c)
{
	const bvh_tri4 *bl = &b->blocks[bvh_ref_first(ref)];
	for (uint32_t i = 0, n = bvh_ref_blocks(ref); i < n; i++, bl++) {
		f4 t, band;
		int graze, m = block_hit(bl, ro, rd, c->t, &t, &band, &graze);
		for (m &= seen(bl); m; m &= m - 1) {
			int j = mask_first(m);
			float tj = f4_lane(t, j);
			bool g = graze >> j & 1;
			if ((g || tj < c->t) && hit_inside(b, ro, rd, bl, j, g, f4_lane(band, j), &tj) && tj < c->t) {
				c->t = tj, c->bl = bl, c->lane = j;
				lane_prefetch(b, bl, j); /* hit_finish reads it: start the likely cache misses now */
			}
		}
	}
}

/* A sort key of entry distance t and child slot j: ordered as (t, j), so
 * that children at equal distances keep their slot order. t is never NaN. */
static inline uint64_t child_key(float t, int j)
{
	uint32_t u;
	t += 0.0f; /* -0 as +0: they compare equal */
	memcpy(&u, &t, sizeof u);
	u ^= (uint32_t)((int32_t)u >> 31) >> 1 | 0x80000000u; /* float order as unsigned order */
	return (uint64_t)u << 32 | (uint32_t)j;
}

/* Orders keys a and b (a becomes the smaller), without branches. */
static inline void key_order(uint64_t *a, uint64_t *b)
{
	uint64_t x = *a, y = *b;
	*a = x < y ? x : y;
	*b = x < y ? y : x;
}

/* Sorts the keys k[0 .. 3] by a sorting network. */
static inline void keys_sort4(uint64_t k[4])
{
	key_order(&k[0], &k[1]), key_order(&k[2], &k[3]);
	key_order(&k[0], &k[2]), key_order(&k[1], &k[3]);
	key_order(&k[1], &k[2]);
}

/* Sorts the keys k[0 .. 7] by a sorting network (19 comparators). */
static inline void keys_sort8(uint64_t k[8])
{
	key_order(&k[0], &k[2]), key_order(&k[1], &k[3]), key_order(&k[4], &k[6]), key_order(&k[5], &k[7]);
	key_order(&k[0], &k[4]), key_order(&k[1], &k[5]), key_order(&k[2], &k[6]), key_order(&k[3], &k[7]);
	key_order(&k[0], &k[1]), key_order(&k[2], &k[3]), key_order(&k[4], &k[5]), key_order(&k[6], &k[7]);
	key_order(&k[2], &k[4]), key_order(&k[3], &k[5]);
	key_order(&k[1], &k[4]), key_order(&k[3], &k[6]);
	key_order(&k[1], &k[2]), key_order(&k[3], &k[4]), key_order(&k[5], &k[6]);
}

/* Pushes the children of mask m (two or more) of wide node nd, farthest
 * first, with their entry distances tl; returns the nearest. Children at
 * equal distances go in slot order. */
static bvh_ref children_order(const bvh_wide *nd, int m, const float *tl, bvh_ref *stack, float *stack_t, int *sp)
{
	int rest = m & (m - 1);
	if (!(rest & (rest - 1))) { /* two children: the common case, without a sort */
		int j0 = mask_first(m), j1 = mask_first(rest);
		bool swap = tl[j1] < tl[j0];
		int near = swap ? j1 : j0, far = swap ? j0 : j1;
		stack[*sp] = nd->child[far];
		stack_t[(*sp)++] = tl[far];
		return nd->child[near];
	}
	uint64_t k[BVH_WIDE] = { UINT64_MAX, UINT64_MAX, UINT64_MAX, UINT64_MAX,
				 UINT64_MAX, UINT64_MAX, UINT64_MAX, UINT64_MAX };
	int n = 0;
	for (; m; m &= m - 1, n++) {
		int j = mask_first(m);
		k[n] = child_key(tl[j], j);
	}
	if (n <= 4)
		keys_sort4(k);
	else
		keys_sort8(k);
	for (int i = n - 1; i > 0; i--) {
		int j = (int)(k[i] & 7);
		stack[*sp] = nd->child[j];
		stack_t[(*sp)++] = tl[j];
	}
	return nd->child[k[0] & 7];
}

/* Closest-hit traversal of a prepared ray; false when nothing is hit. */
static bool closest_prep(const bvh *b, const ray_org *ro, const ray_dir *rd, closest *c)
{
	bvh_ref stack[BVH_WIDE_STACK];
	float stack_t[BVH_WIDE_STACK];
	int sp = 0;
	bvh_ref cur = b->wide_root;
	f4 tmin = f4_set1(rd->tmin - ro->box_band);
	float tbox = rd->tmax + ro->box_band;
	f4 tfar = f4_set1(tbox); /* the box tests' far end: tbox, or the closest hit */
	*c = (closest){ INFINITY, 0, NULL };
	for (;;) {
		if (cur >= 0) {
			const bvh_wide *nd = &b->wide[cur];
			_Alignas(16) float tn[BVH_WIDE];
			int m = wide_hit(nd, ro, rd, tmin, tfar, tn);
			if (m & (m - 1)) {
				cur = children_order(nd, m, tn, stack, stack_t, &sp);
				continue;
			}
			if (m) {
				cur = nd->child[mask_first(m)];
				continue;
			}
		} else {
			leaf_closest(b, cur, ro, rd, c);
			tfar = f4_set1(c->t < tbox ? c->t : tbox);
		}
		while (sp > 0 && stack_t[sp - 1] > c->t)
			sp--;
		if (sp == 0)
			return c->bl != NULL;
		cur = stack[--sp];
	}
}

/* x clamped into [lo, hi] (finite bounds; NaN gives lo). */
static inline double clampd(double x, double lo, double hi) { return x > lo ? (x < hi ? x : hi) : lo; }

/* The hit of ray r on the scene triangle of closest hit c, in double: the
 * ray parameter of the triangle's plane (when that is not finite, the float
 * traversal's c->t / conv), and the point's barycentrics (of v[1], v[2])
 * clamped into the triangle. The vertices are read once (they are the
 * traversal's last cache misses). */
static void hit_finish(const bvh *b, const closest *c, const bvh_ray *r, double conv, bvh_hit *hit)
{
	uint32_t vi[3], tri = lane_tri(c->bl, c->lane);
	float tfloat = c->t;
	lane_verts(b, c->bl, c->lane, vi);
	v3 p0 = scene_vertex(b, vi[0]);
	v3 e1 = v3_sub(scene_vertex(b, vi[1]), p0), e2 = v3_sub(scene_vertex(b, vi[2]), p0);
	v3 n = v3_cross(e1, e2), o = ray_vector(b, r->org), d = ray_vector(b, r->dir);
	v3 q = v3_sub(p0, o);
	double num = v3_dot(n, q), den = v3_dot(n, d), t = num / den, nn = v3_dot(n, n);
	double uu, vv;
	if (isfinite(t) && den != 0) {
		/* the point q' = t d - q relative to p0, with t = num / den, over
		 * a common denominator: three divisions at once, not one after another */
		v3 ne2 = v3_cross(e2, n), n1 = v3_cross(n, e1);
		double dd = den * nn;
		uu = (num * v3_dot(d, ne2) - den * v3_dot(q, ne2)) / dd;
		vv = (num * v3_dot(d, n1) - den * v3_dot(q, n1)) / dd;
	} else {
		t = isfinite(t) ? t : tfloat / conv;
		v3 w = v3_sub(v3_scale(d, t), q);
		uu = nn > 0 ? v3_dot(v3_cross(w, e2), n) / nn : 0;
		vv = nn > 0 ? v3_dot(v3_cross(e1, w), n) / nn : 0;
	}
	uu = clampd(uu, 0, 1);
	hit->tri = tri;
	hit->t = t;
	hit->u = uu, hit->v = clampd(vv, 0, 1 - uu);
}

/* Closest hit along r among all triangles with r->tmin < t < r->tmax; false
 * when nothing is hit. t is computed in double on the triangle's plane. */
bool bvh_closest(const bvh *b, const bvh_ray *r, bvh_hit *hit)
{
	ray_org ro;
	ray_dir rd;
	plane_cache pc;
	closest c;
	if (b->root == BVH_REF_EMPTY || !prep_ray(b, r, &ro, &rd, &pc) || !closest_prep(b, &ro, &rd, &c))
		return false;
	hit_finish(b, &c, r, rd.conv, hit);
	return true;
}

/* The closest hits so far of a packet's lanes, and each lane's far end for
 * box tests: the smaller of its closest t and its widened tmax. */
typedef struct packet_hits {
	closest c[PACKET];
	_Alignas(16) float limit[PACKET];
} packet_hits;

/* Starts the lanes with no hit and their far ends from the packet. */
static void packet_hits_init(const packet *pk, packet_hits *ph)
{
	for (int i = 0; i < PACKET; i++)
		ph->c[i] = (closest){ INFINITY, 0, NULL };
	for (int g = 0; g < PACKET_GROUPS; g++)
		f4_store(&ph->limit[4 * g], pk->tmax[g]);
}

/* Lowers the far ends of the lanes of mask m to their closest hits, and the
 * frustum's far end to the largest far end of the live lanes. */
static void packet_limits(packet *pk, packet_hits *ph, int m)
{
	for (; m; m &= m - 1) {
		int i = mask_first(m);
		ph->limit[i] = ph->c[i].t < ph->limit[i] ? ph->c[i].t : ph->limit[i];
	}
	float far = -INFINITY;
	for (int i = 0; i < PACKET; i++)
		if (pk->alive >> i & 1)
			far = ph->limit[i] > far ? ph->limit[i] : far;
	for (int g = 0; g < PACKET_GROUPS; g++)
		pk->tmax[g] = f4_load(&ph->limit[4 * g]);
	pk->fmax = f4_set1(far);
}

/* The lanes whose far end is at least t. */
static inline int lanes_reaching(const packet_hits *ph, float t)
{
	int m = 0;
	for (int g = 0; g < PACKET_GROUPS; g++)
		m |= f4_le(f4_set1(t), f4_load(&ph->limit[4 * g])) << (4 * g);
	return m;
}

/* Closest-hit tests of the lanes of mask m at leaf ref, one ray at a time. */
static void leaf_packet_closest(const bvh *b, bvh_ref ref, packet *pk, int m, packet_hits *ph)
{
	int better = 0;
	for (; m; m &= m - 1) {
		int i = mask_first(m);
		lane_ready(pk, i);
		float before = ph->c[i].t;
		leaf_closest(b, ref, pk->ro, &pk->one[i], &ph->c[i]);
		better |= (ph->c[i].t < before) << i;
	}
	if (better)
		packet_limits(pk, ph, better);
}

/* Sorts the n (<= 4) children in ref/mk/t by increasing t. */
static void slots_sort(bvh_ref *ref, int *mk, float *t, int n)
{
	for (int i = 1; i < n; i++)
		for (int j = i; j > 0 && t[j] < t[j - 1]; j--) {
			float tt = t[j];
			bvh_ref rr = ref[j];
			int mm = mk[j];
			t[j] = t[j - 1], ref[j] = ref[j - 1], mk[j] = mk[j - 1];
			t[j - 1] = tt, ref[j - 1] = rr, mk[j - 1] = mm;
		}
}

/* Pushes the children of nd that lanes of m hit, farthest first (by the
 * frustum's entry distance), with their lanes and distances; returns the
 * nearest in *cur and its lanes, 0 when none is hit. */
static int node_packet_closest(const bvh_node *nd, const packet *pk, int m, bvh_ref *cur, bvh_ref *stack,
			       int *masks, float *stack_t, int *sp)
{
	f4 tn;
	int f = frustum_slots(nd, pk, &tn), n = 0;
	if (!f)
		return 0;
	_Alignas(16) float rel[6][4], tl[4];
	bool same = node_rel(nd, pk, rel);
	bvh_ref ref[4];
	int mk[4];
	float t[4];
	f4_store(tl, tn);
	for (; f; f &= f - 1) {
		int c = mask_first(f);
		if (nd->child[c] == BVH_REF_EMPTY)
			continue;
		int mc = slot_lanes(pk, rel, c, m, same);
		if (mc)
			ref[n] = nd->child[c], mk[n] = mc, t[n++] = tl[c];
	}
	if (!n)
		return 0;
	slots_sort(ref, mk, t, n);
	for (int i = n - 1; i > 0; i--) {
		stack[*sp] = ref[i], masks[*sp] = mk[i];
		stack_t[(*sp)++] = t[i];
	}
	*cur = ref[0];
	return mk[0];
}

/* Closest-hit traversal of a packet, front to back. */
static void closest_packet(const bvh *b, packet *pk, packet_hits *ph)
{
	bvh_ref stack[BVH_STACK];
	int masks[BVH_STACK];
	float stack_t[BVH_STACK];
	int sp = 0;
	bvh_ref cur = b->root;
	int m = pk->alive;
	for (;;) {
		if (m && cur >= 0) {
			m = node_packet_closest(&b->nodes[cur], pk, m, &cur, stack, masks, stack_t, &sp);
			if (m)
				continue;
		} else if (m) {
			leaf_packet_closest(b, cur, pk, m, ph);
		}
		for (m = 0; !m && sp > 0;) {
			sp--;
			cur = stack[sp];
			m = masks[sp] & lanes_reaching(ph, stack_t[sp]);
		}
		if (!m)
			return;
	}
}

/* Closest hits of n rays org + t*dirs[i], tmin < t < tmax[i], sharing one
 * origin, in packets; see bvh.h. */
int bvh_closest_shared(const bvh *b, v3 org, double tmin, const v3 *dirs, const double *tmax, int n,
		       bvh_hit *hits, uint8_t *found)
{
	ray_org ro;
	plane_cache pc;
	int count = 0;
	if (n <= 0)
		return 0;
	memset(found, 0, (size_t)n);
	if (b->root == BVH_REF_EMPTY || !prep_origin(b, org, &ro, &pc))
		return 0;
	for (int i = 0; i < n; i += PACKET) {
		packet pk;
		packet_hits ph;
		int np = n - i < PACKET ? n - i : PACKET;
		int lone = packet_init(b, &ro, org, tmin, dirs + i, tmax + i, np, &pk);
		packet_hits_init(&pk, &ph);
		closest_packet(b, &pk, &ph);
		for (int j = 0; j < np; j++) {
			bvh_ray r = { org, dirs[i + j], tmin, tmax[i + j] };
			if (lone >> j & 1)
				found[i + j] = bvh_closest(b, &r, &hits[i + j]);
			else if (ph.c[j].bl)
				hit_finish(b, &ph.c[j], &r, pk.conv, &hits[i + j]),
					found[i + j] = 1;
			count += found[i + j];
		}
	}
	return count;
}
