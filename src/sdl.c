/* sdl.c: loading a scene: sets up one parse, runs it, builds the scene. */
#include <stdlib.h>
#include <string.h>

#include "sdl.h"
#include "sdl_state.h"
#include "status.h"

/* Size of a block of the string store. */
#define SDL_CHUNK (64u << 10)

/* A copy of s[0 .. n) in the string store. */
char *sdl_strdup(sdl_state *P, const char *s, size_t n, const diag_loc *at)
{
	if (n >= SDL_MAX_STRING_BYTES - P->string_bytes) {
		diag_fatal(&P->diag, at, PN_EXIT_RESOURCE, "the scene makes more than %u MiB of strings (the limit)",
			   SDL_MAX_STRING_BYTES >> 20);
		return NULL;
	}
	sdl_chunk *c = P->strings;
	if (!c || c->size - c->used < n + 1) {
		size_t size = n + 1 > SDL_CHUNK ? n + 1 : SDL_CHUNK;
		c = malloc(sizeof *c + size);
		if (!c) {
			sdl_out_of_memory(P, at);
			return NULL;
		}
		c->size = size;
		c->used = 0;
		c->next = P->strings;
		P->strings = c;
	}
	char *d = c->data + c->used;
	memcpy(d, s, n);
	d[n] = '\0';
	c->used += n + 1;
	P->string_bytes += n + 1;
	return d;
}

/* Reports that memory ran out (a fatal error). */
void sdl_out_of_memory(sdl_state *P, const diag_loc *at)
{
	diag_fatal(&P->diag, at, PN_EXIT_RESOURCE, "out of memory");
}

/* Sets up the scene model with its defaults. */
static void scene_defaults(scene *s)
{
	*s = (scene){ 0 };
	for (int i = 0; i < 3; i++)
		s->ambient_light[i] = 1;
	s->camera.direction = v3_make(0, 0, 1);
	s->camera.up = v3_make(0, 1, 0);
	s->camera.right = v3_make(1.33, 0, 0);
	s->camera.sky = v3_make(0, 1, 0);
	s->camera.transform = xf_identity();
}

/* A new parse state writing into out; NULL when out of memory. */
static sdl_state *state_new(const sdl_opts *o, scene *out)
{
	sdl_state *P = calloc(1, sizeof *P);
	if (!P)
		return NULL;
	diag_init(&P->diag, o ? o->diag : NULL, o && o->quiet, o && o->max_errors > 0 ? o->max_errors : SDL_MAX_ERRORS);
	P->scene = out;
	P->live_objects = &P->live_objects_count;
	scene_defaults(out);
	sym_init(&P->syms);
	build_init(&P->build);
	if (lex_init(P) != 0) {
		free(P);
		return NULL;
	}
	P->image_width = o && o->image_width > 0 ? o->image_width : 1280;
	P->image_height = o && o->image_height > 0 ? o->image_height : 720;
	P->version = SDL_LANGUAGE_VERSION;
	if (o) {
		P->lex.include_dirs = o->include_dirs;
		P->lex.ninclude = o->ninclude;
	}
	return P;
}

/* Parses and builds after the main text was opened (opened: it could be); frees P; the exit code. */
static int finish(sdl_state *P, bool opened)
{
	if (opened) {
		lex_parse_scene(P);
		if (!P->diag.stop && P->diag.nerrors == 0)
			build_scene(P);
	}
	int status = P->diag.status;
	if (status == PN_EXIT_OK && P->diag.nerrors > 0)
		status = PN_EXIT_SCENE;
	scene *out = P->scene;
	build_free(&P->build);
	sym_free(&P->syms);
	lex_free(P);
	for (sdl_chunk *c = P->strings, *next; c; c = next) {
		next = c->next;
		free(c);
	}
	free(P);
	if (status != PN_EXIT_OK)
		scene_free(out);
	return status;
}

/* Reports that the parse could not even start. */
static int no_memory(const sdl_opts *o, scene *out)
{
	fprintf(o && o->diag ? o->diag : stderr, "penumbra: error: out of memory\n");
	*out = (scene){ 0 };
	return PN_EXIT_RESOURCE;
}

/* Parses the scene file at path into *out. */
int sdl_load_file(const char *path, const sdl_opts *o, scene *out)
{
	sdl_state *P = state_new(o, out);
	if (!P)
		return no_memory(o, out);
	return finish(P, lex_open_file(P, path) == 0);
}

/* Parses scene text from a buffer into *out. */
int sdl_load_buffer(const char *name, const char *text, size_t len, const sdl_opts *o, scene *out)
{
	sdl_state *P = state_new(o, out);
	if (!P)
		return no_memory(o, out);
	return finish(P, lex_open_buffer(P, name, text, len) == 0);
}
