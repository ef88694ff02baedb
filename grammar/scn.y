/* scn.y: the grammar of the .scn scene language (POV-Ray's syntax).
 *
 * One parser type serves two purposes, chosen by the first token the token
 * layer (src/sdl_lex.c) hands it: START_SCENE parses a whole scene, the other
 * START_ tokens parse the argument of one directive (#declare, #if, ...).
 * Directives never reach the scene grammar: the token layer runs a nested
 * parser for each, so they may appear anywhere, as in POV-Ray.
 * Values are computed while parsing (no syntax tree): every action is one
 * call to a small constructor in src/sdl_*.c. */

%define api.pure full
%define api.prefix {scn_}
%define api.token.prefix {TK_}
%define api.location.type {diag_loc}
%define parse.error verbose
%locations
%expect 0
%param {struct sdl_state *P}

%code requires {
#include "diag.h"
#include "sdl_arr.h"
#include "sdl_obj.h"
#include "sdl_val.h"
struct sdl_state;
struct sym;
}

%code provides {
/* The token layer (sdl_lex.c) is the parser's scanner. */
int scn_lex(SCN_STYPE *lval, SCN_LTYPE *lloc, struct sdl_state *P);
/* Reports a syntax error (sdl_lex.c words it). */
void scn_error(SCN_LTYPE *lloc, struct sdl_state *P, const char *msg);
}

%code {
#include "sdl_build.h"
#include "sdl_lex.h"
#include "sdl_state.h"
#include "sdl_sym.h"
#include "tessellate.h"

/* Deeper nesting is an error ("nested too deeply"), not a crash. */
#define YYMAXDEPTH SDL_MAX_NESTING

/* A range from the first to the last symbol of a rule, in the first one's file. */
#define YYLLOC_DEFAULT(Cur, Rhs, N) do { \
	if (N) { \
		(Cur) = YYRHSLOC(Rhs, 1); \
		if (YYRHSLOC(Rhs, N).src == (Cur).src) { \
			(Cur).last_line = YYRHSLOC(Rhs, N).last_line; \
			(Cur).last_column = YYRHSLOC(Rhs, N).last_column; \
		} \
	} else { \
		(Cur) = YYRHSLOC(Rhs, 0); \
		(Cur).first_line = (Cur).last_line; \
		(Cur).first_column = (Cur).last_column; \
	} \
} while (0)

/* Hands the parser's unused lookahead back to the token layer. */
#define GIVE_BACK() do { if (yychar != TK_SCN_EMPTY) { lex_unread(P, yychar, &yylval, &yylloc); yyclearin; } } while (0)
}

%union {
	double num;
	const char *str;
	sdl_ident id;
	struct sym *name;
	int fn;
	sdl_value val;
	struct sdl_obj *obj;
	struct obj_list *list;
	struct obj_mods *mods;
	xf *xfm;
	sdl_tex tex;
	struct scene_camera *cam;
	struct sdl_array *arr;
	struct arr_list *alist;
	struct arr_subs *subs;
}

%destructor { obj_release($$); } <obj>
%destructor { obj_list_free($$); } <list>
%destructor { obj_mods_free($$); } <mods>
%destructor { free($$); } <xfm> <cam>
%destructor { arr_release($$); } <arr>
%destructor { arr_list_free($$); } <alist>
%destructor { arr_subs_free($$); } <subs>

%token <num> NUMBER "number" CONST "constant"
%token <val> VECTOR3 "vector"
%token <str> STRING "string"
%token <id> IDENT "identifier" CALL "call"
%token <fn> FUNC1 "function" FUNC2 "two-argument function" FUNCN "function of one or more arguments"
%token <str> UNSUPPORTED "unsupported keyword"
%token DIRECTIVE "directive" END_DIRECTIVE "end of directive"
%token START_SCENE START_DECLARE START_COND START_FOR START_STRING START_VERSION
%token START_IFDEF START_UNDEF START_MACRO START_ARGS START_VALUE START_RANGE
%token LE "<=" GE ">=" NE "!="

%token CAMERA "camera" LOCATION "location" LOOK_AT "look_at" UP "up" RIGHT "right"
%token SKY "sky" ANGLE "angle" DIRECTION "direction" PERSPECTIVE "perspective"
%token ORTHOGRAPHIC "orthographic"
%token LIGHT_SOURCE "light_source" AREA_LIGHT "area_light" ADAPTIVE "adaptive"
%token JITTER "jitter" CIRCULAR "circular" ORIENT "orient" FADE_DISTANCE "fade_distance"
%token FADE_POWER "fade_power" POLYGON_LIGHT "polygon_light" TWO_SIDED "two_sided"
%token SPHERE "sphere" BOX "box" CYLINDER "cylinder" CONE "cone" DISC "disc"
%token PLANE "plane" TRIANGLE "triangle" SMOOTH_TRIANGLE "smooth_triangle"
%token TORUS "torus" LATHE "lathe" SOR "sor" PRISM "prism" STURM "sturm"
%token LINEAR_SPLINE "linear_spline" QUADRATIC_SPLINE "quadratic_spline" CUBIC_SPLINE "cubic_spline"
%token BEZIER_SPLINE "bezier_spline" LINEAR_SWEEP "linear_sweep" CONIC_SWEEP "conic_sweep"
%token POLYGON "polygon" MESH "mesh" MESH2 "mesh2" UNION "union" OBJECT "object"
%token VERTEX_VECTORS "vertex_vectors" NORMAL_VECTORS "normal_vectors"
%token FACE_INDICES "face_indices" NORMAL_INDICES "normal_indices" FILE_KW "file"
%token TRANSLATE "translate" ROTATE "rotate" SCALE "scale" MATRIX "matrix"
%token TRANSFORM "transform" INVERSE "inverse"
%token PIGMENT "pigment" FINISH "finish" TEXTURE "texture" COLOR "color"
%token RGB "rgb" RED "red" GREEN "green" BLUE "blue" DIFFUSE "diffuse" AMBIENT "ambient" ALBEDO "albedo"
%token NO_SHADOW "no_shadow" OPEN "open" TESSELLATION "tessellation"
%token NO_IMAGE "no_image" HOLLOW "hollow" NO_REFLECTION "no_reflection"
%token AREA_ILLUMINATION "area_illumination" SHADOWLESS "shadowless" EMISSION "emission"
%token GLOBAL_SETTINGS "global_settings" ASSUMED_GAMMA "assumed_gamma"
%token AMBIENT_LIGHT "ambient_light" BACKGROUND "background"
%token X "x" Y "y" Z "z" MIN "min" MAX "max" CONCAT "concat" STR "str"
%token ARRAY "array" DIMENSIONS "dimensions" DIMENSION_SIZE "dimension_size"
%token SELECT "select" VAXIS_ROTATE "vaxis_rotate"

