/* tests/soup.c: the exact integrator on random triangle soups, against the
 * stochastic one. Each seed makes a scene of .scn text: an area or polygon
 * light over a floor and a soup of triangles between them (touching one
 * another and the floor, crossing one another and the floor, nearly coplanar
 * pairs, slivers, triangles hovering just above the floor; lights tilted up
 * to edge-on and lights low at the side, seen at grazing angles, some cut by
 * the floor's plane). penumbra renders it, through its command line, in exact
 * mode once and in stochastic mode (area estimator) BATCHES times with seeds
 * 1..BATCHES at BATCH_SAMPLES samples: 32 x 512 = 16384 in all.
 *
 * Every pixel's exact value must lie within K standard errors of the mean of
 * the batches, the standard error s / sqrt(BATCHES) taken from the batches'
 * own spread s, plus a floor of FLOOR_SHARE of the pixel's unshadowed value
 * and IMAGE_SHARE of the image's largest one. The floor is for light that
 * only a few of the 16384 samples can reach, whose spread the batches cannot
 * estimate (nor is their mean near normal): a sliver of the light seen
 * through a gap, or the sliver in front of a receiver that faces the light
 * edge-on. A variant of the generator with 30 to 90 triangles reaching up to
 * 0.05 under the light found two such pixels in 100 seeds with a floor of
 * 1e-3 of the pixel's unshadowed value alone, and none in 200 seeds with
 * this one: 0.19 % of the light through a gap from a receiver 0.27 under
 * it, which no batch saw, and a receiver whose sliver in front of its
 * tangent plane no batch sampled (in both a 1000 x 1000 grid on the light,
 * traced from the point by the BVH and by brute force over the triangles,
 * agrees with the exact value). Seeds 41 to 400 of this generator pass too.
 * Why K = 9: the batches are independent
 * means of 512 jittered samples each, close to normal, so (exact - mean) / SE
 * follows Student's t with BATCHES - 1 = 31 degrees of freedom, and
 * P(|t| > 9) = 3.7e-10 per pixel: with 40 scenes of 576 pixels a correct
 * integrator fails a run with a probability below 1e-5. A wrong one is caught
 * where it errs by more than 9 / sqrt(16384) = 7 % of the deviation of one
 * sample, which in a half-lit penumbra pixel is about the pixel's value.
 * Measured: over the 40 scenes the mean square of (exact - mean) / SE is
 * 0.93 to 1.15 (31 / 29 = 1.07 expected) and the largest |t| is 5.1 but for
 * one pixel at 7.9 (seed 38, (19, 11)), where the stochastic mode, not the
 * exact one, is off: it sees 1.5 % more of a low side light past a triangle
 * hovering 8e-4 above the floor, 5e-3 from the point. Much of that light
 * passes through the gap under the triangle, and the shadow rays start
 * 2^-20 S = 3.2e-6 above the floor (stoch_offset): the same rays from the
 * point itself see the exact value (a 1000 x 1000 grid on the light through
 * the BVH: 0.3476 of the light from the point, 0.3529 from 3.2e-6 above).
 *
 * Checked against a deliberately wrong exact mode, each scene rendered
 * without its last triangle (a missed occluder, or a missing surface): 29
 * of the 40 seeds fail; in the other 11 that triangle changes no pixel by
 * more than the tolerance.
 *
 * Under AddressSanitizer each render is several times slower, so the first
 * SOUP_SCENES_SANITIZED seeds only are run (all five kinds of light).
 *
 * A failing pixel is printed with its seed, its place and the values, and
 * `tests/soup --keep DIR SEED` writes that scene to DIR and prints the
 * commands that render it. Seeds on which the exact integrator is known to
 * be wrong are listed in soup_known[] and reported as TODO. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "image.h"
#include "tap.h"

#define SOUP_SCENES 40       /* seeds 1 .. SOUP_SCENES */
#define SOUP_SCENES_SANITIZED 10 /* seeds run under AddressSanitizer */

