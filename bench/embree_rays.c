/* embree_rays.c: the same rays through Embree 3 (see embree_rays.h). Built
 * only when libembree-dev is installed; penumbra itself never uses it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include "embree_rays.h"

/* An Embree device with one committed triangle scene. */
struct emb {
	RTCDevice dev;
	RTCScene scene;
};

/* Builds an Embree scene of nt triangles over nv float vertices; NULL on error. */
emb *emb_new(const float *verts, size_t nv, const uint32_t *idx, size_t nt, int nthreads)
{
	char cfg[64];
	snprintf(cfg, sizeof cfg, "threads=%d", nthreads);
	emb *e = calloc(1, sizeof *e);
	if (!e || !(e->dev = rtcNewDevice(cfg))) {
		free(e);
		return NULL;
	}
	e->scene = rtcNewScene(e->dev);
	RTCGeometry g = rtcNewGeometry(e->dev, RTC_GEOMETRY_TYPE_TRIANGLE);
	float *vb = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv);
	unsigned *ib = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt);
	for (size_t i = 0; i < 3 * nv; i++)
		vb[i] = verts[i];
	for (size_t i = 0; i < 3 * nt; i++)
		ib[i] = idx[i];
	rtcCommitGeometry(g);
	rtcAttachGeometry(e->scene, g);
	rtcReleaseGeometry(g);
	rtcCommitScene(e->scene);
	if (rtcGetDeviceError(e->dev) != RTC_ERROR_NONE) {
		emb_free(e);
		return NULL;
	}
	return e;
}

/* Frees the scene and its device. */
void emb_free(emb *e)
{
	if (!e)
		return;
	if (e->scene)
		rtcReleaseScene(e->scene);
	rtcReleaseDevice(e->dev);
	free(e);
}

/* Prepares the calling thread for tracing (flush-to-zero, as Embree advises). */
void emb_thread_init(void)
{
	_MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
	_MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

/* Fills an Embree ray. */
static void ray_set(struct RTCRay *r, const float org[3], const float dir[3], float tmin, float tmax)
{
	r->org_x = org[0], r->org_y = org[1], r->org_z = org[2];
	r->dir_x = dir[0], r->dir_y = dir[1], r->dir_z = dir[2];
	r->tnear = tmin, r->tfar = tmax;
	r->time = 0, r->mask = UINT32_MAX, r->id = 0, r->flags = 0;
}

/* Closest hit of one ray; returns the triangle or -1, t in *t. */
long emb_closest1(const emb *e, const float org[3], const float dir[3], float tmin, float tmax, float *t)
{
	struct RTCIntersectContext ctx;
	struct RTCRayHit rh;
	rtcInitIntersectContext(&ctx);
	ray_set(&rh.ray, org, dir, tmin, tmax);
	rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
	rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
	rtcIntersect1(e->scene, &ctx, &rh);
	*t = rh.ray.tfar;
	return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1 : (long)rh.hit.primID;
}

/* Any hit of one ray. */
int emb_occluded1(const emb *e, const float org[3], const float dir[3], float tmin, float tmax)
{
	struct RTCIntersectContext ctx;
	struct RTCRay r;
	rtcInitIntersectContext(&ctx);
	ray_set(&r, org, dir, tmin, tmax);
	rtcOccluded1(e->scene, &ctx, &r);
	return r.tfar == -INFINITY;
}

/* Closest hits of n (<= 8) rays in one packet; tri[i] = -1 for a miss. */
void emb_closest8(const emb *e, const float (*org)[3], const float (*dir)[3], float tmin, const float *tmax,
		  int n, long *tri)
{
	struct RTCIntersectContext ctx;
	struct RTCRayHit8 rh __attribute__((aligned(32)));
	int valid[8] __attribute__((aligned(32)));
	rtcInitIntersectContext(&ctx);
	for (int i = 0; i < 8; i++) {
		int j = i < n ? i : 0;
		valid[i] = i < n ? -1 : 0;
		rh.ray.org_x[i] = org[j][0], rh.ray.org_y[i] = org[j][1], rh.ray.org_z[i] = org[j][2];
		rh.ray.dir_x[i] = dir[j][0], rh.ray.dir_y[i] = dir[j][1], rh.ray.dir_z[i] = dir[j][2];
		rh.ray.tnear[i] = tmin, rh.ray.tfar[i] = tmax[j];
		rh.ray.time[i] = 0, rh.ray.mask[i] = UINT32_MAX, rh.ray.id[i] = 0, rh.ray.flags[i] = 0;
		rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
	}
	rtcIntersect8(valid, e->scene, &ctx, &rh);
	for (int i = 0; i < n; i++)
		tri[i] = rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID ? -1 : (long)rh.hit.primID[i];
}

/* Any hits of n (<= 8) rays from one origin in one packet; hit[i] is 0 or 1. */
void emb_occluded8(const emb *e, const float org[3], const float (*dir)[3], float tmin, const float *tmax,
		   int n, uint8_t *hit)
{
	struct RTCIntersectContext ctx;
	struct RTCRay8 r __attribute__((aligned(32)));
	int valid[8] __attribute__((aligned(32)));
	rtcInitIntersectContext(&ctx);
	for (int i = 0; i < 8; i++) {
		int j = i < n ? i : 0;
		valid[i] = i < n ? -1 : 0;
		r.org_x[i] = org[0], r.org_y[i] = org[1], r.org_z[i] = org[2];
		r.dir_x[i] = dir[j][0], r.dir_y[i] = dir[j][1], r.dir_z[i] = dir[j][2];
		r.tnear[i] = tmin, r.tfar[i] = tmax[j];
		r.time[i] = 0, r.mask[i] = UINT32_MAX, r.id[i] = 0, r.flags[i] = 0;
	}
	rtcOccluded8(valid, e->scene, &ctx, &r);
	for (int i = 0; i < n; i++)
		hit[i] = r.tfar[i] == -INFINITY;
}

/* Any hits of n (<= 16) rays from one origin in one packet of 16; hit[i] is 0 or 1. */
void emb_occluded16(const emb *e, const float org[3], const float (*dir)[3], float tmin, const float *tmax,
		    int n, uint8_t *hit)
{
	struct RTCIntersectContext ctx;
	struct RTCRay16 r __attribute__((aligned(64)));
	int valid[16] __attribute__((aligned(64)));
	rtcInitIntersectContext(&ctx);
	for (int i = 0; i < 16; i++) {
		int j = i < n ? i : 0;
		valid[i] = i < n ? -1 : 0;
		r.org_x[i] = org[0], r.org_y[i] = org[1], r.org_z[i] = org[2];
		r.dir_x[i] = dir[j][0], r.dir_y[i] = dir[j][1], r.dir_z[i] = dir[j][2];
		r.tnear[i] = tmin, r.tfar[i] = tmax[j];
		r.time[i] = 0, r.mask[i] = UINT32_MAX, r.id[i] = 0, r.flags[i] = 0;
	}
	rtcOccluded16(valid, e->scene, &ctx, &r);
	for (int i = 0; i < n; i++)
		hit[i] = r.tfar[i] == -INFINITY;
}
