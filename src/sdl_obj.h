/* sdl_obj.h: objects of the scene language as trees, in object space, with
 * their modifiers (transform, texture, flags); the lists of vectors they are
 * built from (mesh2 sections, polygon points); lights [obj_]. A NULL object
 * stands for one whose errors were reported already. */
#ifndef PENUMBRA_SDL_OBJ_H
#define PENUMBRA_SDL_OBJ_H

#include <stdbool.h>
#include <stdint.h>

#include "diag.h"
#include "meshio.h"
#include "scene.h"
#include "sdl_val.h"

struct sdl_state;
struct sym;

/* Kinds of object. */
typedef enum obj_kind {
	OBJ_SPHERE, OBJ_BOX, OBJ_CYLINDER, OBJ_CONE, OBJ_DISC, OBJ_PLANE, OBJ_TRIANGLE,
	OBJ_SMOOTH_TRIANGLE, OBJ_POLYGON, OBJ_MESH, OBJ_UNION, OBJ_REF, OBJ_LIGHT,
	OBJ_TORUS, OBJ_LATHE, OBJ_SOR, OBJ_PRISM
} obj_kind;

/* The spline and sweep keywords of a lathe or prism, as written: the spline
 * is 1 + a tess_spline (0: none written), the sweep OBJ_SWEEP_* (0: none). */
#define OBJ_SPLINE_MASK 7
#define OBJ_SWEEP_LINEAR 8
#define OBJ_SWEEP_CONIC 16

/* Flags and numbers of obj_mods. */
enum obj_mod {
	OBJ_MOD_NO_SHADOW, OBJ_MOD_OPEN, OBJ_MOD_TESSELLATION, OBJ_MOD_ADAPTIVE,
	OBJ_MOD_FADE_DISTANCE, OBJ_MOD_FADE_POWER, OBJ_MOD_JITTER, OBJ_MOD_CIRCULAR,
	OBJ_MOD_ORIENT, OBJ_MOD_TWO_SIDED, OBJ_MOD_AREA, OBJ_MOD_STURM, OBJ_MOD_NO_IMAGE,
	OBJ_MOD_HOLLOW, OBJ_MOD_NO_REFLECTION, OBJ_MOD_SHADOWLESS,
	OBJ_MOD_PIGMENT, OBJ_MOD_FINISH, OBJ_MOD_TEXTURE, /* among a light's items only */
	OBJ_MOD_COUNT
};

/* The modifiers written in one object or light, in order. */
typedef struct obj_mods {
	xf m;                   /* transforms so far, composed */
	bool has_xf;
	sdl_tex tex;
	unsigned given;         /* 1 << obj_mod for each one written */
	diag_loc at[OBJ_MOD_COUNT];
	int tess;
	v3 axis1, axis2;        /* area_light */
	int n1, n2, adaptive;
	double fade_distance, fade_power;
	bool area_failed;       /* an area_light with an error (reported): the light is left out */
	bool no_image;          /* the value of the last no_image written */
} obj_mods;

/* Kinds of list. */
enum obj_list_kind { OBJ_LIST_POINTS, OBJ_LIST_FACES, OBJ_LIST_NUMBERS };

/* A growing list of points, index triples or numbers. */
typedef struct obj_list {
	int kind;
	size_t n, cap;
	v3 *pts;
	uint32_t (*faces)[3];
	double *nums;
	uint32_t max_index;     /* faces: the largest index, and where it is */
	diag_loc max_at;
	size_t n2;              /* points: how many were 2-vectors (z = 0, polygon only) */
	diag_loc first2_at;     /* and where the first of them is */
	diag_loc first3_at;     /* where the first point that is not a 2-vector is */
	bool has_colour;        /* points: a colour closed the list (polygon_light) */
	float colour[3];
	diag_loc colour_at;
	bool failed;            /* an item was wrong (reported) */
} obj_list;

