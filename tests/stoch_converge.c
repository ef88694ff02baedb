/* stoch_converge.c (tests): convergence of the stochastic integrator in real
 * penumbrae. A square light at height 1, occluders at height 0.5 and a floor,
 * all parallel: the part of the light seen from a floor point is the light
 * minus the occluders' central projections onto the light's plane, so the
 * exact irradiance follows from Lambert's formula on rectangles.
 *
 * Two occluders: one square, whose penumbra holds one shadow edge per point:
 * jittered stratification then makes the variance fall like N^-1.5 (only the
 * ~sqrt(N) cells the edge crosses are uncertain), so RMSE(64) / RMSE(256) is
 * 4^0.75 = 2.83; and a grille of thin bars, whose edges are finer than the
 * cells, where stratification gains nothing and the RMSE falls like 1/sqrt(N)
 * (ratio 2). Either way the error falls at least like 1/sqrt(N) with no floor. */
#include <stdio.h>
#include <stdlib.h>

#include "stoch_fixture.h"
#include "tap.h"

#define LIGHT_HALF 0.5 /* the light: [-0.5, 0.5]^2 at height 1 */
#define OCC_Z 0.5      /* the occluders' height */
#define MAXPTS 1024
#define MAXOCC 16

static const char *const est_name[] = { "area", "solid-angle", "ratio" };

/* Axis-aligned occluder rectangles at height OCC_Z. */
typedef struct occluders {
	const char *name;
	int n;
	double r[MAXOCC][4]; /* x0, x1, y0, y1 */
	double lo, hi;       /* the expected RMSE(64) / RMSE(256) band */
} occluders;

/* Exact shadowed irradiance at floor point p (normal +z). */
static double exact_e(const occluders *oc, v3 p)
{
	double e = fx_rect_irradiance(-LIGHT_HALF, LIGHT_HALF, -LIGHT_HALF, LIGHT_HALF, 1, p);
	for (int k = 0; k < oc->n; k++) {
		/* seen from p, a point o at height 1/2 projects onto z = 1 at 2 o - p */
		const double *r = oc->r[k];
		double x0 = fmax(-LIGHT_HALF, 2 * r[0] - p.x), x1 = fmin(LIGHT_HALF, 2 * r[1] - p.x);
		double y0 = fmax(-LIGHT_HALF, 2 * r[2] - p.y), y1 = fmin(LIGHT_HALF, 2 * r[3] - p.y);
		e -= fx_rect_irradiance(x0, x1, y0, y1, 1, p);
	}
	return e;
}

/* The scene, and the floor points in penumbra (visible share in (0.05, 0.95)). */
static size_t setup(scene *s, const occluders *oc, size_t *li, shade_point *pts, double *exact)
{
	fx_init(s);
	fx_quad(s, v3_make(-3, -3, 0), v3_make(3, -3, 0), v3_make(3, 3, 0), v3_make(-3, 3, 0));
	for (int k = 0; k < oc->n; k++) {
		const double *r = oc->r[k];
		fx_quad(s, v3_make(r[0], r[2], OCC_Z), v3_make(r[1], r[2], OCC_Z), v3_make(r[1], r[3], OCC_Z),
			v3_make(r[0], r[3], OCC_Z));
	}
	*li = fx_area_light(s, v3_make(0, 0, 1), v3_make(2 * LIGHT_HALF, 0, 0), v3_make(0, 2 * LIGHT_HALF, 0), 8, 8);
	size_t n = 0;
	for (int i = 0; i < 40 && n < MAXPTS; i++)
		for (int j = 0; j < 40 && n < MAXPTS; j++) {
			v3 p = v3_make(-1.2 + 2.4 * (i + 0.37) / 40, -1.2 + 2.4 * (j + 0.61) / 40, 0);
			double all = fx_rect_irradiance(-LIGHT_HALF, LIGHT_HALF, -LIGHT_HALF, LIGHT_HALF, 1, p);
			double e = exact_e(oc, p);
			if (e > 0.05 * all && e < 0.95 * all) {
				pts[n] = fx_point(p, v3_make(0, 0, 1), v3_make(0, 0, 1), (uint32_t)(i * 40 + j));
				exact[n++] = e;
			}
		}
	return n;
}

/* Shades all points with N samples of estimator est and the given seed. */
static void render(const scene *s, const bvh *b, size_t li, stoch_estimator est, int n, uint64_t seed,
		   const shade_point *pts, size_t npts, double *e)
{
	stoch_opts o = { n, est, seed, NULL, NULL };
	stoch_worker *w = stoch_worker_new(s, b, &o);
	shade_result *r = malloc(npts * sizeof *r);
	if (!w || !r || fx_shade(w, li, pts, npts, r) != 0) {
		printf("Bail out! shading failed\n");
		exit(1);
	}
	for (size_t i = 0; i < npts; i++)
		e[i] = r[i].e;
	free(r);
	stoch_worker_free(w);
}

