/* exact.c: the exact soft-shadow integrator: for a group of receiving points
 * and a light, per convex part of the light and side it emits to: L', the
 * shaft and its occluders, a lazy BSP, and for every point in order the
 * visible fragments of L' integrated with Lambert's formula. */
#include "exact.h"

#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "convex.h"
#include "lazyvis.h"
#include "polygon.h"
#include "rng.h"
#include "shaft.h"

/* Shading normals closer than this (1 - cos) to the receiver's normal count as flat. */
#define EXACT_FLAT 1e-12
/* A pass whose shaft holds more occluders than this is split in two (light
 * or points)... (the three split constants were chosen by measuring
 * renders at 1280x720 of trex, sponza, conference, soda and default; each
 * may be set with -D for such experiments) */
#ifndef EXACT_SPLIT_OCC
#define EXACT_SPLIT_OCC 128
#endif
/* ... at most this many times over. */
#ifndef EXACT_SPLIT_DEPTH
#define EXACT_SPLIT_DEPTH 6
#endif
/* A split halves the light rather than the points only when L' is this many
 * times wider than the points: halving the points halves each tree's
 * queries, halving the light makes every point query two trees. */
#ifndef EXACT_SPLIT_LIGHT_RATIO
#define EXACT_SPLIT_LIGHT_RATIO 24
#endif

struct exact_worker {
	const scene *s;
	const bvh *b;
	uint64_t seed;
	double scene_scale;
	shaft sh;
	lv_tree *tree;
	cvx_set *cvx;        /* the scene's closed convex primitives, found on demand */
	topo *own_topo;      /* the object analysis, when not shared with other workers */
	uint32_t umbra;      /* the primitive that hid all of L' from the pass's last split query */
	bool last_hidden;    /* the pass's last query found all of L' hidden */
	uint32_t *idx;       /* the points of the current pass */
	size_t idx_cap;
	v3 *buf;             /* fragment vertices in 3D, twice: before and after a clip */
	size_t buf_cap;
	exact_stats st;
	FILE *trace;           /* --trace-queries */
	uint32_t trace_sample;
	uint64_t trace_pass;   /* passes traced so far */
	size_t trace_light;    /* the light of the current job */
};

/* Seconds of a monotonic clock. */
static double exact_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A per-thread worker over scene s and hierarchy b. */
exact_worker *exact_worker_new(const scene *s, const bvh *b, uint64_t seed, topo *shared)
{
	exact_worker *w = calloc(1, sizeof *w);
	if (!w)
		return NULL;
	w->s = s;
	w->b = b;
	w->seed = seed;
	v3 lo, hi;
	w->scene_scale = scene_bounds(s, &lo, &hi) ? fmax(v3_maxabs(lo), v3_maxabs(hi)) : 1;
	if (!(w->scene_scale > 0))
		w->scene_scale = 1;
	shaft_init(&w->sh);
	w->tree = lv_new();
	w->cvx = cvx_new(s);
	w->own_topo = shared ? NULL : topo_new(s);
	w->sh.topo = shared ? shared : w->own_topo;
	if (!w->tree || !w->cvx || !w->sh.topo) {
		lv_free(w->tree);
		cvx_free(w->cvx);
		topo_free(w->own_topo);
		free(w);
		return NULL;
	}
	return w;
}

/* Traces the queries of the passes that serve one primary sample. */
void exact_worker_trace(exact_worker *w, uint32_t sample, FILE *out)
{
	w->trace = out;
	w->trace_sample = sample;
}

/* True when the pass of points idx[0..n) holds the traced sample. */
static bool exact_traced(const exact_worker *w, const shade_point *pts, const uint32_t *idx, size_t n)
{
	if (!w->trace)
		return false;
	for (size_t k = 0; k < n; k++)
		if (pts[idx[k]].sample == w->trace_sample)
			return true;
	return false;
}

/* Frees a worker and its pools. */
void exact_worker_free(exact_worker *w)
{
	if (!w)
		return;
	shaft_free(&w->sh);
	lv_free(w->tree);
	cvx_free(w->cvx);
	topo_free(w->own_topo);
	free(w->idx);
	free(w->buf);
	free(w);
}

