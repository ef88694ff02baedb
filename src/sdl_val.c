/* sdl_val.c: values of the scene language and the operations on them. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scn.h"
#include "sdl_kw.h"
#include "sdl_lex.h"
#include "sdl_obj.h"
#include "sdl_state.h"
#include "sdl_sym.h"
#include "sdl_val.h"
#include "status.h"

/* POV-Ray's tolerance of '=' and '!=' between floats. */
#define VAL_EQ_EPSILON 1e-10

/* Reports a scene error at at. */
#define ERR(P, at, ...) diag_error(&(P)->diag, (at), PN_EXIT_SCENE, __VA_ARGS__)

/* A colour value. */
static sdl_value val_rgb3(double r, double g, double b)
{
	sdl_value v = val_vec(r, g, b);
	v.type = VAL_COLOUR;
	return v;
}

/* A string value (s lives in the string store). */
sdl_value val_string(const char *s)
{
	sdl_value v = { .type = VAL_STRING };
	v.u.s = s;
	return v;
}

/* Name of a value type, for messages ("a float", "a 2-component vector"). */
const char *val_type_name(const sdl_value *v, char *buf, size_t len)
{
	switch (v->type) {
	case VAL_FLOAT: return "a float";
	case VAL_VECTOR:
		snprintf(buf, len, "a %d-component vector", v->n);
		return buf;
	case VAL_COLOUR: return "a colour";
	case VAL_STRING: return "a string";
	case VAL_OBJECT: return "an object";
	case VAL_PIGMENT: return "a pigment";
	case VAL_FINISH: return "a finish";
	case VAL_TEXTURE: return "a texture";
	case VAL_TRANSFORM: return "a transform";
	case VAL_CAMERA: return "a camera";
	case VAL_MACRO: return "a macro";
	case VAL_ARRAY: return "an array";
	default: return "an erroneous value";
	}
}

/* Reports that v is not the kind of value wanted ("expected a float for the radius, got a string"). */
static void wrong_type(sdl_state *P, const sdl_value *v, const diag_loc *at, const char *want, const char *what)
{
	char buf[48];
	if (v->type == VAL_ERROR)
		return;
	if (what)
		ERR(P, at, "expected %s for %s, got %s", want, what, val_type_name(v, buf, sizeof buf));
	else
		ERR(P, at, "expected %s, got %s", want, val_type_name(v, buf, sizeof buf));
}

/* True when every component of a numeric value is finite. */
static bool finite_value(const sdl_value *v)
{
	if (v->type != VAL_FLOAT && v->type != VAL_VECTOR && v->type != VAL_COLOUR)
		return true;
	for (int i = 0; i < v->n; i++)
		if (!isfinite(v->u.v[i]))
			return false;
	return true;
}

/* Returns r, or an error value after reporting that the result is not finite. */
static sdl_value checked(sdl_state *P, sdl_value r, const diag_loc *at, const char *what)
{
	if (finite_value(&r))
		return r;
	ERR(P, at, "%s is not a finite number (overflow)", what);
	return val_error();
}

/* The value of a declared identifier. */
sdl_value val_named(sdl_state *P, sym *s, const diag_loc *at)
{
	const sym_binding *b = sym_lookup(&P->syms, s);
	if (b) {
		sdl_value v = b->val;
		if (v.type == VAL_OBJECT || v.type == VAL_TRANSFORM || v.type == VAL_CAMERA || v.type == VAL_ARRAY)
			v.u.sym = s;
		return v;
	}
	if (P->lex.include_failed)
		return val_error(); /* most likely declared in the file that could not be read */
	if (lex_include_declares(P, "colors.inc", s->name)) {
		ERR(P, at, "undeclared identifier '%s' (colors.inc declares it: #include \"colors.inc\" before it)",
		    s->name);
		return val_error();
	}
	const char *names[4096];
	size_t n = sym_names(&P->syms, names, sizeof names / sizeof names[0]);
	const char *best = diag_closest(s->name, names, n);
	if (!best) {
		const char *kw[KW_COUNT_MAX];
		best = diag_closest(s->name, kw, kw_all(kw, KW_COUNT_MAX));
	}
	if (best)
		ERR(P, at, "undeclared identifier '%s'; did you mean '%s'?", s->name, best);
	else
		ERR(P, at, "undeclared identifier '%s'", s->name);
	return val_error();
}

/* The value of an identifier token. */
sdl_value val_ident(sdl_state *P, const sdl_ident *id, const diag_loc *at)
{
	if (id->val.type != VAL_ERROR)
		return id->val;
	return val_named(P, val_ident_ref(id), at);
}

/* Reports a call Name(...) of what is no macro: a declared value, a
 * misspelt macro or function, or nothing known (val is left out of the
 * functions suggested: it is too near too many short names). */