/* SOUP_SANITIZED: this program, and so penumbra built with it, has AddressSanitizer. */
#if defined(__SANITIZE_ADDRESS__)
#define SOUP_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SOUP_SANITIZED 1
#endif
#endif
#ifndef SOUP_SANITIZED
#define SOUP_SANITIZED 0
#endif
#define SOUP_SIZE 24         /* image side in pixels */
#define BATCHES 32           /* stochastic renders per scene */
#define BATCH_SAMPLES 512    /* samples per render: 32 x 512 = 16384 */
#define K 9.0                /* allowed distance in standard errors */
#define FLOOR_SHARE 3e-3     /* allowed distance in shares of the unshadowed value */
#define IMAGE_SHARE 1e-4     /* ... and in shares of the image's largest unshadowed value */
#define MAX_TRIS 40          /* triangles of one soup, at most */
#define PI 3.14159265358979323846

/* Seeds whose scene the exact integrator gets wrong, with why (TODO). */
static const struct {
	int seed;
	const char *why;
} soup_known[] = { { 0, NULL } };

/* A 3-vector. */
typedef struct vec {
	double x, y, z;
} vec;

/* The generator of one scene: xorshift64*, seeded from the scene seed. */
typedef struct gen {
	uint64_t s;
} gen;

/* Uniform double in [lo, hi). */
static double uni(gen *g, double lo, double hi)
{
	g->s ^= g->s >> 12;
	g->s ^= g->s << 25;
	g->s ^= g->s >> 27;
	uint64_t x = g->s * UINT64_C(2685821657736338717);
	return lo + (hi - lo) * (double)(x >> 11) * 0x1.0p-53;
}

/* Uniform integer in [0, n). */
static int pick(gen *g, int n)
{
	int k = (int)uni(g, 0, n);
	return k < n ? k : n - 1;
}

/* a + b. */
static vec add(vec a, vec b) { return (vec){ a.x + b.x, a.y + b.y, a.z + b.z }; }
/* a - b. */
static vec sub(vec a, vec b) { return (vec){ a.x - b.x, a.y - b.y, a.z - b.z }; }
/* a * s. */
static vec mul(vec a, double s) { return (vec){ a.x * s, a.y * s, a.z * s }; }
/* a x b. */
static vec cross(vec a, vec b) { return (vec){ a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x }; }
/* |a|. */
static double len(vec a) { return sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }
/* a / |a|. */
static vec unit(vec a) { return mul(a, 1 / len(a)); }

/* A random vector of length in [lo, hi), direction uniform on the sphere. */
static vec rand_dir(gen *g, double lo, double hi)
{
	double z = uni(g, -1, 1), t = uni(g, 0, 2 * PI), r = sqrt(1 - z * z);
	return mul((vec){ r * cos(t), z, r * sin(t) }, uni(g, lo, hi));
}

/* Rotates v about the unit axis u by angle a (Rodrigues). */
static vec rotate(vec v, vec u, double a)
{
	vec k = cross(u, v);
	double d = u.x * v.x + u.y * v.y + u.z * v.z;
	return add(add(mul(v, cos(a)), mul(k, sin(a))), mul(u, d * (1 - cos(a))));
}

/* The soup being made: triangles as vertex triples. */
typedef struct soup {
	vec t[MAX_TRIS][3];
	int n;
	double top; /* the soup stays below this height */
} soup;

/* A point of the soup's box: |x|, |z| < 1.1, 0.02 < y < top. */
static vec box_point(gen *g, const soup *s)
{
	return (vec){ uni(g, -1.1, 1.1), uni(g, 0.02, s->top), uni(g, -1.1, 1.1) };
}

/* Appends triangle a, b, c with every vertex kept below the top. */
static void soup_add(soup *s, vec a, vec b, vec c)
{
	if (s->n == MAX_TRIS)
		return;
	vec v[3] = { a, b, c };
	for (int k = 0; k < 3; k++) {
		if (v[k].y > s->top)
			v[k].y = s->top;
		s->t[s->n][k] = v[k];
	}
	s->n++;
}

