/* tests/bvh.c: the hierarchy against brute force: closest hits, any hits with
 * no_shadow triangles, shaft culling against exact clipping, watertightness on
 * closed meshes, degenerate and extreme inputs, thread-independent builds. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "bvh_impl.h"
#include "tap.h"

/* A small deterministic random generator (xorshift64*). */
typedef struct rng {
	uint64_t s;
} rng;

/* The next 64 random bits. */
static uint64_t rng_next(rng *r)
{
	r->s ^= r->s >> 12;
	r->s ^= r->s << 25;
	r->s ^= r->s >> 27;
	return r->s * 2685821657736338717ull;
}

/* A uniform double in [0, 1). */
static double rng_unit(rng *r) { return (double)(rng_next(r) >> 11) / 9007199254740992.0; }

/* A uniform double in [lo, hi). */
static double rng_range(rng *r, double lo, double hi) { return lo + (hi - lo) * rng_unit(r); }

/* A uniform point of the cube [-h, h]^3. */
static v3 rng_cube(rng *r, double h)
{
	return v3_make(rng_range(r, -h, h), rng_range(r, -h, h), rng_range(r, -h, h));
}

/* A uniform unit vector. */
static v3 rng_dir(rng *r)
{
	for (;;) {
		v3 d = rng_cube(r, 1);
		double l = v3_len(d);
		if (l > 0.1 && l <= 1)
			return v3_scale(d, 1 / l);
	}
}

/* An empty scene with room for nv vertices and nt triangles. */
static scene scene_alloc(size_t nv, size_t nt)
{
	scene s = { 0 };
	s.pos = calloc(nv ? nv : 1, sizeof *s.pos);
	s.tris = calloc(nt ? nt : 1, sizeof *s.tris);
	s.npos = nv;
	s.ntris = nt;
	return s;
}

/* Sets triangle i of s to vertices a, b, c (indices) with flags. */
static void tri_set(scene *s, size_t i, uint32_t a, uint32_t b, uint32_t c, uint32_t flags)
{
	s->tris[i] = (scene_tri){ { a, b, c }, { SCENE_NONE, SCENE_NONE, SCENE_NONE }, 0, 0, flags };
}

/* A soup of n random triangles of random sizes in the unit cube, about a
 * third of them no_shadow. */
static scene soup_new(rng *r, size_t n, double size)
{
	scene s = scene_alloc(3 * n, n);
	for (size_t i = 0; i < n; i++) {
		v3 c = rng_cube(r, 1);
		double sz = size * pow(10, rng_range(r, -1.5, 0));
		for (int k = 0; k < 3; k++)
			s.pos[3 * i + k] = v3_madd(c, rng_cube(r, 1), sz);
		tri_set(&s, i, 3 * i, 3 * i + 1, 3 * i + 2, rng_unit(r) < 0.3 ? SCENE_TRI_NO_SHADOW : 0);
	}
	return s;
}

/* Double-precision ray/triangle test: t, and the smallest barycentric (negative outside). */
static bool ref_tri(v3 o, v3 d, v3 a, v3 b, v3 c, double *t, double *inside)
{
	v3 e1 = v3_sub(b, a), e2 = v3_sub(c, a), pv = v3_cross(d, e2);
	double det = v3_dot(e1, pv);
	if (det == 0)
		return false;
	v3 s = v3_sub(o, a), q = v3_cross(s, e1);
	double u = v3_dot(s, pv) / det, v = v3_dot(d, q) / det;
	*t = v3_dot(e2, q) / det;
	*inside = fmin(fmin(u, v), 1 - u - v);
	return true;
}

/* What brute force finds along a ray. */
typedef struct ref_result {
	bool hit, occluded, ambiguous;
	uint32_t tri;
	double t;
} ref_result;

/* Brute force over every triangle; ambiguous when a triangle is met within
 * rounding of its edges or of the interval ends, or two hits tie. */
static ref_result ref_trace(const scene *s, const bvh_ray *r)
{
	ref_result res = { false, false, false, UINT32_MAX, INFINITY };
	double dl = v3_len(r->dir), tol_t = 1e-6 / dl, second = INFINITY;
	for (size_t i = 0; i < s->ntris; i++) {
		const scene_tri *st = &s->tris[i];
		double t, in;
		v3 a = s->pos[st->v[0]], b = s->pos[st->v[1]], c = s->pos[st->v[2]];
		if (!ref_tri(r->org, r->dir, a, b, c, &t, &in))
			continue;
		double scale = fmax(v3_len(v3_sub(b, a)), v3_len(v3_sub(c, a)));
		bool near_t = fabs(t - r->tmin) < tol_t || fabs(t - r->tmax) < tol_t;
		bool in_range = t > r->tmin - tol_t && t < r->tmax + tol_t;
		if (in_range && (fabs(in) < 1e-6 * (1 + scale / (scale + 1e-300)) || (in >= 0 && near_t)))
			res.ambiguous = true;
		if (in < 0 || !(t > r->tmin && t < r->tmax))
			continue;
		if (!(st->flags & SCENE_TRI_NO_SHADOW))
			res.occluded = true;
		if (t < res.t) {
			second = res.t;
			res.t = t, res.tri = (uint32_t)i, res.hit = true;
		} else if (t < second) {
			second = t;
		}
	}
	if (res.hit && second - res.t < tol_t)
		res.ambiguous = true;
	return res;
}

