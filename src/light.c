/* light.c: lights as emitters: convex parts, unshadowed irradiance. */
#include <stdlib.h>
#include <string.h>

#include "light.h"
#include "polygon.h"

#define LIGHT_STACK_VERTS 64

/* An index polygon during the convex merge. */
typedef struct light_piece {
	int *idx;
	int n;
	bool alive;
} light_piece;

/* True when the index polygon is convex (no reflex corner) with normal nrm. */
static bool light_piece_convex(const v3 *v, const int *idx, int n, v3 nrm)
{
	double scale = 0;
	for (int i = 0; i < n; i++)
		scale = fmax(scale, v3_maxabs(v[idx[i]]));
	double tol = 1e-12 * scale * scale;
	for (int i = 0; i < n; i++) {
		v3 a = v[idx[i]], b = v[idx[(i + 1) % n]], c = v[idx[(i + 2) % n]];
		if (v3_dot(v3_cross(v3_sub(b, a), v3_sub(c, b)), nrm) < -tol)
			return false;
	}
	return true;
}

/* Position of the edge (a, b) in piece p, or -1. */
static int light_piece_edge(const light_piece *p, int a, int b)
{
	for (int i = 0; i < p->n; i++)
		if (p->idx[i] == a && p->idx[(i + 1) % p->n] == b)
			return i;
	return -1;
}

/* Merges q into p across their shared edge (p: a->b at ip, q: b->a at iq) into out. */
static int light_piece_join(const light_piece *p, int ip, const light_piece *q, int iq, int *out)
{
	int n = 0;
	for (int k = 1; k <= p->n; k++)  /* p from b round to a */
		out[n++] = p->idx[(ip + k) % p->n];
	for (int k = 2; k < q->n; k++)   /* q from after a to before b */
		out[n++] = q->idx[(iq + k) % q->n];
	return n;
}

/* Tries once to merge some pair of pieces into a convex one; true when it did. */
static bool light_merge_step(const v3 *v, light_piece *pc, int np, v3 nrm, int *buf)
{
	for (int i = 0; i < np; i++) {
		if (!pc[i].alive)
			continue;
		for (int e = 0; e < pc[i].n; e++) {
			int a = pc[i].idx[e], b = pc[i].idx[(e + 1) % pc[i].n];
			for (int j = 0; j < np; j++) {
				if (j == i || !pc[j].alive)
					continue;
				int f = light_piece_edge(&pc[j], b, a);
				if (f < 0)
					continue;
				int n = light_piece_join(&pc[i], e, &pc[j], f, buf);
				if (!light_piece_convex(v, buf, n, nrm))
					continue;
				memcpy(pc[i].idx, buf, (size_t)n * sizeof *buf);
				pc[i].n = n;
				pc[j].alive = false;
				return true;
			}
		}
	}
	return false;
}

/* Stores the given index pieces as l's convex parts. */
static int light_store_parts(scene_light *l, const light_piece *pc, int np)
{
	size_t nparts = 0, nverts = 0;
	for (int i = 0; i < np; i++)
		if (pc[i].alive)
			nparts++, nverts += (size_t)pc[i].n;
	l->part_verts = malloc(nverts * sizeof *l->part_verts);
	l->part_first = malloc((nparts + 1) * sizeof *l->part_first);
	if (!l->part_verts || !l->part_first)
		return -1;
	size_t k = 0, m = 0;
	for (int i = 0; i < np; i++) {
		if (!pc[i].alive)
			continue;
		l->part_first[k++] = (uint32_t)m;
		for (int j = 0; j < pc[i].n; j++)
			l->part_verts[m++] = l->verts[pc[i].idx[j]];
	}
	l->part_first[k] = (uint32_t)m;
	l->nparts = nparts;
	return 0;
}

/* Fills the convex parts of l's polygon (ear clipping merged into convex pieces). */
int light_make_parts(scene_light *l)
{
	free(l->part_verts), free(l->part_first);
	l->part_verts = NULL, l->part_first = NULL, l->nparts = 0;
	if (l->kind == SCENE_LIGHT_POINT)
		return 0;
	int n = (int)l->nverts;
	if (n < 3)
		return -1;
	int all[LIGHT_STACK_VERTS], *ident = n <= LIGHT_STACK_VERTS ? all : malloc((size_t)n * sizeof *ident);
	if (!ident)
		return -1;
	for (int i = 0; i < n; i++)
		ident[i] = i;
	light_piece whole = { ident, n, true };
	int rc;
	if (light_piece_convex(l->verts, ident, n, l->normal)) {
		rc = light_store_parts(l, &whole, 1);
	} else {
		int (*tris)[3] = malloc((size_t)(n - 2) * sizeof *tris);
		light_piece *pc = calloc((size_t)(n - 2), sizeof *pc);
		int *pool = malloc((size_t)(n - 2) * (size_t)n * sizeof *pool);
		int *buf = malloc((size_t)(2 * n) * sizeof *buf);
		int nt = tris && pc && pool && buf ? poly_triangulate(l->verts, n, l->normal, tris) : -1;
		for (int t = 0; t < nt; t++) {
			pc[t].idx = pool + (size_t)t * (size_t)n;
			memcpy(pc[t].idx, tris[t], sizeof tris[t]);
			pc[t].n = 3;
			pc[t].alive = true;
		}
		while (nt > 0 && light_merge_step(l->verts, pc, nt, l->normal, buf))
			;
		rc = nt > 0 ? light_store_parts(l, pc, nt) : -1;
		free(tris), free(pc), free(pool), free(buf);
	}
	if (ident != all)
		free(ident);
	return rc;
}

