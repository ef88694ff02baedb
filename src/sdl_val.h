/* sdl_val.h: values of the scene language (floats, vectors, colours,
 * strings, textures, transforms) and the operations and functions on them,
 * each checked for domain errors and non-finite results [val_]. */
#ifndef PENUMBRA_SDL_VAL_H
#define PENUMBRA_SDL_VAL_H

#include <math.h>
#include <stdbool.h>

#include "diag.h"
#include "vec.h"

struct sdl_state;
struct sym;
struct obj_list;

/* pi, the value of the keyword. */
#define SDL_PI 3.14159265358979323846

/* Kinds of value. */
typedef enum val_type {
	VAL_ERROR,     /* the result of an error already reported: accepted silently */
	VAL_FLOAT,
	VAL_VECTOR,    /* 2 to 5 components */
	VAL_COLOUR,    /* red, green, blue (n = 3), then POV-Ray's filter and transmit in u.v[3], u.v[4] */
	VAL_STRING,
	VAL_OBJECT,    /* a declared object, by its identifier */
	VAL_PIGMENT,
	VAL_FINISH,
	VAL_TEXTURE,
	VAL_TRANSFORM, /* a declared transform, by its identifier */
	VAL_CAMERA,    /* a declared camera, by its identifier */
	VAL_MACRO,     /* a #macro (only ever bound to an identifier) */
	VAL_ARRAY      /* a declared array, by its identifier */
} val_type;

/* Which parts of a texture are given. */
enum val_tex_given { TEX_PIGMENT = 1u << 0, TEX_DIFFUSE = 1u << 1, TEX_AMBIENT = 1u << 2, TEX_EMISSION = 1u << 3 };
#define TEX_FINISH (TEX_DIFFUSE | TEX_AMBIENT | TEX_EMISSION)
#define TEX_ALL (TEX_PIGMENT | TEX_FINISH)

/* POV-Ray's default texture: pigment black, finish diffuse 0.6 ambient 0.1
 * (emission 0). */
#define TEX_DEFAULT_DIFFUSE 0.6f
#define TEX_DEFAULT_AMBIENT 0.1f

/* A texture or a part of one (a pigment, a finish): only the given parts count. */
typedef struct sdl_tex {
	unsigned given;   /* val_tex_given bits */
	float pigment[3];
	float diffuse, ambient;
	float emission[3];
} sdl_tex;

/* A value. Strings live in the parse's string store; declared objects and
 * transforms are named by their identifier (looked up when used). */
typedef struct sdl_value {
	unsigned char type; /* val_type */
	unsigned char n;    /* number of components of a vector */
	union {
		double v[5];
		const char *s;
		struct sym *sym;
		sdl_tex tex;
	} u;
} sdl_value;

/* An identifier as the token layer hands it to the parser: the identifier
 * itself (for declarations), and what it meant when it was read, as POV-Ray
 * reads it: a float, vector, colour, string or texture as val; an object,
 * transform, camera or array as ref, an unnamed identifier holding a copy
 * of the binding (sym when it is global); val is VAL_ERROR otherwise. */
typedef struct sdl_ident {
	struct sym *sym;
	struct sym *ref;
	sdl_value val;
} sdl_ident;

/* The identifier to look an object, transform, camera or array up in. */
static inline struct sym *val_ident_ref(const sdl_ident *id)
{
	return id->ref ? id->ref : id->sym;
}

/* Function identifiers carried by FUNC1 / FUNC2 / FUNCN tokens. */
enum val_func {
	FN_ABS, FN_SQRT, FN_SIN, FN_COS, FN_TAN, FN_ASIN, FN_ACOS, FN_ATAN, FN_FLOOR, FN_CEIL,
	FN_RADIANS, FN_DEGREES, FN_VLENGTH, FN_VNORMALIZE, FN_EXP, FN_LN, FN_LOG, FN_INT,
	FN_POW, FN_ATAN2, FN_MOD, FN_VDOT, FN_VCROSS,
	FN_SINH, FN_COSH, FN_TANH, FN_ASINH, FN_ACOSH, FN_ATANH, FN_STRLEN, FN_VAL, FN_ASC,
	FN_DIV, FN_VROTATE, FN_STRCMP,
	FN_BITWISE_AND, FN_BITWISE_OR, FN_BITWISE_XOR
};