/* An object (shared by reference counting; immutable once built). */
typedef struct sdl_obj {
	int refs;
	size_t *live;           /* the parse's count of objects alive */
	obj_kind kind;
	const char *name;       /* "sphere", "mesh2", ...: the keyword */
	diag_loc at;
	int depth;              /* 1 for a leaf */
	xf m;                   /* object to parent space */
	bool has_xf;
	sdl_tex tex;
	bool no_shadow, open;
	int no_image;           /* no_image written: 1 on, -1 off; 0 not written */
	int tess;               /* tessellation resolution, 0: inherited */
	v3 p[6];                /* shape points and directions (see obj_shape) */
	double r[2];            /* radii, plane distance, prism heights */
	mesh_data *mesh;        /* mesh, mesh2; polygon, lathe, sor, prism: their points in pos */
	int spline;             /* lathe: a tess_spline */
	bool conic;             /* prism: conic_sweep */
	int *ends;              /* prism: where each outline ends in mesh->pos */
	int nends;
	int m2_sections;        /* mesh2: sections seen, as 1 << section */
	bool written;           /* mesh: a triangle was written (one with an error too) */
	struct sdl_obj **kids;  /* union */
	size_t nkids, capkids;
	struct sdl_obj *ref;    /* object { ... } */
	scene_light *light;     /* light, in object space */
} sdl_obj;

/* mesh2 sections. */
enum obj_m2_section { OBJ_M2_VERTICES, OBJ_M2_NORMALS, OBJ_M2_FACES, OBJ_M2_NORMAL_INDICES };

/* Reference counting. */
sdl_obj *obj_retain(sdl_obj *o);
void obj_release(sdl_obj *o);

/* A primitive from its parameters (args and their locations, as many as the kind takes):
 * sphere centre, radius; box corner, corner; cylinder base, cap, radius; cone base,
 * radius, cap, radius; disc centre, normal, radius, hole radius; plane normal,
 * distance; triangle 3 points; smooth_triangle point, normal x 3. */
sdl_obj *obj_shape(struct sdl_state *P, obj_kind kind, const sdl_value *args, const diag_loc *at,
		   obj_mods *mods, const diag_loc *kw);
/* polygon { n, points }. */
sdl_obj *obj_polygon(struct sdl_state *P, const sdl_value *count, const diag_loc *count_at,
		     obj_list *pts, obj_mods *mods, const diag_loc *kw);
/* lathe, sor and prism: the spline and sweep keywords (opts, at opts_at),
 * the prism's heights (NULL for the others), the count and points. */
sdl_obj *obj_sweep(struct sdl_state *P, obj_kind kind, int opts, const diag_loc *opts_at, const sdl_value *heights,
		   const diag_loc *heights_at, const sdl_value *count, const diag_loc *count_at, obj_list *pts,
		   obj_mods *mods, const diag_loc *kw);
/* Adds a spline or sweep keyword (a value of opts) to the ones so far. */
int obj_sweep_opt(int opts, int item);
/* mesh { triangle ... }: a new empty mesh and one more triangle (args as in obj_shape). */
sdl_obj *obj_mesh_new(struct sdl_state *P, const char *name, const diag_loc *at);
sdl_obj *obj_mesh_triangle(struct sdl_state *P, sdl_obj *m, const sdl_value *args, const diag_loc *at, bool smooth);
/* The check at the end of a mesh: it has a triangle, as POV-Ray requires. */
sdl_obj *obj_mesh_done(struct sdl_state *P, sdl_obj *m);
/* A declared object's name alone (the scene, a union), as object { Name }:
 * false when the name holds no object; *out the reference. */
bool obj_bare_named(struct sdl_state *P, struct sym *s, const diag_loc *at, sdl_obj **out);
/* mesh { file "name" }: a model file, relative to the scene file. */
sdl_obj *obj_mesh_file(struct sdl_state *P, const sdl_value *name, const diag_loc *name_at, const diag_loc *kw);
/* One mesh2 section with its announced count; and the checks at the end. */
sdl_obj *obj_mesh2_section(struct sdl_state *P, sdl_obj *m, int section, const sdl_value *count,
			   const diag_loc *count_at, obj_list *items, const diag_loc *kw);
