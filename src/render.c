/* render.c: one render of a scene into an image. The image is cut into tiles;
 * a thread takes a whole tile: it traces the tile's primary samples, groups the
 * hit points by receiver plane, shades each group with each light through the
 * integrator of the mode, and writes the tile's pixels. Tiles are independent,
 * so the output does not depend on the number of threads. */
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bvh.h"
#include "camera.h"
#include "light.h"
#include "pool.h"
#include "render.h"
#include "status.h"

#define RENDER_MAX_SAMPLES ((uint64_t)1 << 28)

/* A hit point before grouping, with the key of its receiver plane. */
typedef struct render_key {
	int64_t q[4];     /* quantised canonical plane (normal, offset) */
	uint32_t slot;    /* index of the sample within the tile */
	uint32_t point;   /* index into the thread's point array */
} render_key;

/* Per-sample accumulators of one tile. */
typedef struct render_acc {
	float rgb[3];
	double e, e_free;  /* luminance-weighted direct irradiance, for V */
	float albedo[3];
	float normal[3];
	float depth;
	bool hit;
} render_acc;

/* Scratch memory of one thread. */
typedef struct render_thread {
	exact_worker *ex;
	stoch_worker *st;
	shade_point *pts;
	render_key *keys;
	shade_point *sorted;
	shade_result *res;
	render_acc *acc;
	size_t cap;
	uint64_t groups, points;
} render_thread;

/* What all threads share during one render. */
typedef struct render_ctx {
	const scene *s;
	const render_opts *o;
	const bvh *b;
	cam c;
	img *im;
	double scale; /* scene magnitude, for tolerances */
	int tiles_x, tiles_y;
	render_thread *th;
	size_t *order; /* the tiles in the order threads take them: costliest first */
	double *cost;  /* each tile's estimated cost */
	topo *topo; /* exact mode: the analysis of the objects, shared by the threads */
	atomic_size_t done;
} render_ctx;

/* Seconds on a monotonic clock. */
static double render_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Processor seconds of the whole process, every thread. */
static double render_cpu_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Default options (1280x720, exact, one sample per pixel, all cores). */
render_opts render_defaults(void)
{
	render_opts o = { 0 };
	o.width = 1280;
	o.height = 720;
	o.aa = 1;
	o.threads = pool_cpu_count();
	o.tile = 32;
	o.mode = RENDER_EXACT;
	o.light_model = RENDER_LIGHT_PHYSICAL;
	o.stoch.estimator = STOCH_AREA;
	o.channels = IMG_RGB | IMG_VIS | IMG_ALBEDO | IMG_NORMAL | IMG_DEPTH;
	return o;
}