sdl_value val_unknown_call(sdl_state *P, sym *s, const diag_loc *at)
{
	static const char *const fns[] = { "abs", "acos", "acosh", "asc", "asin", "asinh", "atan",
		"atan2", "atanh", "bitwise_and", "bitwise_or", "bitwise_xor", "ceil", "concat", "cos",
		"cosh", "degrees", "div", "exp", "floor", "int", "ln", "log", "max", "min", "mod", "pow",
		"radians", "select", "sin", "sinh", "sqrt", "str", "strcmp", "strlen", "tan", "tanh",
		"vaxis_rotate", "vcross", "vdot", "vlength", "vnormalize", "vrotate" };
	enum { NFNS = sizeof fns / sizeof fns[0] };
	const sym_binding *b = sym_lookup(&P->syms, s);
	char type[48];
	if (b) {
		ERR(P, at, "'%s' is %s, not a macro or a function", s->name, val_type_name(&b->val, type, sizeof type));
		return val_error();
	}
	if (P->lex.include_failed)
		return val_error(); /* most likely a macro of the file that could not be read */
	const char *names[1024];
	memcpy(names, fns, sizeof fns);
	size_t n = NFNS + sym_macro_names(&P->syms, names + NFNS, sizeof names / sizeof names[0] - NFNS);
	const char *best = diag_closest(s->name, names, n);
	size_t k = 0;
	while (best && names[k] != best)
		k++;
	if (best && k < NFNS)
		ERR(P, at, "unknown function '%s'; did you mean '%s'?", s->name, best);
	else if (best)
		ERR(P, at, "undefined macro '%s'; did you mean '%s'?", s->name, best);
	else
		ERR(P, at, "undefined macro or function '%s'", s->name);
	return val_error();
}

/* True when the value is a float, vector or colour. */
static bool numeric(const sdl_value *v)
{
	return v->type == VAL_FLOAT || v->type == VAL_VECTOR || v->type == VAL_COLOUR;
}

/* POV-Ray's filter (i = 3) or transmit (i = 4) of an operand of colour
 * arithmetic: a float's value (promoted to all five components), a colour's
 * own, and 0 for a vector. */
static double ft_part(const sdl_value *v, int i)
{
	return v->type == VAL_FLOAT ? v->u.v[0] : v->type == VAL_COLOUR ? v->u.v[i] : 0;
}

/* The filter and transmit of the colour r = a op b, as POV-Ray computes them
 * (a quotient by 0 keeps the dividend: only 0 / 0 reaches it in practice). */
static void ft_arith(sdl_value *r, int op, const sdl_value *a, const sdl_value *b)
{
	for (int i = 3; i < 5; i++) {
		double x = ft_part(a, i), y = ft_part(b, i);
		r->u.v[i] = op == '+' ? x + y : op == '-' ? x - y : op == '*' ? x * y : y != 0 ? x / y : x;
	}
}

/* Arithmetic a op b, component-wise, with float promotion. */
static sdl_value arith(sdl_state *P, int op, const sdl_value *a, const sdl_value *b, const diag_loc *at)
{
	char ba[48], bb[48];
	if (a->type != VAL_FLOAT && b->type != VAL_FLOAT && a->n != b->n) {
		ERR(P, at, "'%c' between %s and %s", op, val_type_name(a, ba, sizeof ba),
		    val_type_name(b, bb, sizeof bb));
		return val_error();
	}
	sdl_value r = a->type == VAL_FLOAT ? *b : *a;
	if (a->type == VAL_COLOUR || b->type == VAL_COLOUR)
		r.type = VAL_COLOUR;
	for (int i = 0; i < r.n; i++) {
		double x = a->u.v[a->type == VAL_FLOAT ? 0 : i], y = b->u.v[b->type == VAL_FLOAT ? 0 : i];
		if (op == '/' && y == 0) {
			ERR(P, at, "division by zero");
			return val_error();
		}
		r.u.v[i] = op == '+' ? x + y : op == '-' ? x - y : op == '*' ? x * y : x / y;
	}
	if (r.type == VAL_COLOUR)
		ft_arith(&r, op, a, b);
	return checked(P, r, at, "the result");
}

/* Operators: arithmetic, comparisons and logic. */
sdl_value val_binary(sdl_state *P, int op, const sdl_value *a, const sdl_value *b, const diag_loc *at)
{
	char ba[48], bb[48];
	if (a->type == VAL_ERROR || b->type == VAL_ERROR)
		return val_error();
	if (!numeric(a) || !numeric(b)) {
		const char *name = op == TK_LE ? "<=" : op == TK_GE ? ">=" : op == TK_NE ? "!=" : NULL;
		char opname[2] = { (char)op, 0 };
		ERR(P, at, "'%s' between %s and %s", name ? name : opname, val_type_name(a, ba, sizeof ba),
		    val_type_name(b, bb, sizeof bb));
		return val_error();
	}
	if (op == '+' || op == '-' || op == '*' || op == '/')
		return arith(P, op, a, b, at);
	if (a->type != VAL_FLOAT || b->type != VAL_FLOAT) {
		const char *name = op == TK_LE ? "<=" : op == TK_GE ? ">=" : op == TK_NE ? "!=" : NULL;
		char opname[2] = { (char)op, 0 };
		ERR(P, at, "'%s' needs floats, got %s and %s%s", name ? name : opname,
		    val_type_name(a, ba, sizeof ba), val_type_name(b, bb, sizeof bb),
		    op == '<' && a->type != VAL_FLOAT ? " (is a ',' missing before a vector?)" : "");
		return val_error();
	}
	double x = a->u.v[0], y = b->u.v[0];
	switch (op) {
	case '<': return val_num(x < y);
	case TK_LE: return val_num(x <= y);
	case '>': return val_num(x > y);
	case TK_GE: return val_num(x >= y);
	case '=': return val_num(fabs(x - y) < VAL_EQ_EPSILON);
	case TK_NE: return val_num(fabs(x - y) >= VAL_EQ_EPSILON);
	case '&': return val_num(x != 0 && y != 0);
	default: return val_num(x != 0 || y != 0);
	}
}

