/* sdl_obj.c: objects of the scene language, their modifiers and lists. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sdl_lex.h"
#include "sdl_obj.h"
#include "sdl_state.h"
#include "sdl_sym.h"
#include "status.h"
#include "polygon.h"
#include "tessellate.h"

/* Reports a scene error at at. */
#define ERR(P, at, ...) diag_error(&(P)->diag, (at), PN_EXIT_SCENE, __VA_ARGS__)
/* Largest area_light grid side. */
#define OBJ_MAX_GRID 4096

/* A new object of a kind, with one reference; NULL after reporting when out of memory. */
static sdl_obj *obj_new(sdl_state *P, obj_kind kind, const char *name, const diag_loc *at)
{
	if (*P->live_objects >= SDL_MAX_LIVE_OBJECTS) {
		diag_fatal(&P->diag, at, PN_EXIT_RESOURCE, "more than %d objects held at once (the limit)",
			   SDL_MAX_LIVE_OBJECTS);
		return NULL;
	}
	sdl_obj *o = calloc(1, sizeof *o);
	if (!o) {
		sdl_out_of_memory(P, at);
		return NULL;
	}
	o->refs = 1;
	o->live = P->live_objects;
	(*o->live)++;
	o->kind = kind;
	o->name = name;
	o->at = *at;
	o->depth = 1;
	o->m = xf_identity();
	return o;
}

/* Takes one more reference to o. */
sdl_obj *obj_retain(sdl_obj *o)
{
	if (o)
		o->refs++;
	return o;
}

/* Drops a reference to o, freeing it with the last one. */
void obj_release(sdl_obj *o)
{
	if (!o || --o->refs > 0)
		return;
	for (size_t i = 0; i < o->nkids; i++)
		obj_release(o->kids[i]);
	obj_release(o->ref);
	if (o->mesh) {
		mesh_data_free(o->mesh);
		free(o->mesh);
	}
	if (o->light)
		free(o->light->verts);
	free(o->light);
	free(o->kids);
	free(o->ends);
	(*o->live)--;
	free(o);
}

/* A new empty mesh for o; false after reporting when out of memory. */
static bool give_mesh(sdl_state *P, sdl_obj *o)
{
	o->mesh = calloc(1, sizeof *o->mesh);
	if (!o->mesh)
		sdl_out_of_memory(P, &o->at);
	return o->mesh != NULL;
}

/* Converts args[i] to a vector, reporting what it is for. */
static bool arg_v3(sdl_state *P, const sdl_value *args, const diag_loc *at, int i, const char *what, v3 *out)
{
	return val_to_v3(P, &args[i], &at[i], what, out);
}

/* Converts args[i] to a float, reporting what it is for. */
static bool arg_float(sdl_state *P, const sdl_value *args, const diag_loc *at, int i, const char *what, double *out)
{
	return val_to_float(P, &args[i], &at[i], what, out);
}

/* Checks that radius r (for what) is > 0 (or >= 0 when zero_ok). */
static bool radius_ok(sdl_state *P, const diag_loc *at, double r, bool zero_ok, const char *what)
{
	if (r > 0 || (zero_ok && r == 0))
		return true;
	ERR(P, at, "the %s must be %s 0, got %g", what, zero_ok ? ">=" : ">", r);
	return false;
}

/* Reads the parameters of a sphere, box, cylinder or cone into o. */
static bool round_shape(sdl_state *P, sdl_obj *o, const sdl_value *a, const diag_loc *at)
{
	switch (o->kind) {
	case OBJ_SPHERE:
		return arg_v3(P, a, at, 0, "the centre of the sphere", &o->p[0])
			&& arg_float(P, a, at, 1, "the radius of the sphere", &o->r[0])
			&& radius_ok(P, &at[1], o->r[0], false, "radius of the sphere");
	case OBJ_BOX:
		if (!arg_v3(P, a, at, 0, "a corner of the box", &o->p[0])
		    || !arg_v3(P, a, at, 1, "a corner of the box", &o->p[1]))
			return false;
		if (o->p[0].x == o->p[1].x || o->p[0].y == o->p[1].y || o->p[0].z == o->p[1].z) {
			ERR(P, &o->at, "the box has no volume: its corners share a coordinate");
			return false;
		}
		return true;
	case OBJ_CYLINDER:
		if (!arg_v3(P, a, at, 0, "the base of the cylinder", &o->p[0])
		    || !arg_v3(P, a, at, 1, "the cap of the cylinder", &o->p[1])
		    || !arg_float(P, a, at, 2, "the radius of the cylinder", &o->r[0])
		    || !radius_ok(P, &at[2], o->r[0], false, "radius of the cylinder"))
			return false;
		break;
	default:
		if (!arg_v3(P, a, at, 0, "the base of the cone", &o->p[0])
		    || !arg_float(P, a, at, 1, "the base radius of the cone", &o->r[0])
		    || !arg_v3(P, a, at, 2, "the cap of the cone", &o->p[1])
		    || !arg_float(P, a, at, 3, "the cap radius of the cone", &o->r[1])
		    || !radius_ok(P, &at[1], o->r[0], true, "base radius of the cone")
		    || !radius_ok(P, &at[3], o->r[1], true, "cap radius of the cone"))
			return false;
		if (o->r[0] == 0 && o->r[1] == 0) {
			ERR(P, &o->at, "the cone has two radii of 0");
			return false;
		}
		break;
	}
	if (v3_len(v3_sub(o->p[1], o->p[0])) == 0) {
		ERR(P, &at[o->kind == OBJ_CONE ? 2 : 1], "the base and the cap of the %s are the same point", o->name);
		return false;
	}
	return true;
}

/* Reads the parameters of a disc or a plane into o. */
static bool flat_shape(sdl_state *P, sdl_obj *o, const sdl_value *a, const diag_loc *at)
{
	if (o->kind == OBJ_PLANE) {
		if (!arg_v3(P, a, at, 0, "the normal of the plane", &o->p[0])
		    || !arg_float(P, a, at, 1, "the distance of the plane", &o->r[0]))
			return false;
		double len = v3_len(o->p[0]);
		if (len == 0) {
			ERR(P, &at[0], "the normal of the plane is zero");
			return false;
		}
		o->p[0] = v3_scale(o->p[0], 1 / len); /* the distance is along the unit normal, as in POV-Ray */
		return true;
	}
	if (!arg_v3(P, a, at, 0, "the centre of the disc", &o->p[0])
	    || !arg_v3(P, a, at, 1, "the normal of the disc", &o->p[1])
	    || !arg_float(P, a, at, 2, "the radius of the disc", &o->r[0])
	    || !arg_float(P, a, at, 3, "the hole radius of the disc", &o->r[1])
	    || !radius_ok(P, &at[2], o->r[0], false, "radius of the disc")
	    || !radius_ok(P, &at[3], o->r[1], true, "hole radius of the disc"))
		return false;
	if (v3_len(o->p[1]) == 0) {
		ERR(P, &at[1], "the normal of the disc is zero");
		return false;
	}
	if (o->r[1] >= o->r[0]) {
		ERR(P, &at[3], "the hole radius of the disc (%g) must be below its radius (%g)", o->r[1], o->r[0]);
		return false;
	}
	return true;
}

/* Reads the points (and normals) of a triangle or smooth triangle into o. */
static bool tri_shape(sdl_state *P, sdl_obj *o, const sdl_value *a, const diag_loc *at)
{
	bool smooth = o->kind == OBJ_SMOOTH_TRIANGLE;
	for (int i = 0; i < 3; i++) {
		int k = smooth ? 2 * i : i;
		if (!arg_v3(P, a, at, k, "a corner of the triangle", &o->p[i]))
			return false;
		if (smooth && !arg_v3(P, a, at, k + 1, "a normal of the triangle", &o->p[3 + i]))
			return false;
		if (smooth && v3_len(o->p[3 + i]) == 0) {
			ERR(P, &at[k + 1], "the normal is zero");
			return false;
		}
	}
	return true;
}

/* Reads the radii of a torus into o: the major >= 0, the minor > 0. */
static bool torus_shape(sdl_state *P, sdl_obj *o, const sdl_value *a, const diag_loc *at)
{
	return arg_float(P, a, at, 0, "the major radius of the torus", &o->r[0])
		&& arg_float(P, a, at, 1, "the minor radius of the torus", &o->r[1])
		&& radius_ok(P, &at[0], o->r[0], true, "major radius of the torus")
		&& radius_ok(P, &at[1], o->r[1], false, "minor radius of the torus");
}

