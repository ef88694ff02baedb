/* shaft.c: the light clipped to the receiver, the frame of a pass, the shaft
 * between L' and the receiving points, and its occluders clipped to the wedge. */
#include "shaft.h"
#include "grow.h"

#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "polygon.h"

/* Most vertices of the outlines used to bound the shaft. */
#define SHAFT_OUTLINE_MAX 16
/* Relative precision of lengths in frame coordinates. */
#define SHAFT_EPS 1e-10
/* Relative rounding of one coordinate. */
#define SHAFT_ULP 4e-16

/* A 2D point of the points' projection on R, for the hull. */
typedef struct shaft_key {
	double x, y;
	uint32_t i;
} shaft_key;

/* Initialises an empty shaft. */
void shaft_init(shaft *sh)
{
	memset(sh, 0, sizeof *sh);
}

/* Frees the shaft's arrays. */
void shaft_free(shaft *sh)
{
	free(sh->light);
	free(sh->pts);
	free(sh->occ);
	free(sh->hull);
	free(sh->scratch);
	free(sh->cand);
	free(sh->obj_seen);
	free(sh->met);
	free(sh->sel);
	topo *t = sh->topo;
	shaft_init(sh);
	sh->topo = t;
}

/* Makes room for n elements of size sz in *arr of capacity *cap; false when out of memory. */
static bool shaft_reserve(void **arr, size_t *cap, size_t n, size_t sz)
{
	return grow_reserve(arr, cap, n, sz, 16);
}

/* The same for an int capacity. */
static bool shaft_reserve_int(void **arr, int *cap, size_t n, size_t sz)
{
	size_t c = (size_t)*cap;
	if (n > (size_t)1 << 30 || !shaft_reserve(arr, &c, n, sz))
		return false;
	*cap = (int)c;
	return true;
}

/* A world-space direction in frame coordinates. */
v3 shaft_dir_to_frame(const shaft_frame *f, v3 d)
{
	return v3_make(v3_dot(f->ex, d), v3_dot(f->ey, d), v3_dot(f->ez, d));
}

/* A world-space point in frame coordinates. */
v3 shaft_point_to_frame(const shaft_frame *f, v3 p)
{
	return shaft_dir_to_frame(f, v3_sub(p, f->origin));
}

/* A frame-space direction in world coordinates. */
static v3 shaft_dir_to_world(const shaft_frame *f, v3 d)
{
	return v3_add(v3_add(v3_scale(f->ex, d.x), v3_scale(f->ey, d.y)), v3_scale(f->ez, d.z));
}

v3 shaft_point_to_world(const shaft_frame *f, v3 p)
{
	return v3_add(f->origin, shaft_dir_to_world(f, p));
}

/* Sets the frame from L' (world, counter-clockwise around emit_n): origin at its centroid. */
static void shaft_set_frame(shaft_frame *f, const v3 *lp, int n, v3 emit_n)
{
	v3 c = { 0, 0, 0 };
	for (int i = 0; i < n; i++)
		c = v3_add(c, lp[i]);
	f->origin = v3_scale(c, 1.0 / n);
	f->ez = emit_n;
	int far = 0;
	double best = -1;
	for (int i = 0; i < n; i++) {
		double d = v3_len(v3_sub(lp[i], f->origin));
		if (d > best)
			best = d, far = i;
	}
	v3 x = v3_sub(lp[far], f->origin);
	x = v3_norm(v3_madd(x, emit_n, -v3_dot(x, emit_n)));
	if (v3_dot(x, x) == 0)
		x = v3_norm(v3_cross(fabs(emit_n.x) < 0.9 ? v3_make(1, 0, 0) : v3_make(0, 1, 0), emit_n));
	f->ex = x;
	f->ey = v3_cross(emit_n, x);
}

/* Clips the part to the receiver's front and orients it around emit_n; returns |L'|. */
static int shaft_clip_light(shaft *sh, const v3 *part, int n, v3 emit_n, v3 rn, double rd)
{
	if (!shaft_reserve_int((void **)&sh->light, &sh->light_cap, (size_t)n + 2, sizeof *sh->light))
		return -1;
	sh->light_area = poly_area(part, n);
	int m = poly_clip(part, n, rn, rd, sh->light);
	if (m < 3 || !(poly_area(sh->light, m) > 1e-14 * sh->light_area))
		return 0;
	if (v3_dot(poly_newell(sh->light, m), emit_n) < 0)
		for (int i = 0, j = m - 1; i < j; i++, j--) {
			v3 t = sh->light[i];
			sh->light[i] = sh->light[j];
			sh->light[j] = t;
		}
	return m;
}

