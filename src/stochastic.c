/* stochastic.c: the sampled soft-shadow integrator: stratified samples on
 * each light, shadow rays through the BVH, three estimators [stoch_].
 *
 * Sampling. The N samples of one point and light stratify the unit square
 * [0,1)^2: ny rows, row j split into n_j cells (n_j = N / ny or one more, so
 * that exactly N samples are taken), one jittered sample per cell, weighted
 * by the cell's area 1 / (ny n_j). The rows follow the light's aspect (or the
 * area_light's N1 x N2 grid). The square is mapped onto the light by a
 * measure-preserving map: bilinearly onto an area_light's parallelogram,
 * through the cumulative area of a triangle fan of the convex parts (and
 * Heitz's low-distortion square-to-triangle map) onto other polygons, and
 * through the cumulative solid angle of the spherical triangles of the light
 * (and Arvo's map) for solid-angle sampling. Jitters come from a counter-based
 * hash of (seed, image sample, light, sample index): every point gets its own
 * uncorrelated stratified pattern, and results do not depend on threads.
 *
 * Estimators (unit radiance; the renderer multiplies by the light's colour):
 * - area: E = sum_k A w_k cos_r cos_l / r^2 V_k, uniform area sampling;
 * - solid-angle: E = sum_k Omega w_k cos_r V_k, uniform sampling of the solid
 *   angle of the light clipped to the receiver's tangent plane (Arvo 1995);
 * - ratio (Heitz, Hill, McGuire 2018): E = E_free * sum_k f_k V_k / sum_k f_k
 *   with the solid-angle samples, f_k = Omega w_k cos_r their unshadowed
 *   contributions: the analytic unshadowed irradiance times the
 *   illumination-weighted visibility; exactly E_free where no ray is blocked.
 * "visible" estimates the visible part of the light's area over its area:
 * sum_k w_k V_k for area samples, sum_k Omega w_k r_k^2 / cos_l,k V_k / A for
 * solid-angle samples. Samples behind the receiver's tangent plane (geometric
 * normal) count as blocked and are not traced; samples behind the shading
 * normal's plane are traced (they count in "visible") but add no irradiance. */
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "light.h"
#include "polygon.h"
#include "rng.h"
#include "stochastic.h"

/* Shadow rays traced together (all rays of a batch share their origin). */
#define STOCH_BATCH 64
/* Samples per point and light when neither --samples nor an area_light grid says. */
#define STOCH_DEFAULT_SAMPLES 32
/* Shadow rays end this fraction of the way short of the light sample, so that
 * geometry lying in the light's own plane (a ceiling around a ceiling light)
 * does not block it; an occluder closer than that to the light is missed. */
#define STOCH_TMAX (1.0 - 0x1p-20)

/* How a light is sampled. */
typedef enum lamp_kind {
	LAMP_DARK,  /* emits nothing (degenerate polygon) */
	LAMP_POINT, /* one shadow ray to the centre */
	LAMP_QUAD,  /* area_light parallelogram: x = org + u e1 + v e2 */
	LAMP_FAN    /* any polygon: area-weighted triangle fan of its convex parts */
} lamp_kind;

/* A light prepared for sampling. */
typedef struct lamp {
	lamp_kind kind;
	v3 org, e1, e2;       /* LAMP_QUAD parametrisation */
	v3 n;                 /* unit normal of the light's plane (emitting side) */
	double d;             /* plane offset: v3_dot(n, x) == d on the light */
	double area;
	double radius;        /* largest distance from the centre to a corner */
	v3 centre;
	double aspect;        /* width over height of the sampling square's image */
	bool two_sided;
	int grid_u, grid_v;   /* the area_light's N1 x N2 grid, 0 when none */
	size_t first, count;  /* LAMP_FAN: triangles tris[first .. first+count) */
	const v3 *pv;         /* convex parts: pv[pf[k] .. pf[k+1]) */
	const uint32_t *pf;
	size_t np;
	v3 quad[4];           /* LAMP_QUAD: its corners, as the one convex part */
	uint32_t own_first[2];
} lamp;

