/* tests/handscene.h: scenes built by hand for the unit tests: vertices,
 * triangles and objects appended to a scene model (aborting when out of
 * memory, as a test may), or scene text parsed quietly. */
#ifndef PENUMBRA_TESTS_HANDSCENE_H
#define PENUMBRA_TESTS_HANDSCENE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"
#include "sdl.h"

/* Grows *arr to n elements of size sz, or stops the test. */
static inline void *hand_grow(void *arr, size_t n, size_t sz)
{
	void *p = realloc(arr, n * sz);
	if (!p) {
		fputs("out of memory\n", stderr);
		exit(99);
	}
	return p;
}

/* Appends a vertex; its index. */
static inline uint32_t hand_vertex(scene *s, v3 p)
{
	s->pos = hand_grow(s->pos, s->npos + 1, sizeof *s->pos);
	s->pos[s->npos] = p;
	return (uint32_t)s->npos++;
}

/* Appends a triangle over existing vertices. */
static inline void hand_tri(scene *s, uint32_t a, uint32_t b, uint32_t c, uint32_t flags)
{
	s->tris = hand_grow(s->tris, s->ntris + 1, sizeof *s->tris);
	s->tris[s->ntris++] = (scene_tri){ { a, b, c }, { SCENE_NONE, SCENE_NONE, SCENE_NONE }, 0, 0, flags };
}

/* Makes the triangles from first on one scene object of the given kind; its index. */
static inline uint32_t hand_object(scene *s, const char *kind, size_t first)
{
	s->objects = hand_grow(s->objects, s->nobjects + 1, sizeof *s->objects);
	s->objects[s->nobjects] = (scene_object){ { "test", 0, 0 }, kind, (uint32_t)first, (uint32_t)(s->ntris - first) };
	for (size_t i = first; i < s->ntris; i++)
		s->tris[i].object = (uint32_t)s->nobjects;
	return (uint32_t)s->nobjects++;
}

/* Parses scene text into s (messages to a scratch stream); the exit code. */
static inline int hand_parse(const char *text, scene *s)
{
	FILE *sink = tmpfile();
	sdl_opts o = { NULL, 0, sink, true, 0, 0, 0 };
	*s = (scene){ 0 };
	int rc = sdl_load_buffer("test.scn", text, strlen(text), &o, s);
	if (sink)
		fclose(sink);
	return rc;
}

#endif