sdl_obj *obj_mesh2_done(struct sdl_state *P, sdl_obj *m);
/* union { ... }. */
sdl_obj *obj_union_new(struct sdl_state *P, const diag_loc *at);
sdl_obj *obj_union_add(struct sdl_state *P, sdl_obj *u, sdl_obj *child);
/* object { Name ... } and object { object-body ... }. */
sdl_obj *obj_ref_named(struct sdl_state *P, struct sym *s, const diag_loc *s_at, const diag_loc *kw);
sdl_obj *obj_ref(struct sdl_state *P, sdl_obj *o, const diag_loc *kw);
/* object { A[i] }: a new reference to target (an element of an array). */
sdl_obj *obj_ref_to(struct sdl_state *P, sdl_obj *target, const diag_loc *kw);
/* A call of no macro where an object goes: reported, and no object. */
sdl_obj *obj_call(struct sdl_state *P, struct sym *s, const diag_loc *at);
/* Applies the modifiers to o (and frees them); NULL when o is NULL. */
sdl_obj *obj_finish(struct sdl_state *P, sdl_obj *o, obj_mods *mods);

/* light_source { centre, colour ... } (point or area light, by the modifiers). */
sdl_obj *obj_light(struct sdl_state *P, const sdl_value *centre, const diag_loc *centre_at,
		   const sdl_value *colour, const diag_loc *colour_at, obj_mods *mods, const diag_loc *kw);
/* light_source { v ... }: a copy of the declared light_source v names, moved
 * by the transforms after it (object modifiers there are ignored with a
 * warning, as POV-Ray ignores them); any other v is a position without its
 * colour: reported, and no light. */
sdl_obj *obj_light_named(struct sdl_state *P, const sdl_value *v, const diag_loc *v_at, obj_mods *mods,
			 const diag_loc *kw);
/* light_source { v colour ... }: a point or area light, or, when v names a
 * declared light, that light with the colour ignored (with a warning, as
 * POV-Ray's "quick color" there). */
sdl_obj *obj_light_coloured(struct sdl_state *P, const sdl_value *v, const diag_loc *v_at,
			    const sdl_value *colour, const diag_loc *colour_at, obj_mods *mods, const diag_loc *kw);
/* polygon_light { v1, v2, ... colour ... }. */
sdl_obj *obj_polygon_light(struct sdl_state *P, const sdl_value *first, const diag_loc *first_at,
			   obj_list *rest, const sdl_value *colour, const diag_loc *colour_at,
			   obj_mods *mods, const diag_loc *kw);

/* Lists. */
obj_list *obj_list_new(struct sdl_state *P, int kind);
obj_list *obj_list_add(struct sdl_state *P, obj_list *l, const sdl_value *v, const diag_loc *at);
void obj_list_free(obj_list *l);

/* Modifiers: each adds to m (allocated when NULL) and returns it. */
obj_mods *obj_mods_transform(struct sdl_state *P, obj_mods *m, xf *t);
obj_mods *obj_mods_texture(struct sdl_state *P, obj_mods *m, const sdl_tex *t);
obj_mods *obj_mods_flag(struct sdl_state *P, obj_mods *m, int flag, const diag_loc *at);
/* Adds a flag with POV-Ray's optional boolean (no_image, hollow, no_reflection;
 * v NULL when none is written: on). */
obj_mods *obj_mods_bool(struct sdl_state *P, obj_mods *m, int flag, const sdl_value *v, const diag_loc *at);
/* An object modifier among a light's items (no_shadow, no_image, hollow,
 * no_reflection with v their optional boolean, or NULL; pigment, finish,
 * texture): noted where it is written, to be ignored after a declared
 * light's name as POV-Ray does, and an error in any other light. */
obj_mods *obj_mods_light_object(struct sdl_state *P, obj_mods *m, int flag, const diag_loc *at,
				const sdl_value *v, const diag_loc *v_at);
/* area_illumination [Bool] of a light: off is POV-Ray's default, and what
 * penumbra renders; on is an error. */
obj_mods *obj_mods_area_illumination(struct sdl_state *P, obj_mods *m, const sdl_value *v, const diag_loc *at);
obj_mods *obj_mods_number(struct sdl_state *P, obj_mods *m, int which, const sdl_value *v, const diag_loc *at);
obj_mods *obj_mods_area(struct sdl_state *P, obj_mods *m, const sdl_value *args, const diag_loc *at, const diag_loc *kw);
void obj_mods_free(obj_mods *m);

#endif