/* Luminance weight of an RGB colour (Rec. 709). */
static double render_luma(const float *c)
{
	return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

/* Grows the thread's arrays to hold n samples. */
static int render_thread_reserve(render_thread *t, size_t n)
{
	if (n <= t->cap)
		return 0;
	free(t->pts), free(t->keys), free(t->sorted), free(t->res), free(t->acc);
	t->pts = malloc(n * sizeof *t->pts);
	t->keys = malloc(n * sizeof *t->keys);
	t->sorted = malloc(n * sizeof *t->sorted);
	t->res = malloc(n * sizeof *t->res);
	t->acc = malloc(n * sizeof *t->acc);
	t->cap = t->pts && t->keys && t->sorted && t->res && t->acc ? n : 0;
	return t->cap ? 0 : -1;
}

/* The canonical plane of triangle tri: unit normal with its largest component
 * positive, and offset. */
static void render_tri_plane(const scene *s, uint32_t tri, v3 *n, double *d)
{
	const scene_tri *t = &s->tris[tri];
	v3 a = s->pos[t->v[0]], b = s->pos[t->v[1]], c = s->pos[t->v[2]];
	v3 m = v3_norm(v3_cross(v3_sub(b, a), v3_sub(c, a)));
	double ax = fabs(m.x), ay = fabs(m.y), az = fabs(m.z);
	double big = ax >= ay && ax >= az ? m.x : ay >= az ? m.y : m.z;
	if (big < 0)
		m = v3_neg(m);
	*n = m;
	*d = v3_dot(m, a);
}

/* Fills the key of a point from its triangle's canonical plane. */
static void render_key_of(const render_ctx *c, uint32_t tri, render_key *k)
{
	v3 n;
	double d;
	render_tri_plane(c->s, tri, &n, &d);
	const double qn = 16777216.0, qd = qn / c->scale;
	k->q[0] = llround(n.x * qn);
	k->q[1] = llround(n.y * qn);
	k->q[2] = llround(n.z * qn);
	k->q[3] = llround(d * qd);
}

/* Orders keys by plane, then by sample (coherent order within a group). */
static int render_key_cmp(const void *pa, const void *pb)
{
	const render_key *a = pa, *b = pb;
	for (int i = 0; i < 4; i++)
		if (a->q[i] != b->q[i])
			return a->q[i] < b->q[i] ? -1 : 1;
	return a->slot < b->slot ? -1 : a->slot > b->slot;
}

/* A 32-bit hash of a plane key (the group's plane id, for seeding). */
static uint32_t render_key_hash(const render_key *k)
{
	uint64_t h = 0x9E3779B97F4A7C15ull;
	for (int i = 0; i < 4; i++) {
		h ^= (uint64_t)k->q[i];
		h *= 0xBF58476D1CE4E5B9ull;
		h ^= h >> 31;
	}
	return (uint32_t)(h ^ (h >> 32));
}

/* The shading normal of a hit: interpolated vertex normals, or ng. */
static v3 render_shading_normal(const scene *s, const bvh_hit *h, v3 ng)
{
	const scene_tri *t = &s->tris[h->tri];
	if (!(t->flags & SCENE_TRI_SMOOTH) || t->n[0] == SCENE_NONE)
		return ng;
	v3 n = v3_scale(s->nrm[t->n[0]], 1 - h->u - h->v);
	n = v3_madd(n, s->nrm[t->n[1]], h->u);
	n = v3_madd(n, s->nrm[t->n[2]], h->v);
	n = v3_norm(n);
	if (!v3_finite(n) || v3_dot(n, n) == 0)
		return ng;
	return v3_dot(n, ng) < 0 ? v3_neg(n) : n;
}

/* Primary samples traced together: rays from one origin (the camera's) in a packet. */
#define RENDER_BATCH 16

/* One primary sample of a batch: where it is and its ray's direction. */
typedef struct render_sample {
	int px, py, sub;
	uint32_t slot;
	v3 org, dir;
} render_sample;

/* Records the hit h of sample q's ray (or nothing on a miss) as a point of the tile. */
static void render_record(render_ctx *c, render_thread *t, const render_sample *q, bool found,
			  const bvh_hit *hp, size_t *npts)
{
	const render_opts *o = c->o;
	render_acc *a = &t->acc[q->slot];
	memset(a, 0, sizeof *a);
	a->depth = INFINITY;
	if (!found)
		return;
	bvh_hit h = *hp;
	v3 n;
	double d;
	render_tri_plane(c->s, h.tri, &n, &d);
	if (v3_dot(n, q->dir) > 0)
		n = v3_neg(n), d = -d;
	v3 p = v3_madd(q->org, q->dir, h.t);
	shade_point *sp = &t->pts[*npts];
	sp->p = v3_madd(p, n, d - v3_dot(n, p));
	sp->ng = n;
	sp->ns = render_shading_normal(c->s, &h, n);
	sp->tri = h.tri;
	sp->sample = (uint32_t)(((uint64_t)q->py * (uint64_t)o->width + (uint64_t)q->px) * (uint64_t)(o->aa * o->aa) +
				(uint64_t)q->sub);
	a->hit = true;
	a->depth = (float)(h.t * v3_len(q->dir));
	render_key_of(c, h.tri, &t->keys[*npts]);
	t->keys[*npts].slot = q->slot;
	t->keys[*npts].point = (uint32_t)*npts;
	(*npts)++;
}

/* Traces the batch's primary rays (a packet when they share an origin) and records their hits. */
static void render_trace_batch(render_ctx *c, render_thread *t, const render_sample *q, int n, size_t *npts)
{
	v3 dirs[RENDER_BATCH] = { { 0, 0, 0 } };
	double tmax[RENDER_BATCH] = { 0 };
	bvh_hit hits[RENDER_BATCH];
	uint8_t found[RENDER_BATCH] = { 0 };
	bool shared = true;
	for (int i = 0; i < n; i++) {
		dirs[i] = q[i].dir, tmax[i] = INFINITY;
		shared &= memcmp(&q[i].org, &q[0].org, sizeof q[0].org) == 0;
	}
	if (shared) {
		bvh_closest_shared(c->b, q[0].org, 0, dirs, tmax, n, hits, found);
	} else {
		for (int i = 0; i < n; i++) {
			bvh_ray r = { q[i].org, q[i].dir, 0, INFINITY };
			found[i] = bvh_closest(c->b, &r, &hits[i]);
		}
	}
	for (int i = 0; i < n; i++)
		render_record(c, t, &q[i], found[i], &hits[i], npts);
}

/* Adds primary sample sub of pixel (px, py) to the batch, tracing the batch when full. */
static void render_trace_sample(render_ctx *c, render_thread *t, int px, int py, int sub, uint32_t slot,
				render_sample *batch, int *nb, size_t *npts)
{
	const render_opts *o = c->o;
	double fx = px + ((sub % o->aa) + 0.5) / o->aa, fy = py + ((sub / o->aa) + 0.5) / o->aa;
	render_sample *q = &batch[(*nb)++];
	q->px = px, q->py = py, q->sub = sub, q->slot = slot;
	cam_ray(&c->c, fx, fy, &q->org, &q->dir);
	if (*nb == RENDER_BATCH) {
		render_trace_batch(c, t, batch, *nb, npts);
		*nb = 0;
	}
}

/* Shades one group with one light as if nothing blocked it: the unshadowed
 * mode, and a shadowless light in every mode (fully visible, so V counts it
 * as unoccluded). */
static void render_shade_free(render_ctx *c, render_thread *t, size_t li, const shade_group *g)
{
	for (size_t i = 0; i < g->count; i++) {
		const shade_point *p = &t->sorted[g->first + i];
		double e = light_irradiance_free(&c->s->lights[li], p->p, p->ng, p->ns);
		t->res[i] = (shade_result){ e, e, 1.0 };
	}
}

/* Shades one group of points with one light through the mode's integrator. */
static int render_shade_group(render_ctx *c, render_thread *t, size_t li, const shade_group *g)
{
	if (c->s->lights[li].shadowless) {
		render_shade_free(c, t, li, g);
		return 0;
	}
	switch (c->o->mode) {
	case RENDER_EXACT:
		return exact_shade_group(t->ex, li, g, t->sorted, t->res);
	case RENDER_STOCHASTIC:
		return stoch_shade_group(t->st, li, g, t->sorted, t->res);
	case RENDER_UNSHADOWED:
		render_shade_free(c, t, li, g);
		return 0;
	}
	return -1;
}

/* POV-Ray's attenuation of a light at distance d (fade_distance, fade_power). */
static double render_pov_fade(const scene_light *l, double d)
{
	if (l->fade_distance <= 0 || l->fade_power <= 0)
		return 1.0;
	return 2.0 / (1.0 + pow(d / l->fade_distance, l->fade_power));
}

/* The irradiance-like factor of POV-Ray's light model at p: cosine towards the
 * light's centre, no emitter cosine, no falloff but fading, times the visible
 * fraction of the light. */
static double render_pov_factor(const scene_light *l, const shade_point *p, const shade_result *r)
{
	v3 to = v3_sub(l->centre, p->p);
	double d = v3_len(to);
	if (d <= 0)
		return 0;
	double c = v3_dot(p->ns, to) / d;
	return c > 0 ? c * render_pov_fade(l, d) * r->visible : 0.0;
}

/* Adds one light's results for a group into the samples' accumulators. */
static void render_accumulate(render_ctx *c, render_thread *t, size_t li, const shade_group *g)
{
	const scene_light *l = &c->s->lights[li];
	double w = render_luma(l->color);
	bool pov = c->o->light_model == RENDER_LIGHT_POVRAY;
	for (size_t i = 0; i < g->count; i++) {
		const render_key *k = &t->keys[g->first + i];
		const shade_point *p = &t->sorted[g->first + i];
		const scene_material *m = &c->s->materials[c->s->tris[p->tri].material];
		render_acc *a = &t->acc[k->slot];
		double e = pov ? render_pov_factor(l, p, &t->res[i]) : t->res[i].e / V3_PI;
		for (int ch = 0; ch < 3; ch++)
			a->rgb[ch] += (float)(m->pigment[ch] * m->diffuse * l->color[ch] * e);
		a->e += w * t->res[i].e;
		a->e_free += w * t->res[i].e_free;
	}
}

/* Groups the tile's points by plane and shades every group with every light. */
static int render_shade_tile(render_ctx *c, render_thread *t, size_t npts)
{
	qsort(t->keys, npts, sizeof *t->keys, render_key_cmp);
	for (size_t i = 0; i < npts; i++)
		t->sorted[i] = t->pts[t->keys[i].point];
	for (size_t first = 0, last; first < npts; first = last) {
		for (last = first + 1; last < npts && !memcmp(t->keys[last].q, t->keys[first].q, sizeof t->keys[first].q); last++)
			;
		const shade_point *p0 = &t->sorted[first];
		shade_group g = { .n = p0->ng, .d = v3_dot(p0->ng, p0->p), .first = first, .count = last - first,
				  .plane = render_key_hash(&t->keys[first]) };
		for (size_t li = 0; li < c->s->nlights; li++) {
			if (render_shade_group(c, t, li, &g) != 0)
				return -1;
			render_accumulate(c, t, li, &g);
		}
		t->groups++;
	}
	t->points += npts;
	return 0;
}

/* Adds ambient light and emission (POV-Ray 3.7's finish emission: the
 * pigment times it, not scaled by ambient_light) and the per-point channels
 * of the tile's hits. */
static void render_surface_channels(render_ctx *c, render_thread *t, size_t npts)
{
	const scene *s = c->s;
	for (size_t i = 0; i < npts; i++) {
		const shade_point *p = &t->sorted[i];
		render_acc *a = &t->acc[t->keys[i].slot];
		const scene_material *m = &s->materials[s->tris[p->tri].material];
		for (int ch = 0; ch < 3; ch++) {
			a->rgb[ch] += m->pigment[ch] * m->ambient * s->ambient_light[ch];
			a->rgb[ch] += m->pigment[ch] * m->emission[ch];
			a->albedo[ch] = m->pigment[ch] * m->diffuse;
		}
		a->normal[0] = (float)p->ns.x, a->normal[1] = (float)p->ns.y, a->normal[2] = (float)p->ns.z;
	}
}

/* Box-filters the samples of pixel (x, y) of the tile into the image. */
static void render_store_pixel(render_ctx *c, const render_acc *a, int n, int x, int y)
{
	img *im = c->im;
	size_t px = (size_t)y * (size_t)im->width + (size_t)x;
	float rgb[3] = { 0, 0, 0 }, alb[3] = { 0, 0, 0 }, nrm[3] = { 0, 0, 0 }, depth = INFINITY;
	double vis = 0;
	for (int k = 0; k < n; k++) {
		for (int ch = 0; ch < 3; ch++) {
			rgb[ch] += a[k].hit ? a[k].rgb[ch] : c->s->background[ch];
			alb[ch] += a[k].albedo[ch];
			nrm[ch] += a[k].normal[ch];
		}
		vis += a[k].e_free > 0 ? a[k].e / a[k].e_free : 1.0;
		if (a[k].hit && a[k].depth < depth)
			depth = a[k].depth;
	}
	for (int ch = 0; ch < 3; ch++) {
		if (im->rgb)
			im->rgb[3 * px + ch] = rgb[ch] / (float)n;
		if (im->albedo)
			im->albedo[3 * px + ch] = alb[ch] / (float)n;
	}
	double nl = sqrt((double)nrm[0] * nrm[0] + (double)nrm[1] * nrm[1] + (double)nrm[2] * nrm[2]);
	if (im->normal)
		for (int ch = 0; ch < 3; ch++)
			im->normal[3 * px + ch] = nl > 0 ? (float)(nrm[ch] / nl) : 0.0f;
	if (im->vis)
		im->vis[px] = (float)(vis / n);
	if (im->depth)
		im->depth[px] = depth;
}

/* Probe points per tile side for the cost estimate. */
#define RENDER_PROBE 4
/* Most area lights the estimate looks at, and most vertices of each. */
#define RENDER_PROBE_LIGHTS 4
#define RENDER_PROBE_VERTS 8
/* How much more a probe point in a penumbra is reckoned to cost than a lit or hidden one. */
#define RENDER_PENUMBRA_COST 20.0

/* Whether the segment from p towards light point x is blocked. */
static bool render_probe_blocked(const render_ctx *c, v3 p, v3 x)
{
	bvh_ray r = { p, v3_sub(x, p), 1e-6, 1 - 1e-6 };
	return bvh_occluded(c->b, &r);
}

/* True when the light's vertices and centre do not all agree on being seen from p. */
static bool render_probe_penumbra(const render_ctx *c, const scene_light *l, v3 p)
{
	bool hidden = render_probe_blocked(c, p, l->centre);
	size_t nv = l->nverts < RENDER_PROBE_VERTS ? l->nverts : RENDER_PROBE_VERTS;
	for (size_t k = 0; k < nv; k++)
		if (render_probe_blocked(c, p, l->verts[k]) != hidden)
			return true;
	return false;
}

/* Estimates what tile `job` costs from a few probe points: those that hit
 * something, and more for those in some light's penumbra (the pool's job
 * function of the first phase). */
static int render_estimate_tile(void *ctx, int thread, size_t job)
{
	(void)thread;
	render_ctx *c = ctx;
	const render_opts *o = c->o;
	int tx = (int)(job % (size_t)c->tiles_x), ty = (int)(job / (size_t)c->tiles_x);
	int x0 = tx * o->tile, y0 = ty * o->tile;
	int w = (x0 + o->tile < o->width ? o->tile : o->width - x0), h = (y0 + o->tile < o->height ? o->tile : o->height - y0);
	double cost = 1;
	for (int j = 0; j < RENDER_PROBE; j++)
		for (int i = 0; i < RENDER_PROBE; i++) {
			v3 org, dir;
			cam_ray(&c->c, x0 + (i + 0.5) * w / RENDER_PROBE, y0 + (j + 0.5) * h / RENDER_PROBE, &org, &dir);
			bvh_ray r = { org, dir, 0, INFINITY };
			bvh_hit hit;
			if (!bvh_closest(c->b, &r, &hit))
				continue;
			v3 p = v3_madd(org, dir, hit.t);
			cost += 1;
			for (size_t li = 0, n = 0; li < c->s->nlights && n < RENDER_PROBE_LIGHTS; li++) {
				const scene_light *l = &c->s->lights[li];
				if (l->kind == SCENE_LIGHT_POINT || l->nverts < 3 || l->shadowless)
					continue;
				n++;
				cost += render_probe_penumbra(c, l, p) ? RENDER_PENUMBRA_COST : 0;
			}
		}
	c->cost[job] = cost;
	return 0;
}

/* Orders tiles by estimated cost, costliest first (ties by position). */
static int render_cost_cmp(const void *pa, const void *pb, const double *cost)
{
	size_t a = *(const size_t *)pa, b = *(const size_t *)pb;
	if (cost[a] != cost[b])
		return cost[a] > cost[b] ? -1 : 1;
	return (a > b) - (a < b);
}

/* Sorts tile indices by cost with a merge sort (qsort takes no context in C11). */
static void render_sort_tiles(size_t *ids, size_t *tmp, size_t n, const double *cost)
{
	if (n < 2)
		return;
	size_t h = n / 2;
	render_sort_tiles(ids, tmp, h, cost);
	render_sort_tiles(ids + h, tmp, n - h, cost);
	size_t i = 0, j = h, k = 0;
	while (i < h && j < n)
		tmp[k++] = render_cost_cmp(&ids[j], &ids[i], cost) < 0 ? ids[j++] : ids[i++];
	while (i < h)
		tmp[k++] = ids[i++];
	while (j < n)
		tmp[k++] = ids[j++];
	memcpy(ids, tmp, n * sizeof *ids);
}

/* The order in which threads take the tiles: the costliest first, so that
 * no long tile is left for one thread at the end (the image does not depend
 * on it). Returns 0, or a pool error. */
static int render_order_tiles(render_ctx *c, int nth, size_t ntiles)
{
	c->order = malloc(ntiles * sizeof *c->order);
	c->cost = malloc(ntiles * sizeof *c->cost);
	size_t *tmp = malloc(ntiles * sizeof *tmp);
	int rc = c->order && c->cost && tmp ? 0 : PN_EXIT_RESOURCE;
	for (size_t k = 0; rc == 0 && k < ntiles; k++)
		c->order[k] = k;
	if (rc == 0 && nth > 1)
		rc = pool_run(nth, ntiles, render_estimate_tile, c);
	if (rc == 0 && nth > 1)
		render_sort_tiles(c->order, tmp, ntiles, c->cost);
	free(tmp);
	return rc;
}

/* Renders the tile at position `at` of the order: the pool's job function. */
static int render_tile(void *ctx, int thread, size_t at)
{
	render_ctx *c = ctx;
	render_thread *t = &c->th[thread];
	const render_opts *o = c->o;
	if (o->cancel && *o->cancel)
		return PN_EXIT_INTERRUPTED;
	size_t job = c->order[at];
	int tx = (int)(job % (size_t)c->tiles_x), ty = (int)(job / (size_t)c->tiles_x);
	int x0 = tx * o->tile, y0 = ty * o->tile;
	int x1 = x0 + o->tile < o->width ? x0 + o->tile : o->width;
	int y1 = y0 + o->tile < o->height ? y0 + o->tile : o->height;
	int spp = o->aa * o->aa;
	size_t nslots = (size_t)(x1 - x0) * (size_t)(y1 - y0) * (size_t)spp, npts = 0;
	if (render_thread_reserve(t, nslots) != 0)
		return PN_EXIT_RESOURCE;
	uint32_t slot = 0;
	render_sample batch[RENDER_BATCH];
	int nb = 0;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++)
			for (int sub = 0; sub < spp; sub++)
				render_trace_sample(c, t, x, y, sub, slot++, batch, &nb, &npts);
	if (nb > 0)
		render_trace_batch(c, t, batch, nb, &npts);
	if (render_shade_tile(c, t, npts) != 0)
		return PN_EXIT_RESOURCE;
	render_surface_channels(c, t, npts);
	slot = 0;
	for (int y = y0; y < y1; y++)
		for (int x = x0; x < x1; x++, slot += (uint32_t)spp)
			render_store_pixel(c, &t->acc[slot], spp, x, y);
	size_t done = atomic_fetch_add(&c->done, 1) + 1;
	if (o->progress)
		o->progress(o->progress_ctx, done, (size_t)c->tiles_x * (size_t)c->tiles_y);
	return 0;
}