/* True when light l emits towards point p. */
bool light_faces(const scene_light *l, v3 p)
{
	if (l->kind == SCENE_LIGHT_POINT)
		return true;
	double side = v3_dot(l->normal, v3_sub(p, l->centre));
	return side > 0 || (l->two_sided && side < 0);
}

/* Lambert irradiance of one convex part clipped to the two tangent planes at p. */
static double light_part_irradiance(const v3 *part, int n, v3 p, v3 ng, v3 ns)
{
	v3 s1[LIGHT_STACK_VERTS + 2], s2[LIGHT_STACK_VERTS + 2];
	v3 *a = s1, *b = s2;
	if (n > LIGHT_STACK_VERTS) {
		a = malloc((size_t)(n + 2) * sizeof *a);
		b = malloc((size_t)(n + 2) * sizeof *b);
	}
	double e = 0;
	if (a && b) {
		int m = poly_clip(part, n, ng, v3_dot(ng, p), a);
		if (m >= 3)
			m = poly_clip(a, m, ns, v3_dot(ns, p), b);
		if (m >= 3)
			e = poly_irradiance(b, m, p, ns);
	}
	if (n > LIGHT_STACK_VERTS)
		free(a), free(b);
	return e;
}

/* Unshadowed direct irradiance factor at p (normals ng, ns) from light l. */
double light_irradiance_free(const scene_light *l, v3 p, v3 ng, v3 ns)
{
	if (l->kind == SCENE_LIGHT_POINT) {
		v3 d = v3_sub(l->centre, p);
		double r2 = v3_dot(d, d);
		if (r2 <= 0 || v3_dot(ng, d) <= 0)
			return 0;
		double c = v3_dot(ns, d) / sqrt(r2);
		return c > 0 ? c / r2 : 0;
	}
	double side = v3_dot(l->normal, v3_sub(p, l->centre));
	double sign = side > 0 ? 1 : (l->two_sided && side < 0) ? -1 : 0;
	if (sign == 0)
		return 0;
	double e = 0;
	for (size_t k = 0; k < l->nparts; k++) {
		uint32_t f = l->part_first[k];
		e += light_part_irradiance(l->part_verts + f, (int)(l->part_first[k + 1] - f), p, ng, ns);
	}
	return fmax(0.0, sign * e);
}

/* Moves every vertex of l towards its centre along axis2 (axis1 when a1)
 * by the factor k, keeping its coordinate along the other axis. */
static void light_squeeze(scene_light *l, bool a1, double k)
{
	v3 u = l->axis1, w = l->axis2;
	double uu = v3_dot(u, u), uw = v3_dot(u, w), ww = v3_dot(w, w), det = uu * ww - uw * uw;
	for (size_t i = 0; i < l->nverts; i++) {
		v3 d = v3_sub(l->verts[i], l->centre);
		double du = v3_dot(d, u), dw = v3_dot(d, w);
		double a = (ww * du - uw * dw) / det, b = (uu * dw - uw * du) / det;
		if (a1)
			a *= k;
		else
			b *= k;
		l->verts[i] = v3_add(l->centre, v3_add(v3_scale(u, a), v3_scale(w, b)));
	}
}

/* An area light as POV-Ray's grid samples it (sides of one sample collapsed). */
int light_pov_grid(scene_light *l)
{
	if (l->kind != SCENE_LIGHT_AREA || (l->n1 > 1 && l->n2 > 1))
		return 0;
	if (l->n1 == 1 && l->n2 == 1) {
		free(l->verts);
		l->verts = NULL, l->nverts = 0;
		l->kind = SCENE_LIGHT_POINT;
		return light_make_parts(l);
	}
	light_squeeze(l, l->n1 == 1, LIGHT_POV_THIN);
	return light_make_parts(l);
}