/* True when at starts at line:col or after it. */
static bool starts_after(int line, int col, const diag_loc *at)
{
	return line < at->first_line || (line == at->first_line && col <= at->first_column);
}

/* True when, since the '{' of the object whose '}' was just read, an error
 * was reported inside its parameters at[0 .. n): a value there that failed
 * (say a macro's argument used in two of them) most likely fails the checks
 * of another one too, which would report the same mistake again. */
static bool params_failed(sdl_state *P, const diag_loc *at, int n)
{
	const diag_loc *e = &P->diag.last_error;
	const diag_loc *end = &at[n - 1];
	return P->diag.nerrors > lex_closed_block_errors(P) && e->src == at[0].src && e->src == end->src
	       && starts_after(at[0].first_line, at[0].first_column, e)
	       && !starts_after(end->last_line, end->last_column + 1, e);
}

/* A primitive from its parameters, with its modifiers. */
sdl_obj *obj_shape(sdl_state *P, obj_kind kind, const sdl_value *args, const diag_loc *at, obj_mods *mods,
		   const diag_loc *kw)
{
	static const char *const names[] = { "sphere", "box", "cylinder", "cone", "disc", "plane",
		"triangle", "smooth_triangle" };
	static const int nparams[] = { 2, 2, 3, 4, 4, 2, 3, 6 };
	sdl_obj *o = params_failed(P, at, kind == OBJ_TORUS ? 2 : nparams[kind]) ? NULL
		: obj_new(P, kind, kind == OBJ_TORUS ? "torus" : names[kind], kw);
	if (!o) {
		obj_mods_free(mods);
		return NULL;
	}
	bool ok = kind == OBJ_TORUS ? torus_shape(P, o, args, at) : kind <= OBJ_CONE ? round_shape(P, o, args, at)
		: kind <= OBJ_PLANE ? flat_shape(P, o, args, at) : tri_shape(P, o, args, at);
	if (!ok) {
		obj_release(o);
		obj_mods_free(mods);
		return NULL;
	}
	return obj_finish(P, o, mods);
}

/* True when a and b are the same point. */
static bool same_point(v3 a, v3 b)
{
	return a.x == b.x && a.y == b.y && a.z == b.z;
}

/* Newell's vector of pts[0 .. n) (twice the area, along the normal). */
static v3 newell(const v3 *pts, size_t n)
{
	v3 s = { 0, 0, 0 };
	for (size_t i = 0; i < n; i++) {
		v3 a = pts[i], b = pts[(i + 1) % n];
		s.x += (a.y - b.y) * (a.z + b.z);
		s.y += (a.z - b.z) * (a.x + b.x);
		s.z += (a.x - b.x) * (a.y + b.y);
	}
	return s;
}

/* Checks that pts[0 .. n) is a planar polygon of nonzero area (what names it). */
static bool planar_polygon(sdl_state *P, v3 *pts, size_t n, const diag_loc *at, const char *what)
{
	if (n < 3) {
		ERR(P, at, "the %s needs at least 3 points, got %zu", what, n);
		return false;
	}
	v3 nv = newell(pts, n);
	double len = v3_len(nv), size = 0;
	for (size_t i = 1; i < n; i++)
		size = fmax(size, v3_len(v3_sub(pts[i], pts[0])));
	if (!isfinite(len) || !isfinite(size * size)) {
		ERR(P, at, "the %s is too large: its area is beyond the range of numbers", what);
		return false;
	}
	if (!(len > 1e-12 * size * size)) {
		ERR(P, at, "the %s has no area", what);
		return false;
	}
	/* off the plane through the first point by more than 1e-4 of the
	 * polygon's size (more than coordinates written with few digits would
	 * be): not planar; else flattened onto the plane through the centroid */
	v3 u = v3_scale(nv, 1 / len), c = { 0, 0, 0 };
	double mag = 0;
	for (size_t i = 0; i < n; i++)
		c = v3_add(c, pts[i]), mag = fmax(mag, v3_maxabs(pts[i]));
	c = v3_scale(c, 1.0 / (double)n);
	for (size_t i = 1; i < n; i++)
		if (fabs(v3_dot(u, v3_sub(pts[i], pts[0]))) > 1e-4 * size + 1e-12 * mag) {
			ERR(P, at, "the %s is not planar (point %zu is off the plane of the others)", what, i + 1);
			return false;
		}
	for (size_t i = 0; i < n; i++)
		pts[i] = v3_sub(pts[i], v3_scale(u, v3_dot(u, v3_sub(pts[i], c))));
	return true;
}

/* polygon { n, points }: POV-Ray's polygon, closed by repeating its first
 * point; one written open is closed with POV-Ray's warning. */
sdl_obj *obj_polygon(sdl_state *P, const sdl_value *count, const diag_loc *count_at, obj_list *pts,
		     obj_mods *mods, const diag_loc *kw)
{
	long n;
	sdl_obj *o = NULL;
	if (!val_to_int(P, count, count_at, "the number of points of the polygon", 3, SDL_MAX_VERTICES, &n)
	    || !pts || pts->failed)
		goto fail;
	if ((size_t)n != pts->n) {
		ERR(P, count_at, "the polygon announces %ld points but lists %zu", n, pts->n);
		goto fail;
	}
	if (pts->has_colour) {
		ERR(P, &pts->colour_at, "expected a point of the polygon, got a colour");
		goto fail;
	}
	size_t m = pts->n;
	for (size_t i = 3; i + 1 < m; i++)
		if (same_point(pts->pts[i], pts->pts[0])) {
			ERR(P, kw, "polygons with several outlines (holes) are not supported by penumbra");
			goto fail;
		}
	if (!same_point(pts->pts[m - 1], pts->pts[0]))
		diag_warning(&P->diag, kw, "polygon not closed (its last point is not its first); closing it, as POV-Ray does");
	else if (m > 3)
		m--;
	if (!planar_polygon(P, pts->pts, m, kw, "polygon") || !(o = obj_new(P, OBJ_POLYGON, "polygon", kw))
	    || !give_mesh(P, o))
		goto fail;
	o->mesh->pos = pts->pts;
	o->mesh->npos = m;
	o->mesh->cap_pos = pts->cap;
	pts->pts = NULL;
	obj_list_free(pts);
	return obj_finish(P, o, mods);
fail:
	obj_release(o);
	obj_list_free(pts);
	obj_mods_free(mods);
	return NULL;
}

/* mesh { ... }: a new empty mesh. */
sdl_obj *obj_mesh_new(sdl_state *P, const char *name, const diag_loc *at)
{
	sdl_obj *o = obj_new(P, OBJ_MESH, name, at);
	if (o && !give_mesh(P, o)) {
		obj_release(o);
		return NULL;
	}
	return o;
}

/* One more triangle or smooth_triangle of a mesh. */
sdl_obj *obj_mesh_triangle(sdl_state *P, sdl_obj *m, const sdl_value *args, const diag_loc *at, bool smooth)
{
	if (!m)
		return NULL;
	m->written = true;
	sdl_obj t = { .kind = smooth ? OBJ_SMOOTH_TRIANGLE : OBJ_TRIANGLE, .at = at[0] };
	if (params_failed(P, at, smooth ? 6 : 3) || !tri_shape(P, &t, args, at))
		return m;
	if (m->mesh->npos + 3 > SDL_MAX_VERTICES) {
		diag_fatal(&P->diag, &at[0], PN_EXIT_RESOURCE, "the mesh has more than %d vertices (the limit)",
			   SDL_MAX_VERTICES);
		return m;
	}
	uint32_t v[3], n[3];
	for (int i = 0; i < 3; i++) {
		v[i] = mesh_add_pos(m->mesh, t.p[i]);
		n[i] = smooth ? mesh_add_nrm(m->mesh, t.p[3 + i]) : SCENE_NONE;
		if (v[i] == SCENE_NONE || (smooth && n[i] == SCENE_NONE)) {
			sdl_out_of_memory(P, &at[0]);
			return m;
		}
	}
	if (mesh_add_tri(m->mesh, v[0], v[1], v[2], smooth ? n : NULL) != 0)
		sdl_out_of_memory(P, &at[0]);
	return m;
}

/* The check at the end of a mesh: it has a triangle, as POV-Ray requires
 * (one whose triangles all had errors is not reported again). */
