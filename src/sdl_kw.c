/* sdl_kw.c: keyword tables of the scene language. */
#include <stdlib.h>
#include <string.h>

#include "scn.h"
#include "sdl_kw.h"
#include "sdl_val.h"

/* penumbra's keywords, sorted by name (C locale). */
static const kw_entry keywords[] = {
	{ "abs", TK_FUNC1, FN_ABS },
	{ "acos", TK_FUNC1, FN_ACOS },
	{ "acosh", TK_FUNC1, FN_ACOSH },
	{ "adaptive", TK_ADAPTIVE, 0 },
	{ "albedo", TK_ALBEDO, 0 },
	{ "ambient", TK_AMBIENT, 0 },
	{ "ambient_light", TK_AMBIENT_LIGHT, 0 },
	{ "angle", TK_ANGLE, 0 },
	{ "area_illumination", TK_AREA_ILLUMINATION, 0 },
	{ "area_light", TK_AREA_LIGHT, 0 },
	{ "array", TK_ARRAY, 0 },
	{ "asc", TK_FUNC1, FN_ASC },
	{ "asin", TK_FUNC1, FN_ASIN },
	{ "asinh", TK_FUNC1, FN_ASINH },
	{ "assumed_gamma", TK_ASSUMED_GAMMA, 0 },
	{ "atan", TK_FUNC1, FN_ATAN },
	{ "atan2", TK_FUNC2, FN_ATAN2 },
	{ "atanh", TK_FUNC1, FN_ATANH },
	{ "background", TK_BACKGROUND, 0 },
	{ "bezier_spline", TK_BEZIER_SPLINE, 0 },
	{ "bitwise_and", TK_FUNCN, FN_BITWISE_AND },
	{ "bitwise_or", TK_FUNCN, FN_BITWISE_OR },
	{ "bitwise_xor", TK_FUNCN, FN_BITWISE_XOR },
	{ "blue", TK_BLUE, 0 },
	{ "box", TK_BOX, 0 },
	{ "camera", TK_CAMERA, 0 },
	{ "ceil", TK_FUNC1, FN_CEIL },
	{ "circular", TK_CIRCULAR, 0 },
	{ "color", TK_COLOR, 0 },
	{ "colour", TK_COLOR, 0 },
	{ "concat", TK_CONCAT, 0 },
	{ "cone", TK_CONE, 0 },
	{ "conic_sweep", TK_CONIC_SWEEP, 0 },
	{ "cos", TK_FUNC1, FN_COS },
	{ "cosh", TK_FUNC1, FN_COSH },
	{ "cubic_spline", TK_CUBIC_SPLINE, 0 },
	{ "cylinder", TK_CYLINDER, 0 },
	{ "degrees", TK_FUNC1, FN_DEGREES },
	{ "diffuse", TK_DIFFUSE, 0 },
	{ "dimension_size", TK_DIMENSION_SIZE, 0 },
	{ "dimensions", TK_DIMENSIONS, 0 },
	{ "direction", TK_DIRECTION, 0 },
	{ "disc", TK_DISC, 0 },
	{ "div", TK_FUNC2, FN_DIV },
	{ "emission", TK_EMISSION, 0 },
	{ "exp", TK_FUNC1, FN_EXP },
	{ "face_indices", TK_FACE_INDICES, 0 },
	{ "fade_distance", TK_FADE_DISTANCE, 0 },
	{ "fade_power", TK_FADE_POWER, 0 },
	{ "false", TK_CONST, 0 },
	{ "file", TK_FILE_KW, 0 },
	{ "finish", TK_FINISH, 0 },
	{ "floor", TK_FUNC1, FN_FLOOR },
	{ "global_settings", TK_GLOBAL_SETTINGS, 0 },
	{ "green", TK_GREEN, 0 },
	{ "hollow", TK_HOLLOW, 0 },
	{ "image_height", TK_CONST, 3 },
	{ "image_width", TK_CONST, 4 },
	{ "int", TK_FUNC1, FN_INT },
	{ "inverse", TK_INVERSE, 0 },
	{ "jitter", TK_JITTER, 0 },
	{ "lathe", TK_LATHE, 0 },
	{ "light_source", TK_LIGHT_SOURCE, 0 },
	{ "linear_spline", TK_LINEAR_SPLINE, 0 },
	{ "linear_sweep", TK_LINEAR_SWEEP, 0 },
	{ "ln", TK_FUNC1, FN_LN },
	{ "location", TK_LOCATION, 0 },
	{ "log", TK_FUNC1, FN_LOG },
	{ "look_at", TK_LOOK_AT, 0 },
	{ "matrix", TK_MATRIX, 0 },
	{ "max", TK_MAX, 0 },
	{ "mesh", TK_MESH, 0 },
	{ "mesh2", TK_MESH2, 0 },
	{ "min", TK_MIN, 0 },
	{ "mod", TK_FUNC2, FN_MOD },
	{ "no", TK_CONST, 0 },
	{ "no_image", TK_NO_IMAGE, 0 },
	{ "no_reflection", TK_NO_REFLECTION, 0 },
	{ "no_shadow", TK_NO_SHADOW, 0 },
	{ "normal_indices", TK_NORMAL_INDICES, 0 },
	{ "normal_vectors", TK_NORMAL_VECTORS, 0 },
	{ "object", TK_OBJECT, 0 },
	{ "off", TK_CONST, 0 },
	{ "on", TK_CONST, 1 },
	{ "open", TK_OPEN, 0 },
	{ "orient", TK_ORIENT, 0 },
	{ "orthographic", TK_ORTHOGRAPHIC, 0 },
	{ "perspective", TK_PERSPECTIVE, 0 },
	{ "pi", TK_CONST, 2 },
	{ "pigment", TK_PIGMENT, 0 },
	{ "plane", TK_PLANE, 0 },
	{ "polygon", TK_POLYGON, 0 },
	{ "polygon_light", TK_POLYGON_LIGHT, 0 },
	{ "pow", TK_FUNC2, FN_POW },
	{ "prism", TK_PRISM, 0 },
	{ "quadratic_spline", TK_QUADRATIC_SPLINE, 0 },
	{ "radians", TK_FUNC1, FN_RADIANS },
	{ "red", TK_RED, 0 },
	{ "rgb", TK_RGB, 0 },
	{ "right", TK_RIGHT, 0 },
	{ "rotate", TK_ROTATE, 0 },
	{ "scale", TK_SCALE, 0 },
	{ "select", TK_SELECT, 0 },
	{ "shadowless", TK_SHADOWLESS, 0 },
	{ "sin", TK_FUNC1, FN_SIN },
	{ "sinh", TK_FUNC1, FN_SINH },
	{ "sky", TK_SKY, 0 },
	{ "smooth_triangle", TK_SMOOTH_TRIANGLE, 0 },
	{ "sor", TK_SOR, 0 },
	{ "sphere", TK_SPHERE, 0 },
	{ "sqrt", TK_FUNC1, FN_SQRT },
	{ "str", TK_STR, 0 },
	{ "strcmp", TK_FUNC2, FN_STRCMP },
	{ "strlen", TK_FUNC1, FN_STRLEN },
	{ "sturm", TK_STURM, 0 },
	{ "tan", TK_FUNC1, FN_TAN },
	{ "tanh", TK_FUNC1, FN_TANH },
	{ "tessellation", TK_TESSELLATION, 0 },
	{ "texture", TK_TEXTURE, 0 },
	{ "torus", TK_TORUS, 0 },
	{ "transform", TK_TRANSFORM, 0 },
	{ "translate", TK_TRANSLATE, 0 },
	{ "triangle", TK_TRIANGLE, 0 },
	{ "true", TK_CONST, 1 },
	{ "two_sided", TK_TWO_SIDED, 0 },
	{ "union", TK_UNION, 0 },
	{ "up", TK_UP, 0 },
	{ "val", TK_FUNC1, FN_VAL },
	{ "vaxis_rotate", TK_VAXIS_ROTATE, 0 },
	{ "vcross", TK_FUNC2, FN_VCROSS },
	{ "vdot", TK_FUNC2, FN_VDOT },
	{ "version", TK_CONST, 5 },
	{ "vertex_vectors", TK_VERTEX_VECTORS, 0 },
	{ "vlength", TK_FUNC1, FN_VLENGTH },
	{ "vnormalize", TK_FUNC1, FN_VNORMALIZE },
	{ "vrotate", TK_FUNC2, FN_VROTATE },
	{ "x", TK_X, 0 },
	{ "y", TK_Y, 0 },
	{ "yes", TK_CONST, 1 },
	{ "z", TK_Z, 0 },
};