/* Unary '-', '+', '!'. */
sdl_value val_unary(sdl_state *P, int op, const sdl_value *a, const diag_loc *at)
{
	char buf[48];
	if (a->type == VAL_ERROR)
		return val_error();
	if (!numeric(a) || (op == '!' && a->type != VAL_FLOAT)) {
		ERR(P, at, "'%c' applied to %s", op, val_type_name(a, buf, sizeof buf));
		return val_error();
	}
	if (op == '!')
		return val_num(a->u.v[0] == 0);
	sdl_value r = *a;
	if (op == '-')
		for (int i = 0; i < (r.type == VAL_COLOUR ? 5 : r.n); i++)
			r.u.v[i] = -r.u.v[i];
	return r;
}

/* True when v is a nonzero float (the truth of a condition). */
bool val_truth(sdl_state *P, const sdl_value *v, const diag_loc *at, bool *out)
{
	double x;
	if (!val_to_float(P, v, at, "a condition", &x))
		return false;
	*out = x != 0;
	return true;
}

/* cond ? a : b. */
sdl_value val_choose(sdl_state *P, const sdl_value *cond, const diag_loc *at, const sdl_value *a, const sdl_value *b)
{
	bool t;
	if (!val_truth(P, cond, at, &t))
		return val_error();
	return t ? *a : *b;
}

/* Reports a domain error of function name. */
static sdl_value domain(sdl_state *P, const diag_loc *at, const char *fmt, double x)
{
	ERR(P, at, fmt, x);
	return val_error();
}

/* A one-argument float function. */
static sdl_value call_float1(sdl_state *P, int fn, double x, const diag_loc *at, const diag_loc *arg_at)
{
	switch (fn) {
	case FN_ABS: return val_num(fabs(x));
	case FN_SQRT: return x < 0 ? domain(P, arg_at, "sqrt of a negative number (%g)", x) : val_num(sqrt(x));
	case FN_SIN: return val_num(sin(x));
	case FN_COS: return val_num(cos(x));
	case FN_TAN: return checked(P, val_num(tan(x)), at, "tan");
	case FN_ASIN:
		return fabs(x) > 1 ? domain(P, arg_at, "asin of %g, outside [-1, 1]", x) : val_num(asin(x));
	case FN_ACOS:
		return fabs(x) > 1 ? domain(P, arg_at, "acos of %g, outside [-1, 1]", x) : val_num(acos(x));
	case FN_ATAN: return val_num(atan(x));
	case FN_FLOOR: return val_num(floor(x));
	case FN_CEIL: return val_num(ceil(x));
	case FN_RADIANS: return val_num(x * SDL_PI / 180);
	case FN_DEGREES: return val_num(x * 180 / SDL_PI);
	case FN_EXP: return checked(P, val_num(exp(x)), at, "exp");
	case FN_LN: return x <= 0 ? domain(P, arg_at, "ln of %g, which is not positive", x) : val_num(log(x));
	case FN_LOG: return x <= 0 ? domain(P, arg_at, "log of %g, which is not positive", x) : val_num(log10(x));
	case FN_SINH: return checked(P, val_num(sinh(x)), at, "sinh");
	case FN_COSH: return checked(P, val_num(cosh(x)), at, "cosh");
	case FN_TANH: return val_num(tanh(x));
	case FN_ASINH: return val_num(asinh(x));
	case FN_ACOSH: return x < 1 ? domain(P, arg_at, "acosh of %g, below 1", x) : val_num(acosh(x));
	case FN_ATANH:
		return fabs(x) >= 1 ? domain(P, arg_at, "atanh of %g, outside (-1, 1)", x) : val_num(atanh(x));
	default: return val_num(trunc(x));
	}
}

/* A two-argument float function. */
static sdl_value call_float2(sdl_state *P, int fn, double x, double y, const diag_loc *at)
{
	switch (fn) {
	case FN_POW: {
		if (x == 0 && y < 0)
			return domain(P, at, "pow of zero to a negative power (%g)", y);
		if (x < 0 && y != floor(y))
			return domain(P, at, "pow of a negative number (%g) to a fractional power", x);
		return checked(P, val_num(pow(x, y)), at, "pow");
	}
	case FN_ATAN2: return val_num(atan2(x, y));
	case FN_DIV:
		if (y == 0)
			return domain(P, at, "div by zero (of %g)", x);
		return checked(P, val_num(trunc(x / y)), at, "div");
	default:
		if (y == 0)
			return domain(P, at, "mod by zero (of %g)", x);
		return val_num(fmod(x, y));
	}
}