/* Root mean square difference of two images of n points. */
static double rmse(const double *a, const double *b, size_t n)
{
	double s = 0;
	for (size_t i = 0; i < n; i++)
		s += (a[i] - b[i]) * (a[i] - b[i]);
	return sqrt(s / (double)n);
}

/* Mean of an image. */
static double mean(const double *a, size_t n)
{
	double s = 0;
	for (size_t i = 0; i < n; i++)
		s += a[i];
	return s / (double)n;
}

/* Convergence of the three estimators in the penumbrae of one set of occluders. */
static void converge(const occluders *oc)
{
	static shade_point pts[MAXPTS];
	static double exact[MAXPTS], e64[MAXPTS], e256[MAXPTS], ref[3][MAXPTS], noise[3];
	scene s;
	size_t li;
	size_t n = setup(&s, oc, &li, pts, exact);
	bvh *b = bvh_build(&s, 1);
	if (!b) {
		printf("Bail out! bvh_build failed\n");
		exit(1);
	}
	tap_ok(n > 300, "%s: %zu floor points in penumbra", oc->name, n);
	double level = mean(exact, n);
	for (int e = STOCH_AREA; e <= STOCH_RATIO; e++) {
		stoch_estimator est = (stoch_estimator)e;
		render(&s, b, li, est, 4096, 1001, pts, n, ref[e]);
		render(&s, b, li, est, 64, 7, pts, n, e64);
		render(&s, b, li, est, 256, 7, pts, n, e256);
		double r64 = rmse(e64, ref[e], n), r256 = rmse(e256, ref[e], n), q = r64 / r256;
		double x64 = rmse(e64, exact, n), x4096 = rmse(ref[e], exact, n);
		tap_diag("%s, %s: RMSE vs 4096 samples: N=64 %.3g, N=256 %.3g; vs exact: N=64 %.3g, N=4096 %.3g; "
			 "mean irradiance %.3g", oc->name, est_name[e], r64, r256, x64, x4096, level);
		tap_ok(q >= oc->lo && q <= oc->hi, "%s, %s: RMSE(64) / RMSE(256) = %.3f in [%.2g, %.2g]", oc->name,
		       est_name[e], q, oc->lo, oc->hi);
		/* no floor: from 64 to 4096 samples the error falls at least 64^0.5 = 8 times */
		tap_ok(x64 / x4096 > 6.5, "%s, %s: no bias floor: RMSE vs exact falls %.1f times from 64 to 4096 samples",
		       oc->name, est_name[e], x64 / x4096);
		/* the points' errors are independent: their mean has a standard error of RMSE / sqrt(n) */
		double bias = mean(ref[e], n) - level, tol = 4 * x4096 / sqrt((double)n);
		tap_ok(fabs(bias) < tol, "%s, %s: mean error over the penumbra at 4096 samples %.2g (4 SE %.2g)",
		       oc->name, est_name[e], bias, tol);
		noise[e] = x4096;
	}
	/* unbiased estimators differ by their noise only: RMSE(a, b)^2 <= RMSE(a)^2 + RMSE(b)^2 */
	bool agree = true;
	for (int a = STOCH_AREA; a <= STOCH_RATIO; a++)
		for (int c = a + 1; c <= STOCH_RATIO; c++) {
			double d = rmse(ref[a], ref[c], n), lim = 1.2 * hypot(noise[a], noise[c]);
			tap_diag("%s: RMSE(%s, %s) at 4096 samples %.3g (noise alone %.3g)", oc->name, est_name[a],
				 est_name[c], d, hypot(noise[a], noise[c]));
			agree = agree && d <= lim && d < 0.01 * level;
		}
	tap_ok(agree, "%s: the three estimators converge to the same values", oc->name);
	bvh_free(b);
	scene_free(&s);
}

int main(void)
{
	static occluders square = { "square", 1, { { -0.3, 0.3, -0.3, 0.3 } }, 2.3, 3.4 };
	static occluders grille = { "grille", 0, { { 0 } }, 1.7, 2.3 };
	for (int k = 0; k < 12; k++) { /* bars 0.02 wide every 0.04: 0.04 and 0.08 once projected */
		double x0 = -0.24 + 0.04 * k;
		grille.r[k][0] = x0, grille.r[k][1] = x0 + 0.02, grille.r[k][2] = -0.3, grille.r[k][3] = 0.3;
		grille.n++;
	}
	converge(&square);
	converge(&grille);
	return tap_done();
}