/* A triangle around a random centre, of edges up to 2 * size. */
static void add_free(gen *g, soup *s, double size)
{
	vec c = box_point(g, s);
	soup_add(s, add(c, rand_dir(g, 0.3 * size, size)), add(c, rand_dir(g, 0.3 * size, size)),
		 add(c, rand_dir(g, 0.3 * size, size)));
}

/* A triangle standing on the floor: an edge (or one vertex) at y = 0, or
 * piercing it with a vertex below. */
static void add_floor(gen *g, soup *s)
{
	vec a = { uni(g, -1, 1), 0, uni(g, -1, 1) };
	vec b = add(a, (vec){ uni(g, -0.5, 0.5), 0, uni(g, -0.5, 0.5) });
	vec c = add(a, (vec){ uni(g, -0.4, 0.4), uni(g, 0.2, 0.9), uni(g, -0.4, 0.4) });
	int how = pick(g, 3);
	if (how == 1)
		b.y = uni(g, 0.1, 0.6); /* only a touches */
	else if (how == 2)
		a.y = -uni(g, 0.05, 0.3); /* a is under the floor */
	soup_add(s, a, b, c);
}

/* A triangle sharing an edge or a vertex with an earlier one. */
static void add_touching(gen *g, soup *s)
{
	const vec *p = s->t[pick(g, s->n)];
	int i = pick(g, 3);
	vec a = p[i], b = p[(i + 1) % 3];
	if (pick(g, 2))
		b = add(a, rand_dir(g, 0.2, 0.6));
	soup_add(s, a, b, add(a, rand_dir(g, 0.2, 0.7)));
}

/* A triangle through the middle of an earlier one, across it. */
static void add_crossing(gen *g, soup *s)
{
	const vec *p = s->t[pick(g, s->n)];
	vec m = mul(add(add(p[0], p[1]), p[2]), 1.0 / 3);
	vec d = rand_dir(g, 0.2, 0.5);
	soup_add(s, add(m, d), sub(m, d), add(m, rand_dir(g, 0.2, 0.5)));
}

/* A triangle nearly coplanar with an earlier one: moved off its plane by
 * 1e-4 to 1e-2, or hinged on one of its edges by 1e-3 to 3e-2 radians. */
static void add_coplanar(gen *g, soup *s)
{
	const vec *p = s->t[pick(g, s->n)];
	vec n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
	if (!(len(n) > 1e-6))
		return;
	n = unit(n);
	vec q[3];
	if (pick(g, 2)) {
		vec off = mul(n, exp(uni(g, log(1e-4), log(1e-2))) * (pick(g, 2) ? 1 : -1));
		vec slide = mul(sub(p[1], p[0]), uni(g, -0.4, 0.4));
		for (int k = 0; k < 3; k++)
			q[k] = add(add(p[k], off), slide);
	} else {
		int i = pick(g, 3);
		vec axis = unit(sub(p[(i + 1) % 3], p[i]));
		double a = exp(uni(g, log(1e-3), log(3e-2))) * (pick(g, 2) ? 1 : -1);
		q[0] = p[i], q[1] = p[(i + 1) % 3];
		q[2] = add(p[i], mul(rotate(sub(p[(i + 2) % 3], p[i]), axis, a), uni(g, 0.5, 1.3)));
	}
	soup_add(s, q[0], q[1], q[2]);
}

/* A sliver (long and thin), a triangle hovering 1e-3 to 3e-2 above the floor
 * and nearly parallel to it, or a vertical one. */
static void add_odd(gen *g, soup *s)
{
	vec a = box_point(g, s), d = rand_dir(g, 0.4, 1.0);
	int how = pick(g, 3);
	if (how == 0) {
		vec w = mul(unit(cross(d, rand_dir(g, 1, 1))), uni(g, 0.002, 0.02));
		soup_add(s, a, add(a, d), add(add(a, mul(d, 0.5)), w));
	} else if (how == 1) {
		double h = exp(uni(g, log(1e-3), log(3e-2)));
		a.y = h;
		vec b = add(a, (vec){ uni(g, -0.6, 0.6), uni(g, -0.5, 0.5) * h, uni(g, -0.6, 0.6) });
		vec c = add(a, (vec){ uni(g, -0.6, 0.6), uni(g, -0.5, 0.5) * h, uni(g, -0.6, 0.6) });
		soup_add(s, a, b, c);
	} else {
		vec b = add(a, (vec){ d.x, 0, d.z });
		soup_add(s, a, b, add(a, (vec){ uni(g, -0.3, 0.3) * d.x, uni(g, 0.2, 0.8), uni(g, -0.3, 0.3) * d.z }));
	}
}