sdl_obj *obj_mesh_done(sdl_state *P, sdl_obj *m)
{
	if (m && !m->written) {
		ERR(P, &m->at, "the mesh has no triangles");
		obj_release(m);
		return NULL;
	}
	return m;
}

/* mesh { file "name" }: a model file, relative to the file that names it. */
sdl_obj *obj_mesh_file(sdl_state *P, const sdl_value *name, const diag_loc *name_at, const diag_loc *kw)
{
	const char *file;
	if (!val_to_string(P, name, name_at, "the model file", &file))
		return NULL;
	const char *here = kw->src ? kw->src->file->name : "";
	const char *slash = strrchr(here, '/');
	const char *dir = file[0] == '/' || !slash ? "" : here;
	size_t dl = file[0] == '/' || !slash ? 0 : (size_t)(slash - here) + 1;
	char *path = malloc(dl + strlen(file) + 1);
	sdl_obj *o = path ? obj_mesh_new(P, "mesh", kw) : NULL;
	if (!o) {
		free(path);
		if (!path)
			sdl_out_of_memory(P, kw);
		return NULL;
	}
	memcpy(path, dir, dl);
	strcpy(path + dl, file);
	char err[512];
	int rc = mesh_load(path, o->mesh, err, sizeof err);
	if (rc == PN_EXIT_OK && o->mesh->ntri == 0) {
		snprintf(err, sizeof err, "%s: no faces", path);
		rc = PN_EXIT_INPUT;
	}
	free(path);
	if (rc != PN_EXIT_OK) {
		diag_error(&P->diag, name_at, rc, "cannot load the model: %s", err);
		obj_release(o);
		return NULL;
	}
	if (o->mesh->npos > SDL_MAX_VERTICES || o->mesh->ntri > SDL_MAX_TRIANGLES) {
		diag_error(&P->diag, name_at, PN_EXIT_RESOURCE, "the model has more than %d vertices or triangles (the limit)",
			   SDL_MAX_TRIANGLES);
		obj_release(o);
		return NULL;
	}
	if (err[0])
		diag_warning(&P->diag, name_at, "%s", err);
	return o;
}

/* The bit of m2_sections set when a section had an error: the mesh is dropped. */
#define M2_FAILED (1 << 8)

/* Names of the mesh2 sections. */
static const char *const m2_names[] = { "vertex_vectors", "normal_vectors", "face_indices", "normal_indices" };

/* Checks the order of mesh2 sections: each once, vectors before the indices into them. */
static bool m2_order_ok(sdl_state *P, sdl_obj *m, int section, const diag_loc *kw)
{
	int need = section == OBJ_M2_FACES ? OBJ_M2_VERTICES : section == OBJ_M2_NORMAL_INDICES ? OBJ_M2_NORMALS : -1;
	if (m->m2_sections & (1 << section)) {
		ERR(P, kw, "a second %s in the same mesh2", m2_names[section]);
		return false;
	}
	m->m2_sections |= 1 << section;
	if (need >= 0 && !(m->m2_sections & (1 << need))) {
		ERR(P, kw, "%s before %s", m2_names[section], m2_names[need]);
		return false;
	}
	if (section == OBJ_M2_NORMAL_INDICES && !(m->m2_sections & (1 << OBJ_M2_FACES))) {
		ERR(P, kw, "normal_indices before face_indices");
		return false;
	}
	return true;
}

/* Moves the items of a mesh2 section into the mesh (they were checked). */
static void m2_take(sdl_obj *m, int section, obj_list *l)
{
	mesh_data *d = m->mesh;
	switch (section) {
	case OBJ_M2_VERTICES:
		free(d->pos);
		d->pos = l->pts, d->npos = l->n, d->cap_pos = l->cap;
		l->pts = NULL;
		break;
	case OBJ_M2_NORMALS:
		free(d->nrm);
		for (size_t i = 0; i < l->n; i++)
			l->pts[i] = v3_norm(l->pts[i]);
		d->nrm = l->pts, d->nnrm = l->n, d->cap_nrm = l->cap;
		l->pts = NULL;
		break;
	case OBJ_M2_FACES:
		free(d->tri);
		d->tri = l->faces, d->ntri = l->n, d->cap_tri = l->cap;
		l->faces = NULL;
		break;
	default:
		free(d->tri_nrm);
		d->tri_nrm = l->faces;
		l->faces = NULL;
		break;
	}
}

/* Checks the indices of a mesh2 section against the vectors they index;
 * after an error in an earlier section, which may have left them out, they
 * are not checked (the mesh is dropped), so that one mistake is one error. */
static bool m2_indices_ok(sdl_state *P, sdl_obj *m, int section, obj_list *l, const diag_loc *count_at)
{
	mesh_data *d = m->mesh;
	if (m->m2_sections & M2_FAILED)
		return false;
	if (section == OBJ_M2_NORMAL_INDICES && l->n != d->ntri) {
		ERR(P, count_at, "normal_indices lists %zu triangles but face_indices has %zu", l->n, d->ntri);
		return false;
	}
	size_t nvec = section == OBJ_M2_FACES ? d->npos : d->nnrm;
	if (l->n && l->max_index >= nvec) {
		ERR(P, &l->max_at, "index %u out of range: the mesh has %zu %s", l->max_index, nvec,
		    section == OBJ_M2_FACES ? "vertices" : "normals");
		return false;
	}
	return true;
}

/* False after reporting when the points of l include 2-vectors, which only
 * a polygon takes (as POV-Ray's, in the plane z = 0). */
static bool list_no_2d(sdl_state *P, const obj_list *l, const char *what)
{
	if (!l->n2)
		return true;
	ERR(P, &l->first2_at, "expected a 3-component vector for %s, got a 2-component vector", what);
	return false;
}

/* One mesh2 section with its announced count. */
sdl_obj *obj_mesh2_section(sdl_state *P, sdl_obj *m, int section, const sdl_value *count,
			   const diag_loc *count_at, obj_list *l, const diag_loc *kw)
{
	long n;
	bool ok = m && l && m2_order_ok(P, m, section, kw) && !l->failed && list_no_2d(P, l, "a point");
	ok = ok && val_to_int(P, count, count_at, m2_names[section], 0, SDL_MAX_VERTICES, &n);
	if (ok && (size_t)n != l->n) {
		ERR(P, count_at, "%s announces %ld items but lists %zu", m2_names[section], n, l->n);
		ok = false;
	}
	if (ok && l->has_colour) {
		ERR(P, &l->colour_at, "expected a vector in %s, got a colour", m2_names[section]);
		ok = false;
	}
	if (ok && section >= OBJ_M2_FACES)
		ok = m2_indices_ok(P, m, section, l, count_at);
	if (ok && section == OBJ_M2_NORMALS)
		for (size_t i = 0; i < l->n && ok; i++)
			if (v3_len(l->pts[i]) == 0) {
				ERR(P, kw, "normal_vectors: normal %zu is zero", i);
				ok = false;
			}
	if (ok)
		m2_take(m, section, l);
	else if (m)
		m->m2_sections |= M2_FAILED;
	obj_list_free(l);
	return m;
}

/* The checks at the end of a mesh2: it has vertices and faces (a triangle at
 * least, as POV-Ray requires), and no errors. */
sdl_obj *obj_mesh2_done(sdl_state *P, sdl_obj *m)
{
	if (!m)
		return NULL;
	if (m->m2_sections & M2_FAILED) {
		obj_release(m);
		return NULL;
	}
	int need[] = { OBJ_M2_VERTICES, OBJ_M2_FACES };
	for (int i = 0; i < 2; i++)
		if (!(m->m2_sections & (1 << need[i]))) {
			ERR(P, &m->at, "the mesh2 has no %s", m2_names[need[i]]);
			obj_release(m);
			return NULL;
		}
	if ((m->m2_sections & (1 << OBJ_M2_NORMALS)) && !(m->m2_sections & (1 << OBJ_M2_NORMAL_INDICES))) {
		ERR(P, &m->at, "the mesh2 has normal_vectors but no normal_indices");
		obj_release(m);
		return NULL;
	}
	if (m->mesh->ntri == 0) { /* face_indices { 0 }: POV-Ray refuses it too */
		ERR(P, &m->at, "the mesh2 has no triangles");
		obj_release(m);
		return NULL;
	}
	return m;
}

/* A call Name(...) of no macro where an object goes: reported, and no object. */
sdl_obj *obj_call(sdl_state *P, sym *s, const diag_loc *at)
{
	val_unknown_call(P, s, at);
	return NULL;
}