/* Stores the selected points projected onto R, in frame coordinates; returns
 * their largest distance from R before projection, or -1 when out of memory. */
static double shaft_take_points(shaft *sh, v3 rn, double rd, const shade_point *pts,
				const uint32_t *idx, size_t nidx)
{
	if (!shaft_reserve((void **)&sh->pts, &sh->pts_cap, nidx ? nidx : 1, sizeof *sh->pts))
		return -1;
	double maxdist = 0;
	for (size_t k = 0; k < nidx; k++) {
		v3 p = pts[idx[k]].p;
		double dist = v3_dot(rn, p) - rd;
		maxdist = fmax(maxdist, fabs(dist));
		sh->pts[k] = shaft_point_to_frame(&sh->f, v3_madd(p, rn, -dist));
	}
	sh->npts = nidx;
	return maxdist;
}

/* Starts a pass: L', the frame, the points in frame coordinates and the tolerances. */
int shaft_begin(shaft *sh, const v3 *part, int n, v3 emit_n, v3 rn, double rd,
		const shade_point *pts, const uint32_t *idx, size_t nidx)
{
	sh->nlight = 0;
	sh->npts = 0;
	sh->nocc = sh->nsel = sh->ninner = 0;
	sh->nplanes = 0;
	int m = shaft_clip_light(sh, part, n, emit_n, rn, rd);
	if (m <= 0)
		return m;
	shaft_set_frame(&sh->f, sh->light, m, emit_n);
	for (int i = 0; i < m; i++) {
		sh->light[i] = shaft_point_to_frame(&sh->f, sh->light[i]);
		sh->light[i].z = 0;
	}
	sh->nlight = m;
	sh->light_lo = v3_make(INFINITY, INFINITY, INFINITY);
	sh->light_hi = v3_neg(sh->light_lo);
	for (int i = 0; i < m; i++) {
		v3 w = v3_add(sh->f.origin, shaft_dir_to_world(&sh->f, sh->light[i]));
		sh->light_lo = v3_min(sh->light_lo, w);
		sh->light_hi = v3_max(sh->light_hi, w);
	}
	double maxdist = shaft_take_points(sh, rn, rd, pts, idx, nidx);
	if (maxdist < 0)
		return -1;
	sh->rn = shaft_dir_to_frame(&sh->f, rn);
	sh->rd = rd - v3_dot(rn, sh->f.origin);
	double ext = 0;
	for (int i = 0; i < m; i++)
		ext = fmax(ext, v3_maxabs(sh->light[i]));
	for (size_t k = 0; k < sh->npts; k++)
		ext = fmax(ext, v3_maxabs(sh->pts[k]));
	sh->scale = ext > 0 ? ext : 1;
	double mag = v3_maxabs(sh->f.origin) + fabs(rd) + sh->scale;
	sh->tol = SHAFT_EPS * sh->scale + SHAFT_ULP * 16 * mag;
	sh->tol_r = 4 * maxdist + sh->tol;
	sh->tol_l = sh->tol;
	return m;
}

/* Orders hull keys by x, then y. */
static int shaft_key_cmp(const void *pa, const void *pb)
{
	const shaft_key *a = pa, *b = pb;
	if (a->x != b->x)
		return a->x < b->x ? -1 : 1;
	return (a->y > b->y) - (a->y < b->y);
}

/* Cross product of (b - a) and (c - a) in 2D. */
static double shaft_cross2(const shaft_key *a, const shaft_key *b, const shaft_key *c)
{
	return (b->x - a->x) * (c->y - a->y) - (b->y - a->y) * (c->x - a->x);
}

/* Andrew's monotone chain over sorted keys k[0..n) into out (room for n + 1); returns its size. */
static int shaft_hull2(const shaft_key *k, int n, const shaft_key **out)
{
	int m = 0;
	for (int i = 0; i < n; i++) {
		while (m >= 2 && shaft_cross2(out[m - 2], out[m - 1], &k[i]) <= 0)
			m--;
		out[m++] = &k[i];
	}
	for (int i = n - 2, lo = m + 1; i >= 0; i--) {
		while (m >= lo && shaft_cross2(out[m - 2], out[m - 1], &k[i]) <= 0)
			m--;
		out[m++] = &k[i];
	}
	return n > 1 ? m - 1 : m;
}