/* A function of strings: strlen, val, asc (one string) or strcmp (two). */
static sdl_value call_string(sdl_state *P, int fn, const sdl_value *a, const sdl_value *b, const char *name,
			     const diag_loc *at, const diag_loc *arg_at, const diag_loc *b_at)
{
	const char *s, *t = "";
	if (!val_to_string(P, a, arg_at, name, &s) || (b && !val_to_string(P, b, b_at, name, &t)))
		return val_error();
	if (fn == FN_STRLEN)
		return val_num((double)strlen(s));
	if (fn == FN_ASC)
		return val_num((unsigned char)s[0]);
	if (fn == FN_VAL)
		return checked(P, val_num(strtod(s, NULL)), at, "val");
	while (*s && *s == *t)
		s++, t++;
	return val_num((unsigned char)*s - (unsigned char)*t);
}

/* Rotation by deg degrees about axis k (0 x, 1 y, 2 z), left-handed as in POV-Ray. */
static xf rotation(int k, double deg)
{
	xf t = xf_identity();
	double a = deg * SDL_PI / 180, c = cos(a), s = sin(a);
	int i = (k + 1) % 3, j = (k + 2) % 3;
	t.m[i][i] = c, t.m[i][j] = -s;
	t.m[j][i] = s, t.m[j][j] = c;
	return t;
}

/* The rotation of rotate <d>: about x, then y, then z, in degrees. */
static xf rotation_xyz(v3 d)
{
	xf rx = rotation(0, d.x), ry = rotation(1, d.y), rz = rotation(2, d.z);
	xf t = xf_then(&rx, &ry);
	return xf_then(&t, &rz);
}

/* A function of vectors: vlength, vnormalize, vdot, vcross, vrotate. */
static sdl_value call_vector(sdl_state *P, int fn, const sdl_value *a, const sdl_value *b, const char *name,
			     const diag_loc *at, const diag_loc *arg_at, const diag_loc *b_at)
{
	v3 u, w = { 0, 0, 0 };
	if (!val_to_v3(P, a, arg_at, name, &u) || (b && !val_to_v3(P, b, b_at, name, &w)))
		return val_error();
	if (fn == FN_VLENGTH)
		return checked(P, val_num(v3_len(u)), at, "vlength");
	if (fn == FN_VDOT)
		return checked(P, val_num(v3_dot(u, w)), at, "vdot");
	if (fn == FN_VCROSS) {
		v3 c = v3_cross(u, w);
		return checked(P, val_vec(c.x, c.y, c.z), at, "vcross");
	}
	if (fn == FN_VROTATE) {
		xf t = rotation_xyz(w);
		v3 r = xf_dir(&t, u);
		return checked(P, val_vec(r.x, r.y, r.z), at, "vrotate");
	}
	double l = v3_len(u);
	if (l == 0 || !isfinite(l)) {
		ERR(P, arg_at, "vnormalize of a zero vector");
		return val_error();
	}
	return val_vec(u.x / l, u.y / l, u.z / l);
}

/* Calls a one- or two-argument function. */
sdl_value val_call(sdl_state *P, int fn, const sdl_value *a, const sdl_value *b, const diag_loc *at, const diag_loc *arg_at,
		   const diag_loc *b_at)
{
	static const char *const names[] = { "abs", "sqrt", "sin", "cos", "tan", "asin", "acos", "atan",
		"floor", "ceil", "radians", "degrees", "vlength", "vnormalize", "exp", "ln", "log", "int",
		"pow", "atan2", "mod", "vdot", "vcross", "sinh", "cosh", "tanh", "asinh", "acosh", "atanh",
		"strlen", "val", "asc", "div", "vrotate", "strcmp" };
	const char *name = names[fn];
	if (a->type == VAL_ERROR || (b && b->type == VAL_ERROR))
		return val_error();
	if (fn == FN_VLENGTH || fn == FN_VNORMALIZE || fn == FN_VDOT || fn == FN_VCROSS || fn == FN_VROTATE)
		return call_vector(P, fn, a, b, name, at, arg_at, b_at);
	if (fn == FN_STRLEN || fn == FN_VAL || fn == FN_ASC || fn == FN_STRCMP)
		return call_string(P, fn, a, b, name, at, arg_at, b_at);
	double x, y = 0;
	if (!val_to_float(P, a, arg_at, name, &x) || (b && !val_to_float(P, b, b_at, name, &y)))
		return val_error();
	return b ? call_float2(P, fn, x, y, at) : call_float1(P, fn, x, at, arg_at);
}

/* vaxis_rotate(v, axis, degrees): v turned about the axis, as rotate turns it
 * (POV-Ray's sense: about +z, +x goes to +y); at[i] is argument i's place. */
sdl_value val_axis_rotate(sdl_state *P, const sdl_value *v, const sdl_value *axis, const sdl_value *deg,
			  const diag_loc at[3])
{
	v3 u, k;
	double d;
	if (v->type == VAL_ERROR || axis->type == VAL_ERROR || deg->type == VAL_ERROR)
		return val_error();
	if (!val_to_v3(P, v, &at[0], "vaxis_rotate", &u) || !val_to_v3(P, axis, &at[1], "vaxis_rotate", &k)
	    || !val_to_float(P, deg, &at[2], "vaxis_rotate", &d))
		return val_error();
	double l = v3_len(k);
	if (l == 0 || !isfinite(l)) {
		ERR(P, &at[1], "vaxis_rotate about a zero axis");
		return val_error();
	}
	k = v3_scale(k, 1 / l);
	double a = d * SDL_PI / 180, c = cos(a), s = sin(a);
	v3 r = v3_add(v3_add(v3_scale(u, c), v3_scale(v3_cross(k, u), s)), v3_scale(k, v3_dot(k, u) * (1 - c)));
	return checked(P, val_vec(r.x, r.y, r.z), &at[0], "vaxis_rotate");
}