/* One triangle of a light's area-weighted fan. */
typedef struct fan_tri {
	v3 a, e1, e2;         /* x = a + b1 e1 + b2 e2, b1, b2 >= 0, b1 + b2 <= 1 */
	double cdf;           /* area share of the triangles before it */
	double inv_share;     /* 1 / its own area share */
} fan_tri;

/* One spherical triangle of a light seen from a point, set up for Arvo's map. */
typedef struct sph_tri {
	v3 a, b, c_perp;      /* unit vertices A, B; unit part of C orthogonal to A */
	double omega;         /* solid angle */
	double alpha, sin_alpha, cos_alpha; /* angle at A */
	double cos_c;         /* cosine of the arc AB */
	double cdf, inv_share;
} sph_tri;

/* The stratification of N samples: ny rows of base or base + 1 cells. */
typedef struct strata {
	int ny, base, extra;  /* rows j < extra have base + 1 cells */
	double inv_ny;
} strata;

/* One flat patch of a light (the parallelogram, or a triangle of the fan)
 * seen from point p: d(s, t) = q0 + s e1 + t e2 is the vector from p to its
 * point (s, t), and ng . d, ns . d are affine in (s, t) too. */
typedef struct patch_view {
	v3 q0, e1, e2;
	double g0, g1, g2;    /* ng . d = g0 + s g1 + t g2 */
	double c0, c1, c2;    /* ns . d = c0 + s c1 + t c2 */
} patch_view;

/* A batch of shadow rays org + t dir, tmin < t < STOCH_TMAX, dir = x - org
 * for light point x, with what each sample is worth. */
typedef struct ray_batch {
	v3 org;
	v3 back;              /* org - p reversed: dir = (x - p) + back */
	double tmin;
	int n;
	v3 dir[STOCH_BATCH];
	double tmax[STOCH_BATCH]; /* all STOCH_TMAX */
	double f[STOCH_BATCH];    /* irradiance when unblocked */
	double a[STOCH_BATCH];    /* visible-area fraction when unblocked */
	uint8_t hit[STOCH_BATCH];
} ray_batch;

/* Running sums over the samples of one point and light. */
typedef struct stoch_sums {
	double e, vis, f_all;  /* sum f V, sum a V, sum f */
	uint64_t traced, blocked;
} stoch_sums;

struct stoch_worker {
	const scene *s;
	const bvh *b;
	stoch_opts o;
	double lift;          /* origin offset along the normal (stoch_offset) */
	double tmin;          /* distance from the origin where rays start (stoch_offset) */
	lamp *lamps;          /* one per scene light */
	fan_tri *tris;
	size_t ntris;
	sph_tri *sph;         /* scratch: the spherical triangles of one point */
	size_t sph_cap;
	v3 *clip;             /* scratch: one clipped convex part */
	size_t clip_cap;
	stoch_stats st;
};

/* Seconds on a monotonic clock. */
static double stoch_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Largest absolute coordinate of a point set. */
static double stoch_extent(const v3 *v, size_t n)
{
	double m = 0;
	for (size_t i = 0; i < n; i++)
		m = fmax(m, v3_maxabs(v[i]));
	return m;
}

/* Largest absolute coordinate of the triangles of the objects that are not
 * planes: a plane's square is sized from the rest of the scene (100 times its
 * diagonal), so counting it would make the offsets 50 times too large. */
static double stoch_object_extent(const scene *s)
{
	double m = 0;
	for (size_t k = 0; k < s->nobjects; k++) {
		const scene_object *o = &s->objects[k];
		if (o->kind && strcmp(o->kind, "plane") == 0)
			continue;
		for (uint32_t t = o->first_tri; t < o->first_tri + o->ntris && t < s->ntris; t++)
			for (int c = 0; c < 3; c++)
				m = fmax(m, v3_maxabs(s->pos[s->tris[t].v[c]]));
	}
	return s->nobjects ? m : stoch_extent(s->pos, s->npos);
}

/* The scene's magnitude S: the largest absolute coordinate of its triangles
 * (planes aside), lights and camera position (1 when there is none). */