/* A random ray: from the cube [-1.5, 1.5]^3 towards a random triangle point
 * (every other one) or in a random direction, with a random length. */
static bvh_ray random_ray(rng *r, const scene *s, bool finite)
{
	bvh_ray ray;
	ray.org = rng_cube(r, 1.5);
	if (s->ntris && rng_unit(r) < 0.5) {
		const scene_tri *st = &s->tris[rng_next(r) % s->ntris];
		double u = rng_unit(r), v = rng_unit(r);
		if (u + v > 1)
			u = 1 - u, v = 1 - v;
		v3 a = s->pos[st->v[0]];
		v3 p = v3_add(a, v3_add(v3_scale(v3_sub(s->pos[st->v[1]], a), u),
					 v3_scale(v3_sub(s->pos[st->v[2]], a), v)));
		ray.dir = v3_sub(p, ray.org);
	} else {
		ray.dir = v3_scale(rng_dir(r), rng_range(r, 0.1, 3));
	}
	ray.tmin = rng_unit(r) < 0.5 ? 0 : rng_range(r, 0, 0.5);
	ray.tmax = finite ? rng_range(r, 0.5, 2) : INFINITY;
	return ray;
}

/* Counts of a comparison run. */
typedef struct tally {
	int rays, skipped, hits, bad_closest, bad_t, bad_plane, bad_bary, bad_occluded, bad_shared;
} tally;

/* Distance between the hit point along the ray and the point its barycentrics
 * give on its triangle, relative to the scene size. */
static double bary_error(const scene *s, const bvh_ray *r, const bvh_hit *h)
{
	const scene_tri *st = &s->tris[h->tri];
	v3 a = s->pos[st->v[0]], e1 = v3_sub(s->pos[st->v[1]], a), e2 = v3_sub(s->pos[st->v[2]], a);
	v3 q = v3_madd(v3_madd(a, e1, h->u), e2, h->v), p = v3_madd(r->org, r->dir, h->t);
	return v3_maxabs(v3_sub(p, q)) / (v3_maxabs(a) + v3_maxabs(r->org) + 1e-300);
}

/* Distance of the hit point from the plane of its triangle, relative to the scene size. */
static double plane_error(const scene *s, const bvh_ray *r, const bvh_hit *h)
{
	const scene_tri *st = &s->tris[h->tri];
	v3 a = s->pos[st->v[0]];
	v3 n = v3_norm(v3_cross(v3_sub(s->pos[st->v[1]], a), v3_sub(s->pos[st->v[2]], a)));
	v3 p = v3_madd(r->org, r->dir, h->t);
	return fabs(v3_dot(n, v3_sub(p, a))) / (v3_maxabs(a) + v3_maxabs(r->org) + 1e-300);
}

/* Compares the answers of b for ray rb with brute force over s for ray r
 * (the same ray, possibly in scaled coordinates). */
static void compare_scaled(const scene *s, const bvh_ray *r, const bvh *b, const bvh_ray *rb, tally *ty)
{
	ref_result ref = ref_trace(s, r);
	bvh_hit h;
	bool hit = bvh_closest(b, rb, &h), occ = bvh_occluded(b, rb);
	uint8_t sh;
	double tmax = rb->tmax;
	bvh_occluded_shared(b, rb->org, rb->tmin, &rb->dir, &tmax, 1, &sh);
	ty->rays++;
	if (ref.ambiguous) {
		ty->skipped++;
		return;
	}
	ty->hits += ref.hit;
	if (hit != ref.hit || (hit && h.tri != ref.tri))
		ty->bad_closest++;
	else if (hit && fabs(h.t - ref.t) > 1e-9 * (fabs(ref.t) + 1))
		ty->bad_t++;
	if (hit && plane_error(s, r, &h) > 1e-13)
		ty->bad_plane++;
	if (hit && bary_error(s, r, &h) > 1e-12)
		ty->bad_bary++;
	ty->bad_occluded += occ != ref.occluded;
	ty->bad_shared += (sh != 0) != occ;
}

/* Compares one ray's answers with brute force. */
static void compare_ray(const scene *s, const bvh *b, const bvh_ray *r, tally *ty)
{
	compare_scaled(s, r, b, r, ty);
}

/* Batches of rays from one origin (37 of them: not a multiple of the packet
 * width) through bvh_occluded_shared agree with single bvh_occluded calls;
 * returns the number of disagreements. */
