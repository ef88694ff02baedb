/* sdl_sym.h: identifiers of the scene language and their values, with
 * POV-Ray's scopes: #declare binds globally, #local in the current include
 * file (the main file's scope is the global one) [sym_]. */
#ifndef PENUMBRA_SDL_SYM_H
#define PENUMBRA_SDL_SYM_H

#include <stdbool.h>
#include <stddef.h>

#include "diag.h"
#include "sdl_val.h"

struct sdl_state;
struct sdl_obj;
struct sdl_array;
struct sym;

/* A #macro: where its body is, and its parameters. */
typedef struct sym_macro {
	diag_file *file;        /* the text holding the body */
	const diag_src *src;    /* the inclusion it was defined in, for locations */
	const char *body;       /* the first byte after the parameters' ')' */
	int line, col;          /* of that byte */
	int end_line, end_col;  /* of the byte after its '#end' */
	diag_loc at;            /* the name in the #macro directive */
	unsigned nparams;
	struct sym *params[];
} sym_macro;

/* One value bound to an identifier in one scope. */
typedef struct sym_binding {
	int level;              /* scope: 0 is global */
	unsigned long stamp;    /* when it was made: later bindings have larger stamps */
	sdl_value val;          /* the value (for objects and transforms: its kind) */
	struct sdl_obj *obj;    /* a declared object (one reference) */
	xf *xfm;                /* a declared transform */
	struct scene_camera *cam; /* a declared camera */
	sym_macro *mac;         /* a macro */
	struct sdl_array *arr;  /* an array (one reference) */
	bool param;             /* a macro's parameter */
	struct sym *ref;        /* a parameter given an identifier: that identifier, */
	int ref_level;          /* in the scope it was bound in when the macro was called */
} sym_binding;

/* An identifier, interned: the same name always gives the same sym. */
typedef struct sym {
	struct sym *next;       /* next in its hash bucket */
	int kw_token;           /* the word is a keyword: its token (0 for identifiers) */
	int kw_arg;
	const char *kw_name;
	sym_binding *b;         /* bindings, innermost scope last */
	unsigned nb, capb;
	unsigned len;
	int temp_depth;         /* an unnamed copy (a temporary): the parser depth it was made at */
	char name[];
} sym;

/* True when the identifier read was bound to something (or is a copy of a binding). */
static inline bool sym_ident_bound(const sdl_ident *id)
{
	return id->val.type != VAL_ERROR || id->ref || (id->sym && id->sym->nb > 0);
}

/* A binding made in a local scope, to undo when the scope ends. */
typedef struct sym_undo {
	sym *s;
	int level;
} sym_undo;

/* All identifiers of a parse. */
typedef struct sym_table {
	sym **buckets;
	size_t nbuckets, count;
	int level;              /* the innermost scope */
	sym_undo *log;
	size_t nlog, caplog;
	unsigned long stamps;      /* bindings made so far (the last stamp given) */
	unsigned long drops;       /* bindings dropped so far (#undef, the end of a scope) */
	unsigned long read_stamp;  /* the largest stamp looked up since it was last zeroed */
	sym *temps;                /* temporaries, the deepest and newest first */
	size_t ntemps;
} sym_table;

/* Sets up an empty table. */
void sym_init(sym_table *t);
/* Frees every identifier and value. */
void sym_free(sym_table *t);
/* The identifier called name[0 .. len), created when new; NULL when out of memory. */
sym *sym_intern(sym_table *t, const char *name, size_t len);
/* The identifier called name[0 .. len) when it exists, else NULL. */
sym *sym_find(const sym_table *t, const char *name, size_t len);
/* The visible binding of s, or NULL when s is not declared; notes its stamp
 * in t->read_stamp (so a #while knows whether its condition reads anything). */
const sym_binding *sym_lookup(sym_table *t, const sym *s);
/* Opens and closes a local scope (an include file). */
void sym_push_scope(sym_table *t);
void sym_pop_scope(sym_table *t);
/* Binds a float to s in the current scope (loop variables). */
void sym_set_float(struct sdl_state *P, sym *s, double x);
/* A temporary identifier named like s holding a copy of binding b (made
 * at parser depth depth), which stays valid after b is dropped (the end of
 * a scope) until sym_temps_release; NULL after an error. */
sym *sym_temp(struct sdl_state *P, const sym *s, const sym_binding *b, int depth, const diag_loc *at);
/* Frees the temporaries made at depth or deeper, but keep. */
void sym_temps_release(sym_table *t, int depth, const sym *keep);
/* The binding of a macro argument (a copy of its value, with the objects and
 * transforms it names) into *out; false after an error. */
bool sym_arg_value(struct sdl_state *P, sym_binding *out, const sdl_value *v, const diag_loc *at);
/* Binds a macro's parameter s in the current scope (taking b's parts). */
void sym_bind_param(struct sdl_state *P, sym *s, sym_binding *b);
/* Frees what a binding holds. */
void sym_binding_clear(sym_binding *b);
/* #macro: binds m (taken) to s in the global scope. */
void sym_define_macro(struct sdl_state *P, sym *s, sym_macro *m);
/* The declared identifiers, for suggestions: up to max names into out. */
size_t sym_names(const sym_table *t, const char **out, size_t max);
/* The names bound to macros (at most max of them) into out; their count. */
size_t sym_macro_names(const sym_table *t, const char **out, size_t max);

/* #declare / #local of a value, an object, a texture (kind VAL_PIGMENT,
 * VAL_FINISH, VAL_TEXTURE) or a transform; the directive says which scope. */
void sym_declare_value(struct sdl_state *P, sym *s, const diag_loc *at, const sdl_value *v, const diag_loc *vat);
void sym_declare_object(struct sdl_state *P, sym *s, const diag_loc *at, struct sdl_obj *o);
void sym_declare_texture(struct sdl_state *P, sym *s, const diag_loc *at, const sdl_tex *t, int kind);
void sym_declare_transform(struct sdl_state *P, sym *s, const diag_loc *at, xf *t);
/* #declare Name = camera { ... } (taking c, NULL after an error). */
void sym_declare_camera(struct sdl_state *P, sym *s, const diag_loc *at, struct scene_camera *c);
/* #declare Name = array[N]... (taking a, NULL after an error). */
void sym_declare_array(struct sdl_state *P, sym *s, const diag_loc *at, struct sdl_array *a);
/* Counts a change of a value that no binding shows (an element of an array),
 * for the loops that check that an iteration changed something. */
void sym_changed(struct sdl_state *P);
/* #undef. */
void sym_undef(struct sdl_state *P, sym *s, const diag_loc *at);

#endif