static double stoch_magnitude(const scene *s)
{
	double m = stoch_object_extent(s);
	for (size_t i = 0; i < s->nlights; i++) {
		m = fmax(m, v3_maxabs(s->lights[i].centre));
		m = fmax(m, stoch_extent(s->lights[i].verts, s->lights[i].nverts));
	}
	if (s->has_camera)
		m = fmax(m, v3_maxabs(xf_point(&s->camera.transform, s->camera.location)));
	return isfinite(m) && m > 1e-300 ? m : 1;
}

/* Sets the offsets of shadow rays from the scene's magnitude S. Hit points
 * and triangle planes carry rounding errors of a few 2^-53 S (double), the
 * hierarchy's float triangles errors of a few 2^-24 S. A shadow ray from p
 * starts at p + lift ng, lift = 2^-20 S along the geometric normal, and
 * ignores hits closer than tmin = 2^-32 S to that origin. The lift puts the
 * origin strictly in front of its own triangle and its coplanar neighbours,
 * so a ray that leaves towards the light never meets them at any angle (no
 * acne), and makes a ray from a floor point by a wall cross the wall well
 * above the float precision of the wall's foot; tmin drops the rounding-level
 * hits of a surface the point lies on (a floor point at the foot of a lit
 * wall). An occluder touching the receiver (a box on a floor) is missed only
 * where it comes within about tmin of the point: no leaking. */
static void stoch_offset(stoch_worker *w)
{
	double m = stoch_magnitude(w->s);
	w->lift = 0x1p-20 * m;
	w->tmin = 0x1p-32 * m;
}

/* Appends the fan of convex polygon v[0..n) to the worker's triangles. */
static int lamp_add_fan(stoch_worker *w, const v3 *v, int n, size_t *cap)
{
	for (int i = 1; i + 1 < n; i++) {
		if (w->ntris == *cap) {
			size_t nc = *cap ? 2 * *cap : 16;
			fan_tri *t = realloc(w->tris, nc * sizeof *t);
			if (!t)
				return -1;
			w->tris = t, *cap = nc;
		}
		fan_tri *t = &w->tris[w->ntris++];
		t->a = v[0];
		t->e1 = v3_sub(v[i], v[0]);
		t->e2 = v3_sub(v[i + 1], v[0]);
		t->cdf = 0.5 * v3_len(v3_cross(t->e1, t->e2)); /* the area, for now */
	}
	return 0;
}

/* Turns the fan's triangle areas into the cumulative shares; returns the area. */
static double lamp_fan_cdf(fan_tri *t, size_t n)
{
	double total = 0;
	for (size_t i = 0; i < n; i++)
		total += t[i].cdf;
	if (!(total > 0) || !isfinite(total))
		return 0;
	double acc = 0;
	for (size_t i = 0; i < n; i++) {
		double share = t[i].cdf / total;
		t[i].cdf = acc;
		t[i].inv_share = share > 0 ? 1.0 / share : 0;
		acc += share;
	}
	return total;
}

/* Records light l's convex parts in lm (the polygon itself when it has none). */
static bool lamp_parts(const scene_light *l, lamp *lm)
{
	if (l->nparts > 0 && l->part_verts && l->part_first) {
		lm->pv = l->part_verts, lm->pf = l->part_first, lm->np = l->nparts;
		return true;
	}
	if (l->nverts < 3 || !l->verts)
		return false;
	lm->own_first[0] = 0, lm->own_first[1] = (uint32_t)l->nverts;
	lm->pv = l->verts, lm->pf = lm->own_first, lm->np = 1;
	return true;
}

/* Prepares an area_light's parallelogram (centre +- axis1/2 +- axis2/2). */
static void lamp_quad(const scene_light *l, lamp *lm)
{
	lm->kind = LAMP_QUAD;
	lm->e1 = l->axis1, lm->e2 = l->axis2;
	lm->org = v3_madd(v3_madd(l->centre, l->axis1, -0.5), l->axis2, -0.5);
	lm->quad[0] = lm->org;
	lm->quad[1] = v3_add(lm->org, lm->e1);
	lm->quad[2] = v3_add(lm->quad[1], lm->e2);
	lm->quad[3] = v3_add(lm->org, lm->e2);
	lm->own_first[0] = 0, lm->own_first[1] = 4;
	lm->pv = lm->quad, lm->pf = lm->own_first, lm->np = 1;
	lm->area = v3_len(v3_cross(lm->e1, lm->e2));
	double h = v3_len(lm->e2);
	lm->aspect = h > 0 ? v3_len(lm->e1) / h : 1;
}