/* select(a, b, c [, d]): b when a < 0, else c (with d: c when a = 0, d when
 * a > 0); at[i] is argument i's place. */
sdl_value val_select(sdl_state *P, const sdl_value *a, const sdl_value *b, const sdl_value *c,
		     const sdl_value *d, const diag_loc at[4])
{
	double x[4];
	const sdl_value *v[4] = { a, b, c, d };
	for (int i = 0; i < 4; i++)
		if (v[i] && !val_to_float(P, v[i], &at[i], "select", &x[i]))
			return val_error();
	return val_num(x[0] < 0 ? x[1] : !d || x[0] == 0 ? x[2] : x[3]);
}

/* bitwise_and, bitwise_or or bitwise_xor (fn) of a and b, as ints (their
 * fractions dropped, as POV-Ray's (int)); a NULL b gives a as an int. */
sdl_value val_bitwise(sdl_state *P, int fn, const sdl_value *a, const sdl_value *b, const diag_loc *at)
{
	const char *name = fn == FN_BITWISE_AND ? "bitwise_and" : fn == FN_BITWISE_OR ? "bitwise_or" : "bitwise_xor";
	long x, y = 0;
	if (a->type == VAL_ERROR || (b && b->type == VAL_ERROR))
		return val_error();
	if (!val_to_int_trunc(P, a, at, name, INT32_MIN, INT32_MAX, &x)
	    || (b && !val_to_int_trunc(P, b, at, name, INT32_MIN, INT32_MAX, &y)))
		return val_error();
	if (!b)
		return val_num((double)x);
	uint32_t p = (uint32_t)x, q = (uint32_t)y;
	uint32_t r = fn == FN_BITWISE_AND ? p & q : fn == FN_BITWISE_OR ? p | q : p ^ q;
	return val_num((double)(int32_t)r);
}

/* min or max of a and b. */
sdl_value val_minmax(sdl_state *P, bool max, const sdl_value *a, const sdl_value *b, const diag_loc *at)
{
	double x, y;
	if (a->type == VAL_ERROR || b->type == VAL_ERROR)
		return val_error();
	if (!val_to_float(P, a, at, max ? "max" : "min", &x) || !val_to_float(P, b, at, max ? "max" : "min", &y))
		return val_error();
	return val_num(max ? fmax(x, y) : fmin(x, y));
}

/* Component i of a vector or colour. */
sdl_value val_component(sdl_state *P, const sdl_value *a, int i, const diag_loc *at)
{
	char buf[48];
	if (a->type == VAL_ERROR)
		return val_error();
	if ((a->type != VAL_VECTOR && a->type != VAL_COLOUR) || i >= a->n) {
		ERR(P, at, "%s has no component %d", val_type_name(a, buf, sizeof buf), i + 1);
		return val_error();
	}
	return val_num(a->u.v[i]);
}

/* A vector from its first two components. */
sdl_value val_vector_start(sdl_state *P, const sdl_value *a, const diag_loc *at_a, const sdl_value *b, const diag_loc *at_b)
{
	double x, y;
	bool ok = val_to_float(P, a, at_a, "a vector component", &x);
	ok = val_to_float(P, b, at_b, "a vector component", &y) && ok;
	if (!ok)
		return val_error();
	sdl_value v = { .type = VAL_VECTOR, .n = 2 };
	v.u.v[0] = x, v.u.v[1] = y;
	return v;
}

/* One more component of a vector (at most 5). */
sdl_value val_vector_add(sdl_state *P, const sdl_value *v, const sdl_value *c, const diag_loc *at)
{
	double x;
	bool ok = val_to_float(P, c, at, "a vector component", &x);
	if (v->type == VAL_ERROR || !ok)
		return val_error();
	if (v->n >= 5) {
		ERR(P, at, "a vector has at most 5 components");
		return val_error();
	}
	sdl_value r = *v;
	r.u.v[r.n++] = x;
	return r;
}

/* rgb X: a colour from a float (grey) or a 3-vector. */
sdl_value val_rgb(sdl_state *P, const sdl_value *a, const diag_loc *at)
{
	if (a->type == VAL_ERROR)
		return val_error();
	if (a->type == VAL_FLOAT)
		return val_rgb3(a->u.v[0], a->u.v[0], a->u.v[0]);
	if ((a->type == VAL_VECTOR || a->type == VAL_COLOUR) && a->n == 3)
		return val_rgb3(a->u.v[0], a->u.v[1], a->u.v[2]);
	if (a->type == VAL_VECTOR && (a->n == 4 || a->n == 5)) {
		ERR(P, at, "a colour has 3 components in penumbra (filter and transmit are not supported), got %d", a->n);
		return val_error();
	}
	wrong_type(P, a, at, "a float or a 3-component vector", "rgb");
	return val_error();
}

/* color X: the same as rgb X, also accepting a colour, but for a float,
 * which sets all five components of a POV-Ray colour, filter and transmit too. */