/* union { ... }: a new empty union. */
sdl_obj *obj_union_new(sdl_state *P, const diag_loc *at)
{
	return obj_new(P, OBJ_UNION, "union", at);
}

/* Makes o one level deeper than child; false after a fatal error past the limit. */
static bool deeper(sdl_state *P, sdl_obj *o, const sdl_obj *child)
{
	if (child->depth + 1 > o->depth)
		o->depth = child->depth + 1;
	if (o->depth <= SDL_MAX_OBJECT_DEPTH)
		return true;
	diag_fatal(&P->diag, &o->at, PN_EXIT_RESOURCE, "objects nested more than %d deep", SDL_MAX_OBJECT_DEPTH);
	return false;
}

/* Adds a child to a union (taking it). */
sdl_obj *obj_union_add(sdl_state *P, sdl_obj *u, sdl_obj *child)
{
	if (!u || !child) {
		obj_release(child);
		return u;
	}
	if (u->nkids == u->capkids) {
		size_t cap = u->capkids ? u->capkids * 2 : 4;
		sdl_obj **k = realloc(u->kids, cap * sizeof *k);
		if (!k) {
			obj_release(child);
			sdl_out_of_memory(P, &u->at);
			return u;
		}
		u->kids = k;
		u->capkids = cap;
	}
	u->kids[u->nkids++] = child;
	deeper(P, u, child);
	return u;
}

/* object { Name ... }. */
sdl_obj *obj_ref_named(sdl_state *P, sym *s, const diag_loc *s_at, const diag_loc *kw)
{
	const sym_binding *b = sym_lookup(&P->syms, s);
	if (!b) {
		val_named(P, s, s_at);
		return NULL;
	}
	if (b->val.type == VAL_ERROR)
		return NULL;
	if (!b->obj) {
		char buf[48];
		ERR(P, s_at, "'%s' is %s, not an object", s->name, val_type_name(&b->val, buf, sizeof buf));
		return NULL;
	}
	return obj_ref_to(P, b->obj, kw);
}

/* A declared object's name alone where an object may go (the scene, a
 * union), which POV-Ray takes as object { Name }: false when the name holds
 * no object (a syntax error there); else true, with *out the reference (NULL
 * when the declaration had errors). */
bool obj_bare_named(sdl_state *P, sym *s, const diag_loc *at, sdl_obj **out)
{
	const sym_binding *b = sym_lookup(&P->syms, s);
	*out = NULL;
	if (!b || (b->val.type != VAL_ERROR && !b->obj))
		return false;
	*out = obj_ref_named(P, s, at, at);
	return true;
}

/* A new reference to target. */
sdl_obj *obj_ref_to(sdl_state *P, sdl_obj *target, const diag_loc *kw)
{
	sdl_obj *o = obj_new(P, OBJ_REF, target->name, kw);
	if (!o)
		return NULL;
	o->ref = obj_retain(target);
	deeper(P, o, o->ref);
	return o;
}

/* object { object-body ... }: the object itself, to which more modifiers apply. */
sdl_obj *obj_ref(sdl_state *P, sdl_obj *o, const diag_loc *kw)
{
	(void)P, (void)kw;
	return o;
}

/* Applies the transform and texture of mods to o. */
static void apply_common(sdl_obj *o, const obj_mods *mods)
{
	if (mods->has_xf) {
		o->m = o->has_xf ? xf_then(&o->m, &mods->m) : mods->m;
		o->has_xf = true;
	}
	o->tex = val_texture_merge(o->tex, mods->tex);
}

/* Applies the modifiers to o (and frees them). */
sdl_obj *obj_finish(sdl_state *P, sdl_obj *o, obj_mods *mods)
{
	if (!o || !mods) {
		obj_mods_free(mods);
		return o;
	}
	apply_common(o, mods);
	if (mods->given & (1u << OBJ_MOD_NO_SHADOW))
		o->no_shadow = true;
	if (mods->given & (1u << OBJ_MOD_NO_IMAGE))
		o->no_image = mods->no_image ? 1 : -1;
	if (mods->given & (1u << OBJ_MOD_TESSELLATION))
		o->tess = mods->tess;
	if (mods->given & (1u << OBJ_MOD_OPEN)) {
		if (o->kind == OBJ_CYLINDER || o->kind == OBJ_CONE || o->kind == OBJ_SOR || o->kind == OBJ_PRISM)
			o->open = true;
		else
			ERR(P, &mods->at[OBJ_MOD_OPEN], "'open' applies to cylinders, cones, sors and prisms, not to a %s",
			    o->name);
	}
	if ((mods->given & (1u << OBJ_MOD_STURM)) && o->kind != OBJ_TORUS && o->kind != OBJ_LATHE &&
	    o->kind != OBJ_SOR && o->kind != OBJ_PRISM)
		ERR(P, &mods->at[OBJ_MOD_STURM], "'sturm' applies to tori, lathes, sors and prisms, not to a %s", o->name);
	obj_mods_free(mods);
	return o;
}

/* Checks that no modifier of an area light was given to a point light. */
static bool point_light_ok(sdl_state *P, const obj_mods *m)
{
	static const struct { int mod; const char *name; } area_only[] = {
		{ OBJ_MOD_ADAPTIVE, "adaptive" }, { OBJ_MOD_JITTER, "jitter" },
		{ OBJ_MOD_CIRCULAR, "circular" }, { OBJ_MOD_ORIENT, "orient" } };
	for (size_t i = 0; m && i < sizeof area_only / sizeof area_only[0]; i++)
		if (m->given & (1u << area_only[i].mod)) {
			ERR(P, &m->at[area_only[i].mod], "'%s' needs an area_light", area_only[i].name);
			return false;
		}
	return true;
}

/* The object modifiers that a light's items may hold, and their keywords. */
static const struct { int mod; const char *name; } light_object_mods[] = {
	{ OBJ_MOD_NO_SHADOW, "no_shadow" }, { OBJ_MOD_NO_IMAGE, "no_image" }, { OBJ_MOD_HOLLOW, "hollow" },
	{ OBJ_MOD_NO_REFLECTION, "no_reflection" }, { OBJ_MOD_PIGMENT, "pigment" },
	{ OBJ_MOD_FINISH, "finish" }, { OBJ_MOD_TEXTURE, "texture" } };

/* The entry of light_object_mods given in m, and not in done (bits by
 * entry), that is written first; -1 when there is none. */
static int light_object_mod_next(const obj_mods *m, unsigned done)
{
	int first = -1;
	for (int i = 0; m && i < (int)(sizeof light_object_mods / sizeof light_object_mods[0]); i++) {
		const diag_loc *a = &m->at[light_object_mods[i].mod];
		if (!(m->given & (1u << light_object_mods[i].mod)) || (done & (1u << i)))
			continue;
		const diag_loc *b = first < 0 ? NULL : &m->at[light_object_mods[first].mod];
		if (!b || a->first_line < b->first_line ||
		    (a->first_line == b->first_line && a->first_column < b->first_column))
			first = i;
	}
	return first;
}

/* Checks that a light written out (not a declared one) has no object
 * modifier among its items, which POV-Ray reads as an error there. */
static bool light_object_mods_none(sdl_state *P, const obj_mods *m, const char *light)
{
	int i = light_object_mod_next(m, 0);
	if (i < 0)
		return true;
	ERR(P, &m->at[light_object_mods[i].mod], "unexpected '%s': a %s takes no object modifiers (POV-Ray "
	    "takes them only after a declared light's name, and ignores them)", light_object_mods[i].name, light);
	return false;
}

/* A light object of a kind with its colour and modifiers (the light's own parts). */
static sdl_obj *light_new(sdl_state *P, scene_light_kind kind, const float colour[3], const obj_mods *m,
			  const diag_loc *kw)
{
	sdl_obj *o = obj_new(P, OBJ_LIGHT, kind == SCENE_LIGHT_POLYGON ? "polygon_light" : "light_source", kw);
	if (!o)
		return NULL;
	o->light = calloc(1, sizeof *o->light);
	if (!o->light) {
		obj_release(o);
		sdl_out_of_memory(P, kw);
		return NULL;
	}
	scene_light *l = o->light;
	l->kind = kind;
	memcpy(l->color, colour, sizeof l->color);
	l->n1 = l->n2 = 1;
	l->adaptive = -1;
	if (m) {
		unsigned g = m->given;
		l->adaptive = g & (1u << OBJ_MOD_ADAPTIVE) ? m->adaptive : -1;
		l->jitter = g & (1u << OBJ_MOD_JITTER);
		l->circular = g & (1u << OBJ_MOD_CIRCULAR);
		l->orient = g & (1u << OBJ_MOD_ORIENT);
		l->two_sided = g & (1u << OBJ_MOD_TWO_SIDED);
		l->shadowless = g & (1u << OBJ_MOD_SHADOWLESS);
		l->fade_distance = g & (1u << OBJ_MOD_FADE_DISTANCE) ? m->fade_distance : 0;
		l->fade_power = g & (1u << OBJ_MOD_FADE_POWER) ? m->fade_power : 0;
		apply_common(o, m);
		o->tex = val_texture_none();
	}
	return o;
}