/* Checks the options against the documented limits before any allocation. */
int render_check_opts(const render_opts *o, char *err, size_t errlen)
{
	if (!img_size_ok(o->width, o->height)) {
		snprintf(err, errlen, "image size %dx%d is outside the limits (1..%d on each side, %ld pixels)",
			 o->width, o->height, IMG_MAX_SIDE, (long)IMG_MAX_PIXELS);
		return PN_EXIT_USAGE;
	}
	if (o->aa < 1 || o->aa > 16) {
		snprintf(err, errlen, "--aa %d is outside 1..16", o->aa);
		return PN_EXIT_USAGE;
	}
	uint64_t n = (uint64_t)o->width * (uint64_t)o->height * (uint64_t)(o->aa * o->aa);
	if (n > RENDER_MAX_SAMPLES) {
		snprintf(err, errlen, "%dx%d pixels with %dx%d samples each is more than the limit of %llu samples",
			 o->width, o->height, o->aa, o->aa, (unsigned long long)RENDER_MAX_SAMPLES);
		return PN_EXIT_RESOURCE;
	}
	if (o->tile < 1 || o->tile > 4096) {
		snprintf(err, errlen, "tile size %d is outside 1..4096", o->tile);
		return PN_EXIT_USAGE;
	}
	return 0;
}