/* POV-Ray 3.7 keywords that penumbra does not support, sorted. */
static const char *const unsupported[] = {
	"aa_level", "aa_threshold", "absorption", "accuracy", "adc_bailout", "agate",
	"agate_turb", "all", "all_intersections", "alpha", "altitude", "always_sample", "aoi",
	"aperture", "append", "arc_angle", "ascii",
	"autostop", "average", "b_spline", "bicubic", "bicubic_patch",
	"black_hole", "blob", "blur_samples", "bokeh",
	"bounded_by", "boxed", "bozo", "break", "brick", "brick_size", "brightness", "brilliance",
	"bump_map", "bump_size", "bumps", "case", "caustics", "cells", "charset", "checker", "chr",
	"clipped_by", "clock", "clock_delta", "clock_on", "collect", "color_map", "colour_map",
	"component", "composite", "confidence", "conserve_energy", "contained_by",
	"control0", "control1", "coords", "count", "crackle", "crand", "cube", "cubic",
	"cubic_spline", "cubic_wave", "cutaway_textures", "cylindrical", "datetime", "debug",
	"declare", "default", "defined", "density", "density_file", "density_map", "dents",
	"deprecated", "df3", "difference", "dispersion", "dispersion_samples", "dist_exp",
	"distance", "double_illuminate", "eccentricity", "else", "elseif", "end",
	"error", "error_bound", "evaluate", "expand_thresholds", "exponent", "exterior", "extinction",
	"facets", "fade_color", "fade_colour", "falloff", "falloff_angle", "fclose", "file_exists",
	"filter", "final_clock", "final_frame", "fisheye", "flatness", "flip", "focal_point", "fog",
	"fog_alt", "fog_offset", "fog_type", "fopen", "for", "form", "frame_number", "frequency",
	"fresnel", "function", "gamma", "gather", "gif", "global_lights", "gradient", "granite", "gray",
	"gray_threshold", "height_field", "hexagon", "hf_gray_16", "hierarchy",
	"hypercomplex", "if", "ifdef", "iff", "ifndef", "image_map", "image_pattern",
	"importance", "include", "inside", "inside_point", "inside_vector", "interior",
	"interior_texture", "internal", "interpolate", "intersection", "intervals", "ior", "irid",
	"irid_wavelength", "isosurface", "jpeg", "julia", "julia_fractal", "lambda",
	"leopard", "light_group", "load_file", "local", "looks_like",
	"low_error_factor", "macro", "magnet", "major_radius", "mandel", "map_type", "marble",
	"material", "material_map", "max_extent", "max_gradient", "max_intersections",
	"max_iteration", "max_sample", "max_trace", "max_trace_level", "maximum_reuse", "media",
	"media_attenuation", "media_interaction", "merge", "mesh_camera", "metallic", "method",
	"metric", "min_extent", "minimum_reuse", "mm_per_unit", "mortar", "natural_spline",
	"nearest_count", "no_bump_scale", "no_radiosity",
	"noise_generator", "normal", "normal_map", "now", "number_of_waves", "octaves", "offset",
	"omega", "omnimax", "once", "onion", "orientation", "ovus", "panoramic",
	"parallel", "parametric", "pass_through", "pattern", "pgm", "phase", "phong", "phong_size",
	"photons", "pigment_map", "pigment_pattern", "planar", "png", "point_at", "poly", "poly_wave",
	"polynomial", "pot", "ppm", "precision", "precompute", "premultiplied", "pretrace_end",
	"pretrace_start", "prod", "projected_through", "pwr", "quadric",
	"quartic", "quaternion", "quick_color", "quick_colour", "quilted", "radial", "radiosity",
	"radius", "rainbow", "ramp_wave", "rand", "range", "ratio", "read", "reciprocal",
	"recursion_limit", "reflection", "reflection_exponent", "refraction", "render", "repeat",
	"rgbf", "rgbft", "rgbt", "ripples", "roughness", "samples", "save_file", "scallop_wave",
	"scattering", "seed", "sine_wave", "sint16be", "sint16le",
	"sint32be", "sint32le", "sint8", "size", "sky_sphere", "slice", "slope", "slope_map",
	"smooth", "solid", "spacing", "specular", "sphere_sweep", "spherical", "spiral1",
	"spiral2", "spline", "split_union", "spotlight", "spotted", "sqr", "square", "srgb", "srgbf",
	"srgbft", "srgbt", "statistics", "strength", "strlwr", "strupr",
	"substr", "subsurface", "sum", "superellipsoid", "switch", "sys", "t", "target",
	"text", "texture_list", "texture_map", "tga", "thickness", "threshold", "tiff", "tightness",
	"tile2", "tiles", "tiling", "tolerance", "toroidal", "trace", "translucency",
	"transmit", "triangle_wave", "triangular", "ttf", "turb_depth", "turbulence", "type", "u",
	"u_steps", "uint16be", "uint16le", "uint8", "ultra_wide_angle", "undef", "use_alpha",
	"use_color", "use_colour", "use_index", "utf8", "uv", "uv_indices", "uv_mapping",
	"uv_vectors", "v", "v_steps", "variance", "vstr",
	"vturbulence", "warning", "warp", "water_level", "waves", "while", "width", "wood",
	"wrinkles", "write", "xyz",
};