sdl_value val_colour(sdl_state *P, const sdl_value *a, const diag_loc *at)
{
	sdl_value r = val_rgb(P, a, at);
	if (a->type == VAL_FLOAT)
		r.u.v[3] = r.u.v[4] = a->u.v[0];
	return r;
}

/* True when v is not a colour with a filter or transmit (which only 'color F'
 * and arithmetic with floats give); else reports that penumbra has neither. */
bool val_opaque(sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what)
{
	if (v->type != VAL_COLOUR || (v->u.v[3] == 0 && v->u.v[4] == 0))
		return true;
	char grey[64] = "";
	if (v->u.v[0] == v->u.v[1] && v->u.v[1] == v->u.v[2])
		snprintf(grey, sizeof grey, "; write rgb %g for an opaque grey", v->u.v[0]);
	ERR(P, at, "the colour of %s has filter %g and transmit %g, which penumbra does not support (a float gives "
	    "all five components of a POV-Ray colour, as in 'color 0.5')%s", what, v->u.v[3], v->u.v[4], grey);
	return false;
}

/* color red R green G blue B: sets component i of base. */
sdl_value val_colour_part(sdl_state *P, const sdl_value *base, int i, const sdl_value *a, const diag_loc *at)
{
	double x;
	if (!val_to_float(P, a, at, i == 0 ? "red" : i == 1 ? "green" : "blue", &x))
		return val_error();
	if (base && base->type == VAL_ERROR)
		return val_error();
	sdl_value r = base ? *base : val_rgb3(0, 0, 0);
	r.u.v[i] = x;
	return r;
}

/* concat(a, b): string concatenation (a NULL: the string b itself). */
sdl_value val_concat(sdl_state *P, const sdl_value *a, const sdl_value *b, const diag_loc *at)
{
	const char *s = "", *t;
	if ((a && a->type == VAL_ERROR) || b->type == VAL_ERROR)
		return val_error();
	if ((a && !val_to_string(P, a, at, "concat", &s)) || !val_to_string(P, b, at, "concat", &t))
		return val_error();
	if (!a)
		return *b;
	size_t ls = strlen(s), lt = strlen(t);
	char *tmp = malloc(ls + lt + 1);
	if (!tmp) {
		sdl_out_of_memory(P, at);
		return val_error();
	}
	memcpy(tmp, s, ls);
	memcpy(tmp + ls, t, lt + 1);
	char *c = sdl_strdup(P, tmp, ls + lt, at);
	free(tmp);
	return c ? val_string(c) : val_error();
}

/* str(F, L, P): F formatted in width L with P decimals (POV-Ray's rules, bounded). */
sdl_value val_str(sdl_state *P, const sdl_value *f, const sdl_value *l, const sdl_value *p, const diag_loc *at)
{
	double x;
	long width, prec;
	if (!val_to_float(P, f, at, "str", &x) || !val_to_int(P, l, at, "the width of str", -100, 100, &width)
	    || !val_to_int(P, p, at, "the precision of str", -1, 30, &prec))
		return val_error();
	char buf[400]; /* the widest: 309 digits, a sign, a point and 30 decimals */
	if (prec < 0)
		prec = 6;
	snprintf(buf, sizeof buf, width < 0 ? "%0*.*f" : "%*.*f", (int)labs(width), (int)prec, x);
	char *c = sdl_strdup(P, buf, strlen(buf), at);
	return c ? val_string(c) : val_error();
}

/* Conversion to a float. */
bool val_to_float(sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, double *out)
{
	if (v->type != VAL_FLOAT) {
		wrong_type(P, v, at, "a float", what);
		return false;
	}
	*out = v->u.v[0];
	return true;
}

/* Conversion to an integer in [lo, hi]. */
bool val_to_int(sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, long lo, long hi, long *out)
{
	double x;
	if (!val_to_float(P, v, at, what, &x))
		return false;
	if (x != floor(x) || x < (double)lo || x > (double)hi) {
		ERR(P, at, "expected an integer from %ld to %ld for %s, got %g", lo, hi, what, x);
		return false;
	}
	*out = (long)x;
	return true;
}

/* Conversion to an integer from lo to hi after dropping the fraction, as POV-Ray's (int). */
bool val_to_int_trunc(sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, long lo, long hi,
		      long *out)
{
	double x;
	if (!val_to_float(P, v, at, what, &x))
		return false;
	if (!(trunc(x) >= (double)lo && trunc(x) <= (double)hi)) {
		ERR(P, at, "expected a number from %ld to %ld (its fraction dropped) for %s, got %g", lo, hi, what, x);
		return false;
	}
	*out = (long)trunc(x);
	return true;
}

/* Conversion to a 3-vector (a float promotes to all three components). */
bool val_to_v3(sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, v3 *out)
{
	if (v->type == VAL_FLOAT) {
		*out = v3_make(v->u.v[0], v->u.v[0], v->u.v[0]);
		return true;
	}
	if (v->type == VAL_VECTOR && v->n == 3) {
		*out = v3_make(v->u.v[0], v->u.v[1], v->u.v[2]);
		return true;
	}
	wrong_type(P, v, at, "a 3-component vector", what);
	return false;
}