/* A magnitude of the scene for tolerances: the largest coordinate of its bounds. */
static double render_scene_scale(const scene *s)
{
	v3 lo, hi;
	double m = 1.0;
	if (scene_bounds(s, &lo, &hi))
		m = fmax(m, fmax(v3_maxabs(lo), v3_maxabs(hi)));
	return m;
}

/* The primary sample whose trees --trace-queries follows. */
static uint32_t render_trace_target(const render_opts *o)
{
	return (uint32_t)(((uint64_t)o->trace_y * (uint64_t)o->width + (uint64_t)o->trace_x) * (uint64_t)(o->aa * o->aa));
}

/* Creates the per-thread workers of the mode. */
static int render_threads_new(render_ctx *c, int n)
{
	c->th = calloc((size_t)n, sizeof *c->th);
	if (!c->th || (c->o->mode == RENDER_EXACT && !(c->topo = topo_new(c->s))))
		return -1;
	for (int i = 0; i < n; i++) {
		if (c->o->mode == RENDER_EXACT && !(c->th[i].ex = exact_worker_new(c->s, c->b, c->o->seed, c->topo)))
			return -1;
		if (c->th[i].ex && c->o->trace)
			exact_worker_trace(c->th[i].ex, render_trace_target(c->o), c->o->trace);
		if (c->o->mode == RENDER_STOCHASTIC && !(c->th[i].st = stoch_worker_new(c->s, c->b, &c->o->stoch)))
			return -1;
	}
	return 0;
}