/* Adds the worker's counters into *acc. */
void exact_stats_add(const exact_worker *w, exact_stats *acc)
{
	const exact_stats *s = &w->st;
	acc->groups += s->groups;
	acc->occluders_sum += s->occluders_sum;
	acc->inner_sum += s->inner_sum;
	acc->occluders_max = s->occluders_max > acc->occluders_max ? s->occluders_max : acc->occluders_max;
	acc->nodes_sum += s->nodes_sum;
	acc->nodes_max = s->nodes_max > acc->nodes_max ? s->nodes_max : acc->nodes_max;
	acc->queries += s->queries;
	acc->segment_tests += s->segment_tests;
	acc->convex_umbrae += s->convex_umbrae;
	acc->fragments += s->fragments;
	acc->peak_tree_bytes = s->peak_tree_bytes > acc->peak_tree_bytes ? s->peak_tree_bytes : acc->peak_tree_bytes;
	acc->time_cull += s->time_cull;
	acc->time_query += s->time_query;
}

/* Makes room for 2 * (n + 1) vertices in the worker's 3D buffer. */
static bool exact_reserve_buf(exact_worker *w, size_t n)
{
	size_t need = 2 * (n + 1);
	if (need <= w->buf_cap)
		return true;
	size_t c = w->buf_cap ? w->buf_cap : 64;
	while (c < need)
		c *= 2;
	v3 *p = realloc(w->buf, c * sizeof *p);
	if (!p)
		return false;
	w->buf = p;
	w->buf_cap = c;
	return true;
}

/* Lambert irradiance at p (normal ns) of the light-plane polygon v[0..n),
 * clipped to the front of p's shading plane unless flat. */
static double exact_irradiance(exact_worker *w, const lv_pt *v, int n, v3 p, v3 ns, bool flat)
{
	if (!exact_reserve_buf(w, (size_t)n))
		return 0;
	v3 *a = w->buf, *b = w->buf + n + 1;
	for (int i = 0; i < n; i++)
		a[i] = v3_make(v[i].u, v[i].v, 0);
	if (!flat) {
		n = poly_clip(a, n, ns, v3_dot(ns, p), b);
		a = b;
	}
	return n >= 3 ? poly_irradiance(a, n, p, ns) : 0;
}

/* Shoelace area of a light-plane polygon. */
static double exact_area(const lv_pt *v, int n)
{
	double s = 0;
	for (int i = 0, j = n - 1; i < n; j = i++)
		s += (v[j].u - v[0].u) * (v[i].v - v[0].v) - (v[i].u - v[0].u) * (v[j].v - v[0].v);
	return 0.5 * s;
}

/* Irradiance and visible area of one query's result: the visible fragments,
 * or L' minus the hidden ones when those are fewer. */
static void exact_integrate(exact_worker *w, const lv_result *r, const lv_pt *light, int nlight,
			    v3 p, v3 ns, bool flat, double e_free, double *e, double *area)
{
	bool by_hidden = r->nfrags - r->nvisible < r->nvisible;
	double se = 0, sa = 0;
	for (size_t k = 0; k < r->nfrags; k++) {
		const lv_frag *f = &r->frags[k];
		if ((f->visible != 0) == by_hidden)
			continue;
		se += exact_irradiance(w, r->pts + f->first, f->n, p, ns, flat);
		sa += exact_area(r->pts + f->first, f->n);
	}
	if (by_hidden) {
		se = e_free - se;
		sa = exact_area(light, nlight) - sa;
	}
	*e = fmax(0.0, se);
	*area = fmax(0.0, sa);
}

/* The random stream of one pass: from the seed, the group (plane, first point), light, part and side. */
static uint64_t exact_key(const exact_worker *w, const shade_group *g, const shade_point *pts,
			  size_t li, size_t part, int side)
{
	uint64_t k = rng_mix(w->seed ^ rng_mix(((uint64_t)li << 33) ^ ((uint64_t)part << 1) ^ (uint64_t)(side < 0)));
	return rng_key(k, g->plane, pts[g->first].sample);
}