/* Prepares light l for sampling into lm; -1 when out of memory. */
static int lamp_prepare(stoch_worker *w, const scene_light *l, lamp *lm, size_t *cap)
{
	memset(lm, 0, sizeof *lm);
	lm->two_sided = l->two_sided;
	lm->aspect = 1;
	if (l->kind == SCENE_LIGHT_POINT) {
		lm->kind = v3_finite(l->centre) ? LAMP_POINT : LAMP_DARK;
		return 0;
	}
	if (l->kind == SCENE_LIGHT_AREA && l->n1 > 0 && l->n2 > 0)
		lm->grid_u = l->n1, lm->grid_v = l->n2;
	lm->n = l->normal;
	lm->d = v3_dot(l->normal, l->centre);
	if (l->kind == SCENE_LIGHT_AREA && !l->circular) {
		lamp_quad(l, lm);
	} else if (lamp_parts(l, lm)) {
		lm->kind = LAMP_FAN;
		lm->first = w->ntris;
		for (size_t k = 0; k < lm->np; k++)
			if (lamp_add_fan(w, lm->pv + lm->pf[k], (int)(lm->pf[k + 1] - lm->pf[k]), cap) != 0)
				return -1;
		lm->count = w->ntris - lm->first;
	}
	lm->centre = l->centre;
	for (size_t k = 0; k < lm->np; k++)
		for (uint32_t i = lm->pf[k]; i < lm->pf[k + 1]; i++)
			lm->radius = fmax(lm->radius, v3_len(v3_sub(lm->pv[i], l->centre)));
	bool sound = v3_finite(lm->n) && isfinite(lm->d) && v3_finite(lm->org) && v3_finite(lm->e1) &&
		     v3_finite(lm->e2) && isfinite(lm->area) && (lm->kind != LAMP_QUAD || lm->area > 0) &&
		     v3_finite(lm->centre) && isfinite(lm->radius);
	if (!sound)
		lm->kind = LAMP_DARK;
	return 0;
}

/* Sizes the per-point scratch buffers for the largest light. */
static int stoch_scratch(stoch_worker *w)
{
	size_t sph = 1, clip = 8;
	for (size_t i = 0; i < w->s->nlights; i++) {
		const lamp *lm = &w->lamps[i];
		size_t total = 0;
		for (size_t k = 0; k < lm->np; k++) {
			size_t n = lm->pf[k + 1] - lm->pf[k];
			total += n;
			clip = n + 2 > clip ? n + 2 : clip;
		}
		sph = total > sph ? total : sph;
	}
	w->sph = malloc(sph * sizeof *w->sph);
	w->clip = malloc(clip * sizeof *w->clip);
	w->sph_cap = sph, w->clip_cap = clip;
	return w->sph && w->clip ? 0 : -1;
}

/* A per-thread worker. */
stoch_worker *stoch_worker_new(const scene *s, const bvh *b, const stoch_opts *o)
{
	stoch_worker *w = calloc(1, sizeof *w);
	if (!w)
		return NULL;
	w->s = s, w->b = b, w->o = *o;
	stoch_offset(w);
	w->lamps = calloc(s->nlights ? s->nlights : 1, sizeof *w->lamps);
	size_t cap = 0;
	bool ok = w->lamps != NULL;
	for (size_t i = 0; ok && i < s->nlights; i++)
		ok = lamp_prepare(w, &s->lights[i], &w->lamps[i], &cap) == 0;
	for (size_t i = 0; ok && i < s->nlights; i++) {
		lamp *lm = &w->lamps[i];
		if (lm->kind == LAMP_FAN && !((lm->area = lamp_fan_cdf(w->tris + lm->first, lm->count)) > 0))
			lm->kind = LAMP_DARK;
	}
	if (!ok || stoch_scratch(w) != 0) {
		stoch_worker_free(w);
		return NULL;
	}
	return w;
}