/* Frees the per-thread workers, adding their counters into st. */
static void render_threads_free(render_ctx *c, int n, render_stats *st)
{
	if (!c->th)
		return;
	for (int i = 0; i < n; i++) {
		render_thread *t = &c->th[i];
		if (t->ex)
			exact_stats_add(t->ex, &st->exact), exact_worker_free(t->ex);
		if (t->st)
			stoch_stats_add(t->st, &st->stoch), stoch_worker_free(t->st);
		st->groups += t->groups;
		st->points += t->points;
		free(t->pts), free(t->keys), free(t->sorted), free(t->res), free(t->acc);
	}
	free(c->th);
	topo_free(c->topo);
}

/* Renders s into a new image *out. */
int render_image(const scene *s, const render_opts *o, img **out, render_stats *st,
		 char *err, size_t errlen)
{
	render_stats local;
	if (!st)
		st = &local;
	memset(st, 0, sizeof *st);
	*out = NULL;
	int rc = render_check_opts(o, err, errlen);
	if (rc)
		return rc;
	render_ctx c = { .s = s, .o = o };
	if (cam_init(&c.c, &s->camera, o->width, o->height, err, errlen) != 0)
		return PN_EXIT_SCENE;
	double t0 = render_now();
	bvh *b = bvh_build(s, o->threads);
	if (!b) {
		snprintf(err, errlen, "out of memory building the BVH of %zu triangles", s->ntris);
		return PN_EXIT_RESOURCE;
	}
	st->time_bvh = render_now() - t0;
	st->bvh_nodes = bvh_node_count(b);
	st->bvh_bytes = bvh_memory(b);
	c.b = b;
	c.scale = render_scene_scale(s);
	c.im = img_new(o->width, o->height, o->channels);
	c.tiles_x = (o->width + o->tile - 1) / o->tile;
	c.tiles_y = (o->height + o->tile - 1) / o->tile;
	atomic_init(&c.done, 0);
	int nth = o->threads < 1 ? 1 : o->threads;
	rc = PN_EXIT_RESOURCE;
	snprintf(err, errlen, "out of memory");
	if (c.im && render_threads_new(&c, nth) == 0) {
		double t1 = render_now(), c1 = render_cpu_now();
		size_t ntiles = (size_t)c.tiles_x * (size_t)c.tiles_y;
		rc = render_order_tiles(&c, nth, ntiles);
		if (rc == 0)
			rc = pool_run(nth, ntiles, render_tile, &c);
		st->time_render = render_now() - t1;
		st->cpu_render = render_cpu_now() - c1;
		if (rc == PN_EXIT_INTERRUPTED)
			snprintf(err, errlen, "interrupted");
		else if (rc != 0)
			rc = PN_EXIT_RESOURCE;
	}
	render_threads_free(&c, nth, st);
	free(c.order);
	free(c.cost);
	st->tiles = (uint64_t)c.tiles_x * (uint64_t)c.tiles_y;
	st->samples = (uint64_t)o->width * (uint64_t)o->height * (uint64_t)(o->aa * o->aa);
	bvh_free(b);
	if (rc != 0) {
		img_free(c.im);
		return rc;
	}
	err[0] = 0;
	*out = c.im;
	return PN_EXIT_OK;
}
