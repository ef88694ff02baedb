/* meshio.h: indexed triangle meshes, and their import from OBJ, OFF and PLY
 * files [mesh_]. */
#ifndef PENUMBRA_MESHIO_H
#define PENUMBRA_MESHIO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "scene.h"
#include "vec.h"

/* An indexed triangle mesh in object space. Arrays grow by doubling; the
 * cap_ fields are their allocated lengths. */
typedef struct mesh_data {
	v3 *pos;
	size_t npos, cap_pos;
	v3 *nrm; /* unit shading normals */
	size_t nnrm, cap_nrm;
	uint32_t (*tri)[3];     /* position indices, one triple per triangle */
	uint32_t (*tri_nrm)[3]; /* NULL, or per-triangle normal indices (SCENE_NONE where a corner has none) */
	size_t ntri, cap_tri;
	size_t degenerate; /* zero-area triangles dropped */
} mesh_data;

/* Limits of the importers (documented in penumbra-scn(5)). */
#define MESH_MAX_FILE_BYTES ((size_t)1 << 33) /* 8 GiB: a larger file is PN_EXIT_RESOURCE */
#define MESH_MAX_VERTICES ((size_t)UINT32_MAX - 1) /* indices are 32-bit, SCENE_NONE excluded */
#define MESH_MAX_CONCAVE 4096 /* a concave face with more vertices is PN_EXIT_RESOURCE */

/* Frees the arrays of m and empties it (not the struct itself). */
void mesh_data_free(mesh_data *m);

/* Makes room for npos more positions, nnrm more normals and ntri more
 * triangles; 0, or -1 when out of memory. */
int mesh_reserve(mesh_data *m, size_t npos, size_t nnrm, size_t ntri);
/* Appends a position; returns its index, or SCENE_NONE when out of memory. */
uint32_t mesh_add_pos(mesh_data *m, v3 p);
/* Appends a shading normal (normalised here); returns its index, or SCENE_NONE. */
uint32_t mesh_add_nrm(mesh_data *m, v3 n);
/* Appends the triangle a, b, c (position indices) with the normal indices in
 * nrm (NULL for a flat triangle; SCENE_NONE entries allowed). A triangle of
 * zero area is not appended but counted in m->degenerate. 0, or -1 when out
 * of memory. */
int mesh_add_tri(mesh_data *m, uint32_t a, uint32_t b, uint32_t c, const uint32_t *nrm);

/* Loads an OBJ, OFF or PLY file (format by extension, then by content) into
 * out, which is overwritten (and left empty on failure); returns PN_EXIT_OK,
 * or PN_EXIT_INPUT / PN_EXIT_RESOURCE (src/status.h) with a message
 * "path:line: what" in err (binary PLY: "path: byte N: what"). After a
 * load that succeeds err is empty, or holds a warning "path:line: what"
 * (text ignored after an OFF file's faces). */
int mesh_load(const char *path, mesh_data *out, char *err, size_t errlen);

/* Loads a mesh from the bytes buf[0..len) (buf[len] must be readable and is
 * overwritten with a NUL); name is used in messages and, through its
 * extension, to pick the format. Same results as mesh_load. */
int mesh_load_buffer(const char *name, char *buf, size_t len, mesh_data *out, char *err, size_t errlen);

#endif