/* Conversion to a colour (a float is a grey, a 3-vector is rgb). */
bool val_to_rgb(sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, float out[3])
{
	if (v->type == VAL_FLOAT || ((v->type == VAL_VECTOR || v->type == VAL_COLOUR) && v->n == 3)) {
		for (int i = 0; i < 3; i++)
			out[i] = (float)v->u.v[v->type == VAL_FLOAT ? 0 : i];
		for (int i = 0; i < 3; i++)
			if (!isfinite(out[i])) {
				ERR(P, at, "the colour for %s is too large for a float", what);
				return false;
			}
		return true;
	}
	wrong_type(P, v, at, "a colour", what);
	return false;
}

/* Conversion to a string. */
bool val_to_string(sdl_state *P, const sdl_value *v, const diag_loc *at, const char *what, const char **out)
{
	if (v->type != VAL_STRING) {
		wrong_type(P, v, at, "a string", what);
		return false;
	}
	*out = v->u.s;
	return true;
}

/* A new heap transform equal to t; NULL after reporting when out of memory. */
static xf *xf_new(sdl_state *P, xf t)
{
	xf *r = malloc(sizeof *r);
	if (!r) {
		sdl_out_of_memory(P, NULL);
		return NULL;
	}
	*r = t;
	return r;
}

/* translate V. */
xf *val_translate(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	v3 d;
	if (!val_to_v3(P, v, at, "translate", &d))
		return NULL;
	xf t = xf_identity();
	t.m[0][3] = d.x, t.m[1][3] = d.y, t.m[2][3] = d.z;
	return xf_new(P, t);
}

/* rotate <x, y, z>: about x, then y, then z, in degrees. */
xf *val_rotate(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	v3 d;
	if (!val_to_v3(P, v, at, "rotate", &d))
		return NULL;
	return xf_new(P, rotation_xyz(d));
}

/* scale V (a zero factor becomes 1 with a warning, as in POV-Ray). */
xf *val_scale(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	v3 s;
	if (!val_to_v3(P, v, at, "scale", &s))
		return NULL;
	double f[3] = { s.x, s.y, s.z };
	xf t = xf_identity();
	for (int i = 0; i < 3; i++) {
		if (f[i] == 0) {
			diag_warning(&P->diag, at, "scale by 0 in %c changed to 1 (as POV-Ray does)", "xyz"[i]);
			f[i] = 1;
		}
		t.m[i][i] = f[i];
	}
	return xf_new(P, t);
}

/* matrix <12 floats>: rows of POV-Ray's matrix are the images of x, y, z and the translation. */
xf *val_matrix(sdl_state *P, obj_list *nums, const diag_loc *at)
{
	if (!nums || nums->failed) {
		obj_list_free(nums);
		return NULL;
	}
	if (nums->n != 12) {
		ERR(P, at, "matrix needs 12 numbers, got %zu", nums->n);
		obj_list_free(nums);
		return NULL;
	}
	xf t;
	for (int r = 0; r < 4; r++)
		for (int c = 0; c < 3; c++)
			t.m[c][r] = nums->nums[r * 3 + c];
	obj_list_free(nums);
	xf inv;
	if (!val_xf_inverse(&t, &inv)) {
		ERR(P, at, "the matrix is singular");
		return NULL;
	}
	return xf_new(P, t);
}

/* transform Name. */
xf *val_transform_named(sdl_state *P, sym *s, const diag_loc *at)
{
	const sym_binding *b = sym_lookup(&P->syms, s);
	if (b && b->xfm)
		return xf_new(P, *b->xfm);
	if (b) {
		sdl_value v = b->val;
		wrong_type(P, &v, at, "a transform", NULL);
	} else {
		sdl_value v = val_named(P, s, at);
		(void)v;
	}
	return NULL;
}

/* An identity transform, to append to. */
xf *val_transform_new(sdl_state *P)
{
	return xf_new(P, xf_identity());
}

/* Appends b to a (first a, then b) and frees b. */
xf *val_transform_then(sdl_state *P, xf *a, xf *b)
{
	(void)P;
	if (a && b)
		*a = xf_then(a, b);
	free(b);
	return a;
}

/* transform { ... inverse }: replaces a by its inverse. */
xf *val_transform_invert(sdl_state *P, xf *a, const diag_loc *at)
{
	if (!a)
		return NULL;
	xf inv;
	if (!val_xf_inverse(a, &inv)) {
		ERR(P, at, "the transform is singular and has no inverse");
		return a;
	}
	*a = inv;
	return a;
}

/* The inverse of t; false when t is singular. */
bool val_xf_inverse(const xf *t, xf *out)
{
	const double (*m)[4] = t->m;
	double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
	double c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
	double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
	double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
	double scale = 0;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			scale = fmax(scale, fabs(m[i][j]));
	if (!isfinite(det) || fabs(det) <= 1e-14 * scale * scale * scale || det == 0)
		return false;
	double inv[3][3] = {
		{ c00, m[0][2] * m[2][1] - m[0][1] * m[2][2], m[0][1] * m[1][2] - m[0][2] * m[1][1] },
		{ c01, m[0][0] * m[2][2] - m[0][2] * m[2][0], m[0][2] * m[1][0] - m[0][0] * m[1][2] },
		{ c02, m[0][1] * m[2][0] - m[0][0] * m[2][1], m[0][0] * m[1][1] - m[0][1] * m[1][0] },
	};
	for (int i = 0; i < 3; i++) {
		for (int j = 0; j < 3; j++)
			out->m[i][j] = inv[i][j] / det;
		out->m[i][3] = 0;
	}
	for (int i = 0; i < 3; i++)
		out->m[i][3] = -(out->m[i][0] * m[0][3] + out->m[i][1] * m[1][3] + out->m[i][2] * m[2][3]);
	return true;
}

