/* polygon.c: planar polygons in 3D: convex clipping, area, Lambert's analytic
 * irradiance, and ear-clipping triangulation of simple polygons [poly_]. */
#include "polygon.h"

#include <float.h>
#include <stdbool.h>
#include <stdlib.h>

/* Clips the convex polygon in[0..n) to the half-space nrm.x >= d (Sutherland-Hodgman). */
int poly_clip(const v3 *in, int n, v3 nrm, double d, v3 *out)
{
	return poly_clip_labelled(in, NULL, n, nrm, d, out, NULL);
}

/* poly_clip that also labels each output edge (out[i] to out[i+1]) with the
 * label of the input edge it lies on (lab[i]: the edge in[i] to in[i+1]), or
 * -1 along the cut; lab and olab may be NULL. */
int poly_clip_labelled(const v3 *in, const int *lab, int n, v3 nrm, double d, v3 *out, int *olab)
{
	int m = 0;
	if (n <= 0)
		return 0;
	v3 a = in[n - 1];
	double da = v3_dot(nrm, a) - d;
	for (int i = 0; i < n; i++) {
		v3 b = in[i];
		double db = v3_dot(nrm, b) - d;
		if ((da >= 0) != (db >= 0)) {
			if (olab)
				olab[m] = db >= 0 ? lab[i > 0 ? i - 1 : n - 1] : -1;
			out[m++] = v3_madd(a, v3_sub(b, a), da / (da - db));
		}
		if (db >= 0) {
			if (olab)
				olab[m] = lab[i];
			out[m++] = b;
		}
		a = b;
		da = db;
	}
	return m >= 3 ? m : 0;
}

/* Newell's vector: normal of the winding, length twice the area. */
v3 poly_newell(const v3 *v, int n)
{
	v3 s = { 0, 0, 0 };
	if (n < 3)
		return s;
	/* relative to the first vertex, to keep precision far from the origin */
	for (int i = 1; i + 1 < n; i++)
		s = v3_add(s, v3_cross(v3_sub(v[i], v[0]), v3_sub(v[i + 1], v[0])));
	return s;
}

/* Area of a planar polygon. */
double poly_area(const v3 *v, int n)
{
	return 0.5 * v3_len(poly_newell(v, n));
}

/* Signed contribution of one edge a->b (relative to the point) to Lambert's sum. */
static double edge_term(v3 a, v3 b, v3 nrm)
{
	v3 c = v3_cross(b, a);
	double s = v3_len(c);
	if (s == 0)
		return 0;
	return atan2(s, v3_dot(a, b)) * v3_dot(nrm, c) / s;
}

/* Lambert's formula: irradiance from a unit-radiance polygon, positive when CCW seen from p. */
double poly_irradiance(const v3 *v, int n, v3 p, v3 nrm)
{
	if (n < 3)
		return 0;
	double sum = 0;
	v3 first = v3_sub(v[0], p), a = first;
	for (int i = 1; i < n; i++) {
		v3 b = v3_sub(v[i], p);
		sum += edge_term(a, b, nrm);
		a = b;
	}
	sum += edge_term(a, first, nrm);
	return 0.5 * sum;
}

/* A 2D point of the projected polygon. */
typedef struct pt2 {
	double x, y;
} pt2;