static int shared_mismatches(rng *r, const scene *s, const bvh *b, int nbatches, int *blocked)
{
	int bad = 0;
	for (int k = 0; k < nbatches; k++) {
		v3 org = rng_cube(r, 1.2), dirs[37];
		double tmax[37], tmin = k % 3 == 0 ? -0.5 : k % 3 == 1 ? 0 : 1e-3;
		uint8_t hit[37];
		for (int i = 0; i < 37; i++) {
			dirs[i] = v3_scale(random_ray(r, s, false).dir, rng_range(r, 0.5, 2));
			tmax[i] = i % 5 == 0 ? INFINITY : rng_range(r, 0.1, 2);
		}
		dirs[3] = v3_make(0, 0, 0); /* a degenerate ray in the batch: never blocked */
		dirs[7] = v3_scale(dirs[7], 1e-9); /* far shorter than the rest: traced alone */
		tmax[7] *= 1e9;
		int n = bvh_occluded_shared(b, org, tmin, dirs, tmax, 37, hit), count = 0;
		for (int i = 0; i < 37; i++) {
			bvh_ray ray = { org, dirs[i], tmin, tmax[i] };
			bad += hit[i] != bvh_occluded(b, &ray);
			count += hit[i];
		}
		bad += n != count;
		*blocked += count;
	}
	return bad;
}

/* Batches of 37 rays from one origin through bvh_closest_shared give what
 * single bvh_closest calls give, bit for bit; returns the number of
 * disagreements, the hits in *hits. Half the batches are coherent (close
 * directions, as neighbouring pixels), half random. */
static int closest_shared_mismatches(rng *r, const scene *s, const bvh *b, int nbatches, int *hits)
{
	int bad = 0;
	for (int k = 0; k < nbatches; k++) {
		v3 org = rng_cube(r, 1.2), dirs[37], aim = random_ray(r, s, false).dir;
		double tmax[37], tmin = k % 3 == 0 ? -0.5 : k % 3 == 1 ? 0 : 1e-3;
		bvh_hit h[37];
		uint8_t found[37];
		for (int i = 0; i < 37; i++) {
			v3 d = k % 2 ? v3_madd(aim, rng_dir(r), 0.05 * v3_len(aim)) : random_ray(r, s, false).dir;
			dirs[i] = v3_scale(d, rng_range(r, 0.5, 2));
			tmax[i] = i % 5 == 0 ? INFINITY : rng_range(r, 0.1, 4);
		}
		dirs[3] = v3_make(0, 0, 0); /* a degenerate ray in the batch: never hits */
		dirs[7] = v3_scale(dirs[7], 1e-9); /* far shorter than the rest: traced alone */
		tmax[7] *= 1e9;
		int n = bvh_closest_shared(b, org, tmin, dirs, tmax, 37, h, found), count = 0;
		for (int i = 0; i < 37; i++) {
			bvh_ray ray = { org, dirs[i], tmin, tmax[i] };
			bvh_hit one;
			bool hit = bvh_closest(b, &ray, &one);
			bad += found[i] != hit || (hit && (h[i].tri != one.tri || h[i].t != one.t || h[i].u != one.u ||
							   h[i].v != one.v));
			count += found[i];
		}
		bad += n != count;
		*hits += count;
	}
	return bad;
}

/* Runs nrays random rays through a soup of ntris triangles and reports. */
static void check_soup(uint64_t seed, size_t ntris, int nrays, int nthreads, bool finite)
{
	rng r = { seed };
	scene s = soup_new(&r, ntris, 0.3);
	bvh *b = bvh_build(&s, nthreads);
	tally ty = { 0 };
	tap_ok(b != NULL, "build of %zu random triangles", ntris);
	if (!b) {
		scene_free(&s);
		return;
	}
	for (int i = 0; i < nrays; i++) {
		bvh_ray ray = random_ray(&r, &s, finite);
		compare_ray(&s, b, &ray, &ty);
	}
	tap_diag("%zu tris, %d rays: %d hits, %d ambiguous skipped", ntris, ty.rays, ty.hits, ty.skipped);
	tap_ok(ty.bad_closest == 0, "closest triangle as brute force (%zu tris, %d wrong)", ntris, ty.bad_closest);
	tap_ok(ty.bad_t == 0, "closest t as brute force to 1e-9 (%zu tris, %d off)", ntris, ty.bad_t);
	tap_ok(ty.bad_plane == 0, "hit points on their planes to 1e-13 (%zu tris, %d off)", ntris, ty.bad_plane);
	tap_ok(ty.bad_bary == 0, "barycentrics give the hit point to 1e-12 (%zu tris, %d off)", ntris, ty.bad_bary);
	tap_ok(ty.bad_occluded == 0, "occluded as brute force with no_shadow (%zu tris, %d wrong)", ntris,
	       ty.bad_occluded);
	tap_ok(ty.bad_shared == 0, "shared-origin query as single rays (%zu tris)", ntris);
	tap_ok(ty.skipped * 20 < ty.rays, "few ambiguous rays (%d of %d)", ty.skipped, ty.rays);
	int blocked = 0, bad = shared_mismatches(&r, &s, b, 200, &blocked);
	tap_ok(bad == 0 && (ntris < 100 || blocked > 200), "shared-origin batches as single rays (%zu tris, %d blocked, %d wrong)",
	       ntris, blocked, bad);
	int hits = 0;
	bad = closest_shared_mismatches(&r, &s, b, 200, &hits);
	tap_ok(bad == 0 && (ntris < 100 || hits > 200),
	       "shared-origin closest hits as single rays, bit for bit (%zu tris, %d hits, %d wrong)", ntris, hits, bad);
	bvh_free(b);
	scene_free(&s);
}