/* Fills the soup: a few free triangles, then a mix of every kind. */
static void make_soup(gen *g, soup *s)
{
	int n = 6 + pick(g, 19);
	for (int i = 0; i < 3; i++)
		add_free(g, s, uni(g, 0.2, 0.7));
	while (s->n < n) {
		switch (pick(g, 6)) {
		case 0: add_free(g, s, uni(g, 0.05, 0.7)); break;
		case 1: add_floor(g, s); break;
		case 2: add_touching(g, s); break;
		case 3: add_crossing(g, s); break;
		case 4: add_coplanar(g, s); break;
		default: add_odd(g, s); break;
		}
	}
}

/* Writes vector v as POV-Ray's <x, y, z>. */
static void put_vec(FILE *f, vec v)
{
	fprintf(f, "<%.9g, %.9g, %.9g>", v.x, v.y, v.z);
}

/* Writes vector v with every digit (a polygon light must be planar within
 * 1e-9 of its size, which 9 digits of a tilted one miss). */
static void put_vec_exact(FILE *f, vec v)
{
	fprintf(f, "<%.17g, %.17g, %.17g>", v.x, v.y, v.z);
}

/* Writes an area light: centre c, axes u and v, radiance for a lit floor near 0.5. */
static void put_area_light(FILE *f, vec c, vec u, vec v)
{
	double area = len(cross(u, v));
	fprintf(f, "light_source { ");
	put_vec(f, c);
	fprintf(f, " color rgb %.6g area_light ", 12 / area);
	put_vec(f, u);
	fprintf(f, ", ");
	put_vec(f, v);
	fprintf(f, ", 8, 8 }\n");
}

/* Writes a polygon light of n vertices round the centre in the plane of u, v,
 * counter-clockwise seen from below its plane (so it emits down), or two-sided;
 * with notch, an L-shaped (non-convex) hexagon. */
static void put_polygon_light(FILE *f, gen *g, vec c, vec u, vec v, bool notch)
{
	vec p[8];
	int n;
	if (notch) {
		double q[6][2] = { { -1, -1 }, { -1, 1 }, { 0, 1 }, { 0, 0 }, { 1, 0 }, { 1, -1 } };
		for (n = 0; n < 6; n++)
			p[n] = add(c, add(mul(u, q[n][0] * 0.5), mul(v, q[n][1] * 0.5)));
	} else {
		n = 3 + pick(g, 5);
		double t0 = uni(g, 0, 2 * PI);
		for (int i = 0; i < n; i++) {
			double t = t0 - 2 * PI * (i + uni(g, 0.1, 0.9)) / n; /* decreasing: seen from below, CCW */
			p[i] = add(c, add(mul(u, 0.5 * cos(t)), mul(v, 0.5 * sin(t))));
		}
	}
	fprintf(f, "polygon_light { ");
	for (int i = 0; i < n; i++) {
		put_vec_exact(f, p[i]);
		fprintf(f, ", ");
	}
	double area = 0.7 * len(cross(u, v)); /* about: the polygon fills 0.7 of its box */
	fprintf(f, "color rgb %.6g%s }\n", 14 / area, pick(g, 2) ? " two_sided" : "");
}

/* Writes the light of the scene: one of five kinds by seed; returns the
 * height the soup must stay under. */
