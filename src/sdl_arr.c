/* sdl_arr.c: arrays of the scene language. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sdl_arr.h"
#include "sdl_obj.h"
#include "sdl_state.h"
#include "sdl_sym.h"
#include "status.h"

#define ERR(P, at, ...) diag_error(&(P)->diag, (at), PN_EXIT_SCENE, __VA_ARGS__)

/* One more size or index. */
arr_subs *arr_subs_add(sdl_state *P, arr_subs *subs, const sdl_value *v, const diag_loc *at)
{
	if (!subs && !(subs = calloc(1, sizeof *subs))) {
		sdl_out_of_memory(P, at);
		return NULL;
	}
	if (subs->n == ARR_MAX_DIMS) {
		if (!subs->failed)
			ERR(P, at, "an array has at most %d dimensions", ARR_MAX_DIMS);
		subs->failed = true;
		return subs;
	}
	double x = 0;
	if (!val_to_float(P, v, at, "an array size or index", &x))
		subs->failed = true;
	subs->v[subs->n] = x;
	subs->at[subs->n++] = *at;
	return subs;
}

/* Frees sizes or indices. */
void arr_subs_free(arr_subs *subs)
{
	free(subs);
}

/* Frees what an element holds, leaving it unset. */
static void elem_clear(arr_elem *e)
{
	if (e->val.type == VAL_OBJECT)
		obj_release(e->h.obj);
	else if (e->val.type == VAL_TRANSFORM)
		free(e->h.xfm);
	else if (e->val.type == VAL_CAMERA)
		free(e->h.cam);
	*e = (arr_elem){ 0 };
}

/* A copy of element e in *out, with its own object reference, transform or
 * camera; false when out of memory. */
static bool elem_copy(const arr_elem *e, arr_elem *out)
{
	*out = *e;
	if (e->val.type == VAL_OBJECT) {
		out->h.obj = obj_retain(e->h.obj);
	} else if (e->val.type == VAL_TRANSFORM) {
		if (!(out->h.xfm = malloc(sizeof *out->h.xfm)))
			return false;
		*out->h.xfm = *e->h.xfm;
	} else if (e->val.type == VAL_CAMERA) {
		if (!(out->h.cam = malloc(sizeof *out->h.cam)))
			return false;
		*out->h.cam = *e->h.cam;
	}
	return true;
}

/* The value of binding b as an element (taking its parts); false after
 * reporting an array or a macro, which elements cannot be. */
static bool elem_from_binding(sdl_state *P, arr_elem *e, sym_binding *b, const diag_loc *at)
{
	*e = (arr_elem){ .val = b->val, .set = true };
	if (b->arr || b->mac) {
		ERR(P, at, "an element of an array cannot be %s", b->arr ? "an array" : "a macro");
		sym_binding_clear(b);
		e->val = val_error();
		return false;
	}
	if (b->obj)
		e->h.obj = b->obj;
	else if (b->xfm)
		e->h.xfm = b->xfm;
	else if (b->cam)
		e->h.cam = b->cam;
	b->obj = NULL;
	b->xfm = NULL;
	b->cam = NULL;
	return true;
}

/* A new array of count elements and the given sizes; NULL after reporting
 * the limit of elements held at once, or when out of memory. */
static sdl_array *alloc_array(sdl_state *P, int ndims, const size_t *dims, size_t count, const diag_loc *at)
{
	if (count > SDL_MAX_ARRAY_ELEMENTS - P->live_elements) {
		diag_fatal(&P->diag, at, PN_EXIT_RESOURCE, "arrays of more than %d elements held at once (the limit)",
			   SDL_MAX_ARRAY_ELEMENTS);
		return NULL;
	}
	sdl_array *a = calloc(1, sizeof *a + count * sizeof *a->elems);
	if (!a) {
		sdl_out_of_memory(P, at);
		return NULL;
	}
	a->refs = 1;
	a->ndims = ndims;
	memcpy(a->dims, dims, (size_t)ndims * sizeof *dims);
	a->count = count;
	a->live = &P->live_elements;
	*a->live += count;
	return a;
}

/* array[N]...: a new array of unset elements. */
sdl_array *arr_new(sdl_state *P, arr_subs *sizes, const diag_loc *at)
{
	sdl_array *a = NULL;
	size_t dims[ARR_MAX_DIMS], count = 1;
	bool ok = sizes && !sizes->failed;
	for (int i = 0; ok && i < sizes->n; i++) {
		double x = trunc(sizes->v[i]);
		if (x < 1) {
			ERR(P, &sizes->at[i], "the size of an array is at least 1, not %g", sizes->v[i]);
			ok = false;
		} else if (x > SDL_MAX_ARRAY_ELEMENTS || x * (double)count > SDL_MAX_ARRAY_ELEMENTS) {
			diag_fatal(&P->diag, &sizes->at[i], PN_EXIT_RESOURCE, "an array of more than %d elements (the limit)",
				   SDL_MAX_ARRAY_ELEMENTS);
			ok = false;
		} else {
			dims[i] = (size_t)x;
			count *= dims[i];
		}
	}
	if (ok)
		a = alloc_array(P, sizes->n, dims, count, at);
	arr_subs_free(sizes);
	return a;
}