/* A soup of 400 random triangles whose vertices are the last of npos
 * (the ones before unused): the largest vertex indices the scene allows. */
static scene soup_at_end(rng *r, size_t npos)
{
	scene soup = soup_new(r, 400, 0.3), s = scene_alloc(npos, soup.ntris);
	size_t off = npos - soup.npos;
	memcpy(&s.pos[off], soup.pos, soup.npos * sizeof *soup.pos);
	for (size_t i = 0; i < soup.ntris; i++) {
		const scene_tri *st = &soup.tris[i];
		tri_set(&s, i, st->v[0] + (uint32_t)off, st->v[1] + (uint32_t)off, st->v[2] + (uint32_t)off, st->flags);
	}
	scene_free(&soup);
	return s;
}

/* Closest and any hits as brute force with vertex indices at the end of
 * npos vertices: packed into the blocks up to BVH_VERT_MAX vertices, read
 * from the scene's triangles beyond. */
static void check_vertex_indices(uint64_t seed, size_t npos)
{
	rng r = { seed };
	scene s = soup_at_end(&r, npos);
	bvh *b = bvh_build(&s, 1);
	tally ty = { 0 };
	bool want_packed = npos <= BVH_VERT_MAX;
	tap_ok(b && b->packed == want_packed, "%zu vertices: blocks %s the vertex indices", npos,
	       want_packed ? "hold" : "do not hold");
	if (!b) {
		scene_free(&s);
		return;
	}
	for (int i = 0; i < 3000; i++) {
		bvh_ray ray = random_ray(&r, &s, i % 2);
		compare_ray(&s, b, &ray, &ty);
	}
	tap_ok(ty.hits > 500 && ty.bad_closest == 0 && ty.bad_t == 0 && ty.bad_bary == 0 && ty.bad_occluded == 0,
	       "%zu vertices: closest and any hits as brute force (%d hits, %d wrong, %d off, %d barycentrics, %d "
	       "occluded)", npos, ty.hits, ty.bad_closest, ty.bad_t, ty.bad_bary, ty.bad_occluded);
	bvh_free(b);
	scene_free(&s);
}

/* Clips convex polygon in[0..n) to dot(pl.n, x) <= pl.d; returns the new count. */
static int clip_poly(const v3 *in, int n, const bvh_plane *pl, v3 *out)
{
	int m = 0;
	for (int i = 0; i < n; i++) {
		v3 a = in[i], b = in[(i + 1) % n];
		double da = v3_dot(pl->n, a) - pl->d, db = v3_dot(pl->n, b) - pl->d;
		if (da <= 0)
			out[m++] = a;
		if ((da < 0 && db > 0) || (da > 0 && db < 0))
			out[m++] = v3_madd(a, v3_sub(b, a), da / (da - db));
	}
	return m;
}

/* True when the triangle meets the region inside all planes (exact clipping). */
static bool tri_meets(v3 a, v3 b, v3 c, const bvh_plane *pl, int np)
{
	v3 buf[2][16] = { { a, b, c } };
	int n = 3, cur = 0;
	for (int k = 0; k < np && n > 0; k++, cur ^= 1)
		n = clip_poly(buf[cur], n, &pl[k], buf[cur ^ 1]);
	return n > 0;
}

/* Random convex region: the planes of a random box-like polytope around a point. */
static int random_region(rng *r, bvh_plane *pl)
{
	v3 c = rng_cube(r, 0.8);
	int np = 4 + (int)(rng_next(r) % 5);
	double rad = rng_range(r, 0.05, 0.6);
	for (int k = 0; k < np; k++) {
		v3 n = rng_dir(r);
		pl[k].n = v3_scale(n, rng_range(r, 0.5, 2));
		pl[k].d = v3_dot(pl[k].n, v3_madd(c, n, rad * rng_range(r, 0.3, 1)));
	}
	return np;
}

/* Culling never drops a shadow caster that meets the region, never returns a
 * no_shadow triangle, returns each at most once, and does cull something. */