/* The segment test of the lazy tree's uniform cells, through the BVH. */
static bool exact_blocked(void *ctx, v3 p, double u, double v, uint32_t *hint)
{
	exact_worker *w = ctx;
	w->st.segment_tests++;
	return shaft_segment_blocked(&w->sh, w->s, w->b, p, u, v, hint);
}

/* Remembers, after a query that found all of L' hidden only in pieces, the
 * convex primitive (if any) that blocks the line to L''s centre, to try it
 * on the next points first. Returns 0, -1 when out of memory. */
static int exact_note_umbra(exact_worker *w, v3 p, const lv_pt *light, int n)
{
	lv_pt c = { 0, 0 };
	for (int i = 0; i < n; i++)
		c.u += light[i].u / n, c.v += light[i].v / n;
	uint32_t hint = 0;
	w->umbra = CVX_NONE;
	if (!shaft_segment_blocked(&w->sh, w->s, w->b, p, c.u, c.v, &hint) || hint == 0)
		return 0;
	return cvx_of(w->cvx, hint - 1, &w->umbra);
}

/* Filters L' from point p through the pass's tree into r; *hidden when all
 * of it is hidden. Right after a hidden point, the convex primitive that hid
 * it is tried first: when it hides all of L' from p too, the tree is not
 * walked (r->whole = -1). Returns 0, -1 when out of memory. */
static int exact_query(exact_worker *w, v3 p, const lv_pt *light, lv_result *r)
{
	shaft *sh = &w->sh;
	if (w->last_hidden && w->umbra != CVX_NONE &&
	    cvx_hides(w->cvx, w->umbra, &sh->f, p, sh->light, sh->nlight, sh->scale)) {
		w->st.convex_umbrae++;
		*r = (lv_result){ NULL, NULL, 0, 0, -1 };
		return 0;
	}
	if (lv_query(w->tree, p, r) != 0)
		return -1;
	w->last_hidden = r->nvisible == 0;
	if (w->last_hidden && r->whole == 0)
		return exact_note_umbra(w, p, light, sh->nlight);
	return 0;
}

/* Queries every point of the pass and adds its irradiance to out. */
static int exact_query_points(exact_worker *w, const shade_point *pts, shade_result *out,
			      size_t first, double light_area, const uint32_t *idx)
{
	shaft *sh = &w->sh;
	lv_pt light[64], *lp = light;
	if (sh->nlight > 64 && !(lp = malloc((size_t)sh->nlight * sizeof *lp)))
		return -1;
	for (int i = 0; i < sh->nlight; i++)
		lp[i] = (lv_pt){ sh->light[i].x, sh->light[i].y };
	double larea = exact_area(lp, sh->nlight);
	/* a first guess: the primitive that blocks the line from the first point to L''s centre */
	int rc = sh->nsel > 0 || sh->ninner > 0 ? exact_note_umbra(w, sh->pts[0], lp, sh->nlight) : 0;
	w->last_hidden = w->umbra != CVX_NONE;
	bool trace = exact_traced(w, pts, idx, sh->npts);
	w->trace_pass += trace;
	for (size_t k = 0; k < sh->npts; k++) {
		double t0 = trace ? exact_now() : 0;
		uint64_t f0 = w->st.fragments;
		const shade_point *sp = &pts[idx[k]];
		shade_result *o = &out[idx[k] - first];
		v3 p = sh->pts[k], ns = shaft_dir_to_frame(&sh->f, sp->ns);
		bool flat = v3_dot(ns, sh->rn) > 1 - EXACT_FLAT;
		if (flat)
			ns = sh->rn;
		double ef = exact_irradiance(w, lp, sh->nlight, p, ns, flat), e = ef, area = larea;
		if (sh->nsel > 0 || sh->ninner > 0) {
			lv_result r;
			if (exact_query(w, p, lp, &r) != 0) {
				rc = -1;
				break;
			}
			w->st.fragments += r.nvisible;
			if (r.whole < 0)
				e = 0, area = 0;
			else if (r.whole == 0)
				exact_integrate(w, &r, lp, sh->nlight, p, ns, flat, ef, &e, &area);
		} else {
			w->st.fragments++;
		}
		w->st.queries++;
		if (trace) {
			lv_counts c = lv_count(w->tree);
			fprintf(w->trace, "%zu %llu %zu %zu %zu %.3f %zu\n", w->trace_light, (unsigned long long)w->trace_pass, k,
				sh->nsel || sh->ninner ? c.nodes : 0, sh->nsel || sh->ninner ? c.bytes : 0,
				1e6 * (exact_now() - t0), (size_t)(w->st.fragments - f0));
		}
		o->e += fmax(0.0, e);
		o->e_free += fmax(0.0, ef);
		o->visible += area / light_area;
	}
	if (lp != light)
		free(lp);
	return rc;
}