/* Takes one more reference to a. */
sdl_array *arr_retain(sdl_array *a)
{
	if (a)
		a->refs++;
	return a;
}

/* Drops one reference; the last frees the elements. */
void arr_release(sdl_array *a)
{
	if (!a || --a->refs > 0)
		return;
	for (size_t i = 0; a->nset > 0 && i < a->count; i++)
		if (a->elems[i].set) {
			elem_clear(&a->elems[i]);
			a->nset--;
		}
	*a->live -= a->count;
	free(a);
}

/* A copy of a with its own elements. */
sdl_array *arr_copy(sdl_state *P, const sdl_array *a, const diag_loc *at)
{
	sdl_array *c = alloc_array(P, a->ndims, a->dims, a->count, at);
	for (size_t i = 0, n = 0; c && n < a->nset; i++) {
		if (!a->elems[i].set)
			continue;
		if (!elem_copy(&a->elems[i], &c->elems[i])) {
			c->elems[i] = (arr_elem){ 0 };
			arr_release(c);
			sdl_out_of_memory(P, at);
			return NULL;
		}
		c->nset = ++n;
	}
	return c;
}

/* A list of one item; NULL when out of memory. */
static arr_list *one_item(sdl_state *P, const diag_loc *at)
{
	arr_list *l = calloc(1, sizeof *l);
	arr_item *it = calloc(1, sizeof *it);
	if (!l || !it) {
		free(l);
		free(it);
		sdl_out_of_memory(P, at);
		return NULL;
	}
	it->at = *at;
	l->items = it;
	l->n = l->cap = 1;
	return l;
}

/* An initialiser item that is a value. */
arr_list *arr_item_value(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	sym_binding b;
	if (!sym_arg_value(P, &b, v, at))
		return NULL;
	arr_list *l = one_item(P, at);
	if (!l) {
		sym_binding_clear(&b);
		return NULL;
	}
	elem_from_binding(P, &l->items[0].e, &b, at);
	return l;
}

/* An initialiser item that is an object (taken). */
arr_list *arr_item_object(sdl_state *P, sdl_obj *o, const diag_loc *at)
{
	arr_list *l = one_item(P, at);
	if (!l) {
		obj_release(o);
		return NULL;
	}
	l->items[0].e = (arr_elem){ .val = { .type = o ? VAL_OBJECT : VAL_ERROR }, .set = true };
	l->items[0].e.h.obj = o;
	return l;
}

/* An initialiser item that is a pigment, finish or texture. */
arr_list *arr_item_texture(sdl_state *P, const sdl_tex *t, int kind, const diag_loc *at)
{
	arr_list *l = one_item(P, at);
	if (l) {
		l->items[0].e = (arr_elem){ .val = { .type = (unsigned char)kind }, .set = true };
		l->items[0].e.val.u.tex = *t;
	}
	return l;
}

/* An initialiser item that is a list in braces (taken). */
arr_list *arr_item_list(sdl_state *P, arr_list *sub, const diag_loc *at)
{
	arr_list *l = one_item(P, at);
	if (l)
		l->items[0].sub = sub;
	else
		arr_list_free(sub);
	return l;
}

/* Appends the items of b to a (b is freed); NULL when either is. */
arr_list *arr_list_join(sdl_state *P, arr_list *a, arr_list *b)
{
	if (!a || !b) {
		arr_list_free(a);
		arr_list_free(b);
		return NULL;
	}
	if (a->n + b->n > a->cap) {
		size_t cap = a->cap * 2 >= a->n + b->n ? a->cap * 2 : a->n + b->n;
		arr_item *items = cap <= SDL_MAX_ARRAY_ELEMENTS ? realloc(a->items, cap * sizeof *items) : NULL;
		if (!items) {
			arr_list_free(a);
			arr_list_free(b);
			if (cap > SDL_MAX_ARRAY_ELEMENTS)
				diag_fatal(&P->diag, NULL, PN_EXIT_RESOURCE, "an array initialiser of more than %d items "
					   "(the limit)", SDL_MAX_ARRAY_ELEMENTS);
			else
				sdl_out_of_memory(P, NULL);
			return NULL;
		}
		a->items = items;
		a->cap = cap;
	}
	memcpy(a->items + a->n, b->items, b->n * sizeof *b->items);
	a->n += b->n;
	free(b->items);
	free(b);
	return a;
}