/* Transform for normals: the inverse transpose of t's linear part. */
xf val_xf_normal(const xf *t)
{
	xf inv, n = xf_identity();
	if (!val_xf_inverse(t, &inv))
		return n;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			n.m[i][j] = inv.m[j][i];
	return n;
}

/* A texture with nothing given. */
sdl_tex val_texture_none(void)
{
	return (sdl_tex){ 0 };
}

/* a with the parts given in b replacing its own. */
sdl_tex val_texture_merge(sdl_tex a, sdl_tex b)
{
	if (b.given & TEX_PIGMENT)
		memcpy(a.pigment, b.pigment, sizeof a.pigment);
	if (b.given & TEX_DIFFUSE)
		a.diffuse = b.diffuse;
	if (b.given & TEX_AMBIENT)
		a.ambient = b.ambient;
	if (b.given & TEX_EMISSION)
		memcpy(a.emission, b.emission, sizeof a.emission);
	a.given |= b.given;
	return a;
}

/* t with the parts among parts (val_tex_given bits) it leaves out given POV-Ray's defaults. */
sdl_tex val_texture_whole(sdl_tex t, unsigned parts)
{
	unsigned missing = parts & ~t.given;
	if (missing & TEX_PIGMENT)
		memset(t.pigment, 0, sizeof t.pigment);
	if (missing & TEX_DIFFUSE)
		t.diffuse = TEX_DEFAULT_DIFFUSE;
	if (missing & TEX_AMBIENT)
		t.ambient = TEX_DEFAULT_AMBIENT;
	if (missing & TEX_EMISSION)
		memset(t.emission, 0, sizeof t.emission);
	t.given |= parts;
	return t;
}

/* A pigment from a colour value or a declared pigment. */
sdl_tex val_pigment(sdl_state *P, const sdl_value *v, const diag_loc *at)
{
	sdl_tex t = val_texture_none();
	if (v->type == VAL_PIGMENT)
		return v->u.tex;
	if (v->type == VAL_TEXTURE || v->type == VAL_FINISH) {
		wrong_type(P, v, at, "a colour or a pigment", "the pigment");
		return t;
	}
	if (v->type == VAL_ERROR || !val_opaque(P, v, at, "the pigment") || !val_to_rgb(P, v, at, "the pigment", t.pigment))
		return t;
	t.given = TEX_PIGMENT;
	return t;
}

/* The declared finish or texture s (kind: VAL_FINISH, VAL_TEXTURE). */
sdl_tex val_texture_named(sdl_state *P, sym *s, const diag_loc *at, int kind)
{
	sdl_value v = val_named(P, s, at);
	return val_texture_of(P, &v, at, kind);
}

/* The finish or texture v. */
sdl_tex val_texture_of(sdl_state *P, const sdl_value *v, const diag_loc *at, int kind)
{
	if (v->type == kind || (kind == VAL_TEXTURE && (v->type == VAL_PIGMENT || v->type == VAL_FINISH)))
		return v->u.tex;
	wrong_type(P, v, at, kind == VAL_FINISH ? "a finish" : "a texture", NULL);
	return val_texture_none();
}

/* A finish with diffuse or ambient set to v. */
sdl_tex val_finish_number(sdl_state *P, sdl_tex t, unsigned part, const sdl_value *v, const diag_loc *at)
{
	double x;
	const char *what = part == TEX_DIFFUSE ? "diffuse" : "ambient";
	if (part == TEX_AMBIENT && (v->type == VAL_COLOUR || v->type == VAL_VECTOR) && v->n == 3) {
		if (v->u.v[0] != v->u.v[1] || v->u.v[1] != v->u.v[2]) {
			ERR(P, at, "a coloured ambient is not supported by penumbra (use a grey)");
			return t;
		}
		x = v->u.v[0];
	} else if (!val_to_float(P, v, at, what, &x)) {
		return t;
	}
	if (x < 0 || !isfinite((float)x)) {
		ERR(P, at, "%s must be a finite number >= 0, got %g", what, x);
		return t;
	}
	if (part == TEX_DIFFUSE)
		t.diffuse = (float)x;
	else
		t.ambient = (float)x;
	t.given |= part;
	return t;
}

/* A finish with emission set to v: a float (a grey) or a colour, each part >= 0. */
sdl_tex val_finish_emission(sdl_state *P, sdl_tex t, const sdl_value *v, const diag_loc *at)
{
	float c[3];
	if (!val_to_rgb(P, v, at, "emission", c))
		return t;
	if (!(c[0] >= 0 && c[1] >= 0 && c[2] >= 0)) {
		if (v->type == VAL_FLOAT)
			ERR(P, at, "emission must be >= 0, got %g", c[0]);
		else
			ERR(P, at, "emission must be >= 0 in each part, got <%g, %g, %g>", c[0], c[1], c[2]);
		return t;
	}
	memcpy(t.emission, c, sizeof c);
	t.given |= TEX_EMISSION;
	return t;
}