/* Collects the group's points strictly on the side emit_n of the light plane through q. */
static int exact_select(exact_worker *w, const shade_group *g, const shade_point *pts, v3 emit_n, v3 q)
{
	if (g->count > w->idx_cap) {
		uint32_t *p = realloc(w->idx, g->count * sizeof *p);
		if (!p)
			return -1;
		w->idx = p;
		w->idx_cap = g->count;
	}
	size_t n = 0;
	for (size_t i = g->first; i < g->first + g->count; i++)
		if (v3_dot(emit_n, v3_sub(pts[i].p, q)) > 0)
			w->idx[n++] = (uint32_t)i;
	return (int)(n > INT32_MAX ? INT32_MAX : n);
}

/* Updates the per-pass counters. */
static void exact_count_pass(exact_worker *w, uint64_t *occ, uint64_t *nodes)
{
	lv_counts c = lv_count(w->tree);
	*occ += w->sh.nsel;
	w->st.inner_sum += w->sh.ninner;
	*nodes += w->sh.nsel ? c.nodes : 0;
	if (c.bytes > w->st.peak_tree_bytes && w->sh.nsel)
		w->st.peak_tree_bytes = c.bytes;
}

/* What the passes of one (group, light, side) share. */
typedef struct exact_job {
	const shade_group *g;
	const shade_point *pts;
	shade_result *out;
	v3 emit_n;
	double light_area;
	uint64_t key;
	uint64_t occ, nodes; /* counters summed over passes */
} exact_job;


static int exact_refine(exact_worker *w, exact_job *j, uint32_t *idx, uint64_t path, int depth);

/* What a split must restore between its two halves. */
typedef struct exact_saved {
	v3 *light, *pts;
	uint32_t *idx, *sel;
	int nlight;
	size_t npts, nsel, ninner;
} exact_saved;

/* Copies the pass's light, points and occluder selection. */
static int exact_save(const shaft *sh, const uint32_t *idx, exact_saved *sv)
{
	sv->nlight = sh->nlight, sv->npts = sh->npts, sv->nsel = sh->nsel, sv->ninner = sh->ninner;
	sv->light = malloc((size_t)(2 * sh->nlight + 4) * sizeof *sv->light);
	sv->pts = malloc((sh->npts + 1) * sizeof *sv->pts);
	sv->idx = malloc((sh->npts + 1) * sizeof *sv->idx);
	sv->sel = malloc((sh->nsel + 1) * sizeof *sv->sel);
	if (!sv->light || !sv->pts || !sv->idx || !sv->sel)
		return -1;
	memcpy(sv->light, sh->light, (size_t)sh->nlight * sizeof *sv->light);
	memcpy(sv->pts, sh->pts, sh->npts * sizeof *sv->pts);
	memcpy(sv->idx, idx, sh->npts * sizeof *sv->idx);
	memcpy(sv->sel, sh->sel, sh->nsel * sizeof *sv->sel);
	return 0;
}

/* Frees what exact_save copied. */
static void exact_unsave(exact_saved *sv)
{
	free(sv->light), free(sv->pts), free(sv->idx), free(sv->sel);
}

/* The direction of the longest extent of the points p[0..n) and their extent along it. */
static v3 exact_long_axis(const v3 *p, size_t n, double *extent)
{
	v3 lo = p[0], hi = p[0];
	for (size_t i = 1; i < n; i++)
		lo = v3_min(lo, p[i]), hi = v3_max(hi, p[i]);
	v3 e = v3_sub(hi, lo);
	*extent = v3_maxabs(e);
	return e.x >= e.y && e.x >= e.z ? v3_make(1, 0, 0) : e.y >= e.z ? v3_make(0, 1, 0) : v3_make(0, 0, 1);
}