/* Directives, sorted by name. */
static const struct { const char *name; kw_directive dir; } directives[] = {
	{ "break", DIR_BREAK }, { "case", DIR_CASE }, { "debug", DIR_DEBUG },
	{ "declare", DIR_DECLARE }, { "default", DIR_UNSUPPORTED }, { "else", DIR_ELSE },
	{ "elseif", DIR_ELSEIF }, { "end", DIR_END }, { "error", DIR_ERROR },
	{ "fclose", DIR_UNSUPPORTED }, { "fopen", DIR_UNSUPPORTED }, { "for", DIR_FOR },
	{ "if", DIR_IF }, { "ifdef", DIR_IFDEF }, { "ifndef", DIR_IFNDEF },
	{ "include", DIR_INCLUDE }, { "local", DIR_LOCAL }, { "macro", DIR_MACRO },
	{ "range", DIR_RANGE }, { "read", DIR_UNSUPPORTED }, { "render", DIR_UNSUPPORTED },
	{ "statistics", DIR_UNSUPPORTED }, { "switch", DIR_SWITCH }, { "undef", DIR_UNDEF },
	{ "version", DIR_VERSION }, { "warning", DIR_WARNING }, { "while", DIR_WHILE },
	{ "write", DIR_UNSUPPORTED },
};

