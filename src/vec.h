/* vec.h: 3-vectors and affine transforms in double precision [v3_, xf_]. */
#ifndef PENUMBRA_VEC_H
#define PENUMBRA_VEC_H

#include <math.h>

#define V3_PI 3.14159265358979323846

/* A point or direction in world space. */
typedef struct v3 {
	double x, y, z;
} v3;

/* An affine transform: rows of a 3x4 matrix, p' = M[:, 0..2] p + M[:, 3]. */
typedef struct xf {
	double m[3][4];
} xf;

/* Builds a vector from its components. */
static inline v3 v3_make(double x, double y, double z) { v3 r = { x, y, z }; return r; }
/* Component-wise sum. */
static inline v3 v3_add(v3 a, v3 b) { return v3_make(a.x + b.x, a.y + b.y, a.z + b.z); }
/* Component-wise difference. */
static inline v3 v3_sub(v3 a, v3 b) { return v3_make(a.x - b.x, a.y - b.y, a.z - b.z); }
/* Scales a vector. */
static inline v3 v3_scale(v3 a, double s) { return v3_make(a.x * s, a.y * s, a.z * s); }
/* Component-wise product. */
static inline v3 v3_mul(v3 a, v3 b) { return v3_make(a.x * b.x, a.y * b.y, a.z * b.z); }
/* a + s*b. */
static inline v3 v3_madd(v3 a, v3 b, double s) { return v3_make(a.x + s * b.x, a.y + s * b.y, a.z + s * b.z); }
/* Dot product. */
static inline double v3_dot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
/* Cross product. */
static inline v3 v3_cross(v3 a, v3 b)
{
	return v3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
/* Euclidean length. */
static inline double v3_len(v3 a) { return sqrt(v3_dot(a, a)); }
/* Unit vector along a (a itself when it is zero). */
static inline v3 v3_norm(v3 a)
{
	double l = v3_len(a);
	return l > 0 ? v3_scale(a, 1.0 / l) : a;
}
/* Negation. */
static inline v3 v3_neg(v3 a) { return v3_make(-a.x, -a.y, -a.z); }
/* fmin without the call it compiles to: the smaller, or the other of a NaN. */
static inline double v3_fmin(double a, double b) { return b < a || a != a ? b : a; }
/* fmax likewise. */
static inline double v3_fmax(double a, double b) { return b > a || a != a ? b : a; }
/* Component-wise minimum. */
static inline v3 v3_min(v3 a, v3 b) { return v3_make(v3_fmin(a.x, b.x), v3_fmin(a.y, b.y), v3_fmin(a.z, b.z)); }
/* Component-wise maximum. */
static inline v3 v3_max(v3 a, v3 b) { return v3_make(v3_fmax(a.x, b.x), v3_fmax(a.y, b.y), v3_fmax(a.z, b.z)); }
/* Component i (0, 1, 2) of a. */
static inline double v3_at(v3 a, int i) { return i == 0 ? a.x : i == 1 ? a.y : a.z; }
/* Largest absolute component. */
static inline double v3_maxabs(v3 a) { return v3_fmax(fabs(a.x), v3_fmax(fabs(a.y), fabs(a.z))); }
/* True when every component is finite. */
static inline int v3_finite(v3 a) { return isfinite(a.x) && isfinite(a.y) && isfinite(a.z); }

/* The identity transform. */
static inline xf xf_identity(void)
{
	xf t = { { { 1, 0, 0, 0 }, { 0, 1, 0, 0 }, { 0, 0, 1, 0 } } };
	return t;
}
/* Applies t to a point. */
static inline v3 xf_point(const xf *t, v3 p)
{
	return v3_make(t->m[0][0] * p.x + t->m[0][1] * p.y + t->m[0][2] * p.z + t->m[0][3],
		       t->m[1][0] * p.x + t->m[1][1] * p.y + t->m[1][2] * p.z + t->m[1][3],
		       t->m[2][0] * p.x + t->m[2][1] * p.y + t->m[2][2] * p.z + t->m[2][3]);
}
/* Applies the linear part of t to a direction. */
static inline v3 xf_dir(const xf *t, v3 d)
{
	return v3_make(t->m[0][0] * d.x + t->m[0][1] * d.y + t->m[0][2] * d.z,
		       t->m[1][0] * d.x + t->m[1][1] * d.y + t->m[1][2] * d.z,
		       t->m[2][0] * d.x + t->m[2][1] * d.y + t->m[2][2] * d.z);
}
/* The composition "first a, then b". */
static inline xf xf_then(const xf *a, const xf *b)
{
	xf r;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 4; j++) {
			double s = j == 3 ? b->m[i][3] : 0;
			for (int k = 0; k < 3; k++)
				s += b->m[i][k] * a->m[k][j];
			r.m[i][j] = s;
		}
	return r;
}

#endif