static double put_light(FILE *f, gen *g, int seed)
{
	double yaw = uni(g, 0, 2 * PI);
	vec u = { cos(yaw), 0, sin(yaw) }, v = { -sin(yaw), 0, cos(yaw) };
	double su = uni(g, 0.3, 1.6), sv = uni(g, 0.3, 1.6);
	vec c = { uni(g, -0.8, 0.8), uni(g, 2.0, 2.8), uni(g, -0.8, 0.8) };
	switch (seed % 5) {
	case 0: /* level, above */
		put_area_light(f, c, mul(u, su), mul(v, sv));
		return c.y - 0.4;
	case 1: /* tilted 20 to 70 degrees */
	case 2: /* nearly edge-on: 80 to 89.5 degrees */
	{
		double tilt = seed % 5 == 1 ? uni(g, 20, 70) : uni(g, 80, 89.5);
		v = rotate(v, u, tilt * PI / 180);
		put_area_light(f, c, mul(u, su), mul(v, sv));
		return c.y - 0.4 - 0.5 * sv;
	}
	case 3: /* low at the side, upright, cut by the floor's plane when low enough */
	{
		double side = pick(g, 2) ? 1 : -1;
		vec lc = { side * uni(g, 2.2, 3.0), uni(g, 0.1, 0.6), uni(g, -1, 1) };
		put_area_light(f, lc, (vec){ 0, 0, uni(g, 0.5, 1.2) }, (vec){ 0, uni(g, 0.4, 0.8), 0 });
		return 1.2;
	}
	default: /* a polygon light, level or tilted, convex or notched */
		if (pick(g, 2))
			v = rotate(v, u, uni(g, 10, 60) * PI / 180);
		put_polygon_light(f, g, c, mul(u, su), mul(v, sv), pick(g, 3) == 0);
		return c.y - 0.4 - 0.5 * sv;
	}
}

/* Writes the scene of one seed to path; false when it cannot. */
static bool write_scene(const char *path, int seed)
{
	FILE *f = fopen(path, "w");
	if (!f)
		return false;
	gen g = { UINT64_C(0x9e3779b97f4a7c15) * (uint64_t)(seed + 1) };
	uni(&g, 0, 1);
	fprintf(f, "// tests/soup seed %d\n", seed);
	fprintf(f, "camera { location <%.6g, 3.4, -3.4> look_at <0, 0.25, 0> angle 48 }\n", uni(&g, -0.5, 0.5));
	soup s = { .n = 0 };
	s.top = fmin(put_light(f, &g, seed), 1.6);
	fprintf(f, "plane { y, 0 pigment { color rgb 0.8 } finish { diffuse 1 ambient 0 } }\n");
	make_soup(&g, &s);
	for (int i = 0; i < s.n; i++) {
		fprintf(f, "triangle { ");
		for (int k = 0; k < 3; k++) {
			put_vec(f, s.t[i][k]);
			fprintf(f, k < 2 ? ", " : " ");
		}
		fprintf(f, "pigment { color rgb 0.7 } finish { diffuse 1 ambient 0 } }\n");
	}
	return fclose(f) == 0;
}

/* Runs penumbra with the arguments; true when it exits with 0. Its standard
 * error goes to log. */
static bool run(const char *penumbra, const char *log, char *const args[])
{
	pid_t pid = fork();
	if (pid < 0)
		return false;
	if (pid == 0) {
		if (!freopen(log, "w", stderr))
			_exit(127);
		execv(penumbra, args);
		_exit(127);
	}
	int st;
	while (waitpid(pid, &st, 0) < 0)
		if (errno != EINTR)
			return false;
	return WIFEXITED(st) && WEXITSTATUS(st) == 0;
}

/* Renders scene into out (a PFM) in mode with seed; false after a diagnostic. */
static bool render(const char *penumbra, const char *dir, const char *scene, const char *out, const char *mode,
		   int seed)
{
	char size[16], samples[16], seeds[16], log[4096];
	snprintf(size, sizeof size, "%d", SOUP_SIZE);
	snprintf(samples, sizeof samples, "%d", BATCH_SAMPLES);
	snprintf(seeds, sizeof seeds, "%d", seed);
	snprintf(log, sizeof log, "%s/render.log", dir);
	char *args[] = { (char *)penumbra, "-q", "-t", "1", "-W", size, "-H", size, "-m", (char *)mode, "-s", samples,
			 "--seed", seeds, "-o", (char *)out, (char *)scene, NULL };
	if (run(penumbra, log, args))
		return true;
	char line[256] = "";
	FILE *f = fopen(log, "r");
	if (f) {
		if (!fgets(line, sizeof line, f))
			line[0] = 0;
		fclose(f);
	}
	tap_diag("%s: %s render (seed %d) failed: %s", scene, mode, seed, line);
	return false;
}