/* Replaces the outline poly[0..*n) (convex, in the plane with unit normal nrm) by
 * a bounding polygon of at most SHAFT_OUTLINE_MAX vertices: a discrete-orientation polygon. */
static void shaft_bound_outline(v3 *poly, int *n, v3 nrm)
{
	if (*n <= SHAFT_OUTLINE_MAX)
		return;
	v3 t1 = v3_norm(v3_cross(fabs(nrm.x) < 0.9 ? v3_make(1, 0, 0) : v3_make(0, 1, 0), nrm));
	v3 t2 = v3_cross(nrm, t1), o = poly[0];
	double h = v3_dot(nrm, o), sup[SHAFT_OUTLINE_MAX];
	double cs[SHAFT_OUTLINE_MAX], sn[SHAFT_OUTLINE_MAX];
	for (int k = 0; k < SHAFT_OUTLINE_MAX; k++) {
		double a = 2 * 3.14159265358979323846 * k / SHAFT_OUTLINE_MAX;
		cs[k] = cos(a), sn[k] = sin(a), sup[k] = -INFINITY;
		for (int i = 0; i < *n; i++) {
			v3 d = v3_sub(poly[i], o);
			sup[k] = fmax(sup[k], cs[k] * v3_dot(d, t1) + sn[k] * v3_dot(d, t2));
		}
	}
	for (int k = 0; k < SHAFT_OUTLINE_MAX; k++) {
		int j = (k + 1) % SHAFT_OUTLINE_MAX;
		double det = cs[k] * sn[j] - sn[k] * cs[j];
		double x = (sup[k] * sn[j] - sn[k] * sup[j]) / det;
		double y = (cs[k] * sup[j] - sup[k] * cs[j]) / det;
		v3 p = v3_add(v3_add(o, v3_scale(t1, x)), v3_scale(t2, y));
		poly[k] = v3_madd(p, nrm, h - v3_dot(nrm, p));
	}
	*n = SHAFT_OUTLINE_MAX;
}

/* Q: the convex hull of the points on R, bounded by at most SHAFT_OUTLINE_MAX vertices. */
static int shaft_points_outline(shaft *sh)
{
	size_t n = sh->npts;
	size_t need = n * sizeof(shaft_key) + (n + 1) * sizeof(shaft_key *);
	if (!shaft_reserve(&sh->scratch, &sh->scratch_cap, need, 1))
		return -1;
	shaft_key *k = sh->scratch;
	const shaft_key **hull = (const shaft_key **)(k + n);
	v3 t1 = v3_norm(v3_cross(fabs(sh->rn.x) < 0.9 ? v3_make(1, 0, 0) : v3_make(0, 1, 0), sh->rn));
	v3 t2 = v3_cross(sh->rn, t1);
	for (size_t i = 0; i < n; i++)
		k[i] = (shaft_key){ v3_dot(sh->pts[i], t1), v3_dot(sh->pts[i], t2), (uint32_t)i };
	qsort(k, n, sizeof *k, shaft_key_cmp);
	int m = shaft_hull2(k, (int)n, hull);
	if (!shaft_reserve_int((void **)&sh->hull, &sh->hull_cap, (size_t)m > SHAFT_OUTLINE_MAX ? (size_t)m : SHAFT_OUTLINE_MAX, sizeof *sh->hull))
		return -1;
	for (int i = 0; i < m; i++)
		sh->hull[i] = sh->pts[hull[i]->i];
	shaft_bound_outline(sh->hull, &m, sh->rn);
	sh->nhull = m;
	return 0;
}

/* Adds the inside half-space nrm . x <= c (frame coordinates) as a world-space bound. */
static void shaft_add_plane(shaft *sh, v3 nrm, double c, double slack)
{
	if (sh->nplanes >= SHAFT_MAX_PLANES)
		return;
	double len = v3_len(nrm);
	if (!(len > 0))
		return;
	nrm = v3_scale(nrm, 1 / len);
	c = c / len + slack;
	v3 wn = shaft_dir_to_world(&sh->f, nrm);
	double mag = v3_maxabs(sh->f.origin) + sh->scale;
	bvh_plane *p = &sh->planes[sh->nplanes++];
	p->n = wn;
	p->d = c + v3_dot(wn, sh->f.origin) + SHAFT_ULP * 16 * mag;
}