static void check_cull(uint64_t seed, size_t ntris, int nregions)
{
	rng r = { seed };
	scene s = soup_new(&r, ntris, 0.3);
	bvh *b = bvh_build(&s, 1);
	uint32_t *out = NULL;
	size_t cap = 0, dropped = 0, bad = 0, kept = 0, meeting = 0;
	unsigned char *seen = calloc(ntris, 1);
	for (int g = 0; g < nregions; g++) {
		bvh_plane pl[8];
		int np = random_region(&r, pl);
		size_t n = bvh_cull(b, pl, np, &out, &cap);
		memset(seen, 0, ntris);
		for (size_t i = 0; i < n; i++) {
			bad += out[i] >= ntris || seen[out[i]] || (s.tris[out[i]].flags & SCENE_TRI_NO_SHADOW);
			if (out[i] < ntris)
				seen[out[i]] = 1;
		}
		kept += n;
		for (size_t i = 0; i < ntris; i++) {
			const scene_tri *st = &s.tris[i];
			if (st->flags & SCENE_TRI_NO_SHADOW)
				continue;
			if (tri_meets(s.pos[st->v[0]], s.pos[st->v[1]], s.pos[st->v[2]], pl, np)) {
				meeting++;
				dropped += !seen[i];
			}
		}
	}
	tap_diag("cull: %zu kept over %d regions, %zu meet them", kept, nregions, meeting);
	tap_ok(dropped == 0, "cull never drops a triangle meeting the region (%zu dropped)", dropped);
	tap_ok(bad == 0, "cull returns shadow casters, each once");
	tap_ok(kept < (size_t)nregions * ntris / 2 && meeting > 0, "cull removes most of the scene");
	size_t n0 = bvh_cull(b, NULL, 0, &out, &cap);
	size_t casters = 0;
	for (size_t i = 0; i < ntris; i++)
		casters += !(s.tris[i].flags & SCENE_TRI_NO_SHADOW);
	tap_ok(n0 == casters, "cull without planes returns every caster (%zu of %zu)", n0, casters);
	free(seen);
	free(out);
	bvh_free(b);
	scene_free(&s);
}

/* A closed mesh from a vertex list and triangle list. */
static scene mesh_new(const double (*v)[3], size_t nv, const int (*t)[3], size_t nt)
{
	scene s = scene_alloc(nv, nt);
	for (size_t i = 0; i < nv; i++)
		s.pos[i] = v3_make(v[i][0], v[i][1], v[i][2]);
	for (size_t i = 0; i < nt; i++)
		tri_set(&s, i, (uint32_t)t[i][0], (uint32_t)t[i][1], (uint32_t)t[i][2], 0);
	return s;
}

/* Subdivides every triangle of s into four, pushing new vertices onto the unit
 * sphere (an icosphere step); returns the new mesh and frees s. */
static scene sphere_refine(scene s)
{
	scene r = scene_alloc(s.npos + 3 * s.ntris, 4 * s.ntris);
	memcpy(r.pos, s.pos, s.npos * sizeof *s.pos);
	size_t nv = s.npos;
	for (size_t i = 0; i < s.ntris; i++) {
		uint32_t a = s.tris[i].v[0], b = s.tris[i].v[1], c = s.tris[i].v[2];
		uint32_t m[3];
		uint32_t e[3][2] = { { a, b }, { b, c }, { c, a } };
		for (int k = 0; k < 3; k++) {
			v3 p = v3_norm(v3_scale(v3_add(s.pos[e[k][0]], s.pos[e[k][1]]), 0.5));
			uint32_t found = SCENE_NONE;
			for (size_t j = s.npos; j < nv && found == SCENE_NONE; j++)
				if (r.pos[j].x == p.x && r.pos[j].y == p.y && r.pos[j].z == p.z)
					found = (uint32_t)j;
			if (found == SCENE_NONE) {
				r.pos[nv] = p;
				found = (uint32_t)nv++;
			}
			m[k] = found;
		}
		tri_set(&r, 4 * i, a, m[0], m[2], 0);
		tri_set(&r, 4 * i + 1, m[0], b, m[1], 0);
		tri_set(&r, 4 * i + 2, m[2], m[1], c, 0);
		tri_set(&r, 4 * i + 3, m[0], m[1], m[2], 0);
	}
	r.npos = nv;
	scene_free(&s);
	return r;
}

/* True when q is inside the convex closed mesh s whose interior holds centre,
 * farther than margin from every face plane. */
static bool inside_convex(const scene *s, v3 centre, v3 q, double margin)
{
	for (size_t i = 0; i < s->ntris; i++) {
		const scene_tri *st = &s->tris[i];
		v3 a = s->pos[st->v[0]];
		v3 n = v3_norm(v3_cross(v3_sub(s->pos[st->v[1]], a), v3_sub(s->pos[st->v[2]], a)));
		if (v3_dot(n, v3_sub(centre, a)) > 0)
			n = v3_neg(n);
		if (v3_dot(n, v3_sub(q, a)) > -margin)
			return false;
	}
	return true;
}

/* An origin for a ray at target: inside the mesh, far away, or along an axis. */
static v3 watertight_origin(rng *r, int kind, v3 centre, v3 target)
{
	v3 axes[6] = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, -1, 0 }, { 0, 0, 1 }, { 0, 0, -1 } };
	switch (kind) {
	case 0: return v3_madd(centre, rng_cube(r, 0.1), 1);
	case 1: return v3_scale(rng_dir(r), rng_range(r, 2, 50));
	default: return v3_madd(target, axes[rng_next(r) % 6], 7);
	}
}