/* Names of the supported directives, for suggestions. */
static const char *const directive_names[] = {
	"break", "case", "debug", "declare", "else", "elseif", "end", "error", "for", "if", "ifdef",
	"ifndef", "include", "local", "macro", "range", "switch", "undef", "version", "warning", "while",
};

#define N_OF(a) (sizeof(a) / sizeof((a)[0]))

/* Compares name[0 .. len) with the NUL-terminated word. */
static int cmp_word(const char *name, size_t len, const char *word)
{
	int c = strncmp(name, word, len);
	if (c != 0)
		return c;
	return word[len] == '\0' ? 0 : -1;
}

/* Index of name[0 .. len) in the sorted words[0 .. n) (stride bytes apart), or -1. */
static long find_sorted(const char *name, size_t len, const void *words, size_t n, size_t stride)
{
	size_t lo = 0, hi = n;
	while (lo < hi) {
		size_t mid = (lo + hi) / 2;
		const char *w = *(const char *const *)((const char *)words + mid * stride);
		int c = cmp_word(name, len, w);
		if (c == 0)
			return (long)mid;
		if (c < 0)
			hi = mid;
		else
			lo = mid + 1;
	}
	return -1;
}

/* The keyword name[0 .. len): 1 with *out filled, or 0 when it is not one. */
int kw_find(const char *name, size_t len, kw_entry *out)
{
	long i = find_sorted(name, len, keywords, N_OF(keywords), sizeof keywords[0]);
	if (i >= 0) {
		*out = keywords[i];
		return 1;
	}
	i = find_sorted(name, len, unsupported, N_OF(unsupported), sizeof unsupported[0]);
	if (i >= 0) {
		*out = (kw_entry){ unsupported[i], TK_UNSUPPORTED, 0 };
		return 1;
	}
	return 0;
}

/* The directive name[0 .. len) (without '#'). */
kw_directive kw_find_directive(const char *name, size_t len)
{
	long i = find_sorted(name, len, directives, N_OF(directives), sizeof directives[0]);
	return i >= 0 ? directives[i].dir : DIR_UNKNOWN;
}

/* True when name is a directive's name (used without '#'). */
int kw_is_directive_name(const char *name)
{
	return find_sorted(name, strlen(name), directives, N_OF(directives), sizeof directives[0]) >= 0;
}