/* Frees an initialiser and what its items hold. */
void arr_list_free(arr_list *l)
{
	if (!l)
		return;
	for (size_t i = 0; i < l->n; i++) {
		elem_clear(&l->items[i].e);
		arr_list_free(l->items[i].sub);
	}
	free(l->items);
	free(l);
}

/* Moves the items of l (a list for dimension d, written at at) into the
 * elements of a from base on; false after reporting a shape that is not a's. */
static bool fill(sdl_state *P, sdl_array *a, arr_list *l, int d, size_t base, const diag_loc *at)
{
	if (l->n != a->dims[d]) {
		if (a->ndims == 1)
			ERR(P, at, "expected %zu element%s in the array's initialiser, got %zu", a->dims[d],
			    a->dims[d] == 1 ? "" : "s", l->n);
		else
			ERR(P, at, "expected %zu element%s for dimension %d of the array, got %zu", a->dims[d],
			    a->dims[d] == 1 ? "" : "s", d + 1, l->n);
		return false;
	}
	size_t stride = 1;
	for (int i = d + 1; i < a->ndims; i++)
		stride *= a->dims[i];
	bool last = d == a->ndims - 1;
	for (size_t i = 0; i < l->n; i++) {
		arr_item *it = &l->items[i];
		if (last != !it->sub) {
			ERR(P, &it->at, last ? "expected an element of the array, got a list in braces"
			    : "expected the elements of dimension %d of the array in braces", d + 2);
			return false;
		}
		if (it->sub && !fill(P, a, it->sub, d + 1, base + i * stride, &it->at))
			return false;
		if (!it->sub) {
			a->elems[base + i] = it->e;
			it->e = (arr_elem){ 0 };
			a->nset++;
		}
	}
	return true;
}

/* array[N]... { ... }: a with the elements of the initialiser. */
sdl_array *arr_init(sdl_state *P, sdl_array *a, arr_list *l, const diag_loc *at)
{
	if (a && l && !fill(P, a, l, 0, 0, at)) {
		arr_release(a);
		a = NULL;
	}
	arr_list_free(l);
	return a;
}

/* The array bound to s, or NULL after reporting that s is not one. */
static sdl_array *array_of(sdl_state *P, sym *s, const diag_loc *at)
{
	const sym_binding *b = sym_lookup(&P->syms, s);
	if (!b) {
		val_named(P, s, at);
		return NULL;
	}
	if (b->val.type == VAL_ERROR)
		return NULL;
	if (!b->arr) {
		char buf[48];
		ERR(P, at, "'%s' is %s, not an array", s->name, val_type_name(&b->val, buf, sizeof buf));
		return NULL;
	}
	return b->arr;
}

/* The element subs of the array bound to s, or NULL after an error. */
static arr_elem *element(sdl_state *P, sym *s, const arr_subs *subs, const diag_loc *at)
{
	sdl_array *a = subs && !subs->failed ? array_of(P, s, at) : NULL;
	if (!a)
		return NULL;
	if (subs->n != a->ndims) {
		ERR(P, &subs->at[0], "'%s' has %d dimension%s, indexed with %d", s->name, a->ndims, a->ndims == 1 ? "" : "s",
		    subs->n);
		return NULL;
	}
	size_t k = 0;
	for (int i = 0; i < a->ndims; i++) {
		double x = trunc(subs->v[i]);
		if (!(x >= 0 && x < (double)a->dims[i])) {
			ERR(P, &subs->at[i], "index %g is out of the range of '%s'%s (0 to %zu)", subs->v[i], s->name,
			    a->ndims > 1 ? (i == 0 ? " in dimension 1" : i == 1 ? " in dimension 2" : " in a dimension")
			    : "", a->dims[i] - 1);
			return NULL;
		}
		k = k * a->dims[i] + (size_t)x;
	}
	return &a->elems[k];
}

/* The set element subs of s, or NULL after reporting an unset one. */
static const arr_elem *set_element(sdl_state *P, sym *s, const arr_subs *subs, const diag_loc *at)
{
	const arr_elem *e = element(P, s, subs, at);
	if (e && !e->set) {
		char name[96];
		int n = snprintf(name, sizeof name, "%s", s->name);
		for (int i = 0; i < subs->n && n > 0 && (size_t)n < sizeof name; i++)
			n += snprintf(name + n, sizeof name - (size_t)n, "[%g]", trunc(subs->v[i]));
		ERR(P, at, "the element %s is used before it is given a value", name);
		return NULL;
	}
	return e;
}