/* Rays aimed exactly at vertices and edge points of a convex closed mesh,
 * from inside it or entering it there from outside: every one must hit. */
static void check_watertight(const char *name, const scene *s, uint64_t seed, int nrays)
{
	rng r = { seed };
	bvh *b = bvh_build(s, 1);
	int miss = 0, occ_miss = 0, n = 0;
	v3 centre = v3_make(0, 0, 0);
	for (size_t i = 0; i < s->npos; i++)
		centre = v3_add(centre, s->pos[i]);
	centre = v3_scale(centre, 1.0 / (double)s->npos);
	for (int i = 0; n < nrays && i < 100 * nrays; i++) {
		const scene_tri *st = &s->tris[rng_next(&r) % s->ntris];
		int k = (int)(rng_next(&r) % 3);
		v3 a = s->pos[st->v[k]], c = s->pos[st->v[(k + 1) % 3]];
		double u = (i % 4 == 0) ? 0 : (i % 4 == 1) ? 0.5 : rng_unit(&r);
		v3 target = v3_madd(a, v3_sub(c, a), u);
		v3 org = watertight_origin(&r, i % 3, centre, target);
		bvh_ray ray = { org, v3_sub(target, org), 0, INFINITY };
		/* rays that graze the silhouette may miss the float-rounded mesh
		 * legitimately: keep those from inside and those entering steeply */
		if (!inside_convex(s, centre, org, 1e-9) &&
		    !inside_convex(s, centre, v3_madd(target, v3_norm(ray.dir), 1e-3), 1e-6))
			continue;
		bvh_hit h;
		n++;
		miss += !bvh_closest(b, &ray, &h);
		ray.tmax = 1.5;
		occ_miss += !bvh_occluded(b, &ray);
	}
	tap_ok(miss == 0 && n == nrays, "watertight %s: %d rays at edges and vertices, %d missed", name, n, miss);
	tap_ok(occ_miss == 0, "watertight %s: any-hit, %d missed", name, occ_miss);
	bvh_free(b);
}

/* The closed test meshes: tetrahedron, octahedron, cube, icosphere. */
static void check_watertight_all(void)
{
	static const double tv[4][3] = { { 1, 1, 1 }, { -1, -1, 1 }, { -1, 1, -1 }, { 1, -1, -1 } };
	static const int tt[4][3] = { { 0, 1, 2 }, { 0, 3, 1 }, { 0, 2, 3 }, { 1, 3, 2 } };
	static const double ov[6][3] = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, -1, 0 }, { 0, 0, 1 }, { 0, 0, -1 } };
	static const int ot[8][3] = { { 0, 2, 4 }, { 2, 1, 4 }, { 1, 3, 4 }, { 3, 0, 4 },
				      { 2, 0, 5 }, { 1, 2, 5 }, { 3, 1, 5 }, { 0, 3, 5 } };
	static const double cv[8][3] = { { 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 0 }, { 0, 1, 0 },
					 { 0, 0, 1 }, { 1, 0, 1 }, { 1, 1, 1 }, { 0, 1, 1 } };
	static const int ct[12][3] = { { 0, 2, 1 }, { 0, 3, 2 }, { 4, 5, 6 }, { 4, 6, 7 }, { 0, 1, 5 }, { 0, 5, 4 },
				       { 2, 3, 7 }, { 2, 7, 6 }, { 1, 2, 6 }, { 1, 6, 5 }, { 0, 4, 7 }, { 0, 7, 3 } };
	scene s = mesh_new(tv, 4, tt, 4);
	check_watertight("tetrahedron", &s, 11, 20000);
	scene_free(&s);
	s = mesh_new(ov, 6, ot, 8);
	check_watertight("octahedron", &s, 12, 20000);
	for (int i = 0; i < 4; i++)
		s = sphere_refine(s);
	check_watertight("sphere of 2048 triangles", &s, 13, 40000);
	scene_free(&s);
	s = mesh_new(cv, 8, ct, 12);
	check_watertight("cube", &s, 14, 20000);
	scene_free(&s);
}

