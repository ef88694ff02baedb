/* topo.h: what the exact integrator knows of the scene's objects: whether
 * each is a closed, consistently wound surface and which way it faces, its
 * bounds and boxes inside it, and which triangle lies across each edge of a
 * mesh. Found for one object on its first need, once for all worker threads
 * (the first thread to ask does the work, others wait for it) [topo_]. */
#ifndef PENUMBRA_TOPO_H
#define PENUMBRA_TOPO_H

#include <stdint.h>

#include "scene.h"

/* How an object's surface is closed. */
enum topo_kind {
	TOPO_OPEN,    /* not a closed consistently wound surface, or too small */
	TOPO_OUTWARD, /* closed, normals (by winding) pointing out */
	TOPO_INWARD   /* closed, normals pointing in */
};

/* The analysis of one object. */
typedef struct topo_object {
	int kind;        /* enum topo_kind */
	v3 lo, hi;       /* bounds of its triangles */
	v3 *boxes;       /* lo, hi pairs of boxes inside it (closed objects only) */
	uint32_t nboxes;
} topo_object;

typedef struct topo topo;

/* The (empty) analysis of scene s, which must outlive it; NULL when out of memory. */
topo *topo_new(const scene *s);
/* Frees it. */
void topo_free(topo *t);
/* The analysis of object o < s->nobjects, made on first need; NULL when out
 * of memory (then every later call for o fails too). Safe from any thread. */
const topo_object *topo_get(topo *t, uint32_t o);
/* The shadow-casting triangle of the same object across edge k (v[k] ->
 * v[k+1]) of triangle tri, when exactly one triangle uses that edge either
 * way; SCENE_NONE otherwise or before tri's object was analysed. */
uint32_t topo_across(const topo *t, uint32_t tri, int k);
/* An id of the position of corner k of triangle tri: two corners of one
 * analysed object have the same id exactly when their positions are equal. */
uint32_t topo_corner(const topo *t, uint32_t tri, int k);

#endif
