/* bench/rays.c: BVH build time and ray throughput of penumbra's own BVH on
 * real meshes, and, when built with Embree 3, of Embree on the same rays.
 *
 * Each mesh is scaled to 2 units tall and stood on a floor (two triangles, as
 * penumbra tessellates a plane) under a 1.5 x 1.5 square light, seen by the
 * camera of scenes/armadillo.scn. Ray sets:
 *   primary     one ray through each pixel centre, closest hit;
 *   shadow      from every primary hit, N stratified rays (default 32) to the
 *               light, any hit: the rays of the stochastic mode;
 *   incoherent  from random points of the mesh in random directions, closest
 *               hit and any hit.
 * Throughput is in millions of rays per second, best of several runs, with 1
 * and with T threads.
 *
 * Timings with one thread are processor time of the tracing thread (other
 * processes on the machine do not count), with T threads wall-clock time.
 *
 * Build (from a build tree where libpenumbra.a exists; SRC is the source tree):
 *   cc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L -I$SRC/src -I$SRC/bench \
 *      $SRC/bench/rays.c libpenumbra.a -lpthread -lm -o bench/rays
 * with Embree 3 (libembree-dev) as well:
 *   cc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L -DHAVE_EMBREE -I$SRC/src -I$SRC/bench \
 *      $SRC/bench/rays.c $SRC/bench/embree_rays.c libpenumbra.a -lembree3 -lpthread -lm \
 *      -o bench/rays-embree
 * Run:
 *   bench/rays-embree [-t T] [-r RUNS] [-s SAMPLES] [-W W] [-H H] [-n INCOHERENT]
 *                     [--only TEXT] [--synthetic TRIANGLES] models/armadillo.off ...
 */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "bvh.h"
#include "camera.h"
#include "meshio.h"
#include "scene.h"

#ifdef HAVE_EMBREE
#include "embree_rays.h"
#endif

/* Most shadow rays per point. */
#define MAX_SPP 1024
/* Work items a thread takes at once. */
#define CHUNK 256

/* Settings from the command line. */
typedef struct opts {
	int threads, runs, spp, width, height;
	size_t incoherent;
	size_t synthetic;
	const char *only; /* run only the ray sets whose name contains this */
} opts;

/* A primary hit: the shadow rays' lifted origin. */
typedef struct origin {
	v3 org;
	v3 n; /* unit geometric normal on the seen side */
	int valid;
} origin;

/* Everything the kernels read. */
typedef struct bench {
	scene s;
	bvh *b;
	cam c;
	size_t npix;
	bvh_ray *prim;
	origin *orig;
	bvh_ray *inco;
	size_t ninco;
	v3 light_corner, light_e1, light_e2;
	int spp, sx, sy; /* samples and their sx x sy strata */
	double lift, tmin;
#ifdef HAVE_EMBREE
	emb *e;
#endif
} bench;

