/* embree_rays.h: the same rays through Embree 3, for bench/rays to compare
 * against (compiled only when libembree-dev is installed) [emb_]. */
#ifndef PENUMBRA_BENCH_EMBREE_RAYS_H
#define PENUMBRA_BENCH_EMBREE_RAYS_H

#include <stddef.h>
#include <stdint.h>

typedef struct emb emb;

/* Builds an Embree scene of nt triangles (indices idx, 3 per triangle) over
 * nv float vertices (3 per vertex) with nthreads build threads; NULL on error. */
emb *emb_new(const float *verts, size_t nv, const uint32_t *idx, size_t nt, int nthreads);
/* Frees the scene and its device. */
void emb_free(emb *e);
/* Prepares the calling thread for tracing (flush-to-zero, as Embree advises). */
void emb_thread_init(void);
/* Closest hit of one ray; returns the triangle or -1, t in *t. */
long emb_closest1(const emb *e, const float org[3], const float dir[3], float tmin, float tmax, float *t);
/* Any hit of one ray. */
int emb_occluded1(const emb *e, const float org[3], const float dir[3], float tmin, float tmax);
/* Closest hits of n (<= 8) rays in one packet; tri[i] = -1 for a miss. */
void emb_closest8(const emb *e, const float (*org)[3], const float (*dir)[3], float tmin, const float *tmax,
		  int n, long *tri);
/* Any hits of n (<= 8) rays from one origin in one packet; hit[i] is 0 or 1. */
void emb_occluded8(const emb *e, const float org[3], const float (*dir)[3], float tmin, const float *tmax,
		   int n, uint8_t *hit);
/* Any hits of n (<= 16) rays from one origin in one packet of 16; hit[i] is 0 or 1. */
void emb_occluded16(const emb *e, const float org[3], const float (*dir)[3], float tmin, const float *tmax,
		    int n, uint8_t *hit);

#endif