/* Adds the plane through a, b and c when all of A and B lie on one side of it. */
static void shaft_try_plane(shaft *sh, v3 a, v3 b, v3 c, const v3 *A, int na, const v3 *B, int nb)
{
	v3 nrm = v3_cross(v3_sub(b, a), v3_sub(c, a));
	double len = v3_len(nrm);
	if (!(len > 1e-12 * sh->scale * sh->scale))
		return;
	nrm = v3_scale(nrm, 1 / len);
	double off = v3_dot(nrm, a), lo = 0, hi = 0, tol = sh->tol;
	for (int i = 0; i < na; i++) {
		double s = v3_dot(nrm, A[i]) - off;
		lo = fmin(lo, s), hi = fmax(hi, s);
	}
	for (int i = 0; i < nb; i++) {
		double s = v3_dot(nrm, B[i]) - off;
		lo = fmin(lo, s), hi = fmax(hi, s);
	}
	if (hi <= tol && lo < -tol)
		shaft_add_plane(sh, nrm, off, hi + tol);
	else if (lo >= -tol && hi > tol)
		shaft_add_plane(sh, v3_neg(nrm), -off, -lo + tol);
}

/* The bounding planes of conv(A u B): planes of A and B, and edge-vertex planes that support both. */
static void shaft_planes(shaft *sh, const v3 *A, int na, const v3 *B, int nb)
{
	sh->nplanes = 0;
	shaft_add_plane(sh, v3_make(0, 0, -1), 0, sh->tol);          /* behind the light plane */
	shaft_add_plane(sh, v3_neg(sh->rn), -sh->rd, sh->tol);       /* behind the receiver */
	for (int i = 0; i < na; i++)
		for (int j = 0; j < nb; j++)
			shaft_try_plane(sh, A[i], A[(i + 1) % na], B[j], A, na, B, nb);
	for (int i = 0; nb > 1 && i < nb; i++)
		for (int j = 0; j < na; j++)
			shaft_try_plane(sh, B[i], B[(i + 1) % nb], A[j], A, na, B, nb);
}

/* True when triangle t (frame coordinates) lies entirely outside one shaft plane. */
static bool shaft_outside(const v3 t[3], const bvh_plane *local, int nlocal)
{
	for (int k = 0; k < nlocal; k++) {
		const bvh_plane *p = &local[k];
		if (v3_dot(p->n, t[0]) > p->d && v3_dot(p->n, t[1]) > p->d && v3_dot(p->n, t[2]) > p->d)
			return true;
	}
	return false;
}

/* Clips triangle t (frame coordinates) to the wedge into o, and labels each
 * edge of o with the triangle edge it lies on (-1: a cut); false when nothing
 * useful is left. */
static bool shaft_clip_to_wedge(const shaft *sh, const v3 t[3], shaft_poly *o, int *lab)
{
	v3 a[SHAFT_POLY_MAX + 1];
	int l0[3] = { 0, 1, 2 }, la[SHAFT_POLY_MAX + 1];
	int n = poly_clip_labelled(t, l0, 3, v3_make(0, 0, 1), sh->tol_l, a, la);
	if (n >= 3)
		n = poly_clip_labelled(a, la, n, sh->rn, sh->rd + sh->tol_r, o->v, lab);
	if (n < 3)
		return false;
	double per = 0;
	for (int i = 0; i < n; i++)
		per += v3_len(v3_sub(o->v[(i + 1) % n], o->v[i]));
	if (!(poly_area(o->v, n) > 1e-12 * per * per))
		return false;
	o->n = n;
	o->nbmask = 0;
	return true;
}

/* The vertex of triangle u (frame coordinates) at neither of the
 * positions a and b (topo_corner ids). */
static v3 shaft_apex(const shaft *sh, const scene *s, uint32_t u, uint32_t a, uint32_t b)
{
	const scene_tri *tr = &s->tris[u];
	int k = 0;
	while (k < 2 && (topo_corner(sh->topo, u, k) == a || topo_corner(sh->topo, u, k) == b))
		k++;
	return shaft_point_to_frame(&sh->f, s->pos[tr->v[k]]);
}

/* Gives the edges of occluder o (from scene triangle id, labelled by lab)
 * that lie on a shared mesh edge the third vertex of the triangle across. */