%right '?' ':'
%left '|'
%left '&'
%left '=' NE '<' LE '>' GE
%left '+' '-'
%left '*' '/'
%precedence UNARY
%precedence RED GREEN BLUE
%precedence '.'

%type <val> expr aexpr vcomps min_args max_args bit_args sexpr cat_args cparts named_colour
%type <obj> object shape mesh_tris m2_body children
%type <list> points faces mlist
%type <mods> mods light_mods
%type <xfm> xform xf_items
%type <fn> sweep_opts opt_semi
%type <tex> pigment finish texture pig_body pig_mods fin_items tex_items
%type <cam> cam_items cam_named
%type <arr> array
%type <alist> ainit aitems aitem
%type <subs> subs elem_subs
%type <name> decl_name

%%

/* After the start symbol the parser still reads an end of input, which the
 * token layer hands out at once (lex_done); a lookahead read before is given
 * back to be read again by the enclosing parser. */
start: directive                          { GIVE_BACK(); lex_done(P); } ;

directive
	: START_SCENE scene
	| START_DECLARE decl_name '=' expr opt_semi { lex_declare_end(P, &$4, &@4, $5); sym_declare_value(P, $2, &@2, &$4, &@4); }
	| START_DECLARE decl_name '=' object        { sym_declare_object(P, $2, &@2, $4); }
	| START_DECLARE decl_name '=' pigment       { sym_declare_texture(P, $2, &@2, &$4, VAL_PIGMENT); }
	| START_DECLARE decl_name '=' finish        { sym_declare_texture(P, $2, &@2, &$4, VAL_FINISH); }
	| START_DECLARE decl_name '=' texture       { sym_declare_texture(P, $2, &@2, &$4, VAL_TEXTURE); }
	| START_DECLARE decl_name '=' TRANSFORM '{' xf_items '}' { sym_declare_transform(P, $2, &@2, $6); }
	| START_DECLARE decl_name '=' CAMERA '{' cam_items '}' { sym_declare_camera(P, $2, &@2, $6); }
	| START_DECLARE decl_name '=' CAMERA '{' cam_named '}' { sym_declare_camera(P, $2, &@2, $6); }
	| START_DECLARE decl_name '=' array opt_semi { sym_declare_array(P, $2, &@2, $4); }
	| START_DECLARE decl_name elem_subs '=' expr opt_semi { lex_declare_end(P, &$5, &@5, $6); arr_set_value(P, $2, $3, &$5, &@2); }
	| START_DECLARE decl_name elem_subs '=' object   { arr_set_object(P, $2, $3, $5, &@2); }
	| START_DECLARE decl_name elem_subs '=' pigment  { arr_set_texture(P, $2, $3, &$5, VAL_PIGMENT, &@2); }
	| START_DECLARE decl_name elem_subs '=' finish   { arr_set_texture(P, $2, $3, &$5, VAL_FINISH, &@2); }
	| START_DECLARE decl_name elem_subs '=' texture  { arr_set_texture(P, $2, $3, &$5, VAL_TEXTURE, &@2); }
	| START_COND '(' expr ')'               { lex_condition(P, &$3, &@3); }
	| START_VALUE '(' expr ')'              { lex_value(P, &$3, &@3); }
	| START_RANGE '(' expr ',' expr ')'     { lex_range(P, &$3, &@3, &$5, &@5); }
	| START_IFDEF '(' IDENT ')'             { lex_ifdef(P, $3.sym); }
	| START_IFDEF '(' IDENT subs ')'        { lex_ifdef_element(P, $3.sym, $4, &@3); }
	| START_UNDEF IDENT                     { sym_undef(P, $2.sym, &@2); }
	| START_FOR '(' IDENT ',' expr ',' expr ')' { lex_for(P, $3.sym, &@3, &$5, &@5, &$7, &@7, NULL, NULL); }
	| START_FOR '(' IDENT ',' expr ',' expr ',' expr ')' { lex_for(P, $3.sym, &@3, &$5, &@5, &$7, &@7, &$9, &@9); }
	| START_STRING sexpr                    { lex_string_arg(P, &$2, &@2); }
	| START_VERSION expr opt_semi           { lex_version(P, &$2, &@2, $3); }
	| START_MACRO IDENT '(' ')'             { lex_macro_header(P, $2.sym, &@2); }
	| START_MACRO IDENT '(' mparams ')'     { lex_macro_header(P, $2.sym, &@2); }
	| START_ARGS '(' ')'
	| START_ARGS '(' margs ')'
	;