/* Name of a value type, for messages ("a float", "a 2-component vector"). */
const char *val_type_name(const sdl_value *v, char *buf, size_t len);

/* A float value. */
static inline sdl_value val_num(double x)
{
	sdl_value v = { .type = VAL_FLOAT, .n = 1 };
	v.u.v[0] = x;
	return v;
}
/* The value of an expression whose error was reported. */
static inline sdl_value val_error(void)
{
	sdl_value v = { .type = VAL_ERROR };
	return v;
}
/* The value of a number literal (an error value for one reported too large). */
static inline sdl_value val_literal(double x)
{
	return isfinite(x) ? val_num(x) : val_error();
}
/* A 3-vector value. */
static inline sdl_value val_vec(double x, double y, double z)
{
	sdl_value v = { .type = VAL_VECTOR, .n = 3 };
	v.u.v[0] = x, v.u.v[1] = y, v.u.v[2] = z;
	return v;
}
/* A string value (s lives in the parse's string store). */
sdl_value val_string(const char *s);
/* The value of a declared identifier (an error when it is not declared). */
sdl_value val_named(struct sdl_state *P, struct sym *s, const diag_loc *at);
/* The value of an identifier token: what it meant when it was read. */
sdl_value val_ident(struct sdl_state *P, const sdl_ident *id, const diag_loc *at);
/* Reports a call of an unknown function. */
sdl_value val_unknown_call(struct sdl_state *P, struct sym *s, const diag_loc *at);

/* Operators: '+', '-', '*', '/', comparisons ('<', LE, '=', NE, GE, '>') and logic ('&', '|'). */
sdl_value val_binary(struct sdl_state *P, int op, const sdl_value *a, const sdl_value *b, const diag_loc *at);
/* Unary '-', '+', '!'. */
sdl_value val_unary(struct sdl_state *P, int op, const sdl_value *a, const diag_loc *at);
/* cond ? a : b. */
sdl_value val_choose(struct sdl_state *P, const sdl_value *cond, const diag_loc *at, const sdl_value *a, const sdl_value *b);
/* Calls a one- or two-argument function (b and b_at are NULL for one argument). */
sdl_value val_call(struct sdl_state *P, int fn, const sdl_value *a, const sdl_value *b, const diag_loc *at, const diag_loc *arg_at,
		   const diag_loc *b_at);
/* vaxis_rotate(v, axis, degrees): v turned about the axis, as rotate turns
 * it; at[i] is argument i's place. */
sdl_value val_axis_rotate(struct sdl_state *P, const sdl_value *v, const sdl_value *axis, const sdl_value *deg,
			  const diag_loc at[3]);
/* select(a, b, c [, d]): b when a < 0, else c (with d: c when a = 0, d when
 * a > 0); d may be NULL; at[i] is argument i's place. */
sdl_value val_select(struct sdl_state *P, const sdl_value *a, const sdl_value *b, const sdl_value *c,
		     const sdl_value *d, const diag_loc at[4]);
