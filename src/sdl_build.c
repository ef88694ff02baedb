/* sdl_build.c: from parsed objects to the scene model. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "camera.h"
#include "light.h"
#include "sdl_build.h"
#include "sdl_state.h"
#include "status.h"
#include "tessellate.h"

/* Reports a scene error at at. */
#define ERR(P, at, ...) diag_error(&(P)->diag, (at), PN_EXIT_SCENE, __VA_ARGS__)

/* What an object is built with: the transform to world space and what it inherits. */
typedef struct build_ctx {
	xf m;
	sdl_tex inherited;   /* texture of the nearest textured ancestor */
	sdl_tex override;    /* texture of an object { } around this object, replacing its own */
	bool no_shadow;
	bool no_image;
	int image_over;      /* no_image of an object { } around this object, replacing its own: 1 on, -1 off, 0 none */
	int tess;
	uint32_t object;     /* index of the top-level object */
} build_ctx;

/* The scene_tri_flags of the triangles built in context c (but smooth). */
static uint32_t tri_flags(const build_ctx *c)
{
	return (c->no_shadow ? SCENE_TRI_NO_SHADOW : 0) | (c->no_image ? SCENE_TRI_NO_IMAGE : 0);
}

/* Sets up the builder. */
void build_init(build_state *b)
{
	*b = (build_state){ 0 };
}

/* Frees the builder. */
void build_free(build_state *b)
{
	free(b->mat_slots);
	mesh_data_free(&b->tmp);
	free(b->planes);
	*b = (build_state){ 0 };
}

/* A scene location from a parse location. */
static scene_loc scene_loc_of(sdl_state *P, const diag_loc *at)
{
	scene_loc l = { "", at->first_line, at->first_column };
	if (at->src) {
		const char *f = scene_add_string(P->scene, at->src->file->name);
		l.file = f ? f : "";
	}
	return l;
}

/* Extends the bounds of the scene (planes excluded) by p. */
static void grow_bounds(build_state *b, v3 p)
{
	if (!b->has_bounds) {
		b->lo = b->hi = p;
		b->has_bounds = true;
	} else {
		b->lo = v3_min(b->lo, p);
		b->hi = v3_max(b->hi, p);
	}
}

/* Hash of a material's bytes. */
static size_t material_hash(const scene_material *m)
{
	const unsigned char *p = (const unsigned char *)m;
	size_t h = 2166136261u;
	for (size_t i = 0; i < sizeof *m; i++)
		h = (h ^ p[i]) * 16777619u;
	return h;
}

/* Doubles the material hash table; false when out of memory. */
static bool material_rehash(sdl_state *P)
{
	build_state *b = &P->build;
	size_t cap = b->mat_cap ? b->mat_cap * 2 : 256;
	uint32_t *slots = calloc(cap, sizeof *slots);
	if (!slots)
		return false;
	for (size_t i = 0; i < P->scene->nmaterials; i++) {
		size_t h = material_hash(&P->scene->materials[i]) & (cap - 1);
		while (slots[h])
			h = (h + 1) & (cap - 1);
		slots[h] = (uint32_t)i + 1;
	}
	free(b->mat_slots);
	b->mat_slots = slots;
	b->mat_cap = cap;
	return true;
}

/* The index of the material of texture t (POV-Ray's defaults where t gives nothing). */
static uint32_t material_of(sdl_state *P, const sdl_tex *t)
{
	build_state *b = &P->build;
	scene_material m;
	memset(&m, 0, sizeof m);
	m.diffuse = TEX_DEFAULT_DIFFUSE;
	m.ambient = TEX_DEFAULT_AMBIENT;
	if (t->given & TEX_PIGMENT)
		memcpy(m.pigment, t->pigment, sizeof m.pigment);
	if (t->given & TEX_DIFFUSE)
		m.diffuse = t->diffuse;
	if (t->given & TEX_AMBIENT)
		m.ambient = t->ambient;
	if (t->given & TEX_EMISSION)
		memcpy(m.emission, t->emission, sizeof m.emission);
	if (2 * (P->scene->nmaterials + 1) > b->mat_cap && !material_rehash(P))
		return SCENE_NONE;
	size_t h = material_hash(&m) & (b->mat_cap - 1);
	for (; b->mat_slots[h]; h = (h + 1) & (b->mat_cap - 1))
		if (memcmp(&P->scene->materials[b->mat_slots[h] - 1], &m, sizeof m) == 0)
			return b->mat_slots[h] - 1;
	uint32_t idx = scene_add_material(P->scene, &m);
	if (idx != SCENE_NONE)
		b->mat_slots[h] = idx + 1;
	return idx;
}

