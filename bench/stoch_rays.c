/* bench/stoch_rays.c: the stochastic mode end to end against Embree 3 casting
 * the same shadow rays, in one run (issue 4's benchmark).
 *
 * For each sample count it renders the scene (default scenes/armadillo.scn,
 * 1280x720, area estimator) three ways, RUNS times each, and keeps the best:
 *   penumbra   the stochastic mode as the command runs it (own BVH);
 *   with Embree  the same render with every batch of shadow rays cast by
 *              Embree instead (packets of 8 rays of one point): only the ray
 *              caster differs, so the difference of the times is the rays';
 *   replay     the same render again, recording the batches of shadow rays
 *              it casts (origin, tmin, directions, tmax: the rays exactly);
 *              every CHUNK rays a thread replays its record through
 *              penumbra's bvh_occluded_shared, Embree's rtcOccluded8 and
 *              rtcOccluded16, timing each on its own processor-time clock.
 * It prints the rays and the share blocked as each tracer found it (they
 * agree but for rounding), the ray rates of the replays and their ratio, the
 * render times in processor seconds of all threads (robust to other load on
 * a shared machine) as penumbra runs it, with Embree casting, and for
 * Embree's rays alone at its replay rate, with their ratios to penumbra's
 * render, and the wall times with the share of the cores the run had.
 *
 * Build (from a build tree where libpenumbra.a exists; SRC is the source
 * tree), or `make bench-stoch` which builds and runs it:
 *   cc -std=c11 -O2 -D_POSIX_C_SOURCE=200809L -I$SRC/src -I$SRC/bench \
 *      $SRC/bench/stoch_rays.c $SRC/bench/embree_rays.c libpenumbra.a \
 *      -lembree3 -lOpenEXRCore -lpng -lpthread -lm -o bench/stoch-rays
 * Run:
 *   bench/stoch-rays [-t THREADS] [-r RUNS] [-W W] [-H H] [-c CHUNK]
 *                    [-s SAMPLES]... [SCENE]
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bvh.h"
#include "embree_rays.h"
#include "image.h"
#include "render.h"
#include "scene.h"
#include "sdl.h"
#include "status.h"

/* Most sample counts on one command line. */
#define MAX_SETS 8

/* Settings from the command line. */
typedef struct opts {
	int threads, runs, width, height;
	size_t chunk; /* rays a thread records before it replays them */
	int spp[MAX_SETS], nspp;
	const char *scene;
} opts;

/* One recorded batch: rays org + t dirs[k], tmin < t < tmax[k], k in [first, first + n). */
typedef struct rec_batch {
	v3 org;
	double tmin;
	size_t first;
	int n;
} rec_batch;

typedef struct replay replay;

/* The rays one thread has recorded since its last replay. */
typedef struct recorder {
	const replay *owner;
	unsigned gen;          /* the owner's generation it records for */
	rec_batch *batch;
	size_t nbatch, cap_batch;
	v3 *dirs;
	double *tmax;
	size_t nrays, cap_rays;
	struct recorder *next;
} recorder;

/* What the replays of one render measured (sums over threads). */
typedef struct replay_sums {
	double sec[3];         /* processor seconds: penumbra, Embree 8, Embree 16 */
	uint64_t rays, blocked[3];
} replay_sums;

/* The shared state of the tracers given to the renders. */
struct replay {
	const bvh *b;
	emb *e;
	size_t chunk;
	pthread_mutex_t lock;
	recorder *all;         /* every thread's recorder, for the last replay and freeing */
	unsigned gen;          /* renders finished: a thread kept from an earlier one starts afresh */
	replay_sums sums;      /* under lock */
};

/* The calling thread's recorder (bench-only state: a thread records for one replay at a time). */
static _Thread_local recorder *thread_rec;

