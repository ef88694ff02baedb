/* scene.c: ownership and queries of the scene model. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"

/* Frees everything a scene owns (not the struct itself). */
void scene_free(scene *s)
{
	if (!s)
		return;
	for (size_t i = 0; i < s->nlights; i++)
		free(s->lights[i].verts), free(s->lights[i].part_verts), free(s->lights[i].part_first);
	for (size_t i = 0; i < s->nstrings; i++)
		free(s->strings[i]);
	free(s->pos);
	free(s->nrm);
	free(s->tris);
	free(s->materials);
	free(s->objects);
	free(s->lights);
	free(s->strings);
	*s = (scene){ 0 };
}

/* Axis-aligned bounds of all triangle vertices; false when there are none. */
bool scene_bounds(const scene *s, v3 *lo, v3 *hi)
{
	if (s->ntris == 0)
		return false;
	v3 a = s->pos[s->tris[0].v[0]], b = a;
	for (size_t i = 0; i < s->ntris; i++)
		for (int k = 0; k < 3; k++) {
			a = v3_min(a, s->pos[s->tris[i].v[k]]);
			b = v3_max(b, s->pos[s->tris[i].v[k]]);
		}
	*lo = a;
	*hi = b;
	return true;
}

/* Grows the box [*lo, *hi] (empty when *any is false) to hold p. */
static void scene_box_add(v3 *lo, v3 *hi, bool *any, v3 p)
{
	*lo = *any ? v3_min(*lo, p) : p;
	*hi = *any ? v3_max(*hi, p) : p;
	*any = true;
}

/* Bounds of the vertex positions, the lights and the camera's position; false
 * when there is none of them (the positions are read once, where the
 * triangles would read most three times over). */
static bool scene_extent(const scene *s, v3 *lo, v3 *hi)
{
	bool any = false;
	for (size_t i = 0; i < s->npos; i++)
		scene_box_add(lo, hi, &any, s->pos[i]);
	for (size_t i = 0; i < s->nlights; i++) {
		scene_box_add(lo, hi, &any, s->lights[i].centre);
		for (size_t k = 0; k < s->lights[i].nverts; k++)
			scene_box_add(lo, hi, &any, s->lights[i].verts[k]);
	}
	if (s->has_camera)
		scene_box_add(lo, hi, &any, xf_point(&s->camera.transform, s->camera.location));
	return any;
}

/* The translation that brings a scene lying far from the origin for its size
 * (the centre of its extent farther out, along some axis, than the extent's
 * widest side) to the origin: minus that centre, and true; false when the
 * scene is near enough as it is, or empty. */
bool scene_far_offset(const scene *s, v3 *d)
{
	v3 lo, hi;
	if (!scene_extent(s, &lo, &hi))
		return false;
	v3 c = v3_scale(v3_add(lo, hi), 0.5);
	if (!(v3_maxabs(c) > v3_maxabs(v3_sub(hi, lo))))
		return false;
	*d = v3_scale(c, -1);
	return true;
}

/* Moves every point of the scene by d: vertices, lights and the camera. */
void scene_translate(scene *s, v3 d)
{
	for (size_t i = 0; i < s->npos; i++)
		s->pos[i] = v3_add(s->pos[i], d);
	for (size_t i = 0; i < s->nlights; i++) {
		scene_light *l = &s->lights[i];
		l->centre = v3_add(l->centre, d);
		for (size_t k = 0; k < l->nverts; k++)
			l->verts[k] = v3_add(l->verts[k], d);
		for (size_t k = 0; l->part_first && k < l->part_first[l->nparts]; k++)
			l->part_verts[k] = v3_add(l->part_verts[k], d);
	}
	s->camera.transform.m[0][3] += d.x;
	s->camera.transform.m[1][3] += d.y;
	s->camera.transform.m[2][3] += d.z;
}

/* Capacity of an array of n elements grown by scene_grow: 0, or a power of two >= 16. */
static size_t grown_capacity(size_t n)
{
	if (n == 0)
		return 0;
	size_t c = 16;
	while (c < n)
		c *= 2;
	return c;
}

/* Makes room for n + add elements of size elem in *p (holding n); false when out of memory. */
static bool scene_grow(void **p, size_t n, size_t add, size_t elem)
{
	if (add > SIZE_MAX / elem - n)
		return false;
	size_t have = grown_capacity(n), need = grown_capacity(n + add);
	if (need <= have && *p)
		return true;
	if (need > SIZE_MAX / elem)
		return false;
	void *q = realloc(*p, need * elem);
	if (!q)
		return false;
	*p = q;
	return true;
}

/* Appends n positions; returns the first. */
v3 *scene_add_positions(scene *s, size_t n)
{
	if (!scene_grow((void **)&s->pos, s->npos, n, sizeof *s->pos))
		return NULL;
	s->npos += n;
	return s->pos + s->npos - n;
}

/* Appends n shading normals; returns the first. */
v3 *scene_add_normals(scene *s, size_t n)
{
	if (!scene_grow((void **)&s->nrm, s->nnrm, n, sizeof *s->nrm))
		return NULL;
	s->nnrm += n;
	return s->nrm + s->nnrm - n;
}

/* Appends n triangles; returns the first. */
scene_tri *scene_add_tris(scene *s, size_t n)
{
	if (!scene_grow((void **)&s->tris, s->ntris, n, sizeof *s->tris))
		return NULL;
	s->ntris += n;
	return s->tris + s->ntris - n;
}

/* Appends a material (no deduplication); returns its index. */
uint32_t scene_add_material(scene *s, const scene_material *m)
{
	if (s->nmaterials >= SCENE_NONE - 1
	    || !scene_grow((void **)&s->materials, s->nmaterials, 1, sizeof *s->materials))
		return SCENE_NONE;
	s->materials[s->nmaterials] = *m;
	return (uint32_t)s->nmaterials++;
}

/* Appends a zeroed object record. */
scene_object *scene_add_object(scene *s)
{
	if (!scene_grow((void **)&s->objects, s->nobjects, 1, sizeof *s->objects))
		return NULL;
	s->objects[s->nobjects] = (scene_object){ 0 };
	return &s->objects[s->nobjects++];
}

/* Appends a zeroed light. */
scene_light *scene_add_light(scene *s)
{
	if (!scene_grow((void **)&s->lights, s->nlights, 1, sizeof *s->lights))
		return NULL;
	s->lights[s->nlights] = (scene_light){ 0 };
	return &s->lights[s->nlights++];
}

/* A copy of str owned by the scene. */
const char *scene_add_string(scene *s, const char *str)
{
	for (size_t i = s->nstrings; i-- > 0;)
		if (strcmp(s->strings[i], str) == 0)
			return s->strings[i];
	if (!scene_grow((void **)&s->strings, s->nstrings, 1, sizeof *s->strings))
		return NULL;
	char *c = strdup(str);
	if (!c)
		return NULL;
	s->strings[s->nstrings++] = c;
	return c;
}