/* Frees a worker. */
void stoch_worker_free(stoch_worker *w)
{
	if (!w)
		return;
	free(w->lamps);
	free(w->tris);
	free(w->sph);
	free(w->clip);
	free(w);
}

/* Adds the worker's counters into *acc. */
void stoch_stats_add(const stoch_worker *w, stoch_stats *acc)
{
	acc->shadow_rays += w->st.shadow_rays;
	acc->occluded += w->st.occluded;
	acc->time_trace += w->st.time_trace;
}

/* Samples per point for light lm: --samples, else the area_light grid, else 32. */
static int stoch_count(const stoch_opts *o, const lamp *lm)
{
	if (o->samples > 0)
		return o->samples;
	if (lm->grid_u > 0 && lm->grid_v > 0) {
		long long n = (long long)lm->grid_u * lm->grid_v;
		return n > INT_MAX ? INT_MAX : (int)n;
	}
	return STOCH_DEFAULT_SAMPLES;
}

/* The rows of n samples whose cells have about the given width-to-height aspect. */
static strata strata_make(int n, double aspect)
{
	double rows = sqrt((double)n / (aspect > 0 && isfinite(aspect) ? aspect : 1));
	int ny = rows < 1 ? 1 : rows > n ? n : (int)lround(rows);
	strata st = { ny, n / ny, n % ny, 1.0 / ny };
	return st;
}

/* The rows of light lm's samples: its N1 x N2 grid when that is the count. */
static strata strata_for(const lamp *lm, int n, bool along_light)
{
	if (along_light && lm->grid_u > 0 && (long long)lm->grid_u * lm->grid_v == n) {
		strata st = { lm->grid_v, lm->grid_u, 0, 1.0 / lm->grid_v };
		return st;
	}
	return strata_make(n, along_light ? lm->aspect : 1);
}

/* Sets up the patch a + s e1 + t e2 of a light as seen from point pt. */
static void patch_view_set(patch_view *pv, v3 a, v3 e1, v3 e2, const shade_point *pt)
{
	pv->q0 = v3_sub(a, pt->p), pv->e1 = e1, pv->e2 = e2;
	pv->g0 = v3_dot(pt->ng, pv->q0), pv->g1 = v3_dot(pt->ng, e1), pv->g2 = v3_dot(pt->ng, e2);
	pv->c0 = v3_dot(pt->ns, pv->q0), pv->c1 = v3_dot(pt->ns, e1), pv->c2 = v3_dot(pt->ns, e2);
}

/* Maps square coordinate u (growing along a row) and v onto the fan: walks
 * *t to the triangle whose area share holds u, resetting the view *pv when
 * it moves, and returns in (*s, *r) Heitz's low-distortion, measure-preserving
 * map of the triangle's part of the square onto it (Heitz 2019, "A
 * Low-Distortion Map Between Triangle and Square"). */
static inline void fan_coords(const fan_tri *f, size_t count, const shade_point *pt, size_t *t, patch_view *pv,
			      double u, double v, double *s, double *r)
{
	if (*t + 1 < count && u >= f[*t + 1].cdf) {
		while (*t + 1 < count && u >= f[*t + 1].cdf)
			(*t)++;
		patch_view_set(pv, f[*t].a, f[*t].e1, f[*t].e2, pt);
	}
	double lu = (u - f[*t].cdf) * f[*t].inv_share;
	lu = lu < 1 ? lu : 0x1.fffffffffffffp-1;
	if (v > lu)
		*s = 0.5 * lu, *r = v - *s;
	else
		*r = 0.5 * v, *s = lu - *r;
}

/* Any-hit tests of n rays from org through the own BVH or the caller's tracer. */
static int stoch_cast(const stoch_worker *w, v3 org, double tmin, const v3 *dirs, const double *tmax, int n,
		      uint8_t *hit)
{
	if (w->o.trace)
		return w->o.trace(w->o.trace_ctx, org, tmin, dirs, tmax, n, hit);
	return bvh_occluded_shared(w->b, org, tmin, dirs, tmax, n, hit);
}