static void shaft_set_neighbours(const shaft *sh, const scene *s, uint32_t id, const int *lab, shaft_poly *o)
{
	for (int i = 0; i < o->n; i++) {
		int k = lab[i];
		uint32_t u = k >= 0 && sh->topo ? topo_across(sh->topo, id, k) : SCENE_NONE;
		if (u == SCENE_NONE)
			continue;
		o->nb[i] = shaft_apex(sh, s, u, topo_corner(sh->topo, id, k), topo_corner(sh->topo, id, (k + 1) % 3));
		o->nbmask |= 1u << i;
	}
}

/* The shaft planes in frame coordinates, for testing candidates. */
static int shaft_local_planes(const shaft *sh, bvh_plane *local)
{
	for (int k = 0; k < sh->nplanes; k++) {
		v3 n = shaft_dir_to_frame(&sh->f, sh->planes[k].n);
		local[k].n = n;
		local[k].d = sh->planes[k].d - v3_dot(sh->planes[k].n, sh->f.origin);
	}
	return sh->nplanes;
}

/* Starts the per-pass marks of the objects of scene s. */
static int shaft_objects_for(shaft *sh, const scene *s)
{
	if (sh->objs_of == s)
		return 0;
	free(sh->obj_seen);
	sh->obj_seen = calloc(s->nobjects ? s->nobjects : 1, sizeof *sh->obj_seen);
	if (!sh->obj_seen)
		return -1;
	sh->objs_of = s;
	return 0;
}

/* True when L' lies outside the bounds of analysed object ob (so outside it). */
static bool shaft_light_outside(const shaft *sh, const topo_object *ob)
{
	v3 lo = ob->lo, hi = ob->hi;
	return !(sh->light_lo.x <= hi.x && sh->light_hi.x >= lo.x && sh->light_lo.y <= hi.y &&
		 sh->light_hi.y >= lo.y && sh->light_lo.z <= hi.z && sh->light_hi.z >= lo.z);
}

/* True when triangle id (frame coordinates t) is a back face of a closed
 * object that L' lies outside of: every segment from L' that crosses the
 * object also crosses one of its faces that face L', so it can go. */
static int shaft_is_back_face(shaft *sh, const scene *s, uint32_t id, const v3 t[3])
{
	uint32_t o = s->tris[id].object;
	if (o >= s->nobjects || !sh->topo)
		return 0;
	const topo_object *ob = topo_get(sh->topo, o);
	if (!ob)
		return -1;
	if (ob->kind == TOPO_OPEN || !shaft_light_outside(sh, ob))
		return 0;
	v3 n = v3_cross(v3_sub(t[1], t[0]), v3_sub(t[2], t[0]));
	if (ob->kind == TOPO_INWARD)
		n = v3_neg(n);
	double tol = sh->tol * v3_len(n);
	for (int i = 0; i < sh->nlight; i++)
		if (v3_dot(n, v3_sub(sh->light[i], t[0])) > -tol)
			return 0;
	return 1;
}

/* Clips the candidates to the wedge and keeps those that remain. */
static int shaft_keep_candidates(shaft *sh, const scene *s, size_t ncand)
{
	bvh_plane local[SHAFT_MAX_PLANES];
	int nlocal = shaft_local_planes(sh, local);
	if (!shaft_reserve((void **)&sh->occ, &sh->occ_cap, ncand ? ncand : 1, sizeof *sh->occ) ||
	    shaft_objects_for(sh, s) != 0)
		return -1;
	sh->nocc = 0;
	sh->nmet = 0;
	if (++sh->pass == 0) {
		memset(sh->obj_seen, 0, (s->nobjects ? s->nobjects : 1) * sizeof *sh->obj_seen);
		sh->pass = 1;
	}
	for (size_t k = 0; k < ncand; k++) {
		uint32_t id = sh->cand[k];
		if (id >= s->ntris)
			continue;
		const scene_tri *tr = &s->tris[id];
		if (tr->flags & SCENE_TRI_NO_SHADOW)
			continue;
		v3 t[3];
		for (int i = 0; i < 3; i++)
			t[i] = shaft_point_to_frame(&sh->f, s->pos[tr->v[i]]);
		if (shaft_outside(t, local, nlocal))
			continue;
		if (tr->object < s->nobjects && sh->obj_seen[tr->object] != sh->pass) {
			if (!shaft_reserve((void **)&sh->met, &sh->met_cap, sh->nmet + 1, sizeof *sh->met))
				return -1;
			sh->obj_seen[tr->object] = sh->pass;
			sh->met[sh->nmet++] = tr->object;
		}
		int back = shaft_is_back_face(sh, s, id, t);
		if (back < 0)
			return -1;
		if (back)
			continue;
		shaft_poly *o = &sh->occ[sh->nocc];
		int lab[SHAFT_POLY_MAX + 1];
		if (!shaft_clip_to_wedge(sh, t, o, lab))
			continue;
		o->tri = id;
		shaft_set_neighbours(sh, s, id, lab, o);
		sh->nocc++;
	}
	return 0;
}