/* Arrays: array[N][M]... with an initialiser { ... } or without, and the
 * indices of an element. */
array
	: ARRAY subs                            { $$ = arr_new(P, $2, &@1); }
	| ARRAY subs ainit                      { $$ = arr_init(P, arr_new(P, $2, &@1), $3, &@3); }
	;

subs
	: '[' expr ']'                          { $$ = arr_subs_add(P, NULL, &$2, &@2); }
	| subs '[' expr ']'                     { $$ = arr_subs_add(P, $1, &$3, &@3); }
	;

ainit: '{' aitems '}'                       { $$ = $2; } ;

aitems
	: aitem
	| aitems ',' aitem                      { $$ = arr_list_join(P, $1, $3); }
	;

aitem
	: expr                                  { $$ = arr_item_value(P, &$1, &@1); }
	| object                                { $$ = arr_item_object(P, $1, &@1); }
	| pigment                               { $$ = arr_item_texture(P, &$1, VAL_PIGMENT, &@1); }
	| finish                                { $$ = arr_item_texture(P, &$1, VAL_FINISH, &@1); }
	| texture                               { $$ = arr_item_texture(P, &$1, VAL_TEXTURE, &@1); }
	| ainit                                 { $$ = arr_item_list(P, $1, &@1); }
	;

/* The parameters of a #macro, and the arguments of a call. */
mparams: mparam | mparams ',' mparam ;

mparam
	: IDENT                                 { lex_macro_param(P, $1.sym, &@1); }
	| IDENT IDENT                           { lex_macro_param2(P, $1.sym, &@1, $2.sym, &@2); }
	;

margs: marg | margs ',' marg ;

marg
	: expr                                  { lex_arg_value(P, &$1, &@1); }
	| object                                { lex_arg_object(P, $1, &@1); }
	| pigment                               { lex_arg_texture(P, &$1, VAL_PIGMENT, &@1); }
	| finish                                { lex_arg_texture(P, &$1, VAL_FINISH, &@1); }
	| texture                               { lex_arg_texture(P, &$1, VAL_TEXTURE, &@1); }
	;

/* The name a #declare or #local binds, noted for when its value fails to
 * parse; not when it sets an element of an array, which stays as it was. */
decl_name: IDENT                          { $$ = lex_declaring(P, $1.sym); } ;
elem_subs: subs                           { $$ = $1; lex_declaring(P, NULL); } ;

/* 1 when the ';' is there. */
opt_semi: %empty { $$ = 0; } | ';' { $$ = 1; } ;
opt_comma: %empty | ',' ;

scene
	: %empty
	| scene item                            { lex_item_done(P); }
	;

item
	: object                                { build_add_object(P, $1); }
	| CALL                                  { build_add_object(P, obj_call(P, $1.sym, &@1)); }
	| IDENT                                 { sdl_obj *o; if (!obj_bare_named(P, val_ident_ref(&$1), &@1, &o)) { scn_error(&@1, P, "syntax error, unexpected identifier"); YYERROR; } build_add_object(P, o); }
	| CAMERA '{' cam_items '}'              { build_camera(P, $3, &@1); }
	| CAMERA '{' cam_named '}'              { build_camera(P, $3, &@1); }
	| GLOBAL_SETTINGS '{' gs_items '}'
	| BACKGROUND '{' expr '}'               { build_background(P, &$3, &@3); }
	| error
	;

gs_items
	: %empty
	| gs_items ASSUMED_GAMMA expr           { build_assumed_gamma(P, &$3, &@3); }
	| gs_items AMBIENT_LIGHT expr           { build_ambient_light(P, &$3, &@3); }
	| gs_items TESSELLATION expr            { build_tessellation(P, &$3, &@3); }
	| gs_items error
	;

cam_items
	: %empty                                { $$ = build_camera_new(P); }
	| cam_items PERSPECTIVE                 { $$ = build_camera_type(P, $1, false); }
	| cam_items ORTHOGRAPHIC                { $$ = build_camera_type(P, $1, true); }
	| cam_items LOCATION expr               { $$ = build_camera_set(P, $1, SCENE_CAM_LOCATION, &$3, &@3); }
	| cam_items LOOK_AT expr                { $$ = build_camera_set(P, $1, SCENE_CAM_LOOK_AT, &$3, &@3); }
	| cam_items UP expr                     { $$ = build_camera_set(P, $1, SCENE_CAM_UP, &$3, &@3); }
	| cam_items RIGHT expr                  { $$ = build_camera_set(P, $1, SCENE_CAM_RIGHT, &$3, &@3); }
	| cam_items SKY expr                    { $$ = build_camera_set(P, $1, SCENE_CAM_SKY, &$3, &@3); }
	| cam_items ANGLE expr                  { $$ = build_camera_set(P, $1, SCENE_CAM_ANGLE, &$3, &@3); }
	| cam_items DIRECTION expr              { $$ = build_camera_set(P, $1, SCENE_CAM_DIRECTION, &$3, &@3); }
	| cam_items xform                       { $$ = build_camera_transform(P, $1, $2); }
	| cam_items error                       { $$ = build_camera_drop(P, $1); }
	;

/* A declared camera, then only transforms (as in POV-Ray 3.5 and later). */
cam_named
	: IDENT                                 { $$ = build_camera_named(P, build_camera_new(P), val_ident_ref(&$1), &@1); }
	| cam_named xform                       { $$ = build_camera_transform(P, $1, $2); }
	| cam_named error                       { $$ = build_camera_drop(P, $1); }
	;