/* Traces the batch's rays and adds the unblocked samples' worth to *acc. */
static void batch_flush(stoch_worker *w, ray_batch *rb, stoch_sums *acc)
{
	if (rb->n == 0)
		return;
	acc->blocked += (uint64_t)stoch_cast(w, rb->org, rb->tmin, rb->dir, rb->tmax, rb->n, rb->hit);
	for (int i = 0; i < rb->n; i++) {
		acc->f_all += rb->f[i];
		if (!rb->hit[i]) {
			acc->e += rb->f[i];
			acc->vis += rb->a[i];
		}
	}
	acc->traced += (uint64_t)rb->n;
	rb->n = 0;
}

/* Starts the batch of the shadow rays from point pt to light lm: from the
 * lifted origin, with hits closer than w->tmin to it ignored (tmin in units
 * of a ray's length, taken for the farthest point of the light, so that no
 * ray ignores more than w->tmin). */
static void batch_start(const stoch_worker *w, const lamp *lm, const shade_point *pt, ray_batch *rb)
{
	rb->org = v3_madd(pt->p, pt->ng, w->lift);
	rb->back = v3_scale(pt->ng, -w->lift);
	rb->tmin = w->tmin / (v3_len(v3_sub(rb->org, lm->centre)) + lm->radius);
	rb->n = 0;
	for (int i = 0; i < STOCH_BATCH; i++)
		rb->tmax[i] = STOCH_TMAX;
}

/* Queues the shadow ray towards the light point p + d, worth f and a when
 * unblocked; traces the batch when it is full. */
static inline void batch_push(stoch_worker *w, ray_batch *rb, v3 d, double f, double a, stoch_sums *acc)
{
	rb->dir[rb->n] = v3_add(d, rb->back);
	rb->f[rb->n] = f;
	rb->a[rb->n] = a;
	if (++rb->n == STOCH_BATCH)
		batch_flush(w, rb, acc);
}

/* Uniform area sampling of light lm from point pt: A w cos_r cos_l / r^2 per sample. */
static void stoch_shade_area(stoch_worker *w, const lamp *lm, const shade_point *pt, int n, uint64_t key,
			     stoch_sums *acc)
{
	/* cos_l r = |h|, so A w cos_r cos_l / r^2 = A w |h| (ns . d) / r^4 */
	double h = fabs(lm->d - v3_dot(lm->n, pt->p));
	ray_batch rb;
	batch_start(w, lm, pt, &rb);
	strata st = strata_for(lm, n, true);
	const fan_tri *fan = w->tris + lm->first;
	bool quad = lm->kind == LAMP_QUAD;
	patch_view pv;
	uint64_t k = 0;
	for (int j = 0; j < st.ny; j++) {
		int nj = st.base + (j < st.extra);
		double inv_nj = 1.0 / nj, wk = st.inv_ny * inv_nj, kf = lm->area * h * wk;
		size_t t = 0;
		if (quad)
			patch_view_set(&pv, lm->org, lm->e1, lm->e2, pt);
		else
			patch_view_set(&pv, fan[0].a, fan[0].e1, fan[0].e2, pt);
		for (int i = 0; i < nj; i++, k++) {
			uint64_t r = rng_bits(key, k);
			double u = (i + rng_unit_hi(r)) * inv_nj, v = (j + rng_unit_lo(r)) * st.inv_ny, a = u, b = v;
			if (!quad)
				fan_coords(fan, lm->count, pt, &t, &pv, u, v, &a, &b);
			if (!(pv.g0 + a * pv.g1 + b * pv.g2 > 0))
				continue;
			v3 d = v3_madd(v3_madd(pv.q0, pv.e1, a), pv.e2, b);
			double r2 = v3_dot(d, d), cs = pv.c0 + a * pv.c1 + b * pv.c2;
			batch_push(w, &rb, d, cs > 0 ? kf * cs / (r2 * r2) : 0, wk, acc);
		}
	}
	batch_flush(w, &rb, acc);
}