/* The section of the box (frame coordinates, 8 corners) by the plane through
 * its centre facing the frame's origin (the centre of L'); returns its size. */
static int shaft_box_section(const v3 *c, v3 *out)
{
	static const int edge[12][2] = { { 0, 1 }, { 2, 3 }, { 4, 5 }, { 6, 7 }, { 0, 2 }, { 1, 3 },
					 { 4, 6 }, { 5, 7 }, { 0, 4 }, { 1, 5 }, { 2, 6 }, { 3, 7 } };
	v3 mid = v3_scale(v3_add(c[0], c[7]), 0.5), n = v3_norm(mid);
	v3 e1 = v3_norm(v3_cross(fabs(n.x) < 0.9 ? v3_make(1, 0, 0) : v3_make(0, 1, 0), n)), e2 = v3_cross(n, e1);
	v3 pt[12];
	double ang[12];
	int m = 0;
	for (int k = 0; k < 12; k++) {
		v3 a = c[edge[k][0]], b = c[edge[k][1]];
		double da = v3_dot(n, v3_sub(a, mid)), db = v3_dot(n, v3_sub(b, mid));
		if ((da < 0) == (db < 0) || da == db)
			continue;
		v3 x = v3_madd(a, v3_sub(b, a), da / (da - db));
		pt[m] = x;
		ang[m++] = atan2(v3_dot(v3_sub(x, mid), e2), v3_dot(v3_sub(x, mid), e1));
	}
	for (int i = 1; i < m; i++)
		for (int j = i; j > 0 && ang[j - 1] > ang[j]; j--) {
			double ta = ang[j];
			ang[j] = ang[j - 1], ang[j - 1] = ta;
			v3 tp = pt[j];
			pt[j] = pt[j - 1], pt[j - 1] = tp;
		}
	memcpy(out, pt, (size_t)m * sizeof *pt);
	return m;
}

/* Adds, for the closed objects the pass met with L' outside them, sections of
 * their interior boxes as occluders: every line through one crosses the
 * object's surface, so they change nothing but hide much at once. */
static int shaft_add_interiors(shaft *sh, const scene *s)
{
	bvh_plane local[SHAFT_MAX_PLANES];
	int nlocal = shaft_local_planes(sh, local);
	for (size_t m = 0; m < sh->nmet; m++) {
		const topo_object *ob = sh->topo ? topo_get(sh->topo, sh->met[m]) : NULL;
		if (sh->topo && !ob)
			return -1;
		if (!ob || ob->kind == TOPO_OPEN || !shaft_light_outside(sh, ob))
			continue;
		for (uint32_t b = 0; b < ob->nboxes; b++) {
			const v3 *box = ob->boxes + 2 * (size_t)b;
			v3 c[8], sec[12], t[12];
			for (int i = 0; i < 8; i++)
				c[i] = shaft_point_to_frame(&sh->f, v3_make(i & 1 ? box[1].x : box[0].x,
									 i & 2 ? box[1].y : box[0].y,
									 i & 4 ? box[1].z : box[0].z));
			bool out = false;
			for (int k = 0; k < nlocal && !out; k++) {
				out = true;
				for (int i = 0; i < 8 && out; i++)
					out = v3_dot(local[k].n, c[i]) > local[k].d;
			}
			int n = out ? 0 : shaft_box_section(c, sec);
			if (n < 3)
				continue;
			if (!shaft_reserve((void **)&sh->occ, &sh->occ_cap, sh->nocc + 1, sizeof *sh->occ))
				return -1;
			shaft_poly *op = &sh->occ[sh->nocc];
			int k = poly_clip(sec, n, v3_make(0, 0, 1), sh->tol_l, t);
			k = k >= 3 ? poly_clip(t, k, sh->rn, sh->rd + sh->tol_r, op->v) : 0;
			if (k < 3 || k > SHAFT_POLY_MAX)
				continue;
			op->n = k;
			op->tri = SCENE_NONE;
			op->nbmask = 0;
			sh->nocc++;
		}
	}
	return 0;
}