/* Objects */

object
	: shape
	| LIGHT_SOURCE '{' expr ',' expr light_mods '}'   { $$ = obj_light(P, &$3, &@3, &$5, &@5, $6, &@1); }
	| LIGHT_SOURCE '{' expr COLOR aexpr light_mods '}' { $$ = obj_light_coloured(P, &$3, &@3, &$5, &@5, $6, &@1); }
	| LIGHT_SOURCE '{' expr RGB aexpr light_mods '}'   { $5 = val_rgb(P, &$5, &@5); $$ = obj_light_coloured(P, &$3, &@3, &$5, &@5, $6, &@1); }
	| LIGHT_SOURCE '{' expr named_colour light_mods '}' { $$ = obj_light_coloured(P, &$3, &@3, &$4, &@4, $5, &@1); }
	| LIGHT_SOURCE '{' expr light_mods '}'   { $$ = obj_light_named(P, &$3, &@3, $4, &@1); }
	| POLYGON_LIGHT '{' expr points light_mods '}'    { $$ = obj_polygon_light(P, &$3, &@3, $4, NULL, NULL, $5, &@1); }
	| POLYGON_LIGHT '{' expr points COLOR aexpr light_mods '}' { $$ = obj_polygon_light(P, &$3, &@3, $4, &$6, &@6, $7, &@1); }
	| POLYGON_LIGHT '{' expr points RGB aexpr light_mods '}' { $6 = val_rgb(P, &$6, &@6); $$ = obj_polygon_light(P, &$3, &@3, $4, &$6, &@6, $7, &@1); }
	;

shape
	: SPHERE '{' expr ',' expr mods '}'     { $$ = obj_shape(P, OBJ_SPHERE, (sdl_value[]){ $3, $5 }, (diag_loc[]){ @3, @5 }, $6, &@1); }
	| BOX '{' expr ',' expr mods '}'        { $$ = obj_shape(P, OBJ_BOX, (sdl_value[]){ $3, $5 }, (diag_loc[]){ @3, @5 }, $6, &@1); }
	| CYLINDER '{' expr ',' expr ',' expr mods '}' { $$ = obj_shape(P, OBJ_CYLINDER, (sdl_value[]){ $3, $5, $7 }, (diag_loc[]){ @3, @5, @7 }, $8, &@1); }
	| CONE '{' expr ',' expr ',' expr ',' expr mods '}' { $$ = obj_shape(P, OBJ_CONE, (sdl_value[]){ $3, $5, $7, $9 }, (diag_loc[]){ @3, @5, @7, @9 }, $10, &@1); }
	| DISC '{' expr ',' expr ',' expr mods '}' { $$ = obj_shape(P, OBJ_DISC, (sdl_value[]){ $3, $5, $7, val_num(0) }, (diag_loc[]){ @3, @5, @7, @7 }, $8, &@1); }
	| DISC '{' expr ',' expr ',' expr ',' expr mods '}' { $$ = obj_shape(P, OBJ_DISC, (sdl_value[]){ $3, $5, $7, $9 }, (diag_loc[]){ @3, @5, @7, @9 }, $10, &@1); }
	| PLANE '{' expr ',' expr mods '}'      { $$ = obj_shape(P, OBJ_PLANE, (sdl_value[]){ $3, $5 }, (diag_loc[]){ @3, @5 }, $6, &@1); }
	| TRIANGLE '{' expr ',' expr ',' expr mods '}' { $$ = obj_shape(P, OBJ_TRIANGLE, (sdl_value[]){ $3, $5, $7 }, (diag_loc[]){ @3, @5, @7 }, $8, &@1); }
	| SMOOTH_TRIANGLE '{' expr ',' expr ',' expr ',' expr ',' expr ',' expr mods '}' { $$ = obj_shape(P, OBJ_SMOOTH_TRIANGLE, (sdl_value[]){ $3, $5, $7, $9, $11, $13 }, (diag_loc[]){ @3, @5, @7, @9, @11, @13 }, $14, &@1); }
	| POLYGON '{' expr points mods '}'      { $$ = obj_polygon(P, &$3, &@3, $4, $5, &@1); }
	| TORUS '{' expr ',' expr mods '}'      { $$ = obj_shape(P, OBJ_TORUS, (sdl_value[]){ $3, $5 }, (diag_loc[]){ @3, @5 }, $6, &@1); }
	| LATHE '{' sweep_opts expr points mods '}' { $$ = obj_sweep(P, OBJ_LATHE, $3, &@3, NULL, NULL, &$4, &@4, $5, $6, &@1); }
	| SOR '{' expr points mods '}'          { $$ = obj_sweep(P, OBJ_SOR, 0, &@1, NULL, NULL, &$3, &@3, $4, $5, &@1); }
	| PRISM '{' sweep_opts expr ',' expr ',' expr points mods '}' { $$ = obj_sweep(P, OBJ_PRISM, $3, &@3, (sdl_value[]){ $4, $6 }, (diag_loc[]){ @4, @6 }, &$8, &@8, $9, $10, &@1); }
	| MESH '{' mesh_tris mods '}'           { $$ = obj_finish(P, obj_mesh_done(P, $3), $4); }
	| MESH '{' FILE_KW sexpr mods '}'       { $$ = obj_finish(P, obj_mesh_file(P, &$4, &@4, &@1), $5); }
	| MESH2 '{' m2_body mods '}'            { $$ = obj_finish(P, obj_mesh2_done(P, $3), $4); }
	| UNION '{' children mods '}'           { $$ = obj_finish(P, $3, $4); }
	| OBJECT '{' IDENT mods '}'             { $$ = obj_finish(P, obj_ref_named(P, val_ident_ref(&$3), &@3, &@1), $4); }
	| OBJECT '{' IDENT subs mods '}'        { $$ = obj_finish(P, arr_object(P, val_ident_ref(&$3), $4, &@3, &@1), $5); }
	| OBJECT '{' object mods '}'            { $$ = obj_finish(P, obj_ref(P, $3, &@1), $4); }
	| OBJECT '{' CALL mods '}'              { $$ = obj_finish(P, obj_call(P, $3.sym, &@3), $4); }
	;