/* Seconds on a monotonic clock. */
static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Seconds of processor time of the given clock. */
static double cpu_clock(clockid_t id)
{
	struct timespec ts;
	clock_gettime(id, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A double vector as three floats. */
static void to_float3(v3 a, float f[3]) { f[0] = (float)a.x, f[1] = (float)a.y, f[2] = (float)a.z; }

/* Casts n rays from one origin through Embree in packets of width 8 or 16;
 * returns the number blocked. */
static int emb_cast(const emb *e, int width, v3 org, double tmin, const v3 *dirs, const double *tmax, int n,
		    uint8_t *hit)
{
	float o[3], d[16][3], tm[16];
	int blocked = 0;
	to_float3(org, o);
	for (int k0 = 0; k0 < n; k0 += width) {
		int m = n - k0 < width ? n - k0 : width;
		for (int k = 0; k < m; k++)
			to_float3(dirs[k0 + k], d[k]), tm[k] = (float)tmax[k0 + k];
		if (width == 16)
			emb_occluded16(e, o, (const float (*)[3])d, (float)tmin, tm, m, hit + k0);
		else
			emb_occluded8(e, o, (const float (*)[3])d, (float)tmin, tm, m, hit + k0);
		for (int k = 0; k < m; k++)
			blocked += hit[k0 + k];
	}
	return blocked;
}

/* The stochastic mode's ray caster through Embree (packets of 8). */
static int trace_embree(void *ctx, v3 org, double tmin, const v3 *dirs, const double *tmax, int n, uint8_t *hit)
{
	const replay *rp = ctx;
	return emb_cast(rp->e, 8, org, tmin, dirs, tmax, n, hit);
}

/* Grows the recorder to hold n more rays and one more batch; -1 when out of memory. */
static int rec_reserve(recorder *r, int n)
{
	if (r->nbatch == r->cap_batch) {
		size_t nc = r->cap_batch ? 2 * r->cap_batch : 4096;
		rec_batch *b = realloc(r->batch, nc * sizeof *b);
		if (!b)
			return -1;
		r->batch = b, r->cap_batch = nc;
	}
	if (r->nrays + (size_t)n > r->cap_rays) {
		size_t nc = r->cap_rays ? 2 * r->cap_rays : 65536;
		while (nc < r->nrays + (size_t)n)
			nc *= 2;
		v3 *d = realloc(r->dirs, nc * sizeof *d);
		if (d)
			r->dirs = d;
		double *t = realloc(r->tmax, nc * sizeof *t);
		if (t)
			r->tmax = t;
		if (!d || !t)
			return -1;
		r->cap_rays = nc;
	}
	return 0;
}

/* Replays the recorded batches of r through one tracer (0 penumbra, 1 Embree
 * 8, 2 Embree 16); returns the rays blocked and the processor seconds in *sec. */
static uint64_t replay_one(const replay *rp, const recorder *r, int tracer, uint8_t *hit, double *sec)
{
	uint64_t blocked = 0;
	double t0 = cpu_clock(CLOCK_THREAD_CPUTIME_ID);
	for (size_t i = 0; i < r->nbatch; i++) {
		const rec_batch *b = &r->batch[i];
		const v3 *d = r->dirs + b->first;
		const double *tm = r->tmax + b->first;
		if (tracer == 0)
			blocked += (uint64_t)bvh_occluded_shared(rp->b, b->org, b->tmin, d, tm, b->n, hit);
		else
			blocked += (uint64_t)emb_cast(rp->e, tracer == 1 ? 8 : 16, b->org, b->tmin, d, tm, b->n, hit);
	}
	*sec = cpu_clock(CLOCK_THREAD_CPUTIME_ID) - t0;
	return blocked;
}

/* Replays r's record through the three tracers, adds the results to rp's sums, empties r. */
static void replay_flush(replay *rp, recorder *r)
{
	uint8_t hit[1024];
	replay_sums s = { { 0 }, 0, { 0 } };
	for (size_t i = 0; i < r->nbatch; i++)
		if (r->batch[i].n > (int)sizeof hit)
			return; /* never: the stochastic mode casts at most 64 rays at once */
	for (int k = 0; k < 3; k++)
		s.blocked[k] = replay_one(rp, r, k, hit, &s.sec[k]);
	pthread_mutex_lock(&rp->lock);
	for (int k = 0; k < 3; k++)
		rp->sums.sec[k] += s.sec[k], rp->sums.blocked[k] += s.blocked[k];
	rp->sums.rays += r->nrays;
	pthread_mutex_unlock(&rp->lock);
	r->nbatch = r->nrays = 0;
}

/* The calling thread's recorder for rp, made and registered on first use. */
static recorder *rec_get(replay *rp)
{
	pthread_mutex_lock(&rp->lock);
	unsigned gen = rp->gen;
	pthread_mutex_unlock(&rp->lock);
	if (thread_rec && thread_rec->owner == rp && thread_rec->gen == gen)
		return thread_rec;
	recorder *r = calloc(1, sizeof *r);
	if (!r)
		return NULL;
	r->owner = rp, r->gen = gen;
	pthread_mutex_lock(&rp->lock);
	r->next = rp->all, rp->all = r;
	pthread_mutex_unlock(&rp->lock);
	return thread_rec = r;
}

/* The stochastic mode's ray caster that answers through penumbra's BVH and
 * records the rays for the replays. */
static int trace_record(void *ctx, v3 org, double tmin, const v3 *dirs, const double *tmax, int n, uint8_t *hit)
{
	replay *rp = ctx;
	int blocked = bvh_occluded_shared(rp->b, org, tmin, dirs, tmax, n, hit);
	recorder *r = rec_get(rp);
	if (!r || rec_reserve(r, n) != 0) {
		fprintf(stderr, "stoch-rays: out of memory recording rays\n");
		exit(1);
	}
	r->batch[r->nbatch++] = (rec_batch){ org, tmin, r->nrays, n };
	memcpy(r->dirs + r->nrays, dirs, (size_t)n * sizeof *dirs);
	memcpy(r->tmax + r->nrays, tmax, (size_t)n * sizeof *tmax);
	r->nrays += (size_t)n;
	if (r->nrays >= rp->chunk)
		replay_flush(rp, r);
	return blocked;
}

/* Replays what every recorder still holds and frees them all. */
static void replay_finish(replay *rp)
{
	while (rp->all) {
		recorder *r = rp->all;
		rp->all = r->next;
		replay_flush(rp, r);
		free(r->batch), free(r->dirs), free(r->tmax), free(r);
	}
	rp->gen++;
	thread_rec = NULL;
}

/* One render's times and counters. */
typedef struct render_run {
	double wall, cpu, render; /* seconds: wall clock, processor (all threads), render phase */
	uint64_t rays, blocked;
} render_run;

/* Renders s with o once; false on failure. */
static bool render_once(const scene *s, const render_opts *o, render_run *out)
{
	img *im = NULL;
	render_stats st;
	char err[512];
	double w0 = now(), c0 = cpu_clock(CLOCK_PROCESS_CPUTIME_ID);
	int rc = render_image(s, o, &im, &st, err, sizeof err);
	out->cpu = cpu_clock(CLOCK_PROCESS_CPUTIME_ID) - c0;
	out->wall = now() - w0;
	if (rc != PN_EXIT_OK) {
		fprintf(stderr, "stoch-rays: %s\n", err);
		return false;
	}
	out->render = st.time_render;
	out->rays = st.stoch.shadow_rays;
	out->blocked = st.stoch.occluded;
	img_free(im);
	return true;
}

/* Keeps in *best the smaller times of *best and r (the counters of r). */
static void keep_best(render_run *best, const render_run *r, int first)
{
	if (first) {
		*best = *r;
		return;
	}
	best->wall = fmin(best->wall, r->wall);
	best->cpu = fmin(best->cpu, r->cpu);
	best->render = fmin(best->render, r->render);
}

/* The Embree scene of s's shadow-casting triangles; NULL on error. */
static emb *embree_scene(const scene *s, int threads)
{
	float *v = malloc(3 * s->npos * sizeof *v + 1);
	uint32_t *ix = malloc(3 * s->ntris * sizeof *ix + 1);
	size_t nt = 0;
	emb *e = NULL;
	if (v && ix) {
		for (size_t i = 0; i < s->npos; i++)
			to_float3(s->pos[i], v + 3 * i);
		for (size_t i = 0; i < s->ntris; i++) {
			if (s->tris[i].flags & SCENE_TRI_NO_SHADOW)
				continue;
			for (int k = 0; k < 3; k++)
				ix[3 * nt + k] = s->tris[i].v[k];
			nt++;
		}
		e = emb_new(v, s->npos, ix, nt, threads);
	}
	free(v);
	free(ix);
	return e;
}

/* Share of rays blocked, in percent. */
static double pct(uint64_t part, uint64_t all) { return all ? 100.0 * (double)part / (double)all : 0; }

/* Prints the results of one sample count: ray rates from the replays,
 * render times in processor seconds (all threads; robust to other load on
 * the machine) and wall seconds. */
static void print_set(int spp, const render_run *pen, const render_run *emb_run, const replay_sums *rs, int threads)
{
	double mp = (double)rs->rays / rs->sec[0] / 1e6, m8 = (double)rs->rays / rs->sec[1] / 1e6;
	double m16 = (double)rs->rays / rs->sec[2] / 1e6, me = fmax(m8, m16);
	double alone = (double)pen->rays / (me * 1e6); /* processor seconds of Embree's rays alone */
	printf("| %d | %.1f | %.2f / %.2f / %.2f | %.2f | %.2f | %.2f | **%.2f** | %.2f | %.2f | %.2f | %.2f | %.2f | "
	       "%.2f / %.2f (%.2f / %.2f) |\n",
	       spp, (double)pen->rays / 1e6, pct(rs->blocked[0], rs->rays), pct(rs->blocked[1], rs->rays),
	       pct(rs->blocked[2], rs->rays), mp, m8, m16, mp / me, pen->cpu, emb_run->cpu, emb_run->cpu / pen->cpu,
	       alone, alone / pen->cpu, pen->render, emb_run->render, pen->cpu / pen->wall / threads,
	       emb_run->cpu / emb_run->wall / threads);
	if (pen->rays != emb_run->rays || pen->rays != rs->rays)
		printf("(the renders cast different numbers of rays: %llu, %llu, %llu)\n", (unsigned long long)pen->rays,
		       (unsigned long long)emb_run->rays, (unsigned long long)rs->rays);
}

/* Measures one sample count: the three renders, best of o->runs each. */
static int bench_set(const scene *s, const opts *o, replay *rp, int spp)
{
	render_opts ro = render_defaults();
	render_run pen = { 0 }, with_emb = { 0 }, r;
	replay_sums best = { { INFINITY, INFINITY, INFINITY }, 0, { 0 } };
	ro.width = o->width, ro.height = o->height, ro.threads = o->threads;
	ro.mode = RENDER_STOCHASTIC;
	ro.stoch.samples = spp;
	for (int i = 0; i < o->runs; i++) {
		ro.stoch.trace = NULL, ro.stoch.trace_ctx = NULL;
		if (!render_once(s, &ro, &r))
			return -1;
		keep_best(&pen, &r, i == 0);
		ro.stoch.trace = trace_embree, ro.stoch.trace_ctx = rp;
		if (!render_once(s, &ro, &r))
			return -1;
		keep_best(&with_emb, &r, i == 0);
		memset(&rp->sums, 0, sizeof rp->sums);
		ro.stoch.trace = trace_record;
		if (!render_once(s, &ro, &r))
			return -1;
		replay_finish(rp);
		for (int k = 0; k < 3; k++)
			best.sec[k] = fmin(best.sec[k], rp->sums.sec[k]), best.blocked[k] = rp->sums.blocked[k];
		best.rays = rp->sums.rays;
	}
	print_set(spp, &pen, &with_emb, &best, o->threads);
	fflush(stdout);
	return 0;
}

/* Parses the options; false on a bad one. */
static bool parse_opts(int argc, char **argv, opts *o)
{
	*o = (opts){ .threads = 2, .runs = 3, .width = 1280, .height = 720, .chunk = 1 << 18,
		     .scene = "scenes/armadillo.scn" };
	int i = 1;
	for (; i + 1 < argc && argv[i][0] == '-'; i += 2) {
		const char *a = argv[i], *v = argv[i + 1];
		if (!strcmp(a, "-t"))
			o->threads = atoi(v);
		else if (!strcmp(a, "-r"))
			o->runs = atoi(v);
		else if (!strcmp(a, "-W"))
			o->width = atoi(v);
		else if (!strcmp(a, "-H"))
			o->height = atoi(v);
		else if (!strcmp(a, "-c"))
			o->chunk = (size_t)atol(v);
		else if (!strcmp(a, "-s") && o->nspp < MAX_SETS)
			o->spp[o->nspp++] = atoi(v);
		else
			return false;
	}
	if (i < argc)
		o->scene = argv[i++];
	if (!o->nspp)
		o->spp[0] = 32, o->spp[1] = 256, o->nspp = 2;
	for (int k = 0; k < o->nspp; k++)
		if (o->spp[k] < 1 || o->spp[k] > 1 << 16)
			return false;
	return i == argc && o->threads >= 1 && o->threads <= 256 && o->runs >= 1 && o->width >= 1 &&
	       o->height >= 1 && o->chunk >= 1;
}

int main(int argc, char **argv)
{
	opts o;
	if (!parse_opts(argc, argv, &o)) {
		fprintf(stderr, "usage: stoch-rays [-t THREADS] [-r RUNS] [-W W] [-H H] [-c CHUNK] [-s SAMPLES]... "
				"[SCENE]\n");
		return 2;
	}
	sdl_opts so = { NULL, 0, stderr, true, 20, o.width, o.height };
	scene s = { 0 };
	if (sdl_load_file(o.scene, &so, &s) != PN_EXIT_OK)
		return 1;
	replay rp = { .chunk = o.chunk, .lock = PTHREAD_MUTEX_INITIALIZER };
	bvh *b = bvh_build(&s, o.threads);
	rp.b = b;
	rp.e = embree_scene(&s, o.threads);
	if (!b || !rp.e) {
		fprintf(stderr, "stoch-rays: cannot build the hierarchies\n");
		return 1;
	}
	printf("## %s: %zu triangles, %dx%d, %d threads, area estimator, best of %d\n\n", o.scene, s.ntris, o.width,
	       o.height, o.threads, o.runs);
	printf("| samples | Mrays | blocked %%: penumbra / Embree 8 / 16 | penumbra Mrays/s | Embree 8 Mrays/s | "
	       "Embree 16 Mrays/s | ray ratio | render, processor s | with Embree casting | ratio | Embree's rays "
	       "alone | ratio | wall s: render / with Embree (share of %d cores) |\n", o.threads);
	printf("|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
	int rc = 0;
	for (int k = 0; k < o.nspp && rc == 0; k++)
		rc = bench_set(&s, &o, &rp, o.spp[k]);
	printf("\nMrays/s: per thread, processor time, replaying the render's recorded shadow rays; ray ratio: "
	       "penumbra over the faster Embree packet. Render: the whole stochastic render (primary rays, "
	       "sampling, shading), processor seconds of all threads, as penumbra runs it and with Embree "
	       "casting its shadow rays; ratio: the second over the first. Embree's rays alone: the render's "
	       "shadow rays at the faster Embree rate, processor seconds; ratio: that over penumbra's whole "
	       "render. Wall: the render phase; in brackets the share of %d cores the run had.\n", o.threads);
	emb_free(rp.e);
	bvh_free(b);
	scene_free(&s);
	return rc ? 1 : 0;
}
