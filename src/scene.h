/* scene.h: the scene model the renderer consumes: flat triangle arrays with a
 * material per triangle, lights as polygons, one camera [scene_]. */
#ifndef PENUMBRA_SCENE_H
#define PENUMBRA_SCENE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "vec.h"

#define SCENE_NONE UINT32_MAX

/* Where a construct came from in the scene text (file is owned by the scene). */
typedef struct scene_loc {
	const char *file;
	int line, col;
} scene_loc;

/* A Lambertian material: pigment colour and finish, with POV-Ray's meaning. */
typedef struct scene_material {
	float pigment[3]; /* linear RGB of the pigment (POV-Ray default: black) */
	float diffuse;    /* finish diffuse (POV-Ray default 0.6) */
	float ambient;    /* finish ambient (POV-Ray default 0.1) */
	float emission[3]; /* finish emission: adds emission * pigment, lights aside (default 0) */
} scene_material;

/* Per-triangle flags. */
enum scene_tri_flags {
	SCENE_TRI_NO_SHADOW = 1u << 0, /* casts no shadow (no_shadow) */
	SCENE_TRI_SMOOTH = 1u << 1,    /* n[] holds valid shading normal indices */
	SCENE_TRI_NO_IMAGE = 1u << 2   /* not seen by the camera, still casts shadows (no_image) */
};

/* One triangle: indices into the scene's position and normal arrays. */
typedef struct scene_tri {
	uint32_t v[3];     /* positions, counter-clockwise order as written */
	uint32_t n[3];     /* shading normals, or SCENE_NONE */
	uint32_t material; /* index into scene.materials */
	uint32_t object;   /* index into scene.objects */
	uint32_t flags;    /* scene_tri_flags */
} scene_tri;

/* A top-level object of the scene text, for summaries and messages. */
typedef struct scene_object {
	scene_loc loc;
	const char *kind; /* "box", "sphere", "mesh", ... (static string) */
	uint32_t first_tri, ntris;
} scene_object;

/* Kinds of light. */
typedef enum scene_light_kind {
	SCENE_LIGHT_POINT,   /* light_source without area_light */
	SCENE_LIGHT_AREA,    /* light_source with area_light: parallelogram or circular */
	SCENE_LIGHT_POLYGON  /* polygon_light: any simple planar polygon */
} scene_light_kind;

/* A light. Area and polygon lights are uniform Lambertian emitters whose colour
 * is their emitted radiance; a point light's colour is its intensity (1/r^2). */
typedef struct scene_light {
	scene_light_kind kind;
	scene_loc loc;
	float color[3];
	v3 centre;        /* position of a point light, centre of an area light */
	/* Polygon (area and polygon lights): world-space vertices, counter-clockwise
	 * seen from the emitting side; may be concave for polygon_light. */
	v3 *verts;
	size_t nverts;
	v3 normal;        /* unit normal of the emitting side */
	/* Convex parts of the polygon (the polygon itself when convex), filled by
	 * light_make_parts: part k is part_verts[part_first[k] .. part_first[k+1]). */
	v3 *part_verts;
	uint32_t *part_first;
	size_t nparts;
	bool two_sided;   /* emits from both faces (always true for area_light) */
	bool shadowless;  /* POV-Ray's shadowless: lights everything as if nothing blocked it */
	/* area_light parameters, kept for the stochastic mode and the POV-Ray export */
	v3 axis1, axis2;  /* full edge vectors */
	int n1, n2;       /* sample grid (1 x 1 for point and polygon lights) */
	int adaptive;     /* -1 when not given */
	bool jitter, circular, orient;
	double fade_distance, fade_power; /* 0 when not given */
} scene_light;

/* Which camera items the scene gave. */
enum scene_camera_given {
	SCENE_CAM_LOCATION = 1u << 0,
	SCENE_CAM_LOOK_AT = 1u << 1,
	SCENE_CAM_UP = 1u << 2,
	SCENE_CAM_RIGHT = 1u << 3,
	SCENE_CAM_SKY = 1u << 4,
	SCENE_CAM_ANGLE = 1u << 5,
	SCENE_CAM_DIRECTION = 1u << 6
};

/* The camera as written, with POV-Ray's defaults for what is missing; the
 * camera module turns it into rays for a given image size. */
typedef struct scene_camera {
	scene_loc loc;
	v3 location;  /* default <0,0,0> */
	v3 direction; /* default <0,0,1> */
	v3 up;        /* default <0,1,0> */
	v3 right;     /* default <1.33,0,0>; replaced by the image aspect unless given */
	v3 sky;       /* default <0,1,0> */
	v3 look_at;   /* valid when SCENE_CAM_LOOK_AT is given */
	double angle; /* horizontal field of view in degrees, when given */
	unsigned given; /* scene_camera_given bits */
	xf transform; /* camera modifiers (translate, rotate, ...), applied last */
	bool orthographic; /* parallel rays from the image plane through location */
} scene_camera;

/* The whole scene. Arrays are owned by the scene and freed by scene_free. */
typedef struct scene {
	v3 *pos;
	size_t npos;
	v3 *nrm;
	size_t nnrm;
	scene_tri *tris;
	size_t ntris;
	scene_material *materials;
	size_t nmaterials;
	scene_object *objects;
	size_t nobjects;
	scene_light *lights;
	size_t nlights;
	scene_camera camera;
	bool has_camera;
	float background[3];    /* default black */
	float ambient_light[3]; /* global_settings ambient_light, default 1 */
	double assumed_gamma;   /* 0 when not given */
	size_t degenerate_tris; /* zero-area triangles skipped while building */
	char **strings;         /* file names and other strings owned by the scene */
	size_t nstrings;
} scene;

/* Frees everything a scene owns (not the struct itself). */
void scene_free(scene *s);

/* Axis-aligned bounds of all triangle vertices; false when there are none. */
bool scene_bounds(const scene *s, v3 *lo, v3 *hi);

/* The translation that brings a scene lying far from the origin for its size
 * to it (minus the centre of its vertices, lights and camera position), and
 * true; false when it is near enough as it is. Rays and Plücker lines far
 * from the origin lose the precision that shadows of small objects need. */
bool scene_far_offset(const scene *s, v3 *d);
/* Moves every point of the scene by d: vertices, lights and the camera
 * (directions, normals and the picture are unchanged). */
void scene_translate(scene *s, v3 d);

/* Builders: each appends to an array of the scene, growing it geometrically,
 * and returns the new element(s), or NULL (SCENE_NONE) when out of memory. */
v3 *scene_add_positions(scene *s, size_t n);
v3 *scene_add_normals(scene *s, size_t n);
scene_tri *scene_add_tris(scene *s, size_t n);
uint32_t scene_add_material(scene *s, const scene_material *m);
scene_object *scene_add_object(scene *s);
scene_light *scene_add_light(scene *s);
/* A copy of str owned by the scene (for file names in locations). */
const char *scene_add_string(scene *s, const char *str);

#endif