/* POV-Ray's checks of orient: it makes the light circular, and wants equal sizes. */
static void orient_check(sdl_state *P, scene_light *l, const obj_mods *m)
{
	if (!l->orient)
		return;
	if (!l->circular) {
		diag_warning(&P->diag, &m->at[OBJ_MOD_ORIENT], "orient applies to circular area lights: "
			     "this one is made circular, as POV-Ray does");
		l->circular = true;
	}
	if (l->n1 != l->n2)
		diag_warning(&P->diag, &m->at[OBJ_MOD_ORIENT], "with orient, POV-Ray wants the two sizes of the "
			     "area light equal (%d and %d)", l->n1, l->n2);
}

/* light_source { centre, colour ... }. */
sdl_obj *obj_light(sdl_state *P, const sdl_value *centre, const diag_loc *centre_at, const sdl_value *colour,
		   const diag_loc *colour_at, obj_mods *mods, const diag_loc *kw)
{
	v3 c;
	float rgb[3];
	sdl_obj *o = NULL;
	bool ok = val_to_v3(P, centre, centre_at, "the position of the light", &c);
	ok = val_to_rgb(P, colour, colour_at, "the light", rgb) && ok;
	bool area = mods && (mods->given & (1u << OBJ_MOD_AREA));
	if (!ok || (mods && mods->area_failed) || (!area && !point_light_ok(P, mods)) ||
	    !light_object_mods_none(P, mods, "light_source"))
		goto done;
	if (mods && (mods->given & (1u << OBJ_MOD_TWO_SIDED))) {
		ERR(P, &mods->at[OBJ_MOD_TWO_SIDED], "'two_sided' applies to polygon_light (area lights emit from both faces)");
		goto done;
	}
	o = light_new(P, area ? SCENE_LIGHT_AREA : SCENE_LIGHT_POINT, rgb, mods, kw);
	if (!o)
		goto done;
	o->light->centre = c;
	if (area) {
		o->light->axis1 = mods->axis1;
		o->light->axis2 = mods->axis2;
		o->light->n1 = mods->n1;
		o->light->n2 = mods->n2;
		o->light->two_sided = true;
		orient_check(P, o->light, mods);
	}
done:
	obj_mods_free(mods);
	return o;
}

/* light_source { centre ... } with no colour: one error, unless one was
 * already reported within the light (a broken modifier). */
static sdl_obj *light_uncoloured(sdl_state *P, const diag_loc *centre_at, obj_mods *mods)
{
	const diag_loc *e = &P->diag.last_error;
	bool inside = e->src && e->src->file == centre_at->src->file &&
		      (e->first_line > centre_at->first_line ||
		       (e->first_line == centre_at->first_line && e->first_column >= centre_at->first_column));
	if (!inside)
		ERR(P, centre_at, "a light_source needs a colour after its position, as in "
			"light_source { <0, 10, 0> color rgb <1, 1, 1> }");
	obj_mods_free(mods);
	return NULL;
}

/* Checks that only transforms follow a declared light, as in POV-Ray (which
 * reads its other light items there as errors). */
static bool named_light_mods_ok(sdl_state *P, const obj_mods *m)
{
	static const struct { int mod; const char *name; } light_only[] = {
		{ OBJ_MOD_AREA, "area_light" }, { OBJ_MOD_ADAPTIVE, "adaptive" }, { OBJ_MOD_JITTER, "jitter" },
		{ OBJ_MOD_CIRCULAR, "circular" }, { OBJ_MOD_ORIENT, "orient" },
		{ OBJ_MOD_FADE_DISTANCE, "fade_distance" }, { OBJ_MOD_FADE_POWER, "fade_power" },
		{ OBJ_MOD_TWO_SIDED, "two_sided" }, { OBJ_MOD_SHADOWLESS, "shadowless" } };
	if (m && m->area_failed)
		return false;
	for (size_t i = 0; m && i < sizeof light_only / sizeof light_only[0]; i++)
		if (m->given & (1u << light_only[i].mod)) {
			ERR(P, &m->at[light_only[i].mod], "after a declared light POV-Ray takes only transforms and "
			    "object modifiers: give '%s' in the light's #declare", light_only[i].name);
			return false;
		}
	return true;
}

/* Warns about each kind of object modifier after a declared light: POV-Ray
 * takes them there, for the copy of the light, and ignores them. */
static void named_light_object_mods(sdl_state *P, const obj_mods *m)
{
	unsigned done = 0;
	for (int i; (i = light_object_mod_next(m, done)) >= 0; done |= 1u << i)
		diag_warning(&P->diag, &m->at[light_object_mods[i].mod], "'%s' after a declared light is ignored, "
			     "as in POV-Ray", light_object_mods[i].name);
}

/* The light_source that t is (or refers to), or NULL after reporting that it
 * is none: a polygon_light or another object. */
static sdl_obj *named_light_target(sdl_state *P, sdl_obj *t, const char *name, const diag_loc *at)
{
	const sdl_obj *o = t;
	while (o->kind == OBJ_REF)
		o = o->ref;
	if (o->kind == OBJ_LIGHT && o->light->kind != SCENE_LIGHT_POLYGON)
		return t;
	if (o->kind == OBJ_LIGHT)
		ERR(P, at, "'%s' is a polygon_light, not a light_source: use object { %s ... }", name, name);
	else
		ERR(P, at, "'%s' is a %s, not a light_source: use object { %s ... }", name, o->name, name);
	return NULL;
}

/* light_source { Name [transforms] }: a new reference to a declared
 * light_source, moved by the transforms, as POV-Ray copies a light
 * identifier; any other value is a position without its colour. */
sdl_obj *obj_light_named(sdl_state *P, const sdl_value *v, const diag_loc *v_at, obj_mods *mods, const diag_loc *kw)
{
	if (v->type != VAL_OBJECT)
		return light_uncoloured(P, v_at, mods);
	const sym_binding *b = sym_lookup(&P->syms, v->u.sym);
	sdl_obj *t = b && b->obj ? named_light_target(P, b->obj, v->u.sym->name, v_at) : NULL;
	sdl_obj *o = NULL;
	if (t && named_light_mods_ok(P, mods) && (o = obj_ref_to(P, t, kw)) && mods) {
		named_light_object_mods(P, mods);
		apply_common(o, mods);
	}
	obj_mods_free(mods);
	return o;
}

/* light_source { v colour ... }: see sdl_obj.h. */
sdl_obj *obj_light_coloured(sdl_state *P, const sdl_value *v, const diag_loc *v_at, const sdl_value *colour,
			    const diag_loc *colour_at, obj_mods *mods, const diag_loc *kw)
{
	if (v->type != VAL_OBJECT)
		return obj_light(P, v, v_at, colour, colour_at, mods, kw);
	diag_warning(&P->diag, colour_at, "a colour after a declared light is ignored, as in POV-Ray "
		     "(\"Quick color belongs in texture\")");
	return obj_light_named(P, v, v_at, mods, kw);
}

/* Reverses the order of n points: a polygon_light emits on the side from which
 * its vertices, as written, are seen counter-clockwise in POV-Ray's left-handed
 * images, which is the side Newell's normal of the reversed order points to. */
static void reverse_points(v3 *pts, size_t n)
{
	for (size_t i = 0, j = n - 1; i < j; i++, j--) {
		v3 t = pts[i];
		pts[i] = pts[j];
		pts[j] = t;
	}
}