/* Builds of 0 and 1 triangles, and queries on them. */
static void check_tiny(void)
{
	scene s = scene_alloc(0, 0);
	bvh *b = bvh_build(&s, 2);
	bvh_ray ray = { v3_make(0, 0, -1), v3_make(0, 0, 1), 0, INFINITY };
	bvh_hit h;
	uint32_t *out = NULL;
	size_t cap = 0;
	tap_ok(b && !bvh_closest(b, &ray, &h) && !bvh_occluded(b, &ray) && bvh_cull(b, NULL, 0, &out, &cap) == 0,
	       "empty scene: build, no hits, nothing culled");
	bvh_free(b);
	scene_free(&s);
	s = scene_alloc(3, 1);
	s.pos[0] = v3_make(-1, -1, 0), s.pos[1] = v3_make(1, -1, 0), s.pos[2] = v3_make(0, 1, 0);
	tri_set(&s, 0, 0, 1, 2, 0);
	b = bvh_build(&s, 1);
	bool hit = b && bvh_closest(b, &ray, &h);
	tap_ok(hit && h.tri == 0 && fabs(h.t - 1) < 1e-15, "one triangle: hit at t = 1 (got %.17g)", hit ? h.t : -1);
	tap_ok(hit && fabs(h.u - 0.25) < 1e-15 && fabs(h.v - 0.5) < 1e-15, "one triangle: barycentrics (0.25, 0.5)");
	bvh_ray up = { v3_make(0.1, -0.2, 0), v3_make(0.3, 0.2, 1), 1e-12, 10 };
	bvh_ray down = { v3_make(0.1, -0.2, 0), v3_make(0.3, 0.2, 1), -1, 10 };
	tap_ok(b && !bvh_occluded(b, &up) && bvh_occluded(b, &down),
	       "origin on the triangle: not hit for t > 1e-12, hit for t > -1");
	ray.tmax = 1;
	tap_ok(b && !bvh_occluded(b, &ray) && !bvh_closest(b, &ray, &h), "interval ends are open: tmax = 1 misses");
	ray.tmax = 1 + 1e-12;
	tap_ok(b && bvh_occluded(b, &ray), "tmax = 1 + 1e-12 hits");
	size_t n = b ? bvh_cull(b, NULL, 0, &out, &cap) : 0;
	tap_ok(n == 1 && out[0] == 0, "one triangle: cull returns it");
	free(out);
	bvh_free(b);
	scene_free(&s);
}

/* Depth of a built hierarchy. */
static int depth_of(const bvh *b) { return b->depth; }

/* Many identical triangles, a flat scene, exponentially spaced triangles,
 * huge and tiny coordinates: builds end, stay shallow and answer right. */
static void check_degenerate(void)
{
	scene s = scene_alloc(3, 100000);
	s.pos[0] = v3_make(0, 0, 0), s.pos[1] = v3_make(1, 0, 0), s.pos[2] = v3_make(0, 1, 0);
	for (size_t i = 0; i < s.ntris; i++)
		tri_set(&s, i, 0, 1, 2, i % 2 ? SCENE_TRI_NO_SHADOW : 0);
	bvh *b = bvh_build(&s, 2);
	bvh_ray ray = { v3_make(0.2, 0.2, 1), v3_make(0, 0, -1), 0, INFINITY };
	bvh_hit h;
	tap_ok(b && depth_of(b) <= BVH_MAX_DEPTH && bvh_closest(b, &ray, &h) && fabs(h.t - 1) < 1e-15 &&
		       bvh_occluded(b, &ray),
	       "100000 identical triangles: depth %d, hit", b ? depth_of(b) : -1);
	bvh_free(b);
	scene_free(&s);

	/* triangles of size x at x = 1.05^i 1e-60 (a range of 1e84): SAH splits
	 * off a few per level and reaches the depth cap */
	s = scene_alloc(3 * 4000, 4000);
	for (size_t i = 0; i < s.ntris; i++) {
		double x = pow(1.05, (double)i) * 1e-60;
		s.pos[3 * i] = v3_make(x, 0, 0), s.pos[3 * i + 1] = v3_make(x, x, 0), s.pos[3 * i + 2] = v3_make(x, 0, x);
		tri_set(&s, i, 3 * i, 3 * i + 1, 3 * i + 2, 0);
	}
	b = bvh_build(&s, 1);
	double x4 = pow(1.05, 3990.0) * 1e-60;
	bvh_ray rx = { v3_make(x4 * 0.999999, 0.25 * x4, 0.25 * x4), v3_make(x4, 0, 0), 0, INFINITY };
	bool hit = b && bvh_closest(b, &rx, &h);
	tap_ok(b && depth_of(b) <= BVH_MAX_DEPTH && hit && h.tri == 3990 && fabs(h.t - 1e-6) < 1e-12,
	       "exponentially spaced triangles: depth %d, hit triangle %u", b ? depth_of(b) : -1, hit ? h.tri : 0);
	bvh_free(b);
	scene_free(&s);

	const double scales[] = { 1e-30, 1e30, 1e300 };
	for (int k = 0; k < 3; k++) {
		rng r = { 77 + (uint64_t)k };
		scene f = soup_new(&r, 500, 0.3), g = scene_alloc(f.npos, f.ntris);
		for (size_t i = 0; i < f.npos; i++) {
			f.pos[i].z = (k == 0) ? 0.5 : f.pos[i].z; /* the first one is also flat */
			g.pos[i] = v3_scale(f.pos[i], scales[k]);
		}
		memcpy(g.tris, f.tris, f.ntris * sizeof *f.tris);
		b = bvh_build(&g, 1);
		tally ty = { 0 };
		for (int i = 0; i < 3000; i++) {
			bvh_ray ray2 = random_ray(&r, &f, false), ray3 = ray2;
			ray3.org = v3_scale(ray2.org, scales[k]);
			ray3.dir = v3_scale(ray2.dir, scales[k]);
			compare_scaled(&f, &ray2, b, &ray3, &ty);
		}
		tap_ok(b && ty.bad_closest == 0 && ty.bad_t == 0 && ty.bad_occluded == 0 && ty.hits > 300,
		       "coordinates scaled by %g%s: as brute force (%d hits, %d wrong)", scales[k],
		       k == 0 ? ", flat" : "", ty.hits, ty.bad_closest + ty.bad_occluded + ty.bad_t);
		bvh_free(b);
		scene_free(&f);
		scene_free(&g);
	}
}