/* Twice the signed area of triangle a, b, c. */
static double orient2(pt2 a, pt2 b, pt2 c)
{
	return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/* Projects v[0..n) onto the coordinate plane most perpendicular to nrm. */
static void project(const v3 *v, int n, v3 nrm, pt2 *out)
{
	double ax = fabs(nrm.x), ay = fabs(nrm.y), az = fabs(nrm.z);
	for (int i = 0; i < n; i++) {
		if (az >= ax && az >= ay)
			out[i] = (pt2){ v[i].x, v[i].y };
		else if (ax >= ay)
			out[i] = (pt2){ v[i].y, v[i].z };
		else
			out[i] = (pt2){ v[i].z, v[i].x };
	}
}

/* Twice the signed area of the projected polygon. */
static double signed_area2(const pt2 *p, int n)
{
	double s = 0;
	for (int i = 0; i < n; i++) {
		pt2 a = p[i], b = p[(i + 1) % n];
		s += (a.x - p[0].x) * (b.y - p[0].y) - (a.y - p[0].y) * (b.x - p[0].x);
	}
	return s;
}

/* Sign of x with values within eps counted as zero. */
static int sign_eps(double x, double eps)
{
	return x > eps ? 1 : x < -eps ? -1 : 0;
}

/* True when c, known collinear with segment ab, lies within its bounding box. */
static bool on_segment(pt2 a, pt2 b, pt2 c)
{
	return fmin(a.x, b.x) <= c.x && c.x <= fmax(a.x, b.x) &&
	       fmin(a.y, b.y) <= c.y && c.y <= fmax(a.y, b.y);
}

/* True when the closed segments ab and cd meet (eps: area tolerance). */
static bool segments_meet(pt2 a, pt2 b, pt2 c, pt2 d, double eps)
{
	int o1 = sign_eps(orient2(a, b, c), eps), o2 = sign_eps(orient2(a, b, d), eps);
	int o3 = sign_eps(orient2(c, d, a), eps), o4 = sign_eps(orient2(c, d, b), eps);
	if (o1 * o2 < 0 && o3 * o4 < 0)
		return true;
	return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
	       (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

/* True when two consecutive edges a->b->c fold back onto each other. */
static bool folds_back(pt2 a, pt2 b, pt2 c, double eps)
{
	if (sign_eps(orient2(a, b, c), eps) != 0)
		return false;
	return (b.x - a.x) * (c.x - b.x) + (b.y - a.y) * (c.y - b.y) < 0;
}

/* True when the projected polygon is simple: no two edges meet except neighbours at their vertex. */
static bool is_simple(const pt2 *p, int n, double eps)
{
	for (int i = 0; i < n; i++) {
		pt2 a = p[i], b = p[(i + 1) % n];
		if (a.x == b.x && a.y == b.y)
			return false;
		if (folds_back(a, b, p[(i + 2) % n], eps))
			return false;
		for (int j = i + 2; j < n; j++) {
			if (i == 0 && j == n - 1)
				continue;
			if (segments_meet(a, b, p[j], p[(j + 1) % n], eps))
				return false;
		}
	}
	return true;
}

/* True when q lies inside or on triangle abc (orientation sgn, area tolerance eps). */
static bool in_triangle(pt2 a, pt2 b, pt2 c, pt2 q, double sgn, double eps)
{
	return sgn * orient2(a, b, q) >= -eps && sgn * orient2(b, c, q) >= -eps &&
	       sgn * orient2(c, a, q) >= -eps;
}

/* True when the remaining vertex ring has an ear at idx[k]: a convex corner with no
 * other vertex inside or on it; with strict false, a flat corner (zero-area ear). */
static bool is_ear(const pt2 *p, const int *idx, int m, int k, double sgn, double eps, bool strict)
{
	int ia = idx[(k + m - 1) % m], ib = idx[k], ic = idx[(k + 1) % m];
	double o = sgn * orient2(p[ia], p[ib], p[ic]);
	if (!strict)
		return fabs(o) <= eps;
	if (o <= eps)
		return false;
	for (int j = 0; j < m; j++) {
		int iq = idx[j];
		if (iq == ia || iq == ib || iq == ic)
			continue;
		pt2 q = p[iq];
		if ((q.x == p[ia].x && q.y == p[ia].y) || (q.x == p[ic].x && q.y == p[ic].y))
			continue;
		if (in_triangle(p[ia], p[ib], p[ic], q, sgn, eps))
			return false;
	}
	return true;
}

/* Finds an ear of the ring, preferring ones of positive area; -1 when there is none. */
static int find_ear(const pt2 *p, const int *idx, int m, double sgn, double eps)
{
	for (int k = 0; k < m; k++)
		if (is_ear(p, idx, m, k, sgn, eps, true))
			return k;
	for (int k = 0; k < m; k++)
		if (is_ear(p, idx, m, k, sgn, eps, false))
			return k;
	return -1;
}

/* Clips ears off the ring idx[0..m) of the projected polygon until one triangle is left. */
static int clip_ears(const pt2 *p, int *idx, int m, double sgn, double eps, int (*tris)[3])
{
	int nt = 0;
	while (m > 3) {
		int k = find_ear(p, idx, m, sgn, eps);
		if (k < 0)
			return -1;
		tris[nt][0] = idx[(k + m - 1) % m];
		tris[nt][1] = idx[k];
		tris[nt][2] = idx[(k + 1) % m];
		nt++;
		for (int j = k; j + 1 < m; j++)
			idx[j] = idx[j + 1];
		m--;
	}
	tris[nt][0] = idx[0];
	tris[nt][1] = idx[1];
	tris[nt][2] = idx[2];
	return nt + 1;
}

/* Ear-clipping triangulation of a simple planar polygon; -1 when not simple or degenerate. */
int poly_triangulate(const v3 *v, int n, v3 nrm, int (*tris)[3])
{
	if (n < 3 || !v3_finite(nrm) || v3_maxabs(nrm) == 0)
		return -1;
	pt2 *p = malloc((size_t)n * sizeof *p);
	int *idx = malloc((size_t)n * sizeof *idx);
	int nt = -1;
	if (!p || !idx)
		goto done;
	project(v, n, nrm, p);
	double lo_x = DBL_MAX, hi_x = -DBL_MAX, lo_y = DBL_MAX, hi_y = -DBL_MAX;
	for (int i = 0; i < n; i++) {
		if (!isfinite(p[i].x) || !isfinite(p[i].y))
			goto done;
		lo_x = fmin(lo_x, p[i].x), hi_x = fmax(hi_x, p[i].x);
		lo_y = fmin(lo_y, p[i].y), hi_y = fmax(hi_y, p[i].y);
		idx[i] = i;
	}
	double size = fmax(hi_x - lo_x, hi_y - lo_y);
	double eps = 1e-12 * size * size;
	double area2 = signed_area2(p, n);
	if (fabs(area2) <= eps * n || !is_simple(p, n, eps))
		goto done;
	nt = clip_ears(p, idx, n, area2 > 0 ? 1.0 : -1.0, eps, tris);
done:
	free(p);
	free(idx);
	return nt;
}