/* Determinant of the linear part of t. */
static double xf_det(const xf *t)
{
	const double (*m)[4] = t->m;
	return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
		+ m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

/* 1 when the triangle a, b, c has no area (its edges are parallel or zero),
 * -1 when its area is beyond the range of doubles, else 0. */
static int degenerate(v3 a, v3 b, v3 c)
{
	v3 e1 = v3_sub(b, a), e2 = v3_sub(c, a);
	double n = v3_len(v3_cross(e1, e2));
	if (!isfinite(n))
		return -1;
	return !(n > 1e-14 * v3_len(e1) * v3_len(e2));
}

/* Checks that the scene stays within its limits after adding npos positions and ntri triangles. */
static bool within_limits(sdl_state *P, size_t npos, size_t ntri, const diag_loc *at)
{
	scene *s = P->scene;
	if (s->npos + npos <= SDL_MAX_VERTICES && s->ntris + ntri <= SDL_MAX_TRIANGLES)
		return true;
	diag_fatal(&P->diag, at, PN_EXIT_RESOURCE, "the scene has more than %d %s (the limit)",
		   s->npos + npos > SDL_MAX_VERTICES ? SDL_MAX_VERTICES : SDL_MAX_TRIANGLES,
		   s->npos + npos > SDL_MAX_VERTICES ? "vertices" : "triangles");
	return false;
}

/* Appends mesh d, transformed by c->m, with the material and flags of the context. */
static void append_mesh(sdl_state *P, const mesh_data *d, const build_ctx *c, uint32_t mat, const diag_loc *at)
{
	scene *s = P->scene;
	build_state *b = &P->build;
	if (!within_limits(P, d->npos, d->ntri, at))
		return;
	size_t base = s->npos, nbase = s->nnrm;
	v3 *pos = scene_add_positions(s, d->npos);
	v3 *nrm = d->nnrm ? scene_add_normals(s, d->nnrm) : NULL;
	scene_tri *tris = scene_add_tris(s, d->ntri);
	if ((d->npos && !pos) || (d->nnrm && !nrm) || (d->ntri && !tris)) {
		sdl_out_of_memory(P, at);
		return;
	}
	for (size_t i = 0; i < d->npos; i++) {
		pos[i] = xf_point(&c->m, d->pos[i]);
		if (!v3_finite(pos[i])) {
			ERR(P, at, "the transforms take a vertex of this object beyond the range of numbers");
			s->ntris -= d->ntri; /* the scene is discarded with the error */
			return;
		}
		grow_bounds(b, pos[i]);
	}
	xf nm = val_xf_normal(&c->m);
	for (size_t i = 0; i < d->nnrm; i++)
		nrm[i] = v3_norm(xf_dir(&nm, d->nrm[i]));
	bool flip = xf_det(&c->m) < 0;
	size_t kept = 0;
	for (size_t i = 0; i < d->ntri; i++) {
		const uint32_t *v = d->tri[i];
		int deg = degenerate(pos[v[0]], pos[v[1]], pos[v[2]]);
		if (deg < 0) {
			ERR(P, at, "a triangle of this object is too large: its area is beyond the range of numbers");
			s->ntris -= d->ntri; /* the scene is discarded with the error */
			return;
		}
		if (deg) {
			b->degenerate++;
			continue;
		}
		scene_tri *t = &tris[kept++];
		int order[3] = { 0, flip ? 2 : 1, flip ? 1 : 2 };
		bool smooth = d->tri_nrm != NULL;
		for (int k = 0; k < 3; k++) {
			t->v[k] = (uint32_t)(base + v[order[k]]);
			uint32_t n = d->tri_nrm ? d->tri_nrm[i][order[k]] : SCENE_NONE;
			t->n[k] = n == SCENE_NONE ? SCENE_NONE : (uint32_t)(nbase + n);
			smooth = smooth && n != SCENE_NONE;
		}
		t->material = mat;
		t->object = c->object;
		t->flags = tri_flags(c) | (smooth ? SCENE_TRI_SMOOTH : 0);
	}
	s->ntris -= d->ntri - kept;
	b->degenerate += d->degenerate;
}

/* Tessellates primitive o into the builder's scratch mesh; 0, -1 out of memory, -2 degenerate. */
static int tessellate(sdl_state *P, const sdl_obj *o, int res, bool open)
{
	mesh_data *m = &P->build.tmp;
	m->npos = m->nnrm = m->ntri = m->degenerate = 0;
	free(m->tri_nrm);
	m->tri_nrm = NULL;
	switch (o->kind) {
	case OBJ_SPHERE: return tess_sphere(m, o->p[0], o->r[0], res);
	case OBJ_BOX: return tess_box(m, o->p[0], o->p[1]);
	case OBJ_CYLINDER: return tess_cylinder(m, o->p[0], o->p[1], o->r[0], open, res);
	case OBJ_CONE: return tess_cone(m, o->p[0], o->r[0], o->p[1], o->r[1], open, res);
	case OBJ_DISC: return tess_disc(m, o->p[0], o->p[1], o->r[0], o->r[1], res);
	case OBJ_POLYGON: return tess_polygon(m, o->mesh->pos, o->mesh->npos);
	case OBJ_TORUS: return tess_torus(m, o->r[0], o->r[1], res);
	case OBJ_LATHE: return tess_lathe(m, o->mesh->pos, o->mesh->npos, o->spline, res);
	case OBJ_SOR: return tess_sor(m, o->mesh->pos, o->mesh->npos, open, res);
	case OBJ_PRISM:
		return tess_prism(m, o->mesh->pos, o->ends, o->nends, o->spline, o->r[0], o->r[1], o->conic, open, res);
	default: {
		bool smooth = o->kind == OBJ_SMOOTH_TRIANGLE;
		uint32_t v[3], n[3] = { SCENE_NONE, SCENE_NONE, SCENE_NONE };
		for (int i = 0; i < 3; i++) {
			v[i] = mesh_add_pos(m, o->p[i]);
			if (smooth)
				n[i] = mesh_add_nrm(m, o->p[3 + i]);
			if (v[i] == SCENE_NONE || (smooth && n[i] == SCENE_NONE))
				return -1;
		}
		return mesh_add_tri(m, v[0], v[1], v[2], smooth ? n : NULL);
	}
	}
}

/* Builds a plane: two triangles now, their corners once the bounds are known. */
static void build_plane_obj(sdl_state *P, const sdl_obj *o, const build_ctx *c, uint32_t mat)
{
	build_state *b = &P->build;
	scene *s = P->scene;
	if (!within_limits(P, 4, 2, &o->at))
		return;
	if (b->nplanes == b->capplanes) {
		size_t cap = b->capplanes ? b->capplanes * 2 : 8;
		build_plane *q = realloc(b->planes, cap * sizeof *q);
		if (!q) {
			sdl_out_of_memory(P, &o->at);
			return;
		}
		b->planes = q;
		b->capplanes = cap;
	}
	xf nm = val_xf_normal(&c->m);
	build_plane *pl = &b->planes[b->nplanes];
	pl->normal = v3_norm(xf_dir(&nm, o->p[0]));
	pl->point = xf_point(&c->m, v3_scale(o->p[0], o->r[0]));
	pl->first_pos = (uint32_t)s->npos;
	pl->first_tri = (uint32_t)s->ntris;
	v3 *pos = scene_add_positions(s, 4);
	scene_tri *t = scene_add_tris(s, 2);
	if (!pos || !t) {
		sdl_out_of_memory(P, &o->at);
		return;
	}
	memset(pos, 0, 4 * sizeof *pos);
	static const int corner[2][3] = { { 0, 1, 2 }, { 0, 2, 3 } };
	for (int i = 0; i < 2; i++) {
		for (int k = 0; k < 3; k++) {
			t[i].v[k] = pl->first_pos + (uint32_t)corner[i][k];
			t[i].n[k] = SCENE_NONE;
		}
		t[i].material = mat;
		t[i].object = c->object;
		t[i].flags = tri_flags(c);
	}
	b->nplanes++;
}

/* Builds a primitive (not a union, a reference or a light). */
static void build_leaf(sdl_state *P, const sdl_obj *o, const build_ctx *c)
{
	uint32_t mat = material_of(P, &c->inherited);
	if (mat == SCENE_NONE) {
		sdl_out_of_memory(P, &o->at);
		return;
	}
	if (o->kind == OBJ_PLANE) {
		build_plane_obj(P, o, c, mat);
		return;
	}
	if (o->kind == OBJ_MESH) {
		append_mesh(P, o->mesh, c, mat, &o->at);
		return;
	}
	int rc = tessellate(P, o, o->tess ? o->tess : c->tess, o->open);
	if (rc == -1)
		sdl_out_of_memory(P, &o->at);
	else if (rc == -2 && o->kind == OBJ_POLYGON)
		ERR(P, &o->at, "the polygon is not simple (its edges cross)");
	else if (rc == -2 && o->kind == OBJ_LATHE)
		ERR(P, &o->at, "the curve of the lathe crosses or touches itself, or lies on the y axis");
	else if (rc == -2 && o->kind == OBJ_SOR)
		ERR(P, &o->at, "the curve of the sor crosses or touches itself, or lies on the y axis");
	else if (rc == -2 && o->kind == OBJ_PRISM)
		ERR(P, &o->at, "the outlines of the prism cross or touch (themselves or each other), or one has no area");
	else if (rc == -2)
		ERR(P, &o->at, "the %s is degenerate", o->name);
	else
		append_mesh(P, &P->build.tmp, c, mat, &o->at);
}

/* The vertices of an area light (a parallelogram, or the regular polygon
 * inscribed in its ellipse when circular); false when out of memory. */
static bool area_light_verts(scene_light *l)
{
	size_t n = l->circular ? SDL_CIRCULAR_SIDES : 4;
	v3 *v = malloc(n * sizeof *v);
	if (!v)
		return false;
	v3 h1 = v3_scale(l->axis1, 0.5), h2 = v3_scale(l->axis2, 0.5);
	for (size_t i = 0; i < n; i++) {
		double a, b;
		if (l->circular) {
			a = cos(2 * SDL_PI * (double)i / (double)n);
			b = sin(2 * SDL_PI * (double)i / (double)n);
		} else {
			a = i == 0 || i == 3 ? -1 : 1;
			b = i < 2 ? -1 : 1;
		}
		v[i] = v3_add(l->centre, v3_add(v3_scale(h1, a), v3_scale(h2, b)));
	}
	l->verts = v;
	l->nverts = n;
	return true;
}

/* Newell's vector of a polygon. */
static v3 newell_of(const v3 *p, size_t n)
{
	v3 s = { 0, 0, 0 };
	for (size_t i = 0; i < n; i++) {
		v3 a = p[i], b = p[(i + 1) % n];
		s = v3_add(s, v3_make((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y)));
	}
	return s;
}

/* Area-weighted centroid of a planar polygon with Newell vector nv. */
static v3 polygon_centroid(const v3 *p, size_t n, v3 nv)
{
	v3 c = { 0, 0, 0 };
	double w = 0;
	for (size_t i = 1; i + 1 < n; i++) {
		double a = v3_dot(v3_cross(v3_sub(p[i], p[0]), v3_sub(p[i + 1], p[0])), nv);
		c = v3_madd(c, v3_add(p[0], v3_add(p[i], p[i + 1])), a / 3);
		w += a;
	}
	return w != 0 ? v3_scale(c, 1 / w) : p[0];
}

/* True when the light's vertices and its area (Newell's normal nv) are finite. */
static bool light_finite(const scene_light *l, v3 nv)
{
	bool ok = isfinite(v3_len(nv));
	for (size_t i = 0; ok && i < l->nverts; i++)
		ok = v3_finite(l->verts[i]);
	return ok;
}

/* Builds a light, transformed by c->m. */
static void build_light(sdl_state *P, const sdl_obj *o, const build_ctx *c)
{
	scene *s = P->scene;
	if (s->nlights >= SDL_MAX_LIGHTS) {
		diag_fatal(&P->diag, &o->at, PN_EXIT_RESOURCE, "the scene has more than %d lights (the limit)", SDL_MAX_LIGHTS);
		return;
	}
	scene_light *l = scene_add_light(s);
	if (!l) {
		sdl_out_of_memory(P, &o->at);
		return;
	}
	*l = *o->light;
	l->verts = NULL;
	l->loc = scene_loc_of(P, &o->at);
	l->centre = xf_point(&c->m, l->centre);
	l->axis1 = xf_dir(&c->m, l->axis1);
	l->axis2 = xf_dir(&c->m, l->axis2);
	if (!v3_finite(l->centre)) {
		ERR(P, &o->at, "the transforms take this %s beyond the range of numbers", o->name);
		return;
	}
	if (l->kind == SCENE_LIGHT_POINT) {
		grow_bounds(&P->build, l->centre);
		return;
	}
	bool ok = l->kind == SCENE_LIGHT_AREA ? area_light_verts(l) : (l->verts = malloc(o->light->nverts * sizeof *l->verts)) != NULL;
	if (!ok) {
		s->nlights--;
		sdl_out_of_memory(P, &o->at);
		return;
	}
	if (l->kind == SCENE_LIGHT_POLYGON) {
		bool flip = xf_det(&c->m) < 0;
		for (size_t i = 0; i < l->nverts; i++)
			l->verts[flip ? l->nverts - 1 - i : i] = xf_point(&c->m, o->light->verts[i]);
	}
	v3 nv = newell_of(l->verts, l->nverts);
	if (!light_finite(l, nv)) {
		ERR(P, &o->at, "the %s is too large: its area is beyond the range of numbers", o->name);
		return;
	}
	l->normal = v3_norm(nv);
	if (l->kind == SCENE_LIGHT_POLYGON)
		l->centre = polygon_centroid(l->verts, l->nverts, nv);
	for (size_t i = 0; i < l->nverts; i++)
		grow_bounds(&P->build, l->verts[i]);
	if (!(v3_len(nv) > 0) || light_make_parts(l) != 0)
		ERR(P, &o->at, "the %s is not a simple polygon (its edges cross, or it has no area)", o->name);
}

/* Builds object o and everything in it, in context c. */
static void build_obj(sdl_state *P, const sdl_obj *o, const build_ctx *c)
{
	if (P->diag.stop)
		return;
	build_ctx k = *c;
	if (o->has_xf)
		k.m = xf_then(&o->m, &c->m);
	sdl_tex own = val_texture_merge(o->tex, c->override);
	k.override = val_texture_none();
	k.no_shadow = c->no_shadow || o->no_shadow;
	int no_image = c->image_over ? c->image_over : o->no_image;
	k.image_over = 0;
	if (o->tess)
		k.tess = o->tess;
	if (o->kind == OBJ_REF) {
		k.override = own;
		k.image_over = no_image; /* as POV-Ray sets it on its copy of the object */
		build_obj(P, o->ref, &k);
		return;
	}
	k.no_image = c->no_image || no_image > 0;
	if (own.given)
		k.inherited = own;
	if (o->kind == OBJ_UNION)
		for (size_t i = 0; i < o->nkids; i++)
			build_obj(P, o->kids[i], &k);
	else if (o->kind == OBJ_LIGHT)
		build_light(P, o, &k);
	else
		build_leaf(P, o, &k);
}

/* True when o is a light (or a reference to one): it makes no scene object. */
static bool is_light(const sdl_obj *o)
{
	while (o->kind == OBJ_REF)
		o = o->ref;
	return o->kind == OBJ_LIGHT;
}

/* Builds a top-level object with its scene_object record. */
static void build_top(sdl_state *P, const sdl_obj *o)
{
	scene *s = P->scene;
	build_ctx c = { .m = xf_identity(), .tess = P->build.tess ? P->build.tess : TESS_DEFAULT_RES };
	if (is_light(o)) {
		build_obj(P, o, &c);
		return;
	}
	scene_object *rec = scene_add_object(s);
	if (!rec) {
		sdl_out_of_memory(P, &o->at);
		return;
	}
	size_t idx = s->nobjects - 1;
	rec->loc = scene_loc_of(P, &o->at);
	rec->kind = o->name;
	rec->first_tri = (uint32_t)s->ntris;
	c.object = (uint32_t)idx;
	build_obj(P, o, &c);
	s->objects[idx].ntris = (uint32_t)(s->ntris - s->objects[idx].first_tri);
}

/* A unit vector perpendicular to n, and the third of a basis (u, w, n). */
static void plane_basis(v3 n, v3 *u, v3 *w)
{
	v3 a = fabs(n.x) < 0.9 ? v3_make(1, 0, 0) : v3_make(0, 1, 0);
	*u = v3_norm(v3_cross(a, n));
	*w = v3_cross(n, *u);
}

/* Sets the corners of the planes: squares of SDL_PLANE_FACTOR times the
 * diagonal of the rest of the scene, centred on its centre's projection. */
static void finish_planes(sdl_state *P)
{
	build_state *b = &P->build;
	scene *s = P->scene;
	if (s->has_camera)
		grow_bounds(b, xf_point(&s->camera.transform, s->camera.location));
	v3 lo = b->has_bounds ? b->lo : v3_make(0, 0, 0), hi = b->has_bounds ? b->hi : v3_make(0, 0, 0);
	v3 centre = v3_scale(v3_add(lo, hi), 0.5);
	double diagonal = v3_len(v3_sub(hi, lo));
	double half = 0.5 * SDL_PLANE_FACTOR * (diagonal > 0 ? diagonal : 1);
	for (size_t i = 0; i < b->nplanes; i++) {
		build_plane *pl = &b->planes[i];
		v3 q = v3_madd(centre, pl->normal, -v3_dot(pl->normal, v3_sub(centre, pl->point)));
		v3 u, w;
		plane_basis(pl->normal, &u, &w);
		static const double corner[4][2] = { { -1, -1 }, { 1, -1 }, { 1, 1 }, { -1, 1 } };
		for (int k = 0; k < 4; k++)
			s->pos[pl->first_pos + k] = v3_add(q, v3_add(v3_scale(u, half * corner[k][0]),
								 v3_scale(w, half * corner[k][1])));
	}
}

/* Builds a top-level object into the scene at once (and drops it): a scene
 * never holds more than its triangles, however many objects it makes. */
void build_add_object(sdl_state *P, sdl_obj *o)
{
	if (o && !P->diag.stop && P->diag.nerrors == 0)
		build_top(P, o);
	obj_release(o);
}

/* Finishes the scene after the parse: the planes' corners, the count of
 * zero-area triangles. */
void build_scene(sdl_state *P)
{
	build_state *b = &P->build;
	finish_planes(P);
	P->scene->degenerate_tris = b->degenerate;
	if (b->degenerate)
		diag_warning(&P->diag, NULL, "%zu triangle%s of zero area skipped", b->degenerate,
			     b->degenerate == 1 ? "" : "s");
}

/* A camera with POV-Ray's defaults. */
scene_camera *build_camera_new(sdl_state *P)
{
	scene_camera *c = calloc(1, sizeof *c);
	if (!c) {
		sdl_out_of_memory(P, NULL);
		return NULL;
	}
	c->direction = v3_make(0, 0, 1);
	c->up = v3_make(0, 1, 0);
	c->right = v3_make(1.33, 0, 0);
	c->sky = v3_make(0, 1, 0);
	c->transform = xf_identity();
	return c;
}

/* The camera's angle item; a camera with a bad one is dropped (NULL). */
static scene_camera *camera_angle(sdl_state *P, scene_camera *c, const sdl_value *v, const diag_loc *at)
{
	double a;
	if (!val_to_float(P, v, at, "angle", &a))
		return build_camera_drop(P, c);
	if (!(a > 0 && a < 180)) {
		ERR(P, at, "the camera angle must be between 0 and 180 degrees, got %g", a);
		return build_camera_drop(P, c);
	}
	if (c) {
		c->angle = a;
		c->given |= SCENE_CAM_ANGLE;
	}
	return c;
}

/* One camera item (location, look_at, up, right, sky, angle, direction). A
 * camera with a bad item is dropped (NULL), its later items still checked,
 * so that no message follows from the first. */
scene_camera *build_camera_set(sdl_state *P, scene_camera *c, unsigned item, const sdl_value *v, const diag_loc *at)
{
	if (item == SCENE_CAM_ANGLE)
		return camera_angle(P, c, v, at);
	static const char *const names[] = { "location", "look_at", "up", "right", "sky", "angle", "direction" };
	int i = 0;
	while ((1u << i) != item)
		i++;
	v3 p;
	if (!val_to_v3(P, v, at, names[i], &p))
		return build_camera_drop(P, c);
	if (item != SCENE_CAM_LOCATION && item != SCENE_CAM_LOOK_AT && v3_maxabs(p) == 0) {
		ERR(P, at, "the camera's %s vector is zero", names[i]);
		return build_camera_drop(P, c);
	}
	if (!c)
		return NULL;
	v3 *dst[] = { &c->location, &c->look_at, &c->up, &c->right, &c->sky, NULL, &c->direction };
	*dst[i] = p;
	c->given |= item;
	return c;
}

/* Drops a camera after an error in it; NULL. */
scene_camera *build_camera_drop(sdl_state *P, scene_camera *c)
{
	(void)P;
	free(c);
	return NULL;
}

/* The camera's type keyword: perspective or orthographic (the last one counts). */
scene_camera *build_camera_type(sdl_state *P, scene_camera *c, bool orthographic)
{
	(void)P;
	if (c)
		c->orthographic = orthographic;
	return c;
}

/* A camera transform (translate, rotate, ...), applied after the camera's own placement. */
scene_camera *build_camera_transform(sdl_state *P, scene_camera *c, xf *t)
{
	(void)P;
	if (c && t)
		c->transform = xf_then(&c->transform, t);
	free(t);
	return c;
}

/* A declared camera named first in camera { }: a copy of it, which the items
 * after the name change. */
scene_camera *build_camera_named(sdl_state *P, scene_camera *c, sym *s, const diag_loc *at)
{
	sdl_value v = val_named(P, s, at);
	if (!c || v.type == VAL_ERROR)
		return build_camera_drop(P, c);
	if (v.type != VAL_CAMERA) {
		char buf[48];
		ERR(P, at, "expected a declared camera, got %s", val_type_name(&v, buf, sizeof buf));
		return build_camera_drop(P, c);
	}
	*c = *sym_lookup(&P->syms, s)->cam;
	return c;
}

/* The camera of the scene (the last one given, as in POV-Ray). */
void build_camera(sdl_state *P, scene_camera *c, const diag_loc *at)
{
	if (!c)
		return;
	cam ready;
	char why[160];
	if (cam_init(&ready, c, 1, 1, why, sizeof why) < 0) {
		ERR(P, at, "%s", why); /* the image size does not make a camera degenerate */
		free(c);
		return;
	}
	if (cam_sky_along_view(c))
		diag_warning(&P->diag, at, "the camera's sky is along the view from location to look_at; the right "
			     "vector <%g, %g, %g> is used instead (as POV-Ray does)", c->right.x, c->right.y, c->right.z);
	if (P->build.camera_seen)
		diag_warning(&P->diag, at, "a second camera replaces the first one");
	P->build.camera_seen = true;
	c->loc = scene_loc_of(P, at);
	P->scene->camera = *c;
	P->scene->has_camera = true;
	free(c);
}

/* background { colour }. */
void build_background(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	if (val_opaque(P, v, at, "the background"))
		val_to_rgb(P, v, at, "the background", P->scene->background);
}

/* global_settings { assumed_gamma G }: 1, the only gamma of penumbra's linear colours. */
void build_assumed_gamma(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	double g;
	if (!val_to_float(P, v, at, "assumed_gamma", &g))
		return;
	if (!(g > 0)) {
		ERR(P, at, "assumed_gamma must be > 0, got %g", g);
		return;
	}
	if (g != 1) {
		ERR(P, at, "assumed_gamma %g is not supported: penumbra's colours are linear, as with assumed_gamma 1 "
		    "(POV-Ray 3.7 takes this scene's colours as gamma %g values)", g, g);
		return;
	}
	P->scene->assumed_gamma = g;
}

/* global_settings { ambient_light C }. */
void build_ambient_light(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	val_to_rgb(P, v, at, "ambient_light", P->scene->ambient_light);
}

/* global_settings { tessellation N }: the resolution of curved objects. */
void build_tessellation(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	long n;
	if (val_to_int(P, v, at, "tessellation", TESS_MIN_RES, TESS_MAX_RES, &n)) {
		P->build.tess = (int)n;
		P->build.tess_at = *at;
	}
}