/* The spline and sweep keywords before the numbers of a lathe or prism. */
sweep_opts
	: %empty                                { $$ = 0; }
	| sweep_opts LINEAR_SPLINE              { $$ = obj_sweep_opt($1, 1 + TESS_LINEAR_SPLINE); }
	| sweep_opts QUADRATIC_SPLINE           { $$ = obj_sweep_opt($1, 1 + TESS_QUADRATIC_SPLINE); }
	| sweep_opts CUBIC_SPLINE               { $$ = obj_sweep_opt($1, 1 + TESS_CUBIC_SPLINE); }
	| sweep_opts BEZIER_SPLINE              { $$ = obj_sweep_opt($1, 1 + TESS_BEZIER_SPLINE); }
	| sweep_opts LINEAR_SWEEP               { $$ = obj_sweep_opt($1, OBJ_SWEEP_LINEAR); }
	| sweep_opts CONIC_SWEEP                { $$ = obj_sweep_opt($1, OBJ_SWEEP_CONIC); }
	;

/* A list of comma-separated vectors after a leading count or value: ", v1, v2, ..." */
points
	: %empty                                { $$ = obj_list_new(P, OBJ_LIST_POINTS); }
	| points ',' expr                       { $$ = obj_list_add(P, $1, &$3, &@3); }
	;

faces
	: %empty                                { $$ = obj_list_new(P, OBJ_LIST_FACES); }
	| faces ',' expr                        { $$ = obj_list_add(P, $1, &$3, &@3); }
	;

mesh_tris
	: %empty                                { $$ = obj_mesh_new(P, "mesh", &@$); }
	| mesh_tris TRIANGLE '{' expr ',' expr ',' expr '}' { $$ = obj_mesh_triangle(P, $1, (sdl_value[]){ $4, $6, $8 }, (diag_loc[]){ @4, @6, @8 }, false); }
	| mesh_tris SMOOTH_TRIANGLE '{' expr ',' expr ',' expr ',' expr ',' expr ',' expr '}' { $$ = obj_mesh_triangle(P, $1, (sdl_value[]){ $4, $6, $8, $10, $12, $14 }, (diag_loc[]){ @4, @6, @8, @10, @12, @14 }, true); }
	;

m2_body
	: %empty                                { $$ = obj_mesh_new(P, "mesh2", &@$); }
	| m2_body VERTEX_VECTORS '{' expr points opt_comma '}' { $$ = obj_mesh2_section(P, $1, OBJ_M2_VERTICES, &$4, &@4, $5, &@2); }
	| m2_body NORMAL_VECTORS '{' expr points opt_comma '}' { $$ = obj_mesh2_section(P, $1, OBJ_M2_NORMALS, &$4, &@4, $5, &@2); }
	| m2_body FACE_INDICES '{' expr faces opt_comma '}'   { $$ = obj_mesh2_section(P, $1, OBJ_M2_FACES, &$4, &@4, $5, &@2); }
	| m2_body NORMAL_INDICES '{' expr faces opt_comma '}' { $$ = obj_mesh2_section(P, $1, OBJ_M2_NORMAL_INDICES, &$4, &@4, $5, &@2); }
	;

children
	: %empty                                { $$ = obj_union_new(P, &@$); }
	| children object                       { $$ = obj_union_add(P, $1, $2); lex_item_done(P); }
	| children CALL                         { $$ = obj_union_add(P, $1, obj_call(P, $2.sym, &@2)); }
	| children IDENT                        { sdl_obj *o; if (!obj_bare_named(P, val_ident_ref(&$2), &@2, &o)) { scn_error(&@2, P, "syntax error, unexpected identifier"); obj_release($1); YYERROR; } $$ = obj_union_add(P, $1, o); lex_item_done(P); }
	;

mods
	: %empty                                { $$ = NULL; }
	| mods xform                            { $$ = obj_mods_transform(P, $1, $2); }
	| mods pigment                          { $$ = obj_mods_texture(P, $1, &$2); }
	| mods finish                           { $$ = obj_mods_texture(P, $1, &$2); }
	| mods texture                          { $$ = obj_mods_texture(P, $1, &$2); }
	| mods NO_SHADOW                        { $$ = obj_mods_flag(P, $1, OBJ_MOD_NO_SHADOW, &@2); }
	| mods NO_IMAGE                         { $$ = obj_mods_bool(P, $1, OBJ_MOD_NO_IMAGE, NULL, &@2); }
	| mods NO_IMAGE aexpr                   { $$ = obj_mods_bool(P, $1, OBJ_MOD_NO_IMAGE, &$3, &@3); }
	| mods HOLLOW                           { $$ = obj_mods_bool(P, $1, OBJ_MOD_HOLLOW, NULL, &@2); }
	| mods HOLLOW aexpr                     { $$ = obj_mods_bool(P, $1, OBJ_MOD_HOLLOW, &$3, &@3); }
	| mods NO_REFLECTION                    { $$ = obj_mods_bool(P, $1, OBJ_MOD_NO_REFLECTION, NULL, &@2); }
	| mods NO_REFLECTION aexpr              { $$ = obj_mods_bool(P, $1, OBJ_MOD_NO_REFLECTION, &$3, &@3); }
	| mods OPEN                             { $$ = obj_mods_flag(P, $1, OBJ_MOD_OPEN, &@2); }
	| mods STURM                            { $$ = obj_mods_flag(P, $1, OBJ_MOD_STURM, &@2); }
	| mods TESSELLATION expr                { $$ = obj_mods_number(P, $1, OBJ_MOD_TESSELLATION, &$3, &@3); }
	| mods error                            { $$ = $1; }
	;