/* Seconds on a monotonic clock. */
static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Seconds of processor time the calling thread has used. */
static double thread_cpu(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Peak resident memory of the process, in MB. */
static double peak_rss_mb(void)
{
	struct rusage ru;
	getrusage(RUSAGE_SELF, &ru);
	return (double)ru.ru_maxrss / 1024.0;
}

/* A 64-bit hash of x (splitmix64's finaliser). */
static uint64_t hash64(uint64_t x)
{
	x += 0x9e3779b97f4a7c15ull;
	x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
	x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
	return x ^ (x >> 31);
}

/* A uniform double in [0, 1) from key. */
static double hash_unit(uint64_t key) { return (double)(hash64(key) >> 11) / 9007199254740992.0; }

/* Appends the floor square (half side h at y = 0) to s. */
static void add_floor(scene *s, double h)
{
	uint32_t v = (uint32_t)s->npos;
	const double c[4][2] = { { -1, -1 }, { 1, -1 }, { 1, 1 }, { -1, 1 } };
	for (int k = 0; k < 4; k++)
		s->pos[s->npos++] = v3_make(h * c[k][0], 0, h * c[k][1]);
	scene_tri t = { { v, v + 2, v + 1 }, { SCENE_NONE, SCENE_NONE, SCENE_NONE }, 0, 0, 0 };
	s->tris[s->ntris++] = t;
	t.v[1] = v + 3, t.v[2] = v + 2;
	s->tris[s->ntris++] = t;
}

/* Loads a mesh as the armadillo scene does: 2 units tall, feet on y = 0,
 * centred, turned by -20 degrees about y; and the floor. */
static int load_scene(const char *path, scene *s)
{
	mesh_data m = { 0 };
	char err[512];
	if (mesh_load(path, &m, err, sizeof err) != 0) {
		fprintf(stderr, "rays: %s\n", err);
		return -1;
	}
	v3 lo = m.pos[0], hi = m.pos[0];
	for (size_t i = 0; i < m.npos; i++)
		lo = v3_min(lo, m.pos[i]), hi = v3_max(hi, m.pos[i]);
	double k = 2 / (hi.y - lo.y), a = -20 * 3.14159265358979323846 / 180;
	*s = (scene){ 0 };
	s->pos = malloc((m.npos + 4) * sizeof *s->pos);
	s->tris = malloc((m.ntri + 2) * sizeof *s->tris);
	if (!s->pos || !s->tris)
		return -1;
	for (size_t i = 0; i < m.npos; i++) {
		v3 p = v3_make((m.pos[i].x - 0.5 * (lo.x + hi.x)) * k, (m.pos[i].y - lo.y) * k,
			       (m.pos[i].z - 0.5 * (lo.z + hi.z)) * k);
		s->pos[i] = v3_make(p.x * cos(a) + p.z * sin(a), p.y, -p.x * sin(a) + p.z * cos(a));
	}
	s->npos = m.npos;
	for (size_t i = 0; i < m.ntri; i++)
		s->tris[i] = (scene_tri){ { m.tri[i][0], m.tri[i][1], m.tri[i][2] },
					  { SCENE_NONE, SCENE_NONE, SCENE_NONE }, 0, 0, 0 };
	s->ntris = m.ntri;
	add_floor(s, 350);
	mesh_data_free(&m);
	return 0;
}

/* The camera of scenes/armadillo.scn. */
static int setup_camera(bench *bn, const opts *o)
{
	scene_camera sc = { 0 };
	char err[256];
	sc.location = v3_make(0.6, 2.3, -5.2);
	sc.look_at = v3_make(0.3, 0.9, 0.6);
	sc.direction = v3_make(0, 0, 1);
	sc.up = v3_make(0, 1, 0);
	sc.right = v3_make(1.33, 0, 0);
	sc.sky = v3_make(0, 1, 0);
	sc.angle = 55;
	sc.given = SCENE_CAM_LOCATION | SCENE_CAM_LOOK_AT | SCENE_CAM_ANGLE;
	sc.transform = xf_identity();
	if (cam_init(&bn->c, &sc, o->width, o->height, err, sizeof err) != 0) {
		fprintf(stderr, "rays: %s\n", err);
		return -1;
	}
	return 0;
}

/* The unit normal of scene triangle t. */
static v3 tri_normal(const scene *s, uint32_t t)
{
	const scene_tri *st = &s->tris[t];
	v3 a = s->pos[st->v[0]];
	return v3_norm(v3_cross(v3_sub(s->pos[st->v[1]], a), v3_sub(s->pos[st->v[2]], a)));
}

/* Primary rays, and the shadow-ray origins found by tracing them once. */
static int setup_primary(bench *bn, const opts *o)
{
	bn->npix = (size_t)o->width * (size_t)o->height;
	bn->prim = malloc(bn->npix * sizeof *bn->prim);
	bn->orig = malloc(bn->npix * sizeof *bn->orig);
	if (!bn->prim || !bn->orig)
		return -1;
	for (size_t i = 0; i < bn->npix; i++) {
		bvh_ray *r = &bn->prim[i];
		cam_ray(&bn->c, (double)(i % (size_t)o->width) + 0.5, (double)(i / (size_t)o->width) + 0.5, &r->org,
			&r->dir);
		r->tmin = 0, r->tmax = INFINITY;
		bvh_hit h;
		origin *og = &bn->orig[i];
		og->valid = bvh_closest(bn->b, r, &h);
		if (!og->valid)
			continue;
		v3 n = tri_normal(&bn->s, h.tri);
		if (v3_dot(n, r->dir) > 0)
			n = v3_neg(n);
		og->n = n;
		og->org = v3_madd(v3_madd(r->org, r->dir, h.t), n, bn->lift);
	}
	return 0;
}

/* A uniform random point and its normal on the mesh part of s (area-weighted). */
static void mesh_point(const scene *s, const double *cdf, size_t nt, uint64_t key, v3 *p, v3 *n)
{
	double x = hash_unit(key) * cdf[nt - 1];
	size_t lo = 0, hi = nt - 1;
	while (lo < hi) {
		size_t mid = (lo + hi) / 2;
		if (cdf[mid] < x)
			lo = mid + 1;
		else
			hi = mid;
	}
	const scene_tri *st = &s->tris[lo];
	double u = hash_unit(key ^ 0x5555), v = hash_unit(key ^ 0xaaaa);
	if (u + v > 1)
		u = 1 - u, v = 1 - v;
	v3 a = s->pos[st->v[0]];
	*p = v3_add(a, v3_add(v3_scale(v3_sub(s->pos[st->v[1]], a), u), v3_scale(v3_sub(s->pos[st->v[2]], a), v)));
	*n = tri_normal(s, (uint32_t)lo);
}

/* A uniform random unit vector from key. */
static v3 sphere_dir(uint64_t key)
{
	double z = 2 * hash_unit(key) - 1, phi = 2 * 3.14159265358979323846 * hash_unit(key ^ 0x1234);
	double r = sqrt(fmax(0, 1 - z * z));
	return v3_make(r * cos(phi), r * sin(phi), z);
}

/* Incoherent rays: from random mesh points (lifted to the side they leave) in random directions. */
static int setup_incoherent(bench *bn, size_t n)
{
	size_t nt = bn->s.ntris - 2; /* the mesh without the floor */
	double *cdf = malloc(nt * sizeof *cdf);
	bn->inco = malloc(n * sizeof *bn->inco);
	if (!cdf || !bn->inco)
		return -1;
	double acc = 0;
	for (size_t i = 0; i < nt; i++) {
		const scene_tri *st = &bn->s.tris[i];
		v3 a = bn->s.pos[st->v[0]];
		acc += v3_len(v3_cross(v3_sub(bn->s.pos[st->v[1]], a), v3_sub(bn->s.pos[st->v[2]], a)));
		cdf[i] = acc;
	}
	for (size_t i = 0; i < n; i++) {
		v3 p, nr, d = sphere_dir(hash64(i) ^ 77);
		mesh_point(&bn->s, cdf, nt, hash64(i), &p, &nr);
		double side = v3_dot(nr, d) > 0 ? 1 : -1;
		bn->inco[i] = (bvh_ray){ v3_madd(p, nr, side * bn->lift), d, bn->tmin, INFINITY };
	}
	bn->ninco = n;
	free(cdf);
	return 0;
}

/* The shadow rays of pixel i: lifted origin, directions to stratified light
 * points above the surface, tmax. Returns their number. */
static int shadow_rays(const bench *bn, size_t i, v3 *org, v3 *dirs, double *tmax)
{
	const origin *og = &bn->orig[i];
	int n = 0;
	if (!og->valid)
		return 0;
	*org = og->org;
	for (int k = 0; k < bn->spp; k++) {
		uint64_t key = hash64((uint64_t)i * MAX_SPP + (uint64_t)k);
		double u = ((k % bn->sx) + hash_unit(key)) / bn->sx, v = ((k / bn->sx) + hash_unit(~key)) / bn->sy;
		v3 q = v3_madd(v3_madd(bn->light_corner, bn->light_e1, u), bn->light_e2, v);
		v3 d = v3_sub(q, og->org);
		if (!(v3_dot(d, og->n) > 0))
			continue;
		dirs[n] = d;
		tmax[n++] = 1 - 0x1p-20;
	}
	return n;
}

/* A ray kernel: processes work items [begin, end), returns rays cast in *rays
 * and positive answers (hits or blocked rays) in *yes. */
typedef void (*kernel)(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes);

/* Primary rays through penumbra's bvh_closest. */
static void k_primary(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	bvh_hit h;
	for (size_t i = begin; i < end; i++)
		*yes += bvh_closest(bn->b, &bn->prim[i], &h);
	*rays += end - begin;
}

/* Primary rays through penumbra's bvh_closest_shared, 16 consecutive pixels
 * at a time (they share the camera's origin; any that does not is traced alone). */
static void k_primary_shared(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	v3 dirs[16];
	double tmax[16];
	bvh_hit h[16];
	uint8_t found[16];
	for (size_t i = begin; i < end; i += 16) {
		int n = end - i < 16 ? (int)(end - i) : 16, m = 0;
		v3 org = bn->prim[i].org;
		for (int k = 0; k < n; k++) {
			const bvh_ray *r = &bn->prim[i + k];
			if (r->org.x == org.x && r->org.y == org.y && r->org.z == org.z && r->tmin == bn->prim[i].tmin)
				dirs[m] = r->dir, tmax[m++] = r->tmax;
			else
				*yes += bvh_closest(bn->b, r, &h[0]);
		}
		*yes += (uint64_t)bvh_closest_shared(bn->b, org, bn->prim[i].tmin, dirs, tmax, m, h, found);
	}
	*rays += end - begin;
}

/* Shadow rays, one bvh_occluded each. */
static void k_shadow_single(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	v3 org, dirs[MAX_SPP];
	double tmax[MAX_SPP];
	for (size_t i = begin; i < end; i++) {
		int n = shadow_rays(bn, i, &org, dirs, tmax);
		for (int k = 0; k < n; k++) {
			bvh_ray r = { org, dirs[k], bn->tmin, tmax[k] };
			*yes += bvh_occluded(bn->b, &r);
		}
		*rays += (uint64_t)n;
	}
}

/* Shadow rays, one bvh_occluded_shared per point. */
static void k_shadow_shared(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	v3 org, dirs[MAX_SPP];
	double tmax[MAX_SPP];
	uint8_t hit[MAX_SPP];
	for (size_t i = begin; i < end; i++) {
		int n = shadow_rays(bn, i, &org, dirs, tmax);
		*yes += (uint64_t)bvh_occluded_shared(bn->b, org, bn->tmin, dirs, tmax, n, hit);
		*rays += (uint64_t)n;
	}
}

/* Incoherent rays, closest hit. */
static void k_inco_closest(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	bvh_hit h;
	for (size_t i = begin; i < end; i++)
		*yes += bvh_closest(bn->b, &bn->inco[i], &h);
	*rays += end - begin;
}

/* Incoherent rays, any hit. */
static void k_inco_any(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	for (size_t i = begin; i < end; i++)
		*yes += bvh_occluded(bn->b, &bn->inco[i]);
	*rays += end - begin;
}

#ifdef HAVE_EMBREE
/* A double vector as three floats. */
static void to_float3(v3 a, float f[3]) { f[0] = (float)a.x, f[1] = (float)a.y, f[2] = (float)a.z; }

/* Primary rays through Embree, one at a time. */
static void e_primary1(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	for (size_t i = begin; i < end; i++) {
		float o[3], d[3], t;
		to_float3(bn->prim[i].org, o), to_float3(bn->prim[i].dir, d);
		*yes += emb_closest1(bn->e, o, d, 0, INFINITY, &t) >= 0;
	}
	*rays += end - begin;
}

/* Primary rays through Embree in packets of 8 consecutive pixels. */
static void e_primary8(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	for (size_t i = begin; i < end; i += 8) {
		float o[8][3], d[8][3], tmax[8];
		long tri[8];
		int n = end - i < 8 ? (int)(end - i) : 8;
		for (int k = 0; k < n; k++) {
			to_float3(bn->prim[i + k].org, o[k]), to_float3(bn->prim[i + k].dir, d[k]);
			tmax[k] = INFINITY;
		}
		emb_closest8(bn->e, o, d, 0, tmax, n, tri);
		for (int k = 0; k < n; k++)
			*yes += tri[k] >= 0;
	}
	*rays += end - begin;
}

/* Shadow rays through Embree, one at a time. */
static void e_shadow1(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	v3 org, dirs[MAX_SPP];
	double tmax[MAX_SPP];
	for (size_t i = begin; i < end; i++) {
		int n = shadow_rays(bn, i, &org, dirs, tmax);
		float o[3], d[3];
		to_float3(org, o);
		for (int k = 0; k < n; k++) {
			to_float3(dirs[k], d);
			*yes += emb_occluded1(bn->e, o, d, (float)bn->tmin, (float)tmax[k]);
		}
		*rays += (uint64_t)n;
	}
}

/* Shadow rays through Embree in packets of 8 rays of one point. */
static void e_shadow8(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	v3 org, dirs[MAX_SPP];
	double tmax[MAX_SPP];
	for (size_t i = begin; i < end; i++) {
		int n = shadow_rays(bn, i, &org, dirs, tmax);
		float o[3], d[8][3], tm[8];
		uint8_t hit[8];
		to_float3(org, o);
		for (int k0 = 0; k0 < n; k0 += 8) {
			int m = n - k0 < 8 ? n - k0 : 8;
			for (int k = 0; k < m; k++)
				to_float3(dirs[k0 + k], d[k]), tm[k] = (float)tmax[k0 + k];
			emb_occluded8(bn->e, o, d, (float)bn->tmin, tm, m, hit);
			for (int k = 0; k < m; k++)
				*yes += hit[k];
		}
		*rays += (uint64_t)n;
	}
}

/* Incoherent rays through Embree, closest hit. */
static void e_inco_closest(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	for (size_t i = begin; i < end; i++) {
		float o[3], d[3], t;
		to_float3(bn->inco[i].org, o), to_float3(bn->inco[i].dir, d);
		*yes += emb_closest1(bn->e, o, d, (float)bn->inco[i].tmin, INFINITY, &t) >= 0;
	}
	*rays += end - begin;
}

/* Incoherent rays through Embree, any hit. */
static void e_inco_any(const bench *bn, size_t begin, size_t end, uint64_t *rays, uint64_t *yes)
{
	for (size_t i = begin; i < end; i++) {
		float o[3], d[3];
		to_float3(bn->inco[i].org, o), to_float3(bn->inco[i].dir, d);
		*yes += emb_occluded1(bn->e, o, d, (float)bn->inco[i].tmin, INFINITY);
	}
	*rays += end - begin;
}
#endif

/* A parallel run of one kernel over n items. */
typedef struct run {
	const bench *bn;
	kernel k;
	size_t n;
	atomic_size_t next;
	atomic_uint_fast64_t rays, yes;
	int embree;
	pthread_mutex_t lock;
	double cpu; /* processor seconds of all threads (under lock) */
} run;

/* Thread body: takes chunks of items until none is left. */
static void *run_thread(void *arg)
{
	run *r = arg;
	uint64_t rays = 0, yes = 0;
	double c0 = thread_cpu();
#ifdef HAVE_EMBREE
	if (r->embree)
		emb_thread_init();
#endif
	for (;;) {
		size_t i = atomic_fetch_add(&r->next, CHUNK);
		if (i >= r->n)
			break;
		r->k(r->bn, i, i + CHUNK < r->n ? i + CHUNK : r->n, &rays, &yes);
	}
	atomic_fetch_add(&r->rays, rays);
	atomic_fetch_add(&r->yes, yes);
	pthread_mutex_lock(&r->lock);
	r->cpu += thread_cpu() - c0;
	pthread_mutex_unlock(&r->lock);
	return NULL;
}

/* Runs kernel k over n items with nthreads threads; returns the seconds (wall
 * clock, or processor time with one thread: other processes do not count),
 * the rays and the answers. */
static double run_once(const bench *bn, kernel k, size_t n, int nthreads, int embree, uint64_t *rays, uint64_t *yes)
{
	run r = { .bn = bn, .k = k, .n = n, .embree = embree, .lock = PTHREAD_MUTEX_INITIALIZER };
	pthread_t th[64];
	atomic_init(&r.next, 0);
	atomic_init(&r.rays, 0);
	atomic_init(&r.yes, 0);
	double t0 = now();
	for (int i = 1; i < nthreads; i++)
		pthread_create(&th[i], NULL, run_thread, &r);
	run_thread(&r);
	for (int i = 1; i < nthreads; i++)
		pthread_join(th[i], NULL);
	double t = now() - t0;
	*rays = atomic_load(&r.rays);
	*yes = atomic_load(&r.yes);
	return nthreads == 1 ? r.cpu : t;
}

/* Best throughput (Mrays/s) of runs runs; the rays and answers in *rays, *yes. */
static double measure(const bench *bn, kernel k, size_t n, int nthreads, int runs, int embree, uint64_t *rays,
		      uint64_t *yes)
{
	double best = INFINITY;
	*rays = *yes = 0;
	for (int i = 0; i < runs; i++)
		best = fmin(best, run_once(bn, k, n, nthreads, embree, rays, yes));
	return (double)*rays / best / 1e6;
}

/* One line of the result table. */
static void report(const char *set, const char *who, double m1, double mt, uint64_t rays, uint64_t yes, double ref)
{
	printf("| %-22s | %-26s | %8.2f | %8.2f | %10.3f | %6.1f%% |", set, who, m1, mt, (double)rays / 1e6,
	       rays ? 100.0 * (double)yes / (double)rays : 0.0);
	if (ref > 0)
		printf(" %5.2f |\n", m1 / ref);
	else
		printf("     – |\n");
}

/* Measures one kernel with 1 and T threads and prints it (with its ratio to
 * ref, on one thread); returns the one-thread Mrays/s. */
static double bench_kernel(const bench *bn, const opts *o, const char *set, const char *who, kernel k, size_t n,
			   int embree, double ref)
{
	uint64_t rays, yes;
	if (o->only && !strstr(set, o->only) && !strstr(who, o->only))
		return 0;
	double m1 = measure(bn, k, n, 1, o->runs, embree, &rays, &yes);
	double mt = o->threads > 1 ? measure(bn, k, n, o->threads, o->runs, embree, &rays, &yes) : m1;
	report(set, who, m1, mt, rays, yes, ref);
	return m1;
}

/* Best build time of runs builds with nthreads threads (the last one kept in
 * *out): processor time with one thread, else wall-clock time. */
static double time_build(const scene *s, int nthreads, int runs, bvh **out)
{
	double best = INFINITY;
	for (int i = 0; i < runs; i++) {
		double t0 = nthreads == 1 ? thread_cpu() : now();
		bvh *b = bvh_build(s, nthreads);
		best = fmin(best, (nthreads == 1 ? thread_cpu() : now()) - t0);
		if (!b) {
			fprintf(stderr, "rays: out of memory building the hierarchy\n");
			exit(1);
		}
		if (out && i == runs - 1)
			*out = b;
		else
			bvh_free(b);
	}
	return best;
}

#ifdef HAVE_EMBREE
/* Builds the Embree scene of s with nthreads threads; returns seconds (best of runs). */
static double embree_build(const scene *s, int nthreads, int runs, emb **out)
{
	float *v = malloc(3 * s->npos * sizeof *v);
	uint32_t *ix = malloc(3 * s->ntris * sizeof *ix);
	double best = INFINITY;
	for (size_t i = 0; i < s->npos; i++)
		v[3 * i] = (float)s->pos[i].x, v[3 * i + 1] = (float)s->pos[i].y, v[3 * i + 2] = (float)s->pos[i].z;
	for (size_t i = 0; i < s->ntris; i++)
		for (int k = 0; k < 3; k++)
			ix[3 * i + k] = s->tris[i].v[k];
	for (int i = 0; i < runs; i++) {
		double t0 = now();
		emb *e = emb_new(v, s->npos, ix, s->ntris, nthreads);
		best = fmin(best, now() - t0); /* wall clock: Embree builds in threads of its own */
		if (out && i == runs - 1)
			*out = e;
		else
			emb_free(e);
	}
	free(v);
	free(ix);
	return best;
}
#endif

/* Prints the build times of penumbra (and Embree) with 1 and T threads. */
static void bench_builds(bench *bn, const opts *o)
{
	double p1 = time_build(&bn->s, 1, o->runs, NULL);
	double pt = time_build(&bn->s, o->threads, o->runs, &bn->b);
	printf("build: penumbra %.3f s (1 thread, CPU time), %.3f s (%d threads, wall); %zu nodes, %.1f MB\n", p1, pt,
	       o->threads,
	       bvh_node_count(bn->b), (double)bvh_memory(bn->b) / 1048576.0);
#ifdef HAVE_EMBREE
	double e1 = embree_build(&bn->s, 1, o->runs, NULL);
	double et = embree_build(&bn->s, o->threads, o->runs, &bn->e);
	printf("build: Embree %.3f s (1 thread), %.3f s (%d threads)\n", e1, et, o->threads);
#endif
}

/* Prints the throughput table of one scene. */
static void bench_rays(bench *bn, const opts *o)
{
	double ref = 0;
	char shadow[64];
	snprintf(shadow, sizeof shadow, "shadow any-hit, %d spp", o->spp);
	printf("\n| rays | tracer | 1 thread Mrays/s (CPU time) | %d threads Mrays/s (wall) | Mrays | hit | vs best Embree |\n",
	       o->threads);
	printf("|---|---|---:|---:|---:|---:|---:|\n");
#ifdef HAVE_EMBREE
	double e1 = bench_kernel(bn, o, "primary closest", "Embree rtcIntersect1", e_primary1, bn->npix, 1, 0);
	double e8 = bench_kernel(bn, o, "primary closest", "Embree rtcIntersect8", e_primary8, bn->npix, 1, 0);
	ref = fmax(e1, e8);
#endif
	bench_kernel(bn, o, "primary closest", "penumbra bvh_closest", k_primary, bn->npix, 0, ref);
	bench_kernel(bn, o, "primary closest", "penumbra bvh_closest_shared", k_primary_shared, bn->npix, 0, ref);
#ifdef HAVE_EMBREE
	e1 = bench_kernel(bn, o, shadow, "Embree rtcOccluded1", e_shadow1, bn->npix, 1, 0);
	e8 = bench_kernel(bn, o, shadow, "Embree rtcOccluded8", e_shadow8, bn->npix, 1, 0);
	ref = fmax(e1, e8);
#endif
	bench_kernel(bn, o, shadow, "penumbra bvh_occluded", k_shadow_single, bn->npix, 0, ref);
	bench_kernel(bn, o, shadow, "penumbra bvh_occluded_shared", k_shadow_shared, bn->npix, 0, ref);
#ifdef HAVE_EMBREE
	ref = bench_kernel(bn, o, "incoherent closest", "Embree rtcIntersect1", e_inco_closest, bn->ninco, 1, 0);
#endif
	bench_kernel(bn, o, "incoherent closest", "penumbra bvh_closest", k_inco_closest, bn->ninco, 0, ref);
#ifdef HAVE_EMBREE
	ref = bench_kernel(bn, o, "incoherent any-hit", "Embree rtcOccluded1", e_inco_any, bn->ninco, 1, 0);
#endif
	bench_kernel(bn, o, "incoherent any-hit", "penumbra bvh_occluded", k_inco_any, bn->ninco, 0, ref);
}

/* Frees everything of one scene's benchmark. */
static void bench_free(bench *bn)
{
	bvh_free(bn->b);
#ifdef HAVE_EMBREE
	emb_free(bn->e);
#endif
	free(bn->prim);
	free(bn->orig);
	free(bn->inco);
	scene_free(&bn->s);
}

/* The whole benchmark of one mesh. */
static int bench_mesh(const char *path, const opts *o)
{
	bench bn = { 0 };
	if (load_scene(path, &bn.s) != 0 || setup_camera(&bn, o) != 0)
		return -1;
	printf("\n## %s: %zu triangles (mesh and floor), %dx%d\n\n", path, bn.s.ntris, o->width, o->height);
	bn.lift = 0x1p-20 * 350;
	bn.tmin = 0x1p-32 * 350 / 8;
	bn.light_corner = v3_make(-1.6 - 0.75, 4, -1.4 - 0.75);
	bn.light_e1 = v3_make(1.5, 0, 0);
	bn.light_e2 = v3_make(0, 0, 1.5);
	bn.spp = o->spp;
	for (bn.sx = (int)sqrt((double)o->spp); o->spp % bn.sx; bn.sx--)
		;
	bn.sy = o->spp / bn.sx;
	bench_builds(&bn, o);
	if (setup_primary(&bn, o) != 0 || setup_incoherent(&bn, o->incoherent) != 0)
		return -1;
	bench_rays(&bn, o);
	bench_free(&bn);
	return 0;
}

/* A torus of about n triangles, for the build-time test of large inputs. */
static int torus_scene(size_t n, scene *s)
{
	size_t nu = (size_t)sqrt((double)n / 2 * 4), nv = n / 2 / nu;
	*s = (scene){ 0 };
	s->pos = malloc(nu * nv * sizeof *s->pos);
	s->tris = malloc(2 * nu * nv * sizeof *s->tris);
	if (!s->pos || !s->tris)
		return -1;
	for (size_t i = 0; i < nu; i++)
		for (size_t j = 0; j < nv; j++) {
			double a = 2 * 3.14159265358979323846 * (double)i / (double)nu;
			double b = 2 * 3.14159265358979323846 * (double)j / (double)nv;
			s->pos[i * nv + j] = v3_make((1 + 0.3 * cos(b)) * cos(a), 0.3 * sin(b), (1 + 0.3 * cos(b)) * sin(a));
		}
	for (size_t i = 0; i < nu; i++)
		for (size_t j = 0; j < nv; j++) {
			uint32_t p = (uint32_t)(i * nv + j), q = (uint32_t)(((i + 1) % nu) * nv + j);
			uint32_t p1 = (uint32_t)(i * nv + (j + 1) % nv), q1 = (uint32_t)(((i + 1) % nu) * nv + (j + 1) % nv);
			scene_tri t = { { p, q, q1 }, { SCENE_NONE, SCENE_NONE, SCENE_NONE }, 0, 0, 0 };
			s->tris[s->ntris++] = t;
			t.v[1] = q1, t.v[2] = p1;
			s->tris[s->ntris++] = t;
		}
	s->npos = nu * nv;
	return 0;
}

/* Build time and memory for a synthetic mesh of n triangles. */
static int bench_synthetic(size_t n, const opts *o)
{
	scene s;
	if (torus_scene(n, &s) != 0)
		return -1;
	double rss0 = peak_rss_mb();
	printf("\n## synthetic torus: %zu triangles\n\n", s.ntris);
	for (int t = 1; t <= o->threads; t = t == o->threads ? t + 1 : o->threads) {
		bvh *b = NULL;
		double sec = time_build(&s, t, 1, &b);
		printf("build: %d thread%s %.2f s (%s), %zu nodes, %.0f MB hierarchy, peak RSS %.0f MB (scene %.0f MB)\n",
		       t, t > 1 ? "s" : "", sec, t > 1 ? "wall" : "CPU time", bvh_node_count(b),
		       (double)bvh_memory(b) / 1048576.0, peak_rss_mb(), rss0);
		bvh_free(b);
	}
	scene_free(&s);
	return 0;
}

/* Parses the options; returns the index of the first model argument. */
static int parse_opts(int argc, char **argv, opts *o)
{
	*o = (opts){ .threads = 2, .runs = 3, .spp = 32, .width = 1280, .height = 720, .incoherent = 1 << 20 };
	int i = 1;
	for (; i < argc && argv[i][0] == '-'; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (!v)
			break;
		if (!strcmp(a, "-t"))
			o->threads = atoi(v);
		else if (!strcmp(a, "-r"))
			o->runs = atoi(v);
		else if (!strcmp(a, "-s"))
			o->spp = atoi(v);
		else if (!strcmp(a, "-W"))
			o->width = atoi(v);
		else if (!strcmp(a, "-H"))
			o->height = atoi(v);
		else if (!strcmp(a, "-n"))
			o->incoherent = (size_t)atol(v);
		else if (!strcmp(a, "--synthetic"))
			o->synthetic = (size_t)atol(v);
		else if (!strcmp(a, "--only"))
			o->only = v;
		else
			break;
		i++;
	}
	if (o->threads < 1 || o->threads > 64 || o->runs < 1 || o->spp < 1 || o->spp > MAX_SPP || o->width < 1 ||
	    o->height < 1 || o->incoherent < 1)
		return -1;
	return i;
}

int main(int argc, char **argv)
{
	opts o;
	int first = parse_opts(argc, argv, &o);
	if (first < 0 || (first >= argc && !o.synthetic)) {
		fprintf(stderr, "usage: rays [-t THREADS] [-r RUNS] [-s SAMPLES] [-W W] [-H H] [-n INCOHERENT]\n"
				"            [--only TEXT] [--synthetic TRIANGLES] MESH.off ...\n");
		return 2;
	}
	int rc = 0;
	for (int i = first; i < argc; i++)
		rc |= bench_mesh(argv[i], &o) != 0;
	if (o.synthetic)
		rc |= bench_synthetic(o.synthetic, &o) != 0;
	return rc;
}