/* bitwise_and, bitwise_or or bitwise_xor (fn) of a and b, as ints; a NULL b gives a as an int. */
sdl_value val_bitwise(struct sdl_state *P, int fn, const sdl_value *a, const sdl_value *b, const diag_loc *at);
/* min or max of a and b. */
sdl_value val_minmax(struct sdl_state *P, bool max, const sdl_value *a, const sdl_value *b, const diag_loc *at);
/* Component i of a vector or colour (.x .y .z .red .green .blue). */
sdl_value val_component(struct sdl_state *P, const sdl_value *a, int i, const diag_loc *at);
/* A vector from its first two components, and one more component. */
sdl_value val_vector_start(struct sdl_state *P, const sdl_value *a, const diag_loc *at_a, const sdl_value *b, const diag_loc *at_b);
sdl_value val_vector_add(struct sdl_state *P, const sdl_value *v, const sdl_value *c, const diag_loc *at);
/* rgb X: a colour from a float (grey) or a 3-vector. */
sdl_value val_rgb(struct sdl_state *P, const sdl_value *a, const diag_loc *at);
/* color X: the same, also accepting a colour. */
sdl_value val_colour(struct sdl_state *P, const sdl_value *a, const diag_loc *at);
/* color red R green G blue B: sets component i of base (black when NULL). */
sdl_value val_colour_part(struct sdl_state *P, const sdl_value *base, int i, const sdl_value *a, const diag_loc *at);
/* concat(a, b): string concatenation (a NULL: the string b itself). */
sdl_value val_concat(struct sdl_state *P, const sdl_value *a, const sdl_value *b, const diag_loc *at);
/* str(F, L, P): F formatted in width L with P decimals. */
sdl_value val_str(struct sdl_state *P, const sdl_value *f, const sdl_value *l, const sdl_value *p, const diag_loc *at);

/* Conversions for the places that need one kind of value; on a wrong kind
 * they report "expected ..." at at and return false (silently for VAL_ERROR). */
bool val_to_float(struct sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, double *out);
bool val_to_int(struct sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, long lo, long hi, long *out);
/* The same for a count that POV-Ray reads with its fraction dropped (towards 0). */
bool val_to_int_trunc(struct sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, long lo, long hi,
		      long *out);
bool val_to_v3(struct sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, v3 *out);
bool val_to_rgb(struct sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, float out[3]);
/* True unless v is a colour with a filter or transmit, which is reported. */
bool val_opaque(struct sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what);
bool val_to_string(struct sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, const char **out);
/* True when v is a nonzero float (the truth of a condition). */
bool val_truth(struct sdl_state *P, const sdl_value *v, const diag_loc *at, bool *out);

/* Transforms (heap-allocated; NULL after an error). */
xf *val_translate(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
xf *val_rotate(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
xf *val_scale(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
xf *val_matrix(struct sdl_state *P, struct obj_list *nums, const diag_loc *at);
xf *val_transform_named(struct sdl_state *P, struct sym *s, const diag_loc *at);
xf *val_transform_new(struct sdl_state *P);
/* Appends b to a (first a, then b); frees b; a NULL b leaves a as it is. */
xf *val_transform_then(struct sdl_state *P, xf *a, xf *b);
xf *val_transform_invert(struct sdl_state *P, xf *a, const diag_loc *at);
/* The inverse of t; false when t is singular. */
bool val_xf_inverse(const xf *t, xf *out);
/* Transform for normals: the inverse transpose of t's linear part. */
xf val_xf_normal(const xf *t);

/* Textures. */
sdl_tex val_texture_none(void);
/* a with the parts given in b replacing its own. */
sdl_tex val_texture_merge(sdl_tex a, sdl_tex b);
/* t with the parts among parts (val_tex_given bits) it leaves out given POV-Ray's defaults. */
sdl_tex val_texture_whole(sdl_tex t, unsigned parts);
/* A pigment from a colour value or a declared pigment. */
sdl_tex val_pigment(struct sdl_state *P, const sdl_value *v, const diag_loc *at);
/* The declared pigment, finish or texture s (kind: VAL_FINISH, VAL_TEXTURE). */
sdl_tex val_texture_named(struct sdl_state *P, struct sym *s, const diag_loc *at, int kind);
/* The finish or texture v (kind: VAL_FINISH, VAL_TEXTURE; a texture may be a pigment or finish). */
sdl_tex val_texture_of(struct sdl_state *P, const sdl_value *v, const diag_loc *at, int kind);
/* A finish with diffuse or ambient (part: TEX_DIFFUSE, TEX_AMBIENT) set to v. */
sdl_tex val_finish_number(struct sdl_state *P, sdl_tex t, unsigned part, const sdl_value *v, const diag_loc *at);
/* A finish with emission set to v, a float or a colour (POV-Ray 3.7). */
sdl_tex val_finish_emission(struct sdl_state *P, sdl_tex t, const sdl_value *v, const diag_loc *at);

#endif