/* Splits L' in two across its longest extent and refines each half. */
static int exact_split_light(exact_worker *w, exact_job *j, uint32_t *idx, uint64_t path, int depth,
			     exact_saved *sv)
{
	double ext;
	v3 ax = exact_long_axis(sv->light, (size_t)sv->nlight, &ext);
	double lo = INFINITY, hi = -INFINITY;
	for (int a = 0; a < sv->nlight; a++)
		lo = fmin(lo, v3_dot(ax, sv->light[a])), hi = fmax(hi, v3_dot(ax, sv->light[a]));
	v3 *half = sv->light + sv->nlight;
	int rc = 0;
	for (int h = 0; h < 2 && rc == 0; h++) {
		v3 nrm = h ? ax : v3_neg(ax);
		int m = poly_clip(sv->light, sv->nlight, nrm, (h ? 0.5 : -0.5) * (lo + hi), half);
		memcpy(w->sh.pts, sv->pts, sv->npts * sizeof *sv->pts);
		memcpy(idx, sv->idx, sv->npts * sizeof *idx);
		w->sh.ninner = sv->ninner;
		if (m >= 3 && shaft_narrow(&w->sh, half, m, sv->npts, sv->sel, sv->nsel) != 0)
			return -1;
		if (m >= 3)
			rc = exact_refine(w, j, idx, 2 * path + (uint64_t)h, depth + 1);
	}
	return rc;
}

/* Splits the points in two across their longest extent (keeping their order)
 * and refines each half. */
static int exact_split_points(exact_worker *w, exact_job *j, uint32_t *idx, uint64_t path, int depth,
			      exact_saved *sv)
{
	double ext;
	v3 ax = exact_long_axis(sv->pts, sv->npts, &ext);
	double lo = INFINITY, hi = -INFINITY;
	for (size_t k = 0; k < sv->npts; k++)
		lo = fmin(lo, v3_dot(ax, sv->pts[k])), hi = fmax(hi, v3_dot(ax, sv->pts[k]));
	size_t na = 0;
	int rc = 0;
	for (int h = 0; h < 2 && rc == 0; h++) {
		size_t n = 0;
		uint32_t *part = h ? idx + na : idx;
		for (size_t k = 0; k < sv->npts; k++)
			if ((v3_dot(ax, sv->pts[k]) > 0.5 * (lo + hi)) == (h == 1)) {
				w->sh.pts[n] = sv->pts[k];
				part[n++] = sv->idx[k];
			}
		if (h == 0)
			na = n;
		if (n == 0)
			continue;
		w->sh.ninner = sv->ninner;
		if (shaft_narrow(&w->sh, sv->light, sv->nlight, n, sv->sel, sv->nsel) != 0)
			return -1;
		rc = exact_refine(w, j, part, 2 * path + (uint64_t)h, depth + 1);
	}
	return rc;
}

/* Shades the pass's points through one tree, or, when its shaft holds many
 * occluders, splits it first (the points in two, or the light when it is
 * much wider), so that every tree stays simple. */
static int exact_refine(exact_worker *w, exact_job *j, uint32_t *idx, uint64_t path, int depth)
{
	shaft *sh = &w->sh;
	if (sh->nsel > EXACT_SPLIT_OCC && depth < EXACT_SPLIT_DEPTH) {
		exact_saved sv;
		int rc = exact_save(sh, idx, &sv);
		if (rc == 0) {
			double dl, dq;
			exact_long_axis(sv.light, (size_t)sv.nlight, &dl);
			exact_long_axis(sv.pts, sv.npts, &dq);
			rc = dl >= EXACT_SPLIT_LIGHT_RATIO * dq || sv.npts == 1 ? exact_split_light(w, j, idx, path, depth, &sv)
						      : exact_split_points(w, j, idx, path, depth, &sv);
		}
		exact_unsave(&sv);
		return rc;
	}
	double t1 = exact_now();
	if ((sh->nsel || sh->ninner) &&
	    lv_reset(w->tree, sh->light, sh->nlight, sh->hull, sh->nhull, sh->npts == 1, sh->occ, sh->sel, sh->nsel,
		     sh->scale, rng_mix(j->key ^ rng_mix(path))) != 0)
		return -1;
	if (sh->ninner)
		lv_set_partial(w->tree, exact_blocked, w);
	int rc = exact_query_points(w, j->pts, j->out, j->g->first, j->light_area, idx);
	exact_count_pass(w, &j->occ, &j->nodes);
	w->st.time_query += exact_now() - t1;
	return rc;
}