/* Builds with one and two threads are identical, byte for byte. */
static void check_threads(void)
{
	rng r = { 99 };
	scene s = soup_new(&r, 300000, 0.05);
	bvh *b1 = bvh_build(&s, 1), *b2 = bvh_build(&s, 2);
	bool same = b1 && b2 && b1->nnodes == b2->nnodes && b1->nblocks == b2->nblocks &&
		    memcmp(b1->nodes, b2->nodes, b1->nnodes * sizeof *b1->nodes) == 0 &&
		    memcmp(b1->blocks, b2->blocks, b1->nblocks * sizeof *b1->blocks) == 0;
	tap_ok(same, "300000 triangles: one- and two-thread builds identical (%zu nodes)", b1 ? b1->nnodes : 0);
	tap_ok(b1 && bvh_node_count(b1) == b1->nnodes && bvh_memory(b1) > b1->nnodes * sizeof(bvh_node),
	       "node count and memory reported");
	bvh_free(b1);
	bvh_free(b2);
	scene_free(&s);
}

/* Rays leaving a point of a triangle at grazing angles, with tmin just above
 * zero, never hit it (the float test's error grows without bound as the ray
 * nears the plane, so such hits are decided in double); rays arriving at a
 * grazing angle from above do hit it inside their interval. */
static void check_grazing(void)
{
	rng r = { 0x9e3779b97f4a7c15ull };
	int spurious = 0, missed = 0, trials = 0, arriving = 0;
	for (int i = 0; i < 4000; i++) {
		scene s = scene_alloc(3, 1);
		double size = pow(10, rng_range(&r, -3, 0)), off = pow(10, rng_range(&r, -1, 3));
		v3 c = v3_scale(rng_dir(&r), off);
		for (int k = 0; k < 3; k++)
			s.pos[k] = v3_madd(c, rng_cube(&r, 1), size);
		tri_set(&s, 0, 0, 1, 2, 0);
		bvh *b = bvh_build(&s, 1);
		v3 e1 = v3_sub(s.pos[1], s.pos[0]), e2 = v3_sub(s.pos[2], s.pos[0]), n = v3_cross(e1, e2);
		double nl = v3_len(n);
		if (b && nl > 1e-6 * size * size) {
			n = v3_scale(n, 1 / nl);
			double a = rng_range(&r, 0.05, 0.45), bb = rng_range(&r, 0.05, 0.45);
			v3 o = v3_add(s.pos[0], v3_add(v3_scale(e1, a), v3_scale(e2, bb)));
			v3 along = v3_norm(v3_sub(rng_dir(&r), v3_scale(n, 0)));
			along = v3_norm(v3_sub(along, v3_scale(n, v3_dot(along, n))));
			double ang = pow(10, rng_range(&r, -4, -1.3));
			v3 up = v3_add(v3_scale(along, cos(ang)), v3_scale(n, sin(ang)));
			double len = size * rng_range(&r, 0.1, 1);
			bvh_ray away = { o, v3_scale(up, len), 1e-3, 1 };
			bvh_hit h;
			spurious += bvh_occluded(b, &away) || bvh_closest(b, &away, &h);
			/* the same line backwards from above: it meets the triangle at t = 1 */
			v3 from = v3_madd(o, up, len);
			bvh_ray in = { from, v3_scale(up, -len), 0, 1.001 };
			/* counted where float rounding of the coordinates (about 1e-7 of
			 * their size, along the normal) cannot move the crossing out of it */
			if (1e-6 * fmax(off, size) / sin(ang) < 0.01 * size) {
				missed += !bvh_occluded(b, &in) || !bvh_closest(b, &in, &h);
				arriving++;
			}
			trials++;
		}
		bvh_free(b);
		free(s.pos);
		free(s.tris);
	}
	tap_ok(spurious == 0, "grazing rays leaving a triangle past tmin: %d of %d hit it", spurious, trials);
	tap_ok(missed == 0 && arriving > trials / 4, "grazing rays arriving at a triangle: %d of %d missed it", missed, arriving);
}

int main(void)
{
	check_grazing();
	check_tiny();
	check_soup(1, 1, 2000, 1, false);
	check_soup(2, 7, 4000, 1, true);
	check_soup(3, 200, 5000, 2, false);
	check_soup(4, 3000, 5000, 2, true);
	check_soup(5, 20000, 2000, 2, false);
	check_vertex_indices(7, BVH_VERT_MAX);
	check_vertex_indices(8, BVH_VERT_MAX + 1);
	check_cull(6, 2000, 200);
	check_watertight_all();
	check_degenerate();
	check_threads();
	return tap_done();
}