/* Every keyword of the language, for suggestions: their names into
 * out[0 ..), at most cap of them; returns how many. */
size_t kw_all(const char **out, size_t cap)
{
	size_t n = N_OF(keywords) < cap ? N_OF(keywords) : cap;
	for (size_t i = 0; i < n; i++)
		out[i] = keywords[i].name;
	return n;
}

/* Every directive name supported. */
const char *const *kw_directives(size_t *n)
{
	*n = N_OF(directive_names);
	return directive_names;
}

/* Words of the object modifiers, shared by several blocks. */
#define MODS "translate", "rotate", "scale", "matrix", "transform", "pigment", "finish", \
	"texture", "no_shadow", "no_image", "hollow", "no_reflection", "open", "tessellation"
#define OBJECTS "sphere", "box", "cylinder", "cone", "disc", "plane", "triangle", \
	"smooth_triangle", "polygon", "mesh", "mesh2", "union", "object", "light_source", \
	"polygon_light"
#define XFORMS "translate", "rotate", "scale", "matrix", "transform"

static const char *const top_words[] = { OBJECTS, "camera", "global_settings", "background" };
static const char *const camera_words[] = { "location", "look_at", "up", "right", "sky", "angle",
	"direction", "perspective", "orthographic", XFORMS };
static const char *const object_words[] = { MODS };
static const char *const union_words[] = { OBJECTS, MODS };
static const char *const mesh_words[] = { "triangle", "smooth_triangle", "file", MODS };
static const char *const mesh2_words[] = { "vertex_vectors", "normal_vectors", "face_indices",
	"normal_indices", MODS };
static const char *const light_words[] = { "area_light", "area_illumination", "adaptive", "jitter",
	"circular", "orient", "fade_distance", "fade_power", "two_sided", "shadowless", "color", "colour", "rgb", XFORMS };
static const char *const pigment_words[] = { "color", "colour", "rgb", XFORMS };
static const char *const finish_words[] = { "diffuse", "ambient", "albedo", "emission" };
static const char *const texture_words[] = { "pigment", "finish", XFORMS };
static const char *const transform_words[] = { XFORMS, "inverse" };
static const char *const global_words[] = { "assumed_gamma", "ambient_light", "tessellation" };

/* The words that may start an item inside the block opened after block_tok. */
const char *const *kw_block_words(int block_tok, size_t *n)
{
#define WORDS(a) (*n = N_OF(a), a)
	switch (block_tok) {
	case 0: return WORDS(top_words);
	case TK_CAMERA: return WORDS(camera_words);
	case TK_SPHERE: case TK_BOX: case TK_CYLINDER: case TK_CONE: case TK_DISC: case TK_PLANE:
	case TK_TRIANGLE: case TK_SMOOTH_TRIANGLE: case TK_POLYGON: case TK_OBJECT:
		return WORDS(object_words);
	case TK_UNION: return WORDS(union_words);
	case TK_MESH: return WORDS(mesh_words);
	case TK_MESH2: return WORDS(mesh2_words);
	case TK_LIGHT_SOURCE: case TK_POLYGON_LIGHT: return WORDS(light_words);
	case TK_PIGMENT: return WORDS(pigment_words);
	case TK_FINISH: return WORDS(finish_words);
	case TK_TEXTURE: return WORDS(texture_words);
	case TK_TRANSFORM: return WORDS(transform_words);
	case TK_GLOBAL_SETTINGS: return WORDS(global_words);
	default: *n = 0; return NULL;
	}
#undef WORDS
}

/* True when words[0 .. n) (stride bytes apart) are in strictly increasing order. */
static int sorted(const void *words, size_t n, size_t stride)
{
	for (size_t i = 1; i < n; i++) {
		const char *a = *(const char *const *)((const char *)words + (i - 1) * stride);
		const char *b = *(const char *const *)((const char *)words + i * stride);
		if (strcmp(a, b) >= 0)
			return 0;
	}
	return 1;
}

/* True when the keyword tables are sorted (checked by the tests). */
int kw_tables_sorted(void)
{
	return sorted(keywords, N_OF(keywords), sizeof keywords[0])
		&& sorted(unsupported, N_OF(unsupported), sizeof unsupported[0])
		&& sorted(directives, N_OF(directives), sizeof directives[0]);
}