/* Q and the bounding planes of the shaft between L' and Q. */
static int shaft_bound(shaft *sh)
{
	if (shaft_points_outline(sh) != 0)
		return -1;
	v3 outline[SHAFT_OUTLINE_MAX];
	int na = sh->nlight;
	const v3 *A = sh->light;
	if (na > SHAFT_OUTLINE_MAX) {
		v3 *tmp = malloc((size_t)na * sizeof *tmp);
		if (!tmp)
			return -1;
		memcpy(tmp, sh->light, (size_t)na * sizeof *tmp);
		shaft_bound_outline(tmp, &na, v3_make(0, 0, 1));
		memcpy(outline, tmp, (size_t)na * sizeof *tmp);
		free(tmp);
		A = outline;
	}
	shaft_planes(sh, A, na, sh->hull, sh->nhull);
	return 0;
}

/* True when edge a-b of an occluder (centre m) with the triangle across it
 * (third vertex c) bounds nothing for the lines through any of the points
 * at[0..n): seen from each, the two lie on opposite sides of the plane
 * through the edge (so from every point of their hull, as the signs are
 * affine in the point). */
static bool shaft_edge_inner_from(const v3 *at, int n, v3 a, v3 b, v3 m, v3 c)
{
	int so = 0, sc = 0;
	for (int i = 0; i < n; i++) {
		v3 x = at[i], xa = v3_sub(a, x), xb = v3_sub(b, x), xm = v3_sub(m, x), xc = v3_sub(c, x);
		v3 nr = v3_cross(xa, xb);
		double fo = v3_dot(nr, xm), fc = v3_dot(nr, xc);
		if (!((fo > 0 && fc < 0) || (fo < 0 && fc > 0)))
			return false; /* the same side, or on the plane */
		/* each beyond 1e-9 of its lengths' product, compared squared */
		double nl2 = v3_dot(nr, nr);
		if (!(fo * fo > 1e-18 * nl2 * v3_dot(xm, xm)) || !(fc * fc > 1e-18 * nl2 * v3_dot(xc, xc)))
			return false;
		int o = fo > 0 ? 1 : -1, k = -o;
		if ((so && o != so) || (sc && k != sc))
			return false;
		so = o, sc = k;
	}
	return n > 0;
}

/* True when every edge of occluder o is an inner edge: one that bounds
 * nothing seen from all of L', or from all of Q. A line from L' through an
 * edge to a point of Q lies in the plane through the edge and either end, so
 * either view decides whether the surface goes on across the edge. */
static bool shaft_poly_inner(const shaft *sh, const shaft_poly *o)
{
	if (o->tri == SCENE_NONE || o->nbmask != (1u << o->n) - 1)
		return false;
	v3 m = { 0, 0, 0 };
	for (int k = 0; k < o->n; k++)
		m = v3_add(m, o->v[k]);
	m = v3_scale(m, 1.0 / o->n);
	for (int k = 0; k < o->n; k++) {
		v3 a = o->v[k], b = o->v[(k + 1) % o->n];
		if (!shaft_edge_inner_from(sh->hull, sh->nhull, a, b, m, o->nb[k]) &&
		    !shaft_edge_inner_from(sh->light, sh->nlight, a, b, m, o->nb[k]))
			return false;
	}
	return true;
}

/* Relative margin by which a hint must block a segment to be trusted
 * without the hierarchy's own (watertight) decision. */
#define SHAFT_HINT_MARGIN 1e-7

/* True when ray r passes clearly through the inside of triangle tri of s
 * (beyond a margin at its edges and at the ends of the interval). */