light_mods
	: %empty                                { $$ = NULL; }
	| light_mods xform                      { $$ = obj_mods_transform(P, $1, $2); }
	| light_mods AREA_LIGHT expr ',' expr ',' expr ',' expr { $$ = obj_mods_area(P, $1, (sdl_value[]){ $3, $5, $7, $9 }, (diag_loc[]){ @3, @5, @7, @9 }, &@2); }
	| light_mods ADAPTIVE expr              { $$ = obj_mods_number(P, $1, OBJ_MOD_ADAPTIVE, &$3, &@3); }
	| light_mods FADE_DISTANCE expr         { $$ = obj_mods_number(P, $1, OBJ_MOD_FADE_DISTANCE, &$3, &@3); }
	| light_mods FADE_POWER expr            { $$ = obj_mods_number(P, $1, OBJ_MOD_FADE_POWER, &$3, &@3); }
	| light_mods JITTER                     { $$ = obj_mods_flag(P, $1, OBJ_MOD_JITTER, &@2); }
	| light_mods CIRCULAR                   { $$ = obj_mods_flag(P, $1, OBJ_MOD_CIRCULAR, &@2); }
	| light_mods ORIENT                     { $$ = obj_mods_flag(P, $1, OBJ_MOD_ORIENT, &@2); }
	| light_mods TWO_SIDED                  { $$ = obj_mods_flag(P, $1, OBJ_MOD_TWO_SIDED, &@2); }
	| light_mods SHADOWLESS                 { $$ = obj_mods_flag(P, $1, OBJ_MOD_SHADOWLESS, &@2); }
	| light_mods AREA_ILLUMINATION          { $$ = obj_mods_area_illumination(P, $1, NULL, &@2); }
	| light_mods AREA_ILLUMINATION aexpr    { $$ = obj_mods_area_illumination(P, $1, &$3, &@2); }
	| light_mods NO_SHADOW                  { $$ = obj_mods_light_object(P, $1, OBJ_MOD_NO_SHADOW, &@2, NULL, NULL); }
	| light_mods NO_IMAGE                   { $$ = obj_mods_light_object(P, $1, OBJ_MOD_NO_IMAGE, &@2, NULL, NULL); }
	| light_mods NO_IMAGE aexpr             { $$ = obj_mods_light_object(P, $1, OBJ_MOD_NO_IMAGE, &@2, &$3, &@3); }
	| light_mods HOLLOW                     { $$ = obj_mods_light_object(P, $1, OBJ_MOD_HOLLOW, &@2, NULL, NULL); }
	| light_mods HOLLOW aexpr               { $$ = obj_mods_light_object(P, $1, OBJ_MOD_HOLLOW, &@2, &$3, &@3); }
	| light_mods NO_REFLECTION              { $$ = obj_mods_light_object(P, $1, OBJ_MOD_NO_REFLECTION, &@2, NULL, NULL); }
	| light_mods NO_REFLECTION aexpr        { $$ = obj_mods_light_object(P, $1, OBJ_MOD_NO_REFLECTION, &@2, &$3, &@3); }
	| light_mods pigment                    { $$ = obj_mods_light_object(P, $1, OBJ_MOD_PIGMENT, &@2, NULL, NULL); }
	| light_mods finish                     { $$ = obj_mods_light_object(P, $1, OBJ_MOD_FINISH, &@2, NULL, NULL); }
	| light_mods texture                    { $$ = obj_mods_light_object(P, $1, OBJ_MOD_TEXTURE, &@2, NULL, NULL); }
	| light_mods error                      { $$ = $1; }
	;

/* Transforms */

xform
	: TRANSLATE expr                        { $$ = val_translate(P, &$2, &@2); }
	| ROTATE expr                           { $$ = val_rotate(P, &$2, &@2); }
	| SCALE expr                            { $$ = val_scale(P, &$2, &@2); }
	| MATRIX '<' mlist '>'                  { $$ = val_matrix(P, $3, &@3); }
	| TRANSFORM IDENT                       { $$ = val_transform_named(P, val_ident_ref(&$2), &@2); }
	| TRANSFORM '{' xf_items '}'            { $$ = $3; }
	;

xf_items
	: %empty                                { $$ = val_transform_new(P); }
	| xf_items xform                        { $$ = val_transform_then(P, $1, $2); }
	| xf_items IDENT                        { $$ = val_transform_then(P, $1, val_transform_named(P, val_ident_ref(&$2), &@2)); }
	| xf_items INVERSE                      { $$ = val_transform_invert(P, $1, &@2); }
	;

mlist
	: aexpr                                 { $$ = obj_list_add(P, obj_list_new(P, OBJ_LIST_NUMBERS), &$1, &@1); }
	| mlist ',' aexpr                       { $$ = obj_list_add(P, $1, &$3, &@3); }
	;

/* Textures */