/* polygon_light { v1, v2, ... colour ... }. */
sdl_obj *obj_polygon_light(sdl_state *P, const sdl_value *first, const diag_loc *first_at, obj_list *rest,
			   const sdl_value *colour, const diag_loc *colour_at, obj_mods *mods, const diag_loc *kw)
{
	float rgb[3];
	sdl_obj *o = NULL;
	v3 *pts = NULL;
	if (!rest || rest->failed || !list_no_2d(P, rest, "a vertex of the polygon_light"))
		goto done;
	if (colour && rest->has_colour) {
		ERR(P, colour_at, "the polygon_light has two colours");
		goto done;
	}
	if (colour ? !val_to_rgb(P, colour, colour_at, "the light", rgb) : !rest->has_colour) {
		if (!colour)
			ERR(P, kw, "the polygon_light has no colour");
		goto done;
	}
	if (!colour)
		memcpy(rgb, rest->colour, sizeof rgb);
	if (mods && (mods->given & (1u << OBJ_MOD_AREA))) {
		ERR(P, &mods->at[OBJ_MOD_AREA], "'area_light' applies to light_source, not to polygon_light");
		goto done;
	}
	if (!point_light_ok(P, mods) || !light_object_mods_none(P, mods, "polygon_light"))
		goto done;
	size_t n = rest->n + 1;
	pts = malloc(n * sizeof *pts);
	if (!pts) {
		sdl_out_of_memory(P, kw);
		goto done;
	}
	if (!val_to_v3(P, first, first_at, "a vertex of the polygon_light", &pts[0]))
		goto done;
	if (rest->n)
		memcpy(pts + 1, rest->pts, rest->n * sizeof *pts);
	if (n > 3 && same_point(pts[n - 1], pts[0]))
		n--;
	reverse_points(pts, n);
	if (!planar_polygon(P, pts, n, kw, "polygon_light") || !(o = light_new(P, SCENE_LIGHT_POLYGON, rgb, mods, kw)))
		goto done;
	o->light->verts = pts;
	o->light->nverts = n;
	pts = NULL;
done:
	free(pts);
	obj_list_free(rest);
	obj_mods_free(mods);
	return o;
}

/* A new list of a kind; NULL after reporting when out of memory. */
obj_list *obj_list_new(sdl_state *P, int kind)
{
	obj_list *l = calloc(1, sizeof *l);
	if (!l)
		sdl_out_of_memory(P, NULL);
	else
		l->kind = kind;
	return l;
}

/* Makes room for one more item; false after reporting past the limit or out of memory. */
static bool list_room(sdl_state *P, obj_list *l, const diag_loc *at)
{
	if (l->n < l->cap)
		return true;
	if (l->n >= SDL_MAX_VERTICES) {
		diag_fatal(&P->diag, at, PN_EXIT_RESOURCE, "a list of more than %d items (the limit)", SDL_MAX_VERTICES);
		return false;
	}
	size_t cap = l->cap ? l->cap * 2 : 64;
	size_t elem = l->kind == OBJ_LIST_POINTS ? sizeof *l->pts : l->kind == OBJ_LIST_FACES ? sizeof *l->faces
		: sizeof *l->nums;
	void **p = l->kind == OBJ_LIST_POINTS ? (void **)&l->pts : l->kind == OBJ_LIST_FACES ? (void **)&l->faces
		: (void **)&l->nums;
	void *q = realloc(*p, cap * elem);
	if (!q) {
		sdl_out_of_memory(P, at);
		return false;
	}
	*p = q;
	l->cap = cap;
	return true;
}

/* Appends a face (index triple) to l. */
static void add_face(sdl_state *P, obj_list *l, const sdl_value *v, const diag_loc *at)
{
	if (v->type != VAL_VECTOR || v->n != 3) {
		if (v->type != VAL_ERROR) {
			char buf[48];
			ERR(P, at, "expected a vector of 3 indices, got %s", val_type_name(v, buf, sizeof buf));
		}
		l->failed = true;
		return;
	}
	uint32_t idx[3];
	for (int i = 0; i < 3; i++) {
		double x = v->u.v[i];
		if (x != floor(x) || x < 0 || x >= (double)SCENE_NONE) {
			ERR(P, at, "an index must be an integer from 0, got %g", x);
			l->failed = true;
			return;
		}
		idx[i] = (uint32_t)x;
		if ((l->n == 0 && i == 0) || idx[i] > l->max_index) {
			l->max_index = idx[i];
			l->max_at = *at;
		}
	}
	if (list_room(P, l, at))
		memcpy(l->faces[l->n++], idx, sizeof idx);
}

/* Appends an item to l (a point, a face or a number, by its kind). */
obj_list *obj_list_add(sdl_state *P, obj_list *l, const sdl_value *v, const diag_loc *at)
{
	if (!l || P->diag.stop)
		return l;
	if (l->kind == OBJ_LIST_FACES) {
		add_face(P, l, v, at);
		return l;
	}
	if (l->kind == OBJ_LIST_NUMBERS) {
		double x;
		if (!val_to_float(P, v, at, "a matrix", &x))
			l->failed = true;
		else if (list_room(P, l, at))
			l->nums[l->n++] = x;
		return l;
	}
	if (v->type == VAL_COLOUR && !l->has_colour) {
		l->has_colour = val_to_rgb(P, v, at, "the light", l->colour);
		l->colour_at = *at;
		return l;
	}
	v3 p;
	if (l->has_colour) {
		if (!l->failed) /* once, at the colour, however many points follow it */
			ERR(P, &l->colour_at, "expected a point, got a colour");
		l->failed = true;
	} else if (v->type == VAL_VECTOR && v->n == 2) {
		if (l->n2++ == 0)
			l->first2_at = *at;
		if (list_room(P, l, at))
			l->pts[l->n++] = v3_make(v->u.v[0], v->u.v[1], 0);
	} else if (!val_to_v3(P, v, at, "a point", &p)) {
		l->failed = true;
	} else if (list_room(P, l, at)) {
		if (l->n == l->n2)
			l->first3_at = *at;
		l->pts[l->n++] = p;
	}
	return l;
}

/* Frees a list. */
void obj_list_free(obj_list *l)
{
	if (!l)
		return;
	free(l->pts);
	free(l->faces);
	free(l->nums);
	free(l);
}

/* m, or new empty modifiers when m is NULL; NULL after reporting when out of memory. */
static obj_mods *mods_get(sdl_state *P, obj_mods *m)
{
	if (m)
		return m;
	m = calloc(1, sizeof *m);
	if (!m)
		sdl_out_of_memory(P, NULL);
	else
		m->m = xf_identity();
	return m;
}

/* Adds a transform (and frees it). */
obj_mods *obj_mods_transform(sdl_state *P, obj_mods *m, xf *t)
{
	if (t && (m = mods_get(P, m))) {
		m->m = xf_then(&m->m, t);
		m->has_xf = true;
	}
	free(t);
	return m;
}

/* Adds a pigment, finish or texture. */
obj_mods *obj_mods_texture(sdl_state *P, obj_mods *m, const sdl_tex *t)
{
	if ((m = mods_get(P, m)))
		m->tex = val_texture_merge(m->tex, *t);
	return m;
}

/* Adds a flag (no_shadow, open, jitter, ...). */
obj_mods *obj_mods_flag(sdl_state *P, obj_mods *m, int flag, const diag_loc *at)
{
	if ((m = mods_get(P, m))) {
		m->given |= 1u << flag;
		m->at[flag] = *at;
	}
	return m;
}

/* Adds a flag with POV-Ray's optional boolean (no_image, hollow,
 * no_reflection; v NULL when none is written: on). hollow and no_reflection
 * change nothing without media and reflection: they are only checked. */
obj_mods *obj_mods_bool(sdl_state *P, obj_mods *m, int flag, const sdl_value *v, const diag_loc *at)
{
	static const char *const names[] = { "no_image", "hollow", "no_reflection" };
	double x = 1;
	if (v && !val_to_float(P, v, at, names[flag - OBJ_MOD_NO_IMAGE], &x))
		return m;
	if ((m = obj_mods_flag(P, m, flag, at)) && flag == OBJ_MOD_NO_IMAGE)
		m->no_image = x != 0;
	return m;
}

/* An object modifier among a light's items (see sdl_obj.h); the first of
 * each kind is where messages point. */
obj_mods *obj_mods_light_object(sdl_state *P, obj_mods *m, int flag, const diag_loc *at, const sdl_value *v,
				const diag_loc *v_at)
{
	static const char *const names[] = { "no_image", "hollow", "no_reflection" };
	double x;
	if (v && !val_to_float(P, v, v_at, names[flag - OBJ_MOD_NO_IMAGE], &x))
		return m;
	if ((m = mods_get(P, m)) && !(m->given & (1u << flag))) {
		m->given |= 1u << flag;
		m->at[flag] = *at;
	}
	return m;
}