/* Sets up the spherical triangle (A, B, C) seen from the origin; false when empty. */
static bool sph_make(sph_tri *t, v3 a, v3 b, v3 c)
{
	a = v3_norm(a), b = v3_norm(b), c = v3_norm(c);
	/* Van Oosterom and Strackee: tan(Omega / 2) = |A.(B x C)| / (1 + A.B + B.C + C.A) */
	double omega = 2 * atan2(fabs(v3_dot(a, v3_cross(b, c))), 1 + v3_dot(a, b) + v3_dot(b, c) + v3_dot(c, a));
	v3 nab = v3_cross(a, b), nac = v3_cross(a, c);
	double alpha = atan2(v3_len(v3_cross(nab, nac)), v3_dot(nab, nac));
	v3 cp = v3_norm(v3_madd(c, a, -v3_dot(c, a)));
	if (!(omega > 0) || !isfinite(omega) || !(alpha > 0) || !v3_finite(cp))
		return false;
	t->a = a, t->b = b, t->c_perp = cp;
	t->omega = omega;
	t->alpha = alpha, t->sin_alpha = sin(alpha), t->cos_alpha = cos(alpha);
	t->cos_c = v3_dot(a, b);
	return true;
}

/* Arvo's measure-preserving map of the unit square onto the spherical
 * triangle t (Arvo 1995, "Stratified sampling of spherical triangles"). */
static v3 sph_point(const sph_tri *t, double u1, double u2)
{
	double s = sin(u1 * t->omega - t->alpha), c = cos(u1 * t->omega - t->alpha);
	double u = c - t->cos_alpha, v = s + t->sin_alpha * t->cos_c;
	double q = ((v * c - u * s) * t->cos_alpha - v) / ((v * s + u * c) * t->sin_alpha);
	q = isfinite(q) ? fmax(-1.0, fmin(1.0, q)) : 1.0;
	v3 ch = v3_madd(v3_scale(t->a, q), t->c_perp, sqrt(1 - q * q));
	double z = 1 - u2 * (1 - v3_dot(ch, t->b));
	z = fmax(-1.0, fmin(1.0, z));
	v3 perp = v3_norm(v3_madd(ch, t->b, -v3_dot(ch, t->b)));
	return v3_madd(v3_scale(t->b, z), perp, sqrt(1 - z * z));
}

/* Sets up the spherical triangles of light lm seen from p, clipped to the
 * front of the tangent plane of ng; returns the total solid angle. */
static double sph_setup(stoch_worker *w, const lamp *lm, v3 p, v3 ng, size_t *count)
{
	size_t m = 0;
	double total = 0, dn = v3_dot(ng, p);
	for (size_t k = 0; k < lm->np; k++) {
		int n = (int)(lm->pf[k + 1] - lm->pf[k]);
		int c = poly_clip(lm->pv + lm->pf[k], n, ng, dn, w->clip);
		for (int i = 1; i + 1 < c && m < w->sph_cap; i++) {
			sph_tri *t = &w->sph[m];
			if (sph_make(t, v3_sub(w->clip[0], p), v3_sub(w->clip[i], p), v3_sub(w->clip[i + 1], p)))
				total += t->omega, m++;
		}
	}
	double acc = 0;
	for (size_t i = 0; i < m && total > 0; i++) {
		double share = w->sph[i].omega / total;
		w->sph[i].cdf = acc;
		w->sph[i].inv_share = 1.0 / share;
		acc += share;
	}
	*count = m;
	return total;
}

/* Uniform solid-angle sampling of light lm from point pt: Omega w cos_r per sample. */
static void stoch_shade_solid(stoch_worker *w, const lamp *lm, const shade_point *pt, int n, uint64_t key,
			      stoch_sums *acc)
{
	size_t nt;
	double omega = sph_setup(w, lm, pt->p, pt->ng, &nt);
	if (nt == 0 || !(omega > 0))
		return;
	double h = lm->d - v3_dot(lm->n, pt->p); /* the light plane is at t = h / (n . dir) */
	ray_batch rb;
	batch_start(w, lm, pt, &rb);
	strata st = strata_for(lm, n, false);
	uint64_t k = 0;
	for (int j = 0; j < st.ny; j++) {
		int nj = st.base + (j < st.extra);
		double inv_nj = 1.0 / nj, wk = st.inv_ny * inv_nj, kf = omega * wk, ka = kf / lm->area;
		size_t t = 0;
		for (int i = 0; i < nj; i++, k++) {
			uint64_t r = rng_bits(key, k);
			double u = (i + rng_unit_hi(r)) * inv_nj, v = (j + rng_unit_lo(r)) * st.inv_ny;
			while (t + 1 < nt && u >= w->sph[t + 1].cdf)
				t++;
			double lu = (u - w->sph[t].cdf) * w->sph[t].inv_share;
			v3 dir = sph_point(&w->sph[t], lu < 1 ? lu : 0x1.fffffffffffffp-1, v);
			double cl = v3_dot(lm->n, dir), tl = h / cl;
			if (!(v3_dot(pt->ng, dir) > 0) || !(tl > 0) || !isfinite(tl))
				continue;
			double cs = v3_dot(pt->ns, dir);
			batch_push(w, &rb, v3_scale(dir, tl), cs > 0 ? kf * cs : 0, ka * tl * tl / fabs(cl), acc);
		}
	}
	batch_flush(w, &rb, acc);
}