pigment: PIGMENT '{' pig_body '}'           { $$ = $3; } ;

pig_body
	: pig_mods
	| expr pig_mods                         { $$ = val_pigment(P, &$1, &@1); }
	;

/* Transforms of a pigment have no effect on a uniform colour. */
pig_mods
	: %empty                                { $$ = val_texture_none(); }
	| pig_mods xform                        { $$ = $1; free($2); }
	| pig_mods error                        { $$ = $1; }
	;

finish: FINISH '{' fin_items '}'            { $$ = $3; } ;

fin_items
	: %empty                                { $$ = val_texture_none(); }
	| fin_items IDENT                       { $$ = val_texture_merge($1, val_texture_whole(val_texture_named(P, val_ident_ref(&$2), &@2, VAL_FINISH), TEX_FINISH)); }
	| fin_items IDENT subs                  { $$ = val_texture_merge($1, val_texture_whole(arr_texture(P, val_ident_ref(&$2), $3, &@2, VAL_FINISH), TEX_FINISH)); }
	| fin_items DIFFUSE expr                { $$ = val_finish_number(P, $1, TEX_DIFFUSE, &$3, &@3); }
	/* POV-Ray 3.7's albedo scales diffuse by (brilliance + 1) / 2: 1 at brilliance 1. */
	| fin_items DIFFUSE ALBEDO expr         { $$ = val_finish_number(P, $1, TEX_DIFFUSE, &$4, &@4); }
	| fin_items AMBIENT expr                { $$ = val_finish_number(P, $1, TEX_AMBIENT, &$3, &@3); }
	| fin_items EMISSION expr               { $$ = val_finish_emission(P, $1, &$3, &@3); }
	| fin_items error                       { $$ = $1; }
	;

/* As in POV-Ray, a texture is whole: what it leaves out is the default's, so
 * that on an object it replaces the object's texture (a pigment or a finish
 * changes only its part); so is a declared finish, within a finish. */
texture: TEXTURE '{' tex_items '}'          { $$ = val_texture_whole($3, TEX_ALL); } ;

tex_items
	: %empty                                { $$ = val_texture_none(); }
	| tex_items IDENT                       { $$ = val_texture_merge($1, val_texture_named(P, val_ident_ref(&$2), &@2, VAL_TEXTURE)); }
	| tex_items IDENT subs                  { $$ = val_texture_merge($1, arr_texture(P, val_ident_ref(&$2), $3, &@2, VAL_TEXTURE)); }
	| tex_items pigment                     { $$ = val_texture_merge($1, $2); }
	| tex_items finish                      { $$ = val_texture_merge($1, $2); }
	| tex_items xform                       { $$ = $1; free($2); }
	| tex_items error                       { $$ = $1; }
	;

/* Expressions: expr is any value; aexpr has no comparison or logic at its top
 * level, so that '<' and '>' of a vector are not read as comparisons. */

expr
	: aexpr
	| expr '?' expr ':' expr                { $$ = val_choose(P, &$1, &@1, &$3, &$5); }
	| expr '|' expr                         { $$ = val_binary(P, '|', &$1, &$3, &@2); }
	| expr '&' expr                         { $$ = val_binary(P, '&', &$1, &$3, &@2); }
	| expr '=' expr                         { $$ = val_binary(P, '=', &$1, &$3, &@2); }
	| expr NE expr                          { $$ = val_binary(P, TK_NE, &$1, &$3, &@2); }
	| expr '<' expr                         { $$ = val_binary(P, '<', &$1, &$3, &@2); }
	| expr LE expr                          { $$ = val_binary(P, TK_LE, &$1, &$3, &@2); }
	| expr '>' expr                         { $$ = val_binary(P, '>', &$1, &$3, &@2); }
	| expr GE expr                          { $$ = val_binary(P, TK_GE, &$1, &$3, &@2); }
	;