/* A[i]...: the value of an element. */
sdl_value arr_get(sdl_state *P, sym *s, arr_subs *subs, const diag_loc *at)
{
	sdl_value r = val_error();
	const arr_elem *e = set_element(P, s, subs, at);
	if (e && (e->val.type == VAL_OBJECT || e->val.type == VAL_TRANSFORM || e->val.type == VAL_CAMERA)) {
		sym_binding b = { .val = e->val };
		b.obj = e->val.type == VAL_OBJECT ? e->h.obj : NULL;
		b.xfm = e->val.type == VAL_TRANSFORM ? e->h.xfm : NULL;
		b.cam = e->val.type == VAL_CAMERA ? e->h.cam : NULL;
		sym *t = sym_temp(P, s, &b, P->lex.nframes, at);
		if (t) {
			r = e->val;
			r.u.sym = t;
		}
	} else if (e) {
		r = e->val;
	}
	arr_subs_free(subs);
	return r;
}

/* object { A[i] }: the element as an object. */
sdl_obj *arr_object(sdl_state *P, sym *s, arr_subs *subs, const diag_loc *at, const diag_loc *kw)
{
	const arr_elem *e = set_element(P, s, subs, at);
	sdl_obj *o = NULL;
	if (e && e->val.type == VAL_OBJECT) {
		o = obj_ref_to(P, e->h.obj, kw);
	} else if (e && e->val.type != VAL_ERROR) {
		char buf[48];
		ERR(P, at, "an element of '%s' is %s, not an object", s->name, val_type_name(&e->val, buf, sizeof buf));
	}
	arr_subs_free(subs);
	return o;
}

/* texture { A[i] } and finish { A[i] }. */
sdl_tex arr_texture(sdl_state *P, sym *s, arr_subs *subs, const diag_loc *at, int kind)
{
	sdl_value v = arr_get(P, s, subs, at);
	return val_texture_of(P, &v, at, kind);
}

/* #declare A[i]... = value. */
void arr_set(sdl_state *P, sym *s, arr_subs *subs, sym_binding *b, const diag_loc *at)
{
	arr_elem *e = element(P, s, subs, at);
	arr_elem v;
	if (e && elem_from_binding(P, &v, b, at)) {
		sdl_array *a = sym_lookup(&P->syms, s)->arr;
		if (e->set)
			elem_clear(e);
		else
			a->nset++;
		*e = v;
		sym_changed(P);
	}
	sym_binding_clear(b);
	arr_subs_free(subs);
}

/* #declare A[i] = value. */
void arr_set_value(sdl_state *P, sym *s, arr_subs *subs, const sdl_value *v, const diag_loc *at)
{
	sym_binding b;
	if (sym_arg_value(P, &b, v, at))
		arr_set(P, s, subs, &b, at);
	else
		arr_subs_free(subs);
}

/* #declare A[i] = object. */
void arr_set_object(sdl_state *P, sym *s, arr_subs *subs, sdl_obj *o, const diag_loc *at)
{
	sym_binding b = { .val = { .type = o ? VAL_OBJECT : VAL_ERROR }, .obj = o };
	arr_set(P, s, subs, &b, at);
}

/* #declare A[i] = pigment / finish / texture. */
void arr_set_texture(sdl_state *P, sym *s, arr_subs *subs, const sdl_tex *t, int kind, const diag_loc *at)
{
	sym_binding b = { .val = { .type = (unsigned char)kind } };
	b.val.u.tex = *t;
	arr_set(P, s, subs, &b, at);
}

/* #ifdef (A[i]): whether the element is set. */
bool arr_is_set(sdl_state *P, sym *s, arr_subs *subs, const diag_loc *at, bool *out)
{
	const arr_elem *e = element(P, s, subs, at);
	if (e)
		*out = e->set;
	arr_subs_free(subs);
	return e != NULL;
}

/* dimensions(A). */
sdl_value arr_dimensions(sdl_state *P, sym *s, const diag_loc *at)
{
	const sdl_array *a = array_of(P, s, at);
	return a ? val_num(a->ndims) : val_error();
}

/* dimension_size(A, k): the size of dimension k, from 1. */
sdl_value arr_dimension_size(sdl_state *P, sym *s, const diag_loc *at, const sdl_value *k, const diag_loc *k_at)
{
	const sdl_array *a = array_of(P, s, at);
	long d;
	if (!a || !val_to_int(P, k, k_at, "the dimension of dimension_size", 1, a->ndims, &d))
		return val_error();
	return val_num((double)a->dims[d - 1]);
}