/* One shadow ray to a point light. */
static void stoch_shade_point_light(stoch_worker *w, const scene_light *l, const shade_point *pt,
				    shade_result *res)
{
	if (!(v3_dot(pt->ng, v3_sub(l->centre, pt->p)) > 0))
		return;
	v3 org = v3_madd(pt->p, pt->ng, w->lift), d = v3_sub(l->centre, org);
	double len = v3_len(d);
	v3 dir = v3_scale(d, 1 / len);
	double tmax = len * STOCH_TMAX;
	uint8_t hit;
	bool blocked = stoch_cast(w, org, w->tmin, &dir, &tmax, 1, &hit) > 0;
	w->st.shadow_rays++;
	w->st.occluded += blocked;
	res->e = blocked ? 0 : res->e_free;
	res->visible = blocked ? 0 : 1;
}

/* True when light lm emits towards p. */
static bool lamp_faces(const lamp *lm, v3 p)
{
	double side = v3_dot(lm->n, p) - lm->d;
	return side > 0 || (lm->two_sided && side < 0);
}

/* The ratio estimator's visibility: illumination-weighted, else the plain share. */
static double ratio_of(const stoch_sums *acc)
{
	if (acc->f_all > 0)
		return acc->e / acc->f_all;
	return acc->traced ? (double)(acc->traced - acc->blocked) / (double)acc->traced : 1.0;
}

/* Estimates the irradiance from light li at one point. */
static void stoch_shade_one(stoch_worker *w, size_t li, const shade_point *pt, shade_result *res)
{
	const scene_light *l = &w->s->lights[li];
	const lamp *lm = &w->lamps[li];
	*res = (shade_result){ 0, 0, 0 };
	if (!v3_finite(pt->p) || !v3_finite(pt->ng) || !v3_finite(pt->ns))
		return;
	res->e_free = light_irradiance_free(l, pt->p, pt->ng, pt->ns);
	if (lm->kind == LAMP_POINT) {
		stoch_shade_point_light(w, l, pt, res);
		return;
	}
	if (lm->kind == LAMP_DARK || !lamp_faces(lm, pt->p))
		return;
	uint64_t key = rng_key(w->o.seed, pt->sample, (uint32_t)li);
	int n = stoch_count(&w->o, lm);
	stoch_sums acc = { 0 };
	if (w->o.estimator == STOCH_AREA)
		stoch_shade_area(w, lm, pt, n, key, &acc);
	else
		stoch_shade_solid(w, lm, pt, n, key, &acc);
	res->e = w->o.estimator == STOCH_RATIO ? res->e_free * ratio_of(&acc) : acc.e;
	res->visible = acc.vis;
	w->st.shadow_rays += acc.traced;
	w->st.occluded += acc.blocked;
}

/* Estimates, for light li and every point of group g, the irradiance into out[0 .. g->count). */
int stoch_shade_group(stoch_worker *w, size_t li, const shade_group *g, const shade_point *pts,
		      shade_result *out)
{
	if (!w || !g || li >= w->s->nlights)
		return -1;
	double t0 = stoch_now();
	for (size_t i = 0; i < g->count; i++)
		stoch_shade_one(w, li, &pts[g->first + i], &out[i]);
	w->st.time_trace += stoch_now() - t0;
	return 0;
}
