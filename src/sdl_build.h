/* sdl_build.h: turns the parsed objects into the scene model (each top-level
 * object as soon as it is parsed): tessellation,
 * transforms, materials (deduplicated), lights as polygons, the camera, and
 * planes as squares sized after everything else [build_]. */
#ifndef PENUMBRA_SDL_BUILD_H
#define PENUMBRA_SDL_BUILD_H

#include <stdbool.h>
#include <stdint.h>

#include "diag.h"
#include "meshio.h"
#include "scene.h"
#include "sdl_obj.h"
#include "sdl_val.h"

struct sdl_state;

/* A plane waiting for the bounds of the rest of the scene. */
typedef struct build_plane {
	v3 normal;               /* unit, world space */
	v3 point;                /* a point of the plane, world space */
	uint32_t first_pos, first_tri;
} build_plane;

/* All state of the builder. */
typedef struct build_state {
	int tess;                /* global_settings tessellation, 0: the default */
	diag_loc tess_at;
	bool camera_seen;
	uint32_t *mat_slots;     /* hash of materials: index + 1, 0 when empty */
	size_t mat_cap;
	mesh_data tmp;           /* a primitive being tessellated */
	build_plane *planes;
	size_t nplanes, capplanes;
	bool has_bounds;         /* bounds of everything but the planes */
	v3 lo, hi;
	size_t degenerate;
} build_state;

/* Sets up and frees the builder. */
void build_init(build_state *b);
void build_free(build_state *b);
/* Finishes the scene after the parse (the planes' corners). */
void build_scene(struct sdl_state *P);

/* Grammar actions. build_add_object builds a top-level object at once. */
void build_add_object(struct sdl_state *P, sdl_obj *o);
scene_camera *build_camera_new(struct sdl_state *P);
scene_camera *build_camera_set(struct sdl_state *P, scene_camera *c, unsigned item, const sdl_value *v, const diag_loc *at);
scene_camera *build_camera_drop(struct sdl_state *P, scene_camera *c);
scene_camera *build_camera_type(struct sdl_state *P, scene_camera *c, bool orthographic);
scene_camera *build_camera_transform(struct sdl_state *P, scene_camera *c, xf *t);
scene_camera *build_camera_named(struct sdl_state *P, scene_camera *c, struct sym *s, const diag_loc *at);
void build_camera(struct sdl_state *P, scene_camera *c, const diag_loc *at);
void build_background(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
void build_assumed_gamma(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
void build_ambient_light(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
void build_tessellation(struct sdl_state *P, const sdl_value *v, const diag_loc *at);

#endif