/* The red channel of a PFM as a new array of SOUP_SIZE^2 floats, or NULL. */
static float *read_red(const char *path)
{
	char err[256];
	img *im = img_read(path, NULL, err, sizeof err);
	if (!im || im->width != SOUP_SIZE || im->height != SOUP_SIZE) {
		tap_diag("%s: %s", path, im ? "wrong size" : err);
		img_free(im);
		return NULL;
	}
	float *r = malloc(sizeof *r * SOUP_SIZE * SOUP_SIZE);
	for (int i = 0; r && i < SOUP_SIZE * SOUP_SIZE; i++)
		r[i] = im->rgb[3 * i];
	img_free(im);
	return r;
}

/* Per-pixel sums over the batches. */
typedef struct stats {
	double sum[SOUP_SIZE * SOUP_SIZE], sum2[SOUP_SIZE * SOUP_SIZE];
} stats;

/* Adds the batch image at path to the sums; false when it cannot be read. */
static bool add_batch(stats *st, const char *path)
{
	float *r = read_red(path);
	if (!r)
		return false;
	for (int i = 0; i < SOUP_SIZE * SOUP_SIZE; i++) {
		st->sum[i] += r[i];
		st->sum2[i] += (double)r[i] * r[i];
	}
	free(r);
	return true;
}

/* The reason seed is a known failure, or NULL. */
static const char *known(int seed)
{
	for (size_t i = 0; i < sizeof soup_known / sizeof *soup_known; i++)
		if (soup_known[i].why && soup_known[i].seed == seed)
			return soup_known[i].why;
	return NULL;
}

/* Compares exact with the batches pixel by pixel; prints each failing pixel
 * (at most 8); returns the number of failing pixels, and the largest |t| and
 * the mean t^2 of the pixels that vary. */
static int compare(int seed, const float *exact, const float *free_, const stats *st, double *tmax, double *t2mean)
{
	int bad = 0, varying = 0;
	double t2 = 0, brightest = 0;
	*tmax = 0;
	for (int i = 0; i < SOUP_SIZE * SOUP_SIZE; i++)
		brightest = fmax(brightest, fabs(free_[i]));
	for (int i = 0; i < SOUP_SIZE * SOUP_SIZE; i++) {
		double mean = st->sum[i] / BATCHES;
		double var = fmax(0, (st->sum2[i] - BATCHES * mean * mean) / (BATCHES - 1));
		double se = sqrt(var / BATCHES), d = fabs(exact[i] - mean);
		double tol = K * se + FLOOR_SHARE * fabs(free_[i]) + IMAGE_SHARE * brightest;
		if (se > 0) {
			*tmax = fmax(*tmax, d / se);
			t2 += d * d / (se * se);
			varying++;
		}
		if (d <= tol)
			continue;
		if (bad++ < 8)
			tap_diag("soup seed %d: pixel (%d, %d): exact %.6g, stochastic %.6g +- %.3g (SE of %d x %d "
				 "samples), %.1f SE off; unshadowed %.6g; replay: tests/soup --keep DIR %d",
				 seed, i % SOUP_SIZE, i / SOUP_SIZE, exact[i], mean, se, BATCHES, BATCH_SAMPLES,
				 se > 0 ? d / se : INFINITY, free_[i], seed);
	}
	*t2mean = varying ? t2 / varying : 0;
	return bad;
}