/* area_illumination [Bool] of a light: off is POV-Ray's default, and what
 * penumbra renders; on (which POV-Ray renders as the sum of each grid point
 * lighting with its own direction and distance, beyond the exact visible share
 * of the light) is an error. */
obj_mods *obj_mods_area_illumination(sdl_state *P, obj_mods *m, const sdl_value *v, const diag_loc *at)
{
	double x = 1;
	if (v && !val_to_float(P, v, at, "area_illumination", &x))
		return m;
	if (x != 0)
		ERR(P, at, "'area_illumination on' is not supported by penumbra: an area light lights a point from its "
		    "centre, scaled by the exact visible share of the light, as POV-Ray does with area_illumination off "
		    "(its default)");
	return m;
}

/* Adds a modifier with a number (tessellation, adaptive, fade_distance, fade_power). */
obj_mods *obj_mods_number(sdl_state *P, obj_mods *m, int which, const sdl_value *v, const diag_loc *at)
{
	long n;
	double x;
	if (!(m = mods_get(P, m)))
		return m;
	switch (which) {
	case OBJ_MOD_TESSELLATION:
		if (!val_to_int(P, v, at, "tessellation", TESS_MIN_RES, TESS_MAX_RES, &n))
			return m;
		m->tess = (int)n;
		break;
	case OBJ_MOD_ADAPTIVE:
		if (!val_to_int_trunc(P, v, at, "adaptive", 0, 100, &n))
			return m;
		m->adaptive = (int)n;
		break;
	default:
		if (!val_to_float(P, v, at, which == OBJ_MOD_FADE_DISTANCE ? "fade_distance" : "fade_power", &x))
			return m;
		if (which == OBJ_MOD_FADE_DISTANCE ? !(x > 0) : !(x >= 0)) {
			ERR(P, at, "%s must be %s 0, got %g", which == OBJ_MOD_FADE_DISTANCE ? "fade_distance" : "fade_power",
			    which == OBJ_MOD_FADE_DISTANCE ? ">" : ">=", x);
			return m;
		}
		if (which == OBJ_MOD_FADE_DISTANCE)
			m->fade_distance = x;
		else
			m->fade_power = x;
		break;
	}
	m->given |= 1u << which;
	m->at[which] = *at;
	return m;
}

/* Axes of an area_light written after transforms: POV-Ray moves a light's
 * axes by the transforms that follow area_light only, so the ones before it
 * (which the light's composed transform will apply) are undone here. */
static void area_axes_after(const obj_mods *m, v3 *a1, v3 *a2)
{
	xf inv;
	if (!m->has_xf || !val_xf_inverse(&m->m, &inv))
		return;
	*a1 = xf_dir(&inv, *a1);
	*a2 = xf_dir(&inv, *a2);
}

/* area_light <axis1>, <axis2>, n1, n2. */
obj_mods *obj_mods_area(sdl_state *P, obj_mods *m, const sdl_value *args, const diag_loc *at, const diag_loc *kw)
{
	v3 a1, a2;
	long n1, n2;
	if (!(m = mods_get(P, m)))
		return m;
	bool ok = val_to_v3(P, &args[0], &at[0], "the first axis of the area light", &a1);
	ok = val_to_v3(P, &args[1], &at[1], "the second axis of the area light", &a2) && ok;
	ok = val_to_int_trunc(P, &args[2], &at[2], "the first size of the area light", 1, OBJ_MAX_GRID, &n1) && ok;
	ok = val_to_int_trunc(P, &args[3], &at[3], "the second size of the area light", 1, OBJ_MAX_GRID, &n2) && ok;
	if (ok && !(v3_len(v3_cross(a1, a2)) > 0)) {
		ERR(P, kw, "the axes of the area light are parallel or zero: it has no area");
		ok = false;
	}
	if (!ok) {
		m->area_failed = true;
		return m;
	}
	area_axes_after(m, &a1, &a2);
	m->axis1 = a1, m->axis2 = a2;
	m->n1 = (int)n1, m->n2 = (int)n2;
	m->given |= 1u << OBJ_MOD_AREA;
	m->at[OBJ_MOD_AREA] = *kw;
	return m;
}

/* Frees modifiers. */
void obj_mods_free(obj_mods *m)
{
	free(m);
}

/* Adds a spline or sweep keyword to the ones so far (the last one of each kind wins). */
int obj_sweep_opt(int opts, int item)
{
	return item & OBJ_SPLINE_MASK ? (opts & ~OBJ_SPLINE_MASK) | item
		: (opts & ~(OBJ_SWEEP_LINEAR | OBJ_SWEEP_CONIC)) | item;
}

/* The names of the splines, by 1 + tess_spline. */
static const char *const spline_names[] = { "", "linear_spline", "quadratic_spline", "cubic_spline", "bezier_spline" };

/* Checks that the points of a lathe, sor or prism are 2-vectors and as many as announced. */
static bool sweep_points_ok(sdl_state *P, const obj_list *pts, long n, const diag_loc *count_at, const char *what)
{
	if ((size_t)n != pts->n) {
		ERR(P, count_at, "the %s announces %ld points but lists %zu", what, n, pts->n);
		return false;
	}
	if (pts->has_colour) {
		ERR(P, &pts->colour_at, "expected a point of the %s, got a colour", what);
		return false;
	}
	if (pts->n2 != pts->n) {
		ERR(P, &pts->first3_at, "expected a 2-component vector for a point of the %s", what);
		return false;
	}
	return true;
}

/* Checks the points of a lathe against its spline, as POV-Ray 3.8: the
 * count, and radii >= 0 for the points on the curve. */
static bool lathe_points_ok(sdl_state *P, const v3 *p, size_t n, int spline, const diag_loc *kw)
{
	static const size_t least[] = { 2, 3, 4, 4 };
	static const char *const words[] = { "two", "three", "four", "four" };
	if (spline == TESS_BEZIER_SPLINE && (n < 4 || n % 4)) {
		ERR(P, kw, "a lathe with a bezier_spline needs four points per segment, got %zu points", n);
		return false;
	}
	if (n < least[spline]) {
		ERR(P, kw, "a lathe with a %s needs at least %s points, got %zu", spline_names[spline + 1], words[spline], n);
		return false;
	}
	for (size_t i = 0; i < n; i++) {
		bool on_curve = spline == TESS_LINEAR_SPLINE || (spline == TESS_QUADRATIC_SPLINE && i > 0) ||
			(spline == TESS_CUBIC_SPLINE && i > 0 && i + 1 < n) || (spline == TESS_BEZIER_SPLINE && i % 4 % 3 == 0);
		if (on_curve && p[i].x < 0) {
			ERR(P, kw, "point %zu of the lathe has a radius (x) below 0: %g", i + 1, p[i].x);
			return false;
		}
	}
	return true;
}

/* Checks the points of a sor, as POV-Ray: at least 4, radii >= 0, heights
 * rising from the second point to the last but one, and the heights that
 * set the slopes at the ends apart. */
static bool sor_points_ok(sdl_state *P, const v3 *p, size_t n, const diag_loc *kw)
{
	if (n < 4) {
		ERR(P, kw, "a sor needs at least four points, got %zu", n);
		return false;
	}
	for (size_t i = 0; i < n; i++)
		if (p[i].x < 0) {
			ERR(P, kw, "point %zu of the sor has a radius (x) below 0: %g", i + 1, p[i].x);
			return false;
		}
	for (size_t i = 2; i + 1 < n; i++)
		if (!(p[i].y > p[i - 1].y)) {
			ERR(P, kw, "the heights (y) of a sor must rise from its second point to the last but one: point %zu "
			    "(%g) is not above point %zu (%g)", i + 1, p[i].y, i, p[i - 1].y);
			return false;
		}
	if (p[2].y == p[0].y || p[n - 1].y == p[n - 3].y) {
		ERR(P, kw, "the %s point of the sor is at the height of the %s, which leaves its slope undefined",
		    p[2].y == p[0].y ? "first" : "last", p[2].y == p[0].y ? "third" : "third from last");
		return false;
	}
	return true;
}

/* True when a and b are the same 2-D point to POV-Ray's precision (1e-10). */
static bool same_2d(v3 a, v3 b)
{
	return fabs(a.x - b.x) < 1e-10 && fabs(a.y - b.y) < 1e-10;
}

/* Appends the end of an outline to o->ends. */
static void add_outline(sdl_obj *o, size_t end)
{
	o->ends[o->nends++] = (int)end;
}