static bool shaft_clearly_blocks(const scene *s, uint32_t tri, const bvh_ray *r)
{
	if (tri >= s->ntris || s->tris[tri].flags & SCENE_TRI_NO_SHADOW)
		return false;
	const scene_tri *t = &s->tris[tri];
	v3 a = s->pos[t->v[0]], e1 = v3_sub(s->pos[t->v[1]], a), e2 = v3_sub(s->pos[t->v[2]], a);
	v3 pv = v3_cross(r->dir, e2), tv = v3_sub(r->org, a), qv = v3_cross(tv, e1);
	double det = v3_dot(e1, pv);
	if (!(fabs(det) > SHAFT_HINT_MARGIN * v3_len(r->dir) * v3_len(e1) * v3_len(e2)))
		return false;
	double bu = v3_dot(tv, pv) / det, bv = v3_dot(r->dir, qv) / det, bt = v3_dot(e2, qv) / det;
	double m = SHAFT_HINT_MARGIN, span = r->tmax - r->tmin;
	return bu > m && bv > m && bu + bv < 1 - m && bt > r->tmin + m * span && bt < r->tmax - m * span;
}

/* Whether the segment from p to the light point (u, v, 0) meets a triangle
 * inside the wedge (above R by tol_r, off the light plane by tol_l): the
 * hinted triangle first, then the hierarchy. */
bool shaft_segment_blocked(const shaft *sh, const scene *s, const bvh *b, v3 p, double u, double v,
			   uint32_t *hint)
{
	v3 x = v3_make(u, v, 0);
	double hx = v3_dot(sh->rn, x) - sh->rd;
	if (!(hx > 0) || !(p.z > 0))
		return false;
	v3 o = v3_add(sh->f.origin, shaft_dir_to_world(&sh->f, p));
	v3 d = shaft_dir_to_world(&sh->f, v3_sub(x, p));
	bvh_ray r = { o, d, sh->tol_r / hx, 1 - sh->tol_l / p.z };
	if (!(r.tmin < r.tmax))
		return false;
	if (*hint && shaft_clearly_blocks(s, *hint - 1, &r))
		return true;
	uint32_t tri;
	if (!bvh_occluded_by(b, &r, &tri))
		return false;
	*hint = tri + 1;
	return true;
}

int shaft_occluders(shaft *sh, const scene *s, const bvh *b)
{
	sh->nocc = sh->nsel = sh->ninner = 0;
	if (sh->nlight < 3 || sh->npts == 0)
		return 0;
	if (shaft_bound(sh) != 0)
		return -1;
	size_t got = bvh_cull(b, sh->planes, sh->nplanes, &sh->cand, &sh->cand_cap);
	if (got == (size_t)-1 || shaft_keep_candidates(sh, s, got) != 0 ||
	    shaft_add_interiors(sh, s) != 0 || !shaft_reserve((void **)&sh->sel, &sh->sel_cap, sh->nocc ? sh->nocc : 1, sizeof *sh->sel))
		return -1;
	sh->nsel = sh->ninner = 0;
	for (size_t k = 0; k < sh->nocc; k++) {
		if (shaft_poly_inner(sh, &sh->occ[k]))
			sh->ninner++;
		else
			sh->sel[sh->nsel++] = (uint32_t)k;
	}
	return 0;
}

/* True when every vertex of o lies outside one of the planes. */
static bool shaft_poly_outside(const shaft_poly *o, const bvh_plane *pl, int np)
{
	for (int k = 0; k < np; k++) {
		bool out = true;
		for (int i = 0; i < o->n && out; i++)
			out = v3_dot(pl[k].n, o->v[i]) > pl[k].d;
		if (out)
			return true;
	}
	return false;
}

/* Narrows the pass to a piece of its light and the first npts of its points. */
int shaft_narrow(shaft *sh, const v3 *light, int n, size_t npts, const uint32_t *from, size_t nfrom)
{
	if (!shaft_reserve_int((void **)&sh->light, &sh->light_cap, (size_t)n + 2, sizeof *sh->light) ||
	    !shaft_reserve((void **)&sh->sel, &sh->sel_cap, nfrom ? nfrom : 1, sizeof *sh->sel))
		return -1;
	memmove(sh->light, light, (size_t)n * sizeof *light);
	sh->nlight = n;
	sh->npts = npts;
	sh->nsel = 0;
	if (n < 3 || npts == 0)
		return 0;
	if (shaft_bound(sh) != 0)
		return -1;
	bvh_plane local[SHAFT_MAX_PLANES];
	int nlocal = shaft_local_planes(sh, local);
	for (size_t k = 0; k < nfrom; k++) {
		const shaft_poly *o = &sh->occ[from[k]];
		if (shaft_poly_outside(o, local, nlocal))
			continue;
		if (shaft_poly_inner(sh, o))
			sh->ninner++;
		else
			sh->sel[sh->nsel++] = from[k];
	}
	return 0;
}