/* Renders and checks the scene of one seed in dir; records one TAP result. */
static void check_seed(const char *penumbra, const char *dir, int seed, bool keep)
{
	char scene[4096], out[4096];
	snprintf(scene, sizeof scene, "%s/soup%d.scn", dir, seed);
	const char *todo = known(seed);
	char desc[256];
	snprintf(desc, sizeof desc, "soup seed %d: every pixel of exact within %g SE of %d stochastic samples%s%s",
		 seed, K, BATCHES * BATCH_SAMPLES, todo ? " # TODO " : "", todo ? todo : "");
	float *exact = NULL, *free_ = NULL;
	stats *st = calloc(1, sizeof *st);
	bool ok = st && write_scene(scene, seed);
	snprintf(out, sizeof out, "%s/exact.pfm", dir);
	ok = ok && render(penumbra, dir, scene, out, "exact", 0) && (exact = read_red(out));
	snprintf(out, sizeof out, "%s/free.pfm", dir);
	ok = ok && render(penumbra, dir, scene, out, "unshadowed", 0) && (free_ = read_red(out));
	for (int b = 1; ok && b <= BATCHES; b++) {
		snprintf(out, sizeof out, "%s/batch%d.pfm", dir, b);
		ok = render(penumbra, dir, scene, out, "stochastic", b) && add_batch(st, out);
	}
	if (ok) {
		double tmax, t2;
		int bad = compare(seed, exact, free_, st, &tmax, &t2);
		tap_diag("soup seed %d: %d pixels off; largest |exact - mean| / SE %.2f, mean square %.3f", seed, bad,
			 tmax, t2);
		ok = bad == 0;
	}
	if (todo) {
		printf("%sok %d - %s\n", ok ? "" : "not ", ++tap_count, desc);
		fflush(stdout);
	} else {
		tap_ok(ok, "%s", desc);
	}
	free(exact);
	free(free_);
	free(st);
	if (!keep)
		unlink(scene);
}

/* Removes the working directory and the files the seeds left in it. */
static void remove_dir(const char *dir)
{
	char path[4200];
	const char *fixed[] = { "exact.pfm", "free.pfm", "render.log" };
	for (size_t i = 0; i < sizeof fixed / sizeof *fixed; i++) {
		snprintf(path, sizeof path, "%s/%s", dir, fixed[i]);
		unlink(path);
	}
	for (int b = 1; b <= BATCHES; b++) {
		snprintf(path, sizeof path, "%s/batch%d.pfm", dir, b);
		unlink(path);
	}
	if (rmdir(dir) != 0)
		tap_diag("could not remove %s: %s", dir, strerror(errno));
}

/* Prints how to render the kept scene of seed with the command line. */
static void print_replay(const char *dir, int seed)
{
	printf("# penumbra -W %d -H %d -o %s/exact.exr %s/soup%d.scn\n", SOUP_SIZE, SOUP_SIZE, dir, dir, seed);
	printf("# penumbra -W %d -H %d -m stochastic -s 16384 -o %s/stoch.exr %s/soup%d.scn\n", SOUP_SIZE, SOUP_SIZE,
	       dir, dir, seed);
}

int main(int argc, char **argv)
{
	const char *penumbra = getenv("PENUMBRA");
	if (!penumbra || !*penumbra)
		penumbra = "./penumbra";
	const char *keep = NULL;
	int first = 1;
	if (argc > 2 && strcmp(argv[1], "--keep") == 0) {
		keep = argv[2];
		first = 3;
	}
	char tmpl[4096];
	snprintf(tmpl, sizeof tmpl, "%s/penumbra-soup.XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : ".");
	const char *dir = keep;
	if (keep)
		mkdir(keep, 0777);
	else if (!(dir = mkdtemp(tmpl))) {
		printf("Bail out! cannot make a temporary directory\n");
		return 1;
	}
	if (first < argc) {
		for (int i = first; i < argc; i++) {
			check_seed(penumbra, dir, atoi(argv[i]), keep != NULL);
			if (keep)
				print_replay(dir, atoi(argv[i]));
		}
	} else {
		int scenes = SOUP_SANITIZED ? SOUP_SCENES_SANITIZED : SOUP_SCENES;
		if (SOUP_SANITIZED)
			tap_diag("built with AddressSanitizer: seeds 1 to %d of %d", scenes, SOUP_SCENES);
		for (int seed = 1; seed <= scenes; seed++)
			check_seed(penumbra, dir, seed, false);
	}
	if (!keep)
		remove_dir(dir);
	return tap_done();
}