aexpr
	: NUMBER                                { $$ = val_literal($1); }
	| VECTOR3                               { $$ = $1; }
	| CONST                                 { $$ = val_num($1); }
	| X                                     { $$ = val_vec(1, 0, 0); }
	| Y                                     { $$ = val_vec(0, 1, 0); }
	| Z                                     { $$ = val_vec(0, 0, 1); }
	| STRING                                { $$ = val_string($1); }
	| IDENT                                 { $$ = val_ident(P, &$1, &@1); }
	| IDENT subs                            { $$ = arr_get(P, val_ident_ref(&$1), $2, &@$); }
	| CALL                                  { $$ = val_unknown_call(P, $1.sym, &@1); }
	| DIMENSIONS '(' IDENT ')'              { $$ = arr_dimensions(P, val_ident_ref(&$3), &@3); }
	| DIMENSION_SIZE '(' IDENT ',' expr ')' { $$ = arr_dimension_size(P, val_ident_ref(&$3), &@3, &$5, &@5); }
	| '(' expr ')'                          { $$ = $2; }
	| '<' vcomps '>'                        { $$ = $2; }
	| aexpr '+' aexpr                       { $$ = val_binary(P, '+', &$1, &$3, &@2); }
	| aexpr '-' aexpr                       { $$ = val_binary(P, '-', &$1, &$3, &@2); }
	| aexpr '*' aexpr                       { $$ = val_binary(P, '*', &$1, &$3, &@2); }
	| aexpr '/' aexpr                       { $$ = val_binary(P, '/', &$1, &$3, &@2); }
	| '-' aexpr %prec UNARY                 { $$ = val_unary(P, '-', &$2, &@1); }
	| '+' aexpr %prec UNARY                 { $$ = val_unary(P, '+', &$2, &@1); }
	| '!' aexpr %prec UNARY                 { $$ = val_unary(P, '!', &$2, &@1); }
	| RGB aexpr %prec UNARY                 { $$ = val_rgb(P, &$2, &@2); }
	| COLOR aexpr %prec UNARY               { $$ = val_colour(P, &$2, &@2); }
	| COLOR cparts %prec UNARY              { $$ = $2; }
	| aexpr '.' X                           { $$ = val_component(P, &$1, 0, &@3); }
	| aexpr '.' Y                           { $$ = val_component(P, &$1, 1, &@3); }
	| aexpr '.' Z                           { $$ = val_component(P, &$1, 2, &@3); }
	| aexpr '.' RED                         { $$ = val_component(P, &$1, 0, &@3); }
	| aexpr '.' GREEN                       { $$ = val_component(P, &$1, 1, &@3); }
	| aexpr '.' BLUE                        { $$ = val_component(P, &$1, 2, &@3); }
	| FUNC1 '(' expr ')'                    { $$ = val_call(P, $1, &$3, NULL, &@1, &@3, NULL); }
	| FUNC2 '(' expr ',' expr ')'           { $$ = val_call(P, $1, &$3, &$5, &@1, &@3, &@5); }
	| FUNCN '(' bit_args ')'                { $$ = $3; }
	| VAXIS_ROTATE '(' expr ',' expr ',' expr ')' { $$ = val_axis_rotate(P, &$3, &$5, &$7, (diag_loc[]){ @3, @5, @7 }); }
	| SELECT '(' expr ',' expr ',' expr ')' { $$ = val_select(P, &$3, &$5, &$7, NULL, (diag_loc[]){ @3, @5, @7, @7 }); }
	| SELECT '(' expr ',' expr ',' expr ',' expr ')' { $$ = val_select(P, &$3, &$5, &$7, &$9, (diag_loc[]){ @3, @5, @7, @9 }); }
	| MIN '(' min_args ')'                  { $$ = $3; }
	| MAX '(' max_args ')'                  { $$ = $3; }
	| CONCAT '(' cat_args ')'               { $$ = $3; }
	| STR '(' expr ',' expr ',' expr ')'    { $$ = val_str(P, &$3, &$5, &$7, &@1); }
	;

/* A light's colour after its position without a comma: POV-Ray's
 * light_source { <0, 5, 0> White }, and arithmetic on the name. */
named_colour
	: IDENT                                 { $$ = val_ident(P, &$1, &@1); }
	| IDENT subs                            { $$ = arr_get(P, val_ident_ref(&$1), $2, &@$); }
	| named_colour '*' aexpr                { $$ = val_binary(P, '*', &$1, &$3, &@2); }
	| named_colour '/' aexpr                { $$ = val_binary(P, '/', &$1, &$3, &@2); }
	| named_colour '+' aexpr                { $$ = val_binary(P, '+', &$1, &$3, &@2); }
	| named_colour '-' aexpr                { $$ = val_binary(P, '-', &$1, &$3, &@2); }
	;

vcomps
	: aexpr ',' aexpr                       { $$ = val_vector_start(P, &$1, &@1, &$3, &@3); }
	| vcomps ',' aexpr                      { $$ = val_vector_add(P, &$1, &$3, &@3); }
	;

min_args
	: expr ',' expr                         { $$ = val_minmax(P, false, &$1, &$3, &@3); }
	| min_args ',' expr                     { $$ = val_minmax(P, false, &$1, &$3, &@3); }
	;

max_args
	: expr ',' expr                         { $$ = val_minmax(P, true, &$1, &$3, &@3); }
	| max_args ',' expr                     { $$ = val_minmax(P, true, &$1, &$3, &@3); }
	;

/* The arguments of bitwise_and, bitwise_or, bitwise_xor: $<fn>-1 is the
 * FUNCN token before the '(', the function to fold them with. */
bit_args
	: expr                                  { $$ = val_bitwise(P, $<fn>-1, &$1, NULL, &@1); }
	| bit_args ',' expr                     { $$ = val_bitwise(P, $<fn>-1, &$1, &$3, &@3); }
	;

cat_args
	: expr                                  { $$ = val_concat(P, NULL, &$1, &@1); }
	| cat_args ',' expr                     { $$ = val_concat(P, &$1, &$3, &@3); }
	;

/* POV-Ray's old colour syntax: color red R green G blue B. */
cparts
	: RED aexpr %prec UNARY                 { $$ = val_colour_part(P, NULL, 0, &$2, &@2); }
	| GREEN aexpr %prec UNARY               { $$ = val_colour_part(P, NULL, 1, &$2, &@2); }
	| BLUE aexpr %prec UNARY                { $$ = val_colour_part(P, NULL, 2, &$2, &@2); }
	| cparts RED aexpr %prec UNARY          { $$ = val_colour_part(P, &$1, 0, &$3, &@3); }
	| cparts GREEN aexpr %prec UNARY        { $$ = val_colour_part(P, &$1, 1, &$3, &@3); }
	| cparts BLUE aexpr %prec UNARY         { $$ = val_colour_part(P, &$1, 2, &$3, &@3); }
	;

/* A string argument of a directive: no operators, so it ends without a lookahead. */
sexpr
	: STRING                                { $$ = val_string($1); }
	| IDENT                                 { $$ = lex_string_name(P, &$1, &@1); }
	| CONCAT '(' cat_args ')'               { $$ = $3; }
	| STR '(' expr ',' expr ',' expr ')'    { $$ = val_str(P, &$3, &$5, &$7, &@1); }
	;

%%