/* One pass over a convex light part (world coordinates) and the points idx. */
static int exact_piece(exact_worker *w, exact_job *j, const v3 *poly, int n, uint32_t *idx, size_t nidx)
{
	const shade_group *g = j->g;
	double t0 = exact_now();
	int m = shaft_begin(&w->sh, poly, n, j->emit_n, g->n, g->d, j->pts, idx, nidx);
	if (m <= 0)
		return m;
	if (shaft_occluders(&w->sh, w->s, w->b) != 0)
		return -1;
	w->st.time_cull += exact_now() - t0;
	return exact_refine(w, j, idx, 1, 0);
}

/* Area and polygon lights: every side it emits to, every convex part. */
static int exact_area_light(exact_worker *w, size_t li, const shade_group *g, const shade_point *pts,
			    shade_result *out)
{
	const scene_light *l = &w->s->lights[li];
	if (l->nparts == 0 || l->nverts < 3)
		return 0;
	exact_job j = { g, pts, out, l->normal, poly_area(l->verts, (int)l->nverts), 0, 0, 0 };
	w->trace_light = li;
	for (int side = 1; side >= -1; side -= 2) {
		if (side < 0 && !l->two_sided)
			break;
		j.emit_n = side > 0 ? l->normal : v3_neg(l->normal);
		int npts = exact_select(w, g, pts, j.emit_n, l->verts[0]);
		if (npts < 0)
			return -1;
		for (size_t k = 0; npts > 0 && k < l->nparts; k++) {
			uint32_t f = l->part_first[k];
			j.key = exact_key(w, g, pts, li, k, side);
			if (exact_piece(w, &j, l->part_verts + f, (int)(l->part_first[k + 1] - f), w->idx,
					(size_t)npts) != 0)
				return -1;
		}
	}
	w->st.occluders_sum += j.occ;
	w->st.occluders_max = j.occ > w->st.occluders_max ? j.occ : w->st.occluders_max;
	w->st.nodes_sum += j.nodes;
	w->st.nodes_max = j.nodes > w->st.nodes_max ? j.nodes : w->st.nodes_max;
	return 0;
}

/* Point lights: cos / r^2 and one exact segment test per point. */
static void exact_point_light(exact_worker *w, size_t li, const shade_group *g, const shade_point *pts,
			      shade_result *out)
{
	const scene_light *l = &w->s->lights[li];
	for (size_t i = 0; i < g->count; i++) {
		const shade_point *sp = &pts[g->first + i];
		v3 d = v3_sub(l->centre, sp->p);
		double r2 = v3_dot(d, d), up = v3_dot(g->n, d);
		double c = r2 > 0 ? v3_dot(sp->ns, d) / sqrt(r2) : 0;
		if (!(up > 0) || !(c > 0))
			continue;
		double lift = 1e-7 * w->scene_scale + 4 * fabs(v3_dot(g->n, sp->p) - g->d);
		bvh_ray r = { sp->p, d, fmin(0.5, lift / up), 1 - 1e-9 };
		out[i].e_free = c / r2;
		if (!bvh_occluded(w->b, &r)) {
			out[i].e = c / r2;
			out[i].visible = 1;
		}
		w->st.queries++;
	}
}

/* Exact irradiance of light li at every point of group g. */
int exact_shade_group(exact_worker *w, size_t li, const shade_group *g,
		      const shade_point *pts, shade_result *out)
{
	memset(out, 0, g->count * sizeof *out);
	if (li >= w->s->nlights || g->count == 0)
		return 0;
	w->st.groups++;
	if (w->s->lights[li].kind == SCENE_LIGHT_POINT) {
		exact_point_light(w, li, g, pts, out);
		return 0;
	}
	return exact_area_light(w, li, g, pts, out);
}