/* Splits the points of a linear_spline prism into its outlines, each closed
 * by repeating its first point (a last one left open is closed, with a
 * warning, as POV-Ray does); drops the closing points and sets o->ends. */
static bool prism_linear_outlines(sdl_state *P, sdl_obj *o, v3 *p, size_t n, const diag_loc *kw)
{
	size_t kept = 0, first = 0;
	v3 head = n ? p[0] : v3_make(0, 0, 0);
	for (size_t i = 0; i < n; i++) {
		if (i == first)
			head = p[i];
		bool closes = i > first && same_2d(p[i], head);
		if (!closes)
			p[kept++] = p[i];
		if (closes || i + 1 == n) {
			if (!closes)
				diag_warning(&P->diag, kw, "the last outline of the prism is not closed (its first point is not "
					     "repeated): closed, as POV-Ray does");
			size_t start = o->nends ? (size_t)o->ends[o->nends - 1] : 0;
			if (kept - start < 3) {
				ERR(P, kw, "outline %d of the prism has %zu point%s, fewer than 3", o->nends + 1, kept - start,
				    kept - start == 1 ? "" : "s");
				return false;
			}
			add_outline(o, kept);
			first = i + 1;
		}
	}
	o->mesh->npos = kept;
	return true;
}

/* Splits the points of a quadratic or cubic prism into its outlines, as
 * POV-Ray: an outline starts with a control point and ends where its second
 * point comes again (followed, for a cubic one, by one more control point);
 * one or two points left after the last outline are left out, as POV-Ray
 * does, with a warning. */
static bool prism_spline_outlines(sdl_state *P, sdl_obj *o, const v3 *p, size_t n, const diag_loc *kw)
{
	size_t s = 0, extra = o->spline == TESS_CUBIC_SPLINE ? 1 : 0;
	while (s + 2 < n) {
		size_t i = s + 2;
		while (i + extra < n && !same_2d(p[i], p[s + 1]))
			i++;
		if (i + extra >= n) {
			ERR(P, kw, "the %s outline of the prism from point %zu is not closed: a point must repeat its second "
			    "point%s (POV-Ray leaves such a prism out)", spline_names[o->spline + 1], s + 1,
			    extra ? ", and one more control point follow it" : "");
			return false;
		}
		add_outline(o, i + extra + 1);
		s = i + extra + 1;
	}
	if (s < n)
		diag_warning(&P->diag, kw, "point%s %zu%s after the last outline of the prism %s left out, as POV-Ray does",
			     s + 1 < n ? "s" : "", s + 1, s + 1 < n ? " and on" : "", s + 1 < n ? "are" : "is");
	o->mesh->npos = s;
	return true;
}

/* Checks a bezier_spline prism, as POV-Ray: groups of four points, each
 * starting where the one before ends (the first where the last ends). */
static bool prism_bezier_outline(sdl_state *P, sdl_obj *o, const v3 *p, size_t n, const diag_loc *kw)
{
	if (n % 4) {
		ERR(P, kw, "a prism with a bezier_spline needs four points per segment, got %zu points", n);
		return false;
	}
	for (size_t i = 0; i < n; i += 4)
		if (!same_2d(p[i], p[(i + n - 1) % n])) {
			ERR(P, kw, "the bezier_spline outline of the prism is not closed: point %zu must repeat point %zu "
			    "(POV-Ray leaves such a prism out)", i + 1, (i + n - 1) % n + 1);
			return false;
		}
	add_outline(o, n);
	return true;
}

/* Splits the points of a prism into its outlines by its spline; sets o->ends. */
static bool prism_outlines(sdl_state *P, sdl_obj *o, v3 *p, size_t n, const diag_loc *kw)
{
	static const size_t least[] = { 3, 5, 6, 4 };
	static const char *const words[] = { "three", "five", "six", "four" };
	if (n < least[o->spline]) {
		ERR(P, kw, "a prism with a %s needs at least %s points, got %zu", spline_names[o->spline + 1],
		    words[o->spline], n);
		return false;
	}
	o->ends = malloc((n / 3 + 1) * sizeof *o->ends);
	if (!o->ends) {
		sdl_out_of_memory(P, kw);
		return false;
	}
	return o->spline == TESS_LINEAR_SPLINE ? prism_linear_outlines(P, o, p, n, kw)
		: o->spline == TESS_BEZIER_SPLINE ? prism_bezier_outline(P, o, p, n, kw)
		: prism_spline_outlines(P, o, p, n, kw);
}

/* Checks the outlines of a prism: each of some area, none meeting another or itself. */
static bool prism_outlines_ok(sdl_state *P, const sdl_obj *o, const diag_loc *kw)
{
	const v3 *p = o->mesh->pos;
	for (int k = 0; k < o->nends; k++) {
		int s = k ? o->ends[k - 1] : 0;
		v3 nv = newell(p + s, (size_t)(o->ends[k] - s));
		if (!(fabs(nv.z) > 0) || !isfinite(nv.z)) {
			ERR(P, kw, "outline %d of the prism has no area", k + 1);
			return false;
		}
	}
	if (!poly_chains_simple(p, o->ends, NULL, o->nends)) {
		ERR(P, kw, "the outlines of the prism cross or touch (themselves or each other)");
		return false;
	}
	return true;
}

/* Reads the heights, spline and outlines of a prism into o. */
static bool prism_shape(sdl_state *P, sdl_obj *o, int opts, const sdl_value *h, const diag_loc *h_at)
{
	o->conic = opts & OBJ_SWEEP_CONIC;
	if (!arg_float(P, h, h_at, 0, "the first height of the prism", &o->r[0])
	    || !arg_float(P, h, h_at, 1, "the second height of the prism", &o->r[1]))
		return false;
	if (o->r[0] == o->r[1]) {
		ERR(P, &h_at[1], "the prism has no height: both heights are %g", o->r[0]);
		return false;
	}
	return prism_outlines(P, o, o->mesh->pos, o->mesh->npos, &o->at) &&
	       (o->spline != TESS_LINEAR_SPLINE || prism_outlines_ok(P, o, &o->at));
}

/* The keyword of a kind of swept object. */
static const char *sweep_name(obj_kind kind)
{
	return kind == OBJ_LATHE ? "lathe" : kind == OBJ_SOR ? "sor" : "prism";
}

/* lathe, sor and prism: POV-Ray's objects of a curve of 2-D points turned
 * about the y axis or swept along it. */
sdl_obj *obj_sweep(sdl_state *P, obj_kind kind, int opts, const diag_loc *opts_at, const sdl_value *heights,
		   const diag_loc *heights_at, const sdl_value *count, const diag_loc *count_at, obj_list *pts,
		   obj_mods *mods, const diag_loc *kw)
{
	const char *what = sweep_name(kind);
	char buf[64];
	long n;
	sdl_obj *o = NULL;
	snprintf(buf, sizeof buf, "the number of points of the %s", what);
	if (!val_to_int(P, count, count_at, buf, 0, SDL_MAX_VERTICES, &n) || !pts || pts->failed ||
	    !sweep_points_ok(P, pts, n, count_at, what))
		goto fail;
	if (kind != OBJ_PRISM && (opts & (OBJ_SWEEP_LINEAR | OBJ_SWEEP_CONIC))) {
		ERR(P, opts_at, "'%s' applies to prisms, not to a %s", opts & OBJ_SWEEP_CONIC ? "conic_sweep" : "linear_sweep",
		    what);
		goto fail;
	}
	if (!(o = obj_new(P, kind, what, kw)) || !give_mesh(P, o))
		goto fail;
	o->mesh->pos = pts->pts, o->mesh->npos = pts->n, o->mesh->cap_pos = pts->cap;
	pts->pts = NULL;
	o->spline = (opts & OBJ_SPLINE_MASK) ? (opts & OBJ_SPLINE_MASK) - 1 : TESS_LINEAR_SPLINE;
	bool ok = kind == OBJ_LATHE ? lathe_points_ok(P, o->mesh->pos, o->mesh->npos, o->spline, kw)
		: kind == OBJ_SOR ? sor_points_ok(P, o->mesh->pos, o->mesh->npos, kw)
		: prism_shape(P, o, opts, heights, heights_at);
	if (!ok)
		goto fail;
	obj_list_free(pts);
	return obj_finish(P, o, mods);
fail:
	obj_release(o);
	obj_list_free(pts);
	obj_mods_free(mods);
	return NULL;
}
